"""Benchmark of the workspace map (issue: 1-degree map < 1 s, <= 100x one framesForwardKinematics
per point). Prints medians of repeated runs measured in this one process.

Usage: python tools/bench_workspace.py [--repeats N] [--case a|b|c|d]
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np
import pinocchio as pin

from tawex_pin.description.params import load_preset
from tawex_pin.kinematics.workspace import FIG5_CASES, workspace_map
from tawex_pin.model import build_model


def median_time(fn, repeats: int, inner: int = 1) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(inner):
            fn()
        times.append((time.perf_counter() - t0) / inner)
    return statistics.median(times)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--case", default="b", choices=sorted(FIG5_CASES))
    args = ap.parse_args()
    params = load_preset("paper").with_overrides(FIG5_CASES[args.case])
    workspace_map(params, 5.0)  # warm-up (imports, caches)
    holder = {}

    def run_map():
        holder["m"] = workspace_map(params, 1.0)

    t_map = median_time(run_map, args.repeats)
    n = holder["m"].valid.size
    m = build_model(params)
    q = m.q_from(np.radians([10.0, 20.0]), np.zeros(6))
    data = m.model.createData()
    t_fk = median_time(lambda: pin.framesForwardKinematics(m.model, data, q), 15, inner=2000)
    per_point = t_map / n
    print(f"workspace map, case ({args.case}), 1 deg grid: {n} points")
    print(f"  median map time            : {t_map * 1e3:8.1f} ms   (goal < 1000 ms)")
    print(f"  median per point           : {per_point * 1e6:8.2f} us")
    print(f"  median framesForwardKinematics: {t_fk * 1e6:8.3f} us (same model, same run)")
    print(f"  ratio per point / FK       : {per_point / t_fk:8.1f}     (goal <= 100)")
    print(f"  all points valid           : {bool(holder['m'].valid.all())}")


if __name__ == "__main__":
    main()
