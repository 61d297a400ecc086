"""Estimate a supremum by sampling: the best value seen, never a proof (MATH.md section 2).

The search runs over a box of variables ``z``. Some of its dimensions are "vertex" dimensions (uncertain
parameters, where extremes tend to sit at the corners of the box), the others are swept densely (joint
angles, directions). Candidates, in order: every vertex of the vertex dimensions (a random subset when
there are too many) crossed with a dense grid or random sample of the other dimensions; random interior
points; then the best few candidates are polished by L-BFGS-B with a batched finite-difference gradient.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize

__all__ = ["Budget", "SampledMax", "maximize"]


@dataclass(frozen=True)
class Budget:
    """How hard to look: evaluations for the structured and random phases, starts polished, max vertices."""

    structured: int = 200_000
    random: int = 50_000
    polish: int = 8
    max_vertices: int = 1024
    chunk: int = 50_000

    @staticmethod
    def fast() -> Budget:
        return Budget(structured=40_000, random=10_000, polish=3, max_vertices=256)


@dataclass(frozen=True)
class SampledMax:
    """The best value seen and where: ``value = f(argmax)``; ``evaluations`` counts every f evaluation."""

    value: float
    argmax: np.ndarray
    evaluations: int
    description: str


def _grid(lo: np.ndarray, hi: np.ndarray, count: int, rng: np.random.Generator) -> np.ndarray:
    """A grid of about ``count`` points over the box (random points when the box has many dimensions)."""
    d = len(lo)
    if d == 0:
        return np.zeros((1, 0))
    per = int(np.floor(count ** (1.0 / d)))
    if per >= 3 and d <= 4:
        axes = [np.linspace(lo[i], hi[i], per) for i in range(d)]
        return np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, d)
    return rng.uniform(lo, hi, size=(max(count, 1), d))


def maximize(
    f: Callable[[np.ndarray], np.ndarray],
    lo: np.ndarray,
    hi: np.ndarray,
    vertex_dims: np.ndarray,
    *,
    budget: Budget,
    rng: np.random.Generator,
) -> SampledMax:
    """Best value seen of ``f`` over the box ``[lo, hi]`` (f maps ``(B, D)`` to ``(B,)``; NaN never wins).

    Parameters
    ----------
    f : batched objective
    lo, hi : (D,) the box
    vertex_dims : indices of dimensions whose corners are enumerated
    """
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    D = len(lo)
    vertex_dims = np.asarray([i for i in vertex_dims if hi[i] > lo[i]], dtype=int)
    other = np.asarray([i for i in range(D) if i not in set(vertex_dims) and hi[i] > lo[i]], dtype=int)
    fixed = lo.copy()

    n_vert_all = 2 ** len(vertex_dims)
    if n_vert_all <= budget.max_vertices:
        corners = np.array(list(itertools.product([0, 1], repeat=len(vertex_dims))), dtype=float)
    else:
        corners = rng.integers(0, 2, size=(budget.max_vertices, len(vertex_dims))).astype(float)
    corners = corners.reshape(len(corners), len(vertex_dims))
    vert_vals = lo[vertex_dims] + corners * (hi[vertex_dims] - lo[vertex_dims])
    per_vertex = max(budget.structured // len(vert_vals), 1)
    sweep = _grid(lo[other], hi[other], per_vertex, rng)

    evaluations = 0
    best_vals: list[np.ndarray] = []
    best_pts: list[np.ndarray] = []
    keep = max(4 * budget.polish, 1)

    def consider(Z: np.ndarray) -> None:
        nonlocal evaluations
        for start in range(0, len(Z), budget.chunk):
            z = Z[start : start + budget.chunk]
            v = np.asarray(f(z), float)
            evaluations += len(z)
            v = np.where(np.isnan(v), -np.inf, v)
            top = np.argsort(v)[-keep:]
            best_vals.append(v[top])
            best_pts.append(z[top])

    # structured phase: vertices x sweep, in blocks so memory stays bounded
    block = max(budget.chunk // max(len(sweep), 1), 1)
    for start in range(0, len(vert_vals), block):
        vv = vert_vals[start : start + block]
        Z = np.repeat(fixed[None, :], len(vv) * len(sweep), axis=0)
        Z[:, vertex_dims] = np.repeat(vv, len(sweep), axis=0)
        Z[:, other] = np.tile(sweep, (len(vv), 1))
        consider(Z)
    # random interior phase
    if budget.random > 0:
        consider(rng.uniform(lo, hi, size=(budget.random, D)))

    vals = np.concatenate(best_vals)
    pts = np.concatenate(best_pts)
    order = np.argsort(vals)[::-1]
    best_v, best_z = float(vals[order[0]]), pts[order[0]].copy()

    # polishing: L-BFGS-B from distinct top candidates, gradient by one batched call per iteration
    span = np.where(hi > lo, hi - lo, 1.0)
    h = 1e-7 * span
    free = hi > lo
    starts: list[np.ndarray] = []
    for i in order if free.any() else ():  # nothing to polish over a single point (no free dimension)
        z = pts[i]
        if all(np.max(np.abs(z - s) / span) > 1e-3 for s in starts):
            starts.append(z)
        if len(starts) >= budget.polish:
            break

    def fun_and_grad(x: np.ndarray) -> tuple[float, np.ndarray]:
        nonlocal evaluations
        E = np.eye(D)[free] * h[free][:, None]
        Z = np.vstack([x[None, :], np.clip(x + E, lo, hi), np.clip(x - E, lo, hi)])
        v = np.asarray(f(Z), float)
        evaluations += len(Z)
        k = int(free.sum())
        step = (np.clip(x + E, lo, hi) - np.clip(x - E, lo, hi))[np.arange(k), np.flatnonzero(free)]
        g = np.zeros(D)
        with np.errstate(invalid="ignore", divide="ignore"):
            g[free] = np.where(step > 0, (v[1 : 1 + k] - v[1 + k :]) / step, 0.0)
        g = np.nan_to_num(g)
        val = v[0] if np.isfinite(v[0]) else -1e300
        return -val, -g

    for z0 in starts:
        try:
            res = minimize(
                fun_and_grad,
                z0,
                jac=True,
                method="L-BFGS-B",
                bounds=list(zip(lo, hi, strict=True)),
                options={"maxiter": 200, "ftol": 1e-13, "gtol": 1e-10},
            )
        except (ValueError, FloatingPointError):  # a degenerate start: keep what sampling found
            continue
        z = np.clip(res.x, lo, hi)
        v = float(np.asarray(f(z[None, :]))[0])
        evaluations += 1
        if np.isfinite(v) and v > best_v:
            best_v, best_z = v, z

    desc = (
        f"{len(vert_vals)} of {n_vert_all} parameter vertices x {len(sweep)} samples, "
        f"{budget.random} random points, {len(starts)} polished"
    )
    return SampledMax(best_v, best_z, evaluations, desc)
