"""Batched SO(3) helpers (arrays of shape ``(..., 3, 3)``), Euler angles and quaternions.

For one pose at a time (a control loop, where each numpy call costs more than the arithmetic
it does) :func:`zyx_matrix`, :func:`zyx_rate_matrix` and :func:`zyx_angles` are the scalar
twins of :func:`matrix_from_euler_zyx`, :func:`euler_zyx_rate_matrix` and
:func:`euler_zyx_from_matrix`, on Python floats (tests pin each pair together).

Conventions (``shared/reference/conventions.md``): ``Θ = [θx, θy, θz]`` is the intrinsic z-y-x
sequence, ``R_Θ = R_z(θz) R_y(θy) R_x(θx)`` (Eq. 4-5). Quaternions in this module are
``(x, y, z, w)``, Pinocchio's storage order.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "cross3",
    "euler_zyx_from_matrix",
    "euler_zyx_rate_matrix",
    "exp3",
    "hat",
    "local_columns",
    "log3",
    "matrix_from_euler_zyx",
    "matrix_from_quat",
    "quat_conjugate",
    "quat_from_matrix",
    "quat_multiply",
    "right_jacobian",
    "right_jacobian_inv",
    "rot_x",
    "rot_y",
    "rot_z",
    "rpy_from_matrix",
    "vee",
    "zyx_angles",
    "zyx_matrix",
    "zyx_rate_matrix",
]


_EYE = np.eye(3)
_EYE.setflags(write=False)


def _rot(angle: np.ndarray, axis: int) -> np.ndarray:
    a = np.asarray(angle, dtype=float)
    c, s = np.cos(a), np.sin(a)
    if a.ndim == 0:  # one matrix from its entries (the same numbers, ~3x faster)
        if axis == 0:
            return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])
        if axis == 1:
            return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])
        return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    R = np.zeros((*a.shape, 3, 3))
    i, j = [(1, 2), (2, 0), (0, 1)][axis]
    R[..., axis, axis] = 1.0
    R[..., i, i] = c
    R[..., j, j] = c
    R[..., i, j] = -s
    R[..., j, i] = s
    return R


def rot_x(a: np.ndarray | float) -> np.ndarray:
    """Rotation about x by ``a`` [rad], batched over the shape of ``a``."""
    return _rot(np.asarray(a), 0)


def rot_y(a: np.ndarray | float) -> np.ndarray:
    """Rotation about y by ``a`` [rad], batched over the shape of ``a``."""
    return _rot(np.asarray(a), 1)


def rot_z(a: np.ndarray | float) -> np.ndarray:
    """Rotation about z by ``a`` [rad], batched over the shape of ``a``."""
    return _rot(np.asarray(a), 2)


AXIS_ROT = {"x": rot_x, "y": rot_y, "z": rot_z}
AXIS_VEC = {"x": np.array([1.0, 0, 0]), "y": np.array([0.0, 1, 0]), "z": np.array([0.0, 0, 1])}


def cross3(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``np.cross(a, b)`` of float ``(..., 3)`` vector arrays (broadcast), the same numbers.

    The products and differences of ``np.cross`` (``a1 b2 - a2 b1``, ...: separate
    multiplies and a subtraction, no fused multiply-add, so bitwise the same) without its
    axis moves and checks, which cost more than the arithmetic for the Jacobians' small
    batches: 9 vs 23 us for one ``(6, 3)`` pair, 0.56 vs 3.2 ms for ``(13000, 6, 3)``.
    """
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    np.subtract(a1 * b2, a2 * b1, out=out[..., 0])
    np.subtract(a2 * b0, a0 * b2, out=out[..., 1])
    np.subtract(a0 * b1, a1 * b0, out=out[..., 2])
    return out


