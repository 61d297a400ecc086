"""Structural properties of the planar dynamics (MATH.md section 1), as hypothesis property tests.

Skew-symmetry of Mdot - 2 Vm (which the proof uses), dM against finite differences of M, M symmetric
positive definite, invariance under rotating the first joint, the Coriolis vector against Pinocchio, and
batching/broadcasting against row-by-row evaluation.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from hypothesis import given, settings
from hypothesis import strategies as st

from certify.model.planar.layout import PlanarLayout

from ._arms import arm_and_theta, arm_for, assert_close, pin_model, random_theta, vectors

SETTINGS = settings(max_examples=60, deadline=None)
angles = lambda n: vectors(n, -7.0, 7.0)  # noqa: E731
speeds = lambda n: vectors(n, -5.0, 5.0)  # noqa: E731


@st.composite
def arm_state(draw, n_min: int = 1, n_max: int = 4, viscous: bool = False):
    n, theta = draw(arm_and_theta(n_min, n_max, viscous))
    return n, theta, draw(angles(n)), draw(speeds(n))


@SETTINGS
@given(arm_state())
def test_mdot_minus_2vm_is_skew_symmetric(case):
    n, theta, q, v = case
    arm = arm_for(theta, n)
    Mdot = np.einsum("jkl,j->kl", arm.dM(q, theta), v)
    Vm = arm.Vm(q, v, theta)
    W = Mdot - 2 * Vm
    scale = max(1.0, np.abs(Mdot).max(), np.abs(Vm).max())
    assert np.abs(W + W.T).max() <= 1e-9 * scale
    # and the quadratic form vanishes: x' (Mdot - 2 Vm) x = 0
    x = np.linspace(-1.0, 1.0, n) + 0.3
    assert abs(x @ W @ x) <= 1e-9 * scale * (x @ x)


@SETTINGS
@given(arm_state())
def test_vm_is_linear_in_v_and_mdot_equals_vm_plus_vm_transpose(case):
    """Christoffel form: Vm + Vm' = Mdot exactly (equivalent to skew-symmetry), Vm(q, a v + w) linear."""
    n, theta, q, v = case
    arm = arm_for(theta, n)
    Mdot = np.einsum("jkl,j->kl", arm.dM(q, theta), v)
    Vm = arm.Vm(q, v, theta)
    assert_close(Vm + Vm.T, Mdot, 1e-10, "Vm + Vm' = Mdot")
    w = v[::-1] - 0.5
    assert_close(arm.Vm(q, 2.5 * v + w, theta), 2.5 * Vm + arm.Vm(q, w, theta), 1e-10, "linearity")


@SETTINGS
@given(arm_state())
def test_dM_matches_central_differences(case):
    n, theta, q, _ = case
    arm = arm_for(theta, n)
    h = 1e-5
    fd = np.empty((n, n, n))
    for j in range(n):
        e = np.zeros(n)
        e[j] = h
        fd[j] = (arm.M(q + e, theta) - arm.M(q - e, theta)) / (2 * h)
    scale = max(1.0, np.abs(arm.M(q, theta)).max())
    assert np.abs(arm.dM(q, theta) - fd).max() <= 1e-7 * scale


@SETTINGS
@given(arm_state())
def test_dG_matches_central_differences(case):
    n, theta, q, _ = case
    arm = arm_for(theta, n)
    h = 1e-5
    fd = np.empty((n, n))
    for j in range(n):
        e = np.zeros(n)
        e[j] = h
        fd[:, j] = (arm.G(q + e, theta) - arm.G(q - e, theta)) / (2 * h)
    at = PlanarLayout(n)
    scale = max(1.0, np.abs(arm.G(q, theta)).max(), theta[at.gravity] * theta[at.mass].sum())
    assert np.abs(arm.dG(q, theta) - fd).max() <= 1e-7 * scale
    assert_close(arm.dG(q, theta), arm.dG(q, theta).T, 1e-12, "dG symmetric (Hessian of the potential)")


