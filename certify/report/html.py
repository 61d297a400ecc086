"""report.html: one self-contained file (inline CSS and SVG, no script, no external request).

The report's data (`html_data`: numbers, table rows and the SVG figures of certify.report.plots) is built
from the certificate alone, apart from rendering it; rendering (`render_html`) is a Jinja2 template with
autoescape on, so every user string (names, descriptions, key paths) is escaped, and every value printed
passes through certify.report.text.clean first (no control or bidi character). User text appears only in
element content, never in a script, a style or an attribute; the only ``|safe`` values are the SVG plots,
whose text plots.py escapes itself (matplotlib writes the SVG; no user text is drawn).
"""

from __future__ import annotations

import functools
from typing import Any

import jinja2
from markupsafe import Markup

from . import plots
from .text import clean
from .wording import (
    BETAS,
    CONSTANT_ROWS,
    REFERENCES,
    SYMBOLS,
    VERDICT_WORDS,
    chain_rows,
    gain_sentence,
    gap,
    gate,
    matrix,
    num,
    on_limits,
    required_tracking_error,
    robot_sentence,
)

__all__ = ["html_data", "render_html"]


def _finalize(value: Any) -> Any:
    """Every ``{{ value }}`` printed: strings cleaned of control and bidi characters, then autoescaped."""
    if isinstance(value, Markup):  # a |safe SVG plot: drawn by plots.py (matplotlib)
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
    env.filters["num"] = num
    env.filters["matrix"] = matrix
    return env


def html_data(cert: dict) -> dict[str, Any]:
    """Everything the template shows, from the certificate (the dict of certificate.json) alone: the arm
    and the simulation figures from its "plots" section (a certificate without it gives a report without
    those figures)."""
    consts = cert["constants"]
    rows = [
        {"key": k, "meaning": m, "sampled": consts[k]["sampled"], "bound": consts[k]["bound"],
         "gap": gap(consts[k], k == "m1"), "rigorous": consts[k]["rigorous"], "method": consts[k]["method"]}
        for k, m in CONSTANT_ROWS if k in consts
    ]
    t1 = cert.get("theorem1")
    figures = cert.get("plots") or {}
    robot = cert.get("robot")
    chain = None
    if robot is not None:
        headings, cells = chain_rows(robot)
        chain = {"sentence": robot_sentence(robot, lambda name: f"“{name}”"), "headings": headings,
                 "rows": cells}
    simulation = figures.get("simulation")
    alpha = (cert.get("controller") or {}).get("alpha")
    return {
        "cert": cert,
        "verdict_words": VERDICT_WORDS.get(cert["verdict"], cert["verdict"]),
        "gate": gate(cert),
        "symbols": SYMBOLS,
        "references": REFERENCES,
        "constant_rows": rows,
        "betas": [{"key": k, **consts[k]} for k in BETAS if k in consts],
        "chain": chain,
        "arm_svg": plots.arm(figures["arm"]) if figures.get("arm") else None,
        "quadratic_svg": plots.lemma_quadratic(t1) if t1 else None,
        "alpha_svg": plots.alpha_search(cert["synthesis"]["alpha_search"], alpha,
                                        required_tracking_error(cert))
        if cert.get("synthesis") else None,
        "simulation_svgs": plots.simulation(
            simulation, t1["ultimate_bound_E"], cert["simulation"].get("torque_bound"),
            (t1.get("torque") or {}).get("limits")) if t1 and simulation else [],
        "gain_sentence": gain_sentence(t1, cert["baseline"]),
        "on_limits": on_limits(cert),
    }


def render_html(data: dict[str, Any]) -> str:
    """report.html's text from `html_data`."""
    return _env().get_template("report.html.j2").render(**data)
