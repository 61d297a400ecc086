"""Independent checks of every inequality the proof uses (MATH.md section 7), shared by the hypothesis
property tests (`test_inequalities`) and the plain seeded sampler that must catch deliberately shrunk
constants (`test_checks_can_fail`).

Every check is vectorised over a batch of states and returns, per inequality ``lhs <= rhs``, the
*relative excess* ``(lhs - rhs - ABS) / scale`` (``scale`` = ``|rhs|`` unless stated; for a ratio-type
inequality the excess is ``lhs / rhs - 1``). An inequality holds up to the sampling slack iff its excess is
``<= REL``; `worst` returns the largest excess seen (the worst ratio minus one). States that the constants
do not cover (``q = q_d - E`` outside the joint box) get ``-inf``. For (16b), whose right side changes sign,
``scale`` is the sum of the absolute values of its terms, ``||y|| (xi0 + xi1 ||y|| + xi2 ||y||^2)``.

Nothing here reuses how `certify.bounds` searched for the constants: states are drawn directly, the model
is evaluated at them, and V*dot comes from the true closed loop (controller (14) applied to the true plant
at the true parameters, with Coulomb friction and disturbance), not from (18).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from certify.bounds import Constants, operating_set
from certify.model import control_torque
from certify.theorems import Lemma
from certify.theorems.levelset import shifted_plane, vdot_plane, vdot_shifted, w_bound

REL = 1e-6  # sampling slack, relative: the constants are sampled sups (best seen + polishing)
ABS = 1e-12  # and absolute
T_MAX = 100.0  # times are drawn in [0, T_MAX]
Y_FACTOR = 3.0  # ||S|| (and ||E||, see `Problem.e_max`) up to Y_FACTOR times the ultimate bound on ||y||


# --------------------------------------------------------------------------------------------------------
# the problem under test
# --------------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Problem:
    """One shipped problem's outcome, with the constants / Lemma numbers the checks compare against.

    ``constants`` and ``lemma`` default to the outcome's; `with_constants` / `with_lemma` give a copy with
    deliberately wrong ones (test_checks_can_fail).
    """

    name: str
    outcome: object
    constants: Constants
    lemma: Lemma | None
    rest: tuple[float, float] | None  # Theorem 2's (xi1*, xi2*) when it applies

    @staticmethod
    def of(name: str, outcome) -> Problem:
        lem = outcome.design.lemma if outcome.design is not None else None
        t2 = outcome.theorem2
        rest = (t2.rest.xi1, t2.rest.xi2) if t2 is not None and t2.rest is not None else None
        return Problem(name, outcome, outcome.constants, lem, rest)

    def with_constants(self, **changes) -> Problem:
        return dataclasses.replace(self, constants=dataclasses.replace(self.constants, **changes))

    def with_lemma(self, **changes) -> Problem:
        return dataclasses.replace(self, lemma=dataclasses.replace(self.lemma, **changes))

    # --- shorthands -------------------------------------------------------------------------------------
    @property
    def spec(self):
        return self.outcome.spec

    @property
    def arm(self):
        return self.outcome.arm

    @property
    def traj(self):
        return self.outcome.trajectory

    @property
    def n(self) -> int:
        return self.arm.n

    @property
    def design(self):
        return self.outcome.design

    @property
    def opset(self):
        return operating_set(self.spec.robot, self.traj)

    @property
    def joint_box(self) -> np.ndarray:
        return self.opset.joint_box

    @property
    def uncertain(self) -> np.ndarray:
        return self.arm.box.uncertain

    @property
    def measured(self) -> bool:
        return self.spec.controller.gravity_at_goal == "measured" and self.traj.goal is not None

    @property
    def coulomb(self) -> np.ndarray:
        return np.array(self.spec.robot.friction.coulomb, float)

    @property
    def disturbance(self) -> float:
        return float(self.spec.robot.friction.disturbance)

    @property
    def y_max(self) -> float:
        """Largest ||S|| drawn: a few times the ultimate bound on ||y||."""
        u = self.design.ultimate
        base = u.ultimate_y if u.ultimate_y is not None and math.isfinite(u.ultimate_y) else 1.0
        return Y_FACTOR * base

    @property
    def e_max(self) -> float:
        """Largest ||E|| drawn: y_max, capped at twice the joint-limit radius (beyond, q leaves the box)."""
        if not self.opset.limited:
            return self.y_max
        width = float(np.min(self.joint_box[:, 1] - self.joint_box[:, 0]))
        return min(self.y_max, max(2.0 * self.opset.radius, 0.1 * width))

    def inside(self, q: np.ndarray) -> np.ndarray:
        """Whether q (B, n) lies in the joint box (always, for periodic joints)."""
        if not self.opset.limited:
            return np.ones(len(q), bool)
        jb = self.joint_box
        return np.all((q >= jb[:, 0]) & (q <= jb[:, 1]), axis=-1)


# --------------------------------------------------------------------------------------------------------
# helpers
# --------------------------------------------------------------------------------------------------------
def excess(lhs, rhs, scale=None) -> np.ndarray:
    """Relative excess of ``lhs <= rhs``: ``(lhs - rhs - ABS) / scale`` (``scale = |rhs|`` by default)."""
    lhs, rhs = np.asarray(lhs, float), np.asarray(rhs, float)
    lhs, rhs = np.broadcast_arrays(lhs, rhs)
    scale = np.abs(rhs) if scale is None else np.broadcast_to(np.asarray(scale, float), lhs.shape)
    d = lhs - rhs - ABS
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):  # tiny scales: -inf / +inf is right
        r = d / scale
    return np.where(scale > 0, r, np.where(d > 0, np.inf, -1.0))


def spectral(A: np.ndarray) -> np.ndarray:
    return np.linalg.norm(A, ord=2, axis=(-2, -1))


def norm(x: np.ndarray) -> np.ndarray:
    return np.linalg.norm(x, axis=-1)


def mv(A: np.ndarray, x: np.ndarray) -> np.ndarray:
    return np.einsum("...kj,...j->...k", A, x)


def quad(x: np.ndarray, A: np.ndarray, y: np.ndarray) -> np.ndarray:
    return np.einsum("...k,...kj,...j->...", x, A, y)


def _masked(out: dict[str, np.ndarray], ok: np.ndarray) -> dict[str, np.ndarray]:
    return {k: np.where(ok, v, -np.inf) for k, v in out.items()}


def full_theta(P: Problem, values: np.ndarray) -> np.ndarray:
    """theta (B, P): nominal everywhere, ``values`` (B, len(uncertain)) in the uncertain entries."""
    values = np.atleast_2d(np.asarray(values, float))
    theta = np.repeat(P.arm.theta_k[None, :], len(values), axis=0)
    theta[:, P.uncertain] = values
    return theta


# --------------------------------------------------------------------------------------------------------
# the inequalities
# --------------------------------------------------------------------------------------------------------
def inertia_checks(P: Problem, q, theta) -> dict[str, np.ndarray]:
    """``m1 I <= M(q, theta) <= m2 I`` and ``||M(q, theta) - M(q, theta_k)|| <= m3``."""
    arm, c = P.arm, P.constants
    M = arm.M(q, theta)
    ev = np.linalg.eigvalsh(M)
    Mu = M - arm.M(q, arm.theta_k)
    out = {
        "m1": excess(c.m1.bound, ev[:, 0], scale=np.abs(ev[:, 0])),
        "m2": excess(ev[:, -1], c.m2.bound),
        "m3": excess(spectral(Mu), c.m3.bound),
    }
    return _masked(out, P.inside(q))


def coriolis_checks(P: Problem, q, theta, v) -> dict[str, np.ndarray]:
    """``||Vm_u(q, v)|| <= c_u ||v||`` and ``||Vm_u(q, v) v|| <= c'_u ||v||^2`` (v any, not only unit)."""
    arm, c = P.arm, P.constants
    Vu = arm.Vm(q, v, theta) - arm.Vm(q, v, arm.theta_k)
    nv = norm(v)
    out = {
        "c_u": excess(spectral(Vu), c.c_u.bound * nv),
        "c_u_prime": excess(norm(mv(Vu, v)), c.c_u_prime.bound * nv * nv),
    }
    return _masked(out, P.inside(q))


