"""`certify replay` on hostile counterexample files: each case a clean exit code with the key path in the
message, no traceback, no echo of any file's content. The refusals run in this process (`cli.main`); the ones
that could block (a named pipe) and one replay from another working directory run as subprocesses, under a
timeout.

The valid counterexamples are real ones: a short campaign held to a deliberately too-small ultimate bound
breaks it, and `certify.replay.counterexample` writes the run (as `certify` does).
"""

from __future__ import annotations

import contextlib
import copy
import dataclasses
import io
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from certify.certificate import dumps
from certify.replay import counterexample, load_counterexample
from certify.simulation.campaign import Bounds, run_campaign
from certify.spec import load_spec
from tests._small import ENV
from tests.conftest import ROOT, fast_outcome

SECRET = "hunter2-SECRET-do-not-print"


def _replay(*args: str, timeout: float | None = None) -> subprocess.CompletedProcess:
    """``certify replay ARGS`` from the project's root: in this process (``cli.main``, its streams captured,
    as the hostile corpus's server runs it) unless ``timeout`` is given, then as ``python -m certify`` under
    that timeout (for a case that could block: a named pipe). Starting Python and importing certify cost
    more than a refusal; the exit codes and messages are the same either way."""
    if timeout is not None:
        r = subprocess.run([sys.executable, "-m", "certify", "replay", *args], capture_output=True, text=True,
                           timeout=timeout, cwd=ROOT, check=False, env=ENV)
    else:
        from certify import cli

        out, err = io.StringIO(), io.StringIO()
        with contextlib.chdir(ROOT), contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            code = cli.main(["replay", *args])  # an exception escaping main fails the test (a traceback)
        r = subprocess.CompletedProcess(["certify", "replay", *args], code, out.getvalue(), err.getvalue())
    assert "Traceback" not in r.stderr + r.stdout, r.stderr
    return r


@pytest.fixture(scope="module")
def saved(tmp_path_factory):
    """(folder, spec path, a reproducing counterexample's JSON, the bounds that hold): planar2-payload,
    2 runs of 0.5 s (every replay below simulates one again), against an ultimate bound of 1e-6 rad."""
    d = tmp_path_factory.mktemp("replay")
    text = (ROOT / "problems" / "planar2-payload.yaml").read_text()
    spec_path = d / "planar2.yaml"
    spec_path.write_text(text.replace("  duration: 10.0\n  runs: 64", "  duration: 0.5\n  runs: 2"))
    spec = load_spec(spec_path)
    out = fast_outcome("planar2-payload")  # the same robot, gains and theorems: only the simulation differs
    true = Bounds.of(out.design, out.theorem1, None)
    loose = dataclasses.replace(true, ultimate_E=1e-6)
    c = run_campaign(spec, out.arm, out.trajectory, loose, search=0, workers=1)
    assert c.violations
    cx = counterexample(dataclasses.replace(out, spec=spec, campaign=c), str(spec_path)).to_json()
    return d, spec_path, cx, true


def _write(tmp_path: Path, doc, name: str = "cx.json") -> Path:
    p = tmp_path / name
    if isinstance(doc, bytes):
        p.write_bytes(doc)
    elif isinstance(doc, str):
        p.write_text(doc)
    else:
        p.write_text(json.dumps(doc))
    return p


def _edit(cx: dict, path: str, value) -> dict:
    """A copy of cx with the key path (``bounds.r1``, ``theta[3]``, ``controller.Kp[1][0]``) set, or deleted
    when value is DELETE."""
    doc = copy.deepcopy(cx)
    parts = path.replace("]", "").replace("[", ".").split(".")
    node = doc
    for p in parts[:-1]:
        node = node[int(p)] if isinstance(node, list) else node[p]
    last = int(parts[-1]) if isinstance(node, list) else parts[-1]
    if value is DELETE:
        del node[last]
    else:
        node[last] = value
    return doc


DELETE = object()


# ---- the file itself ---------------------------------------------------------------------------------------

FILES = {
    "not JSON": (b"{this is not json", "not valid JSON"),
    "empty": (b"", "not valid JSON"),
    "binary": (b"\x7fELF\x02\x01\x01\x00\x00\x00" + bytes(range(256)), "NUL"),
    "not UTF-8": (b'{"schema": "\xff\xfe"}', "UTF-8"),
    "a list": (b"[]", "expected a JSON object"),
    "null": (b"null", "got null"),
    "a number": (b"42", "got a number"),
    "a string": (b'"certify/counterexample/v1"', "got a string"),
    "too deep": (b"[" * 200_000, "nested too deeply"),
    "a huge integer": (b'{"theta": [' + b"9" * 5000 + b"]}", "too many digits"),
    "too big": (b'{"x": "' + b" " * (1 << 20) + b'"}', "larger than"),
}


