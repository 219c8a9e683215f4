"""``tawex export --format urdf|mjcf|preset [--preset P] [--set K=V] [--wrist FILE] -o DIR``.

Writes the patient-specific assembly for other tools (:mod:`tawex_pin.description.export`,
:mod:`tawex_pin.simulation.mjcf`):

* ``urdf``: ``DIR/tawex_assembly.urdf`` with ``tawex_assembly.closures.yaml`` (and the two
  subsystem URDFs, the template parameters);
* ``mjcf``: ``DIR/tawex_assembly.xml``, the closed chain for plain MuJoCo;
* ``preset``: ``DIR/tawex_preset.yaml``, the parameters for ``--preset``.

Everything is computed before the first file is written; errors print one line, exit 2.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from ..exceptions import OutputError, ParameterError
from .common import params_from_args, positive_float

__all__ = ["FORMATS", "add_parsers"]

FORMATS = ("urdf", "mjcf", "preset")
MJCF_NAME = "tawex_assembly.xml"
PRESET_NAME = "tawex_preset.yaml"


def add_parsers(subparsers: Any, common: argparse.ArgumentParser) -> None:
    """Register ``export`` on the ``tawex`` sub-command parser."""
    p = subparsers.add_parser(
        "export", parents=[common], help="write the assembly as URDF, MJCF or preset",
        description="Export the (patient-specific) assembly: urdf (assembly URDF + closure side "
                    f"file), mjcf ({MJCF_NAME}: closed chain, weld equalities, keyframe "
                    f"closed_neutral; needs tawex-pin[validate]) or preset ({PRESET_NAME}).")
    p.add_argument("--format", required=True, choices=FORMATS, help="what to write")
    p.add_argument("-o", "--out", required=True, metavar="DIR", help="output directory")
    p.add_argument("--rate", type=positive_float, default=None,
                   help="mjcf only: integration rate [Hz] (timestep 1/rate, solref (2/rate, 1); "
                        "default 2000)")
    p.set_defaults(func=_cmd_export)


def _cmd_export(args: argparse.Namespace) -> int:
    from ..description.export import export_preset, export_urdf
    from ..fileio import atomic_path
    from ..simulation.mjcf import mjcf_text

    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise OutputError(f"-o {out}: exists and is not a directory")
    if args.format != "mjcf" and args.rate is not None:
        raise ParameterError("--rate", f"applies to --format mjcf only, not {args.format}")
    params = params_from_args(args)
    if args.format == "urdf":
        paths = export_urdf(params, out)
    elif args.format == "mjcf":
        # all the work before anything is written
        text = mjcf_text(params, 2000.0 if args.rate is None else args.rate)
        target = out / MJCF_NAME
        with atomic_path(target) as tmp:
            tmp.write_text(text)
        paths = [target]
    else:
        paths = [export_preset(params, out / PRESET_NAME)]
    for path in paths:
        print(path)
    return 0
