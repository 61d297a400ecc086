"""Lemma (16) in verified arithmetic (MATH.md section 3): the gains' spectrum, s3, lambda2, xi0..xi2, (16a).

Every quantity is computed in interval arithmetic (`ival`, outward rounding) from the constants' ``bound``
values and the exact binary values of the gains; the eigenvalues of the gains are enclosed by
`crlin.eig_sym`. Each result is the end that is safe for the proof: lower ends of margins (xi1, s3,
lambda_L, rho), upper ends of everything that must be small (xi0, xi2, lambda_U). Theorems 1 and 2
(`certify.theorems.theorem1`, `certify.theorems.theorem2`) then only compare these floats.
"""

from __future__ import annotations

from dataclasses import dataclass

import crlin
import ival
import numpy as np

from ..bounds.constants import Betas, Constants, beta_terms
from ._verified import iv
from .levelset import PlaneBound, plane_bound

__all__ = ["GainSpectrum", "gain_spectrum", "lambda_max_upper", "Lemma", "lemma"]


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
    """Enclose lambda_min and lambda_max of Kp and Kv.

    Parameters
    ----------
    Kp, Kv : (n, n) ndarray, N m / rad and N m s / rad
        The gains; each must be exactly symmetric.

    Raises
    ------
    ValueError
        When a gain matrix is not exactly symmetric.
    """
    for K in (Kp, Kv):
        _symmetric(K)
    (pmin, pmax), (vmin, vmax) = _extremes(Kp), _extremes(Kv)
    return GainSpectrum(pmin, pmax, vmin, vmax)


def lambda_max_upper(K: np.ndarray) -> float:
    """The upper end of the enclosure of lambda_max(K) that `gain_spectrum` gives (one matrix: what a gain
    limit is checked against). Raises ValueError when K is not exactly symmetric."""
    _symmetric(K)
    return _extremes(K)[1][1]


def _symmetric(K: np.ndarray) -> None:
    if not np.array_equal(K, K.T):
        raise ValueError("gain matrices must be exactly symmetric")


@dataclass(frozen=True)
class Lemma:
    """(16a)/(16b) at one alpha and one pair of gains; every field is the proof-safe end (module doc).

    betas : (13) at alpha (upper ends); kp_min, kv_min : lower ends of lambda_min(Kp), lambda_min(Kv);
    kp_max, kv_max : upper ends of lambda_max; plane : the coefficients of the bound on V*dot in the
    (||E||, ||S||) plane (`certify.theorems.levelset`), from which Theorem 1 takes its ultimate level; None
    for a Lemma built from its numbers alone, and Theorem 1 then uses (16b)'s ball; c_k : the constant of
    Theorem 1's shifted function (None: not computed, and Theorem 1 does without it).
    """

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
    plane: PlaneBound | None = None
    c_k: float | None = None  # sup ||Vm_k(q, v)|| over unit v (`Constants.c_k`), for the shifted function


def _between(lo: float, hi: float) -> ival.Interval:
    return ival.Interval(float(lo), float(hi))


def lemma(constants: Constants, alpha: float, spectrum: GainSpectrum) -> Lemma:
    """The Lemma's numbers: ``V*dot <= ||y|| (xi0 - xi1 ||y|| + xi2 ||y||^2)`` (16b), with (16a)'s bounds.

    Parameters
    ----------
    constants : Constants
        The constants of MATH.md section 2; their ``bound`` values are used.
    alpha : float, 1/s
        The controller's alpha (S = Edot + alpha E).
    spectrum : GainSpectrum
        The enclosed eigenvalues of Kp and Kv (`gain_spectrum`).
    """
    c = {k: iv(b.bound) for k, b in constants.named().items()}
    a = iv(alpha)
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
    rho = ival.sqrt(iv(lam_L.inf) / iv(lam_U.sup)) if lam_L.inf > 0 else iv(0.0)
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
        plane=plane_bound(constants, alpha, spectrum.kp_min[0], spectrum.kv_min[0], spectrum.kp_max[1]),
        c_k=None if constants.c_k is None else constants.c_k.bound,
    )
