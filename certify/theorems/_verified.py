"""What the theorems share in verified arithmetic: point intervals, the non-finite guard, the largest level.

Infinity (no joint limits: radius = inf; xi2 = 0: r2 = inf) is handled outside the intervals. Any other
non-finite number (an overflow: a gravity of 1e200 once turned xi0 and r1 into -inf and a Theorem "held";
MATH.md section 8.5) decides nothing: `theorem1` and `asymptotic`, where the Theorems' verdicts are made,
first ask `not_finite` about every number they compare and answer "not proven" with its name (`overflow`).
"""

from __future__ import annotations

import math

import ival

__all__ = ["INF", "iv", "level_max", "not_finite", "overflow"]

INF = float("inf")


def not_finite(**values: float | None) -> str | None:
    """The name of the first of ``values`` that is not a finite number, or None when all are."""
    for name, x in values.items():
        if x is None or not math.isfinite(x):
            return name
    return None


def overflow(name: str, values: dict[str, float | None]) -> str:
    """Why nothing is proven when ``values[name]`` is not finite (the reason a theorem gives, in words)."""
    return (f"not proven: {name} = {values[name]!r} is not a finite number (an overflow or an undefined "
            "result), and no inequality of the proof is decided on one")


def iv(x: float) -> ival.Interval:
    """The point interval [x, x]."""
    return ival.Interval(float(x), float(x))


def level_max(lam_L: float, r_lo: float, kp_min: float, radius: float) -> float:
    """min(lambda_L r^2, lambda_min(Kp) radius^2 / 2), lower end; inf when both are unbounded.

    The largest level of V* below which V*dot < 0 (``||y|| < r``) and ``||E|| < radius`` (q stays in the
    joint box, since ``V* >= lambda_min(Kp) ||E||^2 / 2``); MATH.md sections 3 and 4.
    """
    a = INF if r_lo == INF else (iv(lam_L) * ival.sqr(iv(r_lo))).inf
    b = INF if radius == INF else (0.5 * iv(kp_min) * ival.sqr(iv(radius))).inf
    return min(a, b)
