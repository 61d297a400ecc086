"""Tight bounds from the planar arm's trigonometric structure (`certify.model.enclosures.TightForms`).

Over relative angles, M(q; pi_v) and the Christoffel coefficients of Vm_u(q, x) are linear forms in the basis
``b(q) = (1, cos(phi_a - phi_b), sin(phi_a - phi_b))`` (a > b). Rotating the coefficients into the midpoint's
eigen- (singular) basis *before* evaluating b keeps each trigonometric term once per entry, so the entry
carrying lambda_min (sigma_max) is tight to second order near a stationary point; interval Cholesky then
proves the bound. Used for m1 and c_u when the lengths Y sees are exact (`IntervalArm.tight_forms`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import ival
import numpy as np

from ..interval import cholesky_ok, point
from .intervals import christoffel, q_list
from .regressor import Backend, M_coefficients, dM_coefficients

if TYPE_CHECKING:
    from .intervals import IntervalArm

__all__ = ["TrigBasisM", "TrigBasisVmNorm", "TrigForms"]


class TrigForms:
    """Both tight forms of one arm, over boxes of its inertial joints (the `TightForms` protocol)."""

    def __init__(self, ia: IntervalArm):
        self.dims = list(ia.inertial_joints)
        self.ulp_vm_norm = ia.ulp_vm_norm
        self.M = TrigBasisM(ia)
        self.Vm = TrigBasisVmNorm(ia, ia.dpi_vm)

    def lambda_min_lower(self, qlo: np.ndarray, qhi: np.ndarray, vertices: np.ndarray | None = None
                         ) -> np.ndarray:
        """Lower bounds of lambda_min(M(q, pi_v)) over each box, for every vertex: (N, V), kg m^2; at
        ``vertices`` (N, W) of M's vertex axis when given, (N, W)."""
        return self.M.lambda_min_lower(qlo, qhi, self.dims, vertices)

    def Vm_u_norm_upper(
        self, qlo: np.ndarray, qhi: np.ndarray, box: np.ndarray, vertex: np.ndarray, x: np.ndarray,
        second_order: bool = True,
    ) -> np.ndarray:
        """Upper bounds of ``||Vm_u(q, x_m; pi_v)||_2`` (M,) over the boxes ``box`` of (qlo, qhi), with the
        mean-value form about each box's centre intersected in and the second-order form at the box's
        vertices (`TrigBasisVmNorm.norm_upper`)."""
        tvn, dims = self.Vm, self.dims
        bq = tvn.basis(qlo, qhi, dims)
        bflat = [ival.Interval(b.inf[box], b.sup[box]) for b in bq]
        qc = (qlo + qhi) / 2
        b0 = tvn.basis(qc, qc, dims)
        b0flat = [ival.Interval(b.inf[box], b.sup[box]) for b in b0]
        half = (point(qhi) - point(qc)).sup
        half = np.maximum(half, (point(qc) - point(qlo)).sup)[box]
        tight = tvn.norm_upper(vertex, x, bflat, (b0flat, half, tvn.derivative_maps(dims)), second_order)
        # the one-ulp term of exact lengths (intervals.py)
        return (point(tight) + point(self.ulp_vm_norm(x))).sup




