"""The sweep's table -> sweep.html (self-contained: inline CSS and SVG, no script) and sweep.md.

As for report.html (certify/report/html.py): the page's data is built apart from rendering it; the template
is Jinja2 with autoescape on and every printed string passes through `certify.report.text.clean`, so text
the user wrote (the sweep's name and description, file names, a robot file's path, the reason a point
failed, which quotes the value it refused) is shown, never obeyed. User text appears only in element content;
the only ``|safe`` values are the SVG figures (certify/sweep/plots.py). sweep.md escapes the same text with
the reports' Markdown rules (`certify.report.text`).
"""

from __future__ import annotations

import functools
import math
from typing import Any

import jinja2
import pandas as pd
from markupsafe import Markup

from .. import __version__
from ..report.text import clean, md_code, md_inline, md_paragraphs, row
from ..report.wording import num
from . import plots
from .execute import Run
from .spec import Sweep
from .table import category

__all__ = ["page_data", "render_html", "render_markdown"]

_SHOWN = ("status", "verdict", "passed", "xi1", "ultimate_bound_E", "region_of_attraction_y",
          "theorem2_holds", "alpha", "Kp_eig_min", "Kp_eig_max", "Kv_eig_min", "Kv_eig_max")
_TAIL = ("cached", "seconds", "reason")


def _finalize(value: Any) -> Any:
    if isinstance(value, Markup):
        return value
    return clean(value) if isinstance(value, str) else value


@functools.cache
def _env() -> jinja2.Environment:
    return jinja2.Environment(
        loader=jinja2.PackageLoader("certify.sweep", "templates"),
        autoescape=True,
        undefined=jinja2.StrictUndefined,
        trim_blocks=True,
        lstrip_blocks=True,
        finalize=_finalize,
    )


def _text(x: Any) -> str:
    """A table value as the page prints it: 4 significant digits, yes/no, "—" where there is none."""
    if x is None or x is pd.NA or (isinstance(x, float) and math.isnan(x)):
        return "—"
    if isinstance(x, bool):
        return num(x)
    if isinstance(x, (int, float)):
        return num(float(x), 4)
    return str(x)


def _plain(x: Any) -> Any:
    """A DataFrame cell as a Python value (numpy and pandas scalars unwrapped, missing as None)."""
    if x is None or x is pd.NA:
        return None
    if hasattr(x, "item"):
        x = x.item()
    if isinstance(x, float) and math.isnan(x):
        return None
    return x


def _options(sweep: Sweep) -> str:
    o = sweep.options
    parts = ["--fast" if o.fast else "rigorous constants"]
    if o.simulate is not None:
        parts.append("the campaign" if o.simulate else "--no-simulate")
    parts.append(f"--tol {o.tol}")
    parts.append(f"--budget {o.budget}" if o.budget is not None else "the default budget")
    return ", ".join(parts)


def page_data(sweep: Sweep, run: Run, df: pd.DataFrame) -> dict[str, Any]:
    """Everything sweep.html and sweep.md show: the counts, one figure per swept key, the table's rows."""
    records = [{k: _plain(v) for k, v in rec.items()} for rec in df.to_dict("records")]
    for rec, r in zip(records, run.results, strict=True):
        rec["category"] = category(r)
    cats = [rec["category"] for rec in records]
    kinds = ("certified", "estimated", "lost", "failed")
    counts = {"points": len(records), **{k: cats.count(k) for k in kinds}, "cached": run.from_cache}
    torque = [c for c in df.columns if c.startswith("torque_bound[")]
    columns = ["point", *sweep.keys, *_SHOWN, *torque, *_TAIL]
    rows = []
    for rec in records:
        cells = []
        for c in columns:
            v = rec.get(c)
            cells.append({"text": _text(v), "num": isinstance(v, (int, float)) and not isinstance(v, bool),
                          "code": c in sweep.keys and isinstance(v, str)})
        rows.append({"category": rec["category"], "cells": cells})
    figures = [{"key": k, "svg": plots.against(records, k, sweep.keys, f"sweep{i}")}
               for i, k in enumerate(sweep.keys, 1)]
    lost_at = [{"point": rec["point"], "settings": [(k, _text(rec[k])) for k in sweep.keys]}
               for rec in records if rec["category"] == "lost"]
    return {"name": sweep.name, "description": sweep.description, "base": sweep.base, "file": sweep.file,
            "keys": list(sweep.keys), "options": _options(sweep), "version": __version__, "counts": counts,
            "figures": figures, "headings": columns, "rows": rows, "lost_at": lost_at}


def render_html(data: dict[str, Any]) -> str:
    """sweep.html's text from `page_data`."""
    return _env().get_template("sweep.html.j2").render(**data)


def render_markdown(data: dict[str, Any]) -> str:
    """sweep.md's text from `page_data`: the counts and the table (the figures are in sweep.html)."""
    c = data["counts"]
    lines = [f"# certify sweep: {md_inline(data['name'])}", ""]
    if data["description"]:
        lines += [md_paragraphs(data["description"]), ""]
    lines += [
        f"**{c['points']} points**: {c['certified']} certified, {c['estimated']} estimated, {c['lost']} not "
        f"certified (certification lost), {c['failed']} failed; {c['cached']} from the cache.", "",
        f"Base spec {md_code(data['base'])}, sweep file {md_code(data['file'])}, swept "
        + ", ".join(md_code(k) for k in data["keys"]) + f"; every point ran with {data['options']}; certify "
        f"{data['version']}. The figures are in sweep.html; the table is also in sweep.csv and "
        "sweep.parquet.",
        "",
        row(*[md_inline(h) for h in data["headings"]]),
        row(*["---"] * len(data["headings"])),
    ]
    lines += [row(*[md_inline(cell["text"]) for cell in r["cells"]]) for r in data["rows"]]
    return "\n".join(lines) + "\n"
