"""The desired trajectory and its constants v_d = sup ||qd_d||, lambda3 = sup ||qdd_d|| (MATH.md section 2).

Derivatives are checked against finite differences of q_d; the constants against a dense time grid
independent of the one the implementation samples (they must dominate it), against exact closed forms
where those exist, and must be within 1 % of the grid maximum.
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from certify.model import desired_trajectory
from certify.model.trajectory import QUINTIC_ACCEL, QUINTIC_SPEED
from certify.spec import PointToPoint, Sinusoid, TrajectoryBounds

SLACK = 1e-9


def _fd_check(traj, t: np.ndarray, timescale: float = 1.0) -> None:
    """Central differences with steps relative to the trajectory's time scale (1 / omega, or duration)."""
    h, h2 = 1e-5 * timescale, 1e-3 * timescale
    q, qd, qdd = traj.q(t), traj.qd(t), traj.qdd(t)
    assert q.shape == qd.shape == qdd.shape == (t.size, traj.n)
    fd1 = (traj.q(t + h) - traj.q(t - h)) / (2 * h)
    fd2 = (traj.qd(t + h) - traj.qd(t - h)) / (2 * h)
    fd2q = (traj.q(t + h2) - 2 * q + traj.q(t - h2)) / h2**2
    s1 = max(1.0, np.abs(qd).max())
    s2 = max(1.0, np.abs(qdd).max())
    assert np.abs(qd - fd1).max() <= 1e-6 * s1
    assert np.abs(qdd - fd2).max() <= 1e-6 * s2
    assert np.abs(qdd - fd2q).max() <= 1e-3 * s2  # the second difference loses ~ eps / h^2 to rounding


def _grid_sup(f, t: np.ndarray, chunk: int = 200_000) -> float:
    best = 0.0
    for i in range(0, t.size, chunk):
        best = max(best, float(np.linalg.norm(f(t[i : i + chunk]), axis=1).max()))
    return best


# --- sinusoid -------------------------------------------------------------------------------------------
@st.composite
def sinusoids(draw, commensurate: bool = True):
    n = draw(st.integers(1, 4))
    fl = lambda lo, hi: st.floats(lo, hi, allow_nan=False)  # noqa: E731
    amp = [draw(fl(-1.5, 1.5)) for _ in range(n)]
    if commensurate:
        base = draw(fl(0.3, 3.0))
        omega = [base * draw(st.sampled_from([1, 1, 2, 3, 0.5, 1.5])) for _ in range(n)]
    else:
        omega = [draw(fl(0.2, 4.0)) for _ in range(n)]
    phase = [draw(fl(-np.pi, np.pi)) for _ in range(n)]
    offset = [draw(fl(-1.0, 1.0)) for _ in range(n)]
    return Sinusoid(tuple(amp), tuple(omega), tuple(phase), tuple(offset))


def _common_period(sp: Sinusoid) -> float:
    """The common period of commensurate frequencies: 2 pi D / w_min, D the lcm of the ratios'
    denominators."""
    w = np.array(sp.omega)
    ratios = [Fraction(float(x / w.min())).limit_denominator(12) for x in w]
    assert all(abs(float(r) - x / w.min()) < 1e-9 for r, x in zip(ratios, w, strict=True))
    D = math.lcm(*(r.denominator for r in ratios))
    return 2 * np.pi * D / w.min()


@settings(max_examples=30, deadline=None)
@given(sinusoids(commensurate=False))
def test_sinusoid_derivatives(sp):
    traj = desired_trajectory(sp, len(sp.amplitude))
    assert traj.explicit
    _fd_check(traj, np.linspace(-3.0, 40.0, 97), 1.0 / max(sp.omega))
    assert traj.rest_time is None and traj.goal is None or np.all(np.array(sp.amplitude) * sp.omega == 0)


@settings(max_examples=30, deadline=None)
@given(sinusoids(commensurate=True))
def test_sinusoid_constants_commensurate(sp):
    n = len(sp.amplitude)
    traj = desired_trajectory(sp, n)
    # >= 500 points per period of the fastest term (common period <= 6 pi / 0.15 s, omega <= 9): the grid's
    # max is within ~1e-4 of the sup, far inside the 1 % the upper checks allow
    t = np.linspace(0.0, _common_period(sp), 100_001)
    vmax, amax = _grid_sup(traj.qd, t), _grid_sup(traj.qdd, t)
    assert traj.v_d >= vmax - SLACK
    assert traj.lambda3 >= amax - SLACK
    assert traj.v_d <= 1.01 * vmax + SLACK
    assert traj.lambda3 <= 1.01 * amax + SLACK
    # the position box encloses q_d and is attained
    q = traj.q(t)
    box = traj.position_box
    assert box.shape == (n, 2)
    assert np.all(q >= box[:, 0] - SLACK) and np.all(q <= box[:, 1] + SLACK)


