"""The staged F_Θ fit (LM, variable-projection Newton, LM) against the plain LM route.

Recordings of the Sec. 6.1 study (root seed 2020, drawn as ``run_study`` draws them): the
route with the Newton stage must reach the plain LM route's cost (``new <= old (1 + 1e-6)``)
and its predictions; fits that converge within ``newton_after`` evaluations are bitwise today's.
"""

from __future__ import annotations

import functools

import numpy as np
import pytest

from tawex_pin.exceptions import ParameterError
from tawex_pin.identification.constraint_kernel import ConstraintKernel
from tawex_pin.identification.data import Recording
from tawex_pin.identification.fit import FittedWristModel, LMSettings, fit_constraint, fit_wrist
from tawex_pin.identification.models import ConstraintModel
from tawex_pin.identification.projected import projected_newton
from tawex_pin.identification.study import StudyConfig
from tawex_pin.identification.synth import (
    random_trajectory,
    random_wrist,
    render_recording,
    training_variants,
)
from tawex_pin.rotations import matrix_from_euler_zyx

PLAIN = LMSettings(newton_after=None)
#: Stated tolerances of the comparison (measured differences: cost 1e-11 relative, θ̇_y 1.3e-7
#: rad/s, θ_y 3e-8 rad, F_Θ 1.2e-8, against fit errors of 3e-3..3e-2 rad/s).
COST_RTOL = 1e-6
THETA_Y_DOT_ATOL = 1e-5  # rad/s
THETA_Y_ATOL = 1e-6  # rad
F_THETA_ATOL = 1e-6


_STUDY = StudyConfig()  # one configuration: its preset is loaded once for all the cases


@functools.cache
def _study_case(index: int, variant: str) -> tuple[Recording, Recording]:
    """Training recording ``variant`` of wrist ``index`` of the default study, and a test
    (made once per case; the tests only read them)."""
    cfg = _STUDY
    wrists, _ = np.random.SeedSequence(cfg.seed).spawn(2)
    rng = np.random.default_rng(wrists.spawn(cfg.n_wrists)[index])
    wrist = cfg.draw_wrist(rng)
    train = training_variants(rng, wrist, duration=cfg.duration, rate=cfg.rate)
    test = render_recording(wrist, random_trajectory(np.random.default_rng(5)))
    return train[variant], test


@functools.cache
def _plain_fit(index: int, variant: str) -> FittedWristModel:
    """The plain LM fit (``newton_after=None``) of a study case, made once: several tests
    compare against it (its ``report_theta`` is ``fit_constraint(rec.theta, settings=PLAIN)``,
    which fit_wrist calls)."""
    rec, _ = _study_case(index, variant)
    return fit_wrist(rec, settings=PLAIN, strict=False)


def _assert_same_model(new: FittedWristModel, old: FittedWristModel, test: Recording) -> None:
    assert test.theta_dot is not None
    assert new.report_theta.cost <= old.report_theta.cost * (1.0 + COST_RTOL)
    np.testing.assert_array_equal(new.p_d, old.p_d)  # F_d is not touched
    np.testing.assert_allclose(new.predict_theta_y_dot(test.theta, test.theta_dot),
                               old.predict_theta_y_dot(test.theta, test.theta_dot),
                               rtol=0, atol=THETA_Y_DOT_ATOL)
    np.testing.assert_allclose(new.solve_theta(test.theta_a)[:, 1],
                               old.solve_theta(test.theta_a)[:, 1], rtol=0, atol=THETA_Y_ATOL)
    np.testing.assert_allclose(new.constraint_residual(test.theta),
                               old.constraint_residual(test.theta), rtol=0, atol=F_THETA_ATOL)
    assert new.verdict == old.verdict


@pytest.mark.parametrize(("index", "variant"), [(4, "noisy"), (40, "noisy"),
                                                (49, "noise_free")])
def test_newton_stage_reaches_the_plain_lm_fit(index: int, variant: str) -> None:
    """The study's slowest fits (LM needs 150-180 evaluations): same cost and predictions."""
    rec, test = _study_case(index, variant)
    old = _plain_fit(index, variant)
    new = fit_wrist(rec, strict=False)
    assert old.report_theta.nfev > 60 and old.report_theta.converged
    # the Newton stage ran, and converged in fewer evaluations than plain LM
    assert "variable-projection Newton" in new.report_theta.message
    assert new.report_theta.converged
    assert new.report_theta.nfev < old.report_theta.nfev
    _assert_same_model(new, old, test)


@pytest.mark.parametrize(("index", "variant"), [(0, "noisy"), (1, "filtered")])
def test_fits_within_the_switch_match_plain_lm(index: int, variant: str) -> None:
    """Converged within 60 evaluations: the same LM run on the faster residuals (equal to
    1e-15), so the same iterations and the same model."""
    rec, test = _study_case(index, variant)
    old = _plain_fit(index, variant)
    new = fit_wrist(rec, strict=False)
    assert new.report_theta.nfev <= 60 and new.report_theta.converged
    assert (new.report_theta.nfev, new.report_theta.message) == (old.report_theta.nfev,
                                                                 old.report_theta.message)
    _assert_same_model(new, old, test)


@pytest.mark.parametrize("model", [ConstraintModel(), ConstraintModel(c_q=0.1),
                                   ConstraintModel(c_theta=(0.1, 0.0, 0.01), bound_rotation=0.0)])
