"""report.html's figures, drawn with matplotlib from the certificate's data alone, as inline SVG.

The Lemma's quadratic and the alpha search come from the "theorem1", "synthesis", "controller" and
"requirements" sections; the arm and the simulation plots from the "plots" section, which the certificate
step fills from the model and the campaign (what a plot needs, downsampled: certify/certificate.py). A
certificate without "plots" (or without its newer series, "joints" and "torque") gives a report without
those figures.

Every figure is an ``<svg>`` element with its text kept as text (``svg.fonttype: none``), its ids prefixed
by the figure's name (several figures share one HTML document) and its style scoped to it, its hashes salted
with a constant: the same certificate gives the same report, byte for byte. No text the user wrote is drawn
(run labels and joint numbers are the tool's), and no label goes through mathtext (``$`` would start it):
the symbols are plain Unicode, defined in the caption under each figure. Legends sit outside the axes, to
the right, so they never cover a curve; a logarithmic axis spans at most `LOG_DECADES` decades below the
highest value or mark drawn (the integrator's noise floor, 1e-24 and below, is not worth a decade each).
"""

from __future__ import annotations

import functools
import io
import math
import re
from collections.abc import Callable, Iterable, Sequence
from typing import Any

import matplotlib
import numpy as np
from markupsafe import Markup, escape
from matplotlib.figure import Figure

from ..synthesis.search import NO_ROOM, ROOM

__all__ = ["LOG_DECADES", "alpha_search", "arm", "lemma_quadratic", "simulation"]

LOG_DECADES = 6  # a log axis shows this many decades below its highest value or mark, no more
WIDTH = 7.2  # in: a figure's width (the report's column is about 900 px)
BLUE, RED, GREY, ORANGE, GREEN = "#1f77b4", "#d62728", "#666666", "#ff7f0e", "#2ca02c"
RC = {
    "svg.fonttype": "none",  # text stays text: searchable, selectable, small
    "svg.hashsalt": "certify",  # the clip-path ids are hashes: a constant salt keeps the report reproducible
    "font.size": 8.5,
    "font.family": "DejaVu Sans",  # shipped with matplotlib: the same layout on every machine
    "axes.grid": True,
    "grid.alpha": 0.35,
    "grid.linewidth": 0.5,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "axes.titlesize": 9.5,
    "axes.titleweight": "bold",
    "legend.fontsize": 8,
    "legend.frameon": False,
    "lines.linewidth": 1.3,
    "path.simplify": True,
    "axes.formatter.limits": (-3, 4),
}
_NO_METADATA = {"Date": None, "Creator": None, "Format": None, "Type": None}


def _styled(draw):
    """``draw`` with the report's style in force: matplotlib reads its rcParams as each artist is made."""

    @functools.wraps(draw)
    def styled(*args, **kwargs):
        with matplotlib.rc_context(RC):
            return draw(*args, **kwargs)

    return styled


def _svg(fig: Figure, name: str, alt: str) -> Markup:
    """The figure as an inline ``<svg>`` element: no XML prologue, ids prefixed by ``name``, the style
    scoped to this figure, an accessible name."""
    buf = io.StringIO()
    fig.savefig(buf, format="svg", bbox_inches="tight", pad_inches=0.05, metadata=_NO_METADATA)
    text = buf.getvalue()
    text = text[text.index("<svg"):]
    ids = set(re.findall(r'\bid="([^"]+)"', text))
    text = re.sub(r'\bid="([^"]+)"', lambda m: f'id="{name}-{m.group(1)}"', text)
    text = re.sub(r"#([A-Za-z_][\w.:-]*)\b",
                  lambda m: f"#{name}-{m.group(1)}" if m.group(1) in ids else m.group(0), text)
    text = text.replace("<style type=\"text/css\">*{", f"<style type=\"text/css\">#{name}-root *{{", 1)
    text = text.replace("<svg ", f'<svg id="{name}-root" class="plot" role="img" aria-label="{escape(alt)}" ',
                        1)
    return Markup(text.strip())


