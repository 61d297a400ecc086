"""Every inequality the proof uses, checked against the reported constants at independently drawn states
(MATH.md section 7), on every shipped problem.

The states are drawn by hypothesis, independently of how `certify.bounds` searched for the constants:
joint angles anywhere in the operating joint box, uncertain parameters at a vertex (lo or hi) or inside,
directions, times in [0, 100] s (and while a point-to-point move runs), errors ``||E||, ||S||`` up to a few
times the ultimate bound on ``||y||``, Coulomb friction and the disturbance either adversarial or anywhere
within their bounds. The checks themselves live in `tests.bounds.sampler` (shared with the plain seeded
sampler of test_checks_can_fail, which shows that they do fail on shrunk constants).

Sampling slack: the constants are sampled sups, so an independent sample may exceed them by at most
``REL = 1e-6`` relative (plus ``ABS = 1e-12``); more is a soundness bug, never a tolerance to loosen.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from .sampler import (
    ABS,
    REL,
    T_MAX,
    LoopState,
    Problem,
    coriolis_checks,
    full_theta,
    gravity_checks,
    inertia_checks,
    lemma13_checks,
    lyapunov_checks,
    rest_checks,
    trajectory_checks,
)

# 100 single-state examples per problem and test: hypothesis's own overhead per example dominates the
# checks, and the plain seeded sampler of test_checks_can_fail runs the same checks on 4000 states per group
SETTINGS = settings(max_examples=100, deadline=None, database=None)


# --------------------------------------------------------------------------------------------------------
# strategies (built per problem, drawn inside the test with st.data())
# --------------------------------------------------------------------------------------------------------
def _floats(lo: float, hi: float) -> st.SearchStrategy[float]:
    return st.floats(float(lo), float(hi), allow_nan=False, allow_infinity=False, allow_subnormal=False)


def thetas(P: Problem) -> st.SearchStrategy[np.ndarray]:
    """theta (1, P): each uncertain entry at lo, at hi, or uniform inside (vertices first)."""
    box, idx = P.arm.box, P.uncertain
    entries = [
        st.one_of(st.sampled_from([float(lo), float(hi)]), _floats(lo, hi))
        for lo, hi in zip(box.lo[idx], box.hi[idx], strict=True)
    ]
    return st.tuples(*entries).map(lambda vals: full_theta(P, np.array(vals, float).reshape(1, len(idx))))


def joint_angles(P: Problem) -> st.SearchStrategy[np.ndarray]:
    """q (1, n) in the operating joint box."""
    return st.tuples(*[_floats(lo, hi) for lo, hi in P.joint_box]).map(lambda q: np.array([q], float))


def directions(n: int) -> st.SearchStrategy[np.ndarray]:
    """A unit vector (n,) (a vector of [-1, 1] entries, normalised; e_1 if it is ~0)."""

    def unit(v):
        v = np.array(v, float)
        nv = np.linalg.norm(v)
        return v / nv if nv > 1e-9 else np.eye(n)[0]

    return st.tuples(*[_floats(-1.0, 1.0)] * n).map(unit)


def ball(n: int, rmax: float) -> st.SearchStrategy[np.ndarray]:
    """A vector (n,) of norm in [0, rmax]."""
    return st.tuples(_floats(0.0, rmax), directions(n)).map(lambda rd: rd[0] * rd[1])


def times(P: Problem) -> st.SearchStrategy[float]:
    t = _floats(0.0, T_MAX)
    rest = P.traj.rest_time
    return st.one_of(_floats(0.0, rest), t) if rest is not None and rest > 0 else t


def loop_states(P: Problem) -> st.SearchStrategy[LoopState]:
    n = P.n
    fs = st.tuples(*[st.one_of(st.sampled_from([-1.0, 1.0]), _floats(-1.0, 1.0))] * n)

    def build(x) -> LoopState:
        t, theta, E, S, adv, fs_unit, td_unit = x
        return LoopState(
            t=np.array([t]),
            theta=theta,
            E=E[None, :],
            S=S[None, :],
            adversarial=np.array([adv]),
            fs_unit=np.array([fs_unit], float),
            td_unit=td_unit[None, :],
        )

    return st.tuples(
        times(P), thetas(P), ball(n, P.e_max), ball(n, P.y_max), st.booleans(), fs, ball(n, 1.0)
    ).map(build)


_STRATEGIES: dict[tuple[str, str], st.SearchStrategy] = {}


def _strategy(P: Problem, kind: str) -> st.SearchStrategy:
    """The strategy ``kind`` for problem P, built once per problem (not once per example)."""
    key = (P.name, kind)
    if key not in _STRATEGIES:
        make = {"q": joint_angles, "theta": thetas, "t": times, "state": loop_states}[kind]
        _STRATEGIES[key] = make(P)
    return _STRATEGIES[key]


def _assert_holds(out: dict[str, np.ndarray], state) -> None:
    bad = {k: float(v[0]) for k, v in out.items() if not v[0] <= REL}
    assert not bad, f"soundness: relative excess {bad} > {REL} (abs {ABS}) at {state}"


def _inside(P: Problem, s: LoopState, at_rest: bool = False) -> bool:
    q_d = P.traj.goal[None, :] if at_rest else P.traj.q(s.t)
    return bool(P.inside(q_d - s.E)[0])


def _need_design(P: Problem) -> None:
    if P.lemma is None:
        pytest.skip("no design: the Lemma's numbers do not exist")


# --------------------------------------------------------------------------------------------------------
# the constants of MATH.md section 2
# --------------------------------------------------------------------------------------------------------
@SETTINGS
@given(data=st.data())
def test_inertia_bounds(problem_case: Problem, data):
    """m1 I <= M(q, theta) <= m2 I and ||M(q, theta) - M(q, theta_k)|| <= m3."""
    P = problem_case
    q, theta = data.draw(_strategy(P, "q"), "q"), data.draw(_strategy(P, "theta"), "theta")
    _assert_holds(inertia_checks(P, q, theta), {"q": q, "theta": theta})


@SETTINGS
@given(data=st.data())
def test_coriolis_bounds(problem_case: Problem, data):
    """||Vm_u(q, v)|| <= c_u ||v|| and ||Vm_u(q, v) v|| <= c'_u ||v||^2."""
    P = problem_case
    q, theta = data.draw(_strategy(P, "q"), "q"), data.draw(_strategy(P, "theta"), "theta")
    scale = data.draw(st.sampled_from([1.0, 1e-3, 37.0]), "|v|")
    v = scale * data.draw(directions(P.n), "v")[None, :]
    _assert_holds(coriolis_checks(P, q, theta, v), {"q": q, "theta": theta, "v": v})


