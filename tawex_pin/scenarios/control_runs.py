"""The Sec. 6.2 control runs: light-power augmentation (Fig. 12), tremor suppression (Fig. 13).

Both run the full constrained multibody model (:mod:`tawex_pin.simulate`, RK4 at 2 kHz) with the
controllers at 200 Hz (zero-order hold), every controller wrapped in the
:class:`~tawex_pin.control.safety.SafetyLimiter` (1.5 N m per actuator, ``ExoParams.torque_limit``).
The controllers see the wrist through the IMUs as the authors' code does: ``θ_a = [θ_z, θ_x]``
of the relative rotation of A2 in A1 and its rate (:class:`~tawex_pin.estimation.ImuView`,
perfect sensors; ``kalman=True`` uses noisy sensors and the Kalman filter instead).
``Ĵ_eps_u`` comes from a wrist model fitted (Sec. 4.2, Eq. 57 structure) on a 10 s noisy
synthetic recording of the simulated wrist (Sec. 6.1 noise levels).

* :func:`augmentation` (Fig. 12): forearm held, no human input (``u_a = w = 0``), the ``c_a`` of
  the parameters given (the paper's ``c_a = 0`` with the ``paper`` preset), the 30 s
  reference of the authors' code, starting at rest at the neutral pose. PID
  (``k_i, k_p, k_d = 0.25, 1, 0.75``) with the true ``J_eps_u``; PID with ``Ĵ_eps_u``; PD +
  gravity MRAC (Eq. 50, ``Γ^{-1} = I``, ``c_V = 0.5``) with ``Ĵ_eps_u``.
* :func:`tremor` (Fig. 13): floating forearm held at its default pose by the human model
  (Eq. 21 with the Eq. 29 PD, ``K = B = 25``, evaluated at the control rate as in the authors'
  code), the ``c_a`` of the parameters given (``c_a="random"``: drawn uniformly in [0, 1] from
  the seed, as the authors), the 17-harmonic 4-8 Hz tremor torque
  ``0.2 Σ a_i sin(2π f_i t + φ_i)`` on each wrist coordinate, 20 s, controllers on after 5 s:
  no control, passive PD (paper PD x 0.1), active PD x 0.1 + tremor MRAC (Eq. 51, 4:0.25:8 Hz,
  ``Γ^{-1} = 0.2 I``), the same with the voluntary reference from the BMFLC instead of the
  truth, and (not in the paper) the same with a five times faster adaptation, ``Γ^{-1} = I``.

Tremor metrics: the wrist error ``θ_a - θ_r`` (truth: the default pose) band-passed to 4-8 Hz
(zero-phase Butterworth, 4th order); its RMS norm before switch-on (from 2 s to ``t_on``) and
after (from ``t_on + settle`` to the end); the reduction against no control over the same
window. Each function writes PNGs, an NPZ of the traces (200 Hz) and a JSON summary into
``out_dir`` and returns the summary.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..control.controller import Controller, SwitchOn, ZeroController
from ..control.jacobians import IdentifiedJacobian, ModelJacobian
from ..control.mrac import gravity_mrac, tremor_mrac
from ..control.pid import PAPER_GAINS, PIDController
from ..control.references import ConstantReference, FunctionReference
from ..control.safety import SafetyLimiter, SafetyLimits
from ..control.stability import kappa_m
from ..description.params import Params, load_preset
from ..estimation.bmflc import BMFLCReference
from ..estimation.kalman import PoseKalmanFilter
from ..estimation.sensors import ImuView, KalmanEstimator, SimulatedSensors
from ..exceptions import SimulationError
from ..fileio import atomic_path, ensure_dir
from ..identification.data import wrist_to_dict
from ..model import TawexModel, build_model
from ..progress import Progress
from ..references import augmentation_reference

__all__ = [
    "AUGMENTATION_CONTROLLERS",
    "TREMOR_CONTROLLERS",
    "TremorDisturbance",
    "augmentation",
    "band_rms",
    "plot_fig12",
    "plot_fig13",
    "tremor",
]

AUGMENTATION_CONTROLLERS = ("pid_true_J", "pid_hat_J", "pd_mrac_hat_J")
"""Fig. 12 (a), (b), (c)."""
TREMOR_CONTROLLERS = ("no_control", "passive_pd", "active_mrac", "active_mrac_bmflc",
                      "active_mrac_tuned")
"""Fig. 13 curves, plus the BMFLC-reference variant and a faster-adapting one (Γ^{-1} = I)."""

_LABELS = {
    "pid_true_J": "PID with $J_{\\varepsilon,u}$",
    "pid_hat_J": "PID with $\\hat J_{\\varepsilon,u}$",
    "pd_mrac_hat_J": "PD + MRAC with $\\hat J_{\\varepsilon,u}$",
    "no_control": "no control",
    "passive_pd": "passive (PD)",
    "active_mrac": "active (PD + MRAC)",
    "active_mrac_bmflc": "active, BMFLC reference",
    "active_mrac_tuned": "active, $\\Gamma^{-1} = I$ (tuned)",
}


# --------------------------------------------------------------------------------------------
# inputs
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class TremorDisturbance:
    """``w(t) = scale · Σ_i a_i sin(2π f_i t + φ_i)`` on each wrist coordinate [N m]."""

    frequencies_hz: np.ndarray
    """(n,) [Hz]."""
    amplitudes: np.ndarray
    """(2, n), uniform in [0, 1]."""
    phases: np.ndarray
    """(2, n), uniform in [-π, π] [rad]."""
    scale: float = 0.2
    """Overall factor [N m] (authors: 0.2)."""
    _omega: np.ndarray = field(init=False, repr=False, compare=False)
    """``2π f`` [rad/s] (derived)."""

    @classmethod
    def draw(cls, rng: np.random.Generator, n: int = 17, f_lo: float = 4.0, f_hi: float = 8.0,
             scale: float = 0.2) -> TremorDisturbance:
        """The authors' tremor: ``n`` frequencies evenly in [f_lo, f_hi], random a and φ."""
        return cls(np.linspace(f_lo, f_hi, n), rng.uniform(0.0, 1.0, (2, n)),
                   rng.uniform(-math.pi, math.pi, (2, n)), scale)

    def __post_init__(self) -> None:
        # 2π f once (the same product as in the sum below, so w(t) is unchanged bit for bit)
        object.__setattr__(self, "_omega", 2 * np.pi * np.asarray(self.frequencies_hz, float))

    def __call__(self, t: float) -> np.ndarray:
        """Torques on ``[θ_a,1, θ_a,2]`` [N m]."""
        return self.scale * np.add.reduce(
            self.amplitudes * np.sin(self._omega * t + self.phases), axis=1)


