"""The rigorous layer: verified eigenvalue bounds, branch and bound soundness, the vertex argument through the
interval face, direction patches, forked jobs, and rigorous constants on the safe side of dense samples
(MATH.md section 2). The planar arm's own interval tests (its regressor against python-flint, its vertices,
its tight forms) are in tests/model/planar/test_intervals.py."""

from __future__ import annotations

import dataclasses
from fractions import Fraction

import ival
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from certify.bounds.branch_and_bound import maximize_bound
from certify.bounds.verified import interval, lambda_bounds, norm_upper
from certify.errors import InternalError
from certify.model import manipulator_for
from certify.spec import Friction, Link, Payload, PlanarRobot, Uncertain
from tests.conftest import fast_outcome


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


def _u(nominal: float, lo: float | None = None, hi: float | None = None) -> Uncertain:
    lo, hi = (nominal, nominal) if lo is None else (lo, hi)
    return Uncertain(float(nominal), float(lo), float(hi), Fraction(lo), Fraction(hi), Fraction(nominal))


def _random_arm(rng, n, uncertain_com=False):
    """A random planar robot through the factory: masses +-20 %, a payload in [0, 1] kg, centres of mass
    along the links +-5 cm when ``uncertain_com``."""
    length, mass, cx = rng.uniform(0.3, 1.2, n), rng.uniform(0.5, 2, n), rng.uniform(0.1, 0.6, n)
    cy, inertia = rng.uniform(-0.1, 0.1, n), rng.uniform(0.01, 0.1, n)
    links = tuple(
        Link(length=_u(length[i]), mass=_u(mass[i], 0.8 * mass[i], 1.2 * mass[i]),
             com_x=_u(cx[i], cx[i] - 0.05, cx[i] + 0.05) if uncertain_com else _u(cx[i]), com_y=_u(cy[i]),
             inertia=_u(inertia[i]))
        for i in range(n)
    )
    robot = PlanarRobot(gravity=_u(9.81), links=links, payload=Payload(_u(0.5, 0.0, 1.0)), joint_limits=None,
                        friction=Friction(viscous=(_u(0.0),) * n, coulomb=(0.0,) * n, disturbance=0.0))
    return manipulator_for(robot)


@settings(max_examples=15, deadline=None)
@given(st.integers(0, 10_000), st.integers(1, 3), st.booleans())
def test_vertex_enclosure_is_on_the_safe_side_of_random_parameters(seed, n, uncertain_com):
    """M_u over a joint box at the parameter vertices bounds ||M(q, theta) - M(q, theta_k)|| for random
    theta inside the box and q inside the joint box: the convexity argument of `certify.bounds.rigorous`."""
    from certify.bounds.verified import sym_norm_upper

    rng = np.random.default_rng(seed)
    arm = _random_arm(rng, n, uncertain_com)
    enc = arm.enclosures()
    joints = list(enc.inertial_joints)
    qlo = rng.uniform(-3, 3, (1, len(joints)))
    qhi = qlo + 0.3
    ub = float(sym_norm_upper(enc.M_u(qlo, qhi)).max())
    lam_lo, lam_hi = lambda_bounds(enc.M(qlo, qhi))
    b = arm.box
    for _ in range(200):
        th = rng.uniform(b.lo, b.hi)
        q = rng.uniform(-3, 3, n)  # the joints M ignores anywhere
        q[joints] = rng.uniform(qlo[0], qhi[0])
        Mu = arm.M(q, th) - arm.M(q, arm.theta_k)
        assert np.linalg.norm(Mu, 2) <= ub * (1 + 1e-12)
        ev = np.linalg.eigvalsh(arm.M(q, th))
        assert lam_lo.min() <= ev[0] and ev[-1] <= lam_hi.max()


