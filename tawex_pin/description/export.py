"""Interchange files of the description: the patient-specific URDFs and the preset YAML.

* :func:`export_urdf`: the three URDFs, the closure side file ``tawex-closures/1`` and the
  template parameters (:func:`tawex_pin.description.urdf.write`); they reload with
  :func:`tawex_pin.model.build_model_from_urdf`, and MuJoCo's own URDF importer loads them
  (``docs/urdf.md``, "Loading in MuJoCo").
* :func:`export_preset`: the parameters as a preset YAML that
  :func:`tawex_pin.description.load_preset` reads back to the same values.

The MJCF of the closed chain is :func:`tawex_pin.simulation.mjcf.export_mjcf` (it needs the
model and MuJoCo, higher stages). Every file is written atomically.
"""

from __future__ import annotations

from pathlib import Path

import yaml

from .._version import __version__
from ..exceptions import OutputError
from ..fileio import atomic_path
from .params import Params

__all__ = ["export_preset", "export_urdf", "preset_text"]


def _check_target(path: Path, what: str) -> None:
    """A target file path: not a directory (checked before any work is done)."""
    if path.is_dir():
        raise OutputError(f"cannot write the {what} to {path}: it is a directory")


def export_urdf(params: Params, out_dir: str | Path) -> list[Path]:
    """Write the assembly (and subsystem) URDFs with the closure side file into ``out_dir``.

    Args:
        params: The patient-specific parameters.
        out_dir: Output directory (created if needed); all files appear or none.

    Returns:
        The paths written (``tawex_assembly.urdf``, ``tawex_assembly.closures.yaml``, ...).

    Raises:
        UrdfError: the parameters give no valid URDF (nothing written).
        OutputError: ``out_dir`` cannot be written.
    """
    from . import urdf

    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise OutputError(f"cannot write the URDFs into {out}: it is a file")
    return urdf.write(params, out)


def preset_text(params: Params) -> str:
    """The parameters as preset YAML (the layout of ``urdf/presets/*.yaml``, SI units).

    Floats are written by ``repr`` (shortest round-trip form), so :func:`load_preset` reads
    back exactly the same numbers; rotations are written as matrices.
    """
    d = params.to_dict()
    d["name"] = params.name
    head = (f"# tawex_pin {__version__} preset exported from {params.name!r}. Units: lengths [m], "
            "angles [rad], mass [kg], inertia [kg m^2] about the COM in the body frame.\n"
            "# Load with: tawex ... --preset THIS_FILE.yaml (or tawex_pin.load_preset(path)).\n")
    return head + yaml.safe_dump(d, sort_keys=False, default_flow_style=None, width=100)


def export_preset(params: Params, path: str | Path) -> Path:
    """Write the parameters as a preset YAML that :func:`load_preset` reads back.

    Raises:
        OutputError: ``path`` is not a ``.yaml``/``.yml`` file or cannot be written.
    """
    p = Path(path)
    if p.suffix not in (".yaml", ".yml"):
        raise OutputError(f"preset file {p} must end in .yaml or .yml (load_preset reads "
                          "only those)")
    _check_target(p, "preset")
    text = preset_text(params)
    with atomic_path(p) as tmp:
        tmp.write_text(text)
    return p
