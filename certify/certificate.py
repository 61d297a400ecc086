"""certificate.json (schema ``certify/certificate/v1``, SPEC.md section 4) from a run's `Outcome`.

The theorem sections serialise the theorems' dataclasses (`certify.theorems`) through one field map each
(`DESIGN_FIELDS`, `REST_FIELDS`); Theorem 2's conditions are listed as the theorem decided them (ids,
met, why), never re-derived from its words.

Plain JSON floats; a quantity that does not exist (no real roots, theorem not applicable, an infinite
radius) is ``null``, never NaN or Infinity. Fields beyond SPEC.md's list are additions, never renames.
No wall-clock figure appears outside ``timings_s``: the same spec gives the same certificate, byte for
byte, however busy the machine (tests/test_determinism.py).

The last field, "plots", holds what report.html's figures need beyond the other sections (`plots`): the arm
at its nominal pose and downsampled time series of a few runs, so that `certify report` re-renders both
reports from certificate.json alone. Its number lists are written on one line each (`dumps`).
"""

from __future__ import annotations

import json
import math
import operator
import platform
from typing import Any

import numpy as np

from . import __version__
from .bounds.constants import Bound
from .pipeline import Outcome
from .spec.types import DHRobot, PlanarRobot, Uncertain, UrdfRobot
from .synthesis import Design
from .theorems import Theorem2

__all__ = ["PLOT_DIGITS", "SCHEMA", "certificate", "dumps", "finite", "plots", "robot"]

SCHEMA = "certify/certificate/v1"

# What certificate.json says of a design, key by key (SPEC.md section 4): the attribute of `Design` it reads,
# and whether it is a result of Theorem 1 that exists only when the theorem holds (null otherwise). The
# "theorem1" and "baseline" sections both take their numbers from here.
DESIGN_FIELDS: dict[str, tuple[str, bool]] = {
    "holds": ("ultimate.holds", False),
    "s3": ("lemma.s3", False),
    "lambda2": ("lemma.lambda2", False),
    "xi0": ("lemma.xi0", False),
    "xi1": ("lemma.xi1", False),
    "xi2": ("lemma.xi2", False),
    "r1": ("ultimate.r1", False),
    "r2": ("ultimate.r2", False),
    "lambda_L": ("lemma.lambda_L", False),
    "lambda_U": ("lemma.lambda_U", False),
    "ultimate_bound_y": ("ultimate.ultimate_y", True),
    "ultimate_bound_E": ("ultimate.ultimate_E", True),
    "region_of_attraction_y": ("ultimate.region_y", True),
    "initial_error_covered": ("ultimate.initial_error_covered", False),
    "envelope_y": ("ultimate.envelope_y", True),
    "level": ("ultimate.level", False),
    "level_max": ("ultimate.level_max", False),
    "ultimate_level": ("ultimate.ultimate_level", True),
    "ultimate_bound_E_16b": ("ultimate.ultimate_E_16b", True),
    "ultimate_bound_E_V": ("ultimate.ultimate_E_V", True),
    "shift_b": ("ultimate.shift", True),
    "shift_level": ("ultimate.shift_level", True),
}
THEOREM1_KEYS = tuple(DESIGN_FIELDS)
# "synthesis"'s objective: of synthesized gains, of gains the spec gives
OBJECTIVES = ("minimise the verified ultimate bound on ||E|| of Theorem 1 over alpha and symmetric Kp, Kv",
              "none: the spec gives the gains, which are re-checked, not synthesized")
BASELINE_KEYS = ("xi1", "holds", "ultimate_bound_E", "region_of_attraction_y")
# "theorem2"'s numbers at rest: key -> the attribute of `certify.theorems.Asymptotic` (all null when Theorem 2
# does not apply)
REST_FIELDS = {
    "xi1": "xi1", "xi2": "xi2", "L_g": "L_g", "region_of_attraction_y": "region_y", "caught": "caught",
}


