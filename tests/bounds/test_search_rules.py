"""Two rules of the branch and bound: the per-vertex search (vertices dropped box by box once they cannot
carry the sup) gives the result of evaluating every vertex everywhere, the same bound, boxes and stopping
reason; and a search that stops short says whether more boxes would move its bound.

The oracle is the search without a vertex axis over the maximum across vertices, on synthetic functions
``f_v(x) = w_v sin(x + a_v)`` bounded over a box by their value at its centre plus ``|w_v|`` times the
half-width (a Lipschitz enclosure); sampled = the true maximum, taken on a fine grid.
"""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from certify.bounds.branch_and_bound import _columns, maximize_bound


def _family(a: np.ndarray, w: np.ndarray):
    def per_vertex(lo, hi, _t, cols):
        c, r = (lo[:, 0] + hi[:, 0]) / 2, (hi[:, 0] - lo[:, 0]) / 2
        return w[cols] * np.sin(c[:, None] + a[cols]) + np.abs(w[cols]) * r[:, None]

    def whole(lo, hi, t):
        V = len(a)
        return per_vertex(lo, hi, t, np.broadcast_to(np.arange(V), (len(lo), V))).max(axis=1)

    return per_vertex, whole


@settings(max_examples=40, deadline=None)
@given(st.lists(st.tuples(st.floats(-3, 3), st.floats(0.1, 2.0)), min_size=1, max_size=12),
       st.sampled_from([1e-2, 1e-3]), st.sampled_from([64, 4000]))
def test_the_per_vertex_search_is_the_whole_search(params, tol, budget):
    a = np.array([p[0] for p in params])
    w = np.array([p[1] for p in params])
    x = np.linspace(-2.0, 2.0, 200_001)
    sampled = float((w[:, None] * np.sin(x[None, :] + a[:, None])).max())
    per_vertex, whole = _family(a, w)
    lo, hi = np.array([[-2.0]]), np.array([[2.0]])
    one = maximize_bound(whole, lo, hi, [0], sampled, tol=tol, max_boxes=budget, batch=16)
    two = maximize_bound(per_vertex, lo, hi, [0], sampled, vertices=len(a), tol=tol, max_boxes=budget,
                         batch=16)
    assert (two.bound, two.boxes, two.stopped) == (one.bound, one.boxes, one.stopped)
    assert two.bound >= sampled


def test_columns_are_the_live_vertices_padded_by_a_live_one():
    live = np.array([[True, False, True, False], [False, False, False, True], [True, True, True, True]])
    cols = _columns(live)
    assert cols.shape == (3, 4)
    for row, c in zip(live, cols, strict=True):
        assert set(c.tolist()) == set(np.nonzero(row)[0].tolist())


def _lipschitz(slack: float):
    """Bounds of sin over a box: the value at its centre plus the half-width, plus a fixed ``slack``."""
    def f(lo, hi, _t):
        c, r = (lo[:, 0] + hi[:, 0]) / 2, (hi[:, 0] - lo[:, 0]) / 2
        return np.sin(c) + r + slack
    return f


def test_a_search_short_of_its_budget_says_whether_more_boxes_would_help():
    """A bound held by a fixed slack is reported as stalled (no larger budget suggested); one still closing
    its gap when the budget ends says that a larger budget would move it."""
    lo, hi = np.array([[-2.0]]), np.array([[2.0]])
    stalled = maximize_bound(_lipschitz(0.05), lo, hi, [0], 1.0, tol=1e-3, max_boxes=2000, batch=8,
                             names=["q2"])
    assert stalled.stopped == "budget" and "stalled" in stalled.diagnosis and "q2" in stalled.diagnosis
    assert "barely" in stalled.diagnosis
    moving = maximize_bound(_lipschitz(0.0), lo, hi, [0], 1.0, tol=1e-9, max_boxes=40, batch=2, names=["q2"])
    assert moving.stopped == "budget" and "still improving" in moving.diagnosis
    done = maximize_bound(_lipschitz(0.0), lo, hi, [0], 1.0, tol=1e-2)
    assert done.converged and done.diagnosis == ""


