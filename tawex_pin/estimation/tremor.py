"""Tremor of a recorded wrist motion: dominant band and amplitude (paper Sec. 5, 6.2).

Two estimates side by side, as a clinician would want them:

* **spectral** (Welch's averaged periodogram, Hann window, of each wrist coordinate after
  removing the slow voluntary motion with a 2 Hz high-pass): the dominant frequency is the peak
  of the power spectral density in the search band, the band is where the PSD stays above half
  the peak (the -3 dB width), the amplitude is the RMS from the PSD integrated over that band
  (widened by the window's main lobe, two bins each side);
* **BMFLC** (:class:`~tawex_pin.estimation.bmflc.BMFLC`, the online filter the controllers
  use): the tremor estimate's RMS per axis and the frequency of its largest weight amplitude
  over the second half of the recording.

Physical tremor is 4-12 Hz (essential tremor 4-8 Hz; Deuschl et al., Mov. Disord. 1998); the
paper models it at 4-8 Hz. Angles in rad, frequencies in Hz.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..exceptions import DataError

__all__ = ["TremorAnalysis", "analyse_tremor"]

AXES = ("RUD", "FE")


@dataclass(frozen=True)
class TremorAnalysis:
    """Dominant tremor band and amplitude of a recording, per wrist axis [RUD, FE]."""

    rate_hz: float
    """Sampling rate of the recording [Hz]."""
    search_band_hz: tuple[float, float]
    """Band searched for the peak [Hz]."""
    frequencies_hz: np.ndarray
    """Frequencies of the PSD [Hz]."""
    psd: np.ndarray
    """(2, n) PSD of each axis [rad²/Hz]."""
    peak_hz: np.ndarray
    """(2,) spectral peak of each axis [Hz]."""
    band_hz: np.ndarray
    """(2, 2) half-power band [lo, hi] of each axis [Hz]."""
    rms_rad: np.ndarray
    """(2,) RMS of the motion band-passed to its band [rad]."""
    bmflc_peak_hz: np.ndarray
    """(2,) frequency of the BMFLC's largest weight amplitude [Hz]."""
    bmflc_rms_rad: np.ndarray
    """(2,) RMS of the BMFLC tremor estimate over the second half [rad]."""

    @property
    def dominant_axis(self) -> int:
        """Index (0 RUD, 1 FE) of the axis with the larger tremor."""
        return int(np.argmax(self.rms_rad))

    def summary(self) -> dict[str, Any]:
        """JSON-ready numbers (degrees beside radians for a reader)."""
        out: dict[str, Any] = {"rate_hz": self.rate_hz,
                               "search_band_hz": list(self.search_band_hz),
                               "dominant_axis": AXES[self.dominant_axis]}
        for i, ax in enumerate(AXES):
            out[ax] = {
                "peak_hz": float(self.peak_hz[i]),
                "band_hz": [float(x) for x in self.band_hz[i]],
                "rms_rad": float(self.rms_rad[i]),
                "rms_deg": math.degrees(float(self.rms_rad[i])),
                "bmflc_peak_hz": float(self.bmflc_peak_hz[i]),
                "bmflc_rms_rad": float(self.bmflc_rms_rad[i]),
            }
        return out


def _half_power_band(f: np.ndarray, p: np.ndarray, k: int) -> tuple[float, float]:
    half = 0.5 * p[k]
    lo = k
    while lo > 0 and p[lo - 1] >= half:
        lo -= 1
    hi = k
    while hi < p.size - 1 and p[hi + 1] >= half:
        hi += 1
    df = f[1] - f[0]
    return float(f[lo] - 0.5 * df), float(f[hi] + 0.5 * df)


