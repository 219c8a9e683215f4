"""``tawex reproduce``: every analysis of the paper into one directory, as an explicit list of
steps (:data:`STEPS`), each run on the parameters the user gave.

Steps: the URDFs (Sec. 2), Fig. 5 (Sec. 4.1), the dynamics runs and the MuJoCo twin (Sec. 3,
Fig. 11), the identification study (Sec. 6.1, Fig. 7-9), the control simulations (Sec. 6.2,
Fig. 12-13), the five Fig. 2 poses in the 3D view and a small design optimisation
(issue 12). ``summary.json`` records each step's
status, wall time, preset and headline numbers; it is written only when every step has run, and
a stale one is removed first, so an interrupted run never leaves a summary claiming success.

The steps are independent (each writes its own files), so ``jobs > 1`` runs them concurrently
on worker processes (:mod:`.reproduce_worker`), the short steps first and then the longest
(:func:`schedule`, by :attr:`Step.cost`); every step computes what it computes with
``jobs = 1`` (the steps of :data:`STEPS` in this order, in this process). Inside a worker a
step's own process pool (the identification study, the design optimisation) gets
``cpus // jobs`` processes, and every worker runs one BLAS/OpenMP thread, so ``jobs`` workers
never start more CPU-bound processes than there are cores.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .._version import __version__
from ..description.params import Params
from ..exceptions import DependencyError
from ..fileio import ensure_dir, write_json
from . import reproduce_worker as rw
from .reproduce_worker import cpu_seconds, run_step

__all__ = ["SHORT_STEP_S", "STEPS", "Step", "default_jobs", "reproduce", "schedule"]


def _urdf(params: Params, out: Path, quick: bool) -> dict[str, Any]:
    from ..description import urdf

    return {"files": [str(p) for p in urdf.write(params, out / "urdf")]}


def _fig5(params: Params, out: Path, quick: bool) -> dict[str, Any]:
    from .fig5 import fig5_reproduce

    return fig5_reproduce(params, out, 2.0 if quick else 1.0)


def _dynamics(params: Params, out: Path, quick: bool) -> dict[str, Any]:
    """Passive run (10 s at 1 kHz; quick: 2 s), tracking run (5 s at 2 kHz; quick: 1 s) and
    the MuJoCo cross-validation (5 s; quick: 1 s) into ``out/dynamics``."""
    from ..model import build_model
    from ..simulation.mujoco_twin import validate
    from . import SCENARIOS

    d = out / "dynamics"
    model = build_model(params)
    doc: dict[str, Any] = {
        "passive": SCENARIOS["passive"](model, duration=2.0 if quick else 10.0, rate=1000.0,
                                        out_dir=d),
        "tracking": SCENARIOS["tracking"](model, duration=1.0 if quick else 5.0, rate=2000.0,
                                          out_dir=d),
    }
    try:
        doc["validate"] = validate(model, d, duration=1.0 if quick else 5.0)
    except DependencyError as exc:
        doc["validate"] = {"skipped": str(exc)}
    write_json(d / "dynamics.json", doc)
    return doc


def _identification(params: Params, out: Path, quick: bool) -> dict[str, Any]:
    from ..identification.study import StudyConfig, run_study, study_summary

    w = rw.step_pool_workers  # the study's results do not depend on its worker count
    cfg = (StudyConfig.quick(params=params, workers=w) if quick
           else StudyConfig(params=params, workers=w))
    d = out / "identification"
    return {"out_dir": str(d), **study_summary(run_study(cfg, d))}


def _compact(summary: dict[str, Any], keys: tuple[str, ...]) -> dict[str, Any]:
    return {
        "controllers": {name: {k: v.get(k) for k in keys}
                        for name, v in summary["controllers"].items()},
        "findings": summary.get("findings", {}),
        "files": summary.get("files", {}),
        "duration_s": summary.get("duration_s"),
    }


def _control(params: Params, out: Path, quick: bool) -> dict[str, Any]:
    """The augmentation (Fig. 12) and tremor (Fig. 13) runs on ``params`` (``c_a`` included;
    quick: 10 s and 11 s instead of 30 s and 20 s)."""
    from .control_runs import augmentation, tremor

    aug = augmentation(params, quick=quick, out_dir=out)
    trem = tremor(params, quick=quick, out_dir=out)
    return {
        "augmentation": _compact(aug, ("tracking_rmse_rad", "final_error_rad",
                                       "peak_torque_nm", "time_saturated_s")),
        "tremor": _compact(trem, ("tremor_rms_reduction_percent", "switch_on_reduction_percent",
                                  "peak_torque_nm", "rms_torque_nm", "time_saturated_s")),
    }


def _poses(params: Params, out: Path, quick: bool) -> dict[str, Any]:
    """``poses.html`` (the Fig. 2 poses) and, with Chromium, ``poses.png``; ``quick`` changes
    nothing (the page takes a few seconds either way)."""
    from .. import viewer as viz
    from ..description.geometry import MATERIALS
    from ..model import build_model
    from ..viewer.browser import colour_mask, find_chromium, load_rgb, screenshot

    model = build_model(params)
    poses = {n: viz.solve_pose(model, n) for n in viz.FIG2_POSES}
    html = viz.poses_html(out / "poses.html", model)
    doc: dict[str, Any] = {
        "html": str(html),
        "poses": {n: {"theta_a_deg": np.degrees(p.theta_a).tolist(),
                      "theta_e": p.theta_e.tolist(), "closure_residual": p.residual}
                  for n, p in poses.items()},
    }
    if find_chromium() is None:
        doc["png"] = None
        doc["note"] = "screenshot skipped: Chromium not found (apt-get install -y chromium)"
        return doc
    shot = screenshot(html, out / "poses.png", 1600, 900)
    img = load_rgb(shot.path)
    doc["png"] = str(shot.path)
    doc["screenshot_seconds"] = shot.seconds
    doc["pixels"] = {k: int(colour_mask(img, MATERIALS[k][:3]).sum())
                     for k in ("skin", "exo_bar")}
    doc["pixels"]["total"] = int(img.shape[0] * img.shape[1])
    return doc


def _design(params: Params, out: Path, quick: bool) -> dict[str, Any]:
    """A small design optimisation (issue 12) into ``out/design``: quick 12 wrists at 10 deg
    and budgets 10/8; otherwise 40 wrists at 5 deg, 3 CMA-ES and 3 NSGA-II generations."""
    from ..design.evaluate import Constraints, EvaluationSettings
    from ..design.executors import local_executor, usable_cpus
    from ..design.optimise import OptimiseSettings
    from ..design.populations import Population
    from ..design.report import optimise_and_report
    from ..design.space import load_design_space

    pop = Population("random", 12 if quick else 40, seed=0, base=params.wrist)
    evs = EvaluationSettings(step_deg=10.0 if quick else 5.0)
    st = (OptimiseSettings(budget=10, popsize=3, pareto_budget=8, pareto_popsize=4) if quick
          else OptimiseSettings(budget=28, popsize=9, pareto_budget=36, pareto_popsize=12))
    # one pool for the whole step (the "process" executor spawned a new one per generation);
    # the chunks, and so the numbers, are the same on any executor
    with local_executor(rw.step_pool_workers or usable_cpus()) as pool:
        r = optimise_and_report(params, load_design_space(), pop, evs, Constraints(), st,
                                pool, 10, out / "design", progress=False)
    c = r["cmaes"]
    return {"start_score": c["start"]["robust_score_p5_sigma_ratio_min"],
            "best_score": c["best"]["robust_score_p5_sigma_ratio_min"],
            "best_feasible": c["best"]["feasible"], "best_x": c["best_x"],
            "files": r["files"]}


def _patient(params: Params, out: Path, quick: bool) -> dict[str, Any]:
    """The patient workflow on a synthetic patient (a random wrist, a cuff that slips during
    the recording, a 6 Hz tremor) into ``out/patient``; the report is linked from the summary."""
    import shutil

    from .patient import PatientConfig, run_patient, synthetic_patient

    d = out / "patient"
    syn = synthetic_patient(d / "recordings", seed=0, duration=30.0)
    report = d / "report"
    if report.exists():  # a previous run's report: this step writes a new one
        shutil.rmtree(report)
    cfg = PatientConfig(step_deg=5.0 if quick else 2.5, budget=12 if quick else 24,
                        quick=quick, seed=0)
    doc = run_patient(syn["recording"], report, params, syn["tremor"], cfg,
                      log=lambda s: print(s, flush=True))
    ws = doc["workspace"]
    return {"report": str(report / "report.html"), "report_json": str(report / "report.json"),
            "recordings": {"rom": syn["recording"], "tremor": syn["tremor"]},
            "true_c_a": syn["wrist"]["c_a"], "fitted_c_a": doc["wrist"]["c_a"],
            "cuff_drift": doc["cuff_drift"],
            "sigma_ratio_min_patient": {"before": ws["before"]["patient"]["sigma_ratio_min"],
                                        "after": ws["after"]["patient"]["sigma_ratio_min"]},
            "tremor_peak_hz": None if doc["tremor"]["analysis"] is None else
            doc["tremor"]["analysis"]["FE"]["peak_hz"]}


@dataclass(frozen=True)
class Step:
    """One step of :func:`reproduce`."""

    name: str
    """Key in ``summary.json``."""
    run: Callable[[Params, Path, bool], dict[str, Any]]
    """``run(params, out_dir, quick) -> summary``."""
    uses_params: bool = True
    """False for a step that runs on its own parameters (said on stderr; no step of
    :data:`STEPS` does: every step runs on the user's parameters)."""
    cost: float = 1.0
    """CPU seconds of the full step on one core (measured, 2-core reference machine): the
    order of ``jobs > 1`` (:func:`schedule`). Only the order depends on it."""
    quick_cost: float | None = None
    """The same with ``quick`` (None: :attr:`cost`)."""


# costs: CPU seconds of each step in a worker of `reproduce --jobs 2` (2026-12-16, busy machine)
STEPS: tuple[Step, ...] = (
    Step("urdf", _urdf, cost=1.1, quick_cost=1.0),
    Step("fig5", _fig5, cost=1.5, quick_cost=1.0),
    Step("dynamics", _dynamics, cost=10.0, quick_cost=3.5),
    Step("identification", _identification, cost=52.0, quick_cost=4.8),
    Step("control", _control, cost=46.0, quick_cost=23.0),
    Step("viewer", _poses, cost=5.0, quick_cost=2.9),  # 2.4 s of its own, and Chromium's
    Step("design", _design, cost=25.0, quick_cost=2.3),
    Step("patient", _patient, cost=40.0, quick_cost=27.0),
)
"""The steps, in order (the order of ``jobs = 1``)."""

#: Steps shorter than this [CPU s] start first under ``jobs > 1`` (their files are there within
#: seconds; at the end of the run they could only have filled a gap as short as themselves).
SHORT_STEP_S = 5.0


def schedule(steps: list[Step], quick: bool = False) -> list[Step]:
    """The order of ``jobs > 1``: the steps whose full :attr:`~Step.cost` is under
    :data:`SHORT_STEP_S` first (in their order), then the others longest first (by the
    cost of the mode, ties in their order)."""
    def cost(s: Step) -> float:
        return s.quick_cost if quick and s.quick_cost is not None else s.cost

    short = [s for s in steps if s.cost < SHORT_STEP_S]
    long_ = sorted((s for s in steps if s.cost >= SHORT_STEP_S), key=lambda s: -cost(s))
    return short + long_


def default_jobs() -> int:
    """Steps run at once by default: ``min(2, cores)`` (two steps fill the two cores of the
    reference machine; with more cores the identification study and the design optimisation
    share the rest through their own pools, :func:`.reproduce_worker.inner_workers`)."""
    from ..design.executors import usable_cpus

    return min(2, usable_cpus())


def reproduce(params: Params, out_dir: str | Path, quick: bool = False,
              only: tuple[str, ...] | None = None, log: Any = None,
              jobs: int = 1) -> dict[str, Any]:
    """Run the steps into ``out_dir``; write ``summary.json`` at the end.

    A step's :class:`TawexError` (or a bug) is recorded as ``failed`` and the others still run.

    Args:
        params: Parameters of every step that takes them.
        out_dir: Output directory.
        quick: Coarser grids and shorter runs.
        only: Names of the steps to run (default all).
        log: Where progress lines go (default stdout).
        jobs: Steps run at once (1: one after the other in this process, in the order of
            :data:`STEPS`; more: on ``jobs`` worker processes in the order of
            :func:`schedule`, each line of a step's output prefixed with ``[name]``; a step
            whose ``run`` cannot be pickled by reference, a lambda or a closure, runs in this
            process after them).

    Returns:
        The summary document (also in ``out_dir/summary.json``); ``failed`` lists failed steps.

    Raises:
        ParameterError: ``jobs`` < 1.
        KeyboardInterrupt: after stopping the workers (no summary is written).
    """
    from ..exceptions import ParameterError

    if isinstance(jobs, bool) or int(jobs) != jobs or jobs < 1:
        raise ParameterError("--jobs", f"must be an integer >= 1, got {jobs!r}")
    stream = sys.stdout if log is None else log
    out = ensure_dir(out_dir)
    summary_path = out / "summary.json"
    summary_path.unlink(missing_ok=True)  # no stale summary survives an interrupted run
    steps = [s for s in STEPS if only is None or s.name in only]
    t0, c0 = time.perf_counter(), cpu_seconds()
    done: dict[str, dict[str, Any]] = {}
    pooled = [s for s in steps if _picklable(s)] if jobs > 1 else []
    n_jobs = min(int(jobs), len(pooled)) if len(pooled) > 1 else 1
    if n_jobs > 1:
        done.update(rw.run_pool(schedule(pooled, quick), params, out, quick, n_jobs, stream))
    for step in steps:  # jobs = 1, or what could not go to a worker
        if step.name in done:
            continue
        print(f"[reproduce] {step.name} ...", file=stream, flush=True)
        done[step.name] = rec = run_step(step, params, out, quick)
        print(f"[reproduce] {step.name}: {rec['status']} in {rec['seconds']:.1f} s",
              file=stream, flush=True)
    report: dict[str, Any] = {
        "version": __version__, "preset": params.name, "quick": quick,
        "jobs": n_jobs,
        "seconds": time.perf_counter() - t0,
        "cpu_seconds": cpu_seconds() - c0,
        "steps": {s.name: done[s.name] for s in steps},
        "failed": [s.name for s in steps if done[s.name]["status"] == "failed"]}
    write_json(summary_path, report)
    return report


def _picklable(step: Step) -> bool:
    import pickle

    try:
        pickle.dumps(step)
    except (pickle.PicklingError, AttributeError, TypeError):
        return False
    return True
