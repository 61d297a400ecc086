"""The DH arms problems/puma560-payload.yaml and problems/ur5-payload.yaml hold the published numbers they say
they do.

Both parse with every check of the loader (inertias consistent over their boxes, the trajectory inside the
joint limits), have 6 joints, and their nominal M is symmetric positive definite with its smallest eigenvalue
at least the smallest rotor inertia. The PUMA 560 reproduces, to their printed 4 decimals, the numbers that
Robotics Toolbox for Python's own tests (tests/test_DHRobot.py) print for its Puma560 at the pose qn: M
(``inertia``), G (``gravload``), ``itorque``, ``rne``, the Coriolis matrix (``coriolis``) and the forward
dynamics with its friction (``accel``); once the toolbox's two inconsistent inertias that the spec corrects
are put back, and with no payload. The correction changes M[0][0] alone. The UR5 matches the same toolbox's
recursive Newton-Euler built from the spec's own numbers (roboticstoolbox-python 1.5.0, printed to 4
decimals), an implementation independent of `certify.model.spatial`.
"""

from __future__ import annotations

import dataclasses
import itertools
from math import pi
from pathlib import Path

import numpy as np
import pytest

from certify.model import manipulator_for
from certify.spec import load

ROOT = Path(__file__).resolve().parents[3]
WHERE = {"puma560-payload.yaml": ROOT / "problems", "ur5-payload.yaml": ROOT / "problems"}
FILES = tuple(WHERE)
KEYS = ("xx", "yy", "zz", "xy", "xz", "yz")
DECIMALS = 1.5e-4  # numpy's assert_array_almost_equal(..., decimal=4), as the toolbox's tests compare


def _spec(name: str, monkeypatch):
    """The full spec, as the loader reads it."""
    path = WHERE[name] / name
    return load.parse_spec(path.read_text(), str(path))


@pytest.fixture(params=FILES, ids=lambda f: f.removesuffix(".yaml"))
def shipped(request, monkeypatch):
    spec = _spec(request.param, monkeypatch)
    return spec, manipulator_for(spec.robot)


def _theta(arm, **changes) -> np.ndarray:
    """theta_k with entries changed by key path (``robot.payload.mass=0``: pass a dict)."""
    th = arm.theta_k.copy()
    for name, value in changes.items():
        th[arm.box.names.index(name)] = value
    return th


def test_they_parse_with_six_joints_and_consistent_inertias(shipped):
    spec, arm = shipped
    assert spec.robot.kind == "dh" and spec.robot.n == 6 and arm.n == 6
    assert spec.robot.convention == "standard" and spec.robot.payload is not None
    bodies = [b.inertia for b in spec.robot.links] + [spec.robot.payload.inertia]
    for i, inertia in enumerate(bodies):
        ends = [(getattr(inertia, k).lo, getattr(inertia, k).hi) for k in KEYS]
        for xx, yy, zz, xy, xz, yz in itertools.product(*ends):
            moments = np.linalg.eigvalsh(np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]]))
            assert moments.min() >= 0, (i, moments)
            assert moments.max() <= moments.sum() - moments.max() + 1e-15, (i, moments)  # triangle inequality


def test_nominal_M_is_symmetric_positive_definite_above_the_rotor_inertias(shipped):
    spec, arm = shipped
    armature = min(j.armature.lo for j in spec.robot.joints)
    assert armature > 0
    lo = np.array([lim[0] for lim in (j.limits for j in spec.robot.joints)], float)
    hi = np.array([lim[1] for lim in (j.limits for j in spec.robot.joints)], float)
    rng = np.random.default_rng(11)
    offset = np.asarray(spec.trajectory.offset, float)
    for q in (np.zeros(6), offset, *rng.uniform(lo, hi, (8, 6))):
        for th in (arm.theta_k, arm.box.lo, arm.box.hi):
            M = arm.M(q, th)
            assert np.abs(M - M.T).max() <= 1e-12 * np.abs(M).max()
            assert np.linalg.eigvalsh(M).min() >= armature * (1 - 1e-9)


