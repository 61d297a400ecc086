"""The Lemma (16) and the numbers of Theorems 1 and 2, in verified arithmetic (MATH.md sections 3 and 4).

Every quantity is computed in interval arithmetic (`ival`, outward rounding) from the constants' ``bound``
values and the exact binary values of the gains; the eigenvalues of the gains are enclosed by
`crlin.eig_sym`. Each result is the end that is safe for the proof: lower ends of margins (xi1, s3,
lambda_L, rho, r2, regions), upper ends of everything that must be small (xi0, xi2, lambda_U, r1, ultimate
bounds, envelopes, torques). A proof then only compares these floats.

Infinity (no joint limits: radius = inf; xi2 = 0: r2 = inf) is handled outside the intervals. Any other
non-finite number (an overflow: a gravity of 1e200 once turned xi0 and r1 into -inf and a Theorem "held";
MATH.md section 8.5) decides nothing: `ultimate` and `asymptotic`, where the Theorems' verdicts are made,
first ask `_not_finite` about every number they compare and answer "not proven" with its name.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import crlin
import ival
import numpy as np

from .constants import Betas, Constants, beta_terms

__all__ = [
    "GainSpectrum",
    "gain_spectrum",
    "Lemma",
    "lemma",
    "Ultimate",
    "ultimate",
    "Asymptotic",
    "asymptotic",
    "torque_bound",
]

INF = float("inf")


def _not_finite(**values: float | None) -> str | None:
    """The name of the first of ``values`` that is not a finite number, or None when all are."""
    for name, x in values.items():
        if x is None or not math.isfinite(x):
            return name
    return None


def _overflow(name: str, values: dict[str, float | None]) -> str:
    return (f"not proven: {name} = {values[name]!r} is not a finite number (an overflow or an undefined "
            "result), and no inequality of the proof is decided on one")


def _iv(x: float) -> ival.Interval:
    return ival.Interval(float(x), float(x))


@dataclass(frozen=True)
class GainSpectrum:
    """Verified enclosures of the gains' extreme eigenvalues: ``[lo, hi]`` pairs."""

    kp_min: tuple[float, float]
    kp_max: tuple[float, float]
    kv_min: tuple[float, float]
    kv_max: tuple[float, float]


def _extremes(K: np.ndarray) -> tuple[tuple[float, float], tuple[float, float]]:
    """Enclosures of lambda_min and lambda_max: crlin's verified eigenvalues, intersected with
    Gershgorin's discs summed in outward-rounded arithmetic (exact for diagonal gains)."""
    lo, hi = crlin.eig_sym(np.ascontiguousarray(K, dtype=float))
    off = np.abs(K - np.diag(np.diag(K)))
    radius = ival.Interval(np.zeros(len(K)), np.zeros(len(K)))
    for j in range(len(K)):
        radius = radius + ival.Interval(off[:, j], off[:, j])
    diag = ival.Interval(np.diag(K).copy(), np.diag(K).copy())
    g_lo, g_hi = float(np.min((diag - radius).inf)), float(np.max((diag + radius).sup))
    kmin = (max(float(np.min(lo)), g_lo), float(np.min(hi)))
    kmax = (float(np.max(lo)), min(float(np.max(hi)), g_hi))
    return kmin, kmax


def gain_spectrum(Kp: np.ndarray, Kv: np.ndarray) -> GainSpectrum:
    """Enclose lambda_min and lambda_max of Kp and Kv (each must be exactly symmetric)."""
    for K in (Kp, Kv):
        if not np.array_equal(K, K.T):
            raise ValueError("gain matrices must be exactly symmetric")
    (pmin, pmax), (vmin, vmax) = _extremes(Kp), _extremes(Kv)
    return GainSpectrum(pmin, pmax, vmin, vmax)


@dataclass(frozen=True)
class Lemma:
    """(16a)/(16b) at one alpha and one pair of gains; every field is the proof-safe end (module doc)."""

    alpha: float
    s3: float
    lambda2: float
    betas: Betas
    xi0: float
    xi1: float
    xi2: float
    lambda_L: float
    lambda_U: float
    rho: float
    kp_min: float  # lower end of lambda_min(Kp)
    kp_max: float  # upper end of lambda_max(Kp)
    kv_min: float
    kv_max: float


def _between(lo: float, hi: float) -> ival.Interval:
    return ival.Interval(float(lo), float(hi))


