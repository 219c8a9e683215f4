"""Regression models of the wrist kinematics (paper Sec. 4.2, Eq. 35-45, 57).

Two independent regressions identify the wrist from measured poses only:

* the translational model ``F_d(Θ, p_d) = d_w`` (Eq. 35), built as Eq. 39
  ``F_d = F_d,1 + c_d,2 F_d,2 + c_d,3 F_d,3`` with

  - ``F_d,1 = p_d,1 + R_Θ(Θ) p_d,2`` (Eq. 40, a ball / universal joint),
  - ``F_d,2 = P_d,3 sin(Θ) + P_d,4 cos(Θ)``,
  - ``F_d,3 = P_d,5 Θ + P_d,6 (Θ ⋆ Θ)`` (``⋆`` the element-wise product),

  ``P_d,i`` full 3×3 matrices. The model is affine in ``p_d`` (a single optimum).

* the rotational constraint ``F_Θ(Θ, p_Θ) = 0`` (Eq. 36), built as Eq. 39
  ``F_Θ = F_Θ,1 + c_Θ,2 F_Θ,2 + c_Θ,3 F_Θ,3 + c_Θ,4 F_Θ,4`` where, with
  ``R_Φ(Φ) = R_p(p_Θ,1)^T R_Θ`` (Eq. 42) and ``ξ_Φ = (w, x, y, z)`` the scalar-first unit
  quaternion of ``R_Φ``:

  - ``F_Θ,1 = Re([0 0 1 0] ⊗ ξ_Φ) = -ξ_Φ,y`` (Eq. 41: the rotation axis of ``ξ_Φ`` lies in the
    x-z plane of the preset frame ``R_p``),
  - ``F_Θ,2 = p_Θ,2^T [sin(φx/2) sin(φz/2), cos(φx/2) cos(φz/2)]`` (Eq. 44),
  - ``F_Θ,3 = p_Θ,3^T [sin²(φx/4) sin(φz/2), sin²(φx/4) cos(φz/2)]``,
  - ``F_Θ,4 = p_Θ,4^T [sin²(φz/4) sin(φx/2), sin²(φz/4) cos(φx/2)]``.

  ``Φ = [φx, φy, φz]`` are the intrinsic z-y-x Euler angles of ``R_Φ``; ``p_Θ,1`` is the rotation
  vector [rad] of ``R_p = Exp(p_Θ,1)``. With ``p_Θ,1 = 0`` and ``c_Θ,2 p_Θ,2 = [1, 0]`` the
  constraint is Eq. 43 with ``c_b = 1``, i.e. exactly ``φy = 0``: the RUD-FE wrist.

  Project extension (off by default, not in the paper): ``c_q F_Θ,q`` with
  ``F_Θ,q = p_q ξ_Φ,x ξ_Φ,z / ξ_Φ,w``. A z-x sequence satisfies ``ξ_y = ξ_x ξ_z / ξ_w`` and an
  x-z sequence ``ξ_y = -ξ_x ξ_z / ξ_w`` exactly, so this single term makes both the RUD-FE and the
  FE-RUD wrist (``c_a`` = 0 or 1, ``R_S`` = I) exactly representable. Eq. 44 represents the FE-RUD
  wrist only approximately (about 3e-3 in ``ξ_y`` over the Sec. 6.1 range).

The bound penalty of Eq. 45, ``F_Θ,C = Σ sinh¹⁰(p_Θ ⋆ c_C)``, enters the least-squares problem as
the extra residuals ``sinh⁵(c_C,j p_Θ,j)`` (their squares sum to Eq. 45).

Every function is batched over the leading axes of ``Θ`` (``(..., 3)``, [θx, θy, θz] in rad,
intrinsic z-y-x, ``R_Θ = R_z R_y R_x``) and has an exact analytic Jacobian with respect to its
parameters and to ``Θ``. For a control loop, :meth:`TranslationModel.single_pose` and
:meth:`ConstraintModel.single_pose` evaluate ``J_F,d`` and ``J_F,Θ`` of fixed parameters at one
pose on Python floats (for one pose numpy's per-call overhead dominates); they share the
equation kernels below with the batched methods, and a test pins both paths together.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np

from ..exceptions import IdentificationError, ParameterError
from ..references import PAPER_C_D, PAPER_C_THETA
from ..rotations import (
    Mat3,
    euler_zyx_from_matrix,
    euler_zyx_rate_matrix,
    exp3,
    hat,
    matrix_from_euler_zyx,
    right_jacobian,
    zyx_angles,
    zyx_matrix,
    zyx_rate_matrix,
)

__all__ = [
    "PAPER_C_D",
    "PAPER_C_THETA",
    "ConstraintModel",
    "ConstraintPose",
    "TranslationModel",
    "TranslationPose",
    "zyx_matrix",
    "zyx_rate_matrix",
]

def _check_weight(name: str, value: Any) -> float:
    try:
        c = float(value)
    except (TypeError, ValueError) as exc:
        raise ParameterError(name, f"expected a number, got {value!r}") from exc
    if not (math.isfinite(c) and 0.0 <= c <= 1.0):
        raise ParameterError(name, f"scaling constants of Eq. 39 lie in [0, 1], got {c}")
    return c


def _check_type(d: Any, expected: str) -> None:
    """A model description (``to_dict``) must be a mapping of type ``expected``."""
    if not isinstance(d, dict):
        raise ParameterError(f"{expected}.model", f"expected an object, got {type(d).__name__}")
    if d.get("type", expected) != expected:
        raise ParameterError(f"{expected}.model.type",
                             f"expected {expected!r}, got {d.get('type')!r}")


def _theta_array(theta: np.ndarray) -> np.ndarray:
    th = np.asarray(theta, dtype=float)
    if th.shape[-1:] != (3,):
        raise IdentificationError(f"Θ must have shape (..., 3) [θx, θy, θz], got {th.shape}")
    return th


def _params_array(p: np.ndarray, n: int, name: str) -> np.ndarray:
    a = np.asarray(p, dtype=float)
    if a.shape != (n,):
        raise IdentificationError(f"{name}: expected {n} parameters, got shape {a.shape}")
    return a


_atan2, _asin, _cos, _sin, _tan, _sqrt = (math.atan2, math.asin, math.cos, math.sin, math.tan,
                                          math.sqrt)

#: ``|∂F_Θ/∂θy| <= DEGENERATE_RTOL |∇F_Θ|``: the fitted constraint does not determine θy there.
DEGENERATE_RTOL = 1e-10

# --------------------------------------------------------------------------------------------
# Scalar SO(3) helpers of the single-pose path: the twins of the batched functions live in
# tawex_pin.rotations (``zyx_matrix``, ``zyx_rate_matrix``, ``zyx_angles``; pinned to them by
# tests/identification/test_jacobian.py); the products below are this module's own.
# --------------------------------------------------------------------------------------------

_zyx_angles = zyx_angles


def _matmul3(A: Mat3, B: Mat3) -> Mat3:
    """``A B`` of row-major 3×3 entries."""
    a0, a1, a2, a3, a4, a5, a6, a7, a8 = A
    b0, b1, b2, b3, b4, b5, b6, b7, b8 = B
    return (a0 * b0 + a1 * b3 + a2 * b6, a0 * b1 + a1 * b4 + a2 * b7, a0 * b2 + a1 * b5 + a2 * b8,
            a3 * b0 + a4 * b3 + a5 * b6, a3 * b1 + a4 * b4 + a5 * b7, a3 * b2 + a4 * b5 + a5 * b8,
            a6 * b0 + a7 * b3 + a8 * b6, a6 * b1 + a7 * b4 + a8 * b7, a6 * b2 + a7 * b5 + a8 * b8)


def _tmatmul3(A: Mat3, B: Mat3) -> Mat3:
    """``A^T B`` of row-major 3×3 entries."""
    a0, a1, a2, a3, a4, a5, a6, a7, a8 = A
    return _matmul3((a0, a3, a6, a1, a4, a7, a2, a5, a8), B)


def _mat3(M: np.ndarray) -> Mat3:
    """Row-major float entries of a 3×3 array."""
    a = np.asarray(M, dtype=float)
    if a.shape != (3, 3):
        raise IdentificationError(f"expected a 3×3 matrix, got shape {a.shape}")
    v = a.ravel().tolist()
    return (v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7], v[8])


# --------------------------------------------------------------------------------------------
# Translational model F_d (Eq. 35, 39, 40)
# --------------------------------------------------------------------------------------------


def _translation_bases(c_d2: float, c_d3: float, th: Any, s: Any, c: Any, one: Any
                       ) -> list[tuple[float, Any, Any]]:
    """``(weight, basis, d basis/dΘ)`` of ``P_d,3 .. P_d,6`` (Eq. 39), for arrays or floats.

    ``th``, ``s = sin Θ``, ``c = cos Θ`` and ``one`` are ``(..., 3)`` arrays (batched) or the
    floats of one component (single pose); ``s``, ``c`` are only used when ``c_d2 > 0``.
    """
    out: list[tuple[float, Any, Any]] = []
    if c_d2 > 0:
        out += [(c_d2, s, c), (c_d2, c, -s)]
    if c_d3 > 0:
        out += [(c_d3, th, one), (c_d3, th * th, 2.0 * th)]
    return out


@dataclass(frozen=True)
class TranslationModel:
    """The translational displacement regression ``F_d(Θ, p_d) = d_w`` (Eq. 35, 39, 40).

    Parameter vector ``p_d`` (all in m): ``p_d,1`` (3), ``p_d,2`` (3), then, only for components
    with a non-zero weight, ``P_d,3``, ``P_d,4`` (if ``c_d2 > 0``) and ``P_d,5``, ``P_d,6`` (if
    ``c_d3 > 0``), each 3×3 row-major (9). A weight of 0 excludes the component and its
    parameters (Eq. 39). ``P_d,5`` is in m/rad and ``P_d,6`` in m/rad².

    Attributes:
        c_d2: Weight of ``F_d,2 = P_d,3 sin Θ + P_d,4 cos Θ`` [-], in [0, 1].
        c_d3: Weight of ``F_d,3 = P_d,5 Θ + P_d,6 (Θ ⋆ Θ)`` [-], in [0, 1].
    """

    c_d2: float = PAPER_C_D[0]
    c_d3: float = PAPER_C_D[1]

    def __post_init__(self) -> None:
        object.__setattr__(self, "c_d2", _check_weight("F_d.c_d2", self.c_d2))
        object.__setattr__(self, "c_d3", _check_weight("F_d.c_d3", self.c_d3))

    # -- layout -------------------------------------------------------------------------------
    @property
    def blocks(self) -> tuple[tuple[str, int], ...]:
        """``(name, size)`` of the parameter blocks in ``p_d``, in order."""
        b: list[tuple[str, int]] = [("p_d1", 3), ("p_d2", 3)]
        if self.c_d2 > 0:
            b += [("P_d3", 9), ("P_d4", 9)]
        if self.c_d3 > 0:
            b += [("P_d5", 9), ("P_d6", 9)]
        return tuple(b)

    @property
    def n_params(self) -> int:
        """Number of parameters of ``p_d``."""
        return sum(n for _, n in self.blocks)

    def param_names(self) -> list[str]:
        """One name per entry of ``p_d`` (``P_d3[1,2]`` is row 1, column 2)."""
        names: list[str] = []
        for blk, n in self.blocks:
            if n == 3:
                names += [f"{blk}[{i}]" for i in range(3)]
            else:
                names += [f"{blk}[{i},{j}]" for i in range(3) for j in range(3)]
        return names

    def initial_params(self) -> np.ndarray:
        """Zeros, the paper's initial guess (Sec. 6.1)."""
        return np.zeros(self.n_params)

    def reference_scales(self) -> np.ndarray:
        """Reference magnitude of each parameter, for the identifiability diagnostics.

        1 m for ``p_d,1``, ``p_d,2``; ``1/c`` for an entry of a block weighted by ``c`` (the
        weighted coefficient ``c P`` then has the scale 1 m, 1 m/rad or 1 m/rad²).
        """
        sc: list[float] = []
        for blk, n in self.blocks:
            w = 1.0 if blk in ("p_d1", "p_d2") else (self.c_d2 if blk in ("P_d3", "P_d4")
                                                      else self.c_d3)
            sc += [1.0 / w] * n
        return np.array(sc)

    def split(self, p_d: np.ndarray) -> dict[str, np.ndarray]:
        """The parameter blocks of ``p_d`` (3-vectors or 3×3 matrices)."""
        p = _params_array(p_d, self.n_params, "p_d")
        out: dict[str, np.ndarray] = {}
        k = 0
        for blk, n in self.blocks:
            out[blk] = p[k:k + n] if n == 3 else p[k:k + n].reshape(3, 3)
            k += n
        return out

    def _bases(self, th: np.ndarray) -> list[tuple[float, Any, Any]]:
        """``(weight, basis (...,3), d basis/dΘ diagonal (...,3))`` per 3×3 block."""
        s, c = (np.sin(th), np.cos(th)) if self.c_d2 > 0 else (None, None)
        return _translation_bases(self.c_d2, self.c_d3, th, s, c, np.ones_like(th))

    # -- evaluation ---------------------------------------------------------------------------
    def evaluate(self, theta: np.ndarray, p_d: np.ndarray) -> np.ndarray:
        """``F_d(Θ, p_d)`` (Eq. 39-40), the predicted ``d_w`` ``(..., 3)`` [m].

        Args:
            theta: ``(..., 3)`` Euler angles [θx, θy, θz] [rad].
            p_d: ``(n_params,)`` parameters.
        """
        th = _theta_array(theta)
        blk = self.split(p_d)
        R = matrix_from_euler_zyx(th)
        F = blk["p_d1"] + np.einsum("...ij,j->...i", R, blk["p_d2"])
        mats = [blk[n] for n, _ in self.blocks[2:]]
        for (w, basis, _), P in zip(self._bases(th), mats, strict=True):
            F = F + w * np.einsum("ij,...j->...i", P, basis)
        return F

    def param_jacobian(self, theta: np.ndarray, p_d: np.ndarray | None = None) -> np.ndarray:
        """``∂F_d/∂p_d``, shape ``(..., 3, n_params)`` [m per unit parameter].

        The model is affine, so the Jacobian does not depend on ``p_d`` (accepted for symmetry).
        """
        th = _theta_array(theta)
        shape = th.shape[:-1]
        R = matrix_from_euler_zyx(th)
        eye = np.broadcast_to(np.eye(3), (*shape, 3, 3))
        parts = [eye, R]
        for w, basis, _ in self._bases(th):
            # ∂F_k/∂P[k', j] = δ_kk' w basis_j
            parts.append(np.einsum("kl,...j->...klj", np.eye(3), w * basis).reshape(*shape, 3, 9))
        return np.concatenate(parts, axis=-1)

    def theta_jacobian(self, theta: np.ndarray, p_d: np.ndarray) -> np.ndarray:
        """``J_F,d = ∂F_d/∂Θ`` (Eq. 38: ``ḋ_w = J_F,d Θ̇``), shape ``(..., 3, 3)`` [m/rad].

        Uses ``∂(R_Θ p)/∂Θ = -R_Θ [p]× E(Θ)`` with ``E`` the body rate matrix (ω = E Θ̇).
        """
        th = _theta_array(theta)
        blk = self.split(p_d)
        R = matrix_from_euler_zyx(th)
        J = -R @ hat(blk["p_d2"]) @ euler_zyx_rate_matrix(th)
        mats = [blk[n] for n, _ in self.blocks[2:]]
        for (w, _, dbasis), P in zip(self._bases(th), mats, strict=True):
            J = J + w * P * dbasis[..., None, :]
        return J

    def single_pose(self, p_d: np.ndarray) -> TranslationPose:
        """``J_F,d`` of fixed parameters at one pose at a time (the real-time path).

        See :class:`TranslationPose`; it gives the numbers of :meth:`theta_jacobian`.
        """
        return TranslationPose(self, p_d)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready description of the model structure."""
        return {"type": "F_d", "c_d2": self.c_d2, "c_d3": self.c_d3}

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> TranslationModel:
        """Inverse of :meth:`to_dict`.

        Raises:
            ParameterError: a description of another model type, or invalid weights.
        """
        _check_type(d, "F_d")
        return cls(c_d2=d.get("c_d2", 0.0), c_d3=d.get("c_d3", 0.0))


class TranslationPose:
    """``J_F,d`` of one fitted ``p_d`` at one pose at a time, in scalar arithmetic.

    The same equation as :meth:`TranslationModel.theta_jacobian`
    (``J_F,d = -R_Θ [p_d,2]× E(Θ) + Σ_k c_k P_d,k diag(∂basis_k/∂Θ)``) with the per-parameter
    constants (``-[p_d,2]×``, ``c_k P_d,k``) computed once and the basis kernel shared with it,
    on Python floats. A test pins both paths to 1e-12.
    """

    __slots__ = ("_blocks", "_c_d2", "_c_d3", "_neg_hat_p2")

    def __init__(self, model: TranslationModel, p_d: np.ndarray) -> None:
        """Args:
        model: Structure of ``F_d``.
        p_d: Its ``(n_params,)`` parameters.
        """
        blk = model.split(p_d)
        self._c_d2, self._c_d3 = model.c_d2, model.c_d3
        self._neg_hat_p2 = _mat3(-hat(blk["p_d2"]))
        # weight × matrix per 3×3 block, in the order of _translation_bases
        self._blocks = tuple(_mat3(w * blk[name]) for (name, _), (w, _, _) in zip(
            model.blocks[2:], _translation_bases(model.c_d2, model.c_d3, 0.0, 0.0, 0.0, 1.0),
            strict=True))

    def theta_jacobian(self, theta: Sequence[float], sin: Sequence[float],
                       cos: Sequence[float], R: Mat3, E: Mat3) -> Mat3:
        """``J_F,d`` at one pose, row-major [m/rad].

        Args:
            theta: ``[θx, θy, θz]`` [rad].
            sin: Their sines.
            cos: Their cosines.
            R: ``R_Θ`` (:func:`zyx_matrix`).
            E: ``E(Θ)`` (:func:`zyx_rate_matrix`).
        """
        J = _matmul3(_matmul3(R, self._neg_hat_p2), E)
        if not self._blocks:
            return J
        # d basis_k/dΘ per component j: per_j[j][k] = (w, basis, dbasis)
        per_j = [_translation_bases(self._c_d2, self._c_d3, theta[j], sin[j], cos[j], 1.0)
                 for j in range(3)]
        out = list(J)
        for k, W in enumerate(self._blocks):
            db = (per_j[0][k][2], per_j[1][k][2], per_j[2][k][2])
            for i in range(9):
                out[i] += W[i] * db[i % 3]
        return (out[0], out[1], out[2], out[3], out[4], out[5], out[6], out[7], out[8])


# --------------------------------------------------------------------------------------------
# Rotational constraint model F_Θ (Eq. 36, 41-45)
# --------------------------------------------------------------------------------------------


def _quat_zyx_halves(c: Sequence[Any] | np.ndarray, s: Sequence[Any] | np.ndarray,
                     derivs: bool = True
                     ) -> tuple[tuple[Any, Any, Any, Any], tuple[tuple[Any, Any, Any], ...] | None]:
    """Scalar-first quaternion ``(w, x, y, z)`` of ``R_z R_y R_x (Φ)`` and ``∂q/∂Φ``.

    Args:
        c: ``cos(Φ/2)`` per component ``(x, y, z)``: arrays (batched) or floats (one pose).
        s: ``sin(Φ/2)`` likewise.
        derivs: Also return the derivatives.

    Returns:
        ``q`` (4 components) and, if ``derivs``, ``dq[i][j] = ∂q_i/∂φ_j``.
    """
    cx, cy, cz = c
    sx, sy, sz = s
    czcy, szsy, czsy, szcy = cz * cy, sz * sy, cz * sy, sz * cy
    w = czcy * cx + szsy * sx
    q = (w, czcy * sx - szsy * cx, czsy * cx + szcy * sx, szcy * cx - czsy * sx)
    if not derivs:
        return q, None
    # derivatives with respect to the half angles (rows w, x, y, z; columns x, y, z), × 1/2
    return q, ((0.5 * (szsy * cx - czcy * sx), 0.5 * (szcy * sx - czsy * cx),
                0.5 * (czsy * sx - szcy * cx)),
               (0.5 * w, 0.5 * (-czsy * sx - szcy * cx), 0.5 * (-szcy * sx - czsy * cx)),
               (0.5 * (szcy * cx - czsy * sx), 0.5 * (czcy * cx - szsy * sx),
                0.5 * (czcy * sx - szsy * cx)),
               (0.5 * (-szcy * sx - czsy * cx), 0.5 * (-szsy * cx - czcy * sx), 0.5 * w))


def _eq44_columns(c_theta: tuple[float, float, float], sx: Any, cx: Any, sz: Any, cz: Any
                  ) -> list[tuple[float, Any, Any, Any]]:
    """``(weight, basis, ∂/∂φx, ∂/∂φz)`` of each coefficient of Eq. 44 (arrays or floats).

    ``sx, cx, sz, cz`` are the sines and cosines of ``φx/2`` and ``φz/2``.
    """
    qx2, qz2 = 0.5 * (1.0 - cx), 0.5 * (1.0 - cz)  # sin²(φ/4)
    # d sin(φ/2) = cos(φ/2)/2, d sin²(φ/4) = sin(φ/2)/4
    cols: list[tuple[float, Any, Any, Any]] = []
    c2, c3, c4 = c_theta
    if c2 > 0:  # Eq. 44, F_Θ,2
        cols.append((c2, sx * sz, 0.5 * cx * sz, 0.5 * sx * cz))
        cols.append((c2, cx * cz, -0.5 * sx * cz, -0.5 * cx * sz))
    if c3 > 0:  # F_Θ,3
        cols.append((c3, qx2 * sz, 0.25 * sx * sz, 0.5 * qx2 * cz))
        cols.append((c3, qx2 * cz, 0.25 * sx * cz, -0.5 * qx2 * sz))
    if c4 > 0:  # F_Θ,4
        cols.append((c4, qz2 * sx, 0.5 * qz2 * cx, 0.25 * sz * sx))
        cols.append((c4, qz2 * cx, -0.5 * qz2 * sx, 0.25 * sz * cx))
    return cols


_Halves = tuple[np.ndarray, np.ndarray, list[tuple[float, Any, Any, Any]]]
"""``cos(Φ/2)``, ``sin(Φ/2)`` (component first) and the Eq. 44 columns
(:meth:`ConstraintModel._halves`)."""


def _q_term(q: Sequence[Any]) -> Any:
    """The project extension's basis ``ξx ξz / ξw`` (arrays or floats)."""
    return q[1] * q[3] / q[0]


