"""The controller update as it was before the real-time routes (issue 11, item 4), frozen.

:class:`OldRouteController` replays the arithmetic of the pre-speed-up code for a
:class:`~tawex_pin.control.pid.PIDController` or :class:`~tawex_pin.control.mrac.MRACController`
inside a :class:`~tawex_pin.control.safety.SafetyLimiter`: the errors and torques on arrays, the
regressors of Eq. 50-51 with numpy products, the adaptive law (Eq. 53, Adams-Bashforth, box
projection) on arrays, the Jacobian through :meth:`IdentifiedJacobian.generic
<tawex_pin.control.jacobians.IdentifiedJacobian.generic>` (``SinglePoseWristJacobian`` and
``InputJacobianSolver`` on the full model's ``J_E2``: the route of the pre-speed-up
``IdentifiedJacobian``) and the safety layer's saturation and slew limit. It reads the
controller's configuration once and keeps its own state, so the two can run side by side on
the same estimates. Valid inputs only: it does not reproduce the error paths.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from tawex_pin.control.jacobians import IdentifiedJacobian, _checked_jacobian
from tawex_pin.control.mrac import GravityRegressor, MRACController, TremorRegressor
from tawex_pin.control.pid import PIDController
from tawex_pin.control.safety import SafetyLimits
from tawex_pin.rotations import zyx_matrix
from tawex_pin.signals import WristEstimate


def old_jacobian(jac: Any, est: WristEstimate) -> np.ndarray:
    """The provider's matrix by the pre-speed-up route."""
    if isinstance(jac, IdentifiedJacobian):
        return jac.generic(est)
    return np.asarray(jac(est), dtype=float)


def old_gravity_X(reg: GravityRegressor, est: WristEstimate) -> np.ndarray:
    """The pre-speed-up ``GravityRegressor.evaluate`` (numpy products)."""
    th = est.Theta if est.Theta is not None else np.array([est.theta_a[1], 0.0, est.theta_a[0]])
    tx, ty, tz = th.tolist()
    cx, sx = math.cos(tx), math.sin(tx)
    cy, sy = math.cos(ty), math.sin(ty)
    cz, sz = math.cos(tz), math.sin(tz)
    Rt = zyx_matrix(cx, sx, cy, sy, cz, sz)
    dy_dz, dy_dx = (0.0, 0.0) if reg.dtheta_y is None else reg.dtheta_y(np.array([tx, ty, tz]))
    J_omega = np.array(((-dy_dz * sz, dy_dz * cz, 1.0),
                        (Rt[0] - dy_dx * sz, Rt[3] + dy_dx * cz, Rt[6])))
    return (J_omega @ reg.skew_up) @ np.array(Rt).reshape(3, 3)


def old_tremor_X(reg: TremorRegressor, t: float) -> np.ndarray:
    """The pre-speed-up ``TremorRegressor.evaluate``."""
    n = reg.eta
    X = np.zeros((2, 4 * n))
    arg = 2 * np.pi * reg.frequencies_hz * t
    X[0, :n] = np.sin(arg)
    X[0, n:2 * n] = np.cos(arg)
    X[1, 2 * n:] = X[0, :2 * n]
    return X


class OldRouteController:
    """A PID / MRAC controller in its safety layer, by the pre-speed-up arithmetic."""

    def __init__(self, ctrl: PIDController, limits: SafetyLimits | None = None) -> None:
        self.ctrl = ctrl  # configuration only (gains, terms, providers); never updated here
        self.limits = SafetyLimits() if limits is None else limits
        self.e_int = np.zeros(2)
        self.e_prev: np.ndarray | None = None
        terms = ctrl.terms if isinstance(ctrl, MRACController) else []
        self.p = [np.zeros(tm.regressor.n_params) for tm in terms]
        self.f_prev: list[np.ndarray | None] = [None] * len(terms)
        self.u_prev = np.zeros(2)
        self.t_prev: float | None = None

    def _pid(self, e_p: np.ndarray, e_d: np.ndarray) -> np.ndarray:
        g = self.ctrl.gains
        p0, p1 = e_p.tolist()
        d0, d1 = e_d.tolist()
        kp, kd = g.k_p, g.k_d
        if g.k_i == 0.0:
            return np.array((-kp * p0 - kd * d0, -kp * p1 - kd * d1))
        i0, i1 = self.e_int.tolist()
        if self.e_prev is not None:
            q0, q1 = self.e_prev.tolist()
            c = 0.5 * self.ctrl.dt
            i0, i1 = i0 + c * (p0 + q0), i1 + c * (p1 + q1)
            lim = self.ctrl.integral_limit
            if lim is not None:
                i0, i1 = min(max(i0, -lim), lim), min(max(i1, -lim), lim)
            self.e_int = np.array((i0, i1))
        self.e_prev = e_p
        ki = -g.k_i
        return np.array((ki * i0 - kp * p0 - kd * d0, ki * i1 - kp * p1 - kd * d1))

    def _torque(self, t: float, est: WristEstimate, e_p: np.ndarray, e_d: np.ndarray
                ) -> np.ndarray:
        tau = self._pid(e_p, e_d)
        if not isinstance(self.ctrl, MRACController):
            return tau
        (p0, p1), (d0, d1), c = e_p.tolist(), e_d.tolist(), self.ctrl.c_V
        s = np.array((c * p0 + d0, c * p1 + d1))
        dt = self.ctrl.dt
        for j, tm in enumerate(self.ctrl.terms):
            reg = tm.regressor
            if isinstance(reg, GravityRegressor):
                X = old_gravity_X(reg, est)
            elif isinstance(reg, TremorRegressor):
                X = old_tremor_X(reg, t)
            else:
                X = reg.evaluate(t, est)
            g = s @ X
            f = tm.gain @ g if tm.gain.ndim == 2 else tm.gain * g
            p = self.p[j]
            if tm.leakage:
                f = f - tm.leakage * p
            f_prev = self.f_prev[j]
            p = p + dt * f if f_prev is None else p + dt * (1.5 * f - 0.5 * f_prev)
            np.minimum(p, tm.bound, out=p)
            np.maximum(p, -tm.bound, out=p)
            self.p[j] = p
            self.f_prev[j] = f
            tau = tau - X @ p
        return tau

    def update(self, t: float, est: WristEstimate) -> np.ndarray:
        """The safe command at ``t`` for a valid estimate (the inner command in :attr:`raw`)."""
        ctrl = self.ctrl
        r, dr = ctrl.reference(t, est)
        e_p = est.theta_a - r
        e_d = est.theta_a_dot - dr
        J = old_jacobian(ctrl.jacobian, est)
        a, b, c, d, det = _checked_jacobian(J, ctrl.min_jacobian_ratio)
        tau = self._torque(t, est, e_p, e_d)
        t0, t1 = float(tau[0]), float(tau[1])
        u = np.array([(d * t0 - c * t1) / det, (a * t1 - b * t0) / det])
        self.raw, self.J, self.tau, self.e_p, self.e_d = u, J, tau, e_p, e_d
        # the safety layer: saturation, then the slew limit over at most one period
        period = 1.0 / ctrl.rate_hz
        dt = period if self.t_prev is None else min(t - self.t_prev, period)
        L, step = self.limits.torque_limit, self.limits.rate_limit * dt
        out = []
        for x, q in zip(u.tolist(), self.u_prev.tolist(), strict=True):
            s = L if x > L else (-L if x < -L else x)
            dd = s - q
            out.append(s if abs(dd) <= step else (q + step if dd > 0 else q - step))
        self.u_prev = np.array(out)
        self.t_prev = t
        return self.u_prev.copy()
