"""MRAC (Eq. 50-53): regressors, update law by hand, projection, closed loop on a reduced plant."""

from __future__ import annotations

import numpy as np
import pytest
from helpers.plant import J_EPS_U, run

from tawex_pin.control.jacobians import ConstantJacobian
from tawex_pin.control.mrac import (
    AdaptiveTerm,
    GravityRegressor,
    MRACController,
    TremorRegressor,
    gravity_mrac,
    tremor_frequencies,
    tremor_mrac,
)
from tawex_pin.control.pid import PIDController, PIDGains
from tawex_pin.control.references import ConstantReference
from tawex_pin.exceptions import ControlError
from tawex_pin.rotations import euler_zyx_rate_matrix, hat, matrix_from_euler_zyx
from tawex_pin.signals import WristEstimate

J0 = ConstantJacobian(J_EPS_U)


def est(theta, dtheta, t=0.0, **kw):
    return WristEstimate(t, np.asarray(theta, float), np.asarray(dtheta, float), **kw)


def test_tremor_basis_eq51():
    f = tremor_frequencies()
    assert f.size == 17 and f[0] == 4.0 and f[-1] == 8.0
    reg = TremorRegressor()
    assert reg.n_params == 68
    t = 0.123
    X = reg.evaluate(t).copy()
    w = 2 * np.pi * f
    np.testing.assert_allclose(X[0, :17], np.sin(w * t))
    np.testing.assert_allclose(X[0, 17:34], np.cos(w * t))
    np.testing.assert_array_equal(X[0, 34:], 0.0)
    np.testing.assert_array_equal(X[1, :34], 0.0)
    np.testing.assert_allclose(X[1, 34:], X[0, :34])


def test_gravity_regressor_is_eq50_and_the_gravity_torque():
    reg = GravityRegressor()
    Th = np.array([0.3, 0.0, -0.4])
    X = reg.evaluate(0.0, est([Th[2], Th[0]], [0, 0], Theta=Th))
    R = matrix_from_euler_zyx(Th)
    E = euler_zyx_rate_matrix(Th)
    JTy = np.array([[0.0, 1.0], [0.0, 0.0], [1.0, 0.0]])
    np.testing.assert_allclose(X, (R @ E @ JTy).T @ hat(np.array([0, 0, 1.0])) @ R,
                               atol=1e-14)
    # a point mass m at c (in the hand frame) under gravity: X p with p = m g c is -dV/dy
    m, g, c = 0.656, 9.8067, np.array([-0.015, 0.08, -0.028])

    def V(y):
        return m * g * (matrix_from_euler_zyx(np.array([y[1], 0.0, y[0]])) @ c)[2]

    y = np.array([Th[2], Th[0]])
    h = 1e-6
    grad = np.array([(V(y + h * e) - V(y - h * e)) / (2 * h) for e in np.eye(2)])
    np.testing.assert_allclose(X @ (m * g * c), -grad, atol=1e-8)


def test_update_law_by_hand_two_steps():
    g = PIDGains(0.0, 1.0, 0.75)
    reg = TremorRegressor([5.0, 6.0])
    term = AdaptiveTerm(reg, gain=0.2, bound=10.0)
    ctrl = MRACController(g, J0, ConstantReference(), [term], c_V=0.5)
    dt = 0.005
    e1, d1 = np.array([0.1, -0.05]), np.array([1.0, 0.5])
    u1 = ctrl.update(0.01, est(e1, d1))
    X1 = reg.evaluate(0.01).copy()
    f1 = 0.2 * X1.T @ (0.5 * e1 + d1)  # Γ^{-1} X^T (c_V ε_p + ε_d), Lyapunov-consistent sign
    p1 = dt * f1  # Euler on the first step
    np.testing.assert_allclose(ctrl.parameters[0], p1, rtol=1e-13)
    np.testing.assert_allclose(J_EPS_U.T @ u1, -e1 - 0.75 * d1 - X1 @ p1, rtol=1e-12)
    e2, d2 = np.array([0.08, -0.02]), np.array([0.4, 0.9])
    u2 = ctrl.update(0.015, est(e2, d2))
    X2 = reg.evaluate(0.015).copy()
    f2 = 0.2 * X2.T @ (0.5 * e2 + d2)
    p2 = p1 + dt * (1.5 * f2 - 0.5 * f1)  # Adams-Bashforth 2
    np.testing.assert_allclose(ctrl.parameters[0], p2, rtol=1e-12)
    np.testing.assert_allclose(J_EPS_U.T @ u2, -e2 - 0.75 * d2 - X2 @ p2, rtol=1e-12)
    ctrl.reset()
    np.testing.assert_array_equal(ctrl.parameters[0], 0.0)


