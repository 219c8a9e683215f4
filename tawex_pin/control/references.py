"""Voluntary-motion reference providers for the wrist controllers (paper Sec. 5, Eq. 46).

A :class:`~tawex_pin.control.interfaces.ReferenceProvider` gives ``(θ_r,a, θ̇_r,a)`` [rad,
rad/s] at ``t``; the BMFLC-based one that splits tremor from voluntary motion online is
:class:`~tawex_pin.estimation.bmflc.BMFLCReference`. The paper's reference trajectories
themselves are :mod:`tawex_pin.references`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from ..exceptions import ControlError
from ..signals import WristEstimate

__all__ = ["ConstantReference", "FunctionReference"]


def _pair(value: Any, what: str) -> np.ndarray:
    """``value`` as a finite 2-vector, or a :class:`ControlError` naming ``what``."""
    if type(value) is np.ndarray and value.dtype == np.float64 and value.shape == (2,):
        x0, x1 = value.tolist()  # the real-time path: no conversion
        if math.isfinite(x0) and math.isfinite(x1):
            return value
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ControlError(f"{what} must be 2 numbers, got {value!r}") from exc
    if a.shape != (2,):
        raise ControlError(f"{what} must have shape (2,), got {a.shape}")
    if not (math.isfinite(a[0]) and math.isfinite(a[1])):
        raise ControlError(f"{what} is not finite: {a.tolist()}")
    return a


def _pair_values(value: Any, what: str) -> tuple[float, float]:
    """:func:`_pair` as two floats."""
    if type(value) is np.ndarray and value.dtype == np.float64 and value.shape == (2,):
        x0, x1 = value.tolist()
        if math.isfinite(x0) and math.isfinite(x1):
            return x0, x1
    x0, x1 = _pair(value, what).tolist()
    return x0, x1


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

    def floats(self, t: float) -> tuple[float, float, float, float]:
        """``(θ_r, θ̇_r)`` as four floats (the controllers' real-time path)."""
        r0, r1 = self._r.tolist()
        return r0, r1, 0.0, 0.0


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

    def _r_dr(self, t: float) -> tuple[Any, Any]:
        """The first two items of ``fn(t)``, unchecked (both routes check their values)."""
        out = self._fn(t)
        try:
            return out[0], out[1]
        except (TypeError, IndexError, KeyError) as exc:
            raise ControlError(f"FunctionReference: fn(t) must return (r, dr, ...), got "
                               f"{out!r}") from exc

    def __call__(self, t: float, estimate: WristEstimate) -> tuple[np.ndarray, np.ndarray]:
        """The first two items of ``fn(t)``: ``(θ_r, θ̇_r)`` [rad, rad/s].

        Raises:
            ControlError: ``fn`` returned fewer than two items, or not finite 2-vectors.
        """
        r, dr = self._r_dr(t)
        return _pair(r, "reference r(t)"), _pair(dr, "reference rate dr(t)")

    def floats(self, t: float) -> tuple[float, float, float, float]:
        """:meth:`__call__` as four floats ``(θ_r, θ̇_r)`` (the controllers' real-time path).

        Raises:
            ControlError: as :meth:`__call__`.
        """
        r, dr = self._r_dr(t)
        r0, r1 = _pair_values(r, "reference r(t)")
        v0, v1 = _pair_values(dr, "reference rate dr(t)")
        return r0, r1, v0, v1
