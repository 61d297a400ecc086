"""The committed reports in reports/ are fresh: regenerate them with `python -m certify.regenerate`.

The quick checks (every run): each shipped problem has its reports; they were made from the spec as it is
now (sha256); report.md is what the current renderer makes of the committed certificate.json, whose robot
section is what the spec gives now. The full check (marked slow: it reruns every problem, about 65 minutes)
regenerates into a temporary folder and compares all three files, with timings and versions scrubbed: the
snapshot test of both report formats.
"""

from __future__ import annotations

import hashlib
import json
import shutil

import pytest

from certify.certificate import robot
from certify.regenerate import ROOT, scrub
from certify.report import render_markdown
from certify.spec import load_spec
from tests.conftest import PROBLEMS

HOW = "stale: run `python -m certify.regenerate` and commit reports/"


def _located(robot: dict) -> dict:
    """A robot section with a URDF's file as an absolute path (the committed one is relative to ROOT, where
    the regeneration runs)."""
    if "file" not in robot:
        return robot
    return {**robot, "file": str((ROOT / robot["file"]).resolve())}


@pytest.mark.parametrize("spec", PROBLEMS, ids=lambda p: p.stem)
def test_committed_reports_match_the_spec_and_the_renderer(spec):
    d = ROOT / "reports" / spec.stem
    for f in ("certificate.json", "report.md", "report.html"):
        assert (d / f).exists(), f"{d / f} missing; {HOW}"
    cert = json.loads((d / "certificate.json").read_text())
    assert cert["spec_sha256"] == hashlib.sha256(spec.read_bytes()).hexdigest(), f"{spec.name} changed; {HOW}"
    assert scrub(render_markdown(cert)) == scrub((d / "report.md").read_text()), f"report.md: {HOW}"
    assert _located(cert["robot"]) == _located(robot(load_spec(spec).robot)), f"robot section: {HOW}"
    assert f'class="verdict {cert["verdict"]}"' in (d / "report.html").read_text(), f"report.html: {HOW}"


@pytest.mark.slow
def test_regenerated_reports_equal_the_committed_ones(tmp_path):
    from certify import regenerate

    shutil.copytree(ROOT / "problems", tmp_path / "problems")
    old_root = regenerate.ROOT
    regenerate.ROOT = tmp_path
    try:
        assert regenerate.main() == 0
    finally:
        regenerate.ROOT = old_root
    for spec in PROBLEMS:
        for f in ("certificate.json", "report.md", "report.html"):
            fresh = scrub((tmp_path / "reports" / spec.stem / f).read_text()).replace(str(tmp_path), "<root>")
            committed = scrub((ROOT / "reports" / spec.stem / f).read_text())
            assert fresh == committed, f"reports/{spec.stem}/{f}: {HOW}"
