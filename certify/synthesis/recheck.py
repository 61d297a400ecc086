"""Independent re-check of a solver's gains (MATH.md section 5): a solver's "optimal" is never the proof.

The returned matrices are rounded to readable values, made exactly symmetric, scaled into the gain limits
if the solver overshot them, and their eigenvalues enclosed with `crlin.eig_sym` (verified, independent of
the SDP solver). The margins of every LMI travel with the certificate.
"""

from __future__ import annotations

from dataclasses import dataclass

import ival
import numpy as np

from ..theorems import GainSpectrum, gain_spectrum, lambda_max_upper

__all__ = ["Recheck", "clean_gains", "recheck"]


@dataclass(frozen=True)
class Recheck:
    """Verified margins of the LMIs for the gains as returned (>= 0 means the LMI holds).

    Kp_pd, Kv_pd : lower ends of lambda_min; kp_limit, kv_limit : ``k_max - lambda_max`` (lower ends);
    s3 : verified ``min(alpha lambda_min(Kp), lambda_min(Kv))``; s3_solver : the solver's t.
    """

    Kp_pd: float
    Kv_pd: float
    kp_limit: float
    kv_limit: float
    s3: float
    s3_solver: float | None
    passed: bool


def _symmetric_round(K: np.ndarray, digits: int = 7) -> np.ndarray:
    scale = float(np.max(np.abs(K))) or 1.0
    quantum = 10.0 ** (np.floor(np.log10(scale)) - digits + 1)
    R = np.round(np.triu(K) / quantum) * quantum
    return np.triu(R) + np.triu(R, 1).T


def clean_gains(K: np.ndarray, k_max: float) -> np.ndarray:
    """Round to 7 significant digits, symmetrize exactly, scale down until lambda_max <= k_max (verified)."""
    K = _symmetric_round(np.asarray(K, float))
    for _ in range(60):
        hi = lambda_max_upper(K)  # the end gain_spectrum gives, for one matrix
        if hi <= k_max:
            return K
        K = _symmetric_round(K * (k_max / hi) * (1 - 1e-9 * (1 + _)), digits=12)
    raise ArithmeticError("could not scale the gains into their limit")


def recheck(
    Kp: np.ndarray,
    Kv: np.ndarray,
    alpha: float,
    kp_max: float | None,
    kv_max: float | None,
    s3_solver: float | None,
) -> tuple[Recheck, GainSpectrum]:
    """Verify positive definiteness, the gain limits and s3 for the exact matrices Kp, Kv."""
    sp = gain_spectrum(Kp, Kv)
    kp_lim = (kp_max - sp.kp_max[1]) if kp_max is not None else float("inf")
    kv_lim = (kv_max - sp.kv_max[1]) if kv_max is not None else float("inf")
    s3 = min((ival.Interval(alpha, alpha) * ival.Interval(sp.kp_min[0], sp.kp_min[0])).inf, sp.kv_min[0])
    ok = sp.kp_min[0] > 0 and sp.kv_min[0] > 0 and kp_lim >= 0 and kv_lim >= 0
    return Recheck(sp.kp_min[0], sp.kv_min[0], kp_lim, kv_lim, s3, s3_solver, ok), sp
