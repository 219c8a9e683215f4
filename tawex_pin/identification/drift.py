"""Synthetic recordings of a wrist that changes during the recording (cuff slip, issue 13).

A :class:`DriftSpec` moves three parameters of the wrist of Eq. 31-33 along a smoothstep
``s(t) = 3τ² - 2τ³``, ``τ = (t - t_start)/(t_end - t_start)`` clipped to [0, 1]:

* ``d_S3(t) = d_S3 + s(t) Δd_S3`` (the hand IMU slides on the hand) [m],
* ``R_S3(t) = R_S3 Exp(s(t) Δφ_S3)`` (the hand IMU turns) [rad],
* ``c_a(t) = c_a + s(t) Δc_a`` (the coupling changes) [-].

The recording's metadata keeps the initial wrist (``meta["wrist"]``) and the drift
(``meta["drift"]``), so :func:`true_wrist_at` rebuilds the true wrist at any time. ``Θ`` and
``d_w`` are rendered exactly from the time-varying wrist; the velocity columns are central
differences of the noise-free poses (second order; the exact rates of :func:`render_recording`
would need the parameter rates too).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..description.params import WristParams
from ..exceptions import DataError, ParameterError
from ..rotations import euler_zyx_from_matrix, exp3, rot_x, rot_z
from .data import Recording, wrist_to_dict
from .synth import (
    Trajectory,
    add_noise,
    lowpass,
    normalise_variant,
    random_trajectory,
    random_wrist,
)

__all__ = ["DriftSpec", "drift_recording", "render_drift", "true_wrist_at"]


@dataclass(frozen=True)
class DriftSpec:
    """A smooth drift of ``d_S3``, ``R_S3`` and ``c_a`` between two times.

    Attributes:
        t_start: Start of the drift [s].
        t_end: End of the drift [s] (> ``t_start``).
        delta_d_S3: Total displacement of the hand IMU in the last wrist frame [m].
        delta_phi_S3: Total rotation of the hand IMU, a rotation vector in its frame [rad].
        delta_c_a: Total change of ``c_a`` [-].
    """

    t_start: float = 10.0
    t_end: float = 40.0
    delta_d_S3: tuple[float, float, float] = (0.0, 0.003, -0.002)
    delta_phi_S3: tuple[float, float, float] = (0.0, 0.0, math.radians(4.0))
    delta_c_a: float = 0.1

    def __post_init__(self) -> None:
        for nm in ("t_start", "t_end", "delta_c_a"):
            if not math.isfinite(float(getattr(self, nm))):
                raise ParameterError(f"drift.{nm}", f"must be finite, got {getattr(self, nm)}")
        if not self.t_end > self.t_start:
            raise ParameterError("drift.t_end", f"must be after t_start = {self.t_start} s, "
                                 f"got {self.t_end} s")
        for nm in ("delta_d_S3", "delta_phi_S3"):
            v = np.asarray(getattr(self, nm), dtype=float)
            if v.shape != (3,) or not np.all(np.isfinite(v)):
                raise ParameterError(f"drift.{nm}", f"expected 3 finite numbers, got "
                                     f"{getattr(self, nm)!r}")
            object.__setattr__(self, nm, tuple(float(x) for x in v))
        if abs(self.delta_c_a) > 1:
            raise ParameterError("drift.delta_c_a", f"must lie in [-1, 1], got {self.delta_c_a}")

    def progress(self, t: np.ndarray | float) -> np.ndarray:
        """``s(t)`` in [0, 1] [-]."""
        tau = np.clip((np.asarray(t, float) - self.t_start) / (self.t_end - self.t_start), 0, 1)
        return tau * tau * (3.0 - 2.0 * tau)

    def check(self, wrist: WristParams) -> None:
        """Raise :class:`ParameterError` if ``c_a`` would leave [0, 1]."""
        end = wrist.c_a + self.delta_c_a
        if not 0.0 <= end <= 1.0:
            raise ParameterError("drift.delta_c_a", f"c_a = {wrist.c_a:.4g} + {self.delta_c_a:g}"
                                 f" = {end:.4g} leaves [0, 1]")

    def wrist_at(self, wrist: WristParams, t: float) -> WristParams:
        """The wrist at time ``t`` [s]."""
        s = float(self.progress(t))
        return dataclasses.replace(
            wrist, c_a=min(max(wrist.c_a + s * self.delta_c_a, 0.0), 1.0),
            d_S3=np.asarray(wrist.d_S3) + s * np.asarray(self.delta_d_S3),
            R_S3=np.asarray(wrist.R_S3) @ exp3(s * np.asarray(self.delta_phi_S3)))

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict."""
        return {"t_start": self.t_start, "t_end": self.t_end,
                "delta_d_S3": list(self.delta_d_S3), "delta_phi_S3": list(self.delta_phi_S3),
                "delta_c_a": self.delta_c_a, "profile": "smoothstep"}

    @classmethod
    def from_dict(cls, d: Mapping[str, Any], where: str = "meta.drift") -> DriftSpec:
        """Inverse of :meth:`to_dict`.

        Raises:
            DataError: malformed entries.
        """
        try:
            return cls(t_start=float(d["t_start"]), t_end=float(d["t_end"]),
                       delta_d_S3=tuple(d["delta_d_S3"]), delta_phi_S3=tuple(d["delta_phi_S3"]),
                       delta_c_a=float(d["delta_c_a"]))
        except (KeyError, TypeError, ValueError, ParameterError) as exc:
            raise DataError(f"{where}: malformed drift: {exc}") from exc


