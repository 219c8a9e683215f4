"""Design optimisation over a wrist population: CMA-ES of a robust scalar, NSGA-II Pareto front.

* **CMA-ES** (``cma``) in the unit cube of the design space maximises the robust score, the 5th
  percentile over the wrists of the envelope-minimum ``σ_min/σ_max`` of ``J_eps_u`` (Eq. 34),
  subject to :class:`~.evaluate.Constraints` for every wrist (full reach, clearance >= 2 mm,
  holding torque <= 1.2 N m). Loss: ``-score`` for a feasible design, ``1 + Σ log(1 + v_k)``
  over the normalised violations ``v_k`` of the worst wrist otherwise (the logarithm keeps a
  near-singular design's huge torque from drowning the other constraints), so every feasible
  design beats every infeasible one. The first evaluation is the start point (the base
  preset's values).
* **NSGA-II** (``pymoo``) gives the Pareto front of (maximise) the robust score against (minimise)
  the total bar length and the largest holding torque, with full reach and clearance as
  constraints and the actuators' peak torque as the torque ceiling.

Both are seeded (CMA-ES: ``cma``'s ``seed`` option, derived from the user seed through
``numpy.random.SeedSequence`` because ``cma`` treats 0 as "random"; NSGA-II: pymoo's seed), write
a checkpoint (pickle, atomically) after every generation and resume from it: a resumed run
gives the same designs as an uninterrupted one. The checkpoint records what the problem was
(design space, population, settings, constraints, seed) and refuses another one.
A ``tqdm`` bar on stderr counts the wrist evaluations.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import pickle
import sys
from concurrent.futures import Executor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..description.params import Params
from ..exceptions import DataError, DependencyError, ParameterError
from ..fileio import atomic_path
from ..identification.data import wrist_to_dict
from .evaluate import Constraints, DesignEvaluation, EvaluationSettings, evaluate_designs
from .populations import Population
from .space import DesignSpace

__all__ = [
    "CmaResult",
    "OptimiseSettings",
    "ParetoResult",
    "cmaes_optimise",
    "design_loss",
    "nsga2_pareto",
    "pareto_front",
]

INFEASIBLE_BASE = 1.0
"""Loss floor of an infeasible design (a feasible loss is ``-score`` in [-1, 0])."""
INVALID_LOSS = 100.0
"""Loss of a design point whose parameters are invalid (e.g. a non-physical mass)."""


def _import(name: str) -> Any:
    import importlib

    try:
        return importlib.import_module(name)
    except ImportError as exc:
        raise DependencyError(f"design optimisation needs {name}: pip install "
                              "'tawex-pin[design]'") from exc


@dataclass(frozen=True)
class OptimiseSettings:
    """Budgets and seeds of the optimisers."""

    budget: int = 60
    """CMA-ES design evaluations (the start point included)."""
    pareto_budget: int = 60
    """NSGA-II design evaluations (0: no Pareto front)."""
    seed: int = 0
    """Seed of both optimisers."""
    sigma0: float = 0.25
    """CMA-ES initial step in the unit cube."""
    popsize: int = 0
    """CMA-ES population (0: ``cma``'s default ``4 + 3 ln n``)."""
    pareto_popsize: int = 12
    """NSGA-II population."""

    def __post_init__(self) -> None:
        for nm, lo in (("budget", 2), ("pareto_budget", 0), ("seed", 0), ("popsize", 0),
                       ("pareto_popsize", 4)):
            v = getattr(self, nm)
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < lo:
                raise ParameterError(nm, f"must be an integer >= {lo}, got {v!r}")
        if self.popsize == 1:
            raise ParameterError("popsize", "must be 0 (default) or >= 2")
        if not (math.isfinite(self.sigma0) and 0 < self.sigma0 <= 1):
            raise ParameterError("sigma0", f"must lie in (0, 1], got {self.sigma0}")
        if 0 < self.pareto_budget < 2 * self.pareto_popsize:
            raise ParameterError("pareto_budget", f"{self.pareto_budget} is less than two "
                                 f"generations of {self.pareto_popsize}")


def design_loss(ev: DesignEvaluation, constraints: Constraints) -> tuple[float, dict[str, Any]]:
    """CMA-ES loss of one evaluated design and its record (score, violations, feasible)."""
    viol = constraints.violations(ev)
    feasible = not any(v > 0 for v in viol.values())
    score = ev.robust_score
    loss = -score if feasible else INFEASIBLE_BASE + float(sum(math.log1p(v)
                                                                for v in viol.values()))
    return loss, {"score": score, "feasible": feasible, "violations": viol,
                  "link_length_m": ev.link_length, "exo_mass_kg": ev.exo_mass,
                  "max_torque_nm": float(np.max(ev.arrays["torque"])),
                  "min_clearance_m": float(np.min(ev.arrays["clearance"])),
                  "min_reach": float(np.min(ev.arrays["reach"]))}


def _fingerprint(kind: str, space: DesignSpace, population: Population, base: Params,
                 evs: EvaluationSettings, cons: Constraints, st: OptimiseSettings) -> str:
    doc = {"kind": kind, "space": space.to_dict(), "population": population.describe(),
           "wrists": [wrist_to_dict(w) for w in population.wrists],
           "base": base.to_dict(), "settings": dataclasses.asdict(evs),
           "constraints": dataclasses.asdict(cons), "seed": st.seed, "sigma0": st.sigma0,
           "popsize": st.popsize if kind == "cmaes" else st.pareto_popsize}
    return hashlib.sha256(json.dumps(doc, sort_keys=True, default=str).encode()).hexdigest()


def _save_checkpoint(path: Path, state: dict[str, Any]) -> None:
    with atomic_path(path) as tmp:
        tmp.write_bytes(pickle.dumps(state))


def _load_checkpoint(path: Path, key: str) -> dict[str, Any] | None:
    if not path.is_file():
        return None
    try:
        state = pickle.loads(path.read_bytes())
    except Exception as exc:  # a truncated or foreign pickle
        raise DataError(f"{path}: not a design checkpoint: {exc}") from exc
    if not isinstance(state, dict) or state.get("key") != key:
        raise ParameterError("checkpoint", f"{path} was written for another problem (design "
                                           "space, population, settings or seed differ); "
                                           "remove it or choose another output directory")
    return state


class _Evaluator:
    """Evaluates batches of unit-cube points; counts wrists on a tqdm bar."""

    def __init__(self, base: Params, space: DesignSpace, population: Population,
                 evs: EvaluationSettings, executor: Executor | str | None, chunk_size: int,
                 bar: Any) -> None:
        self.base, self.space, self.population = base, space, population
        self.evs, self.executor, self.chunk_size, self.bar = evs, executor, chunk_size, bar

    def __call__(self, U: np.ndarray) -> list[DesignEvaluation | str]:
        designs: list[Params] = []
        slots: list[int | str] = []
        for u in U:
            x = self.space.from_unit(u)
            try:
                designs.append(self.space.apply(self.base, x, name="candidate"))
                slots.append(len(designs) - 1)
            except ParameterError as exc:
                slots.append(str(exc))
                if self.bar is not None:
                    self.bar.update(self.population.size)
        evs = evaluate_designs(designs, self.population, self.evs, self.executor,
                               self.chunk_size, progress=self.bar.update if self.bar else None
                               ) if designs else []
        return [evs[s] if isinstance(s, int) else s for s in slots]


def _bar(total: int, desc: str, enabled: bool) -> Any:
    if not enabled:
        return None
    from tqdm import tqdm

    return tqdm(total=total, desc=desc, unit="wrist", file=sys.stderr, dynamic_ncols=True)


@dataclass(frozen=True, eq=False)
class CmaResult:
    """Outcome of :func:`cmaes_optimise`."""

    x_best: np.ndarray
    """Best design [SI] (the best feasible one; the least-loss one if none is feasible)."""
    best: DesignEvaluation = field(repr=False)
    """Its evaluation."""
    start: DesignEvaluation = field(repr=False)
    """Evaluation of the start point (the base preset's values)."""
    history: list[dict[str, Any]]
    """Per evaluation: generation, x, loss, score, feasibility, violations."""
    evaluations: int
    """Design evaluations made (over all runs of a resumed optimisation)."""
    stop: str
    """Why it stopped."""


def cmaes_optimise(base: Params, space: DesignSpace, population: Population,
                   evs: EvaluationSettings | None = None, constraints: Constraints | None = None,
                   settings: OptimiseSettings | None = None,
                   executor: Executor | str | None = "process", chunk_size: int = 10,
                   checkpoint: str | Path | None = None, progress: bool = True) -> CmaResult:
    """CMA-ES of the robust score (see the module docstring).

    Raises:
        DependencyError: ``cma`` not installed.
        ParameterError: invalid settings, a design space that does not fit ``base``, or a
            checkpoint of another problem.
    """
    cma = _import("cma")
    evs = evs or EvaluationSettings()
    cons = constraints or Constraints()
    st = settings or OptimiseSettings()
    space.validate_on(base)
    key = _fingerprint("cmaes", space, population, base, evs, cons, st)
    ck = Path(checkpoint) if checkpoint is not None else None
    state = _load_checkpoint(ck, key) if ck is not None else None
    x0 = space.to_unit(space.initial(base))
    bar = _bar(st.budget * population.size, "CMA-ES", progress)
    run = _Evaluator(base, space, population, evs, executor, chunk_size, bar)
    try:
        if state is None:
            cma_seed = int(np.random.SeedSequence(st.seed).generate_state(1)[0] % (2**31 - 2)) + 1
            opts = {"seed": cma_seed, "bounds": [0.0, 1.0], "verbose": -9,
                    "tolfun": 1e-6, "tolx": 1e-4}
            if st.popsize:
                opts["popsize"] = st.popsize
            es = cma.CMAEvolutionStrategy(x0, st.sigma0, opts)
            (ev0,) = run(x0[None])
            assert not isinstance(ev0, str)
            loss0, rec0 = design_loss(ev0, cons)
            rng_state = np.random.get_state()  # noqa: NPY002 (cma draws from it)
            state = {"key": key, "es": es, "rng": rng_state, "generation": 0,
                     "history": [{"generation": 0, "x": space.from_unit(x0).tolist(),
                                  "loss": loss0, **rec0}],
                     "best": (loss0, space.from_unit(x0), ev0), "start": ev0}
            if ck is not None:
                _save_checkpoint(ck, state)
        elif bar is not None:
            bar.update(min(len(state["history"]), st.budget) * population.size)
        es = state["es"]
        np.random.set_state(state["rng"])  # noqa: NPY002 (cma draws from it)
        stop = "budget"
        while len(state["history"]) + es.popsize <= st.budget:
            if es.stop():
                stop = "converged: " + ", ".join(sorted(es.stop()))
                break
            U = np.asarray(es.ask())
            results = run(U)
            losses = []
            gen = state["generation"] + 1
            for u, ev in zip(U, results, strict=True):
                x = space.from_unit(u)
                if isinstance(ev, str):
                    loss, rec = INVALID_LOSS, {"error": ev, "feasible": False}
                else:
                    loss, rec = design_loss(ev, cons)
                    if loss < state["best"][0]:
                        state["best"] = (loss, x, ev)
                losses.append(loss)
                state["history"].append({"generation": gen, "x": x.tolist(), "loss": loss,
                                         **rec})
            es.tell(list(U), losses)
            state["generation"] = gen
            state["rng"] = np.random.get_state()  # noqa: NPY002 (cma draws from it)
            if ck is not None:
                _save_checkpoint(ck, state)
    finally:
        if bar is not None:
            bar.close()
    loss, x, ev = state["best"]
    return CmaResult(x_best=np.asarray(x), best=ev, start=state["start"],
                     history=state["history"], evaluations=len(state["history"]), stop=stop)


@dataclass(frozen=True, eq=False)
class ParetoResult:
    """Outcome of :func:`nsga2_pareto`."""

    front: list[dict[str, Any]]
    """Feasible non-dominated designs: x [SI], score, link length [m], torque [N m]."""
    evaluated: list[dict[str, Any]]
    """Every evaluated design with its objectives and constraint values."""
    generations: int
    """Generations run."""


def _pareto_objectives(ev: DesignEvaluation | str, cons: Constraints, torque_ceiling: float
                       ) -> tuple[list[float], list[float]]:
    if isinstance(ev, str):
        return [INVALID_LOSS] * 3, [INVALID_LOSS] * 3
    a = ev.arrays
    big = 1e3

    def fin(v: float) -> float:
        return float(min(max(v, -big), big))

    F = [-ev.robust_score, ev.link_length, fin(float(np.max(a["torque"])))]
    G = [cons.min_reach - float(np.min(a["reach"])),
         fin((cons.min_clearance - float(np.min(a["clearance"]))) / cons.min_clearance)
         if ev.settings.collision else -1.0,
         fin(float(np.max(a["torque"])) - torque_ceiling)]
    return F, G


def nsga2_pareto(base: Params, space: DesignSpace, population: Population,
                 evs: EvaluationSettings | None = None, constraints: Constraints | None = None,
                 settings: OptimiseSettings | None = None,
                 executor: Executor | str | None = "process", chunk_size: int = 10,
                 checkpoint: str | Path | None = None, progress: bool = True) -> ParetoResult:
    """NSGA-II Pareto front: robust score vs total bar length vs holding torque.

    Constraints (every wrist): full reach, clearance >= ``constraints.min_clearance``, torque
    below the actuators' peak torque ``base.exo.torque_limit``.

    Raises:
        DependencyError: ``pymoo`` not installed.
        ParameterError: invalid settings or a checkpoint of another problem.
    """
    _import("pymoo")
    from pymoo.algorithms.moo.nsga2 import NSGA2
    from pymoo.core.evaluator import Evaluator
    from pymoo.core.problem import Problem
    from pymoo.problems.static import StaticProblem

    evs = evs or EvaluationSettings()
    cons = constraints or Constraints()
    st = settings or OptimiseSettings()
    if st.pareto_budget == 0:
        return ParetoResult(front=[], evaluated=[], generations=0)
    space.validate_on(base)
    key = _fingerprint("nsga2", space, population, base, evs, cons, st)
    ck = Path(checkpoint) if checkpoint is not None else None
    state = _load_checkpoint(ck, key) if ck is not None else None
    n_gen = st.pareto_budget // st.pareto_popsize
    ceiling = float(base.exo.torque_limit)
    problem = Problem(n_var=space.dim, n_obj=3, n_ieq_constr=3, xl=0.0, xu=1.0)
    if state is None:
        algo = NSGA2(pop_size=st.pareto_popsize)
        algo.setup(problem, termination=("n_gen", n_gen), seed=st.seed, verbose=False)
        state = {"key": key, "algo": algo, "evaluated": [], "generation": 0}
    algo = state["algo"]
    bar = _bar(n_gen * st.pareto_popsize * population.size, "NSGA-II", progress)
    if bar is not None:
        bar.update(len(state["evaluated"]) * population.size)
    run = _Evaluator(base, space, population, evs, executor, chunk_size, bar)
    try:
        while algo.has_next():
            pop = algo.ask()
            U = pop.get("X")
            results = run(U)
            FG = [_pareto_objectives(ev, cons, ceiling) for ev in results]
            F = np.array([f for f, _ in FG])
            G = np.array([g for _, g in FG])
            Evaluator().eval(StaticProblem(problem, F=F, G=G), pop)
            algo.tell(infills=pop)
            state["generation"] += 1
            for u, (f, g) in zip(U, FG, strict=True):
                state["evaluated"].append({"generation": state["generation"],
                                           "x": space.from_unit(u).tolist(),
                                           "score": -f[0], "link_length_m": f[1],
                                           "max_torque_nm": f[2], "constraints": g,
                                           "feasible": bool(np.all(np.asarray(g) <= 0))})
            if ck is not None:
                _save_checkpoint(ck, state)
    finally:
        if bar is not None:
            bar.close()
    return ParetoResult(front=pareto_front(state["evaluated"]), evaluated=state["evaluated"],
                        generations=state["generation"])


def pareto_front(evaluated: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Feasible non-dominated designs (maximise score, minimise length and torque)."""
    feas = [e for e in evaluated if e["feasible"]]
    out: list[dict[str, Any]] = []
    for e in feas:
        fe = np.array([-e["score"], e["link_length_m"], e["max_torque_nm"]])
        dominated = False
        for o in feas:
            fo = np.array([-o["score"], o["link_length_m"], o["max_torque_nm"]])
            if np.all(fo <= fe) and np.any(fo < fe):
                dominated = True
                break
        if not dominated and all(e["x"] != f["x"] for f in out):
            out.append(e)
    return sorted(out, key=lambda e: -e["score"])
