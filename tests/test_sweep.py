"""certify sweep (docs/sweep.md): the sweep file's validation, the points' hashes, runs on a local Dask
cluster and on a scheduler started here, the cache, a failing point among good ones, a worker killed
mid-sweep, the page's escaping, and the shipped example against its sweep file.

The points are the one-link arm of tests/_small.py under --fast (a few seconds each); every cluster is closed
and every process started here is stopped at the end, and every wait has a timeout.
"""

from __future__ import annotations

import csv
import io
import json
import os
import signal
import subprocess
import sys
import threading
import time
from decimal import Decimal
from pathlib import Path

import pandas as pd
import pytest

from certify import cli
from certify.sweep import Cache, compute_point, connect, load_sweep, plan, run_points
from certify.sweep.execute import PointResult, Run
from certify.sweep.spec import parse_key, set_value, spec_text
from tests._small import ENV, ONE_LINK, write
from tests.conftest import ROOT

EXAMPLES = sorted((ROOT / "sweeps").glob("*.yaml"))


def _sweep_file(folder: Path, body: str, name: str = "sweep.yaml") -> Path:
    write(folder, ONE_LINK)
    p = folder / name
    p.write_text("base: one-link.yaml\n" + body)
    return p


def _certify(*args: str, cwd: Path, timeout: float = 300) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "certify", *args], cwd=cwd, capture_output=True, text=True,
                          timeout=timeout, env=ENV)


def _rows(path: Path) -> list[dict]:
    return list(csv.DictReader(io.StringIO(path.read_text())))


# -- the sweep file ------------------------------------------------------------------------------------------

REL = "grid:\n  robot.links[0].mass.rel: [0.1]\n"
P = "points:\n  - robot.links[0].mass.rel: 0.1\n"


