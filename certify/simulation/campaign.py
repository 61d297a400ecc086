"""Confirm a certificate by closed-loop simulation on the independent plant, adversarially (MATH.md 3, 4, 7).

Runs: every vertex of the uncertain parameters (a strength-2 covering design when there are more than half
the runs: every pair of parameters meets at all four combinations of their ends),
then random interior points; initial errors alternate between y(0) = 0 and points of the sphere
``||y(0)|| = initial_error``; Coulomb friction and the disturbance push along S (they enter V*dot as
``S' F``), smoothed by tanh so the integrator (BDF: error-controlled and implicit, since the loop is stiff
when Kv / m1 is large) sees a smooth field.
Then a seeded adversarial search of SEARCH_TRIALS runs (at most SEARCH_PER_RUN per planned run): for
each of ``max_t ||y(t)|| / envelope``, ``max_t ||E(t)||`` from y(0) = 0 (what the ultimate bound covers)
and, with torque limits, ``max_t |T_i(t)|`` over its certified bound, a (1 + lambda) evolution strategy
perturbs the parameters and initial error of the worst run so far, growing its step on success and halving
it on failure, over SEARCH_ROUNDS rounds.

Runs are integrated in batches (`simulate_batch`, `certify.simulation.batched`): one BDF over the stacked
states of up to STACK / 2n runs, with a block-diagonal Jacobian and the tolerances divided by sqrt(N), so
that each run is held to at least its own rtol 1e-6, atol 1e-9 (batched.py says why); the controller's
known part is evaluated for all of them at once, the plant stays each run's own Pinocchio model, and every
check is made per run on its own samples, exactly as for a run integrated alone (`simulate`, which
``certify replay`` uses). Batches depend on the number of runs and joints only, never on the workers.

Every run's work is bounded: scipy's ``solve_ivp`` has no step limit, so `simulate` steps scipy's BDF
itself and stops a run once it has used `work_cap(duration)` right-hand-side evaluations (work, never
seconds, so the outcome does not depend on machine load). A batch is held to the same cap per run (a call
at k stacked states counts k evaluations of every run); one that passes it, fails, or stops being finite
is integrated again run by run by `simulate`, each run with its own cap, so a stiff run is stopped exactly as
it would be alone and does not hold the others back. A run stopped by the cap, or by an integrator
failure, has not violated anything: it leaves the campaign unconfirmed (`Campaign.confirmed` false,
`Campaign.unfinished`), while what it did simulate is still checked.

Checks, each a soundness failure when violated beyond integration slack:
- the invariant level: ``V*(t) <= max(V*(0), c*)`` for all t, c* Theorem 1's ultimate level
  (``lambda_U r1^2`` where none is given);
- the envelope ``||y(t)|| <= sqrt(max(V*(0), c*) / lambda_L)``;
- where Theorem 1's bound comes from its shifted function ``V_b`` (docs/math.md), ``V_b(t) <= max(V_b(0),
  shift_level)`` for all t;
- a run from y(0) = 0 (inside the ultimate set) keeps ``||E(t)|| <= ultimate_bound_E``;
- under Theorem 2, V* does not grow once the trajectory has stopped;
- with torque limits, ``|T_i(t)|`` stays within its certified bound.
"""

from __future__ import annotations

import itertools
import math
import time
from dataclasses import dataclass, replace

import numpy as np
import pinocchio as pin

from ..model.controller import control_torque
from ..model.manipulator import Manipulator
from ..model.trajectory import DesiredTrajectory
from ..progress import Event, Progress
from ..spec.types import Spec
from ..workers import Forked
from .batched import RunStatus, integrate_batch
from .plant import TruePlant

__all__ = ["SLACK", "Campaign", "ClosedLoop", "RunResult", "RunSpec", "RunStatus", "run_campaign", "simulate",
           "simulate_batch", "work_cap"]

