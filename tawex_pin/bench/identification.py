"""Identification benchmark: one fit with the analytic and the finite-difference Jacobian.

The recordings are those of the Sec. 6.1 study (:func:`~tawex_pin.identification.synth.
training_variants` of random wrists: noise-free, noisy, filtered; 10 s at 200 Hz). Figures:
the median analytic fit against the median ``2-point`` fit of the same recordings, and the
slowest analytic fit against the same baseline (the issue's goal is on the slowest fit).
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from .common import figure

__all__ = ["run"]


def run(quick: bool = False) -> dict[str, Any]:
    """Run the fit benchmark (``quick``: one recording, one repeat; else the three variants
    of four wrists, best of three repeats each)."""
    from ..identification.fit import fit_wrist
    from ..identification.synth import random_wrist, training_variants

    rng = np.random.default_rng(123)
    n_wrists, repeats = (1, 1) if quick else (4, 3)
    recs = []
    for _ in range(n_wrists):
        recs += list(training_variants(rng, random_wrist(rng)).values())
    if quick:
        recs = recs[:1]
    times: dict[str, list[float]] = {}
    for kind in ("analytic", "2-point"):
        times[kind] = []
        for rec in recs:
            best = np.inf
            for _ in range(repeats):
                t0 = time.perf_counter()
                fit_wrist(rec, jacobian=kind, strict=False)
                best = min(best, time.perf_counter() - t0)
            times[kind].append(best)
    med = {k: float(np.median(v)) * 1e3 for k, v in times.items()}
    figs = [figure(f"one fit ({recs[0].n_samples} samples), analytic Jacobian, median",
                   med["analytic"], "ms", "finite-difference Jacobian, median", med["2-point"]),
            figure("slowest fit of these recordings, analytic Jacobian",
                   float(np.max(times["analytic"])) * 1e3, "ms",
                   "finite-difference Jacobian, median", med["2-point"], "<= 300 ms")]
    return {"figures": figs, "details": {"recordings": len(recs)}}
