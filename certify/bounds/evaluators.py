"""What each rigorous constant's search evaluates on a batch of boxes (MATH.md section 2).

Each function returns a `PerVertex` evaluation ``(lo, hi, tags, columns) -> (N, W)``: bounds valid over each
box ``[lo[r], hi[r]]`` at each of its vertices ``columns[r]`` (`certify.model.enclosures`: the quantities are
convex in each parameter group, so the vertices carry the extremes, and the branch and bound takes the
extreme over the vertices still live on a box). Boxes are over the joints the quantity depends
on (``Enclosures.inertial_joints`` for M and Vm, ``gravity_joints`` for G), followed for c_u and c'_u by a
cube-face direction patch (`certify.bounds.directions`, tags = the faces). Written against the interval
face only.
"""

from __future__ import annotations

from collections.abc import Callable

import ival
import numpy as np

from ..model.enclosures import Enclosures, TightForms
from . import vertex_rule
from .directions import corner_norm_lower, face_corners, jensen, matvec
from .verified import lambda_bounds, norm_upper, point, sym_norm_upper, vector_norm_upper

__all__ = [
    "Evaluate", "PerVertex", "absmax", "flat_max", "m1_lower", "m2_upper", "m3_upper", "c_u_upper",
    "c_u_stacked_upper", "c_u_prime_upper", "c_k_upper",
    "goal_box", "g_u_upper", "L_g_upper",
]

Evaluate = Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray]


def absmax(x: ival.Interval) -> np.ndarray:
    """``max |x|`` over each interval."""
    return np.maximum(np.abs(x.inf), np.abs(x.sup))


def flat_max(x: np.ndarray) -> np.ndarray:
    """The maximum over every axis but the first (boxes): (N, ...) -> (N,)."""
    return x.reshape(len(x), -1).max(axis=1)


class PerVertex:
    """An evaluation over a vertex axis of ``vertices`` entries: ``(lo, hi, tags, columns (N, W)) -> (N, W)``
    bounds at each box's own vertices (`certify.bounds.branch_and_bound.maximize_bound` drops, box by box, the
    vertices that cannot carry the sup); without columns, at every vertex, (N, V). The axis is ``blocks``
    equal contiguous blocks (`Enclosures.vertex_blocks`) and a box's columns stay in one."""

    def __init__(self, fn: Callable, vertices: int, blocks: int = 1, split_weights: np.ndarray | None = None):
        self.fn, self.vertices, self.blocks = fn, int(vertices), int(blocks)
        self.split_weights = split_weights  # how much each box dimension's relative width counts in a split

    def __call__(self, lo, hi, tags, columns=None) -> np.ndarray:
        if columns is None:
            columns = np.broadcast_to(np.arange(self.vertices), (len(lo), self.vertices))
        return self.fn(lo, hi, tags, np.asarray(columns))


# A direction patch's coordinate counts half a joint's when the search chooses which dimension to split
# (`maximize_bound`'s split_weights): measured on c_u, a joint's share of the excess of a box is larger than
# a patch coordinate's of the same relative width (on four links at the sampled maximum: 12 % for joint
# half-widths of 0.3 rad, 7 % for patch half-widths of 0.3 of the face's 2), and the rule reaches three-link
# c_u's tolerance in 7,664 boxes instead of 10,580 and four-link c_u's gap after 20,000 boxes is 40 % instead
# of 57 %, where counting them as a quarter did worse on both (10,196 boxes; 53 %) (measured before
# `_stacked_upper` was added).
DIRECTION_SPLIT_WEIGHT = 0.5


def _direction_weights(enc: Enclosures) -> np.ndarray:
    """Split weights of a search over the inertial joints times a face patch."""
    return np.concatenate([np.ones(len(enc.inertial_joints)), np.full(enc.n - 1, DIRECTION_SPLIT_WEIGHT)])


def _axis(enc: Enclosures, key: str) -> tuple[int, int]:
    """The length of one quantity's vertex axis and its blocks."""
    return enc.vertex_counts[key], enc.vertex_blocks[key]


# ---- inertia: m1 = inf lambda_min(M), m2 = sup lambda_max(M), m3 = sup ||M_u|| ---------------------------


