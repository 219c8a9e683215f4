"""``tawex simulate`` and ``tawex validate``, and the dynamics step of ``tawex reproduce``.

Durations in seconds, rates in Hz; JSON output in SI units.
"""

from __future__ import annotations

import argparse
import inspect
import sys
import time
from pathlib import Path
from typing import Any

from ..checks import check_output_path
from ..exceptions import TawexError
from .common import dump_json, duration_s, params_from_args, rate_hz, seed_int

__all__ = ["SCENARIO_NAMES", "add_parsers", ]

SCENARIO_NAMES: tuple[str, ...] = ("augmentation", "passive", "tracking", "tremor")
"""``sorted(tawex_pin.scenarios.SCENARIOS)``, the ``simulate`` choices: named here so that
building the parser does not import the scenarios package (the controllers, Pinocchio, the
simulator), which every ``tawex`` start-up would pay; tests/cli/test_main.py checks it."""


def add_parsers(subparsers: Any, common: argparse.ArgumentParser) -> None:
    """Register ``simulate`` and ``validate`` on the ``tawex`` sub-command parser."""
    p = subparsers.add_parser(
        "simulate", parents=[common], help="run a Sec. 6.2 simulation scenario",
        description="Simulate the closed forearm-TAWEx assembly (Pinocchio constrained "
                    "dynamics, RK4). passive: no damping or inputs, forearm held, energy "
                    "check; tracking: the muscle tracks the augmentation reference (Fig. 11 "
                    "set-up).")
    p.add_argument("scenario", choices=list(SCENARIO_NAMES), help="scenario name")
    p.add_argument("--duration", type=duration_s, default=None,
                   help="simulated time [s], up to 3600 (default: the scenario's)")
    p.add_argument("--rate", type=rate_hz, default=None,
                   help="integration rate [Hz], up to 1e5 (default: the scenario's)")
    p.add_argument("--seed", type=seed_int, default=None,
                   help="augmentation/tremor: seed of the identification recording and the "
                        "tremor (default 0, said on stderr)")
    p.add_argument("--random-c-a", action="store_true",
                   help="tremor: draw c_a uniformly in [0, 1] from the seed as the authors' "
                        "code does (default: the c_a of --preset/--set)")
    p.add_argument("--quick", action="store_true",
                   help="augmentation/tremor: the shorter runs of 'reproduce --quick'")
    p.add_argument("--jacobian", choices=("offline", "online", "true"), default=None,
                   help="augmentation/tremor: source of the controllers' J-hat: offline (the "
                        "paper's regression fit, default), online (recursive estimator "
                        "calibrated on the identification motion, updated in the loop), true")
    p.add_argument("--out", default=None, help="write NPZ/CSV/PNG/JSON into this directory")
    p.add_argument("--json", action="store_true", help="print the summary as JSON (SI)")
    p.set_defaults(func=_cmd_simulate)

    p = subparsers.add_parser(
        "validate", parents=[common], help="cross-check the dynamics against MuJoCo (Fig. 11)",
        description="Drive Pinocchio and MuJoCo with the same tracking input (forearm held, "
                    "RK4 in both) and report the deviation of theta_a; writes validate.json, "
                    ".npz and .png (Fig. 11 layout) with --out DIR (tawex reproduce writes "
                    "them to results/dynamics). Needs tawex-pin[validate].")
    p.add_argument("--duration", type=duration_s, default=5.0,
                   help="simulated time [s], up to 3600")
    p.add_argument("--rate", type=rate_hz, default=2000.0,
                   help="integration rate [Hz], up to 1e5")
    p.add_argument("--out", default=None,
                   help="write validate.json/.npz/.png into this directory (default: none)")
    p.add_argument("--json", action="store_true", help="print the summary as JSON (SI)")
    p.set_defaults(func=_cmd_validate)


