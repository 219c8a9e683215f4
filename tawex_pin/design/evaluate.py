"""Evaluation of one design over a population of wrists (issue 12), per wrist and as percentiles.

For each wrist, on the grid points of the circumduction envelope (Sec. 4.1:
``(FE/65°)² + (RUD/r)² <= 1``, r = 25° radial, 40° ulnar; grid over its bounding box):

* **reach**: share of the envelope points where the closure (Eq. 3) exists, is regular and
  within the joint limits;
* **conditioning** of ``J_eps_u`` (Eq. 28, 34) on the reached points: the minimum and the 5th
  percentile of ``σ_min/σ_max``, the share with ``γ < 0.5``, the minimum ``|κ_1|``;
* **clearance**: the smallest signed distance between exoskeleton and skin primitives
  (:mod:`.collision`, coal) over the reached points;
* **holding torque**: the largest ``|u_e|`` of either actuator holding the hand against gravity
  (:mod:`.torque`) over the reached points, for each forearm orientation;

and per design the **size**: total bar length ``Σ|d_i|`` and exoskeleton mass.

A wrist whose neutral pose cannot be closed gets the worst values explicitly (reach 0,
conditioning 0, clearance ``-inf``, torque ``+inf``; ``closed`` False). Percentiles over the
wrists use ``numpy.percentile(..., method="inverted_cdf")``: always one wrist's value (the 5th
percentile of 200 wrists is the 10th smallest), defined with infinite values too.

The closures of all wrists of a chunk come from one function, :func:`closure_grids`: one
batched closed-form call for the wrists of a design (the same grids, bitwise, as the per-wrist
:func:`~tawex_pin.kinematics.solve_closure_grid`; a test compares them).

Population evaluation runs in chunks of wrists on any ``concurrent.futures.Executor``
(:mod:`.executors`); chunks are fixed by ``chunk_size`` alone and every wrist is computed on
its own, so the arrays are bitwise identical whichever executor runs them.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Sequence
from concurrent.futures import Executor
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..description.collision import (
    EXO_BODIES,
    HUMAN_BODIES,
    CollisionShape,
    collision_shapes,
)
from ..description.params import InertiaParams, Params, WristParams
from ..exceptions import ClosureError, ParameterError
from ..kinematics.closure import (
    ClosureGrid,
    closed_form_grids,
    resolve_closure_method,
)
from ..kinematics.continuation import newton_grids
from ..kinematics.workspace import GAMMA_POOR, envelope_radius, jacobian_metrics
from .collision import body_placements, min_clearance
from .populations import Population
from .space import exo_mass, link_length
from .torque import (
    ORIENTATIONS,
    gravity_vector,
    holding_statics,
    pose_kinematics,
    torques_for,
)

__all__ = [
    "PERCENTILES",
    "PER_WRIST_FIELDS",
    "Constraints",
    "DesignEvaluation",
    "EvaluationSettings",
    "closure_grids",
    "evaluate_design",
    "evaluate_designs",
    "evaluate_wrists",
    "region_metrics",
    "warm_up",
]

PERCENTILES = (0, 5, 50, 95, 100)
"""Percentiles reported over the wrists."""

#: Per-wrist result arrays and their meaning (units in brackets).
PER_WRIST_FIELDS: dict[str, str] = {
    "closed": "the neutral pose closes [bool]",
    "reach": "share of envelope points with a closure within the joint limits [-]",
    "sigma_ratio_min": "min sigma_min/sigma_max of J_eps_u in the envelope [-]",
    "sigma_ratio_p5": "5th percentile of sigma_min/sigma_max over the envelope points [-]",
    "gamma_below_share": "share of reached envelope points with gamma < 0.5 (Eq. 34) [-]",
    "kappa1_min": "min |kappa_1| in the envelope [-]",
    "clearance": "smallest exoskeleton-skin distance over the envelope [m]",
    "torque_palm_down": "max |u_e| holding against gravity, palm down [N m]",
    "torque_palm_sideways": "max |u_e| holding against gravity, palm sideways [N m]",
    "torque": "max of the two orientations [N m]",
}


@dataclass(frozen=True)
class EvaluationSettings:
    """How a design is evaluated on each wrist."""

    step_deg: float = 2.5
    """Grid step over the envelope's bounding box [deg]."""
    orientations: tuple[str, ...] = tuple(ORIENTATIONS)
    """Forearm orientations of the holding torque (:data:`~.torque.ORIENTATIONS`)."""
    collision: bool = True
    """Compute the clearance (the costliest part after the closures)."""

    def __post_init__(self) -> None:
        s = self.step_deg
        if isinstance(s, bool) or not (isinstance(s, (int, float)) and math.isfinite(s)
                                       and 0.1 <= s <= 20.0):
            raise ParameterError("step_deg", f"grid step must lie in [0.1, 20] deg, got {s!r}")
        object.__setattr__(self, "step_deg", float(s))
        bad = [o for o in self.orientations if o not in ORIENTATIONS]
        if bad or not self.orientations:
            raise ParameterError("orientations", f"unknown or empty {list(self.orientations)} "
                                                 f"(use {list(ORIENTATIONS)})")

    def grid(self) -> tuple[np.ndarray, np.ndarray]:
        """``(rud, fe)`` [rad]: RUD -40..25 deg and FE -65..65 deg (the envelope's box)."""
        def axis(lo: float, hi: float) -> np.ndarray:
            n = math.floor((hi - lo) / self.step_deg + 1e-9)
            return np.radians(lo + self.step_deg * np.arange(n + 1))

        return axis(-40.0, 25.0), axis(-65.0, 65.0)


