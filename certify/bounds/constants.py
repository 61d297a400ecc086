"""The constants of the paper's Lemma (MATH.md section 2) and the betas of (13) built from them.

Every constant is a `Bound`: ``sampled`` is the best value seen by sampling (a lower estimate of a sup, an
upper estimate of the inf m1) and ``bound`` the value a proof uses. Sampled constants
(`certify.bounds.estimate`) have ``bound == sampled`` and ``rigorous`` False: such constants make a verdict
"estimated", never "certified"; `certify.bounds.rigorous` replaces each ``bound`` by an enclosure valid in
exact arithmetic (interval branch and bound) and sets ``rigorous``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

__all__ = ["Bound", "Constants", "Betas", "beta_terms", "k_alpha", "C_K_JOINTS"]

#: c_k (`Constants.c_k`) is searched only for arms whose inertia depends on at most this many joints: its
#: branch and bound runs over their box (every planar arm shipped); the spatial arms' Taylor forms do not
#: cover Vm_k, and their ultimate bounds are within 1.4 to 1.7 times the worst seen without it
C_K_JOINTS = 3


@dataclass(frozen=True)
class Bound:
    """One constant: sampled value, the value the proof uses, whether it is rigorous, and how it was found.

    argmax : where the sampled extreme was seen, as ``{"q": [...], "theta": {name: value}, "v": [...]}``.
    """

    sampled: float
    bound: float
    rigorous: bool
    method: str
    argmax: dict | None = None
    evaluations: int = 0

    @staticmethod
    def closed_form(value: float, method: str) -> Bound:
        """A constant known in closed form, evaluated in floating point (not yet an outward enclosure)."""
        return Bound(float(value), float(value), False, method)

    def get(self, which: str) -> float:
        return self.sampled if which == "sampled" else self.bound


@dataclass(frozen=True)
class Betas:
    """beta0..beta4 of (13a)/(13b) at one alpha; beta1, beta2, beta4 are the paper's barred constants."""

    alpha: float
    beta0: float
    beta1: float
    beta2: float
    beta3: float
    beta4: float


def k_alpha(alpha: float) -> float:
    """``||Edot|| <= k_alpha ||y||`` with ``k_alpha = sqrt(1 + alpha^2)`` (MATH.md section 1)."""
    return math.sqrt(1.0 + alpha * alpha)


@dataclass(frozen=True)
class Constants:
    """Every constant of MATH.md section 2 over the operating set, plus what torque limits need.

    feedforward : per joint, sup ||row_i M_k||, sup ||row_i Vm_k(q, v)|| / ||v||, sup |G_k,i|, Fd_k,i, and
    sup |G_u,i(goal)| when the goal's gravity is measured (the constant the controller then adds); empty
    when the spec gives no torque limits.
    goal_gravity : sup_theta ||G_u(q_goal)|| (None without a goal): zero means eq. (22) holds.
    goal_gravity_noise : below this, a *sampled* goal_gravity is the floating-point noise of a zero (a
    rigorous one must be exactly 0); N m.
    c_k : sup ||Vm_k(q, v)|| over unit v, the known Coriolis matrix's size, for Theorem 1's shifted
    function (docs/math.md, "A shifted function"); None where it is not computed (`C_K_JOINTS`).
    """

    m1: Bound
    m2: Bound
    m3: Bound
    lambda3: Bound
    v_d: Bound
    c_u: Bound
    c_u_prime: Bound
    g_u: Bound
    f_d: Bound
    f_s: Bound
    t_d: Bound
    L_g: Bound
    radius: float
    rest_radius: float
    goal_gravity: Bound | None = None
    feedforward: dict[str, tuple[Bound, ...]] = field(default_factory=dict)
    goal_gravity_noise: float = 0.0
    c_k: Bound | None = None

    @property
    def rigorous(self) -> bool:
        """Whether every constant a proof uses is an enclosure valid in exact arithmetic."""
        used = [self.m1, self.m2, self.m3, self.lambda3, self.v_d, self.c_u, self.c_u_prime, self.g_u]
        used += [self.f_d, self.f_s, self.t_d, self.L_g]
        used += [b for bs in self.feedforward.values() for b in bs]
        used += [self.c_k] if self.c_k is not None else []
        return all(b.rigorous for b in used)

    def named(self) -> dict[str, Bound]:
        """The constants by their MATH.md names (c'_u as ``c_u_prime``; c_k only where computed)."""
        names = ["m1", "m2", "m3", "lambda3", "v_d", "c_u", "c_u_prime", "g_u", "f_d", "f_s", "t_d", "L_g"]
        out = {k: getattr(self, k) for k in names}
        if self.c_k is not None:
            out["c_k"] = self.c_k
        return out

    def betas(self, alpha: float, which: str = "bound") -> Betas:
        """(13) at ``alpha`` from the ``bound`` (or ``sampled``) values; see `beta_terms`."""
        b = beta_terms(
            self.c_u.get(which), self.c_u_prime.get(which), self.v_d.get(which), self.f_d.get(which),
            self.g_u.get(which), self.f_s.get(which), self.t_d.get(which), k_alpha(alpha),
        )
        return Betas(alpha, *(float(x) for x in b))


def beta_terms(c_u, c_u_prime, v_d, f_d, g_u, f_s, t_d, ka):
    """(13): ``||N_u|| <= beta0 + beta1 ||y|| + beta2 ||y||^2``, ``||Vm_u|| <= beta3 + beta4 ||y||``.

    With ``w = ||qd|| <= v_d + k_alpha ||y||``: ``||Vm_u(q, qd) qd|| <= c'_u w^2``, ``||G_u|| <= g_u``,
    ``||F_u|| <= f_d w + f_s + t_d`` (MATH.md section 2). Generic in the number type, so the theorems can
    evaluate it in interval arithmetic; returns ``(beta0, beta1, beta2, beta3, beta4)``.
    """
    beta0 = c_u_prime * v_d * v_d + g_u + f_d * v_d + f_s + t_d
    beta1 = 2 * c_u_prime * v_d * ka + f_d * ka
    beta2 = c_u_prime * ka * ka
    beta3 = c_u * v_d
    beta4 = c_u * ka
    return beta0, beta1, beta2, beta3, beta4