def _figure(rows: int = 1, cols: int = 1, height: float = 2.6):
    """A figure of rows x cols axes sharing their time (or alpha) axis, the report's width."""
    fig = Figure(figsize=(WIDTH, height * rows), layout="constrained")
    return fig, fig.subplots(rows, cols, sharex=True, squeeze=False)


def _caption(text: str) -> Markup:
    return Markup('<p class="caption">') + escape(text) + Markup("</p>")


def _finite(xs: Iterable) -> np.ndarray:
    """A stored series as floats; null (a value that was not finite) becomes NaN, which is not drawn."""
    return np.array([math.nan if x is None else x for x in xs], float)


def _log_range(ax, values: Iterable[np.ndarray], marks: Sequence[float] = ()) -> None:
    """A log axis from the smallest positive value drawn, but no lower than `LOG_DECADES` decades below the
    highest value or mark, to a little above the highest."""
    pos = np.concatenate([np.asarray(v, float).ravel() for v in values] + [np.asarray(marks, float)])
    pos = pos[np.isfinite(pos) & (pos > 0)]
    if not len(pos):
        return
    top = float(pos.max())
    ax.set_yscale("log")
    ax.set_ylim(max(float(pos.min()), top * 10.0**-LOG_DECADES) / 1.5, top * 1.8)


def _legend(ax) -> None:
    if ax.get_legend_handles_labels()[0]:
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)


def _times(sim: dict, series: dict, samples: int) -> np.ndarray:
    """The sample times of a stored series: its own "t", or the first ``samples`` of the shared one."""
    return _finite(series["t"] if "t" in series else sim["t"][:samples])


@_styled
def lemma_quadratic(t1: dict) -> Markup | None:
    """xi2 r^2 - xi1 r + xi0 (V*dot <= ||y|| times it), its roots and where it is negative; None when it has
    no real roots."""
    xi0, xi1, xi2, r1, r2 = (t1[k] for k in ("xi0", "xi1", "xi2", "r1", "r2"))
    if r1 is None:
        return None
    top = (r2 if r2 is not None else 4 * r1) * 1.15
    r = np.linspace(0, top, 600)
    p = xi2 * r**2 - xi1 * r + xi0
    fig, axes = _figure(height=2.8)
    ax = axes[0, 0]
    ax.plot(r, p, color=BLUE, label="ξ2 r² − ξ1 r + ξ0")
    ax.axhline(0, color=GREY, lw=0.8)
    ax.fill_between(r, p, 0, where=p < 0, color=GREEN, alpha=0.2, label="V* decreases")
    ax.axvline(r1, color=RED, ls="--", lw=1, label=f"r1 = {r1:.4g}")
    if r2 is not None:
        ax.axvline(r2, color=RED, ls=":", lw=1, label=f"r2 = {r2:.4g}")
    ax.set(title="Lemma (16b): dV*/dt ≤ ‖y‖ (ξ0 − ξ1 ‖y‖ + ξ2 ‖y‖²)", xlabel="r = ‖y‖",
           ylabel="ξ2 r² − ξ1 r + ξ0", xlim=(0, top))
    _legend(ax)
    roots = f"r2 = {r2:.4g}" if r2 is not None else "no r2 (ξ2 = 0: V* decreases for every ‖y‖ > r1)"
    return _svg(fig, "lemma", "the Lemma's quadratic and its roots") + _caption(
        f"r = ‖y‖, y = (S, E) the tracking state (S = Ė + αE, E = q_d − q); ξ0, ξ1, ξ2 from the Lemma's "
        f"constants and the gains (section above). Between the roots r1 = {r1:.4g} and {roots} the quadratic "
        "is negative, so V* decreases there: the ultimate bound comes from r1, the region of attraction "
        "from r2.")


