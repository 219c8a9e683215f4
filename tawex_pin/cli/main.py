"""The ``tawex`` command line: a thin layer over the Python API.

Angles on the command line are in degrees and lengths in metres; every value printed as JSON
is SI (radians, metres, N m) unless its key says otherwise (``_deg``). Errors print one line on
stderr and exit with status 2.
"""

from __future__ import annotations

import argparse
import functools
import os
import sys
import warnings
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .._version import __version__
from ..checks import check_output_path
from ..exceptions import TawexError, TawexWarning
from . import bench, design, export, identify, patient, simulate, view
from .common import (
    OneLineParser,
    angle_deg,
    bounded_type,
    common_parser,
    dump_json,
    grid_step_deg,
    one_line,
    params_from_args,
    reset_warnings,
    set_keys,
    show_warning,
)

__all__ = ["main"]

DEFAULT_URDF_OUT = "urdf_out"
"""Where ``tawex urdf`` writes without ``-o`` (relative to the working directory)."""

# --------------------------------------------------------------------------------------------
# urdf
# --------------------------------------------------------------------------------------------


def _cmd_urdf(args: argparse.Namespace) -> int:
    from ..description import urdf

    params = params_from_args(args)
    if args.check:
        out = Path(args.out) if args.out else urdf.generated_dir()
    else:  # never overwrite the shipped files unless asked to with -o
        out = Path(args.out) if args.out else Path(DEFAULT_URDF_OUT)
        if not args.out:
            print(f"tawex: note: writing to ./{DEFAULT_URDF_OUT} (the shipped URDFs in "
                  f"{urdf.generated_dir()} are left alone; -o DIR to choose)", file=sys.stderr)
        check_output_path(out, directory=True, what="URDF")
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


FIG5_KEYS = frozenset({"wrist.c_a", "exo.d_y5", "exo.d_x6", "exo.d_5", "exo.d_6",
                       "exo.d_5[1]", "exo.d_6[0]"})
"""``--set`` keys that the Fig. 5 cases set themselves."""


def _fig5_keys_set(args: argparse.Namespace) -> list[str]:
    return [k for k in set_keys(args) if k in FIG5_KEYS]


def _cmd_workspace(args: argparse.Namespace) -> int:
    from ..kinematics.closure import resolve_closure_method
    from ..kinematics.workspace import FIG5_CASES, workspace_map
    from ..kinematics.workspace_plots import plot_workspace

    params = params_from_args(args)
    if args.png:
        check_output_path(args.png, what="PNG")
    for ov in ([FIG5_CASES[k] for k in sorted(FIG5_CASES)] if args.fig5 else [{}]):
        resolve_closure_method(params.with_overrides(ov), args.method)  # before any work
    if args.fig5:
        fixed = _fig5_keys_set(args)
        if fixed:  # each case sets these: the user's value would be replaced
            raise TawexError("--fig5 sets wrist.c_a, exo.d_y5 and exo.d_x6 per case (Fig. 5): "
                             f"--set {', '.join(fixed)} would be replaced; map that value "
                             "without --fig5")
        out = Path(args.png).parent if args.png else None
        from ..scenarios.fig5 import fig5_reproduce  # the scenarios package is heavy to import

        doc = fig5_reproduce(params, out, args.step, png=args.png, method=args.method)
        if args.json:
            dump_json(doc)
        else:
            for k, s in doc["cases"].items():
                print(f"({k}) min gamma in envelope {_fmt(s['min_gamma_in_envelope'])}, "
                      "fraction gamma<0.5 "
                      f"{_fmt(s['fraction_gamma_below_0.5_in_envelope'])}, "
                      f"min |kappa1| {_fmt(s['min_kappa1_in_envelope'])}")
            for k, ok in doc["findings"].items():
                print(f"finding {k}: {ok}")
            if doc["png"]:
                print(f"wrote {doc['png']} (and fig5.json, fig5_[abcd].npz beside it)")
        return 0
    m = workspace_map(params, args.step, method=args.method)
    s = m.summary()
    if args.png:
        from ..scenarios.fig5 import check_plottable

        check_plottable(m, args.step)
        w, e = params.wrist, params.exo
        plot_workspace(m, args.png, title=f"{params.name}\n$c_a$ = {w.c_a:g}, $d_{{y,5}}$ = "
                       f"{1e3 * e.d_5[1]:g} mm, $d_{{x,6}}$ = {1e3 * e.d_6[0]:g} mm, grid "
                       f"{args.step:g} deg")
        s["png"] = args.png
    if args.json:
        dump_json(s)
    else:
        for k, v in s.items():
            print(f"{k}: {v}")
    return 0