# --- PUMA 560 against Robotics Toolbox for Python ---------------------------------------------------------
QN = np.array([0, pi / 4, pi, 0, pi / 4, 0])  # the toolbox's qn, "nominal table top picking pose"
# the toolbox's motor data (Puma560.py): Jm, G, B at the motor, Coulomb Tc+ and Tc- at the motor
JM = np.array([200e-6, 200e-6, 200e-6, 33e-6, 33e-6, 33e-6])
GEAR = np.array([-62.6111, 107.815, -53.7063, 76.0364, 71.923, 76.686])
B = np.array([1.48e-3, 0.817e-3, 1.38e-3, 71.2e-6, 82.6e-6, 36.7e-6])
TC_PLUS = np.array([0.395, 0.126, 0.132, 11.2e-3, 9.26e-3, 3.96e-3])
TC_MINUS = np.array([-0.435, -0.071, -0.105, -16.9e-3, -14.5e-3, -10.5e-3])
# roboticstoolbox-python tests/test_DHRobot.py, Puma560 at qn
INERTIA_QN = [
    [3.6594, -0.4044, 0.1006, -0.0025, 0.0000, -0.0000],
    [-0.4044, 4.4137, 0.3509, 0.0000, 0.0024, 0.0000],
    [0.1006, 0.3509, 0.9378, 0.0000, 0.0015, 0.0000],
    [-0.0025, 0.0000, 0.0000, 0.1925, 0.0000, 0.0000],
    [0.0000, 0.0024, 0.0015, 0.0000, 0.1713, 0.0000],
    [-0.0000, 0.0000, 0.0000, 0.0000, 0.0000, 0.1941],
]
GRAVLOAD_QN = [-0.0000, 31.6399, 6.0351, 0.0000, 0.0283, 0]
ITORQUE_QN = [3.1500, 9.4805, 3.6189, 0.1901, 0.3519, 0.5823]  # itorque(qn, qdd = [1, 2, 3, 1, 2, 3])
RNE_QN_Z_O = [3.35311, 36.0025, 7.42596, 0.190043, 0.203441, 0.194133]  # rne(qn, qd = 0, qdd = 1)
RNE_QN_O_O_G0 = [32.4952, 29.2271, 11.7085, 1.45452, 1.27086, 0.713781]  # rne(qn, 1, 1, gravity = 0)
CORIOLIS_QN = [  # coriolis(qn, qd = [1, 2, 3, 1, 2, 3])
    [-0.1735, -2.0494, -0.1178, -0.0002, -0.0045, 0.0001],
    [0.6274, 1.1572, 1.9287, -0.0015, -0.0003, -0.0000],
    [-0.3608, -0.7734, -0.0018, -0.0009, -0.0064, -0.0000],
    [0.0011, 0.0005, -0.0001, 0.0002, 0.0002, -0.0001],
    [-0.0002, 0.0028, 0.0046, -0.0002, -0.0000, -0.0000],
    [0.0001, 0.0000, 0.0000, 0.0000, 0.0000, 0],
]
ACCEL_QN = [-7.4102, -9.8432, -10.9694, -4.4314, -0.9881, 21.0228]  # accel(qn, qd, torque) below
ACCEL_QD = np.array([0.1, 0.2, 0.8, 0.2, 0.5, 1.0])
ACCEL_TORQUE = np.array([1.0, 3.2, 1.8, 0.1, 0.7, 4.6])
# computed with roboticstoolbox-python 1.5.0, Puma560().gravload(qz), .inertia(qz), printed to 4 decimals
GRAVLOAD_QZ = [0.0, 37.4837, 0.2489, 0.0, 0.0, 0.0]
INERTIA_QZ = [
    [3.9611, -0.1627, -0.1389, 0.0016, -0.0004, 0.0],
    [-0.1627, 4.4566, 0.3727, 0.0, 0.0019, 0.0],
    [-0.1389, 0.3727, 0.9387, 0.0, 0.0019, 0.0],
    [0.0016, 0.0, 0.0, 0.1924, 0.0, 0.0],
    [-0.0004, 0.0019, 0.0019, 0.0, 0.1713, 0.0],
    [0.0, 0.0, 0.0, 0.0, 0.0, 0.1941],
]
# the toolbox's own values of the two inertias the spec corrects, and no payload
TOOLBOX = {"robot.payload.mass": 0.0, "robot.links[0].inertia.xx": 0.0, "robot.links[0].inertia.zz": 0.0,
           "robot.links[2].inertia.zz": 0.0125}