def finite(x: float | None) -> float | None:
    """A number for JSON: None for a quantity that does not exist or is infinite."""
    if x is None or not math.isfinite(x):
        return None
    return float(x)


def _num(x: Any) -> Any:
    if x is None:
        return None
    if isinstance(x, (bool, np.bool_)):
        return bool(x)
    if isinstance(x, (int, float, np.floating, np.integer)):
        return finite(float(x))
    return x


def _value(u: Uncertain) -> Any:
    """A spec number as the "robot" section writes it: a plain number when exact, else its nominal and
    range (as "operating_set" writes a parameter)."""
    if u.is_exact:
        return _num(u.nominal)
    return {"nominal": _num(u.nominal), "lo": _num(u.lo), "hi": _num(u.hi)}


def _sum(parts: list[Uncertain]) -> Any:
    """The sum of spec numbers, as `_value` writes one (a body's mass from its links' for the report)."""
    if all(u.is_exact for u in parts):
        return _num(sum(u.nominal for u in parts))
    return {k: _num(sum(getattr(u, k) for u in parts)) for k in ("nominal", "lo", "hi")}


def _limits(lim: Any) -> Any:
    """A joint's limits, or null where it has none (or an end is not finite)."""
    if lim is None or not all(math.isfinite(x) for x in lim):
        return None
    return [_num(lim[0]), _num(lim[1])]


def robot(r: PlanarRobot | DHRobot | UrdfRobot) -> dict:
    """The "robot" section: what the spec describes, joint by joint from base to tip (the report's chain
    table). Each kind has its own row keys; an uncertain number is written with its nominal and range,
    joint limits in rad (null where there are none), masses in kg, rotor inertias in kg m^2."""
    n = r.n
    limits = r.joint_limits or [None] * n  # a DH arm writes its limits per row (below)
    payload = None if r.payload is None else {"mass": _value(r.payload.mass)}
    if r.kind == "planar":
        return {"kind": "planar", "joints": n, "gravity": _value(r.gravity), "payload": payload,
                "chain": [{"joint": i + 1, "length": _value(link.length), "mass": _value(link.mass),
                           "com": _value(link.com_x), "com_left": _value(link.com_y),
                           "inertia": _value(link.inertia),
                           "limits": _limits(limits[i])}
                          for i, link in enumerate(r.links)]}
    gravity = [_num(g) for g in r.gravity]
    if r.kind == "dh":
        return {"kind": "dh", "joints": n, "convention": r.convention, "gravity": gravity, "payload": payload,
                "chain": [{"joint": i + 1, "a": _num(j.a), "d": _num(j.d), "alpha": _num(j.alpha),
                           "offset": _num(j.offset), "limits": _limits(j.limits),
                           "mass": _value(b.mass), "rotor_inertia": _value(j.armature)}
                          for i, (j, b) in enumerate(zip(r.joints, r.links, strict=True))]}
    carried = [[link for link in r.links if link.body == i] for i in range(n)]
    return {"kind": "urdf", "joints": n, "file": r.file, "sha256": r.sha256, "flange": r.flange,
            "gravity": gravity, "payload": payload,
            "chain": [{"joint": name, "links": [link.name for link in carried[i]],
                       "mass": _sum([link.mass for link in carried[i]]),
                       "rotor_inertia": _value(r.armature[i]), "limits": _limits(limits[i])}
                      for i, name in enumerate(r.joints)]}


def _matrix(K: np.ndarray) -> list[list[float]]:
    return [[float(v) for v in row] for row in np.asarray(K)]


def _bound(b: Bound) -> dict:
    return {
        "bound": _num(b.bound),
        "sampled": _num(b.sampled),
        "rigorous": b.rigorous,
        "method": b.method,
        "argmax": b.argmax,
    }


