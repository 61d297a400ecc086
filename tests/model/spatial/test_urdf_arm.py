"""URDF arms from their spec (`certify.model.spatial.from_urdf`): the shipped Panda with rotor inertias, an
uncertain link and a payload against Pinocchio's own reduced model of the file, the file rewritten at each
theta (every link's <inertial> put back with theta's numbers, the payload a link of its own fixed to the
flange), so that Pinocchio merges the locked bodies itself; and a 3-joint arm given both as a DH table and as
a URDF with the same M and G."""

from __future__ import annotations

import copy
import dataclasses
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
import yaml

import certify.spec.load as load
from certify.model import manipulator_for
from certify.model.spatial import SpatialArm
from certify.model.spatial.urdf import urdf_chain
from certify.spec.types import Uncertain

ROOT = Path(__file__).resolve().parents[3]
PANDA = ROOT / "problems" / "robots" / "panda.urdf"
JOINTS = [f"panda_joint{i}" for i in range(1, 8)]
TOL = 1e-10
KEYS = ("xx", "yy", "zz", "xy", "xz", "yz")
PANDA_ROBOT = {
    "kind": "urdf", "file": str(PANDA), "flange": "panda_link8", "joints": JOINTS, "gravity": [0, 0, -9.81],
    "armature": [0.1] * 7,
    "uncertainty": {"links": {"panda_link7": {"mass": {"rel": 0.1}, "com": {"abs": 0.01}},
                              "panda_hand": {"inertia": {"zz": {"rel": 0.05}}}}},
    "payload": {"mass": [0.0, 3.0], "com": [0.01, -0.02, 0.05],
                "inertia_per_kg": {"xx": 0.00167, "yy": 0.00167, "zz": 0.00167}},
}


def read_robot(robot: dict, directory: Path | str = ""):
    """The robot section read and checked by the loader (`_urdf_robot` or `_dh_robot`), as a spec would."""
    data = load._read_yaml(yaml.safe_dump(robot), "x.yaml")
    token = load._DIRECTORY.set(str(directory))
    try:
        return (load._urdf_robot if robot["kind"] == "urdf" else load._dh_robot)(data, "robot")[0]
    finally:
        load._DIRECTORY.reset(token)


def _close(a, b, what):
    assert np.abs(a - b).max() <= TOL * (1 + np.abs(b).max()), (what, np.abs(a - b).max())


def _sym(M):
    return np.triu(M) + np.triu(M, 1).T


def _fmt(x) -> str:
    return " ".join(repr(float(v)) for v in np.ravel(x))


def _rpy(rpy) -> np.ndarray:
    return pin.rpy.rpyToMatrix(*(float(a) for a in rpy))


def urdf_at(path: Path, arm: SpatialArm, robot, theta: np.ndarray) -> str:
    """The URDF text with every part's <inertial> set from theta (its com back in the link's frame, along
    the inertial rpy), the payload a link fixed to the flange, and the armature left to the model."""
    tree = ET.parse(path)
    root = tree.getroot()
    links = {e.get("name"): e for e in root.findall("link")}
    for part in arm.parts[:-1]:
        link = links[part.name]
        spec = next(x for x in robot.links if x.name == part.name)
        e = theta[list(part.entries)]
        for old in link.findall("inertial"):
            link.remove(old)
        inertial = ET.SubElement(link, "inertial")
        xyz = _rpy(spec.rpy) @ e[1:4]
        ET.SubElement(inertial, "origin", xyz=_fmt(xyz), rpy=_fmt(spec.rpy))
        ET.SubElement(inertial, "mass", value=repr(float(e[0])))
        entries = {f"i{k}": repr(float(v)) for k, v in zip(KEYS, e[4:], strict=True)}
        ET.SubElement(inertial, "inertia", **entries)
    pay = theta[arm.layout.payload]
    scale = pay[0] if arm.parts[-1].per_kg else 1.0
    link = ET.SubElement(root, "link", name="certify_payload")
    inertial = ET.SubElement(link, "inertial")
    ET.SubElement(inertial, "origin", xyz=_fmt(pay[1:4]), rpy="0 0 0")
    ET.SubElement(inertial, "mass", value=repr(float(pay[0])))
    entries = {f"i{k}": repr(float(v * scale)) for k, v in zip(KEYS, pay[4:], strict=True)}
    ET.SubElement(inertial, "inertia", **entries)
    joint = ET.SubElement(root, "joint", name="certify_payload_joint", type="fixed")
    ET.SubElement(joint, "parent", link=robot.flange)
    ET.SubElement(joint, "child", link="certify_payload")
    return ET.tostring(root, encoding="unicode")


