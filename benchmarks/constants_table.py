"""Benchmark: every constant of every shipped problem (sampled value, rigorous bound, gap, boxes the branch
and bound evaluated, why it stopped, time), and the interval dynamics' throughput against python-flint (arb)
evaluating the same enclosures, in the same run.

Last, the three-link problem's enclosures with the search's batches in one process and in two, as a ratio.

The "vertices" column is the constant's parameter vertex axis and the number of length vertices it is
made of (docs/parameters.md): parameters are never split, joint boxes are ("boxes").

The budget is work, boxes per constant (`BBSettings.max_boxes`, the CLI's --budget); the "boxes" column is
what each constant needed to reach the tolerance (or the budget, when "stopped" says so): the measurement
the default budget was chosen from.

Usage: python benchmarks/constants_table.py [--budget BOXES] [--boxes N] [--only PROBLEM] [--spec FILE ...]
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import ival
import numpy as np
from flint import arb

from certify.bounds import Budget, estimate_constants, operating_set
from certify.bounds.rigorous import BBSettings, rigorous_constants
from certify.model import desired_trajectory, manipulator_for
from certify.model.planar.regressor import Backend, M_coefficients, angle_tables, dM_coefficients
from certify.spec import load_spec

ROOT = Path(__file__).resolve().parents[1]
IV = Backend(ival.cos, ival.sin, lambda x: ival.Interval(float(x), float(x)))
ARB = Backend(lambda x: x.cos(), lambda x: x.sin(), lambda x: arb(x))


def constants_table(budget: int | None, only: str | None = None, specs: list[str] | None = None) -> None:
    print(f"{'problem':18s} {'constant':10s} {'sampled':>12s} {'bound':>12s} {'gap %':>8s} {'boxes':>8s} "
          f"{'stopped':>10s} {'time s':>7s} {'vertices':>16s}")
    paths = [Path(p) for p in specs] if specs else sorted((ROOT / "problems").glob("*.yaml"))
    for path in paths:
        if only is not None and path.stem != only:
            continue
        spec = load_spec(path)
        arm = manipulator_for(spec.robot)
        tr = desired_trajectory(spec.trajectory, spec.robot.n)
        op = operating_set(spec.robot, tr)
        t = time.perf_counter()
        sampled = estimate_constants(spec, arm, tr, op, budget=Budget())
        t_s = time.perf_counter() - t
        t = time.perf_counter()
        settings = BBSettings.default_for(spec.robot.n) if budget is None else BBSettings(max_boxes=budget)
        rig, stats = rigorous_constants(spec, arm, tr, op, sampled, settings=settings)
        t_r = time.perf_counter() - t
        enc = arm.enclosures()
        axis = {"m1": "M", "m2": "M", "m3": "M", "c_u": "Vm", "c_u_prime": "Vm", "g_u": "G", "L_g": "G"}
        rows = list(rig.named().items())
        rows += [
            (f"{k} {i + 1}", b) for k, bs in rig.feedforward.items() if k != "Fd_k" for i, b in enumerate(bs)
        ]
        for name, b in rows:
            gap = (1 - b.bound / b.sampled if name == "m1" else b.bound / b.sampled - 1) if b.sampled else 0.0
            st = stats.get(name.replace("_row", " row"))
            key = axis.get(name)
            # joint boxes are split; parameters are taken at the vertices of their polytopes (never split,
            # docs/parameters.md): the vertex axis, and the length vertices it is made of
            verts = f"{enc.vertex_counts[key]} ({enc.vertex_blocks[key]} l)" if key else "-"
            print(f"{spec.name:18s} {name:10s} {b.sampled:12.6g} {b.bound:12.6g} {100 * gap:8.3f} "
                  f"{st.boxes if st else '-':>8} {st.stopped if st else '-':>10} "
                  f"{st.seconds if st else 0.0:7.2f} {verts:>16s}")
        print(f"{spec.name:18s} sampling {t_s:.1f} s, rigorous {t_r:.1f} s")


def throughput(boxes: int) -> None:
    """M and dM regressor enclosures over random 3-link joint boxes: ival (vectorized) against arb."""
    rng = np.random.default_rng(0)
    n = 3
    lo = rng.uniform(-3, 3, (boxes, n))
    hi = lo + rng.uniform(0, 0.2, (boxes, n))
    L = [0.4, 0.35, 0.25]
    t = time.perf_counter()
    q = [ival.Interval(lo[:, i].copy(), hi[:, i].copy()) for i in range(n)]
    Liv = [ival.Interval(x, x) for x in L]  # scalars, as in certify.model.planar.intervals
    C, S = angle_tables(q, IV)
    M_coefficients(C, S, Liv, IV)
    dM_coefficients(C, S, Liv, IV)
    t_iv = time.perf_counter() - t
    m = max(boxes // 100, 20)  # arb is slow: time a subset and scale
    t = time.perf_counter()
    for r in range(m):
        qa = [arb(lo[r, i]).union(arb(hi[r, i])) for i in range(n)]
        Ca, Sa = angle_tables(qa, ARB)
        La = [arb(x) for x in L]
        M_coefficients(Ca, Sa, La, ARB)
        dM_coefficients(Ca, Sa, La, ARB)
    t_arb = (time.perf_counter() - t) / m * boxes
    print(f"\ninterval dynamics (M and dM regressors of a 3-link arm), {boxes} boxes:")
    print(f"  ival (crival, vectorized): {boxes / t_iv:12.0f} boxes/s")
    print(f"  python-flint arb (loop):   {boxes / t_arb:12.0f} boxes/s  (timed on {m} boxes)")
    print(f"  ratio ival / arb:          {t_arb / t_iv:12.1f} x")


def parallel(problem: str, budget: int | None) -> None:
    """The same enclosures with the branch and bound's batches evaluated in 1 and in 2 processes."""
    spec = load_spec(ROOT / "problems" / f"{problem}.yaml")
    arm = manipulator_for(spec.robot)
    tr = desired_trajectory(spec.trajectory, spec.robot.n)
    op = operating_set(spec.robot, tr)
    sampled = estimate_constants(spec, arm, tr, op, budget=Budget())
    times = {}
    for w in (1, 2):
        t = time.perf_counter()
        rig, _ = rigorous_constants(
            spec, arm, tr, op, sampled,
            settings=BBSettings.default_for(spec.robot.n, workers=w) if budget is None
            else BBSettings(max_boxes=budget, workers=w)
        )
        times[w] = time.perf_counter() - t
    print(f"\nrigorous constants of {problem}: 1 process {times[1]:.1f} s, 2 processes {times[2]:.1f} s, "
          f"ratio {times[1] / times[2]:.2f} x (c_u gap {100 * (rig.c_u.bound / rig.c_u.sampled - 1):.3f} %)")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--budget", type=int, default=None,
                    help="branch-and-bound boxes per constant (as the CLI's --budget; default as the CLI's)")
    ap.add_argument("--boxes", type=int, default=20_000, help="boxes of the throughput comparison")
    ap.add_argument("--only", default=None, help="one problem (file stem) of the table; skips the rest")
    ap.add_argument("--spec", action="append", default=None,
                    help="a spec file instead of the shipped problems (repeatable; skips the rest), e.g. "
                         "benchmarks/arms/three-com-length.yaml")
    args = ap.parse_args()
    constants_table(args.budget, args.only, args.spec)
    if args.only is None and args.spec is None:
        throughput(args.boxes)
        parallel("planar3-coulomb", args.budget)


if __name__ == "__main__":
    main()
