"""Window re-linearisation of the online estimator: kernel, batch normal equations, convergence."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from tawex_pin.exceptions import IdentificationError, ParameterError
from tawex_pin.identification.online import (
    OnlineSettings,
    OnlineWristEstimator,
    _chunk_kernel,
    _Lin,
    _scatter,
)
from tawex_pin.identification.physical import (
    PhysicalFitSettings,
    PhysicalWristModel,
    _Problem,
    fit_physical,
    pack_params,
    pose_jacobians,
)
from tawex_pin.identification.robust import run_online
from tawex_pin.identification.synth import (
    random_trajectory,
    random_wrist,
    render_recording,
    synth_recording,
)

#: the group of conftest.ONLINE_GROUP: this module shares the session fixture online_fed_8s
pytestmark = pytest.mark.xdist_group("identification-online-fed-8s")


def test_window_kernel_equals_the_batched_jacobians() -> None:
    rng = np.random.default_rng(2)
    x = pack_params(random_wrist(rng))
    a = rng.normal(0.0, 0.4, (9, 2))
    meas = rng.normal(0.0, 0.1, (9, 6))
    J = _chunk_kernel(_Lin(x), a, meas, _scatter(2.0, 7.0), np.array([2.0] * 3 + [7.0] * 3))
    y, Jx, Ja, _ = pose_jacobians(x, a)
    wr = np.array([2.0] * 3 + [7.0] * 3)[:, None]
    np.testing.assert_allclose(J[..., :19], Jx * wr, atol=1e-12)
    np.testing.assert_allclose(J[..., 19], (y - meas) * wr[:, 0], atol=1e-12)
    np.testing.assert_allclose(J[..., 20:], Ja * wr, atol=1e-12)


def _fed(rec, settings: OnlineSettings) -> OnlineWristEstimator:
    est = OnlineWristEstimator(settings)
    for k in range(rec.n_samples):
        est.update(rec.theta[k], rec.d_w[k])
    return est


@pytest.fixture(scope="module")
def noisy_window() -> tuple[OnlineWristEstimator, object]:
    rec = synth_recording(6, noise="filtered", duration=4.0)
    return _fed(rec, OnlineSettings(memory_s=math.inf)), rec


def test_window_reproduces_the_batch_normal_equations(noisy_window) -> None:
    """At a fixed estimate, re-linearising the stored window gives the data part of the
    normal equations of the offline problem (:class:`physical._Problem`, Kaufman Jacobian at
    converged latent poses)."""
    est, rec = noisy_window
    # every finite sample of the recording is in the window (samples measured while the
    # monitor froze the estimator were kept)
    assert est._count == rec.n_samples and est.n_updates < rec.n_samples
    x = est.params()
    est._set_x(x.copy())
    for _ in range(8):  # one latent Gauss-Newton step per re-linearisation
        est.relinearise()
    lam, grad = est.normal_equations()
    prob = _Problem(rec.theta, rec.d_w, PhysicalFitSettings(prior=False), None)
    r, J = prob.evaluate(x)
    n6 = 6 * rec.n_samples
    lam_b = J[:n6].T @ J[:n6]
    grad_b = J[:n6].T @ r[:n6]
    scale = np.sqrt(np.outer(np.diag(lam_b), np.diag(lam_b)))
    np.testing.assert_allclose(lam / scale, lam_b / scale, atol=1e-10)
    np.testing.assert_allclose(grad / np.sqrt(np.diag(lam_b)),
                               grad_b / np.sqrt(np.diag(lam_b)), atol=1e-10)


def test_forgetting_weights_the_window_normal_equations() -> None:
    """With a finite memory the window's information is Σ λ^age H_iᵀH_i (ages in updates)."""
    rec = synth_recording(6, noise="filtered", duration=5.0)
    est = _fed(rec, OnlineSettings(memory_s=1.5))
    assert est._count == rec.n_samples  # 4 memories fit the stored window
    x = est.params()
    est._set_x(x.copy())
    for _ in range(8):
        est.relinearise()
    lam, _ = est.normal_equations()
    prob = _Problem(rec.theta, rec.d_w, PhysicalFitSettings(prior=False), None)
    _, J = prob.evaluate(x)
    n = rec.n_samples
    Jd = J[:6 * n].reshape(n, 6, -1)
    omega = np.exp(est._logw - est._bL[:n])
    assert omega.min() < 0.5 and omega.max() == 1.0
    lam_b = np.einsum("n,nki,nkj->ij", omega, Jd, Jd)
    scale = np.sqrt(np.outer(np.diag(lam_b), np.diag(lam_b)))
    np.testing.assert_allclose(lam / scale, lam_b / scale, atol=1e-10)


