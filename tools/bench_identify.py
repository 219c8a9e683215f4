#!/usr/bin/env python
"""Benchmark of the wrist identification (issue 4).

* one fit (both regressions, Eq. 57 defaults) on 10 s recordings at 200 Hz (2,000 samples),
  with the analytic Jacobian and with scipy's finite-difference Jacobian (``2-point``) in the
  same run, medians over several recordings and repeats; target < 0.5 s per analytic fit;
* the full Sec. 6.1 study (50 wrists × 3 variants × 20 tests, 50 re-trainings); target < 3 min.

Usage: ``python tools/bench_identify.py [--skip-study] [--quick] [--workers N] [--json]``.
Exits 1 if a target is missed.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time

import numpy as np

from tawex_pin.identification.fit import fit_wrist
from tawex_pin.identification.study import StudyConfig, run_study
from tawex_pin.identification.synth import random_wrist, training_variants

FIT_TARGET_S = 0.5
STUDY_TARGET_S = 180.0


def bench_fits(n_wrists: int = 4, repeats: int = 3) -> dict[str, float]:
    """Median wall time of one fit per Jacobian kind over noise-free/noisy/filtered recordings."""
    rng = np.random.default_rng(123)
    recs = []
    for _ in range(n_wrists):
        recs += list(training_variants(rng, random_wrist(rng)).values())
    out: dict[str, float] = {"n_samples": float(np.median([r.n_samples for r in recs]))}
    for kind in ("analytic", "2-point"):
        times, nfev = [], []
        for rec in recs:
            best = np.inf
            for _ in range(repeats):
                t0 = time.perf_counter()
                m = fit_wrist(rec, jacobian=kind, strict=False)
                best = min(best, time.perf_counter() - t0)
            times.append(best)
            nfev.append(m.report_d.nfev + m.report_theta.nfev)
        out[f"median_fit_s_{kind}"] = float(np.median(times))
        out[f"max_fit_s_{kind}"] = float(np.max(times))
        out[f"median_nfev_{kind}"] = float(np.median(nfev))
    out["speedup_analytic_vs_fd"] = out["median_fit_s_2-point"] / out["median_fit_s_analytic"]
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--skip-study", action="store_true", help="only the single-fit benchmark")
    ap.add_argument("--quick", action="store_true", help="the quick study instead of the full one")
    ap.add_argument("--workers", type=int, default=2, help="study worker processes (default 2)")
    ap.add_argument("--json", action="store_true", help="print the numbers as JSON")
    args = ap.parse_args(argv)

    res: dict[str, object] = {"fit": bench_fits()}
    fit = res["fit"]
    assert isinstance(fit, dict)
    ok = fit["median_fit_s_analytic"] < FIT_TARGET_S
    if not args.skip_study:
        cfg = StudyConfig.quick(workers=args.workers) if args.quick else \
            StudyConfig(workers=args.workers)
        with tempfile.TemporaryDirectory() as tmp:
            t0 = time.perf_counter()
            study = run_study(cfg, tmp, plots=True)
            total = time.perf_counter() - t0
        res["study"] = {"total_s": total, "workers": args.workers, "quick": args.quick,
                        "median_fit_time_s": study["timing"]["median_fit_time_s"],
                        "summary": {v: {q: study["summary"][v][q] for q in
                                        ("rmse_d_w_dot", "rmse_theta_y_dot", "rmse_J_eps_u")}
                                    for v in study["summary"]},
                        "findings": study["findings"]}
        ok &= args.quick or total < STUDY_TARGET_S
    res["ok"] = bool(ok)
    if args.json:
        print(json.dumps(res, indent=2))
    else:
        print(f"one fit, {fit['n_samples']:.0f} samples (median over recordings):")
        print(f"  analytic Jacobian : {fit['median_fit_s_analytic'] * 1e3:7.1f} ms "
              f"(max {fit['max_fit_s_analytic'] * 1e3:.1f} ms, "
              f"{fit['median_nfev_analytic']:.0f} evaluations)  target < {FIT_TARGET_S} s")
        print(f"  finite differences: {fit['median_fit_s_2-point'] * 1e3:7.1f} ms "
              f"(max {fit['max_fit_s_2-point'] * 1e3:.1f} ms, "
              f"{fit['median_nfev_2-point']:.0f} evaluations)")
        print(f"  speed-up analytic / FD: {fit['speedup_analytic_vs_fd']:.2f}x")
        if "study" in res:
            st = res["study"]
            assert isinstance(st, dict)
            print(f"study ({'quick' if args.quick else 'full'}): {st['total_s']:.1f} s on "
                  f"{st['workers']} workers  target < {STUDY_TARGET_S:.0f} s")
            for v, s in st["summary"].items():
                print(f"  {v:<11} d_w_dot median {s['rmse_d_w_dot']['median']:.3g} worst "
                      f"{s['rmse_d_w_dot']['worst']:.3g} m/s; theta_y_dot median "
                      f"{s['rmse_theta_y_dot']['median']:.3g} worst "
                      f"{s['rmse_theta_y_dot']['worst']:.3g} rad/s; J_eps_u median "
                      f"{s['rmse_J_eps_u']['median']:.3g}")
            for note in st["findings"]["notes"]:
                print("  -", note)
        print("OK" if ok else "TARGET MISSED")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
