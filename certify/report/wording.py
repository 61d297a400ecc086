"""What report.md and report.html both say, in the same words: number formats, the verdict's words, the
table of the Lemma's constants, the comparison with [6].

Both renderers read a certificate (the dict of certificate.json) and nothing else; escaping for each format
is certify.report.text's job, so the functions here return plain text.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from ..synthesis.search import ROOM

__all__ = ["BETAS", "CHAIN_COLUMNS", "CONSTANT_ROWS", "OPTIONAL_CONSTANTS", "REFERENCES", "SYMBOLS",
           "VERDICT_WORDS", "chain_rows",
           "gain_sentence", "gap", "gate", "matrix", "num", "on_limits", "passed", "required_tracking_error",
           "robot_sentence"]

VERDICT_WORDS = {
    "certified": "CERTIFIED",
    "not_certified": "NOT CERTIFIED",
    "estimated": "ESTIMATED (not a proof)",
}


def passed(cert: dict) -> bool:
    """certificate.json's ``passed``: exactly when certify exits 0 (certified and every requirement met); for
    a certificate from before the key, the same rule on its verdict and requirements."""
    if isinstance(cert.get("passed"), bool):
        return cert["passed"]
    return cert["verdict"] == "certified" and all(r["met"] for r in cert["requirements"])


def required_tracking_error(cert: dict) -> float | None:
    """The spec's required bound on ||E|| (the "tracking_error" requirement), or None without one."""
    reqs = cert.get("requirements") or []
    return next((r["required"] for r in reqs if r["name"] == "tracking_error"), None)


LIMIT_REL = 1e-6  # a margin this small against the gain, or an alpha this close to an end, is "on" it


def on_limits(cert: dict) -> str | None:
    """When the synthesized optimum sits on a bound of its search (a gain limit, an end of the alpha values
    tried, which span alpha_range), the sentence that says so; None when it is inside, or the gains were
    given. Also the region of attraction (the room kept around initial_error) and the torque limits where
    they bind. Only the certificate's numbers: the re-check's margins kp_max - lambda_max(Kp) and kv_max -
    lambda_max(Kv), the gains, the alpha search, Theorem 1's levels and its torque bound."""
    syn, ctrl = cert.get("synthesis"), cert.get("controller")
    if not syn or not ctrl or ctrl.get("source") != "synthesized":
        return None
    rc = syn.get("recheck") or {}
    hits = []
    for word, key, K in (("lambda_max(Kp) = kp_max", "kp_limit_margin", ctrl["Kp"]),
                         ("lambda_max(Kv) = kv_max", "kv_limit_margin", ctrl["Kv"])):
        margin = rc.get(key)
        if margin is not None and margin <= LIMIT_REL * max(float(np.abs(np.linalg.eigvalsh(K)).max()), 1.0):
            hits.append(word)
    alphas = [p["alpha"] for p in syn["alpha_search"] if p["alpha"] is not None]
    if alphas and len(alphas) > 1 and ctrl["alpha"] is not None:
        if math.isclose(ctrl["alpha"], min(alphas), rel_tol=LIMIT_REL):
            hits.append("alpha at the lower end of alpha_range")
        elif math.isclose(ctrl["alpha"], max(alphas), rel_tol=LIMIT_REL):
            hits.append("alpha at the upper end of alpha_range")
    t1 = cert.get("theorem1") or {}
    level, top = t1.get("level"), t1.get("level_max")
    if level is not None and top and t1.get("holds") and t1.get("initial_error_covered"):
        if level >= (1 - LIMIT_REL) * top:
            hits.append("initial_error only just inside the region of attraction")
        elif level >= (1 - 1e-3) * ROOM * top:
            hits.append(f"the room kept around initial_error: the invariant level is {ROOM:g} of the largest "
                        "certified level")
    tq = t1.get("torque") or {}
    for i, (b, lim) in enumerate(zip(tq.get("bound") or [], tq.get("limits") or [], strict=False)):
        if b is not None and lim and b >= (1 - 1e-3) * lim:
            hits.append(f"the torque limit of joint {i + 1}")
    if not hits:
        return None
    return (f"The optimum sits on a limit of the search ({', '.join(hits)}): the synthesis cannot look past "
            "it, so a wider limit may give a smaller ultimate bound")


