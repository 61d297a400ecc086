"""The simulation campaign: confirms real certificates, catches loosened ones, records; bounds every run's
work (a run stopped by the cap or by the integrator is unconfirmed, never a violation). Replay:
tests/test_replay.py."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from certify.simulation.campaign import (
    Bounds,
    ClosedLoop,
    RunSpec,
    RunStatus,
    run_campaign,
    simulate,
    work_cap,
)
from tests.conftest import fast_outcome


def _bounds(out, **change) -> Bounds:
    d, t1 = out.design, out.theorem1
    rest = out.trajectory.rest_time if out.theorem2.holds else None
    return dataclasses.replace(Bounds.of(d, t1, rest), **change)


def _reuse_constants(monkeypatch, out) -> None:
    """Let `certify.pipeline.run` on a copy of out's spec (only its simulation section changed) take the
    sampled constants of the suite's cached fast run instead of sampling the same ones again."""
    from certify import pipeline

    def estimate(spec, arm, traj, opset, **kw):
        assert (spec.robot, spec.trajectory, spec.controller) == (
            out.spec.robot, out.spec.trajectory, out.spec.controller
        )
        return out.constants

    monkeypatch.setattr(pipeline, "estimate_constants", estimate)


def _small(out, runs=6, duration=3.0):
    return dataclasses.replace(
        out.spec, simulation=dataclasses.replace(out.spec.simulation, runs=runs, duration=duration)
    )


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
    assert c.worst_E_inside <= out.theorem1.ultimate_E
    assert c.worst_E_tail < 1e-3


def test_a_too_small_ultimate_bound_is_caught():
    out = fast_outcome("planar2-payload")
    true = _bounds(out)
    run = RunSpec("from rest", out.arm.box.hi.copy(), np.zeros(4))
    fr = out.spec.robot.friction
    ok = simulate(ClosedLoop(out.arm, out.trajectory, true, 3.0, np.array(fr.coulomb), fr.disturbance), run)
    assert not ok.violations
    worst_E = float(np.sqrt((ok.E**2).sum(1)).max())
    loose = dataclasses.replace(true, ultimate_E=0.5 * worst_E)
    bad = simulate(ClosedLoop(out.arm, out.trajectory, loose, 3.0, np.array(fr.coulomb), fr.disturbance), run)
    assert any("ultimate bound" in v for v in bad.violations)
    # and a level below what the run reaches (a too-optimistic c*, the ultimate level, with V*(0) = 0)
    assert true.ultimate_level is not None
    low = dataclasses.replace(true, ultimate_level=true.ultimate_level * 1e-3)
    bad2 = simulate(ClosedLoop(out.arm, out.trajectory, low, 3.0, np.array(fr.coulomb), fr.disturbance), run)
    assert any("invariant level" in v for v in bad2.violations)
    # without an ultimate level (an old counterexample), the run is held to (16b)'s ball lambda_U r1^2
    ball = dataclasses.replace(true, ultimate_level=None, r1=true.r1 * 1e-3)
    bad3 = simulate(ClosedLoop(out.arm, out.trajectory, ball, 3.0, np.array(fr.coulomb), fr.disturbance), run)
    assert any("invariant level" in v for v in bad3.violations)


def test_runs_are_held_to_the_shifted_functions_level():
    """Where the ultimate bound comes from the shifted function V_b, every run keeps V_b(t) <= max(V_b(0),
    shift_level) (docs/math.md): a run from rest and one from the sphere pass, and the same runs held to a
    level 1,000 times too small are caught."""
    out = fast_outcome("slotine-li-2link")
    true = _bounds(out)
    assert true.shift is not None and true.shift_level is not None
    fr = out.spec.robot.friction
    rng = np.random.default_rng(2)
    y0 = rng.normal(size=4)
    runs = [RunSpec("from rest", out.arm.box.hi.copy(), np.zeros(4)),
            RunSpec("sphere", out.arm.box.lo.copy(), out.spec.initial_error * y0 / np.linalg.norm(y0))]
    for run in runs:
        ok = simulate(ClosedLoop(out.arm, out.trajectory, true, 3.0, np.array(fr.coulomb), fr.disturbance),
                      run)
        assert ok.V_shift is not None and not ok.violations, ok.violations
        assert ok.V_shift.max() <= ok.level_shift * (1 + 1e-3)
    low = dataclasses.replace(true, shift_level=true.shift_level * 1e-3)
    loop = ClosedLoop(out.arm, out.trajectory, low, 3.0, np.array(fr.coulomb), fr.disturbance)
    bad = simulate(loop, runs[0])
    assert any("shifted function" in v for v in bad.violations)


