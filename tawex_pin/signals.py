"""The control loop's signal types, in one family with one spelling (paper Fig. 6, Sec. 5).

* :class:`Measurement`: what the simulator (the "device") exposes at one instant: the true
  state, with wrist rates spelled ``theta_a_dot``.
* :class:`SensorReading`: one sample of the device's sensors (IMUs, encoders).
* :class:`WristEstimate`: what a state estimator makes of readings; the controllers' input.
* :class:`Controller`: the one controller protocol (``reset``, ``update(t, measurement)``,
  ``rate_hz``) that the simulator, the safety layer and every controller share.

Units: s, rad, rad/s, m.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

import numpy as np

from .exceptions import ControlError

__all__ = [
    "Controller",
    "Measurement",
    "SensorReading",
    "WristEstimate",
    "as_estimate",
]


@dataclass(frozen=True)
class Measurement:
    """What a controller (or the muscle input) sees at one instant (SI units)."""

    t: float
    """Time [s]."""
    theta_a: np.ndarray
    """Wrist coordinates [RUD, FE] [rad]."""
    theta_a_dot: np.ndarray
    """Their rates [rad/s]."""
    theta_e: np.ndarray
    """Exoskeleton joint angles 1..6 [rad]."""
    theta_e_dot: np.ndarray
    """Their rates [rad/s]."""
    q: np.ndarray = field(repr=False)
    """Full configuration (24, quaternions x, y, z, w)."""
    v: np.ndarray = field(repr=False)
    """Full velocity (22, free-flyers LOCAL)."""


@dataclass(frozen=True)
class SensorReading:
    """One sample of the sensors; any part may be missing (``None``)."""

    t: float
    """Time stamp [s]."""
    Theta: np.ndarray | None = None
    """IMU relative Euler angles ``[θ_x, θ_y, θ_z]`` of A2 in A1 [rad]."""
    d_w: np.ndarray | None = None
    """IMU relative position of A2 in A1 [m]."""
    theta_e: np.ndarray | None = None
    """Encoder angles of exo joints 1..6 [rad]."""


@dataclass(frozen=True)
class WristEstimate:
    """State estimate the controllers work on (SI units).

    Attributes:
        t: Time stamp of the underlying measurement [s].
        theta_a: Wrist coordinates ``[RUD, FE]`` [rad] (the paper's ``θ_a``; from the IMUs the
            authors use ``[θ_z, θ_x]`` of the relative rotation, equal to ``θ_a`` for the
            RUD-FE wrist).
        theta_a_dot: Their rates [rad/s].
        Theta: Euler angles ``[θ_x, θ_y, θ_z]`` (intrinsic z-y-x) of A2 in A1 [rad], if known.
        d_w: Position of A2 in A1 [m], if known.
        theta_e: Exoskeleton joint angles 1..6 [rad], if known (encoders).
    """

    t: float
    theta_a: np.ndarray
    theta_a_dot: np.ndarray
    Theta: np.ndarray | None = None
    d_w: np.ndarray | None = None
    theta_e: np.ndarray | None = None

    def is_finite(self) -> bool:
        """True when every present field is finite."""
        if not math.isfinite(self.t):
            return False
        for a in (self.theta_a, self.theta_a_dot, self.Theta, self.d_w, self.theta_e):
            if a is not None and not np.all(np.isfinite(a)):
                return False
        return True


_FIELDS = ("theta_a", "theta_a_dot", "Theta", "d_w", "theta_e")


def as_estimate(measurement: Any, t: float | None = None) -> WristEstimate:
    """Read a :class:`WristEstimate` from an estimate, a mapping or an attribute object.

    Accepted keys/attributes: ``theta_a`` and ``theta_a_dot`` (required; a
    :class:`Measurement` has both), ``Theta``, ``d_w``, ``theta_e``
    (optional) and ``t`` (the time stamp; ``t`` argument when absent).

    Raises:
        ControlError: when ``theta_a`` or ``theta_a_dot`` is missing or not a 2-vector.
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
        vals[name] = None if v is None else np.asarray(v, dtype=float)
    for name in ("theta_a", "theta_a_dot"):
        if vals[name] is None or vals[name].shape != (2,):
            raise ControlError(f"measurement.{name} must be a 2-vector [rad, rad/s], got "
                               f"{vals[name]!r}")
    stamp = get("t")
    if stamp is None:
        stamp = float("nan") if t is None else t
    return WristEstimate(t=float(stamp), **vals)


@runtime_checkable
class Controller(Protocol):
    """Anything that maps ``(t, measurement)`` to the two actuator torques at a fixed rate."""

    rate_hz: float

    def reset(self) -> None:
        """Forget all internal state (integrators, adaptive parameters, faults)."""

    def update(self, t: float, measurement: Any) -> np.ndarray:
        """Actuator torques ``u_e`` (2,) [N m] for time ``t`` [s]."""
