"""The torque bound: per-joint bounds on |T_i| of controller (14) over the set Theorem 1 certifies.

With torque limits, a certificate also promises that the control torque stays within them for every state
Theorem 1's envelope allows (MATH.md section 5); synthesis poses its torque constraint on the same bound.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import ival
import numpy as np

from ..bounds.constants import Constants
from ._verified import iv
from .theorem1 import Theorem1

__all__ = ["TorqueCheck", "torque_bound", "torque_check", "torque_on_level"]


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
    bounded by its row norm (``constants.feedforward``: rigorous enclosures of the rows' sups over the
    operating set, sampled ones only in a --fast estimate), the PD part by the exact row norms of Kp and Kv.

    Parameters
    ----------
    constants : Constants
        With ``feedforward`` (computed only when the spec gives torque limits).
    alpha : float, 1/s
    Kp, Kv : (n, n) ndarray
        The gains (zero matrices give the feedforward part alone).
    e_max, s_max : float
        Bounds on ||E|| (rad) and ||S|| (rad/s).

    Returns
    -------
    (n,) ndarray, N m
        Upper ends of the bounds.
    """
    ff = constants.feedforward
    if not ff:
        raise ValueError("torque bounds need the feedforward constants (the spec gives no torque limits)")
    a, E, S = iv(alpha), iv(e_max), iv(s_max)
    lam3, vd = iv(constants.lambda3.bound), iv(constants.v_d.bound)
    edot = S + a * E
    out = []
    for i in range(len(Kp)):
        t = iv(ff["M_k_row"][i].bound) * (lam3 + a * edot)
        t = t + iv(ff["Vm_k_row"][i].bound) * (vd + edot) * (vd + a * E)
        t = t + iv(ff["G_k"][i].bound) + iv(ff["Fd_k"][i].bound) * (vd + edot)
        if "G_u_goal" in ff:
            t = t + iv(ff["G_u_goal"][i].bound)
        row_p = ival.sqrt(sum((ival.sqr(iv(x)) for x in Kp[i]), iv(0.0)))
        row_v = ival.sqrt(sum((ival.sqr(iv(x)) for x in Kv[i]), iv(0.0)))
        t = t + row_p * E + row_v * S
        out.append(t.sup)
    return np.array(out)


@dataclass(frozen=True)
class TorqueCheck:
    """Per-joint bound on |T_i| over the certified set against the limits.

    limits, bound : per joint, N m; e_max, s_max : the envelope on ||E||, ||S|| the bound holds over (Theorem
    1's; inf when it has none); within : every bound is finite and within its limit; why : when not, which
    joints exceed and by how much, in words (None when within).
    """

    limits: tuple[float, ...]
    bound: tuple[float, ...]
    e_max: float
    s_max: float
    within: bool
    why: str | None


#: arcs the quarter ellipse of the certified set is cut into for the torque bound (`torque_on_level`)
ARCS = 48


def torque_on_level(
    constants: Constants, alpha: float, Kp: np.ndarray, Kv: np.ndarray, e_env: float, s_env: float,
    s_cap: float | None = None, arcs: int = ARCS,
) -> np.ndarray:
    """Per-joint bounds on |T_i| over the set ``(||E|| / e_env)^2 + (||S|| / s_env)^2 <= 1`` (and
    ``||S|| <= s_cap`` when given: a bound on ||S|| proven otherwise).

    Theorem 1's invariant set ``{V* <= c}`` lies in that set (``V* >= lambda_min(Kp) ||E||^2 / 2 +
    m1 ||S||^2 / 2``, with ``e_env``, ``s_env`` its envelopes), which is smaller than the box
    ``||E|| <= e_env``, ``||S|| <= s_env``. The torque bound of `torque_bound` increases in both arguments,
    so over the points ``(r e_env cos phi, r s_env sin phi)``, ``r <= 1``, with phi in ``[phi_k, phi_k+1]``
    it is at most its value at ``(e_env cos phi_k, s_env sin phi_k+1)``; the largest over the arcs bounds
    the whole set (cosines and sines enclosed in interval arithmetic, their upper ends used).
    """
    # the edges enclose k pi / (2 arcs) (math.pi widened by 1e-15): any angles would do, as long as the
    # cosine at an arc's left end and the sine at its right end are bounded above
    edges = ival.Interval(np.arange(arcs + 1) * 1.0, np.arange(arcs + 1) * 1.0) * (ival.Interval(
        math.pi, math.pi) * 0.5 + ival.Interval(-1e-15, 1e-15)) / float(arcs)
    cos_hi = np.minimum(ival.cos(edges).sup, 1.0)
    sin_hi = np.minimum(ival.sin(edges).sup, 1.0)
    best = np.full(len(Kp), -np.inf)
    for k in range(arcs):
        e = (iv(e_env) * iv(max(float(cos_hi[k]), 0.0))).sup
        s = (iv(s_env) * iv(max(float(sin_hi[k + 1]), 0.0))).sup
        if s_cap is not None:
            s = min(s, s_cap)
        best = np.maximum(best, torque_bound(constants, alpha, Kp, Kv, e, s))
    return best


def torque_check(
    constants: Constants, t1: Theorem1, Kp: np.ndarray, Kv: np.ndarray, limits: tuple[float, ...]
) -> TorqueCheck:
    """The torque bound over Theorem 1's invariant set, inside the quarter ellipse its envelopes on ||E|| and
    ||S|| span (`torque_on_level`).

    Parameters
    ----------
    constants : Constants
        With ``feedforward``.
    t1 : Theorem1
        Theorem 1 at the gains (its Lemma's alpha and its envelope).
    Kp, Kv : (n, n) ndarray
        The gains.
    limits : tuple of float, N m
        The per-joint torque limits.
    """
    e = t1.envelope_E if t1.envelope_E is not None else math.inf
    s = t1.envelope_S if t1.envelope_S is not None else math.inf
    m1 = constants.m1.bound
    if math.isfinite(e) and math.isfinite(s) and t1.level is not None and m1 > 0:
        # the ellipse's ||S|| semi-axis is V*'s own, sqrt(2 level / m1); envelope_S may be smaller (W's bound)
        s_axis = max(ival.sqrt(2.0 * iv(t1.level) / iv(m1)).sup, s)
        tb = torque_on_level(constants, t1.lemma.alpha, Kp, Kv, e, s_axis, s_cap=s)
        within = bool(np.all(np.isfinite(tb)) and np.all(tb <= np.array(limits)))
    else:
        tb, within = np.full(len(Kp), math.inf), False
    bound = tuple(float(x) for x in tb)
    why = None
    if not within:
        over = [f"joint {i + 1}: |T| <= {b:.4g} > {lim:g} N m"
                for i, (b, lim) in enumerate(zip(bound, limits, strict=True)) if not b <= lim]
        why = "torque limits not met over the certified set (" + "; ".join(over) + ")"
    return TorqueCheck(tuple(limits), bound, e, s, within, why)