@SETTINGS
@given(arm_state())
def test_M_symmetric_positive_definite(case):
    n, theta, q, _ = case
    arm = arm_for(theta, n)
    M = arm.M(q, theta)
    assert_close(M, M.T, 1e-13, "M symmetric")
    np.linalg.cholesky(M)  # raises if not positive definite
    # M = (translational kinetic energy, PSD) + sum_i I_i u_i u_i' with u_i = [1..1 (i ones), 0..0]
    inertia = theta[PlanarLayout(n).inertia]
    U = np.tril(np.ones((n, n)))  # row i is u_i
    R = U.T @ np.diag(inertia) @ U
    lam_min = np.linalg.eigvalsh(M).min()
    assert lam_min >= np.linalg.eigvalsh(R).min() - 1e-12 * max(1.0, np.abs(M).max())
    assert np.linalg.eigvalsh(M - R).min() >= -1e-12 * max(1.0, np.abs(M).max())


@SETTINGS
@given(arm_state(), st.floats(-10.0, 10.0))
def test_M_and_Vm_independent_of_first_joint(case, shift):
    n, theta, q, v = case
    arm = arm_for(theta, n)
    q2 = q.copy()
    q2[0] += shift
    assert_close(arm.M(q2, theta), arm.M(q, theta), 1e-11, "M(q1 + shift)")
    assert_close(arm.Vm(q2, v, theta), arm.Vm(q, v, theta), 1e-11, "Vm(q1 + shift)")
    assert np.abs(arm.dM(q, theta)[0]).max() <= 1e-12 * max(1.0, np.abs(arm.M(q, theta)).max())


@SETTINGS
@given(arm_state())
def test_gravity_without_g_vanishes_and_is_linear_in_g(case):
    n, theta, q, _ = case
    arm = arm_for(theta, n)
    t0, t2 = theta.copy(), theta.copy()
    g = PlanarLayout(n).gravity
    t0[g] = 0.0
    t2[g] = 2.0 * theta[g]
    assert np.all(arm.G(q, t0) == 0.0)
    assert_close(arm.G(q, t2), 2.0 * arm.G(q, theta), 1e-12, "G linear in g")


@settings(max_examples=40, deadline=None)
@given(arm_state())
def test_coriolis_vector_against_pinocchio_rnea(case):
    n, theta, q, v = case
    arm = arm_for(theta, n)
    model = pin_model(theta, n)
    data = model.createData()
    coriolis = pin.rnea(model, data, q, v, np.zeros(n)) - pin.computeGeneralizedGravity(model, data, q)
    assert_close(arm.Vm(q, v, theta) @ v, coriolis, 1e-10, "Vm v vs rnea(q, v, 0) - G")


# --- batching and broadcasting --------------------------------------------------------------------------
def _rows(rng: np.random.Generator, n: int, B: int):
    return rng.uniform(-4, 4, (B, n)), rng.normal(0, 2, (B, n)), rng.normal(0, 3, (B, n))


