"""Benchmark of the closure maps (issue 11): map per point against one Pinocchio FK call.

Every figure is a median over repeats measured in one process, next to its baseline measured in
the same run (one ``pin.framesForwardKinematics`` call on the paper model; a sample of 20000
calls is taken before every timed repeat and the baseline is their median, so both see the
same load of the shared machine):

- ``map_1deg``: a 1-degree map (Sec. 4.1 grid, 12996 points), per point / FK (goal <= 8);
- ``map_2p5deg``: a 2.5-degree map (2139 points), per point / FK (goal <= 10);
- ``population``: 200 random Sec. 6.1 wrists at 2.5 degrees in one call, total (goal <= 4 s)
  and per point / FK;
- ``newton_map_1deg`` (not in quick mode): the same 1-degree map by Newton continuation
  (``method="newton"``), today's route before the closed form, per point / FK.

Usage: ``python -m tawex_pin.bench.kinematics [--quick] [--json]``. ``--quick`` runs 1 repeat
of one call each, without warm-up calls, 20 wrists and one baseline sample before the maps (proof
that it runs; its figures are not the claims).
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import time
from collections.abc import Callable
from typing import Any

import numpy as np

__all__ = ["GOALS", "main", "run"]

GOALS = {"map_1deg_ratio": 8.0, "map_2p5deg_ratio": 10.0, "population_seconds": 4.0}
"""Issue 11 goals: per-point cost / one FK call, and the 200-wrist total [s]."""


SAMPLE_SECONDS = 0.02
"""Each timed sample (baseline or map) lasts at least this long [s], so that both see the
machine's time-sharing alike (a 2-ms sample often runs unpreempted, a 20-ms one rarely)."""


def _median_seconds(fn: Callable[[], Any], repeats: int, inner: int | None = None,
                    between: Callable[[], Any] | None = None, warm_up: bool = True) -> float:
    """Median over ``repeats`` of the mean time of ``inner`` calls of ``fn`` [s] (``None``: as
    many as make a sample last :data:`SAMPLE_SECONDS`, from the warm-up call); ``between`` runs
    before each repeat (the baseline, so that both see the same load of the machine).
    ``warm_up=False`` (quick mode, with an ``inner`` given): no call before the timed ones."""
    if warm_up or inner is None:
        t0 = time.perf_counter()
        fn()  # warm-up
        if inner is None:
            inner = max(1, math.ceil(SAMPLE_SECONDS / max(time.perf_counter() - t0, 1e-9)))
    vals = []
    for _ in range(repeats):
        if between is not None:
            between()
        t0 = time.perf_counter()
        for _ in range(inner):
            fn()
        vals.append((time.perf_counter() - t0) / inner)
    return statistics.median(vals)


def measure(quick: bool = False) -> dict[str, Any]:
    """Run the kinematics benchmark and return its figures with their baselines.

    Args:
        quick: 1 repeat of one call each without warm-up, 20 wrists, one baseline sample
            before the maps, no Newton map (to prove it runs; seconds, not minutes).

    Returns:
        Dict with ``fk_us`` (the baseline [µs]), and for each of ``map_1deg``, ``map_2p5deg``,
        ``population`` (and ``newton_map_1deg`` unless quick): ``*_ms`` (median time [ms]),
        ``*_points``, ``*_per_point_us``, ``*_ratio`` (per point / FK); ``population_seconds``,
        ``population_wrists``; ``goals`` (:data:`GOALS`), ``met`` (goal -> bool), ``quick``.
    """
    import pinocchio as pin

    from ..description.params import load_preset
    from ..identification.synth import random_wrist
    from ..kinematics.workspace import workspace_map, workspace_maps
    from ..model import build_model

    repeats = 1 if quick else 7
    params = load_preset("paper")
    out: dict[str, Any] = {"quick": quick, "preset": params.name}
    m = build_model(params)
    q = m.q_from(np.radians([10.0, 20.0]), np.radians([0.0, 45.0, -90.0, 45.0, 0.0, 0.0]))
    data = m.model.createData()
    fk_samples: list[float] = []

    def fk_batch() -> None:  # one baseline sample, taken next to every timed repeat
        fk_samples.append(_median_seconds(
            lambda: pin.framesForwardKinematics(m.model, data, q), 1, inner=20000))

    for _ in range(1 if quick else 3):
        fk_batch()

    recorded: list[tuple[str, float, int]] = []

    def record(key: str, seconds: float, points: int) -> None:
        recorded.append((key, seconds, points))

    holder: dict[str, Any] = {}
    # quick: one timed call per figure, no warm-up (the population's warm-up alone was ~0.16 s)
    once: dict[str, Any] = {"inner": 1, "warm_up": False} if quick else {}

    def one_map(step: float) -> Callable[[], None]:
        def fn() -> None:
            holder["m"] = workspace_map(params, step)
        return fn

    for key, step in (("map_1deg", 1.0), ("map_2p5deg", 2.5)):
        t = _median_seconds(one_map(step), repeats, between=fk_batch, **once)
        record(key, t, int(holder["m"].valid.size))
        holder[key] = int(holder["m"].valid.size)
        out[f"{key}_all_valid"] = bool(holder["m"].valid.all())
    n_w = 20 if quick else 200
    rng = np.random.default_rng(11)
    wrists = [random_wrist(rng) for _ in range(n_w)]
    t = _median_seconds(
        lambda: holder.__setitem__("p", workspace_maps(params, wrists, step_deg=2.5)),
        1 if quick else 3, between=fk_batch, **once)
    record("population", t, sum(int(mm.valid.size) for mm in holder["p"]))
    out["population_seconds"] = t
    out["population_wrists"] = n_w
    if not quick:
        t = _median_seconds(lambda: workspace_map(params, 1.0, method="newton"), 3,
                            between=fk_batch)
        record("newton_map_1deg", t, holder["map_1deg"])
    fk = statistics.median(fk_samples)
    out["fk_us"] = fk * 1e6
    out["fk_samples"] = len(fk_samples)
    for key, seconds, points in recorded:
        out[f"{key}_ms"] = seconds * 1e3
        out[f"{key}_points"] = points
        out[f"{key}_per_point_us"] = seconds / points * 1e6
        out[f"{key}_ratio"] = seconds / points / fk
    out["goals"] = dict(GOALS)
    out["met"] = {k: bool(out[k] <= g) for k, g in GOALS.items()}
    return out


