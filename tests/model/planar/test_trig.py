"""The tight trigonometric forms (certify.model.planar.trig) of m1 and c_u: over small and large joint boxes
of random arms, the lower bound of lambda_min(M) is at most lambda_min, and the upper bound of ||Vm_u(q, x)||
at least that norm, at every point of a dense sample of the box (its corners included) and of the parameter
box; the second-order forms (MATH.md 8.4) are the ones that hold where boxes are small. The checks can fail:
a wrong derivative of the basis is caught."""

from __future__ import annotations

import numpy as np
import pytest

from certify.model.planar import trig
from tests.model.planar._arms import random_manipulator

SEEDS = [s for s in range(40) if s % 3 == 0 and 1 + s % 4 >= 2][:8]  # exact lengths, 2 to 4 links


def _points(rng, lo, hi, k):
    """k points of the box: its corners first, then uniform ones."""
    d = len(lo)
    corners = np.array(np.meshgrid(*[[0, 1]] * d, indexing="ij")).reshape(d, -1).T
    pts = [lo + c * (hi - lo) for c in corners]
    pts += list(rng.uniform(lo, hi, (k, d)))
    return np.array(pts)


def _thetas(arm, rng, k):
    b = arm.box
    out = [b.lo, b.hi, b.nominal]
    out += [np.where(rng.random(b.size) < 0.5, b.lo, b.hi) for _ in range(k)]
    return out


def _worst_gap(arm, lam, boxes, rng):
    """max over boxes of (bound - min sampled lambda_min): <= 0 when every bound is sound."""
    enc = arm.enclosures()
    joints = list(enc.inertial_joints)
    worst, mins = -np.inf, []
    for r, (lo, hi) in enumerate(zip(*boxes, strict=True)):
        sampled = np.inf
        for qj in _points(rng, lo, hi, 24):
            q = rng.uniform(-np.pi, np.pi, arm.n)
            q[joints] = qj
            ths = np.array(_thetas(arm, rng, 6))
            sampled = min(sampled, np.linalg.eigvalsh(arm.M(np.tile(q, (len(ths), 1)), ths))[:, 0].min())
        worst = max(worst, lam[r].min() - sampled * (1 + 1e-9) - 1e-12)
        mins.append(sampled)
    return worst, np.array(mins)


def _boxes(rng, d, N, half):
    c = rng.uniform(-np.pi, np.pi, (N, d))
    r = rng.uniform(half / 2, half, (N, d))
    return c - r, c + r


@pytest.mark.parametrize("seed", SEEDS)
def test_the_lambda_min_bound_is_sound_and_second_order_on_small_boxes(seed):
    arm = random_manipulator(seed)
    enc = arm.enclosures()
    tight = enc.tight_forms()
    assert tight is not None
    rng = np.random.default_rng(seed)
    d = len(enc.inertial_joints)
    active = 0
    for half in (0.5, 0.15, 0.04):
        lo, hi = _boxes(rng, d, 6, half)
        lam = tight.lambda_min_lower(lo, hi)
        worst, mins = _worst_gap(arm, lam, (lo, hi), rng)
        assert worst <= 0, f"a lambda_min bound above a sampled value by {worst:.3g} (half-width {half})"
        if half == 0.04:  # small boxes: the bound is close, and it is the second-order form's
            assert np.all(lam.min(axis=1) >= mins - 0.25 * np.abs(mins)), (lam.min(axis=1), mins)
            only_basis = tight.M.lambda_min_lower(lo, hi, tight.dims, second_order=False)
            active += int(np.sum(lam.min(axis=1) > only_basis.min(axis=1)))
    assert active > 0, "the second-order form never carried a bound"


def test_a_wrong_derivative_is_caught(monkeypatch):
    """Dropping the basis's derivatives (the affine part and the remainder vanish) bounds lambda_min by its
    value at the centre: above the minimum over the box, which the check sees."""
    seed = SEEDS[-1]
    arm = random_manipulator(seed)
    enc = arm.enclosures()
    tight = enc.tight_forms()
    rng = np.random.default_rng(1)
    lo, hi = _boxes(rng, len(enc.inertial_joints), 6, 0.3)
    real = trig._derivative_maps
    monkeypatch.setattr(trig, "_derivative_maps", lambda *a: [0 * D for D in real(*a)])
    lam = tight.lambda_min_lower(lo, hi)
    worst, _ = _worst_gap(arm, lam, (lo, hi), rng)
    assert worst > 0