def lemma(constants: Constants, alpha: float, spectrum: GainSpectrum) -> Lemma:
    """The Lemma's numbers: ``V*dot <= ||y|| (xi0 - xi1 ||y|| + xi2 ||y||^2)`` (16b), with (16a)'s bounds."""
    c = {k: _iv(b.bound) for k, b in constants.named().items()}
    a = _iv(alpha)
    ka = ival.sqrt(1.0 + a * a)
    lam2 = a * (1.0 + ka) / 2.0  # lambda_max(R2), MATH.md section 3
    b0, b1, b2, b3, b4 = beta_terms(
        c["c_u"], c["c_u_prime"], c["v_d"], c["f_d"], c["g_u"], c["f_s"], c["t_d"], ka
    )  # (13)
    kp_min = _between(*spectrum.kp_min)
    s3 = ival.min(a * kp_min, _between(*spectrum.kv_min))  # (20): lambda_min(diag(alpha Kp, Kv))
    xi0 = b0 + c["lambda3"] * c["m3"]  # (16b)
    xi1 = s3 - b3 - lam2 * c["m3"] - b1
    xi2 = b4 + b2
    lam_L = 0.5 * ival.min(c["m1"], kp_min)  # (16a), with the 1/2 of (15)
    lam_U = 0.5 * ival.max(c["m2"], _between(*spectrum.kp_max))
    # rho is computed from the safe ends so that rho^2 <= lambda_L / lambda_U holds for the reported ends
    rho = ival.sqrt(_iv(lam_L.inf) / _iv(lam_U.sup)) if lam_L.inf > 0 else _iv(0.0)
    return Lemma(
        alpha=alpha,
        s3=s3.inf,
        lambda2=lam2.sup,
        betas=Betas(alpha, b0.sup, b1.sup, b2.sup, b3.sup, b4.sup),
        xi0=xi0.sup,
        xi1=xi1.inf,
        xi2=xi2.sup,
        lambda_L=lam_L.inf,
        lambda_U=lam_U.sup,
        rho=rho.inf,
        kp_min=spectrum.kp_min[0],
        kp_max=spectrum.kp_max[1],
        kv_min=spectrum.kv_min[0],
        kv_max=spectrum.kv_max[1],
    )


@dataclass(frozen=True)
class Ultimate:
    """Theorem 1 (uniform ultimate boundedness) for solutions with ``||y(0)|| <= initial_error``.

    The sublevel sets ``{V* <= c}`` are invariant for ``lambda_U r1^2 < c < level_max``, where
    ``level_max = min(lambda_L r2^2, lambda_min(Kp) radius^2 / 2)``: below it every state has
    ``||y|| < r2`` (where V*dot < 0 beyond r1) and ``||E|| < radius`` (so q = q_d - E stays in the joint
    box the constants were computed over; ``V* >= lambda_min(Kp) ||E||^2 / 2``).

    r1, r2 : roots of ``xi2 r^2 - xi1 r + xi0`` (r1 an upper, r2 a lower end; None without real roots;
    r2 = inf when xi2 = 0); region_y = sqrt(level_max / lambda_U); ultimate_y = r1 / rho;
    ultimate_E = r1 sqrt(2 lambda_U / lambda_min(Kp)); envelope_y, envelope_E, envelope_S : bounds on
    ||y||, ||E||, ||S|| for all t, from the invariant level ``level = lambda_U max(initial_error, r1)^2``.
    """

    holds: bool
    reasons: tuple[str, ...]
    r1: float | None
    r2: float | None
    level_max: float | None
    region_y: float | None
    ultimate_y: float | None
    ultimate_E: float | None
    envelope_y: float | None
    envelope_E: float | None
    envelope_S: float | None
    level: float | None
    initial_error_covered: bool


def _level_max(lam_L: float, r_lo: float, kp_min: float, radius: float) -> float:
    """min(lambda_L r^2, lambda_min(Kp) radius^2 / 2), lower end; inf when both are unbounded."""
    a = INF if r_lo == INF else (_iv(lam_L) * ival.sqr(_iv(r_lo))).inf
    b = INF if radius == INF else (0.5 * _iv(kp_min) * ival.sqr(_iv(radius))).inf
    return min(a, b)


