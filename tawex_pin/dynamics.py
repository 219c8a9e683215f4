"""Closed-loop dynamics of the forearm-TAWEx assembly (paper Sec. 3.2-3.3, Eq. 6-30).

Two routes to the same accelerations, checked against each other in the tests:

* **Pinocchio** (:class:`ConstrainedDynamics`, the simulator's engine). The wrist coupling
  ``q_w = S θ_a`` (Eq. 33) is a constant linear holonomic constraint ``Nᵀ q_w = 0`` (``N`` spans
  the null space of ``Sᵀ``). For ``c_a`` strictly inside (0, 1) it is solved with Pinocchio's KKT
  solver ``pin.forwardDynamics`` on the stacked Jacobian [closures (6D LOCAL) ; coupling rows].
  For ``c_a`` ∈ {0, 1} two rows of ``S`` vanish, the two unused wrist joints are locked at 0 with
  ``pin.buildReducedModel`` and ``pin.constraintDynamics`` solves the closures directly.
* **The paper's reduced formulation** (:func:`coupled_dynamics`): subsystem matrices from CRBA
  and RNEA (Eq. 6-8), constraint Jacobians in the paper's block form (Eq. 9-11), the velocity
  map (Eq. 12-14), the constraint force (Eq. 15) and the coupled equation in ``q_a`` (Eq. 16),
  with the forearm floating or held by the third constraint (world to A1).

Coordinates. Reduced velocities ``v_r = [δ̇_a (6), θ̇_a (2), δ̇_e (6), θ̇_e (6)]`` with the full
Pinocchio velocity ``v = P v_r`` (:attr:`~tawex_pin.model.TawexModel.P`). The paper orders the
subsystem coordinates ``q_a = [θ_a; δ_a]`` (8) and ``q_e = [θ_e; δ_e]`` (12); every matrix
returned here in ``a``/``e`` blocks uses the paper order (:data:`A_ORDER`, :data:`E_ORDER`
index ``v_r``). ``δ̇`` is Pinocchio's LOCAL free-flyer velocity ``[v; ω]`` in the base frame (the
paper's ``ρ̇`` is in G: a rotation apart). Generalised forces on ``δ_a`` are LOCAL wrenches
``[f; τ]`` in A1, so ``J_u,a = W_a = I_8`` (Asm. 2). SI units throughout.

Constraint rows. Pinocchio's fixture rows are the LOCAL relative twists ``v_A1 - X_1 v_E1`` (in
A1) and ``v_A2 - X_2 v_E2`` (in A2). The paper's rows (Eq. 10-11) are those with the second
made relative to the bases: ``row_2 - Ad_{A2,A1} row_1``. This row operation ``T`` is exact at
every configuration and gives exactly the zero blocks of Eq. 11; forces map as
``λ_pin = Tᵀ λ``. The acceleration-level constraint is ``J_λ q̈ + κ = 0`` with
``κ = T γ`` and ``γ`` Pinocchio's drift ``J̇ v`` plus Baumgarte terms ``2α J v + α² e``
(``e = -log6(c1Mc2)``), i.e. the ``J̇_λ,a q̇_a - J̇_λ,e J_λ,e⁻¹ J_λ,a q̇_a`` of Eq. 14-16 on
velocity-consistent states, stabilised as in the authors' code (α = 100 1/s).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from .checks import finite_vector
from .exceptions import DynamicsError, ModelError
from .model import R_EXO, R_EXO_BASE, R_FOREARM, R_WRIST, TawexModel
from .rotations import hat, quat_conjugate, quat_multiply
from .urdf import WRIST_JOINT_NAMES

__all__ = [
    "A_ORDER",
    "E_ORDER",
    "ConstrainedDynamics",
    "ConstraintJacobians",
    "ConstraintTerms",
    "CoupledDynamics",
    "MuscleReference",
    "SubsystemDynamics",
    "WristErrorSystem",
    "constraint_force",
    "constraint_jacobians",
    "constraint_terms",
    "coupled_dynamics",
    "coupled_forces",
    "coupled_inertia",
    "coupling_null_space",
    "disturbance_jacobian",
    "disturbance_path",
    "energy",
    "exo_acceleration",
    "exo_input_jacobian",
    "forearm_input_jacobian",
    "full_velocity",
    "generalized_forces",
    "inverse_dynamics",
    "muscle_feedback",
    "muscle_input",
    "output_inertia",
    "output_jacobian",
    "output_jacobian_rate",
    "project_velocity",
    "reduced_velocity",
    "subsystem_dynamics",
    "velocity_map",
    "wrist_error_inertia",
    "wrist_error_system",
    "wrist_input_jacobian",
]

#: Indices into ``v_r`` of the paper's ``q_a = [θ_a (2); δ_a (6)]``.
A_ORDER = np.r_[np.arange(R_WRIST.start, R_WRIST.stop), np.arange(R_FOREARM.start,
                                                                    R_FOREARM.stop)]
#: Indices into ``v_r`` of the paper's ``q_e = [θ_e (6); δ_e (6)]``.
E_ORDER = np.r_[np.arange(R_EXO.start, R_EXO.stop), np.arange(R_EXO_BASE.start,
                                                                R_EXO_BASE.stop)]

SINGULAR_RCOND = 1e-10
"""Reciprocal condition number of ``J_λ,e`` (or the KKT Schur complement) below which a
configuration counts as singular."""


# ============================================================================================
# Velocities, inputs and the constraint set
# ============================================================================================


def _vector(name: str, x: object, n: int) -> np.ndarray:
    """``x`` as ``n`` finite floats, or :class:`DynamicsError` naming it."""
    return finite_vector(name, x, n, DynamicsError)


def _state(tm: TawexModel, q: object, v: object | None) -> tuple[np.ndarray, np.ndarray]:
    """Checked ``(q (24), v (22))``; ``v = None`` is zero."""
    qa = _vector("q", q, tm.model.nq)
    va = np.zeros(tm.model.nv) if v is None else _vector("v", v, tm.model.nv)
    return qa, va


def reduced_velocity(tm: TawexModel, v: np.ndarray) -> np.ndarray:
    """Reduced velocity ``v_r`` (20) from the full one (22): least squares of ``v = P v_r``."""
    return np.linalg.lstsq(tm.P, np.asarray(v, float), rcond=None)[0]


def full_velocity(tm: TawexModel, v_r: np.ndarray) -> np.ndarray:
    """Full velocity ``P v_r`` (22) from the reduced one (20)."""
    return tm.P @ np.asarray(v_r, float)


def coupling_null_space(S: np.ndarray) -> np.ndarray:
    """Orthonormal 4x2 basis ``N`` of the null space of ``Sᵀ``: the coupling is ``Nᵀ q_w = 0``.

    Args:
        S: The 4x2 wrist coupling of Eq. 33 (rank 2).
    """
    U, _, _ = np.linalg.svd(np.asarray(S, float))
    return U[:, 2:]


def generalized_forces(tm: TawexModel, u_a: np.ndarray | None = None,
                       u_e: np.ndarray | None = None, w: np.ndarray | None = None
                       ) -> np.ndarray:
    """Reduced generalised force ``τ_r`` (20) of the inputs: ``J_u,aᵀ u_a + W_aᵀ w + J_u,eᵀ u_e``.

    Args:
        tm: Model object.
        u_a: Muscle input, 8 in paper order ``[θ_a (2); δ_a (6)]`` or 2 (wrist only) [N m, N].
        u_e: Actuator torques on exo joints 1, 2 (2) [N m].
        w: Disturbance, 8 or 2 like ``u_a``.
    """
    tau = np.zeros(20)
    for x in (u_a, w):
        if x is None:
            continue
        x = np.asarray(x, float)
        if x.shape == (2,):
            tau[R_WRIST] += x
        elif x.shape == (8,):
            tau[A_ORDER] += x
        else:
            raise DynamicsError(f"u_a / w must have 2 or 8 entries, got shape {x.shape}")
    if u_e is not None:
        u_e = np.asarray(u_e, float)
        if u_e.shape != (2,):
            raise DynamicsError(f"u_e must have 2 entries, got shape {u_e.shape}")
        tau[R_EXO.start:R_EXO.start + 2] += u_e
    return tau


def exo_input_jacobian() -> np.ndarray:
    """``J_u,e = [I_2 0_{2x10}]`` (Eq. 8): ``u_e`` drives exo joints 1 and 2 (``q_e`` order)."""
    J = np.zeros((2, 12))
    J[:, :2] = np.eye(2)
    return J


def forearm_input_jacobian() -> np.ndarray:
    """``J_u,a = I_8`` (Eq. 6a): the muscle input is a generalised force on ``q_a`` (Asm. 2)."""
    return np.eye(8)


def disturbance_jacobian() -> np.ndarray:
    """``W_a = I_8`` (Eq. 6a): the disturbance is a generalised force on ``q_a``."""
    return np.eye(8)


def _alpha(tm: TawexModel, baumgarte: float | None) -> float:
    a = tm.params.dynamics.baumgarte if baumgarte is None else float(baumgarte)
    if not (math.isfinite(a) and a >= 0):
        raise DynamicsError(f"Baumgarte factor must be finite and >= 0, got {a}")
    return a


def _drift(pdata: pin.Data, cms: Sequence[pin.RigidConstraintModel],
           cds: Sequence[pin.RigidConstraintData], J: np.ndarray, v: np.ndarray, alpha: float,
           out: np.ndarray) -> None:
    """Stabilised drift ``γ`` of 6D LOCAL welds into ``out`` (``J a + γ = 0``).

    Needs ``pdata.v``/``pdata.a`` from a forward pass with zero joint acceleration and
    ``cm.calc`` done. Per weld (frames c1, c2, ``X = Ad(c1Mc2)``): the relative acceleration is
    ``a_1 - X a_2 + v_1 × (X v_2)``; its ``q̈ = 0`` part is the drift, plus ``2α J v + α² e``.
    """
    Jv = J[:out.size] @ v
    k = 0
    for cm, cd in zip(cms, cds, strict=True):
        j1 = cm.joint1_id
        Y = cd.c1Mc2 * cm.joint2_placement.inverse()  # joint-2 frame -> c1
        acc = -Y.act(pdata.a[cm.joint2_id])
        if j1 != 0:  # the world has no velocity
            p1 = cm.joint1_placement
            acc = acc + p1.actInv(pdata.a[j1]) + p1.actInv(pdata.v[j1]).cross(
                Y.act(pdata.v[cm.joint2_id]))
        out[k:k + 6] = (acc.vector + 2.0 * alpha * Jv[k:k + 6]
                        - alpha**2 * pin.log6(cd.c1Mc2).vector)
        k += 6


@dataclass(frozen=True)
class ConstraintTerms:
    """Pinocchio's closure rows at one state: ``J a + γ = 0`` (LOCAL 6D welds)."""

    names: tuple[str, ...]
    """Constraint names, 6 rows each (fixture_base, fixture_end[, forearm_hold])."""
    J: np.ndarray
    """``(6 n, 22)`` constraint Jacobian on the full velocity."""
    gamma: np.ndarray
    """``(6 n,)`` drift ``J̇ v`` plus the Baumgarte terms ``2α J v + α² e`` [m/s², rad/s²]."""
    error: np.ndarray
    """``(6 n,)`` placement errors ``e = -log6(c1Mc2)`` [m, rad]."""
    Ad_A2_A1: np.ndarray = field(repr=False)
    """6x6 twist transform from the A1 constraint frame to the A2 one."""

    @property
    def residual_position(self) -> float:
        """Largest translational closure error [m] (norm of the ``log6`` linear parts)."""
        e = self.error.reshape(-1, 6)
        return float(np.max(np.linalg.norm(e[:, :3], axis=1)))

    @property
    def residual_rotation(self) -> float:
        """Largest rotational closure error [rad]."""
        e = self.error.reshape(-1, 6)
        return float(np.max(np.linalg.norm(e[:, 3:], axis=1)))


