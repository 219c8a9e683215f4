"""Pieces shared by every ``tawex`` sub-command: the parameter options, bounded number types,
one-line usage errors, warnings as one line, and JSON output."""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys
from collections.abc import Mapping
from pathlib import Path
from typing import Any, NoReturn

from ..checks import MAX_ANGLE_DEG, MAX_DURATION_S, MAX_RATE_HZ
from ..description.params import Params, WristParams, available_presets, load_preset
from ..exceptions import ParameterError, TawexError, TawexNote
from ..fileio import jsonable, write_json

__all__ = [
    "DEFAULT_PRESET",
    "OneLineParser",
    "angle_deg",
    "bounded_type",
    "common_parser",
    "dump_json",
    "duration_s",
    "finite_float",
    "grid_step_deg",
    "jsonable",
    "one_line",
    "params_from_args",
    "positive_float",
    "positive_int",
    "preset_given",
    "rate_hz",
    "refuse_params",
    "reset_warnings",
    "seed_int",
    "set_keys",
    "show_warning",
    "unit_interval",
    "wrist_from_file",
    "write_json",
]

DEFAULT_PRESET = "paper"
"""The preset used when ``--preset`` is not given."""


def one_line(exc: object) -> str:
    """The text of ``exc`` on one line (YAML and xacro errors span several)."""
    return " ".join(str(exc).split())


class OneLineParser(argparse.ArgumentParser):
    """An ``ArgumentParser`` whose usage errors are one ``tawex: error:`` line (exit 2)."""

    def error(self, message: str) -> NoReturn:
        """Print ``tawex: error: <prog>: <message> (see <prog> --help)`` and exit 2."""
        cmd = self.prog.removeprefix("tawex").strip()
        sys.stderr.write(f"tawex: error: {cmd + ': ' if cmd else ''}{one_line(message)} "
                         f"(see {self.prog} --help)\n")
        sys.exit(2)


def show_warning(message: Warning | str, category: type[Warning], filename: str, lineno: int,
                 file: Any = None, line: str | None = None) -> None:
    """``warnings.showwarning`` of the CLI: one ``tawex: warning:`` (or ``note:``) line, each
    text once per command (the same pose solved twice warns once)."""
    kind = "note" if issubclass(category, TawexNote) else "warning"
    line = f"tawex: {kind}: {one_line(message)}"
    if line in _SHOWN:
        return
    _SHOWN.add(line)
    print(line, file=sys.stderr, flush=True)


_SHOWN: set[str] = set()
"""Warning lines printed by the current command (cleared by :func:`reset_warnings`)."""


def reset_warnings() -> None:
    """Forget the warnings printed (called at the start of each command)."""
    _SHOWN.clear()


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


def bounded_type(lo: float, hi: float, unit: str = "", open_lo: bool = False,
                 kind: type = float) -> Any:
    """argparse type: a finite number in ``[lo, hi]`` (``(lo, hi]`` with ``open_lo``)."""
    u = f" {unit}" if unit else ""

    def parse(s: str) -> float:
        x = _number(s, kind)
        if (x <= lo if open_lo else x < lo) or x > hi:
            lb = "(" if open_lo else "["
            raise argparse.ArgumentTypeError(f"{s}{u} outside {lb}{lo:g}, {hi:g}]{u}")
        return x

    parse.__name__ = f"number in [{lo:g}, {hi:g}]{u}"
    return parse


angle_deg = bounded_type(-MAX_ANGLE_DEG, MAX_ANGLE_DEG, "deg")
"""argparse type: a wrist angle in degrees, ``|x| <= 180``."""
duration_s = bounded_type(0.0, MAX_DURATION_S, "s", open_lo=True)
"""argparse type: a duration in (0, 3600] s."""
rate_hz = bounded_type(0.0, MAX_RATE_HZ, "Hz", open_lo=True)
"""argparse type: a rate in (0, 1e5] Hz."""
grid_step_deg = bounded_type(0.1, 90.0, "deg")
"""argparse type: a workspace grid step in [0.1, 90] deg."""
seed_int = bounded_type(0, 2**63 - 1, kind=int)
"""argparse type: a random seed, an integer >= 0."""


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
    g.add_argument("--preset", default=None,
                   help=f"parameter preset name or YAML path, e.g. one written by 'tawex params "
                        f"--save' (available: {', '.join(available_presets())}; default: "
                        f"{DEFAULT_PRESET})")
    g.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="override one parameter, SI units (lengths m, angles rad), e.g. "
                        "--set wrist.c_a=0.5 --set exo.d_y5=0.03 --set exo.d_6[2]=-0.025")
    g.add_argument("--wrist", default=None, metavar="FILE",
                   help="a fitted wrist (JSON of `tawex identify fit`, physical model): replaces "
                        "the preset's wrist; --set wrist.* then applies to it")
    return p