def _q_term_grad(q: Sequence[Any], dq: Sequence[Sequence[Any]], gq: Any) -> tuple[Any, Any, Any]:
    """``∂(ξx ξz / ξw)/∂Φ`` from ``q``, ``∂q/∂Φ`` and ``gq = ξx ξz / ξw``."""
    d = [(dq[1][k] * q[3] + q[1] * dq[3][k]) / q[0] - (gq / q[0]) * dq[0][k] for k in range(3)]
    return d[0], d[1], d[2]


def _row_times_rate_inv_parts(a0: Any, a1: Any, a2: Any, cx: Any, sx: Any, cy: Any, ty: Any
                              ) -> tuple[Any, Any, Any]:
    """``a E(Φ)^{-1}`` with ``E^{-1} = [[1, sx ty, cx ty], [0, cx, -sx], [0, sx/cy, cx/cy]]``.

    ``cx, sx = cos, sin φx``, ``cy = cos φy``, ``ty = tan φy``; arrays or floats.
    """
    return (a0, a0 * sx * ty + a1 * cx + a2 * sx / cy, a0 * cx * ty - a1 * sx + a2 * cx / cy)


def _row_times_rate_inv(a: np.ndarray, phi: np.ndarray) -> np.ndarray:
    """Row vectors ``a E(Φ)^{-1}`` (``(..., 3)``) with the closed-form inverse of the rate matrix.
    """
    return np.stack(_row_times_rate_inv_parts(
        a[..., 0], a[..., 1], a[..., 2], np.cos(phi[..., 0]), np.sin(phi[..., 0]),
        np.cos(phi[..., 1]), np.tan(phi[..., 1])), axis=-1)


