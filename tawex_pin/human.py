"""The human "muscle" input (paper Sec. 3.3, Eq. 20-21 and 29), in one place.

``u_a`` of Eq. 21 cancels the input-free right-hand side of the coupled equation (Eq. 16a) and
imposes the PD feedback ``Ψ_a`` of Eq. 29 on the output error, so that the wrist error
dynamics of Eq. 23 hold. :class:`MuscleTracking` is the time-varying version the simulator and
the MuJoCo twin use (Sec. 6.2: "PD feedback from the states of each simulation, the feedforward
from the analytical model").

Deviation: Eq. 21 is implemented as the exact cancellation of the input-free right-hand side
(Eq. 23 then holds, tested); with the forearm held only the wrist rows are controlled.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pinocchio as pin

from .dynamics.coordinates import (
    A_ORDER,
    _state,
    _vector,
    forearm_input_jacobian,
    reduced_velocity,
)
from .dynamics.error_system import _orientation_error, output_jacobian, output_jacobian_rate
from .dynamics.reduction import coupled_dynamics, initial_state, inverse_dynamics
from .exceptions import DynamicsError, SimulationError
from .model import TawexModel
from .signals import Measurement

__all__ = ["MuscleReference", "MuscleTracking", "muscle_feedback", "muscle_input"]


def muscle_feedback(eps_p: np.ndarray, eps_d: np.ndarray, K: np.ndarray | float,
                    B: np.ndarray | float) -> np.ndarray:
    """``Ψ_a = -K_a ε_a,p - B_a ε_a,d`` (Eq. 29, with ``Ψ_n = 0``).

    Args:
        eps_p: Output error ``y_a - r_h,a`` (Eq. 22).
        eps_d: Output rate error.
        K: Stiffness (scalar or matrix) [1/s²] (authors: 25).
        B: Damping (scalar or matrix) [1/s] (authors: 25).
    """
    eps_p = np.asarray(eps_p, float)
    eps_d = np.asarray(eps_d, float)
    n = eps_p.size
    Km = np.asarray(K, float)
    Bm = np.asarray(B, float)
    Km = Km * np.eye(n) if Km.ndim == 0 else Km
    Bm = Bm * np.eye(n) if Bm.ndim == 0 else Bm
    return -(Km @ eps_p) - Bm @ eps_d


@dataclass(frozen=True)
class MuscleReference:
    """Output reference ``r_h,a`` of Eq. 20 at one instant."""

    theta: np.ndarray
    """Wrist reference ``θ_r,a`` (2) [rad]."""
    theta_dot: np.ndarray
    """Its rate (2) [rad/s]."""
    theta_ddot: np.ndarray
    """Its acceleration (2) [rad/s²]."""
    rho: np.ndarray = field(default_factory=lambda: np.zeros(3))
    """Forearm position reference ``ρ_r,a`` (3) [m] (constant)."""
    quat: np.ndarray = field(default_factory=lambda: np.array([0.0, 0.0, 0.0, 1.0]))
    """Forearm orientation reference ``ξ_r,a`` (x, y, z, w) (constant)."""


def muscle_input(tm: TawexModel, q: np.ndarray, v: np.ndarray, ref: MuscleReference,
                 K: np.ndarray | float | None = None, B: np.ndarray | float | None = None,
                 hold_forearm: bool = False, H_0: np.ndarray | None = None,
                 baumgarte: float | None = None, hold_pose: pin.SE3 | None = None
                 ) -> np.ndarray:
    """The human muscle input ``u_a`` of Eq. 21 with the feedback ``Ψ_a`` of Eq. 29.

    ``u_a = J_u,a⁻ᵀ (M J_h,a⁻¹ (r̈_h - J̇_h,a q̇_a + Ψ_a) - F) + J_u,a⁻ᵀ H_0`` where ``F`` is the
    input-free right-hand side of Eq. 16a (``H_a`` and the exoskeleton's internal forces carried
    through ``Γ``). Then Eq. 23 holds: ``M_y,a ε̇_a,d = M_y,a Ψ_a + J_h,a⁻ᵀ (H_0 + W_aᵀ w +
    Γᵀ J_u,eᵀ u_e)``. With the forearm held only the wrist rows are controlled (the hold takes
    ``δ_a``) and ``u_a[2:] = 0``.

    Args:
        tm: Model object.
        q, v: State (24, 22).
        ref: Output reference (Eq. 20).
        K, B: Muscle stiffness and damping (Eq. 29; default ``params.dynamics.human_*``),
            scalars or 8x8 (2x2 with the forearm held).
        hold_forearm: Forearm held by the third constraint.
        H_0: Uncompensated internal force (8), default 0.
        baumgarte: Stabilisation factor α used in ``F``.
        hold_pose: World pose of the forearm hold.

    Returns:
        ``u_a`` (8) in ``q_a`` order.

    Raises:
        DynamicsError: for a non-finite state or reference, a singular configuration, or a
            non-finite result.
    """
    K = tm.params.dynamics.human_stiffness if K is None else K
    B = tm.params.dynamics.human_damping if B is None else B
    q, v = _state(tm, q, v)
    for name, x, n in (("ref.theta", ref.theta, 2), ("ref.theta_dot", ref.theta_dot, 2),
                       ("ref.theta_ddot", ref.theta_ddot, 2), ("ref.rho", ref.rho, 3),
                       ("ref.quat", ref.quat, 4)):
        _vector(name, x, n)
    v_r = reduced_velocity(tm, v)
    qd_a = v_r[A_ORDER]
    theta = tm.theta_a_of(q)
    cd = coupled_dynamics(tm, q, v, None, None, None, hold_forearm, baumgarte, True, hold_pose)
    H0 = np.zeros(8) if H_0 is None else np.asarray(H_0, float)
    if hold_forearm:
        psi = muscle_feedback(theta - ref.theta, qd_a[:2] - ref.theta_dot, K, B)
        u = np.zeros(8)
        u[:2] = (cd.M[:2, :2] @ (ref.theta_ddot + psi) + cd.M[:2, 2:] @ cd.qdd_a[2:]
                 - cd.rhs[:2] + H0[:2])
        if not np.all(np.isfinite(u)):
            raise DynamicsError("non-finite muscle input (check K, B and H_0)")
        return u
    base = pin.XYZQUATToSE3(q[tm.q_forearm])
    quat = q[tm.q_forearm][3:]
    J_h = output_jacobian(base.rotation, quat, ref.quat)
    y = np.r_[theta, base.translation, _orientation_error(quat, ref.quat)[:3]]
    r = np.r_[ref.theta, ref.rho, 0.0, 0.0, 0.0]
    yd = J_h @ qd_a
    rd = np.r_[ref.theta_dot, np.zeros(6)]
    rdd = np.r_[ref.theta_ddot, np.zeros(6)]
    psi = muscle_feedback(y - r, yd - rd, K, B)
    ydd = rdd - output_jacobian_rate(base.rotation, quat, ref.quat, qd_a) + psi
    u = cd.M @ np.linalg.solve(J_h, ydd) - cd.rhs + H0
    u = np.linalg.solve(forearm_input_jacobian().T, u)
    if not np.all(np.isfinite(u)):
        raise DynamicsError("non-finite muscle input (check K, B and H_0)")
    return u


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
