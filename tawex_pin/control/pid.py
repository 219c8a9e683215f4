"""PID wrist controller (paper Eq. 46-47, gains of Sec. 6.2).

``u_e = J_ε,u^{-T} (-k_i ε_i - k_p ε_p - k_d ε_d)`` with ``ε_i = ∫ ε_p dt`` (Eq. 47).

The paper writes ``J_e,u^{-1}``; the matrix that multiplies ``u_e`` in the error dynamics
(Eq. 30) is ``J_ε,u^T``, so the consistent inverse is ``J_ε,u^{-T}`` (see
:func:`~tawex_pin.control.base.generalized_to_actuator`). The gains act on the generalised
torque: ``k_p`` [N m/rad], ``k_d`` [N m s/rad], ``k_i`` [N m/(rad s)].

The integral is the trapezoidal rule over the control samples (the authors' code uses a
two-step Adams-Bashforth extrapolation; the trapezoid is the exact integral of the piecewise
linear error and never overshoots). An optional clamp bounds ``|ε_i|`` (anti-windup).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..exceptions import ControlError
from ..signals import WristEstimate
from .controller import WristController
from .interfaces import ReferenceProvider, StateEstimator
from .stability import StabilityReport, check_gains

__all__ = ["PAPER_GAINS", "PIDController", "PIDGains"]


@dataclass(frozen=True)
class PIDGains:
    """PID gains on the wrist error (Eq. 46)."""

    k_i: float = 0.25
    """Integral gain [N m/(rad s)] (Sec. 6.2: 0.25)."""
    k_p: float = 1.0
    """Proportional gain [N m/rad] (Sec. 6.2: 1)."""
    k_d: float = 0.75
    """Derivative gain [N m s/rad] (Sec. 6.2: 0.75)."""

    def __post_init__(self) -> None:
        for name in ("k_i", "k_p", "k_d"):
            v = float(getattr(self, name))
            if not math.isfinite(v) or v < 0:
                raise ControlError(f"gain {name} must be finite and >= 0, got {v}")
            object.__setattr__(self, name, v)

    def pd(self) -> PIDGains:
        """The same gains with ``k_i = 0`` (the paper's PD controllers)."""
        return PIDGains(0.0, self.k_p, self.k_d)

    def scaled(self, factor: float) -> PIDGains:
        """All gains multiplied by ``factor`` (the tremor runs scale the PD by 0.1)."""
        return PIDGains(self.k_i * factor, self.k_p * factor, self.k_d * factor)


PAPER_GAINS = PIDGains()
"""``k_i = 0.25, k_p = 1, k_d = 0.75`` (Sec. 6.2)."""


class PIDController(WristController):
    """PID (or PD, ``k_i = 0``) on the wrist error, Eq. 46-47, through ``J_ε,u^{-T}``."""

    def __init__(self, gains: PIDGains, jacobian: Callable[[WristEstimate], np.ndarray],
                 reference: ReferenceProvider, rate_hz: float = 200.0,
                 estimator: StateEstimator | None = None, kappas: np.ndarray | None = None,
                 on_violation: str = "raise", integral_limit: float | None = None) -> None:
        """Args:
        gains: PID gains.
        jacobian: Input-Jacobian provider (true ``J_eps_u`` or identified ``Ĵ_eps_u``).
        reference: Reference provider.
        rate_hz: Control rate [Hz].
        estimator: Optional state estimator.
        kappas: Eigenvalues of ``M_ε^{-1}`` over the workspace
            (:func:`~tawex_pin.control.stability.kappa_m`); when given, the gains are checked
            against Routh-Hurwitz (Eq. 48-49) at construction.
        on_violation: ``"raise"``, ``"warn"`` or ``"ignore"`` for failed checks.
        integral_limit: Optional bound on each component of ``|ε_i|`` [rad s].

        Raises:
            ControlError: for gains violating Eq. 48-49 (with ``on_violation="raise"``), or a
                non-positive ``integral_limit``.
        """
        super().__init__(jacobian, reference, rate_hz, estimator)
        if integral_limit is not None and not (integral_limit > 0 and
                                               math.isfinite(integral_limit)):
            raise ControlError(f"integral_limit must be finite and > 0 [rad s], got "
                               f"{integral_limit}")
        self.gains = gains
        self.integral_limit = integral_limit
        self.stability: StabilityReport | None = None
        if kappas is not None:
            self.stability = check_gains(gains.k_i, gains.k_p, gains.k_d, kappas,
                                         on_violation=on_violation)
        self._e_int = (0.0, 0.0)  # ε_i [rad s]
        self._e_prev: tuple[float, float] | None = None  # the previous ε_p

    def _reset_state(self) -> None:
        self._e_int = (0.0, 0.0)
        self._e_prev = None

    @property
    def integral(self) -> np.ndarray:
        """The integral error ``ε_i`` [rad s] (Eq. 47), a copy."""
        return np.array(self._e_int)

    def generalized_torque(self, t: float, est: WristEstimate, e_p: np.ndarray,
                           e_d: np.ndarray) -> np.ndarray:
        """``τ = -k_i ε_i - k_p ε_p - k_d ε_d`` [N m] (Eq. 46 without adaptive terms).

        Advances ``ε_i`` (the trapezoid from the previous ``ε_p``).
        """
        p0, p1 = np.asarray(e_p, dtype=float).tolist()
        d0, d1 = np.asarray(e_d, dtype=float).tolist()
        return np.array(self._pid_torque(p0, p1, d0, d1))

    def _torque(self, t: float, est: WristEstimate, p0: float, p1: float, d0: float,
                d1: float) -> tuple[float, float]:
        if type(self).generalized_torque is not PIDController.generalized_torque:
            return super()._torque(t, est, p0, p1, d0, d1)  # a subclass's own law
        return self._pid_torque(p0, p1, d0, d1)

    def _pid_torque(self, p0: float, p1: float, d0: float, d1: float) -> tuple[float, float]:
        """:meth:`generalized_torque` on floats, in numpy's order of operations."""
        g = self.gains
        kp, kd = g.k_p, g.k_d
        if g.k_i == 0.0:  # PD: ε_i stays zero
            return -kp * p0 - kd * d0, -kp * p1 - kd * d1
        i0, i1 = self._e_int
        prev = self._e_prev
        if prev is not None:  # trapezoidal ε_i (Eq. 47)
            q0, q1 = prev
            c = 0.5 * self.dt
            i0, i1 = i0 + c * (p0 + q0), i1 + c * (p1 + q1)
            lim = self.integral_limit
            if lim is not None:
                i0, i1 = min(max(i0, -lim), lim), min(max(i1, -lim), lim)
            self._e_int = (i0, i1)
        self._e_prev = (p0, p1)
        ki = -g.k_i
        return ki * i0 - kp * p0 - kd * d0, ki * i1 - kp * p1 - kd * d1
