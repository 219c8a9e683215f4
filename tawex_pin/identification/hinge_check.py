"""Cross-check with an established library: the FE hinge axis against ``qmt`` (Olsson's method).

``qmt.jointAxisEstHingeOlsson`` (Olsson et al., Sensors 2020) estimates the axis of a 1-DOF
joint in the frames of two IMUs from their gyroscope and accelerometer signals. The wrist of
Eq. 31-33 with ``c_a = 0`` moving in FE only (RUD held) is such a hinge: it turns about the
``x`` axis of the last wrist frame, which in the hand-IMU frame A2 is ``R_S3ᵀ e_x``.

:func:`compare_hinge_axis_with_qmt` builds one random Sec. 6.1 wrist with ``c_a = 0``,

* simulates an FE-only movement while the forearm itself turns in space (both IMUs must rotate
  for Olsson's gyroscope constraint), derives the two IMUs' gyroscope (body angular velocity)
  and accelerometer (specific force, gravity 9.81 m/s²) signals by central differences, and
  runs ``qmt``;
* fits the physical model (:func:`~.physical.fit_physical`) to a Sec. 6.1 recording of the same
  wrist (both axes moving, noise as in Sec. 6.1, default prior) and to a noise-free one
  (prior off) and reads ``R_S3ᵀ e_x`` from them (invariant under the gauge of
  :mod:`.physical`);
* reports the angles between the two estimates and the truth [deg].

``qmt`` is optional (``pip install qmt``); without it a :class:`DependencyError` says so.
"""

from __future__ import annotations

import contextlib
import io
import math
from typing import Any

import numpy as np

from ..exceptions import DependencyError
from ..kinematics.wrist import wrist_transform
from ..rotations import exp3, log3
from .physical import PhysicalFitSettings, fit_physical
from .synth import random_trajectory, random_wrist, render_recording, training_variants

__all__ = ["compare_hinge_axis_with_qmt"]

GRAVITY = np.array([0.0, 0.0, -9.81])


def _angle_deg(a: np.ndarray, b: np.ndarray) -> float:
    """Angle between two axes, sign-free [deg]."""
    c = abs(float(a @ b)) / float(np.linalg.norm(a) * np.linalg.norm(b))
    return math.degrees(math.acos(min(1.0, c)))


def _imu_signals(R: np.ndarray, p: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Gyroscope [rad/s] and accelerometer [m/s²] of an IMU with world pose ``(R, p)``."""
    gyr = np.zeros((R.shape[0], 3))
    gyr[1:-1] = log3(np.swapaxes(R[:-2], -1, -2) @ R[2:]) / (2.0 * dt)
    gyr[0], gyr[-1] = gyr[1], gyr[-2]
    a = np.gradient(np.gradient(p, dt, axis=0), dt, axis=0)
    acc = np.einsum("nji,nj->ni", R, a - GRAVITY)
    return gyr, acc


def compare_hinge_axis_with_qmt(seed: int = 0, duration: float = 20.0, rate: float = 200.0,
                                rud_hold: float = 0.1, train_duration: float = 10.0
                                ) -> dict[str, Any]:
    """Hinge axis in the hand-IMU frame: ``qmt`` against the physical fit and the truth.

    Raises:
        DependencyError: ``qmt`` is not installed.
    """
    try:
        import qmt
    except ImportError as exc:
        raise DependencyError("the qmt comparison needs qmt: pip install qmt") from exc
    rng = np.random.default_rng(seed)
    wrist = random_wrist(rng, c_a=0.0)
    j2_true = np.asarray(wrist.R_S3).T @ np.array([1.0, 0.0, 0.0])
    # FE-only motion, forearm turning in space
    fe = random_trajectory(rng, duration=duration, rate=rate)
    t = fe.t
    ta = np.stack([np.full(t.size, rud_hold), fe.theta_a[:, 1]], axis=-1)
    freqs = rng.uniform(0.1, 0.5, 3)
    phases = rng.uniform(0, 2 * np.pi, 3)
    phi = 0.6 * np.sin(2 * np.pi * np.outer(t, freqs) + phases)  # forearm rotation vector
    R1 = exp3(phi)
    p1 = np.zeros((t.size, 3))
    R_w, d_w = wrist_transform(wrist, ta)
    R2 = R1 @ R_w
    p2 = p1 + np.einsum("nij,nj->ni", R1, d_w)
    dt = 1.0 / rate
    gyr1, acc1 = _imu_signals(R1, p1, dt)
    gyr2, acc2 = _imu_signals(R2, p2, dt)
    sl = slice(2, -2)
    with contextlib.redirect_stdout(io.StringIO()):  # qmt prints its Gauss-Newton steps
        j1_q, j2_q = qmt.jointAxisEstHingeOlsson(acc1[sl], acc2[sl], gyr1[sl], gyr2[sl])
    j2_q = np.asarray(j2_q, dtype=float).reshape(3)
    # the physical fit on a Sec. 6.1 recording of the same wrist (both axes moving)
    train = training_variants(rng, wrist, duration=train_duration)["filtered"]
    fitted, rep = fit_physical(train.theta, train.d_w)
    j2_fit = np.asarray(fitted.R_S3).T @ np.array([1.0, 0.0, 0.0])
    fit_clean, _ = fit_physical(*_two_axis(rng, wrist), PhysicalFitSettings(prior=False))
    j2_fit_clean = np.asarray(fit_clean.R_S3).T @ np.array([1.0, 0.0, 0.0])
    return {"seed": seed, "duration_s": duration, "rate_hz": rate,
            "true_axis_A2": j2_true.tolist(), "qmt_axis_A2": j2_q.tolist(),
            "physical_axis_A2_filtered": j2_fit.tolist(),
            "angle_qmt_vs_true_deg": _angle_deg(j2_q, j2_true),
            "angle_physical_filtered_vs_true_deg": _angle_deg(j2_fit, j2_true),
            "angle_physical_noise_free_vs_true_deg": _angle_deg(j2_fit_clean, j2_true),
            "angle_physical_vs_qmt_deg": _angle_deg(j2_fit, j2_q),
            "physical_verdict": rep.verdict,
            "qmt_axis_A1": np.asarray(j1_q, dtype=float).reshape(3).tolist()}


def _two_axis(rng: np.random.Generator, wrist: Any) -> tuple[np.ndarray, np.ndarray]:
    rec = render_recording(wrist, random_trajectory(rng, duration=5.0))
    return rec.theta[::2], rec.d_w[::2]
