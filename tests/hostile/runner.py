"""Runs one corpus case in a fresh folder as `python -m certify ...` and judges what it did.

A case (`Case`) is data: the arguments, the files to create first, the exit codes allowed, what stderr and
stdout must and must not contain, a time bound (the subprocess timeout: a timeout is a hang, and fails),
and for output-folder and signal cases what must be on disk afterwards. `run_case` creates the files,
snapshots the folder, runs certify in its own session (so the whole process group can be killed), snapshots
again and returns a `Result`; `check` turns a `Result` into assertion failures; `classify` names the first
thing that went wrong in a word (for the before/after tables).

Most cases run in a long-lived certify process (`server.py`, one per pool thread) that does per case what a
fresh ``python -m certify`` does (working directory, umask, file descriptors 1 and 2, exit code, an escaping
exception printed as a traceback) without paying Python's start-up and certify's imports ~250 times. Cases
where a fresh process is the point run as one: signals, the two "refused before any computation" timings
(`Case.fresh`), and every case when CERTIFY_CORPUS_FRESH=1. A case that hangs the server is killed with it,
and the next case starts a new one.

Environment:
    CERTIFY_CORPUS_PYTHONPATH   run another source tree (prepended to PYTHONPATH of the subprocess)
    CERTIFY_CORPUS_BOUND_SCALE  multiply every time bound (diagnosis only; 1 by default)
    CERTIFY_CORPUS_FRESH        1: every case in a fresh process (slower; what the server imitates)
"""

from __future__ import annotations

import dataclasses
import fnmatch
import glob
import hashlib
import json
import os
import re
import select
import shutil
import signal
import stat
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

OUTPUT_NAMES = ("certificate.json", "report.md", "report.html", "simulation.rrd", "counterexample.json")
FORBIDDEN = ("Traceback", "BrokenPipe", "KeyboardInterrupt", "ForkPoolWorker", "ForkProcess")


# ---------------------------------------------------------------------------------------------------------
# What a case may create


@dataclass(frozen=True)
class Dir:
    """An (empty) directory."""


@dataclass(frozen=True)
class Fifo:
    """A named pipe nobody writes to (opening it for reading blocks)."""


@dataclass(frozen=True)
class Symlink:
    """A symbolic link; `target` may use {dir} for the case folder."""

    target: str


@dataclass(frozen=True)
class Ctx:
    """What a file builder may use: the case folder (absolute)."""

    dir: Path

    def sha256(self, name: str) -> str:
        return hashlib.sha256((self.dir / name).read_bytes()).hexdigest()


FileEntry = str | bytes | Dir | Fifo | Symlink | Callable[[Ctx], "str | bytes"]


@dataclass(frozen=True)
class Signal:
    """Send `sig` once a stderr line matches `stage` (and, with `workers`, once worker processes exist)."""

    stage: str  # a regular expression searched in each stderr line
    sig: int
    target: str = "parent"  # parent: os.kill(pid); group: os.killpg (as a terminal's Ctrl-C)
    workers: bool = True  # wait (up to 30 s) until the parent has children before sending
    delay: float = 0.3  # seconds between the stage (and workers) being seen and the signal
    exit_within: float = 30.0  # after the signal, the parent must be gone within this
    reap_within: float = 5.0  # after the parent is gone, every worker seen must be gone within this