def _versions() -> dict[str, str]:
    from importlib.metadata import PackageNotFoundError, version

    out = {"python": platform.python_version()}
    for pkg in ("numpy", "scipy", "cvxpy", "clarabel", "crival", "crlin", "PyYAML"):
        try:
            out[pkg] = version(pkg)
        except PackageNotFoundError:
            out[pkg] = "absent"
    return out


def _field(d: Design, key: str) -> Any:
    """certificate.json's ``key`` of `DESIGN_FIELDS`, read from ``d``."""
    path, only_if_holds = DESIGN_FIELDS[key]
    return None if only_if_holds and not d.ultimate.holds else _num(operator.attrgetter(path)(d))


def _fields(d: Design, keys: tuple[str, ...]) -> dict[str, Any]:
    return {key: _field(d, key) for key in keys}


def _theorem1(d: Design) -> dict:
    """The "theorem1" section: Theorem 1 and its Lemma, why the design does not certify, the torque bound."""
    tc = d.torque
    return {
        **_fields(d, THEOREM1_KEYS),
        "reasons": list(d.reasons),
        "torque": None
        if tc is None
        else {
            "limits": list(tc.limits),
            "bound": [_num(x) for x in tc.bound],
            "E_max": _num(tc.e_max),
            "S_max": _num(tc.s_max),
            "within_limits": tc.within,
        },
    }


def _theorem2(t2: Theorem2) -> dict:
    """The "theorem2" section: the applicability conditions as Theorem 2 decided them, its numbers at rest."""
    rest = t2.rest
    return {
        "applicable": t2.applicable,
        "conditions": [
            {"condition": c.id.value, "text": c.text, "met": c.met, "why": c.why} for c in t2.conditions
        ],
        "reasons": list(t2.reasons),
        "holds": t2.holds,
        **{key: None if rest is None else _num(getattr(rest, attr)) for key, attr in REST_FIELDS.items()},
    }


def _design_summary(d: Design | None) -> dict | None:
    if d is None:
        return None
    return {"alpha": _num(d.alpha), "Kp": _matrix(d.Kp), "Kv": _matrix(d.Kv), **_fields(d, BASELINE_KEYS)}


