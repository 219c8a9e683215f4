"""Fixed-step simulation of the closed assembly over Pinocchio's constrained dynamics.

Integrators (:class:`SimulationConfig` ``integrator``):

* ``"rk4"`` (default, 2 kHz as in the authors' code): classical Runge-Kutta 4 on the Lie group
  of configurations in the Munthe-Kaas form: stages live in the tangent space at ``q_n``
  (``q = q_n ⊕ ξ`` with Pinocchio's ``integrate``) and the free-flyer blocks of the stage
  velocities are mapped by ``dexp⁻¹ = Jlog6(exp6(ξ))``, so the method stays fourth order for
  rotating floating bases too.
* ``"semi_implicit"``: symplectic Euler ``v⁺ = v + h a(q, v)``, ``q⁺ = q ⊕ h v⁺`` (one
  dynamics evaluation per step).

Inputs. The muscle input ``u_a(t, state)`` and the disturbance ``w(t)`` are sampled once per
integration step at its start and held over the step (as MuJoCo holds ``qfrc_applied``); the
exoskeleton torque ``u_e = controller(t, measurement)`` is sampled at the controller rate
(default 200 Hz) and held in between (zero-order hold). Viscous damping acts on the reduced
coordinates inside every stage. The log records states, inputs, closure residuals, constraint
forces and energy at every ``log_every``-th step, from ``t = 0`` to the final time; it never
contains NaN: a failing run raises :class:`~tawex_pin.exceptions.SimulationError` carrying the
log up to the last good step.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin

from ..checks import (
    MAX_DURATION_S,
    MAX_RATE_HZ,
    bounded,
    check_memory,
    finite_vector,
    warn_outside_range,
)
from ..dynamics.coordinates import A_ORDER, coupling_null_space
from ..dynamics.engine import ConstrainedDynamics
from ..dynamics.reduction import constraint_terms, initial_state
from ..exceptions import DynamicsError, SimulationError
from ..human import MuscleTracking
from ..kinematics.exo import SINGULAR_RATIO
from ..model import R_EXO, TawexModel
from ..progress import Progress
from ..references import augmentation_reference
from ..signals import Controller, Measurement
from .log import SimulationLog

__all__ = [
    "Measurement",
    "MuscleTracking",
    "SimulationConfig",
    "SimulationLog",
    "Simulator",
    "augmentation_reference",
    "initial_state",
    "simulate",
]


ControlLaw = Callable[[float, Measurement], Any]
"""``controller(t, measurement) -> u_e`` (2) [N m]."""
MuscleInput = Callable[[float, Measurement], Any]
"""``u_a(t, state) -> u_a`` (2 on ``θ_a``, or 8 in ``q_a`` order)."""
Disturbance = Callable[[float], Any]
"""``w(t) -> w`` (2 or 8, like ``u_a``)."""


def _positive(name: str, x: Any) -> float:
    if isinstance(x, bool) or not isinstance(x, (int, float, np.integer, np.floating)):
        raise SimulationError(f"{name} must be a positive number, got {x!r}")
    x = float(x)
    if not math.isfinite(x) or x <= 0:
        raise SimulationError(f"{name} must be a positive number, got {x}")
    return x


@dataclass(frozen=True)
class SimulationConfig:
    """Settings of one run."""

    duration: float = 10.0
    """Simulated time [s]."""
    rate: float = 2000.0
    """Integration rate [Hz] (authors: 2 kHz)."""
    controller_rate: float = 200.0
    """Controller rate [Hz] (authors: 200 Hz); must divide ``rate``."""
    integrator: str = "rk4"
    """``"rk4"`` or ``"semi_implicit"``."""
    hold_forearm: bool = True
    """Hold A1 by the third constraint (authors' simulations)."""
    hold_pose: pin.SE3 | None = None
    """World pose of the forearm hold (default identity)."""
    baumgarte: float | None = None
    """Stabilisation factor α [1/s] (default ``params.dynamics.baumgarte``)."""
    damping: bool = True
    """Apply the viscous damping of the parameters."""
    method: str = "auto"
    """Constrained solver, see :class:`~tawex_pin.dynamics.ConstrainedDynamics`."""
    log_every: int = 1
    """Log every n-th step."""
    initial_tolerance: float = 1e-8
    """Largest closure error of the initial state [m, rad] and velocity error [m/s, rad/s]."""
    max_residual: float = 1e-4
    """Closure error above which the run counts as diverged [m, rad]."""
    max_speed: float = 1e3
    """Largest velocity component before the run counts as diverged [m/s, rad/s]."""
    singular_rcond: float = SINGULAR_RATIO
    """``σ_min/σ_max`` of the exo Jacobian below which the run stops (checked at the
    controller rate); default the package's one threshold
    :data:`~tawex_pin.kinematics.exo.SINGULAR_RATIO`."""
    progress: bool | None = None
    """Show a tqdm progress bar (None: only for runs over 20000 steps on a terminal)."""

    def __post_init__(self) -> None:
        for name in ("duration", "rate", "controller_rate", "initial_tolerance", "max_residual",
                     "max_speed"):
            x = _positive(name, getattr(self, name))
            object.__setattr__(self, name, x)
        bounded("duration", self.duration, 0.0, MAX_DURATION_S, "s", SimulationError)
        for name in ("rate", "controller_rate"):
            bounded(name, getattr(self, name), 0.0, MAX_RATE_HZ, "Hz", SimulationError)
        rc = self.singular_rcond
        if not (isinstance(rc, (int, float, np.integer, np.floating))
                and not isinstance(rc, bool)
                and math.isfinite(rc) and 0.0 <= rc < 1.0):
            raise SimulationError(f"singular_rcond must be a number in [0, 1), got {rc!r}")
        if self.integrator not in ("rk4", "semi_implicit"):
            raise SimulationError(f"integrator must be 'rk4' or 'semi_implicit', not "
                                  f"{self.integrator!r}")
        ratio = self.rate / self.controller_rate
        if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
            raise SimulationError(f"controller rate {self.controller_rate} Hz must divide the "
                                  f"integration rate {self.rate} Hz")
        le = self.log_every
        if isinstance(le, bool) or not isinstance(le, (int, np.integer)) or le < 1:
            raise SimulationError(f"log_every must be an integer >= 1, got {le!r}")
        if self.n_steps < 1:
            raise SimulationError(f"duration {self.duration} s is shorter than one step of "
                                  f"{1.0 / self.rate:g} s at {self.rate} Hz")

    @property
    def n_steps(self) -> int:
        """Number of integration steps."""
        return round(self.duration * self.rate)


def _check_input(name: str, x: Any, sizes: tuple[int, ...], t: float) -> np.ndarray:
    return finite_vector(f"{name} at t = {t:.6g} s", x, sizes, SimulationError)


class Simulator:
    """Integrates the closed assembly; built once per model and configuration.

    Args:
        tm: Model object.
        config: Settings (default :class:`SimulationConfig`).
    """

    def __init__(self, tm: TawexModel, config: SimulationConfig | None = None) -> None:
        self.tm = tm
        self.config = config or SimulationConfig()
        cfg = self.config
        self.dynamics = ConstrainedDynamics(tm, cfg.hold_forearm, cfg.baumgarte, cfg.method,
                                            cfg.hold_pose)
        self._S_pinv = tm.S_pinv
        self._damp = tm.damping_reduced.copy() if cfg.damping else np.zeros(20)
        self._P_pinv = self.dynamics.P_pinv
        self._ff = [tm.v_forearm, tm.v_exo_base]
        self._edata = tm.model.createData()

    # -- helpers --------------------------------------------------------------------------
    def measurement(self, t: float, q: np.ndarray, v: np.ndarray) -> Measurement:
        """The :class:`Measurement` of a state."""
        tm = self.tm
        return Measurement(t=t, theta_a=self._S_pinv @ q[tm.q_wrist],
                           theta_a_dot=self._S_pinv @ v[tm.v_wrist],
                           theta_e=q[tm.q_exo].copy(), theta_e_dot=v[tm.v_exo].copy(),
                           q=q.copy(), v=v.copy())

    def _accel(self, q: np.ndarray, v: np.ndarray, tau_in: np.ndarray) -> np.ndarray:
        tau_r = tau_in - self._damp * (self._P_pinv @ v)
        return self.dynamics(q, v, tau_r)

    def _dexpinv(self, xi: np.ndarray, vel: np.ndarray) -> np.ndarray:
        out = vel.copy()
        for s in self._ff:
            out[s] = pin.Jlog6(pin.exp6(xi[s])) @ vel[s]
        return out

    def _rk4(self, q: np.ndarray, v: np.ndarray, tau: np.ndarray, h: float,
             a1: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        model = self.tm.model
        k1 = v
        xi = 0.5 * h * k1
        v2 = v + 0.5 * h * a1
        a2 = self._accel(pin.integrate(model, q, xi), v2, tau)
        k2 = self._dexpinv(xi, v2)
        xi = 0.5 * h * k2
        v3 = v + 0.5 * h * a2
        a3 = self._accel(pin.integrate(model, q, xi), v3, tau)
        k3 = self._dexpinv(xi, v3)
        xi = h * k3
        v4 = v + h * a3
        a4 = self._accel(pin.integrate(model, q, xi), v4, tau)
        k4 = self._dexpinv(xi, v4)
        q_new = pin.integrate(model, q, (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4))
        v_new = v + (h / 6.0) * (a1 + 2.0 * a2 + 2.0 * a3 + a4)
        return q_new, v_new

    def check_initial_state(self, q: np.ndarray, v: np.ndarray) -> None:
        """Raise :class:`SimulationError` unless ``(q, v)`` closes and is consistent."""
        tm, cfg = self.tm, self.config
        if q.shape != (tm.model.nq,) or v.shape != (tm.model.nv,):
            raise SimulationError(f"initial state must have q ({tm.model.nq}) and v "
                                  f"({tm.model.nv}), got {q.shape}, {v.shape}")
        if not (np.all(np.isfinite(q)) and np.all(np.isfinite(v))):
            raise SimulationError("initial state is not finite")
        ct = constraint_terms(tm, q, v, cfg.hold_forearm, 0.0, cfg.hold_pose)
        tol = cfg.initial_tolerance
        if ct.residual_position > tol or ct.residual_rotation > tol:
            raise SimulationError(
                f"initial state does not close: closure error {ct.residual_position:.3g} m, "
                f"{ct.residual_rotation:.3g} rad (tolerance {tol:g}); start from "
                "tawex_pin.simulate.initial_state()")
        N = coupling_null_space(tm.S)
        cq = float(np.max(np.abs(N.T @ q[tm.q_wrist])))
        cv = float(np.max(np.abs(N.T @ v[tm.v_wrist])))
        jv = float(np.max(np.abs(ct.J @ v)))
        if cq > tol:
            raise SimulationError(f"initial wrist joints break the coupling q_w = S θ_a "
                                  f"(error {cq:.3g} rad)")
        if max(cv, jv) > tol:
            raise SimulationError(f"initial velocity violates the constraints (error "
                                  f"{max(cv, jv):.3g}); project it with "
                                  "tawex_pin.dynamics.project_velocity()")
        rc = self.dynamics.exo_jacobian_rcond(q)
        if rc < cfg.singular_rcond:
            raise SimulationError(f"initial configuration is singular (exo Jacobian "
                                  f"sigma_min/sigma_max = {rc:.3g})")

    # -- the run --------------------------------------------------------------------------
    def run(self, q0: np.ndarray, v0: np.ndarray, u_a: MuscleInput | None = None,
            controller: ControlLaw | Controller | None = None, w: Disturbance | None = None
            ) -> SimulationLog:
        """Integrate from ``(q0, v0)``.

        Args:
            q0, v0: Initial state (must close; see :func:`initial_state`).
            u_a: Muscle input ``u_a(t, measurement)`` (2 or 8 entries), sampled per step.
            controller: A :class:`~tawex_pin.signals.Controller` (its ``update`` is called) or a
                function ``controller(t, measurement) -> u_e`` (2), at the controller rate.
            w: Disturbance ``w(t)`` (2 or 8), sampled per step.

        Raises:
            SimulationError: for a non-closing initial state, a non-finite or badly shaped
                input, a singular configuration or divergence; ``err.log`` holds the log up to
                the last good step (None if the run did not start).
        """
        tm, cfg = self.tm, self.config
        q = np.array(q0, dtype=float)
        v = np.array(v0, dtype=float)
        self.check_initial_state(q, v)
        law: ControlLaw | None = (controller.update if isinstance(controller, Controller)
                                  else controller)
        h = 1.0 / cfg.rate
        n = cfg.n_steps
        every = int(cfg.log_every)
        ctrl_every = round(cfg.rate / cfg.controller_rate)
        n_rows = n // every + 1
        nc = self.dynamics.n_closure_rows
        check_memory("simulation log", 8.0 * n_rows * (
            tm.model.nq + tm.model.nv + 34 + nc + 5),
            f"{n_rows} rows: shorten the duration, lower the rate or raise log_every",
            SimulationError)
        L = {k: np.zeros((n_rows, d)) for k, d in (
            ("q", tm.model.nq), ("v", tm.model.nv), ("theta_a", 2), ("theta_a_dot", 2),
            ("theta_e", 6), ("theta_e_dot", 6), ("u_a", 8), ("u_e", 2), ("w", 8),
            ("lambda_c", nc))}
        Lt = np.zeros(n_rows)
        Lres = np.zeros(n_rows)
        Lrot = np.zeros(n_rows)
        LT = np.zeros(n_rows)
        LV = np.zeros(n_rows)
        inputs = [name for name, f in (("u_a", u_a), ("controller", controller), ("w", w))
                  if f is not None]
        info = {"inputs": inputs, "conservative": not inputs and not np.any(self._damp)}
        prepare = getattr(u_a, "prepare", None)
        if callable(prepare):  # inputs with tabulated terms (MuscleTracking)
            prepare(n * h)
        show = cfg.progress if cfg.progress is not None else n > 20000
        bar = Progress(n, "simulate", "step") if show else None
        S_pinv, qw, vw, qe, ve = self._S_pinv, tm.q_wrist, tm.v_wrist, tm.q_exo, tm.v_exo
        model, edata = tm.model, self._edata
        u_e = np.zeros(2)
        ua8 = np.zeros(8)
        w8 = np.zeros(8)
        row = 0
        t0 = time.perf_counter()

        def fail(msg: str, k: int) -> SimulationError:
            err = SimulationError(msg)
            err.log = self._make_log(Lt, L, Lres, Lrot, LT, LV, row, k, t0, info)  # type: ignore[attr-defined]
            return err

        k = 0
        try:
            while True:
                t = k * h
                if k < n:  # sample the inputs (the final row keeps the last held values)
                    meas = None
                    if k % ctrl_every == 0:
                        rc = self.dynamics.exo_jacobian_rcond(q)
                        if rc < cfg.singular_rcond:
                            raise fail(f"singular configuration at t = {t:.6g} s (exo "
                                       f"Jacobian sigma_min/sigma_max = {rc:.3g})", k)
                        if law is not None:
                            meas = self.measurement(t, q, v)
                            u_e = _check_input("controller output u_e", law(t, meas),
                                               (2,), t)
                    if u_a is not None:
                        meas = meas or self.measurement(t, q, v)
                        x = _check_input("muscle input u_a", u_a(t, meas), (2, 8), t)
                        ua8[:] = 0.0
                        ua8[:x.size] = x
                    if w is not None:
                        x = _check_input("disturbance w", w(t), (2, 8), t)
                        w8[:] = 0.0
                        w8[:x.size] = x
                tau = np.zeros(20)
                tau[A_ORDER] = ua8 + w8
                tau[R_EXO.start:R_EXO.start + 2] += u_e
                a1 = self._accel(q, v, tau)
                res, rot = self.dynamics.closure_residual()
                finite = bool(np.isfinite(a1).all())
                if not (finite and res <= cfg.max_residual and rot <= cfg.max_residual):
                    raise fail(f"simulation diverged at t = {t:.6g} s (closure error "
                               f"{res:.3g} m, {rot:.3g} rad; accelerations "
                               f"{'finite' if finite else 'not finite'}): "
                               "singular configuration or too large a step", k)
                if k % every == 0:
                    Lt[row] = t
                    L["q"][row] = q
                    L["v"][row] = v
                    L["theta_a"][row] = S_pinv @ q[qw]
                    L["theta_a_dot"][row] = S_pinv @ v[vw]
                    L["theta_e"][row] = q[qe]
                    L["theta_e_dot"][row] = v[ve]
                    L["u_a"][row] = ua8
                    L["u_e"][row] = u_e
                    L["w"][row] = w8
                    L["lambda_c"][row] = self.dynamics.lambda_c
                    Lres[row] = res
                    Lrot[row] = rot
                    LT[row] = pin.computeKineticEnergy(model, edata, q, v)
                    LV[row] = pin.computePotentialEnergy(model, edata, q)
                    row += 1
                if k >= n:
                    break
                if cfg.integrator == "rk4":
                    q_new, v_new = self._rk4(q, v, tau, h, a1)
                else:
                    v_new = v + h * a1
                    q_new = pin.integrate(model, q, h * v_new)
                if not (np.isfinite(q_new).all() and np.abs(v_new).max() <= cfg.max_speed):
                    raise fail(f"simulation diverged at t = {t + h:.6g} s (state not finite "
                               f"or a speed above {cfg.max_speed:g})", k)
                q, v = q_new, v_new
                k += 1
                if bar is not None and k % 500 == 0:
                    bar.update(500)
        except DynamicsError as exc:
            raise fail(f"dynamics failed at t = {k * h:.6g} s: {exc}", k) from exc
        except SimulationError as exc:
            if not hasattr(exc, "log"):  # e.g. a bad input: attach the log so far
                exc.log = self._make_log(  # type: ignore[attr-defined]
                    Lt, L, Lres, Lrot, LT, LV, row, k, t0, info)
            raise
        finally:
            if bar is not None:
                bar.close()
        log = self._make_log(Lt, L, Lres, Lrot, LT, LV, row, n, t0, info)
        w_ = tm.params.wrist
        lo, hi = log.theta_a.min(axis=0), log.theta_a.max(axis=0)
        for ta in (lo, hi):
            if warn_outside_range("the simulated wrist went", ta, w_.rud_range, w_.fe_range):
                break
        return log

    def _make_log(self, Lt, L, Lres, Lrot, LT, LV, rows: int, steps: int,
                  t0: float, info: dict[str, Any]) -> SimulationLog:
        cfg = self.config
        meta = {"rate": cfg.rate, "controller_rate": cfg.controller_rate,
                "integrator": cfg.integrator, "method": self.dynamics.method,
                "hold_forearm": cfg.hold_forearm, "damping": cfg.damping,
                "baumgarte": self.dynamics.alpha, "steps": int(steps),
                "wall_seconds": time.perf_counter() - t0, "preset": self.tm.params.name,
                "c_a": self.tm.params.wrist.c_a, **info}
        return SimulationLog(t=Lt[:rows].copy(), **{k: a[:rows].copy() for k, a in L.items()},
                             residual_position=Lres[:rows].copy(),
                             residual_rotation=Lrot[:rows].copy(), kinetic=LT[:rows].copy(),
                             potential=LV[:rows].copy(), meta=meta)


def simulate(tm: TawexModel, q0: np.ndarray, v0: np.ndarray,
             config: SimulationConfig | None = None, u_a: MuscleInput | None = None,
             controller: ControlLaw | Controller | None = None, w: Disturbance | None = None
             ) -> SimulationLog:
    """One run: ``Simulator(tm, config).run(q0, v0, u_a, controller, w)``."""
    return Simulator(tm, config).run(q0, v0, u_a, controller, w)

