"""Small, dependency-free SVG line plots for the self-contained HTML report (no scripts, no external files).

Every string that reaches the SVG is cleaned of control characters and escaped (`_esc`); numbers are
formatted, never interpolated raw.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from html import escape

from .text import clean

__all__ = ["Series", "line_plot", "arm_picture"]

PALETTE = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#17becf", "#7f7f7f"]


@dataclass(frozen=True)
class Series:
    """One line: x and y values (finite ones are drawn), a legend label, dashed for bounds."""

    x: list[float]
    y: list[float]
    label: str
    dashed: bool = False
    color: str | None = None


@dataclass(frozen=True)
class _Axis:
    lo: float
    hi: float
    log: bool = False

    def map(self, v: float, a: float, b: float) -> float:
        if self.log:
            lo, hi, v = math.log10(self.lo), math.log10(self.hi), math.log10(v)
        else:
            lo, hi = self.lo, self.hi
        return a + (v - lo) / (hi - lo) * (b - a) if hi > lo else (a + b) / 2

    def ticks(self) -> list[float]:
        if self.log:
            a, b = math.floor(math.log10(self.lo)), math.ceil(math.log10(self.hi))
            return [10.0**k for k in range(a, b + 1) if self.lo <= 10.0**k <= self.hi] or [self.lo, self.hi]
        span = self.hi - self.lo
        if span <= 0:
            return [self.lo]
        step = 10 ** math.floor(math.log10(span / 4))
        for m in (1, 2, 5, 10):
            if span / (m * step) <= 6:
                step *= m
                break
        start = math.ceil(self.lo / step) * step
        return [start + k * step for k in range(int((self.hi - start) / step) + 1)]


def _esc(s: str) -> str:
    """Text for an SVG element or a quoted attribute."""
    return escape(clean(s), quote=True)


def _fmt(v: float) -> str:
    return f"{v:.3g}"


def _range(vals: list[float], log: bool) -> tuple[float, float]:
    vals = [v for v in vals if math.isfinite(v) and (v > 0 or not log)]
    if not vals:
        return (1.0, 10.0) if log else (0.0, 1.0)
    lo, hi = min(vals), max(vals)
    if hi == lo:
        lo, hi = (lo / 2, hi * 2) if log else (lo - 1, hi + 1)
    return lo, hi


def line_plot(
    series: list[Series],
    *,
    title: str,
    xlabel: str,
    ylabel: str,
    logx: bool = False,
    logy: bool = False,
    width: int = 640,
    height: int = 300,
    hlines: tuple[tuple[float, str], ...] = (),
) -> str:
    """An SVG element (a string) with axes, ticks, a legend, one polyline per series and labelled hlines."""
    xs = [v for s in series for v in s.x]
    ys = [v for s in series for v in s.y] + [v for v, _ in hlines]
    X = _Axis(*_range(xs, logx), logx)
    Y = _Axis(*_range(ys, logy), logy)
    if not logy and Y.lo > 0 and Y.lo < 0.3 * Y.hi:
        Y = _Axis(0.0, Y.hi * 1.05, False)
    L, R, T, B = 64, 16, 28, 44
    px = lambda v: X.map(v, L, width - R)  # noqa: E731
    py = lambda v: Y.map(v, height - B, T)  # noqa: E731
    out = [
        f'<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 {width} {height}" width="{width}" '
        f'height="{height}" role="img" aria-label="{_esc(title)}" class="plot">',
        f'<title>{_esc(title)}</title>',
        f'<rect x="{L}" y="{T}" width="{width - L - R}" height="{height - T - B}" fill="#fff" '
        'stroke="#999"/>',
        f'<text x="{width / 2}" y="16" text-anchor="middle" font-size="13" font-weight="bold">'
        f"{_esc(title)}</text>",
        f'<text x="{width / 2}" y="{height - 8}" text-anchor="middle" font-size="12">{_esc(xlabel)}</text>',
        f'<text x="14" y="{height / 2}" text-anchor="middle" font-size="12" '
        f'transform="rotate(-90 14 {height / 2})">{_esc(ylabel)}</text>',
    ]
    for t in X.ticks():
        x = px(t)
        out.append(f'<line x1="{x:.1f}" y1="{height - B}" x2="{x:.1f}" y2="{height - B + 4}" stroke="#666"/>')
        out.append(f'<text x="{x:.1f}" y="{height - B + 16}" text-anchor="middle" font-size="10">'
                   f"{_fmt(t)}</text>")
    for t in Y.ticks():
        y = py(t)
        out.append(f'<line x1="{L - 4}" y1="{y:.1f}" x2="{L}" y2="{y:.1f}" stroke="#666"/>')
        out.append(f'<text x="{L - 6}" y="{y + 3:.1f}" text-anchor="end" font-size="10">{_fmt(t)}</text>')
    for k, s in enumerate(series):
        color = s.color or PALETTE[k % len(PALETTE)]
        pts = [
            (px(x), py(y))
            for x, y in zip(s.x, s.y, strict=True)
            if math.isfinite(x) and math.isfinite(y) and (x > 0 or not logx) and (y > 0 or not logy)
        ]
        if pts:
            d = " ".join(f"{a:.1f},{b:.1f}" for a, b in pts)
            dash = ' stroke-dasharray="6,4"' if s.dashed else ""
            out.append(f'<polyline fill="none" stroke="{color}" stroke-width="1.6"{dash} points="{d}"/>')
        ly = T + 14 + 14 * k
        dash = ' stroke-dasharray="6,4"' if s.dashed else ""
        out.append(f'<line x1="{width - R - 150}" y1="{ly - 4}" x2="{width - R - 130}" y2="{ly - 4}" '
                   f'stroke="{color}"{dash} stroke-width="2"/>')
        out.append(f'<text x="{width - R - 126}" y="{ly}" font-size="11">{_esc(s.label)}</text>')
    for v, label in hlines:
        if math.isfinite(v) and (v > 0 or not logy):
            y = py(v)
            out.append(f'<line x1="{L}" y1="{y:.1f}" x2="{width - R}" y2="{y:.1f}" stroke="#555" '
                       'stroke-dasharray="2,3"/>')
            out.append(f'<text x="{L + 4}" y="{y - 3:.1f}" font-size="10" fill="#333">{_esc(label)}</text>')
    out.append("</svg>")
    return "\n".join(out)


def arm_picture(points: list[tuple[float, float]], *, title: str, size: int = 300) -> str:
    """A planar arm drawn as links and joints, the base at the origin (y up)."""
    xs = [p[0] for p in points]
    ys = [p[1] for p in points]
    reach = max([abs(v) for v in xs + ys] + [1e-9]) * 1.15
    c = size / 2
    sc = (size / 2 - 16) / reach
    P = [(c + x * sc, c - y * sc) for x, y in points]
    out = [
        f'<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 {size} {size}" width="{size}" height="{size}" '
        f'role="img" aria-label="{_esc(title)}" class="plot">',
        f"<title>{_esc(title)}</title>",
        f'<rect x="0" y="0" width="{size}" height="{size}" fill="#fff" stroke="#999"/>',
        f'<line x1="0" y1="{c}" x2="{size}" y2="{c}" stroke="#ddd"/>'
        f'<line x1="{c}" y1="0" x2="{c}" y2="{size}" stroke="#ddd"/>',
        '<polyline fill="none" stroke="#1f77b4" stroke-width="6" stroke-linecap="round" points="'
        + " ".join(f"{a:.1f},{b:.1f}" for a, b in P) + '"/>',
    ]
    for a, b in P[:-1]:
        out.append(f'<circle cx="{a:.1f}" cy="{b:.1f}" r="5" fill="#fff" stroke="#333" stroke-width="2"/>')
    a, b = P[-1]
    out.append(f'<rect x="{a - 5:.1f}" y="{b - 5:.1f}" width="10" height="10" fill="#d62728"/>')
    out.append(f'<text x="8" y="16" font-size="12">{_esc(title)}</text></svg>')
    return "\n".join(out)