@pytest.mark.parametrize("case", list(FILES))
def test_a_file_that_is_not_a_counterexample_is_refused(tmp_path, case):
    data, expected = FILES[case]
    r = _replay(str(_write(tmp_path, data)))
    assert r.returncode == 2 and expected in r.stderr and "invalid counterexample" in r.stderr, r.stderr
    assert r.stdout == ""


def test_a_missing_file_or_a_directory_or_a_fifo_is_refused(tmp_path):
    r = _replay(str(tmp_path / "nowhere.json"))
    assert r.returncode == 2 and "cannot read the counterexample" in r.stderr
    r = _replay(str(tmp_path))
    assert r.returncode == 2 and "directory" in r.stderr
    fifo = tmp_path / "pipe.json"
    os.mkfifo(fifo)
    r = _replay(str(fifo), timeout=30)  # refused, not waited on
    assert r.returncode == 2 and "not a regular file" in r.stderr


# ---- the schema: key paths ---------------------------------------------------------------------------------

# (key path, new value or DELETE, text the message must hold: the key path, and what was wrong)
EDITS = [
    ("schema", DELETE, "schema: missing"),
    ("schema", "certify/counterexample/v2", "schema: expected"),
    ("spec", 5, "spec: expected a string, got a number"),
    ("spec", "", "spec: expected a string of 1"),
    ("spec", ["a"], "spec: expected a string, got a list"),
    ("spec_sha256", "0" * 63, "spec_sha256: expected the spec's SHA-256"),
    ("run", "\x1b[2J\x1b[31mCERTIFIED", "run: expected printable text"),
    ("controller", DELETE, "controller: missing"),
    ("controller", None, "controller: expected an object"),
    ("controller.alpha", 0, "controller.alpha: expected a number in [0.0001, 10000]"),
    ("controller.alpha", "1", "controller.alpha: expected a number, got a string"),
    ("controller.Kp", [[1.0, 0.0]], "controller.Kp[0]: expected 1 entries"),
    ("controller.Kp[1][0]", "x", "controller.Kp[1][0]: expected a number, got a string"),
    ("controller.Kp[0][0]", 1e9, "controller.Kp[0][0]: expected a number in [-1e+08, 1e+08]"),
    ("controller.Kp[0][1]", 3.0, "controller.Kp[0][1]: the gain matrix must be symmetric"),
    ("controller.Kp", [[-1.0, 0.0], [0.0, 1.0]], "controller.Kp: the gain matrix must be positive definite"),
    ("controller.Kv", [[1.0]], "controller.Kv: expected 2 entries"),
    ("controller.extra", 1, "controller: unknown key 'extra'"),
    ("bounds.r1", DELETE, "bounds.r1: missing"),
    ("bounds.lambda_L", 0, "bounds.lambda_L: expected a number > 0"),
    ("bounds.lambda_L", -1, "bounds.lambda_L: expected a number > 0"),
    ("bounds.lambda_L", True, "bounds.lambda_L: expected a number, got a boolean"),
    ("bounds.lambda_L", 1e299, "bounds.lambda_L: lambda_L must not exceed lambda_U"),
    ("bounds", {"lambda_L": 1e-300, "lambda_U": 1e300, "r1": 1.0, "ultimate_bound_E": 1.0, "rest_time": None,
                "torque": None}, "bounds.r1: the envelope"),
    ("bounds.rest_time", -1.0, "bounds.rest_time: expected a number in [0"),
    ("bounds.torque", [1.0], "bounds.torque: expected 2 entries"),
    ("bounds.torque", [0.0, 1.0], "bounds.torque[0]: expected a number > 0"),
    ("bounds.ultimate_bound_E", "small", "bounds.ultimate_bound_E: expected a number"),
    ("theta", "many", "theta: expected a list, got a string"),
    ("theta[3]", None, "theta[3]: expected a number, got null"),
    ("theta[3]", [1.0], "theta[3]: expected a number, got a list"),
    ("theta_names", [], "theta_names: expected a non-empty list"),
    ("y0", [0.0, 0.0], "y0: expected 4 entries"),
    ("y0[0]", 1e6, "y0[0]: expected a number in [-100, 100]"),
    ("y0", [80.0, 80.0, 0.0, 0.0], "y0: ||y0|| exceeds 100"),
    ("adversarial_friction", "yes", "adversarial_friction: expected true or false"),
    ("extra", 1, "unknown key 'extra'"),
]


@pytest.mark.parametrize("path, value, expected", EDITS,
                         ids=[(f"{p} deleted" if v is DELETE else f"{p}={v!r}")[:60] for p, v, _ in EDITS])
def test_a_wrong_key_is_refused_with_its_key_path(tmp_path, saved, path, value, expected):
    _, _, cx, _ = saved
    r = _replay(str(_write(tmp_path, _edit(cx, path, value))))
    assert r.returncode == 2 and expected in r.stderr, r.stderr
    assert "\x1b" not in r.stderr and r.stdout == ""


