"""`certify.model.spatial.intervals.SpatialEnclosures`, the interval face of spatial arms, against the float
model (`SpatialArm.M`, `G`, `dG`, `christoffel`) and Pinocchio.

Random DH arms (2 to 7 joints, both conventions) with masses certain or uncertain (+-10 %, or 0), centres
of mass and principal inertias (consistent tensors, randomly rotated) some with ranges, rotors certain or
uncertain, a payload (inertia absolute or per kilogram) and gravity written as decimals (-9.81 is not a
double). Over random joint boxes (some a single point, some 1e-6 wide) and parameter vertices (vertex v:
the parts ``enc.vertices.enumerated[b]`` at the upper end of their mass range where bit b of v is set, the
lower end otherwise; every other entry of theta anywhere in its box), at sampled joints (noise coordinates
at the box's corners and inside; the joints a quantity ignores anywhere), the float model's value must lie
in each interval enclosure and in each `Taylor` form at the same scaled coordinates, up to the float
model's own rounding: ``TOL`` relative to the quantity's scale.

Also: the Taylor remainder of M shrinks like the box's size squared, the slopes are the derivatives, the
enclosures hold on the shipped PUMA 560 (puma560-payload.yaml) and on batches large enough to be
cut into chunks.
"""

from __future__ import annotations

from fractions import Fraction
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from certify.model.spatial import from_spec
from certify.model.spatial.intervals import SpatialEnclosures
from certify.spec import load
from certify.spec.types import (
    Body,
    BodyInertia,
    DHJoint,
    DHRobot,
    Friction,
    SpatialPayload,
    Uncertain,
    Written,
)

TOL = 1e-10  # the float model's rounding, relative to the quantity's scale (the enclosures are exact)
KEYS = ((0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2))
ROOT = Path(__file__).resolve().parents[3]
PUMA = ROOT / "problems" / "puma560-payload.yaml"
seeds = st.integers(0, 2**32 - 1)
conventions = st.sampled_from(["standard", "modified"])


# ---- random arms ----------------------------------------------------------------------------------------


def _dec(x: float) -> Fraction:
    return Fraction(f"{x:.6g}")


def _u(nominal: float, spread: float = 0.0) -> Uncertain:
    """An uncertain number written as decimals (the doubles the nearest ones)."""
    n = _dec(nominal)
    lo, hi = (n, n) if spread == 0 else (n - _dec(spread), n + _dec(spread))
    return Uncertain(float(n), float(lo), float(hi), lo, hi, n)


def _rotation(rng) -> np.ndarray:
    Q, R = np.linalg.qr(rng.normal(size=(3, 3)))
    Q = Q * np.sign(np.diag(R))
    return Q if np.linalg.det(Q) > 0 else -Q


def _inertia(rng, scale: float, ranged: bool) -> BodyInertia:
    """A consistent inertia (principal moments obeying the triangle inequality, randomly rotated), its
    diagonal entries given small ranges when ``ranged``."""
    a, b = rng.uniform(0.1, 1, 2) * scale
    Q = _rotation(rng)
    I = Q @ np.diag([a, b, rng.uniform(abs(a - b), a + b)]) @ Q.T
    return BodyInertia(*(_u(float(I[i, j]), 0.01 * scale if ranged and i == j else 0.0) for i, j in KEYS))