@_styled
def alpha_search(search: list[dict], chosen: float | None = None,
                 required_E: float | None = None) -> Markup | None:
    """The verified margin xi1 and the certified ultimate bound on ||E|| against alpha, the chosen alpha and
    the required tracking error marked; None below two points."""
    pts = sorted((p for p in search if p["xi1"] is not None), key=lambda p: p["alpha"])
    if len(pts) < 2:
        return None
    a = np.array([p["alpha"] for p in pts])
    xi = np.array([p["xi1"] for p in pts])
    ue = _finite(p["ultimate_bound_E"] for p in pts)
    fig, axes = _figure(2, 1, height=2.3)
    top, bottom = axes[0, 0], axes[1, 0]
    top.plot(a, xi, "o-", ms=3, color=BLUE, label="ξ1 (verified)")
    top.axhline(0, color=GREY, lw=0.8)
    top.set(title="Synthesis: the verified margin ξ1 against α", ylabel="ξ1")
    best = float(xi.max())
    if best > 0 and xi.min() < -0.5 * best:  # the margins that certify, not the far-off negative ones
        top.set_ylim(-0.5 * best, 1.15 * best)
    ok = np.isfinite(ue) & (ue > 0)
    status = [str(p.get("status", "ok")) for p in pts]
    best_kind = np.array([s_ == "ok" for s_ in status])
    no_room = np.array([s_.startswith(NO_ROOM) for s_ in status])
    fails = ~best_kind & ~no_room
    if (ok & best_kind).any():
        bottom.plot(a[ok & best_kind], ue[ok & best_kind], "o-", ms=3, color=RED,
                    label="ultimate bound on ‖E‖")
    if (ok & no_room).any():
        bottom.plot(a[ok & no_room], ue[ok & no_room], "o", ms=3.5, mfc="none", color=RED,
                    label="certifies, no room around initial_error")
    if (ok & fails).any():
        bottom.plot(a[ok & fails], ue[ok & fails], "o", ms=3.5, mfc="none", color=GREY,
                    label="does not certify")
    if required_E is not None:
        bottom.axhline(required_E, color=GREEN, ls="--", lw=1.2, label=f"required ‖E‖ ≤ {required_E:.4g}")
    _log_range(bottom, [ue[ok]], [required_E] if required_E is not None else [])
    bottom.set(title="Synthesis: the certified ultimate bound on ‖E‖ against α", xlabel="α", ylabel="rad")
    for ax in (top, bottom):
        ax.set_xscale("log")
        if chosen is not None:
            ax.axvline(chosen, color=ORANGE, ls=":", lw=1.4, label=f"chosen α = {chosen:.6g}")
        _legend(ax)
    return _svg(fig, "alpha", "the synthesis: margin and ultimate bound against alpha") + _caption(
        f"Each point is one value of α ({len(pts)} with a margin), its gains K̄p, K̄v the best the LMI "
        "synthesis found for it, re-checked in outward-rounded arithmetic; ξ1 > 0 is Theorem 1's condition, "
        "the ultimate bound on ‖E‖ (E = q_d − q) its result. Hollow red points certify but leave no room "
        "around the initial error (the synthesis prefers designs whose invariant level is at most "
        f"{ROOM:g} of the largest certified one); hollow grey points do not certify (Theorem 1 fails, the "
        "initial error is not covered, or a torque limit is not met). Points where the solver found no "
        "design are not drawn, and margins far below zero are below the margin plot's edge.")


