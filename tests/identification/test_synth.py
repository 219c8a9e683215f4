"""Synthetic wrists and recordings of Sec. 6.1: ranges, exact velocities, noise, filter, seeds."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tawex_pin.description.params import WristParams
from tawex_pin.exceptions import ParameterError
from tawex_pin.identification.synth import (
    SINE_FREQUENCIES_HZ,
    add_noise,
    lowpass,
    normalise_variant,
    random_trajectory,
    random_wrist,
    render_recording,
    synth_recording,
    training_variants,
)
from tawex_pin.rotations import log3


def test_random_wrists_stay_within_the_sec_6_1_ranges() -> None:
    rng = np.random.default_rng(0)
    base = WristParams()
    cas = []
    for _ in range(200):
        w = random_wrist(rng)
        for nm in ("d_S1", "d_S2", "d_S3"):
            dev = np.abs(getattr(w, nm) - getattr(base, nm))
            assert np.all(dev <= 0.01 + 1e-15)
        for nm in ("R_S1", "R_S2", "R_S3"):
            assert np.linalg.norm(log3(getattr(w, nm))) <= math.radians(10) + 1e-12
        cas.append(w.c_a)
    assert min(cas) >= 0 and max(cas) <= 1 and np.std(cas) > 0.2  # uniform-ish, not constant
    assert random_wrist(rng, c_a=0.25).c_a == 0.25


def test_trajectory_spectrum_amplitudes_and_limits() -> None:
    assert SINE_FREQUENCIES_HZ.size == 41
    assert SINE_FREQUENCIES_HZ[0] == pytest.approx(0.25) and SINE_FREQUENCIES_HZ[-1] == 1.0
    rng = np.random.default_rng(1)
    peaks = []
    for _ in range(20):
        tr = random_trajectory(rng)
        assert tr.t.shape == (2000,) and tr.t[1] - tr.t[0] == pytest.approx(0.005)
        peak = np.max(np.abs(tr.theta_a), axis=0)
        assert peak[0] <= math.radians(20) + 1e-12 and peak[1] <= math.radians(30) + 1e-12
        peaks.append(peak)
        # the rate is the exact derivative of the position
        fd = np.gradient(tr.theta_a, tr.t, axis=0)
        assert np.max(np.abs(fd[2:-2] - tr.theta_a_dot[2:-2])) < 2e-3
    # FE is excited more strongly than RUD (k^1.5), and scaling hits the FE limit often
    peaks_a = np.array(peaks)
    assert np.median(peaks_a[:, 1]) > np.median(peaks_a[:, 0])
    # energy only below ~1 Hz
    tr = random_trajectory(np.random.default_rng(5), duration=40.0)
    spec = np.abs(np.fft.rfft(tr.theta_a[:, 1]))
    f = np.fft.rfftfreq(tr.t.size, 0.005)
    assert spec[f > 1.5].max() < 0.02 * spec.max()
    with pytest.raises(ParameterError):
        random_trajectory(rng, duration=0.0)


def test_rendered_velocities_are_exact(rng: np.random.Generator) -> None:
    w = random_wrist(rng)
    rec = render_recording(w, random_trajectory(rng))
    assert rec.theta_dot is not None and rec.d_w_dot is not None
    # central differences of the rendered pose agree to O(dt²)
    th_fd = np.gradient(rec.theta, rec.t, axis=0)[1:-1]
    d_fd = np.gradient(rec.d_w, rec.t, axis=0)[1:-1]
    assert np.max(np.abs(th_fd - rec.theta_dot[1:-1])) < 5e-4
    assert np.max(np.abs(d_fd - rec.d_w_dot[1:-1])) < 5e-5
    assert rec.wrist() is not None and rec.wrist().c_a == w.c_a  # type: ignore[union-attr]


def test_noise_and_filter_variants(rng: np.random.Generator) -> None:
    w = random_wrist(rng)
    v = training_variants(rng, w)
    clean, noisy, filt = v["noise_free"], v["noisy"], v["filtered"]
    e_th = noisy.theta - clean.theta
    e_d = noisy.d_w - clean.d_w
    assert np.max(np.abs(e_th)) <= math.radians(1) and np.max(np.abs(e_th)) > math.radians(0.99)
    assert np.max(np.abs(e_d)) <= 0.0025 and np.max(np.abs(e_d)) > 0.00249
    assert abs(np.mean(e_th)) < 1e-3  # zero-mean uniform
    assert filt.n_samples == clean.n_samples - 40
    np.testing.assert_array_equal(filt.t, clean.t[20:-20])
    assert filt.theta_dot is not None and clean.theta_dot is not None
    np.testing.assert_array_equal(filt.theta_dot, clean.theta_dot[20:-20])  # truth kept
    # low-pass removes most of the noise but keeps the motion (zero phase: no lag)
    err_f = np.sqrt(np.mean((filt.theta - clean.theta[20:-20]) ** 2))
    err_n = np.sqrt(np.mean(e_th**2))
    assert err_f < 0.25 * err_n
    assert [r.meta["variant"] for r in v.values()] == ["noise_free", "noisy", "filtered"]


def test_same_seed_same_recording_different_seed_different() -> None:
    a = synth_recording(9, noise="filtered", duration=2.0)
    b = synth_recording(9, noise="filtered", duration=2.0)
    c = synth_recording(10, noise="filtered", duration=2.0)
    for k, x in a.columns().items():
        np.testing.assert_array_equal(x, b.columns()[k])
    assert a.meta["wrist"] == b.meta["wrist"] != c.meta["wrist"]
    assert not np.array_equal(a.theta, c.theta)


def test_variant_names_and_filter_errors(rng: np.random.Generator) -> None:
    assert normalise_variant("none") == normalise_variant("noise_free") == "noise_free"
    with pytest.raises(ParameterError, match="unknown data variant 'loud'"):
        normalise_variant("loud")
    rec = synth_recording(1, duration=0.2)
    from tawex_pin.exceptions import DataError

    with pytest.raises(DataError, match="too few samples"):
        lowpass(rec)
    with pytest.raises(DataError, match="cut-off"):
        lowpass(synth_recording(1, duration=2.0), cutoff=150.0)
    noisy = add_noise(rec, rng, angle_noise=0.0, displacement_noise=0.0)
    np.testing.assert_array_equal(noisy.theta, rec.theta)


@pytest.mark.parametrize("kw, pattern", [
    ({"seed": -1}, r"seed: must be an integer >= 0"),
    ({"seed": 1.5}, r"seed: must be an integer >= 0"),
    ({"rate": 1.0}, r"trajectory.rate: 1 Hz is too slow for sines up to 1 Hz"),
    ({"rate": 1e9, "duration": 1e3}, r"at most 10000000 are generated"),
])
def test_bad_synthesis_settings_are_parameter_errors(kw, pattern) -> None:
    """A negative seed used to escape as numpy's ValueError, 1 Hz sampling as an aliasing
    'units disagree' error, and a huge run as a MemoryError."""
    with pytest.raises(ParameterError, match=pattern):
        synth_recording(**kw)
