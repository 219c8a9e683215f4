"""The wrist error system (paper Sec. 3.3, Eq. 17-30).

The output ``y_a = [θ_a; ρ_a; y_ξ]`` (Eq. 17-19), its inertia ``M_y,a`` (Eq. 23), the Schur
complement ``M_ε`` and ``J_ε`` (Eq. 25-27), the input Jacobian ``J_ε,u`` (Eq. 28, equal to the
kinematic ``J_eps_u``) and the disturbance path (Eq. 30). The human muscle input of Eq. 21/29
that makes Eq. 23 hold lives in :mod:`tawex_pin.human`.

Deviation: the translational block of ``J_h,a`` is ``R_a`` rather than the paper's ``I_3``
because ``δ̇_a`` holds the LOCAL linear velocity (``ρ̇ = R_a v``).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ..model import TawexModel
from ..rotations import hat, quat_conjugate, quat_multiply
from .coordinates import _state, disturbance_jacobian, exo_input_jacobian
from .reduction import CoupledDynamics, coupled_dynamics

__all__ = [
    "WristErrorSystem",
    "disturbance_path",
    "output_inertia",
    "output_jacobian",
    "output_jacobian_rate",
    "wrist_error_inertia",
    "wrist_error_system",
    "wrist_input_jacobian",
]


def _orientation_error(quat_a: np.ndarray, quat_r: np.ndarray) -> np.ndarray:
    return quat_multiply(quat_a, quat_conjugate(quat_r))


def output_jacobian(R_a: np.ndarray, quat_a: np.ndarray, quat_r: np.ndarray) -> np.ndarray:
    """``J_h,a`` (8x8) of Eq. 17-19: ``ẏ_a = J_h,a q̇_a`` for ``y_a = [θ_a; ρ_a; y_ξ]``.

    ``y_ξ = [0 I_3](ξ_a × ξ̄_r)`` (Eq. 19) with the error quaternion ``e = ξ_a ξ̄_r``:
    ``J_h,a,ξ = ½ (e_w I + [e_v]×) R_r``. The translational block is ``R_a`` rather than the
    paper's ``I_3`` because ``δ̇_a`` holds the LOCAL linear velocity (``ρ̇ = R_a v``).

    Args:
        R_a: World rotation of A1.
        quat_a: A1 orientation quaternion (x, y, z, w).
        quat_r: Constant reference orientation quaternion (x, y, z, w).
    """
    e = _orientation_error(quat_a, quat_r)
    R_r = pin.Quaternion(np.asarray(quat_r, float)).toRotationMatrix()
    J = np.zeros((8, 8))
    J[:2, :2] = np.eye(2)
    J[2:5, 2:5] = R_a
    J[5:, 5:] = 0.5 * (e[3] * np.eye(3) + hat(e[:3])) @ R_r
    return J


def output_jacobian_rate(R_a: np.ndarray, quat_a: np.ndarray, quat_r: np.ndarray,
                         qd_a: np.ndarray) -> np.ndarray:
    """``J̇_h,a q̇_a`` (8) of Eq. 17 for a constant orientation reference.

    ``ρ̈ = R_a (v̇ + ω × v)`` and ``ė = ½ e (0, R_r ω)``.
    """
    qd_a = np.asarray(qd_a, float)
    v, w = qd_a[2:5], qd_a[5:]
    e = _orientation_error(quat_a, quat_r)
    R_r = pin.Quaternion(np.asarray(quat_r, float)).toRotationMatrix()
    u = R_r @ w
    e_dot = 0.5 * quat_multiply(e, np.r_[u, 0.0])
    out = np.zeros(8)
    out[2:5] = R_a @ np.cross(w, v)
    out[5:] = 0.5 * (e_dot[3] * u + np.cross(e_dot[:3], u))
    return out


def output_inertia(M: np.ndarray, J_h: np.ndarray) -> np.ndarray:
    """``M_y,a = J_h,a⁻ᵀ M J_h,a⁻¹`` (Eq. 23, SPD)."""
    Ji = np.linalg.inv(J_h)
    My = Ji.T @ M @ Ji
    return 0.5 * (My + My.T)


def wrist_error_inertia(M_y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``M_ε = M_s - M_c M_r⁻¹ M_cᵀ`` and ``J_ε = [I_2, -M_c M_r⁻¹]`` (Eq. 25-27).

    Args:
        M_y: ``M_y,a`` (8x8, floating forearm) or the 2x2 wrist inertia (held forearm, where
            the Schur complement is empty: ``M_ε = M_s``, ``J_ε = I_2``).
    """
    n = M_y.shape[0]
    if n == 2:
        return 0.5 * (M_y + M_y.T), np.eye(2)
    Ms, Mc, Mr = M_y[:2, :2], M_y[:2, 2:], M_y[2:, 2:]
    X = np.linalg.solve(Mr, Mc.T).T  # M_c M_r^-1
    M_eps = Ms - X @ Mc.T
    return 0.5 * (M_eps + M_eps.T), np.hstack([np.eye(2), -X])