SLACK = 1e-3  # relative: integration error (rtol 1e-6) is far below it; a real violation is not
# absolute, per unit of the state's size: BDF holds each step's error below atol + rtol |x| (1e-9 + 1e-6 |x|),
# and the certified loop contracts, so the accumulated error in ||y|| stays within ten times that. Without it
# a certificate whose bound is 0 (no uncertainty at all: E stays 0 in exact arithmetic) is "broken" by the
# integrator's 1e-7 rad of noise
ABS_SLACK = 1e-5
# The work one run may take, in right-hand-side evaluations (each one control law + one Pinocchio ABA, BDF's
# finite-difference Jacobians included): WORK_BASE + WORK_PER_SECOND * duration. Measured on the shipped
# problems' full campaigns (80 runs each, 10 s, --fast and certified gains): at most 1,844 evaluations in a
# run (planar3-coulomb; medians 596 to 1,428), i.e. 184 per simulated second; a sinusoid 10x faster takes
# 902/s, 100x faster ~10,000/s. The cap, 120,000 for 10 s, is 65 times the largest run seen; a run that
# has gone stiff (y(0) = 1e6: BDF's steps shrink without end) stops there after ~0.3 ms per evaluation.
WORK_BASE = 20_000
WORK_PER_SECOND = 10_000
# At most this many states (2n a run) integrated together. Measured (10 s runs, time of one run alone over
# the time per run of a batch of N, one process): puma560-payload (2n = 12) N = 8: 4.5, 16: 6.8, 24: 7.3,
# 32: 8.0; ur5-payload N = 8: 5.8, 16: 7.0, 24: 7.2; panda-payload (2n = 14) N = 8: 8.1, 16: 9.2. Beyond
# about 16 spatial runs the shared step (the most demanding run sets it) and the larger Jacobian and LU eat
# what the vectorized controller saves; planar4-coulomb (2n = 8) N = 16: 5.3, 24: 5.8, 32: 6.7. So 256
# states: 32 planar four-link runs, 18 Panda runs (a round of 32 makes two batches of 16), 64 two-link runs
STACK = 256
SEARCH_ROUNDS = 4  # adversarial search rounds (each waits for the previous one: its parents)
# Adversarial runs in all (split evenly over the rounds and the objectives). A round is integrated as a
# few batches, whose cost grows far slower than their runs (a batch of 16 two-link runs costs about 2.6
# plain runs, one of 2 about 1.3, measured: the SEARCH_ROUNDS waits in a row are the search's real price),
# so 128 trials, (1 + 16) evolution strategies on two objectives, take about twice the time 16 did and
# search eight times as widely
SEARCH_TRIALS = 128
SEARCH_PER_RUN = 4  # ... but at most 4 per planned run: a campaign asked to be short stays short


@dataclass(frozen=True)
class RunSpec:
    """One closed-loop run: true parameters, initial error y(0) = [E0; S0], and whether F is adversarial."""

    label: str
    theta: np.ndarray
    y0: np.ndarray
    adversarial: bool = True


@dataclass(frozen=True)
class Bounds:
    """What the certificate promises, in the numbers the checks need."""

    alpha: float
    Kp: np.ndarray
    Kv: np.ndarray
    lambda_L: float
    lambda_U: float
    r1: float
    ultimate_E: float
    rest_time: float | None  # Theorem 2 holds and the trajectory stops here
    torque: tuple[float, ...] | None = None  # certified per-joint bounds on |T_i| (torque limits given)
    ultimate_level: float | None = None  # c* of Theorem 1 (None: lambda_U r1^2, (16b)'s ball)
    shift: float | None = None  # b of Theorem 1's shifted function V_b, when it gives ultimate_E
    shift_level: float | None = None  # its level: V_b(t) <= max(V_b(0), shift_level)

    @classmethod
    def of(cls, design, theorem1, rest_time: float | None) -> Bounds:
        """The promises of a design (`certify.synthesis.Design`) whose Theorem 1 (`certify.theorems.Theorem1`)
        holds; ``rest_time`` when Theorem 2 holds."""
        t1, lem = theorem1, theorem1.lemma
        return cls(design.alpha, design.Kp, design.Kv, lem.lambda_L, lem.lambda_U, t1.r1, t1.ultimate_E,
                   rest_time, design.certified_torque, t1.ultimate_level, t1.shift, t1.shift_level)


