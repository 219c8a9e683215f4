"""Identification benchmark: one fit with the analytic and the finite-difference Jacobian.

The recordings are those of the Sec. 6.1 study (:func:`~tawex_pin.identification.synth.
training_variants` of random wrists: noise-free, noisy, filtered; 10 s at 200 Hz). Figures:
the median analytic fit against the median ``2-point`` fit of the same recordings, and the
slowest analytic fit against the same baseline (the issue's goal is on the slowest fit); the
median and slowest fit of the plain LM route (``LMSettings(newton_after=None)``, the route
before the variable-projection Newton stage) against the same baseline. The routes run
interleaved per recording. The details give the largest ``F_Θ`` evaluation counts of both.

Online identification (issue 13): one :meth:`~tawex_pin.identification.online.
OnlineWristEstimator.update` of the window re-linearisation estimator (the default), with
infinite memory on a 10 s filtered Sec. 6.1 recording (the robust study's setting) and with the
default 2 s memory on a 20 s drifting recording, each against the recursive Gauss-Newton update
(``OnlineSettings(chunk=0)``) on the same samples, in turns (every update of the recording in
order, restarting at its end, so frozen and moving stretches count as they occur).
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
    from ..identification.fit import LMSettings, fit_wrist
    from ..identification.synth import random_wrist, training_variants

    rng = np.random.default_rng(123)
    n_wrists, repeats = (1, 1) if quick else (4, 3)
    recs = []
    for _ in range(n_wrists):
        recs += list(training_variants(rng, random_wrist(rng)).values())
    if quick:
        recs = recs[:1]
    times: dict[str, list[float]] = {}
    nfev: dict[str, list[int]] = {}
    routes = {"analytic": ("analytic", LMSettings()), "2-point": ("2-point", LMSettings()),
              "plain": ("analytic", LMSettings(newton_after=None))}
    for kind in routes:
        times[kind], nfev[kind] = [], []
    for rec in recs:  # the routes interleaved per recording (a shared machine drifts)
        for kind, (jac, settings) in routes.items():
            best = np.inf
            for _ in range(repeats):
                t0 = time.perf_counter()
                m = fit_wrist(rec, jacobian=jac, settings=settings, strict=False)
                best = min(best, time.perf_counter() - t0)
            times[kind].append(best)
            nfev[kind].append(m.report_theta.nfev)
    med = {k: float(np.median(v)) * 1e3 for k, v in times.items()}
    figs = [figure(f"one fit ({recs[0].n_samples} samples), analytic Jacobian, median",
                   med["analytic"], "ms", "finite-difference Jacobian, median", med["2-point"]),
            figure("slowest fit of these recordings, analytic Jacobian",
                   float(np.max(times["analytic"])) * 1e3, "ms",
                   "finite-difference Jacobian, median", med["2-point"], "<= 300 ms"),
            figure("one fit, plain LM route (no Newton stage), median", med["plain"], "ms",
                   "finite-difference Jacobian, median", med["2-point"]),
            figure("slowest fit of these recordings, plain LM route (no Newton stage)",
                   float(np.max(times["plain"])) * 1e3, "ms",
                   "finite-difference Jacobian, median", med["2-point"])]
    figs += _online(quick)
    details = {"recordings": len(recs),
               "largest F_Theta evaluations, analytic": int(max(nfev["analytic"])),
               "largest F_Theta evaluations, plain LM route": int(max(nfev["plain"]))}
    return {"figures": figs, "details": details}


def _online(quick: bool) -> list[dict[str, Any]]:
    """Per-update cost of the online estimator against the recursive update (see above)."""
    import math

    from ..identification.drift import DriftSpec, drift_recording
    from ..identification.online import OnlineSettings, OnlineWristEstimator
    from ..identification.synth import random_wrist, training_variants
    from .common import interleaved_call_us

    rng = np.random.default_rng(5)
    rec = training_variants(rng, random_wrist(rng), duration=10.0)["filtered"]
    drec = drift_recording(113, DriftSpec(), noise="filtered", duration=20.0)

    def updates(est: OnlineWristEstimator, r: Any) -> Any:
        n = r.n_samples

        def f(k: int) -> None:
            k %= n
            if k == 0:
                est.reset()
            est.update(r.theta[k], r.d_w[k])

        return f

    cases = (("memory infinite, 10 s recording", math.inf, rec),
             ("memory 2 s, 20 s drifting recording", 2.0, drec))
    figs = []
    for label, memory, r in cases:
        fns = {"window": updates(OnlineWristEstimator(OnlineSettings(memory_s=memory)), r),
               "recursive": updates(OnlineWristEstimator(
                   OnlineSettings(memory_s=memory, chunk=0)), r)}
        us = interleaved_call_us(fns, n=200 if quick else 4000, rounds=2 if quick else 20,
                                 warmup=0)
        figs.append(figure(f"online update, window re-linearisation, {label}", us["window"],
                           "us", "recursive Gauss-Newton update (chunk 0)", us["recursive"],
                           "<= 200 us"))
    return figs
