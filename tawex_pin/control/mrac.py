"""Model-reference adaptive wrist control (paper Eq. 50-56).

The controller is Eq. 46 with adaptive terms::

    τ   = -k_i ε_i - k_p ε_p - k_d ε_d - Σ_j X_j p̂_j          (generalised torque)
    u_e = J_ε,u^{-T} τ
    ṗ̂_j = Γ_j^{-1} X_j^T (c_V ε_p + ε_d) - σ_j p̂_j            (update law)

Two regressors are provided:

* :class:`GravityRegressor` (Eq. 50, 3 parameters): the torque of a constant force (gravity on
  the hand and exoskeleton) applied at an unknown point fixed in the hand,
  ``X = (J_ω,Θ J_Θ,y)^T skew(e_up) R_Θ``, ``J_ω,Θ = R_Θ E(Θ)`` the A1-frame angular velocity
  per Euler-angle rate, ``J_Θ,y = ∂Θ/∂[θ_z, θ_x]`` and ``R_Θ`` the hand orientation in A1. With
  ``p = m g c`` (``c`` the point in A2) this is exactly the gravity torque of a rigid hand on a
  wrist rotating about a fixed centre.
* :class:`TremorRegressor` (Eq. 51, ``4η`` parameters): sines and cosines at ``η`` frequencies
  per axis; the authors use 4:0.25:8 Hz (17 frequencies, 68 parameters).

Sign of the update law. Eq. 46 subtracts ``X p̂`` and Eq. 53 writes ``ṗ̂ = -Γ^{-1} X^T s``;
together these make the parameter error grow. The Lyapunov argument (Eq. 54-56) cancels the
cross term ``2 p̃^T (Γ ṗ̂ - X^T s)`` only for ``ṗ̂ = +Γ^{-1} X^T s`` when the compensation enters
as ``-X p̂`` (equivalently, Eq. 53 as printed with ``+X p̂`` in the control, which is what the
authors' tremor code does). We keep Eq. 46's ``-X p̂`` and use the ``+`` update: ``p̂`` then
estimates the disturbance ``X p`` itself.

``Γ`` convention: the facts sheet's "adaptation gain" is ``Γ_u^{-1}`` (the authors' code names
it ``invGamma`` / ``adptGain`` and multiplies the step with it): identity for gravity, 0.2 I
for tremor.

Integration: two-step Adams-Bashforth at the control rate,
``p̂_{k+1} = p̂_k + Δt (3/2 f_k - 1/2 f_{k-1})`` (Euler on the first step), as the authors.
The new ``p̂`` is used in the same step's command.

Bounded parameters: after each step every parameter is projected onto the box
``|p̂_i| <= bound`` (discrete projection: when the true parameters lie inside the box, the
projection never increases ``p̃^T Γ p̃`` for diagonal ``Γ``, so Eq. 56 still holds); an optional
σ-leakage ``-σ p̂`` trades a small bias for robustness to unmodelled disturbances.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from ..exceptions import ControlError
from ..rotations import hat, zyx_matrix
from ..signals import WristEstimate
from .controller import WristController
from .interfaces import ReferenceProvider, StateEstimator
from .pid import PIDController, PIDGains
from .stability import check_gains

_F64 = np.dtype(np.float64)
_cos, _sin = math.cos, math.sin


def _clip_ufunc() -> Any:
    """The ufunc behind ``np.clip`` (the function adds ~1 µs of argument handling), if any."""
    import importlib

    for name in ("numpy._core.umath", "numpy.core.umath"):
        try:
            f = getattr(importlib.import_module(name), "clip", None)
        except ImportError:  # pragma: no cover - other numpy layouts
            continue
        if isinstance(f, np.ufunc):
            return f
    return None  # pragma: no cover


_clip = _clip_ufunc()

__all__ = [
    "AdaptiveTerm",
    "GravityRegressor",
    "MRACController",
    "Regressor",
    "TremorRegressor",
    "gravity_mrac",
    "tremor_frequencies",
    "tremor_mrac",
]


class Regressor(Protocol):
    """An adaptive model ``X(t, state) p`` with ``X`` of shape ``(2, n_params)``."""

    n_params: int

    def evaluate(self, t: float, est: WristEstimate) -> np.ndarray:
        """``X`` (2, n_params); may return an internal buffer valid until the next call."""


def tremor_frequencies(f_lo: float = 4.0, f_hi: float = 8.0, step: float = 0.25) -> np.ndarray:
    """The tremor basis frequencies ``f_lo:step:f_hi`` [Hz] (defaults: 17 from 4 to 8 Hz)."""
    if not (0 < f_lo <= f_hi and step > 0):
        raise ControlError(f"bad tremor band {f_lo}:{step}:{f_hi} Hz")
    n = math.floor((f_hi - f_lo) / step + 1e-9) + 1
    return f_lo + step * np.arange(n)


class TremorRegressor:
    """Eq. 51: ``X = [[b(t), 0], [0, b(t)]]``, ``b = [sin(ω_i t)..., cos(ω_i t)...]``.

    Parameter order (Eq. 51): axis 1 sines, axis 1 cosines, axis 2 sines, axis 2 cosines.
    """

    def __init__(self, frequencies_hz: Any = None) -> None:
        """Args: frequencies_hz: basis frequencies [Hz] (default 4:0.25:8)."""
        f = tremor_frequencies() if frequencies_hz is None else np.asarray(frequencies_hz,
                                                                           dtype=float)
        if f.ndim != 1 or f.size == 0 or np.any(f <= 0) or not np.all(np.isfinite(f)):
            raise ControlError(f"tremor frequencies must be positive, got {f!r}")
        self.frequencies_hz = f
        self.eta = f.size
        self.n_params = 4 * f.size
        self._omega = 2 * np.pi * f
        self._X = np.zeros((2, self.n_params))
        self._arg = np.empty(f.size)
        self._b = np.empty(2 * f.size)
        self._b_sin, self._b_cos = self._b[:f.size], self._b[f.size:]  # views of _b

    def evaluate(self, t: float, est: WristEstimate | None = None) -> np.ndarray:
        """``X(t)`` (2, 4η) (internal buffer)."""
        n = self.eta
        X = self._X
        X[0, :2 * n] = self.basis(t)
        X[1, 2 * n:] = X[0, :2 * n]
        return X

    def basis(self, t: float) -> np.ndarray:
        """``b(t) = [sin(ω_i t)..., cos(ω_i t)...]`` (2η,), the nonzero block of each row of
        ``X`` (internal buffer, valid until the next call)."""
        arg = self._arg
        np.multiply(self._omega, t, out=arg)
        np.sin(arg, out=self._b_sin)
        np.cos(arg, out=self._b_cos)
        return self._b


def _theta_of(est: WristEstimate) -> np.ndarray:
    if est.Theta is not None:
        return est.Theta
    # RUD-FE reading: θ_a = [θ_z, θ_x], θ_y = 0
    return np.array([est.theta_a[1], 0.0, est.theta_a[0]])


class GravityRegressor:
    """Eq. 50: ``X = (R_Θ E(Θ) J_Θ,y)^T skew(e_up) R_Θ`` (2x3), gravity along ``-e_up``.

    Uses ``estimate.Theta`` when present (else ``[θ_x, θ_y, θ_z] = [θ_a,2, 0, θ_a,1]``).
    ``J_Θ,y = ∂Θ/∂[θ_z, θ_x]``: its ``θ_y`` row is zero unless ``dtheta_y`` (e.g. from the
    identified rotation constraint, ``F_Θ(Θ) = 0``) supplies ``(∂θ_y/∂θ_z, ∂θ_y/∂θ_x)``.
    """

    n_params = 3

    def __init__(self, up: Any = (0.0, 0.0, 1.0),
                 dtheta_y: Callable[[np.ndarray], tuple[float, float]] | None = None) -> None:
        """Args:
        up: Unit "up" vector (opposite to gravity) in A1 (forearm held level: +z).
        dtheta_y: Optional ``Θ -> (∂θ_y/∂θ_z, ∂θ_y/∂θ_x)``.
        """
        u = np.asarray(up, dtype=float).reshape(3)
        nrm = float(np.linalg.norm(u))
        if not nrm > 0:
            raise ControlError("GravityRegressor: 'up' must be a non-zero vector")
        u0, u1, u2 = (u / nrm).tolist()
        self._up = (u0, u1, u2)
        self._skew_up = hat(np.array(self._up))
        self.dtheta_y = dtheta_y

    @property
    def skew_up(self) -> np.ndarray:
        """``skew(e_up)`` (3, 3) [-], a copy."""
        return self._skew_up.copy()

    def evaluate(self, t: float, est: WristEstimate) -> np.ndarray:
        """``X`` (2, 3) (``p`` carries N m): :meth:`rows` as an array."""
        return np.array(self.rows(t, est)).reshape(2, 3)

    def rows(self, t: float, est: WristEstimate) -> tuple[float, ...]:
        """``X`` as 6 floats, row-major (the real-time path of :class:`MRACController`)."""
        tx, ty, tz = _theta_of(est).tolist()
        cx, sx = _cos(tx), _sin(tx)
        cy, sy = _cos(ty), _sin(ty)
        cz, sz = _cos(tz), _sin(tz)
        R = zyx_matrix(cx, sx, cy, sy, cz, sz)  # R_z R_y R_x (Eq. 4), row-major 9 floats
        # A1-frame angular velocity per Euler rate: ω = θ̇_x R_z R_y e_x + θ̇_y R_z e_y + θ̇_z e_z
        # (e_x of R is its first column, R_z e_y = [-sz, cz, 0])
        dy_dz, dy_dx = (0.0, 0.0) if self.dtheta_y is None else self.dtheta_y(
            np.array([tx, ty, tz]))
        a0, a1, a2 = -dy_dz * sz, dy_dz * cz, 1.0  # rows of J_ω,Θ J_Θ,y (2, 3)
        b0, b1, b2 = R[0] - dy_dx * sz, R[3] + dy_dx * cz, R[6]
        # a^T skew(u) = (a × u)^T, then times R_Θ
        u0, u1, u2 = self._up
        m0, m1, m2 = a1 * u2 - a2 * u1, a2 * u0 - a0 * u2, a0 * u1 - a1 * u0
        n0, n1, n2 = b1 * u2 - b2 * u1, b2 * u0 - b0 * u2, b0 * u1 - b1 * u0
        r0, r1, r2, r3, r4, r5, r6, r7, r8 = R
        return (m0 * r0 + m1 * r3 + m2 * r6, m0 * r1 + m1 * r4 + m2 * r7,
                m0 * r2 + m1 * r5 + m2 * r8, n0 * r0 + n1 * r3 + n2 * r6,
                n0 * r1 + n1 * r4 + n2 * r7, n0 * r2 + n1 * r5 + n2 * r8)


@dataclass
class AdaptiveTerm:
    """One adaptive component of Eq. 46 with its update law (Eq. 53)."""

    regressor: Regressor
    """The model ``X``."""
    gain: Any = 1.0
    """``Γ^{-1}``: scalar, diagonal (n,) or matrix (n, n) [per unit of ``X^T s``]."""
    bound: float = 1.5
    """Box bound of each parameter (projection) [N m]; must be finite (the adaptive parameters
    of a controller that drives hardware are always bounded). Default: the actuator torque
    limit, 1.5 N m."""
    leakage: float = 0.0
    """σ of the σ-modification [1/s]."""
    name: str = "adaptive"
    """Label used in logs."""

    def __post_init__(self) -> None:
        n = self.regressor.n_params
        g = np.asarray(self.gain, dtype=float)
        if g.ndim == 0:
            g = np.full(n, float(g))
        if g.shape not in ((n,), (n, n)) or not np.all(np.isfinite(g)):
            raise ControlError(f"{self.name}: gain must be a scalar, ({n},) or ({n}, {n})")
        if g.ndim == 1 and np.any(g <= 0):
            raise ControlError(f"{self.name}: adaptation gains must be > 0")
        if g.ndim == 2:
            if np.max(np.abs(g - g.T)) > 1e-12 * max(1.0, float(np.max(np.abs(g)))) or \
                    np.linalg.eigvalsh(g)[0] <= 0:
                raise ControlError(f"{self.name}: adaptation gain must be symmetric positive "
                                   "definite")
        self.gain = g
        if not (self.bound > 0 and math.isfinite(self.bound)):
            raise ControlError(f"{self.name}: bound must be finite and > 0 (bounded adaptive "
                               f"parameters), got {self.bound}")
        self.bound = float(self.bound)
        if not (math.isfinite(self.leakage) and self.leakage >= 0):
            raise ControlError(f"{self.name}: leakage must be >= 0")


class MRACController(PIDController):
    """PID/PD + adaptive compensation (Eq. 46 with Eq. 50-53), through ``J_ε,u^{-T}``."""

    def __init__(self, gains: PIDGains, jacobian: Callable[[WristEstimate], np.ndarray],
                 reference: ReferenceProvider, terms: Sequence[AdaptiveTerm],
                 c_V: float = 0.5, rate_hz: float = 200.0,
                 estimator: StateEstimator | None = None, kappas: np.ndarray | None = None,
                 on_violation: str = "raise", integral_limit: float | None = None) -> None:
        """Args:
        gains: Feedback gains (``k_i = 0`` for the paper's PD + MRAC).
        jacobian: Input-Jacobian provider.
        reference: Reference provider.
        terms: The adaptive terms (gravity and/or tremor).
        c_V: Constant of the update law and Lyapunov function (Eq. 53-55) [1/s].
        rate_hz: Control rate [Hz].
        estimator: Optional state estimator.
        kappas: Eigenvalues of ``M_ε^{-1}`` over the workspace: checks Eq. 48-49 and Eq. 55.
        on_violation: ``"raise"``, ``"warn"`` or ``"ignore"``.
        integral_limit: Bound on ``|ε_i|`` [rad s].

        Raises:
            ControlError: for ``c_V <= 0``, no terms, or gains violating the checks.
        """
        if not (math.isfinite(c_V) and c_V > 0):
            raise ControlError(f"c_V must be > 0, got {c_V}")
        if not terms:
            raise ControlError("MRACController needs at least one adaptive term")
        super().__init__(gains, jacobian, reference, rate_hz, estimator, kappas=None,
                         integral_limit=integral_limit)
        self.c_V = float(c_V)
        self.terms = list(terms)
        if kappas is not None:
            self.stability = check_gains(gains.k_i, gains.k_p, gains.k_d, kappas, c_V=c_V,
                                         on_violation=on_violation)
        self._p: list[Any] = [np.zeros(tm.regressor.n_params) for tm in self.terms]
        self._f_prev: list[Any] = [None] * len(self.terms)  # arrays or tuples of floats
        self._tremor_ws: dict[int, tuple[Any, ...]] = {}  # _step_tremor's buffers per term

    def _reset_state(self) -> None:
        super()._reset_state()
        self._p = [np.zeros(tm.regressor.n_params) for tm in self.terms]
        self._f_prev = [None] * len(self.terms)

    @property
    def parameters(self) -> list[np.ndarray]:
        """Current estimates ``p̂_j`` (copies), in the order of ``terms``."""
        return [np.array(p, dtype=float) for p in self._p]

    def generalized_torque(self, t: float, est: WristEstimate, e_p: np.ndarray,
                           e_d: np.ndarray) -> np.ndarray:
        """``τ = -k_i ε_i - k_p ε_p - k_d ε_d - Σ X_j p̂_j`` with the updated ``p̂_j``."""
        p0, p1 = np.asarray(e_p, dtype=float).tolist()
        d0, d1 = np.asarray(e_d, dtype=float).tolist()
        return np.array(self._mrac_torque(t, est, p0, p1, d0, d1))

    def _torque(self, t: float, est: WristEstimate, p0: float, p1: float, d0: float,
                d1: float) -> tuple[float, float]:
        if type(self).generalized_torque is not MRACController.generalized_torque:
            return WristController._torque(self, t, est, p0, p1, d0, d1)  # a subclass's law
        return self._mrac_torque(t, est, p0, p1, d0, d1)

    def _mrac_torque(self, t: float, est: WristEstimate, p0: float, p1: float, d0: float,
                     d1: float) -> tuple[float, float]:
        """:meth:`generalized_torque` on floats: the PID part, then per term the update law
        (Eq. 53, two-step Adams-Bashforth, box projection) and ``- X_j p̂_j``.

        Three routes of the same law: floats for :class:`GravityRegressor` (3 parameters),
        the nonzero blocks of ``X`` for :class:`TremorRegressor`, and the (2, n) ``X`` for any
        other regressor or a matrix gain.
        """
        t0, t1 = self._pid_torque(p0, p1, d0, d1)
        c = self.c_V
        s0, s1 = c * p0 + d0, c * p1 + d1  # c_V ε_p + ε_d
        for j, tm in enumerate(self.terms):
            reg = tm.regressor
            diagonal = tm.gain.ndim == 1
            if type(reg) is GravityRegressor and diagonal and reg.n_params == 3:
                x0, x1 = self._step_floats(j, tm, reg.rows(t, est), s0, s1)
            elif type(reg) is TremorRegressor and diagonal:
                x0, x1 = self._step_tremor(j, tm, reg.basis(t), s0, s1)
            else:
                x0, x1 = self._step_array(j, tm, reg.evaluate(t, est), s0, s1)
            t0, t1 = t0 - x0, t1 - x1
        return t0, t1

    def _step_array(self, j: int, tm: AdaptiveTerm, X: np.ndarray, s0: float, s1: float
                    ) -> tuple[float, float]:
        """The update law of term ``j`` with ``X`` (2, n); returns ``X p̂`` (2 floats)."""
        g = np.array((s0, s1)) @ X  # X^T s, (n,)
        f = tm.gain @ g if tm.gain.ndim == 2 else tm.gain * g
        p = np.asarray(self._p[j], dtype=float)
        if tm.leakage:
            f = f - tm.leakage * p
        f_prev = self._f_prev[j]
        dt = self.dt
        p = p + dt * f if f_prev is None else p + dt * (1.5 * f - 0.5 * np.asarray(f_prev))
        # the box projection (np.clip's result, without its wrapper's overhead)
        np.minimum(p, tm.bound, out=p)
        np.maximum(p, -tm.bound, out=p)
        self._p[j] = p
        self._f_prev[j] = f
        x0, x1 = (X @ p).tolist()
        return x0, x1

    def _step_tremor(self, j: int, tm: AdaptiveTerm, b: np.ndarray, s0: float, s1: float
                     ) -> tuple[float, float]:
        """:meth:`_step_array` for ``X = [[b, 0], [0, b]]`` (Eq. 51): ``X^T s = [s0 b, s1 b]``
        and ``X p̂ = [b · p̂_1, b · p̂_2]`` (the halves of ``p̂``), without the zero blocks.

        The same elementwise operations as :meth:`_step_array`, into preallocated buffers
        (``p̂`` in place, ``f`` alternating between two): numpy's per-call cost dominates at
        68 parameters.
        """
        m = b.size
        n = 2 * m
        dt, B = self.dt, tm.bound
        ws = self._tremor_ws.get(j)
        if ws is None or ws[0] != (n, dt, B):
            G = np.empty((2, m))
            ws = self._tremor_ws[j] = ((n, dt, B), np.empty((2, 1)), G, G.reshape(n),
                                       np.empty(n), np.empty(n), np.empty(n), np.empty(n),
                                       np.full(n, 1.5), np.full(n, 0.5), np.full(n, dt),
                                       np.full(n, B), np.full(n, -B), [None, None])
        _, sc, G, g, fa, fb, tmp, tmp2, c15, c05, cdt, cB, cnB, view = ws
        sc[0, 0] = s0
        sc[1, 0] = s1
        np.multiply(b, sc, out=G)  # [s0 b; s1 b] = X^T s (g is its flat view)
        f_prev = self._f_prev[j]
        f = fb if f_prev is fa else fa
        np.multiply(tm.gain, g, out=f)
        p = self._p[j]
        if view[0] is not p:  # a new p̂ (start, reset, another route): check it, view it
            if type(p) is not np.ndarray or p.dtype is not _F64 or p.shape != (n,):
                p = np.array(p, dtype=float)
            view[0], view[1] = p, p.reshape(2, m)
        if tm.leakage:
            np.multiply(p, tm.leakage, out=tmp2)
            np.subtract(f, tmp2, out=f)
        if f_prev is None:
            np.multiply(f, cdt, out=tmp)
        else:
            np.multiply(f, c15, out=tmp)
            np.multiply(f_prev, c05, out=tmp2)
            np.subtract(tmp, tmp2, out=tmp)
            np.multiply(tmp, cdt, out=tmp)
        np.add(p, tmp, out=p)  # p̂ + Δt (3/2 f - 1/2 f_prev)
        if _clip is not None:  # the box projection: max(min(p̂, B), -B) for -B < B
            _clip(p, cnB, cB, out=p)
        else:  # pragma: no cover - numpy without the clip ufunc
            np.minimum(p, cB, out=p)
            np.maximum(p, cnB, out=p)
        self._p[j] = p
        self._f_prev[j] = f
        x0, x1 = np.dot(view[1], b).tolist()
        return x0, x1

    def _step_floats(self, j: int, tm: AdaptiveTerm, X: tuple[float, ...], s0: float,
                     s1: float) -> tuple[float, float]:
        """:meth:`_step_array` on floats for the (2, 3) ``X`` of :class:`GravityRegressor`
        (row-major floats)."""
        xa0, xa1, xa2, xb0, xb1, xb2 = X
        g0, g1, g2 = tm.gain.tolist()
        p = self._p[j]
        q0, q1, q2 = p.tolist() if type(p) is np.ndarray else p
        # f = Γ^{-1} X^T s (- σ p̂)
        f0, f1, f2 = g0 * (s0 * xa0 + s1 * xb0), g1 * (s0 * xa1 + s1 * xb1), \
            g2 * (s0 * xa2 + s1 * xb2)
        leak = tm.leakage
        if leak:
            f0, f1, f2 = f0 - leak * q0, f1 - leak * q1, f2 - leak * q2
        fp = self._f_prev[j]
        dt = self.dt
        if fp is None:
            q0, q1, q2 = q0 + dt * f0, q1 + dt * f1, q2 + dt * f2
        else:
            e0, e1, e2 = fp.tolist() if type(fp) is np.ndarray else fp
            q0 = q0 + dt * (1.5 * f0 - 0.5 * e0)
            q1 = q1 + dt * (1.5 * f1 - 0.5 * e1)
            q2 = q2 + dt * (1.5 * f2 - 0.5 * e2)
        B = tm.bound  # the box projection, max(min(q, B), -B) (nan stays nan)
        q0 = B if q0 > B else (-B if q0 < -B else q0)
        q1 = B if q1 > B else (-B if q1 < -B else q1)
        q2 = B if q2 > B else (-B if q2 < -B else q2)
        self._p[j] = (q0, q1, q2)
        self._f_prev[j] = (f0, f1, f2)
        return xa0 * q0 + xa1 * q1 + xa2 * q2, xb0 * q0 + xb1 * q1 + xb2 * q2


def gravity_mrac(jacobian: Callable[[WristEstimate], np.ndarray],
                 reference: ReferenceProvider, gains: PIDGains | None = None,
                 gain: float = 1.0, c_V: float = 0.5, bound: float = 3.0,
                 up: Any = (0.0, 0.0, 1.0), **kw: Any) -> MRACController:
    """PD + gravity-compensation MRAC of Fig. 12 (authors: Γ^{-1} = I, c_V = 0.5).

    Args:
        jacobian: Input-Jacobian provider (the paper uses ``Ĵ_eps_u``).
        reference: Reference provider.
        gains: Feedback gains (default the paper's PD: k_p = 1, k_d = 0.75, k_i = 0).
        gain: ``Γ^{-1}`` (scalar).
        c_V: Update-law constant [1/s].
        bound: Parameter box bound [N m].
        up: Up direction in A1.
        **kw: Passed to :class:`MRACController` (rate_hz, estimator, kappas, on_violation...).
    """
    gains = PIDGains().pd() if gains is None else gains
    term = AdaptiveTerm(GravityRegressor(up), gain=gain, bound=bound, name="gravity")
    return MRACController(gains, jacobian, reference, [term], c_V=c_V, **kw)


def tremor_mrac(jacobian: Callable[[WristEstimate], np.ndarray],
                reference: ReferenceProvider, gains: PIDGains | None = None,
                frequencies_hz: Any = None, gain: float = 0.2, c_V: float = 0.5,
                bound: float = 1.5, leakage: float = 0.0, **kw: Any) -> MRACController:
    """Active tremor suppression of Fig. 13: PD scaled by 0.1 + Eq. 51 MRAC.

    Args:
        jacobian: Input-Jacobian provider.
        reference: Reference provider (truth, or a BMFLC split).
        gains: Feedback gains (default the paper's PD scaled by 0.1).
        frequencies_hz: Basis frequencies (default 4:0.25:8 Hz, 17 of them).
        gain: ``Γ^{-1}`` (scalar; authors 0.2).
        c_V: Update-law constant [1/s].
        bound: Parameter box bound [N m].
        leakage: σ-modification [1/s].
        **kw: Passed to :class:`MRACController`.
    """
    gains = PIDGains().pd().scaled(0.1) if gains is None else gains
    term = AdaptiveTerm(TremorRegressor(frequencies_hz), gain=gain, bound=bound,
                        leakage=leakage, name="tremor")
    return MRACController(gains, jacobian, reference, [term], c_V=c_V, **kw)