def analyse_tremor(t: np.ndarray, theta_a: np.ndarray,
                   search_band_hz: tuple[float, float] = (3.0, 12.0),
                   segment_s: float = 4.0) -> TremorAnalysis:
    """Dominant tremor band and amplitude of the wrist coordinates ``theta_a`` (n, 2) [rad].

    Args:
        t: (n,) uniformly spaced sample times [s].
        theta_a: (n, 2) wrist coordinates [RUD, FE] [rad].
        search_band_hz: Band searched for the spectral peak [Hz] (physical tremor: 3-12 Hz).
        segment_s: Welch segment length [s] (frequency resolution ``1/segment_s``).

    Raises:
        DataError: fewer than two segments of data, non-uniform or non-finite samples, a
            search band above Nyquist, or no tremor (a flat spectrum in the band).
    """
    from .bmflc import BMFLC

    t = np.asarray(t, float)
    x = np.asarray(theta_a, float)
    if x.ndim != 2 or x.shape[1] != 2 or t.shape != (x.shape[0],):
        raise DataError(f"tremor analysis needs t (n,) and theta_a (n, 2), got {t.shape}, "
                        f"{x.shape}")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(x))):
        raise DataError("tremor recording has non-finite samples")
    dt = np.diff(t)
    if dt.size < 1 or np.any(dt <= 0) or np.ptp(dt) > 1e-6 * np.mean(dt):
        raise DataError("tremor recording must be uniformly sampled (strictly increasing t)")
    rate = 1.0 / float(np.mean(dt))
    lo, hi = search_band_hz
    if not (0.0 < lo < hi < 0.5 * rate):
        raise DataError(f"tremor search band {lo}..{hi} Hz must lie in (0, {0.5 * rate:g}) Hz "
                        f"(half the {rate:g} Hz sampling rate)")
    nseg = round(segment_s * rate)
    if x.shape[0] < 2 * nseg:
        raise DataError(f"tremor recording of {x.shape[0] / rate:.3g} s is too short: at least "
                        f"{2 * segment_s:g} s are needed for the spectrum")
    from scipy import signal  # scipy.signal costs ~1-2.6 s to import: only when used

    hp = signal.butter(4, 2.0, "highpass", fs=rate, output="sos")
    xh = signal.sosfiltfilt(hp, x, axis=0)
    f, P = signal.welch(xh, fs=rate, nperseg=nseg, axis=0)
    P = P.T  # (2, n)
    inband = (f >= lo) & (f <= hi)
    idx = np.flatnonzero(inband)
    peak = np.zeros(2)
    band = np.zeros((2, 2))
    rms = np.zeros(2)
    for i in range(2):
        k = idx[int(np.argmax(P[i, idx]))]
        if not P[i, k] > 0:
            raise DataError(f"no tremor in the {AXES[i]} motion ({lo}-{hi} Hz is flat)")
        peak[i] = f[k]
        b_lo, b_hi = _half_power_band(f, P[i], k)
        b_lo, b_hi = max(b_lo, 0.5), min(b_hi, 0.45 * rate)
        band[i] = (b_lo, b_hi)
        # the PSD integrates to the variance; the Hann window spreads a tone over +-2 bins
        df = f[1] - f[0]
        sel = (f >= b_lo - 2 * df) & (f <= b_hi + 2 * df)
        rms[i] = float(np.sqrt(np.sum(P[i, sel]) * df))
    flo, fhi = float(np.min(band[:, 0])), float(np.max(band[:, 1]))
    bm = BMFLC(f_lo=max(flo, 2.5), f_hi=max(fhi, max(flo, 2.5) + 0.5), df=0.25,
               n_channels=2, rate_hz=rate, highpass_hz=2.0)
    trem, _ = bm.filter(t, x)
    half = x.shape[0] // 2
    n_f = bm.frequencies_hz.size
    amp = np.hypot(bm.w[:, :n_f], bm.w[:, n_f:])  # weight amplitude per frequency
    return TremorAnalysis(
        rate_hz=rate, search_band_hz=(float(lo), float(hi)), frequencies_hz=f, psd=P,
        peak_hz=peak, band_hz=band, rms_rad=rms,
        bmflc_peak_hz=bm.frequencies_hz[np.argmax(amp, axis=1)],
        bmflc_rms_rad=np.sqrt(np.mean(trem[half:] ** 2, axis=0)))