def local_columns(R: np.ndarray, *blocks: np.ndarray) -> np.ndarray:
    """``Rᵀ`` applied to the rows of each block, the results as column blocks stacked:
    ``np.concatenate([np.einsum("...ij,...kj->...ik", np.swapaxes(R, -1, -2), b) for b in
    blocks], axis=-2)`` for float ``(..., 3, 3)`` rotations ``R`` and ``(..., m, 3)`` blocks
    (broadcast), the same numbers.

    einsum sums ``j`` in order from a zero start (``((0 + p_0) + p_1) + p_2``, separate
    multiplies and additions, no fused multiply-add); so does this, in place on the output,
    without einsum's iterator over the broadcast axes: 15 vs 25 ms for the ``(78000, 6, 3)``
    pair of the population Jacobians. einsum itself runs for fewer than 16 matrices (its
    one call is cheaper there) and for an ``R`` whose rows are not C-ordered (a transposed
    view: einsum then sums the contiguous ``j`` by another kernel, other roundings).
    """
    m = blocks[0].shape[-2]
    shape = np.broadcast_shapes(R.shape[:-2], *(b.shape[:-2] for b in blocks))
    if math.prod(shape) < 16 or R.strides[-1] != R.itemsize or \
            R.strides[-2] != 3 * R.itemsize or R.dtype != np.float64:
        Rt = np.swapaxes(R, -1, -2)
        return np.concatenate([np.einsum("...ij,...kj->...ik", Rt, b) for b in blocks], axis=-2)
    out = np.empty((*shape, 3 * len(blocks), m))
    r0, r1, r2 = R[..., 0, :, None], R[..., 1, :, None], R[..., 2, :, None]  # R[j, i] over i
    for g, b in enumerate(blocks):
        o = out[..., 3 * g:3 * g + 3, :]
        np.multiply(r0, b[..., None, :, 0], out=o)
        o += 0.0  # einsum's zero start (a -0.0 product gives +0.0)
        t = r1 * b[..., None, :, 1]
        o += t
        np.multiply(r2, b[..., None, :, 2], out=t)
        o += t
    return out


def hat(w: np.ndarray) -> np.ndarray:
    """Skew-symmetric matrix ``[w]x`` of ``(..., 3)`` vectors."""
    w = np.asarray(w, dtype=float)
    W = np.zeros((*w.shape[:-1], 3, 3))
    W[..., 0, 1], W[..., 0, 2] = -w[..., 2], w[..., 1]
    W[..., 1, 0], W[..., 1, 2] = w[..., 2], -w[..., 0]
    W[..., 2, 0], W[..., 2, 1] = -w[..., 1], w[..., 0]
    return W


def vee(W: np.ndarray) -> np.ndarray:
    """Inverse of :func:`hat` (antisymmetric part)."""
    W = np.asarray(W)
    out = np.empty((*W.shape[:-2], 3), dtype=np.result_type(W.dtype, 0.5))
    np.subtract(W[..., 2, 1], W[..., 1, 2], out=out[..., 0])
    np.subtract(W[..., 0, 2], W[..., 2, 0], out=out[..., 1])
    np.subtract(W[..., 1, 0], W[..., 0, 1], out=out[..., 2])
    out *= 0.5  # (0.5 * the differences)
    return out


def log3(R: np.ndarray) -> np.ndarray:
    """Rotation vector of ``(..., 3, 3)`` rotations (angle in [0, pi])."""
    R = np.asarray(R, dtype=float)
    cos = np.clip((np.trace(R, axis1=-2, axis2=-1) - 1.0) * 0.5, -1.0, 1.0)
    th = np.arccos(cos)
    v = vee(R)
    s = np.sin(th)
    small = th < 1e-6
    with np.errstate(divide="ignore", invalid="ignore"):
        k = np.where(small, 1.0 + th**2 / 6.0, th / np.where(small, 1.0, s))
    out = v * k[..., None]
    near_pi = th > np.pi - 1e-6
    if np.any(near_pi):
        # axis from the symmetric part where sin(th) ~ 0
        Rp = R[near_pi]
        B = (Rp + np.swapaxes(Rp, -1, -2)) * 0.5 - np.eye(3) * cos[near_pi][:, None, None]
        idx = np.argmax(np.diagonal(B, axis1=-2, axis2=-1), axis=-1)
        ax = B[np.arange(len(idx)), idx]
        ax = ax / np.linalg.norm(ax, axis=-1, keepdims=True)
        sign = np.sign(np.sum(ax * v[near_pi], axis=-1))
        sign[sign == 0] = 1.0
        out[near_pi] = ax * (th[near_pi] * sign)[:, None]
    return out


def exp3(phi: np.ndarray) -> np.ndarray:
    """Rotation matrices of ``(..., 3)`` rotation vectors (Rodrigues) [rad]."""
    phi = np.asarray(phi, dtype=float)
    th = np.linalg.norm(phi, axis=-1)
    K = hat(phi)
    small = th < 1e-8
    ths = np.where(small, 1.0, th)
    a = np.where(small, 1.0 - th**2 / 6.0, np.sin(ths) / ths)
    b = np.where(small, 0.5 - th**2 / 24.0, (1.0 - np.cos(ths)) / ths**2)
    return np.eye(3) + a[..., None, None] * K + b[..., None, None] * (K @ K)


