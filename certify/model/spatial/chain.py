"""A serial chain of revolute joints (`Chain`: fixed placements and turns about z; from a Denavit-Hartenberg
table or a URDF), and its rigid-body dynamics in regressor form (MATH.md section 1): linear in each body's
ten inertial parameters and in the rotor inertias.

DH frames. Body i (1-based) carries frame i. In the *standard* convention frame i is frame i-1 times
``Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i)`` and joint i turns about z_{i-1} through o_{i-1}; in the
*modified* (Craig's) convention it is ``Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(theta_i) Tz(d_i)`` (the row's
``a, alpha`` are those of the link before, as in Craig's table) and joint i turns about z_i through o_i.
``theta_i = q_i + offset_i``. Frame 0 is the base.

Parameters of body i, in its frame: ``pi_i = (m, h_x, h_y, h_z, I_xx, I_xy, I_xz, I_yy, I_yz, I_zz)`` with
``h = m c`` (c the centre of mass) and I the inertia about the frame's *origin* (``I_c + m (|c|^2 1 -
c c')`` for the inertia I_c about the centre of mass, `origin_inertia`). The kinetic energy of body i is
``1/2 m |v_o|^2 + omega' [h_w]x v_o + 1/2 omega' I_w omega`` (v_o the velocity of its origin, omega its
angular velocity, h_w and I_w in the base frame), linear in pi_i; the rotor inertias J add
``1/2 J_i qd_i^2``.

M is assembled from composite spatial inertias about the base origin (`_composite`: what each joint
carries), ``M_ab = S_a' Ic_max(a,b) S_b`` with S the joint axes as unit twists. Derivatives are exact, from
one rule: whatever is rigidly attached downstream of joint k turns about its axis, so a vector u changes by
``z_k x u``, a point p by ``z_k x (p - o_k)``, a twist S by ``S_k x S`` and a spatial inertia I by ``(S_k
x*) I - I (S_k x)`` per unit of q_k.
Shapes: q (..., n); pi (..., n, 10); armature (..., n); leading dimensions broadcast.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

__all__ = ["Chain", "DHTable", "Kinematics", "kinematics", "origin_inertia", "symmetric", "mass_matrix",
           "mass_matrix_derivative", "inertia_terms", "gravity_torque", "gravity_derivative", "christoffel"]

CONVENTIONS = ("standard", "modified")


@dataclass(frozen=True)
class Chain:
    """A serial chain of revolute joints, each about its own frame's z axis. Joint i's frame is joint
    i-1's (after its rotation; the base's for the first) moved by the fixed placement ``(X_R[i], X_p[i])``,
    then turned by q_i about its z; body i's frame, where its parameters are written, is joint i's moved by
    ``(B_R[i], B_p[i])``. A DH table (`DHTable.chain`) and a URDF (`certify.model.spatial.urdf`) are both
    written this way. Shapes: X_R, B_R (n, 3, 3); X_p, B_p (n, 3)."""

    X_R: np.ndarray
    X_p: np.ndarray
    B_R: np.ndarray
    B_p: np.ndarray

    @property
    def n(self) -> int:
        return len(self.X_p)


@dataclass(frozen=True)
class DHTable:
    """One row per joint, base to tip: a (m), d (m), alpha (rad), offset (rad), each (n,)."""

    convention: str
    a: np.ndarray
    d: np.ndarray
    alpha: np.ndarray
    offset: np.ndarray

    def __post_init__(self) -> None:
        if self.convention not in CONVENTIONS:
            raise ValueError(f"DH convention {self.convention!r} is not one of {CONVENTIONS}")
        for name in ("a", "d", "alpha", "offset"):
            object.__setattr__(self, name, np.asarray(getattr(self, name), float).reshape(-1))
        if not len({len(self.a), len(self.d), len(self.alpha), len(self.offset)}) == 1:
            raise ValueError("DH table columns of different lengths")

    @property
    def n(self) -> int:
        return len(self.a)

    @cached_property
    def chain(self) -> Chain:
        """The table as placements. Standard: joint i turns frame i-1 about its z, so its placement is body
        i-1's (the base for i = 1) then ``Rz(offset_i)``, and body i is ``Tz(d_i) Tx(a_i) Rx(alpha_i)`` from
        it. Modified: the placement is body i-1's then ``Rx(alpha_i) Tx(a_i) Rz(offset_i)``, and body i is
        ``Tz(d_i)`` from it."""
        n = self.n
        X_R, X_p, B_R, B_p = np.zeros((n, 3, 3)), np.zeros((n, 3)), np.zeros((n, 3, 3)), np.zeros((n, 3))
        prev_R, prev_p = np.eye(3), np.zeros(3)
        for i in range(n):
            Rz = _rot_z(np.asarray(self.offset[i]))
            if self.convention == "standard":
                X_R[i], X_p[i] = prev_R @ Rz, prev_p
                B_R[i], B_p[i] = _rot_x(self.alpha[i]), (self.a[i], 0.0, self.d[i])
            else:
                X_R[i] = prev_R @ _rot_x(self.alpha[i]) @ Rz
                X_p[i] = prev_p + prev_R @ np.array([self.a[i], 0.0, 0.0])
                B_R[i], B_p[i] = np.eye(3), (0.0, 0.0, self.d[i])
            prev_R, prev_p = B_R[i], B_p[i]
        return Chain(X_R, X_p, B_R, B_p)


@dataclass(frozen=True)
class Kinematics:
    """World (base-frame) quantities at a batch of configurations: R (..., n, 3, 3) and p (..., n, 3) the
    body frames; z (..., n, 3) the joint axes and o (..., n, 3) a point on each."""

    R: np.ndarray
    p: np.ndarray
    z: np.ndarray
    o: np.ndarray


def _rot_z(t: np.ndarray) -> np.ndarray:
    t = np.asarray(t, float)
    c, s = np.cos(t), np.sin(t)
    R = np.zeros(t.shape + (3, 3))
    R[..., 0, 0], R[..., 0, 1], R[..., 1, 0], R[..., 1, 1], R[..., 2, 2] = c, -s, s, c, 1.0
    return R


def _rot_x(t: float) -> np.ndarray:
    c, s = np.cos(t), np.sin(t)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def kinematics(chain: Chain | DHTable, q: np.ndarray) -> Kinematics:
    """The body frames and joint axes at configurations q (..., n)."""
    ch = chain.chain if isinstance(chain, DHTable) else chain
    q = np.asarray(q, float)
    batch = q.shape[:-1]
    R = np.broadcast_to(np.eye(3), batch + (3, 3))
    p = np.zeros(batch + (3,))
    Rs, ps, zs, os_ = [], [], [], []
    for i in range(ch.n):
        p = p + R @ ch.X_p[i]
        R = R @ ch.X_R[i]
        zs.append(R[..., :, 2])
        os_.append(p)
        R = R @ _rot_z(q[..., i])
        Rs.append(R @ ch.B_R[i])
        ps.append(p + R @ ch.B_p[i])
    return Kinematics(np.stack(Rs, -3), np.stack(ps, -2), np.stack(zs, -2), np.stack(os_, -2))


def origin_inertia(mass: np.ndarray, com: np.ndarray, inertia_com: np.ndarray) -> np.ndarray:
    """pi (..., 10) from a mass (...), a centre of mass (..., 3) and the inertia about it (..., 3, 3)."""
    m = np.asarray(mass, float)
    c = np.asarray(com, float)
    Ic = np.asarray(inertia_com, float)
    shift = np.sum(c * c, -1)[..., None, None] * np.eye(3) - c[..., :, None] * c[..., None, :]
    Io = Ic + m[..., None, None] * shift
    h = m[..., None] * c
    return np.concatenate([m[..., None], h, Io[..., [0, 0, 0, 1, 1, 2], [0, 1, 2, 1, 2, 2]]], -1)


def symmetric(xx, yy, zz, xy, xz, yz) -> np.ndarray:
    """The symmetric 3x3 matrices (..., 3, 3) with these entries (each (...))."""
    entries = [np.asarray(e, float) for e in (xx, yy, zz, xy, xz, yz)]
    out = np.empty(np.broadcast_shapes(*(e.shape for e in entries)) + (3, 3))
    for (i, j), e in zip(((0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2)), entries, strict=True):
        out[..., i, j] = out[..., j, i] = e
    return out


def _unpack(pi: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """m (..., n), h (..., n, 3), I (..., n, 3, 3) from pi (..., n, 10)."""
    pi = np.asarray(pi, float)
    xx, xy, xz, yy, yz, zz = (pi[..., 4 + k] for k in range(6))
    return pi[..., 0], pi[..., 1:4], symmetric(xx, yy, zz, xy, xz, yz)


def _world(kin: Kinematics, pi: np.ndarray, rotated: bool = True):
    """m (..., n), h_w (..., n, 3), I_w (..., n, 3, 3): each body's parameters in the base frame (I_w None
    unless ``rotated``)."""
    m, h, inertia = _unpack(pi)
    R = kin.R
    hw = (R @ h[..., None])[..., 0]
    return m, hw, (R @ inertia @ np.swapaxes(R, -1, -2) if rotated else None)


def _cross(u: np.ndarray, w: np.ndarray) -> np.ndarray:
    """``u x w`` over the last axis, leading dimensions broadcast (componentwise: np.cross copies its
    operands into a moved layout, several times slower on the batches here)."""
    u0, u1, u2 = u[..., 0], u[..., 1], u[..., 2]
    w0, w1, w2 = w[..., 0], w[..., 1], w[..., 2]
    out = np.empty(np.broadcast_shapes(u.shape, w.shape))
    out[..., 0], out[..., 1], out[..., 2] = u1 * w2 - u2 * w1, u2 * w0 - u0 * w2, u0 * w1 - u1 * w0
    return out


def _skew(u: np.ndarray) -> np.ndarray:
    out = np.zeros(u.shape + (3,))
    out[..., 0, 1], out[..., 0, 2], out[..., 1, 2] = -u[..., 2], u[..., 1], -u[..., 0]
    out[..., 1, 0], out[..., 2, 0], out[..., 2, 1] = u[..., 2], -u[..., 1], u[..., 0]
    return out


def _mcross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The spatial (motion) cross product ``a x b`` of twists ``(omega, v at the base origin)`` (..., 6)."""
    wa, va, wb, vb = a[..., :3], a[..., 3:], b[..., :3], b[..., 3:]
    return np.concatenate([_cross(wa, wb), _cross(wa, vb) + _cross(va, wb)], -1)