def gate(cert: dict) -> tuple[str, str]:
    """The CI gate's one signal: ("PASSED" or "FAILED", why), the word matching the exit code (0 or 1)."""
    reqs = cert["requirements"]
    if passed(cert):
        return "PASSED", "certified" + (", every requirement met" if reqs else " (no requirement given)")
    words = {"certified": "certified", "not_certified": "not certified",
             "estimated": "only estimated (sampled constants: never a proof)"}
    why = words.get(cert["verdict"], cert["verdict"])
    unmet = [f"requirement {r['name']} not met (achieved {num(r['achieved'])}, required {num(r['required'])})"
             for r in reqs if not r["met"]]
    regressed = (cert.get("regression") or {}).get("regressed") or []
    if regressed:
        unmet.append(f"regressed against the baseline certificate ({', '.join(map(str, regressed))})")
    if cert["verdict"] == "certified" and unmet:
        return "FAILED", "certified, but " + "; ".join(unmet)
    return "FAILED", "; ".join([why, *unmet])


# the symbols every report uses, defined once (docs/math.md defines the rest)
SYMBOLS = [
    ("q, q_d", "the joint angles and the desired ones (rad); qd, qdd their rates"),
    ("E", "the tracking error q_d - q (rad)"),
    ("S", "the sliding variable Edot + alpha E"),
    ("y", "the error state [E; S]; ||y||^2 = ||E||^2 + ||S||^2"),
    ("alpha, Kp, Kv", "the controller's gains: reference velocity qd_d + alpha E, torque (14)"),
    ("V*", "the Lyapunov function of Theorem 1, between lambda_L ||y||^2 and lambda_U ||y||^2"),
    ("xi0, xi1, xi2", "the Lemma's quadratic xi2 r^2 - xi1 r + xi0 in r = ||y||; xi1 is the margin"),
    ("_u, _k", "the unknown part (true minus the controller's model) and the known part of M, Vm, G"),
]

# the papers the reports cite
REFERENCES = [
    "[BNL92] H. Berghuis, H. Nijmeijer and P. Löhnberg, \"An addendum on 'Robust control of robots by the "
    "computed torque method'\", Systems & Control Letters, 1992: the controller (14), the Lemma (16) and "
    "Theorems 1 and 2 (equation numbers are this paper's).",
    "[6] Z. Qu, J. F. Dorsey, X. Zhang and D. M. Dawson, \"Robust control of robots by the computed torque "
    "method\", Systems & Control Letters 16 (1991) 25-32: the baseline (scalar gains, 0 < alpha < 1).",
    "[SL87] J.-J. E. Slotine and W. Li, \"On the adaptive control of robot manipulators\", International "
    "Journal of Robotics Research 6 (1987) 49-59: the reference velocity and the sliding variable.",
]

# the constants of the Lemma (docs/math.md, "The constants"), in the reports' order, with what each bounds
CONSTANT_ROWS = [
    ("m1", "inf lambda_min(M) (a lower bound)"),
    ("m2", "sup lambda_max(M)"),
    ("m3", "sup ||M - M_k||"),
    ("lambda3", "sup ||qdd_d||"),
    ("v_d", "sup ||qd_d||"),
    ("c_u", "sup ||Vm_u(q, v)||, ||v|| = 1"),
    ("c_u_prime", "sup ||Vm_u(q, v) v||, ||v|| = 1"),
    ("g_u", "sup ||G_u||"),
    ("L_g", "sup ||dG_u/dq||"),
    ("f_d", "max |Fd - Fd_k|"),
    ("f_s", "||Coulomb bounds||"),
    ("t_d", "disturbance bound"),
    ("c_k", "sup ||Vm_k(q, v)||, ||v|| = 1 (shifted function; planar arms)"),
]
#: constants a certificate may lack (c_k: not computed for every arm, and absent in older certificates)
OPTIONAL_CONSTANTS = ("c_k",)

# the chain table of the "robot" section, per kind of arm: (key of a row, heading)
CHAIN_COLUMNS = {
    "planar": (("joint", "joint"), ("length", "length (m)"), ("mass", "mass (kg)"),
               ("com", "centre of mass along the link (m)"), ("com_left", "... to its left (m)"),
               ("inertia", "inertia about the centre of mass (kg m^2)"), ("limits", "limits (rad)")),
    "dh": (("joint", "joint"), ("a", "a (m)"), ("d", "d (m)"), ("alpha", "alpha (rad)"),
           ("offset", "offset (rad)"), ("limits", "limits (rad)"), ("mass", "mass (kg)"),
           ("rotor_inertia", "rotor inertia (kg m^2)")),
    "urdf": (("joint", "joint"), ("links", "links it carries"), ("mass", "mass of those links (kg)"),
             ("rotor_inertia", "rotor inertia (kg m^2)"), ("limits", "limits (rad)")),
}

