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

import dataclasses
import hashlib
import math
import pickle
import threading
from collections import OrderedDict
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pinocchio as pin

from .checks import outside_range
from .dynamics.coordinates import (
    A_ORDER,
    _state,
    _vector,
    forearm_input_jacobian,
    reduced_velocity,
)
from .dynamics.engine import ConstrainedDynamics
from .dynamics.error_system import _orientation_error, output_jacobian, output_jacobian_rate
from .dynamics.reduction import (
    _alpha,
    closed_state,
    coupled_dynamics,
    initial_state,
    inverse_dynamics,
)
from .exceptions import DynamicsError, SimulationError
from .kinematics.closed_form import StackedExo, StackedWrist, closure_batch, has_closed_form
from .kinematics.closure import closure_residual, wrap_angles
from .kinematics.exo import SINGULAR_RATIO
from .model import TawexModel
from .signals import Measurement

__all__ = ["FEEDFORWARD_CACHE_SIZE", "MUSCLE_ROUTES", "MuscleReference", "MuscleTracking",
           "clear_feedforward_cache", "model_fingerprint", "muscle_feedback", "muscle_input"]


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
    if Km.ndim == 0 and Bm.ndim == 0:  # (K I) ε = K ε
        return -(Km * eps_p) - Bm * eps_d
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


#: The routes of :func:`muscle_input`.
MUSCLE_ROUTES = ("engine", "reduction")


def _engine_for(tm: TawexModel, engine: ConstrainedDynamics | None, hold_forearm: bool,
                baumgarte: float | None, hold_pose: pin.SE3 | None) -> ConstrainedDynamics:
    """``engine``, checked against the call's constraint set, or a new one."""
    if engine is None:
        return ConstrainedDynamics(tm, hold_forearm, baumgarte, "auto", hold_pose)
    if engine.tm is not tm or engine.hold_forearm != hold_forearm:
        raise DynamicsError(f"engine built for another model or hold_forearm="
                            f"{engine.hold_forearm} (the call has {hold_forearm})")
    alpha = _alpha(tm, baumgarte)
    if engine.alpha != alpha:
        raise DynamicsError(f"engine Baumgarte factor {engine.alpha} != {alpha} of the call")
    same_pose = (engine.hold_pose is hold_pose or (
        engine.hold_pose is not None and hold_pose is not None
        and np.array_equal(engine.hold_pose.homogeneous, hold_pose.homogeneous)))
    if not same_pose:
        raise DynamicsError("engine built for another hold_pose than the call's")
    return engine


_B_ROWS: dict[bytes, np.ndarray] = {}
"""The input directions ``B_r`` (20 x m) of :func:`_input_response` by their ``q_a`` rows
(constant: built once, read-only)."""


