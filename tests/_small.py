"""Small specs for tests about the command line's behaviour (exit codes, files, messages, signals), not about
a shipped problem: the same code paths as a shipped problem, at a fraction of its cost.

ONE_LINK certifies (exit 0 under `certify check`): one link under gravity, uncertain mass and centre of mass,
given gains, a point-to-point move with the goal's static torque measured (so Theorem 2 applies and both
requirements are met), and the shortest campaign (2 planned runs of 0.2 s, plus the adversarial search).
Its gravity constants need about 20 and 120 boxes of branch and bound at the default tolerance, so a
``--budget 3`` binds.
"""

from __future__ import annotations

import os
from pathlib import Path

from tests.conftest import ROOT

ONE_LINK = """\
name: one-link
description: one link, uncertain mass and centre of mass, given gains
robot:
  kind: planar
  gravity: 9.81
  links:
    - {length: 1.0, mass: {nominal: 2.0, rel: 0.25}, com: {x: [0.4, 0.6], y: [-0.05, 0.05]}, inertia: 0.1}
trajectory: {kind: point-to-point, start: [0.0], goal: [0.5], duration: 2.0}
controller:
  alpha: 4.0
  Kp: [[50.0]]
  Kv: [[200.0]]
  gravity_at_goal: measured
  limits: {kp_max: 50, kv_max: 200}
initial_error: 0.05
requirements: {tracking_error: 0.1, asymptotic: true}
simulation: {duration: 0.2, runs: 2, seed: 0}
"""

GAINS = "  alpha: 4.0\n  Kp: [[50.0]]\n  Kv: [[200.0]]\n"
# without gains: `certify` synthesizes them (and Theorem 1 still holds, so the campaign runs)
ONE_LINK_SYNTHESIZED = ONE_LINK.replace(GAINS, "")
# a 'bounds' trajectory: no explicit q_d(t), so no simulation campaign (for tests of the constants only)
ONE_LINK_BOUNDS = ONE_LINK.replace(
    "trajectory: {kind: point-to-point, start: [0.0], goal: [0.5], duration: 2.0}",
    "trajectory: {kind: bounds, velocity: 1.0, acceleration: 2.0, position: [[-1.0, 1.0]]}",
)
assert ONE_LINK_SYNTHESIZED != ONE_LINK and ONE_LINK_BOUNDS != ONE_LINK

# `python -m certify` in a subprocess imports the working tree's certify, wherever it runs
ENV = {**os.environ, "PYTHONPATH": os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH")]))}


def write(folder: Path, text: str, name: str = "one-link.yaml") -> Path:
    p = folder / name
    p.write_text(text)
    return p
