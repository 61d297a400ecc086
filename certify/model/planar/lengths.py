"""Uncertain link lengths in the regressor (MATH.md section 8.1): an entry together with its change.

The controller uses the nominal lengths l_k, so an unknown part is ``Y(q, l) pi - Y(q, l_k) pi_k = Y(q, l)
(pi - pi_k) + (Y(q, l) - Y(q, l_k)) pi_k``. `Diff` carries the second factor through the regressor by the
exact identity ``x y - x_k y_k = (x - x_k) y + x_k (y - y_k)``: the enclosure of ``Y(q, l) - Y(q, l_k)`` is
then linear in ``l - l_k`` (it vanishes as the lengths' box shrinks to l_k and its q-dependence stays
correlated), where subtracting two enclosures would keep the width of both.
"""

from __future__ import annotations

import ival

from .regressor import Backend

__all__ = ["DIFF", "IV", "Diff", "diff_tables", "part"]

IV = Backend(ival.cos, ival.sin, lambda x: ival.Interval(float(x), float(x)))
_ZERO = ival.Interval(0.0, 0.0)


class Diff:
    """A regressor entry at the true lengths together with its change from the controller's lengths.

    ``v`` encloses x(q, l) (evaluated over the lengths' interval, the very operations of the exact path),
    ``k`` encloses x(q, l_k), ``d`` encloses ``x(q, l) - x(q, l_k)`` (None: exactly zero). Products use
    ``x y - x_k y_k = (x - x_k) y + x_k (y - y_k)``, exact in real arithmetic, so ``d`` is as wide as the
    lengths' deviation makes it, not as wide as the two enclosures x(q, l), x(q, l_k) put together.
    """

    __slots__ = ("v", "k", "d")

    def __init__(self, v, k, d):
        self.v, self.k, self.d = v, k, d

    def __add__(self, o: Diff) -> Diff:
        d = o.d if self.d is None else (self.d if o.d is None else self.d + o.d)
        return Diff(self.v + o.v, self.k + o.k, d)

    def __sub__(self, o: Diff) -> Diff:
        if self.d is None:
            d = None if o.d is None else _ZERO - o.d
        else:
            d = self.d if o.d is None else self.d - o.d
        return Diff(self.v - o.v, self.k - o.k, d)

    def __mul__(self, o: Diff) -> Diff:
        d = None if self.d is None else self.d * o.v
        if o.d is not None:
            d = self.k * o.d if d is None else d + self.k * o.d
        return Diff(self.v * o.v, self.k * o.k, d)


DIFF = Backend(None, None, lambda x: Diff(IV.const(x), IV.const(x), None))


def diff_tables(tables):
    """Angle tables (nested lists of intervals) as `Diff` entries: they do not depend on the lengths."""
    if isinstance(tables, list):
        return [diff_tables(t) for t in tables]
    return Diff(tables, tables, None)


def part(nested, which: str):
    """``v`` or ``d`` of nested lists of `Diff` (a missing difference is an exact zero)."""
    if isinstance(nested, list):
        return [part(x, which) for x in nested]
    x = getattr(nested, which)
    return _ZERO if x is None else x
