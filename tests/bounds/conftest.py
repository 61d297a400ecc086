"""One fast run of every shipped problem, computed once per session and shared by tests/bounds."""

from __future__ import annotations

import functools
from pathlib import Path

import pytest

from .sampler import Problem

PROBLEMS_DIR = Path(__file__).resolve().parents[2] / "problems"
PROBLEM_FILES = sorted(p.name for p in PROBLEMS_DIR.glob("*.yaml"))


@functools.cache
def _run(file_name: str):
    """`certify.pipeline.run(load_spec(problems/FILE), fast=True)`, cached for the session."""
    from certify.pipeline import run
    from certify.spec import load_spec

    return run(load_spec(PROBLEMS_DIR / file_name), fast=True)


@pytest.fixture(scope="session", params=PROBLEM_FILES, ids=[Path(f).stem for f in PROBLEM_FILES])
def outcome(request):
    """The `Outcome` of a fast run of one shipped problem (parametrized by file name)."""
    return _run(request.param)


@pytest.fixture(scope="session")
def problem_case(outcome) -> Problem:
    """The same outcome wrapped for the checks of `tests.bounds.sampler` (not named ``problem``: that is
    tests/conftest.py's fixture of problem names)."""
    return Problem.of(outcome.spec.name, outcome)
