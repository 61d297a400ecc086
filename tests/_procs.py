"""Processes seen through /proc (Linux): a test waits for a readiness signal, never for a guessed sleep."""

from __future__ import annotations

import os
import time


def children(pid: int) -> list[int]:
    """Living (not zombie) child processes of ``pid``."""
    out = []
    for d in os.listdir("/proc"):
        if not d.isdigit():
            continue
        try:
            with open(f"/proc/{d}/stat", "rb") as f:
                text = f.read().decode("ascii", "replace")
        except OSError:
            continue
        state, ppid = text[text.rindex(")") + 2:].split()[:2]
        if int(ppid) == pid and state != "Z":
            out.append(int(d))
    return out


def wait_for_children(pid: int, timeout: float = 60.0) -> list[int]:
    """The children of ``pid`` once it has some (worker processes started), or [] after ``timeout`` s."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        kids = children(pid)
        if kids:
            return kids
        time.sleep(0.05)
    return []


def ignores(pid: int, signum: int) -> bool:
    """Whether process ``pid`` ignores ``signum`` (its SigIgn mask in /proc): a forked worker that does
    has run its initializer, so a signal to the group now tests the parent, not a worker being born."""
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                if line.startswith("SigIgn:"):
                    return bool(int(line.split()[1], 16) >> (signum - 1) & 1)
    except OSError:
        pass
    return False


def wait_for_ready_children(pid: int, signum: int, timeout: float = 60.0) -> list[int]:
    """The children of ``pid`` once it has some and all of them ignore ``signum``, or [] after ``timeout``."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        kids = children(pid)
        if kids and all(ignores(k, signum) for k in kids):
            return kids
        time.sleep(0.02)
    return []
