"""The command line: one test per exit code (SPEC.md section 3), files written atomically, no tracebacks."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from certify import cli
from tests._procs import wait_for_ready_children
from tests._small import ENV, ONE_LINK, ONE_LINK_BOUNDS, ONE_LINK_SYNTHESIZED, write
from tests.conftest import ROOT

SLOTINE = ROOT / "problems" / "slotine-li-2link.yaml"


def _certify(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "certify", *args], cwd=cwd, capture_output=True, text=True, timeout=300,
        env=ENV,
    )


@pytest.fixture(scope="module")
def small(tmp_path_factory) -> dict[str, Path]:
    """The small specs of tests/_small.py, written once, outside every test's tmp_path (only read)."""
    d = tmp_path_factory.mktemp("specs")
    return {
        "gains": write(d, ONE_LINK),
        "synthesized": write(d, ONE_LINK_SYNTHESIZED, "one-link-synthesized.yaml"),
        "bounds": write(d, ONE_LINK_BOUNDS, "one-link-bounds.yaml"),
    }


def test_exit_1_estimated_writes_certificate_and_report(tmp_path, small):
    r = _certify(str(small["synthesized"]), "--fast", "--out", str(tmp_path / "out"), cwd=tmp_path)
    assert r.returncode == 1, r.stderr
    assert "ESTIMATED" in r.stdout
    cert = json.loads((tmp_path / "out" / "certificate.json").read_text())
    assert cert["schema"] == "certify/certificate/v1" and cert["verdict"] == "estimated"
    assert (tmp_path / "out" / "report.md").read_text().startswith("# certify: one-link")
    assert not list((tmp_path / "out").glob(".*tmp"))  # no temporary files left behind


def test_check_writes_no_files_unless_asked(tmp_path, small):
    r = _certify("check", str(small["gains"]), "--fast", "--quiet", cwd=tmp_path)
    assert r.returncode == 1, r.stderr
    assert list(tmp_path.iterdir()) == []
    assert r.stderr == ""


def test_check_refuses_a_spec_without_gains(tmp_path):
    """SPEC.md: check verifies the spec's own gains; it never synthesizes some and calls them certified."""
    r = _certify("check", str(SLOTINE), "--quiet", cwd=tmp_path)
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert "controller.Kp" in r.stderr and "add controller.Kp and controller.Kv" in r.stderr
    assert list(tmp_path.iterdir()) == []


def test_check_takes_the_same_tolerance_and_budget(tmp_path, small):
    """The budget reaches the branch and bound of `check` too: a budget of 3 boxes leaves gaps (the one-link
    arm's gravity constants need about 20 and 120 at the default tolerance; its 'bounds' trajectory skips
    the simulation campaign, which this test does not look at)."""
    spec = str(small["bounds"])
    r = _certify("check", spec, "--fast", "--quiet", "--tol", "0.5", "--budget", "3", cwd=tmp_path)
    assert r.returncode == 1, r.stderr
    r = _certify("check", spec, "--quiet", "--budget", "3", "--out", str(tmp_path / "o"), cwd=tmp_path)
    cert = json.loads((tmp_path / "o" / "certificate.json").read_text())
    assert any("budget" in cert["constants"][k]["method"] for k in ("m1", "c_u", "g_u", "L_g")), r.stderr


@pytest.mark.parametrize(
    "old, new, expected",
    [
        ("gravity: 0.0", "gravity: -1", "robot.gravity"),
        ("duration: 2.0", "duration: fast", "trajectory.duration"),
        ("kv_max: 200", "kv_max: [1, 2]", "controller.limits.kv_max"),
        ("name: slotine-li-2link", "name: slotine li", "name"),
        ("name: slotine-li-2link", ": : :", "YAML"),
    ],
)
def test_exit_2_invalid_spec_names_the_key_and_has_no_traceback(tmp_path, old, new, expected):
    text = SLOTINE.read_text()
    assert old in text
    p = tmp_path / "bad.yaml"
    p.write_text(text.replace(old, new))
    r = _certify(str(p), cwd=tmp_path)
    assert r.returncode == 2
    assert "Traceback" not in r.stderr
    assert "bad.yaml" in r.stderr and expected in r.stderr


def test_exit_2_suggests_a_key(tmp_path):
    spec = SLOTINE.read_text().replace("length: 1.0, mass: 1.0", "lenght: 1.0, mass: 1.0")
    p = tmp_path / "typo.yaml"
    p.write_text(spec)
    r = _certify(str(p), cwd=tmp_path)
    assert r.returncode == 2 and "did you mean 'length'" in r.stderr and "robot.links[0]" in r.stderr


