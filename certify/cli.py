"""The command line (SPEC.md section 3): the only place that parses argv, prints, and picks exit codes.

    certify SPEC.yaml [--out DIR] [--fast]    prove (synthesizing gains if the spec has none), write DIR
    certify check SPEC.yaml [--out DIR]       CI gate: the spec's own gains and requirements; files only with --out

Exit codes: 0 certified and every requirement met; 1 ran but not certified, only estimated, or a
requirement not met; 2 invalid or unreadable spec; 3 internal or solver failure (undecided).
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import tempfile
import time
from pathlib import Path

from . import __version__
from .errors import CertifyError, SpecError

__all__ = ["main"]

EXIT_OK, EXIT_NOT_CERTIFIED, EXIT_SPEC, EXIT_INTERNAL = 0, 1, 2, 3


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # usage errors are exit 2 like a bad spec, with no traceback
        self.print_usage(sys.stderr)
        print(f"certify: error: {message}", file=sys.stderr)
        raise SystemExit(EXIT_SPEC)


def _parser(check: bool) -> argparse.ArgumentParser:
    p = _Parser(
        prog="certify check" if check else "certify",
        description=(
            "Verify a spec's own gains and requirements (for CI)."
            if check
            else "Certify a robot tracking controller: constants, gains, Theorems 1 and 2, baseline of [6]."
        ),
        epilog="exit codes: 0 certified and requirements met; 1 not certified, estimated only, or a requirement "
        "not met; 2 invalid spec; 3 internal or solver failure. Use 'certify check SPEC' in CI.",
    )
    p.add_argument("spec", help="the robot spec (YAML)")
    p.add_argument("--out", metavar="DIR", help="output folder" + ("" if check else " (default reports/NAME/)"))
    p.add_argument("--fast", action="store_true", help="sampled constants with a small budget: an estimate, never a proof")
    p.add_argument("--tol", type=_open_unit, default=0.01, metavar="T",
                   help="branch and bound stops when bound/sampled - 1 <= T for every constant (default 0.01)")
    p.add_argument("--budget", type=_positive, default=45.0, metavar="S",
                   help="seconds of branch and bound per constant at most (default 45); the bound is valid "
                        "either way, the report shows the gap reached")
    p.add_argument("--quiet", "-q", action="store_true", help="no progress lines on stderr")
    p.add_argument("--summary", action="store_true",
                   help="print a short Markdown summary (for a CI log or a pull-request comment) instead of the usual lines")
    p.add_argument("--version", action="version", version=f"certify {__version__}")
    return p


def _number(text: str, ok, expected: str) -> float:
    try:
        x = float(text)
    except ValueError:
        x = math.nan
    if not (math.isfinite(x) and ok(x)):
        raise argparse.ArgumentTypeError(f"expected {expected}, got {text!r}")  # usage error: exit 2
    return x


def _open_unit(text: str) -> float:
    """--tol: a relative gap strictly between 0 and 1."""
    return _number(text, lambda x: 0 < x < 1, "a relative gap with 0 < T < 1 (0.01 is 1 %)")


def _positive(text: str) -> float:
    """--budget: seconds, > 0."""
    return _number(text, lambda x: x > 0, "a number of seconds > 0")


def _progress(stream):
    """Progress lines; on a terminal, repeated "stage: k/N" lines of one stage redraw in place as a bar."""
    tty = stream.isatty()
    state = {"open": False}

    def say(msg: str) -> None:
        import re

        m = re.fullmatch(r"(.*?): (\d+)/(\d+) (.*)", msg) if tty else None
        if m:
            k, total = int(m.group(2)), int(m.group(3))
            width = 30
            bar = "#" * (width * k // max(total, 1))
            stream.write(f"\r[certify] {m.group(1)}: [{bar:<{width}}] {k}/{total} {m.group(4)}")
            state["open"] = k < total
            if not state["open"]:
                stream.write("\n")
        else:
            if state["open"]:
                stream.write("\n")
                state["open"] = False
            stream.write(f"[certify] {msg}\n")
        stream.flush()

    return say


def _write_atomic(path: Path, text: str) -> None:
    """Write to a temporary file beside ``path`` and rename, so a failed run leaves no half file."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def _summary(cert: dict) -> list[str]:
    t1, t2 = cert.get("theorem1") or {}, cert.get("theorem2") or {}
    ctrl = cert.get("controller")
    lines = [f"{cert['name']}: {cert['verdict'].upper().replace('_', ' ')} — {cert['reason']}"]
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
    """Everything needed to replay the first violated run."""
    run_, what = outcome.campaign.violations[0]
    b = outcome.campaign.bounds  # what the run was held to
    return {
        "schema": "certify/counterexample/v1",
        "spec": str(Path(spec_path).resolve()),
        "spec_sha256": outcome.spec.sha256,
        "run": run_.spec.label,
        "violation": what,
        "theta": [float(x) for x in run_.spec.theta],
        "theta_names": list(outcome.arm.box.names),
        "y0": [float(x) for x in run_.spec.y0],
        "adversarial_friction": run_.spec.adversarial,
        "controller": {"alpha": b.alpha, "Kp": b.Kp.tolist(), "Kv": b.Kv.tolist()},
        "bounds": {"lambda_L": b.lambda_L, "lambda_U": b.lambda_U, "r1": b.r1, "ultimate_bound_E": b.ultimate_E,
                   "rest_time": b.rest_time, "torque": list(b.torque) if b.torque is not None else None},
    }


