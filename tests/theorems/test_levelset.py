"""The ultimate level in the (||E||, ||S||) plane and W's bound on ||S|| (`certify.theorems.levelset`),
against dense floating-point grids, for coefficients drawn by hypothesis; each check also runs on a value made
too small on purpose, and must fail there.

The oracle is independent of the branch and bound: a plain grid of 801 x 801 points of the square, at each
point P(e, s) >= 0 tested in floating point; the largest V*_U at such a point is a lower estimate of c*, which
the enclosure must not fall below.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from certify.theorems.levelset import PlaneBound, s_envelope, ultimate_level, vdot_plane, w_bound

GRID = 801


def _floats(lo: float, hi: float) -> st.SearchStrategy[float]:
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False)


@st.composite
def planes(draw) -> PlaneBound:
    """Coefficients in the ranges the shipped problems span (and beyond), zeros included."""
    maybe_zero = lambda lo, hi: st.one_of(st.just(0.0), _floats(lo, hi))  # noqa: E731
    kp = draw(_floats(1.0, 5000.0))
    return PlaneBound(
        alpha=draw(_floats(0.05, 30.0)), kp=kp, kv=draw(_floats(1.0, 1000.0)),
        kp_top=kp * draw(_floats(1.0, 3.0)), m2=draw(_floats(0.01, 20.0)), m3=draw(maybe_zero(0.0, 5.0)),
        lambda3=draw(maybe_zero(0.0, 5.0)), v_d=draw(maybe_zero(0.0, 3.0)), c_u=draw(maybe_zero(0.0, 2.0)),
        c_u_prime=draw(maybe_zero(0.0, 2.0)), f_d=draw(maybe_zero(0.0, 2.0)), g0=draw(maybe_zero(0.0, 20.0)),
    )


def _grid_sup(p: PlaneBound, r1: float) -> float:
    """max V*_U over the grid points of the disc where P >= 0 (floating point)."""
    x = np.linspace(0.0, r1, GRID)
    e, s = np.meshgrid(x, x, indexing="ij")
    ok = (vdot_plane(p, e, s) >= 0.0) & (e * e + s * s <= r1 * r1)
    vu = 0.5 * p.m2 * s * s + 0.5 * p.kp_top * e * e
    return float(np.max(np.where(ok, vu, 0.0)))


def _r1(p: PlaneBound) -> float:
    """A disc radius that holds the region where P >= 0 near the origin: a few times its reach."""
    reach = (p.m3 * p.lambda3 + p.c_u_prime * p.v_d**2 + p.f_d * p.v_d + p.g0) / min(p.alpha * p.kp, p.kv)
    return max(4.0 * reach, 1e-6)


@settings(max_examples=60, deadline=None, database=None)
@given(p=planes())
def test_the_enclosure_is_never_below_a_dense_grid(p: PlaneBound):
    r1 = _r1(p)
    level = ultimate_level(p, r1)
    seen = _grid_sup(p, r1)
    assert level.level >= seen * (1 - 1e-12), (level, seen)
    # and the answer is no larger than the whole square's V*_U (it means something)
    assert level.level <= 0.5 * (p.m2 + p.kp_top) * r1 * r1 * (1 + 1e-12)


@pytest.mark.parametrize("factor", [0.9, 0.5])
def test_the_grid_check_can_fail(factor: float):
    """An enclosure made 10 % (or 50 %) too small is caught by the same grid on a payload-like plane."""
    p = PlaneBound(0.25, 400.0, 100.0, 400.0, 1.96, 0.49, 0.5, 0.5, 0.166, 0.166, 0.0, 4.83)
    r1 = _r1(p)
    level = ultimate_level(p, r1).level
    assert _grid_sup(p, r1) > factor * level
    assert level <= _grid_sup(p, r1) * 1.01  # and it is tight: within 1 % of what the grid sees


def test_the_plane_beats_the_ball_where_m2_is_small():
    """At planar2-payload's constants and its old design (alpha 0.25, Kp 400 I, Kv 100 I), (16b)'s ball gave
    ||E|| <= 0.0514 rad; the plane's level gives half of it."""
    p = PlaneBound(0.2500042325162945, 400.0, 99.9999999, 400.0, 1.95609388998562, 0.48896867679955386,
                   0.500499542641381, 0.500499542641381, 0.1658485667710872, 0.1658485667710872, 0.0,
                   4.830864751780997)
    level = ultimate_level(p, 0.05137487564349355)
    assert level.converged
    e = math.sqrt(2 * level.level / 400.0)
    assert 0.0255 < e < 0.0259