def test_exit_2_missing_file_and_usage(tmp_path):
    r = _certify(str(tmp_path / "nope.yaml"), cwd=tmp_path)
    assert r.returncode == 2 and "Traceback" not in r.stderr
    r = _certify(cwd=tmp_path)
    assert r.returncode == 2 and "usage" in r.stderr


def test_exit_3_solver_failure(monkeypatch, capsys, tmp_path, small):
    from certify.errors import SolverFailure

    def boom(*a, **k):
        raise SolverFailure("the SDP solver left every alpha undecided: undecided (SolverError)")

    monkeypatch.setattr("certify.pipeline.synthesize", boom)
    code = cli.main([str(small["synthesized"]), "--fast", "--quiet", "--out", str(tmp_path)])
    assert code == 3
    assert "solver-failure" in capsys.readouterr().err
    assert not (tmp_path / "certificate.json").exists()


def test_exit_3_internal_error_without_traceback(monkeypatch, capsys):
    monkeypatch.setattr("certify.pipeline.estimate_constants", lambda *a, **k: 1 / 0)
    monkeypatch.delenv("CERTIFY_DEBUG", raising=False)
    assert cli.main([str(SLOTINE), "--fast", "--quiet"]) == 3
    err = capsys.readouterr().err
    assert "internal error: ZeroDivisionError" in err and "Traceback" not in err


def test_exit_0_when_certified_and_requirements_met(tmp_path, small):
    """Rigorous constants, verified theorem arithmetic, confirmed by simulation: the one-link arm of
    tests/_small.py is certified and meets both its requirements (Theorem 2 applies: a point-to-point move
    with the goal's gravity measured). A small arm and a short campaign, to keep the suite quick."""
    r = _certify("check", str(small["gains"]), "--quiet", "--out", str(tmp_path / "out"), cwd=tmp_path)
    assert r.returncode == 0, r.stdout + r.stderr
    cert = json.loads((tmp_path / "out" / "certificate.json").read_text())
    assert cert["verdict"] == "certified" and all(r["met"] for r in cert["requirements"])
    assert {r["name"] for r in cert["requirements"]} == {"tracking_error", "asymptotic"}
    assert all(cert["constants"][k]["rigorous"] for k in ("m1", "m2", "m3", "c_u", "c_u_prime", "g_u", "L_g"))
    sim = cert["simulation"]
    assert sim["confirmed"] and sim["runs"] >= 2 and sim["recording"] == "simulation.rrd"  # spec: runs: 2
    assert (tmp_path / "out" / "simulation.rrd").stat().st_size > 0
    assert not (tmp_path / "out" / "counterexample.json").exists()


def test_fast_is_never_a_proof(monkeypatch, tmp_path, small):
    """--fast always means "estimated", even if every constant were rigorous."""
    from certify.bounds.constants import Constants

    monkeypatch.setattr(Constants, "rigorous", property(lambda self: True))
    code = cli.main([str(small["gains"]), "--quiet", "--fast", "--out", str(tmp_path)])
    cert = json.loads((tmp_path / "certificate.json").read_text())
    assert code == 1 and cert["verdict"] == "estimated"


@pytest.mark.parametrize("args", [("--tol", "2"), ("--tol", "0"), ("--budget", "0"), ("--budget", "nan")])
def test_bad_tolerance_or_budget_is_a_usage_error(tmp_path, args):
    r = _certify(str(SLOTINE), *args, cwd=tmp_path)
    assert r.returncode == 2 and f"argument {args[0]}: expected" in r.stderr and "Traceback" not in r.stderr
    assert "invalid spec" not in r.stderr  # the spec is fine: it is the command line


