"""Physical wrist identification: the parameters of Eq. 31-33 themselves, by Levenberg-Marquardt.

Instead of the paper's regressions ``F_d``/``F_Θ`` (Eq. 35-45) this module fits the wrist model
``T_A1,A2(θ_a*) = T_S1 T_D1(θ_a*) T_S2 T_D2(θ_a*) T_S3`` (Eq. 31, 33) to the measured poses
``(Θ_i, d_w,i)``. The unknowns are

* the 19 wrist parameters ``x = [c_a, d_S1, d_S2, d_S3, φ_1, φ_2, φ_3]`` with
  ``R_Sk = R_Sk,ref Exp(φ_k)`` (rotation vectors in the frame of the reference rotation), and
* one latent wrist pose ``θ_a*,i = [RUD, FE]`` per sample (the recordings do not know it).

Residuals per sample (6): ``(Θ(θ_a*,i; x) - Θ_i) / σ_Θ`` [rad / rad] and
``(d_w(θ_a*,i; x) - d_w,i) / σ_d`` [m / m], so the fit is errors-in-variables in all six
measured coordinates (the paper's regression treats ``θx, θz`` as exact).

**Variable projection.** For given ``x`` every ``θ_a*,i`` is solved by a batched 2-D Gauss-Newton;
the LM (``scipy.optimize.least_squares(method="lm")``) then sees the reduced residual with the
Kaufman Jacobian ``(I - J_a (J_aᵀJ_a)^{-1} J_aᵀ) J_x``, whose gradient ``J_xᵀ r`` is exact at the
inner optimum. ``J_x`` and ``J_a`` are analytic (:func:`pose_jacobians`; tests check them
against finite differences).

**Gauge.** With ``θ_a*`` latent, the model has two exact symmetries (for every ``c_a``): an offset
``θ_a* -> θ_a* - δ`` is absorbed by ``R_S1 <- R_S1 R_z((1-c)δ_1)``, ``R_S2 <- R_x(cδ_2) R_S2
R_z(cδ_1)``, ``R_S3 <- R_x((1-c)δ_2) R_S3``, ``d_S2 <- R_x(cδ_2) d_S2``, ``d_S3 <-
R_x((1-c)δ_2) d_S3`` (:func:`shift_gauge`). They are fixed by two gauge rows: at ``θ_a* = 0``
the measured wrist coordinates vanish, ``[R_S1 R_S2 R_S3]_{10} = [R_S1 R_S2 R_S3]_{21} = 0``
(Euler ``θz = θx = 0``): the neutral wrist is where the IMUs read zero RUD and FE.
:func:`canonical_gauge` maps any wrist (the truth of a synthetic recording) to this gauge, so
fits and truths can be compared parameter by parameter. At ``c_a = 0`` (or 1) four more
symmetries appear (a rotation about the first (second) joint axis moved between ``R_S1`` and
``R_S2`` (``R_S2`` and ``R_S3``), a shift of a rotation centre along its axis); they are not fixed:
near those ends the affected parameters are reported ``weak``/``unidentifiable`` while the
predicted poses, velocities and ``Ĵ_eps_u`` stay determined.

``c_a`` is bounded to [0, 1] (Eq. 33): a fit that leaves the interval is repeated with ``c_a``
fixed at the bound it crossed, and the report says so.

The fitted :class:`PhysicalWristModel` predicts in the controllers' coordinates
``θ_a = [θz, θx]`` (Eq. 37): a measured ``Θ`` is mapped to the model pose ``θ_a*`` whose
``θz, θx`` equal the measured ones (:meth:`PhysicalWristModel.chart_inverse`), and
``Ĵ_w = J_w(θ_a*) C(θ_a*)^{-1}`` with ``C = ∂[θz, θx]/∂θ_a*`` (the same chain as the truth in
:mod:`.jacobian`).
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..description.params import ExoParams, WristParams
from ..exceptions import DataError, IdentificationError, ParameterError
from ..fileio import write_json
from ..kinematics.wrist import wrist_transform
from ..rotations import (
    cross3,
    euler_zyx_from_matrix,
    euler_zyx_rate_matrix,
    exp3,
    hat,
    log3,
    right_jacobian,
    rot_x,
    rot_z,
)
from .data import Recording, wrist_from_dict, wrist_to_dict
from .fit import (
    COND_POOR,
    COND_UNIDENTIFIABLE,
    MODEL_FORMAT,
    MODEL_VERSION,
    LMSettings,
    _excitation_reasons,
    _r_factor,
)

__all__ = [
    "PARAM_NAMES",
    "REFERENCE_SCALES",
    "LowpassModel",
    "PhysicalFit",
    "PhysicalFitReport",
    "PhysicalFitSettings",
    "PhysicalWristModel",
    "canonical_gauge",
    "fit_physical",
    "fit_physical_recording",
    "pack_params",
    "pose_jacobians",
    "pose_model",
    "rotation_error_deg",
    "save_physical",
    "shift_gauge",
    "unpack_params",
]

#: Names of the 19 fitted parameters, in the order of the parameter vector.
PARAM_NAMES: tuple[str, ...] = (
    "c_a", "d_S1[0]", "d_S1[1]", "d_S1[2]", "d_S2[0]", "d_S2[1]", "d_S2[2]",
    "d_S3[0]", "d_S3[1]", "d_S3[2]", "phi_S1[0]", "phi_S1[1]", "phi_S1[2]",
    "phi_S2[0]", "phi_S2[1]", "phi_S2[2]", "phi_S3[0]", "phi_S3[1]", "phi_S3[2]")
N_PARAMS = len(PARAM_NAMES)
#: Reference magnitude of each parameter (the Sec. 6.1 ranges: c_a in [0, 1], ±1 cm on d_S,
#: up to 10 degrees on R_S), used to scale the condition number and grade standard errors.
REFERENCE_SCALES = np.array([1.0] + [0.01] * 9 + [math.radians(10.0)] * 9)
#: A parameter whose standard error is below this fraction of its reference scale is
#: ``identifiable``; below :data:`WEAK_FRACTION` ``weak``; above, ``unidentifiable``.
PRIOR_SIGMAS = REFERENCE_SCALES / math.sqrt(3.0)
IDENTIFIABLE_FRACTION = 0.05
WEAK_FRACTION = 0.5
#: Gauge description stored in reports and model files.
GAUGE = ("theta_a* offsets fixed by [R_S1 R_S2 R_S3]_10 = [R_S1 R_S2 R_S3]_21 = 0 "
         "(theta_z = theta_x = 0 at theta_a* = 0); not fixed: the extra symmetries at c_a = 0 "
         "or 1")
MODEL_KIND = "physical"
_INNER_MAX_ITER = 40
_INNER_TOL = 1e-11


# --------------------------------------------------------------------------------------------
# Parameter vector
# --------------------------------------------------------------------------------------------


def pack_params(wrist: WristParams) -> np.ndarray:
    """``x`` (19,) of a wrist with identity reference rotations: ``φ_k = log3(R_Sk)``."""
    return np.concatenate([[wrist.c_a], wrist.d_S1, wrist.d_S2, wrist.d_S3,
                           log3(wrist.R_S1), log3(wrist.R_S2), log3(wrist.R_S3)])


def unpack_params(x: np.ndarray, base: WristParams | None = None,
                  R_ref: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
                  ) -> WristParams:
    """The :class:`WristParams` of a parameter vector (ranges from ``base``).

    Raises:
        ParameterError: ``c_a`` outside [0, 1] or non-finite values.
    """
    x = np.asarray(x, dtype=float)
    R_ref = R_ref or (np.eye(3), np.eye(3), np.eye(3))
    base = base or WristParams()
    return dataclasses.replace(
        base, c_a=float(x[0]), d_S1=x[1:4], d_S2=x[4:7], d_S3=x[7:10],
        R_S1=R_ref[0] @ exp3(x[10:13]), R_S2=R_ref[1] @ exp3(x[13:16]),
        R_S3=R_ref[2] @ exp3(x[16:19]))


def shift_gauge(wrist: WristParams, delta: np.ndarray) -> WristParams:
    """The same wrist with its coordinates shifted: ``T'(θ_a* - δ) = T(θ_a*)`` for all ``θ_a*``.

    Args:
        wrist: Wrist parameters.
        delta: ``[δ_1, δ_2]`` [rad].
    """
    c = wrist.c_a
    d1, d2 = (float(v) for v in delta)
    Rx_c, Rx_1c = rot_x(c * d2), rot_x((1 - c) * d2)
    return dataclasses.replace(
        wrist, R_S1=wrist.R_S1 @ rot_z((1 - c) * d1),
        R_S2=Rx_c @ wrist.R_S2 @ rot_z(c * d1), R_S3=Rx_1c @ wrist.R_S3,
        d_S2=Rx_c @ wrist.d_S2, d_S3=Rx_1c @ wrist.d_S3)


def canonical_gauge(wrist: WristParams) -> tuple[WristParams, np.ndarray]:
    """The wrist in the gauge of the fit (``θz = θx = 0`` at ``θ_a* = 0``) and its offset ``δ``.

    ``δ`` is the ``θ_a*`` at which the wrist's Euler ``θz, θx`` vanish (Newton on the chart).

    Raises:
        IdentificationError: if Newton does not converge.
    """
    delta = _chart_newton(wrist, np.zeros((1, 2)), np.zeros((1, 2)))[0]
    return shift_gauge(wrist, delta), delta


# --------------------------------------------------------------------------------------------
# The model and its analytic Jacobians (batched over samples)
# --------------------------------------------------------------------------------------------


@dataclass
class _Pose:
    """Chain quantities of Eq. 31-33 at a batch of poses (all in A1 coordinates)."""

    theta: np.ndarray  # (N, 3) Euler angles of R_w
    d: np.ndarray  # (N, 3)
    R_w: np.ndarray  # (N, 3, 3)
    P1: np.ndarray  # (1, 3, 3): R_S1, the same at every sample
    P3: np.ndarray
    P4: np.ndarray
    P6: np.ndarray
    p3: np.ndarray  # (N, 3) second rotation centre


def _rate_inverse_rt(theta: np.ndarray, R_w: np.ndarray) -> np.ndarray:
    """``E(Θ)^{-1} R_wᵀ`` (N, 3, 3): body angular velocity to Euler rates, times ``R_wᵀ``.

    Closed form ``E^{-1} = [[1, sx ty, cx ty], [0, cx, -sx], [0, sx/cy, cx/cy]]`` (``cx, sx``
    of ``θx``, ``cy = cos θy``, ``ty = tan θy``), a fifth of the cost of the batched LAPACK
    solve ``np.linalg.solve(E(Θ), R_wᵀ)`` it replaces; the same numbers to rounding (1e-15
    relative for ``|θy| < 1.4``, tested against the solve). Where it is not finite (non-finite
    angles) the solve is used, as before.
    """
    if R_w.ndim != 3:
        return _rate_inverse_rt(theta.reshape(-1, 3), R_w.reshape(-1, 3, 3)).reshape(R_w.shape)
    cx, sx = np.cos(theta[:, 0]), np.sin(theta[:, 0])
    cy, ty = np.cos(theta[:, 1]), np.tan(theta[:, 1])
    # rows of Rᵀ (columns of R_w) as (3, 3, N) component arrays: inner loops over the samples
    r0, r1, r2 = R_w.transpose(2, 1, 0)
    M = np.empty((3, 3, R_w.shape[0]))
    M[0] = r0 + (sx * ty) * r1 + (cx * ty) * r2
    M[1] = cx * r1 - sx * r2
    M[2] = (sx / cy) * r1 + (cx / cy) * r2
    out = np.ascontiguousarray(M.transpose(2, 0, 1))  # (N, 3, 3), C order for the BLAS
    if not np.all(np.isfinite(out)):
        return np.linalg.solve(euler_zyx_rate_matrix(theta), np.swapaxes(R_w, -1, -2))
    return out


def _solve_2x2(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """``A^{-1} B`` for a batch of 2×2 matrices ``A`` (N, 2, 2) and ``B`` (N, 2, k).

    Cramer's rule (the normal matrices ``J_aᵀ J_a`` of the latent poses: symmetric, positive
    definite, condition numbers ~1-1e3), the same numbers as the batched LAPACK solve
    ``np.linalg.solve(A, B)`` it replaces to rounding times the condition number (tested
    against the solve), at a quarter of its cost. Where the result is not finite (a singular
    ``A``) the solve is used, so it raises :class:`numpy.linalg.LinAlgError` as before.
    """
    a, b, c, d = A[..., 0, 0], A[..., 0, 1], A[..., 1, 0], A[..., 1, 1]
    det = (a * d - b * c)[..., None]
    X = np.empty(np.broadcast_shapes(A.shape[:-2], B.shape[:-2]) + B.shape[-2:])
    with np.errstate(divide="ignore", invalid="ignore"):
        X[..., 0, :] = (d[..., None] * B[..., 0, :] - b[..., None] * B[..., 1, :]) / det
        X[..., 1, :] = (a[..., None] * B[..., 1, :] - c[..., None] * B[..., 0, :]) / det
    if not np.all(np.isfinite(X)):
        return np.linalg.solve(A, B)
    return X


def _left(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """``A @ B`` for one 3×3 ``A`` and a stack ``B`` (N, 3, 3), as a single ``3 × 3N`` BLAS
    product instead of N small ones: the same fused multiply-adds in the same order, so the
    same bits (tested against the stacked product)."""
    n = B.shape[0]
    return (A @ B.transpose(1, 0, 2).reshape(3, 3 * n)).reshape(3, n, 3).transpose(1, 0, 2)


def _right(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """``A @ B`` for a stack ``A`` (N, 3, 3) and one ``B`` (3, k) or (3,), as a single
    ``3N × 3`` BLAS product (the same bits as the stacked product, tested)."""
    n = A.shape[0]
    return (np.ascontiguousarray(A).reshape(3 * n, 3) @ B).reshape(n, 3, *B.shape[1:])


def _cross_columns(A: np.ndarray, r: np.ndarray) -> np.ndarray:
    """``np.cross(A, r[..., None], axisa=-2, axisb=-2, axisc=-2)``: each column of ``A``
    ((3, 3) or (N, 3, 3)) crossed with ``r`` (N, 3), the same bits. Computed over (3, N)
    component arrays (long inner loops; the broadcast of a 3-column row is ~10x slower)."""
    At = np.moveaxis(A, 0, -1) if A.ndim == 3 else A[..., None]  # (3 comp, 3 col, N | 1)
    rt = r.T[:, None, :]  # (3 comp, 1, N)
    out = np.empty((3, 3, r.shape[0]))
    for k, (i, j) in enumerate(((1, 2), (2, 0), (0, 1))):
        np.subtract(At[i] * rt[j], At[j] * rt[i], out=out[k])
    return out.transpose(2, 0, 1)


def _chain(x: np.ndarray, R: tuple[np.ndarray, np.ndarray, np.ndarray], a: np.ndarray
           ) -> _Pose:
    # The products with the constant R_Sk are single BLAS calls (_left, _right); the three
    # with per-sample joint rotations stay stacked (their fused multiply-adds are the result).
    c = x[0]
    A1, A2, A3 = R
    u1, u2 = (1 - c) * a[:, 0], c * a[:, 1]
    u3, u4 = c * a[:, 0], (1 - c) * a[:, 1]
    P1 = A1[None]  # (1, 3, 3): the same at every sample (np.broadcast_to costs ~20 us)
    P3 = _left(A1, rot_z(u1)) @ rot_x(u2)
    P4 = _right(P3, A2)
    P6 = P4 @ rot_z(u3) @ rot_x(u4)
    R_w = _right(P6, A3)
    p3 = x[1:4] + _right(P3, x[4:7])
    d = p3 + _right(P6, x[7:10])
    return _Pose(euler_zyx_from_matrix(R_w), d, R_w, P1, P3, P4, P6, p3)


def _rotations(x: np.ndarray, R_ref: tuple[np.ndarray, ...]
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    return (R_ref[0] @ exp3(x[10:13]), R_ref[1] @ exp3(x[13:16]), R_ref[2] @ exp3(x[16:19]))


def pose_model(x: np.ndarray, theta_a_star: np.ndarray,
               R_ref: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
               ) -> tuple[np.ndarray, np.ndarray]:
    """``(Θ, d_w)`` of the wrist ``x`` at poses ``θ_a*`` (Eq. 31-33), shapes ``(N, 3)``.

    Args:
        x: Parameter vector (19,) (see :data:`PARAM_NAMES`).
        theta_a_star: ``(N, 2)`` wrist poses [rad].
        R_ref: Reference rotations of ``R_Sk = R_ref,k Exp(φ_k)`` (default identities).
    """
    R_ref = R_ref or (np.eye(3), np.eye(3), np.eye(3))
    a = np.atleast_2d(np.asarray(theta_a_star, dtype=float))
    P = _chain(np.asarray(x, float), _rotations(np.asarray(x, float), R_ref), a)
    return P.theta, P.d


def pose_jacobians(x: np.ndarray, theta_a_star: np.ndarray,
                   R_ref: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Pose and its analytic derivatives per parameter and per latent pose.

    A rotation of the chain about the A1-frame axis ``w`` through the point ``o`` moves the hand
    IMU by ``ω = R_wᵀ w`` (LOCAL) and ``ḋ_w = w × (d_w - o)``; Euler rates are ``E(Θ)^{-1} ω``.
    The four joints turn about ``R_S1 e_z`` and ``P_3 e_x`` through ``d_S1`` and about
    ``P_4 e_z``, ``P_6 e_x`` through the second centre (``P_k`` the partial products of Eq. 31);
    ``c_a`` enters through the joint angles ``S(c_a) θ_a*`` (Eq. 33); ``φ_k`` are local rotations
    (right Jacobian of ``Exp``).

    Args:
        x: Parameter vector (19,).
        theta_a_star: ``(N, 2)`` poses [rad].
        R_ref: Reference rotations (default identities).

    Returns:
        ``(y, J_x, J_a, R_w)``: ``y = [Θ, d_w]`` (N, 6) [rad, m], ``J_x = ∂y/∂x`` (N, 6, 19),
        ``J_a = ∂y/∂θ_a*`` (N, 6, 2), ``R_w`` (N, 3, 3).
    """
    R_ref = R_ref or (np.eye(3), np.eye(3), np.eye(3))
    x = np.asarray(x, dtype=float)
    a = np.atleast_2d(np.asarray(theta_a_star, dtype=float))
    return _pose_jacobians(x, *_rotation_terms(x, R_ref), a)


