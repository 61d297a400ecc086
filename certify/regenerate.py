"""Regenerate the committed reports of every shipped problem: ``python -m certify.regenerate``.

Runs ``certify problems/NAME.yaml --out reports/NAME`` for each problem (the full path: rigorous constants,
synthesis, theorems, simulation). `scrub` removes what legitimately changes from run to run (timings,
versions, absolute paths), so a test can tell a stale report from a fresh one.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

__all__ = ["ROOT", "scrub", "main"]

ROOT = Path(__file__).resolve().parents[1]

def scrub(text: str) -> str:
    """Text of a report with timings, versions and absolute paths replaced by placeholders."""
    import json

    try:
        data = json.loads(text)
    except ValueError:
        data = None
    if isinstance(data, dict):  # certificate.json: drop the volatile keys structurally
        for k in ("timings_s", "versions", "tool_version", "spec_file", "command"):
            data.pop(k, None)
        if isinstance(data.get("simulation"), dict):
            data["simulation"].pop("seconds", None)
        text = json.dumps(data, indent=2, sort_keys=True)
    text = re.sub(
        r"(certify|numpy|scipy|cvxpy|clarabel|crival|crlin|PyYAML|python|rerun)[ -][0-9][0-9.a-z+]*",
        r"\1 <v>",
        text,
    )
    text = text.replace(str(ROOT), "<root>")
    text = re.sub(r"command: (`|<code>)[^`<]*(`|</code>)", r"command: \1<cmd>\2", text)  # how it was invoked
    text = re.sub(r"\d+\.\d+ s\b", "<t> s", text)  # branch-and-bound seconds in method strings
    return text


def main(argv: list[str] | None = None) -> int:
    import os

    from .cli import main as certify

    names = argv if argv else [p.stem for p in sorted((ROOT / "problems").glob("*.yaml"))]
    worst = 0
    here = os.getcwd()
    os.chdir(ROOT)  # relative paths in the committed reports, as a user in the repository would type them
    try:
        for name in names:
            code = certify([f"problems/{name}.yaml", "--quiet", "--out", f"reports/{name}"])
            print(f"{name}: exit {code}")
            worst = max(worst, code)
    finally:
        os.chdir(here)
    return worst


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
