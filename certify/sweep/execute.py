"""Plan -> results: every point not in the cache is a task on Dask (dask.distributed), one certification each.

`connect` gives a `distributed.Client`: to a `LocalCluster` of worker processes with one thread each (the
default), or to a running scheduler (``--scheduler ADDRESS``). `run_points` submits one task per distinct
point (`compute_point`, which runs the pipeline in the worker with the command line's defaults and one
process: the sweep's parallelism is across points) and collects them as they finish, storing each computed
certificate in the cache from this process, so workers need no shared folder and a remote worker can write
nothing here.

Nothing a point does stops the others: an invalid resulting spec (`SpecError`) or any exception in its
pipeline comes back as a failed point with the reason. A worker that dies mid-task (killed, out of memory)
loses nothing: the scheduler runs the task again on another worker (a `LocalCluster`'s nanny starts a new
worker in its place), ``retries`` more times for a task that errs, and a task whose every attempt was lost
(``distributed.KilledWorker``) is a failed point saying so.
"""

from __future__ import annotations

import contextlib
import dataclasses
import hashlib
import logging
import time
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

from .. import __version__
from ..cluster import open_client
from ..errors import SpecError
from ..progress import Event, Progress
from .cache import Cache
from .plan import Plan, Point

__all__ = ["Computed", "PointResult", "Run", "compute_point", "connect", "run_points"]


@dataclass(frozen=True)
class Computed:
    """What a worker sends back for one point: ``status`` "ok" (``certificate``: certificate.json's text) or
    "failed" (``reason``), the seconds it took and the worker's certify version."""

    status: str
    certificate: str | None
    reason: str
    seconds: float
    version: str


@dataclass(frozen=True)
class PointResult:
    """One point of the table: ``status`` "ok" (it ran: ``certificate`` is its certificate.json, whatever its
    verdict) or "failed" (``reason`` says why), whether it came from the cache, and the seconds its run took
    (the stored run's for a cached point)."""

    point: Point
    status: str
    reason: str
    cached: bool
    seconds: float
    certificate: dict[str, Any] | None


@dataclass(frozen=True)
class Run:
    """Every point's result in the plan's order, how many came from the cache and how many were computed."""

    results: tuple[PointResult, ...]
    from_cache: int
    computed: int
    seconds: float

    @property
    def failed(self) -> int:
        return sum(r.status != "ok" for r in self.results)


def compute_point(text: str, directory: str, label: str, options: dict[str, Any]) -> Computed:
    """Certify one resolved spec (a point's YAML ``text``; a relative robot file read from ``directory``),
    in the calling process: the task each Dask worker runs. ``options``: `Options.canonical`'s."""
    import json

    t0 = time.perf_counter()
    try:
        from ..bounds.rigorous import BBSettings
        from ..certificate import certificate, dumps
        from ..pipeline import run
        from ..spec import parse_spec

        spec = parse_spec(text, label, directory)
        spec = dataclasses.replace(spec, source="spec.yaml",
                                   sha256=hashlib.sha256(text.encode("utf-8")).hexdigest())
        tol = float(options["tol"])
        if options["budget"] is None:
            settings = BBSettings.default_for(spec.robot.n, tol=tol, workers=1)
        else:
            settings = BBSettings(tol=tol, max_boxes=options["budget"], workers=1)
        outcome = run(spec, fast=options["fast"], settings=settings, simulate=options["simulate"])
        cert = certificate(outcome, command="certify sweep")
        text_out = dumps(cert)
        json.loads(text_out)  # what the cache will read back
        return Computed("ok", text_out, "", time.perf_counter() - t0, __version__)
    except SpecError as exc:
        return Computed("failed", None, f"invalid spec: {exc}", time.perf_counter() - t0, __version__)
    except Exception as exc:  # one point's failure is reported in its row; the others go on
        return Computed("failed", None, f"{exc.__class__.__name__}: {exc}", time.perf_counter() - t0,
                        __version__)


