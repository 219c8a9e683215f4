"""Voluntary-motion filtering with a band-limited multiple Fourier linear combiner (Sec. 5).

The paper assumes the voluntary reference ``θ_r,a`` known; on the device it has to be split
from the measured motion online. The BMFLC (Veluvolu et al.) models the tremor of each axis as
a sum of sines and cosines on a fixed frequency grid in the tremor band (4-8 Hz by default)::

    ŷ(t) = Σ_i w_s,i sin(ω_i t) + w_c,i cos(ω_i t)

and adapts the weights online. The voluntary part is ``θ_a - ŷ``.

Adaptation: the default is the Kalman form of the BMFLC (BMFLC-KF, Veluvolu & Ang): the
weights are a random walk (variance ``q`` per sample) observed through the basis with noise
variance ``r``; the gain is shared by all channels (same regressors), so one ``2n x 2n``
covariance update per sample serves both axes. Plain LMS (``method="lms"``, step ``mu``) is
available; it is cheaper but it cannot resolve neighbouring grid frequencies within its short
memory, so off-grid tremor frequencies are tracked with rotating weights and errors of 10-50%
(measured on 4.5-7.3 Hz tones; the Kalman form stays within 2-9%).

Voluntary motion is large and slow; fed to the LMS as is, it would bias the weights. It is
removed first by a Butterworth high-pass (4th order, 2 Hz by default). To keep the tremor
estimate free of the high-pass phase lead, the LMS uses *filtered* regressors (filtered-x
LMS): the high-passed basis is known exactly in steady state,
``HP{sin ω t} = |H(ω)| sin(ω t + ∠H(ω))``, so the weights fit the high-passed measurement
but describe the unfiltered tremor, and ``ŷ`` uses the plain basis. The derivative of the
estimate is analytic, ``ẏ = Σ ω_i (w_s,i cos ω_i t - w_c,i sin ω_i t)``.

Cost per sample: one sine/cosine per frequency, one ``2n x 2n`` rank-one update (Kalman form)
and a few vector operations, no Python loop over the frequencies. The per-sample
:meth:`BMFLC.update` is the real-time entry point; :meth:`BMFLC.filter` runs it over a
recording.

A WFLC (adaptive single frequency) is not implemented: the band-limited grid covers the
17-frequency tremor model of the simulations.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..exceptions import EstimationError
from ..signals import WristEstimate

__all__ = ["BMFLC", "BMFLCReference"]


class BMFLC:
    """Band-limited multiple Fourier linear combiner on ``n_channels`` signals."""

    def __init__(self, f_lo: float = 4.0, f_hi: float = 8.0, df: float = 0.2,
                 n_channels: int = 2, rate_hz: float = 200.0, method: str = "kf",
                 q: float = 1e-5, r: float = 1e-4, mu: float = 0.01,
                 highpass_hz: float | None = 1.5, highpass_order: int = 4) -> None:
        """Args:
        f_lo, f_hi: Tremor band [Hz].
        df: Frequency step of the grid [Hz].
        n_channels: Number of signals (2: RUD, FE).
        rate_hz: Sampling rate [Hz].
        method: ``"kf"`` (BMFLC-KF, default) or ``"lms"``.
        q: Random-walk variance of each weight per sample (``kf``) [unit²].
        r: Measurement-noise variance (``kf``) [unit²]; ``q/r`` sets the memory.
        mu: LMS step size (``lms``) [1/unit²]; the weights settle in ~``1/mu`` samples.
        highpass_hz: Cut-off of the voluntary-motion high-pass [Hz] (``None``: none).
        highpass_order: Butterworth order of the high-pass.

        Raises:
            EstimationError: for an empty band, a band above Nyquist, a bad method or step.
        """
        if not (0 < f_lo <= f_hi < rate_hz / 2 and df > 0):
            raise EstimationError(f"bad BMFLC band {f_lo}..{f_hi} Hz (step {df}) at "
                                  f"{rate_hz} Hz")
        if method not in ("kf", "lms"):
            raise EstimationError(f"BMFLC method must be 'kf' or 'lms', got {method!r}")
        for name, v in (("mu", mu), ("q", q), ("r", r)):
            if not (v > 0 and math.isfinite(v)):
                raise EstimationError(f"BMFLC {name} must be > 0, got {v}")
        self.method = method
        self.q = float(q)
        self.r = float(r)
        n = math.floor((f_hi - f_lo) / df + 1e-9) + 1
        self.frequencies_hz = f_lo + df * np.arange(n)
        self.omega = 2 * np.pi * self.frequencies_hz
        self.mu = float(mu)
        self.n_channels = int(n_channels)
        self.rate_hz = float(rate_hz)
        self.highpass_hz = highpass_hz
        if highpass_hz is not None:
            if not (0 < highpass_hz < f_lo):
                raise EstimationError(f"high-pass cut-off {highpass_hz} Hz must lie below the "
                                      f"band ({f_lo} Hz)")
            from scipy import signal  # scipy.signal costs ~1-2.6 s to import: only when used

            self._sos = signal.butter(highpass_order, highpass_hz, "highpass", fs=rate_hz,
                                      output="sos")
            _, H = signal.sosfreqz(self._sos, worN=self.frequencies_hz, fs=rate_hz)
            self._zi_unit = signal.sosfilt_zi(self._sos)  # steady state for a unit input
        else:
            self._sos = np.zeros((0, 6))
            self._zi_unit = np.zeros((0, 2))
            H = np.ones(n, dtype=complex)
        # filtered basis: [φ̃_s; φ̃_c] = G [sin; cos] per frequency
        g, psi = np.abs(H), np.angle(H)
        self._gcs = g * np.cos(psi)
        self._gsn = g * np.sin(psi)
        self._zi = np.zeros((self._sos.shape[0], 2, self.n_channels))
        self._started = False
        self.w = np.zeros((self.n_channels, 2 * n))
        """Weights ``[w_s (n), w_c (n)]`` per channel."""
        self.tremor = np.zeros(self.n_channels)
        """Tremor estimate at the last update."""
        self.tremor_rate = np.zeros(self.n_channels)
        """Its time derivative [unit/s]."""
        self._phi = np.zeros(2 * n)
        self._phif = np.zeros(2 * n)
        self.P = np.eye(2 * n)
        """Weight covariance of the Kalman form (shared by the channels)."""
        self._diag = np.diag_indices(2 * n)

    def reset(self) -> None:
        """Zero the weights and the high-pass state."""
        self._zi[...] = 0.0
        self._started = False
        self.w[...] = 0.0
        self.P = np.eye(self.w.shape[1])
        self.tremor = np.zeros(self.n_channels)
        self.tremor_rate = np.zeros(self.n_channels)

    def _highpass(self, x: np.ndarray) -> np.ndarray:
        y = x
        for k in range(self._sos.shape[0]):  # transposed direct form II, per section
            b0, b1, b2, _, a1, a2 = self._sos[k]
            z = self._zi[k]
            out = b0 * y + z[0]
            z[0] = b1 * y - a1 * out + z[1]
            z[1] = b2 * y - a2 * out
            y = out
        return y

    def update(self, t: float, x: Any) -> np.ndarray:
        """Adapt on the sample ``x`` (n_channels,) at time ``t`` [s]; return the tremor.

        Raises:
            EstimationError: for a non-finite time, or a sample that is not a finite
                ``(n_channels,)`` vector.
        """
        try:
            x = np.asarray(x, dtype=float).reshape(self.n_channels)
        except (TypeError, ValueError) as exc:
            raise EstimationError(f"BMFLC: a sample must be {self.n_channels} numbers, got "
                                  f"{x!r}") from exc
        if not np.all(np.isfinite(x)):
            raise EstimationError(f"BMFLC: non-finite sample {x.tolist()}")
        if not math.isfinite(t):
            raise EstimationError(f"BMFLC: non-finite time t = {t}")
        n = self.omega.size
        arg = self.omega * t
        s, c = np.sin(arg), np.cos(arg)
        phi, phif = self._phi, self._phif
        phi[:n], phi[n:] = s, c
        phif[:n] = self._gcs * s + self._gsn * c
        phif[n:] = self._gcs * c - self._gsn * s
        if not self._started:  # start the high-pass at rest on the first sample (no step)
            self._zi[...] = self._zi_unit[:, :, None] * x[None, None, :]
            self._started = True
        xh = self._highpass(x)
        err = xh - self.w @ phif
        if self.method == "kf":
            Pp = self.P @ phif
            k = Pp / (phif @ Pp + self.r)
            self.w += np.outer(err, k)
            self.P -= np.outer(k, Pp)
            self.P[self._diag] += self.q
        else:
            self.w += (2.0 * self.mu) * np.outer(err, phif)
        self.tremor = self.w @ phi
        dphi = np.concatenate([self.omega * c, -self.omega * s])
        self.tremor_rate = self.w @ dphi
        return self.tremor

    def envelope(self, t: float) -> np.ndarray:
        """Instantaneous tremor amplitude ``|Σ (w_s + j w_c) e^{j ω t}|`` per channel."""
        n = self.omega.size
        z = (self.w[:, :n] + 1j * self.w[:, n:]) @ np.exp(1j * self.omega * t)
        return np.abs(z)

    def filter(self, t: np.ndarray, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Run :meth:`update` over a recording (from the current state).

        Args:
            t: ``(n,)`` times [s].
            x: ``(n, n_channels)`` samples.

        Returns:
            ``(tremor, voluntary)`` each ``(n, n_channels)``.
        """
        t = np.asarray(t, dtype=float)
        x = np.asarray(x, dtype=float).reshape(t.size, self.n_channels)
        trem = np.empty_like(x)
        for k in range(t.size):  # recursive filter: one step per sample by nature
            trem[k] = self.update(float(t[k]), x[k])
        return trem, x - trem


