"""Sensors seen from a simulated state: exact IMU view, noisy readings, Kalman estimator.

* :class:`ImuView` - what perfect IMUs and encoders report (the paper's simulations): the pose
  of A2 in A1 (``Θ``, ``d_w``), ``θ_a = [θ_z, θ_x]`` and its rate from the relative angular
  velocity (``Θ̇ = E(Θ)^{-1} ω``, ω of A2 relative to A1 in A2), the encoder angles.
* :class:`SimulatedSensors` - the same with the noise model of :class:`SensorNoise`
  (uniform IMU errors, quantised encoders), as :class:`SensorReading`.
* :class:`KalmanEstimator` - noisy sensors fused by :class:`PoseKalmanFilter`: a
  :class:`~tawex_pin.control.base.StateEstimator` for the controllers.

Measurements are :class:`tawex_pin.simulate.Measurement` objects (``q``, ``v``, ``theta_e``).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin

from ..signals import SensorReading, WristEstimate
from .kalman import PoseKalmanFilter, SensorNoise, euler_and_rate_matrix

if TYPE_CHECKING:
    from ..model import TawexModel

__all__ = ["ImuView", "KalmanEstimator", "SimulatedSensors"]


class ImuView:
    """Exact sensor view of a simulated state (perfect IMUs and encoders)."""

    def __init__(self, model: TawexModel) -> None:
        """Args: model: the model object of the simulation."""
        self.model = model
        self._data = model.model.createData()
        self._f1 = model.frame_ids["A1"]
        self._f2 = model.frame_ids["A2"]

    def reset(self) -> None:
        """Stateless."""

    def pose(self, q: np.ndarray, v: np.ndarray
             ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``(Θ, d_w, Θ̇, ω_rel)`` of A2 in A1 at ``(q, v)``."""
        m, data = self.model.model, self._data
        pin.forwardKinematics(m, data, q, v)
        M1 = pin.updateFramePlacement(m, data, self._f1)
        M2 = pin.updateFramePlacement(m, data, self._f2)
        R = M1.rotation.T @ M2.rotation
        d = M1.rotation.T @ (M2.translation - M1.translation)
        w1 = pin.getFrameVelocity(m, data, self._f1, pin.LOCAL).angular
        w2 = pin.getFrameVelocity(m, data, self._f2, pin.LOCAL).angular
        w_rel = w2 - R.T @ w1
        Th, E = euler_and_rate_matrix(R)
        return Th, d, np.linalg.solve(E, w_rel), w_rel

    def update(self, t: float, measurement: Any) -> WristEstimate:
        """The estimate (``θ_a = [θ_z, θ_x]``) of a :class:`~tawex_pin.simulate.Measurement`."""
        Th, d, dTh, _ = self.pose(measurement.q, measurement.v)
        return WristEstimate(t=float(getattr(measurement, "t", t)),
                             theta_a=np.array([Th[2], Th[0]]),
                             theta_a_dot=np.array([dTh[2], dTh[0]]), Theta=Th, d_w=d,
                             theta_e=np.asarray(measurement.theta_e, float))


class SimulatedSensors:
    """Noisy IMU and encoder readings of a simulated state (:class:`SensorNoise`)."""

    def __init__(self, model: TawexModel, noise: SensorNoise | None = None,
                 rng: np.random.Generator | None = None) -> None:
        """Args:
        model: Model object.
        noise: Noise model (default Sec. 6.1 IMU levels, 0.1° encoders).
        rng: Random generator (default seeded).
        """
        self.view = ImuView(model)
        self.noise = SensorNoise() if noise is None else noise
        self.rng = np.random.default_rng(0) if rng is None else rng

    def read(self, t: float, measurement: Any) -> SensorReading:
        """One :class:`SensorReading` at time ``t``."""
        Th, d, _, _ = self.view.pose(measurement.q, measurement.v)
        n = self.noise
        th_e = np.asarray(measurement.theta_e, float)
        res = n.encoder_resolution
        return SensorReading(
            t=t, Theta=Th + self.rng.uniform(-n.imu_angle, n.imu_angle, 3),
            d_w=d + self.rng.uniform(-n.imu_position, n.imu_position, 3),
            theta_e=res * np.round(th_e / res))


class KalmanEstimator:
    """``StateEstimator``: simulated noisy sensors fused by a :class:`PoseKalmanFilter`."""

    def __init__(self, sensors: SimulatedSensors, kf: PoseKalmanFilter) -> None:
        """Args: sensors: the reading model; kf: the filter."""
        self.sensors = sensors
        self.kf = kf

    def reset(self) -> None:
        """Reset the filter."""
        self.kf.reset()

    def update(self, t: float, measurement: Any) -> WristEstimate:
        """Read the sensors and fuse them."""
        return self.kf.update(t, self.sensors.read(t, measurement))