@settings(max_examples=60, deadline=None, database=None)
@given(p=planes(), m1_frac=_floats(0.001, 1.0), e_env=_floats(1e-5, 0.5), s0=_floats(0.0, 0.5))
def test_w_bound_is_negative_where_the_argument_needs_it(p: PlaneBound, m1_frac, e_env, s0):
    """Where s_envelope proves ||S|| <= b: W decreases on the whole boundary interval it reasons about,
    checked on a dense grid in floating point, and b >= s0 sqrt(m2 / m1) (W(0) is below the level)."""
    m1 = p.m2 * m1_frac
    s_env = 50.0 * (e_env + s0 + 1e-3) * math.sqrt(p.m2 / m1)
    b = s_envelope(p, m1, e_env, s_env, s0)
    if b is None:
        return
    ratio = math.sqrt(p.m2 / m1)
    s_lo = b / ratio
    assert s_lo >= s0 * (1 - 1e-12)
    cap = min(b, s_env)
    s = np.linspace(s_lo, cap, 2001)
    # s_lo may sit at phi's root to the last bit (the proof decides it in intervals): relative slack 1e-9
    wb = w_bound(p, e_env, s)
    scale = 2.0 * p.kv * s * s + wb  # kv s^2 + s (kp_top e + h): the sizes of the terms
    assert np.all(wb <= 1e-9 * scale)


def test_the_w_check_can_fail():
    """A bound on ||S|| made 30 % too small puts its own boundary where W may grow: the grid sees it."""
    p = PlaneBound(4.0, 50.0, 200.0, 50.0, 8.2, 1.56, 1.69, 1.1, 0.5, 0.5, 0.0, 0.0)
    m1, e_env, s0 = 0.113, 0.05, 0.0
    b = s_envelope(p, m1, e_env, 100.0, s0)
    assert b is not None
    s_lo = 0.7 * b / math.sqrt(p.m2 / m1)
    assert w_bound(p, e_env, s_lo) > 0.0


def test_no_model_error_gives_the_origin():
    p = PlaneBound(1.0, 10.0, 10.0, 10.0, 1.0, *([0.0] * 7))
    assert ultimate_level(p, 1.0).level <= 1e-10


def test_a_budget_that_runs_out_still_bounds():
    p = PlaneBound(0.25, 400.0, 100.0, 400.0, 1.96, 0.49, 0.5, 0.5, 0.166, 0.166, 0.0, 4.83)
    r1 = _r1(p)
    short = ultimate_level(p, r1, budget=50)
    assert not short.converged
    assert short.level >= ultimate_level(p, r1).level
    assert short.level >= _grid_sup(p, r1)


# ---- the torque bound over the certified ellipse (certify.theorems.torque.torque_on_level) ---------------
@pytest.fixture(scope="module")
def torque_case():
    from tests.conftest import fast_outcome

    out = fast_outcome("slotine-li-torque")
    return out.constants, out.design


@settings(max_examples=80, deadline=None, database=None)
@given(r=_floats(0.0, 1.0), phi=_floats(0.0, math.pi / 2), cap=_floats(0.05, 1.5))
def test_the_ellipse_bound_covers_every_point_of_the_ellipse(torque_case, r, phi, cap):
    """torque_bound at any (e, s) of the quarter ellipse (and below the cap on ||S||) is at most
    torque_on_level's bound, per joint."""
    from certify.theorems.torque import torque_bound, torque_on_level

    c, d = torque_case
    e_env, s_axis = 0.05, 1.0
    s_cap = s_axis * cap
    e, s = r * e_env * math.cos(phi), min(r * s_axis * math.sin(phi), s_cap)
    inner = torque_bound(c, d.alpha, d.Kp, d.Kv, e, s)
    outer = torque_on_level(c, d.alpha, d.Kp, d.Kv, e_env, s_axis, s_cap=s_cap)
    assert np.all(inner <= outer * (1 + 1e-12))


def test_the_ellipse_check_can_fail(torque_case):
    """The box corner (e_env, s_axis) lies outside the ellipse: its torque exceeds the ellipse's bound, so the
    check above would catch a bound that used the box, and the ellipse is measurably tighter than the box."""
    from certify.theorems.torque import torque_bound, torque_on_level

    c, d = torque_case
    corner = torque_bound(c, d.alpha, d.Kp, d.Kv, 0.05, 1.0)
    ellipse = torque_on_level(c, d.alpha, d.Kp, d.Kv, 0.05, 1.0)
    assert np.all(ellipse < corner)
    # a bound that took each arc's sine at its left end (4 arcs) misses the top of the ellipse, and the points
    # the property test draws there see it
    arcs = [k * math.pi / 8 for k in range(4)]
    wrong = np.max([torque_bound(c, d.alpha, d.Kp, d.Kv, 0.05 * math.cos(a), math.sin(a)) for a in arcs],
                   axis=0)
    top = torque_bound(c, d.alpha, d.Kp, d.Kv, 0.0, 1.0)
    assert np.any(top > wrong) and np.all(top <= ellipse)


# ---- what the committed certificates say of the two bounds -----------------------------------------------
def _committed():
    from tests.conftest import ROOT

    return sorted((ROOT / "reports").glob("*/certificate.json"))


