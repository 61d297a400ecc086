"""Theorem 1: uniform ultimate boundedness (MATH.md section 3), from the Lemma, in verified arithmetic.

Every number is the end that is safe for the proof: lower ends of margins and regions (r2, level_max,
region_y), upper ends of everything that must be small (r1, ultimate bounds, envelopes, the invariant level).
No inequality is decided on a non-finite number (`certify.theorems._verified`).
"""

from __future__ import annotations

from dataclasses import dataclass

import ival

from ._verified import INF, iv, level_max, not_finite, overflow
from .lemma import Lemma
from .levelset import s_envelope, shifted_level, shifted_plane, ultimate_level

__all__ = ["Theorem1", "theorem1"]


@dataclass(frozen=True)
class Theorem1:
    """Theorem 1 (uniform ultimate boundedness) for solutions with ``||y(0)|| <= initial_error``.

    The sublevel sets ``{V* <= c}`` are invariant for ``c* < c < level_max``, where ``c*``
    (``ultimate_level``) is a level whose sublevel set holds every state where V*dot may be non-negative:
    the plane bound's (`certify.theorems.levelset`), or (16b)'s ball ``lambda_U r1^2`` when that is smaller
    or the Lemma has no plane bound; and
    ``level_max = min(lambda_L r2^2, lambda_min(Kp) radius^2 / 2)``: below it every state has
    ``||y|| < r2`` (where V*dot < 0 beyond r1) and ``||E|| < radius`` (so q = q_d - E stays in the joint
    box the constants were computed over; ``V* >= lambda_min(Kp) ||E||^2 / 2``).

    Attributes
    ----------
    lemma : the Lemma (16) the theorem was proven from (its s3, xi0..xi2, lambda_L, lambda_U)
    holds : xi1 > 0, real roots, and the ultimate set ``{V* <= c*}`` fits below ``level_max``
    reasons : why it does not hold, or does not cover ``initial_error``, in words (empty when both are fine)
    r1, r2 : roots of ``xi2 r^2 - xi1 r + xi0`` (r1 an upper, r2 a lower end; None without real roots;
        r2 = inf when xi2 = 0)
    level_max : the largest certified level of V*, J; region_y : ``sqrt(level_max / lambda_U)``, the
        region of attraction in ``||y||``
    ultimate_level : c*, J; ultimate_E_16b : the ultimate bound on ||E|| of (16b)'s ball alone,
        ``r1 sqrt(2 lambda_U / lambda_min(Kp))``, rad (what the paper's own bound gives, for comparison)
    ultimate_y : ``sqrt(c* / lambda_L)``; ultimate_E : the smaller of ``ultimate_E_V = sqrt(2 c* /
        lambda_min(Kp))`` and the shifted function's
        ``sqrt(2 shift_level / lambda_min(Kp + (alpha - b) Kv))``,
        rad; shift : the b of the shifted function ``V_b`` when it gives the smaller (else None), and
        shift_level its ultimate level (`certify.theorems.levelset.shifted_level`), J
    envelope_y, envelope_E, envelope_S : bounds on ||y||, ||E||, ||S|| for all t, from the invariant level
        ``level = max(c*, lambda_U initial_error^2)``
    initial_error_covered : holds, and ``level < level_max``
    """

    lemma: Lemma
    holds: bool
    reasons: tuple[str, ...]
    # what exists only once the roots are real (all None when the theorem fails before them)
    r1: float | None = None
    r2: float | None = None
    level_max: float | None = None
    ultimate_level: float | None = None
    ultimate_E_16b: float | None = None
    region_y: float | None = None
    ultimate_y: float | None = None
    ultimate_E: float | None = None
    ultimate_E_V: float | None = None
    shift: float | None = None
    shift_level: float | None = None
    envelope_y: float | None = None
    envelope_E: float | None = None
    envelope_S: float | None = None
    level: float | None = None
    initial_error_covered: bool = False


#: the shifts tried lie on the grid b = alpha k / SHIFTS, k = 1 .. SHIFTS - 1: every second (from k = 2), then
#: the two beside the best of those (the bound is unimodal in b on every shipped problem, and flat near its
#: minimum: within 0.7 % at the neighbours of the best of 16 on slotine-li-gains; a missed optimum costs
#: tightness, never soundness)
SHIFTS = 8


