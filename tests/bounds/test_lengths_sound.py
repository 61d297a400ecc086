"""The rigorous constants enclose an independent dense sample WITHOUT the sampled floor (issue 8 item 2,
MATH.md sections 7 and 8.1).

The branch and bound refuses a bound below its sampled value (the "floor"): a tripwire, not a proof. Here it
is switched off (``BBSettings(floor=False)``) and the sampled input is deliberately useless: every sup's
sampled value is 0 and m1's is far above any eigenvalue, so the tolerance never stops a search early and no
floor could catch an undershooting bound. On random arms (1 to 3 links; uncertain lengths, masses, centres
of mass in x and y, inertias, payload and gravity; a point-to-point move, sometimes joint limits, torque
limits and a measured goal gravity) every constant must still enclose a dense sample computed directly from
the float model, the manipulator's `M`, `Vm`, `G`, `dG` (never from `certify.bounds.estimate`):

    m1 <= lambda_min(M(q, theta)),  lambda_max(M) <= m2,  ||M(q, theta) - M(q, theta_k)|| <= m3,
    ||Vm_u(q, v)|| <= c_u,  ||Vm_u(q, v) v|| <= c'_u  (unit v),  ||G_u(q)|| <= g_u  (minus G_u(goal) when
    measured),  ||dG_u/dq|| <= L_g,  ||G_u(goal)|| <= goal_gravity,  and the feedforward rows
    ||row_i M_k||, ||row_i Vm_k(q, v)||, |G_k,i|, |G_u,i(goal)|.

Theta is drawn at the vertices of its box and inside it (centres of mass and lengths enter nonlinearly, so
the extremes need not sit at vertices).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from certify.bounds import Bound, Constants, operating_set
from certify.bounds.rigorous import BBSettings, rigorous_constants
from certify.model import Manipulator, desired_trajectory, manipulator_for
from certify.spec import parse_spec

SLACK_REL = 1e-9  # the float sample's own rounding, relative to the magnitudes involved
SLACK_ABS = 1e-12
M1_FAKE = 1e6  # m1's fake sampled value: above every eigenvalue, so its search never meets the tolerance


# --------------------------------------------------------------------------------------------------------
# random arms
# --------------------------------------------------------------------------------------------------------
def _num(rng: np.random.Generator, nominal: float, uncertain: bool, rel: float) -> str:
    """A spec number: exact, or uncertain by +-rel (as `{nominal, rel}`) or by an interval around it."""
    if not uncertain:
        return f"{nominal:.4g}"
    if rng.uniform() < 0.5:
        return f"{{nominal: {nominal:.4g}, rel: {rel:.3g}}}"
    lo, hi = nominal * (1 - rel * rng.uniform(0.3, 1)), nominal * (1 + rel * rng.uniform(0.3, 1))
    return f"{{nominal: {nominal:.4g}, range: [{min(lo, hi):.4g}, {max(lo, hi):.4g}]}}"


# the default suite's arms: every kind the generator draws appears among them (the coverage test below)
SEEDS = range(12)


def random_spec_text(seed: int, max_vertices: int = 64) -> str:
    """A random arm as spec YAML; redrawn until its parameter vertex set is at most ``max_vertices``."""
    rng = np.random.default_rng(seed)
    while True:
        n = int(rng.integers(1, 4))
        p = rng.uniform(0.3, 0.7)  # how much of the arm is uncertain
        links = []
        for i in range(n):
            length = rng.uniform(0.2, 1.0)
            # the reported case: an uncertain length on a link that is not the last
            unc_len = (i == 0 and n > 1) or rng.uniform() < p
            cx, cy = rng.uniform(0.1, 0.9) * length, rng.uniform(-0.2, 0.2) * length
            com_x = _num(rng, cx, rng.uniform() < p / 2, 0.2)
            com_y = _num(rng, cy, rng.uniform() < p / 2, 0.5)
            com = f"{{x: {com_x}, y: {com_y}}}"
            links.append(
                f"    - {{length: {_num(rng, length, unc_len, rng.uniform(0.05, 0.3))}, "
                f"mass: {_num(rng, rng.uniform(0.5, 3.0), rng.uniform() < p, 0.2)}, com: {com}, "
                f"inertia: {_num(rng, rng.uniform(0.005, 0.1), rng.uniform() < p, 0.3)}}}"
            )
        gravity = _num(rng, 9.81, rng.uniform() < 0.5, 0.05) if rng.uniform() < 0.8 else "0.0"
        payload = f"  payload: {{mass: [0.0, {rng.uniform(0.1, 1.0):.3g}]}}\n" if rng.uniform() < p else ""
        start = rng.uniform(-1.0, 1.0, n)
        goal = rng.uniform(-1.0, 1.0, n)
        limits = ""
        if rng.uniform() < 0.5:
            a = rng.uniform(1.2, 3.0, n)
            limits = "  joint_limits: [" + ", ".join(f"[{-x:.3f}, {x:.3f}]" for x in a) + "]\n"
        torque = ""
        if rng.uniform() < 0.6:
            torque = "    torque: [" + ", ".join("1000" for _ in range(n)) + "]\n"
        measured = "  gravity_at_goal: measured\n" if rng.uniform() < 0.4 else ""
        text = (
            f"name: random-{seed}\nrobot:\n  kind: planar\n  gravity: {gravity}\n  links:\n"
            + "\n".join(links) + "\n" + payload + limits
            + "trajectory:\n  kind: point-to-point\n"
            + f"  start: [{', '.join(f'{x:.3f}' for x in start)}]\n"
            + f"  goal: [{', '.join(f'{x:.3f}' for x in goal)}]\n  duration: 2.0\n"
            + "controller:\n" + measured + "  limits:\n    kp_max: 100\n    kv_max: 50\n" + torque
            + "initial_error: 0.01\nrequirements:\n  tracking_error: 0.1\n"
        )
        spec = parse_spec(text, f"random-{seed}.yaml")
        if manipulator_for(spec.robot).enclosures().vertex_count <= max_vertices:
            return text


def _setup(text: str):
    spec = parse_spec(text, "arm.yaml")
    arm = manipulator_for(spec.robot)
    tr = desired_trajectory(spec.trajectory, spec.robot.n)
    return spec, arm, tr, operating_set(spec.robot, tr)


def useless_sampled(spec, arm: Manipulator, tr, op) -> Constants:
    """Sampled constants that help no search: 0 for every sup, `M1_FAKE` for the inf m1."""
    zero = Bound(0.0, 0.0, False, "deliberately undershooting")
    n = arm.n
    ff: dict[str, tuple[Bound, ...]] = {}
    if spec.controller.limits.torque is not None:
        ff = {key: (zero,) * n for key in ("M_k_row", "Vm_k_row", "G_k")}
        Fd_k = arm.theta_k[list(arm.box.viscous)]
        ff["Fd_k"] = tuple(Bound(float(x), float(x), False, "spec") for x in Fd_k)
        if spec.controller.gravity_at_goal == "measured":
            ff["G_u_goal"] = (zero,) * n
    return Constants(
        m1=Bound(M1_FAKE, M1_FAKE, False, "deliberately overshooting"),
        m2=zero, m3=zero, lambda3=zero, v_d=zero, c_u=zero, c_u_prime=zero, g_u=zero,
        f_d=zero, f_s=zero, t_d=zero, L_g=zero,
        radius=op.radius, rest_radius=op.rest_radius,
        goal_gravity=zero if tr.goal is not None else None,
        feedforward=ff,
    )


# --------------------------------------------------------------------------------------------------------
# the independent dense sample (float model only)
# --------------------------------------------------------------------------------------------------------
def _thetas(arm: Manipulator, rng: np.random.Generator, count: int) -> np.ndarray:
    """Each uncertain entry at its lower end, its upper end (0.4 each) or uniform inside; nominal first."""
    b = arm.box
    u = rng.uniform(size=(count, b.size))
    th = np.where(u < 0.4, b.lo, np.where(u < 0.8, b.hi, rng.uniform(b.lo, b.hi, size=(count, b.size))))
    th[0] = arm.theta_k
    return th


def _unit(rng: np.random.Generator, count: int, n: int) -> np.ndarray:
    v = rng.normal(size=(count, n))
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def _sym_norm(A: np.ndarray) -> np.ndarray:
    ev = np.linalg.eigvalsh(A)
    return np.maximum(np.abs(ev[..., 0]), np.abs(ev[..., -1]))


def dense_sample(spec, arm: Manipulator, tr, op, seed: int, count: int) -> dict[str, float | list[float]]:
    """The sampled extreme of every constant, straight from the manipulator at random (q, theta, v)."""
    rng = np.random.default_rng(seed)
    n, jb, tk = arm.n, op.joint_box, arm.theta_k
    q = rng.uniform(jb[:, 0], jb[:, 1], size=(count, n))
    th = _thetas(arm, rng, count)
    v = _unit(rng, count, n)
    M, Mk = arm.M(q, th), arm.M(q, tk)
    ev = np.linalg.eigvalsh(M)
    Vu = arm.Vm(q, v, th) - arm.Vm(q, v, tk)
    Gu = arm.G(q, th) - arm.G(q, tk)
    out: dict[str, float | list[float]] = {}
    if tr.goal is not None:
        goal = np.broadcast_to(tr.goal, q.shape)
        Gu_goal = arm.G(goal, th) - arm.G(goal, tk)
        out["goal_gravity"] = float(np.linalg.norm(Gu_goal, axis=1).max())
        if spec.controller.gravity_at_goal == "measured":
            Gu = Gu - Gu_goal
    out.update(
        m1=float(ev[:, 0].min()),
        m2=float(ev[:, -1].max()),
        m3=float(_sym_norm(M - Mk).max()),
        c_u=float(np.linalg.norm(Vu, 2, axis=(1, 2)).max()),
        c_u_prime=float(np.linalg.norm(np.einsum("bkj,bj->bk", Vu, v), axis=1).max()),
        g_u=float(np.linalg.norm(Gu, axis=1).max()),
        L_g=float(_sym_norm(arm.dG(q, th) - arm.dG(q, tk)).max()),
    )
    if spec.controller.limits.torque is not None:
        Vk = arm.Vm(q, v, tk)
        out["M_k_row"] = np.linalg.norm(Mk, axis=2).max(axis=0).tolist()  # rows of the symmetric M_k
        out["Vm_k_row"] = np.linalg.norm(Vk, axis=2).max(axis=0).tolist()
        out["G_k"] = np.abs(arm.G(q, tk)).max(axis=0).tolist()
        if spec.controller.gravity_at_goal == "measured":
            out["G_u_goal"] = np.abs(Gu_goal).max(axis=0).tolist()
    out["scale"] = float(max(1.0, ev[:, -1].max(), np.abs(arm.G(q, th)).max()))
    return out


def violations(rig: Constants, dense: dict) -> list[str]:
    """Every constant whose bound the dense sample beats (beyond the sample's own rounding)."""
    slack = lambda b: SLACK_REL * abs(b) + SLACK_ABS * dense["scale"]  # noqa: E731
    bad = []
    pairs = [(name, getattr(rig, name).bound, dense[name]) for name in
             ("m2", "m3", "c_u", "c_u_prime", "g_u", "L_g")]
    if "goal_gravity" in dense:
        pairs.append(("goal_gravity", rig.goal_gravity.bound, dense["goal_gravity"]))
    for key in ("M_k_row", "Vm_k_row", "G_k", "G_u_goal"):
        if key in dense:
            assert len(rig.feedforward[key]) == len(dense[key])
            rows = zip(rig.feedforward[key], dense[key], strict=True)
            pairs += [(f"{key}[{i}]", b.bound, d) for i, (b, d) in enumerate(rows)]
    for name, bound, d in pairs:
        if not d <= bound + slack(bound):
            bad.append(f"{name}: bound {bound!r} < dense sample {d!r}")
    if not rig.m1.bound <= dense["m1"] + slack(rig.m1.bound):
        bad.append(f"m1: lower bound {rig.m1.bound!r} > dense sample {dense['m1']!r}")
    return bad


def _check(text: str, seed: int, boxes: int, count: int) -> None:
    spec, arm, tr, op = _setup(text)
    settings = BBSettings(floor=False, max_boxes=boxes, batch=32, workers=1)
    rig, stats = rigorous_constants(spec, arm, tr, op, useless_sampled(spec, arm, tr, op), settings=settings)
    # the tolerance stopped nothing early: it can only be met by a constant that is 0 (its target is 1e-12)
    for name, st in stats.items():
        assert st.stopped != "tolerance" or st.bound <= 1e-12, (name, st)
    bad = violations(rig, dense_sample(spec, arm, tr, op, seed, count))
    assert not bad, f"unsound enclosures on\n{text}\n" + "\n".join(bad)


# --------------------------------------------------------------------------------------------------------
# the tests
# --------------------------------------------------------------------------------------------------------
REPORTED = """
name: uncertain-first-length
robot:
  kind: planar
  gravity: 9.81
  links:
    - {length: {nominal: 0.5, rel: 0.2}, mass: 2.0, com: 0.25, inertia: 0.0417}
    - {length: 0.4, mass: 1.5, com: 0.2, inertia: 0.02}
trajectory: {kind: point-to-point, start: [0.0, 0.0], goal: [0.5, 1.0], duration: 2.0}
controller:
  limits: {kp_max: 400, kv_max: 100, torque: [1000, 1000]}
initial_error: 0.05
requirements: {tracking_error: 0.1}
"""


def test_an_uncertain_first_length_is_enclosed_without_the_floor():
    """The reported case (issue 8): with only l_1 uncertain, M_u = Y(q, l) pi_k - Y(q, l_k) pi_k is all
    length; m3 came out 1.5e-16 against a true 0.318 (pi - pi_k = 0), caught only by the floor."""
    spec, arm, tr, op = _setup(REPORTED)
    settings = BBSettings(floor=False, max_boxes=512, batch=32, workers=1)
    rig, _ = rigorous_constants(spec, arm, tr, op, useless_sampled(spec, arm, tr, op), settings=settings)
    dense = dense_sample(spec, arm, tr, op, seed=0, count=20_000)
    assert dense["m3"] > 0.2 and dense["c_u"] > 0.02 and dense["L_g"] > 0.5  # the uncertainty is felt
    assert violations(rig, dense) == []
    assert rig.m3.bound <= 1.5 * dense["m3"]  # and the enclosure is not absurdly loose


LAST_LENGTH = """
name: uncertain-last-length
robot:
  kind: planar
  gravity: 9.81
  links:
    - {length: 0.5, mass: 2.0, com: 0.25, inertia: 0.0417}
    - {length: {nominal: 0.4, rel: 0.3}, mass: 1.5, com: 0.2, inertia: 0.02}
  payload: {mass: [0.2, 1.0]}
trajectory: {kind: point-to-point, start: [0.0, 0.0], goal: [0.5, 1.0], duration: 2.0}
controller:
  limits: {kp_max: 400, kv_max: 100}
initial_error: 0.05
requirements: {tracking_error: 0.1}
"""


def test_an_uncertain_last_length_with_a_payload_is_enclosed_without_the_floor():
    """l_n enters only the payload's (1, l_n, 0, l_n^2): the exact-length evaluators run (Y does not see l_n)
    with pi's interval, and still enclose the sample."""
    spec, arm, tr, op = _setup(LAST_LENGTH)
    b = arm.box
    assert list(b.uncertain) == [b.index("robot.links[1].length"), *b.payload]  # only l_2 and the payload
    settings = BBSettings(floor=False, max_boxes=512, batch=32, workers=1)
    rig, _ = rigorous_constants(spec, arm, tr, op, useless_sampled(spec, arm, tr, op), settings=settings)
    assert "uncertain lengths" not in rig.c_u.method  # the tight (exact-length) evaluators ran
    dense = dense_sample(spec, arm, tr, op, seed=1, count=20_000)
    assert dense["m3"] > 0.1
    assert violations(rig, dense) == []


def test_the_difference_form_is_tighter_than_subtracting_enclosures():
    """MATH.md 8.1's term (Y(q, l) - Y(q, l_k)) pi_k, enclosed by the product rule of
    `certify.model.planar.lengths.Diff`, shrinks with the lengths' box where interval subtraction keeps the
    widths of both enclosures: on a small joint box the difference-form m3 is within a few % of the float
    value at the box's centre."""
    from certify.bounds.verified import sym_norm_upper

    _, arm, *_ = _setup(REPORTED)
    enc = arm.enclosures()
    q0 = 0.7
    lo, hi = np.array([[q0 - 1e-4]]), np.array([[q0 + 1e-4]])
    assert enc.inertial_joints == (1,)
    ub = float(sym_norm_upper(enc.M_u(lo, hi)).max())
    b = arm.box
    th = arm.theta_k.copy()
    true = 0.0
    i = b.index("robot.links[0].length")
    for l1 in (b.lo[i], b.hi[i]):  # ||M_u|| is largest at an end of l_1 here (M_u is affine-quadratic in l_1)
        th[i] = l1
        true = max(true, float(np.linalg.norm(arm.M([0, q0], th) - arm.M([0, q0], arm.theta_k), 2)))
    assert true <= ub <= 1.05 * true


@pytest.mark.parametrize("seed", SEEDS)
def test_rigorous_constants_enclose_a_dense_sample_without_the_floor(seed):
    _check(random_spec_text(seed), seed, boxes=192, count=20_000)


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(100, 130))
def test_rigorous_constants_enclose_a_dense_sample_without_the_floor_large(seed):
    """More arms, larger vertex sets, tighter bounds (a larger budget), a denser sample."""
    _check(random_spec_text(seed, max_vertices=256), seed, boxes=1_000, count=200_000)