def _print(res: dict[str, Any]) -> None:
    fk = res["fk_us"]
    print(f"kinematics benchmark ({'quick' if res['quick'] else 'full'}), preset {res['preset']}")
    print(f"  baseline: one pin.framesForwardKinematics       {fk:9.3f} us "
          f"(median of {res['fk_samples']} samples of 20000 calls)")
    rows = [("map_1deg", "1-degree map"), ("map_2p5deg", "2.5-degree map"),
            ("population", f"{res['population_wrists']} wrists at 2.5 deg"),
            ("newton_map_1deg", "1-degree map, Newton continuation")]
    for key, name in rows:
        if f"{key}_ms" not in res:
            continue
        goal = res["goals"].get(f"{key}_ratio")
        g = f"(goal <= {goal:g}x)" if goal else ""
        print(f"  {name:34s} {res[f'{key}_ms']:9.1f} ms  {res[f'{key}_points']:7d} points  "
              f"{res[f'{key}_per_point_us']:7.3f} us/point = {res[f'{key}_ratio']:6.2f}x FK {g}")
    print(f"  {res['population_wrists']} wrists at 2.5 deg total        "
          f"{res['population_seconds']:9.3f} s   (goal <= {GOALS['population_seconds']:g} s "
          f"for 200)")
    print("  goals met: " + ", ".join(f"{k}={v}" for k, v in res["met"].items()))


def main(argv: list[str] | None = None) -> int:
    """CLI: print the figures (or ``--json``); exit status 0."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0] if __doc__ else None)
    ap.add_argument("--quick", action="store_true",
                    help="1 repeat without warm-up, 20 wrists (proof of run)")
    ap.add_argument("--json", action="store_true", help="print the results as JSON")
    args = ap.parse_args(argv)
    res = measure(args.quick)
    if args.json:
        print(json.dumps(res, indent=2))
    else:
        _print(res)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())


def run(quick: bool = False) -> dict[str, Any]:
    """The ``tawex bench`` area: :func:`measure` as figures with their baselines."""
    from .common import figure

    r = measure(quick)
    fk = r["fk_us"]
    figs = [figure(f"1-degree map ({r['map_1deg_points']} points), per point",
                   r["map_1deg_per_point_us"], "us", "one framesForwardKinematics", fk,
                   "ratio <= 8"),
            figure(f"2.5-degree map ({r['map_2p5deg_points']} points), per point",
                   r["map_2p5deg_per_point_us"], "us", "one framesForwardKinematics", fk,
                   "ratio <= 10"),
            figure(f"population map ({r['population_wrists']} wrists at 2.5 deg), per point",
                   r["population_per_point_us"], "us", "one framesForwardKinematics", fk),
            figure(f"population map ({r['population_wrists']} wrists at 2.5 deg), total",
                   r["population_seconds"], "s",
                   f"{r['population_wrists']} x one 2.5-degree map",
                   r["population_wrists"] * r["map_2p5deg_ms"] * 1e-3,
                   "<= 4 s for 200 wrists")]
    if "newton_map_1deg_per_point_us" in r:
        figs.append(figure("1-degree map by Newton continuation (the old route), per point",
                           r["newton_map_1deg_per_point_us"], "us",
                           "one framesForwardKinematics", fk))
    return {"figures": figs, "details": r}
