"""State estimation and voluntary-motion filtering (paper Sec. 5, Fig. 6).

* :mod:`.kalman` - linear Kalman fusion of the IMUs and the encoders, NEES/NIS consistency;
* :mod:`.bmflc` - band-limited multiple Fourier linear combiner splitting tremor from voluntary
  motion, and a reference provider built on it.
"""

from __future__ import annotations

from ..kinematics.exo import exo_ik
from ..signals import SensorReading
from .bmflc import BMFLC, BMFLCReference
from .kalman import (
    ConsistencyReport,
    PoseKalmanFilter,
    SensorNoise,
    consistency_check,
    encoder_pose,
    sensor_readings,
    simulate_readings,
)
from .sensors import ImuView, KalmanEstimator, SimulatedSensors

__all__ = [
    "BMFLC",
    "BMFLCReference",
    "ConsistencyReport",
    "ImuView",
    "KalmanEstimator",
    "PoseKalmanFilter",
    "SensorNoise",
    "SensorReading",
    "SimulatedSensors",
    "consistency_check",
    "encoder_pose",
    "exo_ik",
    "sensor_readings",
    "simulate_readings",
]
