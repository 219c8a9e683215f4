"""Kalman fusion of the two IMUs and the six encoders (paper Sec. 5, Fig. 6).

Two sensor sets measure the same relative pose of the hand IMU A2 in the forearm IMU A1:

* the IMUs: the relative orientation ``Θ̃`` (Euler angles, intrinsic z-y-x) and position
  ``d̃_w`` of A2 in A1;
* the six absolute encoders ``θ̃_e``: through the exoskeleton kinematics (Table 1, ``E1 = A1``,
  ``E2 = A2``) they give the same pose, ``T_E1,E2(θ̃_e)``.

Filter design: a **linear** Kalman filter on the pose state
``x = [Θ, d_w, Θ̇, ḋ_w]`` (12) with a white-noise-acceleration process model, fed with two
*converted* measurements: the IMU pose as is, and the encoder pose ``FK(θ̃_e)`` with covariance
``G Σ_e G^T``, ``G = ∂[Θ; d]/∂θ_e`` at the measured angles. The measurement matrix is then the
constant ``H = [I_6 0; I_6 0]``, so no state-dependent linearisation (EKF) is needed. The only
approximation is the first-order covariance of the converted encoder measurement, whose
neglected second-order term is ``O(σ_e²) ≈ 1e-6`` rad for 0.1° encoders: far below the noise.
The Euler-angle state is singular only at ``θ_y = ±90°``, far outside the wrist workspace.
The wrist coordinates follow the authors' code: ``θ_a = [θ_z, θ_x]``, ``θ̇_a = [θ̇_z, θ̇_x]``.

Noise models (SI): IMU errors uniform in ±1° on each Euler angle and ±0.25 cm on each position
component (the Sec. 6.1 levels), variance ``a²/3``; encoders quantised at the paper's 0.1°
resolution, variance ``q²/12``.

Consistency (Bar-Shalom): :func:`consistency_check` runs Monte Carlo trials on synthetic data,
and compares the run-averaged NEES and NIS at each step with the two-sided 95% chi-square bounds
``χ²_{N n}(0.025, 0.975) / N``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin

from ..checks import finite_vector
from ..description.params import ExoParams, Params
from ..exceptions import EstimationError
from ..kinematics.closure import solve_closure
from ..kinematics.exo import _exo_jacobian_from_frames, exo_ik, exo_joint_frames
from ..kinematics.wrist import wrist_transform
from ..rotations import (
    euler_zyx_from_matrix,
    matrix_from_euler_zyx,
    zyx_angles,
    zyx_rate_matrix,
)
from ..signals import SensorReading, WristEstimate

if TYPE_CHECKING:
    from ..model import TawexModel

__all__ = [
    "ConsistencyReport",
    "PoseKalmanFilter",
    "SensorNoise",
    "SensorReading",
    "consistency_check",
    "encoder_pose",
    "exo_ik",
    "sensor_readings",
    "simulate_readings",
    "wna_transition",
]


@dataclass(frozen=True)
class SensorNoise:
    """Sensor error model (half-widths of uniform errors, SI)."""

    imu_angle: float = math.radians(1.0)
    """Half-width of the error of each IMU Euler angle [rad] (Sec. 6.1: ±1°)."""
    imu_position: float = 0.0025
    """Half-width of the error of each IMU position component [m] (Sec. 6.1: ±0.25 cm)."""
    encoder_resolution: float = math.radians(0.1)
    """Encoder quantisation step [rad] (Sec. 2: 0.1°)."""

    def __post_init__(self) -> None:
        for name in ("imu_angle", "imu_position", "encoder_resolution"):
            v = float(getattr(self, name))
            if not (v > 0 and math.isfinite(v)):
                raise EstimationError(f"SensorNoise.{name} must be > 0, got {v}")

    def imu_covariance(self) -> np.ndarray:
        """6x6 covariance of ``[Θ̃, d̃_w]`` (uniform: ``a²/3``)."""
        return np.diag([self.imu_angle**2 / 3] * 3 + [self.imu_position**2 / 3] * 3)

    def encoder_variance(self) -> float:
        """Variance of one encoder angle [rad²] (quantisation: ``q²/12``)."""
        return self.encoder_resolution**2 / 12


class _Kinematics:
    """Exo pose and its Jacobian per joint, Pinocchio-backed when a model is given."""

    def __init__(self, model: TawexModel | ExoParams | Params) -> None:
        self.exo: ExoParams
        self.model: TawexModel | None = None
        if isinstance(model, ExoParams):
            self.exo = model
        elif isinstance(model, Params):
            self.exo = model.exo
        else:
            self.model = model
            self.exo = model.params.exo
            self._data = model.model.createData()
            self._q = model.q_from(np.zeros(2), np.zeros(6))
            self._fid = model.frame_ids["E2"]

    def pose_jacobian(self, theta_e: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(R, p, J)``: E2 in E1 and its LOCAL Jacobian ``[v; ω]`` (6x6)."""
        if self.model is None:  # exo_fk and exo_jacobian from one pass down the chain
            frames = exo_joint_frames(self.exo, theta_e)
            return frames[2], frames[3], _exo_jacobian_from_frames(*frames)
        m = self.model
        q = self._q
        q[m.q_exo] = theta_e
        pin.computeJointJacobians(m.model, self._data, q)
        M = pin.updateFramePlacement(m.model, self._data, self._fid)
        J = pin.getFrameJacobian(m.model, self._data, self._fid, pin.LOCAL)[:, m.v_exo]
        return M.rotation, M.translation, J