@dataclass(frozen=True)
class ClosedLoop:
    """What every run of a campaign shares: the controller's model (the known part), the desired trajectory,
    the promises the runs are held to, how long each runs (s), the bounds of the Coulomb friction (N m, per
    joint) and of the disturbance (N m) the adversary may use, and whether the controller adds the measured
    static torque at the goal (MATH.md section 4)."""

    arm: Manipulator
    trajectory: DesiredTrajectory
    bounds: Bounds
    duration: float
    coulomb: np.ndarray
    disturbance: float
    gravity_measured: bool = False

    @classmethod
    def of(cls, spec: Spec, arm: Manipulator, trajectory: DesiredTrajectory, bounds: Bounds) -> ClosedLoop:
        fr = spec.robot.friction
        return cls(arm, trajectory, bounds, float(spec.simulation.duration), np.array(fr.coulomb, float),
                   float(fr.disturbance), spec.controller.gravity_at_goal == "measured")


def work_cap(duration: float) -> int:
    """The right-hand-side evaluations one run of ``duration`` s may use (WORK_BASE + WORK_PER_SECOND s)."""
    return int(WORK_BASE + WORK_PER_SECOND * max(duration, 0.0))


@dataclass(frozen=True)
class RunResult:
    """One run, sampled on ``t`` up to where its integration got (all of [0, duration] when finished)."""

    spec: RunSpec
    t: np.ndarray
    E: np.ndarray  # (T, n)
    S: np.ndarray  # (T, n)
    V: np.ndarray  # (T,)
    torque: np.ndarray  # (T, n)
    q: np.ndarray  # (T, n)
    envelope_y: float
    level: float
    violations: tuple[str, ...]
    status: RunStatus
    rhs_evaluations: int  # the work the run took
    work_cap: int  # the work it was allowed
    t_reached: float  # s: where the integration stopped (the duration when finished)
    message: str = ""  # the integrator's, when it failed
    V_shift: np.ndarray | None = None  # (T,) the shifted function V_b, when the bounds have one
    level_shift: float | None = None  # max(V_b(0), shift_level)
    batch: int = 1  # the runs integrated together with it, itself included (1: alone, by `simulate`)
    fell_back: bool = False  # its batch did not finish within its work, so it was integrated alone

    @property
    def ok(self) -> bool:
        """The integrator finished the whole duration."""
        return self.status is RunStatus.FINISHED

    @property
    def unfinished_reason(self) -> str:
        """Why the run did not reach its duration ("" when it did), for a verdict's reason."""
        if self.status is RunStatus.WORK_CAP:
            return (f"run {self.spec.label} stopped at the work cap of {self.work_cap:,} right-hand-side "
                    f"evaluations, at t = {self.t_reached:.4g} s")
        if self.status is RunStatus.FAILED:
            return (f"run {self.spec.label}: the integrator failed at t = {self.t_reached:.4g} s "
                    f"({self.message})")
        return ""

    @property
    def y_norm(self) -> np.ndarray:
        return np.sqrt((self.E**2).sum(1) + (self.S**2).sum(1))

    @property
    def E_norm(self) -> np.ndarray:
        return np.sqrt((self.E**2).sum(1))

    @property
    def from_rest(self) -> bool:
        """The run starts at y(0) = 0, inside the ultimate set: the ultimate bound on ||E|| covers all of
        it."""
        return not np.any(self.spec.y0)

    @property
    def ratio(self) -> float:
        """max ||y(t)|| / envelope: how close the run came to the certified bound (<= 1)."""
        return float(self.y_norm.max() / self.envelope_y) if self.envelope_y > 0 else 0.0

    @property
    def E_tail(self) -> float:
        """max ||E|| over the last fifth of the run."""
        k = max(int(0.8 * len(self.t)), 0)
        return float(self.E_norm[k:].max())