def m1_lower(enc: Enclosures, tight: TightForms | None, box=None) -> PerVertex:
    """Lower bounds of lambda_min(M): Weyl's around the verified midpoint spectrum, or the tight form's where
    that can matter. The tight form (the expensive part) is evaluated only at the vertices whose Weyl bound
    lies below the box's smallest midpoint eigenvalue: elsewhere the vertex cannot carry the box's minimum
    (that minimum is at most the midpoint eigenvalue of the vertex attaining it), and Weyl's bound stands."""

    def evaluate(lo, hi, _t, v):  # m1 = inf lambda_min(M(q, theta)), MATH.md section 2
        if enc.affine_forms:  # the vertex rule, and the rotor inertias' bound where larger
            out = vertex_rule.lambda_min_lower(enc.affine("M", lo, hi, v))
            return out if tight is None else np.maximum(out, tight.lambda_min_lower(lo, hi, v))
        M = enc.M(lo, hi, v)  # (N, W, n, n)
        weyl = lambda_bounds(M)[0]
        if tight is None:
            return weyl
        mid = np.linalg.eigvalsh((M.inf + M.sup) / 2)[..., 0]  # where to refine only: not part of a bound
        b, s = np.nonzero(weyl < mid.min(axis=1)[:, None])
        if not len(b):
            return weyl
        out = weyl.copy()
        out[b, s] = np.maximum(weyl[b, s], tight.lambda_min_lower(lo[b], hi[b], v[b, s][:, None])[:, 0])
        return out

    return PerVertex(evaluate, *_axis(enc, "M"), split_weights=_weights(enc, "M", box))


def _weights(enc: Enclosures, quantity: str, box) -> np.ndarray | None:
    """The implementation's split weights for a search of ``quantity`` over ``box`` (lo, hi), if any."""
    if box is None or not hasattr(enc, "split_weights"):
        return None
    return enc.split_weights(quantity, *box)


def m2_upper(enc: Enclosures, box=None) -> PerVertex:  # m2 = sup lambda_max(M); section 2
    if enc.affine_forms:
        return PerVertex(lambda lo, hi, _t, v: vertex_rule.lambda_max_upper(enc.affine("M", lo, hi, v)),
                         *_axis(enc, "M"), split_weights=_weights(enc, "M", box))
    return PerVertex(lambda lo, hi, _t, v: lambda_bounds(enc.M(lo, hi, v))[1], *_axis(enc, "M"))


def m3_upper(enc: Enclosures, box=None) -> PerVertex:  # m3 = sup ||M - M_k||; section 2
    if enc.affine_forms:
        return PerVertex(lambda lo, hi, _t, v: vertex_rule.sym_norm_upper(enc.affine("M_u", lo, hi, v)),
                         *_axis(enc, "M"), split_weights=_weights(enc, "M_u", box))
    return PerVertex(lambda lo, hi, _t, v: sym_norm_upper(enc.M_u(lo, hi, v)), *_axis(enc, "M"))


# ---- Coriolis: c_u = sup ||Vm_u(q, v)||, c'_u = sup ||Vm_u(q, v) v|| over unit v ---------------------------


def _vm_u_at_corners(enc: Enclosures, lo, hi, faces, v):
    """Vm_u at the corner directions of each box's face patch (N, W, K, n, n) at the vertices v (N, W), the
    corners X (N, K, n), the scale s >= 1/min ||x|| (N,) and the coefficients (`Enclosures.Vm_u_at`); the
    first ``len(enc.inertial_joints)`` columns are joint angles."""
    nq = len(enc.inertial_joints)
    c = enc.Vm_u_coefficients(lo[:, :nq], hi[:, :nq], v)
    X, s = face_corners(lo[:, nq:], hi[:, nq:], faces, enc.n)
    return enc.Vm_u_at(c, X, v), X, s, c


def _stacked_upper(enc: Enclosures, c, v) -> np.ndarray:
    """``||[C_1 ... C_n]||_2`` with ``C_k = Vm_u(q, e_k)`` over each box (N, W): at least ``||Vm_u(q, v)||``
    for every unit v (``sum_k v_k C_k = [C_1 ... C_n] (v kron I)``, and ``||v kron I|| = 1``), so a bound
    over every direction at once (MATH.md section 8.4), whatever the patch. (The norm of the tall stack
    [C_1; ...; C_n] bounds it too, but was never the smaller on four links: left out.)"""
    n = enc.n
    return _stack_norm(enc.Vm_u_at(c, np.broadcast_to(np.eye(n), (len(v), n, n)), v))


