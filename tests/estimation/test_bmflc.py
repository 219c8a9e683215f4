"""BMFLC voluntary/tremor split: amplitude recovery, voluntary part, reference provider."""

from __future__ import annotations

import numpy as np
import pytest

from tawex_pin.estimation.bmflc import BMFLC, BMFLCReference
from tawex_pin.exceptions import EstimationError
from tawex_pin.signals import WristEstimate

FS = 200.0
A = 0.05  # tremor amplitude [rad] (about 3 degrees)


def _signal(f0, T=12.0, seed=0):
    t = np.arange(0, T, 1 / FS)
    vol = np.stack([0.3 * np.sin(2 * np.pi * 0.3 * t), 0.2 * np.cos(2 * np.pi * 0.2 * t)], 1)
    trem = np.stack([A * np.sin(2 * np.pi * f0 * t + 0.3),
                     0.5 * A * np.sin(2 * np.pi * f0 * t + 1.0)], 1)
    noise = np.random.default_rng(seed).normal(0, np.radians(0.1), vol.shape)
    return t, vol, trem, vol + trem + noise


@pytest.mark.parametrize("f0", [6.0, 7.3])
def test_recovers_tremor_amplitude_within_5_percent(f0):
    t, vol, trem, x = _signal(f0)
    b = BMFLC()
    tr, v = b.filter(t, x)
    late = t > 8.0  # settled
    amp = np.sqrt(2 * np.mean(tr[late] ** 2, axis=0))
    np.testing.assert_allclose(amp, [A, A / 2], rtol=0.05)
    # the voluntary part is recovered to a fraction of the tremor amplitude
    v_err = np.sqrt(np.mean((v[late] - vol[late]) ** 2, axis=0))
    assert np.all(v_err < 0.25 * np.array([A, A / 2]))
    # and the tremor waveform (phase included) on the larger axis
    w_err = np.sqrt(np.mean((tr[late, 0] - trem[late, 0]) ** 2))
    assert w_err < 0.1 * A


def test_settling_and_reset():
    t, _, trem, x = _signal(6.0, T=10.0)
    b = BMFLC()
    tr, _ = b.filter(t, x)
    early = t < 0.5
    late = t > 8.0
    err_early = np.sqrt(np.mean((tr[early, 0] - trem[early, 0]) ** 2))
    err_late = np.sqrt(np.mean((tr[late, 0] - trem[late, 0]) ** 2))
    assert err_late < 0.5 * err_early
    assert np.max(np.abs(tr[:, 0])) < 3 * A  # no start-up kick (high-pass starts at rest)
    b.reset()
    np.testing.assert_array_equal(b.w, 0.0)


def test_lms_variant_and_validation():
    t, _, trem, x = _signal(6.0, T=6.0)
    tr, _ = BMFLC(method="lms", mu=0.005).filter(t, x)
    late = t > 4.0
    # an on-grid tone: amplitude within 15 % (measured 4 %), waveform within 30 % (15 %)
    amp = np.sqrt(2 * np.mean(tr[late] ** 2, axis=0))
    np.testing.assert_allclose(amp, [A, A / 2], rtol=0.15)
    assert np.sqrt(np.mean((tr[late, 0] - trem[late, 0]) ** 2)) < 0.3 * A
    with pytest.raises(EstimationError):
        BMFLC(f_lo=8.0, f_hi=4.0)
    with pytest.raises(EstimationError):
        BMFLC(highpass_hz=5.0)
    with pytest.raises(EstimationError):
        BMFLC().update(0.0, [np.nan, 0.0])


def test_reference_provider_is_voluntary_part():
    ref = BMFLCReference(lowpass_hz=None)
    t, _, _, x = _signal(6.0, T=3.0)
    for k in range(t.size):
        e = WristEstimate(float(t[k]), x[k], np.zeros(2))
        r, dr = ref(float(t[k]), e)
    np.testing.assert_allclose(r, x[-1] - ref.bmflc.tremor)
    np.testing.assert_allclose(dr, -ref.bmflc.tremor_rate)


def test_reference_provider_splits_voluntary_and_tremor():
    from tawex_pin.scenarios.control_runs import band_rms

    t, vol, _, x = _signal(6.0, T=10.0)
    dx = np.gradient(x, t, axis=0)
    late = t > 5.0
    for lp, tol in ((None, 0.005), (3.0, 0.05)):
        ref = BMFLCReference(lowpass_hz=lp)
        r = np.empty_like(x)
        for k in range(t.size):
            r[k], _ = ref(float(t[k]), WristEstimate(float(t[k]), x[k], dx[k]))
        err = np.sqrt(np.mean((r[late] - vol[late]) ** 2, axis=0))
        assert np.all(err < tol), (lp, err)
        assert band_rms(t, r, 5.0, 10.0) < 0.1 * band_rms(t, x, 5.0, 10.0)
    with pytest.raises(EstimationError):
        BMFLCReference(lowpass_hz=5.0)


def test_non_finite_time_and_time_reversal_are_refused():
    """A NaN time used to make every weight NaN silently; going back in time integrated the
    low-pass backwards."""
    b = BMFLC()
    with pytest.raises(EstimationError, match="non-finite time"):
        b.update(float("nan"), [0.1, 0.0])
    np.testing.assert_array_equal(b.w, 0.0)
    with pytest.raises(EstimationError, match="2 numbers"):
        b.update(0.0, [0.1, 0.0, 0.3])
    ref = BMFLCReference()
    e = WristEstimate(0.0, np.array([0.1, 0.0]), np.zeros(2))
    ref(0.01, e)
    with pytest.raises(EstimationError, match="backwards"):
        ref(0.005, e)
    with pytest.raises(EstimationError, match="non-finite rate"):
        ref(0.015, WristEstimate(0.015, np.array([0.1, 0.0]), np.array([np.nan, 0.0])))