def ultimate(lem: Lemma, radius: float, m1: float, initial_error: float) -> Ultimate:
    """Theorem 1's certificate from the Lemma (MATH.md section 3)."""
    none = Ultimate(False, (), None, None, None, None, None, None, None, None, None, None, False)
    inputs = {"xi0": lem.xi0, "xi1": lem.xi1, "xi2": lem.xi2, "s3": lem.s3, "lambda2": lem.lambda2,
              "lambda_L": lem.lambda_L, "lambda_U": lem.lambda_U, "rho": lem.rho, "lambda_min(Kp)": lem.kp_min,
              "lambda_max(Kp)": lem.kp_max, "m1": m1, "initial_error": initial_error,
              **{k: getattr(lem.betas, k) for k in ("beta0", "beta1", "beta2", "beta3", "beta4")}}
    bad = _not_finite(**inputs)
    if bad is not None:
        return _with(none, _overflow(bad, inputs))
    if not lem.xi1 > 0:
        return _with(none, f"xi1 = {lem.xi1:.6g} <= 0: the gains do not dominate the uncertainty")
    if not (lem.lambda_L > 0 and lem.kp_min > 0):
        if not m1 > 0:
            return _with(none, f"the lower bound on m1 = inf lambda_min(M) is {m1:.3g} <= 0, so V* is not proven "
                               "positive definite: its branch and bound stopped short (try a larger --budget)")
        return _with(none, "V* is not proven positive definite (lambda_min(Kp) not > 0)")
    xi0, xi1, xi2 = _iv(lem.xi0), _iv(lem.xi1), _iv(lem.xi2)
    if lem.xi2 == 0.0:
        r1 = xi0 / xi1
        r2_lo = INF
    else:
        disc = xi1 * xi1 - 4.0 * xi0 * xi2
        if not disc.inf > 0:
            return _with(none, "xi1^2 <= 4 xi0 xi2: V*dot is nowhere negative (no real roots)")
        root = ival.sqrt(disc)
        r1 = 2.0 * xi0 / (xi1 + root)  # the small root, in the form that does not cancel
        r2_lo = ((xi1 + root) / (2.0 * xi2)).inf
    r1_hi = r1.sup
    lam_U, lam_L, kp_min = _iv(lem.lambda_U), _iv(lem.lambda_L), _iv(lem.kp_min)
    level_max = _level_max(lem.lambda_L, r2_lo, lem.kp_min, radius)
    ultimate_level = (lam_U * ival.sqr(_iv(r1_hi))).sup
    # r2 is infinite only when xi2 = 0, the largest level only when r2 and the joint box both are; anything
    # else that is not finite is an overflow and proves nothing
    derived = {"r1": r1_hi, "V* of the ultimate set": ultimate_level}
    if lem.xi2 != 0.0:
        derived["r2"] = r2_lo
    if r2_lo != INF or radius != INF:
        derived["the largest certified level"] = level_max
    bad = _not_finite(**derived)
    if bad is not None or not r1_hi >= 0:
        return _with(none, _overflow(bad, derived) if bad else f"not proven: r1 = {r1_hi!r} < 0")
    reasons: list[str] = []
    holds = ultimate_level < level_max
    if not holds:
        what = "the joint limits" if radius < INF and level_max < (lam_L * ival.sqr(_iv(min(r2_lo, 1e300)))).inf else "r2"
        reasons.append(
            f"the ultimate set (V* <= {ultimate_level:.6g}) does not fit below the largest certified level "
            f"{level_max:.6g} (limited by {what})"
        )
    region = INF if level_max == INF else ival.sqrt(_iv(level_max) / lam_U).inf
    ult_y = (_iv(r1_hi) / _iv(lem.rho)).sup if lem.rho > 0 else INF
    ult_E = (_iv(r1_hi) * ival.sqrt(2.0 * lam_U / kp_min)).sup
    level = lam_U * ival.sqr(_iv(max(initial_error, r1_hi)))  # the invariant level of V*
    env_y = ival.sqrt(level / lam_L).sup
    env_E = ival.sqrt(2.0 * level / kp_min).sup
    env_S = ival.sqrt(2.0 * level / _iv(m1)).sup if m1 > 0 else INF
    covered = holds and level.sup < level_max
    results = {"the ultimate bound on ||y||": ult_y, "the ultimate bound on ||E||": ult_E,
               "the envelope on ||y||": env_y, "the envelope on ||E||": env_E, "the envelope on ||S||": env_S,
               "the invariant level": level.sup}
    bad = _not_finite(**results)
    if bad is not None:
        return _with(none, _overflow(bad, results))
    if holds and not covered:
        reasons.append(f"initial_error {initial_error:g} is not inside the region of attraction {region:.6g}")
    return Ultimate(
        holds=holds,
        reasons=tuple(reasons),
        r1=r1_hi,
        r2=r2_lo,
        level_max=level_max,
        region_y=region,
        ultimate_y=ult_y,
        ultimate_E=ult_E,
        envelope_y=env_y,
        envelope_E=env_E,
        envelope_S=env_S,
        level=level.sup,
        initial_error_covered=covered,
    )


def _with(u: Ultimate, reason: str) -> Ultimate:
    return Ultimate(**{**u.__dict__, "reasons": (reason,)})


@dataclass(frozen=True)
class Asymptotic:
    """Theorem 2's numbers at rest: ``V*dot <= -||y||^2 (xi1* - xi2* ||y||)`` (MATH.md section 4).

    rest_level : the largest level ``min(lambda_L (xi1*/xi2*)^2, lambda_min(Kp) rest_radius^2 / 2)`` below
    which V*dot < 0 away from 0 and q stays in the joint box; region_y : the ball ``sqrt(rest_level /
    lambda_U)`` it contains; caught : Theorem 1's invariant level is below rest_level when the motion stops.
    """

    xi1: float
    xi2: float
    stable: bool
    rest_level: float | None
    region_y: float | None
    caught: bool
    reason: str = ""  # why not stable, naming the real cause


