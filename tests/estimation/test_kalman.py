"""Kalman fusion of IMUs and encoders: kinematics, accuracy, NEES/NIS consistency."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tawex_pin.estimation.kalman import (
    PoseKalmanFilter,
    SensorNoise,
    _Kinematics,
    consistency_check,
    encoder_pose,
    sensor_readings,
)
from tawex_pin.exceptions import EstimationError
from tawex_pin.kinematics.closure import solve_closure
from tawex_pin.kinematics.exo import exo_fk, exo_ik
from tawex_pin.kinematics.wrist import wrist_transform
from tawex_pin.rotations import euler_zyx_from_matrix
from tawex_pin.signals import SensorReading


def test_consistent_filter_passes_and_mistuned_fails(paper_model):
    good = consistency_check(paper_model, n_runs=25, n_steps=150,
                             rng=np.random.default_rng(7))
    assert good.passed, good.to_dict()
    lo, hi = good.nees_bounds
    assert lo < good.mean_anees < hi and lo < good.mean_anis < hi
    bad = consistency_check(paper_model, n_runs=25, n_steps=150, R_scale=0.1,
                            rng=np.random.default_rng(7))
    assert not bad.passed
    assert bad.mean_anis > hi and bad.mean_anees > hi


def test_encoder_pose_covariance_is_first_order(paper_model):
    th = solve_closure(paper_model.params, np.array([0.2, -0.3])).theta_e
    kin = _Kinematics(paper_model)
    z, R = encoder_pose(kin, th, 1.0)
    Rm, p = exo_fk(paper_model.params.exo, th)
    np.testing.assert_allclose(z, np.r_[euler_zyx_from_matrix(Rm), p], atol=1e-12)
    # G G^T from finite differences of the pose
    h = 1e-6
    G = np.zeros((6, 6))
    for j in range(6):
        d = np.zeros(6)
        d[j] = h
        Rp, pp = exo_fk(paper_model.params.exo, th + d)
        Rn, pn = exo_fk(paper_model.params.exo, th - d)
        G[:, j] = np.r_[euler_zyx_from_matrix(Rp) - euler_zyx_from_matrix(Rn), pp - pn] / (2 * h)
    np.testing.assert_allclose(R, G @ G.T, atol=1e-8)
    # the numpy and the Pinocchio kinematics agree
    z2, R2 = encoder_pose(_Kinematics(paper_model.params), th, 1.0)
    np.testing.assert_allclose(z2, z, atol=1e-12)
    np.testing.assert_allclose(R2, R, atol=1e-12)


def test_exo_ik_round_trip(paper_model):
    exo = paper_model.params.exo
    th0 = solve_closure(paper_model.params, np.zeros(2)).theta_e
    th = th0 + np.array([0.05, -0.03, 0.02, 0.01, -0.04, 0.03])
    R, p = exo_fk(exo, th)
    np.testing.assert_allclose(exo_ik(exo, R, p, th0), th, atol=1e-9)


def test_fusion_beats_each_sensor(paper_model):
    """On a wrist motion with tremor: better than the IMUs and than the encoders alone."""
    rng = np.random.default_rng(3)
    t = np.arange(0, 2.0, 0.005)
    ta = np.stack([0.2 * np.sin(2 * np.pi * 0.5 * t) + 0.03 * np.sin(2 * np.pi * 6 * t),
                   0.4 * np.sin(2 * np.pi * 0.3 * t) + 0.04 * np.sin(2 * np.pi * 5 * t + 1)], 1)
    R, d = wrist_transform(paper_model.params.wrist, ta)
    Theta = euler_zyx_from_matrix(R)
    Z, TH, _ = sensor_readings(paper_model.params, Theta, d, rng)
    kf = PoseKalmanFilter(paper_model)
    kin = _Kinematics(paper_model)
    errs, raw_imu, raw_enc = [], [], []
    for k in range(t.size):
        e = kf.update(float(t[k]), SensorReading(t[k], Z[k, :3], Z[k, 3:], TH[k]))
        truth = np.r_[Theta[k], d[k]]
        errs.append(np.r_[e.Theta, e.d_w] - truth)
        raw_imu.append(Z[k] - truth)
        raw_enc.append(encoder_pose(kin, TH[k], 1.0)[0] - truth)
        np.testing.assert_allclose(e.theta_a, [e.Theta[2], e.Theta[0]])
    late = slice(50, None)
    rms = np.sqrt(np.mean(np.square(errs)[late], axis=0))
    rms_imu = np.sqrt(np.mean(np.square(raw_imu)[late], axis=0))
    rms_enc = np.sqrt(np.mean(np.square(raw_enc)[late], axis=0))
    assert np.all(rms < 0.5 * rms_imu)
    assert np.all(rms < rms_enc)
    assert rms[:3].max() < math.radians(0.1)  # better than the encoder resolution
    # the wrist coordinates (RUD-FE wrist: θ_a = [θ_z, θ_x]) and their rates
    e_ta = e.theta_a - ta[-1]
    assert np.max(np.abs(e_ta)) < math.radians(0.2)


def test_filter_configuration_errors(paper_model):
    with pytest.raises(EstimationError):
        PoseKalmanFilter(paper_model, accel_psd=(0.0, 1.0))
    with pytest.raises(EstimationError):
        SensorNoise(imu_angle=0.0)
    kf = PoseKalmanFilter(paper_model)
    with pytest.raises(EstimationError):
        kf.update(0.0, SensorReading(0.0))
    kf.update(0.0, SensorReading(0.0, np.zeros(3), np.array([0.0, 0.1, 0.0])))
    with pytest.raises(EstimationError):
        kf.update(-1.0, SensorReading(-1.0, np.zeros(3), np.array([0.0, 0.1, 0.0])))


def _reading(t, th_e, theta=(0.0, 0.0, 0.0), d=(0.0, 0.1, 0.0)):
    return SensorReading(t, np.asarray(theta, float), np.asarray(d, float), th_e)


@pytest.mark.parametrize("bad, pattern", [
    ({"Theta": np.array([np.nan, 0.0, 0.0])}, r"measurement.Theta is not finite"),
    ({"d_w": np.array([0.0, np.inf, 0.0])}, r"measurement.d_w is not finite"),
    ({"theta_e": np.full(6, np.nan)}, r"measurement.theta_e is not finite"),
    ({"Theta": np.zeros(2)}, r"measurement.Theta must have shape \(3,\), got \(2,\)"),
    ({"d_w": None}, r"needs both Theta and d_w, got Theta only"),
    ({"t": float("nan")}, r"time stamp t = nan is not finite"),
])
def test_bad_readings_raise_and_leave_the_state_alone(paper_model, bad, pattern) -> None:
    """No silent NaN: a bad reading is refused before it touches the state, at start-up too
    (the first reading used to initialise a NaN state without a word)."""
    th_e = solve_closure(paper_model.params, np.zeros(2)).theta_e
    fresh = PoseKalmanFilter(paper_model)
    kw = {"t": 0.0, "Theta": np.zeros(3), "d_w": np.array([0.0, 0.1, 0.0]), "theta_e": th_e,
          **bad}
    with pytest.raises(EstimationError, match=pattern):
        fresh.update(kw["t"], kw)
    assert not fresh.initialized
    kf = PoseKalmanFilter(paper_model)
    kf.update(0.0, _reading(0.0, th_e))
    x, P = kf.x.copy(), kf.P.copy()
    kw["t"] = bad.get("t", 0.005)
    with pytest.raises(EstimationError, match=pattern):
        kf.update(kw["t"], kw)
    np.testing.assert_array_equal(kf.x, x)
    np.testing.assert_array_equal(kf.P, P)
    e = kf.update(0.005, _reading(0.005, th_e))  # and it carries on with good data
    assert np.all(np.isfinite(e.theta_a)) and kf.t_measured == 0.005


def test_coasting_without_data_is_refused(paper_model) -> None:
    """A dead sensor must not look like a wrist at rest: predicting beyond max_coast raises."""
    th_e = solve_closure(paper_model.params, np.zeros(2)).theta_e
    kf = PoseKalmanFilter(paper_model, max_coast=0.02)
    kf.update(0.0, _reading(0.0, th_e))
    for k in range(1, 5):  # 20 ms without data: still predicting
        kf.update(k * 0.005, SensorReading(k * 0.005))
    with pytest.raises(EstimationError, match=r"no sensor data for 0\.025 s"):
        kf.update(0.025, SensorReading(0.025))
    kf.update(0.03, _reading(0.03, th_e))  # data again: fine
    with pytest.raises(EstimationError):
        PoseKalmanFilter(paper_model, accel_psd=(np.inf, 1.0))
    with pytest.raises(EstimationError, match="P0"):
        PoseKalmanFilter(paper_model, x0=np.zeros(12), P0=-np.eye(12))


def test_diverged_state_is_reported_not_returned(paper_model) -> None:
    th_e = solve_closure(paper_model.params, np.zeros(2)).theta_e
    kf = PoseKalmanFilter(paper_model)
    kf.update(0.0, _reading(0.0, th_e))
    kf.P = kf.P * 1e308  # a covariance that overflows at the next update
    P = kf.P.copy()
    with pytest.raises(EstimationError, match=r"not finite|diverged|positive definite"):
        kf.update(0.005, _reading(0.005, th_e))
    np.testing.assert_array_equal(kf.P, P)


def test_chi2_quantiles_are_scipy_stats_chi2_ppf() -> None:
    """The NEES/NIS bounds from scipy.special equal scipy.stats.chi2.ppf bitwise."""
    from scipy import stats

    from tawex_pin.estimation.kalman import _chi2_quantiles

    for dof in (1, 12, 60, 300, 360, 12_000):
        np.testing.assert_array_equal(_chi2_quantiles(dof),
                                      stats.chi2.ppf([0.025, 0.975], dof))
