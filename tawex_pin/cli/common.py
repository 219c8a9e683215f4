"""Pieces shared by every ``tawex`` sub-command: the parameter options and JSON output."""

from __future__ import annotations

import argparse
import json
import math
import sys
from typing import Any

from ..description.params import Params, available_presets, load_preset
from ..exceptions import ParameterError
from ..fileio import jsonable, write_json

__all__ = [
    "common_parser",
    "dump_json",
    "finite_float",
    "jsonable",
    "params_from_args",
    "positive_float",
    "positive_int",
    "unit_interval",
    "write_json",
]


def _number(s: str, kind: type = float) -> float:
    try:
        x = kind(s)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"not {'an integer' if kind is int else 'a number'}: {s!r}") from None
    if not math.isfinite(x):
        raise argparse.ArgumentTypeError(f"not a finite number: {s}")
    return x


def finite_float(s: str) -> float:
    """argparse type: a finite number."""
    return _number(s)


def positive_float(s: str) -> float:
    """argparse type: a finite number > 0."""
    x = _number(s)
    if x <= 0:
        raise argparse.ArgumentTypeError(f"must be positive, got {s}")
    return x


def positive_int(s: str) -> int:
    """argparse type: an integer >= 1."""
    x = int(_number(s, int))
    if x < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, got {s}")
    return x


def unit_interval(s: str) -> float:
    """argparse type: a number in [0, 1]."""
    x = _number(s)
    if not 0.0 <= x <= 1.0:
        raise argparse.ArgumentTypeError(f"must lie in [0, 1], got {s}")
    return x


def common_parser() -> argparse.ArgumentParser:
    """Parent parser with ``--preset`` and ``--set KEY=VALUE`` (SI values, YAML syntax)."""
    p = argparse.ArgumentParser(add_help=False)
    g = p.add_argument_group("parameters")
    g.add_argument("--preset", default="paper",
                   help=f"parameter preset name or YAML path (available: "
                        f"{', '.join(available_presets())}; default: paper)")
    g.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="override one parameter, SI units (lengths m, angles rad), e.g. "
                        "--set wrist.c_a=0.5 --set exo.d_y5=0.03 --set exo.d_6[2]=-0.025")
    return p


def params_from_args(args: argparse.Namespace) -> Params:
    """Load the preset named by ``args.preset`` with the ``--set`` overrides applied.

    Raises:
        ParameterError: a malformed ``--set`` item or an invalid value.
    """
    overrides: dict[str, str] = {}
    for item in getattr(args, "overrides", []) or []:
        key, sep, value = item.partition("=")
        if not sep or not key.strip():
            raise ParameterError(item, "--set expects KEY=VALUE")
        overrides[key.strip()] = value.strip()
    return load_preset(getattr(args, "preset", "paper"), overrides)


def dump_json(obj: Any) -> None:
    """Print ``obj`` as indented JSON on stdout."""
    json.dump(jsonable(obj), sys.stdout, indent=2)
    sys.stdout.write("\n")


