"""The parameter vertices of a planar arm (MATH.md section 2): a finite set whose convex hull contains the
image of the parameter box in the space where the dynamics are affine.

With exact link lengths the dynamics are linear in ``pi_i = (m, m cx, m cy, I + m |c|^2)`` per link
(`certify.model.planar.regressor`), and G also in gravity g. Every constant is a norm or an extreme
eigenvalue of such a linear (in g and pi separately) matrix, hence convex (lambda_min: concave) in each
parameter group, so its extreme over the parameter box is attained at a vertex of a polytope containing the
image of the parameter box: the vertices of (m, I) when the centre of mass is exact (the map is affine). An
uncertain centre of mass c enters as (m, m c, I + m |c|^2): with s standing for |c|^2, pi is affine in
(c, s) for fixed m, so the polytope of `com_polytope` (containing the paraboloid s = |c|^2 over c's box,
exact at its ends) times the ends of m and I contains every body of the box, and each of its vertices is a
body or within (width / 2)^2 of one in s: never the inertia no body has that an interval hull of pi admits
(MATH.md section 8.2), which made M indefinite and m1's lower bound negative. The payload, a point mass mp
at the tip, adds ``mp (1, l_n, 0, l_n^2)`` to the last link, with l_n's interval; the ends of g multiply.

Which number is which (MATH.md section 1): the vertices enclose the user's exact decimals outward (the true
robot lies anywhere in ``[lo_exact, hi_exact]``); the nominal ``pi_k``, ``g_k`` are built from the doubles
theta_k the controller runs, exactly (a double is its own enclosure).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from fractions import Fraction
from typing import TYPE_CHECKING

import ival
import numpy as np

from ..interval import enclose

if TYPE_CHECKING:
    from .dynamics import PlanarArm

__all__ = ["ParameterVertices", "parameter_vertices"]


@dataclass(frozen=True)
class ParameterVertices:
    """Vertices of a box containing the parameters' image: ``pi (V, n, 4)`` and ``g (V,)`` as intervals
    (each a point up to the outward rounding of a decimal), and the nominal ``pi_k (n, 4)``, ``g_k``;
    ``lengths`` the true lengths' intervals (m) and whether they are all exact; ``length_vertices`` the
    vertices of the lengths the regressor Y sees (`length_vertices`), empty when those are exact; ``first``
    (V', n, 3) and ``g_first`` (V',) the vertices of what Vm and G see, ``(m, m cx, m cy)`` and g: with an
    uncertain centre of mass the ends of m times the corners of c's box (the projection of the polytope,
    whose tangents' vertices lie inside it), with an uncertain l_n the payload at its ends."""

    pi: ival.Interval
    g: ival.Interval
    pi_k: ival.Interval
    g_k: ival.Interval
    lengths: list[ival.Interval]
    lengths_exact: bool
    length_vertices: list[LengthVertex]
    first: ival.Interval
    g_first: ival.Interval


@dataclass(frozen=True)
class LengthVertex:
    """One vertex of the lengths Y sees: ``lengths`` (exact, m) and ``square_shift`` per link, the amount
    by which the vertex's s_a (standing for l_a^2) differs from ``lengths[a]^2`` (0 at an end of a range)."""

    lengths: tuple[Fraction, ...]
    square_shift: tuple[Fraction, ...]


def line_triangle(lo: Fraction, hi: Fraction) -> list[tuple[Fraction, Fraction]]:
    """Vertices ``(x, s)`` of the triangle containing ``{(x, x^2) : lo <= x <= hi}``: the ends, and where the
    tangents at the ends meet, ``((lo + hi) / 2, lo hi)`` (x^2 is convex: above its tangents, below the
    chord)."""
    if lo == hi:
        return [(lo, lo * lo)]
    return [(lo, lo * lo), (hi, hi * hi), ((lo + hi) / 2, lo * hi)]


def length_vertices(lengths: list[tuple[Fraction, Fraction]]) -> list[LengthVertex]:
    """The vertices of the lengths l_1..l_(n-1) that the regressor sees (MATH.md section 8.2).

    M, Vm and G are affine in each l_a and in s_a = l_a^2 jointly (M's only squares are ``m_i l_a^2``; Vm
    and G have none), with every other parameter fixed: so with (l_a, s_a) over `line_triangle` per length,
    every constant's extreme is at a product of the triangles' vertices. Empty when those lengths are
    exact (the regressor then sees the lengths themselves)."""
    seen = lengths[:-1]
    if all(lo == hi for lo, hi in seen):
        return []
    last = lengths[-1][0]  # Y never sees l_n (it enters pi, through the payload)
    out = []
    for combo in itertools.product(*(line_triangle(lo, hi) for lo, hi in seen)):
        ls = tuple(x for x, _ in combo) + (last,)
        shift = tuple(s - x * x for x, s in combo) + (Fraction(0),)
        out.append(LengthVertex(ls, shift))
    return out


