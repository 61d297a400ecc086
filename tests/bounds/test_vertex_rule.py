"""`certify.bounds.vertex_rule`: bounds of lambda_max, lambda_min and norms of a quantity over a box from its
first-order Taylor form ``F = C + sum_j eps_j A_j + E`` (``eps in [-1, 1]^d``, ``|E| <= R`` entrywise).

Each bound must hold for every such F: checked at every vertex of the eps box and at random inner points,
with E at +-R in patterns that push the extremes (all +R, all -R, random signs, rank-one sign patterns),
by NumPy's eigvalsh / norm with a small float tolerance, and exactly (python-flint's arb at 200 bits, and
`fractions.Fraction`) on adversarial 1x1 and 2x2 cases whose vertex matrices round (cancelling slopes,
remainders far above the centre). With R = 0 and small d the bounds are tight: the largest (smallest) value
over the vertices, within 1e-9 relative. End to end: on random spatial arms, the bounds of M's, M_u's, G_u's
and dG_u's Taylor forms (`SpatialEnclosures.affine`), and c_u's stacked bound, hold the float model's
extremes over dense samples of the box at the vertex's masses.

Regressions for defects this file found: `vector_norm_upper` added ``|B_s| + R`` rounded to nearest; a vertex
that overflows dropped out of the maximum over vertices (ival reads [inf, inf] as an empty interval);
`matrix_norm_upper` of a non-finite form was 1e-150; a box with no joints (d = 0) raised.
"""

from __future__ import annotations

import itertools
import warnings
from fractions import Fraction

import ival
import numpy as np
import pytest
from flint import arb, ctx
from hypothesis import given, settings
from hypothesis import strategies as st

from certify.bounds import vertex_rule as vr
from certify.bounds.evaluators import c_u_stacked_upper
from certify.model.spatial.intervals import Taylor
from tests.model.spatial.test_intervals import _arm, _boxes, _joints, _theta

seeds = st.integers(0, 2**32 - 1)
REL = 1e-12  # NumPy's own rounding in eigvalsh / norm, relative to the matrices' scale
TIGHT = 1e-9


def _sym(a: np.ndarray) -> np.ndarray:
    return (a + np.swapaxes(a, -1, -2)) / 2


def _taylor(rng, N, W, d, F, symmetric: bool, remainder: str) -> Taylor:
    """A random Taylor form (N, W, d, *F): entries of magnitudes 10^-6..10^6 (one scale per box), slopes
    from 1e-4 to 10 times the centre's size; the remainder 0, small, comparable to the centre, or
    asymmetric."""
    scale = 10.0 ** rng.uniform(-6, 6, (N, W) + (1,) * len(F))
    C = rng.normal(size=(N, W) + F) * scale
    spread = 10.0 ** rng.uniform(-4, 1, (N, W, d) + (1,) * len(F))
    A = rng.normal(size=(N, W, d) + F) * scale[:, :, None] * spread
    R = np.abs(rng.normal(size=(N, W) + F)) * scale * {"zero": 0.0, "small": 1e-3, "large": 1.0,
                                                       "asymmetric": 0.1}[remainder]
    if symmetric:
        C, A = _sym(C), _sym(A)
        if remainder != "asymmetric":
            R = _sym(R)
    return Taylor(C, A, R)


def _eps(rng, d: int, extra: int = 4) -> np.ndarray:
    """Every vertex of [-1, 1]^d, then random inner points."""
    v = np.array(list(itertools.product((-1.0, 1.0), repeat=d))).reshape(-1, d)
    return np.concatenate([v, rng.uniform(-1, 1, (extra, d))])


def _E(rng, R: np.ndarray, symmetric: bool) -> list[np.ndarray]:
    """Remainder values at +-R: all +R, all -R, random signs, rank-one sign patterns (symmetric E with
    |E| <= min(R, R') for symmetric F)."""
    if symmetric:
        R = np.minimum(R, np.swapaxes(R, -1, -2))
    out = [R, -R]
    for _ in range(3):
        s = rng.choice([-1.0, 1.0], R.shape)
        out.append(R * (_sym(s) if symmetric else s))
        if R.ndim >= 2:
            u = rng.choice([-1.0, 1.0], R.shape[:-1])
            v = u if symmetric else rng.choice([-1.0, 1.0], R.shape[:-2] + R.shape[-1:])
            out.append(R * u[..., :, None] * v[..., None, :])
    return out


