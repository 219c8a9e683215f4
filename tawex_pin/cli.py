"""The ``tawex`` command line: a thin layer over the Python API.

Angles on the command line are in degrees and lengths in metres; every value printed as JSON
is SI (radians, metres, N m) unless its key says otherwise (``_deg``). Errors print one line on
stderr and exit with status 2.
"""

from __future__ import annotations

import argparse
import importlib
import inspect
import math
import sys
import time
import traceback
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from . import __version__
from .cli_common import (
    common_parser,
    dump_json,
    finite_float,
    params_from_args,
    positive_float,
    write_json,
)
from .exceptions import TawexError
from .fileio import ensure_dir

__all__ = ["main"]

#: Modules that add sub-commands (``add_parsers(subparsers, common)``) and/or a
#: ``reproduce(out_dir, quick) -> dict`` step, in the order ``tawex reproduce`` runs them.
EXTENSIONS = (
    "tawex_pin.cli_dynamics",
    "tawex_pin.identification.cli",
    "tawex_pin.cli_control",
    "tawex_pin.cli_viz",
)


def _extensions() -> list[Any]:
    mods = []
    for name in EXTENSIONS:
        try:
            mods.append(importlib.import_module(name))
        except ModuleNotFoundError as exc:
            # only tolerate the extension module itself being absent (partial installs)
            if exc.name != name:
                raise
    return mods


# --------------------------------------------------------------------------------------------
# urdf
# --------------------------------------------------------------------------------------------


def _cmd_urdf(args: argparse.Namespace) -> int:
    from . import urdf

    params = params_from_args(args)
    out = Path(args.out) if args.out else urdf.generated_dir()
    if args.check:
        drifted = urdf.check_drift(params, out)
        if drifted:
            print(f"tawex: URDFs in {out} drifted from the templates: {', '.join(drifted)} "
                  f"(regenerate with: tawex urdf -o {out})", file=sys.stderr)
            return 1
        print(f"{out}: up to date ({params.name})")
        return 0
    for p in urdf.write(params, out):
        print(p)
    return 0


# --------------------------------------------------------------------------------------------
# jacobian / workspace
# --------------------------------------------------------------------------------------------


def _cmd_jacobian(args: argparse.Namespace) -> int:
    from .workspace import point_analysis

    params = params_from_args(args)
    theta_a = np.radians([args.rud, args.fe])
    res = point_analysis(params, theta_a)
    res["theta_a_deg"] = [args.rud, args.fe]
    if args.json:
        dump_json(res)
    else:
        J = res["J_eps_u"]
        print(f"theta_a = [RUD {args.rud:g}, FE {args.fe:g}] deg   ({params.name})")
        print(f"theta_e = {np.round(res['theta_e'], 6).tolist()} rad")
        print(f"closure residual = {res['closure_residual']:.3g}")
        print(f"J_eps_u = [[{J[0, 0]: .6f} {J[0, 1]: .6f}]\n           [{J[1, 0]: .6f} "
              f"{J[1, 1]: .6f}]]  (rows joints 1, 2; columns RUD, FE)")
        print(f"|kappa| = {np.round(res['eigenvalues_abs'], 6).tolist()}  gamma = "
              f"{res['gamma']:.6f}  kappa1 = {res['kappa1']:.6f}")
        print(f"singular values = {np.round(res['singular_values'], 6).tolist()}  "
              f"sigma_min/sigma_max = {res['sigma_ratio']:.6f}")
    return 0


def fig5_reproduce(params: Any, out_dir: Path, step_deg: float = 1.0,
                   png: str | Path | None = None) -> dict[str, Any]:
    """Compute the four Fig. 5 maps; write ``fig5_[abcd].npz``, ``fig5.json`` and the PNG.

    Everything is computed before the first file is written, and each file is written
    atomically.

    Args:
        params: Base parameters (the cases override ``c_a``, ``d_y,5``, ``d_x,6``).
        out_dir: Directory of the NPZ and JSON files.
        step_deg: Grid step [deg].
        png: The figure (default ``out_dir/fig5.png``).
    """
    from .plots import plot_fig5
    from .workspace import FIG5_CASES, fig5_maps

    maps = fig5_maps(params, step_deg)
    _check_plottable(maps["a"], step_deg)
    summary = {k: {"overrides": FIG5_CASES[k], **m.summary()} for k, m in maps.items()}
    findings = fig5_findings(summary)
    png_path = plot_fig5(maps, Path(png) if png is not None else out_dir / "fig5.png")
    for k, m in maps.items():
        m.save_npz(out_dir / f"fig5_{k}.npz")
    doc = {"step_deg": step_deg, "cases": summary, "findings": findings, "png": str(png_path)}
    write_json(out_dir / "fig5.json", doc)
    return doc


