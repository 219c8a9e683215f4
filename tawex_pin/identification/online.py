"""Online physical wrist identification: Gauss-Newton over the Eq. 31-33 parameters, one sample
per call, with the stored window re-linearised as the estimate moves.

:class:`OnlineWristEstimator` takes one measured pose ``(Θ, d_w)`` per call (200 Hz) and refines
the 19 parameters of :mod:`.physical` (``c_a``, ``d_S1..3``, ``R_S1..3``), so a controller can
use ``Ĵ_eps_u`` while the wrist is being learnt and while it changes (cuff slip).

**Window re-linearisation** (default, ``chunk > 0``; an incremental batch Gauss-Newton over a
moving horizon). The estimate ``x`` lives in the chart of :func:`~.physical.pack_params`
(rotation vectors about the identity). Every sample ``i`` of the window (the last
``horizon_s``, at most ``4·memory_s``) is stored with its latent pose ``θ_a*,i`` and its
linearisation ``Z_i = [H_i | e_i]``: ``H_i = (I - J_a (J_aᵀJ_a)^{-1} J_aᵀ) J_x`` the weighted
parameter Jacobian projected off the latent directions (the variable projection of
:mod:`.physical`, after one latent Gauss-Newton step) and ``e_i = r_p,i - H_i x_lin``, so that
``½|e_i + H_i x|²`` is the sample's cost near the linearisation point ``x_lin``. The window's
quadratic model is ``½ xᵀΛx + cᵀx`` with ``Λ = Σ ω_i H_iᵀH_i``, ``c = Σ ω_i H_iᵀ e_i`` and the
forgetting weights ``ω_i = λ^(updates since i)``, ``λ = 1 - 1/(memory_s·rate_hz)`` (1 without
forgetting). Per update:

1. the new sample's latent pose is predicted at constant rate and corrected by one
   Gauss-Newton step; the sample is stored and its linearisation added to the model;
2. the next ``chunk`` stored samples of the current **sweep** are re-linearised at the sweep's
   point ``x_lin`` (their latent poses moved by one more Gauss-Newton step); their new minus
   old contributions are accumulated aside (one batched evaluation for the new sample and the
   chunk, :func:`_chunk_kernel`);
3. when the sweep has covered the window, the accumulated contributions replace the old ones
   (the model is then the batch Gauss-Newton model of the whole window at ``x_lin``), the
   estimate steps to the model's minimum (one Gauss-Newton iteration of the window) and the
   next sweep starts at the new estimate; in between, the estimate steps to the minimum of the
   current model (the new samples only changed it) with the inverse of the last sweep.

The step solves ``(Λ + p Λ_0 + w_g² GᵀG) δx = -(Λx + c + p Λ_0 (x - x_prior) + w_g² Gᵀ g)``
with ``Λ_0`` the Sec. 6.1 prior of :mod:`.physical`, ``p = Σω_i / n`` (the prior weighs as in
the offline MAP fit of all ``n`` absorbed samples and is forgotten with them), ``g, G`` the
gauge rows of :mod:`.physical` (``w_g² = Σω_i/σ_Θ²``; linearised between sweeps); ``c_a`` is
held at a bound of [0, 1] it would cross; the step is clipped to ``max_step`` reference scales.
Without forgetting and once the sweeps have converged the estimate is the offline MAP fit of
:func:`~.physical.fit_physical` on the same samples (same weights, prior and gauge; the tests
check the normal equations to 1e-10 and the converged fit). Samples measured while the monitor
froze the estimator are kept in the window (``keep_frozen``) and absorbed by later sweeps.
:meth:`OnlineWristEstimator.refine` runs whole-window iterations without new data.

**Plain recursive Gauss-Newton** (``chunk = 0``, the estimator before the window; each sample is
linearised once, at the estimate of its time; closed forms, no batched numpy):

1. the latent pose ``θ_a*`` is predicted at constant rate and corrected by one Gauss-Newton
   step on the six weighted residuals ``r = [(Θ_model - Θ)/σ_Θ, (d_model - d_w)/σ_d]``;
2. the residual and the parameter Jacobian are projected off the latent directions (as above);
3. information with forgetting, ``Λ_k = λ_k Λ_{k-1} + Hᵀ H`` with ``λ_k = 1 - 1/n_mem``: the
   effective memory ``n_mem`` grows as ``growth · k`` while the estimate converges (the first
   ``converge_s`` of excited data: information gathered at poor linearisation points is
   forgotten quickly), then by one sample per sample, capped at ``memory_s · rate_hz`` (a
   parameter drifting at constant rate is followed with a lag of about ``memory_s``);
   the step ``δx = -(Λ_k + Λ_0/n_mem + w_g² GᵀG)^{-1}(Hᵀ r + Λ_0 (x - x_prior)/n_mem +
   w_g² Gᵀ g)`` (``w_g² = n_mem/σ_Θ²``; the prior pull is refreshed every ``monitor_every``
   samples); rotations are updated on the manifold, ``R_Sk <- R_Sk Exp(δφ_k)``;
   ``c_a`` is kept in [0, 1]; the step is clipped to ``max_step`` reference scales.

**Excitation monitor** (information-matrix conditioning). Every ``monitor_every`` samples the
windowed (``window_s``, exponential) covariance of the motion features
``f = [θz, θx, θz², θz θx, θx²] / 10°`` -- the information matrix of a quadratic surface over
the measured wrist coordinates -- is checked: ``λ_min/λ_max >= min_excitation`` (both axes move,
independently, over a range) and the windowed std of ``θz`` (RUD) and ``θx`` (FE) above
``min_motion``. The measure does not depend on the parameter estimate (the physical
information matrix is degenerate at the nominal start and near ``c_a = 0, 1``). When a test
fails the estimator is **frozen**: parameters and information are left unchanged (no wind-up of
the forgetting), and the status says which axis does not move. The estimate is **trusted** once
``settle_s`` seconds of excited data have been absorbed; a frozen estimator stays trusted (its
estimate is the last good one), a fresh one is not.

A non-finite sample is rejected (status ``rejected``), never absorbed: estimates stay finite.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..description.params import WristParams
from ..exceptions import ControlError, EstimationError, IdentificationError, ParameterError
from .physical import N_PARAMS, PRIOR_SIGMAS, REFERENCE_SCALES, pack_params

__all__ = ["OnlineJacobian", "OnlineSettings", "OnlineStatus", "OnlineWristEstimator"]


@dataclass(frozen=True)
class OnlineSettings:
    """Settings of :class:`OnlineWristEstimator`.

    Attributes:
        rate_hz: Sample rate [Hz] (converts the times below to samples).
        memory_s: Longest memory ``τ`` [s] (``inf``: no forgetting). The estimate of a
            parameter drifting at constant rate lags by about ``τ``.
        sigma_theta: Euler-angle noise std [rad] (residual weight).
        sigma_d: Displacement noise std [m] (residual weight).
        window_s: Window of the excitation monitor [s].
        min_motion: Smallest windowed std of ``θz`` and ``θx`` [rad] counted as motion.
        min_excitation: Smallest ``λ_min/λ_max`` of the windowed motion-feature covariance
            (see the module doc) counted as rich enough [-].
        monitor_every: Samples between monitor evaluations.
        settle_s: Excited data [s] before the estimate is trusted.
        max_step: Largest parameter step per sample in units of the reference scales.
        growth: Memory growth while the estimate converges: the effective memory after ``n``
            updates is ``growth·n + 1`` samples for the first ``converge_s`` seconds of
            excited data, so the information gathered at the early (poor) linearisation
            points is forgotten as the estimate improves (annealed forgetting); from then on
            it grows by one sample per sample. Both are capped at ``memory_s·rate_hz``.
        converge_s: Excited data [s] of the converging phase (see ``growth``).
        chunk: Stored samples re-linearised per update (window re-linearisation, see the
            module doc); ``0`` selects the plain recursive Gauss-Newton (each sample linearised
            once, at the estimate of its time; ``growth`` and ``converge_s`` apply only there).
        horizon_s: Longest stored window [s] of the re-linearisation; with a finite
            ``memory_s`` the window is at most ``4·memory_s`` (older samples weigh < 2 %).
            A sample leaving the window keeps its last linearisation (it stays in the
            information, frozen).
        keep_frozen: Window re-linearisation only: samples measured while the estimator is
            frozen are kept in the window (not absorbed: parameters and information stay
            unchanged while frozen) and are absorbed by the sweep once the estimator updates
            again, so no recorded sample is lost (the offline fit uses them all).
    """

    rate_hz: float = 200.0
    memory_s: float = 2.0
    sigma_theta: float = math.radians(1.0) / math.sqrt(3.0)
    sigma_d: float = 0.0025 / math.sqrt(3.0)
    window_s: float = 2.0
    min_motion: float = math.radians(2.0)
    min_excitation: float = 1e-3
    monitor_every: int = 20
    settle_s: float = 5.0
    max_step: float = 0.05
    growth: float = 0.05
    converge_s: float = 2.0
    chunk: int = 16
    horizon_s: float = 20.0
    keep_frozen: bool = True

    def __post_init__(self) -> None:
        for nm in ("rate_hz", "memory_s", "sigma_theta", "sigma_d", "window_s", "min_motion",
                   "settle_s", "max_step", "growth", "converge_s", "horizon_s"):
            v = float(getattr(self, nm))
            if math.isnan(v) or v <= 0:
                raise ParameterError(f"online.{nm}", f"must be > 0, got {v}")
        for nm in ("rate_hz", "sigma_theta", "sigma_d", "window_s", "min_motion", "settle_s",
                   "max_step", "horizon_s"):
            if not math.isfinite(float(getattr(self, nm))):
                raise ParameterError(f"online.{nm}", "must be finite")
        if not 0 <= self.min_excitation < 1:
            raise ParameterError("online.min_excitation",
                                 f"must lie in [0, 1), got {self.min_excitation}")
        if int(self.monitor_every) != self.monitor_every or self.monitor_every < 1:
            raise ParameterError("online.monitor_every",
                                 f"must be an integer >= 1, got {self.monitor_every}")
        if int(self.chunk) != self.chunk or self.chunk < 0:
            raise ParameterError("online.chunk", f"must be an integer >= 0, got {self.chunk}")

    @property
    def forgetting(self) -> float:
        """Forgetting factor of the longest memory, ``λ = 1 - 1/(τ f_s)`` [-] (1 without
        forgetting); while converging the factor is smaller (see ``growth``)."""
        return 1.0 if math.isinf(self.memory_s) else 1.0 - 1.0 / (self.memory_s * self.rate_hz)


@dataclass(frozen=True)
class OnlineStatus:
    """What one update did.

    Attributes:
        t: Sample time [s] (count / rate if not given).
        state: ``updating``, ``frozen`` or ``rejected``.
        trusted: The estimate and its ``Ĵ_eps_u`` may be used.
        reason: Why frozen/rejected/untrusted (empty when updating and trusted).
        excitation: Last monitor value (smallest relative eigenvalue) [-].
        motion: Last windowed stds ``[θz, θx]`` [rad].
    """

    t: float
    state: str
    trusted: bool
    reason: str
    excitation: float
    motion: tuple[float, float]


#: Scale of the monitor's motion features [rad] (10 degrees).
_FEATURE_SCALE = math.radians(10.0)
_JOINT_ORDER = np.array([0, 1, 0, 1])  # joint angles (1-c)θ1, cθ2, cθ1, (1-c)θ2 (Eq. 33)
_EYE3 = np.eye(3)
#: Columns of the window kernel's rows: 19 parameters, the residual, 2 latent coordinates.
_RES, _LAT, _N_COLS = 19, 20, 22


def _rz(u: float) -> np.ndarray:
    c, s = math.cos(u), math.sin(u)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _rx(u: float) -> np.ndarray:
    c, s = math.cos(u), math.sin(u)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def _log(R: np.ndarray) -> np.ndarray:
    """Rotation vector of one rotation (scalar code, angle below pi)."""
    c = min(max((float(R[0, 0] + R[1, 1] + R[2, 2]) - 1.0) * 0.5, -1.0), 1.0)
    th = math.acos(c)
    k = 0.5 * (1.0 + th * th / 6.0) if th < 1e-6 else 0.5 * th / math.sin(th)
    return k * np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])


def _exp_jr(w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``Exp(w)`` and the right Jacobian ``J_r(w)`` of one rotation vector (scalar code):
    ``Exp = I + a K + b K²``, ``J_r = I - b K + e K²`` with ``K = hat(w)``,
    ``K² = w wᵀ - |w|² I``."""
    x, y, z = float(w[0]), float(w[1]), float(w[2])
    th2 = x * x + y * y + z * z
    if th2 < 1e-12:
        a, b, e = 1.0 - th2 / 6.0, 0.5 - th2 / 24.0, 1.0 / 6.0 - th2 / 120.0
    else:
        th = math.sqrt(th2)
        s, c = math.sin(th), math.cos(th)
        a, b, e = s / th, (1.0 - c) / th2, (th - s) / (th2 * th)
    xx, yy, zz, xy, xz, yz = x * x, y * y, z * z, x * y, x * z, y * z
    dR, dJ = 1.0 - b * th2, 1.0 - e * th2
    R = np.array([dR + b * xx, b * xy - a * z, b * xz + a * y,
                  b * xy + a * z, dR + b * yy, b * yz - a * x,
                  b * xz - a * y, b * yz + a * x, dR + b * zz]).reshape(3, 3)
    J = np.array([dJ + e * xx, e * xy + b * z, e * xz - b * y,
                  e * xy - b * z, dJ + e * yy, e * yz + b * x,
                  e * xz + b * y, e * yz - b * x, dJ + e * zz]).reshape(3, 3)
    return R, J


