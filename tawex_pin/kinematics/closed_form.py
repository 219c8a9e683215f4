"""Closed-form loop closure of the exoskeleton and batched closure maps (paper Eq. 3, 12-13).

When the constant rotations ``R_2 .. R_6`` of Table 1 are the identity (both presets, every
Fig. 5 case), the exoskeleton is a UR-type arm: joint 1 about z, joints 2-4 about parallel x
axes, joints 5 and 6 about y and z. Its closure ``T_E1,E2(θ_e) = T_A1,A2(θ_a)`` then has a
closed form (derivation: ``docs/closure.md``):

1. fold ``R_1, d_1, R_7, d_7`` into the target: ``Q = R_1^T R_t R_7^T`` is the pose of ``L6``
   and ``P = R_1^T (p_t - d_1) - Q d_7`` the origin of ``L6``, both in the frame after ``R_1``;
2. with ``M = R_z(-θ1) Q``, ``sin θ5 = M[0, 2]``, and the x-component of the position in
   joint 1's frame is a scalar equation in ``θ1`` alone,
   ``g(θ1) = A cos θ1 + B sin θ1 - D - d_x6 cos θ5(θ1) = 0``; with ``θ1 = ψ - σ_1 α`` and
   ``a = cos α`` it is algebraic in ``a``, solved by six vectorised Newton steps;
3. ``θ5, θ6`` and ``φ = θ2 + θ3 + θ4`` from ``M``; ``θ2, θ3`` from the planar 2R problem of the
   links ``d_3, d_4`` in the y-z plane of joint 1's frame; ``θ4 = φ - θ2 - θ3``.

The branch is picked explicitly: shoulder forward (``σ_1 = +1``: the wrist point lies on the
``+y`` side of joint 1's frame, towards the links), elbow raised (``σ_e = -1``: the elbow on the
dorsal side of the shoulder-wrist line, the branch of the authors' zero pose
(0, 45, -90, 45, 0, 0) deg), wrist not flipped (``cos θ5 > 0``). The tests pin this to the
Newton continuation of :func:`tawex_pin.kinematics.closure.solve_closure_grid`.

Everything here is numpy on stacked arrays: a population of ``W`` parameter sets is held as
arrays with a leading ``(W, 1)`` that broadcast against ``(W, N)`` grid points, so one call
evaluates every wrist on every point without Python loops over points. Each closed-form
solution is checked by a second route, the generic forward kinematics of Table 1 (with all
``R_i``), whose residual must be below :data:`CLOSED_FORM_TOL`.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..description.params import ExoParams, WristParams
from ..exceptions import ParameterError
from .exo import SINGULAR_RATIO

__all__ = [
    "CLOSED_FORM_TOL",
    "ELBOW_SIGN",
    "SHOULDER_SIGN",
    "BatchClosure",
    "StackedExo",
    "StackedWrist",
    "closed_form_closure",
    "closed_form_unsupported",
    "closure_batch",
    "exo_pose_jacobian",
    "has_closed_form",
    "input_jacobian_batch",
    "wrist_pose_jacobian",
]

CLOSED_FORM_TOL = 1e-10
"""Largest closure residual (m and rad) of a valid closed-form solution (as for Newton)."""
STRUCTURE_TOL = 1e-12
"""Largest ``|R_i - I|`` (i = 2..6) for which the closed form applies."""
SHOULDER_SIGN = 1.0
"""``σ_1``: sign of ``sin(ψ - θ1)``, i.e. of the y of the L6 origin in joint 1's frame (forward)."""
ELBOW_SIGN = -1.0
"""``σ_e``: sign of ``δ = θ3 + α_4 - α_3`` (elbow raised, as the zero pose's θ3 = -90 deg)."""
_THETA1_NEWTON = 6


def closed_form_unsupported(exo: ExoParams) -> str | None:
    """Why the closed form does not apply to ``exo`` (``None`` when it does).

    The closed form needs ``R_2 = ... = R_6 = I`` (within :data:`STRUCTURE_TOL`) and links 3, 4
    with a non-zero length in the y-z plane (``|d_3,yz|, |d_4,yz| > 0``). ``R_1``, ``R_7`` and
    all translations are free.
    """
    for i in range(2, 7):
        R = getattr(exo, f"R_{i}")
        err = float(np.max(np.abs(R - np.eye(3))))
        if err > STRUCTURE_TOL:
            return f"exo.R_{i} is not the identity (max |R - I| = {err:.3g})"
    for i in (3, 4):
        d = getattr(exo, f"d_{i}")
        if math.hypot(float(d[1]), float(d[2])) < 1e-9:
            return f"exo.d_{i} has no y-z component (link {i} of the planar 2R is degenerate)"
    return None


