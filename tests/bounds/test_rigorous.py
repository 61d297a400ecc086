"""The rigorous layer: interval regressors against python-flint (arb), verified eigenvalue bounds, branch and
bound soundness, and rigorous constants on the safe side of dense samples (MATH.md section 2)."""

from __future__ import annotations

import dataclasses

import ival
import numpy as np
import pytest
from flint import arb
from hypothesis import given, settings
from hypothesis import strategies as st

from certify.bounds.branch_and_bound import maximize_bound
from certify.bounds.regressor import Backend, M_coefficients, angle_tables, dM_coefficients
from certify.bounds.rigorous import IntervalArm, _combine, parameter_vertices
from certify.bounds.verified import interval, lambda_bounds, norm_upper
from certify.errors import InternalError
from certify.model.parameters import ParameterBox
from certify.model.planar import PlanarArm
from tests.conftest import ROOT

ARB = Backend(lambda x: x.cos(), lambda x: x.sin(), lambda x: arb(x))
IV = Backend(ival.cos, ival.sin, lambda x: ival.Interval(float(x), float(x)))


def _flat(nested):
    if isinstance(nested, list):
        return [e for x in nested for e in _flat(x)]
    return [nested]


@pytest.mark.parametrize("seed", range(6))
def test_interval_regressor_contains_arb_and_is_as_tight(seed):
    """Every ival enclosure over a random box contains arb's values at points of the box, and its width is
    within 1 % (+ rounding) of arb's enclosure of the same expression over the same box."""
    rng = np.random.default_rng(seed)
    n = 3
    lo = rng.uniform(-3, 3, n)
    hi = lo + rng.uniform(0, 0.5, n)
    L = [float(x) for x in rng.uniform(0.2, 1.5, n)]
    q_iv = [ival.Interval(np.array([lo[i]]), np.array([hi[i]])) for i in range(n)]
    q_arb = [arb(lo[i]).union(arb(hi[i])) for i in range(n)]
    Liv = [ival.Interval(np.array([x]), np.array([x])) for x in L]
    for coeffs in (M_coefficients, dM_coefficients):
        yi = _flat(coeffs(*angle_tables(q_iv, IV), Liv, IV))
        ya = _flat(coeffs(*angle_tables(q_arb, ARB), [arb(x) for x in L], ARB))
        for k in range(5):
            qp = rng.uniform(lo, hi)
            yp = _flat(coeffs(*angle_tables([arb(x) for x in qp], ARB), [arb(x) for x in L], ARB))
            for a, p in zip(yi, yp):
                assert float(np.min(a.inf)) <= float(p.lower()) + 1e-15 and float(p.upper()) <= float(np.max(a.sup)) + 1e-15
        for a, b in zip(yi, ya):
            wi = float(np.max(a.sup) - np.min(a.inf))
            wa = float(b.upper() - b.lower())
            assert wi <= 1.01 * wa + 1e-12


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 10_000), st.integers(1, 4), st.floats(0.0, 0.3))
def test_lambda_bounds_enclose_every_member(seed, n, spread):
    rng = np.random.default_rng(seed)
    X = rng.normal(size=(50, n, n))
    A = X @ np.swapaxes(X, -1, -2)
    R = spread * np.abs(rng.normal(size=(50, n, n)))
    R = (R + np.swapaxes(R, -1, -2)) / 2
    lo, hi = lambda_bounds(interval(A - R, A + R))
    for _ in range(5):
        E = rng.uniform(-1, 1, (50, n, n)) * R
        ev = np.linalg.eigvalsh(A + (E + np.swapaxes(E, -1, -2)) / 2)
        assert np.all(lo <= ev[:, 0]) and np.all(ev[:, -1] <= hi)
        B = A + E  # not symmetric: the general norm bound
        assert np.all(np.linalg.norm(B, 2, axis=(1, 2)) <= norm_upper(interval(A - R, A + R)))


def test_branch_and_bound_refuses_a_bound_below_the_sample():
    with pytest.raises(InternalError, match="soundness"):
        maximize_bound(lambda lo, hi, t: np.zeros(len(lo)), np.zeros((1, 1)), np.ones((1, 1)), [0], 1.0)