def certificate(out: Outcome, command: str = "") -> dict:
    """The certificate of one run as a JSON-ready dict; ``command`` is the command line that made it."""
    spec, c, d = out.spec, out.constants, out.design
    constants: dict[str, Any] = {name: _bound(b) for name, b in c.named().items()}
    if d is not None:
        sampled = c.betas(d.alpha, "sampled")
        for k in ("beta0", "beta1", "beta2", "beta3", "beta4"):
            constants[k] = {"bound": _num(getattr(d.lemma.betas, k)), "sampled": _num(getattr(sampled, k))}
    if c.goal_gravity is not None:
        constants["goal_gravity"] = _bound(c.goal_gravity)
    if c.feedforward:
        constants["feedforward"] = {k: [_num(b.bound) for b in v] for k, v in c.feedforward.items()}

    controller = None
    synthesis = None
    if d is not None:
        controller = {"alpha": _num(d.alpha), "Kp": _matrix(d.Kp), "Kv": _matrix(d.Kv), "source": d.source}
        rc = d.recheck
        synthesis = {
            "objective": OBJECTIVES[d.source == "given"],
            "alpha_search": [
                {"alpha": _num(p.alpha), "xi1": _num(p.xi1), "ultimate_bound_E": _num(p.ultimate_E),
                 "status": p.status}
                for p in out.search
            ],
            "recheck": None
            if rc is None
            else {
                "method": "crlin.eig_sym and Gershgorin discs in outward-rounded arithmetic",
                "Kp_lambda_min": _num(rc.Kp_pd),
                "Kv_lambda_min": _num(rc.Kv_pd),
                "kp_limit_margin": _num(rc.kp_limit),
                "kv_limit_margin": _num(rc.kv_limit),
                "s3_verified": _num(rc.s3),
                "s3_solver": _num(rc.s3_solver),
                "passed": rc.passed,
            },
        }

    theorem1 = _theorem1(d) if d is not None else None
    theorem2 = _theorem2(out.theorem2) if out.theorem2 is not None else None
    b = out.baseline
    baseline = {"method": "qu1991",
                "restrictions": "scalar gains Kp = (s1 - alpha s2) I, Kv = s2 I; 0 < alpha < 1"}
    summary = _design_summary(b.design)
    if summary is None:
        baseline.update({"alpha": None, "Kp": None, "Kv": None, "xi1": None, "ultimate_bound_E": None,
                         "region_of_attraction_y": None, "holds": False, "reason": b.reason})
    else:
        baseline.update(summary)
        baseline.update({"s1": _num(b.s1), "s2": _num(b.s2)})

    return {
        "schema": SCHEMA,
        "name": spec.name,
        "description": spec.description,
        "spec_file": spec.source,
        "spec_sha256": spec.sha256,
        "tool_version": __version__,
        "versions": _versions(),
        "mode": "fast" if out.fast else "full",
        "command": command,
        "verdict": out.verdict,
        "passed": out.exit_code == 0,  # the CI gate: exactly when certify exits 0
        "reason": out.reason,
        "initial_error": spec.initial_error,
        "controller": controller,
        "constants": constants,
        "robot": robot(spec.robot),
        "operating_set": {
            "joint_box": [[_num(lo), _num(hi)] for lo, hi in np.asarray(_joint_box(out))],
            "joint_limit_radius_E": _num(c.radius),
            "rest_joint_limit_radius_E": _num(c.rest_radius),
            "parameters": {
                name: {"nominal": float(nom), "lo": float(lo), "hi": float(hi)}
                for name, nom, lo, hi in zip(out.arm.box.names, out.arm.box.nominal, out.arm.box.lo,
                                             out.arm.box.hi, strict=True)
                if hi > lo
            },
        },
        "synthesis": synthesis,
        "theorem1": theorem1,
        "theorem2": theorem2,
        "baseline": baseline,
        "requirements": [
            {"name": r.name, "required": _num(r.required), "achieved": _num(r.achieved), "met": r.met}
            for r in out.requirements
        ],
        "simulation": _simulation(out),
        "timings_s": {k: round(v, 3) for k, v in out.timings.items()},
        "plots": plots(out),
    }


def _rerun_version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("rerun-sdk")
    except PackageNotFoundError:
        return "absent"


def _simulation(out: Outcome) -> dict:
    c = out.campaign
    if c is None:
        return {"runs": 0, "confirmed": None, "worst_E_tail": None, "recording": None,
                "note": out.simulation_note}
    w = c.worst
    ult = _field(out.design, "ultimate_bound_E") if out.design is not None else None
    names = out.arm.box.names
    return {
        "runs": len(c.runs),
        "confirmed": c.confirmed,
        "plant": "Pinocchio ABA at the true parameters (independent of the tool's dynamics); BDF, rtol 1e-6",
        "worst_E_tail": _num(c.worst_E_tail),
        "worst_case": {
            "run": w.spec.label,
            "theta": {names[i]: float(w.spec.theta[i]) for i in out.arm.box.uncertain},
            "y0": [float(x) for x in w.spec.y0],
            "max_y_over_envelope": _num(w.ratio),
        },
        "worst_E_from_rest": _num(c.worst_E_inside),
        # certified ultimate bound on ||E|| / worst ||E|| seen in runs from y(0) = 0 (covered for all t)
        "conservatism_ratio": _num(ult / c.worst_E_inside) if ult and c.worst_E_inside else None,
        "max_abs_torque": [_num(x) for x in c.max_torque],  # null where a run broke down (not finite)
        # the per-joint bounds the runs were held to: the certified torque bounds, when limits were given
        "torque_bound": [_num(x) for x in c.bounds.torque] if c.bounds.torque is not None else None,
        "violations": [{"run": r.spec.label, "what": v} for r, v in c.violations],
        # runs that stopped short (work cap, integrator failure): no violation, but no confirmation either
        "unfinished": [{"run": r.spec.label, "status": r.status.value, "why": r.unfinished_reason,
                        "rhs_evaluations": r.rhs_evaluations, "work_cap": r.work_cap} for r in c.unfinished],
        "recording": "simulation.rrd",
        "rerun_version": _rerun_version(),
    }