@dataclass(frozen=True)
class Campaign:
    runs: tuple[RunResult, ...]
    seconds: float
    bounds: Bounds  # what every run was held to

    @property
    def violations(self) -> list[tuple[RunResult, str]]:
        return [(r, v) for r in self.runs for v in r.violations]

    @property
    def unfinished(self) -> list[RunResult]:
        """Runs stopped by the work cap or by an integrator failure: not violations, but not confirmations."""
        return [r for r in self.runs if not r.ok]

    @property
    def confirmed(self) -> bool:
        return not self.unfinished and not self.violations

    @property
    def worst(self) -> RunResult:
        return max(self.runs, key=lambda r: (bool(r.violations), r.ratio))

    @property
    def max_torque(self) -> np.ndarray:
        """max |T_i(t)| per joint over every run."""
        return np.max([np.abs(r.torque).max(axis=0) for r in self.runs], axis=0)

    @property
    def worst_E_tail(self) -> float:
        return max(r.E_tail for r in self.runs)

    @property
    def worst_E_inside(self) -> float | None:
        """max ||E(t)|| over all t of the runs that start inside the ultimate set (y(0) = 0): what the
        certified ultimate bound on ||E|| covers for all t, whether or not the error then decays."""
        inside = [float(r.E_norm.max()) for r in self.runs if r.from_rest]
        return max(inside) if inside else None


# ---- the closed loop, of one run or of many ---------------------------------------------------------------


EPS_SIGN = 1e-2  # smoothing of sign(S): adversarial where |S| > 0.02, and not needlessly stiff


