"""Shapes the shipped problems do not reach: a one-link arm, a 'bounds' trajectory, the full rigorous path."""

from __future__ import annotations

from certify.pipeline import run
from certify.spec import parse_spec

PENDULUM = """
name: pendulum
robot:
  kind: planar
  gravity: 9.81
  links:
    - {length: 0.5, mass: [0.8, 1.2], com: 0.25, inertia: 0.02}
trajectory: TRAJ
controller:
  limits: {kp_max: 200, kv_max: 50}
initial_error: 0.05
simulation: {duration: 0.5, runs: 2}  # the shortest campaign: its length decides nothing here
"""


def test_one_link_arm_with_bounds_trajectory_is_certified_rigorously():
    spec = parse_spec(
        PENDULUM.replace("TRAJ", "{kind: bounds, velocity: 1.0, acceleration: 2.0, position: [[-1.0, 1.0]]}")
    )
    out = run(spec)
    assert out.verdict == "certified", out.reason
    assert out.constants.rigorous
    # one joint: no Coriolis
    assert out.constants.c_u.bound <= 1e-100 and out.constants.c_u_prime.bound <= 1e-100
    assert out.campaign is None and "bounds" in out.simulation_note


def test_one_link_arm_sinusoid_is_confirmed_by_simulation():
    spec = parse_spec(PENDULUM.replace("TRAJ", "{kind: sinusoid, amplitude: [0.5], omega: [1.0]}"))
    out = run(spec)
    assert out.verdict == "certified", out.reason
    assert out.campaign is not None and out.campaign.confirmed