@pytest.mark.parametrize("path", _committed(), ids=lambda p: p.parent.name)
def test_the_plane_never_does_worse_than_the_ball(path):
    """Every committed certificate's ultimate level is at most (16b)'s lambda_U r1^2 and its ultimate bound on
    ||E|| at most (16b)'s, as docs/math.md proves (P <= (16b)'s right side at every point); on every shipped
    problem the plane is in fact at least 1.8 times tighter on ||E|| (measured: 1.85 to 11.9)."""
    import json

    t1 = json.loads(path.read_text())["theorem1"]
    assert t1["ultimate_level"] <= t1["lambda_U"] * t1["r1"] ** 2 * (1 + 1e-12)
    assert t1["ultimate_bound_E"] <= t1["ultimate_bound_E_16b"]
    assert t1["ultimate_bound_E_16b"] >= 1.8 * t1["ultimate_bound_E"]


# ---- the shifted function V_b (certify.theorems.levelset.shifted_level) -----------------------------------
@st.composite
def shifted(draw):
    """A shifted plane at a share of alpha, with the constants c_k and m1 (m1 <= m2) drawn too."""
    from certify.theorems.levelset import shifted_plane

    p = draw(planes())
    b = p.alpha * draw(_floats(0.02, 0.98))
    m1 = p.m2 * draw(_floats(0.001, 1.0))
    return shifted_plane(p, b, draw(_floats(0.0, 5.0)), m1, p.kv * draw(_floats(1.0, 3.0)))


def _shifted_grid_sup(sp, e_max: float, z_max: float) -> float:
    """max V_bU over the grid points of the box where P_b >= 0 (floating point)."""
    from certify.theorems.levelset import vdot_shifted

    e, z = np.meshgrid(np.linspace(0.0, e_max, GRID), np.linspace(0.0, z_max, GRID), indexing="ij")
    ok = vdot_shifted(sp, e, z) >= 0.0
    vu = 0.5 * sp.plane.m2 * z * z + 0.5 * sp.k_top * e * e
    return float(np.max(np.where(ok, vu, 0.0)))


@settings(max_examples=60, deadline=None, database=None)
@given(sp=shifted(), e_frac=_floats(0.05, 1.0), z_frac=_floats(0.05, 1.0))
def test_the_shifted_enclosure_is_never_below_a_dense_grid(sp, e_frac, z_frac):
    from certify.theorems.levelset import shifted_level

    r = _r1(sp.plane)
    e_max, z_max = e_frac * r, z_frac * r * (1.0 + sp.plane.alpha)
    level = shifted_level(sp, e_max, z_max)
    seen = _shifted_grid_sup(sp, e_max, z_max)
    assert level.level >= seen * (1 - 1e-12), (level, seen)
    assert level.level <= 0.5 * (sp.plane.m2 * z_max**2 + sp.k_top * e_max**2) * (1 + 1e-12)


def test_the_shifted_coefficients_are_weyl_bounds():
    """k and k_top bound the extreme eigenvalues of Kp + (alpha - b) Kv for symmetric gains with those
    spectra; a k made 10 % too large is above lambda_min for some pair (the check can fail)."""
    from certify.theorems.levelset import shifted_plane

    rng = np.random.default_rng(3)
    worst_low = np.inf
    for _ in range(200):
        Q1, _ = np.linalg.qr(rng.normal(size=(3, 3)))
        Q2, _ = np.linalg.qr(rng.normal(size=(3, 3)))
        Kp = Q1 @ np.diag(rng.uniform(10, 100, 3)) @ Q1.T
        Kv = Q2 @ np.diag(rng.uniform(5, 50, 3)) @ Q2.T
        lp, lv = np.linalg.eigvalsh(Kp), np.linalg.eigvalsh(Kv)
        p = PlaneBound(2.0, lp[0], lv[0], lp[-1], 1.0, *([0.0] * 7))
        sp = shifted_plane(p, 0.5, 0.0, 0.5, lv[-1])
        lk = np.linalg.eigvalsh(Kp + 1.5 * Kv)
        assert sp.k <= lk[0] * (1 + 1e-12) and sp.k_top >= lk[-1] * (1 - 1e-12)
        worst_low = min(worst_low, lk[0] / sp.k)
    assert worst_low < 1.1  # Weyl's bound is attained nearly: 1.1 k would exceed lambda_min somewhere


def test_the_shifted_grid_check_can_fail():
    """A shifted level made 10 % too small is caught by the grid on a payload-like plane."""
    from certify.theorems.levelset import shifted_level, shifted_plane

    p = PlaneBound(4.0, 50.0, 200.0, 50.0, 8.2, 1.56, 1.69, 1.1, 0.5, 0.5, 0.0, 0.0)
    sp = shifted_plane(p, 2.0, 2.0, 0.113, 200.0)
    level = shifted_level(sp, 0.05, 1.0).level
    seen = _shifted_grid_sup(sp, 0.05, 1.0)
    assert seen > 0 and 0.9 * level < seen <= level


def test_the_shifted_function_beats_v_star_on_slotine_li():
    """On the Slotine-Li arm the shifted function's ultimate bound on ||E|| is below V*'s at the same design
    (the reason it exists: there m1 is small, the alpha large, and the cross term of V* binds)."""
    from tests.conftest import fast_outcome

    t1 = fast_outcome("slotine-li-2link").theorem1
    assert t1.shift is not None and 0 < t1.shift < t1.lemma.alpha
    assert t1.ultimate_E < t1.ultimate_E_V