class _Loops:
    """Plant (1) under controller (14) for N runs at once: controller = the tool's model at the known
    parameters, plant = each run's own Pinocchio model at its true parameters (`TruePlant`).

    States are stacked (..., N, 2n): states of each of the N runs, under any leading shape."""

    def __init__(self, loop: ClosedLoop, runs: list[RunSpec]):
        arm, traj, a, n = loop.arm, loop.trajectory, loop.bounds.alpha, loop.arm.n
        self.loop, self.n = loop, n
        self.plants = [TruePlant(arm, r.theta) for r in runs]
        self.offset = np.zeros((len(runs), n))  # (N, n)
        if loop.gravity_measured and traj.goal is not None:  # the static torque at the goal is measured
            goal = traj.goal
            self.offset = np.array([p.gravity(goal) - arm.G(goal, arm.theta_k) for p in self.plants])
        self.adversarial = np.array([r.adversarial for r in runs], float)[:, None]  # (N, 1)
        self.viscous = np.array([p.Fd for p in self.plants])  # (N, n): each plant's own Fd
        E0, S0 = np.array([r.y0[:n] for r in runs]), np.array([r.y0[n:] for r in runs])
        self.x0 = np.concatenate([traj.q(0.0)[0] - E0, traj.qd(0.0)[0] - (S0 - a * E0)], axis=1)  # (N, 2n)
        self._at: tuple[float, tuple] | None = None  # the desired trajectory at the last time asked

    def tracking(self, t, q: np.ndarray, qd: np.ndarray, offset: np.ndarray):
        """Controller (14)'s torque, E and S: at one time t and states q, qd (..., n), or at times t (T,) and
        states (T, n); ``offset`` broadcasts against q."""
        traj, b, n = self.loop.trajectory, self.loop.bounds, self.n
        if np.ndim(t):
            q_d, v_d, a_d = traj.q(t), traj.qd(t), traj.qdd(t)
        else:  # one time: a step's Newton iterations and its Jacobian all ask at one t
            if self._at is None or self._at[0] != t:
                self._at = (t, (traj.q(t)[0], traj.qd(t)[0], traj.qdd(t)[0]))
            q_d, v_d, a_d = self._at[1]
        flat = (q.reshape(-1, n), qd.reshape(-1, n), np.broadcast_to(offset, q.shape).reshape(-1, n))
        T = control_torque(self.loop.arm, b.alpha, b.Kp, b.Kv, flat[0], flat[1], q_d, v_d, a_d, flat[2])
        E = q_d - q
        return T.reshape(q.shape), E, (v_d - qd) + b.alpha * E

    def rhs(self, t: float, x: np.ndarray) -> np.ndarray:
        """d/dt [q; qd] (..., N, 2n) at time t."""
        n, N, loop = self.n, len(self.plants), self.loop
        q, qd = x[..., :n], x[..., n:]
        T, _, S = self.tracking(t, q, qd, self.offset)
        # S' F as large as the bounds allow (smoothed sign), in the runs that are adversarial
        extra = loop.coulomb * np.tanh(S / EPS_SIGN)
        extra = extra + loop.disturbance * S / np.sqrt((S * S).sum(-1, keepdims=True) + EPS_SIGN**2)
        # what plant (1) is driven by, T - Fd qd - F, for every state at once (`TruePlant.qdd`'s own)
        tau = T - self.viscous * qd - extra * self.adversarial
        Q, V, U = (z.reshape(-1, N, n) for z in (q, qd, tau))
        acc = np.empty_like(Q)
        for i, p in enumerate(self.plants):  # Pinocchio's ABA, state by state, each run at its own theta
            for k in range(len(Q)):
                acc[k, i] = p.aba(Q[k, i], V[k, i], U[k, i])
        return np.concatenate([qd, acc.reshape(q.shape)], axis=-1)

    def result(self, i: int, run: RunSpec, t: np.ndarray, X: np.ndarray, status: RunStatus, used: int,
               cap: int, t_end: float, message: str = "", **how) -> RunResult:
        """Run i's samples t (T,), X (T, 2n), checked: its E, S, torque, V* (15) and V_b, and what they
        break of the bounds (``how``: the RunResult fields that say how it was integrated)."""
        loop, n, plant = self.loop, self.n, self.plants[i]
        bounds, Q = loop.bounds, X[:, :n]
        T, E, S = self.tracking(t, Q, X[:, n:], self.offset[i])  # every sample in one batch
        M = np.stack([np.array(pin.crba(plant.model, plant.data, q)) for q in Q])  # the true inertia
        M = np.triu(M) + np.swapaxes(np.triu(M, 1), -1, -2)

        def energy(Z, K):  # Z'M Z / 2 + E'K E / 2 at every sample
            return 0.5 * np.einsum("ti,tij,tj->t", Z, M, Z) + 0.5 * np.einsum("ti,ij,tj->t", E, K, E)

        V = energy(S, bounds.Kp)  # (15)
        c_star = bounds.ultimate_level
        level = max(V[0], bounds.lambda_U * bounds.r1**2 if c_star is None else c_star)
        Vb = level_b = None
        if bounds.shift is not None and bounds.shift_level is not None:  # V_b = Z'M Z / 2 + E'K E / 2
            d = bounds.alpha - bounds.shift
            Vb = energy(S - d * E, bounds.Kp + d * bounds.Kv)
            level_b = max(float(Vb[0]), bounds.shift_level)
        res = RunResult(run, t, E, S, V, T, Q, math.sqrt(level / bounds.lambda_L), level, (), status, used,
                        cap, t_end, message, Vb, level_b, **how)
        return replace(res, violations=tuple(_violations(res, bounds, loop.duration)))


# ---- one run, and many -------------------------------------------------------------------------------------


def simulate(loop: ClosedLoop, run: RunSpec, *, samples: int = 1500, cap: int | None = None) -> RunResult:
    """Integrate plant (1) under controller (14) from y(0) alone; controller = tool's model, plant =
    Pinocchio.

    At most ``cap`` right-hand-side evaluations (default `work_cap(duration)`): a run that needs more stops
    there with status `RunStatus.WORK_CAP`, checked over what it simulated.
    """
    one = _Loops(loop, [run])
    cap = work_cap(loop.duration) if cap is None else cap

    b = integrate_batch(one.rhs, one.x0, loop.duration, samples, cap)
    return one.result(0, run, b.t, b.X[0], b.status, b.evaluations, cap, b.t_reached, b.message)