def gravity_u(P: Problem, q, theta) -> np.ndarray:
    """G_u(q), minus G_u(goal) when the controller adds the measured goal gravity."""
    arm = P.arm
    Gu = arm.G(q, theta) - arm.G(q, arm.theta_k)
    if P.measured:
        goal = np.broadcast_to(P.traj.goal, np.shape(q))
        Gu = Gu - (arm.G(goal, theta) - arm.G(goal, arm.theta_k))
    return Gu


def gravity_checks(P: Problem, q, theta) -> dict[str, np.ndarray]:
    """``||G_u(q)|| <= g_u`` and ``||dG_u/dq|| <= L_g``."""
    arm, c = P.arm, P.constants
    dGu = arm.dG(q, theta) - arm.dG(q, arm.theta_k)
    out = {
        "g_u": excess(norm(gravity_u(P, q, theta)), c.g_u.bound),
        "L_g": excess(spectral(dGu), c.L_g.bound),
    }
    return _masked(out, P.inside(q))


def trajectory_checks(P: Problem, t) -> dict[str, np.ndarray]:
    """``||qd_d(t)|| <= v_d``, ``||qdd_d(t)|| <= lambda3`` (explicit trajectories), and ``q_d(t)`` in the
    trajectory's position box (from which the joint-limit radius is computed), in rad."""
    c, traj = P.constants, P.traj
    q_d = traj.q(t)
    pb = traj.position_box
    out_of_box = np.max(np.maximum(pb[:, 0] - q_d, q_d - pb[:, 1]), axis=-1)
    return {
        "v_d": excess(norm(traj.qd(t)), c.v_d.bound),
        "lambda3": excess(norm(traj.qdd(t)), c.lambda3.bound),
        "position_box": excess(out_of_box, 0.0, scale=1.0),
    }


