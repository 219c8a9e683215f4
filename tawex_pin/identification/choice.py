"""Model choice between the physical wrist (Eq. 31-33) and the paper regression (Eq. 35-45).

``--model auto`` (:func:`choose_model`) cross-validates on ``k`` contiguous held-out segments of
the recording: each model is fitted on the other segments and scored on the held-out one by the
RMS of its pose prediction from the measured wrist coordinates ``θ_a = [θz, θx]`` (Eq. 37):

``score = sqrt(mean( ((θy_pred - θy)/σ_Θ)² + |d_pred - d_w|²/(3 σ_d²) ))`` [-]

(``θy_pred``, ``d_pred``: physical model at the pose whose ``θz, θx`` are the measured ones;
regression: ``θy`` from ``F_Θ = 0`` and ``d = F_d(Θ_pred)``). The model with the lower mean
score wins; the record says why. The physical model represents every wrist of Eq. 31-33; the
regression stays the choice for wrists outside that family, where its extra freedom predicts
better.

Model files carry ``"model": "physical"`` or ``"regression"``; :func:`load_any_model` reads
both (files without the key are regressions, as written before the key existed).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from ..exceptions import DataError, IdentificationError, ParameterError
from ..fileio import read_json
from .data import Recording
from .fit import FittedWristModel, fit_wrist, save_model
from .models import ConstraintModel, TranslationModel
from .physical import (
    MODEL_KIND,
    PhysicalFit,
    PhysicalFitSettings,
    PhysicalWristModel,
    fit_physical_recording,
    save_physical,
)

__all__ = ["MODELS", "choose_model", "fit_any", "load_any_model", "model_kind",
           "predict_pose", "save_any_model"]

MODELS = ("physical", "regression", "auto")


def model_kind(model: Any) -> str:
    """``"physical"`` or ``"regression"``."""
    return MODEL_KIND if isinstance(model, PhysicalWristModel) else "regression"


def predict_pose(model: Any, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(θy, d_w)`` predicted from the measured ``θz, θx`` of ``theta`` [rad, m]."""
    if isinstance(model, PhysicalWristModel):
        th, d = model.predict_pose(theta)
        return th[..., 1], d
    th = model.solve_theta(np.stack([theta[..., 2], theta[..., 0]], axis=-1), theta[..., 1])
    return th[..., 1], model.predict_d_w(th)


def _score(model: Any, rec: Recording, s: PhysicalFitSettings) -> float:
    try:
        ty, d = predict_pose(model, rec.theta)
    except IdentificationError:
        return math.inf
    e = ((ty - rec.theta[:, 1]) / s.sigma_theta) ** 2 + \
        np.sum((d - rec.d_w) ** 2, axis=-1) / (3.0 * s.sigma_d**2)
    v = math.sqrt(float(np.mean(e)))
    return v if math.isfinite(v) else math.inf


def _fit(kind: str, rec: Recording, translation: TranslationModel | None,
         constraint: ConstraintModel | None, settings: PhysicalFitSettings, strict: bool,
         previous: PhysicalFit | None = None) -> Any:
    if kind == MODEL_KIND:
        return fit_physical_recording(rec, settings, strict=strict, previous=previous)
    return fit_wrist(rec, translation, constraint, strict=strict)


