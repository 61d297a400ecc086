"""Rigorous per-joint sups of the controller's known terms (torque limits; `Constants.feedforward`).

The torque of controller (14) is bounded joint by joint (MATH.md section 5) through ``sup ||row_i M_k||``,
``sup ||row_i Vm_k(q, v)|| / ||v||``, ``sup |G_k,i|`` over the joint box, the known viscous ``Fd_k,i``, and,
when the goal's gravity is measured, ``sup |G_u,i(goal)|`` over the parameter box (the constant the
controller then adds). Nominal parameters only: one "vertex", theta_k, the doubles the controller runs.
"""

from __future__ import annotations

import numpy as np

from ..model.enclosures import Enclosures
from ..model.trajectory import DesiredTrajectory
from .constants import Bound, Constants
from .directions import face_corners
from .evaluators import absmax, flat_max, goal_box
from .jobs import Searches, at_a_point
from .rounding import up
from .verified import point, vector_norm_upper

__all__ = ["feedforward_constants"]


def feedforward_constants(
    enc: Enclosures,
    tr: DesiredTrajectory,
    boxes: dict[str, tuple[np.ndarray, ...]],
    sampled: Constants,
    searches: Searches,
) -> dict[str, tuple[Bound, ...]]:
    """Every entry of ``sampled.feedforward`` enclosed rigorously (``boxes``: see `rigorous_constants`)."""
    n = enc.n
    nq = len(enc.inertial_joints)
    mlo, mhi = boxes["inertial"]
    flo, fhi, faces = boxes["faces"]
    glo, ghi = boxes["gravity"]
    ff = sampled.feedforward
    rows_M, rows_V, rows_G = [], [], []
    for i in range(n):

        def mrow(lo, hi, _t, i=i):
            Mk = enc.M_k(lo, hi)
            return flat_max(vector_norm_upper([Mk[..., i, j] for j in range(n)]))

        def vrow(lo, hi, t, i=i):
            c = enc.Vm_k_coefficients(lo[:, :nq], hi[:, :nq])
            X, s = face_corners(lo[:, nq:], hi[:, nq:], t, n)
            A = enc.Vm_k_at(c, X)
            return (point(flat_max(vector_norm_upper([A[..., i, j] for j in range(n)]))) * point(s)).sup

        def grow(lo, hi, _t, i=i):
            return flat_max(absmax(enc.G_k(lo, hi)[..., i]))

        rows_M.append(searches.run(f"M_k row {i + 1}", mrow, mlo, mhi, [0], ff["M_k_row"][i]))
        rows_V.append(searches.run(f"Vm_k row {i + 1}", vrow, flo, fhi, faces, ff["Vm_k_row"][i]))
        rows_G.append(searches.run(f"G_k {i + 1}", grow, glo, ghi, [0], ff["G_k"][i]))
    out = {
        "M_k_row": tuple(rows_M),
        "Vm_k_row": tuple(rows_V),
        "G_k": tuple(rows_G),
        "Fd_k": tuple(Bound(b.sampled, up(b.bound), True, "spec") for b in ff["Fd_k"]),
    }
    if "G_u_goal" in ff:
        at = goal_box(enc, tr.goal, 1)
        Gg = enc.G_u(at, at)
        out["G_u_goal"] = tuple(
            at_a_point(f"G_u_goal {k + 1}", float(np.max(absmax(Gg[..., k]))), b,
                       "interval arithmetic at the goal", searches.settings.floor)
            for k, b in enumerate(ff["G_u_goal"])
        )
    return out