def _joint_box(out: Outcome) -> np.ndarray:
    jl = out.spec.robot.joint_limits
    return np.array(jl) if jl is not None else np.tile([-math.pi, math.pi], (out.spec.robot.n, 1))


# ---- "plots": what report.html draws beyond the other sections ------------------------------------------

PLOT_DIGITS = 8  # significant digits of every number in "plots": far below a pixel of report.html's figures
PLOT_STEP = 3  # every third sample of a run (500 of its 1,500) and its peaks: what the simulation plots draw
PLOT_RUNS_FROM_REST = 4  # the runs from y(0) = 0 with the largest max ||E(t)||
JOINT_STEP = 15  # every 15th sample (100 of 1,500) of the per-joint series: q, q_d and the torques
JOINT_DIGITS = 6  # their significant digits: a pixel is a thousandth of a plot's height


def _rounded(x: float, digits: int = PLOT_DIGITS) -> float | None:
    """``x`` to ``digits`` significant digits; None when it is not finite."""
    return float(f"{x:.{digits}g}") if math.isfinite(x) else None


def _series(xs: np.ndarray, digits: int = PLOT_DIGITS) -> list[float | None]:
    return [_rounded(float(x), digits) for x in xs]


def _arm_picture(out: Outcome) -> dict:
    """The arm at the nominal parameters and q_d(0) (the middle of the joint box for a 'bounds' trajectory):
    the model's forward kinematics, base to tip, in m."""
    arm, traj = out.arm, out.trajectory
    q = traj.q(np.array([0.0]))[0] if traj.explicit else traj.position_box.mean(axis=1)
    joints = arm.joint_positions(q, arm.theta_k)  # (n + 1, 3)
    return {"q": _series(q), "joint_positions": [_series(p) for p in joints]}


def _torque_run(c) -> Any:
    """The run whose torque came closest to its reference: the certified bound |T_i| <= bound_i when torque
    limits are given, else the campaign's largest |T_i| (None when no run has a sample)."""
    runs = [r for r in c.runs if len(r.t)]
    if not runs:
        return None
    peaks = np.array([np.abs(r.torque).max(axis=0) for r in runs])
    peaks = np.where(np.isfinite(peaks), peaks, 0.0)  # a run that broke down is reported, not plotted here
    ref = np.array(c.bounds.torque, float) if c.bounds.torque is not None else peaks.max(axis=0)
    ref = np.where(ref > 0, ref, 1.0)  # a joint that never moved (zero torque) scores 0, not 0/0
    return runs[int(np.argmax((peaks / ref).max(axis=1)))]