@dataclass(frozen=True)
class LoopState:
    """A batch of closed-loop states: time, true parameters, errors, friction and disturbance choice.

    adversarial : (B,) use ``Fs_i = coulomb_i sign(a_i)`` and ``Td = t_d a / ||a||`` with ``a`` the
    direction that hurts the inequality checked (S for V*dot, the rest of N_u for (13a)); otherwise
    ``Fs = coulomb * fs_unit`` (entries in [-1, 1]) and ``Td = t_d * td_unit`` (``||td_unit|| <= 1``).
    """

    t: np.ndarray  # (B,)
    theta: np.ndarray  # (B, P)
    E: np.ndarray  # (B, n)
    S: np.ndarray  # (B, n)
    adversarial: np.ndarray  # (B,) bool
    fs_unit: np.ndarray  # (B, n)
    td_unit: np.ndarray  # (B, n)

    def row(self, i: int) -> dict:
        return {f.name: np.asarray(getattr(self, f.name))[i].tolist() for f in dataclasses.fields(self)}


def _friction(P: Problem, s: LoopState, align: np.ndarray) -> np.ndarray:
    """Fs + Td (B, n), Coulomb within its bounds and ||Td|| <= disturbance (see `LoopState`)."""
    na = norm(align)[:, None]
    with np.errstate(divide="ignore", invalid="ignore"):
        unit = np.where(na > 0, align / na, 0.0)
    fs = np.where(s.adversarial[:, None], P.coulomb * np.sign(align), P.coulomb * s.fs_unit)
    td = P.disturbance * np.where(s.adversarial[:, None], unit, s.td_unit)
    return fs + td


def _kinematics(P: Problem, s: LoopState, at_rest: bool = False):
    traj = P.traj
    if at_rest:
        q_d = np.broadcast_to(traj.goal, s.E.shape)
        qd_d = qdd_d = np.zeros_like(s.E)
    else:
        q_d, qd_d, qdd_d = traj.q(s.t), traj.qd(s.t), traj.qdd(s.t)
    a = P.lemma.alpha
    Edot = s.S - a * s.E
    q = q_d - s.E
    qd = qd_d - Edot
    return q, qd, q_d, qd_d, qdd_d, Edot


