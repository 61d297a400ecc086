"""The operating set over which every constant is a sup or an inf (MATH.md section 2).

Joint positions range over the joint box (the joint limits, or one full turn per revolute joint: M, Vm and G
are 2 pi-periodic, so one turn covers all angles). With joint limits, a state stays in the box only while
``q = q_d - E`` does: ``radius`` is the largest ``||E||`` for which that is guaranteed along the whole
trajectory (``||E||_inf <= ||E||``). MATH.md section 3 asks to replace r2 by ``min(r2, R)`` for such an R;
`certify.bounds.lemma` does better and caps the invariant level of V* so that ``||E|| < radius``.
``rest_radius`` is the same at the goal of a point-to-point move (Theorem 2).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..model.trajectory import DesiredTrajectory
from ..spec.types import PlanarRobot

__all__ = ["OperatingSet", "operating_set"]


@dataclass(frozen=True)
class OperatingSet:
    """joint_box : (n, 2) rad; limited : whether joint limits bound it; radius, rest_radius : see module."""

    joint_box: np.ndarray
    limited: bool
    radius: float
    rest_radius: float


def operating_set(robot: PlanarRobot, trajectory: DesiredTrajectory) -> OperatingSet:
    n = robot.n
    if robot.joint_limits is None:
        box = np.tile([-np.pi, np.pi], (n, 1))
        return OperatingSet(box, False, float("inf"), float("inf"))
    box = np.array(robot.joint_limits, float)
    tb = trajectory.position_box
    radius = float(np.min(np.minimum(tb[:, 0] - box[:, 0], box[:, 1] - tb[:, 1])))
    rest = float("inf")
    if trajectory.goal is not None:
        rest = float(np.min(np.minimum(trajectory.goal - box[:, 0], box[:, 1] - trajectory.goal)))
    return OperatingSet(box, True, max(radius, 0.0), max(rest, 0.0))