class HeldInput:
    """Zero-order hold of an input ``f(t, measurement)`` at a fixed period."""

    def __init__(self, fn: Callable[[float, Any], Any], period: float) -> None:
        """Args: fn: the input; period: hold period [s]."""
        self.fn = fn
        self.period = float(period)
        self._next = -math.inf
        self._u: np.ndarray | None = None

    def holds(self, t: float) -> bool:
        """True when a call at ``t`` returns the held value unchanged, whatever the
        measurement (the simulator's cue to skip building one; see
        :meth:`Simulator.run <tawex_pin.simulation.simulator.Simulator.run>`)."""
        return self._u is not None and not t >= self._next - 1e-12

    def __call__(self, t: float, measurement: Any) -> np.ndarray:
        """The held value."""
        if self._u is None or t >= self._next - 1e-12:
            self._u = np.asarray(self.fn(t, measurement), dtype=float)
            self._next = t + self.period
        return self._u


class _Recorder:
    """The simulator's controller hook: runs the safe controller, records its flags."""

    def __init__(self, ctrl: SafetyLimiter) -> None:
        self.ctrl = ctrl
        self.t: list[float] = []
        self.u: list[np.ndarray] = []
        self.sat: list[bool] = []
        self.seconds = 0.0

    def __call__(self, t: float, measurement: Any) -> np.ndarray:
        t0 = time.perf_counter()
        u = self.ctrl.update(t, measurement)
        self.seconds += time.perf_counter() - t0
        self.t.append(t)
        self.u.append(u)
        self.sat.append(self.ctrl.saturated)
        return u


# --------------------------------------------------------------------------------------------
# helpers
# --------------------------------------------------------------------------------------------


def _model(model: TawexModel | Params | str | None, c_a: float | None) -> TawexModel:
    if model is None:
        params = load_preset("paper")
    elif isinstance(model, str):
        params = load_preset(model)
    elif isinstance(model, Params):
        params = model
    else:
        params = model.params
        if c_a is None or params.wrist.c_a == c_a:
            return model
    if c_a is not None and params.wrist.c_a != c_a:
        params = params.with_overrides({"wrist.c_a": float(c_a)})
    return build_model(params)


def identification_recording(params: Params, seed: int = 0) -> Any:
    """The noisy 10 s synthetic recording of the wrist of ``params`` (Sec. 6.1) the scenarios
    identify it from."""
    from ..identification.synth import synth_recording

    return synth_recording(seed, wrist=params.wrist, noise="noisy")


def fit_wrist_model(params: Params, seed: int = 0) -> Any:
    """Fit the wrist of ``params`` on :func:`identification_recording` (Sec. 4.2, 6.1)."""
    from ..identification.fit import fit_wrist

    return fit_wrist(identification_recording(params, seed))


#: Where the controllers' ``Ĵ_eps_u`` comes from (``--jacobian``).
JACOBIANS = ("offline", "online", "true")