def _robot(rng, n: int, convention: str, per_kg: bool, gravity=("0", "0", "-9.81"), p_uncertain=0.6,
           p_massless=0.1) -> DHRobot:
    """A random DH arm: masses uncertain (+-10 %) with probability p_uncertain, 0 with p_massless."""
    angles = [0.0, np.pi / 2, -np.pi / 2, np.pi]
    joints = []
    for _ in range(n):
        alpha = float(rng.choice(angles)) if rng.random() < 0.5 else float(rng.uniform(-np.pi, np.pi))
        a, d = (float(x) if rng.random() < 0.8 else 0.0 for x in rng.uniform(-0.5, 0.5, 2))
        armature = float(rng.uniform(0, 0.5))
        joints.append(DHJoint(a, d, alpha, float(rng.uniform(-1, 1)), None,
                              _u(armature, 0.1 * armature if rng.random() < 0.5 else 0.0)))
    links = []
    for _ in range(n):
        m = float(rng.uniform(0.3, 10)) if rng.random() >= p_massless else 0.0
        com = tuple(_u(float(c), 0.01 if rng.random() < 0.3 else 0.0) for c in rng.uniform(-0.3, 0.3, 3))
        links.append(Body(_u(m, 0.1 * m if rng.random() < p_uncertain else 0.0), com,
                          _inertia(rng, 0.2, rng.random() < 0.3)))
    mass = [_u(1.0, 1.0), _u(1.5, 0.5), _u(0.8)][int(rng.integers(0, 3 if p_uncertain < 1 else 2))]
    payload = SpatialPayload(mass, tuple(_u(float(c), 0.005 * int(rng.integers(0, 2)))
                                         for c in rng.uniform(-0.1, 0.1, 3)),
                             _inertia(rng, 0.002 if per_kg else 0.02, rng.random() < 0.3), per_kg)
    friction = Friction(tuple(_u(0.1) for _ in range(n)), (0.0,) * n, 0.0)
    return DHRobot(convention, tuple(Written(Fraction(g)) for g in gravity), tuple(joints), tuple(links),
                   payload, friction)


def _gravity(rng) -> tuple[str, str, str]:
    if rng.random() < 0.5:
        return ("0", "0", "-9.81")
    g = rng.normal(size=3)
    g = 9.81 * g / np.linalg.norm(g)
    return tuple(f"{x:.3f}" for x in g)


def _arm(seed: int, n: int, convention: str, per_kg: bool):
    rng = np.random.default_rng(seed)
    arm = from_spec(_robot(rng, n, convention, per_kg, _gravity(rng)))
    return rng, arm, SpatialEnclosures(arm)


def _boxes(rng, N: int, d: int):
    """N joint boxes (N, d): widths from 0 (a point) through 1e-6 to 0.8, anywhere in [-4, 4] (some a turn
    further)."""
    lo = rng.uniform(-4, 4, (N, d)) + 2 * np.pi * rng.integers(-1, 2, (N, d)) * (rng.random((N, d)) < 0.2)
    w = rng.choice([0.0, 1e-6, 0.05, 0.3, 0.8], (N, d))
    return lo, lo + w


def _theta(rng, arm, enc, v: int, K: int) -> np.ndarray:
    """K parameter vectors at vertex v: the enumerated parts' masses at the ends bit b of v says, every other
    entry uniform in its box (its ends included)."""
    box = arm.box
    th = rng.uniform(box.lo, box.hi, (K, box.size))
    ends = rng.random((K, box.size)) < 0.3
    th = np.where(ends, np.where(rng.random((K, box.size)) < 0.5, box.lo, box.hi), th)
    for b, part in enumerate(enc.vertices.enumerated):
        idx = arm.parts[part].mass
        th[:, idx] = box.hi[idx] if (v >> b) & 1 else box.lo[idx]
    return th


def _joints(rng, arm, lo, hi, cols, K: int):
    """K joint vectors in the box [lo, hi] (on the columns cols; the other joints anywhere) and their
    scaled coordinates eps = (q - mid) / r, r the half-width: corners, faces and inside."""
    d = len(cols)
    mid, r = lo + (hi - lo) / 2, (hi - lo) / 2
    eps = rng.uniform(-1, 1, (K, d))
    eps = np.where(rng.random((K, d)) < 0.5, np.sign(eps), eps)
    q = rng.uniform(-4, 4, (K, arm.n))
    q[:, list(cols)] = np.clip(mid + r * eps, lo, hi)
    return q, np.where(r > 0, (q[:, list(cols)] - mid) / np.where(r > 0, r, 1.0), 0.0)


def _scale(*xs) -> float:
    return max(max(float(np.max(np.abs(x))) for x in xs), 1e-300)


def _assert_in(iv, value, scale, what):
    """value (K, *F) in the intervals (*F), up to TOL * scale."""
    low = np.max(iv.inf - value)
    high = np.max(value - iv.sup)
    assert max(low, high) <= TOL * scale, (what, low / scale, high / scale)