def choose_model(rec: Recording, k: int = 4, translation: TranslationModel | None = None,
                 constraint: ConstraintModel | None = None,
                 settings: PhysicalFitSettings | None = None) -> dict[str, Any]:
    """Cross-validate both models on ``k`` held-out segments (see the module doc).

    Returns:
        ``{"choice", "reason", "scores": {model: [per fold]}, "mean_scores", "k"}``.

    Raises:
        ParameterError: ``k < 2``.
        DataError: segments too short to fit.
    """
    if int(k) != k or k < 2:
        raise ParameterError("cv_folds", f"must be an integer >= 2, got {k}")
    settings = settings or PhysicalFitSettings()
    edges = np.linspace(0, rec.n_samples, k + 1).round().astype(int)
    scores: dict[str, list[float]] = {"physical": [], "regression": []}
    for f in range(k):
        held = rec.slice(int(edges[f]), int(edges[f + 1]))
        keep = np.r_[0:edges[f], edges[f + 1]:rec.n_samples]
        train = Recording(t=np.arange(keep.size) / 200.0, theta=rec.theta[keep],
                          d_w=rec.d_w[keep], meta=dict(rec.meta), source=rec.source)
        for kind in scores:
            try:
                m = _fit(kind, train, translation, constraint, settings, strict=False)
                scores[kind].append(_score(m, held, settings))
            except IdentificationError:
                scores[kind].append(math.inf)
    mean = {m: float(np.mean(v)) for m, v in scores.items()}
    choice = min(mean, key=mean.__getitem__)
    other = "regression" if choice == "physical" else "physical"
    if not math.isfinite(mean[choice]):
        raise IdentificationError(f"{rec.source}: neither model predicts the held-out segments")
    reason = (f"{k}-fold cross-validation on contiguous held-out segments: mean held-out pose "
              f"score {mean[choice]:.4g} ({choice}) vs {mean[other]:.4g} ({other}); lower is "
              "better (RMS of the theta_y and d_w prediction errors in noise units)")
    return {"choice": choice, "reason": reason, "scores": scores, "mean_scores": mean, "k": k}


def fit_any(rec: Recording, model: str = "regression", translation: TranslationModel | None = None,
            constraint: ConstraintModel | None = None,
            settings: PhysicalFitSettings | None = None, strict: bool = True,
            cv_folds: int = 4, previous_fit: PhysicalFit | None = None) -> Any:
    """Fit the model named by ``model`` (``physical``, ``regression`` or ``auto``).

    The returned model's ``meta["model_choice"]`` records how it was chosen.
    ``previous_fit``: a physical fit of ``rec`` made before, taken for the final physical
    fit when it matches (:func:`~.physical.fit_physical_recording`'s ``previous``; the
    cross-validation folds are fitted as always).

    Raises:
        ParameterError: an unknown model name.
        IdentificationError: with ``strict``, a failed fit.
    """
    if model not in MODELS:
        raise ParameterError("model", f"use one of {', '.join(MODELS)}, got {model!r}")
    settings = settings or PhysicalFitSettings()
    record: dict[str, Any] = {"requested": model}
    kind = model
    if model == "auto":
        record.update(choose_model(rec, cv_folds, translation, constraint, settings))
        kind = record["choice"]
    else:
        record["reason"] = f"requested --model {model}"
    m = _fit(kind, rec, translation, constraint, settings, strict, previous_fit)
    meta = dict(m.meta)
    meta["model_choice"] = record
    if isinstance(m, PhysicalWristModel):
        return PhysicalWristModel(wrist=m.wrist, report=m.report, meta=meta)
    return FittedWristModel(translation=m.translation, constraint=m.constraint,
                            report_d=m.report_d, report_theta=m.report_theta, meta=meta)


def save_any_model(model: Any, path: str | Path) -> Path:
    """Write either model as JSON (atomically)."""
    if isinstance(model, PhysicalWristModel):
        return save_physical(model, path)
    return save_model(model, path)


def load_any_model(path: str | Path) -> Any:
    """Read a model file of either kind (by its ``"model"`` entry).

    Raises:
        DataError: missing or malformed file, or an unknown model kind.
    """
    p = Path(path)
    d = read_json(p, "model")
    kind = d.get("model", "regression") if isinstance(d, dict) else None
    if kind == MODEL_KIND:
        return PhysicalWristModel.from_dict(d, source=str(p))
    if kind == "regression":
        return FittedWristModel.from_dict(d, source=str(p))
    raise DataError(f"{p}: unknown model kind {kind!r} (physical or regression)")