def has_closed_form(exo: ExoParams) -> bool:
    """True when :func:`closed_form_closure` applies to ``exo`` (see
    :func:`closed_form_unsupported`)."""
    return closed_form_unsupported(exo) is None


# --------------------------------------------------------------------------------------------
# stacked parameters
# --------------------------------------------------------------------------------------------


def _check_stack(name: str, fields: dict[str, tuple[np.ndarray, tuple[int, ...]]]) -> None:
    """Every field ``(W, 1, *tail)`` with the same ``W >= 1``, finite."""
    W = None
    for f, (a, tail) in fields.items():
        a = np.asarray(a)
        if a.ndim != 2 + len(tail) or a.shape[1] != 1 or a.shape[2:] != tail or a.shape[0] < 1:
            want = ", ".join(["W", "1", *map(str, tail)])
            raise ParameterError(f"{name}.{f}", f"expected shape ({want}) with W >= 1, got "
                                                f"{a.shape}")
        if W is not None and a.shape[0] != W:
            raise ParameterError(f"{name}.{f}", f"{a.shape[0]} members, the others have {W}")
        W = a.shape[0]
        if not np.all(np.isfinite(a)):
            raise ParameterError(f"{name}.{f}", "non-finite values")


@dataclass(frozen=True, eq=False)
class StackedExo:
    """``W`` exoskeleton parameter sets as arrays with a leading ``(W, 1)`` (broadcast over points).

    Attributes:
        d: ``(W, 1, 7, 3)`` translations ``d_1 .. d_7`` [m].
        R: ``(W, 1, 7, 3, 3)`` constant rotations ``R_1 .. R_7`` [-].
        lower: ``(W, 1, 6)`` joint lower limits [rad].
        upper: ``(W, 1, 6)`` joint upper limits [rad].
    """

    d: np.ndarray
    R: np.ndarray
    lower: np.ndarray
    upper: np.ndarray

    def __post_init__(self) -> None:
        _check_stack("exo", {"d": (self.d, (7, 3)), "R": (self.R, (7, 3, 3)),
                             "lower": (self.lower, (6,)), "upper": (self.upper, (6,))})

    @classmethod
    def from_params(cls, exos: Sequence[ExoParams]) -> StackedExo:
        """Stack ``exos`` (one entry per population member).

        Raises:
            ParameterError: for an empty sequence.
        """
        if len(exos) == 0:
            raise ParameterError("exo", "no exoskeleton parameters to stack (empty sequence)")
        d = np.array([[e.translations] for e in exos], dtype=float)
        R = np.array([[e.rotations] for e in exos], dtype=float)
        lo = np.array([[e.joint_lower] for e in exos], dtype=float)
        hi = np.array([[e.joint_upper] for e in exos], dtype=float)
        return cls(d, R, lo, hi)

    def take(self, sl: slice) -> StackedExo:
        """The members ``sl`` of the population."""
        return StackedExo(self.d[sl], self.R[sl], self.lower[sl], self.upper[sl])

    @functools.cached_property
    def soa(self) -> tuple[list[Vec], list[Mat | None]]:
        """``d_1..d_7`` and ``R_1..R_7`` as structure-of-arrays constants (cached)."""
        return ([_const_vec(self.d[..., i, :]) for i in range(7)],
                [_const_mat(self.R[..., i, :, :]) for i in range(7)])


@dataclass(frozen=True, eq=False)
class StackedWrist:
    """``W`` wrists (Eq. 31-33) as arrays with a leading ``(W, 1)``.

    Attributes:
        c_a: ``(W, 1)`` coupling constants of Eq. 33 [-].
        d_S: ``(W, 1, 3, 3)`` translations ``d_S1, d_S2, d_S3`` [m].
        R_S: ``(W, 1, 3, 3, 3)`` rotations ``R_S1, R_S2, R_S3`` [-].
    """

    c_a: np.ndarray
    d_S: np.ndarray
    R_S: np.ndarray

    def __post_init__(self) -> None:
        _check_stack("wrist", {"c_a": (self.c_a, ()), "d_S": (self.d_S, (3, 3)),
                               "R_S": (self.R_S, (3, 3, 3))})

    @classmethod
    def from_params(cls, wrists: Sequence[WristParams]) -> StackedWrist:
        """Stack ``wrists`` (one entry per population member).

        Raises:
            ParameterError: for an empty sequence.
        """
        if len(wrists) == 0:
            raise ParameterError("wrists", "no wrist parameters to stack (empty sequence)")
        c = np.array([[w.c_a] for w in wrists], dtype=float)
        d = np.array([[[w.d_S1, w.d_S2, w.d_S3]] for w in wrists], dtype=float)
        R = np.array([[[w.R_S1, w.R_S2, w.R_S3]] for w in wrists], dtype=float)
        return cls(c, d, R)

    def take(self, sl: slice) -> StackedWrist:
        """The members ``sl`` of the population."""
        return StackedWrist(self.c_a[sl], self.d_S[sl], self.R_S[sl])

    @functools.cached_property
    def soa(self) -> tuple[list[Vec], list[Mat | None]]:
        """``d_S1..d_S3`` and ``R_S1..R_S3`` as structure-of-arrays constants (cached)."""
        return ([_const_vec(self.d_S[..., i, :]) for i in range(3)],
                [_const_mat(self.R_S[..., i, :, :]) for i in range(3)])