@settings(max_examples=25, deadline=None)
@given(st.integers(1, 4), st.integers(0, 2**32 - 1), st.booleans())
def test_batch_equals_row_by_row(n, seed, theta_batched):
    rng = np.random.default_rng(seed)
    B = 5
    base = random_theta(rng, n, viscous=True)
    arm = arm_for(base, n)
    q, v, T = _rows(rng, n, B)
    thetas = np.stack([random_theta(rng, n, viscous=True) for _ in range(B)]) if theta_batched else None
    th_all = thetas if theta_batched else base
    batched = {
        "M": arm.M(q, th_all),
        "dM": arm.dM(q, th_all),
        "christoffel": arm.christoffel(q, th_all),
        "Vm": arm.Vm(q, v, th_all),
        "G": arm.G(q, th_all),
        "dG": arm.dG(q, th_all),
        "fwd": arm.forward_dynamics(q, v, T, th_all),
    }
    assert batched["M"].shape == (B, n, n)
    assert batched["dM"].shape == (B, n, n, n)
    assert batched["G"].shape == (B, n)
    for b in range(B):
        th = thetas[b] if theta_batched else base
        single = {
            "M": arm.M(q[b], th),
            "dM": arm.dM(q[b], th),
            "christoffel": arm.christoffel(q[b], th),
            "Vm": arm.Vm(q[b], v[b], th),
            "G": arm.G(q[b], th),
            "dG": arm.dG(q[b], th),
            "fwd": arm.forward_dynamics(q[b], v[b], T[b], th),
        }
        for key, val in single.items():
            assert_close(batched[key][b], val, 1e-12, f"batch row {b}: {key}")
    if theta_batched:
        assert_close(arm.viscous(thetas), thetas[:, PlanarLayout(n).viscous], 0.0, "viscous")


@settings(max_examples=15, deadline=None)
@given(st.integers(1, 4), st.integers(0, 2**32 - 1))
def test_broadcast_configurations_against_parameters(n, seed):
    """q (Nq, 1, n) with theta (1, Nth, P) gives the (Nq, Nth) grid of single evaluations."""
    rng = np.random.default_rng(seed)
    Nq, Nth = 4, 3
    thetas = np.stack([random_theta(rng, n, viscous=True) for _ in range(Nth)])
    arm = arm_for(thetas[0], n)
    q = rng.uniform(-4, 4, (Nq, n))
    v = rng.normal(0, 2, (Nq, n))
    T = rng.normal(0, 3, (Nq, n))
    Q, V, TT, TH = q[:, None, :], v[:, None, :], T[:, None, :], thetas[None, :, :]
    grid = {
        "M": arm.M(Q, TH),
        "dM": arm.dM(Q, TH),
        "Vm": arm.Vm(Q, V, TH),
        "G": arm.G(Q, TH),
        "dG": arm.dG(Q, TH),
        "fwd": arm.forward_dynamics(Q, V, TT, TH),
    }
    assert grid["M"].shape == (Nq, Nth, n, n)
    assert grid["dM"].shape == (Nq, Nth, n, n, n)
    assert grid["Vm"].shape == (Nq, Nth, n, n)
    assert grid["G"].shape == (Nq, Nth, n)
    assert grid["dG"].shape == (Nq, Nth, n, n)
    assert grid["fwd"].shape == (Nq, Nth, n)
    for a in range(Nq):
        for b in range(Nth):
            th = thetas[b]
            assert_close(grid["M"][a, b], arm.M(q[a], th), 1e-12, "M grid")
            assert_close(grid["dM"][a, b], arm.dM(q[a], th), 1e-12, "dM grid")
            assert_close(grid["Vm"][a, b], arm.Vm(q[a], v[a], th), 1e-12, "Vm grid")
            assert_close(grid["G"][a, b], arm.G(q[a], th), 1e-12, "G grid")
            assert_close(grid["dG"][a, b], arm.dG(q[a], th), 1e-12, "dG grid")
            assert_close(grid["fwd"][a, b], arm.forward_dynamics(q[a], v[a], T[a], th), 1e-12, "fwd grid")


def test_single_theta_broadcasts_over_batched_q():
    """theta (P,) against q (Nq, 1, n) and (1, Nth, P) against q (n,)."""
    rng = np.random.default_rng(3)
    n = 3
    thetas = np.stack([random_theta(rng, n) for _ in range(4)])
    arm = arm_for(thetas[0], n)
    q = rng.uniform(-3, 3, (5, 1, n))
    assert arm.M(q, thetas[0]).shape == (5, 1, n, n)
    out = arm.M(q[0, 0], thetas[None])
    assert out.shape == (1, 4, n, n)
    for b in range(4):
        assert_close(out[0, b], arm.M(q[0, 0], thetas[b]), 1e-12, "M")
