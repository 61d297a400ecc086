"""The n-link planar arm behind the seam (`certify.model.manipulator`, `certify.model.enclosures`).

    layout.py     theta's layout and its box from a `PlanarRobot` spec
    dynamics.py   `PlanarArm`: M, Vm (Christoffel form), G, dG, forward kinematics (the float face)
    pinocchio.py  the same arm in Pinocchio, built from theta alone (the independent plant)
    regressor.py  the dynamics in regressor form, generic in the number type
    vertices.py   the parameter vertices (exact decimals outward, the controller's doubles exactly)
    lengths.py    uncertain link lengths carried through the regressor (MATH.md section 8.1)
    intervals.py  `IntervalArm`: the interval face over batches of joint boxes
    trig.py       the tight trigonometric forms for m1 and c_u (optional tight bounds)
"""

from __future__ import annotations

import numpy as np

from ...spec.types import PlanarRobot
from .dynamics import PlanarArm as PlanarArm
from .layout import PlanarLayout as PlanarLayout
from .layout import parameter_box as parameter_box
from .layout import point_box as point_box

__all__ = ["PlanarArm", "PlanarLayout", "parameter_box", "point_box", "from_spec", "point_arm"]


def from_spec(robot: PlanarRobot) -> PlanarArm:
    """The planar arm a spec describes (`certify.model.manipulator_for` dispatches here)."""
    return PlanarArm(parameter_box(robot))


def point_arm(theta: np.ndarray, n: int) -> PlanarArm:
    """An n-link arm whose parameter box is the single point theta (6 n + 2 entries, so theta_k = theta)."""
    return PlanarArm(point_box(theta, n))
