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
parameters and to ``Θ``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..exceptions import IdentificationError, ParameterError
from ..rotations import (
    euler_zyx_from_matrix,
    euler_zyx_rate_matrix,
    exp3,
    hat,
    matrix_from_euler_zyx,
    right_jacobian,
)

__all__ = [
    "PAPER_C_D",
    "PAPER_C_THETA",
    "ConstraintModel",
    "TranslationModel",
]

#: Eq. 57: scaling constants ``[c_d,2, c_d,3]`` of the translational model. The paper prints
#: ``c_d = [1 0]`` and says "it is only necessary to keep F_d,1"; the facts sheet confirms that
#: only ``F_d,1`` is kept, hence both supplemental weights are 0.
PAPER_C_D: tuple[float, float] = (0.0, 0.0)
#: Eq. 57: scaling constants ``[c_Θ,2, c_Θ,3, c_Θ,4]`` of the rotational constraint model.
PAPER_C_THETA: tuple[float, float, float] = (1e-1, 1e-2, 1e-2)


def _check_weight(name: str, value: Any) -> float:
    try:
        c = float(value)
    except (TypeError, ValueError) as exc:
        raise ParameterError(name, f"expected a number, got {value!r}") from exc
    if not (math.isfinite(c) and 0.0 <= c <= 1.0):
        raise ParameterError(name, f"scaling constants of Eq. 39 lie in [0, 1], got {c}")
    return c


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


# --------------------------------------------------------------------------------------------
# Small SO(3) helpers not provided by tawex_pin.rotations
# --------------------------------------------------------------------------------------------


