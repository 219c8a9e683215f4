"""``tawex patient RECORDING [--tremor RECORDING] [--device PRESET] -o DIR``: the clinic's
workflow (:mod:`tawex_pin.scenarios.patient`): check and fit the recording, the patient's range
of motion, the device on this wrist, recommended settings, the controller check, the tremor,
a self-contained ``report.html`` with ``report.json`` and the exports."""

from __future__ import annotations

import argparse
from typing import Any

from ..exceptions import ParameterError
from .common import dump_json, params_from_args, positive_float, positive_int

__all__ = ["add_parsers"]


def add_parsers(subparsers: Any, common: argparse.ArgumentParser) -> None:
    """Register ``patient`` on the ``tawex`` sub-command parser."""
    p = subparsers.add_parser(
        "patient", parents=[common], help="recording -> fitted wrist, checked device, report",
        description="From a patient's wrist recording to a fitted wrist, the device checked and "
                    "configured for it, the controller checked, the tremor analysed and "
                    "simulated, and a self-contained report (DIR/report.html, report.json) with "
                    "the exports (URDF, MJCF, preset). The device is --device (or --preset) "
                    "with --set overrides; its wrist is the fitted one.")
    p.add_argument("recording", help="the wrist recording (CSV or NPZ, see tawex identify)")
    p.add_argument("--tremor", default=None, metavar="RECORDING",
                   help="a recording of the patient's tremor (default: the paper's tremor)")
    p.add_argument("--device", default=None, metavar="PRESET",
                   help="the device as configured now (preset name or YAML; same as --preset)")
    p.add_argument("-o", "--out", required=True, metavar="DIR",
                   help="output directory (new or empty)")
    p.add_argument("--model", choices=("physical", "regression", "auto"), default="auto",
                   help="wrist model (default auto: chosen by cross-validation)")
    p.add_argument("--step", type=positive_float, default=2.5, help="workspace grid step [deg]")
    p.add_argument("--budget", type=positive_int, default=24,
                   help="design evaluations of the recommendation (CMA-ES)")
    p.add_argument("--seed", type=int, default=0,
                   help="seed of the optimiser and of the paper's tremor (default 0)")
    p.add_argument("--quick", action="store_true",
                   help="shorter tremor simulation (11 s instead of 20 s)")
    p.add_argument("--tremor-duration", type=positive_float, default=None, metavar="S",
                   help="simulated time of the tremor run [s], 4..600 (overrides --quick's)")
    p.add_argument("--no-view", action="store_true", help="leave the 3D view out of the report")
    p.add_argument("--json", action="store_true", help="print the report document as JSON")
    p.set_defaults(func=_cmd_patient)


def _cmd_patient(args: argparse.Namespace) -> int:
    from ..scenarios.patient import PatientConfig, run_patient

    if args.device is not None:
        if args.preset is not None:
            raise ParameterError("--device", f"give the device once: --device {args.device} "
                                             f"or --preset {args.preset}")
        args.preset = args.device
    if args.wrist is not None:
        raise ParameterError("--wrist", "tawex patient fits the wrist from the recording; "
                                        "use --wrist with the other commands")
    cfg = PatientConfig(model=args.model, step_deg=args.step, budget=args.budget,
                        seed=args.seed, quick=args.quick,
                        tremor_duration=args.tremor_duration, view=not args.no_view)
    device = params_from_args(args)
    doc = run_patient(args.recording, args.out, device, args.tremor, cfg)
    if args.json:
        dump_json(doc)
        return 0
    w, ws = doc["wrist"], doc["workspace"]
    print(f"wrist: {w['model']} model, c_a = {w['c_a']:.3f}")
    for k in ("before", "after"):
        s = ws[k]["patient"]
        print(f"device {k:6s}: reach {s['reach']:.3f}, min sigma ratio "
              f"{s['sigma_ratio_min']:.3f}, clearance {1e3 * s['clearance_m']:.1f} mm, "
              f"holding torque {s['torque_nm']:.2f} N m (patient envelope)")
    rec = doc["recommendation"]
    print("recommended: " + ", ".join(f"{v['name']} {v['now']:.4g} -> {v['recommended']:.4g} m"
                                      for v in rec["variables"]))
    c = doc["controller_check"]
    print(f"controllers: PID Routh-Hurwitz {c['pid']['routh_hurwitz']}, MRAC Lyapunov "
          f"{c['mrac']['lyapunov']}")
    print(f"wrote {args.out}/report.html, report.json, export/")
    return 0
