"""IdentifiedJacobian (the direct Ĵ_eps_u of the control loop) against the batched functions, and
the single-pose solve with the singularity test of kinematics.input_jacobian."""

from __future__ import annotations

import numpy as np
import pytest

from tawex_pin.control.jacobians import ConstantJacobian, IdentifiedJacobian
from tawex_pin.control.pid import PIDController, PIDGains
from tawex_pin.control.references import ConstantReference
from tawex_pin.description.params import Params
from tawex_pin.exceptions import ClosureError, ControlError
from tawex_pin.identification.fit import FittedWristModel, fit_wrist
from tawex_pin.identification.jacobian import estimated_input_jacobian
from tawex_pin.identification.models import ConstraintModel
from tawex_pin.identification.synth import synth_recording
from tawex_pin.kinematics.closure import (
    SINGULAR_RATIO,
    InputJacobianSolver,
    input_jacobian,
    solve_closure,
)
from tawex_pin.kinematics.exo import exo_jacobian
from tawex_pin.kinematics.wrist import wrist_transform
from tawex_pin.model import TawexModel
from tawex_pin.rotations import euler_zyx_from_matrix
from tawex_pin.signals import WristEstimate


@pytest.fixture(scope="module")
def fits(paper_params: Params) -> dict[str, FittedWristModel]:
    """A noisy fit of the paper wrist (as in the Fig. 12 run) and one with the extension term."""
    rec = synth_recording(0, wrist=paper_params.wrist, noise="noisy")
    return {"paper": fit_wrist(rec),
            "extended": fit_wrist(rec, constraint=ConstraintModel(c_q=0.1))}


