"""The batched campaign (certify.simulation.batched, `simulate_batch`): runs integrated together agree with
the same runs integrated alone within the integration slack the checks allow; a batch that passes its work
falls back to integrating its runs alone (a stiff run is capped exactly as before); a violation in one run
of a batch is found on that run only."""

from __future__ import annotations

import dataclasses
import itertools

import numpy as np
import pytest

from certify.simulation import campaign
from certify.simulation.campaign import (
    ABS_SLACK,
    Bounds,
    ClosedLoop,
    RunResult,
    RunSpec,
    RunStatus,
    _batches,
    simulate,
    simulate_batch,
)
from tests.conftest import fast_outcome


def _loop(out, duration: float, **change) -> ClosedLoop:
    rest = out.trajectory.rest_time if out.theorem2.holds else None
    bounds = dataclasses.replace(Bounds.of(out.design, out.theorem1, rest), **change)
    return dataclasses.replace(ClosedLoop.of(out.spec, out.arm, out.trajectory, bounds), duration=duration)


def _runs(out, count: int, seed: int = 0) -> list[RunSpec]:
    """Corners and interior points of the parameter box, from rest and from the sphere, alternately."""
    box, n = out.arm.box, out.arm.n
    rng = np.random.default_rng(seed)
    runs = []
    for k in range(count):
        theta = [box.lo, box.hi][k % 2].copy() if k < 2 else rng.uniform(box.lo, box.hi)
        d = rng.normal(size=2 * n)
        y0 = np.zeros(2 * n) if k % 2 == 0 else out.spec.initial_error * d / np.linalg.norm(d) * (1 - 1e-9)
        runs.append(RunSpec(f"run {k + 1}", theta, y0))
    return runs


def _disagreement(a: RunResult, b: RunResult, bounds: Bounds) -> list[str]:
    """Where two integrations of one run differ by more than integration noise: E and S by the checks' own
    slack ABS_SLACK per unit of the state's size (rtol 1e-6 a step, accumulated in a contracting loop), V*
    and V_b by what that slack does to them (`campaign._violations`' V_abs), the torque by 1e-4 of its
    size."""
    if not np.array_equal(a.t, b.t):
        return ["sample times"]
    y_abs = ABS_SLACK * (1.0 + float(np.sqrt((b.q**2).sum(1)).max()))
    V_abs = bounds.lambda_U * (2.0 * float(b.y_norm.max()) + y_abs) * y_abs
    T_abs = 1e-4 * (1.0 + float(np.abs(b.torque).max()))
    pairs = (("E", a.E, b.E, y_abs), ("S", a.S, b.S, y_abs), ("V*", a.V, b.V, V_abs),
             ("torque", a.torque, b.torque, T_abs))
    out = [name for name, x, y, tol in pairs if np.abs(x - y).max() > tol]
    if (a.V_shift is None) != (b.V_shift is None):
        out.append("V_b")
    elif a.V_shift is not None and np.abs(a.V_shift - b.V_shift).max() > 10 * V_abs:  # Z = S - (a - b) E
        out.append("V_b")
    return out


@pytest.mark.parametrize("name", ["planar2-payload", "slotine-li-2link", "pelican-payload"])
def test_batched_runs_agree_with_the_same_runs_integrated_alone(name):
    """A sinusoid, a point-to-point move (Theorem 2, the shifted function V_b) and a measured static torque at
    the goal (per-run offsets): every run of a batch of five has the E(t), S(t), torque and V*(t) of its own
    unbatched integration, on the same samples, and the same verdict."""
    out = fast_outcome(name)
    loop = _loop(out, 1.5)
    runs = _runs(out, 5)
    batched = simulate_batch(loop, runs)
    assert all(r.ok and r.batch == 5 and not r.fell_back for r in batched)
    for b, run in zip(batched, runs, strict=True):
        alone = simulate(loop, run)
        assert b.spec is run and alone.batch == 1
        assert _disagreement(b, alone, loop.bounds) == [], run.label
        assert b.violations == alone.violations == ()
        assert np.isclose(b.level, alone.level, rtol=1e-4) and b.envelope_y == pytest.approx(alone.envelope_y,
                                                                                              rel=1e-4)
        # the work counted per run: every stacked evaluation, Jacobian columns included, within the cap
        assert 0 < b.rhs_evaluations <= b.work_cap == alone.work_cap