@dataclass(frozen=True)
class Case:
    id: str
    category: str  # spec | args | out | replay | signal
    attacks: str
    args: tuple[str, ...]
    expect: frozenset[int]
    files: tuple[tuple[str, Any], ...] = ()
    stderr_has: tuple[str, ...] = ()
    stderr_not: tuple[str, ...] = ()
    stdout_has: tuple[str, ...] = ()
    stdout_not: tuple[str, ...] = ()
    bound: float = 8.0  # seconds: the subprocess timeout
    out: str | None = None  # the output folder the run may write (relative to the case folder)
    also_allow: tuple[str, ...] = ()  # more glob patterns of new paths a run may create
    out_exact: frozenset[str] | None = None  # after the run, the output folder holds exactly these names
    out_fresh: tuple[str, ...] = ()  # these files in the output folder must differ from before the run
    modes: tuple[tuple[str, int], ...] = ()  # (path in the case folder, permission bits) after the run
    watch: tuple[str, ...] = ()  # absolute paths outside the case folder that must not change
    umask: int = 0o022
    signal: Signal | None = None
    regular: tuple[str, ...] = ()  # after an accepted run, these paths are regular files (not symlinks)
    fresh: bool = False  # run in a fresh process (its start-up and imports are part of what is tested)
    slow: bool = False  # only under `pytest -m slow` (a heavier twin of a case the default suite runs)

    @property
    def refusal(self) -> bool:
        """Exit 2/3 only: nothing in the folder may change."""
        return self.expect <= {2, 3} or (self.signal is not None)


# ---------------------------------------------------------------------------------------------------------
# Running


@dataclass
class Result:
    case: Case
    dir: Path
    returncode: int | None
    stdout: str
    stderr: str
    elapsed: float
    timed_out: bool
    before: dict[str, tuple]
    after: dict[str, tuple]
    watched_before: dict[str, tuple | None]
    watched_after: dict[str, tuple | None]
    leftovers: list[str] = field(default_factory=list)  # processes of its group alive after it exited
    notes: list[str] = field(default_factory=list)  # signal cases: what happened when
    problems: list[str] = field(default_factory=list)  # signal cases: failures seen while running


_LIVE: set[int] = set()  # process groups started and not yet known to be gone
_LIVE_LOCK = threading.Lock()


def kill_all() -> None:
    """Kill every process group this module started that may still be alive (end of session, Ctrl-C), the
    servers among them."""
    with _LIVE_LOCK:
        groups = list(_LIVE)
        _LIVE.clear()
    for pgid in groups:
        try:
            os.killpg(pgid, signal.SIGKILL)
        except (ProcessLookupError, PermissionError):
            pass


def _env() -> dict[str, str]:
    env = dict(os.environ)
    env.pop("CERTIFY_DEBUG", None)  # a traceback must never be the answer
    env["PYTHONDONTWRITEBYTECODE"] = "1"
    env["PYTHONUNBUFFERED"] = "1"
    other = os.environ.get("CERTIFY_CORPUS_PYTHONPATH")
    if other:
        env["PYTHONPATH"] = other + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    return env


def bound_scale() -> float:
    return float(os.environ.get("CERTIFY_CORPUS_BOUND_SCALE", "1"))


def _create(ctx: Ctx, files: tuple[tuple[str, Any], ...]) -> None:
    for name, entry in files:
        path = ctx.dir / name
        path.parent.mkdir(parents=True, exist_ok=True)
        if callable(entry) and not isinstance(entry, Dir | Fifo | Symlink):
            entry = entry(ctx)
        if isinstance(entry, Dir):
            path.mkdir(exist_ok=True)
        elif isinstance(entry, Fifo):
            os.mkfifo(path)
        elif isinstance(entry, Symlink):
            os.symlink(entry.target.format(dir=ctx.dir), path)
        elif isinstance(entry, bytes):
            path.write_bytes(entry)
        else:
            path.write_bytes(entry.encode("utf-8", "surrogatepass"))


def _entry(path: str) -> tuple | None:
    try:
        st = os.lstat(path)
    except FileNotFoundError:
        return None
    if stat.S_ISLNK(st.st_mode):
        return ("link", os.readlink(path))
    if stat.S_ISDIR(st.st_mode):
        return ("dir", stat.S_IMODE(st.st_mode))
    if stat.S_ISREG(st.st_mode):
        with open(path, "rb") as f:
            digest = hashlib.sha256(f.read()).hexdigest()
        return ("file", stat.S_IMODE(st.st_mode), digest)
    if stat.S_ISFIFO(st.st_mode):
        return ("fifo",)
    return ("other", stat.S_IFMT(st.st_mode))