def _scatter(w_theta: float, w_d: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Constant matrices of :func:`_chunk_kernel`: the 15 angular and 18 linear per-sample
    columns to the 21 Jacobian columns, times the residual weights, and the ``d_S1`` block."""
    S_ang = np.zeros((15, _N_COLS))
    S_lin = np.zeros((18, _N_COLS))
    for S in (S_ang, S_lin):
        for base, phi in ((0, 10), (6, 13)):  # joint groups [c_a, φ_k (3), latent 1, latent 2]
            S[base, 0] = 1.0
            S[base + 1:base + 4, phi:phi + 3] = np.eye(3)
            S[base + 4, _LAT] = 1.0
            S[base + 5, _LAT + 1] = 1.0
    S_ang[12:15, 16:19] = np.eye(3)
    S_lin[12:15, 4:7] = np.eye(3)
    S_lin[15:18, 7:10] = np.eye(3)
    I_lin = np.zeros((3, _N_COLS))
    I_lin[:, 1:4] = np.eye(3) * w_d
    return S_ang * w_theta, S_lin * w_d, I_lin


class _Lin:
    """A linearisation point and its per-point constants for :func:`_chunk_kernel`."""

    __slots__ = ("A1", "A1Jr1", "A2", "A3", "Jr2", "Jr3", "c", "coupling", "d1", "d2", "d3",
                 "x", "z1c")

    def __init__(self, x: np.ndarray) -> None:
        self.x = np.array(x, dtype=float)
        self.c = float(x[0])
        self.d1, self.d2, self.d3 = self.x[1:4], self.x[4:7], self.x[7:10]
        (self.A1, Jr1), (self.A2, self.Jr2), (self.A3, self.Jr3) = (
            _exp_jr(self.x[10 + 3 * k:13 + 3 * k]) for k in range(3))
        self.A1Jr1 = self.A1 @ Jr1
        self.z1c = (1.0 - self.c) * self.A1[:, 2]
        self.coupling = np.array([[1.0 - self.c], [self.c], [self.c], [1.0 - self.c]])


def _exp(w: np.ndarray) -> np.ndarray:
    """``Exp(w)`` of one rotation vector (scalar code, the formula of :func:`_exp_jr`, used
    by both the recursive and the window route)."""
    x, y, z = float(w[0]), float(w[1]), float(w[2])
    th2 = x * x + y * y + z * z
    if th2 < 1e-12:
        a, b = 1.0 - th2 / 6.0, 0.5 - th2 / 24.0
    else:
        th = math.sqrt(th2)
        a, b = math.sin(th) / th, (1.0 - math.cos(th)) / th2
    dR = 1.0 - b * th2
    return np.array([dR + b * x * x, b * x * y - a * z, b * x * z + a * y,
                     b * x * y + a * z, dR + b * y * y, b * y * z - a * x,
                     b * x * z - a * y, b * y * z + a * x, dR + b * z * z]).reshape(3, 3)


def _chunk_kernel(lin: _Lin, a: np.ndarray, meas: np.ndarray,
                  scatter: tuple[np.ndarray, np.ndarray, np.ndarray], w: np.ndarray
                  ) -> np.ndarray:
    """Weighted rows ``[J_x | r | J_a]`` (m, 6, 22) of ``m`` samples at latent poses ``a``
    (m, 2) with measurements ``meas`` (m, 6): ``J_x`` (19 parameters in the global chart),
    the residual ``r = [Θ, d_w](a) - meas`` (angles wrapped) and ``J_a`` (2 latent), rows
    times the weights ``w`` (6,) (also in ``scatter``, see :func:`_scatter`). The formulas of
    :func:`~.physical.pose_jacobians` with fewer, larger array operations (rotation columns
    times the right Jacobians of ``R_Sk = Exp(φ_k)``)."""
    m = a.shape[0]
    c = lin.c
    a1, a2 = a[:, 0], a[:, 1]
    U = a.T[_JOINT_ORDER] * lin.coupling  # joint angles (Eq. 33)
    C, S = np.cos(U), np.sin(U)
    cu, su, cv, sv = C[0::2], S[0::2], C[1::2], S[1::2]
    B = np.empty((2, m, 3, 3))  # R_z(u) R_x(v) of both joints
    B[..., 0, 0] = cu
    B[..., 0, 1] = -su * cv
    B[..., 0, 2] = su * sv
    B[..., 1, 0] = su
    B[..., 1, 1] = cu * cv
    B[..., 1, 2] = -cu * sv
    B[..., 2, 0] = 0.0
    B[..., 2, 1] = sv
    B[..., 2, 2] = cv
    P3 = lin.A1 @ B[0]
    P4 = P3 @ lin.A2
    P6 = P4 @ B[1]
    Rw = P6 @ lin.A3
    p3 = lin.d1 + P3 @ lin.d2
    dw = p3 + P6 @ lin.d3
    r20, r21, r22 = Rw[:, 2, 0], Rw[:, 2, 1], Rw[:, 2, 2]
    cy = np.hypot(Rw[:, 0, 0], Rw[:, 1, 0])
    r = np.empty((m, 6))
    r[:, 0] = np.arctan2(r21, r22)
    r[:, 1] = np.arctan2(-r20, cy)
    r[:, 2] = np.arctan2(Rw[:, 1, 0], Rw[:, 0, 0])
    r[:, 3:] = dw
    r -= meas
    r[:, :3] += math.pi
    r[:, :3] %= 2.0 * math.pi
    r[:, :3] -= math.pi
    r *= w
    z1 = lin.A1[:, 2]
    x1, z2, x2 = P3[:, :, 0], P4[:, :, 2], P6[:, :, 0]
    a1c, a2c = a1[:, None], a2[:, None]
    # world-axis columns: joint groups [c_a, φ_k (3), latent (2)] (levers r1, r2), R_S3 block
    X = np.empty((m, 3, 15))
    X[..., 0] = a2c * x1 - a1c * z1
    X[..., 1:4] = lin.A1Jr1
    X[..., 4] = lin.z1c
    X[..., 5] = c * x1
    X[..., 6] = a1c * z2 - a2c * x2
    X[..., 7:10] = P4 @ lin.Jr2
    X[..., 10] = c * z2
    X[..., 11] = (1.0 - c) * x2
    X[..., 12:15] = Rw @ lin.Jr3
    Hh = np.zeros((2, m, 3, 3))  # hat(-r) of the levers: w × r = hat(-r) w
    Hh[0, :, 0, 1] = dw[:, 2] - lin.d1[2]
    Hh[0, :, 1, 2] = dw[:, 0] - lin.d1[0]
    Hh[0, :, 2, 0] = dw[:, 1] - lin.d1[1]
    Hh[1, :, 0, 1] = dw[:, 2] - p3[:, 2]
    Hh[1, :, 1, 2] = dw[:, 0] - p3[:, 0]
    Hh[1, :, 2, 0] = dw[:, 1] - p3[:, 1]
    Hh[..., 1, 0] = -Hh[..., 0, 1]
    Hh[..., 2, 1] = -Hh[..., 1, 2]
    Hh[..., 0, 2] = -Hh[..., 2, 0]
    Y = np.empty((m, 3, 18))
    Y[..., 0:6] = Hh[0] @ X[..., 0:6]
    Y[..., 6:12] = Hh[1] @ X[..., 6:12]
    Y[..., 12:15] = P3
    Y[..., 15:18] = P6
    # Euler rows E^-1 R_wᵀ X; E^-1 of the ZYX angles from R_w (cos θy = cy, sin θy = -r20,
    # (cos θx, sin θx) = (r22, r21)/cy)
    ic = 1.0 / cy
    q1, q2 = r21 * ic * ic, r22 * ic * ic
    Ei = np.zeros((m, 3, 3))
    Ei[:, 0, 0] = 1.0
    Ei[:, 0, 1] = -r20 * q1
    Ei[:, 0, 2] = -r20 * q2
    Ei[:, 1, 1] = r22 * ic
    Ei[:, 1, 2] = -r21 * ic
    Ei[:, 2, 1] = q1
    Ei[:, 2, 2] = q2
    S_ang, S_lin, I_lin = scatter
    J = np.empty((m, 6, _N_COLS))
    J[:, :3] = ((Ei @ np.swapaxes(Rw, 1, 2)) @ X) @ S_ang
    J[:, 3:] = Y @ S_lin
    J[:, 3:] += I_lin
    J[..., _RES] = r
    return J


def _hat(v: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


class OnlineWristEstimator:
    """Online Gauss-Newton identification of the physical wrist, window re-linearisation or
    plain recursive (see the module doc).

    Use::

        est = OnlineWristEstimator()
        for Theta, d_w in stream:
            status = est.update(Theta, d_w)
        wrist = est.wrist()              # current WristParams
        J_w = est.wrist_jacobian_euler() # Ĵ_w at the last pose
    """

    def __init__(self, settings: OnlineSettings | None = None,
                 initial: WristParams | None = None) -> None:
        """Args:
        settings: Estimator settings.
        initial: Starting wrist (default: the Eq. 32 wrist with ``c_a = 0.5`` and identity
            rotations, the centre of the Sec. 6.1 prior).
        """
        self.settings = settings or OnlineSettings()
        self._initial = initial or WristParams(c_a=0.5)
        self._n_mem = (math.inf if math.isinf(self.settings.memory_s)
                       else self.settings.memory_s * self.settings.rate_hz)
        self._lam_w = 1.0 - 1.0 / (self.settings.window_s * self.settings.rate_hz)
        self._w = np.array([1.0 / self.settings.sigma_theta] * 3
                           + [1.0 / self.settings.sigma_d] * 3)
        self._scatter = _scatter(float(self._w[0]), float(self._w[3]))
        self._scale = REFERENCE_SCALES.copy()
        self._inv_scale = 1.0 / REFERENCE_SCALES
        self._prior_info = np.diag(1.0 / PRIOR_SIGMAS**2)
        self._W1 = np.zeros((3, N_PARAMS + 2))
        self._W2 = np.zeros((3, N_PARAMS + 2))
        self._W3 = np.zeros((3, N_PARAMS + 2))
        self._V = np.zeros((3, N_PARAMS + 2))
        self._V[:, 1:4] = np.eye(3)
        self._J = np.zeros((6, N_PARAMS + 2))
        self._dev = np.zeros(N_PARAMS)
        self._x_prior = pack_params(WristParams(c_a=0.5, d_S1=self._initial.d_S1,
                                                d_S2=self._initial.d_S2,
                                                d_S3=self._initial.d_S3))
        st = self.settings
        self._prior_diag = 1.0 / PRIOR_SIGMAS**2
        self._log_lam = 0.0 if math.isinf(self._n_mem) else math.log1p(-1.0 / self._n_mem)
        horizon = st.horizon_s if math.isinf(st.memory_s) else min(st.horizon_s,
                                                                   4.0 * st.memory_s)
        self._R: list[np.ndarray] | None = None
        self._capacity = max(math.ceil(horizon * st.rate_hz), 1) if st.chunk else 0
        self.reset()

    # -- state ------------------------------------------------------------------------------
    def reset(self) -> None:
        """Back to the initial wrist with no information."""
        w = self._initial
        self.c = float(w.c_a)
        self.d = [np.array(w.d_S1, float), np.array(w.d_S2, float), np.array(w.d_S3, float)]
        self.R = [np.array(w.R_S1, float), np.array(w.R_S2, float), np.array(w.R_S3, float)]
        self.a: np.ndarray | None = None
        self._a_prev: np.ndarray | None = None
        self.info = np.zeros((N_PARAMS, N_PARAMS))
        self._mom = np.zeros(6)  # windowed sums of the features f (below)
        self._mom2 = np.zeros((6, 6))  # windowed sums of f fᵀ
        self._mom_w = 0.0
        self.n_samples = 0
        self._n_switch: tuple[int, float] | None = None
        self.n_updates = 0
        self.n_rejected = 0
        self.excited_samples = 0
        self.frozen = True
        self.excitation = 0.0
        self.motion = (0.0, 0.0)
        self._reason = "no data yet"
        self._G = np.zeros((2, N_PARAMS))
        self._prior_grad = np.zeros(N_PARAMS)
        # window re-linearisation state (chunk > 0): estimate in the global chart, the
        # quadratic model ½ xᵀΛx + cᵀx of the stored linearisations, the sample ring buffer
        cap = self._capacity
        self.x = pack_params(w)
        if self.settings.chunk:
            self._set_x(self.x)
        self._Ainv: np.ndarray = np.zeros((N_PARAMS, N_PARAMS))
        self._g_lin = np.zeros(2)
        self._cvec = np.zeros(N_PARAMS)
        self._n_eff = 0.0  # Σ ω of the absorbed samples
        self._n_abs = 0.0  # number of absorbed samples
        self._logw = 0.0
        self._bmeas = np.zeros((cap, 6))
        self._ba = np.zeros((cap, 2))
        self._bZ = np.zeros((cap, 6, N_PARAMS + 1))
        self._bL = np.zeros(cap)
        self._bvalid = np.zeros(cap, dtype=bool)
        self._head = 0
        self._count = 0
        self._ptr = 0
        self._Gg = np.zeros((2, N_PARAMS))
        self._GtG = np.zeros((N_PARAMS, N_PARAMS))
        self._rhs = np.zeros((N_PARAMS, 2))
        self._rhs[0, 1] = 1.0
        self._rows_a = np.zeros((self.settings.chunk + 1, 2))
        self._zs = np.zeros((12 * self.settings.chunk, N_PARAMS + 1))
        self._ws = np.zeros(12 * self.settings.chunk)
        self._rows_m = np.zeros((self.settings.chunk + 1, 6))
        self._bZp = np.zeros((cap, 6, N_PARAMS + 1))  # the sweep's new linearisations
        self._pass_ok = np.zeros(cap, dtype=bool)  # validity after the sweep
        self._acc = np.zeros((N_PARAMS + 1, N_PARAMS + 1))
        self._acc_n = 0.0
        self._acc_cnt = 0.0
        self._start_pass()

    @property
    def R(self) -> list[np.ndarray]:
        """Current ``[R_S1, R_S2, R_S3]`` (computed from the estimate when it moved)."""
        if self._R is None:
            x = self.x
            self._R = [_exp(x[10 + 3 * k:13 + 3 * k]) for k in range(3)]
        return self._R

    @R.setter
    def R(self, value: list[np.ndarray]) -> None:
        self._R = value

    def params(self) -> np.ndarray:
        """Current parameter vector ``x`` (19,) (as :func:`~.physical.pack_params`)."""
        return pack_params(self.wrist())

    def wrist(self) -> WristParams:
        """The current estimate as :class:`WristParams` (joint ranges of the initial wrist)."""
        import dataclasses

        return dataclasses.replace(self._initial, c_a=min(max(self.c, 0.0), 1.0),
                                   d_S1=self.d[0], d_S2=self.d[1], d_S3=self.d[2],
                                   R_S1=_orthonormal(self.R[0]), R_S2=_orthonormal(self.R[1]),
                                   R_S3=_orthonormal(self.R[2]))

    @property
    def trusted(self) -> bool:
        """Enough excited data absorbed (``settle_s``)."""
        return self.excited_samples >= self.settings.settle_s * self.settings.rate_hz

    # -- the kernel -------------------------------------------------------------------------
    def _kernel(self, a1: float, a2: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``y = [Θ, d_w]``, ``J`` (6, 21) (19 parameters, 2 latent) and ``R_w`` at ``θ_a*``.

        The formulas of :func:`~.physical.pose_jacobians` on one pose, with local rotation
        parameters at zero (right Jacobians = I).
        """
        c = self.c
        A1, A2, A3 = self.R
        P1 = A1
        P3 = A1 @ _rz((1 - c) * a1) @ _rx(c * a2)
        P4 = P3 @ A2
        P6 = P4 @ _rz(c * a1) @ _rx((1 - c) * a2)
        Rw = P6 @ A3
        p3 = self.d[0] + P3 @ self.d[1]
        d = p3 + P6 @ self.d[2]
        r20, r21, r22 = float(Rw[2, 0]), float(Rw[2, 1]), float(Rw[2, 2])
        tx = math.atan2(r21, r22)
        ty = math.asin(min(max(-r20, -1.0), 1.0))
        tz = math.atan2(float(Rw[1, 0]), float(Rw[0, 0]))
        cx, sx, cy, sy = math.cos(tx), math.sin(tx), math.cos(ty), math.sin(ty)
        Einv = np.array([[1.0, sx * sy / cy, cx * sy / cy], [0.0, cx, -sx],
                         [0.0, sx / cy, cx / cy]])
        M = Einv @ Rw.T
        z1, x1, z2, x2 = P1[:, 2], P3[:, 0], P4[:, 2], P6[:, 0]
        W1, W2, W3, V = self._W1, self._W2, self._W3, self._V
        W1[:, 0] = -a1 * z1 + a2 * x1
        W2[:, 0] = a1 * z2 - a2 * x2
        W1[:, 10:13] = P1
        W2[:, 13:16] = P4
        W3[:, 16:19] = Rw
        W1[:, 19] = (1 - c) * z1
        W2[:, 19] = c * z2
        W1[:, 20] = c * x1
        W2[:, 20] = (1 - c) * x2
        V[:, 4:7] = P3
        V[:, 7:10] = P6
        Wsum = W1 + W2 + W3
        J = self._J
        J[:3] = M @ Wsum
        J[3:] = _hat(d - self.d[0]) @ (-W1) + _hat(d - p3) @ (-W2)
        J[3:, 1:10] = V[:, 1:10]
        y = np.array([tx, ty, tz, d[0], d[1], d[2]])
        return y, J, Rw

    def _prior_deviation(self) -> np.ndarray:
        """``x - x_prior`` (rotations as rotation vectors, small-angle local coordinates)."""
        dev = self._dev
        dev[0] = self.c - self._x_prior[0]
        dev[1:4] = self.d[0] - self._x_prior[1:4]
        dev[4:7] = self.d[1] - self._x_prior[4:7]
        dev[7:10] = self.d[2] - self._x_prior[7:10]
        for k in range(3):
            dev[10 + 3 * k:13 + 3 * k] = _log(self.R[k])
        return dev

    def _gauge(self, jacobian: bool = True) -> tuple[np.ndarray, np.ndarray]:
        """Gauge rows ``g = [R0_10, R0_21]`` (``R0 = R_S1 R_S2 R_S3``) and, when asked, their
        Jacobian in the local rotation coordinates (closed form: ``L hat(e_j) Rr`` has entry
        ``(i, k)`` equal to ``e_j · (Rr[:, k] × L[i, :])``)."""
        A1, A2, A3 = self.R
        A23 = A2 @ A3
        g = np.array([float(A1[1] @ A23[:, 0]), float(A1[2] @ A23[:, 1])])
        if jacobian:
            G = self._G
            A12 = A1 @ A2
            R0 = A12 @ A3
            for k, (left, right) in enumerate(((A1, A23), (A12, A3), (R0, np.eye(3)))):
                G[0, 10 + 3 * k:13 + 3 * k] = np.cross(right[:, 0], left[1])
                G[1, 10 + 3 * k:13 + 3 * k] = np.cross(right[:, 1], left[2])
        return g, self._G

    # -- one sample -------------------------------------------------------------------------
    def update(self, theta: Any, d_w: Any, t: float | None = None) -> OnlineStatus:
        """Absorb one measured pose.

        Args:
            theta: ``[θx, θy, θz]`` [rad].
            d_w: ``[d_x, d_y, d_z]`` [m].
            t: Time stamp [s] (default ``n / rate``).

        Returns:
            The :class:`OnlineStatus` of this sample. A non-finite sample is rejected (state
            ``rejected``), never absorbed.

        Raises:
            EstimationError: ``theta`` or ``d_w`` not of length 3.
        """
        s = self.settings
        try:
            th = [float(v) for v in theta]
            dd = [float(v) for v in d_w]
        except (TypeError, ValueError) as exc:
            raise EstimationError(f"online wrist identification: Θ and d_w must be numbers, "
                                  f"got {theta!r}, {d_w!r}") from exc
        if len(th) != 3 or len(dd) != 3:
            raise EstimationError(f"online wrist identification: Θ and d_w must have 3 "
                                  f"entries, got {len(th)} and {len(dd)}")
        tt = float(self.n_samples / s.rate_hz) if t is None else float(t)
        self.n_samples += 1
        if not all(math.isfinite(v) for v in th + dd):
            self.n_rejected += 1
            return OnlineStatus(tt, "rejected", self.trusted,
                                f"non-finite sample Θ={th}, d_w={dd} (not absorbed)",
                                self.excitation, self.motion)
        if s.chunk == 0:
            return self._update_recursive(th, dd, tt)
        return self._update_window(th, dd, tt)

    def _latent_start(self, th: list[float]) -> np.ndarray:
        """Constant-rate prediction of the latent pose (the measured ``[θz, θx]`` at first)."""
        if self.a is None:
            return np.array([th[2], th[0]])
        if self._a_prev is not None:
            return 2.0 * self.a - self._a_prev
        return self.a.copy()

    def _monitor_sample(self, th: list[float]) -> None:
        """Windowed moments of the motion features of one sample; the monitor when due."""
        s = self.settings
        lw = self._lam_w
        u1, u2 = th[2] / _FEATURE_SCALE, th[0] / _FEATURE_SCALE
        f = np.array([u1, u2, u1 * u1, u1 * u2, u2 * u2, 0.0])
        self._mom *= lw
        self._mom += f
        self._mom2 *= lw
        self._mom2 += f[:, None] * f
        self._mom_w = lw * self._mom_w + 1.0
        if self.n_samples % s.monitor_every == 1 or s.monitor_every == 1 or self.frozen:
            self._monitor()

    def _update_recursive(self, th: list[float], dd: list[float], tt: float) -> OnlineStatus:
        """One sample of the plain recursive Gauss-Newton (``chunk = 0``)."""
        s = self.settings
        # 1. latent pose: constant-rate prediction, one Gauss-Newton step
        a = self._latent_start(th)
        y, J, _ = self._kernel(float(a[0]), float(a[1]))
        w = self._w
        r = y - np.array(th + dd)
        r[:3] = (r[:3] + math.pi) % (2.0 * math.pi) - math.pi
        r *= w
        Jw = J * w[:, None]
        Ja = Jw[:, N_PARAMS:]
        Jx = Jw[:, :N_PARAMS]
        g00, g01, g11 = Ja[:, 0] @ Ja[:, 0], Ja[:, 0] @ Ja[:, 1], Ja[:, 1] @ Ja[:, 1]
        det = g00 * g11 - g01 * g01
        if not det > 1e-12 * max(g00 * g11, 1e-300):
            self.n_rejected += 1
            return OnlineStatus(tt, "rejected", self.trusted,
                                "wrist model singular at this pose (not absorbed)",
                                self.excitation, self.motion)
        Ginv = np.array([[g11, -g01], [-g01, g00]]) / det
        K = Ja @ Ginv  # (6, 2)
        da = -(K.T @ r)
        self._a_prev = self.a if self.a is not None else None
        self.a = a + da
        r_p = r - K @ (Ja.T @ r)
        H = Jx - K @ (Ja.T @ Jx)
        # 2. excitation monitor: windowed moments of the motion features
        self._monitor_sample(th)
        if self._reason:
            self.frozen = True
            return OnlineStatus(tt, "frozen", self.trusted, self._reason, self.excitation,
                                self.motion)
        self.frozen = False
        # 3. recursive Gauss-Newton step with forgetting
        if self._n_switch is None and \
                self.excited_samples >= s.converge_s * s.rate_hz:
            self._n_switch = (self.n_updates, s.growth * self.n_updates + 1.0)
        if self._n_switch is None:  # converging: short memory, stale information forgotten
            n_mem = s.growth * self.n_updates + 1.0
        else:  # converged: the memory grows by one sample per sample
            n_mem = self._n_switch[1] + (self.n_updates - self._n_switch[0])
        n_mem = min(n_mem, self._n_mem)
        lam = 1.0 - 1.0 / n_mem
        self.info *= lam
        self.info += H.T @ H
        g, G = self._gauge(jacobian=self.n_updates % s.monitor_every == 0)
        wg2 = n_mem / s.sigma_theta ** 2
        A = self.info + self._prior_info / n_mem + wg2 * (G.T @ G)
        if self.n_updates % s.monitor_every == 0:  # the prior pull changes slowly
            self._prior_grad = self._prior_info @ self._prior_deviation()
        b = H.T @ r_p + wg2 * (G.T @ g) + self._prior_grad / n_mem
        try:
            dx = -np.linalg.solve(A, b)
        except np.linalg.LinAlgError:
            self.n_rejected += 1
            return OnlineStatus(tt, "rejected", self.trusted, "singular information matrix",
                                self.excitation, self.motion)
        big = float(np.max(np.abs(dx) / self._scale))
        if big > s.max_step:
            dx *= s.max_step / big
        if not np.all(np.isfinite(dx)):  # pragma: no cover - guarded by the solve above
            raise IdentificationError("online wrist identification produced a non-finite step")
        self.c = min(max(self.c + float(dx[0]), 0.0), 1.0)
        self.d[0] = self.d[0] + dx[1:4]
        self.d[1] = self.d[1] + dx[4:7]
        self.d[2] = self.d[2] + dx[7:10]
        for k in range(3):
            self.R[k] = self.R[k] @ _exp(dx[10 + 3 * k:13 + 3 * k])
        self.n_updates += 1
        self.excited_samples += 1
        return OnlineStatus(tt, "updating", self.trusted,
                            "" if self.trusted else "settling (not enough excited data yet)",
                            self.excitation, self.motion)

    # -- window re-linearisation (chunk > 0) ----------------------------------------------
    def _rows(self, a: np.ndarray, meas: np.ndarray
              ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Linearise stored samples at the pass's linearisation point ``x_lin`` (one latent
        Gauss-Newton step each).

        Args:
            a: ``(m, 2)`` latent starts.
            meas: ``(m, 6)`` measurements ``[Θ, d_w]``.

        Returns:
            ``(a_new, Z, ok)``: the latent poses after the step, ``Z = [H | e]`` (m, 6, 20)
            with the projected weighted Jacobian ``H`` (global chart) and ``e = r_p - H x_lin``
            (the sample's cost near ``x_lin`` is ``½|e + H x|²``), and the rows whose latent
            Gram matrix is regular.
        """
        J = _chunk_kernel(self._lin, a, meas, self._scatter, self._w)
        Ja = J[..., _LAT:]
        JaT = np.swapaxes(Ja, 1, 2)
        M = JaT @ J  # (m, 2, 22): [J_aᵀ J_x | J_aᵀ r | J_aᵀ J_a]
        g00, g01, g11 = M[:, 0, _LAT], M[:, 0, _LAT + 1], M[:, 1, _LAT + 1]
        det = g00 * g11 - g01 * g01
        ok = det > 1e-12 * (g00 * g11)
        m = a.shape[0]
        adj = np.empty((m, 2, 2))  # adjugate of the latent Gram matrix
        adj[:, 0, 0] = g11
        adj[:, 1, 1] = g00
        adj[:, 0, 1] = -g01
        adj[:, 1, 0] = adj[:, 0, 1]
        T = adj @ M[..., :_LAT]  # latent step per unit of [J_x | r], times det
        T /= np.where(ok, det, 1.0)[:, None, None]
        Z = J[..., :_LAT] - Ja @ T  # [H | r_p]: projected off the latent directions
        Z[..., _RES] -= Z[..., :_RES] @ self._lin.x  # e = r_p - H x_lin
        a_new = a - T[..., _RES]
        return a_new, Z, ok

    @staticmethod
    def _gram(Zo: np.ndarray, omega_old: np.ndarray, Z: np.ndarray, omega: np.ndarray
              ) -> np.ndarray:
        """``Σ ω_new ZᵀZ - Σ ω_old ZoᵀZo`` (20, 20) over ``[H | e]`` blocks (k, 6, 20)."""
        n_o = Zo.shape[0] * 6
        Zall = np.empty((n_o + Z.shape[0] * 6, N_PARAMS + 1))
        Zall[:n_o] = Zo.reshape(-1, N_PARAMS + 1)
        Zall[n_o:] = Z.reshape(-1, N_PARAMS + 1)
        wts = np.empty(Zall.shape[0])
        wts[:n_o] = np.repeat(-omega_old, 6)
        wts[n_o:] = np.repeat(omega, 6)
        return (Zall.T * wts) @ Zall

    def _start_pass(self) -> None:
        """A new sweep over the stored samples, linearised at the current estimate."""
        self._lin = _Lin(self.x)
        self._pass_n = self._count
        self._ptr = 0
        self._acc[:] = 0.0
        self._acc_n = 0.0
        self._acc_cnt = 0.0

    def _finish_pass(self) -> None:
        """Swap the pass's linearisations into the model: ``Λ, c += Σ ω (new - old)``, and
        the sweep's buffers into place (every stored slot was swept or written to both)."""
        self.info += self._acc[:N_PARAMS, :N_PARAMS]
        self._cvec += self._acc[:N_PARAMS, N_PARAMS]
        self._n_eff += self._acc_n
        self._n_abs += self._acc_cnt
        self._bZ, self._bZp = self._bZp, self._bZ
        self._bvalid, self._pass_ok = self._pass_ok, self._bvalid

    def _sweep(self, lo: int, hi: int, a_new: np.ndarray, Z: np.ndarray, ok: np.ndarray
               ) -> None:
        """Accumulate the pass contributions of the re-linearised stored samples ``lo:hi``."""
        prev = self._bvalid[lo:hi]
        Zo = self._bZ[lo:hi]
        if prev.all() and ok.all():  # the usual case
            Zn2 = Z.reshape(-1, N_PARAMS + 1)
            Zo2 = Zo.reshape(-1, N_PARAMS + 1)
            if self._log_lam == 0.0:
                self._acc += Zn2.T @ Zn2
                self._acc -= Zo2.T @ Zo2
            else:  # Σ ω (new - old) in one product
                k = Zn2.shape[0]
                if 2 * k > self._ws.size:  # a whole-window sweep (relinearise)
                    self._zs = np.empty((2 * k, N_PARAMS + 1))
                    self._ws = np.empty(2 * k)
                Zs = self._zs[:2 * k]
                Zs[:k] = Zn2
                Zs[k:] = Zo2
                wv = self._ws[:2 * k]
                ws = wv.reshape(2, -1, 6)
                ws[0] = np.exp(self._logw - self._bL[lo:hi])[:, None]
                np.negative(ws[0], out=ws[1])
                self._acc += (Zs.T * wv) @ Zs
            self._bZp[lo:hi] = Z
            self._pass_ok[lo:hi] = True
            self._ba[lo:hi] = a_new
            return
        om = np.exp(self._logw - self._bL[lo:hi])
        self._acc += self._gram(Zo[prev], om[prev], Z[ok], om[ok])
        self._acc_n += float(np.sum(om[ok & ~prev]) - np.sum(om[prev & ~ok]))
        self._acc_cnt += float(np.sum(ok & ~prev) - np.sum(prev & ~ok))
        self._bZp[lo:hi] = Z
        self._pass_ok[lo:hi] = ok
        self._ba[lo:hi][ok] = a_new[ok]

    def _update_window(self, th: list[float], dd: list[float], tt: float) -> OnlineStatus:
        """One sample with window re-linearisation (``chunk > 0``, see the module doc)."""
        s = self.settings
        self._monitor_sample(th)
        a0 = self._latent_start(th)
        frozen = bool(self._reason)
        lo = hi = self._ptr
        if not frozen and self._ptr < self._pass_n:  # the next slots of the sweep
            hi = min(lo + s.chunk, self._pass_n)
            self._ptr = hi
        rows_a = self._rows_a[:hi - lo + 1]
        rows_a[0] = a0
        rows_a[1:] = self._ba[lo:hi]
        rows_m = self._rows_m[:hi - lo + 1]
        rows_m[0, :3] = th
        rows_m[0, 3:] = dd
        rows_m[1:] = self._bmeas[lo:hi]
        a_new, Z, ok = self._rows(rows_a, rows_m)
        if not ok[0]:
            self.n_rejected += 1
            return OnlineStatus(tt, "rejected", self.trusted,
                                "wrist model singular at this pose (not absorbed)",
                                self.excitation, self.motion)
        self._a_prev = self.a
        self.a = a_new[0]
        if frozen:
            self.frozen = True
            if s.keep_frozen:  # kept, absorbed by a later sweep
                self._store(self._head, rows_m[0], a_new[0])
            return OnlineStatus(tt, "frozen", self.trusted, self._reason, self.excitation,
                                self.motion)
        self.frozen = False
        # forgetting (information, its linear term, the effective count and the stamps)
        if self._log_lam != 0.0:
            lam = math.exp(self._log_lam)
            self.info *= lam
            self._cvec *= lam
            self._n_eff *= lam
            self._acc *= lam
            self._acc_n *= lam
            self._logw += self._log_lam
        if hi > lo:  # (before the new sample replaces the head's: it keeps this contribution)
            self._sweep(lo, hi, a_new[1:], Z[1:], ok[1:])
        # the new sample: stored and absorbed at once (linearised at x_lin)
        slot = self._head
        self._store(slot, rows_m[0], a_new[0])
        Z0 = Z[0]
        M = Z0.T @ Z0
        self.info += M[:N_PARAMS, :N_PARAMS]
        self._cvec += M[:N_PARAMS, N_PARAMS]
        self._n_eff += 1.0
        self._n_abs += 1.0
        self._bZ[slot] = Z0
        self._bZp[slot] = Z0
        self._bvalid[slot] = True
        self._pass_ok[slot] = True
        if self._ptr >= self._pass_n:  # the sweep is complete: one Gauss-Newton iteration
            self._finish_pass()
            ok_step = self._step(solve=True)
            self._start_pass()
        else:  # in between: the step of the current model with the pass's inverse
            ok_step = self._step(solve=False)
        if not ok_step:
            self.n_rejected += 1
            return OnlineStatus(tt, "rejected", self.trusted, "singular information matrix",
                                self.excitation, self.motion)
        self.n_updates += 1
        self.excited_samples += 1
        return OnlineStatus(tt, "updating", self.trusted,
                            "" if self.trusted else "settling (not enough excited data yet)",
                            self.excitation, self.motion)

    def _store(self, slot: int, meas: np.ndarray, a: np.ndarray) -> None:
        """Put a sample into the head slot (not yet absorbed). The sample it replaces keeps
        its contribution to the information (it left the window)."""
        self._bvalid[slot] = False
        self._pass_ok[slot] = False
        self._bmeas[slot] = meas
        self._ba[slot] = a
        self._bL[slot] = self._logw
        self._head = (slot + 1) % self._capacity
        self._count = min(self._count + 1, self._capacity)

    def _step(self, solve: bool = True, gauge: bool = False) -> bool:
        """Gauss-Newton step towards the minimum of the window's quadratic model plus the
        prior and the gauge rows: ``δx = -A^{-1} ∇`` with ``A = Λ + Λ_0 + w_g² GᵀG`` inverted
        when ``solve`` (at the end of a sweep), else the inverse of the last sweep (the model
        changed by the new samples only; the fixed point is the same). ``c_a`` is held at a
        bound it would cross, the step is clipped to ``max_step``. The gauge Jacobian is
        refreshed with the inverse or when ``gauge``. Returns False (and leaves the estimate)
        if the system is singular."""
        s = self.settings
        if solve or gauge:  # gauge rows at the current estimate, linearised until the next
            self._gauge_global()
            self._g_lin = self._gauge(jacobian=False)[0] - self._Gg @ self.x
        g = self._g_lin + self._Gg @ self.x
        wg2 = self._n_eff / s.sigma_theta ** 2
        x = self.x
        # the prior weighs as in the offline MAP of all data seen and is forgotten with them:
        # Λ_0 · Σω / n (Λ_0 without forgetting)
        pw = self._prior_diag * (self._n_eff / self._n_abs if self._n_abs > 0 else 1.0)
        if solve:
            A = self.info + wg2 * self._GtG
            A.flat[::N_PARAMS + 1] += pw
            try:
                self._Ainv = np.linalg.inv(A)
            except np.linalg.LinAlgError:
                return False
        grad = (self.info @ x + self._cvec + pw * (x - self._x_prior)
                + wg2 * (self._Gg.T @ g))
        Ai = self._Ainv
        dx = -(Ai @ grad)
        c_new = x[0] + dx[0]
        if not 0.0 <= c_new <= 1.0:  # c_a held at the bound it crossed (Schur complement)
            d0 = (0.0 if c_new < 0.0 else 1.0) - x[0]
            dx += Ai[:, 0] * ((d0 - dx[0]) / Ai[0, 0])
            dx[0] = d0
        big = float(np.max(np.abs(dx) * self._inv_scale))
        if not math.isfinite(big):
            return False
        if big > s.max_step:
            dx *= s.max_step / big
        self._set_x(x + dx)
        return True

    def _set_x(self, x: np.ndarray) -> None:
        """Move the estimate to ``x`` (global chart: rotation vectors about the identity)."""
        x[0] = min(max(float(x[0]), 0.0), 1.0)
        self.x = x
        self.c = float(x[0])
        self.d = [x[1:4], x[4:7], x[7:10]]  # views: x is replaced, never changed in place
        self._R = None  # computed when asked (wrist(), the gauge)

    def _gauge_global(self) -> None:
        """Gauge Jacobian in the global chart (``G_local · J_r``) and ``GᵀG``."""
        _, G = self._gauge(jacobian=True)
        Gg = self._Gg
        Gg[:] = G
        for k in range(3):
            sl = slice(10 + 3 * k, 13 + 3 * k)
            Gg[:, sl] = G[:, sl] @ _exp_jr(self.x[sl])[1]
        self._GtG = Gg.T @ Gg

    def relinearise(self) -> None:
        """Re-linearise every stored sample at the current estimate (no parameter step).

        The sweep in progress is restarted. After it the information ``Λ`` and the gradient
        ``Λ x + c`` of the window (data rows only, :meth:`normal_equations`) are those of the
        batch problem of :mod:`.physical` at the current estimate and the stored latent poses
        (each moved by one more Gauss-Newton step). Samples that left the window keep their
        contribution.
        """
        self._start_pass()
        if self._count:
            n = self._count
            a_new, Z, ok = self._rows(self._ba[:n].copy(), self._bmeas[:n].copy())
            self._sweep(0, n, a_new, Z, ok)
            self._finish_pass()
        self._start_pass()

    def refine(self, iterations: int = 1) -> None:
        """Gauss-Newton iterations on the stored window without new data: each re-linearises
        every stored sample at the current estimate (:meth:`relinearise`) and steps to the
        minimum of the window's model (prior, gauge and ``c_a`` bound as in :meth:`update`).
        Costs one batched evaluation of the window per iteration (not for the 200 Hz loop).

        Raises:
            IdentificationError: the estimator does not keep a window (``chunk = 0``).
        """
        if not self.settings.chunk:
            raise IdentificationError("online wrist identification: refine needs the window "
                                      "re-linearisation (chunk > 0)")
        for _ in range(int(iterations)):
            self.relinearise()
            if self._n_abs == 0 or not self._step(solve=True):
                return
            self._start_pass()

    def normal_equations(self) -> tuple[np.ndarray, np.ndarray]:
        """Data part of the window's normal equations at the current estimate.

        Returns:
            ``(Λ, ∇)``: the (forgetting-weighted) information ``Σ ω Hᵀ H`` (19, 19) and the
            gradient ``Σ ω Hᵀ r_p`` (19,) of ``½ Σ ω |r_p|²`` in the global chart (rotation
            vectors about the identity, as :func:`~.physical.pack_params`), each sample at
            its last linearisation.
        """
        return self.info.copy(), self.info @ self.x + self._cvec

    def _monitor(self) -> None:
        s = self.settings
        mw = max(self._mom_w, 1e-300)
        mean = self._mom[:5] / mw
        cov = self._mom2[:5, :5] / mw - np.outer(mean, mean)
        self.motion = (math.sqrt(max(cov[0, 0], 0.0)) * _FEATURE_SCALE,
                       math.sqrt(max(cov[1, 1], 0.0)) * _FEATURE_SCALE)
        ev = np.linalg.eigvalsh(cov)
        self.excitation = float(max(ev[0], 0.0) / ev[-1]) if ev[-1] > 0 else 0.0
        reasons = []
        if self._mom_w < 0.5 * s.window_s * s.rate_hz:
            reasons.append(f"filling the {s.window_s:g} s excitation window")
        for nm, v in (("theta_z (RUD)", self.motion[0]), ("theta_x (FE)", self.motion[1])):
            if v < s.min_motion:
                reasons.append(f"{nm} does not move (windowed std {math.degrees(v):.3g} deg < "
                               f"{math.degrees(s.min_motion):.3g} deg)")
        if not reasons and self.excitation < s.min_excitation:
            reasons.append(f"motion not rich enough (information conditioning "
                           f"{self.excitation:.3g} < {s.min_excitation:g})")
        self._reason = "; ".join(reasons)
        if self._reason:
            self._reason = "frozen: " + self._reason

    # -- outputs ----------------------------------------------------------------------------
    def wrist_jacobian_euler(self) -> np.ndarray:
        """``Ĵ_w`` (6, 2) at the last absorbed pose: LOCAL twist of A2 per ``[θz, θx]``.

        Raises:
            IdentificationError: before the first sample.
        """
        if self.a is None:
            raise IdentificationError("online wrist identification: no sample yet")
        _, J, Rw = self._kernel(float(self.a[0]), float(self.a[1]))
        return _jw_euler(J, Rw, self.d, self)


def _jw_euler(J: np.ndarray, Rw: np.ndarray, d: Any, est: OnlineWristEstimator) -> np.ndarray:
    Ja = J[:, N_PARAMS:]
    # LOCAL angular rows Rᵀ W_a; Euler rows E^-1 Rᵀ W_a = Ja[:3]; C = rows (θz, θx)
    C = np.array([Ja[2], Ja[0]])
    W_a = (est._W1 + est._W2)[:, N_PARAMS:]
    ang = Rw.T @ W_a
    lin = Rw.T @ Ja[3:]
    Cinv = np.linalg.inv(C)
    return np.vstack([lin, ang]) @ Cinv


def _orthonormal(R: np.ndarray) -> np.ndarray:
    u, _, vt = np.linalg.svd(R)
    return u @ vt


class OnlineJacobian:
    """``Ĵ_eps_u`` from the online wrist estimate at the measured pose: a Jacobian provider.

    The interface of :class:`tawex_pin.control.IdentifiedJacobian` (``provider(estimate) ->
    (2, 2)``): every call first absorbs ``(estimate.Theta, estimate.d_w)`` into an
    :class:`OnlineWristEstimator`, then returns ``[J_E2(θ_e)^{-1} Ĵ_w]_{1:2}`` with the current
    ``Ĵ_w`` and the exo Jacobian at the measured encoder angles (Pinocchio, own data).
    Until the estimate is trusted ``fallback`` (another provider, e.g. the offline fit) is used
    if given; otherwise the current estimate is returned anyway and :attr:`status` says it is
    not trusted.
    """

    def __init__(self, model: Any, estimator: OnlineWristEstimator | None = None,
                 fallback: Any | None = None) -> None:
        """Args:
        model: :class:`tawex_pin.model.TawexModel` (exoskeleton kinematics).
        estimator: The estimator (default settings if omitted).
        fallback: Provider used while the estimate is not trusted.
        """
        from ..kinematics import InputJacobianSolver

        self.model = model
        self.estimator = estimator or OnlineWristEstimator()
        self.fallback = fallback
        self._solve = InputJacobianSolver()
        self._data = model.model.createData()
        self._q = model.q_from(np.zeros(2), np.zeros(6))
        self._fid = model.frame_ids["E2"]
        self.status: OnlineStatus | None = None

    def reset(self) -> None:
        """Restart the estimator."""
        self.estimator.reset()
        self.status = None

    def __call__(self, estimate: Any) -> np.ndarray:
        """``Ĵ_eps_u`` (2, 2) after absorbing the estimate's pose.

        Raises:
            ControlError: without ``Theta``, ``d_w`` or ``theta_e`` in the estimate (as
                :class:`tawex_pin.control.IdentifiedJacobian`).
            EstimationError: no valid sample absorbed yet.
            ClosureError: where the exoskeleton Jacobian is singular.
        """
        Theta = getattr(estimate, "Theta", None)
        d_w = getattr(estimate, "d_w", None)
        theta_e = getattr(estimate, "theta_e", None)
        if Theta is None or d_w is None or theta_e is None:
            raise ControlError("OnlineJacobian needs estimate.Theta, estimate.d_w and "
                               "estimate.theta_e")
        self.status = self.estimator.update(Theta, d_w, getattr(estimate, "t", None))
        if not self.estimator.trusted and self.fallback is not None:
            return np.asarray(self.fallback(estimate))
        if self.estimator.a is None:
            raise EstimationError("OnlineJacobian: no valid sample absorbed yet (non-finite "
                                  "measurements)")
        # the pose just absorbed: Ĵ_w at its latent pose
        return self._input_jacobian(estimate, self.estimator.wrist_jacobian_euler())

    def current(self, estimate: Any) -> np.ndarray:
        """``Ĵ_eps_u`` (2, 2) of the current estimate at the estimate's pose (``estimate.Theta``,
        mapped to the model's latent pose by :meth:`~.physical.PhysicalWristModel.
        chart_inverse`) and ``estimate.theta_e``, without absorbing the estimate (and without
        the fallback).

        Raises:
            ControlError: without ``Theta`` or ``theta_e`` in the estimate.
            EstimationError: no valid sample absorbed yet.
            IdentificationError: a pose the estimated wrist cannot reach.
            ClosureError: where the exoskeleton Jacobian is singular.
        """
        from .physical import PhysicalWristModel

        Theta = getattr(estimate, "Theta", None)
        if Theta is None or getattr(estimate, "theta_e", None) is None:
            raise ControlError("OnlineJacobian.current needs estimate.Theta and "
                               "estimate.theta_e")
        if self.estimator.a is None:
            raise EstimationError("OnlineJacobian: no valid sample absorbed yet (non-finite "
                                  "measurements)")
        J_w = PhysicalWristModel(self.estimator.wrist()).wrist_jacobian_euler(
            np.asarray(Theta, dtype=float))
        return self._input_jacobian(estimate, J_w)

    def _input_jacobian(self, estimate: Any, J_w: np.ndarray) -> np.ndarray:
        """``[J_E2(θ_e)^{-1} Ĵ_w]_{1:2}`` at ``estimate.theta_e`` (Pinocchio, own data)."""
        import pinocchio as pin

        m = self.model
        q = self._q
        q[m.q_exo] = estimate.theta_e
        J_e = pin.computeFrameJacobian(m.model, self._data, q, self._fid, pin.LOCAL)[:, m.v_exo]
        return self._solve(J_e, J_w, np.asarray(getattr(estimate, "theta_a", np.zeros(2))))