def lemma13_checks(P: Problem, s: LoopState) -> dict[str, np.ndarray]:
    """(13a) ``||N_u|| <= beta0 + beta1 ||y|| + beta2 ||y||^2``,
    (13b) ``||Vm_u(q, qd)|| <= beta3 + beta4 ||y||``, and ``||Edot|| <= k_alpha ||y||``.

    ``N_u = Vm_u(q, qd) qd + G_u(q) + (Fd - Fd_k) qd + Fs + Td`` at ``q = q_d - E``, ``qd = qd_d - Edot``.
    """
    arm, b = P.arm, P.lemma.betas
    q, qd, *_ = _kinematics(P, s)
    Vu = arm.Vm(q, qd, s.theta) - arm.Vm(q, qd, arm.theta_k)
    base = mv(Vu, qd) + gravity_u(P, q, s.theta) + (arm.viscous(s.theta) - arm.viscous(arm.theta_k)) * qd
    N_u = base + _friction(P, s, base)
    ny = np.sqrt(norm(s.E) ** 2 + norm(s.S) ** 2)
    Edot = s.S - P.lemma.alpha * s.E
    out = {
        "13a": excess(norm(N_u), b.beta0 + b.beta1 * ny + b.beta2 * ny * ny),
        "13b": excess(spectral(Vu), b.beta3 + b.beta4 * ny),
        "k_alpha": excess(norm(Edot), math.sqrt(1.0 + P.lemma.alpha**2) * ny),
    }
    return _masked(out, P.inside(q))


def closed_loop(P: Problem, s: LoopState, at_rest: bool = False):
    """V* and V*dot from the TRUE closed loop: controller (14) (known model) applied to the true plant.

    Returns ``(q, V, Vdot, parts)`` (parts: the terms (16b)'s proof bounds one by one), with
    ``Vdot = S' M Sdot + 1/2 S' Mdot S + E' Kp Edot``, ``Sdot = Edd + alpha Edot``,
    ``Edd = qdd_d - qdd``, qdd from `Manipulator.forward_dynamics` with Coulomb + disturbance torques.
    """
    arm, d = P.arm, P.design
    a, Kp, Kv = P.lemma.alpha, d.Kp, d.Kv
    q, qd, q_d, qd_d, qdd_d, Edot = _kinematics(P, s, at_rest)
    offset = 0.0
    if P.measured:
        goal = np.broadcast_to(P.traj.goal, q.shape)
        offset = arm.G(goal, s.theta) - arm.G(goal, arm.theta_k)
    T = control_torque(arm, a, Kp, Kv, q, qd, q_d, qd_d, qdd_d, gravity_offset=offset)
    extra = 0.0 if at_rest else _friction(P, s, s.S)
    qdd = arm.forward_dynamics(q, qd, T, s.theta, extra=extra)
    Edd = qdd_d - qdd
    Sdot = Edd + a * Edot
    M = arm.M(q, s.theta)
    Mdot = np.einsum("...jkl,...j->...kl", arm.dM(q, s.theta), qd)
    EKE = np.einsum("...k,kj,...j->...", s.E, Kp, s.E)
    V = 0.5 * quad(s.S, M, s.S) + 0.5 * EKE
    Vdot = quad(s.S, M, Sdot) + 0.5 * quad(s.S, Mdot, s.S) + np.einsum("...k,kj,...j->...", s.E, Kp, Edot)
    parts = {
        "Wdot": quad(s.S, M, Sdot) + 0.5 * quad(s.S, Mdot, s.S),  # W = S' M S / 2
        "SMS": quad(s.S, M, s.S),
        "EKE": EKE,
        "damping": np.einsum("...k,kj,...j->...", s.S, Kv, s.S) + a * EKE,  # S' Kv S + alpha E' Kp E
        "M_u_term": quad(s.S, M - arm.M(q, arm.theta_k), qdd_d + a * Edot),  # S' M_u (qdd_d + alpha Edot)
        "M": M, "Mdot": Mdot, "Sdot": Sdot, "Edot": Edot,  # for the shifted function's checks
    }
    return q, V, Vdot, parts