def _poses(wrist: WristParams, spec: DriftSpec, t: np.ndarray, ta: np.ndarray
           ) -> tuple[np.ndarray, np.ndarray]:
    """``(R_w, d_w)`` of the drifting wrist at times ``t`` and poses ``ta`` (Eq. 31-33)."""
    s = spec.progress(t)
    c = np.clip(wrist.c_a + s * spec.delta_c_a, 0.0, 1.0)
    d3 = np.asarray(wrist.d_S3) + s[:, None] * np.asarray(spec.delta_d_S3)
    R3 = np.asarray(wrist.R_S3) @ exp3(s[:, None] * np.asarray(spec.delta_phi_S3))
    P3 = wrist.R_S1 @ rot_z((1 - c) * ta[:, 0]) @ rot_x(c * ta[:, 1])
    P6 = P3 @ wrist.R_S2 @ rot_z(c * ta[:, 0]) @ rot_x((1 - c) * ta[:, 1])
    d = wrist.d_S1 + P3 @ wrist.d_S2 + np.einsum("nij,nj->ni", P6, d3)
    return P6 @ R3, d


def render_drift(wrist: WristParams, traj: Trajectory, spec: DriftSpec,
                 meta: Mapping[str, Any] | None = None) -> Recording:
    """The noise-free recording of ``traj`` on the drifting wrist.

    Raises:
        ParameterError: a drift that takes ``c_a`` out of [0, 1].
    """
    spec.check(wrist)
    R, d = _poses(wrist, spec, traj.t, traj.theta_a)
    theta = euler_zyx_from_matrix(R)
    theta_dot = np.gradient(np.unwrap(theta, axis=0), traj.t, axis=0)
    d_dot = np.gradient(d, traj.t, axis=0)
    m = {"source": "synthetic", "variant": "noise_free", **dict(meta or {}),
         "wrist": wrist_to_dict(wrist), "drift": spec.to_dict()}
    return Recording(t=traj.t, theta=theta, d_w=d, theta_dot=theta_dot, d_w_dot=d_dot,
                     theta_a_true=traj.theta_a, meta=m, source="<synthetic drift>")


def drift_recording(seed: int = 0, spec: DriftSpec | None = None,
                    wrist: WristParams | None = None, noise: str = "none",
                    duration: float = 60.0, rate: float = 200.0) -> Recording:
    """A random Sec. 6.1 wrist (unless given) drifting along ``spec`` during a random trajectory.

    ``c_a`` of a random wrist is drawn so that the drift keeps it in [0, 1].

    Raises:
        ParameterError: bad seed, variant or drift.
    """
    variant = normalise_variant(noise)
    if isinstance(seed, bool) or int(seed) != seed or seed < 0:
        raise ParameterError("seed", f"must be an integer >= 0, got {seed!r}")
    spec = spec or DriftSpec()
    rng = np.random.default_rng(seed)
    if wrist is None:
        lo, hi = max(0.0, -spec.delta_c_a), min(1.0, 1.0 - spec.delta_c_a)
        wrist = random_wrist(rng, c_a=float(rng.uniform(lo, hi)))
    traj = random_trajectory(rng, duration=duration, rate=rate)
    rec = render_drift(wrist, traj, spec, meta={"seed": int(seed)})
    if variant == "noise_free":
        return rec
    rec = add_noise(rec, rng)
    return rec if variant == "noisy" else lowpass(rec)


def true_wrist_at(rec: Recording, t: float) -> WristParams:
    """The true wrist of a synthetic recording at time ``t`` (drifting or not).

    Raises:
        DataError: the recording names no wrist.
    """
    w = rec.wrist()
    if w is None:
        raise DataError(f"{rec.source}: names no wrist parameters (meta.wrist)")
    if "drift" not in rec.meta:
        return w
    return DriftSpec.from_dict(rec.meta["drift"], where=f"{rec.source}: meta.drift").wrist_at(w, t)