def _assert_taylor(T, i, w, eps, value, scale, what):
    """value (K, *F) within center + eps . slopes +- remainder of box i, vertex slot w."""
    lin = T.center[i, w] + np.tensordot(eps, T.slopes[i, w], 1)
    excess = np.max(np.abs(value - lin) - T.remainder[i, w])
    assert excess <= TOL * scale, (what, excess / scale)
    assert np.all(np.isfinite(T.remainder[i, w])) and np.all(T.remainder[i, w] >= 0), what


# ---- the inertial quantities ----------------------------------------------------------------------------


@settings(max_examples=8, deadline=None)
@given(seeds, st.integers(2, 7), conventions, st.booleans(), st.booleans())
def test_inertial_enclosures_hold_the_float_model(seed, n, convention, per_kg, all_vertices):
    """M, M_u, M_k, the Christoffel symbols (Vm_u_coefficients, Vm_k_coefficients), Vm at directions
    (Vm_u_at, Vm_k_at) and the Taylor forms of M, M_u and C_u, at given vertices (N, W) or all of them;
    against `SpatialArm` and, for M and Vm, Pinocchio."""
    rng, arm, enc = _arm(seed, n, convention, per_kg)
    cols = enc.inertial_joints
    assert cols == tuple(range(1, n))
    V, N, K = enc.vertex_count, 2, 6
    assert V == 2 ** len(enc.vertices.enumerated) and V <= 8
    lo, hi = _boxes(rng, N, len(cols))
    verts = None if all_vertices else rng.integers(0, V, (N, 2))
    slots = np.broadcast_to(np.arange(V), (N, V)) if all_vertices else verts
    M, M_u, C_u = enc.M(lo, hi, verts), enc.M_u(lo, hi, verts), enc.Vm_u_coefficients(lo, hi, verts)
    M_k, C_k = enc.M_k(lo, hi), enc.Vm_k_coefficients(lo, hi)
    W = slots.shape[1]
    assert M.inf.shape == M_u.inf.shape == (N, W, n, n) and C_u.inf.shape == (N, W, n, n, n)
    assert M_k.inf.shape == (N, 1, n, n) and C_k.inf.shape == (N, 1, n, n, n)
    T = {q: enc.affine(q, lo, hi, verts) for q in ("M", "M_u", "C_u")}
    assert T["M"].slopes.shape == (N, W, n - 1, n, n) and T["C_u"].center.shape == (N, W, n, n, n)
    dirs = rng.normal(size=(N, 3, n)) * 2
    Vu, Vk = enc.Vm_u_at(C_u, dirs, verts), enc.Vm_k_at(C_k, dirs)
    assert Vu.inf.shape == (N, W, 3, n, n) and Vk.inf.shape == (N, 1, 3, n, n)
    known = arm.theta_k
    for i in range(N):
        q, eps = _joints(rng, arm, lo[i], hi[i], cols, K)
        Mk, Ck = arm.M(q, known), arm.christoffel(q, known)
        _assert_in(M_k[i, 0], Mk, _scale(Mk), "M_k")
        _assert_in(C_k[i, 0], Ck, _scale(Ck), "C_k")
        Vm_k = np.einsum("kijl,di->kdlj", Ck, dirs[i])
        _assert_in(Vk[i, 0], Vm_k, _scale(Vm_k), "Vm_k")
        for w in range(W):
            th = _theta(rng, arm, enc, int(slots[i, w]), K)
            Mt, Ct = arm.M(q, th), arm.christoffel(q, th)
            sM, sC = _scale(Mt, Mk), _scale(Ct, Ck)
            _assert_in(M[i, w], Mt, sM, "M")
            _assert_in(M_u[i, w], Mt - Mk, sM, "M_u")
            _assert_in(C_u[i, w], Ct - Ck, sC, "C_u")
            Vm_u = np.einsum("kijl,di->kdlj", Ct - Ck, dirs[i])
            _assert_in(Vu[i, w], Vm_u, sC * np.abs(dirs).max() * n, "Vm_u")
            _assert_taylor(T["M"], i, w, eps, Mt, sM, "Taylor M")
            _assert_taylor(T["M_u"], i, w, eps, Mt - Mk, sM, "Taylor M_u")
            _assert_taylor(T["C_u"], i, w, eps, Ct - Ck, sC, "Taylor C_u")
    # Pinocchio, independently of certify's chain, at one point of box 0 and its first vertex slot
    q, _ = _joints(rng, arm, lo[0], hi[0], cols, 1)
    th = _theta(rng, arm, enc, int(slots[0, 0]), 1)[0]
    v = rng.normal(size=n)
    model, model_k = arm.pinocchio_model(th), arm.pinocchio_model(known)
    data, data_k = model.createData(), model_k.createData()
    Mp = np.array(pin.crba(model, data, q[0]))
    Mp = np.triu(Mp) + np.triu(Mp, 1).T
    _assert_in(M[0, 0], Mp[None], _scale(Mp), "M (Pinocchio)")
    Cp = (np.array(pin.computeCoriolisMatrix(model, data, q[0], v))
          - np.array(pin.computeCoriolisMatrix(model_k, data_k, q[0], v)))
    Vp = enc.Vm_u_at(C_u[:1], v[None, None], None if verts is None else verts[:1])
    _assert_in(Vp[0, 0], Cp[None], _scale(arm.Vm(q[0], v, th)), "Vm_u (Pinocchio)")


