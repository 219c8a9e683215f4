"""From a patient's recording to a fitted, checked, configured device and a report.

The clinic's workflow (``tawex patient``), one step after the other, each with a summary line:

1. **check** the recording (:func:`check_recording`): units, gaps, excitation of both axes;
2. **fit** the wrist (``--model auto``: physical Eq. 31-33 or the paper's regression, chosen
   by cross-validation, :mod:`tawex_pin.identification.choice`);
3. **range of motion**: the patient's own RUD/FE envelope from the recording
   (:class:`PatientEnvelope`) beside the population envelope of Sec. 4.1;
4. **workspace** of the current device for this wrist over the patient's envelope
   (:func:`device_metrics`: ``γ``, ``σ_min/σ_max``, reach, coal clearance, holding torque);
5. **recommendation**: the design tool (:mod:`tawex_pin.design`) on this one wrist within the
   device's adjustment ranges (``design_space.yaml``), before/after figures;
6. **controller check**: Routh-Hurwitz (Eq. 48-49) and the Lyapunov condition (Eq. 55) of the
   PID and MRAC gains with ``κ_m`` over the patient's envelope;
7. **tremor**: with a tremor recording, its dominant band and amplitude (Welch and BMFLC,
   :mod:`tawex_pin.estimation.tremor`) and a tremor-suppression simulation of this wrist with
   that tremor as the disturbance; otherwise the paper's tremor;
8. **report**: ``report.html`` (self-contained: figures, the 3D view of the patient's assembly
   at the recommended settings, tables of every number, versions and parameters) and
   ``report.json`` with the same numbers; the exports (URDF + closures, MJCF, preset).

Everything is computed into a temporary directory beside ``out_dir`` and moved into place at
the end, so a failing step leaves nothing half-written in ``out_dir``.

Deviations: the recommendation optimises over the population envelope of Sec. 4.1 (the design
tool's objective); the before/after numbers are reported over both envelopes. The tremor
torque is calibrated from the recorded motion through the wrist's linearised error dynamics at
the neutral pose (Eq. 23, 29): ``|τ| = |θ| |M_ε| |K - ω² + i ω B|`` at the dominant frequency.
"""

from __future__ import annotations

import copy
import dataclasses
import math
import shutil
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .._version import __version__
from ..description.params import Params, WristParams
from ..exceptions import DataError, OutputError, ParameterError, TawexError
from ..fileio import write_json
from ..model import TawexModel, build_model

__all__ = [
    "PatientConfig",
    "PatientEnvelope",
    "check_recording",
    "device_metrics",
    "load_fitted_wrist",
    "patient_envelope",
    "run_patient",
    "synthetic_patient",
]

#: Smallest peak-to-peak range of each wrist axis [deg] for an identifiable recording.
MIN_EXCITATION_DEG = {"RUD": 8.0, "FE": 15.0}
#: Largest gap between samples, in sampling periods, before a recording counts as broken.
MAX_GAP_PERIODS = 1.5
#: Controllers of the patient's tremor simulation (Fig. 13 set-up; no_control is the reference).
PATIENT_TREMOR_CONTROLLERS = ("no_control", "passive_pd", "active_mrac")
#: Angular sectors of the patient's envelope (normalised-radius polar bins).
ENVELOPE_SECTORS = 24


@dataclass(frozen=True)
class PatientConfig:
    """Settings of :func:`run_patient` (all user-settable from ``tawex patient``)."""

    model: str = "auto"
    """Wrist model: ``physical``, ``regression`` or ``auto`` (cross-validation)."""
    step_deg: float = 2.5
    """Workspace grid step [deg]."""
    budget: int = 24
    """Design evaluations of the recommendation (CMA-ES, population ``max(4, min(10,
    budget // 3))``)."""
    seed: int = 0
    """Seed of the optimiser and of the paper's tremor when no tremor recording is given."""
    quick: bool = False
    """Shorter tremor simulation (11 s instead of 20 s) unless :attr:`tremor_duration` is
    given."""
    tremor_duration: float | None = None
    """Simulated time of the tremor run [s], in [4, 600] (default 20 s, 11 s with
    :attr:`quick`)."""
    view: bool = True
    """Embed the 3D view in the report."""

    def __post_init__(self) -> None:
        if self.model not in ("physical", "regression", "auto"):
            raise ParameterError("model", f"use physical, regression or auto, got "
                                          f"{self.model!r}")
        if not (isinstance(self.step_deg, (int, float)) and 0.5 <= self.step_deg <= 10.0):
            raise ParameterError("step", f"must lie in [0.5, 10] deg, got {self.step_deg!r}")
        if not (isinstance(self.budget, int) and 8 <= self.budget <= 2000):
            raise ParameterError("budget", f"must be an integer in [8, 2000] (two CMA-ES "
                                           f"generations of 4), got {self.budget!r}")
        if not (isinstance(self.seed, int) and self.seed >= 0):
            raise ParameterError("seed", f"must be an integer >= 0, got {self.seed!r}")
        d = self.tremor_duration
        if d is not None and not (isinstance(d, (int, float)) and not isinstance(d, bool)
                                  and 4.0 <= d <= 600.0):
            raise ParameterError("tremor duration", f"must lie in [4, 600] s, got {d!r}")


# --------------------------------------------------------------------------------------------
# 1. the recording
# --------------------------------------------------------------------------------------------