def test_rigorous_constants_bound_the_samples_on_every_problem(problem):
    """bound >= sampled for every sup (<= for m1), every constant rigorous, gaps reported."""
    from certify.bounds import operating_set
    from certify.bounds.rigorous import BBSettings, rigorous_constants

    # the sampled constants of the fast pipeline (`estimate_constants` at Budget.fast(), seed 0), computed
    # once per session for the whole suite
    out = fast_outcome(problem)
    spec, arm, tr, sampled = out.spec, out.arm, out.trajectory, out.constants
    op = operating_set(spec.robot, tr)
    # four links: a tenth of the budget (its boxes cost 5-10 times a three-link arm's; the suite's time):
    # what is asserted holds at any budget
    boxes = 300 if arm.n >= 4 else 3_000
    rig, stats = rigorous_constants(spec, arm, tr, op, sampled, settings=BBSettings(max_boxes=boxes))
    assert rig.rigorous
    for name, b in rig.named().items():
        if name == "m1":
            assert b.bound <= b.sampled
        else:
            assert b.bound >= b.sampled, name
    # a deliberately shrunk bound is not rigorous any more: the rigorous layer would have refused it
    with pytest.raises(InternalError):
        maximize_bound(lambda lo, hi, t: np.full(len(lo), 0.9 * rig.m3.bound), np.zeros((1, 1)),
                       np.ones((1, 1)),
                       [0], rig.m3.bound)
    assert dataclasses.replace(rig, m3=dataclasses.replace(rig.m3, rigorous=False)).rigorous is False


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 10_000), st.integers(2, 4), st.floats(0.001, 1.0))
def test_jensen_factor_bounds_the_normalisation_on_face_patches(seed, n, width):
    """sum_j lam_j ||x_j|| / ||sum_j lam_j x_j|| <= the interpolation factor for the multilinear weights lam
    of random points of random patches, and nearly equal at some (the factor is not loose by more than its
    rounding); the corner-normalised c_u bound holds for random unit directions of the patch (convexity,
    homogeneity)."""
    import itertools

    from certify.bounds.directions import corner_norm_lower as _corner_norm_lower
    from certify.bounds.directions import jensen as _jensen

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
    top = max(f(x) / l for x, l in zip(X[0], xl, strict=True))
    for _ in range(50):
        t = rng.uniform(0, 1, m)
        lam = np.prod(np.where(corners == 1, t, 1 - t), axis=1)  # multilinear weights of plo + t (phi - plo)
        x = lam @ X[0]
        np.testing.assert_allclose(x[1:], plo[0] + t * (phi - plo)[0], atol=1e-12)
        assert (lam * np.linalg.norm(X[0], axis=1)).sum() / np.linalg.norm(x) <= J * (1 + 1e-12)
        assert f(x / np.linalg.norm(x)) <= top * J * (1 + 1e-12)
    # the factor is sharp: at the centre of a small patch about the face's centre the interpolant reaches it
    w = min(width, 0.1)
    c_lo, c_hi = np.full((1, m), -w / 2), np.full((1, m), w / 2)
    at_centre = np.sqrt(1 + m * (w / 2) ** 2)  # every corner has norm sqrt(1 + m w^2 / 4); the centre 1
    assert at_centre - 1 >= 0.99 * (_jensen(c_lo, c_hi)[0] - 1)


def test_forked_batches_give_the_in_process_bound():
    """Splitting each batch over forked workers changes where boxes are evaluated, never the result."""
    from certify.bounds.jobs import ForkedEvaluate as _ForkedEvaluate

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
    from certify.bounds.jobs import BBSettings
    from certify.bounds.jobs import Job as _Job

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
    assert all(a >= b for a, b in zip(seen, seen[1:], strict=False)) and res.bound <= seen[0]


def test_a_half_keeps_its_parents_bound_when_its_own_is_looser():
    """An evaluator that is looser on smaller boxes (not inclusion-monotone) cannot make the bound worse."""
    f = lambda lo, hi, _t: np.where((hi - lo).max(axis=1) >= 2.0, 1.5, 3.0)  # noqa: E731
    res = maximize_bound(f, -np.ones((1, 1)), np.ones((1, 1)), [0], 1.0, tol=1e-3, max_boxes=64)
    assert res.bound == 1.5 and not res.converged


