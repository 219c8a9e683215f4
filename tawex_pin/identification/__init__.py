"""Wrist kinematic identification (paper Sec. 4.2, 6.1).

* :mod:`.data`: recordings (CSV/NPZ), validation.
* :mod:`.synth`: random wrists and trajectories, noisy and filtered variants (Sec. 6.1).
* :mod:`.models`: ``F_d`` (Eq. 35, 39-40) and ``F_Θ`` (Eq. 36, 41-45) with analytic Jacobians.
* :mod:`.fit`: Levenberg-Marquardt fits, diagnostics, identifiability, JSON models.
* :mod:`.jacobian`: ``Ĵ_w`` and ``Ĵ_eps_u`` (Eq. 37-38) and the true Jacobians to compare.
* :mod:`.study`: the Sec. 6.1 study (Fig. 7-9).
* :mod:`.physical`: the Eq. 31-33 parameters themselves by LM (issue 13), :mod:`.choice`:
  ``--model physical|regression|auto``; :mod:`.online`: recursive estimator and the
  ``OnlineJacobian`` provider; :mod:`.drift`: drifting synthetic wrists; :mod:`.robust`: the
  issue 13 study; :mod:`.hinge_check`: cross-check with ``qmt``.

Importing this package loads neither matplotlib nor the closure solver.
"""

from __future__ import annotations

from .choice import choose_model, fit_any, load_any_model, save_any_model
from .data import Recording, load_recording, save_recording
from .drift import DriftSpec, drift_recording, true_wrist_at
from .fit import (
    FitReport,
    FittedWristModel,
    LMSettings,
    fit_constraint,
    fit_translation,
    fit_wrist,
    load_model,
    save_model,
)
from .jacobian import (
    SinglePoseWristJacobian,
    compare_input_jacobian,
    estimated_input_jacobian,
    estimated_wrist_jacobian,
    euler_chart_jacobian,
    euler_coordinate_jacobian,
    theta_a_star_from_euler,
    true_input_jacobian_euler,
    true_wrist_jacobian_euler,
)
from .models import PAPER_C_D, PAPER_C_THETA, ConstraintModel, TranslationModel
from .online import OnlineJacobian, OnlineSettings, OnlineStatus, OnlineWristEstimator
from .physical import (
    PhysicalFitReport,
    PhysicalFitSettings,
    PhysicalWristModel,
    canonical_gauge,
    fit_physical,
    fit_physical_recording,
)
from .robust import frozen_axis_check, run_drift_study, run_robust_study
from .study import StudyConfig, evaluate_velocities, run_study
from .synth import (
    VARIANTS,
    add_noise,
    lowpass,
    random_trajectory,
    random_wrist,
    render_recording,
    synth_recording,
    training_variants,
)

__all__ = [
    "PAPER_C_D",
    "PAPER_C_THETA",
    "VARIANTS",
    "ConstraintModel",
    "DriftSpec",
    "FitReport",
    "FittedWristModel",
    "LMSettings",
    "OnlineJacobian",
    "OnlineSettings",
    "OnlineStatus",
    "OnlineWristEstimator",
    "PhysicalFitReport",
    "PhysicalFitSettings",
    "PhysicalWristModel",
    "Recording",
    "SinglePoseWristJacobian",
    "StudyConfig",
    "TranslationModel",
    "add_noise",
    "canonical_gauge",
    "choose_model",
    "compare_input_jacobian",
    "drift_recording",
    "estimated_input_jacobian",
    "estimated_wrist_jacobian",
    "euler_chart_jacobian",
    "euler_coordinate_jacobian",
    "evaluate_velocities",
    "fit_any",
    "fit_constraint",
    "fit_physical",
    "fit_physical_recording",
    "fit_translation",
    "fit_wrist",
    "frozen_axis_check",
    "load_any_model",
    "load_model",
    "load_recording",
    "lowpass",
    "random_trajectory",
    "random_wrist",
    "render_recording",
    "run_drift_study",
    "run_robust_study",
    "run_study",
    "save_any_model",
    "save_model",
    "save_recording",
    "synth_recording",
    "theta_a_star_from_euler",
    "training_variants",
    "true_input_jacobian_euler",
    "true_wrist_at",
    "true_wrist_jacobian_euler",
]
