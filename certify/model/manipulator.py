"""The seam: what the rest of the house may ask of a robot (STYLE.md, "one new folder behind one interface").

A `Manipulator` is the float face: the rigid-body dynamics of plant (1), ``M(q) qdd + Vm(q, qd) qd + G(q) +
F(qd) = T`` (MATH.md section 1), as batched functions of the joint state and the parameter vector theta,
with the parameter box, forward kinematics and an independent Pinocchio model. Its interval face,
`certify.model.enclosures.Enclosures`, is what `certify.bounds` proves the constants from. Stages downstream
of the model never read an implementation's spec fields or parameter layout: a second kind of robot
(spatial DH or URDF arms) is a new folder next to `certify.model.planar` implementing these two protocols,
and one line in `certify.model.factory`.

Shapes: ``q``, ``qd``, ``v`` are ``(..., n)`` in rad and rad/s; ``theta`` is ``(..., P)`` (see
`certify.model.parameters`); leading dimensions broadcast against each other. Results: M ``(..., n, n)``
kg m^2; Vm ``(..., n, n)`` kg m^2/s; G, F ``(..., n)`` N m.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Protocol, runtime_checkable

import numpy as np

from .parameters import ParameterBox

if TYPE_CHECKING:  # Pinocchio is loaded only by what simulates
    import pinocchio

    from .enclosures import Enclosures

__all__ = ["Manipulator"]


@runtime_checkable
class Manipulator(Protocol):
    """The dynamics of one robot as functions of ``(q, theta)``; immutable, built once from the spec.

    Attributes
    ----------
    n : the number of joints (revolute, rad)
    box : the parameter space: names, groups per body, the box and the nominal, as doubles and exactly
    theta_k : (P,) the known (nominal) parameters the controller uses, ``box.nominal``
    inertial_joints : the joints M (hence Vm) depends on, increasing; the others are ignored by the inertial
        dynamics (a planar arm's first joint: rotating the whole arm changes no distance)
    gravity_joints : the joints G (hence dG/dq) depends on, increasing
    inertial_parameters : indices of theta that act on M (hence Vm), increasing
    gravity_parameters : indices of theta that act on G (hence dG/dq), increasing
    """

    @property
    def n(self) -> int: ...

    @property
    def box(self) -> ParameterBox: ...

    @property
    def theta_k(self) -> np.ndarray: ...

    @property
    def inertial_joints(self) -> tuple[int, ...]: ...

    @property
    def gravity_joints(self) -> tuple[int, ...]: ...

    @property
    def inertial_parameters(self) -> tuple[int, ...]: ...

    @property
    def gravity_parameters(self) -> tuple[int, ...]: ...

    def M(self, q: np.ndarray, theta: np.ndarray) -> np.ndarray:
        """Inertia matrix (..., n, n) kg m^2, symmetric positive definite."""
        ...

    def dM(self, q: np.ndarray, theta: np.ndarray) -> np.ndarray:
        """``dM[..., j, k, l] = dM_kl / dq_j`` (..., n, n, n) kg m^2/rad."""
        ...

    def christoffel(self, q: np.ndarray, theta: np.ndarray) -> np.ndarray:
        """``c[..., i, j, k] = 1/2 (dM_kj/dq_i + dM_ki/dq_j - dM_ij/dq_k)`` (..., n, n, n) kg m^2/rad
        (MATH.md section 1)."""
        ...

    def Vm(self, q: np.ndarray, v: np.ndarray, theta: np.ndarray) -> np.ndarray:
        """Coriolis/centripetal matrix in Christoffel form, ``Vm_kj = sum_i c_ijk v_i`` (..., n, n) kg m^2/s:
        the only factorisation for which ``Mdot - 2 Vm`` is skew-symmetric (MATH.md section 1)."""
        ...

    def G(self, q: np.ndarray, theta: np.ndarray) -> np.ndarray:
        """Gravity torque (..., n) N m, the gradient of the potential energy."""
        ...

    def dG(self, q: np.ndarray, theta: np.ndarray) -> np.ndarray:
        """``dG[..., k, j] = dG_k / dq_j`` (..., n, n) N m/rad, symmetric (the potential's Hessian)."""
        ...

    def known_terms(
        self, q: np.ndarray, v: np.ndarray, theta: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(M, Vm(q, v), G)`` at once (the controller's hot path)."""
        ...

    def viscous(self, theta: np.ndarray) -> np.ndarray:
        """Viscous coefficients Fd (..., n), N m s/rad."""
        ...

    def forward_dynamics(
        self, q: np.ndarray, qd: np.ndarray, T: np.ndarray, theta: np.ndarray, extra: np.ndarray | float = 0.0
    ) -> np.ndarray:
        """qdd (..., n) rad/s^2 from plant (1) with ``F = Fd qd + extra`` (extra: Coulomb and disturbance
        torques, N m)."""
        ...

    def joint_positions(self, q: np.ndarray, theta: np.ndarray) -> np.ndarray:
        """Forward kinematics: the base, every joint after it and the tip, ``(..., n + 1, 3)`` m, in the base
        frame (the recording's and the report's picture of the arm)."""
        ...

    def pinocchio_model(self, theta: np.ndarray) -> pinocchio.Model:
        """The same robot at parameters theta (P,) as a Pinocchio model, built independently of the
        functions above (the simulation's true plant integrates it; the contract tests compare them)."""
        ...

    def enclosures(self) -> Enclosures:
        """The interval face over the whole parameter box (`certify.model.enclosures`)."""
        ...
