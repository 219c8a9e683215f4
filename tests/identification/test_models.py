"""The regression models F_d and F_Θ (Eq. 35-45): structure, analytic Jacobians, special cases."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tawex_pin.exceptions import ParameterError
from tawex_pin.identification.models import PAPER_C_THETA, ConstraintModel, TranslationModel
from tawex_pin.rotations import euler_zyx_from_matrix, matrix_from_euler_zyx, rot_x, rot_z

H = 1e-6


def _fd(f, x: np.ndarray) -> np.ndarray:
    """Central differences of ``f`` with respect to the last axis of ``x`` (one column each)."""
    cols = []
    for k in range(x.shape[-1]):
        e = np.zeros_like(x)
        e[..., k] = H
        cols.append((f(x + e) - f(x - e)) / (2 * H))
    return np.stack(cols, axis=-1)


@pytest.fixture()
def thetas(rng: np.random.Generator) -> np.ndarray:
    return rng.uniform([-0.6, -0.4, -0.5], [0.6, 0.4, 0.5], (40, 3))


def test_parameter_counts_follow_eq_39_40_44() -> None:
    assert TranslationModel().n_params == 6  # Eq. 57: F_d,1 only
    assert TranslationModel(1.0, 1.0).n_params == 6 + 4 * 9
    assert TranslationModel(0.5, 0.0).param_names()[6] == "P_d3[0,0]"
    assert ConstraintModel().n_params == 3 + 3 * 2  # p_Θ,1 and three 2-vectors
    assert ConstraintModel(c_theta=(0.1, 0.0, 0.0)).n_params == 5
    assert ConstraintModel(c_q=0.5).n_params == 10
    assert ConstraintModel().c_theta == PAPER_C_THETA == (0.1, 0.01, 0.01)


@pytest.mark.parametrize("bad", [-0.1, 1.5, math.nan])
def test_scaling_constants_must_lie_in_unit_interval(bad: float) -> None:
    with pytest.raises(ParameterError, match="c_d2"):
        TranslationModel(c_d2=bad)
    with pytest.raises(ParameterError, match=r"c_theta\[1\]"):
        ConstraintModel(c_theta=(0.1, bad, 0.01))


@pytest.mark.parametrize("c", [(0.0, 0.0), (0.3, 0.0), (0.0, 0.7), (1.0, 0.2)])
def test_translation_jacobians_match_finite_differences(c, thetas, rng) -> None:
    m = TranslationModel(*c)
    p = rng.normal(scale=0.05, size=m.n_params)
    Jp = m.param_jacobian(thetas, p)
    assert Jp.shape == (40, 3, m.n_params)
    fd = np.stack([(m.evaluate(thetas, p + H * e) - m.evaluate(thetas, p - H * e)) / (2 * H)
                   for e in np.eye(m.n_params)], axis=-1)
    np.testing.assert_allclose(Jp, fd, atol=1e-8)
    Jt = m.theta_jacobian(thetas, p)
    np.testing.assert_allclose(Jt, _fd(lambda th: m.evaluate(th, p), thetas), atol=1e-8)


@pytest.mark.parametrize("model", [ConstraintModel(), ConstraintModel(c_theta=(0.1, 0.0, 0.5)),
                                   ConstraintModel(c_q=0.3)], ids=["eq57", "partial", "ext"])
def test_constraint_jacobians_match_finite_differences(model, thetas, rng) -> None:
    p = rng.normal(scale=0.3, size=model.n_params)
    Jp = model.param_jacobian(thetas, p)
    fd = np.stack([(model.evaluate(thetas, p + H * e) - model.evaluate(thetas, p - H * e))
                   / (2 * H) for e in np.eye(model.n_params)], axis=-1)
    np.testing.assert_allclose(Jp, fd, atol=1e-8)
    g = model.theta_gradient(thetas, p)
    np.testing.assert_allclose(g, _fd(lambda th: model.evaluate(th, p), thetas), atol=1e-8)
    Jc = model.penalty_jacobian(p)
    fdc = np.stack([(model.penalty_residuals(p + H * e) - model.penalty_residuals(p - H * e))
                    / (2 * H) for e in np.eye(model.n_params)], axis=-1)
    np.testing.assert_allclose(Jc, fdc, atol=1e-8)


@settings(max_examples=25, deadline=None)
@given(st.lists(st.floats(-0.5, 0.5), min_size=3, max_size=3),
       st.lists(st.floats(-20.0, 20.0), min_size=6, max_size=6))
def test_constraint_parameter_jacobian_property(p1: list[float], coef: list[float]) -> None:
    """Any preset rotation / coefficients: the analytic ∂F/∂p_Θ,1 matches differences."""
    model = ConstraintModel()
    p = np.array(p1 + coef)
    th = np.array([[0.3, -0.1, 0.2], [-0.4, 0.05, -0.3], [0.1, 0.2, 0.4]])
    fd = np.stack([(model.evaluate(th, p + H * e) - model.evaluate(th, p - H * e)) / (2 * H)
                   for e in np.eye(model.n_params)], axis=-1)
    np.testing.assert_allclose(model.param_jacobian(th, p), fd, atol=2e-7)


def test_f_theta_1_is_minus_quaternion_y_of_preset_frame(rng) -> None:
    """Eq. 41: F_Θ,1 = Re([0 0 1 0] ⊗ ξ̄_p ⊗ ξ_Θ) = -y of the quaternion of R_p^T R_Θ."""
    model = ConstraintModel(c_theta=(0.0, 0.0, 0.0))
    p = np.array([0.1, -0.2, 0.05])
    th = rng.uniform(-0.5, 0.5, (20, 3))
    Rp = model.preset_rotation(p)
    R = Rp.T @ matrix_from_euler_zyx(th)
    # quaternion y from the matrix (w > 0 branch)
    w = 0.5 * np.sqrt(1 + np.trace(R, axis1=-2, axis2=-1))
    y = (R[:, 0, 2] - R[:, 2, 0]) / (4 * w)
    np.testing.assert_allclose(model.evaluate(th, p), -y, atol=1e-14)


def test_eq_43_with_cb_1_is_exactly_the_rud_fe_constraint(rng) -> None:
    """Eq. 43 (c_b = 1, R_p = I) vanishes exactly on R_z R_x and not off it."""
    model = ConstraintModel()
    p = np.zeros(model.n_params)
    p[3] = 1.0 / model.c_theta[0]  # c_Θ,2 p_Θ,2[0] = c_b = 1
    a, b = rng.uniform(-0.5, 0.5, (2, 50))
    on = euler_zyx_from_matrix(rot_z(b) @ rot_x(a))
    assert np.max(np.abs(model.evaluate(on, p))) < 1e-15
    off = on + np.array([0.0, 0.05, 0.0])
    assert np.min(np.abs(model.evaluate(off, p))) > 1e-3
    # the implicit θy is 0 and θ̇y = 0 for any [θ̇z, θ̇x]
    np.testing.assert_allclose(model.solve_theta_y(on[:, 0], on[:, 2], p), 0.0, atol=1e-13)
    np.testing.assert_allclose(model.rate_jacobian(on, p), 0.0, atol=1e-13)


def test_extension_term_represents_both_sequences_exactly(rng) -> None:
    """F_Θ,q: ξy = ±ξx ξz/ξw on R_z R_x (+) and R_x R_z (-); Eq. 44 alone cannot do FE-RUD."""
    model = ConstraintModel(c_theta=(0.0, 0.0, 0.0), c_q=0.5)
    a, b = rng.uniform(-0.5, 0.5, (2, 50))
    for R, sign in ((rot_z(b) @ rot_x(a), 1.0), (rot_x(a) @ rot_z(b), -1.0)):
        p = np.array([0.0, 0.0, 0.0, sign / model.c_q])
        assert np.max(np.abs(model.evaluate(euler_zyx_from_matrix(R), p))) < 1e-15
    # the Eq. 44 bases cannot: best linear fit of ξy on the FE-RUD surface leaves ~1e-3
    th = euler_zyx_from_matrix(rot_x(a) @ rot_z(b))
    paper = ConstraintModel()
    G = paper.param_jacobian(th, np.zeros(paper.n_params))[:, 3:]
    f1 = paper.evaluate(th, np.zeros(paper.n_params))
    coef, *_ = np.linalg.lstsq(G, -f1, rcond=None)
    assert np.max(np.abs(G @ coef + f1)) > 1e-4


def test_bound_penalty_is_eq_45(rng) -> None:
    model = ConstraintModel(bound_rotation=2.0, bound_coefficient=0.5)
    p = rng.normal(size=model.n_params)
    cc = np.array([2.0] * 3 + [0.5 * 0.1] * 2 + [0.5 * 0.01] * 4)
    np.testing.assert_allclose(model.bound_constants(), cc)
    assert model.penalty(p) == pytest.approx(np.sum(np.sinh(p * cc) ** 10), rel=1e-12)
    assert ConstraintModel(bound_rotation=0, bound_coefficient=0).penalty_residuals(p).size == 0


def test_translation_model_is_ball_joint_for_f_d1() -> None:
    """Eq. 40: F_d,1 = p_d,1 + R_Θ p_d,2."""
    m = TranslationModel()
    p = np.array([0.01, 0.02, 0.03, 0.0, 0.1, 0.0])
    th = np.array([0.2, -0.1, 0.3])
    expect = p[:3] + matrix_from_euler_zyx(th) @ p[3:]
    np.testing.assert_allclose(m.evaluate(th, p), expect, atol=1e-15)