def test_projection_bounds_parameters():
    term = AdaptiveTerm(TremorRegressor(), gain=50.0, bound=0.05)
    ctrl = MRACController(PIDGains(0, 0.1, 0.075), J0, ConstantReference(), [term])
    for k in range(400):
        ctrl.update(k * 0.005, est([1.0, -1.0], [5.0, 5.0]))
    p = ctrl.parameters[0]
    assert np.max(np.abs(p)) <= 0.05 + 1e-15
    assert np.max(np.abs(p)) == pytest.approx(0.05)


def test_lyapunov_and_configuration_checks():
    kap = np.array([144.0, 750.0])
    with pytest.raises(ControlError, match="Lyapunov"):
        tremor_mrac(J0, ConstantReference(), gains=PIDGains(0, 0.1, 0.001), kappas=kap)
    ok = tremor_mrac(J0, ConstantReference(), kappas=kap)
    assert ok.stability is not None and ok.stability.lyapunov
    with pytest.raises(ControlError):
        MRACController(PIDGains(), J0, ConstantReference(), [], c_V=0.5)
    with pytest.raises(ControlError):
        AdaptiveTerm(TremorRegressor(), gain=-1.0)


AMPS = np.array([[0.08, 0.05, 0.06], [0.04, 0.07, 0.05]])
FREQS = np.array([4.5, 6.0, 7.25])
PHASES = np.array([0.3, -1.0, 2.0])


def _tremor(t):
    return AMPS @ np.sin(2 * np.pi * FREQS * t + PHASES)


def _rms(x):
    return float(np.sqrt(np.mean(np.sum(x**2, axis=1))))


def test_tremor_mrac_suppresses_on_reduced_plant():
    T = 6.0
    pd = PIDController(PIDGains(0, 0.1, 0.075), J0, ConstantReference())
    _, th_pd, _ = run(pd, _tremor, T, stiffness=25.0, damping=25.0)
    mr = tremor_mrac(J0, ConstantReference())
    _, th_mr, u_mr = run(mr, _tremor, T, stiffness=25.0, damping=25.0)
    late = slice(int(4.0 * 200), None)
    assert _rms(th_mr[late]) < 0.2 * _rms(th_pd[late])
    assert np.all(np.isfinite(u_mr))


def test_gravity_mrac_removes_steady_error():
    # a constant gravity-like load on the wrist coordinates: the PD alone keeps an offset
    load = np.array([0.3, -0.2])

    def d(t):
        return load

    pd = PIDController(PIDGains(0, 1.0, 0.75), J0, ConstantReference())
    _, th_pd, _ = run(pd, d, 8.0)
    mr = gravity_mrac(J0, ConstantReference(), up=(0.0, 1.0, 1.0))
    _, th_mr, _ = run(mr, d, 8.0)
    assert np.linalg.norm(th_pd[-1]) > 0.2
    assert np.linalg.norm(th_mr[-1]) < 0.2 * np.linalg.norm(th_pd[-1])


def test_adaptive_parameters_must_be_bounded():
    """Hardware rule: no unbounded adaptive parameters (the default used to be +inf)."""
    assert AdaptiveTerm(TremorRegressor()).bound == 1.5
    for b in (np.inf, np.nan, 0.0):
        with pytest.raises(ControlError, match="bound must be finite and > 0"):
            AdaptiveTerm(TremorRegressor(), bound=b)