def test_the_random_arms_cover_what_they_claim():
    """The generator draws what the tests above rely on: every link count, uncertain lengths on a link
    that is not the last, uncertain centres of mass in x and in y, payload, gravity, torque limits, measured
    goal gravity (a test that cannot fail to cover its cases is no test)."""
    seen = {k: False for k in ("n1", "n2", "n3", "length", "com_x", "com_y", "mass", "inertia", "payload",
                               "gravity", "torque", "measured")}
    for seed in SEEDS:
        spec, arm, _, _ = _setup(random_spec_text(seed))
        b, n = arm.box, arm.n
        unc = set(b.uncertain.tolist())
        seen[f"n{n}"] = True
        named = {b.names[i] for i in unc}  # the spec's key paths of the uncertain entries
        seen["length"] |= any(f"robot.links[{i}].length" in named for i in range(n - 1))
        for key, field in (("com_x", "com.x"), ("com_y", "com.y"), ("mass", "mass"), ("inertia", "inertia")):
            seen[key] |= any(f"robot.links[{i}].{field}" in named for i in range(n))
        seen["payload"] |= b.index("robot.payload.mass") in unc
        seen["gravity"] |= b.index("robot.gravity") in unc
        seen["torque"] |= spec.controller.limits.torque is not None
        seen["measured"] |= spec.controller.gravity_at_goal == "measured"
    assert all(seen.values()), [k for k, v in seen.items() if not v]


def test_a_broken_enclosure_is_caught_without_the_floor():
    """The check itself can fail: an m3 shrunk by 10 % (or a c_u) is reported."""
    spec, arm, tr, op = _setup(REPORTED)
    settings = BBSettings(floor=False, max_boxes=64, batch=32, workers=1)
    rig, _ = rigorous_constants(spec, arm, tr, op, useless_sampled(spec, arm, tr, op), settings=settings)
    dense = dense_sample(spec, arm, tr, op, seed=0, count=20_000)
    for name in ("m3", "c_u", "g_u"):
        b = getattr(rig, name)
        shrunk = dataclasses.replace(rig, **{name: dataclasses.replace(b, bound=0.9 * dense[name])})
        assert any(v.startswith(name + ":") for v in violations(shrunk, dense))
