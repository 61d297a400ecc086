"""Forked worker pools, shared by the stages that compute in parallel (branch and bound, simulation).

Fork (Linux) lets workers inherit the closures they run, which cannot be pickled. Signals: Ctrl-C reaches
the whole process group, and only the parent should answer it (it terminates the pool and says
"interrupted"), so workers ignore SIGINT; SIGTERM is what `Pool.terminate` sends them, so they take its
default action (end at once, silently) rather than the parent's handler, which they would inherit. A worker
never outlives the parent: it asks the kernel (Linux ``prctl(PR_SET_PDEATHSIG, SIGKILL)``) to kill it when the
parent dies, however the parent dies (SIGKILL included), and ends at once if the parent is already gone.
"""

from __future__ import annotations

import contextlib
import ctypes
import multiprocessing as mp
import os
import signal

__all__ = ["can_fork", "fork_pool"]

_PR_SET_PDEATHSIG = 1


def can_fork() -> bool:
    return "fork" in mp.get_all_start_methods()


def _die_with(parent: int) -> None:
    """Be killed when ``parent`` dies (Linux); elsewhere the pool's own cleanup is all there is."""
    with contextlib.suppress(OSError, AttributeError):
        ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0)
    if os.getppid() != parent:  # the parent died before the request took effect
        os._exit(1)


def _worker_init(parent: int) -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    _die_with(parent)


def fork_pool(workers: int):
    """A ``multiprocessing.Pool`` of ``workers`` forked processes that leave signals to the parent and die
    with it."""
    return mp.get_context("fork").Pool(workers, initializer=_worker_init, initargs=(os.getpid(),))
