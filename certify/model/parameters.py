"""The parameter vector theta of a manipulator and its uncertainty box (MATH.md sections 1 and 2).

Every entry is named by the spec key path it came from (``robot.links[1].mass``), so reports and
counterexamples speak the user's language, and grouped by what it belongs to: one group per body (its
geometric and inertial entries), the payload, gravity, and the viscous friction per joint. The layout of
theta inside a group is the implementation's own (`certify.model.planar.layout` for planar arms); the rest of
the house reads only the groups, the names and the box.

Two kinds of numbers are kept side by side, because a proof needs both (MATH.md section 1):

* ``nominal`` (theta_k) is what the controller runs: the doubles of its known part. Enclosures of the
  controller's terms enclose these doubles, exactly.
* ``lo_exact``, ``hi_exact`` (and ``nominal_exact``) are the rationals of the decimals the user wrote. The
  true robot lies anywhere in ``[lo_exact, hi_exact]``; enclosures of the true dynamics enclose these
  outward. ``lo``, ``hi`` are their nearest doubles (for sampling and simulation only).
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction

import numpy as np

__all__ = ["ParameterBox", "box_columns"]


@dataclass(frozen=True)
class ParameterBox:
    """The uncertainty box of theta, P entries.

    Attributes
    ----------
    names : (P,) spec key paths
    lo, hi : (P,) float arrays, the box's ends (nearest doubles of the exact ends)
    nominal : (P,) float array, theta_k, the controller's known parameters (the doubles it uses)
    lo_exact, hi_exact : (P,) the exact rational ends the user wrote
    nominal_exact : (P,) the exact rational nominal the user wrote (``Fraction(nominal)`` when built from
        doubles); the controller does not run it, it runs ``nominal``
    bodies : per body, the indices of its entries (geometry and inertia), base to tip
    payload, gravity : indices of the payload's and of gravity's entries
    viscous : per joint, the index of its viscous friction coefficient Fd_i (N m s/rad)
    """

    names: tuple[str, ...]
    lo: np.ndarray
    hi: np.ndarray
    nominal: np.ndarray
    lo_exact: tuple[Fraction, ...]
    hi_exact: tuple[Fraction, ...]
    nominal_exact: tuple[Fraction, ...]
    bodies: tuple[tuple[int, ...], ...]
    payload: tuple[int, ...]
    gravity: tuple[int, ...]
    viscous: tuple[int, ...]

    @property
    def size(self) -> int:
        return len(self.names)

    @property
    def uncertain(self) -> np.ndarray:
        """Indices of the entries whose interval is not a single point."""
        return np.flatnonzero(self.hi > self.lo)

    def index(self, name: str) -> int:
        """The index of the entry named by its spec key path."""
        return self.names.index(name)


def box_columns(entries) -> dict:
    """The keyword arguments of a layout's ``box`` from ``(name, Uncertain)`` entries in theta's order:
    names, the ends and nominal as doubles and exactly (a nominal built by hand from a double is that
    double's value)."""
    us = [u for _, u in entries]
    return dict(
        names=[name for name, _ in entries],
        lo=np.array([u.lo for u in us]),
        hi=np.array([u.hi for u in us]),
        nominal=np.array([u.nominal for u in us]),
        lo_exact=[u.lo_exact for u in us],
        hi_exact=[u.hi_exact for u in us],
        nominal_exact=[u.nominal_exact if u.nominal_exact is not None else Fraction(u.nominal) for u in us],
    )
