"""Gain synthesis: an outer search over alpha around the SDPs of `certify.synthesis.sdp`.

For each alpha the SDP maximises ``t <= s3``; Theorem 1 (its margin ``xi1 = s3 - beta3 - lambda2 m3 - beta1``
(16b) and its ultimate bound on ||E||) is then evaluated in verified arithmetic on the re-checked gains, so
the search compares proven bounds, never solver values. It minimises the ultimate bound on ||E||: at the gain
caps, a larger alpha shrinks it (the damping alpha E'Kp E grows) long after xi1, which only sees min(alpha
lambda_min(Kp), lambda_min(Kv)), has stopped growing. The alpha search is a log-spaced grid over
``alpha_range`` refined by golden-section search around the best grid point (the bound is unimodal-like in
alpha, but the grid keeps a kink or a second peak from fooling the refinement). With torque limits, the
certified set that the torque constraint depends on is itself a function of the gains: a fixed-point iteration
on (||E||, ||S||) bounds runs at each alpha, and only designs whose own envelope meets the limits are kept.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..bounds.constants import Constants
from ..errors import SolverFailure
from ..progress import Event, Progress
from ..spec.types import Limits
from ..theorems import GainSpectrum, Lemma, Theorem1, TorqueCheck, lemma, theorem1, torque_bound, torque_check
from .recheck import Recheck, clean_gains, recheck
from .sdp import GainProblem, Solved

__all__ = ["Design", "AlphaPoint", "evaluate_design", "synthesize", "best_alpha_for_gains"]



@dataclass(frozen=True)
class Design:
    """A controller (alpha, Kp, Kv) with what the theorems prove of it.

    ultimate : Theorem 1 (uniform ultimate boundedness) at these gains, with the Lemma (16) it used;
    torque : the torque bound over Theorem 1's envelope (None without torque limits); recheck : the
    independent re-check of a solver's gains (None for given gains evaluated directly).
    """

    alpha: float
    Kp: np.ndarray
    Kv: np.ndarray
    source: str  # "synthesized" | "given"
    ultimate: Theorem1
    torque: TorqueCheck | None
    recheck: Recheck | None

    @property
    def lemma(self) -> Lemma:
        """The Lemma (16) Theorem 1 was proven from."""
        return self.ultimate.lemma

    @property
    def ok(self) -> bool:
        """Theorem 1 holds, covers the initial error, and the torque stays within its limits."""
        torque_ok = self.torque is None or self.torque.within
        return self.ultimate.holds and self.ultimate.initial_error_covered and torque_ok

    @property
    def reasons(self) -> tuple[str, ...]:
        """Why the design does not certify (empty when `ok`), in words: Theorem 1's, then the torque's."""
        torque = (self.torque.why,) if self.torque is not None and self.torque.why is not None else ()
        return self.ultimate.reasons + torque

    @property
    def certified_torque(self) -> tuple[float, ...] | None:
        """Per-joint bounds on |T_i| over the certified set, when torque limits were given and are met."""
        return self.torque.bound if self.torque is not None and self.torque.within else None


@dataclass(frozen=True)
class AlphaPoint:
    """One alpha of the search: the verified xi1 and ultimate bound on ||E|| (None where no design); status
    "ok" when the design certifies everything (Theorem 1, initial_error covered with room, torque limits
    met), "ok, ..." without the room, else why not (`_status`)."""

    alpha: float
    xi1: float | None
    ultimate_E: float | None
    status: str


def evaluate_design(
    constants: Constants,
    alpha: float,
    Kp: np.ndarray,
    Kv: np.ndarray,
    initial_error: float,
    limits: Limits,
    source: str,
    rc: Recheck | None = None,
    spectrum: GainSpectrum | None = None,
) -> Design:
    """Verified Lemma, Theorem 1 and torque bound for exact gains (`certify.theorems`)."""
    if spectrum is None:
        rc_, spectrum = recheck(Kp, Kv, alpha, limits.kp_max, limits.kv_max, None)
        rc = rc if rc is not None else rc_
    t1 = theorem1(lemma(constants, alpha, spectrum), constants.radius, constants.m1.bound, initial_error)
    torque = torque_check(constants, t1, Kp, Kv, tuple(limits.torque)) if limits.torque is not None else None
    return Design(alpha, Kp, Kv, source, t1, torque, rc)


def _ultimate_E(d: Design) -> float:
    return d.ultimate.ultimate_E if d.ultimate.holds and d.ultimate.ultimate_E is not None else math.inf


#: a design whose invariant level uses at most this share of the largest certified level keeps room around
#: initial_error (its region of attraction is at least 1 / sqrt(ROOM) = 1.05 times initial_error): the
#: search prefers such designs, so that the optimum does not sit where a gain rounded in the last digit
#: no longer covers the initial error
ROOM = 0.9
#: how the alpha search's status begins for a design that certifies without that room (the report's plot
#: reads it back from certificate.json)
NO_ROOM = "ok, but no room around initial_error"


def _roomy(d: Design) -> bool:
    t = d.ultimate
    return t.level is not None and t.level_max is not None and t.level <= ROOM * t.level_max


def _rank(d: Design | None) -> tuple:
    """Designs compare by: certifies everything, then Theorem 1 holds, then room around initial_error, then
    the smaller verified ultimate bound on ||E|| (what a tracking requirement names), then the margin xi1."""
    if d is None:
        return (False, False, False, -math.inf, -math.inf)
    return (d.ok, d.ultimate.holds, d.ok and _roomy(d), -_ultimate_E(d), d.lemma.xi1)


def _score(d: Design | None) -> float:
    """What the alpha search maximises: minus the log of the ultimate bound on ||E|| of designs that certify
    (lowered by 1e6 where they leave no room around initial_error), far above the margin xi1 of any that
    do not (which leads the search towards designs that hold)."""
    if d is None:
        return -math.inf
    if d.ok and math.isfinite(_ultimate_E(d)) and _ultimate_E(d) > 0:
        return -math.log(_ultimate_E(d)) - (0.0 if _roomy(d) else 1e6)
    return d.lemma.xi1 - 1e12


def _status(d: Design | None, status: str) -> str:
    """An alpha's status in the search: "ok" when its design certifies everything with room around
    initial_error, "ok, ..." when it certifies without that room (the search prefers the former), else why
    it does not certify."""
    if d is None or status != "ok":
        return status
    if d.ok:
        return "ok" if _roomy(d) else f"{NO_ROOM} (level > {ROOM:g} level_max)"
    return "does not certify: " + ("; ".join(d.reasons) or "Theorem 1 does not cover the initial error")


def _finish(
    sol: Solved, constants: Constants, alpha: float, limits: Limits, initial_error: float
) -> Design | None:
    """Clean, re-check and evaluate one solver answer."""
    try:
        Kp = clean_gains(sol.Kp, limits.kp_max)
        Kv = clean_gains(sol.Kv, limits.kv_max)
    except (ArithmeticError, ValueError, np.linalg.LinAlgError):
        return None
    rc, sp = recheck(Kp, Kv, alpha, limits.kp_max, limits.kv_max, sol.t)
    if not rc.passed:
        return None
    return evaluate_design(constants, alpha, Kp, Kv, initial_error, limits, "synthesized", rc, sp)


def _at_alpha(
    problem: GainProblem, constants: Constants, alpha: float, limits: Limits, initial_error: float
) -> tuple[Design | None, str]:
    """The best verified design at one alpha, and a status ("ok", "infeasible", "undecided ...")."""
    if not problem.has_torque:
        first, candidates = problem.solve(alpha)
        if first.status != "ok":
            return None, first.detail or first.status
        designs = [_finish(c, constants, alpha, limits, initial_error) for c in candidates or [first]]
        best = max(designs, key=_rank)
        return best, "ok" if best is not None else "re-check failed"
    # torque limits: fixed point on the envelope (e, s) the torque constraint is posed on
    zero = np.zeros((problem.n, problem.n))
    e = s = None
    best: Design | None = None
    status = "infeasible"
    for _ in range(8):
        if e is None:  # start from the envelope of the design without torque limits
            free = GainProblem(problem.n, limits.kp_max, limits.kv_max, None, problem.scalar)
            first, cands = free.solve(alpha)
            if first.status != "ok":
                return None, first.detail or first.status
            d0 = _finish((cands or [first])[-1], constants, alpha, limits, initial_error)
            if d0 is None or d0.ultimate.envelope_E is None or not d0.ultimate.holds:
                return d0, "no certified design without torque limits"
            if d0.ok:
                return d0, "ok"
            # kept as the fallback: where no gains meet the torque limits, the design that proves Theorem 1
            # (and says by how much the torque exceeds) is more use than one that proves nothing
            best = d0
            e, s = d0.ultimate.envelope_E, d0.ultimate.envelope_S
        budget = np.array(limits.torque) - torque_bound(constants, alpha, zero, zero, e, s)
        first, cands = problem.solve(alpha, e=e, s=s, budget=budget)
        if first.status != "ok":
            status = first.detail or first.status
            e, s = e * 0.7, s * 0.7  # the guess was too pessimistic; the envelope shrinks with the gains
            continue
        for c in cands or [first]:
            d = _finish(c, constants, alpha, limits, initial_error)
            if _rank(d) > _rank(best):
                best = d
        if best is not None and best.ok:
            return best, "ok"
        pick = best if best is not None and best.ultimate.envelope_E is not None else None
        if pick is None:
            break
        e, s = pick.ultimate.envelope_E * 1.02, pick.ultimate.envelope_S * 1.02
        status = "torque limits not met at the envelope of the gains"
    return best, status


def _alpha_grid(lo: float, hi: float, count: int) -> np.ndarray:
    if lo == hi:
        return np.array([lo])
    return np.geomspace(lo, hi, count)


def _golden(f: Callable[[float], float], a: float, b: float, iters: int = 18) -> None:
    """Golden-section search on log(alpha) in [a, b]; f records its own evaluations."""
    g = (math.sqrt(5) - 1) / 2
    la, lb = math.log(a), math.log(b)
    x1, x2 = lb - g * (lb - la), la + g * (lb - la)
    f1, f2 = f(math.exp(x1)), f(math.exp(x2))
    for _ in range(iters):
        if f1 >= f2:
            lb, x2, f2 = x2, x1, f1
            x1 = lb - g * (lb - la)
            f1 = f(math.exp(x1))
        else:
            la, x1, f1 = x1, x2, f2
            x2 = la + g * (lb - la)
            f2 = f(math.exp(x2))


def synthesize(
    constants: Constants,
    n: int,
    limits: Limits,
    alpha_range: tuple[float, float],
    initial_error: float,
    *,
    alpha: float | None = None,
    scalar: bool = False,
    alpha_below: float | None = None,
    grid: int = 33,
    progress: Progress | None = None,
) -> tuple[Design | None, tuple[AlphaPoint, ...]]:
    """Minimise the verified ultimate bound on ||E|| over alpha and the gains (docs/math.md, gain synthesis).

    Parameters
    ----------
    alpha : fixed alpha (the spec's), else searched over ``alpha_range``
    scalar : scalar gains (the restriction of [6])
    alpha_below : an exclusive upper limit on alpha ([6] needs alpha < 1)

    Returns the best design (None when no alpha gives one) and every alpha tried. Raises `SolverFailure`
    when the solver left every alpha undecided.
    """
    say = progress or (lambda _m: None)
    problem = GainProblem(n, limits.kp_max, limits.kv_max, limits.torque, scalar)
    lo, hi = (alpha, alpha) if alpha is not None else alpha_range
    if alpha_below is not None:
        hi = min(hi, alpha_below * (1 - 1e-6))
        if lo >= hi:
            return None, ()
    points: dict[float, AlphaPoint] = {}
    designs: dict[float, Design] = {}

    def score(a: float) -> float:
        if a in points:
            return _score(designs.get(a))
        d, status = _at_alpha(problem, constants, a, limits, initial_error)
        points[a] = AlphaPoint(a, d.lemma.xi1 if d else None, d.ultimate.ultimate_E if d else None,
                               _status(d, status))
        if d is not None:
            designs[a] = d
        return _score(d)

    grid_alphas = _alpha_grid(lo, hi, grid)
    for i, a in enumerate(grid_alphas):
        score(float(a))
        if i % 8 == 0:
            say(Event("synthesis", "values of alpha on the grid", i + 1, len(grid_alphas)))
    if len(grid_alphas) > 1:
        k = int(np.argmax([score(float(a)) for a in grid_alphas]))
        if score(float(grid_alphas[k])) > -math.inf:
            last = len(grid_alphas) - 1
            _golden(score, float(grid_alphas[max(k - 1, 0)]), float(grid_alphas[min(k + 1, last)]))
            say(Event("synthesis", f"refined around the best of the grid: {len(points)} values of alpha "
                                   "tried in all"))
    if not designs:
        if all(p.status.startswith("undecided") for p in points.values()):
            raise SolverFailure(
                "the SDP solver left every alpha undecided: "
                + "; ".join(sorted({p.status for p in points.values()}))
            )
        return None, tuple(points[a] for a in sorted(points))
    best = max(designs.values(), key=_rank)
    return best, tuple(points[a] for a in sorted(points))


def best_alpha_for_gains(
    constants: Constants,
    Kp: np.ndarray,
    Kv: np.ndarray,
    limits: Limits,
    alpha_range: tuple[float, float],
    initial_error: float,
    grid: int = 33,
) -> tuple[Design, tuple[AlphaPoint, ...]]:
    """Given gains without alpha: the alpha in ``alpha_range`` with the best verified design."""
    _, sp = recheck(Kp, Kv, 1.0, None, None, None)
    points = {}

    def score(a: float) -> float:
        if a not in points:
            d = evaluate_design(constants, a, Kp, Kv, initial_error, limits, "given", None, sp)
            points[a] = d
        return _score(points[a])

    alphas = _alpha_grid(*alpha_range, grid)
    vals = [score(float(a)) for a in alphas]
    k = int(np.argmax(vals))
    if len(alphas) > 1:
        _golden(score, float(alphas[max(k - 1, 0)]), float(alphas[min(k + 1, len(alphas) - 1)]))
    best = max(points.values(), key=_rank)
    pts = tuple(
        AlphaPoint(a, d.lemma.xi1, d.ultimate.ultimate_E, _status(d, "ok")) for a, d in sorted(points.items())
    )
    return best, pts
