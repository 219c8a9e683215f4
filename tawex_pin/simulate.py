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

import csv
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from .checks import finite_vector
from .dynamics import (
    A_ORDER,
    ConstrainedDynamics,
    MuscleReference,
    constraint_terms,
    coupled_dynamics,
    coupling_null_space,
    inverse_dynamics,
    muscle_feedback,
    muscle_input,
    project_velocity,
)
from .exceptions import DynamicsError, SimulationError
from .fileio import atomic_path, load_npz, save_npz
from .kinematics import solve_closure
from .model import R_EXO, R_WRIST, TawexModel
from .references import augmentation_reference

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


Controller = Callable[[float, Measurement], Any]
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
    singular_rcond: float = 1e-6
    """``σ_min/σ_max`` of the exo Jacobian below which the run stops (checked at the
    controller rate; the paper preset's workspace stays above 2e-3)."""
    progress: bool | None = None
    """Show a tqdm progress bar (None: only for runs over 20000 steps on a terminal)."""

    def __post_init__(self) -> None:
        for name in ("duration", "rate", "controller_rate", "initial_tolerance", "max_residual",
                     "max_speed"):
            x = _positive(name, getattr(self, name))
            object.__setattr__(self, name, x)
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


@dataclass
class SimulationLog:
    """Time series of one run (row k at ``t[k]``); SI units."""

    t: np.ndarray
    """Times (n) [s]."""
    q: np.ndarray
    """Configurations (n, 24)."""
    v: np.ndarray
    """Velocities (n, 22)."""
    theta_a: np.ndarray
    """Wrist coordinates (n, 2) [rad]."""
    theta_a_dot: np.ndarray
    """(n, 2) [rad/s]."""
    theta_e: np.ndarray
    """Exo joint angles (n, 6) [rad]."""
    theta_e_dot: np.ndarray
    """(n, 6) [rad/s]."""
    u_a: np.ndarray
    """Muscle input held over the step starting at ``t`` (n, 8), ``q_a`` order."""
    u_e: np.ndarray
    """Exo torques (n, 2) [N m]."""
    w: np.ndarray
    """Disturbance (n, 8)."""
    residual_position: np.ndarray
    """Largest translational closure error (n) [m]."""
    residual_rotation: np.ndarray
    """Largest rotational closure error (n) [rad]."""
    lambda_c: np.ndarray
    """Closure forces (n, 12 or 18), Pinocchio's rows (LOCAL wrenches per weld)."""
    kinetic: np.ndarray
    """Kinetic energy ``½ vᵀ M v`` (n) [J]."""
    potential: np.ndarray
    """Potential energy (n) [J]."""
    meta: dict[str, Any] = field(default_factory=dict)
    """Settings and timing of the run."""

    ARRAYS = ("t", "q", "v", "theta_a", "theta_a_dot", "theta_e", "theta_e_dot", "u_a", "u_e",
              "w", "residual_position", "residual_rotation", "lambda_c", "kinetic", "potential")

    @property
    def energy(self) -> np.ndarray:
        """Total mechanical energy (n) [J]."""
        return self.kinetic + self.potential

    @property
    def conservative(self) -> bool:
        """Whether the run conserves mechanical energy: no damping and no inputs (``meta``)."""
        return bool(self.meta.get("conservative", False))

    def summary(self) -> dict[str, Any]:
        """Key numbers: closure residual, energy, times.

        The energy drift (``energy_drift_relative``: largest ``|E - E(0)|`` over the peak
        kinetic energy, and ``energy_drift_J``) is a conservation check, reported only for
        :attr:`conservative` runs. A damped or driven run reports ``energy_change_J``
        (``E(end) - E(0)``: the net work of the inputs and the damping) instead.
        """
        E = self.energy
        peak_T = float(np.max(self.kinetic)) if self.kinetic.size else 0.0
        out: dict[str, Any] = {
            "max_closure_residual": float(np.max(self.residual_position, initial=0.0)),
            "max_closure_residual_rotation": float(np.max(self.residual_rotation,
                                                          initial=0.0)),
        }
        if self.conservative:
            drift = float(np.max(np.abs(E - E[0]))) if E.size else 0.0
            out["energy_drift_relative"] = drift / peak_T if peak_T > 0 else 0.0
            out["energy_drift_J"] = drift
        else:
            out["energy_change_J"] = float(E[-1] - E[0]) if E.size else 0.0
        return {
            **out,
            "conservative": self.conservative,
            "peak_kinetic_energy_J": peak_T,
            "simulated_seconds": float(self.t[-1] - self.t[0]) if self.t.size else 0.0,
            "seconds": float(self.meta.get("wall_seconds", float("nan"))),
            "steps": int(self.meta.get("steps", 0)),
            "rate_hz": float(self.meta.get("rate", float("nan"))),
            "integrator": self.meta.get("integrator"),
            "method": self.meta.get("method"),
        }

    def save_npz(self, path: str | Path) -> Path:
        """Write all arrays (and ``meta`` as JSON text) to ``path`` (NPZ format, atomically).

        Raises:
            OutputError: if the file cannot be written.
        """
        return save_npz(path, {k: getattr(self, k) for k in self.ARRAYS}, {"meta": self.meta})

    @classmethod
    def load_npz(cls, path: str | Path) -> SimulationLog:
        """Read a log written by :meth:`save_npz`.

        Raises:
            DataError: if the file cannot be read or is not a simulation log.
        """
        arrays, js = load_npz(path, "simulation log", cls.ARRAYS, ["meta"])
        return cls(**arrays, meta=js["meta"])

    def save_csv(self, path: str | Path, full: bool = False) -> Path:
        """Write a flat CSV (one column per scalar; headers name units).

        Args:
            path: File to write (atomically).
            full: Also write ``q``, ``v`` and the constraint forces (the NPZ has them all).

        Raises:
            OutputError: if the file cannot be written.
        """
        p = Path(path)
        cols: list[tuple[str, np.ndarray]] = [("t_s", self.t)]
        named: tuple[tuple[str, np.ndarray, str], ...] = (
            ("theta_a", self.theta_a, "rad"), ("theta_a_dot", self.theta_a_dot, "rad_s"),
            ("theta_e", self.theta_e, "rad"), ("theta_e_dot", self.theta_e_dot, "rad_s"),
            ("u_a", self.u_a, "SI"), ("u_e", self.u_e, "Nm"), ("w", self.w, "SI"))
        if full:
            named += (("lambda", self.lambda_c, "SI"), ("q", self.q, "SI"),
                      ("v", self.v, "SI"))
        for name, arr, unit in named:
            for j in range(arr.shape[1]):
                cols.append((f"{name}{j}_{unit}", arr[:, j]))
        cols += [("residual_position_m", self.residual_position),
                 ("residual_rotation_rad", self.residual_rotation),
                 ("kinetic_J", self.kinetic), ("potential_J", self.potential)]
        data = np.column_stack([c[1] for c in cols])
        with atomic_path(p) as tmp, tmp.open("w", newline="") as fh:
            wr = csv.writer(fh)
            wr.writerow([c[0] for c in cols])
            wr.writerows(data.tolist())
        return p

    def plot(self, path: str | Path, title: str | None = None) -> Path:
        """PNG with ``θ_a``, ``θ_e``, inputs, closure residual and energy (written atomically).

        Raises:
            DependencyError: without matplotlib (``pip install 'tawex-pin[plot]'``).
            OutputError: if the file cannot be written.
        """
        from .plots import pyplot, save_figure

        plt = pyplot()  # matplotlib, or DependencyError with the install command
        p = Path(path)
        fig, ax = plt.subplots(5, 1, figsize=(8, 11), sharex=True)
        ax[0].plot(self.t, np.degrees(self.theta_a))
        ax[0].set_ylabel("θ_a [deg]")
        ax[0].legend(["RUD θ_a,1", "FE θ_a,2"], loc="upper right")
        ax[1].plot(self.t, np.degrees(self.theta_e))
        ax[1].set_ylabel("θ_e [deg]")
        ax[2].plot(self.t, self.u_a[:, :2])
        ax[2].plot(self.t, self.u_e, "--")
        ax[2].set_ylabel("u_a (–), u_e (--) [N m]")
        ax[3].semilogy(self.t, np.maximum(self.residual_position, 1e-18))
        ax[3].set_ylabel("closure residual [m]")
        E = self.energy
        ax[4].plot(self.t, E - E[0])
        ax[4].set_ylabel("E - E(0) [J]")
        ax[4].set_xlabel("t [s]")
        for a in ax:
            a.grid(True, alpha=0.3)
        if title:
            fig.suptitle(title)
        fig.tight_layout()
        return save_figure(fig, p)