def constraint_terms(tm: TawexModel, q: np.ndarray, v: np.ndarray | None = None,
                     hold_forearm: bool = False, baumgarte: float | None = None,
                     hold_pose: pin.SE3 | None = None) -> ConstraintTerms:
    """Closure Jacobian, drift and errors of the assembly at ``(q, v)`` (Eq. 9-10, 14).

    Args:
        tm: Model object.
        q: Full configuration (24) [m, quaternion x,y,z,w, rad].
        v: Full velocity (22); zero if omitted.
        hold_forearm: Add the third constraint (world to A1).
        baumgarte: Stabilisation factor α [1/s] (default ``params.dynamics.baumgarte``).
        hold_pose: World pose at which the hold keeps A1 (default identity).

    Raises:
        DynamicsError: for a state of the wrong size or with non-finite entries.
    """
    q, v = _state(tm, q, v)
    alpha = _alpha(tm, baumgarte)
    model = tm.model
    data = model.createData()
    cms, cds = tm.constraint_set(hold_forearm, alpha, hold_pose)
    pin.computeJointJacobians(model, data, q)
    pin.forwardKinematics(model, data, q, v, np.zeros(model.nv))
    for cm, cd in zip(cms, cds, strict=True):
        cm.calc(model, data, cd)
    J = pin.getConstraintsJacobian(model, data, cms, cds).copy()
    gamma = np.empty(J.shape[0])
    _drift(data, list(cms), list(cds), J, v, alpha, gamma)
    err = np.concatenate([-pin.log6(cd.c1Mc2).vector for cd in cds])
    Ad = (cds[1].oMc1.inverse() * cds[0].oMc1).action
    return ConstraintTerms(tuple(cm.name for cm in cms), J, gamma, err, Ad)


