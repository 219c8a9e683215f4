"""Evaluation of a fitted wrist model on a recording (paper Sec. 6.1, Eq. 35-38).

The ``tawex identify evaluate`` numbers: velocity RMSEs of the two regressions and, where the
recording names its true wrist, the error of ``Ĵ_eps_u`` against the true input Jacobian.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import Any

import numpy as np

from ..exceptions import DataError, IdentificationError, ParameterError
from .data import load_recording
from .physical import PhysicalWristModel
from .study import evaluate_velocities

__all__ = ["evaluate_recording"]


def evaluate_recording(model: Any, rec_path: str | Path,
                       params: Any | None = None, jacobian_poses: int = 50) -> dict[str, Any]:
    """Evaluate a fitted model on a recording (the ``identify evaluate`` numbers).

    ``rmse_d_w_dot`` [m/s] and ``rmse_theta_y_dot`` [rad/s] compare ``J_F,d Θ̇`` and
    ``J_F,Θ [θ̇z, θ̇x]`` with the recording's velocity columns. When the recording's metadata
    names its wrist, ``Ĵ_eps_u`` (at the recording's ``Θ``) is also compared with the true
    ``J_eps_u`` (chained into Euler coordinates) at ``jacobian_poses`` evenly spaced samples;
    the true poses ``θ_a*`` are the ``theta_a*_true`` columns or, without them, recovered from
    ``Θ`` by :func:`~.jacobian.theta_a_star_from_euler`.

    Args:
        model: Fitted model.
        rec_path: Recording file (CSV or NPZ) with velocity columns.
        params: Parameters whose exoskeleton is used (default: the ``paper`` preset).
        jacobian_poses: Poses for the ``Ĵ_eps_u`` comparison (0 skips it).

    Raises:
        ParameterError: a negative ``jacobian_poses``.
        DataError: unreadable recording or no velocity columns.
        IdentificationError: the model gives no finite velocity estimate on the recording
            (its fitted constraint does not determine θy at some samples).
    """
    from ..description.params import load_preset
    from .jacobian import compare_input_jacobian, theta_a_star_from_euler

    if int(jacobian_poses) != jacobian_poses or jacobian_poses < 0:
        raise ParameterError("jacobian_poses", f"must be an integer >= 0, got {jacobian_poses}")
    rec = load_recording(rec_path)
    if not rec.has_velocities:
        raise DataError(f"{rec.source}: no velocity columns (theta_*_dot, d_*_dot); evaluate "
                        "compares the estimated velocities with them")
    out: dict[str, Any] = {"recording": str(rec_path), "n_samples": rec.n_samples,
                           "model": "physical" if isinstance(model, PhysicalWristModel)
                           else "regression",
                           "model_verdict": model.verdict, "model_success": model.success}
    rmse = evaluate_velocities(model, [rec])
    bad = [k for k, v in rmse.items() if not math.isfinite(v)]
    if bad:
        assert rec.theta_dot is not None
        n_bad = int(np.sum(~np.isfinite(model.predict_theta_y_dot(rec.theta, rec.theta_dot))))
        raise IdentificationError(
            f"{rec.source}: the model gives no finite {', '.join(bad)} ({n_bad} of "
            f"{rec.n_samples} samples where the fitted constraint does not determine theta_y); "
            "the recording leaves the region the model was identified on")
    out.update(rmse)
    out.update({"rmse_J_eps_u": None, "max_abs_error_J_eps_u": None, "n_jacobian_poses": 0})
    wrist = rec.wrist()
    if wrist is not None and jacobian_poses > 0:
        params = params if params is not None else load_preset("paper")
        params = dataclasses.replace(params, wrist=wrist)
        idx = np.unique(np.linspace(0, rec.n_samples - 1, jacobian_poses).round().astype(int))
        ta = rec.theta_a_true[idx] if rec.theta_a_true is not None else \
            theta_a_star_from_euler(wrist, rec.theta[idx])
        if isinstance(model, PhysicalWristModel):
            from .jacobian import InputJacobianComparison, true_input_jacobian_euler

            J_true, th_e = true_input_jacobian_euler(params, ta)
            cmp = InputJacobianComparison(
                theta_a_star=ta, theta=rec.theta[idx], theta_e=th_e, J_true=J_true,
                J_est=model.input_jacobian(params.exo, rec.theta[idx], th_e))
        else:
            cmp = compare_input_jacobian(model, params, ta, theta=rec.theta[idx])
        s = cmp.summary()
        out.update({"rmse_J_eps_u": s["rmse_J_eps_u"],
                    "max_abs_error_J_eps_u": s["max_abs_error_J_eps_u"],
                    "median_relative_error_J_eps_u": s["median_relative_error_J_eps_u"],
                    "n_jacobian_poses": s["n_poses"],
                    "theta_a_true_from": "columns" if rec.theta_a_true is not None
                    else "recovered from theta"})
    return out