def _input_response(eng: ConstrainedDynamics, q: np.ndarray, v: np.ndarray, v_r: np.ndarray,
                    cols: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(q̈_a(0) (8), A (8 x m))`` with ``q̈_a(u) = q̈_a(0) + A u`` for a muscle input ``u``
    on the ``q_a`` rows ``cols`` (damping on, as in the reduction route)."""
    if not eng.exo_jacobian_regular(q, SINGULAR_RATIO):  # the cheap proof, else the SVD
        rc = eng.exo_jacobian_rcond(q)
        if not rc >= SINGULAR_RATIO:
            raise DynamicsError(f"singular configuration: exo Jacobian sigma_min/sigma_max = "
                                f"{rc:.3g}")
    B_r = _B_ROWS.get(cols.tobytes())
    if B_r is None:
        B_r = np.zeros((20, cols.size))
        B_r[A_ORDER[cols], np.arange(cols.size)] = 1.0
        B_r.flags.writeable = False
        _B_ROWS[cols.tobytes()] = B_r
    a, X = eng.input_response(q, v, -(eng.tm.damping_reduced * v_r), B_r)
    return (eng.P_pinv @ a)[A_ORDER], (eng.P_pinv @ X)[A_ORDER]


def muscle_input(tm: TawexModel, q: np.ndarray, v: np.ndarray, ref: MuscleReference,
                 K: np.ndarray | float | None = None, B: np.ndarray | float | None = None,
                 hold_forearm: bool = False, H_0: np.ndarray | None = None,
                 baumgarte: float | None = None, hold_pose: pin.SE3 | None = None,
                 route: str = "engine", engine: ConstrainedDynamics | None = None
                 ) -> np.ndarray:
    """The human muscle input ``u_a`` of Eq. 21 with the feedback ``Ψ_a`` of Eq. 29.

    ``u_a = J_u,a⁻ᵀ (M J_h,a⁻¹ (r̈_h - J̇_h,a q̇_a + Ψ_a) - F) + J_u,a⁻ᵀ H_0`` where ``F`` is the
    input-free right-hand side of Eq. 16a (``H_a`` and the exoskeleton's internal forces carried
    through ``Γ``). Then Eq. 23 holds: ``M_y,a ε̇_a,d = M_y,a Ψ_a + J_h,a⁻ᵀ (H_0 + W_aᵀ w +
    Γᵀ J_u,eᵀ u_e)``. With the forearm held only the wrist rows are controlled (the hold takes
    ``δ_a``) and ``u_a[2:] = 0``.

    Two routes to ``M`` and ``F``, equal to round-off (tested to 1e-9 relative):

    * ``"reduction"``: the paper's reduction (:func:`~tawex_pin.dynamics.coupled_dynamics`,
      Eq. 12-16), the reference.
    * ``"engine"`` (default, about 15x faster): the constrained dynamics are affine in the
      input, ``q̈_a(u) = q̈_a(0) + A u`` with ``A = M⁻¹ J_u,aᵀ`` (Eq. 16a), so one evaluation of
      the simulator's engine (:class:`~tawex_pin.dynamics.ConstrainedDynamics`, the same
      Baumgarte factor and damping) and one solve with its factorised KKT matrix
      (:meth:`~tawex_pin.dynamics.ConstrainedDynamics.input_response`) give
      ``M x - F = A⁻¹ (x - q̈_a(0))`` (``x = J_h,a⁻¹ ÿ``; with the forearm held the wrist rows
      of the same identity, ``δ̈_a`` fixed by the hold). Singular configurations are detected
      by the engine's measure (the exo Jacobian's ``σ_min/σ_max`` below
      :data:`~tawex_pin.kinematics.exo.SINGULAR_RATIO`) rather than by ``J_λ,e``'s.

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
        route: ``"engine"`` or ``"reduction"`` (see above).
        engine: For ``route="engine"``: an engine built with the same ``hold_forearm``,
            ``baumgarte`` and ``hold_pose`` (reused across calls; a new one is built if
            omitted). Not thread-safe, like the engine.

    Returns:
        ``u_a`` (8) in ``q_a`` order.

    Raises:
        DynamicsError: for a non-finite state or reference, a singular configuration, a
            non-finite result, an unknown route or an engine built for other constraints.
    """
    if route not in MUSCLE_ROUTES:
        raise DynamicsError(f"route must be one of {MUSCLE_ROUTES}, not {route!r}")
    K = tm.params.dynamics.human_stiffness if K is None else K
    B = tm.params.dynamics.human_damping if B is None else B
    q, v = _state(tm, q, v)
    for name, x, n in (("ref.theta", ref.theta, 2), ("ref.theta_dot", ref.theta_dot, 2),
                       ("ref.theta_ddot", ref.theta_ddot, 2), ("ref.rho", ref.rho, 3),
                       ("ref.quat", ref.quat, 4)):
        _vector(name, x, n)
    eng = None
    if route == "engine":
        eng = _engine_for(tm, engine, hold_forearm, baumgarte, hold_pose)
        v_r = eng.P_pinv @ v
    else:
        v_r = reduced_velocity(tm, v)
    qd_a = v_r[A_ORDER]
    theta = tm.theta_a_of(q)
    H0 = np.zeros(8) if H_0 is None else np.asarray(H_0, float)
    if hold_forearm:
        psi = muscle_feedback(theta - ref.theta, qd_a[:2] - ref.theta_dot, K, B)
        u = np.zeros(8)
        if eng is not None:
            qdd0, A = _input_response(eng, q, v, v_r, _WRIST_ROWS)
            u[:2] = np.linalg.solve(A[:2], ref.theta_ddot + psi - qdd0[:2]) + H0[:2]
        else:
            cd = coupled_dynamics(tm, q, v, None, None, None, hold_forearm, baumgarte, True,
                                  hold_pose)
            u[:2] = (cd.M[:2, :2] @ (ref.theta_ddot + psi) + cd.M[:2, 2:] @ cd.qdd_a[2:]
                     - cd.rhs[:2] + H0[:2])
        if not np.all(np.isfinite(u)):
            raise DynamicsError("non-finite muscle input (check K, B and H_0)")
        return u
    if eng is not None:
        J_h, eps_p, yd, Jd_qd = _output_terms(q[tm.q_forearm], ref.quat, qd_a)
        eps_p[:2] = theta - ref.theta
        eps_p[2:5] -= ref.rho
        eps_d = yd
        eps_d[:2] -= ref.theta_dot
        psi = muscle_feedback(eps_p, eps_d, K, B)
        ydd = psi - Jd_qd
        ydd[:2] += ref.theta_ddot
        qdd0, A = _input_response(eng, q, v, v_r, _ALL_ROWS)
        # J_u,a = I_8: the engine's input is the generalised force itself (Asm. 2)
        u = np.linalg.solve(A, np.linalg.solve(J_h, ydd) - qdd0) + H0  # = M x - F + H_0
    else:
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
        cd = coupled_dynamics(tm, q, v, None, None, None, hold_forearm, baumgarte, True,
                              hold_pose)
        u = cd.M @ np.linalg.solve(J_h, ydd) - cd.rhs + H0
        u = np.linalg.solve(forearm_input_jacobian().T, u)
    if not np.all(np.isfinite(u)):
        raise DynamicsError("non-finite muscle input (check K, B and H_0)")
    return u


_REF_ROTATIONS: dict[bytes, np.ndarray] = {}
"""Rotation matrices of the reference orientations :func:`_output_terms` saw, by the
quaternion's bytes (a few kept)."""


