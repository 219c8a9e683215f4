"""The physical fit through the Sec. 6.1 low-pass (PhysicalFitSettings.filter_model)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tawex_pin.exceptions import ParameterError
from tawex_pin.identification.physical import (
    LowpassModel,
    PhysicalFitReport,
    PhysicalFitSettings,
    _extrapolate,
    fit_physical_recording,
)
from tawex_pin.identification.robust import relative_velocity_errors
from tawex_pin.identification.synth import (
    lowpass,
    lowpass_samples,
    random_trajectory,
    random_wrist,
    render_recording,
)


@pytest.fixture(scope="module")
def clean_pair():
    rng = np.random.default_rng(9)
    w = random_wrist(rng, c_a=0.3)
    # 3 s: noise-free, so the exactness checked here does not depend on the length
    clean = render_recording(w, random_trajectory(rng, duration=3.0))
    tests = [render_recording(w, random_trajectory(rng, duration=4.0))]
    return clean, lowpass(clean), tests


def test_lowpass_model_reads_the_filter_and_refuses_altered_recordings(clean_pair) -> None:
    clean, filt, _ = clean_pair
    spec, why = LowpassModel.from_recording(filt)
    assert why == "modelled" and spec == LowpassModel(200.0, 2.0, 4, 20)
    assert LowpassModel.from_recording(clean) == (None, "none")
    for altered in (filt.slice(5), filt.slice(None, None, 2)):
        spec, why = LowpassModel.from_recording(altered)
        assert spec is None and why.startswith("not modelled")
    # the filter applied to the untrimmed signal, trimmed: exactly the recording's samples
    np.testing.assert_array_equal(LowpassModel(200.0, 2.0, 4, 20).apply(clean.theta),
                                  filt.theta)
    np.testing.assert_array_equal(
        lowpass_samples(clean.d_w, 200.0, 2.0, 4)[20:-20], filt.d_w)


def test_extrapolation_is_exact_for_quadratics() -> None:
    s = np.arange(-7, 107, dtype=float)
    a = np.stack([0.3 - 0.01 * s + 2e-4 * s**2, -0.1 + 3e-3 * s], axis=1)
    np.testing.assert_allclose(_extrapolate(a[7:-7], 7), a, atol=1e-12)


def test_filter_model_removes_the_low_pass_bias(clean_pair) -> None:
    """Noise-free filtered data, no prior: without the filter model the fit is biased by the
    filter (edge transients, attenuated harmonics); through the filter it is nearly exact."""
    _, filt, tests = clean_pair
    # one c_a start (the same for both fits): the bias, not the start search, is tested here
    on = fit_physical_recording(filt, PhysicalFitSettings(prior=False, filter_model=True,
                                                          c_a_starts=(0.5,)), strict=False)
    off = fit_physical_recording(filt, PhysicalFitSettings(prior=False, filter_model=False,
                                                           c_a_starts=(0.5,)), strict=False)
    e_on = relative_velocity_errors(on, tests)["rel_rmse_theta_y_dot"]
    e_off = relative_velocity_errors(off, tests)["rel_rmse_theta_y_dot"]
    assert on.report is not None and off.report is not None
    assert on.report.filter_model.startswith("modelled (")
    assert off.report.filter_model == "none"
    assert e_on < 0.1 * e_off and e_on < 2e-3
    assert on.report.cost < 0.05 * off.report.cost
    back = PhysicalFitReport.from_dict(on.report.to_dict())
    assert back.filter_model == on.report.filter_model
    assert PhysicalFitReport.from_dict(
        {k: v for k, v in off.report.to_dict().items() if k != "filter_model"}
    ).filter_model == "none"


def test_a_slice_of_a_filtered_recording_is_fitted_as_raw_poses(clean_pair) -> None:
    _, filt, _ = clean_pair
    m = fit_physical_recording(filt.slice(3), PhysicalFitSettings(filter_model=True,
                                                                  c_a_starts=(0.5,)),
                               strict=False)
    assert m.report is not None and m.report.filter_model.startswith("not modelled")
    assert math.isfinite(m.report.cost)


@pytest.mark.parametrize("bad", [0, 21, 2.5, 2.0, "2", True])
def test_filter_iterations_are_validated(bad) -> None:
    with pytest.raises(ParameterError, match="filter_iterations"):
        PhysicalFitSettings(filter_iterations=bad)
