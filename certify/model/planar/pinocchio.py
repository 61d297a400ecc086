"""A planar arm as a Pinocchio model: the independent plant of the simulation (Pinocchio's ABA integrates it)
and the oracle of the contract tests. Built joint by joint from theta alone, with none of
`certify.model.planar.dynamics`: revolute joints about z, link i's frame at joint i, gravity along -y.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from .layout import PlanarLayout

__all__ = ["pinocchio_model"]


def pinocchio_model(layout: PlanarLayout, theta: np.ndarray) -> pin.Model:
    """The arm at parameters theta (P,), layout in `certify.model.planar.layout`."""
    b, n, th = layout, layout.n, np.asarray(theta, float)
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
            j, pin.Inertia(float(m[i]), np.array([cx[i], cy[i], 0.0]), np.diag([1e-3, 1e-3, I[i]])),
            pin.SE3.Identity(),
        )
        parent = j
    tip = pin.SE3.Identity()
    tip.translation = np.array([L[-1], 0.0, 0.0])
    mp = float(th[b.payload])
    if mp > 0:
        model.appendBodyToJoint(parent, pin.Inertia(mp, np.zeros(3), np.zeros((3, 3))), tip)
    model.gravity.linear[:] = [0.0, -float(th[b.gravity]), 0.0]
    return model
