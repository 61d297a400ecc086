"""Many closed-loop runs integrated as one system: scipy's BDF over the stacked state of N runs.

The runs of a campaign are independent ODEs ``x_i' = f_i(t, x_i)`` (x_i of size m = 2n) that share the
desired trajectory and the controller's model, so one evaluation of the right-hand side at N states costs
little more than at one (the controller's known part is vectorized NumPy; only Pinocchio's ABA is a call
per state). Integrating the stack ``X = [x_1; ...; x_N]`` as one system with BDF pays that shared cost once
per step for all N runs.

Why each run keeps its own tolerance. Alone, a run's step is accepted when scipy's error norm (an RMS over
its m components) of ``err_j / (atol + rtol |x_j|)`` is at most 1. The stack is integrated with
``rtol / sqrt(N)`` and ``atol / sqrt(N)``, so each scale is ``(atol + rtol |x_j|) / sqrt(N)`` and an accepted
step has

    (1 / (N m)) sum_i sum_j N (err_ij / (atol + rtol |x_ij|))^2 <= 1,
    i.e.  sum_i [ (1 / m) sum_j (err_ij / (atol + rtol |x_ij|))^2 ] <= 1:

the sum over runs of each run's own squared RMS error is at most 1, so every run's is: each run's local
error estimate is within the tolerance its own integration would hold it to (tighter, unless all the error
sits in one run). Newton's convergence test is on the same norm: with a lone run's Newton tolerance (set
below), the sum of the runs' squared corrections is bounded by it, so each run's is. The runs share the
step size (the most demanding run sets it); the price is a few more steps than a lone run takes, never
less accuracy. (A per-run maximum of the error norms would be exact, but scipy's norm is not a parameter.)

Why the Jacobian stays cheap: its sparsity is block-diagonal (runs do not interact), so scipy groups its N m
columns into m groups (column j of every run at once), and the right-hand side, vectorized, evaluates all m
groups in one call of m N states, where one run alone (``solve_ivp``'s default) makes m calls of one state.
A stack of at most DENSE states is faster with scipy's dense Jacobian (N m columns, still one call) and LU.

Work is counted per run: a call at k stacked states (k = 1 for a step, m for a Jacobian) is k evaluations of
every run's right-hand side. A batch that would go past ``cap`` evaluations per run (N cap in all), whose
integrator fails, or whose state stops being finite, stops and says so: the caller integrates its runs one
by one instead, each with its own cap (a stiff run then cannot hold the others hostage, and what happens is
decided by work, never by seconds).
"""

from __future__ import annotations

import enum
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sparse
from scipy.integrate import BDF

__all__ = ["RTOL", "ATOL", "Batch", "RunStatus", "integrate_batch"]

RTOL, ATOL = 1e-6, 1e-9  # each run's own tolerances (the unbatched integration's)
DENSE = 16  # states: a stack this small is faster with scipy's dense Jacobian and LU


class RunStatus(enum.Enum):
    """How a run's integration ended: only a finished run confirms anything."""

    FINISHED = "finished"
    WORK_CAP = "work cap"  # stopped after its cap of right-hand-side evaluations
    FAILED = "integration failed"  # the integrator gave up (step size too small, non-finite state)


@dataclass(frozen=True)
class Batch:
    """How a batch's integration ended. ``t`` (T,) s and ``X`` (N, T, m) sample every run over [0,
    t_reached] (all of [0, duration] when finished; at least t = 0); ``evaluations``: right-hand-side
    evaluations per run (the same for every run of the batch); ``message`` says why it stopped early."""

    status: RunStatus
    t: np.ndarray
    X: np.ndarray
    evaluations: int
    t_reached: float
    message: str = ""

    @property
    def finished(self) -> bool:
        return self.status is RunStatus.FINISHED


class _WorkCap(Exception):
    """Raised from the right-hand side when the runs have used their work cap."""


class _NonFinite(Exception):
    """Raised from the right-hand side when the dynamics are no longer numbers (BDF would crash on them)."""


def integrate_batch(
    rhs: Callable[[float, np.ndarray], np.ndarray], X0: np.ndarray, duration: float, samples: int, cap: int
) -> Batch:
    """BDF over the stacked states of N runs from ``X0`` (N, m) over [0, duration], sampled at ``samples``
    even times, each run held to rtol 1e-6, atol 1e-9 (the module's docstring says why), at most ``cap``
    right-hand-side evaluations per run; one run (N = 1) is exactly scipy's BDF at those tolerances, stepped
    here so that it can stop.

    ``rhs(t, X)`` takes X (k, N, m), k stacked states of every run at time t, and returns their
    derivatives, (k, N, m).
    """
    N, m = X0.shape
    used = 0

    def stacked(t, y):  # y (N m, k), scipy's layout for a vectorized right-hand side
        nonlocal used
        k = y.shape[1]
        used += k
        if used > cap:
            raise _WorkCap
        xdot = rhs(t, y.reshape(N, m, k).transpose(2, 0, 1))
        if not np.isfinite(xdot).all():
            raise _NonFinite(t)
        return xdot.transpose(1, 2, 0).reshape(N * m, k)

    t_eval = np.linspace(0.0, duration, samples)
    ts, xs, i = [], [], 0
    status, message = RunStatus.FINISHED, ""
    shrink = math.sqrt(N)
    solver = None
    try:
        pattern = sparse.block_diag([np.ones((m, m))] * N, format="csc") if N * m > DENSE else None
        solver = BDF(stacked, 0.0, X0.reshape(-1), duration, rtol=RTOL / shrink, atol=ATOL / shrink,
                     jac_sparsity=pattern, vectorized=True)
        # Newton's test as a lone run's (scipy's own value at rtol): on the stack's norm it is stricter
        # for each run (the sum of the runs' squared norms is bounded by the one tolerance)
        solver.newton_tol = max(10 * np.finfo(float).eps / RTOL, min(0.03, RTOL**0.5))
        while solver.status == "running":
            msg = solver.step()
            if solver.status == "failed":
                status, message = RunStatus.FAILED, str(msg)
                break
            j = int(np.searchsorted(t_eval, solver.t, side="right"))
            if j > i:
                ts.append(t_eval[i:j])
                xs.append(solver.dense_output()(t_eval[i:j]).T)
                i = j
    except _WorkCap:
        status = RunStatus.WORK_CAP
    except _NonFinite as exc:
        status, message = RunStatus.FAILED, f"the dynamics became non-finite at t = {exc.args[0]:.4g} s"
    t_reached = float(solver.t) if solver is not None else 0.0
    if ts:
        t, X = np.concatenate(ts), np.concatenate(xs).reshape(-1, N, m)
    else:
        t, X = np.zeros(1), X0[None].copy()
    bad = ~np.isfinite(X).all(axis=(1, 2))
    if bad.any():  # a state that is no longer a number: keep what came before it
        k = int(bad.argmax())
        t, X = (t[:k], X[:k]) if k else (np.zeros(1), X0[None].copy())
        status, message = RunStatus.FAILED, "the state became non-finite"
    return Batch(status, t, X.transpose(1, 0, 2), min(used, cap), t_reached, message)
