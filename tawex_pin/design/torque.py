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

from dataclasses import dataclass

import numpy as np

from ..description.params import EXO_JOINT_AXES, Params
from ..kinematics.exo import _exo_jacobian_from_frames, exo_joint_frames
from ..kinematics.wrist import wrist_joint_angles, wrist_kinematics
from ..rotations import AXIS_VEC, cross3, rot_z

__all__ = [
    "ORIENTATIONS",
    "HoldingStatics",
    "PoseKinematics",
    "gravity_vector",
    "holding_statics",
    "holding_torque",
    "pose_kinematics",
    "torques_for",
]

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


@dataclass(frozen=True)
class PoseKinematics:
    """Wrist and exoskeleton kinematics of ``N`` closed poses, computed once for the clearance
    and the holding torques (the same operations as the individual kinematics functions)."""

    hand: tuple[np.ndarray, np.ndarray]
    """Pose of A2 in A1: ``R (N, 3, 3)``, ``p (N, 3)`` [m] (Eq. 31)."""
    carpal: tuple[np.ndarray, np.ndarray]
    """Pose of the carpal body in A1 [m]."""
    J_w: np.ndarray
    """``(N, 6, 2)`` wrist body Jacobian (:func:`~tawex_pin.kinematics.wrist_jacobian`)."""
    exo_frames: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]
    """:func:`~tawex_pin.kinematics.exo.exo_joint_frames` of the closed angles."""


def pose_kinematics(params: Params, theta_a: np.ndarray, theta_e: np.ndarray
                    ) -> PoseKinematics:
    """:class:`PoseKinematics` of closed poses ``theta_a (N, 2)``, ``theta_e (N, 6)`` [rad]."""
    R_h, p_h, R_c, p_c, J_w = wrist_kinematics(params.wrist, np.asarray(theta_a, float))
    return PoseKinematics((R_h, p_h), (R_c, p_c), J_w,
                          exo_joint_frames(params.exo, np.asarray(theta_e, float)))


@dataclass(frozen=True)
class HoldingStatics:
    """The gravity-independent part of :func:`holding_torque` at ``N`` closed poses: ``u_e``
    is linear in ``g``, so several orientations share it (:func:`torques_for`)."""

    hand_mass: float
    """Hand mass [kg]."""
    dp_hand: np.ndarray
    """``(N, 3, 2)`` ``∂p_com/∂θ_a`` of the hand in A1 [m]."""
    carpal_mass: float
    """Carpal body mass [kg]."""
    dp_carpal: np.ndarray
    """``(N, 3, 2)`` ``∂p_com/∂θ_a`` of the carpal body in A1 [m]."""
    exo_terms: tuple[tuple[int, float, np.ndarray], ...]
    """Per (moving body k, joint j <= k): ``(j, m_k, a_j × (p_k - o_j) (N, 3))`` [kg, m]."""
    dtheta: np.ndarray
    """``(N, 6, 2)`` ``∂θ_e/∂θ_a = J_e^{-1} J_w``."""

    @property
    def J_eps(self) -> np.ndarray:
        """``(N, 2, 2)`` ``J_eps_u`` (rows 1, 2 of :attr:`dtheta`, Eq. 28)."""
        return self.dtheta[:, :2, :]


def holding_statics(params: Params, theta_a: np.ndarray, theta_e: np.ndarray,
                    kin: PoseKinematics | None = None) -> HoldingStatics:
    """The gravity-independent part of the holding torque (see :func:`holding_torque`).

    Args:
        params: Parameters with inertial data.
        theta_a: ``(N, 2)`` wrist configurations [rad].
        theta_e: ``(N, 6)`` closed exoskeleton angles [rad].
        kin: :func:`pose_kinematics` of these poses, if already computed.

    Raises:
        ValueError: ``params`` without inertial data.
    """
    if params.inertia is None:
        raise ValueError("holding torques need params.inertia")
    theta_a = np.asarray(theta_a, float)
    theta_e = np.asarray(theta_e, float)
    kin = kin if kin is not None else pose_kinematics(params, theta_a, theta_e)
    w = params.wrist
    # wrist side: hand (frame A2) and carpal body
    R_h, p_h = kin.hand
    J_w = kin.J_w  # (N, 6, 2) LOCAL at A2
    c_h = np.asarray(params.inertia["hand"].com_body)
    dp_h = R_h @ (J_w[..., :3, :] - _skew(np.broadcast_to(c_h, p_h.shape)) @ J_w[..., 3:, :])
    R_c, _ = kin.carpal
    rc = R_c @ np.asarray(params.inertia["carpal"].com_body)  # COM offset from the stage-1 centre
    q = wrist_joint_angles(w, theta_a)
    a0 = np.broadcast_to(w.R_S1[:, 2], rc.shape)
    a1 = (w.R_S1 @ rot_z(q[..., 0]))[..., :, 0]
    dp_c = np.stack([cross3(a0, rc), cross3(a1, rc)], axis=-1) @ w.coupling[:2]
    # exoskeleton side: generalised gravity on theta_e, through d theta_e / d theta_a
    R_L, p_L, _, _ = kin.exo_frames
    axes = np.stack([R_L[:, i] @ AXIS_VEC[EXO_JOINT_AXES[i]] for i in range(6)], axis=1)
    terms = []
    for k, name in enumerate(_EXO_CHAIN):
        b = params.inertia[name]
        pk = p_L[:, k] + R_L[:, k] @ np.asarray(b.com_body)
        for j in range(k + 1):
            terms.append((j, b.mass, cross3(axes[:, j], pk - p_L[:, j])))
    J_e = _exo_jacobian_from_frames(*kin.exo_frames)
    dth = np.linalg.solve(J_e, J_w)  # (N, 6, 2)
    return HoldingStatics(params.inertia["hand"].mass, dp_h, params.inertia["carpal"].mass,
                          dp_c, tuple(terms), dth)


def torques_for(st: HoldingStatics, g: np.ndarray) -> np.ndarray:
    """``(N, 2)`` actuator torques [N m] holding the poses of ``st`` against gravity ``g``
    [m/s^2]: ``J_eps_u^T u_e = G_a`` (Eq. 28 read statically)."""
    g = np.asarray(g, float)
    G_a = -st.hand_mass * np.einsum("nij,i->nj", st.dp_hand, g)
    G_a = G_a - st.carpal_mass * np.einsum("nij,i->nj", st.dp_carpal, g)
    G_e = np.zeros(st.dtheta.shape[:2])
    for j, mass, cr in st.exo_terms:
        G_e[:, j] -= mass * np.einsum("ni,i->n", cr, g)
    G_a = G_a + np.einsum("nij,ni->nj", st.dtheta, G_e)
    return np.linalg.solve(np.swapaxes(st.J_eps, -1, -2), G_a[..., None])[..., 0]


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
    return torques_for(holding_statics(params, theta_a, theta_e), g)
