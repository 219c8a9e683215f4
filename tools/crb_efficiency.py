#!/usr/bin/env python
"""Monte-Carlo efficiency of the physical wrist fit against the Cramér-Rao bound (issue 13).

For each selected wrist of the robust study (``np.random.SeedSequence(seed).spawn(n)``, the
same wrists, training trajectory and 3 test trajectories as ``tawex identify robust-study``)
the physical MAP fit is run on ``K`` independent noise realisations of the same training
trajectory (realisation 0 is the study's own noise; realisation k >= 1 draws its noise from
``default_rng([seed, wrist, k])``), for the ``filtered`` variant (the study's) and the ``noisy``
variant. Reported per wrist and variant:

* ``rms``: ``sqrt(mean_k MSE_k) / RMS(θ̇_y)``, the fit's root-mean-square relative error over
  realisations, to be compared with the unbiased and the prior (Van Trees type) CRB of
  :func:`tawex_pin.identification.bounds.theta_y_dot_crb`;
* ``se``: standard error of ``rms`` (delta method on the mean of the squared errors);
* ``min``/``max`` over realisations;
* ``bias``: ``RMS_t(mean_k pred_k - truth) / RMS``, the systematic part (``rms² = bias² +
  spread²``);
* ``nf``: the fit on the noise-free recording of the same variant (the filtered one: the pure
  bias of the low-pass and of the prior).

Usage::

    python tools/crb_efficiency.py                     # wrists 3,6,9,17 + controls 2,12, K=5
    python tools/crb_efficiency.py --realisations 10   # the issue 13 table
    python tools/crb_efficiency.py --wrists 9 --realisations 30 --json
    python tools/crb_efficiency.py --filter-model off  # the fit without the filter model
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from typing import Any

import numpy as np

from tawex_pin.identification.bounds import theta_y_dot_crb
from tawex_pin.identification.physical import PhysicalFitSettings, fit_physical_recording
from tawex_pin.identification.robust import draw_study_wrist
from tawex_pin.identification.synth import add_noise, lowpass


def _pred(model: Any, tests: list[Any]) -> np.ndarray:
    return np.concatenate([model.predict_theta_y_dot(r.theta, r.theta_dot) for r in tests])


def study_wrist(i: int, ss: np.random.SeedSequence, seed: int, k_real: int, duration: float,
                variants: tuple[str, ...], settings: dict[str, PhysicalFitSettings]
                ) -> dict[str, Any]:
    """Bounds and Monte-Carlo figures of one wrist (see the module doc)."""
    wrist, tv, tests = draw_study_wrist(ss, duration)  # the robust study's draws
    truth = np.concatenate([r.theta_dot[:, 1] for r in tests])
    rms_true = float(np.sqrt(np.mean(truth**2)))
    a_true = tv["noisy"].theta_a_true
    row: dict[str, Any] = {
        "wrist": i, "c_a": wrist.c_a,
        "crb_unbiased": theta_y_dot_crb(wrist, a_true, tests)["rel_rmse_bound"],
        "crb_prior": theta_y_dot_crb(wrist, a_true, tests, prior=True)["rel_rmse_bound"]}
    clean = tv["noise_free"]
    for variant in variants:
        st = settings[variant]
        errs, preds = [], []
        for k in range(k_real):
            if k == 0:
                rec = tv[variant]
            else:
                noisy = add_noise(clean, np.random.default_rng([seed, i, k]))
                rec = noisy if variant == "noisy" else lowpass(noisy)
            p = _pred(fit_physical_recording(rec, st, strict=False), tests)
            preds.append(p)
            errs.append(float(np.sqrt(np.mean((p - truth) ** 2))) / rms_true)
        nf_rec = clean if variant == "noisy" else lowpass(clean)
        p_nf = _pred(fit_physical_recording(nf_rec, st, strict=False), tests)
        e = np.array(errs)
        rms = float(np.sqrt(np.mean(e**2)))
        row[variant] = {
            "rms": rms, "min": float(e.min()), "max": float(e.max()),
            # standard error of rms (delta method on the mean of e²)
            "rms_se": float(np.std(e**2, ddof=1) / math.sqrt(k_real) / (2 * rms))
            if k_real > 1 and rms > 0 else math.nan,
            "study_realisation": float(e[0]),
            "bias": float(np.sqrt(np.mean((np.mean(preds, axis=0) - truth) ** 2))) / rms_true,
            "noise_free": float(np.sqrt(np.mean((p_nf - truth) ** 2))) / rms_true,
            "errors": [float(v) for v in e]}
    return row


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--wrists", default="3,6,9,17,2,12",
                    help="comma-separated wrist indices of the robust study (default %(default)s)")
    ap.add_argument("--n-wrists", type=int, default=20, help="wrists spawned (default 20)")
    ap.add_argument("--seed", type=int, default=13, help="study seed (default 13)")
    ap.add_argument("--realisations", type=int, default=5,
                    help="K per wrist (default 5, ~2-3 min; the notes use 10 and 30)")
    ap.add_argument("--duration", type=float, default=10.0, help="training length [s]")
    ap.add_argument("--variants", default="filtered,noisy",
                    help="comma-separated: filtered, noisy (default %(default)s)")
    ap.add_argument("--filter-model", choices=("on", "off"), default="on",
                    help="PhysicalFitSettings.filter_model: fit the filtered variant through "
                         "its low-pass (on, the default) or as raw poses (off, the fit before)")
    ap.add_argument("--json", action="store_true", help="print JSON instead of the table")
    args = ap.parse_args(argv)
    if args.realisations < 1:
        ap.error(f"--realisations must be >= 1, got {args.realisations}")
    if not (math.isfinite(args.duration) and args.duration > 0):
        ap.error(f"--duration must be a positive number of seconds, got {args.duration}")
    wrists = [int(v) for v in args.wrists.split(",") if v.strip()]
    if any(not 0 <= w < args.n_wrists for w in wrists):
        ap.error(f"--wrists must lie in [0, {args.n_wrists})")
    variants = tuple(v.strip() for v in args.variants.split(",") if v.strip())
    if any(v not in ("filtered", "noisy") for v in variants):
        ap.error(f"--variants: use filtered and/or noisy, got {args.variants!r}")
    st = PhysicalFitSettings(filter_model=args.filter_model == "on")
    settings = {"noisy": st, "filtered": st}
    seeds = np.random.SeedSequence(args.seed).spawn(args.n_wrists)
    t0 = time.perf_counter()
    rows = [study_wrist(i, seeds[i], args.seed, args.realisations, args.duration, variants,
                        settings) for i in wrists]
    out = {"config": {"wrists": wrists, "seed": args.seed, "realisations": args.realisations,
                      "duration_s": args.duration, "variants": list(variants),
                      "filter_model": args.filter_model},
           "rows": rows, "elapsed_s": time.perf_counter() - t0}
    if args.json:
        json.dump(out, sys.stdout, indent=1)
        print()
        return 0
    pct = lambda v: f"{100 * v:6.2f}"  # noqa: E731
    head = "wrist   c_a  CRB_unb  CRB_pri"
    for v in variants:
        head += f" | {v[:4]}: rms  ±se     min    max   bias  nfree"
    print(head)
    for r in rows:
        line = f"{r['wrist']:5d} {r['c_a']:5.3f}  {pct(r['crb_unbiased'])}   {pct(r['crb_prior'])}"
        for v in variants:
            s = r[v]
            line += (f" |     {pct(s['rms'])} {pct(s['rms_se'])} {pct(s['min'])} {pct(s['max'])}"
                     f" {pct(s['bias'])} {pct(s['noise_free'])}")
        print(line)
    print(f"(percent of RMS(θ̇_y); K = {args.realisations}, {args.duration:g} s, "
          f"{out['elapsed_s']:.0f} s wall)")
    return 0 if all(math.isfinite(r[v]["rms"]) for r in rows for v in variants) else 1


if __name__ == "__main__":
    sys.exit(main())
