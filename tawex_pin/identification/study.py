"""The regression study of paper Sec. 6.1 (Fig. 7, 8, 9).

For each of ``n_wrists`` random wrists (:func:`~.synth.random_wrist`) one random training
trajectory is rendered in the three variants ``noise_free``, ``noisy`` and ``filtered``
(:func:`~.synth.training_variants`); each variant is fitted (:func:`~.fit.fit_wrist`, Eq. 57
defaults) and evaluated on ``n_test`` new noise-free test trajectories by the RMSE of

* ``ḋ_w`` estimated as ``J_F,d(Θ) Θ̇`` from the true ``Θ, Θ̇`` [m/s], and
* ``θ̇_y`` estimated as ``J_F,Θ(Θ) [θ̇z, θ̇x]`` [rad/s],

as in the paper; in addition (not in the paper) the estimated ``Ĵ_eps_u`` is compared with the
true one (chained into Euler coordinates, see :mod:`.jacobian`) at ``jacobian_poses`` poses of
the first test trajectory.

The worst wrist (largest ``RMSE/median`` summed over ``ḋ_w`` and ``θ̇_y`` for the noisy variant)
is re-trained on ``n_retrain`` new training sets (Fig. 9); Fig. 8 shows its noisy training data
and one test trajectory, true against estimated velocities.

Seeding: one :class:`numpy.random.SeedSequence` per wrist and per re-training set, spawned from
``seed``; results do not depend on the number of worker processes. Work is spread over
processes with one :class:`concurrent.futures.ProcessPoolExecutor` for both stages.
"""

from __future__ import annotations

import dataclasses
import math
import os
import time
from collections.abc import Mapping, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any, cast

import numpy as np

from ..description.params import Params, WristParams, load_preset
from ..exceptions import ClosureError, DependencyError, IdentificationError, ParameterError
from ..fileio import atomic_path, ensure_dir
from ..plotting import save_figure
from ..progress import Progress
from .data import Recording, wrist_from_dict, wrist_to_dict
from .fit import FittedWristModel, LMSettings, fit_wrist
from .models import ConstraintModel, TranslationModel
from .synth import VARIANTS, random_trajectory, random_wrist, render_recording, training_variants

__all__ = [
    "StudyConfig",
    "evaluate_velocities",
    "plot_fig7",
    "plot_fig8",
    "plot_fig9",
    "plot_study",
    "run_study",
    "study_summary",
]

QUANTITIES = ("rmse_d_w_dot", "rmse_theta_y_dot")