def _points(rng, T: Taylor, symmetric: bool):
    """(eps, F) pairs: F (N, W, *F) = C + eps . A + E."""
    d = T.slopes.shape[2]
    for eps in _eps(rng, d):
        lin = T.center + np.einsum("d,nwd...->nw...", eps, T.slopes)
        for E in _E(rng, T.remainder, symmetric):
            yield eps, lin + E


# ---- symmetric matrices: lambda_max, lambda_min, the 2-norm ------------------------------------------------


@settings(max_examples=50, deadline=None)
@given(seeds, st.integers(1, 4), st.integers(1, 4), st.sampled_from(["zero", "small", "large", "asymmetric"]))
def test_eigenvalue_bounds_hold_at_every_point(seed, d, n, remainder):
    rng = np.random.default_rng(seed)
    T = _taylor(rng, 2, 2, d, (n, n), True, remainder)
    hi, lo, norm = vr.lambda_max_upper(T), vr.lambda_min_lower(T), vr.sym_norm_upper(T)
    assert hi.shape == lo.shape == norm.shape == (2, 2)
    assert np.all(np.isfinite(hi)) and np.all(np.isfinite(lo)) and np.all(lo <= hi)
    tol = REL * (np.abs(T.center).max(axis=(-1, -2)) + np.abs(T.slopes).sum(axis=2).max(axis=(-1, -2))
                 + T.remainder.max(axis=(-1, -2))) * n
    for _, F in _points(rng, T, True):
        ev = np.linalg.eigvalsh(F)
        assert np.all(ev[..., -1] <= hi + tol), (ev[..., -1] - hi) / tol
        assert np.all(ev[..., 0] >= lo - tol), (lo - ev[..., 0]) / tol
        assert np.all(np.abs(ev).max(-1) <= norm + tol)


@settings(max_examples=40, deadline=None)
@given(seeds, st.integers(1, 3), st.integers(1, 4))
def test_eigenvalue_bounds_are_the_vertices_extremes_without_remainder(seed, d, n):
    """R = 0: the bounds are the largest (smallest) eigenvalue over the 2^d vertex matrices, up to 1e-9 of
    the matrices' scale (only the vertices' rounding and the proof's margin are added)."""
    rng = np.random.default_rng(seed)
    T = _taylor(rng, 2, 2, d, (n, n), True, "zero")
    V = T.center[:, :, None] + np.einsum("sd,nwd...->nws...", vr.signs(d), T.slopes)
    ev = np.linalg.eigvalsh(V)
    scale = np.abs(ev).max(axis=(-1, -2))
    top, bottom = ev[..., -1].max(-1), ev[..., 0].min(-1)
    hi, lo, norm = vr.lambda_max_upper(T), vr.lambda_min_lower(T), vr.sym_norm_upper(T)
    assert np.all(hi >= top - REL * scale) and np.all(hi - top <= TIGHT * scale), (hi - top) / scale
    assert np.all(lo <= bottom + REL * scale) and np.all(bottom - lo <= TIGHT * scale), (bottom - lo) / scale
    assert np.all(np.abs(norm - np.maximum(top, -bottom)) <= TIGHT * scale)


# ---- general matrices and vectors ------------------------------------------------------------------------


@settings(max_examples=50, deadline=None)
@given(seeds, st.integers(1, 4), st.integers(1, 4), st.integers(1, 4), st.sampled_from(["zero", "small",
                                                                                         "large"]))
def test_norm_bounds_hold_at_every_point(seed, d, m, k, remainder):
    """matrix_norm_upper (m x k matrices, the 2-norm) and vector_norm_upper (length m)."""
    rng = np.random.default_rng(seed)
    T = _taylor(rng, 2, 2, d, (m, k), False, remainder)
    bound = vr.matrix_norm_upper(T)
    assert bound.shape == (2, 2) and np.all(np.isfinite(bound))
    size = (np.abs(T.center).sum(axis=(-1, -2)) + np.abs(T.slopes).sum(axis=(2, -1, -2))
            + T.remainder.sum(axis=(-1, -2)))
    for _, F in _points(rng, T, False):
        assert np.all(np.linalg.norm(F, 2, axis=(-2, -1)) <= bound + REL * size)
    Tv = Taylor(T.center[..., 0], T.slopes[..., 0], T.remainder[..., 0])
    vbound = vr.vector_norm_upper(Tv)
    assert vbound.shape == (2, 2) and np.all(np.isfinite(vbound))
    for _, F in _points(rng, Tv, False):
        assert np.all(np.linalg.norm(F, axis=-1) <= vbound + REL * size)


