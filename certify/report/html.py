"""report.html: one self-contained file (inline CSS and SVG, no script, no external request).

The report's data (numbers and pre-rendered SVG plots) is built apart from rendering it; rendering is a
Jinja2 template with autoescape on, so every user string (names, descriptions, key paths) is escaped, and
every value printed passes through certify.report.text.clean first (no control or bidi character). User text
appears only in element content, never in a script, a style or an attribute; the only ``|safe`` values are
the SVG plots, whose labels svg.py escapes (and cleans) itself.
"""

from __future__ import annotations

import functools
import math
from typing import Any

import jinja2
import numpy as np
from markupsafe import Markup

from .markdown import CONSTANT_ROWS, VERDICT_WORDS, _gain_sentence, _gap
from .svg import Series, arm_picture, line_plot
from .text import clean

__all__ = ["html_data", "render_html"]


def _finalize(value: Any) -> Any:
    """Every ``{{ value }}`` printed: strings cleaned of control and bidi characters, then autoescaped."""
    if isinstance(value, Markup):  # a |safe SVG plot: built and escaped by svg.py
        return value
    return clean(value) if isinstance(value, str) else value


@functools.cache
def _env() -> jinja2.Environment:
    """Built once (compiling the template costs more than rendering it); rendering does not change it."""
    env = jinja2.Environment(
        loader=jinja2.PackageLoader("certify.report", "templates"),
        autoescape=True,
        undefined=jinja2.StrictUndefined,
        trim_blocks=True,
        lstrip_blocks=True,
        finalize=_finalize,
    )
    env.filters["num"] = lambda x, d=4: "—" if x is None else ("yes" if x is True else "no" if x is False else f"{x:.{d}g}")
    return env


def _quadratic_plot(t1: dict) -> str | None:
    """xi2 r^2 - xi1 r + xi0 (V*dot <= ||y|| times it), with its roots."""
    xi0, xi1, xi2, r1, r2 = (t1[k] for k in ("xi0", "xi1", "xi2", "r1", "r2"))
    if r1 is None:
        return None
    top = (r2 if r2 is not None else 4 * r1) * 1.1
    r = np.linspace(0, top, 400)
    p = xi2 * r**2 - xi1 * r + xi0
    return line_plot(
        [Series(list(r), list(p), "xi2 r^2 - xi1 r + xi0"), Series([0, top], [0, 0], "0", dashed=True, color="#777")],
        title="Lemma (16b): V*dot <= ||y|| (xi0 - xi1 ||y|| + xi2 ||y||^2)",
        xlabel="||y||",
        ylabel="quadratic",
        hlines=(),
    ) + f'<p class="caption">roots r1 = {r1:.4g}, r2 = {"∞" if r2 is None else f"{r2:.4g}"}: V* decreases between them.</p>'


def _alpha_plot(search: list[dict]) -> str | None:
    pts = [p for p in search if p["xi1"] is not None]
    if len(pts) < 2:
        return None
    a = [p["alpha"] for p in pts]
    xi = [p["xi1"] for p in pts]
    ue = [p["ultimate_bound_E"] if p["ultimate_bound_E"] is not None else math.nan for p in pts]
    return line_plot([Series(a, xi, "xi1 (verified)")], title="Synthesis: margin xi1 against alpha", xlabel="alpha",
                     ylabel="xi1", logx=True) + line_plot(
        [Series(a, ue, "ultimate bound on ||E||", color="#d62728")],
        title="Synthesis: certified ultimate bound on ||E|| against alpha", xlabel="alpha", ylabel="rad", logx=True,
        logy=True)


def _simulation_plots(outcome, t1: dict) -> list[str]:
    c = outcome.campaign
    if c is None:
        return []
    w = c.worst
    rest = [r for r in c.runs if r.from_rest]
    plots = []
    series = []
    for r in sorted(rest, key=lambda r: -float(r.E_norm.max()))[:4]:
        series.append(Series(list(r.t[::3]), list(r.E_norm[::3]), r.spec.label))
    if series:
        plots.append(line_plot(series, title="||E(t)|| of runs from y(0) = 0 against the certified ultimate bound",
                               xlabel="t (s)", ylabel="rad", hlines=((t1["ultimate_bound_E"], "certified ultimate bound"),)))
    plots.append(line_plot([Series(list(w.t[::3]), list(w.y_norm[::3]), f"||y(t)|| ({w.spec.label})")],
                           title="||y(t)|| of the run closest to its envelope", xlabel="t (s)", ylabel="||y||",
                           hlines=((w.envelope_y, "certified envelope"),), logy=True))
    plots.append(line_plot([Series(list(w.t[::3]), list(np.maximum(w.V[::3], 1e-300)), f"V*(t) ({w.spec.label})")],
                           title="V*(t) against its invariant level", xlabel="t (s)", ylabel="V*",
                           hlines=((w.level, "invariant level"),), logy=True))
    return plots


def _arm(outcome) -> str:
    arm, traj = outcome.arm, outcome.trajectory
    q = traj.q(np.array([0.0]))[0] if traj.explicit else traj.position_box.mean(axis=1)
    pts = [(float(x), float(y)) for x, y, _ in arm.joint_positions(q, arm.theta_k)]  # the model's kinematics
    return arm_picture(pts, title=f"the arm at q_d(0) = [{', '.join(f'{v:.3g}' for v in q)}] rad")


def html_data(cert: dict, outcome=None) -> dict[str, Any]:
    """Everything the template shows: the certificate plus pre-rendered plots.

    Without ``outcome`` (a certificate read back from certificate.json) the report has no arm picture or
    simulation plots; everything else comes from ``cert`` alone.
    """
    consts = cert["constants"]
    rows = [
        {"key": k, "meaning": m, "sampled": consts[k]["sampled"], "bound": consts[k]["bound"],
         "gap": _gap(consts[k], k == "m1"), "rigorous": consts[k]["rigorous"], "method": consts[k]["method"]}
        for k, m in CONSTANT_ROWS
    ]
    t1 = cert.get("theorem1")
    return {
        "cert": cert,
        "verdict_words": VERDICT_WORDS.get(cert["verdict"], cert["verdict"]),
        "constant_rows": rows,
        "betas": [{"key": k, **consts[k]} for k in ("beta0", "beta1", "beta2", "beta3", "beta4") if k in consts],
        "arm_svg": _arm(outcome) if outcome is not None else None,
        "quadratic_svg": _quadratic_plot(t1) if t1 else None,
        "alpha_svg": _alpha_plot(cert["synthesis"]["alpha_search"]) if cert.get("synthesis") else None,
        "simulation_svgs": _simulation_plots(outcome, t1) if t1 and outcome is not None else [],
        "gain_sentence": _gain_sentence(t1, cert["baseline"]),
    }


def render_html(data: dict[str, Any]) -> str:
    return _env().get_template("report.html.j2").render(**data)
