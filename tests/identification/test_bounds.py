"""Cramér-Rao bound of the θ̇_y prediction: Fisher information and scaling."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tawex_pin.exceptions import DataError
from tawex_pin.identification.bounds import reduced_fisher, theta_y_dot_crb
from tawex_pin.identification.physical import PhysicalFitSettings, pose_model
from tawex_pin.identification.synth import random_trajectory, random_wrist, render_recording


def test_reduced_fisher_is_the_schur_complement_of_the_full_information() -> None:
    """Second route: central differences of the model w.r.t. all unknowns (19 parameters and
    every latent pose), full Fisher matrix JᵀJ, latent block eliminated (Schur complement)."""
    rng = np.random.default_rng(1)
    w = random_wrist(rng)
    a = random_trajectory(rng, duration=1.0).theta_a[::25]  # 8 poses
    st = PhysicalFitSettings()
    F, x, _ = reduced_fisher(w, a, st)
    from tawex_pin.identification.physical import canonical_gauge

    delta = canonical_gauge(w)[1]
    ac = a - delta
    n = a.shape[0]
    wts = np.array([1.0 / st.sigma_theta] * 3 + [1.0 / st.sigma_d] * 3)

    def f(z: np.ndarray) -> np.ndarray:
        th, d = pose_model(z[:19], z[19:].reshape(n, 2))
        return (np.concatenate([th, d], axis=1) * wts).reshape(-1)

    z0 = np.concatenate([x, ac.reshape(-1)])
    h = 1e-6
    J = np.empty((6 * n, z0.size))
    for k in range(z0.size):
        e = np.zeros(z0.size)
        e[k] = h
        J[:, k] = (f(z0 + e) - f(z0 - e)) / (2 * h)
    full = J.T @ J
    Axx, Axa, Aaa = full[:19, :19], full[:19, 19:], full[19:, 19:]
    schur = Axx - Axa @ np.linalg.solve(Aaa, Axa.T)
    scale = np.sqrt(np.outer(np.diag(schur), np.diag(schur)))
    np.testing.assert_allclose(F / scale, schur / scale, atol=1e-6)


def test_bound_shrinks_like_one_over_sqrt_of_the_data() -> None:
    rng = np.random.default_rng(4)
    w = random_wrist(rng)
    a = random_trajectory(rng, duration=4.0).theta_a
    tests = [render_recording(w, random_trajectory(rng, duration=2.0))]
    b1 = theta_y_dot_crb(w, a, tests)["rel_rmse_bound"]
    b4 = theta_y_dot_crb(w, np.concatenate([a] * 4), tests)["rel_rmse_bound"]
    assert b4 == pytest.approx(b1 / 2.0, rel=1e-6)  # F is 4x: exact up to its conditioning
    bp = theta_y_dot_crb(w, a, tests, prior=True)["rel_rmse_bound"]
    assert 0 < bp <= b1 and math.isfinite(b1)
    with pytest.raises(DataError, match="theta_a_star"):
        theta_y_dot_crb(w, a[:, :1], tests)