@pytest.mark.parametrize("text, where", [
    ("NaN", "theta[3]"), ("Infinity", "bounds.r1"), ("-Infinity", "controller.alpha"), ("1e999", "y0[0]"),
])
def test_non_finite_numbers_are_refused_where_they_stand(tmp_path, saved, text, where):
    _, _, cx, _ = saved
    marker = 123456.789  # placed by key path, then replaced in the text by the non-finite literal
    raw = json.dumps(_edit(cx, where, marker)).replace(repr(marker), text)
    r = _replay(str(_write(tmp_path, raw)))
    assert r.returncode == 2 and f"{where}: " in r.stderr and "finite" in r.stderr, r.stderr


def test_a_duplicate_key_is_refused(tmp_path, saved):
    _, _, cx, _ = saved
    raw = json.dumps(cx).replace('"run":', '"run": "first", "run":', 1)
    r = _replay(str(_write(tmp_path, raw)))
    assert r.returncode == 2 and "'run' appears twice" in r.stderr


# ---- against the spec --------------------------------------------------------------------------------------


def test_theta_outside_the_box_and_a_foreign_layout_are_refused(tmp_path, saved):
    _, _, cx, _ = saved
    i = 10  # robot.payload.mass, in [0, 1]
    r = _replay(str(_write(tmp_path, _edit(cx, f"theta[{i}]", 2.5))))
    assert (r.returncode == 2
            and f"theta[{i}]: lies outside the spec's interval for robot.payload.mass" in r.stderr)
    r = _replay(str(_write(tmp_path, _edit(cx, "theta[0]", 0.5 * (1 + 1e-3)))))  # an exact length, moved
    assert r.returncode == 2 and "theta[0]: lies outside" in r.stderr
    r = _replay(str(_write(tmp_path, _edit(cx, "theta_names[2]", "robot.links[9].mass"))))
    assert r.returncode == 2 and "theta_names[2]: does not name the spec's parameter" in r.stderr
    short = _edit(_edit(cx, "theta", cx["theta"][:-1]), "theta_names", cx["theta_names"][:-1])
    r = _replay(str(_write(tmp_path, short)))
    assert r.returncode == 2 and "theta: 13 parameters, but the spec's arm has 14" in r.stderr


def test_an_initial_error_beyond_the_specs_is_refused(tmp_path, saved):
    _, _, cx, _ = saved
    r = _replay(str(_write(tmp_path, _edit(cx, "y0", [0.06, 0.0, 0.0, 0.0]))))  # initial_error is 0.05
    assert r.returncode == 2 and "y0: ||y0|| exceeds the spec's initial_error" in r.stderr, r.stderr


def test_gains_for_another_arm_are_refused(tmp_path, saved):
    _, _, cx, _ = saved
    eye = np.eye(3).tolist()
    doc = _edit(_edit(_edit(cx, "controller.Kp", eye), "controller.Kv", eye), "y0", [0.0] * 6)
    doc = _edit(doc, "bounds.torque", None)
    r = _replay(str(_write(tmp_path, doc)))
    assert r.returncode == 2 and "controller.Kp: 3 x 3 gains, but the spec's arm has 2 links" in r.stderr


def test_a_missing_spec_or_a_directory_is_refused(tmp_path, saved):
    _, _, cx, _ = saved
    r = _replay(str(_write(tmp_path, _edit(cx, "spec", str(tmp_path / "gone.yaml")))))
    assert r.returncode == 2 and "spec: cannot read the spec" in r.stderr
    r = _replay(str(_write(tmp_path, _edit(cx, "spec", str(tmp_path)))))
    assert r.returncode == 2 and "spec: cannot use the spec" in r.stderr and "directory" in r.stderr
    fifo = tmp_path / "fifo.yaml"
    os.mkfifo(fifo)
    r = _replay(str(_write(tmp_path, _edit(cx, "spec", str(fifo)))), timeout=30)
    assert r.returncode == 2 and "not a regular file" in r.stderr


@pytest.mark.parametrize("content", [
    f"root:x:0:0:root:/root:/bin/bash\n{SECRET}:x:1000:1000::/home/{SECRET}:/bin/sh\n",
    f"name: {SECRET}\nrobot: 5\n",  # YAML that a spec error would quote
    f"{SECRET}: [unclosed\n",  # YAML that does not parse
    f"\x00{SECRET}",
])
def test_a_file_that_is_not_a_spec_is_never_echoed(tmp_path, saved, content):
    """Pointed at any file, replay says it is not a spec (or that it changed) and quotes none of it."""
    _, _, cx, _ = saved
    other = tmp_path / "passwd"
    other.write_bytes(content.encode())
    import hashlib

    right = _edit(
        _edit(cx, "spec", str(other)), "spec_sha256", hashlib.sha256(other.read_bytes()).hexdigest()
    )
    r = _replay(str(_write(tmp_path, right)))
    assert (r.returncode == 2
            and f"{other} is not a valid certify spec; run `certify check {other}`" in r.stderr), r.stderr
    wrong = _edit(cx, "spec", str(other))
    r2 = _replay(str(_write(tmp_path, wrong, "cx2.json")))
    assert r2.returncode == 2 and "spec_sha256: the spec" in r2.stderr and "changed since" in r2.stderr
    for out in (r, r2):
        text = out.stdout + out.stderr
        assert SECRET not in text and "root:x" not in text and "hunter2" not in text