@settings(max_examples=30, deadline=None)
@given(sinusoids(commensurate=False))
def test_sinusoid_constants_at_most_the_aligned_norm(sp):
    """Any frequencies: the constants never exceed sqrt(sum coef^2) (the norm when all cosines align)."""
    traj = desired_trajectory(sp, len(sp.amplitude))
    A, w = np.array(sp.amplitude), np.array(sp.omega)
    assert traj.v_d <= np.linalg.norm(A * w) * (1 + 1e-12)
    assert traj.lambda3 <= np.linalg.norm(A * w**2) * (1 + 1e-12)


# Found by a hypothesis search over incommensurate frequencies (dense grids up to t = 2e4 s): the sampled
# sup of `_sup_norm_sinusoid` is not an upper bound of sup_t ||qd_d(t)||, which MATH.md section 2 defines
# v_d and lambda3 to be (a constant used in a proof must be an enclosure).
_BEYOND_HORIZON = Sinusoid(
    (1.28293267, -0.25872308, -0.56864492, -1.32395431),
    (1.62894137, 2.85094182, 2.55281352, 2.62221664),
    (2.90655242, -1.0270881, 1.67945363, 0.1308385),
    (0.0, 0.0, 0.0, 0.0),
)
_WITHIN_HORIZON = Sinusoid((0.0625, 1.3125, 1.5), (0.80859375, 1.0, 0.75), (0.0, 0.0, 1.0), (0.0, 0.0, 0.0))


def _rigorous(sp, n):
    from types import SimpleNamespace

    from certify.bounds.jobs import BBSettings
    from certify.bounds.trajectory_constants import trajectory_constants

    traj = desired_trajectory(sp, n)
    fake = SimpleNamespace(v_d=SimpleNamespace(sampled=traj.v_d),
                           lambda3=SimpleNamespace(sampled=traj.lambda3))
    return traj, trajectory_constants(traj, fake, BBSettings())


def test_sampled_sup_may_miss_far_peaks_but_the_rigorous_bound_does_not():
    """The sampled v_d, lambda3 are best values seen (over 200 slow periods): a peak at t = 2422 s lies beyond
    them. The rigorous bounds (the cap sqrt(sum (A w)^2) for incommensurate frequencies) cover it."""
    traj, (vd, l3) = _rigorous(_BEYOND_HORIZON, 4)
    v = np.linalg.norm(traj.qd(np.array([2422.45]))[0])
    a = np.linalg.norm(traj.qdd(np.array([17132.917]))[0])
    assert v > traj.v_d and a > traj.lambda3  # the samples are below the sup here
    assert vd.rigorous and v <= vd.bound and a <= l3.bound


def test_rigorous_bound_covers_a_peak_the_grid_missed():
    traj, (vd, _) = _rigorous(_WITHIN_HORIZON, 3)
    v = np.linalg.norm(traj.qd(np.array([229.2532]))[0])
    assert v <= vd.bound


def test_shipped_three_joint_sinusoid_problem():
    """planar3-coulomb: omega = 0.2 (4, 5, 6), common period 10 pi; a dense grid over it."""
    from pathlib import Path

    from certify.spec import load_spec

    spec = load_spec(str(Path(__file__).resolve().parents[2] / "problems" / "planar3-coulomb.yaml"))
    traj = desired_trajectory(spec.trajectory, 3)
    t = np.linspace(0.0, 10 * np.pi, 2_000_001)
    vmax, amax = _grid_sup(traj.qd, t), _grid_sup(traj.qdd, t)
    assert vmax - SLACK <= traj.v_d <= 1.01 * vmax
    assert amax - SLACK <= traj.lambda3 <= 1.01 * amax


@settings(max_examples=30, deadline=None)
@given(
    st.integers(1, 4).flatmap(
        lambda n: st.tuples(
            st.lists(st.floats(-1.5, 1.5), min_size=n, max_size=n),
            st.floats(0.2, 5.0),
            st.lists(st.floats(-np.pi, np.pi), min_size=n, max_size=n),
        )
    )
)
def test_sinusoid_equal_frequencies_exact_sup(args):
    """All omega equal: ||c * cos(wt + p)||^2 = (sum c^2 + sum c^2 cos(2(wt + p))) / 2, so
    sup = sqrt((sum c^2 + |sum c^2 exp(2 i p)|) / 2) exactly (same for the sine)."""
    amp, w, phase = args
    n = len(amp)
    sp = Sinusoid(tuple(amp), (w,) * n, tuple(phase), (0.0,) * n)
    traj = desired_trajectory(sp, n)
    c2, p = np.array(amp) ** 2, np.array(phase)
    exact = np.sqrt((c2.sum() + abs((c2 * np.exp(2j * p)).sum())) / 2)
    assert traj.v_d == pytest.approx(exact * w, rel=1e-9, abs=1e-12)
    assert traj.lambda3 == pytest.approx(exact * w**2, rel=1e-9, abs=1e-12)
    assert traj.v_d >= exact * w * (1 - 1e-12) - 1e-12


def test_shipped_sinusoid_problem():
    """planar2-payload: amplitudes 0.5, omega 1, phases 0 and 1.5708: |qd_d| = 0.5 nearly constant."""
    from pathlib import Path

    from certify.spec import load_spec

    spec = load_spec(str(Path(__file__).resolve().parents[2] / "problems" / "planar2-payload.yaml"))
    traj = desired_trajectory(spec.trajectory, 2)
    c2, p = np.array([0.25, 0.25]), np.array([0.0, 1.5708])
    exact = np.sqrt((c2.sum() + abs((c2 * np.exp(2j * p)).sum())) / 2)
    assert traj.v_d == pytest.approx(exact, rel=1e-9)
    assert traj.lambda3 == pytest.approx(exact, rel=1e-9)


