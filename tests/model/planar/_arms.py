"""Shared helpers for the planar arm's tests: random planar arms, their theta vectors, the same arm built
independently in Pinocchio, and random planar robot specs for the contract tests
(`tests.model.test_contract`).

theta layout (certify.model.planar.layout): ``[l_1..l_n, m_1..m_n, cx_1..cx_n, cy_1..cy_n, I_1..I_n,
m_payload, g, fd_1..fd_n]``.
"""

from __future__ import annotations

from dataclasses import replace
from fractions import Fraction

import numpy as np
import pinocchio as pin
from hypothesis import strategies as st

from certify.model import Manipulator, ParameterBox, manipulator_for
from certify.model.planar import PlanarArm, point_box
from certify.model.planar.layout import PlanarLayout
from certify.spec import Friction, Link, Payload, PlanarRobot, Uncertain

__all__ = [
    "exact_box",
    "make_theta",
    "random_theta",
    "arm_for",
    "pin_model",
    "assert_close",
    "arm_and_theta",
    "vectors",
    "random_robot",
    "random_manipulator",
]


def make_theta(l, m, cx, cy, inertia, payload, g, fd) -> np.ndarray:
    """theta laid out as the planar model reads it (`PlanarLayout`)."""
    at = PlanarLayout(len(np.ravel(l)))
    th = np.zeros(at.size)
    for where, x in ((at.length, l), (at.mass, m), (at.com_x, cx), (at.com_y, cy), (at.inertia, inertia),
                     (at.viscous, fd)):
        th[where] = np.asarray(x, float).ravel()
    th[at.payload], th[at.gravity] = payload, g
    return th


def exact_box(theta: np.ndarray, n: int) -> ParameterBox:
    """A parameter box that is the single point theta (so theta_k = theta)."""
    th = np.asarray(theta, float)
    assert th.shape == (PlanarLayout(n).size,)
    box = point_box(th, n)
    assert box.lo_exact == box.hi_exact == box.nominal_exact == tuple(Fraction(x) for x in th)
    return box


def arm_for(theta: np.ndarray, n: int) -> PlanarArm:
    return PlanarArm(exact_box(theta, n))


def random_theta(rng: np.random.Generator, n: int, *, viscous: bool = False) -> np.ndarray:
    """A random, physically valid arm: lengths, masses, com x/y of either sign, inertias, payload, gravity."""
    l = rng.uniform(0.1, 1.5, n)
    m = rng.uniform(0.05, 4.0, n)
    cx = rng.uniform(-0.5, 1.2, n) * l
    cy = rng.uniform(-0.4, 0.4, n) * l
    inertia = rng.uniform(0.001, 0.4, n)
    payload = 0.0 if rng.random() < 0.2 else rng.uniform(0.0, 2.0)
    g = 0.0 if rng.random() < 0.15 else rng.uniform(0.5, 15.0)
    fd = rng.uniform(0.0, 1.0, n) if viscous else np.zeros(n)
    return make_theta(l, m, cx, cy, inertia, payload, g, fd)


def pin_model(theta: np.ndarray, n: int) -> pin.Model:
    """The same arm built link by link in Pinocchio (revolute z joints, gravity along -y)."""
    th = np.asarray(theta, float)
    at = PlanarLayout(n)
    l, m, cx, cy, inertia = (th[s] for s in (at.length, at.mass, at.com_x, at.com_y, at.inertia))
    mp, g = th[at.payload], th[at.gravity]
    model = pin.Model()
    parent = 0
    rot_inertia_rng = np.random.default_rng(12345)
    for i in range(n):
        placement = pin.SE3(np.eye(3), np.array([l[i - 1] if i > 0 else 0.0, 0.0, 0.0]))
        j = model.addJoint(parent, pin.JointModelRZ(), placement, f"joint{i + 1}")
        # the out-of-plane moments of inertia must not matter for planar motion: pick them at random
        a, b = rot_inertia_rng.uniform(0.0, 1.0, 2)
        model.appendBodyToJoint(
            j, pin.Inertia(m[i], np.array([cx[i], cy[i], 0.0]), np.diag([a, b, inertia[i]])),
            pin.SE3.Identity(),
        )
        parent = j
    model.appendBodyToJoint(
        parent,
        pin.Inertia(mp, np.zeros(3), np.zeros((3, 3))),
        pin.SE3(np.eye(3), np.array([l[n - 1], 0.0, 0.0])),
    )
    model.gravity.linear[:] = [0.0, -g, 0.0]
    return model


