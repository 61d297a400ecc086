"""The branch-and-bound searches of the rigorous constants: their budget, their jobs, the forked workers
that evaluate a job's batches, and how a finished search becomes a `Bound` (MATH.md section 2).

A job is one constant's search, ``sup sign * evaluate`` over starting boxes
(`certify.bounds.branch_and_bound`); the budget is work (boxes evaluated), never seconds, so a certificate
depends on the spec and the settings only. `Searches` runs the jobs of one `rigorous_constants` call and
keeps their statistics.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import ClassVar

import numpy as np

from ..cluster import Chunks
from ..errors import InternalError
from ..progress import Event, Progress
from ..workers import Forked
from .branch_and_bound import BBResult, below_floor, maximize_bound
from .constants import Bound

__all__ = ["BBSettings", "STOPPED_NOTE", "Job", "ForkedEvaluate", "Searches", "at_a_point", "count_boxes"]


@dataclass(frozen=True)
class BBSettings:
    """How each constant's branch and bound runs.

    tol : the relative gap ``bound / sampled - 1`` at which a search stops.
    max_boxes : THE budget, in boxes evaluated per constant: the search and so the certificate depend on the
        spec and these settings only, never on the machine's speed or load (the CLI's ``--budget``).
        Measured at tol 0.01 (benchmarks/constants_table.py), the shipped problems of up to three links need
        at most 5,617 boxes (planar3-coulomb's c_u; every other constant at most 655), and a three-link arm
        with centre-of-mass and length ranges 7,664 (benchmarks/arms/three-com-length.yaml): the default is
        ten times that, for arms whose search is harder. A box costs what its arm makes it cost (two worker
        processes): about 1-2 ms for a 3-link c_u box, so a 3-link search that does not converge stops within
        a few minutes; a 4-link c_u box costs about 7 ms, hence the smaller default there
        (`MANY_LINKS_BOXES`).
    max_seconds : a safety cap on wall-clock time per constant, above what the default budget takes on arms of
        up to 4 links; when it fires the constant's method says so (its bound then depends on the machine).
    batch : boxes split per step; workers : processes evaluating each batch (results do not depend on it).
    scheduler : the address of a Dask scheduler whose workers evaluate each batch in place of the forked
        workers (`certify.cluster`; the CLI's ``--scheduler``); the same results, on more machines.
    floor : the sampled-floor tripwire (an InternalError when a bound comes out below its sampled value);
        tests switch it off to check that the enclosures are sound without it.
    """

    tol: float = 0.01
    max_boxes: int = 80_000
    max_seconds: float = 3600.0
    batch: int = 256
    workers: int = 2
    floor: bool = True
    scheduler: str | None = None

    # Arms of 4+ links: a c_u box costs several times a 3-link one, so the default budget is a quarter:
    # planar4-coulomb's m1 meets its tolerance after 13,783 boxes (half the joint box: the arm is its own
    # mirror image) and its c_u spends the 20,000 (7-10 ms a box on 2 cores), as does c'_u when c_u's bound
    # misses c'_u's tolerance: about 4.5 minutes of enclosure in all on the slower of the days measured
    MANY_LINKS: ClassVar[int] = 4
    MANY_LINKS_BOXES: ClassVar[int] = 20_000

    @classmethod
    def default_for(cls, n_links: int, **settings) -> BBSettings:
        """The default budget for an arm of ``n_links`` links (the CLI's ``--budget`` when not given)."""
        boxes = cls.MANY_LINKS_BOXES if n_links >= cls.MANY_LINKS else cls.max_boxes
        return cls(max_boxes=boxes, **settings)


# what a constant's method says about why its search stopped (no wall-clock figure: it is a certificate field)
STOPPED_NOTE = {
    "tolerance": "",
    "budget": " (budget spent before the tolerance)",
    "nothing to split": " (nothing to split: the tolerance is out of reach)",
    "time cap": " (safety time cap fired: this bound depends on the machine's speed)",
}


@dataclass(frozen=True)
class Job:
    """One constant's branch and bound: ``sup sign * evaluate`` over the starting boxes."""

    name: str
    evaluate: Callable
    lo: np.ndarray
    hi: np.ndarray
    tags: object
    sampled: Bound
    sign: float
    settings: BBSettings
    progress: Progress | None = None
    names: tuple[str, ...] | None = None  # what each box dimension is (a stalled search's diagnosis)

    def __call__(self, cap: float = np.inf) -> BBResult:
        """The search; ``cap`` is an upper bound already proven by other means (c'_u <= c_u), kept if
        smaller, and no search runs when it already meets the tolerance. Batches are evaluated in
        ``settings.workers`` forked processes."""
        st = self.settings
        s0 = self.sampled.sampled
        s = self.sign * s0
        if st.floor and below_floor(cap, s):
            raise InternalError(
                f"soundness check failed: {self.name}'s cap {cap!r} below the sampled value {s!r}"
            )
        if cap <= s + st.tol * abs(s) + 1e-12:
            return BBResult(cap, 0, "tolerance", 0.0)
        if self.progress is not None:
            self.progress(Event("rigorous", self.name))
        report = None
        if self.progress is not None:
            def report(boxes: int, bound: float, seconds: float) -> None:
                gap = (self.sign * bound / s0 - 1) * self.sign * 100 if s0 else 0.0
                self.progress(Event("rigorous",
                                    f"boxes of {self.name}: gap {gap:.3g} % after {seconds:.0f} s "
                                    f"(target {st.tol * 100:.3g} %)", boxes, st.max_boxes))
        sign, evaluate = self.sign, self.evaluate
        signed = _Signed(evaluate, sign)
        pool = Chunks(signed, st.scheduler, ForkedEvaluate.MIN_ROWS) if st.scheduler else None
        with pool or ForkedEvaluate(signed, st.workers) as f:
            res = maximize_bound(
                f, self.lo, self.hi, self.tags, self.sign * s0, vertices=getattr(evaluate, "vertices", None),
                blocks=getattr(evaluate, "blocks", 1),
                tol=st.tol, max_boxes=st.max_boxes, max_seconds=st.max_seconds, batch=st.batch,
                floor=st.floor, report=report, names=None if self.names is None else list(self.names),
                split_weights=getattr(evaluate, "split_weights", None),
            )
        return res if cap >= res.bound else replace(res, bound=cap)


class _Signed:
    """``sign * evaluate(...)``: a callable that pickles (a cluster's tasks carry it) where a lambda would
    not."""

    def __init__(self, evaluate: Callable, sign: float):
        self.evaluate, self.sign = evaluate, sign

    def __call__(self, *args):
        return self.sign * self.evaluate(*args)


class ForkedEvaluate:
    """``evaluate`` over row chunks in worker processes (forked on Linux, spawned where there is no fork:
    certify.workers), so that one branch-and-bound search uses every core with the work split evenly;
    in-process for small batches or one worker."""

    MIN_ROWS = 64  # below this per worker, the round trip costs more than it saves

    def __init__(self, evaluate: Callable, workers: int):
        self.evaluate, self.workers = evaluate, workers
        self.forked = Forked(lambda *a: np.asarray(evaluate(*a), float), workers)

    @property
    def pool(self):
        """The worker pool, once a batch was large enough to start it (None before)."""
        return self.forked.pool

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        self.forked.__exit__(*exc)

    def __call__(self, lo: np.ndarray, hi: np.ndarray, tags: np.ndarray, *rows: np.ndarray) -> np.ndarray:
        """``evaluate(lo, hi, tags, *rows)``; ``rows`` are further arrays split by row with the boxes (a
        per-vertex search's columns)."""
        if self.workers <= 1 or len(lo) < 2 * self.MIN_ROWS:
            return self.evaluate(lo, hi, tags, *rows)
        parts = np.array_split(np.arange(len(lo)), self.workers)
        return np.concatenate(self.forked.map((lo[i], hi[i], tags[i], *(r[i] for r in rows)) for i in parts))


def count_boxes(k: int) -> str:
    """``k`` boxes in words: "1 box", "2 boxes"."""
    return f"{k} box" if k == 1 else f"{k} boxes"


def at_a_point(name: str, value: float, sampled: Bound, how: str, floor: bool) -> Bound:
    """A bound evaluated at one point of q (no search), with the same sampled-floor tripwire as a search; kept
    at least the sampled value (a float sample may exceed the exact value by rounding)."""
    if floor and below_floor(value, sampled.sampled):
        raise InternalError(f"soundness check failed: {name}'s bound {value!r} below the sampled value "
                            f"{sampled.sampled!r}")
    return Bound(sampled.sampled, max(value, sampled.sampled), True, how)


class Searches:
    """Runs the jobs of one set of rigorous constants and keeps each one's `BBResult` in ``stats``.

    note : what every search's method adds about its enclosures (`Enclosures.method_note`).
    """

    def __init__(self, settings: BBSettings, progress: Progress | None, note: str = ""):
        self.settings, self.progress, self.note = settings, progress, note
        self.stats: dict[str, BBResult] = {}

    def run(self, name: str, evaluate: Callable, lo: np.ndarray, hi: np.ndarray, tags, sampled: Bound,
            sign: float = 1.0, cap: float = np.inf, capped_by: str = "", names=None, note: str = "") -> Bound:
        """The bound of ``sup sign * evaluate`` over the boxes ``[lo[i], hi[i]]`` (tags per box), kept
        within ``cap`` (an upper bound proven by other means, named ``capped_by``); ``names`` say what each
        box dimension is, ``note`` what the method adds about the boxes."""
        job = Job(name, evaluate, lo, hi, tags, sampled, sign, self.settings, self.progress,
                  None if names is None else tuple(names))
        return self.finish(job, job(cap), capped_by, note)

    def finish(self, job: Job, res: BBResult, capped_by: str = "", note: str = "") -> Bound:
        """The constant of a finished search: its value, gap, and how it was found."""
        self.stats[job.name] = res
        value = job.sign * res.bound
        s_val = job.sampled.sampled
        gap = (value / s_val - 1) * job.sign if s_val != 0 else 0.0
        if capped_by and res.boxes == 0:  # the cap met the tolerance: no search ran
            return Bound(s_val, value, True, f"{capped_by}, gap {gap * 100:.3g} %", job.sampled.argmax,
                         job.sampled.evaluations)
        how = (
            f"interval branch and bound: {count_boxes(res.boxes)}, gap {gap * 100:.3g} %"
            + STOPPED_NOTE[res.stopped]
            + (f": {res.diagnosis}" if res.diagnosis else "")
            + note
            + self.note
        )
        return Bound(s_val, value, True, how, job.sampled.argmax, job.sampled.evaluations + res.boxes)