# --- point to point -------------------------------------------------------------------------------------
@st.composite
def moves(draw):
    n = draw(st.integers(1, 4))
    start = draw(st.lists(st.floats(-2.0, 2.0), min_size=n, max_size=n))
    goal = draw(st.lists(st.floats(-2.0, 2.0), min_size=n, max_size=n))
    duration = draw(st.floats(0.2, 10.0))
    return PointToPoint(tuple(start), tuple(goal), duration)


def test_quintic_constants():
    assert QUINTIC_SPEED == 15.0 / 8.0
    assert QUINTIC_ACCEL == pytest.approx(10.0 / np.sqrt(3.0), rel=1e-15)
    # independently: s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5 on a fine grid
    tau = np.linspace(0.0, 1.0, 2_000_001)
    ds = 30 * tau**2 - 60 * tau**3 + 30 * tau**4
    dds = 60 * tau - 180 * tau**2 + 120 * tau**3
    assert np.abs(ds).max() == pytest.approx(15 / 8, rel=1e-12)
    assert np.abs(dds).max() == pytest.approx(10 / np.sqrt(3), rel=1e-9)


@settings(max_examples=30, deadline=None)
@given(moves())
def test_point_to_point(sp):
    n = len(sp.start)
    traj = desired_trajectory(sp, n)
    T = sp.duration
    start, goal = np.array(sp.start), np.array(sp.goal)
    dist = np.linalg.norm(goal - start)
    # derivatives, inside the move and across its ends (the quintic is C^2 there)
    _fd_check(traj, np.concatenate([np.linspace(0.01 * T, 0.99 * T, 61), [T + 0.5, 2 * T, -0.3]]), T)
    # endpoints
    assert np.allclose(traj.q(np.array([0.0])), start, atol=1e-15)
    assert np.allclose(traj.q(np.array([T])), goal, atol=1e-12)
    # constants: exact formulas, domination of a dense grid, and within 1 % of it
    assert traj.v_d == pytest.approx(15 / 8 * dist / T, rel=1e-14, abs=1e-300)
    assert traj.lambda3 == pytest.approx(10 / np.sqrt(3) * dist / T**2, rel=1e-14, abs=1e-300)
    t = np.linspace(-0.5 * T, 1.5 * T, 400_001)
    vmax, amax = _grid_sup(traj.qd, t), _grid_sup(traj.qdd, t)
    assert traj.v_d >= vmax - SLACK and traj.lambda3 >= amax - SLACK
    assert traj.v_d <= 1.01 * vmax + SLACK and traj.lambda3 <= 1.01 * amax + SLACK
    # holds the goal from rest_time on
    assert traj.rest_time == T
    assert np.array_equal(traj.goal, goal)
    after = np.array([T, T * (1 + 1e-9), 1.5 * T, 10 * T, 1e6])
    assert np.allclose(traj.q(after), goal, rtol=0, atol=1e-12)
    assert np.all(traj.qd(after) == 0.0) and np.all(traj.qdd(after) == 0.0)
    # position box: the quintic is monotone, so it stays between start and goal
    q = traj.q(t)
    box = traj.position_box
    assert np.all(q >= box[:, 0] - 1e-12) and np.all(q <= box[:, 1] + 1e-12)
    assert np.allclose(box[:, 0], np.minimum(start, goal)) and np.allclose(box[:, 1], np.maximum(start, goal))


def test_shipped_point_to_point_problem():
    from pathlib import Path

    from certify.spec import load_spec

    spec = load_spec(str(Path(__file__).resolve().parents[2] / "problems" / "slotine-li-2link.yaml"))
    traj = desired_trajectory(spec.trajectory, 2)
    dist = np.hypot(0.5236, 1.0472)
    assert traj.v_d == pytest.approx(15 / 8 * dist / 2.0, rel=1e-12)
    assert traj.lambda3 == pytest.approx(10 / np.sqrt(3) * dist / 4.0, rel=1e-12)
    assert traj.rest_time == 2.0
    assert np.allclose(traj.goal, [0.5236, 1.0472])


# --- bounds ---------------------------------------------------------------------------------------------
def test_bounds_trajectory():
    sp = TrajectoryBounds(1.25, 3.5, ((-1.0, 1.0), (-0.5, 2.0), (0.0, 0.25)))
    traj = desired_trajectory(sp, 3)
    assert not traj.explicit
    assert traj.v_d == 1.25 and traj.lambda3 == 3.5
    assert traj.rest_time is None and traj.goal is None
    assert np.array_equal(traj.position_box, np.array([[-1.0, 1.0], [-0.5, 2.0], [0.0, 0.25]]))
    for f in (traj.q, traj.qd, traj.qdd):
        with pytest.raises(ValueError):
            f(np.array([0.0]))