@pytest.mark.parametrize("body, where, what", [
    ("grdi:\n  robot.links[0].mass.rel: [0.1]\n", "sweep.yaml: grdi", "did you mean 'grid'"),
    ("grid:\n  robot.links[x].mass: [1.0]\n", "grid.robot.links[x].mass", "expected a key path"),
    ("grid:\n  robot.links[3].mass.rel: [0.1]\n", "grid.robot.links[3].mass.rel",
     "robot.links has 1 entries"),
    ("grid:\n  robot.link[0].mass: [1.0]\n", "grid.robot.link[0].mass", "did you mean 'links'"),
    ("grid:\n  robot.links[0].mass.rel: [0.1, '0.2']\n", "grid.robot.links[0].mass.rel[1]",
     "expected a number"),
    ("grid:\n  robot.links[0].mass.rel: [0.1, .nan]\n", "grid.robot.links[0].mass.rel[1]",
     "expected a number"),
    ("grid:\n  robot.links[0].mass.rel: []\n", "grid.robot.links[0].mass.rel", "non-empty list"),
    ("grid:\n  controller.limits.kp_mx: [10]\n", "grid.controller.limits.kp_mx", "unknown key 'kp_mx'"),
    (P + "  - robot.links[0].mas: 1.0\n", "points[1].robot.links[0].mas",
     "unknown key 'mas'; did you mean 'mass'?"),
    (P + "  - robot.lnks[0].mass: 1.0\n", "points[1].robot.lnks[0].mass",
     "no such key in the base spec: the base spec has no key 'lnks' in robot; did you mean 'links'?"),
    (REL + P, "sweep.yaml:", "either 'grid'"),
    (REL + "options: {tol: 2}\n", "options.tol", "0 < tol < 1"),
    (REL + "options: {fats: true}\n", "options.fats", "did you mean 'fast'"),
    ("grid:\n  name: [1]\n", "grid.name", "the name is the sweep's"),
])
def test_an_invalid_sweep_file_is_refused_with_its_key_path(tmp_path, capsys, body, where, what):
    path = _sweep_file(tmp_path, body)
    assert cli.main(["sweep", str(path), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("certify: invalid sweep: ") and where in err and what in err, err
    assert "Traceback" not in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["one-link.yaml", "sweep.yaml"]  # nothing written


def test_an_invalid_base_spec_is_the_sweeps_error(tmp_path, capsys):
    write(tmp_path, ONE_LINK.replace("gravity: 9.81", "gravity: -1"))
    (tmp_path / "s.yaml").write_text("base: one-link.yaml\ngrid:\n  robot.links[0].mass.rel: [0.1]\n")
    assert cli.main(["sweep", str(tmp_path / "s.yaml")]) == 2
    err = capsys.readouterr().err
    assert "s.yaml: base: the base spec is not valid" in err and "robot.gravity" in err


def test_an_output_folder_holding_other_files_is_refused(tmp_path, capsys):
    path = _sweep_file(tmp_path, "grid:\n  robot.links[0].mass.rel: [0.1]\n")
    (tmp_path / "out").mkdir()
    (tmp_path / "out" / "notes.txt").write_text("mine")
    assert cli.main(["sweep", str(path), "--out", str(tmp_path / "out")]) == 2
    assert "notes.txt" in capsys.readouterr().err


# -- planning: resolved specs and their hashes ---------------------------------------------------------------

def test_a_plain_number_takes_a_spread_and_the_text_reads_back():
    from certify.spec.load import read_yaml

    data = read_yaml("robot: {links: [{mass: 1.5}]}\n")
    set_value(data, parse_key("robot.links[0].mass.rel"), Decimal("0.1"))
    assert data == {"robot": {"links": [{"mass": {"nominal": Decimal("1.5"), "rel": Decimal("0.1")}}]}}
    assert read_yaml(spec_text(data)) == data  # the decimals as written, exactly
    assert parse_key("a.b[2][0].c") == ("a", "b", 2, 0, "c")


def test_a_points_hash_is_its_resolved_spec_not_its_place(tmp_path):
    grid = load_sweep(_sweep_file(tmp_path, "grid:\n  robot.links[0].mass.rel: [0.1, 0.2]\n"
                                            "  controller.limits.kp_max: [40, 50]\n"))
    p = plan(grid)
    assert [pt.index for pt in p.points] == [1, 2, 3, 4] and len({pt.hash for pt in p.points}) == 4
    assert [dict(pt.values)["controller.limits.kp_max"] for pt in p.points] == [40, 50, 40, 50]
    listed = load_sweep(_sweep_file(tmp_path, "points:\n  - robot.links[0].mass.rel: 0.2\n"
                                              "    controller.limits.kp_max: 50\n"
                                              "  - controller.limits.kp_max: 50\n"
                                              "    robot.links[0].mass.rel: 0.20\n",
                                    "list.yaml"))
    q = plan(listed)
    assert q.points[0].hash == q.points[1].hash == p.points[3].hash  # the same spec, whatever the index
    assert len(q.unique) == 1
    # an integer and a decimal are different specs (the spec refuses 64.0 where it wants an integer)
    ints = plan(load_sweep(_sweep_file(tmp_path, "grid:\n  simulation.runs: [2, 2.0]\n", "ints.yaml")))
    assert ints.points[0].hash != ints.points[1].hash
    fast = plan(load_sweep(_sweep_file(tmp_path, "points:\n  - robot.links[0].mass.rel: 0.2\n"
                                                 "    controller.limits.kp_max: 50\n"
                                                 "options: {fast: true}\n",
                                       "fast.yaml")))
    assert fast.points[0].hash != p.points[3].hash  # the options decide the certificate too


def test_compute_point_reports_any_exception(monkeypatch):
    import certify.pipeline

    def boom(*args, **kwargs):
        raise RuntimeError("the solver caught fire")

    monkeypatch.setattr(certify.pipeline, "run", boom)
    options = {"fast": True, "simulate": None, "tol": "0.01", "budget": None}
    c = compute_point(ONE_LINK, ".", "point 1", options)
    assert (c.status, c.certificate, c.reason) == ("failed", None, "RuntimeError: the solver caught fire")
    c = compute_point(ONE_LINK.replace("gravity: 9.81", "gravity: -1"), ".", "point 2", options)
    assert c.status == "failed" and c.reason.startswith("invalid spec: point 2: robot.gravity")


# -- running: a local cluster, the cache, a failing point ----------------------------------------------------

def test_a_sweep_on_a_local_cluster_reports_the_failing_point_and_caches_the_others(tmp_path):
    """Two good points and one whose spec is invalid (rel 5: a negative mass): the good ones run, the bad one
    is a row with its reason and exit 1; a second run takes the good ones from the cache (not recomputed)."""
    path = _sweep_file(tmp_path, "grid:\n  robot.links[0].mass.rel: [0.1, 0.25, 5.0]\n"
                                 "options: {fast: true}\n")
    r = _certify("sweep", str(path), "--workers", "2", cwd=tmp_path)
    assert r.returncode == 1, r.stderr
    assert "Traceback" not in r.stderr
    assert "3/3 points computed (1 failed)" in r.stderr  # progress: done and failed
    assert "3 points: 0 certified, 2 estimated, 0 not certified, 1 failed; 0 from the cache" in r.stdout
    out = tmp_path / "sweep"
    rows = _rows(out / "sweep.csv")
    assert [row["robot.links[0].mass.rel"] for row in rows] == ["0.1", "0.25", "5.0"]
    assert [row["status"] for row in rows] == ["ok", "ok", "failed"]
    assert [row["verdict"] for row in rows[:2]] == ["estimated", "estimated"] and rows[2]["verdict"] == ""
    assert "robot.links[0].mass" in rows[2]["reason"] and "[-8, 12]" in rows[2]["reason"]
    assert all(float(row["xi1"]) > 0 for row in rows[:2])
    assert float(rows[0]["ultimate_bound_E"]) < float(rows[1]["ultimate_bound_E"])  # more load, more error
    df = pd.read_parquet(out / "sweep.parquet")
    assert list(df["status"]) == ["ok", "ok", "failed"]
    assert df["passed"].isna().tolist() == [False, False, True]  # nullable: a failed point has no verdict
    html = (out / "sweep.html").read_text()
    assert html.count("<svg") == 1 and "<script" not in html
    cached = sorted((out / "cache").iterdir())
    assert len(cached) == 2  # the failed point is not stored: the next run tries it again
    stamps = {p.name: (p / "certificate.json").stat().st_mtime_ns for p in cached}

    again = _certify("sweep", str(path), "--quiet", cwd=tmp_path)
    assert again.returncode == 1 and again.stderr == ""
    assert "2 from the cache, 1 computed" in again.stdout
    rows2 = _rows(out / "sweep.csv")
    assert [row["cached"] for row in rows2] == ["True", "True", "False"]
    assert [row["xi1"] for row in rows2] == [row["xi1"] for row in rows]
    assert {p.name: (p / "certificate.json").stat().st_mtime_ns for p in (out / "cache").iterdir()} == stamps


def test_a_sweep_on_a_running_scheduler(tmp_path):
    """A scheduler and two workers started here as processes on the loopback address, the sweep sent to
    them with --scheduler (the points given as a list), all stopped at the end."""
    path = _sweep_file(tmp_path, "points:\n  - robot.links[0].mass.rel: 0.1\n"
                                 "  - robot.links[0].mass.rel: 0.2\n    controller.limits.kp_max: 40\n"
                                 "options: {fast: true}\n")
    info = tmp_path / "scheduler.json"
    procs = []

    def start(*args: str) -> None:
        procs.append(subprocess.Popen([sys.executable, "-m", *args], cwd=tmp_path, env=ENV,
                                      stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                      start_new_session=True))

    try:
        start("distributed.cli.dask_scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
              "--scheduler-file", str(info))
        deadline = time.monotonic() + 60
        while not (info.exists() and info.stat().st_size) and time.monotonic() < deadline:
            time.sleep(0.1)
        address = json.loads(info.read_text())["address"]
        assert address.startswith("tcp://127.0.0.1:")
        start("distributed.cli.dask_worker", address, "--nworkers", "2", "--nthreads", "1", "--no-dashboard",
              "--host", "127.0.0.1")
        r = _certify("sweep", str(path), "--scheduler", address, "--out", str(tmp_path / "out"), cwd=tmp_path)
        assert r.returncode == 0, r.stderr
        assert f"connecting to the Dask scheduler at {address}" in r.stderr
        rows = _rows(tmp_path / "out" / "sweep.csv")
        assert [row["status"] for row in rows] == ["ok", "ok"]
        assert [row["controller.limits.kp_max"] for row in rows] == ["", "40.0"]  # the base's, then 40
        assert all(row["verdict"] == "estimated" for row in rows)
    finally:
        for p in reversed(procs):  # only the processes started here, each by its group
            if p.poll() is None:
                os.killpg(p.pid, signal.SIGTERM)
        for p in procs:
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait(timeout=20)


def test_a_scheduler_that_does_not_answer_is_refused(tmp_path, capsys):
    path = _sweep_file(tmp_path, "grid:\n  robot.links[0].mass.rel: [0.1]\n")
    import socket

    with socket.socket() as s:  # a port nobody listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    from certify.errors import UsageError

    with pytest.raises(UsageError, match="cannot reach a Dask scheduler"):
        with connect(scheduler=f"tcp://127.0.0.1:{port}", timeout=2):
            pass
    assert path.exists()


def test_a_killed_worker_loses_no_point(tmp_path):
    """One worker process is killed (SIGKILL) while it computes a point: the scheduler runs that point again
    on a worker the nanny starts in its place, and every point is in the table, computed."""
    sweep = load_sweep(_sweep_file(tmp_path, "grid:\n  robot.links[0].mass.rel: [0.05, 0.1, 0.15, 0.2]\n"
                                             "options: {fast: true}\n"))
    p = plan(sweep)
    killed: dict = {}
    with connect(workers=2) as client:
        pids = client.run(os.getpid)

        def kill_one() -> None:
            deadline = time.monotonic() + 120
            while time.monotonic() < deadline:
                busy = [w for w, keys in client.processing().items() if keys and w in pids]
                if busy:
                    time.sleep(1.0)  # well into the point's pipeline
                    killed["worker"], killed["pid"] = busy[0], pids[busy[0]]
                    os.kill(pids[busy[0]], signal.SIGKILL)
                    return
                time.sleep(0.05)

        killer = threading.Thread(target=kill_one, daemon=True)
        killer.start()
        run = run_points(p, client, Cache(tmp_path / "cache"), timeout=240)
        killer.join(timeout=5)
        after = client.run(os.getpid)
    assert killed, "no worker was ever seen computing a point"
    assert killed["pid"] not in after.values()  # it died, and another took its place
    assert [r.point.index for r in run.results] == [1, 2, 3, 4]
    assert [r.status for r in run.results] == ["ok"] * 4, [r.reason for r in run.results]
    assert len(list((tmp_path / "cache").iterdir())) == 4


# -- the page ------------------------------------------------------------------------------------------------

def test_the_page_shows_user_text_and_obeys_none(tmp_path):
    import dataclasses

    from certify.sweep.page import page_data, render_html, render_markdown
    from certify.sweep.table import table

    evil = "<script>alert(1)</script> **bold** [x](http://e.test) \x1b[31m"
    sweep = load_sweep(_sweep_file(tmp_path, "grid:\n  robot.links[0].mass.rel: [0.1, 0.2]\n"))
    sweep = dataclasses.replace(sweep, description=evil, base=evil)
    p = plan(sweep)
    lost = {"verdict": "not_certified", "passed": False, "reason": "Theorem 1 does not hold",
            "theorem1": {"holds": False, "xi1": -3.5, "ultimate_bound_E": None,
                         "region_of_attraction_y": None},
            "controller": {"alpha": 2.0, "Kp": [[10.0]], "Kv": [[20.0]]}}
    results = (PointResult(p.points[0], "failed", evil, False, 0.0, None),
               PointResult(p.points[1], "ok", "", False, 1.0, lost))
    df = table(Run(results, 0, 2, 0.0), sweep.keys)
    assert list(df["status"]) == ["failed", "ok"] and df["xi1"][1] == -3.5 and df["Kv_eig_max"][1] == 20.0
    data = page_data(sweep, Run(results, 0, 2, 0.0), df)
    assert data["counts"] == {"points": 2, "certified": 0, "estimated": 0, "lost": 1, "failed": 1,
                              "cached": 0}
    html = render_html(data)
    assert "<script>" not in html and "&lt;script&gt;alert(1)&lt;/script&gt;" in html
    assert "\x1b" not in html
    assert "Certification is lost at: point 2 (<code>robot.links[0].mass.rel</code> = 0.2)" in html
    assert '<tr class="lost">' in html and '<tr class="failed">' in html
    svg = html[html.index("<svg"):html.index("</svg>")]
    assert "#d62728" in svg and "certification lost" in svg  # the lost point drawn in red, in the legend
    md = render_markdown(data)
    assert "\x1b" not in md
    import cmarkgfm  # GitHub's parser: the escaped text shows as text

    shown = cmarkgfm.github_flavored_markdown_to_html(md)
    assert "<script>" not in shown and "<strong>bold" not in shown
    assert ">x</a>" not in shown and "**bold** [x](" in shown  # no emphasis, no link of the user's making


# -- the shipped example ------------------------------------------------------------------------------------

@pytest.mark.parametrize("example", EXAMPLES, ids=[p.stem for p in EXAMPLES])
def test_the_shipped_example_is_the_output_of_its_sweep_file(example):
    """sweeps/NAME/: one row per point of sweeps/NAME.yaml, in order, with the points' values and hashes (so
    the table was computed from this sweep file, this base spec and this certify), every point run, and the
    Parquet table the same as the CSV. A quick check: nothing is run again."""
    sweep = load_sweep(example)
    p = plan(sweep)
    out = example.with_suffix("")
    rows = _rows(out / "sweep.csv")
    assert len(rows) == len(p.points) >= 8
    for row, pt in zip(rows, p.points, strict=True):
        assert int(row["point"]) == pt.index and row["hash"] == pt.hash
        for key, value in pt.values:
            assert float(row[key]) == float(value)
        assert row["status"] == "ok"
    df = pd.read_parquet(out / "sweep.parquet")
    assert list(df["hash"]) == [row["hash"] for row in rows]
    assert list(df["xi1"]) == [float(row["xi1"]) for row in rows]
    html = (out / "sweep.html").read_text()
    assert html.count("<svg") == len(sweep.keys) and f"{len(rows)} points" in html
