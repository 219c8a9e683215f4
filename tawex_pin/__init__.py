"""tawex_pin: multibody analysis, identification and control of the TAWEx wrist exoskeleton.

Wang & Barry, "Multibody Analysis and Control of a Full-Wrist Exoskeleton for Tremor
Alleviation", J. Biomech. Eng. (2020), on Pinocchio.
"""

from __future__ import annotations

from ._version import __version__
from .description.params import Params, load_preset
from .exceptions import (
    ClosureError,
    ControlError,
    DataError,
    DependencyError,
    DynamicsError,
    EstimationError,
    IdentificationError,
    ModelError,
    OutputError,
    ParameterError,
    PresetError,
    SimulationError,
    TawexError,
    UrdfError,
)

__all__ = [
    "ClosureError",
    "ControlError",
    "DataError",
    "DependencyError",
    "DynamicsError",
    "EstimationError",
    "IdentificationError",
    "ModelError",
    "OutputError",
    "ParameterError",
    "Params",
    "PresetError",
    "SimulationError",
    "TawexError",
    "UrdfError",
    "__version__",
    "load_preset",
]