def _check_plottable(m: Any, step_deg: float) -> None:
    """A contour map needs at least two grid points along each axis."""
    if min(m.rud.size, m.fe.size) < 2:
        raise TawexError(f"--step {step_deg:g} deg gives a {m.fe.size} x {m.rud.size} grid: "
                         "too coarse to plot (use a step of at most 75 deg)")


def fig5_findings(summary: dict[str, dict[str, Any]]) -> dict[str, bool | None]:
    """The paper's Fig. 5 conclusions (conventions) checked on the summaries.

    A finding whose numbers are missing (a grid too coarse to have points inside the
    envelope, or no poor region at all) is ``None``: neither confirmed nor refuted.
    """
    a, b, c, d = (summary[k] for k in "abcd")

    def known(*xs: Any) -> bool:
        return all(x is not None for x in xs)

    fa, ka = a["fraction_gamma_below_0.5_in_envelope"], a["min_kappa1_in_envelope"]
    rc, rd = c["poor_region_min_envelope_radius"], d["poor_region_min_envelope_radius"]

    def satisfying(s: dict[str, Any]) -> bool | None:
        f = s["fraction_poor_in_envelope"]
        return bool(f < 0.01) if f is not None else None

    return {
        "a_poor_region_reaches_into_envelope":
            bool(fa > 0.01 and ka < 0.25) if known(fa, ka) else None,
        "b_satisfying_in_envelope": satisfying(b),
        "c_satisfying_in_envelope": satisfying(c),
        "d_satisfying_in_envelope": satisfying(d),
        # no poor region at all counts as infinitely far from the envelope
        "d_poor_region_closer_to_envelope_than_c":
            None if rc is None and rd is None else
            bool((math.inf if rd is None else rd) < (math.inf if rc is None else rc)),
    }


def _fmt(x: Any, spec: str = ".3f") -> str:
    return "n/a" if x is None else format(x, spec)


def _cmd_workspace(args: argparse.Namespace) -> int:
    from .plots import plot_workspace
    from .workspace import workspace_map

    params = params_from_args(args)
    if args.fig5:
        if not args.png:
            raise TawexError("--fig5 needs --png FILE")
        doc = fig5_reproduce(params, Path(args.png).parent, args.step, png=args.png)
        if args.json:
            dump_json(doc)
        else:
            for k, s in doc["cases"].items():
                print(f"({k}) min gamma in envelope {_fmt(s['min_gamma_in_envelope'])}, "
                      "fraction gamma<0.5 "
                      f"{_fmt(s['fraction_gamma_below_0.5_in_envelope'])}, "
                      f"min |kappa1| {_fmt(s['min_kappa1_in_envelope'])}")
            print(f"wrote {doc['png']} (and fig5.json, fig5_[abcd].npz beside it)")
        return 0
    m = workspace_map(params, args.step)
    s = m.summary()
    if args.png:
        _check_plottable(m, args.step)
        plot_workspace(m, args.png)
        s["png"] = args.png
    if args.json:
        dump_json(s)
    else:
        for k, v in s.items():
            print(f"{k}: {v}")
    return 0


# --------------------------------------------------------------------------------------------
# reproduce
# --------------------------------------------------------------------------------------------


def _bind_reproduce(mod: Any, out: Path, quick: bool, params: Any | None
                    ) -> Callable[[], Any]:
    if params is None:
        return lambda: mod.reproduce(out, quick)
    return lambda: mod.reproduce(out, quick, params=params)