def _shifted(lem: Lemma, m1: float, env_E: float, env_S: float) -> tuple[float, float, float] | None:
    """``(b, level, bound on ||E||)`` of the shifted function at the best of the shifts tried (None where
    none gives a finite bound): every state for all t has
    ``||E|| <= env_E`` and ``||Edot + b E|| <= env_S + (alpha - b) env_E``, so eventually (and, from
    ``V_b(0) = 0``, always) ``V_b <= level`` (`shifted_level` over that box)."""
    a = iv(lem.alpha)
    done: dict[int, tuple[float, float, float] | None] = {}

    def at(k: int) -> tuple[float, float, float] | None:
        if k not in done:
            done[k] = None
            b = lem.alpha * k / SHIFTS
            sp = shifted_plane(lem.plane, b, lem.c_k, m1, lem.kv_max)
            if sp.k > 0:
                z_max = (iv(env_S) + (a - iv(b)) * iv(env_E)).sup
                level = shifted_level(sp, env_E, z_max).level
                E_b = ival.sqrt(2.0 * iv(level) / iv(sp.k)).sup
                if not_finite(level=level, E_b=E_b) is None:
                    done[k] = (b, level, E_b)
        return done[k]

    coarse = [r for r in map(at, range(2, SHIFTS, 2)) if r is not None]
    if coarse:
        k = round(min(coarse, key=lambda r: r[2])[0] / lem.alpha * SHIFTS)
        for j in (k - 1, k + 1):
            if 0 < j < SHIFTS:
                at(j)
    found = [r for r in done.values() if r is not None]
    return min(found, key=lambda r: r[2]) if found else None


def _not_proven(lem: Lemma, reason: str) -> Theorem1:
    """Theorem 1 does not hold, for ``reason``: no root, region, bound or envelope."""
    return Theorem1(lem, False, (reason,))