# ---- gravity --------------------------------------------------------------------------------------------


@settings(max_examples=6, deadline=None)
@given(seeds, st.integers(2, 7), conventions, st.booleans(), st.booleans())
def test_gravity_enclosures_hold_the_float_model(seed, n, convention, per_kg, all_vertices):
    """G_u, dG_u, G_k and the Taylor forms of G_u and dG_u over the gravity joints (every joint, or all but
    the first when its axis is along gravity), against `SpatialArm` and Pinocchio."""
    rng, arm, enc = _arm(seed, n, convention, per_kg)
    cols = enc.gravity_joints
    assert cols in (tuple(range(n)), tuple(range(1, n)))
    V, N, K = enc.vertex_count, 2, 6
    lo, hi = _boxes(rng, N, len(cols))
    verts = None if all_vertices else rng.integers(0, V, (N, 2))
    slots = np.broadcast_to(np.arange(V), (N, V)) if all_vertices else verts
    W = slots.shape[1]
    G_u, dG_u, G_k = enc.G_u(lo, hi, verts), enc.dG_u(lo, hi, verts), enc.G_k(lo, hi)
    assert G_u.inf.shape == (N, W, n) and dG_u.inf.shape == (N, W, n, n) and G_k.inf.shape == (N, 1, n)
    T = {q: enc.affine(q, lo, hi, verts) for q in ("G_u", "dG_u")}
    known = arm.theta_k
    for i in range(N):
        q, eps = _joints(rng, arm, lo[i], hi[i], cols, K)
        Gk, dGk = arm.G(q, known), arm.dG(q, known)
        _assert_in(G_k[i, 0], Gk, _scale(Gk), "G_k")
        for w in range(W):
            th = _theta(rng, arm, enc, int(slots[i, w]), K)
            Gt, dGt = arm.G(q, th), arm.dG(q, th)
            sG, sdG = _scale(Gt, Gk), _scale(dGt, dGk)
            _assert_in(G_u[i, w], Gt - Gk, sG, "G_u")
            _assert_in(dG_u[i, w], dGt - dGk, sdG, "dG_u")
            _assert_taylor(T["G_u"], i, w, eps, Gt - Gk, sG, "Taylor G_u")
            _assert_taylor(T["dG_u"], i, w, eps, dGt - dGk, sdG, "Taylor dG_u")
    q, _ = _joints(rng, arm, lo[0], hi[0], cols, 1)
    th = _theta(rng, arm, enc, int(slots[0, 0]), 1)[0]
    model, model_k = arm.pinocchio_model(th), arm.pinocchio_model(known)
    data, data_k = model.createData(), model_k.createData()
    Gp = (np.array(pin.computeGeneralizedGravity(model, data, q[0]))
          - np.array(pin.computeGeneralizedGravity(model_k, data_k, q[0])))
    _assert_in(G_u[0, 0], Gp[None], _scale(arm.G(q[0], th)), "G_u (Pinocchio)")
    dGp = (np.array(pin.computeGeneralizedGravityDerivatives(model, data, q[0]))
           - np.array(pin.computeGeneralizedGravityDerivatives(model_k, data_k, q[0])))
    _assert_in(dG_u[0, 0], dGp[None], _scale(arm.dG(q[0], th)), "dG_u (Pinocchio)")