def _cmd_reproduce(args: argparse.Namespace) -> int:
    from . import urdf

    params = params_from_args(args)
    out = ensure_dir(args.out)
    steps: list[tuple[str, Callable[[], Any]]] = [
        ("urdf", lambda: {"files": [str(p) for p in urdf.write(params, out / "urdf")]}),
        ("fig5", lambda: fig5_reproduce(params, out, 2.0 if args.quick else 1.0)),
    ]
    presets = {"urdf": params.name, "fig5": params.name}
    for mod in _extensions():
        if hasattr(mod, "reproduce"):
            name = mod.__name__.rsplit(".", 1)[-1].replace("cli_", "")
            if name == "cli":
                name = mod.__name__.split(".")[-2]
            # steps whose reproduce() takes no parameters run on the paper preset
            takes = "params" in inspect.signature(mod.reproduce).parameters
            steps.append((name, _bind_reproduce(mod, out, args.quick,
                                                params if takes else None)))
            presets[name] = params.name if takes else "paper"
    fixed = [n for n, p in presets.items() if p != params.name]
    if fixed:
        print(f"tawex: note: {', '.join(fixed)} run on the paper preset, not "
              f"{params.name!r}", file=sys.stderr)
    report: dict[str, Any] = {"version": __version__, "preset": params.name,
                              "quick": args.quick, "steps": {}}
    failed = []
    for name, fn in steps:
        t0 = time.perf_counter()
        print(f"[reproduce] {name} ...", flush=True)
        try:
            result = fn()
            status = "ok"
        except TawexError as exc:
            result, status = {"error": str(exc)}, "failed"
            failed.append(name)
        except Exception as exc:  # a bug: report it, keep going, fail at the end
            result = {"error": f"{type(exc).__name__}: {exc}",
                      "traceback": traceback.format_exc()}
            status = "failed"
            failed.append(name)
        dt = time.perf_counter() - t0
        report["steps"][name] = {"status": status, "seconds": dt, "preset": presets[name],
                                 "result": result}
        print(f"[reproduce] {name}: {status} in {dt:.1f} s", flush=True)
    write_json(out / "summary.json", report)
    print(f"wrote {out / 'summary.json'}")
    if failed:
        print(f"tawex: reproduce failed in: {', '.join(failed)}", file=sys.stderr)
        return 1
    return 0


# --------------------------------------------------------------------------------------------
# main
# --------------------------------------------------------------------------------------------


def build_parser() -> argparse.ArgumentParser:
    """The ``tawex`` argument parser (sub-commands of the extensions included)."""
    common = common_parser()
    parser = argparse.ArgumentParser(
        prog="tawex",
        description="TAWEx wrist exoskeleton: URDFs, closure kinematics, workspace, dynamics, "
                    "identification, control. Angles on the command line in degrees, lengths "
                    "in metres; JSON output in SI units.")
    parser.add_argument("--version", action="version", version=f"tawex_pin {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = sub.add_parser("urdf", parents=[common], help="write the URDFs and the closure file",
                       description="Render the exoskeleton, forearm and assembly URDFs (xacro) "
                                   "and the closure side file; --check compares instead.")
    p.add_argument("-o", "--out", default=None,
                   help="output directory (default: urdf/generated of the source tree)")
    p.add_argument("--check", action="store_true",
                   help="exit 1 if the files in the directory differ from a fresh generation")
    p.set_defaults(func=_cmd_urdf)

    p = sub.add_parser("jacobian", parents=[common], help="input Jacobian at one wrist pose",
                       description="Closure and J_eps_u (Eq. 28, 34) at one wrist pose.")
    p.add_argument("--rud", type=finite_float, required=True, help="RUD angle [deg]")
    p.add_argument("--fe", type=finite_float, required=True, help="FE angle [deg]")
    p.add_argument("--json", action="store_true", help="print JSON (SI units)")
    p.set_defaults(func=_cmd_jacobian)

    p = sub.add_parser("workspace", parents=[common], help="workspace map (Fig. 5)",
                       description="Map of gamma, |kappa1| and singular values over FE -85..85 "
                                   "deg x RUD -45..30 deg.")
    p.add_argument("--step", type=positive_float, default=1.0, help="grid step [deg]")
    p.add_argument("--png", default=None,
                   help="write the map as PNG (with --fig5: the figure, plus fig5.json and "
                        "fig5_[abcd].npz in the same directory)")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.add_argument("--fig5", action="store_true", help="the four cases of Fig. 5")
    p.set_defaults(func=_cmd_workspace)

    p = sub.add_parser("reproduce", parents=[common],
                       help="regenerate URDFs and every analysis of the paper into results/")
    p.add_argument("--out", default="results", help="output directory (default: results)")
    p.add_argument("--quick", action="store_true", help="coarser grids and shorter runs")
    p.set_defaults(func=_cmd_reproduce)

    for mod in _extensions():
        if hasattr(mod, "add_parsers"):
            mod.add_parsers(sub, common)
    return parser


def _one_line(exc: BaseException) -> str:
    """The message of ``exc`` on one line (YAML and xacro errors span several)."""
    return " ".join(str(exc).split())


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``tawex`` console script."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except TawexError as exc:
        print(f"tawex: error: {_one_line(exc)}", file=sys.stderr)
        return 2
    except OSError as exc:  # e.g. an output path that is a file, a read-only directory
        print(f"tawex: error: {_one_line(exc)}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:  # pragma: no cover
        print("tawex: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
