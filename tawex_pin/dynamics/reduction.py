"""The paper's reduced closed-loop dynamics (paper Sec. 3.2, Eq. 6-16).

Subsystem matrices from CRBA and RNEA (Eq. 6-8), constraint Jacobians in the paper's block form
(Eq. 9-11), the velocity map (Eq. 12-14), the constraint force (Eq. 15) and the coupled
equation in ``q_a`` (Eq. 16), with the forearm floating or held by the third constraint (world
to A1). This is the second route to the accelerations of the simulator's engine
(:mod:`tawex_pin.dynamics.engine`); the tests check one against the other. Coordinates and
index orders: :mod:`tawex_pin.dynamics.coordinates`.

Constraint rows. Pinocchio's fixture rows are the LOCAL relative twists ``v_A1 - X_1 v_E1`` (in
A1) and ``v_A2 - X_2 v_E2`` (in A2). The paper's rows (Eq. 10-11) are those with the second
made relative to the bases: ``row_2 - Ad_{A2,A1} row_1``. This row operation ``T`` is exact at
every configuration and gives exactly the zero blocks of Eq. 11; forces map as
``λ_pin = Tᵀ λ``. The acceleration-level constraint is ``J_λ q̈ + κ = 0`` with
``κ = T γ`` and ``γ`` Pinocchio's drift ``J̇ v`` plus Baumgarte terms ``2α J v + α² e``
(``e = -log6(c1Mc2)``), i.e. the ``J̇_λ,a q̇_a - J̇_λ,e J_λ,e⁻¹ J_λ,a q̇_a`` of Eq. 14-16 on
velocity-consistent states, stabilised as in the authors' code (α = 100 1/s).

Deviation: Eq. 16a's ``J_λ,a q̇_a`` is read as ``J̇_λ,a q̇_a`` (the drift).
"""

from __future__ import annotations

import math
import threading
from collections import OrderedDict
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pinocchio as pin

from ..exceptions import DynamicsError
from ..kinematics.closure import solve_closure
from ..kinematics.exo import SINGULAR_RATIO
from ..model import R_WRIST, TawexModel
from .coordinates import (
    A_ORDER,
    E_ORDER,
    _state,
    _vector,
    disturbance_jacobian,
    exo_input_jacobian,
    forearm_input_jacobian,
    full_velocity,
    reduced_velocity,
)

__all__ = [
    "ConstraintJacobians",
    "ConstraintTerms",
    "CoupledDynamics",
    "SubsystemDynamics",
    "closed_state",
    "constraint_force",
    "constraint_jacobians",
    "constraint_terms",
    "coupled_dynamics",
    "coupled_forces",
    "coupled_inertia",
    "energy",
    "exo_acceleration",
    "initial_state",
    "inverse_dynamics",
    "project_velocity",
    "subsystem_dynamics",
    "velocity_map",
]


# ============================================================================================
# Velocities, inputs and the constraint set
# ============================================================================================


def _alpha(tm: TawexModel, baumgarte: float | None) -> float:
    a = tm.params.dynamics.baumgarte if baumgarte is None else float(baumgarte)
    if not (math.isfinite(a) and a >= 0):
        raise DynamicsError(f"Baumgarte factor must be finite and >= 0, got {a}")
    return a


_scratch = threading.local()
_SCRATCH_MODELS = 8


def _per_thread(slot: str, key: tuple[object, ...], owners: tuple[object, ...],
                build: Any, size: int) -> Any:
    """``build()`` kept in this thread's LRU ``slot`` under ``key`` (at most ``size``
    entries); an entry counts only while ``owners`` are the very objects it was built for
    (they are held, so the ids in ``key`` cannot be reused by other objects)."""
    cache: OrderedDict[tuple[object, ...], tuple[tuple[object, ...], Any]] | None = getattr(
        _scratch, slot, None)
    if cache is None:
        cache = OrderedDict()
        setattr(_scratch, slot, cache)
    entry = cache.get(key)
    if entry is None or any(a is not b for a, b in zip(entry[0], owners, strict=True)):
        entry = (owners, build())
        cache[key] = entry
        while len(cache) > size:
            cache.popitem(last=False)
    else:
        cache.move_to_end(key)
    return entry[1]