class JacobianSource:
    """The input-Jacobian providers of a scenario's ``Ĵ_eps_u`` controllers (issue 13 item 5).

    * ``offline``: the paper's regression fitted on :func:`identification_recording`
      (:class:`~tawex_pin.control.IdentifiedJacobian`, Eq. 37-38), as in Sec. 6.2;
    * ``online``: the recursive physical estimator
      (:class:`~tawex_pin.identification.online.OnlineJacobian`), first fed the same recording
      sample by sample (the calibration motion), then updated from every estimate of the
      control loop; while its excitation monitor does not trust it, the offline fit is used;
    * ``true``: the simulated wrist's own ``J_eps_u`` (:class:`~tawex_pin.control.ModelJacobian`).
    """

    def __init__(self, kind: str, tm: TawexModel, seed: int) -> None:
        if kind not in JACOBIANS:
            raise SimulationError(f"jacobian must be one of {', '.join(JACOBIANS)}, not "
                                  f"{kind!r}")
        self.kind = kind
        self.tm = tm
        self.recording = identification_recording(tm.params, seed)
        from ..identification.fit import fit_wrist

        self.fitted = fit_wrist(self.recording)
        self.providers: list[Any] = []

    def provider(self) -> Any:
        """A fresh provider (one per controller: the online estimator keeps state)."""
        if self.kind == "true":
            return ModelJacobian(self.tm)
        offline = IdentifiedJacobian(self.fitted, self.tm)
        if self.kind == "offline":
            return offline
        from ..identification.online import OnlineJacobian, OnlineWristEstimator

        est = OnlineWristEstimator()
        rec = self.recording
        for k in range(rec.n_samples):  # the calibration motion, one sample at a time
            est.update(rec.theta[k], rec.d_w[k], float(rec.t[k]))
        p = OnlineJacobian(self.tm, est, fallback=offline)
        self.providers.append(p)
        return p

    def summary(self) -> dict[str, Any]:
        """Which source, the offline fit's verdict, and the online estimators' final state
        with the error of their ``Ĵ_eps_u`` against the true one at nine poses."""
        out: dict[str, Any] = {"source": self.kind, "offline_success": bool(self.fitted.success),
                               "offline_verdict": self.fitted.verdict}
        if self.providers:
            true = ModelJacobian(self.tm)
            offline = IdentifiedJacobian(self.fitted, self.tm)
            errs: dict[str, list[float]] = {"online": [], "offline": []}
            from ..kinematics.closure import solve_closure
            from ..kinematics.wrist import wrist_transform
            from ..rotations import euler_zyx_from_matrix
            from ..signals import WristEstimate

            p = self.providers[-1]
            for r in (-20.0, 0.0, 15.0):
                for f in (-40.0, 0.0, 40.0):
                    ta = np.radians([r, f])
                    sol = solve_closure(self.tm.params, ta)
                    R, d = wrist_transform(self.tm.params.wrist, ta)
                    e = WristEstimate(t=0.0, theta_a=ta, theta_a_dot=np.zeros(2),
                                      Theta=euler_zyx_from_matrix(R), d_w=d,
                                      theta_e=sol.theta_e)
                    J = true(e)
                    Jo = p.current(e)
                    errs["online"].append(float(np.linalg.norm(Jo - J) / np.linalg.norm(J)))
                    errs["offline"].append(float(np.linalg.norm(offline(e) - J)
                                                 / np.linalg.norm(J)))
            st = p.status
            out["online"] = {
                "trusted": bool(p.estimator.trusted),
                "status": None if st is None else str(getattr(st, "reason", st)),
                "median_relative_error_J": float(np.median(errs["online"])),
            }
            out["offline_median_relative_error_J"] = float(np.median(errs["offline"]))
        return out


def workspace_kappas(tm: TawexModel, hold_forearm: bool,
                     points_deg: Sequence[tuple[float, float]] | None = None) -> np.ndarray:
    """Eigenvalues of ``M_ε^{-1}`` (Eq. 27) at a few wrist poses (Eq. 48-49, 55 checks)."""
    from ..dynamics.error_system import wrist_error_system
    from ..kinematics.closure import solve_closure

    pts = points_deg or [(r, f) for r in (-30.0, 0.0, 20.0) for f in (-50.0, 0.0, 50.0)]
    mats = []
    prev = None
    for r, f in pts:
        ta = np.radians([r, f])
        sol = solve_closure(tm.params, ta, prev)
        prev = sol.theta_e
        mats.append(wrist_error_system(tm, tm.q_from(ta, sol.theta_e),
                                       hold_forearm=hold_forearm).M_eps)
    return kappa_m(mats)


def band_rms(t: np.ndarray, x: np.ndarray, t0: float, t1: float,
             band: tuple[float, float] = (4.0, 8.0)) -> float:
    """RMS of ``||x||`` band-passed to ``band`` [Hz] (zero-phase, 4th order) over [t0, t1]."""
    from scipy import signal

    fs = 1.0 / float(np.median(np.diff(t)))
    sos = signal.butter(4, band, "bandpass", fs=fs, output="sos")
    y = signal.sosfiltfilt(sos, np.asarray(x, float), axis=0)
    sel = (t >= t0) & (t <= t1)
    return float(np.sqrt(np.mean(np.sum(y[sel] ** 2, axis=1))))


def _continue_run(sim: Any, base: Any, k_on: int, every: int, rec: Callable[..., Any],
                  muscle: Any, dist: Any) -> Any:
    """The run of ``rec`` as the continuation of the no-control run ``base`` (full log, one
    row per step) from step ``k_on``, the first controller tick after switch-on; None if
    ``rec`` commands anything but zero before it (then it needs a run of its own).

    ``rec`` first gets the ticks before ``k_on`` with the measurements of ``base``'s states
    (``Simulator.measurement``, as the simulator builds them), so its controller's estimator,
    reference filters and limiter hold what they would after those ticks of a run of its own.
    The muscle input needs no replay: it is a fresh :class:`HeldInput`, evaluated at
    ``k_on`` as at every tick. A failing continuation raises the simulator's error with its
    log joined to ``base``'s rows before ``k_on``.
    """
    h = 1.0 / sim.config.rate
    for k in range(0, k_on, every):
        t = k * h
        u = rec(t, sim.measurement(t, base.q[k], base.v[k]))
        if not (np.shape(u) == (2,) and u[0] == 0.0 and u[1] == 0.0):
            return None
    try:
        later = sim.run(base.q[k_on], base.v[k_on], u_a=muscle, controller=rec, w=dist,
                        start_step=k_on)
    except SimulationError as exc:  # the error's log from t = 0, as a run of its own has
        part = getattr(exc, "log", None)
        if part is not None:
            exc.log = (base.continued(part) if part.t.size else  # type: ignore[attr-defined]
                       dataclasses.replace(base, **{name: getattr(base, name)[:k_on]
                                                    for name in base.ARRAYS}))
        raise
    return base.continued(later)