def test_split_weights_choose_the_dimension_that_is_halved():
    """A dimension's relative width counts times its split weight: with weight 1/8 on the second of two
    equally wide dimensions, it is halved only once the first is at most 1/8 of it (without weights the
    check fails at the second split); with or without weights the bound is valid (the rule changes the
    work, never the soundness)."""

    def f(lo, hi, _t):  # sin(3 x) + sin(y) over boxes, Lipschitz 3 and 1
        c, r = (lo + hi) / 2, (hi - lo) / 2
        return np.sin(3 * c[:, 0]) + 3 * r[:, 0] + np.sin(c[:, 1]) + r[:, 1]

    seen = []

    def record(lo, hi, t):
        seen.append(hi - lo)
        return f(lo, hi, t)

    lo, hi = np.zeros((1, 2)), np.full((1, 2), 2.0)
    res = maximize_bound(record, lo, hi, [0], 1.9, tol=0.001, max_boxes=400, floor=False, batch=8,
                         split_weights=np.array([1.0, 0.125]))
    widths = np.vstack(seen)
    # dyadic widths: a split of the second needs w0 < w1 / 8, so w0 <= w1 / 16 = (its half) / 8 after it
    assert np.all((widths[:, 1] >= 2.0 - 1e-12) | (widths[:, 0] <= widths[:, 1] / 8 + 1e-12))
    assert np.any(widths[:, 1] < 2.0), "the second dimension was never split"
    plain = maximize_bound(f, lo, hi, [0], 1.9, tol=0.001, max_boxes=400, floor=False, batch=8)
    true = max(np.sin(3 * x) for x in np.linspace(0, 2, 20001)) + 1.0
    assert res.bound >= true - 1e-12 and plain.bound >= true - 1e-12


def test_c_u_refines_by_the_known_value_without_moving_its_bound():
    """c_u's tight form skips entries that cannot hold their vertex above the sampled value: the search's
    bound is the same with and without that rule, on fewer tight evaluations."""
    from certify.bounds.evaluators import c_u_upper
    from certify.bounds.rigorous import _starting_boxes
    from tests.bounds.test_mirror import _arm

    arm = _arm(np.random.default_rng(7), 3)
    enc = arm.enclosures()
    tight = enc.tight_forms()
    calls: list[int] = []
    original = type(tight).Vm_u_norm_upper

    def counted(self, qlo, qhi, box, vertex, x):
        calls.append(len(box))
        return original(self, qlo, qhi, box, vertex, x)

    type(tight).Vm_u_norm_upper = counted
    try:
        lo, hi, faces = _starting_boxes(enc, np.tile([-np.pi, np.pi], (3, 1)))["faces_half"]
        rng = np.random.default_rng(0)  # a value c_u reaches: the best of random states and parameters
        q, v = rng.uniform(-np.pi, np.pi, (4000, 3)), rng.normal(size=(4000, 3))
        v /= np.linalg.norm(v, axis=1, keepdims=True)
        th = rng.uniform(arm.box.lo, arm.box.hi, (4000, arm.box.size))
        known = float(np.linalg.norm(arm.Vm(q, v, th) - arm.Vm(q, v, arm.theta_k), 2, axis=(-2, -1)).max())
        bounds, work = [], []
        for k in (-np.inf, known):
            calls.clear()
            ev = c_u_upper(enc, tight, known=k)
            bounds.append(maximize_bound(ev, lo, hi, faces, known, vertices=ev.vertices, max_boxes=400,
                                         floor=False, split_weights=ev.split_weights).bound)
            work.append(sum(calls))
    finally:
        type(tight).Vm_u_norm_upper = original
    assert bounds[0] == bounds[1]
    assert work[1] < work[0], work