def asymptotic(constants: Constants, lem: Lemma, rest_radius: float, level: float | None) -> Asymptotic:
    """xi1* = s3 - lambda2 m3 - L_g, xi2* = beta4* + beta2* (MATH.md section 4)."""
    c = {k: _iv(b.bound) for k, b in constants.named().items()}
    a = _iv(lem.alpha)
    ka = ival.sqrt(1.0 + a * a)
    xi1 = _iv(lem.s3) - _iv(lem.lambda2) * c["m3"] - c["L_g"]
    xi2 = c["c_u"] * ka + c["c_u_prime"] * ka * ka
    inputs = {"xi1*": xi1.inf, "xi2*": xi2.sup, "lambda_L": lem.lambda_L, "lambda_U": lem.lambda_U,
              "lambda_min(Kp)": lem.kp_min, "m1": constants.m1.bound}
    bad = _not_finite(**inputs)
    why = ""
    if bad is not None:
        why = _overflow(bad, inputs)
    elif not lem.lambda_L > 0:
        why = (f"lambda_L = {lem.lambda_L:.6g} <= 0: V* is not proven positive definite (the lower bound on "
               f"m1 = inf lambda_min(M) is {constants.m1.bound:.3g})")
    elif not lem.kp_min > 0:
        why = "lambda_min(Kp) is not proven > 0, so V* is not proven positive definite"
    elif not xi1.inf > 0:
        why = f"xi1* = {xi1.inf:.6g} <= 0: the gains do not dominate at rest"
    if why:
        return Asymptotic(xi1.inf, xi2.sup, False, None, None, False, why)
    r_lo = INF if xi2.sup == 0 else (xi1 / _iv(xi2.sup)).inf
    rest_level = _level_max(lem.lambda_L, r_lo, lem.kp_min, rest_radius)
    region = INF if rest_level == INF else ival.sqrt(_iv(rest_level) / _iv(lem.lambda_U)).inf
    derived = {"the basin at rest": region} if (r_lo != INF or rest_radius != INF) else {}
    if xi2.sup != 0:
        derived["xi1*/xi2*"] = r_lo
    if level is not None:
        derived["Theorem 1's invariant level"] = level
    bad = _not_finite(**derived)
    if bad is not None:
        return Asymptotic(xi1.inf, xi2.sup, False, None, None, False, _overflow(bad, derived))
    caught = level is not None and level < rest_level
    return Asymptotic(xi1.inf, xi2.sup, True, rest_level, region, caught)


def torque_bound(
    constants: Constants,
    alpha: float,
    Kp: np.ndarray,
    Kv: np.ndarray,
    e_max: float,
    s_max: float,
) -> np.ndarray:
    """Per-joint upper bounds on |T_i| of controller (14) while ``||E|| <= e_max``, ``||S|| <= s_max``.

    ``T = M_k (qdd_d + alpha Edot) + Vm_k(q, qd) (qd_d + alpha E) + G_k + F_k + Kv S + Kp E`` with
    ``||Edot|| <= ||S|| + alpha ||E||`` and ``||qd|| <= v_d + ||Edot||``; row i of each matrix term is
    bounded by its row norm (sampled sups of ``constants.feedforward``), the PD part by the exact row
    norms of Kp and Kv.
    """
    ff = constants.feedforward
    if not ff:
        raise ValueError("torque bounds need the feedforward constants (the spec gives no torque limits)")
    a, E, S = _iv(alpha), _iv(e_max), _iv(s_max)
    lam3, vd = _iv(constants.lambda3.bound), _iv(constants.v_d.bound)
    edot = S + a * E
    out = []
    for i in range(len(Kp)):
        t = _iv(ff["M_k_row"][i].bound) * (lam3 + a * edot)
        t = t + _iv(ff["Vm_k_row"][i].bound) * (vd + edot) * (vd + a * E)
        t = t + _iv(ff["G_k"][i].bound) + _iv(ff["Fd_k"][i].bound) * (vd + edot)
        if "G_u_goal" in ff:
            t = t + _iv(ff["G_u_goal"][i].bound)
        row_p = ival.sqrt(sum((ival.sqr(_iv(x)) for x in Kp[i]), _iv(0.0)))
        row_v = ival.sqrt(sum((ival.sqr(_iv(x)) for x in Kv[i]), _iv(0.0)))
        t = t + row_p * E + row_v * S
        out.append(t.sup)
    return np.array(out)


def finite(x: float | None) -> float | None:
    """A number for JSON: None for a quantity that does not exist or is infinite."""
    if x is None or not math.isfinite(x):
        return None
    return float(x)
