"""Wrist kinematic identification (paper Sec. 4.2, 6.1).

* :mod:`.data`: recordings (CSV/NPZ), validation.
* :mod:`.synth`: random wrists and trajectories, noisy and filtered variants (Sec. 6.1).
* :mod:`.models`: ``F_d`` (Eq. 35, 39-40) and ``F_Θ`` (Eq. 36, 41-45) with analytic Jacobians.
* :mod:`.fit`: Levenberg-Marquardt fits, diagnostics, identifiability, JSON models.
* :mod:`.jacobian`: ``Ĵ_w`` and ``Ĵ_eps_u`` (Eq. 37-38) and the true Jacobians to compare.
* :mod:`.study`: the Sec. 6.1 study (Fig. 7-9).

Importing this package loads neither matplotlib nor the closure solver.
"""

from __future__ import annotations

from .data import Recording, load_recording, save_recording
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
    "FitReport",
    "FittedWristModel",
    "LMSettings",
    "Recording",
    "SinglePoseWristJacobian",
    "StudyConfig",
    "TranslationModel",
    "add_noise",
    "compare_input_jacobian",
    "estimated_input_jacobian",
    "estimated_wrist_jacobian",
    "euler_chart_jacobian",
    "euler_coordinate_jacobian",
    "evaluate_velocities",
    "fit_constraint",
    "fit_translation",
    "fit_wrist",
    "load_model",
    "load_recording",
    "lowpass",
    "random_trajectory",
    "random_wrist",
    "render_recording",
    "run_study",
    "save_model",
    "save_recording",
    "synth_recording",
    "theta_a_star_from_euler",
    "training_variants",
    "true_input_jacobian_euler",
    "true_wrist_jacobian_euler",
]