@pytest.mark.parametrize("seed", [3, 6, 15, 27])
def test_the_stacked_coriolis_bound_holds_for_every_direction_and_is_sharp_at_a_point(seed):
    """``||[C_1 ... C_n]||`` over a joint box (c_u's direction-free bound) is at least ``||Vm_u(q, v)||`` for
    random q in the box, unit v and parameter vertices, and on a point box it is that float norm to rounding
    (so the stacking is the intended one: the tall stack [C_1; ...; C_n] has another norm)."""
    from certify.bounds.evaluators import _stacked_upper
    from tests.model.planar._arms import random_manipulator

    arm = random_manipulator(seed)
    enc = arm.enclosures()
    rng = np.random.default_rng(seed)
    joints = list(enc.inertial_joints)
    n, d = arm.n, len(joints)
    c = rng.uniform(-np.pi, np.pi, (4, d))
    lo, hi = c - 0.2, c + 0.2
    Vv = enc.vertex_counts["Vm"]
    cols = np.broadcast_to(np.arange(Vv), (len(lo), Vv))
    bound = _stacked_upper(enc, enc.Vm_u_coefficients(lo, hi, cols), cols).max(axis=1)
    for r in range(len(lo)):
        for _ in range(20):
            q = rng.uniform(-np.pi, np.pi, n)
            q[joints] = rng.uniform(lo[r], hi[r])
            v = rng.normal(size=n)
            v /= np.linalg.norm(v)
            th = np.where(rng.random(arm.box.size) < 0.5, arm.box.lo, arm.box.hi)
            assert np.linalg.norm(arm.Vm(q, v, th) - arm.Vm(q, v, arm.theta_k), 2) <= bound[r] * (1 + 1e-9)
    # at a point the enclosure is a float matrix to rounding: the bound is [C_1 ... C_n]'s norm there
    q = rng.uniform(-np.pi, np.pi, n)
    pt = q[joints][None]
    coef = enc.Vm_u_coefficients(pt, pt, cols[:1])
    at = _stacked_upper(enc, coef, cols[:1])[0]  # (Vv,)
    A = enc.Vm_u_at(coef, np.eye(n)[None], cols[:1])  # (1, Vv, k, i, j)
    mid = (A.inf + A.sup)[0] / 2
    ref = np.array([np.linalg.norm(np.hstack(list(mid[w])), 2) for w in range(Vv)])
    np.testing.assert_allclose(at, ref, rtol=1e-6, atol=1e-12)
    th = arm.box.nominal
    assert np.linalg.norm(np.hstack([arm.Vm(q, e, th) - arm.Vm(q, e, arm.theta_k) for e in np.eye(n)]),
                          2) <= at.max() * (1 + 1e-9) + 1e-12


@pytest.mark.parametrize("name", ["slotine-li-2link", "pelican-payload", "planar3-coulomb"])
def test_c_k_encloses_pinocchios_coriolis_matrix(name):
    """c_k = sup ||Vm_k(q, v)|| over unit v (`c_k_upper`'s branch and bound) is at least the norm of
    Pinocchio's Coriolis matrix of the nominal robot (an independent implementation of the same Christoffel
    form) at 3,000 random states; the check can fail: 0.9 times the sampled sup is exceeded there."""
    import pinocchio as pin

    from certify.bounds.evaluators import c_k_upper

    out = fast_outcome(name)
    arm, sampled = out.arm, out.constants.c_k
    enc = arm.enclosures()
    joints = list(enc.inertial_joints)
    jb = np.array([[-np.pi, np.pi]] * arm.n)
    lo, hi = jb[joints, 0][None, :], jb[joints, 1][None, :]
    bound = maximize_bound(c_k_upper(enc), lo, hi, [0], sampled.sampled, max_boxes=2_000).bound
    model = arm.pinocchio_model(arm.theta_k)
    data = model.createData()
    rng = np.random.default_rng(7)
    seen = 0.0
    for _ in range(3000):
        q = rng.uniform(-np.pi, np.pi, arm.n)
        v = rng.normal(size=arm.n)
        C = np.array(pin.computeCoriolisMatrix(model, data, q, v))
        seen = max(seen, float(np.linalg.norm(C, 2) / np.linalg.norm(v)))
    assert seen <= bound
    assert seen > 0.9 * sampled.sampled
