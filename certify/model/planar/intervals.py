"""The planar arm's interval face (`certify.model.enclosures.Enclosures`): its regressor evaluated in
outward-rounded interval arithmetic over batches of joint boxes, combined with the parameter vertices.

Joint angles enter in relative-angle form (`certify.model.planar.regressor`), so M and Vm never see q_1 and
``|d|^2`` is never formed as ``x^2 + y^2``. Link lengths are scalar intervals: products of lengths then cost
nothing per box. Exact lengths l_1..l_(n-1) (the regressor's Y never sees l_n, which enters pi through the
payload): an unknown part is ``Y(q, l) (pi_v - pi_k)``. Uncertain ones (MATH.md section 8.1): it is
``Y(q, l) (pi_v - pi_k) + (Y(q, l) - Y(q, l_k)) pi_k``, the second term from `certify.model.planar.lengths`;
for fixed q and l it is still affine in pi. And it is affine in each l_a and s_a = l_a^2 jointly (M's only
squares are ``m_i l_a^2``), so the extremes are at the vertices of a triangle of (l_a, s_a) per length
(`certify.model.planar.vertices.length_vertices`): each such vertex is a point of exact lengths (plus, at the
triangle's third vertex, a shift of M by ``(s_a - l_a^2) sum_(i > a) m_i``), evaluated as the exact-length
path is, tight forms included, and joined to the parameter vertices (length vertex major).

An exact length is the decimal the user wrote (SPEC.md section 1), and the controller runs the double
nearest to it: where the two differ (0.35, not 0.5), the unknown part keeps a term ``(Y(q, l) - Y(q, l_k))
pi_k`` of about one ulp. It is enclosed once, over every joint angle (`_ulp_terms`), and added to each box's
enclosure (and, as a norm, to the tight trigonometric form's), so the exact-length path stays exact in real
arithmetic without giving up its tight forms.
"""

from __future__ import annotations

from fractions import Fraction
from typing import TYPE_CHECKING

import ival
import numpy as np

from ...errors import InternalError
from ..interval import enclose, point
from .lengths import DIFF, IV, Diff, diff_tables, part
from .regressor import (
    G_coefficients,
    M_coefficients,
    absolute_tables,
    angle_tables,
    dG_coefficients,
    dM_coefficients,
)
from .vertices import ParameterVertices, parameter_vertices

if TYPE_CHECKING:
    from .dynamics import PlanarArm
    from .trig import TrigForms

__all__ = ["IntervalArm", "combine", "christoffel", "q_list", "vm_at"]


def q_list(qlo: np.ndarray, qhi: np.ndarray, dims: list[int], n: int, fixed: np.ndarray | None = None):
    """Joint intervals for boxes: searched dims from (qlo, qhi) columns, the rest fixed (default 0)."""
    N = len(qlo)
    out = []
    col = {d: c for c, d in enumerate(dims)}
    for j in range(n):
        if j in col:
            out.append(ival.Interval(qlo[:, col[j]].copy(), qhi[:, col[j]].copy()))
        else:
            v = 0.0 if fixed is None else float(fixed[j])
            out.append(ival.Interval(np.full(N, v), np.full(N, v)))
    return out


def _scalar_lengths(L: list[ival.Interval]) -> list[ival.Interval]:
    """Link lengths as scalar intervals: products of lengths then cost nothing per box."""
    return [ival.Interval(float(L[i].inf), float(L[i].sup)) for i in range(len(L))]


def _arr(nested, shape: tuple) -> ival.Interval:
    """Nested lists of interval arrays (N,) -> one Interval of shape (N, *nested dims)."""

    def walk(x):
        if isinstance(x, list):
            parts = [walk(e) for e in x]
            return np.stack([p[0] for p in parts], -1), np.stack([p[1] for p in parts], -1)
        lo = np.broadcast_to(np.asarray(x.inf, float), shape)
        return lo, np.broadcast_to(np.asarray(x.sup, float), shape)

    lo, hi = walk(nested)
    # walk stacks innermost last: reverse the nesting order into (N, outer..., inner)
    nd = lo.ndim
    perm = [0] + list(range(nd - 1, 0, -1))
    return ival.Interval(np.transpose(lo, perm), np.transpose(hi, perm))


