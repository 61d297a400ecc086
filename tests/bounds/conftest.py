"""The fast run of every shipped problem as a session fixture for tests/bounds (the run itself is cached
once for the whole suite, by `tests.conftest.fast_outcome`)."""

from __future__ import annotations

import dataclasses
import json

import pytest

from tests.conftest import ROOT, SPATIAL, by_problem, fast_outcome

from .sampler import Problem


@pytest.fixture(scope="session", params=by_problem())
def outcome(request):
    """The `Outcome` of a fast run of one shipped problem (parametrized by problem name)."""
    return fast_outcome(request.param)


@pytest.fixture(scope="session")
def problem_case(outcome) -> Problem:
    """The same outcome wrapped for the checks of `tests.bounds.sampler` (not named ``problem``: that is
    tests/conftest.py's fixture of problem names)."""
    P = Problem.of(outcome.spec.name, outcome)
    return P.with_constants(**_committed_bounds(P)) if P.name in SPATIAL else P


def _committed_bounds(P: Problem) -> dict:
    """A spatial arm's fast run samples its box thinly (hypothesis finds states 2 % past the UR5's sampled
    L_g, 4,000 seeded ones 19 % past its c'_u): the checks hold the rigorous bounds of its committed
    certificate instead (reports/NAME/certificate.json: the same spec, kept fresh by
    tests/test_reports_fresh.py), the fast run's samples kept as they are."""
    committed = json.loads((ROOT / "reports" / P.name / "certificate.json").read_text())["constants"]
    out = {}
    for name, b in P.constants.named().items():
        c = committed[name]
        assert c["rigorous"], (P.name, name)
        out[name] = dataclasses.replace(b, bound=float(c["bound"]), rigorous=True)
    return out