def test_kernel_equals_the_model(model: ConstraintModel) -> None:
    """ConstraintKernel (the fit's residuals) = ConstraintModel.evaluate / param_jacobian and
    the Eq. 45 penalty rows, for each model structure, also with a cached geometry."""
    rec, _ = _study_case(2, "noisy")
    th = rec.theta
    R = matrix_from_euler_zyx(th)
    kernel = ConstraintKernel(model, R)
    rng = np.random.default_rng(3)
    for _ in range(3):
        p = rng.normal(size=model.n_params) * np.r_[[0.3] * 3, [50.0] * (model.n_params - 3)]
        r = np.concatenate([model.evaluate(th, p, R), model.penalty_residuals(p)])
        J = np.concatenate([model.param_jacobian(th, p, R), model.penalty_jacobian(p)])
        np.testing.assert_allclose(kernel.residual(p), r, rtol=0, atol=1e-12)
        np.testing.assert_allclose(kernel.jacobian(p), J, rtol=0, atol=1e-12)
        p[3:] *= 0.5  # same rotation: the cached geometry
        J = np.concatenate([model.param_jacobian(th, p, R), model.penalty_jacobian(p)])
        np.testing.assert_allclose(kernel.jacobian(p), J, rtol=0, atol=1e-12)


@pytest.mark.slow
def test_crawling_lm_fit_converges_with_the_newton_stage() -> None:
    """The identification benchmark's slowest recording: plain LM stops at its 500-evaluation
    limit in a curved valley; the staged fit converges in < 150 evaluations to the model plain
    LM reaches when allowed 5000 (it needs 2748)."""
    rng = np.random.default_rng(123)
    wrist = random_wrist(rng)
    rec = training_variants(rng, wrist)["filtered"]
    test = render_recording(wrist, random_trajectory(np.random.default_rng(5)))
    new_model = fit_wrist(rec, strict=False)
    new = new_model.report_theta
    assert new.converged and new.nfev < 150 and new.verdict == "identifiable"
    # plain LM needs more than its 500 evaluations (so at the default limit it stops unfinished,
    # "poorly_conditioned"), and then reaches the same model
    long = fit_wrist(rec, settings=LMSettings(newton_after=None, max_nfev=5000), strict=False)
    assert long.report_theta.converged and long.report_theta.nfev > 2000
    _assert_same_model(new_model, long, test)
    # a stationary point (plain LM's converged fits reach 1e-8..1e-7 in this measure)
    assert _max_gradient_cosine(rec.theta, new.params) < 1e-6
    # the evaluation limit is shared by the stages and still reported
    lim = fit_constraint(rec.theta, settings=LMSettings(max_nfev=64))
    assert lim.status == 0 and lim.nfev <= 65 and lim.verdict == "poorly_conditioned"
    assert "too few evaluations left" in lim.message


def _max_gradient_cosine(theta: np.ndarray, p: np.ndarray) -> float:
    """``max_k |J_kᵀ r| / (|J_k| |r|)`` of the F_Θ cost at ``p`` (LM's gtol measure)."""
    model = ConstraintModel()
    R = matrix_from_euler_zyx(theta)
    r = np.concatenate([model.evaluate(theta, p, R), model.penalty_residuals(p)])
    J = np.concatenate([model.param_jacobian(theta, p, R), model.penalty_jacobian(p)])
    return float(np.max(np.abs(J.T @ r) / (np.linalg.norm(J, axis=0) * np.linalg.norm(r))))


def test_projected_newton_is_a_minimum_of_the_full_problem() -> None:
    """Newton from zero on the reduced cost finds the full problem's minimum: the cost of
    plain LM's converged fit and a zero gradient of all nine parameters."""
    rec, _ = _study_case(4, "noisy")
    old = _plain_fit(4, "noisy").report_theta  # fit_constraint(rec.theta, settings=PLAIN)
    model = ConstraintModel()
    R = matrix_from_euler_zyx(rec.theta)
    pr = projected_newton(ConstraintKernel(model, R), 500)
    assert pr is not None and pr.converged
    r = np.concatenate([model.evaluate(rec.theta, pr.x, R), model.penalty_residuals(pr.x)])
    assert 0.5 * float(r @ r) == pytest.approx(pr.cost, rel=1e-12)
    assert pr.cost <= old.cost * (1.0 + 1e-12)
    assert _max_gradient_cosine(rec.theta, pr.x) < 1e-6


def test_newton_switch_setting_is_checked() -> None:
    for bad in (0, -3, 2.5, True):
        with pytest.raises(ParameterError, match="newton_after"):
            LMSettings(newton_after=bad)  # type: ignore[arg-type]


def test_plain_route_is_lm_on_the_model_methods() -> None:
    """The plain route keeps ``Φ`` of the point LM has just evaluated for its Jacobian there:
    bit for bit the LM run on ``ConstraintModel.evaluate`` / ``param_jacobian`` (the former
    route, driven here directly)."""
    from scipy.optimize import least_squares

    rec, _ = _study_case(0, "noisy")
    th = rec.theta
    model = ConstraintModel()
    R = matrix_from_euler_zyx(th)
    ref = least_squares(
        lambda p: np.concatenate([model.evaluate(th, p, R), model.penalty_residuals(p)]),
        model.initial_params(),
        jac=lambda p: np.concatenate([model.param_jacobian(th, p, R),
                                      model.penalty_jacobian(p)]),
        method="lm", ftol=PLAIN.ftol, xtol=PLAIN.xtol, gtol=PLAIN.gtol,
        max_nfev=PLAIN.max_nfev)
    rep = _plain_fit(0, "noisy").report_theta  # fit_constraint(th, settings=PLAIN)
    assert (rep.nfev, rep.status) == (ref.nfev, ref.status)
    np.testing.assert_array_equal(rep.params, ref.x)
    assert rep.cost == float(ref.cost)