# --------------------------------------------------------------------------------------------
# structure-of-arrays helpers: a vector is a list of 3 arrays, a matrix a list of 3 columns
# (each a vector). Every entry broadcasts over the (W, n) points; no 3x3 batched products, so
# every numpy operation runs over contiguous arrays. Constant entries that are exactly 0 for
# the whole population are None and skipped (the same sums, fewer operations).
# --------------------------------------------------------------------------------------------

Vec = list[Any]
Mat = list[Vec]


def _const_vec(v: np.ndarray) -> Vec:
    """``(W, 1, 3)`` constants -> vector of ``(W, 1)`` entries (None where all zero)."""
    return [None if not np.any(v[..., k]) else v[..., k] for k in range(3)]


def _const_mat(R: np.ndarray) -> Mat | None:
    """``(W, 1, 3, 3)`` constants -> matrix of columns; None for an exact identity."""
    if np.all(R == np.eye(3)):
        return None
    return [[None if not np.any(R[..., r, c]) else R[..., r, c] for r in range(3)]
            for c in range(3)]


def _add(a: Any, b: Any) -> Any:
    if a is None:
        return b
    if b is None:
        return a
    return a + b


def _mul(a: Any, b: Any) -> Any:
    return None if a is None or b is None else a * b


def _dot(u: Vec, v: Vec) -> Any:
    out = None
    for k in range(3):
        out = _add(out, _mul(u[k], v[k]))
    return out


def _mat_vec(C: Mat | None, v: Vec) -> Vec:
    """``C v`` (``C = None``: identity)."""
    if C is None:
        return list(v)
    out: Vec = [None, None, None]
    for k in range(3):
        if v[k] is None:
            continue
        for r in range(3):
            out[r] = _add(out[r], _mul(C[k][r], v[k]))
    return out


def _mat_tvec(C: Mat | None, v: Vec) -> Vec:
    """``Cᵀ v``."""
    return list(v) if C is None else [_dot(C[j], v) for j in range(3)]


def _mat_mat(C: Mat | None, K: Mat | None) -> Mat | None:
    """``C K``."""
    if K is None:
        return C
    return [_mat_vec(C, K[j]) for j in range(3)]


def _eye() -> Mat:
    return [[1.0 if r == c else None for r in range(3)] for c in range(3)]


def _rot_cols(C: Mat | None, c: np.ndarray, s: np.ndarray, axis: int) -> Mat:
    """``C @ R_axis(θ)`` from ``c = cos θ``, ``s = sin θ``: two columns mixed."""
    C = _eye() if C is None else C
    i, j = ((1, 2), (2, 0), (0, 1))[axis]
    out = list(C)
    a, b = C[i], C[j]
    out[i] = [_add(_mul(c, a[k]), _mul(s, b[k])) for k in range(3)]
    out[j] = [_add(_mul(c, b[k]), _mul(-s, a[k]) if a[k] is not None else None)
              for k in range(3)]
    return out


def _sub(a: Vec, b: Vec) -> Vec:
    return [_add(a[k], None if b[k] is None else -b[k]) for k in range(3)]


def _cross(a: Vec, b: Vec) -> Vec:
    def m(x: Any, y: Any, z: Any, w: Any) -> Any:
        p, q = _mul(x, y), _mul(z, w)
        return _add(p, None if q is None else -q)

    return [m(a[1], b[2], a[2], b[1]), m(a[2], b[0], a[0], b[2]), m(a[0], b[1], a[1], b[0])]


def _fill(out: np.ndarray, x: Any) -> None:
    out[...] = 0.0 if x is None else x


def _to_aos_vec(v: Vec, shape: tuple[int, ...]) -> np.ndarray:
    out = np.empty((*shape, 3))
    for k in range(3):
        _fill(out[..., k], v[k])
    return out


def _to_aos_mat(C: Mat, shape: tuple[int, ...]) -> np.ndarray:
    out = np.empty((*shape, 3, 3))
    for c in range(3):
        for r in range(3):
            _fill(out[..., r, c], C[c][r])
    return out