def initial_state(tm: TawexModel, theta_a: np.ndarray, theta_a_dot: np.ndarray | None = None,
                  base: pin.SE3 | None = None, hold_forearm: bool = True,
                  theta_e0: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """A closed, velocity-consistent state at the wrist configuration ``θ_a``.

    Args:
        tm: Model object.
        theta_a: [RUD, FE] [rad].
        theta_a_dot: Wrist rates [rad/s] (default zero).
        base: World pose of both bases (E1 = A1); default identity.
        hold_forearm: Zero base velocity (forearm held).
        theta_e0: Closure guess (elbow-raised branch by continuation if omitted).

    Returns:
        ``(q, v)`` (24, 22).

    Raises:
        ClosureError: if the closure cannot be solved there.
    """
    sol = solve_closure(tm.params, np.asarray(theta_a, float), theta_e0)
    q = tm.q_from(sol.theta_a, sol.theta_e, base)
    v_r = np.zeros(20)
    if theta_a_dot is not None:
        v_r[R_WRIST] = np.asarray(theta_a_dot, float)
    v = project_velocity(tm, q, tm.P @ v_r, hold_forearm)
    return q, v


class MuscleTracking:
    """Muscle input ``u_a(t, state)`` tracking a wrist reference (Eq. 21 with Eq. 29).

    * ``feedforward="reference"`` (the paper's Sec. 6.2 set-up: "PD feedback from the states
      of each simulation, the feedforward from the analytical model"): the feedforward and the
      inertia that scales the PD are evaluated on the reference trajectory (closure solved at
      ``θ_r(t)``, Eq. 16 solved for ``u_a``), so ``u_a = u_ff(t) + M_θθ(t) (-K ε_p - B ε_d)``
      depends on the simulated state only through ``ε``: the same input function drives any
      engine. ``u_ff`` and ``M_θθ`` are tabulated at ``table_rate`` and interpolated by cubic
      splines (they vary on the time scale of the reference: at 100 Hz the interpolation error
      is below 1e-9 N m).
    * ``feedforward="state"``: Eq. 21 evaluated on the measured state
      (:func:`~tawex_pin.dynamics.muscle_input`) at every call (about 1 ms each).

    Args:
        tm: Model object.
        reference: ``r(t) -> (θ_r, θ̇_r, θ̈_r)`` [rad, rad/s, rad/s²].
        K, B: Muscle stiffness and damping of Eq. 29 (default ``params.dynamics.human_*``).
        hold_forearm: Forearm held (the only case the reference feedforward supports).
        feedforward: ``"reference"`` or ``"state"``.
        hold_pose: World pose of the forearm hold.
        table_rate: Sampling rate of the feedforward table [Hz].
    """

    def __init__(self, tm: TawexModel, reference: Callable[[float], tuple[np.ndarray, ...]],
                 K: float | None = None, B: float | None = None, hold_forearm: bool = True,
                 feedforward: str = "reference", hold_pose: pin.SE3 | None = None,
                 table_rate: float = 100.0) -> None:
        if feedforward not in ("reference", "state"):
            raise SimulationError(f"feedforward must be 'reference' or 'state', not "
                                  f"{feedforward!r}")
        if feedforward == "reference" and not hold_forearm:
            raise SimulationError("the reference feedforward needs the forearm held")
        self.tm = tm
        self.reference = reference
        self.K = tm.params.dynamics.human_stiffness if K is None else float(K)
        self.B = tm.params.dynamics.human_damping if B is None else float(B)
        self.hold_forearm = hold_forearm
        self.feedforward = feedforward
        self.hold_pose = hold_pose
        self.table_rate = float(table_rate)
        self._spline: Any = None
        self._t_end = -1.0

    def reference_point(self, t: float, theta_e0: np.ndarray | None = None
                        ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(u_ff (2), M_θθ (2x2), θ_e)`` on the reference at ``t`` (exact, no table)."""
        r, rd, rdd = self.reference(t)
        q, v = initial_state(self.tm, r, rd, self.hold_pose, True, theta_e0)
        cd = coupled_dynamics(self.tm, q, v, hold_forearm=True, hold_pose=self.hold_pose)
        u = inverse_dynamics(self.tm, q, v, rdd, hold_forearm=True, hold_pose=self.hold_pose,
                             coupled=cd)
        return u[:2], cd.M[:2, :2].copy(), q[self.tm.q_exo].copy()

    def prepare(self, t_end: float) -> None:
        """Tabulate the reference terms on ``[0, t_end]`` (called by the simulator)."""
        if self.feedforward != "reference" or t_end <= self._t_end:
            return
        from scipy.interpolate import CubicSpline

        dt = 1.0 / self.table_rate
        times = np.arange(math.ceil(t_end / dt) + 3) * dt
        rows = []
        th = None
        for t in times:
            u, M, th = self.reference_point(float(t), th)
            rows.append(np.r_[u, M.ravel()])
        self._spline = CubicSpline(times, np.array(rows), axis=0)
        self._t_end = float(times[-2])

    def reference_terms(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """``(u_ff (2), M_θθ (2x2))`` at ``t`` from the table (built on demand)."""
        if t > self._t_end or self._spline is None:
            self.prepare(max(t, 1.0))
        x = self._spline(t)
        return x[:2], x[2:].reshape(2, 2)

    def __call__(self, t: float, m: Measurement) -> np.ndarray:
        r, rd, rdd = self.reference(t)
        if self.feedforward == "state":
            ref = MuscleReference(theta=r, theta_dot=rd, theta_ddot=rdd)
            return muscle_input(self.tm, m.q, m.v, ref, self.K, self.B, self.hold_forearm,
                                hold_pose=self.hold_pose)
        u_ff, M = self.reference_terms(t)
        psi = muscle_feedback(m.theta_a - r, m.theta_a_dot - rd, self.K, self.B)
        return u_ff + M @ psi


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
            controller: Controller | None = None, w: Disturbance | None = None
            ) -> SimulationLog:
        """Integrate from ``(q0, v0)``.

        Args:
            q0, v0: Initial state (must close; see :func:`initial_state`).
            u_a: Muscle input ``u_a(t, measurement)`` (2 or 8 entries), sampled per step.
            controller: ``controller(t, measurement) -> u_e`` (2), at the controller rate.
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
        h = 1.0 / cfg.rate
        n = cfg.n_steps
        every = int(cfg.log_every)
        ctrl_every = round(cfg.rate / cfg.controller_rate)
        n_rows = n // every + 1
        nc = self.dynamics.n_closure_rows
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
        bar = None
        if show:
            from tqdm import tqdm

            bar = tqdm(total=n, unit="step", desc="simulate", mininterval=0.5, disable=None)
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
                        if controller is not None:
                            meas = self.measurement(t, q, v)
                            u_e = _check_input("controller output u_e", controller(t, meas),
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
        return self._make_log(Lt, L, Lres, Lrot, LT, LV, row, n, t0, info)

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
             controller: Controller | None = None, w: Disturbance | None = None
             ) -> SimulationLog:
    """One run: ``Simulator(tm, config).run(q0, v0, u_a, controller, w)``."""
    return Simulator(tm, config).run(q0, v0, u_a, controller, w)

