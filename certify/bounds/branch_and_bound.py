"""Best-first branch and bound for a rigorous upper bound on a supremum over a box.

The caller supplies ``evaluate(lo, hi, tag) -> upper bounds`` valid over each box (interval arithmetic) and
the best value seen by sampling. Boxes whose bound still exceeds ``sampled + tol |sampled|`` are split in
halves along their widest dimension (relative to the starting box), in batches so that one evaluation call
serves many boxes; a half keeps the smaller of its own bound and its parent's (both hold on it). It stops when
the bound is within tolerance or the work budget (boxes evaluated) is spent, so the result depends on the
inputs alone, never on the machine's speed or load; a wall-clock cap exists only as a safety net and the
result says when it fired (``BBResult.stopped``). The bound returned is valid either way, and the gap reached
is reported.

A bound below the sampled value is a soundness bug and raises (the "sampled floor", `below_floor`). It is a
tripwire, not part of any proof: the enclosures must be sound without it, and the tests check them with it
switched off (``floor=False``).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..errors import InternalError

__all__ = ["BBResult", "STOPPED", "below_floor", "maximize_bound"]

STOPPED = ("tolerance", "budget", "time cap", "nothing to split")


@dataclass(frozen=True)
class BBResult:
    """bound : valid upper bound; boxes : boxes evaluated; stopped : why the search ended, one of `STOPPED`
    ("tolerance": within it; "budget": ``max_boxes`` spent; "time cap": the safety cap ``max_seconds`` fired,
    so the bound depends on the machine's speed; "nothing to split": a search over no dimension);
    seconds : wall-clock time (statistics only: never part of a result that must be reproducible)."""

    bound: float
    boxes: int
    stopped: str
    seconds: float

    @property
    def converged(self) -> bool:
        return self.stopped == "tolerance"


def below_floor(bound: float, sampled: float) -> bool:
    """Whether an upper bound lies below a sampled value beyond rounding: relative (``1e-9 |sampled|``),
    with an absolute term only where sampled is 0 (where no relative slack exists)."""
    slack = 1e-9 * abs(sampled) if sampled != 0 else np.finfo(float).tiny
    return bound < sampled - slack


def _safe(b) -> np.ndarray:
    """NaN (an undefined enclosure) counts as +inf: never as a small bound."""
    b = np.asarray(b, float)
    return np.where(np.isnan(b), np.inf, b)


def maximize_bound(
    evaluate: Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray],
    lo: np.ndarray,
    hi: np.ndarray,
    tags: np.ndarray,
    sampled: float,
    *,
    tol: float = 0.01,
    abs_tol: float = 1e-12,
    batch: int = 256,
    max_boxes: int = 200_000,
    max_seconds: float = 3600.0,
    floor: bool = True,
    report: Callable[[int, float, float], None] | None = None,
    report_every: float = 5.0,
) -> BBResult:
    """Rigorous upper bound of ``sup f`` over the union of the starting boxes ``[lo[i], hi[i]]``.

    Parameters
    ----------
    evaluate : ``(lo (N, d), hi (N, d), tags (N,)) -> (N,)`` upper bounds of f over each box
    lo, hi : (N0, d) starting boxes; tags : (N0,) integers carried to children (e.g. a cube face)
    sampled : the best value of f seen (a lower bound of the sup)
    max_boxes : the budget: boxes evaluated, the starting ones included (the last batch is cut to fit it)
    max_seconds : safety cap on wall-clock time (``stopped == "time cap"`` when it fires)
    floor : raise InternalError when the bound comes out below ``sampled`` (tests switch it off)
    report : called as ``report(boxes, bound so far, seconds)`` at most every ``report_every`` seconds while
        the search runs (progress on long searches)
    """
    t0 = time.perf_counter()
    lo, hi = np.atleast_2d(np.asarray(lo, float)), np.atleast_2d(np.asarray(hi, float))
    tags = np.asarray(tags, int)
    target = sampled + tol * abs(sampled) + abs_tol
    span = np.where(hi.max(axis=0) > lo.min(axis=0), hi.max(axis=0) - lo.min(axis=0), 1.0)
    bounds = _safe(evaluate(lo, hi, tags))
    boxes = len(lo)
    settled = float(np.max(bounds[bounds <= target], initial=-np.inf))
    keep = bounds > target
    lo, hi, tags, bounds = lo[keep], hi[keep], tags[keep], bounds[keep]
    d = lo.shape[1]
    last = t0
    stopped = "tolerance"
    while len(bounds):
        if d == 0:
            stopped = "nothing to split"
            break
        if boxes + 2 > max_boxes:
            stopped = "budget"
            break
        if time.perf_counter() - t0 >= max_seconds:
            stopped = "time cap"
            break
        k = min(batch, len(bounds), (max_boxes - boxes) // 2)
        pick = np.argpartition(-bounds, k - 1)[:k] if k < len(bounds) else np.arange(len(bounds))
        rest = np.ones(len(bounds), bool)
        rest[pick] = False
        plo, phi, ptag = lo[pick], hi[pick], tags[pick]
        dim = np.argmax((phi - plo) / span, axis=1)
        mid = (plo[np.arange(k), dim] + phi[np.arange(k), dim]) / 2
        alo, ahi = plo.copy(), phi.copy()
        blo, bhi = plo.copy(), phi.copy()
        ahi[np.arange(k), dim] = mid
        blo[np.arange(k), dim] = mid
        clo, chi, ctag = np.vstack([alo, blo]), np.vstack([ahi, bhi]), np.concatenate([ptag, ptag])
        # a parent's bound holds on each half too: keep the smaller (evaluations need not be monotone in the
        # box, e.g. where a tighter form is applied only to some boxes)
        cb = np.minimum(_safe(evaluate(clo, chi, ctag)), np.concatenate([bounds[pick], bounds[pick]]))
        boxes += len(clo)
        settled = max(settled, float(np.max(cb[cb <= target], initial=-np.inf)))
        live = cb > target
        lo = np.vstack([lo[rest], clo[live]])
        hi = np.vstack([hi[rest], chi[live]])
        tags = np.concatenate([tags[rest], ctag[live]])
        bounds = np.concatenate([bounds[rest], cb[live]])
        now = time.perf_counter()
        if report is not None and now - last >= report_every:
            last = now
            report(boxes, max(settled, float(np.max(bounds, initial=-np.inf))), now - t0)
    bound = max(settled, float(np.max(bounds, initial=-np.inf)))
    if not np.isfinite(bound) and bound != np.inf:
        bound = target  # no box at all: nothing to bound (empty set)
    if floor and below_floor(bound, sampled):
        raise InternalError(
            f"soundness check failed: rigorous bound {bound!r} below the sampled value {sampled!r}"
        )
    return BBResult(bound, boxes, stopped, time.perf_counter() - t0)
