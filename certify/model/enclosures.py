"""The interval face of a manipulator: what `certify.bounds` proves every constant from (MATH.md section 2).

Every method evaluates over a batch of N joint boxes ``[qlo[r], qhi[r]]`` (rad) in outward-rounded interval
arithmetic (`ival` intervals, numpy-shaped) and returns an enclosure valid in exact arithmetic. The columns
of a joint box are the joints the quantity depends on: ``inertial_joints`` for M, M_u, Vm_u and the nominal
M_k, Vm_k (so ``qlo`` is ``(N, len(inertial_joints))``), ``gravity_joints`` for G_u, dG_u and G_k.

Parameters enter through V *vertices*: points of the implementation's own parameterisation (for planar
arms, the per-link inertial parameters and gravity) such that the image of the whole parameter box lies in
the box they span, and the dynamics are affine in each parameter group. The unknown parts (subscript u)
are ``X(q, theta) - X_k(q)``, the true robot anywhere in the box minus the controller's known part at
theta_k (its doubles; MATH.md section 1, and section 8.1 when kinematic parameters are uncertain too).
Hence every quantity a constant takes the sup of (a norm, lambda_max; lambda_min's inf), being convex in
each parameter group, attains its extreme over the box at a vertex: a constant is the extreme over the
vertex axis of an enclosure computed per vertex. The nominal rows (subscript k) have one "vertex", theta_k.

Every per-vertex method also takes ``vertices`` (N, W), integer indices into its quantity's vertex axis
(each box its own, repeats allowed): it then returns those entries only, ``(N, W, ...)``, the same numbers
as the full axis holds there. The branch and bound evaluates a box at the vertices still live on it
(`certify.bounds.branch_and_bound`), so a large vertex set costs only where its vertices matter.

Shapes: M-like results ``(N, V, n, n)``; G-like ``(N, V_G, n)``; at K corner directions ``X`` (N, K, n) the
Coriolis matrices are ``(N, V_Vm, K, n, n)`` with ``Vm(q, x)_kj = sum_i c_ijk x_i``. Units as in
`certify.model.manipulator`.
"""

from __future__ import annotations

from typing import Any, Protocol, runtime_checkable

import ival
import numpy as np

__all__ = ["Enclosures", "TightForms"]


@runtime_checkable
class TightForms(Protocol):
    """Structure-specific bounds tighter than the generic enclosures on small boxes (optional)."""

    def lambda_min_lower(self, qlo: np.ndarray, qhi: np.ndarray, vertices: np.ndarray | None = None
                         ) -> np.ndarray:
        """Lower bounds of lambda_min(M(q; vertex v)) over each box, kg m^2: (N, V), or (N, W) at
        ``vertices`` of M's axis."""
        ...

    def Vm_u_norm_upper(
        self, qlo: np.ndarray, qhi: np.ndarray, box: np.ndarray, vertex: np.ndarray, x: np.ndarray
    ) -> np.ndarray:
        """Upper bounds of ``||Vm_u(q, x_m; vertex_m)||_2`` over joint box ``box_m`` of ``(qlo, qhi)``, for
        flat batches ``box``, ``vertex`` (M,) integer indices and directions ``x`` (M, n): (M,) kg m^2/s."""
        ...


