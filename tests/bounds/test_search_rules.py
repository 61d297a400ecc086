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
