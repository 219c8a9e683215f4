"""Online physical identification: kernel, monitor, NaN samples, drift, provider, timing."""

from __future__ import annotations

import copy
import dataclasses
import math

import numpy as np
import pytest

from tawex_pin.description.params import WristParams
from tawex_pin.exceptions import ControlError, EstimationError, ParameterError
from tawex_pin.identification.drift import DriftSpec, drift_recording, render_drift, true_wrist_at
from tawex_pin.identification.jacobian import true_wrist_jacobian_euler
from tawex_pin.identification.online import OnlineJacobian, OnlineSettings, OnlineWristEstimator
from tawex_pin.identification.physical import PhysicalWristModel, pack_params, pose_jacobians
from tawex_pin.identification.robust import frozen_axis_check, run_online
from tawex_pin.identification.synth import (
    random_trajectory,
    random_wrist,
    render_recording,
    synth_recording,
)
from tawex_pin.kinematics import input_jacobian, solve_closure

#: the group of conftest.ONLINE_GROUP: this module shares the session fixture online_fed_8s
pytestmark = pytest.mark.xdist_group("identification-online-fed-8s")


@pytest.fixture(scope="module")
def converged(_online_fed_8s_source) -> tuple[OnlineWristEstimator, WristParams]:
    """An estimator fed 8 s of noise-free data of a random wrist (a copy of the session's
    :func:`online_fed_8s`, shared by this module's tests as before)."""
    est, w = _online_fed_8s_source
    return copy.deepcopy(est), w


def test_kernel_equals_the_batched_jacobians() -> None:
    est = OnlineWristEstimator(initial=random_wrist(np.random.default_rng(1)))
    y, J, _ = est._kernel(0.12, -0.3)
    x = pack_params(est.wrist())
    x[10:] = 0.0  # local rotation parameters about the current rotations (right Jacobians I)
    w = est.wrist()
    y2, Jx, Ja, _ = pose_jacobians(x, np.array([[0.12, -0.3]]), (w.R_S1, w.R_S2, w.R_S3))
    np.testing.assert_allclose(y, y2[0], atol=1e-14)
    np.testing.assert_allclose(J[:, :19], Jx[0], atol=1e-12)
    np.testing.assert_allclose(J[:, 19:], Ja[0], atol=1e-12)


def test_converges_on_exact_data_and_its_jacobian_is_the_chart_one(converged) -> None:
    est, w = converged
    assert est.trusted and not est.frozen
    poses = random_trajectory(np.random.default_rng(9), duration=2.0).theta_a[::40]
    from tawex_pin.kinematics.wrist import wrist_transform
    from tawex_pin.rotations import euler_zyx_from_matrix

    theta = euler_zyx_from_matrix(wrist_transform(w, poses)[0])
    J_est = PhysicalWristModel(est.wrist()).wrist_jacobian_euler(theta)
    J_true = true_wrist_jacobian_euler(w, poses)
    assert np.linalg.norm(J_est - J_true) / np.linalg.norm(J_true) < 0.01
    # the closed-form Ĵ_w at the latent pose against the batched chain rule
    assert est.a is not None
    np.testing.assert_allclose(est.wrist_jacobian_euler(),
                               true_wrist_jacobian_euler(est.wrist(), est.a[None])[0],
                               atol=1e-10)


def test_nan_samples_are_rejected_and_estimates_stay_finite(converged) -> None:
    est, _ = converged
    before = est.params()
    s = est.update([np.nan, 0.0, 0.0], [0.0, 0.07, 0.0])
    assert s.state == "rejected" and "non-finite" in s.reason
    np.testing.assert_array_equal(est.params(), before)
    with pytest.raises(EstimationError, match="3 entries"):
        est.update([0.0, 0.0], [0.0, 0.0, 0.0])


@pytest.mark.parametrize("axis", [0, 1])
def test_monitor_freezes_when_one_axis_does_not_move(axis) -> None:
    out = frozen_axis_check(seed=5, axis=axis, duration=4.0)
    assert out["frozen_fraction"] == 1.0 and out["updates"] == 0
    assert ("RUD" if axis == 0 else "FE") in out["last_reason"]
    assert out["estimate_finite"] and not out["trusted"]


def test_settings_are_validated() -> None:
    with pytest.raises(ParameterError, match=r"online\.memory_s"):
        OnlineSettings(memory_s=0.0)
    with pytest.raises(ParameterError, match=r"online\.min_excitation"):
        OnlineSettings(min_excitation=1.5)


def test_update_time_benchmark() -> None:
    """Median of one update on this machine (the issue asks <= 200 µs; 2 shared cores here,
    so the test bound is loose and the measured median goes to the notes)."""
    rec = synth_recording(2, noise="noisy", duration=4.0)
    tr, est = run_online(rec)
    assert est.n_updates > 0
    assert float(np.median(tr["update_us"])) < 1000.0


def test_drift_recording_carries_its_truth() -> None:
    spec = DriftSpec(t_start=1.0, t_end=3.0, delta_d_S3=(0.0, 0.004, 0.0),
                     delta_phi_S3=(0.0, 0.0, math.radians(5.0)), delta_c_a=0.1)
    rec = drift_recording(4, spec, duration=4.0)
    w0, w1 = true_wrist_at(rec, 0.0), true_wrist_at(rec, 4.0)
    np.testing.assert_allclose(w1.d_S3 - w0.d_S3, [0.0, 0.004, 0.0], atol=1e-15)
    assert w1.c_a - w0.c_a == pytest.approx(0.1)
    assert true_wrist_at(rec, 2.0).c_a == pytest.approx(w0.c_a + 0.05)
    # before the drift the poses are those of the fixed wrist (second route: wrist.py)
    traj = random_trajectory(np.random.default_rng(0), duration=2.0)
    still = render_drift(w0, traj, dataclasses.replace(spec, t_start=10.0, t_end=11.0))
    ref = render_recording(w0, traj)
    np.testing.assert_allclose(still.theta, ref.theta, atol=1e-14)
    np.testing.assert_allclose(still.d_w, ref.d_w, atol=1e-15)
    with pytest.raises(ParameterError, match="leaves"):
        dataclasses.replace(spec, delta_c_a=1.0).check(WristParams(c_a=0.5))


def test_online_jacobian_provider(converged, paper_model, paper_params) -> None:
    est, w = converged
    params = dataclasses.replace(paper_params, wrist=w)
    ta = np.array([0.1, -0.2])
    sol = solve_closure(params, ta)
    from tawex_pin.kinematics.wrist import wrist_transform
    from tawex_pin.rotations import euler_zyx_from_matrix

    R, d = wrist_transform(w, ta[None])
    theta = euler_zyx_from_matrix(R)[0]

    class Estimate:
        t = 8.0
        theta_a = np.array([theta[2], theta[0]])
        Theta = theta
        d_w = d[0]
        theta_e = sol.theta_e

    prov = OnlineJacobian(paper_model, est)
    J = prov(Estimate())
    assert prov.status is not None and prov.status.state in ("updating", "frozen")
    J_ref = input_jacobian(params.exo, sol.theta_e, est.wrist_jacobian_euler())
    np.testing.assert_allclose(J, J_ref, atol=1e-9)
    with pytest.raises(ControlError, match=r"needs estimate\.Theta"):
        prov(type("E", (), {"Theta": None, "d_w": None, "theta_e": None})())
