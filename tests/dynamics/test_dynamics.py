"""Eq. 6-30: Pinocchio's constrained dynamics against the paper's reduced formulation."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from helpers.dynamics_fixtures import random_closed_state, singular_model

from tawex_pin import dynamics as dy
from tawex_pin import human
from tawex_pin.exceptions import DynamicsError
from tawex_pin.kinematics.closure import solve_closure, solve_closure_grid
from tawex_pin.kinematics.exo import exo_jacobian
from tawex_pin.kinematics.wrist import wrist_jacobian
from tawex_pin.model import TawexModel
from tawex_pin.rotations import quat_conjugate, quat_multiply

TOL = 1e-8


def _inputs(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    return rng.normal(size=8) * 0.3, rng.normal(size=2) * 0.2, rng.normal(size=8) * 0.1


@pytest.mark.parametrize("hold", [False, True], ids=["floating", "held"])
def test_constraint_dynamics_equals_eq16(coupled_model: TawexModel, hold: bool,
                                         rng: np.random.Generator) -> None:
    """Pinocchio (KKT, and constraintDynamics where it applies) == Eq. 14-16 and Eq. 15."""
    tm = coupled_model
    ends = tm.params.wrist.c_a in (0.0, 1.0)
    solvers = [dy.ConstrainedDynamics(tm, hold, method="kkt")]
    if ends:
        solvers.append(dy.ConstrainedDynamics(tm, hold, method="constraint_dynamics"))
    for _ in range(4):
        q, v = random_closed_state(tm, rng, hold)
        u_a, u_e, w = _inputs(rng)
        cd = dy.coupled_dynamics(tm, q, v, u_a, u_e, w, hold_forearm=hold)
        a_ref = tm.P @ cd.a_reduced
        tau_r = dy.generalized_forces(tm, u_a, u_e, w) \
            - tm.damping_reduced * dy.reduced_velocity(tm, v)
        for solver in solvers:
            a, lam = solver.acceleration(q, v, tau_r)
            assert np.max(np.abs(a - a_ref)) < TOL, solver.method
            assert np.max(np.abs(lam - cd.lambda_pinocchio)) < TOL, solver.method
        # the accelerations satisfy the constraints (Eq. 14) and the coupling
        ct = cd.cj.terms
        assert ct is not None
        assert np.max(np.abs(ct.J @ a_ref + ct.gamma)) < 1e-9


def test_both_pinocchio_paths_agree(paper_model: TawexModel, rng: np.random.Generator) -> None:
    """c_a = 0: the KKT path with coupling rows == constraintDynamics on the locked model."""
    kkt = dy.ConstrainedDynamics(paper_model, True, method="kkt")
    cdy = dy.ConstrainedDynamics(paper_model, True, method="auto")
    assert cdy.method == "constraint_dynamics"
    q, v = random_closed_state(paper_model, rng, True)
    tau = rng.normal(size=20)
    a1, l1 = kkt.acceleration(q, v, tau)
    a2, l2 = cdy.acceleration(q, v, tau)
    assert np.max(np.abs(a1 - a2)) < 1e-9 and np.max(np.abs(l1 - l2)) < 1e-9


def test_drift_matches_pinocchio(paper_model: TawexModel, rng: np.random.Generator) -> None:
    """The hand-written drift γ == Pinocchio's own (γ = -J a of pin.constraintDynamics)."""
    tm = paper_model
    q, _ = random_closed_state(tm, rng, True)
    v = rng.normal(size=22)  # any velocity: the drift formula must hold off the manifold
    tau = rng.normal(size=22)
    cms, cds = tm.constraint_set(hold_forearm=True)
    data = tm.model.createData()
    pin.initConstraintDynamics(tm.model, data, cms, cds)
    a = pin.constraintDynamics(tm.model, data, q, v, tau, cms, cds)
    J = pin.getConstraintsJacobian(tm.model, data, cms, cds)
    ct = dy.constraint_terms(tm, q, v, hold_forearm=True)
    assert np.max(np.abs(ct.J - J)) < 1e-12
    assert np.max(np.abs(ct.gamma + J @ a)) < 1e-7 * max(1.0, np.max(np.abs(J @ a)))