def simulate_batch(loop: ClosedLoop, runs: list[RunSpec], *, samples: int = 1500) -> list[RunResult]:
    """The runs integrated together (`certify.simulation.batched`: one BDF over their stacked states, each
    run within its own tolerance), then checked one by one, as `simulate` would each.

    A batch that would pass `work_cap(duration)` evaluations per run, or whose integration fails, falls back
    to `simulate` for each of its runs (``fell_back``), with each one's own cap: then a stiff run is capped
    alone, as it would be unbatched, and the others finish.
    """
    if len(runs) == 1:
        return [simulate(loop, runs[0], samples=samples)]
    many = _Loops(loop, runs)
    cap = work_cap(loop.duration)
    b = integrate_batch(many.rhs, many.x0, loop.duration, samples, cap)
    if not b.finished:
        return [replace(simulate(loop, r, samples=samples), fell_back=True) for r in runs]
    return [many.result(i, r, b.t, b.X[i], RunStatus.FINISHED, b.evaluations, cap, loop.duration,
                        batch=len(runs))
            for i, r in enumerate(runs)]


def _violations(r: RunResult, bounds: Bounds, duration: float) -> list[str]:
    """What a run breaks of the certificate (each beyond the integration slack), over the part of it that was
    integrated: an unfinished run can still have broken the certificate before it stopped."""
    t, viol = r.t, []
    yn = r.y_norm
    y_abs = ABS_SLACK * (1.0 + float(np.sqrt((r.q**2).sum(1)).max()))  # integration noise in ||y||, ||E||
    V_abs = bounds.lambda_U * (2.0 * float(yn.max()) + y_abs) * y_abs  # ... and what it does to V*
    if r.V.max() > r.level * (1 + SLACK) + V_abs:
        k = int(r.V.argmax())
        viol.append(f"V* = {r.V[k]:.6g} at t = {t[k]:.4g} s exceeds the invariant level {r.level:.6g}")
    if r.V_shift is not None and r.level_shift is not None:
        # the same integration noise in V_b: y_abs in E, (1 + alpha - b) y_abs in Z = S - (alpha - b) E,
        # weighed by M (at most 2 lambda_U) and by K = Kp + (alpha - b) Kv
        d = bounds.alpha - bounds.shift
        k_top = float(np.linalg.eigvalsh(bounds.Kp + d * bounds.Kv)[-1])
        z_abs = (1.0 + d) * y_abs
        z_max = float(np.sqrt(((r.S - d * r.E) ** 2).sum(1)).max())
        Vb_abs = (bounds.lambda_U * (2.0 * z_max + z_abs) * z_abs
                  + 0.5 * k_top * (2.0 * float(r.E_norm.max()) + y_abs) * y_abs)
        if r.V_shift.max() > r.level_shift * (1 + SLACK) + Vb_abs:
            k = int(r.V_shift.argmax())
            viol.append(f"V_b = {r.V_shift[k]:.6g} at t = {t[k]:.4g} s exceeds the shifted function's "
                        f"invariant level {r.level_shift:.6g}")
    if yn.max() > r.envelope_y * (1 + SLACK) + y_abs:
        k = int(yn.argmax())
        viol.append(f"||y|| = {yn[k]:.6g} at t = {t[k]:.4g} s leaves the envelope {r.envelope_y:.6g}")
    if bounds.torque is not None:
        Tm = np.abs(r.torque).max(axis=0)
        for j in np.nonzero(Tm > np.array(bounds.torque) * (1 + SLACK))[0]:
            k = int(np.abs(r.torque[:, j]).argmax())
            viol.append(f"|T{j + 1}| = {Tm[j]:.6g} at t = {t[k]:.4g} s exceeds its certified bound "
                        f"{bounds.torque[j]:.6g}")
    if r.from_rest:
        En = r.E_norm
        if En.max() > bounds.ultimate_E * (1 + SLACK) + y_abs:
            k = int(En.argmax())
            viol.append(f"||E|| = {En[k]:.6g} at t = {t[k]:.4g} s leaves the ultimate bound "
                        f"{bounds.ultimate_E:.6g}")
    if bounds.rest_time is not None and bounds.rest_time < duration:
        Va = r.V[t >= bounds.rest_time]
        if len(Va) > 1 and np.any(np.diff(Va) > SLACK * max(Va[0], 1e-12) + V_abs):
            viol.append("V* grows after the trajectory stopped (Theorem 2)")
    return viol


