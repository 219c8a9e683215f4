"""The wrist-controller base and the trivial controllers (paper Sec. 5, Fig. 6, Eq. 24, 30).

:class:`WristController` is the common loop of every wrist controller: estimate -> error
(Eq. 24) -> generalised torque ``τ`` -> actuator torques ``u_e = J_ε,u^{-T} τ`` (Eq. 30) through
a :mod:`~tawex_pin.control.jacobians` provider. :class:`ZeroController` outputs nothing and
:class:`SwitchOn` switches a controller on at a given time (the Fig. 13 set-up).

Units: rad, rad/s, N m, s. No module-level mutable state: every buffer lives on an instance.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from ..exceptions import ControlError
from ..signals import Controller, WristEstimate, as_estimate
from .interfaces import ReferenceProvider, StateEstimator
from .jacobians import (
    MIN_JACOBIAN_RATIO,
    IdentifiedJacobian,
    _checked_entries,
    _checked_jacobian,
    _inverse_transpose_times,
)
from .references import ConstantReference, FunctionReference

__all__ = ["SwitchOn", "WristController", "ZeroController"]


class _Log:
    """The last step's internals, for logging and tests (a new one each update).

    Kept as floats (or the arrays of the generic route); the array attributes are built when
    read, so the control loop does not pay for them.
    """

    __slots__ = ("_J", "_e_d", "_e_p", "_tau")

    def __init__(self, e_p: Any = (0.0, 0.0), e_d: Any = (0.0, 0.0), tau: Any = (0.0, 0.0),
                 J: Any = ((1.0, 0.0), (0.0, 1.0))) -> None:
        self._e_p, self._e_d, self._tau, self._J = e_p, e_d, tau, J

    @property
    def e_p(self) -> np.ndarray:
        """``ε_p`` (2,) [rad]."""
        return np.array(self._e_p, dtype=float)

    @property
    def e_d(self) -> np.ndarray:
        """``ε_d`` (2,) [rad/s]."""
        return np.array(self._e_d, dtype=float)

    @property
    def tau(self) -> np.ndarray:
        """``τ`` (2,) [N m]."""
        return np.array(self._tau, dtype=float)

    @property
    def J(self) -> np.ndarray:
        """The input Jacobian used (2, 2)."""
        J = self._J
        if len(J) == 4:  # entries (J11, J12, J21, J22)
            return np.array(((J[0], J[1]), (J[2], J[3])))
        return np.array(J, dtype=float)


_F64 = np.dtype(np.float64)
_isfinite = math.isfinite


def _pair_floats(v: Any) -> tuple[float, float] | None:
    """The two floats of a float64 (2,) array, ``None`` for anything else."""
    if type(v) is np.ndarray and v.dtype is _F64 and v.shape == (2,):
        a, b = v.tolist()
        return a, b
    return None


class WristController:
    """Base of the wrist controllers: estimate -> error -> ``τ`` -> ``u_e = J^{-T} τ``.

    Subclasses implement :meth:`generalized_torque`. The error is Eq. 24:
    ``ε_p = θ_a - θ_r,a``, ``ε_d = θ̇_a - θ̇_r,a``.

    The update has a real-time route for float64 (2,) estimates and references (issue 11,
    item 4): the same steps on Python floats (elementwise, so the errors are numpy's bit for
    bit), the entries of an :class:`~tawex_pin.control.jacobians.IdentifiedJacobian` without an
    array, and the torque from :meth:`_torque`, the float twin of :meth:`generalized_torque`
    (PID and MRAC implement it; for any other subclass it calls :meth:`generalized_torque`).
    Other inputs take the array route of the same steps.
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
        self._last: tuple[Any, Any, Any, Any] | None = None

    @property
    def last(self) -> _Log:
        """The last step's ``e_p``, ``e_d``, ``tau`` and ``J`` (arrays, built when read)."""
        return _Log() if self._last is None else _Log(*self._last)

    def reset(self) -> None:
        """Reset the estimator, the reference, the Jacobian warm start and the subclass state."""
        if self.estimator is not None:
            self.estimator.reset()
        self.reference.reset()
        reset = getattr(self.jacobian, "reset", None)
        if callable(reset):
            reset()
        self._last = None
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
        u0, u1 = self._update_pair(t, measurement)
        return np.array((u0, u1))

    def _update_pair(self, t: float, measurement: Any) -> tuple[float, float]:
        """:meth:`update` returning ``u_e`` as two floats (for :class:`SafetyLimiter
        <tawex_pin.control.safety.SafetyLimiter>`, which works on floats)."""
        if self.estimator is not None:
            est = self.estimator.update(t, measurement)
        elif type(measurement) is WristEstimate:
            est = measurement
        else:
            est = as_estimate(measurement, t)
        ref = self.reference
        if type(ref) is FunctionReference or type(ref) is ConstantReference:
            r0, r1, v0, v1 = ref.floats(t)
        else:
            r, dr = ref(t, est)
            rr, rd = _pair_floats(r), _pair_floats(dr)
            if rr is None or rd is None:
                x0, x1 = self._update_arrays(t, est, r, dr).tolist()
                return x0, x1
            (r0, r1), (v0, v1) = rr, rd
        ta, tad = est.theta_a, est.theta_a_dot
        if not (type(ta) is np.ndarray and ta.dtype is _F64 and ta.shape == (2,)
                and type(tad) is np.ndarray and tad.dtype is _F64 and tad.shape == (2,)):
            x0, x1 = self._update_arrays(t, est, np.array((r0, r1)),
                                         np.array((v0, v1))).tolist()
            return x0, x1
        # the real-time route: the same steps on floats (numpy's elementwise operations)
        a0, a1 = ta.tolist()
        b0, b1 = tad.tolist()
        p0, p1 = a0 - r0, a1 - r1
        d0, d1 = b0 - v0, b1 - v1
        if not _isfinite((p0 + p1) + (d0 + d1)) or (
                est.Theta is not None and not _isfinite(sum(est.Theta.tolist()))):
            raise ControlError(f"non-finite wrist error or estimate at t = {t}: e_p = "
                               f"{[p0, p1]}, e_d = {[d0, d1]}")
        jac = self.jacobian
        if type(jac) is IdentifiedJacobian:  # its entries, without the array
            Jv: Any = jac.entries(est)
            j11, j12, j21, j22 = Jv
            checked = _checked_entries(j11, j12, j21, j22, self.min_jacobian_ratio)
        else:
            Jv = np.asarray(self.jacobian(est), dtype=float)
            checked = _checked_jacobian(Jv, self.min_jacobian_ratio)
        tau = self._torque(t, est, p0, p1, d0, d1)
        a, b, c, d, det = checked
        t0, t1 = tau
        self._last = ((p0, p1), (d0, d1), tau, Jv)
        return (d * t0 - c * t1) / det, (a * t1 - b * t0) / det  # u_e = J^{-T} τ (Eq. 30)

    def _torque(self, t: float, est: WristEstimate, p0: float, p1: float, d0: float,
                d1: float) -> tuple[float, float]:
        """:meth:`generalized_torque` on floats (``ε_p``, ``ε_d`` in, ``τ`` out). Subclasses
        with a float implementation override this; by default it calls
        :meth:`generalized_torque`."""
        tau = np.asarray(self.generalized_torque(t, est, np.array((p0, p1)),
                                                 np.array((d0, d1))), dtype=float)
        if tau.shape != (2,):
            raise ControlError(f"generalized_torque must return 2 numbers, got {tau!r}")
        t0, t1 = tau.tolist()
        return t0, t1

    def _update_arrays(self, t: float, est: WristEstimate, r: Any, dr: Any) -> np.ndarray:
        """:meth:`update` for estimates or references that are not float64 (2,) arrays."""
        e_p = est.theta_a - r
        e_d = est.theta_a_dot - dr
        if not math.isfinite(sum(e_p.tolist()) + sum(e_d.tolist())) or (
                est.Theta is not None and not math.isfinite(sum(est.Theta.tolist()))):
            raise ControlError(f"non-finite wrist error or estimate at t = {t}: e_p = "
                               f"{e_p.tolist()}, e_d = {e_d.tolist()}")
        J = np.asarray(self.jacobian(est), dtype=float)
        checked = _checked_jacobian(J, self.min_jacobian_ratio)
        tau = self.generalized_torque(t, est, e_p, e_d)
        u = _inverse_transpose_times(checked, tau)  # u_e = J^{-T} τ (Eq. 30)
        self._last = (e_p, e_d, tau, J)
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
