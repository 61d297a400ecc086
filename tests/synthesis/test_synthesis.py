"""Synthesis: the SDP never loses to a grid search, solver failures never become proofs, re-check works."""

from __future__ import annotations

import dataclasses

import cvxpy as cp
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from certify.errors import SolverFailure
from certify.spec.types import Limits
from certify.synthesis import evaluate_design, synthesize
from certify.synthesis.recheck import clean_gains, recheck
from certify.theorems import gain_spectrum, lambda_max_upper
from tests.conftest import by_problem, fast_outcome


def _grid_best_scalar(out, alphas, steps=15):
    """Smallest verified ultimate bound on ||E|| of scalar designs (Kp = p I, Kv = v I) that certify, over a
    grid, at each alpha (inf where none certifies)."""
    spec, c = out.spec, out.constants
    lim = spec.controller.limits
    n = spec.robot.n
    best = {}
    for a in alphas:
        top = np.inf
        for p in np.linspace(lim.kp_max / steps, lim.kp_max, steps):
            for v in np.linspace(lim.kv_max / steps, lim.kv_max, steps):
                d = evaluate_design(c, a, p * np.eye(n), v * np.eye(n), spec.initial_error, lim, "grid")
                if d.ok:
                    top = min(top, d.ultimate.ultimate_E)
        best[a] = top
    return best


# a sinusoid and a torque-limited point-to-point move in the default suite (about 45 s); the other planar
# problems (about 140 s more, the Pelican's 50 of them) with the slow tests
@pytest.mark.parametrize("problem", by_problem(quick=frozenset({"planar2-payload", "slotine-li-torque"})))
def test_sdp_never_loses_to_grid_search(problem):
    out = fast_outcome(problem)
    assert out.design is not None
    if out.design.source == "given":
        pytest.skip("the spec gives its gains: nothing is synthesized")
    lo, hi = out.spec.controller.alpha_range
    alphas = np.geomspace(lo, hi, 9)
    grid = _grid_best_scalar(out, alphas, steps=8)
    finite = [v for v in grid.values() if np.isfinite(v)]
    if not finite:
        pytest.skip("no scalar design certifies at any grid alpha")
    best_grid = min(finite)
    # the synthesized ultimate bound is at most the best grid design's, up to the SDP's solve tolerance
    assert out.design.ultimate.ultimate_E <= best_grid * (1 + 1e-5)


def test_sdp_at_fixed_alpha_matches_closed_form():
    """Without torque limits the optimum of t is min(alpha kp_max, kv_max) (MATH.md section 5)."""
    out = fast_outcome("planar2-payload")
    lim = out.spec.controller.limits
    for a in (0.1, 0.25, 1.0, 3.0):
        d, _ = synthesize(out.constants, 2, lim, (a, a), 0.0, alpha=a)
        assert d is not None
        assert d.lemma.s3 == pytest.approx(min(a * lim.kp_max, lim.kv_max), rel=1e-6)
        assert d.recheck.passed and d.recheck.kp_limit >= 0 and d.recheck.kv_limit >= 0


def test_addendum_beats_baseline_when_alpha_above_one_pays():
    """Slotine-Li with kv_max > kp_max: the best alpha is > 1, which [6] forbids (MATH.md section 6)."""
    out = fast_outcome("slotine-li-2link")
    assert out.design.alpha > 1.0
    base = out.baseline.design
    assert base is not None and base.alpha < 1.0
    # what the synthesis minimises, the verified ultimate bound on ||E||, is less than half [6]'s
    assert out.design.ultimate.ultimate_E < 0.5 * base.ultimate.ultimate_E
    assert np.allclose(base.Kp, base.Kp[0, 0] * np.eye(2)) and np.allclose(base.Kv, base.Kv[0, 0] * np.eye(2))


def _sampled_torque(out, d, count=4000, seed=0) -> np.ndarray:
    """Per joint, the largest |T_i| of controller (14) (`certify.model.control_torque`, evaluated directly)
    over states drawn in the set the design's torque bound covers: around the desired trajectory, in the
    quarter ellipse ``(||E|| / e_max)^2 + (||S|| / s_axis)^2 <= 1`` that Theorem 1's invariant level spans
    (``s_axis = sqrt(2 level / m1)``), with ``||S|| <= s_max`` (the envelope on ||S||), most of them near its
    edge (planar2-payload has no joint limits, so every q is in the operating set)."""
    from certify.model import control_torque

    assert out.spec.robot.joint_limits is None
    rng = np.random.default_rng(seed)
    n, traj = d.Kp.shape[0], out.trajectory

    def directions() -> np.ndarray:
        v = rng.normal(size=(count, n))
        return v / np.linalg.norm(v, axis=1, keepdims=True)

    s_axis = max(np.sqrt(2.0 * d.ultimate.level / out.constants.m1.bound), d.torque.s_max)
    phi, r = rng.uniform(0.0, np.pi / 2, count), rng.uniform(0.8, 1.0, count)
    e_norm = r * d.torque.e_max * np.cos(phi)
    s_norm = np.minimum(r * s_axis * np.sin(phi), d.torque.s_max)
    t = rng.uniform(0.0, 2 * np.pi, count)  # one period of the sinusoid
    E, S = directions() * e_norm[:, None], directions() * s_norm[:, None]
    q_d, qd_d, qdd_d = traj.q(t), traj.qd(t), traj.qdd(t)
    q, qd = q_d - E, qd_d - (S - d.alpha * E)  # S = Edot + alpha E
    T = control_torque(out.arm, d.alpha, d.Kp, d.Kv, q, qd, q_d, qd_d, qdd_d)
    return np.max(np.abs(T), axis=0)