def _no_control_key(tm: TawexModel, cfg: Any, q0: np.ndarray, v0: np.ndarray,
                    dist: TremorDisturbance, kalman: bool, lim: SafetyLimits) -> tuple[Any, ...]:
    """What a tremor no-control run depends on (:func:`tremor`'s ``runs``): the model's
    content, the simulation settings, the initial state, the tremor, ``kalman`` and the
    limits (the muscle input and the zero controller are built from these)."""
    from ..human import model_fingerprint

    return (model_fingerprint(tm), repr(cfg), q0.tobytes(), v0.tobytes(),
            np.asarray(dist.frequencies_hz, float).tobytes(),
            np.asarray(dist.amplitudes, float).tobytes(),
            np.asarray(dist.phases, float).tobytes(), float(dist.scale), bool(kalman),
            repr(lim))


def _torque_stats(rec: _Recorder, dt: float, t0: float = 0.0) -> dict[str, Any]:
    t = np.array(rec.t)
    u = np.array(rec.u).reshape(-1, 2)
    sel = t >= t0
    us = u[sel]
    return {
        "peak_torque_nm": float(np.max(np.abs(us))) if us.size else 0.0,
        "peak_torque_norm_nm": float(np.max(np.linalg.norm(us, axis=1))) if us.size else 0.0,
        "rms_torque_nm": float(np.sqrt(np.mean(np.sum(us**2, axis=1)))) if us.size else 0.0,
        "time_saturated_s": float(np.sum(np.array(rec.sat)[sel]) * dt),
        "fault": None if rec.ctrl.fault is None else
        {"t": rec.ctrl.fault.t, "reason": rec.ctrl.fault.reason,
         "detail": rec.ctrl.fault.detail},
        "controller_seconds_per_update": rec.seconds / max(len(rec.t), 1),
    }


def _estimator(tm: TawexModel, kalman: bool, seed: int) -> Any:
    if not kalman:
        return ImuView(tm)
    return KalmanEstimator(SimulatedSensors(tm, rng=np.random.default_rng(seed + 1)),
                           PoseKalmanFilter(tm))


def _write(out_dir: Path | None, name: str, summary: dict[str, Any], traces: dict[str, Any],
           plot: Callable[[Mapping[str, Any], Path], Path] | None) -> dict[str, Any]:
    """The NPZ, the PNG (``plot`` None: none, ``files["png"]`` None) and the JSON."""
    if out_dir is None:
        return summary
    from ..fileio import write_json

    out = ensure_dir(out_dir)
    npz = out / f"{name}.npz"
    with atomic_path(npz) as tmp:
        np.savez_compressed(tmp, **traces)
    files: dict[str, str | None] = {"npz": str(npz), "json": str(out / f"{name}.json")}
    files["png"] = None
    if plot is not None:
        try:
            files["png"] = str(plot(traces, out / f"{name}.png"))
        except ImportError:  # matplotlib missing: numbers only
            pass
    summary["files"] = files
    write_json(out / f"{name}.json", summary)
    return summary


# --------------------------------------------------------------------------------------------
# Fig. 12: light-power augmentation
# --------------------------------------------------------------------------------------------