# --------------------------------------------------------------------------------------------
# params
# --------------------------------------------------------------------------------------------


def _cmd_params(args: argparse.Namespace) -> int:
    from ..description.params import params_yaml

    params = params_from_args(args)
    if args.save:
        check_output_path(args.save, what="preset")
    text = params_yaml(params)
    if args.save:
        from ..fileio import atomic_path

        with atomic_path(args.save) as tmp:
            tmp.write_text(text)
        print(f"wrote {args.save} ({params.name}); load it with --preset {args.save}")
    elif args.json:
        dump_json(params.to_dict())
    else:
        sys.stdout.write(text)
    return 0


# --------------------------------------------------------------------------------------------
# reproduce
# --------------------------------------------------------------------------------------------


def _cmd_reproduce(args: argparse.Namespace) -> int:
    from ..scenarios.reproduce import STEPS, default_jobs, reproduce

    params = params_from_args(args)
    check_output_path(args.out, directory=True, what="results")
    if _fig5_keys_set(args):
        print(f"tawex: note: the fig5 step sets {', '.join(_fig5_keys_set(args))} per case "
              "(Fig. 5's definition); every other step uses your values", file=sys.stderr)
    fixed = [s.name for s in STEPS if not s.uses_params]
    if fixed:  # no step does this today; kept so that a new one cannot do it silently
        print(f"tawex: note: {', '.join(fixed)} run on their own parameters, not "
              f"{params.name!r}", file=sys.stderr)
    jobs = default_jobs() if args.jobs is None else int(args.jobs)
    if args.jobs is None:
        print(f"[reproduce] --jobs {jobs} (default: min(2, cores))", flush=True)
    report = reproduce(params, args.out, args.quick, jobs=jobs)
    for name, st in report["steps"].items():
        cpu = "" if st.get("cpu_seconds") is None else f"  cpu {st['cpu_seconds']:6.1f} s"
        print(f"{name:<15} {st['status']:<7} {st['seconds']:7.1f} s{cpu}  preset "
              f"{st['preset']}")
    print(f"{'total':<15} {'':<7} {report['seconds']:7.1f} s  cpu {report['cpu_seconds']:6.1f} s"
          f"  ({report['jobs']} job{'s' if report['jobs'] > 1 else ''})")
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
    parser: argparse.ArgumentParser = OneLineParser(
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
                   help=f"output directory (default: ./{DEFAULT_URDF_OUT}; the shipped files "
                        "in urdf/generated are only written when named here; with --check: "
                        "the shipped directory)")
    p.add_argument("--check", action="store_true",
                   help="exit 1 if the files in the directory differ from a fresh generation")
    p.set_defaults(func=_cmd_urdf)

    p = sub.add_parser("jacobian", parents=[common], help="input Jacobian at one wrist pose",
                       description="Closure and J_eps_u (Eq. 28, 34) at one wrist pose.")
    p.add_argument("--rud", type=angle_deg, required=True, help="RUD angle [deg], |x| <= 180")
    p.add_argument("--fe", type=angle_deg, required=True, help="FE angle [deg], |x| <= 180")
    p.add_argument("--json", action="store_true", help="print JSON (SI units)")
    p.set_defaults(func=_cmd_jacobian)

    p = sub.add_parser("workspace", parents=[common], help="workspace map (Fig. 5)",
                       description="Map of gamma, |kappa1| and singular values over FE -85..85 "
                                   "deg x RUD -45..30 deg.")
    p.add_argument("--step", type=grid_step_deg, default=1.0,
                   help="grid step [deg], 0.1 to 90 (default 1)")
    p.add_argument("--png", default=None,
                   help="write the map as PNG (with --fig5: the figure, plus fig5.json and "
                        "fig5_[abcd].npz in the same directory)")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.add_argument("--fig5", action="store_true", help="the four cases of Fig. 5")
    p.add_argument("--method", choices=("auto", "closed_form", "newton"), default="auto",
                   help="closure method: closed form (auto: when R_2..R_6 = I) or Newton "
                        "continuation (default: auto)")
    p.set_defaults(func=_cmd_workspace)

    p = sub.add_parser("params", parents=[common],
                       help="print or save the effective parameters as a preset",
                       description="The parameters after --preset and --set, as a preset YAML "
                                   "(SI units) that every command loads back with --preset "
                                   "FILE.")
    p.add_argument("--save", metavar="FILE.yaml", default=None,
                   help="write the preset file instead of printing it")
    p.add_argument("--json", action="store_true", help="print as JSON instead of YAML")
    p.set_defaults(func=_cmd_params)

    p = sub.add_parser("reproduce", parents=[common],
                       help="regenerate URDFs and every analysis of the paper into results/")
    p.add_argument("--out", default="results", help="output directory (default: results)")
    p.add_argument("--quick", action="store_true", help="coarser grids and shorter runs")
    p.add_argument("--jobs", type=bounded_type(1, 4 * (os.cpu_count() or 1), kind=int),
                   default=None,
                   help="steps run at once on worker processes, longest first, each output "
                        "line prefixed with its step (default: min(2, cores); 1: one after "
                        "the other in this process); the same numbers either way")
    p.set_defaults(func=_cmd_reproduce)

    for mod in (simulate, identify, view, export, design, patient, bench):
        mod.add_parsers(sub, common)
    return parser