def test_torque_limits_are_respected_when_feasible():
    out = fast_outcome("planar2-payload")
    c = out.constants
    # feedforward constants are only computed with torque limits: recompute them via a spec copy
    from certify.bounds import Budget, estimate_constants, operating_set

    ctrl = dataclasses.replace(out.spec.controller, limits=Limits(400.0, 100.0, (5000.0, 4000.0)))
    spec = dataclasses.replace(out.spec, controller=ctrl)
    opset = operating_set(spec.robot, out.trajectory)
    c = estimate_constants(spec, out.arm, out.trajectory, opset, budget=Budget.fast())
    d, _ = synthesize(c, 2, ctrl.limits, ctrl.alpha_range, spec.initial_error, grid=9)
    assert d is not None and d.ok
    assert all(b <= lim for b, lim in zip(d.torque.bound, d.torque.limits, strict=True))
    # the promise itself: controller (14) stays within the bound (so within the limits) wherever Theorem 1's
    # envelope lets the state go, and the bound is posed on that envelope, not on the search's guess of it
    assert (d.torque.e_max, d.torque.s_max) == (d.ultimate.envelope_E, d.ultimate.envelope_S)
    assert np.all(_sampled_torque(out, d) <= np.array(d.torque.bound))
    # limits no design can meet (20 and 10 N m): a design is still reported, it still proves Theorem 1 (the
    # verdict's reason is then the torque, by how much, not a Theorem 1 failure of gains shrunk for nothing),
    # and it does not claim the limits: its bound, honest over its own envelope, exceeds them
    tight = Limits(400.0, 100.0, (20.0, 10.0))
    d2, pts = synthesize(c, 2, tight, ctrl.alpha_range, spec.initial_error, grid=5)
    assert d2 is not None and d2.torque is not None
    assert d2.torque.within == all(b <= lim for b, lim in zip(d2.torque.bound, d2.torque.limits, strict=True))
    assert not d2.ok or d2.torque.within
    assert d2.ultimate.holds and d2.ultimate.initial_error_covered
    assert not d2.ok and not d2.torque.within and d2.certified_torque is None
    assert d2.reasons == (d2.torque.why,)
    over = zip(d2.torque.bound, tight.torque, strict=True)
    assert all(f"{b:.4g} > {lim:g} N m" in d2.torque.why for b, lim in over)  # by how much, joint by joint
    assert (d2.torque.e_max, d2.torque.s_max) == (d2.ultimate.envelope_E, d2.ultimate.envelope_S)
    assert np.all(_sampled_torque(out, d2) <= np.array(d2.torque.bound))


@pytest.mark.parametrize("failure", ["raise", "infeasible", "inaccurate-garbage"])
def test_solver_outcomes_never_become_a_proof(monkeypatch, failure):
    out = fast_outcome("planar2-payload")
    lim = out.spec.controller.limits

    def fake_solve(self, *args, **kwargs):
        if failure == "raise":
            raise cp.error.SolverError("Solver 'CLARABEL' failed: InsufficientProgress")
        for v in self.variables():
            v.value = np.full(v.shape, 1e6) if v.shape else 1e6  # nonsense, far outside the limits
        self._status = cp.INFEASIBLE if failure == "infeasible" else cp.OPTIMAL_INACCURATE
        return 0.0

    monkeypatch.setattr(cp.Problem, "solve", fake_solve)
    monkeypatch.setattr(cp.Problem, "status", property(lambda self: self._status))
    if failure == "raise":
        with pytest.raises(SolverFailure):
            synthesize(out.constants, 2, lim, (0.1, 10.0), 0.05, grid=5)
        return
    d, pts = synthesize(out.constants, 2, lim, (0.1, 10.0), 0.05, grid=5)
    if d is not None:  # garbage was cleaned into the limits and verified, or nothing was returned
        assert d.recheck.passed
        assert d.recheck.kp_limit >= 0 and d.recheck.kv_limit >= 0
        assert d.lemma.kp_max <= lim.kp_max and d.lemma.kv_max <= lim.kv_max


def test_clean_gains_scales_into_the_limit_and_symmetrizes():
    K = np.array([[400.0000001, 1e-3], [1e-3 + 1e-12, 399.99]])
    C = clean_gains(K, 400.0)
    assert np.array_equal(C, C.T)
    rc, sp = recheck(C, C, 1.0, 400.0, 400.0, None)
    assert rc.passed and sp.kp_max[1] <= 400.0


@settings(max_examples=60, deadline=None)
@given(n=st.integers(1, 5), seed=st.integers(0, 2**32 - 1), scale=st.floats(1e-3, 1e4))
def test_lambda_max_upper_is_gain_spectrums_end_and_encloses_the_eigenvalue(n, seed, scale):
    """What clean_gains checks a limit against: the very end gain_spectrum gives, at or above the largest
    eigenvalue (numpy's, to its rounding); an asymmetric matrix is refused, as by gain_spectrum."""
    A = np.random.default_rng(seed).normal(size=(n, n)) * scale
    K = A + A.T
    top = lambda_max_upper(K)
    assert top == gain_spectrum(K, K).kp_max[1] == gain_spectrum(K, np.eye(n)).kp_max[1]
    assert top >= np.linalg.eigvalsh(K)[-1] - 1e-12 * max(1.0, np.abs(K).max())
    if n > 1:
        K[0, 1] += scale
        with pytest.raises(ValueError, match="exactly symmetric"):
            lambda_max_upper(K)


def test_recheck_rejects_indefinite_gains():
    K = np.array([[1.0, 2.0], [2.0, 1.0]])  # eigenvalues 3 and -1
    rc, _ = recheck(K, np.eye(2), 1.0, 10.0, 10.0, None)
    assert not rc.passed and rc.Kp_pd < 0
