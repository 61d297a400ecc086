"""Benchmark: the batched simulation campaign of every shipped problem against plain solve_ivp, as a ratio.

What is compared, per problem, in one process:
- campaign runs/s: ``run_campaign`` as the pipeline runs it (its planned runs and its adversarial search,
  128 runs in 4 rounds, on its 2 worker processes, batched: `certify.simulation.batched`), every check of
  every run included, divided into its number of runs;
- plain runs/s: one ``scipy.integrate.solve_ivp(method="BDF", rtol=1e-6, atol=1e-9)`` of the same closed
  loop (the same Pinocchio plant `TruePlant` at the run's true parameters, the same controller
  `control_torque`, the same adversarial friction) with nothing else in it (no checks, no sampling, no work
  cap), one run at a time in this process, over ``--baseline-runs`` of the campaign's own runs (evenly
  spaced among them). The tolerances are the campaign's own per run: atol 1e-9 as well as rtol 1e-6.
- ratio: campaign runs/s / plain runs/s.

Each side is timed ``--repeat`` times and its best time kept (timeit's rule: the fastest run is the one the
machine disturbed least; the campaign's two workers suffer more from a busy neighbour than one process).

The design each campaign confirms comes from ``certify.pipeline.run(spec, fast=True, simulate=False)`` (not
timed). ``fell back``: runs whose batch passed its work and which were integrated alone.

Usage: python benchmarks/simulation_campaign.py [--problems NAME ...] [--baseline-runs N] [--repeat N]
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

from certify.model.controller import control_torque
from certify.pipeline import run
from certify.simulation.campaign import EPS_SIGN, Bounds, ClosedLoop, RunSpec, run_campaign
from certify.simulation.plant import TruePlant
from certify.spec import load_spec

ROOT = Path(__file__).resolve().parents[1]


def plain(loop: ClosedLoop, r: RunSpec):
    """One run of the closed loop by solve_ivp, nothing else in it."""
    arm, traj, b, n = loop.arm, loop.trajectory, loop.bounds, loop.arm.n
    plant = TruePlant(arm, r.theta)
    offset = 0.0
    if loop.gravity_measured and traj.goal is not None:
        offset = plant.gravity(traj.goal) - arm.G(traj.goal, arm.theta_k)

    def rhs(t, x):
        q, qd = x[:n], x[n:]
        q_d, v_d, a_d = traj.q(t)[0], traj.qd(t)[0], traj.qdd(t)[0]
        T = control_torque(arm, b.alpha, b.Kp, b.Kv, q, qd, q_d, v_d, a_d, offset)
        E = q_d - q
        S = (v_d - qd) + b.alpha * E
        extra = np.zeros(n)
        if r.adversarial:
            extra = loop.coulomb * np.tanh(S / EPS_SIGN) + loop.disturbance * S / np.sqrt(S @ S + EPS_SIGN**2)
        return np.concatenate([qd, plant.qdd(q, qd, T, extra)])

    E0, S0 = r.y0[:n], r.y0[n:]
    x0 = np.concatenate([traj.q(0.0)[0] - E0, traj.qd(0.0)[0] - (S0 - b.alpha * E0)])
    return solve_ivp(rhs, (0.0, loop.duration), x0, method="BDF", rtol=1e-6, atol=1e-9)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--problems", nargs="+", metavar="NAME", help="shipped problems (default: all)")
    ap.add_argument("--baseline-runs", type=int, default=8, help="plain runs timed one at a time")
    ap.add_argument("--repeat", type=int, default=3, help="times each side is timed (the best is kept)")
    args = ap.parse_args()
    paths = sorted((ROOT / "problems").glob("*.yaml"))
    if args.problems:
        paths = [ROOT / "problems" / f"{p.removesuffix('.yaml')}.yaml" for p in args.problems]
    print(__doc__.split("Usage:")[0].strip(), "\n")
    print(f"{'problem':18s} {'runs':>5s} {'campaign s':>10s} {'campaign runs/s':>15s} {'plain runs/s':>12s} "
          f"{'ratio':>6s} {'fell back':>9s} {'confirmed':>9s} {'ult. ||E||':>10s} {'worst ||E||':>11s}")
    start = time.perf_counter()
    for path in paths:
        spec = load_spec(path)
        out = run(spec, fast=True, simulate=False)
        t1 = out.theorem1
        rest = out.trajectory.rest_time if out.theorem2.holds else None
        bounds = Bounds.of(out.design, t1, rest)
        sim, plain_s = np.inf, np.inf
        for _ in range(max(args.repeat, 1)):
            t = time.perf_counter()
            c = run_campaign(spec, out.arm, out.trajectory, bounds)
            sim = min(sim, time.perf_counter() - t)
        loop = ClosedLoop.of(spec, out.arm, out.trajectory, bounds)
        sample = [r.spec for r in c.runs[:: max(len(c.runs) // args.baseline_runs, 1)][: args.baseline_runs]]
        for _ in range(max(args.repeat, 1)):
            t = time.perf_counter()
            for r in sample:
                plain(loop, r)
            plain_s = min(plain_s, time.perf_counter() - t)
        one = len(sample) / plain_s
        rate = len(c.runs) / sim
        worst = c.worst_E_inside or float("nan")
        print(f"{spec.name:18s} {len(c.runs):5d} {sim:10.2f} {rate:15.2f} {one:12.3f} {rate / one:6.2f} "
              f"{sum(r.fell_back for r in c.runs):9d} {str(c.confirmed):>9s} {t1.ultimate_E:10.4g} "
              f"{worst:11.4g}", flush=True)
    print(f"\nbenchmark: {time.perf_counter() - start:.0f} s")


if __name__ == "__main__":
    main()