# ============================================================================================
# Eq. 6-8: subsystem dynamics
# ============================================================================================


@dataclass(frozen=True)
class SubsystemDynamics:
    """The two floating-base subsystems (Eq. 6a, 7a) in the paper's coordinate order."""

    M_a: np.ndarray
    """8x8 forearm inertia ``M_a`` on ``q_a = [θ_a; δ_a]`` (SPD)."""
    H_a: np.ndarray
    """8 internal forces ``H_a`` (Coriolis, centripetal, gravity, damping) [N m, N]."""
    M_e: np.ndarray
    """12x12 exoskeleton inertia ``M_e`` on ``q_e = [θ_e; δ_e]`` (SPD)."""
    H_e: np.ndarray
    """12 internal forces ``H_e``."""
    v_r: np.ndarray = field(repr=False)
    """The reduced velocity used (20)."""


def subsystem_dynamics(tm: TawexModel, q: np.ndarray, v: np.ndarray,
                       damping: bool = True) -> SubsystemDynamics:
    """``M_a, H_a, M_e, H_e`` of Eq. 6-7 from CRBA and RNEA, reduced by ``P``.

    ``M_r = Pᵀ M P`` is block diagonal (the two subsystems are separate trees until the
    fixtures close them); ``H_r = -Pᵀ b(q, v) - D_r v_r`` with ``b`` Pinocchio's non-linear
    effects and ``D_r`` the viscous damping on reduced coordinates (wrist damping on ``θ_a``).

    Args:
        tm: Model object.
        q: Full configuration (24).
        v: Full velocity (22), assumed to satisfy the wrist coupling (``v = P v_r``).
        damping: Include the viscous damping ``params.dynamics.damping_*`` in ``H``.
    """
    q, v = _state(tm, q, v)
    model, data = tm.model, tm.model.createData()
    M = pin.crba(model, data, q)
    M = np.triu(M) + np.triu(M, 1).T
    b = pin.nonLinearEffects(model, data, q, v)
    v_r = reduced_velocity(tm, v)
    P = tm.P
    M_r = P.T @ M @ P
    H_r = -P.T @ b
    if damping:
        H_r = H_r - tm.damping_reduced * v_r
    return SubsystemDynamics(M_a=M_r[np.ix_(A_ORDER, A_ORDER)], H_a=H_r[A_ORDER],
                             M_e=M_r[np.ix_(E_ORDER, E_ORDER)], H_e=H_r[E_ORDER], v_r=v_r)


# ============================================================================================
# Eq. 9-14: constraint Jacobians and the velocity map
# ============================================================================================


@dataclass(frozen=True)
class ConstraintJacobians:
    """Fixture constraint Jacobians in the paper's row basis and block form (Eq. 9-11)."""

    J_a: np.ndarray
    """12x8 ``J_λ,a = [[0, J_λ,a,r], [J_λ,a,s, 0]]`` on ``q_a = [θ_a; δ_a]``."""
    J_e: np.ndarray
    """12x12 ``J_λ,e = [[0, J_λ,e,r], [J_λ,e,s, 0]]`` on ``q_e = [θ_e; δ_e]``."""
    kappa: np.ndarray
    """12 stabilised drift ``κ`` in the paper's rows (``J_λ,a q̈_a + J_λ,e q̈_e + κ = 0``)."""
    T: np.ndarray = field(repr=False)
    """12x12 row operation from Pinocchio's fixture rows to the paper's (``λ_pin = Tᵀ λ``)."""
    J_hold: np.ndarray | None = field(repr=False, default=None)
    """6x8 hold rows on ``q_a`` (Pinocchio's; only ``δ_a`` columns are non-zero) or None."""
    kappa_hold: np.ndarray | None = field(repr=False, default=None)
    """6 drift of the hold rows, or None."""
    terms: ConstraintTerms | None = field(repr=False, default=None)
    """Pinocchio's rows they were made from."""

    @property
    def J_a_r(self) -> np.ndarray:
        """6x6 ``J_λ,a,r`` (base fixture on ``δ_a``; the identity)."""
        return self.J_a[:6, 2:]

    @property
    def J_a_s(self) -> np.ndarray:
        """6x2 ``J_λ,a,s`` (end fixture on ``θ_a``: the LOCAL wrist Jacobian at A2)."""
        return self.J_a[6:, :2]

    @property
    def J_e_r(self) -> np.ndarray:
        """6x6 ``J_λ,e,r`` (base fixture on ``δ_e``)."""
        return self.J_e[:6, 6:]

    @property
    def J_e_s(self) -> np.ndarray:
        """6x6 ``J_λ,e,s`` (end fixture on ``θ_e``: minus the LOCAL exo Jacobian at E2)."""
        return self.J_e[6:, :6]


