"""Benchmark: the simulation campaign of every shipped problem (runs, seconds, confirmed, conservatism ratio)
and its throughput against one `scipy.integrate.solve_ivp` run at a time with the same plant and
tolerances, measured in the same script, as a ratio.

Usage: python benchmarks/simulation_campaign.py [--baseline-runs N]
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from certify.pipeline import run
from certify.simulation.campaign import Bounds, ClosedLoop, _plan, run_campaign, simulate
from certify.spec import load_spec

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--baseline-runs", type=int, default=6, help="runs timed one at a time, in this process")
    args = ap.parse_args()
    print(f"{'problem':18s} {'runs':>5s} {'sim s':>7s} {'runs/s':>7s} {'1-at-a-time runs/s':>19s} "
          f"{'ratio':>6s} {'confirmed':>9s} {'ult. ||E||':>10s} {'worst ||E||':>11s} {'conservatism':>12s}")
    for path in sorted((ROOT / "problems").glob("*.yaml")):
        spec = load_spec(path)
        out = run(spec, fast=True, simulate=False)  # the design; its numbers come from sampled constants
        t1, d = out.theorem1, out.design
        rest = out.trajectory.rest_time if out.theorem2.holds else None
        b = Bounds.of(d, t1, rest)
        t = time.perf_counter()
        c = run_campaign(spec, out.arm, out.trajectory, b)
        sim = time.perf_counter() - t
        plan = _plan(spec, out.arm, np.random.default_rng(0))[: args.baseline_runs]
        t = time.perf_counter()
        loop = ClosedLoop.of(spec, out.arm, out.trajectory, b)
        for r in plan:
            simulate(loop, r)
        one = len(plan) / (time.perf_counter() - t)
        rate = len(c.runs) / sim
        worst = c.worst_E_inside
        cons = t1.ultimate_E / worst if worst else float("nan")
        print(f"{spec.name:18s} {len(c.runs):5d} {sim:7.1f} {rate:7.2f} {one:19.2f} {rate / one:6.2f} "
              f"{str(c.confirmed):>9s} {t1.ultimate_E:10.4g} {worst:11.4g} {cons:12.3g}")


if __name__ == "__main__":
    main()