def _norm_bounds(arm, boxes, X, second_order=True):
    """The tight upper bound of ||Vm_u(q, x)|| per box (the largest over its vertices)."""
    enc = arm.enclosures()
    lo, hi = boxes
    Vv, N = enc.vertex_counts["Vm"], len(lo)
    box = np.repeat(np.arange(N), Vv)
    return enc.tight_forms().Vm_u_norm_upper(lo, hi, box, np.tile(np.arange(Vv), N), np.repeat(X, Vv, axis=0),
                                             second_order=second_order).reshape(N, Vv).max(axis=1)


def _norm_worst(arm, boxes, X, rng, second_order=True):
    """max over boxes of (largest sampled ||Vm_u(q, x)|| - its bound), <= 0 when every bound is sound; the
    bounds and the largest sampled norms per box."""
    joints = list(arm.enclosures().inertial_joints)
    lo, hi = boxes
    ub = _norm_bounds(arm, boxes, X, second_order)
    worst, tops = -np.inf, []
    for r in range(len(lo)):
        top = 0.0
        for qj in _points(rng, lo[r], hi[r], 24):
            q = rng.uniform(-np.pi, np.pi, arm.n)
            q[joints] = qj
            ths = np.array(_thetas(arm, rng, 6))
            qs, xs = np.tile(q, (len(ths), 1)), np.tile(X[r], (len(ths), 1))
            diff = arm.Vm(qs, xs, ths) - arm.Vm(q, X[r], arm.theta_k)
            top = max(top, np.linalg.norm(diff, 2, axis=(1, 2)).max())
        worst = max(worst, top - ub[r] * (1 + 1e-9) - 1e-12)
        tops.append(top)
    return worst, ub, np.array(tops)


@pytest.mark.parametrize("seed", SEEDS)
def test_the_vm_norm_bound_is_sound_and_second_order_on_small_boxes(seed):
    """On every arm the bound is sound and close on small boxes; on arms of four links (three joints in
    the inertia) the second-order form carries some of them (with fewer joints the mean-value form is often
    exact to the digits shown by the sample, and nothing is left to win)."""
    arm = random_manipulator(seed)
    enc = arm.enclosures()
    rng = np.random.default_rng(seed + 1)
    d = len(enc.inertial_joints)
    active = 0
    for half in (0.5, 0.15, 0.04):
        lo, hi = _boxes(rng, d, 5, half)
        X = rng.normal(size=(len(lo), arm.n))
        X /= np.linalg.norm(X, axis=1, keepdims=True)
        worst, ub, tops = _norm_worst(arm, (lo, hi), X, rng)
        assert worst <= 0, f"a ||Vm_u|| bound below a sampled value by {worst:.3g} (half-width {half})"
        if half == 0.04:  # small boxes: the bound is close, and the second-order form carries some of them
            assert np.all(ub <= tops * 1.25 + 1e-9), (ub, tops)
            first = _norm_bounds(arm, (lo, hi), X, second_order=False)
            active += int(np.sum(ub < first))
    assert active > 0 or d < 3, "the second-order form never carried a bound"


def test_a_wrong_derivative_is_caught_by_the_norm_check(monkeypatch):
    """Dropping the basis's derivatives makes both forms' excess vanish (the mean-value form and the Taylor
    form collapse onto the centre's value): below the largest norm over the box, which the check sees."""
    arm = random_manipulator(SEEDS[0])  # four links
    enc = arm.enclosures()
    rng = np.random.default_rng(2)
    lo, hi = _boxes(rng, len(enc.inertial_joints), 6, 0.3)
    X = rng.normal(size=(len(lo), arm.n))
    X /= np.linalg.norm(X, axis=1, keepdims=True)
    real = trig.TrigBasisVmNorm.derivative_maps
    monkeypatch.setattr(trig.TrigBasisVmNorm, "derivative_maps",
                        lambda self, dims: [0 * D for D in real(self, dims)])
    worst, _, _ = _norm_worst(arm, (lo, hi), X, rng)
    assert worst > 0