@SETTINGS
@given(data=st.data())
def test_gravity_bounds(problem_case: Problem, data):
    """||G_u(q)|| <= g_u and ||dG_u/dq|| <= L_g."""
    P = problem_case
    q, theta = data.draw(_strategy(P, "q"), "q"), data.draw(_strategy(P, "theta"), "theta")
    _assert_holds(gravity_checks(P, q, theta), {"q": q, "theta": theta})


@SETTINGS
@given(data=st.data())
def test_trajectory_bounds(problem_case: Problem, data):
    """||qd_d(t)|| <= v_d, ||qdd_d(t)|| <= lambda3 and q_d(t) in the position box (explicit trajectories)."""
    P = problem_case
    if not P.traj.explicit:
        pytest.skip("a 'bounds' trajectory: v_d and lambda3 are given, there is nothing to sample")
    t = data.draw(_strategy(P, "t"), "t")
    _assert_holds(trajectory_checks(P, np.array([t])), {"t": t})


# --------------------------------------------------------------------------------------------------------
# (13), (16a), (16b), and Theorem 2 at rest
# --------------------------------------------------------------------------------------------------------
@SETTINGS
@given(data=st.data())
def test_lemma_13_bounds_on_the_uncertainty(problem_case: Problem, data):
    """(13a) ||N_u|| <= beta0 + beta1 ||y|| + beta2 ||y||^2, (13b) ||Vm_u(q, qd)|| <= beta3 + beta4 ||y||,
    with the betas at the design's alpha; Coulomb friction and the disturbance chosen adversarially or not.
    Also ||Edot|| <= k_alpha ||y||."""
    P = problem_case
    _need_design(P)
    s = data.draw(_strategy(P, "state"), "state")
    assume(_inside(P, s))
    _assert_holds(lemma13_checks(P, s), s.row(0))


@SETTINGS
@given(data=st.data())
def test_lemma_16_along_the_true_closed_loop(problem_case: Problem, data):
    """(16a) lambda_L ||y||^2 <= V* <= lambda_U ||y||^2, (16b) V*dot <= ||y|| (xi0 - xi1 ||y|| + xi2 ||y||^2),
    V*dot from controller (14) driving the true plant (not from (18)); also the steps of the proof,
    S' Kv S + alpha E' Kp E >= s3 ||y||^2 and
    |S' M_u (qdd_d + alpha Edot)| <= m3 (lambda3 ||S|| + lambda2 ||y||^2), and the bounds
    V* >= lambda_min(Kp) ||E||^2 / 2, V* >= m1 ||S||^2 / 2 that Theorem 1's bounds on ||E||, ||S|| use."""
    P = problem_case
    _need_design(P)
    s = data.draw(_strategy(P, "state"), "state")
    assume(_inside(P, s))
    _assert_holds(lyapunov_checks(P, s), s.row(0))


@SETTINGS
@given(data=st.data())
def test_theorem2_at_rest(problem_case: Problem, data):
    """Where Theorem 2 applies: ||G_u(q)|| <= L_g ||E|| and V*dot <= -||y||^2 (xi1* - xi2* ||y||) at rest."""
    P = problem_case
    _need_design(P)
    if P.rest is None:
        pytest.skip("Theorem 2 does not apply to this problem")
    s = data.draw(_strategy(P, "state"), "state")
    assume(_inside(P, s, at_rest=True))
    _assert_holds(rest_checks(P, s), s.row(0))
