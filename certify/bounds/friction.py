"""The friction and disturbance constants, exact from the spec (MATH.md section 2): ``f_d = max_i sup |Fd_i -
Fd_k,i|``, ``f_s = ||coulomb bounds||``, ``t_d`` the disturbance bound, each rounded up.

f_d compares the true coefficient, anywhere in the box of the decimals the user wrote (``lo_exact``,
``hi_exact``), with the controller's ``Fd_k``, the double it runs (``Fraction(nominal)`` is that double's
exact value, not a guess at a decimal). The Coulomb and disturbance bounds are the decimals written
(`certify.spec.types.exact`: 0.3 is 3/10, which the double 0.3 is just below), enclosed outward.
"""

from __future__ import annotations

from fractions import Fraction

from ..model.interval import enclose
from ..model.parameters import ParameterBox
from ..spec.types import Friction, exact
from .constants import Bound, Constants
from .rounding import up
from .verified import vector_norm_upper

__all__ = ["friction_constants"]


def friction_constants(
    box: ParameterBox, friction: Friction, sampled: Constants
) -> tuple[Bound, Bound, Bound]:
    """``(f_d, f_s, t_d)``, rigorous."""
    nominal = box.nominal
    f_d = max(
        (max(box.hi_exact[i] - Fraction(nominal[i]), Fraction(nominal[i]) - box.lo_exact[i])
         for i in box.viscous),
        default=Fraction(0),
    )
    fr = friction
    f_s = vector_norm_upper([enclose(exact(c)) for c in fr.coulomb]) if fr.coulomb else 0.0
    return (
        Bound(sampled.f_d.sampled, up(f_d), True, "exact from the spec's decimals, rounded up"),
        Bound(sampled.f_s.sampled, float(f_s), True, "||coulomb||, rounded up"),
        Bound(sampled.t_d.sampled, up(exact(fr.disturbance)), True, "spec, rounded up"),
    )