@dataclass(frozen=True)
class StudyConfig:
    """Settings of the Sec. 6.1 study.

    Attributes:
        n_wrists: Random wrists (paper: 50).
        n_test: Test trajectories per fit (paper: 20).
        n_retrain: Re-training sets for the worst wrist, Fig. 9 (paper: 50).
        duration: Trajectory length [s] (10).
        rate: Sampling rate [Hz] (200).
        seed: Root seed.
        workers: Worker processes (``None``: all cores; 1: in-process).
        jacobian_poses: Poses per wrist for the ``Ĵ_eps_u`` comparison (0: skip).
        preset: Parameter preset of the exoskeleton used for ``J_eps_u`` (when ``params`` is
            not given).
        params: Parameters (overrides ``preset``): their exoskeleton is used for
            ``J_eps_u`` and their wrist is the base around which the random wrists are drawn.
        held: Wrist fields held at the value of the base wrist instead of drawn (the ones a
            user set, e.g. ``("c_a",)``).
        translation: ``F_d`` structure (Eq. 57 default).
        constraint: ``F_Θ`` structure (Eq. 57 default).
        settings: LM settings.
    """

    n_wrists: int = 50
    n_test: int = 20
    n_retrain: int = 50
    duration: float = 10.0
    rate: float = 200.0
    seed: int = 2020
    workers: int | None = None
    jacobian_poses: int = 20
    preset: str = "paper"
    params: Params | None = None
    held: tuple[str, ...] = ()
    translation: TranslationModel = field(default_factory=TranslationModel)
    constraint: ConstraintModel = field(default_factory=ConstraintModel)
    settings: LMSettings = field(default_factory=LMSettings)

    def __post_init__(self) -> None:
        for nm in ("n_wrists", "n_test"):
            if int(getattr(self, nm)) < 1:
                raise ParameterError(f"study.{nm}", "must be at least 1")
        if self.n_retrain < 0 or self.jacobian_poses < 0:
            raise ParameterError("study", "n_retrain and jacobian_poses must be >= 0")
        if self.workers is not None and self.workers < 1:
            raise ParameterError("study.workers", "must be at least 1")
        if isinstance(self.seed, bool) or int(self.seed) != self.seed or self.seed < 0:
            raise ParameterError("study.seed", f"must be an integer >= 0, got {self.seed!r}")

    @classmethod
    def quick(cls, **kw: Any) -> StudyConfig:
        """A small study for smoke tests and ``reproduce --quick`` (6 wrists, 5 tests, 6 sets)."""
        base: dict[str, Any] = {"n_wrists": 6, "n_test": 5, "n_retrain": 6, "jacobian_poses": 8}
        base.update(kw)
        return cls(**base)

    def base_params(self) -> Params:
        """``params``, or the ``preset`` loaded (once per configuration: every wrist, its
        ``J_eps_u`` poses and the JSON ask for it; ``Params`` are frozen)."""
        return self.params if self.params is not None else self._preset_params

    @cached_property
    def _preset_params(self) -> Params:
        return load_preset(self.preset)

    def draw_wrist(self, rng: np.random.Generator) -> WristParams:
        """One random wrist of the study around the base wrist (``held`` fields kept)."""
        return random_wrist(rng, base=self.base_params().wrist, held=self.held)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready settings (``params`` as the preset-file layout)."""
        d = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)
             if f.name not in ("translation", "constraint", "settings", "params")}
        d["params"] = self.base_params().to_dict()
        d["held"] = list(self.held)
        d["translation"] = self.translation.to_dict()
        d["constraint"] = self.constraint.to_dict()
        d["settings"] = dataclasses.asdict(self.settings)
        return d


# --------------------------------------------------------------------------------------------
# Evaluation
# --------------------------------------------------------------------------------------------


def evaluate_velocities(model: FittedWristModel, tests: Sequence[Recording]) -> dict[str, float]:
    """RMSE of the velocity estimates over noise-free test recordings (Sec. 6.1, Fig. 7).

    ``ḋ_w`` is estimated from the full ``Θ̇`` (``J_F,d Θ̇``) and ``θ̇_y`` from ``[θ̇z, θ̇x]``
    (``J_F,Θ``). The RMSE is over all samples (and the three components of ``ḋ_w``) of all
    recordings.

    Returns:
        ``{"rmse_d_w_dot": [m/s], "rmse_theta_y_dot": [rad/s]}`` (``nan`` if a prediction is
        not finite, e.g. where the fitted constraint is degenerate).

    Raises:
        IdentificationError: a test recording without velocity columns.
    """
    sd = st = 0.0
    nd = nt = 0
    for rec in tests:
        if rec.theta_dot is None or rec.d_w_dot is None:
            raise IdentificationError(f"{rec.source}: evaluation needs the velocity columns")
        ed = model.predict_d_w_dot(rec.theta, rec.theta_dot) - rec.d_w_dot
        et = model.predict_theta_y_dot(rec.theta, rec.theta_dot) - rec.theta_dot[:, 1]
        sd += float(np.sum(ed**2))
        st += float(np.sum(et**2))
        nd += ed.size
        nt += et.size
    out = {"rmse_d_w_dot": math.sqrt(sd / nd), "rmse_theta_y_dot": math.sqrt(st / nt)}
    return {k: (v if math.isfinite(v) else math.nan) for k, v in out.items()}


def _tests(rng: np.random.Generator, wrist: WristParams, cfg: StudyConfig) -> list[Recording]:
    return [render_recording(wrist, random_trajectory(rng, cfg.duration, cfg.rate))
            for _ in range(cfg.n_test)]


def _jacobian_errors(models: Mapping[str, FittedWristModel], wrist: WristParams,
                     test: Recording, cfg: StudyConfig) -> dict[str, float | None]:
    """RMSE of ``Ĵ_eps_u`` per variant at ``cfg.jacobian_poses`` poses of ``test``."""
    if cfg.jacobian_poses == 0 or test.theta_a_true is None:
        return {v: None for v in models}
    from .jacobian import estimated_input_jacobian, true_input_jacobian_euler

    params = dataclasses.replace(cfg.base_params(), wrist=wrist)
    idx = np.linspace(0, test.n_samples - 1, cfg.jacobian_poses).round().astype(int)
    try:
        J_true, th_e = true_input_jacobian_euler(params, test.theta_a_true[idx])
    except ClosureError:
        return {v: None for v in models}
    out: dict[str, float | None] = {}
    for v, m in models.items():
        try:
            J = estimated_input_jacobian(m, params.exo, test.theta[idx], th_e)
            err = float(np.sqrt(np.mean((J - J_true) ** 2)))
            out[v] = err if math.isfinite(err) else None
        except (IdentificationError, ClosureError):
            out[v] = None
    return out


def _fit_and_evaluate(train: Mapping[str, Recording], tests: list[Recording],
                      wrist: WristParams, cfg: StudyConfig) -> dict[str, Any]:
    models: dict[str, FittedWristModel] = {}
    res: dict[str, Any] = {q: {} for q in QUANTITIES}
    res.update({"verdict": {}, "success": {}, "fit_time_s": {}})
    for v in VARIANTS:
        t0 = time.perf_counter()
        m = fit_wrist(train[v], cfg.translation, cfg.constraint, settings=cfg.settings,
                      strict=False)
        res["fit_time_s"][v] = time.perf_counter() - t0
        models[v] = m
        ev = evaluate_velocities(m, tests)
        for q in QUANTITIES:
            res[q][v] = ev[q]
        res["verdict"][v] = m.verdict
        res["success"][v] = m.success
    res["rmse_J_eps_u"] = _jacobian_errors(models, wrist, tests[0], cfg)
    return res


def _wrist_task(args: tuple[int, np.random.SeedSequence, StudyConfig]) -> dict[str, Any]:
    i, ss, cfg = args
    rng = np.random.default_rng(ss)
    wrist = cfg.draw_wrist(rng)
    train = training_variants(rng, wrist, duration=cfg.duration, rate=cfg.rate)
    tests = _tests(rng, wrist, cfg)
    out = _fit_and_evaluate(train, tests, wrist, cfg)
    out.update({"index": i, "c_a": wrist.c_a, "wrist": wrist_to_dict(wrist)})
    return out


def _retrain_task(args: tuple[int, np.random.SeedSequence, dict[str, Any], StudyConfig]
                  ) -> dict[str, Any]:
    i, ss, wd, cfg = args
    wrist = wrist_from_dict(wd)
    rng = np.random.default_rng(ss)
    train = training_variants(rng, wrist, duration=cfg.duration, rate=cfg.rate)
    tests = _tests(rng, wrist, cfg)
    out = _fit_and_evaluate(train, tests, wrist, cfg)
    out["index"] = i
    return out


def _map(fn: Any, tasks: list[Any], pool: ProcessPoolExecutor | None, workers: int,
         desc: str = "study") -> list[dict[str, Any]]:
    """``fn`` over ``tasks`` in order, in ``pool`` (or here, without one or for one task)."""
    out: list[dict[str, Any]] = []
    with Progress(len(tasks), desc, "fit set") as bar:
        if pool is None or len(tasks) <= 1:
            for t in tasks:
                out.append(fn(t))
                bar.update()
            return out
        for r in pool.map(fn, tasks, chunksize=max(1, len(tasks) // (4 * workers))):
            out.append(r)
            bar.update()
    return out


def _worker_pool(workers: int, n_tasks: int) -> ProcessPoolExecutor | None:
    """One process pool for both stages of the study (``None`` when serial).

    The modules a task imports lazily (``scipy.optimize`` for the fits, ``scipy.signal`` for
    the low-pass of the ``filtered`` variant, ~1 s together) are imported here first, so
    forked workers inherit them instead of each importing them again.
    """
    if workers <= 1 or n_tasks <= 1:
        return None
    import scipy.optimize
    import scipy.signal  # noqa: F401

    return ProcessPoolExecutor(max_workers=min(workers, n_tasks))


def _stats(rows: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for v in VARIANTS:
        d: dict[str, Any] = {}
        for q in (*QUANTITIES, "rmse_J_eps_u"):
            x = np.array([np.nan if r[q][v] is None else r[q][v] for r in rows], dtype=float)
            ok = x[np.isfinite(x)]
            d[q] = {"median": float(np.median(ok)) if ok.size else None,
                    "worst": float(np.max(ok)) if ok.size else None,
                    "mean": float(np.mean(ok)) if ok.size else None,
                    "n_finite": int(ok.size)}
        d["n_success"] = int(sum(bool(r["success"][v]) for r in rows))
        d["verdicts"] = {k: int(sum(r["verdict"][v] == k for r in rows))
                         for k in ("identifiable", "poorly_conditioned", "unidentifiable")}
        d["median_fit_time_s"] = float(np.median([r["fit_time_s"][v] for r in rows]))
        out[v] = d
    return out


def _frac(rows: Sequence[Mapping[str, Any]], q: str, better: str, worse: str) -> float:
    n = sum(1 for r in rows if r[q][better] is not None and r[q][worse] is not None
            and r[q][better] < r[q][worse])
    return n / max(len(rows), 1)


def _findings(rows: Sequence[Mapping[str, Any]], stats: Mapping[str, Any],
              fig9: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    def med(v: str, q: str) -> float:
        m = stats[v][q]["median"]
        return math.inf if m is None else float(m)

    f: dict[str, Any] = {}
    for q, short in (("rmse_d_w_dot", "d_w_dot"), ("rmse_theta_y_dot", "theta_y_dot")):
        f[f"noise_free_best_{short}"] = bool(med("noise_free", q) < med("noisy", q)
                                              and med("noise_free", q) < med("filtered", q))
        f[f"filtering_helps_{short}"] = bool(med("filtered", q) < med("noisy", q))
        f[f"fraction_noise_free_beats_noisy_{short}"] = _frac(rows, q, "noise_free", "noisy")
        f[f"fraction_filtered_beats_noisy_{short}"] = _frac(rows, q, "filtered", "noisy")
        if fig9:
            f[f"fig9_fraction_noise_free_beats_noisy_{short}"] = _frac(fig9, q, "noise_free",
                                                                        "noisy")
    notes = []
    if f["noise_free_best_d_w_dot"] and f["noise_free_best_theta_y_dot"]:
        notes.append("paper finding holds: the noise-free fits are the best (medians).")
    else:
        notes.append("paper finding 'noise-free best' does NOT hold for every quantity here: "
                     "with R_S up to 10 degrees and d_S2 != 0 the Eq. 57 models (F_d,1 only; "
                     "Eq. 44 constraint) cannot represent the wrists exactly, so model error "
                     "rather than noise dominates some RMSEs.")
    if f["filtering_helps_theta_y_dot"]:
        notes.append("paper finding holds: filtering improves the Euler-angle constraint "
                     "regression (median RMSE of theta_y_dot, filtered < noisy).")
    else:
        notes.append("paper finding 'filtering helps the constraint regression' does NOT hold "
                     "here (median RMSE of theta_y_dot, filtered >= noisy).")
    f["notes"] = notes
    return f


def _worst_index(rows: Sequence[Mapping[str, Any]]) -> int:
    """Largest ``Σ_q RMSE_q / median_q`` over the noisy-variant RMSEs (nan counts as worst)."""
    score = np.zeros(len(rows))
    for q in QUANTITIES:
        x = np.array([r[q]["noisy"] for r in rows], dtype=float)
        med = np.nanmedian(x) if np.any(np.isfinite(x)) else 1.0
        score += np.where(np.isfinite(x), x / med, np.inf)
    return int(np.argmax(score))


def _fig8_traces(row: Mapping[str, Any], cfg: StudyConfig, ss: np.random.SeedSequence
                 ) -> dict[str, np.ndarray]:
    """Recreate the worst wrist's training data and first test trajectory from ``ss``, the
    seed its :func:`_wrist_task` drew from (the same draws, so the same wrist: checked).

    Raises:
        IdentificationError: the recreated wrist is not ``row``'s (a wrong seed).
    """
    rng = np.random.default_rng(ss)
    wrist = cfg.draw_wrist(rng)
    if wrist_to_dict(wrist) != row["wrist"]:
        raise IdentificationError(f"Fig. 8: the recreated wrist (c_a = {wrist.c_a:.4g}) is not "
                                  f"the worst wrist {row['index']} (c_a = {row['c_a']:.4g})")
    train = training_variants(rng, wrist, duration=cfg.duration, rate=cfg.rate)
    test = _tests(rng, wrist, dataclasses.replace(cfg, n_test=1))[0]
    out: dict[str, np.ndarray] = {
        "train_t": train["noisy"].t, "train_theta": train["noisy"].theta,
        "train_d_w": train["noisy"].d_w, "test_t": test.t,
    }
    assert test.theta_dot is not None and test.d_w_dot is not None
    out["true_theta_y_dot"] = test.theta_dot[:, 1]
    out["true_d_w_dot"] = test.d_w_dot
    for v in VARIANTS:
        m = fit_wrist(train[v], cfg.translation, cfg.constraint, settings=cfg.settings,
                      strict=False)
        out[f"est_theta_y_dot_{v}"] = m.predict_theta_y_dot(test.theta, test.theta_dot)
        out[f"est_d_w_dot_{v}"] = m.predict_d_w_dot(test.theta, test.theta_dot)
    return out


def run_study(cfg: StudyConfig | None = None, out_dir: str | Path | None = None,
              plots: bool = True) -> dict[str, Any]:
    """Run the Sec. 6.1 study; optionally write ``study.json``, ``fig8_traces.npz`` and PNGs.

    Args:
        cfg: Settings (default: the paper's sizes).
        out_dir: Output directory (nothing is written when ``None``).
        plots: Write ``fig7.png``, ``fig8.png``, ``fig9.png`` (needs matplotlib).

    Returns:
        The JSON-ready result (see ``docs/identification.md``).

    Raises:
        DependencyError: ``plots`` without matplotlib.
    """
    cfg = cfg or StudyConfig()
    workers = cfg.workers or os.cpu_count() or 1
    t0 = time.perf_counter()
    root = np.random.SeedSequence(cfg.seed)
    ss_wrists, ss_retrain = root.spawn(2)
    # (spawn is stateful: the wrists' seeds are kept for Fig. 8, not spawned again)
    wrist_seeds = ss_wrists.spawn(cfg.n_wrists)
    pool = _worker_pool(workers, max(cfg.n_wrists, cfg.n_retrain))
    try:
        rows = _map(_wrist_task, [(i, s, cfg) for i, s in enumerate(wrist_seeds)], pool,
                    workers, "study: wrists")
        worst = _worst_index(rows)
        fig9 = _map(_retrain_task, [(i, s, rows[worst]["wrist"], cfg)
                                    for i, s in enumerate(ss_retrain.spawn(cfg.n_retrain))],
                    pool, workers, "study: re-training (Fig. 9)")
    finally:
        if pool is not None:
            pool.shutdown()
    stats = _stats(rows)
    result: dict[str, Any] = {
        "config": cfg.to_dict(), "variants": list(VARIANTS),
        "units": {"rmse_d_w_dot": "m/s", "rmse_theta_y_dot": "rad/s", "rmse_J_eps_u": "rad/rad"},
        "summary": stats, "per_wrist": rows,
        "worst_wrist": {"index": worst, "c_a": rows[worst]["c_a"],
                        "criterion": "largest sum over d_w_dot and theta_y_dot of the noisy "
                                     "variant's RMSE / median RMSE"},
        "fig9": {"per_set": fig9, "summary": _stats(fig9) if fig9 else None},
        "findings": _findings(rows, stats, fig9),
    }
    result["timing"] = {"total_s": time.perf_counter() - t0, "workers": workers,
                        "median_fit_time_s": float(np.median(
                            [r["fit_time_s"][v] for r in rows for v in VARIANTS]))}
    if out_dir is not None:
        from ..fileio import write_json

        out = ensure_dir(out_dir)
        traces = _fig8_traces(rows[worst], cfg, wrist_seeds[worst])
        with atomic_path(out / "fig8_traces.npz") as tmp:
            np.savez(tmp, **cast(dict[str, Any], traces))
        files = {"json": "study.json", "fig8_traces": "fig8_traces.npz"}
        if plots:
            files.update({"fig7": "fig7.png", "fig8": "fig8.png", "fig9": "fig9.png"})
        result["files"] = files
        result["timing"]["total_s"] = time.perf_counter() - t0
        write_json(out / "study.json", result)
        if plots:
            plot_study(out)
    return result


# --------------------------------------------------------------------------------------------
# Figures (drawn from the saved results)
# --------------------------------------------------------------------------------------------

_STYLE = {"noise_free": ("x", "k", "zero-noise"), "noisy": ("o", "r", "noisy"),
          "filtered": ("s", "b", "low-pass filtered")}


def _figure(*args: Any, **kw: Any) -> Any:
    try:
        from matplotlib.figure import Figure
    except ImportError as exc:
        raise DependencyError("plotting needs matplotlib: pip install matplotlib "
                              "(or pip install 'tawex-pin[plot]')") from exc
    return Figure(*args, **kw)


def _rmse_panels(rows: Sequence[Mapping[str, Any]], path: Path, title: str, xlabel: str) -> None:
    fig = _figure(figsize=(9, 6), layout="constrained")
    axes = fig.subplots(2, 1, sharex=True)
    idx = np.arange(1, len(rows) + 1)
    for ax, q, scale, lab in ((axes[0], "rmse_d_w_dot", 100.0, "RMSE of ḋ_w [cm/s]"),
                              (axes[1], "rmse_theta_y_dot", 1.0, "RMSE of θ̇_y [rad/s]")):
        for v in VARIANTS:
            m, c, name = _STYLE[v]
            y = np.array([np.nan if r[q][v] is None else r[q][v] for r in rows], float) * scale
            ax.semilogy(idx, y, linestyle="none", marker=m, color=c, label=name,
                        mfc="none" if m != "x" else c)
        ax.set_ylabel(lab)
        ax.grid(True, which="both", alpha=0.3)
        ax.margins(x=0.05, y=0.12)  # no marker on the frame
    from matplotlib.ticker import MaxNLocator

    axes[1].xaxis.set_major_locator(MaxNLocator(integer=True))
    axes[0].set_title(title)
    axes[0].legend(loc="center left", bbox_to_anchor=(1.0, 0.5), fontsize=8)
    axes[1].set_xlabel(xlabel)
    save_figure(fig, path, dpi=120)


def _run_info(result: Mapping[str, Any]) -> str:
    """The study's parameters for a figure title (preset, held fields, seed, sizes)."""
    cfg = result.get("config", {})
    name = (cfg.get("params") or {}).get("name") or cfg.get("preset", "?")
    held = cfg.get("held") or []
    return (f"preset {name}" + (f" (held: {', '.join(held)})" if held else "")
            + f", seed {cfg.get('seed', '?')}, {cfg.get('n_test', '?')} test trajectories of "
            f"{cfg.get('duration', '?')} s")


def plot_fig7(result: Mapping[str, Any], path: str | Path) -> Path:
    """Fig. 7: per-wrist RMSE of (a) ``ḋ_w`` and (b) ``θ̇_y``, three data variants."""
    p = Path(path)
    _rmse_panels(result["per_wrist"], p, "Fig. 7: regression error on random wrists\n"
                 + _run_info(result), "random wrist no.")
    return p


def plot_fig9(result: Mapping[str, Any], path: str | Path) -> Path:
    """Fig. 9: the worst wrist re-trained on new training sets."""
    p = Path(path)
    w = result["worst_wrist"]
    _rmse_panels(result["fig9"]["per_set"], p,
                 f"Fig. 9: wrist no. {w['index'] + 1} (c_a = {w['c_a']:.2f}) on new training "
                 f"sets\n{_run_info(result)}",
                 "training set no.")
    return p


def plot_fig8(traces: Mapping[str, np.ndarray], path: str | Path, title: str = "") -> Path:
    """Fig. 8: training regressors (a) ``Θ``, (b) ``d_w``; true vs estimated (c) ``θ̇_y``,
    (d-f) ``ḋ_w`` x, y, z on one test trajectory."""
    p = Path(path)
    fig = _figure(figsize=(10, 9), layout="constrained")
    ax = fig.subplots(3, 2)
    t = traces["train_t"]
    for k, nm in enumerate(("θx", "θy", "θz")):
        ax[0, 0].plot(t, np.degrees(traces["train_theta"][:, k]), lw=0.8, label=nm)
        ax[0, 1].plot(t, 100 * traces["train_d_w"][:, k], lw=0.8, label=nm.replace("θ", "d_"))
    ax[0, 0].set(title="(a) training Θ (noisy)", xlabel="t [s]", ylabel="[deg]")
    ax[0, 1].set(title="(b) training d_w (noisy)", xlabel="t [s]", ylabel="[cm]")
    tt = traces["test_t"]
    panels: list[tuple[Any, str, int | None, str, float]] = [
        (ax[1, 0], "theta_y_dot", None, "(c) θ̇_y [rad/s]", 1.0)] + [
        (a, "d_w_dot", k, f"({'def'[k]}) ḋ_w,{'xyz'[k]} [cm/s]", 100.0)
        for a, k in ((ax[1, 1], 0), (ax[2, 0], 1), (ax[2, 1], 2))]
    for a, key, comp, lab, sc in panels:
        true = traces[f"true_{key}"] if comp is None else traces[f"true_{key}"][:, comp]
        a.plot(tt, sc * true, "k-", lw=1.2, label="true")
        for v in VARIANTS:
            est = traces[f"est_{key}_{v}"] if comp is None else traces[f"est_{key}_{v}"][:, comp]
            a.plot(tt, sc * est, "--", lw=0.9, color=_STYLE[v][1], label=f"est. ({_STYLE[v][2]})")
        a.set(title=lab, xlabel="t [s]")
    for a in ax.flat:
        a.grid(True, alpha=0.3)
        a.legend(fontsize=7, loc="upper right")
    if title:
        fig.suptitle(title)
    return save_figure(fig, p)


def plot_study(out_dir: str | Path) -> list[Path]:
    """Redraw Fig. 7, 8, 9 from ``study.json`` and ``fig8_traces.npz`` in ``out_dir``.

    Raises:
        DependencyError: without matplotlib.
        IdentificationError: missing result files.
    """
    import json

    out = Path(out_dir)
    try:
        result = json.loads((out / "study.json").read_text())
        with np.load(out / "fig8_traces.npz") as z:
            traces = {k: z[k] for k in z.files}
    except (OSError, ValueError) as exc:
        raise IdentificationError(f"{out}: cannot read the study results: {exc}") from exc
    w = result["worst_wrist"]
    return [plot_fig7(result, out / "fig7.png"),
            plot_fig8(traces, out / "fig8.png",
                      f"Fig. 8: wrist no. {w['index'] + 1} (c_a = {w['c_a']:.2f}); "
                      f"{_run_info(result)}"),
            plot_fig9(result, out / "fig9.png")]


def study_summary(result: dict[str, Any]) -> dict[str, Any]:
    """The headline part of a :func:`run_study` result (summary, findings, worst wrist,
    timing, files)."""
    return {k: result[k] for k in ("summary", "findings", "worst_wrist", "timing")
            if k in result} | {"files": result.get("files", {})}