@pytest.fixture(scope="module")
def poses(paper_params: Params) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(θ_a, Θ, θ_e)`` of 15 closed random poses (±20° RUD, ±30° FE), with a little IMU noise."""
    rng = np.random.default_rng(17)
    ta = rng.uniform(np.radians([-20.0, -30.0]), np.radians([20.0, 30.0]), (15, 2))
    R, _ = wrist_transform(paper_params.wrist, ta)
    theta = euler_zyx_from_matrix(R) + rng.uniform(-0.01, 0.01, (15, 3))
    th_e = np.stack([solve_closure(paper_params, a).theta_e for a in ta])
    return ta, theta, th_e


def _estimate(ta: np.ndarray, theta: np.ndarray, th_e: np.ndarray) -> WristEstimate:
    return WristEstimate(0.0, np.array([theta[2], theta[0]]), np.zeros(2), Theta=theta,
                         theta_e=th_e)


def test_identified_jacobian_equals_batched_estimated_input_jacobian(
        fits, poses, paper_model: TawexModel, paper_params: Params) -> None:
    ta, theta, th_e = poses
    for m in fits.values():
        batched = estimated_input_jacobian(m, paper_params.exo, theta, th_e)  # (15, 2, 2)
        provider = IdentifiedJacobian(m, paper_model)
        direct = np.stack([provider(_estimate(a, t, e)) for a, t, e in zip(ta, theta, th_e,
                                                                            strict=True)])
        np.testing.assert_allclose(direct, batched, rtol=0, atol=1e-12)
        assert np.max(np.abs(batched)) > 0.1  # the comparison means something
        assert provider.fitted is m
        # one pose through the batched functions takes the single-pose solve: same numbers
        np.testing.assert_allclose(estimated_input_jacobian(m, paper_params.exo, theta[0],
                                                            th_e[0]), batched[0],
                                   rtol=0, atol=1e-12)


def test_controller_with_identified_jacobian_uses_its_value(fits, poses, paper_model) -> None:
    ta, theta, th_e = poses
    est = _estimate(ta[3], theta[3], th_e[3])
    provider = IdentifiedJacobian(fits["paper"], paper_model)
    J = provider(est)
    assert J.shape == (2, 2) and J.flags.c_contiguous
    g = PIDGains(k_i=0.0, k_p=1.0, k_d=0.75)
    ref = ConstantReference([0.05, -0.1])
    u = PIDController(g, provider, ref).update(0.0, est)
    np.testing.assert_array_equal(u, PIDController(g, ConstantJacobian(J), ref).update(0.0, est))


def test_identified_jacobian_refuses_singular_exo_and_missing_fields(fits, paper_model) -> None:
    provider = IdentifiedJacobian(fits["paper"], paper_model)
    # theta_3 = 0 puts the three parallel joints 2-4 in line (test_singular_closure_is_reported)
    th_e = np.array([0.1, 0.5, 0.0, 0.0, 0.2, 0.1])
    with pytest.raises(ClosureError) as info:
        provider(_estimate(np.zeros(2), np.array([0.1, 0.0, 0.05]), th_e))
    assert info.value.reason == "singular"
    with pytest.raises(ControlError, match="Theta"):
        provider(WristEstimate(0.0, np.zeros(2), np.zeros(2)))


def _with_ratio(rng: np.random.Generator, ratio: float, n: int = 6) -> np.ndarray:
    """A random ``n x n`` matrix with ``σ_min/σ_max = ratio``."""
    U, _ = np.linalg.qr(rng.normal(size=(n, n)))
    V, _ = np.linalg.qr(rng.normal(size=(n, n)))
    s = np.geomspace(1.0, ratio, n) * rng.uniform(0.1, 10.0)
    return (U * s) @ V.T


def test_single_pose_solve_has_the_svd_verdict_and_the_batched_numbers() -> None:
    """Every branch of the bracket (regular, singular, undecided -> SVD) gives the SVD's verdict."""
    rng = np.random.default_rng(3)
    solve = InputJacobianSolver()
    ratios = np.concatenate([10.0 ** rng.uniform(-4, 0, 40), 10.0 ** rng.uniform(-11, -5, 200),
                             [0.99e-8, 1.01e-8, 1e-20]])
    n_singular = 0
    for r in ratios:
        J_e = _with_ratio(rng, r)
        J_w = rng.normal(size=(6, 2))
        s = np.linalg.svd(J_e, compute_uv=False)
        if s[-1] < SINGULAR_RATIO * s[0]:
            n_singular += 1
            with pytest.raises(ClosureError) as info:
                solve(J_e, J_w, "here")
            assert info.value.reason == "singular" and info.value.theta_a == "here"
            assert "sigma_min/sigma_max" in str(info.value)
        else:
            x = solve(J_e, J_w)
            ref = np.linalg.solve(J_e, J_w)[:2]
            # the forward error of any solve grows with the condition number
            np.testing.assert_allclose(x, ref, rtol=0, atol=1e-13 * s[0] / s[-1] * np.max(
                np.abs(ref)))
    assert 50 < n_singular < len(ratios) - 50
    # an exactly singular matrix (zero pivot) and a zero matrix
    J0 = _with_ratio(rng, 1e-2)
    J0[:, 3] = J0[:, 1]
    for bad in (J0, np.zeros((6, 6))):
        with pytest.raises(ClosureError, match="singular"):
            solve(bad, np.ones((6, 2)))


def test_input_jacobian_one_pose_equals_batched(paper_params: Params, poses) -> None:
    _, _, th_e = poses
    rng = np.random.default_rng(8)
    J_w = rng.normal(size=(th_e.shape[0], 6, 2))
    batched = input_jacobian(paper_params.exo, th_e, J_w)
    for k in range(th_e.shape[0]):
        np.testing.assert_allclose(input_jacobian(paper_params.exo, th_e[k], J_w[k]), batched[k],
                                   rtol=0, atol=1e-12)
    # and the solver alone on the numpy exo Jacobian
    np.testing.assert_allclose(InputJacobianSolver()(exo_jacobian(paper_params.exo, th_e[0]),
                                                     J_w[0]), batched[0], rtol=0, atol=1e-12)
