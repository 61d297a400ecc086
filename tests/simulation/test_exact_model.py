"""An arm with nothing uncertain: the certificate's ultimate bound is 0 (exact compensation keeps E = 0 in
exact arithmetic), and the campaign must confirm it despite the integrator's noise, while a bound that is
really too small is still caught."""

from __future__ import annotations

import dataclasses

import numpy as np

from certify.model import desired_trajectory, manipulator_for
from certify.pipeline import run
from certify.simulation.campaign import ABS_SLACK, Bounds, ClosedLoop, RunSpec, simulate
from certify.spec import parse_spec

EXACT = """
name: exact
robot:
  kind: planar
  gravity: 9.81
  links:
    - {length: 0.5, mass: 2.0, com: 0.25, inertia: 0.04}
    - {length: 0.4, mass: 1.5, com: 0.2, inertia: 0.02}
trajectory: {kind: sinusoid, amplitude: [0.3, 0.3], omega: [1.0, 1.0]}
controller: {alpha: 2.0, Kp: [[200, 0], [0, 200]], Kv: [[50, 0], [0, 50]]}
initial_error: 0.02
simulation: {runs: 2, duration: 1.0}
"""


def test_a_zero_ultimate_bound_is_confirmed_not_broken_by_integration_noise():
    out = run(parse_spec(EXACT), fast=True, simulate=True)
    assert out.theorem1.holds and out.theorem1.ultimate_E < 1e-12
    assert out.campaign.confirmed and not out.campaign.violations
    worst = max(float(r.E_norm.max()) for r in out.campaign.runs if r.from_rest)
    assert worst < ABS_SLACK  # the noise the slack allows for, and no more


def test_a_bound_far_below_what_the_run_does_is_still_caught():
    spec = parse_spec(EXACT.replace("mass: 1.5", "mass: [1.0, 2.0]"))
    arm = manipulator_for(spec.robot)
    traj = desired_trajectory(spec.trajectory, 2)
    theta = arm.box.hi.copy()  # the heaviest forearm: a real tracking error the known part cannot cancel
    Kp, Kv = np.diag([200.0, 200.0]), np.diag([50.0, 50.0])
    honest = Bounds(2.0, Kp, Kv, 0.01, 100.0, 1.0, 1.0, None)
    r = simulate(ClosedLoop(arm, traj, honest, 1.0, np.zeros(2), 0.0), RunSpec("heavy", theta, np.zeros(4)))
    seen = float(r.E_norm.max())
    assert seen > 100 * ABS_SLACK and not r.violations
    liar = dataclasses.replace(honest, ultimate_E=seen / 2)
    r = simulate(ClosedLoop(arm, traj, liar, 1.0, np.zeros(2), 0.0), RunSpec("heavy", theta, np.zeros(4)))
    assert any("ultimate bound" in v for v in r.violations)