#: the shifts of Theorem 1's shifted function the sampler checks, as shares of alpha
SHIFT_SHARES = (0.125, 0.375, 0.5, 0.75)


def shifted_loop(P: Problem, s: LoopState, parts: dict, b: float):
    """``(||Z||, V_b, V_b dot)`` of the shifted function ``V_b = Z'M Z / 2 + E'(Kp + (alpha - b) Kv) E / 2``,
    ``Z = Edot + b E``, from the true closed loop (`closed_loop`'s parts)."""
    a, d = P.lemma.alpha, P.design
    delta = a - b
    K = d.Kp + delta * d.Kv
    Z = s.S - delta * s.E
    Zdot = parts["Sdot"] - delta * parts["Edot"]
    EKE = np.einsum("...k,kj,...j->...", s.E, K, s.E)
    Vb = 0.5 * quad(Z, parts["M"], Z) + 0.5 * EKE
    Vbdot = (quad(Z, parts["M"], Zdot) + 0.5 * quad(Z, parts["Mdot"], Z)
             + np.einsum("...k,kj,...j->...", s.E, K, parts["Edot"]))
    return norm(Z), Vb, Vbdot


def lyapunov_checks(P: Problem, s: LoopState) -> dict[str, np.ndarray]:
    """(16a) ``lambda_L ||y||^2 <= V* <= lambda_U ||y||^2``,
    (16b) ``V*dot <= ||y|| (xi0 - xi1 ||y|| + xi2 ||y||^2)``,
    and the steps of (16b)'s proof and the bounds on ||E||, ||S|| that Theorem 1 reads off V*."""
    L, c = P.lemma, P.constants
    q, V, Vdot, parts = closed_loop(P, s)
    nE, nS = norm(s.E), norm(s.S)
    ny = np.sqrt(nE**2 + nS**2)
    rhs = ny * (L.xi0 - L.xi1 * ny + L.xi2 * ny * ny)
    scale = ny * (abs(L.xi0) + abs(L.xi1) * ny + abs(L.xi2) * ny * ny)
    m3 = c.m3.bound
    out = {
        "16a_lower": excess(L.lambda_L * ny * ny, V),
        "16a_upper": excess(V, L.lambda_U * ny * ny),
        "16b": excess(Vdot, rhs, scale=scale),
        # the steps of (16b)'s proof, and what the ultimate bounds on ||E||, ||S|| use:
        "s3": excess(L.s3 * ny * ny, parts["damping"]),  # S' Kv S + alpha E' Kp E >= s3 ||y||^2
        "lambda2": excess(np.abs(parts["M_u_term"]), m3 * (c.lambda3.bound * nS + L.lambda2 * ny * ny)),
        "V_E": excess(0.5 * L.kp_min * nE * nE, V),  # V* >= lambda_min(Kp) ||E||^2 / 2
        "V_S": excess(0.5 * c.m1.bound * nS * nS, V),  # V* >= m1 ||S||^2 / 2
    }
    if L.plane is not None:  # the plane bound V*dot <= P(||E||, ||S||), and W's for the bound on ||S||
        pl = L.plane
        damping = pl.alpha * pl.kp * nE * nE + pl.kv * nS * nS
        out["16b_plane"] = excess(Vdot, vdot_plane(pl, nE, nS), scale=damping + abs(vdot_plane(pl, nE, nS)))
        rhs_w = w_bound(pl, nE, nS)
        out["Wdot"] = excess(parts["Wdot"], rhs_w, scale=pl.kv * nS * nS + abs(rhs_w))
        out["V_U"] = excess(V, 0.5 * pl.m2 * nS * nS + 0.5 * pl.kp_top * nE * nE)  # V* <= V*_U(||E||, ||S||)
        if L.c_k is not None:  # the shifted function: V_b dot <= P_b(||E||, ||Z||), and V_b's bounds
            for share in SHIFT_SHARES:
                sp = shifted_plane(pl, share * pl.alpha, L.c_k, c.m1.bound, L.kv_max)
                nZ, Vb, Vbdot = shifted_loop(P, s, parts, sp.b)
                Pb = vdot_shifted(sp, nE, nZ)
                damp = sp.b * sp.k * nE * nE + (pl.kv + (pl.alpha - sp.b) * sp.m1) * nZ * nZ
                out[f"shifted_{share:g}"] = excess(Vbdot, Pb, scale=damp + abs(Pb))
                out[f"shifted_{share:g}_U"] = excess(Vb, 0.5 * pl.m2 * nZ * nZ + 0.5 * sp.k_top * nE * nE)
                out[f"shifted_{share:g}_E"] = excess(0.5 * sp.k * nE * nE, Vb)
    return _masked(out, P.inside(q))