def test_runs_are_held_to_the_certified_torque_bounds():
    """With torque limits the certificate bounds |T_i| over the certified set: a run within it passes, and a
    torque bound below what the run needs is caught, naming the joint."""
    out = fast_outcome("slotine-li-torque")
    d = out.design
    assert d.torque is not None and d.torque.within and d.ok
    true = _bounds(out, torque=d.torque.bound)
    run = RunSpec("on the sphere", out.arm.box.lo.copy(), np.array([0.05, 0.0, 0.0, 0.0]))
    ok = simulate(ClosedLoop(out.arm, out.trajectory, true, 3.0, np.zeros(2), 0.0), run)
    assert not ok.violations
    seen = np.abs(ok.torque).max(axis=0)
    assert np.all(seen <= np.array(d.torque.bound))
    low = dataclasses.replace(true, torque=(float(seen[0]) * 0.5, float(d.torque.bound[1])))
    bad = simulate(ClosedLoop(out.arm, out.trajectory, low, 3.0, np.zeros(2), 0.0), run)
    assert any(v.startswith("|T1|") and "certified bound" in v for v in bad.violations)
    assert not any(v.startswith("|T2|") for v in bad.violations)


def test_with_torque_limits_the_search_also_seeks_the_largest_torque():
    """A third evolution strategy climbs max_t |T_i(t)| over its certified bound: its trials are labelled so,
    and the largest torque ratio the campaign saw is at least the planned runs' (it starts from their
    worst)."""
    out = fast_outcome("slotine-li-torque")
    b = _bounds(out, torque=out.design.torque.bound)
    c = run_campaign(_small(out, runs=4, duration=2.0), out.arm, out.trajectory, b, search=12)
    bound = np.array(out.design.torque.bound)
    ratio = [float((np.abs(r.torque).max(axis=0) / bound).max()) for r in c.runs]
    labels = [r.spec.label for r in c.runs]
    torque = [x for x, lab in zip(ratio, labels, strict=True) if "(torque, from" in lab]
    assert len(torque) == 4  # 12 trials: 4 rounds x 3 objectives x 1
    assert max(ratio) >= max(ratio[:4]) and c.confirmed
    # without torque limits there is no such strategy
    c2 = run_campaign(_small(out, runs=4, duration=2.0), out.arm, out.trajectory, _bounds(out, torque=None),
                      search=12)
    assert not any("(torque, from" in r.spec.label for r in c2.runs)


@pytest.mark.parametrize("name", ["slotine-li-torque", "pelican-payload"])
def test_runs_stay_within_the_bound_on_S_from_W(name):
    """Theorem 1's envelope_S comes from W = S'M S / 2 where that is tighter than V*'s sqrt(2 level / m1)
    (the case on these two arms); runs from the sphere with S(0) along M's weakest and strongest directions,
    at both ends of the parameter box, keep ||S(t)|| below it. The check reads the runs' S: a bound below
    ||S(0)|| would be broken at t = 0."""
    out = fast_outcome(name)
    t1, n, ie = out.theorem1, out.spec.robot.n, out.spec.initial_error
    m1 = out.constants.m1.bound
    assert t1.envelope_S < math.sqrt(2 * t1.level / m1)  # W's bound, not V*'s
    true = _bounds(out)
    q0 = out.trajectory.q(np.array([0.0]))[0]
    worst = 0.0
    for theta in (out.arm.box.lo.copy(), out.arm.box.hi.copy()):
        _, vecs = np.linalg.eigh(out.arm.M(q0[None], theta[None])[0])
        for u in (vecs[:, 0], vecs[:, -1]):
            y0 = np.concatenate([np.zeros(n), ie * u])
            r = simulate(ClosedLoop(out.arm, out.trajectory, true, 3.0, np.zeros(n), 0.0),
                         RunSpec("S(0) along an eigenvector of M", theta, y0))
            assert not r.violations
            worst = max(worst, float(np.sqrt((r.S**2).sum(1)).max()))
    assert ie * (1 - 1e-9) <= worst <= t1.envelope_S


def test_the_plant_is_independent_and_agrees_with_the_model():
    """The simulated plant is Pinocchio's ABA; at the same state it agrees with the tool's own dynamics."""
    from certify.simulation.plant import TruePlant

    out = fast_outcome("planar3-coulomb")
    arm = out.arm
    rng = np.random.default_rng(0)
    th = rng.uniform(arm.box.lo, arm.box.hi)
    plant = TruePlant(arm, th)
    q, qd, T = rng.normal(size=3), rng.normal(size=3), rng.normal(size=3)
    ours = arm.forward_dynamics(q, qd, T, th)
    assert np.allclose(plant.qdd(q, qd, T, np.zeros(3)), ours, rtol=1e-9, atol=1e-9)