@contextlib.contextmanager
def connect(workers: int = 2, scheduler: str | None = None, timeout: float = 60.0) -> Iterator[Any]:
    """A `distributed.Client`: to a new `LocalCluster` of ``workers`` processes (one thread each, on the
    loopback address), closed at the end, or to the scheduler at ``scheduler`` (left running). A scheduler
    that does not answer, or has no worker within ``timeout`` s, is a `UsageError` (exit 2)."""
    from distributed import Client, LocalCluster

    if scheduler is None:
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                               dashboard_address="127.0.0.1:0", silence_logs=logging.ERROR)
        try:
            with Client(cluster) as client:
                yield client
        finally:
            cluster.close()
        return
    client = open_client(scheduler, timeout, default=True)  # as a LocalCluster's client is
    try:
        yield client
    finally:
        client.close()


def _failed(point: Point, reason: str, seconds: float = 0.0) -> PointResult:
    return PointResult(point, "failed", reason, False, seconds, None)


def run_points(plan: Plan, client: Any | None, cache: Cache | None, *, retries: int = 2,
               progress: Progress | None = None, timeout: float | None = None) -> Run:
    """Every point of ``plan``: from ``cache`` where stored, else computed on ``client`` (a
    `distributed.Client`; None is allowed when every point is cached) and stored.

    retries : how many more times the scheduler runs a task that errs (a task whose worker dies is run again
        on another worker anyway); timeout : seconds for the whole sweep, after which the points not finished
        are failed ("not finished within ..."), None for no limit.
    """
    say = progress or (lambda _e: None)
    t0 = time.perf_counter()
    by_hash: dict[str, PointResult] = {}
    todo: list[Point] = []
    for p in plan.unique:
        hit = cache.load(p.hash) if cache is not None else None
        if hit is None:
            todo.append(p)
        else:
            by_hash[p.hash] = PointResult(p, "ok", "", True, hit.seconds, hit.certificate)
    n, stored = len(plan.points), len(by_hash)
    say(Event("sweep", f"{n} points: {stored} from the cache, {len(todo)} to compute"))
    if todo:
        if client is None:
            raise ValueError("run_points: points to compute and no client")
        by_hash.update(_compute(plan, todo, client, cache, retries, say, timeout))
    results = tuple(dataclasses.replace(by_hash[p.hash], point=p) for p in plan.points)
    return Run(results, sum(r.cached for r in results), len(todo), time.perf_counter() - t0)


def _compute(plan: Plan, todo: list[Point], client: Any, cache: Cache | None, retries: int, say: Progress,
             timeout: float | None) -> dict[str, PointResult]:
    from distributed import as_completed

    options = plan.sweep.options.canonical()
    where = {}
    futures = []
    for p in todo:
        f = client.submit(compute_point, p.text, p.directory, f"{plan.sweep.file} {p.label}", options,
                          key=f"certify-point-{p.hash}", retries=retries, pure=False)
        where[f.key] = p
        futures.append(f)
    out: dict[str, PointResult] = {}
    failed = 0
    try:
        for f in as_completed(futures, timeout=timeout):
            p = where[f.key]
            out[p.hash] = r = _collect(f, p, cache)
            failed += r.status != "ok"
            say(Event("sweep", f"points computed ({failed} failed)", done=len(out), total=len(todo)))
            f.release()
    except TimeoutError:
        for f in futures:
            p = where[f.key]
            if p.hash not in out:
                f.cancel()
                out[p.hash] = _failed(p, f"not finished within the sweep's {timeout:g} s")
    return out


def _collect(future: Any, p: Point, cache: Cache | None) -> PointResult:
    """A finished task's point; a task that raised (its workers all died: KilledWorker) is a failed point."""
    if future.status != "finished":
        exc = future.exception()
        return _failed(p, f"the task was lost: {exc.__class__.__name__}: {exc}")
    c: Computed = future.result()
    if c.version != __version__:
        return _failed(p, f"the worker runs certify {c.version}, this sweep {__version__}: install the same "
                          "version on every worker", c.seconds)
    if c.status != "ok" or c.certificate is None:
        return _failed(p, c.reason, c.seconds)
    import json

    cert = json.loads(c.certificate)
    if cache is not None:
        cache.store(p.hash, p.text, c.certificate, c.seconds)
    return PointResult(p, "ok", "", False, c.seconds, cert)
