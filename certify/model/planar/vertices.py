"""The parameter vertices of a planar arm (MATH.md section 2): a finite set spanning a box that contains the
image of the parameter box in the space where the dynamics are affine.

With exact link lengths the dynamics are linear in ``pi_i = (m, m cx, m cy, I + m |c|^2)`` per link
(`certify.model.planar.regressor`), and G also in gravity g. Every constant is a norm or an extreme
eigenvalue of such a linear (in g and pi separately) matrix, hence convex (lambda_min: concave) in each
parameter group, so its extreme over the parameter box is attained at a vertex of a box containing the image
of the parameter box: the vertices of (m, I) when the centre of mass is exact (the map is affine), of the
interval hull of pi otherwise, times the ends of the payload mass and of g. The payload, a point mass mp at
the tip, adds ``mp (1, l_n, 0, l_n^2)`` to the last link, with l_n's interval.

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
    ``lengths`` the true lengths' intervals (m) and whether they are all exact."""

    pi: ival.Interval
    g: ival.Interval
    pi_k: ival.Interval
    g_k: ival.Interval
    lengths: list[ival.Interval]
    lengths_exact: bool


def _ends(lo: Fraction, hi: Fraction) -> list[Fraction]:
    return [lo] if lo == hi else [lo, hi]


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
    for i in range(n):
        m, cx, cy, I = (rng(idx(s, i)) for s in (L.mass, L.com_x, L.com_y, L.inertia))
        cands = []
        if cx[0] == cx[1] and cy[0] == cy[1]:  # affine in (m, I): enumerate their ends
            ecx, ecy = enclose(cx[0]), enclose(cy[0])
            for mm in _ends(*m):
                for ii in _ends(*I):
                    em = enclose(mm)
                    cands.append([em, em * ecx, em * ecy, enclose(ii) + em * (ival.sqr(ecx) + ival.sqr(ecy))])
        else:  # interval hull of pi over the box, then its corners
            em, ecx, ecy, eI = (ival.Interval(*r) for r in (m, cx, cy, I))
            hull = [em, em * ecx, em * ecy, eI + em * (ival.sqr(ecx) + ival.sqr(ecy))]
            choices = [[h] if h.inf == h.sup else [enclose(h.inf), enclose(h.sup)] for h in hull]
            cands = [list(c) for c in itertools.product(*choices)]
        groups.append(cands)
    payload = _ends(*rng(L.payload))
    grav = _ends(*rng(L.gravity))
    zero = enclose(0.0)
    pis, gs = [], []
    ln = lengths[-1]
    for combo in itertools.product(*groups):
        for mp in payload:
            emp = enclose(mp)
            links = [list(c) for c in combo]
            links[-1] = [links[-1][0] + emp, links[-1][1] + emp * ln, links[-1][2] + zero,
                         links[-1][3] + emp * ival.sqr(ln)]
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
    return ParameterVertices(pi, g, pi_k, enclose(th[L.gravity]), lengths, exact_len)
