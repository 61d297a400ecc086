"""A DH chain as a Pinocchio model, built from the table and each body's mass, centre of mass and inertia
about it, with none of `certify.model.spatial.chain`: the oracle of its tests (and, later, the simulated
plant). Joint i is a revolute joint about its frame's z; body i is fixed to DH frame i.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

__all__ = ["pinocchio_chain"]


def _tz(d: float) -> pin.SE3:
    return pin.SE3(np.eye(3), np.array([0.0, 0.0, d]))


def _tx(a: float) -> pin.SE3:
    return pin.SE3(np.eye(3), np.array([a, 0.0, 0.0]))


def _rx(t: float) -> pin.SE3:
    return pin.SE3(pin.utils.rotate("x", t), np.zeros(3))


def _rz(t: float) -> pin.SE3:
    return pin.SE3(pin.utils.rotate("z", t), np.zeros(3))


def pinocchio_chain(table, masses, coms, inertias, armature=None, gravity=(0.0, 0.0, -9.81),
                    payload=None) -> pin.Model:
    """table : `DHTable`; masses (n,), coms (n, 3) and inertias about the centres of mass (n, 3, 3) in the
    bodies' DH frames; armature (n,) rotor inertias; gravity (3,) in the base frame; payload: (mass, com,
    inertia about its com) in the last frame, a body of its own fixed to the last joint."""
    n = table.n
    model = pin.Model()
    parent, after = 0, pin.SE3.Identity()  # after: DH frame i-1 in the parent joint's frame
    for i in range(n):
        a, d, al, off = (float(x[i]) for x in (table.a, table.d, table.alpha, table.offset))
        if table.convention == "standard":  # frame i = frame i-1 Rz(theta) Tz(d) Tx(a) Rx(alpha)
            place, body = after * _rz(off), _tz(d) * _tx(a) * _rx(al)
        else:  # modified: frame i = frame i-1 Rx(alpha) Tx(a) Rz(theta) Tz(d)
            place, body = after * _rx(al) * _tx(a) * _rz(off), _tz(d)
        j = model.addJoint(parent, pin.JointModelRZ(), place, f"joint{i + 1}")
        inertia = pin.Inertia(float(masses[i]), np.asarray(coms[i], float), np.asarray(inertias[i], float))
        model.appendBodyToJoint(j, inertia, body)
        parent, after = j, body
    if payload is not None and (payload[0] > 0 or np.any(np.asarray(payload[2]) != 0)):
        m, c, inertia = payload
        body_inertia = pin.Inertia(float(m), np.asarray(c, float), np.asarray(inertia, float))
        model.appendBodyToJoint(parent, body_inertia, after)
    if armature is not None:
        model.armature = np.asarray(armature, float).copy()
    model.gravity.linear[:] = np.asarray(gravity, float)
    return model
