"""Outward rounding of single numbers into the doubles a proof may use.

Which exact number a double stands for matters (MATH.md section 1): a parameter's box ends are the decimals
the user wrote, kept exactly by the spec loader (`certify.spec.types.Uncertain`, `ParameterBox.lo_exact`);
the controller's known part is the doubles it runs (`ParameterBox.nominal`), exact as they are.
"""

from __future__ import annotations

import math
from fractions import Fraction

__all__ = ["down", "up"]


def up(x: float | Fraction) -> float:
    """The smallest double >= x (x a decimal's exact value or a double)."""
    f = float(x)
    return f if Fraction(f) >= Fraction(x) else math.nextafter(f, math.inf)


def down(x: float | Fraction) -> float:
    """The largest double <= x."""
    f = float(x)
    return f if Fraction(f) <= Fraction(x) else math.nextafter(f, -math.inf)
