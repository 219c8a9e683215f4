"""``tawex design evaluate|optimise``: one design over a wrist population, and its optimisation.

``evaluate`` prints the per-wrist percentiles of conditioning, reach, clearance, holding torque
and size (``--json`` for everything, ``--per-wrist FILE`` for the arrays). ``optimise`` runs
CMA-ES of the robust score and an NSGA-II Pareto front and writes into ``-o DIR``:
``best.yaml`` (a preset: ``--preset DIR/best.yaml`` works with every command), ``pareto.json``
and ``pareto.png``, ``fig5_best.png`` (Fig. 5-style maps of the paper and the best design, for
``c_a`` = 0 and 1), ``report.json``, and the checkpoints ``checkpoint_cmaes.pkl`` /
``checkpoint_nsga2.pkl`` a rerun with the same options resumes from.
"""

from __future__ import annotations

import argparse
from typing import Any

from ..exceptions import DependencyError, ParameterError
from .common import dump_json, params_from_args, positive_float, positive_int, write_json

__all__ = ["add_parsers", "run_optimise"]

QUICK: dict[str, Any] = {"population": "random:12", "step": 10.0, "budget": 10,
                         "pareto_budget": 8, "pareto_popsize": 4, "popsize": 3}
"""What ``--quick`` changes (unless the option is given explicitly)."""


def _nonneg_int(s: str) -> int:
    try:
        x = int(s)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not an integer: {s!r}") from None
    if x < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0, got {s}")
    return x


def _population_options(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("population and evaluation")
    g.add_argument("--population", default=None, metavar="SPEC",
                   help="random[:N] (Sec. 6.1, default random:200), anatomical[:N], or a "
                        "JSON/YAML file of wrists or a fitted wrist model")
    g.add_argument("--seed", type=_nonneg_int, default=0, help="population seed (default 0)")
    g.add_argument("--step", type=positive_float, default=None,
                   help="envelope grid step [deg] (default 2.5)")
    g.add_argument("--no-collision", action="store_true", help="skip the clearance (coal)")
    g.add_argument("--chunk", type=positive_int, default=10, help="wrists per task (default 10)")
    x = p.add_argument_group("execution")
    x.add_argument("--workers", type=positive_int, default=None,
                   help="worker processes (default: the CPUs of this machine)")
    x.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="run on a dask.distributed scheduler (tcp://host:8786)")
    x.add_argument("--scheduler-timeout", type=positive_float, default=None, metavar="S",
                   help="how long to try reaching --scheduler [s], up to 600 (default 10)")
    x.add_argument("--dask", action="store_true",
                   help="run on a dask LocalCluster of --workers processes")
    c = p.add_argument_group("constraints")
    c.add_argument("--min-clearance", type=positive_float, default=0.002,
                   help="required clearance [m] (default 0.002)")
    c.add_argument("--max-torque", type=positive_float, default=1.2,
                   help="largest holding torque [N m] (default 1.2)")


def add_parsers(subparsers: Any, common: argparse.ArgumentParser) -> None:
    """Register ``design evaluate`` and ``design optimise`` on the ``tawex`` parser."""
    d = subparsers.add_parser("design", help="design evaluation/optimisation over wrists",
                              description=__doc__.split("\n\n")[0])
    sub = d.add_subparsers(dest="design_command", required=True, metavar="ACTION")
    e = sub.add_parser("evaluate", parents=[common], help="one design over a population",
                       description="Conditioning, reach, clearance, holding torque and size of "
                                   "the design --preset/--set over a wrist population.")
    _population_options(e)
    e.add_argument("--json", action="store_true", help="print the summary as JSON")
    e.add_argument("--per-wrist", metavar="FILE", default=None,
                   help="also write the per-wrist arrays as JSON")
    e.set_defaults(func=_cmd_evaluate)
    o = sub.add_parser("optimise", parents=[common], help="CMA-ES and NSGA-II over a population",
                       description="Optimise the design space over a population; writes "
                                   "best.yaml, pareto.json/png, fig5_best.png, report.json.")
    _population_options(o)
    o.add_argument("-o", "--out", required=True, metavar="DIR", help="output directory")
    o.add_argument("--design-space", default=None, metavar="FILE",
                   help="design space YAML (default urdf/design/design_space.yaml)")
    o.add_argument("--budget", type=positive_int, default=None,
                   help="CMA-ES design evaluations (default 60)")
    o.add_argument("--pareto-budget", type=_nonneg_int, default=None,
                   help="NSGA-II design evaluations (default 60; 0 skips the front)")
    o.add_argument("--popsize", type=_nonneg_int, default=None,
                   help="CMA-ES population (default: cma's 4 + 3 ln n)")
    o.add_argument("--pareto-popsize", type=positive_int, default=None,
                   help="NSGA-II population (default 12)")
    o.add_argument("--opt-seed", type=_nonneg_int, default=0, help="optimiser seed (default 0)")
    o.add_argument("--quick", action="store_true",
                   help="12 wrists, 10 deg grid, budgets 10/8 (explicit options win)")
    o.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    o.add_argument("--json", action="store_true", help="print the report as JSON")
    o.set_defaults(func=_cmd_optimise)


# --------------------------------------------------------------------------------------------