@dataclass(frozen=True)
class Constraints:
    """Feasibility limits of a design over a population (every wrist must meet them)."""

    min_reach: float = 1.0
    """Required reach [-]."""
    min_clearance: float = 0.002
    """Required clearance [m]."""
    max_torque: float = 1.2
    """Largest holding torque allowed [N m]."""

    def violations(self, ev: DesignEvaluation) -> dict[str, float]:
        """Non-negative normalised violations (0: met) of the worst wrist."""
        a = ev.arrays
        out = {"reach": max(0.0, self.min_reach - float(np.min(a["reach"])))}
        clr = float(np.min(a["clearance"])) if ev.settings.collision else math.inf
        if clr == -math.inf:
            out["clearance"] = 10.0
        elif clr == math.inf:
            out["clearance"] = 0.0
        else:
            out["clearance"] = max(0.0, (self.min_clearance - clr) / self.min_clearance)
        tq = float(np.max(a["torque"]))
        out["torque"] = max(0.0, (tq - self.max_torque) / self.max_torque) \
            if math.isfinite(tq) else 10.0
        return out


def closure_grids(params_list: Sequence[Params], rud: np.ndarray, fe: np.ndarray
                  ) -> list[ClosureGrid | ClosureError]:
    """Closure grids of several parameter sets on one grid (the single switch point).

    The same grids as one :func:`~tawex_pin.kinematics.solve_closure_grid` per parameter set
    (bitwise: a test compares them), but the members that share one exoskeleton with the
    closed-form structure (the wrists of one design) are solved together by one
    :func:`~tawex_pin.kinematics.closed_form.closure_batch` call; the others (Newton
    continuation) together by one :func:`~tawex_pin.kinematics.continuation.newton_grids`
    call. A set whose grid has no closing point gives its
    :class:`~tawex_pin.exceptions.ClosureError` in its place (the one ``solve_closure_grid``
    raises).
    """
    out: list[ClosureGrid | ClosureError | None] = [None] * len(params_list)
    groups: dict[int, list[int]] = {}
    for k, p in enumerate(params_list):
        if resolve_closure_method(p, "auto") == "closed_form":
            groups.setdefault(id(p.exo), []).append(k)
    for ks in groups.values():
        for k, g in zip(ks, closed_form_grids([params_list[k] for k in ks], rud, fe),
                        strict=True):
            out[k] = g if np.any(g.valid) else ClosureError(
                "no point of the grid closes (closed form): the exoskeleton cannot reach the "
                "hand IMU with these parameters", residual=float(np.min(g.residual)),
                reason="unreachable")
    rest = [k for k in range(len(params_list)) if out[k] is None]
    if rest:  # outside the structure: one population Newton continuation (bitwise the same)
        for k, r in zip(rest, newton_grids([params_list[k] for k in rest], rud, fe),
                        strict=True):
            out[k] = r
    return [g for g in out if g is not None]


