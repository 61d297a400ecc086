"""The operating set over which every constant is a sup or an inf (MATH.md section 2).

Joint positions range over the joint box (the joint limits, or one full turn per revolute joint: M, Vm and G
are 2 pi-periodic, so one turn covers all angles). With joint limits, a state stays in the box only while
``q = q_d - E`` does: ``radius`` is the largest ``||E||`` for which that is guaranteed along the whole
trajectory (``||E||_inf <= ||E||``). MATH.md section 3 asks to replace r2 by ``min(r2, R)`` for such an R;
`certify.bounds.lemma` does better and caps the invariant level of V* so that ``||E|| < radius``.
``rest_radius`` is the same at the goal of a point-to-point move (Theorem 2).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..model.trajectory import DesiredTrajectory
from ..spec.types import PlanarRobot
from .verified import point

__all__ = ["OperatingSet", "operating_set", "rigorous_radius"]


@dataclass(frozen=True)
class OperatingSet:
    """joint_box : (n, 2) rad; limited : whether joint limits bound it; radius, rest_radius : see module."""

    joint_box: np.ndarray
    limited: bool
    radius: float
    rest_radius: float


def operating_set(robot: PlanarRobot, trajectory: DesiredTrajectory) -> OperatingSet:
    """The joint box and the radii of the module docstring, in floating point (the sampled constants')."""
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


def rigorous_radius(robot: PlanarRobot, trajectory: DesiredTrajectory, value: float, goal: bool) -> float:
    """The joint-limit radius (``goal``: the rest radius) recomputed with outward rounding (a lower bound)."""
    jl = robot.joint_limits
    if jl is None or not math.isfinite(value):
        return value
    box = trajectory.position_box if not goal else np.stack([trajectory.goal, trajectory.goal], 1)
    r = math.inf
    for (lo, hi), (tlo, thi) in zip(jl, box):
        r = min(r, (point(np.array(tlo)) - point(np.array(lo))).inf,
                (point(np.array(hi)) - point(np.array(thi))).inf)
    # the position box itself was computed in floating point: keep a relative margin for its rounding
    return max(float(r) * (1 - 1e-12) - 1e-15, 0.0)
