"""Issue 13 study: physical vs regression fits under Sec. 6.1 noise, online and drifting wrists.

:func:`run_robust_study` measures on ``n_wrists`` random Sec. 6.1 wrists, trained on one
recording of ``duration`` s (variant ``noisy`` or ``filtered``) and tested on ``n_test`` unseen
noise-free trajectories:

* relative RMSE of ``θ̇_y`` and ``ḋ_w`` (``RMSE / RMS(true)``) of the physical fit and of the
  paper regression;
* the relative Frobenius error of ``Ĵ_eps_u`` over the envelope,
  ``sqrt(Σ_poses |Ĵ - J|²_F / Σ_poses |J|²_F)`` at ``jacobian_poses`` poses of the first test
  trajectory (true ``J`` chained into Euler coordinates, :mod:`.jacobian`);
* the online estimator on the same training recording: its ``Ĵ_eps_u`` error after the whole
  recording against the offline fit's.

:func:`run_drift_study` runs the online estimator on drifting wrists (:mod:`.drift`) and measures
the error against the current true Jacobian and the lag (the time shift of the truth that best
matches the estimate). :func:`frozen_axis_check` checks that the monitor freezes when FE does
not move.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Sequence
from typing import Any

import numpy as np

from ..description.params import Params, WristParams, load_preset
from ..exceptions import ClosureError, IdentificationError, ParameterError
from .data import Recording
from .drift import DriftSpec, drift_recording, true_wrist_at
from .fit import FittedWristModel, fit_wrist
from .online import OnlineSettings, OnlineWristEstimator
from .physical import PhysicalFitSettings, PhysicalWristModel, fit_physical_recording
from .synth import (
    Trajectory,
    add_noise,
    lowpass,
    random_trajectory,
    random_wrist,
    render_recording,
    training_variants,
)

__all__ = ["draw_study_wrist", "frozen_axis_check", "jacobian_envelope_error",
           "relative_velocity_errors", "run_drift_study", "run_online", "run_robust_study"]


def _num(x: float) -> float | str:
    return x if math.isfinite(x) else str(x)


def relative_velocity_errors(model: Any, tests: Sequence[Recording]) -> dict[str, float]:
    """``RMSE/RMS(true)`` of ``θ̇_y`` and ``ḋ_w`` over noise-free test recordings [-]."""
    et, tt, ed, td = [], [], [], []
    for r in tests:
        assert r.theta_dot is not None and r.d_w_dot is not None
        et.append(model.predict_theta_y_dot(r.theta, r.theta_dot) - r.theta_dot[:, 1])
        tt.append(r.theta_dot[:, 1])
        ed.append(model.predict_d_w_dot(r.theta, r.theta_dot) - r.d_w_dot)
        td.append(r.d_w_dot)

    def rel(e: list[np.ndarray], t: list[np.ndarray]) -> float:
        v = math.sqrt(float(np.mean(np.concatenate(e) ** 2) / np.mean(np.concatenate(t) ** 2)))
        return v if math.isfinite(v) else math.nan

    return {"rel_rmse_theta_y_dot": rel(et, tt), "rel_rmse_d_w_dot": rel(ed, td)}


def _true_jacobians(params: Params, theta_a_star: np.ndarray
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    from ..kinematics.wrist import wrist_transform
    from ..rotations import euler_zyx_from_matrix
    from .jacobian import true_input_jacobian_euler

    J, th_e = true_input_jacobian_euler(params, theta_a_star)
    R, _ = wrist_transform(params.wrist, theta_a_star)
    return J, th_e, euler_zyx_from_matrix(R)


def jacobian_envelope_error(model: Any, params: Params, theta_a_star: np.ndarray,
                            truth: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
                            ) -> dict[str, float]:
    """Relative Frobenius error of ``Ĵ_eps_u`` over poses (physical or regression model).

    Returns:
        ``{"rel_frobenius": ..., "max_pose_rel": ...}`` [-] (``nan`` where the model fails).
    """
    from .jacobian import estimated_input_jacobian

    J, th_e, theta = truth if truth is not None else _true_jacobians(params, theta_a_star)
    try:
        if isinstance(model, FittedWristModel):
            Je = estimated_input_jacobian(model, params.exo, theta, th_e)
        else:
            Je = model.input_jacobian(params.exo, theta, th_e)
    except (IdentificationError, ClosureError):
        return {"rel_frobenius": math.nan, "max_pose_rel": math.nan}
    num = np.linalg.norm(Je - J, axis=(-2, -1))
    den = np.linalg.norm(J, axis=(-2, -1))
    out = {"rel_frobenius": float(np.sqrt(np.sum(num**2) / np.sum(den**2))),
           "max_pose_rel": float(np.max(num / den))}
    return {k: (v if math.isfinite(v) else math.nan) for k, v in out.items()}


def run_online(rec: Recording, settings: OnlineSettings | None = None,
               initial: Any | None = None, every: int = 20
               ) -> tuple[dict[str, np.ndarray], OnlineWristEstimator]:
    """Feed a recording sample by sample; return the trace (every ``every`` samples).

    Returns:
        ``(trace, estimator)``; the trace holds arrays ``t`` [s], ``params`` (M, 19),
        ``state`` (0 updating, 1 frozen, 2 rejected), ``trusted`` (bool), ``excitation`` [-],
        ``update_us`` (per-sample wall times [µs], all samples).
    """
    est = OnlineWristEstimator(settings, initial)
    code = {"updating": 0, "frozen": 1, "rejected": 2}
    ts, ps, st, tr, ex = [], [], [], [], []
    dt = np.empty(rec.n_samples)
    for k in range(rec.n_samples):
        t0 = time.perf_counter()
        s = est.update(rec.theta[k], rec.d_w[k], float(rec.t[k]))
        dt[k] = (time.perf_counter() - t0) * 1e6
        if k % every == every - 1 or k == rec.n_samples - 1:
            ts.append(s.t)
            ps.append(est.params())
            st.append(code[s.state])
            tr.append(s.trusted)
            ex.append(s.excitation)
    return {"t": np.array(ts), "params": np.array(ps), "state": np.array(st),
            "trusted": np.array(tr), "excitation": np.array(ex), "update_us": dt}, est


def draw_study_wrist(ss: np.random.SeedSequence, duration: float = 10.0, n_test: int = 3
                     ) -> tuple[WristParams, dict[str, Recording], list[Recording]]:
    """The draws of one wrist of :func:`run_robust_study`, in the study's order: the random
    Sec. 6.1 wrist, its training recording in every variant (:func:`~.synth.training_variants`
    of ``duration`` s) and ``n_test`` unseen noise-free test recordings.

    Returns:
        ``(wrist, variants, tests)``.
    """
    rng = np.random.default_rng(ss)
    wrist = random_wrist(rng)
    variants = training_variants(rng, wrist, duration=duration)
    return wrist, variants, [render_recording(wrist, random_trajectory(rng))
                             for _ in range(n_test)]


def _wrist_row(i: int, ss: np.random.SeedSequence, variant: str, duration: float, n_test: int,
               jacobian_poses: int, preset: str, online: OnlineSettings | None,
               physical: PhysicalFitSettings) -> dict[str, Any]:
    wrist, variants, tests = draw_study_wrist(ss, duration, n_test)
    train = variants[variant]
    params = dataclasses.replace(load_preset(preset), wrist=wrist)
    assert tests[0].theta_a_true is not None
    idx = np.linspace(0, tests[0].n_samples - 1, jacobian_poses).round().astype(int)
    truth = _true_jacobians(params, tests[0].theta_a_true[idx])
    row: dict[str, Any] = {"index": i, "c_a": wrist.c_a}
    t0 = time.perf_counter()
    phys = fit_physical_recording(train, physical, strict=False)
    row["physical_fit_s"] = time.perf_counter() - t0
    reg = fit_wrist(train, strict=False)
    row["physical_verdict"] = phys.verdict
    row["physical_c_a"] = phys.wrist.c_a
    for name, m in (("physical", phys), ("regression", reg)):
        for k, v in relative_velocity_errors(m, tests).items():
            row[f"{name}_{k}"] = v
        for k, v in jacobian_envelope_error(m, params, truth[2], truth).items():
            row[f"{name}_J_{k}"] = v
    if online is not None:
        tr, est = run_online(train, online)
        m_on = PhysicalWristModel(est.wrist())
        row["online_J_rel_frobenius"] = jacobian_envelope_error(m_on, params, truth[2],
                                                                truth)["rel_frobenius"]
        row["online_trusted_at_end"] = bool(tr["trusted"][-1])
        row["online_median_update_us"] = float(np.median(tr["update_us"]))
        row["online_over_offline"] = row["online_J_rel_frobenius"] / \
            row["physical_J_rel_frobenius"]
    return row


def run_robust_study(n_wrists: int = 20, seed: int = 13, variant: str = "filtered",
                     duration: float = 10.0, n_test: int = 3, jacobian_poses: int = 20,
                     preset: str = "paper", online: bool = True,
                     online_settings: OnlineSettings | None = None,
                     physical_settings: PhysicalFitSettings | None = None) -> dict[str, Any]:
    """The issue 13 offline/online study (see the module doc); JSON-ready result.

    The physical fit runs with ``physical_settings`` (default :class:`PhysicalFitSettings`,
    which takes the filtered samples as poses, like the online estimator;
    ``filter_model=True`` fits a filtered recording through its low-pass).

    The online estimator runs with ``online_settings`` (default: :class:`OnlineSettings` with
    ``memory_s = inf``, the setting for a wrist that does not change; the drift study uses the
    default 2 s memory).
    """
    on = (online_settings or OnlineSettings(memory_s=math.inf)) if online else None
    if n_wrists < 1 or n_test < 1 or jacobian_poses < 1:
        raise ParameterError("robust_study", "n_wrists, n_test and jacobian_poses must be >= 1")
    if variant not in ("noisy", "filtered", "noise_free"):
        raise ParameterError("robust_study.variant", f"use noisy, filtered or noise_free, got "
                             f"{variant!r}")
    phys = physical_settings or PhysicalFitSettings()
    t0 = time.perf_counter()
    seeds = np.random.SeedSequence(seed).spawn(n_wrists)
    rows = [_wrist_row(i, s, variant, duration, n_test, jacobian_poses, preset, on, phys)
            for i, s in enumerate(seeds)]
    keys = [k for k in rows[0] if isinstance(rows[0][k], float) and k not in ("c_a",)]
    summary = {k: {"median": float(np.nanmedian([r[k] for r in rows])),
                   "worst": float(np.nanmax([r[k] for r in rows]))} for k in keys}
    checks = {
        "physical_theta_y_dot_le_5pct_every_wrist":
            bool(all(r["physical_rel_rmse_theta_y_dot"] <= 0.05 for r in rows)),
        "physical_d_w_dot_le_2pct_every_wrist":
            bool(all(r["physical_rel_rmse_d_w_dot"] <= 0.02 for r in rows)),
        "physical_J_le_3pct_every_wrist":
            bool(all(r["physical_J_rel_frobenius"] <= 0.03 for r in rows)),
        "n_physical_theta_y_dot_over_5pct":
            int(sum(r["physical_rel_rmse_theta_y_dot"] > 0.05 for r in rows)),
    }
    if online:
        checks["online_within_1p5x_offline_every_wrist"] = bool(
            all(r["online_over_offline"] <= 1.5 for r in rows))
    return {"config": {"n_wrists": n_wrists, "seed": seed, "variant": variant,
                       "duration_s": duration, "n_test": n_test,
                       "jacobian_poses": jacobian_poses, "preset": preset,
                       "online_memory_s": None if on is None else _num(on.memory_s),
                       "online_settle_s": None if on is None else on.settle_s,
                       "physical_filter_model": phys.filter_model},
            "rows": rows, "summary": summary, "checks": checks,
            "elapsed_s": time.perf_counter() - t0}


def run_drift_study(n_wrists: int = 3, seed: int = 31, variant: str = "filtered",
                    duration: float = 60.0, spec: DriftSpec | None = None,
                    settings: OnlineSettings | None = None, n_poses: int = 6,
                    eval_every_s: float = 1.0, settle_s: float = 15.0,
                    preset: str = "paper") -> dict[str, Any]:
    """Online estimator on drifting wrists: error against the current true ``Ĵ_eps_u`` and lag.

    For every evaluation time ``t >= settle_s`` the estimate's ``Ĵ_eps_u`` at ``n_poses`` fixed
    poses is compared with the truth at ``t`` (relative Frobenius); the lag is the shift
    ``τ`` in [0, 5] s minimising the mean error against the truth at ``t - τ``.
    """
    spec = spec or DriftSpec()
    settings = settings or OnlineSettings()
    exo_params = load_preset(preset)
    rows: list[dict[str, Any]] = []
    for i in range(n_wrists):
        rec = drift_recording(seed + i, spec, noise=variant, duration=duration)
        tr, _ = run_online(rec, settings, every=round(eval_every_s * settings.rate_hz))
        rng = np.random.default_rng(seed + 1000 + i)
        poses = random_trajectory(rng, duration=10.0).theta_a[
            np.linspace(0, 1999, n_poses).round().astype(int)]
        times = tr["t"]
        sel = np.flatnonzero(times >= settle_s)
        cache: dict[float, tuple[np.ndarray, np.ndarray, np.ndarray]] = {}

        def truth(t: float, rec: Recording = rec, poses: np.ndarray = poses,
                  cache: dict[float, Any] = cache) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
            key = round(t, 6)
            if key not in cache:
                p = dataclasses.replace(exo_params, wrist=true_wrist_at(rec, t))
                cache[key] = _true_jacobians(p, poses)
            return cache[key]

        from .physical import unpack_params

        errs = []
        models = [PhysicalWristModel(unpack_params(tr["params"][k])) for k in sel]
        for k, m in zip(sel, models, strict=True):
            errs.append(jacobian_envelope_error(m, exo_params, poses, truth(float(times[k])))
                        ["rel_frobenius"])
        lags = np.arange(0.0, 5.01, eval_every_s)
        drifting = [j for j, k in enumerate(sel)
                    if spec.t_start <= times[k] <= spec.t_end + 5.0]
        mean_err = []
        for lag in lags:
            e = []
            for j in drifting:
                t = float(times[sel[j]]) - lag
                e.append(jacobian_envelope_error(models[j], exo_params, poses, truth(t))
                         ["rel_frobenius"])
            mean_err.append(float(np.mean(e)) if e else math.nan)
        drift_size = jacobian_envelope_error(PhysicalWristModel(true_wrist_at(rec, 0.0)),
                                             dataclasses.replace(
                                                 exo_params, wrist=true_wrist_at(rec, duration)),
                                             poses)["rel_frobenius"]
        rows.append({"index": i, "c_a_start": true_wrist_at(rec, 0.0).c_a,
                     "max_rel_error_after_settle": float(np.max(errs)),
                     "median_rel_error_after_settle": float(np.median(errs)),
                     "lag_s": float(lags[int(np.nanargmin(mean_err))]),
                     "jacobian_change_by_drift": drift_size,
                     "median_update_us": float(np.median(tr["update_us"])),
                     "errors": [float(e) for e in errs],
                     "times": [float(times[k]) for k in sel]})
    return {"config": {"n_wrists": n_wrists, "seed": seed, "variant": variant,
                       "duration_s": duration, "drift": spec.to_dict(),
                       "memory_s": settings.memory_s, "settle_s": settle_s},
            "rows": rows,
            "checks": {"within_5pct_every_time": bool(all(r["max_rel_error_after_settle"] <= 0.05
                                                          for r in rows)),
                       "lag_le_3s": bool(all(r["lag_s"] <= 3.0 for r in rows))}}


def frozen_axis_check(seed: int = 5, axis: int = 1, duration: float = 10.0,
                      settings: OnlineSettings | None = None) -> dict[str, Any]:
    """A recording where one wrist axis does not move (``axis`` 0 RUD, 1 FE): monitor verdict.

    Returns:
        ``frozen_fraction`` (after the first window), ``updates``, the last reason, and the
        estimate's finiteness.
    """
    rng = np.random.default_rng(seed)
    wrist = random_wrist(rng)
    tr = random_trajectory(rng, duration=duration)
    th = tr.theta_a.copy()
    thd = tr.theta_a_dot.copy()
    th[:, axis] = 0.05
    thd[:, axis] = 0.0
    rec = lowpass(add_noise(render_recording(wrist, Trajectory(tr.t, th, thd)), rng))
    est = OnlineWristEstimator(settings)
    states = []
    reason = ""
    for k in range(rec.n_samples):
        s = est.update(rec.theta[k], rec.d_w[k])
        states.append(s.state)
        reason = s.reason or reason
    n0 = int(est.settings.window_s * est.settings.rate_hz)
    after = states[n0:]
    return {"axis": "RUD" if axis == 0 else "FE",
            "frozen_fraction": sum(s == "frozen" for s in after) / max(len(after), 1),
            "updates": est.n_updates, "last_reason": reason, "trusted": est.trusted,
            "estimate_finite": bool(np.all(np.isfinite(est.params())))}
