"""The spatial chain's dynamics (`certify.model.spatial.chain`) against Pinocchio and against the planar arm.

Random chains of 1 to 7 revolute joints in both DH conventions, with random offsets, physically consistent
inertias, rotor inertias and gravity: M (crba), G (generalized gravity), Vm (Pinocchio's Coriolis matrix,
which is the Christoffel one), dM through ``Mdot = Vm + Vm'`` (Pinocchio's C), and dG (Pinocchio's gravity
derivatives), each to 1e-10 relative to the matrix's size. A planar arm written as a DH table, in both
conventions, gives the planar model's M, Vm and G.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from hypothesis import given, settings
from hypothesis import strategies as st

from certify.model.planar import PlanarLayout, point_arm
from certify.model.spatial.chain import (
    DHTable,
    christoffel,
    gravity_derivative,
    gravity_torque,
    kinematics,
    mass_matrix,
    mass_matrix_derivative,
    origin_inertia,
)
from certify.model.spatial.pinocchio import pinocchio_chain

TOL = 1e-10


def _chain(rng, n, convention):
    table = DHTable(convention, rng.uniform(-0.6, 0.6, n), rng.uniform(-0.6, 0.6, n),
                    rng.uniform(-np.pi, np.pi, n), rng.uniform(-1, 1, n))
    masses = rng.uniform(0.2, 20, n)
    coms = rng.uniform(-0.3, 0.3, (n, 3))
    A = rng.normal(size=(n, 3, 3))
    inertias = 0.05 * A @ np.swapaxes(A, -1, -2) + 0.001 * np.eye(3)  # positive definite: consistent
    armature = rng.uniform(0, 1, n) * rng.integers(0, 2)
    gravity = rng.normal(size=3) * 5
    return table, masses, coms, inertias, armature, gravity


def _close(a, b, what):
    scale = 1.0 + np.abs(b).max()
    assert np.abs(a - b).max() <= TOL * scale, (what, np.abs(a - b).max(), scale)


def _sym(M):
    return np.triu(M) + np.triu(M, 1).T


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 100_000), st.integers(1, 7), st.sampled_from(["standard", "modified"]))
def test_dynamics_agree_with_pinocchio(seed, n, convention):
    rng = np.random.default_rng(seed)
    table, masses, coms, inertias, armature, gravity = _chain(rng, n, convention)
    model = pinocchio_chain(table, masses, coms, inertias, armature, gravity)
    data = model.createData()
    pi = origin_inertia(masses, coms, inertias)
    q, v = rng.uniform(-4, 4, n), rng.normal(size=n)
    kin = kinematics(table, q)
    dM = mass_matrix_derivative(kin, pi)
    Vm = np.einsum("...ijk,...i->...kj", christoffel(dM), v)
    _close(mass_matrix(kin, pi, armature), _sym(pin.crba(model, data, q)), "M")
    _close(gravity_torque(kin, pi, gravity), pin.computeGeneralizedGravity(model, data, q), "G")
    C = pin.computeCoriolisMatrix(model, data, q, v)
    _close(Vm, C, "Vm")
    _close(np.einsum("k...,k->...", dM, v), C + C.T, "dM")  # Mdot = C + C'
    _close(gravity_derivative(kin, pi, gravity), pin.computeGeneralizedGravityDerivatives(model, data, q),
           "dG")


def test_origin_inertia_is_pinocchios_spatial_inertia_at_the_origin():
    rng = np.random.default_rng(1)
    _, masses, coms, inertias, _, _ = _chain(rng, 5, "standard")
    pi = origin_inertia(masses, coms, inertias)
    for i in range(5):
        S = pin.Inertia(masses[i], coms[i], inertias[i]).matrix()
        Io = S[3:, 3:]
        np.testing.assert_allclose(pi[i, 0], masses[i])
        np.testing.assert_allclose(pi[i, 1:4], masses[i] * coms[i])
        upper = Io[[0, 0, 0, 1, 1, 2], [0, 1, 2, 1, 2, 2]]
        np.testing.assert_allclose(pi[i, 4:], upper, rtol=1e-14, atol=1e-15)


def test_batches_equal_row_by_row():
    rng = np.random.default_rng(2)
    table, masses, coms, inertias, armature, gravity = _chain(rng, 6, "modified")
    pi = origin_inertia(masses, coms, inertias)
    Q = rng.uniform(-3, 3, (4, 6))
    kin = kinematics(table, Q)
    M, dM = mass_matrix(kin, pi, armature), mass_matrix_derivative(kin, pi)
    G = gravity_torque(kin, pi, gravity)
    dG = gravity_derivative(kin, pi, gravity)
    pis = np.stack([pi * s for s in (1.0, 0.5, 2.0, 1.5)])  # a batch of parameters against a batch of q
    Mb = mass_matrix(kin, pis, armature)
    for r in range(4):
        k1 = kinematics(table, Q[r])
        np.testing.assert_allclose(M[r], mass_matrix(k1, pi, armature), rtol=1e-13, atol=1e-13)
        np.testing.assert_allclose(dM[r], mass_matrix_derivative(k1, pi), rtol=1e-13, atol=1e-13)
        np.testing.assert_allclose(G[r], gravity_torque(k1, pi, gravity), rtol=1e-13, atol=1e-13)
        np.testing.assert_allclose(dG[r], gravity_derivative(k1, pi, gravity), rtol=1e-13, atol=1e-13)
        np.testing.assert_allclose(Mb[r], mass_matrix(k1, pis[r], armature), rtol=1e-13, atol=1e-13)


@settings(max_examples=20, deadline=None)
@given(st.integers(0, 100_000), st.integers(1, 4), st.sampled_from(["standard", "modified"]))
def test_a_planar_arm_as_a_dh_table_is_the_planar_model(seed, n, convention):
    """Lengths along x, alpha 0, gravity -y in the plane: the DH chain gives the planar arm's M, Vm and G
    (standard: frame i at the end of link i, so its centre of mass sits at (c_x - l_i, c_y); modified:
    frame i at joint i, and row i's a is the length of link i - 1)."""
    rng = np.random.default_rng(seed)
    lay = PlanarLayout(n)
    th = np.zeros(lay.size)
    L, m = rng.uniform(0.2, 1, n), rng.uniform(0.5, 3, n)
    cx, cy, J = rng.uniform(0, 0.5, n), rng.uniform(-0.1, 0.1, n), rng.uniform(0.01, 0.2, n)
    th[lay.length], th[lay.mass], th[lay.com_x], th[lay.com_y], th[lay.inertia] = L, m, cx, cy, J
    th[lay.gravity] = 9.81
    planar = point_arm(th, n)
    if convention == "standard":
        table = DHTable("standard", L, np.zeros(n), np.zeros(n), np.zeros(n))
        coms = np.stack([cx - L, cy, np.zeros(n)], -1)
    else:
        table = DHTable("modified", np.concatenate([[0.0], L[:-1]]), np.zeros(n), np.zeros(n), np.zeros(n))
        coms = np.stack([cx, cy, np.zeros(n)], -1)
    inertias = np.zeros((n, 3, 3))
    inertias[:, 2, 2] = J
    pi = origin_inertia(m, coms, inertias)
    q, v = rng.uniform(-4, 4, n), rng.normal(size=n)
    kin = kinematics(table, q)
    _close(mass_matrix(kin, pi), planar.M(q, th), "M")
    Vm = np.einsum("ijk,i->kj", christoffel(mass_matrix_derivative(kin, pi)), v)
    _close(Vm, planar.Vm(q, v, th), "Vm")
    _close(gravity_torque(kin, pi, np.array([0.0, -9.81, 0.0])), planar.G(q, th), "G")