def _cat(parts: list[ival.Interval]) -> ival.Interval:
    """Intervals joined along the vertex axis (axis 1)."""
    if len(parts) == 1:
        return parts[0]
    return ival.Interval(np.concatenate([np.asarray(p.inf) for p in parts], axis=1),
                         np.concatenate([np.asarray(p.sup) for p in parts], axis=1))


def _distinct(w: ival.Interval, upto: int | None = None) -> ival.Interval:
    """The vertices (rows of w (V, ...)) that differ in their first ``upto`` entries of the last axis (all
    when None), in their original order."""
    lo, hi = w.inf[..., :upto], w.sup[..., :upto]
    key = np.concatenate([lo.reshape(len(lo), -1), hi.reshape(len(hi), -1)], axis=1)
    _, first = np.unique(key, axis=0, return_index=True)
    keep = np.sort(first)
    return ival.Interval(w.inf[keep], w.sup[keep])


def square_shift(shift, pi: ival.Interval, n: int) -> ival.Interval:
    """What a length vertex adds to M(q; pi_v) (V, n, n): ``sum_a shift_a sum_(i > a) m_i`` on the entries
    (k, l) with ``max(k, l) <= a`` (the coefficient of l_a^2 in M, `certify.model.planar.regressor`)."""
    V = pi.shape[0]
    lo, hi = np.zeros((V, n, n)), np.zeros((V, n, n))
    acc = ival.Interval(lo, hi)
    for a in range(n - 1):
        if shift[a] == 0:
            continue
        heavier = None
        for i in range(a + 1, n):
            heavier = pi[:, i, 0] if heavier is None else heavier + pi[:, i, 0]
        term = heavier * enclose(shift[a])  # (V,)
        mask = np.zeros((n, n))
        mask[: a + 1, : a + 1] = 1.0
        acc = acc + term[:, None, None] * ival.Interval(mask, mask)
    return acc


def combine(Y: ival.Interval, w: ival.Interval) -> ival.Interval:
    """``sum_{i,p} w[v, i, p] Y[N, i, p, ...]`` -> (N, V, ...): `combine_sel`, every box at every vertex."""
    return combine_sel(_one(Y), w[None])


def _stack(parts: list[ival.Interval]) -> ival.Interval:
    lo = np.stack([np.asarray(p.inf) for p in parts])
    return ival.Interval(lo, np.stack([np.asarray(p.sup) for p in parts]))


def combine_sel(Y: ival.Interval, w: ival.Interval) -> ival.Interval:
    """``sum_{i,p} w[N, W, i, p] Y[N, W or 1, i, p, ...]`` -> (N, W, ...): each box its own vertices."""
    n_links, n_p = Y.shape[2], Y.shape[3]
    extra = Y.shape[4:]
    acc = None
    for i in range(n_links):
        for p in range(n_p):
            term = Y[:, :, i, p] * w[:, :, i, p][(slice(None), slice(None)) + (None,) * len(extra)]
            acc = term if acc is None else acc + term
    return acc


def _assemble(Ys, adds, w, shifts, vertices, full=combine, sel=combine_sel) -> ival.Interval:
    """One quantity over its vertex axis, block-major: block b (a length vertex; one block with exact
    lengths) contributes ``full(Ys[b], w) + adds[b] + shifts[b]`` for every row of w (adds (N, 1, ...) do not
    depend on the vertex, shifts (Vw, ...) do; either may be None). With ``vertices`` (N, W) of a single
    block, only those entries, each box its own: the same numbers, (N, W, ...)."""
    if vertices is None:
        parts = []
        for b, Y in enumerate(Ys):
            x = full(Y, w)
            if adds is not None:
                x = x + adds[b]
            if shifts is not None:
                x = x + shifts[b][None]
            parts.append(x)
        return _cat(parts)
    # a selection is one block's (with length vertices each box takes its own through `IntervalArm._rows`)
    if len(Ys) != 1 or adds is not None or shifts is not None:
        raise InternalError("vertices of one block only: length vertices go through IntervalArm._rows")
    return sel(_one(Ys[0]), w[np.asarray(vertices)])


