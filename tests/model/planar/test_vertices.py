"""The parameter vertices of an uncertain centre of mass span a set containing every body of the box.

Checked against an independent oracle: a linear program (scipy's HiGHS) finds convex weights on the vertices
that reproduce a physical body, pi = (m, m cx, m cy, I + m |c|^2), drawn anywhere in the box. The check can
fail: without the tangents' vertex the chord alone misses the bodies inside the box.
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import linprog

from certify.model.planar.vertices import com_polytope, com_vertices


def _distance(points: np.ndarray, x: np.ndarray) -> float:
    """The least max-norm distance from x to a convex combination of the rows of points (a linear program:
    minimise t with |points' w - x| <= t, w >= 0, sum w = 1)."""
    k, d = points.shape
    c = np.zeros(k + 1)
    c[-1] = 1.0
    t = -np.ones((d, 1))
    A_ub = np.vstack([np.hstack([points.T, t]), np.hstack([-points.T, t])])
    b_ub = np.concatenate([x, -x])
    A_eq = np.hstack([np.ones((1, k)), np.zeros((1, 1))])
    res = linprog(c, A_ub=A_ub, b_ub=b_ub, A_eq=A_eq, b_eq=[1.0], bounds=[(0, None)] * (k + 1),
                  method="highs")
    assert res.status == 0, res.message
    return float(res.fun)


def _in_hull(points: np.ndarray, x: np.ndarray, slack: float) -> bool:
    return _distance(points, x) <= slack


def _range(lo, width):
    a = Fraction(lo).limit_denominator(1000)
    return a, a + Fraction(width).limit_denominator(1000)


ends = st.tuples(st.floats(-1.0, 1.0), st.floats(0.0, 0.5))
unit = st.floats(0.0, 1.0)


@settings(max_examples=150, deadline=None)
@given(ends, ends, ends, ends, unit, unit, unit, unit)
def test_every_body_of_the_box_is_in_the_vertices_hull(m, cx, cy, I, tm, tx, ty, ti):
    m = _range(abs(m[0]) + 0.1, m[1])
    I = _range(abs(I[0]), I[1])
    cx, cy = _range(*cx), _range(*cy)
    pick = lambda r, t: float(r[0]) + t * float(r[1] - r[0])  # noqa: E731
    mm, x, y, ii = pick(m, tm), pick(cx, tx), pick(cy, ty), pick(I, ti)
    body = np.array([mm, mm * x, mm * y, ii + mm * (x * x + y * y)])
    pts = np.array([[float(v.inf) for v in vert] for vert in com_vertices(m, cx, cy, I)])
    assert _in_hull(pts, body, 1e-9 * (1 + np.abs(body).max()))


@settings(max_examples=100, deadline=None)
@given(ends, ends, unit, unit)
def test_the_polytope_contains_the_paraboloid_over_the_box(cx, cy, tx, ty):
    cx, cy = _range(*cx), _range(*cy)
    lower, upper = com_polytope(cx, cy)
    pts = np.array([[float(v) for v in p] for p in dict.fromkeys(lower + upper)])
    x = float(cx[0]) + tx * float(cx[1] - cx[0])
    y = float(cy[0]) + ty * float(cy[1] - cy[0])
    assert _in_hull(pts, np.array([x, y, x * x + y * y]), 1e-12)


def test_the_check_can_fail_without_the_tangents_vertex():
    cx, cy = (Fraction(1, 10), Fraction(3, 10)), (Fraction(0), Fraction(0))
    lower, upper = com_polytope(cx, cy)
    chord = np.array([[float(v) for v in p] for p in upper])  # the ends only: the chord
    x = 0.2
    assert _distance(chord, np.array([x, 0.0, x * x])) > 1e-3  # the chord is (b - a)^2 / 4 = 0.01 above
    assert _in_hull(np.array([[float(v) for v in p] for p in lower]), np.array([x, 0.0, x * x]), 1e-12)


def test_a_length_vertex_is_the_affine_extension_of_M_in_l_and_l_squared():
    """M is affine in (l, s = l^2): at the triangle's third vertex ((a + b)/2, a b) it must equal the affine
    extension of the true M, 2 M(m) - (M(a) + M(b)) / 2 (M quadratic in l), which the float dynamics give
    independently of the interval face's shift. The check can fail: without the shift the vertex is M(m)."""
    from certify.model import manipulator_for
    from certify.spec import parse_spec

    spec = parse_spec("""
name: lengths
robot:
  kind: planar
  gravity: 9.81
  links:
    - {length: [0.45, 0.55], mass: 2.0, com: 0.25, inertia: 0.04}
    - {length: 0.4, mass: 1.5, com: 0.2, inertia: 0.02}
  payload: {mass: 0.5}
trajectory: {kind: sinusoid, amplitude: [0.5, 0.5], omega: [1.0, 1.0]}
controller: {alpha: 2.0, Kp: [[100, 0], [0, 100]], Kv: [[20, 0], [0, 20]]}
""")
    arm = manipulator_for(spec.robot)
    enc = arm.enclosures()
    assert enc.vertex_blocks["M"] == 3 and enc.vertex_count == 3
    q2 = 0.7
    M = enc.M(np.array([[q2]]), np.array([[q2]]))[0]  # (3, 2, 2): l = a, b, and the third vertex

    def true(l1):
        th = arm.theta_k.copy()
        th[0] = l1
        return arm.M(np.array([0.3, q2]), th)

    a, b = 0.45, 0.55
    expected = [true(a), true(b), 2 * true((a + b) / 2) - (true(a) + true(b)) / 2]
    for v, e in enumerate(expected):
        assert np.all(M.inf[v] - 1e-12 <= e) and np.all(e <= M.sup[v] + 1e-12), (v, e, M.inf[v], M.sup[v])
    assert not np.allclose(expected[2], true((a + b) / 2), atol=1e-6)  # the shift is not negligible here
