"""The controller of paper eq. (14), in the form MATH.md section 1 writes out:

    T = M_k (qdd_d + alpha Edot) + Vm_k(q, qd) (qd_d + alpha E) + G_k(q) + F_k(qd) + Kv S + Kp E

with ``E = q_d - q``, ``S = Edot + alpha E`` and the known part evaluated at theta_k. ``gravity_offset`` is
the constant ``G(q_goal) - G_k(q_goal)`` a controller adds when the goal's static torque is measured.
Shapes: q, qd, q_d, qd_d, qdd_d are (..., n); Kp, Kv are (n, n); the torque is (..., n) N m.
"""

from __future__ import annotations

import numpy as np

from .manipulator import Manipulator

__all__ = ["control_torque"]


def control_torque(
    arm: Manipulator,
    alpha: float,
    Kp: np.ndarray,
    Kv: np.ndarray,
    q: np.ndarray,
    qd: np.ndarray,
    q_d: np.ndarray,
    qd_d: np.ndarray,
    qdd_d: np.ndarray,
    gravity_offset: np.ndarray | float = 0.0,
) -> np.ndarray:
    """Torque of controller (14) at one or many states."""
    th = arm.theta_k
    E = q_d - q
    Edot = qd_d - qd
    S = Edot + alpha * E
    a = qdd_d + alpha * Edot
    M, Vm, G = arm.known_terms(q, qd, th)
    ff = np.einsum("...kj,...j->...k", M, a)
    ff = ff + np.einsum("...kj,...j->...k", Vm, qd_d + alpha * E)
    ff = ff + G + arm.viscous(th) * qd + gravity_offset
    return ff + S @ np.asarray(Kv).T + E @ np.asarray(Kp).T