@pytest.fixture(scope="module")
def puma():
    with pytest.MonkeyPatch.context() as mp:
        spec = _spec("puma560-payload.yaml", mp)
    return spec, manipulator_for(spec.robot)


def _close(actual, expected, what):
    err = np.abs(np.asarray(actual, float) - np.asarray(expected, float)).max()
    assert err < DECIMALS, (what, err, np.round(actual, 5))


def test_the_puma_rotors_and_friction_are_the_toolbox_motors_reflected(puma):
    spec, _ = puma
    armature = [j.armature.nominal for j in spec.robot.joints]
    viscous = [v.nominal for v in spec.robot.friction.viscous]
    # to the digits written: the toolbox's rne adds G^2 Jm qdd; its Link.friction is G^2 B qd at the joint
    np.testing.assert_allclose(armature, JM * GEAR**2, rtol=0, atol=5e-7)
    np.testing.assert_allclose(viscous, B * GEAR**2, rtol=0, atol=5e-5)


def test_the_puma_reproduces_the_toolbox_at_qn(puma):
    _, arm = puma
    th = _theta(arm, **TOOLBOX)
    M, G = arm.M(QN, th), arm.G(QN, th)
    _close(M, INERTIA_QN, "inertia(qn)")
    _close(G, GRAVLOAD_QN, "gravload(qn)")
    _close(M @ np.array([1, 2, 3, 1, 2, 3.0]), ITORQUE_QN, "itorque(qn, qdd)")
    _close(M @ np.ones(6) + G, RNE_QN_Z_O, "rne(qn, 0, 1)")
    _close(arm.Vm(QN, np.array([1, 2, 3, 1, 2, 3.0]), th), CORIOLIS_QN, "coriolis(qn, qd)")


def test_the_puma_reproduces_the_toolbox_at_qz(puma):
    _, arm = puma
    th = _theta(arm, **TOOLBOX)
    _close(arm.M(np.zeros(6), th), INERTIA_QZ, "inertia(qz)")
    _close(arm.G(np.zeros(6), th), GRAVLOAD_QZ, "gravload(qz)")


def test_the_puma_reproduces_the_toolbox_with_its_friction(puma):
    """Viscous friction B G^2 (the spec's, exact here) and the toolbox's Coulomb |G| Tc, which the spec leaves
    out: the friction torque on the right-hand side of plant (1)."""
    _, arm = puma
    exact = {f"robot.friction.viscous[{i}]": B[i] * GEAR[i] ** 2 for i in range(6)}
    exact |= {f"robot.joints[{i}].armature": JM[i] * GEAR[i] ** 2 for i in range(6)}
    th = _theta(arm, **TOOLBOX, **exact)
    o = np.ones(6)
    coulomb = np.abs(GEAR) * TC_PLUS
    tau = arm.M(QN, th) @ o + arm.Vm(QN, o, th) @ o + arm.viscous(th) * o + coulomb
    _close(tau, RNE_QN_O_O_G0, "rne(qn, 1, 1, gravity 0)")
    coulomb = np.abs(GEAR) * np.where(ACCEL_QD > 0, TC_PLUS, TC_MINUS)
    _close(arm.forward_dynamics(QN, ACCEL_QD, ACCEL_TORQUE, th, coulomb), ACCEL_QN, "accel(qn, qd, torque)")


