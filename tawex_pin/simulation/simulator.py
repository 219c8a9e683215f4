"""Fixed-step simulation of the closed assembly over Pinocchio's constrained dynamics.

Routes (:class:`SimulationConfig` ``route``):

* ``"held"`` (default with the forearm held): both floating bases locked at the initial
  state's poses, one closure (E2 = A2) on a fixed-base chain of revolute joints
  (:class:`~tawex_pin.dynamics.held.HeldDynamics`), integrated as a plain vector ODE in one
  flat buffer ``[q; v; a1..a4; τ_f]``: each stage's state, damped torque and coupling drift is
  one matrix product, and the stage's acceleration is written in place
  (:meth:`~tawex_pin.dynamics.held.HeldDynamics.stage_kernel`); several times faster per step
  than the full route, the same trajectory to round-off (tests). The log's ``lambda_c`` has
  the 6 rows of that closure.
* ``"full"``: the 24 coordinates with the three welds (:class:`~tawex_pin.dynamics.
  ConstrainedDynamics`), needed when the forearm floats, and the reference of the held route.

Integrators (:class:`SimulationConfig` ``integrator``):

* ``"rk4"`` (default, 2 kHz as in the authors' code): classical Runge-Kutta 4 on the Lie group
  of configurations in the Munthe-Kaas form: stages live in the tangent space at ``q_n``
  (``q = q_n ⊕ ξ`` with Pinocchio's ``integrate``) and the free-flyer blocks of the stage
  velocities are mapped by ``dexp⁻¹ = Jlog6(exp6(ξ))``, so the method stays fourth order for
  rotating floating bases too (full route; on the held route the chart is global and RK4 is
  the textbook one).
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
from ..dynamics.held import HeldDynamics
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
    """Constrained solver of the full route, see
    :class:`~tawex_pin.dynamics.ConstrainedDynamics`."""
    route: str = "auto"
    """``"full"``: all 24 coordinates with the three welds (Lie-group RK4 on the floating
    bases); ``"held"``: the forearm held, both bases locked at their initial poses and one
    closure on a fixed-base chain (:class:`~tawex_pin.dynamics.held.HeldDynamics`, the fast
    route); ``"auto"``: ``"held"`` when ``hold_forearm`` and ``method == "auto"``, else
    ``"full"``."""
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
        if self.route not in ("auto", "full", "held"):
            raise SimulationError(f"route must be 'auto', 'full' or 'held', not {self.route!r}")
        if self.route == "held" and not self.hold_forearm:
            raise SimulationError("route 'held' needs hold_forearm=True (the bases are locked)")
        if self.route == "held" and self.method != "auto":
            raise SimulationError(f"method {self.method!r} selects a solver of the full route; "
                                  "use route='full' or method='auto'")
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

    @property
    def resolved_route(self) -> str:
        """The route that runs: ``"full"`` or ``"held"``."""
        if self.route != "auto":
            return self.route
        return "held" if self.hold_forearm and self.method == "auto" else "full"


def _check_input(name: str, x: Any, sizes: tuple[int, ...], t: float) -> np.ndarray:
    # the common case (a finite float64 vector of a right size) without formatting the name
    # (the per-step path); anything else goes through finite_vector's checks and messages
    if (type(x) is np.ndarray and x.dtype == np.float64 and x.ndim == 1 and x.size in sizes
            and all(map(math.isfinite, x.tolist()))):
        return x
    return finite_vector(f"{name} at t = {t:.6g} s", x, sizes, SimulationError)


def _load_input(buf: np.ndarray, name: str, x: Any, t: float) -> None:
    """Check an input of 2 (``θ_a`` rows) or 8 entries and write it into the 8-buffer ``buf``
    (the rows it does not give are zero)."""
    x = _check_input(name, x, (2, 8), t)
    if x.size != 8:
        buf[:] = 0.0
    buf[:x.size] = x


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
        self._held: tuple[np.ndarray, HeldDynamics] | None = None
        self._reference_steps = False
        """Full route: run with the written-out reference pieces (:meth:`_accel`,
        :meth:`_rk4`, :meth:`measurement`, ``closure_residual``) instead of the bound ones
        (tests compare the two routes bit for bit)."""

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
        """One RK4 step, written out (the reference of :meth:`_full_stepper`'s, tested)."""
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

    def _full_stepper(self) -> tuple[
            Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray],
            Callable[[np.ndarray, np.ndarray, np.ndarray, float, np.ndarray],
                     tuple[np.ndarray, np.ndarray]]]:
        """``(accel, rk4)`` of the full route with their operands bound (the hot loop).

        ``accel(q, v, τ)``: the engine under the inputs ``τ`` (20) and the reduced damping;
        ``rk4(q, v, τ, h, a1)``: one Munthe-Kaas RK4 step from the first stage ``a1`` (stages
        in the tangent space at ``q``, the free-flyer blocks mapped by
        ``dexp⁻¹ = Jlog6(exp6(ξ))``). The same operations in the same order as
        :meth:`_accel`, :meth:`_dexpinv` and :meth:`_rk4` always had (bitwise the same
        trajectories), without the per-call attribute look-ups; ``accel`` is the engine's
        :meth:`~tawex_pin.dynamics.ConstrainedDynamics.damped` (one Python frame per stage).
        """
        accel = self.dynamics.damped(self._damp)
        model = self.tm.model
        integrate, Jlog6, exp6 = pin.integrate, pin.Jlog6, pin.exp6
        dot, multiply, copyto = np.dot, np.multiply, np.copyto
        f1, f2 = self._ff
        # the tangent ξ and the stage velocities k2..k4 live in buffers of the stepper (a
        # step's arrays are consumed within the step), with views on their free-flyer
        # blocks: the blocks dexp⁻¹ v_i are written in place (np.dot's out, the same BLAS
        # product as @), so a stage makes fewer temporaries and Python operations
        nv = model.nv
        xi, k2, k3, k4 = (np.empty(nv) for _ in range(4))
        xi1, xi2 = xi[f1], xi[f2]
        k21, k22, k31, k32, k41, k42 = k2[f1], k2[f2], k3[f1], k3[f2], k4[f1], k4[f2]

        def rk4(q: np.ndarray, v: np.ndarray, tau: np.ndarray, h: float, a1: np.ndarray
                ) -> tuple[np.ndarray, np.ndarray]:
            # the stage velocities k_i = dexp⁻¹(ξ) v_i written out (as _dexpinv)
            hh = 0.5 * h
            multiply(hh, v, out=xi)
            v2 = v + hh * a1
            a2 = accel(integrate(model, q, xi), v2, tau)
            copyto(k2, v2)
            dot(Jlog6(exp6(xi1)), v2[f1], out=k21)
            dot(Jlog6(exp6(xi2)), v2[f2], out=k22)
            multiply(hh, k2, out=xi)
            v3 = v + hh * a2
            a3 = accel(integrate(model, q, xi), v3, tau)
            copyto(k3, v3)
            dot(Jlog6(exp6(xi1)), v3[f1], out=k31)
            dot(Jlog6(exp6(xi2)), v3[f2], out=k32)
            multiply(h, k3, out=xi)
            v4 = v + h * a3
            a4 = accel(integrate(model, q, xi), v4, tau)
            copyto(k4, v4)
            dot(Jlog6(exp6(xi1)), v4[f1], out=k41)
            dot(Jlog6(exp6(xi2)), v4[f2], out=k42)
            h6 = h / 6.0
            q_new = integrate(model, q, h6 * (v + 2.0 * k2 + 2.0 * k3 + k4))
            v_new = v + h6 * (a1 + 2.0 * a2 + 2.0 * a3 + a4)
            return q_new, v_new

        return accel, rk4

    def check_initial_state(self, q: np.ndarray, v: np.ndarray, continued: bool = False
                            ) -> None:
        """Raise :class:`SimulationError` unless ``(q, v)`` closes and is consistent.

        ``continued``: ``(q, v)`` is a state a run reached (``run(start_step=...)``): it must
        close within the run's own divergence bound ``max_residual`` (the Baumgarte-stabilised
        run holds its closures and velocity constraints only to that order, not to
        ``initial_tolerance``), so the velocity and coupling checks are not repeated.
        """
        tm, cfg = self.tm, self.config
        if q.shape != (tm.model.nq,) or v.shape != (tm.model.nv,):
            raise SimulationError(f"initial state must have q ({tm.model.nq}) and v "
                                  f"({tm.model.nv}), got {q.shape}, {v.shape}")
        if not (np.all(np.isfinite(q)) and np.all(np.isfinite(v))):
            raise SimulationError("initial state is not finite")
        ct = constraint_terms(tm, q, v, cfg.hold_forearm, 0.0, cfg.hold_pose)
        tol = cfg.max_residual if continued else cfg.initial_tolerance
        if ct.residual_position > tol or ct.residual_rotation > tol:
            raise SimulationError(
                f"initial state does not close: closure error {ct.residual_position:.3g} m, "
                f"{ct.residual_rotation:.3g} rad (tolerance {tol:g}); start from "
                "tawex_pin.simulate.initial_state()")
        if not continued:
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
            controller: ControlLaw | Controller | None = None, w: Disturbance | None = None,
            *, start_step: int = 0) -> SimulationLog:
        """Integrate from ``(q0, v0)``.

        Args:
            q0, v0: Initial state (must close; see :func:`initial_state`).
            u_a: Muscle input ``u_a(t, measurement)`` (2 or 8 entries), sampled per step. An
                input that holds its value (a zero-order hold) may say so with a method
                ``holds(t) -> bool``: True promises that ``u_a(t, m)`` would return the numbers
                of its previous call for any ``m``; the full route then keeps the values it
                loaded at that call (in this run) instead of building a measurement and
                calling it (the same numbers; the reference route always calls).
            controller: A :class:`~tawex_pin.signals.Controller` (its ``update`` is called) or a
                function ``controller(t, measurement) -> u_e`` (2), at the controller rate.
            w: Disturbance ``w(t)`` (2 or 8), sampled per step.
            start_step: Full route only: start at step ``k0 = start_step`` (time ``k0 / rate``)
                with ``(q0, v0)`` the state a run reached there, e.g. a row of its log; the
                steps from ``k0`` on are the ones an uninterrupted run makes, operation for
                operation (bitwise the same rows, tested), given inputs in the same state.
                Must be a controller tick (the held command is sampled afresh there) and a
                multiple of ``log_every``, below the step count; the state must close
                within ``max_residual``; the log holds the rows from ``k0`` on.

        Raises:
            SimulationError: for a non-closing initial state, a non-finite or badly shaped
                input, a singular configuration or divergence; ``err.log`` holds the log up to
                the last good step (None if the run did not start).
        """
        tm, cfg = self.tm, self.config
        q = np.array(q0, dtype=float)
        v = np.array(v0, dtype=float)
        n = cfg.n_steps
        every = int(cfg.log_every)
        ctrl_every = round(cfg.rate / cfg.controller_rate)
        k0 = start_step
        if k0 != 0:
            step = math.lcm(every, ctrl_every)
            if (isinstance(k0, bool) or not isinstance(k0, (int, np.integer))
                    or not 0 <= k0 < n or k0 % step):
                raise SimulationError(f"start_step must be an integer multiple of {step} "
                                      f"(log_every and the controller period in steps) in "
                                      f"[0, {n}), got {k0!r}")
            if cfg.resolved_route == "held":
                raise SimulationError("start_step needs the full route (route='full')")
            k0 = int(k0)
        self.check_initial_state(q, v, continued=k0 > 0)
        law: ControlLaw | None = (controller.update if isinstance(controller, Controller)
                                  else controller)
        if cfg.resolved_route == "held":
            return self._warn_range(self._run_held(q, v, u_a, law, w))
        h = 1.0 / cfg.rate
        n_rows = (n - k0) // every + 1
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
        show = cfg.progress if cfg.progress is not None else n - k0 > 20000
        bar = Progress(n - k0, "simulate", "step") if show else None
        S_pinv, qw, vw, qe, ve = self._S_pinv, tm.q_wrist, tm.v_wrist, tm.q_exo, tm.v_exo
        model, edata = tm.model, self._edata
        u_e = np.zeros(2)
        ua8 = np.zeros(8)
        w8 = np.zeros(8)
        eng = self.dynamics
        rcond = eng.exo_jacobian_rcond
        regular = eng.exo_jacobian_regular  # the cheap proof first; the SVD decides
        measurement: Callable[[float, np.ndarray, np.ndarray], Measurement]
        accel: Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray]
        rk4: Callable[[np.ndarray, np.ndarray, np.ndarray, float, np.ndarray],
                      tuple[np.ndarray, np.ndarray]]
        # u_a's hold cue (bound route only): a held step keeps ua8 as loaded this run
        cue = None if self._reference_steps else getattr(u_a, "holds", None)
        holds: Callable[[float], bool] | None = cue if callable(cue) else None
        held_ok = False  # ua8 holds a value u_a returned in this run
        if self._reference_steps:
            accel, rk4 = self._accel, self._rk4
            closure_residual, measurement = eng.closure_residual, self.measurement
        else:
            accel, rk4 = self._full_stepper()
            closure_residual = eng.bound_residual()

            def measurement(t: float, q: np.ndarray, v: np.ndarray) -> Measurement:
                # :meth:`measurement` with its operands bound (the same arrays)
                return Measurement(t, S_pinv @ q[qw], S_pinv @ v[vw], q[qe].copy(),
                                   v[ve].copy(), q.copy(), v.copy())
        tau = np.zeros(20)
        max_speed = cfg.max_speed
        kinetic, potential = pin.computeKineticEnergy, pin.computePotentialEnergy
        mechanical = pin.computeMechanicalEnergy
        reference = self._reference_steps
        dot, inf = np.dot, math.inf
        max_speed2 = (0.999 * max_speed) ** 2
        Lq, Lv, Lta, Ltad, Lua, Lue, Lw, Llam = (L[k] for k in (
            "q", "v", "theta_a", "theta_a_dot", "u_a", "u_e", "w", "lambda_c"))
        max_res, rcond_min, semi = cfg.max_residual, cfg.singular_rcond, cfg.integrator != "rk4"
        e_lo, e_hi = R_EXO.start, R_EXO.start + 2
        row = 0
        t0 = time.perf_counter()

        def fail(msg: str, k: int) -> SimulationError:
            err = SimulationError(msg)
            err.log = self._make_log(Lt, L, Lres, Lrot, LT, LV, row, k - k0, t0, info)  # type: ignore[attr-defined]
            return err

        k = k0
        try:
            while True:
                t = k * h
                if k < n:  # sample the inputs (the final row keeps the last held values)
                    meas = None
                    if k % ctrl_every == 0:
                        if reference or not regular(q, rcond_min):
                            rc = rcond(q)
                            if rc < rcond_min:
                                raise fail(f"singular configuration at t = {t:.6g} s (exo "
                                           f"Jacobian sigma_min/sigma_max = {rc:.3g})", k)
                        if law is not None:
                            meas = measurement(t, q, v)
                            u_e = _check_input("controller output u_e", law(t, meas),
                                               (2,), t)
                    if u_a is not None and not (held_ok and holds is not None and holds(t)):
                        meas = meas or measurement(t, q, v)
                        _load_input(ua8, "muscle input u_a", u_a(t, meas), t)
                        held_ok = True
                    if w is not None:
                        _load_input(w8, "disturbance w", w(t), t)
                tau[:] = 0.0
                tau[A_ORDER] = ua8 + w8
                tau[e_lo:e_hi] += u_e
                a1 = accel(q, v, tau)
                res, rot = closure_residual()
                # a finite a1·a1 proves every entry finite; otherwise the entries decide
                if not ((dot(a1, a1) < inf or bool(np.isfinite(a1).all()))
                        and res <= max_res and rot <= max_res):
                    finite = bool(np.isfinite(a1).all())
                    raise fail(f"simulation diverged at t = {t:.6g} s (closure error "
                               f"{res:.3g} m, {rot:.3g} rad; accelerations "
                               f"{'finite' if finite else 'not finite'}): "
                               "singular configuration or too large a step", k)
                if k % every == 0:
                    Lt[row] = t
                    Lq[row] = q
                    Lv[row] = v
                    Lta[row] = S_pinv @ q[qw]
                    Ltad[row] = S_pinv @ v[vw]
                    Lua[row] = ua8
                    Lue[row] = u_e
                    Lw[row] = w8
                    Llam[row] = eng.lambda_c
                    Lres[row] = res
                    Lrot[row] = rot
                    if reference:
                        LT[row] = kinetic(model, edata, q, v)
                        LV[row] = potential(model, edata, q)
                    else:  # one pass for both (the same numbers, tested)
                        mechanical(model, edata, q, v)
                        LT[row] = edata.kinetic_energy
                        LV[row] = edata.potential_energy
                    row += 1
                if k >= n:
                    break
                if not semi:
                    q_new, v_new = rk4(q, v, tau, h, a1)
                else:
                    v_new = v + h * a1
                    q_new = pin.integrate(model, q, h * v_new)
                # q·q finite and v·v <= (0.999 max)² prove the bounds; otherwise the entries
                if not ((dot(q_new, q_new) < inf and dot(v_new, v_new) <= max_speed2)
                        or (np.isfinite(q_new).all() and np.abs(v_new).max() <= max_speed)):
                    raise fail(f"simulation diverged at t = {t + h:.6g} s (state not finite "
                               f"or a speed above {cfg.max_speed:g})", k)
                q, v = q_new, v_new
                k += 1
                if bar is not None and (k - k0) % 500 == 0:
                    bar.update(500)
        except DynamicsError as exc:
            raise fail(f"dynamics failed at t = {k * h:.6g} s: {exc}", k) from exc
        except SimulationError as exc:
            if not hasattr(exc, "log"):  # e.g. a bad input: attach the log so far
                exc.log = self._make_log(  # type: ignore[attr-defined]
                    Lt, L, Lres, Lrot, LT, LV, row, k - k0, t0, info)
            raise
        finally:
            if bar is not None:
                bar.close()
        return self._warn_range(self._make_log(Lt, L, Lres, Lrot, LT, LV, row, n - k0, t0,
                                               info))

    def _warn_range(self, log: SimulationLog) -> SimulationLog:
        """Warn once when the simulated wrist left the examined range of motion (either
        route)."""
        w_ = self.tm.params.wrist
        lo, hi = log.theta_a.min(axis=0), log.theta_a.max(axis=0)
        for ta in (lo, hi):
            if warn_outside_range("the simulated wrist went", ta, w_.rud_range, w_.fe_range):
                break
        return log

    def held_dynamics(self, q0: np.ndarray) -> HeldDynamics:
        """The fixed-base engine of the held route for the base poses of ``q0`` (cached)."""
        tm = self.tm
        key = np.r_[q0[tm.q_forearm], q0[tm.q_exo_base]]
        if self._held is None or not np.array_equal(self._held[0], key):
            self._held = (key, HeldDynamics(tm, q0, self.config.baumgarte))
        return self._held[1]

    def _run_held(self, q0: np.ndarray, v0: np.ndarray, u_a: MuscleInput | None,
                  law: ControlLaw | None, w: Disturbance | None) -> SimulationLog:
        """The held route: both bases locked at ``q0``'s poses, vector RK4 on the chain.

        The same sampling of the inputs as the full route. Every quantity of a step lives in
        one flat buffer ``Y = [q; v; a1; a2; a3; a4; τ_f]`` (7 nv): each RK4 stage's state,
        damped torque and coupling drift is one product ``G_k Y`` into a preallocated stage
        buffer, and :meth:`HeldDynamics.stage_kernel` writes the stage's acceleration into
        its slot of ``Y``, so a step allocates almost nothing. The log goes into preallocated
        arrays, expanded to the full coordinates once at the end.
        """
        tm, cfg = self.tm, self.config
        hd = self.held_dynamics(q0)
        iq, iv = hd.iq, hd.iv
        F = hd.force_map()
        nv = hd.nv
        D = hd.damping_matrix(self._damp) if np.any(self._damp) else np.zeros((nv, nv))
        q_tmpl = q0.copy()
        v_tmpl = np.zeros(tm.model.nv)  # the locked bases do not move
        fm = hd.model
        fdata = fm.createData()
        cdd = hd.data
        qf0 = q0[iq].copy()
        V_off = (pin.computePotentialEnergy(tm.model, self._edata, q0)
                 - pin.computePotentialEnergy(fm, fdata, qf0))  # locked bodies' potential
        h = 1.0 / cfg.rate
        hh = 0.5 * h
        # classical RK4 for q̇ = v, v̇ = a, with the coefficients of [q, v, a1, a2, a3, a4]:
        # stage 2 (q + h/2 v, v + h/2 a1), stage 3 (q + h/2 v2, v + h/2 a2) with
        # v2 = v + h/2 a1, stage 4 (q + h v3, v + h a3); q⁺ = q + h v + h²/6 (a1 + a2 + a3),
        # v⁺ = v + h/6 (a1 + 2 a2 + 2 a3 + a4)
        coef = [np.array([[1.0, 0.0, 0.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0, 0.0, 0.0]]),
                np.array([[1.0, hh, 0.0, 0.0, 0.0, 0.0], [0.0, 1.0, hh, 0.0, 0.0, 0.0]]),
                np.array([[1.0, hh, hh * hh, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, hh, 0.0, 0.0]]),
                np.array([[1.0, h, 0.0, h * hh, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0, h, 0.0]])]
        Cn = np.array([[1.0, h, h * h / 6.0, h * h / 6.0, h * h / 6.0, 0.0],
                       [0.0, 1.0, h / 6.0, h / 3.0, h / 3.0, h / 6.0]])
        eye = np.eye(nv)
        Rd = hd.drift_rows()  # coupling drift (2 x 2nv) on [q_s; v_s]
        Y = np.zeros(7 * nv)
        Yq, Yv, Yqv, Yt = Y[:nv], Y[nv:2 * nv], Y[:2 * nv], Y[6 * nv:]
        Ya = [Y[(2 + i) * nv:(3 + i) * nv] for i in range(4)]
        G: list[np.ndarray] = []  # stage k: [q_s; v_s; τ_f - D v_s; R [q_s; v_s]] = G[k] Y
        Sbuf: list[np.ndarray] = []
        kernels = []
        for i, c in enumerate(coef):
            qv = np.hstack([np.kron(c, eye), np.zeros((2 * nv, nv))])
            tr = np.hstack([-np.kron(c[1:2], D), eye])
            Gk = np.vstack([qv, tr, Rd @ qv])
            if i == 0:  # stage 1 is at (q, v) itself: only the torque and drift rows
                Gk = Gk[2 * nv:]
            G.append(np.ascontiguousarray(Gk))
            Sk = np.zeros(Gk.shape[0])
            Sbuf.append(Sk)
            o = 0 if i == 0 else 2 * nv
            sq, sv = (Yq, Yv) if i == 0 else (Sk[:nv], Sk[nv:2 * nv])
            kernels.append(hd.stage_kernel(sq, sv, Sk[o:o + nv], Sk[o + nv:], Ya[i]))
        G1, G2, G3, G4 = G
        S1, S2, S3, S4 = Sbuf
        f1, f2, f3, f4 = kernels
        Gn = np.hstack([np.kron(Cn, eye), np.zeros((2 * nv, nv))])
        rk4 = cfg.integrator == "rk4"
        varying = u_a is not None or w is not None
        # with constant inputs, the step's product also gives the next step's stage-1 rows
        # (torque and drift at the new state): G1 applied to Y with [q; v] replaced by Gn Y
        fused = rk4 and not varying
        Tn = np.eye(7 * nv)
        Tn[:2 * nv] = Gn
        Gn = np.ascontiguousarray(np.vstack([Gn, G1 @ Tn]) if fused else Gn)
        Ynew = np.zeros(Gn.shape[0])
        qn, vn, Ynew_qv = Ynew[:nv], Ynew[nv:2 * nv], Ynew[:2 * nv]
        refresh = not fused
        if fused:
            S1 = Ynew[2 * nv:]  # stage 1 reads its torque and drift rows from there
            f1 = hd.stage_kernel(Yq, Yv, S1[:nv], S1[nv:], Ya[0])
        a1 = Ya[0]
        Yq[:] = qf0
        Yv[:] = v0[iv]
        n = cfg.n_steps
        every = int(cfg.log_every)
        ctrl_every = round(cfg.rate / cfg.controller_rate)
        n_rows = n // every + 1
        Lqv = np.zeros((n_rows, 2 * nv))
        Lua = np.zeros((n_rows, 8))
        Lue = np.zeros((n_rows, 2))
        Lw = np.zeros((n_rows, 8))
        Llam = np.zeros((n_rows, 6))
        coupled = hd.coupled
        d6 = hd.lambda_correction  # (a view: the last kernel call's value)
        subtract = np.subtract
        LH = np.zeros((n_rows, 4, 4))  # closure error placement c1Mc2 (residuals at the end)
        LT = np.zeros(n_rows)
        LE = np.zeros(n_rows)  # mechanical energy of the chain (the potential is LE - LT)
        inputs = [name for name, f in (("u_a", u_a), ("controller", law), ("w", w))
                  if f is not None]
        info = {"inputs": inputs, "conservative": not inputs and not np.any(self._damp),
                "route": "held", "lambda_rows": ["fixture_end"]}
        prepare = getattr(u_a, "prepare", None)
        if callable(prepare):
            prepare(n * h)
        show = cfg.progress if cfg.progress is not None else n > 20000
        bar = None
        if show:
            from tqdm import tqdm

            bar = tqdm(total=n, unit="step", desc="simulate", mininterval=0.5, disable=None)
        max_res, max_speed = cfg.max_residual, cfg.max_speed
        max_speed2 = max_speed * max_speed
        max_res2 = max_res * max_res
        trace_min = 1.0 + 2.0 * math.cos(min(max_res, math.pi))
        c1Mc2 = hd.closure_data.c1Mc2  # a reference: each evaluation updates it
        rcond_min = cfg.singular_rcond
        e_lo, e_hi = R_EXO.start, R_EXO.start + 2
        tau_r = np.zeros(20)
        u_e = np.zeros(2)
        ua8 = np.zeros(8)
        w8 = np.zeros(8)
        energy = pin.computeMechanicalEnergy
        regular = hd.exo_jacobian_regular
        dot = np.dot
        g1, g2, g3, g4, gn = G1.dot, G2.dot, G3.dot, G4.dot, Gn.dot  # (bound: ~0.1 us less)
        row = 0
        t0 = time.perf_counter()

        def full_state(qf_: np.ndarray, vf_: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            qq, vv = q_tmpl.copy(), v_tmpl.copy()
            qq[iq] = qf_
            vv[iv] = vf_
            return qq, vv

        def make_log(rows: int, steps: int) -> SimulationLog:
            Q = np.repeat(q_tmpl[None, :], rows, axis=0)
            V = np.zeros((rows, tm.model.nv))
            Q[:, iq] = Lqv[:rows, :nv]
            V[:, iv] = Lqv[:rows, nv:]
            res, rot = hd.residuals(LH[:rows, :3, 3], LH[:rows, :3, :3])
            t = (np.arange(rows) * every) * h  # k h at the logged steps k
            return self._log_from(t, Q, V, Lua[:rows], Lue[:rows], Lw[:rows],
                                  Llam[:rows], res, rot, LT[:rows],
                                  (LE[:rows] - LT[:rows]) + V_off, steps, t0, info,
                                  "constraint_dynamics"
                                  + ("+coupling" if hd.coupled else ""), hd.alpha)

        def fail(msg: str, k: int) -> SimulationError:
            err = SimulationError(msg)
            err.log = make_log(row, k)  # type: ignore[attr-defined]
            return err

        k = 0
        try:
            while True:
                t = k * h
                stale = refresh  # stage 1's torque and drift rows need G1 Y (k = 0: changed)
                if k < n:
                    changed = varying or k == 0
                    meas = None
                    if k % ctrl_every == 0:
                        if not regular(Yq, rcond_min):  # not proven regular: the SVD decides
                            rc = hd.exo_jacobian_rcond(Yq)
                            if rc < rcond_min:
                                raise fail(f"singular configuration at t = {t:.6g} s (exo "
                                           f"Jacobian sigma_min/sigma_max = {rc:.3g})", k)
                        if law is not None:
                            meas = self.measurement(t, *full_state(Yq, Yv))
                            u_e = _check_input("controller output u_e", law(t, meas),
                                               (2,), t)
                            changed = True
                    if u_a is not None:
                        if meas is None:
                            meas = self.measurement(t, *full_state(Yq, Yv))
                        _load_input(ua8, "muscle input u_a", u_a(t, meas), t)
                    if w is not None:
                        _load_input(w8, "disturbance w", w(t), t)
                    if changed:
                        tau_r[:] = 0.0
                        tau_r[A_ORDER] = ua8 + w8
                        tau_r[e_lo:e_hi] += u_e
                        dot(F, tau_r, out=Yt)
                        stale = True
                if stale:
                    g1(Y, S1)
                f1()
                Hc = c1Mc2.homogeneous  # the closure's error placement (of f1's call)
                (r00, _, _, p0), (_, r11, _, p1), (_, _, r22, p2), _ = Hc.tolist()
                # |t| <= max and angle <= max  <=>  t·t <= max² and tr R >= 1 + 2 cos(max)
                if not (p0 * p0 + p1 * p1 + p2 * p2 <= max_res2
                        and r00 + r11 + r22 >= trace_min and math.isfinite(a1.dot(a1))):
                    res, rot = hd.closure_residual()
                    finite = bool(np.isfinite(a1).all())
                    raise fail(f"simulation diverged at t = {t:.6g} s (closure error "
                               f"{res:.3g} m, {rot:.3g} rad; accelerations "
                               f"{'finite' if finite else 'not finite'}): "
                               "singular configuration or too large a step", k)
                if k % every == 0:
                    Lqv[row] = Yqv
                    if u_a is not None:  # (absent inputs stay at their zero rows)
                        Lua[row] = ua8
                    if law is not None:
                        Lue[row] = u_e
                    if w is not None:
                        Lw[row] = w8
                    if coupled:  # the closure force moved by the coupling's update
                        subtract(cdd.lambda_c, d6, Llam[row])
                    else:
                        Llam[row] = cdd.lambda_c
                    LH[row] = Hc
                    LE[row] = energy(fm, fdata, Yq, Yv)  # T + V
                    LT[row] = fdata.kinetic_energy
                    row += 1
                if k >= n:
                    break
                if rk4:  # q̇ = v, v̇ = a: each stage is one product G_k Y and one kernel call
                    g2(Y, S2)
                    f2()
                    g3(Y, S3)
                    f3()
                    g4(Y, S4)
                    f4()
                    gn(Y, Ynew)
                else:
                    vn[:] = Yv + h * a1
                    qn[:] = Yq + h * vn
                # |v_i| <= |v|: the norm decides unless it exceeds the bound (NaN fails both)
                if not (math.isfinite(qn.dot(qn)) and (vn.dot(vn) <= max_speed2 or max(
                        vn.max(), -vn.min()) <= max_speed)):
                    raise fail(f"simulation diverged at t = {t + h:.6g} s (state not finite "
                               f"or a speed above {max_speed:g})", k)
                Yqv[:] = Ynew_qv
                k += 1
                if bar is not None and k % 500 == 0:
                    bar.update(500)
        except DynamicsError as exc:
            raise fail(f"dynamics failed at t = {k * h:.6g} s: {exc}", k) from exc
        except SimulationError as exc:
            if not hasattr(exc, "log"):
                exc.log = make_log(row, k)  # type: ignore[attr-defined]
            raise
        finally:
            if bar is not None:
                bar.close()
        return make_log(row, n)

    def _log_from(self, t: np.ndarray, Q: np.ndarray, V: np.ndarray, ua: np.ndarray,
                  ue: np.ndarray, w: np.ndarray, lam: np.ndarray, res: np.ndarray,
                  rot: np.ndarray, T: np.ndarray, Vp: np.ndarray, steps: int, t0: float,
                  info: dict[str, Any], method: str, alpha: float) -> SimulationLog:
        """A log from full-coordinate rows (the wrist and exo columns are derived)."""
        cfg, tm = self.config, self.tm
        meta = {"rate": cfg.rate, "controller_rate": cfg.controller_rate,
                "integrator": cfg.integrator, "method": method,
                "hold_forearm": cfg.hold_forearm, "damping": cfg.damping,
                "baumgarte": alpha, "steps": int(steps),
                "wall_seconds": time.perf_counter() - t0, "preset": tm.params.name,
                "c_a": tm.params.wrist.c_a, **info}
        S_pinv_T = self._S_pinv.T
        return SimulationLog(t=t.copy(), q=Q, v=V, theta_a=Q[:, tm.q_wrist] @ S_pinv_T,
                             theta_a_dot=V[:, tm.v_wrist] @ S_pinv_T,
                             theta_e=Q[:, tm.q_exo].copy(), theta_e_dot=V[:, tm.v_exo].copy(),
                             u_a=ua.copy(), u_e=ue.copy(), w=w.copy(), lambda_c=lam.copy(),
                             residual_position=res.copy(), residual_rotation=rot.copy(),
                             kinetic=T.copy(), potential=Vp.copy(), meta=meta)

    def _make_log(self, Lt, L, Lres, Lrot, LT, LV, rows: int, steps: int,
                  t0: float, info: dict[str, Any]) -> SimulationLog:
        cfg = self.config
        # the exo columns are copies of the logged q, v columns (not written per step)
        L["theta_e"][:rows] = L["q"][:rows, self.tm.q_exo]
        L["theta_e_dot"][:rows] = L["v"][:rows, self.tm.v_exo]
        meta = {"rate": cfg.rate, "controller_rate": cfg.controller_rate,
                "integrator": cfg.integrator, "method": self.dynamics.method,
                "hold_forearm": cfg.hold_forearm, "damping": cfg.damping,
                "baumgarte": self.dynamics.alpha, "steps": int(steps),
                "wall_seconds": time.perf_counter() - t0, "preset": self.tm.params.name,
                "c_a": self.tm.params.wrist.c_a, "route": "full",
                "lambda_rows": list(self.tm.constraint_names(cfg.hold_forearm)), **info}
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