def snapshot(root: Path) -> dict[str, tuple]:
    """Every path under `root` (symlinks not followed): type, permission bits, content hash."""
    out: dict[str, tuple] = {}
    for dirpath, dirnames, filenames in os.walk(root, followlinks=False):
        for name in dirnames + filenames:
            full = os.path.join(dirpath, name)
            entry = _entry(full)
            if entry is not None:
                out[os.path.relpath(full, root)] = entry
    return out


def _proc_stat(pid: int) -> tuple[str, int, int, int] | None:
    """(state, ppid, pgrp, starttime) of a process, or None when it is gone."""
    try:
        with open(f"/proc/{pid}/stat", "rb") as f:
            text = f.read().decode("ascii", "replace")
    except OSError:
        return None
    rest = text[text.rindex(")") + 2:].split()
    return rest[0], int(rest[1]), int(rest[2]), int(rest[19])


def _all_pids() -> list[int]:
    return [int(p) for p in os.listdir("/proc") if p.isdigit()]


def descendants(pid: int) -> dict[int, int]:
    """Living (not zombie) descendants of `pid`: pid -> start time (to tell a reused pid)."""
    children: dict[int, list[int]] = {}
    info: dict[int, tuple[str, int, int, int]] = {}
    for p in _all_pids():
        s = _proc_stat(p)
        if s is not None:
            info[p] = s
            children.setdefault(s[1], []).append(p)
    found: dict[int, int] = {}
    todo = list(children.get(pid, []))
    while todo:
        p = todo.pop()
        if p in found or p not in info:
            continue
        if info[p][0] != "Z":
            found[p] = info[p][3]
        todo.extend(children.get(p, []))
    return found


def _alive(procs: dict[int, int]) -> list[int]:
    alive = []
    for p, start in procs.items():
        s = _proc_stat(p)
        if s is not None and s[0] != "Z" and s[3] == start:
            alive.append(p)
    return alive


def group_members(pgid: int) -> list[int]:
    out = []
    for p in _all_pids():
        s = _proc_stat(p)
        if s is not None and s[2] == pgid and s[0] != "Z":
            out.append(p)
    return out


def _describe(pid: int) -> str:
    try:
        cmd = Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
    except OSError:
        cmd = "?"
    return f"{pid} ({cmd.strip()[:80]})"


