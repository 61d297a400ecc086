"""Shared fixtures: the shipped problems and one fast run of each, cached for the session."""

from __future__ import annotations

import fcntl
import functools
import os
import pickle
import shutil
import signal
import tempfile
import uuid
from pathlib import Path

import pytest

# A suite started as a shell's background job (`pytest &`, nohup) inherits SIGINT ignored, and so would every
# `certify` it starts (an ignored signal survives exec): the Ctrl-C tests would then test the shell, not the
# tool. Restore Python's default so the suite behaves the same however it is started.
if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)

ROOT = Path(__file__).resolve().parents[1]
PROBLEMS = sorted((ROOT / "problems").glob("*.yaml"))


def _spatial(path: Path) -> bool:
    """Whether a shipped problem is a spatial arm (`kind: dh` or `kind: urdf`)."""
    import yaml

    robot = yaml.safe_load(path.read_text()).get("robot") or {}
    return robot.get("kind", "planar") != "planar"


# The spatial problems' fast runs take minutes each (the six-joint PUMA 560: about 2 minutes of sampling on 2
# cores, its campaign about 1): the checks that read a problem's fast run run them under `-m slow`, and the
# spatial arms' own tests (tests/model/spatial, tests/bounds/test_vertex_rule.py) cover them in the default
# suite. PLANAR: the problems the default suite runs fast.
SPATIAL = frozenset(p.stem for p in PROBLEMS if _spatial(p))
PLANAR = [p for p in PROBLEMS if p.stem not in SPATIAL]


def by_problem(quick: frozenset[str] | None = None) -> list:
    """Every shipped problem's name as a pytest parameter, the spatial ones marked slow (and, given
    ``quick``, every problem not in it: a costly check that needs only a few problems in the default
    suite)."""
    slow = {p.stem for p in PROBLEMS if p.stem in SPATIAL or (quick is not None and p.stem not in quick)}
    return [pytest.param(p.stem, id=p.stem, marks=pytest.mark.slow) if p.stem in slow else p.stem
            for p in PROBLEMS]


def pytest_configure(config):
    """Under pytest-xdist, fix the run's id here so that this process (the controller) knows the folder in
    which the workers share their fast runs (`fast_outcome`), and removes it at the end."""
    if not hasattr(config, "workerinput") and getattr(config.option, "testrunuid", "") is None:
        config.option.testrunuid = uuid.uuid4().hex


def pytest_unconfigure(config):
    uid = getattr(config.option, "testrunuid", None)
    if not hasattr(config, "workerinput") and uid:
        shutil.rmtree(_shared_dir(uid), ignore_errors=True)


def _shared_dir(uid: str) -> Path:
    return Path(tempfile.gettempdir()) / f"certify-tests-{uid}"


@functools.cache
def fast_outcome(name: str):
    """`certify.pipeline.run(..., fast=True)` on problems/NAME.yaml, computed once per session.

    The suite's one cache of the fast pipeline: tests/bounds's ``outcome`` fixture reads it too. Under
    pytest-xdist the workers share it through a folder of the run (one computes, under a lock, the others
    read its pickle), so each problem runs once per suite rather than once per worker."""
    from certify.pipeline import run
    from certify.spec import load_spec

    def compute():
        return run(load_spec(ROOT / "problems" / f"{name}.yaml"), fast=True)

    uid = os.environ.get("PYTEST_XDIST_TESTRUNUID")
    if not uid:
        return compute()
    folder = _shared_dir(uid)
    folder.mkdir(exist_ok=True)
    with open(folder / f"{name}.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        done = folder / f"{name}.pickle"
        if done.exists():
            return pickle.loads(done.read_bytes())
        outcome = compute()
        tmp = done.with_suffix(".tmp")
        tmp.write_bytes(pickle.dumps(outcome))
        tmp.replace(done)
        return outcome


@pytest.fixture(params=by_problem())
def problem(request) -> str:
    return request.param
