"""Design benchmark (issue 12): one design over a population of wrists, 1 and 2 workers.

The issue's goal: one design over the 200 Sec. 6.1 wrists of ``tawex design evaluate
--population random:200 --seed 2026 --step 2.5`` in <= 5 s on 2 cores, and the speed-up of 2
workers against 1. The design is the ``paper`` preset (its clearance search is the hardest of
the shipped designs: some wrists penetrate). Figures, all measured in this process:

- the evaluation with 2 workers (a spawned process pool, started and warmed up before the
  timing: its start-up is its own figure) against 1 worker (in this process, the
  ``--workers 1`` route); runs alternate 1, 2, 1, 2, ... so both see the same load, medians;
- the speed-up of 2 workers against 1, against the ideal 2;
- the CPU time of the 1-worker runs against their wall-clock time (CPU time depends less on the
  machine's load: half of it is what 2 free cores would need);
- the start-up of the 2-worker pool (spawned workers import numpy, Pinocchio and coal);
- per wrist, the CPU time of each part (closure grid, the pose kinematics shared by clearance
  and torque, clearance, holding torque) against the CPU time of the whole evaluation per
  wrist with 1 worker (parts timed one after another on the first ``PART_WRISTS`` wrists).

The machine is shared (other jobs take cores): the 2-worker figures depend on its load, which
the details give (``os.getloadavg`` before and after). ``quick``: 4 wrists at 5 degrees, one
repeat (proof that it runs; its figures are not the claims).
"""

from __future__ import annotations

import dataclasses
import os
import statistics
import time
from typing import Any

import numpy as np

from .common import figure

__all__ = ["GOAL_SECONDS", "PART_WRISTS", "run"]

GOAL_SECONDS = 5.0
"""Issue 12: one design over 200 wrists at 2.5 degrees on 2 cores [s]."""

PART_WRISTS = 20
"""Wrists whose parts are timed one by one (the first of the population)."""


def _part_costs(design: Any, wrists: list[Any], settings: Any) -> dict[str, float]:
    """Per wrist, CPU time [ms]: the steps of :func:`~tawex_pin.design.evaluate.region_metrics`,
    timed one after another (same calls, same order; CPU time, as the machine is shared)."""
    from ..description.collision import EXO_BODIES, HUMAN_BODIES, collision_shapes
    from ..design.collision import body_placements, min_clearance
    from ..design.evaluate import closure_grids
    from ..design.torque import (
        ORIENTATIONS,
        gravity_vector,
        holding_statics,
        pose_kinematics,
        torques_for,
    )
    from ..kinematics.workspace import envelope_radius

    params = [dataclasses.replace(design, wrist=w) for w in wrists]
    rud, fe = settings.grid()
    t: dict[str, float] = dict.fromkeys(("closure", "kinematics", "clearance", "torque"), 0.0)
    t0 = time.process_time()
    grids = closure_grids(params, rud, fe)
    t["closure"] = time.process_time() - t0
    exo_shapes = collision_shapes(design, EXO_BODIES)
    for p, g in zip(params, grids, strict=True):
        if isinstance(g, Exception):
            continue
        RUD, FE = np.meshgrid(g.rud, g.fe)
        ok = (envelope_radius(RUD, FE) <= 1.0) & g.valid
        ta, te = np.stack([RUD[ok], FE[ok]], axis=-1), g.theta_e[ok]
        t0 = time.process_time()
        kin = pose_kinematics(p, ta, te)
        t1 = time.process_time()
        shapes = {**collision_shapes(p, HUMAN_BODIES), **{b: exo_shapes[b] for b in EXO_BODIES}}
        min_clearance(p, ta, te, shapes, body_placements(p, ta, te, kin))
        t2 = time.process_time()
        st = holding_statics(p, ta, te, kin)
        for o in ORIENTATIONS:
            torques_for(st, gravity_vector(p, o))
        t3 = time.process_time()
        t["kinematics"] += t1 - t0
        t["clearance"] += t2 - t1
        t["torque"] += t3 - t2
    return {k: 1e3 * v / len(wrists) for k, v in t.items()}


def run(quick: bool = False) -> dict[str, Any]:
    """Time one design over the population with 1 and 2 workers (see the module docstring)."""
    from ..description.params import load_preset
    from ..design.evaluate import EvaluationSettings, evaluate_design, warm_up
    from ..design.executors import local_executor
    from ..design.populations import Population

    n, step, chunk, repeats = (4, 5.0, 1, 1) if quick else (200, 2.5, 10, 3)
    design = load_preset("paper")
    pop = Population("random", n, seed=2026)
    st = EvaluationSettings(step_deg=step)
    load_before = os.getloadavg()
    times: dict[int, list[float]] = {1: [], 2: []}
    cpu: list[float] = []
    results = {}
    t0 = time.perf_counter()
    with local_executor(2) as pool:
        started = warm_up(pool, 2)
        startup = time.perf_counter() - t0
        serial = local_executor(1)
        with serial as one:
            evaluate_design(design, pop, st, one, chunk_size=chunk, indices=[0])  # warm-up
            for _ in range(repeats):
                for workers, ex in ((1, one), (2, pool)):
                    c0, t0 = time.process_time(), time.perf_counter()
                    results[workers] = evaluate_design(design, pop, st, ex, chunk_size=chunk)
                    times[workers].append(time.perf_counter() - t0)
                    if workers == 1:
                        cpu.append(time.process_time() - c0)
    t1, t2 = statistics.median(times[1]), statistics.median(times[2])
    parts = _part_costs(design, pop.members(list(range(min(n, PART_WRISTS)))), st)
    cpu_per_wrist = 1e3 * statistics.median(cpu) / n
    label = f"one design over {n} wrists at {step:g} deg"
    figs = [
        figure(f"{label}, 2 workers (warm pool)", t2, "s", "1 worker (in process)", t1,
               goal=f"<= {GOAL_SECONDS:g} s" if not quick else None),
        figure("speed-up of 2 workers against 1", t1 / t2, "x", "ideal", 2.0),
        figure(f"{label}, 1 worker, CPU time", statistics.median(cpu), "s",
               "1 worker, wall-clock", t1),
        figure("start-up of the 2-worker pool (spawn, imports)", startup, "s",
               "2-worker evaluation", t2),
    ]
    names = {"closure": "closure grid", "kinematics": "pose kinematics (shared)",
             "clearance": "clearance (coal, pruned)", "torque": "holding torque (2 orientations)"}
    for k, name in names.items():
        figs.append(figure(f"{name} per wrist, CPU time", parts[k], "ms",
                           "whole evaluation per wrist, 1 worker, CPU time", cpu_per_wrist))
    identical = all(np.array_equal(results[1].arrays[k], results[2].arrays[k])
                    for k in results[1].arrays)
    details = {
        "n_wrists": n, "step_deg": step, "chunk_size": chunk, "repeats": repeats,
        "design": design.name, "seconds_1_worker": times[1], "seconds_2_workers": times[2],
        "cpu_seconds_1_worker": cpu,
        "pool_workers_started": started, "identical_arrays_1_vs_2_workers": identical,
        "robust_score": results[1].robust_score, "part_wrists": min(n, PART_WRISTS),
        "load_average_before": list(load_before), "load_average_after": list(os.getloadavg()),
    }
    return {"figures": figs, "details": details}