def _wrap(a: np.ndarray) -> np.ndarray:
    return (a + math.pi) % (2.0 * math.pi) - math.pi


# --------------------------------------------------------------------------------------------
# forward kinematics and Jacobians (generic Table-1 chain, stacked parameters)
# --------------------------------------------------------------------------------------------

_EXO_AXES = (2, 0, 0, 0, 1, 2)  # z, x, x, x, y, z (description.params.EXO_JOINT_AXES)


def _exo_soa(ex: StackedExo, c: list[np.ndarray], s: list[np.ndarray]
             ) -> tuple[Mat, Vec, list[Vec], list[Vec]]:
    """Generic chain of Table 1 (every ``R_i`` used): ``R_E2, p_E2``, joint axes and origins."""
    dv, Rm = ex.soa
    C: Mat | None = None
    p: Vec = [None, None, None]
    axes, origins = [], []
    for i in range(6):
        p = [_add(p[k], x) for k, x in enumerate(_mat_vec(C, dv[i]))]
        C = _rot_cols(_mat_mat(C, Rm[i]), c[i], s[i], _EXO_AXES[i])
        axes.append(C[_EXO_AXES[i]])
        origins.append(p)
    p = [_add(p[k], x) for k, x in enumerate(_mat_vec(C, dv[6]))]
    R = _mat_mat(C, Rm[6])
    assert R is not None
    return R, p, axes, origins


def _exo_jacobian_soa(p: Vec, axes: list[Vec], origins: list[Vec], shape: tuple[int, ...]
                      ) -> np.ndarray:
    J = np.empty((*shape, 6, 6))
    for i in range(6):
        v = _cross(axes[i], _sub(p, origins[i]))
        for k in range(3):
            _fill(J[..., k, i], v[k])
            _fill(J[..., 3 + k, i], axes[i][k])
    return J


