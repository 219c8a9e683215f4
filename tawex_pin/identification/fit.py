"""Levenberg-Marquardt identification of the wrist models (paper Sec. 4.2, Eq. 35-45).

:func:`fit_wrist` runs the two independent regressions of Sec. 4.2 on a :class:`Recording`:
``F_d(Θ, p_d) = d_w`` (Eq. 35) and ``F_Θ(Θ, p_Θ) = 0`` (Eq. 36, with the Eq. 45 bound penalty),
each with ``scipy.optimize.least_squares(method="lm")`` from zero parameters and the exact
analytic Jacobian (facts sheet: function and step tolerance 1e-12, at most 500 evaluations).

An ``F_Θ`` fit that has not met these tolerances after :attr:`LMSettings.newton_after` (60)
evaluations is in a curved valley where Gauss-Newton crawls (the data residual's second-order
term dominates the curvature; :mod:`.projected` has the analysis): it continues with Newton's
method on the three rotation parameters, the Eq. 44 coefficients eliminated by their
penalised least-squares optimum (variable projection, exact reduced Hessian), then ends with LM
from that solution, so the final stopping tests are the same. ``LMSettings(newton_after=None)``
is the plain LM route (a test pins both routes together on the Sec. 6.1 study recordings).

Every fit reports convergence, cost, standard errors, the condition number of the Jacobian and an
identifiability verdict:

* ``"identifiable"``: converged, scaled Jacobian condition number (see below) below
  :data:`COND_POOR`, wrist excited in both FE (θx) and RUD (θz);
* ``"poorly_conditioned"``: condition number between :data:`COND_POOR` and
  :data:`COND_UNIDENTIFIABLE`, or LM stopped at the evaluation limit before meeting its
  tolerances (a flat cost valley; none of the 300 Sec. 6.1 study fits, 3 with plain LM,
  ``newton_after=None``). The fit is usable
  (a success) but some parameters are weakly determined; ``reasons`` says why;
* ``"unidentifiable"``: rank-deficient Jacobian (condition number above
  :data:`COND_UNIDENTIFIABLE` or an all-zero column), or no excitation beyond the noise in θx or
  θz. Such a fit is never a success; :func:`fit_wrist` raises unless ``strict=False``.

The verdict uses the condition number of the data Jacobian after scaling each column by the
reference magnitude of its parameter (1 m for ``p_d``, 1 rad for ``p_Θ,1``, ``1/c`` for a
coefficient weighted by ``c``), so it does not depend on the scaling constants of Eq. 39; the
penalty rows of Eq. 45 (a regulariser) are left out of it.

Note: on ideal noise-free data of a pure sequenced wrist (``R_S = I``, ``c_a`` = 0) the paper's
``F_Θ`` has an exact symmetry: a preset rotation about z keeps the fitted constraint ``φy = 0``.
The prediction is then exact but ``p_Θ,1[2]`` is not determined, and the verdict says so.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np

from ..exceptions import DataError, IdentificationError, ParameterError
from ..fileio import read_json, write_json
from ..progress import Progress
from ..rotations import matrix_from_euler_zyx
from .constraint_kernel import ConstraintKernel
from .data import Recording
from .models import ConstraintModel, TranslationModel
from .projected import projected_newton

__all__ = [
    "COND_POOR",
    "COND_UNIDENTIFIABLE",
    "FitReport",
    "FittedWristModel",
    "LMSettings",
    "excitation",
    "fit_constraint",
    "fit_translation",
    "fit_wrist",
    "load_model",
    "save_model",
]

#: Column-scaled condition number above which a fit is "poorly_conditioned".
COND_POOR = 1e6
#: Column-scaled condition number above which a fit is "unidentifiable".
COND_UNIDENTIFIABLE = 1e10
#: Excitation below this signal-to-noise ratio (std of the angle / white-noise std estimated from
#: the sample differences) counts as "no excitation".
MIN_EXCITATION_SNR = 3.0
#: Angles whose standard deviation is below this [rad] do not move at all.
MIN_MOTION = 1e-6
#: The fit needs at least ``max(MIN_FIT_SAMPLES, SAMPLES_PER_PARAM × n_params)`` samples.
MIN_FIT_SAMPLES = 50
SAMPLES_PER_PARAM = 5

MODEL_FORMAT = "tawex_pin wrist model"
MODEL_VERSION = 1
_VERDICT_RANK = {"identifiable": 0, "poorly_conditioned": 1, "unidentifiable": 2}


@dataclass(frozen=True)
class LMSettings:
    """Settings of ``scipy.optimize.least_squares(method="lm")`` (facts sheet, Sec. 6.1).

    Attributes:
        ftol: Relative cost-reduction tolerance.
        xtol: Relative step tolerance.
        gtol: Gradient (orthogonality) tolerance.
        max_nfev: Largest number of residual evaluations (the paper's 500 iterations).
        newton_after: ``F_Θ`` fit with the analytic Jacobian only: LM evaluations after which
            a run that has not met its tolerances switches to the variable-projection Newton
            stage (:mod:`.projected`), then finishes with LM from its solution (same
            tolerances, the rest of ``max_nfev``). This route evaluates the residuals with
            :class:`~.constraint_kernel.ConstraintKernel` (the model's numbers to 1e-15, fewer
            numpy calls). ``None``: plain LM on :meth:`ConstraintModel.evaluate` /
            :meth:`~ConstraintModel.param_jacobian` for the whole budget (the route before;
            kept for comparison).
    """

    ftol: float = 1e-12
    xtol: float = 1e-12
    gtol: float = 1e-12
    max_nfev: int = 500
    newton_after: int | None = 60

    def __post_init__(self) -> None:
        n = self.newton_after
        if n is not None and (isinstance(n, bool) or not isinstance(n, int) or n < 1):
            raise ParameterError("LMSettings.newton_after",
                                 f"an integer >= 1 or None (plain LM), got {n!r}")


@dataclass(frozen=True, eq=False)
class FitReport:
    """Outcome of one regression.

    Attributes:
        name: ``"F_d"`` or ``"F_Theta"``.
        param_names: One name per parameter.
        params: Fitted parameters.
        std_errors: Standard errors ``sqrt(diag(σ² (JᵀJ)^{-1}))`` with ``σ²`` the residual
            variance (``inf`` for parameters in a null direction of the Jacobian).
        cost: Final LM cost ``½ Σ r²`` (data and penalty residuals).
        rms_residual: RMS of the data residuals (m for ``F_d``, dimensionless for ``F_Theta``).
        penalty: Eq. 45 penalty value at the solution (0 for ``F_d``).
        status: ``least_squares`` status (> 0 converged, 0 evaluation limit).
        message: ``least_squares`` message.
        nfev: Residual evaluations.
        njev: Jacobian evaluations (``None`` for finite differences).
        condition_number: 2-norm condition number of the data Jacobian.
        scaled_condition_number: Same after scaling every column by the reference magnitude of
            its parameter (the verdict's measure).
        verdict: ``identifiable``, ``poorly_conditioned`` or ``unidentifiable``.
        reasons: Why the verdict is not ``identifiable`` (empty otherwise).
        n_samples: Samples used.
        elapsed_s: Wall time of the LM run [s].
    """

    name: str
    param_names: tuple[str, ...]
    params: np.ndarray
    std_errors: np.ndarray
    cost: float
    rms_residual: float
    penalty: float
    status: int
    message: str
    nfev: int
    njev: int | None
    condition_number: float
    scaled_condition_number: float
    verdict: str
    reasons: tuple[str, ...]
    n_samples: int
    elapsed_s: float = 0.0

    @property
    def converged(self) -> bool:
        """``least_squares`` met its tolerances (status > 0) and the cost is finite."""
        return self.status > 0 and math.isfinite(self.cost)

    @property
    def success(self) -> bool:
        """Finite cost and not unidentifiable (a fit stopped at the evaluation limit counts,
        with verdict ``poorly_conditioned``)."""
        return math.isfinite(self.cost) and self.verdict != "unidentifiable"

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict (non-finite numbers as strings ``"inf"``/``"nan"``)."""
        return {
            "name": self.name, "param_names": list(self.param_names),
            "params": [float(x) for x in self.params],
            "std_errors": [_num(x) for x in self.std_errors],
            "cost": _num(self.cost), "rms_residual": _num(self.rms_residual),
            "penalty": _num(self.penalty), "status": self.status, "message": self.message,
            "nfev": self.nfev, "njev": self.njev,
            "condition_number": _num(self.condition_number),
            "scaled_condition_number": _num(self.scaled_condition_number),
            "verdict": self.verdict, "reasons": list(self.reasons),
            "n_samples": self.n_samples, "elapsed_s": self.elapsed_s,
        }

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> FitReport:
        """Inverse of :meth:`to_dict`.

        Raises:
            KeyError: a missing entry.
            ValueError: an unknown verdict or a non-numeric value.
        """
        if d["verdict"] not in _VERDICT_RANK:
            raise ValueError(f"unknown verdict {d['verdict']!r} (one of {sorted(_VERDICT_RANK)})")
        return cls(
            name=str(d["name"]), param_names=tuple(d["param_names"]),
            params=np.array(d["params"], dtype=float),
            std_errors=np.array([_unnum(x) for x in d["std_errors"]], dtype=float),
            cost=_unnum(d["cost"]), rms_residual=_unnum(d["rms_residual"]),
            penalty=_unnum(d["penalty"]), status=int(d["status"]), message=str(d["message"]),
            nfev=int(d["nfev"]), njev=None if d["njev"] is None else int(d["njev"]),
            condition_number=_unnum(d["condition_number"]),
            scaled_condition_number=_unnum(d["scaled_condition_number"]),
            verdict=str(d["verdict"]), reasons=tuple(d["reasons"]),
            n_samples=int(d["n_samples"]), elapsed_s=float(d.get("elapsed_s", 0.0)))


def _num(x: float) -> float | str:
    x = float(x)
    return x if math.isfinite(x) else str(x)


def _unnum(x: Any) -> float:
    return float(x)


# --------------------------------------------------------------------------------------------
# Diagnostics
# --------------------------------------------------------------------------------------------


def excitation(theta: np.ndarray) -> dict[str, float]:
    """Signal-to-noise ratio of the motion in θx (FE) and θz (RUD).

    The ratio is ``std(θ) / σ_noise`` with ``σ_noise = std(diff θ)/√2`` (exact for white noise
    on a slowly varying signal): about 1 for noise only, large for real motion. A signal with
    ``std < MIN_MOTION`` scores 0.
    """
    out: dict[str, float] = {}
    for i, nm in ((0, "theta_x"), (2, "theta_z")):
        x = np.asarray(theta)[:, i]
        s = float(np.std(x))
        if s < MIN_MOTION:
            out[nm] = 0.0
            continue
        noise = float(np.std(np.diff(x))) / math.sqrt(2.0)
        out[nm] = math.inf if noise == 0 else s / noise
    return out


def _excitation_reasons(theta: np.ndarray) -> list[str]:
    reasons = []
    for nm, snr in excitation(theta).items():
        if snr < MIN_EXCITATION_SNR:
            what = "FE" if nm == "theta_x" else "RUD"
            reasons.append(f"no excitation in {nm} ({what}): motion/noise ratio {snr:.3g} < "
                           f"{MIN_EXCITATION_SNR:g}; the wrist must move in both FE and RUD")
    return reasons


def _r_factor(J: np.ndarray, block: int = 128) -> np.ndarray:
    """Triangular factor ``R`` (n×n) of a tall ``J`` (``J = Q R``) by tall-skinny QR.

    Blocks of ``block`` rows are factored independently (batched small LAPACK calls, which
    stay single-threaded and avoid BLAS thread contention), their ``R`` stacked and factored
    again. ``R`` has the singular values and right singular vectors of ``J``.
    """
    A = np.asarray(J, dtype=float)
    n = A.shape[1]
    block = max(block, 2 * n)
    while A.shape[0] > 2 * block:
        m = A.shape[0]
        pad = (-m) % block
        if pad:
            A = np.concatenate([A, np.zeros((pad, n))])
        A = np.asarray(np.linalg.qr(A.reshape(-1, block, n), mode="r")).reshape(-1, n)
    return np.asarray(np.linalg.qr(A, mode="r"))


def _diagnostics(J: np.ndarray, r: np.ndarray, names: list[str], scales: np.ndarray
                 ) -> tuple[np.ndarray, float, float, list[str]]:
    """Standard errors, raw and reference-scaled condition numbers, rank-deficiency reasons.

    Column j of the Jacobian is multiplied by the reference magnitude ``scales[j]`` of its
    parameter (the models' ``reference_scales``); a direction whose singular value is below
    ``s_max / COND_UNIDENTIFIABLE`` is not determined by the data.
    """
    m, n = J.shape
    reasons: list[str] = []
    s_raw = np.linalg.svd(_r_factor(J), compute_uv=False)
    cond = float(s_raw[0] / s_raw[-1]) if s_raw[-1] > 0 else math.inf
    Js = J * scales
    norms = np.linalg.norm(Js, axis=0)
    zero = norms <= 1e-12 * max(float(norms.max(initial=0.0)), 1e-300)
    if np.any(zero):
        reasons.append("parameters with no influence on the data: "
                       + ", ".join(n_ for n_, z in zip(names, zero, strict=True) if z))
    _, ss, Vt = np.linalg.svd(_r_factor(Js))
    scond = float(ss[0] / ss[-1]) if ss[-1] > 0 else math.inf
    keep = ss > ss[0] / COND_UNIDENTIFIABLE if ss[0] > 0 else np.zeros_like(ss, dtype=bool)
    if not np.all(keep) and not np.any(zero):
        null = Vt[~keep]
        weight = np.sqrt(np.sum(null**2, axis=0))
        which = [names[k] for k in np.argsort(-weight) if weight[k] > 0.1]
        reasons.append(f"Jacobian rank-deficient (scaled condition number {scond:.3g}); the "
                       f"data do not determine {', '.join(which[:4])}")
    dof = max(m - n, 1)
    sigma2 = float(r @ r) / dof
    # covariance of the scaled parameters: V diag(1/s²) Vᵀ σ² (determined directions only)
    var_scaled = (Vt[keep].T ** 2) @ (1.0 / ss[keep] ** 2) * sigma2
    in_null = np.any(np.abs(Vt[~keep]) > 1e-8, axis=0)
    se = np.sqrt(var_scaled) * scales
    se = np.where(in_null | zero, np.inf, se)
    return se, cond, scond, reasons


def _verdict(scond: float, reasons: list[str], res: Any, max_nfev: int) -> str:
    """The verdict; appends the reason for a downgrade to ``reasons``."""
    if reasons or not math.isfinite(scond) or scond >= COND_UNIDENTIFIABLE:
        return "unidentifiable"
    if not (math.isfinite(float(res.cost)) and np.all(np.isfinite(res.x))):
        reasons.append("non-finite cost or parameters")
        return "unidentifiable"
    verdict = "identifiable"
    if scond >= COND_POOR:
        reasons.append(f"scaled condition number {scond:.3g} >= {COND_POOR:g}: some parameters "
                       "are weakly determined")
        verdict = "poorly_conditioned"
    if res.status <= 0:
        reasons.append(f"LM stopped after {res.nfev} evaluations (limit {max_nfev}) before "
                       "meeting its tolerances: a flat cost valley")
        verdict = "poorly_conditioned"
    return verdict


def _run_lm(fun: Callable[[np.ndarray], np.ndarray], jac: Callable[[np.ndarray], np.ndarray],
            x0: np.ndarray, jacobian: str, settings: LMSettings, skip: bool = False
            ) -> tuple[Any, float]:
    """One ``least_squares(method="lm")`` run; ``skip`` returns the initial guess, not run."""
    if jacobian not in ("analytic", "2-point", "3-point"):
        raise ParameterError("jacobian", f"use 'analytic', '2-point' or '3-point', got "
                                         f"{jacobian!r}")
    if skip:
        r0 = fun(x0)
        return SimpleNamespace(x=x0, cost=0.5 * float(r0 @ r0), status=0, nfev=0, njev=0,
                               message="not run: the data do not excite the wrist"), 0.0
    t0 = time.perf_counter()
    bar: list[Progress] = []

    def counted(x: np.ndarray) -> np.ndarray:  # progress for long recordings (stderr)
        r = fun(x)
        if not bar:
            bar.append(Progress(settings.max_nfev, "LM fit", "evaluations (at most)",
                                enabled=r.size > LONG_RESIDUAL, every=10.0))
        bar[0].update()
        return r

    try:
        from scipy.optimize import least_squares  # ~1.3 s to import: only when fitting

        res = least_squares(counted, x0, jac=jac if jacobian == "analytic" else jacobian,
                            method="lm", ftol=settings.ftol, xtol=settings.xtol,
                            gtol=settings.gtol, max_nfev=settings.max_nfev)
    finally:
        for b in bar:
            b.close()
    return res, time.perf_counter() - t0


def _run_constraint_stages(kernel: ConstraintKernel, settings: LMSettings, newton_after: int
                           ) -> tuple[Any, float]:
    """The ``F_Θ`` fit: LM from zero for ``newton_after`` evaluations; if it has not met its
    tolerances by then (a curved valley where Gauss-Newton crawls, see :mod:`.projected`),
    variable-projection Newton from its rotation, then LM again from that solution.

    The evaluation counts of the three stages add up (``nfev``, ``njev``; a Newton-stage
    evaluation is one residual and one Jacobian) and share ``settings.max_nfev``; the status
    and message are the final LM run's.
    """
    t0 = time.perf_counter()
    fun, jac = kernel.residual, kernel.jacobian
    first, _ = _run_lm(fun, jac, kernel.model.initial_params(), "analytic",
                       dataclasses.replace(settings, max_nfev=newton_after))
    if first.status != 0:
        return first, time.perf_counter() - t0
    budget = settings.max_nfev - first.nfev
    pr = projected_newton(kernel, budget, first.x[:3]) if budget >= _MIN_NEWTON_BUDGET else None
    x1, n_newton, steps = (first.x, 0, 0) if pr is None else (pr.x, pr.n_eval, pr.iterations)
    used = first.nfev + n_newton
    njev = int(first.njev or 0) + n_newton
    left = settings.max_nfev - used
    if left < 1:
        r1 = fun(x1)
        return SimpleNamespace(
            x=x1, cost=0.5 * float(r1 @ r1), status=0, nfev=used, njev=njev,
            message=f"the evaluation limit was reached in the Newton stage ({steps} steps)"
        ), time.perf_counter() - t0
    last, _ = _run_lm(fun, jac, x1, "analytic", dataclasses.replace(settings, max_nfev=left))
    how = ("variable-projection Newton" if pr is not None
           else "LM continued (no Newton stage: " + ("a rank-deficient basis G)"
                                                    if budget >= _MIN_NEWTON_BUDGET
                                                    else "too few evaluations left)"))
    msg = (f"{last.message} [LM {first.nfev} evaluations without converging, then {how}: "
           f"{steps} steps, {n_newton} evaluations, then LM {last.nfev} evaluations]")
    return SimpleNamespace(x=last.x, cost=float(last.cost), status=int(last.status),
                           nfev=used + int(last.nfev), njev=njev + int(last.njev or 0),
                           message=msg), time.perf_counter() - t0


_MIN_NEWTON_BUDGET = 8
"""Fewest evaluations left for the Newton stage to run (one step and its Hessian: 1 + 3 + 1 + 3).
"""

LONG_RESIDUAL = 300_000
"""Residual length above which an LM run reports progress on stderr."""


def _check_inputs(theta: np.ndarray, n_params: int, what: str) -> np.ndarray:
    th = np.asarray(theta, dtype=float)
    if th.ndim != 2 or th.shape[1] != 3:
        raise DataError(f"{what}: Θ must have shape (N, 3), got {th.shape}")
    if not np.all(np.isfinite(th)):
        raise DataError(f"{what}: Θ contains non-finite values")
    need = max(MIN_FIT_SAMPLES, SAMPLES_PER_PARAM * n_params)
    if th.shape[0] < need:
        raise DataError(f"{what}: too few samples ({th.shape[0]}) for {n_params} parameters; "
                        f"need at least {need}")
    return th


# --------------------------------------------------------------------------------------------
# The two regressions
# --------------------------------------------------------------------------------------------


def fit_translation(theta: np.ndarray, d_w: np.ndarray,
                    model: TranslationModel | None = None, jacobian: str = "analytic",
                    settings: LMSettings | None = None) -> FitReport:
    """Fit ``F_d(Θ, p_d) = d_w`` (Eq. 35, 39-40) by LM from ``p_d = 0``.

    Args:
        theta: ``(N, 3)`` Euler angles [rad].
        d_w: ``(N, 3)`` displacements [m].
        model: Model structure (default: Eq. 57, ``F_d,1`` only).
        jacobian: ``"analytic"`` (exact) or scipy's ``"2-point"``/``"3-point"`` differences.
        settings: LM settings.

    Raises:
        DataError: wrong shapes, non-finite values or too few samples.
    """
    model = model or TranslationModel()
    settings = settings or LMSettings()
    th = _check_inputs(theta, model.n_params, "F_d fit")
    d = np.asarray(d_w, dtype=float)
    if d.shape != th.shape or not np.all(np.isfinite(d)):
        raise DataError(f"F_d fit: d_w must be finite with shape {th.shape}, got {d.shape}")
    n = model.n_params
    J = model.param_jacobian(th).reshape(-1, n)  # affine model: constant Jacobian
    target = d.reshape(-1)

    def fun(p: np.ndarray) -> np.ndarray:
        return J @ p - target

    def jac(p: np.ndarray) -> np.ndarray:
        return J

    exc = _excitation_reasons(th)
    res, dt = _run_lm(fun, jac, model.initial_params(), jacobian, settings, skip=bool(exc))
    r = fun(res.x)
    names = model.param_names()
    se, cond, scond, reasons = _diagnostics(J, r, names, model.reference_scales())
    reasons = exc + reasons
    verdict = _verdict(scond, reasons, res, settings.max_nfev)
    return FitReport(
        name="F_d", param_names=tuple(names), params=res.x, std_errors=se, cost=float(res.cost),
        rms_residual=float(np.sqrt(np.mean(r**2))), penalty=0.0, status=int(res.status),
        message=str(res.message), nfev=int(res.nfev),
        njev=None if res.njev is None else int(res.njev), condition_number=cond,
        scaled_condition_number=scond, verdict=verdict,
        reasons=tuple(reasons), n_samples=th.shape[0], elapsed_s=dt)


def fit_constraint(theta: np.ndarray, model: ConstraintModel | None = None,
                   jacobian: str = "analytic", settings: LMSettings | None = None) -> FitReport:
    """Fit ``F_Θ(Θ, p_Θ) = 0`` (Eq. 36, 39, 41-44) with the Eq. 45 penalty, by LM from 0.

    Residuals: ``F_Θ(Θ_i)`` for every sample, then ``sinh⁵(c_C,j p_Θ,j)`` for every bounded
    parameter (their squares add Eq. 45 to the cost). With the analytic Jacobian, a run that
    has not converged after ``settings.newton_after`` evaluations continues with the
    variable-projection Newton stage and a final LM run (see the module docstring); the report's
    ``nfev``/``njev`` count all stages and its ``message`` says so.

    Args:
        theta: ``(N, 3)`` Euler angles [rad].
        model: Model structure (default: Eq. 57 weights).
        jacobian: ``"analytic"`` (exact) or scipy's ``"2-point"``/``"3-point"`` differences.
        settings: LM settings.

    Raises:
        DataError: wrong shape, non-finite values or too few samples.
    """
    model = model or ConstraintModel()
    settings = settings or LMSettings()
    th = _check_inputs(theta, model.n_params, "F_Theta fit")

    R_th = matrix_from_euler_zyx(th)  # fixed during the fit
    exc = _excitation_reasons(th)
    n = settings.newton_after
    if jacobian == "analytic" and n is not None:
        kernel = ConstraintKernel(model, R_th)  # the same residuals, fewer numpy calls
        if exc or settings.max_nfev <= n:
            res, dt = _run_lm(kernel.residual, kernel.jacobian, model.initial_params(),
                              jacobian, settings, skip=bool(exc))
        else:
            res, dt = _run_constraint_stages(kernel, settings, n)
    else:  # the plain route: LM on ConstraintModel.evaluate / param_jacobian
        # LM asks for the Jacobian at the point whose residuals it has just evaluated: Φ, R_Φ
        # and the half-angle terms of that point are kept and not computed again (the same
        # numbers, bit for bit)
        last: list[tuple[bytes, np.ndarray, np.ndarray, Any]] = []
        R_flat = np.ascontiguousarray(R_th.transpose(1, 2, 0)).reshape(3, 3 * th.shape[0])

        def fun(p: np.ndarray) -> np.ndarray:
            phi, R_phi = model._phi_flat(R_flat, p)
            halves = model._halves(phi)
            last[:] = [(p.tobytes(), phi, R_phi, halves)]
            return np.concatenate([model._evaluate_at(phi, p, halves),
                                   model.penalty_residuals(p)])

        def jac(p: np.ndarray) -> np.ndarray:
            if last and last[0][0] == p.tobytes():
                _, phi, R_phi, halves = last[0]
            else:
                (phi, R_phi), halves = model._phi_flat(R_flat, p), None
            return np.concatenate([model._param_jacobian_at(phi, R_phi, p, halves),
                                   model.penalty_jacobian(p)])

        res, dt = _run_lm(fun, jac, model.initial_params(), jacobian, settings, skip=bool(exc))
    r = model.evaluate(th, res.x)
    names = model.param_names()
    se, cond, scond, reasons = _diagnostics(model.param_jacobian(th, res.x, R_th), r, names,
                                            model.reference_scales())
    reasons = exc + reasons
    verdict = _verdict(scond, reasons, res, settings.max_nfev)
    return FitReport(
        name="F_Theta", param_names=tuple(names), params=res.x, std_errors=se,
        cost=float(res.cost), rms_residual=float(np.sqrt(np.mean(r**2))),
        penalty=model.penalty(res.x), status=int(res.status), message=str(res.message),
        nfev=int(res.nfev), njev=None if res.njev is None else int(res.njev),
        condition_number=cond, scaled_condition_number=scond,
        verdict=verdict, reasons=tuple(reasons),
        n_samples=th.shape[0], elapsed_s=dt)


# --------------------------------------------------------------------------------------------
# The fitted model
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class FittedWristModel:
    """Both fitted regressions and what the controllers need from them (Eq. 37-38).

    Attributes:
        translation: Structure of ``F_d``.
        constraint: Structure of ``F_Θ``.
        report_d: Fit of ``F_d`` (its ``params`` are ``p_d``).
        report_theta: Fit of ``F_Θ`` (its ``params`` are ``p_Θ``).
        meta: JSON-able metadata (the recording's source and metadata).
    """

    translation: TranslationModel
    constraint: ConstraintModel
    report_d: FitReport
    report_theta: FitReport
    meta: Mapping[str, Any] = field(default_factory=dict)

    @property
    def p_d(self) -> np.ndarray:
        """Fitted ``p_d``."""
        return self.report_d.params

    @property
    def p_theta(self) -> np.ndarray:
        """Fitted ``p_Θ``."""
        return self.report_theta.params

    @property
    def success(self) -> bool:
        """Neither regression is unidentifiable (both costs finite)."""
        return self.report_d.success and self.report_theta.success

    @property
    def verdict(self) -> str:
        """The worse of the two verdicts."""
        return max(self.report_d.verdict, self.report_theta.verdict, key=_VERDICT_RANK.__getitem__)

    def problems(self) -> list[str]:
        """Why the verdict is not ``identifiable``: the reasons of both regressions, each once
        (prefixed by the regressions it concerns); empty for a fully identifiable fit."""
        grouped: dict[str, list[str]] = {}
        for r in (self.report_d, self.report_theta):
            for x in r.reasons or ((f"{r.verdict}",) if r.verdict != "identifiable" else ()):
                grouped.setdefault(x, []).append(r.name)
        return [f"{', '.join(names)}: {x}" for x, names in grouped.items()]

    # -- predictions (all batched over leading axes of Θ) ---------------------------------
    def predict_d_w(self, theta: np.ndarray) -> np.ndarray:
        """``F_d(Θ)`` (Eq. 35), ``(..., 3)`` [m]."""
        return self.translation.evaluate(theta, self.p_d)

    def constraint_residual(self, theta: np.ndarray) -> np.ndarray:
        """``F_Θ(Θ)`` (Eq. 36), ``(...)`` [-]; 0 on the identified constraint surface."""
        return self.constraint.evaluate(theta, self.p_theta)

    def J_F_d(self, theta: np.ndarray) -> np.ndarray:
        """``J_F,d`` of Eq. 38 (``ḋ_w = J_F,d Θ̇``), ``(..., 3, 3)`` [m/rad]."""
        return self.translation.theta_jacobian(theta, self.p_d)

    def J_F_theta(self, theta: np.ndarray) -> np.ndarray:
        """``J_F,Θ`` of Eq. 38 (``θ̇_y = J_F,Θ θ̇_a``, ``θ_a = [θz, θx]``), ``(..., 2)`` [-]."""
        return self.constraint.rate_jacobian(theta, self.p_theta)

    def predict_d_w_dot(self, theta: np.ndarray, theta_dot: np.ndarray) -> np.ndarray:
        """``ḋ_w = J_F,d(Θ) Θ̇``, ``(..., 3)`` [m/s]."""
        return np.einsum("...ij,...j->...i", self.J_F_d(theta), np.asarray(theta_dot, float))

    def predict_theta_y_dot(self, theta: np.ndarray, theta_dot: np.ndarray) -> np.ndarray:
        """``θ̇_y = J_F,Θ(Θ) [θ̇z, θ̇x]`` from the full ``Θ̇`` (its θ̇_y is ignored) [rad/s]."""
        td = np.asarray(theta_dot, float)
        J = self.J_F_theta(theta)
        return J[..., 0] * td[..., 2] + J[..., 1] * td[..., 0]

    def solve_theta(self, theta_a: np.ndarray, theta_y0: np.ndarray | float = 0.0
                    ) -> np.ndarray:
        """The full ``Θ`` on the identified constraint for measured ``θ_a = [θz, θx]`` [rad]."""
        ta = np.asarray(theta_a, float)
        ty = self.constraint.solve_theta_y(ta[..., 1], ta[..., 0], self.p_theta, theta_y0)
        return np.stack([ta[..., 1], ty, ta[..., 0]], axis=-1)

    # -- serialisation ------------------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict (see ``docs/identification.md``)."""
        return {
            "format": MODEL_FORMAT, "version": MODEL_VERSION, "model": "regression",
            "translation": {"model": self.translation.to_dict(), "fit": self.report_d.to_dict()},
            "constraint": {"model": self.constraint.to_dict(),
                           "fit": self.report_theta.to_dict()},
            "success": self.success, "verdict": self.verdict, "meta": dict(self.meta),
        }

    @classmethod
    def from_dict(cls, d: Mapping[str, Any], source: str = "<model>") -> FittedWristModel:
        """Inverse of :meth:`to_dict`.

        Raises:
            DataError: not a model of this format/version, or inconsistent parameter counts.
        """
        if not isinstance(d, Mapping) or d.get("format") != MODEL_FORMAT:
            raise DataError(f"{source}: not a {MODEL_FORMAT!r} file")
        if d.get("version") != MODEL_VERSION:
            raise DataError(f"{source}: model version {d.get('version')!r} is not supported")
        if d.get("model", "regression") != "regression":
            raise DataError(f"{source}: a {d.get('model')!r} wrist model, not the regression; "
                            "read it with tawex_pin.identification.load_any_model")
        parts = []
        for key, name, model_cls in (("translation", "F_d", TranslationModel),
                                     ("constraint", "F_Theta", ConstraintModel)):
            where = f"{source}: {key}"
            try:
                mod = model_cls.from_dict(d[key]["model"])
                rep = FitReport.from_dict(d[key]["fit"])
            except KeyError as exc:
                raise DataError(f"{where}: missing entry {exc}") from exc
            except (TypeError, ValueError, ParameterError) as exc:
                raise DataError(f"{where}: malformed model file: {exc}") from exc
            n = mod.n_params
            if rep.name != name:
                raise DataError(f"{where}.fit.name: expected {name!r}, got {rep.name!r}")
            for field_name, arr in (("params", rep.params), ("std_errors", rep.std_errors)):
                if arr.shape != (n,):
                    raise DataError(f"{where}.fit.{field_name}: {name} with this structure has "
                                    f"{n} parameters, got shape {arr.shape}")
            if len(rep.param_names) != n:
                raise DataError(f"{where}.fit.param_names: expected {n} names, got "
                                f"{len(rep.param_names)}")
            bad = np.flatnonzero(~np.isfinite(rep.params))
            if bad.size:
                raise DataError(f"{where}.fit.params: {name} parameter "
                                f"{rep.param_names[bad[0]]!r} is not finite "
                                f"({rep.params[bad[0]]})")
            parts.append((mod, rep))
        (tm, rd), (cm, rt) = parts
        assert isinstance(tm, TranslationModel) and isinstance(cm, ConstraintModel)
        meta = d.get("meta", {})
        if not isinstance(meta, Mapping):
            raise DataError(f"{source}: meta must be an object, got {type(meta).__name__}")
        return cls(translation=tm, constraint=cm, report_d=rd, report_theta=rt,
                   meta=dict(meta))


def save_model(model: FittedWristModel, path: str | Path) -> Path:
    """Write a fitted model as JSON (parameters with full precision, so the round trip is exact).

    The file is written atomically (no partial file is ever left behind).

    Raises:
        OutputError: the path cannot be written.
    """
    return write_json(path, model.to_dict(), exact=True)


def load_model(path: str | Path) -> FittedWristModel:
    """Read a model written by :func:`save_model`.

    Raises:
        DataError: missing or malformed file.
    """
    return FittedWristModel.from_dict(read_json(path, "model"), source=str(path))


def fit_wrist(rec: Recording, translation: TranslationModel | None = None,
              constraint: ConstraintModel | None = None, jacobian: str = "analytic",
              settings: LMSettings | None = None, strict: bool = True) -> FittedWristModel:
    """Identify the wrist from a recording: both regressions of Sec. 4.2.

    Args:
        rec: Recording (only ``Θ`` and ``d_w`` are used, as in the paper).
        translation: Structure of ``F_d`` (default Eq. 57: ``F_d,1`` only).
        constraint: Structure of ``F_Θ`` (default Eq. 57 weights).
        jacobian: ``"analytic"`` or a scipy finite-difference scheme (for benchmarking).
        settings: LM settings.
        strict: Raise instead of returning a fit that is not a success.

    Raises:
        DataError: too few samples or invalid data.
        IdentificationError: with ``strict``, a fit that did not converge or is unidentifiable
            (the message lists the reasons).
    """
    rd = fit_translation(rec.theta, rec.d_w, translation, jacobian, settings)
    rt = fit_constraint(rec.theta, constraint, jacobian, settings)
    meta = {"recording": rec.source, "n_samples": rec.n_samples,
            "recording_meta": dict(rec.meta)}
    model = FittedWristModel(translation=translation or TranslationModel(),
                             constraint=constraint or ConstraintModel(), report_d=rd,
                             report_theta=rt, meta=meta)
    if strict and not model.success:
        raise IdentificationError(f"{rec.source}: wrist identification failed: "
                                  + "; ".join(model.problems()))
    return model