def _suffix_sum(x: np.ndarray, axis: int) -> np.ndarray:
    """``out[j] = sum_{i >= j} x[i]`` along ``axis`` (what joint j carries: bodies j..n)."""
    return np.flip(np.cumsum(np.flip(x, axis), axis), axis)


def _composite(kin: Kinematics, pi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """S (..., n, 6): the joint axes as unit twists ``(z_j, o_j x z_j)`` at the base origin; Ic (..., n, 6,
    6): the composite spatial inertias about the base origin, ``Ic_j = sum_{i >= j}`` of body i's
    ``[[I_O, [h]x], [[h]x', m 1]]`` (I_O its inertia about the origin, h = m p_i + h_w its first moment).
    With ``[a]x [b]x = b a' - (a . b) 1``, body i's ``I_O = I_w - m [p]x [p]x - [p]x [h_w]x - [h_w]x [p]x =
    I_w - p h' - h_w p' + (m |p|^2 + 2 p . h_w) 1``; the sums over i >= j are taken of I_O, h and m, and the
    6 x 6 matrices built once from them."""
    m, hw, Iw = _world(kin, pi)
    p = kin.p
    h = m[..., None] * p + hw
    trace = m * np.sum(p * p, -1) + 2.0 * np.sum(p * hw, -1)
    IO = Iw - p[..., :, None] * h[..., None, :] - hw[..., :, None] * p[..., None, :]
    IO = IO + trace[..., None, None] * np.eye(3)
    IO, h, m = _suffix_sum(IO, -3), _suffix_sum(h, -2), _suffix_sum(m, -1)
    Ic = np.zeros(IO.shape[:-2] + (6, 6))
    Ic[..., :3, :3] = IO
    Hh = _skew(h)
    Ic[..., :3, 3:] = Hh
    Ic[..., 3:, :3] = np.swapaxes(Hh, -1, -2)
    Ic[..., [3, 4, 5], [3, 4, 5]] = m[..., None]
    S = np.concatenate([kin.z, _cross(kin.o, kin.z)], -1)
    return S, Ic


def _carried(S: np.ndarray, Ic: np.ndarray) -> np.ndarray:
    """(..., j, b, 6): ``Ic_j S_b``."""
    return np.swapaxes(Ic @ np.swapaxes(S, -1, -2)[..., None, :, :], -1, -2)


def _mass(S: np.ndarray, A: np.ndarray, armature) -> np.ndarray:
    n = S.shape[-2]
    a, b = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    IS = A[..., np.maximum(a, b), b, :]  # (..., a, b, 6): Ic_max(a,b) S_b
    return np.einsum("...ax,...abx->...ab", S, IS) + np.asarray(armature, float)[..., None] * np.eye(n)


def _mass_derivative(S: np.ndarray, A: np.ndarray) -> np.ndarray:
    n = S.shape[-2]
    X = _mcross(S[..., :, None, :], S[..., None, :, :])  # (..., k, a, 6): S_k x S_a
    X = X * (np.arange(n)[:, None] > np.arange(n)[None, :])[..., None]  # [k > a]
    k, b = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    D = -(X @ np.swapaxes(A[..., np.maximum(k, b), b, :], -1, -2))  # (..., k, a, b)
    return D + np.swapaxes(D, -1, -2)


def mass_matrix(kin: Kinematics, pi: np.ndarray, armature: np.ndarray | float = 0.0) -> np.ndarray:
    """M (..., n, n): ``M_ab = S_a' Ic_max(a,b) S_b`` (joint a and b both move bodies max(a, b)..n), plus
    diag(armature)."""
    S, Ic = _composite(kin, pi)
    return _mass(S, _carried(S, Ic), armature)


def mass_matrix_derivative(kin: Kinematics, pi: np.ndarray) -> np.ndarray:
    """``dM[..., k, a, b] = dM_ab / dq_k`` (..., n, n, n). Joint k turns the axes downstream of it, ``dS_a /
    dq_k = S_k x S_a`` for k < a, and the bodies it carries, ``dIc_j / dq_k = (S_k x*) Ic_c - Ic_c (S_k x)``
    with c = max(j, k) (``x*`` the dual cross product, ``-(S_k x)'``); so with ``X_ka = S_k x S_a``, j =
    max(a, b) and c = max(j, k): ``dM_kab = [k < a] X_ka' Ic_j S_b + [k < b] S_a' Ic_j X_kb - X_ka' Ic_c S_b -
    S_a' Ic_c X_kb`` (Ic symmetric). It vanishes when k < a and k < b: joint k moves both rigidly. For k < a
    the first and third terms cancel (c = j), and X_kk = 0, so they are ``D_kab = -[k > a] X_ka' Ic_max(k,b)
    S_b``; the second and fourth are D_kba: ``dM_kab = D_kab + D_kba``, which is what is computed."""
    S, Ic = _composite(kin, pi)
    return _mass_derivative(S, _carried(S, Ic))


def inertia_terms(kin: Kinematics, pi: np.ndarray, armature: np.ndarray | float = 0.0):
    """``(M, dM)`` of `mass_matrix` and `mass_matrix_derivative` from one set of composite inertias."""
    S, Ic = _composite(kin, pi)
    A = _carried(S, Ic)
    return _mass(S, A, armature), _mass_derivative(S, A)


def christoffel(dM: np.ndarray) -> np.ndarray:
    """``c[..., i, j, k] = 1/2 (dM_kj/dq_i + dM_ki/dq_j - dM_ij/dq_k)`` from dM (..., n, n, n)."""
    return 0.5 * (np.einsum("...ikj->...ijk", dM) + np.einsum("...jki->...ijk", dM)
                  - np.einsum("...kij->...ijk", dM))


def _moments(kin: Kinematics, pi: np.ndarray) -> np.ndarray:
    """``w_k = sum_{i >= k} (m_i (p_i - o_k) + h_w,i)`` (..., n, 3): the first moment joint k carries, about
    a point of its axis."""
    m, hw, _ = _world(kin, pi, rotated=False)
    h = m[..., None] * kin.p + hw
    return _suffix_sum(h, -2) - _suffix_sum(m, -1)[..., None] * kin.o


def gravity_torque(kin: Kinematics, pi: np.ndarray, g: np.ndarray) -> np.ndarray:
    """G (..., n): the gradient of ``U = -sum_i g' (m_i p_i + h_w,i)``; joint k turns what it carries about
    its axis, so ``G_k = -g' (z_k x w_k)`` (`_moments`)."""
    u = _cross(kin.z, _moments(kin, pi))
    return -np.einsum("...ka,...ka->...k", u, np.asarray(g, float)[..., None, :])


def gravity_derivative(kin: Kinematics, pi: np.ndarray, g: np.ndarray) -> np.ndarray:
    """``dG[..., k, j] = dG_k / dq_j`` (..., n, n), symmetric. With ``u_k = z_k x w_k``: for j < k the whole
    term turns with joint j, ``z_j x u_k``; for j >= k, z_k and o_k stay and w_k changes by what joint j
    carries, ``z_k x (z_j x w_j) = z_k x u_j``."""
    z = kin.z
    n = z.shape[-2]
    u = _cross(z, _moments(kin, pi))
    early = _cross(z[..., None, :, :], u[..., :, None, :])  # [k, j] = z_j x u_k
    late = _cross(z[..., :, None, :], u[..., None, :, :])  # [k, j] = z_k x u_j
    before = (np.arange(n)[None, :] < np.arange(n)[:, None])[..., None]  # [k, j]: j < k
    g = np.asarray(g, float)[..., None, None, :]  # batched gravity too: (..., 3)
    return -np.einsum("...kja,...kja->...kj", np.where(before, early, late), g)
