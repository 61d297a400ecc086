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

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sparse
from scipy.integrate import BDF

__all__ = ["RTOL", "ATOL", "Batch", "integrate_batch"]

RTOL, ATOL = 1e-6, 1e-9  # each run's own tolerances (the unbatched integration's)
DENSE = 16  # states: a stack this small is faster with scipy's dense Jacobian and LU


@dataclass(frozen=True)
class Batch:
    """How a batch's integration ended: when ``finished``, ``t`` (T,) s and ``X`` (N, T, m) sample every run
    over [0, duration]; else ``reason`` says why it stopped (its runs are then to be integrated one by one).
    ``evaluations``: right-hand-side evaluations per run (the same for every run of the batch)."""

    finished: bool
    t: np.ndarray
    X: np.ndarray
    evaluations: int
    reason: str = ""


class _WorkCap(Exception):
    pass


class _NonFinite(Exception):
    pass


def integrate_batch(
    rhs: Callable[[float, np.ndarray], np.ndarray], X0: np.ndarray, duration: float, samples: int, cap: int
) -> Batch:
    """BDF over the stacked states of N runs from ``X0`` (N, m) over [0, duration], sampled at ``samples``
    even times, each run held to rtol 1e-6, atol 1e-9 (the module's docstring says why), at most ``cap``
    right-hand-side evaluations per run.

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
    shrink = math.sqrt(N)
    pattern = sparse.block_diag([np.ones((m, m))] * N, format="csc")
    empty = np.zeros((0, N, m))
    try:
        solver = BDF(stacked, 0.0, X0.reshape(-1), duration, rtol=RTOL / shrink, atol=ATOL / shrink,
                     jac_sparsity=pattern if N * m > DENSE else None, vectorized=True)
        # Newton's test as a lone run's (scipy's own value at rtol): on the stack's norm it is stricter
        # for each run (the sum of the runs' squared norms is bounded by the one tolerance)
        solver.newton_tol = max(10 * np.finfo(float).eps / RTOL, min(0.03, RTOL**0.5))
        while solver.status == "running":
            msg = solver.step()
            if solver.status == "failed":
                return Batch(False, t_eval[:0], empty, min(used, cap), f"the integrator failed: {msg}")
            j = int(np.searchsorted(t_eval, solver.t, side="right"))
            if j > i:
                ts.append(t_eval[i:j])
                xs.append(solver.dense_output()(t_eval[i:j]).T)
                i = j
    except _WorkCap:
        return Batch(False, t_eval[:0], empty, cap, f"the work cap of {cap:,} evaluations per run")
    except _NonFinite as exc:
        return Batch(False, t_eval[:0], empty, min(used, cap),
                     f"the dynamics became non-finite at t = {exc.args[0]:.4g} s")
    X = np.concatenate(xs).reshape(-1, N, m)
    if not np.isfinite(X).all():
        return Batch(False, t_eval[:0], empty, used, "the state became non-finite")
    return Batch(True, np.concatenate(ts), X.transpose(1, 0, 2), used)
