"""Run the corpus outside pytest and print one line per case: what went wrong, or `pass`.

    python -m tests.hostile.report                  # every case
    python -m tests.hostile.report --ids a b c      # some of them
    python -m tests.hostile.report --failing-only --markdown

Honours CERTIFY_CORPUS_PYTHONPATH (run another tree), CERTIFY_CORPUS_JOBS and CERTIFY_CORPUS_BOUND_SCALE.
"""

from __future__ import annotations

import argparse
import shutil
import sys
import tempfile
import time
from collections import Counter, defaultdict
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from tests.hostile import runner
from tests.hostile.cases import CASES


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m tests.hostile.report")
    p.add_argument("--ids", nargs="*")
    p.add_argument("--failing-only", action="store_true")
    p.add_argument("--markdown", action="store_true")
    p.add_argument("--verbose", action="store_true", help="the full explanation of each failing case")
    args = p.parse_args(argv)
    cases = [c for c in CASES if not args.ids or c.id in args.ids]
    base = Path(tempfile.mkdtemp(prefix="hostile-report-"))
    t0 = time.monotonic()
    rows = []
    try:
        with ThreadPoolExecutor(runner.jobs()) as pool:
            futures = {c.id: pool.submit(runner.run_case, c, base) for c in runner.order(cases)}
            for c in cases:
                r = futures[c.id].result()
                bad = runner.failures(r)
                rows.append((c, r, bad, runner.classify(r, bad)))
                if args.verbose and bad:
                    print(runner.explain(r, bad), file=sys.stderr)
                runner.cleanup(r)
    finally:
        runner.kill_all()
        shutil.rmtree(base, ignore_errors=True)
    wall = time.monotonic() - t0
    by_cat: dict[str, list] = defaultdict(list)
    for row in rows:
        by_cat[row[0].category].append(row)
    total = Counter(c.category for c, *_ in rows)
    failed = Counter(c.category for c, _, bad, _ in rows if bad)
    print(f"{len(rows)} cases, {sum(failed.values())} failing, {wall:.0f} s wall clock")
    for cat in ("spec", "args", "out", "replay", "signal"):
        if cat not in total:
            continue
        print(f"\n{'### ' if args.markdown else ''}{cat}: {failed[cat]} of {total[cat]} failing")
        for c, r, bad, why in by_cat[cat]:
            if bad or not args.failing_only:
                line = f"{c.id}: {why}  [{r.elapsed:.1f} s]"
                print(f"- `{c.id}`: {why}" if args.markdown else line)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
