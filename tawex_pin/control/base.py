"""The controller interface of the control framework (paper Fig. 6, Sec. 5).

A controller is a fixed-rate, stateful component::

    ctrl.reset()
    u_e = ctrl.update(t, measurement)   # every 1 / ctrl.rate_hz seconds (200 Hz default)

It is fed by three small collaborators, each a :class:`typing.Protocol`:

* a :class:`StateEstimator` turning the raw measurement into a :class:`WristEstimate`
  (``θ_a``, ``θ̇_a`` and, where available, ``Θ``, ``d_w``, ``θ_e``); without one, the measurement
  itself must already look like an estimate (see :func:`as_estimate`);
* a :class:`ReferenceProvider` giving the voluntary-motion reference ``θ_r,a``, ``θ̇_r,a``
  (truth in the paper's simulations; a BMFLC split online in
  :class:`~tawex_pin.estimation.bmflc.BMFLCReference`);
* a :class:`JacobianProvider` giving the 2x2 input Jacobian ``J_eps_u`` at the estimate (true,
  :class:`ModelJacobian`; identified ``Ĵ_eps_u``, any callable with the same signature; or a
  tabulated one, :class:`TabulatedJacobian`, for hard real-time use).

Every wrist controller computes a generalised torque ``τ`` on ``θ_a`` and maps it to the two
actuator torques through the transpose of the input Jacobian: Eq. 30 has ``J_ε,u^T u_e`` as the
generalised input, so ``u_e = J_ε,u^{-T} τ`` (the paper's Eq. 46 writes ``J_e,u^{-1}`` for the
same matrix ``J_ε,u^T``; the authors' code solves with that transposed matrix too).

Units: rad, rad/s, N m, s. No module-level mutable state: every buffer lives on an instance.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Protocol, runtime_checkable

import numpy as np
import pinocchio as pin

from ..exceptions import ClosureError, ControlError
from ..kinematics import solve_closure
from ..params import Params
from ..references import augmentation_reference

if TYPE_CHECKING:
    from ..model import TawexModel

__all__ = [
    "ConstantJacobian",
    "ConstantReference",
    "Controller",
    "FunctionReference",
    "IdentifiedJacobian",
    "JacobianProvider",
    "ModelJacobian",
    "ReferenceProvider",
    "StateEstimator",
    "SwitchOn",
    "TabulatedJacobian",
    "WristController",
    "WristEstimate",
    "ZeroController",
    "as_estimate",
    "augmentation_reference",
    "generalized_to_actuator",
]

#: Smallest ``σ_min/σ_max`` of the input Jacobian a controller accepts (the authors' code stops
#: below an eigenvalue-modulus ratio of 0.05; singular values are the honest measure).
MIN_JACOBIAN_RATIO = 0.02


@dataclass(frozen=True)
class WristEstimate:
    """State estimate the controllers work on (SI units).

    Attributes:
        t: Time stamp of the underlying measurement [s].
        theta_a: Wrist coordinates ``[RUD, FE]`` [rad] (the paper's ``θ_a``; from the IMUs the
            authors use ``[θ_z, θ_x]`` of the relative rotation, equal to ``θ_a`` for the
            RUD-FE wrist).
        dtheta_a: Their rates [rad/s].
        Theta: Euler angles ``[θ_x, θ_y, θ_z]`` (intrinsic z-y-x) of A2 in A1 [rad], if known.
        d_w: Position of A2 in A1 [m], if known.
        theta_e: Exoskeleton joint angles 1..6 [rad], if known (encoders).
    """

    t: float
    theta_a: np.ndarray
    dtheta_a: np.ndarray
    Theta: np.ndarray | None = None
    d_w: np.ndarray | None = None
    theta_e: np.ndarray | None = None

    def is_finite(self) -> bool:
        """True when every present field is finite."""
        if not math.isfinite(self.t):
            return False
        for a in (self.theta_a, self.dtheta_a, self.Theta, self.d_w, self.theta_e):
            if a is not None and not np.all(np.isfinite(a)):
                return False
        return True


_FIELDS = ("theta_a", "dtheta_a", "Theta", "d_w", "theta_e")


def as_estimate(measurement: Any, t: float | None = None) -> WristEstimate:
    """Read a :class:`WristEstimate` from an estimate, a mapping or an attribute object.

    Accepted keys/attributes: ``theta_a`` and ``dtheta_a`` (or ``theta_a_dot``, as in
    :class:`tawex_pin.simulate.Measurement`) (required), ``Theta``, ``d_w``, ``theta_e``
    (optional) and ``t`` (the time stamp; ``t`` argument when absent).

    Raises:
        ControlError: when ``theta_a`` or ``dtheta_a`` is missing or not a 2-vector.
    """
    if isinstance(measurement, WristEstimate):
        return measurement
    get: Callable[[str], Any]
    if isinstance(measurement, Mapping):
        get = measurement.get
    else:
        def get(name: str) -> Any:
            return getattr(measurement, name, None)
    vals: dict[str, Any] = {}
    for name in _FIELDS:
        v = get(name)
        if v is None and name == "dtheta_a":
            v = get("theta_a_dot")  # the simulator's Measurement spells it so
        vals[name] = None if v is None else np.asarray(v, dtype=float)
    for name in ("theta_a", "dtheta_a"):
        if vals[name] is None or vals[name].shape != (2,):
            raise ControlError(f"measurement.{name} must be a 2-vector [rad, rad/s], got "
                               f"{vals[name]!r}")
    stamp = get("t")
    if stamp is None:
        stamp = float("nan") if t is None else t
    return WristEstimate(t=float(stamp), **vals)


# --------------------------------------------------------------------------------------------
# Protocols
# --------------------------------------------------------------------------------------------


@runtime_checkable
class Controller(Protocol):
    """Anything that maps ``(t, measurement)`` to the two actuator torques at a fixed rate."""

    rate_hz: float

    def reset(self) -> None:
        """Forget all internal state (integrators, adaptive parameters, faults)."""

    def update(self, t: float, measurement: Any) -> np.ndarray:
        """Actuator torques ``u_e`` (2,) [N m] for time ``t`` [s]."""


@runtime_checkable
class StateEstimator(Protocol):
    """Turns raw sensor readings into a :class:`WristEstimate`."""

    def reset(self) -> None:
        """Forget the state."""

    def update(self, t: float, measurement: Any) -> WristEstimate:
        """Fuse ``measurement`` taken at time ``t`` [s] and return the estimate."""


@runtime_checkable
class ReferenceProvider(Protocol):
    """Voluntary-motion reference ``(θ_r,a, θ̇_r,a)`` [rad, rad/s] at time ``t``."""

    def reset(self) -> None:
        """Forget any state (filters)."""

    def __call__(self, t: float, estimate: WristEstimate) -> tuple[np.ndarray, np.ndarray]:
        """Reference position and rate (2,), (2,)."""


class JacobianProvider(Protocol):
    """The 2x2 input Jacobian (rows actuated joints 1, 2; columns RUD, FE) at an estimate."""

    def __call__(self, estimate: WristEstimate) -> np.ndarray:
        """``J_eps_u`` (2, 2)."""


# --------------------------------------------------------------------------------------------
# References
# --------------------------------------------------------------------------------------------


def _pair(value: Any, what: str) -> np.ndarray:
    """``value`` as a finite 2-vector, or a :class:`ControlError` naming ``what``."""
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ControlError(f"{what} must be 2 numbers, got {value!r}") from exc
    if a.shape != (2,):
        raise ControlError(f"{what} must have shape (2,), got {a.shape}")
    if not (math.isfinite(a[0]) and math.isfinite(a[1])):
        raise ControlError(f"{what} is not finite: {a.tolist()}")
    return a


class ConstantReference:
    """A constant reference (e.g. the default pose held in the tremor runs)."""

    def __init__(self, theta_r: Any = (0.0, 0.0)) -> None:
        """Args: theta_r: the held wrist configuration [RUD, FE] [rad].

        Raises:
            ControlError: ``theta_r`` is not a finite 2-vector.
        """
        self._r = _pair(theta_r, "ConstantReference.theta_r")
        self._zero = np.zeros(2)

    def reset(self) -> None:
        """Stateless."""

    def __call__(self, t: float, estimate: WristEstimate) -> tuple[np.ndarray, np.ndarray]:
        """``(θ_r, 0)``."""
        return self._r, self._zero


class FunctionReference:
    """A reference given as a function of time ``fn(t) -> (r, ṙ, ...)``.

    ``fn`` returns the reference [rad] and its rate [rad/s], each of shape (2,); further
    items are ignored, so :func:`~tawex_pin.references.augmentation_reference` (which also
    returns ``r̈``) can be passed as it is.
    """

    def __init__(self, fn: Callable[[float], tuple[np.ndarray, ...]]) -> None:
        """Args: fn: returns ``(r, ṙ, ...)`` at ``t`` [s]."""
        self._fn = fn

    def reset(self) -> None:
        """Stateless."""

    def __call__(self, t: float, estimate: WristEstimate) -> tuple[np.ndarray, np.ndarray]:
        """The first two items of ``fn(t)``: ``(θ_r, θ̇_r)`` [rad, rad/s].

        Raises:
            ControlError: ``fn`` returned fewer than two items, or not finite 2-vectors.
        """
        out = self._fn(t)
        try:
            r, dr = out[0], out[1]
        except (TypeError, IndexError, KeyError) as exc:
            raise ControlError(f"FunctionReference: fn(t) must return (r, dr, ...), got "
                               f"{out!r}") from exc
        return _pair(r, "reference r(t)"), _pair(dr, "reference rate dr(t)")


# --------------------------------------------------------------------------------------------
# Jacobian providers
# --------------------------------------------------------------------------------------------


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
            sol = solve_closure(self.params, estimate.theta_a, self._theta_e)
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

    Built for the control rate: the fitted model's constants are computed once at construction
    (:class:`~tawex_pin.identification.jacobian.SinglePoseWristJacobian`) and the solve skips the
    SVD (:class:`~tawex_pin.kinematics.InputJacobianSolver`), ~16 µs per call (was ~160 µs).
    """

    def __init__(self, fitted: Any, model: TawexModel) -> None:
        """Args:
        fitted: A :class:`tawex_pin.identification.FittedWristModel`.
        model: Model object (exoskeleton kinematics).
        """
        from ..identification.jacobian import SinglePoseWristJacobian
        from ..kinematics import InputJacobianSolver

        self._fitted = fitted
        self.model = model
        self._jw = SinglePoseWristJacobian(fitted)
        self._solve = InputJacobianSolver()
        self._data = model.model.createData()
        self._q = model.q_from(np.zeros(2), np.zeros(6))
        self._fid = model.frame_ids["E2"]

    @property
    def fitted(self) -> Any:
        """The fitted wrist model (read-only: its constants are precomputed)."""
        return self._fitted

    def __call__(self, estimate: WristEstimate) -> np.ndarray:
        """``Ĵ_eps_u`` (2, 2), a fresh array.

        Raises:
            ControlError: without ``Theta`` or ``theta_e`` in the estimate.
            IdentificationError: where the fitted constraint does not determine θy.
            ClosureError: ``reason="singular"`` where the exoskeleton Jacobian is singular.
        """
        if estimate.Theta is None or estimate.theta_e is None:
            raise ControlError("IdentifiedJacobian needs estimate.Theta and estimate.theta_e")
        m = self.model
        q = self._q
        q[m.q_exo] = estimate.theta_e
        J_e = pin.computeFrameJacobian(m.model, self._data, q, self._fid, pin.LOCAL)[:, m.v_exo]
        return self._solve(J_e, self._jw(estimate.Theta), estimate.theta_a)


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
        from ..estimation.kalman import exo_ik
        from ..identification import estimated_input_jacobian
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