def test_a_broken_certificate_is_loud_and_saves_a_replayable_counterexample(monkeypatch, tmp_path, capsys,
                                                                              small):
    """Force every run to count as a violation: the verdict must drop to not_certified (exit 1), stderr must
    say SOUNDNESS FAILURE, and counterexample.json must replay with `certify replay`. The one-link arm of
    tests/_small.py: rigorous constants and a short campaign, as a full `certify` run does."""
    import certify.simulation.campaign as campaign

    monkeypatch.setattr(campaign, "SLACK", -0.999999)
    spec = write(tmp_path, ONE_LINK)
    code = cli.main([str(spec), "--quiet", "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    cert = json.loads((tmp_path / "out" / "certificate.json").read_text())
    assert code == 1 and cert["verdict"] == "not_certified" and "SOUNDNESS FAILURE" in cert["reason"]
    assert "SOUNDNESS FAILURE" in err and cert["simulation"]["violations"]
    cx = tmp_path / "out" / "counterexample.json"
    assert json.loads(cx.read_text())["schema"] == "certify/counterexample/v1"
    assert cli.main(["replay", str(cx)]) == 1  # still violated under the patched slack


def test_ctrl_c_in_a_parallel_stage_is_one_line_and_leaves_no_files(tmp_path):
    """SIGINT reaches the whole process group (as Ctrl-C does) while forked workers run: one
    'interrupted' line, exit 3, no traceback from any worker, no partial output directory. The stage is
    the simulation campaign of a one-link arm (reached in about 2 s, then minutes long); the same signal
    during a forked branch and bound is the hostile corpus's signal-sigint-bb (slow: planar3's sampling
    comes first), and its SIGTERM to the parent there is in the default suite (signal-sigterm-bb)."""
    import os
    import signal
    import time

    from tests.hostile.specs import spec

    (tmp_path / "one.yaml").write_text(spec("one"))
    out = tmp_path / "out"
    p = subprocess.Popen([sys.executable, "-m", "certify", "one.yaml", "--out", str(out)], cwd=tmp_path,
                         stderr=subprocess.PIPE, stdout=subprocess.PIPE, text=True, start_new_session=True,
                         env=ENV)
    lines = []
    deadline = time.time() + 120
    while time.time() < deadline:  # the campaign, the stage that forks, comes right after the theorems
        line = p.stderr.readline()
        lines.append(line)
        if "] theorems: " in line or not line:
            break
    # the workers exist and have run their initializer (they ignore SIGINT): Ctrl-C now tests the parent
    started = wait_for_ready_children(p.pid, signal.SIGINT)
    assert started, "no worker process started: " + "".join(lines)[-2000:]
    os.killpg(p.pid, signal.SIGINT)
    _, err = p.communicate(timeout=60)
    err = "".join(lines) + err
    assert p.returncode == 3, err[-2000:]
    assert "certify: interrupted" in err and "simulation: 64/64" not in err
    assert not any(w in err for w in ("Traceback", "ForkPoolWorker", "ForkProcess", "KeyboardInterrupt"))
    assert not out.exists()


def test_the_budget_default_is_the_branch_and_bounds_own():
    from certify.bounds.rigorous import BBSettings

    assert cli._default_boxes() == BBSettings().max_boxes
    for n in range(1, 8):
        assert cli._default_boxes(n) == BBSettings.default_for(n).max_boxes


def test_help_lists_every_command_and_option(capsys):
    """`certify --help` names the subcommands it dispatches by hand, and the options of issue 12."""
    with pytest.raises(SystemExit) as exc:
        cli.main(["--help"])
    out = capsys.readouterr().out
    assert exc.value.code == 0
    for word in ("certify check SPEC.yaml", "certify replay", "certify report", "certify sweep", "--jobs",
                 "--no-simulate", "exit codes"):
        assert word in out, word


@pytest.mark.parametrize("jobs", ["0", "-1", "two", "257", ""])
def test_bad_jobs_is_a_usage_error(capsys, jobs):
    with pytest.raises(SystemExit) as exc:  # a usage error: argparse's exit, code 2
        cli.main([str(SLOTINE), f"--jobs={jobs}"])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert "argument --jobs/-j: expected a number of worker processes" in err and "Traceback" not in err


def test_no_simulate_and_one_job_give_the_same_proof(tmp_path, small, monkeypatch):
    """--jobs 1 (everything in one process) proves what two forked workers prove, and two spawned ones (as
    where fork does not exist), bit for bit (the budget is work, not processes), and --no-simulate keeps the
    proof and says the campaign did not run."""
    from certify import workers
    from certify.regenerate import scrub

    # eight planned runs: the campaign's batches (two of four) then go to the workers, as its search's do
    spec = write(tmp_path, ONE_LINK.replace("runs: 2,", "runs: 8,"), "eight-runs.yaml")
    args = [str(spec), "--quiet"]
    assert cli.main(["check", *args, "--out", str(tmp_path / "two")]) == 0
    assert cli.main(["check", *args, "--jobs", "1", "--out", str(tmp_path / "one")]) == 0
    monkeypatch.setenv("CERTIFY_START_METHOD", "spawn")
    started = []
    start = workers.Forked._start

    def counted(self):
        started.append((self.method, self.inline))
        return start(self)

    monkeypatch.setattr(workers.Forked, "_start", counted)
    assert cli.main(["check", *args, "--out", str(tmp_path / "spawned")]) == 0
    monkeypatch.delenv("CERTIFY_START_METHOD")
    assert started and set(started) == {("spawn", None)}  # workers spawned, every closure carried to them
    two, one, spawned = ((tmp_path / d / "certificate.json").read_text() for d in ("two", "one", "spawned"))
    assert scrub(two) == scrub(one) == scrub(spawned)
    assert cli.main(["check", *args, "-j", "1", "--no-simulate", "--out", str(tmp_path / "none")]) == 0
    cert = json.loads((tmp_path / "none" / "certificate.json").read_text())
    assert cert["verdict"] == "certified" and cert["simulation"]["runs"] == 0
    assert "--no-simulate" in cert["simulation"]["note"]
    assert not (tmp_path / "none" / "simulation.rrd").exists()
    assert json.loads(two)["theorem1"] == cert["theorem1"]


def test_no_command_of_the_readme_writes_into_committed_files():
    """Every `certify` command the README runs on a shipped problem either writes nothing (`check` without
    --out, `report` into a folder of its own) or writes under `out/`, which git ignores: following the README
    never rewrites the committed reports."""
    import re
    import shlex

    lines = [ln for ln in (ROOT / "README.md").read_text().splitlines() if "problems/" in ln]
    commands = [c.split("#")[0] for ln in lines for c in ln.split("&&") if c.strip().startswith("certify ")]
    assert commands, "the README runs no shipped problem"
    for command in commands:
        words = shlex.split(command)
        out = words[words.index("--out") + 1] if "--out" in words else None
        assert (words[1] == "check" and out is None) or (out is not None and out.startswith("out/")), command
    assert re.search(r"^/out/$", (ROOT / ".gitignore").read_text(), re.M)


def test_the_gate_has_one_signal(tmp_path, capsys):
    """Certified but a requirement not met (the case issue 12 found printing a bold CERTIFIED beside exit 1):
    the first line and the --summary headline say FAILED and why, certificate.json says passed: false, and
    the verdict is still stated; meeting the requirement turns all three to PASSED, passed: true, exit 0."""
    strict = write(tmp_path, ONE_LINK.replace("tracking_error: 0.1", "tracking_error: 0.005"), "strict.yaml")
    code = cli.main(["check", str(strict), "--quiet", "--no-simulate", "--out", str(tmp_path / "strict")])
    first = capsys.readouterr().out.splitlines()[0]
    cert = json.loads((tmp_path / "strict" / "certificate.json").read_text())
    assert code == 1 and cert["passed"] is False and cert["verdict"] == "certified"
    assert first.startswith("one-link: FAILED — certified, but requirement tracking_error not met (achieved ")
    assert "required 0.005)" in first
    from certify.report import render_markdown, render_summary

    assert render_summary(cert).startswith("**certify one-link: FAILED** — certified, but requirement")
    assert "**CI gate: FAILED** (exit code 1)" in render_markdown(cert)
    code = cli.main(["check", write(tmp_path, ONE_LINK).as_posix(), "--quiet", "--no-simulate", "--summary",
                     "--out", str(tmp_path / "ok")])
    out = capsys.readouterr().out
    cert = json.loads((tmp_path / "ok" / "certificate.json").read_text())
    assert code == 0 and cert["passed"] is True
    assert out.startswith("**certify one-link: PASSED** — certified, every requirement met.")


def test_progress_shows_elapsed_time_and_an_estimate_with_no_redraws_in_a_log():
    """Not a terminal (a CI log): a line per event, no carriage return, each with the time since the start
    and, for counted work, what is left at the rate so far; on a terminal the count redraws in place."""
    import io

    from certify.progress import Event

    now = [100.0]
    log = io.StringIO()
    say = cli._progress(log, clock=lambda: now[0])
    for k, t in ((0, 100.0), (10, 110.0), (30, 130.0), (100, 200.0)):
        now[0] = t
        say(Event("simulation", "planned runs", k, 100))
    now[0] = 3800.0
    say(Event("", "done"))
    lines = log.getvalue().splitlines()
    assert "\r" not in log.getvalue() and len(lines) == 5
    assert lines[0].endswith("0/100 planned runs [0:00]")
    assert lines[2].endswith("30/100 planned runs [0:30, ~1:10 left at this rate]")  # 20 runs in 20 s
    assert lines[3].endswith("100/100 planned runs [1:40]") and lines[4] == "[certify] done [1:01:40]"

    class Tty(io.StringIO):
        def isatty(self):
            return True

    tty = Tty()
    say = cli._progress(tty, clock=lambda: 0.0)
    say(Event("rigorous", "boxes of m1", 5, 10))
    assert tty.getvalue().startswith("\r[certify] rigorous: [###############               ] 5/10")
