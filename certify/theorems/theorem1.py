"""Theorem 1: uniform ultimate boundedness (MATH.md section 3), as the certificate reports it."""

from __future__ import annotations

from dataclasses import dataclass

from ..synthesis.search import Design, TorqueCheck

__all__ = ["Theorem1", "theorem1"]


@dataclass(frozen=True)
class Theorem1:
    """Theorem 1's verdict and numbers (proof-safe ends, see `certify.bounds.lemma`).

    holds : xi1 > 0, real roots, and the ultimate set fits in the region where V*dot < 0;
    certifies : holds, covers ``initial_error`` and (with torque limits) stays within them.
    """

    holds: bool
    certifies: bool
    reasons: tuple[str, ...]
    s3: float
    lambda2: float
    xi0: float
    xi1: float
    xi2: float
    r1: float | None
    r2: float | None
    lambda_L: float
    lambda_U: float
    ultimate_bound_y: float | None
    ultimate_bound_E: float | None
    region_of_attraction_y: float | None
    initial_error_covered: bool
    envelope_y: float | None
    torque: TorqueCheck | None


def theorem1(design: Design) -> Theorem1:
    lem, ult = design.lemma, design.ultimate
    reasons = list(ult.reasons)
    if design.torque is not None and not design.torque.within:
        over = [
            f"joint {i + 1}: |T| <= {b:.4g} > {lim:g} N m"
            for i, (b, lim) in enumerate(zip(design.torque.bound, design.torque.limits))
            if not b <= lim
        ]
        reasons.append("torque limits not met over the certified set (" + "; ".join(over) + ")")
    return Theorem1(
        holds=ult.holds,
        certifies=design.ok,
        reasons=tuple(reasons),
        s3=lem.s3,
        lambda2=lem.lambda2,
        xi0=lem.xi0,
        xi1=lem.xi1,
        xi2=lem.xi2,
        r1=ult.r1,
        r2=ult.r2,
        lambda_L=lem.lambda_L,
        lambda_U=lem.lambda_U,
        ultimate_bound_y=ult.ultimate_y if ult.holds else None,
        ultimate_bound_E=ult.ultimate_E if ult.holds else None,
        region_of_attraction_y=ult.region_y if ult.holds else None,
        initial_error_covered=ult.initial_error_covered,
        envelope_y=ult.envelope_y if ult.holds else None,
        torque=design.torque,
    )