def christoffel(dY: ival.Interval) -> ival.Interval:
    """From ``dY[..., j, k, l]`` (d/dq_j of entry (k, l)): ``c[..., i, j, k]`` (MATH.md section 1)."""
    n = dY.shape[-1]
    rows_lo, rows_hi = [], []
    for i in range(n):
        lo_j, hi_j = [], []
        for j in range(n):
            lo_k, hi_k = [], []
            for k in range(n):
                c = (dY[..., i, k, j] + dY[..., j, k, i] - dY[..., k, i, j]) * 0.5
                lo_k.append(np.asarray(c.inf))
                hi_k.append(np.asarray(c.sup))
            lo_j.append(np.stack(lo_k, -1))
            hi_j.append(np.stack(hi_k, -1))
        rows_lo.append(np.stack(lo_j, -2))
        rows_hi.append(np.stack(hi_j, -2))
    return ival.Interval(np.stack(rows_lo, -3), np.stack(rows_hi, -3))


def vm_at(c: ival.Interval, w: ival.Interval, X: np.ndarray) -> ival.Interval:
    """``Vm(x)_kj = sum_{link,p} w[v,link,p] sum_i c[N,link,p,i,j,k] x_i`` -> (N, V, corners, k, j):
    `vm_at_sel`, every box at every vertex."""
    return vm_at_sel(_one(c), w[None], X)


def _one(Y: ival.Interval) -> ival.Interval:
    """(N, ...) -> (N, 1, ...): one set of coefficients per box, for `combine_sel`."""
    return ival.Interval(np.asarray(Y.inf)[:, None], np.asarray(Y.sup)[:, None])


class _RowCoefficients:
    """Christoffel coefficients of each box at its own length vertex: of ``Y(q, l_v)`` (``true``), of
    ``Y(q, l_v) - Y(q, l_k)`` (``change``), and the box's vertices' rows ``j`` (N, W) in the weights."""

    __slots__ = ("true", "change", "j")

    def __init__(self, true, change, j):
        self.true, self.change, self.j = true, change, j


def vm_at_sel(c: ival.Interval, w: ival.Interval, X: np.ndarray) -> ival.Interval:
    """`vm_at` with each box its own vertices: c (N, W or 1, link, p, i, j, k), w (N, W, link, p) ->
    (N, W, corners, k, j)."""
    n = c.shape[4]
    acc = None
    for i in range(n):
        xi = point(X[:, :, i])  # (N, K)
        cv = combine_sel(c[:, :, :, :, i], w)  # (N, W, j, k)
        term = cv[:, :, None] * xi[:, None, :, None, None]
        acc = term if acc is None else acc + term
    return ival.Interval(np.swapaxes(acc.inf, -1, -2), np.swapaxes(acc.sup, -1, -2))