def assert_close(actual, expected, tol: float = 1e-10, what: str = "") -> None:
    """|actual - expected| <= tol * max(1, max |expected|), elementwise."""
    actual = np.asarray(actual, float)
    expected = np.asarray(expected, float)
    assert actual.shape == expected.shape, f"{what}: shape {actual.shape} != {expected.shape}"
    scale = max(1.0, float(np.abs(expected).max(initial=0.0)))
    err = float(np.abs(actual - expected).max(initial=0.0))
    assert err <= tol * scale, f"{what}: max error {err:.3e} > {tol:.1e} * {scale:.3e}\n{actual}\n{expected}"


# --- hypothesis strategies ------------------------------------------------------------------------------
def _floats(lo: float, hi: float):
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False)


def vectors(n: int, lo: float, hi: float):
    return st.lists(_floats(lo, hi), min_size=n, max_size=n).map(np.array)


@st.composite
def arm_and_theta(draw, n_min: int = 1, n_max: int = 4, viscous: bool = False):
    """(n, theta) of a physically valid planar arm (positive inertias, so M is positive definite)."""
    n = draw(st.integers(n_min, n_max))
    l = draw(vectors(n, 0.1, 1.5))
    m = draw(vectors(n, 0.0, 4.0))
    cx = draw(vectors(n, -0.6, 1.5))
    cy = draw(vectors(n, -0.5, 0.5))
    inertia = draw(vectors(n, 0.005, 0.5))
    payload = draw(_floats(0.0, 2.0))
    g = draw(_floats(0.0, 15.0))
    fd = draw(vectors(n, 0.0, 1.0)) if viscous else np.zeros(n)
    return n, make_theta(l, m, cx, cy, inertia, payload, g, fd)


# --- random planar robot specs (uncertain numbers as the loader makes them) -------------------------------
def _uncertain(rng: np.random.Generator, nominal: float, rel: float, p: float) -> Uncertain:
    """Exact, or uncertain by up to +-rel around the nominal (probability p), as doubles and exactly."""
    if rng.uniform() >= p:
        return Uncertain.exact(nominal)
    lo, hi = nominal * (1 - rel * rng.uniform(0.2, 1)), nominal * (1 + rel * rng.uniform(0.2, 1))
    lo, hi = min(lo, hi), max(lo, hi)
    return Uncertain(nominal, lo, hi, Fraction(lo), Fraction(hi), Fraction(nominal))


def random_robot(rng: np.random.Generator, n: int | None = None, p: float = 0.5) -> PlanarRobot:
    """A random planar robot spec, 1..4 links, each number uncertain with probability p (lengths, masses,
    centres of mass in x and y, inertias, payload, gravity, viscous friction)."""
    n = int(rng.integers(1, 5)) if n is None else n
    links = []
    for _ in range(n):
        length = rng.uniform(0.2, 1.2)
        links.append(Link(
            length=_uncertain(rng, length, 0.1, p),
            mass=_uncertain(rng, rng.uniform(0.3, 3.0), 0.2, p),
            com_x=_uncertain(rng, rng.uniform(0.1, 0.9) * length, 0.2, p / 2),
            com_y=_uncertain(rng, rng.uniform(-0.2, 0.2) * length, 0.5, p / 2),
            inertia=_uncertain(rng, rng.uniform(0.005, 0.2), 0.3, p),
        ))
    payload = Payload(_uncertain(rng, rng.uniform(0.1, 1.0), 0.5, p)) if rng.uniform() < 0.6 else None
    gravity = _uncertain(rng, 9.81, 0.05, p) if rng.uniform() < 0.8 else Uncertain.exact(0)
    viscous = tuple(_uncertain(rng, rng.uniform(0.0, 0.5), 0.5, p) for _ in range(n))
    return PlanarRobot(gravity=gravity, links=tuple(links), payload=payload, joint_limits=None,
                       friction=Friction(viscous=viscous, coulomb=(0.0,) * n, disturbance=0.0))


def random_manipulator(seed: int, max_vertices: int = 64) -> Manipulator:
    """A random planar arm through the factory, as the pipeline builds one (the contract tests' input):
    ``1 + seed % 4`` links; every third seed with exact lengths (so the tight forms exist when n > 1);
    redrawn until its parameter vertex set is at most ``max_vertices`` (four links draw each number uncertain
    with probability 0.35 rather than 0.5: at 0.5 one seed took 21 draws, 8 s of vertex sets, to find one)."""
    rng = np.random.default_rng(7000 + seed)
    n = 1 + seed % 4
    while True:
        robot = random_robot(rng, n, 0.35 if n == 4 else 0.5)
        if seed % 3 == 0:
            robot = replace(robot, links=tuple(replace(link, length=Uncertain.exact(link.length.nominal))
                                               for link in robot.links))
        arm = manipulator_for(robot)
        if arm.enclosures().vertex_count <= max_vertices:
            return arm