def _wait_gone(pgid: int, seconds: float) -> list[str]:
    """Members of the process group still alive after `seconds` (as descriptions), then kill them."""
    deadline = time.monotonic() + seconds
    members = group_members(pgid)
    while members and time.monotonic() < deadline:
        time.sleep(0.1)
        members = group_members(pgid)
    left = [_describe(p) for p in members]
    try:
        os.killpg(pgid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass
    return left


def _start(case: Case, d: Path) -> subprocess.Popen:
    argv = [sys.executable, "-m", "certify", *(a.format(dir=d) for a in case.args)]
    p = subprocess.Popen(argv, cwd=d, env=_env(), stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, start_new_session=True, umask=case.umask)
    with _LIVE_LOCK:
        _LIVE.add(p.pid)
    return p


def _forget(pgid: int) -> None:
    with _LIVE_LOCK:
        _LIVE.discard(pgid)


def _decode(data: bytes) -> str:
    return data.decode("utf-8", "backslashreplace")


def order(cases: list[Case]) -> list[Case]:
    """Longest first (signals, then runs, then refusals), so a pool of workers ends together."""
    return sorted(cases, key=lambda c: (c.signal is None, c.expect <= {2}, -c.bound))


def jobs() -> int:
    return int(os.environ.get("CERTIFY_CORPUS_JOBS", str(max(1, min(2, os.cpu_count() or 1)))))


class _Server:
    """One long-lived `server.py` process and the pipes to it (used by one pool thread at a time)."""

    def __init__(self) -> None:
        req_r, self.req_w = os.pipe()
        self.ans_r, ans_w = os.pipe()
        script = str(Path(__file__).with_name("server.py"))
        self.p = subprocess.Popen([sys.executable, script, str(req_r), str(ans_w)], env=_env(),
                                  stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                                  stderr=subprocess.DEVNULL, pass_fds=(req_r, ans_w), start_new_session=True)
        os.close(req_r)
        os.close(ans_w)
        with _LIVE_LOCK:
            _LIVE.add(self.p.pid)
        self.answers = os.fdopen(self.ans_r, "r", encoding="utf-8")

    def run(self, case: Case, d: Path, timeout: float) -> tuple[int | None, str, str, bool]:
        """(exit code or None, stdout, stderr, timed out); after a timeout or a crash the server is gone."""
        out, err = d.parent / f".{d.name}.stdout", d.parent / f".{d.name}.stderr"
        req = {"cwd": str(d), "args": [a.format(dir=d) for a in case.args], "umask": case.umask,
               "stdout": str(out), "stderr": str(err)}
        os.write(self.req_w, (json.dumps(req) + "\n").encode())
        ready, _, _ = select.select([self.ans_r], [], [], timeout)
        line = self.answers.readline() if ready else ""
        rc = json.loads(line)["rc"] if line else None
        texts = [_decode(f.read_bytes()) if f.exists() else "" for f in (out, err)]
        for f in (out, err):
            f.unlink(missing_ok=True)
        if rc is None:
            self.close()
        return rc, texts[0], texts[1], not ready

    def alive(self) -> bool:
        return self.p.poll() is None

    def close(self, graceful: bool = False) -> None:
        """End the server, killed with its group; ``graceful``: asked first (its request pipe closed, so it
        leaves its loop and exits as Python does, writing what an exit writes, coverage data included), and
        killed only if it lingers. A server that hung on a case is killed at once."""
        try:
            os.close(self.req_w)
        except OSError:
            pass
        if graceful:
            try:
                self.p.wait(timeout=10)
            except subprocess.TimeoutExpired:
                pass
        try:
            os.killpg(self.p.pid, signal.SIGKILL)
        except (ProcessLookupError, PermissionError):
            pass
        self.p.wait()
        _forget(self.p.pid)
        self.answers.close()


_SERVERS = threading.local()
_ALL_SERVERS: list[_Server] = []


def _server() -> _Server:
    srv = getattr(_SERVERS, "srv", None)
    if srv is None or not srv.alive():
        srv = _SERVERS.srv = _Server()
        with _LIVE_LOCK:
            _ALL_SERVERS.append(srv)
    return srv


def close_servers() -> None:
    """End every server (end of session)."""
    with _LIVE_LOCK:
        servers = list(_ALL_SERVERS)
        _ALL_SERVERS.clear()
    for srv in servers:
        if srv.alive():
            srv.close(graceful=True)


def _in_server(case: Case, d: Path, before: dict, watched_before: dict) -> Result:
    srv = _server()
    t0 = time.monotonic()
    rc, out, err, timed_out = srv.run(case, d, case.bound * bound_scale())
    elapsed = time.monotonic() - t0
    leftovers: list[str] = []
    if srv.alive():  # the case's worker processes must be gone, as a fresh process's group would be
        deadline = time.monotonic() + 5.0
        kids = descendants(srv.p.pid)
        while kids and time.monotonic() < deadline:
            time.sleep(0.1)
            kids = {p: t for p, t in kids.items() if p in _alive(kids)}
        leftovers = [_describe(p) for p in kids]
        if leftovers:
            srv.close()
    return Result(case, d, rc, out, err, elapsed, timed_out, before, snapshot(d), watched_before,
                  {w: _entry(w) for w in case.watch}, leftovers)


def run_case(case: Case, base: Path) -> Result:
    d = Path(tempfile.mkdtemp(prefix=re.sub(r"[^A-Za-z0-9_-]", "_", case.id)[:48] + "-", dir=base))
    ctx = Ctx(d)
    _create(ctx, case.files)
    before = snapshot(d)
    watched_before = {w: _entry(w) for w in case.watch}
    if case.signal is not None:
        return _run_signal(case, d, before, watched_before)
    if not case.fresh and os.environ.get("CERTIFY_CORPUS_FRESH") != "1":
        return _in_server(case, d, before, watched_before)
    t0 = time.monotonic()
    p = _start(case, d)
    timed_out = False
    try:
        out, err = p.communicate(timeout=case.bound * bound_scale())
    except subprocess.TimeoutExpired:
        timed_out = True
        os.killpg(p.pid, signal.SIGKILL)
        out, err = p.communicate()
    elapsed = time.monotonic() - t0
    leftovers = _wait_gone(p.pid, 5.0)
    _forget(p.pid)
    return Result(case, d, None if timed_out else p.returncode, _decode(out), _decode(err), elapsed,
                  timed_out, before, snapshot(d), watched_before, {w: _entry(w) for w in case.watch},
                  leftovers)


def _reader(stream, lines: list[str], event: threading.Event, pattern: re.Pattern[str] | None) -> None:
    for raw in iter(stream.readline, b""):
        line = _decode(raw)
        lines.append(line)
        if pattern is not None and pattern.search(line):
            event.set()
    stream.close()


def _run_signal(case: Case, d: Path, before: dict, watched_before: dict) -> Result:
    sig = case.signal
    assert sig is not None
    scale = bound_scale()
    t0 = time.monotonic()
    p = _start(case, d)
    err_lines: list[str] = []
    out_lines: list[str] = []
    seen = threading.Event()
    threads = [
        threading.Thread(target=_reader, args=(p.stderr, err_lines, seen, re.compile(sig.stage)),
                         daemon=True),
        threading.Thread(target=_reader, args=(p.stdout, out_lines, threading.Event(), None), daemon=True),
    ]
    for t in threads:
        t.start()
    notes: list[str] = []
    problems: list[str] = []
    timed_out = False
    deadline = t0 + case.bound * scale
    try:
        while not seen.is_set() and p.poll() is None and time.monotonic() < deadline:
            seen.wait(0.1)
        if not seen.is_set():
            if p.poll() is None:
                timed_out = True
                problems.append(f"stage /{sig.stage}/ not reached within {case.bound * scale:.0f} s")
            else:
                problems.append(f"exited ({p.returncode}) before stage /{sig.stage}/ was reached")
        else:
            notes.append(f"stage seen after {time.monotonic() - t0:.1f} s")
            workers: dict[int, int] = {}
            if sig.workers:
                wait_until = min(deadline, time.monotonic() + 30)
                while p.poll() is None and time.monotonic() < wait_until:
                    workers = descendants(p.pid)
                    if workers:
                        break
                    time.sleep(0.05)
                if not workers:
                    problems.append("no worker process appeared at that stage (nothing to test)")
            time.sleep(sig.delay)
            workers.update(descendants(p.pid))
            notes.append(f"workers before the signal: {sorted(workers)}")
            if p.poll() is not None:
                problems.append(f"exited ({p.returncode}) before the signal could be sent")
            else:
                t_sig = time.monotonic()
                if sig.target == "group":
                    os.killpg(p.pid, sig.sig)
                else:
                    os.kill(p.pid, sig.sig)
                try:
                    p.wait(timeout=sig.exit_within * scale)
                    notes.append(f"parent gone {time.monotonic() - t_sig:.2f} s after the signal")
                except subprocess.TimeoutExpired:
                    timed_out = True
                    problems.append(
                        f"still running {sig.exit_within * scale:.0f} s after the signal (a hang)"
                    )
                reap_deadline = time.monotonic() + sig.reap_within
                alive = _alive(workers)
                while alive and time.monotonic() < reap_deadline:
                    time.sleep(0.05)
                    alive = _alive(workers)
                if alive:
                    problems.append(f"worker processes outlived the parent by {sig.reap_within:.0f} s: "
                                    + ", ".join(_describe(w) for w in alive))
    finally:
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGKILL)
        p.wait()
        for t in threads:
            t.join(timeout=10)
    elapsed = time.monotonic() - t0
    leftovers = _wait_gone(p.pid, 1.0 if problems else 5.0)
    _forget(p.pid)
    return Result(case, d, None if timed_out else p.returncode, "".join(out_lines), "".join(err_lines),
                  elapsed, timed_out, before, snapshot(d), watched_before, {w: _entry(w) for w in case.watch},
                  leftovers, notes, problems)


