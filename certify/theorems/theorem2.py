"""Theorem 2: asymptotic stability when the trajectory comes to rest (MATH.md section 4)."""

from __future__ import annotations

from dataclasses import dataclass

from ..bounds.constants import Constants
from ..bounds.lemma import asymptotic
from ..model.trajectory import DesiredTrajectory
from ..spec.types import Spec
from ..synthesis.search import Design

__all__ = ["Theorem2", "applicability", "theorem2"]

# G_u(q_goal) below this (relative to g * total mass * reach) is floating-point noise of a zero
GOAL_GRAVITY_NOISE = 1e-12


@dataclass(frozen=True)
class Theorem2:
    """applicable : conditions (21), (22) and F == 0; reasons : each one that fails, in words;
    xi1, xi2 : xi1*, xi2*; region_of_attraction_y : rho min(xi1*/xi2*, rest radius); caught : Theorem 1's
    invariant set lies inside that basin when the trajectory stops."""

    applicable: bool
    reasons: tuple[str, ...]
    holds: bool
    xi1: float | None
    xi2: float | None
    L_g: float | None
    region_of_attraction_y: float | None
    caught: bool | None


def applicability(spec: Spec, trajectory: DesiredTrajectory, constants: Constants) -> tuple[str, ...]:
    """The reasons Theorem 2 does not apply (empty when it does)."""
    reasons = []
    robot = spec.robot
    if trajectory.rest_time is None:
        reasons.append("trajectory does not come to rest (eq. 21 needs qd_d, qdd_d -> 0 and q_d -> goal)")
    elif spec.controller.gravity_at_goal != "measured" and constants.goal_gravity is not None:
        scale = robot.gravity.hi * sum(l.mass.hi for l in robot.links) * sum(l.length.hi for l in robot.links)
        if robot.payload is not None:
            scale += robot.gravity.hi * robot.payload.mass.hi * sum(l.length.hi for l in robot.links)
        # a rigorous enclosure must be exactly 0; a sampled one may carry floating-point noise
        noise = 0.0 if constants.goal_gravity.rigorous else GOAL_GRAVITY_NOISE * max(scale, 1.0)
        if constants.goal_gravity.bound > noise:
            reasons.append(
                "gravity at the goal not known: the uncertain parameters change G(goal) by up to "
                f"{constants.goal_gravity.bound:.4g} N m (eq. 22); declare controller.gravity_at_goal: measured "
                "if the static torque at the goal is measured"
            )
    fr = robot.friction
    if any(c > 0 for c in fr.coulomb):
        reasons.append("Coulomb friction: no finite gain gives asymptotic stability (F must be 0)")
    if fr.disturbance > 0:
        reasons.append("disturbance torque: F must be 0")
    if any(not v.is_exact for v in fr.viscous):
        reasons.append("uncertain viscous friction: F must be known exactly to be compensated")
    return tuple(reasons)


def theorem2(spec: Spec, trajectory: DesiredTrajectory, constants: Constants, design: Design) -> Theorem2:
    reasons = applicability(spec, trajectory, constants)
    if reasons:
        return Theorem2(False, reasons, False, None, None, None, None, None)
    a = asymptotic(constants, design.lemma, constants.rest_radius, design.ultimate.level)
    why = []
    if not a.stable:
        why.append(a.reason)
    elif not design.ultimate.holds:
        why.append("Theorem 1 does not hold, so the state is not known to be caught when the motion stops")
    elif not a.caught:
        why.append(
            f"Theorem 1's invariant level V* <= {design.ultimate.level:.4g} is not inside the basin at rest "
            f"(V* < {a.rest_level:.4g})"
        )
    holds = a.stable and design.ultimate.holds and a.caught and design.ok
    return Theorem2(True, tuple(why), holds, a.xi1, a.xi2, constants.L_g.bound, a.region_y, a.caught)
