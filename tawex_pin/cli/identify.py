"""``tawex identify``: fit, evaluate, synthesise recordings and run the Sec. 6.1 study.

A thin layer over the Python API (angles on the command line in degrees, lengths in metres,
JSON output in SI units). Errors are raised as :class:`~tawex_pin.exceptions.TawexError`
subclasses; the ``tawex`` main prints them as one line and exits non-zero.

Sub-commands::

    tawex identify fit DATA -o MODEL.json [--force] [--c-d C2 C3] [--c-theta C2 C3 C4] [--c-q C]
    tawex identify evaluate MODEL.json DATA [--json] [--jacobian-poses N]
    tawex identify synth -o DATA [--seed N] [--noise none|noisy|filtered] [--c-a X]
                         [--wrist-from DATA]
    tawex identify study [--quick] [--out DIR] [--json] [--seed N] [--workers N] [--no-plots]
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import os
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..checks import check_output_path
from ..exceptions import DataError, ParameterError
from ..references import PAPER_C_D, PAPER_C_THETA
from .common import (
    bounded_type,
    common_parser,
    dump_json,
    duration_s,
    params_from_args,
    positive_float,
    positive_int,
    rate_hz,
    refuse_params,
    seed_int,
    set_keys,
    unit_interval,
)

if TYPE_CHECKING:
    from ..identification.fit import FittedWristModel

__all__ = ["add_parsers", "add_subparser"]

LONG_RECORDING = 100_000
"""Samples above which ``identify fit`` says that the fit takes long."""


# --------------------------------------------------------------------------------------------
# Commands
# --------------------------------------------------------------------------------------------


def _fit_summary(model: FittedWristModel) -> dict[str, Any]:
    return {
        "success": model.success, "verdict": model.verdict, "problems": model.problems(),
        "F_d": {"rms_residual_m": model.report_d.rms_residual, "verdict": model.report_d.verdict,
                "n_params": len(model.p_d), "nfev": model.report_d.nfev,
                "scaled_condition_number": model.report_d.scaled_condition_number},
        "F_Theta": {"rms_residual": model.report_theta.rms_residual,
                    "verdict": model.report_theta.verdict, "n_params": len(model.p_theta),
                    "nfev": model.report_theta.nfev,
                    "scaled_condition_number": model.report_theta.scaled_condition_number},
    }


def _physical_summary(model: Any) -> dict[str, Any]:
    from ..identification.physical import PARAM_NAMES

    rep = model.report
    out: dict[str, Any] = {"model": "physical", "success": model.success,
                           "verdict": model.verdict, "problems": model.problems()}
    if rep is not None:
        out.update({"rms_theta_rad": rep.rms_theta, "rms_d_m": rep.rms_d, "nfev": rep.nfev,
                    "scaled_condition_number": rep.scaled_condition_number,
                    "c_a": model.wrist.c_a, "c_a_bound": rep.c_a_bound, "gauge": rep.gauge,
                    "param_verdicts": dict(zip(PARAM_NAMES, rep.param_verdicts, strict=True))})
    return out


def _cmd_fit(args: argparse.Namespace) -> int:
    from ..identification.choice import fit_any, save_any_model
    from ..identification.data import load_recording
    from ..identification.models import ConstraintModel, TranslationModel
    from ..identification.physical import PhysicalWristModel

    refuse_params(args, "identify fit", "the fit uses the recording only (the exoskeleton "
                                        "parameters enter at 'identify evaluate')")
    check_output_path(args.out, what="model")
    rec = load_recording(args.data)
    if args.max_samples is not None and rec.n_samples > args.max_samples:
        step = -(-rec.n_samples // args.max_samples)
        n_all = rec.n_samples
        rec = rec.slice(None, None, step)
        print(f"tawex: note: {args.data}: one sample in {step} used ({rec.n_samples} of "
              f"{n_all}; --max-samples {args.max_samples})", file=sys.stderr)
    elif rec.n_samples > LONG_RECORDING:
        print(f"tawex: note: {args.data}: fitting all {rec.n_samples} samples can take "
              "minutes (progress below; --max-samples N decimates)", file=sys.stderr)
    tm = TranslationModel(*args.c_d)
    cm = ConstraintModel(c_theta=tuple(args.c_theta), c_q=args.c_q)
    model = fit_any(rec, args.model, tm, cm, strict=not args.force, cv_folds=args.cv_folds)
    path = save_any_model(model, args.out)
    choice = model.meta.get("model_choice", {})
    if isinstance(model, PhysicalWristModel):
        summary = {"model_file": str(path), **_physical_summary(model)}
    else:
        summary = {"model_file": str(path), "model": "regression", **_fit_summary(model)}
    summary["model_choice"] = choice
    if args.json:
        dump_json(summary)
    elif isinstance(model, PhysicalWristModel):
        assert model.report is not None
        print(f"wrote {path}: physical wrist, c_a = {model.wrist.c_a:.4f}, rms residual "
              f"{math.degrees(model.report.rms_theta):.3g} deg / {model.report.rms_d:.3g} m "
              f"({model.verdict}); {choice.get('reason', '')}")
    else:
        print(f"wrote {path}: F_d rms {model.report_d.rms_residual:.3g} m "
              f"({model.report_d.verdict}), F_Theta rms {model.report_theta.rms_residual:.3g} "
              f"({model.report_theta.verdict}); {choice.get('reason', '')}")
    if not model.success:
        print("tawex: warning: fit is not a success (--force): " + "; ".join(model.problems()),
              file=sys.stderr)
    elif model.problems():
        print(f"tawex: note: verdict {model.verdict}: " + "; ".join(model.problems()),
              file=sys.stderr)
    return 0


def _cmd_evaluate(args: argparse.Namespace) -> int:
    from ..identification.choice import load_any_model
    from ..identification.evaluate import evaluate_recording

    if getattr(args, "wrist", None):  # the recording's meta.wrist is the reference here
        raise DataError("identify evaluate: --wrist does not apply (the model is compared with "
                        "the wrist named in the recording)")
    model = load_any_model(args.model)
    params = params_from_args(args)
    out = evaluate_recording(model, args.data, params, args.jacobian_poses)
    if args.json:
        dump_json(out)
        return 0
    print(f"RMSE of d_w_dot:     {out['rmse_d_w_dot']:.4g} m/s")
    print(f"RMSE of theta_y_dot: {out['rmse_theta_y_dot']:.4g} rad/s")
    if out["rmse_J_eps_u"] is not None:
        print(f"RMSE of J_eps_u:     {out['rmse_J_eps_u']:.4g} (max |error| "
              f"{out['max_abs_error_J_eps_u']:.4g}, {out['n_jacobian_poses']} poses)")
    else:
        print("J_eps_u: not compared (the recording names no wrist parameters)")
    return 0


def _held_wrist_fields(args: argparse.Namespace) -> tuple[str, ...]:
    """The wrist fields the user set with ``--set wrist.X`` (held, not drawn)."""
    held = []
    for key in set_keys(args):
        sec, _, name = key.partition(".")
        if sec == "wrist":
            held.append(name.partition("[")[0])
    return tuple(dict.fromkeys(held))


def _cmd_synth(args: argparse.Namespace) -> int:
    from ..identification.data import load_recording, save_recording
    from ..identification.synth import synth_recording

    check_output_path(args.out, what="recording")
    params = params_from_args(args)
    held = _held_wrist_fields(args)
    if args.c_a is not None:
        if "c_a" in held and params.wrist.c_a != args.c_a:
            raise ParameterError("--c-a", f"{args.c_a} contradicts --set wrist.c_a="
                                          f"{params.wrist.c_a}")
        params = params.with_overrides({"wrist.c_a": args.c_a})
        held = (*held, "c_a")
    seed = args.seed
    notes = []
    if seed is None:
        seed = 0
        notes.append("identify synth: seed 0 for the wrist and the trajectory (set with "
                     "--seed)")
    if args.wrist_from is not None:
        wrist = load_recording(args.wrist_from).wrist()
        if wrist is None:
            raise DataError(f"{args.wrist_from}: names no wrist parameters (meta.wrist)")
        # what the user set on the command line wins over the other recording
        wrist = dataclasses.replace(wrist, **{f: getattr(params.wrist, f) for f in held})
    elif args.exact_wrist:
        wrist = params.wrist
    else:
        wrist = None  # drawn from the seed, around params.wrist
        notes.append(f"identify synth: a random wrist around the one of {params.name!r} "
                     "(+-1 cm on d_S, up to 10 deg on R_S"
                     + (", c_a uniform" if "c_a" not in held else "")
                     + (f"; held as set: {', '.join(held)}" if held else "")
                     + "; --exact-wrist renders it as is)")
    if args.drift:
        from ..identification.drift import DriftSpec, drift_recording
        from ..identification.synth import random_wrist

        t0, t1 = args.drift_window if args.drift_window is not None else \
            (0.2 * args.duration, 0.8 * args.duration)
        rx, ry, rz = (math.radians(v) for v in args.drift_rot_s3)
        dx, dy, dz = args.drift_d_s3
        spec = DriftSpec(t_start=t0, t_end=t1, delta_d_S3=(dx, dy, dz),
                         delta_phi_S3=(rx, ry, rz), delta_c_a=args.drift_c_a)
        if wrist is None and "c_a" in held:
            wrist = random_wrist(np.random.default_rng(seed), base=params.wrist, held=held)
        if wrist is not None:
            spec.check(wrist)
        rec = drift_recording(seed, spec, wrist=wrist, noise=args.noise,
                              duration=args.duration, rate=args.rate)
    else:
        rec = synth_recording(seed, wrist=wrist, noise=args.noise, duration=args.duration,
                              rate=args.rate, base=params.wrist, held=held)
    for note in notes:  # after the checks: an error stays one line
        print(f"tawex: note: {note}", file=sys.stderr)
    rec = dataclasses.replace(rec, meta={**rec.meta, "seed": seed, "preset": params.name,
                                         "held": list(held)})
    path = save_recording(rec, args.out)
    print(f"wrote {path}: {rec.n_samples} samples, variant {rec.meta['variant']}, "
          f"c_a = {rec.meta['wrist']['c_a']:.3f}, seed {seed}, around {params.name}"
          + (f", drifting from {rec.meta['drift']['t_start']:g} s to "
             f"{rec.meta['drift']['t_end']:g} s" if "drift" in rec.meta else ""))
    return 0


def _cmd_study(args: argparse.Namespace) -> int:
    from ..identification.study import StudyConfig, run_study, study_summary

    check_output_path(args.out, directory=True, what="study")
    params = params_from_args(args)
    held = _held_wrist_fields(args)
    kw: dict[str, Any] = {"seed": args.seed, "workers": args.workers, "params": params,
                          "held": held}
    cfg = StudyConfig.quick(**kw) if args.quick else StudyConfig(**kw)
    result = run_study(cfg, args.out, plots=not args.no_plots)
    summary = {"out_dir": str(args.out), **study_summary(result)}
    if args.json:
        dump_json(summary)
        return 0
    print(f"Sec. 6.1 study: {cfg.n_wrists} wrists x 3 variants, {cfg.n_test} test trajectories "
          f"each; {result['timing']['total_s']:.1f} s on {result['timing']['workers']} workers")
    print(f"{'variant':<12}{'median/worst RMSE d_w_dot [m/s]':>34}"
          f"{'median/worst RMSE theta_y_dot [rad/s]':>40}")
    for v, s in result["summary"].items():
        d, t = s["rmse_d_w_dot"], s["rmse_theta_y_dot"]
        print(f"{v:<12}{d['median']:>17.3g} /{d['worst']:>10.3g}"
              f"{t['median']:>23.3g} /{t['worst']:>10.3g}")
    for note in result["findings"]["notes"]:
        print("-", note)
    print(f"results in {args.out}")
    return 0


def _memory(text: str) -> float:
    """argparse type of ``--memory``: a positive number of seconds or ``inf``."""
    if text.strip().lower() in ("inf", "infinity", "none"):
        return math.inf
    return positive_float(text)


def _cmd_online(args: argparse.Namespace) -> int:
    from ..identification.data import load_recording
    from ..identification.online import OnlineSettings
    from ..identification.online_report import online_report

    settings = OnlineSettings(memory_s=args.memory, window_s=args.window, settle_s=args.settle)
    rec = load_recording(args.data)
    summary = online_report(rec, settings, args.out, plot=not args.no_plot)
    if args.json:
        dump_json(summary)
        return 0
    fin = summary["final"]
    print(f"{rec.n_samples} samples: {summary['n_updates']} updates, {summary['n_frozen']} "
          f"frozen, {summary['n_rejected']} rejected; trusted from "
          f"{summary['trusted_from_s']} s; final c_a = {fin['c_a']:.4f}; median update "
          f"{summary['median_update_us']:.0f} us")
    print(f"wrote {summary['files']['trace']}" + (f" and {summary['files']['figure']}"
                                                  if summary["files"].get("figure") else ""))
    return 0


def _cmd_robust_study(args: argparse.Namespace) -> int:
    from ..fileio import atomic_path, ensure_dir
    from ..identification.robust import frozen_axis_check, run_drift_study, run_robust_study

    if args.drift_wrists < 0:
        raise ParameterError("drift_wrists", f"must be >= 0, got {args.drift_wrists}")
    if args.seed < 0:
        raise ParameterError("seed", f"must be >= 0, got {args.seed}")
    if args.filter_model == "on" and args.variant != "filtered":
        raise ParameterError("--filter-model", f"on models the Sec. 6.1 low-pass of the "
                             f"filtered variant; --variant {args.variant} has none (use "
                             "--variant filtered or --filter-model off)")
    from ..identification.physical import PhysicalFitSettings

    result: dict[str, Any] = {"offline_online": run_robust_study(
        args.wrists, args.seed, args.variant, args.duration, online=not args.no_online,
        physical_settings=PhysicalFitSettings(filter_model=args.filter_model == "on"))}
    if args.drift_wrists and not args.no_online:
        d = run_drift_study(args.drift_wrists, args.seed + 100, args.variant)
        for row in d["rows"]:
            row.pop("errors")
            row.pop("times")
        result["drift"] = d
    if not args.no_online:
        result["frozen_axis"] = [frozen_axis_check(args.seed, axis=a) for a in (0, 1)]
    if args.out is not None:
        ensure_dir(args.out)
        import json

        with atomic_path(Path(args.out) / "robust_study.json") as tmp:
            tmp.write_text(json.dumps(result, indent=2) + "\n")
    if args.json:
        dump_json(result)
        return 0
    oo = result["offline_online"]
    print(f"robust study: {args.wrists} wrists, variant {args.variant}, {args.duration:g} s, "
          f"physical fit filter model {args.filter_model}")
    for k, v in oo["summary"].items():
        print(f"{k:<36} median {v['median']:.4g}  worst {v['worst']:.4g}")
    print("checks:", oo["checks"])
    if "drift" in result:
        print("drift:", [{k: r[k] for k in ("max_rel_error_after_settle", "lag_s")}
                         for r in result["drift"]["rows"]], result["drift"]["checks"])
    if "frozen_axis" in result:
        print("frozen axis:", [(r["axis"], r["frozen_fraction"]) for r in result["frozen_axis"]])
    return 0


# --------------------------------------------------------------------------------------------
# Registration
# --------------------------------------------------------------------------------------------


def add_subparser(subparsers: Any, common: argparse.ArgumentParser | None = None
                  ) -> argparse.ArgumentParser:
    """Register ``identify`` and its sub-commands on an ``add_subparsers()`` object.

    Each leaf parser sets ``func`` (``func(args) -> int``).

    Args:
        subparsers: The object returned by ``ArgumentParser.add_subparsers``.
        common: Parent parser with ``--preset``/``--set`` (default:
            :func:`tawex_pin.cli_common.common_parser`).
    """
    common = common or common_parser()
    p = subparsers.add_parser(
        "identify", help="wrist kinematic identification (Sec. 4.2, 6.1)",
        description="Identify the wrist kinematics from recordings (F_d and F_Theta of Eq. "
                    "35-45, Levenberg-Marquardt), evaluate fitted models, synthesise "
                    "recordings and run the Sec. 6.1 study. Lengths in metres, angles in "
                    "degrees on the command line; files and JSON are SI.")
    sub = p.add_subparsers(dest="identify_command", required=True, metavar="SUBCOMMAND")

    f = sub.add_parser("fit", parents=[common], help="fit the wrist model to a recording",
                       description="Fit F_d and F_Theta (Eq. 57 defaults) to a CSV/NPZ "
                                   "recording and write the model as JSON. A fit that does not "
                                   "converge or is unidentifiable is an error unless --force.")
    f.add_argument("data", help="recording (.csv or .npz, see docs/identification.md)")
    f.add_argument("-o", "--out", required=True, metavar="MODEL.json", help="model file")
    f.add_argument("--force", action="store_true",
                   help="write the model even if the fit is not a success (warns on stderr)")
    f.add_argument("--c-d", nargs=2, type=unit_interval, default=list(PAPER_C_D),
                   metavar=("C2", "C3"), help="weights of F_d,2 and F_d,3 in [0, 1] "
                                              "(default Eq. 57: 0 0)")
    f.add_argument("--c-theta", nargs=3, type=unit_interval, default=list(PAPER_C_THETA),
                   metavar=("C2", "C3", "C4"),
                   help="weights of F_Theta,2..4 in [0, 1] (default Eq. 57: 0.1 0.01 0.01)")
    f.add_argument("--c-q", type=unit_interval, default=0.0,
                   help="weight of the quaternion term (project extension, not in the paper; "
                        "default 0)")
    f.add_argument("--model", choices=("physical", "regression", "auto"), default="regression",
                   help="physical: the Eq. 31-33 parameters themselves (LM, variable "
                        "projection); regression: the paper's F_d/F_Theta (default); auto: "
                        "the better of the two by cross-validation on held-out segments "
                        "(the choice and its reason are stored in the model file)")
    f.add_argument("--cv-folds", type=positive_int, default=4,
                   help="held-out segments for --model auto (default 4, at least 2)")
    f.add_argument("--json", action="store_true", help="print the fit summary as JSON")
    f.add_argument("--max-samples", type=positive_int, default=None, metavar="N",
                   help="fit on at most N samples, evenly decimated (for long recordings; "
                        "default: all; a note on stderr above 100000)")
    f.set_defaults(func=_cmd_fit)

    e = sub.add_parser("evaluate", parents=[common], help="evaluate a fitted model",
                       description="RMSE of the velocity estimates (d_w_dot from Theta_dot, "
                                   "theta_y_dot from [theta_z_dot, theta_x_dot]) against the "
                                   "recording's velocity columns, and of J_eps_u against the "
                                   "true one when the recording names its wrist parameters "
                                   "(exoskeleton from --preset/--set).")
    e.add_argument("model", help="model JSON written by 'identify fit' (physical or regression)")
    e.add_argument("data", help="recording with velocity columns")
    e.add_argument("--jacobian-poses", type=bounded_type(0, 10000, kind=int), default=50,
                   help="poses for the J_eps_u comparison (0 skips; default 50)")
    e.add_argument("--json", action="store_true",
                   help="print JSON (rmse_d_w_dot [m/s], rmse_theta_y_dot [rad/s], "
                        "rmse_J_eps_u [-])")
    e.set_defaults(func=_cmd_evaluate)

    s = sub.add_parser("synth", parents=[common], help="write a synthetic recording (Sec. 6.1)",
                       description="A random wrist around the wrist of --preset (+-1 cm on "
                                   "d_S, up to 10 deg on R_S, c_a uniform; the wrist fields "
                                   "given with --set are held as set) and a random 41-sine "
                                   "trajectory within +-20 deg RUD / +-30 deg FE, rendered "
                                   "through Eq. 31-33 with exact velocities.")
    s.add_argument("-o", "--out", required=True, metavar="DATA",
                   help="output file (.csv or .npz)")
    s.add_argument("--seed", type=seed_int, default=None,
                   help="random seed (default 0, said on stderr)")
    s.add_argument("--exact-wrist", action="store_true",
                   help="render the wrist of --preset/--set as is (no random perturbation)")
    s.add_argument("--noise", choices=("none", "noisy", "filtered"), default="none",
                   help="data variant: none, noisy (+-1 deg, +-0.25 cm uniform) or filtered "
                        "(noisy, 2 Hz zero-phase low-pass, 20 samples cut per end)")
    s.add_argument("--c-a", type=unit_interval, default=None,
                   help="coupling constant c_a in [0, 1] (default: uniform random)")
    s.add_argument("--wrist-from", default=None, metavar="DATA",
                   help="reuse the wrist parameters named in another recording (e.g. to make "
                        "test data for the wrist of a training recording)")
    s.add_argument("--duration", type=duration_s, default=10.0,
                   help="length [s], up to 3600 (default 10)")
    s.add_argument("--rate", type=rate_hz, default=200.0,
                   help="sampling rate [Hz], up to 1e5 (default 200)")
    s.add_argument("--drift", action="store_true",
                   help="a wrist that changes during the recording (cuff slip): d_S3, R_S3 "
                        "and c_a move along a smoothstep; the metadata keeps the drift so the "
                        "true wrist at every time is known")
    s.add_argument("--drift-window", nargs=2, type=float, default=None, metavar=("T0", "T1"),
                   help="drift start and end [s] (default 20 %% and 80 %% of --duration)")
    s.add_argument("--drift-d-s3", nargs=3, type=float, default=[0.0, 0.003, -0.002],
                   metavar=("DX", "DY", "DZ"),
                   help="total move of the hand IMU [m] (default 0 0.003 -0.002)")
    s.add_argument("--drift-rot-s3", nargs=3, type=float, default=[0.0, 0.0, 4.0],
                   metavar=("RX", "RY", "RZ"),
                   help="total turn of the hand IMU, rotation vector [deg] (default 0 0 4)")
    s.add_argument("--drift-c-a", type=float, default=0.1,
                   help="total change of c_a (default 0.1; the result must stay in [0, 1])")
    s.set_defaults(func=_cmd_synth)

    o = sub.add_parser("online", help="online (recursive) physical identification of a "
                                      "recording",
                       description="Feed the recording sample by sample to the recursive "
                                   "Gauss-Newton estimator (one update per sample, excitation "
                                   "monitor); write the parameter trace (NPZ) and a figure of "
                                   "the estimates against time.")
    o.add_argument("data", help="recording (.csv or .npz)")
    o.add_argument("--out", type=Path, default=Path("results/identification/online"),
                   help="output directory (default results/identification/online)")
    o.add_argument("--memory", type=_memory, default=2.0,
                   help="forgetting time constant [s] (default 2; 'inf' for none)")
    o.add_argument("--window", type=positive_float, default=2.0,
                   help="excitation-monitor window [s] (default 2)")
    o.add_argument("--settle", type=positive_float, default=5.0,
                   help="excited data before the estimate is trusted [s] (default 5)")
    o.add_argument("--no-plot", action="store_true", help="skip the PNG")
    o.add_argument("--json", action="store_true", help="print the trace summary as JSON")
    o.set_defaults(func=_cmd_online)

    r = sub.add_parser("robust-study", help="issue 13 study: physical vs regression, online, "
                                            "drift, frozen axis",
                       description="Random Sec. 6.1 wrists with the Sec. 6.1 noise: relative "
                                   "RMSE of theta_y_dot and d_w_dot on unseen trajectories, "
                                   "J_eps_u error over the envelope, for the physical fit and "
                                   "the paper regression; the online estimator on the same "
                                   "data, on drifting wrists, and with a frozen axis.")
    r.add_argument("--wrists", type=positive_int, default=20, help="random wrists (default 20)")
    r.add_argument("--drift-wrists", type=int, default=3,
                   help="drifting wrists (default 3; 0 skips)")
    r.add_argument("--seed", type=int, default=13, help="root seed (default 13)")
    r.add_argument("--variant", choices=("noisy", "filtered"), default="filtered",
                   help="training data variant (default filtered, as Sec. 6.1)")
    r.add_argument("--duration", type=positive_float, default=10.0,
                   help="training recording length [s] (default 10)")
    r.add_argument("--filter-model", choices=("on", "off"), default="off",
                   help="physical fit of filtered data through the low-pass (on: unbiased) "
                        "or as raw poses like the online estimator (off, default)")
    r.add_argument("--no-online", action="store_true", help="skip the online runs")
    r.add_argument("--out", type=Path, default=None, help="write robust_study.json here")
    r.add_argument("--json", action="store_true", help="print the result as JSON")
    r.set_defaults(func=_cmd_robust_study)

    st = sub.add_parser("study", parents=[common],
                        help="the Sec. 6.1 regression study (Fig. 7-9)",
                        description="50 random wrists x 3 data variants, each fit evaluated on "
                                    "20 new trajectories; the worst wrist re-trained on 50 new "
                                    "sets. Writes study.json, fig7/8/9.png.")
    st.add_argument("--quick", action="store_true", help="6 wrists, 5 tests, 6 re-trainings")
    st.add_argument("--out", default="results/identification", type=Path,
                    help="output directory (default results/identification)")
    st.add_argument("--json", action="store_true", help="print the summary as JSON")
    st.add_argument("--seed", type=seed_int, default=2020, help="root seed (default 2020)")
    st.add_argument("--workers", type=bounded_type(1, 4 * (os.cpu_count() or 1), kind=int),
                    default=None, help="worker processes, 1 to 4 x the cores (default: all "
                                       "cores)")
    st.add_argument("--no-plots", action="store_true", help="skip the PNGs")
    st.set_defaults(func=_cmd_study)
    return p


def add_parsers(subparsers: Any, common: argparse.ArgumentParser) -> None:
    """Register ``tawex identify ...`` (called by :func:`tawex_pin.cli.main.build_parser`)."""
    add_subparser(subparsers, common)