def _stack_norm(A: ival.Interval) -> np.ndarray:
    """``||[C_1 ... C_n]||_2`` from ``A (..., k, i, j) = C_k[i, j]``, through its transpose
    ``[C_1' ; ... ; C_n']`` (n^2, n), which has the same norm."""
    n = A.inf.shape[-1]
    shape = A.inf.shape[:-3] + (n * n, n)
    return norm_upper(ival.Interval(np.swapaxes(A.inf, -1, -2).reshape(shape),
                                    np.swapaxes(A.sup, -1, -2).reshape(shape)))


def c_u_upper(enc: Enclosures, tight: TightForms | None, known: float = -np.inf) -> PerVertex:
    """On a face patch, v = x/||x|| with x = sum_j lam_j x_j: by convexity and 1-homogeneity
    ||Vm_u(v)|| <= (sum_j lam_j ||x_j|| / ||x||) max_j ||Vm_u(x_j)|| / ||x_j|| with lam the multilinear
    weights, and the norm's interpolation error bounds the ratio by 1 + sum_k h_k^2 / (8 min ||x||^2)
    (`jensen`): second order in the patch size, where the plain scale s (1 / min ||x||) is first order away
    from the face centre. Per vertex, the smaller of the two.

    ``known`` is a value c_u is known to reach (the sampled one): it only chooses where the tight form is
    worth its cost, never a bound (a vertex whose bound is at most it is dropped whatever the entries
    below it are)."""
    nq = len(enc.inertial_joints)

    def evaluate(lo, hi, t, v):
        A, X, s, c = _vm_u_at_corners(enc, lo, hi, t, v)
        stacked = _stacked_upper(enc, c, v)
        f = norm_upper(A)  # (N, W, K)
        xl = corner_norm_lower(X)  # (N, K)
        J = jensen(lo[:, nq:], hi[:, nq:])
        if tight is not None:
            # the tight bound only where the cheap one exceeds the best midpoint value of the box (elsewhere
            # the entry cannot be the box's maximum) and could carry its vertex above the known value (else
            # the vertex is dropped either way), and not at vertices whose bound over every direction is
            # already at most the known value
            approx = np.linalg.norm((A.inf + A.sup) / 2, 2, axis=(-2, -1)) / xl[:, None, :]
            floor = np.maximum(approx.reshape(len(f), -1).max(axis=1), known / J)
            top = ((f / xl[:, None, :]) > floor[:, None, None]) & (stacked > known)[:, :, None]
            idx = np.nonzero(top)  # (box, vertex slot, corner) triples
            if len(idx[0]):
                f = f.copy()
                f[idx] = np.minimum(f[idx], tight.Vm_u_norm_upper(lo[:, :nq], hi[:, :nq], idx[0],
                                                                  v[idx[0], idx[1]], X[idx[0], idx[2]]))
        ratio = (point(f) / point(xl)[:, None, :]).sup.max(axis=2)  # (N, W): max_j f(x_j) / ||x_j||
        tight_bound = (point(ratio) * point(J)[:, None]).sup
        return np.minimum(np.minimum(tight_bound, (point(f.max(axis=2)) * point(s)[:, None]).sup), stacked)

    return PerVertex(evaluate, *_axis(enc, "Vm"), split_weights=_direction_weights(enc))


def c_k_upper(enc: Enclosures):
    """``sup over unit v of ||Vm_k(q, v)|| <= ||[C_1 ... C_n]||_2`` with ``C_k = Vm_k(q, e_k)`` (the stacked
    bound of `_stacked_upper`, at the nominal parameters) over each box of the inertial joints: (N,)."""
    n = enc.n

    def evaluate(lo, hi, _t):
        c = enc.Vm_k_coefficients(lo, hi)
        A = enc.Vm_k_at(c, np.broadcast_to(np.eye(n), (len(lo), n, n)))  # (N, 1, k, i, j) = C_k[i, j]
        return flat_max(_stack_norm(A))

    return evaluate