class BMFLCReference:
    """Reference provider: the voluntary part of the measured motion.

    ``v = θ_a - ŷ`` (the measurement with the BMFLC tremor estimate removed) is smoothed by a
    critically damped second-order low-pass (``lowpass_hz``, default 3 Hz), whose state also
    gives the rate: ``θ_r,a = LP{v}``, ``θ̇_r,a = d/dt LP{v}``.

    The low-pass matters in closed loop. With ``θ_r,a = θ_a - ŷ`` exactly, the controller's
    error would be the tremor *estimate* ``ε_p = ŷ``, which lags the true residual tremor while
    the filter adapts; the tremor MRAC then adapts on a delayed error and can go unstable (it
    did in the Fig. 13 run). With the low-pass, the error is ``ε_p = θ_a - LP{θ_a - ŷ}``: in the
    tremor band it is the raw measurement (the low-pass removes ``θ_a - ŷ`` there), and the
    BMFLC keeps the tremor out of the voluntary estimate, where the low-pass alone would let
    4 Hz through at 36%. The price is the low-pass lag on voluntary motion (measured: 0.04 rad
    RMS for a 0.3 rad, 0.3 Hz motion; 0.001 rad without the low-pass). ``lowpass_hz=None``
    gives the plain ``θ_a - ŷ`` split.
    """

    def __init__(self, bmflc: BMFLC | None = None, lowpass_hz: float | None = 3.0) -> None:
        """Args:
        bmflc: The filter (default :class:`BMFLC` with its defaults, 2 channels).
        lowpass_hz: Corner of the voluntary-estimate low-pass [Hz] (``None``: none).

        Raises:
            EstimationError: for a corner not below the tremor band.
        """
        self.bmflc = BMFLC() if bmflc is None else bmflc
        if lowpass_hz is not None and not (0 < lowpass_hz < self.bmflc.frequencies_hz[0]):
            raise EstimationError(f"lowpass_hz must lie below the tremor band, got {lowpass_hz}")
        self.lowpass_hz = lowpass_hz
        self._x: np.ndarray | None = None
        self._xd = np.zeros(self.bmflc.n_channels)
        self._t: float | None = None

    def reset(self) -> None:
        """Reset the filter and the low-pass."""
        self.bmflc.reset()
        self._x = None
        self._xd = np.zeros(self.bmflc.n_channels)
        self._t = None

    def __call__(self, t: float, estimate: WristEstimate) -> tuple[np.ndarray, np.ndarray]:
        """Voluntary reference and its rate [rad], [rad/s].

        Raises:
            EstimationError: a time before the previous call's, or a non-finite estimate.
        """
        if self._t is not None and not t >= self._t:
            raise EstimationError(f"BMFLCReference: time went backwards ({self._t} -> {t})")
        if not np.all(np.isfinite(estimate.theta_a_dot)):
            raise EstimationError(f"BMFLCReference: non-finite rate {estimate.theta_a_dot}")
        y = self.bmflc.update(t, estimate.theta_a)
        v = estimate.theta_a - y
        if self.lowpass_hz is None:
            return v, estimate.theta_a_dot - self.bmflc.tremor_rate
        if self._x is None or self._t is None:
            self._x = v.copy()
            self._xd = estimate.theta_a_dot - self.bmflc.tremor_rate
        else:
            h = t - self._t
            w = 2 * np.pi * self.lowpass_hz
            n = max(1, math.ceil(h * w / 0.2))  # semi-implicit Euler, stable substeps
            hs = h / n
            for _ in range(n):
                self._xd = self._xd + hs * (w * w * (v - self._x) - 2.0 * w * self._xd)
                self._x = self._x + hs * self._xd
        self._t = t
        return self._x.copy(), self._xd.copy()