def test_block_structure_eq11(coupled_model: TawexModel, rng: np.random.Generator) -> None:
    """Eq. 11 zero blocks (exact), J_λ,a,r = I, J_λ,a,s = J_w, J_λ,e,s = -J_e, Eq. 13."""
    tm = coupled_model
    q, v = random_closed_state(tm, rng, False)
    cj = dy.constraint_jacobians(tm, q, v)
    assert np.max(np.abs(cj.J_a[:6, :2])) < 1e-14 and np.max(np.abs(cj.J_a[6:, 2:])) < 1e-14
    assert np.max(np.abs(cj.J_e[:6, :6])) < 1e-14 and np.max(np.abs(cj.J_e[6:, 6:])) < 1e-14
    assert np.allclose(cj.J_a_r, np.eye(6), atol=1e-12)
    theta_a = np.linalg.pinv(tm.S) @ q[tm.q_wrist]
    assert np.allclose(cj.J_a_s, wrist_jacobian(tm.params.wrist, theta_a), atol=1e-9)
    assert np.allclose(cj.J_e_s, -exo_jacobian(tm.params.exo, q[tm.q_exo]), atol=1e-9)
    assert np.allclose(cj.J_e_r, -np.eye(6), atol=1e-9)
    G = dy.velocity_map(cj.J_a, cj.J_e)
    assert np.max(np.abs(G[:6, 2:])) < 1e-12 and np.max(np.abs(G[6:, :2])) < 1e-12
    # Eq. 12: the projected velocity satisfies q̇_e = Γ q̇_a
    v_r = dy.reduced_velocity(tm, v)
    assert np.allclose(v_r[dy.E_ORDER], G @ v_r[dy.A_ORDER], atol=1e-12)


@pytest.mark.parametrize("hold", [False, True], ids=["floating", "held"])
def test_input_jacobian_eq28_equals_kinematics(coupled_model: TawexModel, hold: bool,
                                               rng: np.random.Generator) -> None:
    """J_ε,u of Eq. 28 (both forms) == the kinematic J_eps_u to 1e-8."""
    tm = coupled_model
    for _ in range(3):
        q, v = random_closed_state(tm, rng, hold)
        theta_a = np.linalg.pinv(tm.S) @ q[tm.q_wrist]
        sol = solve_closure(tm.params, theta_a, q[tm.q_exo])
        wes = dy.wrist_error_system(tm, q, v, hold_forearm=hold)
        assert np.max(np.abs(wes.J_eps_u - sol.J_eps_u)) < TOL
        if not hold:  # second form: -J_ε J_h⁻ᵀ J_λ,aᵀ J_λ,e⁻ᵀ J_u,eᵀ
            cj = dy.constraint_jacobians(tm, q, v)
            base = pin.XYZQUATToSE3(q[tm.q_forearm])
            quat = q[tm.q_forearm][3:]
            J_h = dy.output_jacobian(base.rotation, quat, quat)
            JeuT = -wes.J_eps @ np.linalg.solve(J_h.T, cj.J_a.T @ np.linalg.solve(
                cj.J_e.T, dy.exo_input_jacobian().T))
            assert np.max(np.abs(JeuT.T - sol.J_eps_u)) < TOL


