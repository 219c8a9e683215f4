"""Tremor band and amplitude from a recorded motion: Welch and BMFLC against known tones."""

from __future__ import annotations

import numpy as np
import pytest

from tawex_pin.estimation.tremor import analyse_tremor
from tawex_pin.exceptions import DataError


def _motion(f_rud=6.0, f_fe=5.2, a_rud_deg=1.0, a_fe_deg=2.0, T=20.0, rate=200.0, seed=0):
    a_rud, a_fe = np.radians(a_rud_deg), np.radians(a_fe_deg)
    rng = np.random.default_rng(seed)
    t = np.arange(round(T * rate)) / rate
    vol = np.stack([np.radians(15) * np.sin(0.5 * t), np.radians(30) * np.sin(0.3 * t)], 1)
    trem = np.stack([a_rud * np.sin(2 * np.pi * f_rud * t + 0.3),
                     a_fe * np.sin(2 * np.pi * f_fe * t)], 1)
    return t, vol + trem + rng.normal(0, np.radians(0.05), trem.shape), trem


def test_known_tones_are_found_by_both_routes():
    t, x, trem = _motion()
    a = analyse_tremor(t, x)
    np.testing.assert_allclose(a.peak_hz, [6.0, 5.25], atol=0.26)  # 0.25 Hz bins
    assert np.all(a.band_hz[:, 0] < a.peak_hz) and np.all(a.peak_hz < a.band_hz[:, 1])
    true_rms = np.sqrt(np.mean(trem ** 2, axis=0))
    np.testing.assert_allclose(a.rms_rad, true_rms, rtol=0.1)
    np.testing.assert_allclose(a.bmflc_peak_hz, [6.0, 5.25], atol=0.26)
    np.testing.assert_allclose(a.bmflc_rms_rad, true_rms, rtol=0.25)
    assert a.dominant_axis == 1
    s = a.summary()
    assert s["dominant_axis"] == "FE" and s["FE"]["rms_deg"] == pytest.approx(
        np.degrees(a.rms_rad[1]))


@pytest.mark.parametrize("bad, match", [
    (lambda t, x: (t[:300], x[:300]), "too short"),
    (lambda t, x: (t, np.where(np.arange(t.size)[:, None] == 5, np.nan, x)), "non-finite"),
    (lambda t, x: (t[::-1], x), "uniformly sampled"),
    (lambda t, x: (t, x[:, :1]), r"theta_a \(n, 2\)"),
])
def test_bad_recordings_are_data_errors(bad, match):
    t, x, _ = _motion(T=10.0)
    with pytest.raises(DataError, match=match):
        analyse_tremor(*bad(t, x))


def test_band_above_nyquist_is_refused():
    t, x, _ = _motion(T=10.0)
    with pytest.raises(DataError, match="half the 200 Hz"):
        analyse_tremor(t, x, search_band_hz=(3.0, 150.0))