# ---- the Taylor forms are first order with a second-order remainder --------------------------------------


def _exact_arm(seed: int, n: int, convention: str):
    """An arm whose every entry of theta is exact except the payload's mass (enumerated, so a point at each
    vertex): M's remainder is then the box's second-order term plus rounding."""
    rng = np.random.default_rng(seed)
    r = _robot(rng, n, convention, False)
    exact = lambda u: _u(u.nominal)  # noqa: E731
    names = ("xx", "yy", "zz", "xy", "xz", "yz")
    inertia = lambda b: BodyInertia(*(exact(getattr(b.inertia, k)) for k in names))  # noqa: E731
    links = tuple(Body(exact(b.mass), tuple(map(exact, b.com)), inertia(b)) for b in r.links)
    joints = tuple(DHJoint(j.a, j.d, j.alpha, j.offset, None, exact(j.armature)) for j in r.joints)
    p = r.payload
    payload = SpatialPayload(_u(1.0, 1.0), tuple(map(exact, p.com)), inertia(p), False)
    arm = from_spec(DHRobot(convention, r.gravity, joints, links, payload, r.friction))
    return rng, arm, SpatialEnclosures(arm)


@pytest.mark.parametrize("convention,n", [("standard", 6), ("modified", 4)])
def test_the_remainder_of_M_shrinks_like_the_box_squared(convention, n):
    """On a fixed arm and box centre, halving the box's half-width w (0.08 -> 0.04 -> 0.02 -> 0.01) cuts
    the largest entry of M's Taylor remainder to at most 0.35 of itself (0.25 for a pure second-order
    term), and the slopes are r_j dM/dq_j (central differences of the float model) at centres away from
    the stationary points of cos and sin (of q and 2q)."""
    rng, arm, enc = _exact_arm(11, n, convention)
    assert enc.vertices.enumerated == (n,)  # the payload alone
    cols = list(enc.inertial_joints)
    # centres away from the stationary points of cos and sin of q and 2q (multiples of pi/4), where
    # `joint_cos_sin` may trade a slope for the ball of the range (sound, but not the derivative then)
    d = len(cols)
    mid = rng.integers(-4, 4, (4, d)) * (np.pi / 4) + rng.uniform(0.15, np.pi / 4 - 0.15, (4, d))
    verts = np.array([[0, 1]] * 4)
    previous = None
    for w in (0.08, 0.04, 0.02, 0.01):
        T = enc.affine("M", mid - w, mid + w, verts)
        rem = T.remainder.max(axis=(-1, -2))  # (boxes, vertex slots)
        if previous is not None:
            assert np.all(rem <= 0.35 * previous), rem / previous
        previous = rem
    # the slopes at the smallest box: r_j dM/dq_j at the centre
    th = arm.theta_k.copy()
    th[arm.parts[-1].mass] = arm.box.lo[arm.parts[-1].mass]  # vertex 0
    h = 1e-6
    for i in range(len(mid)):
        q = np.zeros(n)
        q[cols] = mid[i]
        for s, j in enumerate(cols):
            dq = np.zeros(n)
            dq[j] = h
            fd = (arm.M(q + dq, th) - arm.M(q - dq, th)) / (2 * h) * 0.01
            assert np.abs(T.slopes[i, 0, s] - fd).max() <= 1e-6 * _scale(arm.M(q, th)), (i, j)


# ---- the shipped PUMA 560 ---------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def puma():
    spec = load.parse_spec(PUMA.read_text(), str(PUMA))
    arm = from_spec(spec.robot)
    return spec, arm, SpatialEnclosures(arm)


