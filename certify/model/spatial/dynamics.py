"""`SpatialArm`: a DH arm's float face (`certify.model.manipulator.Manipulator`), from its table and theta
(`certify.model.spatial.layout`) through the regressor dynamics of `certify.model.spatial.chain`.

The payload is a rigid body fixed to the last frame: its parameters about that frame's origin add to the
last body's (``pi`` is additive for bodies in one frame). The rotor inertias add to M's diagonal.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import TYPE_CHECKING

import numpy as np

from ..parameters import ParameterBox
from . import chain
from .layout import SpatialLayout

if TYPE_CHECKING:
    import pinocchio

__all__ = ["SpatialArm"]


def _inertia_matrix(e: np.ndarray) -> np.ndarray:
    """(..., 3, 3) from (..., 6) entries in the spec's order xx, yy, zz, xy, xz, yz."""
    return chain.symmetric(*(e[..., k] for k in range(6)))


@dataclass(frozen=True)
class SpatialArm:
    """A serial arm of revolute joints: its DH table, parameter box, and whether the payload's inertia is per
    kilogram of its mass."""

    table: chain.DHTable
    box: ParameterBox
    payload_per_kg: bool = False

    def __post_init__(self) -> None:
        size = SpatialLayout(self.table.n).size
        if self.box.size != size:
            raise ValueError(f"a {self.table.n}-joint DH arm has {size} parameters, not {self.box.size}")

    # --- the seam's attributes ---------------------------------------------------------------------------
    @property
    def n(self) -> int:
        return self.table.n

    @cached_property
    def layout(self) -> SpatialLayout:
        return SpatialLayout(self.n)

    @property
    def theta_k(self) -> np.ndarray:
        return self.box.nominal

    @property
    def inertial_joints(self) -> tuple[int, ...]:
        """M does not depend on q_1: turning the whole arm about joint 1's fixed axis keeps its kinetic
        energy."""
        return tuple(range(1, self.n))

    @cached_property
    def gravity_joints(self) -> tuple[int, ...]:
        """G ignores q_1 only when joint 1's axis is parallel to gravity (detected exactly: the axis's and
        gravity's cross product is 0 in floating point, e.g. a base axis along z and gravity along -z);
        otherwise every joint."""
        g = self.box.nominal[self.layout.gravity]
        lo, hi = self.box.lo[self.layout.gravity], self.box.hi[self.layout.gravity]
        axis = chain.kinematics(self.table, np.zeros(self.n)).z[0]
        parallel = np.array_equal(lo, hi) and not np.any(np.cross(axis, g)) and np.count_nonzero(axis) == 1
        return tuple(range(1, self.n)) if parallel else tuple(range(self.n))

    @property
    def inertial_parameters(self) -> tuple[int, ...]:
        """The bodies, rotors and payload act on M."""
        L = self.layout
        return tuple(sorted(int(i) for i in np.concatenate([L.bodies.ravel(), L.armature, L.payload])))

    @property
    def gravity_parameters(self) -> tuple[int, ...]:
        """Masses, centres of mass and gravity act on G (inertias and rotors do not)."""
        L = self.layout
        parts = [L.bodies[:, :4].ravel(), L.payload[:4], L.gravity]
        return tuple(sorted(int(i) for i in np.concatenate(parts)))

    # --- parameters --------------------------------------------------------------------------------------
    def regressor_parameters(self, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """pi (..., n, 10) about each frame's origin (the payload added to the last body), the rotor
        inertias (..., n) and gravity (..., 3), from theta (..., P)."""
        th = np.asarray(theta, float)
        L = self.layout
        b = th[..., L.bodies]  # (..., n, 10)
        pi = chain.origin_inertia(b[..., 0], b[..., 1:4], _inertia_matrix(b[..., 4:]))
        last = chain.origin_inertia(*self._payload(th))
        pi = np.concatenate([pi[..., :-1, :], (pi[..., -1, :] + last)[..., None, :]], axis=-2)
        return pi, th[..., L.armature], th[..., L.gravity]

    def _payload(self, th: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The payload's mass (...), centre of mass (..., 3) and inertia about it (..., 3, 3), in the last
        frame (the per-kilogram inertia scaled by the mass)."""
        p = th[..., self.layout.payload]
        inertia = _inertia_matrix(p[..., 4:])
        if self.payload_per_kg:
            inertia = inertia * p[..., 0, None, None]
        return p[..., 0], p[..., 1:4], inertia

    # --- dynamics ----------------------------------------------------------------------------------------
    def M(self, q: np.ndarray, theta: np.ndarray) -> np.ndarray:
        pi, J, _ = self.regressor_parameters(theta)
        return chain.mass_matrix(chain.kinematics(self.table, q), pi, J)

    def dM(self, q: np.ndarray, theta: np.ndarray) -> np.ndarray:
        pi, _, _ = self.regressor_parameters(theta)
        return chain.mass_matrix_derivative(chain.kinematics(self.table, q), pi)

    def christoffel(self, q: np.ndarray, theta: np.ndarray) -> np.ndarray:
        return chain.christoffel(self.dM(q, theta))

    def Vm(self, q: np.ndarray, v: np.ndarray, theta: np.ndarray) -> np.ndarray:
        return np.einsum("...ijk,...i->...kj", self.christoffel(q, theta), np.asarray(v, float))

    def G(self, q: np.ndarray, theta: np.ndarray) -> np.ndarray:
        pi, _, g = self.regressor_parameters(theta)
        return chain.gravity_torque(chain.kinematics(self.table, q), pi, g)

    def dG(self, q: np.ndarray, theta: np.ndarray) -> np.ndarray:
        pi, _, g = self.regressor_parameters(theta)
        return chain.gravity_derivative(chain.kinematics(self.table, q), pi, g)

    def known_terms(self, q: np.ndarray, v: np.ndarray, theta: np.ndarray):
        """``(M, Vm(q, v), G)`` from one evaluation of the kinematics."""
        pi, J, g = self.regressor_parameters(theta)
        kin = chain.kinematics(self.table, q)
        M, dM = chain.inertia_terms(kin, pi, J)
        Vm = np.einsum("...ijk,...i->...kj", chain.christoffel(dM), np.asarray(v, float))
        return M, Vm, chain.gravity_torque(kin, pi, g)

    def viscous(self, theta: np.ndarray) -> np.ndarray:
        return np.asarray(theta, float)[..., self.layout.viscous]

    def forward_dynamics(
        self, q: np.ndarray, qd: np.ndarray, T: np.ndarray, theta: np.ndarray, extra: np.ndarray | float = 0.0
    ) -> np.ndarray:
        """qdd from plant (1) with ``F = Fd qd + extra``."""
        M, Vm, G = self.known_terms(q, qd, theta)
        rhs = T - np.einsum("...kj,...j->...k", Vm, qd) - G - self.viscous(theta) * qd - extra
        return np.linalg.solve(M, rhs[..., None])[..., 0]

    # --- kinematics, the independent model, the interval face --------------------------------------------
    def joint_positions(self, q: np.ndarray, theta: np.ndarray) -> np.ndarray:
        """The base and the origins of DH frames 1..n (the last one the flange), (..., n + 1, 3) m."""
        p = chain.kinematics(self.table, q).p
        return np.concatenate([np.zeros(p.shape[:-2] + (1, 3)), p], axis=-2)

    def pinocchio_model(self, theta: np.ndarray) -> pinocchio.Model:
        """The arm at theta (P,) in Pinocchio, built from the table and the spec's own numbers (masses,
        centres of mass, inertias about them), with the payload as a body of its own."""
        from .pinocchio import pinocchio_chain

        th = np.asarray(theta, float)
        L = self.layout
        b = th[L.bodies]
        return pinocchio_chain(self.table, b[:, 0], b[:, 1:4], _inertia_matrix(b[:, 4:]), th[L.armature],
                               th[L.gravity], payload=self._payload(th))

    def enclosures(self):
        """The interval face of spatial arms is not written yet (issue 11): a DH spec is refused before
        any stage could ask for it."""
        raise NotImplementedError("spatial arms have no interval enclosures yet")
