"""Description of the hardware and the wrist (paper Sec. 2, Table 1, Eq. 31-33).

* :mod:`.params`: validated, frozen parameter dataclasses and the presets.
* :mod:`.urdf`: xacro rendering, validation and writing of the URDFs and the closure file.
* :mod:`.geometry`: visual primitives sized from the parameters.
* :mod:`.collision`: collision primitives (the visual skin, capsules around the links) written
  into the URDFs and checked with coal by :mod:`tawex_pin.design`.
* :mod:`.resources`: where the ``urdf/`` data tree is found.
* :mod:`.export`: the patient-specific URDFs and preset YAML for other tools.
"""

from .export import export_preset, export_urdf
from .params import (
    EXO_JOINT_AXES,
    WRIST_JOINT_AXES,
    DynamicsParams,
    ExoParams,
    InertiaParams,
    Params,
    WristParams,
    available_presets,
    load_preset,
)

__all__ = [
    "EXO_JOINT_AXES",
    "WRIST_JOINT_AXES",
    "DynamicsParams",
    "ExoParams",
    "InertiaParams",
    "Params",
    "WristParams",
    "available_presets",
    "export_preset",
    "export_urdf",
    "load_preset",
]