def right_jacobian(phi: np.ndarray) -> np.ndarray:
    """Right Jacobian of SO(3): ``Exp(φ + δ) ≈ Exp(φ) Exp(J_r(φ) δ)``, batched."""
    phi = np.asarray(phi, dtype=float)
    th = np.linalg.norm(phi, axis=-1)
    K = hat(phi)
    small = th < 1e-6
    ths = np.where(small, 1.0, th)
    a = np.where(small, 0.5 - th**2 / 24.0, (1.0 - np.cos(ths)) / ths**2)
    b = np.where(small, 1.0 / 6.0 - th**2 / 120.0, (ths - np.sin(ths)) / ths**3)
    return np.eye(3) - a[..., None, None] * K + b[..., None, None] * (K @ K)


def quat_multiply(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product of ``(..., 4)`` quaternions stored ``(x, y, z, w)``."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    av, aw, bv, bw = a[..., :3], a[..., 3:], b[..., :3], b[..., 3:]
    return np.concatenate([aw * bv + bw * av + np.cross(av, bv),
                           aw * bw - np.sum(av * bv, axis=-1, keepdims=True)], axis=-1)


def quat_conjugate(q: np.ndarray) -> np.ndarray:
    """Conjugate of ``(..., 4)`` quaternions stored ``(x, y, z, w)``."""
    q = np.asarray(q, dtype=float)
    return np.concatenate([-q[..., :3], q[..., 3:]], axis=-1)


def right_jacobian_inv(phi: np.ndarray) -> np.ndarray:
    """Inverse right Jacobian of SO(3): ``d log3(R0 Exp(δ)) / dδ`` at ``log3(R0) = phi``."""
    phi = np.asarray(phi, dtype=float)
    th = np.linalg.norm(phi, axis=-1)
    P = hat(phi)
    small = th < 1e-5
    ths = np.where(small, 1.0, th)
    coef = np.where(
        small,
        1.0 / 12.0 + th**2 / 720.0,
        1.0 / ths**2 - (1.0 + np.cos(ths)) / (2.0 * ths * np.sin(ths)),
    )
    return _EYE + 0.5 * P + coef[..., None, None] * (P @ P)


def matrix_from_euler_zyx(theta: np.ndarray) -> np.ndarray:
    """``R_Θ = R_z(θz) R_y(θy) R_x(θx)`` for ``Θ = (..., [θx, θy, θz])`` (Eq. 4)."""
    theta = np.asarray(theta, dtype=float)
    return rot_z(theta[..., 2]) @ rot_y(theta[..., 1]) @ rot_x(theta[..., 0])


def euler_zyx_from_matrix(R: np.ndarray) -> np.ndarray:
    """``Θ = [θx, θy, θz]`` of the intrinsic z-y-x sequence (θy in [-pi/2, pi/2])."""
    R = np.asarray(R, dtype=float)
    tx = np.arctan2(R[..., 2, 1], R[..., 2, 2])
    ty = np.arcsin(np.clip(-R[..., 2, 0], -1.0, 1.0))
    tz = np.arctan2(R[..., 1, 0], R[..., 0, 0])
    return np.stack([tx, ty, tz], axis=-1)


def euler_zyx_rate_matrix(theta: np.ndarray) -> np.ndarray:
    """``E(Θ)`` with body angular velocity ``ω = E(Θ) Θ̇`` (ω in the rotated frame).

    For ``R = R_z R_y R_x``: ``ω_body = e_x θ̇x + R_x^T e_y θ̇y + R_x^T R_y^T e_z θ̇z``.
    """
    theta = np.asarray(theta, dtype=float)
    cx, sx = np.cos(theta[..., 0]), np.sin(theta[..., 0])
    cy, sy = np.cos(theta[..., 1]), np.sin(theta[..., 1])
    E = np.zeros((*theta.shape[:-1], 3, 3))
    E[..., 0, 0] = 1.0
    E[..., 0, 2] = -sy
    E[..., 1, 1] = cx
    E[..., 1, 2] = sx * cy
    E[..., 2, 1] = -sx
    E[..., 2, 2] = cx * cy
    return E


def quat_from_matrix(R: np.ndarray) -> np.ndarray:
    """Unit quaternion ``(x, y, z, w)`` with ``w >= 0`` of ``(..., 3, 3)`` rotations."""
    R = np.asarray(R, dtype=float)
    tr = np.trace(R, axis1=-2, axis2=-1)
    q = np.empty((*R.shape[:-2], 4))
    w = np.sqrt(np.maximum(0.0, 1.0 + tr)) * 0.5
    x = np.sqrt(np.maximum(0.0, 1.0 + R[..., 0, 0] - R[..., 1, 1] - R[..., 2, 2])) * 0.5
    y = np.sqrt(np.maximum(0.0, 1.0 - R[..., 0, 0] + R[..., 1, 1] - R[..., 2, 2])) * 0.5
    z = np.sqrt(np.maximum(0.0, 1.0 - R[..., 0, 0] - R[..., 1, 1] + R[..., 2, 2])) * 0.5
    q[..., 0] = np.copysign(x, R[..., 2, 1] - R[..., 1, 2])
    q[..., 1] = np.copysign(y, R[..., 0, 2] - R[..., 2, 0])
    q[..., 2] = np.copysign(z, R[..., 1, 0] - R[..., 0, 1])
    q[..., 3] = w
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def matrix_from_quat(q: np.ndarray) -> np.ndarray:
    """Rotation matrix of unit quaternions ``(x, y, z, w)``."""
    q = np.asarray(q, dtype=float)
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    x, y, z, w = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    R = np.empty((*q.shape[:-1], 3, 3))
    R[..., 0, 0] = 1 - 2 * (y * y + z * z)
    R[..., 0, 1] = 2 * (x * y - z * w)
    R[..., 0, 2] = 2 * (x * z + y * w)
    R[..., 1, 0] = 2 * (x * y + z * w)
    R[..., 1, 1] = 1 - 2 * (x * x + z * z)
    R[..., 1, 2] = 2 * (y * z - x * w)
    R[..., 2, 0] = 2 * (x * z - y * w)
    R[..., 2, 1] = 2 * (y * z + x * w)
    R[..., 2, 2] = 1 - 2 * (x * x + y * y)
    return R


# --------------------------------------------------------------------------------------------
# One pose on Python floats (the scalar twins of the batched functions above)
# --------------------------------------------------------------------------------------------

#: Row-major entries of a 3×3 matrix as floats.
Mat3 = tuple[float, float, float, float, float, float, float, float, float]


def zyx_matrix(cx: float, sx: float, cy: float, sy: float, cz: float, sz: float) -> Mat3:
    """``R_Θ = R_z(θz) R_y(θy) R_x(θx)`` (Eq. 4) from the cosines and sines of ``Θ`` [-].

    The scalar twin of :func:`matrix_from_euler_zyx` (row-major entries).
    """
    return (cz * cy, cz * sy * sx - sz * cx, cz * sy * cx + sz * sx,
            sz * cy, sz * sy * sx + cz * cx, sz * sy * cx - cz * sx,
            -sy, cy * sx, cy * cx)


def zyx_rate_matrix(cx: float, sx: float, cy: float, sy: float) -> Mat3:
    """``E(Θ)`` (body rates ``ω = E(Θ) Θ̇``) from the cosines and sines of θx, θy [-].

    The scalar twin of :func:`euler_zyx_rate_matrix` (row-major entries).
    """
    return (1.0, 0.0, -sy, 0.0, cx, sx * cy, 0.0, -sx, cx * cy)


def zyx_angles(r00: float, r10: float, r20: float, r21: float, r22: float
               ) -> tuple[float, float, float]:
    """``[θx, θy, θz]`` [rad] from the five entries of ``R`` the z-y-x angles use.

    The scalar twin of :func:`euler_zyx_from_matrix` (θy in [-π/2, π/2]).
    """
    return (math.atan2(r21, r22), math.asin(min(max(-r20, -1.0), 1.0)), math.atan2(r10, r00))


def rpy_from_matrix(R: np.ndarray) -> tuple[float, float, float]:
    """URDF roll-pitch-yaw ``(r, p, y)`` [rad] of one rotation ``R = R_z(y) R_y(p) R_x(r)``.

    The angles of :func:`euler_zyx_from_matrix` (``[θx, θy, θz]``), except at gimbal lock
    (``|cos p| < 1e-12``), where the roll is set to 0 and the yaw carries the whole rotation
    about z, so that the triple still reproduces ``R``.
    """
    R = np.asarray(R, dtype=float)
    p = math.atan2(-R[2, 0], math.hypot(R[0, 0], R[1, 0]))
    if abs(math.cos(p)) < 1e-12:
        return 0.0, p, math.atan2(-R[0, 1], R[1, 1])
    return math.atan2(R[2, 1], R[2, 2]), p, math.atan2(R[1, 0], R[0, 0])