def rest_checks(P: Problem, s: LoopState) -> dict[str, np.ndarray]:
    """Theorem 2 at rest (qd_d = qdd_d = 0, q_d = goal, F = 0): ``||G_u(q)|| <= L_g ||E||`` and
    ``V*dot <= -||y||^2 (xi1* - xi2* ||y||)``. Only where Theorem 2 applies (`Problem.rest`)."""
    xi1, xi2 = P.rest
    q, _, Vdot, _ = closed_loop(P, s, at_rest=True)
    nE = norm(s.E)
    ny = np.sqrt(nE**2 + norm(s.S) ** 2)
    out = {
        "G_u_lipschitz": excess(norm(gravity_u(P, q, s.theta)), P.constants.L_g.bound * nE),
        "16b_rest": excess(Vdot, -ny * ny * (xi1 - xi2 * ny), scale=ny * ny * (abs(xi1) + abs(xi2) * ny)),
    }
    return _masked(out, P.inside(q))


# --------------------------------------------------------------------------------------------------------
# the plain, seeded sampler
# --------------------------------------------------------------------------------------------------------
def random_theta(P: Problem, rng: np.random.Generator, count: int) -> np.ndarray:
    """Vertices first: half the states at a random vertex of the box (every uncertain entry at lo or hi: with
    many uncertain entries the extremes sit at corners a mixed draw rarely reaches), the rest with each entry
    at lo or hi with probability 0.4 each, else uniform inside."""
    box, idx = P.arm.box, P.uncertain
    lo, hi = box.lo[idx], box.hi[idx]
    u = rng.uniform(size=(count, len(idx)))
    vals = np.where(u < 0.4, lo, np.where(u < 0.8, hi, rng.uniform(lo, hi, size=(count, len(idx)))))
    corner = np.arange(count) < count // 2
    vals[corner] = np.where(u[corner] < 0.5, lo, hi)
    return full_theta(P, vals)


def random_q(P: Problem, rng: np.random.Generator, count: int) -> np.ndarray:
    jb = P.joint_box
    return rng.uniform(jb[:, 0], jb[:, 1], size=(count, P.n))


