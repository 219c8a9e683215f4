"""Benchmark of the design evaluation (issue 12): one design over a population of wrists.

Goal (with the fast closure of the speed issue): the paper design over 200 Sec. 6.1 wrists on
the 2.5-degree envelope grid in <= 5 s on 2 cores; and the speed-up of 2 workers against 1.
Times are wall-clock medians of ``repeats`` runs in this process (the machine may be shared:
compare ratios).

Usage: python tools/bench_design.py [--quick] [--repeats N]
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from typing import Any

import numpy as np

from tawex_pin.description.params import load_preset
from tawex_pin.design.evaluate import EvaluationSettings, evaluate_design
from tawex_pin.design.executors import local_executor
from tawex_pin.design.populations import Population


def run(quick: bool = False, repeats: int = 1) -> dict[str, Any]:
    """Time one design over the population with 1 and 2 workers.

    Args:
        quick: 20 wrists instead of 200.
        repeats: Runs per worker count (median reported).

    Returns:
        Seconds per worker count, per-wrist milliseconds, the speed-up, and a check that the
        two runs gave identical arrays.
    """
    params = load_preset("paper")
    n = 20 if quick else 200
    pop = Population("random", n, seed=2026)
    st = EvaluationSettings(step_deg=2.5)
    out: dict[str, Any] = {"n_wrists": n, "step_deg": 2.5, "goal_s": 5.0 if not quick else None}
    results = {}
    for workers in (1, 2):
        times = []
        with local_executor(workers) as ex:
            if workers > 1:  # start the worker processes (imports) outside the timing
                evaluate_design(params, Population("random", 2, seed=1), EvaluationSettings(20.0),
                                ex, chunk_size=1)
            for _ in range(repeats):
                t0 = time.perf_counter()
                results[workers] = evaluate_design(params, pop, st, ex, chunk_size=10)
                times.append(time.perf_counter() - t0)
        out[f"seconds_{workers}_worker"] = statistics.median(times)
    out["ms_per_wrist_1_worker"] = 1e3 * out["seconds_1_worker"] / n
    out["speedup_2_vs_1"] = out["seconds_1_worker"] / out["seconds_2_worker"]
    out["identical_arrays"] = all(np.array_equal(results[1].arrays[k], results[2].arrays[k])
                                  for k in results[1].arrays)
    out["robust_score"] = results[1].robust_score
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--quick", action="store_true", help="20 wrists instead of 200")
    ap.add_argument("--repeats", type=int, default=1)
    args = ap.parse_args()
    print(json.dumps(run(args.quick, args.repeats), indent=2))


if __name__ == "__main__":
    main()
