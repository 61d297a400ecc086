"""Spec numbers kept only as doubles were enclosed from the double, which can sit just below the decimal the
user wrote (0.3 is above the double 0.3): the bounds now read the decimals (`certify.spec.types.Written`).
Each bound is compared with its exact value in rational arithmetic, for decimals drawn at random."""

from __future__ import annotations

from fractions import Fraction

from hypothesis import given, settings
from hypothesis import strategies as st

from certify.bounds.friction import friction_constants
from certify.bounds.jobs import BBSettings
from certify.bounds.operating_set import rigorous_radius
from certify.bounds.trajectory_constants import trajectory_constants
from certify.model import desired_trajectory, manipulator_for
from certify.spec import parse_spec
from tests.conftest import fast_outcome

# decimals with many digits, most of which no double represents
decimal = st.decimals(min_value="0.001", max_value="5", places=12, allow_nan=False, allow_infinity=False)

BASE = """
name: decimals
robot:
  kind: planar
  gravity: 9.81
  links:
    - {{length: 0.5, mass: 2.0, com: 0.25, inertia: 0.04}}
    - {{length: 0.4, mass: 1.5, com: 0.2, inertia: 0.02}}
  joint_limits: [[-{lim}, {lim}], [-6, 6]]
  friction: {{coulomb: [{c1}, {c2}], disturbance: {d}}}
trajectory: {{kind: point-to-point, start: [0, 0], goal: [{g1}, {g2}], duration: {T}}}
controller: {{alpha: 2.0, Kp: [[200, 0], [0, 200]], Kv: [[50, 0], [0, 50]]}}
"""


@settings(max_examples=60, deadline=None)
@given(c1=decimal, c2=decimal, d=decimal, g1=decimal, g2=decimal, T=decimal, lim=decimal)
def test_bounds_contain_the_decimals_written(c1, c2, d, g1, g2, T, lim):
    lim = lim + 5  # the joint limit beyond the goal
    spec = parse_spec(BASE.format(c1=c1, c2=c2, d=d, g1=g1, g2=g2, T=T, lim=lim))
    sampled = fast_outcome("planar2-payload").constants  # only its sampled values are read (as floors)
    arm = manipulator_for(spec.robot)
    _, f_s, t_d = friction_constants(arm.box, spec.robot.friction, sampled)
    F = [Fraction(x) for x in (c1, c2, d, g1, g2, T, lim)]
    assert Fraction(f_s.bound) ** 2 >= F[0] ** 2 + F[1] ** 2  # ||coulomb||
    assert Fraction(t_d.bound) >= F[2]
    tr = desired_trajectory(spec.trajectory, 2)
    v_d, lam3 = trajectory_constants(tr, sampled, BBSettings(floor=False))
    dist2 = F[3] ** 2 + F[4] ** 2
    assert Fraction(v_d.bound) ** 2 * F[5] ** 2 >= Fraction(15, 8) ** 2 * dist2  # 15/8 ||goal - start|| / T
    assert Fraction(lam3.bound) ** 2 * F[5] ** 4 * 3 >= 100 * dist2  # 10/sqrt(3) ||goal - start|| / T^2
    r = rigorous_radius(spec.robot, tr, 1.0, goal=False)  # min over joints of the room to the limits
    exact_r = min(F[6] - F[3], Fraction(6) - F[4])
    assert Fraction(r) <= exact_r and exact_r - Fraction(r) < Fraction(1, 10**12)
