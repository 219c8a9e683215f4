"""Estimated input Jacobian Ĵ_eps_u (Eq. 37-38) against the truth chained into Euler coordinates."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from tawex_pin.exceptions import IdentificationError
from tawex_pin.identification import (
    compare_input_jacobian,
    estimated_input_jacobian,
    estimated_wrist_jacobian,
    euler_chart_jacobian,
    euler_coordinate_jacobian,
    theta_a_star_from_euler,
    true_input_jacobian_euler,
    true_wrist_jacobian_euler,
)
from tawex_pin.kinematics import solve_closure
from tawex_pin.params import WristParams
from tawex_pin.rotations import euler_zyx_from_matrix
from tawex_pin.wrist import wrist_transform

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
