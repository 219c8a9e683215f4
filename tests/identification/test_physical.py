"""Physical wrist identification (Eq. 31-33 parameters by LM): Jacobians, gauge, exact recovery."""

from __future__ import annotations

import json

import numpy as np
import pytest

from tawex_pin.description.params import WristParams
from tawex_pin.exceptions import DataError, IdentificationError
from tawex_pin.identification import load_model
from tawex_pin.identification.choice import (
    choose_model,
    fit_any,
    load_any_model,
    save_any_model,
)
from tawex_pin.identification.fit import COND_UNIDENTIFIABLE
from tawex_pin.identification.jacobian import true_wrist_jacobian_euler
from tawex_pin.identification.physical import (
    PARAM_NAMES,
    PhysicalFitSettings,
    PhysicalWristModel,
    canonical_gauge,
    fit_physical,
    pack_params,
    pose_jacobians,
    pose_model,
    shift_gauge,
    unpack_params,
)
from tawex_pin.identification.synth import (
    random_trajectory,
    random_wrist,
    render_recording,
    synth_recording,
)
from tawex_pin.kinematics.wrist import wrist_transform
from tawex_pin.rotations import euler_zyx_from_matrix


@pytest.fixture(scope="module")
def wrist() -> WristParams:
    return random_wrist(np.random.default_rng(21), c_a=0.4)


def test_pose_model_matches_wrist_module(wrist) -> None:
    a = np.random.default_rng(1).uniform(-0.4, 0.4, (7, 2))
    th, d = pose_model(pack_params(wrist), a)
    R, d_ref = wrist_transform(wrist, a)
    np.testing.assert_allclose(th, euler_zyx_from_matrix(R), atol=1e-14)
    np.testing.assert_allclose(d, d_ref, atol=1e-15)
    w2 = unpack_params(pack_params(wrist))
    np.testing.assert_allclose(w2.R_S3, wrist.R_S3, atol=1e-14)


def test_analytic_jacobians_match_finite_differences(wrist) -> None:
    rng = np.random.default_rng(2)
    x = pack_params(wrist)
    a = rng.uniform(-0.4, 0.4, (5, 2))
    R_ref = tuple(np.asarray(r) for r in (wrist.R_S2, wrist.R_S1, np.eye(3)))
    x = x + rng.normal(0, 0.05, x.size)  # away from the reference rotations (J_r != I)
    _, Jx, Ja, _ = pose_jacobians(x, a, R_ref)
    h = 1e-6
    for k in range(x.size):
        e = np.zeros(x.size)
        e[k] = h
        fd = (np.concatenate(pose_model(x + e, a, R_ref), -1)
              - np.concatenate(pose_model(x - e, a, R_ref), -1)) / (2 * h)
        np.testing.assert_allclose(Jx[..., k], fd, atol=2e-8, err_msg=PARAM_NAMES[k])
    for k in range(2):
        e = np.zeros(2)
        e[k] = h
        fd = (np.concatenate(pose_model(x, a + e, R_ref), -1)
              - np.concatenate(pose_model(x, a - e, R_ref), -1)) / (2 * h)
        np.testing.assert_allclose(Ja[..., k], fd, atol=2e-8)


def test_gauge_shift_leaves_every_pose_unchanged(wrist) -> None:
    a = np.random.default_rng(3).uniform(-0.4, 0.4, (9, 2))
    delta = np.array([0.07, -0.05])
    w2 = shift_gauge(wrist, delta)
    R1, d1 = wrist_transform(wrist, a)
    R2, d2 = wrist_transform(w2, a - delta)
    np.testing.assert_allclose(R2, R1, atol=1e-14)
    np.testing.assert_allclose(d2, d1, atol=1e-15)
    wc, _ = canonical_gauge(wrist)
    R0 = wc.R_S1 @ wc.R_S2 @ wc.R_S3
    assert abs(R0[1, 0]) < 1e-12 and abs(R0[2, 1]) < 1e-12


