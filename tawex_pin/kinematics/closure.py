"""Loop closure and the input Jacobian (paper Sec. 3.1, Eq. 3, 11-13, 28).

Batched numpy over leading axes on the exoskeleton chain of :mod:`.exo`; the Pinocchio model
(:mod:`tawex_pin.model`) realises the same chains and the tests check one against the other.

Closure (Eq. 3): for a wrist configuration ``θ_a`` find ``θ_e`` with ``T_E1,E2(θ_e) =
T_A1,A2(θ_a)`` (with ``E1 = A1``). Residual: the norm of ``[p_E2 - p_A2 (m); log3(R_A2^T R_E2)
(rad)]``. Newton steps use the ``J_r^{-1}``-corrected rotation Jacobian (quadratic
convergence). The elbow-raised branch is the one of the authors' zero pose (0, 45, -90, 45, 0,
0) deg at ``θ_a = 0``: picked explicitly by the closed form (:mod:`.closed_form`) where the
exoskeleton has its structure, else reached by Newton continuation from that pose.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from ..checks import MAX_ANGLE_DEG, warn_outside_range
from ..description.params import ExoParams, Params
from ..exceptions import ClosureError, ParameterError
from ..rotations import log3, right_jacobian_inv
from . import closed_form as _cf
from .exo import (
    SINGULAR_RATIO,
    _exo_jacobian_from_frames,
    exo_jacobian,
    exo_joint_frames,
    is_regular,
    sigma_ratio,
)
from .wrist import wrist_jacobian, wrist_kinematics, wrist_transform

__all__ = [
    "CLOSURE_METHODS",
    "ELBOW_RAISED_GUESS",
    "ClosureGrid",
    "ClosureSolution",
    "InputJacobianSolver",
    "closed_form_grids",
    "closure_residual",
    "input_jacobian",
    "resolve_closure_method",
    "solve_closure",
    "solve_closure_grid",
    "wrap_angles",
]

#: Initial guess of the elbow-raised branch at θ_a = 0 (authors' joint zero offsets) [rad].
ELBOW_RAISED_GUESS = np.radians([0.0, 45.0, -90.0, 45.0, 0.0, 0.0])

MAX_ANGLE = math.radians(MAX_ANGLE_DEG)
"""Largest ``|θ_a|`` component :func:`solve_closure` accepts [rad] (pi): beyond it the request
is refused at once instead of walked to in 2-degree steps."""

RESIDUAL_TOL = 1e-12
"""Newton stops when the closure residual is below this (target of the issue: 1e-10)."""
CLOSURE_METHODS = ("auto", "closed_form", "newton")
"""Closure methods of :func:`solve_closure` and :func:`solve_closure_grid`."""


def input_jacobian(exo: ExoParams, theta_e: np.ndarray, J_w: np.ndarray) -> np.ndarray:
    """The 2x2 input Jacobian ``J_eps_u = ∂θ_e,(1,2) / ∂θ_a`` along the closure (Eq. 12-13, 28).

    From the fixture ``E2 = A2``: ``J_e(θ_e) θ̇_e = J_w θ̇_a`` (both LOCAL twists of the same
    frame), so ``θ̇_e = J_e^{-1} J_w θ̇_a`` and ``J_eps_u`` is its first two rows. ``J_eps_u^T``
    maps the actuator torques to generalised wrist torques (Eq. 28, 30).

    Args:
        exo: Exoskeleton parameters.
        theta_e: ``(..., 6)`` closed exoskeleton configuration [rad].
        J_w: ``(..., 6, 2)`` LOCAL twist Jacobian of A2 per wrist coordinate (true:
            :func:`~tawex_pin.wrist.wrist_jacobian`; estimated: from the identification).

    Raises:
        ClosureError: if the exoskeleton Jacobian is singular (``σ_min < SINGULAR_RATIO σ_max``
            at some pose).
    """
    J_e = exo_jacobian(exo, theta_e)
    J_w = np.asarray(J_w, dtype=float)
    if J_e.ndim == 2 and J_w.ndim == 2:  # one pose: the same test without the SVD
        return InputJacobianSolver(J_e.shape[0])(J_e, J_w, theta_e)
    if J_w.shape[-2:] != (6, 2) or J_e.shape[:-2] != np.broadcast_shapes(J_e.shape[:-2],
                                                                          J_w.shape[:-2]):
        return _solve_rows(J_e, J_w, theta_e)[..., :2, :]  # (numpy's broadcasting errors)
    # a batch: the SVD test decided by the Frobenius bracket (closed_form.input_jacobian_batch),
    # the checked path (which raises with the SVD's numbers) only when some pose fails it
    X, regular = _cf.input_jacobian_batch(J_e, np.broadcast_to(J_w, (*J_e.shape[:-2], 6, 2)),
                                          SINGULAR_RATIO, rows=2)
    if not np.all(regular):
        return _solve_rows(J_e, J_w, theta_e)[..., :2, :]
    return X


def _check_not_singular(J_e: np.ndarray, where: object, residual: float = float("nan")
                        ) -> None:
    """The one singularity test of the closure and the input Jacobian (SVD):
    ``σ_min < SINGULAR_RATIO σ_max`` of the 6x6 exo Jacobian raises.

    Args:
        J_e: ``(..., 6, 6)`` exo Jacobian(s).
        where: The wrist configuration [rad] (named in the message when it is a 2-vector).
        residual: Closure residual attached to the error.
    """
    if not np.all(np.isfinite(J_e)):
        raise ClosureError("exoskeleton Jacobian is not finite (non-finite theta_e?)",
                           theta_a=where, residual=residual, reason="not_converged")
    ratio = sigma_ratio(J_e)
    if np.any(ratio < SINGULAR_RATIO):
        at = ""
        if isinstance(where, np.ndarray) and where.shape == (2,):
            at = f"closure at theta_a = {np.degrees(where).round(3).tolist()} deg: "
        raise ClosureError(
            f"{at}exoskeleton Jacobian is singular (sigma_min/sigma_max = "
            f"{float(np.min(ratio)):.3g})", theta_a=where, residual=residual, reason="singular")


def _solve_rows(J_e: np.ndarray, J_w: np.ndarray, where: object) -> np.ndarray:
    _check_not_singular(J_e, where)
    if not np.all(np.isfinite(J_w)):
        raise ClosureError("wrist Jacobian J_w is not finite", theta_a=where,
                           reason="not_converged")
    return np.linalg.solve(J_e, J_w)


class InputJacobianSolver:
    """``J_eps_u = [J_e^{-1} J_w]_{1:2}`` at one pose, with the singularity test of
    :func:`input_jacobian`, for real-time loops (~5 µs instead of ~16 µs).

    The test is ``σ_min < SINGULAR_RATIO σ_max`` of the 6x6 ``J_e``; an SVD costs ~7 µs for
    one matrix. Here one LU solve with the right-hand side ``[J_w | I]`` also gives
    ``J_e^{-1}``, and ``κ_F = ||J_e||_F ||J_e^{-1}||_F`` brackets ``κ_2 = σ_max/σ_min`` by
    ``κ_2 <= κ_F <= n κ_2``. Only where the bracket (with a factor-2 margin for rounding)
    cannot decide, or the LU fails, does the SVD run, so the verdict is the SVD test's.
    :meth:`leading_inverse_rows` is the cheaper test of the fused route of
    :class:`~tawex_pin.control.IdentifiedJacobian`. Holds the LAPACK routine, the identity and
    work buffers; no other state.
    """

    __slots__ = ("_e01", "_eye", "_gej", "_gesv", "_n", "_rhs")

    def __init__(self, n: int = 6) -> None:
        """Args: n: size of ``J_e``."""
        from scipy.linalg.lapack import dgesv  # scipy.linalg costs ~0.2 s to import: not at
        # module import (fit.py loads it anyway)

        self._gesv = dgesv
        self._n = n
        self._eye = np.eye(n)
        self._rhs: dict[int, np.ndarray] = {}  # [· | I] buffers (Fortran order) per width k
        self._e01 = np.asfortranarray(self._eye[:, :2])
        self._gej = float(n - 1) ** (0.5 * (n - 1))  # (n-1)^((n-1)/2) of leading_inverse_rows

    def leading_inverse_rows(self, J_e: np.ndarray, fro2: float | None = None
                             ) -> list[list[float]] | None:
        """The first two rows of ``J_e^{-1}``, transposed (``n`` pairs of floats), when a cheap
        bound proves ``J_e`` regular; ``None`` otherwise (then :meth:`__call__` decides).

        One LU solve of ``J_e^T Y = [e_1 e_2]``. The bound (Guggenheimer, Edelman & Johnson
        1995): with ``σ_1 >= ... >= σ_n``, ``σ_n = |det J_e| / (σ_1 ... σ_{n-1})`` and, by the
        AM-GM inequality, ``σ_1 ... σ_{n-1} <= (||J_e||_F² / (n-1))^{(n-1)/2}``; with
        ``σ_1 <= ||J_e||_F``:

        ``σ_min/σ_max >= |det J_e| (n-1)^{(n-1)/2} / ||J_e||_F^n``,

        ``|det J_e|`` from the LU's diagonal. Regular is declared when this lower bound is at
        least twice ``SINGULAR_RATIO`` (the margin covers the rounding of the LU, whose backward
        error is ~1e-15 of ``||J_e||``); so it never says regular where the SVD test says
        singular. On the paper's workspace the bound is ~1e-4 against 1e-8: the SVD runs only
        near singular poses. ``None`` also for an exact zero pivot or non-finite numbers.

        Args:
            J_e: ``(n, n)`` exoskeleton Jacobian.
            fro2: An upper bound on ``||J_e||_F²`` valid for every configuration (e.g. from the
                chain's geometry), used instead of computing it; any upper bound keeps the
                verdict (a larger one only decides fewer poses).
        """
        lu, _, y, info = self._gesv(J_e.T, self._e01)
        if info != 0:
            return None
        if self._n == 6:
            d0, d1, d2, d3, d4, d5 = lu.diagonal().tolist()
            det = d0 * d1 * d2 * d3 * d4 * d5
        else:
            det = math.prod(lu.diagonal().tolist())
        if fro2 is None:
            fro2 = float(np.vdot(J_e, J_e))
        if not (fro2 < 1e30 and math.isfinite(det) and  # (no overflow below; False for nan)
                abs(det) * self._gej >= 2.0 * SINGULAR_RATIO * fro2 ** (0.5 * self._n)):
            return None
        rows: list[list[float]] = y.tolist()
        return rows

    def __call__(self, J_e: np.ndarray, J_w: np.ndarray, where: object = None) -> np.ndarray:
        """First two rows of ``J_e^{-1} J_w`` (a fresh ``(2, k)`` array).

        Args:
            J_e: ``(n, n)`` exoskeleton Jacobian.
            J_w: ``(n, k)`` wrist Jacobian.
            where: Attached to the error as ``theta_a``.

        Raises:
            ClosureError: ``reason="singular"`` when ``σ_min < SINGULAR_RATIO σ_max``;
                ``"not_converged"`` for a non-finite ``J_e`` or ``J_w``.
        """
        n, k = self._n, J_w.shape[1]
        rhs = self._rhs.get(k)
        if rhs is None:
            rhs = self._rhs[k] = np.asfortranarray(np.concatenate((np.zeros((n, k)),
                                                                   self._eye), axis=1))
        rhs[:, :k] = J_w  # dgesv copies its inputs (overwrite_b=0): the buffer stays [· | I]
        _, _, x, info = self._gesv(J_e, rhs)
        if info == 0:
            inv = x[:, k:]
            kappa = math.sqrt(float(np.vdot(J_e, J_e)) * float(np.vdot(inv, inv)))
            if kappa <= 0.5 / SINGULAR_RATIO:  # κ_2 <= κ_F: regular
                out = x[:2, :k].copy()
                if math.isfinite(sum(out.ravel().tolist())):
                    return out
                # a non-finite J_w: the checked path below raises
            if kappa >= 2.0 * n / SINGULAR_RATIO:  # κ_2 >= κ_F / n: singular
                _check_not_singular(J_e, where)  # (raises, with the SVD's ratio)
        # undecided (or an exact zero pivot, or not finite): exactly input_jacobian's path
        return _solve_rows(J_e, J_w, where)[:2].copy()


def _residual_vec(exo: ExoParams, R_t, p_t, theta_e):
    R_L, p_L, R_c, p_c = exo_joint_frames(exo, theta_e)
    phi = log3(np.swapaxes(R_t, -1, -2) @ R_c)
    dp = p_c - p_t
    return np.concatenate([dp, phi], axis=-1), (R_L, p_L, R_c, p_c), phi


def closure_residual(params: Params, theta_a: np.ndarray, theta_e: np.ndarray) -> np.ndarray:
    """Norm of the closure error ``[p_E2 - p_A2; log3(R_A2^T R_E2)]`` (m and rad), batched."""
    R_t, p_t = wrist_transform(params.wrist, theta_a)
    e, *_ = _residual_vec(params.exo, R_t, p_t, theta_e)
    return np.linalg.norm(e, axis=-1)


def clipped_step(step: np.ndarray) -> np.ndarray:
    """Newton's step scaled to a norm of at most 0.5 rad, so a bad start cannot jump branches
    (the single and the population continuation share it)."""
    nrm = np.linalg.norm(step, axis=-1, keepdims=True)
    out: np.ndarray = step * np.minimum(1.0, 0.5 / np.maximum(nrm, 1e-300))
    return out


def limited_step(step: np.ndarray, active: np.ndarray) -> np.ndarray:
    """:func:`clipped_step` of Newton's step where ``active``, zero elsewhere."""
    return clipped_step(np.where(active[..., None], step, 0.0))


def _newton(params: Params, theta_a: np.ndarray, theta_e: np.ndarray, max_iter: int,
            tol: float = RESIDUAL_TOL, damping: float = 0.0,
            target: tuple[np.ndarray, np.ndarray] | None = None):
    """Batched Newton on the closure; returns (theta_e, residual, converged, J_e).

    ``target``: ``wrist_transform(params.wrist, theta_a)`` when the caller has it already.
    """
    exo = params.exo
    R_t, p_t = target if target is not None else wrist_transform(params.wrist, theta_a)
    th = np.array(theta_e, dtype=float, copy=True)
    e, frames, phi = _residual_vec(exo, R_t, p_t, th)
    res = np.linalg.norm(e, axis=-1)
    for _ in range(max_iter):
        active = res > tol
        if not np.any(active):
            break
        J = _exo_jacobian_from_frames(*frames)  # LOCAL at E2
        R_c = frames[2]
        A = np.concatenate([R_c @ J[..., :3, :], right_jacobian_inv(phi) @ J[..., 3:, :]],
                           axis=-2)
        if damping > 0:
            At = np.swapaxes(A, -1, -2)
            H = At @ A + damping * np.eye(6)
            step = -np.linalg.solve(H, (At @ e[..., None]))[..., 0]
        else:
            try:
                step = -np.linalg.solve(A, e[..., None])[..., 0]
            except np.linalg.LinAlgError:
                step = -np.linalg.lstsq(A.reshape(6, 6), e.reshape(6), rcond=None)[0].reshape(
                    e.shape) if A.ndim == 2 else np.zeros_like(e)
        th = th + limited_step(step, active)
        e, frames, phi = _residual_vec(exo, R_t, p_t, th)
        res = np.linalg.norm(e, axis=-1)
    J = _exo_jacobian_from_frames(*frames)
    return th, res, res <= tol * 100, J


def _march(params: Params, ta_from: np.ndarray, ta_to: np.ndarray, th_from: np.ndarray,
           max_step: float, J_from: np.ndarray | None = None):
    """Predictor-corrector continuation of a batch from ``ta_from`` to ``ta_to`` (…, 2).

    Predictor: the 6x2 ``∂θ_e/∂θ_a`` times the step; corrector: Newton. Returns
    ``(theta_e, residual, converged, J_e)``; a point whose Newton fails stays flagged.
    ``J_from``: ``exo_jacobian(params.exo, th_from)`` when the caller has it (the ``J_e``
    of the march that solved ``th_from``: the same numbers).
    """
    n = max(1, math.ceil(float(np.max(np.abs(ta_to - ta_from))) / max_step))
    th = th_from
    ok = np.ones(th.shape[:-1], bool)
    res = np.zeros(th.shape[:-1])
    J = exo_jacobian(params.exo, th) if J_from is None else J_from
    for k in range(1, n + 1):
        ta0 = ta_from + (ta_to - ta_from) * ((k - 1) / n)
        ta1 = ta_from + (ta_to - ta_from) * (k / n)
        if k == 1:  # (after it: the previous step's, at its ta1, this ta0: the same numbers)
            J_w = wrist_jacobian(params.wrist, ta0)
        J_e = J  # at th: the previous Newton's, from the frames at th (= exo_jacobian(exo, th))
        if k < n:  # the hand pose at ta1 and the wrist Jacobian there, the next step's, at once
            R_t, p_t, _, _, J_w_next = wrist_kinematics(params.wrist, ta1)
        else:
            R_t, p_t = wrist_transform(params.wrist, ta1)
        try:
            dth = np.linalg.solve(J_e, J_w @ (ta1 - ta0)[..., None])[..., 0]
        except np.linalg.LinAlgError:
            dth = np.zeros_like(th)
        dth = np.where(np.isfinite(dth), dth, 0.0)
        th, res, ok_k, J = _newton(params, ta1, th + dth, max_iter=8, target=(R_t, p_t))
        ok &= ok_k & (res <= 1e-10)
        if k < n:
            J_w = J_w_next
    return th, res, ok, J


@dataclass(frozen=True)
class ClosureSolution:
    """A closed configuration of the assembly at one wrist configuration."""

    theta_a: np.ndarray
    """Wrist configuration [RUD, FE] [rad]."""
    theta_e: np.ndarray
    """Exoskeleton joint angles 1..6 [rad] (elbow-raised branch)."""
    residual: float
    """Closure residual norm (m and rad), below 1e-10 on success."""
    J_e: np.ndarray = field(repr=False)
    """6x6 LOCAL exo Jacobian at E2."""
    J_w: np.ndarray = field(repr=False)
    """6x2 LOCAL wrist Jacobian at A2."""

    @property
    def dtheta_e_dtheta_a(self) -> np.ndarray:
        """Full 6x2 ``∂θ_e/∂θ_a`` along the closure (Eq. 12-13)."""
        return np.linalg.solve(self.J_e, self.J_w)

    @property
    def J_eps_u(self) -> np.ndarray:
        """2x2 input Jacobian (rows actuated joints 1, 2; columns RUD, FE)."""
        return self.dtheta_e_dtheta_a[:2]


def _elbow_raised(params: Params, theta_e: np.ndarray) -> np.ndarray:
    _, p_L, _, _ = exo_joint_frames(params.exo, theta_e)
    return p_L[..., 2, 2] > 0.0  # origin of L3 above E1 (dorsal side)


def _seed(params: Params) -> tuple[np.ndarray, float]:
    th, res, ok, _ = _newton(params, np.zeros(2), ELBOW_RAISED_GUESS, max_iter=60,
                             damping=1e-6)
    if not ok:
        th, res, ok, _ = _newton(params, np.zeros(2), th, max_iter=60, damping=1e-3)
    if not ok:
        raise ClosureError(
            f"no closure at the neutral wrist pose (residual {float(res):.3g}): the "
            "exoskeleton cannot reach the hand IMU with these parameters",
            theta_a=np.zeros(2), residual=float(res), reason="unreachable")
    if not _elbow_raised(params, th):
        raise ClosureError("the closure at the neutral pose is not on the elbow-raised branch",
                           theta_a=np.zeros(2), residual=float(res), reason="not_converged")
    return th, float(res)


def solve_closure(params: Params, theta_a: np.ndarray, theta_e0: np.ndarray | None = None,
                  max_step: float = math.radians(2.0), warn_range: bool = True,
                  method: str = "auto") -> ClosureSolution:
    """Solve the loop closure at one wrist configuration (Eq. 3).

    With ``theta_e0``, Newton from that guess first (e.g. the previous step of a loop); if it
    does not converge, or without ``theta_e0``, the point is solved on the elbow-raised branch
    by ``method`` (as in :func:`solve_closure_grid`, see :func:`resolve_closure_method`):

    - ``"closed_form"`` (and ``"auto"`` when the exoskeleton has the structure of
      :mod:`.closed_form`): the closed-form solution of the point, accepted when its residual
      is at most :data:`~.closed_form.CLOSED_FORM_TOL` (1e-10), then polished by Newton (to
      :data:`RESIDUAL_TOL`). It equals the Newton continuation below (same branch, 1e-10;
      tests) wherever that succeeds. The verdict is the one of the grid's closed-form route at
      that point: a point the continuation cannot reach because its path from the neutral
      pose leaves the reach or crosses a singularity on the way, but which closes on the
      elbow-raised branch itself, is solved (no path is walked), and the neutral pose need not
      close. No ``max_step`` is used.
    - ``"newton"`` (and ``"auto"`` outside the structure): continuation from the neutral pose,
      first along FE, then along RUD (the path of :func:`solve_closure_grid`, so both give the
      same branch), with predictor-corrector steps of at most ``max_step``.

    Both routes run the same singularity, joint-limit and range checks, in that order.

    Args:
        params: Parameters (exoskeleton and wrist are used).
        theta_a: [RUD, FE] [rad].
        theta_e0: Optional initial guess [rad] close to the solution (e.g. the previous step).
        max_step: Continuation step [rad] (``"newton"``).
        warn_range: Warn (:class:`~tawex_pin.exceptions.TawexWarning`) when ``theta_a`` lies
            outside the wrist's examined range of motion (off in real-time loops).
        method: ``"auto"``, ``"closed_form"`` or ``"newton"``.

    Raises:
        ClosureError: ``reason="unreachable"`` when the chain cannot be closed there (the
            residual and the point are attached; the closed form attaches ``inf`` when it has
            no solution on the branch) or at once for ``|theta_a| > pi`` (:data:`MAX_ANGLE`),
            ``"singular"`` when the exo Jacobian is singular there, ``"joint_limit"`` when the
            closure needs an exo joint outside its limits.
        ParameterError: for a method that is unknown or does not apply (as
            :func:`resolve_closure_method`).
    """
    theta_a = np.asarray(theta_a, dtype=float)
    if theta_a.shape != (2,) or not np.all(np.isfinite(theta_a)):
        raise ClosureError(f"theta_a must be 2 finite numbers [rad], got {theta_a!r}",
                           theta_a=theta_a, reason="not_converged")
    if float(np.max(np.abs(theta_a))) > MAX_ANGLE:
        raise ClosureError(
            f"theta_a = {theta_a.tolist()} rad outside [-{MAX_ANGLE:.4g}, {MAX_ANGLE:.4g}] rad "
            f"(+-{MAX_ANGLE_DEG:g} deg; degrees given? use numpy.radians): refused, not walked "
            "to", theta_a=theta_a, reason="unreachable")
    resolved = None if method == "auto" else resolve_closure_method(params, method)
    # (auto is resolved only when needed, not on the guess path)
    # the hand pose and wrist Jacobian at theta_a, from one pass down the wrist chain (the
    # numbers of wrist_transform and wrist_jacobian): every route below uses them
    R_t, p_t, _, _, J_w = wrist_kinematics(params.wrist, theta_a)
    if theta_e0 is not None:
        theta_e0 = np.asarray(theta_e0, dtype=float)
        if theta_e0.shape != (6,):
            raise ClosureError(f"theta_e0 must be 6 joint angles [rad], got shape "
                               f"{theta_e0.shape}", theta_a=theta_a, reason="not_converged")
        th, res, ok, J = _newton(params, theta_a, theta_e0, max_iter=20, target=(R_t, p_t))
        if ok and float(res) <= 1e-10:
            _check_not_singular(J, theta_a, float(res))
            th = _within_limits(params, theta_a, th, float(res))
            return _solved(params, ClosureSolution(theta_a, th, float(res), J, J_w),
                           warn_range)
    if (resolved or resolve_closure_method(params, method)) == "closed_form":
        th, res, J = _closed_form_point(params, theta_a, (R_t, p_t))
    else:
        th, res, J = _march_to(params, theta_a, max_step)
    _check_not_singular(J, theta_a, res)
    th = _within_limits(params, theta_a, th, res)
    return _solved(params, ClosureSolution(theta_a, th, res, J, J_w), warn_range)


def _march_to(params: Params, theta_a: np.ndarray, max_step: float
              ) -> tuple[np.ndarray, float, np.ndarray]:
    """Newton continuation from the neutral pose to ``theta_a``: ``(theta_e, residual, J_e)``.

    Raises:
        ClosureError: ``"unreachable"`` when a step fails (naming where the path started).
    """
    th, res = _seed(params)
    # the same path as the grid solver: FE first at RUD = 0, then RUD
    corner = np.array([0.0, theta_a[1]])
    J = exo_jacobian(params.exo, th)
    for ta_from, ta_to in ((np.zeros(2), corner), (corner, theta_a)):
        if np.array_equal(ta_from, ta_to):
            continue
        th, res_a, ok, J = _march(params, ta_from, ta_to, th, max_step)
        res = float(res_a)
        if not ok:
            raise ClosureError(
                f"no closure at theta_a = {np.degrees(theta_a).round(3).tolist()} deg "
                f"(residual {res:.3g} on the way from "
                f"{np.degrees(ta_from).round(3).tolist()} deg): out of the exoskeleton's reach",
                theta_a=theta_a, residual=res, reason="unreachable")
    return th, res, J


@functools.lru_cache(maxsize=8)
def _stacked_exo(exo: ExoParams) -> _cf.StackedExo:
    """The stacked exoskeleton of recent :func:`_closed_form_point` calls (``ExoParams`` hashes
    by identity: frozen, ``eq=False``; the cache holds the object, so it is not reused)."""
    return _cf.StackedExo.from_params([exo])


def _closed_form_point(params: Params, theta_a: np.ndarray,
                       target: tuple[np.ndarray, np.ndarray] | None = None
                       ) -> tuple[np.ndarray, float, np.ndarray]:
    """The closed-form closure at one point, checked and polished: ``(theta_e, residual, J_e)``.

    Accepted as the grid's closed-form route accepts a point (a solution on the branch with a
    residual <= ``CLOSED_FORM_TOL`` by the Table-1 chain), then Newton from it to
    :data:`RESIDUAL_TOL`. ``target``: ``wrist_transform(params.wrist, theta_a)`` when the
    caller has it already.

    Raises:
        ClosureError: ``"unreachable"`` otherwise.
    """
    R_t, p_t = target if target is not None else wrist_transform(params.wrist, theta_a)
    th = _cf.closed_form_closure(_stacked_exo(params.exo), R_t[None, None],
                                 p_t[None, None])[0, 0]
    res0 = math.inf
    if np.all(np.isfinite(th)):
        e, _, _ = _residual_vec(params.exo, R_t, p_t, th)
        res0 = float(np.linalg.norm(e))
    if not res0 <= _cf.CLOSED_FORM_TOL:
        raise ClosureError(
            f"no closure at theta_a = {np.degrees(theta_a).round(3).tolist()} deg (closed "
            f"form, residual {res0:.3g}): out of the exoskeleton's reach on the elbow-raised "
            "branch", theta_a=theta_a, residual=res0, reason="unreachable")
    th_n, res_n, _, J = _newton(params, theta_a, th, max_iter=4, target=(R_t, p_t))
    res = float(res_n)
    if not res <= res0:  # (Newton from a 1e-10 start does not lose it; kept for safety)
        th_n, res = th, res0
        J = exo_jacobian(params.exo, th)
    return th_n, res, J


def _solved(params: Params, sol: ClosureSolution, warn_range: bool) -> ClosureSolution:
    """A solved closure, with the range-of-motion warning (a result outside the examined
    range: the closure exists but no wrist goes there)."""
    if warn_range:
        warn_outside_range(
            f"closure at theta_a = {np.degrees(sol.theta_a).round(4).tolist()} deg",
            sol.theta_a, params.wrist.rud_range, params.wrist.fe_range, stacklevel=3)
    return sol


def wrap_angles(theta: np.ndarray) -> np.ndarray:
    """Angles wrapped into [-pi, pi) (revolute joints: the same pose)."""
    return (np.asarray(theta, float) + math.pi) % (2.0 * math.pi) - math.pi


def _outside_limits(exo: ExoParams, theta_e: np.ndarray) -> np.ndarray:
    """``(..., 6)`` mask of wrapped joint angles outside ``[joint_lower, joint_upper]``."""
    return (theta_e < exo.joint_lower - 1e-12) | (theta_e > exo.joint_upper + 1e-12)


def _within_limits(params: Params, theta_a: np.ndarray, theta_e: np.ndarray, res: float
                   ) -> np.ndarray:
    th = wrap_angles(theta_e)
    lo, hi = params.exo.joint_lower, params.exo.joint_upper
    bad = np.nonzero(_outside_limits(params.exo, th))[0]
    if bad.size:
        j = int(bad[0])
        raise ClosureError(
            f"closure at theta_a = {np.degrees(theta_a).round(3).tolist()} deg needs exo joint "
            f"{j + 1} at {th[j]:.4f} rad, outside its limits [{lo[j]:.4f}, {hi[j]:.4f}] rad",
            theta_a=theta_a, residual=res, reason="joint_limit")
    return th


@dataclass(frozen=True)
class ClosureGrid:
    """Closure solutions on a RUD x FE grid (arrays indexed ``[i_fe, j_rud]``)."""

    rud: np.ndarray
    """RUD values [rad] (columns)."""
    fe: np.ndarray
    """FE values [rad] (rows)."""
    theta_e: np.ndarray
    """``(n_fe, n_rud, 6)`` joint angles [rad]; NaN where ``valid`` is False."""
    residual: np.ndarray
    """``(n_fe, n_rud)`` closure residual norms."""
    valid: np.ndarray
    """``(n_fe, n_rud)`` True where the closure converged (< 1e-10) and is not singular."""
    J_eps_u: np.ndarray
    """``(n_fe, n_rud, 2, 2)`` input Jacobian; NaN where not valid."""

    @classmethod
    def all_invalid(cls, rud: np.ndarray, fe: np.ndarray) -> ClosureGrid:
        """The grid of a member no point of which closes (``theta_e`` NaN, ``residual`` inf)."""
        shape = (fe.size, rud.size)
        return cls(rud=rud, fe=fe, theta_e=np.full((*shape, 6), np.nan),
                   residual=np.full(shape, np.inf), valid=np.zeros(shape, bool),
                   J_eps_u=np.full((*shape, 2, 2), np.nan))


def _grid_axis(name: str, values: np.ndarray) -> np.ndarray:
    a = np.asarray(values, dtype=float)
    if a.ndim != 1 or a.size == 0 or not np.all(np.isfinite(a)) or np.any(np.diff(a) <= 0):
        raise ParameterError(name, "grid values must be a non-empty, finite, strictly "
                                   f"increasing 1-D array [rad], got {np.asarray(values)!r}")
    return a


def _nearest(values: np.ndarray, x: float) -> int:
    return int(np.argmin(np.abs(values - x)))


@functools.lru_cache(maxsize=8)
def _closed_form_why(exo: ExoParams) -> str | None:
    """:func:`.closed_form.closed_form_unsupported` of recent exoskeletons (each single-pose
    closure resolves its method: ~0.1 ms of array checks per call, the same verdict for the
    same object; ``ExoParams`` hashes by identity, as for :func:`_stacked_exo`)."""
    return _cf.closed_form_unsupported(exo)


def resolve_closure_method(params: Params, method: str) -> str:
    """The grid closure method that runs for ``method`` (``"closed_form"`` or ``"newton"``).

    ``"auto"`` is the closed form (:mod:`.closed_form`) when the exoskeleton has its structure
    (``R_2 .. R_6 = I`` and links 3, 4 with a y-z length), else Newton continuation.

    Raises:
        ParameterError: for an unknown method, or ``"closed_form"`` for parameters outside the
            structure (the message says why).
    """
    if method not in CLOSURE_METHODS:
        raise ParameterError("method", f"unknown closure method {method!r} (valid: "
                                       f"{', '.join(CLOSURE_METHODS)})")
    why = _closed_form_why(params.exo)
    if method == "closed_form" and why is not None:
        raise ParameterError("method", f"closed_form does not apply: {why} (use 'newton' or "
                                       "'auto')")
    if method == "auto":
        return "newton" if why is not None else "closed_form"
    return method


def _closed_form_grid(params: Params, rud: np.ndarray, fe: np.ndarray) -> ClosureGrid:
    TA = np.stack(np.meshgrid(rud, fe), axis=-1)  # (n_fe, n_rud, 2) as [rud, fe]
    b = _cf.closure_batch(_cf.StackedExo.from_params([params.exo]),
                          _cf.StackedWrist.from_params([params.wrist]), TA.reshape(-1, 2))
    shape = TA.shape[:2]
    return ClosureGrid(rud=rud, fe=fe, theta_e=b.theta_e[0].reshape(*shape, 6),
                       residual=b.residual[0].reshape(shape), valid=b.valid[0].reshape(shape),
                       J_eps_u=b.J_eps_u[0].reshape(*shape, 2, 2))


def closed_form_grids(params_list: Sequence[Params], rud: np.ndarray, fe: np.ndarray
                      ) -> list[ClosureGrid]:
    """Closed-form closure grids of several parameter sets in one batched call.

    Each grid is the one :func:`solve_closure_grid` gives with ``method="closed_form"``
    (:func:`.closed_form.closure_batch` over all members at once; one exoskeleton shared when
    every member has the same one, e.g. the wrists of one design). Unlike
    :func:`solve_closure_grid`, a member none of whose points closes gets its all-invalid
    grid (no error).

    Raises:
        ParameterError: bad grid axes, an empty list, or a member outside the closed-form
            structure.
    """
    rud = _grid_axis("rud", rud)
    fe = _grid_axis("fe", fe)
    if not params_list:
        raise ParameterError("params_list", "no parameter sets")
    for p in params_list:
        resolve_closure_method(p, "closed_form")  # raises outside the structure
    exos = [params_list[0].exo] if all(p.exo is params_list[0].exo for p in params_list) \
        else [p.exo for p in params_list]
    TA = np.stack(np.meshgrid(rud, fe), axis=-1)  # (n_fe, n_rud, 2) as [rud, fe]
    b = _cf.closure_batch(_cf.StackedExo.from_params(exos),
                          _cf.StackedWrist.from_params([p.wrist for p in params_list]),
                          TA.reshape(-1, 2))
    shape = TA.shape[:2]
    return [ClosureGrid(rud=rud, fe=fe, theta_e=b.theta_e[m].reshape(*shape, 6),
                        residual=b.residual[m].reshape(shape), valid=b.valid[m].reshape(shape),
                        J_eps_u=b.J_eps_u[m].reshape(*shape, 2, 2))
            for m in range(len(params_list))]


def coarse_indices(values: np.ndarray, start: int) -> np.ndarray:
    """The continuation's coarse points of a grid axis: every index ~6 degrees apart from
    ``start`` both ways, and the two ends (the single and the population route share them)."""
    n = values.size
    d = float(np.median(np.diff(values))) if n > 1 else 1.0
    stride = max(1, math.floor(math.radians(6.0) / max(d, 1e-12)))
    out: np.ndarray = np.unique(np.concatenate([np.arange(start, -1, -stride),
                                                np.arange(start, n, stride), [0, n - 1]]))
    return out


def solve_closure_grid(params: Params, rud: np.ndarray, fe: np.ndarray,
                       max_step: float = math.radians(2.0), method: str = "auto"
                       ) -> ClosureGrid:
    """Solve the closure over a grid, in closed form or by continuation (vectorised).

    ``method="closed_form"`` (and ``"auto"`` when the structure holds, see
    :func:`resolve_closure_method`): :func:`.closed_form.closure_batch`, every point at once on
    the explicit elbow-raised branch, no continuation; points out of reach have an infinite
    residual. ``method="newton"`` (and ``"auto"`` for an exoskeleton with some
    ``R_2 .. R_6 != I`` or a degenerate link 3 or 4): the continuation below. Both give the same
    branch and agree to 1e-10 (tests).

    Newton continuation: seeds at the neutral pose, follows the FE line through the grid column
    nearest RUD = 0 (one point at a time), then sweeps that column outwards over RUD with all FE
    rows solved at once. Each step uses a first-order predictor (the 6x2 ``∂θ_e/∂θ_a``) and
    Newton. Points that fail (out of reach, singular) are marked invalid and the sweep
    continues from the last valid neighbour, so one bad point does not end the map.

    Args:
        params: Parameters.
        rud: 1-D increasing RUD values [rad].
        fe: 1-D increasing FE values [rad].
        max_step: Largest continuation step [rad]; larger grid steps are subdivided (Newton).
        method: ``"auto"``, ``"closed_form"`` or ``"newton"``.

    Raises:
        ParameterError: if ``rud`` or ``fe`` is not a non-empty, finite, strictly increasing
            1-D array, or for a method that is unknown or does not apply.
        ClosureError: if the grid point nearest the neutral pose cannot be closed (Newton), or
            no grid point closes (closed form).
    """
    rud = _grid_axis("rud", rud)
    fe = _grid_axis("fe", fe)
    if resolve_closure_method(params, method) == "closed_form":
        g = _closed_form_grid(params, rud, fe)
        if not np.any(g.valid):
            raise ClosureError("no point of the grid closes (closed form): the exoskeleton "
                               "cannot reach the hand IMU with these parameters",
                               residual=float(np.min(g.residual)), reason="unreachable")
        return g
    n_fe, n_rud = fe.size, rud.size
    TH = np.full((n_fe, n_rud, 6), np.nan)
    RES = np.full((n_fe, n_rud), np.inf)
    OK = np.zeros((n_fe, n_rud), bool)
    j0 = _nearest(rud, 0.0)
    i0 = _nearest(fe, 0.0)
    sol0 = solve_closure(params, np.array([rud[j0], fe[i0]]), method="newton")
    TH[i0, j0], RES[i0, j0], OK[i0, j0] = sol0.theta_e, sol0.residual, True
    # the exo Jacobians at the solved points: each march's own (at the angles it stored)
    JE = np.full((n_fe, n_rud, 6, 6), np.nan)
    JE[i0, j0] = exo_jacobian(params.exo, TH[i0, j0])

    def sweep(n_moving: int, start: int, rows: np.ndarray, cell) -> None:
        """Continue outward from index ``start`` of a moving grid axis, both directions.

        ``cell(k, rows)`` gives the ``(i_fe, j_rud)`` index arrays of the lines ``rows`` at
        moving index ``k`` (arrays of ``k`` allowed). Each line starts from its last valid point.
        """
        for direction in (1, -1):
            last = np.full(rows.size, start)
            k = start
            while 0 <= k + direction < n_moving:
                nxt = k + direction
                src = cell(last, rows)
                live = OK[src]
                if not np.any(live):
                    break
                src = (src[0][live], src[1][live])
                dst = cell(nxt, rows[live])
                th, res, ok, J = _march(params, TA[src], TA[dst], TH[src], max_step, JE[src])
                RES[dst] = res
                good = (dst[0][ok], dst[1][ok])
                TH[good] = th[ok]
                JE[good] = J[ok]
                OK[good] = True
                last[np.nonzero(live)[0][ok]] = nxt
                k = nxt

    TA = np.stack(np.meshgrid(rud, fe), axis=-1)  # (n_fe, n_rud, 2) as [rud, fe]
    def coarse_then_fill(values: np.ndarray, start: int, rows: np.ndarray, cell) -> None:
        """Sweep a moving axis through coarse points ~6 degrees apart, then fill the rest.

        Sequential steps are where the time goes; the points between coarse ones are solved
        in one batch, each from its nearest solved coarse point on the same line.
        """
        n = values.size
        coarse = coarse_indices(values, start)
        sweep(coarse.size, int(np.searchsorted(coarse, start)), rows,
              lambda k, r: cell(coarse[np.broadcast_to(k, r.shape).astype(int)], r))
        rest = np.setdiff1d(np.arange(n), coarse)
        if rest.size == 0:
            return
        R_, K_ = np.meshgrid(rows, rest, indexing="ij")  # every (line, moving index) to fill
        R_, K_ = R_.ravel(), K_.ravel()
        ok_c = OK[cell(np.broadcast_to(coarse, (rows.size, coarse.size)),
                       np.broadcast_to(rows[:, None], (rows.size, coarse.size)))]
        dist = np.abs(values[K_][:, None] - values[coarse][None, :])
        line = np.searchsorted(rows, R_) if rows.size > 1 else np.zeros(R_.size, int)
        dist = np.where(ok_c[line], dist, np.inf)
        best = np.argmin(dist, axis=1)
        have = np.isfinite(dist[np.arange(dist.shape[0]), best])
        if not np.any(have):
            return
        src = cell(coarse[best[have]], R_[have])
        dst = cell(K_[have], R_[have])
        th, res, ok, J = _march(params, TA[src], TA[dst], TH[src], max_step, JE[src])
        RES[dst] = res
        good = (dst[0][ok], dst[1][ok])
        TH[good] = th[ok]
        JE[good] = J[ok]
        OK[good] = True

    # 1) along FE in the column nearest RUD = 0
    coarse_then_fill(fe, i0, np.array([j0]), lambda k, r: (np.asarray(k, int),
                                                            np.broadcast_to(r, np.shape(k))))
    # 2) outward over RUD, all FE rows at once
    #    (plain sweep: a batched fill of ~10^4 points costs more than 75 steps of 171)
    sweep(n_rud, j0, np.arange(n_fe), lambda k, r: (r, np.broadcast_to(k, r.shape).astype(int)))
    # singularity check and Jacobian for the converged points
    J_eps = np.full((n_fe, n_rud, 2, 2), np.nan)
    if np.any(OK):
        J_e = JE[OK]  # (exo_jacobian(params.exo, TH[OK]): the same numbers)
        nonsing = is_regular(J_e)  # (the verdict of sigma_ratio(J_e) >= SINGULAR_RATIO)
        J_w = wrist_jacobian(params.wrist, TA[OK])
        sol = np.full((J_e.shape[0], 6, 2), np.nan)
        sol[nonsing] = np.linalg.solve(J_e[nonsing], J_w[nonsing])
        J_eps[OK] = sol[:, :2, :]
        okidx = np.argwhere(OK)
        bad = okidx[~nonsing]
        OK[bad[:, 0], bad[:, 1]] = False
    TH = np.where(OK[..., None], wrap_angles(np.nan_to_num(TH)), np.nan)
    outside = np.any(_outside_limits(params.exo, TH), axis=-1)
    OK &= ~outside
    TH[~OK] = np.nan
    J_eps[~OK] = np.nan
    return ClosureGrid(rud=rud, fe=fe, theta_e=TH, residual=RES, valid=OK, J_eps_u=J_eps)