def test_refined_window_is_the_offline_map_fit(noisy_window) -> None:
    """Gauss-Newton on the stored window converges to the offline MAP fit of the same data
    (same prior, gauge and weights): Ĵ_w agrees to 1e-6 relative."""
    est, rec = noisy_window
    est.refine(8)
    wrist, _ = fit_physical(rec.theta, rec.d_w)
    poses = render_recording(wrist, random_trajectory(np.random.default_rng(4),
                                                      duration=2.0)).theta[::40]
    J_on = PhysicalWristModel(est.wrist()).wrist_jacobian_euler(poses)
    J_off = PhysicalWristModel(wrist).wrist_jacobian_euler(poses)
    assert np.linalg.norm(J_on - J_off) / np.linalg.norm(J_off) < 1e-6


def test_online_on_exact_data_approaches_the_batch_solution(online_fed_8s) -> None:
    """Noise-free data: after the recording the online estimate (no refinement) is within
    1e-5 (relative Ĵ_w) of the batch MAP fit of the same data; both are 1e-3 from the truth
    (the prior's bias). The estimator is the session's (8 s of a random wrist, no forgetting,
    fed sample by sample: this test fed its own before, of another seed's wrist)."""
    est, w = online_fed_8s
    rng = np.random.default_rng(3)  # the fixture's recording, drawn again
    assert np.array_equal(pack_params(random_wrist(rng, c_a=0.45)), pack_params(w))
    rec = render_recording(w, random_trajectory(rng, duration=8.0))
    wrist, _ = fit_physical(rec.theta, rec.d_w)
    poses = rec.theta[::50]
    J_on = PhysicalWristModel(est.wrist()).wrist_jacobian_euler(poses)
    J_off = PhysicalWristModel(wrist).wrist_jacobian_euler(poses)
    J_true = PhysicalWristModel(w).wrist_jacobian_euler(poses)
    assert est.trusted
    assert np.linalg.norm(J_on - J_off) / np.linalg.norm(J_off) < 1e-5
    assert np.linalg.norm(J_on - J_true) / np.linalg.norm(J_true) < 1e-3


def test_frozen_samples_are_kept_or_dropped() -> None:
    rec = synth_recording(6, noise="filtered", duration=3.0)
    kept = _fed(rec, OnlineSettings(memory_s=math.inf))
    dropped = _fed(rec, OnlineSettings(memory_s=math.inf, keep_frozen=False))
    assert kept.n_updates == dropped.n_updates < rec.n_samples
    assert dropped._count == dropped.n_updates
    kept.relinearise()
    assert kept._n_abs == rec.n_samples and dropped._n_abs == dropped.n_updates


def test_window_settings_and_refine_need_a_window() -> None:
    with pytest.raises(ParameterError, match=r"online\.chunk"):
        OnlineSettings(chunk=-1)
    with pytest.raises(ParameterError, match=r"online\.horizon_s"):
        OnlineSettings(horizon_s=0.0)
    with pytest.raises(IdentificationError, match="chunk > 0"):
        OnlineWristEstimator(OnlineSettings(chunk=0)).refine()


def test_recursive_mode_is_still_there() -> None:
    """``chunk = 0``: the per-sample recursive Gauss-Newton (no window, no stored samples)."""
    rec = synth_recording(6, noise="filtered", duration=4.0)
    tr, est = run_online(rec, OnlineSettings(chunk=0))
    assert est.n_updates > 0 and est._count == 0
    assert np.all(np.isfinite(tr["params"]))
    assert dataclasses.replace(est.settings, chunk=3).chunk == 3


def test_online_jacobian_current_is_at_the_estimate_pose(online_fed_8s, paper_model,
                                                          paper_params) -> None:
    """``OnlineJacobian.current`` evaluates Ĵ_w at the given estimate's pose, not at the last
    absorbed one (second route: the chart of :class:`PhysicalWristModel` and
    :func:`kinematics.input_jacobian`)."""
    from tawex_pin.identification.online import OnlineJacobian
    from tawex_pin.kinematics import input_jacobian, solve_closure
    from tawex_pin.kinematics.wrist import wrist_transform
    from tawex_pin.rotations import euler_zyx_from_matrix

    est, w = online_fed_8s  # 8 s of noise-free data of a c_a = 0.45 wrist, fed sample by sample
    prov = OnlineJacobian(paper_model, est)
    params = dataclasses.replace(paper_params, wrist=w)
    for ta in (np.array([0.1, -0.2]), np.array([-0.25, 0.5])):
        sol = solve_closure(params, ta)
        theta = euler_zyx_from_matrix(wrist_transform(w, ta[None])[0])[0]
        e = type("E", (), {"Theta": theta, "theta_e": sol.theta_e,
                           "theta_a": np.array([theta[2], theta[0]])})()
        J_w = PhysicalWristModel(est.wrist()).wrist_jacobian_euler(theta[None])[0]
        np.testing.assert_allclose(prov.current(e), input_jacobian(params.exo, sol.theta_e, J_w),
                                   atol=1e-9)
