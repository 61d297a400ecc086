"""Theorem 1 and 2 arithmetic against closed forms, applicability reasons, requirements and verdicts."""

from __future__ import annotations

import dataclasses
import math
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest

from certify.bounds.constants import Betas
from certify.theorems import ConditionId, Lemma, applicability, theorem1
from tests.conftest import fast_outcome


def _lemma(xi0, xi1, xi2, lam_L=0.5, lam_U=2.0, kp_min=4.0):
    return Lemma(1.0, 10.0, 1.0, Betas(1.0, 0, 0, 0, 0, 0), xi0, xi1, xi2, lam_L, lam_U,
                 math.sqrt(lam_L / lam_U) * (1 - 1e-15), kp_min, kp_min, 1.0, 1.0)


def test_roots_enclose_the_closed_form():
    u = theorem1(_lemma(1.0, 3.0, 1.0), math.inf, 1.0, 0.0)
    r1, r2 = (3 - math.sqrt(5)) / 2, (3 + math.sqrt(5)) / 2
    assert u.holds
    assert r1 <= u.r1 <= r1 * (1 + 1e-14) and r2 * (1 - 1e-14) <= u.r2 <= r2
    rho = math.sqrt(0.5 / 2.0)
    assert u.ultimate_y == pytest.approx(r1 / rho, rel=1e-12) and u.ultimate_y >= r1 / rho * (1 - 1e-14)
    assert u.ultimate_E == pytest.approx(r1 * math.sqrt(2 * 2.0 / 4.0), rel=1e-12)
    assert u.region_y == pytest.approx(rho * r2, rel=1e-12) and u.region_y <= rho * r2 * (1 + 1e-14)


def test_no_real_roots_and_nonpositive_margin_do_not_hold():
    assert not theorem1(_lemma(1.0, 1.0, 1.0), math.inf, 1.0, 0.0).holds  # xi1^2 < 4 xi0 xi2
    assert not theorem1(_lemma(1.0, -1.0, 1.0), math.inf, 1.0, 0.0).holds
    assert not theorem1(_lemma(1.0, 0.0, 0.0), math.inf, 1.0, 0.0).holds


def test_linear_case_has_infinite_r2():
    u = theorem1(_lemma(1.0, 4.0, 0.0), math.inf, 1.0, 0.0)
    assert u.holds and u.r2 == math.inf and u.r1 == pytest.approx(0.25)


def test_joint_limits_cap_the_certified_level():
    free = theorem1(_lemma(1.0, 3.0, 0.1), math.inf, 1.0, 0.0)
    capped = theorem1(_lemma(1.0, 3.0, 0.1), 0.5, 1.0, 0.0)  # ||E|| < 0.5 keeps q in the box
    assert capped.level_max == pytest.approx(0.5 * 4.0 * 0.25)
    assert capped.region_y < free.region_y
    assert not theorem1(_lemma(1.0, 3.0, 0.1), 0.05, 1.0, 0.0).holds  # ultimate set leaves the box


def test_initial_error_coverage():
    u = theorem1(_lemma(1.0, 3.0, 1.0), math.inf, 1.0, 0.1)
    assert u.initial_error_covered
    assert not theorem1(_lemma(1.0, 3.0, 1.0), math.inf, 1.0, 10.0).initial_error_covered


def _met(conditions) -> dict[ConditionId, bool | None]:
    return {c.id: c.met for c in conditions}


def _unmet(conditions) -> tuple[str, ...]:
    """The words of each condition that is not met: what Theorem 2 reports as its reasons."""
    return tuple(c.why for c in conditions if c.met is False)


def test_theorem2_applicability_per_problem():
    sl = fast_outcome("slotine-li-2link")
    assert sl.theorem2.applicable and sl.theorem2.holds
    assert all(c.met is True and c.why is None for c in sl.theorem2.conditions)
    p2 = fast_outcome("planar2-payload")
    assert not p2.theorem2.applicable
    assert any("does not come to rest" in r for r in p2.theorem2.reasons)
    assert _met(p2.theorem2.conditions)[ConditionId.REST] is False
    p3 = fast_outcome("planar3-coulomb")
    reasons = " ".join(p3.theorem2.reasons)
    assert "Coulomb" in reasons and "disturbance" in reasons
    assert _met(p3.theorem2.conditions) == {
        ConditionId.REST: False, ConditionId.GRAVITY: None,  # (22) is a condition at a goal there is not
        ConditionId.COULOMB: False, ConditionId.DISTURBANCE: False, ConditionId.VISCOUS: True,
    }
    assert p3.theorem2.reasons == _unmet(p3.theorem2.conditions) and p3.theorem2.rest is None


