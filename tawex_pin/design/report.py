"""The outputs of a design optimisation: best preset, Pareto front, Fig. 5-style maps, report.

:func:`optimise_and_report` runs CMA-ES (:func:`~.optimise.cmaes_optimise`) and NSGA-II
(:func:`~.optimise.nsga2_pareto`) with checkpoints in ``out_dir`` and writes

* ``best.yaml``: the best design as a preset (``--preset DIR/best.yaml`` loads it);
* ``pareto.json`` / ``pareto.png``: the feasible non-dominated designs (robust score against
  total bar length and holding torque) among every design evaluated by either optimiser;
* ``fig5_best.png``: Fig. 5-style maps of the preset and the best design for ``c_a`` = 0, 1;
* ``report.json``: settings, the start and best evaluations, the CMA-ES history.

Every file is written atomically.
"""

from __future__ import annotations

import dataclasses
from concurrent.futures import Executor
from pathlib import Path
from typing import Any

import yaml

from ..description.params import Params
from ..fileio import atomic_path, ensure_dir, jsonable, write_json
from .evaluate import Constraints, EvaluationSettings
from .optimise import (
    OptimiseSettings,
    cmaes_optimise,
    design_loss,
    nsga2_pareto,
    pareto_front,
)
from .populations import Population
from .space import DesignSpace

__all__ = ["fig5_best", "optimise_and_report", "plot_pareto", "write_preset"]


def write_preset(params: Params, path: Path, note: str) -> Path:
    """Write a parameter set as a preset YAML (loadable with ``--preset PATH``), atomically.

    Raises:
        OutputError: the file cannot be written.
    """
    text = f"# {note}\n" + yaml.safe_dump(jsonable(params.to_dict()), sort_keys=False)
    with atomic_path(path) as tmp:
        tmp.write_text(text)
    return path


def plot_pareto(front: list[dict[str, Any]], evaluated: list[dict[str, Any]], path: Path,
                start: dict[str, Any] | None) -> Path:
    """Robust score against bar length and against torque; the front coloured by torque."""
    from ..plotting import pyplot, save_figure

    plt = pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.2), constrained_layout=True)
    feas = [e for e in evaluated if e["feasible"]]
    infeas = [e for e in evaluated if not e["feasible"] and e["score"] > -50]
    for ax, key, label in ((axes[0], "link_length_m", "total bar length [mm]"),
                           (axes[1], "max_torque_nm", "max holding torque [N m]")):
        scale = 1e3 if key == "link_length_m" else 1.0
        if infeas and key == "max_torque_nm":
            infeas = [e for e in infeas if e[key] > 0]
        if infeas:
            ax.scatter([e[key] * scale for e in infeas], [e["score"] for e in infeas], s=10,
                       c="0.8", label="infeasible")
        if feas:
            ax.scatter([e[key] * scale for e in feas], [e["score"] for e in feas], s=14,
                       c="0.45", label="feasible")
        if front:
            sc = ax.scatter([e[key] * scale for e in front], [e["score"] for e in front], s=36,
                            c=[e["max_torque_nm"] for e in front], cmap="viridis",
                            edgecolors="k", label="Pareto front")
            if key == "link_length_m":
                fig.colorbar(sc, ax=ax, label="max torque [N m]")
        if start is not None:
            ax.scatter([start[key] * scale], [start["score"]], marker="*", s=140, c="red",
                       label="start (preset) design")
        if key == "max_torque_nm":
            ax.set_xscale("log")
        ax.set_xlabel(label)
        ax.set_ylabel("p5 over wrists of envelope-min $\\sigma_{min}/\\sigma_{max}$")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.suptitle("Pareto front over the NSGA-II and CMA-ES evaluations: conditioning vs size "
                 "and holding torque", fontsize=10)
    return save_figure(fig, path)


def fig5_best(start: Params, best: Params, path: Path, step: float) -> Path:
    """Fig. 5-style maps (``γ`` of ``J_eps_u``) of the start and best designs, ``c_a`` = 0, 1."""
    from ..kinematics.workspace import workspace_map
    from ..kinematics.workspace_plots import plot_fig5

    maps = {}
    for label, p in (("start", start), ("best", best)):
        for c in (0.0, 1.0):
            maps[f"{label}, c_a={c:g}"] = workspace_map(p.with_overrides({"wrist.c_a": c}),
                                                        step)
    return plot_fig5(maps, path)


