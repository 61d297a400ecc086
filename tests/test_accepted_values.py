"""Every value the validator accepts is safe downstream (issue 8, item 1).

For each key of `certify.spec.ranges`, hypothesis draws a value across its accepted range (its ends, and
log-uniform in between, of either sign where the range has both), puts it into a small valid spec, and runs
what `certify --fast` runs plus a short simulation campaign: the pipeline, certificate.json, report.md and
report.html. Nothing may raise: an exception here is what the CLI turns into exit 3. A value inside its
range must also never be refused (exit 2). The default suite draws 10 examples; ``pytest -m slow``
draws many more.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Callable
from fractions import Fraction

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from certify.spec import parse_spec
from certify.spec import ranges as R

BASE = {
    "name": "accepted",
    "description": "a small arm whose every number is drawn from its accepted range",
    "robot": {
        "kind": "planar",
        "gravity": 9.81,
        "links": [
            {"length": 0.5, "mass": 2.0, "com": 0.25, "inertia": 0.04},
            {"length": 0.4, "mass": [1.0, 1.5], "com": 0.2, "inertia": 0.02},
        ],
        "payload": {"mass": [0.0, 0.5]},
        "friction": {"viscous": [0.1, 0.1], "coulomb": [0.0, 0.0], "disturbance": 0.0},
    },
    "trajectory": {"kind": "sinusoid", "amplitude": [0.3, 0.3], "omega": [1.0, 1.0]},
    "controller": {"alpha": 2.0, "Kp": [[200, 0], [0, 200]], "Kv": [[50, 0], [0, 50]]},
    "initial_error": 0.02,
    "requirements": {"tracking_error": 0.5},
    "simulation": {"duration": 0.5, "runs": 2, "seed": 0},
}


def _set(path: str) -> Callable[[dict, object], None]:
    """A setter for a dotted key path with [i] indices."""

    def setter(d: dict, value: object) -> None:
        keys = path.replace("]", "").replace("[", ".").split(".")
        node = d
        for k in keys[:-1]:
            node = node[int(k)] if k.isdigit() else node.setdefault(k, {})
        last = keys[-1]
        if last.isdigit():
            node[int(last)] = value
        else:
            node[last] = value

    return setter


def _p2p(key: str):
    def setter(d: dict, v: object) -> None:
        d["trajectory"] = {"kind": "point-to-point", "start": [0.0, 0.0], "goal": [0.5, 0.5], "duration": 2.0}
        _set(f"trajectory.{key}")(d, v)
    return setter


def _bounds(key: str):
    def setter(d: dict, v: object) -> None:
        d["trajectory"] = {"kind": "bounds", "velocity": 0.5, "acceleration": 1.0,
                           "position": [[-0.3, 0.3], [-0.3, 0.3]]}
        _set(f"trajectory.{key}")(d, v)
    return setter


def _synthesized(key: str):
    def setter(d: dict, v: object) -> None:
        c = d["controller"]
        for k in ("Kp", "Kv", "alpha"):
            c.pop(k, None)
        c["limits"] = {"kp_max": 400, "kv_max": 100}
        c["alpha_range"] = [0.5, 8.0]
        _set(f"controller.{key}")(d, v)
    return setter


def _gain(name: str):
    def setter(d: dict, v: object) -> None:
        d["controller"][name] = [[v, 0], [0, v]]
    return setter


# key -> (range, setter, uncertain form allowed)
KEYS: dict[str, tuple[R.Range, Callable, bool]] = {
    "robot.gravity": (R.GRAVITY, _set("robot.gravity"), True),
    "robot.links[0].length": (R.LENGTH, _set("robot.links.0.length"), True),
    "robot.links[1].length": (R.LENGTH, _set("robot.links.1.length"), True),
    "robot.links[0].mass": (R.MASS, _set("robot.links.0.mass"), True),
    "robot.links[1].com": (R.COM, _set("robot.links.1.com"), True),
    "robot.links[0].com.y": (
        R.COM, lambda d, v: d["robot"]["links"][0].update(com={"x": 0.25, "y": v}), True),
    "robot.links[1].inertia": (R.INERTIA, _set("robot.links.1.inertia"), True),
    "robot.payload.mass": (R.MASS, _set("robot.payload.mass"), True),
    "robot.friction.viscous[0]": (R.VISCOUS, _set("robot.friction.viscous.0"), True),
    "robot.friction.coulomb[1]": (R.COULOMB, _set("robot.friction.coulomb.1"), False),
    "robot.friction.disturbance": (R.DISTURBANCE, _set("robot.friction.disturbance"), False),
    "trajectory.amplitude[0]": (R.ANGLE, _set("trajectory.amplitude.0"), False),
    "trajectory.offset[1]": (R.ANGLE, lambda d, v: d["trajectory"].update(offset=[0.0, v]), False),
    "trajectory.phase[0]": (R.PHASE, lambda d, v: d["trajectory"].update(phase=[v, 0.0]), False),
    "trajectory.omega[1]": (R.OMEGA, _set("trajectory.omega.1"), False),
    "trajectory.start[0] (point-to-point)": (R.ANGLE, _p2p("start.0"), False),
    "trajectory.goal[1] (point-to-point)": (R.ANGLE, _p2p("goal.1"), False),
    "trajectory.duration (point-to-point)": (R.DURATION, _p2p("duration"), False),
    "trajectory.velocity (bounds)": (R.VELOCITY, _bounds("velocity"), False),
    "trajectory.acceleration (bounds)": (R.ACCELERATION, _bounds("acceleration"), False),
    "controller.alpha": (R.ALPHA, _set("controller.alpha"), False),
    "controller.Kp": (R.Range(R.GAIN_MIN_EIGENVALUE, R.GAIN.hi), _gain("Kp"), False),
    "controller.Kv": (R.Range(R.GAIN_MIN_EIGENVALUE, R.GAIN.hi), _gain("Kv"), False),
    "controller.limits.kp_max (synthesis)": (R.GAIN_LIMIT, _synthesized("limits.kp_max"), False),
    "controller.limits.kv_max (synthesis)": (R.GAIN_LIMIT, _synthesized("limits.kv_max"), False),
    "controller.limits.torque[0] (synthesis)": (
        R.TORQUE,
        lambda d, v: (
            _synthesized("limits.kp_max")(d, 400), d["controller"]["limits"].update(torque=[v, 100])
        ),
        False),
    "controller.alpha_range (synthesis)": (
        R.ALPHA,
        lambda d, v: _synthesized("alpha_range")(d, [v, v * 2] if v * 2 <= R.ALPHA.hi else [v / 2, v]),
        False),
    "initial_error": (R.INITIAL_ERROR, _set("initial_error"), False),
    "requirements.tracking_error": (R.TRACKING_ERROR, _set("requirements.tracking_error"), False),
    "simulation.duration": (R.SIM_DURATION, _set("simulation.duration"), False),
}


def _values(rng: R.Range) -> st.SearchStrategy[float]:
    lo, hi = float(rng.lo), float(rng.hi)
    ends = [hi] + ([] if rng.open_lo else [lo])
    tiny = max(lo, 1e-9) if lo >= 0 else 1e-9
    inner = st.floats(min_value=math.log10(tiny), max_value=math.log10(hi)).map(lambda e: 10.0**e)
    inner = inner.filter(lambda x: Fraction(repr(x)) in rng)
    if lo < 0:
        inner = st.one_of(inner, inner.map(lambda x: -x).filter(lambda x: Fraction(repr(x)) in rng))
    return st.one_of(st.sampled_from(ends), inner)


@st.composite
def _case(draw):
    key = draw(st.sampled_from(sorted(KEYS)))
    rng, setter, uncertain = KEYS[key]
    value = draw(_values(rng))
    if uncertain and draw(st.booleans()):
        other = draw(_values(rng))
        value = sorted([value, other])
    spec = copy.deepcopy(BASE)
    setter(spec, value)
    return key, value, spec


def _downstream(spec_dict: dict) -> None:
    """What `certify --fast` and a short campaign do with a spec; raises on any failure."""
    from certify.certificate import certificate, dumps
    from certify.pipeline import run
    from certify.report import html_data, render_html, render_markdown, render_summary

    spec = parse_spec(yaml.safe_dump(spec_dict), "accepted.yaml")  # a value in its range is never refused
    outcome = run(spec, fast=True, simulate=True)
    cert = certificate(outcome, command="certify accepted.yaml --fast")
    dumps(cert)  # refuses NaN and Infinity
    render_markdown(cert), render_summary(cert), render_html(html_data(cert))
    assert cert["verdict"] in ("estimated", "not_certified")


@pytest.fixture
def short_campaigns(monkeypatch):
    """No adversarial search rounds: a campaign is its two planned runs (the search is tested elsewhere);
    and a tenth of --fast's sampling (how well the constants are sampled is tested elsewhere: here only
    that every stage takes the value)."""
    import certify.simulation.campaign as campaign
    from certify.bounds.sampling import Budget

    monkeypatch.setattr(campaign, "SEARCH_ROUNDS", 0)
    small = Budget(structured=4_000, random=1_000, polish=1, max_vertices=64)
    monkeypatch.setattr(Budget, "fast", staticmethod(lambda: small))


def test_every_key_of_the_ranges_is_drawn():
    """The table of ranges and this test's keys stay in step (a new range needs a key here)."""
    used = {id(r) for r, _, _ in KEYS.values()}
    # the ranges of spatial arms only: read and checked by tests/spec/test_dh.py and test_urdf_spec.py; this
    # test draws planar arms (a spatial arm's pipeline costs minutes, not the seconds a drawn example may)
    spatial_only = ("PRODUCT_OF_INERTIA", "DH_LENGTH", "GRAVITY_COMPONENT")
    for name in R.__all__:
        obj = getattr(R, name)
        if isinstance(obj, R.Range) and name not in ("GAIN", "COM", *spatial_only):
            assert id(obj) in used, f"ranges.{name} is not drawn by this test"