def _runs(out: Outcome) -> dict | None:
    """||E(t)|| of the runs from y(0) = 0 that strayed furthest; ||y(t)|| and V*(t) of the run closest to its
    envelope, with that run's envelope and invariant level; that run's q(t) and q_d(t) per joint ("joints");
    T(t) per joint of the run whose torque came closest to its certified bound (or, without torque limits, to
    the campaign's largest torque).

    The norms: every `PLOT_STEP`-th sample, and the peak of every series drawn (so that a figure's highest
    point is the number the certificate states), at the same sample numbers for every run: the campaign
    samples every run at the same even times, so a run's times are the first ones of the shared "t" (a run
    whose are not, one that stopped early at other times, has its own "t"). The per-joint series, n of them
    per quantity, every `JOINT_STEP`-th sample (and each torque's peak) with their own "t", to
    `JOINT_DIGITS` digits: smooth curves that a hundred points draw, so that a seven-joint arm's plots stay
    a few tens of kB."""
    c = out.campaign
    if c is None:
        return None
    rest = sorted((r for r in c.runs if r.from_rest), key=lambda r: -float(r.E_norm.max()))
    rest = rest[:PLOT_RUNS_FROM_REST]
    w = c.worst
    series = [r.E_norm for r in rest] + [w.y_norm, w.V]
    longest = max((r.t for r in [*rest, w]), key=len)
    pick = np.union1d(np.arange(0, len(longest), PLOT_STEP), [int(np.argmax(x)) for x in series if len(x)])
    t = longest[pick]

    def mine(r) -> np.ndarray:
        return pick[pick < len(r.t)]

    def times(r) -> dict:
        own = r.t[mine(r)]
        return {} if np.array_equal(own, t[: len(own)]) else {"t": _series(own)}

    coarse = np.arange(0, len(w.t), JOINT_STEP)
    result = {
        "t": _series(t),
        "from_rest": [{"run": r.spec.label, **times(r), "E": _series(r.E_norm[mine(r)])} for r in rest],
        "worst": {
            "run": w.spec.label, **times(w),
            "y": _series(w.y_norm[mine(w)]), "V": _series(w.V[mine(w)]),
            "envelope_y": _rounded(w.envelope_y), "level": _rounded(w.level),
        },
        "joints": {
            "run": w.spec.label, "t": _series(w.t[coarse]),
            "q": [_series(x, JOINT_DIGITS) for x in w.q[coarse].T],
            "q_d": [_series(x, JOINT_DIGITS) for x in (w.q + w.E)[coarse].T],
        },
    }
    tr = _torque_run(c)
    if tr is not None:
        peaks = [int(np.argmax(x)) for x in np.abs(tr.torque).T]
        coarse = np.union1d(np.arange(0, len(tr.t), JOINT_STEP), peaks)
        result["torque"] = {"run": tr.spec.label, "t": _series(tr.t[coarse]),
                            "T": [_series(x, JOINT_DIGITS) for x in tr.torque[coarse].T]}
    return result


def plots(out: Outcome) -> dict:
    """certificate.json's "plots": the arm picture ("arm") and, when a campaign ran, its time series
    ("simulation", else null), each number to `PLOT_DIGITS` significant digits."""
    return {"arm": _arm_picture(out), "simulation": _runs(out)}


def _inline(x: Any, level: int) -> str:
    """JSON text of ``x`` indented as ``json.dumps(indent=2)`` would at ``level``, except that a list of
    numbers (a time series, a point) stays on one line."""
    if isinstance(x, list) and not any(isinstance(v, (list, dict)) for v in x):
        return json.dumps(x, allow_nan=False)
    pad, inner = "  " * level, "  " * (level + 1)
    if isinstance(x, dict) and x:
        items = (f"{inner}{json.dumps(k)}: {_inline(v, level + 1)}" for k, v in x.items())
        return "{\n" + ",\n".join(items) + f"\n{pad}}}"
    if isinstance(x, list):
        return "[\n" + ",\n".join(f"{inner}{_inline(v, level + 1)}" for v in x) + f"\n{pad}]"
    return json.dumps(x, allow_nan=False)


def dumps(cert: dict) -> str:
    """JSON text; refuses NaN/Infinity so a broken number can never be written.

    Indented by two spaces; "plots" comes last, its number lists each on one line (thousands of numbers,
    one per line, would make certificate.json unreadable)."""
    rest = {k: v for k, v in cert.items() if k != "plots"}
    text = json.dumps(rest, indent=2, allow_nan=False)
    if "plots" in cert:
        text = text[: -len("\n}")] + ',\n  "plots": ' + _inline(cert["plots"], 1) + "\n}"
    return text + "\n"