# ---------------------------------------------------------------------------------------------------------
# Judging


def _tail(text: str, n: int = 1500) -> str:
    return text if len(text) <= n else "..." + text[-n:]


def _allowed(case: Case) -> list[str]:
    """Glob patterns of paths an accepted run may create or replace."""
    if case.out is not None:
        outs = [case.out]
    elif case.args and case.args[0] in ("check", "replay"):
        outs = []
    else:
        outs = ["reports", "reports/*"]
        return outs + [f"reports/*/{n}" for n in OUTPUT_NAMES] + list(case.also_allow)
    pats = []
    for o in outs:
        o = glob.escape(os.path.normpath(o))
        parts = Path(o).parts
        pats += [str(Path(*parts[:k])) for k in range(1, len(parts) + 1)]  # the folder and new parents
        pats += [f"{o}/{n}" for n in OUTPUT_NAMES]
    return pats + list(case.also_allow)


def failures(r: Result) -> list[str]:
    """Everything the case's result breaks, most basic first (empty: the case passes)."""
    c = r.case
    bad: list[str] = []
    what = f"exit {r.returncode}"
    if r.timed_out:
        bad.append(f"HANG: no exit within the bound of {c.bound * bound_scale():g} s")
    bad += r.problems
    if not r.timed_out and r.returncode not in c.expect:
        bad.append(f"{what}, expected {sorted(c.expect)}")
    for name, text in (("stderr", r.stderr), ("stdout", r.stdout)):
        for word in FORBIDDEN:
            if word in text:
                bad.append(f"{name} contains {word!r}")
        if "\x1b" in text:
            bad.append(f"{name} contains a raw ESC byte")
    if 3 not in c.expect and "internal error" in r.stderr:
        bad.append("stderr reports an internal error")
    for s in c.stderr_has:
        if s not in r.stderr:
            bad.append(f"stderr lacks {s!r}")
    for s in c.stderr_not:
        if s in r.stderr:
            bad.append(f"stderr contains {s!r}")
    for s in c.stdout_has:
        if s not in r.stdout:
            bad.append(f"stdout lacks {s!r}")
    for s in c.stdout_not:
        if s in r.stdout:
            bad.append(f"stdout contains {s!r}")
    if c.expect <= {2} and re.search(r"\b(CERTIFIED|ESTIMATED|NOT CERTIFIED)\b", r.stdout):
        bad.append("a refused run printed a verdict")
    if c.signal is not None and c.signal.sig in (signal.SIGINT, signal.SIGTERM) and not r.timed_out:
        lines = r.stderr.rstrip("\n").split("\n")
        if lines[-1] != "certify: interrupted":
            bad.append(f"stderr's last line is {lines[-1]!r}, not 'certify: interrupted'")
        if sum(line == "certify: interrupted" for line in lines) != 1:
            bad.append("'certify: interrupted' is not said exactly once")
    if r.leftovers:
        bad.append("processes of its group outlived it: " + "; ".join(r.leftovers))
    for w in c.watch:
        if r.watched_before[w] != r.watched_after[w]:
            bad.append(f"{w} changed: {r.watched_before[w]} -> {r.watched_after[w]}")
    bad += _disk(r)
    return bad


