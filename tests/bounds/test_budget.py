"""The branch and bound is budgeted in work, not seconds (issue 8 item 10): its result depends on the inputs
and `BBSettings` alone, not on the machine's speed or load, nor on how a batch is split over the worker
processes; the wall-clock cap is a safety net that says so when it fires; no wall-clock figure reaches a
constant's method (a certificate field). And the sampled floor is relative (issue 8 item 2)."""

from __future__ import annotations

import re

import numpy as np
import pytest

from certify.bounds import operating_set
from certify.bounds.branch_and_bound import below_floor, maximize_bound
from certify.bounds.jobs import ForkedEvaluate
from certify.bounds.rigorous import BBSettings, rigorous_constants
from certify.errors import InternalError
from certify.model import desired_trajectory, manipulator_for
from certify.spec import load_spec
from tests.conftest import ROOT, fast_outcome

from .test_lengths_sound import useless_sampled

SECONDS = re.compile(r"\d\s*(s|sec|seconds)\b")


def _model(name: str):
    spec = load_spec(ROOT / "problems" / f"{name}.yaml")
    arm = manipulator_for(spec.robot)
    tr = desired_trajectory(spec.trajectory, spec.robot.n)
    return spec, arm, tr, operating_set(spec.robot, tr)


def _problem(name: str):
    """The model and sampled constants of the fast pipeline (`estimate_constants` at Budget.fast(), seed 0),
    from the suite's one cache of it."""
    out = fast_outcome(name)
    return out.spec, out.arm, out.trajectory, operating_set(out.spec.robot, out.trajectory), out.constants


def _all_bounds(c) -> list:
    out = list(c.named().items()) + [("goal_gravity", c.goal_gravity)]
    out += [(f"{k}[{i}]", b) for k, bs in c.feedforward.items() for i, b in enumerate(bs)]
    return out


@pytest.mark.parametrize(("name", "boxes"), [("slotine-li-torque", 200_000), ("planar3-coulomb", 600)])
def test_one_or_two_worker_processes_give_bit_identical_constants(name, boxes, monkeypatch):
    """Same spec, same settings, batches evaluated in one process or split over two: the same bounds to
    the bit, the same box counts and stopping reasons. On slotine-li-torque the searches converge; on
    planar3 every search runs into the budget (sampled values that never meet the tolerance), among them
    c_u's tight evaluator, which works on flattened batches whose size depends on the split."""
    if name == "planar3-coulomb":
        spec, arm, tr, op = _model(name)
        sampled = useless_sampled(spec, arm, tr, op)
    else:
        spec, arm, tr, op, sampled = _problem(name)
    forked = []
    call = ForkedEvaluate.__call__

    def spy(self, lo, hi, tags, *rows):
        out = call(self, lo, hi, tags, *rows)
        forked.append(self.pool is not None)
        return out

    monkeypatch.setattr(ForkedEvaluate, "__call__", spy)
    runs = []
    for workers in (1, 2):
        forked.clear()
        settings = BBSettings(max_boxes=boxes, workers=workers)
        rig, stats = rigorous_constants(spec, arm, tr, op, sampled, settings=settings)
        runs.append((rig, {k: (v.bound, v.boxes, v.stopped) for k, v in stats.items()}))
        assert any(forked) == (workers == 2)  # two processes did share the batches
    (one, s1), (two, s2) = runs
    assert s1 == s2
    assert one == two  # every Bound: sampled, bound, method text, argmax, evaluations
    if name == "planar3-coulomb":
        assert all(st == "budget" and b <= boxes for _, b, st in s1.values()), s1


def test_no_wall_clock_figure_in_any_method():
    """Bound.method lands in certificate.json: boxes and gaps, never seconds (timings_s holds those)."""
    spec, arm, tr, op, sampled = _problem("slotine-li-torque")
    rig, stats = rigorous_constants(spec, arm, tr, op, sampled, settings=BBSettings(max_boxes=500, workers=1))
    for name, b in _all_bounds(rig):
        assert not SECONDS.search(b.method), (name, b.method)
    assert any("budget spent before the tolerance" in b.method for _, b in _all_bounds(rig))
    assert all(st.seconds >= 0 for st in stats.values())  # the seconds stay in the statistics


def test_the_safety_time_cap_says_so():
    """A cap that fires is reported in the result and in the method: that bound depends on the machine."""
    spec, arm, tr, op, sampled = _problem("planar2-payload")
    settings = BBSettings(max_seconds=0.0, workers=1)
    rig, stats = rigorous_constants(spec, arm, tr, op, sampled, settings=settings)
    capped = [k for k, st in stats.items() if st.stopped == "time cap"]
    assert capped  # c_u and m1 need more than their first boxes
    for k in capped:
        assert "safety time cap fired: this bound depends on the machine's speed" in rig.named()[k].method
        assert not stats[k].converged
    f = lambda lo, hi, _t: hi.max(axis=1) + (hi - lo).max(axis=1)  # noqa: E731
    res = maximize_bound(f, np.zeros((1, 1)), np.ones((1, 1)), [0], 1.0, max_seconds=0.0)
    assert res.stopped == "time cap"


@pytest.mark.parametrize("budget", [1, 2, 3, 10, 257, 1000])
def test_the_box_budget_is_exact(budget):
    """``max_boxes`` bounds the boxes evaluated (the last batch is cut to fit), and it is what stops a
    search that cannot converge."""
    f = lambda lo, hi, _t: hi.max(axis=1) + (hi - lo).max(axis=1)  # noqa: E731 (loose bound of sup x = 1)
    res = maximize_bound(f, np.zeros((1, 2)), np.ones((1, 2)), [0], 1.0, tol=1e-12, max_boxes=budget,
                         batch=64)
    assert res.boxes <= max(budget, 1) and res.boxes >= budget - 1
    assert res.stopped == "budget" and not res.converged
    assert res.bound >= 1.0


def test_the_default_budget_lives_in_bbsettings():
    """One place for the CLI to read: a box budget that converges on every shipped problem with margin (the
    hardest, planar3-coulomb's c_u, needs 37,563 boxes), and a safety cap far above a default search."""
    st = BBSettings()
    assert st.max_boxes >= 2 * 37_563 and st.max_seconds >= 1800 and st.floor


def test_the_floor_is_relative():
    """The tripwire's slack is 1e-9 of the sampled value: a constant of 1e-12 undercut by half is caught
    (an absolute 1e-9 let it through); rounding-size differences are not; 0 gets only a tiny slack."""
    assert below_floor(0.5e-12, 1e-12)
    assert not below_floor(1e-12 * (1 - 1e-10), 1e-12)
    assert not below_floor(1e6 * (1 - 1e-10), 1e6) and below_floor(1e6 * (1 - 1e-8), 1e6)
    assert below_floor(-1e-300, 0.0) and not below_floor(0.0, 0.0)
    assert below_floor(-1.0 - 1e-8, -1.0) and not below_floor(-1.0 - 1e-10, -1.0)
    f = lambda lo, hi, _t: np.full(len(lo), 0.5e-12)  # noqa: E731
    with pytest.raises(InternalError, match="soundness"):
        maximize_bound(f, np.zeros((1, 1)), np.ones((1, 1)), [0], 1e-12)
    assert maximize_bound(f, np.zeros((1, 1)), np.ones((1, 1)), [0], 1e-12, floor=False).bound == 0.5e-12