def test_theorem2_reasons_for_gravity_and_viscous():
    from certify.spec.types import PointToPoint, Uncertain

    p2 = fast_outcome("planar2-payload")
    spec = dataclasses.replace(p2.spec, trajectory=PointToPoint((0.0, 0.0), (0.5, 0.5), 2.0))
    from certify.model import desired_trajectory

    traj = desired_trajectory(spec.trajectory, 2)
    c = dataclasses.replace(p2.constants, goal_gravity=dataclasses.replace(p2.constants.g_u, bound=1.0))
    assert any("gravity at the goal" in r for r in _unmet(applicability(spec, traj, c)))
    assert _met(applicability(spec, traj, c))[ConditionId.GRAVITY] is False
    ctrl = dataclasses.replace(spec.controller, gravity_at_goal="measured")
    measured = dataclasses.replace(spec, controller=ctrl)
    assert not _unmet(applicability(measured, traj, c))
    assert all(x.met is True for x in applicability(measured, traj, c))
    viscous = (Uncertain(0.1, 0.0, 0.2, Fraction(0), Fraction(1, 5)), Uncertain.exact(0))
    fr = dataclasses.replace(spec.robot.friction, viscous=viscous)
    vis = dataclasses.replace(measured, robot=dataclasses.replace(spec.robot, friction=fr))
    assert any("viscous" in r for r in _unmet(applicability(vis, traj, c)))
    assert [x.id for x in applicability(vis, traj, c) if not x.met] == [ConditionId.VISCOUS]


def test_requirements_and_exit_codes():
    p2 = fast_outcome("planar2-payload")
    assert p2.verdict == "estimated" and p2.exit_code == 1
    req = {r.name: r for r in p2.requirements}
    assert req["tracking_error"].met == (req["tracking_error"].achieved <= 0.1)
    certified = dataclasses.replace(p2, verdict="certified")
    assert certified.exit_code == 0
    unmet_req = dataclasses.replace(req["tracking_error"], met=False)
    unmet = dataclasses.replace(certified, requirements=(unmet_req,))
    assert unmet.exit_code == 1


def test_not_certified_when_margin_cannot_dominate():
    """Tiny gain limits: xi1 <= 0 at every alpha, so the verdict is not_certified (never estimated)."""
    from certify.pipeline import run
    from certify.spec.types import Limits

    p2 = fast_outcome("planar2-payload")
    ctrl = dataclasses.replace(p2.spec.controller, limits=Limits(0.5, 0.5, None))
    out = run(dataclasses.replace(p2.spec, controller=ctrl), fast=True)
    assert out.verdict == "not_certified" and out.exit_code == 1
    assert out.design is None or not out.design.ok


def test_certificate_json_has_every_field(problem):
    from certify.certificate import certificate, dumps

    cert = certificate(fast_outcome(problem))
    text = dumps(cert)  # refuses NaN / Infinity
    assert "NaN" not in text and "Infinity" not in text
    for key in ("schema", "name", "spec_sha256", "tool_version", "verdict", "controller", "constants",
                "theorem1", "theorem2", "baseline", "requirements", "simulation"):
        assert key in cert
    for k in ("m1", "m2", "m3", "lambda3", "beta0", "beta1", "beta2", "beta3", "beta4"):
        assert set(cert["constants"][k]) >= {"bound", "sampled"}
    for k in ("holds", "s3", "lambda2", "xi0", "xi1", "xi2", "r1", "r2", "lambda_L", "lambda_U",
              "ultimate_bound_y", "ultimate_bound_E", "region_of_attraction_y", "initial_error_covered"):
        assert k in cert["theorem1"]
    for k in ("applicable", "reasons", "holds", "xi1", "xi2", "region_of_attraction_y"):
        assert k in cert["theorem2"]
    for k in ("method", "alpha", "Kp", "Kv", "xi1", "ultimate_bound_E", "region_of_attraction_y"):
        assert k in cert["baseline"]
    assert np.asarray(cert["controller"]["Kp"]).shape == (fast_outcome(problem).spec.robot.n,) * 2


def test_every_committed_certificate_keeps_the_arm_inside_its_joint_box():
    """The shipped reports' claim that a certified motion never reaches its joint limits (the UR5's and the
    Panda's working ranges): the certified level of V* gives ||E|| <= sqrt(2 level / lambda_min(Kp)), below
    the distance from the trajectory to the limits."""
    import json

    seen = 0
    for cert_file in sorted((Path(__file__).resolve().parents[2] / "reports").glob("*/certificate.json")):
        cert = json.loads(cert_file.read_text())
        radius = cert["operating_set"]["joint_limit_radius_E"]
        t1 = cert["theorem1"]
        if cert["verdict"] != "certified" or radius is None:
            continue
        kp_min = float(np.linalg.eigvalsh(np.array(cert["controller"]["Kp"], float))[0])
        assert t1["level"] < t1["level_max"] <= 0.5 * kp_min * radius**2 * (1 + 1e-12), cert_file
        assert math.sqrt(2.0 * t1["level"] / kp_min) < radius, cert_file
        seen += 1
    assert seen >= 3  # planar3, the PUMA 560, the UR5, the Panda: problems with joint limits
