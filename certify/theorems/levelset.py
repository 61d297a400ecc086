"""The ultimate level of V* from the (||E||, ||S||) plane, in verified arithmetic (docs/math.md, "The ultimate
level in the plane").

(16b) bounds V*dot by one number, ``||y||``, and so treats ``||E||`` and ``||S||`` alike. Kept apart, the same
steps give a bound ``V*dot <= P(e, s)`` in ``e = ||E||``, ``s = ||S||`` (`vdot_plane`): the damping
``alpha E'Kp E`` and ``S'Kv S`` term by term, and every model error multiplied by ``s``, which is how it
enters V*dot. The ultimate set is then the smallest sublevel set of V* that contains every state where
``P >= 0``: its level is ``c* = sup {V*_U(e, s) : P(e, s) >= 0, e^2 + s^2 <= r1^2}`` with
``V*_U = m2 s^2 / 2 + lambda_max(Kp) e^2 / 2 >= V*``. `ultimate_level` encloses c* from above by a branch
and bound over the square ``[0, r1]^2`` that splits its cells in rounds, on cells where both functions are
bounded by their values at corners (every coefficient is non-negative, so ``s h(e, s)`` and ``V*_U`` increase
in e and s; h is `_model_error`).
"""

from __future__ import annotations

from dataclasses import dataclass

import ival
import numpy as np

from ..bounds.constants import Constants
from ._verified import iv

__all__ = ["PlaneBound", "plane_bound", "vdot_plane", "w_bound", "UltimateLevel", "ultimate_level",
           "s_envelope", "CELL_BUDGET", "ShiftedPlane", "shifted_plane", "vdot_shifted", "shifted_level"]

#: cells the branch and bound may evaluate (a budget of work, never of time, so the verdict does not depend
#: on the machine); a budget that runs out leaves a valid but looser level
CELL_BUDGET = 200_000
#: the shifted function's search starts from a grid of this many cells a side (its region where P_b >= 0 is
#: small beside the box of the envelopes: the grid saves the first rounds of splitting)
SHIFTED_START = 8
#: the search stops when the best cell's V*_U is known to this relative width
REL_TOL = 1e-4


@dataclass(frozen=True)
class PlaneBound:
    """The coefficients of ``P(e, s)`` and ``V*_U(e, s)`` (upper ends; kp, kv the lower ends of the smallest
    eigenvalues of Kp and Kv, kp_top the upper end of Kp's largest).

    ``P(e, s) = -alpha kp e^2 - kv s^2 + s (m3 lambda3 + alpha m3 s + alpha^2 m3 e + c'_u w^2 + f_d w + g0
    + c_u w s)``, ``w = v_d + s + alpha e``, ``g0 = g_u + f_s + t_d``; ``V*_U = m2 s^2 / 2 + kp_top e^2 / 2``.
    """

    alpha: float
    kp: float
    kv: float
    kp_top: float
    m2: float
    m3: float
    lambda3: float
    v_d: float
    c_u: float
    c_u_prime: float
    f_d: float
    g0: float


def plane_bound(
    constants: Constants, alpha: float, kp_min: float, kv_min: float, kp_max: float
) -> PlaneBound:
    """The plane bound's coefficients from the constants' ``bound`` values and the gains' enclosed spectrum
    (``kp_min``, ``kv_min``: lower ends; ``kp_max``: the upper end)."""
    c = {k: b.bound for k, b in constants.named().items()}
    g0 = (iv(c["g_u"]) + iv(c["f_s"]) + iv(c["t_d"])).sup
    return PlaneBound(alpha, kp_min, kv_min, kp_max, c["m2"], c["m3"], c["lambda3"], c["v_d"], c["c_u"],
                      c["c_u_prime"], c["f_d"], g0)


def _model_error(p: PlaneBound, e, s, b=None):
    """h(e, s) = ``m3 lambda3 + alpha m3 s + alpha^2 m3 e + c'_u w^2 + f_d w + g0 + c_u w s``: what multiplies
    s in P. With a shift ``b`` (`ShiftedPlane`), s stands for ``||Edot + b E||`` and alpha^2 m3 e, ``w`` for
    ``alpha b m3 e``, ``v_d + s + b e``.
    Works on floats, numpy arrays and intervals alike (the coefficients are converted by the caller)."""
    a, m3 = p.alpha, p.m3
    b = a if b is None else b
    w = p.v_d + s + b * e
    return (m3 * p.lambda3 + a * m3 * s + a * b * m3 * e + p.c_u_prime * w * w + p.f_d * w + p.g0
            + p.c_u * w * s)