def oracle(path: Path, arm: SpatialArm, robot, theta: np.ndarray) -> pin.Model:
    """Pinocchio's reduced model of the rewritten file, with theta's rotor inertias and gravity."""
    model = urdf_chain(path, list(robot.joints), robot.flange, xml=urdf_at(path, arm, robot, theta)).model
    model.armature = theta[arm.layout.armature].copy()
    model.gravity.linear[:] = theta[arm.layout.gravity]
    return model


@pytest.fixture(scope="module")
def panda():
    robot = read_robot(PANDA_ROBOT)
    return robot, manipulator_for(robot)


def _agree(arm, model, theta, rng, runs=4):
    data = model.createData()
    lo, hi = np.array(arm.box.lo), np.array(arm.box.hi)
    assert lo.shape == hi.shape
    for _ in range(runs):
        q, v = rng.uniform(-2.5, 2.5, arm.n), rng.normal(size=arm.n)
        M, Vm, G = arm.known_terms(q, v, theta)
        _close(M, _sym(pin.crba(model, data, q)), "M")
        _close(Vm, pin.computeCoriolisMatrix(model, data, q, v), "Vm")
        _close(arm.Vm(q, v, theta), Vm, "Vm through christoffel")
        _close(G, pin.computeGeneralizedGravity(model, data, q), "G")
        _close(arm.dG(q, theta), pin.computeGeneralizedGravityDerivatives(model, data, q), "dG")


def test_the_panda_at_its_nominal_is_pinocchios_model_of_the_file(panda):
    """At theta_k (payload 1.5 kg, the midpoint of [0, 3]) against the file rewritten; with the payload set
    to 0, against Pinocchio's model of the unchanged file itself."""
    robot, arm = panda
    assert arm.n == 7 and robot.kind == "urdf"
    rng = np.random.default_rng(0)
    _agree(arm, oracle(PANDA, arm, robot, arm.theta_k), arm.theta_k, rng)
    th = arm.theta_k.copy()
    th[arm.layout.payload[0]] = 0.0
    model = urdf_chain(PANDA, JOINTS, "panda_link8").model  # the file as shipped
    model.armature = np.full(7, 0.1)
    _agree(arm, model, th, rng)


def test_the_panda_anywhere_in_its_box_is_pinocchios(panda):
    robot, arm = panda
    rng = np.random.default_rng(1)
    assert len(arm.box.uncertain) > 0
    for _ in range(5):
        th = rng.uniform(arm.box.lo, arm.box.hi)
        _agree(arm, oracle(PANDA, arm, robot, th), th, rng, runs=2)
        _agree(arm, arm.pinocchio_model(th), th, rng, runs=2)  # the arm's own independent model


def test_an_uncertain_link_mass_changes_M_as_pinocchio_does(panda):
    robot, arm = panda
    i = arm.box.index("robot.uncertainty.links.panda_link7.mass")
    assert arm.box.lo_exact[i] < arm.box.hi_exact[i]
    assert arm.box.lo[i] == pytest.approx(0.735522 * 0.9) and arm.box.hi[i] == pytest.approx(0.735522 * 1.1)
    th = arm.theta_k.copy()
    th[arm.layout.payload[0]] = 0.0  # no payload: the file alone
    th[i] = arm.box.hi[i]
    text = PANDA.read_text()
    assert text.count('<mass value="0.735522"/>') == 1
    heavier = text.replace('<mass value="0.735522"/>', f'<mass value="{float(th[i])!r}"/>')
    model = urdf_chain(PANDA, JOINTS, "panda_link8", xml=heavier).model
    model.armature = np.full(7, 0.1)
    q = np.random.default_rng(2).uniform(-2, 2, 7)
    data = model.createData()
    _close(arm.M(q, th), _sym(pin.crba(model, data, q)), "M at the heavier link 7")
    nominal = th.copy()
    nominal[i] = arm.theta_k[i]
    assert np.abs(arm.M(q, th) - arm.M(q, nominal)).max() > 1e-4  # the change is seen: the test can fail


