"""Forked worker pools, shared by the stages that compute in parallel (branch and bound, simulation).

Fork (Linux) lets workers inherit the closures they run, which cannot be pickled. Workers ignore SIGINT:
Ctrl-C reaches the whole process group, and only the parent should answer it (it terminates the pool and
says "interrupted"), not every worker with a traceback of its own.
"""

from __future__ import annotations

import multiprocessing as mp
import signal

__all__ = ["can_fork", "fork_pool"]


def can_fork() -> bool:
    return "fork" in mp.get_all_start_methods()


def _quiet() -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def fork_pool(workers: int):
    """A ``multiprocessing.Pool`` of ``workers`` forked processes that leave SIGINT to the parent."""
    return mp.get_context("fork").Pool(workers, initializer=_quiet)