def _run_scenario(name: str, model: Any, duration: float | None, rate: float | None,
                  out: str | Path | None, **extra: Any) -> dict[str, Any]:
    from ..scenarios import SCENARIOS

    fn = SCENARIOS[name]
    accepted = inspect.signature(fn).parameters
    kw: dict[str, Any] = {"out_dir": out}
    flags = {"duration": "--duration", "rate": "--rate", "seed": "--seed",
             "c_a": "--random-c-a", "quick": "--quick", "jacobian": "--jacobian"}
    for key, value in (("duration", duration), ("rate", rate), *extra.items()):
        if value is None or value is False:
            continue
        if key not in accepted:  # an option given but not taken: say so, do not drop it
            raise TawexError(f"scenario {name!r} has no {flags.get(key, key)}")
        kw[key] = value
    return fn(model, **kw)


def _check_run_size(fn: Any, model: Any, duration: float | None, rate: float | None) -> None:
    """Refuse a run whose log would not fit in memory, before any work (the scenario's
    defaults where an option is not given)."""
    from ..checks import check_memory
    from ..exceptions import SimulationError
    from ..simulation.simulator import SimulationConfig

    sig = inspect.signature(fn).parameters
    d = duration if duration is not None else sig["duration"].default
    r = rate if rate is not None else sig["rate"].default
    cfg = SimulationConfig(duration=d, rate=r, controller_rate=r)
    row = 8.0 * (model.model.nq + model.model.nv + 60)
    check_memory("simulation log", row * (cfg.n_steps + 1),
                 f"{cfg.n_steps} steps: shorten --duration or lower --rate", SimulationError)


def _cmd_simulate(args: argparse.Namespace) -> int:
    from ..model import build_model
    from ..scenarios import SCENARIOS

    if args.out:
        check_output_path(args.out, directory=True, what="simulation")
    t0 = time.perf_counter()
    params = params_from_args(args)
    takes_seed = "seed" in inspect.signature(SCENARIOS[args.scenario]).parameters
    seed, note = args.seed, ""
    if seed is None and takes_seed:
        seed = 0
        note = (f"{args.scenario}: seed 0 for the identification recording"
                + (", the tremor and its c_a" if args.random_c_a else
                   " and the tremor" if args.scenario == "tremor" else "")
                + " (set with --seed)")
    model = build_model(params)
    _check_run_size(SCENARIOS[args.scenario], model, args.duration, args.rate)
    if note:
        print(f"tawex: note: {note}", file=sys.stderr)
    res = _run_scenario(args.scenario, model, args.duration, args.rate, args.out,
                        seed=seed, c_a="random" if args.random_c_a else None,
                        quick=args.quick, jacobian=args.jacobian)
    res.setdefault("seconds", time.perf_counter() - t0)
    if args.json:
        dump_json(res)
    else:
        _print_summary(res)
    return 0


def _print_summary(res: dict[str, Any]) -> None:
    """The headline numbers of a scenario in text mode."""
    head = [f"{k} {res[k]}" for k in ("scenario", "preset") if k in res]
    if "c_a" in res:
        head.append(f"c_a {res['c_a']:.4g}")
    if "seed" in res:
        head.append(f"seed {res['seed']}")
    if head:
        print(", ".join(head))
    for key in ("max_closure_residual", "energy_drift_relative", "energy_change_J",
                "max_tracking_error_rad", "simulated_seconds", "duration_s", "seconds"):
        if key in res:
            print(f"{key}: {res[key]:.6g}")
    rows = res.get("controllers") or {}
    cols = [c for c in ("tracking_rmse_rad", "final_error_rad", "tremor_rms_reduction_percent",
                        "switch_on_reduction_percent", "peak_torque_nm", "time_saturated_s")
            if any(c in v for v in rows.values())]
    if rows:
        print(f"{'controller':<20}" + "".join(f"{c:>{len(c) + 2}}" for c in cols))
        for name, v in rows.items():
            print(f"{name:<20}" + "".join(
                f"{v[c]:>{len(c) + 2}.4g}" if isinstance(v.get(c), (int, float))
                else f"{'-':>{len(c) + 2}}"
                for c in cols))
    for k, v in (res.get("findings") or {}).items():
        print(f"finding {k}: {v}")
    for kind, path in (res.get("files") or {}).items():
        print(f"wrote {kind}: {path}")


def _cmd_validate(args: argparse.Namespace) -> int:
    from ..model import build_model
    from ..simulation.mujoco_twin import validate

    if args.out:
        check_output_path(args.out, directory=True, what="validation")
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