def test_the_panda_box_is_named_by_key_paths_and_grouped(panda):
    robot, arm = panda
    b = arm.box
    names = [p.name for p in arm.parts]
    assert names[:7] == [f"panda_link{i}" for i in range(1, 8)] and names[-1] == "payload"
    assert "panda_link0" not in names  # the base carries nothing
    assert "panda_link8" not in names and "panda_hand_tcp" not in names  # massless frames: no parts
    assert {"panda_hand", "panda_leftfinger", "panda_rightfinger"} <= set(names)
    assert all(p.body == 6 for p in arm.parts[6:])  # link 7, the hand, the fingers and the payload
    assert b.size == 10 * (len(names) - 1) + 2 * 7 + 13
    assert b.names[b.index("robot.uncertainty.links.panda_hand.inertia.zz")] == \
        "robot.uncertainty.links.panda_hand.inertia.zz"
    zz = b.index("robot.uncertainty.links.panda_hand.inertia.zz")
    assert (b.lo[zz], b.hi[zz]) == pytest.approx((0.0017 * 0.95, 0.0017 * 1.05))
    com = b.index("robot.uncertainty.links.panda_link7.com[2]")
    assert (b.lo[com], b.nominal[com], b.hi[com]) == pytest.approx((0.051597, 0.061597, 0.071597))
    assert b.names[b.bodies[3][-1]] == "robot.armature[3]"
    assert b.names[b.payload[0]] == "robot.payload.mass"
    groups = sorted(i for g in (*b.bodies, b.payload, b.gravity, b.viscous) for i in g)
    assert groups == list(range(b.size))
    # the tip of the arm's picture is the flange, where Pinocchio puts panda_link8
    model = urdf_chain(PANDA, JOINTS, "panda_link8").model
    data = model.createData()
    q = np.random.default_rng(3).uniform(-2, 2, 7)
    pin.framesForwardKinematics(model, data, q)
    _close(arm.joint_positions(q, arm.theta_k)[-1], data.oMf[model.getFrameId("panda_link8")].translation,
           "flange")


# -- a DH arm written as a URDF --------------------------------------------------------------------------

DH3 = {
    "kind": "dh", "convention": "standard", "gravity": [0.5, -1.0, -9.81],
    "joints": [
        {"a": 0.1, "d": 0.4, "alpha": 1.5707963267948966, "offset": 0.2, "limits": [-2.5, 2.5],
         "armature": 0.3},
        {"a": 0.45, "d": 0.05, "alpha": 0.0, "offset": -0.4, "limits": [-2.0, 2.0], "armature": 0.2},
        {"a": 0.0, "d": 0.12, "alpha": -1.5707963267948966, "offset": 0.0, "limits": [-3.0, 3.0],
         "armature": 0.1},
    ],
    "links": [
        {"mass": {"nominal": 4.0, "rel": 0.1}, "com": [0.01, -0.02, 0.1],
         "inertia": {"xx": 0.05, "yy": 0.04, "zz": 0.03, "xy": 0.001, "xz": -0.002, "yz": 0.0005}},
        {"mass": {"nominal": 2.5, "rel": 0.1}, "com": [-0.2, 0.0, 0.01],
         "inertia": {"xx": 0.01, "yy": 0.06, "zz": 0.06}},
        {"mass": {"nominal": 1.0, "rel": 0.1}, "com": [0.0, 0.03, -0.02],
         "inertia": {"xx": 0.004, "yy": 0.005, "zz": 0.003, "xy": -0.0002}},
    ],
    "payload": {"mass": [0.0, 2.0], "com": [0.0, 0.01, 0.04],
                "inertia": {"xx": 0.002, "yy": 0.002, "zz": 0.001}},
}


