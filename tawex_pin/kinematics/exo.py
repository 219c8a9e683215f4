"""Exoskeleton forward kinematics, LOCAL Jacobian and inverse kinematics (paper Table 1, Eq. 11).

Everything here is batched numpy over leading axes: the chain of Table 1 has six revolute
joints, so its forward kinematics and LOCAL Jacobian are a few small matrix products; doing
them for a whole grid at once is what makes the workspace maps fast. The Pinocchio model
(:mod:`tawex_pin.model`) realises the same chain and the tests check one against the other.

The singularity measure of the whole package lives here: ``σ_min/σ_max`` of the 6x6 exo
Jacobian, singular below :data:`SINGULAR_RATIO` (closure, input Jacobian, constrained dynamics
and simulator all use it).
"""

from __future__ import annotations

import functools

import numpy as np

from ..description.params import EXO_JOINT_AXES, ExoParams
from ..exceptions import ClosureError
from ..rotations import AXIS_ROT, AXIS_VEC, cross3, local_columns, log3, right_jacobian_inv

__all__ = [
    "SINGULAR_RATIO",
    "exo_fk",
    "exo_ik",
    "exo_jacobian",
    "exo_joint_frames",
    "identity_rotations",
    "is_regular",
    "sigma_ratio",
]

_EYE = np.eye(3)
_EYE.setflags(write=False)

SINGULAR_RATIO = 1e-8
"""The one singularity threshold: a configuration is singular when ``σ_min/σ_max`` of the 6x6
exo Jacobian (:func:`sigma_ratio`) is below it. The paper preset's workspace stays above 2e-3,
so this only catches true singularities, far below any controllable pose."""