def test_a_changed_spec_is_refused_unless_allowed(tmp_path, saved):
    _, spec_path, cx, _ = saved
    changed = tmp_path / "planar2.yaml"
    changed.write_text(spec_path.read_text() + "# edited after the run\n")
    doc = _edit(cx, "spec", str(changed))
    p = _write(tmp_path, doc)
    r = _replay(str(p))
    assert r.returncode == 2 and "spec_sha256: the spec" in r.stderr and "--allow-changed-spec" in r.stderr
    r = _replay(str(p), "--allow-changed-spec")
    assert r.returncode == 1 and "ultimate bound" in r.stdout and "changed since" in r.stderr, (
        r.stdout + r.stderr
    )


# ---- replays that run --------------------------------------------------------------------------------------


def test_a_real_counterexample_reproduces(tmp_path, saved):
    _, _, cx, _ = saved
    r = _replay(str(_write(tmp_path, cx)))
    assert r.returncode == 1 and f"{cx['run']}: ||E|| = " in r.stdout and "ultimate bound" in r.stdout, (
        r.stdout + r.stderr
    )


def test_a_relative_spec_is_read_beside_the_counterexample(saved):
    d, spec_path, cx, _ = saved
    p = _write(d, _edit(cx, "spec", spec_path.name), "relative.json")
    r = subprocess.run([sys.executable, "-m", "certify", "replay", str(p)], capture_output=True, text=True,
                       timeout=180, cwd="/", check=False, env=ENV)
    assert r.returncode == 1 and "ultimate bound" in r.stdout, r.stdout + r.stderr


def test_a_counterexample_held_to_the_true_bounds_does_not_reproduce(tmp_path, saved):
    _, _, cx, true = saved
    r = _replay(str(_write(tmp_path, _edit(cx, "bounds.ultimate_bound_E", true.ultimate_E))))
    assert r.returncode == 0 and "no violation reproduced (max ||y||/envelope = " in r.stdout, (
        r.stdout + r.stderr
    )


def test_a_replay_stopped_by_the_work_cap_is_undecided_not_a_violation(tmp_path, saved, monkeypatch, capsys):
    """The cap is work (right-hand-side evaluations): here 50, so the run stops early; no violation is
    claimed (the too-small bound is not reached yet) and the answer is exit 1, not 0."""
    from certify import cli
    from certify.simulation import campaign

    _, _, cx, true = saved
    monkeypatch.setattr(campaign, "WORK_BASE", 50)
    monkeypatch.setattr(campaign, "WORK_PER_SECOND", 0)
    p = _write(tmp_path, _edit(cx, "bounds.ultimate_bound_E", true.ultimate_E))
    assert cli.main(["replay", str(p)]) == 1
    out = capsys.readouterr().out
    assert ("stopped at the work cap of 50 right-hand-side evaluations" in out
            and "nothing decided" in out), out


def test_the_writer_and_the_reader_agree(tmp_path, saved):
    """What `certify` writes, the reader accepts field for field (one schema, in one place)."""
    _, _, cx, _ = saved
    p = tmp_path / "cx.json"
    p.write_text(dumps(cx))
    back = load_counterexample(p)
    assert back.to_json() == cx and back.source == str(p)


def test_the_ultimate_level_is_written_and_a_file_without_it_is_held_to_the_ball(tmp_path, saved):
    """Since issue 13 a counterexample carries bounds.ultimate_level (the run's invariant level is
    max(V*(0), c*)); one written before, without it, still loads and is held to lambda_U r1^2; a wrong
    value is refused with its key path."""
    _, _, cx, true = saved
    assert cx["bounds"]["ultimate_level"] == true.ultimate_level
    old = load_counterexample(_write(tmp_path, _edit(cx, "bounds.ultimate_level", DELETE), "old.json"))
    assert old.ultimate_level is None and "ultimate_level" not in old.to_json()["bounds"]
    r = _replay(str(_write(tmp_path, _edit(cx, "bounds.ultimate_level", -1.0), "neg.json")))
    assert r.returncode == 2 and "bounds.ultimate_level" in r.stderr, r.stdout + r.stderr
