"""Timing helpers and the one figure record of ``tawex bench``.

Every figure is a median measured in this process next to its baseline (measured in the same
run), so ratios survive a noisy machine better than absolute numbers.
"""

from __future__ import annotations

import math
import statistics
import time
from collections.abc import Callable
from typing import Any

__all__ = ["figure", "interleaved_call_us", "median_call_us", "median_us"]


def median_us(fn: Callable[[], Any], n: int, repeat: int = 5) -> float:
    """Median over ``repeat`` batches of the mean cost of ``fn()`` over ``n`` calls [µs]."""
    fn()
    vals = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(n):
            fn()
        vals.append((time.perf_counter() - t0) / n * 1e6)
    return statistics.median(vals)


def median_call_us(fn: Callable[[int], Any], n: int, warmup: int = 50) -> float:
    """Median of single ``fn(k)`` calls (``k`` increasing, for time-stamped updates) [µs]."""
    k = 0
    for _ in range(warmup):
        fn(k)
        k += 1
    ts = []
    for _ in range(n):
        t0 = time.perf_counter_ns()
        fn(k)
        ts.append(time.perf_counter_ns() - t0)
        k += 1
    return statistics.median(ts) / 1e3


def interleaved_call_us(fns: dict[str, Callable[[int], Any]], n: int, rounds: int = 10,
                        warmup: int = 50) -> dict[str, float]:
    """Median single-call cost of each ``fn(k)`` [µs], timed in turns.

    Each round times ``n // rounds`` calls of every function in turn, so a change of the
    machine's load during the measurement hits all of them alike (``k`` increases per
    function, for time-stamped updates).
    """
    ks = dict.fromkeys(fns, 0)
    for name, fn in fns.items():
        for _ in range(warmup):
            fn(ks[name])
            ks[name] += 1
    ts: dict[str, list[int]] = {name: [] for name in fns}
    per = max(n // rounds, 1)
    for _ in range(rounds):
        for name, fn in fns.items():
            k = ks[name]
            out = ts[name]
            for _ in range(per):
                t0 = time.perf_counter_ns()
                fn(k)
                out.append(time.perf_counter_ns() - t0)
                k += 1
            ks[name] = k
    return {name: statistics.median(v) / 1e3 for name, v in ts.items()}


def figure(name: str, value: float, unit: str, baseline: str | None = None,
           baseline_value: float | None = None, goal: str | None = None,
           ratio: float | None = None) -> dict[str, Any]:
    """One line of the benchmark: a value with its baseline of the same run and their ratio.

    Args:
        name: What is measured.
        value: Its median.
        unit: Unit of ``value`` and ``baseline_value``.
        baseline: What it is compared with.
        baseline_value: The baseline's median (same unit).
        goal: The issue's goal, as text (e.g. ``"ratio <= 1.5"``).
        ratio: ``value / baseline_value`` unless given (e.g. a real-time factor).
    """
    if ratio is None and baseline_value is not None and baseline_value != 0.0:
        ratio = value / float(baseline_value)
    out: dict[str, Any] = {"name": name, "value": float(value), "unit": unit}
    if baseline is not None:
        out["baseline"] = baseline
        out["baseline_value"] = None if baseline_value is None else float(baseline_value)
    if ratio is not None:
        out["ratio"] = float(ratio) if math.isfinite(ratio) else None
    if goal is not None:
        out["goal"] = goal
    return out


def format_figure(f: dict[str, Any]) -> str:
    """One text line: ``name: value unit | baseline value unit | ratio (goal)``."""
    def num(x: float | None) -> str:
        if x is None:
            return "-"
        return f"{x:.3g}" if (abs(x) < 0.01 or abs(x) >= 1e4) and x != 0 else f"{x:.2f}"

    line = f"  {f['name']}: {num(f['value'])} {f['unit']}"
    if "baseline" in f:
        line += f" | {f['baseline']}: {num(f['baseline_value'])} {f['unit']}"
    if f.get("ratio") is not None:
        line += f" | ratio {num(f['ratio'])}"
    if "goal" in f:
        line += f" (goal {f['goal']})"
    return line