# ---- the campaign ------------------------------------------------------------------------------------------


def covering_design(k: int, rows: int, rng: np.random.Generator) -> list[tuple[int, ...]]:
    """Corners of {0,1}^k, at most ``rows``, chosen greedily so that every pair of parameters meets in all
    four combinations of their ends (a strength-2 covering array; about 2 log2 k + 2 rows suffice), then
    filled with random corners."""
    if k == 0:
        return [()]
    uncovered = {(i, j, a, b) for i in range(k) for j in range(i + 1, k) for a in (0, 1) for b in (0, 1)}
    chosen: list[tuple[int, ...]] = [tuple([0] * k), tuple([1] * k)]
    for c in chosen:
        uncovered -= {(i, j, c[i], c[j]) for i in range(k) for j in range(i + 1, k)}
    while uncovered and len(chosen) < rows:
        cands = rng.integers(0, 2, size=(200, k))
        gains = [
            sum((i, j, c[i], c[j]) in uncovered for i in range(k) for j in range(i + 1, k)) for c in cands
        ]
        best = tuple(int(x) for x in cands[int(np.argmax(gains))])
        chosen.append(best)
        uncovered -= {(i, j, best[i], best[j]) for i in range(k) for j in range(i + 1, k)}
    while len(chosen) < rows:
        chosen.append(tuple(int(x) for x in rng.integers(0, 2, size=k)))
    return chosen[:rows]


