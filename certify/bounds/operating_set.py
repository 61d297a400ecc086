"""The operating set over which every constant is a sup or an inf (MATH.md section 2).

Joint positions range over the joint box (the joint limits, or one full turn per revolute joint: M, Vm and G
are 2 pi-periodic, so one turn covers all angles). With joint limits, a state stays in the box only while
``q = q_d - E`` does: ``radius`` is the largest ``||E||`` for which that is guaranteed along the whole
trajectory (``||E||_inf <= ||E||``). MATH.md section 3 asks to replace r2 by ``min(r2, R)`` for such an R;
`certify.theorems.theorem1` does better and caps the invariant level of V* so that ``||E|| < radius``.
``rest_radius`` is the same at the goal of a point-to-point move (Theorem 2).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from ..model.trajectory import DesiredTrajectory
from ..spec.types import PlanarRobot, PointToPoint, Sinusoid, TrajectoryBounds, exact
from .rounding import down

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


def _exact_position_box(tr: DesiredTrajectory, goal: bool) -> list[tuple[Fraction, Fraction]]:
    """The range of each q_d,i(t) (``goal``: the goal itself) in the decimals the spec writes."""
    sp = tr.spec
    if goal:  # a point-to-point move's goal, or a sinusoid that does not move: its offset
        at = sp.goal if isinstance(sp, PointToPoint) else sp.offset
        return [(exact(g), exact(g)) for g in at]
    if isinstance(sp, Sinusoid):  # offset -+ |amplitude|
        return [
            (exact(o) - abs(exact(a)), exact(o) + abs(exact(a)))
            for o, a in zip(sp.offset, sp.amplitude, strict=True)
        ]
    if isinstance(sp, PointToPoint):  # the quintic is monotone: between start and goal
        return [tuple(sorted((exact(s), exact(g)))) for s, g in zip(sp.start, sp.goal, strict=True)]
    assert isinstance(sp, TrajectoryBounds)
    return [(exact(lo), exact(hi)) for lo, hi in sp.position]


def rigorous_radius(robot: PlanarRobot, trajectory: DesiredTrajectory, value: float, goal: bool) -> float:
    """The joint-limit radius (``goal``: the rest radius), exact from the spec's decimals and rounded down (a
    lower bound): ``min_i min(q_d,i - lo_i, hi_i - q_d,i)`` over the trajectory's range."""
    jl = robot.joint_limits
    if jl is None or not math.isfinite(value):
        return value
    box = _exact_position_box(trajectory, goal)
    r = min(min(tlo - exact(lo), exact(hi) - thi) for (lo, hi), (tlo, thi) in zip(jl, box, strict=True))
    return max(down(r), 0.0)
