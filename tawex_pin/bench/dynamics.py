"""Simulator benchmark (issue 11, item 3): RK4 step against MuJoCo, real-time factor, accuracy.

Figures, each against a baseline of the same run:

* one RK4 step inside a run (2 kHz, forearm held, damping on, logging every step) for
  ``c_a`` ∈ {0, 0.37, 1}, held route (the default) and full route, over MuJoCo's RK4 step of the
  same assembly (:func:`~tawex_pin.simulation.mujoco_twin.build_mujoco`);
* the wall time of a 20 s run at 2 kHz with logging against the simulated time (real-time
  factor);
* the passive run's closure residual and energy drift, held route against full route;
* the largest ``|Δθ_a|`` against MuJoCo on the Fig. 11 tracking run, held against full route;
* one call of the human muscle input of Eq. 21 on a floating-forearm state, engine route
  against the reduction route (:func:`~tawex_pin.human.muscle_input`).
"""

from __future__ import annotations

import statistics
from typing import Any

import numpy as np

from .common import figure, interleaved_call_us, median_us

__all__ = ["run"]

C_A_VALUES = (0.0, 0.37, 1.0)


def _interleaved(sims: dict[str, Any], q0: np.ndarray, v0: np.ndarray, mj_step: Any,
                 n_mj: int, repeat: int) -> tuple[dict[str, float], float]:
    """Per-step wall time of each simulator's run and of MuJoCo's step, measured in turns
    (so that a change in the machine's load hits both) [µs, medians]."""
    vals: dict[str, list[float]] = {k: [] for k in sims}
    mj: list[float] = []
    for _ in range(repeat):
        mj.append(median_us(mj_step, n_mj, 1))
        for k, sim in sims.items():
            log = sim.run(q0, v0)
            vals[k].append(log.meta["wall_seconds"] / log.meta["steps"] * 1e6)
    return {k: statistics.median(v) for k, v in vals.items()}, statistics.median(mj)


def run(quick: bool = False) -> dict[str, Any]:
    """Run the simulator benchmark.

    Args:
        quick: Shorter runs to prove it runs (one 0.1 s step timing per route instead of five
            1 s ones, a 0.25 s real-time run, 0.2 s passive and tracking checks; each figure
            names its duration).

    Returns:
        ``{"figures": [...], "details": {...}}`` (see :func:`~tawex_pin.bench.common.figure`).
    """
    from ..description.params import load_preset
    from ..dynamics.reduction import initial_state
    from ..model import build_model
    from ..scenarios.dynamics_runs import PASSIVE_START, hanging_pose, passive
    from ..simulation.mujoco_twin import build_mujoco, compare_tracking, import_mujoco
    from ..simulation.simulator import SimulationConfig, Simulator

    mujoco = import_mujoco()
    figs: list[dict[str, Any]] = []
    details: dict[str, Any] = {"mujoco_version": mujoco.__version__}
    rate = 2000.0
    h = 1.0 / rate
    base = hanging_pose()
    step_s = 0.1 if quick else 1.0
    for c_a in C_A_VALUES:
        tm = build_model(load_preset("paper").with_overrides({"wrist.c_a": c_a}))
        q0, v0 = initial_state(tm, *PASSIVE_START, base=base)
        asm = build_mujoco(tm, h, hold_pose=base)
        asm.set_state(q0, v0)

        def mj_step(a: Any = asm) -> None:
            mujoco.mj_step(a.model, a.data)

        sims = {route: Simulator(tm, SimulationConfig(duration=step_s, rate=rate,
                                                      hold_pose=base, progress=False,
                                                      route=route))
                for route in ("held", "full")}
        us, mj = _interleaved(sims, q0, v0, mj_step, 200 if quick else 1000, 1 if quick else 5)
        for route in ("held", "full"):
            figs.append(figure(f"RK4 step in a run, {route} route, c_a = {c_a:g}", us[route],
                               "us", "MuJoCo RK4 step, same assembly", mj,
                               "ratio <= 1.5" if route == "held" else None))

    # real-time factor: 20 s at 2 kHz with logging
    tm = build_model(load_preset("paper"))
    seconds = 0.25 if quick else 20.0
    q0, v0 = initial_state(tm, *PASSIVE_START, base=base)
    log = Simulator(tm, SimulationConfig(duration=seconds, rate=rate, hold_pose=base,
                                         progress=False)).run(q0, v0)
    wall = log.meta["wall_seconds"]
    figs.append(figure(f"wall time of a {seconds:g} s run at 2 kHz with logging (held route)",
                       wall, "s", "simulated time", seconds, "real-time factor >= 8",
                       ratio=seconds / wall))

    # accuracy: passive run (10 s at 1 kHz), held route against the full route
    dur = 0.2 if quick else 10.0
    acc = {route: passive(tm, duration=dur, route=route) for route in ("held", "full")}
    details["passive"] = {r: {k: acc[r][k] for k in ("max_closure_residual",
                                                     "energy_drift_relative")} for r in acc}
    figs.append(figure(f"passive {dur:g} s: max closure residual, held route",
                       acc["held"]["max_closure_residual"], "m", "full route",
                       acc["full"]["max_closure_residual"], "<= 1.3e-10 m"))
    figs.append(figure(f"passive {dur:g} s: energy drift (relative), held route",
                       acc["held"]["energy_drift_relative"], "-", "full route",
                       acc["full"]["energy_drift_relative"], "<= 1.6e-9"))

    # agreement with MuJoCo on the Fig. 11 tracking run
    dur = 0.2 if quick else 5.0
    dev = {}
    for route in ("held", "full"):
        res = compare_tracking(tm, duration=dur, measure_tiny_bodies=False, route=route)
        dev[route] = float(res.summary["max_theta_a_deviation_rad"])
    figs.append(figure(f"tracking {dur:g} s: max |d theta_a| against MuJoCo, held route",
                       dev["held"], "rad", "full route", dev["full"], "<= 5e-5 rad"))
    figs.append(_muscle_input_figure(tm, quick))
    return {"figures": figs, "details": details}


def _muscle_input_figure(tm: Any, quick: bool) -> dict[str, Any]:
    """One call of the muscle input of Eq. 21 on a floating-forearm state (the tremor
    scenario's, at the controller rate): engine route against the paper's reduction."""
    from ..dynamics.engine import ConstrainedDynamics
    from ..dynamics.reduction import initial_state
    from ..human import MuscleReference, muscle_input

    q, v = initial_state(tm, np.array([0.1, -0.2]), np.array([0.3, 0.1]), hold_forearm=False)
    ref = MuscleReference(np.zeros(2), np.zeros(2), np.zeros(2))
    eng = ConstrainedDynamics(tm, False)
    us = interleaved_call_us({
        "engine": lambda k: muscle_input(tm, q, v, ref, engine=eng),
        "reduction": lambda k: muscle_input(tm, q, v, ref, route="reduction")},
        100 if quick else 1000, warmup=10)
    return figure("muscle input (Eq. 21) per call, floating forearm, engine route",
                  us["engine"], "us", "reduction route (Eq. 12-16), same state",
                  us["reduction"])
