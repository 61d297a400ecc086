"""Benchmark: points per second of `certify sweep` on 1 and on 2 Dask workers, in the same run.

A sweep of N points (default 20) over the load mass uncertainty of a shipped two-link problem (default
problems/slotine-li-2link.yaml), in fast mode, without the cache (every point computed): each worker count
gets a fresh local cluster whose workers have imported certify before the clock starts (a cluster's start
is printed apart), then the same points. Prints points/s for each and the ratio; on an otherwise idle
machine with 2 cores the ratio is close to 2 (the points are independent; what is left is the scheduler's
round trips and the last point's tail). Each line also says how many points ran at once on average (the
seconds of every point in its worker over the wall time: how well Dask keeps the workers busy, whatever
else the machine runs) and the load average, since other work on the cores slows each point down and the
ratio with it.

Usage: python benchmarks/sweep.py [--points N] [--problem problems/X.yaml] [--full]
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from decimal import Decimal
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))  # the working tree's certify, not an installed copy


def _warm() -> None:
    """Imported in each worker before the clock starts (what the first point would otherwise pay)."""
    import certify.certificate  # noqa: F401
    import certify.pipeline  # noqa: F401


def _sweep_file(folder: Path, problem: Path, n: int, fast: bool) -> Path:
    values = ", ".join(str(Decimal(i + 1) * Decimal("0.5") / n) for i in range(n))  # 0.5/n ... 0.5
    path = folder / "bench.yaml"
    path.write_text(f"base: {problem.resolve()}\ngrid:\n  robot.links[1].mass.rel: [{values}]\n"
                    f"options: {{fast: {'true' if fast else 'false'}}}\n")
    return path


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=20)
    ap.add_argument("--problem", default=str(ROOT / "problems" / "slotine-li-2link.yaml"))
    ap.add_argument("--full", action="store_true", help="full rigor instead of --fast (much longer)")
    args = ap.parse_args()
    from certify.sweep import connect, load_sweep, plan, run_points

    with tempfile.TemporaryDirectory() as tmp:
        sweep = load_sweep(_sweep_file(Path(tmp), Path(args.problem), args.points, not args.full))
        points = plan(sweep)
        rates = {}
        for workers in (1, 2):
            t = time.perf_counter()
            with connect(workers=workers) as client:
                client.run(_warm)
                started = time.perf_counter() - t
                t = time.perf_counter()
                run = run_points(points, client, None)
                wall = time.perf_counter() - t
            assert run.failed == 0, [r.reason for r in run.results if r.status != "ok"]
            rates[workers] = len(points.points) / wall
            busy = sum(r.seconds for r in run.results)
            plural = "s" if workers > 1 else " "
            print(f"{workers} worker{plural}: {len(points.points)} points in {wall:7.1f} s "
                  f"= {rates[workers]:.3f} points/s; a point {busy / len(run.results):.1f} s in its worker, "
                  f"{busy / wall:.2f} points at once on average; cluster started and warmed in "
                  f"{started:.1f} s; load average {os.getloadavg()[0]:.1f}", flush=True)
    print(f"ratio 2 workers / 1 worker: {rates[2] / rates[1]:.2f}  ({Path(args.problem).name}, "
          f"{'full rigor' if args.full else '--fast'})")


if __name__ == "__main__":
    main()