def _output_terms(x_a: np.ndarray, quat_r: np.ndarray, qd_a: np.ndarray
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The output terms of Eq. 17-19 in one pass, as
    :func:`~tawex_pin.dynamics.output_jacobian` and
    :func:`~tawex_pin.dynamics.output_jacobian_rate` (the reference route's functions, equal
    to round-off; tested through :func:`muscle_input`'s two routes).

    Args:
        x_a: Forearm free-flyer coordinates (position, quaternion x, y, z, w).
        quat_r: Constant reference orientation (x, y, z, w).
        qd_a: ``q̇_a`` (8).

    Returns:
        ``(J_h,a (8x8), y (8) with the θ_a rows zero, J_h,a q̇_a (8), J̇_h,a q̇_a (8))``.
    """
    M_a = pin.XYZQUATToSE3(x_a)
    R_a = M_a.rotation
    qr = np.asarray(quat_r, float)
    R_r = _REF_ROTATIONS.get(qr.tobytes())
    if R_r is None:  # (a constant reference: one conversion, kept read-only)
        R_r = pin.Quaternion(qr).toRotationMatrix()
        R_r.flags.writeable = False
        if len(_REF_ROTATIONS) >= 16:
            _REF_ROTATIONS.clear()
        _REF_ROTATIONS[qr.tobytes()] = R_r
    ax, ay, az, aw = x_a[3:].tolist()
    bx, by, bz, bw = (-quat_r[0], -quat_r[1], -quat_r[2], quat_r[3])  # conjugate
    # e = ξ_a ξ̄_r (Hamilton product, vector part first)
    ex = aw * bx + bw * ax + (ay * bz - az * by)
    ey = aw * by + bw * ay + (az * bx - ax * bz)
    ez = aw * bz + bw * az + (ax * by - ay * bx)
    ew = aw * bw - (ax * bx + ay * by + az * bz)
    J = np.zeros((8, 8))
    J[0, 0] = J[1, 1] = 1.0
    J[2:5, 2:5] = R_a
    J[5:, 5:] = np.array(((0.5 * ew, -0.5 * ez, 0.5 * ey), (0.5 * ez, 0.5 * ew, -0.5 * ex),
                          (-0.5 * ey, 0.5 * ex, 0.5 * ew))) @ R_r
    y = np.zeros(8)
    y[2:5] = M_a.translation
    y[5:] = (ex, ey, ez)
    vx, vy, vz, wx, wy, wz = qd_a[2:].tolist()
    ux, uy, uz = (R_r @ qd_a[5:]).tolist()
    # ė = ½ e (0, u): vector ½ (e_w u + e_v × u), scalar -½ e_v·u
    dx = 0.5 * (ew * ux + (ey * uz - ez * uy))
    dy = 0.5 * (ew * uy + (ez * ux - ex * uz))
    dz = 0.5 * (ew * uz + (ex * uy - ey * ux))
    dw = -0.5 * (ex * ux + ey * uy + ez * uz)
    rate = np.zeros(8)
    rate[2:5] = R_a @ np.array((wy * vz - wz * vy, wz * vx - wx * vz, wx * vy - wy * vx))
    rate[5:] = (0.5 * (dw * ux + (dy * uz - dz * uy)), 0.5 * (dw * uy + (dz * ux - dx * uz)),
                0.5 * (dw * uz + (dx * uy - dy * ux)))
    return J, y, J @ qd_a, rate


def model_fingerprint(tm: TawexModel) -> str:
    """sha256 of what the reference feedforward of :class:`MuscleTracking` reads from the
    model object: the parameters (less their name, a label no computation reads, so ``paper``
    and ``paper`` with ``wrist.c_a`` overridden by its own value agree), the Pinocchio model
    (its serialisation: joints, placements, inertias, limits), the closure constraints
    (joints, placements, type), ``S``, ``P`` and the reduced damping. Computed on each call
    (about 1 ms), so a model changed in place gets another fingerprint."""
    h = hashlib.sha256(pickle.dumps(dataclasses.replace(tm.params, name="")))
    h.update(tm.model.saveToString().encode())
    for name in sorted(tm.constraint_models):
        c = tm.constraint_models[name]
        h.update(f"{name}:{c.joint1_id}:{c.joint2_id}:{c.type}:{c.reference_frame}".encode())
        h.update(np.asarray(c.joint1_placement.homogeneous, float).tobytes())
        h.update(np.asarray(c.joint2_placement.homogeneous, float).tobytes())
    for a in (tm.S, tm.P, tm.damping_reduced):
        h.update(np.ascontiguousarray(a, float).tobytes())
    return h.hexdigest()


@dataclass(frozen=True)
class _TableRows:
    samples: np.ndarray
    """``(θ_r, θ̇_r, θ̈_r)`` on the grid (n, 6) [rad, rad/s, rad/s²]."""
    rows: np.ndarray
    """``(u_ff (2) [N m], M_θθ.ravel() (4) [kg m²])`` on the grid (n, 6)."""
    theta_e: np.ndarray | None
    """``θ_e`` of the last row (the start of the next) [rad]."""


#: Entries of the in-process cache of feedforward tables (:meth:`MuscleTracking.prepare`).
FEEDFORWARD_CACHE_SIZE = 16
_feedforward_cache: OrderedDict[tuple[str, bytes, float], _TableRows] = OrderedDict()
_cache_lock = threading.Lock()


def clear_feedforward_cache() -> None:
    """Forget every feedforward table :meth:`MuscleTracking.prepare` has cached."""
    with _cache_lock:
        _feedforward_cache.clear()


_WRIST_ROWS = np.arange(2)
_ALL_ROWS = np.arange(8)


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
      (:func:`muscle_input`) at every call, by ``route`` (``"engine"``: about 0.1 ms each
      with an engine kept for the object's life; ``"reduction"``: the paper's reduction,
      about 2 ms).

    Args:
        tm: Model object.
        reference: ``r(t) -> (θ_r, θ̇_r, θ̈_r)`` [rad, rad/s, rad/s²].
        K, B: Muscle stiffness and damping of Eq. 29 (default ``params.dynamics.human_*``).
        hold_forearm: Forearm held (the only case the reference feedforward supports).
        feedforward: ``"reference"`` or ``"state"``.
        hold_pose: World pose of the forearm hold.
        table_rate: Sampling rate of the feedforward table [Hz].
        route: Route of :func:`muscle_input` for ``feedforward="state"``.

    With ``feedforward="state"`` and ``route="engine"`` the object keeps one engine (built on
    the first call), so, like the engine, it is not thread-safe: one object per run.
    """

    def __init__(self, tm: TawexModel, reference: Callable[[float], tuple[np.ndarray, ...]],
                 K: float | None = None, B: float | None = None, hold_forearm: bool = True,
                 feedforward: str = "reference", hold_pose: pin.SE3 | None = None,
                 table_rate: float = 100.0, route: str = "engine") -> None:
        if route not in MUSCLE_ROUTES:
            raise SimulationError(f"route must be one of {MUSCLE_ROUTES}, not {route!r}")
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
        self.route = route
        self._spline: Any = None
        self._t_end = -1.0
        self._engine: ConstrainedDynamics | None = None

    def reference_point(self, t: float, theta_e0: np.ndarray | None = None
                        ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(u_ff (2), M_θθ (2x2), θ_e)`` on the reference at ``t`` (exact, no table)."""
        r, rd, rdd = self.reference(t)
        q, v = initial_state(self.tm, r, rd, self.hold_pose, True, theta_e0)
        return self._terms(q, v, rdd)

    def _closed_point(self, t: float, theta_e: np.ndarray
                      ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """:meth:`reference_point` ``(t, theta_e)`` for a ``θ_e`` that
        :func:`~tawex_pin.kinematics.solve_closure` returns as it is (see
        :meth:`_closure_guesses`): :func:`~tawex_pin.dynamics.reduction.closed_state`, so the
        same numbers without the closure's Newton set-up and checks."""
        r, rd, rdd = self.reference(t)
        q, v = closed_state(self.tm, r, theta_e, rd, self.hold_pose, True)
        return self._terms(q, v, rdd)

    def _terms(self, q: np.ndarray, v: np.ndarray, rdd: np.ndarray
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(u_ff, M_θθ, θ_e)`` at the closed reference state ``(q, v)``."""
        cd = coupled_dynamics(self.tm, q, v, hold_forearm=True, hold_pose=self.hold_pose)
        u = inverse_dynamics(self.tm, q, v, rdd, hold_forearm=True, hold_pose=self.hold_pose,
                             coupled=cd)
        return u[:2], cd.M[:2, :2].copy(), q[self.tm.q_exo].copy()

    def prepare(self, t_end: float) -> None:
        """Tabulate the reference terms on ``[0, t_end]`` (called by the simulator).

        The rows are :meth:`reference_point` on the grid ``k / table_rate``, each solved from
        its closed-form ``θ_e`` (:func:`~tawex_pin.kinematics.closure_batch`, all rows at
        once: the closure's Newton then stops at once, the closed form closes to ~1e-15) or,
        where the exoskeleton has no closed form or it fails at a row, from the previous
        row's ``θ_e`` (the Newton of :func:`~tawex_pin.kinematics.solve_closure` either way;
        a row whose closed-form ``θ_e`` passes the closure's tests with margins skips the call
        and takes the numbers it would return, :meth:`_closure_guesses`). They are taken from
        the in-process cache of tabulated rows (:data:`FEEDFORWARD_CACHE_SIZE` entries,
        :func:`clear_feedforward_cache`) when an entry has the same model content
        (:func:`model_fingerprint`), hold pose and table rate and the reference gives bitwise
        the same ``(θ_r, θ̇_r, θ̈_r)`` on the grid: a longer entry serves its first rows, a
        shorter one is extended from its last row. Either way the rows
        are bitwise the ones computed afresh (tested), so the spline is too.
        """
        if self.feedforward != "reference" or t_end <= self._t_end:
            return
        from scipy.interpolate import CubicSpline

        dt = 1.0 / self.table_rate
        times = np.arange(math.ceil(t_end / dt) + 3) * dt
        self._spline = CubicSpline(times, self._table_rows(times), axis=0)
        self._t_end = float(times[-2])

    def _table_rows(self, times: np.ndarray) -> np.ndarray:
        """The rows ``(u_ff, M_θθ.ravel())`` on ``times`` (cached, see :meth:`prepare`)."""
        n = times.size
        samples = np.array([np.concatenate([np.asarray(x, float).ravel()
                                            for x in self.reference(float(t))])
                            for t in times])
        pose = b"" if self.hold_pose is None else np.asarray(
            self.hold_pose.homogeneous, float).tobytes()
        key = (model_fingerprint(self.tm), pose, self.table_rate)
        with _cache_lock:
            entry = _feedforward_cache.get(key)
        rows: list[np.ndarray] = []
        th = None
        if entry is not None:
            m = min(n, entry.samples.shape[0])
            if np.array_equal(entry.samples[:m], samples[:m]):
                if m == n:
                    with _cache_lock:
                        _feedforward_cache.move_to_end(key)
                    return entry.rows[:n].copy()
                rows, th = list(entry.rows), entry.theta_e
        for t, (guess, closed) in zip(times[len(rows):],
                                      self._closure_guesses(samples[len(rows):, :2]),
                                      strict=True):
            if guess is not None and closed:  # solve_closure would return it as it is
                u, M, th = self._closed_point(float(t), guess)
            else:
                u, M, th = self.reference_point(float(t), th if guess is None else guess)
            rows.append(np.r_[u, M.ravel()])
        table = np.array(rows)
        with _cache_lock:
            _feedforward_cache[key] = _TableRows(samples, table, th)
            _feedforward_cache.move_to_end(key)
            while len(_feedforward_cache) > FEEDFORWARD_CACHE_SIZE:
                _feedforward_cache.popitem(last=False)
        return table.copy()

    def _closure_guesses(self, theta_r: np.ndarray) -> list[tuple[np.ndarray | None, bool]]:
        """``(θ_e, closed)`` at each ``θ_r`` (n, 2): the closed-form ``θ_e`` (None where
        there is none: no closed form for the exoskeleton, or not valid there), and whether
        :func:`~tawex_pin.kinematics.solve_closure` from it returns it as it is (wrapped).

        One batched call for the table (~5 µs a row) instead of a Newton solve from the
        previous row (~0.7 ms a row, to a residual of up to 1e-12); a row's guess does not
        depend on the other rows (the batch is element-wise: a table extended from a cached
        entry has the rows of one made at once, tested). ``closed`` holds with margins on
        each of the closure's tests, so the single-point numbers cannot decide otherwise:
        residual <= 1e-13 (its Newton stops at 1e-12 before a step), ``σ_min/σ_max`` at
        least 10 x its bound, the joints 1e-9 rad inside their limits and ``θ_r`` inside
        the examined range (no warning to give)."""
        params = self.tm.params
        n = theta_r.shape[0]
        if n == 0 or not has_closed_form(params.exo):
            return [(None, False)] * n
        ex, wr = StackedExo.from_params([params.exo]), StackedWrist.from_params([params.wrist])
        b = closure_batch(ex, wr, theta_r)
        th, valid = b.theta_e[0], b.valid[0]
        ok = valid & closure_batch(ex, wr, theta_r, 10.0 * SINGULAR_RATIO).valid[0]
        th_w = wrap_angles(np.where(valid[:, None], th, 0.0))
        lo, hi = params.exo.joint_lower, params.exo.joint_upper
        ok &= np.all((th_w > lo + 1e-9) & (th_w < hi - 1e-9), axis=1)
        ok[ok] &= closure_residual(params, theta_r[ok], th[ok]) <= 1e-13
        w = params.wrist
        out: list[tuple[np.ndarray | None, bool]] = []
        for k in range(n):
            if ok[k] and outside_range(theta_r[k], w.rud_range, w.fe_range) is None:
                out.append((th_w[k], True))
            else:
                out.append((th[k] if valid[k] else None, False))
        return out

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
            if self.route == "engine" and self._engine is None:
                self._engine = ConstrainedDynamics(self.tm, self.hold_forearm, None, "auto",
                                                   self.hold_pose)
            return muscle_input(self.tm, m.q, m.v, ref, self.K, self.B, self.hold_forearm,
                                hold_pose=self.hold_pose, route=self.route,
                                engine=self._engine)
        u_ff, M = self.reference_terms(t)
        psi = muscle_feedback(m.theta_a - r, m.theta_a_dot - rd, self.K, self.B)
        return u_ff + M @ psi
