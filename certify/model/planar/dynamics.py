"""Rigid-body dynamics of an n-link planar arm, vectorized over batches (MATH.md section 1).

Plant (1): ``M(q) qdd + Vm(q, qd) qd + G(q) + F(qd) = T``.

Geometry: joint k sits at ``o_k`` (``o_1 = 0``), link k points along ``phi_k = q_1 + ... + q_k`` from the
+x axis, ``o_{k+1} = o_k + l_k e(phi_k)``; the centre of mass of link i is
``p_i = o_i + R(phi_i) [cx_i, cy_i]`` and the payload is a point mass at the tip ``o_{n+1}``. A revolute
joint k moves a point p with velocity ``J (p - o_k) qd_k`` (``J`` the rotation by +90 degrees), which gives

    M_kl  = sum_{i >= max(k,l)} m_i (p_i - o_k).(p_i - o_l) + I_i
    dM_kl/dq_j = sum_{i >= max(j,k,l)} m_i [ (p_i - o_max(j,k)) x (p_i - o_l)
                                           + (p_i - o_max(j,l)) x (p_i - o_k) ]
    G_k   = g sum_{i >= k} m_i (p_i - o_k)_x,
    dG_k/dq_j = -g sum_{i >= max(j,k)} m_i (p_i - o_max(j,k))_y

(``x`` the planar cross product), and Vm from the Christoffel symbols of M — the only factorisation for which
``Mdot - 2 Vm`` is skew-symmetric, which the proof uses.

Shapes: ``q``, ``qd``, ``v`` are ``(..., n)`` in rad and rad/s; ``theta`` is ``(..., P)`` (layout in
`certify.model.planar.layout`); leading dimensions broadcast against each other. Results: M ``(..., n, n)``
kg m^2; Vm ``(..., n, n)`` kg m^2/s; G, F ``(..., n)`` N m. `PlanarArm` implements
`certify.model.manipulator.Manipulator`; its interval face is `certify.model.planar.intervals.IntervalArm`.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import TYPE_CHECKING

import numpy as np

from ..parameters import ParameterBox
from .layout import PlanarLayout

if TYPE_CHECKING:
    import pinocchio

    from .intervals import IntervalArm

__all__ = ["PlanarArm"]


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


@dataclass(frozen=True)
class PlanarArm:
    """The dynamics of a planar arm as functions of ``(q, theta)``; immutable, built once from the spec."""

    box: ParameterBox

    def __post_init__(self) -> None:
        if self.box.size != self.layout.size:
            raise ValueError(f"a {self.n}-link planar arm has {self.layout.size} parameters, "
                             f"not {self.box.size}")

    @property
    def n(self) -> int:
        return len(self.box.bodies)

    @cached_property
    def layout(self) -> PlanarLayout:
        """Where each quantity sits in theta."""
        return PlanarLayout(len(self.box.bodies))

    @property
    def theta_k(self) -> np.ndarray:
        """The known (nominal) parameters the controller uses, (P,)."""
        return self.box.nominal

    @property
    def inertial_joints(self) -> tuple[int, ...]:
        """M and Vm do not depend on q_1: rotating the whole arm changes no distance."""
        return tuple(range(1, self.n))

    @property
    def gravity_joints(self) -> tuple[int, ...]:
        return tuple(range(self.n))

    @property
    def inertial_parameters(self) -> tuple[int, ...]:
        """Lengths, masses, centres of mass, inertias and the payload act on M."""
        b = self.layout
        return tuple(sorted(i for part in (b.length, b.mass, b.com_x, b.com_y, b.inertia, b.payload)
                            for i in b.indices(part)))

    @property
    def gravity_parameters(self) -> tuple[int, ...]:
        """Lengths, masses, centres of mass, the payload and gravity act on G (the inertias do not)."""
        b = self.layout
        return tuple(sorted(i for part in (b.length, b.mass, b.com_x, b.com_y, b.payload, b.gravity)
                            for i in b.indices(part)))

    # --- geometry -------------------------------------------------------------------------------------
    def _bodies(self, q: np.ndarray, theta: np.ndarray):
        """Offsets ``D[..., i, k, :] = p_i - o_k`` (bodies i = links then payload), masses, inertias."""
        b, n = self.layout, self.n
        q = np.asarray(q, float)
        theta = np.asarray(theta, float)
        phi = np.cumsum(q, axis=-1)
        c, s = np.cos(phi), np.sin(phi)
        length = theta[..., b.length]
        cx, cy = theta[..., b.com_x], theta[..., b.com_y]
        step = np.stack([length * c, length * s], axis=-1)  # (..., n, 2)
        batch = np.broadcast_shapes(step.shape[:-2], theta.shape[:-1])
        step = np.broadcast_to(step, batch + (n, 2))
        o = np.concatenate([np.zeros(batch + (1, 2)), np.cumsum(step, axis=-2)], axis=-2)  # (..., n+1, 2)
        com = np.stack([cx * c - cy * s, cx * s + cy * c], axis=-1)
        p = np.concatenate([o[..., :n, :] + com, o[..., n:, :]], axis=-2)  # (..., n+1, 2): links, payload
        D = p[..., :, None, :] - o[..., None, :n, :]  # (..., n+1, n, 2)
        mass = np.concatenate([theta[..., b.mass], theta[..., b.payload : b.payload + 1]], axis=-1)
        inertia = np.concatenate([theta[..., b.inertia], np.zeros(theta.shape[:-1] + (1,))], axis=-1)
        return D, np.broadcast_to(mass, batch + (n + 1,)), np.broadcast_to(inertia, batch + (n + 1,))

    @cached_property
    def _mask_array(self) -> np.ndarray:
        n = self.n
        link_of = np.minimum(np.arange(n + 1), n - 1)
        return (link_of[:, None] >= np.arange(n)[None, :]).astype(float)

    def _mask(self) -> np.ndarray:
        """``mask[i, k] = 1`` when joint k moves body i (body n, the payload, rides on link n)."""
        return self._mask_array

    # --- dynamics -------------------------------------------------------------------------------------
    def M(self, q: np.ndarray, theta: np.ndarray, _bodies=None) -> np.ndarray:
        """Inertia matrix (..., n, n), symmetric positive definite."""
        D, m, inertia = _bodies if _bodies is not None else self._bodies(q, theta)
        mask = self._mask()
        Dm = D * mask[..., None]
        return np.einsum("...i,...ikx,...ilx->...kl", m, Dm, Dm) + np.einsum(
            "...i,ik,il->...kl", inertia, mask, mask
        )

    @cached_property
    def _dM_index(self) -> tuple[np.ndarray, np.ndarray]:
        """``top[j, k] = max(j, k)`` and ``moved[i, j, k, l]``: joints j, k and l all move body i."""
        n, mask = self.n, self._mask_array
        moved = mask[:, :, None, None] * mask[:, None, :, None] * mask[:, None, None, :]
        return np.maximum.outer(np.arange(n), np.arange(n)), moved

    def dM(self, q: np.ndarray, theta: np.ndarray, _bodies=None) -> np.ndarray:
        """``dM[..., j, k, l] = dM_kl / dq_j`` (..., n, n, n): ``sum_i m_i [j, k, l move i] (a_ijkl +
        a_ijlk)`` with ``a_ijkl = (p_i - o_max(j,k)) x (p_i - o_l)``."""
        D, m, _ = _bodies if _bodies is not None else self._bodies(q, theta)
        top, moved = self._dM_index
        a = _cross(D[..., top, None, :], D[..., :, None, None, :, :])  # (..., i, j, k, l)
        half = np.einsum("...i,ijkl,...ijkl->...jkl", m, moved, a)
        return half + np.swapaxes(half, -1, -2)

    def christoffel(self, q: np.ndarray, theta: np.ndarray, _bodies=None) -> np.ndarray:
        """``c[..., i, j, k] = 1/2 (dM_kj/dq_i + dM_ki/dq_j - dM_ij/dq_k)`` (MATH.md section 1)."""
        d = self.dM(q, theta, _bodies)
        return 0.5 * (
            np.einsum("...ikj->...ijk", d) + np.einsum("...jki->...ijk", d) - np.einsum("...kij->...ijk", d)
        )

    def Vm(self, q: np.ndarray, v: np.ndarray, theta: np.ndarray, _bodies=None) -> np.ndarray:
        """Coriolis/centripetal matrix in Christoffel form, ``Vm_kj = sum_i c_ijk v_i`` (..., n, n)."""
        c = self.christoffel(q, theta, _bodies)
        return np.einsum("...ijk,...i->...kj", c, np.asarray(v, float))

    def G(self, q: np.ndarray, theta: np.ndarray, _bodies=None) -> np.ndarray:
        """Gravity torque (..., n)."""
        D, m, _ = _bodies if _bodies is not None else self._bodies(q, theta)
        g = np.asarray(theta, float)[..., self.layout.gravity]
        return g[..., None] * np.einsum("...i,ik,...ik->...k", m, self._mask(), D[..., 0])

    def dG(self, q: np.ndarray, theta: np.ndarray) -> np.ndarray:
        """``dG[..., k, j] = dG_k / dq_j`` (..., n, n), symmetric (a Hessian of the potential)."""
        D, m, _ = self._bodies(q, theta)
        n = self.n
        mask = self._mask()
        top = np.maximum.outer(np.arange(n), np.arange(n))
        g = np.asarray(theta, float)[..., self.layout.gravity]
        w = m[..., :, None, None] * mask[:, :, None] * mask[:, None, :]
        return -g[..., None, None] * np.einsum("...ikj,...ikj->...kj", w, D[..., top, 1])

    def known_terms(self, q: np.ndarray, v: np.ndarray, theta: np.ndarray):
        """``(M, Vm(q, v), G)`` from one evaluation of the geometry (the controller's hot path)."""
        b = self._bodies(q, theta)
        return self.M(q, theta, b), self.Vm(q, v, theta, b), self.G(q, theta, b)

    def viscous(self, theta: np.ndarray) -> np.ndarray:
        """Viscous coefficients Fd (..., n), N m s/rad."""
        return np.asarray(theta, float)[..., self.layout.viscous]

    def forward_dynamics(
        self, q: np.ndarray, qd: np.ndarray, T: np.ndarray, theta: np.ndarray, extra: np.ndarray | float = 0.0
    ) -> np.ndarray:
        """qdd from plant (1) with ``F = Fd qd + extra`` (extra: Coulomb and disturbance torques)."""
        rhs = T - np.einsum("...kj,...j->...k", self.Vm(q, qd, theta), qd) - self.G(q, theta)
        rhs = rhs - self.viscous(theta) * qd - extra
        return np.linalg.solve(self.M(q, theta), rhs[..., None])[..., 0]

    # --- kinematics, the independent model, the interval face ------------------------------------------
    def joint_positions(self, q: np.ndarray, theta: np.ndarray) -> np.ndarray:
        """The base, joints 2..n and the tip, ``o_1 .. o_{n+1}``, in the plane z = 0: (..., n + 1, 3) m."""
        q = np.asarray(q, float)
        L = np.asarray(theta, float)[..., self.layout.length]
        phi = np.cumsum(q, axis=-1)
        steps = np.stack([L * np.cos(phi), L * np.sin(phi)], axis=-1)
        pts = np.concatenate([np.zeros(steps.shape[:-2] + (1, 2)), np.cumsum(steps, axis=-2)], axis=-2)
        return np.concatenate([pts, np.zeros(pts.shape[:-1] + (1,))], axis=-1)

    def pinocchio_model(self, theta: np.ndarray) -> pinocchio.Model:
        """The arm at theta built joint by joint in Pinocchio (`certify.model.planar.pinocchio`)."""
        from .pinocchio import pinocchio_model

        return pinocchio_model(self.layout, theta)

    def enclosures(self) -> IntervalArm:
        """The interval face (`certify.model.planar.intervals`)."""
        from .intervals import IntervalArm

        return IntervalArm(self)