def test_exact_data_recovers_the_true_wrist_to_1e_8(wrist) -> None:
    rec = render_recording(wrist, random_trajectory(np.random.default_rng(4), duration=3.0))
    fit, rep = fit_physical(rec.theta[::2], rec.d_w[::2], PhysicalFitSettings(prior=False))
    truth, _ = canonical_gauge(wrist)
    err = np.abs(pack_params(fit) - pack_params(truth))
    assert np.max(err) < 1e-8, dict(zip(PARAM_NAMES, err, strict=True))
    assert rep.verdict == "identifiable" and rep.rms_theta < 1e-10
    assert all(v == "identifiable" for v in rep.param_verdicts)


def test_true_model_predictions_equal_the_recorded_rates(wrist) -> None:
    """A PhysicalWristModel holding the truth predicts θ̇_y, ḋ_w and Ĵ_w exactly."""
    rec = render_recording(wrist, random_trajectory(np.random.default_rng(5), duration=1.0))
    m = PhysicalWristModel(wrist)
    assert rec.theta_dot is not None and rec.d_w_dot is not None
    assert rec.theta_a_true is not None
    np.testing.assert_allclose(m.predict_theta_y_dot(rec.theta, rec.theta_dot),
                               rec.theta_dot[:, 1], atol=1e-10)
    np.testing.assert_allclose(m.predict_d_w_dot(rec.theta, rec.theta_dot), rec.d_w_dot,
                               atol=1e-11)
    np.testing.assert_allclose(m.wrist_jacobian_euler(rec.theta[::20]),
                               true_wrist_jacobian_euler(wrist, rec.theta_a_true[::20]),
                               atol=1e-9)
    np.testing.assert_allclose(m.chart_inverse(rec.theta[::20]), rec.theta_a_true[::20],
                               atol=1e-10)


def test_noisy_fit_is_close_and_reports_errors() -> None:
    rec = synth_recording(8, noise="filtered", duration=4.0)
    m = fit_any(rec, "physical")
    assert isinstance(m, PhysicalWristModel) and m.report is not None
    truth = rec.wrist()
    assert truth is not None
    assert abs(m.wrist.c_a - truth.c_a) < 0.1
    assert np.all(np.isfinite(m.report.std_errors[m.report.std_errors < np.inf]))
    assert set(m.report.param_verdicts) <= {"identifiable", "weak", "unidentifiable"}
    test = synth_recording(9, wrist=truth, duration=4.0)
    from tawex_pin.identification.robust import relative_velocity_errors

    phys = relative_velocity_errors(m, [test])
    reg = relative_velocity_errors(fit_any(rec, "regression"), [test])
    # 4 s of filtered data: the physical fit beats the paper regression on both rates
    assert phys["rel_rmse_d_w_dot"] < 0.02 and phys["rel_rmse_d_w_dot"] < reg["rel_rmse_d_w_dot"]
    assert phys["rel_rmse_theta_y_dot"] < reg["rel_rmse_theta_y_dot"]


def test_bad_data_is_refused_before_fitting() -> None:
    rec = synth_recording(1, duration=1.0)
    th = rec.theta.copy()
    th[17, 1] = np.nan
    with pytest.raises(DataError, match="sample 17 is not finite"):
        fit_physical(th, rec.d_w)
    with pytest.raises(DataError, match="too few samples"):
        fit_physical(rec.theta[:20], rec.d_w[:20])


def test_frozen_wrist_is_unidentifiable() -> None:
    t = np.arange(400) * 0.005
    from tawex_pin.identification.data import Recording

    still = Recording(t=t, theta=np.zeros((400, 3)), d_w=np.full((400, 3), 0.05))
    with pytest.raises(IdentificationError, match="physical wrist identification failed"):
        fit_any(still, "physical")


def test_model_files_say_which_model(tmp_path) -> None:
    rec = synth_recording(3, duration=2.0)
    phys = fit_any(rec, "physical")
    reg = fit_any(rec, "regression")
    p1 = save_any_model(phys, tmp_path / "p.json")
    p2 = save_any_model(reg, tmp_path / "r.json")
    assert json.loads(p1.read_text())["model"] == "physical"
    assert json.loads(p2.read_text())["model"] == "regression"
    back = load_any_model(p1)
    assert isinstance(back, PhysicalWristModel)
    np.testing.assert_array_equal(pack_params(back.wrist), pack_params(phys.wrist))
    assert back.meta["model_choice"]["requested"] == "physical"
    assert type(load_any_model(p2)).__name__ == "FittedWristModel"
    with pytest.raises(DataError, match="not the regression"):
        load_model(p1)


