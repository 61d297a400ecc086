"""The parameter vector theta of an n-link planar arm: its layout and its box from the spec.

Layout (n links): ``[l_1..l_n, m_1..m_n, cx_1..cx_n, cy_1..cy_n, I_1..I_n, m_payload, g, fd_1..fd_n]``
(lengths m, masses kg, centre of mass along the link and to its left m, inertia about the centre of mass
kg m^2, payload kg, gravity m/s^2, viscous friction N m s/rad). Only `certify.model.planar` reads it; the
rest of the house sees the groups of `certify.model.parameters.ParameterBox`.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from ...spec.types import PlanarRobot, Uncertain
from ..parameters import ParameterBox, box_columns

__all__ = ["PlanarLayout", "parameter_box", "point_box"]


@dataclass(frozen=True)
class PlanarLayout:
    """Where each quantity of an n-link planar arm sits in theta (slices and indices)."""

    n: int

    @property
    def size(self) -> int:
        return 6 * self.n + 2

    @property
    def length(self) -> slice:
        return slice(0, self.n)

    @property
    def mass(self) -> slice:
        return slice(self.n, 2 * self.n)

    @property
    def com_x(self) -> slice:
        return slice(2 * self.n, 3 * self.n)

    @property
    def com_y(self) -> slice:
        return slice(3 * self.n, 4 * self.n)

    @property
    def inertia(self) -> slice:
        return slice(4 * self.n, 5 * self.n)

    @property
    def payload(self) -> int:
        return 5 * self.n

    @property
    def gravity(self) -> int:
        return 5 * self.n + 1

    @property
    def viscous(self) -> slice:
        return slice(5 * self.n + 2, 6 * self.n + 2)

    def indices(self, part: slice | int) -> tuple[int, ...]:
        """The indices of one part of theta, increasing."""
        return tuple(int(i) for i in np.arange(self.size)[part].ravel())

    def body(self, i: int) -> tuple[int, ...]:
        """Link i's entries: length, mass, com x, com y, inertia."""
        parts = (self.length, self.mass, self.com_x, self.com_y, self.inertia)
        return tuple(self.indices(part)[i] for part in parts)

    def box(self, names, lo, hi, nominal, lo_exact, hi_exact, nominal_exact) -> ParameterBox:
        """A `ParameterBox` over this layout, its groups filled in."""
        return ParameterBox(
            names=tuple(names), lo=np.asarray(lo, float), hi=np.asarray(hi, float),
            nominal=np.asarray(nominal, float), lo_exact=tuple(lo_exact), hi_exact=tuple(hi_exact),
            nominal_exact=tuple(nominal_exact), bodies=tuple(self.body(i) for i in range(self.n)),
            payload=(self.payload,), gravity=(self.gravity,), viscous=self.indices(self.viscous),
        )


def parameter_box(robot: PlanarRobot) -> ParameterBox:
    """Flatten a planar robot's uncertain numbers into theta's box (layout in the module docstring)."""
    n = robot.n
    entries: list[tuple[str, Uncertain]] = []
    for field, attr in (
        ("length", "length"),
        ("mass", "mass"),
        ("com.x", "com_x"),
        ("com.y", "com_y"),
        ("inertia", "inertia"),
    ):
        for i, link in enumerate(robot.links):
            entries.append((f"robot.links[{i}].{field}", getattr(link, attr)))
    payload = robot.payload.mass if robot.payload is not None else Uncertain.exact(0)
    entries.append(("robot.payload.mass", payload))
    entries.append(("robot.gravity", robot.gravity))
    for i in range(n):
        entries.append((f"robot.friction.viscous[{i}]", robot.friction.viscous[i]))
    return PlanarLayout(n).box(**box_columns(entries))


def point_box(theta: np.ndarray, n: int) -> ParameterBox:
    """The box that is the single point theta (so theta_k = theta), entries named ``theta[i]``."""
    th = np.asarray(theta, float)
    if th.shape != (PlanarLayout(n).size,):
        raise ValueError(f"theta of an {n}-link planar arm has {PlanarLayout(n).size} entries, "
                         f"not {th.shape}")
    exact = [Fraction(x) for x in th]
    names = [f"theta[{i}]" for i in range(th.size)]
    return PlanarLayout(n).box(names, th.copy(), th.copy(), th.copy(), exact, exact, exact)