class TrigBasisM:
    """``M(q; pi_v) = sum_beta b_beta(q) K[v, beta]`` with ``b = (1, C_ab, S_ab)`` over relative angles.

    Rotating the coefficient matrices into the eigenbasis W of M at a box's midpoint *before* evaluating
    the basis functions keeps each trigonometric term once per entry of ``T = W' M W``, so the diagonal of
    T is tight to second order near a stationary point; ``T - s I`` is then proven positive definite by
    interval Cholesky with the smallest eigen-direction last, where off-diagonal terms enter squared.
    """

    def __init__(self, ia: IntervalArm):
        n = self.n = ia.n
        C, S, LF, self.pairs, nb = _linear_form_tables(n)
        self.nb = nb
        pi = ia.pv.pi  # (V, link, p)
        blocks = []
        for lengths, shift in _length_points(ia):
            Y = M_coefficients(C, S, lengths, LF)  # Y[i][p][k][l]: Interval (nb,)
            K = _table(Y, (n, 4, n, n))  # (link, p, k, l, nb)
            acc = None
            for i in range(n):
                for p in range(4):
                    term = K[None, i, p] * pi[:, i, p][:, None, None, None]
                    acc = term if acc is None else acc + term
            if shift is not None:  # the length vertex's shift of M, on the constant basis function
                e0 = np.eye(1, nb, 0)[0]
                acc = acc + shift[..., None] * ival.Interval(e0, e0)
            blocks.append(acc)
        acc = _cat0(blocks)
        self.K = acc  # (V, k, l, nb)

    def basis(self, qlo: np.ndarray, qhi: np.ndarray, dims: list[int]) -> list[ival.Interval]:
        return _trig_basis(self.pairs, self.n, qlo, qhi, dims)

    def lambda_min_lower(self, qlo: np.ndarray, qhi: np.ndarray, dims: list[int],
                         vertices: np.ndarray | None = None, second_order: bool = True) -> np.ndarray:
        """Lower bounds of lambda_min(M(q, pi_v)) over each box, for every vertex: (N, V); at ``vertices``
        (N, W) when given, (N, W). The larger of two: the interval form below, and (``second_order``) the
        second-order form of `_second_order`.

        ``T = W' M W`` (W the midpoint's eigenvectors, smallest last) is enclosed twice and intersected: by
        the basis functions' enclosures over the box, and by the mean-value form ``T(q_c) + sum_j [-w_j, w_j]
        dT/dq_j(Q)``, whose excess is second order in the box's width everywhere (the first form's is first
        order where the basis functions are not stationary). Both are float sums as mid +- rad, each
        rounding bounded a priori (Higham, Accuracy and Stability, section 3.5)."""
        n, nb = self.n, self.nb
        eps = np.finfo(float).eps
        bq = self.basis(qlo, qhi, dims)  # nb intervals (N,)
        bc = np.stack([(b.inf + b.sup) / 2 for b in bq], -1)  # (N, nb)
        br = np.stack([(b.sup - b.inf) / 2 for b in bq], -1) * (1 + 4 * eps)
        K = self.K[None] if vertices is None else self.K[np.asarray(vertices)]  # (1 or N, V or W, k, l, nb)
        Kc = (K.inf + K.sup) / 2
        Kr = (K.sup - K.inf) / 2 * (1 + 4 * eps)
        Kc = np.broadcast_to(Kc, (len(bc),) + Kc.shape[1:])
        Kr = np.broadcast_to(Kr, Kc.shape)
        qc = (qlo + qhi) / 2
        b0 = self.basis(qc, qc, dims)
        c0 = np.stack([(b.inf + b.sup) / 2 for b in b0], -1)
        r0 = np.stack([(b.sup - b.inf) / 2 for b in b0], -1) * (1 + 4 * eps)
        _, W = np.linalg.eigh(np.einsum("nb,nvklb->nvkl", c0, Kc, optimize=True))
        W = np.ascontiguousarray(W[..., ::-1])  # largest eigen-direction first, smallest last
        aW = np.abs(W)
        # P_beta = W' K_beta W (n^2 + 2 roundings per entry), then T = sum_beta b_beta P_beta (nb + 2)
        k1 = n * n + 2
        g1 = k1 * eps / (1 - k1 * eps)
        Pm = np.einsum("nvki,nvklb,nvlj->nvbij", W, Kc, W, optimize=True)
        Pr = np.einsum("nvki,nvklb,nvlj->nvbij", aW, Kr + g1 * np.abs(Kc), aW, optimize=True)
        Pr = Pr * (1 + 2 * k1 * eps)
        form = _BasisSum(Pm, Pr)
        Tm, Tr = form(bc, br)
        Cm, Cr = form(c0, r0)
        half = np.maximum((point(qhi) - point(qc)).sup, (point(qc) - point(qlo)).sup)  # (N, d)
        maps = _derivative_maps(self.pairs, nb, dims)
        second = _second_order(form, W, (bc, br), (c0, r0), half, maps) if second_order else -np.inf
        lo, hi = _intersect((Tm, Tr + 1e-300), (Cm, _mean_value(form, (Cm, Cr), (bc, br), half, maps)))
        T = [[ival.Interval(lo[..., i, j], hi[..., i, j]) for j in range(n)] for i in range(n)]
        best = _shift_proven(T, (0.0, 1e-9, 1e-6, 1e-3))
        # the transform: lambda_min(M) >= lambda_min(T) / sigma_max(W)^2 for lambda_min(T) > 0 (Ostrowski)
        smax2 = ival.sqr(_sigma_max(W)).sup
        tight = np.where(best > 0, (point(np.maximum(best, 0.0)) / point(smax2)).inf, -np.inf)
        return np.maximum(tight, second)


