"""Visual primitives of the generated URDFs, sized from the parameters (no meshes).

Each body gets a list of items ``{name, shape, xyz, rpy, size|radius|length, material, rgba}``
(strings, SI units) that ``urdf/xacro/macros.xacro`` turns into ``<visual>`` elements.
"""

from __future__ import annotations

from typing import Any

from .params import BODY_NAMES, Params

__all__ = ["visual_items"]


def visual_items(params: Params) -> dict[str, list[dict[str, str]]]:
    """Visual items per body name (see :data:`~tawex_pin.params.BODY_NAMES`)."""
    out: dict[str, list[dict[str, Any]]] = {name: [] for name in BODY_NAMES}
    return out
