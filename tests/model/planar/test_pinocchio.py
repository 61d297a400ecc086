"""The planar arm's dynamics against Pinocchio, an independent rigid-body library (MATH.md section 1).

The Pinocchio model here is built by the test itself (`tests.model.planar._arms.pin_model`, with random
out-of-plane inertias that must not matter), independently of the arm's own `pinocchio_model`, which the
contract tests (`tests.model.test_contract`) hold to the same standard.

For ~32 random arms (n = 1..4; lengths, masses, centres of mass of either sign in x and y, inertias,
payload, gravity, including zero payload and zero gravity) the same arm is built joint by joint in
Pinocchio and every quantity of plant (1) is compared at random states.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from certify.model.planar.layout import PlanarLayout

from ._arms import arm_for, assert_close, pin_model, random_theta

SEEDS = list(range(32))
STATES = 4
TOL = 1e-10


def _case(seed: int, viscous: bool = False):
    rng = np.random.default_rng(1000 + seed)
    n = 1 + seed % 4
    theta = random_theta(rng, n, viscous=viscous)
    model = pin_model(theta, n)
    return rng, n, theta, arm_for(theta, n), model, model.createData()


def _state(rng: np.random.Generator, n: int):
    q = rng.uniform(-np.pi, np.pi, n) * 1.5
    v = rng.normal(0.0, 2.0, n)
    a = rng.normal(0.0, 3.0, n)
    return q, v, a


def _crba(model, data, q):
    Mp = np.array(pin.crba(model, data, q))
    return np.triu(Mp) + np.triu(Mp, 1).T  # Pinocchio fills only the upper triangle


def test_model_has_n_joints():
    _, n, _, _, model, _ = _case(3)
    assert model.nq == model.nv == n == 4


@pytest.mark.parametrize("seed", SEEDS)
def test_inertia_matrix(seed):
    rng, n, theta, arm, model, data = _case(seed)
    for _ in range(STATES):
        q, _, _ = _state(rng, n)
        assert_close(arm.M(q, theta), _crba(model, data, q), TOL, "M vs crba")


@pytest.mark.parametrize("seed", SEEDS)
def test_coriolis_matrix(seed):
    rng, n, theta, arm, model, data = _case(seed)
    for _ in range(STATES):
        q, v, _ = _state(rng, n)
        C = np.array(pin.computeCoriolisMatrix(model, data, q, v))
        assert_close(arm.Vm(q, v, theta), C, TOL, "Vm vs computeCoriolisMatrix")


@pytest.mark.parametrize("seed", SEEDS)
def test_gravity(seed):
    rng, n, theta, arm, model, data = _case(seed)
    for _ in range(STATES):
        q, _, _ = _state(rng, n)
        assert_close(arm.G(q, theta), pin.computeGeneralizedGravity(model, data, q), TOL, "G")


@pytest.mark.parametrize("seed", SEEDS)
def test_inverse_dynamics(seed):
    rng, n, theta, arm, model, data = _case(seed)
    for _ in range(STATES):
        q, v, a = _state(rng, n)
        tau = arm.M(q, theta) @ a + arm.Vm(q, v, theta) @ v + arm.G(q, theta)
        assert_close(tau, pin.rnea(model, data, q, v, a), TOL, "M a + Vm v + G vs rnea")


@pytest.mark.parametrize("seed", SEEDS)
def test_forward_dynamics_without_friction(seed):
    rng, n, theta, arm, model, data = _case(seed)
    for _ in range(STATES):
        q, v, _ = _state(rng, n)
        tau = rng.normal(0.0, 5.0, n)
        qdd = pin.aba(model, data, q, v, tau)
        # solving with M amplifies rounding by cond(M): compare relative to that
        tol = TOL * max(1.0, np.linalg.cond(arm.M(q, theta)) / 1e3)
        assert_close(arm.forward_dynamics(q, v, tau, theta), qdd, tol, "forward_dynamics vs aba")


@pytest.mark.parametrize("seed", SEEDS[:12])
def test_forward_dynamics_with_viscous_friction_and_extra(seed):
    """F = Fd qd + extra: Pinocchio sees the torque T - Fd qd - extra."""
    rng, n, theta, arm, model, data = _case(seed, viscous=True)
    fd = theta[PlanarLayout(n).viscous]
    assert np.all(fd > 0)
    for _ in range(STATES):
        q, v, _ = _state(rng, n)
        tau = rng.normal(0.0, 5.0, n)
        extra = rng.normal(0.0, 0.5, n)
        qdd = pin.aba(model, data, q, v, tau - fd * v - extra)
        tol = TOL * max(1.0, np.linalg.cond(arm.M(q, theta)) / 1e3)
        assert_close(arm.forward_dynamics(q, v, tau, theta, extra), qdd, tol, "forward_dynamics (friction)")


@pytest.mark.parametrize("seed", SEEDS)
def test_gravity_derivative(seed):
    rng, n, theta, arm, model, data = _case(seed)
    assert hasattr(pin, "computeGeneralizedGravityDerivatives")
    for _ in range(STATES):
        q, _, _ = _state(rng, n)
        dG = np.array(pin.computeGeneralizedGravityDerivatives(model, data, q))
        assert_close(arm.dG(q, theta), dG, TOL, "dG vs computeGeneralizedGravityDerivatives")


@pytest.mark.parametrize("seed", SEEDS)
def test_inertia_derivative_against_rnea_derivatives(seed):
    """At v = 0, d rnea / dq = sum_j (dM/dq_j a) e_j' + dG/dq, so dM[j] @ a is a column of it minus dG."""
    rng, n, theta, arm, model, data = _case(seed)
    for _ in range(STATES):
        q, _, a = _state(rng, n)
        dtau_dq, _, _ = pin.computeRNEADerivatives(model, data, q, np.zeros(n), a)
        dG = np.array(pin.computeGeneralizedGravityDerivatives(model, data, q))
        expected = np.array(dtau_dq) - dG  # expected[k, j] = sum_l dM_kl/dq_j a_l
        dM = arm.dM(q, theta)  # dM[j, k, l]
        assert_close(np.einsum("jkl,l->kj", dM, a), expected, TOL, "dM a vs computeRNEADerivatives")


def test_shipped_problems_against_pinocchio():
    """The shipped planar problems at their nominal parameters and at the vertices of their boxes (the
    spatial ones: tests/model/test_contract.py, against their own Pinocchio models)."""
    from certify.model import manipulator_for
    from certify.spec import load_spec
    from tests.conftest import PLANAR

    rng = np.random.default_rng(7)
    paths = PLANAR
    assert paths
    for path in paths:
        arm = manipulator_for(load_spec(str(path)).robot)
        box, n = arm.box, arm.n
        for theta in (box.nominal, box.lo, box.hi):
            model = pin_model(theta, n)
            data = model.createData()
            for _ in range(3):
                q, v, a = _state(rng, n)
                assert_close(arm.M(q, theta), _crba(model, data, q), TOL, f"{path.name}: M")
                assert_close(
                    arm.Vm(q, v, theta), pin.computeCoriolisMatrix(model, data, q, v), TOL, f"{path.name}: Vm"
                )
                G = pin.computeGeneralizedGravity(model, data, q)
                assert_close(arm.G(q, theta), G, TOL, f"{path.name}: G")
