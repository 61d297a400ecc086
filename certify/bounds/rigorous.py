"""Rigorous constants: enclosures valid in exact arithmetic over the whole operating set (MATH.md section 2).

How each bound is proven (every step outward-rounded, `ival`):

* Parameters. With exact link lengths the dynamics are linear in ``pi_i = (m, m cx, m cy, I + m |c|^2)``
  per link (`certify.bounds.regressor`), and G also in gravity g. Every constant is a norm or an extreme
  eigenvalue of such a linear (in g and pi separately) matrix, hence convex (lambda_min: concave) in each
  parameter group, so its extreme over the parameter box is attained at a vertex of a box containing the
  image of the parameter box: the vertices of (m, I) when the centre of mass is exact (the map is affine),
  of the interval hull of pi otherwise, times the ends of the payload mass and of g. Decimal ends are
  enclosed outward.
* Uncertain link lengths (MATH.md section 8.1). The controller uses the nominal lengths l_k, so an unknown
  part is ``Y(q, l) pi - Y(q, l_k) pi_k = Y(q, l) (pi - pi_k) + (Y(q, l) - Y(q, l_k)) pi_k``: the first term
  as for exact lengths (Y over the lengths' interval), the second from `_Diff`, which carries through the
  regressor the exact identity ``x y - x_k y_k = (x - x_k) y + x_k (y - y_k)``. That enclosure of
  ``Y(q, l) - Y(q, l_k)`` is linear in ``l - l_k`` (it vanishes as the lengths' box shrinks to l_k and its
  q-dependence stays correlated), where subtracting two enclosures would keep the width of both. For fixed
  q and l the unknown part is still affine in pi, so the vertex argument above holds unchanged; l_n enters
  only pi (the payload term ``mp (1, l_n, 0, l_n^2)``, built with l_n's interval), l_1..l_(n-1) only Y.
  Lengths are not split: the bounds are looser than for exact lengths. An exact length is the same number
  for the plant and the controller; when l_1..l_(n-1) are exact, the exact-length path runs unchanged.
* Joint angles. Branch and bound over boxes of the angles the quantity depends on (q_1 never for M, Vm),
  evaluating the regressor in interval arithmetic in relative-angle form.
* Directions (c_u, c'_u). Unit vectors are covered by the faces of the cube: on a face patch F,
  ``v = x / ||x||`` with x in F, and ``1/||x|| <= s`` (s from the patch's nearest point to 0); since
  ``||Vm_u(q, v)||`` is convex and 1-homogeneous in v, it is at most ``s max_corners ||Vm_u(q, x_j)||``;
  ``||Vm_u(q, v) v||`` is convex in each argument of ``(x, y) -> ||Vm_u(q, x) y||`` so at most
  ``s^2 max_{j,k} ||Vm_u(q, x_j) x_k||``. Patches are split like joint boxes.
  Since ``||Vm_u(q, v) v|| <= ||Vm_u(q, v)||``, c_u's bound bounds c'_u too; c'_u is searched only when
  that one misses its tolerance.
* Matrices. `certify.bounds.verified`: Weyl's inequality around a verified midpoint spectrum.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import ClassVar
from fractions import Fraction

import ival
import numpy as np

from ..errors import InternalError
from ..model.planar import PlanarArm
from ..model.trajectory import DesiredTrajectory
from ..spec.types import PointToPoint, Sinusoid, Spec, TrajectoryBounds
from ..workers import can_fork, fork_pool
from .branch_and_bound import BBResult, below_floor, maximize_bound
from .constants import Bound, Constants
from .operating_set import OperatingSet
from .regressor import (
    Backend,
    G_coefficients,
    M_coefficients,
    absolute_tables,
    angle_tables,
    dG_coefficients,
    dM_coefficients,
)
from .verified import cholesky_ok, lambda_bounds, norm_upper, point, sym_norm_upper, vector_norm_upper

__all__ = ["BBSettings", "rigorous_constants", "ParameterVertices", "parameter_vertices", "up"]

Progress = Callable[[str], None]
IV = Backend(ival.cos, ival.sin, lambda x: ival.Interval(float(x), float(x)))


@dataclass(frozen=True)
class BBSettings:
    """How each constant's branch and bound runs.

    tol : the relative gap ``bound / sampled - 1`` at which a search stops.
    max_boxes : THE budget, in boxes evaluated per constant: the search and so the certificate depend on the
        spec and these settings only, never on the machine's speed or load (the CLI's ``--budget``).
        Measured at tol 0.01 (benchmarks/constants_table.py), the shipped problems need at most 37,563 boxes
        (planar3-coulomb's c_u; every other constant at most 6,012): the default is over twice that. A box
        costs what its arm makes it cost (two worker processes): planar3's c_u takes 18 s for its 37,563 boxes
        (0.5 ms each), so a 3-link search that does not converge stops after about 40 s; a 4-link c_u box
        costs about 20 ms (20,000 boxes in 410 s), so a 4-link c_u runs about 25 minutes at the default.
    max_seconds : a safety cap on wall-clock time per constant, above what the default budget takes on arms of
        up to 4 links; when it fires the constant's method says so (its bound then depends on the machine).
    batch : boxes split per step; workers : processes evaluating each batch (results do not depend on it).
    floor : the sampled-floor tripwire (an InternalError when a bound comes out below its sampled value);
        tests switch it off to check that the enclosures are sound without it.
    """

    tol: float = 0.01
    max_boxes: int = 80_000
    max_seconds: float = 3600.0
    batch: int = 256
    workers: int = 2
    floor: bool = True

    # Arms of 4+ links: a box costs ~40 times a 3-link one, so the default budget is a twentieth, which keeps
    # such a run near the minutes a 3-link arm takes (the enclosures do not converge there yet either way)
    MANY_LINKS: ClassVar[int] = 4
    MANY_LINKS_BOXES: ClassVar[int] = 4_000

    @classmethod
    def default_for(cls, n_links: int, **settings) -> BBSettings:
        """The default budget for an arm of ``n_links`` links (the CLI's ``--budget`` when not given)."""
        boxes = cls.MANY_LINKS_BOXES if n_links >= cls.MANY_LINKS else cls.max_boxes
        return cls(max_boxes=boxes, **settings)


# what a constant's method says about why its search stopped (no wall-clock figure: it is a certificate field)
_STOPPED_NOTE = {
    "tolerance": "",
    "budget": " (budget spent before the tolerance)",
    "nothing to split": " (nothing to split: the tolerance is out of reach)",
    "time cap": " (safety time cap fired: this bound depends on the machine's speed)",
}


@dataclass(frozen=True)
class _Job:
    """One constant's branch and bound: ``sup sign * evaluate`` over the starting boxes."""

    name: str
    evaluate: Callable
    lo: np.ndarray
    hi: np.ndarray
    tags: object
    sampled: Bound
    sign: float
    settings: BBSettings
    progress: Callable[[str], None] | None = None

    def __call__(self, cap: float = np.inf) -> BBResult:
        """The search; ``cap`` is an upper bound already proven by other means (c'_u <= c_u), kept if
        smaller, and no search runs when it already meets the tolerance. Batches are evaluated in
        ``settings.workers`` forked processes."""
        st = self.settings
        s0 = self.sampled.sampled
        s = self.sign * s0
        if st.floor and below_floor(cap, s):
            raise InternalError(
                f"soundness check failed: {self.name}'s cap {cap!r} below the sampled value {s!r}"
            )
        if cap <= s + st.tol * abs(s) + 1e-12:
            return BBResult(cap, 0, "tolerance", 0.0)
        if self.progress is not None:
            self.progress(f"rigorous: {self.name}")
        report = None
        if self.progress is not None:
            def report(boxes: int, bound: float, seconds: float) -> None:
                gap = (self.sign * bound / s0 - 1) * self.sign * 100 if s0 else 0.0
                self.progress(f"rigorous: {self.name}: gap {gap:.3g} % after {boxes} boxes, {seconds:.0f} s "
                              f"(target {st.tol * 100:.3g} %, budget {st.max_boxes} boxes)")
        with _ForkedEvaluate(lambda lo, hi, t: self.sign * self.evaluate(lo, hi, t), st.workers) as f:
            res = maximize_bound(
                f, self.lo, self.hi, self.tags, self.sign * s0,
                tol=st.tol, max_boxes=st.max_boxes, max_seconds=st.max_seconds, batch=st.batch,
                floor=st.floor, report=report,
            )
        return res if cap >= res.bound else replace(res, bound=cap)


_EVALUATE: list[Callable] = []  # read by forked workers (closures cannot be pickled, but fork inherits them)


def _evaluate_chunk(lo: np.ndarray, hi: np.ndarray, tags: np.ndarray) -> np.ndarray:
    return np.asarray(_EVALUATE[-1](lo, hi, tags), float)


class _ForkedEvaluate:
    """``evaluate`` over row chunks in forked worker processes (Linux), so that one branch-and-bound search
    uses every core with the work split evenly; in-process for small batches, one worker, or no fork."""

    MIN_ROWS = 64  # below this per worker, the round trip costs more than it saves

    def __init__(self, evaluate: Callable, workers: int):
        self.evaluate, self.workers, self.pool = evaluate, workers, None

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        if self.pool is not None:
            self.pool.terminate()
            self.pool.join()
            _EVALUATE.pop()
            self.pool = None

    def __call__(self, lo: np.ndarray, hi: np.ndarray, tags: np.ndarray) -> np.ndarray:
        if self.workers <= 1 or len(lo) < 2 * self.MIN_ROWS or not can_fork():
            return self.evaluate(lo, hi, tags)
        if self.pool is None:  # started on the first large batch: most searches never need one
            _EVALUATE.append(self.evaluate)
            self.pool = fork_pool(self.workers)
        parts = np.array_split(np.arange(len(lo)), self.workers)
        out = self.pool.starmap(_evaluate_chunk, [(lo[i], hi[i], tags[i]) for i in parts])
        return np.concatenate(out)


def up(x: float | Fraction) -> float:
    """The smallest double >= x (x a decimal's exact value or a double)."""
    f = float(x)
    return f if Fraction(f) >= Fraction(x) else math.nextafter(f, math.inf)


def _enc(x: Fraction | float) -> ival.Interval:
    return ival.Interval(x, x) if isinstance(x, Fraction) else ival.Interval(float(x), float(x))


def _ends(lo: Fraction, hi: Fraction) -> list[Fraction]:
    return [lo] if lo == hi else [lo, hi]


@dataclass(frozen=True)
class ParameterVertices:
    """Vertices of a box containing the parameters' image: ``pi (V, n, 4)`` and ``g (V,)`` as intervals
    (each a point up to the outward rounding of a decimal), and the nominal ``pi_k (n, 4)``, ``g_k``."""

    pi: ival.Interval
    g: ival.Interval
    pi_k: ival.Interval
    g_k: ival.Interval
    lengths: list[ival.Interval]
    lengths_exact: bool


def _stack(items: list[ival.Interval], shape: tuple) -> ival.Interval:
    lo = np.stack([np.broadcast_to(np.asarray(x.inf, float), shape) for x in items])
    hi = np.stack([np.broadcast_to(np.asarray(x.sup, float), shape) for x in items])
    return ival.Interval(lo, hi)


def parameter_vertices(arm: PlanarArm) -> ParameterVertices:
    """The vertex set of the module docstring, built from the exact decimal ends of the spec."""
    b, n = arm.box, arm.n
    lo, hi = b.lo_exact, b.hi_exact

    def rng(k: int) -> tuple[Fraction, Fraction]:
        return lo[k], hi[k]

    idx = lambda sl, i: np.arange(b.size)[sl][i]  # noqa: E731
    lengths = [ival.Interval(rng(idx(b.length, i))[0], rng(idx(b.length, i))[1]) for i in range(n)]
    exact_len = all(lo[idx(b.length, i)] == hi[idx(b.length, i)] for i in range(n))
    groups: list[list[list[ival.Interval]]] = []  # per link: list of candidate (m, hx, hy, J)
    for i in range(n):
        m, cx, cy, I = (rng(idx(s, i)) for s in (b.mass, b.com_x, b.com_y, b.inertia))
        cands = []
        if cx[0] == cx[1] and cy[0] == cy[1]:  # affine in (m, I): enumerate their ends
            ecx, ecy = _enc(cx[0]), _enc(cy[0])
            for mm in _ends(*m):
                for ii in _ends(*I):
                    em = _enc(mm)
                    cands.append([em, em * ecx, em * ecy, _enc(ii) + em * (ival.sqr(ecx) + ival.sqr(ecy))])
        else:  # interval hull of pi over the box, then its corners
            em, ecx, ecy, eI = (ival.Interval(*r) for r in (m, cx, cy, I))
            hull = [em, em * ecx, em * ecy, eI + em * (ival.sqr(ecx) + ival.sqr(ecy))]
            choices = [[h] if h.inf == h.sup else [_enc(h.inf), _enc(h.sup)] for h in hull]
            cands = [list(c) for c in itertools.product(*choices)]
        groups.append(cands)
    payload = _ends(*rng(b.payload))
    grav = _ends(*rng(b.gravity))
    zero = _enc(0.0)
    pis, gs = [], []
    ln = lengths[-1]
    for combo in itertools.product(*groups):
        for mp in payload:
            emp = _enc(mp)
            links = [list(c) for c in combo]
            links[-1] = [links[-1][0] + emp, links[-1][1] + emp * ln, links[-1][2] + zero,
                         links[-1][3] + emp * ival.sqr(ln)]
            for g in grav:
                pis.append(links)
                gs.append(_enc(g))
    V = len(pis)
    pi = ival.Interval(
        np.array([[[float(x.inf) for x in link] for link in v] for v in pis]).reshape(V, n, 4),
        np.array([[[float(x.sup) for x in link] for link in v] for v in pis]).reshape(V, n, 4),
    )
    g = ival.Interval(np.array([x.inf for x in gs], float), np.array([x.sup for x in gs], float))
    # the controller's nominal: exact doubles
    th = arm.theta_k
    pk = []
    for i in range(n):
        em, ecx, ecy, eI = (_enc(th[idx(s, i)]) for s in (b.mass, b.com_x, b.com_y, b.inertia))
        pk.append([em, em * ecx, em * ecy, eI + em * (ival.sqr(ecx) + ival.sqr(ecy))])
    emp, lk = _enc(th[b.payload]), _enc(b.nominal[idx(b.length, n - 1)])
    pk[-1] = [pk[-1][0] + emp, pk[-1][1] + emp * lk, pk[-1][2], pk[-1][3] + emp * ival.sqr(lk)]
    pi_k = ival.Interval(np.array([[float(x.inf) for x in r] for r in pk]), np.array([[float(x.sup) for x in r] for r in pk]))
    return ParameterVertices(pi, g, pi_k, _enc(th[b.gravity]), lengths, exact_len)


# ---- interval regressors over batches of joint boxes ------------------------------------------------------


def _q_list(qlo: np.ndarray, qhi: np.ndarray, dims: list[int], n: int, fixed: np.ndarray | None = None):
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


def _lengths_for(pv: ParameterVertices, N: int, kinematic: list[ival.Interval] | None = None):
    """Link lengths as scalar intervals: products of lengths then cost nothing per box."""
    L = kinematic if kinematic is not None else pv.lengths
    return [ival.Interval(float(L[i].inf), float(L[i].sup)) for i in range(len(L))]


def _arr(nested, shape: tuple) -> ival.Interval:
    """Nested lists of interval arrays (N,) -> one Interval of shape (N, *nested dims)."""

    def walk(x):
        if isinstance(x, list):
            parts = [walk(e) for e in x]
            return np.stack([p[0] for p in parts], -1), np.stack([p[1] for p in parts], -1)
        return np.broadcast_to(np.asarray(x.inf, float), shape), np.broadcast_to(np.asarray(x.sup, float), shape)

    lo, hi = walk(nested)
    # walk stacks innermost last: reverse the nesting order into (N, outer..., inner)
    nd = lo.ndim
    perm = [0] + list(range(nd - 1, 0, -1))
    return ival.Interval(np.transpose(lo, perm), np.transpose(hi, perm))


def _combine(Y: ival.Interval, w: ival.Interval) -> ival.Interval:
    """``sum_{i,p} w[v, i, p] Y[N, i, p, ...]`` -> (N, V, ...)."""
    n_links, n_p = Y.shape[1], Y.shape[2]
    extra = Y.shape[3:]
    acc = None
    for i in range(n_links):
        for p in range(n_p):
            wi = w[:, i, p]
            term = Y[:, None, i, p] * wi[(None, slice(None)) + (None,) * len(extra)]
            acc = term if acc is None else acc + term
    return acc


def _christoffel(dY: ival.Interval) -> ival.Interval:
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


class _Diff:
    """A regressor entry at the true lengths together with its change from the controller's lengths.

    ``v`` encloses x(q, l) (evaluated over the lengths' interval, the very operations of the exact path),
    ``k`` encloses x(q, l_k), ``d`` encloses ``x(q, l) - x(q, l_k)`` (None: exactly zero). Products use
    ``x y - x_k y_k = (x - x_k) y + x_k (y - y_k)``, exact in real arithmetic, so ``d`` is as wide as the
    lengths' deviation makes it, not as wide as the two enclosures x(q, l), x(q, l_k) put together.
    """

    __slots__ = ("v", "k", "d")

    def __init__(self, v, k, d):
        self.v, self.k, self.d = v, k, d

    def __add__(self, o: _Diff) -> _Diff:
        d = o.d if self.d is None else (self.d if o.d is None else self.d + o.d)
        return _Diff(self.v + o.v, self.k + o.k, d)

    def __sub__(self, o: _Diff) -> _Diff:
        if self.d is None:
            d = None if o.d is None else _ZERO - o.d
        else:
            d = self.d if o.d is None else self.d - o.d
        return _Diff(self.v - o.v, self.k - o.k, d)

    def __mul__(self, o: _Diff) -> _Diff:
        d = None if self.d is None else self.d * o.v
        if o.d is not None:
            d = self.k * o.d if d is None else d + self.k * o.d
        return _Diff(self.v * o.v, self.k * o.k, d)


_ZERO = ival.Interval(0.0, 0.0)
DIFF = Backend(None, None, lambda x: _Diff(IV.const(x), IV.const(x), None))


def _diff_tables(tables):
    """Angle tables (nested lists of intervals) as `_Diff` entries: they do not depend on the lengths."""
    if isinstance(tables, list):
        return [_diff_tables(t) for t in tables]
    return _Diff(tables, tables, None)


def _part(nested, which: str):
    """``v`` or ``d`` of nested lists of `_Diff` (a missing difference is an exact zero)."""
    if isinstance(nested, list):
        return [_part(x, which) for x in nested]
    x = getattr(nested, which)
    return _ZERO if x is None else x


class IntervalArm:
    """Interval enclosures of the arm's regressors over batches of joint boxes."""

    def __init__(self, arm: PlanarArm):
        self.arm = arm
        self.n = arm.n
        self.pv = parameter_vertices(arm)
        pv = self.pv
        self.dpi = pv.pi - pv.pi_k[None]  # (V, n, 4): pi_v - pi_k
        # G uses g * (m, hx, hy): w_v = g_v pi_v - g_k pi_k
        self.dgpi = pv.g[:, None, None] * pv.pi[:, :, :3] - pv.g_k * pv.pi_k[None, :, :3]
        self.gpi_k = pv.g_k * pv.pi_k[None, :, :3]
        # the controller's kinematics: nominal lengths (exact doubles)
        b = arm.box
        self.lengths_k = [_enc(arm.theta_k[np.arange(b.size)[b.length][i]]) for i in range(self.n)]
        self.pi_k = ival.Interval(pv.pi_k.inf[None], pv.pi_k.sup[None])  # (1, n, 4)
        # uncertain lengths: the true length (its interval), the controller's, and l - l_k (None when exact)
        true = _lengths_for(pv, 0)
        self.lengths_diff = [
            _Diff(true[i], self.lengths_k[i], None if exact else true[i] - self.lengths_k[i])
            for i, exact in enumerate(
                b.lo_exact[j] == b.hi_exact[j] for j in np.arange(b.size)[b.length]
            )
        ]
        # Y uses l_1..l_(n-1) only (l_n enters pi, through the payload): the exact-length path applies when
        # those are exact
        self.lengths_exact = all(x.d is None for x in self.lengths_diff[:-1])

    def M_Y(self, qlo, qhi, dims, kinematic=None) -> ival.Interval:
        N = len(qlo)
        q = _q_list(qlo, qhi, dims, self.n)
        C, S = angle_tables(q, IV)
        Y = M_coefficients(C, S, _lengths_for(self.pv, N, kinematic), IV)
        return _arr(Y, (N,))  # (N, n, 4, n, n)

    def Vm_Y(self, qlo, qhi, dims, kinematic=None) -> ival.Interval:
        """Christoffel coefficients ``c[N, link, p, i, j, k]``."""
        N = len(qlo)
        q = _q_list(qlo, qhi, dims, self.n)
        C, S = angle_tables(q, IV)
        dY = _arr(dM_coefficients(C, S, _lengths_for(self.pv, N, kinematic), IV), (N,))  # (N, n, 4, j, k, l)
        return _christoffel(dY)

    def G_Y(self, qlo, qhi, dims, fixed=None, kinematic=None) -> ival.Interval:
        N = len(qlo)
        q = _q_list(qlo, qhi, dims, self.n, fixed)
        cs, ss = absolute_tables(q, IV)
        return _arr(G_coefficients(cs, ss, _lengths_for(self.pv, N, kinematic), IV), (N,))  # (N, n, 3, n)

    def dG_Y(self, qlo, qhi, dims, kinematic=None) -> ival.Interval:
        N = len(qlo)
        q = _q_list(qlo, qhi, dims, self.n)
        cs, ss = absolute_tables(q, IV)
        return _arr(dG_coefficients(cs, ss, _lengths_for(self.pv, N, kinematic), IV), (N,))  # (N, n, 3, n, n)

    # the unknown parts, ``Y(q, l) pi - Y(q, l_k) pi_k`` (module docstring): per box and parameter vertex

    def _diff(self, coefficients, tables, N: int) -> tuple[ival.Interval, ival.Interval]:
        """``Y(q, l)`` and an enclosure of ``Y(q, l) - Y(q, l_k)`` over the lengths' box, as `_arr` arrays."""
        Y = coefficients(*_diff_tables(list(tables)), self.lengths_diff, DIFF)
        return _arr(_part(Y, "v"), (N,)), _arr(_part(Y, "d"), (N,))

    def M_u(self, qlo, qhi, dims) -> ival.Interval:
        """``M(q, theta_v) - M_k(q)`` (N, V, n, n)."""
        if self.lengths_exact:
            return _combine(self.M_Y(qlo, qhi, dims), self.dpi)
        q = _q_list(qlo, qhi, dims, self.n)
        Y, dY = self._diff(M_coefficients, angle_tables(q, IV), len(qlo))
        return _combine(Y, self.dpi) + _combine(dY, self.pi_k)

    def Vm_u_coefficients(self, qlo, qhi, dims) -> tuple[ival.Interval, ival.Interval | None]:
        """Christoffel coefficients of the true lengths and of their change from l_k (None when exact):
        `vm_u_at` combines them."""
        if self.lengths_exact:
            return self.Vm_Y(qlo, qhi, dims), None
        q = _q_list(qlo, qhi, dims, self.n)
        dY, ddY = self._diff(dM_coefficients, angle_tables(q, IV), len(qlo))
        return _christoffel(dY), _christoffel(ddY)  # linear in dM: the difference's symbols are its own

    def vm_u_at(self, c: tuple[ival.Interval, ival.Interval | None], X: np.ndarray) -> ival.Interval:
        """``Vm_u(q, x_j)`` at corner directions X (N, K, n): (N, V, K, n, n)."""
        A = _vm_at(c[0], self.dpi, X)
        return A if c[1] is None else A + _vm_at(c[1], self.pi_k, X)

    def G_u(self, qlo, qhi, dims, fixed=None) -> ival.Interval:
        """``G(q, theta_v) - G_k(q)`` (N, V, n)."""
        if self.lengths_exact:
            return _combine(self.G_Y(qlo, qhi, dims, fixed), self.dgpi)
        q = _q_list(qlo, qhi, dims, self.n, fixed)
        Y, dY = self._diff(G_coefficients, absolute_tables(q, IV), len(qlo))
        return _combine(Y, self.dgpi) + _combine(dY, self.gpi_k)

    def dG_u(self, qlo, qhi, dims) -> ival.Interval:
        """``dG/dq (q, theta_v) - dG_k/dq (q)`` (N, V, n, n)."""
        if self.lengths_exact:
            return _combine(self.dG_Y(qlo, qhi, dims), self.dgpi)
        q = _q_list(qlo, qhi, dims, self.n)
        Y, dY = self._diff(dG_coefficients, absolute_tables(q, IV), len(qlo))
        return _combine(Y, self.dgpi) + _combine(dY, self.gpi_k)


# ---- cube-face direction patches ----------------------------------------------------------------------------


def _face_corners(plo: np.ndarray, phi: np.ndarray, face: np.ndarray, n: int):
    """Corner directions x_j (N, 2^(n-1), n) of face patches and the scale s >= 1/min ||x|| (N,)."""
    N = len(plo)
    m = n - 1
    corners = np.array(list(itertools.product([0, 1], repeat=m)), float).reshape(2**m, m)  # 1 x 0 when n = 1
    X = np.zeros((N, len(corners), n))
    coords = plo[:, None, :] + corners[None] * (phi - plo)[:, None, :]
    for r in range(N):
        others = [k for k in range(n) if k != face[r]]
        X[r, :, face[r]] = 1.0
        X[r][:, others] = coords[r]
    near = np.where((plo <= 0) & (phi >= 0), 0.0, np.minimum(np.abs(plo), np.abs(phi)))
    sq = point(np.ones(N))
    for k in range(m):
        sq = sq + ival.sqr(point(near[:, k]))
    s = (point(np.ones(N)) / ival.sqrt(sq)).sup
    return X, s


def _corner_norm_lower(X: np.ndarray) -> np.ndarray:
    """Lower bounds of ||x_j|| for corner directions X (N, K, n)."""
    sq = ival.sqr(point(X[..., 0]))
    for k in range(1, X.shape[-1]):
        sq = sq + ival.sqr(point(X[..., k]))
    return ival.sqrt(sq).inf


def _jensen(plo: np.ndarray, phi: np.ndarray) -> np.ndarray:
    """Upper bound of ``sum_j lam_j ||x_j|| / ||sum_j lam_j x_j||`` over a face patch: the norm's Hessian is
    at most 1/||x|| on the patch, so the Jensen gap is at most diam^2 / (2 min ||x||), giving
    ``1 + diam^2 / (2 min ||x||^2)`` (second order in the patch size)."""
    N, m = plo.shape
    diam2 = point(np.zeros(N))
    for k in range(m):
        diam2 = diam2 + ival.sqr(point(phi[:, k]) - point(plo[:, k]))
    near = np.where((plo <= 0) & (phi >= 0), 0.0, np.minimum(np.abs(plo), np.abs(phi)))
    min2 = point(np.ones(N))
    for k in range(m):
        min2 = min2 + ival.sqr(point(near[:, k]))
    return (1.0 + diam2 / (2.0 * min2)).sup


def _vm_at(c: ival.Interval, w: ival.Interval, X: np.ndarray) -> ival.Interval:
    """``Vm(x)_kj = sum_{link,p} w[v,link,p] sum_i c[N,link,p,i,j,k] x_i`` -> (N, V, corners, k, j)."""
    n = c.shape[3]
    acc = None
    for i in range(n):
        xi = point(X[:, :, i])  # (N, K)
        ci = c[:, :, :, i]  # (N, link, p, j, k)
        # combine parameters first: (N, V, j, k)
        cv = _combine(ci, w)
        term = cv[:, :, None] * xi[:, None, :, None, None]  # (N, V, K, j, k)
        acc = term if acc is None else acc + term
    # transpose (j, k) -> (k, j)
    return ival.Interval(np.swapaxes(acc.inf, -1, -2), np.swapaxes(acc.sup, -1, -2))


def _matvec(A: ival.Interval, X: np.ndarray) -> list[ival.Interval]:
    """``A[N, V, Kj, r, c] x[N, Kk, c]`` -> list over r of (N, V, Kj, Kk)."""
    n = A.shape[-1]
    out = []
    for r in range(A.shape[-2]):
        acc = None
        for cidx in range(n):
            term = A[:, :, :, None, r, cidx] * point(X[:, None, None, :, cidx])
            acc = term if acc is None else acc + term
        out.append(acc)
    return out


# ---- the constants -------------------------------------------------------------------------------------------


def _absmax(x: ival.Interval) -> np.ndarray:
    return np.maximum(np.abs(x.inf), np.abs(x.sup))


def _flat_max(x: np.ndarray) -> np.ndarray:
    return x.reshape(len(x), -1).max(axis=1)


def rigorous_constants(
    spec: Spec,
    arm: PlanarArm,
    trajectory: DesiredTrajectory,
    opset: OperatingSet,
    sampled: Constants,
    *,
    settings: BBSettings = BBSettings(),
    progress: Progress | None = None,
) -> tuple[Constants, dict[str, BBResult]]:
    """Replace every constant's ``bound`` by a rigorous enclosure (keeping ``sampled``); returns the
    branch-and-bound statistics per constant too."""
    say = progress or (lambda _m: None)
    ia = IntervalArm(arm)
    n = arm.n
    jb = opset.joint_box
    stats: dict[str, BBResult] = {}
    rest = list(range(1, n))

    def finish(job: _Job, res: BBResult, capped_by: str = "") -> Bound:
        stats[job.name] = res
        value = job.sign * res.bound
        s_val = job.sampled.sampled
        gap = (value / s_val - 1) * job.sign if s_val != 0 else 0.0
        if capped_by and res.boxes == 0:  # the cap met the tolerance: no search ran
            return Bound(s_val, value, True, f"{capped_by}, gap {gap * 100:.3g} %", job.sampled.argmax,
                         job.sampled.evaluations)
        how = (
            f"interval branch and bound: {res.boxes} boxes, gap {gap * 100:.3g} %"
            + _STOPPED_NOTE[res.stopped]
            + ("" if ia.lengths_exact else "; uncertain lengths enclosed, not split")
        )
        return Bound(s_val, value, True, how, job.sampled.argmax, job.sampled.evaluations + res.boxes)

    def run(name: str, evaluate, dims_lo, dims_hi, tags, sampled_bound: Bound, sign: float = 1.0) -> Bound:
        job = _Job(name, evaluate, dims_lo, dims_hi, tags, sampled_bound, sign, settings, say)
        return finish(job, job())

    def qbox(dims: list[int]):
        return jb[dims, 0][None, :], jb[dims, 1][None, :]

    # m1, m2, m3 over q_2..q_n (vertex parameters)
    mlo, mhi = qbox(rest)

    def M_at(lo, hi, _t):
        return _combine(ia.M_Y(lo, hi, rest), ia.pv.pi)  # (N, V, n, n)

    def lam(lo, hi, t):
        return lambda_bounds(M_at(lo, hi, t))

    tb = TrigBasisM(ia) if ia.lengths_exact and n > 1 else None

    def m1_eval(lo, hi, t):
        weyl = lam(lo, hi, t)[0]  # (N, V)
        best = weyl if tb is None else np.maximum(weyl, tb.lambda_min_lower(lo, hi, rest))
        return best.min(axis=1)

    m1 = run("m1", m1_eval, mlo, mhi, [0], sampled.m1, sign=-1.0)
    m2 = run("m2", lambda lo, hi, t: _flat_max(lam(lo, hi, t)[1]), mlo, mhi, [0], sampled.m2)
    m3 = run(
        "m3",
        lambda lo, hi, t: _flat_max(sym_norm_upper(ia.M_u(lo, hi, rest))),
        mlo, mhi, [0], sampled.m3,
    )

    # c_u, c'_u over q_2..q_n x cube-face patches
    flo = np.hstack([np.tile(mlo, (n, 1)), -np.ones((n, n - 1))])
    fhi = np.hstack([np.tile(mhi, (n, 1)), np.ones((n, n - 1))])
    faces = np.arange(n)
    nq = len(rest)

    def vm_corners(lo, hi, t):
        c = ia.Vm_u_coefficients(lo[:, :nq], hi[:, :nq], rest)
        X, s = _face_corners(lo[:, nq:], hi[:, nq:], t, n)
        return ia.vm_u_at(c, X), X, s

    tvn = TrigBasisVmNorm(ia, ia.dpi) if ia.lengths_exact and n > 1 else None

    def c_u_eval(lo, hi, t):
        """On a face patch, v = x/||x|| with x = sum_j lam_j x_j: by convexity and 1-homogeneity
        ||Vm_u(v)|| <= (sum_j lam_j ||x_j|| / ||x||) max_j ||Vm_u(x_j)|| / ||x_j||, and the Jensen gap of the
        norm bounds the ratio by 1 + diam^2 / (2 min ||x||^2): second order in the patch size, where the
        plain scale s (1 / min ||x||) is first order away from the face centre."""
        A, X, s = vm_corners(lo, hi, t)
        f = norm_upper(A)  # (N, V, K)
        xl = _corner_norm_lower(X)  # (N, K)
        if tvn is not None:
            # the tight bound only where the cheap one exceeds the best midpoint value of the box: elsewhere
            # the entry cannot be the box's maximum
            approx = np.linalg.norm((A.inf + A.sup) / 2, 2, axis=(-2, -1)) / xl[:, None, :]
            top = (f / xl[:, None, :]) > approx.reshape(len(f), -1).max(axis=1)[:, None, None]
            idx = np.nonzero(top)  # (box, vertex, corner) triples
            if len(idx[0]):
                qlo, qhi = lo[:, :nq], hi[:, :nq]
                bq = tvn.basis(qlo, qhi, rest)
                bflat = [ival.Interval(b.inf[idx[0]], b.sup[idx[0]]) for b in bq]
                qc = (qlo + qhi) / 2
                b0 = tvn.basis(qc, qc, rest)
                b0flat = [ival.Interval(b.inf[idx[0]], b.sup[idx[0]]) for b in b0]
                half = (point(qhi) - point(qc)).sup
                half = np.maximum(half, (point(qc) - point(qlo)).sup)[idx[0]]
                f = f.copy()
                f[idx] = np.minimum(f[idx], tvn.norm_upper(idx[1], X[idx[0], idx[2]], bflat,
                                                           (b0flat, half, tvn.derivative_maps(rest))))
        ratio = (point(f) / point(xl)[:, None, :]).sup  # (N, V, K): f(x_j) / ||x_j||
        tight = (point(_flat_max(ratio)) * point(_jensen(lo[:, nq:], hi[:, nq:]))).sup
        return np.minimum(tight, (point(_flat_max(f)) * point(s)).sup)

    def c_up_eval(lo, hi, t):
        """||Vm_u(v) v|| <= max_{j,k} ||Vm_u(x_j) x_k|| / (||x_j|| ||x_k||) times the squared Jensen factor
        (separate convexity in each argument, 2-homogeneity), or the plain s^2 bound if smaller."""
        A, X, s = vm_corners(lo, hi, t)
        h = vector_norm_upper(_matvec(A, X))  # (N, V, Kj, Kk)
        xl = _corner_norm_lower(X)  # (N, K)
        ratio = (point(h) / (point(xl)[:, None, :, None] * point(xl)[:, None, None, :])).sup
        tight = (point(_flat_max(ratio)) * ival.sqr(point(_jensen(lo[:, nq:], hi[:, nq:])))).sup
        return np.minimum(tight, (point(_flat_max(h)) * ival.sqr(point(s))).sup)

    # the two most expensive searches, each over every core. ||Vm_u(v) v|| <= ||Vm_u(v)|| ||v||, so c_u's
    # bound is one of c'_u too: when it already meets c'_u's tolerance, c'_u needs no search of its own
    job = _Job("c_u", c_u_eval, flo, fhi, faces, sampled.c_u, 1.0, settings, say)
    c_u = finish(job, job())
    job = _Job("c_u_prime", c_up_eval, flo, fhi, faces, sampled.c_u_prime, 1.0, settings, say)
    c_up = finish(job, job(cap=c_u.bound), capped_by="c_u's bound (c'_u <= c_u)")

    # g_u, L_g over all joints
    all_q = list(range(n))
    glo, ghi = qbox(all_q)
    measured = spec.controller.gravity_at_goal == "measured" and trajectory.goal is not None
    goal = trajectory.goal

    def G_u_vec(lo, hi):
        Gv = ia.G_u(lo, hi, all_q)  # (N, V, n)
        if measured:
            one = np.zeros((len(lo), 0))
            Gv = Gv - ia.G_u(one, one, [], fixed=goal)
        return [Gv[..., k] for k in range(n)]

    g_u = run("g_u", lambda lo, hi, t: _flat_max(vector_norm_upper(G_u_vec(lo, hi))), glo, ghi, [0],
              sampled.g_u)
    L_g = run("L_g", lambda lo, hi, t: _flat_max(sym_norm_upper(ia.dG_u(lo, hi, all_q))),
              glo, ghi, [0], sampled.L_g)

    goal_gravity = sampled.goal_gravity
    if goal is not None:
        one = np.zeros((1, 0))
        Gg = ia.G_u(one, one, [], fixed=goal)
        val = float(_flat_max(vector_norm_upper([Gg[..., k] for k in range(n)]))[0])
        goal_gravity = _at_a_point("goal_gravity", val, sampled.goal_gravity,
                                   "interval arithmetic at the goal, every parameter vertex", settings.floor)

    feedforward = dict(sampled.feedforward)
    if feedforward:
        feedforward = _feedforward(ia, spec, trajectory, opset, sampled, run, settings.floor)

    v_d, lam3 = _trajectory_bounds(trajectory, sampled, settings)
    b = arm.box
    vis = np.arange(b.size)[b.viscous]
    f_d = max(
        (max(b.hi_exact[i] - Fraction(arm.theta_k[i]), Fraction(arm.theta_k[i]) - b.lo_exact[i]) for i in vis),
        default=Fraction(0),
    )
    fr = spec.robot.friction
    f_s = vector_norm_upper([point(np.array(up(c))) for c in fr.coulomb]) if fr.coulomb else 0.0
    out = replace(
        sampled,
        m1=m1, m2=m2, m3=m3, c_u=c_u, c_u_prime=c_up, g_u=g_u, L_g=L_g,
        v_d=v_d, lambda3=lam3,
        f_d=Bound(sampled.f_d.sampled, up(f_d), True, "exact from the spec's decimals, rounded up"),
        f_s=Bound(sampled.f_s.sampled, float(f_s), True, "||coulomb||, rounded up"),
        t_d=Bound(sampled.t_d.sampled, up(fr.disturbance), True, "spec, rounded up"),
        goal_gravity=goal_gravity,
        feedforward=feedforward,
        radius=_rigorous_radius(spec, trajectory, sampled.radius, goal=False),
        rest_radius=_rigorous_radius(spec, trajectory, sampled.rest_radius, goal=True),
    )
    return out, stats


def _rigorous_radius(spec: Spec, trajectory: DesiredTrajectory, value: float, goal: bool) -> float:
    """The joint-limit radius recomputed with outward rounding (a lower bound)."""
    jl = spec.robot.joint_limits
    if jl is None or not math.isfinite(value):
        return value
    box = trajectory.position_box if not goal else np.stack([trajectory.goal, trajectory.goal], 1)
    r = math.inf
    for (lo, hi), (tlo, thi) in zip(jl, box):
        r = min(r, (point(np.array(tlo)) - point(np.array(lo))).inf, (point(np.array(hi)) - point(np.array(thi))).inf)
    # the position box itself was computed in floating point: keep a relative margin for its rounding
    return max(float(r) * (1 - 1e-12) - 1e-15, 0.0)


def _trajectory_bounds(tr: DesiredTrajectory, sampled: Constants, settings: BBSettings) -> tuple[Bound, Bound]:
    sp = tr.spec
    if isinstance(sp, PointToPoint):
        d = vector_norm_upper([point(np.array(g)) - point(np.array(s)) for g, s in zip(sp.goal, sp.start)])
        D = point(np.array(sp.duration))
        vd = (point(np.array(d)) * 15.0 / 8.0 / D).sup
        l3 = (point(np.array(d)) * 10.0 / ival.sqrt(point(np.array(3.0))) / (D * D)).sup
        how = "closed form (15/8 and 10/sqrt(3) of the quintic), outward rounded"
        return (Bound(sampled.v_d.sampled, float(vd), True, how), Bound(sampled.lambda3.sampled, float(l3), True, how))
    if isinstance(sp, TrajectoryBounds):
        how = "given in the spec, rounded up"
        return (Bound(sampled.v_d.sampled, up(sp.velocity), True, how),
                Bound(sampled.lambda3.sampled, up(sp.acceleration), True, how))
    assert isinstance(sp, Sinusoid)
    # The desired trajectory is the one the spec writes, with its decimals (0.8 rad/s is 4/5, not the double
    # nearest to it): the shortest decimal of each double is the number the user wrote, and every number
    # below is its outward enclosure. (The controller's floating-point evaluation of q_d(t) is outside the
    # model, like the rest of its floating-point arithmetic.)
    dec = [[_decimal(x) for x in xs] for xs in (sp.amplitude, sp.omega, sp.phase)]
    A, w, ph = ([ival.Interval(x, x) for x in xs] for xs in dec)
    period = _common_period(dec[1], dec[0])
    out = []
    for k, samp in enumerate((sampled.v_d.sampled, sampled.lambda3.sampled)):
        coefs = [A[i] * w[i] * (w[i] if k == 1 else 1.0) for i in range(len(A))]
        crude = float(vector_norm_upper(coefs))
        if period is None:
            out.append(Bound(samp, crude, True, "sqrt of the sum of squared amplitudes (incommensurate frequencies)"))
            continue
        trig = ival.cos if k == 0 else ival.sin

        def ev(lo, hi, _t, coefs=coefs, trig=trig, crude=crude):
            t = ival.Interval(lo[:, 0].copy(), hi[:, 0].copy())
            comps = [coefs[i] * trig(w[i] * t + ph[i]) for i in range(len(A))]
            return np.minimum(vector_norm_upper(comps), crude)

        res = maximize_bound(ev, np.array([[0.0]]), np.array([[period]]), [0], samp, tol=settings.tol / 10,
                             max_boxes=50_000, max_seconds=settings.max_seconds, floor=settings.floor)
        out.append(Bound(samp, res.bound, True, f"interval branch and bound over the common period: {res.boxes} "
                         f"boxes{_STOPPED_NOTE[res.stopped]}"))
    return out[0], out[1]


def _decimal(x: float) -> Fraction:
    """The decimal a double came from in the spec (its shortest representation)."""
    return Fraction(repr(float(x)))


def _common_period(omega: list[Fraction], amplitude: list[Fraction]) -> float | None:
    """An upper bound on a common period of the moving joints (None if none exists within 50 periods of the
    fastest joint: then the sup is bounded by its cap)."""
    ws = [abs(x) for x, a in zip(omega, amplitude) if a != 0 and x != 0]
    if not ws:
        return None
    num = [w.numerator for w in ws]
    den = [w.denominator for w in ws]
    # T = 2 pi L with omega_i L integer for all i: L = lcm(den) / gcd(num * lcm(den) / den)
    lcm_den = math.lcm(*den)
    g = math.gcd(*[p * (lcm_den // q) for p, q in zip(num, den)])
    L = Fraction(lcm_den, g)
    shortest = min(1 / w for w in ws)
    if L > 50 * shortest:
        return None
    two_pi = 2 * ival.Interval(math.pi, math.nextafter(math.pi, 4.0))  # encloses pi
    return float((two_pi * ival.Interval(L, L)).sup)


def _at_a_point(name: str, value: float, sampled: Bound, how: str, floor: bool) -> Bound:
    """A bound evaluated at one point of q (no search), with the same sampled-floor tripwire as a search; kept
    at least the sampled value (a float sample may exceed the exact value by rounding)."""
    if floor and below_floor(value, sampled.sampled):
        raise InternalError(f"soundness check failed: {name}'s bound {value!r} below the sampled value "
                            f"{sampled.sampled!r}")
    return Bound(sampled.sampled, max(value, sampled.sampled), True, how)


def _feedforward(
    ia: IntervalArm, spec: Spec, tr: DesiredTrajectory, opset: OperatingSet, sampled: Constants, run, floor: bool
):
    """Rigorous per-joint sups of the known model's rows (torque limits): nominal parameters only."""
    n = ia.n
    jb = opset.joint_box
    rest, all_q = list(range(1, n)), list(range(n))
    kin = ia.lengths_k
    pk = ival.Interval(ia.pv.pi_k.inf[None], ia.pv.pi_k.sup[None])
    gpk = ival.Interval(ia.gpi_k.inf, ia.gpi_k.sup)
    rows_M, rows_V, rows_G = [], [], []
    mlo, mhi = jb[rest, 0][None, :], jb[rest, 1][None, :]
    flo = np.hstack([np.tile(mlo, (n, 1)), -np.ones((n, n - 1))])
    fhi = np.hstack([np.tile(mhi, (n, 1)), np.ones((n, n - 1))])
    nq = len(rest)
    for i in range(n):
        rows_M.append(run(f"M_k row {i + 1}", lambda lo, hi, t, i=i: _flat_max(vector_norm_upper(
            [_combine(ia.M_Y(lo, hi, rest, kin), pk)[..., i, j] for j in range(n)])), mlo, mhi, [0],
            sampled.feedforward["M_k_row"][i]))

        def vrow(lo, hi, t, i=i):
            c = ia.Vm_Y(lo[:, :nq], hi[:, :nq], rest, kin)
            X, s = _face_corners(lo[:, nq:], hi[:, nq:], t, n)
            A = _vm_at(c, pk, X)
            return (point(_flat_max(vector_norm_upper([A[..., i, j] for j in range(n)]))) * point(s)).sup

        rows_V.append(run(f"Vm_k row {i + 1}", vrow, flo, fhi, np.arange(n), sampled.feedforward["Vm_k_row"][i]))
        rows_G.append(run(
            f"G_k {i + 1}",
            lambda lo, hi, t, i=i: _flat_max(_absmax(_combine(ia.G_Y(lo, hi, all_q, kinematic=kin), gpk)[..., i])),
            jb[all_q, 0][None, :], jb[all_q, 1][None, :], [0], sampled.feedforward["G_k"][i],
        ))
    out = {
        "M_k_row": tuple(rows_M),
        "Vm_k_row": tuple(rows_V),
        "G_k": tuple(rows_G),
        "Fd_k": tuple(Bound(b.sampled, up(b.bound), True, "spec") for b in sampled.feedforward["Fd_k"]),
    }
    if "G_u_goal" in sampled.feedforward:
        one = np.zeros((1, 0))
        Gg = ia.G_u(one, one, [], fixed=tr.goal)
        out["G_u_goal"] = tuple(
            _at_a_point(f"G_u_goal {k + 1}", float(np.max(_absmax(Gg[..., k]))), b,
                        "interval arithmetic at the goal", floor)
            for k, b in enumerate(sampled.feedforward["G_u_goal"])
        )
    return out


# ---- tight lambda_min: eigenbasis of the midpoint, trigonometric basis, interval Cholesky ----------------------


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
        Y = M_coefficients(C, S, list(ia.pv.lengths), LF)  # Y[i][p][k][l]: Interval (nb,)
        lo = np.array([[[[Y[i][p][k][l].inf for l in range(n)] for k in range(n)] for p in range(4)] for i in range(n)])
        hi = np.array([[[[Y[i][p][k][l].sup for l in range(n)] for k in range(n)] for p in range(4)] for i in range(n)])
        K = ival.Interval(lo, hi)  # (link, p, k, l, nb)
        pi = ia.pv.pi  # (V, link, p)
        acc = None
        for i in range(n):
            for p in range(4):
                term = K[None, i, p] * pi[:, i, p][:, None, None, None]
                acc = term if acc is None else acc + term
        self.K = acc  # (V, k, l, nb)

    def basis(self, qlo: np.ndarray, qhi: np.ndarray, dims: list[int]) -> list[ival.Interval]:
        return _trig_basis(self.pairs, self.n, qlo, qhi, dims)

    def lambda_min_lower(self, qlo: np.ndarray, qhi: np.ndarray, dims: list[int]) -> np.ndarray:
        """Lower bounds of lambda_min(M(q, pi_v)) over each box, for every vertex: (N, V)."""
        n, nb = self.n, self.nb
        bq = self.basis(qlo, qhi, dims)  # nb intervals (N,)
        bm = np.stack([(b.inf + b.sup) / 2 for b in bq], -1)  # (N, nb) approximate midpoint values
        Kmid = (self.K.inf + self.K.sup) / 2  # (V, k, l, nb)
        Mmid = np.einsum("nb,vklb->nvkl", bm, Kmid)
        _, W = np.linalg.eigh(Mmid)
        W = W[..., ::-1]  # largest eigen-direction first, smallest last
        Wp = point(W)
        # P[n, v, i, j, beta] = w_i' K_beta w_j, then T_ij = sum_beta b_beta P_ij,beta
        T = [[None] * n for _ in range(n)]
        for i in range(n):
            for j in range(i, n):
                acc = None
                for beta in range(nb):
                    coef = None
                    for k in range(n):
                        for l in range(n):
                            t = Wp[..., k, i] * self.K[None, :, k, l, beta] * Wp[..., l, j]
                            coef = t if coef is None else coef + t
                    term = coef * bq[beta][:, None]
                    acc = term if acc is None else acc + term
                T[i][j] = T[j][i] = acc
        # candidate shifts: T_nn's lower end minus the second-order effect of the off-diagonal terms
        last = n - 1
        s = T[last][last].inf
        for j in range(last):
            gap = np.maximum(T[j][j].inf - T[last][last].sup, 1e-300)
            off = np.maximum(np.abs(T[last][j].inf), np.abs(T[last][j].sup))
            s = s - 2.0 * off * off / gap
        best = np.full(s.shape, -np.inf)
        for shrink in (0.0, 1e-9, 1e-6, 1e-3):
            cand = s - shrink * np.abs(s) - 1e-300
            X = [[T[i][j] - (point(cand) if i == j else point(np.zeros_like(cand))) for j in range(n)] for i in range(n)]
            ok = cholesky_ok(X, n, cand.shape)
            best = np.where(ok & (cand > best), cand, best)
        # the transform: lambda_min(M) >= lambda_min(T) / sigma_max(W)^2 for lambda_min(T) > 0 (Ostrowski)
        smax2 = ival.sqr(_sigma_max(W)).sup
        tight = np.where(best > 0, (point(np.maximum(best, 0.0)) / point(smax2)).inf, -np.inf)
        return tight



def _trig_basis(pairs, n: int, qlo: np.ndarray, qhi: np.ndarray, dims: list[int]) -> list[ival.Interval]:
    """Enclosures of the basis ``(1, cos(phi_a - phi_b), sin(phi_a - phi_b))`` over each joint box."""
    q = _q_list(qlo, qhi, dims, n)
    N = len(qlo)
    cs, ss = [], []
    for a, b in pairs:
        ang = q[b + 1]
        for c in range(b + 2, a + 1):
            ang = ang + q[c]
        cs.append(ival.cos(ang))
        ss.append(ival.sin(ang))
    return [ival.Interval(np.ones(N), np.ones(N))] + cs + ss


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
        dY = dM_coefficients(C, S, list(ia.pv.lengths), LF)  # dY[i][p][j][k][l]: (nb,)
        lo = np.array([[[[[dY[i][p][j][k][l].inf for l in range(n)] for k in range(n)] for j in range(n)]
                         for p in range(4)] for i in range(n)])
        hi = np.array([[[[[dY[i][p][j][k][l].sup for l in range(n)] for k in range(n)] for j in range(n)]
                         for p in range(4)] for i in range(n)])
        c = _christoffel(ival.Interval(np.moveaxis(lo, -1, 2), np.moveaxis(hi, -1, 2)))  # (link, p, nb, i, j, k)
        acc = None
        for li in range(n):
            for p in range(4):
                term = c[None, li, p] * weights[:, li, p][:, None, None, None, None]
                acc = term if acc is None else acc + term
        self.c = acc  # (V, nb, i, j, k)

    def derivative_maps(self, dims: list[int]) -> list[np.ndarray]:
        """``D_j`` (nb x nb, entries 0/+-1) with ``d b / d q_j = D_j b``: d C_ab = -S_ab, d S_ab = C_ab when
        ``b < j <= a`` (a > b), else 0."""
        pairs = self.pairs
        P = len(pairs)
        out = []
        for j in dims:
            D = np.zeros((self.nb, self.nb))
            for idx, (a, b) in enumerate(pairs):
                if b < j <= a:
                    D[1 + idx, 1 + P + idx] = -1.0  # d C = -S
                    D[1 + P + idx, 1 + idx] = 1.0  # d S = C
            out.append(D)
        return out

    def basis(self, qlo: np.ndarray, qhi: np.ndarray, dims: list[int]) -> list[ival.Interval]:
        return _trig_basis(self.pairs, self.n, qlo, qhi, dims)

    def norm_upper(
        self,
        v: np.ndarray,
        x: np.ndarray,
        bq: list[ival.Interval],
        centre: tuple[list[ival.Interval], np.ndarray, list[np.ndarray]] | None = None,
    ) -> np.ndarray:
        """Upper bounds of ``||Vm_u(q, x)||_2`` for flat batches: vertex indices v (M,), directions x (M, n),
        and the basis functions' enclosures over each entry's joint box, bq: nb x (M,). With ``centre =
        (b(q_c), half-widths (M, d), [D_j])`` the mean-value form ``T(q_c) + sum_j [-w_j, w_j] dT/dq_j(Q)`` is
        intersected in: second order where the rotated top entry is stationary."""
        n, nb = self.n, self.nb
        eps = np.finfo(float).eps
        # A_beta,kj = sum_i c[v, beta, i, j, k] x_i as mid +- rad (n terms; gamma_n bounds the rounding)
        cm = (self.c.inf + self.c.sup) / 2
        cr = (self.c.sup - self.c.inf) / 2 * (1 + 4 * eps)
        g_n = (n + 2) * eps / (1 - (n + 2) * eps)
        Am = np.einsum("mbijk,mi->mbkj", cm[v], x, optimize=True)
        Ar = np.einsum("mbijk,mi->mbkj", cr[v] + g_n * np.abs(cm[v]), np.abs(x), optimize=True)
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
        Bm = np.einsum("mki,mbkj,mjs->mbis", U, Am, V, optimize=True)
        Br = np.einsum("mki,mbkj,mjs->mbis", aU, Ar + g1 * np.abs(Am), aV, optimize=True) * (1 + 2 * k1 * eps)
        k2 = nb + 2
        g2 = k2 * eps / (1 - k2 * eps)
        Tm = np.einsum("mb,mbis->mis", bc, Bm, optimize=True)
        absB = np.abs(Bm)
        Tr = np.einsum("mb,mbis->mis", np.abs(bc), Br + g2 * absB, optimize=True)
        Tr = Tr + np.einsum("mb,mbis->mis", br, absB + Br, optimize=True)
        Tr = Tr * (1 + 2 * k2 * eps) + 1e-300
        B = [[point(Tm[:, r, c]) + ival.Interval(-Tr[:, r, c], Tr[:, r, c]) for c in range(n)] for r in range(n)]
        if centre is not None:
            b0, half, Ds = centre
            c0 = np.stack([(b.inf + b.sup) / 2 for b in b0], -1)
            r0 = np.stack([(b.sup - b.inf) / 2 for b in b0], -1) * (1 + 4 * eps)
            Cm = np.einsum("mb,mbis->mis", c0, Bm, optimize=True)
            Cr = np.einsum("mb,mbis->mis", np.abs(c0), Br + g2 * absB, optimize=True)
            Cr = Cr + np.einsum("mb,mbis->mis", r0, absB + Br, optimize=True)
            g3 = (nb + 2 * len(Ds) + 4) * eps / (1 - (nb + 2 * len(Ds) + 4) * eps)
            for jj, D in enumerate(Ds):
                dc = bc @ D.T  # d b / d q_j over the box, as mid +- rad (D has entries 0/+-1: exact)
                dr = br @ np.abs(D).T
                Dm = np.einsum("mb,mbis->mis", dc, Bm, optimize=True)
                Dr = np.einsum("mb,mbis->mis", np.abs(dc), Br + g2 * absB, optimize=True)
                Dr = Dr + np.einsum("mb,mbis->mis", dr, absB + Br, optimize=True)
                Cr = Cr + half[:, jj][:, None, None] * (np.abs(Dm) + Dr * (1 + g3))
            Cr = Cr * (1 + 2 * g3) + 1e-300
            B = [[ival.Interval(
                np.maximum((point(Tm[:, r, c]) - point(Tr[:, r, c])).inf, (point(Cm[:, r, c]) - point(Cr[:, r, c])).inf),
                np.minimum((point(Tm[:, r, c]) + point(Tr[:, r, c])).sup, (point(Cm[:, r, c]) + point(Cr[:, r, c])).sup),
            ) for c in range(n)] for r in range(n)]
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
            Xm = [[(point(cand) if a == b else point(np.zeros_like(cand))) - G[order[a]][order[b]] for b in range(n)]
                  for a in range(n)]
            best = np.where(cholesky_ok(Xm, n, cand.shape) & (cand < best), cand, best)
        ok = np.isfinite(best)
        bound = ival.sqrt(point(np.where(ok, best, 0.0))) * _sigma_max(U) * _sigma_max(V)
        return np.where(ok, bound.sup, np.inf)


def _sigma_max(W: np.ndarray) -> ival.Interval:
    """Enclosure containing sigma_max(W) for nearly orthogonal W (M, n, n): sqrt(1 + ||W'W - I||_F)."""
    n = W.shape[-1]
    Wp = point(W)
    dev = point(np.zeros(W.shape[:-2]))
    for a in range(n):
        for b in range(n):
            g = None
            for k in range(n):
                t = Wp[..., k, a] * Wp[..., k, b]
                g = t if g is None else g + t
            dev = dev + ival.sqr(g - (1.0 if a == b else 0.0))
    return ival.sqrt(1.0 + ival.sqrt(dev))