BETAS = ("beta0", "beta1", "beta2", "beta3", "beta4")  # the bounds (13) at the design's alpha


def num(x, digits: int = 4) -> str:
    """A value as the reports print it: ``digits`` significant digits, "—" for null, yes/no for booleans."""
    if x is None:
        return "—"
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, (int, float)):
        return f"{x:.{digits}g}"
    return str(x)


def value(v) -> str:
    """A number of the "robot" section: exact, or ``nominal in [lo, hi]``, or a pair of limits."""
    if isinstance(v, dict):
        return f"{num(v['nominal'], 6)} in [{num(v['lo'], 6)}, {num(v['hi'], 6)}]"
    if isinstance(v, list):
        return "[" + ", ".join(num(x, 6) for x in v) + "]"
    return num(v, 6)


def chain_rows(robot: dict) -> tuple[list[str], list[list]]:
    """The chain table's headings and rows, base to tip. A cell is a str (the tool's own text) or a tuple of
    names read from the user's files (a URDF's joint and link names), which each format shows as code."""
    columns = CHAIN_COLUMNS[robot["kind"]]
    names = robot["kind"] == "urdf"

    def cell(key: str, v) -> str | tuple[str, ...]:
        if names and key == "joint":
            return (v,)
        if names and key == "links":
            return tuple(v)
        return str(v) if key == "joint" else value(v)

    rows = [[cell(key, j[key]) for key, _ in columns] for j in robot["chain"]]
    return [heading for _, heading in columns], rows


def robot_sentence(robot: dict, esc: Callable[[str], str] = str) -> str:
    """What the arm is, in one sentence; ``esc`` formats the names the user wrote (the URDF file and its
    flange) for the report's format."""
    n = robot["joints"]
    if robot["kind"] == "planar":
        what = (f"A planar arm of {n} revolute joint{'s' if n > 1 else ''} about the plane's normal, gravity "
                f"{value(robot['gravity'])} m/s^2 along the plane's -y")
        at = "the tip of the last link"
    else:
        source = (f"a DH table ({robot['convention']} convention)" if robot["kind"] == "dh" else
                  f"the URDF file {esc(robot['file'])} (sha256 {robot['sha256'][:16]}…)")
        what = (f"A serial arm of {n} revolute joints from {source}, gravity {value(robot['gravity'])} m/s^2 "
                "in the base frame")
        at = "the last frame" if robot["kind"] == "dh" else f"the frame {esc(robot['flange'])}"
    payload = robot.get("payload")
    return what + (f"; a payload of {value(payload['mass'])} kg at {at}." if payload else "; no payload.")


def matrix(K) -> str:
    """A gain matrix on one line, rows separated by semicolons."""
    if K is None:
        return "—"
    return "[" + "; ".join(", ".join(num(v, 6) for v in row) for row in K) + "]"


def gap(c: dict, lower: bool = False) -> str:
    """bound/sampled - 1 for sups, 1 - bound/sampled for the inf m1: how much the proof gives away."""
    b, s = c.get("bound"), c.get("sampled")
    if b is None or s is None or s == 0:
        return "—"
    return f"{(1 - b / s if lower else b / s - 1) * 100:.2g} %"


def gain_sentence(t1: dict | None, base: dict, esc: Callable[[str], str] = str) -> str:
    """The comparison with [6] in one sentence, on what the synthesis minimises (the certified ultimate bound
    on ||E||); ``esc`` escapes the embedded reason for the report's format."""
    if t1 is None or t1["xi1"] is None:
        return "No design here, so no comparison."
    if base.get("xi1") is None:
        return (f"[6]'s restrictions admit no design here ({esc(base.get('reason') or '')}); "
                "the addendum's freedom gives one.")
    ours, theirs = t1.get("ultimate_bound_E"), base.get("ultimate_bound_E")
    if ours is None or theirs is None:
        return "Theorem 1 does not hold for one of the two designs, so their ultimate bounds do not compare."
    ratio = theirs / ours if ours > 0 else float("inf")
    if ratio <= 1.0 + 1e-6:
        return (
            "Here the addendum gains nothing measurable: the best alpha is below 1 and, with spectral gain "
            "limits, scalar gains already do best."
        )
    return (f"The addendum's freedom (alpha >= 1, matrix gains) lowers the certified ultimate bound on ||E|| "
            f"by a factor {ratio:.3g}.")
