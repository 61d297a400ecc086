"""The true plant, independent of the tool's own dynamics: the manipulator's own Pinocchio model at the true
parameters (`certify.model.manipulator.Manipulator.pinocchio_model`, built apart from its M, Vm, G),
integrated through Pinocchio's articulated-body algorithm (ABA). Only the controller's known part uses the
tool's dynamics.

Plant (1): ``M(q) qdd + Vm(q, qd) qd + G(q) + F(qd) = T`` with ``F = Fd qd + Fs + Td``; Fs and Td are
chosen adversarially by a `Disturbance` within the spec's bounds.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ..model.manipulator import Manipulator

__all__ = ["TruePlant"]


@dataclass
class TruePlant:
    """The manipulator ``arm`` at parameters ``theta`` (P,) as a Pinocchio model."""

    arm: Manipulator
    theta: np.ndarray

    def __post_init__(self) -> None:
        th = np.asarray(self.theta, float)
        self.model = self.arm.pinocchio_model(th)
        self.data = self.model.createData()
        self.Fd = np.array(self.arm.viscous(th), float)

    def qdd(self, q: np.ndarray, qd: np.ndarray, T: np.ndarray, extra: np.ndarray) -> np.ndarray:
        """Forward dynamics: ``M^-1 (T - F - Vm qd - G)`` by ABA, rad/s^2; extra = Fs + Td (N m)."""
        return self.aba(q, qd, T - self.Fd * qd - extra)

    def aba(self, q: np.ndarray, qd: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """qdd from the joint torques net of friction, ``tau = T - F`` (N m), by ABA, rad/s^2."""
        return pin.aba(self.model, self.data, q, qd, tau).copy()

    def gravity(self, q: np.ndarray) -> np.ndarray:
        """G(q) (n,) N m."""
        return pin.computeGeneralizedGravity(self.model, self.data, q).copy()
