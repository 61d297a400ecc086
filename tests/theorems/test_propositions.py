"""Propositions 1 and 2 of the paper (MATH.md section 6), and closed loop (17), as numerical facts.

With the model known exactly (theta = theta_k):

* Proposition 2: the ideal law (6) with scalars s1, s2 is controller (14) with ``Kp = (s1 - alpha s2) I``,
  ``Kv = s2 I``, and equals the passivity-based law (8) when ``alpha Kd = s1 I``, ``Kd = s2 I``.
* Proposition 1: the error dynamics (7) of (6) depend on q (two states with the same E, Edot, qd and
  qdd_d get different Edd), whereas computed torque ``T = M (qdd_d + Kv Edot + Kp E) + N`` gives the linear
  ``Edd = -Kv Edot - Kp E`` everywhere.
* Closed loop (17) of controller (14): ``M Sdot + Vm S + Kv S + Kp E = 0`` (exact knowledge), and
  ``= M_u (qdd_d + alpha Edot) + N_u`` with the known part evaluated at theta_k (MATH.md section 1).

The laws (6), (8) and computed torque are written here directly from the paper, independently of
`certify.model.controller`.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from certify.model import Manipulator, control_torque, manipulator_for
from certify.model.planar import point_arm
from certify.spec import load_spec

ROOT = Path(__file__).resolve().parents[2]
PROBLEMS = sorted(p.stem for p in (ROOT / "problems").glob("*.yaml"))


# --- arms -----------------------------------------------------------------------------------------------
def _random_theta(rng: np.random.Generator, n: int) -> np.ndarray:
    l = rng.uniform(0.2, 1.2, n)
    return np.concatenate(
        [
            l,
            rng.uniform(0.3, 3.0, n),  # masses
            rng.uniform(0.2, 0.8, n) * l,  # com x
            rng.uniform(-0.3, 0.3, n) * l,  # com y
            rng.uniform(0.01, 0.3, n),  # inertias
            [rng.uniform(0.0, 1.5), rng.uniform(0.0, 12.0)],  # payload, gravity
            rng.uniform(0.0, 0.8, n),  # viscous friction
        ]
    )


def _exact_arm(name_or_seed) -> tuple[Manipulator, np.ndarray]:
    """An arm whose controller model is exact: theta = theta_k (a shipped problem's nominal, or random)."""
    if isinstance(name_or_seed, str):
        arm = manipulator_for(load_spec(str(ROOT / "problems" / f"{name_or_seed}.yaml")).robot)
        return arm, arm.box.nominal
    rng = np.random.default_rng(500 + name_or_seed)
    n = 2 + name_or_seed % 3
    theta = _random_theta(rng, n)
    return point_arm(theta, n), theta


ARMS = PROBLEMS + [0, 1, 2, 3, 4, 5]


def _states(rng: np.random.Generator, n: int, B: int = 16):
    """Random (q, qd, q_d, qd_d, qdd_d), batched (B, n)."""
    q = rng.uniform(-np.pi, np.pi, (B, n))
    qd = rng.normal(0.0, 1.5, (B, n))
    q_d = q + rng.normal(0.0, 0.3, (B, n))
    qd_d = qd + rng.normal(0.0, 0.5, (B, n))
    qdd_d = rng.normal(0.0, 2.0, (B, n))
    return q, qd, q_d, qd_d, qdd_d


def _mv(A: np.ndarray, x: np.ndarray) -> np.ndarray:
    return np.einsum("...kj,...j->...k", A, x)


def _close(a, b, tol: float, what: str) -> None:
    a, b = np.asarray(a, float), np.asarray(b, float)
    assert a.shape == b.shape, what
    scale = max(1.0, float(np.abs(b).max()))
    err = float(np.abs(a - b).max())
    assert err <= tol * scale, f"{what}: max error {err:.3e} > {tol:.0e} * {scale:.3e}"


# --- the laws, from the paper ---------------------------------------------------------------------------
def _law6(arm, theta, alpha, s1, s2, q, qd, q_d, qd_d, qdd_d):
    """(6): M (qdd_d + alpha Edot) + Vm(q, qd) (qd_d + alpha E) + G + F + s2 Edot + s1 E, F = Fd qd."""
    E, Edot = q_d - q, qd_d - qd
    return (
        _mv(arm.M(q, theta), qdd_d + alpha * Edot)
        + _mv(arm.Vm(q, qd, theta), qd_d + alpha * E)
        + arm.G(q, theta)
        + arm.viscous(theta) * qd
        + s2 * Edot
        + s1 * E
    )


def _law4_as_printed(arm, theta, alpha, s1, s2, q, qd, q_d, qd_d, qdd_d):
    """(4) literally: M_k (qdd_d + alpha Edot) + V_mk (Edot + alpha E) + N_k + s2 Edot + s1 E."""
    E, Edot = q_d - q, qd_d - qd
    Vm = arm.Vm(q, qd, theta)
    N = _mv(Vm, qd) + arm.G(q, theta) + arm.viscous(theta) * qd
    return _mv(arm.M(q, theta), qdd_d + alpha * Edot) + _mv(Vm, Edot + alpha * E) + N + s2 * Edot + s1 * E


def _law8(arm, theta, alpha, Kd, q, qd, q_d, qd_d, qdd_d):
    """(8): M (qdd_d + alpha Edot) + Vm (qd_d + alpha E) + G + F + Kd S, S = Edot + alpha E."""
    E, Edot = q_d - q, qd_d - qd
    S = Edot + alpha * E
    return (
        _mv(arm.M(q, theta), qdd_d + alpha * Edot)
        + _mv(arm.Vm(q, qd, theta), qd_d + alpha * E)
        + arm.G(q, theta)
        + arm.viscous(theta) * qd
        + _mv(Kd, S)
    )


def _computed_torque(arm, theta, Kp, Kv, q, qd, q_d, qd_d, qdd_d):
    """(2) with M_c = M, N_c = N: M (qdd_d + Kv Edot + Kp E) + Vm qd + G + F."""
    E, Edot = q_d - q, qd_d - qd
    N = _mv(arm.Vm(q, qd, theta), qd) + arm.G(q, theta) + arm.viscous(theta) * qd
    return _mv(arm.M(q, theta), qdd_d + _mv(Kv, Edot) + _mv(Kp, E)) + N


def _plant_qdd(arm, theta, q, qd, T):
    """qdd of plant (1), solved here (not through forward_dynamics): M qdd = T - Vm qd - G - Fd qd."""
    rhs = T - _mv(arm.Vm(q, qd, theta), qd) - arm.G(q, theta) - arm.viscous(theta) * qd
    return np.linalg.solve(arm.M(q, theta), rhs[..., None])[..., 0]


def _spd(rng: np.random.Generator, n: int, lo: float, hi: float) -> np.ndarray:
    Q, _ = np.linalg.qr(rng.normal(size=(n, n)))
    return Q @ np.diag(rng.uniform(lo, hi, n)) @ Q.T


# --- Proposition 2 --------------------------------------------------------------------------------------
@pytest.mark.parametrize("arm_id", ARMS)
def test_law6_is_controller14_with_scalar_gains(arm_id):
    arm, theta = _exact_arm(arm_id)
    rng = np.random.default_rng(11)
    for alpha, s1, s2 in [(0.5, 30.0, 8.0), (3.0, 2.0, 10.0), (20.0, 100.0, 5.0), (0.1, 1.0, 1.0)]:
        st = _states(rng, arm.n)
        I = np.eye(arm.n)
        T6 = _law6(arm, theta, alpha, s1, s2, *st)
        T14 = control_torque(arm, alpha, (s1 - alpha * s2) * I, s2 * I, *st)
        _close(T14, T6, 1e-10, f"(6) vs (14) alpha={alpha} s1={s1} s2={s2}")
        # (4) as printed, with V_mk (Edot + alpha E) and N_k containing V_mk qd, is the same law
        _close(_law4_as_printed(arm, theta, alpha, s1, s2, *st), T6, 1e-10, "(4) vs (6)")


@pytest.mark.parametrize("arm_id", ARMS)
def test_law8_equals_law6_when_alpha_kd_is_s1_and_kd_is_s2(arm_id):
    arm, theta = _exact_arm(arm_id)
    rng = np.random.default_rng(12)
    I = np.eye(arm.n)
    for alpha, s2 in [(0.5, 8.0), (2.0, 3.0), (15.0, 40.0)]:
        s1 = alpha * s2  # alpha Kd = s1 I with Kd = s2 I
        st = _states(rng, arm.n)
        T8 = _law8(arm, theta, alpha, s2 * I, *st)
        _close(T8, _law6(arm, theta, alpha, s1, s2, *st), 1e-10, "(8) vs (6)")
        _close(control_torque(arm, alpha, 0 * I, s2 * I, *st), T8, 1e-10, "(8) vs (14) with Kp = 0")
        # the condition matters: with s1 != alpha s2 the laws differ by (s1 - alpha s2) E
        T6off = _law6(arm, theta, alpha, 2 * s1 + 1.0, s2, *st)
        E = st[2] - st[0]
        _close(T6off - T8, (s1 + 1.0) * E, 1e-10, "(6) - (8) = (s1' - alpha s2) E")
        assert np.abs(T6off - T8).max() > 1e-3


# --- Proposition 1 --------------------------------------------------------------------------------------
def _same_errors_two_configurations(rng, n):
    """Two states with the same E, Edot, qd and qdd_d but different q (so q_d, qd_d follow)."""
    E = rng.normal(0.0, 0.2, n)
    Edot = rng.normal(0.0, 0.5, n)
    qd = rng.normal(0.0, 1.0, n)
    qdd_d = rng.normal(0.0, 1.0, n)
    qa = rng.uniform(-np.pi, np.pi, n)
    qb = qa.copy()
    qb[1:] += rng.uniform(0.8, 2.0, n - 1) * rng.choice([-1, 1], n - 1)  # change the shape, not just q_1
    out = []
    for q in (qa, qb):
        out.append((q, qd, q + E, qd + Edot, qdd_d))
    return E, Edot, out


@pytest.mark.parametrize("arm_id", ARMS)
def test_law6_error_dynamics_depend_on_q_computed_torque_does_not(arm_id):
    arm, theta = _exact_arm(arm_id)
    n = arm.n
    assert n >= 2  # with one link M is constant and (7) is linear
    rng = np.random.default_rng(13)
    alpha, s1, s2 = 2.0, 25.0, 6.0
    Kp, Kv = _spd(rng, n, 10.0, 50.0), _spd(rng, n, 3.0, 15.0)
    for _ in range(5):
        E, Edot, states = _same_errors_two_configurations(rng, n)
        Edd6, EddCT = [], []
        for st in states:
            q, qd, q_d, qd_d, qdd_d = st
            T6 = _law6(arm, theta, alpha, s1, s2, *st)
            # the plant, through the package's forward dynamics and independently
            qdd = arm.forward_dynamics(q, qd, T6, theta)
            _close(qdd, _plant_qdd(arm, theta, q, qd, T6), 1e-10, "forward_dynamics vs solve")
            Edd = qdd_d - qdd
            # it satisfies (7): M (Edd + alpha Edot) + Vm (Edot + alpha E) + s2 Edot + s1 E = 0
            res7 = (
                arm.M(q, theta) @ (Edd + alpha * Edot)
                + arm.Vm(q, qd, theta) @ (Edot + alpha * E)
                + s2 * Edot
                + s1 * E
            )
            _close(res7, np.zeros(n), 1e-10, "(7)")
            Edd6.append(Edd)
            Tct = _computed_torque(arm, theta, Kp, Kv, *st)
            EddCT.append(qdd_d - arm.forward_dynamics(q, qd, Tct, theta))
        # (7) is nonlinear: the same (E, Edot) give different Edd at different q
        diff = np.linalg.norm(Edd6[0] - Edd6[1])
        assert diff > 1e-3 * max(np.linalg.norm(Edd6[0]), np.linalg.norm(Edd6[1]))
        # computed torque: Edd = -Kv Edot - Kp E at both
        for Edd in EddCT:
            _close(Edd, -Kv @ Edot - Kp @ E, 1e-10, "computed torque error dynamics")


def test_one_link_law6_is_linear():
    """Control for the test above: with n = 1, M is constant and Vm = 0, so (7) does not depend on q."""
    rng = np.random.default_rng(14)
    theta = _random_theta(rng, 1)
    arm = point_arm(theta, 1)
    E, Edot, qd, qdd_d = (np.array([x]) for x in (0.1, -0.3, 0.7, 0.2))
    Edds = []
    for q0 in (-2.0, 0.0, 1.3):
        q = np.array([q0])
        st = (q, qd, q + E, qd + Edot, qdd_d)
        Edds.append(qdd_d - arm.forward_dynamics(q, qd, _law6(arm, theta, 2.0, 25.0, 6.0, *st), theta))
    _close(Edds[1], Edds[0], 1e-12, "n = 1")
    _close(Edds[2], Edds[0], 1e-12, "n = 1")


# --- closed loop (17) -----------------------------------------------------------------------------------
@pytest.mark.parametrize("arm_id", ARMS)
def test_controller14_exact_model_closed_loop(arm_id):
    """M Sdot + Vm S + Kv S + Kp E = 0 when the model is exact (right-hand side of (17) vanishes)."""
    arm, theta = _exact_arm(arm_id)
    n = arm.n
    rng = np.random.default_rng(15)
    for alpha in (0.3, 1.0, 8.0):
        Kp, Kv = _spd(rng, n, 5.0, 100.0), _spd(rng, n, 2.0, 40.0)
        q, qd, q_d, qd_d, qdd_d = st = _states(rng, n)
        T = control_torque(arm, alpha, Kp, Kv, *st)
        qdd = _plant_qdd(arm, theta, q, qd, T)
        E, Edot = q_d - q, qd_d - qd
        S = Edot + alpha * E
        Sdot = (qdd_d - qdd) + alpha * Edot
        lhs = _mv(arm.M(q, theta), Sdot) + _mv(arm.Vm(q, qd, theta), S) + S @ Kv.T + E @ Kp.T
        scale = np.abs(_mv(arm.M(q, theta), Sdot)).max() + np.abs(S @ Kv.T).max() + np.abs(E @ Kp.T).max()
        assert np.abs(lhs).max() <= 1e-10 * max(1.0, scale)


@pytest.mark.parametrize("arm_id", PROBLEMS)
def test_controller14_closed_loop_17_with_model_error(arm_id):
    """True theta at the vertices of the box, controller at theta_k:
    M Sdot + Vm_k S + Kv S + Kp E = M_u (qdd_d + alpha Edot) + N_u, N_u = Vm_u qd + G_u + F_u."""
    arm = manipulator_for(load_spec(str(ROOT / "problems" / f"{arm_id}.yaml")).robot)
    box = arm.box
    n, tk = arm.n, box.nominal
    rng = np.random.default_rng(16)
    alpha = 2.0
    Kp, Kv = _spd(rng, n, 5.0, 100.0), _spd(rng, n, 2.0, 40.0)
    for theta in (box.lo, box.hi, np.where(rng.random(box.size) < 0.5, box.lo, box.hi)):
        q, qd, q_d, qd_d, qdd_d = st = _states(rng, n)
        T = control_torque(arm, alpha, Kp, Kv, *st)
        qdd = _plant_qdd(arm, theta, q, qd, T)
        E, Edot = q_d - q, qd_d - qd
        S = Edot + alpha * E
        Sdot = (qdd_d - qdd) + alpha * Edot
        lhs = _mv(arm.M(q, theta), Sdot) + _mv(arm.Vm(q, qd, tk), S) + S @ Kv.T + E @ Kp.T
        Mu = arm.M(q, theta) - arm.M(q, tk)
        Vmu = arm.Vm(q, qd, theta) - arm.Vm(q, qd, tk)
        Nu = _mv(Vmu, qd) + arm.G(q, theta) - arm.G(q, tk) + (arm.viscous(theta) - arm.viscous(tk)) * qd
        rhs = _mv(Mu, qdd_d + alpha * Edot) + Nu
        _close(lhs, rhs, 1e-10, f"(17) {arm_id}")
        if np.any(box.hi > box.lo):
            assert np.abs(rhs).max() > 1e-6  # the model error is really there