@pytest.mark.parametrize("c_a", [0.0, 0.37], ids=["ca0", "ca0.37"])
def test_inertias_spd_over_workspace(paper_params, c_a: float) -> None:
    """M (Eq. 16) and M_ε (Eq. 27, floating and held) are SPD on a 5 deg workspace grid."""
    from tawex_pin.model import build_model

    params = paper_params.with_overrides({"wrist.c_a": c_a})
    tm = build_model(params)
    g = solve_closure_grid(params, np.radians(np.arange(-45.0, 30.1, 5.0)),
                           np.radians(np.arange(-85.0, 85.1, 5.0)))
    assert g.valid.all()
    mats: dict[tuple[int, ...], list[np.ndarray]] = {}  # by shape
    for i, j in np.argwhere(g.valid):
        q = tm.q_from(np.array([g.rud[j], g.fe[i]]), g.theta_e[i, j])
        cd = dy.coupled_dynamics(tm, q, np.zeros(22))
        grid_point = [cd.M]
        for hold in (False, True):  # the floating system from the same reduction (no repeat)
            wes = dy.wrist_error_system(tm, q, hold_forearm=hold,
                                        coupled=None if hold else cd)
            grid_point += [wes.M_eps, wes.M_y]  # M_y: congruent to M (floating) / its wrist block
        for A in grid_point:
            mats.setdefault(A.shape, []).append(A)
    # every matrix checked at once per shape: the same element-wise test and, per matrix, the
    # same LAPACK call as one by one (the checks took ~10 % of the test one matrix at a time)
    worst = np.inf
    for stack in map(np.array, mats.values()):
        assert np.allclose(stack, stack.transpose(0, 2, 1), atol=1e-15)
        worst = min(worst, float(np.linalg.eigvalsh(stack)[:, 0].min()))
    assert worst > 0.0


def test_wrist_error_system_from_a_given_reduction(coupled_model: TawexModel,
                                                  rng: np.random.Generator) -> None:
    """``wrist_error_system(coupled=cd)`` with ``cd`` the reduction it would compute is bit
    for bit the system it computes itself (the route of the SPD grid test)."""
    import dataclasses

    tm = coupled_model
    for hold in (False, True):
        q, v = random_closed_state(tm, rng, hold)
        cd = dy.coupled_dynamics(tm, q, v, hold_forearm=hold)
        own = dy.wrist_error_system(tm, q, v, hold_forearm=hold)
        given = dy.wrist_error_system(tm, q, v, hold_forearm=hold, coupled=cd)
        for f in dataclasses.fields(own):
            a, b = getattr(own, f.name), getattr(given, f.name)
            assert a.shape == b.shape and a.tobytes() == b.tobytes(), f.name


def test_rnea_aba_round_trip(paper_model: TawexModel, rng: np.random.Generator) -> None:
    """rnea(q, v, aba(q, v, τ)) = τ to 1e-10 on the tree (closures open)."""
    m = paper_model.model
    data = m.createData()
    for _ in range(5):
        q = pin.integrate(m, pin.neutral(m), rng.normal(size=m.nv))
        v = rng.normal(size=m.nv)
        tau = rng.normal(size=m.nv)
        a = pin.aba(m, data, q, v, tau)
        assert np.max(np.abs(pin.rnea(m, data, q, v, a) - tau)) < 1e-10


def test_kinetic_energy_is_half_vMv(paper_model: TawexModel, rng: np.random.Generator) -> None:
    """Kinetic energy == ½ vᵀ M v (CRBA) and the reduced ½ v_rᵀ M_r v_r."""
    tm = paper_model
    q, v = random_closed_state(tm, rng, False)
    T, _ = dy.energy(tm, q, v)
    M = pin.crba(tm.model, tm.model.createData(), q)
    M = np.triu(M) + np.triu(M, 1).T
    assert T == pytest.approx(0.5 * v @ M @ v, rel=1e-12)
    sub = dy.subsystem_dynamics(tm, q, v)
    va, ve = sub.v_r[dy.A_ORDER], sub.v_r[dy.E_ORDER]
    assert T == pytest.approx(0.5 * (va @ sub.M_a @ va + ve @ sub.M_e @ ve), rel=1e-12)
    # and on the constraint manifold, ½ q̇_aᵀ M q̇_a (Eq. 16's M)
    cd = dy.coupled_dynamics(tm, q, v)
    assert T == pytest.approx(0.5 * va @ cd.M @ va, rel=1e-10)