def _rotation_terms(x: np.ndarray, R_ref: tuple[np.ndarray, ...]
                    ) -> tuple[tuple[np.ndarray, np.ndarray, np.ndarray], np.ndarray]:
    """``(R_S1, R_S2, R_S3)`` and the right Jacobians of their ``φ_k`` (3, 3, 3), shared by
    the latent solve, the Jacobians and the gauge rows of one evaluation."""
    return _rotations(x, R_ref), right_jacobian(x[10:19].reshape(3, 3))


def _pose_jacobians(x: np.ndarray, rots: tuple[np.ndarray, np.ndarray, np.ndarray],
                    Jr: np.ndarray, a: np.ndarray
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """:func:`pose_jacobians` from :func:`_rotation_terms`; the columns are written into one
    ``(N, 6, 21)`` array (no concatenation)."""
    P = _chain(x, rots, a)
    n = a.shape[0]
    c = x[0]
    M = _rate_inverse_rt(P.theta, P.R_w)  # E^-1 Rᵀ
    r1 = P.d - x[1:4]
    r2 = P.d - P.p3
    z1, x1 = P.P1[..., :, 2], P.P3[..., :, 0]
    z2, x2 = P.P4[..., :, 2], P.P6[..., :, 0]
    t_z1, t_x1 = cross3(z1, r1), cross3(x1, r1)
    t_z2, t_x2 = cross3(z2, r2), cross3(x2, r2)
    # angular (world axis) columns W (N, 3, k); the linear ones V are the rows 3: of J
    W = np.empty((n, 3, N_PARAMS + 2))
    J = np.empty((n, 6, N_PARAMS + 2))
    V = J[:, 3:]
    a1, a2 = a[:, :1], a[:, 1:]
    W[..., 0] = -a1 * z1 + a2 * x1 + a1 * z2 - a2 * x2
    V[..., 0] = -a1 * t_z1 + a2 * t_x1 + a1 * t_z2 - a2 * t_x2
    W[..., 1:10] = 0.0
    V[..., 1:4] = np.eye(3)
    V[..., 4:7] = P.P3
    V[..., 7:10] = P.P6
    w1 = rots[0] @ Jr[0]  # P_1 is R_S1 at every sample
    w2 = _right(P.P4, Jr[1])
    w3 = _right(P.R_w, Jr[2])
    W[..., 10:13], V[..., 10:13] = w1, _cross_columns(w1, r1)
    W[..., 13:16], V[..., 13:16] = w2, _cross_columns(w2, r2)
    W[..., 16:19] = w3
    V[..., 16:19] = 0.0
    W[..., 19] = (1 - c) * z1 + c * z2
    V[..., 19] = (1 - c) * t_z1 + c * t_z2
    W[..., 20] = c * x1 + (1 - c) * x2
    V[..., 20] = c * t_x1 + (1 - c) * t_x2
    np.matmul(M, W, out=J[:, :3])
    y = np.empty((n, 6))
    y[:, :3], y[:, 3:] = P.theta, P.d
    return y, J[..., :N_PARAMS], J[..., N_PARAMS:], P.R_w


def _latent_jacobian(x: np.ndarray, rots: tuple[np.ndarray, np.ndarray, np.ndarray],
                     a: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``y = [Θ, d_w]`` and ``J_a = ∂y/∂θ_a*`` only (the inner solve; same formulas as
    :func:`pose_jacobians`)."""
    c = x[0]
    P = _chain(x, rots, a)
    M = _rate_inverse_rt(P.theta, P.R_w)
    r1 = P.d - x[1:4]
    r2 = P.d - P.p3
    z1, x1 = P.P1[..., :, 2], P.P3[..., :, 0]
    z2, x2 = P.P4[..., :, 2], P.P6[..., :, 0]
    n = a.shape[0]
    W = np.empty((n, 3, 2))
    W[..., 0] = (1 - c) * z1 + c * z2
    W[..., 1] = c * x1 + (1 - c) * x2
    y, J = np.empty((n, 6)), np.empty((n, 6, 2))
    y[:, :3], y[:, 3:] = P.theta, P.d
    np.matmul(M, W, out=J[:, :3])
    J[:, 3:, 0] = (1 - c) * cross3(z1, r1) + c * cross3(z2, r2)
    J[:, 3:, 1] = c * cross3(x1, r1) + (1 - c) * cross3(x2, r2)
    return y, J


def _gauge_rows(x: np.ndarray, R_ref: tuple[np.ndarray, ...],
                terms: tuple[tuple[np.ndarray, np.ndarray, np.ndarray], np.ndarray] | None = None
                ) -> tuple[np.ndarray, np.ndarray]:
    """Gauge residuals ``g = [R0_10, R0_21]`` with ``R0 = R_S1 R_S2 R_S3`` and ``∂g/∂x`` (2, 19)
    (``terms``: :func:`_rotation_terms` of ``x``, if already computed)."""
    (A1, A2, A3), Jr = terms or _rotation_terms(x, R_ref)
    A12 = A1 @ A2
    R0 = A12 @ A3
    # ∂R0/∂φ_kj = left_k hat(J_r(φ_k) e_j) right_k: the nine products as two stacked ones
    left = np.stack([A1, A12, R0])[:, None]
    right = np.stack([A2 @ A3, A3, np.eye(3)])[:, None]
    dR = left @ hat(np.swapaxes(Jr, -1, -2)) @ right  # (3 k, 3 j, 3, 3)
    G = np.zeros((2, N_PARAMS))
    G[0, 10:] = dR[..., 1, 0].reshape(-1)
    G[1, 10:] = dR[..., 2, 1].reshape(-1)
    return np.array([R0[1, 0], R0[2, 1]]), G


def _wrap(a: np.ndarray) -> np.ndarray:
    return (a + math.pi) % (2.0 * math.pi) - math.pi


def _chart_newton(wrist: WristParams, theta_za_x: np.ndarray, a0: np.ndarray,
                  max_iter: int = 50, tol: float = 1e-13) -> np.ndarray:
    """``θ_a*`` whose Euler ``[θz, θx]`` equal ``theta_za_x`` (N, 2), by damped Newton.

    Raises:
        IdentificationError: no convergence (the measured pose is outside the model's chart).
    """
    from .jacobian import euler_chart

    target = np.asarray(theta_za_x, dtype=float)
    a = np.array(a0, dtype=float)
    for _ in range(max_iter):
        _, th, _, _, C = euler_chart(wrist, a)  # one pass down the chain for Θ and C
        err = _wrap(np.stack([th[:, 2], th[:, 0]], axis=-1) - target)
        step = -np.linalg.solve(C, err[..., None])[..., 0]
        big = np.max(np.abs(step), axis=-1, keepdims=True)
        step = np.where(big > 0.3, step * 0.3 / np.maximum(big, 1e-300), step)
        a = a + step
        if not np.all(np.isfinite(a)):
            break
        if np.max(np.abs(step), initial=0.0) < tol:
            return a
    bad = np.flatnonzero(~np.isfinite(a).all(axis=-1))
    raise IdentificationError(
        "the physical wrist model cannot reach the measured wrist coordinates [theta_z, theta_x]"
        + (f" (first at sample {int(bad[0])})" if bad.size else " (Newton did not converge)"))


# --------------------------------------------------------------------------------------------
# The fit
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class PhysicalFitSettings:
    """Settings of :func:`fit_physical`.

    Attributes:
        sigma_theta: Weight of the Euler-angle residuals: expected noise std [rad] (default the
            std of the Sec. 6.1 noise, uniform ±1°: 1°/√3).
        sigma_d: Weight of the displacement residuals [m] (default uniform ±2.5 mm: 2.5 mm/√3).
        c_a_starts: Initial values of ``c_a`` (one LM run each, the lowest cost wins; the
            coupling's cost valley has local minima near the wrong end).
        prior: Add the Sec. 6.1 prior as residual rows (MAP estimate): each parameter's
            deviation from the initial wrist over :data:`PRIOR_SIGMAS` (c_a: 0.58, d_S: 5.8 mm,
            φ: 5.8 degrees: each :data:`REFERENCE_SCALES` over √3, i.e. the standard deviation
            of a uniform ±scale; wider than the Sec. 6.1 wrists' spread for ``c_a`` (0.29)
            and ``φ`` (3.3 degrees per component); a prior with those moments was measured in
            issue 13 and is not better over the robust study's wrists). Off, the fit is the
            plain (maximum-likelihood) least squares.
        lm: Tolerances and evaluation limit of the LM.
        filter_model: Model the low-pass of a recording filtered by
            :func:`~.synth.lowpass` (:func:`fit_physical_recording` reads the filter from the
            recording's metadata; see :class:`LowpassModel`): the fit is repeated on the data
            corrected by what the filter does to the fitted model's own signal, so that at
            convergence the *filtered* model matches the filtered data. Without it the fit
            treats the filtered samples as poses of the wrist, and the filter's distortion
            (its edge transients and the attenuation of the harmonics of the nonlinear
            ``θ_y``, ``d_w``) biases it (issue 13: 3.5 % of ``θ̇_y`` on a noise-free filtered
            recording, 0.06 % with the model). Off by default: the online estimator
            (:mod:`.online`) takes the filtered samples as poses and cannot model the
            non-causal filter sample by sample, so the default offline fit is the same model
            as the online one (with the filter modelled, the offline fit's ``Ĵ_eps_u`` error
            on the robust study's wrist 2 drops so far that the online estimate is 1.53x it,
            against the issue's 1.5x); ``True`` for the unbiased offline fit of a synthetic
            Sec. 6.1 recording (``tawex identify robust-study --filter-model on``).
        filter_iterations: Corrections (each one warm-started LM fit) when the filter is
            modelled; iteration stops early when no parameter moves by more than 1e-6 of its
            :data:`REFERENCE_SCALES`.
    """

    sigma_theta: float = math.radians(1.0) / math.sqrt(3.0)
    sigma_d: float = 0.0025 / math.sqrt(3.0)
    c_a_starts: tuple[float, ...] = (0.2, 0.5, 0.8)
    prior: bool = True
    lm: LMSettings = field(default_factory=lambda: LMSettings(max_nfev=200))
    filter_model: bool = False
    filter_iterations: int = 3

    def __post_init__(self) -> None:
        for nm in ("sigma_theta", "sigma_d"):
            v = float(getattr(self, nm))
            if not (math.isfinite(v) and v > 0):
                raise ParameterError(f"physical.{nm}", f"must be a positive number, got {v}")
        if not self.c_a_starts or any(not 0.0 <= float(c) <= 1.0 for c in self.c_a_starts):
            raise ParameterError("physical.c_a_starts",
                                 f"need values in [0, 1], got {self.c_a_starts!r}")
        it = self.filter_iterations
        if isinstance(it, bool) or not isinstance(it, (int, np.integer)) or not 1 <= it <= 20:
            raise ParameterError("physical.filter_iterations",
                                 f"must be an integer in [1, 20], got {it!r}")


#: Samples at each end of the data from which the latent poses are extrapolated (quadratic
#: fit) over the samples the filter's trim removed.
_EXTRAPOLATION_SAMPLES = 40


@dataclass(frozen=True)
class LowpassModel:
    """The zero-phase low-pass (and trim) that produced filtered samples (:func:`~.synth.lowpass`).

    The data are ``trim`` samples into the filter's output at each end, so the model signal is
    extended by ``trim`` samples per end (latent poses extrapolated quadratically from the
    first/last :data:`_EXTRAPOLATION_SAMPLES`), filtered, and trimmed again.

    Attributes:
        rate_hz: Sampling rate of the filtered signal [Hz].
        cutoff_hz: Butterworth cut-off [Hz].
        order: Butterworth order.
        trim: Samples cut from each end after filtering.
    """

    rate_hz: float
    cutoff_hz: float
    order: int
    trim: int

    @classmethod
    def from_recording(cls, rec: Recording) -> tuple[LowpassModel | None, str]:
        """The filter of a recording, from its metadata, or ``None`` and why not.

        Only a recording exactly as :func:`~.synth.lowpass` left it qualifies (uniform
        sampling at the recorded rate, the recorded number of samples); a slice, decimation or
        concatenation of one is fitted without the filter model (its ends are not the
        filter's).
        """
        m = rec.meta
        if "lowpass_hz" not in m:
            return None, "none"
        need = ("lowpass_order", "trimmed_samples", "lowpass_rate_hz", "lowpass_n_samples")
        if any(k not in m for k in need):
            return None, "not modelled: the metadata do not describe the whole filter"
        try:
            spec = cls(float(m["lowpass_rate_hz"]), float(m["lowpass_hz"]),
                       int(m["lowpass_order"]), int(m["trimmed_samples"]))
            n_out = int(m["lowpass_n_samples"])
        except (TypeError, ValueError):
            return None, "not modelled: malformed filter metadata"
        dt = np.diff(rec.t)
        if (rec.n_samples != n_out or dt.size == 0
                or np.max(np.abs(dt * spec.rate_hz - 1.0)) > 1e-6):
            return None, ("not modelled: the recording is not the filter's output as it was "
                          "(sliced, decimated or concatenated)")
        if not (0 < spec.cutoff_hz < spec.rate_hz / 2 and spec.order >= 1 and spec.trim >= 0
                and rec.n_samples >= _EXTRAPOLATION_SAMPLES):
            return None, "not modelled: filter metadata out of range"
        return spec, "modelled"

    def apply(self, y: np.ndarray) -> np.ndarray:
        """The filter's output for a model signal ``y`` (N + 2·trim, ...) on the data samples."""
        from .synth import lowpass_samples

        out = lowpass_samples(y, self.rate_hz, self.cutoff_hz, self.order)
        return out[self.trim:out.shape[0] - self.trim]


def _extrapolate(a: np.ndarray, m: int, k: int = _EXTRAPOLATION_SAMPLES) -> np.ndarray:
    """``a`` (N, 2) extended by ``m`` samples per end (quadratic least squares on ``k``)."""
    if m == 0:
        return a
    s = np.arange(k, dtype=float)
    V = np.stack([np.ones(k), s, s**2], axis=1)
    head = np.linalg.lstsq(V, a[:k], rcond=None)[0]
    tail = np.linalg.lstsq(V, a[-k:], rcond=None)[0]
    sh = np.arange(-m, 0, dtype=float)
    st = np.arange(k, k + m, dtype=float)
    return np.concatenate([np.stack([np.ones(m), sh, sh**2], 1) @ head, a,
                           np.stack([np.ones(m), st, st**2], 1) @ tail])


@dataclass(frozen=True, eq=False)
class PhysicalFitReport:
    """Outcome of :func:`fit_physical`.

    Attributes:
        params: Fitted ``x`` (19,) with identity reference rotations (``φ_k = log3(R_Sk)``).
        std_errors: Standard errors of ``x`` (same units; ``inf`` in undetermined directions).
        param_verdicts: Per parameter ``identifiable``/``weak``/``unidentifiable`` (standard
            error below 5 % / 50 % / above 50 % of :data:`REFERENCE_SCALES`), ``fixed`` for a
            ``c_a`` held at a bound.
        cost: Final LM cost ``½ Σ r²`` (weighted residuals).
        rms_theta: RMS of the Euler-angle residuals [rad].
        rms_d: RMS of the displacement residuals [m].
        status: ``least_squares`` status (> 0 converged).
        message: ``least_squares`` message.
        nfev: Residual evaluations of the winning run.
        scaled_condition_number: Condition number of the reduced Jacobian of the data and
            gauge rows (prior rows left out) after scaling each column by its reference scale.
            Above 1e10 the fit is ``unidentifiable`` without the prior and
            ``poorly_conditioned`` with it (the prior then fixes the undetermined directions).
        verdict: ``identifiable``, ``poorly_conditioned`` or ``unidentifiable``.
        reasons: Why the verdict is not ``identifiable``.
        c_a_bound: ``None``, or the bound (0 or 1) at which ``c_a`` was held.
        c_a_start: Initial ``c_a`` of the winning run.
        n_samples: Samples used.
        elapsed_s: Wall time [s].
        gauge: The gauge convention (:data:`GAUGE`).
        filter_model: ``none`` (unfiltered data or ``filter_model`` off), ``modelled (k
            corrections)``, or ``not modelled: ...`` (filtered data whose filter could not be
            modelled, with the reason).
    """

    params: np.ndarray
    std_errors: np.ndarray
    param_verdicts: tuple[str, ...]
    cost: float
    rms_theta: float
    rms_d: float
    status: int
    message: str
    nfev: int
    scaled_condition_number: float
    verdict: str
    reasons: tuple[str, ...]
    c_a_bound: float | None
    c_a_start: float
    n_samples: int
    elapsed_s: float = 0.0
    gauge: str = GAUGE
    filter_model: str = "none"

    @property
    def success(self) -> bool:
        """Finite cost and not unidentifiable."""
        return math.isfinite(self.cost) and self.verdict != "unidentifiable"

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict (non-finite numbers as strings)."""
        return {
            "param_names": list(PARAM_NAMES), "params": [float(v) for v in self.params],
            "std_errors": [_num(v) for v in self.std_errors],
            "param_verdicts": list(self.param_verdicts), "cost": _num(self.cost),
            "rms_theta_rad": _num(self.rms_theta), "rms_d_m": _num(self.rms_d),
            "status": self.status, "message": self.message, "nfev": self.nfev,
            "scaled_condition_number": _num(self.scaled_condition_number),
            "verdict": self.verdict, "reasons": list(self.reasons),
            "c_a_bound": self.c_a_bound, "c_a_start": self.c_a_start,
            "n_samples": self.n_samples, "elapsed_s": self.elapsed_s, "gauge": self.gauge,
            "filter_model": self.filter_model}

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> PhysicalFitReport:
        """Inverse of :meth:`to_dict`.

        Raises:
            KeyError, ValueError, TypeError: malformed entries.
        """
        params = np.array(d["params"], dtype=float)
        se = np.array([float(v) for v in d["std_errors"]], dtype=float)
        if params.shape != (N_PARAMS,) or se.shape != (N_PARAMS,):
            raise ValueError(f"expected {N_PARAMS} parameters, got {params.shape}")
        return cls(params=params, std_errors=se, param_verdicts=tuple(d["param_verdicts"]),
                   cost=float(d["cost"]), rms_theta=float(d["rms_theta_rad"]),
                   rms_d=float(d["rms_d_m"]), status=int(d["status"]),
                   message=str(d["message"]), nfev=int(d["nfev"]),
                   scaled_condition_number=float(d["scaled_condition_number"]),
                   verdict=str(d["verdict"]), reasons=tuple(d["reasons"]),
                   c_a_bound=None if d["c_a_bound"] is None else float(d["c_a_bound"]),
                   c_a_start=float(d["c_a_start"]), n_samples=int(d["n_samples"]),
                   elapsed_s=float(d.get("elapsed_s", 0.0)), gauge=str(d.get("gauge", GAUGE)),
                   filter_model=str(d.get("filter_model", "none")))


def _num(x: float) -> float | str:
    x = float(x)
    return x if math.isfinite(x) else str(x)


class _Problem:
    """The variable-projection least-squares problem over ``x`` (or ``x`` without ``c_a``)."""

    def __init__(self, theta: np.ndarray, d_w: np.ndarray, settings: PhysicalFitSettings,
                 c_fixed: float | None) -> None:
        self.meas = np.concatenate([theta, d_w], axis=-1)
        self.w = np.array([1.0 / settings.sigma_theta] * 3 + [1.0 / settings.sigma_d] * 3)
        self.R_ref = (np.eye(3), np.eye(3), np.eye(3))
        self.c_fixed = c_fixed
        self.a = np.stack([theta[:, 2], theta[:, 0]], axis=-1)  # warm start of θ_a*
        n = theta.shape[0]
        self.gauge_w = math.sqrt(n) / settings.sigma_theta
        self.prior = settings.prior
        self.x_prior: np.ndarray | None = None
        self._key: bytes | None = None
        self._cache: tuple[np.ndarray, np.ndarray] | None = None

    def full(self, z: np.ndarray) -> np.ndarray:
        return z if self.c_fixed is None else np.concatenate([[self.c_fixed], z])

    def _residual(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        e = y - self.meas
        e[:, :3] = _wrap(e[:, :3])
        return e * self.w

    def solve_latent(self, x: np.ndarray,
                     terms: tuple[tuple[np.ndarray, np.ndarray, np.ndarray], np.ndarray]
                     | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Inner Gauss-Newton: every ``θ_a*,i`` for ``x``; returns ``(r, J_x, J_a)`` weighted
        (``terms``: :func:`_rotation_terms` of ``x``, if already computed)."""
        a = self.a.copy()
        terms = terms or _rotation_terms(x, self.R_ref)
        rots = terms[0]
        for _ in range(_INNER_MAX_ITER):
            y, Ja = _latent_jacobian(x, rots, a)
            r = self._residual(x, y)
            Ja = Ja * self.w[:, None]
            JaT = np.swapaxes(Ja, -1, -2)
            step = -_solve_2x2(JaT @ Ja, JaT @ r[..., None])[..., 0]
            big = np.max(np.abs(step), axis=-1, keepdims=True)
            step = np.where(big > 0.2, step * 0.2 / np.maximum(big, 1e-300), step)
            a = a + step
            if not np.all(np.isfinite(a)):
                raise IdentificationError("physical fit: the latent wrist poses diverged")
            if np.max(np.abs(step)) < _INNER_TOL:
                break
        y, Jx, Ja, _ = _pose_jacobians(x, *terms, a)
        self.a = a
        return self._residual(x, y), Jx * self.w[:, None], Ja * self.w[:, None]

    def evaluate(self, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        key = z.tobytes()
        if self._key == key and self._cache is not None:
            return self._cache
        x = self.full(z)
        terms = _rotation_terms(x, self.R_ref)
        r, Jx, Ja = self.solve_latent(x, terms)
        JaT = np.swapaxes(Ja, -1, -2)
        g, G = _gauge_rows(x, self.R_ref, terms)
        # data, gauge and prior rows written into one array (no concatenation copies)
        m = 6 * r.shape[0]
        x_prior = self.x_prior if self.prior else None
        res = np.empty(m + 2 + (0 if x_prior is None else N_PARAMS))
        J = np.empty((res.size, N_PARAMS))
        res[:m] = r.reshape(-1)
        np.subtract(Jx, Ja @ _solve_2x2(JaT @ Ja, JaT @ Jx), out=J[:m].reshape(Jx.shape))
        res[m:m + 2] = self.gauge_w * g
        J[m:m + 2] = self.gauge_w * G
        if x_prior is not None:
            res[m + 2:] = (x - x_prior) / PRIOR_SIGMAS
            J[m + 2:] = np.diag(1.0 / PRIOR_SIGMAS)
        if self.c_fixed is not None:
            J = J[:, 1:]
        self._key, self._cache = key, (res, J)
        return res, J

    def fun(self, z: np.ndarray) -> np.ndarray:
        return self.evaluate(z)[0]

    def jac(self, z: np.ndarray) -> np.ndarray:
        return self.evaluate(z)[1]


def _check(theta: np.ndarray, d_w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    th = np.asarray(theta, dtype=float)
    d = np.asarray(d_w, dtype=float)
    if th.ndim != 2 or th.shape[1] != 3 or d.shape != th.shape:
        raise DataError(f"physical fit: Θ and d_w must have shape (N, 3), got {th.shape} and "
                        f"{d.shape}")
    bad = np.flatnonzero(~(np.isfinite(th).all(axis=1) & np.isfinite(d).all(axis=1)))
    if bad.size:
        raise DataError(f"physical fit: sample {int(bad[0])} is not finite ({bad.size} "
                        "non-finite samples); remove or interpolate them first")
    need = 5 * N_PARAMS
    if th.shape[0] < need:
        raise DataError(f"physical fit: too few samples ({th.shape[0]}); need at least {need}")
    return th, d


def _run(theta: np.ndarray, d_w: np.ndarray, settings: PhysicalFitSettings, x0: np.ndarray,
         c_fixed: float | None, x_prior: np.ndarray) -> tuple[Any, _Problem]:
    prob = _Problem(theta, d_w, settings, c_fixed)
    prob.x_prior = x_prior
    z0 = x0 if c_fixed is None else x0[1:]
    lm = settings.lm
    from scipy.optimize import least_squares  # ~1.3 s to import: only when fitting

    res = least_squares(prob.fun, z0, jac=prob.jac, method="lm", x_scale="jac",
                        ftol=lm.ftol, xtol=lm.xtol, gtol=lm.gtol, max_nfev=lm.max_nfev)
    prob.evaluate(res.x)  # leave the latent poses at the solution
    return res, prob


def _fit_starts(th: np.ndarray, d: np.ndarray, settings: PhysicalFitSettings,
                starts: list[tuple[np.ndarray, float]], x_prior: np.ndarray
                ) -> tuple[Any, _Problem, np.ndarray, float | None, float]:
    """Best LM run over ``starts`` (``(x0, c_a start)``), refitted at a crossed ``c_a`` bound.

    Returns:
        ``(res, prob, x, c_bound, c_start)``.
    """
    best: tuple[Any, _Problem, float] | None = None
    for x0, c0 in starts:
        try:
            res, prob = _run(th, d, settings, x0, None, x_prior)
        except (IdentificationError, np.linalg.LinAlgError):
            continue
        if np.all(np.isfinite(res.x)) and (best is None or res.cost < best[0].cost):
            best = (res, prob, float(c0))
    if best is None:
        raise IdentificationError("physical fit: no start converged to finite parameters")
    res, prob, c_start = best
    x = prob.full(res.x)
    c_bound: float | None = None
    if not 0.0 <= x[0] <= 1.0:
        c_bound = 0.0 if x[0] < 0.0 else 1.0
        x0 = x.copy()
        x0[0] = c_bound
        res, prob = _run(th, d, settings, x0, c_bound, x_prior)
        x = prob.full(res.x)
    return res, prob, x, c_bound, c_start


def fit_physical(theta: np.ndarray, d_w: np.ndarray, settings: PhysicalFitSettings | None = None,
                 base: WristParams | None = None, lowpass: LowpassModel | None = None
                 ) -> tuple[WristParams, PhysicalFitReport]:
    """Fit the Eq. 31-33 parameters to measured poses (LM, analytic Jacobian, see module doc).

    With ``lowpass`` (and ``settings.filter_model``) the samples are taken as the output of
    that filter: after the plain fit, each of ``settings.filter_iterations`` corrections
    replaces the data by ``data + ŷ - L(ŷ)``, with ``ŷ`` the fitted model's poses at its latent
    poses (extended over the trimmed samples) and ``L`` the filter, and refits from the
    previous estimate; at the fixed point ``L(ŷ) = data`` up to the residual, i.e. the model is
    fitted through the filter. The correction is computed from the model's smooth signal, so
    the noise reaches the fit as before; the weights stay ``sigma_theta``, ``sigma_d`` (the
    low-pass keeps the in-band noise, which is what limits the parameters).

    Args:
        theta: ``(N, 3)`` Euler angles [rad].
        d_w: ``(N, 3)`` displacements [m].
        settings: Weights, starts and LM settings.
        base: Initial ``d_S`` (default: the Eq. 32 wrist) and the joint ranges of the result;
            the initial rotations are identities.
        lowpass: The filter that produced the samples (``None``: raw samples).

    Returns:
        ``(wrist, report)``: the fitted :class:`WristParams` in the fit's gauge and the report.

    Raises:
        DataError: wrong shapes, non-finite samples or too few samples.
        IdentificationError: no start converged to finite parameters.
    """
    settings = settings or PhysicalFitSettings()
    th, d = _check(theta, d_w)
    base = base or WristParams()
    t0 = time.perf_counter()
    x_prior = pack_params(dataclasses.replace(base, c_a=0.5, R_S1=np.eye(3), R_S2=np.eye(3),
                                              R_S3=np.eye(3)))
    starts = [(pack_params(dataclasses.replace(base, c_a=float(c0), R_S1=np.eye(3),
                                               R_S2=np.eye(3), R_S3=np.eye(3))), float(c0))
              for c0 in settings.c_a_starts]
    res, prob, x, c_bound, c_start = _fit_starts(th, d, settings, starts, x_prior)
    filter_note = "none"
    if lowpass is not None and settings.filter_model:
        n, m = th.shape[0], lowpass.trim
        done = 0
        for _ in range(settings.filter_iterations):
            y_th, y_d = pose_model(x, _extrapolate(prob.a, m))
            th_c = th + y_th[m:m + n] - lowpass.apply(y_th)
            d_c = d + y_d[m:m + n] - lowpass.apply(y_d)
            x_old = x
            res, prob, x, c_bound, _ = _fit_starts(th_c, d_c, settings,
                                                   [(x_old, float(x_old[0]))], x_prior)
            done += 1
            if np.max(np.abs(x - x_old) / REFERENCE_SCALES) < 1e-6:
                break
        filter_note = f"modelled ({done} corrections)"
    report = _report(prob, res, x, c_bound, c_start, th.shape[0], time.perf_counter() - t0,
                     _excitation_reasons(th), filter_note)
    return unpack_params(x, base), report


def _report(prob: _Problem, res: Any, x: np.ndarray, c_bound: float | None, c_start: float,
            n: int, elapsed: float, excitation_reasons: list[str], filter_model: str = "none",
            direct_svd: bool = False) -> PhysicalFitReport:
    """The fit report: standard errors and the scaled condition number from the SVD of the
    reference-scaled Jacobian.

    The singular values and right singular vectors are those of the triangular factor of the
    tall Jacobian (:func:`~.fit._r_factor`, batched small QRs): the same numbers as the SVD of
    the ``(6N + 2 [+ 19]) × 19`` matrix itself (to rounding, ~1e-12 relative), without its
    multi-threaded BLAS calls, which on a loaded 2-core machine cost 10-100 ms a report.
    ``direct_svd`` takes the SVD of the tall matrix (the former route, kept for the test that
    compares both).
    """
    r, J = prob.evaluate(prob.full(res.x)[1:] if c_bound is not None else res.x)
    r_data = r[:6 * n].reshape(n, 6)
    n_free = N_PARAMS - (1 if c_bound is not None else 0)
    free = np.arange(N_PARAMS)[1:] if c_bound is not None else np.arange(N_PARAMS)
    scales = REFERENCE_SCALES[free]
    Js = J * scales
    n_rows = 6 * n + 2  # data and gauge rows; the prior rows (a regulariser) are left out
    if direct_svd:
        s_data = np.linalg.svd(Js[:n_rows], compute_uv=False)
        _, s, Vt = np.linalg.svd(Js, full_matrices=False)
    else:
        s_data = np.linalg.svd(_r_factor(Js[:n_rows]), compute_uv=False)
        _, s, Vt = np.linalg.svd(_r_factor(Js))
    scond = float(s_data[0] / s_data[-1]) if s_data[-1] > 0 else math.inf
    dof = max(6 * n - 2 * n - (n_free - 2), 1)
    sigma2 = float(np.sum(r_data**2)) / dof
    keep = s > s[0] / COND_UNIDENTIFIABLE
    var = (Vt[keep].T ** 2) @ (1.0 / s[keep] ** 2) * sigma2
    in_null = np.any(np.abs(Vt[~keep]) > 1e-8, axis=0)
    se_free = np.where(in_null, np.inf, np.sqrt(var) * scales)
    se = np.zeros(N_PARAMS)
    se[free] = se_free
    verdicts = []
    for k in range(N_PARAMS):
        if c_bound is not None and k == 0:
            verdicts.append("fixed")
            continue
        f = se[k] / REFERENCE_SCALES[k]
        verdicts.append("identifiable" if f < IDENTIFIABLE_FRACTION else
                        "weak" if f < WEAK_FRACTION else "unidentifiable")
    reasons: list[str] = list(excitation_reasons)
    verdict = "identifiable"
    if reasons:
        verdict = "unidentifiable"
    elif not (math.isfinite(float(res.cost)) and np.all(np.isfinite(x))):
        reasons.append("non-finite cost or parameters")
        verdict = "unidentifiable"
    elif scond >= COND_UNIDENTIFIABLE and not prob.prior:
        reasons.append(f"reduced Jacobian rank-deficient (scaled condition number {scond:.3g}); "
                       + ("c_a at a bound adds exact symmetries (see the module doc)"
                          if c_bound is not None else "the wrist must move in both FE and RUD"))
        verdict = "unidentifiable"
    else:
        if scond >= COND_UNIDENTIFIABLE:  # with the prior: the regularised problem is posed
            reasons.append(f"the data alone do not determine every parameter (scaled condition "
                           f"number {scond:.3g}, c_a near 0 or 1 adds symmetries); the Sec. 6.1 "
                           "prior fixes them, predictions are unaffected")
            verdict = "poorly_conditioned"
        elif scond >= COND_POOR:
            reasons.append(f"scaled condition number {scond:.3g} >= {COND_POOR:g}")
            verdict = "poorly_conditioned"
        if res.status <= 0:
            reasons.append(f"LM stopped at the evaluation limit ({res.nfev} evaluations)")
            verdict = "poorly_conditioned"
        weak = [PARAM_NAMES[k] for k, v in enumerate(verdicts) if v in ("weak", "unidentifiable")]
        if weak:
            reasons.append("weakly determined parameters (standard error >= "
                           f"{IDENTIFIABLE_FRACTION:.0%} of the Sec. 6.1 range): "
                           + ", ".join(weak) + (" (c_a near 0 or 1 adds symmetries)"
                                                if x[0] < 0.1 or x[0] > 0.9 else ""))
    if c_bound is not None:
        reasons.append(f"c_a left [0, 1]; refitted with c_a fixed at {c_bound:g}")
    w = prob.w
    return PhysicalFitReport(
        params=x, std_errors=se, param_verdicts=tuple(verdicts), cost=float(res.cost),
        rms_theta=float(np.sqrt(np.mean((r_data[:, :3] / w[:3]) ** 2))),
        rms_d=float(np.sqrt(np.mean((r_data[:, 3:] / w[3:]) ** 2))), status=int(res.status),
        message=str(res.message), nfev=int(res.nfev), scaled_condition_number=scond,
        verdict=verdict, reasons=tuple(reasons), c_a_bound=c_bound, c_a_start=c_start,
        n_samples=n, elapsed_s=elapsed, filter_model=filter_model)


# --------------------------------------------------------------------------------------------
# The fitted model
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class PhysicalWristModel:
    """A fitted (or given) physical wrist and what the controllers need from it (Eq. 37-38).

    Attributes:
        wrist: The wrist parameters (in the fit's gauge).
        report: The fit report (``None`` for a wrist that was not fitted).
        meta: JSON-able metadata (recording, model choice).
    """

    wrist: WristParams
    report: PhysicalFitReport | None = None
    meta: Mapping[str, Any] = field(default_factory=dict)

    kind = MODEL_KIND

    @property
    def success(self) -> bool:
        """The fit is not unidentifiable (a given wrist is a success)."""
        return self.report is None or self.report.success

    @property
    def verdict(self) -> str:
        """Verdict of the fit (``identifiable`` for a given wrist)."""
        return "identifiable" if self.report is None else self.report.verdict

    def problems(self) -> list[str]:
        """Why the verdict is not ``identifiable``."""
        return [] if self.report is None else list(self.report.reasons)

    # -- charts -------------------------------------------------------------------------------
    def chart_inverse(self, theta: np.ndarray, a0: np.ndarray | None = None) -> np.ndarray:
        """Model poses ``θ_a*`` whose Euler ``θz, θx`` equal those of ``theta`` (..., 2) [rad].

        Raises:
            IdentificationError: a pose the model cannot reach.
        """
        th = np.asarray(theta, dtype=float)
        flat = th.reshape(-1, 3)
        target = np.stack([flat[:, 2], flat[:, 0]], axis=-1)
        start = target if a0 is None else np.asarray(a0, float).reshape(-1, 2)
        return _chart_newton(self.wrist, target, start).reshape(*th.shape[:-1], 2)

    def wrist_jacobian_euler(self, theta: np.ndarray) -> np.ndarray:
        """``Ĵ_w`` (..., 6, 2): LOCAL twist of A2 per ``θ_a = [θz, θx]`` at measured ``Θ``."""
        from .jacobian import true_wrist_jacobian_euler

        th = np.asarray(theta, dtype=float)
        a = self.chart_inverse(th).reshape(-1, 2)
        return true_wrist_jacobian_euler(self.wrist, a).reshape(*th.shape[:-1], 6, 2)

    def input_jacobian(self, exo: ExoParams, theta: np.ndarray, theta_e: np.ndarray
                       ) -> np.ndarray:
        """``Ĵ_eps_u`` (..., 2, 2) at measured ``Θ`` and encoder angles ``θ_e`` (Eq. 11, 37).

        Raises:
            ClosureError: where the exoskeleton Jacobian is singular.
        """
        from ..kinematics import input_jacobian

        return input_jacobian(exo, np.asarray(theta_e, float), self.wrist_jacobian_euler(theta))

    # -- predictions in the regression's interface ------------------------------------------
    def _rates(self, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        th = np.asarray(theta, dtype=float)
        a = self.chart_inverse(th)
        from .jacobian import euler_chart

        # one pass down the chain (it was four: C, J_w, R_w, and C's own); ∂Θ/∂θ_a* is the
        # E(Θ)^{-1} J_ω that C keeps two rows of
        R, th_m, Jw, dTheta_a, C = euler_chart(self.wrist, a)
        Cinv = np.linalg.inv(C)
        dTheta = dTheta_a @ Cinv
        dd = R @ Jw[..., :3, :] @ Cinv  # ḋ_w per [θ̇z, θ̇x] in A1
        return dTheta, dd, th_m

    def J_F_theta(self, theta: np.ndarray) -> np.ndarray:
        """``θ̇_y = J_F,Θ [θ̇z, θ̇x]`` on the model surface (the analogue of Eq. 38), (..., 2)."""
        return self._rates(theta)[0][..., 1, :]

    def predict_theta_y_dot(self, theta: np.ndarray, theta_dot: np.ndarray) -> np.ndarray:
        """``θ̇_y`` from ``[θ̇z, θ̇x]`` (its θ̇_y is ignored) [rad/s]."""
        td = np.asarray(theta_dot, float)
        J = self.J_F_theta(theta)
        return J[..., 0] * td[..., 2] + J[..., 1] * td[..., 0]

    def predict_d_w_dot(self, theta: np.ndarray, theta_dot: np.ndarray) -> np.ndarray:
        """``ḋ_w`` [m/s] from ``[θ̇z, θ̇x]`` (the model moves on a 2-D surface)."""
        td = np.asarray(theta_dot, float)
        dd = self._rates(theta)[1]
        return np.einsum("...ij,...j->...i", dd, np.stack([td[..., 2], td[..., 0]], axis=-1))

    def predict_pose(self, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Model ``(Θ, d_w)`` at the measured ``θz, θx`` (θ_y predicted) [rad, m]."""
        a = self.chart_inverse(theta)
        R, d = wrist_transform(self.wrist, a)
        return euler_zyx_from_matrix(R), d

    # -- serialisation ----------------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict; ``"model": "physical"`` tells it from the regression."""
        return {"format": MODEL_FORMAT, "version": MODEL_VERSION, "model": MODEL_KIND,
                "wrist": wrist_to_dict(self.wrist),
                "fit": None if self.report is None else self.report.to_dict(),
                "success": self.success, "verdict": self.verdict, "meta": dict(self.meta)}

    @classmethod
    def from_dict(cls, d: Mapping[str, Any], source: str = "<model>") -> PhysicalWristModel:
        """Inverse of :meth:`to_dict`.

        Raises:
            DataError: not a physical model of this format, or malformed entries.
        """
        if not isinstance(d, Mapping) or d.get("format") != MODEL_FORMAT:
            raise DataError(f"{source}: not a {MODEL_FORMAT!r} file")
        if d.get("version") != MODEL_VERSION:
            raise DataError(f"{source}: model version {d.get('version')!r} is not supported")
        if d.get("model") != MODEL_KIND:
            raise DataError(f"{source}: model kind {d.get('model')!r} is not {MODEL_KIND!r}")
        if "wrist" not in d:
            raise DataError(f"{source}: missing entry 'wrist'")
        wrist = wrist_from_dict(d["wrist"], where=f"{source}: wrist")
        rep = None
        if d.get("fit") is not None:
            try:
                rep = PhysicalFitReport.from_dict(d["fit"])
            except (KeyError, TypeError, ValueError) as exc:
                raise DataError(f"{source}: fit: malformed report: {exc}") from exc
        meta = d.get("meta", {})
        if not isinstance(meta, Mapping):
            raise DataError(f"{source}: meta must be an object")
        return cls(wrist=wrist, report=rep, meta=dict(meta))


@dataclass(frozen=True, eq=False)
class PhysicalFit:
    """A result of :func:`fit_physical` without a filter model, with what it was fitted on, so
    that a later fit of the same samples with the same settings can take it instead of
    repeating it (:func:`fit_physical_recording`'s ``previous``)."""

    wrist: WristParams
    """The fitted wrist."""
    report: PhysicalFitReport
    """Its report."""
    settings: PhysicalFitSettings
    """The settings of the fit."""
    theta: np.ndarray
    """The fitted Euler angles (N, 3) [rad]."""
    d_w: np.ndarray
    """The fitted displacements (N, 3) [m]."""

    @classmethod
    def run(cls, theta: np.ndarray, d_w: np.ndarray,
            settings: PhysicalFitSettings | None = None) -> PhysicalFit:
        """``fit_physical(theta, d_w, settings)`` (raw samples, default ``base``), kept."""
        settings = settings or PhysicalFitSettings()
        wrist, rep = fit_physical(theta, d_w, settings)
        return cls(wrist, rep, settings, np.array(theta, float), np.array(d_w, float))

    def matches(self, theta: np.ndarray, d_w: np.ndarray, settings: PhysicalFitSettings
                ) -> bool:
        """Whether this is the fit of ``theta``, ``d_w`` (bitwise the same samples) with
        ``settings`` (equal settings, ``filter_model`` included; the caller takes it only
        when no filter is modelled)."""
        return (self.settings == settings
                and np.array_equal(self.theta, np.asarray(theta, float))
                and np.array_equal(self.d_w, np.asarray(d_w, float)))


def fit_physical_recording(rec: Recording, settings: PhysicalFitSettings | None = None,
                           strict: bool = True, previous: PhysicalFit | None = None
                           ) -> PhysicalWristModel:
    """:func:`fit_physical` on a recording, as a :class:`PhysicalWristModel`.

    A recording low-passed by :func:`~.synth.lowpass` (metadata ``lowpass_hz`` ...) is fitted
    through its filter (:class:`LowpassModel`, ``settings.filter_model``); the report's
    ``filter_model`` says whether it was.

    Args:
        rec: The recording.
        settings: Fit settings.
        strict: Raise on a failed fit.
        previous: A fit made before (not the Sec. 6.1 prior of ``settings.prior``); taken
            instead of fitting again when it is the fit of this recording's samples with these
            settings and no filter model is used
            (:meth:`PhysicalFit.matches`; the same numbers, only ``elapsed_s`` is the first
            fit's), otherwise ignored.

    Raises:
        DataError: invalid data.
        IdentificationError: with ``strict``, a fit that is not a success.
    """
    settings = settings or PhysicalFitSettings()
    spec, why = LowpassModel.from_recording(rec) if settings.filter_model else (None, "none")
    if spec is None and previous is not None and previous.matches(rec.theta, rec.d_w, settings):
        wrist, rep = previous.wrist, previous.report
    else:
        wrist, rep = fit_physical(rec.theta, rec.d_w, settings, lowpass=spec)
    if spec is None and why != "none":
        rep = dataclasses.replace(rep, filter_model=why)
    model = PhysicalWristModel(wrist=wrist, report=rep,
                               meta={"recording": rec.source, "n_samples": rec.n_samples,
                                     "recording_meta": dict(rec.meta)})
    if strict and not model.success:
        raise IdentificationError(f"{rec.source}: physical wrist identification failed: "
                                  + "; ".join(model.problems()))
    return model


def save_physical(model: PhysicalWristModel, path: str | Path) -> Path:
    """Write the model as JSON, atomically.

    Raises:
        OutputError: the path cannot be written.
    """
    return write_json(path, model.to_dict(), exact=True)


def rotation_error_deg(R_a: np.ndarray, R_b: np.ndarray) -> float:
    """Angle of ``R_aᵀ R_b`` [deg]."""
    return math.degrees(float(np.linalg.norm(log3(np.asarray(R_a).T @ np.asarray(R_b)))))
