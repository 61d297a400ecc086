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

Derivatives are exact, from one rule: whatever is rigidly attached downstream of joint k turns about its
axis, so a vector u changes by ``z_k x u`` and a point p by ``z_k x (p - o_k)`` per unit of q_k.
Shapes: q (..., n); pi (..., n, 10); armature (..., n); leading dimensions broadcast.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property, partial

import numpy as np

__all__ = ["Chain", "DHTable", "Kinematics", "kinematics", "origin_inertia", "mass_matrix",
           "mass_matrix_derivative", "gravity_torque", "gravity_derivative", "christoffel"]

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
    c, s = np.cos(t), np.sin(t)
    z, one = np.zeros_like(t), np.ones_like(t)
    return np.stack([np.stack([c, -s, z], -1), np.stack([s, c, z], -1), np.stack([z, z, one], -1)], -2)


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
        p = p + np.einsum("...ab,b->...a", R, ch.X_p[i])
        R = R @ ch.X_R[i]
        zs.append(R[..., :, 2])
        os_.append(p)
        R = R @ _rot_z(q[..., i])
        Rs.append(R @ ch.B_R[i])
        ps.append(p + np.einsum("...ab,b->...a", R, ch.B_p[i]))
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


def _unpack(pi: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """m (..., n), h (..., n, 3), I (..., n, 3, 3) from pi (..., n, 10)."""
    pi = np.asarray(pi, float)
    xx, xy, xz, yy, yz, zz = (pi[..., 4 + k] for k in range(6))
    rows = (np.stack([xx, xy, xz], -1), np.stack([xy, yy, yz], -1), np.stack([xz, yz, zz], -1))
    inertia = np.stack(rows, -2)
    return pi[..., 0], pi[..., 1:4], inertia


def _world(kin: Kinematics, pi: np.ndarray):
    """m (..., n), h_w (..., n, 3), I_w (..., n, 3, 3): each body's parameters in the base frame."""
    m, h, inertia = _unpack(pi)
    R = kin.R
    hw = np.einsum("...ab,...b->...a", R, h)
    Iw = R @ inertia @ np.swapaxes(R, -1, -2)
    return m, hw, Iw


def _cross(u: np.ndarray, w: np.ndarray) -> np.ndarray:
    """``u x w`` over the last axis, leading dimensions broadcast (componentwise: np.cross copies its
    operands into a moved layout, several times slower on the batches here)."""
    u0, u1, u2 = u[..., 0], u[..., 1], u[..., 2]
    w0, w1, w2 = w[..., 0], w[..., 1], w[..., 2]
    return np.stack([u1 * w2 - u2 * w1, u2 * w0 - u0 * w2, u0 * w1 - u1 * w0], -1)


def _skew(u: np.ndarray) -> np.ndarray:
    x, y, z = u[..., 0], u[..., 1], u[..., 2]
    o = np.zeros_like(x)
    return np.stack([np.stack([o, -z, y], -1), np.stack([z, o, -x], -1), np.stack([-y, x, o], -1)], -2)


def _moves(n: int) -> np.ndarray:
    """``moves[i, j] = 1`` when joint j moves body i (j <= i)."""
    return np.tril(np.ones((n, n)))


def _jacobians(kin: Kinematics) -> tuple[np.ndarray, np.ndarray]:
    """Jo (..., i, 3, j) the velocity of body i's origin per unit qd_j, Jw (..., i, 3, j) its angular
    velocity: ``z_j x (p_i - o_j)`` and ``z_j`` where joint j moves body i, else 0."""
    n = kin.z.shape[-2]
    mv = _moves(n)
    lever = kin.p[..., :, None, :] - kin.o[..., None, :, :]  # (..., i, j, 3)
    zj = kin.z[..., None, :, :]
    Jo = _cross(zj, lever) * mv[:, :, None]
    Jw = np.broadcast_to(zj, Jo.shape) * mv[:, :, None]
    return np.swapaxes(Jo, -1, -2), np.swapaxes(Jw, -1, -2)


def mass_matrix(kin: Kinematics, pi: np.ndarray, armature: np.ndarray | float = 0.0) -> np.ndarray:
    """M (..., n, n) = sum_i m Jo'Jo + Jw'[h]x Jo + Jo'[h]x' Jw + Jw' I Jw, plus diag(armature)."""
    m, hw, Iw = _world(kin, pi)
    Jo, Jw = _jacobians(kin)
    A = np.swapaxes(Jw, -1, -2) @ _skew(hw) @ Jo  # (..., i, n, n)
    Mi = (m[..., None, None] * (np.swapaxes(Jo, -1, -2) @ Jo) + A + np.swapaxes(A, -1, -2)
          + np.swapaxes(Jw, -1, -2) @ Iw @ Jw)
    n = Mi.shape[-1]
    return Mi.sum(-3) + np.asarray(armature, float)[..., None] * np.eye(n)


def _jacobian_derivatives(kin: Kinematics) -> tuple[np.ndarray, np.ndarray]:
    """dJo, dJw (..., k, i, 3, j): the derivatives of the columns of `_jacobians` by q_k. Column j of body
    i (j <= i): for k < j the whole column turns with joint k (``z_k x column``); for j <= k <= i only p_i
    moves, ``z_j x (z_k x (p_i - o_k))`` and z_j is fixed; for k > i nothing moves."""
    n = kin.z.shape[-2]
    z, o, p = kin.z, kin.o, kin.p
    Jo, Jw = _jacobians(kin)  # (..., i, 3, j)
    cols_o = np.swapaxes(Jo, -1, -2)  # (..., i, j, 3)
    cols_w = np.swapaxes(Jw, -1, -2)
    zk = z[..., :, None, None, :]  # (..., k, 1, 1, 3)
    before = (np.arange(n)[:, None, None] < np.arange(n)[None, None, :]).astype(float)  # (k, 1, j): k < j
    mv = _moves(n)  # (i, j)
    k, i, j = np.arange(n)[:, None, None], np.arange(n)[None, :, None], np.arange(n)[None, None, :]
    inside = ((j <= k) & (k <= i)).astype(float)  # (k, i, j)
    turn_o = _cross(zk, cols_o[..., None, :, :, :])
    turn_w = _cross(zk, cols_w[..., None, :, :, :])
    lever_k = p[..., None, :, :] - o[..., :, None, :]  # (..., k, i, 3): p_i - o_k
    moved = _cross(z[..., :, None, :], lever_k)  # (..., k, i, 3): z_k x (p_i - o_k)
    slide = _cross(z[..., None, None, :, :], moved[..., :, :, None, :])  # (..., k, i, j, 3): z_j x that
    dJo = turn_o * (before * mv[None])[..., None] + slide * inside[..., None]  # mv: j <= i
    dJw = turn_w * (before * mv[None])[..., None]
    return np.swapaxes(dJo, -1, -2), np.swapaxes(dJw, -1, -2)


def mass_matrix_derivative(kin: Kinematics, pi: np.ndarray) -> np.ndarray:
    """``dM[..., k, a, b] = dM_ab / dq_k`` (..., n, n, n), by the product rule on `mass_matrix`'s terms
    (h_w and I_w of body i turn with every joint k <= i; the rotor inertias are constant), each term
    contracted over the bodies at once."""
    m, hw, Iw = _world(kin, pi)
    n = hw.shape[-2]
    Jo, Jw = _jacobians(kin)  # (..., i, 3, j)
    dJo, dJw = _jacobian_derivatives(kin)  # (..., k, i, 3, j)
    mv = _moves(n).T  # (k, i): k <= i
    dh = _cross(kin.z[..., :, None, :], hw[..., None, :, :]) * mv[..., None]  # (..., k, i, 3)
    Sk = _skew(kin.z)[..., :, None, :, :]  # (..., k, 1, 3, 3)
    dI = (Sk @ Iw[..., None, :, :, :] - Iw[..., None, :, :, :] @ Sk) * mv[..., None, None]
    H = _skew(hw)  # (..., i, 3, 3)
    HJo = H @ Jo  # (..., i, 3, j)
    JwH = np.swapaxes(Jw, -1, -2) @ H  # (..., i, j, 3)
    IJw = Iw @ Jw
    mJo = m[..., :, None, None] * Jo
    e = partial(np.einsum, optimize=True)
    half = (e("...kixa,...ixb->...kab", dJo, mJo)
            + e("...kixa,...ixb->...kab", dJw, HJo)
            + e("...iax,...kixb->...kab", JwH, dJo)
            + e("...kixa,...ixb->...kab", dJw, IJw))
    dHJo = e("...kixy,...iyb->...kixb", _skew(dh), Jo)
    middle = e("...ixa,...kixb->...kab", Jw, dHJo)
    rot = e("...ixa,...kixy,...iyb->...kab", Jw, dI, Jw)
    return half + np.swapaxes(half, -1, -2) + middle + np.swapaxes(middle, -1, -2) + rot


def christoffel(dM: np.ndarray) -> np.ndarray:
    """``c[..., i, j, k] = 1/2 (dM_kj/dq_i + dM_ki/dq_j - dM_ij/dq_k)`` from dM (..., n, n, n)."""
    return 0.5 * (np.einsum("...ikj->...ijk", dM) + np.einsum("...jki->...ijk", dM)
                  - np.einsum("...kij->...ijk", dM))


def gravity_torque(kin: Kinematics, pi: np.ndarray, g: np.ndarray) -> np.ndarray:
    """G (..., n): the gradient of ``U = -sum_i g' (m_i p_i + h_w,i)``, ``G_k = -sum_{i >= k} g' (z_k x
    (m_i (p_i - o_k) + h_w,i))``."""
    m, hw, _ = _world(kin, pi)
    n = hw.shape[-2]
    w = m[..., None, :, None] * (kin.p[..., None, :, :] - kin.o[..., :, None, :]) + hw[..., None, :, :]
    t = _cross(kin.z[..., :, None, :], w)  # (..., k, i, 3)
    t = t * _moves(n).T[..., None]
    return -np.einsum("...kia,a->...k", t, np.asarray(g, float))


def gravity_derivative(kin: Kinematics, pi: np.ndarray, g: np.ndarray) -> np.ndarray:
    """``dG[..., k, j] = dG_k / dq_j`` (..., n, n), symmetric. With ``u_ki = z_k x w_ki`` and ``w_ki = m_i
    (p_i - o_k) + h_w,i`` (`gravity_torque`'s terms): for j < k the term turns with joint j, ``z_j x u_ki``;
    for k <= j <= i only p_i and h_w,i move, ``z_k x u_ji``; for j > i nothing moves."""
    m, hw, _ = _world(kin, pi)
    n = hw.shape[-2]
    z, o, p = kin.z, kin.o, kin.p
    w = m[..., None, :, None] * (p[..., None, :, :] - o[..., :, None, :]) + hw[..., None, :, :]  # (k, i, 3)
    u = _cross(z[..., :, None, :], w)  # (..., k, i, 3)
    early = _cross(z[..., None, :, None, :], u[..., :, None, :, :])  # [k, j, i] = z_j x u_ki
    late = _cross(z[..., :, None, None, :], u[..., None, :, :, :])  # [k, j, i] = z_k x u_ji
    k, j, i = np.arange(n)[:, None, None], np.arange(n)[None, :, None], np.arange(n)[None, None, :]
    em = ((j < k) & (k <= i)).astype(float)
    lm = ((k <= j) & (j <= i)).astype(float)
    return -np.einsum("...kjia,a->...kj", early * em[..., None] + late * lm[..., None], np.asarray(g, float))
