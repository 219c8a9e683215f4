"""Routh-Hurwitz (Eq. 48-49) and Lyapunov (Eq. 55) design checks."""

from __future__ import annotations

import numpy as np
import pytest

from tawex_pin.control.stability import (
    check_gains,
    kappa_m,
    lyapunov_ok,
    pid_state_matrix,
    routh_hurwitz_ok,
)
from tawex_pin.exceptions import ControlError


def test_kappa_m_is_spectrum_of_inverse():
    M = np.array([[0.004, 0.001], [0.001, 0.003]])
    k = kappa_m([M, np.diag([0.005, 0.01])])
    np.testing.assert_allclose(np.sort(k[:2]), np.sort(1 / np.linalg.eigvalsh(M)))
    np.testing.assert_allclose(np.sort(k[2:]), [100.0, 200.0])
    k2 = kappa_m(lambda q: np.diag([0.005 + q[0], 0.01]), [np.zeros(2), np.array([0.005, 0])])
    np.testing.assert_allclose(np.sort(k2), [100.0, 100.0, 100.0, 200.0])
    with pytest.raises(ControlError):
        kappa_m(lambda q: np.eye(2))
    with pytest.raises(ControlError):
        kappa_m(np.array([[1.0, 0.0], [0.0, -1.0]]))


def test_routh_hurwitz_agrees_with_eigenvalues_of_eq48(rng):
    for _ in range(200):
        A = rng.normal(size=(2, 2))
        M = A @ A.T * 0.01 + np.eye(2) * 1e-3
        k_i, k_p, k_d = rng.uniform(0.0, 2.0, 3) ** 2
        ok = routh_hurwitz_ok(k_i, k_p, k_d, kappa_m(M))
        ev = np.linalg.eigvals(pid_state_matrix(k_i, k_p, k_d, M))
        margin = float(np.max(ev.real))
        if abs(margin) < 1e-6:
            continue
        assert ok == (margin < 0), (k_i, k_p, k_d, margin)


def test_paper_gains_pass_and_violations_are_rejected():
    kap = np.array([144.0, 750.0])  # the held-forearm range of the paper preset
    rep = check_gains(0.25, 1.0, 0.75, kap, c_V=0.5)
    assert rep.ok and rep.routh_hurwitz and rep.lyapunov
    with pytest.raises(ControlError, match="Routh-Hurwitz"):
        check_gains(200.0, 1.0, 0.75, kap)  # k_d k_p min κ = 108 < 200
    with pytest.raises(ControlError, match="Lyapunov"):
        check_gains(0.0, 1.0, 0.003, kap, c_V=0.5)  # c_V / min κ = 0.00347 > 0.003
    assert not lyapunov_ok(0.003, 0.5, kap) and lyapunov_ok(0.004, 0.5, kap)
    with pytest.warns(RuntimeWarning):
        rep = check_gains(0.0, 1.0, 0.003, kap, c_V=0.5, on_violation="warn")
    assert rep.lyapunov is False and "Eq. 55" in rep.message()
    assert not check_gains(0.0, 0.0, 1.0, kap, on_violation="ignore").ok
    with pytest.raises(ControlError):
        check_gains(0.0, 1.0, 1.0, kap, on_violation="maybe")