def theorem1(lem: Lemma, radius: float, m1: float, initial_error: float) -> Theorem1:
    """Theorem 1's certificate from the Lemma (MATH.md section 3).

    Parameters
    ----------
    lem : Lemma
        (16) at the design's alpha and gains.
    radius : float, rad
        ||E|| below which q = q_d - E stays in the joint box the constants cover (inf without joint limits).
    m1 : float, kg m^2
        The lower bound on inf lambda_min(M) (``V* >= m1 ||S||^2 / 2``).
    initial_error : float
        ||y(0)|| the certificate must cover.
    """
    inputs = {"xi0": lem.xi0, "xi1": lem.xi1, "xi2": lem.xi2, "s3": lem.s3, "lambda2": lem.lambda2,
              "lambda_L": lem.lambda_L, "lambda_U": lem.lambda_U, "rho": lem.rho,
              "lambda_min(Kp)": lem.kp_min, "lambda_max(Kp)": lem.kp_max,
              "m1": m1, "initial_error": initial_error,
              **{k: getattr(lem.betas, k) for k in ("beta0", "beta1", "beta2", "beta3", "beta4")}}
    bad = not_finite(**inputs)
    if bad is not None:
        return _not_proven(lem, overflow(bad, inputs))
    if not lem.xi1 > 0:
        return _not_proven(lem, f"xi1 = {lem.xi1:.6g} <= 0: the gains do not dominate the uncertainty")
    if not (lem.lambda_L > 0 and lem.kp_min > 0):  # (16a): V* positive definite
        if not m1 > 0:
            return _not_proven(lem, f"the lower bound on m1 = inf lambda_min(M) is {m1:.3g} <= 0, so V* is "
                                    "not proven positive definite: its branch and bound stopped short (m1's "
                                    "method says what holds it and whether a larger --budget would help)")
        return _not_proven(lem, "V* is not proven positive definite (lambda_min(Kp) not > 0)")
    xi0, xi1, xi2 = iv(lem.xi0), iv(lem.xi1), iv(lem.xi2)
    if lem.xi2 == 0.0:
        r1 = xi0 / xi1
        r2_lo = INF
    else:
        disc = xi1 * xi1 - 4.0 * xi0 * xi2  # real roots need xi1^2 > 4 xi0 xi2 (MATH.md section 3)
        if not disc.inf > 0:
            return _not_proven(lem, "xi1^2 <= 4 xi0 xi2: V*dot is nowhere negative (no real roots)")
        root = ival.sqrt(disc)
        r1 = 2.0 * xi0 / (xi1 + root)  # the small root, in the form that does not cancel
        r2_lo = ((xi1 + root) / (2.0 * xi2)).inf
    r1_hi = r1.sup
    lam_U, lam_L, kp_min = iv(lem.lambda_U), iv(lem.lambda_L), iv(lem.kp_min)
    top = level_max(lem.lambda_L, r2_lo, lem.kp_min, radius)
    ball_level = (lam_U * ival.sqr(iv(r1_hi))).sup  # (16b)'s ultimate set {V* <= lambda_U r1^2}
    # r2 is infinite only when xi2 = 0, the largest level only when r2 and the joint box both are; anything
    # else that is not finite is an overflow and proves nothing
    derived = {"r1": r1_hi, "V* of the ultimate set": ball_level}
    if lem.xi2 != 0.0:
        derived["r2"] = r2_lo
    if r2_lo != INF or radius != INF:
        derived["the largest certified level"] = top
    bad = not_finite(**derived)
    if bad is not None or not r1_hi >= 0:
        return _not_proven(lem, overflow(bad, derived) if bad else f"not proven: r1 = {r1_hi!r} < 0")
    # the plane bound's level: every state where V*dot may be >= 0 and ||y|| < r2 has ||y|| <= r1 (16b), and
    # within that disc V* <= V*_U(||E||, ||S||) <= c* wherever P(||E||, ||S||) >= 0 (docs/math.md)
    c_star = ball_level
    if lem.plane is not None and not_finite(**vars(lem.plane)) is None:
        c_star = min(c_star, ultimate_level(lem.plane, r1_hi).level)
    reasons: list[str] = []
    holds = c_star < top
    if not holds:
        by_r2 = (lam_L * ival.sqr(iv(min(r2_lo, 1e300)))).inf  # lambda_L r2^2
        what = "the joint limits" if radius < INF and top < by_r2 else "r2"
        reasons.append(
            f"the ultimate set (V* <= {c_star:.6g}) does not fit below the largest certified level "
            f"{top:.6g} (limited by {what})"
        )
    region = INF if top == INF else ival.sqrt(iv(top) / lam_U).inf  # rho r2, or the joint box's
    C = iv(c_star)
    ult_y = ival.sqrt(C / lam_L).sup  # ||y|| <= sqrt(c* / lambda_L)
    ult_E = ival.sqrt(2.0 * C / kp_min).sup  # ||E|| <= sqrt(2 c* / lambda_min(Kp))
    ult_E_16b = (iv(r1_hi) * ival.sqrt(2.0 * lam_U / kp_min)).sup  # (16b)'s ball alone
    level = ival.max(C, lam_U * ival.sqr(iv(initial_error)))  # the invariant level of V*
    env_y = ival.sqrt(level / lam_L).sup  # ||y(t)|| <= sqrt(level / lambda_L)
    env_E = ival.sqrt(2.0 * level / kp_min).sup
    env_S = ival.sqrt(2.0 * level / iv(m1)).sup if m1 > 0 else INF
    covered = holds and level.sup < top
    if covered and lem.plane is not None and not_finite(env_E=env_E, env_S=env_S) is None:
        # a second argument on W = S'M S / 2 alone, with ||E|| <= envelope_E for all t (docs/math.md)
        by_W = s_envelope(lem.plane, m1, env_E, env_S, initial_error)
        if by_W is not None:
            env_S = min(env_S, by_W)
    shift = shift_level = None
    ult_E_V = ult_E
    if covered and lem.c_k is not None and lem.plane is not None and m1 > 0 and not_finite(
            c_k=lem.c_k, env_E=env_E, env_S=env_S) is None:
        # the shifted function V_b, on the states the invariant level allows for all t (docs/math.md)
        best = _shifted(lem, m1, env_E, env_S)
        if best is not None and best[2] < ult_E:
            shift, shift_level, ult_E = best
    results = {"the ultimate bound on ||y||": ult_y, "the ultimate bound on ||E||": ult_E,
               "(16b)'s ultimate bound on ||E||": ult_E_16b,
               "the envelope on ||y||": env_y, "the envelope on ||E||": env_E, "the envelope on ||S||": env_S,
               "the invariant level": level.sup}
    bad = not_finite(**results)
    if bad is not None:
        return _not_proven(lem, overflow(bad, results))
    if holds and not covered:
        reasons.append(f"initial_error {initial_error:g} is not inside the region of attraction {region:.6g}")
    return Theorem1(
        lemma=lem,
        holds=holds,
        reasons=tuple(reasons),
        r1=r1_hi,
        r2=r2_lo,
        level_max=top,
        ultimate_level=c_star,
        ultimate_E_16b=ult_E_16b,
        region_y=region,
        ultimate_y=ult_y,
        ultimate_E=ult_E,
        ultimate_E_V=ult_E_V,
        shift=shift,
        shift_level=shift_level,
        envelope_y=env_y,
        envelope_E=env_E,
        envelope_S=env_S,
        level=level.sup,
        initial_error_covered=covered,
    )