def vdot_plane(p: PlaneBound, e, s):
    """``P(e, s)`` in floating point (for tests and plots; the proof uses `ultimate_level`'s intervals)."""
    return -p.alpha * p.kp * e * e - p.kv * s * s + s * _model_error(p, e, s)


def w_bound(p: PlaneBound, e, s):
    """``-kv s^2 + s (kp_top e + h(e, s))``, the bound on ``d/dt (S' M S / 2)`` at ``||E|| = e``,
    ``||S|| = s`` that `s_envelope` uses (floating point, for tests)."""
    return -p.kv * s * s + s * (p.kp_top * e + _model_error(p, e, s))


def _interval_coefficients(p: PlaneBound) -> PlaneBound:
    return PlaneBound(*(iv(getattr(p, f)) for f in PlaneBound.__dataclass_fields__))  # type: ignore[arg-type]


@dataclass(frozen=True)
class UltimateLevel:
    """The enclosure of c* from above: ``level`` (J), and how it was found (cells evaluated, whether the
    search met its tolerance before its budget; either way ``level`` is a valid upper bound)."""

    level: float
    cells: int
    converged: bool


def _arr(x: np.ndarray) -> ival.Interval:
    return ival.Interval(x, x)


def _search(keep, vu, p_float, e_max: float, s_max: float, budget: int, start: int = 1) -> UltimateLevel:
    """``max(low, the largest V*_U bound of the cells kept)`` over ``[0, e_max] x [0, s_max]``: the search of
    `ultimate_level` and `shifted_level` (``keep``: cells where P may be >= 0, in intervals; ``vu``: the
    upper function in intervals; ``p_float``: P in floating point at the cells' lower corners, to prune),
    from a grid of ``start x start`` cells."""
    g = np.arange(start + 1) / start  # grid lines as shares of each side (the last one exactly 1)
    ge, gs = np.meshgrid(g * float(e_max), g * float(s_max), indexing="ij")
    ge[-1, :], gs[:, -1] = float(e_max), float(s_max)
    e0, e1 = ge[:-1, :-1].ravel(), ge[1:, 1:].ravel()
    s0, s1 = gs[:-1, :-1].ravel(), gs[1:, 1:].ravel()
    cells, low = len(e0), 0.0
    floor = 1e-12 * float(np.max(vu(e1, s1).sup))  # the cell at the origin (P = 0) never narrows relatively
    while True:
        ok = keep(e0, e1, s0, s1)
        e0, e1, s0, s1 = e0[ok], e1[ok], s0[ok], s1[ok]
        if not len(e0):
            return UltimateLevel(low, cells, True)
        hi = vu(e1, s1).sup
        lo = vu(e0, s0).inf
        top = float(np.max(hi))
        # a lower corner where P >= 0 (in floating point: used to prune, never to bound) shows a value of V*_U
        # near which the answer lies; cells wholly below it cannot raise the answer, max(low, top)
        full = p_float(e0, s0) >= 0.0
        if np.any(full):
            low = max(low, float(np.max(lo[full])))
        live = hi >= low
        e0, e1, s0, s1, hi, lo = e0[live], e1[live], s0[live], s1[live], hi[live], lo[live]
        best = max(low, top)
        split = hi - lo > REL_TOL * best
        if best <= floor or not np.any(split):
            return UltimateLevel(best, cells, True)
        if cells + 4 * int(np.sum(split)) > budget:
            return UltimateLevel(best, cells, False)
        a0, a1, b0, b1 = e0[split], e1[split], s0[split], s1[split]
        am, bm = 0.5 * (a0 + a1), 0.5 * (b0 + b1)
        e0 = np.concatenate([e0[~split], a0, am, a0, am])
        e1 = np.concatenate([e1[~split], am, a1, am, a1])
        s0 = np.concatenate([s0[~split], b0, b0, bm, bm])
        s1 = np.concatenate([s1[~split], bm, bm, b1, b1])
        cells += 4 * len(a0)


