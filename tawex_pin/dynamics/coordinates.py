"""Coordinates, inputs and index orders of the closed-loop dynamics (paper Sec. 3.2, Eq. 6-8).

Reduced velocities ``v_r = [δ̇_a (6), θ̇_a (2), δ̇_e (6), θ̇_e (6)]`` with the full Pinocchio
velocity ``v = P v_r`` (:attr:`~tawex_pin.model.TawexModel.P`). The paper orders the subsystem
coordinates ``q_a = [θ_a; δ_a]`` (8) and ``q_e = [θ_e; δ_e]`` (12); every matrix in ``a``/``e``
blocks uses the paper order (:data:`A_ORDER`, :data:`E_ORDER` index ``v_r``). ``δ̇`` is
Pinocchio's LOCAL free-flyer velocity ``[v; ω]`` in the base frame (the paper's ``ρ̇`` is in G:
a rotation apart). Generalised forces on ``δ_a`` are LOCAL wrenches ``[f; τ]`` in A1, so
``J_u,a = W_a = I_8`` (Asm. 2). SI units throughout.
"""

from __future__ import annotations

import numpy as np

from ..checks import finite_vector
from ..exceptions import DynamicsError
from ..model import R_EXO, R_EXO_BASE, R_FOREARM, R_WRIST, TawexModel

__all__ = [
    "A_ORDER",
    "E_ORDER",
    "coupling_null_space",
    "disturbance_jacobian",
    "exo_input_jacobian",
    "forearm_input_jacobian",
    "full_velocity",
    "generalized_forces",
    "reduced_velocity",
]


#: Indices into ``v_r`` of the paper's ``q_a = [θ_a (2); δ_a (6)]``.
A_ORDER = np.r_[np.arange(R_WRIST.start, R_WRIST.stop), np.arange(R_FOREARM.start,
                                                                    R_FOREARM.stop)]


#: Indices into ``v_r`` of the paper's ``q_e = [θ_e (6); δ_e (6)]``.
E_ORDER = np.r_[np.arange(R_EXO.start, R_EXO.stop), np.arange(R_EXO_BASE.start,
                                                                R_EXO_BASE.stop)]


def _vector(name: str, x: object, n: int) -> np.ndarray:
    """``x`` as ``n`` finite floats, or :class:`DynamicsError` naming it."""
    return finite_vector(name, x, n, DynamicsError)


def _state(tm: TawexModel, q: object, v: object | None) -> tuple[np.ndarray, np.ndarray]:
    """Checked ``(q (24), v (22))``; ``v = None`` is zero."""
    qa = _vector("q", q, tm.model.nq)
    va = np.zeros(tm.model.nv) if v is None else _vector("v", v, tm.model.nv)
    return qa, va


def reduced_velocity(tm: TawexModel, v: np.ndarray) -> np.ndarray:
    """Reduced velocity ``v_r`` (20) from the full one (22): least squares of ``v = P v_r``."""
    return np.linalg.lstsq(tm.P, np.asarray(v, float), rcond=None)[0]


def full_velocity(tm: TawexModel, v_r: np.ndarray) -> np.ndarray:
    """Full velocity ``P v_r`` (22) from the reduced one (20)."""
    return tm.P @ np.asarray(v_r, float)


def coupling_null_space(S: np.ndarray) -> np.ndarray:
    """Orthonormal 4x2 basis ``N`` of the null space of ``Sᵀ``: the coupling is ``Nᵀ q_w = 0``.

    Args:
        S: The 4x2 wrist coupling of Eq. 33 (rank 2).
    """
    U, _, _ = np.linalg.svd(np.asarray(S, float))
    return U[:, 2:]


def generalized_forces(tm: TawexModel, u_a: np.ndarray | None = None,
                       u_e: np.ndarray | None = None, w: np.ndarray | None = None
                       ) -> np.ndarray:
    """Reduced generalised force ``τ_r`` (20) of the inputs: ``J_u,aᵀ u_a + W_aᵀ w + J_u,eᵀ u_e``.

    Args:
        tm: Model object.
        u_a: Muscle input, 8 in paper order ``[θ_a (2); δ_a (6)]`` or 2 (wrist only) [N m, N].
        u_e: Actuator torques on exo joints 1, 2 (2) [N m].
        w: Disturbance, 8 or 2 like ``u_a``.
    """
    tau = np.zeros(20)
    for x in (u_a, w):
        if x is None:
            continue
        x = np.asarray(x, float)
        if x.shape == (2,):
            tau[R_WRIST] += x
        elif x.shape == (8,):
            tau[A_ORDER] += x
        else:
            raise DynamicsError(f"u_a / w must have 2 or 8 entries, got shape {x.shape}")
    if u_e is not None:
        u_e = np.asarray(u_e, float)
        if u_e.shape != (2,):
            raise DynamicsError(f"u_e must have 2 entries, got shape {u_e.shape}")
        tau[R_EXO.start:R_EXO.start + 2] += u_e
    return tau


def exo_input_jacobian() -> np.ndarray:
    """``J_u,e = [I_2 0_{2x10}]`` (Eq. 8): ``u_e`` drives exo joints 1 and 2 (``q_e`` order)."""
    J = np.zeros((2, 12))
    J[:, :2] = np.eye(2)
    return J


def forearm_input_jacobian() -> np.ndarray:
    """``J_u,a = I_8`` (Eq. 6a): the muscle input is a generalised force on ``q_a`` (Asm. 2)."""
    return np.eye(8)


def disturbance_jacobian() -> np.ndarray:
    """``W_a = I_8`` (Eq. 6a): the disturbance is a generalised force on ``q_a``."""
    return np.eye(8)