def test_the_comparison_catches_a_result_that_is_not_the_same_run():
    """The agreement above can fail: a run with 1% more of one uncertain parameter, or with one sample of E
    moved by twice the slack, is told apart from the original."""
    out = fast_outcome("planar2-payload")
    loop = _loop(out, 1.5)
    run = _runs(out, 2)[1]
    ref = simulate(loop, run)
    theta = run.theta.copy()
    k = int(out.arm.box.uncertain[0])
    theta[k] *= 1.01
    other = simulate_batch(loop, [dataclasses.replace(run, theta=theta), run])[0]
    assert _disagreement(other, ref, loop.bounds)
    y_abs = ABS_SLACK * (1.0 + float(np.sqrt((ref.q**2).sum(1)).max()))
    E = ref.E.copy()
    E[len(E) // 2, 0] += 2 * y_abs
    assert _disagreement(dataclasses.replace(ref, E=E), ref, loop.bounds) == ["E"]


def _small_cap(monkeypatch, evaluations: int) -> None:
    monkeypatch.setattr(campaign, "WORK_BASE", evaluations)
    monkeypatch.setattr(campaign, "WORK_PER_SECOND", 0)


def test_a_batch_with_a_stiff_run_falls_back_and_the_stiff_run_is_capped_exactly_as_alone(monkeypatch):
    """An initial error far outside the certified set makes a run stiff: its batch passes the work cap
    (2,000 evaluations per run here) and falls back; the stiff run is then capped alone, identical to an
    unbatched run of it, and the others finish."""
    out = fast_outcome("planar2-payload")
    _small_cap(monkeypatch, 2_000)
    loop = _loop(out, 1.0)
    runs = _runs(out, 3)
    runs.insert(1, RunSpec("huge y0", out.arm.box.hi.copy(), np.full(4, 5e5)))
    results = simulate_batch(loop, runs)
    assert [r.fell_back for r in results] == [True] * 4 and {r.batch for r in results} == {1}
    stiff, others = results[1], results[:1] + results[2:]
    assert stiff.status is RunStatus.WORK_CAP and stiff.rhs_evaluations == 2_000 == stiff.work_cap
    assert "stopped at the work cap of 2,000 right-hand-side evaluations" in stiff.unfinished_reason
    alone = simulate(loop, runs[1])
    assert (alone.status, alone.rhs_evaluations, alone.t_reached) == (stiff.status, 2_000, stiff.t_reached)
    assert np.array_equal(alone.t, stiff.t) and np.array_equal(alone.E, stiff.E)
    assert all(r.ok and not r.violations for r in others)
    # the same runs without the stiff one finish in their batch, well inside that cap
    assert all(r.ok and r.batch == 3 and not r.fell_back for r in simulate_batch(loop, runs[:1] + runs[2:]))


def test_a_batch_whose_dynamics_fail_in_one_run_falls_back_and_only_that_run_fails(monkeypatch):
    from certify.simulation.plant import TruePlant

    out = fast_outcome("planar2-payload")
    loop = _loop(out, 2.0)
    runs = _runs(out, 3)
    bad = runs[2].theta
    real = TruePlant.aba

    def broken(self, q, qd, tau):  # run 3's plant stops being numbers once |q1| reaches 0.2 rad
        if np.array_equal(self.theta, bad) and abs(q[0]) >= 0.2:
            return np.full(len(q), np.nan)
        return real(self, q, qd, tau)

    monkeypatch.setattr(TruePlant, "aba", broken)
    results = simulate_batch(loop, runs)
    assert all(r.fell_back for r in results)
    assert [r.status for r in results] == [RunStatus.FINISHED, RunStatus.FINISHED, RunStatus.FAILED]
    assert not any(r.violations for r in results)


def test_a_violation_in_one_run_of_a_batch_is_found_on_that_run_only():
    """A torque bound between what the run that needs the most torque needs and what the others need: in
    the batch, only that run breaks it, on the joint it breaks alone."""
    out = fast_outcome("planar2-payload")
    loop = _loop(out, 1.5)
    runs = _runs(out, 4)
    alone = [simulate(loop, r) for r in runs]
    need = np.array([np.abs(r.torque).max(axis=0) for r in alone])  # (runs, n) N m
    top = np.sort(need, axis=0)
    j = int(np.argmax(top[-1] / top[-2]))  # the joint where one run needs the most more than the others
    w = int(np.argmax(need[:, j]))
    assert top[-1, j] > 1.01 * top[-2, j]
    limit = np.where(np.arange(out.arm.n) == j, 0.5 * (top[-1] + top[-2]), 2 * top[-1])
    tight = dataclasses.replace(loop, bounds=dataclasses.replace(loop.bounds, torque=tuple(limit)))
    batched = simulate_batch(tight, runs)
    assert all(r.batch == 4 for r in batched)
    assert [bool(r.violations) for r in batched] == [k == w for k in range(4)]
    (v,) = batched[w].violations
    assert v.startswith(f"|T{j + 1}|") and "certified bound" in v
    (v_alone,) = simulate(tight, runs[w]).violations
    assert v_alone.startswith(f"|T{j + 1}|")


def test_batches_depend_on_the_runs_alone_and_cover_them_in_order():
    """The split into batches (and so every number) does not depend on the workers; each batch holds at
    most STACK states, and a search round of four runs makes two batches, one per worker."""
    for count in (1, 2, 3, 4, 8, 32, 64, 80):
        for n in (2, 3, 7):
            parts = _batches(count, n)
            assert parts[0][0] == 0 and parts[-1][1] == count
            assert all(a[1] == b[0] for a, b in itertools.pairwise(parts))
            assert all(hi - lo <= max(campaign.STACK // (2 * n), 2) for lo, hi in parts)
            assert all(hi - lo >= 2 for lo, hi in parts) or count < 2
            assert len(parts) % 2 == 0 or len(parts) == 1 or 2 * (len(parts) + 1) > count  # two workers even
    assert _batches(4, 2) == [(0, 2), (2, 4)] and _batches(64, 2) == [(0, 32), (32, 64)]


@pytest.mark.parametrize("N, m", [(1, 4), (2, 4), (5, 12), (16, 8), (18, 14)])
def test_the_stacks_error_norm_bounds_every_runs_own(N, m, monkeypatch):
    """The argument of batched.py, on the tolerances `integrate_batch` gives scipy's BDF and on scipy's own
    norm (what BDF's error and Newton tests use): the stack's squared norm is the sum of the runs' own
    squared norms at rtol 1e-6, atol 1e-9, so a step the stack accepts (norm <= 1) is one every run would
    accept alone."""
    from scipy.integrate import BDF
    from scipy.integrate._ivp.common import norm

    from certify.simulation import batched

    given = {}

    class Spy(BDF):
        def __init__(self, *args, **kw):
            given.update(kw)
            super().__init__(*args, **kw)

    monkeypatch.setattr(batched, "BDF", Spy)
    b = batched.integrate_batch(lambda t, X: -X, np.ones((N, m)), 0.1, 3, 10_000)  # x' = -x, N runs
    assert b.finished and np.allclose(b.X[:, -1], np.exp(-0.1), rtol=1e-5)
    rtol, atol = given["rtol"], given["atol"]
    rng = np.random.default_rng(N * 100 + m)
    for _ in range(50):
        x = rng.normal(size=(N, m)) * 10.0 ** rng.uniform(-4, 2, size=(N, 1))
        err = rng.normal(size=(N, m)) * 10.0 ** rng.uniform(-12, -5, size=(N, 1))
        own = np.array([norm(err[i] / (batched.ATOL + batched.RTOL * np.abs(x[i]))) for i in range(N)])
        stack = norm(err.reshape(-1) / (atol + rtol * np.abs(x.reshape(-1))))
        assert stack**2 == pytest.approx(float((own**2).sum()), rel=1e-12)
        assert own.max() <= stack * (1 + 1e-12)
