"""Design checks of the wrist controllers (paper Eq. 48-49 and 54-56).

With the adaptive terms exact, the wrist error obeys ``M_ε ε̈ = -k_i ε_i - k_p ε - k_d ε̇``;
in the eigenbasis of ``M_ε^{-1}`` (eigenvalues ``κ_m > 0``) the state matrix of Eq. 48 splits
into the cubics of Eq. 49, ``s³ + k_d κ_m s² + k_p κ_m s + k_i κ_m``. Routh-Hurwitz: all
coefficients positive and ``(k_d κ_m)(k_p κ_m) > k_i κ_m``, i.e. ``k_d k_p κ_m > k_i`` for every
``κ_m`` over the workspace. With ``k_i = 0`` (PD) the integrator state is absent and the
condition is ``k_p, k_d > 0``.

The Lyapunov function of Eq. 54 is positive definite when ``k_d > c_V / min(κ_m)`` (Eq. 55),
since ``z^T M_ε z <= z^T z / min(κ_m)``.

``κ_m`` comes from ``M_ε`` (Eq. 27) at a set of wrist configurations: pass a list/array of 2x2
matrices, or a callable ``θ_a -> M_ε`` with the configurations to visit.
"""

from __future__ import annotations

import warnings
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..exceptions import ControlError

__all__ = [
    "StabilityReport",
    "check_gains",
    "kappa_m",
    "lyapunov_ok",
    "pid_state_matrix",
    "routh_hurwitz_margin",
    "routh_hurwitz_ok",
]

ON_VIOLATION = ("raise", "warn", "ignore")


def kappa_m(M_eps: Any, theta_a: Iterable[Any] | None = None) -> np.ndarray:
    """Eigenvalues ``κ_m`` of ``M_ε^{-1}`` over a set of configurations (Eq. 48-49).

    Args:
        M_eps: ``(..., 2, 2)`` array or a list of 2x2 matrices [kg m²], or a callable
            ``M_eps(theta_a) -> (2, 2)``.
        theta_a: Configurations [rad] at which to evaluate a callable ``M_eps``.

    Returns:
        Flat array of all eigenvalues [1/(kg m²)].

    Raises:
        ControlError: for a callable without configurations, a matrix that is not symmetric
            positive definite, or non-finite entries.
    """
    if callable(M_eps):
        if theta_a is None:
            raise ControlError("kappa_m: a callable M_eps needs the configurations theta_a")
        mats = np.stack([np.asarray(M_eps(np.asarray(q, dtype=float)), dtype=float)
                         for q in theta_a])
    else:
        mats = np.asarray(M_eps, dtype=float)
    if mats.ndim == 2:
        mats = mats[None]
    if mats.shape[-2:] != (2, 2) or mats.size == 0:
        raise ControlError(f"M_eps must be 2x2 matrices, got shape {mats.shape}")
    if not np.all(np.isfinite(mats)):
        raise ControlError("M_eps has non-finite entries")
    scale = np.max(np.abs(mats), axis=(-2, -1), keepdims=True)
    if np.any(np.abs(mats - np.swapaxes(mats, -1, -2)) > 1e-9 * scale):
        raise ControlError("M_eps is not symmetric")
    ev = np.linalg.eigvalsh(mats.reshape(-1, 2, 2))
    if np.any(ev <= 0):
        raise ControlError(f"M_eps is not positive definite (eigenvalue {float(ev.min()):.3g})")
    return (1.0 / ev).ravel()


def routh_hurwitz_margin(k_i: float, k_p: float, k_d: float, kappas: Any) -> float:
    """``min over κ_m of (k_d k_p κ_m - k_i)``; positive when Eq. 49 is Hurwitz (k_i > 0)."""
    kap = np.asarray(kappas, dtype=float)
    return float(np.min(k_d * k_p * kap - k_i))


def routh_hurwitz_ok(k_i: float, k_p: float, k_d: float, kappas: Any) -> bool:
    """Routh-Hurwitz for every cubic of Eq. 49 (PD when ``k_i = 0``: ``k_p, k_d > 0``)."""
    kap = np.asarray(kappas, dtype=float)
    if k_p <= 0 or k_d <= 0 or k_i < 0 or np.any(kap <= 0):
        return False
    if k_i == 0:
        return True
    return routh_hurwitz_margin(k_i, k_p, k_d, kap) > 0


def lyapunov_ok(k_d: float, c_V: float, kappas: Any) -> bool:
    """Eq. 55: ``k_d > c_V / min(κ_m)`` (and ``c_V > 0``)."""
    kap = np.asarray(kappas, dtype=float)
    return bool(c_V > 0 and np.all(kap > 0) and k_d > c_V / float(np.min(kap)))