def ultimate_level(p: PlaneBound, r1: float, budget: int = CELL_BUDGET) -> UltimateLevel:
    """An upper bound on ``sup {V*_U(e, s) : P(e, s) >= 0, e, s >= 0, e^2 + s^2 <= r1^2}``.

    A cell ``[e0, e1] x [s0, s1]`` is dropped when ``P <= -alpha kp e0^2 - kv s0^2 + s1 h(e1, s1) < 0`` or
    when it lies outside the disc (``e0^2 + s0^2 > r1^2``); every other cell keeps ``V*_U(e1, s1)`` as its
    bound. In rounds, every kept cell whose bound could still be the largest is split into four (a cell whose
    bound is below ``low``, a value of V*_U the answer is never less than, cannot change the answer), until
    the largest bound is known to ``REL_TOL`` or the budget is spent. The answer, ``max(low, the largest
    bound of the cells kept)``, covers every point where P may be non-negative.
    """
    q = _interval_coefficients(p)
    R2 = (iv(r1) * iv(r1)).sup

    def keep(e0, e1, s0, s1) -> np.ndarray:
        E0, E1, S0, S1 = _arr(e0), _arr(e1), _arr(s0), _arr(s1)
        in_disc = (ival.sqr(E0) + ival.sqr(S0)).inf <= R2
        up = (-q.alpha * q.kp * ival.sqr(E0) - q.kv * ival.sqr(S0) + S1 * _model_error(q, E1, S1)).sup
        return in_disc & ~(up < 0.0)  # a NaN keeps the cell

    def vu(e, s) -> ival.Interval:
        return 0.5 * q.m2 * ival.sqr(_arr(s)) + 0.5 * q.kp_top * ival.sqr(_arr(e))

    return _search(keep, vu, lambda e, s: vdot_plane(p, e, s), r1, r1, budget)


@dataclass(frozen=True)
class ShiftedPlane:
    """The bound on the derivative of the shifted function ``V_b = Z'M Z / 2 + E'K E / 2``,
    ``Z = Edot + b E``, ``K = Kp + (alpha - b) Kv``, ``0 < b < alpha`` (docs/math.md, "A shifted function"):

    ``V_b dot <= P_b(e, z) = -b k e^2 - (kv + (alpha - b) m1) z^2 + (alpha - b) (b m2 + c_k w) z e
    + z h_b(e, z)``, ``w = v_d + z + b e``, h_b the model error of `PlaneBound` with the shift
    (`_model_error`);
    ``V_b <= V_bU = m2 z^2 / 2 + k_top e^2 / 2``. ``k``, ``k_top``: lower and upper ends of K's extreme
    eigenvalues, ``kp + (alpha - b) kv`` and ``kp_top + (alpha - b) kv_top`` (Weyl).
    """

    plane: PlaneBound
    b: float
    c_k: float
    m1: float
    k: float
    k_top: float


def shifted_plane(p: PlaneBound, b: float, c_k: float, m1: float, kv_top: float) -> ShiftedPlane:
    """`ShiftedPlane` at the shift ``b`` (``kv_top``: the upper end of lambda_max(Kv))."""
    d = iv(p.alpha) - iv(b)
    k = (iv(p.kp) + d * iv(p.kv)).inf
    k_top = (iv(p.kp_top) + d * iv(kv_top)).sup
    return ShiftedPlane(p, float(b), float(c_k), float(m1), k, k_top)


def vdot_shifted(sp: ShiftedPlane, e, z):
    """``P_b(e, z)`` in floating point (for tests and pruning; the proof uses `shifted_level`'s intervals)."""
    p, b = sp.plane, sp.b
    d = p.alpha - b
    w = p.v_d + z + b * e
    return (-b * sp.k * e * e - (p.kv + d * sp.m1) * z * z + d * (b * p.m2 + sp.c_k * w) * z * e
            + z * _model_error(p, e, z, b))