def augmentation(model: TawexModel | Params | str | None = None, *, duration: float = 30.0,
                 quick: bool = False, out_dir: str | Path | None = None, seed: int = 0,
                 kalman: bool = False, controllers: Sequence[str] | None = None,
                 integrator: str = "rk4", rate: float = 2000.0,
                 progress: bool | None = None, jacobian: str = "offline",
                 figure: bool = True) -> dict[str, Any]:
    """Light-power motion augmentation (paper Fig. 12).

    Args:
        model: Model object, parameters or preset name (run as given, ``c_a`` included; the
            paper's Fig. 12 has ``c_a = 0``, the ``paper`` preset's value).
        duration: Simulated time [s] (paper 30 s; ``quick``: 10 s).
        quick: Shorter run.
        out_dir: Where to write ``fig12.{png,npz,json}`` (None: nothing written).
        seed: Seed of the identification recording (and sensor noise).
        kalman: Noisy sensors + Kalman filter instead of perfect sensors.
        controllers: Subset of :data:`AUGMENTATION_CONTROLLERS`.
        integrator: ``"rk4"`` (paper) or ``"semi_implicit"``.
        rate: Integration rate [Hz] (paper 2 kHz; a multiple of the 200 Hz control rate).
        progress: Progress on stderr (one line per controller and the simulator's own;
            default on).
        jacobian: Source of ``Ĵ_eps_u`` of the ``hat_J`` controllers (:class:`JacobianSource`:
            ``offline``, the paper's; ``online``; ``true``).
        figure: With ``out_dir``, also draw ``fig12.png`` (False: the NPZ and the JSON only,
            ``files["png"]`` None; :func:`plot_fig12` draws it from the NPZ's traces).

    Returns:
        The JSON summary: per controller ``tracking_rmse_rad`` (whole run),
        ``final_error_rad`` (RMS of ``||ε_p||`` over the last 20%), peak/RMS torque, time
        saturated; ``findings``.
    """
    from ..dynamics.reduction import initial_state
    from ..simulation.simulator import SimulationConfig, Simulator

    T = 10.0 if quick and duration == 30.0 else float(duration)
    tm = _model(model, None)
    names = list(controllers or AUGMENTATION_CONTROLLERS)
    unknown = set(names) - set(AUGMENTATION_CONTROLLERS)
    if unknown:
        raise SimulationError(f"unknown augmentation controllers {sorted(unknown)}")
    jac = JacobianSource(jacobian, tm, seed)
    fitted = jac.fitted
    kap = workspace_kappas(tm, hold_forearm=True)
    lim = SafetyLimits(torque_limit=tm.params.exo.torque_limit)
    cfg = SimulationConfig(duration=T, rate=rate, hold_forearm=True, integrator=integrator)
    sim = Simulator(tm, cfg)
    q0, v0 = initial_state(tm, np.zeros(2))
    dt_c = 1.0 / cfg.controller_rate
    every = round(cfg.rate / cfg.controller_rate)
    results: dict[str, Any] = {}
    traces: dict[str, Any] = {}
    stab: dict[str, Any] = {}
    t_log = None
    bar = Progress(len(names), "augmentation", "controller", enabled=progress, every=0.0)
    for name in names:
        ref = FunctionReference(lambda t: augmentation_reference(t)[:2])
        est = _estimator(tm, kalman, seed)
        if name == "pid_true_J":
            ctrl: Controller = PIDController(PAPER_GAINS, ModelJacobian(tm), ref, estimator=est,
                                             kappas=kap)
        elif name == "pid_hat_J":
            ctrl = PIDController(PAPER_GAINS, jac.provider(), ref, estimator=est, kappas=kap)
        else:
            ctrl = gravity_mrac(jac.provider(), ref, estimator=est, kappas=kap)
        rep = getattr(ctrl, "stability", None)
        stab[name] = None if rep is None else rep.to_dict()
        rec = _Recorder(SafetyLimiter(ctrl, lim))
        t0 = time.perf_counter()
        log = sim.run(q0, v0, controller=rec)
        wall = time.perf_counter() - t0
        r = augmentation_reference(log.t)[0]
        err = np.linalg.norm(log.theta_a - r, axis=1)
        last = log.t >= 0.8 * T
        results[name] = {
            "tracking_rmse_rad": float(np.sqrt(np.mean(err**2))),
            "final_error_rad": float(np.sqrt(np.mean(err[last] ** 2))),
            "max_error_after_2s_rad": float(np.max(err[log.t >= 2.0], initial=0.0)),
            **_torque_stats(rec, dt_c),
            "wall_seconds": wall,
        }
        t_log = log.t[::every]
        traces[f"{name}/theta_a"] = log.theta_a[::every]
        traces[f"{name}/u_e"] = log.u_e[::every]
        bar.update()
    bar.close()
    assert t_log is not None
    traces["t"] = t_log
    traces["reference"] = augmentation_reference(t_log)[0]
    traces.update(preset=np.array(tm.params.name), c_a=np.array(tm.params.wrist.c_a),
                  seed=np.array(seed))
    findings = {}
    if "pd_mrac_hat_J" in results and "pid_hat_J" in results:
        findings["mrac_final_error_below_pid_hat_J"] = (
            results["pd_mrac_hat_J"]["final_error_rad"] < results["pid_hat_J"]["final_error_rad"])
    if "pid_true_J" in results and "pid_hat_J" in results:
        a, b = results["pid_true_J"]["tracking_rmse_rad"], results["pid_hat_J"]["tracking_rmse_rad"]
        findings["pid_true_and_hat_J_nearly_identical"] = abs(a - b) < 0.1 * max(a, b)
    findings["all_within_torque_limit"] = all(
        v["peak_torque_nm"] <= lim.torque_limit + 1e-12 for v in results.values())
    summary = {
        "scenario": "augmentation", "figure": "Fig. 12", "duration_s": T,
        "c_a": tm.params.wrist.c_a, "seed": seed, "preset": tm.params.name,
        "wrist": wrist_to_dict(tm.params.wrist), "kalman": kalman,
        "torque_limit_nm": lim.torque_limit,
        "gains": {"k_i": PAPER_GAINS.k_i, "k_p": PAPER_GAINS.k_p, "k_d": PAPER_GAINS.k_d,
                  "c_V": 0.5, "adaptation_gain": 1.0},
        "kappa_m_range": [float(kap.min()), float(kap.max())], "stability": stab,
        "identification": {"success": bool(fitted.success), "verdict": fitted.verdict},
        "jacobian": jac.summary(),
        "controllers": results, "findings": findings,
    }
    return _write(None if out_dir is None else Path(out_dir), "fig12", summary, traces,
                  plot_fig12 if figure else None)


# --------------------------------------------------------------------------------------------
# Fig. 13: tremor suppression
# --------------------------------------------------------------------------------------------