@settings(max_examples=2, deadline=None)
@given(seeds)
def test_the_shipped_puma_enclosures_hold(puma, seed):
    """The shipped problems/puma560-payload.yaml (gravity -9.81,
    link masses +-5 %, a 0-2 kg payload per kilogram): every enclosure and Taylor form on random boxes inside
    the joint limits, at random vertices."""
    spec, arm, enc = puma
    rng = np.random.default_rng(seed)
    limits = np.array([j.limits for j in spec.robot.joints], float)
    assert arm.n == 6 and enc.vertex_count == 8 and enc.gravity_joints == (1, 2, 3, 4, 5)
    N, K, V = 2, 5, enc.vertex_count
    known = arm.theta_k
    for which, cols in (("inertial", enc.inertial_joints), ("gravity", enc.gravity_joints)):
        c = list(cols)
        w = rng.uniform(0, 0.2, (N, len(c)))
        lo = rng.uniform(limits[c, 0], limits[c, 1] - w)
        hi = lo + w
        verts = rng.integers(0, V, (N, 2))
        if which == "inertial":
            ivs = {"M": enc.M(lo, hi, verts), "M_u": enc.M_u(lo, hi, verts),
                   "C_u": enc.Vm_u_coefficients(lo, hi, verts)}
            T = {q: enc.affine(q, lo, hi, verts) for q in ("M", "M_u", "C_u")}
        else:
            ivs = {"G_u": enc.G_u(lo, hi, verts), "dG_u": enc.dG_u(lo, hi, verts)}
            T = {q: enc.affine(q, lo, hi, verts) for q in ("G_u", "dG_u")}
        for i in range(N):
            q, eps = _joints(rng, arm, lo[i], hi[i], c, K)
            for s in range(2):
                th = _theta(rng, arm, enc, int(verts[i, s]), K)
                if which == "inertial":
                    Mt, Mk = arm.M(q, th), arm.M(q, known)
                    Ct, Ck = arm.christoffel(q, th), arm.christoffel(q, known)
                    vals = {"M": (Mt, _scale(Mt)), "M_u": (Mt - Mk, _scale(Mt)),
                            "C_u": (Ct - Ck, _scale(Ct, Ck))}
                else:
                    Gt, Gk, dt, dk = arm.G(q, th), arm.G(q, known), arm.dG(q, th), arm.dG(q, known)
                    vals = {"G_u": (Gt - Gk, _scale(Gt)), "dG_u": (dt - dk, _scale(dt))}
                for name, (x, sc) in vals.items():
                    _assert_in(ivs[name][i, s], x, sc, name)
                    _assert_taylor(T[name], i, s, eps, x, sc, "Taylor " + name)


# ---- batches cut into chunks ----------------------------------------------------------------------------


def test_large_batches_hold_and_agree_with_small_ones():
    """70 boxes at all 8 vertices (more box-vertex pairs than one evaluation takes): every enclosure still
    holds, and agrees with the same boxes asked a few at a time."""
    rng = np.random.default_rng(3)
    arm = from_spec(_robot(rng, 2, "modified", True, p_uncertain=1.0, p_massless=0.0))
    enc = SpatialEnclosures(arm)
    assert enc.vertex_count == 8
    cols = list(enc.inertial_joints)
    lo, hi = _boxes(rng, 70, len(cols))
    M, C = enc.M(lo, hi), enc.Vm_u_coefficients(lo, hi)
    T = enc.affine("M", lo, hi)
    assert M.inf.shape == (70, 8, 2, 2) and T.center.shape == (70, 8, 2, 2)
    part = enc.M(lo[60:], hi[60:])
    assert np.allclose(part.inf, M.inf[60:], rtol=1e-12, atol=1e-14)
    assert np.allclose(part.sup, M.sup[60:], rtol=1e-12, atol=1e-14)
    for i in (0, 63, 64, 69):
        q, eps = _joints(rng, arm, lo[i], hi[i], cols, 4)
        for v in range(8):
            th = _theta(rng, arm, enc, v, 4)
            Mt, Ct = arm.M(q, th), arm.christoffel(q, th) - arm.christoffel(q, arm.theta_k)
            _assert_in(M[i, v], Mt, _scale(Mt), ("M", i, v))
            _assert_in(C[i, v], Ct, _scale(arm.christoffel(q, th)), ("C_u", i, v))
            _assert_taylor(T, i, v, eps, Mt, _scale(Mt), ("Taylor M", i, v))