@pytest.mark.parametrize("hold", [False, True], ids=["floating", "held"])
def test_inverse_dynamics_round_trip(coupled_model: TawexModel, hold: bool,
                                     rng: np.random.Generator) -> None:
    """u_a = inverse_dynamics(q̈_a) reproduces q̈_a through Eq. 16."""
    tm = coupled_model
    q, v = random_closed_state(tm, rng, hold)
    qdd = rng.normal(size=8)
    u = dy.inverse_dynamics(tm, q, v, qdd, hold_forearm=hold)
    cd = dy.coupled_dynamics(tm, q, v, u_a=u, hold_forearm=hold)
    n = 2 if hold else 8
    assert np.allclose(cd.qdd_a[:n], qdd[:n], atol=1e-9)


@pytest.mark.parametrize("hold", [False, True], ids=["floating", "held"])
def test_wrist_error_dynamics_eq30(coupled_model: TawexModel, hold: bool,
                                   rng: np.random.Generator) -> None:
    """With u_a of Eq. 21/29: M_ε ε̇_d = -M_ε (K_s ε_p + B_s ε_d) + J_ε,uᵀ u_e + J_ε J_h⁻ᵀ W_aᵀ w.

    (H_ε = 0 here: Ψ_n = 0, H_0 = 0 and diagonal K_a, B_a.) Also checks ÿ_a = r̈ + Ψ_a for the
    forearm outputs when it floats (Eq. 23 with w = u_e = 0 on those rows is not asserted).
    """
    tm = coupled_model
    q, v = random_closed_state(tm, rng, hold)
    ref = human.MuscleReference(theta=np.array([0.1, -0.2]), theta_dot=np.array([0.3, 0.1]),
                             theta_ddot=np.array([-1.0, 2.0]),
                             rho=q[tm.q_forearm][:3] + 0.01,
                             quat=q[tm.q_forearm][3:])
    u_a = human.muscle_input(tm, q, v, ref, hold_forearm=hold)
    _, u_e, w = _inputs(rng)
    cd = dy.coupled_dynamics(tm, q, v, u_a=u_a, u_e=u_e, w=w, hold_forearm=hold)
    theta = np.linalg.pinv(tm.S) @ q[tm.q_wrist]
    v_r = dy.reduced_velocity(tm, v)
    eps_p, eps_d = theta - ref.theta, v_r[dy.A_ORDER][:2] - ref.theta_dot
    eps_dd = cd.qdd_a[:2] - ref.theta_ddot
    wes = dy.wrist_error_system(tm, q, v, hold_forearm=hold, quat_r=ref.quat)
    lhs = wes.M_eps @ eps_dd
    rhs = (-wes.M_eps @ (wes.K_s @ eps_p + wes.B_s @ eps_d) + wes.J_eps_u.T @ u_e
           + wes.W_path @ w)
    assert np.max(np.abs(lhs - rhs)) < 1e-9


def test_eq15_force_and_subsystem_equations(paper_model: TawexModel,
                                            rng: np.random.Generator) -> None:
    """λ of Eq. 15 makes both subsystem equations (Eq. 6a, 7a) hold."""
    tm = paper_model
    q, v = random_closed_state(tm, rng, False)
    u_a, u_e, w = _inputs(rng)
    cd = dy.coupled_dynamics(tm, q, v, u_a, u_e, w)
    s, cj = cd.sub, cd.cj
    ra = s.M_a @ cd.qdd_a - (s.H_a + u_a + w + cj.J_a.T @ cd.lam)
    re = s.M_e @ cd.qdd_e - (s.H_e + dy.exo_input_jacobian().T @ u_e + cj.J_e.T @ cd.lam)
    assert np.max(np.abs(ra)) < 1e-10 and np.max(np.abs(re)) < 1e-10
    assert np.allclose(cj.J_a @ cd.qdd_a + cj.J_e @ cd.qdd_e + cj.kappa, 0.0, atol=1e-10)


