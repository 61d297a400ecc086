"""URDF robots as chains (`certify.model.spatial.urdf`): the shipped Panda against Pinocchio's own model of
the same file (fingers locked), a random DH arm written out as a URDF with random joint axes giving the DH
arm's dynamics, and the errors that name the joint or frame."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from certify.model.spatial import chain as C
from certify.model.spatial.urdf import UrdfError, urdf_chain

PANDA = Path(__file__).resolve().parents[3] / "problems" / "robots" / "panda.urdf"
JOINTS = [f"panda_joint{i}" for i in range(1, 8)]
TOL = 1e-10


def _close(a, b, what):
    assert np.abs(a - b).max() <= TOL * (1 + np.abs(b).max()), (what, np.abs(a - b).max())


def _dynamics(ch, pi, q, v, g):
    kin = C.kinematics(ch, q)
    Vm = np.einsum("ijk,i->kj", C.christoffel(C.mass_matrix_derivative(kin, pi)), v)
    return C.mass_matrix(kin, pi), Vm, C.gravity_torque(kin, pi, g), C.gravity_derivative(kin, pi, g)


def test_the_panda_chain_is_pinocchios_model_of_the_file():
    u = urdf_chain(PANDA, JOINTS, "panda_link8")
    model, data = u.model, u.model.createData()
    assert model.nq == 7 and np.allclose(u.flange_p, [0, 0, 0.107])
    pi = C.origin_inertia(u.masses, u.coms, u.inertias)
    rng = np.random.default_rng(0)
    for _ in range(10):
        q, v = rng.uniform(u.limits[:, 0], u.limits[:, 1]), rng.normal(size=7)
        M, Vm, G, dG = _dynamics(u.chain, pi, q, v, model.gravity.linear)
        Mp = pin.crba(model, data, q)
        _close(M, np.triu(Mp) + np.triu(Mp, 1).T, "M")
        _close(Vm, pin.computeCoriolisMatrix(model, data, q, v), "Vm")
        _close(G, pin.computeGeneralizedGravity(model, data, q), "G")
        _close(dG, pin.computeGeneralizedGravityDerivatives(model, data, q), "dG")


def _random_rotation(rng) -> np.ndarray:
    Q, R = np.linalg.qr(rng.normal(size=(3, 3)))
    Q = Q * np.sign(np.diag(R))
    return Q if np.linalg.det(Q) > 0 else -Q


def _fmt(x) -> str:
    return " ".join(repr(float(v)) for v in np.ravel(x))


def _urdf_of(table: C.DHTable, masses, coms, inertias, rng) -> str:
    """The DH arm as a URDF whose joint i turns about a random axis u_i = A_i z of its own frame: link i's
    frame is the chain's joint frame times A_i', so joint i's origin is ``A_{i-1} X_i A_i'`` and body i's
    inertial frame ``A_i B_i`` (X, B the DH chain's placements)."""
    ch = table.chain
    A = [_random_rotation(rng) for _ in range(table.n)]
    links = ['<link name="base"/>']
    joints = []
    prev = np.eye(3)
    for i in range(table.n):
        R, p = prev @ ch.X_R[i] @ A[i].T, prev @ ch.X_p[i]
        axis = A[i] @ np.array([0.0, 0.0, 1.0])
        Rb, pb = A[i] @ ch.B_R[i], A[i] @ ch.B_p[i]
        com = pb + Rb @ coms[i]
        I = inertias[i]
        links.append(
            f'<link name="l{i}"><inertial><origin xyz="{_fmt(com)}" rpy="{_fmt(pin.rpy.matrixToRpy(Rb))}"/>'
            f'<mass value="{float(masses[i])!r}"/><inertia ixx="{float(I[0, 0])!r}" ixy="{float(I[0, 1])!r}" '
            f'ixz="{float(I[0, 2])!r}" iyy="{float(I[1, 1])!r}" iyz="{float(I[1, 2])!r}" '
            f'izz="{float(I[2, 2])!r}"/></inertial></link>')
        parent = "base" if i == 0 else f"l{i - 1}"
        joints.append(
            f'<joint name="j{i}" type="revolute"><parent link="{parent}"/><child link="l{i}"/>'
            f'<origin xyz="{_fmt(p)}" rpy="{_fmt(pin.rpy.matrixToRpy(R))}"/><axis xyz="{_fmt(axis)}"/>'
            '<limit lower="-3" upper="3" effort="1" velocity="1"/></joint>')
        prev = A[i]
    links.append('<link name="flange"/>')
    joints.append(f'<joint name="fix" type="fixed"><parent link="l{table.n - 1}"/><child link="flange"/>'
                  '<origin xyz="0 0 0.1" rpy="0 0 0"/></joint>')
    return '<robot name="dh">' + "".join(links) + "".join(joints) + "</robot>"


@settings(max_examples=15, deadline=None)
@given(st.integers(0, 100_000), st.integers(1, 7), st.sampled_from(["standard", "modified"]))
def test_a_dh_arm_written_as_a_urdf_has_the_same_dynamics(tmp_path_factory, seed, n, convention):
    rng = np.random.default_rng(seed)
    table = C.DHTable(convention, rng.uniform(-0.5, 0.5, n), rng.uniform(-0.5, 0.5, n),
                      rng.uniform(-np.pi, np.pi, n), rng.uniform(-1, 1, n))
    masses, coms = rng.uniform(0.5, 10, n), rng.uniform(-0.2, 0.2, (n, 3))
    B = rng.normal(size=(n, 3, 3))
    inertias = 0.05 * B @ np.swapaxes(B, -1, -2) + 0.001 * np.eye(3)
    path = tmp_path_factory.mktemp("urdf") / "arm.urdf"
    path.write_text(_urdf_of(table, masses, coms, inertias, rng))
    u = urdf_chain(path, [f"j{i}" for i in range(n)], "flange")
    g = rng.normal(size=3) * 5
    q, v = rng.uniform(-3, 3, n), rng.normal(size=n)
    want = _dynamics(table, C.origin_inertia(masses, coms, inertias), q, v, g)
    got = _dynamics(u.chain, C.origin_inertia(u.masses, u.coms, u.inertias), q, v, g)
    for a, b, what in zip(got, want, ("M", "Vm", "G", "dG"), strict=True):
        _close(a, b, what)


@pytest.mark.parametrize(("joints", "flange", "message"), [
    (JOINTS[:6] + ["panda_joint9"], "panda_link8", "joint 'panda_joint9' is not in the URDF"),
    ([JOINTS[1], JOINTS[0]] + JOINTS[2:], "panda_link8", "listed base to tip"),
    (JOINTS, "panda_link9", "frame 'panda_link9' (the flange) is not in the URDF"),
    (JOINTS, "panda_link3", "does not ride on the last actuated joint 'panda_joint7'"),
    (JOINTS + ["panda_finger_joint1"], "panda_leftfinger", "'panda_finger_joint1' is a PY joint"),
])
def test_errors_name_the_joint_or_frame(joints, flange, message):
    with pytest.raises(UrdfError) as info:
        urdf_chain(PANDA, joints, flange)
    assert message in str(info.value)
