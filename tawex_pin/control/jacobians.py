"""Input-Jacobian providers and the torque map of the controllers (paper Eq. 28, 30, 37-38, 46).

Every wrist controller computes a generalised torque ``τ`` on ``θ_a`` and maps it to the two
actuator torques through the transpose of the input Jacobian: Eq. 30 has ``J_ε,u^T u_e`` as the
generalised input, so ``u_e = J_ε,u^{-T} τ`` (the paper's Eq. 46 writes ``J_e,u^{-1}`` for the
same matrix ``J_ε,u^T``; the authors' code solves with that transposed matrix too).

Providers: the true Jacobian (:class:`ModelJacobian`), an identified ``Ĵ_eps_u``
(:class:`IdentifiedJacobian`), a constant one, and a tabulated one
(:class:`TabulatedJacobian`) for hard real-time use.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin

from ..description.params import Params
from ..exceptions import ClosureError, ControlError
from ..kinematics.closure import solve_closure
from ..signals import WristEstimate

if TYPE_CHECKING:
    from ..model import TawexModel

__all__ = [
    "MIN_JACOBIAN_RATIO",
    "ConstantJacobian",
    "IdentifiedJacobian",
    "ModelJacobian",
    "TabulatedJacobian",
    "generalized_to_actuator",
]


#: Smallest ``σ_min/σ_max`` of the input Jacobian a controller accepts (the authors' code stops
#: below an eigenvalue-modulus ratio of 0.05; singular values are the honest measure).
MIN_JACOBIAN_RATIO = 0.02

_F64 = np.dtype(np.float64)
_isfinite, _sqrt = math.isfinite, math.sqrt
_frame_jacobian, _LOCAL = pin.computeFrameJacobian, pin.LOCAL


class ConstantJacobian:
    """A fixed input Jacobian (tests, or a device linearised at one pose)."""

    def __init__(self, J: Any) -> None:
        """Args: J: 2x2 matrix (rows joints 1, 2; columns RUD, FE)."""
        self.J = np.array(J, dtype=float).reshape(2, 2)

    def __call__(self, estimate: WristEstimate) -> np.ndarray:
        """The stored matrix."""
        return self.J


class ModelJacobian:
    """The true ``J_eps_u`` of the model (Eq. 28) at the estimated wrist configuration.

    ``J_eps_u = [J_E2(θ_e)^{-1} J_A2(θ_a)]_{1:2}``: the LOCAL Jacobians of the exo end E2 per
    exo joint rate and of the hand IMU A2 per wrist rate (Pinocchio, on this provider's own
    ``pin.Data``), equal twists on the closure (Eq. 12-13). With encoder angles in the estimate
    they are used directly (the closure holds on the device); otherwise the closure is solved,
    warm-started from the previous solution (the warm start is the only state; :meth:`reset`
    clears it).
    """

    def __init__(self, model: TawexModel | Params, use_encoders: bool = True) -> None:
        """Args:
        model: Model object (or parameters, from which one is built).
        use_encoders: Use ``estimate.theta_e`` when present instead of solving the closure.
        """
        if isinstance(model, Params):
            from ..model import build_model

            model = build_model(model)
        self.model = model
        self.params = model.params
        self.use_encoders = use_encoders
        self._data = model.model.createData()
        self._q = model.q_from(np.zeros(2), np.zeros(6))
        self._fid_e2 = model.frame_ids["E2"]
        self._fid_a2 = model.frame_ids["A2"]
        self._theta_e: np.ndarray | None = None

    def reset(self) -> None:
        """Forget the warm start."""
        self._theta_e = None

    def __call__(self, estimate: WristEstimate) -> np.ndarray:
        """``J_eps_u`` (2, 2) at ``estimate.theta_a``.

        Raises:
            ClosureError: when the closure cannot be solved or is singular.
        """
        m = self.model
        if self.use_encoders and estimate.theta_e is not None:
            theta_e = estimate.theta_e
        else:
            sol = solve_closure(self.params, estimate.theta_a, self._theta_e, warn_range=False)
            theta_e = sol.theta_e
            self._theta_e = theta_e
        q = self._q
        q[m.q_wrist] = m.S @ estimate.theta_a
        q[m.q_exo] = theta_e
        J_e = pin.computeFrameJacobian(m.model, self._data, q, self._fid_e2,
                                       pin.LOCAL)[:, m.v_exo]
        J_w = pin.computeFrameJacobian(m.model, self._data, q, self._fid_a2,
                                       pin.LOCAL)[:, m.v_wrist] @ m.S
        try:
            return np.linalg.solve(J_e, J_w)[:2]
        except np.linalg.LinAlgError as exc:
            raise ClosureError("exoskeleton Jacobian is singular", theta_a=estimate.theta_a,
                               reason="singular") from exc


class IdentifiedJacobian:
    """``Ĵ_eps_u`` from a fitted wrist model at the measured pose (Eq. 37-38, Sec. 4.2).

    ``Ĵ_eps_u = [J_E2(θ_e)^{-1} Ĵ_w(Θ)]_{1:2}`` with ``Ĵ_w`` the numbers of
    :func:`tawex_pin.identification.estimated_wrist_jacobian` (columns ``∂/∂[θ_z, θ_x]``) and the
    exo Jacobian at the measured encoder angles (Pinocchio, own data): the numbers of
    :func:`tawex_pin.identification.estimated_input_jacobian`, with its singularity test. Needs
    ``estimate.Theta`` and ``estimate.theta_e`` (e.g. from
    :class:`~tawex_pin.estimation.sensors.ImuView` or the Kalman filter).

    Built for the control rate, every call evaluates the fitted model at the estimate's pose
    (nothing is tabulated or kept between calls). The fused route of :meth:`entries` (~7 µs,
    was ~16 µs; ~160 µs through the batched functions):

    * ``Ĵ_w`` on floats (:meth:`SinglePoseWristJacobian.rows
      <tawex_pin.identification.jacobian.SinglePoseWristJacobian.rows>`);
    * ``J_E2`` of the exoskeleton chain alone (a reduced Pinocchio model with every other joint
      locked: the LOCAL Jacobian of E2 depends on exo joints only, the same numbers bit for bit);
    * the first two rows of ``J_E2^{-1}`` from one LU, regular by a determinant bound
      (:meth:`~tawex_pin.kinematics.InputJacobianSolver.leading_inverse_rows`), times ``Ĵ_w``.

    Where that bound does not decide (near a singular pose), or for inputs other than float64
    arrays, :meth:`generic` (the route of ``SinglePoseWristJacobian`` and
    :class:`~tawex_pin.kinematics.InputJacobianSolver`, with the SVD verdict) gives the answer.
    Both routes agree to round-off (a test pins them to 1e-12 relative) and have the same
    singularity verdict.
    """

    def __init__(self, fitted: Any, model: TawexModel) -> None:
        """Args:
        fitted: A :class:`tawex_pin.identification.FittedWristModel`.
        model: Model object (exoskeleton kinematics).
        """
        from ..identification.jacobian import SinglePoseWristJacobian
        from ..kinematics.closure import InputJacobianSolver

        self._fitted = fitted
        self.model = model
        self._jw = SinglePoseWristJacobian(fitted)
        self._solve = InputJacobianSolver()
        self._data = model.model.createData()
        self._q = model.q_from(np.zeros(2), np.zeros(6))
        self._fid = model.frame_ids["E2"]
        self._pin_model = model.model
        self._q_exo = model.q_exo
        self._v_exo = model.v_exo
        # the exo chain alone (configuration θ_e): every joint but exo joints 1..6 locked
        m = model.model
        lock = [j for j in range(1, m.njoints)
                if not self._q_exo.start <= m.joints[j].idx_q < self._q_exo.stop]
        self._exo_model = pin.buildReducedModel(m, lock, self._q)
        self._exo_data = self._exo_model.createData()
        self._exo_fid = self._exo_model.getFrameId("E2")
        self._fro2 = _revolute_chain_frobenius_bound(self._exo_model, self._exo_fid)
        ball = self._jw.ball
        self._fused = (self._jw.rows if ball is None else self._jw.angular_rows, ball,
                       self._solve.leading_inverse_rows, self._exo_model, self._exo_data,
                       self._exo_fid, self._fro2)  # what entries() reads, in one tuple

    @property
    def fitted(self) -> Any:
        """The fitted wrist model (read-only: its constants are precomputed)."""
        return self._fitted

    def __call__(self, estimate: WristEstimate) -> np.ndarray:
        """``Ĵ_eps_u`` (2, 2), a fresh array (:meth:`entries`).

        Raises:
            ControlError: without ``Theta`` or ``theta_e`` in the estimate.
            IdentificationError: where the fitted constraint does not determine θy.
            ClosureError: ``reason="singular"`` where the exoskeleton Jacobian is singular.
        """
        a, b, c, d = self.entries(estimate)
        return np.array(((a, b), (c, d)))

    def entries(self, estimate: WristEstimate) -> tuple[float, float, float, float]:
        """``Ĵ_eps_u`` as its entries ``(J11, J12, J21, J22)`` (the fused route).

        Raises:
            ControlError: without ``Theta`` or ``theta_e`` in the estimate.
            IdentificationError: where the fitted constraint does not determine θy.
            ClosureError: ``reason="singular"`` where the exoskeleton Jacobian is singular.
        """
        Theta, th_e = estimate.Theta, estimate.theta_e
        if Theta is None or th_e is None:
            raise ControlError("IdentifiedJacobian needs estimate.Theta and estimate.theta_e")
        if (type(Theta) is np.ndarray and Theta.dtype is _F64 and Theta.shape == (3,)
                and type(th_e) is np.ndarray and th_e.dtype is _F64 and th_e.shape == (6,)):
            tx, ty, tz = Theta.tolist()
            if _isfinite(tx) and _isfinite(ty) and _isfinite(tz):
                jw_rows, ball, inverse_rows, model, data, fid, fro2 = self._fused
                if ball is not None:  # Ĵ_w = [W × p_d,2; W], W = E J_Θ,a (3x2)
                    w00, w01, w10, w11, w20, w21 = jw_rows(tx, ty, tz)
                else:
                    w = jw_rows(tx, ty, tz)  # Ĵ_w, row-major
                Y = inverse_rows(_frame_jacobian(model, data, th_e, fid, _LOCAL), fro2)
                if Y is not None:  # rows k of Y: (J_E2^{-1})[0, k], (J_E2^{-1})[1, k]
                    (y0, z0), (y1, z1), (y2, z2), (y3, z3), (y4, z4), (y5, z5) = Y
                    if ball is not None:
                        # y_top · (w × p) + y_bot · w = w · (y_bot + p × y_top)
                        q0, q1, q2 = ball
                        u0 = y3 + q1 * y2 - q2 * y1
                        u1 = y4 + q2 * y0 - q0 * y2
                        u2 = y5 + q0 * y1 - q1 * y0
                        v0 = z3 + q1 * z2 - q2 * z1
                        v1 = z4 + q2 * z0 - q0 * z2
                        v2 = z5 + q0 * z1 - q1 * z0
                        a = u0 * w00 + u1 * w10 + u2 * w20
                        b = u0 * w01 + u1 * w11 + u2 * w21
                        c = v0 * w00 + v1 * w10 + v2 * w20
                        d = v0 * w01 + v1 * w11 + v2 * w21
                    else:
                        w0, x0, w1, x1, w2, x2, w3, x3, w4, x4, w5, x5 = w
                        a = y0 * w0 + y1 * w1 + y2 * w2 + y3 * w3 + y4 * w4 + y5 * w5
                        b = y0 * x0 + y1 * x1 + y2 * x2 + y3 * x3 + y4 * x4 + y5 * x5
                        c = z0 * w0 + z1 * w1 + z2 * w2 + z3 * w3 + z4 * w4 + z5 * w5
                        d = z0 * x0 + z1 * x1 + z2 * x2 + z3 * x3 + z4 * x4 + z5 * x5
                    if _isfinite(a + b + c + d):
                        return a, b, c, d
        a, b, c, d = self.generic(estimate).ravel().tolist()
        return a, b, c, d

    def generic(self, estimate: WristEstimate) -> np.ndarray:
        """``Ĵ_eps_u`` (2, 2) by the general route: ``SinglePoseWristJacobian`` (numpy input
        checks) and :class:`~tawex_pin.kinematics.InputJacobianSolver` on the full model's
        ``J_E2`` (singularity verdict of the SVD test). The fallback of :meth:`entries`.

        Raises:
            as :meth:`__call__`.
        """
        if estimate.Theta is None or estimate.theta_e is None:
            raise ControlError("IdentifiedJacobian needs estimate.Theta and estimate.theta_e")
        q = self._q
        q[self._q_exo] = estimate.theta_e
        J_e = pin.computeFrameJacobian(self._pin_model, self._data, q, self._fid,
                                       pin.LOCAL)[:, self._v_exo]
        return self._solve(J_e, self._jw(estimate.Theta), estimate.theta_a)


_REVOLUTE = ("JointModelRX", "JointModelRY", "JointModelRZ")


def _revolute_chain_frobenius_bound(model: pin.Model, frame_id: int) -> float | None:
    """An upper bound on ``||J||_F²`` of the LOCAL frame Jacobian of a chain of revolute joints,
    valid for every configuration; ``None`` when the chain has other joints.

    Column ``j`` is ``[ω_j × r_j; ω_j]`` in the frame's axes, ``|ω_j| = 1`` and ``r_j`` the
    vector from joint ``j``'s origin (on its axis) to the frame's origin, so
    ``|column j|² <= 1 + D_j²`` with ``D_j`` the sum of the placement offsets from joint ``j``
    to the frame (triangle inequality; joint rotations keep lengths).
    """
    jid = model.frames[frame_id].parentJoint
    chain = [j for j in model.supports[jid] if j > 0]
    if len(chain) != model.nv or any(model.joints[j].shortname() not in _REVOLUTE
                                     for j in chain):
        return None
    d = float(np.linalg.norm(model.frames[frame_id].placement.translation))
    total = 0.0
    for j in reversed(chain):  # D_j, from the frame back to joint 1
        total += 1.0 + d * d
        d += float(np.linalg.norm(model.jointPlacements[j].translation))
    return total * (1.0 + 1e-12)  # (round-off of the norms)


class TabulatedJacobian:
    """Any Jacobian provider sampled on a RUD x FE grid and interpolated bilinearly.

    This is what a hard real-time loop runs: the wrist model is fixed once it has been
    identified, so its ``Ĵ_eps_u`` can be tabulated off-line (a few µs per lookup). Outside the
    grid the nearest edge value is used.
    """

    def __init__(self, rud: np.ndarray, fe: np.ndarray, table: np.ndarray) -> None:
        """Args:
        rud: Increasing RUD grid (n_rud,) [rad].
        fe: Increasing FE grid (n_fe,) [rad].
        table: ``(n_rud, n_fe, 2, 2)`` Jacobians; must be finite.

        Raises:
            ControlError: on inconsistent shapes or non-finite entries.
        """
        self.rud = np.asarray(rud, dtype=float)
        self.fe = np.asarray(fe, dtype=float)
        self.table = np.asarray(table, dtype=float)
        if self.table.shape != (self.rud.size, self.fe.size, 2, 2):
            raise ControlError(f"table shape {self.table.shape} does not match the grid "
                               f"({self.rud.size}, {self.fe.size}, 2, 2)")
        if self.rud.size < 2 or self.fe.size < 2:
            raise ControlError("a tabulated Jacobian needs at least 2 points per axis")
        if not np.all(np.isfinite(self.table)):
            raise ControlError("tabulated Jacobian has non-finite entries (closure failures?)")
        self._out = np.empty((2, 2))

    @classmethod
    def from_provider(cls, provider: Callable[[WristEstimate], np.ndarray], rud: np.ndarray,
                      fe: np.ndarray) -> TabulatedJacobian:
        """Sample ``provider`` (called with estimates at zero velocity) on the grid."""
        rud = np.asarray(rud, dtype=float)
        fe = np.asarray(fe, dtype=float)
        table = np.empty((rud.size, fe.size, 2, 2))
        zero = np.zeros(2)
        for i, r in enumerate(rud):
            for j, f in enumerate(fe):
                table[i, j] = provider(WristEstimate(0.0, np.array([r, f]), zero))
        return cls(rud, fe, table)

    @classmethod
    def from_identified(cls, fitted: Any, params: Params, rud: np.ndarray, fe: np.ndarray
                        ) -> TabulatedJacobian:
        """Tabulate ``Ĵ_eps_u`` of a fitted wrist model over ``θ_a = [θ_z, θ_x]``.

        At each grid point the identified model gives the pose (``θ_y`` from the constraint
        ``F_Θ = 0``, ``d_w = F_d(Θ)``), the exoskeleton inverse kinematics the encoder angles
        (continued from the neutral closure), and
        :func:`tawex_pin.identification.estimated_input_jacobian` the Jacobian: what
        :class:`IdentifiedJacobian` returns on the identified manifold, at a lookup cost.
        """
        from ..identification.jacobian import estimated_input_jacobian
        from ..kinematics.exo import exo_ik
        from ..rotations import matrix_from_euler_zyx

        rud = np.asarray(rud, dtype=float)
        fe = np.asarray(fe, dtype=float)
        Y = np.stack(np.meshgrid(rud, fe, indexing="ij"), axis=-1)  # (n_rud, n_fe, 2)
        Theta = fitted.solve_theta(Y)
        d = fitted.predict_d_w(Theta)
        R = matrix_from_euler_zyx(Theta)
        th0 = solve_closure(params, np.zeros(2)).theta_e
        TH = np.empty((rud.size, fe.size, 6))
        j0 = int(np.argmin(np.abs(fe)))
        i0 = int(np.argmin(np.abs(rud)))
        th = th0
        col = np.empty((rud.size, 6))
        for order in (range(i0, rud.size), range(i0, -1, -1)):  # along RUD at FE ~ 0
            th = th0
            for i in order:
                th = exo_ik(params.exo, R[i, j0], d[i, j0], th, iters=30)
                col[i] = th
        TH[:, j0] = col
        for order in (range(j0 + 1, fe.size), range(j0 - 1, -1, -1)):  # all rows along FE
            th = col
            for j in order:
                th = exo_ik(params.exo, R[:, j], d[:, j], th, iters=30)
                TH[:, j] = th
        return cls(rud, fe, estimated_input_jacobian(fitted, params.exo, Theta, TH))

    def __call__(self, estimate: WristEstimate) -> np.ndarray:
        """Bilinear interpolation at ``estimate.theta_a`` (a fresh 2x2 array)."""
        x, y = float(estimate.theta_a[0]), float(estimate.theta_a[1])
        i = min(max(int(np.searchsorted(self.rud, x)) - 1, 0), self.rud.size - 2)
        j = min(max(int(np.searchsorted(self.fe, y)) - 1, 0), self.fe.size - 2)
        x0, x1 = self.rud[i], self.rud[i + 1]
        y0, y1 = self.fe[j], self.fe[j + 1]
        a = min(max((x - x0) / (x1 - x0), 0.0), 1.0)
        b = min(max((y - y0) / (y1 - y0), 0.0), 1.0)
        T = self.table
        return ((1 - a) * (1 - b) * T[i, j] + a * (1 - b) * T[i + 1, j]
                + (1 - a) * b * T[i, j + 1] + a * b * T[i + 1, j + 1])


def generalized_to_actuator(J_eps_u: np.ndarray, tau: np.ndarray,
                            min_ratio: float = MIN_JACOBIAN_RATIO) -> np.ndarray:
    """Actuator torques ``u_e = J_ε,u^{-T} τ`` for a generalised torque ``τ`` on ``θ_a``.

    Eq. 30: the actuators enter the wrist error dynamics as ``J_ε,u^T u_e`` (virtual work:
    ``u_e · θ̇_e,(1,2) = u_e · J_ε,u θ̇_a``), hence the transpose.

    Args:
        J_eps_u: 2x2 input Jacobian.
        tau: Generalised torque on ``[RUD, FE]`` [N m].
        min_ratio: Smallest accepted ``σ_min/σ_max`` of ``J_eps_u``.

    Raises:
        ControlError: if ``J_eps_u`` is non-finite or too badly conditioned.
    """
    return _inverse_transpose_times(_checked_jacobian(J_eps_u, min_ratio), tau)


def _inverse_transpose_times(J: tuple[float, float, float, float, float], tau: np.ndarray
                             ) -> np.ndarray:
    """``J^{-T} τ`` from the entries and determinant of :func:`_checked_jacobian` (Cramer)."""
    a, b, c, d, det = J
    t0, t1 = float(tau[0]), float(tau[1])
    return np.array([(d * t0 - c * t1) / det, (a * t1 - b * t0) / det])


def _checked_jacobian(J_eps_u: np.ndarray, min_ratio: float
                      ) -> tuple[float, float, float, float, float]:
    """Entries ``a, b, c, d`` and determinant of a usable 2x2 input Jacobian.

    Raises:
        ControlError: if ``J_eps_u`` is not 2x2, non-finite or has
            ``σ_min/σ_max < min_ratio``.
    """
    if np.shape(J_eps_u) != (2, 2):
        raise ControlError(f"input Jacobian must be 2x2, got shape {np.shape(J_eps_u)}")
    if type(J_eps_u) is np.ndarray and J_eps_u.dtype == np.float64:
        a, b, c, d = J_eps_u.ravel().tolist()
    else:
        a, b = float(J_eps_u[0, 0]), float(J_eps_u[0, 1])
        c, d = float(J_eps_u[1, 0]), float(J_eps_u[1, 1])
    return _checked_entries(a, b, c, d, min_ratio)


def _checked_entries(a: float, b: float, c: float, d: float, min_ratio: float
                     ) -> tuple[float, float, float, float, float]:
    """:func:`_checked_jacobian` of the entries ``[[a, b], [c, d]]``."""
    if not (_isfinite(a) and _isfinite(b) and _isfinite(c) and _isfinite(d)):
        raise ControlError("input Jacobian is not finite")
    # singular values of a 2x2 in closed form: s1² + s2² = ||J||_F², s1 s2 = |det J|
    det = a * d - b * c
    fro2 = a * a + b * b + c * c + d * d
    disc = _sqrt(max(fro2 * fro2 - 4.0 * det * det, 0.0))
    s_max = _sqrt(0.5 * (fro2 + disc))
    s_min = abs(det) / s_max if s_max > 0 else 0.0
    if not s_max > 0 or s_min < min_ratio * s_max:
        raise ControlError(f"input Jacobian too badly conditioned (sigma_min/sigma_max = "
                           f"{s_min / s_max if s_max > 0 else 0.0:.3g} < {min_ratio})")
    return a, b, c, d, det