def exo_joint_frames(exo: ExoParams, theta_e: np.ndarray
                     ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Poses in E1 of the frames L1..L6 and E2.

    Args:
        exo: Exoskeleton parameters (Table 1).
        theta_e: ``(..., 6)`` joint angles [rad].

    Returns:
        ``(R_L, p_L, R_E2, p_E2)`` with ``R_L (..., 6, 3, 3)``, ``p_L (..., 6, 3)`` [m].
    """
    theta_e = np.asarray(theta_e, dtype=float)
    shape = theta_e.shape[:-1]
    R = np.broadcast_to(_EYE, (*shape, 3, 3)) if shape else _EYE
    p = np.zeros((*shape, 3))
    R_L = np.empty((*shape, 6, 3, 3))
    p_L = np.empty((*shape, 6, 3))
    d, Rc, ident = _chain_constants(exo)
    for i in range(6):
        p = p + R @ d[i]
        if not ident[i]:  # (R @ I is R: see identity_rotations)
            R = R @ Rc[i]
        R = R @ AXIS_ROT[EXO_JOINT_AXES[i]](theta_e[..., i])
        R_L[..., i, :, :] = R
        p_L[..., i, :] = p
    p_e2 = p + R @ exo.d_7
    R_e2 = R @ exo.R_7
    return R_L, p_L, R_e2, p_e2


def identity_rotations(rotations) -> tuple[bool, ...]:
    """Which of the constant rotations ``R_1 .. R_6`` of Table 1 are exactly the identity;
    the chain (:func:`exo_joint_frames`, the population route's frames) skips their product.

    ``R @ I`` (BLAS) is ``R``: each entry is one exact product ``R_mp * 1`` plus products
    ``R_mn * 0``, signed zeros, whose sum leaves a nonzero ``R_mp`` as it is. The frames of
    the chain are those products of rotations with angles; an entry of them that is exactly
    ``-0.0`` (``+0.0`` after the product) or a row with a NaN among finite entries (all NaN
    after it; only for a NaN angle) would differ, and then only until the next joint's rotation
    product, which sums every entry of a row into each of its entries, as ``@ I`` does. The
    last one, ``R_7``, is always applied (its product gives ``R_E2`` itself).
    """
    eye = np.eye(3)
    return tuple(bool(np.array_equal(R, eye)) for R in rotations[:6])


@functools.lru_cache(maxsize=16)
def _chain_constants(exo: ExoParams
                     ) -> tuple[tuple[np.ndarray, ...], tuple[np.ndarray, ...], tuple[bool, ...]]:
    """``(d_1 .. d_7, R_1 .. R_7, identity_rotations)`` of recent exoskeletons (the
    properties build their tuples per access; ``ExoParams`` hashes by identity and its arrays
    are read-only, so an entry cannot go stale)."""
    Rc = exo.rotations
    return exo.translations, Rc, identity_rotations(Rc)


def exo_fk(exo: ExoParams, theta_e: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Pose ``(R, p)`` of E2 in E1, ``T_E1,E2(θ_e)`` of Table 1."""
    _, _, R, p = exo_joint_frames(exo, theta_e)
    return R, p


def _exo_jacobian_from_frames(R_L, p_L, R_e2, p_e2) -> np.ndarray:
    axes = np.stack([R_L[..., i, :, :] @ AXIS_VEC[EXO_JOINT_AXES[i]] for i in range(6)],
                    axis=-2)  # (..., 6, 3) in E1
    v = cross3(axes, p_e2[..., None, :] - p_L)
    return local_columns(R_e2, v, axes)  # [R_e2ᵀ vᵀ; R_e2ᵀ axesᵀ]


def exo_jacobian(exo: ExoParams, theta_e: np.ndarray) -> np.ndarray:
    """LOCAL Jacobian of E2 relative to E1, ``(..., 6, 6)``: ``[v; ω]`` of E2 in E2 per ``θ̇_e``.

    Up to the frame choice this is ``J_λ,e,s`` of Eq. 11 (the E2 = A2 fixture rows).
    """
    return _exo_jacobian_from_frames(*exo_joint_frames(exo, theta_e))


def sigma_ratio(J_e: np.ndarray) -> np.ndarray:
    """``σ_min/σ_max`` of (batched) exo Jacobians, 0 for a zero matrix."""
    s = np.linalg.svd(J_e, compute_uv=False)
    return s[..., -1] / np.maximum(s[..., 0], 1e-300)


def is_regular(J_e: np.ndarray) -> np.ndarray:
    """The verdict ``sigma_ratio(J_e) >= SINGULAR_RATIO`` of batched ``(..., n, n)`` Jacobians,
    by an SVD only where a determinant bound cannot decide.

    With ``σ_1 >= ... >= σ_n``: ``σ_n = |det J| / (σ_1 ... σ_{n-1})`` and, by the AM-GM
    inequality, ``σ_1 ... σ_{n-1} <= (||J||_F² / (n-1))^{(n-1)/2}``; with ``σ_1 <= ||J||_F``,
    ``σ_n/σ_1 >= |det J| (n-1)^{(n-1)/2} / ||J||_F^n`` (Guggenheimer, Edelman & Johnson 1995;
    the bound of :meth:`~tawex_pin.kinematics.closure.InputJacobianSolver.leading_inverse_rows`).
    A matrix whose bound is at least twice :data:`SINGULAR_RATIO` is regular (the margin covers
    the rounding of the LU determinant and of the SVD, ~1e-16 relative here, so the SVD test
    says regular too); every other one (near-singular, singular, non-finite) gets the SVD
    test itself, so the verdict is the SVD's. On the paper's workspace the bound is ~1e-4: a
    ~8x cheaper test than the SVD of every matrix.
    """
    J_e = np.asarray(J_e, dtype=float)
    n = J_e.shape[-1]
    with np.errstate(all="ignore"):
        det = np.abs(np.linalg.det(J_e)) if J_e.size else np.zeros(J_e.shape[:-2])
        fro2 = np.einsum("...ij,...ij->...", J_e, J_e)
        out = np.asarray((fro2 < 1e30) & np.isfinite(det) & (det > 0.0) & (
            det * float(n - 1) ** (0.5 * (n - 1)) >= 2.0 * SINGULAR_RATIO * fro2 ** (0.5 * n)))
    rest = ~out
    if np.any(rest):
        out[rest] = sigma_ratio(J_e[rest]) >= SINGULAR_RATIO
    return out


def exo_ik(exo: ExoParams, R_t: np.ndarray, p_t: np.ndarray, theta_e0: np.ndarray,
           iters: int = 12, tol: float = 1e-12) -> np.ndarray:
    """Batched Newton inverse kinematics of the exoskeleton: ``T_E1,E2(θ_e) = (R_t, p_t)``.

    Args:
        exo: Exoskeleton parameters.
        R_t: ``(..., 3, 3)`` target rotations.
        p_t: ``(..., 3)`` target positions [m].
        theta_e0: ``(..., 6)`` initial guesses [rad] (e.g. the previous sample).
        iters: Newton iterations.
        tol: Stop when every residual norm is below this.

    Raises:
        ClosureError: when Newton does not converge (residual above 1e-9).
    """
    th = np.array(theta_e0, dtype=float, copy=True)
    res = np.inf
    for _ in range(iters):
        # the frames give the pose and, if a step is needed, the Jacobian at the same θ_e
        # (exo_fk and exo_jacobian each computed them: the same numbers, one chain)
        frames = exo_joint_frames(exo, th)
        R, p = frames[2], frames[3]
        phi = log3(np.swapaxes(R_t, -1, -2) @ R)
        e = np.concatenate([p - p_t, phi], axis=-1)
        res = float(np.max(np.linalg.norm(e, axis=-1)))
        if res < tol:
            break
        J = _exo_jacobian_from_frames(*frames)
        A = np.concatenate([R @ J[..., :3, :], right_jacobian_inv(phi) @ J[..., 3:, :]],
                           axis=-2)
        th = th - np.linalg.solve(A, e[..., None])[..., 0]
    if res > 1e-9:
        raise ClosureError(f"exoskeleton IK did not converge (residual {res:.3g})",
                           residual=res, reason="not_converged")
    return th
