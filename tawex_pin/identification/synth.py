"""Synthetic wrists and recordings for the regression study (paper Sec. 6.1).

* Random wrists (conventions): each component of ``d_S1, d_S2, d_S3`` perturbed uniformly within
  ±1 cm of the Eq. 32 defaults, each ``R_S1, R_S2, R_S3`` a rotation by an angle uniform in
  [0, 10°] about a uniformly random axis, ``c_a`` uniform in [0, 1].
* Random trajectories of ``θ_a* = [RUD, FE]`` (facts sheet): 10 s at 200 Hz; per axis a sum of
  41 sinusoids with frequencies ``2^linspace(-2, 0, 41)`` Hz, amplitudes uniform in
  ``[0, k^1.5 · 3°]`` (k = 1 RUD, k = 2 FE) and phases uniform in [0, 2π); an axis whose peak
  exceeds the anatomical range (±20° RUD, ±30° FE) is scaled down to it.
* Rendering through :mod:`tawex_pin.wrist` (Eq. 31-33) gives ``Θ``, ``d_w`` and the exact
  velocities: ``Θ̇ = E(Θ)^{-1} ω`` from the LOCAL angular velocity ``ω`` of A2 and
  ``ḋ_w = R_w v`` from its LOCAL linear velocity ``v``.
* Variants: ``noise_free``; ``noisy`` (uniform ±1° on each Euler angle, ±0.25 cm on each ``d_w``
  component); ``filtered`` (the noisy data low-passed at 2 Hz with a zero-phase Butterworth filter,
  then 20 samples cut from each end). Velocity columns always hold the noise-free truth.

Every function takes a :class:`numpy.random.Generator`; nothing uses global random state.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..description.params import WristParams
from ..exceptions import DataError, ParameterError
from ..kinematics.wrist import wrist_jacobian, wrist_transform
from ..rotations import euler_zyx_from_matrix, euler_zyx_rate_matrix
from .data import Recording, wrist_to_dict

__all__ = [
    "SINE_FREQUENCIES_HZ",
    "VARIANTS",
    "Trajectory",
    "add_noise",
    "lowpass",
    "lowpass_samples",
    "normalise_variant",
    "random_rotation",
    "random_trajectory",
    "random_wrist",
    "render_recording",
    "synth_recording",
    "training_variants",
]

#: The 41 frequencies of the training trajectories [Hz] (0.25 to 1 Hz).
SINE_FREQUENCIES_HZ = 2.0 ** np.linspace(-2.0, 0.0, 41)
#: The sampling rate must give at least this many samples per period of the fastest sine.
MIN_SAMPLES_PER_PERIOD = 10
#: Largest number of samples a synthetic trajectory may have (about 10 minutes at 20 kHz).
MAX_SAMPLES = 10_000_000
#: Data variants of Sec. 6.1, in the order of Fig. 7.
VARIANTS = ("noise_free", "noisy", "filtered")
_VARIANT_ALIASES = {"none": "noise_free", "noise_free": "noise_free", "noise-free": "noise_free",
                    "noisy": "noisy", "filtered": "filtered"}


def normalise_variant(name: str) -> str:
    """``none``/``noise_free`` -> ``noise_free``; ``noisy``; ``filtered``.

    Raises:
        ParameterError: for another name.
    """
    try:
        return _VARIANT_ALIASES[str(name).strip().lower()]
    except KeyError:
        raise ParameterError("noise", f"unknown data variant {name!r}; use none, noisy or "
                                      "filtered") from None


def random_rotation(rng: np.random.Generator, max_angle: float) -> np.ndarray:
    """A rotation by an angle uniform in ``[0, max_angle]`` [rad] about a uniform random axis."""
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    ang = rng.uniform(0.0, max_angle)
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + math.sin(ang) * K + (1.0 - math.cos(ang)) * K @ K


def random_wrist(rng: np.random.Generator, base: WristParams | None = None,
                 d_range: float = 0.01, max_angle: float = math.radians(10.0),
                 c_a: float | None = None, held: Sequence[str] = ()) -> WristParams:
    """A random wrist of Sec. 6.1 around ``base`` (default: the Eq. 32 wrist).

    Args:
        rng: Random generator.
        base: Nominal wrist whose ``d_S`` are perturbed and whose ranges are kept.
        d_range: Half-width of the uniform perturbation of each ``d_S`` component [m].
        max_angle: Largest rotation angle of each ``R_S`` [rad] (the base ``R_S`` are replaced).
        c_a: Fixed ``c_a``; ``None`` draws it uniformly in [0, 1].
        held: Wrist fields copied from ``base`` instead of drawn (the fields a user set); the
            draws are still made, so the other fields do not change.

    Raises:
        ParameterError: for a name in ``held`` that is not a wrist field.
    """
    base = base or WristParams()
    new: dict[str, Any] = {nm: np.asarray(getattr(base, nm)) + rng.uniform(-d_range, d_range, 3)
                           for nm in ("d_S1", "d_S2", "d_S3")}
    new.update({nm: random_rotation(rng, max_angle) for nm in ("R_S1", "R_S2", "R_S3")})
    new["c_a"] = float(rng.uniform(0.0, 1.0)) if c_a is None else float(c_a)
    names = {f.name for f in dataclasses.fields(base)}
    for nm in held:
        if nm not in names:
            raise ParameterError(f"wrist.{nm}", f"not a wrist field (valid: {sorted(names)})")
        new.pop(nm, None)
    return dataclasses.replace(base, **new)


@dataclass(frozen=True, eq=False)
class Trajectory:
    """A wrist trajectory ``θ_a*(t)`` with its exact rate.

    Attributes:
        t: ``(N,)`` [s].
        theta_a: ``(N, 2)`` ``[RUD, FE]`` [rad].
        theta_a_dot: ``(N, 2)`` [rad/s].
    """

    t: np.ndarray
    theta_a: np.ndarray
    theta_a_dot: np.ndarray


def random_trajectory(rng: np.random.Generator, duration: float = 10.0, rate: float = 200.0,
                      frequencies: np.ndarray = SINE_FREQUENCIES_HZ,
                      amplitude: float = math.radians(3.0),
                      limits: tuple[float, float] = (math.radians(20.0), math.radians(30.0))
                      ) -> Trajectory:
    """A random multisine ``θ_a*`` trajectory (Sec. 6.1, facts sheet).

    Axis k (k = 1 RUD, k = 2 FE) is ``Σ_i a_i sin(2π f_i t + φ_i)`` with ``a_i`` uniform in
    ``[0, k^1.5 · amplitude]`` and ``φ_i`` uniform in [0, 2π); an axis whose peak exceeds
    ``limits[k-1]`` is scaled down to peak exactly there.

    Args:
        rng: Random generator.
        duration: Length [s].
        rate: Sampling rate [Hz]; ``round(duration · rate)`` samples from t = 0.
        frequencies: Sine frequencies [Hz].
        amplitude: Amplitude bound for k = 1 [rad] (3°).
        limits: Anatomical half-ranges ``(RUD, FE)`` [rad].

    Raises:
        ParameterError: for a non-positive duration, rate or limit, a rate below
            :data:`MIN_SAMPLES_PER_PERIOD` samples per period of the fastest sine (the sampled
            trajectory would not show its motion), or more than :data:`MAX_SAMPLES` samples.
    """
    if not (duration > 0 and rate > 0 and min(limits) > 0):
        raise ParameterError("trajectory", "duration, rate and limits must be positive")
    f = np.asarray(frequencies, dtype=float)
    if f.ndim != 1 or f.size == 0 or not np.all(np.isfinite(f) & (f > 0)):
        raise ParameterError("trajectory.frequencies", "must be positive finite numbers [Hz]")
    f_max = float(f.max())
    if rate < MIN_SAMPLES_PER_PERIOD * f_max:
        raise ParameterError("trajectory.rate", f"{rate:g} Hz is too slow for sines up to "
                             f"{f_max:g} Hz; use at least {MIN_SAMPLES_PER_PERIOD * f_max:g} Hz")
    n = round(duration * rate)
    if n > MAX_SAMPLES:
        raise ParameterError("trajectory", f"{duration:g} s at {rate:g} Hz is {n} samples; at "
                             f"most {MAX_SAMPLES} are generated")
    t = np.arange(n) / rate
    th = np.empty((n, 2))
    thd = np.empty((n, 2))
    for k in range(2):
        a = rng.uniform(0.0, (k + 1) ** 1.5 * amplitude, f.size)
        ph = rng.uniform(0.0, 2.0 * math.pi, f.size)
        arg = 2.0 * math.pi * np.outer(t, f) + ph
        th[:, k] = np.sin(arg) @ a
        thd[:, k] = np.cos(arg) @ (a * 2.0 * math.pi * f)
        peak = float(np.max(np.abs(th[:, k])))
        if peak > limits[k]:
            th[:, k] *= limits[k] / peak
            thd[:, k] *= limits[k] / peak
    return Trajectory(t=t, theta_a=th, theta_a_dot=thd)


def render_recording(wrist: WristParams, traj: Trajectory,
                     meta: Mapping[str, Any] | None = None) -> Recording:
    """The noise-free recording of ``traj`` on ``wrist`` (Eq. 31-33), with exact velocities.

    ``Θ`` are the z-y-x Euler angles of ``R_w``; ``Θ̇ = E(Θ)^{-1} ω`` and ``ḋ_w = R_w v`` with
    ``[v; ω] = J_w(θ_a*) θ̇_a*`` the LOCAL twist of A2 (:func:`tawex_pin.wrist.wrist_jacobian`).
    The metadata records the wrist parameters under ``"wrist"``.
    """
    R, d = wrist_transform(wrist, traj.theta_a)
    theta = euler_zyx_from_matrix(R)
    twist = np.einsum("...ij,...j->...i", wrist_jacobian(wrist, traj.theta_a), traj.theta_a_dot)
    theta_dot = np.linalg.solve(euler_zyx_rate_matrix(theta), twist[:, 3:, None])[..., 0]
    d_dot = np.einsum("...ij,...j->...i", R, twist[:, :3])
    m = {"source": "synthetic", "variant": "noise_free", **dict(meta or {}),
         "wrist": wrist_to_dict(wrist)}
    return Recording(t=traj.t, theta=theta, d_w=d, theta_dot=theta_dot, d_w_dot=d_dot,
                     theta_a_true=traj.theta_a, meta=m, source="<synthetic>")


def add_noise(rec: Recording, rng: np.random.Generator, angle_noise: float = math.radians(1.0),
              displacement_noise: float = 0.0025) -> Recording:
    """Uniform noise on ``Θ`` (±``angle_noise`` [rad]) and ``d_w`` (±``displacement_noise`` [m]).

    Velocity and truth columns are kept noise-free (they serve evaluation only).
    """
    n = rec.n_samples
    theta = rec.theta + rng.uniform(-angle_noise, angle_noise, (n, 3))
    d = rec.d_w + rng.uniform(-displacement_noise, displacement_noise, (n, 3))
    meta = {**rec.meta, "variant": "noisy", "angle_noise_rad": angle_noise,
            "displacement_noise_m": displacement_noise}
    return dataclasses.replace(rec, theta=theta, d_w=d, meta=meta)


def lowpass_samples(y: np.ndarray, fs: float, cutoff: float, order: int) -> np.ndarray:
    """The zero-phase Butterworth low-pass of :func:`lowpass` on an array, along axis 0.

    ``scipy.signal.sosfiltfilt`` (default odd padding) of ``butter(order, cutoff, fs=fs)``; the
    physical fit's filter model (:mod:`.physical`) applies it to the model's own signal.

    Args:
        y: ``(N, ...)`` samples.
        fs: Sampling rate [Hz].
        cutoff: Cut-off [Hz], in ``(0, fs/2)``.
        order: Butterworth order.
    """
    from scipy.signal import butter, sosfiltfilt

    return sosfiltfilt(butter(order, cutoff, fs=fs, output="sos"), y, axis=0)


def lowpass(rec: Recording, cutoff: float = 2.0, order: int = 4, trim: int = 20) -> Recording:
    """Zero-phase Butterworth low-pass of ``Θ`` and ``d_w``, then ``trim`` samples cut per end.

    ``scipy.signal.butter`` (order ``order``, cut-off ``cutoff`` [Hz]) applied forwards and
    backwards (``sosfiltfilt``), so the magnitude response is squared and there is no phase lag.
    The metadata records the filter (``lowpass_hz``, ``lowpass_order``, ``trimmed_samples``,
    ``lowpass_rate_hz``) and the number of samples it left (``lowpass_n_samples``), which the
    physical fit needs to model the filter (:class:`~.physical.PhysicalFitSettings`).

    Raises:
        DataError: for non-uniform sampling, a cut-off at or above Nyquist, or too short data.
    """
    dt = np.diff(rec.t)
    if np.max(np.abs(dt - dt.mean())) > 1e-6 * dt.mean():
        raise DataError(f"{rec.source}: low-pass filtering needs uniformly sampled data")
    fs = 1.0 / float(dt.mean())
    if not 0 < cutoff < fs / 2:
        raise DataError(f"{rec.source}: cut-off {cutoff} Hz must lie in (0, {fs / 2:g}) Hz")
    if rec.n_samples <= 2 * trim + 3 * (2 * order + 1):
        raise DataError(f"{rec.source}: too few samples ({rec.n_samples}) to filter and trim")
    theta = lowpass_samples(rec.theta, fs, cutoff, order)
    d = lowpass_samples(rec.d_w, fs, cutoff, order)
    meta = {**rec.meta, "variant": "filtered", "lowpass_hz": cutoff, "lowpass_order": order,
            "trimmed_samples": trim, "lowpass_rate_hz": fs,
            "lowpass_n_samples": rec.n_samples - 2 * trim}
    out = dataclasses.replace(rec, theta=theta, d_w=d, meta=meta)
    return out.slice(trim, rec.n_samples - trim)


def training_variants(rng: np.random.Generator, wrist: WristParams,
                      traj: Trajectory | None = None, **traj_kwargs: Any
                      ) -> dict[str, Recording]:
    """The three Sec. 6.1 training variants of one trajectory on ``wrist``.

    The noisy and filtered variants share one noise realisation (the filtered data is the noisy
    data low-passed), as in the paper.

    Returns:
        ``{"noise_free": ..., "noisy": ..., "filtered": ...}``.
    """
    traj = traj or random_trajectory(rng, **traj_kwargs)
    clean = render_recording(wrist, traj)
    noisy = add_noise(clean, rng)
    return {"noise_free": clean, "noisy": noisy, "filtered": lowpass(noisy)}


def synth_recording(seed: int | np.random.Generator = 0, wrist: WristParams | None = None,
                    noise: str = "none", c_a: float | None = None, duration: float = 10.0,
                    rate: float = 200.0, base: WristParams | None = None,
                    held: Sequence[str] = ()) -> Recording:
    """One synthetic recording (random wrist unless given, random trajectory, one variant).

    Args:
        seed: Seed (an integer >= 0) or generator; the same seed gives the same recording.
        wrist: Wrist to render; ``None`` draws :func:`random_wrist`.
        noise: ``none`` (noise-free), ``noisy`` or ``filtered``.
        c_a: With ``wrist=None``, fix the random wrist's ``c_a``.
        duration: Length [s].
        rate: Sampling rate [Hz].
        base: With ``wrist=None``, the nominal wrist the random one is drawn around (default
            the Eq. 32 wrist).
        held: With ``wrist=None``, fields of ``base`` kept instead of drawn
            (:func:`random_wrist`).

    Raises:
        ParameterError: a negative or non-integer seed, an unknown variant, or a trajectory
            :func:`random_trajectory` refuses.
    """
    variant = normalise_variant(noise)
    if not isinstance(seed, np.random.Generator) and (
            isinstance(seed, bool) or int(seed) != seed or seed < 0):
        raise ParameterError("seed", f"must be an integer >= 0 or a numpy Generator, got "
                                     f"{seed!r}")
    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
    w = wrist if wrist is not None else random_wrist(rng, base=base, c_a=c_a, held=held)
    traj = random_trajectory(rng, duration=duration, rate=rate)
    rec = render_recording(w, traj, meta={"seed": None if isinstance(seed, np.random.Generator)
                                          else int(seed)})
    if variant == "noise_free":
        return rec
    rec = add_noise(rec, rng)
    return rec if variant == "noisy" else lowpass(rec)
