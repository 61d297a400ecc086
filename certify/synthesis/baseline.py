"""The baseline of [6] (Qu, Dorsey, Zhang, Dawson 1991): scalar gains and 0 < alpha < 1 (MATH.md section 6).

Controller (4) feeds back ``s2 Edot + s1 E = s2 S + (s1 - alpha s2) E``, i.e. ``Kv = s2 I`` and
``Kp = (s1 - alpha s2) I``; its proof needs ``0 < alpha < 1``. The baseline is a synthesis under those
restrictions: the same robot, constants and limits, with the design space so restricted, give the numbers
the addendum's freedom is measured against.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..bounds.constants import Constants
from ..spec.types import Limits
from .search import Design, synthesize

__all__ = ["Baseline", "baseline", "limits_for_given"]


@dataclass(frozen=True)
class Baseline:
    """The best design under [6]'s restrictions; ``design`` is None when none exists (reason says why).

    s1, s2 : [6]'s scalar gains (``Kv = s2 I``, ``Kp = (s1 - alpha s2) I``).
    """

    design: Design | None
    reason: str
    s1: float | None
    s2: float | None


def baseline(
    constants: Constants, n: int, limits: Limits, alpha_range: tuple[float, float], initial_error: float
) -> Baseline:
    """Synthesize under [6]'s restrictions: scalar gains, alpha in ``alpha_range`` and below 1.

    Parameters
    ----------
    constants : Constants
        The problem's constants.
    n : int
        The number of joints.
    limits : Limits
        The gain (and torque) limits.
    alpha_range : (float, float), 1/s
        The alphas searched (cut at 1).
    initial_error : float
        ||y(0)|| the design must cover.
    """
    lo = alpha_range[0]
    if lo >= 1.0:
        return Baseline(None, f"alpha_range starts at {lo:g}: [6] needs alpha < 1", None, None)
    design, _ = synthesize(  # scalar gains, 0 < alpha < 1: MATH.md section 6
        constants, n, limits, (lo, min(alpha_range[1], 1.0)), initial_error, scalar=True, alpha_below=1.0,
        grid=17,
    )
    if design is None:
        return Baseline(None, "no scalar-gain design with alpha < 1 meets the limits", None, None)
    s2 = float(design.Kv[0, 0])
    s1 = float(design.Kp[0, 0] + design.alpha * s2)  # Kp = (s1 - alpha s2) I, controller (4)
    return Baseline(design, "", s1, s2)


def limits_for_given(Kp: np.ndarray, Kv: np.ndarray, limits: Limits) -> Limits:
    """Gain limits for the baseline when the spec gives gains but no limits: those gains' own sizes."""
    kp = limits.kp_max if limits.kp_max is not None else float(np.linalg.eigvalsh(Kp)[-1])
    kv = limits.kv_max if limits.kv_max is not None else float(np.linalg.eigvalsh(Kv)[-1])
    return Limits(kp, kv, limits.torque)