class IntervalArm:
    """Interval enclosures of a planar arm's regressors over batches of joint boxes (the interval face).

    Attributes: ``pv`` the parameter vertices; ``dpi`` (V, n, 4) ``pi_v - pi_k``; ``dgpi`` (V, n, 3)
    ``g_v pi_v - g_k pi_k`` (G uses g (m, hx, hy)); ``gpi_k`` (1, n, 3); ``pi_k`` (1, n, 4); ``lengths_k``
    the controller's lengths (its doubles); ``lengths_diff`` the true lengths as `Diff` entries.
    """

    def __init__(self, arm: PlanarArm):
        self.arm = arm
        self.n = arm.n
        self.inertial_joints = arm.inertial_joints
        self.gravity_joints = arm.gravity_joints
        self._inertial, self._gravity = list(arm.inertial_joints), list(arm.gravity_joints)
        self.pv: ParameterVertices = parameter_vertices(arm)
        pv = self.pv
        self.dpi = pv.pi - pv.pi_k[None]  # (V, n, 4): pi_v - pi_k
        # G uses g * (m, hx, hy): w_v = g_v pi_v - g_k pi_k
        first_k = pv.pi_k[None, :, :3]
        self.dgpi = _distinct(pv.g_first[:, None, None] * pv.first - pv.g_k * first_k)
        # Vm never sees J (its coefficient is zero): the vertices of what it sees, J's change set to 0
        dfirst = _distinct(pv.first - first_k)
        zeros = np.zeros(dfirst.shape[:-1] + (1,))
        self.dpi_vm = ival.Interval(np.concatenate([dfirst.inf, zeros], -1),
                                    np.concatenate([dfirst.sup, zeros], -1))
        self.gpi_k = pv.g_k * pv.pi_k[None, :, :3]
        # the controller's kinematics: nominal lengths (exact doubles)
        b, lay = arm.box, arm.layout
        self.lengths_k = [enclose(arm.theta_k[np.arange(b.size)[lay.length][i]]) for i in range(self.n)]
        self.pi_k = ival.Interval(pv.pi_k.inf[None], pv.pi_k.sup[None])  # (1, n, 4)
        # uncertain lengths: the true length (its interval), the controller's, and l - l_k (None when exact)
        true = _scalar_lengths(pv.lengths)
        idx = np.arange(b.size)[lay.length]
        exact = [b.lo_exact[j] == b.hi_exact[j] for j in idx]
        # l - l_k is exactly zero only for an exact length whose decimal is the controller's double
        same = [e and Fraction(arm.theta_k[j]) == b.lo_exact[j] for e, j in zip(exact, idx, strict=True)]
        self.lengths_diff = [
            Diff(true[i], self.lengths_k[i], None if same[i] else true[i] - self.lengths_k[i])
            for i in range(self.n)
        ]
        # Y uses l_1..l_(n-1) only (l_n enters pi, through the payload): the exact-length path applies when
        # those are exact
        self.lengths_exact = all(exact[:-1])
        self._ulp = self._ulp_terms() if self.lengths_exact and not all(same[:-1]) else None
        # uncertain lengths in Y: at the vertices of (l_a, l_a^2) (`vertices.length_vertices`), each a point
        # (exact, enclosed) with its change from the controller's lengths and its shift of M (vertex-major)
        self.length_vertices = pv.length_vertices
        self._lv_diff = []
        self._lv_shift = []
        for lv in self.length_vertices:
            vals = [enclose(x) for x in lv.lengths]
            self._lv_diff.append([Diff(v, k, v - k) for v, k in zip(vals, self.lengths_k, strict=True)])
            self._lv_shift.append(square_shift(lv.square_shift, pv.pi, self.n))
        # Vm and G have no l_a^2: their extremes over a triangle of (l_a, s_a) are at the ends of l_a
        self._lv_ends = [d for d, lv in zip(self._lv_diff, self.length_vertices, strict=True)
                         if not any(lv.square_shift)]
        # the same as arrays (block, link) of v and d ends, to give each box of a batch its own length vertex
        self._lv_arrays = {
            every: tuple(np.array([[float(getattr(getattr(d, part_), end)) for d in lv] for lv in table])
                         for part_ in ("v", "d") for end in ("inf", "sup"))
            for every, table in ((True, self._lv_diff), (False, self._lv_ends)) if table
        }
        self._lv_shift_stack = _stack(self._lv_shift) if self._lv_shift else None
        self._tight: TrigForms | None = None

    def _ulp_terms(self) -> dict[str, ival.Interval]:
        """Enclosures over every joint angle of ``(Y(q, l) - Y(q, l_k)) pi_k`` for M, the Christoffel
        coefficients, G and dG/dq: the exact lengths whose decimal is not the controller's double."""
        diffs = self.lengths_diff
        every = np.full((1, self.n), -4.0), np.full((1, self.n), 4.0)  # more than a turn: all angles
        q_in = q_list(every[0][:, self._inertial], every[1][:, self._inertial], self._inertial, self.n)
        q_g = q_list(every[0][:, self._gravity], every[1][:, self._gravity], self._gravity, self.n)

        def d_of(coefficients, tables):
            return _arr(part(coefficients(*diff_tables(list(tables)), diffs, DIFF), "d"), (1,))

        return {
            "M": combine(d_of(M_coefficients, angle_tables(q_in, IV)), self.pi_k),  # (1, 1, n, n)
            "c": christoffel(d_of(dM_coefficients, angle_tables(q_in, IV))),  # (1, link, p, i, j, k)
            "G": combine(d_of(G_coefficients, absolute_tables(q_g, IV)), self.gpi_k),  # (1, 1, n)
            "dG": combine(d_of(dG_coefficients, absolute_tables(q_g, IV)), self.gpi_k),  # (1, 1, n, n)
        }

    def ulp_vm_norm(self, x: np.ndarray) -> np.ndarray:
        """Upper bounds (M,) of the Frobenius (so spectral) norm of the ulp term of ``Vm_u(q, x_m)`` at
        directions x (M, n), over every q; 0 when there is none."""
        if self._ulp is None:
            return np.zeros(len(x))
        A = vm_at(self._ulp["c"], self.pi_k, np.asarray(x, float)[None])  # (1, 1, M, n, n)
        sq = ival.sqr(A)
        total = None
        for r in range(self.n):
            for c in range(self.n):
                total = sq[..., r, c] if total is None else total + sq[..., r, c]
        return ival.sqrt(total).sup.reshape(-1)

    # --- the face's attributes ------------------------------------------------------------------------
    @property
    def vertex_count(self) -> int:
        """The vertices of M's axis (Vm's and G's have no more)."""
        return self.vertex_counts["M"]

    @property
    def method_note(self) -> str:
        b, lay = self.arm.box, self.arm.layout
        com = [j for part_ in (lay.com_x, lay.com_y) for j in lay.indices(part_)
               if b.lo_exact[j] != b.hi_exact[j]]
        notes = ["; centres of mass at the vertices of (c, |c|^2)"] if com else []
        if not self.lengths_exact:
            notes.append(f"; uncertain lengths at the {len(self.length_vertices)} vertices of (l, l^2)")
        return "".join(notes)

    @property
    def mirror_symmetric(self) -> bool:
        """Reflecting a planar arm in a fixed line through its base negates every joint angle and velocity
        and every centre of mass's lateral offset c_y (lengths, masses, c_x, inertias and the payload stay),
        and keeps the kinetic energy: ``M(-q; -c_y) = M(q; c_y)``, so ``Vm(-q, v; -c_y) = -Vm(q, v; c_y)``
        (the Christoffel symbols are M's first derivatives). The mirror is the arm when the controller's c_y
        are 0 and each c_y's range is symmetric about 0, exactly as written."""
        b, lay = self.arm.box, self.arm.layout
        return all(b.nominal_exact[j] == 0 and float(b.nominal[j]) == 0.0 and b.lo_exact[j] == -b.hi_exact[j]
                   for j in lay.indices(lay.com_y))

    @property
    def affine_forms(self) -> bool:
        """No Taylor forms: the trigonometric forms (`tight_forms`) serve planar arms."""
        return False

    def affine(self, quantity, qlo, qhi, vertices=None):
        raise NotImplementedError("planar arms have no Taylor forms (affine_forms is False)")

    # --- regressors (coefficients of pi), any joint dims ----------------------------------------------
    def _lengths(self, kinematic: list[ival.Interval] | None) -> list[ival.Interval]:
        return _scalar_lengths(kinematic if kinematic is not None else self.pv.lengths)

    def M_Y(self, qlo, qhi, dims, kinematic=None) -> ival.Interval:
        """Coefficients ``Y[N, link, p, k, l]`` of M over the boxes (true lengths unless ``kinematic``)."""
        N = len(qlo)
        q = q_list(qlo, qhi, dims, self.n)
        C, S = angle_tables(q, IV)
        Y = M_coefficients(C, S, self._lengths(kinematic), IV)
        return _arr(Y, (N,))  # (N, n, 4, n, n)

    def Vm_Y(self, qlo, qhi, dims, kinematic=None) -> ival.Interval:
        """Christoffel coefficients ``c[N, link, p, i, j, k]``."""
        N = len(qlo)
        q = q_list(qlo, qhi, dims, self.n)
        C, S = angle_tables(q, IV)
        dY = _arr(dM_coefficients(C, S, self._lengths(kinematic), IV), (N,))  # (N, n, 4, j, k, l)
        return christoffel(dY)

    def G_Y(self, qlo, qhi, dims, fixed=None, kinematic=None) -> ival.Interval:
        N = len(qlo)
        q = q_list(qlo, qhi, dims, self.n, fixed)
        cs, ss = absolute_tables(q, IV)
        return _arr(G_coefficients(cs, ss, self._lengths(kinematic), IV), (N,))  # (N, n, 3, n)

    def dG_Y(self, qlo, qhi, dims, kinematic=None) -> ival.Interval:
        N = len(qlo)
        q = q_list(qlo, qhi, dims, self.n)
        cs, ss = absolute_tables(q, IV)
        return _arr(dG_coefficients(cs, ss, self._lengths(kinematic), IV), (N,))  # (N, n, 3, n, n)

    def _diff(self, coefficients, tables, N: int, lengths) -> tuple[ival.Interval, ival.Interval]:
        """``Y(q, l)`` and an enclosure of ``Y(q, l) - Y(q, l_k)``, as `_arr` arrays, at ``lengths`` (`Diff`
        entries)."""
        Y = coefficients(*diff_tables(list(tables)), lengths, DIFF)
        return _arr(part(Y, "v"), (N,)), _arr(part(Y, "d"), (N,))

    def _rows(self, vertices, Vw: int, every: bool):
        """Each box's length vertex (N,), its vertices' rows in the weights (N, W), and its lengths as `Diff`
        entries over the batch: a box's vertices lie in one length vertex's block (the branch and bound keeps
        them so, `vertex_blocks`)."""
        vertices = np.asarray(vertices)
        block, j = np.divmod(vertices, Vw)
        if np.any(block != block[:, :1]):
            raise InternalError("a box's vertices span two length vertices")
        b = block[:, 0]
        vlo, vhi, dlo, dhi = self._lv_arrays[every]
        lengths = [Diff(ival.Interval(vlo[b, i], vhi[b, i]), self.lengths_k[i],
                        ival.Interval(dlo[b, i], dhi[b, i])) for i in range(self.n)]
        return b, j, lengths

    def _blocks(self, coefficients, tables, N: int, weights_k: ival.Interval, every: bool):
        """Per length vertex (vertex-major; every one when ``every`` (M), else the lengths' ends (Vm, G)):
        ``Y(q, l_v)`` and ``(Y(q, l_v) - Y(q, l_k))`` combined with ``weights_k``, (N, 1, ...)."""
        Ys, adds = [], []
        for lv in self._lv_diff if every else self._lv_ends:
            Y, dY = self._diff(coefficients, tables, N, lv)
            Ys.append(Y)
            adds.append(combine(dY, weights_k))
        return Ys, adds

    # --- the interval face (`certify.model.enclosures.Enclosures`) ----------------------------------------
    def M(self, qlo, qhi, vertices=None) -> ival.Interval:
        """``M(q; pi_v)`` (N, V, n, n) over boxes of the inertial joints; at ``vertices`` (N, W) of M's vertex
        axis (each box its own) when given, (N, W, n, n)."""
        if self.length_vertices:
            C, S = angle_tables(q_list(qlo, qhi, self._inertial, self.n), IV)
            if vertices is not None:
                b, j, lengths = self._rows(vertices, self.pv.pi.shape[0], every=True)
                Y = _arr(M_coefficients(C, S, [d.v for d in lengths], IV), (len(qlo),))
                return combine_sel(_one(Y), self.pv.pi[j]) + self._lv_shift_stack[b[:, None], j]
            Ys = [_arr(M_coefficients(C, S, [d.v for d in lv], IV), (len(qlo),)) for lv in self._lv_diff]
            return _assemble(Ys, None, self.pv.pi, self._lv_shift, vertices)
        return _assemble([self.M_Y(qlo, qhi, self._inertial)], None, self.pv.pi, None, vertices)

    def M_u(self, qlo, qhi, vertices=None) -> ival.Interval:
        """``M(q, theta_v) - M_k(q)`` (N, V, n, n), or at ``vertices`` (N, W) as `M`."""
        dims = self._inertial
        if self.lengths_exact:
            Mu = _assemble([self.M_Y(qlo, qhi, dims)], None, self.dpi, None, vertices)
            return Mu if self._ulp is None else Mu + self._ulp["M"]
        tables = angle_tables(q_list(qlo, qhi, dims, self.n), IV)
        if vertices is not None:
            b, j, lengths = self._rows(vertices, self.dpi.shape[0], every=True)
            Y, dY = self._diff(M_coefficients, tables, len(qlo), lengths)
            return (combine_sel(_one(Y), self.dpi[j]) + combine(dY, self.pi_k)
                    + self._lv_shift_stack[b[:, None], j])
        Ys, adds = self._blocks(M_coefficients, tables, len(qlo), self.pi_k, every=True)
        return _assemble(Ys, adds, self.dpi, self._lv_shift, vertices)

    def Vm_u_coefficients(self, qlo, qhi, vertices=None):
        """Christoffel coefficients (opaque, for `Vm_u_at`): with exact lengths those of the true lengths and
        the one-ulp term (None without one); else per end vertex of the lengths, those of ``Y(q, l_v)`` and
        of ``Y(q, l_v) - Y(q, l_k)`` (linear in dM: the difference's symbols are its own)."""
        dims = self._inertial
        if self.lengths_exact:
            return self.Vm_Y(qlo, qhi, dims), None if self._ulp is None else self._ulp["c"]
        tables = angle_tables(q_list(qlo, qhi, dims, self.n), IV)
        if vertices is not None:  # each box at its own length vertex: (coefficients, change, rows j)
            _, j, lengths = self._rows(vertices, self.dpi_vm.shape[0], every=False)
            dY, ddY = self._diff(dM_coefficients, tables, len(qlo), lengths)
            return _RowCoefficients(christoffel(dY), christoffel(ddY), j)
        out = []
        for lv in self._lv_ends:
            dY, ddY = self._diff(dM_coefficients, tables, len(qlo), lv)
            out.append((christoffel(dY), christoffel(ddY)))
        return out

    def Vm_u_at(self, c, X: np.ndarray, vertices=None) -> ival.Interval:
        """``Vm_u(q, x_j)`` at corner directions X (N, K, n): (N, V, K, n, n), or at ``vertices`` (N, W) of
        Vm's vertex axis, (N, W, K, n, n)."""
        full = lambda cc, w: vm_at(cc, w, X)  # noqa: E731
        sel = lambda cc, w: vm_at_sel(cc, w, X)  # noqa: E731
        if isinstance(c, _RowCoefficients):  # each box at its own length vertex
            return vm_at_sel(_one(c.true), self.dpi_vm[c.j], X) + vm_at(c.change, self.pi_k, X)
        if isinstance(c, list):  # one pair per end vertex of the lengths, vertex-major
            adds = [vm_at(cd, self.pi_k, X) for _, cd in c]
            return _assemble([ct for ct, _ in c], adds, self.dpi_vm, None, vertices, full, sel)
        A = _assemble([c[0]], None, self.dpi_vm, None, vertices, full, sel)
        return A if c[1] is None else A + vm_at(c[1], self.pi_k, X)

    def G_u(self, qlo, qhi, vertices=None) -> ival.Interval:
        """``G(q, theta_v) - G_k(q)`` (N, V, n) over boxes of the gravity joints, or at ``vertices`` (N, W) of
        G's vertex axis."""
        return self._gravity_part(G_coefficients, self.G_Y, "G", qlo, qhi, vertices)

    def dG_u(self, qlo, qhi, vertices=None) -> ival.Interval:
        """``dG/dq (q, theta_v) - dG_k/dq (q)`` (N, V, n, n), or at ``vertices`` as `G_u`."""
        return self._gravity_part(dG_coefficients, self.dG_Y, "dG", qlo, qhi, vertices)

    def _gravity_part(self, coefficients, exact_Y, ulp: str, qlo, qhi, vertices) -> ival.Interval:
        dims = self._gravity
        if self.lengths_exact:
            x = _assemble([exact_Y(qlo, qhi, dims)], None, self.dgpi, None, vertices)
            return x if self._ulp is None else x + self._ulp[ulp]
        tables = absolute_tables(q_list(qlo, qhi, dims, self.n), IV)
        if vertices is not None:
            _, j, lengths = self._rows(vertices, self.dgpi.shape[0], every=False)
            Y, dY = self._diff(coefficients, tables, len(qlo), lengths)
            return combine_sel(_one(Y), self.dgpi[j]) + combine(dY, self.gpi_k)
        Ys, adds = self._blocks(coefficients, tables, len(qlo), self.gpi_k, every=False)
        return _assemble(Ys, adds, self.dgpi, None, vertices)

    @property
    def vertex_blocks(self) -> dict[str, int]:
        """How many length vertices each axis is made of (equal contiguous blocks, one each)."""
        lam, ends = max(1, len(self._lv_diff)), max(1, len(self._lv_ends))
        return {"M": lam, "Vm": ends, "G": ends}

    @property
    def vertex_counts(self) -> dict[str, int]:
        """The length of each quantity's vertex axis: M (and M_u), Vm, G (and dG)."""
        lam, ends = max(1, len(self._lv_diff)), max(1, len(self._lv_ends))
        return {"M": self.pv.pi.shape[0] * lam, "Vm": self.dpi_vm.shape[0] * ends,
                "G": self.dgpi.shape[0] * ends}

    def M_k(self, qlo, qhi) -> ival.Interval:
        """``M(q, theta_k)`` (N, 1, n, n): the controller's lengths and pi_k."""
        return combine(self.M_Y(qlo, qhi, self._inertial, self.lengths_k), self.pi_k)

    def Vm_k_coefficients(self, qlo, qhi) -> ival.Interval:
        return self.Vm_Y(qlo, qhi, self._inertial, self.lengths_k)

    def Vm_k_at(self, c: ival.Interval, X: np.ndarray) -> ival.Interval:
        """``Vm_k(q, x_j)`` at corner directions X (N, K, n): (N, 1, K, n, n)."""
        return vm_at(c, self.pi_k, X)

    def G_k(self, qlo, qhi) -> ival.Interval:
        """``G(q, theta_k)`` (N, 1, n)."""
        return combine(self.G_Y(qlo, qhi, self._gravity, kinematic=self.lengths_k), self.gpi_k)

    def tight_forms(self) -> TrigForms | None:
        """The trigonometric forms (`certify.model.planar.trig`) when n > 1 and Y's lengths are exact or at
        their vertices, built on the first call."""
        if not ((self.lengths_exact or self.length_vertices) and self.n > 1):
            return None
        if self._tight is None:
            from .trig import TrigForms

            self._tight = TrigForms(self)
        return self._tight