@pytest.fixture
def capped_runs(monkeypatch):
    """Each run of the default suite's examples stops after at most 20,000 right-hand sides (the cap of a run
    of 0 s): a drawn duration of 600 s or a stiff drawn frequency then costs what a short run does, and the
    stages still take what the run leaves (an unfinished run, a verdict that says so). The deep variant
    keeps the real caps."""
    import certify.simulation.campaign as campaign

    real = campaign.work_cap
    monkeypatch.setattr(campaign, "work_cap", lambda duration: min(real(duration), campaign.WORK_BASE))


@settings(max_examples=10, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(case=_case())
def test_accepted_values_never_break_a_later_stage(case, short_campaigns, capped_runs):
    key, value, spec = case
    _downstream(spec)


@pytest.mark.slow
@settings(max_examples=400, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(case=_case())
def test_accepted_values_never_break_a_later_stage_deep(case, short_campaigns):
    key, value, spec = case
    _downstream(spec)


@pytest.mark.parametrize("key", sorted(KEYS))
def test_the_ends_of_every_range_are_accepted(key):
    """Validation only (cheap): both ends of each range parse; just outside them is refused."""
    from certify.errors import SpecError

    rng, setter, _ = KEYS[key]
    for end in ([rng.hi] if rng.open_lo else [rng.lo, rng.hi]):
        spec = copy.deepcopy(BASE)
        setter(spec, float(end))
        parse_spec(yaml.safe_dump(spec))
    outside = [float(rng.hi) * 1.5 + 1]
    if rng.lo > 0:
        outside.append(float(rng.lo) / 2)
    for bad in outside:
        spec = copy.deepcopy(BASE)
        setter(spec, bad)
        with pytest.raises(SpecError):
            parse_spec(yaml.safe_dump(spec))