# --------------------------------------------------------------------------------------------
# Controllers
# --------------------------------------------------------------------------------------------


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
    a, b = float(J_eps_u[0, 0]), float(J_eps_u[0, 1])
    c, d = float(J_eps_u[1, 0]), float(J_eps_u[1, 1])
    if not (math.isfinite(a) and math.isfinite(b) and math.isfinite(c) and math.isfinite(d)):
        raise ControlError("input Jacobian is not finite")
    # singular values of a 2x2 in closed form: s1² + s2² = ||J||_F², s1 s2 = |det J|
    det = a * d - b * c
    fro2 = a * a + b * b + c * c + d * d
    disc = math.sqrt(max(fro2 * fro2 - 4.0 * det * det, 0.0))
    s_max = math.sqrt(0.5 * (fro2 + disc))
    s_min = abs(det) / s_max if s_max > 0 else 0.0
    if not s_max > 0 or s_min < min_ratio * s_max:
        raise ControlError(f"input Jacobian too badly conditioned (sigma_min/sigma_max = "
                           f"{s_min / s_max if s_max > 0 else 0.0:.3g} < {min_ratio})")
    return a, b, c, d, det


@dataclass
class _Log:
    """The last step's internals, for logging and tests (overwritten each update)."""

    e_p: np.ndarray = field(default_factory=lambda: np.zeros(2))
    e_d: np.ndarray = field(default_factory=lambda: np.zeros(2))
    tau: np.ndarray = field(default_factory=lambda: np.zeros(2))
    J: np.ndarray = field(default_factory=lambda: np.eye(2))