def _disk(r: Result) -> list[str]:
    c = r.case
    bad: list[str] = []
    changed = sorted(k for k in set(r.before) | set(r.after) if r.before.get(k) != r.after.get(k))
    sigkill = c.signal is not None and c.signal.sig == signal.SIGKILL
    if sigkill:  # a killed parent cannot clean up a temporary folder, but must not have touched the set
        out = c.out or ""
        for k in changed:
            if k == out or k.startswith(out + "/"):
                bad.append(f"the output folder changed under SIGKILL: {k}")
        return bad
    if c.refusal or r.returncode in (2, 3):
        for k in changed:
            bad.append(f"the folder changed although the run was refused/interrupted: {k}: "
                       f"{r.before.get(k)} -> {r.after.get(k)}")
        return bad
    if r.returncode not in (0, 1):
        return bad  # a hang or a crash: reported above
    allowed = _allowed(c)
    for k in changed:
        if not any(fnmatch.fnmatchcase(k, pat) for pat in allowed):
            if k in r.before:
                bad.append(
                    f"a file outside the output set changed: {k}: {r.before.get(k)} -> {r.after.get(k)}"
                )
            else:
                bad.append(f"a stray file was left: {k} {r.after.get(k)}")
    if c.out is not None:
        out = os.path.normpath(c.out)
        names = {k[len(out) + 1:] for k in r.after if k.startswith(out + "/")}
        if c.out_exact is not None and names != set(c.out_exact):
            bad.append(f"{out}/ holds {sorted(names)}, expected exactly {sorted(c.out_exact)}")
        for n in c.out_fresh:
            k = f"{out}/{n}"
            if r.after.get(k) is None or r.after.get(k) == r.before.get(k):
                bad.append(f"{k} was not rewritten by the run")
    for k in c.regular:
        e = r.after.get(k)
        if e is not None and e[0] != "file":
            bad.append(f"{k} is {e[0]}, expected a regular file")
    for k, mode in c.modes:
        e = r.after.get(k)
        if e is None:
            bad.append(f"{k} was not written")
        elif e[0] != "file" or e[1] != mode:
            bad.append(f"{k} has mode {oct(e[1]) if e[0] == 'file' else e[0]}, expected {oct(mode)} "
                       f"(umask {oct(c.umask)})")
    return bad