def shifted_level(sp: ShiftedPlane, e_max: float, z_max: float, budget: int = CELL_BUDGET) -> UltimateLevel:
    """An upper bound on ``sup {V_bU(e, z) : P_b(e, z) >= 0, 0 <= e <= e_max, 0 <= z <= z_max}``, by the
    search of `ultimate_level` over that box (every coefficient of P_b's positive part is non-negative, so on
    a cell ``P_b <= -b k e0^2 - (kv + (alpha - b) m1) z0^2 + (alpha - b) (b m2 + c_k w1) z1 e1 + z1
    h_b(e1, z1)``, ``w1 = v_d + z1 + b e1``)."""
    p = sp.plane
    q = _interval_coefficients(p)
    B, Ck, M1, K, Kt = iv(sp.b), iv(sp.c_k), iv(sp.m1), iv(sp.k), iv(sp.k_top)
    D = q.alpha - B
    # the scalar coefficients once (each an interval): P_b's cell bound is then a few array operations
    c_e, c_z, c_ze, c_zew = B * K, q.kv + D * M1, D * B * q.m2, D * Ck
    h0 = q.m3 * q.lambda3 + q.g0
    h_z, h_e = q.alpha * q.m3, q.alpha * B * q.m3

    def keep(e0, e1, z0, z1) -> np.ndarray:
        E0, E1, Z0, Z1 = _arr(e0), _arr(e1), _arr(z0), _arr(z1)
        W1 = q.v_d + Z1 + B * E1
        h = h0 + h_z * Z1 + h_e * E1 + W1 * (q.c_u_prime * W1 + q.f_d + q.c_u * Z1)  # h_b(e1, z1)
        up = (Z1 * (E1 * (c_ze + c_zew * W1) + h) - c_e * ival.sqr(E0) - c_z * ival.sqr(Z0)).sup
        return ~(up < 0.0)  # a NaN keeps the cell

    def vu(e, z) -> ival.Interval:
        return 0.5 * q.m2 * ival.sqr(_arr(z)) + 0.5 * Kt * ival.sqr(_arr(e))

    return _search(keep, vu, lambda e, z: vdot_shifted(sp, e, z), e_max, z_max, budget, start=SHIFTED_START)


def s_envelope(p: PlaneBound, m1: float, e_env: float, s_env: float, s0: float) -> float | None:
    """A bound on ||S(t)|| for all t from ``W = S' M S / 2`` alone, or None where it proves nothing better.

    Along the closed loop ``Wdot = -S'Kv S - S'Kp E + S'(M_u (qdd_d + alpha Edot) + N_u + Vm_u S)``, so
    with ``||E|| <= e_env`` (Theorem 1's envelope, for all t) ``Wdot <= s phi(s)``, ``phi(s) = -kv s +
    kp_top e_env + h(e_env, s)``, h the model error of `vdot_plane`: a convex quadratic in s. Take
    ``s_lo >= max(s0, the small root of phi)`` and ``w = m2 s_lo^2 / 2 >= W(0)`` (``||S(0)|| <= s0``). On the
    boundary ``W = w`` of the certified set, ``sqrt(2 w / m2) <= s <= min(sqrt(2 w / m1), s_env)``; if phi is
    negative at both ends of that interval it is negative on all of it (convex), W decreases there, and
    ``W <= w`` for all t: ``||S|| <= sqrt(2 w / m1) = s_lo sqrt(m2 / m1)``.
    """
    if not (m1 > 0 and p.kv > 0):
        return None
    q = _interval_coefficients(p)
    E = iv(e_env)

    def phi_hi(s: float) -> float:
        S = iv(s)
        return (-q.kv * S + q.kp_top * E + _model_error(q, E, S)).sup

    # the small root of phi in floating point (only a guess: every step below is checked in intervals)
    grid = np.linspace(0.0, float(s_env), 257)
    neg = [k for k, x in enumerate(grid) if phi_hi(float(x)) < 0.0]
    if not neg or neg[0] == 0:
        return None
    lo, hi = float(grid[neg[0] - 1]), float(grid[neg[0]])
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if phi_hi(mid) < 0.0:
            hi = mid
        else:
            lo = mid
    s_lo = max(float(s0), hi)
    ratio = ival.sqrt(iv(p.m2) / iv(m1))
    for _ in range(20):
        cap = min((iv(s_lo) * ratio).sup, float(s_env))
        if phi_hi(s_lo) < 0.0 and phi_hi(cap) < 0.0 and s_lo <= cap:
            out = (iv(s_lo) * ratio).sup
            return out if out < s_env else None
        s_lo *= 1.01
    return None