def test_singular_configuration_raises(paper_params) -> None:
    """A closed but singular configuration gives DynamicsError on both routes."""
    tm, theta_e = singular_model(paper_params)
    q = tm.q_from(np.zeros(2), theta_e)
    assert dy.constraint_terms(tm, q, hold_forearm=True).residual_position < 1e-12
    with pytest.raises(DynamicsError, match="singular"):
        dy.coupled_dynamics(tm, q, np.zeros(22), hold_forearm=True)
    for method in ("kkt", "constraint_dynamics"):
        with pytest.raises(DynamicsError, match="singular"):
            dy.ConstrainedDynamics(tm, True, method=method).acceleration(q, np.zeros(22))


def test_bad_arguments(paper_model: TawexModel, coupled_model: TawexModel) -> None:
    """Clear errors for wrong methods, shapes and non-finite inputs."""
    with pytest.raises(DynamicsError, match="unknown method"):
        dy.ConstrainedDynamics(paper_model, method="nope")
    if coupled_model.params.wrist.c_a not in (0.0, 1.0):
        with pytest.raises(DynamicsError, match="c_a"):
            dy.ConstrainedDynamics(coupled_model, method="constraint_dynamics")
    D = dy.ConstrainedDynamics(paper_model)
    q = paper_model.q_from(np.zeros(2), solve_closure(paper_model.params,
                                                       np.zeros(2)).theta_e)
    with pytest.raises(DynamicsError, match="finite"):
        D.acceleration(q, np.full(22, np.nan))
    with pytest.raises(DynamicsError, match="2 or 8"):
        dy.generalized_forces(paper_model, u_a=np.zeros(3))
    with pytest.raises(DynamicsError, match="Baumgarte"):
        dy.constraint_terms(paper_model, q, baumgarte=-1.0)


def test_non_finite_or_misshaped_states_raise(paper_model: TawexModel,
                                              rng: np.random.Generator) -> None:
    """No silent NaN: every public function checks its state (and inputs, results)."""
    tm = paper_model
    q, v = random_closed_state(tm, rng, True)
    q_nan = q.copy()
    q_nan[tm.q_exo.start] = np.nan
    calls = {
        "coupled_dynamics": lambda qq, vv: dy.coupled_dynamics(tm, qq, vv),
        "constraint_terms": lambda qq, vv: dy.constraint_terms(tm, qq, vv),
        "subsystem_dynamics": lambda qq, vv: dy.subsystem_dynamics(tm, qq, vv),
        "energy": lambda qq, vv: dy.energy(tm, qq, vv),
        "project_velocity": lambda qq, vv: dy.project_velocity(tm, qq, vv),
        "wrist_error_system": lambda qq, vv: dy.wrist_error_system(tm, qq, vv),
    }
    for f in calls.values():
        for qq, vv, what in ((q_nan, v, "q"), (q, v * np.nan, "v"), (q[:5], v, "q")):
            with pytest.raises(DynamicsError, match=rf"^{what} (is not finite|must have shape)"):
                f(qq, vv)
    with pytest.raises(DynamicsError, match="qdd_a"):
        dy.inverse_dynamics(tm, q, v, np.full(8, np.nan), hold_forearm=True)
    with pytest.raises(DynamicsError, match="qdd_a"):
        dy.inverse_dynamics(tm, q, v, np.zeros(3), hold_forearm=True)
    with pytest.raises(DynamicsError, match="qdd_a"):
        dy.inverse_dynamics(tm, q, v, np.zeros(2), hold_forearm=False)
    # 2 entries (θ̈_a) and 8 entries give the same input with the forearm held
    u2 = dy.inverse_dynamics(tm, q, v, np.array([0.3, -0.2]), hold_forearm=True)
    u8 = dy.inverse_dynamics(tm, q, v, np.r_[0.3, -0.2, np.ones(6)], hold_forearm=True)
    assert np.array_equal(u2, u8)
    ref = human.MuscleReference(theta=np.array([np.nan, 0.0]), theta_dot=np.zeros(2),
                             theta_ddot=np.zeros(2))
    with pytest.raises(DynamicsError, match=r"ref\.theta"):
        human.muscle_input(tm, q, v, ref, hold_forearm=True)