def _cma_records(history: list[dict[str, Any]], cons: Constraints, ceiling: float
                 ) -> list[dict[str, Any]]:
    """CMA-ES evaluations in the NSGA-II record layout (feasibility of the Pareto problem)."""
    out = []
    for h in history:
        if "error" in h:
            continue
        feasible = (h["min_reach"] >= cons.min_reach and h["min_clearance_m"] >= cons.min_clearance
                    and h["max_torque_nm"] <= ceiling)
        out.append({"source": "cmaes", "generation": h["generation"], "x": h["x"],
                    "score": h["score"], "link_length_m": h["link_length_m"],
                    "max_torque_nm": h["max_torque_nm"], "feasible": bool(feasible)})
    return out


def optimise_and_report(params: Params, space: DesignSpace, population: Population,
                        evs: EvaluationSettings, cons: Constraints, st: OptimiseSettings,
                        executor: Executor | str | None, chunk_size: int, out_dir: str | Path,
                        progress: bool = True) -> dict[str, Any]:
    """Run both optimisers (resuming from ``out_dir``'s checkpoints) and write the outputs.

    Raises:
        DependencyError: cma, pymoo or matplotlib missing (checked before the work).
        ParameterError: a design space that does not fit ``params``, a foreign checkpoint.
        OutputError: ``out_dir`` cannot be written.
    """
    from ..plotting import pyplot
    from .optimise import _import

    space.validate_on(params)
    _import("cma")
    if st.pareto_budget:
        _import("pymoo")
    pyplot()  # matplotlib present? (fail before the work)
    out = ensure_dir(out_dir)
    cres = cmaes_optimise(params, space, population, evs, cons, st, executor, chunk_size,
                          out / "checkpoint_cmaes.pkl", progress)
    pres = nsga2_pareto(params, space, population, evs, cons, st, executor, chunk_size,
                        out / "checkpoint_nsga2.pkl", progress)
    best = space.apply(params, cres.x_best, name="best")
    best_summary = {**cres.best.summary(cons), "design": "best"}
    start_summary = {**cres.start.summary(cons), "design": f"start ({params.name})"}
    files = {"best": str(write_preset(
        best, out / "best.yaml",
        f"tawex design optimise: best design ({space.name}) of CMA-ES over "
        f"{population.describe()} at {evs.step_deg:g} deg; robust score "
        f"{cres.best.robust_score:.4f} (start {cres.start.robust_score:.4f}); feasible "
        f"{best_summary['feasible']}. Load with --preset PATH."))}
    _, start_rec = design_loss(cres.start, cons)
    pool = pres.evaluated + _cma_records(cres.history, cons, float(params.exo.torque_limit))
    front = pareto_front(pool)
    files["pareto_json"] = str(write_json(out / "pareto.json", {
        "objectives": ["score (max)", "link_length_m (min)", "max_torque_nm (min)"],
        "constraints": "full reach, clearance >= min_clearance, torque <= actuator limit",
        "keys": space.keys, "front": front, "evaluated": pool,
        "nsga2_generations": pres.generations}))
    files["pareto_png"] = str(plot_pareto(front, pool, out / "pareto.png", start_rec))
    files["fig5_best"] = str(fig5_best(params, best, out / "fig5_best.png",
                                       max(evs.step_deg, 2.0)))
    files["report"] = str(out / "report.json")
    report = {
        "preset": params.name, "design_space": space.to_dict(),
        "population": population.describe(), "settings": dataclasses.asdict(evs),
        "constraints": dataclasses.asdict(cons), "optimiser": dataclasses.asdict(st),
        "cmaes": {"best_x": dict(zip(space.keys, cres.x_best.tolist(), strict=True)),
                  "evaluations": cres.evaluations, "stop": cres.stop,
                  "best": best_summary, "start": start_summary, "history": cres.history},
        "pareto": {"n_front": len(front), "n_front_nsga2_only": len(pres.front),
                   "generations": pres.generations, "n_evaluated": len(pool)},
        "ratio_best_to_start": (cres.best.robust_score / cres.start.robust_score
                                if cres.start.robust_score > 0 else None),
        "files": files,
    }
    write_json(out / "report.json", report)
    return report
