"""The desired joint trajectory q_d(t) and what the proof needs from it.

Three kinds (SPEC.md section 2): a sinusoid per joint; a quintic point-to-point move that then holds its
goal (the setting of Theorem 2, eq. 21); or only bounds (sup ||qd_d||, sup ||qdd_d||, a box of positions).
Shapes: ``t`` is ``(T,)`` s; ``q``, ``qd``, ``qdd`` return ``(T, n)`` rad, rad/s, rad/s^2.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize_scalar

from ..spec.types import PointToPoint, Sinusoid, Trajectory, TrajectoryBounds

__all__ = ["DesiredTrajectory", "desired_trajectory", "QUINTIC_SPEED", "QUINTIC_ACCEL"]

# the quintic s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5: max s' = 15/8 at tau = 1/2,
# max |s''| = 10/sqrt(3) at tau = 1/2 -+ sqrt(3)/6
QUINTIC_SPEED = 15.0 / 8.0
QUINTIC_ACCEL = 10.0 / np.sqrt(3.0)


@dataclass(frozen=True)
class DesiredTrajectory:
    """The desired trajectory of a spec.

    position_box : (n, 2) the range of q_d,i(t) over all t; v_d, lambda3 : sup ||qd_d||, sup ||qdd_d||
    (sampled, with the argmax polished; exact for point-to-point and bounds); rest_time : the time from
    which q_d is constant (None if it never comes to rest); goal : that constant, (n,).
    """

    spec: Trajectory
    n: int
    position_box: np.ndarray
    v_d: float
    lambda3: float
    rest_time: float | None
    goal: np.ndarray | None

    @property
    def explicit(self) -> bool:
        """Whether q_d(t) is known as a function (not only through bounds)."""
        return not isinstance(self.spec, TrajectoryBounds)

    def q(self, t: np.ndarray) -> np.ndarray:
        return self._eval(t, 0)

    def qd(self, t: np.ndarray) -> np.ndarray:
        return self._eval(t, 1)

    def qdd(self, t: np.ndarray) -> np.ndarray:
        return self._eval(t, 2)

    def _eval(self, t: np.ndarray, order: int) -> np.ndarray:
        t = np.atleast_1d(np.asarray(t, float))[:, None]
        sp = self.spec
        if isinstance(sp, Sinusoid):
            A, w = np.array(sp.amplitude), np.array(sp.omega)
            arg = w * t + np.array(sp.phase)
            if order == 0:
                return np.array(sp.offset) + A * np.sin(arg)
            if order == 1:
                return A * w * np.cos(arg)
            return -A * w**2 * np.sin(arg)
        if isinstance(sp, PointToPoint):
            tau = np.clip(t / sp.duration, 0.0, 1.0)
            delta = np.array(sp.goal) - np.array(sp.start)
            if order == 0:
                return np.array(sp.start) + delta * (10 * tau**3 - 15 * tau**4 + 6 * tau**5)
            moving = (t < sp.duration) & (t > 0)
            if order == 1:
                return np.where(moving, delta * (30 * tau**2 - 60 * tau**3 + 30 * tau**4) / sp.duration, 0.0)
            return np.where(moving, delta * (60 * tau - 180 * tau**2 + 120 * tau**3) / sp.duration**2, 0.0)
        raise ValueError("a 'bounds' trajectory has no explicit q_d(t)")


def _sup_norm_sinusoid(coef: np.ndarray, omega: np.ndarray, phase: np.ndarray, trig) -> float:
    """sup_t ||coef * trig(omega t + phase)||: dense sampling over many periods, then polishing."""
    active = coef != 0
    if not active.any():
        return 0.0
    coef, omega, phase = coef[active], omega[active], phase[active]
    period = 2 * np.pi / omega.min()
    horizon = 200 * period if len(set(np.round(omega, 12))) > 1 else period
    steps = int(min(2_000_000, max(20_000, 400 * horizon / (2 * np.pi / omega.max()))))
    t = np.linspace(0.0, horizon, steps)
    vals = np.sqrt(((coef * trig(np.outer(t, omega) + phase)) ** 2).sum(axis=1))
    best = float(vals.max())
    dt = t[1] - t[0]
    for i in np.argsort(vals)[-5:]:
        res = minimize_scalar(
            lambda s: -np.sqrt(((coef * trig(omega * s + phase)) ** 2).sum()),
            bounds=(t[i] - dt, t[i] + dt),
            method="bounded",
            options={"xatol": 1e-12},
        )
        best = max(best, float(-res.fun))
    return min(best, float(np.sqrt((coef**2).sum())))


def desired_trajectory(spec: Trajectory, n: int) -> DesiredTrajectory:
    """Build the trajectory and its constants v_d and lambda3 (MATH.md section 2)."""
    if isinstance(spec, Sinusoid):
        A, w, ph, off = (np.array(x, float) for x in (spec.amplitude, spec.omega, spec.phase, spec.offset))
        box = np.stack([off - np.abs(A), off + np.abs(A)], axis=1)
        v_d = _sup_norm_sinusoid(A * w, w, ph, np.cos)
        lam3 = _sup_norm_sinusoid(A * w**2, w, ph, np.sin)
        moving = bool(np.any(A * w != 0))
        return DesiredTrajectory(
            spec, n, box, v_d, lam3, None if moving else 0.0, None if moving else off.copy()
        )
    if isinstance(spec, PointToPoint):
        start, goal = np.array(spec.start, float), np.array(spec.goal, float)
        dist = float(np.linalg.norm(goal - start))
        box = np.stack([np.minimum(start, goal), np.maximum(start, goal)], axis=1)
        return DesiredTrajectory(
            spec,
            n,
            box,
            dist * QUINTIC_SPEED / spec.duration,
            dist * QUINTIC_ACCEL / spec.duration**2,
            spec.duration,
            goal,
        )
    if isinstance(spec, TrajectoryBounds):
        box = np.array(spec.position, float).reshape(n, 2)
        return DesiredTrajectory(spec, n, box, float(spec.velocity), float(spec.acceleration), None, None)
    raise TypeError(f"unknown trajectory {spec!r}")
