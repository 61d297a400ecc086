"""What each rigorous constant's search evaluates on a batch of boxes (MATH.md section 2).

Each function returns ``evaluate(lo, hi, tags) -> (N,)``: bounds valid over each box ``[lo[r], hi[r]]``, the
extreme over every parameter vertex already taken (`certify.model.enclosures`: the quantities are convex in
each parameter group, so the vertices carry the extremes). Boxes are over the joints the quantity depends
on (``Enclosures.inertial_joints`` for M and Vm, ``gravity_joints`` for G), followed for c_u and c'_u by a
cube-face direction patch (`certify.bounds.directions`, tags = the faces). Written against the interval
face only.
"""

from __future__ import annotations

from collections.abc import Callable

import ival
import numpy as np

from ..model.enclosures import Enclosures, TightForms
from .directions import corner_norm_lower, face_corners, jensen, matvec
from .verified import lambda_bounds, norm_upper, point, sym_norm_upper, vector_norm_upper

__all__ = [
    "Evaluate", "absmax", "flat_max", "m1_lower", "m2_upper", "m3_upper", "c_u_upper", "c_u_prime_upper",
    "goal_box", "g_u_upper", "L_g_upper",
]

Evaluate = Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray]


def absmax(x: ival.Interval) -> np.ndarray:
    """``max |x|`` over each interval."""
    return np.maximum(np.abs(x.inf), np.abs(x.sup))


def flat_max(x: np.ndarray) -> np.ndarray:
    """The maximum over every axis but the first (boxes): (N, ...) -> (N,)."""
    return x.reshape(len(x), -1).max(axis=1)


# ---- inertia: m1 = inf lambda_min(M), m2 = sup lambda_max(M), m3 = sup ||M_u|| ---------------------------


def m1_lower(enc: Enclosures, tight: TightForms | None) -> Evaluate:
    """Lower bounds of lambda_min(M): Weyl's around the verified midpoint spectrum, or the tight form's."""

    def evaluate(lo, hi, _t):  # m1 = inf lambda_min(M(q, theta)), MATH.md section 2
        weyl = lambda_bounds(enc.M(lo, hi))[0]  # (N, V)
        best = weyl if tight is None else np.maximum(weyl, tight.lambda_min_lower(lo, hi))
        return best.min(axis=1)

    return evaluate


def m2_upper(enc: Enclosures) -> Evaluate:
    return lambda lo, hi, _t: flat_max(lambda_bounds(enc.M(lo, hi))[1])  # m2 = sup lambda_max(M); section 2


def m3_upper(enc: Enclosures) -> Evaluate:
    return lambda lo, hi, _t: flat_max(sym_norm_upper(enc.M_u(lo, hi)))  # m3 = sup ||M - M_k||; section 2


# ---- Coriolis: c_u = sup ||Vm_u(q, v)||, c'_u = sup ||Vm_u(q, v) v|| over unit v ---------------------------


def _vm_u_at_corners(enc: Enclosures, lo, hi, faces):
    """Vm_u at the corner directions of each box's face patch (N, V, K, n, n), the corners X (N, K, n) and
    the scale s >= 1/min ||x|| (N,); the first ``len(enc.inertial_joints)`` columns are joint angles."""
    nq = len(enc.inertial_joints)
    c = enc.Vm_u_coefficients(lo[:, :nq], hi[:, :nq])
    X, s = face_corners(lo[:, nq:], hi[:, nq:], faces, enc.n)
    return enc.Vm_u_at(c, X), X, s