@functools.cache
def _parser() -> argparse.ArgumentParser:
    """One :func:`build_parser` per process (10 ms each, mostly argparse's gettext lookups):
    parsing leaves a parser unchanged, so repeated ``main`` calls (tests, scripts) share it."""
    return build_parser()


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``tawex`` console script.

    Errors a user can cause print one ``tawex: error:`` line and return 2; warnings print one
    ``tawex: warning:`` line each; an unexpected exception prints one ``tawex: internal
    error:`` line and returns 1 (``TAWEX_DEBUG=1`` shows the traceback).
    """
    parser = _parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # usage errors (one line, 2), --help and --version (0)
        return exc.code if isinstance(exc.code, int) else 0 if exc.code is None else 2
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", category=DeprecationWarning)  # libraries' business
        warnings.filterwarnings("always", category=TawexWarning)  # deduplicated by text
        warnings.showwarning = show_warning
        reset_warnings()
        try:
            return int(args.func(args) or 0)
        except TawexError as exc:
            print(f"tawex: error: {one_line(exc)}", file=sys.stderr)
            return 2
        except OSError as exc:  # e.g. an output path that is a file, a read-only directory
            print(f"tawex: error: {one_line(exc)}", file=sys.stderr)
            return 2
        except MemoryError:
            print("tawex: error: out of memory (use a shorter run, a coarser grid or "
                  "--max-samples)", file=sys.stderr)
            return 2
        except KeyboardInterrupt:
            print("tawex: interrupted", file=sys.stderr)
            return 130
        except Exception as exc:
            if os.environ.get("TAWEX_DEBUG"):
                raise
            print(f"tawex: internal error: {type(exc).__name__}: {one_line(exc)} (a bug; "
                  "TAWEX_DEBUG=1 shows the traceback)", file=sys.stderr)
            return 1


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
