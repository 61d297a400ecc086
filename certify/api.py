"""The Python API: what ``import certify`` offers a notebook or a script (docs/python-api.md).

    import certify

    spec = certify.load("problems/slotine-li-2link.yaml")     # or a dict of the same keys
    result = certify.run(spec)                                 # the command line's full run, as data
    result.verdict, result.passed, result.ultimate_bound_E     # "certified", True, 0.0021...
    result.constants["c_u"].gap                                # how far the proof's bound is from sampling
    result.write("out/slotine")                                # certificate.json, the reports, the .rrd

`run` is `certify.pipeline.run` with the command line's defaults (the budget per joint count, two worker
processes, the campaign); `Result` reads its numbers from the certificate the run makes, so a notebook and
certificate.json never disagree. Nothing here prints: progress goes to a ``progress`` callable if given.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .errors import SpecError
from .progress import Event
from .spec import Spec, load_spec, parse_spec

__all__ = ["Constant", "Result", "load", "run"]


def load(source: str | os.PathLike[str] | Mapping[str, Any], *,
         directory: str | os.PathLike[str] | None = None) -> Spec:
    """A validated spec from a YAML file's path, or from a mapping with the same keys (SPEC.md section 2).

    A mapping's numbers are read as the decimals Python prints for them (``0.1`` is exactly 1/10, as it is
    in a YAML file); a relative ``robot.file`` (a URDF) is read from ``directory`` (default: the current
    folder). Raises `certify.errors.SpecError` naming the key path, as the command line does (exit 2 there).
    """
    if isinstance(source, Mapping):
        import yaml

        try:
            text = yaml.safe_dump(_plain(source, ""), sort_keys=False, allow_unicode=True)
        except _NotPlain as exc:
            what = f"cannot read {exc.value!r} of type {type(exc.value).__name__}"
            hint = "give numbers as int or float, texts as str, lists and dicts of those"
            raise SpecError("<dict>", exc.path, what, hint=hint) from None
        return parse_spec(text, "<dict>", os.getcwd() if directory is None else directory)
    if isinstance(source, (str, os.PathLike)):
        return load_spec(source)
    raise TypeError(f"certify.load takes a path or a mapping, not {type(source).__name__}")


class _NotPlain(Exception):
    def __init__(self, path: str, value: Any):
        super().__init__(path)
        self.path, self.value = path, value


def _plain(x: Any, path: str) -> Any:
    """``x`` with every value a YAML scalar, list or dict of str keys (numpy numbers become Python's)."""
    if isinstance(x, Mapping):
        out = {}
        for k, v in x.items():
            if not isinstance(k, str):
                raise _NotPlain(path, k)
            out[k] = _plain(v, f"{path}.{k}" if path else k)
        return out
    if isinstance(x, (list, tuple)):
        return [_plain(v, f"{path}[{i}]") for i, v in enumerate(x)]
    if isinstance(x, np.ndarray):
        return _plain(x.tolist(), path)
    if isinstance(x, np.generic):
        return x.item()
    if x is None or isinstance(x, (bool, int, float, str)):
        return x
    raise _NotPlain(path, x)


@dataclass(frozen=True)
class Constant:
    """One constant of the Lemma: ``bound`` is what the proof uses (rigorous when ``rigorous``), ``sampled``
    the best value sampling saw, ``gap`` the relative distance between them (``bound / sampled - 1`` for an
    upper bound, ``1 - bound / sampled`` for m1, a lower bound; None where sampled is 0), ``method`` how the
    bound was found."""

    name: str
    bound: float | None
    sampled: float | None
    rigorous: bool
    method: str
    gap: float | None


def _constant(name: str, d: Mapping[str, Any]) -> Constant:
    b, s = d.get("bound"), d.get("sampled")
    gap = None
    if isinstance(b, (int, float)) and isinstance(s, (int, float)) and s != 0 and math.isfinite(b):
        gap = (1 - b / s) if name == "m1" else (b / s - 1)
    return Constant(name, b, s, bool(d.get("rigorous", False)), str(d.get("method", "")), gap)


@dataclass(frozen=True)
class Result:
    """One run, as the numbers a user wants and the whole certificate (``certificate``: certificate.json's
    content) and pipeline outcome (``outcome``: `certify.pipeline.Outcome`) behind them.

    passed : exactly when the command line would exit 0 (certified and every requirement met)
    alpha, Kp, Kv : the controller's gains (synthesized or the spec's); None when no gains were found
    ultimate_bound_E : Theorem 1's ultimate bound on the tracking error ||E|| (rad), None without one
    region_of_attraction_y : the radius in y of the initial states Theorem 1 covers
    requirements : {name: met}; constants : {name: `Constant`} for the Lemma's constants
    """

    verdict: str
    passed: bool
    exit_code: int
    reason: str
    alpha: float | None
    Kp: np.ndarray | None
    Kv: np.ndarray | None
    ultimate_bound_E: float | None
    region_of_attraction_y: float | None
    xi1: float | None
    theorem2_holds: bool
    requirements: dict[str, bool]
    constants: dict[str, Constant]
    simulation: dict[str, Any]
    certificate: dict[str, Any]
    outcome: Any

    def write(self, folder: str | os.PathLike[str]) -> list[Path]:
        """Write certificate.json, report.md, report.html (and simulation.rrd when the campaign ran) into
        ``folder``, replacing it as a set as the command line does (a folder holding other files is
        refused: `certify.errors.UsageError`); returns the paths written."""
        from .certificate import dumps
        from .output import Staging
        from .report import html_data, render_html, render_markdown

        staging = Staging.open(os.fspath(folder), option="folder")
        try:
            report = render_markdown(self.certificate)
            staging.write_text("certificate.json", dumps(self.certificate))
            staging.write_text("report.md", report)
            staging.write_text("report.html", render_html(html_data(self.certificate)))
            if self.outcome.campaign is not None:
                from .simulation.recording import write_recording

                write_recording(str(staging.path("simulation.rrd")), self.outcome.campaign, self.outcome.arm,
                                report)
            return staging.commit()
        finally:
            staging.discard()


def _result(outcome, cert: dict[str, Any]) -> Result:
    ctrl = cert.get("controller") or {}
    t1 = cert.get("theorem1") or {}
    t2 = cert.get("theorem2") or {}
    constants = {k: _constant(k, v) for k, v in cert["constants"].items()
                 if isinstance(v, Mapping) and "bound" in v}
    return Result(
        verdict=cert["verdict"],
        passed=outcome.exit_code == 0,
        exit_code=outcome.exit_code,
        reason=cert["reason"],
        alpha=ctrl.get("alpha"),
        Kp=None if ctrl.get("Kp") is None else np.array(ctrl["Kp"], float),
        Kv=None if ctrl.get("Kv") is None else np.array(ctrl["Kv"], float),
        ultimate_bound_E=t1.get("ultimate_bound_E"),
        region_of_attraction_y=t1.get("region_of_attraction_y"),
        xi1=t1.get("xi1"),
        theorem2_holds=bool(t2.get("holds", False)),
        requirements={r["name"]: bool(r["met"]) for r in cert["requirements"]},
        constants=constants,
        simulation=dict(cert["simulation"]),
        certificate=cert,
        outcome=outcome,
    )


def run(spec: Spec | str | os.PathLike[str] | Mapping[str, Any], *, fast: bool = False,
        simulate: bool | None = None, jobs: int = 2, tol: float = 0.01, budget: int | None = None,
        progress: Callable[[Event], None] | None = None, scheduler: str | None = None) -> Result:
    """The command line's run of ``spec`` (a `Spec`, or what `load` takes): rigorous constants, gains
    (synthesized when the spec has none), Theorems 1 and 2, the baseline of [6] and, unless ``fast`` or
    ``simulate=False``, the campaign. ``tol``, ``budget`` and ``jobs`` are the command line's --tol,
    --budget (default: 80,000 boxes per constant, 20,000 for arms of 4 or more links) and --jobs; the result
    depends on none of the processes' count. ``progress`` receives the stages' `certify.progress.Event`s.
    ``scheduler``: the address of a running Dask scheduler whose workers evaluate the branch and bound's
    batches (the command line's --scheduler); the same result."""
    from .bounds.rigorous import BBSettings
    from .certificate import certificate
    from .pipeline import run as pipeline_run

    if not isinstance(spec, Spec):
        spec = load(spec)
    if not (isinstance(jobs, int) and jobs >= 1):
        raise ValueError(f"jobs: expected an integer >= 1, got {jobs!r}")
    if not 0 < tol < 1:
        raise ValueError(f"tol: expected a relative gap with 0 < tol < 1, got {tol!r}")
    if budget is None:
        settings = BBSettings.default_for(spec.robot.n, tol=tol, workers=jobs, scheduler=scheduler)
    elif isinstance(budget, int) and budget >= 1:
        settings = BBSettings(tol=tol, max_boxes=budget, workers=jobs, scheduler=scheduler)
    else:
        raise ValueError(f"budget: expected a number of boxes per constant >= 1, got {budget!r}")
    outcome = pipeline_run(spec, fast=fast, progress=progress, settings=settings, simulate=simulate)
    return _result(outcome, certificate(outcome, command="certify.run (Python API)"))
