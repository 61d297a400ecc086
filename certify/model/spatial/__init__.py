"""Serial arms of revolute joints from DH tables (and URDF chains, not yet in the spec), behind the seam
(`certify.model.manipulator`):

    chain.py      a chain's kinematics (from a DH table or placements) and its dynamics in regressor form
                  (M, dM, Christoffel, G, dG)
    layout.py     theta's layout and its box from a `DHRobot` spec
    dynamics.py   `SpatialArm`: the float face (M, Vm, G, dG, forward dynamics and kinematics)
    pinocchio.py  the same chain in Pinocchio, built from the table and the spec's numbers (the oracle)
    urdf.py       a URDF's actuated joints as a chain (Pinocchio's parser; other joints locked)

The interval face is still to be written (issue 11): `SpatialArm.enclosures` refuses, and the spec refuses
``kind: dh`` before any stage could ask for it.
"""

from __future__ import annotations

from ...spec.types import DHRobot
from .chain import DHTable as DHTable
from .dynamics import SpatialArm as SpatialArm
from .layout import SpatialLayout as SpatialLayout
from .layout import parameter_box as parameter_box

__all__ = ["DHTable", "SpatialArm", "SpatialLayout", "parameter_box", "from_spec"]


def from_spec(robot: DHRobot) -> SpatialArm:
    """The DH arm a spec describes (`certify.model.manipulator_for` dispatches here)."""
    table = DHTable(robot.convention, [j.a for j in robot.joints], [j.d for j in robot.joints],
                    [j.alpha for j in robot.joints], [j.offset for j in robot.joints])
    return SpatialArm(table, parameter_box(robot), robot.payload is not None and robot.payload.per_kg)
