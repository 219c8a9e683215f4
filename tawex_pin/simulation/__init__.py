"""Simulation of the closed assembly (paper Sec. 6.2): the fixed-step simulator and its log
(:mod:`.simulator`) and the MuJoCo twin that cross-checks it (:mod:`.mujoco_twin`, Fig. 11)."""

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
    "Measurement",
    "MuscleTracking",
    "SimulationConfig",
    "SimulationLog",
    "Simulator",
    "initial_state",
    "simulate",
]
