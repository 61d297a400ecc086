"""The true plant, independent of the tool's own dynamics: the arm rebuilt in Pinocchio at the true
parameters and integrated through its articulated-body algorithm (ABA). Only the controller's known part
uses `certify.model`.

Plant (1): ``M(q) qdd + Vm(q, qd) qd + G(q) + F(qd) = T`` with ``F = Fd qd + Fs + Td``; Fs and Td are
chosen adversarially by a `Disturbance` within the spec's bounds.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ..model.parameters import ParameterBox

__all__ = ["TruePlant"]


@dataclass
class TruePlant:
    """A planar arm at parameters ``theta`` as a Pinocchio model (RZ joints; gravity along -y)."""

    box: ParameterBox
    theta: np.ndarray

    def __post_init__(self) -> None:
        b, n, th = self.box, self.box.n, np.asarray(self.theta, float)
        L, m = th[b.length], th[b.mass]
        cx, cy, I = th[b.com_x], th[b.com_y], th[b.inertia]
        model = pin.Model()
        parent = 0
        for i in range(n):
            place = pin.SE3.Identity()
            if i > 0:
                place.translation = np.array([L[i - 1], 0.0, 0.0])
            j = model.addJoint(parent, pin.JointModelRZ(), place, f"joint{i + 1}")
            # out-of-plane inertias do not act on a planar motion about z; any PSD completion will do
            model.appendBodyToJoint(
                j, pin.Inertia(float(m[i]), np.array([cx[i], cy[i], 0.0]), np.diag([1e-3, 1e-3, I[i]])), pin.SE3.Identity()
            )
            parent = j
        tip = pin.SE3.Identity()
        tip.translation = np.array([L[-1], 0.0, 0.0])
        mp = float(th[b.payload])
        if mp > 0:
            model.appendBodyToJoint(parent, pin.Inertia(mp, np.zeros(3), np.zeros((3, 3))), tip)
        model.gravity.linear[:] = [0.0, -float(th[b.gravity]), 0.0]
        self.model = model
        self.data = model.createData()
        self.Fd = th[b.viscous].copy()

    def qdd(self, q: np.ndarray, qd: np.ndarray, T: np.ndarray, extra: np.ndarray) -> np.ndarray:
        """Forward dynamics: ``M^-1 (T - F - Vm qd - G)`` by ABA; extra = Fs + Td (N m)."""
        tau = T - self.Fd * qd - extra
        return pin.aba(self.model, self.data, q, qd, tau).copy()

    def gravity(self, q: np.ndarray) -> np.ndarray:
        return pin.computeGeneralizedGravity(self.model, self.data, q).copy()
