"""The fast run of every shipped problem as a session fixture for tests/bounds (the run itself is cached
once for the whole suite, by `tests.conftest.fast_outcome`)."""

from __future__ import annotations

import pytest

from tests.conftest import by_problem, fast_outcome

from .sampler import Problem


@pytest.fixture(scope="session", params=by_problem())
def outcome(request):
    """The `Outcome` of a fast run of one shipped problem (parametrized by problem name)."""
    return fast_outcome(request.param)


@pytest.fixture(scope="session")
def problem_case(outcome) -> Problem:
    """The same outcome wrapped for the checks of `tests.bounds.sampler` (not named ``problem``: that is
    tests/conftest.py's fixture of problem names)."""
    return Problem.of(outcome.spec.name, outcome)