def encoder_pose(kin: _Kinematics, theta_e: np.ndarray, var_e: float
                 ) -> tuple[np.ndarray, np.ndarray]:
    """Converted encoder measurement ``z = [Θ, d]`` (6) and its covariance ``G Σ_e G^T``."""
    R, p, J = kin.pose_jacobian(theta_e)
    Theta, E = euler_and_rate_matrix(R)
    G = np.vstack([np.linalg.solve(E, J[3:]), R @ J[:3]])
    return np.concatenate([Theta, p]), var_e * (G @ G.T)


def euler_and_rate_matrix(R: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``Θ = [θx, θy, θz]`` [rad] of one rotation and its rate matrix ``E(Θ)`` (3x3).

    One pose on floats (:func:`tawex_pin.rotations.zyx_angles` and
    :func:`~tawex_pin.rotations.zyx_rate_matrix`): what the IMU view and the converted encoder
    measurement both need.
    """
    tx, ty, tz = zyx_angles(R[0, 0], R[1, 0], R[2, 0], R[2, 1], R[2, 2])
    E = zyx_rate_matrix(math.cos(tx), math.sin(tx), math.cos(ty), math.sin(ty))
    return np.array([tx, ty, tz]), np.array(E).reshape(3, 3)


def _wrap(a: np.ndarray) -> np.ndarray:
    """Angles wrapped to [-π, π)."""
    return (a + np.pi) % (2 * np.pi) - np.pi


class PoseKalmanFilter:
    """Linear Kalman filter of the relative pose of A2 in A1 (module docstring).

    Use :meth:`update` at the control rate; it implements the
    :class:`~tawex_pin.control.base.StateEstimator` protocol (measurement: a
    :class:`SensorReading`, or any object/mapping with ``t``, ``Theta``, ``d_w``, ``theta_e``).
    """

    def __init__(self, model: TawexModel | ExoParams | Params, rate_hz: float = 200.0,
                 noise: SensorNoise | None = None, accel_psd: tuple[float, float] = (200.0, 0.5),
                 R_scale: float = 1.0, x0: np.ndarray | None = None,
                 P0: np.ndarray | None = None, max_coast: float = 0.05) -> None:
        """Args:
        model: Model object (Pinocchio kinematics, fast) or parameters (numpy kinematics).
        rate_hz: Nominal update rate [Hz] (predictions use the actual time stamps).
        noise: Sensor noise model (default :class:`SensorNoise`).
        accel_psd: White-noise-acceleration PSD of the angles [(rad/s²)²/Hz] and of the
            position [(m/s²)²/Hz]; the defaults admit 4-8 Hz tremor of a few degrees.
        R_scale: Factor on every measurement covariance the filter assumes (1 = tuned; the
            consistency test uses 0.1 for a mistuned filter).
        x0: Initial state (12); default: initialised from the first measurement.
        P0: Initial covariance (12x12, symmetric positive definite).
        max_coast: Longest time [s] the filter predicts without any sensor data before
            :meth:`update` raises (a dead sensor must not look like a still wrist; 10 periods
            at 200 Hz by default).

        Raises:
            EstimationError: for invalid rates, PSDs, initial state or covariances.
        """
        if not (rate_hz > 0 and math.isfinite(rate_hz)):
            raise EstimationError(f"rate_hz must be > 0, got {rate_hz}")
        q_r, q_p = (float(v) for v in accel_psd)
        if not (q_r > 0 and q_p > 0 and math.isfinite(q_r) and math.isfinite(q_p)):
            raise EstimationError(f"accel_psd must be finite and > 0, got {accel_psd}")
        if not (R_scale > 0 and math.isfinite(R_scale)):
            raise EstimationError(f"R_scale must be finite and > 0, got {R_scale}")
        if not (max_coast > 0):
            raise EstimationError(f"max_coast must be > 0, got {max_coast}")
        if x0 is not None and not np.all(np.isfinite(np.asarray(x0, dtype=float))):
            raise EstimationError("x0 must be finite")
        if P0 is not None:
            P0a = np.asarray(P0, dtype=float).reshape(12, 12)
            if not (np.all(np.isfinite(P0a)) and np.allclose(P0a, P0a.T)
                    and np.linalg.eigvalsh(P0a)[0] > 0):
                raise EstimationError("P0 must be a finite symmetric positive definite 12x12 "
                                      "matrix")
        self.max_coast = float(max_coast)
        self.kin = _Kinematics(model)
        self.rate_hz = float(rate_hz)
        self.dt = 1.0 / self.rate_hz
        self.noise = SensorNoise() if noise is None else noise
        self.q = np.array([q_r] * 3 + [q_p] * 3)
        self.R_scale = float(R_scale)
        self.R_imu = self.noise.imu_covariance() * self.R_scale
        self.var_e = self.noise.encoder_variance() * self.R_scale
        self._x0 = None if x0 is None else np.array(x0, dtype=float).reshape(12)
        self._P0 = None if P0 is None else np.array(P0, dtype=float).reshape(12, 12)
        self.x = np.zeros(12)
        self.P = np.eye(12)
        self.t: float | None = None
        self.t_measured: float | None = None
        """Time of the last measurement fused [s] (``None`` before the first)."""
        self.initialized = False
        self.nis: float = float("nan")
        """NIS of the last update (``ν^T S^{-1} ν``)."""
        self.nis_dim: int = 0
        """Dimension of the last innovation."""
        self._FQ: tuple[float, np.ndarray, np.ndarray] | None = None
        self.reset()

    def reset(self) -> None:
        """Back to the initial state (or uninitialised)."""
        self.t = None
        self.t_measured = None
        self.nis = float("nan")
        self.nis_dim = 0
        if self._x0 is not None:
            self.x = self._x0.copy()
            self.P = self._default_P0() if self._P0 is None else self._P0.copy()
            self.initialized = True
        else:
            self.x = np.zeros(12)
            self.P = np.eye(12)
            self.initialized = False

    def _default_P0(self) -> np.ndarray:
        return np.diag(np.concatenate([np.diag(self.R_imu), [1.0] * 3, [0.1] * 3]))

    def transition(self, dt: float) -> tuple[np.ndarray, np.ndarray]:
        """``F`` and ``Q`` of the white-noise-acceleration model over ``dt`` [s]."""
        return wna_transition(dt, self.q)

    def predict(self, dt: float) -> None:
        """Propagate the state and covariance by ``dt`` [s]."""
        if self._FQ is None or abs(self._FQ[0] - dt) > 1e-12:
            self._FQ = (dt, *self.transition(dt))
        _, F, Q = self._FQ
        self.x = F @ self.x
        self.P = F @ self.P @ F.T + Q

    def _measurements(self, reading: Any) -> tuple[list[np.ndarray], list[np.ndarray]]:
        """The converted measurements of a reading, validated before any state changes.

        Raises:
            EstimationError: a field of the wrong shape or not finite (named), or an IMU
                orientation without its position (or the reverse).
        """
        get = reading.get if isinstance(reading, dict) else (
            lambda k: getattr(reading, k, None))
        zs: list[np.ndarray] = []
        Rs: list[np.ndarray] = []
        Th, d, th_e = (_reading_field(get, k, n) for k, n in (("Theta", 3), ("d_w", 3),
                                                             ("theta_e", 6)))
        if (Th is None) != (d is None):
            raise EstimationError("measurement: the IMU pose needs both Theta and d_w, got "
                                  + ("Theta" if d is None else "d_w") + " only")
        if Th is not None and d is not None:
            zs.append(np.concatenate([Th, d]))
            Rs.append(self.R_imu)
        if th_e is not None:
            z, R = encoder_pose(self.kin, th_e, self.var_e)  # finite for finite angles
            zs.append(z)
            Rs.append(R)
        return zs, Rs

    def correct(self, zs: list[np.ndarray], Rs: list[np.ndarray]) -> None:
        """Measurement update with pose measurements ``zs`` (6 each) of covariances ``Rs``.

        ``H`` stacks one ``[I_6 0]`` per measurement; the NIS is that of the stacked innovation.
        """
        m = len(zs)
        if m == 0:
            self.nis, self.nis_dim = float("nan"), 0
            return
        n = 6 * m
        x, P = self.x, self.P
        nu = np.empty(n)
        S = np.empty((n, n))
        PHt = np.empty((12, n))
        for i in range(m):
            a = 6 * i
            nu[a:a + 6] = zs[i] - x[:6]
            nu[a:a + 3] = _wrap(nu[a:a + 3])
            PHt[:, a:a + 6] = P[:, :6]
            for j in range(m):
                S[a:a + 6, 6 * j:6 * j + 6] = P[:6, :6]
            S[a:a + 6, a:a + 6] += Rs[i]
        try:
            L = np.linalg.cholesky(S)
        except np.linalg.LinAlgError as exc:
            raise EstimationError("innovation covariance is not positive definite") from exc
        w = np.linalg.solve(L, np.column_stack([nu, PHt.T]))
        self.nis = float(w[:, 0] @ w[:, 0])
        self.nis_dim = n
        K = np.linalg.solve(L.T, w[:, 1:]).T  # P H^T S^{-1}  (12, n)
        x_new = x + K @ nu
        KH = np.zeros((12, 12))
        for i in range(m):
            KH[:, :6] += K[:, 6 * i:6 * i + 6]
        IKH = np.eye(12) - KH
        KRK = np.zeros((12, 12))
        for i in range(m):
            Ki = K[:, 6 * i:6 * i + 6]
            KRK += Ki @ Rs[i] @ Ki.T
        P_new = IKH @ P @ IKH.T + KRK  # Joseph form
        if not (math.isfinite(float(x_new @ x_new)) and np.isfinite(P_new).all()):
            raise EstimationError("Kalman state became non-finite (the filter diverged); "
                                  "state kept at the last good update")
        self.x, self.P = x_new, P_new

    def _initialize(self, zs: list[np.ndarray], Rs: list[np.ndarray]) -> None:
        if not zs:
            raise EstimationError("cannot initialise the Kalman filter without a measurement")
        try:
            info = sum(np.linalg.inv(R) for R in Rs)
            Pp = np.linalg.inv(info)
        except np.linalg.LinAlgError as exc:
            raise EstimationError("cannot initialise the Kalman filter: singular measurement "
                                  "covariance (singular exoskeleton pose?)") from exc
        x = np.zeros(12)
        x[:6] = Pp @ sum(np.linalg.solve(R, z) for R, z in zip(Rs, zs, strict=True))
        P = np.zeros((12, 12))
        P[:6, :6] = Pp
        P[6:, 6:] = np.diag([1.0] * 3 + [0.1] * 3)
        if not (np.all(np.isfinite(x)) and np.all(np.isfinite(P))):
            raise EstimationError("cannot initialise the Kalman filter: non-finite initial "
                                  "state")
        self.x, self.P = x, P
        self.initialized = True

    def update(self, t: float, measurement: Any) -> WristEstimate:
        """Predict to ``t`` [s], fuse ``measurement`` and return the wrist estimate.

        The measurement is validated first; when any check fails the filter state is left as
        it was (a failed update can be retried or the filter reset).

        Raises:
            EstimationError: a non-finite or decreasing ``t``, a malformed or non-finite
                measurement field (named), no sensor data for more than ``max_coast``, or a
                diverged (non-finite) state.
        """
        t = float(t)
        if not math.isfinite(t):
            raise EstimationError(f"time stamp t = {t} is not finite")
        if self.t is not None and t < self.t:
            raise EstimationError(f"time went backwards ({self.t} -> {t})")
        zs, Rs = self._measurements(measurement)
        if not self.initialized:
            self._initialize(zs, Rs)
            self.nis, self.nis_dim = float("nan"), 0
        else:
            last = self.t_measured if self.t_measured is not None else self.t
            if not zs and last is not None and t - last > self.max_coast:
                raise EstimationError(f"no sensor data for {t - last:.4g} s (more than "
                                      f"max_coast = {self.max_coast:g} s)")
            dt = self.dt if self.t is None else t - self.t
            x, P, FQ = self.x, self.P, self._FQ
            try:
                if dt > 0:
                    self.predict(dt)
                self.correct(zs, Rs)
            except EstimationError:
                self.x, self.P, self._FQ = x, P, FQ
                raise
        self.t = t
        if zs:
            self.t_measured = t
        th_e = measurement.get("theta_e") if isinstance(measurement, dict) else getattr(
            measurement, "theta_e", None)
        return self.estimate(t, None if th_e is None else np.asarray(th_e, float))

    def estimate(self, t: float, theta_e: np.ndarray | None = None) -> WristEstimate:
        """The current state as a :class:`~tawex_pin.control.base.WristEstimate`."""
        x = self.x
        return WristEstimate(t=t, theta_a=np.array([x[2], x[0]]),
                             theta_a_dot=np.array([x[8], x[6]]), Theta=x[:3].copy(),
                             d_w=x[3:6].copy(), theta_e=theta_e)

    @property
    def std(self) -> np.ndarray:
        """Standard deviations of the state (12)."""
        return np.sqrt(np.diag(self.P))


# --------------------------------------------------------------------------------------------
# Synthetic data and consistency
# --------------------------------------------------------------------------------------------


def wna_transition(dt: float, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``F`` and the exact discrete ``Q`` of the white-noise-acceleration model (12 states).

    State ``[pose (6), rate (6)]``; ``q`` (6) the acceleration PSD of each pose component.

    Args:
        dt: Time step [s].
        q: PSDs [(unit/s²)²/Hz].
    """
    F = np.eye(12)
    F[:6, 6:] = dt * np.eye(6)
    Q = np.zeros((12, 12))
    Q[:6, :6] = np.diag(q * dt**3 / 3)
    Q[:6, 6:] = Q[6:, :6] = np.diag(q * dt**2 / 2)
    Q[6:, 6:] = np.diag(q * dt)
    return F, Q


def _reading_field(get: Any, name: str, n: int) -> np.ndarray | None:
    """Field ``name`` of a reading as a finite ``(n,)`` array, or ``None`` when absent."""
    v = get(name)
    if v is None:
        return None
    return finite_vector(f"measurement.{name}", v, n, EstimationError)


def simulate_readings(params: Params, n_runs: int, n_steps: int, rng: np.random.Generator,
                      rate_hz: float = 200.0, accel_psd: tuple[float, float] = (0.5, 1e-3),
                      noise: SensorNoise | None = None, quantize: bool = True
                      ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Synthetic truth and sensor data for ``n_runs`` independent runs.

    The truth follows the filter's own process model (white-noise acceleration, exact discrete
    ``Q``) from the default pose (``θ_a = 0``) at rest; the IMUs add uniform errors, the encoders
    read the exact inverse kinematics of the true pose, quantised (or, with
    ``quantize=False``, plus a uniform error of the same variance).

    Returns:
        ``(X, Z_imu, TH_e, t)``: truth ``(n_runs, n_steps, 12)``, IMU pose readings
        ``(n_runs, n_steps, 6)``, encoder readings ``(n_runs, n_steps, 6)``, times ``(n_steps,)``.
    """
    noise = SensorNoise() if noise is None else noise
    dt = 1.0 / rate_hz
    R0, p0 = wrist_transform(params.wrist, np.zeros(2))
    th0 = solve_closure(params, np.zeros(2)).theta_e
    F, Q = wna_transition(dt, np.array([accel_psd[0]] * 3 + [accel_psd[1]] * 3))
    Lq = np.linalg.cholesky(Q)
    X = np.zeros((n_runs, n_steps, 12))
    x = np.zeros((n_runs, 12))
    x[:, :3] = euler_zyx_from_matrix(R0)
    x[:, 3:6] = p0
    for k in range(n_steps):
        if k:
            x = x @ F.T + rng.standard_normal((n_runs, 12)) @ Lq.T
        X[:, k] = x
    TH = np.zeros((n_runs, n_steps, 6))
    th = np.broadcast_to(th0, (n_runs, 6)).copy()
    for k in range(n_steps):
        th = exo_ik(params.exo, matrix_from_euler_zyx(X[:, k, :3]), X[:, k, 3:6], th)
        TH[:, k] = th
    a = np.array([noise.imu_angle] * 3 + [noise.imu_position] * 3)
    Z = X[..., :6] + rng.uniform(-1.0, 1.0, (n_runs, n_steps, 6)) * a
    r = noise.encoder_resolution
    TH_e = r * np.round(TH / r) if quantize else TH + rng.uniform(-r / 2, r / 2, TH.shape)
    return X, Z, TH_e, np.arange(n_steps) * dt


def sensor_readings(params: Params, Theta: np.ndarray, d_w: np.ndarray, rng: np.random.Generator,
                    noise: SensorNoise | None = None, quantize: bool = True,
                    theta_e0: np.ndarray | None = None
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Sensor readings along a given pose trajectory of A2 in A1.

    Args:
        params: Parameters (exoskeleton kinematics).
        Theta: ``(n, 3)`` true Euler angles [rad].
        d_w: ``(n, 3)`` true positions [m].
        rng: Random generator.
        noise: Sensor noise model.
        quantize: Quantised encoders (else uniform dither of the same variance).
        theta_e0: Exo angles near the first pose (default: closure at ``θ_a = 0``).

    Returns:
        ``(Z_imu (n, 6), theta_e_read (n, 6), theta_e_true (n, 6))``.
    """
    noise = SensorNoise() if noise is None else noise
    Theta = np.asarray(Theta, float)
    d_w = np.asarray(d_w, float)
    th = solve_closure(params, np.zeros(2)).theta_e if theta_e0 is None else theta_e0
    TH = np.zeros((Theta.shape[0], 6))
    Rs = matrix_from_euler_zyx(Theta)
    for k in range(Theta.shape[0]):  # continuation: each solve starts from the previous one
        th = exo_ik(params.exo, Rs[k], d_w[k], th)
        TH[k] = th
    a = np.array([noise.imu_angle] * 3 + [noise.imu_position] * 3)
    Z = np.concatenate([Theta, d_w], axis=1) + rng.uniform(-1.0, 1.0, (Theta.shape[0], 6)) * a
    r = noise.encoder_resolution
    TH_read = r * np.round(TH / r) if quantize else TH + rng.uniform(-r / 2, r / 2, TH.shape)
    return Z, TH_read, TH


@dataclass(frozen=True)
class ConsistencyReport:
    """NEES/NIS consistency of a filter on Monte Carlo runs (95% chi-square bounds)."""

    n_runs: int
    n_steps: int
    anees: np.ndarray = field(repr=False)
    """Run-averaged NEES per step (state dimension 12)."""
    anis: np.ndarray = field(repr=False)
    """Run-averaged NIS per step (innovation dimension 12)."""
    nees_bounds: tuple[float, float]
    """``χ²_{12N}(0.025, 0.975) / N``."""
    nis_bounds: tuple[float, float]
    """``χ²_{12N}(0.025, 0.975) / N``."""
    nees_fraction: float
    """Fraction of steps whose ANEES lies inside the bounds (≈ 0.95 when consistent)."""
    nis_fraction: float
    """Fraction of steps whose ANIS lies inside the bounds."""
    min_fraction: float
    """Fraction required by :attr:`passed`."""

    @property
    def mean_anees(self) -> float:
        """Time average of the ANEES (12 when consistent)."""
        return float(np.mean(self.anees))

    @property
    def mean_anis(self) -> float:
        """Time average of the ANIS (12 when consistent)."""
        return float(np.mean(self.anis))

    @property
    def passed(self) -> bool:
        """Both fractions at least :attr:`min_fraction`."""
        return self.nees_fraction >= self.min_fraction and self.nis_fraction >= self.min_fraction

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary."""
        return {"n_runs": self.n_runs, "n_steps": self.n_steps, "mean_anees": self.mean_anees,
                "mean_anis": self.mean_anis, "nees_bounds": list(self.nees_bounds),
                "nis_bounds": list(self.nis_bounds), "nees_fraction": self.nees_fraction,
                "nis_fraction": self.nis_fraction, "passed": self.passed}


def _chi2_quantiles(dof: int, probabilities: tuple[float, float] = (0.025, 0.975)) -> np.ndarray:
    """Quantiles of the chi-square distribution with ``dof`` degrees of freedom.

    ``2 P^{-1}(dof/2, p)`` with the inverse regularised lower incomplete gamma function: the
    formula of ``scipy.stats.chi2.ppf`` (the same numbers, bitwise), from ``scipy.special``,
    which costs ~0.4 s to import instead of ~1 s for ``scipy.stats``.

    Args:
        dof: Degrees of freedom (> 0).
        probabilities: Lower-tail probabilities in (0, 1).
    """
    from scipy.special import gammaincinv

    return 2.0 * gammaincinv(dof / 2, np.asarray(probabilities, dtype=float))


def consistency_check(model: TawexModel | Params, n_runs: int = 30, n_steps: int = 200,
                      rng: np.random.Generator | None = None, R_scale: float = 1.0,
                      accel_psd: tuple[float, float] = (0.5, 1e-3),
                      noise: SensorNoise | None = None, quantize: bool = True,
                      skip: int = 10, min_fraction: float = 0.85) -> ConsistencyReport:
    """Monte Carlo NEES/NIS test of :class:`PoseKalmanFilter` on synthetic data.

    The filter starts from a draw of its own prior around the truth, is tuned with the true
    ``accel_psd`` and the sensor model times ``R_scale``.

    Args:
        model: Model object or parameters (truth kinematics and filter kinematics).
        n_runs: Monte Carlo runs ``N``.
        n_steps: Samples per run (at 200 Hz).
        rng: Random generator (default seeded).
        R_scale: Measurement-covariance factor of the filter (1 tuned; 0.1 mistuned).
        accel_psd: Process PSD of the truth and the filter.
        noise: Sensor noise (truth and filter).
        quantize: Quantised encoders (else uniform dither of the same variance).
        skip: Initial steps left out of the fractions (start-up).
        min_fraction: Required fraction of steps inside the bounds.
    """
    params = model if isinstance(model, Params) else model.params
    rng = np.random.default_rng(20201) if rng is None else rng
    noise = SensorNoise() if noise is None else noise
    X, Z, TH, t = simulate_readings(params, n_runs, n_steps, rng, accel_psd=accel_psd,
                                    noise=noise, quantize=quantize)
    P0 = np.diag([noise.imu_angle**2 / 3] * 3 + [noise.imu_position**2 / 3] * 3
                 + [1e-4] * 3 + [1e-6] * 3)
    L0 = np.linalg.cholesky(P0)
    nees = np.zeros((n_runs, n_steps))
    nis = np.zeros((n_runs, n_steps))
    for i in range(n_runs):
        x0 = X[i, 0] + L0 @ rng.standard_normal(12)
        kf = PoseKalmanFilter(model, noise=noise, accel_psd=accel_psd, R_scale=R_scale,
                              x0=x0, P0=P0)
        kf.t = float(t[0])
        for k in range(n_steps):
            if k:
                kf.update(float(t[k]), SensorReading(t[k], Z[i, k, :3], Z[i, k, 3:], TH[i, k]))
                nis[i, k] = kf.nis
            err = X[i, k] - kf.x
            err[:3] = _wrap(err[:3])
            nees[i, k] = err @ np.linalg.solve(kf.P, err)
    anees = nees.mean(axis=0)
    anis = nis[:, 1:].mean(axis=0)
    lo, hi = _chi2_quantiles(12 * n_runs) / n_runs
    b = (float(lo), float(hi))
    sel_e = anees[skip:]
    sel_n = anis[max(skip - 1, 0):]
    return ConsistencyReport(
        n_runs=n_runs, n_steps=n_steps, anees=anees, anis=anis, nees_bounds=b, nis_bounds=b,
        nees_fraction=float(np.mean((sel_e >= lo) & (sel_e <= hi))),
        nis_fraction=float(np.mean((sel_n >= lo) & (sel_n <= hi))), min_fraction=min_fraction)
