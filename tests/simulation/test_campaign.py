"""The simulation campaign: confirms real certificates, catches loosened ones, records, replays."""

from __future__ import annotations

import dataclasses
import json
import subprocess
import sys

import numpy as np
import pytest

from certify.simulation.campaign import Bounds, RunSpec, run_campaign, simulate
from tests.conftest import ROOT, fast_outcome


def _bounds(out, **change) -> Bounds:
    d, t1 = out.design, out.theorem1
    rest = out.trajectory.rest_time if out.theorem2.holds else None
    return dataclasses.replace(Bounds.of(d, t1, rest), **change)


def _small(out, runs=6, duration=3.0):
    return dataclasses.replace(out.spec, simulation=dataclasses.replace(out.spec.simulation, runs=runs, duration=duration))


@pytest.fixture(scope="module")
def slotine_campaign():
    out = fast_outcome("slotine-li-2link")
    return out, run_campaign(_small(out), out.arm, out.trajectory, _bounds(out), search=4)


def test_campaign_confirms_the_certificate(slotine_campaign):
    out, c = slotine_campaign
    assert c.confirmed and not c.violations
    assert len(c.runs) >= 6
    assert 0 < c.worst.ratio <= 1.0
    # runs from y(0) = 0 stay inside the certified ultimate bound on ||E||, and Theorem 2's runs converge
    assert c.worst_E_inside <= out.theorem1.ultimate_bound_E
    assert c.worst_E_tail < 1e-3


def test_a_too_small_ultimate_bound_is_caught():
    out = fast_outcome("planar2-payload")
    true = _bounds(out)
    run = RunSpec("from rest", out.arm.box.hi.copy(), np.zeros(4))
    fr = out.spec.robot.friction
    ok = simulate(run, out.arm, out.trajectory, true, 3.0, np.array(fr.coulomb), fr.disturbance, False)
    assert not ok.violations
    worst_E = float(np.sqrt((ok.E**2).sum(1)).max())
    loose = dataclasses.replace(true, ultimate_E=0.5 * worst_E)
    bad = simulate(run, out.arm, out.trajectory, loose, 3.0, np.array(fr.coulomb), fr.disturbance, False)
    assert any("ultimate bound" in v for v in bad.violations)
    # and a level below what the run reaches (a too-optimistic lambda_U r1^2 with V*(0) = 0)
    low = dataclasses.replace(true, r1=true.r1 * 1e-3)
    bad2 = simulate(run, out.arm, out.trajectory, low, 3.0, np.array(fr.coulomb), fr.disturbance, False)
    assert any("invariant level" in v for v in bad2.violations)


def test_runs_are_held_to_the_certified_torque_bounds():
    """With torque limits the certificate bounds |T_i| over the certified set: a run within it passes, and a
    torque bound below what the run needs is caught, naming the joint."""
    out = fast_outcome("slotine-li-torque")
    d = out.design
    assert d.torque is not None and d.torque.within and d.ok
    true = _bounds(out, torque=d.torque.bound)
    run = RunSpec("on the sphere", out.arm.box.lo.copy(), np.array([0.05, 0.0, 0.0, 0.0]))
    ok = simulate(run, out.arm, out.trajectory, true, 3.0, np.zeros(2), 0.0, False)
    assert not ok.violations
    seen = np.abs(ok.torque).max(axis=0)
    assert np.all(seen <= np.array(d.torque.bound))
    low = dataclasses.replace(true, torque=(float(seen[0]) * 0.5, float(d.torque.bound[1])))
    bad = simulate(run, out.arm, out.trajectory, low, 3.0, np.zeros(2), 0.0, False)
    assert any(v.startswith("|T1|") and "certified bound" in v for v in bad.violations)
    assert not any(v.startswith("|T2|") for v in bad.violations)


def test_the_plant_is_independent_and_agrees_with_the_model():
    """The simulated plant is Pinocchio's ABA; at the same state it agrees with the tool's own dynamics."""
    from certify.simulation.plant import TruePlant

    out = fast_outcome("planar3-coulomb")
    arm = out.arm
    rng = np.random.default_rng(0)
    th = rng.uniform(arm.box.lo, arm.box.hi)
    plant = TruePlant(arm.box, th)
    q, qd, T = rng.normal(size=3), rng.normal(size=3), rng.normal(size=3)
    ours = arm.forward_dynamics(q, qd, T, th)
    assert np.allclose(plant.qdd(q, qd, T, np.zeros(3)), ours, rtol=1e-9, atol=1e-9)


def test_recording_reads_back(tmp_path, slotine_campaign):
    import rerun as rr

    from certify.simulation.recording import STRIDE, write_recording

    out, c = slotine_campaign
    path = tmp_path / "simulation.rrd"
    write_recording(str(path), c, out.arm, "# summary")
    reader = rr.chunk.RrdReader(str(path))
    store = reader.store()
    schema = str(store.schema())
    assert "runs/000/norm_E" in schema and "worst_run/arm" in schema and "summary" in schema
    chunks = reader.stream().filter(content="/runs/000/norm_y").to_chunks()
    rows = sum(ch.to_record_batch().num_rows for ch in chunks)
    assert rows == len(c.runs[0].t[::STRIDE])


def test_counterexample_replays(tmp_path):
    out = fast_outcome("planar2-payload")
    b = dataclasses.replace(_bounds(out), ultimate_E=1e-6)
    cx = {
        "schema": "certify/counterexample/v1",
        "spec": str(ROOT / "problems" / "planar2-payload.yaml"),
        "run": "from rest", "violation": "(test)",
        "theta": out.arm.box.hi.tolist(), "y0": [0.0] * 4, "adversarial_friction": True,
        "controller": {"alpha": b.alpha, "Kp": b.Kp.tolist(), "Kv": b.Kv.tolist()},
        "bounds": {"lambda_L": b.lambda_L, "lambda_U": b.lambda_U, "r1": b.r1, "ultimate_bound_E": b.ultimate_E,
                   "rest_time": None},
    }
    p = tmp_path / "counterexample.json"
    p.write_text(json.dumps(cx))
    r = subprocess.run([sys.executable, "-m", "certify", "replay", str(p)], capture_output=True, text=True, timeout=300)
    assert r.returncode == 1 and "ultimate bound" in r.stdout, r.stdout + r.stderr


def test_covering_design_meets_every_pair_of_ends():
    from certify.simulation.campaign import covering_design

    rows = covering_design(9, 32, np.random.default_rng(0))
    assert len(rows) == 32 and len(set(rows)) > 10
    for i in range(9):
        for j in range(i + 1, 9):
            assert {(r[i], r[j]) for r in rows} == {(0, 0), (0, 1), (1, 0), (1, 1)}


def test_adversarial_search_explores_without_repeating_runs(slotine_campaign):
    """Every search run is new (reflection at the box keeps a vertex parent from landing on itself), the
    envelope search keeps sphere starts on the sphere, and the from-rest search keeps y(0) = 0."""
    out, c = slotine_campaign
    search = [r for r in c.runs if r.spec.label.startswith("search")]
    assert len(search) >= 8
    keys = {(tuple(np.round(r.spec.theta, 12)), tuple(np.round(r.spec.y0, 12))) for r in c.runs}
    assert len(keys) == len(c.runs)
    for r in search:
        ny = float(np.linalg.norm(r.spec.y0))
        if "error from rest" in r.spec.label:
            assert ny == 0.0
        elif ny:
            assert abs(ny - out.spec.initial_error) <= 1e-6 * out.spec.initial_error
        box = out.arm.box
        assert np.all(box.lo <= r.spec.theta) and np.all(r.spec.theta <= box.hi)
