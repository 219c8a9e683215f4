"""The ``tawex`` command line: a thin layer over the Python API.

Angles on the command line are in degrees and lengths in metres; every value printed as JSON
is SI (radians, metres, N m) unless its key says otherwise (``_deg``). Errors print one line on
stderr and exit with status 2.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .._version import __version__
from ..exceptions import TawexError
from ..scenarios.fig5 import check_plottable, fig5_reproduce
from . import design, identify, simulate, view
from .common import (
    common_parser,
    dump_json,
    finite_float,
    params_from_args,
    positive_float,
)

__all__ = ["main"]

# --------------------------------------------------------------------------------------------
# urdf
# --------------------------------------------------------------------------------------------


def _cmd_urdf(args: argparse.Namespace) -> int:
    from ..description import urdf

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
    from ..kinematics.workspace import point_analysis

    params = params_from_args(args)
    theta_a = np.radians([args.rud, args.fe])
    res = point_analysis(params, theta_a).to_dict()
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


def _fmt(x: Any, spec: str = ".3f") -> str:
    return "n/a" if x is None else format(x, spec)


def _cmd_workspace(args: argparse.Namespace) -> int:
    from ..kinematics.workspace import workspace_map
    from ..kinematics.workspace_plots import plot_workspace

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
        check_plottable(m, args.step)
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


def _cmd_reproduce(args: argparse.Namespace) -> int:
    from ..scenarios.reproduce import STEPS, reproduce

    params = params_from_args(args)
    fixed = [s.name for s in STEPS if not s.uses_params]
    if fixed and params.name != "paper":
        print(f"tawex: note: {', '.join(fixed)} run on the paper preset, not "
              f"{params.name!r}", file=sys.stderr)
    report = reproduce(params, args.out, args.quick)
    print(f"wrote {Path(args.out) / 'summary.json'}")
    if report["failed"]:
        print(f"tawex: reproduce failed in: {', '.join(report['failed'])}", file=sys.stderr)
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

    for mod in (simulate, identify, view, design):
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