def _ends(lo: Fraction, hi: Fraction) -> list[Fraction]:
    return [lo] if lo == hi else [lo, hi]


def com_polytope(cx: tuple[Fraction, Fraction], cy: tuple[Fraction, Fraction]):
    """Vertices ``(cx, cy, s)`` of a polytope containing ``{(c, |c|^2) : c in the box cx x cy}``, exact: the
    polytope is the hull of ``lower + upper``, the vertices of its lower side (the tangents) and of its upper
    side (the chords); a vertex on both sides is in both lists.

    One coordinate uncertain: the triangle of the chord and the tangents at the ends, which meet at
    ``((a + b) / 2, a b)``; two: the corners lifted to the tangent plane at the centre and to the chord plane
    ``chord_x + chord_y`` (exact at the corners). ``|c|^2`` is convex, so it lies above every tangent and
    below the chords."""
    (ax, bx), (ay, by) = cx, cy
    if ay == by:
        ends = [(ax, ay, ax * ax + ay * ay), (bx, ay, bx * bx + ay * ay)]
        return ends + [((ax + bx) / 2, ay, ax * bx + ay * ay)], ends
    if ax == bx:
        ends = [(ax, ay, ax * ax + ay * ay), (ax, by, ax * ax + by * by)]
        return ends + [(ax, (ay + by) / 2, ax * ax + ay * by)], ends
    x0, y0 = (ax + bx) / 2, (ay + by) / 2
    corners = [(x, y) for x in (ax, bx) for y in (ay, by)]
    upper = [(x, y, x * x + y * y) for x, y in corners]
    lower = [(x, y, x0 * x0 + y0 * y0 + 2 * x0 * (x - x0) + 2 * y0 * (y - y0)) for x, y in corners]
    return lower, upper


def com_vertices(m, cx, cy, I) -> list[list[ival.Interval]]:
    """The vertices of a link's pi = (m, m cx, m cy, I + m |c|^2) with an uncertain centre of mass: for each
    end of m, the polytope of `com_polytope` with J = I + m s, its lower side at the smallest I and its upper
    side at the largest (the sum of the polytope and I's segment along s); exact, then enclosed."""
    lower, upper = com_polytope(cx, cy)
    out = []
    for mm in _ends(*m):
        pts = [(x, y, I[0] + mm * s) for x, y, s in lower]
        pts += [(x, y, I[1] + mm * s) for x, y, s in upper]
        out += [[enclose(mm), enclose(mm * x), enclose(mm * y), enclose(j)] for x, y, j in dict.fromkeys(pts)]
    return out


