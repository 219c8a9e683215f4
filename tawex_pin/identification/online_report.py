"""``tawex identify online``: run the online estimator over a recording, write trace and figure.

The trace NPZ (:func:`tawex_pin.fileio.save_npz`) holds ``t`` [s], ``params`` (M, 19) (the
parameter vector of :mod:`.physical`, SI units / rad), ``state`` (0 updating, 1 frozen,
2 rejected), ``trusted``, ``excitation`` [-], ``update_us`` (every sample) [µs] and, for a
synthetic recording, ``true_params`` (M, 19) of the (possibly drifting) true wrist in the fit's
gauge; ``summary`` is the JSON summary. The figure shows ``c_a``, ``d_S3`` [mm] and the angle of
``R_S3`` [deg] against time, with the truth dashed and the frozen spans shaded.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from ..fileio import ensure_dir, save_npz
from .data import Recording
from .drift import true_wrist_at
from .online import OnlineSettings
from .physical import PARAM_NAMES, canonical_gauge, pack_params
from .robust import run_online

__all__ = ["online_report", "plot_online"]


def online_report(rec: Recording, settings: OnlineSettings, out_dir: str | Path,
                  plot: bool = True) -> dict[str, Any]:
    """Run :func:`~.robust.run_online` on ``rec``; write ``online_trace.npz`` (and the PNG).

    Returns:
        The JSON-ready summary (final estimate, counts, timing, files, and the final error
        against the truth for synthetic recordings).
    """
    out = ensure_dir(out_dir)
    tr, est = run_online(rec, settings, every=max(1, round(settings.rate_hz / 20)))
    truth = None
    if rec.wrist() is not None:
        truth = np.array([pack_params(canonical_gauge(true_wrist_at(rec, float(t)))[0])
                          for t in tr["t"]])
    state = tr["state"]
    trusted = tr["trusted"]
    final = dict(zip(PARAM_NAMES, (float(v) for v in tr["params"][-1]), strict=True))
    summary: dict[str, Any] = {
        "recording": rec.source, "n_samples": rec.n_samples,
        "n_updates": int(est.n_updates), "n_rejected": int(est.n_rejected),
        "n_frozen": int(rec.n_samples - est.n_updates - est.n_rejected),
        "trusted_at_end": bool(trusted[-1]),
        "trusted_from_s": float(tr["t"][int(np.argmax(trusted))]) if trusted.any() else None,
        "median_update_us": float(np.median(tr["update_us"])),
        "p99_update_us": float(np.percentile(tr["update_us"], 99)),
        "settings": {"memory_s": settings.memory_s if math.isfinite(settings.memory_s)
                     else "inf", "window_s": settings.window_s,
                     "settle_s": settings.settle_s, "rate_hz": settings.rate_hz},
        "final": {"c_a": final["c_a"], "params": final},
        "fraction_frozen_trace": float(np.mean(state == 1)),
    }
    if truth is not None:
        err = tr["params"][-1] - truth[-1]
        summary["final_error_vs_truth"] = {
            "c_a": float(err[0]), "d_S3_mm": [float(v) * 1e3 for v in err[7:10]],
            "max_abs_d_mm": float(np.max(np.abs(err[1:10]))) * 1e3}
    arrays = dict(tr)
    if truth is not None:
        arrays["true_params"] = truth
    files = {"trace": str(save_npz(out / "online_trace.npz", arrays, {"summary": summary}))}
    if plot:
        files["figure"] = str(plot_online(tr, truth, out / "online.png", settings, rec.source))
    summary["files"] = files
    return summary


def plot_online(tr: dict[str, np.ndarray], truth: np.ndarray | None, path: str | Path,
                settings: OnlineSettings, source: str) -> Path:
    """Estimates of ``c_a``, ``d_S3`` and the ``R_S3`` angle against time (needs matplotlib)."""
    from ..plotting import pyplot, save_figure

    plt = pyplot()
    t = tr["t"]
    P = tr["params"]
    fig, axes = plt.subplots(3, 1, figsize=(8, 7.5), sharex=True)
    frozen = tr["state"] == 1

    def shade(ax: Any) -> None:
        if frozen.any():
            ax.fill_between(t, 0, 1, where=frozen, transform=ax.get_xaxis_transform(),
                            color="0.85", label="frozen (monitor)")

    ax = axes[0]
    shade(ax)
    ax.plot(t, P[:, 0], label="c_a estimate")
    if truth is not None:
        ax.plot(t, truth[:, 0], "--", label="c_a true")
    ax.set_ylabel("c_a [-]")
    ax.legend(loc="best", fontsize=8)
    ax = axes[1]
    shade(ax)
    for j, nm in enumerate("xyz"):
        line = ax.plot(t, P[:, 7 + j] * 1e3, label=f"d_S3,{nm} estimate")[0]
        if truth is not None:
            ax.plot(t, truth[:, 7 + j] * 1e3, "--", color=line.get_color(),
                    label=f"d_S3,{nm} true")
    ax.set_ylabel("d_S3 [mm]")
    ax.legend(loc="best", fontsize=7, ncol=2)
    ax = axes[2]
    shade(ax)
    ax.plot(t, np.degrees(np.linalg.norm(P[:, 16:19], axis=1)), label="|R_S3| estimate")
    if truth is not None:
        ax.plot(t, np.degrees(np.linalg.norm(truth[:, 16:19], axis=1)), "--",
                label="|R_S3| true")
    ax.set_ylabel("R_S3 angle [deg]")
    ax.set_xlabel("t [s]")
    ax.legend(loc="best", fontsize=8)
    mem = "inf" if math.isinf(settings.memory_s) else f"{settings.memory_s:g}"
    fig.suptitle(f"Online wrist identification of {Path(source).name}\n"
                 f"memory {mem} s, monitor window {settings.window_s:g} s, "
                 f"settle {settings.settle_s:g} s, {settings.rate_hz:g} Hz", fontsize=10)
    fig.tight_layout()
    return save_figure(fig, path)