def c_u_upper(enc: Enclosures, tight: TightForms | None) -> Evaluate:
    """On a face patch, v = x/||x|| with x = sum_j lam_j x_j: by convexity and 1-homogeneity
    ||Vm_u(v)|| <= (sum_j lam_j ||x_j|| / ||x||) max_j ||Vm_u(x_j)|| / ||x_j||, and the Jensen gap of the
    norm bounds the ratio by 1 + diam^2 / (2 min ||x||^2): second order in the patch size, where the plain
    scale s (1 / min ||x||) is first order away from the face centre."""
    nq = len(enc.inertial_joints)

    def evaluate(lo, hi, t):
        A, X, s = _vm_u_at_corners(enc, lo, hi, t)
        f = norm_upper(A)  # (N, V, K)
        xl = corner_norm_lower(X)  # (N, K)
        if tight is not None:
            # the tight bound only where the cheap one exceeds the best midpoint value of the box: elsewhere
            # the entry cannot be the box's maximum
            approx = np.linalg.norm((A.inf + A.sup) / 2, 2, axis=(-2, -1)) / xl[:, None, :]
            top = (f / xl[:, None, :]) > approx.reshape(len(f), -1).max(axis=1)[:, None, None]
            idx = np.nonzero(top)  # (box, vertex, corner) triples
            if len(idx[0]):
                f = f.copy()
                f[idx] = np.minimum(f[idx], tight.Vm_u_norm_upper(lo[:, :nq], hi[:, :nq], idx[0], idx[1],
                                                                  X[idx[0], idx[2]]))
        ratio = (point(f) / point(xl)[:, None, :]).sup  # (N, V, K): f(x_j) / ||x_j||
        tight_bound = (point(flat_max(ratio)) * point(jensen(lo[:, nq:], hi[:, nq:]))).sup
        return np.minimum(tight_bound, (point(flat_max(f)) * point(s)).sup)

    return evaluate


def c_u_prime_upper(enc: Enclosures) -> Evaluate:
    """||Vm_u(v) v|| <= max_{j,k} ||Vm_u(x_j) x_k|| / (||x_j|| ||x_k||) times the squared Jensen factor
    (separate convexity in each argument, 2-homogeneity), or the plain s^2 bound if smaller."""
    nq = len(enc.inertial_joints)

    def evaluate(lo, hi, t):
        A, X, s = _vm_u_at_corners(enc, lo, hi, t)
        h = vector_norm_upper(matvec(A, X))  # (N, V, Kj, Kk)
        xl = corner_norm_lower(X)  # (N, K)
        ratio = (point(h) / (point(xl)[:, None, :, None] * point(xl)[:, None, None, :])).sup
        tight_bound = (point(flat_max(ratio)) * ival.sqr(point(jensen(lo[:, nq:], hi[:, nq:])))).sup
        return np.minimum(tight_bound, (point(flat_max(h)) * ival.sqr(point(s))).sup)

    return evaluate


# ---- gravity: g_u = sup ||G_u||, L_g = sup ||dG_u/dq|| ----------------------------------------------------


def goal_box(enc: Enclosures, goal: np.ndarray, N: int) -> np.ndarray:
    """The point q = goal as N degenerate boxes over the gravity joints (N, len(gravity_joints))."""
    g = np.asarray(goal, float)[list(enc.gravity_joints)]
    return np.broadcast_to(g[None, :], (N, len(g)))


def g_u_upper(enc: Enclosures, goal: np.ndarray | None) -> Evaluate:
    """Upper bounds of ``||G_u(q)||``; with ``goal`` (its gravity measured: the controller adds
    ``G(goal) - G_k(goal)``, MATH.md section 4) of ``||G_u(q) - G_u(goal)||``."""

    def evaluate(lo, hi, _t):
        Gv = enc.G_u(lo, hi)  # (N, V, n)
        if goal is not None:
            at = goal_box(enc, goal, len(lo))
            Gv = Gv - enc.G_u(at, at)
        return flat_max(vector_norm_upper([Gv[..., k] for k in range(enc.n)]))

    return evaluate


def L_g_upper(enc: Enclosures) -> Evaluate:
    return lambda lo, hi, _t: flat_max(sym_norm_upper(enc.dG_u(lo, hi)))  # L_g = sup ||dG_u/dq||; section 4