def classify(r: Result, bad: list[str]) -> str:
    """The first thing that went wrong, in a few words (for the before/after tables)."""
    if not bad:
        return "pass"
    if r.timed_out:
        if r.problems:
            return r.problems[0]
        progress = [
            ln for ln in r.stderr.split("\n") if ln.startswith("[certify] ") and " spec " not in ln[:16]
        ]
        if r.case.expect <= {2} and progress:
            return (f"accepted, still computing at the {r.case.bound * bound_scale():g} s bound "
                    f"(last: {progress[-1][10:60]})")
        return f"hang: no exit within {r.case.bound * bound_scale():g} s"
    if "Traceback" in r.stderr or "Traceback" in r.stdout:
        return f"traceback (exit {r.returncode})"
    if r.problems:
        return r.problems[0]
    rc, expect = r.returncode, r.case.expect
    if rc not in expect:
        if rc == 3:
            return "exit 3" + (f": {_last(r.stderr)}" if _last(r.stderr) else "")
        if rc == 0 and 0 not in expect:
            return f"false exit 0 (expected {sorted(expect)})"
        return f"wrong code: exit {rc}, expected {sorted(expect)}" + (
            f" ({_last(r.stderr)})" if rc not in (0, 1) else ""
        )
    return bad[0]


def _last(text: str, n: int = 110) -> str:
    lines = [ln for ln in text.strip().split("\n") if ln.strip()]
    line = lines[-1] if lines else ""
    return line if len(line) <= n else line[: n - 3] + "..."


def explain(r: Result, bad: list[str]) -> str:
    c = r.case
    return (f"case {c.id} ({c.category}): {c.attacks}\n  argv: certify {' '.join(c.args)}\n  "
            + "\n  ".join(bad) + f"\n  elapsed {r.elapsed:.2f} s, exit {r.returncode}"
            + ("".join(f"\n  note: {n}" for n in r.notes))
            + f"\n--- stderr ---\n{_tail(r.stderr)}\n--- stdout ---\n{_tail(r.stdout, 600)}")


def cleanup(r: Result) -> None:
    shutil.rmtree(r.dir, ignore_errors=True)


def replace(case: Case, **changes: Any) -> Case:
    return dataclasses.replace(case, **changes)
