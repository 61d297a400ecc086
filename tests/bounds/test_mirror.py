"""The arm's mirror symmetry: when a planar arm is its own mirror image (`Enclosures.mirror_symmetric`), the
searches of M's and Vm_u's extremes cover half the joint box (`certify.bounds.rigorous._half`).

The symmetry itself against the float dynamics (which the Pinocchio tests pin), the flag on arms that are and
are not symmetric, the halving rule, and the bounds over the half box against a dense sample over the whole
box, once for a symmetric arm and once for an asymmetric arm whose flag is forced (which must fail: the check
can catch a wrong flag).
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from certify.bounds.branch_and_bound import maximize_bound
from certify.bounds.evaluators import c_u_upper, m2_upper
from certify.bounds.rigorous import MIRROR_NOTE, _note, _starting_boxes
from certify.model import manipulator_for
from certify.model.planar.intervals import IntervalArm
from certify.spec import Friction, Link, Payload, PlanarRobot, Uncertain


def _u(nominal: float, lo: float | None = None, hi: float | None = None) -> Uncertain:
    lo, hi = (nominal, nominal) if lo is None else (lo, hi)
    return Uncertain(float(nominal), float(lo), float(hi), Fraction(str(lo)), Fraction(str(hi)),
                     Fraction(str(nominal)))


def _arm(rng, n, cy=None, limits=None):
    """A random planar arm: masses +-20 %, a payload in [0, 1] kg; lateral centres of mass ``cy`` (one
    Uncertain per link; default 0 +- 2 cm on the last link, exact 0 elsewhere)."""
    length, mass, cx = rng.uniform(0.3, 1.2, n), rng.uniform(0.5, 2, n), rng.uniform(0.1, 0.6, n)
    inertia = rng.uniform(0.01, 0.1, n)
    if cy is None:
        cy = [_u(0.0)] * (n - 1) + [_u(0.0, -0.02, 0.02)]
    links = tuple(
        Link(length=_u(round(length[i], 3)), mass=_u(mass[i], 0.8 * mass[i], 1.2 * mass[i]),
             com_x=_u(round(cx[i], 3)), com_y=cy[i], inertia=_u(inertia[i]))
        for i in range(n)
    )
    robot = PlanarRobot(gravity=_u(9.81), links=links, payload=Payload(_u(0.5, 0.0, 1.0)),
                        joint_limits=limits,
                        friction=Friction(viscous=(_u(0.0),) * n, coulomb=(0.0,) * n, disturbance=0.0))
    return manipulator_for(robot)


def _mirror(arm, theta: np.ndarray) -> np.ndarray:
    out = np.array(theta, float, copy=True)
    out[..., arm.layout.com_y] *= -1
    return out


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 10_000), st.integers(2, 4))
def test_a_symmetric_arm_is_its_own_mirror_image(seed, n):
    """``M(-q; mirror theta) = M(q; theta)`` and ``Vm(-q, v; mirror theta) = -Vm(q, v; theta)`` at random
    states and parameters of the box; the mirror keeps the box and the nominal, and the flag says so."""
    rng = np.random.default_rng(seed)
    arm = _arm(rng, n)
    assert arm.enclosures().mirror_symmetric
    b = arm.box
    np.testing.assert_array_equal(_mirror(arm, arm.theta_k), arm.theta_k)
    for _ in range(20):
        th = rng.uniform(b.lo, b.hi)
        mt = _mirror(arm, th)
        assert np.all(b.lo <= mt) and np.all(mt <= b.hi)
        q, v = rng.uniform(-4, 4, n), rng.normal(size=n)
        scale = 1 + np.abs(arm.M(q, th)).max()
        np.testing.assert_allclose(arm.M(-q, mt), arm.M(q, th), rtol=0, atol=1e-13 * scale)
        np.testing.assert_allclose(arm.Vm(-q, v, mt), -arm.Vm(q, v, th), rtol=0, atol=1e-12 * scale)
    # without the mirror of theta the identity fails on an arm with lateral offsets: the test can fail
    th = b.hi.copy()
    q, v = np.full(n, 0.7), np.ones(n)
    assert np.abs(arm.Vm(-q, v, th) + arm.Vm(q, v, th)).max() > 1e-6


def test_the_flag_holds_only_for_a_mirror_image_of_the_arm():
    rng = np.random.default_rng(3)
    assert _arm(rng, 3, cy=[_u(0.0)] * 3).enclosures().mirror_symmetric
    assert _arm(rng, 3).enclosures().mirror_symmetric
    assert not _arm(rng, 3, cy=[_u(0.0), _u(0.01), _u(0.0)]).enclosures().mirror_symmetric  # offset
    assert not _arm(rng, 3, cy=[_u(0.0), _u(0.0), _u(0.0, -0.02, 0.03)]).enclosures().mirror_symmetric
    assert not _arm(rng, 3, cy=[_u(0.01, -0.01, 0.03)] + [_u(0.0)] * 2).enclosures().mirror_symmetric


def test_half_the_box_only_for_a_symmetric_arm_on_a_symmetric_box():
    rng = np.random.default_rng(4)
    full = np.tile([-np.pi, np.pi], (3, 1))
    sym = _arm(rng, 3)
    boxes = _starting_boxes(sym.enclosures(), full)
    lo, hi = boxes["inertial_half"]
    np.testing.assert_array_equal(lo, [[0.0, -np.pi]])  # the first widest inertial joint, q2
    np.testing.assert_array_equal(hi, [[np.pi, np.pi]])
    assert np.all(boxes["faces_half"][0][:, 0] == 0.0) and _note(boxes) == MIRROR_NOTE
    np.testing.assert_array_equal(boxes["inertial"][0], [[-np.pi, -np.pi]])  # the full box stays for others
    limited = np.array([[-1.0, 1.0], [-2.0, 1.5], [-0.5, 0.5]])  # q2's range is not symmetric
    assert _note(_starting_boxes(sym.enclosures(), limited)) == ""
    symmetric_limits = np.array([[-1.0, 1.0], [-0.5, 0.5], [-2.0, 2.0]])
    np.testing.assert_array_equal(_starting_boxes(sym.enclosures(), symmetric_limits)["inertial_half"][0],
                                  [[-0.5, 0.0]])  # q3 is the widest
    asym = _arm(rng, 3, cy=[_u(0.0), _u(0.05), _u(0.0)])
    assert _note(_starting_boxes(asym.enclosures(), full)) == ""


def _dense_m2(arm, n_grid=721) -> float:
    """sup lambda_max(M) of a two-link arm over q2 and every vertex of its parameters (payload, masses)."""
    b = arm.box
    idx = [i for i in range(b.size) if b.hi[i] > b.lo[i]]
    best = 0.0
    for corner in np.ndindex(*(2,) * len(idx)):
        th = arm.theta_k.copy()
        th[idx] = np.where(np.array(corner) == 1, b.hi[idx], b.lo[idx])
        q = np.stack([np.zeros(n_grid), np.linspace(-np.pi, np.pi, n_grid)], axis=-1)
        best = max(best, float(np.linalg.eigvalsh(arm.M(q, th))[:, -1].max()))
    return best


def _half_search(arm, evaluate, key, boxes=2_000) -> float:
    enc = arm.enclosures()
    sb = _starting_boxes(enc, np.tile([-np.pi, np.pi], (arm.n, 1)))
    lo, hi, *tags = sb[key]
    tags = tags[0] if tags else [0]
    return maximize_bound(evaluate, lo, hi, tags, 0.0, vertices=evaluate.vertices, blocks=evaluate.blocks,
                          max_boxes=boxes, floor=False, split_weights=evaluate.split_weights).bound


def test_the_half_box_bounds_the_whole_box_and_a_wrong_flag_is_caught(monkeypatch):
    """m2 over half the box against a dense sample over the whole box: above it for a symmetric arm; for an
    arm with large lateral offsets whose flag is forced, below it (the sup sits on the other half)."""
    rng = np.random.default_rng(5)
    sym = _arm(rng, 2)
    bound = _half_search(sym, m2_upper(sym.enclosures()), "inertial_half")
    dense = _dense_m2(sym)
    assert dense <= bound <= dense * 1.02

    skew = _arm(rng, 2, cy=[_u(0.0), _u(0.5)])
    assert _note(_starting_boxes(skew.enclosures(), np.tile([-np.pi, np.pi], (2, 1)))) == ""
    monkeypatch.setattr(IntervalArm, "mirror_symmetric", property(lambda self: True))
    wrong = _half_search(skew, m2_upper(skew.enclosures()), "inertial_half")
    assert wrong < _dense_m2(skew)


@pytest.mark.parametrize("seed", [0, 1])
def test_c_u_over_half_the_box_bounds_dense_values_on_the_other_half(seed):
    """c_u over half the box (q2 >= 0) against ``||Vm_u(q, v)||`` at random q with q2 < 0, unit v and every
    parameter vertex, on symmetric three-link arms with an uncertain lateral centre of mass."""
    rng = np.random.default_rng(seed)
    arm = _arm(rng, 3)
    enc = arm.enclosures()
    bound = _half_search(arm, c_u_upper(enc, enc.tight_forms()), "faces_half", boxes=600)
    b = arm.box
    idx = [i for i in range(b.size) if b.hi[i] > b.lo[i]]
    q = rng.uniform(-np.pi, np.pi, (4000, 3))
    q[:, 1] = -np.abs(q[:, 1])
    v = rng.normal(size=(4000, 3))
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    for corner in np.ndindex(*(2,) * len(idx)):
        th = arm.theta_k.copy()
        th[idx] = np.where(np.array(corner) == 1, b.hi[idx], b.lo[idx])
        Vu = arm.Vm(q, v, th) - arm.Vm(q, v, arm.theta_k)
        assert np.linalg.norm(Vu, 2, axis=(-2, -1)).max() <= bound