def test_auto_choice_cross_validates_and_records_why() -> None:
    rec = synth_recording(6, noise="filtered", duration=3.0)
    cv = choose_model(rec, k=2)
    assert cv["choice"] == min(cv["mean_scores"], key=cv["mean_scores"].__getitem__)
    assert len(cv["scores"]["physical"]) == 2 and "cross-validation" in cv["reason"]
    # on a wrist of Eq. 31-33 with Sec. 6.1 noise the physical model predicts better
    assert cv["choice"] == "physical"


def test_auto_choice_keeps_the_regression_for_a_wrist_outside_eq_31() -> None:
    """A non-representable wrist: one rotation centre (F_d,1 exact) and a quadratic coupling
    ``θy = 0.3 θx² - 0.15 θz θx`` that no two-stage chain of Eq. 31-33 produces; the paper
    regression predicts it better and ``auto`` keeps it."""
    from tawex_pin.identification.data import Recording
    from tawex_pin.rotations import matrix_from_euler_zyx

    tr = random_trajectory(np.random.default_rng(12), duration=2.0)
    tz, tx = tr.theta_a[:, 0], tr.theta_a[:, 1]
    th = np.stack([tx, 0.3 * tx**2 - 0.15 * tz * tx, tz], -1)
    d = np.array([-0.006, 0.07, -0.04]) + matrix_from_euler_zyx(th) @ np.array([0.001, 0.06, 0.03])
    cv = choose_model(Recording(t=tr.t, theta=th, d_w=d), k=2)
    assert cv["choice"] == "regression", cv["mean_scores"]
    assert cv["mean_scores"]["physical"] > 3 * cv["mean_scores"]["regression"]


@pytest.mark.parametrize(("c_a", "noise", "prior"), [(0.4, 1e-3, True), (0.0, 0.0, False)])
def test_report_from_the_triangular_factor_equals_the_direct_svd(c_a, noise, prior) -> None:
    """The report's SVD of the tall scaled Jacobian's triangular factor (the default) gives the
    direct SVD's standard errors and condition number to 1e-10 relative. A rank-deficient
    problem (noise-free ``c_a = 0``, no prior, at the truth: condition number ~1e16, the
    smallest singular value is rounding on either route) gets the same verdicts.

    The SVDs, not the fit, are compared: 100 samples, LM started at the truth, at most 10
    evaluations."""
    from tawex_pin.identification.fit import LMSettings
    from tawex_pin.identification.physical import _fit_starts, _report

    rng = np.random.default_rng(31)
    w = random_wrist(rng, c_a=c_a)
    rec = render_recording(w, random_trajectory(rng, duration=1.0))
    th, d = rec.theta[::2] + rng.normal(0.0, noise, (100, 3)), rec.d_w[::2]
    x0 = pack_params(canonical_gauge(w)[0])
    settings = PhysicalFitSettings(prior=prior, lm=LMSettings(max_nfev=10))
    res, prob, x, c_bound, c_start = _fit_starts(th, d, settings, [(x0, c_a)], x0)
    new, old = (_report(prob, res, x, c_bound, c_start, th.shape[0], 0.0, [],
                        direct_svd=direct) for direct in (False, True))
    np.testing.assert_array_equal(np.isinf(new.std_errors), np.isinf(old.std_errors))
    fin = np.isfinite(old.std_errors)
    np.testing.assert_allclose(new.std_errors[fin], old.std_errors[fin], rtol=1e-10, atol=0)
    assert (new.verdict, new.param_verdicts) == (old.verdict, old.param_verdicts)
    if c_a > 0:
        assert old.scaled_condition_number < COND_UNIDENTIFIABLE
        assert new.scaled_condition_number == pytest.approx(old.scaled_condition_number,
                                                            rel=1e-10)
        assert new.reasons == old.reasons
    else:
        assert min(new.scaled_condition_number, old.scaled_condition_number) > 1e15
        assert new.verdict == "unidentifiable"