def _worst(settings: EvaluationSettings) -> dict[str, Any]:
    r = {"closed": False, "reach": 0.0, "sigma_ratio_min": 0.0, "sigma_ratio_p5": 0.0,
         "gamma_below_share": 1.0, "kappa1_min": 0.0, "clearance": -math.inf,
         "torque": math.inf}
    for o in ORIENTATIONS:
        r[f"torque_{o}"] = math.inf if o in settings.orientations else 0.0
    return r


def _wrist_result(p: Params, grid: ClosureGrid | ClosureError, settings: EvaluationSettings,
                  exo_shapes: dict[str, list[CollisionShape]] | None = None) -> dict[str, Any]:
    if isinstance(grid, ClosureError):
        return _worst(settings)
    RUD, FE = np.meshgrid(grid.rud, grid.fe)
    return region_metrics(p, grid, envelope_radius(RUD, FE) <= 1.0, settings, exo_shapes)


def region_metrics(p: Params, grid: ClosureGrid, region: np.ndarray,
                   settings: EvaluationSettings,
                   exo_shapes: dict[str, list[CollisionShape]] | None = None) -> dict[str, Any]:
    """The per-wrist measures of a design over the grid points of ``region`` (the Sec. 4.1
    envelope for a population; a patient's own envelope in :mod:`tawex_pin.scenarios.patient`).

    Args:
        p: Parameters (design with the wrist).
        grid: Closure grid of ``p``.
        region: Boolean mask of the grid (shape of ``grid.valid``).
        settings: Evaluation settings (collision, orientations).
        exo_shapes: ``collision_shapes(p, EXO_BODIES)``, if already built (they depend on the
            design only, so one set serves every wrist of a design).

    Returns:
        :data:`PER_WRIST_FIELDS`: reach (share of the region that closes), conditioning,
        clearance and holding torque over the closed points of the region; the explicit worst
        values when none closes.
    """
    RUD, FE = np.meshgrid(grid.rud, grid.fe)
    ok = region & grid.valid
    n_region = int(region.sum())
    if not np.any(ok):
        return {**_worst(settings), "closed": True}
    m = jacobian_metrics(grid.J_eps_u[ok])
    ratio = m["sigma_ratio"]
    theta_a = np.stack([RUD[ok], FE[ok]], axis=-1)
    theta_e = grid.theta_e[ok]
    r: dict[str, Any] = {
        "closed": True,
        "reach": float(ok.sum()) / n_region,
        "sigma_ratio_min": float(np.min(ratio)),
        "sigma_ratio_p5": float(np.percentile(ratio, 5, method="inverted_cdf")),
        "gamma_below_share": float(np.mean(m["gamma"] < GAMMA_POOR)),
        "kappa1_min": float(np.min(m["kappa1"])),
    }
    kin = pose_kinematics(p, theta_a, theta_e)
    if settings.collision:
        shapes = (collision_shapes(p) if exo_shapes is None else
                  {**collision_shapes(p, HUMAN_BODIES),
                   **{b: exo_shapes[b] for b in EXO_BODIES}})
        r["clearance"] = min_clearance(p, theta_a, theta_e, shapes,
                                       body_placements(p, theta_a, theta_e, kin)).distance
    else:
        r["clearance"] = math.inf
    statics = holding_statics(p, theta_a, theta_e, kin) if settings.orientations else None
    worst = 0.0
    for o in ORIENTATIONS:
        if o in settings.orientations:
            assert statics is not None
            u = torques_for(statics, gravity_vector(p, o))
            t = float(np.max(np.abs(u)))
            if not math.isfinite(t):
                raise ClosureError(f"non-finite holding torque ({o}) for {p.name}",
                                   reason="singular")
        else:
            t = 0.0
        r[f"torque_{o}"] = t
        worst = max(worst, t)
    r["torque"] = worst
    return r


def _fresh(design: Params) -> Params:
    """A re-validated copy whose arrays are fresh (owned, aligned) numpy arrays.

    Unpickling restores a dataclass's arrays as they arrived (dask may hand over views of its
    message frames); rebuilding every block through its constructor (which copies each array)
    gives every executor the same kind of inputs. Defensive: the one last-bit difference seen
    between executors came from coal (see :data:`.collision.CLEARANCE_DECIMALS`).
    """
    inertia = None
    if design.inertia is not None:
        inertia = InertiaParams({k: dataclasses.replace(b) for k, b in
                                 design.inertia.bodies.items()})
    return dataclasses.replace(design, exo=dataclasses.replace(design.exo),
                               wrist=dataclasses.replace(design.wrist), inertia=inertia,
                               dynamics=dataclasses.replace(design.dynamics))


