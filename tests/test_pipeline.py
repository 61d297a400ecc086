"""The orchestrator's paths: given gains (with and without alpha), measured gravity at the goal."""

from __future__ import annotations

import numpy as np

from certify.pipeline import run
from certify.spec import parse_spec
from certify.synthesis import evaluate_design
from tests.conftest import ROOT

VERTICAL_P2P = """
name: vertical-p2p
robot:
  kind: planar
  gravity: 9.81
  links:
    - {length: 0.5, mass: 2.0, com: 0.25, inertia: 0.0417}
    - {length: 0.4, mass: 1.5, com: 0.2, inertia: 0.02}
  payload: {mass: [0.0, 1.0]}
trajectory: {kind: point-to-point, start: [0.0, 0.0], goal: [0.5, 0.5], duration: 2.0}
controller:
  gravity_at_goal: GRAVITY
  limits: {kp_max: 400, kv_max: 100}
initial_error: 0.01
"""


def test_given_gains_and_alpha_are_used_as_given():
    text = (ROOT / "problems" / "planar2-payload.yaml").read_text().replace(
        "  alpha_range: [0.1, 50.0]", "  alpha: 0.5\n  Kp: [[300, 10], [10, 250]]\n  Kv: [[80, 0], [0, 90]]"
    )
    out = run(parse_spec(text, "given.yaml"), fast=True)
    assert out.design.source == "given" and out.design.alpha == 0.5
    assert np.array_equal(out.design.Kp, [[300, 10], [10, 250]])
    assert out.search == ()
    ev = np.linalg.eigvalsh(out.design.Kp)
    assert out.theorem1.lemma.s3 <= min(0.5 * ev[0], 80.0) + 1e-9


def test_given_gains_without_alpha_search_alpha():
    text = (ROOT / "problems" / "planar2-payload.yaml").read_text().replace(
        "  alpha_range: [0.1, 50.0]",
        "  alpha_range: [0.1, 50.0]\n  Kp: [[300, 0], [0, 300]]\n  Kv: [[60, 0], [0, 60]]",
    )
    out = run(parse_spec(text, "given.yaml"), fast=True)
    assert out.design.source == "given" and 0.1 <= out.design.alpha <= 50.0
    assert len(out.search) > 10
    # "ok": certifies with room around initial_error, the designs the search prefers; the reported one is
    # the best of them, and the status of every point agrees with a fresh evaluation of its design
    lim, Kp, Kv = out.spec.controller.limits, out.design.Kp, out.design.Kv
    best = min(p.ultimate_E for p in out.search if p.status == "ok")
    assert out.design.ok and out.design.ultimate.ultimate_E == best  # the best alpha tried is reported
    for p in out.search:
        d = evaluate_design(out.constants, p.alpha, Kp, Kv, out.spec.initial_error, lim, "given")
        assert d.ok == p.status.startswith("ok"), (p.alpha, p.status)
    # beyond it the bound falls further, but the room around initial_error (or its coverage) is lost
    assert any(p.status != "ok" and p.ultimate_E is not None and p.ultimate_E < best for p in out.search)
    # s3 = min(300 alpha, 60) stops growing at alpha = 0.2, but the ultimate bound keeps falling with alpha
    # (alpha E'Kp E grows) until the terms in alpha^2 m3 take over: inside the range, well above 0.2
    assert 1.0 < out.design.alpha < 49.0


def test_measured_gravity_makes_theorem2_applicable():
    model = run(parse_spec(VERTICAL_P2P.replace("GRAVITY", "model"), "m.yaml"), fast=True)
    assert not model.theorem2.applicable
    assert any("gravity at the goal" in r for r in model.theorem2.reasons)
    measured = run(parse_spec(VERTICAL_P2P.replace("GRAVITY", "measured"), "m.yaml"), fast=True)
    assert measured.theorem2.applicable, measured.theorem2.reasons
    # with the goal's static torque compensated, the remaining gravity error is G_u(q) - G_u(goal): it
    # vanishes at the goal but can reach up to twice g_u elsewhere
    assert 0 < measured.constants.g_u.sampled <= 2 * model.constants.g_u.sampled + 1e-9
    assert measured.constants.L_g.sampled > 0
