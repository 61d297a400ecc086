"""The sampled constants against an independent dense sample (MATH.md sections 2 and 7).

For each shipped problem: a regular grid over the joint angles the constant depends on (M and Vm on
q_2..q_n — rotating the whole arm changes no distance, checked below —, G on every joint), crossed with
every vertex of the uncertain parameters and, for c_u and c'_u, a dense set of unit directions (half a
circle / a Fibonacci hemisphere / a seeded sample of the half 3-sphere: both functions are even in v).
Two assertions per constant:

- soundness: the dense value does not beat the sampled one by more than the sampling slack (a sup must not
  be exceeded, the inf m1 must not be undercut): anything more means the sampler missed the extreme;
- agreement: ``|sampled / dense - 1| <= 2 %`` (the grid is coarse, so the sampled value, polished, may be
  slightly larger than the grid's best; more than 2 % would mean the grid or the sampler is off).

Vertices only: for the shipped problems M, Vm and G are linear in every uncertain parameter (masses,
inertias, payload), so the norms' extremes over the parameter box sit at its vertices.
"""

from __future__ import annotations

import functools
import itertools

import numpy as np
import pytest

from .sampler import ABS, REL, Problem

AGREEMENT = 0.02

# grid sizes: points per joint angle, directions (kept so that the whole file runs well under a minute)
M_GRID = {2: 2001, 3: 121, 4: 31}
V_GRID = {2: 721, 3: 41, 4: 13}
V_DIRS = {2: 360, 3: 600, 4: 600}
G_GRID = {2: 181, 3: 25, 4: 11}


# --------------------------------------------------------------------------------------------------------
# the dense sample
# --------------------------------------------------------------------------------------------------------
def _cached(fn):
    """Compute once per problem (keyed by name) and session."""
    memo: dict[str, dict[str, float]] = {}

    @functools.wraps(fn)
    def wrapper(P: Problem) -> dict[str, float]:
        if P.name not in memo:
            memo[P.name] = fn(P)
        return memo[P.name]

    return wrapper


def _vertices(P: Problem) -> np.ndarray:
    """Every vertex of the uncertain parameters, as full theta rows (V, P)."""
    box, idx = P.arm.box, P.uncertain
    assert len(idx) <= 8, "too many uncertain parameters for an exhaustive vertex enumeration"
    corners = np.array(list(itertools.product([0, 1], repeat=len(idx))), float).reshape(-1, len(idx))
    theta = np.repeat(P.arm.theta_k[None, :], len(corners), axis=0)
    theta[:, idx] = box.lo[idx] + corners * (box.hi[idx] - box.lo[idx])
    return theta


def _grid(P: Problem, joints: list[int], per: int) -> np.ndarray:
    """A regular grid (K, n) over the joint box in ``joints`` (other joints at 0)."""
    jb = P.joint_box
    axes = [np.linspace(jb[j, 0], jb[j, 1], per) for j in joints]
    pts = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, len(joints))
    q = np.zeros((len(pts), P.n))
    q[:, joints] = pts
    return q


def _directions(n: int, count: int) -> np.ndarray:
    """Unit directions (count, n) covering half the sphere (v and -v give the same values)."""
    if n == 2:
        a = np.linspace(0.0, np.pi, count, endpoint=False)
        return np.stack([np.cos(a), np.sin(a)], axis=1)
    if n == 3:
        i = np.arange(count) + 0.5
        z = i / count
        phi = i * np.pi * (3.0 - np.sqrt(5.0))
        r = np.sqrt(1.0 - z * z)
        return np.stack([r * np.cos(phi), r * np.sin(phi), z], axis=1)
    # n >= 4: a seeded uniform sample of the half sphere (no lattice as even is simple there)
    v = np.random.default_rng(4).normal(size=(count, n))
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    return np.where(v[:, -1:] < 0, -v, v)