@settings(max_examples=40, deadline=None)
@given(seeds, st.integers(1, 3), st.integers(1, 4), st.integers(1, 4))
def test_norm_bounds_are_the_vertices_largest_without_remainder(seed, d, m, k):
    rng = np.random.default_rng(seed)
    T = _taylor(rng, 2, 2, d, (m, k), False, "zero")
    V = T.center[:, :, None] + np.einsum("sd,nwd...->nws...", vr.signs(d), T.slopes)
    top = np.linalg.norm(V, 2, axis=(-2, -1)).max(-1)
    bound = vr.matrix_norm_upper(T)
    assert np.all(bound >= top * (1 - REL)) and np.all(bound <= top * (1 + TIGHT) + 1e-300), bound / top - 1
    vtop = np.linalg.norm(V[..., 0], axis=-1).max(-1)
    vbound = vr.vector_norm_upper(Taylor(T.center[..., 0], T.slopes[..., 0], T.remainder[..., 0]))
    assert np.all(vbound >= vtop * (1 - REL)) and np.all(vbound <= vtop * (1 + TIGHT) + 1e-300)


def test_the_sign_vectors_are_the_vertices():
    s = vr.signs(3)
    assert s.shape == (8, 3) and len({tuple(r) for r in s}) == 8 and set(np.unique(s)) == {-1.0, 1.0}


# ---- exactly, on adversarial cases ----------------------------------------------------------------------


def _adversarial(rng, n: int, d: int) -> Taylor:
    """One box, one vertex slot: slopes that cancel against the centre at some vertex (its matrix far below
    its terms, so its floating-point evaluation rounds), and remainders from far below to far above the
    centre."""
    big = 2.0 ** rng.integers(0, 40)
    A = rng.normal(size=(d, n, n)) * big
    A[0] = A[0] + 2.0 ** -rng.integers(10, 60) * rng.normal(size=(n, n))
    C = -A.sum(0) + rng.normal(size=(n, n)) * 2.0 ** rng.integers(-30, 5)
    R = np.abs(rng.normal(size=(n, n))) * 2.0 ** rng.integers(-60, 60)
    C, A, R = _sym(C), _sym(A), _sym(R)
    return Taylor(C[None, None], A[None, None], R[None, None])


def _arb_eigs(F) -> tuple[arb, arb]:
    """Exact (ball) eigenvalues of a symmetric 1x1 or 2x2 matrix of rationals."""
    q = [[arb(x.numerator) / arb(x.denominator) for x in row] for row in F]
    if len(q) == 1:
        return q[0][0], q[0][0]
    m, h = (q[0][0] + q[1][1]) / 2, (q[0][0] - q[1][1]) / 2
    r = (h * h + q[0][1] * q[0][1]).sqrt()
    return m - r, m + r


@settings(max_examples=50, deadline=None)
@given(seeds, st.integers(1, 2), st.integers(1, 3))
def test_eigenvalue_bounds_hold_exactly_on_adversarial_forms(seed, n, d):
    """At every vertex, with E at +-R (rank-one sign patterns), the exact eigenvalues of ``C + s . A + E``
    (rationals, eigenvalues in arb at 200 bits) lie within [lambda_min_lower, lambda_max_upper] and their
    size below sym_norm_upper: the vertices' own rounding is accounted for."""
    rng = np.random.default_rng(seed)
    T = _adversarial(rng, n, d)
    hi, lo, norm = (float(f(T)[0, 0]) for f in (vr.lambda_max_upper, vr.lambda_min_lower, vr.sym_norm_upper))
    C = [[Fraction(x) for x in row] for row in T.center[0, 0]]
    A = [[[Fraction(x) for x in row] for row in a] for a in T.slopes[0, 0]]
    R = [[Fraction(x) for x in row] for row in T.remainder[0, 0]]
    with ctx.workprec(200):
        for s in itertools.product((-1, 1), repeat=d):
            for u in itertools.product((-1, 1), repeat=n):
                F = [[C[i][j] + sum(s[t] * A[t][i][j] for t in range(d)) + u[i] * u[j] * R[i][j]
                      for j in range(n)] for i in range(n)]
                small, large = _arb_eigs(F)
                assert large <= arb(hi) and small >= arb(lo), (s, u, hi, lo)
                assert large <= arb(norm) and -small <= arb(norm)
                G = [[F[i][j] - 2 * u[i] * u[j] * R[i][j] for j in range(n)] for i in range(n)]
                small, large = _arb_eigs(G)
                assert large <= arb(hi) and small >= arb(lo), (s, u, "-E")


