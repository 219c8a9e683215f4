"""Where the ``urdf/`` data (presets, xacro templates, generated URDFs) lives.

In a source checkout or an editable install it is ``urdf/`` beside the package; a wheel
installs the same tree under ``<prefix>/share/tawex_pin/urdf`` (``data-files`` in
``pyproject.toml``). ``TAWEX_URDF_DIR`` overrides both.
"""

from __future__ import annotations

import os
import sys
import sysconfig
from pathlib import Path

from ..exceptions import PresetError

__all__ = ["urdf_root"]


def _candidates() -> list[Path]:
    out = []
    env = os.environ.get("TAWEX_URDF_DIR")
    if env:
        out.append(Path(env))
    out.append(Path(__file__).resolve().parents[2] / "urdf")
    prefixes = {sysconfig.get_path("data"), sys.prefix}
    user = sysconfig.get_preferred_scheme("user")
    prefixes.add(sysconfig.get_path("data", scheme=user))
    out.extend(Path(p) / "share" / "tawex_pin" / "urdf" for p in prefixes if p)
    return out


def urdf_root() -> Path:
    """The ``urdf`` data directory (the first candidate holding ``presets/paper.yaml``).

    Raises:
        PresetError: when no candidate exists (set ``TAWEX_URDF_DIR``).
    """
    cands = _candidates()
    for c in cands:
        if (c / "presets" / "paper.yaml").is_file():
            return c
    raise PresetError(
        "tawex_pin's urdf/ data (presets, xacro templates) was not found; looked in "
        f"{', '.join(map(str, cands))}. Reinstall the package or set TAWEX_URDF_DIR.")