def wrist_input_jacobian(Gamma: np.ndarray, J_h: np.ndarray | None = None) -> np.ndarray:
    """``J_ε,u`` (2x2) of Eq. 28: ``J_ε,uᵀ = -J_s J_h,a⁻ᵀ J_λ,aᵀ J_λ,e⁻ᵀ J_u,eᵀ``.

    With ``Γᵀ = -J_λ,aᵀ J_λ,e⁻ᵀ`` this is ``J_s J_h,a⁻ᵀ Γᵀ J_u,eᵀ``; since ``J_h,a`` is the
    identity on ``θ_a``, ``J_ε,u`` is the ``∂θ_e,(1,2)/∂θ_a`` block of ``Γ``: the kinematic
    input Jacobian (purely kinematic, as the paper notes).

    Args:
        Gamma: 12x8 velocity map (Eq. 12).
        J_h: ``J_h,a`` (8x8); identity if omitted.
    """
    J_h = np.eye(8) if J_h is None else J_h
    Js = np.zeros((2, 8))
    Js[:, :2] = np.eye(2)
    JeuT = Js @ np.linalg.solve(J_h.T, Gamma.T @ exo_input_jacobian().T)
    return JeuT.T


def disturbance_path(J_eps: np.ndarray, J_h: np.ndarray | None = None) -> np.ndarray:
    """``J_ε J_h,a⁻ᵀ W_aᵀ`` (2x8) of Eq. 30: how ``w`` enters the wrist error dynamics.

    Args:
        J_eps: ``J_ε`` (2x8 floating; 2x2 held, then only ``w[:2]`` enters).
        J_h: ``J_h,a`` (8x8), identity if omitted.
    """
    J_h = np.eye(8) if J_h is None else J_h
    G = np.linalg.solve(J_h.T, disturbance_jacobian().T)
    if J_eps.shape[1] == 2:
        return np.hstack([J_eps @ G[:2, :2], np.zeros((2, 6))])
    return J_eps @ G


@dataclass(frozen=True)
class WristErrorSystem:
    """Matrices of the wrist error dynamics (Eq. 23-30) at one state.

    ``M_ε ε̇_d = -M_ε (K_s ε_p + B_s ε_d) + H_ε + J_ε J_h,a⁻ᵀ W_aᵀ w + J_ε,uᵀ u_e`` (Eq. 30).
    """

    M_y: np.ndarray
    """``M_y,a`` (8x8; 2x2 wrist block with the forearm held) (Eq. 23)."""
    M_eps: np.ndarray
    """2x2 ``M_ε`` (Eq. 27, SPD)."""
    J_eps: np.ndarray
    """``J_ε = [I_2, -M_c M_r⁻¹]`` (Eq. 27; I_2 when held)."""
    J_eps_u: np.ndarray
    """2x2 ``J_ε,u`` (Eq. 28); equals the kinematic ``J_eps_u``."""
    K_s: np.ndarray
    """``J_s K_a J_sᵀ`` (Eq. 30)."""
    B_s: np.ndarray
    """``J_s B_a J_sᵀ`` (Eq. 30)."""
    W_path: np.ndarray
    """2x8 ``J_ε J_h,a⁻ᵀ W_aᵀ`` (Eq. 30)."""


def wrist_error_system(tm: TawexModel, q: np.ndarray, v: np.ndarray | None = None,
                       hold_forearm: bool = False, quat_r: Sequence[float] | None = None,
                       baumgarte: float | None = None,
                       coupled: CoupledDynamics | None = None) -> WristErrorSystem:
    """Assemble Eq. 23-30 at ``(q, v)``.

    Args:
        tm: Model object.
        q: Configuration (24).
        v: Velocity (22), zero if omitted (the matrices do not depend on it).
        hold_forearm: Held forearm: the 2x2 wrist block of the constrained system.
        quat_r: Orientation reference (x, y, z, w) of ``y_ξ``; default the current A1
            orientation (``J_h,a,ξ = ½ R_a``).
        baumgarte: Stabilisation factor α (only enters the drift, not these matrices).
        coupled: :func:`coupled_dynamics` at this ``(q, v)`` with this ``hold_forearm`` and
            ``baumgarte`` (computed if omitted; a caller that has it already saves the
            reduction).
    """
    q, v = _state(tm, q, v)
    cd = coupled if coupled is not None else coupled_dynamics(
        tm, q, v, hold_forearm=hold_forearm, baumgarte=baumgarte)
    K, B = tm.params.dynamics.human_stiffness, tm.params.dynamics.human_damping
    if hold_forearm:
        J_h = np.eye(8)
        M_y = cd.M[:2, :2]
    else:
        base = pin.XYZQUATToSE3(np.asarray(q)[tm.q_forearm])
        quat = np.asarray(q)[tm.q_forearm][3:]
        J_h = output_jacobian(base.rotation, quat,
                              quat if quat_r is None else np.asarray(quat_r, float))
        M_y = output_inertia(cd.M, J_h)
    M_eps, J_eps = wrist_error_inertia(M_y)
    return WristErrorSystem(M_y=M_y, M_eps=M_eps, J_eps=J_eps,
                            J_eps_u=wrist_input_jacobian(cd.Gamma, J_h),
                            K_s=K * np.eye(2), B_s=B * np.eye(2),
                            W_path=disturbance_path(J_eps, J_h))