def check_recording(rec: Any) -> dict[str, Any]:
    """Units, gaps and excitation of a wrist recording (step 1).

    The recording loader already refuses non-finite samples and values far outside any wrist
    (its unit checks). Here: uniform sampling without gaps and enough motion on both axes for
    an identification (peak-to-peak ``[θz, θx]`` at least :data:`MIN_EXCITATION_DEG`).

    Returns:
        Duration, rate, sample count and the range of each axis [deg].

    Raises:
        DataError: a gap, too few samples or a frozen axis (named, with the bound).
    """
    t = np.asarray(rec.t, float)
    if t.size < 200:
        raise DataError(f"{rec.source}: {t.size} samples; the workflow needs at least 200 "
                        "(1 s at 200 Hz)")
    dt = np.diff(t)
    period = float(np.median(dt))
    gap = float(np.max(dt))
    if gap > MAX_GAP_PERIODS * period:
        k = int(np.argmax(dt))
        raise DataError(f"{rec.source}: gap of {gap:.4g} s at t = {t[k]:.4g} s (sampling "
                        f"period {period:.4g} s; at most {MAX_GAP_PERIODS} periods allowed)")
    th = np.asarray(rec.theta, float)
    ranges = {"RUD": math.degrees(float(np.ptp(th[:, 2]))),
              "FE": math.degrees(float(np.ptp(th[:, 0])))}
    for ax, lim in MIN_EXCITATION_DEG.items():
        if ranges[ax] < lim:
            raise DataError(f"{rec.source}: the {ax} axis moves {ranges[ax]:.3g} deg peak to "
                            f"peak, at least {lim:g} deg are needed to identify the wrist "
                            "(frozen axis?)")
    return {"n_samples": int(t.size), "duration_s": float(t[-1] - t[0]),
            "rate_hz": 1.0 / period, "range_deg": ranges, "source": str(rec.source)}


def load_fitted_wrist(path: str | Path) -> WristParams:
    """The :class:`WristParams` of a physical wrist file written by the workflow.

    Raises:
        DataError: a missing file or a regression model (it has no wrist parameters).
    """
    from ..identification.choice import load_any_model
    from ..identification.physical import PhysicalWristModel

    m = load_any_model(path)
    if not isinstance(m, PhysicalWristModel):
        raise DataError(f"{path}: a regression model has no wrist parameters")
    return m.wrist


#: Share of the recording (its end) fitted when the cuff moved during it; the cuff-drift check
#: compares fits of the first and of the last share.
SETTLED_SHARE = 0.4
#: Change of the fitted hand-IMU position [mm] or rotation [deg] between the first and the last
#: :data:`SETTLED_SHARE` of the recording that counts as a cuff slip (with :data:`DRIFT_SIGMAS`).
DRIFT_MM, DRIFT_DEG = 1.0, 1.5
#: ... and only if some hand-IMU parameter (``d_S3``, ``φ_S3``) changed by more than this many
#: standard errors of the difference (the fits' own, Eq. 31-33 physical model).
DRIFT_SIGMAS = 3.0


def cuff_drift(rec: Any) -> dict[str, Any]:
    """Did the cuff move during the recording? The physical wrist (Eq. 31-33) is fitted to the
    first and to the last :data:`SETTLED_SHARE` of the recording, and their hand-IMU parameters
    (``d_S3``, ``R_S3``) are compared: a slip is a change larger than :data:`DRIFT_MM` or
    :data:`DRIFT_DEG` that is also significant (some parameter beyond :data:`DRIFT_SIGMAS`
    standard errors of the difference). Both fits are in the same gauge
    (:data:`~tawex_pin.identification.physical.GAUGE`).

    Measured on 40 s range-of-motion recordings with the paper's noise (6 random wrists): a
    still cuff changes the fitted ``d_S3`` by up to 3.9 mm and ``R_S3`` by up to 3.2 deg between
    the two parts, none flagged (at most 1.5 standard errors on the 4 inspected); a 3 mm /
    4 deg slip is flagged on all 6 (4-11 standard errors on the 4 inspected). (The online
    estimator with its 2 s memory, used before, moved by 2-5 mm on still cuffs, so it flagged
    every recording.) The changes are a test statistic, not the size of the
    slip: the hand-IMU parameters are correlated with the others, and the same 3 mm / 4 deg slip
    gave fitted differences of 4.9-15 mm and 2-14 deg.

    Returns:
        ``moved``, the changes [mm, deg], the largest change in standard errors, whether both
        fits succeeded (``trusted``), the first sample of the last part (``last_part_start``,
        what the workflow fits after a slip) and the two parts [s].
    """
    return cuff_drift_fits(rec)[0]


#: How many drift checks :func:`cuff_drift_fits` keeps (their samples and results).
DRIFT_CHECKS_KEPT = 4
# the kept checks, newest last: (t, theta, d_w, result, fit of the last part)
_drift_checks: list[tuple[np.ndarray, np.ndarray, np.ndarray, dict[str, Any], Any]] = []


def _kept_drift_check(t: np.ndarray, theta: np.ndarray, d_w: np.ndarray
                      ) -> tuple[dict[str, Any], Any] | None:
    """The kept check of bitwise these samples (a copy of its result, its fit), else None."""
    for kt, kth, kdw, doc, fit in reversed(_drift_checks):
        if np.array_equal(kt, t) and np.array_equal(kth, theta) and np.array_equal(kdw, d_w):
            return copy.deepcopy(doc), fit
    return None


def cuff_drift_fits(rec: Any) -> tuple[dict[str, Any], Any]:
    """:func:`cuff_drift` and its fit of the last part
    (:class:`~tawex_pin.identification.physical.PhysicalFit`, default settings), which the
    workflow's fit step takes after a slip instead of fitting the same samples again.

    The last :data:`DRIFT_CHECKS_KEPT` checks are kept: a check of bitwise the same samples
    (``t``, ``theta``, ``d_w``) as a kept one, such as the workflow's check of a recording that
    its caller checked first (``cuff_drift``, then ``run_patient``), takes its two fits instead
    of repeating them (the same numbers; a copy of the result, the same fit object)."""
    from ..identification.physical import PARAM_NAMES, PhysicalFit, rotation_error_deg

    t = np.asarray(rec.t, float)
    theta, d_w = np.asarray(rec.theta, float), np.asarray(rec.d_w, float)
    kept = _kept_drift_check(t, theta, d_w)
    if kept is not None:
        return kept
    n = rec.n_samples
    k = max(1, int(SETTLED_SHARE * n))
    fit1 = PhysicalFit.run(rec.theta[:k], rec.d_w[:k])
    fit2 = PhysicalFit.run(rec.theta[n - k:], rec.d_w[n - k:])
    first, r1, last, r2 = fit1.wrist, fit1.report, fit2.wrist, fit2.report
    idx = [i for i, name in enumerate(PARAM_NAMES) if name.startswith(("d_S3", "phi_S3"))]
    diff = np.abs(r2.params[idx] - r1.params[idx])
    se = np.hypot(r1.std_errors[idx], r2.std_errors[idx])
    with np.errstate(divide="ignore", invalid="ignore"):
        z = np.where(np.isfinite(se) & (se > 0), diff / se, 0.0)
    z_max = float(np.max(z))
    dd = 1e3 * float(np.linalg.norm(np.asarray(last.d_S3) - np.asarray(first.d_S3)))
    ang = rotation_error_deg(first.R_S3, last.R_S3)
    both = bool(r1.success and r2.success)
    doc = {"moved": bool(both and z_max > DRIFT_SIGMAS and (dd > DRIFT_MM or ang > DRIFT_DEG)),
           "d_S3_change_mm": dd, "R_S3_change_deg": ang, "c_a_change": last.c_a - first.c_a,
           "max_change_std_errors": z_max, "trusted": both, "last_part_start": n - k,
           "compared_parts_s": [[float(t[0]), float(t[k - 1])], [float(t[n - k]), float(t[-1])]]}
    _drift_checks.append((t.copy(), theta.copy(), d_w.copy(), copy.deepcopy(doc), fit2))
    del _drift_checks[:-DRIFT_CHECKS_KEPT]
    return doc, fit2