@settings(max_examples=50, deadline=None)
@given(seeds, st.integers(1, 3))
def test_matrix_norm_bound_holds_exactly_on_adversarial_forms(seed, d):
    """1x1 forms (the 2-norm is |x|): ``|c + s . a| + R`` exactly, at every vertex, is at most the bound."""
    rng = np.random.default_rng(seed)
    T = _adversarial(rng, 1, d)
    bound = Fraction(float(vr.matrix_norm_upper(T)[0, 0]))
    c, a, r = Fraction(T.center[0, 0, 0, 0]), [Fraction(x) for x in T.slopes[0, 0, :, 0, 0]], \
        Fraction(T.remainder[0, 0, 0, 0])
    for s in itertools.product((-1, 1), repeat=d):
        assert abs(c + sum(si * ai for si, ai in zip(s, a, strict=True))) + r <= bound, s


# ---- end to end: the Taylor forms of a spatial arm --------------------------------------------------------


@settings(max_examples=4, deadline=None)
@given(seeds, st.integers(2, 6), st.sampled_from(["standard", "modified"]), st.booleans())
def test_the_rule_on_an_arms_taylor_forms_holds_its_extremes(seed, n, convention, per_kg):
    """lambda_max_upper and lambda_min_lower of M's Taylor form, sym_norm_upper of M_u's, vector_norm_upper
    of G_u's, matrix_norm_upper of dG_u's and c_u's stacked bound (`c_u_stacked_upper`, every direction at
    once), over random boxes at random vertices: at least (at most) the float model's extreme over dense
    samples of the box (corners included; random unit directions for c_u) at that vertex's masses."""
    rng, arm, enc = _arm(seed, n, convention, per_kg)
    N, K = 2, 48
    verts = rng.integers(0, enc.vertex_count, (N, 2))
    forms = {}
    for q_ in ("M", "M_u"):
        lo, hi = _boxes(rng, N, len(enc.inertial_joints))
        forms[q_] = (lo, hi, enc.inertial_joints, enc.affine(q_, lo, hi, verts))
    for q_ in ("G_u", "dG_u"):
        lo, hi = _boxes(rng, N, len(enc.gravity_joints))
        forms[q_] = (lo, hi, enc.gravity_joints, enc.affine(q_, lo, hi, verts))
    lo, hi = _boxes(rng, N, len(enc.inertial_joints))
    forms["C_u"] = (lo, hi, enc.inertial_joints, None)
    bounds = {"M": (vr.lambda_max_upper(forms["M"][3]), vr.lambda_min_lower(forms["M"][3])),
              "M_u": vr.sym_norm_upper(forms["M_u"][3]), "G_u": vr.vector_norm_upper(forms["G_u"][3]),
              "dG_u": vr.matrix_norm_upper(forms["dG_u"][3]),
              "C_u": c_u_stacked_upper(enc)(lo, hi, None, verts)}  # c_u's evaluator, stacking included
    known = arm.theta_k
    for name, (lo, hi, cols, _) in forms.items():
        for i in range(N):
            q, _ = _joints(rng, arm, lo[i], hi[i], cols, K)
            for w in range(2):
                th = _theta(rng, arm, enc, int(verts[i, w]), K)
                if name == "M":
                    ev = np.linalg.eigvalsh(arm.M(q, th))
                    tol = 1e-10 * np.abs(ev).max()
                    assert ev[:, -1].max() <= bounds["M"][0][i, w] + tol, "lambda_max(M)"
                    assert ev[:, 0].min() >= bounds["M"][1][i, w] - tol, "lambda_min(M)"
                    continue
                if name == "M_u":
                    Mt = arm.M(q, th)
                    x, tol = np.linalg.norm(Mt - arm.M(q, known), 2, axis=(-2, -1)), 1e-10 * np.abs(Mt).max()
                elif name == "C_u":  # ||Vm_u(q, v)|| at random unit directions v
                    v = rng.normal(size=(K, arm.n))
                    v /= np.linalg.norm(v, axis=1, keepdims=True)
                    Vt = arm.Vm(q, v, th)
                    x = np.linalg.norm(Vt - arm.Vm(q, v, np.broadcast_to(known, th.shape)), 2, axis=(-2, -1))
                    tol = 1e-10 * np.abs(Vt).max()
                elif name == "G_u":
                    Gt = arm.G(q, th)
                    x, tol = np.linalg.norm(Gt - arm.G(q, known), axis=-1), 1e-10 * np.abs(Gt).max()
                else:
                    dt = arm.dG(q, th)
                    x, tol = np.linalg.norm(dt - arm.dG(q, known), 2, axis=(-2, -1)), 1e-10 * np.abs(dt).max()
                assert x.max() <= bounds[name][i, w] + tol, name