def _cross(q: np.ndarray, thetas: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Every (q, theta) pair: q repeated per vertex."""
    Q = np.repeat(q, len(thetas), axis=0)
    T = np.tile(thetas, (len(q), 1))
    return Q, T


def _sym_norm(A: np.ndarray) -> np.ndarray:
    """Spectral norm of symmetric matrices: max |eigenvalue|."""
    ev = np.linalg.eigvalsh(A)
    return np.maximum(np.abs(ev[..., 0]), np.abs(ev[..., -1]))


@_cached
def dense_inertia(P: Problem) -> dict[str, float]:
    arm = P.arm
    q = _grid(P, list(range(1, P.n)), M_GRID[P.n])
    Q, T = _cross(q, _vertices(P))
    M = arm.M(Q, T)
    Mk = np.repeat(arm.M(q, arm.theta_k), len(T) // len(q), axis=0)
    ev = np.linalg.eigvalsh(M)
    return {"m1": float(ev[:, 0].min()), "m2": float(ev[:, -1].max()), "m3": float(_sym_norm(M - Mk).max())}


@_cached
def dense_coriolis(P: Problem) -> dict[str, float]:
    """c'_u = max ||Vm_u(q, v) v||, c_u = max ||Vm_u(q, v)|| over grid x vertices x unit directions.

    Exact spectral norms are computed only where the Frobenius norm (an upper bound) reaches the grid's
    c'_u (a lower bound on c_u's grid maximum, as ``||Vm_u(v) v|| <= ||Vm_u(v)||``): this prunes nothing
    that could be the maximum.
    """
    arm, n = P.arm, P.n
    q = _grid(P, list(range(1, n)), V_GRID[n])
    Q, T = _cross(q, _vertices(P))
    ck = np.repeat(arm.christoffel(q, arm.theta_k), len(T) // len(q), axis=0)
    cu = arm.christoffel(Q, T) - ck  # (B, i, j, k): Vm_u(q, v)_kj = sum_i c_ijk v_i
    V = _directions(n, V_DIRS[n])
    lin = cu.transpose(0, 1, 3, 2).reshape(len(cu), n, n * n)  # [b, i, (k, j)]: Vm_u(v) = v @ lin
    bil = cu.reshape(len(cu), n * n, n)  # [b, (i, j), k]: Vm_u(v) v = (v v') @ bil
    VV = np.einsum("di,dj->dij", V, V).reshape(len(V), n * n)
    cup, frob = 0.0, []
    chunk = max(1, 2_000_000 // len(V))
    for s in range(0, len(cu), chunk):
        w = VV[None] @ bil[s : s + chunk]  # (b, d, n)
        cup = max(cup, float(np.sqrt((w * w).sum(-1)).max()))
        Vm = V[None] @ lin[s : s + chunk]  # (b, d, n * n)
        frob.append(np.sqrt((Vm * Vm).sum(-1)))
    frob = np.concatenate(frob)
    if frob.max() == 0.0:  # no inertial uncertainty: Vm_u == 0
        return {"c_u": 0.0, "c_u_prime": 0.0}
    b, d = np.nonzero(frob >= cup)
    Vm = np.einsum("sijk,si->skj", cu[b], V[d])
    return {"c_u": float(np.linalg.norm(Vm, ord=2, axis=(-2, -1)).max()), "c_u_prime": cup}


@_cached
def dense_gravity(P: Problem) -> dict[str, float]:
    arm = P.arm
    q = _grid(P, list(range(P.n)), G_GRID[P.n])
    Q, T = _cross(q, _vertices(P))
    rep = len(T) // len(q)
    Gu = arm.G(Q, T) - np.repeat(arm.G(q, arm.theta_k), rep, axis=0)
    if P.measured:
        goal = np.broadcast_to(P.traj.goal, Q.shape)
        Gu = Gu - (arm.G(goal, T) - arm.G(goal, arm.theta_k))
    dGu = arm.dG(Q, T) - np.repeat(arm.dG(q, arm.theta_k), rep, axis=0)
    return {"g_u": float(np.linalg.norm(Gu, axis=-1).max()), "L_g": float(_sym_norm(dGu).max())}


DENSE = {
    "m1": dense_inertia,
    "m2": dense_inertia,
    "m3": dense_inertia,
    "c_u": dense_coriolis,
    "c_u_prime": dense_coriolis,
    "g_u": dense_gravity,
    "L_g": dense_gravity,
}


# --------------------------------------------------------------------------------------------------------
# the tests
# --------------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("name", list(DENSE))
def test_sampled_constant_agrees_with_a_dense_sample(problem_case, name):
    P = problem_case
    if P.n not in M_GRID:  # a regular grid over 5 or more joint angles is out of reach
        pytest.skip(f"no dense grid for {P.n} joints (the spatial arms: tests/model/spatial)")
    sampled = getattr(P.constants, name).sampled
    dense = DENSE[name](P)[name]
    where = f"{P.name}: {name} sampled {sampled!r}, dense {dense!r}"
    if name == "m1":  # an inf: the dense minimum must not undercut the sampled one
        assert dense >= sampled * (1.0 - REL) - ABS, f"soundness: {where}"
    else:
        assert dense <= sampled * (1.0 + REL) + ABS, f"soundness: {where}"
    if dense == 0.0:
        assert abs(sampled) <= ABS, where
    else:
        assert abs(sampled / dense - 1.0) <= AGREEMENT, f"disagreement beyond {AGREEMENT:.0%}: {where}"


def test_inertia_and_coriolis_do_not_depend_on_the_first_joint(problem_case):
    """The structure the dense grids use: M and Vm are invariant under rotating the whole arm."""
    P = problem_case
    rng = np.random.default_rng(3)
    jb = P.joint_box
    q = rng.uniform(jb[:, 0], jb[:, 1], size=(200, P.n))
    q0 = q.copy()
    q0[:, 0] = 0.0
    theta = _vertices(P)[rng.integers(0, len(_vertices(P)), size=200)]
    v = rng.normal(size=(200, P.n))
    M, M0 = P.arm.M(q, theta), P.arm.M(q0, theta)
    assert np.allclose(M, M0, rtol=0, atol=1e-12 * np.abs(M).max())
    Vm, Vm0 = P.arm.Vm(q, v, theta), P.arm.Vm(q0, v, theta)
    assert np.allclose(Vm, Vm0, rtol=0, atol=1e-12 * max(np.abs(Vm).max(), 1.0))
