"""Estimated input Jacobian Ĵ_eps_u (Eq. 37-38) against the truth chained into Euler coordinates."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from tawex_pin.description.params import WristParams
from tawex_pin.exceptions import IdentificationError
from tawex_pin.identification.fit import FittedWristModel
from tawex_pin.identification.jacobian import (
    SinglePoseWristJacobian,
    compare_input_jacobian,
    estimated_input_jacobian,
    estimated_wrist_jacobian,
    euler_chart_jacobian,
    euler_coordinate_jacobian,
    theta_a_star_from_euler,
    true_input_jacobian_euler,
    true_wrist_jacobian_euler,
)
from tawex_pin.identification.models import ConstraintModel, TranslationModel, _zyx_angles
from tawex_pin.kinematics.closure import solve_closure
from tawex_pin.kinematics.wrist import wrist_transform
from tawex_pin.rotations import (
    euler_zyx_from_matrix,
    euler_zyx_rate_matrix,
    matrix_from_euler_zyx,
    zyx_matrix,
    zyx_rate_matrix,
)

POSES = np.arange(0, 2000, 100)  # 20 poses of the test trajectory

EXACT = [(0.0, "paper"), (1.0, "extended")]


@pytest.mark.parametrize("ca, kind", EXACT)
def test_estimated_wrist_jacobian_is_exact_for_representable_wrists(ca, kind, ideal_data,
                                                                    ideal_fits) -> None:
    test = ideal_data[ca][1]
    est = estimated_wrist_jacobian(ideal_fits[(ca, kind)], test.theta[POSES])
    true = true_wrist_jacobian_euler(WristParams(c_a=ca), test.theta_a_true[POSES])
    assert est.shape == (20, 6, 2)
    np.testing.assert_allclose(est, true, atol=1e-6)


@pytest.mark.parametrize("ca, kind", EXACT)
def test_estimated_input_jacobian_recovered_to_1e_4(ca, kind, ideal_data, ideal_fits,
                                                   id_params) -> None:
    test = ideal_data[ca][1]
    params = dataclasses.replace(id_params, wrist=WristParams(c_a=ca))
    cmp = compare_input_jacobian(ideal_fits[(ca, kind)], params, test.theta_a_true[POSES])
    assert cmp.J_est.shape == (20, 2, 2)
    assert cmp.max_abs_error < 1e-4, cmp.summary()
    # and the Jacobian is far from trivial there (the comparison means something)
    assert np.min(np.linalg.norm(cmp.J_true, axis=(1, 2))) > 0.1


def test_paper_constraint_model_misses_fe_rud_by_more_than_1e_4(ideal_data, ideal_fits,
                                                                 id_params) -> None:
    """Honest limitation: with Eq. 44 alone the FE-RUD wrist's Ĵ_eps_u is ~1e-3..1e-2 off."""
    test = ideal_data[1.0][1]
    params = dataclasses.replace(id_params, wrist=WristParams(c_a=1.0))
    cmp = compare_input_jacobian(ideal_fits[(1.0, "paper")], params, test.theta_a_true[POSES])
    assert 1e-4 < cmp.max_abs_error < 5e-2


def test_euler_chart_is_identity_for_the_ideal_rud_fe_wrist(rng) -> None:
    ta = rng.uniform([-0.3, -0.5], [0.3, 0.5], (10, 2))
    C = euler_chart_jacobian(WristParams(c_a=0.0), ta)
    np.testing.assert_allclose(C, np.broadcast_to(np.eye(2), C.shape), atol=1e-12)
    C1 = euler_chart_jacobian(WristParams(c_a=1.0), ta)
    assert np.max(np.abs(C1 - np.eye(2))) > 1e-2  # FE-RUD: θ_a* and [θz, θx] differ


