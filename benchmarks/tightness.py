"""Benchmark: how tight the committed certificates are against what their campaigns saw (issue 13's measure).

For every committed certificate in reports/ (or the certificate.json files given): the certified ultimate
bound on ||E|| over the largest ||E|| of the runs from y(0) = 0 (the conservatism ratio; target at most 3 on
the planar problems), the certified torque bound over the largest torque any run applied, per joint (target
at most 5, only where torque limits were given, since only then is a torque bound certified), the chosen
alpha, and the ultimate bound against the tracking requirement. No
computation: the numbers are the certificates' own, so this prints the state of the committed reports, and
`python -m certify.regenerate` (or certify runs into a folder given here) measures a change.

With ``--against REV`` (a git revision, e.g. the commit before a change to the proof), each row also gives
the committed certificate of the same problem at REV, so a change is measured before and after in one run.

Usage: python benchmarks/tightness.py [--against REV] [CERT.json ...]
"""

from __future__ import annotations

import argparse
import json
import subprocess
from pathlib import Path

from certify.report.wording import required_tracking_error

ROOT = Path(__file__).resolve().parents[1]


def _fmt(x: float | None, digits: int = 3) -> str:
    return "—" if x is None else f"{x:.{digits}g}"


def row(cert: dict) -> dict:
    sim, t1 = cert["simulation"], cert.get("theorem1") or {}
    bound, seen = sim.get("torque_bound"), sim.get("max_abs_torque")
    torque = None
    if bound and seen:
        torque = [b / s if s else None for b, s in zip(bound, seen, strict=True)]
    return {
        "name": cert["name"],
        "verdict": cert["verdict"],
        "alpha": (cert.get("controller") or {}).get("alpha"),
        "ultimate_E": t1.get("ultimate_bound_E"),
        "worst_E": sim.get("worst_E_from_rest"),
        "conservatism": sim.get("conservatism_ratio"),
        "torque_ratio": torque,
        "required_E": required_tracking_error(cert),
    }


def _at(rev: str, name: str) -> dict | None:
    """reports/NAME/certificate.json as committed at ``rev`` (None where it did not exist)."""
    got = subprocess.run(["git", "show", f"{rev}:reports/{name}/certificate.json"], cwd=ROOT,
                         capture_output=True, text=True)
    return json.loads(got.stdout) if got.returncode == 0 else None


def _against(paths: list[Path], rev: str) -> int:
    print(f"{'problem':22} {'ult ||E|| then':>14} {'now':>9} {'ratio then':>10} {'now':>6}  "
          "torque bound / largest torque, then -> now")
    for p in paths:
        now = row(json.loads(p.read_text(encoding="utf-8")))
        old_cert = _at(rev, now["name"])
        then = row(old_cert) if old_cert else {k: None for k in now}
        tq = " -> ".join("—" if r["torque_ratio"] is None else ", ".join(_fmt(x) for x in r["torque_ratio"])
                         for r in (then, now))
        print(f"{now['name']:22} {_fmt(then['ultimate_E']):>14} {_fmt(now['ultimate_E']):>9} "
              f"{_fmt(then['conservatism']):>10} {_fmt(now['conservatism']):>6}  {tq}")
    return 0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("certificates", nargs="*", type=Path)
    ap.add_argument("--against", metavar="REV",
                    help="also show the committed certificates at this git revision")
    args = ap.parse_args(argv)
    paths = args.certificates or sorted((ROOT / "reports").glob("*/certificate.json"))
    if args.against:
        return _against(paths, args.against)
    print(f"{'problem':22} {'verdict':14} {'alpha':>8} {'ult ||E||':>10} {'worst ||E||':>11} {'ratio':>6} "
          f"{'required':>8}  torque bound / largest torque, per joint")
    worst_planar = 0.0
    worst_torque: list[float] = []
    for p in paths:
        cert = json.loads(p.read_text(encoding="utf-8"))
        r = row(cert)
        tq = "—" if r["torque_ratio"] is None else ", ".join(_fmt(x) for x in r["torque_ratio"])
        print(f"{r['name']:22} {r['verdict']:14} {_fmt(r['alpha'], 4):>8} {_fmt(r['ultimate_E']):>10} "
              f"{_fmt(r['worst_E']):>11} {_fmt(r['conservatism']):>6} {_fmt(r['required_E']):>8}  {tq}")
        worst_torque += [x for x in r["torque_ratio"] or [] if x is not None]
        if cert["robot"]["kind"] == "planar" and r["conservatism"] is not None:
            worst_planar = max(worst_planar, r["conservatism"])
    print(f"\nlargest conservatism ratio on a planar problem: {worst_planar:.3g} (issue 13: at most 3)")
    if worst_torque:
        print(f"largest torque bound over the largest simulated torque: {max(worst_torque):.3g} "
              "(issue 13: at most 5)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
