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
import sys
from collections.abc import Callable, Iterable, Iterator

__all__ = ["Forked", "can_fork", "fork_pool"]

_PR_SET_PDEATHSIG = 1


def can_fork() -> bool:
    return "fork" in mp.get_all_start_methods()


def _die_with(parent: int) -> None:
    """Be killed when ``parent`` dies (Linux); elsewhere the pool's own cleanup is all there is."""
    with contextlib.suppress(OSError, AttributeError):
        ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0)
    if os.getppid() != parent:  # the parent died before the request took effect
        os._exit(1)


class _WhileParentLives:
    """A worker's stderr that says nothing once its parent is gone: a parent killed outright closes the
    pipes first and signals its workers after (the kernel's order), so a worker can meet the closed pipe,
    and multiprocessing would print "Process ForkPoolWorker-N:" and a traceback on the user's terminal in
    the moment before the signal kills it. A task's own errors reach the parent through the pool, not here."""

    def __init__(self, stream, parent: int):
        self._stream, self._parent = stream, parent

    def write(self, text: str) -> int:
        if os.getppid() != self._parent:
            return len(text)
        return self._stream.write(text)

    def __getattr__(self, name: str):
        return getattr(self._stream, name)


_HELD = {signal.SIGINT, signal.SIGTERM}


def _worker_init(parent: int, mask: set) -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    sys.stderr = _WhileParentLives(sys.stderr, parent)
    _die_with(parent)
    signal.pthread_sigmask(signal.SIG_SETMASK, mask)  # held since the fork: a Ctrl-C now meets SIG_IGN


def fork_pool(workers: int):
    """A ``multiprocessing.Pool`` of ``workers`` forked processes that leave signals to the parent and die
    with it."""
    # SIGINT and SIGTERM are held while the workers are forked: a Ctrl-C in the moment between a worker's
    # fork and its initializer would otherwise meet Python's own handler there (a KeyboardInterrupt
    # traceback from the worker); held, it waits in the parent and is raised there once the pool exists
    old = signal.pthread_sigmask(signal.SIG_BLOCK, _HELD)
    try:
        return mp.get_context("fork").Pool(workers, initializer=_worker_init, initargs=(os.getpid(), old))
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


# what forked workers run: closures cannot be pickled, but fork inherits them
_TASKS: dict[int, Callable] = {}


def _run_task(key: int, args: tuple):
    return _TASKS[key](*args)


class Forked:
    """``fn`` (any callable, closures included) run over argument tuples in forked worker processes, as a
    context manager; the pool starts on the first call, so work that stays small never forks.

    The one place the forked-worker context lives: ``fn`` is registered before the fork (the workers inherit
    it) and forgotten when the pool ends.
    """

    def __init__(self, fn: Callable, workers: int):
        self.fn, self.workers, self.pool, self.key = fn, workers, None, id(self)

    def __enter__(self) -> Forked:
        return self

    def __exit__(self, *exc) -> None:
        if self.pool is not None:
            self.pool.terminate()
            self.pool.join()
            self.pool = None
        _TASKS.pop(self.key, None)

    def _pool(self):
        if self.pool is None:
            _TASKS[self.key] = self.fn
            self.pool = fork_pool(self.workers)
        return self.pool

    def map(self, args: Iterable[tuple]) -> list:
        """``[fn(*a) for a in args]``, in order, over the workers."""
        return self._pool().starmap(_run_task, [(self.key, tuple(a)) for a in args])

    def imap(self, args: Iterable[tuple]) -> Iterator:
        """The same lazily, in order: results arrive as the workers finish them (for progress)."""
        return self._pool().imap(_call_packed, [(self.key, tuple(a)) for a in args])


def _call_packed(packed: tuple[int, tuple]):
    return _run_task(*packed)
