"""theta of a DH arm and its box from a `DHRobot` spec (`certify.model.parameters`).

Layout, n joints (12 n + 13 entries), every entry named by its spec key path:

    body i (i < n)  mass, com[0..2], inertia.xx, .yy, .zz, .xy, .xz, .yz     10 each, base to tip
    armature        robot.joints[i].armature                                 n  (in body i's group)
    payload         mass, com[0..2], inertia (or inertia_per_kg) xx..yz      10
    gravity         robot.gravity[0..2] (exact)                              3
    viscous         robot.friction.viscous[i]                                n

The inertias are about the centres of mass, as the spec writes them; the regressor's parameters (``m, m c,
I`` about the frame's origin, `certify.model.spatial.chain.origin_inertia`) are computed from them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...spec.types import BodyInertia, DHRobot, Uncertain, exact
from ..parameters import ParameterBox, box_columns

__all__ = ["SpatialLayout", "parameter_box", "INERTIA_KEYS"]

INERTIA_KEYS = ("xx", "yy", "zz", "xy", "xz", "yz")
BODY = 10  # entries per body: mass, com (3), inertia (6)


@dataclass(frozen=True)
class SpatialLayout:
    """Where each quantity of an n-joint DH arm sits in theta (index arrays)."""

    n: int

    @property
    def size(self) -> int:
        return 12 * self.n + 13

    @property
    def bodies(self) -> np.ndarray:
        """(n, 10) the bodies' entries: mass, com (3), inertia about the com (xx, yy, zz, xy, xz, yz)."""
        return np.arange(BODY * self.n).reshape(self.n, BODY)

    @property
    def armature(self) -> np.ndarray:
        return np.arange(BODY * self.n, 11 * self.n)

    @property
    def payload(self) -> np.ndarray:
        return np.arange(11 * self.n, 11 * self.n + BODY)

    @property
    def gravity(self) -> np.ndarray:
        return np.arange(11 * self.n + BODY, 11 * self.n + BODY + 3)

    @property
    def viscous(self) -> np.ndarray:
        return np.arange(11 * self.n + 13, 12 * self.n + 13)

    def box(self, names, lo, hi, nominal, lo_exact, hi_exact, nominal_exact) -> ParameterBox:
        """A `ParameterBox` over this layout, its groups filled in (a body's group holds its rotor)."""
        bodies = tuple(tuple(int(j) for j in (*row, rotor)) for row, rotor in zip(self.bodies, self.armature,
                                                                                  strict=True))
        return ParameterBox(
            names=tuple(names), lo=np.asarray(lo, float), hi=np.asarray(hi, float),
            nominal=np.asarray(nominal, float), lo_exact=tuple(lo_exact), hi_exact=tuple(hi_exact),
            nominal_exact=tuple(nominal_exact), bodies=bodies,
            payload=tuple(int(j) for j in self.payload), gravity=tuple(int(j) for j in self.gravity),
            viscous=tuple(int(j) for j in self.viscous),
        )


def _inertia_entries(path: str, inertia: BodyInertia) -> list[tuple[str, Uncertain]]:
    return [(f"{path}.{k}", getattr(inertia, k)) for k in INERTIA_KEYS]


def parameter_box(robot: DHRobot) -> ParameterBox:
    """Flatten a DH robot's uncertain numbers into theta's box (layout in the module docstring)."""
    n = robot.n
    entries: list[tuple[str, Uncertain]] = []
    for i, link in enumerate(robot.links):
        p = f"robot.links[{i}]"
        entries.append((f"{p}.mass", link.mass))
        entries += [(f"{p}.com[{k}]", c) for k, c in enumerate(link.com)]
        entries += _inertia_entries(f"{p}.inertia", link.inertia)
    entries += [(f"robot.joints[{i}].armature", j.armature) for i, j in enumerate(robot.joints)]
    zero = Uncertain.exact(0)
    pay = robot.payload
    entries.append(("robot.payload.mass", pay.mass if pay else zero))
    entries += [(f"robot.payload.com[{k}]", pay.com[k] if pay else zero) for k in range(3)]
    key = "inertia_per_kg" if pay and pay.per_kg else "inertia"
    entries += [(f"robot.payload.{key}.{k}", getattr(pay.inertia, k) if pay else zero) for k in INERTIA_KEYS]
    entries += [(f"robot.gravity[{k}]", Uncertain.exact(exact(g))) for k, g in enumerate(robot.gravity)]
    entries += [(f"robot.friction.viscous[{i}]", robot.friction.viscous[i]) for i in range(n)]
    return SpatialLayout(n).box(**box_columns(entries))