def random_times(P: Problem, rng: np.random.Generator, count: int) -> np.ndarray:
    t = rng.uniform(0.0, T_MAX, size=count)
    if P.traj.rest_time is not None and P.traj.rest_time > 0:  # half of them while it moves
        t[: count // 2] = rng.uniform(0.0, P.traj.rest_time, size=count // 2)
    return t


def _radii(rng: np.random.Generator, count: int, rmax: float) -> np.ndarray:
    """Half uniform in [0, rmax], half log-uniform in [1e-4 rmax, rmax]."""
    r = rng.uniform(0.0, 1.0, size=count)
    r[::2] = 10.0 ** rng.uniform(-4.0, 0.0, size=len(r[::2]))
    return rmax * r


def _ball(rng: np.random.Generator, count: int, n: int, rmax: float) -> np.ndarray:
    d = rng.normal(size=(count, n))
    d /= np.maximum(norm(d), 1e-300)[:, None]
    return d * _radii(rng, count, rmax)[:, None]


def random_loop_states(P: Problem, rng: np.random.Generator, count: int) -> LoopState:
    n = P.n
    u = rng.uniform(size=(count, n))
    fs_unit = np.where(u < 0.4, -1.0, np.where(u < 0.8, 1.0, rng.uniform(-1, 1, size=(count, n))))
    td = rng.normal(size=(count, n))
    td = td / norm(td)[:, None] * rng.uniform(0, 1, size=(count, 1)) ** (1 / n)
    return LoopState(
        t=random_times(P, rng, count),
        theta=random_theta(P, rng, count),
        E=_ball(rng, count, n, P.e_max),
        S=_ball(rng, count, n, P.y_max),
        adversarial=rng.uniform(size=count) < 0.5,
        fs_unit=fs_unit,
        td_unit=td,
    )


GROUPS = ("inertia", "coriolis", "gravity", "trajectory", "lemma13", "lyapunov", "rest")


def check_group(P: Problem, group: str, rng: np.random.Generator, count: int):
    """Draw ``count`` states for ``group`` and return ``(excess dict, state description function)``."""
    if group in ("inertia", "coriolis", "gravity"):
        q, theta = random_q(P, rng, count), random_theta(P, rng, count)
        if group == "inertia":
            return inertia_checks(P, q, theta), lambda i: {"q": q[i].tolist(), "theta": _th(P, theta[i])}
        if group == "gravity":
            return gravity_checks(P, q, theta), lambda i: {"q": q[i].tolist(), "theta": _th(P, theta[i])}
        v = rng.normal(size=(count, P.n))
        q, theta, v = _with_witnesses(P, q, theta, v, ("c_u", "c_u_prime"))
        return coriolis_checks(P, q, theta, v), lambda i: {
            "q": q[i].tolist(),
            "theta": _th(P, theta[i]),
            "v": v[i].tolist(),
        }
    if group == "trajectory":
        t = random_times(P, rng, count)
        return trajectory_checks(P, t), lambda i: {"t": float(t[i])}
    s = random_loop_states(P, rng, count)
    fn = {"lemma13": lemma13_checks, "lyapunov": lyapunov_checks, "rest": rest_checks}[group]
    return fn(P, s), lambda i: {**s.row(i), "theta": _th(P, s.theta[i])}


def _with_witnesses(P: Problem, q, theta, v, names):
    """The states where the tool's own sampler saw each constant's extreme (``Bound.argmax``) replace the
    first random ones: a state it saw is a state, and on arms of four links 4,000 random states of the 3 + 4
    dimensions c_u depends on come only within about 6 % of its supremum, too far for a check of a 10 %
    shrink to bite. The checks themselves stay the sampler's."""
    box = P.arm.box
    rows = []
    for name in names:
        w = getattr(P.constants, name).argmax
        if w and "q" in w and "v" in w:
            th = np.array(box.nominal, float)
            for key, value in (w.get("theta") or {}).items():
                th[box.names.index(key)] = value
            rows.append((np.asarray(w["q"], float), th, np.asarray(w["v"], float)))
    q, theta, v = q.copy(), theta.copy(), v.copy()
    for i, (qi, ti, vi) in enumerate(rows[: len(q)]):
        q[i], theta[i], v[i] = qi, ti, vi
    return q, theta, v


def _th(P: Problem, theta: np.ndarray) -> dict[str, float]:
    return {P.arm.box.names[i]: float(theta[i]) for i in P.uncertain}


@dataclass(frozen=True)
class Worst:
    """The largest relative excess seen for one inequality, and the state where it was seen."""

    name: str
    excess: float
    state: dict | None

    @property
    def holds(self) -> bool:
        return self.excess <= REL


def worst(P: Problem, group: str, *, seed: int = 0, count: int = 4000, rounds: int = 1) -> dict[str, Worst]:
    """The worst relative excess of each inequality of ``group`` over ``rounds * count`` seeded states.

    This is the same code the hypothesis tests call (one state at a time): on the reported constants every
    excess must be ``<= REL``; on a deliberately shrunk constant the sampler must find ``> REL``.
    """
    rng = np.random.default_rng(seed)
    best: dict[str, Worst] = {}
    for _ in range(rounds):
        out, describe = check_group(P, group, rng, count)
        for k, v in out.items():
            i = int(np.argmax(v))
            if k not in best or v[i] > best[k].excess:
                best[k] = Worst(k, float(v[i]), describe(i) if np.isfinite(v[i]) else None)
    return best
