"""Cramér-Rao bound of the physical model's ``θ̇_y`` prediction (issue 13: is 5 % reachable?).

The measurements are ``y_i = f(θ_a*,i; x) + n_i`` (Eq. 31-33, :mod:`.physical`), with one latent
wrist pose per sample. For Gaussian noise of the weights' standard deviations
(``σ_Θ``, ``σ_d``, white) the Fisher information of all unknowns ``(x, θ_a*,1..N)`` is ``JᵀJ``
(weighted); eliminating the latent poses leaves the Schur complement
``F = Σ_i H_iᵀ H_i``, ``H_i = (I - J_a (J_aᵀJ_a)^{-1} J_aᵀ) J_x`` (the variable projection of
:mod:`.physical`), evaluated at the true parameters and poses. Two directions of ``x`` are
the exact gauge symmetries (``F`` is singular there); the bound uses the gauge-constrained
inverse ``C = U (UᵀFU)^{-1} Uᵀ`` with ``U`` spanning the null space of the gauge rows. For any
unbiased estimator the mean squared error of a prediction ``g_t(x)`` is at least
``∇g_tᵀ C ∇g_t``; the relative bound is ``sqrt(mean_t ∇g_tᵀ C ∇g_t / mean_t g_t²)`` over
the test samples (gradients by central differences of
:meth:`~.physical.PhysicalWristModel.predict_theta_y_dot`).

Noise model: the Sec. 6.1 noise is uniform (where the Cramér-Rao bound does not apply as
such); the bound is that of Gaussian noise of the same variance. The ``filtered`` recordings
are a linear (low-pass, trimmed) function of the noisy samples, so their information is at
most that of the noisy samples (data processing): :func:`theta_y_dot_crb` is given the latent
poses of the **unfiltered** recording, and the bound is a valid (possibly loose) lower bound
for any unbiased estimator working on the filtered data, whatever the noise correlation the
filter adds. With ``prior`` the Sec. 6.1 prior information is added (a Van Trees type bound
evaluated at the true parameters instead of averaged over the prior; it also bounds the
biased MAP fit only approximately).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from ..description.params import WristParams
from ..exceptions import DataError
from .data import Recording
from .physical import (
    PRIOR_SIGMAS,
    PhysicalFitSettings,
    PhysicalWristModel,
    _gauge_rows,
    canonical_gauge,
    pack_params,
    pose_jacobians,
    unpack_params,
)

__all__ = ["reduced_fisher", "theta_y_dot_crb"]


def reduced_fisher(wrist: WristParams, theta_a_star: np.ndarray,
                   settings: PhysicalFitSettings | None = None
                   ) -> tuple[np.ndarray, np.ndarray, WristParams]:
    """Fisher information of the 19 parameters with the latent poses eliminated.

    Args:
        wrist: The true wrist (any gauge; mapped to the fit's gauge).
        theta_a_star: ``(N, 2)`` true latent poses of the samples (the wrist's coordinates).
        settings: Noise standard deviations ``sigma_theta``, ``sigma_d`` (the fit's weights).

    Returns:
        ``(F, x, wrist_c)``: ``F`` (19, 19) [1/parameter units²], the parameter vector and
        the wrist in the fit's gauge.

    Raises:
        DataError: poses not of shape (N, 2) or not finite.
    """
    st = settings or PhysicalFitSettings()
    a = np.asarray(theta_a_star, dtype=float)
    if a.ndim != 2 or a.shape[1] != 2 or not np.all(np.isfinite(a)):
        raise DataError(f"reduced_fisher: theta_a_star must be finite (N, 2), got {a.shape}")
    wc, delta = canonical_gauge(wrist)
    x = pack_params(wc)
    w = np.array([1.0 / st.sigma_theta] * 3 + [1.0 / st.sigma_d] * 3)[:, None]
    _, Jx, Ja, _ = pose_jacobians(x, a - delta)
    Jx, Ja = Jx * w, Ja * w
    JaT = np.swapaxes(Ja, -1, -2)
    H = (Jx - Ja @ np.linalg.solve(JaT @ Ja, JaT @ Jx)).reshape(-1, x.size)
    return H.T @ H, x, wc


def theta_y_dot_crb(wrist: WristParams, theta_a_star: np.ndarray, tests: Sequence[Recording],
                    settings: PhysicalFitSettings | None = None, prior: bool = False,
                    eps: float = 1e-6) -> dict[str, Any]:
    """Lower bound of the relative RMSE of the predicted ``θ̇_y`` (see the module doc).

    Args:
        wrist: The true wrist.
        theta_a_star: ``(N, 2)`` true latent poses of the training samples (of the unfiltered
            recording for filtered data, see the module doc).
        tests: Recordings with ``theta`` and ``theta_dot`` where the prediction is scored.
        settings: Noise standard deviations (default: the Sec. 6.1 noise).
        prior: Add the Sec. 6.1 prior information.
        eps: Central-difference step of the prediction gradients [parameter units].

    Returns:
        ``rel_rmse_bound`` [-] (``RMSE/RMS(θ̇_y)`` of any unbiased estimator is at least
        this), ``n_samples``, ``prior``.

    Raises:
        DataError: test recordings without velocities.
    """
    if not tests or any(r.theta_dot is None for r in tests):
        raise DataError("theta_y_dot_crb: test recordings with theta_dot needed")
    F, x, wc = reduced_fisher(wrist, theta_a_star, settings)
    if prior:
        F = F + np.diag(1.0 / PRIOR_SIGMAS**2)
    _, G = _gauge_rows(x, (np.eye(3), np.eye(3), np.eye(3)))
    U = np.linalg.svd(G)[2][G.shape[0]:].T  # directions that keep the gauge
    C = U @ np.linalg.solve(U.T @ F @ U, U.T)
    th = np.concatenate([r.theta for r in tests])
    td = np.concatenate([np.asarray(r.theta_dot) for r in tests])

    def pred(v: np.ndarray) -> np.ndarray:
        return PhysicalWristModel(unpack_params(v, wc)).predict_theta_y_dot(th, td)

    D = np.empty((x.size, th.shape[0]))
    for k in range(x.size):
        e = np.zeros(x.size)
        e[k] = eps
        D[k] = (pred(x + e) - pred(x - e)) / (2.0 * eps)
    var = np.einsum("it,ij,jt->t", D, C, D)
    return {"rel_rmse_bound": math.sqrt(float(np.mean(var)) / float(np.mean(td[:, 1] ** 2))),
            "n_samples": int(np.asarray(theta_a_star).shape[0]), "prior": bool(prior)}