def _scratch_data(model: pin.Model) -> pin.Data:
    """One reusable ``pin.Data`` of ``model`` per thread for the reference routes below.

    ``model.createData()`` costs 150-380 µs for the assembly, as much as the algorithms it
    serves (``constraint_terms`` ~225 µs): these functions create none per call. Every
    algorithm used on it (``crba``, whose upper triangle only is read, ``nonLinearEffects``,
    ``computeJointJacobians``, ``forwardKinematics``, the constraint calc and Jacobian)
    rewrites what is read afterwards, and each caller takes copies before another call can
    reuse it, so the results are bitwise those of a fresh ``Data`` (tested). Per thread, for
    the last :data:`_SCRATCH_MODELS` models.
    """
    data: pin.Data = _per_thread("d", (id(model),), (model,), model.createData,
                                 _SCRATCH_MODELS)
    return data


def _scratch_constraints(tm: TawexModel, hold_forearm: bool, alpha: float,
                         hold_pose: pin.SE3 | None
                         ) -> tuple[pin.StdVec_RigidConstraintModel,
                                    pin.StdVec_RigidConstraintData]:
    """The constraint models and datas of :meth:`TawexModel.constraint_set`, built once per
    model, hold, α and hold pose and thread (50 µs a set); ``cm.calc`` rewrites the datas, so
    :func:`constraint_terms` gives bitwise what a fresh set gives (tested)."""
    pose = None if hold_pose is None else np.asarray(hold_pose.homogeneous, float).tobytes()
    key = (id(tm.model), id(tm.closures), bool(hold_forearm), float(alpha), pose)
    sets: tuple[pin.StdVec_RigidConstraintModel, pin.StdVec_RigidConstraintData] = _per_thread(
        "c", key, (tm.model, tm.closures),
        lambda: tm.constraint_set(hold_forearm, alpha, hold_pose), 4 * _SCRATCH_MODELS)
    return sets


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
    data = _scratch_data(model)
    cms, cds = _scratch_constraints(tm, hold_forearm, alpha, hold_pose)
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
    model = tm.model
    data = _scratch_data(model)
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
    if not np.all(np.isfinite(s)) or s[-1] < SINGULAR_RATIO * max(s[0], 1e-300):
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


# ============================================================================================
# Pinocchio's constrained dynamics (the simulator's engine)
# ============================================================================================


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
        theta_e0: Closure guess (if omitted: the elbow-raised branch, see
            :func:`~tawex_pin.kinematics.closure.solve_closure`).

    Returns:
        ``(q, v)`` (24, 22).

    Raises:
        ClosureError: if the closure cannot be solved there.
    """
    sol = solve_closure(tm.params, np.asarray(theta_a, float), theta_e0)
    return closed_state(tm, sol.theta_a, sol.theta_e, theta_a_dot, base, hold_forearm)


def closed_state(tm: TawexModel, theta_a: np.ndarray, theta_e: np.ndarray,
                 theta_a_dot: np.ndarray | None = None, base: pin.SE3 | None = None,
                 hold_forearm: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """:func:`initial_state` at a closure ``(θ_a, θ_e)`` the caller already has (not checked
    here): the configuration and the velocity projected onto the constraints.

    Args:
        tm: Model object.
        theta_a: [RUD, FE] [rad].
        theta_e: The exoskeleton joints closing the chain there (6) [rad].
        theta_a_dot: Wrist rates [rad/s] (default zero).
        base: World pose of both bases (E1 = A1); default identity.
        hold_forearm: Zero base velocity (forearm held).

    Returns:
        ``(q, v)`` (24, 22).
    """
    q = tm.q_from(np.asarray(theta_a, float), theta_e, base)
    v_r = np.zeros(20)
    if theta_a_dot is not None:
        v_r[R_WRIST] = np.asarray(theta_a_dot, float)
    v = project_velocity(tm, q, tm.P @ v_r, hold_forearm)
    return q, v