def constraint_jacobians(tm: TawexModel, q: np.ndarray, v: np.ndarray | None = None,
                         hold_forearm: bool = False, baumgarte: float | None = None,
                         hold_pose: pin.SE3 | None = None) -> ConstraintJacobians:
    """``J_λ,a``, ``J_λ,e`` (Eq. 9-11) and the drift ``κ`` at ``(q, v)``.

    The paper's rows are Pinocchio's with ``row_2 ← row_2 - Ad_{A2,A1} row_1``; the zero blocks
    of Eq. 11 then hold exactly at every configuration. Arguments as :func:`constraint_terms`.
    """
    ct = constraint_terms(tm, q, v, hold_forearm, baumgarte, hold_pose)
    T = np.eye(12)
    T[6:, :6] = -ct.Ad_A2_A1
    Jr = T @ (ct.J[:12] @ tm.P)
    kappa = T @ ct.gamma[:12]
    J_hold = kappa_hold = None
    if hold_forearm:
        J_hold = (ct.J[12:18] @ tm.P)[:, A_ORDER]
        kappa_hold = ct.gamma[12:18].copy()
    return ConstraintJacobians(J_a=Jr[:, A_ORDER], J_e=Jr[:, E_ORDER], kappa=kappa, T=T,
                               J_hold=J_hold, kappa_hold=kappa_hold, terms=ct)


def _check_invertible(A: np.ndarray, what: str) -> None:
    s = np.linalg.svd(A, compute_uv=False)
    if not np.all(np.isfinite(s)) or s[-1] < SINGULAR_RCOND * max(s[0], 1e-300):
        raise DynamicsError(f"{what} is singular (sigma_min/sigma_max = "
                            f"{(s[-1] / s[0]) if s[0] > 0 else 0.0:.3g}): singular configuration")


def velocity_map(J_a: np.ndarray, J_e: np.ndarray) -> np.ndarray:
    """``Γ = -J_λ,e⁻¹ J_λ,a`` (12x8) of Eq. 12-13: ``q̇_e = Γ q̇_a``.

    Block diagonal by Eq. 13: ``θ̇_e = -J_λ,e,s⁻¹ J_λ,a,s θ̇_a`` and ``δ̇_e = -J_λ,e,r⁻¹ δ̇_a``.

    Raises:
        DynamicsError: if ``J_λ,e`` is singular (an exoskeleton singularity).
    """
    _check_invertible(J_e, "J_lambda_e (exoskeleton constraint Jacobian)")
    return -np.linalg.solve(J_e, J_a)


def exo_acceleration(Gamma: np.ndarray, J_e: np.ndarray, qdd_a: np.ndarray,
                     kappa: np.ndarray) -> np.ndarray:
    """``q̈_e = -J_λ,e⁻¹ (J_λ,a q̈_a + κ) = Γ q̈_a - J_λ,e⁻¹ κ`` (Eq. 14)."""
    return Gamma @ qdd_a - np.linalg.solve(J_e, kappa)


def project_velocity(tm: TawexModel, q: np.ndarray, v: np.ndarray,
                     hold_forearm: bool = False) -> np.ndarray:
    """Velocity consistent with the constraints: keep ``q̇_a``, set ``q̇_e = Γ q̇_a`` (Eq. 12).

    With the forearm held ``δ̇_a`` is set to zero as well. The wrist coupling is imposed by
    going through ``v_r`` (least squares).

    Returns:
        The full velocity (22).
    """
    q, v = _state(tm, q, v)
    v_r = reduced_velocity(tm, v)
    cj = constraint_jacobians(tm, q, None, hold_forearm, 0.0)
    Gamma = velocity_map(cj.J_a, cj.J_e)
    qd_a = v_r[A_ORDER].copy()
    if hold_forearm:
        qd_a[2:] = 0.0
    out = np.zeros(20)
    out[A_ORDER] = qd_a
    out[E_ORDER] = Gamma @ qd_a
    return full_velocity(tm, out)


# ============================================================================================
# Eq. 15-16: constraint force and the coupled equation
# ============================================================================================


def constraint_force(J_a: np.ndarray, J_e: np.ndarray, M_e: np.ndarray, H_e: np.ndarray,
                     qdd_a: np.ndarray, kappa: np.ndarray,
                     u_e: np.ndarray | None = None) -> np.ndarray:
    """``λ = -J_λ,e⁻ᵀ (M_e J_λ,e⁻¹ (J_λ,a q̈_a + κ) + H_e + J_u,eᵀ u_e)`` (Eq. 15).

    Signs: ``M_e q̈_e = H_e + J_u,eᵀ u_e + J_λ,eᵀ λ`` (Eq. 7a); ``λ`` in the paper's rows
    [N, N m].
    """
    rhs = M_e @ np.linalg.solve(J_e, J_a @ qdd_a + kappa) + H_e
    if u_e is not None:
        rhs = rhs + exo_input_jacobian().T @ np.asarray(u_e, float)
    return -np.linalg.solve(J_e.T, rhs)


def coupled_inertia(M_a: np.ndarray, M_e: np.ndarray, Gamma: np.ndarray) -> np.ndarray:
    """``M = M_a + J_λ,aᵀ J_λ,e⁻ᵀ M_e J_λ,e⁻¹ J_λ,a = M_a + Γᵀ M_e Γ`` (Eq. 16a, SPD)."""
    M = M_a + Gamma.T @ M_e @ Gamma
    return 0.5 * (M + M.T)


def coupled_forces(H_a: np.ndarray, H_e: np.ndarray, M_e: np.ndarray, J_e: np.ndarray,
                   Gamma: np.ndarray, kappa: np.ndarray, u_a: np.ndarray | None = None,
                   w: np.ndarray | None = None, u_e: np.ndarray | None = None) -> np.ndarray:
    """Right-hand side of Eq. 16a.

    ``H_a + J_u,aᵀ u_a + W_aᵀ w - J_λ,aᵀ J_λ,e⁻ᵀ (H_e + J_u,eᵀ u_e)
    - J_λ,aᵀ J_λ,e⁻ᵀ M_e J_λ,e⁻¹ κ``, written with ``Γᵀ = -J_λ,aᵀ J_λ,e⁻ᵀ``. (The paper prints
    ``J_λ,a q̇_a`` for ``J̇_λ,a q̇_a`` in the last term: a typo, see Eq. 14-15.)
    ``u_a`` and ``w`` are 8-vectors in ``q_a`` order (or None).
    """
    f = H_a + Gamma.T @ (H_e + M_e @ np.linalg.solve(J_e, kappa))
    if u_e is not None:
        f = f + Gamma.T @ (exo_input_jacobian().T @ np.asarray(u_e, float))
    if u_a is not None:
        f = f + forearm_input_jacobian().T @ np.asarray(u_a, float)
    if w is not None:
        f = f + disturbance_jacobian().T @ np.asarray(w, float)
    return f


