"""Shared fixtures: the shipped problems and one fast run of each, cached for the session."""

from __future__ import annotations

import functools
import signal
from pathlib import Path

import pytest

# A suite started as a shell's background job (`pytest &`, nohup) inherits SIGINT ignored, and so would every
# `certify` it starts (an ignored signal survives exec): the Ctrl-C tests would then test the shell, not the
# tool. Restore Python's default so the suite behaves the same however it is started.
if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)

ROOT = Path(__file__).resolve().parents[1]
PROBLEMS = sorted((ROOT / "problems").glob("*.yaml"))


@functools.cache
def fast_outcome(name: str):
    """`certify.pipeline.run(..., fast=True)` on problems/NAME.yaml, computed once per session.

    The suite's one cache of the fast pipeline: tests/bounds's ``outcome`` fixture reads it too."""
    from certify.pipeline import run
    from certify.spec import load_spec

    return run(load_spec(ROOT / "problems" / f"{name}.yaml"), fast=True)


@pytest.fixture(params=[p.stem for p in PROBLEMS])
def problem(request) -> str:
    return request.param