# ---- non-finite numbers, rounding of the last sum, boxes without joints (regressions) ---------------------


def _one(center, slopes, remainder, vector=False) -> Taylor:
    """A 1x1 matrix (or length-1 vector) form on one box, one vertex slot."""
    shape = (1, 1, 1) if vector else (1, 1, 1, 1)
    return Taylor(np.full(shape, center, float), np.asarray(slopes, float).reshape((1, 1, -1) + shape[2:]),
                  np.full(shape, remainder, float))


def test_vector_norm_upper_rounds_up_the_sum_of_magnitude_and_remainder():
    """F = 1 + 2^-52 + E, |E| <= 2^20 (one entry, no slope) can be 2^20 + 1 + 2^-52: the bound must be at
    least that, exactly. Regression: ``fl(mag + R)`` in round-to-nearest gave 2^20 + 1."""
    c, R = 1 + 2.0**-52, 2.0**20
    bound = vr.vector_norm_upper(_one(c, [0.0], R, vector=True))[0, 0]
    short = Fraction(c) + Fraction(R) - Fraction(float(bound))
    assert short <= 0, float(short)
    for rule in ("lambda_max_upper", "sym_norm_upper", "matrix_norm_upper"):  # the others, the same case
        assert Fraction(float(getattr(vr, rule)(_one(c, [0.0], R))[0, 0])) >= Fraction(c) + Fraction(R), rule


@pytest.mark.parametrize("rule", ["lambda_max_upper", "lambda_min_lower", "sym_norm_upper",
                                  "matrix_norm_upper", "vector_norm_upper"])
def test_a_vertex_that_overflows_gives_an_infinite_bound(rule):
    """F = 1e308 + 1e308 eps (1x1, or length 1, one slope), or -F for lambda_min_lower: 2e308 at eps = 1,
    beyond every double, so the only sound float bound is +-inf. Regression: the overflowing vertex was an
    empty interval to ival ([inf, inf]) and dropped out of the maximum, leaving the other vertex's 3.3e292
    (matrix_norm_upper: 1e-150)."""
    sign = -1.0 if rule == "lambda_min_lower" else 1.0
    T = _one(sign * 1e308, [sign * 1e308], 0.0, vector=rule == "vector_norm_upper")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        bound = getattr(vr, rule)(T)[0, 0]
    assert bound == (-np.inf if rule == "lambda_min_lower" else np.inf), bound


@pytest.mark.parametrize("where", ["center", "slopes", "remainder"])
def test_a_non_finite_form_gives_infinite_bounds(where):
    """A 1x1 form (or length-1 vector) with an inf centre, a nan slope or an inf remainder: every rule says
    +-inf (ival reads [inf, inf] and [nan, nan] as empty intervals: a non-finite number that got through as
    a number would drop out of an interval sum; regression: matrix_norm_upper returned 1e-150)."""
    c, s, r = {"center": (np.inf, 0.0, 0.0), "slopes": (1.0, np.nan, 0.0),
               "remainder": (1.0, 0.0, np.inf)}[where]
    T = _one(c, [s], r)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        for rule in ("lambda_max_upper", "sym_norm_upper", "matrix_norm_upper"):
            assert getattr(vr, rule)(T)[0, 0] == np.inf, rule
        assert vr.lambda_min_lower(T)[0, 0] == -np.inf
        assert vr.vector_norm_upper(_one(c, [s], r, vector=True))[0, 0] == np.inf