def tremor(model: TawexModel | Params | str | None = None, *, duration: float = 20.0,
           t_on: float | None = None, settle: float | None = None,
           c_a: float | str | None = None, seed: int = 0,
           quick: bool = False, out_dir: str | Path | None = None, kalman: bool = False,
           controllers: Sequence[str] | None = None, integrator: str = "rk4",
           rate: float = 2000.0, progress: bool | None = None, jacobian: str = "offline",
           disturbance: TremorDisturbance | None = None,
           shared_start: bool = True,
           runs: dict[Any, Any] | None = None, figure: bool = True) -> dict[str, Any]:
    """Tremor suppression (paper Fig. 13).

    Args:
        model: Model object, parameters or preset name.
        duration: Simulated time [s] (paper 20 s; ``quick``: 11 s).
        t_on: Controllers switched on for ``t > t_on`` [s] (default 5 s as the paper; 3/8 of
            the run for runs shorter than 10 s).
        settle: Time after switch-on left out of the "after" window [s] (default 2 s; a
            quarter of the run below 10 s).
        c_a: Wrist coupling: ``None`` (default) keeps the value of the parameters given; a
            number replaces it; ``"random"`` draws it uniformly in [0, 1] from ``seed``, as the
            authors' code does.
        seed: Seed of the tremor amplitudes and phases, the identification recording (and of
            ``c_a="random"``).
        quick: Shorter run.
        out_dir: Where to write ``fig13.{png,npz,json}``.
        kalman: Noisy sensors + Kalman filter instead of perfect sensors.
        controllers: Subset of :data:`TREMOR_CONTROLLERS` (``no_control`` is always run: the
            reductions are relative to it).
        integrator: ``"rk4"`` or ``"semi_implicit"``.
        rate: Integration rate [Hz] (paper 2 kHz).
        progress: Progress on stderr (default on).
        jacobian: Source of the controllers' ``Ĵ_eps_u`` (:class:`JacobianSource`).
        disturbance: The tremor torque (default: the authors' 17 tones drawn from ``seed``;
            the patient workflow passes one calibrated on a recording).
        shared_start: Simulate the time before switch-on once (the no-control run: every
            controller commands zero until then) and continue each controller's run from it,
            its controller fed the same measurements first; the same numbers as ``False``
            (every run from ``t = 0``) bit for bit, 25-37 % less simulation per controller.
        runs: A dict of no-control runs, read and filled by this call (None: none kept): the
            no-control run is taken from it when it holds one with the same inputs (the
            model's content, :func:`~tawex_pin.human.model_fingerprint`; the simulation
            settings; the initial state; the tremor, a :class:`TremorDisturbance` itself;
            ``kalman``; the torque limit), else simulated and stored. Calls that differ only in
            their controllers, ``t_on``, ``settle``, ``jacobian`` or output (the same seed and
            run) then simulate it once: the same numbers bit for bit (its
            ``wall_seconds`` is the time of its simulation).
        figure: With ``out_dir``, also draw ``fig13.png`` (False: the NPZ and the JSON only,
            ``files["png"]`` None).

    Returns:
        The JSON summary: per controller ``tremor_rms_before_rad``, ``tremor_rms_after_rad``,
        ``tremor_rms_reduction_percent`` (after, against no control),
        ``switch_on_reduction_percent`` (after against before, same run), peak/RMS torque after
        switch-on, time saturated; ``findings``.
    """
    from ..dynamics.reduction import initial_state
    from ..human import MuscleTracking
    from ..simulation.simulator import SimulationConfig, Simulator

    T = 11.0 if quick and duration == 20.0 else float(duration)
    if t_on is None:
        t_on = 5.0 if T >= 10.0 else 0.375 * T
    if settle is None:
        settle = 2.0 if T >= 10.0 else 0.25 * T
    if not (0.0 < t_on < T - settle and settle >= 0.0):
        raise SimulationError(f"t_on = {t_on} s must lie in (0, duration - settle = "
                              f"{T - settle} s)")
    rng = np.random.default_rng(seed)
    drawn = float(rng.uniform(0.0, 1.0))  # always drawn: the tremor is the same either way
    if isinstance(c_a, str):
        if c_a != "random":
            raise SimulationError(f"c_a must be a number in [0, 1], None or 'random', not "
                                  f"{c_a!r}")
        ca: float | None = drawn
    else:
        ca = None if c_a is None else float(c_a)
    drawn_dist = TremorDisturbance.draw(rng)  # always drawn: the rest of the seed's stream
    dist = drawn_dist if disturbance is None else disturbance
    tm = _model(model, ca)
    names = ["no_control"] + [n for n in (controllers or TREMOR_CONTROLLERS)
                              if n != "no_control"]
    unknown = set(names) - set(TREMOR_CONTROLLERS)
    if unknown:
        raise SimulationError(f"unknown tremor controllers {sorted(unknown)}")
    jac = JacobianSource(jacobian, tm, seed)
    fitted = jac.fitted
    kap = workspace_kappas(tm, hold_forearm=False)
    lim = SafetyLimits(torque_limit=tm.params.exo.torque_limit)
    # inside (0, 1) the full route's KKT solution by the rank-2 coupling update (equal to the
    # stacked solve to round-off, tested; one factorisation per stage instead of two)
    cfg = SimulationConfig(duration=T, rate=rate, hold_forearm=False, integrator=integrator,
                           method="kkt_update" if 0.0 < tm.params.wrist.c_a < 1.0 else "auto")
    sim = Simulator(tm, cfg)
    q0, v0 = initial_state(tm, np.zeros(2), hold_forearm=False)
    dt_c = 1.0 / cfg.controller_rate
    every = round(cfg.rate / cfg.controller_rate)
    pd = PAPER_GAINS.pd().scaled(0.1)

    def hold(t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return np.zeros(2), np.zeros(2), np.zeros(2)

    results: dict[str, Any] = {}
    traces: dict[str, Any] = {}
    stab: dict[str, Any] = {}
    t_log = None

    def build(name: str) -> tuple[_Recorder, HeldInput]:
        est = _estimator(tm, kalman, seed)
        ctrl: Controller
        if name == "no_control":
            ctrl = ZeroController()
        elif name == "passive_pd":
            ctrl = PIDController(pd, jac.provider(), ConstantReference(), estimator=est,
                                 kappas=kap)
        else:
            ref = BMFLCReference() if name == "active_mrac_bmflc" else ConstantReference()
            ctrl = tremor_mrac(jac.provider(), ref, gains=pd, estimator=est,
                               kappas=kap, gain=1.0 if name == "active_mrac_tuned" else 0.2)
        rep = getattr(ctrl, "stability", None)
        stab[name] = None if rep is None else rep.to_dict()
        return (_Recorder(SafetyLimiter(SwitchOn(ctrl, t_on), lim)),
                HeldInput(MuscleTracking(tm, hold, hold_forearm=False, feedforward="state"),
                          dt_c))

    # Before switch-on every controller commands exactly zero, so each run is the no-control
    # run up to the first controller tick after t_on (k_on): the others replay its ticks into
    # their controllers (estimators, reference filters and limiter see what they saw in a run
    # of their own) and continue the simulation from its state at k_on (bitwise the runs of
    # their own, tested; shared_start=False runs each from t = 0).
    h_sim = 1.0 / cfg.rate  # the simulator's times are k * h_sim
    k_on = next((k for k in range(0, cfg.n_steps, every) if k * h_sim > t_on), cfg.n_steps)
    base: Any = None
    key = (_no_control_key(tm, cfg, q0, v0, dist, kalman, lim)
           if runs is not None and type(dist) is TremorDisturbance else None)
    bar = Progress(len(names), "tremor", "controller", enabled=progress, every=0.0)
    for name in names:
        rec, muscle = build(name)
        t0 = time.perf_counter()
        log = None
        kept = runs.get(key) if runs is not None and name == "no_control" and key else None
        if kept is not None:  # the same inputs: the same run (its log, recorder, time)
            log, rec, wall = kept
        else:
            if base is not None:
                log = _continue_run(sim, base, k_on, every, rec, muscle, dist)
                if log is None:  # a command before switch-on: this controller's own run
                    rec, muscle = build(name)
            if log is None:
                log = sim.run(q0, v0, u_a=muscle, controller=rec, w=dist)
            wall = time.perf_counter() - t0
            if runs is not None and name == "no_control" and key:
                runs[key] = (log, rec, wall)
        if name == "no_control" and shared_start and 0 < k_on < cfg.n_steps:
            base = log
        err = log.theta_a  # truth reference: the default pose θ_a = 0
        before = band_rms(log.t, err, min(2.0, 0.5 * t_on), t_on)
        after = band_rms(log.t, err, t_on + settle, T)
        results[name] = {
            "tremor_rms_before_rad": before,
            "tremor_rms_after_rad": after,
            "switch_on_reduction_percent": 100.0 * (1.0 - after / before) if before > 0
            else 0.0,
            "error_rms_after_rad": float(np.sqrt(np.mean(np.sum(
                err[log.t >= t_on + settle] ** 2, axis=1)))),
            **_torque_stats(rec, dt_c, t_on),
            "wall_seconds": wall,
        }
        t_log = log.t[::every]
        traces[f"{name}/theta_a"] = log.theta_a[::every]
        traces[f"{name}/u_e"] = log.u_e[::every]
        bar.update()
    bar.close()
    assert t_log is not None
    ref_after = results["no_control"]["tremor_rms_after_rad"]
    for v in results.values():
        v["tremor_rms_reduction_percent"] = 100.0 * (1.0 - v["tremor_rms_after_rad"] / ref_after)
    traces["t"] = t_log
    traces["t_on"] = np.array(t_on)
    traces.update(preset=np.array(tm.params.name), c_a=np.array(tm.params.wrist.c_a),
                  seed=np.array(seed))
    findings: dict[str, Any] = {"all_within_torque_limit": all(
        v["peak_torque_nm"] <= lim.torque_limit + 1e-12 for v in results.values())}
    if "active_mrac" in results:
        a = results["active_mrac"]["tremor_rms_reduction_percent"]
        findings["active_reduction_at_least_50_percent"] = a >= 50.0
        if "passive_pd" in results:
            findings["active_beats_passive"] = a > results["passive_pd"][
                "tremor_rms_reduction_percent"]
    summary = {
        "scenario": "tremor", "figure": "Fig. 13", "duration_s": T, "t_on_s": t_on,
        "settle_s": settle, "c_a": tm.params.wrist.c_a,
        "c_a_source": "random (seed)" if isinstance(c_a, str) else
        "parameters" if c_a is None else "argument", "seed": seed, "preset": tm.params.name,
        "wrist": wrist_to_dict(tm.params.wrist),
        "kalman": kalman, "torque_limit_nm": lim.torque_limit, "band_hz": [4.0, 8.0],
        "gains": {"k_p": pd.k_p, "k_d": pd.k_d, "c_V": 0.5, "adaptation_gain": 0.2,
                  "basis_hz": "4:0.25:8 (17)"},
        "tremor": {"frequencies_hz": dist.frequencies_hz.tolist(), "scale_nm": dist.scale},
        "kappa_m_range": [float(kap.min()), float(kap.max())], "stability": stab,
        "identification": {"success": bool(fitted.success), "verdict": fitted.verdict},
        "jacobian": jac.summary(),
        "controllers": results, "findings": findings,
    }
    return _write(None if out_dir is None else Path(out_dir), "fig13", summary, traces,
                  plot_fig13 if figure else None)


# --------------------------------------------------------------------------------------------
# figures (from the saved traces)
# --------------------------------------------------------------------------------------------


def _names(traces: Mapping[str, Any]) -> list[str]:
    return sorted({k.split("/")[0] for k in traces if "/" in k},
                  key=lambda n: (AUGMENTATION_CONTROLLERS + TREMOR_CONTROLLERS).index(n))


def _title(traces: Mapping[str, Any], figure: str) -> str:
    """``figure`` with the run's parameters (preset, ``c_a``, seed) when the traces carry
    them."""
    info = []
    for key, fmt in (("preset", "preset {}"), ("c_a", "$c_a$ = {:.3g}"), ("seed", "seed {}")):
        if key in traces:
            v = np.asarray(traces[key]).item()
            info.append(fmt.format(v))
    return figure + (f" ({', '.join(info)})" if info else "")


def plot_fig12(traces: Mapping[str, Any], path: str | Path) -> Path:
    """Fig. 12: ``θ_a`` against the reference for each controller, and ``||ε_p||`` (degrees,
    every line labelled, the run's parameters in the title)."""
    from ..plotting import pyplot, save_figure

    plt = pyplot()
    t = np.asarray(traces["t"])
    r = np.asarray(traces["reference"])
    names = _names(traces)
    fig, ax = plt.subplots(len(names) + 1, 1, figsize=(8, 2.5 * (len(names) + 1) + 0.6),
                           sharex=True)
    rd = np.degrees(r)
    for i, n in enumerate(names):
        th = np.degrees(np.asarray(traces[f"{n}/theta_a"]))
        ax[i].plot(t, rd[:, 0], "b-", lw=1.2, label="RUD reference $\\theta_{r,1}$")
        ax[i].plot(t, th[:, 0], "r:", lw=2.0, label="RUD $\\theta_{a,1}$")
        ax[i].plot(t, rd[:, 1], "k--", lw=0.8, label="FE reference $\\theta_{r,2}$")
        ax[i].plot(t, th[:, 1], "g-.", lw=0.8, label="FE $\\theta_{a,2}$")
        ax[i].set_ylabel("$\\theta_a$ [deg]")
        ax[i].set_title(f"({'abc'[i] if i < 3 else i}) {_LABELS[n]}", fontsize=9)
        ax[i].legend(loc="center left", bbox_to_anchor=(1.0, 0.5), fontsize=7)
    for n in names:
        e = np.degrees(np.linalg.norm(np.asarray(traces[f"{n}/theta_a"]) - r, axis=1))
        ax[-1].plot(t, e, label=_LABELS[n])
    ax[-1].set_ylabel("$\\|\\varepsilon_p\\|$ [deg]")
    ax[-1].set_xlabel("t [s]")
    ax[-1].legend(loc="center left", bbox_to_anchor=(1.0, 0.5), fontsize=7)
    for a in ax:
        a.grid(True, alpha=0.3)
    fig.suptitle(_title(traces, "Fig. 12: light-power augmentation"), fontsize=10)
    fig.tight_layout()
    return save_figure(fig, path)


def plot_fig13(traces: Mapping[str, Any], path: str | Path) -> Path:
    """Fig. 13: ``||ε_p||`` [deg] and ``||u_e||`` of the tremor controllers (no clipping:
    the axes hold every trace; switch-on marked and labelled)."""
    from ..plotting import pyplot, save_figure

    plt = pyplot()
    t = np.asarray(traces["t"])
    fig, ax = plt.subplots(2, 1, figsize=(9, 7), sharex=True)
    styles = {"no_control": ("k--", 0.8), "passive_pd": ("r:", 1.6),
              "active_mrac": ("b-", 1.2), "active_mrac_bmflc": ("g-", 0.9),
              "active_mrac_tuned": ("m-", 0.7)}
    for n in _names(traces):
        st, lw = styles.get(n, ("-", 1.0))
        ax[0].plot(t, np.degrees(np.linalg.norm(np.asarray(traces[f"{n}/theta_a"]), axis=1)),
                   st, lw=lw, label=_LABELS[n])
        ax[1].plot(t, np.linalg.norm(np.asarray(traces[f"{n}/u_e"]), axis=1), st, lw=lw,
                   label=_LABELS[n])
    t_on = float(np.asarray(traces.get("t_on", 5.0)))
    for a in ax:
        a.axvline(t_on, color="0.5", lw=0.8, label=f"controllers on ($t$ = {t_on:g} s)")
        a.grid(True, alpha=0.3)
        a.set_ylim(bottom=0.0)
        a.legend(fontsize=7, loc="center left", bbox_to_anchor=(1.0, 0.5))
    ax[0].set_ylabel("(a) $\\|\\varepsilon_p\\|$ [deg]")
    ax[1].set_ylabel("(b) $\\|u_e\\|$ [N m]")
    ax[1].set_xlabel("t [s]")
    fig.suptitle(_title(traces, "Fig. 13: tremor suppression (truth reference: the default "
                                "pose)"), fontsize=10)
    fig.tight_layout()
    return save_figure(fig, path)
