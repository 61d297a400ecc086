"""Serial arms of revolute joints from DH tables and URDF files, behind the seam
(`certify.model.manipulator`):

    chain.py      a chain's kinematics (from a DH table or placements) and its dynamics in regressor form
                  (M, dM, Christoffel, G, dG)
    layout.py     theta's layout and its box from a `DHRobot` or `UrdfRobot` spec; `Part`, a rigid link
                  with its own entries in theta and its frame in its body's
    dynamics.py   `SpatialArm`: the float face (M, Vm, G, dG, forward dynamics and kinematics), each body
                  the sum of its parts
    pinocchio.py  the same arm in Pinocchio, built from the table (or the file) and the parts (the oracle)
    urdf.py       a URDF's actuated joints as a chain (Pinocchio's parser; other joints locked)
    intervals.py  the interval face: the same dynamics in second-order affine arithmetic over joint boxes,
                  at parameter vertices, with Taylor forms for the vertex rule (docs/spatial.md)
"""

from __future__ import annotations

import numpy as np

from ...spec.types import DHRobot, UrdfLink, UrdfRobot
from . import chain
from .chain import DHTable as DHTable
from .dynamics import SpatialArm as SpatialArm
from .layout import INERTIA_KEYS
from .layout import Part as Part
from .layout import SpatialLayout as SpatialLayout
from .layout import parameter_box as parameter_box
from .layout import urdf_parameter_box as urdf_parameter_box

__all__ = ["DHTable", "Part", "SpatialArm", "SpatialLayout", "parameter_box", "urdf_parameter_box",
           "from_spec", "from_urdf"]


def from_spec(robot: DHRobot | UrdfRobot) -> SpatialArm:
    """The DH or URDF arm a spec describes (`certify.model.manipulator_for` dispatches here)."""
    if robot.kind == "urdf":
        return from_urdf(robot)
    table = DHTable(robot.convention, [j.a for j in robot.joints], [j.d for j in robot.joints],
                    [j.alpha for j in robot.joints], [j.offset for j in robot.joints])
    per_kg = robot.payload is not None and robot.payload.per_kg
    return SpatialArm.from_table(table, parameter_box(robot), per_kg)


def _rpy(r: float, p: float, y: float) -> np.ndarray:
    """URDF's roll, pitch, yaw: ``Rz(y) Ry(p) Rx(r)``."""
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def _matters(link: UrdfLink) -> bool:
    """A link is a part unless the spec leaves it alone and the file gives it nothing (mass and inertia
    exactly 0, as for frames written as links)."""
    entries = (link.mass, *link.com, *(getattr(link.inertia, k) for k in INERTIA_KEYS))
    return link.written or any(not (u.is_exact and u.lo_exact == 0) for u in entries)


def from_urdf(robot: UrdfRobot) -> SpatialArm:
    """The URDF arm a spec describes: the chain from Pinocchio's reduced model of the file (`urdf_chain`),
    one part per link the joints carry (at its ``<inertial>`` frame's orientation, from the link's origin:
    Pinocchio's frame of the link in its joint's frame, then the inertial rpy), the payload at the flange."""
    from .urdf import UrdfSource, link_placement, urdf_chain

    source = UrdfSource(robot.file, robot.xml, tuple(robot.joints), robot.flange)
    u = urdf_chain(source.file, list(source.joints), source.flange, xml=source.xml)
    links = [link for link in robot.links if _matters(link)]
    box = urdf_parameter_box(robot, links)
    L = SpatialLayout(robot.n, len(links))
    parts = []
    for link, row in zip(links, L.inertials, strict=True):
        joint, R, p = link_placement(u.model, link.name)
        if joint != link.body + 1:
            raise ValueError(f"link '{link.name}' rides on joint {joint} in Pinocchio's model, not on "
                             f"'{robot.joints[link.body]}' as the spec read it")
        parts.append(Part.at(link.body, row, R @ _rpy(*link.rpy), p, name=link.name))
    per_kg = robot.payload is not None and robot.payload.per_kg
    parts.append(L.payload_part(u.flange_R, u.flange_p, per_kg))
    arm = SpatialArm(u.chain, tuple(parts), box, source)
    _check_merged(arm, robot, links, u.model)
    return arm


def _check_merged(arm: SpatialArm, robot: UrdfRobot, links: list[UrdfLink], model) -> None:
    """The spec's reading of the file agrees with Pinocchio's: each body whose links the spec leaves at the
    file's values has, without the payload, the inertia Pinocchio's reduced model merged for it (Pinocchio's
    parser drops an <inertial> it cannot read with only a message on stderr)."""
    th = arm.theta_k.copy()
    th[arm.layout.payload] = 0.0
    pi, _, _ = arm.regressor_parameters(th)
    written = {link.body for link in links if link.written}
    for j in range(arm.n):
        if j in written:
            continue
        Y = model.inertias[j + 1]
        want = chain.origin_inertia(np.array(Y.mass), Y.lever, Y.inertia)
        if not np.allclose(pi[j], want, rtol=1e-9, atol=1e-12 * (1 + np.abs(want).max())):
            raise ValueError(f"the inertia of the body of '{robot.joints[j]}' as certify reads {robot.file} "
                             "differs from Pinocchio's reading of it")