# --------------------------------------------------------------------------------------------
# Translational model F_d (Eq. 35, 39, 40)
# --------------------------------------------------------------------------------------------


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

    def _bases(self, th: np.ndarray) -> list[tuple[float, np.ndarray, np.ndarray]]:
        """``(weight, basis (...,3), d basis/dΘ diagonal (...,3))`` per 3×3 block."""
        out: list[tuple[float, np.ndarray, np.ndarray]] = []
        if self.c_d2 > 0:
            s, c = np.sin(th), np.cos(th)
            out += [(self.c_d2, s, c), (self.c_d2, c, -s)]
        if self.c_d3 > 0:
            out += [(self.c_d3, th, np.ones_like(th)), (self.c_d3, th * th, 2.0 * th)]
        return out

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

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready description of the model structure."""
        return {"type": "F_d", "c_d2": self.c_d2, "c_d3": self.c_d3}

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> TranslationModel:
        """Inverse of :meth:`to_dict`."""
        return cls(c_d2=d.get("c_d2", 0.0), c_d3=d.get("c_d3", 0.0))


# --------------------------------------------------------------------------------------------
# Rotational constraint model F_Θ (Eq. 36, 41-45)
# --------------------------------------------------------------------------------------------


def _quat_zyx(phi: np.ndarray, derivs: bool = True
              ) -> tuple[np.ndarray, np.ndarray | None]:
    """Scalar-first quaternion ``(w, x, y, z)`` of ``R_z R_y R_x (Φ)`` and ``∂q/∂Φ``.

    Returns:
        ``q`` of shape ``(4, ...)`` (component first) and, if ``derivs``, ``dq`` of shape
        ``(4, 3, ...)``.
    """
    h = 0.5 * np.moveaxis(phi, -1, 0)
    c = np.cos(h)
    s = np.sin(h)
    cx, cy, cz = c
    sx, sy, sz = s
    czcy, szsy, czsy, szcy = cz * cy, sz * sy, cz * sy, sz * cy
    q = np.empty((4, *h.shape[1:]))
    q[0] = czcy * cx + szsy * sx
    q[1] = czcy * sx - szsy * cx
    q[2] = czsy * cx + szcy * sx
    q[3] = szcy * cx - czsy * sx
    if not derivs:
        return q, None
    # derivatives with respect to the half angles (rows w, x, y, z; columns x, y, z), then × 1/2
    dq = np.empty((4, 3, *h.shape[1:]))
    dq[0, 0] = szsy * cx - czcy * sx
    dq[0, 1] = szcy * sx - czsy * cx
    dq[0, 2] = czsy * sx - szcy * cx
    dq[1, 0] = q[0]
    dq[1, 1] = -czsy * sx - szcy * cx
    dq[1, 2] = -szcy * sx - czsy * cx
    dq[2, 0] = szcy * cx - czsy * sx
    dq[2, 1] = czcy * cx - szsy * sx
    dq[2, 2] = czcy * sx - szsy * cx
    dq[3, 0] = -szcy * sx - czsy * cx
    dq[3, 1] = -szsy * cx - czcy * sx
    dq[3, 2] = q[0]
    dq *= 0.5
    return q, dq


def _row_times_rate_inv(a: np.ndarray, phi: np.ndarray) -> np.ndarray:
    """Row vectors ``a E(Φ)^{-1}`` (``(..., 3)``) with the closed-form inverse of the rate matrix.

    ``E^{-1} = [[1, sx ty, cx ty], [0, cx, -sx], [0, sx/cy, cx/cy]]`` (``ty = tan φy``).
    """
    cx, sx = np.cos(phi[..., 0]), np.sin(phi[..., 0])
    cy = np.cos(phi[..., 1])
    ty = np.tan(phi[..., 1])
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    return np.stack([a0, a0 * sx * ty + a1 * cx + a2 * sx / cy,
                     a0 * cx * ty - a1 * sx + a2 * cx / cy], axis=-1)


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
    @property
    def blocks(self) -> tuple[tuple[str, int, float], ...]:
        """``(name, size, weight)`` of the parameter blocks in ``p_Θ``, in order."""
        b: list[tuple[str, int, float]] = [("p_Theta1", 3, 1.0)]
        for k, c in enumerate(self.c_theta, start=2):
            if c > 0:
                b.append((f"p_Theta{k}", 2, c))
        if self.c_q > 0:
            b.append(("p_q", 1, self.c_q))
        return tuple(b)

    @property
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
        cc: list[float] = []
        for blk, n, w in self.blocks:
            cc += [self.bound_rotation if blk == "p_Theta1" else self.bound_coefficient * w] * n
        return np.array(cc)

    def preset_rotation(self, p_theta: np.ndarray) -> np.ndarray:
        """``R_p = Exp(p_Θ,1)``, the preset rotation of Eq. 41-42 (3×3)."""
        p = _params_array(p_theta, self.n_params, "p_Theta")
        return exp3(p[:3])

    # -- core evaluation ----------------------------------------------------------------------
    def _terms(self, phi: np.ndarray, derivs: bool = True
               ) -> tuple[np.ndarray, np.ndarray | None, np.ndarray, np.ndarray | None]:
        """Main term ``F_Θ,1`` and the weighted bases of Eq. 44 (and ``F_Θ,q``), with ``∂/∂Φ``.

        Returns:
            ``f1 (...)``, ``df1 (..., 3)``, ``G (..., m)`` (weight × basis, one column per
            coefficient), ``dG (..., m, 3)``; the derivatives are ``None`` unless ``derivs``.
        """
        q, dq = _quat_zyx(phi, derivs)
        f1 = -q[2]
        hx, hz = 0.5 * phi[..., 0], 0.5 * phi[..., 2]
        sx, cx, sz, cz = np.sin(hx), np.cos(hx), np.sin(hz), np.cos(hz)
        qx2, qz2 = 0.5 * (1.0 - cx), 0.5 * (1.0 - cz)  # sin²(φ/4)
        # (weight, basis, ∂/∂φx, ∂/∂φz); d sin(φ/2) = cos(φ/2)/2, d sin²(φ/4) = sin(φ/2)/4
        cols: list[tuple[float, np.ndarray, np.ndarray, np.ndarray]] = []
        c2, c3, c4 = self.c_theta
        if c2 > 0:  # Eq. 44, F_Θ,2
            cols.append((c2, sx * sz, 0.5 * cx * sz, 0.5 * sx * cz))
            cols.append((c2, cx * cz, -0.5 * sx * cz, -0.5 * cx * sz))
        if c3 > 0:  # F_Θ,3
            cols.append((c3, qx2 * sz, 0.25 * sx * sz, 0.5 * qx2 * cz))
            cols.append((c3, qx2 * cz, 0.25 * sx * cz, -0.5 * qx2 * sz))
        if c4 > 0:  # F_Θ,4
            cols.append((c4, qz2 * sx, 0.5 * qz2 * cx, 0.25 * sz * sx))
            cols.append((c4, qz2 * cx, -0.5 * qz2 * sx, 0.25 * sz * cx))
        shape = phi.shape[:-1]
        m = len(cols) + (1 if self.c_q > 0 else 0)
        G = np.empty((*shape, m))
        for j, (w, g, _, _) in enumerate(cols):
            G[..., j] = w * g
        if self.c_q > 0:  # project extension: ξx ξz / ξw
            gq = q[1] * q[3] / q[0]
            G[..., -1] = self.c_q * gq
        if not derivs:
            return f1, None, G, None
        assert dq is not None
        df1 = -np.moveaxis(dq[2], 0, -1)
        dG = np.zeros((*shape, m, 3))
        for j, (w, _, gx, gz) in enumerate(cols):
            dG[..., j, 0] = w * gx
            dG[..., j, 2] = w * gz
        if self.c_q > 0:
            dgq = (dq[1] * q[3] + q[1] * dq[3]) / q[0] - (gq / q[0]) * dq[0]
            dG[..., -1, :] = self.c_q * np.moveaxis(dgq, 0, -1)
        return f1, df1, G, dG

    def _phi(self, R_theta: np.ndarray, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``Φ`` (Eq. 42) and ``R_Φ = R_p^T R_Θ`` from precomputed ``R_Θ``."""
        R_phi = exp3(p[:3]).T @ R_theta
        return euler_zyx_from_matrix(R_phi), R_phi

    def _dF_dphi(self, phi: np.ndarray, p: np.ndarray) -> tuple[np.ndarray, np.ndarray,
                                                                  np.ndarray]:
        f1, df1, G, dG = self._terms(phi)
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
        f1, _, G, _ = self._terms(phi, derivs=False)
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
        _, dF, G = self._dF_dphi(phi, p)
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
        _, dF, _ = self._dF_dphi(phi, p)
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
        degenerate = np.abs(gy) <= 1e-10 * np.linalg.norm(g, axis=-1, keepdims=True)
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
        for _ in range(max_iter):
            th = np.stack([tx, ty, tz], axis=-1)
            f = self.evaluate(th, p_theta)
            g = self.theta_gradient(th, p_theta)[..., 1]
            with np.errstate(divide="ignore", invalid="ignore"):
                step = np.clip(f / g, -0.2, 0.2)
            ty = ty - step
            if np.all(np.isfinite(step)) and np.max(np.abs(step), initial=0.0) < tol:
                return ty
        raise IdentificationError("solving the fitted constraint F_Θ = 0 for θy did not converge")

    # -- Eq. 45 ---------------------------------------------------------------------------
    def penalty_residuals(self, p_theta: np.ndarray) -> np.ndarray:
        """Residuals ``sinh⁵(c_C ⋆ p_Θ)`` whose squares sum to Eq. 45 (bounded entries only)."""
        p = _params_array(p_theta, self.n_params, "p_Theta")
        cc = self.bound_constants()
        m = cc > 0
        with np.errstate(over="ignore"):
            return np.sinh(cc[m] * p[m]) ** 5

    def penalty_jacobian(self, p_theta: np.ndarray) -> np.ndarray:
        """``∂/∂p_Θ`` of :meth:`penalty_residuals`, shape ``(n_bounded, n_params)``."""
        p = _params_array(p_theta, self.n_params, "p_Theta")
        cc = self.bound_constants()
        idx = np.flatnonzero(cc > 0)
        x = cc[idx] * p[idx]
        J = np.zeros((idx.size, self.n_params))
        with np.errstate(over="ignore", invalid="ignore"):
            J[np.arange(idx.size), idx] = 5.0 * np.sinh(x) ** 4 * np.cosh(x) * cc[idx]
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
        """Inverse of :meth:`to_dict`."""
        return cls(c_theta=tuple(d.get("c_theta", PAPER_C_THETA)), c_q=d.get("c_q", 0.0),
                   bound_rotation=d.get("bound_rotation", 1.0),
                   bound_coefficient=d.get("bound_coefficient", 0.05))