@_styled
def simulation(sim: dict, ultimate_bound_E: float | None, bound: Sequence[float] | None = None,
               limits: Sequence[float] | None = None) -> list[Markup]:
    """The campaign's figures: ||E(t)|| of the runs from y(0) = 0 against the certified ultimate bound;
    ||y(t)|| and V*(t) of the run that came closest to its envelope, against the envelope and the invariant
    level; that run's q(t) against q_d(t); the torques of the run closest to its torque bound against the
    certified bound (``bound``: certificate.json's "simulation" torque_bound, when torque limits were given)
    and the spec's ``limits``."""
    figs: list[Markup] = []
    rest = sim["from_rest"]
    if rest:
        fig, axes = _figure(height=2.7)
        ax = axes[0, 0]
        colors = [BLUE, ORANGE, GREEN, "#9467bd", "#8c564b", "#e377c2"]
        for i, r in enumerate(rest):
            E = _finite(r["E"])
            ax.plot(_times(sim, r, len(E)), E, color=colors[i % len(colors)], label=r["run"])
        if ultimate_bound_E is not None:
            ax.axhline(ultimate_bound_E, color=RED, ls="--", lw=1.2, label="certified ultimate bound")
        ax.set(title="‖E(t)‖ of the runs from y(0) = 0", xlabel="t (s)", ylabel="‖E‖ (rad)")
        ax.set_ylim(bottom=0)
        _legend(ax)
        figs.append(_svg(fig, "sim-E", "tracking error of the runs from rest") + _caption(
            "E = q_d − q, the tracking error, of the runs that start on the trajectory (y(0) = 0) and "
            "strayed furthest; Theorem 1 says ‖E(t)‖ ends below the dashed line and stays there."))
    w = sim["worst"]
    y = _finite(w["y"])
    t = _times(sim, w, len(y))
    V = _finite(w["V"])
    fig, axes = _figure(2, 1, height=2.3)
    ax = axes[0, 0]
    ax.plot(t, y, color=BLUE, label=f"‖y(t)‖ ({w['run']})")
    ax.axhline(w["envelope_y"], color=RED, ls="--", lw=1.2, label="certified envelope")
    _log_range(ax, [y], [w["envelope_y"]])
    ax.set(title="‖y(t)‖ of the run closest to its envelope", ylabel="‖y‖")
    _legend(ax)
    ax = axes[1, 0]
    ax.plot(t, V, color=BLUE, label=f"V*(t) ({w['run']})")
    ax.axhline(w["level"], color=RED, ls="--", lw=1.2, label="invariant level")
    _log_range(ax, [V], [w["level"]])
    ax.set(title="V*(t) against its invariant level", xlabel="t (s)", ylabel="V*")
    _legend(ax)
    figs.append(_svg(fig, "sim-y", "the worst run against its envelope") + _caption(
        f"The run that came closest to its certified envelope ({w['run']}). y = (S, E) with S = Ė + αE; "
        "V* is the Lyapunov function of the Lemma (16a), λL ‖y‖² ≤ V* ≤ λU ‖y‖²: it never rises above the "
        "level it starts in (the invariant level), so ‖y(t)‖ stays below the envelope. V* = 0 and values "
        f"more than {LOG_DECADES} decades below the top are at the bottom edge."))
    if sim.get("joints"):
        figs.append(_joints(sim["joints"]))
    if sim.get("torque"):
        figs.append(_torques(sim["torque"], bound, limits))
    return figs


def _per_joint(n: int, draw: Callable[[Any, int], None], ylabel: str, title: str):
    """A grid of one small plot per joint (two columns beyond two joints), ``draw(ax, i)`` filling joint i's,
    the time axis labelled under each column's last plot, one legend below the grid (joint 1's entries)."""
    cols = 1 if n <= 2 else 2
    rows = math.ceil(n / cols)
    fig, axes = _figure(rows, cols, height=1.7)
    for i, ax in enumerate(axes.flat):
        if i >= n:
            ax.set_visible(False)
            continue
        draw(ax, i)
        ax.set_title(f"joint {i + 1}", fontsize=8.5)
        ax.set_ylabel(ylabel)
        if i + cols >= n:  # no plot below it: its time axis is labelled (sharex hides inner ones)
            ax.tick_params(labelbottom=True)
            ax.set_xlabel("t (s)")
    fig.legend(*axes.flat[0].get_legend_handles_labels(), loc="outside lower center", ncols=3)
    fig.suptitle(title, fontsize=9.5, fontweight="bold")
    return fig