def test_true_euler_jacobian_matches_closure_finite_differences(random_params) -> None:
    """J_eps_u(θ_a*) C^{-1} predicts Δθ_e for a change Δ[θz, θx] computed independently."""
    ta0 = np.array([0.15, -0.25])
    J, th_e = true_input_jacobian_euler(random_params, ta0[None])
    h = 1e-6

    def euler_coords(ta: np.ndarray) -> np.ndarray:
        R, _ = wrist_transform(random_params.wrist, ta)
        th = euler_zyx_from_matrix(R)
        return np.array([th[2], th[0]])

    for d in (np.array([1.0, 0.0]), np.array([0.3, 1.0])):
        e_p = solve_closure(random_params, ta0 + h * d, th_e[0]).theta_e
        e_m = solve_closure(random_params, ta0 - h * d, th_e[0]).theta_e
        d_euler = euler_coords(ta0 + h * d) - euler_coords(ta0 - h * d)
        np.testing.assert_allclose((e_p - e_m)[:2], J[0] @ d_euler, atol=1e-8)


def test_random_wrist_jacobian_accuracy(random_case, random_params) -> None:
    test = random_case["test"]
    errs = {}
    for v, m in random_case["fits"].items():
        cmp = compare_input_jacobian(m, random_params, test.theta_a_true[POSES])
        errs[v] = np.median(cmp.relative_errors)
        # the θ_e used for the estimate is the true closure, the same as the truth's
        np.testing.assert_allclose(
            estimated_input_jacobian(m, random_params.exo, cmp.theta, cmp.theta_e), cmp.J_est)
    assert errs["noise_free"] < 0.02, errs
    assert all(e < 0.05 for e in errs.values()), errs


def test_theta_a_star_recovered_from_euler_angles(random_case) -> None:
    test = random_case["test"]
    ta = theta_a_star_from_euler(random_case["wrist"], test.theta[POSES])
    np.testing.assert_allclose(ta, test.theta_a_true[POSES], atol=1e-10)


def test_degenerate_fitted_constraint_is_an_error(random_case) -> None:
    """R_p = R_x(π) makes ∂F_Θ/∂θy = 0 at Θ = 0: the model cannot give θ̇y there."""
    m = random_case["fits"]["noise_free"]
    p = np.zeros_like(m.p_theta)
    p[0] = math.pi
    bad = dataclasses.replace(m, report_theta=dataclasses.replace(m.report_theta, params=p))
    assert not np.all(np.isfinite(bad.J_F_theta(np.zeros((1, 3)))))
    with pytest.raises(IdentificationError, match="does not determine θy"):
        euler_coordinate_jacobian(bad, np.zeros((1, 3)))


# -- the single-pose path (real-time controllers) against the batched functions --------------


def _with_params(m: FittedWristModel, translation: TranslationModel, constraint: ConstraintModel,
                 p_d: np.ndarray, p_theta: np.ndarray) -> FittedWristModel:
    return dataclasses.replace(
        m, translation=translation, constraint=constraint,
        report_d=dataclasses.replace(m.report_d, params=p_d),
        report_theta=dataclasses.replace(m.report_theta, params=p_theta))


def _models(ideal_fits, random_case) -> list[FittedWristModel]:
    """Every fit of the fixtures, and random parameters for every model structure."""
    fits = [*ideal_fits.values(), *random_case["fits"].values()]
    rng = np.random.default_rng(99)
    base = fits[0]
    out = list(fits)
    for c_d in [(0.0, 0.0), (0.3, 0.0), (0.0, 0.7), (1.0, 0.2)]:
        for kw in [{}, {"c_theta": (0.1, 0.0, 0.5)}, {"c_q": 0.3},
                   {"c_theta": (0.0, 0.3, 0.0), "c_q": 1.0}]:
            tm, cm = TranslationModel(*c_d), ConstraintModel(**kw)
            p_d = rng.normal(scale=0.05, size=tm.n_params)
            p_theta = rng.normal(scale=0.3, size=cm.n_params)
            p_theta[0] = 0.2  # keep θy determined over the test poses (see the degenerate test)
            out.append(_with_params(base, tm, cm, p_d, p_theta))
    return out


