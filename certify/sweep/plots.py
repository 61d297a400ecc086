"""sweep.html's figures: for each swept key, the margin xi1, the ultimate bound on ||E|| and the region of
attraction against the key's value, as inline SVG drawn by matplotlib in the reports' style
(certify/report/plots.py: text kept as text, ids prefixed, hashes salted, so the same table gives the same
page byte for byte).

Points are drawn by category (`certify.sweep.table.category`): certified (filled circles), estimated (open
circles: --fast, sampled constants), lost (red crosses, and a red dashed line across the three panels:
certification lost there; the numbers drawn, where Theorem 1 gives some, certify nothing), failed (a grey
dotted line: the point did not run). With several keys, the points that share the other keys' values are
joined by a line (up to `MAX_LINES` such lines; beyond, points only). The only text drawn is the tool's and
the key paths, which certify/sweep/spec.py holds to letters, digits, ``_``, ``.`` and ``[n]`` (no ``$``, so
no mathtext); a key whose values are not numbers (a robot file) is drawn at positions 1, 2, ... named in
the table, never by its text.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import matplotlib
import numpy as np
from markupsafe import Markup
from matplotlib.figure import Figure

from ..report.plots import BLUE, GREY, ORANGE, RC, RED, WIDTH, _svg

__all__ = ["MAX_LINES", "against"]

MAX_LINES = 8
_PANELS = (("xi1", "margin ξ1 (Theorem 1 needs > 0)"),
           ("ultimate_bound_E", "ultimate bound on ‖E‖ (rad)"),
           ("region_of_attraction_y", "region of attraction: ‖y(0)‖ below"))
_STYLE = {
    "certified": dict(marker="o", color=BLUE, linestyle="none", markersize=5, label="certified"),
    "estimated": dict(marker="o", markerfacecolor="none", color=ORANGE, linestyle="none", markersize=5,
                      label="estimated (--fast)"),
    "lost": dict(marker="x", color=RED, linestyle="none", markersize=7, markeredgewidth=1.6,
                 label="certification lost"),
}


def _positions(values: Sequence[Any]) -> tuple[np.ndarray, bool]:
    """x of each point: the value itself for numbers, else 1, 2, ... in order of first appearance."""
    if all(v is None or isinstance(v, (int, float)) for v in values):
        return np.array([math.nan if v is None else float(v) for v in values], float), True
    order: dict[Any, int] = {}
    for v in values:
        order.setdefault(v, len(order) + 1)
    return np.array([order[v] for v in values], float), False


def _groups(rows: list[dict], key: str, keys: Sequence[str]) -> list[list[int]]:
    """The rows sharing every other key's value, each group in order of x."""
    others = [k for k in keys if k != key]
    found: dict[tuple, list[int]] = {}
    for i, r in enumerate(rows):
        found.setdefault(tuple(str(r[k]) for k in others), []).append(i)
    return list(found.values())


def against(rows: list[dict], key: str, keys: Sequence[str], name: str) -> Markup:
    """The three panels for ``key``: ``rows`` are the table's rows (dicts with the table's columns and
    "category"); ``name`` prefixes the figure's ids."""
    with matplotlib.rc_context(RC):
        return _draw(rows, key, keys, name)


def _draw(rows: list[dict], key: str, keys: Sequence[str], name: str) -> Markup:
    x, numeric = _positions([r[key] for r in rows])
    fig = Figure(figsize=(WIDTH, 6.3), layout="constrained")
    axes = fig.subplots(3, 1, sharex=True)
    groups = _groups(rows, key, keys)
    cats = [r["category"] for r in rows]
    for ax, (column, title) in zip(axes, _PANELS, strict=True):
        y = np.array([r[column] if isinstance(r[column], (int, float)) and r[column] is not None
                      else math.nan for r in rows], float)
        y[~np.isfinite(y)] = math.nan
        if len(groups) <= MAX_LINES:
            for g in groups:
                ok = [i for i in g if cats[i] != "failed" and np.isfinite(y[i]) and np.isfinite(x[i])]
                ok.sort(key=lambda i: x[i])
                if len(ok) > 1:
                    ax.plot(x[ok], y[ok], color=GREY, linewidth=0.8, alpha=0.7, zorder=1)
        for cat, style in _STYLE.items():
            sel = [i for i, c in enumerate(cats) if c == cat and np.isfinite(y[i])]
            if sel:
                ax.plot(x[sel], y[sel], zorder=3, **style)
        for i, c in enumerate(cats):
            if np.isfinite(x[i]) and c in ("lost", "failed"):
                ax.axvline(x[i], color=RED if c == "lost" else GREY, linestyle="--" if c == "lost" else ":",
                           linewidth=1.0, zorder=0)
        if column == "xi1":
            ax.axhline(0.0, color="black", linewidth=0.7, zorder=0)
        if column == "region_of_attraction_y":  # Theorem 1 holds with no finite radius: drawn at the top
            top = [i for i, r in enumerate(rows) if r.get("holds") is True and not np.isfinite(y[i])
                   and np.isfinite(x[i])]
            if top:
                ax.plot(x[top], [0.97] * len(top), marker="^", color=GREY, linestyle="none",
                        transform=ax.get_xaxis_transform(), label="no finite radius (every y(0))", zorder=3)
        pos = y[np.isfinite(y) & (y > 0)]
        if column != "xi1" and len(pos) > 1 and pos.max() / pos.min() > 30:
            ax.set_yscale("log")
        ax.set_title(title, loc="left")
    if any(c == "failed" for c in cats):
        axes[1].plot([], [], color=GREY, linestyle=":", linewidth=1.0, label="point failed (table)")
    handles, labels = [], []
    for ax in axes:
        h, lab = ax.get_legend_handles_labels()
        for hh, ll in zip(h, lab, strict=True):
            if ll not in labels:
                handles.append(hh)
                labels.append(ll)
    if handles:
        axes[0].legend(handles, labels, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    axes[-1].set_xlabel(key if numeric else f"{key} (value number, see the table)")
    if not numeric:
        axes[-1].set_xticks(sorted(set(x[np.isfinite(x)].tolist())))
    alt = f"xi1, the ultimate bound on ||E|| and the region of attraction against {key}"
    return _svg(fig, name, alt)