def _dh_as_urdf(arm: SpatialArm, theta: np.ndarray) -> str:
    """The DH arm as a URDF whose joint i turns about a tilted axis u_i = A_i z of its link's frame, its
    links' inertials in rotated frames (rpy), and a flange link at DH frame n (the same construction as
    tests/model/spatial/test_urdf.py: link i's frame is the chain's joint frame times A_i')."""
    rng = np.random.default_rng(11)
    ch, n = arm.chain, arm.n
    A = []
    for _ in range(n):
        Q, R = np.linalg.qr(rng.normal(size=(3, 3)))
        Q = Q * np.sign(np.diag(R))
        A.append(Q if np.linalg.det(Q) > 0 else -Q)
    links, joints, prev = ['<link name="base"/>'], [], np.eye(3)
    L = arm.layout
    for i in range(n):
        R, p = prev @ ch.X_R[i] @ A[i].T, prev @ ch.X_p[i]
        Rb, pb = A[i] @ ch.B_R[i], A[i] @ ch.B_p[i]
        e = theta[L.inertials[i]]
        Ic = np.array([[e[4], e[7], e[8]], [e[7], e[5], e[9]], [e[8], e[9], e[6]]])
        links.append(
            f'<link name="l{i}"><inertial><origin xyz="{_fmt(pb + Rb @ e[1:4])}" '
            f'rpy="{_fmt(pin.rpy.matrixToRpy(Rb))}"/><mass value="{float(e[0])!r}"/>'
            f'<inertia ixx="{float(Ic[0, 0])!r}" ixy="{float(Ic[0, 1])!r}" ixz="{float(Ic[0, 2])!r}" '
            f'iyy="{float(Ic[1, 1])!r}" iyz="{float(Ic[1, 2])!r}" izz="{float(Ic[2, 2])!r}"/>'
            '</inertial></link>')
        parent = "base" if i == 0 else f"l{i - 1}"
        joints.append(
            f'<joint name="j{i}" type="revolute"><parent link="{parent}"/><child link="l{i}"/>'
            f'<origin xyz="{_fmt(p)}" rpy="{_fmt(pin.rpy.matrixToRpy(R))}"/>'
            f'<axis xyz="{_fmt(A[i] @ np.array([0.0, 0.0, 1.0]))}"/>'
            '<limit lower="-3" upper="3" effort="1" velocity="1"/></joint>')
        prev = A[i]
    Rf, pf = A[-1] @ ch.B_R[-1], A[-1] @ ch.B_p[-1]
    links.append('<link name="flange"/>')
    joints.append(f'<joint name="fix" type="fixed"><parent link="l{n - 1}"/><child link="flange"/>'
                  f'<origin xyz="{_fmt(pf)}" rpy="{_fmt(pin.rpy.matrixToRpy(Rf))}"/></joint>')
    return '<robot name="dh3">' + "".join(links) + "".join(joints) + "</robot>"


def test_a_dh_arm_and_its_urdf_have_the_same_dynamics(tmp_path):
    dh = manipulator_for(read_robot(DH3))
    (tmp_path / "dh3.urdf").write_text(_dh_as_urdf(dh, dh.theta_k))
    spec = {"kind": "urdf", "file": "dh3.urdf", "joints": ["j0", "j1", "j2"], "flange": "flange",
            "gravity": DH3["gravity"], "armature": [0.3, 0.2, 0.1],
            "uncertainty": {"links": {f"l{i}": {"mass": {"rel": 0.1}} for i in range(3)}},
            "payload": copy.deepcopy(DH3["payload"])}
    robot = read_robot(spec, tmp_path)
    arm = manipulator_for(robot)
    assert robot.joint_limits == ((-3.0, 3.0),) * 3
    rng = np.random.default_rng(5)
    ths = [(dh.theta_k, arm.theta_k)]
    for _ in range(3):  # the same masses and payload in both boxes
        a, b = dh.theta_k.copy(), arm.theta_k.copy()
        for i in range(3):
            m = rng.uniform(dh.box.lo[dh.layout.inertials[i][0]], dh.box.hi[dh.layout.inertials[i][0]])
            a[dh.layout.inertials[i][0]] = m
            b[arm.box.index(f"robot.uncertainty.links.l{i}.mass")] = m
        a[dh.layout.payload[0]] = b[arm.layout.payload[0]] = rng.uniform(0, 2)
        ths.append((a, b))
    for a, b in ths:
        for _ in range(3):
            q, v = rng.uniform(-3, 3, 3), rng.normal(size=3)
            _close(arm.M(q, b), dh.M(q, a), "M")
            _close(arm.G(q, b), dh.G(q, a), "G")
            _close(arm.Vm(q, v, b), dh.Vm(q, v, a), "Vm")
            _close(arm.joint_positions(q, b)[-1], dh.joint_positions(q, a)[-1], "flange")
    assert not np.allclose(arm.G(q, ths[1][1]), arm.G(q, arm.theta_k))  # the masses matter: it can fail


def test_a_joint_locked_between_actuated_ones_rides_on_the_body_before(panda):
    """The Panda with joint 2 locked at 0: link 2 becomes a part of body 1, and the arm is Pinocchio's reduced
    model of the file with joints 1, 3, ..., 7."""
    joints = [JOINTS[0], *JOINTS[2:]]
    spec = {**PANDA_ROBOT, "joints": joints, "armature": [0.1] * 6}
    robot = read_robot(spec)
    arm = manipulator_for(robot)
    assert {p.name: p.body for p in arm.parts}["panda_link2"] == 0
    th = arm.theta_k.copy()
    th[arm.layout.payload[0]] = 0.0
    model = urdf_chain(PANDA, joints, "panda_link8").model
    model.armature = np.full(6, 0.1)
    _agree(arm, model, th, np.random.default_rng(7))