def pid_state_matrix(k_i: float, k_p: float, k_d: float, M_eps: np.ndarray) -> np.ndarray:
    """The 6x6 state matrix ``A`` of Eq. 48 for the state ``[ε_i, ε_p, ε_d]``."""
    Minv = np.linalg.inv(np.asarray(M_eps, dtype=float))
    Z, I = np.zeros((2, 2)), np.eye(2)
    return np.block([[Z, I, Z], [Z, Z, I], [-k_i * Minv, -k_p * Minv, -k_d * Minv]])


@dataclass(frozen=True)
class StabilityReport:
    """Outcome of :func:`check_gains` (all numbers SI)."""

    k_i: float
    k_p: float
    k_d: float
    c_V: float | None
    kappa_min: float
    """Smallest eigenvalue of ``M_ε^{-1}`` over the configurations [1/(kg m²)]."""
    kappa_max: float
    """Largest eigenvalue of ``M_ε^{-1}`` [1/(kg m²)]."""
    routh_hurwitz: bool
    """Eq. 48-49 satisfied everywhere."""
    rh_margin: float
    """``min(k_d k_p κ_m - k_i)`` [N² m² s/(rad² kg m²)-ish, only its sign matters]."""
    lyapunov: bool | None
    """Eq. 55 satisfied (``None`` when no ``c_V`` is given, i.e. no adaptive term)."""
    lyapunov_kd_min: float | None
    """``c_V / min(κ_m)``: the smallest admissible ``k_d`` [N m s/rad]."""

    @property
    def ok(self) -> bool:
        """Every applicable condition holds."""
        return self.routh_hurwitz and self.lyapunov is not False

    def message(self) -> str:
        """A one-line description of the violations (empty when ok)."""
        parts = []
        if not self.routh_hurwitz:
            parts.append(f"Routh-Hurwitz (Eq. 48-49) fails: k_d k_p kappa_m - k_i has minimum "
                         f"{self.rh_margin:.4g} (k_i={self.k_i}, k_p={self.k_p}, "
                         f"k_d={self.k_d}, kappa_m in [{self.kappa_min:.4g}, "
                         f"{self.kappa_max:.4g}])")
        if self.lyapunov is False:
            parts.append(f"Lyapunov condition (Eq. 55) fails: k_d = {self.k_d} <= c_V / "
                         f"min(kappa_m) = {self.lyapunov_kd_min:.4g}")
        return "; ".join(parts)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary."""
        return {"k_i": self.k_i, "k_p": self.k_p, "k_d": self.k_d, "c_V": self.c_V,
                "kappa_min": self.kappa_min, "kappa_max": self.kappa_max,
                "routh_hurwitz": self.routh_hurwitz, "rh_margin": self.rh_margin,
                "lyapunov": self.lyapunov, "lyapunov_kd_min": self.lyapunov_kd_min,
                "ok": self.ok}


def check_gains(k_i: float, k_p: float, k_d: float, kappas: Any, c_V: float | None = None,
                on_violation: str = "raise") -> StabilityReport:
    """Check PID / PD(+MRAC) gains against Eq. 48-49 and, with ``c_V``, Eq. 55.

    Args:
        k_i, k_p, k_d: Gains [N m/(rad s)], [N m/rad], [N m s/rad].
        kappas: Eigenvalues of ``M_ε^{-1}`` over the workspace (see :func:`kappa_m`).
        c_V: The MRAC constant of Eq. 53-55 (``None``: no adaptive term, no Lyapunov check).
        on_violation: ``"raise"`` (:class:`~tawex_pin.exceptions.ControlError`), ``"warn"``
            (:class:`RuntimeWarning`) or ``"ignore"``.

    Returns:
        The :class:`StabilityReport`.

    Raises:
        ControlError: for violated conditions with ``on_violation="raise"``, or an unknown
            ``on_violation``.
    """
    if on_violation not in ON_VIOLATION:
        raise ControlError(f"on_violation must be one of {ON_VIOLATION}, got {on_violation!r}")
    kap = np.asarray(kappas, dtype=float).ravel()
    if kap.size == 0 or not np.all(np.isfinite(kap)):
        raise ControlError("kappa_m must be a non-empty finite set")
    lyap: bool | None = None
    kd_min: float | None = None
    if c_V is not None:
        lyap = lyapunov_ok(k_d, c_V, kap)
        kd_min = float(c_V / np.min(kap)) if np.min(kap) > 0 else float("inf")
    rep = StabilityReport(k_i=float(k_i), k_p=float(k_p), k_d=float(k_d),
                          c_V=None if c_V is None else float(c_V),
                          kappa_min=float(kap.min()), kappa_max=float(kap.max()),
                          routh_hurwitz=routh_hurwitz_ok(k_i, k_p, k_d, kap),
                          rh_margin=routh_hurwitz_margin(k_i, k_p, k_d, kap),
                          lyapunov=lyap, lyapunov_kd_min=kd_min)
    if not rep.ok:
        if on_violation == "raise":
            raise ControlError(f"unsafe controller gains: {rep.message()}")
        if on_violation == "warn":
            warnings.warn(f"unsafe controller gains: {rep.message()}", RuntimeWarning,
                          stacklevel=3)
    return rep