def _replay(argv: list[str]) -> int:
    """``certify replay COUNTEREXAMPLE.json``: simulate the saved run again and report what it violates."""
    import json

    import numpy as np

    p = _Parser(prog="certify replay", description="Replay a saved counterexample run.")
    p.add_argument("counterexample")
    args = p.parse_args(argv)
    try:
        cx = json.loads(Path(args.counterexample).read_text())
        spec_path = cx["spec"]
    except (OSError, ValueError, KeyError) as exc:
        raise SpecError(args.counterexample, "", f"not a certify counterexample file ({exc})") from None
    from .model import PlanarArm, desired_trajectory, parameter_box
    from .simulation.campaign import Bounds, RunSpec, simulate
    from .spec import load_spec

    spec = load_spec(spec_path)
    arm = PlanarArm(parameter_box(spec.robot))
    traj = desired_trajectory(spec.trajectory, spec.robot.n)
    c, b = cx["controller"], cx["bounds"]
    bounds = Bounds(c["alpha"], np.array(c["Kp"]), np.array(c["Kv"]), b["lambda_L"], b["lambda_U"], b["r1"],
                    b["ultimate_bound_E"], b["rest_time"], tuple(b["torque"]) if b.get("torque") else None)
    fr = spec.robot.friction
    r = simulate(RunSpec(cx["run"], np.array(cx["theta"]), np.array(cx["y0"]), cx["adversarial_friction"]), arm, traj,
                 bounds, spec.simulation.duration, np.array(fr.coulomb, float), float(fr.disturbance),
                 spec.controller.gravity_at_goal == "measured")
    for v in r.violations:
        print(f"{cx['run']}: {v}")
    if not r.violations:
        print(f"{cx['run']}: no violation reproduced (max ||y||/envelope = {r.ratio:.4g})")
    return EXIT_NOT_CERTIFIED if r.violations else EXIT_OK


def _run(argv: list[str]) -> int:
    if argv and argv[0] == "replay":
        return _replay(argv[1:])
    check = bool(argv) and argv[0] == "check"
    args = _parser(check).parse_args(argv[1:] if check else argv)
    say = (lambda _m: None) if args.quiet else _progress(sys.stderr)

    # imported here so that `certify --help` answers at once
    from .bounds.rigorous import BBSettings
    from .certificate import certificate, dumps
    from .pipeline import run
    from .report import html_data, render_html, render_markdown, render_summary
    from .spec import load_spec

    t0 = time.perf_counter()
    spec = load_spec(args.spec)
    say(f"spec {args.spec}: {spec.robot.n}-link {spec.robot.kind} arm '{spec.name}'")
    settings = BBSettings(tol=args.tol, max_seconds=args.budget)
    outcome = run(spec, fast=args.fast, progress=say, settings=settings)
    import shlex

    cert = certificate(outcome, command=" ".join(shlex.quote(a) for a in ["certify", *argv]))
    out_dir = Path(args.out) if args.out else (None if check else Path("reports") / spec.name)
    if outcome.campaign is not None and outcome.campaign.violations:
        print("certify: SOUNDNESS FAILURE: a simulation broke the certificate; this is a bug in certify. "
              + "; ".join(f"{r.spec.label}: {v}" for r, v in outcome.campaign.violations[:3]), file=sys.stderr)
    if out_dir is not None:
        report = render_markdown(cert)
        _write_atomic(out_dir / "certificate.json", dumps(cert))
        _write_atomic(out_dir / "report.md", report)
        _write_atomic(out_dir / "report.html", render_html(html_data(cert, outcome)))
        written = ["certificate.json", "report.md", "report.html"]
        if outcome.campaign is not None:
            from .simulation.recording import write_recording

            tmp = out_dir / ".simulation.rrd.tmp"
            write_recording(str(tmp), outcome.campaign, outcome.arm, report)
            os.replace(tmp, out_dir / "simulation.rrd")
            written.append("simulation.rrd")
            if outcome.campaign.violations:
                _write_atomic(out_dir / "counterexample.json", dumps(_counterexample(outcome, args.spec)))
                written.append("counterexample.json")
                print(f"certify: counterexample saved; replay it with: certify replay {out_dir / 'counterexample.json'}",
                      file=sys.stderr)
        say(f"wrote {', '.join(str(out_dir / w) for w in written)}")
    if args.summary:
        print(render_summary(cert), end="")
    else:
        for line in _summary(cert):
            print(line)
    say(f"done in {time.perf_counter() - t0:.1f} s")
    return outcome.exit_code


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``certify`` console script; returns the exit code."""
    argv = sys.argv[1:] if argv is None else argv
    try:
        return _run(argv)
    except SpecError as exc:
        print(f"certify: invalid spec: {exc}", file=sys.stderr)
        return EXIT_SPEC
    except CertifyError as exc:
        print(f"certify: {exc.slug}: {exc}", file=sys.stderr)
        return EXIT_INTERNAL
    except KeyboardInterrupt:
        print("certify: interrupted", file=sys.stderr)
        return EXIT_INTERNAL
    except Exception as exc:  # a bug: say so plainly; the traceback only on request
        if os.environ.get("CERTIFY_DEBUG"):
            raise
        print(
            f"certify: internal error: {exc.__class__.__name__}: {exc} (set CERTIFY_DEBUG=1 for a traceback)",
            file=sys.stderr,
        )
        return EXIT_INTERNAL


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