class WristController:
    """Base of the wrist controllers: estimate -> error -> ``τ`` -> ``u_e = J^{-T} τ``.

    Subclasses implement :meth:`generalized_torque`. The error is Eq. 24:
    ``ε_p = θ_a - θ_r,a``, ``ε_d = θ̇_a - θ̇_r,a``.
    """

    def __init__(self, jacobian: Callable[[WristEstimate], np.ndarray],
                 reference: ReferenceProvider, rate_hz: float = 200.0,
                 estimator: StateEstimator | None = None,
                 min_jacobian_ratio: float = MIN_JACOBIAN_RATIO) -> None:
        """Args:
        jacobian: Input-Jacobian provider (true or identified).
        reference: Reference provider.
        rate_hz: Control rate [Hz] (200 Hz in the paper's simulations).
        estimator: Optional state estimator run on each measurement first.
        min_jacobian_ratio: Conditioning guard of :func:`generalized_to_actuator`.

        Raises:
            ControlError: for a non-positive rate or a ``min_jacobian_ratio`` outside (0, 1).
        """
        if not (math.isfinite(rate_hz) and rate_hz > 0):
            raise ControlError(f"rate_hz must be > 0, got {rate_hz}")
        if not 0.0 < min_jacobian_ratio < 1.0:
            raise ControlError(f"min_jacobian_ratio must lie in (0, 1), got {min_jacobian_ratio}")
        self.jacobian = jacobian
        self.reference = reference
        self.rate_hz = float(rate_hz)
        self.dt = 1.0 / self.rate_hz
        self.estimator = estimator
        self.min_jacobian_ratio = min_jacobian_ratio
        self.last = _Log()

    def reset(self) -> None:
        """Reset the estimator, the reference, the Jacobian warm start and the subclass state."""
        if self.estimator is not None:
            self.estimator.reset()
        self.reference.reset()
        reset = getattr(self.jacobian, "reset", None)
        if callable(reset):
            reset()
        self.last = _Log()
        self._reset_state()

    def _reset_state(self) -> None:
        """Subclass state (integrators, adaptive parameters)."""

    def generalized_torque(self, t: float, est: WristEstimate, e_p: np.ndarray,
                           e_d: np.ndarray) -> np.ndarray:
        """Generalised torque ``τ`` on ``θ_a`` [N m]; implemented by subclasses."""
        raise NotImplementedError

    def observe(self, t: float, measurement: Any) -> WristEstimate:
        """Run the estimator and the reference on a measurement without controlling.

        Lets filters (Kalman, BMFLC) converge while the controller is switched off
        (:class:`SwitchOn`); integrators and adaptive parameters do not move.
        """
        est = self.estimator.update(t, measurement) if self.estimator is not None else \
            as_estimate(measurement, t)
        self.reference(t, est)
        return est

    def update(self, t: float, measurement: Any) -> np.ndarray:
        """One control step (call at ``rate_hz``): returns ``u_e`` (2,) [N m].

        Everything that can fail (the estimate, the reference, the input Jacobian and its
        conditioning) is checked before the integrator and the adaptive parameters move, so a
        refused step leaves the controller state as it was.

        Raises:
            ControlError: for a malformed or non-finite measurement/estimate/reference or an
                unusable input Jacobian (wrap the controller in
                :class:`~tawex_pin.control.safety.SafetyLimiter` to turn these into a latched
                zero-torque fault).
        """
        if self.estimator is not None:
            est = self.estimator.update(t, measurement)
        else:
            est = as_estimate(measurement, t)
        r, dr = self.reference(t, est)
        e_p = est.theta_a - r
        e_d = est.dtheta_a - dr
        if not math.isfinite(float(e_p @ e_p + e_d @ e_d)) or (
                est.Theta is not None and not math.isfinite(float(est.Theta @ est.Theta))):
            raise ControlError(f"non-finite wrist error or estimate at t = {t}: e_p = "
                               f"{e_p.tolist()}, e_d = {e_d.tolist()}")
        J = np.asarray(self.jacobian(est), dtype=float)
        checked = _checked_jacobian(J, self.min_jacobian_ratio)
        tau = self.generalized_torque(t, est, e_p, e_d)
        u = _inverse_transpose_times(checked, tau)  # u_e = J^{-T} τ (Eq. 30)
        self.last = _Log(e_p=e_p, e_d=e_d, tau=tau, J=J)
        return u

    __call__ = update


