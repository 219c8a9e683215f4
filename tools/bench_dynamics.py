#!/usr/bin/env python
"""Benchmark of the closed-loop dynamics and the simulator (issue 3).

Prints median costs of: one constrained-dynamics evaluation (``pin.constraintDynamics`` on the
locked-wrist model for c_a = 0, and the KKT path with coupling rows for c_a = 0.37), one RK4
simulator step (2 kHz, forearm held, damping on), one MuJoCo RK4 step of the same assembly, and
their ratio; then runs 20 s at 2 kHz with RK4 and checks it is faster than real time.

Usage: python tools/bench_dynamics.py [--json] [--seconds 20]
Exit status 1 if the 20 s run is slower than real time.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time

import numpy as np


def _median_us(fn, n: int = 2000, repeat: int = 5) -> float:
    """Median over ``repeat`` batches of the mean cost of ``fn()`` [µs]."""
    fn()
    vals = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(n):
            fn()
        vals.append((time.perf_counter() - t0) / n * 1e6)
    return statistics.median(vals)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true", help="print the results as JSON")
    ap.add_argument("--seconds", type=float, default=20.0, help="length of the real-time run")
    args = ap.parse_args(argv)

    from tawex_pin.description.params import load_preset
    from tawex_pin.dynamics.engine import ConstrainedDynamics
    from tawex_pin.dynamics.reduction import initial_state
    from tawex_pin.model import build_model
    from tawex_pin.scenarios.dynamics_runs import PASSIVE_START, hanging_pose
    from tawex_pin.simulation.simulator import SimulationConfig, Simulator

    res: dict[str, float | str] = {}
    tm = build_model(load_preset("paper"))
    tm2 = build_model(load_preset("paper").with_overrides({"wrist.c_a": 0.37}))
    for key, model, method in (("constraint_dynamics_us", tm, "constraint_dynamics"),
                               ("kkt_us", tm2, "kkt")):
        q, v = initial_state(model, *PASSIVE_START)
        dyn = ConstrainedDynamics(model, True, method=method)
        tau = np.zeros(20)
        res[key] = _median_us(lambda d=dyn, q=q, v=v, tau=tau: d(q, v, tau))

    # one simulator step (RK4, 2 kHz, logging included)
    rate = 2000.0
    h = 1.0 / rate
    q0, v0 = initial_state(tm, *PASSIVE_START)
    sim = Simulator(tm, SimulationConfig(duration=1.0, rate=rate, progress=False))
    tau0 = np.zeros(20)

    def step() -> None:
        a1 = sim._accel(q0, v0, tau0)
        sim._rk4(q0, v0, tau0, h, a1)

    res["rk4_step_us"] = _median_us(step, n=1000)
    runs = []
    for _ in range(3):
        log = sim.run(q0, v0)
        runs.append(log.meta["wall_seconds"] / log.meta["steps"] * 1e6)
    res["rk4_step_in_run_us"] = statistics.median(runs)

    # MuJoCo: the same assembly (welds + couplings), RK4 at the same step
    try:
        import mujoco

        from tawex_pin.simulation.mujoco_twin import build_mujoco

        asm = build_mujoco(tm, h)
        asm.set_state(q0, v0)
        res["mujoco_rk4_step_us"] = _median_us(lambda: mujoco.mj_step(asm.model, asm.data),
                                               n=1000)
        res["ratio_pinocchio_over_mujoco"] = res["rk4_step_in_run_us"] / \
            res["mujoco_rk4_step_us"]  # type: ignore[operator]
        res["mujoco_version"] = mujoco.__version__
    except ImportError:
        res["mujoco_rk4_step_us"] = float("nan")

    # real-time check: passive-like run with damping, 2 kHz RK4
    base = hanging_pose()
    q0, v0 = initial_state(tm, *PASSIVE_START, base=base)
    cfg = SimulationConfig(duration=args.seconds, rate=rate, hold_pose=base, progress=False)
    t0 = time.perf_counter()
    log = Simulator(tm, cfg).run(q0, v0)
    wall = time.perf_counter() - t0
    res["realtime_run_simulated_s"] = args.seconds
    res["realtime_run_wall_s"] = wall
    res["realtime_factor"] = args.seconds / wall
    res["realtime_run_max_closure_residual_m"] = float(log.residual_position.max())
    ok = wall < args.seconds
    if args.json:
        print(json.dumps(res, indent=2))
    else:
        print(f"constrained dynamics, pin.constraintDynamics (c_a=0): "
              f"{res['constraint_dynamics_us']:8.1f} us")
        print(f"constrained dynamics, KKT + coupling rows (c_a=0.37):  {res['kkt_us']:8.1f} us")
        print(f"simulator RK4 step (4 evaluations):                    "
              f"{res['rk4_step_us']:8.1f} us")
        print(f"simulator RK4 step inside a run (with logging):        "
              f"{res['rk4_step_in_run_us']:8.1f} us")
        print(f"MuJoCo RK4 step, same assembly:                        "
              f"{res['mujoco_rk4_step_us']:8.1f} us")
        if "ratio_pinocchio_over_mujoco" in res:
            print(f"ratio tawex_pin / MuJoCo per step:                     "
                  f"{res['ratio_pinocchio_over_mujoco']:8.2f}")
        print(f"{args.seconds:g} s at 2 kHz RK4: {wall:.2f} s wall "
              f"({res['realtime_factor']:.1f}x real time) -> {'OK' if ok else 'TOO SLOW'}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
