"""`certify check` as a CI gate (issue 12, item 3): several specs per call, JUnit XML read back by a JUnit
consumer from the package index (junitparser), and a baseline certificate whose regressions fail the gate;
every signal (exit code, headline, certificate.json's ``passed``, the JUnit failures) says the same."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from junitparser import Failure, JUnitXml, Skipped

from certify import cli
from tests._small import ONE_LINK, write

STRICT = ONE_LINK.replace("tracking_error: 0.1", "tracking_error: 0.005").replace("name: one-link",
                                                                                  "name: one-link-strict")
# the same arm with less damping: a certificate still, every requirement met, but a smaller margin
WEAKER = ONE_LINK.replace("Kv: [[200.0]]", "Kv: [[180.0]]")


def _cases(xml: Path) -> dict[str, dict[str, str]]:
    """{suite: {case: "passed" | "failed" | "skipped"}} as junitparser reads the file."""
    out = {}
    for suite in JUnitXml.fromfile(str(xml)):
        cases = {}
        for case in suite:
            kinds = {type(r) for r in case.result}
            cases[case.name] = "failed" if Failure in kinds else "skipped" if Skipped in kinds else "passed"
        out[suite.name] = cases
    return out


def test_several_specs_one_junit_file_and_one_exit_code(tmp_path, capsys):
    ok, strict = write(tmp_path, ONE_LINK), write(tmp_path, STRICT, "strict.yaml")
    xml = tmp_path / "junit.xml"
    code = cli.main(["check", str(ok), str(strict), "--quiet", "--no-simulate", "--junit", str(xml),
                     "--out", str(tmp_path / "out")])
    out = capsys.readouterr().out
    assert code == 1  # one of the two fails
    assert "one-link: PASSED" in out and "one-link-strict: FAILED — certified, but requirement" in out
    passed = {d.name: json.loads((d / "certificate.json").read_text())["passed"]
              for d in (tmp_path / "out").iterdir()}
    assert passed == {"one-link": True, "one-link-strict": False}
    cases = _cases(xml)
    assert set(cases) == {"one-link", "one-link-strict"}
    for name, c in cases.items():  # a failing case exactly where the exit code would be 1
        assert ("failed" in c.values()) is (not passed[name]), (name, c)
        assert c["requirement tracking_error"] == ("passed" if passed[name] else "failed")
        assert c["requirement asymptotic"] == "passed"
        assert c["certificate: Theorem 1 with rigorous constants, the gains re-checked"] == "passed"
        assert c["simulation campaign confirms the certificate"] == "skipped"  # --no-simulate
    suites = list(JUnitXml.fromfile(str(xml)))
    assert sum(s.failures for s in suites) == 1 and sum(s.tests for s in suites) == 8


def test_a_regression_against_the_baseline_fails_the_gate(tmp_path, capsys):
    base = tmp_path / "base"
    spec = write(tmp_path, ONE_LINK)
    assert cli.main(["check", str(spec), "--quiet", "--no-simulate", "--out", str(base)]) == 0
    capsys.readouterr()
    xml = tmp_path / "j.xml"
    weaker = write(tmp_path, WEAKER, "weaker.yaml")
    code = cli.main(["check", str(weaker), "--quiet", "--no-simulate", "--baseline",
                     str(base / "certificate.json"), "--junit", str(xml), "--out", str(tmp_path / "now")])
    out = capsys.readouterr().out
    cert = json.loads((tmp_path / "now" / "certificate.json").read_text())
    assert cert["verdict"] == "certified" and all(r["met"] for r in cert["requirements"])
    assert code == 1 and cert["passed"] is False  # certified, met, but worse than before
    assert "Theorem 1: margin xi1" in cert["regression"]["regressed"]
    assert out.splitlines()[0].startswith("one-link: FAILED — certified, but regressed against the baseline")
    table = out[out.index("against the baseline"):]
    assert "| Theorem 1: margin xi1 |" in table and "% worse | **YES** |" in table
    assert _cases(xml)["one-link"]["no regression against the baseline certificate"] == "failed"
    # the same spec against itself: nothing regressed, the gate passes
    code = cli.main(["check", str(write(tmp_path, ONE_LINK)), "--quiet", "--no-simulate", "--baseline",
                     str(base / "certificate.json"), "--baseline-tol", "0"])
    out = capsys.readouterr().out
    assert code == 0 and "0 regressed beyond 0 %" in out


@pytest.mark.parametrize("extra, message", [
    (["--junit", "missing/j.xml"], "does not exist"),
    (["--junit", "."], "give the path of the XML file"),
    (["--baseline", "nothing.json"], "--baseline"),
    (["--baseline-tol", "1.5"], "argument --baseline-tol: expected"),
])
def test_gate_options_are_checked_before_any_work(tmp_path, monkeypatch, capsys, extra, message):
    monkeypatch.chdir(tmp_path)
    spec = write(tmp_path, ONE_LINK)
    try:
        code = cli.main(["check", str(spec), *extra])
    except SystemExit as exc:  # argparse's usage errors
        code = exc.code
    assert code == 2 and message in capsys.readouterr().err


def test_several_specs_need_a_folder_baseline_and_distinct_names(tmp_path, capsys):
    a, b = write(tmp_path, ONE_LINK), write(tmp_path, ONE_LINK, "same-name.yaml")
    assert cli.main(["check", str(a), str(b), "--out", str(tmp_path / "o")]) == 2
    assert "same name" in capsys.readouterr().err
    c = write(tmp_path, STRICT, "strict.yaml")
    assert cli.main(["check", str(a), str(c), "--baseline", str(a)]) == 2
    assert "give a folder" in capsys.readouterr().err


def test_the_shipped_ci_examples_use_options_that_exist():
    """examples/github-actions/certify.yml and .pre-commit-hooks.yaml call certify with options its parser
    accepts (a renamed option would break every user who copied them)."""
    import shlex

    import yaml

    from tests.conftest import ROOT

    flow = yaml.safe_load((ROOT / "examples" / "github-actions" / "certify.yml").read_text())
    runs = [s["run"] for s in flow["jobs"]["certify"]["steps"] if "certify check" in s.get("run", "")]
    assert len(runs) == 1
    line = next(ln for ln in runs[0].splitlines() if "certify check" in ln).split("|")[0].rstrip(" \\")
    words = [w for w in shlex.split(line) if w != '"${baseline[@]}"' and not w.startswith("${")]
    args = cli._parser(True).parse_args(words[2:] + ["--baseline", "baseline"])
    assert args.summary and args.junit and args.out and args.spec == ["robots/*.yaml"]
    (hook,) = yaml.safe_load((ROOT / ".pre-commit-hooks.yaml").read_text())
    words = shlex.split(hook["entry"])
    assert words[:2] == ["certify", "check"]
    assert cli._parser(True).parse_args(words[2:] + ["a.yaml", "b.yaml"]).spec == ["a.yaml", "b.yaml"]
