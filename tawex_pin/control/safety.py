"""Safety layer around any controller: saturation, rate limit, fault latch (Sec. 2, issue 5).

:class:`SafetyLimiter` wraps a controller and guarantees, for every call:

* each actuator command is within ``±torque_limit`` (1.5 N m, the XL-430 peak torque; lower it
  to limit the load on the user, as Sec. 2 suggests);
* each command changes by at most ``rate_limit · Δt`` from the previous output, ``Δt`` the
  time since the previous call but at most one nominal period ``1/rate_hz`` (after a stalled
  loop the held command must not jump: the slew is per sample, never more than at the
  nominal rate);
* a non-finite measurement (nested mappings, sequences and objects included), a stale,
  future or out-of-order time stamp, a non-finite inner command or any exception of the inner
  controller (e.g. a singular input Jacobian, or a bug) latches a fault: the output is zero
  torque until :meth:`SafetyLimiter.reset`. (Zero is applied at once, not rate-limited: on
  this device zero torque is the safe state.)

Inside the limits the inner command passes through bit-for-bit unchanged.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..exceptions import ControlError
from ..signals import Controller, Measurement, WristEstimate
from .controller import WristController

__all__ = ["Fault", "SafetyLimiter", "SafetyLimits", "rate_limit", "saturate"]


def saturate(u: Any, limit: float) -> np.ndarray:
    """Clip each component of ``u`` to ``[-limit, limit]`` (idempotent; NaN stays NaN)."""
    return np.clip(np.asarray(u, dtype=float), -limit, limit)


def rate_limit(u: np.ndarray, u_prev: np.ndarray, max_step: float) -> np.ndarray:
    """Limit ``|u - u_prev| <= max_step`` per component; exact pass-through inside."""
    du = u - u_prev
    return np.where(np.abs(du) <= max_step, u, u_prev + np.sign(du) * max_step)


@dataclass(frozen=True)
class SafetyLimits:
    """Limits enforced by :class:`SafetyLimiter` (SI)."""

    torque_limit: float = 1.5
    """Per-actuator torque bound [N m] (XL-430: 1.5 N m; ``ExoParams.torque_limit``)."""
    rate_limit: float = 200.0
    """Per-actuator slew-rate bound [N m/s] (full scale in 7.5 ms; an 8 Hz, 1 N m tremor
    command needs 50 N m/s)."""
    max_age: float = 0.02
    """Largest accepted age ``t - measurement.t`` of a measurement [s] (4 periods at 200 Hz)."""
    require_timestamp: bool = False
    """Treat a measurement without a time stamp as stale."""

    def __post_init__(self) -> None:
        for name in ("torque_limit", "rate_limit", "max_age"):
            v = float(getattr(self, name))
            if not (v > 0 and math.isfinite(v)):  # an infinite limit is no limit
                raise ControlError(f"SafetyLimits.{name} must be finite and > 0, got {v}")
            object.__setattr__(self, name, v)


@dataclass(frozen=True)
class Fault:
    """A latched fault."""

    t: float
    """Controller time at which it latched [s]."""
    reason: str
    """``"non_finite_measurement"``, ``"stale_measurement"``, ``"time_not_increasing"``,
    ``"non_finite_command"`` or ``"controller_error"``."""
    detail: str = ""
    """Human-readable detail (the exception message, the age...)."""


_MAX_DEPTH = 4  # nesting levels of a measurement that are inspected
_F64 = np.dtype(np.float64)
_isfinite = math.isfinite


def _children(v: Any) -> list[Any] | None:
    """The members of a container measurement field (``None`` for a leaf)."""
    if isinstance(v, WristEstimate):
        return [v.theta_a, v.theta_a_dot, v.Theta, v.d_w, v.theta_e]
    if isinstance(v, Mapping):
        return list(v.values())
    if isinstance(v, (list, tuple)):
        return list(v)
    if isinstance(v, (np.ndarray, np.generic, str, bytes, bool, int, float)) or v is None:
        return None
    d = getattr(v, "__dict__", None)
    if d is not None:
        return list(d.values())
    slots = getattr(type(v), "__dataclass_fields__", None)
    if slots:
        return [getattr(v, k) for k in slots]
    return None


def _estimate_finite(m: WristEstimate) -> bool | None:
    """Finiteness of a :class:`WristEstimate` of 1-D float64 arrays from one sum of all their
    entries (NaN and Inf propagate; a sum that overflows, entries near 1e308, also counts as
    non-finite); ``None`` when a field is not such an array (the general walk decides)."""
    total = 0 + m.t  # the sum of [t, *theta_a, ...] from the left, as sum() of one list
    for v in (m.theta_a, m.theta_a_dot, m.Theta, m.d_w, m.theta_e):
        if v is None:
            continue
        if type(v) is not np.ndarray or v.dtype is not _F64 or v.ndim != 1:
            return None
        total = sum(v.tolist(), total)
    return _isfinite(total)


def _measurement_finite(m: Measurement) -> bool | None:
    """:func:`_all_finite` of a :class:`Measurement`'s fields (the simulator's measurements)
    without the generic walk: the same checks in the same order (a float's ``isfinite``, an
    array's ``isfinite(w @ w)``), so the same verdict; ``None`` when a field is neither a
    float nor a float64 array (the general walk decides)."""
    for v in m.__dict__.values():  # the fields, in the order _children lists them
        if type(v) is np.ndarray and v.dtype is _F64:
            w = v if v.ndim == 1 else v.ravel()
            if not _isfinite(w @ w):
                return False
        elif type(v) is float:
            if not _isfinite(v):
                return False
        else:
            return None
    return True


def _numeric_fields(measurement: Any) -> list[Any]:
    kids = _children(measurement)
    return [measurement] if kids is None else kids


def _all_finite(values: list[Any], depth: int = 0) -> bool:
    for v in values:
        if v is None or isinstance(v, (str, bytes, bool)):
            continue
        if isinstance(v, np.ndarray) and v.dtype == np.float64:
            # one BLAS call: NaN/Inf propagate (|x| > 1e154 also counts as non-finite)
            w = v if v.ndim == 1 else v.ravel()
            if not math.isfinite(w @ w):
                return False
            continue
        if isinstance(v, float):
            if not math.isfinite(v):
                return False
            continue
        kids = _children(v)
        if kids is not None:
            if depth < _MAX_DEPTH and not _all_finite(kids, depth + 1):
                return False
            continue
        try:
            a = np.asarray(v, dtype=float)
        except (TypeError, ValueError):
            continue
        if not np.all(np.isfinite(a)):
            return False
    return True


def _stamp(measurement: Any) -> float | None:
    if isinstance(measurement, Mapping):
        s = measurement.get("t")
    else:
        s = getattr(measurement, "t", None)
    return None if s is None else float(s)


class SafetyLimiter:
    """Wrap a controller with saturation, a rate limit and a latching fault monitor."""

    def __init__(self, controller: Controller, limits: SafetyLimits | None = None) -> None:
        """Args:
        controller: The wrapped controller (anything with ``reset``, ``update``, ``rate_hz``).
        limits: The limits (default :class:`SafetyLimits`).
        """
        self.controller = controller
        self.limits = SafetyLimits() if limits is None else limits
        self.rate_hz = float(controller.rate_hz)
        self._u_prev = (0.0, 0.0)  # the previous output [N m]
        self._t_prev: float | None = None
        self.fault: Fault | None = None
        self.saturated = False
        """True when the last command was clipped by the torque limit."""
        self.rate_limited = False
        """True when the last command was slowed by the rate limit."""
        self._raw: Any = (0.0, 0.0)  # the inner controller's last command: array or floats

    @property
    def raw(self) -> np.ndarray:
        """The inner controller's last command (before limiting) [N m]."""
        r = self._raw
        return r if type(r) is np.ndarray else np.array(r)

    @raw.setter
    def raw(self, value: Any) -> None:
        self._raw = np.asarray(value, dtype=float)

    def reset(self) -> None:
        """Clear the fault latch and the limiter state, and reset the inner controller."""
        self.controller.reset()
        self._u_prev = (0.0, 0.0)  # the previous output [N m]
        self._t_prev = None
        self.fault = None
        self.saturated = False
        self.rate_limited = False
        self._raw = (0.0, 0.0)

    def _latch(self, t: float, reason: str, detail: str = "") -> np.ndarray:
        if self.fault is None:
            self.fault = Fault(t=t, reason=reason, detail=detail)
        self._u_prev = (0.0, 0.0)  # the previous output [N m]
        self.saturated = False
        self.rate_limited = False
        return np.zeros(2)

    def update(self, t: float, measurement: Any) -> np.ndarray:
        """Safe actuator command ``u_e`` (2,) [N m] for time ``t`` [s]."""
        if self.fault is not None:
            return np.zeros(2)
        lim = self.limits
        try:
            t = float(t)
        except (TypeError, ValueError):
            return self._latch(math.nan, "time_not_increasing", f"t = {t!r} is not a number")
        if not _isfinite(t):
            return self._latch(t, "time_not_increasing", f"t = {t}")
        if self._t_prev is not None and t <= self._t_prev:
            return self._latch(t, "time_not_increasing", f"t = {t} after {self._t_prev}")
        kind = type(measurement)
        ok = (_estimate_finite(measurement) if kind is WristEstimate else
              _measurement_finite(measurement) if kind is Measurement else None)
        stamp: float | None
        if ok:  # a WristEstimate of arrays (its t in the finite sum) or a Measurement of
            stamp = float(measurement.t)  # floats and arrays (its t checked): t is finite
        elif ok is not None:
            return self._latch(t, "non_finite_measurement")
        else:
            ok = _all_finite(_numeric_fields(measurement))
            if not ok:
                return self._latch(t, "non_finite_measurement")
            try:
                stamp = _stamp(measurement)
            except (TypeError, ValueError):
                return self._latch(t, "non_finite_measurement", "time stamp is not a number")
            if stamp is not None and not _isfinite(stamp):
                return self._latch(t, "non_finite_measurement", f"time stamp {stamp}")
        if stamp is None:
            if lim.require_timestamp:
                return self._latch(t, "stale_measurement", "no time stamp")
        elif stamp > t + 1e-9:
            return self._latch(t, "stale_measurement",
                               f"time stamp {stamp:.6g} s is {stamp - t:.4g} s in the future")
        elif t - stamp > lim.max_age:
            return self._latch(t, "stale_measurement", f"age {t - stamp:.4g} s > max_age "
                                                       f"{lim.max_age:g} s")
        ctrl = self.controller
        try:
            if isinstance(ctrl, WristController) and type(ctrl).update is WristController.update:
                u0, u1 = ctrl._update_pair(t, measurement)  # floats, no array in between
                raw: Any = (u0, u1)
            else:
                u = ctrl.update(t, measurement)
                if type(u) is not np.ndarray or u.dtype is not _F64:
                    u = np.asarray(u, dtype=float)
                raw = u
        except Exception as exc:  # any failure of the inner loop: zero torque, latched
            return self._latch(t, "controller_error", f"{type(exc).__name__}: {exc}")
        if type(raw) is not tuple:
            if u.shape != (2,):
                return self._latch(t, "non_finite_command", f"u = {u!r}")
            u0, u1 = u.tolist()
        if not (_isfinite(u0) and _isfinite(u1)):
            return self._latch(t, "non_finite_command", f"u = {np.array(raw)!r}")
        self._raw = raw
        t_prev = self._t_prev
        period = 1.0 / self.rate_hz
        dt = period if t_prev is None else min(t - t_prev, period)
        # per component, scalar math (same results as saturate() and rate_limit())
        L = lim.torque_limit
        step = lim.rate_limit * dt
        q0, q1 = self._u_prev
        s0 = L if u0 > L else (-L if u0 < -L else u0)
        s1 = L if u1 > L else (-L if u1 < -L else u1)
        d = s0 - q0
        y0 = s0 if abs(d) <= step else (q0 + step if d > 0 else q0 - step)
        d = s1 - q1
        y1 = s1 if abs(d) <= step else (q1 + step if d > 0 else q1 - step)
        self.saturated = s0 != u0 or s1 != u1
        self.rate_limited = y0 != s0 or y1 != s1
        self._u_prev = (y0, y1)
        self._t_prev = t
        return np.array((y0, y1))

    __call__ = update
