"""Benchmark: wall time of `certify --fast` (the design-iteration loop) on each shipped problem.

Runs each problem in a fresh process (import time included, as a user sees it) and, as the baseline in the
same run, the cost of importing the package alone; prints a table. Usage: python benchmarks/fast_run.py [N]
"""

from __future__ import annotations

import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _time(args: list[str], repeat: int) -> float:
    times = []
    for _ in range(repeat):
        with tempfile.TemporaryDirectory() as out:
            t = time.perf_counter()
            subprocess.run([sys.executable, *args, "--out", out] if "-m" in args else [sys.executable, *args],
                           cwd=ROOT, capture_output=True, check=False)
            times.append(time.perf_counter() - t)
    return statistics.median(times)


def main() -> None:
    repeat = int(sys.argv[1]) if len(sys.argv) > 1 else 3
    base = _time(["-c", "import certify.pipeline, certify.certificate"], repeat)
    print(f"baseline: import certify.pipeline  {base:6.2f} s  (median of {repeat})")
    print(f"{'problem':24s} {'--fast (s)':>10s} {'full (s)':>10s} {'fast/import':>12s}")
    for p in sorted((ROOT / "problems").glob("*.yaml")):
        fast = _time(["-m", "certify", str(p), "--fast", "--quiet"], repeat)
        full = _time(["-m", "certify", str(p), "--quiet"], 1)
        print(f"{p.stem:24s} {fast:10.2f} {full:10.2f} {fast / base:12.1f}")


if __name__ == "__main__":
    main()