class _BasisSum:
    """``sum_beta b_beta P_beta`` for basis values given as (mid, rad) (N, nb) and coefficients P as
    mid +- rad (N, ..., nb, n, n), the basis axis third from last: the sum's midpoint and a radius covering
    P's and b's radii and every rounding (nb + 2 terms, Higham's gamma), (N, ..., n, n)."""

    def __init__(self, Pm: np.ndarray, Pr: np.ndarray):
        eps = np.finfo(float).eps
        N, nb = Pm.shape[0], Pm.shape[-3]
        k = nb + 2
        self.shape = Pm.shape[:-3] + Pm.shape[-2:]

        def lay(A):  # (N, nb, rest), contiguous: each sum is one batched product, without copies per call
            return np.ascontiguousarray(np.moveaxis(np.broadcast_to(A, Pm.shape), -3, 1)).reshape(N, nb, -1)

        Pm, Pr = lay(Pm), lay(Pr)
        absP = np.abs(Pm)
        self.Pm = Pm
        self.spread = Pr + k * eps / (1 - k * eps) * absP
        self.outer = absP + Pr
        self.inflate = 1 + 2 * k * eps

    def rows(self, idx: np.ndarray) -> _BasisSum:
        """The same sums for the boxes ``idx`` only."""
        out = object.__new__(_BasisSum)
        out.Pm, out.spread, out.outer = self.Pm[idx], self.spread[idx], self.outer[idx]
        out.inflate, out.shape = self.inflate, (len(idx),) + self.shape[1:]
        return out

    def __call__(self, c: np.ndarray, r: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        # the rounding bound (gamma_{nb+2}) holds whatever order the product sums in
        m = np.matmul(c[:, None, :], self.Pm)[:, 0]
        rad = np.matmul(np.abs(c)[:, None, :], self.spread)[:, 0] + np.matmul(r[:, None, :], self.outer)[:, 0]
        return m.reshape(self.shape), (rad * self.inflate).reshape(self.shape)


def _mean_value(form: _BasisSum, centre: tuple[np.ndarray, np.ndarray], box_basis, half: np.ndarray,
                maps: list[np.ndarray]) -> np.ndarray:
    """The radius of the mean-value form ``T(q_c) + sum_j [-w_j, w_j] dT/dq_j(Q)`` about the centre's value
    ``centre = (mid, rad)``: db/dq_j over the box is ``D_j b`` (entries 0/+-1, one per row: exact), each
    term's and the sum's rounding bounded by gamma_{2d+4}."""
    (_, Cr), (bc, br) = centre, box_basis
    eps = np.finfo(float).eps
    g3 = (2 * len(maps) + 4) * eps / (1 - (2 * len(maps) + 4) * eps)
    pad = (slice(None), slice(None)) + (None,) * (Cr.ndim - 1)
    for jj, D in enumerate(maps):
        Dm, Dr = form(bc @ D.T, br @ np.abs(D).T)
        Cr = Cr + half[pad][:, jj] * (np.abs(Dm) + Dr) * (1 + g3)
    return Cr * (1 + 2 * g3) + 1e-300


def _intersect(T: tuple[np.ndarray, np.ndarray], C: tuple[np.ndarray, np.ndarray]) -> tuple[np.ndarray, ...]:
    """The ends (lo, hi), outward, of the intersection of two enclosures given as mid +- rad."""
    (Tm, Tr), (Cm, Cr) = T, C
    lo = np.maximum((point(Tm) - point(Tr)).inf, (point(Cm) - point(Cr)).inf)
    hi = np.minimum((point(Tm) + point(Tr)).sup, (point(Cm) + point(Cr)).sup)
    return lo, hi


def _shift_proven(T: list[list[ival.Interval]], shrinks: tuple[float, ...]) -> np.ndarray:
    """The largest t proven (interval Cholesky, the last direction last) to have T - t I positive definite,
    among candidates: T_nn's lower end minus the second-order effect of the off-diagonal terms, shrunk by each
    of ``shrinks``; -inf where none is proven."""
    n = len(T)
    last = n - 1
    s = T[last][last].inf
    for j in range(last):
        gap = np.maximum(T[j][j].inf - T[last][last].sup, 1e-300)
        off = np.maximum(np.abs(T[last][j].inf), np.abs(T[last][j].sup))
        s = s - 2.0 * off * off / gap
    best = np.full(s.shape, -np.inf)
    for shrink in shrinks:
        cand = s - shrink * np.abs(s) - 1e-300
        X = [[T[a][b] - (point(cand) if a == b else point(np.zeros_like(cand))) for b in range(n)]
             for a in range(n)]
        best = np.where(cholesky_ok(X, n, cand.shape) & (cand > best), cand, best)
    return best


def _second_order(form: _BasisSum, W, box_basis, centre_basis, half, maps) -> np.ndarray:
    """MATH.md section 8.4: lower bounds of lambda_min(M) over each box, (N, V), excess second order.

    Each entry of T(q) = W' M(q) W (W the centre's eigen-directions) is its Taylor polynomial of degree one
    about the centre plus a remainder R bounded entrywise by ``1/2 sum_ij w_i w_j sup_Q |d2 T / dq_i dq_j|``
    (w the half-widths). For each fixed R, lambda_min of the affine part plus R is concave in q, so over the
    box it is least at one of the 2^d vertices: at each vertex, ``U' (T_vertex +- R) U - t I`` (U the vertex
    matrix's own eigenvectors, the smallest direction last) is proven positive definite by interval
    Cholesky, where the remainder's coupling to the smallest direction enters squared over the eigenvalue
    gap. Then lambda_min(M) >= t / (sigma_max(W) sigma_max(U))^2 (Ostrowski).
    ``form``: the rotated coefficients W' K_beta W; the bases over the box and at the centre as (mid, rad)
    pairs, (N, nb)."""
    eps = np.finfo(float).eps
    n = W.shape[-1]
    d = len(maps)
    (bc, br), (c0, r0) = box_basis, centre_basis
    F0m, F0r = form(c0, r0)
    grads = [form(c0 @ D.T, r0 @ np.abs(D).T) for D in maps]  # dT/dq_j at the centre
    rem = np.zeros_like(F0m)  # entrywise bound of the Taylor remainder over the box
    for i in range(d):
        for j in range(i, d):
            DD = maps[i] @ maps[j]  # d2 b / dq_i dq_j = D_i D_j b (entries 0/+-1, one per row: exact)
            hm, hr = form(bc @ DD.T, br @ np.abs(DD).T)
            w = half[:, i] * half[:, j] * (1.0 if i == j else 2.0) / 2.0
            rem = rem + w[:, None, None, None] * (np.abs(hm) + hr)
    rem = rem * (1 + 4 * (d * d + 2) * eps) + 1e-300
    gv = (d + 3) * eps / (1 - (d + 3) * eps)
    kn = 2 * n + 2
    gn = kn * eps / (1 - kn * eps)
    out = np.full(F0m.shape[:2], np.inf)
    for signs in np.ndindex(*(2,) * d):
        Fm, Fr, mag = F0m.copy(), F0r + rem, np.abs(F0m)
        for j, sj in enumerate(signs):
            wj = half[:, j][:, None, None, None] * (1.0 if sj else -1.0)
            Fm = Fm + wj * grads[j][0]
            Fr = Fr + np.abs(wj) * grads[j][1]
            mag = mag + np.abs(wj * grads[j][0])
        Fr = (Fr + gv * mag) * (1 + 2 * gv)
        Fm = (Fm + np.swapaxes(Fm, -1, -2)) / 2  # the enclosed T is symmetric: so is its midpoint
        Fr = np.maximum(Fr, np.swapaxes(Fr, -1, -2))
        _, U = np.linalg.eigh(Fm)
        U = np.ascontiguousarray(U[..., ::-1])  # smallest direction last
        aU = np.abs(U)
        Gm = np.einsum("nvki,nvkl,nvlj->nvij", U, Fm, U, optimize=True)
        Gr = np.einsum("nvki,nvkl,nvlj->nvij", aU, Fr + gn * np.abs(Fm), aU, optimize=True)
        Gr = Gr * (1 + 2 * kn * eps) + 1e-300
        G = [[ival.Interval(Gm[..., a, b], Gm[..., a, b]) + ival.Interval(-Gr[..., a, b], Gr[..., a, b])
              for b in range(n)] for a in range(n)]
        best = _shift_proven(G, (0.0, 1e-6, 1e-3, 1e-1))
        bound = np.where(best > 0, (point(np.maximum(best, 0.0))
                                    / point(ival.sqr(_sigma_max(U) * _sigma_max(W)).sup)).inf, -np.inf)
        out = np.minimum(out, bound)
    return out


def _length_points(ia: IntervalArm):
    """The lengths the regressor is evaluated at, with each one's shift of M (None: no shift): the lengths'
    intervals when they are exact, else each length vertex (`certify.model.planar.vertices.length_vertices`)
    as a point."""
    if not ia.length_vertices:
        return [(list(ia.pv.lengths), None)]
    return [([d.v for d in lv], sh) for lv, sh in zip(ia._lv_diff, ia._lv_shift, strict=True)]


def _table(nested, shape: tuple) -> ival.Interval:
    """Nested lists (of the given shape) of intervals (nb,) as one Interval (*shape, nb)."""
    flat_lo, flat_hi = [], []

    def walk(x, depth):
        if depth == len(shape):
            flat_lo.append(np.asarray(x.inf, float))
            flat_hi.append(np.asarray(x.sup, float))
            return
        for e in x:
            walk(e, depth + 1)

    walk(nested, 0)
    return ival.Interval(np.stack(flat_lo).reshape(*shape, -1), np.stack(flat_hi).reshape(*shape, -1))


def _weigh(c: ival.Interval, w: ival.Interval) -> ival.Interval:
    """``sum_(link, p) c[link, p] w[v, link, p]`` for c (link, p, nb, i, j, k): (V, nb, i, j, k)."""
    acc = None
    for li in range(c.shape[0]):
        for p in range(4):
            term = c[None, li, p] * w[:, li, p][:, None, None, None, None]
            acc = term if acc is None else acc + term
    return acc


def _cat0(blocks: list[ival.Interval]) -> ival.Interval:
    if len(blocks) == 1:
        return blocks[0]
    return ival.Interval(np.concatenate([b.inf for b in blocks]), np.concatenate([b.sup for b in blocks]))


def _trig_basis(pairs, n: int, qlo: np.ndarray, qhi: np.ndarray, dims: list[int]) -> list[ival.Interval]:
    """Enclosures of the basis ``(1, cos(phi_a - phi_b), sin(phi_a - phi_b))`` over each joint box."""
    q = q_list(qlo, qhi, dims, n)
    N = len(qlo)
    cs, ss = [], []
    for a, b in pairs:
        ang = q[b + 1]
        for c in range(b + 2, a + 1):
            ang = ang + q[c]
        cs.append(ival.cos(ang))
        ss.append(ival.sin(ang))
    return [ival.Interval(np.ones(N), np.ones(N))] + cs + ss


def _derivative_maps(pairs, nb: int, dims: list[int]) -> list[np.ndarray]:
    """``D_j`` (nb x nb, entries 0/+-1) with ``d b / d q_j = D_j b``: d C_ab = -S_ab, d S_ab = C_ab when
    ``b < j <= a`` (a > b), else 0."""
    P = len(pairs)
    out = []
    for j in dims:
        D = np.zeros((nb, nb))
        for idx, (a, b) in enumerate(pairs):
            if b < j <= a:
                D[1 + idx, 1 + P + idx] = -1.0  # d C = -S
                D[1 + P + idx, 1 + idx] = 1.0  # d S = C
        out.append(D)
    return out


def _linear_form_tables(n: int):
    """Angle tables whose entries are unit vectors over the basis ``(1, C_ab, S_ab)`` (a > b): evaluating the
    regressor on them gives each coefficient as a linear form in the trigonometric basis."""
    pairs = [(a, b) for a in range(n) for b in range(a)]
    nb = 1 + 2 * len(pairs)
    e0 = np.eye(1, nb, 0)[0]
    LF = Backend(cos=None, sin=None, const=lambda x: ival.Interval(e0 * x, e0 * x))
    one, zero = LF.const(1.0), LF.const(0.0)

    def unit(k: int) -> ival.Interval:
        e = np.zeros(nb)
        e[k] = 1.0
        return ival.Interval(e, e.copy())

    C = [[one] * n for _ in range(n)]
    S = [[zero] * n for _ in range(n)]
    for idx, (a, b) in enumerate(pairs):
        C[a][b] = C[b][a] = unit(1 + idx)
        S[a][b] = unit(1 + len(pairs) + idx)
        S[b][a] = zero - S[a][b]
    return C, S, LF, pairs, nb


class TrigBasisVmNorm:
    """Tight ``||Vm_u(q, x)||_2`` over joint boxes, with ``Vm_u(q, x) = sum_beta b_beta(q) A_beta(x)``.

    The coefficients are rotated by the singular vectors (U, V) of the midpoint matrix, ``B = U' A V``, so the
    top singular value is carried by one linear form in the trigonometric basis (tight to second order at a
    stationary point); ``s^2 I - B'B`` is proven positive definite by interval Cholesky with the top direction
    last, where off-diagonal terms enter squared; and ``||A|| <= sigma_max(U) sigma_max(V) s``.
    """

    def __init__(self, ia: IntervalArm, weights: ival.Interval):
        n = self.n = ia.n
        C, S, LF, self.pairs, nb = _linear_form_tables(n)
        self.nb = nb
        blocks = []
        if ia.length_vertices:  # Vm_u = Vm(l_v; pi_v) - Vm(l_k; pi_k): linear forms at both lengths
            c_k = self._christoffel(C, S, ia.lengths_k, LF)
            for lv in ia._lv_ends:  # Vm has no l_a^2: the ends of the lengths, as in `IntervalArm.Vm_u_at`
                c_v = self._christoffel(C, S, [d.v for d in lv], LF)
                blocks.append(_weigh(c_v, weights) + _weigh(c_v - c_k, ia.pi_k))
        else:
            blocks.append(_weigh(self._christoffel(C, S, list(ia.pv.lengths), LF), weights))
        acc = _cat0(blocks)
        self.c = acc  # (V, nb, i, j, k)

    def _christoffel(self, C, S, lengths, LF) -> ival.Interval:
        """The Christoffel coefficients as linear forms, (link, p, nb, i, j, k)."""
        n = self.n
        dY = dM_coefficients(C, S, list(lengths), LF)  # dY[i][p][j][k][l]: (nb,)
        t = _table(dY, (n, 4, n, n, n))  # (link, p, j, k, l, nb)
        return christoffel(ival.Interval(np.moveaxis(t.inf, -1, 2), np.moveaxis(t.sup, -1, 2)))

    def derivative_maps(self, dims: list[int]) -> list[np.ndarray]:
        return _derivative_maps(self.pairs, self.nb, dims)

    def basis(self, qlo: np.ndarray, qhi: np.ndarray, dims: list[int]) -> list[ival.Interval]:
        return _trig_basis(self.pairs, self.n, qlo, qhi, dims)

    def norm_upper(
        self,
        v: np.ndarray,
        x: np.ndarray,
        bq: list[ival.Interval],
        centre: tuple[list[ival.Interval], np.ndarray, list[np.ndarray]] | None = None,
        second_order: bool = True,
    ) -> np.ndarray:
        """Upper bounds of ``||Vm_u(q, x)||_2`` for flat batches: vertex indices v (M,), directions x (M, n),
        and the basis functions' enclosures over each entry's joint box, bq: nb x (M,). With ``centre =
        (b(q_c), half-widths (M, d), [D_j])`` the mean-value form ``T(q_c) + sum_j [-w_j, w_j] dT/dq_j(Q)`` is
        intersected in (second order where the rotated top entry is stationary), and the smaller of that and
        the second-order Taylor form at the box's vertices is returned (`_second_order_norm`; not with
        ``second_order=False``)."""
        n, nb = self.n, self.nb
        eps = np.finfo(float).eps
        # A_beta,kj = sum_i c[v, beta, i, j, k] x_i as mid +- rad (n terms; gamma_n bounds the rounding)
        cm = (self.c.inf + self.c.sup) / 2
        cr = (self.c.sup - self.c.inf) / 2 * (1 + 4 * eps)
        g_n = (n + 2) * eps / (1 - (n + 2) * eps)
        spread = cr + g_n * np.abs(cm)
        v = np.asarray(v)
        Am = np.empty((len(v), nb, n, n))
        Ar = np.empty_like(Am)
        for vv in np.unique(v):  # one vertex at a time: no (M, nb, n, n, n) copy of the coefficients
            sel = np.nonzero(v == vv)[0]
            Am[sel] = np.einsum("bijk,mi->mbkj", cm[vv], x[sel], optimize=True)
            Ar[sel] = np.einsum("bijk,mi->mbkj", spread[vv], np.abs(x[sel]), optimize=True)
        Ar = Ar * (1 + 4 * (n + 2) * eps) + 1e-300
        bc = np.stack([(b.inf + b.sup) / 2 for b in bq], -1)  # (M, nb)
        br = np.stack([(b.sup - b.inf) / 2 for b in bq], -1) * (1 + 4 * eps)
        U, _, Vt = np.linalg.svd(np.einsum("mb,mbij->mij", bc, Am, optimize=True))
        V = np.swapaxes(Vt, -1, -2)
        aU, aV = np.abs(U), np.abs(V)
        # B_beta = U' A_beta V, then T = sum_beta b_beta B_beta, as mid +- rad. Each float product or sum has
        # its error bounded a priori by gamma_k sum |terms| (Higham, Accuracy and Stability, section 3.5); the
        # radii use the *rotated* magnitudes |B_beta|, small off the top direction: that is the point.
        k1 = n * n + 2
        g1 = k1 * eps / (1 - k1 * eps)
        Ut, aUt = np.swapaxes(U, -1, -2)[:, None], np.swapaxes(aU, -1, -2)[:, None]
        Bm = Ut @ Am @ V[:, None]  # (M, nb, n, n): U' A_beta V
        Br = (aUt @ (Ar + g1 * np.abs(Am)) @ aV[:, None]) * (1 + 2 * k1 * eps)
        form = _BasisSum(Bm, Br)
        Tm, Tr = form(bc, br)
        Tr = Tr + 1e-300
        scale = (_sigma_max(U) * _sigma_max(V)).sup
        if centre is None:
            return _rotated_norm_upper(Tm, Tr, scale)
        b0, half, Ds = centre
        c0 = np.stack([(b.inf + b.sup) / 2 for b in b0], -1)
        r0 = np.stack([(b.sup - b.inf) / 2 for b in b0], -1) * (1 + 4 * eps)
        Cm, Cr = form(c0, r0)
        # both enclosures hold, so their intersection does (ends outward; mid +- rad covering them)
        lo, hi = _intersect((Tm, Tr), (Cm, _mean_value(form, (Cm, Cr), (bc, br), half, Ds)))
        mid = (lo + hi) / 2
        rad = np.maximum((point(hi) - point(mid)).sup, (point(mid) - point(lo)).sup)
        first = _rotated_norm_upper(mid, rad, scale)
        small = np.nonzero(half.sum(axis=1) <= SECOND_ORDER_REACH)[0] if second_order else []
        if not len(small):
            return first
        second = _second_order_norm(form.rows(small), (Cm[small], Cr[small]), (c0[small], r0[small]),
                                    (bc[small], br[small]), half[small], Ds, scale[small])
        first[small] = np.minimum(first[small], second)
        return first


# The second-order norm form is tried on boxes whose half-widths sum to at most this (rad): its remainder
# grows as the square of that sum, and past it the mean-value form was the smaller on every arm measured
# (four links: equal at half-widths 0.3 rad in each of 3 joints; three links: still 25 % smaller at 0.4 in
# each of 2), so larger boxes skip its cost.
SECOND_ORDER_REACH = 1.0


def _second_order_norm(form: _BasisSum, centre_T, centre_basis, box_basis, half, Ds, scale) -> np.ndarray:
    """MATH.md section 8.4 for the norm: ``T(q) = U' Vm_u(q, x) V`` is its degree-one Taylor polynomial
    about the box's centre plus a remainder R in the interval matrix ``sum_{i<=j} [d_i d_j] H_ij`` (H_ij the
    second derivatives over the box, d = q - q_c: ``[0, w_i^2]`` on the diagonal, where a sign is kept, and
    ``[-w_i w_j, w_i w_j]`` off it). For each fixed R the norm of the affine part plus R is convex in q, so
    its largest value over the box is at one of the 2^d vertices: the bound is the largest over the
    vertices of `_rotated_norm_upper`, and its excess is second order in the box (the top entry's
    remainder with its sign, the others entering squared over the singular gap)."""
    eps = np.finfo(float).eps
    (Cm, Cr), (c0, r0), (bc, br) = centre_T, centre_basis, box_basis
    d = len(Ds)
    g3 = (2 * d + 4) * eps / (1 - (2 * d + 4) * eps)  # sums of up to d + 2 terms and their products
    grads = [form(c0 @ D.T, r0 @ np.abs(D).T) for D in Ds]  # dT/dq_j at the centre
    rem_lo = np.zeros_like(Cm)
    rem_hi = np.zeros_like(Cm)
    for i in range(d):
        for j in range(i, d):
            DD = Ds[i] @ Ds[j]  # d2 b / dq_i dq_j = D_i D_j b (entries 0/+-1, one per row: exact)
            Hm, Hr = form(bc @ DD.T, br @ np.abs(DD).T)
            Hr = Hr * (1 + g3) + 1e-300
            if i == j:  # d_i^2 / 2 in [0, w_i^2 / 2]: the product keeps the second derivative's sign
                w = (point(half[:, i]) * point(half[:, i]) / 2.0).sup[:, None, None]
                rem_lo = rem_lo + np.minimum(0.0, (point(w) * (point(Hm) - point(Hr))).inf)
                rem_hi = rem_hi + np.maximum(0.0, (point(w) * (point(Hm) + point(Hr))).sup)
            else:  # d_i d_j (twice, i < j) in [-w_i w_j, w_i w_j]
                w = (point(half[:, i]) * point(half[:, j])).sup[:, None, None]
                r = (point(w) * (point(np.abs(Hm)) + point(Hr))).sup
                rem_lo, rem_hi = rem_lo - r, rem_hi + r
    # the sums of up to d^2 terms above, each rounded: gamma of their count times their magnitudes
    k4 = d * d + 2
    g4 = k4 * eps / (1 - k4 * eps)
    mag = (np.abs(rem_lo) + np.abs(rem_hi)) * g4
    rem_m, rem_r = (rem_lo + rem_hi) / 2, (rem_hi - rem_lo) / 2 * (1 + 2 * eps) + mag + 1e-300
    Ms, Rs = [], []
    for signs in np.ndindex(*(2,) * d):
        Fm, Fr, mag = Cm + rem_m, Cr + rem_r, np.abs(Cm) + np.abs(rem_m)
        for j, sj in enumerate(signs):
            wj = half[:, j][:, None, None] * (1.0 if sj else -1.0)
            Fm = Fm + wj * grads[j][0]
            Fr = Fr + np.abs(wj) * grads[j][1]
            mag = mag + np.abs(wj * grads[j][0])
        Ms.append(Fm)
        Rs.append((Fr + g3 * mag) * (1 + 2 * g3) + 1e-300)
    K = len(Ms)
    out = _rotated_norm_upper(np.concatenate(Ms), np.concatenate(Rs), np.tile(scale, K))
    return out.reshape(K, -1).max(axis=0)


def _rotated_norm_upper(Tm: np.ndarray, Tr: np.ndarray, scale: np.ndarray) -> np.ndarray:
    """Upper bounds of ``||A||_2`` (M,) for A with ``U' A V`` in the interval matrix Tm +- Tr (M, n, n), its
    top singular direction first: ``s^2 I - B'B`` proven positive definite by interval Cholesky with that
    direction last, times ``scale``, an upper bound of ``sigma_max(U) sigma_max(V)`` (M,)."""
    n = Tm.shape[-1]
    B = [[point(Tm[:, r, c]) + ival.Interval(-Tr[:, r, c], Tr[:, r, c]) for c in range(n)] for r in range(n)]
    G = [[None] * n for _ in range(n)]
    for a in range(n):
        for b in range(a, n):
            g = None
            for k in range(n):
                t = B[k][a] * B[k][b]
                g = t if g is None else g + t
            G[a][b] = G[b][a] = g
    s2 = G[0][0].sup
    for j in range(1, n):
        off = np.maximum(np.abs(G[0][j].inf), np.abs(G[0][j].sup))
        room = np.maximum(s2 - G[j][j].sup, 1e-300)
        s2 = s2 + 2.0 * off * off / room
    order = list(range(n - 1, -1, -1))  # the top direction (0) last
    best = np.full(s2.shape, np.inf)
    for grow in (0.0, 1e-6, 1e-3, 1e-1):
        cand = s2 * (1 + grow) + 1e-300
        Xm = [[(point(cand) if a == b else point(np.zeros_like(cand))) - G[order[a]][order[b]]
               for b in range(n)]
              for a in range(n)]
        best = np.where(cholesky_ok(Xm, n, cand.shape) & (cand < best), cand, best)
    ok = np.isfinite(best)
    bound = ival.sqrt(point(np.where(ok, best, 0.0))) * point(scale)
    return np.where(ok, bound.sup, np.inf)


def _sigma_max(W: np.ndarray) -> ival.Interval:
    """Enclosure of an upper bound of sigma_max(W) for nearly orthogonal W (M, n, n): ``sqrt(1 + ||W'W -
    I||_F)`` (only its upper end is meaningful). The entries of W'W - I are floats whose rounding is bounded a
    priori by ``gamma_{n+1} (|W|'|W| + I)`` (Higham, section 3.5), added to their magnitudes before the sum of
    squares, itself rounded by at most ``gamma_{n^2}`` relative (non-negative terms)."""
    n = W.shape[-1]
    eps = np.finfo(float).eps
    eye = np.eye(n)
    Wt = np.swapaxes(W, -1, -2)
    E = Wt @ W - eye
    g = (2 * n + 4) * eps / (1 - (2 * n + 4) * eps)  # covers gamma_{n+1} and the rounding of its own sum
    e = np.abs(E) + g * (np.abs(Wt) @ np.abs(W) + eye)
    k = n * n + 2
    F = np.sum(e * e, axis=(-2, -1)) * (1 + 2 * k * eps / (1 - k * eps))
    return ival.sqrt(1.0 + ival.sqrt(point(F)))