def test_branch_and_bound_converges_on_a_known_function():
    f = lambda lo, hi, t: (ival.sin(ival.Interval(lo[:, 0].copy(), hi[:, 0].copy())) * 2.0).sup  # noqa: E731
    res = maximize_bound(f, np.array([[0.0]]), np.array([[3.0]]), [0], 2 * np.sin(np.pi / 2), tol=1e-4)
    assert res.converged and 2.0 <= res.bound <= 2.0 * (1 + 1e-4) + 1e-12


def _random_arm(rng, n, uncertain_com=False):
    P = 6 * n + 2
    nom = np.concatenate([rng.uniform(0.3, 1.2, n), rng.uniform(0.5, 2, n), rng.uniform(0.1, 0.6, n),
                          rng.uniform(-0.1, 0.1, n), rng.uniform(0.01, 0.1, n), [0.5, 9.81], np.zeros(n)])
    lo, hi = nom.copy(), nom.copy()
    sl = slice(n, 2 * n)
    lo[sl], hi[sl] = nom[sl] * 0.8, nom[sl] * 1.2
    lo[5 * n], hi[5 * n] = 0.0, 1.0
    if uncertain_com:
        lo[2 * n:3 * n], hi[2 * n:3 * n] = nom[2 * n:3 * n] - 0.05, nom[2 * n:3 * n] + 0.05
    from fractions import Fraction

    box = ParameterBox(n, tuple(map(str, range(P))), lo, hi, nom, tuple(map(Fraction, lo)), tuple(map(Fraction, hi)))
    return PlanarArm(box)


@settings(max_examples=15, deadline=None)
@given(st.integers(0, 10_000), st.integers(1, 3), st.booleans())
def test_vertex_enclosure_is_on_the_safe_side_of_random_parameters(seed, n, uncertain_com):
    """M_u over a joint box at the parameter vertices bounds ||M(q, theta) - M(q, theta_k)|| for random
    theta inside the box and q inside the joint box: the convexity argument of `certify.bounds.rigorous`."""
    from certify.bounds.verified import sym_norm_upper

    rng = np.random.default_rng(seed)
    arm = _random_arm(rng, n, uncertain_com)
    ia = IntervalArm(arm)
    qlo = rng.uniform(-3, 3, (1, max(n - 1, 0)))
    qhi = qlo + 0.3
    ub = float(sym_norm_upper(_combine(ia.M_Y(qlo, qhi, list(range(1, n))), ia.dpi)).max())
    lam_lo, lam_hi = lambda_bounds(_combine(ia.M_Y(qlo, qhi, list(range(1, n))), ia.pv.pi))
    b = arm.box
    for _ in range(200):
        th = rng.uniform(b.lo, b.hi)
        q = np.concatenate([[rng.uniform(-3, 3)], rng.uniform(qlo[0], qhi[0])])
        Mu = arm.M(q, th) - arm.M(q, arm.theta_k)
        assert np.linalg.norm(Mu, 2) <= ub * (1 + 1e-12)
        ev = np.linalg.eigvalsh(arm.M(q, th))
        assert lam_lo.min() <= ev[0] and ev[-1] <= lam_hi.max()


def test_parameter_vertices_enclose_the_decimals():
    from certify.spec import load_spec
    from fractions import Fraction

    spec = load_spec(ROOT / "problems" / "slotine-li-2link.yaml")
    from certify.model import parameter_box

    pv = parameter_vertices(PlanarArm(parameter_box(spec.robot)))
    # link 2: com 0.5196 (not a double), mass in [1.5, 2.5]: hx = m cx at the vertices, enclosing exact values
    hx = [(float(pv.pi.inf[v, 1, 1]), float(pv.pi.sup[v, 1, 1])) for v in range(pv.pi.shape[0])]
    exact = {Fraction(3, 2) * Fraction("0.5196"), Fraction(5, 2) * Fraction("0.5196")}
    for e in exact:
        assert any(Fraction(lo) <= e <= Fraction(hi) for lo, hi in hx)