def parameter_vertices(arm: PlanarArm) -> ParameterVertices:
    """The vertex set of the module docstring, built from the exact decimal ends of the spec."""
    b, L, n = arm.box, arm.layout, arm.n
    lo, hi = b.lo_exact, b.hi_exact

    def rng(k: int) -> tuple[Fraction, Fraction]:
        return lo[k], hi[k]

    idx = lambda sl, i: np.arange(b.size)[sl][i]  # noqa: E731
    lengths = [ival.Interval(rng(idx(L.length, i))[0], rng(idx(L.length, i))[1]) for i in range(n)]
    exact_len = all(lo[idx(L.length, i)] == hi[idx(L.length, i)] for i in range(n))
    groups: list[list[list[ival.Interval]]] = []  # per link: list of candidate (m, hx, hy, J)
    firsts: list[list[list[ival.Interval]]] = []  # per link: list of candidate (m, hx, hy)
    for i in range(n):
        m, cx, cy, I = (rng(idx(s, i)) for s in (L.mass, L.com_x, L.com_y, L.inertia))
        cands = []
        if cx[0] == cx[1] and cy[0] == cy[1]:  # affine in (m, I): enumerate their ends
            ecx, ecy = enclose(cx[0]), enclose(cy[0])
            for mm in _ends(*m):
                for ii in _ends(*I):
                    em = enclose(mm)
                    cands.append([em, em * ecx, em * ecy, enclose(ii) + em * (ival.sqr(ecx) + ival.sqr(ecy))])
        else:  # (c, |c|^2) over a polytope containing the paraboloid over the com box, times (m, I)
            cands = com_vertices(m, cx, cy, I)
        groups.append(cands)
        if cx[0] == cx[1] and cy[0] == cy[1]:  # (m, m cx, m cy) at the ends of m, as in cands
            ecx, ecy = enclose(cx[0]), enclose(cy[0])
            firsts.append([[em, em * ecx, em * ecy] for em in map(enclose, _ends(*m))])
        else:
            corners = dict.fromkeys((mm, mm * x, mm * y) for mm in _ends(*m) for x in _ends(*cx)
                                    for y in _ends(*cy))
            firsts.append([[enclose(v) for v in t] for t in corners])
    grav = _ends(*rng(L.gravity))
    zero = enclose(0.0)
    pis, gs = [], []
    ln = lengths[-1]
    ln_range = rng(idx(L.length, n - 1))
    if ln_range[0] == ln_range[1]:  # mp (1, l_n, 0, l_n^2) at the ends of mp
        payload = [(emp, emp * ln, emp * ival.sqr(ln)) for emp in map(enclose, _ends(*rng(L.payload)))]
    else:  # affine in mp and in (l_n, s = l_n^2): the ends of mp times the triangle of (l_n, s)
        exact = dict.fromkeys((mp, mp * x, mp * sq) for mp in _ends(*rng(L.payload)) for x, sq in
                              line_triangle(*ln_range))
        payload = [tuple(enclose(v) for v in t) for t in exact]
    if ln_range[0] == ln_range[1]:
        payload_first = [(emp, ehp) for emp, ehp, _ in payload]
    else:
        ends = dict.fromkeys((mp, mp * x) for mp in _ends(*rng(L.payload)) for x in ln_range)
        payload_first = [tuple(enclose(v) for v in t) for t in ends]
    fs, fgs = [], []
    for combo in itertools.product(*firsts):
        for emp, ehp in payload_first:
            links = [list(c) for c in combo]
            links[-1] = [links[-1][0] + emp, links[-1][1] + ehp, links[-1][2] + zero]
            for g in grav:
                fs.append(links)
                fgs.append(enclose(g))
    first = ival.Interval(
        np.array([[[float(x.inf) for x in link] for link in v] for v in fs]).reshape(len(fs), n, 3),
        np.array([[[float(x.sup) for x in link] for link in v] for v in fs]).reshape(len(fs), n, 3),
    )
    g_first = ival.Interval(np.array([x.inf for x in fgs], float), np.array([x.sup for x in fgs], float))
    for combo in itertools.product(*groups):
        for emp, ehp, ejp in payload:
            links = [list(c) for c in combo]
            links[-1] = [links[-1][0] + emp, links[-1][1] + ehp, links[-1][2] + zero, links[-1][3] + ejp]
            for g in grav:
                pis.append(links)
                gs.append(enclose(g))
    V = len(pis)
    pi = ival.Interval(
        np.array([[[float(x.inf) for x in link] for link in v] for v in pis]).reshape(V, n, 4),
        np.array([[[float(x.sup) for x in link] for link in v] for v in pis]).reshape(V, n, 4),
    )
    g = ival.Interval(np.array([x.inf for x in gs], float), np.array([x.sup for x in gs], float))
    # the controller's nominal: the doubles it runs, exactly
    th = arm.theta_k
    pk = []
    for i in range(n):
        em, ecx, ecy, eI = (enclose(th[idx(s, i)]) for s in (L.mass, L.com_x, L.com_y, L.inertia))
        pk.append([em, em * ecx, em * ecy, eI + em * (ival.sqr(ecx) + ival.sqr(ecy))])
    emp, lk = enclose(th[L.payload]), enclose(b.nominal[idx(L.length, n - 1)])
    pk[-1] = [pk[-1][0] + emp, pk[-1][1] + emp * lk, pk[-1][2], pk[-1][3] + emp * ival.sqr(lk)]
    pi_k = ival.Interval(np.array([[float(x.inf) for x in r] for r in pk]),
                         np.array([[float(x.sup) for x in r] for r in pk]))
    seen = [rng(idx(L.length, i)) for i in range(n)]
    return ParameterVertices(pi, g, pi_k, enclose(th[L.gravity]), lengths, exact_len, length_vertices(seen),
                             first, g_first)