@dataclass(frozen=True)
class ConstraintModel:
    """The rotational constraint regression ``F_Θ(Θ, p_Θ) = 0`` (Eq. 36, 39, 41-45).

    Parameter vector ``p_Θ``: ``p_Θ,1`` (3, rotation vector of the preset rotation ``R_p``
    [rad]), then for each component with a non-zero weight ``p_Θ,2``, ``p_Θ,3``, ``p_Θ,4`` (2
    each, dimensionless) and ``p_q`` (1, project extension). The residual ``F_Θ`` is
    dimensionless (a quaternion component).

    Attributes:
        c_theta: Weights ``[c_Θ,2, c_Θ,3, c_Θ,4]`` of Eq. 39 [-], each in [0, 1]
            (Eq. 57 default ``[1e-1, 1e-2, 1e-2]``).
        c_q: Weight of the project-extension term ``F_Θ,q`` [-], in [0, 1]; 0 (off) by default.
        bound_rotation: ``c_C`` of Eq. 45 for the entries of ``p_Θ,1`` [1/rad]; the penalty grows
            steeply beyond ``|p| ≈ 0.6/c_C``. 0 disables it.
        bound_coefficient: ``c_C`` of Eq. 45 for a coefficient ``p_Θ,k`` is
            ``bound_coefficient · c_Θ,k``: the weighted coefficient ``c_Θ,k p_Θ,k`` is bounded at
            about ``0.6 / bound_coefficient``. 0 disables it.
    """

    c_theta: tuple[float, float, float] = PAPER_C_THETA
    c_q: float = 0.0
    bound_rotation: float = 1.0
    bound_coefficient: float = 0.05

    def __post_init__(self) -> None:
        ct = tuple(self.c_theta)
        if len(ct) != 3:
            raise ParameterError("F_Theta.c_theta", f"expected 3 weights, got {len(ct)}")
        object.__setattr__(self, "c_theta", tuple(
            _check_weight(f"F_Theta.c_theta[{i}]", c) for i, c in enumerate(ct)))
        object.__setattr__(self, "c_q", _check_weight("F_Theta.c_q", self.c_q))
        for nm in ("bound_rotation", "bound_coefficient"):
            v = float(getattr(self, nm))
            if not (math.isfinite(v) and v >= 0):
                raise ParameterError(f"F_Theta.{nm}", f"must be finite and >= 0, got {v}")
            object.__setattr__(self, nm, v)

    # -- layout -------------------------------------------------------------------------------
    # ``blocks``, ``n_params`` and the Eq. 45 constants depend on the (frozen) fields only: they
    # are computed once per model (cached_property) instead of at every residual evaluation of a
    # fit (the penalty rows asked for them ~10 times per LM iteration).
    @cached_property
    def blocks(self) -> tuple[tuple[str, int, float], ...]:
        """``(name, size, weight)`` of the parameter blocks in ``p_Θ``, in order."""
        b: list[tuple[str, int, float]] = [("p_Theta1", 3, 1.0)]
        for k, c in enumerate(self.c_theta, start=2):
            if c > 0:
                b.append((f"p_Theta{k}", 2, c))
        if self.c_q > 0:
            b.append(("p_q", 1, self.c_q))
        return tuple(b)

    @cached_property
    def n_params(self) -> int:
        """Number of parameters of ``p_Θ``."""
        return sum(n for _, n, _ in self.blocks)

    def param_names(self) -> list[str]:
        """One name per entry of ``p_Θ``."""
        return [f"{blk}[{i}]" for blk, n, _ in self.blocks for i in range(n)]

    def initial_params(self) -> np.ndarray:
        """Zeros, the paper's initial guess (Sec. 6.1)."""
        return np.zeros(self.n_params)

    def reference_scales(self) -> np.ndarray:
        """Reference magnitude of each parameter, for the identifiability diagnostics.

        1 rad for ``p_Θ,1``; ``1/c`` for a coefficient weighted by ``c`` (the weighted
        coefficient then has the scale 1).
        """
        return np.array([1.0 if blk == "p_Theta1" else 1.0 / w
                         for blk, n, w in self.blocks for _ in range(n)])

    def bound_constants(self) -> np.ndarray:
        """The constant vector ``c_C`` of Eq. 45, one entry per parameter."""
        return self._bounds[0].copy()

    @cached_property
    def _bounds(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``c_C`` (read-only), the indices of its bounded entries and their constants."""
        cl: list[float] = []
        for blk, n, w in self.blocks:
            cl += [self.bound_rotation if blk == "p_Theta1" else self.bound_coefficient * w] * n
        cc = np.array(cl)
        idx = np.flatnonzero(cc > 0)
        cb = cc[idx]
        for a in (cc, idx, cb):
            a.flags.writeable = False
        return cc, idx, cb

    def preset_rotation(self, p_theta: np.ndarray) -> np.ndarray:
        """``R_p = Exp(p_Θ,1)``, the preset rotation of Eq. 41-42 (3×3)."""
        p = _params_array(p_theta, self.n_params, "p_Theta")
        return exp3(p[:3])

    # -- core evaluation ----------------------------------------------------------------------
    def _halves(self, phi: np.ndarray) -> _Halves:
        """``cos``/``sin`` of ``Φ/2`` (component first) and the Eq. 44 columns of ``Φ``: the part
        of :meth:`_terms` that depends on ``Φ`` only, shared by the value and the Jacobian at
        one point (the LM fit asks for both at each accepted point)."""
        h = 0.5 * np.moveaxis(phi, -1, 0)
        c, sn = np.cos(h), np.sin(h)
        return c, sn, _eq44_columns(self.c_theta, sn[0], c[0], sn[2], c[2])

    def _terms(self, phi: np.ndarray, derivs: bool = True, halves: _Halves | None = None
               ) -> tuple[np.ndarray, np.ndarray | None, np.ndarray, np.ndarray | None]:
        """Main term ``F_Θ,1`` and the weighted bases of Eq. 44 (and ``F_Θ,q``), with ``∂/∂Φ``.

        ``halves``: :meth:`_halves` of ``phi`` if already computed.

        Returns:
            ``f1 (...)``, ``df1 (..., 3)``, ``G (..., m)`` (weight × basis, one column per
            coefficient), ``dG (..., m, 3)``; the derivatives are ``None`` unless ``derivs``.
        """
        c, sn, cols = self._halves(phi) if halves is None else halves
        if derivs or self.c_q > 0:
            q, dq = _quat_zyx_halves(c, sn, derivs)
            f1 = -q[2]
        else:  # only ξ_y (the y row of _quat_zyx_halves, the same operations)
            cx, cy, cz = c
            sx, sy, sz = sn
            dq = None
            f1 = -(cz * sy * cx + sz * cy * sx)
        shape = phi.shape[:-1]
        m = len(cols) + (1 if self.c_q > 0 else 0)
        G = np.empty((*shape, m))
        for j, (w, g, _, _) in enumerate(cols):
            G[..., j] = w * g
        if self.c_q > 0:  # project extension: ξx ξz / ξw
            gq = _q_term(q)
            G[..., -1] = self.c_q * gq
        if dq is None:
            return f1, None, G, None
        df1 = -np.stack(dq[2], axis=-1)
        dG = np.zeros((*shape, m, 3))
        for j, (w, _, gx, gz) in enumerate(cols):
            dG[..., j, 0] = w * gx
            dG[..., j, 2] = w * gz
        if self.c_q > 0:
            dG[..., -1, :] = self.c_q * np.stack(_q_term_grad(q, dq, gq), axis=-1)
        return f1, df1, G, dG

    def _phi(self, R_theta: np.ndarray, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``Φ`` (Eq. 42) and ``R_Φ = R_p^T R_Θ`` from precomputed ``R_Θ``."""
        R_phi = exp3(p[:3]).T @ R_theta
        return euler_zyx_from_matrix(R_phi), R_phi

    def _phi_flat(self, R_flat: np.ndarray, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`_phi` of ``N`` samples from ``R_Θ`` stored as the ``3 × 3N`` matrix
        ``[R_Θ,1[:, 0] … | …]`` (``R_theta.transpose(1, 2, 0).reshape(3, 3N)``): ``R_p^T R_Θ``
        as one matrix product instead of one per sample (the same BLAS products, the same
        numbers: checked bit for bit for N = 1..200000), then laid out as :meth:`_phi` has it.
        """
        n = R_flat.shape[1] // 3
        R_phi = np.ascontiguousarray((exp3(p[:3]).T @ R_flat).reshape(3, 3, n).transpose(2, 0, 1))
        return euler_zyx_from_matrix(R_phi), R_phi

    def _dF_dphi(self, phi: np.ndarray, p: np.ndarray, halves: _Halves | None = None
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        f1, df1, G, dG = self._terms(phi, halves=halves)
        assert df1 is not None and dG is not None
        dF = df1 + np.matmul(p[3:], dG)
        return f1 + G @ p[3:], dF, G

    def evaluate(self, theta: np.ndarray, p_theta: np.ndarray,
                 R_theta: np.ndarray | None = None) -> np.ndarray:
        """``F_Θ(Θ, p_Θ)`` (Eq. 39, 41, 44), shape ``(...)`` [-]; zero on the identified surface.

        Args:
            theta: ``(..., 3)`` Euler angles [θx, θy, θz] [rad].
            p_theta: ``(n_params,)`` parameters.
            R_theta: Optional precomputed ``R_Θ`` ``(..., 3, 3)`` (speeds up repeated calls).
        """
        th = _theta_array(theta)
        p = _params_array(p_theta, self.n_params, "p_Theta")
        R = matrix_from_euler_zyx(th) if R_theta is None else R_theta
        phi, _ = self._phi(R, p)
        return self._evaluate_at(phi, p)

    def _evaluate_at(self, phi: np.ndarray, p: np.ndarray, halves: _Halves | None = None
                     ) -> np.ndarray:
        """:meth:`evaluate` from ``Φ`` (:meth:`_phi`; ``halves``: :meth:`_halves` of it)."""
        f1, _, G, _ = self._terms(phi, derivs=False, halves=halves)
        return f1 + G @ p[3:]

    def param_jacobian(self, theta: np.ndarray, p_theta: np.ndarray,
                       R_theta: np.ndarray | None = None) -> np.ndarray:
        """``∂F_Θ/∂p_Θ``, shape ``(..., n_params)``.

        For ``p_Θ,1``: ``δR_p = R_p [J_r δp]×`` gives the body perturbation
        ``δω_Φ = -R_Φ^T J_r(p_Θ,1) δp`` of ``R_Φ`` and ``δΦ = E(Φ)^{-1} δω_Φ``.

        Args:
            theta: ``(..., 3)`` Euler angles [rad].
            p_theta: ``(n_params,)`` parameters.
            R_theta: Optional precomputed ``R_Θ``.
        """
        th = _theta_array(theta)
        p = _params_array(p_theta, self.n_params, "p_Theta")
        R = matrix_from_euler_zyx(th) if R_theta is None else R_theta
        phi, R_phi = self._phi(R, p)
        return self._param_jacobian_at(phi, R_phi, p)

    def _param_jacobian_at(self, phi: np.ndarray, R_phi: np.ndarray, p: np.ndarray,
                           halves: _Halves | None = None) -> np.ndarray:
        """:meth:`param_jacobian` from ``Φ`` and ``R_Φ`` (:meth:`_phi`; ``halves``:
        :meth:`_halves` of ``Φ``)."""
        _, dF, G = self._dF_dphi(phi, p, halves)
        # row vector dF E(Φ)^{-1}, then times -R_Φ^T J_r
        a = _row_times_rate_inv(dF, phi)
        b = -np.matmul(R_phi, a[..., None])[..., 0]  # row vector a R_Φ^T
        J1 = b @ right_jacobian(p[:3])
        return np.concatenate([J1, G], axis=-1)

    def theta_gradient(self, theta: np.ndarray, p_theta: np.ndarray) -> np.ndarray:
        """``∂F_Θ/∂Θ``, shape ``(..., 3)`` [1/rad].

        ``R_Φ = R_p^T R_Θ`` shares the body angular velocity of ``R_Θ``, so
        ``∂Φ/∂Θ = E(Φ)^{-1} E(Θ)``.
        """
        th = _theta_array(theta)
        p = _params_array(p_theta, self.n_params, "p_Theta")
        phi, _ = self._phi(matrix_from_euler_zyx(th), p)
        return self._theta_gradient_at(th, phi, p)

    def _theta_gradient_at(self, th: np.ndarray, phi: np.ndarray, p: np.ndarray,
                           halves: _Halves | None = None) -> np.ndarray:
        """:meth:`theta_gradient` from ``Φ`` of ``th`` (:meth:`_phi`; ``halves``:
        :meth:`_halves` of it)."""
        _, dF, _ = self._dF_dphi(phi, p, halves)
        a = _row_times_rate_inv(dF, phi)
        return np.matmul(a[..., None, :], euler_zyx_rate_matrix(th))[..., 0, :]

    def rate_jacobian(self, theta: np.ndarray, p_theta: np.ndarray) -> np.ndarray:
        """``J_F,Θ`` of Eq. 38: ``θ̇_y = J_F,Θ θ̇_a`` with ``θ_a = [θz, θx]`` (Eq. 37).

        From the implicit constraint ``F_Θ(Θ) = 0``:
        ``J_F,Θ = -(∂F/∂θy)^{-1} [∂F/∂θz, ∂F/∂θx]``.

        Returns:
            ``(..., 2)`` [-]; ``nan`` where ``|∂F/∂θy| <= 1e-10 |∇F|`` (the fitted constraint does
            not determine θy there).
        """
        g = self.theta_gradient(theta, p_theta)
        gy = g[..., 1:2]
        degenerate = np.abs(gy) <= DEGENERATE_RTOL * np.linalg.norm(g, axis=-1, keepdims=True)
        with np.errstate(divide="ignore", invalid="ignore"):
            J = -np.stack([g[..., 2], g[..., 0]], axis=-1) / gy
        return np.where(degenerate, np.nan, J)

    def solve_theta_y(self, theta_x: np.ndarray, theta_z: np.ndarray, p_theta: np.ndarray,
                      theta_y0: np.ndarray | float = 0.0, tol: float = 1e-13,
                      max_iter: int = 50) -> np.ndarray:
        """θy with ``F_Θ([θx, θy, θz]) = 0`` by Newton's method, batched [rad].

        Args:
            theta_x: θx [rad] (FE measure).
            theta_z: θz [rad] (RUD measure), broadcast with ``theta_x``.
            p_theta: Fitted parameters.
            theta_y0: Initial guess [rad].
            tol: Step tolerance [rad].
            max_iter: Iteration limit.

        Raises:
            IdentificationError: if the iteration does not converge everywhere.
        """
        tx, tz = np.broadcast_arrays(np.asarray(theta_x, float), np.asarray(theta_z, float))
        ty = np.broadcast_to(np.asarray(theta_y0, float), tx.shape).copy()
        p = _params_array(p_theta, self.n_params, "p_Theta")
        for _ in range(max_iter):
            th = np.stack([tx, ty, tz], axis=-1)
            # evaluate and theta_gradient at th, sharing R_Θ, Φ and the half-angle terms
            phi, _ = self._phi(matrix_from_euler_zyx(th), p)
            halves = self._halves(phi)
            f = self._evaluate_at(phi, p, halves)
            g = self._theta_gradient_at(th, phi, p, halves)[..., 1]
            with np.errstate(divide="ignore", invalid="ignore"):
                step = np.clip(f / g, -0.2, 0.2)
            ty = ty - step
            if np.all(np.isfinite(step)) and np.max(np.abs(step), initial=0.0) < tol:
                return ty
        raise IdentificationError("solving the fitted constraint F_Θ = 0 for θy did not converge")

    def single_pose(self, p_theta: np.ndarray) -> ConstraintPose:
        """``∂F_Θ/∂Θ`` and ``J_F,Θ`` of fixed parameters at one pose at a time (real-time path).

        See :class:`ConstraintPose`; it gives the numbers of :meth:`theta_gradient` and
        :meth:`rate_jacobian`.
        """
        return ConstraintPose(self, p_theta)

    # -- Eq. 45 ---------------------------------------------------------------------------
    def penalty_residuals(self, p_theta: np.ndarray) -> np.ndarray:
        """Residuals ``sinh⁵(c_C ⋆ p_Θ)`` whose squares sum to Eq. 45 (bounded entries only)."""
        p = _params_array(p_theta, self.n_params, "p_Theta")
        _, idx, cb = self._bounds
        with np.errstate(over="ignore"):
            return np.sinh(cb * p[idx]) ** 5

    def penalty_jacobian(self, p_theta: np.ndarray) -> np.ndarray:
        """``∂/∂p_Θ`` of :meth:`penalty_residuals`, shape ``(n_bounded, n_params)``."""
        p = _params_array(p_theta, self.n_params, "p_Theta")
        _, idx, cb = self._bounds
        x = cb * p[idx]
        J = np.zeros((idx.size, self.n_params))
        with np.errstate(over="ignore", invalid="ignore"):
            J[np.arange(idx.size), idx] = 5.0 * np.sinh(x) ** 4 * np.cosh(x) * cb
        return J

    def penalty(self, p_theta: np.ndarray) -> float:
        """``F_Θ,C = Σ sinh¹⁰(p_Θ ⋆ c_C)`` (Eq. 45)."""
        return float(np.sum(self.penalty_residuals(p_theta) ** 2))

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready description of the model structure."""
        return {"type": "F_Theta", "c_theta": list(self.c_theta), "c_q": self.c_q,
                "bound_rotation": self.bound_rotation,
                "bound_coefficient": self.bound_coefficient}

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> ConstraintModel:
        """Inverse of :meth:`to_dict`.

        Raises:
            ParameterError: a description of another model type, or invalid weights/bounds.
        """
        _check_type(d, "F_Theta")
        return cls(c_theta=tuple(d.get("c_theta", PAPER_C_THETA)), c_q=d.get("c_q", 0.0),
                   bound_rotation=d.get("bound_rotation", 1.0),
                   bound_coefficient=d.get("bound_coefficient", 0.05))


class ConstraintPose:
    """``∂F_Θ/∂Θ`` and ``J_F,Θ`` of one fitted ``p_Θ`` at one pose at a time, in scalar arithmetic.

    The equations of :meth:`ConstraintModel.theta_gradient` and
    :meth:`ConstraintModel.rate_jacobian` (the quaternion, Eq. 44 and ``E(Φ)^{-1}`` kernels are
    shared with them) on Python floats, with ``R_p^T`` computed once: for one pose each numpy
    call costs more than the arithmetic it does. A test pins both paths to 1e-12.
    """

    __slots__ = ("_RpT", "_c_q", "_c_theta", "_coef", "_n_cols")

    def __init__(self, model: ConstraintModel, p_theta: np.ndarray) -> None:
        """Args:
        model: Structure of ``F_Θ``.
        p_theta: Its ``(n_params,)`` parameters.
        """
        p = _params_array(p_theta, model.n_params, "p_Theta")
        self._RpT = _mat3(exp3(p[:3]).T)
        self._coef: tuple[float, ...] = tuple(p[3:].tolist())
        self._c_theta = model.c_theta
        self._c_q = model.c_q
        self._n_cols = len(self._coef) - (1 if model.c_q > 0 else 0)  # Eq. 44 coefficients

    def theta_gradient(self, R: Mat3, E: Mat3) -> tuple[float, float, float]:
        """``∂F_Θ/∂Θ`` at one pose [1/rad].

        Args:
            R: ``R_Θ`` (:func:`zyx_matrix`).
            E: ``E(Θ)`` (:func:`zyx_rate_matrix`).

        Raises:
            ZeroDivisionError: where the batched code gives ``inf``/``nan`` (``ξ_Φ,w = 0`` with
                the extension term).
        """
        a0, a1, a2, a3, a4, a5, a6, a7, a8 = self._RpT
        r0, r1, r2, r3, r4, r5, r6, r7, r8 = R
        # Φ of R_Φ = R_p^T R_Θ (Eq. 42): only the five entries the z-y-x angles use
        px, py, pz = _zyx_angles(a0 * r0 + a1 * r3 + a2 * r6, a3 * r0 + a4 * r3 + a5 * r6,
                                 a6 * r0 + a7 * r3 + a8 * r6, a6 * r1 + a7 * r4 + a8 * r7,
                                 a6 * r2 + a7 * r5 + a8 * r8)
        hx, hy, hz = 0.5 * px, 0.5 * py, 0.5 * pz
        c = (math.cos(hx), math.cos(hy), math.cos(hz))
        s = (math.sin(hx), math.sin(hy), math.sin(hz))
        q, dq = _quat_zyx_halves(c, s)
        assert dq is not None
        # p_Θ,2.. · ∂G/∂Φ (Eq. 44 columns have no φy part)
        sx_ = sz_ = 0.0
        coef = self._coef
        for k, (w, _, gx, gz) in enumerate(_eq44_columns(self._c_theta, s[0], c[0], s[2], c[2])):
            sx_ += coef[k] * (w * gx)
            sz_ += coef[k] * (w * gz)
        sy_ = 0.0
        if self._c_q > 0:
            pq, cq = coef[-1], self._c_q
            d0, d1, d2 = _q_term_grad(q, dq, _q_term(q))
            sx_ += pq * (cq * d0)
            sy_ += pq * (cq * d1)
            sz_ += pq * (cq * d2)
        # ∂F/∂Φ (F_Θ,1 = -ξ_y), then ∂Φ/∂Θ = E(Φ)^{-1} E(Θ)
        b0, b1, b2 = _row_times_rate_inv_parts(-dq[2][0] + sx_, -dq[2][1] + sy_, -dq[2][2] + sz_,
                                               math.cos(px), math.sin(px), math.cos(py),
                                               math.tan(py))
        e0, e1, e2, e3, e4, e5, e6, e7, e8 = E
        return (b0 * e0 + b1 * e3 + b2 * e6, b0 * e1 + b1 * e4 + b2 * e7,
                b0 * e2 + b1 * e5 + b2 * e8)

    def rate_jacobian(self, R: Mat3, E: Mat3) -> tuple[float, float]:
        """``J_F,Θ = -(∂F/∂θy)^{-1} [∂F/∂θz, ∂F/∂θx]`` at one pose (Eq. 38) [-].

        Without the extension term (``c_q = 0``, the paper's model) this is
        :meth:`_rate_jacobian_plain`, the same operations in the same order as
        :meth:`theta_gradient` without the quaternion terms only the extension needs (the same
        numbers; a test pins both routes bit for bit).

        Returns:
            ``(nan, nan)`` where the fitted constraint does not determine θy (the rule of
            :meth:`ConstraintModel.rate_jacobian`).
        """
        if self._c_q == 0:
            return self._rate_jacobian_plain(R, E)
        return self._rate_jacobian_general(R, E)

    def rate_kernel(self) -> Any:
        """The function :meth:`rate_jacobian` dispatches to for this model (``(R, E) -> J_F,Θ``),
        for callers that evaluate it at many poses."""
        return self._rate_jacobian_plain if self._c_q == 0 else self._rate_jacobian_general

    def _rate_jacobian_general(self, R: Mat3, E: Mat3) -> tuple[float, float]:
        """:meth:`rate_jacobian` through :meth:`theta_gradient` (any model)."""
        try:
            g0, g1, g2 = self.theta_gradient(R, E)
        except ZeroDivisionError:
            return math.nan, math.nan
        return _rate_from_gradient(g0, g1, g2)

    def _rate_jacobian_plain(self, R: Mat3, E: Mat3) -> tuple[float, float]:
        """:meth:`rate_jacobian` of a model without the extension term, in one function.

        :meth:`theta_gradient` inlined (Eq. 42, 41, 44, ``E(Φ)^{-1} E(Θ)``), keeping its order
        of operations, and computing of ``∂ξ_Φ/∂Φ`` only the row of ``ξ_y`` (``F_Θ,1 = -ξ_y``).
        """
        a0, a1, a2, a3, a4, a5, a6, a7, a8 = self._RpT
        r0, r1, r2, r3, r4, r5, r6, r7, r8 = R
        # Φ of R_Φ = R_p^T R_Θ (Eq. 42), as zyx_angles
        r20 = a6 * r0 + a7 * r3 + a8 * r6
        px = _atan2(a6 * r1 + a7 * r4 + a8 * r7, a6 * r2 + a7 * r5 + a8 * r8)
        py = _asin(min(max(-r20, -1.0), 1.0))
        pz = _atan2(a3 * r0 + a4 * r3 + a5 * r6, a0 * r0 + a1 * r3 + a2 * r6)
        hx, hy, hz = 0.5 * px, 0.5 * py, 0.5 * pz
        cx, cy, cz = _cos(hx), _cos(hy), _cos(hz)
        sx, sy, sz = _sin(hx), _sin(hy), _sin(hz)
        # ∂ξ_y/∂Φ (the third row of _quat_zyx_halves' derivatives)
        czcy, szsy, czsy, szcy = cz * cy, sz * sy, cz * sy, sz * cy
        dqx = 0.5 * (szcy * cx - czsy * sx)
        dqy = 0.5 * (czcy * cx - szsy * sx)
        dqz = 0.5 * (czcy * sx - szsy * cx)
        # p_Θ,2.. · ∂G/∂Φ: the columns of _eq44_columns in their order
        sx_ = sz_ = 0.0
        coef = self._coef
        c2, c3, c4 = self._c_theta
        k = 0
        if c2 > 0:  # F_Θ,2
            p = coef[k]
            sx_ += p * (c2 * (0.5 * cx * sz))
            sz_ += p * (c2 * (0.5 * sx * cz))
            p = coef[k + 1]
            sx_ += p * (c2 * (-0.5 * sx * cz))
            sz_ += p * (c2 * (-0.5 * cx * sz))
            k += 2
        if c3 > 0:  # F_Θ,3
            qx2 = 0.5 * (1.0 - cx)
            p = coef[k]
            sx_ += p * (c3 * (0.25 * sx * sz))
            sz_ += p * (c3 * (0.5 * qx2 * cz))
            p = coef[k + 1]
            sx_ += p * (c3 * (0.25 * sx * cz))
            sz_ += p * (c3 * (-0.5 * qx2 * sz))
            k += 2
        if c4 > 0:  # F_Θ,4
            qz2 = 0.5 * (1.0 - cz)
            p = coef[k]
            sx_ += p * (c4 * (0.5 * qz2 * cx))
            sz_ += p * (c4 * (0.25 * sz * sx))
            p = coef[k + 1]
            sx_ += p * (c4 * (-0.5 * qz2 * sx))
            sz_ += p * (c4 * (0.25 * sz * cx))
        # ∂F/∂Φ, then a E(Φ)^{-1} (_row_times_rate_inv_parts) and the product with E(Θ)
        f0, f1, f2 = -dqx + sx_, -dqy + 0.0, -dqz + sz_
        cpx, spx, cpy, tpy = _cos(px), _sin(px), _cos(py), _tan(py)
        try:
            b0 = f0
            b1 = f0 * spx * tpy + f1 * cpx + f2 * spx / cpy
            b2 = f0 * cpx * tpy - f1 * spx + f2 * cpx / cpy
        except ZeroDivisionError:
            return math.nan, math.nan
        e0, e1, e2, e3, e4, e5, e6, e7, e8 = E
        g0, g1, g2 = b0 * e0 + b1 * e3 + b2 * e6, b0 * e1 + b1 * e4 + b2 * e7, \
            b0 * e2 + b1 * e5 + b2 * e8
        # _rate_from_gradient
        if g1 == 0.0 or abs(g1) <= DEGENERATE_RTOL * _sqrt(g0 * g0 + g1 * g1 + g2 * g2):
            return math.nan, math.nan
        return -g2 / g1, -g0 / g1


def _rate_from_gradient(g0: float, g1: float, g2: float) -> tuple[float, float]:
    """``J_F,Θ = -[g_z, g_x] / g_y`` from ``∂F_Θ/∂Θ = (g_x, g_y, g_z)``; ``nan`` where degenerate
    (:data:`DEGENERATE_RTOL`)."""
    if g1 == 0.0 or abs(g1) <= DEGENERATE_RTOL * math.sqrt(g0 * g0 + g1 * g1 + g2 * g2):
        return math.nan, math.nan
    return -g2 / g1, -g0 / g1
