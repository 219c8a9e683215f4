"""Simulation of the closed assembly (paper Sec. 6.2): the fixed-step simulator and its log
(:mod:`.simulator`), the MuJoCo twin that cross-checks it (:mod:`.mujoco_twin`, Fig. 11) and the
MJCF export of the closed chain (:mod:`.mjcf`)."""

from .mjcf import KEYFRAME_NAME, export_mjcf
from .simulator import (
    Measurement,
    MuscleTracking,
    SimulationConfig,
    SimulationLog,
    Simulator,
    initial_state,
    simulate,
)

__all__ = [
    "KEYFRAME_NAME",
    "Measurement",
    "MuscleTracking",
    "SimulationConfig",
    "SimulationLog",
    "Simulator",
    "export_mjcf",
    "initial_state",
    "simulate",
]
