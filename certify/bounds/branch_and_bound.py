"""Best-first branch and bound for a rigorous upper bound on a supremum over a box.

The caller supplies ``evaluate(lo, hi, tag) -> upper bounds`` valid over each box (interval arithmetic) and
the best value seen by sampling. Boxes whose bound still exceeds ``sampled + tol |sampled|`` are split in
halves along their widest dimension (relative to the starting box, times the dimension's split weight when the
caller gives weights: a joint counts more than a direction coordinate in c_u's search), in batches so that one
evaluation call serves many boxes; a half keeps the smaller of its own bound and its parent's (both hold on
it). It stops when the bound is within tolerance or the work budget (boxes evaluated) is spent, so the result
depends on the inputs alone, never on the machine's speed or load; a wall-clock cap exists only as a safety
net and the result says when it fired (``BBResult.stopped``). The bound returned is valid either way, and the
gap reached is reported.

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

__all__ = ["BBResult", "STOPPED", "below_floor", "diagnose", "maximize_bound"]

STOPPED = ("tolerance", "budget", "time cap", "nothing to split")


@dataclass(frozen=True)
class BBResult:
    """bound : valid upper bound; boxes : boxes evaluated; stopped : why the search ended, one of `STOPPED`
    ("tolerance": within it; "budget": ``max_boxes`` spent; "time cap": the safety cap ``max_seconds`` fired,
    so the bound depends on the machine's speed; "nothing to split": a search over no dimension);
    seconds : wall-clock time (statistics only: never part of a result that must be reproducible);
    diagnosis : for a search that stopped short of the tolerance, `diagnose`'s words ("" otherwise)."""

    bound: float
    boxes: int
    stopped: str
    seconds: float
    diagnosis: str = ""  # when the search stopped short: what holds the bound and whether more boxes help

    @property
    def converged(self) -> bool:
        return self.stopped == "tolerance"


def below_floor(bound: float, sampled: float) -> bool:
    """Whether an upper bound lies below a sampled value beyond rounding: relative (``1e-9 |sampled|``),
    with an absolute term only where sampled is 0 (where no relative slack exists)."""
    slack = 1e-9 * abs(sampled) if sampled != 0 else np.finfo(float).tiny
    return bound < sampled - slack


def diagnose(history: list[tuple[int, float]], bound: float, sampled: float, worst: np.ndarray | None,
             names: list[str]) -> str:
    """Why a search that stopped short holds its bound, and whether more boxes would move it.

    history : (boxes, bound) after each batch; worst : the relative widths (width / starting span) of the
    live box with the largest bound, per dimension (None when no box is left)."""
    if not history:
        return ""
    boxes = history[-1][0]
    at_half = next((b for n, b in history if n >= boxes / 2), history[0][1])
    gap = at_half - sampled
    closed = (at_half - bound) / gap if gap > 0 and np.isfinite(gap) else 0.0
    if worst is None or not len(worst):
        return ""
    k = int(np.argmax(worst))
    where = f"the worst box spans {worst[k]:.2g} of {names[k]}'s range"
    if worst[k] < 1e-9:
        return f"{where}: too small to split further, so more boxes cannot help (a tighter enclosure would)"
    if closed < 0.01:
        return (f"stalled: the last half of its boxes closed {100 * closed:.2g} % of the gap and {where}; "
                "the enclosure's slack on small boxes, not their number, holds the bound, so a larger "
                "--budget would barely move it")
    return (f"still improving: the last half of its boxes closed {100 * closed:.2g} % of the gap and "
            f"{where}; a larger --budget would move it")


def _safe(b) -> np.ndarray:
    """NaN (an undefined enclosure) counts as +inf: never as a small bound."""
    b = np.asarray(b, float)
    return np.where(np.isnan(b), np.inf, b)


GROUP_ROWS = 128  # rows per evaluation of a per-vertex search: a group forks over two workers (jobs.py)


def _columns(live: np.ndarray) -> np.ndarray:
    """Each row's live vertex indices (N, W), W the most any row has, padded by repeating a live one (a
    repeat changes no maximum)."""
    counts = live.sum(axis=1)
    W = int(counts.max())
    order = np.argsort(~live, axis=1, kind="stable")[:, :W]  # live indices first, in order
    pad = np.arange(W)[None, :] >= counts[:, None]
    return np.where(pad, order[:, :1], order)


def maximize_bound(
    evaluate: Callable[..., np.ndarray],
    lo: np.ndarray,
    hi: np.ndarray,
    tags: np.ndarray,
    sampled: float,
    *,
    vertices: int | None = None,
    blocks: int = 1,
    tol: float = 0.01,
    abs_tol: float = 1e-12,
    batch: int = 256,
    max_boxes: int = 200_000,
    max_seconds: float = 3600.0,
    floor: bool = True,
    report: Callable[[int, float, float], None] | None = None,
    report_every: float = 5.0,
    names: list[str] | None = None,
    split_weights: np.ndarray | None = None,
) -> BBResult:
    """Rigorous upper bound of ``sup f`` over the union of the starting boxes ``[lo[i], hi[i]]``.

    Parameters
    ----------
    evaluate : ``(lo (N, d), hi (N, d), tags (N,)) -> (N,)`` upper bounds of f over each box; with
        ``vertices``, ``(lo, hi, tags, columns (N, W)) -> (N, W)``: f is a maximum over a vertex axis of that
        length, and each box is evaluated at the vertices still live on it (``columns``, its own)
    lo, hi : (N0, d) starting boxes; tags : (N0,) integers carried to children (e.g. a cube face)
    sampled : the best value of f seen (a lower bound of the sup)
    vertices : the length of f's vertex axis, or None (no axis). A vertex whose bound on a box is at most
        ``sampled`` is dropped from the box's descendants: the sup is at least ``sampled``, so that vertex
        cannot carry the result there (its bound is kept in the result, which is then what evaluating every
        vertex everywhere gives whenever that exceeds ``sampled``), and a large vertex set costs only where
        its vertices matter
    blocks : the vertex axis is this many equal contiguous blocks and a box's vertices stay in one: each
        starting box enters once per block, with that block's vertices live
    max_boxes : the budget: boxes evaluated, the starting ones included (the last batch is cut to fit it)
    max_seconds : safety cap on wall-clock time (``stopped == "time cap"`` when it fires)
    floor : raise InternalError when the bound comes out below ``sampled`` (tests switch it off)
    report : called as ``report(boxes, bound so far, seconds)`` at most every ``report_every`` seconds while
        the search runs (progress on long searches)
    names : what each box dimension is, for the diagnosis of a search that stops short (`diagnose`)
    split_weights : (d,) how much each dimension's relative width counts when choosing where to split (the
        widest weighted one is halved); all 1 by default
    """
    t0 = time.perf_counter()
    lo, hi = np.atleast_2d(np.asarray(lo, float)), np.atleast_2d(np.asarray(hi, float))
    tags = np.asarray(tags, int)
    V = 1 if vertices is None else int(vertices)

    def ev(lo_, hi_, tags_, live_):
        """Per-vertex bounds (N, V): -inf off the live vertices, NaN (undefined) as +inf."""
        if vertices is None:
            out = _safe(evaluate(lo_, hi_, tags_))[:, None]
        else:
            out = np.full(live_.shape, -np.inf)
            # rows with similar numbers of live vertices together: each group is padded to its own widest
            order = np.argsort(live_.sum(axis=1), kind="stable")
            for rows in np.array_split(order, max(1, len(order) // GROUP_ROWS)):
                cols = _columns(live_[rows])
                got = _safe(evaluate(lo_[rows], hi_[rows], tags_[rows], cols))
                part = np.full((len(rows), V), -np.inf)
                np.put_along_axis(part, cols, got, axis=1)
                out[rows] = part
        return np.where(live_, out, -np.inf)

    target = sampled + tol * abs(sampled) + abs_tol
    span = np.where(hi.max(axis=0) > lo.min(axis=0), hi.max(axis=0) - lo.min(axis=0), 1.0)
    weigh = np.ones(lo.shape[1]) if split_weights is None else np.asarray(split_weights, float)
    live = np.ones((len(lo), V), bool)
    if blocks > 1:
        N0, size = len(lo), V // blocks
        lo, hi, tags = np.tile(lo, (blocks, 1)), np.tile(hi, (blocks, 1)), np.tile(tags, blocks)
        live = np.repeat(np.arange(V)[None, :] // size == np.arange(blocks)[:, None], N0, axis=0)
    per = ev(lo, hi, tags, live)
    bounds = per.max(axis=1)
    boxes = len(lo)
    settled = float(np.max(bounds[bounds <= target], initial=-np.inf))
    keep = bounds > target
    live = per > sampled  # a vertex at most sampled on a box cannot carry the sup there: dropped below it
    settled = max(settled, float(np.max(per[keep][~live[keep]], initial=-np.inf)))
    lo, hi, tags, bounds, live = lo[keep], hi[keep], tags[keep], bounds[keep], live[keep]
    d = lo.shape[1]
    last = t0
    stopped = "tolerance"
    history: list[tuple[int, float]] = []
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
        dim = np.argmax(weigh * (phi - plo) / span, axis=1)
        mid = (plo[np.arange(k), dim] + phi[np.arange(k), dim]) / 2
        alo, ahi = plo.copy(), phi.copy()
        blo, bhi = plo.copy(), phi.copy()
        ahi[np.arange(k), dim] = mid
        blo[np.arange(k), dim] = mid
        clo, chi, ctag = np.vstack([alo, blo]), np.vstack([ahi, bhi]), np.concatenate([ptag, ptag])
        clive = np.vstack([live[pick], live[pick]])
        cper = ev(clo, chi, ctag, clive)
        # a parent's bound holds on each half too: keep the smaller (evaluations need not be monotone in the
        # box, e.g. where a tighter form is applied only to some boxes)
        cb = np.minimum(cper.max(axis=1), np.concatenate([bounds[pick], bounds[pick]]))
        boxes += len(clo)
        settled = max(settled, float(np.max(cb[cb <= target], initial=-np.inf)))
        alive = cb > target
        cnew = cper > sampled
        dropped = clive & ~cnew & alive[:, None]
        settled = max(settled, float(np.max(np.minimum(cper, cb[:, None])[dropped], initial=-np.inf)))
        lo = np.vstack([lo[rest], clo[alive]])
        hi = np.vstack([hi[rest], chi[alive]])
        tags = np.concatenate([tags[rest], ctag[alive]])
        bounds = np.concatenate([bounds[rest], cb[alive]])
        live = np.vstack([live[rest], cnew[alive]])
        history.append((boxes, max(settled, float(np.max(bounds, initial=-np.inf)))))
        now = time.perf_counter()
        if report is not None and now - last >= report_every:
            last = now
            report(boxes, max(settled, float(np.max(bounds, initial=-np.inf))), now - t0)
    bound = max(settled, float(np.max(bounds, initial=-np.inf)))
    why = ""
    if stopped in ("budget", "time cap") and len(bounds):
        w = int(np.argmax(bounds))
        why = diagnose(history, bound, sampled, (hi[w] - lo[w]) / span,
                       names if names is not None else [f"dimension {i + 1}" for i in range(d)])
    if not np.isfinite(bound) and bound != np.inf:
        bound = target  # no box at all: nothing to bound (empty set)
    if floor and below_floor(bound, sampled):
        raise InternalError(
            f"soundness check failed: rigorous bound {bound!r} below the sampled value {sampled!r}"
        )
    return BBResult(bound, boxes, stopped, time.perf_counter() - t0, why)
