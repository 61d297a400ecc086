"""The parameter vector theta of a planar arm and its uncertainty box.

Layout (n links): ``[l_1..l_n, m_1..m_n, cx_1..cx_n, cy_1..cy_n, I_1..I_n, m_payload, g, fd_1..fd_n]``.
Each entry is named by the spec key path it came from, so reports and counterexamples speak the user's
language.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from ..spec.types import PlanarRobot, Uncertain

__all__ = ["ParameterBox", "parameter_box"]


@dataclass(frozen=True)
class ParameterBox:
    """The uncertainty box of theta.

    names : (P,) key paths; lo, hi, nominal : (P,) float arrays (nominal is the controller's known part
    theta_k); lo_exact, hi_exact : the exact rational ends the user wrote.
    """

    n: int
    names: tuple[str, ...]
    lo: np.ndarray
    hi: np.ndarray
    nominal: np.ndarray
    lo_exact: tuple[Fraction, ...]
    hi_exact: tuple[Fraction, ...]

    @property
    def size(self) -> int:
        return len(self.names)

    @property
    def uncertain(self) -> np.ndarray:
        """Indices of the entries whose interval is not a single point."""
        return np.flatnonzero(self.hi > self.lo)

    # slices into theta, by quantity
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

    def with_box(self, lo: np.ndarray, hi: np.ndarray) -> ParameterBox:
        """The same layout over a sub-box (used by tests and branch and bound)."""
        return ParameterBox(
            self.n,
            self.names,
            np.asarray(lo, float),
            np.asarray(hi, float),
            self.nominal,
            tuple(Fraction(x) for x in lo),
            tuple(Fraction(x) for x in hi),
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
    return ParameterBox(
        n=n,
        names=tuple(name for name, _ in entries),
        lo=np.array([u.lo for _, u in entries]),
        hi=np.array([u.hi for _, u in entries]),
        nominal=np.array([u.nominal for _, u in entries]),
        lo_exact=tuple(u.lo_exact for _, u in entries),
        hi_exact=tuple(u.hi_exact for _, u in entries),
    )
