"""The output folder changes as a set (certify/output.py): old set or new set, never a mix, nothing stale,
no predictable temporary name, the umask honoured, unusable folders refused before any computation."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

from certify.errors import UsageError
from certify.output import OUTPUT_FILES, Staging
from tests._small import ENV, ONE_LINK, write
from tests.conftest import ROOT

PLANAR3 = ROOT / "problems" / "planar3-coulomb.yaml"


def _set(folder: Path, tag: str, names=OUTPUT_FILES) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    for name in names:
        (folder / name).write_text(f"{tag} {name}")


def test_commit_replaces_the_whole_set(tmp_path):
    out = tmp_path / "out"
    _set(out, "old")
    st = Staging.open(str(out))
    st.write_text("certificate.json", "new")
    st.write_text("report.md", "new")
    assert (out / "simulation.rrd").read_text() == "old simulation.rrd"  # nothing visible before commit
    st.commit()
    assert sorted(p.name for p in out.iterdir()) == ["certificate.json", "report.md"]
    assert (out / "certificate.json").read_text() == "new"
    assert [p.name for p in tmp_path.iterdir()] == ["out"]  # no private folder left beside it


def test_an_interrupted_run_leaves_the_old_set(tmp_path):
    out = tmp_path / "out"
    _set(out, "old")
    st = Staging.open(str(out))
    st.write_text("certificate.json", "half")
    st.discard()
    assert all((out / n).read_text() == f"old {n}" for n in OUTPUT_FILES)
    assert [p.name for p in tmp_path.iterdir()] == ["out"]


def test_a_new_folder_and_the_umask(tmp_path):
    old = os.umask(0o027)
    try:
        st = Staging.open(str(tmp_path / "a" / "b"))
        st.write_text("report.md", "x")
        st.commit()
    finally:
        os.umask(old)
    assert (tmp_path / "a" / "b" / "report.md").stat().st_mode & 0o777 == 0o640
    assert (tmp_path / "a" / "b").stat().st_mode & 0o777 == 0o750


def test_the_private_folder_is_unpredictable_and_private(tmp_path):
    a, b = Staging.open(str(tmp_path / "out")), Staging.open(str(tmp_path / "out"))
    assert a.private != b.private and a.private.parent == tmp_path
    assert a.private.stat().st_mode & 0o777 == 0o700
    a.discard(), b.discard()


def test_a_planted_symlink_is_never_followed(tmp_path):
    victim = tmp_path / "victim.txt"
    victim.write_text("precious")
    out = tmp_path / "out"
    out.mkdir()
    (out / "simulation.rrd").symlink_to(victim)  # a name certify writes, planted as a link
    st = Staging.open(str(out))
    st.write_text("report.md", "x")
    with open(st.path("simulation.rrd"), "w") as f:
        f.write("recording")
    st.commit()
    assert victim.read_text() == "precious"
    assert not (out / "simulation.rrd").is_symlink()


def test_a_folder_of_a_killed_run_is_swept(tmp_path):
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    stale = tmp_path / f".out.certify-{dead.pid}-abc"
    stale.mkdir()
    (stale / "report.md").write_text("x")
    Staging.open(str(tmp_path / "out")).discard()
    assert not stale.exists()


def _file(p: Path) -> str:
    (p / "f").write_text("x")
    return str(p / "f")


def _foreign_folder(p: Path) -> str:
    (p / "d").mkdir()
    (p / "d" / "notes.txt").write_text("mine")
    return str(p / "d")


def _under_a_file(p: Path) -> str:
    return str(Path(_file(p)) / "sub")


def _symlink(p: Path) -> str:
    (p / "real").mkdir()
    (p / "link").symlink_to(p / "real")
    return str(p / "link")


@pytest.mark.parametrize("make, why", [
    (lambda p: "", "an empty path"),
    (_file, "not a folder"),
    (lambda p: "/", "root folder"),
    (_foreign_folder, "notes.txt"),
    (_under_a_file, "parent"),
    (lambda p: "/proc/certify-test/out", "cannot"),
    (_symlink, "symbolic link"),
])
def test_unusable_folders_are_refused(tmp_path, make, why):
    out = make(tmp_path)
    with pytest.raises(UsageError, match=why):
        Staging.open(out)
    if (tmp_path / "d").exists():
        assert (tmp_path / "d" / "notes.txt").read_text() == "mine"


def test_the_cli_checks_out_before_computing(tmp_path):
    """An unusable --out is exit 2 at once, even for a spec whose proof takes a minute."""
    (tmp_path / "f").write_text("x")
    t = time.perf_counter()
    r = subprocess.run([sys.executable, "-m", "certify", str(PLANAR3), "--out", str(tmp_path / "f")],
                       capture_output=True, text=True, timeout=60, env=ENV)
    assert r.returncode == 2 and "--out" in r.stderr and "Traceback" not in r.stderr
    assert time.perf_counter() - t < 30  # generous: the point is "before the minute of computation"
    assert "rigorous" not in r.stderr and "constants" not in r.stderr


def test_a_rerun_leaves_nothing_of_the_previous_set(tmp_path, tmp_path_factory):
    """A --fast run into a folder where a full run left a recording and a counterexample removes them (the
    small one-link spec of tests/_small.py: what is tested is the output folder, not the problem)."""
    spec = write(tmp_path_factory.mktemp("spec"), ONE_LINK)
    out = tmp_path / "out"
    _set(out, "old")
    r = subprocess.run([sys.executable, "-m", "certify", str(spec), "--fast", "--quiet", "--out", str(out)],
                       capture_output=True, text=True, timeout=300, env=ENV)
    assert r.returncode == 1, r.stderr
    assert sorted(p.name for p in out.iterdir()) == ["certificate.json", "report.html", "report.md"]
    assert [p.name for p in tmp_path.iterdir()] == ["out"]
