"""Actuator torques that hold the hand against gravity (statics through ``J_eps_u``, Eq. 28).

With the forearm held and the wrist muscles relaxed, the closed chain has the two wrist
coordinates ``θ_a`` as its only freedom. Virtual work: the actuator torques ``u_e`` on joints
1, 2 do ``u_e^T δθ_e,(1,2) = u_e^T J_eps_u δθ_a``; gravity does ``-G_a^T δθ_a`` with
``G_a = ∂V/∂θ_a`` the generalised gravity of the hand, the carpal body and the six moving
exoskeleton bodies along the closure. Equilibrium: ``J_eps_u^T u_e = G_a`` (Eq. 28 read
statically), with

``G_a = -Σ_{hand, carpal} m (∂p_com/∂θ_a)^T g - (J_e^{-1} J_w)^T Σ_exo m (∂p_com/∂θ_e)^T g``.

Everything is batched numpy in the forearm frame A1 (= E1, = the world when the forearm is held
at the identity). Gravity orientations (:data:`ORIENTATIONS`): forearm horizontal, palm down
(dorsal ``z`` of A1 up) and palm facing sideways with the thumb up (the thumb is on the ``-x``
side of this right hand, so gravity is along ``+x``). The tests check the torques against
Pinocchio's ``rnea`` gravity torques mapped through the same ``J_eps_u``.
"""

from __future__ import annotations

import numpy as np

from ..description.params import EXO_JOINT_AXES, Params
from ..kinematics.exo import exo_jacobian, exo_joint_frames
from ..kinematics.wrist import (
    wrist_carpal_transform,
    wrist_jacobian,
    wrist_joint_angles,
    wrist_transform,
)
from ..rotations import AXIS_VEC, rot_z

__all__ = ["ORIENTATIONS", "gravity_vector", "holding_torque"]

#: Direction of gravity in A1 per forearm orientation (unit vectors).
ORIENTATIONS: dict[str, tuple[float, float, float]] = {
    "palm_down": (0.0, 0.0, -1.0),
    "palm_sideways": (1.0, 0.0, 0.0),
}

_EXO_CHAIN = ("pan", "link1", "link2", "link3", "link4", "link_joint")


def gravity_vector(params: Params, orientation: str) -> np.ndarray:
    """Gravity [m/s^2] in A1 for a named forearm orientation (:data:`ORIENTATIONS`).

    Raises:
        KeyError: an unknown orientation (callers validate names first).
    """
    return params.dynamics.gravity * np.asarray(ORIENTATIONS[orientation], float)


def _skew(v: np.ndarray) -> np.ndarray:
    z = np.zeros(v.shape[:-1])
    return np.stack([np.stack([z, -v[..., 2], v[..., 1]], -1),
                     np.stack([v[..., 2], z, -v[..., 0]], -1),
                     np.stack([-v[..., 1], v[..., 0], z], -1)], -2)


def holding_torque(params: Params, theta_a: np.ndarray, theta_e: np.ndarray, g: np.ndarray
                   ) -> np.ndarray:
    """Actuator torques ``u_e`` [N m] holding closed poses against gravity ``g``.

    Args:
        params: Parameters with inertial data.
        theta_a: ``(N, 2)`` wrist configurations [rad].
        theta_e: ``(N, 6)`` closed exoskeleton angles [rad].
        g: Gravity in A1 [m/s^2] (e.g. :func:`gravity_vector`).

    Returns:
        ``(N, 2)`` torques of actuators 1 and 2.

    Raises:
        ValueError: ``params`` without inertial data.
    """
    if params.inertia is None:
        raise ValueError("holding torques need params.inertia")
    theta_a = np.asarray(theta_a, float)
    theta_e = np.asarray(theta_e, float)
    g = np.asarray(g, float)
    w = params.wrist
    # wrist side: hand (frame A2) and carpal body
    R_h, p_h = wrist_transform(w, theta_a)
    J_w = wrist_jacobian(w, theta_a)  # (N, 6, 2) LOCAL at A2
    c_h = np.asarray(params.inertia["hand"].com_body)
    dp_h = R_h @ (J_w[..., :3, :] - _skew(np.broadcast_to(c_h, p_h.shape)) @ J_w[..., 3:, :])
    G_a = -params.inertia["hand"].mass * np.einsum("nij,i->nj", dp_h, g)
    R_c, _ = wrist_carpal_transform(w, theta_a)
    rc = R_c @ np.asarray(params.inertia["carpal"].com_body)  # COM offset from the stage-1 centre
    q = wrist_joint_angles(w, theta_a)
    a0 = np.broadcast_to(w.R_S1[:, 2], rc.shape)
    a1 = (w.R_S1 @ rot_z(q[..., 0]))[..., :, 0]
    dp_c = np.stack([np.cross(a0, rc), np.cross(a1, rc)], axis=-1) @ w.coupling[:2]
    G_a = G_a - params.inertia["carpal"].mass * np.einsum("nij,i->nj", dp_c, g)
    # exoskeleton side: generalised gravity on theta_e, through d theta_e / d theta_a
    exo = params.exo
    R_L, p_L, _, _ = exo_joint_frames(exo, theta_e)
    axes = np.stack([R_L[:, i] @ AXIS_VEC[EXO_JOINT_AXES[i]] for i in range(6)], axis=1)
    G_e = np.zeros(theta_e.shape)
    for k, name in enumerate(_EXO_CHAIN):
        b = params.inertia[name]
        pk = p_L[:, k] + R_L[:, k] @ np.asarray(b.com_body)
        for j in range(k + 1):
            G_e[:, j] -= b.mass * np.einsum("ni,i->n", np.cross(axes[:, j], pk - p_L[:, j]), g)
    J_e = exo_jacobian(exo, theta_e)
    dth = np.linalg.solve(J_e, J_w)  # (N, 6, 2)
    G_a = G_a + np.einsum("nij,ni->nj", dth, G_e)
    J_eps = dth[:, :2, :]
    return np.linalg.solve(np.swapaxes(J_eps, -1, -2), G_a[..., None])[..., 0]