def test_closed_form_rate_inverse_equals_the_lapack_solve() -> None:
    """``E(Θ)^{-1} R_wᵀ`` of the fit's Jacobians: the closed form against the former route,
    the batched LAPACK solve, on poses up to |θy| = 1.4 rad."""
    from tawex_pin.identification.physical import _rate_inverse_rt
    from tawex_pin.rotations import euler_zyx_rate_matrix, matrix_from_euler_zyx

    rng = np.random.default_rng(41)
    theta = rng.uniform(-np.pi, np.pi, (500, 3))
    theta[:, 1] = rng.uniform(-1.4, 1.4, 500)
    R = matrix_from_euler_zyx(theta)
    old = np.linalg.solve(euler_zyx_rate_matrix(theta), np.swapaxes(R, -1, -2))
    new = _rate_inverse_rt(theta, R)
    scale = np.max(np.abs(old), axis=(-2, -1), keepdims=True)
    np.testing.assert_allclose(new / scale, old / scale, rtol=0, atol=1e-15)


def test_2x2_solve_equals_the_lapack_solve(wrist) -> None:
    """The latent-pose normal equations ``(J_aᵀ J_a) X = J_aᵀ J_x`` of a fit: Cramer's rule
    against the former route, the batched LAPACK solve (relative to the solution's size);
    a singular matrix still raises."""
    from tawex_pin.identification.physical import _solve_2x2

    rng = np.random.default_rng(42)
    a = rng.uniform(-0.6, 0.6, (400, 2))
    _, Jx, Ja, _ = pose_jacobians(pack_params(wrist), a)
    w = np.array([1 / 0.01] * 3 + [1 / 0.002] * 3)[:, None]
    Jx, Ja = Jx * w, Ja * w
    JaT = np.swapaxes(Ja, -1, -2)
    A, B = JaT @ Ja, JaT @ Jx
    old = np.linalg.solve(A, B)
    new = _solve_2x2(A, B)
    scale = np.max(np.abs(old), axis=(-2, -1), keepdims=True)
    np.testing.assert_allclose(new / scale, old / scale, rtol=0, atol=1e-13)
    with pytest.raises(np.linalg.LinAlgError):
        _solve_2x2(np.ones((1, 2, 2)), np.ones((1, 2, 3)))


def test_single_blas_products_and_cross_equal_the_stacked_ones() -> None:
    """The chain's products with one constant 3×3 factor as single BLAS calls, and the
    axis-free cross product: bitwise the stacked ``@`` and ``np.cross`` they replace."""
    from tawex_pin.identification.physical import _cross_columns, _left, _right
    from tawex_pin.rotations import cross3, exp3, rot_x

    rng = np.random.default_rng(43)
    A = exp3(rng.normal(0.0, 0.3, 3))
    B = exp3(rng.normal(0.0, 0.3, (300, 3)))
    v = rng.normal(0.0, 0.01, 3)
    for left in (A, np.eye(3)):  # the identity: exact zeros (their signs included)
        new = _left(left, B)
        old = np.broadcast_to(left, B.shape) @ B
        assert np.array_equal(new, old) and np.array_equal(np.signbit(new), np.signbit(old))
        u = rng.uniform(-0.5, 0.5, 300)
        assert np.array_equal(new @ rot_x(u), old @ rot_x(u))  # a strided view, then stacked
    for right in (A, v, np.eye(3)):
        new, old = _right(B, right), B @ right
        assert np.array_equal(new, old) and np.array_equal(np.signbit(new), np.signbit(old))
    a, b = rng.normal(size=(300, 3)), rng.normal(size=(300, 3))
    assert np.array_equal(cross3(a, b), np.cross(a, b))
    for cols in (A, B):
        assert np.array_equal(_cross_columns(cols, b),
                              np.cross(cols, b[..., None], axisa=-2, axisb=-2, axisc=-2))
