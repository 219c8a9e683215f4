"""The estimated input Jacobian from a fitted wrist model (paper Eq. 11, 37-38) and its truth.

The controllers measure ``Θ`` (hand IMU relative to forearm IMU) and use ``θ_a = [θz, θx]``
(RUD, FE measures, Eq. 37) as wrist coordinates. From a :class:`FittedWristModel`:

1. ``J_Θ,a = ∂Θ/∂θ_a = [[0, 1], [J_F,Θ], [1, 0]]`` (Eq. 37), where ``θ̇_y = J_F,Θ θ̇_a`` follows
   from the implicit constraint ``F_Θ(Θ) = 0``:
   ``J_F,Θ = -(∂F_Θ/∂θy)^{-1} [∂F_Θ/∂θz, ∂F_Θ/∂θx]`` (Eq. 38).
2. The estimated LOCAL twist Jacobian of A2 (the estimate of ``J_λ,a,s``, Eq. 11, in
   Pinocchio's LOCAL convention, rows ``[v; ω]`` in A2 coordinates):
   ``Ĵ_w = [R_Θ^T J_F,d ; E(Θ)] J_Θ,a`` (6×2), with ``J_F,d = ∂F_d/∂Θ`` (Eq. 38: ``ḋ_w = J_F,d
   Θ̇`` in A1, rotated into A2 by ``R_Θ^T``) and ``E(Θ)`` the Euler rate matrix
   (``ω = E(Θ) Θ̇``).
3. ``Ĵ_eps_u = input_jacobian(exo, θ_e, Ĵ_w)`` (:func:`tawex_pin.kinematics.input_jacobian`,
   the first two rows of ``J_e(θ_e)^{-1} Ĵ_w``) at the measured exoskeleton configuration.

The functions are batched; :class:`SinglePoseWristJacobian` is the one-pose-per-call path of
``Ĵ_w`` for the controllers (:class:`tawex_pin.control.IdentifiedJacobian`), with the same numbers.

The truth in the same coordinates. The wrist model is parameterised by ``θ_a*`` (Eq. 31-33);
the estimate by ``θ_a = [θz, θx]``. They differ (unless ``R_S = I`` and ``c_a = 0``), so the true
Jacobian must be chained into Euler coordinates before comparing:

``J_eps_u,true,euler = J_eps_u(θ_a*) · C(θ_a*)^{-1}``, ``C = ∂[θz, θx]/∂θ_a*``

with ``∂Θ/∂θ_a* = E(Θ)^{-1} J_ω(θ_a*)`` (``J_ω`` the angular rows of
:func:`tawex_pin.wrist.wrist_jacobian`) and ``C`` its rows z and x. The same chain gives the true
``J_w`` in Euler coordinates, ``J_w(θ_a*) C^{-1}``, which :func:`estimated_wrist_jacobian`
estimates.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..description.params import ExoParams, Params, WristParams
from ..exceptions import ClosureError, IdentificationError
from ..kinematics.wrist import wrist_kinematics, wrist_transform
from ..rotations import (
    euler_zyx_from_matrix,
    euler_zyx_rate_matrix,
    log3,
    matrix_from_euler_zyx,
    zyx_matrix,
    zyx_rate_matrix,
)
from .fit import FittedWristModel
from .models import _tmatmul3

__all__ = [
    "InputJacobianComparison",
    "SinglePoseWristJacobian",
    "compare_input_jacobian",
    "estimated_input_jacobian",
    "estimated_wrist_jacobian",
    "euler_chart_jacobian",
    "euler_coordinate_jacobian",
    "theta_a_star_from_euler",
    "true_input_jacobian_euler",
    "true_wrist_jacobian_euler",
]


def _kinematics() -> Any:
    try:
        from ..kinematics import closure as kinematics
    except ImportError as exc:  # pragma: no cover - the module is part of the package
        raise IdentificationError(f"tawex_pin.kinematics is not available: {exc}") from exc
    return kinematics


_cos, _sin, _isfinite = math.cos, math.sin, math.isfinite

_DEGENERATE = ("the fitted constraint F_Θ does not determine θy at some poses "
               "(∂F_Θ/∂θy = 0); the model cannot be used there")


def euler_coordinate_jacobian(model: FittedWristModel, theta: np.ndarray) -> np.ndarray:
    """``J_Θ,a = ∂Θ/∂θ_a`` of Eq. 37 for ``θ_a = [θz, θx]``, shape ``(..., 3, 2)`` [-].

    Raises:
        IdentificationError: where the fitted constraint does not determine θy
            (``∂F_Θ/∂θy = 0``).
    """
    J_F = model.J_F_theta(theta)
    if not np.all(np.isfinite(J_F)):
        raise IdentificationError(_DEGENERATE)
    shape = J_F.shape[:-1]
    J = np.zeros((*shape, 3, 2))
    J[..., 0, 1] = 1.0
    J[..., 1, :] = J_F
    J[..., 2, 0] = 1.0
    return J


def estimated_wrist_jacobian(model: FittedWristModel, theta: np.ndarray) -> np.ndarray:
    """``Ĵ_w = [R_Θ^T J_F,d ; E(Θ)] J_Θ,a`` (Eq. 37-38), shape ``(..., 6, 2)``.

    The estimated LOCAL twist Jacobian of A2 (rows ``[v; ω]`` in A2 coordinates, columns
    ``∂/∂θz, ∂/∂θx``) [m/rad; rad/rad], i.e. the estimate of ``J_λ,a,s`` of Eq. 11 in the
    frame convention of :func:`tawex_pin.wrist.wrist_jacobian`. For one pose per call (a
    control loop) :class:`SinglePoseWristJacobian` gives the same numbers ~20 times faster.

    Args:
        model: Fitted wrist model.
        theta: ``(..., 3)`` measured Euler angles [rad].
    """
    th = np.asarray(theta, dtype=float)
    R = matrix_from_euler_zyx(th)
    top = np.swapaxes(R, -1, -2) @ model.J_F_d(th)
    J_lam = np.concatenate([top, euler_zyx_rate_matrix(th)], axis=-2)  # (..., 6, 3)
    return J_lam @ euler_coordinate_jacobian(model, th)


class SinglePoseWristJacobian:
    """``Ĵ_w`` of one fitted model at one pose per call (Eq. 37-38): the real-time path.

    The numbers of :func:`estimated_wrist_jacobian` (a test pins both to 1e-12) without its
    per-call numpy overhead: the per-model constants (``R_p^T``, ``-[p_d,2]×``, the weighted
    coefficients) are computed once here, and the pose is evaluated on Python floats through
    :meth:`~tawex_pin.identification.models.ConstraintModel.single_pose` and
    :meth:`~tawex_pin.identification.models.TranslationModel.single_pose`, which share their
    kernels with the batched code. About 8 µs per call instead of ~150 µs.
    """

    __slots__ = ("_ball", "_constraint", "_model", "_rate_jacobian", "_translation")

    def __init__(self, model: FittedWristModel) -> None:
        """Args: model: Fitted wrist model (its parameters are read once, here)."""
        self._model = model
        self._translation = model.translation.single_pose(model.p_d)
        self._constraint = model.constraint.single_pose(model.p_theta)
        self._rate_jacobian = self._constraint.rate_kernel()
        # F_d = F_d,1 only (Eq. 40, the paper's c_d = 0): p_d,2 for the short form of rows()
        self._ball: tuple[float, float, float] | None = None
        if model.translation.n_params == 6:
            p2 = np.asarray(model.p_d, dtype=float)[3:6].tolist()
            self._ball = (p2[0], p2[1], p2[2])

    @property
    def model(self) -> FittedWristModel:
        """The fitted model (read-only: the constants were computed from it)."""
        return self._model

    def __call__(self, theta: np.ndarray) -> np.ndarray:
        """``Ĵ_w`` (6, 2) at measured Euler angles ``theta = [θx, θy, θz]`` [rad].

        Raises:
            IdentificationError: for a malformed or non-finite ``theta``, or where the fitted
                constraint does not determine θy.
        """
        th = np.asarray(theta, dtype=float)
        if th.shape != (3,):
            raise IdentificationError(f"Θ must have shape (3,) [θx, θy, θz], got {th.shape}")
        tx, ty, tz = th.tolist()
        if not (math.isfinite(tx) and math.isfinite(ty) and math.isfinite(tz)):
            raise IdentificationError(f"Θ must be finite, got {[tx, ty, tz]}")
        cx, sx, cy, sy = math.cos(tx), math.sin(tx), math.cos(ty), math.sin(ty)
        cz, sz = math.cos(tz), math.sin(tz)
        R = zyx_matrix(cx, sx, cy, sy, cz, sz)
        E = zyx_rate_matrix(cx, sx, cy, sy)
        j0, j1 = self._constraint.rate_jacobian(R, E)  # J_F,Θ
        if not (math.isfinite(j0) and math.isfinite(j1)):
            raise IdentificationError(_DEGENERATE)
        T = _tmatmul3(R, self._translation.theta_jacobian((tx, ty, tz), (sx, sy, sz),
                                                          (cx, cy, cz), R, E))
        # [R^T J_F,d; E] J_Θ,a with J_Θ,a = [[0, 1], [J_F,Θ], [1, 0]] (rows θx, θy, θz)
        return np.array([T[2] + T[1] * j0, T[0] + T[1] * j1, T[5] + T[4] * j0, T[3] + T[4] * j1,
                         T[8] + T[7] * j0, T[6] + T[7] * j1, E[2] + E[1] * j0, E[0] + E[1] * j1,
                         E[5] + E[4] * j0, E[3] + E[4] * j1, E[8] + E[7] * j0, E[6] + E[7] * j1]
                        ).reshape(6, 2)

    @property
    def ball(self) -> tuple[float, float, float] | None:
        """``p_d,2`` [m] when ``F_d = F_d,1`` (Eq. 40), else ``None``: then the top block of
        ``Ĵ_w`` is ``(E J_Θ,a) × p_d,2`` (:meth:`rows`)."""
        return self._ball

    def angular_rows(self, tx: float, ty: float, tz: float) -> tuple[float, ...]:
        """The angular block ``E(Θ) J_Θ,a`` of ``Ĵ_w`` (rows 4-6) as 6 floats, row-major: the
        numbers of :meth:`rows` (and :meth:`__call__`) at finite ``[θx, θy, θz]`` [rad].

        Raises:
            IdentificationError: where the fitted constraint does not determine θy.
        """
        cx, sx, cy, sy = _cos(tx), _sin(tx), _cos(ty), _sin(ty)
        cz, sz = _cos(tz), _sin(tz)
        E = zyx_rate_matrix(cx, sx, cy, sy)
        j0, j1 = self._rate_jacobian(zyx_matrix(cx, sx, cy, sy, cz, sz), E)  # J_F,Θ
        if not (_isfinite(j0) and _isfinite(j1)):
            raise IdentificationError(_DEGENERATE)
        return (E[2] + E[1] * j0, E[0] + E[1] * j1, E[5] + E[4] * j0, E[3] + E[4] * j1,
                E[8] + E[7] * j0, E[6] + E[7] * j1)

    def rows(self, tx: float, ty: float, tz: float) -> tuple[float, ...]:
        """``Ĵ_w`` at finite Euler angles ``[θx, θy, θz]`` [rad] as 12 floats, row-major.

        The fused real-time path of :class:`~tawex_pin.control.IdentifiedJacobian` (the caller
        checks the angles). For ``F_d = F_d,1`` (Eq. 40, the paper's model) the top block
        ``R_Θ^T J_F,d J_Θ,a = R_Θ^T (-R_Θ [p_d,2]× E) J_Θ,a`` is evaluated as
        ``(E J_Θ,a) × p_d,2`` (``R_Θ^T R_Θ = I``): the numbers of :meth:`__call__` to round-off
        (a test pins them to 1e-13), three 3×3 products fewer. The bottom block ``E J_Θ,a`` is
        :meth:`__call__`'s. With the supplemental terms of Eq. 39 the top block is
        :meth:`__call__`'s too.

        Raises:
            IdentificationError: where the fitted constraint does not determine θy.
        """
        cx, sx, cy, sy = math.cos(tx), math.sin(tx), math.cos(ty), math.sin(ty)
        cz, sz = math.cos(tz), math.sin(tz)
        R = zyx_matrix(cx, sx, cy, sy, cz, sz)
        E = zyx_rate_matrix(cx, sx, cy, sy)
        j0, j1 = self._rate_jacobian(R, E)  # J_F,Θ
        if not (math.isfinite(j0) and math.isfinite(j1)):
            raise IdentificationError(_DEGENERATE)
        # W = E J_Θ,a, J_Θ,a = [[0, 1], [J_F,Θ], [1, 0]]: __call__'s bottom rows
        w00, w01 = E[2] + E[1] * j0, E[0] + E[1] * j1
        w10, w11 = E[5] + E[4] * j0, E[3] + E[4] * j1
        w20, w21 = E[8] + E[7] * j0, E[6] + E[7] * j1
        ball = self._ball
        if ball is None:
            T = _tmatmul3(R, self._translation.theta_jacobian((tx, ty, tz), (sx, sy, sz),
                                                              (cx, cy, cz), R, E))
            return (T[2] + T[1] * j0, T[0] + T[1] * j1, T[5] + T[4] * j0, T[3] + T[4] * j1,
                    T[8] + T[7] * j0, T[6] + T[7] * j1, w00, w01, w10, w11, w20, w21)
        # -[p]× w = w × p, per column of W
        px, py, pz = ball
        return (w10 * pz - w20 * py, w11 * pz - w21 * py, w20 * px - w00 * pz,
                w21 * px - w01 * pz, w00 * py - w10 * px, w01 * py - w11 * px,
                w00, w01, w10, w11, w20, w21)


def estimated_input_jacobian(model: FittedWristModel, exo: ExoParams, theta: np.ndarray,
                             theta_e: np.ndarray) -> np.ndarray:
    """``Ĵ_eps_u`` at measured poses: ``input_jacobian(exo, θ_e, Ĵ_w)``, shape ``(..., 2, 2)``.

    ``Ĵ_eps_u[i, j] = ∂θ_e,i/∂θ_a,j`` with ``i`` over actuated joints 1, 2 and ``j`` over
    ``θ_a = [θz, θx]`` (RUD, FE measures).

    Args:
        model: Fitted wrist model.
        exo: Exoskeleton parameters.
        theta: ``(..., 3)`` measured Euler angles [rad].
        theta_e: ``(..., 6)`` measured exoskeleton joint angles [rad].

    Raises:
        IdentificationError: where the fitted constraint is degenerate.
        ClosureError: where the exoskeleton Jacobian is singular.
    """
    J_w = estimated_wrist_jacobian(model, theta)
    return _kinematics().input_jacobian(exo, np.asarray(theta_e, dtype=float), J_w)


def euler_chart(wrist: WristParams, theta_a_star: np.ndarray
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The true wrist's pose, Euler angles, Jacobian and chart Jacobian from one pass down the
    chain (:func:`~tawex_pin.kinematics.wrist.wrist_kinematics`).

    The same numbers, bit for bit, as :func:`~tawex_pin.kinematics.wrist.wrist_transform`,
    ``euler_zyx_from_matrix`` of its rotation, :func:`~tawex_pin.kinematics.wrist.wrist_jacobian`
    and :func:`euler_chart_jacobian` (the same operations on the same arrays), for callers that
    need several of them at one pose: each of those functions walks the chain again.

    Returns:
        ``(R_w (..., 3, 3), Θ (..., 3), J_w (..., 6, 2), ∂Θ/∂θ_a* (..., 3, 2), C (..., 2, 2))``.
    """
    ta = np.asarray(theta_a_star, dtype=float)
    R, _, _, _, Jw = wrist_kinematics(wrist, ta)
    theta = euler_zyx_from_matrix(R)
    dTheta = np.linalg.solve(euler_zyx_rate_matrix(theta), Jw[..., 3:, :])
    return R, theta, Jw, dTheta, np.stack([dTheta[..., 2, :], dTheta[..., 0, :]], axis=-2)


def euler_chart_jacobian(wrist: WristParams, theta_a_star: np.ndarray) -> np.ndarray:
    """``C = ∂[θz, θx]/∂θ_a*`` of the true wrist, shape ``(..., 2, 2)`` [-].

    ``∂Θ/∂θ_a* = E(Θ)^{-1} J_ω(θ_a*)`` with ``J_ω`` the LOCAL angular rows of the wrist Jacobian
    and ``Θ`` the Euler angles of ``R_w(θ_a*)``; ``C`` keeps rows θz and θx.
    """
    return euler_chart(wrist, theta_a_star)[4]


def true_wrist_jacobian_euler(wrist: WristParams, theta_a_star: np.ndarray) -> np.ndarray:
    """True LOCAL twist Jacobian of A2 per ``θ_a = [θz, θx]``: ``J_w(θ_a*) C^{-1}`` (..., 6, 2).
    """
    _, _, Jw, _, C = euler_chart(wrist, theta_a_star)
    return Jw @ np.linalg.inv(C)


def true_input_jacobian_euler(params: Params, theta_a_star: np.ndarray
                              ) -> tuple[np.ndarray, np.ndarray]:
    """True ``J_eps_u`` in Euler coordinates along a sequence of wrist poses.

    ``J_eps_u(θ_a*) C(θ_a*)^{-1}`` with ``J_eps_u(θ_a*)`` from
    :func:`tawex_pin.kinematics.solve_closure` (each pose continued from the previous
    solution, so pass poses in trajectory order).

    Args:
        params: Parameters of the assembly (exoskeleton and the TRUE wrist).
        theta_a_star: ``(N, 2)`` true wrist coordinates [RUD, FE] [rad].

    Returns:
        ``(J, theta_e)`` with shapes ``(N, 2, 2)`` and ``(N, 6)``.

    Raises:
        ClosureError: at a pose the exoskeleton cannot reach.
    """
    kin = _kinematics()
    ta = np.atleast_2d(np.asarray(theta_a_star, dtype=float))
    J = np.empty((ta.shape[0], 2, 2))
    th_e = np.empty((ta.shape[0], 6))
    prev = None
    for i, a in enumerate(ta):
        try:
            sol = kin.solve_closure(params, a, prev)
        except ClosureError:
            if prev is None:
                raise
            sol = kin.solve_closure(params, a)
        J[i] = sol.J_eps_u
        th_e[i] = sol.theta_e
        prev = sol.theta_e
    return J @ np.linalg.inv(euler_chart_jacobian(params.wrist, ta)), th_e


def theta_a_star_from_euler(wrist: WristParams, theta: np.ndarray,
                            theta_a0: np.ndarray | None = None, max_iter: int = 30,
                            tol: float = 1e-12) -> np.ndarray:
    """The ``θ_a*`` whose rotation best matches measured ``Θ`` (Gauss-Newton on SO(3)), batched.

    Minimises ``|log3(R_w(θ_a*)^T R_Θ)|`` using the LOCAL angular rows of the wrist Jacobian.
    Exact for noise-free data, a least-squares projection otherwise.

    Args:
        wrist: Wrist parameters.
        theta: ``(..., 3)`` Euler angles [rad].
        theta_a0: Initial guess ``(..., 2)`` (default ``[θz, θx]``).
        max_iter: Iteration limit.
        tol: Step tolerance [rad].

    Raises:
        IdentificationError: if Gauss-Newton does not converge.
    """
    th = np.asarray(theta, dtype=float)
    R_t = matrix_from_euler_zyx(th)
    ta = np.stack([th[..., 2], th[..., 0]], axis=-1) if theta_a0 is None else \
        np.array(theta_a0, dtype=float)
    for _ in range(max_iter):
        R_w, _, _, _, Jw = wrist_kinematics(wrist, ta)  # one pass down the chain for both
        err = log3(np.swapaxes(R_w, -1, -2) @ R_t)  # body-frame rotation error
        Jw = Jw[..., 3:, :]
        JT = np.swapaxes(Jw, -1, -2)
        step = np.linalg.solve(JT @ Jw, (JT @ err[..., None]))[..., 0]
        ta = ta + step
        if np.max(np.abs(step), initial=0.0) < tol:
            return ta
    raise IdentificationError("could not recover θ_a* from the Euler angles (Gauss-Newton "
                              "did not converge)")


@dataclass(frozen=True, eq=False)
class InputJacobianComparison:
    """Estimated against true ``J_eps_u`` (both in Euler coordinates) along poses.

    Attributes:
        theta_a_star: ``(N, 2)`` true wrist coordinates [rad].
        theta: ``(N, 3)`` Euler angles the estimate was evaluated at [rad].
        theta_e: ``(N, 6)`` closed exoskeleton configurations [rad].
        J_true: ``(N, 2, 2)`` true ``J_eps_u`` chained into ``θ_a = [θz, θx]``.
        J_est: ``(N, 2, 2)`` ``Ĵ_eps_u``.
    """

    theta_a_star: np.ndarray
    theta: np.ndarray
    theta_e: np.ndarray
    J_true: np.ndarray
    J_est: np.ndarray

    @property
    def rmse(self) -> float:
        """RMS over poses and the four entries of ``Ĵ - J`` [rad/rad]."""
        return float(np.sqrt(np.mean((self.J_est - self.J_true) ** 2)))

    @property
    def max_abs_error(self) -> float:
        """Largest entry of ``|Ĵ - J|`` [rad/rad]."""
        return float(np.max(np.abs(self.J_est - self.J_true)))

    @property
    def relative_errors(self) -> np.ndarray:
        """``||Ĵ - J||_F / ||J||_F`` per pose."""
        return np.linalg.norm(self.J_est - self.J_true, axis=(-2, -1)) / \
            np.linalg.norm(self.J_true, axis=(-2, -1))

    def summary(self) -> dict[str, float | int]:
        """JSON-ready numbers."""
        rel = self.relative_errors
        return {"n_poses": int(self.J_true.shape[0]), "rmse_J_eps_u": self.rmse,
                "max_abs_error_J_eps_u": self.max_abs_error,
                "median_relative_error_J_eps_u": float(np.median(rel)),
                "max_relative_error_J_eps_u": float(np.max(rel))}


def compare_input_jacobian(model: FittedWristModel, params: Params, theta_a_star: np.ndarray,
                           theta: np.ndarray | None = None) -> InputJacobianComparison:
    """Compare ``Ĵ_eps_u`` with the truth on the wrist of ``params`` at poses ``θ_a*``.

    Args:
        model: Fitted wrist model.
        params: Assembly with the TRUE wrist.
        theta_a_star: ``(N, 2)`` true wrist coordinates [rad], in trajectory order.
        theta: Measured Euler angles for the estimate (default: the noise-free ``Θ(θ_a*)``).

    Raises:
        ClosureError: at an unreachable pose.
        IdentificationError: where the fitted constraint is degenerate.
    """
    ta = np.atleast_2d(np.asarray(theta_a_star, dtype=float))
    if theta is None:
        R, _ = wrist_transform(params.wrist, ta)
        theta = euler_zyx_from_matrix(R)
    th = np.atleast_2d(np.asarray(theta, dtype=float))
    J_true, th_e = true_input_jacobian_euler(params, ta)
    J_est = estimated_input_jacobian(model, params.exo, th, th_e)
    return InputJacobianComparison(theta_a_star=ta, theta=th, theta_e=th_e, J_true=J_true,
                                   J_est=J_est)