def _as8(x: np.ndarray | None) -> np.ndarray | None:
    if x is None:
        return None
    x = np.asarray(x, float)
    if x.shape == (2,):
        return np.r_[x, np.zeros(6)]
    if x.shape != (8,):
        raise DynamicsError(f"expected 2 or 8 entries, got shape {x.shape}")
    return x


@dataclass(frozen=True)
class CoupledDynamics:
    """The coupled system of Eq. 12-16 at one state, solved for the accelerations."""

    sub: SubsystemDynamics = field(repr=False)
    """Subsystem matrices (Eq. 6-7)."""
    cj: ConstraintJacobians = field(repr=False)
    """Constraint Jacobians and drift (Eq. 9-11, 14)."""
    Gamma: np.ndarray = field(repr=False)
    """12x8 velocity map (Eq. 12-13)."""
    M: np.ndarray
    """8x8 coupled inertia (Eq. 16a)."""
    rhs: np.ndarray
    """8 right-hand side of Eq. 16a (with the given inputs)."""
    qdd_a: np.ndarray
    """8 accelerations ``q̈_a`` (with the hold constraint when the forearm is held)."""
    qdd_e: np.ndarray
    """12 accelerations ``q̈_e`` (Eq. 14)."""
    lam: np.ndarray
    """12 fixture forces ``λ`` in the paper's rows (Eq. 15) [N, N m]."""
    lam_hold: np.ndarray | None
    """6 hold wrench (LOCAL, Pinocchio's sign) or None."""

    @property
    def a_reduced(self) -> np.ndarray:
        """Reduced acceleration (20) in ``v_r`` order."""
        a = np.zeros(20)
        a[A_ORDER] = self.qdd_a
        a[E_ORDER] = self.qdd_e
        return a

    @property
    def lambda_pinocchio(self) -> np.ndarray:
        """The forces in Pinocchio's rows (``Tᵀ λ`` then the hold): comparable to
        ``data.lambda_c`` of ``pin.constraintDynamics``."""
        lam = self.cj.T.T @ self.lam
        return lam if self.lam_hold is None else np.r_[lam, self.lam_hold]


def coupled_dynamics(tm: TawexModel, q: np.ndarray, v: np.ndarray,
                     u_a: np.ndarray | None = None, u_e: np.ndarray | None = None,
                     w: np.ndarray | None = None, hold_forearm: bool = False,
                     baumgarte: float | None = None, damping: bool = True,
                     hold_pose: pin.SE3 | None = None) -> CoupledDynamics:
    """Forward dynamics by the paper's reduction (Eq. 12-16), with numpy on CRBA/RNEA blocks.

    With the forearm held, the hold rows ``J_h q̈_a + κ_h = 0`` join Eq. 16 as a KKT system
    ``M q̈_a = rhs + J_hᵀ λ_h``.

    Args:
        tm: Model object.
        q: Full configuration (24); should close (Baumgarte terms correct small errors).
        v: Full velocity (22) satisfying the wrist coupling.
        u_a: Muscle input (8 in ``q_a`` order, or 2 on ``θ_a``).
        u_e: Exo actuator torques (2) [N m].
        w: Disturbance (8 or 2).
        hold_forearm: Add the third constraint (world to A1).
        baumgarte: Stabilisation factor α [1/s] (default from the parameters).
        damping: Include the viscous damping.
        hold_pose: World pose of the forearm hold (default identity).

    Raises:
        DynamicsError: at a singular configuration or for badly shaped inputs.
    """
    sub = subsystem_dynamics(tm, q, v, damping)
    cj = constraint_jacobians(tm, q, v, hold_forearm, baumgarte, hold_pose)
    Gamma = velocity_map(cj.J_a, cj.J_e)
    M = coupled_inertia(sub.M_a, sub.M_e, Gamma)
    rhs = coupled_forces(sub.H_a, sub.H_e, sub.M_e, cj.J_e, Gamma, cj.kappa, _as8(u_a), _as8(w),
                         u_e)
    lam_hold = None
    if hold_forearm:
        assert cj.J_hold is not None and cj.kappa_hold is not None
        K = np.block([[M, -cj.J_hold.T], [cj.J_hold, np.zeros((6, 6))]])
        sol = np.linalg.solve(K, np.r_[rhs, -cj.kappa_hold])
        qdd_a, lam_hold = sol[:8], sol[8:]
    else:
        qdd_a = np.linalg.solve(M, rhs)
    qdd_e = exo_acceleration(Gamma, cj.J_e, qdd_a, cj.kappa)
    lam = constraint_force(cj.J_a, cj.J_e, sub.M_e, sub.H_e, qdd_a, cj.kappa, u_e)
    if not (np.all(np.isfinite(qdd_a)) and np.all(np.isfinite(lam))):
        raise DynamicsError("non-finite accelerations: singular configuration or bad input")
    return CoupledDynamics(sub, cj, Gamma, M, rhs, qdd_a, qdd_e, lam, lam_hold)


def inverse_dynamics(tm: TawexModel, q: np.ndarray, v: np.ndarray, qdd_a: np.ndarray,
                     u_e: np.ndarray | None = None, w: np.ndarray | None = None,
                     hold_forearm: bool = False, baumgarte: float | None = None,
                     damping: bool = True, hold_pose: pin.SE3 | None = None,
                     coupled: CoupledDynamics | None = None) -> np.ndarray:
    """Muscle input ``u_a`` that produces ``q̈_a`` (Eq. 16a solved for ``u_a``).

    ``u_a = M q̈_a - rhs(u_a = 0)``. With the forearm held only ``θ̈_a = qdd_a[:2]`` is
    prescribed: ``δ̈_a`` follows from the hold, the ``δ_a`` entries of ``u_a`` are zero (the hold
    takes them) and ``u_a[:2] = M_θθ θ̈_a + M_θδ δ̈_a - rhs_θ``.

    Args:
        qdd_a: Desired ``q̈_a`` (8, or 2 = ``θ̈_a`` when the forearm is held).
        coupled: :func:`coupled_dynamics` at this state without ``u_a`` (computed if omitted).
        Others: as :func:`coupled_dynamics`.

    Returns:
        ``u_a`` (8) in ``q_a`` order [N m, N].

    Raises:
        DynamicsError: for a badly shaped or non-finite ``qdd_a`` or state, or a singular
            configuration.
    """
    qdd = np.asarray(qdd_a, float)
    if hold_forearm and qdd.shape == (2,):  # only θ̈_a is prescribed with the forearm held
        qdd = np.r_[qdd, np.zeros(6)]
    qdd = _vector("qdd_a (2 or 8 with the forearm held)" if hold_forearm else "qdd_a", qdd, 8)
    cd = coupled if coupled is not None else coupled_dynamics(
        tm, q, v, None, u_e, w, hold_forearm, baumgarte, damping, hold_pose)
    if hold_forearm:
        th = qdd[:2]
        dd = cd.qdd_a[2:]  # fixed by the hold, independent of u_a
        u = np.zeros(8)
        u[:2] = cd.M[:2, :2] @ th + cd.M[:2, 2:] @ dd - cd.rhs[:2]
    else:
        u = cd.M @ qdd - cd.rhs
    if not np.all(np.isfinite(u)):
        raise DynamicsError("non-finite muscle input from the inverse dynamics")
    return u