def test_rigorous_constants_bound_the_samples_on_every_problem(problem):
    """bound >= sampled for every sup (<= for m1), every constant rigorous, gaps reported."""
    from certify.bounds import Budget, estimate_constants, operating_set
    from certify.bounds.rigorous import BBSettings, rigorous_constants
    from certify.model import desired_trajectory, parameter_box
    from certify.spec import load_spec

    spec = load_spec(ROOT / "problems" / f"{problem}.yaml")
    arm = PlanarArm(parameter_box(spec.robot))
    tr = desired_trajectory(spec.trajectory, spec.robot.n)
    op = operating_set(spec.robot, tr)
    sampled = estimate_constants(spec, arm, tr, op, budget=Budget.fast())
    rig, stats = rigorous_constants(spec, arm, tr, op, sampled, settings=BBSettings(max_boxes=3_000))
    assert rig.rigorous
    for name, b in rig.named().items():
        if name == "m1":
            assert b.bound <= b.sampled
        else:
            assert b.bound >= b.sampled, name
    # a deliberately shrunk bound is not rigorous any more: the rigorous layer would have refused it
    with pytest.raises(InternalError):
        maximize_bound(lambda lo, hi, t: np.full(len(lo), 0.9 * rig.m3.bound), np.zeros((1, 1)), np.ones((1, 1)),
                       [0], rig.m3.bound)
    assert dataclasses.replace(rig, m3=dataclasses.replace(rig.m3, rigorous=False)).rigorous is False


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 10_000), st.integers(2, 4), st.floats(0.001, 1.0))
def test_jensen_factor_bounds_the_normalisation_on_face_patches(seed, n, width):
    """sum_j lam_j ||x_j|| / ||sum_j lam_j x_j|| <= the Jensen factor, for random patches and weights; and
    the corner-normalised c_u bound holds for random unit directions of the patch (convexity, homogeneity)."""
    import itertools

    from certify.bounds.rigorous import _corner_norm_lower, _jensen

    rng = np.random.default_rng(seed)
    m = n - 1
    plo = rng.uniform(-1, 1 - width, (1, m))
    phi = plo + width
    corners = np.array(list(itertools.product([0, 1], repeat=m)), float)
    X = np.concatenate([np.ones((len(corners), 1)), plo + corners * (phi - plo)], axis=1)[None]
    J = _jensen(plo, phi)[0]
    xl = _corner_norm_lower(X)[0]
    A = rng.normal(size=(n, n, n))  # a random linear map v -> Vm(v) = sum_i A_i v_i
    f = lambda v: np.linalg.norm(np.tensordot(v, A, axes=1), 2)  # noqa: E731
    top = max(f(x) / l for x, l in zip(X[0], xl))
    for _ in range(50):
        lam = rng.dirichlet(np.ones(len(corners)))
        x = lam @ X[0]
        assert (lam * np.linalg.norm(X[0], axis=1)).sum() / np.linalg.norm(x) <= J * (1 + 1e-12)
        assert f(x / np.linalg.norm(x)) <= top * J * (1 + 1e-12)


def test_tight_coriolis_norm_encloses_the_matrices_it_bounds():
    """The rotated, mean-value bound on ||Vm_u(q, x)|| covers the norm at random joint angles of each box
    (parameter vertex and direction fixed), on the three-link problem."""
    from certify.bounds.rigorous import TrigBasisVmNorm
    from certify.model import parameter_box
    from certify.spec import load_spec

    spec = load_spec(ROOT / "problems" / "planar3-coulomb.yaml")
    arm = PlanarArm(parameter_box(spec.robot))
    ia = IntervalArm(arm)
    tvn = TrigBasisVmNorm(ia, ia.dpi)
    rng = np.random.default_rng(3)
    M = 64
    qlo = rng.uniform(-2.5, 2.3, (M, 2))
    qhi = qlo + rng.uniform(0.001, 0.3, (M, 2))
    v = rng.integers(0, ia.dpi.shape[0], M)
    x = rng.normal(size=(M, 3))
    bq = tvn.basis(qlo, qhi, [1, 2])
    qc = (qlo + qhi) / 2
    b0 = tvn.basis(qc, qc, [1, 2])
    half = (qhi - qlo) / 2 * (1 + 1e-12)
    ub = tvn.norm_upper(v, x, bq, (b0, half, tvn.derivative_maps([1, 2])))
    # the vertex's parameters in theta-space are not unique (pi-hull); compare in pi-space via the regressor:
    # Vm_u(q, x) = sum_i c_i(q, dpi_v) x_i, evaluated in floats at random q in the box
    from certify.bounds.regressor import Backend, angle_tables, dM_coefficients

    fb = Backend(np.cos, np.sin, lambda z: np.float64(z))
    L = [float(l.inf) for l in ia.pv.lengths]
    dpi = (ia.dpi.inf + ia.dpi.sup) / 2
    for m in range(M):
        for _ in range(10):
            q = np.concatenate([[0.0], rng.uniform(qlo[m], qhi[m])])
            dY = np.array(dM_coefficients(*angle_tables(list(q), fb), L, fb))  # (link, p, j, k, l)
            dM = np.einsum("lp,lpjkm->jkm", dpi[v[m]], dY)
            c = 0.5 * (np.einsum("ikj->ijk", dM) + np.einsum("jki->ijk", dM) - np.einsum("kij->ijk", dM))
            Vm = np.einsum("ijk,i->kj", c, x[m])
            assert np.linalg.norm(Vm, 2) <= ub[m] * (1 + 1e-9) + 1e-12