def _joints(w: dict) -> Markup:
    t = _finite(w["t"])

    def draw(ax, i: int) -> None:
        ax.plot(t, _finite(w["q_d"][i]), color="#bbbbbb", lw=3.5, label="q_d (desired)")
        ax.plot(t, _finite(w["q"][i]), color=BLUE, lw=1.1, label="q (simulated)")

    fig = _per_joint(len(w["q"]), draw, "rad",
                     f"q(t) against q_d(t), the run closest to its envelope ({w['run']})")
    return _svg(fig, "sim-q", "joint positions against the desired trajectory") + _caption(
        "q, the joint positions of the simulated plant (an independent model of the true robot with "
        "parameters the spec allows); q_d, the desired trajectory. Their difference is E.")


def _torques(tr: dict, bound: Sequence[float] | None, limits: Sequence[float] | None) -> Markup:
    t = _finite(tr["t"])

    def draw(ax, i: int) -> None:
        ax.plot(t, _finite(tr["T"][i]), color=BLUE, label="T_i(t)")
        for level, color, ls, label in ((bound, ORANGE, "--", "certified bound"),
                                        (limits, RED, "-", "limit (spec)")):
            if level is not None and level[i] is not None:
                ax.axhline(level[i], color=color, ls=ls, lw=1.1, label=label)
                ax.axhline(-level[i], color=color, ls=ls, lw=1.1)

    whose = "its certified bound" if bound is not None else "the campaign's largest torque"
    fig = _per_joint(len(tr["T"]), draw, "N m", f"Torques T(t) of the run closest to {whose} ({tr['run']})")
    note = "no torque limits were given, so none is certified" if bound is None else (
        "the certified bound is what the torque bound of Theorem 1 proves |T_i(t)| never exceeds; the limit "
        "is the spec's")
    return _svg(fig, "sim-T", "torques against their limits") + _caption(
        f"T_i, the torque controller (14) commands at joint i (N m) in the run whose peak torque came "
        f"closest to {whose}; {note}.")


@_styled
def arm(picture: dict) -> Markup:
    """The arm at the pose the certificate names: a planar arm (every point at z = 0) seen along the base's z
    axis, a spatial one from the side, along the base's y axis (x across, z up)."""
    xyz = np.array(picture["joint_positions"], float)
    planar = bool(np.all(xyz[:, 2] == 0))
    pts = xyz[:, :2] if planar else xyz[:, [0, 2]]
    q = ", ".join(f"{v:.3g}" for v in picture["q"])
    fig = Figure(figsize=(3.6, 3.0), layout="constrained")
    ax = fig.add_subplot()
    ax.plot(pts[:, 0], pts[:, 1], "-", color=GREY, lw=3, solid_capstyle="round")
    ax.plot(pts[:-1, 0], pts[:-1, 1], "o", color=BLUE, ms=6, label="joints")
    ax.plot(pts[-1:, 0], pts[-1:, 1], "s", color=RED, ms=6, label="tip")
    ax.plot([pts[0, 0]], [pts[0, 1]], "^", color="black", ms=9, label="base")
    span = float(np.ptp(pts, axis=0).max()) or 1.0
    mid = (pts.min(axis=0) + pts.max(axis=0)) / 2
    ax.set_xlim(mid[0] - 0.6 * span, mid[0] + 0.6 * span)
    ax.set_ylim(mid[1] - 0.6 * span, mid[1] + 0.6 * span)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)" if planar else "z (m)")
    ax.set_title("the arm at q_d(0)" + ("" if planar else ", from the side"))
    ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0)
    view = "seen along the base's z axis" if planar else "seen along the base's y axis (x across, z up)"
    return _svg(fig, "arm", "the arm at its first desired pose") + _caption(
        f"The arm at the nominal parameters and q_d(0) = [{q}] rad, {view}: the model's forward kinematics.")
