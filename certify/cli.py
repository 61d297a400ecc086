"""The command line (SPEC.md section 3): the only place that parses argv, prints, and picks exit codes.

    certify SPEC.yaml [--out DIR] [--fast] [--jobs N] [--no-simulate]
                                              prove (synthesizing gains if the spec has none), write DIR
    certify check SPEC.yaml [--out DIR]       CI gate: the spec's own gains and requirements; files only
                                              with --out
    certify replay COUNTEREXAMPLE.json        re-run a simulation that broke a certificate
    certify report DIR/certificate.json       re-render report.md and report.html from a certificate
    certify sweep SWEEP.yaml [--workers N]    certify a base spec at every point of a grid, on Dask
                                              (docs/sweep.md); exit 1 there: some points failed to run

Exit codes: 0 certified and every requirement met; 1 ran but not certified, only estimated, or a
requirement not met; 2 invalid or unreadable spec or arguments; 3 internal or solver failure, or
interrupted (SIGINT, SIGTERM): the question is undecided.

Order of work: arguments, the spec and the output folder are checked before the pipeline is even imported,
so a bad input is refused at once (exit 2). Every line printed passes through `_safe`: text from the user
(paths, keys) cannot move the cursor or recolour the terminal.
"""

from __future__ import annotations

import argparse
import math
import os
import signal
import sys
import time
import unicodedata
from pathlib import Path

from . import __version__
from .errors import CertifyError, SpecError, UsageError
from .progress import Event

__all__ = ["main"]

EXIT_OK, EXIT_NOT_CERTIFIED, EXIT_SPEC, EXIT_INTERNAL = 0, 1, 2, 3


def _safe(text: str) -> str:
    """``text`` fit for a terminal line: control, format and surrogate characters (ANSI escapes, newlines,
    bidi overrides, undecodable bytes of a path) shown as ``\\x1b``-style escapes."""
    out = []
    for c in text:
        if unicodedata.category(c) in ("Cc", "Cf", "Cs", "Zl", "Zp"):
            o = ord(c)
            out.append(f"\\x{o:02x}" if o < 0x100 else f"\\u{o:04x}")
        else:
            out.append(c)
    return "".join(out)


def _print(text: str = "", stream=None) -> None:
    """Print ``text`` as one line made safe (`_safe`): a newline of the user's shows as ``\\x0a``."""
    stream = stream or sys.stdout
    stream.write(_safe(text) + "\n")
    stream.flush()


def _print_lines(text: str, stream=None) -> None:
    """Print text of several lines of the tool's own making (usage, the Markdown summary), each made safe."""
    for line in text.rstrip("\n").split("\n"):
        _print(line, stream)


def _err(text: str) -> None:
    _print(text, sys.stderr)


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # usage errors are exit 2 like a bad spec, with no traceback
        _print_lines(self.format_usage(), sys.stderr)
        _err(f"certify: error: {message}")
        raise SystemExit(EXIT_SPEC)


