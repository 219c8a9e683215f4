#!/usr/bin/env python
"""Newton-continuation closure grids of a population: one ``solve_closure_grid(method="newton")``
per member against one ``newton_grids`` call (kinematics.continuation), same grids.

The population is the closed-form test's: ``n`` random Sec. 6.1 wrists on the paper preset, each
with random Fig. 5 offsets (``d_y5``, ``d_x6`` uniform over the ranges of ``FIG5_CASES``), seed 61,
on the 5-degree grid (RUD -45..30, FE -85..85 deg). Prints the median of ``--repeats`` runs of
each route (alternated, so both see the same load), their ratio, and checks that every grid is
the same bytes.

Usage::

    PYTHONPATH=. python tools/bench_newton_population.py              # 50 wrists, 5 repeats
    PYTHONPATH=. python tools/bench_newton_population.py --step 1 -n 6 --presets
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics
import time

import numpy as np

from tawex_pin.description.params import load_preset
from tawex_pin.identification.synth import random_wrist
from tawex_pin.kinematics.closure import solve_closure_grid
from tawex_pin.kinematics.continuation import newton_grids
from tawex_pin.kinematics.workspace import FIG5_CASES


def population(n: int, seed: int) -> list:
    """The draws of tests/helpers/reference_kinematics.random_fig5_population."""
    rng = np.random.default_rng(seed)
    base = load_preset("paper")
    keys = ("exo.d_y5", "exo.d_x6")
    lo = {k: min(c[k] for c in FIG5_CASES.values()) for k in keys}
    hi = {k: max(c[k] for c in FIG5_CASES.values()) for k in keys}
    out = []
    for _ in range(n):
        offs = {k: float(rng.uniform(lo[k], hi[k])) for k in keys}
        out.append(dataclasses.replace(base.with_overrides(offs), wrist=random_wrist(rng)))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-n", type=int, default=50, help="population size (default 50)")
    ap.add_argument("--step", type=float, default=5.0, help="grid step [deg] (default 5)")
    ap.add_argument("--repeats", type=int, default=5, help="runs per route (default 5)")
    ap.add_argument("--presets", action="store_true",
                    help="the 6 default-grid members (both presets, c_a in {0, 0.37, 1})")
    a = ap.parse_args()
    if a.presets:
        members = [load_preset(p, {"wrist.c_a": c}) for p in ("paper", "authors-code")
                   for c in (0.0, 0.37, 1.0)][:a.n]
    else:
        members = population(a.n, 61)
    rud = np.radians(np.arange(-45.0, 30.0 + 1e-9, a.step))
    fe = np.radians(np.arange(-85.0, 85.0 + 1e-9, a.step))
    t_single, t_pop = [], []
    for _ in range(a.repeats):
        t0 = time.perf_counter()
        single = [solve_closure_grid(p, rud, fe, method="newton") for p in members]
        t_single.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        pop = newton_grids(members, rud, fe)
        t_pop.append(time.perf_counter() - t0)
    same = all(getattr(g, f).tobytes() == getattr(s, f).tobytes()
               for s, g in zip(single, pop, strict=True)
               for f in ("theta_e", "residual", "valid", "J_eps_u"))
    ms, mp = statistics.median(t_single), statistics.median(t_pop)
    print(f"{len(members)} members, {fe.size} x {rud.size} grid, median of {a.repeats}: "
          f"single route {ms:.3f} s, population route {mp:.3f} s, ratio {ms / mp:.2f}x; "
          f"grids bitwise equal: {same}")


if __name__ == "__main__":
    main()