def test_each_sample_holds_the_controllers_torque_and_the_energy_at_its_own_state(slotine_campaign):
    """simulate() evaluates its samples in one batch; every row must be what controller (14) and V of (15),
    with Pinocchio's inertia, give at that sample's state alone (a shifted or mis-broadcast row fails)."""
    import pinocchio as pin

    from certify.model.controller import control_torque
    from certify.simulation.plant import TruePlant

    out, c = slotine_campaign
    b, traj, arm = c.bounds, out.trajectory, out.arm
    for r in c.runs[:: max(len(c.runs) // 4, 1)]:
        plant = TruePlant(arm, r.spec.theta)
        for k in np.linspace(0, len(r.t) - 1, 7).astype(int):
            t, q = r.t[k], r.q[k]
            q_d, v_d, a_d = traj.q(t)[0], traj.qd(t)[0], traj.qdd(t)[0]
            E = q_d - q
            qd = v_d - (r.S[k] - b.alpha * E)
            assert np.allclose(r.E[k], E, rtol=0, atol=1e-15)
            T = control_torque(arm, b.alpha, b.Kp, b.Kv, q, qd, q_d, v_d, a_d)
            assert np.allclose(r.torque[k], T, rtol=1e-12, atol=1e-9)
            M = pin.crba(plant.model, plant.data, q)
            M = np.triu(M) + np.triu(M, 1).T
            V = 0.5 * r.S[k] @ M @ r.S[k] + 0.5 * E @ b.Kp @ E
            assert np.isclose(r.V[k], V, rtol=1e-12, atol=0)


def test_recording_reads_back(tmp_path, slotine_campaign):
    import rerun as rr

    from certify.simulation.recording import STRIDE, run_path, write_recording

    out, c = slotine_campaign
    path = tmp_path / "simulation.rrd"
    write_recording(str(path), c, out.arm, "# summary")
    reader = rr.chunk.RrdReader(str(path))
    schema = str(reader.store().schema())
    first, worst = run_path(c.runs[0].spec.label), run_path(c.worst.spec.label)
    assert first != "runs/000" and first.removeprefix("runs/").replace("_", " ") == c.runs[0].spec.label
    for entity in (f"{first}/norm_E", f"{first}/q/joint1", f"{first}/q_d/joint2", f"{first}/parameters",
                   "worst_run/arm", "worst_run/desired", "worst_run/tip_trace", "bounds/ultimate_E",
                   "summary"):
        assert entity in schema, entity

    def rows(entity: str) -> int:
        chunks = reader.stream().filter(content=f"/{entity}").to_chunks()
        return sum(ch.to_record_batch().num_rows for ch in chunks)

    assert rows(f"{first}/norm_y") == len(c.runs[0].t[::STRIDE]) + 1  # and its static line style
    assert rows("bounds/ultimate_E") == 2 + 1 and rows(f"{first}/bound_envelope_y") == 2  # lines: 2 samples
    assert f"{worst}/norm_y" in schema
    (blueprint,) = reader.blueprints()  # the viewer opens on the recording's own layout
    assert blueprint.application_id == "certify"


def _from_rest(out, theta=None):
    return RunSpec("from rest", out.arm.box.hi.copy() if theta is None else theta, np.zeros(2 * out.arm.n))


def _sim(out, bounds, run, duration=3.0, **kw):
    fr = out.spec.robot.friction
    loop = ClosedLoop(
        out.arm, out.trajectory, bounds, duration, np.array(fr.coulomb, float), float(fr.disturbance)
    )
    return simulate(loop, run, **kw)


def test_the_bounded_integration_is_solve_ivp_step_for_step():
    """Stepping BDF ourselves (to be able to stop) changes no number: the same samples as solve_ivp's, on the
    same (vectorized) right-hand side."""
    from scipy.integrate import solve_ivp

    from certify.simulation import campaign
    from certify.simulation.batched import Batch

    out = fast_outcome("planar2-payload")
    ours = _sim(out, _bounds(out), _from_rest(out))
    seen = {}

    def reference(rhs, X0, duration, samples, cap):
        def f(t, y):  # (m, k) -> (m, k), through the campaign's (k, N = 1, m) layout
            return rhs(t, y.T[:, None, :])[:, 0, :].T

        sol = solve_ivp(f, (0.0, duration), X0[0], method="BDF", t_eval=np.linspace(0.0, duration, samples),
                        rtol=1e-6, atol=1e-9, vectorized=True)
        seen["nfev"] = sol.nfev
        return Batch(campaign.RunStatus.FINISHED, sol.t, sol.y.T[None], sol.nfev, duration)

    try:
        campaign.integrate_batch, mine = reference, campaign.integrate_batch
        theirs = _sim(out, _bounds(out), _from_rest(out))
    finally:
        campaign.integrate_batch = mine
    assert ours.ok and ours.t_reached == 3.0 and np.array_equal(ours.t, theirs.t)
    assert np.array_equal(ours.E, theirs.E) and np.array_equal(ours.V, theirs.V)
    # our count includes the finite-difference Jacobian's evaluations, which solve_ivp's nfev leaves out
    assert seen["nfev"] <= ours.rhs_evaluations < ours.work_cap


def test_a_run_stopped_by_the_work_cap_is_unfinished_not_a_violation():
    out = fast_outcome("planar2-payload")
    r = _sim(out, _bounds(out), _from_rest(out), cap=200)
    assert r.status is RunStatus.WORK_CAP and not r.ok and not r.violations
    assert r.rhs_evaluations == 200 == r.work_cap and 0 < r.t_reached < 3.0
    assert len(r.t) >= 1 and r.t[-1] <= r.t_reached  # checked over what it simulated
    assert "stopped at the work cap of 200 right-hand-side evaluations" in r.unfinished_reason
    # a violation inside the simulated part is still one: the cap does not hide it
    bad = _sim(out, _bounds(out, ultimate_E=1e-9), _from_rest(out), cap=200)
    assert bad.status is RunStatus.WORK_CAP and any("ultimate bound" in v for v in bad.violations)


def test_the_work_cap_grows_with_the_duration_and_bounds_a_stiff_run():
    """An initial error far outside the certified set makes the loop stiff: BDF's steps shrink without end.
    The run stops at the cap, in work, however long that takes on this machine."""
    out = fast_outcome("planar2-payload")
    assert work_cap(10.0) > work_cap(1.0) > 0
    huge = RunSpec("huge y0", out.arm.box.hi.copy(), np.full(4, 5e5))
    r = _sim(out, _bounds(out), huge, duration=1.0, cap=2_000)
    assert r.status is RunStatus.WORK_CAP and r.rhs_evaluations == 2_000 and r.t_reached < 1.0


def test_an_integrator_failure_is_unfinished_not_a_violation(monkeypatch):
    from certify.simulation.plant import TruePlant

    out = fast_outcome("planar2-payload")
    real = TruePlant.aba

    def broken(self, q, qd, tau):  # the plant's dynamics stop being numbers at t ~ 0.5 s
        return real(self, q, qd, tau) if abs(q[0]) < 0.2 else np.full(len(q), np.nan)

    monkeypatch.setattr(TruePlant, "aba", broken)
    r = _sim(out, _bounds(out), _from_rest(out), cap=20_000)
    assert r.status is RunStatus.FAILED and r.message and not r.violations
    assert "the integrator failed" in r.unfinished_reason


def _cap(monkeypatch, evaluations: int) -> None:
    from certify.simulation import campaign

    monkeypatch.setattr(campaign, "WORK_BASE", evaluations)
    monkeypatch.setattr(campaign, "WORK_PER_SECOND", 0)


def test_a_campaign_with_a_capped_run_is_unconfirmed_and_the_verdict_says_why(monkeypatch):
    """A capped run makes the campaign unconfirmed (not certified, exit 1) with the cap in the reason; it is
    no soundness failure and leaves nothing to replay."""
    from certify.pipeline import run

    out = fast_outcome("planar2-payload")
    _cap(monkeypatch, 150)
    c = run_campaign(
        _small(out, runs=2, duration=2.0), out.arm, out.trajectory, _bounds(out), search=0, workers=1
    )
    assert not c.confirmed and not c.violations and len(c.unfinished) == 2
    _reuse_constants(monkeypatch, out)
    o = run(_small(out, runs=2, duration=2.0), fast=True, simulate=True)
    assert (o.campaign is not None and not o.campaign.violations and o.verdict == "not_certified"
            and o.exit_code == 1)
    assert o.reason.startswith("simulation could not confirm the certificate: run ")
    assert ("stopped at the work cap of 150 right-hand-side evaluations" in o.reason
            and "SOUNDNESS" not in o.reason)


def test_a_real_violation_is_still_a_soundness_failure(monkeypatch):
    from certify.pipeline import run
    from certify.simulation import campaign

    out = fast_outcome("planar2-payload")
    monkeypatch.setattr(campaign, "SLACK", -0.999999)  # every run now "breaks" the certificate
    _reuse_constants(monkeypatch, out)
    o = run(_small(out, runs=2, duration=1.0), fast=True, simulate=True)
    assert o.campaign.violations and o.reason.startswith("SOUNDNESS FAILURE") and o.exit_code == 1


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