def test_the_puma_corrections_change_M00_alone(puma):
    """Link 1 turns about its y axis only (xx, zz do not enter M); link 3's zz enters M[0][0] alone, as
    0.0075 (z0 . z3)^2: (z0 . z3)^2 is 1 at qz (the forearm upright) and 1/2 at qn."""
    _, arm = puma
    shipped, toolbox = _theta(arm, **{"robot.payload.mass": 0.0}), _theta(arm, **TOOLBOX)
    for q, share in ((np.zeros(6), 1.0), (QN, 0.5)):
        dM = arm.M(q, shipped) - arm.M(q, toolbox)
        expected = np.zeros((6, 6))
        expected[0, 0] = 0.0075 * share
        np.testing.assert_allclose(dM, expected, atol=1e-12)
        np.testing.assert_allclose(arm.G(q, shipped), arm.G(q, toolbox), atol=1e-12)


# --- UR5 against the toolbox's recursive Newton-Euler on the spec's numbers --------------------------------
UR5_HOME = np.array([0, -1.0, 1.5, -2.0, -pi / 2, 0])  # the spec's trajectory offset
UR5_G_QZ = [0.0, -53.8002, -15.6416, 0.0, 0.0, 0.0]
UR5_G_HOME = [0.0, -35.7961, -15.1789, -1.4521, 0.0, 0.0]
UR5_M_HOME = [
    [2.1430, -0.2283, 0.0656, 0.0050, 0.0232, -0.0001],
    [-0.2283, 2.5492, 0.7756, 0.0954, 0.0, 0.0],
    [0.0656, 0.7756, 1.0100, 0.0777, 0.0, 0.0],
    [0.0050, 0.0954, 0.0777, 0.0682, 0.0, 0.0],
    [0.0232, 0.0, 0.0, 0.0, 0.0538, 0.0],
    [-0.0001, 0.0, 0.0, 0.0, 0.0, 0.0501],
]


def test_the_ur5_matches_the_toolbox_on_its_own_numbers(monkeypatch):
    arm = manipulator_for(_spec("ur5-payload.yaml", monkeypatch).robot)
    th = _theta(arm, **{"robot.payload.mass": 0.0})
    _close(arm.G(np.zeros(6), th), UR5_G_QZ, "G(qz)")
    _close(arm.G(UR5_HOME, th), UR5_G_HOME, "G(home)")
    _close(arm.M(UR5_HOME, th), UR5_M_HOME, "M(home)")


@pytest.mark.parametrize("name", ["ur5", "panda"])
def test_the_full_range_benchmark_is_the_shipped_arm_with_the_arms_own_limits(name):
    """benchmarks/arms/NAME-full-range.yaml measures the shipped problems/NAME-payload.yaml over the arm's own
    joint ranges: the same robot but for its limits, the same trajectory."""
    shipped = load.load_spec(ROOT / "problems" / f"{name}-payload.yaml")
    full = load.load_spec(ROOT / "benchmarks" / "arms" / f"{name}-full-range.yaml")
    assert shipped.trajectory == full.trajectory
    box = np.array(shipped.robot.joint_limits, float)
    wide = np.array(full.robot.joint_limits, float)
    assert np.all(wide[:, 0] <= box[:, 0]) and np.all(box[:, 1] <= wide[:, 1])
    assert not np.array_equal(box, wide)
    if name == "panda":  # the same file, reached from another folder
        assert Path(shipped.robot.file).resolve() == Path(full.robot.file).resolve()
    assert _without_limits(shipped.robot) == _without_limits(full.robot)


def _without_limits(robot):
    """The robot with its joint limits (a DH arm's rows' too) and its file's path left out."""
    if robot.kind == "dh":
        rows = tuple(dataclasses.replace(j, limits=None) for j in robot.joints)
        robot = dataclasses.replace(robot, joints=rows)
    else:
        robot = dataclasses.replace(robot, file="")
    return dataclasses.replace(robot, joint_limits=None)
