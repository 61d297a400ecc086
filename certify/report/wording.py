"""What report.md and report.html both say, in the same words: number formats, the verdict's words, the
table of the Lemma's constants, the comparison with [6].

Both renderers read a certificate (the dict of certificate.json) and nothing else; escaping for each format
is certify.report.text's job, so the functions here return plain text.
"""

from __future__ import annotations

from collections.abc import Callable

__all__ = ["BETAS", "CONSTANT_ROWS", "VERDICT_WORDS", "gain_sentence", "gap", "matrix", "num"]

VERDICT_WORDS = {
    "certified": "CERTIFIED",
    "not_certified": "NOT CERTIFIED",
    "estimated": "ESTIMATED (not a proof)",
}

# the constants of the Lemma (MATH.md section 2), in the reports' order, with what each bounds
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
]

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
    """The comparison with [6] in one sentence; ``esc`` escapes the embedded reason for the report's
    format."""
    if t1 is None or t1["xi1"] is None:
        return "No design here, so no comparison."
    if base.get("xi1") is None:
        return (f"[6]'s restrictions admit no design here ({esc(base.get('reason') or '')}); "
                "the addendum's freedom gives one.")
    ratio = t1["xi1"] / base["xi1"] if base["xi1"] > 0 else float("inf")
    if ratio <= 1.0 + 1e-6:
        return (
            "Here the addendum gains nothing measurable: the best alpha is below 1 and, with spectral gain "
            "limits, scalar gains already maximise xi1."
        )
    return f"The addendum's freedom (alpha >= 1, matrix gains) raises the margin xi1 by a factor {ratio:.3g}."
