"""The configurable wrist model of Eq. 31-33, batched over configurations.

``T_A1,A2(θ_a) = T_S1 T_D1(θ_a) T_S2 T_D2(θ_a) T_S3`` (Eq. 31) with
``T_D1 = R_z((1-c_a) θ_1) R_x(c_a θ_2)`` and ``T_D2 = R_z(c_a θ_1) R_x((1-c_a) θ_2)`` (Eq. 33).
``θ_a = [θ_1, θ_2]`` = [RUD, FE] in rad. The wrist is realised as four revolute joints
(``wrist_rz1, wrist_rx1, wrist_rz2, wrist_rx2``) driven by the constant linear map
:attr:`~tawex_pin.params.WristParams.coupling` ``S`` (``q_wrist = S θ_a``), so every ``c_a`` in
[0, 1], the ends included, is the same topology.

This is the single implementation of the wrist kinematics; the URDF realises the same chain and
the tests check one against the other.
"""

from __future__ import annotations

import numpy as np

from ..description.params import WRIST_JOINT_AXES, WristParams
from ..rotations import cross3, local_columns, rot_x, rot_z

__all__ = [
    "WRIST_JOINT_AXES",
    "wrist_jacobian",
    "wrist_joint_angles",
    "wrist_kinematics",
    "wrist_transform",
]


def wrist_joint_angles(wrist: WristParams, theta_a: np.ndarray) -> np.ndarray:
    """The four wrist joint angles ``S θ_a`` (Eq. 33), shape ``(..., 4)`` [rad]."""
    return np.asarray(theta_a, dtype=float) @ wrist.coupling.T


def _chain(wrist: WristParams, theta_a: np.ndarray):
    q = wrist_joint_angles(wrist, theta_a)
    shape = q.shape[:-1]
    R1 = wrist.R_S1 @ rot_z(q[..., 0])  # frame of joint rz1 after rotation
    p1 = np.broadcast_to(wrist.d_S1, (*shape, 3))
    R2 = R1 @ rot_x(q[..., 1])  # carpal body frame
    p3 = p1 + np.einsum("...ij,j->...i", R2, wrist.d_S2)
    R3s = R2 @ wrist.R_S2
    R3 = R3s @ rot_z(q[..., 2])
    R4 = R3 @ rot_x(q[..., 3])
    p_a2 = p3 + np.einsum("...ij,j->...i", R4, wrist.d_S3)
    R_a2 = R4 @ wrist.R_S3
    # joint axes in A1: rz1 is z of R_S1, rx1 is x of R1, rz2 is z of R3s, rx2 is x of R3
    axes = np.stack([wrist.R_S1[..., :, 2] * np.ones((*shape, 1)), R1[..., :, 0],
                     R3s[..., :, 2], R3[..., :, 0]], axis=-2)
    origins = np.stack([p1, p1, p3, p3], axis=-2)
    return R_a2, p_a2, axes, origins, R2, p1


def wrist_transform(wrist: WristParams, theta_a: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Pose of A2 (hand IMU) in A1 (forearm IMU), Eq. 31.

    Args:
        wrist: Wrist parameters.
        theta_a: ``(..., 2)`` [RUD, FE] [rad].

    Returns:
        ``(R_w, d_w)``: rotations ``(..., 3, 3)`` and translations ``(..., 3)`` [m].
    """
    R, p, *_ = _chain(wrist, theta_a)
    return R, p


def wrist_carpal_transform(wrist: WristParams, theta_a: np.ndarray
                           ) -> tuple[np.ndarray, np.ndarray]:
    """Pose in A1 of the carpal body frame (after the first stage ``T_S1 T_D1``)."""
    *_, R2, p1 = _chain(wrist, theta_a)
    return R2, p1


def wrist_jacobian(wrist: WristParams, theta_a: np.ndarray) -> np.ndarray:
    """Body Jacobian of A2 relative to A1, ``(..., 6, 2)``.

    Rows are the LOCAL twist of A2 ``[v; ω]`` expressed in A2 (Pinocchio's LOCAL convention),
    columns ``∂/∂θ_1, ∂/∂θ_2``. This is ``J_λ,a,s`` of Eq. 11 up to the frame choice.
    """
    return _jacobian_from_chain(wrist, *_chain(wrist, theta_a)[:4])


def _jacobian_from_chain(wrist: WristParams, R_a2, p_a2, axes, origins) -> np.ndarray:
    w = axes  # (..., 4, 3) in A1
    v = cross3(w, p_a2[..., None, :] - origins)
    J4 = local_columns(R_a2, v, w)  # (..., 6, 4): [R_a2ᵀ vᵀ; R_a2ᵀ wᵀ]
    return J4 @ wrist.coupling


def wrist_kinematics(wrist: WristParams, theta_a: np.ndarray
                     ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Hand pose, carpal pose and Jacobian from one pass down the chain (Eq. 31-33).

    The same numbers as :func:`wrist_transform`, :func:`wrist_carpal_transform` and
    :func:`wrist_jacobian` (same operations), for callers that need all three.

    Returns:
        ``(R_w, d_w, R_carpal, p_carpal, J)`` as those three functions return them.
    """
    R_a2, p_a2, axes, origins, R2, p1 = _chain(wrist, theta_a)
    return R_a2, p_a2, R2, p1, _jacobian_from_chain(wrist, R_a2, p_a2, axes, origins)