def exo_pose_jacobian(ex: StackedExo, theta_e: np.ndarray
                      ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Pose of E2 in E1 and the exo Jacobian, generic chain of Table 1 (all ``R_i`` used).

    Args:
        ex: Stacked exoskeleton parameters (leading ``(W, 1)``).
        theta_e: ``(W, N, 6)`` joint angles [rad].

    Returns:
        ``(R_E2, p_E2, J_e)``: ``(W, N, 3, 3)``, ``(W, N, 3)`` [m] and ``(W, N, 6, 6)``, the
        twist ``[v; ω]`` of E2 per ``θ̇_e``, expressed in E1 (``v`` of the point E2). It is
        the LOCAL Jacobian of :func:`tawex_pin.kinematics.exo.exo_jacobian` rotated by ``R_E2``.
    """
    th = np.asarray(theta_e, dtype=float)
    shape = np.broadcast_shapes(th.shape[:-1], ex.d.shape[:2])
    c = [np.cos(th[..., i]) for i in range(6)]
    s = [np.sin(th[..., i]) for i in range(6)]
    R, p, axes, origins = _exo_soa(ex, c, s)
    return (_to_aos_mat(R, shape), _to_aos_vec(p, shape),
            _exo_jacobian_soa(p, axes, origins, shape))


def _wrist_soa(wr: StackedWrist, theta_a: np.ndarray) -> tuple[Mat, Vec, list[list[Any]]]:
    """Eq. 31-33 for stacked wrists: ``R_A2, p_A2`` and the 6x2 twist Jacobian (rows of
    columns ``[RUD, FE]``) in A1 at the point A2."""
    t1, t2 = theta_a[..., 0], theta_a[..., 1]
    ca = wr.c_a
    q = ((1.0 - ca) * t1, ca * t2, ca * t1, (1.0 - ca) * t2)  # Eq. 33: S θ_a
    cq = [np.cos(x) for x in q]
    sq = [np.sin(x) for x in q]
    dS, RS = wr.soa
    RS1 = RS[0]
    R1 = _rot_cols(RS1, cq[0], sq[0], 2)
    R2 = _rot_cols(R1, cq[1], sq[1], 0)
    p1 = dS[0]
    p3 = [_add(p1[k], x) for k, x in enumerate(_mat_vec(R2, dS[1]))]
    R3s = _mat_mat(R2, RS[1])
    assert R3s is not None
    R3 = _rot_cols(R3s, cq[2], sq[2], 2)
    R4 = _rot_cols(R3, cq[3], sq[3], 0)
    pa = [_add(p3[k], x) for k, x in enumerate(_mat_vec(R4, dS[2]))]
    Ra = _mat_mat(R4, RS[2])
    assert Ra is not None
    z1 = _eye()[2] if RS1 is None else RS1[2]
    va = (_cross(z1, _sub(pa, p1)), _cross(R1[0], _sub(pa, p1)))  # rz1, rx1
    vb = (_cross(R3s[2], _sub(pa, p3)), _cross(R3[0], _sub(pa, p3)))  # rz2, rx2
    wa, wb = (z1, R1[0]), (R3s[2], R3[0])
    one_m = 1.0 - ca
    fa, fb = (one_m, ca), (ca, one_m)  # RUD: (1-c) rz1 + c rz2; FE: c rx1 + (1-c) rx2
    J: list[list[Any]] = [[None, None] for _ in range(6)]
    for col in range(2):
        for k in range(3):
            J[k][col] = _add(_mul(fa[col], va[col][k]), _mul(fb[col], vb[col][k]))
            J[3 + k][col] = _add(_mul(fa[col], wa[col][k]), _mul(fb[col], wb[col][k]))
    return Ra, pa, J


def wrist_pose_jacobian(wr: StackedWrist, theta_a: np.ndarray
                        ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Pose of A2 in A1 (Eq. 31) and the wrist Jacobian for stacked wrists.

    Args:
        wr: Stacked wrists (leading ``(W, 1)``).
        theta_a: ``(N, 2)`` or ``(W, N, 2)`` [RUD, FE] [rad].

    Returns:
        ``(R_A2, p_A2, J_w)``: ``(W, N, 3, 3)``, ``(W, N, 3)`` [m], ``(W, N, 6, 2)``: the twist
        ``[v; ω]`` of A2 per ``θ̇_a`` in A1 (``v`` of the point A2), i.e. ``R_A2`` times the
        LOCAL Jacobian of :func:`tawex_pin.kinematics.wrist.wrist_jacobian`.
    """
    ta = np.asarray(theta_a, dtype=float)
    shape = np.broadcast_shapes(ta.shape[:-1], wr.c_a.shape)
    R, p, J = _wrist_soa(wr, ta)
    Jw = np.empty((*shape, 6, 2))
    for r in range(6):
        for col in range(2):
            _fill(Jw[..., r, col], J[r][col])
    return _to_aos_mat(R, shape), _to_aos_vec(p, shape), Jw


# --------------------------------------------------------------------------------------------
# the closed form
# --------------------------------------------------------------------------------------------


def _zero(x: Any) -> Any:
    return 0.0 if x is None else x


def _closed_form_soa(ex: StackedExo, Rt: Mat, pt: Vec) -> np.ndarray:
    d = ex.d
    dv, Rm = ex.soa
    R1, R7 = Rm[0], Rm[6]
    # Q = R_1ᵀ R_t R_7ᵀ as entries q[r][c]
    X = Rt if R1 is None else [_mat_tvec(R1, Rt[j]) for j in range(3)]  # columns of R_1ᵀ R_t
    if R7 is None:
        q = [[X[c][r] for c in range(3)] for r in range(3)]
    else:  # (X R_7ᵀ)[r, c] = Σ_k X[r, k] R_7[c, k]
        q = [[_dot([X[k][r] for k in range(3)], [R7[k][c] for k in range(3)])
              for c in range(3)] for r in range(3)]
    Qc: Mat = [[q[r][c] for r in range(3)] for c in range(3)]
    P = _sub(_mat_tvec(R1, _sub(pt, dv[0])), _mat_vec(Qc, dv[6]))
    P = [_zero(x) for x in P]
    q = [[_zero(x) for x in row] for row in q]
    d6 = d[..., 5, :]
    A = P[0] - d6[..., 2] * q[0][2]
    B = P[1] - d6[..., 2] * q[1][2]
    D = d[..., 1, 0] + d[..., 2, 0] + d[..., 3, 0] + d[..., 4, 0]
    dx6 = d6[..., 0]
    Rn = np.hypot(A, B)
    q02, q12 = q[0][2], q[1][2]
    with np.errstate(divide="ignore", invalid="ignore"):
        # θ1 = ψ - σ1 α with a = cos α, sin α = sqrt(1 - a²) >= 0 (the chosen root): then
        # cos θ1, sin θ1 are algebraic in a and g(θ1) = 0 reads h(a) = R a - D - d_x6 cos θ5 = 0;
        # Newton on a from cos θ5 = 1, every point at once, no trigonometry in the loop
        cps, sps = A / Rn, B / Rn
        sg = SHOULDER_SIGN
        a = np.clip((D + dx6) / Rn, -1.0, 1.0)
        for _ in range(_THETA1_NEWTON):
            sa = np.sqrt(1.0 - a * a)
            c1 = cps * a + sg * sps * sa
            s1 = sps * a - sg * cps * sa
            s5 = c1 * q02 + s1 * q12
            c5 = np.sqrt(np.maximum(1.0 - s5 * s5, 0.0))
            dsa = -a / sa
            ds5 = q02 * (cps + sg * sps * dsa) + q12 * (sps - sg * cps * dsa)
            h = Rn * a - D - dx6 * c5
            a = np.clip(a - h / (Rn + dx6 * s5 * ds5 / c5), -1.0, 1.0)
        sa = np.sqrt(1.0 - a * a)
        c1 = cps * a + sg * sps * sa
        s1 = sps * a - sg * cps * sa
        s5 = c1 * q02 + s1 * q12
        c5 = np.sqrt(np.maximum(1.0 - s5 * s5, 0.0))
        g = A * c1 + B * s1 - D - dx6 * c5
        reach = np.abs(g) <= 1e-12 * np.maximum(Rn, 1.0)
        reach &= (B * c1 - A * s1) * SHOULDER_SIGN > 0.0  # R sin(ψ - θ1): the chosen root
        th1 = np.arctan2(s1, c1)
        # wrist: M = R_z(-θ1) Q = R_x(φ) R_y(θ5) R_z(θ6)
        th5 = np.arctan2(s5, c5)
        th6 = np.arctan2(-(c1 * q[0][1] + s1 * q[1][1]), c1 * q[0][0] + s1 * q[1][0])
        m12, m22 = c1 * q[1][2] - s1 * q[0][2], q[2][2]  # -sin φ cos θ5, cos φ cos θ5
        phi = np.arctan2(-m12, m22)
        # planar 2R in the y-z plane of joint 1's frame
        cm = np.hypot(m12, m22)
        cp, sp = m22 / cm, -m12 / cm
        wy = d[..., 4, 1] + d6[..., 1]  # y, z of w = d_5 + R_y(θ5) d_6
        wz = d[..., 4, 2] - s5 * d6[..., 0] + c5 * d6[..., 2]
        qy = -s1 * P[0] + c1 * P[1] - d[..., 1, 1] - (cp * wy - sp * wz)
        qz = P[2] - d[..., 1, 2] - (sp * wy + cp * wz)
        L3 = np.hypot(d[..., 2, 1], d[..., 2, 2])
        L4 = np.hypot(d[..., 3, 1], d[..., 3, 2])
        a3 = np.arctan2(d[..., 2, 2], d[..., 2, 1])
        a4 = np.arctan2(d[..., 3, 2], d[..., 3, 1])
        cd = (qy * qy + qz * qz - L3 * L3 - L4 * L4) / (2.0 * L3 * L4)
        reach &= np.abs(cd) <= 1.0
        cd = np.clip(cd, -1.0, 1.0)
        delta = ELBOW_SIGN * np.arccos(cd)
        sd = ELBOW_SIGN * np.sqrt(1.0 - cd * cd)  # sin δ
        th2 = np.arctan2(qz, qy) - np.arctan2(L4 * sd, L3 + L4 * cd) - a3
        th3 = delta - a4 + a3
        th4 = phi - th2 - th3
        shape = np.broadcast_shapes(*(np.shape(x) for x in (th1, th2, th3, th4, th5, th6)))
        out = np.empty((*shape, 6))
        for i, x in enumerate((th1, th2, th3, th4, th5, th6)):
            out[..., i] = x
        out = _wrap(out)
    out[~(reach & np.all(np.isfinite(out), axis=-1))] = np.nan
    return out


def closed_form_closure(ex: StackedExo, R_t: np.ndarray, p_t: np.ndarray) -> np.ndarray:
    """Closed-form closure ``T_E1,E2(θ_e) = (R_t, p_t)`` (``docs/closure.md``), branch
    (:data:`SHOULDER_SIGN`, :data:`ELBOW_SIGN`, ``cos θ5 > 0``).

    Only valid when :func:`has_closed_form` holds for every member of ``ex`` (not checked
    here). No iteration over points; ``θ1`` is refined by a fixed number of vectorised steps.

    Args:
        ex: Stacked exoskeleton parameters (leading ``(W, 1)``).
        R_t: ``(W, N, 3, 3)`` target rotations of E2 in E1.
        p_t: ``(W, N, 3)`` target positions [m].

    Returns:
        ``(W, N, 6)`` joint angles wrapped into [-pi, pi) [rad]; NaN where the target is out of
        reach (no root in ``θ1`` on the branch, or the 2R triangle cannot close).
    """
    R_t = np.asarray(R_t, dtype=float)
    p_t = np.asarray(p_t, dtype=float)
    Rt: Mat = [[R_t[..., r, c] for r in range(3)] for c in range(3)]
    return _closed_form_soa(ex, Rt, [p_t[..., k] for k in range(3)])


# --------------------------------------------------------------------------------------------
# input Jacobian with the singularity test, batched
# --------------------------------------------------------------------------------------------


def input_jacobian_batch(J_e: np.ndarray, J_w: np.ndarray,
                         singular_ratio: float = SINGULAR_RATIO, rows: int | None = None
                         ) -> tuple[np.ndarray, np.ndarray]:
    """Full ``∂θ_e/∂θ_a = J_e^{-1} J_w`` (Eq. 12-13) and the regularity mask, batched.

    The singularity test is ``σ_min/σ_max >= singular_ratio`` of ``J_e``, decided without an
    SVD where possible: with ``κ_F = ||J_e||_F ||J_e^{-1}||_F`` and ``κ_2 <= κ_F <= n κ_2``,
    ``κ_F <= 0.5/σ`` is regular and ``κ_F >= 2n/σ`` singular; only the undecided (or
    non-invertible) matrices get an SVD, so the verdict is the SVD test's. Both Jacobians must
    be twists of the same frame expressed in the same (any orthonormal) basis.

    Args:
        J_e: ``(..., 6, 6)`` exo Jacobians.
        J_w: ``(..., 6, k)`` wrist Jacobians.
        singular_ratio: Threshold on ``σ_min/σ_max``.
        rows: Only the first ``rows`` rows of ``X`` (2: ``J_eps_u``); None: all.

    Returns:
        ``(X, regular)``: ``(..., 6 or rows, k)`` (NaN where not regular) and the mask.
    """
    n = J_e.shape[-1]
    shape = J_e.shape[:-2]
    if np.isfinite(J_e).all() and np.isfinite(J_w).all():  # (one pass, the usual case)
        finite = np.ones(shape, bool)
        Je, Jw = J_e, J_w
    else:
        finite = (np.all(np.isfinite(J_e), axis=(-2, -1))
                  & np.all(np.isfinite(J_w), axis=(-2, -1)))
        Je = np.where(finite[..., None, None], J_e, np.eye(n))
        Jw = np.where(finite[..., None, None], J_w, 0.0)
    try:
        inv = np.linalg.inv(Je)
    except np.linalg.LinAlgError:  # an exactly singular matrix somewhere: all by SVD
        inv = np.full_like(Je, np.nan)
    with np.errstate(invalid="ignore", over="ignore"):
        kappa = np.sqrt(np.einsum("...ij,...ij->...", Je, Je)
                        * np.einsum("...ij,...ij->...", inv, inv))
    inv_ok = np.isfinite(kappa)
    regular = inv_ok & (kappa <= 0.5 / singular_ratio)
    undecided = ~regular & ~(inv_ok & (kappa >= 2.0 * n / singular_ratio))
    if np.any(undecided):
        sv = np.linalg.svd(Je[undecided], compute_uv=False)
        ok_u = sv[..., -1] >= singular_ratio * np.maximum(sv[..., 0], 1e-300)
        regular[undecided] = ok_u
        need = np.zeros(shape, bool)
        need[undecided] = ok_u & ~inv_ok[undecided]
        if np.any(need):
            inv[need] = np.linalg.inv(Je[need])
    regular &= finite
    X = (inv if rows is None else inv[..., :rows, :]) @ Jw
    X[~regular] = np.nan
    return X, regular


# --------------------------------------------------------------------------------------------
# closures of a population on a set of points
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class BatchClosure:
    """Closed-form closures of ``W`` parameter sets at ``N`` wrist configurations.

    Attributes:
        theta_e: ``(W, N, 6)`` joint angles [rad], NaN where not ``valid``.
        residual: ``(W, N)`` closure residual norm ``||[p_E2 - p_A2; log3(R_A2^T R_E2)]||``
            (m and rad) of the forward kinematics at ``theta_e``; inf where out of reach.
        valid: ``(W, N)`` reachable, residual <= :data:`CLOSED_FORM_TOL`, regular (``σ_min/
            σ_max >= SINGULAR_RATIO``) and within the joint limits.
        J_eps_u: ``(W, N, 2, 2)`` input Jacobians (rows joints 1, 2; columns RUD, FE), NaN
            where not valid.
    """

    theta_e: np.ndarray
    residual: np.ndarray
    valid: np.ndarray
    J_eps_u: np.ndarray


def _rotation_angle_between(Ra: Mat, Rb: Mat) -> np.ndarray:
    """``|log3(Raᵀ Rb)|`` [rad] from the skew part and the trace (accurate for small angles)."""
    E = [[_zero(_dot(Ra[r], Rb[c])) for c in range(3)] for r in range(3)]  # E[r][c]
    sin = 0.5 * np.sqrt((E[2][1] - E[1][2]) ** 2 + (E[0][2] - E[2][0]) ** 2
                        + (E[1][0] - E[0][1]) ** 2)
    cos = 0.5 * (E[0][0] + E[1][1] + E[2][2] - 1.0)
    return np.arctan2(sin, cos)


def _closure_slice(exs: StackedExo, wrs: StackedWrist, ta: np.ndarray, singular_ratio: float
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    shape = np.broadcast_shapes(ta.shape[:-1], wrs.c_a.shape, exs.d.shape[:2])
    Rt, pt, Jw_soa = _wrist_soa(wrs, ta)
    th = _closed_form_soa(exs, Rt, pt)
    reach = ~np.isnan(th[..., 0])
    th_safe = np.where(reach[..., None], th, 0.0)
    c = [np.cos(th_safe[..., i]) for i in range(6)]
    s = [np.sin(th_safe[..., i]) for i in range(6)]
    Rc, pc, axes, origins = _exo_soa(exs, c, s)
    dp = [_zero(x) for x in _sub(pc, pt)]
    res = np.sqrt(dp[0] ** 2 + dp[1] ** 2 + dp[2] ** 2 + _rotation_angle_between(Rt, Rc) ** 2)
    res = np.where(reach, np.broadcast_to(res, shape), np.inf)
    ok = reach & (res <= CLOSED_FORM_TOL)
    ok &= ~np.any((th_safe < exs.lower - 1e-12) | (th_safe > exs.upper + 1e-12), axis=-1)
    J_e = _exo_jacobian_soa(pc, axes, origins, shape)
    J_w = np.empty((*shape, 6, 2))
    for r in range(6):
        for col in range(2):
            _fill(J_w[..., r, col], Jw_soa[r][col])
    X, regular = input_jacobian_batch(J_e, J_w, singular_ratio, rows=2)
    ok &= regular
    return (np.where(ok[..., None], th, np.nan), res, ok,
            np.where(ok[..., None, None], X, np.nan))


def closure_batch(ex: StackedExo, wr: StackedWrist, theta_a: np.ndarray,
                  singular_ratio: float = SINGULAR_RATIO, chunk: int = 4096) -> BatchClosure:
    """Closed-form closure, residual check and ``J_eps_u`` of a population at many points.

    Args:
        ex: ``W`` exoskeletons (each with :func:`has_closed_form`), or one (``W = 1``) shared.
        wr: ``W`` wrists.
        theta_a: ``(N, 2)`` [RUD, FE] [rad], the same points for every member.
        singular_ratio: Singularity threshold of :func:`input_jacobian_batch`.
        chunk: Work in slices of about this many (member, point) pairs (cache-sized: 4096
            was the fastest of 1024..32768 on the 2-core machine).

    Returns:
        The :class:`BatchClosure` of all ``W x N`` pairs.

    Raises:
        ParameterError: for a number of exoskeletons that is neither 1 nor ``W``, or
            ``theta_a`` that is not a finite ``(N, 2)`` array.
    """
    W = wr.c_a.shape[0]
    if ex.d.shape[0] not in (1, W):
        raise ParameterError("exo", f"{ex.d.shape[0]} exoskeletons for {W} wrists (give 1 or "
                                    f"{W})")
    ta = np.asarray(theta_a, dtype=float)[None]
    if ta.ndim != 3 or ta.shape[-1] != 2 or not np.all(np.isfinite(ta)):
        raise ParameterError("theta_a", f"expected finite (N, 2) [RUD, FE] values [rad], got "
                                        f"shape {ta.shape[1:]}")
    N = ta.shape[1]
    TH = np.empty((W, N, 6))
    RES = np.empty((W, N))
    OK = np.empty((W, N), bool)
    JEU = np.empty((W, N, 2, 2))
    n_pts = min(N, max(1, chunk))  # points per slice
    step = max(1, chunk // n_pts)  # members per slice
    for w0 in range(0, W, step):
        sl = slice(w0, min(W, w0 + step))
        exs = ex if ex.d.shape[0] == 1 else ex.take(sl)
        wrs = wr.take(sl)
        for n0 in range(0, N, n_pts):
            sp = slice(n0, min(N, n0 + n_pts))
            th, res, ok, jeu = _closure_slice(exs, wrs, ta[:, sp], singular_ratio)
            TH[sl, sp] = th
            RES[sl, sp] = res
            OK[sl, sp] = ok
            JEU[sl, sp] = jeu
    return BatchClosure(theta_e=TH, residual=RES, valid=OK, J_eps_u=JEU)