def energy(tm: TawexModel, q: np.ndarray, v: np.ndarray,
           data: pin.Data | None = None) -> tuple[float, float]:
    """Kinetic ``½ vᵀ M v`` and potential energy (gravity ``params.dynamics.gravity``) [J].

    Args:
        data: Scratch data (default: a fresh one).

    Raises:
        DynamicsError: for a state of the wrong size or with non-finite entries.
    """
    q, v = _state(tm, q, v)
    model = tm.model
    data = model.createData() if data is None else data
    T = float(pin.computeKineticEnergy(model, data, q, v))
    V = float(pin.computePotentialEnergy(model, data, q))
    return T, V


# ============================================================================================
# Eq. 17-30: the human "muscle" input and the wrist error system
# ============================================================================================


def _orientation_error(quat_a: np.ndarray, quat_r: np.ndarray) -> np.ndarray:
    return quat_multiply(quat_a, quat_conjugate(quat_r))


def output_jacobian(R_a: np.ndarray, quat_a: np.ndarray, quat_r: np.ndarray) -> np.ndarray:
    """``J_h,a`` (8x8) of Eq. 17-19: ``ẏ_a = J_h,a q̇_a`` for ``y_a = [θ_a; ρ_a; y_ξ]``.

    ``y_ξ = [0 I_3](ξ_a × ξ̄_r)`` (Eq. 19) with the error quaternion ``e = ξ_a ξ̄_r``:
    ``J_h,a,ξ = ½ (e_w I + [e_v]×) R_r``. The translational block is ``R_a`` rather than the
    paper's ``I_3`` because ``δ̇_a`` holds the LOCAL linear velocity (``ρ̇ = R_a v``).

    Args:
        R_a: World rotation of A1.
        quat_a: A1 orientation quaternion (x, y, z, w).
        quat_r: Constant reference orientation quaternion (x, y, z, w).
    """
    e = _orientation_error(quat_a, quat_r)
    R_r = pin.Quaternion(np.asarray(quat_r, float)).toRotationMatrix()
    J = np.zeros((8, 8))
    J[:2, :2] = np.eye(2)
    J[2:5, 2:5] = R_a
    J[5:, 5:] = 0.5 * (e[3] * np.eye(3) + hat(e[:3])) @ R_r
    return J


def output_jacobian_rate(R_a: np.ndarray, quat_a: np.ndarray, quat_r: np.ndarray,
                         qd_a: np.ndarray) -> np.ndarray:
    """``J̇_h,a q̇_a`` (8) of Eq. 17 for a constant orientation reference.

    ``ρ̈ = R_a (v̇ + ω × v)`` and ``ė = ½ e (0, R_r ω)``.
    """
    qd_a = np.asarray(qd_a, float)
    v, w = qd_a[2:5], qd_a[5:]
    e = _orientation_error(quat_a, quat_r)
    R_r = pin.Quaternion(np.asarray(quat_r, float)).toRotationMatrix()
    u = R_r @ w
    e_dot = 0.5 * quat_multiply(e, np.r_[u, 0.0])
    out = np.zeros(8)
    out[2:5] = R_a @ np.cross(w, v)
    out[5:] = 0.5 * (e_dot[3] * u + np.cross(e_dot[:3], u))
    return out


def output_inertia(M: np.ndarray, J_h: np.ndarray) -> np.ndarray:
    """``M_y,a = J_h,a⁻ᵀ M J_h,a⁻¹`` (Eq. 23, SPD)."""
    Ji = np.linalg.inv(J_h)
    My = Ji.T @ M @ Ji
    return 0.5 * (My + My.T)