def test_forked_batches_give_the_in_process_bound():
    """Splitting each batch over forked workers changes where boxes are evaluated, never the result."""
    from certify.bounds.rigorous import _ForkedEvaluate

    def f(lo, hi, _t):  # an interval bound of sum sin(3 x_i) over each box (Lipschitz 3 per coordinate)
        mid, rad = (lo + hi) / 2, (hi - lo) / 2
        return np.sin(3 * mid).sum(axis=1) + 3 * rad.sum(axis=1)

    lo, hi = -np.ones((1, 3)), np.ones((1, 3))
    sampled = 3.0 * np.sin(3 * 0.5236)  # near the maximiser x_i = pi/6
    one = maximize_bound(f, lo, hi, [0], sampled, tol=1e-3, max_seconds=20)
    with _ForkedEvaluate(f, 2) as g:
        two = maximize_bound(g, lo, hi, [0], sampled, tol=1e-3, max_seconds=20)
        assert g.pool is not None  # the batches were large enough to be split
    assert g.pool is None  # and the workers are gone
    assert (two.bound, two.boxes, two.converged) == (one.bound, one.boxes, one.converged)


def test_c_u_prime_takes_c_u_bound_only_when_it_is_proven():
    """c'_u <= c_u: a capped search keeps the smaller of its own bound and c_u's, and a cap below the
    sampled value (an unsound c_u) is refused, not used."""
    from certify.bounds.constants import Bound
    from certify.bounds.rigorous import BBSettings, _Job

    def f(lo, hi, _t):
        return hi.max(axis=1) + (hi - lo).max(axis=1)  # a loose bound of sup x = 1 over [0, 1]

    job = _Job("c_u_prime", f, np.zeros((1, 1)), np.ones((1, 1)), [0], Bound(1.0, 1.0, False, ""), 1.0,
               BBSettings(tol=1e-9, max_boxes=3, workers=1))
    own = job().bound
    assert own > 1.1 and not job().converged  # the budget stops it short
    assert job(cap=1.1).bound == 1.1 and job(cap=5.0).bound == own
    assert job(cap=1.0).converged  # a cap at the sampled value meets the tolerance
    assert job(cap=1.0).boxes == 0  # ... so no search runs at all
    with pytest.raises(InternalError, match="soundness"):
        job(cap=0.5)


def test_branch_and_bound_reports_progress_on_the_safe_side():
    """Progress reports carry bounds that only come down and never go below the sampled value."""
    seen = []
    f = lambda lo, hi, _t: np.sin(3 * (lo + hi) / 2).sum(axis=1) + 1.5 * (hi - lo).sum(axis=1)  # noqa: E731
    res = maximize_bound(f, -np.ones((1, 2)), np.ones((1, 2)), [0], 2 * np.sin(1.5), tol=1e-4,
                         report=lambda boxes, bound, s: seen.append(bound), report_every=0.0, batch=4,
                         max_boxes=400)
    assert seen and all(b >= 2 * np.sin(1.5) for b in seen)
    assert all(a >= b for a, b in zip(seen, seen[1:])) and res.bound <= seen[0]


def test_a_half_keeps_its_parents_bound_when_its_own_is_looser():
    """An evaluator that is looser on smaller boxes (not inclusion-monotone) cannot make the bound worse."""
    f = lambda lo, hi, _t: np.where((hi - lo).max(axis=1) >= 2.0, 1.5, 3.0)  # noqa: E731
    res = maximize_bound(f, -np.ones((1, 1)), np.ones((1, 1)), [0], 1.0, tol=1e-3, max_boxes=64)
    assert res.bound == 1.5 and not res.converged
