"""Unit directions covered by patches of the cube's faces (MATH.md section 2: c_u and c'_u are sups over
unit v of ``||Vm_u(q, v)||`` and ``||Vm_u(q, v) v||``).

Every unit vector is ``x / ||x||`` for x on a face ``x_f = 1`` of the cube ``[-1, 1]^n``, the other n - 1
coordinates in ``[-1, 1]``. A patch of face f is a box of those n - 1 coordinates, split by the branch and
bound like a joint box (the face index rides along as the box's tag). On a patch, ``1/||x|| <= s`` (s from
the patch's nearest point to 0); since ``||Vm_u(q, v)||`` is convex and 1-homogeneous in v, it is at most
``s max_corners ||Vm_u(q, x_j)||``, and ``||Vm_u(q, v) v||`` (convex in each argument of ``(x, y) ->
||Vm_u(q, x) y||``) at most ``s^2 max_{j,k} ||Vm_u(q, x_j) x_k||``; normalising each corner instead, with
the interpolation factor of `jensen`, makes both second order in the patch size.
"""

from __future__ import annotations

import itertools

import ival
import numpy as np

from .verified import point

__all__ = ["face_boxes", "face_corners", "corner_norm_lower", "jensen", "matvec"]


def face_boxes(qlo: np.ndarray, qhi: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Starting boxes ``[joint box, whole face]`` for each of the n faces: lo, hi (n, d + n - 1), faces (n,).

    qlo, qhi : (1, d) the joint box the directions are searched with.
    """
    lo = np.hstack([np.tile(qlo, (n, 1)), -np.ones((n, n - 1))])
    hi = np.hstack([np.tile(qhi, (n, 1)), np.ones((n, n - 1))])
    return lo, hi, np.arange(n)


def face_corners(plo: np.ndarray, phi: np.ndarray, face: np.ndarray, n: int):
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


def corner_norm_lower(X: np.ndarray) -> np.ndarray:
    """Lower bounds of ||x_j|| for corner directions X (N, K, n)."""
    sq = ival.sqr(point(X[..., 0]))
    for k in range(1, X.shape[-1]):
        sq = sq + ival.sqr(point(X[..., k]))
    return ival.sqrt(sq).inf


def jensen(plo: np.ndarray, phi: np.ndarray) -> np.ndarray:
    """Upper bound of ``sum_j lam_j ||x_j|| / ||x||`` over a face patch, lam_j the multilinear weights of x
    in the patch's corners (non-negative, summing to 1, ``sum_j lam_j x_j = x``): the left side is the
    multilinear interpolant of the norm, which exceeds the norm by at most ``sum_k h_k^2 / 8`` times its
    largest second derivative along a coordinate (linear interpolation one coordinate at a time, h_k the
    patch's widths), at most 1/||x||; so the factor is ``1 + sum_k h_k^2 / (8 min ||x||^2)``, second order
    in the patch size (a quarter of the plain Jensen bound ``1 + diam^2 / (2 min ||x||^2)``, which holds for
    any convex weights)."""
    N, m = plo.shape
    h2 = point(np.zeros(N))
    for k in range(m):
        h2 = h2 + ival.sqr(point(phi[:, k]) - point(plo[:, k]))
    near = np.where((plo <= 0) & (phi >= 0), 0.0, np.minimum(np.abs(plo), np.abs(phi)))
    min2 = point(np.ones(N))
    for k in range(m):
        min2 = min2 + ival.sqr(point(near[:, k]))
    return (1.0 + h2 / (8.0 * min2)).sup


def matvec(A: ival.Interval, X: np.ndarray) -> list[ival.Interval]:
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