def c_u_stacked_upper(enc: Enclosures, box=None) -> PerVertex:
    """With Taylor forms (`Enclosures.affine_forms`): ``sup over unit v of ||Vm_u(q, v)|| <= ||[C_1 ...
    C_n]||_2`` (`_stacked_upper`), a bound over every direction at once, by the vertex rule over boxes of
    the inertial joints alone (no direction patches): the stack's transpose has rows (i, j) and columns k,
    ``c_ijk`` itself."""
    n = enc.n

    def evaluate(lo, hi, _t, v):
        t = enc.affine("C_u", lo, hi, v)  # (N, W, [d,] i, j, k)
        N, W = t.center.shape[:2]
        d = t.slopes.shape[2]
        flat = type(t)(center=t.center.reshape(N, W, n * n, n), slopes=t.slopes.reshape(N, W, d, n * n, n),
                       remainder=t.remainder.reshape(N, W, n * n, n))
        return vertex_rule.matrix_norm_upper(flat)

    return PerVertex(evaluate, *_axis(enc, "Vm"), split_weights=_weights(enc, "C_u", box))


def c_u_prime_upper(enc: Enclosures) -> PerVertex:
    """||Vm_u(v) v|| <= max_{j,k} ||Vm_u(x_j) x_k|| / (||x_j|| ||x_k||) times the squared Jensen factor
    (separate convexity in each argument, 2-homogeneity), or the plain s^2 bound if smaller."""
    nq = len(enc.inertial_joints)

    def evaluate(lo, hi, t, v):
        A, X, s, _ = _vm_u_at_corners(enc, lo, hi, t, v)
        h = vector_norm_upper(matvec(A, X))  # (N, W, Kj, Kk)
        xl = corner_norm_lower(X)  # (N, K)
        ratio = (point(h) / (point(xl)[:, None, :, None] * point(xl)[:, None, None, :])).sup
        ratio = ratio.reshape(len(h), h.shape[1], -1).max(axis=2)  # (N, W)
        tight_bound = (point(ratio) * ival.sqr(point(jensen(lo[:, nq:], hi[:, nq:])))[:, None]).sup
        hmax = h.reshape(len(h), h.shape[1], -1).max(axis=2)
        return np.minimum(tight_bound, (point(hmax) * ival.sqr(point(s))[:, None]).sup)

    return PerVertex(evaluate, *_axis(enc, "Vm"), split_weights=_direction_weights(enc))


# ---- gravity: g_u = sup ||G_u||, L_g = sup ||dG_u/dq|| ----------------------------------------------------


def goal_box(enc: Enclosures, goal: np.ndarray, N: int) -> np.ndarray:
    """The point q = goal as N degenerate boxes over the gravity joints (N, len(gravity_joints))."""
    g = np.asarray(goal, float)[list(enc.gravity_joints)]
    return np.broadcast_to(g[None, :], (N, len(g)))


def g_u_upper(enc: Enclosures, goal: np.ndarray | None, box=None) -> PerVertex:
    """Upper bounds of ``||G_u(q)||``; with ``goal`` (its gravity measured: the controller adds
    ``G(goal) - G_k(goal)``, MATH.md section 4) of ``||G_u(q) - G_u(goal)||``."""

    def evaluate(lo, hi, _t, v):
        if goal is None and enc.affine_forms:
            return vertex_rule.vector_norm_upper(enc.affine("G_u", lo, hi, v))
        Gv = enc.G_u(lo, hi, v)  # (N, W, n)
        if goal is not None:
            at = goal_box(enc, goal, len(lo))
            Gv = Gv - enc.G_u(at, at, v)
        return vector_norm_upper([Gv[..., k] for k in range(enc.n)])

    weights = _weights(enc, "G_u", box) if goal is None else None
    return PerVertex(evaluate, *_axis(enc, "G"), split_weights=weights)


def L_g_upper(enc: Enclosures, box=None) -> PerVertex:  # L_g = sup ||dG_u/dq||; section 4
    if enc.affine_forms:
        return PerVertex(lambda lo, hi, _t, v: vertex_rule.sym_norm_upper(enc.affine("dG_u", lo, hi, v)),
                         *_axis(enc, "G"), split_weights=_weights(enc, "dG_u", box))
    return PerVertex(lambda lo, hi, _t, v: sym_norm_upper(enc.dG_u(lo, hi, v)), *_axis(enc, "G"))