def evaluate_wrists(design: Params, wrists: Sequence[WristParams],
                    settings: EvaluationSettings) -> list[dict[str, Any]]:
    """Per-wrist results of one design (the unit of work an executor runs).

    Args:
        design: Design parameters (exoskeleton, inertia; its wrist is replaced).
        wrists: The wrists.
        settings: Evaluation settings.
    """
    design = _fresh(design)
    wrists = [dataclasses.replace(w) for w in wrists]
    params_list = [dataclasses.replace(design, wrist=w) for w in wrists]
    rud, fe = settings.grid()
    grids = closure_grids(params_list, rud, fe)
    exo_shapes = collision_shapes(design, EXO_BODIES) if settings.collision else None
    return [_wrist_result(p, g, settings, exo_shapes)
            for p, g in zip(params_list, grids, strict=True)]


@dataclass(frozen=True, eq=False)
class DesignEvaluation:
    """One design over one population."""

    design: Params = field(repr=False)
    """The design's parameters."""
    population: dict[str, Any]
    """Description of the population (kind, size, seed, source)."""
    indices: np.ndarray
    """Member indices evaluated, in order."""
    arrays: dict[str, np.ndarray]
    """Per-wrist results (:data:`PER_WRIST_FIELDS`), one entry per index."""
    settings: EvaluationSettings
    """Settings used."""
    link_length: float
    """Total bar length ``Σ|d_i|`` [m]."""
    exo_mass: float
    """Exoskeleton mass [kg]."""

    def percentiles(self) -> dict[str, dict[str, float]]:
        """Per field, the :data:`PERCENTILES` over the wrists (``p0`` .. ``p100``)."""
        out: dict[str, dict[str, float]] = {}
        for k, a in self.arrays.items():
            if k == "closed":
                continue
            vals = np.percentile(a, PERCENTILES, method="inverted_cdf")
            out[k] = {f"p{q}": float(v) for q, v in zip(PERCENTILES, vals, strict=True)}
        return out

    @property
    def robust_score(self) -> float:
        """5th percentile over the wrists of the envelope-minimum ``σ_min/σ_max``."""
        return float(np.percentile(self.arrays["sigma_ratio_min"], 5, method="inverted_cdf"))

    def summary(self, constraints: Constraints | None = None) -> dict[str, Any]:
        """JSON-ready summary: percentiles, size, score and constraint check."""
        c = constraints or Constraints()
        viol = c.violations(self)
        a = self.arrays
        return {
            "design": self.design.name,
            "population": self.population,
            "n_wrists": int(self.indices.size),
            "n_closed": int(np.sum(a["closed"])),
            "step_deg": self.settings.step_deg,
            "robust_score_p5_sigma_ratio_min": self.robust_score,
            "percentiles": self.percentiles(),
            "link_length_m": self.link_length,
            "exo_mass_kg": self.exo_mass,
            "share_full_reach": float(np.mean(a["reach"] >= 1.0)),
            "share_clearance_ok": float(np.mean(a["clearance"] >= c.min_clearance)),
            "share_torque_ok": float(np.mean(a["torque"] <= c.max_torque)),
            "share_torque_within_actuator_limit": float(
                np.mean(a["torque"] <= self.design.exo.torque_limit)),
            "constraints": dataclasses.asdict(c),
            "violations": viol,
            "feasible": not any(v > 0 for v in viol.values()),
        }


def _worker_ready() -> int:
    """The pid of the worker running it (its first task imports the evaluation)."""
    import os

    import coal  # noqa: F401  (imported lazily by the clearance: load it now)

    return os.getpid()  # unpickling this function imported this module, and so the rest


def warm_up(executor: Executor, workers: int, rounds: int = 5) -> int:
    """Start an executor's worker processes and import the evaluation in each, before work
    that is timed (spawned workers import numpy, the package and coal on their first task).

    Args:
        executor: Any executor (a serial one answers from this process).
        workers: Worker processes expected.
        rounds: Batches of ``workers`` tasks tried until that many distinct workers answered.

    Returns:
        Number of distinct worker processes that answered.
    """
    seen: set[int] = set()
    for _ in range(max(1, rounds)):
        futures = [executor.submit(_worker_ready) for _ in range(workers)]
        seen |= {f.result() for f in futures}
        if len(seen) >= workers:
            break
    return len(seen)