@runtime_checkable
class Enclosures(Protocol):
    """Interval enclosures of one manipulator's dynamics over joint boxes and its whole parameter box.

    Attributes
    ----------
    n : joints; inertial_joints, gravity_joints : the joint box columns (see the module docstring)
    vertex_count : V, the length of M's per-vertex axis; those of Vm and G are at most as long (vertices that
        differ only where Vm or G do not look count once there), and the tight form's Vm vertices are Vm's
    vertex_counts : each axis's length, ``{"M": ..., "Vm": ..., "G": ...}`` (G's serves dG too)
    vertex_blocks : how many equal contiguous blocks each axis is made of: a row of ``vertices`` stays within
        one block (a planar arm's blocks are its length vertices, each with its own regressor)
    method_note : what a constant's method string adds about these enclosures ("" when nothing)
    mirror_symmetric : whether the arm's mirror image is the arm: ``M(-q) = M(q)`` and ``Vm(-q, v) =
        -Vm(q, v)`` over the inertial joints, for the nominal and for every parameter vector of the box (which
        the mirror maps onto itself), so that M_u's and Vm_u's extremes over a joint box symmetric about 0
        are those over half of it
    affine_forms : whether `affine` gives Taylor forms (then the searches bound the extremes of M, M_u, G_u,
        dG_u and the Christoffel symbols of M_u by the vertex rule, `certify.bounds.vertex_rule`)
    """

    @property
    def n(self) -> int: ...

    @property
    def inertial_joints(self) -> tuple[int, ...]: ...

    @property
    def gravity_joints(self) -> tuple[int, ...]: ...

    @property
    def vertex_count(self) -> int: ...

    @property
    def vertex_counts(self) -> dict[str, int]: ...

    @property
    def vertex_blocks(self) -> dict[str, int]: ...

    @property
    def method_note(self) -> str: ...

    @property
    def mirror_symmetric(self) -> bool: ...

    @property
    def affine_forms(self) -> bool: ...

    # the true inertia and the unknown parts, per vertex
    def M(self, qlo: np.ndarray, qhi: np.ndarray, vertices: np.ndarray | None = None) -> ival.Interval:
        """``M(q; vertex v)``, (N, V, n, n)."""
        ...

    def M_u(self, qlo: np.ndarray, qhi: np.ndarray, vertices: np.ndarray | None = None) -> ival.Interval:
        """``M(q; vertex v) - M_k(q)``, (N, V, n, n)."""
        ...

    def Vm_u_coefficients(self, qlo: np.ndarray, qhi: np.ndarray, vertices: np.ndarray | None = None) -> Any:
        """The Christoffel coefficients of Vm_u over each box (opaque: `Vm_u_at` contracts them, at the same
        ``vertices``)."""
        ...

    def Vm_u_at(self, coefficients: Any, X: np.ndarray, vertices: np.ndarray | None = None) -> ival.Interval:
        """``Vm_u(q, x_j)`` at point directions X (N, K, n): (N, V, K, n, n)."""
        ...

    def G_u(self, qlo: np.ndarray, qhi: np.ndarray, vertices: np.ndarray | None = None) -> ival.Interval:
        """``G(q; vertex v) - G_k(q)``, (N, V, n); a point q is the box ``qlo = qhi = q``."""
        ...

    def dG_u(self, qlo: np.ndarray, qhi: np.ndarray, vertices: np.ndarray | None = None) -> ival.Interval:
        """``dG/dq (q; vertex v) - dG_k/dq (q)``, (N, V, n, n)."""
        ...

    # the controller's known part at theta_k (the feedforward rows of torque limits)
    def M_k(self, qlo: np.ndarray, qhi: np.ndarray) -> ival.Interval:
        """``M(q, theta_k)``, (N, 1, n, n)."""
        ...

    def Vm_k_coefficients(self, qlo: np.ndarray, qhi: np.ndarray) -> Any:
        """The Christoffel coefficients of Vm_k over each box (opaque: `Vm_k_at` contracts them)."""
        ...

    def Vm_k_at(self, coefficients: Any, X: np.ndarray) -> ival.Interval:
        """``Vm_k(q, x_j)`` at point directions X (N, K, n): (N, 1, K, n, n)."""
        ...

    def G_k(self, qlo: np.ndarray, qhi: np.ndarray) -> ival.Interval:
        """``G(q, theta_k)``, (N, 1, n)."""
        ...

    def affine(self, quantity: str, qlo: np.ndarray, qhi: np.ndarray, vertices: np.ndarray | None = None
               ) -> Any:
        """When `affine_forms`: quantity ("M", "M_u", "G_u", "dG_u" or "C_u") over each box as a centre plus
        one slope per joint of the box (in the box's scaled coordinates), with an enclosed remainder (a
        ``Taylor`` of `certify.model.spatial.intervals`: center, slopes, remainder), at the same vertex axis
        as `M`, `M_u`, `G_u`."""
        ...

    def tight_forms(self) -> TightForms | None:
        """Tighter structure-specific bounds, or None when this implementation (or this arm) has none."""
        ...