def test_a_box_without_joints_is_its_centre():
    """d = 0 (M of a one-joint arm: M ignores q_1, so its box has no joint): one vertex, the centre.
    Regression: ``signs(0)`` raised (reshape(-1, 0) of an empty array)."""
    assert vr.signs(0).shape == (1, 0)
    T = Taylor(np.full((1, 1, 2, 2), 2.0) * np.eye(2), np.zeros((1, 1, 0, 2, 2)), np.zeros((1, 1, 2, 2)))
    assert 2.0 <= vr.lambda_max_upper(T)[0, 0] <= 2.0 * (1 + TIGHT)
    assert 2.0 * (1 - TIGHT) <= vr.lambda_min_lower(T)[0, 0] <= 2.0
    assert 2.0 <= vr.matrix_norm_upper(T)[0, 0] <= 2.0 * (1 + TIGHT)
    v = vr.vector_norm_upper(Taylor(T.center[..., 0], T.slopes[..., 0], T.remainder[..., 0]))[0, 0]
    assert 2.0 <= v <= 2.0 * (1 + TIGHT)  # the column (2, 0)


def test_verified_bounds_of_an_interval_with_an_infinite_end_are_infinite():
    """`certify.bounds.verified` on intervals with a non-finite end (what `AffineForm.interval` returns for a
    non-finite form): no finite bound (ival reads [inf, inf] as empty; found: lambda_bounds gave +-1e-300)."""
    from certify.bounds.verified import lambda_bounds, norm_upper, sym_norm_upper, vector_norm_upper

    A = ival.Interval(np.array([[[1.0, 0.0], [0.0, 1.0]]]), np.array([[[1.0, np.inf], [np.inf, 1.0]]]))
    lo, hi = lambda_bounds(A)
    assert lo[0] == -np.inf and hi[0] == np.inf
    assert norm_upper(A)[0] == np.inf and sym_norm_upper(A)[0] == np.inf
    assert vector_norm_upper([ival.Interval(np.array([1.0]), np.array([np.inf]))])[0] == np.inf
    B = ival.Interval(np.array([[[1.0, 0.0], [0.0, 1.0]]]), np.array([[[1.0, 0.5], [0.5, 1.0]]]))
    assert lambda_bounds(B)[1][0] >= 1.5 and np.isfinite(norm_upper(B)[0])


def test_c_u_s_stacked_bound_is_sharp_at_points_of_the_shipped_puma():
    """On point boxes of the PUMA 560 (six joints, masses uncertain) c_u's stacked bound is at least the
    float ``||[C_1 ... C_n]||`` at every parameter corner of its vertex and at most 10 % above the largest
    (measured 0.7-3 %: what the mass symbols folded into the remainder cost): a bound too small or too loose
    by more than that fails here, where dense samples over wide boxes could not tell."""
    from certify.model import manipulator_for
    from certify.spec import load_spec
    from tests.model.spatial.test_intervals import PUMA

    arm = manipulator_for(load_spec(PUMA).robot)
    enc = arm.enclosures()
    n, cols, box = arm.n, list(enc.inertial_joints), arm.box
    rng = np.random.default_rng(5)
    q = np.zeros((2, n))
    q[:, cols] = rng.uniform(-1.5, 1.5, (2, len(cols)))
    bound = c_u_stacked_upper(enc)(q[:, cols], q[:, cols], None)  # (2, V)
    for i in range(2):
        best = np.zeros(enc.vertex_count)
        for _ in range(16):
            corner = np.where(rng.random(box.size) < 0.5, box.lo, box.hi)
            for v in range(enc.vertex_count):
                th = corner.copy()
                for b, part in enumerate(enc.vertices.enumerated):
                    idx = arm.parts[part].mass
                    th[idx] = box.hi[idx] if (v >> b) & 1 else box.lo[idx]
                C = [arm.Vm(q[i], e, th) - arm.Vm(q[i], e, arm.theta_k) for e in np.eye(n)]
                best[v] = max(best[v], np.linalg.norm(np.concatenate([c.T for c in C]), 2))
        assert np.all(best <= bound[i] * (1 + 1e-12)), (bound[i], best)
        assert np.all(bound[i] <= 1.10 * best), bound[i] / best