def _check_dask(args: argparse.Namespace) -> None:
    if args.scheduler_timeout is not None and args.scheduler is None:
        raise ParameterError("--scheduler-timeout", "applies to --scheduler ADDRESS only")
    if args.scheduler is not None or args.dask:
        try:
            import distributed  # noqa: F401
        except ImportError as exc:
            raise DependencyError("--scheduler/--dask need dask.distributed: pip install "
                                  "'tawex-pin[dask]'") from exc


def _workers(args: argparse.Namespace) -> int:
    from ..design.executors import usable_cpus

    return args.workers or usable_cpus()


def _setup(args: argparse.Namespace, quick: bool = False) -> tuple[Any, Any, Any, Any]:
    """Parameters, population, evaluation settings and constraints (all validated)."""
    from ..design.evaluate import Constraints, EvaluationSettings
    from ..design.populations import population_from_spec

    params = params_from_args(args)
    spec = args.population or (QUICK["population"] if quick else "random:200")
    pop = population_from_spec(spec, seed=args.seed, base=params.wrist)
    step = args.step if args.step is not None else (QUICK["step"] if quick else 2.5)
    evs = EvaluationSettings(step_deg=step, collision=not args.no_collision)
    cons = Constraints(min_clearance=args.min_clearance, max_torque=args.max_torque)
    _check_dask(args)
    return params, pop, evs, cons


def _text_summary(s: dict[str, Any]) -> list[str]:
    pc = s["percentiles"]

    def row(k: str, unit: str, scale: float = 1.0) -> str:
        v = pc[k]
        return (f"  {k:22s} min {v['p0'] * scale:9.4g}  p5 {v['p5'] * scale:9.4g}  "
                f"p50 {v['p50'] * scale:9.4g}  max {v['p100'] * scale:9.4g} {unit}")

    pop = s["population"]
    return [
        f"design {s['design']} over {s['n_wrists']} wrists ({pop['kind']}, seed {pop['seed']}),"
        f" {s['step_deg']:g} deg grid; {s['n_closed']} close at neutral",
        f"  robust score (p5 of envelope-min sigma_min/sigma_max): "
        f"{s['robust_score_p5_sigma_ratio_min']:.4f}",
        row("sigma_ratio_min", ""), row("sigma_ratio_p5", ""), row("gamma_below_share", ""),
        row("kappa1_min", ""), row("reach", ""), row("clearance", "mm", 1e3),
        row("torque_palm_down", "N m"), row("torque_palm_sideways", "N m"),
        f"  size: bar length {s['link_length_m'] * 1e3:.1f} mm, exo mass "
        f"{s['exo_mass_kg'] * 1e3:.1f} g",
        f"  shares: full reach {s['share_full_reach']:.3f}, clearance ok "
        f"{s['share_clearance_ok']:.3f}, torque <= {s['constraints']['max_torque']:g} N m "
        f"{s['share_torque_ok']:.3f}, <= actuator limit "
        f"{s['share_torque_within_actuator_limit']:.3f}",
        f"  feasible for every wrist: {s['feasible']}  (violations {s['violations']})",
    ]


def _cmd_evaluate(args: argparse.Namespace) -> int:
    from ..design.evaluate import evaluate_design
    from ..design.executors import executor_for

    params, pop, evs, cons = _setup(args)
    with executor_for(_workers(args), args.scheduler, args.dask,
                      args.scheduler_timeout or 10.0) as ex:
        ev = evaluate_design(params, pop, evs, ex, chunk_size=args.chunk)
    s = ev.summary(cons)
    if args.per_wrist:
        write_json(args.per_wrist, {"indices": ev.indices, **ev.arrays})
        s["per_wrist"] = args.per_wrist
    if args.json:
        dump_json(s)
    else:
        print("\n".join(_text_summary(s)))
    return 0


def run_optimise(args: argparse.Namespace) -> dict[str, Any]:
    """The work of ``design optimise``; returns the report."""
    from ..design.executors import executor_for
    from ..design.optimise import OptimiseSettings
    from ..design.report import optimise_and_report
    from ..design.space import load_design_space

    quick = bool(args.quick)
    params, pop, evs, cons = _setup(args, quick)
    space = load_design_space(args.design_space)
    space.validate_on(params)

    def pick(name: str, default: int) -> int:
        v = getattr(args, name)
        return v if v is not None else (QUICK[name] if quick and name in QUICK else default)

    st = OptimiseSettings(budget=pick("budget", 60), pareto_budget=pick("pareto_budget", 60),
                          seed=args.opt_seed, popsize=pick("popsize", 0),
                          pareto_popsize=pick("pareto_popsize", 12))
    with executor_for(_workers(args), args.scheduler, args.dask,
                      args.scheduler_timeout or 10.0) as ex:
        return optimise_and_report(params, space, pop, evs, cons, st, ex, args.chunk,
                                   args.out, not args.no_progress)


def _cmd_optimise(args: argparse.Namespace) -> int:
    report = run_optimise(args)
    if args.json:
        dump_json(report)
        return 0
    c = report["cmaes"]
    print("start (preset) design:")
    print("\n".join(_text_summary(c["start"])))
    print("best design:")
    print("\n".join(_text_summary(c["best"])))
    print("  x = " + ", ".join(f"{k}={v:.4g}" for k, v in c["best_x"].items()))
    print(f"CMA-ES: {c['evaluations']} evaluations ({c['stop']}); Pareto front: "
          f"{report['pareto']['n_front']} designs")
    for k, v in report["files"].items():
        print(f"{k}: {v}")
    return 0