class ZeroController:
    """No control: always zero torque (the "no control" runs)."""

    def __init__(self, rate_hz: float = 200.0) -> None:
        """Args: rate_hz: nominal rate [Hz]."""
        self.rate_hz = float(rate_hz)
        self._zero = np.zeros(2)

    def reset(self) -> None:
        """Stateless."""

    def update(self, t: float, measurement: Any) -> np.ndarray:
        """``[0, 0]``."""
        return self._zero.copy()

    __call__ = update


class SwitchOn:
    """Zero torque before ``t_on``, the wrapped controller afterwards (Fig. 13: on at t > 5 s).

    The inner controller is not updated before ``t_on``, so its integrators and adaptive
    parameters start at switch-on, as in the authors' runs; if it has an ``observe`` method
    (:meth:`WristController.observe`) that is called instead, so its estimator and reference
    filters run from the start.
    """

    def __init__(self, controller: Controller, t_on: float) -> None:
        """Args: controller: the wrapped controller; t_on: switch-on time [s]."""
        self.controller = controller
        self.t_on = float(t_on)
        self.rate_hz = controller.rate_hz

    def reset(self) -> None:
        """Reset the inner controller."""
        self.controller.reset()

    def update(self, t: float, measurement: Any) -> np.ndarray:
        """``u_e`` [N m]."""
        if t <= self.t_on:
            observe = getattr(self.controller, "observe", None)
            if callable(observe):
                observe(t, measurement)
            return np.zeros(2)
        return self.controller.update(t, measurement)

    __call__ = update