def test_a_reading_of_the_file_that_disagrees_with_pinocchios_is_caught(panda):
    """The arm is built only when the spec's inertials, on the bodies it leaves at the file's values, are
    those Pinocchio merged from the same text (its parser may drop an <inertial> it cannot read)."""
    robot, _ = panda
    links = tuple(dataclasses.replace(link, mass=Uncertain.exact(2 * link.mass.nominal_exact))
                  if link.name == "panda_link3" else link for link in robot.links)
    with pytest.raises(ValueError, match="panda_joint3.*differs from Pinocchio's reading"):
        manipulator_for(dataclasses.replace(robot, links=links))


def _constants(path: Path, max_boxes: int):
    """The sampled constants (a small budget) and the rigorous ones after ``max_boxes`` boxes of each
    search, of the spec at path."""
    from certify.bounds import operating_set
    from certify.bounds.estimate import estimate_constants
    from certify.bounds.rigorous import BBSettings, rigorous_constants
    from certify.bounds.sampling import Budget
    from certify.model import desired_trajectory
    from certify.spec import load_spec

    spec = load_spec(path)
    arm = manipulator_for(spec.robot)
    tr = desired_trajectory(spec.trajectory, spec.robot.n)
    op = operating_set(spec.robot, tr)
    sampled = estimate_constants(spec, arm, tr, op, budget=Budget(structured=10_000, random=2_000, polish=1,
                                                                   max_vertices=256))
    rigorous, _ = rigorous_constants(spec, arm, tr, op, sampled,
                                     settings=BBSettings(max_boxes=max_boxes, workers=1))
    return sampled, rigorous


def test_a_dh_arm_and_its_urdf_give_the_same_constants(tmp_path):
    """The same robot as a DH table and as a URDF (tilted joint axes, rotated inertial frames), with the same
    uncertainty, limits, trajectory and rotor inertias, through the whole constants stage: the sampled
    constants agree to rounding (the same points of the same box), the inertia bounds within 1 % of each
    other (a different chain of float placements around the same exact robot; the Coriolis and gravity
    searches, far from their tolerance after 200 boxes, split differently), and each description's bounds
    hold the other's samples."""
    dh_robot = copy.deepcopy(DH3)
    for joint in dh_robot["joints"]:
        joint["limits"] = [-3.0, 3.0]  # the URDF's
    rest = {"trajectory": {"kind": "sinusoid", "amplitude": [0.5, 0.4, 0.6], "omega": [0.7, 0.9, 1.1],
                           "offset": [0.0, 0.3, -0.2]},
            "controller": {"alpha_range": [0.5, 5.0], "limits": {"kp_max": 500, "kv_max": 100}},
            "initial_error": 0.02}
    (tmp_path / "dh.yaml").write_text(yaml.safe_dump({"name": "dh3", "description": "DH", "robot": dh_robot,
                                                      **rest}))
    dh = manipulator_for(read_robot(dh_robot))
    (tmp_path / "dh3.urdf").write_text(_dh_as_urdf(dh, dh.theta_k))
    urdf_robot = {"kind": "urdf", "file": "dh3.urdf", "joints": ["j0", "j1", "j2"], "flange": "flange",
                  "gravity": DH3["gravity"], "armature": [0.3, 0.2, 0.1],
                  "uncertainty": {"links": {f"l{i}": {"mass": {"rel": 0.1}} for i in range(3)}},
                  "payload": copy.deepcopy(DH3["payload"])}
    (tmp_path / "urdf.yaml").write_text(yaml.safe_dump({"name": "dh3-urdf", "description": "URDF",
                                                        "robot": urdf_robot, **rest}))
    s_dh, r_dh = _constants(tmp_path / "dh.yaml", 200)
    s_ur, r_ur = _constants(tmp_path / "urdf.yaml", 200)
    names = ("m1", "m2", "m3", "c_u", "g_u", "L_g")
    for name in names:
        a, b = getattr(s_dh, name).sampled, getattr(s_ur, name).sampled
        assert abs(a / b - 1) <= 1e-9, (name, a, b)
        a, b = getattr(r_dh, name).bound, getattr(r_ur, name).bound
        if name in ("m1", "m2", "m3"):  # searches near their tolerance; the others' paths part ways
            assert abs(a / b - 1) <= 0.01, (name, a, b)
        lower = name == "m1"
        for rig, other in ((r_dh, s_ur), (r_ur, s_dh)):
            bound, seen = getattr(rig, name).bound, getattr(other, name).sampled
            holds = bound <= seen * (1 + 1e-9) if lower else bound >= seen * (1 - 1e-9)
            assert holds, (name, bound, seen)
    assert s_dh.g_u.sampled > 0.1 and s_dh.c_u.sampled > 0.01  # the uncertainty matters: it can fail
