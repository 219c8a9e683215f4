"""Where the ``urdf/`` data (presets, xacro templates, generated URDFs) lives.

In a source checkout or an editable install it is ``urdf/`` beside the package; a wheel
installs the same tree under ``<prefix>/share/tawex_pin/urdf`` (``data-files`` in
``pyproject.toml``). ``TAWEX_URDF_DIR`` overrides both.
"""

from __future__ import annotations

import os
import sys
import sysconfig
from collections.abc import Iterator
from pathlib import Path

from ..exceptions import PresetError

__all__ = ["urdf_root"]


def _candidates() -> Iterator[Path]:
    """The places to look, in order; the install prefixes only when asked for (sysconfig's
    look-ups were 0.4 ms of every :func:`urdf_root` call, i.e. of every render)."""
    env = os.environ.get("TAWEX_URDF_DIR")
    if env:
        yield Path(env)
    yield Path(__file__).resolve().parents[2] / "urdf"
    prefixes = {sysconfig.get_path("data"), sys.prefix}
    user = sysconfig.get_preferred_scheme("user")
    prefixes.add(sysconfig.get_path("data", scheme=user))
    yield from (Path(p) / "share" / "tawex_pin" / "urdf" for p in prefixes if p)


def urdf_root() -> Path:
    """The ``urdf`` data directory (the first candidate holding ``presets/paper.yaml``).

    Raises:
        PresetError: when no candidate exists (set ``TAWEX_URDF_DIR``).
    """
    for c in _candidates():
        if (c / "presets" / "paper.yaml").is_file():
            return c
    raise PresetError(
        "tawex_pin's urdf/ data (presets, xacro templates) was not found; looked in "
        f"{', '.join(map(str, _candidates()))}. Reinstall the package or set TAWEX_URDF_DIR.")