def _parser(check: bool) -> argparse.ArgumentParser:
    p = _Parser(
        prog="certify check" if check else "certify",
        description=(
            "Verify a spec's own gains and requirements (for CI)."
            if check
            else "Certify a robot tracking controller: constants, gains, Theorems 1 and 2, baseline of [6]."
        ),
        epilog=("" if check else _COMMANDS) + "exit codes: 0 certified and requirements met; 1 not "
        "certified, estimated only, or a requirement not met; 2 invalid spec; 3 internal or solver failure. "
        "Use 'certify check SPEC' in CI.",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    if check:
        p.add_argument("spec", nargs="+", help="the robot specs (YAML); each is checked in turn")
        p.add_argument("--out", metavar="DIR",
                       help="output folder (with several specs: DIR/NAME/ for each)")
        p.add_argument("--junit", metavar="FILE",
                       help="write a JUnit XML report: a test suite per spec, a test case per proof step and "
                            "per requirement (and the baseline comparison), failing exactly where the exit "
                            "code is 1")
        p.add_argument("--baseline", metavar="CERT",
                       help="compare with a previous certificate.json (with several specs: a folder "
                            "holding NAME/certificate.json): print every margin and bound beside it, and "
                            "fail when one got worse by more than --baseline-tol")
        p.add_argument("--baseline-tol", type=_unit, default=0.01, metavar="T",
                       help="a regression is a change for the worse of more than T relative (default 0.01)")
    else:
        p.add_argument("spec", help="the robot spec (YAML)")
        p.add_argument("--out", metavar="DIR", help="output folder (default reports/NAME/)")
    p.add_argument("--fast", action="store_true",
                   help="sampled constants with a small budget: an estimate, never a proof")
    p.add_argument("--tol", type=_open_unit, default=0.01, metavar="T",
                   help="branch and bound stops when bound/sampled - 1 <= T for every constant "
                        "(default 0.01)")
    p.add_argument("--budget", type=_boxes, default=None, metavar="N",
                   help=f"boxes of branch and bound per constant at most (default {_default_boxes()}, "
                        f"{_default_boxes(4)} for arms of 4 or more links): work, not "
                        "time, so the certificate does not depend on the machine's load; the bound is valid "
                        "either way, the report shows the gap reached")
    p.add_argument("--jobs", "-j", type=_jobs, default=2, metavar="N",
                   help="worker processes for the branch and bound and the simulation campaign (default 2; "
                        "1: everything in this process); the certificate does not depend on it. Forked where "
                        "the platform can fork; CERTIFY_START_METHOD=spawn starts fresh interpreters "
                        "instead (as on Windows; slower to start)")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="evaluate the branch and bound's batches on the workers of the running Dask "
                        "scheduler at ADDRESS (tcp://HOST:PORT) instead of --jobs local processes: the same "
                        "certificate, on more machines (the simulation campaign stays local)")
    p.add_argument("--no-simulate", action="store_true",
                   help="skip the closed-loop campaign: the proof stands without it, but nothing confirms it "
                        "(certificate.json's simulation says 'not run')")
    p.add_argument("--quiet", "-q", action="store_true", help="no progress lines on stderr")
    p.add_argument("--summary", action="store_true",
                   help="print a short Markdown summary (for a CI log or a pull-request comment) instead "
                        "of the usual lines")
    p.add_argument("--version", action="version", version=f"certify {__version__}")
    return p


_COMMANDS = """commands:
  certify SPEC.yaml [options]            prove (synthesizing gains if the spec has none), simulate, write
                                         the certificate and the reports (this help)
  certify check SPEC.yaml [options]      CI gate: the spec's own gains and requirements; files only with
                                         --out (certify check --help)
  certify replay COUNTEREXAMPLE.json     re-run a simulation that broke a certificate (certify replay --help)
  certify report DIR/certificate.json    re-render report.md and report.html from a certificate alone
                                         (certify report --help)
  certify sweep SWEEP.yaml [options]     certify a base spec at every point of a grid or list of values,
                                         each point a Dask task, cached (certify sweep --help)

"""

_MAX_JOBS = 256


def _jobs(text: str) -> int:
    """--jobs: worker processes, an integer from 1 to `_MAX_JOBS`."""
    try:
        n = int(text, 10)
    except ValueError:
        n = 0
    if not 1 <= n <= _MAX_JOBS:
        raise argparse.ArgumentTypeError(f"expected a number of worker processes from 1 to {_MAX_JOBS}, "
                                         f"got {text!r}")
    return n


def _number(text: str, ok, expected: str) -> float:
    try:
        x = float(text)
    except ValueError:
        x = math.nan
    if not (math.isfinite(x) and ok(x)):
        raise argparse.ArgumentTypeError(f"expected {expected}, got {text!r}")  # usage error: exit 2
    return x


def _unit(text: str) -> float:
    """--baseline-tol: a relative change from 0 (none allowed) to below 1."""
    return _number(text, lambda x: 0 <= x < 1, "a relative change with 0 <= T < 1 (0.01 is 1 %)")


def _open_unit(text: str) -> float:
    """--tol: a relative gap strictly between 0 and 1."""
    return _number(text, lambda x: 0 < x < 1, "a relative gap with 0 < T < 1 (0.01 is 1 %)")


_MAX_BOXES = 10**9


