"""The interfaces of the control framework (paper Fig. 6, Sec. 5).

A controller is a fixed-rate, stateful component (:class:`~tawex_pin.signals.Controller`)::

    ctrl.reset()
    u_e = ctrl.update(t, measurement)   # every 1 / ctrl.rate_hz seconds (200 Hz default)

It is fed by three small collaborators, each a :class:`typing.Protocol`:

* a :class:`StateEstimator` turning the raw measurement into a
  :class:`~tawex_pin.signals.WristEstimate` (``θ_a``, ``θ̇_a`` and, where available, ``Θ``,
  ``d_w``, ``θ_e``); without one, the measurement itself must already look like an estimate
  (see :func:`~tawex_pin.signals.as_estimate`);
* a :class:`ReferenceProvider` giving the voluntary-motion reference ``θ_r,a``, ``θ̇_r,a``
  (truth in the paper's simulations; a BMFLC split online in
  :class:`~tawex_pin.estimation.bmflc.BMFLCReference`);
* a :class:`JacobianProvider` giving the 2x2 input Jacobian ``J_eps_u`` at the estimate
  (:mod:`tawex_pin.control.jacobians`).

Units: rad, rad/s, N m, s.
"""

from __future__ import annotations

from typing import Any, Protocol, runtime_checkable

import numpy as np

from ..signals import Controller, WristEstimate

__all__ = ["Controller", "JacobianProvider", "ReferenceProvider", "StateEstimator"]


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
