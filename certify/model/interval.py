"""Interval primitives the enclosures are built from (`ival`: outward-rounded, numpy-shaped intervals).

Shared by the interval faces in `certify.model` and the verified linear algebra of `certify.bounds.verified`
(which re-exports them): point intervals, the outward enclosure of an exact decimal, and interval Cholesky.
"""

from __future__ import annotations

from fractions import Fraction

import ival
import numpy as np

__all__ = ["cholesky_ok", "enclose", "interval", "point"]


def interval(lo: np.ndarray, hi: np.ndarray | None = None) -> ival.Interval:
    lo = np.asarray(lo, float)
    return ival.Interval(lo, lo if hi is None else np.asarray(hi, float))


def point(x: np.ndarray) -> ival.Interval:
    return interval(x)


def enclose(x: Fraction | float) -> ival.Interval:
    """A scalar interval around ``x``: outward around an exact rational (a decimal the user wrote), the point
    itself for a double (a number the controller runs)."""
    return ival.Interval(x, x) if isinstance(x, Fraction) else ival.Interval(float(x), float(x))


def cholesky_ok(X: list[list[ival.Interval]], n: int, shape: tuple) -> np.ndarray:
    """Whether interval Cholesky of the symmetric matrix X (nested lists) succeeds: proves X > 0."""
    ok = np.ones(shape, bool)
    L: list[list[ival.Interval | None]] = [[None] * n for _ in range(n)]
    tiny = interval(np.full(shape, 1e-300))
    for k in range(n):
        piv = X[k][k]
        for j in range(k):
            piv = piv - ival.sqr(L[k][j])
        good = piv.inf > 0
        ok &= good
        piv = interval(np.where(good, piv.inf, tiny.inf), np.where(good, piv.sup, 1.0))
        L[k][k] = ival.sqrt(piv)
        for i in range(k + 1, n):
            s = X[i][k]
            for j in range(k):
                s = s - L[i][j] * L[k][j]
            L[i][k] = s / L[k][k]
    return ok
