"""Closure kinematics and the input Jacobian, checked against Pinocchio and finite differences."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

from tawex_pin.exceptions import ClosureError
from tawex_pin.kinematics.closure import (
    closure_residual,
    input_jacobian,
    solve_closure,
    solve_closure_grid,
)
from tawex_pin.kinematics.exo import exo_fk, exo_jacobian
from tawex_pin.kinematics.wrist import wrist_jacobian, wrist_transform


def test_neutral_closure_matches_conventions(coupled_model):
    sol = solve_closure(coupled_model.params, np.zeros(2))
    np.testing.assert_allclose(sol.theta_e, [-0.334, 0.751, -1.942, 1.190, 0.0, 0.334],
                               atol=1e-3)
    assert sol.residual < 1e-10


def test_closure_closes_in_pinocchio(coupled_model, rng):
    m = coupled_model
    for _ in range(5):
        theta_a = np.radians(rng.uniform([-40, -80], [25, 80]))
        sol = solve_closure(m.params, theta_a)
        q = m.q_from(theta_a, sol.theta_e, pin.SE3.Random())
        cms, cds = m.constraint_set()
        data = m.model.createData()
        pin.initConstraintDynamics(m.model, data, cms, cds)
        pin.forwardKinematics(m.model, data, q)
        for cm, cd in zip(cms, cds, strict=True):
            cm.calc(m.model, data, cd)
            assert np.linalg.norm(pin.log6(cd.c1Mc2).vector) < 1e-10


def test_whole_default_grid_closes(coupled_model):
    rud = np.radians(np.arange(-45.0, 30.5, 1.0))
    fe = np.radians(np.arange(-85.0, 85.5, 1.0))
    g = solve_closure_grid(coupled_model.params, rud, fe)
    assert g.valid.all()
    TA = np.stack(np.meshgrid(rud, fe), axis=-1)
    assert closure_residual(coupled_model.params, TA, g.theta_e).max() < 1e-10
    # the grid agrees with single-point continuation (same branch)
    for i, j in ((0, 0), (170, 75), (10, 60), (150, 5)):
        sol = solve_closure(coupled_model.params, TA[i, j])
        np.testing.assert_allclose(g.theta_e[i, j], sol.theta_e, atol=1e-9)
        np.testing.assert_allclose(g.J_eps_u[i, j], sol.J_eps_u, atol=1e-9)


def test_elbow_raised_branch(paper_params):
    from tawex_pin.kinematics.exo import exo_joint_frames

    for ta in ([0.0, 0.0], [0.4, 1.3], [-0.7, -1.3]):
        sol = solve_closure(paper_params, np.array(ta))
        _, p_L, _, _ = exo_joint_frames(paper_params.exo, sol.theta_e)
        assert p_L[2, 2] > 0.0  # L3 origin on the dorsal side of E1


def test_input_jacobian_equals_finite_difference(coupled_model, rng):
    params = coupled_model.params
    h = 1e-6
    for _ in range(6):
        theta_a = np.radians(rng.uniform([-40, -80], [25, 80]))
        sol = solve_closure(params, theta_a)
        fd = np.zeros((6, 2))
        for k in range(2):
            dp = np.zeros(2)
            dp[k] = h
            sp = solve_closure(params, theta_a + dp, theta_e0=sol.theta_e)
            sm = solve_closure(params, theta_a - dp, theta_e0=sol.theta_e)
            fd[:, k] = (sp.theta_e - sm.theta_e) / (2 * h)
        J = sol.J_eps_u
        assert np.linalg.norm(J - fd[:2]) <= 1e-6 * np.linalg.norm(J)
        np.testing.assert_allclose(sol.dtheta_e_dtheta_a, fd, atol=1e-6)


def test_exo_and_wrist_jacobians_match_pinocchio(coupled_model, rng):
    m = coupled_model
    data = m.model.createData()
    theta_a, theta_e = rng.uniform(-1, 1, 2), rng.uniform(-2, 2, 6)
    q = m.q_from(theta_a, theta_e)
    pin.computeJointJacobians(m.model, data, q)
    pin.updateFramePlacements(m.model, data)
    J_E2 = pin.getFrameJacobian(m.model, data, m.frame_ids["E2"], pin.ReferenceFrame.LOCAL)
    J_A2 = pin.getFrameJacobian(m.model, data, m.frame_ids["A2"], pin.ReferenceFrame.LOCAL)
    np.testing.assert_allclose(exo_jacobian(m.params.exo, theta_e), J_E2[:, m.v_exo],
                               atol=1e-12)
    np.testing.assert_allclose(wrist_jacobian(m.params.wrist, theta_a),
                               J_A2[:, m.v_wrist] @ m.S, atol=1e-12)
    R, p = exo_fk(m.params.exo, theta_e)
    E2 = data.oMf[m.frame_ids["E2"]]
    np.testing.assert_allclose(R, E2.rotation, atol=1e-12)
    np.testing.assert_allclose(p, E2.translation, atol=1e-12)
    _, pw = wrist_transform(m.params.wrist, theta_a)
    np.testing.assert_allclose(pw, data.oMf[m.frame_ids["A2"]].translation, atol=1e-12)


def test_unreachable_raises_with_residual_and_point(paper_params):
    far = paper_params.with_overrides({"wrist.d_S1": [0.0, 0.45, 0.0]})
    with pytest.raises(ClosureError) as info:
        solve_closure(far, np.zeros(2))
    assert info.value.reason == "unreachable"
    assert info.value.residual > 1e-3
    assert info.value.theta_a is not None
    # reachable at neutral, but not at large deviation when the hand is far
    mid = paper_params.with_overrides({"wrist.d_S3": [0.06, 0.15, 0.028]})
    solve_closure(mid, np.zeros(2))
    with pytest.raises(ClosureError) as info:
        solve_closure(mid, np.radians([-45.0, 0.0]))
    assert info.value.reason in ("unreachable", "joint_limit")
    assert "deg" in str(info.value)


def test_singular_closure_is_reported(paper_params):
    # theta_3 = 0 puts the three parallel joints 2-4 in line: J_e loses rank
    theta_e = np.array([0.1, 0.5, 0.0, 0.0, 0.2, 0.1])
    with pytest.raises(ClosureError) as info:
        input_jacobian(paper_params.exo, theta_e, np.ones((6, 2)))
    assert info.value.reason == "singular"
    # a wrist whose neutral pose is exactly that exo pose: the closure is singular
    R, p = exo_fk(paper_params.exo, theta_e)
    wrist = paper_params.with_overrides({"wrist.d_S1": p.tolist(), "wrist.R_S1": R.tolist(),
                                         "wrist.d_S2": [0, 0, 0], "wrist.d_S3": [0, 0, 0]})
    with pytest.raises(ClosureError) as info:
        solve_closure(wrist, np.zeros(2), theta_e0=theta_e)
    assert info.value.reason == "singular"
    assert "theta_a = [0.0, 0.0] deg" in str(info.value)


def test_grid_marks_unreachable_points_instead_of_failing(paper_params):
    mid = paper_params.with_overrides({"wrist.d_S3": [0.06, 0.15, 0.028]})
    rud = np.radians(np.arange(-45.0, 31.0, 5.0))
    fe = np.radians(np.arange(-85.0, 86.0, 5.0))
    g = solve_closure_grid(mid, rud, fe)
    assert g.valid.any() and not g.valid.all()
    assert np.isnan(g.theta_e[~g.valid]).all() and np.isnan(g.J_eps_u[~g.valid]).all()
    assert np.isfinite(g.J_eps_u[g.valid]).all()


def test_bad_theta_a_rejected(paper_params):
    with pytest.raises(ClosureError, match="finite"):
        solve_closure(paper_params, np.array([math.nan, 0.0]))


def test_bad_grid_and_guess_rejected(paper_params):
    from tawex_pin.exceptions import ParameterError

    ok = np.radians([-10.0, 0.0, 10.0])
    for bad in (np.array([]), np.radians([10.0, 0.0, -10.0]), np.array([0.0, np.nan]),
                np.zeros((2, 2))):
        with pytest.raises(ParameterError, match="strictly increasing"):
            solve_closure_grid(paper_params, bad, ok)
        with pytest.raises(ParameterError, match="strictly increasing"):
            solve_closure_grid(paper_params, ok, bad)
    with pytest.raises(ClosureError, match="theta_e0"):
        solve_closure(paper_params, np.zeros(2), theta_e0=np.zeros(3))


def test_non_finite_wrist_jacobian_raises(paper_params):
    """An estimated J_w with NaN (e.g. a failed identification) must not give NaN J_eps_u."""
    from tawex_pin.kinematics.closure import InputJacobianSolver

    sol = solve_closure(paper_params, np.radians([5.0, 10.0]))
    J_w = sol.J_w.copy()
    J_w[3, 1] = np.nan
    for call in (lambda: input_jacobian(paper_params.exo, sol.theta_e, J_w),
                 lambda: InputJacobianSolver()(sol.J_e, J_w),
                 lambda: input_jacobian(paper_params.exo, sol.theta_e[None], J_w[None])):
        with pytest.raises(ClosureError, match="not finite"):
            call()
    # and the fast single-pose path still equals the batched one on good input
    np.testing.assert_allclose(InputJacobianSolver()(sol.J_e, sol.J_w), sol.J_eps_u,
                               atol=1e-14)