def test_output_jacobian_and_rate_against_finite_differences(rng: np.random.Generator
                                                             ) -> None:
    """Eq. 17-19: ẏ = J_h q̇ and ÿ = J̇_h q̇ on a constant-body-velocity motion
    ``M(t) = M0 exp6(t ν)`` (so δ̈_a = 0 and θ̈_a = 0), by central differences."""
    M0 = pin.SE3(pin.exp3(rng.normal(size=3)), rng.normal(size=3))
    nu = rng.normal(size=6)
    thd = rng.normal(size=2)
    quat_r = pin.Quaternion(pin.exp3(rng.normal(size=3) * 0.3)).coeffs().copy()

    def y(t: float) -> np.ndarray:
        M = M0 * pin.exp6(pin.Motion(t * nu))
        quat = pin.Quaternion(M.rotation).coeffs()
        e = quat_multiply(quat, quat_conjugate(quat_r))
        if e[3] < 0:  # the same hemisphere as at t = 0
            e = -e
        return np.r_[t * thd, M.translation, e[:3]]

    quat0 = pin.Quaternion(M0.rotation).coeffs()
    if quat_multiply(quat0, quat_conjugate(quat_r))[3] < 0:
        quat0 = -quat0
    qd_a = np.r_[thd, nu]
    J_h = dy.output_jacobian(M0.rotation, quat0, quat_r)
    h = 1e-4
    yd_fd = (y(h) - y(-h)) / (2 * h)
    ydd_fd = (y(h) - 2 * y(0.0) + y(-h)) / h**2
    np.testing.assert_allclose(J_h @ qd_a, yd_fd, atol=1e-7)
    np.testing.assert_allclose(dy.output_jacobian_rate(M0.rotation, quat0, quat_r, qd_a),
                               ydd_fd, atol=1e-5)


def test_muscle_input_linearises_every_output(coupled_model: TawexModel,
                                              rng: np.random.Generator) -> None:
    """Eq. 21-23 (floating forearm, u_e = w = 0, H_0 = 0): the outputs follow
    ÿ_a = r̈_h + Ψ_a on all eight rows, the forearm's included."""
    tm = coupled_model
    q, v = random_closed_state(tm, rng, False)
    ref = human.MuscleReference(theta=np.array([0.1, -0.2]), theta_dot=np.array([0.3, 0.1]),
                             theta_ddot=np.array([-1.0, 2.0]),
                             rho=q[tm.q_forearm][:3] + 0.01,
                             quat=pin.Quaternion(pin.exp3(rng.normal(size=3) * 0.2))
                             .coeffs().copy())
    u_a = human.muscle_input(tm, q, v, ref)
    cd = dy.coupled_dynamics(tm, q, v, u_a=u_a)
    base = pin.XYZQUATToSE3(q[tm.q_forearm])
    quat = q[tm.q_forearm][3:]
    qd_a = dy.reduced_velocity(tm, v)[dy.A_ORDER]
    J_h = dy.output_jacobian(base.rotation, quat, ref.quat)
    ydd = J_h @ cd.qdd_a + dy.output_jacobian_rate(base.rotation, quat, ref.quat, qd_a)
    theta = np.linalg.pinv(tm.S) @ q[tm.q_wrist]
    e = quat_multiply(quat, quat_conjugate(ref.quat))
    eps_p = np.r_[theta - ref.theta, base.translation - ref.rho, e[:3]]
    eps_d = J_h @ qd_a - np.r_[ref.theta_dot, np.zeros(6)]
    K, B = tm.params.dynamics.human_stiffness, tm.params.dynamics.human_damping
    target = np.r_[ref.theta_ddot, np.zeros(6)] - K * eps_p - B * eps_d
    assert np.max(np.abs(ydd - target)) < 1e-8