def wrist_error_inertia(M_y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``M_ε = M_s - M_c M_r⁻¹ M_cᵀ`` and ``J_ε = [I_2, -M_c M_r⁻¹]`` (Eq. 25-27).

    Args:
        M_y: ``M_y,a`` (8x8, floating forearm) or the 2x2 wrist inertia (held forearm, where
            the Schur complement is empty: ``M_ε = M_s``, ``J_ε = I_2``).
    """
    n = M_y.shape[0]
    if n == 2:
        return 0.5 * (M_y + M_y.T), np.eye(2)
    Ms, Mc, Mr = M_y[:2, :2], M_y[:2, 2:], M_y[2:, 2:]
    X = np.linalg.solve(Mr, Mc.T).T  # M_c M_r^-1
    M_eps = Ms - X @ Mc.T
    return 0.5 * (M_eps + M_eps.T), np.hstack([np.eye(2), -X])


def wrist_input_jacobian(Gamma: np.ndarray, J_h: np.ndarray | None = None) -> np.ndarray:
    """``J_ε,u`` (2x2) of Eq. 28: ``J_ε,uᵀ = -J_s J_h,a⁻ᵀ J_λ,aᵀ J_λ,e⁻ᵀ J_u,eᵀ``.

    With ``Γᵀ = -J_λ,aᵀ J_λ,e⁻ᵀ`` this is ``J_s J_h,a⁻ᵀ Γᵀ J_u,eᵀ``; since ``J_h,a`` is the
    identity on ``θ_a``, ``J_ε,u`` is the ``∂θ_e,(1,2)/∂θ_a`` block of ``Γ``: the kinematic
    input Jacobian (purely kinematic, as the paper notes).

    Args:
        Gamma: 12x8 velocity map (Eq. 12).
        J_h: ``J_h,a`` (8x8); identity if omitted.
    """
    J_h = np.eye(8) if J_h is None else J_h
    Js = np.zeros((2, 8))
    Js[:, :2] = np.eye(2)
    JeuT = Js @ np.linalg.solve(J_h.T, Gamma.T @ exo_input_jacobian().T)
    return JeuT.T


def disturbance_path(J_eps: np.ndarray, J_h: np.ndarray | None = None) -> np.ndarray:
    """``J_ε J_h,a⁻ᵀ W_aᵀ`` (2x8) of Eq. 30: how ``w`` enters the wrist error dynamics.

    Args:
        J_eps: ``J_ε`` (2x8 floating; 2x2 held, then only ``w[:2]`` enters).
        J_h: ``J_h,a`` (8x8), identity if omitted.
    """
    J_h = np.eye(8) if J_h is None else J_h
    G = np.linalg.solve(J_h.T, disturbance_jacobian().T)
    if J_eps.shape[1] == 2:
        return np.hstack([J_eps @ G[:2, :2], np.zeros((2, 6))])
    return J_eps @ G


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


@dataclass(frozen=True)
class WristErrorSystem:
    """Matrices of the wrist error dynamics (Eq. 23-30) at one state.

    ``M_ε ε̇_d = -M_ε (K_s ε_p + B_s ε_d) + H_ε + J_ε J_h,a⁻ᵀ W_aᵀ w + J_ε,uᵀ u_e`` (Eq. 30).
    """

    M_y: np.ndarray
    """``M_y,a`` (8x8; 2x2 wrist block with the forearm held) (Eq. 23)."""
    M_eps: np.ndarray
    """2x2 ``M_ε`` (Eq. 27, SPD)."""
    J_eps: np.ndarray
    """``J_ε = [I_2, -M_c M_r⁻¹]`` (Eq. 27; I_2 when held)."""
    J_eps_u: np.ndarray
    """2x2 ``J_ε,u`` (Eq. 28); equals the kinematic ``J_eps_u``."""
    K_s: np.ndarray
    """``J_s K_a J_sᵀ`` (Eq. 30)."""
    B_s: np.ndarray
    """``J_s B_a J_sᵀ`` (Eq. 30)."""
    W_path: np.ndarray
    """2x8 ``J_ε J_h,a⁻ᵀ W_aᵀ`` (Eq. 30)."""


def wrist_error_system(tm: TawexModel, q: np.ndarray, v: np.ndarray | None = None,
                       hold_forearm: bool = False, quat_r: Sequence[float] | None = None,
                       baumgarte: float | None = None) -> WristErrorSystem:
    """Assemble Eq. 23-30 at ``(q, v)``.

    Args:
        tm: Model object.
        q: Configuration (24).
        v: Velocity (22), zero if omitted (the matrices do not depend on it).
        hold_forearm: Held forearm: the 2x2 wrist block of the constrained system.
        quat_r: Orientation reference (x, y, z, w) of ``y_ξ``; default the current A1
            orientation (``J_h,a,ξ = ½ R_a``).
        baumgarte: Stabilisation factor α (only enters the drift, not these matrices).
    """
    q, v = _state(tm, q, v)
    cd = coupled_dynamics(tm, q, v, hold_forearm=hold_forearm, baumgarte=baumgarte)
    K, B = tm.params.dynamics.human_stiffness, tm.params.dynamics.human_damping
    if hold_forearm:
        J_h = np.eye(8)
        M_y = cd.M[:2, :2]
    else:
        base = pin.XYZQUATToSE3(np.asarray(q)[tm.q_forearm])
        quat = np.asarray(q)[tm.q_forearm][3:]
        J_h = output_jacobian(base.rotation, quat,
                              quat if quat_r is None else np.asarray(quat_r, float))
        M_y = output_inertia(cd.M, J_h)
    M_eps, J_eps = wrist_error_inertia(M_y)
    return WristErrorSystem(M_y=M_y, M_eps=M_eps, J_eps=J_eps,
                            J_eps_u=wrist_input_jacobian(cd.Gamma, J_h),
                            K_s=K * np.eye(2), B_s=B * np.eye(2),
                            W_path=disturbance_path(J_eps, J_h))


# ============================================================================================
# Pinocchio's constrained dynamics (the simulator's engine)
# ============================================================================================


class ConstrainedDynamics:
    """Forward dynamics of the closed assembly with Pinocchio's constrained solvers.

    Built once per model and constraint set; ``__call__`` is the hot path of the simulator.

    * ``method="kkt"``: ``pin.computeAllTerms`` + ``pin.forwardDynamics`` (KKT) with the closure
      rows of the ``RigidConstraintModel`` s and the coupling rows ``Nᵀ`` on the wrist velocity,
      drift ``γ`` with Baumgarte terms. Any ``c_a``.
    * ``method="constraint_dynamics"``: ``pin.constraintDynamics`` on the model with the two
      unused wrist joints locked (``pin.buildReducedModel``); only ``c_a`` ∈ {0, 1}.
    * ``method="auto"``: the second where it applies.

    Inputs and outputs are on the full model (``q`` 24, ``v`` 22); forces are reduced ``τ_r``
    (20), mapped to the full joints by ``P (PᵀP)⁻¹`` (any preimage is equivalent under the
    coupling). Not thread-safe: one object per thread.

    Attributes:
        method: The method in use.
        n_closure_rows: 12, or 18 with the forearm held.
        lambda_c: Closure forces of the last call (Pinocchio rows, ``n_closure_rows``).
    """

    def __init__(self, tm: TawexModel, hold_forearm: bool = False,
                 baumgarte: float | None = None, method: str = "auto",
                 hold_pose: pin.SE3 | None = None) -> None:
        c_a = tm.params.wrist.c_a
        ends = c_a in (0.0, 1.0)
        if method == "auto":
            method = "constraint_dynamics" if ends else "kkt"
        if method not in ("kkt", "constraint_dynamics"):
            raise DynamicsError(f"unknown method {method!r} (kkt, constraint_dynamics, auto)")
        if method == "constraint_dynamics" and not ends:
            raise DynamicsError("method 'constraint_dynamics' needs c_a in {0, 1} "
                                f"(got {c_a}); use 'kkt'")
        self.tm = tm
        self.method = method
        self.hold_forearm = hold_forearm
        self.alpha = _alpha(tm, baumgarte)
        P = tm.P
        self.P_force = P @ np.linalg.inv(P.T @ P)  # 22x20: τ = P (PᵀP)⁻¹ τ_r
        self.P_pinv = np.linalg.pinv(P)  # 20x22
        self.n_closure_rows = 18 if hold_forearm else 12
        self.lambda_c = np.zeros(self.n_closure_rows)
        model = tm.model
        self._data_j = model.createData()  # for the singularity measure
        if method == "kkt":
            self._model = model
            self._data = model.createData()
            self._cms, self._cds = tm.constraint_set(hold_forearm, self.alpha, hold_pose, model)
            N = coupling_null_space(tm.S)
            self._C = np.zeros((2, model.nv))
            self._C[:, tm.v_wrist] = N.T
            self._Cq = N.T  # on q_wrist
            self._J = np.zeros((self.n_closure_rows + 2, model.nv))
            self._J[self.n_closure_rows:] = self._C
            self._gamma = np.zeros(self.n_closure_rows + 2)
            self._data_cl = model.createData()
            pin.initConstraintDynamics(model, self._data_cl, self._cms, self._cds)
        else:
            zero_rows = [i for i in range(4) if np.all(tm.S[i] == 0.0)]
            lock = [model.getJointId(WRIST_JOINT_NAMES[i]) for i in zero_rows]
            q_ref = pin.neutral(model)
            rmodel = pin.buildReducedModel(model, lock, q_ref)
            rmodel.gravity = model.gravity
            self._model = rmodel
            self._data = rmodel.createData()
            self._cms, self._cds = tm.constraint_set(hold_forearm, self.alpha, hold_pose, rmodel)
            pin.initConstraintDynamics(rmodel, self._data, self._cms, self._cds)
            iq, iv = [], []
            for j in range(1, rmodel.njoints):
                jf = model.joints[model.getJointId(rmodel.names[j])]
                jr = rmodel.joints[j]
                if jf.nq != jr.nq:
                    raise ModelError("reduced model joints do not match the assembly")
                iq += list(range(jf.idx_q, jf.idx_q + jf.nq))
                iv += list(range(jf.idx_v, jf.idx_v + jf.nv))
            self._iq = np.array(iq)
            self._iv = np.array(iv)
        self._cd_list = list(self._cds)  # StdVec items are references; a list iterates fast

    @property
    def model(self) -> pin.Model:
        """The Pinocchio model actually solved (the assembly, or its locked-joint reduction)."""
        return self._model

    def __call__(self, q: np.ndarray, v: np.ndarray, tau_r: np.ndarray) -> np.ndarray:
        """Full acceleration (22) at ``(q, v)`` under reduced generalised forces ``τ_r`` (20).

        The forces of this call are left in :attr:`lambda_c`. Non-finite results are returned
        as they are (the caller checks); use :meth:`acceleration` for a checked call.
        """
        tau = self.P_force @ tau_r
        if self.method == "kkt":
            model, data = self._model, self._data
            # closures only: Pinocchio's own drift and Baumgarte terms, read off as γ = -J a
            a_cl = pin.constraintDynamics(model, self._data_cl, q, v, tau, self._cms, self._cds)
            nc = self.n_closure_rows
            J, g = self._J, self._gamma
            J[:nc] = pin.getConstraintsJacobian(model, self._data_cl, self._cms, self._cds)
            g[:nc] = -(J[:nc] @ a_cl)
            al = self.alpha
            g[nc:] = 2.0 * al * (self._C @ v) + al * al * (self._Cq @ q[self.tm.q_wrist])
            acc = pin.forwardDynamics(model, data, q, v, tau, J, g, 0.0)
            self.lambda_c = data.lambda_c[:nc]
            return acc
        qr, vr = q[self._iq], v[self._iv]
        ar = pin.constraintDynamics(self._model, self._data, qr, vr, tau[self._iv], self._cms,
                                    self._cds)
        out = np.zeros(self.tm.model.nv)
        out[self._iv] = ar
        self.lambda_c = self._data.lambda_c
        return out

    def acceleration(self, q: np.ndarray, v: np.ndarray, tau_r: np.ndarray | None = None
                     ) -> tuple[np.ndarray, np.ndarray]:
        """Checked call: ``(a (22), λ (n_closure_rows))``.

        Pinocchio's solvers return finite numbers even at an exact singularity, so this call
        checks the exo Jacobian first.

        Raises:
            DynamicsError: at a singular configuration, or for non-finite inputs or results.
        """
        q, v = _state(self.tm, q, v)
        tau_r = np.zeros(20) if tau_r is None else _vector("tau_r", tau_r, 20)
        rc = self.exo_jacobian_rcond(q)
        if rc < SINGULAR_RCOND:
            raise DynamicsError(f"singular configuration: exo Jacobian sigma_min/sigma_max = "
                                f"{rc:.3g}")
        a = np.array(self(q, v, tau_r), copy=True)
        lam = np.array(self.lambda_c, copy=True)
        if not (np.all(np.isfinite(a)) and np.all(np.isfinite(lam))):
            raise DynamicsError("non-finite accelerations: singular configuration")
        return a, lam

    def closure_residual(self) -> tuple[float, float]:
        """Largest translational [m] and rotational [rad] closure error of the last call."""
        pos = rot = 0.0
        for cd in self._cd_list:
            M = cd.c1Mc2
            t = M.translation
            w = pin.log3(M.rotation)
            pos = max(pos, math.sqrt(float(t @ t)))
            rot = max(rot, math.sqrt(float(w @ w)))
        return pos, rot

    def exo_jacobian_rcond(self, q: np.ndarray) -> float:
        """``σ_min/σ_max`` of the LOCAL exo Jacobian at E2 on ``θ_e`` (singularity measure)."""
        tm = self.tm
        J = pin.computeFrameJacobian(tm.model, self._data_j, np.asarray(q, float),
                                     tm.frame_ids["E2"], pin.ReferenceFrame.LOCAL)[:, tm.v_exo]
        s = np.linalg.svd(J, compute_uv=False)
        return float(s[-1] / s[0]) if s[0] > 0 else 0.0