def _boxes(text: str) -> int:
    """--budget: boxes per constant, an integer >= 1."""
    try:
        n = int(text, 10)
    except ValueError:
        n = 0
    if not 1 <= n <= _MAX_BOXES:
        raise argparse.ArgumentTypeError(
            f"expected a number of boxes per constant, an integer from 1 to {_MAX_BOXES}, got {text!r} "
            "(the budget is work, not seconds)"
        )
    return n


def _default_boxes(links: int = 1) -> int:
    """`BBSettings.default_for` (tests/test_cli.py checks they agree), stated here so that argument parsing
    does not import the bounds package and its interval library."""
    return 80_000 if links < 4 else 20_000


def _clock(seconds: float) -> str:
    """m:ss, or h:mm:ss from an hour."""
    s = int(seconds)
    return f"{s // 3600}:{s // 60 % 60:02d}:{s % 60:02d}" if s >= 3600 else f"{s // 60}:{s % 60:02d}"


def _progress(stream, clock=time.monotonic):
    """Progress lines from the stages' `Event`s, each ending with the time elapsed since the run began and,
    for counted work, an estimate of what is left at the rate so far (an upper end where the count is a
    budget a search may stop short of). On a terminal, counted events of one piece of work redraw in place as
    a bar; anywhere else (a CI log) every event is a line of its own, with no carriage return."""
    tty = stream.isatty()
    start = clock()
    state: dict = {"open": False, "work": None}

    def timing(event: Event) -> str:
        now = clock()
        stamp = _clock(now - start)
        if event.total is None:
            state["work"] = None
            return f" [{stamp}]"
        key = (event.stage, event.text.split(":")[0], event.total)
        if state["work"] is None or state["work"][0] != key or (event.done or 0) < state["work"][2]:
            state["work"] = (key, now, event.done or 0)
            return f" [{stamp}]"
        _, t0, k0 = state["work"]
        done, total = event.done or 0, event.total
        if done <= k0 or done >= total:
            return f" [{stamp}]"
        left = (now - t0) * (total - done) / (done - k0)
        return f" [{stamp}, ~{_clock(left)} left at this rate]"

    def say(event: Event) -> None:
        when = timing(event)
        if tty and event.total is not None:
            k, total = event.done or 0, event.total
            width = 30
            bar = "#" * (width * min(k, total) // max(total, 1))
            stream.write("\r" + _safe(f"[certify] {event.stage}: [{bar:<{width}}] {k}/{total} {event.text}"
                                      f"{when}") + "\x1b[K")  # erase what a longer line left
            state["open"] = k < total
            if not state["open"]:
                stream.write("\n")
        else:
            if state["open"]:
                stream.write("\n")
                state["open"] = False
            stream.write(_safe(f"[certify] {event}{when}") + "\n")
        stream.flush()

    return say


def _summary(cert: dict) -> list[str]:
    t1, t2 = cert.get("theorem1") or {}, cert.get("theorem2") or {}
    ctrl = cert.get("controller")
    from .report.wording import gate

    word, why = gate(cert)  # the one signal, matching the exit code
    lines = [f"{cert['name']}: {word} — {why}", f"  verdict: {cert['verdict'].upper().replace('_', ' ')} — "
             f"{cert['reason']}"]
    if ctrl:
        lines.append(f"  alpha = {ctrl['alpha']:.6g}, gains {ctrl['source']}")
    if t1:
        e = t1.get("ultimate_bound_E")
        lines.append(
            f"  Theorem 1: holds={t1['holds']}  xi1={t1['xi1']:.6g}  ultimate ||E|| <= "
            + (f"{e:.4g} rad" if e is not None else "—")
        )
    if t2:
        lines.append(
            f"  Theorem 2: applicable={t2['applicable']} holds={t2['holds']}"
            + ("" if t2["applicable"] else f"  ({'; '.join(t2['reasons'][:1])})")
        )
    b = cert["baseline"]
    if b.get("xi1") is not None:
        lines.append(f"  baseline [6]: alpha={b['alpha']:.4g}  xi1={b['xi1']:.6g}")
    for r in cert["requirements"]:
        got = r["achieved"]
        got = "— (nothing certified)" if got is None else f"{got:.4g}" if isinstance(got, float) else str(got)
        lines.append(f"  requirement {r['name']}: required {r['required']}, achieved {got}, met={r['met']}")
    return lines


def _counterexample(outcome, spec_path: str) -> dict:
    """Everything needed to replay the first violated run (schema: certify/replay.py)."""
    from .replay import counterexample

    return counterexample(outcome, spec_path).to_json()


def _replay(argv: list[str]) -> int:
    """``certify replay COUNTEREXAMPLE.json``: validate it, simulate the saved run again (bounded work), and
    report what it violates: exit 1 reproduced or stopped by the work cap, 0 none, 2 an invalid file."""
    p = _Parser(prog="certify replay", description="Replay a saved counterexample run.",
                epilog="exit codes: 1 a violation reproduced, or the run stopped at its work cap; 0 none "
                       "reproduced; 2 an invalid counterexample, or a spec changed since it was saved.")
    p.add_argument("counterexample", help="a counterexample.json written by certify")
    p.add_argument("--allow-changed-spec", action="store_true",
                   help="replay even if the spec's sha256 differs from the one saved in the counterexample")
    args = p.parse_args(argv)
    from .replay import load_counterexample, replay

    try:
        cx = load_counterexample(args.counterexample)
        res = replay(cx, allow_changed_spec=args.allow_changed_spec)
    except SpecError as exc:
        _err(f"certify: invalid counterexample: {exc}")
        return EXIT_SPEC
    if res.spec_changed:
        _err(f"certify: warning: {cx.spec} changed since the counterexample was saved; replayed against it "
             "as it is now")
    r = res.run
    for v in r.violations:
        _print(f"{cx.run}: {v}")
    if r.violations:
        return EXIT_NOT_CERTIFIED
    if not r.ok:
        _print(f"{cx.run}: nothing decided: {r.unfinished_reason} of {res.duration:g} s, with no violation "
               "before")
        return EXIT_NOT_CERTIFIED
    _print(f"{cx.run}: no violation reproduced (max ||y||/envelope = {r.ratio:.4g})")
    return EXIT_OK


def _report(argv: list[str]) -> int:
    """``certify report DIR/certificate.json [--out DIR2]``: render report.md and report.html again from the
    certificate alone, beside it or into DIR2 (certificate.json itself is only read); exit 0, or 2 for an
    unusable certificate or folder."""
    p = _Parser(prog="certify report", description="Render report.md and report.html from certificate.json.",
                epilog="exit codes: 0 rendered; 2 an unreadable or invalid certificate or an unusable --out.")
    p.add_argument("certificate", help="a certificate.json written by certify")
    p.add_argument("--out", metavar="DIR", help="write the reports into DIR (default: the certificate's)")
    args = p.parse_args(argv)
    if args.certificate == "" or args.out == "":
        p.error("an empty path; give the certificate.json and, with --out, the folder to write into")
    folder = Path(args.out) if args.out is not None else Path(args.certificate).parent
    names = ("report.md", "report.html")
    if os.path.abspath(args.certificate) in {os.path.abspath(folder / n) for n in names}:
        p.error(f"{args.certificate!r} is one of the reports it would render; give the certificate.json")
    import jinja2

    from .output import replace_files
    from .report import html_data, load_certificate, render_html, render_markdown

    try:
        cert = load_certificate(args.certificate)
    except SpecError as exc:
        _err(f"certify: invalid certificate: {exc}")
        return EXIT_SPEC
    try:
        texts = {"report.md": render_markdown(cert), "report.html": render_html(html_data(cert))}
        files = {name: text.encode("utf-8") for name, text in texts.items()}
    except (LookupError, TypeError, ValueError, ArithmeticError, AttributeError, jinja2.TemplateError) as exc:
        _err(f"certify: invalid certificate: {args.certificate}: the reports cannot be drawn from it "
             f"({exc.__class__.__name__}: {exc}); a certificate certify wrote always can")
        return EXIT_SPEC
    if not cert.get("plots"):
        _err(f"certify: note: {args.certificate} holds no plot data (an older certify wrote it): report.html "
             "shows no arm and no simulation plots; certify the spec again for them")
    if folder.exists() and not folder.is_dir():
        raise UsageError(f"--out {str(folder)!r}: exists and is not a folder")
    for name in names:  # refused before anything is written, so that no report is replaced
        if (folder / name).is_dir() and not (folder / name).is_symlink():
            raise UsageError(f"{str(folder / name)!r} is a folder; certify writes {name} there")
    try:
        written = replace_files(folder, files)
    except OSError as exc:
        raise UsageError(f"cannot write the reports into {str(folder)!r} ({exc.strerror or exc})") from None
    _print(f"wrote {', '.join(str(w) for w in written)}")
    return EXIT_OK


_SWEEP_EXITS = """exit codes:
  0  every point ran, whatever its verdict (the table says which are certified)
  1  some points failed to run (an invalid resulting spec, an error in the pipeline, a task lost with its
     workers): the table lists each with its reason; the others ran
  2  an invalid sweep file, base spec or argument, an unusable --out, or a --scheduler that does not answer
     (nothing computed)
  3  an internal failure or an interruption (the points finished are in the cache: run again to go on)
"""
_SWEEP_FILES = ("sweep.csv", "sweep.parquet", "sweep.html", "sweep.md")


def _sweep_out(out: Path, given: bool) -> None:
    """The sweep's output folder, checked before any work: a folder (or nothing yet) holding only what a sweep
    writes (its files, its cache, the private files of an interrupted write), its parent creatable."""
    option = "--out" if given else "the default output folder"

    def refuse(why: str) -> UsageError:
        return UsageError(f"{option} {str(out)!r}: {why}")

    if str(out) == "":
        raise refuse("an empty path; give the folder to write the sweep's table and page into")
    if out.exists() or out.is_symlink():
        if not out.is_dir():
            raise refuse("exists and is not a folder")
        foreign = sorted(p.name for p in out.iterdir()
                         if p.name not in (*_SWEEP_FILES, "cache") and ".certify-" not in p.name)
        if foreign:
            shown = ", ".join(foreign[:3]) + (", ..." if len(foreign) > 3 else "")
            raise refuse(f"holds files a sweep does not write ({shown}); give a new or empty folder, or the "
                         "folder of an earlier run of this sweep")
    else:
        try:
            out.parent.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise refuse(f"its parent folder cannot be created ({exc.strerror or exc})") from None
    target = out if out.exists() else out.parent
    if not os.access(target, os.W_OK | os.X_OK):
        raise refuse("is not writable" if target == out else "its parent folder is not writable")


def _sweep(argv: list[str]) -> int:
    """``certify sweep SWEEP.yaml``: certify every point (docs/sweep.md), write the table and the page.
    Exit 0 every point ran (whatever its verdict), 1 some failed to run, 2 an invalid sweep or argument."""
    p = _Parser(prog="certify sweep",
                description="Certify a base spec at every point of a grid or a list of values of its keys, "
                            "each point a task on Dask, and write the table (sweep.csv, sweep.parquet) and a "
                            "page with plots (sweep.html, sweep.md). SWEEP.yaml's format: docs/sweep.md.",
                epilog=_SWEEP_EXITS, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("sweep", help="the sweep (YAML): a base spec and the values of its keys to certify")
    p.add_argument("--out", metavar="DIR", help="output folder (default: NAME/ beside the sweep file)")
    p.add_argument("--cache", metavar="DIR", help="the points' cache (default: DIR/cache): a point whose "
                                                   "resolved spec, options and certify version are there is "
                                                   "not computed again")
    p.add_argument("--workers", "-w", type=_jobs, default=2, metavar="N",
                   help="worker processes of the local Dask cluster, one thread each (default 2)")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="use the running Dask scheduler at ADDRESS (tcp://HOST:PORT) and its workers instead "
                        "of a local cluster; they need this certify installed")
    p.add_argument("--retries", type=_retries, default=2, metavar="N",
                   help="times a point's task is run again when it errs (default 2); a task whose worker "
                        "dies runs again on another worker in any case")
    p.add_argument("--fast", action="store_true",
                   help="every point --fast (sampled constants: estimates), whatever the sweep's options say")
    p.add_argument("--quiet", "-q", action="store_true", help="no progress lines on stderr")
    args = p.parse_args(argv)
    if args.out == "" or args.cache == "":
        p.error("an empty path; give a folder")
    say = (lambda _m: None) if args.quiet else _progress(sys.stderr)
    import dataclasses

    from .sweep import Cache, connect, load_sweep, plan, run_points

    try:
        sweep = load_sweep(args.sweep)
    except SpecError as exc:
        _err(f"certify: invalid sweep: {exc}")
        return EXIT_SPEC
    if args.fast:
        sweep = dataclasses.replace(sweep, options=dataclasses.replace(sweep.options, fast=True))
    out = Path(args.out) if args.out is not None else Path(sweep.file).parent / sweep.name
    _sweep_out(out, args.out is not None)
    cache = Cache(args.cache if args.cache is not None else out / "cache")
    points = plan(sweep)
    say(Event("sweep", f"{args.sweep}: {len(points.points)} points over {', '.join(sweep.keys)} of "
                       f"{sweep.base}"))
    todo = sum(cache.load(pt.hash) is None for pt in points.unique)
    import contextlib

    if todo and args.scheduler is None:
        say(Event("sweep", f"starting a local Dask cluster of {args.workers} worker processes"))
    elif todo:
        say(Event("sweep", f"connecting to the Dask scheduler at {args.scheduler}"))
    with connect(args.workers, args.scheduler) if todo else contextlib.nullcontext() as client:
        run = run_points(points, client, cache, retries=args.retries, progress=say)
    from .output import replace_files
    from .sweep.page import page_data, render_html, render_markdown
    from .sweep.table import csv_bytes, parquet_bytes, table

    df = table(run, sweep.keys)
    data = page_data(sweep, run, df)
    files = {"sweep.csv": csv_bytes(df), "sweep.parquet": parquet_bytes(df),
             "sweep.md": render_markdown(data).encode("utf-8"),
             "sweep.html": render_html(data).encode("utf-8")}
    try:
        written = replace_files(out, files)
    except OSError as exc:
        raise UsageError(f"cannot write the sweep's files into {str(out)!r} ({exc.strerror or exc})") \
            from None
    c = data["counts"]
    _print(f"sweep {sweep.name}: {c['points']} points: {c['certified']} certified, {c['estimated']} "
           f"estimated, {c['lost']} not certified, {c['failed']} failed; {run.from_cache} from the cache, "
           f"{run.computed} computed in {run.seconds:.1f} s")
    for lost in data["lost_at"]:
        _print(f"  certification lost at point {lost['point']}: "
               + ", ".join(f"{k} = {v}" for k, v in lost["settings"]))
    for r in run.results:
        if r.status != "ok":
            _print(f"  point {r.point.index} failed: {r.reason}")
    say(Event("", "wrote " + ", ".join(str(w) for w in written)))
    return EXIT_NOT_CERTIFIED if run.failed else EXIT_OK


def _retries(text: str) -> int:
    try:
        n = int(text, 10)
    except ValueError:
        n = -1
    if not 0 <= n <= 100:
        raise argparse.ArgumentTypeError(f"expected a number of retries from 0 to 100, got {text!r}")
    return n


def _check_gains(spec, command: str) -> None:
    """`certify check` verifies the spec's own gains (SPEC.md section 3): it never synthesizes."""
    if not spec.controller.gains_given:
        raise SpecError(
            spec.source, "controller.Kp",
            "certify check verifies the spec's own gains, and this spec gives none: add controller.Kp and "
            "controller.Kv (and controller.alpha)",
            hint=f"run `certify {command}` once to synthesize them; certificate.json's 'controller' holds "
                 "the values",
        )


def _run(argv: list[str]) -> int:
    if argv and argv[0] == "replay":
        return _replay(argv[1:])
    if argv and argv[0] == "report":
        return _report(argv[1:])
    if argv and argv[0] == "sweep":
        return _sweep(argv[1:])
    check = bool(argv) and argv[0] == "check"
    args = _parser(check).parse_args(argv[1:] if check else argv)
    say = (lambda _m: None) if args.quiet else _progress(sys.stderr)

    # Everything the user gave is checked before the pipeline is imported: a bad spec or an unusable --out is
    # refused at once, not after minutes of computation.
    from .output import Staging
    from .spec import load_spec
    from .workers import start_method

    start_method()  # a CERTIFY_START_METHOD this platform lacks is refused here, before any work
    t0 = time.perf_counter()
    paths = args.spec if check else [args.spec]
    specs = [load_spec(path) for path in paths]
    if check:
        for spec, path in zip(specs, paths, strict=True):
            _check_gains(spec, path)
    names = [spec.name for spec in specs]
    if len(set(names)) < len(names) and (args.out is not None or getattr(args, "baseline", None)):
        raise UsageError("two specs have the same name, so their outputs and baselines (DIR/NAME) would "
                         "collide: give each spec its own name")
    baselines = _baselines(args, specs) if check else [None]
    junit = _junit_target(args.junit) if check and args.junit is not None else None
    stagings: list = []
    try:
        for spec in specs:
            if args.out is not None:
                out = args.out if len(specs) == 1 else str(Path(args.out) / spec.name)
                stagings.append(Staging.open(out))
            elif not check:
                default = str(Path("reports") / spec.name)
                stagings.append(Staging.open(default, option="the default output folder"))
            else:
                stagings.append(None)
        codes, results = [], []
        for path, spec, staging, base in zip(paths, specs, stagings, baselines, strict=True):
            code, cert, rows = _prove(argv, args, path, spec, staging, say, time.perf_counter(), base)
            codes.append(code)
            results.append((cert, rows, float(cert.get("timings_s", {}).get("total", 0.0))))
        if junit is not None:
            from .output import replace_files
            from .report.junit import junit_xml

            try:  # a whole file or the old one: written beside it, then renamed over it
                replace_files(junit.parent, {junit.name: junit_xml(results).encode("utf-8")})
            except OSError as exc:
                raise UsageError(f"--junit {str(junit)!r}: cannot write it ({exc.strerror or exc})") from None
            say(Event("", f"wrote {junit}"))
        if len(specs) > 1:
            say(Event("", f"{sum(c == 0 for c in codes)} of {len(specs)} specs passed, in "
                          f"{time.perf_counter() - t0:.1f} s"))
        return max(codes)
    finally:
        for staging in stagings:
            if staging is not None:
                staging.discard()  # nothing is left of an interrupted or failed run


def _baselines(args, specs) -> list:
    """The baseline certificate of each spec (`--baseline`), loaded and checked before any work (exit 2 for
    an unusable one): the file itself for one spec, else FOLDER/NAME/certificate.json (None where absent)."""
    if args.baseline is None:
        return [None] * len(specs)
    from .report import load_certificate

    base = Path(args.baseline)
    if len(specs) > 1 and not base.is_dir():
        raise UsageError(f"--baseline {args.baseline!r}: with several specs, give a folder holding "
                         "NAME/certificate.json for each")
    out = []
    for spec in specs:
        path = base / spec.name / "certificate.json" if base.is_dir() else base
        if base.is_dir() and not path.exists():
            out.append(None)
            continue
        try:
            cert = load_certificate(path)
        except SpecError as exc:
            raise UsageError(f"--baseline: {exc}") from None
        out.append((str(path), cert))
    return out


def _junit_target(path: str) -> Path:
    """--junit FILE: its folder must exist and FILE must not be a folder (checked before any work)."""
    target = Path(path)
    if path == "" or target.is_dir():
        raise UsageError(f"--junit {path!r}: give the path of the XML file to write")
    if not target.parent.is_dir():
        raise UsageError(f"--junit {path!r}: the folder {str(target.parent)!r} does not exist")
    return target


def _compare(cert: dict, base, tol: float):
    """The baseline rows of ``cert`` (None without a baseline); a regression makes it fail the gate."""
    if base is None:
        return None
    from .report.regression import compare

    where, old = base
    rows = compare(old, cert, tol)
    bad = [r.name for r in rows if r.regressed]
    cert["regression"] = {"baseline": where, "tolerance": tol, "regressed": bad}
    if bad:
        cert["passed"] = False
    return rows


def _prove(argv: list[str], args, path: str, spec, staging, say, t0: float, base=None):
    import shlex

    from .bounds.rigorous import BBSettings
    from .certificate import certificate, dumps
    from .pipeline import run
    from .report import html_data, render_html, render_markdown, render_summary

    say(Event("", f"spec {path}: {spec.robot.n}-link {spec.robot.kind} arm '{spec.name}'"))
    if args.scheduler is not None and not args.fast:
        from .cluster import connect

        say(Event("", f"branch and bound on the Dask scheduler at {args.scheduler}"))
        connect(args.scheduler)  # one that does not answer, or has no worker, is exit 2 now, not mid-run
    how = {"tol": args.tol, "workers": args.jobs, "scheduler": args.scheduler}
    if args.budget is None:
        settings = BBSettings.default_for(spec.robot.n, **how)
    else:
        settings = BBSettings(max_boxes=args.budget, **how)
    outcome = run(spec, fast=args.fast, progress=say, settings=settings,
                  simulate=False if args.no_simulate else None)
    cert = certificate(outcome, command=" ".join(shlex.quote(a) for a in ["certify", *argv]))
    rows = _compare(cert, base, getattr(args, "baseline_tol", 0.0))
    code = outcome.exit_code if cert["passed"] else max(outcome.exit_code, EXIT_NOT_CERTIFIED)
    if outcome.campaign is not None and outcome.campaign.violations:
        _err("certify: SOUNDNESS FAILURE: a simulation broke the certificate; this is a bug in certify. "
             + "; ".join(f"{r.spec.label}: {v}" for r, v in outcome.campaign.violations[:3]))
    if staging is not None:
        report = render_markdown(cert)
        staging.write_text("certificate.json", dumps(cert))
        staging.write_text("report.md", report)
        staging.write_text("report.html", render_html(html_data(cert)))  # from the certificate alone
        if outcome.campaign is not None:
            from .simulation.recording import write_recording

            write_recording(str(staging.path("simulation.rrd")), outcome.campaign, outcome.arm, report)
            if outcome.campaign.violations:
                staging.write_text("counterexample.json", dumps(_counterexample(outcome, path)))
        written = staging.commit()
        if "counterexample.json" in staging.written:
            saved = staging.target / "counterexample.json"
            _err(f"certify: counterexample saved; replay it with: certify replay {saved}")
        say(Event("", "wrote " + ", ".join(str(w) for w in written)))
    if args.summary:
        _print_lines(render_summary(cert))
    else:
        for line in _summary(cert):
            _print(line)
    if rows is not None:
        from .report.regression import markdown_table

        bad = sum(r.regressed for r in rows)
        _print(f"against the baseline {cert['regression']['baseline']}: {len(rows)} quantities, {bad} "
               f"regressed beyond {100 * args.baseline_tol:.3g} %")
        _print_lines(markdown_table(rows, args.baseline_tol))
    say(Event("", f"done in {time.perf_counter() - t0:.1f} s"))
    return code, cert, rows


def _terminate(signum, frame) -> None:
    """SIGTERM ends a run as Ctrl-C does: one line, exit 3, nothing half-written."""
    raise KeyboardInterrupt


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``certify`` console script; returns the exit code."""
    argv = sys.argv[1:] if argv is None else argv
    import threading

    # signal handlers live in the main thread only
    main_thread = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGTERM, _terminate) if main_thread else None
    try:
        return _run(argv)
    except SpecError as exc:
        _err(f"certify: invalid spec: {exc}")
        return EXIT_SPEC
    except UsageError as exc:
        _err(f"certify: error: {exc}")
        return EXIT_SPEC
    except CertifyError as exc:
        _err(f"certify: {exc.slug}: {exc}")
        return EXIT_INTERNAL
    except KeyboardInterrupt:
        _err("certify: interrupted")
        return EXIT_INTERNAL
    except Exception as exc:  # a bug: say so plainly; the traceback only on request
        if os.environ.get("CERTIFY_DEBUG"):
            raise
        _err(f"certify: internal error: {exc.__class__.__name__}: {exc} "
             "(set CERTIFY_DEBUG=1 for a traceback)")
        return EXIT_INTERNAL
    finally:
        if main_thread:
            signal.signal(signal.SIGTERM, previous)


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