def _chunks(indices: np.ndarray, size: int) -> list[np.ndarray]:
    return [indices[i:i + size] for i in range(0, indices.size, size)]


def _assemble(design: Params, population: Population, idx: np.ndarray,
              rows: list[dict[str, Any]], settings: EvaluationSettings) -> DesignEvaluation:
    arrays = {k: np.array([r[k] for r in rows], dtype=bool if k == "closed" else float)
              for k in PER_WRIST_FIELDS}
    return DesignEvaluation(design=design, population=population.describe(), indices=idx,
                            arrays=arrays, settings=settings, link_length=link_length(design),
                            exo_mass=exo_mass(design))


def evaluate_designs(designs: Sequence[Params], population: Population,
                     settings: EvaluationSettings | None = None,
                     executor: Executor | str | None = "process", chunk_size: int = 10,
                     indices: Sequence[int] | None = None,
                     progress: Callable[[int], None] | None = None) -> list[DesignEvaluation]:
    """Evaluate several designs over a population; all chunks are submitted at once.

    Args:
        designs: Design parameter sets.
        population: The wrists.
        settings: Evaluation settings.
        executor: Any ``concurrent.futures.Executor``; ``"process"`` (default) a local process
            pool for this call (:func:`.executors.local_executor`); ``None`` or ``"serial"``
            runs in this process.
        chunk_size: Wrists per task (fixes the chunks, whatever the executor).
        indices: Member indices (default all).
        progress: Called with the number of wrists of each finished chunk.

    Raises:
        ParameterError: an empty design list, a chunk size < 1 or bad indices.
    """
    st = settings or EvaluationSettings()
    if not designs:
        raise ParameterError("designs", "nothing to evaluate")
    if isinstance(chunk_size, bool) or int(chunk_size) != chunk_size or chunk_size < 1:
        raise ParameterError("chunk_size", f"must be an integer >= 1, got {chunk_size}")
    idx = np.arange(population.size) if indices is None else np.asarray(indices, int)
    if idx.ndim != 1 or idx.size == 0:
        raise ParameterError("indices", "expected a non-empty 1-D list of member indices")
    wrists = population.members(idx.tolist())  # validates the indices, before any work
    chunks = _chunks(np.arange(idx.size), int(chunk_size))
    if executor == "process":
        from .executors import local_executor, usable_cpus

        with local_executor(min(len(chunks) * len(designs), usable_cpus())) as pool:
            return evaluate_designs(designs, population, st, pool, chunk_size, idx.tolist(),
                                    progress)
    if isinstance(executor, str) and executor != "serial":
        raise ParameterError("executor", f"use an Executor, 'process' or 'serial', got "
                                         f"{executor!r}")
    if isinstance(executor, str):
        executor = None
    results: list[list[list[dict[str, Any]] | None]] = [[None] * len(chunks) for _ in designs]
    if executor is None:
        for d, design in enumerate(designs):
            for c, ch in enumerate(chunks):
                results[d][c] = evaluate_wrists(design, [wrists[i] for i in ch], st)
                if progress:
                    progress(len(ch))
    else:
        futures = {}
        for d, design in enumerate(designs):
            for c, ch in enumerate(chunks):
                f = executor.submit(evaluate_wrists, design, [wrists[i] for i in ch], st)
                futures[f] = (d, c, len(ch))
        from concurrent.futures import as_completed

        for f in as_completed(futures):
            d, c, n = futures[f]
            results[d][c] = f.result()
            if progress:
                progress(n)
    out = []
    for d, design in enumerate(designs):
        rows = [r for part in results[d] if part is not None for r in part]
        out.append(_assemble(design, population, idx, rows, st))
    return out


def evaluate_design(design: Params, population: Population,
                    settings: EvaluationSettings | None = None,
                    executor: Executor | str | None = "process", chunk_size: int = 10,
                    indices: Sequence[int] | None = None,
                    progress: Callable[[int], None] | None = None) -> DesignEvaluation:
    """Evaluate one design over a population (see :func:`evaluate_designs`)."""
    return evaluate_designs([design], population, settings, executor, chunk_size, indices,
                            progress)[0]
