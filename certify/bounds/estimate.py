"""Sampled estimates of every constant (MATH.md section 2): the best value seen, never a proof.

Each constant is a sup of a batched function over a box of search variables
``z = [joint angles that matter, uncertain parameters, direction v]``; `certify.bounds.sampling.maximize`
does the search. Structure used (each fact is tested): M and Vm do not depend on the first joint angle
(rotating the whole arm changes no distance), Vm_u(q, v) is linear in v (so sups over unit v are sups of
``||.|| / ||v||`` over a box of v). Which joint angles and which parameters each quantity depends on is
the manipulator's to say (`Manipulator.inertial_joints`, ``gravity_joints``, ``inertial_parameters``,
``gravity_parameters``: for a planar arm, M and Vm ignore the first joint angle, since rotating the whole arm
changes no distance, and G depends on every joint angle).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..model.manipulator import Manipulator
from ..model.parameters import ParameterBox
from ..model.trajectory import DesiredTrajectory
from ..progress import Event, Progress
from ..spec.types import Spec
from .constants import C_K_JOINTS, Bound, Constants
from .operating_set import OperatingSet
from .sampling import Budget, maximize

__all__ = ["GOAL_GRAVITY_NOISE", "estimate_constants", "SearchSpace"]

# a sampled G_u(q_goal) below this, relative to the static torques, is floating-point noise of a zero
GOAL_GRAVITY_NOISE = 1e-12



@dataclass(frozen=True)
class SearchSpace:
    """How ``z`` maps to ``(q, theta, v)``: which joints, which parameters, whether a direction follows."""

    arm: Manipulator
    joints: np.ndarray  # indices of the joint angles searched (others are 0)
    params: np.ndarray  # indices of theta searched (others nominal)
    with_v: bool
    joint_box: np.ndarray

    @property
    def lo(self) -> np.ndarray:
        b = self.arm.box
        parts = [self.joint_box[self.joints, 0], b.lo[self.params]]
        if self.with_v:
            parts.append(-np.ones(self.arm.n))
        return np.concatenate(parts)

    @property
    def hi(self) -> np.ndarray:
        b = self.arm.box
        parts = [self.joint_box[self.joints, 1], b.hi[self.params]]
        if self.with_v:
            parts.append(np.ones(self.arm.n))
        return np.concatenate(parts)

    @property
    def vertex_dims(self) -> np.ndarray:
        return len(self.joints) + np.arange(len(self.params))

    def split(self, z: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
        n = self.arm.n
        q = np.zeros((len(z), n))
        q[:, self.joints] = z[:, : len(self.joints)]
        theta = np.repeat(self.arm.theta_k[None, :], len(z), axis=0)
        k = len(self.joints) + len(self.params)
        theta[:, self.params] = z[:, len(self.joints) : k]
        v = z[:, k : k + n] if self.with_v else None
        return q, theta, v

    def describe(self, z: np.ndarray) -> dict:
        q, theta, v = self.split(z[None, :])
        out: dict = {"q": q[0].tolist()}
        out["theta"] = {self.arm.box.names[i]: float(theta[0, i]) for i in self.params}
        if v is not None:
            nv = np.linalg.norm(v[0])
            out["v"] = (v[0] / nv).tolist() if nv > 0 else v[0].tolist()
        return out


def _uncertain(box: ParameterBox, indices: tuple[int, ...]) -> np.ndarray:
    """The uncertain ones among ``indices``, increasing."""
    return np.array(sorted(i for i in indices if box.hi[i] > box.lo[i]), dtype=int)


def _spectral(A: np.ndarray) -> np.ndarray:
    return np.linalg.norm(A, ord=2, axis=(-2, -1))


def _sup(
    space: SearchSpace, f, budget: Budget, rng: np.random.Generator, sign: float = 1.0, what: str = ""
) -> Bound:
    """Run the search for ``sign * f`` and return the constant ``sign * best``."""
    chunk = max(1000, int(4e6 / ((space.arm.n + 1) * space.arm.n**3)))
    b = Budget(budget.structured, budget.random, budget.polish, budget.max_vertices, min(chunk, budget.chunk))

    def g(z: np.ndarray) -> np.ndarray:
        return sign * f(*space.split(z))

    res = maximize(g, space.lo, space.hi, space.vertex_dims, budget=b, rng=rng)
    value = sign * res.value
    return Bound(value, value, False, f"sampled{what}: {res.description}", space.describe(res.argmax),
                 res.evaluations)


def estimate_constants(
    spec: Spec,
    arm: Manipulator,
    trajectory: DesiredTrajectory,
    opset: OperatingSet,
    *,
    budget: Budget,
    seed: int = 0,
    progress: Progress | None = None,
) -> Constants:
    """Sample every constant of MATH.md section 2 over the operating set.

    ``bound == sampled`` and ``rigorous=False`` for the sampled ones; the exact ones (friction terms from
    the spec, the trajectory constants of a point-to-point move or of given bounds) are closed forms, still
    evaluated in floating point: no constant is rigorous yet.
    """
    rng = np.random.default_rng(seed)
    say = progress or (lambda _msg: None)
    box, n = arm.box, arm.n
    theta_k = arm.theta_k
    rest = list(arm.inertial_joints)  # the joints M and Vm depend on
    inertial = _uncertain(box, arm.inertial_parameters)
    gravitational = _uncertain(box, arm.gravity_parameters)
    all_q = np.array(arm.gravity_joints, dtype=int)  # the joints G depends on
    jb = opset.joint_box
    M_space = SearchSpace(arm, np.array(rest, dtype=int), inertial, False, jb)
    V_space = SearchSpace(arm, np.array(rest, dtype=int), inertial, True, jb)
    G_space = SearchSpace(arm, all_q, gravitational, False, jb)

    say(Event("constants", "m1, m2, m3 (inertia)"))
    m1 = _sup(M_space, lambda q, th, v: np.linalg.eigvalsh(arm.M(q, th))[:, 0], budget, rng, sign=-1.0)
    m2 = _sup(M_space, lambda q, th, v: np.linalg.eigvalsh(arm.M(q, th))[:, -1], budget, rng)
    m3 = _sup(M_space, lambda q, th, v: _spectral(arm.M(q, th) - arm.M(q, theta_k)), budget, rng)

    say(Event("constants", "c_u, c'_u (Coriolis)"))

    def vm_u(q, th, v):
        return arm.Vm(q, v, th) - arm.Vm(q, v, theta_k)

    def c_u(q, th, v):
        return _spectral(vm_u(q, th, v)) / np.linalg.norm(v, axis=-1)

    def c_u_prime(q, th, v):
        w = np.einsum("bkj,bj->bk", vm_u(q, th, v), v)
        return np.linalg.norm(w, axis=-1) / np.einsum("bj,bj->b", v, v)

    with np.errstate(invalid="ignore", divide="ignore"):
        cu = _sup(V_space, c_u, budget, rng)
        cup = _sup(V_space, c_u_prime, budget, rng)

    say(Event("constants", "g_u, L_g (gravity)"))
    measured = spec.controller.gravity_at_goal == "measured" and trajectory.goal is not None
    goal = trajectory.goal

    def G_u(q, th):
        return arm.G(q, th) - arm.G(q, theta_k)

    def g_u(q, th, v):
        val = G_u(q, th)
        if measured:  # the controller adds G(goal) - G_k(goal): what remains is G_u(q) - G_u(goal)
            val = val - G_u(np.broadcast_to(goal, q.shape), th)
        return np.linalg.norm(val, axis=-1)

    gu = _sup(G_space, g_u, budget, rng)
    L_g = _sup(G_space, lambda q, th, v: _spectral(arm.dG(q, th) - arm.dG(q, theta_k)), budget, rng)

    goal_gravity, goal_noise = None, 0.0
    if goal is not None:
        P_space = SearchSpace(arm, np.array([], dtype=int), gravitational, False, jb)
        small = Budget(2_000, 500, 2, budget.max_vertices)
        goal_gravity = _sup(
            P_space,
            lambda q, th, v: np.linalg.norm(G_u(np.broadcast_to(goal, q.shape), th), axis=-1),
            small,
            rng,
        )
        # the floating-point noise of that difference of two static torques: relative to their size
        # (at a few fixed poses and the box's ends, no random draw)
        qs = np.stack([np.asarray(goal, float), np.zeros(n), jb[:, 0], jb[:, 1]])
        ths = np.stack([theta_k, box.lo, box.hi])
        scale = float(np.max(np.linalg.norm(arm.G(qs[:, None, :], ths[None, :, :]), axis=-1)))
        goal_noise = GOAL_GRAVITY_NOISE * max(scale, 1.0)

    fric = spec.robot.friction
    vis = list(box.viscous)
    f_d = float(np.max(np.maximum(box.hi[vis] - theta_k[vis], theta_k[vis] - box.lo[vis]))) if n else 0.0
    f_s = float(np.linalg.norm(fric.coulomb))
    exact_traj = trajectory.spec.kind in ("point-to-point", "bounds")
    how = "closed form" if exact_traj else "sampled over t, polished"

    # the known model's Coriolis matrix over (q, unit v): its rows for the torque bound, its norm for c_k
    known_v = SearchSpace(arm, np.array(rest, dtype=int), np.array([], dtype=int), True, jb)
    feedforward: dict[str, tuple[Bound, ...]] = {}
    if spec.controller.limits.torque is not None:
        say(Event("constants", "feedforward torque bounds"))
        known_q = SearchSpace(arm, np.array(rest, dtype=int), np.array([], dtype=int), False, jb)
        known_g = SearchSpace(arm, all_q, np.array([], dtype=int), False, jb)
        small = Budget(20_000, 5_000, 2, 1)
        rows_M, rows_V, rows_G = [], [], []
        for i in range(n):
            rows_M.append(
                _sup(known_q, lambda q, th, v, i=i: np.linalg.norm(arm.M(q, th)[:, i], axis=-1), small, rng)
            )
            with np.errstate(invalid="ignore", divide="ignore"):
                rows_V.append(
                    _sup(
                        known_v,
                        lambda q, th, v, i=i: np.linalg.norm(arm.Vm(q, v, th)[:, i], axis=-1)
                        / np.linalg.norm(v, axis=-1),
                        small,
                        rng,
                    )
                )
            rows_G.append(_sup(known_g, lambda q, th, v, i=i: np.abs(arm.G(q, th)[:, i]), small, rng))
        feedforward = {
            "M_k_row": tuple(rows_M),
            "Vm_k_row": tuple(rows_V),
            "G_k": tuple(rows_G),
            "Fd_k": tuple(Bound.closed_form(theta_k[vis][i], "spec") for i in range(n)),
        }
        if measured:
            G_goal = SearchSpace(arm, np.array([], dtype=int), gravitational, False, jb)
            feedforward["G_u_goal"] = tuple(
                _sup(
                    G_goal,
                    lambda q, th, v, i=i: np.abs(G_u(np.broadcast_to(goal, q.shape), th)[:, i]),
                    Budget(2_000, 500, 2, budget.max_vertices),
                    rng,
                )
                for i in range(n)
            )

    # last, so that the samples of the constants above do not depend on it
    c_k = None
    if len(rest) <= C_K_JOINTS:  # the known Coriolis matrix, for Theorem 1's shifted function
        with np.errstate(invalid="ignore", divide="ignore"):
            c_k = _sup(known_v, lambda q, th, v: _spectral(arm.Vm(q, v, th)) / np.linalg.norm(v, axis=-1),
                       budget, rng)

    return Constants(
        m1=m1,
        m2=m2,
        m3=m3,
        lambda3=Bound(trajectory.lambda3, trajectory.lambda3, False, how),
        v_d=Bound(trajectory.v_d, trajectory.v_d, False, how),
        c_u=cu,
        c_u_prime=cup,
        g_u=gu,
        f_d=Bound.closed_form(f_d, "spec: max_i |Fd_i - Fd_k,i|"),
        f_s=Bound.closed_form(f_s, "spec: ||coulomb||"),
        t_d=Bound.closed_form(float(fric.disturbance), "spec: disturbance"),
        L_g=L_g,
        radius=opset.radius,
        rest_radius=opset.rest_radius,
        goal_gravity=goal_gravity,
        goal_gravity_noise=goal_noise,
        feedforward=feedforward,
        c_k=c_k,
    )
