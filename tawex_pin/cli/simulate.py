"""``tawex simulate`` and ``tawex validate``, and the dynamics step of ``tawex reproduce``.

Durations in seconds, rates in Hz; JSON output in SI units.
"""

from __future__ import annotations

import argparse
import inspect
import time
from pathlib import Path
from typing import Any

from ..exceptions import TawexError
from .common import dump_json, params_from_args, positive_float

__all__ = ["add_parsers", ]


def add_parsers(subparsers: Any, common: argparse.ArgumentParser) -> None:
    """Register ``simulate`` and ``validate`` on the ``tawex`` sub-command parser."""
    from ..scenarios import SCENARIOS

    p = subparsers.add_parser(
        "simulate", parents=[common], help="run a Sec. 6.2 simulation scenario",
        description="Simulate the closed forearm-TAWEx assembly (Pinocchio constrained "
                    "dynamics, RK4). passive: no damping or inputs, forearm held, energy "
                    "check; tracking: the muscle tracks the augmentation reference (Fig. 11 "
                    "set-up).")
    p.add_argument("scenario", choices=sorted(SCENARIOS), help="scenario name")
    p.add_argument("--duration", type=positive_float, default=None,
                   help="simulated time [s] (default: the scenario's)")
    p.add_argument("--rate", type=positive_float, default=None,
                   help="integration rate [Hz] (default: the scenario's)")
    p.add_argument("--out", default=None, help="write NPZ/CSV/PNG/JSON into this directory")
    p.add_argument("--json", action="store_true", help="print the summary as JSON (SI)")
    p.set_defaults(func=_cmd_simulate)

    p = subparsers.add_parser(
        "validate", parents=[common], help="cross-check the dynamics against MuJoCo (Fig. 11)",
        description="Drive Pinocchio and MuJoCo with the same tracking input (forearm held, "
                    "RK4 in both) and report the deviation of theta_a; writes validate.json, "
                    ".npz and .png (Fig. 11 layout) with --out DIR (tawex reproduce writes "
                    "them to results/dynamics). Needs tawex-pin[validate].")
    p.add_argument("--duration", type=positive_float, default=5.0, help="simulated time [s]")
    p.add_argument("--rate", type=positive_float, default=2000.0, help="integration rate [Hz]")
    p.add_argument("--out", default=None,
                   help="write validate.json/.npz/.png into this directory (default: none)")
    p.add_argument("--json", action="store_true", help="print the summary as JSON (SI)")
    p.set_defaults(func=_cmd_validate)


def _run_scenario(name: str, model: Any, duration: float | None, rate: float | None,
                  out: str | Path | None) -> dict[str, Any]:
    from ..scenarios import SCENARIOS

    fn = SCENARIOS[name]
    accepted = inspect.signature(fn).parameters
    kw: dict[str, Any] = {"out_dir": out}
    for key, value in (("duration", duration), ("rate", rate)):
        if value is None:
            continue
        if key not in accepted:  # an option given but not taken: say so, do not drop it
            raise TawexError(f"scenario {name!r} has no --{key}")
        kw[key] = value
    return fn(model, **kw)


def _cmd_simulate(args: argparse.Namespace) -> int:
    from ..model import build_model

    t0 = time.perf_counter()
    model = build_model(params_from_args(args))
    res = _run_scenario(args.scenario, model, args.duration, args.rate, args.out)
    res.setdefault("seconds", time.perf_counter() - t0)
    if args.json:
        dump_json(res)
    else:
        for key in ("max_closure_residual", "energy_drift_relative", "energy_change_J",
                    "max_tracking_error_rad", "simulated_seconds", "seconds"):
            if key in res:
                print(f"{key}: {res[key]:.6g}")
        for kind, path in (res.get("files") or {}).items():
            print(f"wrote {kind}: {path}")
    return 0


def _cmd_validate(args: argparse.Namespace) -> int:
    from ..model import build_model
    from ..simulation.mujoco_twin import validate

    model = build_model(params_from_args(args))
    res = validate(model, args.out or None, duration=args.duration, rate=args.rate)
    if args.json:
        dump_json(res)
    else:
        print(f"max |theta_a(Pinocchio) - theta_a(MuJoCo)| = "
              f"{res['max_theta_a_deviation_rad']:.3e} rad over {res['duration_s']:g} s")
        mj = res["mujoco"]
        print(f"MuJoCo {mj['version']}: {mj['integrator']}, dt {mj['timestep']:g} s, solver "
              f"{mj['solver']} (tol {mj['tolerance']:g}), solref {mj['solref']}, solimp "
              f"{mj['solimp']}")
        for kind, path in (res.get("files") or {}).items():
            print(f"wrote {kind}: {path}")
    return 0