# --------------------------------------------------------------------------------------------
# 3. the patient's range of motion
# --------------------------------------------------------------------------------------------


def _polar(rud: np.ndarray, fe: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Angle and normalised radius in the coordinates of the population envelope (Sec. 4.1):
    ``(FE/65°, RUD/r)`` with ``r = 25°`` radial and ``40°`` ulnar, so that the population
    envelope is the unit circle."""
    r = np.where(rud >= 0, math.radians(25.0), math.radians(40.0))
    u, v = fe / math.radians(65.0), rud / r
    return np.arctan2(v, u), np.hypot(u, v)


@dataclass(frozen=True)
class PatientEnvelope:
    """The patient's own RUD/FE envelope: per angular sector of the normalised plane, the
    largest normalised radius the recording reached (98th percentile of the sector)."""

    sector_radius: np.ndarray
    """(ENVELOPE_SECTORS,) normalised radius per sector [-] (1: the population envelope)."""
    extremes_deg: dict[str, float]
    """Largest radial/ulnar deviation, flexion and extension reached [deg]."""

    def contains(self, rud: np.ndarray, fe: np.ndarray) -> np.ndarray:
        """Points inside the envelope (sector radius interpolated periodically)."""
        phi, rho = _polar(np.asarray(rud, float), np.asarray(fe, float))
        n = self.sector_radius.size
        centres = -math.pi + (np.arange(n) + 0.5) * 2 * math.pi / n
        R = np.interp(phi, centres, self.sector_radius, period=2 * math.pi)
        return rho <= R

    def summary(self) -> dict[str, Any]:
        """JSON-ready numbers."""
        return {"sector_radius": self.sector_radius.tolist(), "extremes_deg": self.extremes_deg,
                "mean_normalised_radius": float(np.mean(self.sector_radius))}


def patient_envelope(theta_a: np.ndarray) -> PatientEnvelope:
    """The envelope of the wrist coordinates ``theta_a`` (n, 2) [RUD, FE] [rad] of a recording.

    Sectors the recording never entered take the radius of their neighbours (periodic linear
    interpolation over the visited ones).
    """
    rud, fe = theta_a[:, 0], theta_a[:, 1]
    phi, rho = _polar(rud, fe)
    n = ENVELOPE_SECTORS
    k = np.clip(((phi + math.pi) / (2 * math.pi) * n).astype(int), 0, n - 1)
    R = np.full(n, np.nan)
    for i in range(n):
        sel = rho[k == i]
        if sel.size >= 3:
            R[i] = float(np.percentile(sel, 98))
    ok = np.isfinite(R)
    if ok.sum() < 3:
        raise DataError("the recording covers fewer than 3 of the 24 directions of the "
                        "RUD/FE plane: no range of motion can be drawn from it")
    idx = np.arange(n)
    R = np.interp(idx, idx[ok], R[ok], period=n)
    ext = {"radial_deg": math.degrees(float(np.max(rud))),
           "ulnar_deg": math.degrees(float(np.min(rud))),
           "extension_deg": math.degrees(float(np.max(fe))),
           "flexion_deg": math.degrees(float(np.min(fe)))}
    return PatientEnvelope(sector_radius=R, extremes_deg=ext)


# --------------------------------------------------------------------------------------------
# 4. the device on this wrist
# --------------------------------------------------------------------------------------------


def _grid(step_deg: float, env: PatientEnvelope) -> tuple[np.ndarray, np.ndarray]:
    """A grid over the box of both envelopes (population and patient) [rad]."""
    e = env.extremes_deg
    lo_r = min(-40.0, math.floor(e["ulnar_deg"])) - step_deg
    hi_r = max(25.0, math.ceil(e["radial_deg"])) + step_deg
    lo_f = min(-65.0, math.floor(e["flexion_deg"])) - step_deg
    hi_f = max(65.0, math.ceil(e["extension_deg"])) + step_deg

    def axis(lo: float, hi: float) -> np.ndarray:
        return np.radians(lo + step_deg * np.arange(math.floor((hi - lo) / step_deg) + 1))

    return axis(lo_r, hi_r), axis(lo_f, hi_f)


def device_metrics(params: Params, env: PatientEnvelope, step_deg: float = 2.5
                   ) -> dict[str, Any]:
    """The device ``params`` (with the patient's wrist) over the patient's envelope and over the
    population envelope: conditioning (Eq. 34), reach, clearance, holding torque
    (:func:`tawex_pin.design.evaluate.region_metrics`, the design tool's per-wrist measures).

    Returns:
        ``{"patient": {...}, "population": {...}, "maps": {...}}``: per envelope ``n_points``,
        ``reach``, ``sigma_ratio_min``, ``sigma_ratio_p5``, ``gamma_below_half_share``,
        ``kappa1_min``, ``clearance_m``, ``torque_nm``, ``torque_by_orientation_nm``; ``maps``
        holds the grid arrays for the figures.
    """
    from ..design.evaluate import EvaluationSettings, region_metrics
    from ..design.torque import ORIENTATIONS
    from ..kinematics.closure import solve_closure_grid
    from ..kinematics.workspace import envelope_radius, jacobian_metrics

    rud, fe = _grid(step_deg, env)
    g = solve_closure_grid(params, rud, fe)
    RUD, FE = np.meshgrid(g.rud, g.fe)
    m_all = jacobian_metrics(np.where(g.valid[..., None, None], g.J_eps_u, np.eye(2)))
    ratio = np.where(g.valid, m_all["sigma_ratio"], np.nan)
    settings = EvaluationSettings(step_deg=step_deg)
    out: dict[str, Any] = {"maps": {"rud": g.rud, "fe": g.fe, "sigma_ratio": ratio,
                                    "valid": g.valid}}
    for name, mask in (("patient", env.contains(RUD, FE)),
                       ("population", envelope_radius(RUD, FE) <= 1.0)):
        r = region_metrics(params, g, mask, settings)
        out[name] = {
            "n_points": int(mask.sum()), "reach": r["reach"],
            "sigma_ratio_min": r["sigma_ratio_min"], "sigma_ratio_p5": r["sigma_ratio_p5"],
            "gamma_below_half_share": r["gamma_below_share"], "kappa1_min": r["kappa1_min"],
            "clearance_m": r["clearance"], "torque_nm": r["torque"],
            "torque_by_orientation_nm": {o: r[f"torque_{o}"] for o in ORIENTATIONS},
        }
    return out


# --------------------------------------------------------------------------------------------
# 6. controller check
# --------------------------------------------------------------------------------------------


def controller_check(tm: TawexModel, env: PatientEnvelope, n_points: int = 30
                     ) -> dict[str, Any]:
    """Routh-Hurwitz (Eq. 48-49) and Lyapunov (Eq. 55) margins of the paper's PID gains and of
    the MRAC's PD (``c_V = 0.5``) with ``κ_m`` (Eq. 27) over the patient's envelope."""
    from ..control import PAPER_GAINS, check_gains, kappa_m
    from ..dynamics.error_system import wrist_error_system
    from ..kinematics.closure import solve_closure

    params = tm.params
    rud, fe = _grid(10.0, env)
    RUD, FE = np.meshgrid(rud, fe)
    inside = env.contains(RUD, FE)
    pts = np.stack([RUD[inside], FE[inside]], axis=-1)
    if pts.shape[0] > n_points:
        pts = pts[np.linspace(0, pts.shape[0] - 1, n_points).round().astype(int)]
    pts = np.vstack([[0.0, 0.0], pts])
    mats, prev = [], None
    for ta in pts:
        try:
            sol = solve_closure(params, ta, prev)
        except TawexError:
            continue  # outside the device's reach: reported by the workspace step
        prev = sol.theta_e
        mats.append(wrist_error_system(tm, tm.q_from(ta, sol.theta_e),
                                       hold_forearm=False).M_eps)
    kap = kappa_m(mats)
    g = PAPER_GAINS
    pid = check_gains(g.k_i, g.k_p, g.k_d, kap, c_V=None, on_violation="ignore")
    pd = g.pd().scaled(0.1)
    mrac = check_gains(0.0, pd.k_p, pd.k_d, kap, c_V=0.5, on_violation="ignore")
    return {"n_poses": len(mats), "kappa_m_min": float(np.min(kap)),
            "kappa_m_max": float(np.max(kap)), "pid": pid.to_dict(), "mrac": mrac.to_dict()}


# --------------------------------------------------------------------------------------------
# 7. tremor
# --------------------------------------------------------------------------------------------


def tremor_disturbance(analysis: Any, tm: TawexModel, seed: int) -> Any:
    """A 17-tone disturbance over the recorded band whose torque on each axis produces the
    recorded tremor amplitude through the linearised wrist error dynamics (Eq. 23, 29) at the
    neutral pose."""
    from ..dynamics.error_system import wrist_error_system
    from ..kinematics.closure import solve_closure
    from .control_runs import TremorDisturbance

    params = tm.params
    sol = solve_closure(params, np.zeros(2))
    M = wrist_error_system(tm, tm.q_from(np.zeros(2), sol.theta_e), hold_forearm=False).M_eps
    K, B = params.dynamics.human_stiffness, params.dynamics.human_damping
    ax = analysis.dominant_axis
    lo, hi = analysis.band_hz[ax]
    rng = np.random.default_rng(seed)
    base = TremorDisturbance.draw(rng, f_lo=float(lo), f_hi=float(hi), scale=1.0)
    w0 = 2 * math.pi * analysis.peak_hz
    gain = np.abs(np.diag(M)) * np.abs(K - w0 ** 2 + 1j * w0 * B)  # N m per rad
    target = analysis.rms_rad * gain  # torque RMS per axis [N m]
    rms_unit = np.sqrt(0.5 * np.sum(base.amplitudes ** 2, axis=1))
    amps = base.amplitudes * (target / rms_unit)[:, None]
    return TremorDisturbance(base.frequencies_hz, amps, base.phases, 1.0)


# --------------------------------------------------------------------------------------------
# a synthetic patient (tawex reproduce, the tests)
# --------------------------------------------------------------------------------------------


def _rom_trajectory(rng: np.random.Generator, duration: float, rate: float) -> Any:
    """A range-of-motion exercise: circumduction loops growing to 90 % of the population
    envelope (Sec. 4.1) plus the Sec. 6.1 multisine for excitation [RUD, FE]."""
    from ..identification.synth import Trajectory, random_trajectory

    base = random_trajectory(rng, duration, rate)
    t = base.t
    w = 2 * math.pi / 6.0  # one loop every 6 s
    grow = 0.5 + 0.4 * np.clip(t / (0.6 * duration), 0.0, 1.0)
    fe = grow * math.radians(60.0) * np.cos(w * t)
    s = np.sin(w * t)
    rud = grow * np.where(s >= 0, math.radians(22.0), math.radians(36.0)) * s
    ta = np.stack([rud, fe], 1) + 0.3 * base.theta_a
    return Trajectory(t=t, theta_a=ta, theta_a_dot=np.gradient(ta, t, axis=0))


def synthetic_patient(out_dir: str | Path, seed: int = 0, duration: float = 40.0,
                      tremor_hz: float = 6.0, tremor_deg: float = 1.5) -> dict[str, Any]:
    """Write a synthetic patient's recordings: a random Sec. 6.1 wrist with a drifting cuff
    (the hand IMU slides 3 mm and turns 4 degrees between 25 % and 55 % of the exercise) doing a
    range-of-motion exercise, with the paper's noise (``rom.npz``), and a 20 s recording of slow
    motion with a ``tremor_hz`` tremor of ``tremor_deg`` amplitude on both axes
    (``tremor.npz``).

    Returns:
        Paths and the true wrist (at the start of the recording) as a dict.
    """
    from ..identification.data import save_recording, wrist_to_dict
    from ..identification.drift import DriftSpec, render_drift
    from ..identification.synth import Trajectory, add_noise, random_wrist, render_recording

    out = Path(out_dir)
    rng = np.random.default_rng(np.random.SeedSequence([seed, 14]))
    wrist = random_wrist(rng)
    rate = 200.0
    spec = DriftSpec(t_start=0.25 * duration, t_end=0.55 * duration,
                     delta_d_S3=(0.0, 0.003, 0.0), delta_phi_S3=(0.0, 0.0, math.radians(4.0)),
                     delta_c_a=0.0)
    rom = add_noise(render_drift(wrist, _rom_trajectory(rng, duration, rate), spec), rng)
    t = np.arange(round(20.0 * rate)) / rate
    a = math.radians(tremor_deg)
    ph = rng.uniform(0, 2 * math.pi, 2)
    ta = np.stack([math.radians(8.0) * np.sin(0.4 * t) + a * np.sin(2 * math.pi * tremor_hz * t
                                                                     + ph[0]),
                   math.radians(15.0) * np.sin(0.3 * t) + a * np.sin(2 * math.pi * tremor_hz * t
                                                                      + ph[1])], 1)
    trem = render_recording(wrist, Trajectory(t=t, theta_a=ta,
                                              theta_a_dot=np.gradient(ta, t, axis=0)))
    paths = {"recording": str(save_recording(rom, out / "rom.npz")),
             "tremor": str(save_recording(trem, out / "tremor.npz"))}
    return {**paths, "wrist": wrist_to_dict(wrist), "drift": spec.to_dict(),
            "tremor_hz": tremor_hz, "tremor_deg": tremor_deg, "seed": seed}


# --------------------------------------------------------------------------------------------
# the workflow
# --------------------------------------------------------------------------------------------


def _say(log: Callable[[str], None] | None, msg: str) -> None:
    (log or (lambda s: print(s, file=sys.stderr, flush=True)))(msg)


def run_patient(recording: str | Path, out_dir: str | Path, device: Params,
                tremor_recording: str | Path | None = None,
                config: PatientConfig | None = None,
                log: Callable[[str], None] | None = None) -> dict[str, Any]:
    """Run the whole workflow (module docstring) into ``out_dir``.

    Args:
        recording: The patient's wrist recording (CSV or NPZ, :mod:`tawex_pin.identification`).
        out_dir: Output directory (created; must not hold a previous report unless empty).
        device: The device as configured now (its wrist is replaced by the fitted one).
        tremor_recording: A recording of the patient's tremor (optional).
        config: Settings.
        log: Where the progress lines go (default stderr).

    Returns:
        The report document (also ``out_dir/report.json``).

    Raises:
        DataError: a bad or frozen recording (step 1), before anything is written.
        IdentificationError: the wrist could not be identified.
        OutputError: ``out_dir`` is a file or not writable.
    """
    from ..identification.choice import fit_any, save_any_model
    from ..identification.data import load_recording
    from ..identification.jacobian import theta_a_star_from_euler

    cfg = config or PatientConfig()
    out = Path(out_dir)
    if out.exists() and (not out.is_dir() or any(out.iterdir())):
        raise OutputError(f"{out}: exists and is not an empty directory (choose a new -o)")
    t_start = time.perf_counter()
    steps: dict[str, Any] = {}

    def step(name: str, fn: Callable[[], Any], line: Callable[[Any], str]) -> Any:
        t0 = time.perf_counter()
        _say(log, f"[patient] {name} ...")
        res = fn()
        dt = time.perf_counter() - t0
        steps[name] = {"seconds": dt}
        _say(log, f"[patient] {name}: {line(res)} ({dt:.1f} s)")
        return res

    rec = step("check", lambda: load_recording(recording), lambda r: f"{r.n_samples} samples")
    checked = check_recording(rec)
    trec = load_recording(tremor_recording) if tremor_recording is not None else None
    if trec is not None:
        check_recording(trec)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.", dir=out.parent))
    try:
        doc = _workflow(rec, checked, trec, device, cfg, tmp, step, fit_any, save_any_model,
                        theta_a_star_from_euler)
        doc["seconds"] = time.perf_counter() - t_start
        doc["steps"] = steps
        write_json(tmp / "report.json", doc)
        _report_html(doc, tmp)
        if out.exists():
            out.rmdir()
        tmp.rename(out)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    _say(log, f"[patient] wrote {out / 'report.html'} and report.json "
              f"({doc['seconds']:.1f} s)")
    return doc


def _workflow(rec: Any, checked: dict[str, Any], trec: Any, device: Params,
              cfg: PatientConfig, tmp: Path, step: Callable[..., Any], fit_any: Any,
              save_any_model: Any, theta_a_star_from_euler: Any) -> dict[str, Any]:
    from ..description.export import export_preset, export_urdf
    from ..design.evaluate import Constraints, EvaluationSettings
    from ..design.optimise import OptimiseSettings, cmaes_optimise
    from ..design.populations import Population
    from ..design.space import load_design_space
    from ..estimation.tremor import analyse_tremor
    from ..identification.physical import PhysicalWristModel

    def drift_line(df: tuple[dict[str, Any], Any]) -> str:
        d = df[0]
        return (f"the cuff moved: the hand-IMU fits of the first and last "
                f"{100 * SETTLED_SHARE:.0f} % differ by {d['d_S3_change_mm']:.1f} mm "
                f"and {d['R_S3_change_deg']:.1f} deg "
                f"({d['max_change_std_errors']:.1f} standard errors); the fit uses "
                f"the last {100 * SETTLED_SHARE:.0f} % of the recording"
                if d["moved"] else "no cuff drift detected")

    drift, last_fit = step("cuff drift", lambda: cuff_drift_fits(rec), drift_line)
    # after a slip the fit step fits the compared last part: the same samples and (default)
    # settings as the drift check's fit of it, which it takes instead of fitting them again
    moved = drift["moved"]
    fit_rec = rec.slice(drift["last_part_start"]) if moved else rec  # the compared part
    fitted = step("fit", lambda: fit_any(fit_rec, cfg.model,
                                         previous_fit=last_fit if moved else None),
                  lambda m: f"{getattr(m, 'kind', 'regression')} model, "
                            f"{m.meta.get('model_choice', {}).get('reason', '')}")
    save_any_model(fitted, tmp / "wrist.json")
    if not isinstance(fitted, PhysicalWristModel):
        raise TawexError("the workflow needs a physical wrist (WristParams) for the device "
                         "checks; the cross-validation chose the regression model. Run with "
                         "--model physical to force it, or check the recording")
    wrist: WristParams = fitted.wrist
    params = dataclasses.replace(device, wrist=wrist)

    def rom() -> tuple[PatientEnvelope, np.ndarray]:
        ta = theta_a_star_from_euler(wrist, np.asarray(rec.theta, float))
        return patient_envelope(ta), ta

    # the recording's θ_a* (one Gauss-Newton over every sample) is also the range-of-motion
    # figure's data: computed once here
    env, ta_rec = step("range of motion", rom,
                       lambda e: ", ".join(f"{k} {v:.1f}" for k, v in e[0].extremes_deg.items()))
    before = step("workspace", lambda: device_metrics(params, env, cfg.step_deg),
                  lambda m: f"patient envelope: reach {m['patient']['reach']:.3f}, min "
                            f"sigma ratio {m['patient']['sigma_ratio_min']:.3f}, clearance "
                            f"{1e3 * m['patient']['clearance_m']:.1f} mm, torque "
                            f"{m['patient']['torque_nm']:.2f} N m")

    space = load_design_space()

    def recommend() -> Any:
        pop = Population.from_wrists([wrist], source="patient")
        return cmaes_optimise(params, space, pop, EvaluationSettings(step_deg=cfg.step_deg),
                              Constraints(),
                              # a population of a few designs, so that even a small budget
                              # runs several CMA-ES generations
                              OptimiseSettings(budget=cfg.budget, seed=cfg.seed,
                                               popsize=max(4, min(10, cfg.budget // 3))),
                              executor="serial", progress=False)

    opt = step("recommendation", recommend,
               lambda r: f"design score (min sigma ratio over the Sec. 4.1 envelope) "
                         f"{r.start.robust_score:.3f} -> {r.best.robust_score:.3f}, "
                         f"constraints (reach, clearance >= 2 mm, torque <= 1.2 N m) "
                         f"{'met' if r.best.summary()['feasible'] else 'NOT met'} "
                         f"({r.evaluations} evaluations)")
    recommended = dataclasses.replace(opt.best.design, wrist=wrist, name="patient-recommended")
    after = device_metrics(recommended, env, cfg.step_deg)
    # built once: controller check, tremor calibration and simulation, the 3D view
    tm_rec = build_model(recommended)
    ctl = step("controller check", lambda: controller_check(tm_rec, env),
               lambda c: f"PID Routh-Hurwitz {'ok' if c['pid']['routh_hurwitz'] else 'FAILS'}, "
                         f"MRAC Lyapunov {'ok' if c['mrac']['lyapunov'] else 'FAILS'}")

    def tremor() -> dict[str, Any]:
        from .control_runs import tremor as tremor_run

        analysis = None
        dist = None
        if trec is not None:
            ta = theta_a_star_from_euler(wrist, np.asarray(trec.theta, float))
            analysis = analyse_tremor(np.asarray(trec.t, float), ta)
            dist = tremor_disturbance(analysis, tm_rec, cfg.seed)
        # the plant is the fitted wrist, so its own J_eps_u is the controllers' ("true")
        run = tremor_run(tm_rec, seed=cfg.seed,
                         **({"quick": cfg.quick} if cfg.tremor_duration is None
                            else {"duration": float(cfg.tremor_duration)}),
                         disturbance=dist, out_dir=tmp / "tremor", jacobian="true",
                         controllers=PATIENT_TREMOR_CONTROLLERS)
        return {"analysis": None if analysis is None else analysis.summary(),
                "source": "recording" if analysis is not None else "paper (no recording)",
                "simulation": {k: run[k] for k in ("duration_s", "t_on_s", "controllers",
                                                   "findings", "tremor")},
                "_analysis": analysis}

    def tremor_line(r: dict[str, Any]) -> str:
        c = r["simulation"]["controllers"].get("active_mrac")
        red = "" if c is None else (f": active MRAC reduces tremor by "
                                    f"{c['tremor_rms_reduction_percent']:.0f} %")
        return f"{r['source']}{red}"

    trem = step("tremor", tremor, tremor_line)
    analysis = trem.pop("_analysis")

    def export() -> list[str]:
        from ..simulation.mjcf import export_mjcf

        files = [str(p) for p in export_urdf(recommended, tmp / "export")]
        files.append(str(export_mjcf(recommended, tmp / "export" / "tawex_patient.xml")))
        files.append(str(export_preset(recommended, tmp / "export" / "recommended.yaml")))
        return files

    files = step("export", export, lambda f: f"{len(f)} files")
    maps = {"before": before.pop("maps"), "after": after.pop("maps")}
    doc: dict[str, Any] = {
        "version": __version__,
        "versions": _versions(),
        "device": device.name,
        "recording": checked,
        "tremor_recording": None if trec is None else str(trec.source),
        "config": dataclasses.asdict(cfg),
        "cuff_drift": drift,
        "wrist": {"model": "physical", "c_a": wrist.c_a,
                  "fitted_on": "last part of the recording" if drift["moved"] else
                  "whole recording", "n_samples_fitted": int(fit_rec.n_samples),
                  "d_S1_mm": (1e3 * wrist.d_S1).tolist(), "d_S2_mm": (1e3 * wrist.d_S2).tolist(),
                  "d_S3_mm": (1e3 * wrist.d_S3).tolist(),
                  "choice": fitted.meta.get("model_choice", {}),
                  "fit": fitted.report.to_dict() if fitted.report is not None else None},
        "range_of_motion": env.summary(),
        "workspace": {"before": before, "after": after},
        "recommendation": {
            "variables": [{"name": k, "now": float(a), "recommended": float(b)}
                          for k, a, b in zip(space.keys, space.initial(params), opt.x_best,
                                             strict=True)],
            "score_before": opt.start.robust_score, "score_after": opt.best.robust_score,
            "feasible": opt.best.summary()["feasible"], "evaluations": opt.evaluations,
            "stop": opt.stop},
        "controller_check": ctl,
        "tremor": trem,
        "exports": files,
        "parameters": {"device": device.to_dict(), "recommended": recommended.to_dict()},
    }
    _figures(doc, maps, env, ta_rec, analysis, tmp)
    if cfg.view:
        from ..viewer import view_html

        view_html(tmp / "view.html", tm_rec)
        doc["view"] = "view.html"
    return doc


def _versions() -> dict[str, str]:
    import importlib.metadata as md

    out = {"tawex_pin": __version__}
    for dist in ("pin", "mujoco", "numpy", "scipy", "coal", "cma"):
        try:
            out[dist] = md.version(dist)
        except md.PackageNotFoundError:
            out[dist] = "not installed"
    return out


def _figures(doc: dict[str, Any], maps: dict[str, Any], env: PatientEnvelope,
             ta_rec: np.ndarray, analysis: Any, tmp: Path) -> None:
    """The report's figures, each beside the numbers that make it (``ta_rec``: the
    recording's ``θ_a*`` [rad], of the range-of-motion step)."""
    from ..kinematics.workspace_plots import envelope_curve
    from ..plotting import pyplot, save_figure

    plt = pyplot()
    figs: dict[str, str] = {}
    ta = np.degrees(ta_rec)
    # range of motion
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    ax.plot(ta[:, 1], ta[:, 0], ".", ms=1.5, color="0.6", label="recorded pose")
    rud_e, fe_e = envelope_curve()
    ax.plot(fe_e, rud_e, "k--", label="population envelope (Sec. 4.1)")
    phi = np.linspace(-math.pi, math.pi, 361)
    n = env.sector_radius.size
    centres = -math.pi + (np.arange(n) + 0.5) * 2 * math.pi / n
    R = np.interp(phi, centres, env.sector_radius, period=2 * math.pi)
    u, v = R * np.cos(phi), R * np.sin(phi)
    ax.plot(65.0 * u, np.where(v >= 0, 25.0, 40.0) * v, "C0-", lw=2, label="patient envelope")
    ax.set_xlabel("FE [deg] (flexion < 0 < extension)")
    ax.set_ylabel("RUD [deg] (ulnar < 0 < radial)")
    ax.set_title("Range of motion: recorded wrist coordinates")
    ax.legend(loc="upper right", fontsize=8)
    ax.grid(alpha=0.3)
    figs["rom"] = str(save_figure(fig, tmp / "rom.png"))
    plt.close(fig)
    # workspace before/after
    fig, axs = plt.subplots(1, 2, figsize=(10, 4.2), sharey=True)
    vmax = 1.0
    for a, key, title in ((axs[0], "before", "device as configured"),
                          (axs[1], "after", "recommended settings")):
        m = maps[key]
        # grid arrays are (FE, RUD); pcolormesh wants rows along y = RUD
        im = a.pcolormesh(np.degrees(m["fe"]), np.degrees(m["rud"]), m["sigma_ratio"].T,
                          vmin=0.0, vmax=vmax, cmap="viridis", shading="nearest")
        a.plot(65.0 * u, np.where(v >= 0, 25.0, 40.0) * v, "w-", lw=2, label="patient envelope")
        a.plot(fe_e, rud_e, "w--", lw=1, label="population envelope")
        s = doc["workspace"][key]["patient"]
        a.set_title(f"{title}: min $\\sigma_{{min}}/\\sigma_{{max}}$ = "
                    f"{s['sigma_ratio_min']:.3f}", fontsize=9)
        a.set_xlabel("FE [deg]")
        a.legend(loc="lower right", fontsize=7)
    axs[0].set_ylabel("RUD [deg]")
    fig.colorbar(im, ax=axs, label=r"$\sigma_{min}/\sigma_{max}$ of $J_{\epsilon,u}$ [-]")
    figs["workspace"] = str(save_figure(fig, tmp / "workspace.png"))
    plt.close(fig)
    if analysis is not None:
        fig, ax = plt.subplots(figsize=(6.4, 3.8))
        for i, name in enumerate(("RUD", "FE")):
            ax.semilogy(analysis.frequencies_hz, analysis.psd[i], label=f"{name} PSD (Welch)")
            ax.axvspan(*analysis.band_hz[i], color=f"C{i}", alpha=0.15,
                       label=f"{name} half-power band")
            ax.axvline(analysis.bmflc_peak_hz[i], color=f"C{i}", ls=":",
                       label=f"{name} BMFLC peak {analysis.bmflc_peak_hz[i]:.2f} Hz")
        ax.set_xlim(0, 15)
        ax.set_xlabel("frequency [Hz]")
        ax.set_ylabel("PSD [rad$^2$/Hz]")
        ax.set_title("Tremor recording: spectrum, band and BMFLC estimate", fontsize=9)
        ax.legend(fontsize=7)
        figs["tremor_spectrum"] = str(save_figure(fig, tmp / "tremor_spectrum.png"))
        plt.close(fig)
    fig13 = tmp / "tremor" / "fig13.png"
    if fig13.is_file():
        figs["tremor_simulation"] = str(fig13)
    doc["figures"] = {k: str(Path(v).relative_to(tmp)) for k, v in figs.items()}


def _report_html(doc: dict[str, Any], tmp: Path) -> Path:
    from .report import HtmlReport

    rep = HtmlReport("TAWEx patient report", doc)
    rep.section("Recording", f"{doc['recording']['source']}")
    rep.table([("samples", "recording.n_samples", "-"),
               ("duration", "recording.duration_s", "s"),
               ("rate", "recording.rate_hz", "Hz"),
               ("RUD range (peak to peak)", "recording.range_deg.RUD", "deg"),
               ("FE range (peak to peak)", "recording.range_deg.FE", "deg")])
    rep.section("Cuff drift", "The online estimator's hand-IMU estimate at the start of the "
                              "last part of the recording against the end.")
    rep.table([("cuff moved", "cuff_drift.moved", ""),
               ("hand-IMU position, last vs first part (fits)", "cuff_drift.d_S3_change_mm",
                "mm"),
               ("hand-IMU rotation, last vs first part (fits)", "cuff_drift.R_S3_change_deg",
                "deg"),
               ("largest change in standard errors", "cuff_drift.max_change_std_errors", "")])
    rep.section("Fitted wrist", f"Fitted on the {doc['wrist']['fitted_on']} "
                                f"({doc['wrist']['n_samples_fitted']} samples). "
                                + str(doc["wrist"]["choice"].get("reason", "")))
    rep.table([("c_a", "wrist.c_a", "-"), ("d_S1 x", "wrist.d_S1_mm.0", "mm"),
               ("d_S1 y", "wrist.d_S1_mm.1", "mm"), ("d_S1 z", "wrist.d_S1_mm.2", "mm"),
               ("d_S3 x", "wrist.d_S3_mm.0", "mm"), ("d_S3 y", "wrist.d_S3_mm.1", "mm"),
               ("d_S3 z", "wrist.d_S3_mm.2", "mm")])
    rep.section("Range of motion", "The patient's envelope from the recording beside the "
                                   "population envelope of Sec. 4.1.")
    rep.table([(k.replace("_deg", ""), f"range_of_motion.extremes_deg.{k}", "deg")
               for k in doc["range_of_motion"]["extremes_deg"]])
    rep.figure(tmp / doc["figures"]["rom"], "Recorded wrist coordinates, the patient's "
                                            "envelope and the population envelope.")
    rep.section("Device on this wrist", "Before: the device as configured; after: the "
                                        "recommended settings. Over the patient's envelope.")
    keys = [("reach (share of the envelope closing)", "reach"),
            ("min sigma_min/sigma_max", "sigma_ratio_min"),
            ("5th percentile sigma_min/sigma_max", "sigma_ratio_p5"),
            ("share gamma < 0.5", "gamma_below_half_share"), ("min |kappa_1|", "kappa1_min"),
            ("clearance [m]", "clearance_m"), ("holding torque [N m]", "torque_nm")]
    rep.matrix_table(["before (patient)", "after (patient)", "before (population)",
                      "after (population)"],
                     [(label, [f"workspace.before.patient.{k}", f"workspace.after.patient.{k}",
                               f"workspace.before.population.{k}",
                               f"workspace.after.population.{k}"]) for label, k in keys])
    rep.figure(tmp / doc["figures"]["workspace"], "sigma_min/sigma_max of J_eps,u before and "
                                                  "after the recommended settings.")
    rep.section("Recommended settings", "CMA-ES of the design tool on this wrist, within the "
                                        "adjustment ranges of design_space.yaml [m].")
    rep.matrix_table(["now", "recommended"],
                     [(v["name"], [f"recommendation.variables.{i}.now",
                                   f"recommendation.variables.{i}.recommended"])
                      for i, v in enumerate(doc["recommendation"]["variables"])])
    rep.section("Controller check", "Eq. 48-49 (Routh-Hurwitz) and Eq. 55 (Lyapunov) with "
                                    "kappa_m over the patient's envelope.")
    rep.table([("kappa_m min", "controller_check.kappa_m_min", "1/(kg m^2)"),
               ("kappa_m max", "controller_check.kappa_m_max", "1/(kg m^2)"),
               ("PID Routh-Hurwitz holds", "controller_check.pid.routh_hurwitz", ""),
               ("PID Routh-Hurwitz margin", "controller_check.pid.rh_margin", ""),
               ("MRAC Lyapunov holds", "controller_check.mrac.lyapunov", ""),
               ("MRAC k_d lower bound", "controller_check.mrac.lyapunov_kd_min", "")])
    rep.section("Tremor", doc["tremor"]["source"])
    if doc["tremor"]["analysis"] is not None:
        rep.matrix_table(["RUD", "FE"], [
            (label, [f"tremor.analysis.RUD.{k}", f"tremor.analysis.FE.{k}"])
            for label, k in (("spectral peak [Hz]", "peak_hz"), ("RMS [deg]", "rms_deg"),
                             ("BMFLC peak [Hz]", "bmflc_peak_hz"),
                             ("BMFLC RMS [rad]", "bmflc_rms_rad"))])
        rep.figure(tmp / doc["figures"]["tremor_spectrum"], "Tremor spectrum per axis with "
                                                            "the half-power band and the BMFLC "
                                                            "estimate.")
    ctrls = doc["tremor"]["simulation"]["controllers"]
    rep.matrix_table(["tremor reduction [%]", "peak torque [N m]"],
                     [(n, [f"tremor.simulation.controllers.{n}.tremor_rms_reduction_percent",
                           f"tremor.simulation.controllers.{n}.peak_torque_nm"])
                      for n in ctrls])
    if "tremor_simulation" in doc["figures"]:
        rep.figure(tmp / doc["figures"]["tremor_simulation"], "Tremor suppression simulation "
                                                              "of this wrist (Fig. 13 layout).")
    if doc.get("view"):
        rep.section("3D view", "The patient's assembly at the recommended settings "
                               "(drag to rotate).")
        rep.view3d((tmp / doc["view"]).read_text(), "Assembly at the recommended settings")
    rep.section("Versions and parameters")
    rep.table([(name, f"versions.{name}", "") for name in doc["versions"]], spec="")
    import json

    rep.code(json.dumps({"config": doc["config"],
                         "recommended": doc["parameters"]["recommended"]}, indent=1,
                        default=str))
    return rep.write(tmp / "report.html")