def _plan(spec: Spec, arm: Manipulator, rng: np.random.Generator) -> list[RunSpec]:
    box = arm.box
    unc = box.uncertain
    n = arm.n
    total = max(spec.simulation.runs, 2)
    if 2 ** len(unc) <= total // 2:
        corners = list(itertools.product([0, 1], repeat=len(unc)))
    else:
        corners = covering_design(len(unc), total // 2, rng)
    thetas = []
    for c in corners:
        th = box.nominal.copy()
        th[unc] = np.where(np.array(c, bool), box.hi[unc], box.lo[unc])
        thetas.append(("vertex", th))
    while len(thetas) < total:
        th = box.nominal.copy()
        th[unc] = rng.uniform(box.lo[unc], box.hi[unc])
        thetas.append(("interior", th))
    runs = []
    for k, (kind, th) in enumerate(thetas):
        if k % 2 == 0 or spec.initial_error == 0:
            y0 = np.zeros(2 * n)
        else:
            d = rng.normal(size=2 * n)
            y0 = spec.initial_error * d / np.linalg.norm(d) * (1 - 1e-9)
        runs.append(RunSpec(f"{kind} {k + 1}", th, y0))
    return runs


def _batches(count: int, n: int) -> list[tuple[int, int]]:
    """``[lo, hi)`` ranges of consecutive runs integrated together: at most STACK states (2n each) a batch,
    at least two batches of two or more runs, and an even number of them (so that two workers share a round
    evenly). They depend on the number of runs and of joints alone, never on the workers, so neither do the
    results."""
    size = max(STACK // (2 * n), 2)
    parts = max(-(-count // size), 2 if count >= 4 else 1)
    parts += parts % 2 if parts > 1 and 2 * (parts + 1) <= count else 0
    edges = [round(k * count / parts) for k in range(parts + 1)]
    return list(itertools.pairwise(edges))


def _map(forked: Forked, runs: list[RunSpec], n: int, say: Progress, what: str) -> list[RunResult]:
    """Every run simulated, in order, in batches (`simulate_batch`, through ``forked``: over its worker
    processes when there are two or more of each), with progress after each batch."""
    out: list[RunResult] = []
    batches = [tuple(runs[lo:hi]) for lo, hi in _batches(len(runs), n)]
    results = forked.imap(batches) if forked.workers > 1 and len(batches) > 1 else (
        forked.fn(*b) for b in batches)
    for batch in results:
        out += batch
        say(Event("simulation", what, len(out), len(runs)))
    return out


def run_campaign(
    spec: Spec,
    arm: Manipulator,
    traj: DesiredTrajectory,
    bounds: Bounds,
    *,
    workers: int = 2,
    search: int | None = None,
    progress: Progress | None = None,
) -> Campaign:
    """The whole campaign: planned runs, then ``search`` runs (default: SEARCH_TRIALS, at most
    SEARCH_PER_RUN per planned run) of a seeded adversarial search from the worst ones (SEARCH_ROUNDS rounds
    of an evolution strategy on the envelope ratio, on the tracking error from rest and, with torque limits,
    on the torque against its certified bound)."""
    say = progress or (lambda _m: None)
    t0 = time.perf_counter()
    rng = np.random.default_rng(spec.simulation.seed)
    loop = ClosedLoop.of(spec, arm, traj, bounds)
    if search is None:
        search = min(SEARCH_TRIALS, SEARCH_PER_RUN * max(spec.simulation.runs, 2))
    with Forked(lambda *runs: simulate_batch(loop, list(runs)), workers) as forked:  # one pool for all
        return _search(spec, arm, loop, forked, rng, search, say, t0)


def _search(spec: Spec, arm: Manipulator, loop: ClosedLoop, forked: Forked, rng: np.random.Generator,
            search: int, say: Progress, t0: float) -> Campaign:
    """The planned runs, then the adversarial search from the worst ones (`run_campaign`)."""
    results = _map(forked, _plan(spec, arm, rng), arm.n, say, "planned runs")
    box = arm.box
    unc = box.uncertain
    span = box.hi[unc] - box.lo[unc]

    def mutate(r: RunResult, sigma: float, label: str) -> RunSpec:
        th = r.spec.theta.copy()
        x = th[unc] + rng.normal(scale=sigma, size=len(unc)) * span
        lo, hi = box.lo[unc], box.hi[unc]
        x = np.where(x < lo, 2 * lo - x, np.where(x > hi, 2 * hi - x, x))  # reflected: a vertex parent
        th[unc] = np.clip(x, lo, hi)  # does not land on itself again and again, as clipping would
        y0 = r.spec.y0.copy()
        if np.any(y0):  # stay on the sphere ||y(0)|| = initial_error (runs from 0 stay at 0)
            y0 = y0 + rng.normal(scale=sigma * spec.initial_error, size=len(y0))
            y0 = spec.initial_error * y0 / np.linalg.norm(y0) * (1 - 1e-9)
        return RunSpec(label, th, y0, r.spec.adversarial)

    # adversarial search: a seeded (1 + lambda) evolution strategy per objective, from the worst run so far,
    # its step size (a fraction of each parameter's range) grown on success and halved on failure
    objectives = {
        "envelope": lambda r: r.ratio,  # max ||y(t)|| / certified envelope
        # max ||E(t)|| of a run from y(0) = 0, against the ultimate bound
        "error from rest": lambda r: float(r.E_norm.max()) if r.from_rest else -np.inf,
    }
    if loop.bounds.torque is not None:  # max_t |T_i(t)| over its certified bound, the largest joint's
        bound = np.array(loop.bounds.torque)
        objectives["torque"] = lambda r: float((np.abs(r.torque).max(axis=0) / bound).max())
    rounds = SEARCH_ROUNDS if search else 0
    per = max(search // (len(objectives) * max(rounds, 1)), 1)
    sigma = dict.fromkeys(objectives, 0.25)
    for rnd in range(rounds):
        parents = {k: max(results, key=f) for k, f in objectives.items()}
        trials, owner = [], []
        for k, r in parents.items():
            for _ in range(per):
                trials.append(mutate(r, sigma[k], f"search {len(results) + len(trials) + 1} "
                                     f"({k}, from {r.spec.label.split(' (')[0]})"))
                owner.append(k)
        new = _map(forked, trials, arm.n, say, f"adversarial runs (round {rnd + 1} of {rounds})")
        for k, f in objectives.items():
            mine = [f(x) for x, o in zip(new, owner, strict=True) if o == k]
            better = bool(mine) and max(mine) > f(parents[k])
            sigma[k] = min(sigma[k] * 1.5, 0.5) if better else sigma[k] * 0.5
        results += new
    return Campaign(tuple(results), time.perf_counter() - t0, loop.bounds)
