"""The forked-worker context (certify.workers.Forked): closures run in workers, in order, and the registry is
emptied when the pool ends, so no context outlives its work."""

from __future__ import annotations

import os

import pytest

from certify import workers
from certify.workers import Forked, can_fork


@pytest.mark.skipif(not can_fork(), reason="no fork on this platform")
def test_closures_run_in_forked_workers_in_order():
    base = 10

    def fn(i, j):
        return base + i * j, os.getpid()

    with Forked(fn, 2) as forked:
        got = forked.map([(i, 2) for i in range(6)])
        lazy = list(forked.imap((i, 3) for i in range(4)))
        assert forked.key in workers._TASKS
    assert [v for v, _ in got] == [base + 2 * i for i in range(6)]
    assert [v for v, _ in lazy] == [base + 3 * i for i in range(4)]
    assert all(pid != os.getpid() for _, pid in got + lazy)  # really in the workers
    assert forked.key not in workers._TASKS and forked.pool is None


def test_no_call_no_fork():
    with Forked(lambda: 1, 2) as forked:
        pass
    assert forked.pool is None and forked.key not in workers._TASKS


@pytest.mark.skipif(not can_fork(), reason="no fork on this platform")
def test_registry_emptied_when_the_work_raises():
    def fn(i):
        if i == 3:
            raise ValueError("three")
        return i

    with pytest.raises(ValueError, match="three"):
        with Forked(fn, 2) as forked:
            forked.map([(i,) for i in range(5)])
    assert forked.key not in workers._TASKS and forked.pool is None


def test_an_orphaned_worker_says_nothing(capsys):
    """What a worker writes to stderr once its parent is gone is dropped (the parent killed outright), and
    passes through while the parent lives."""
    import sys

    from certify.workers import _WhileParentLives

    alive = _WhileParentLives(sys.stderr, os.getppid())
    assert alive.write("shown\n") == 6
    orphan = _WhileParentLives(sys.stderr, os.getppid() + 1)  # not our parent: as if ours had died
    assert orphan.write("Process ForkPoolWorker-2:\n") == 26
    orphan.flush()
    assert capsys.readouterr().err == "shown\n"


@pytest.mark.skipif(not can_fork(), reason="no fork on this platform")
def test_workers_ignore_ctrl_c_from_birth_and_the_parent_keeps_its_handlers():
    """Ctrl-C is held while the workers are forked: each ignores SIGINT before it can receive one, and the
    parent's mask and handlers are as they were once the pool exists."""
    import signal

    from tests._procs import ignores

    before = signal.pthread_sigmask(signal.SIG_BLOCK, set())
    with Forked(lambda: os.getpid(), 2) as forked:
        pids = set(forked.map([()] * 4))
        assert pids and all(ignores(p, signal.SIGINT) for p in pids)
        assert signal.pthread_sigmask(signal.SIG_BLOCK, set()) == before
        assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