def test_single_pose_wrist_jacobian_equals_the_batched_one(ideal_fits, random_case) -> None:
    rng = np.random.default_rng(5)
    theta = rng.uniform([-0.8, -0.4, -0.6], [0.8, 0.4, 0.6], (40, 3))
    for m in _models(ideal_fits, random_case):
        batched = estimated_wrist_jacobian(m, theta)
        one = SinglePoseWristJacobian(m)
        single = np.stack([one(th) for th in theta])
        assert single.shape == (40, 6, 2)
        np.testing.assert_allclose(single, batched, rtol=0, atol=1e-12)
        # the two halves of the model, each against its batched method
        tp = m.translation.single_pose(m.p_d)
        cp = m.constraint.single_pose(m.p_theta)
        for th in theta[:5]:
            c, s = np.cos(th), np.sin(th)
            R = zyx_matrix(c[0], s[0], c[1], s[1], c[2], s[2])
            E = zyx_rate_matrix(c[0], s[0], c[1], s[1])
            np.testing.assert_allclose(np.reshape(tp.theta_jacobian(th, s, c, R, E), (3, 3)),
                                       m.J_F_d(th), rtol=0, atol=1e-12)
            np.testing.assert_allclose(cp.theta_gradient(R, E),
                                       m.constraint.theta_gradient(th, m.p_theta),
                                       rtol=0, atol=1e-12)
            np.testing.assert_allclose(cp.rate_jacobian(R, E), m.J_F_theta(th), rtol=0,
                                       atol=1e-12)


def test_scalar_rotation_helpers_equal_rotations_module(rng) -> None:
    """The single-pose twins of rotations.py give its numbers."""
    for th in rng.uniform(-3.0, 3.0, (50, 3)) * [1.0, 0.5, 1.0]:
        c, s = np.cos(th), np.sin(th)
        R = matrix_from_euler_zyx(th)
        np.testing.assert_allclose(np.reshape(zyx_matrix(c[0], s[0], c[1], s[1], c[2], s[2]),
                                              (3, 3)), R, rtol=0, atol=1e-15)
        np.testing.assert_allclose(np.reshape(zyx_rate_matrix(c[0], s[0], c[1], s[1]), (3, 3)),
                                   euler_zyx_rate_matrix(th), rtol=0, atol=1e-15)
        np.testing.assert_allclose(_zyx_angles(R[0, 0], R[1, 0], R[2, 0], R[2, 1], R[2, 2]),
                                   euler_zyx_from_matrix(R), rtol=0, atol=1e-14)
    # |θy| = π/2 rounding beyond ±1 is clipped as in euler_zyx_from_matrix
    assert _zyx_angles(0.0, 0.0, -1.0 - 1e-16, 0.0, 0.0)[1] == euler_zyx_from_matrix(
        np.array([[0.0, 0, 0], [0, 0, 0], [-1.0 - 1e-16, 0, 0]]))[1]


def test_single_pose_errors_match_the_batched_ones(random_case) -> None:
    m = random_case["fits"]["noise_free"]
    p = np.zeros_like(m.p_theta)
    p[0] = math.pi
    bad = dataclasses.replace(m, report_theta=dataclasses.replace(m.report_theta, params=p))
    with pytest.raises(IdentificationError, match="does not determine θy"):
        SinglePoseWristJacobian(bad)(np.zeros(3))
    one = SinglePoseWristJacobian(m)
    with pytest.raises(IdentificationError, match="finite"):
        one(np.array([0.1, math.nan, 0.0]))
    with pytest.raises(IdentificationError, match="shape"):
        one(np.zeros((1, 3)))
    assert one.model is m


def test_scalar_twins_live_in_rotations() -> None:
    """One implementation: the single-pose kernels of models.py are those of rotations.py."""
    from tawex_pin import rotations
    from tawex_pin.identification import models

    assert models.zyx_matrix is rotations.zyx_matrix
    assert models.zyx_rate_matrix is rotations.zyx_rate_matrix
    assert models._zyx_angles is rotations.zyx_angles