#: ``format`` of the fitted-wrist JSON files (:data:`tawex_pin.identification.fit.MODEL_FORMAT`,
#: repeated here so that reading a file does not import the identification package).
WRIST_MODEL_FORMAT = "tawex_pin wrist model"


def wrist_from_file(path: str | Path, command: str | None = None) -> WristParams:
    """The :class:`WristParams` of a fitted wrist file (``identify fit`` output).

    A *physical* model (``"model": "physical"``) holds wrist parameters; a *regression* model
    (``F_d``/``F_Θ`` of Sec. 4.2, no ``"model"`` key) does not, and is refused with a message
    saying so.

    Args:
        path: The JSON file.
        command: The command that needs the wrist (for the message).

    Raises:
        DataError: a missing or unreadable file, another format, a regression model, or
            invalid wrist parameters (the message names the field).
    """
    from ..exceptions import DataError
    from ..identification.data import wrist_from_dict

    p = Path(path)
    who = f"tawex {command}" if command else "this command"
    if not p.is_file():
        raise DataError(f"--wrist {p}: no such file")
    try:
        d = json.loads(p.read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise DataError(f"--wrist {p}: not a JSON wrist model: {exc}") from exc
    if not isinstance(d, Mapping) or d.get("format") != WRIST_MODEL_FORMAT:
        raise DataError(f"--wrist {p}: not a fitted wrist file (format must be "
                        f"{WRIST_MODEL_FORMAT!r})")
    kind = d.get("model", "regression")
    if kind == "regression" or ("translation" in d and "constraint" in d and "wrist" not in d):
        raise DataError(f"--wrist {p}: a regression wrist model (F_d, F_Theta of Sec. 4.2) has "
                        f"no wrist parameters, and {who} needs a WristParams: fit the physical "
                        "wrist model instead")
    if kind != "physical" or "wrist" not in d:
        raise DataError(f"--wrist {p}: unknown wrist model kind {kind!r} (expected 'physical' "
                        "with a 'wrist' entry)")
    return wrist_from_dict(d["wrist"], where=f"--wrist {p}: wrist")


def params_from_args(args: argparse.Namespace) -> Params:
    """Load the preset named by ``args.preset``, replace its wrist by the fitted wrist of
    ``--wrist FILE`` (:func:`wrist_from_file`), then apply the ``--set`` overrides.

    Raises:
        ParameterError: a malformed ``--set`` item or an invalid value.
        DataError: a ``--wrist`` file that gives no wrist parameters.
    """
    overrides: dict[str, str] = {}
    for item in getattr(args, "overrides", []) or []:
        key, sep, value = item.partition("=")
        if not sep or not key.strip():
            raise ParameterError(item, "--set expects KEY=VALUE")
        overrides[key.strip()] = value.strip()
    params = load_preset(getattr(args, "preset", None) or DEFAULT_PRESET)
    wrist_file = getattr(args, "wrist", None)
    if wrist_file:
        wrist = wrist_from_file(wrist_file, getattr(args, "command", None))
        params = dataclasses.replace(params, wrist=wrist,
                                     name=f"{params.name}+wrist={Path(wrist_file).name}")
    # --set last: a `--set wrist.*` changes the fitted wrist, it is never overwritten by it
    return params.with_overrides(overrides)


def preset_given(args: argparse.Namespace) -> bool:
    """Whether the user gave ``--preset``, ``--set`` or ``--wrist``."""
    return bool(getattr(args, "preset", None) or getattr(args, "overrides", None)
                or getattr(args, "wrist", None))


def refuse_params(args: argparse.Namespace, command: str, why: str) -> None:
    """Refuse ``--preset``/``--set`` on a command that does not use them (one-line error).

    Raises:
        TawexError: when either was given.
    """
    if preset_given(args):
        raise TawexError(f"{command} takes no --preset/--set/--wrist: {why}")


def set_keys(args: argparse.Namespace) -> list[str]:
    """The keys given with ``--set`` (``wrist.c_a``, ``exo.d_6[2]``...), in order."""
    return [item.partition("=")[0].strip() for item in getattr(args, "overrides", []) or []]


def dump_json(obj: Any) -> None:
    """Print ``obj`` as indented JSON on stdout."""
    json.dump(jsonable(obj), sys.stdout, indent=2)
    sys.stdout.write("\n")


