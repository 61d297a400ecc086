"""The planar arm's dynamics in regressor form, generic in the number type (floats, `ival` intervals, arb).

For exact link lengths the dynamics are linear in the per-link inertial parameters
``pi_i = (m_i, h_ix, h_iy, J_i)``: mass, first moment ``h = m c`` in the link frame, and inertia about the
joint ``J = I + m |c|^2`` (a payload point mass ``mp`` at the tip adds ``mp (1, l_n, 0, l_n^2)`` to the last
link). With ``C_ab = cos(phi_a - phi_b)``, ``S_ab = sin(phi_a - phi_b)`` of the relative angles
``phi_a - phi_b = q_{b+1} + ... + q_a`` (so M and Vm never see the first joint) and ``d_ik = o_i - o_k``:

    M_kl = sum_{i >= max(k,l)} m_i sum_{a=k}^{i-1} sum_{b=l}^{i-1} l_a l_b C_ab
                             + sum_{a=k}^{i-1} l_a (h_ix C_ai + h_iy S_ai)
                             + sum_{b=l}^{i-1} l_b (h_ix C_bi + h_iy S_bi)
                             + J_i
    G_k  = g sum_{i >= k} m_i sum_{a=k}^{i-1} l_a cos(phi_a) + h_ix cos(phi_i) - h_iy sin(phi_i)

(absolute angles in G: gravity sees the first joint). Derivatives follow from
``d C_ab / d q_j = -S_ab s_j(a, b)``, ``d S_ab / d q_j = C_ab s_j(a, b)`` with ``s_j(a, b) = +1`` if
``b < j <= a``, ``-1`` if ``a < j <= b``, else 0. Writing the sums over angle differences (never base-frame
coordinates) keeps interval evaluations tight: ``|d|^2`` is never formed as ``x^2 + y^2``.

Every function returns *coefficients*: ``Y[i][p]`` is the n x n (or n) array multiplying ``pi_i[p]``
(p = 0..3 for m, hx, hy, J), as nested lists of the backend's numbers, so the same code serves the float
oracle test, the interval branch and bound, and the arb reference.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

__all__ = [
    "Backend", "angle_tables", "absolute_tables", "M_coefficients", "dM_coefficients", "G_coefficients",
    "dG_coefficients",
]

Num = Any


@dataclass(frozen=True)
class Backend:
    """Number operations the regressor needs beyond + - *: cos, sin and constants."""

    cos: Callable[[Num], Num]
    sin: Callable[[Num], Num]
    const: Callable[[float], Num]


def _sign(j: int, a: int, b: int) -> int:
    if b < j <= a:
        return 1
    if a < j <= b:
        return -1
    return 0


def angle_tables(q: list[Num], be: Backend) -> tuple[list[list[Num]], list[list[Num]]]:
    """``C[a][b] = cos(phi_a - phi_b)``, ``S[a][b] = sin(phi_a - phi_b)`` from the joint angles q[0..n-1]."""
    n = len(q)
    one, zero = be.const(1.0), be.const(0.0)
    C = [[one] * n for _ in range(n)]
    S = [[zero] * n for _ in range(n)]
    for a in range(n):
        for b in range(a):
            ang = q[b + 1]
            for c in range(b + 2, a + 1):
                ang = ang + q[c]
            C[a][b] = C[b][a] = be.cos(ang)
            s = be.sin(ang)
            S[a][b] = s
            S[b][a] = zero - s
    return C, S


def absolute_tables(q: list[Num], be: Backend) -> tuple[list[Num], list[Num]]:
    """``cos(phi_a)``, ``sin(phi_a)`` with ``phi_a = q_0 + ... + q_a``."""
    cs, ss = [], []
    ang = None
    for a in range(len(q)):
        ang = q[a] if ang is None else ang + q[a]
        cs.append(be.cos(ang))
        ss.append(be.sin(ang))
    return cs, ss


def M_coefficients(C, S, lengths: list[Num], be: Backend) -> list[list[list[list[Num]]]]:
    """``Y[i][p][k][l]``: the coefficient of ``pi_i[p]`` in ``M_kl`` (zero when ``max(k, l) > i``)."""
    n = len(lengths)
    zero, one = be.const(0.0), be.const(1.0)
    Y = []
    for i in range(n):
        Ym = [[zero] * n for _ in range(n)]
        Yx = [[zero] * n for _ in range(n)]
        Yy = [[zero] * n for _ in range(n)]
        YJ = [[zero] * n for _ in range(n)]
        # t_k = sum_{a=k}^{i-1} l_a C_ai, u_k = sum_{a=k}^{i-1} l_a S_ai
        t = [zero] * (i + 1)
        u = [zero] * (i + 1)
        for k in range(i - 1, -1, -1):
            t[k] = t[k + 1] + lengths[k] * C[k][i]
            u[k] = u[k + 1] + lengths[k] * S[k][i]
        for k in range(i + 1):
            for l in range(k, i + 1):
                acc = zero
                for a in range(k, i):
                    for b in range(l, i):
                        acc = acc + lengths[a] * lengths[b] * C[a][b]
                Ym[k][l] = Ym[l][k] = acc
                Yx[k][l] = Yx[l][k] = t[k] + t[l]
                Yy[k][l] = Yy[l][k] = u[k] + u[l]
                YJ[k][l] = YJ[l][k] = one
        Y.append([Ym, Yx, Yy, YJ])
    return Y


def dM_coefficients(C, S, lengths: list[Num], be: Backend) -> list[list[list[list[list[Num]]]]]:
    """``dY[i][p][j][k][l]``: the coefficient of ``pi_i[p]`` in ``dM_kl / dq_j``."""
    n = len(lengths)
    zero = be.const(0.0)
    out = []
    for i in range(n):
        per_p = [[[[zero] * n for _ in range(n)] for _ in range(n)] for _ in range(4)]
        for j in range(1, n):  # nothing depends on q_0
            # derivatives of t_k, u_k (module docstring) with respect to q_j
            dt = [zero] * (i + 1)
            du = [zero] * (i + 1)
            for k in range(i - 1, -1, -1):
                s = _sign(j, k, i)
                dt[k] = dt[k + 1] - lengths[k] * S[k][i] if s == 1 else (
                    dt[k + 1] + lengths[k] * S[k][i] if s == -1 else dt[k + 1])
                du[k] = du[k + 1] + lengths[k] * C[k][i] if s == 1 else (
                    du[k + 1] - lengths[k] * C[k][i] if s == -1 else du[k + 1])
            for k in range(i + 1):
                for l in range(k, i + 1):
                    acc = zero
                    for a in range(k, i):
                        for b in range(l, i):
                            s = _sign(j, a, b)
                            if s == 1:
                                acc = acc - lengths[a] * lengths[b] * S[a][b]
                            elif s == -1:
                                acc = acc + lengths[a] * lengths[b] * S[a][b]
                    per_p[0][j][k][l] = per_p[0][j][l][k] = acc
                    per_p[1][j][k][l] = per_p[1][j][l][k] = dt[k] + dt[l]
                    per_p[2][j][k][l] = per_p[2][j][l][k] = du[k] + du[l]
        out.append(per_p)
    return out


def G_coefficients(cs, ss, lengths: list[Num], be: Backend) -> list[list[list[Num]]]:
    """``Y[i][p][k]``: the coefficient of ``g pi_i[p]`` in ``G_k`` (p = 0, 1, 2; J does not act on G)."""
    n = len(lengths)
    zero = be.const(0.0)
    Y = []
    for i in range(n):
        Ym, Yx, Yy = [zero] * n, [zero] * n, [zero] * n
        acc = zero
        for k in range(i, -1, -1):
            if k < i:
                acc = acc + lengths[k] * cs[k]
            Ym[k] = acc
            Yx[k] = cs[i]
            Yy[k] = zero - ss[i]
        Y.append([Ym, Yx, Yy])
    return Y


def dG_coefficients(cs, ss, lengths: list[Num], be: Backend) -> list[list[list[list[Num]]]]:
    """``Y[i][p][k][j]``: the coefficient of ``g pi_i[p]`` in ``dG_k / dq_j`` (symmetric in k, j)."""
    n = len(lengths)
    zero = be.const(0.0)
    Y = []
    for i in range(n):
        Ym = [[zero] * n for _ in range(n)]
        Yx = [[zero] * n for _ in range(n)]
        Yy = [[zero] * n for _ in range(n)]
        for k in range(i + 1):
            for j in range(i + 1):
                acc = zero
                for a in range(max(k, j), i):
                    acc = acc - lengths[a] * ss[a]
                Ym[k][j] = acc
                Yx[k][j] = zero - ss[i]
                Yy[k][j] = zero - cs[i]
        Y.append([Ym, Yx, Yy])
    return Y
