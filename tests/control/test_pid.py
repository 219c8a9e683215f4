"""PID controller (Eq. 46-47), the controller interface and the Jacobian providers."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from tawex_pin.control.controller import SwitchOn, ZeroController
from tawex_pin.control.jacobians import (
    ConstantJacobian,
    ModelJacobian,
    TabulatedJacobian,
    generalized_to_actuator,
)
from tawex_pin.control.pid import PIDController, PIDGains
from tawex_pin.control.references import ConstantReference, FunctionReference
from tawex_pin.exceptions import ControlError
from tawex_pin.kinematics.closure import solve_closure
from tawex_pin.references import augmentation_reference
from tawex_pin.signals import WristEstimate, as_estimate

J0 = np.array([[0.51, -0.13], [0.15, 0.68]])


def est(theta, dtheta, t=0.0, **kw):
    return WristEstimate(t, np.asarray(theta, float), np.asarray(dtheta, float), **kw)


def test_pd_output_matches_eq46_by_hand():
    g = PIDGains(k_i=0.0, k_p=1.0, k_d=0.75)
    ctrl = PIDController(g, ConstantJacobian(J0), ConstantReference([0.1, -0.2]))
    u = ctrl.update(0.0, est([0.3, 0.1], [0.5, -1.0]))
    e_p = np.array([0.2, 0.3])
    e_d = np.array([0.5, -1.0])
    tau = -1.0 * e_p - 0.75 * e_d
    # J^T u = tau  (Eq. 30: the actuators enter as J_eps_u^T u_e)
    np.testing.assert_allclose(J0.T @ u, tau, rtol=1e-13, atol=1e-15)
    np.testing.assert_allclose(u, np.linalg.solve(J0.T, tau), rtol=1e-13)
    assert not np.allclose(u, np.linalg.solve(J0, tau))  # the transpose matters here


def test_pid_integral_trapezoid_by_hand():
    g = PIDGains(k_i=0.25, k_p=1.0, k_d=0.75)
    ctrl = PIDController(g, ConstantJacobian(J0), ConstantReference([0.0, 0.0]), rate_hz=200)
    e1, e2 = np.array([0.1, -0.2]), np.array([0.3, 0.05])
    u1 = ctrl.update(0.0, est(e1, [0, 0]))
    np.testing.assert_allclose(J0.T @ u1, -e1, rtol=1e-13)  # ε_i(0) = 0
    u2 = ctrl.update(0.005, est(e2, [0.2, 0.1]))
    e_int = 0.5 * 0.005 * (e1 + e2)
    tau = -0.25 * e_int - e2 - 0.75 * np.array([0.2, 0.1])
    np.testing.assert_allclose(J0.T @ u2, tau, rtol=1e-13)
    np.testing.assert_allclose(ctrl.integral, e_int)
    ctrl.reset()
    np.testing.assert_array_equal(ctrl.integral, 0.0)


def test_integral_limit_clamps():
    ctrl = PIDController(PIDGains(1.0, 1.0, 1.0), ConstantJacobian(np.eye(2)),
                         ConstantReference(), integral_limit=0.01)
    for k in range(100):
        ctrl.update(k * 0.005, est([1.0, -1.0], [0, 0]))
    np.testing.assert_allclose(ctrl.integral, [0.01, -0.01])
    for bad in (-0.01, 0.0, float("nan")):
        with pytest.raises(ControlError, match="integral_limit"):
            PIDController(PIDGains(), ConstantJacobian(np.eye(2)), ConstantReference(),
                          integral_limit=bad)


def test_gains_validation_and_scaling():
    with pytest.raises(ControlError):
        PIDGains(k_p=-1.0)
    g = PIDGains().pd().scaled(0.1)
    assert (g.k_i, g.k_p, g.k_d) == (0.0, pytest.approx(0.1), pytest.approx(0.075))


def test_routh_hurwitz_refuses_or_warns():
    bad = PIDGains(k_i=10.0, k_p=0.1, k_d=0.1)  # k_d k_p κ = 1.44 < 10 at κ = 144
    kap = np.array([144.0, 289.0])
    with pytest.raises(ControlError, match="Routh-Hurwitz"):
        PIDController(bad, ConstantJacobian(J0), ConstantReference(), kappas=kap)
    with pytest.warns(RuntimeWarning, match="Routh-Hurwitz"):
        c = PIDController(bad, ConstantJacobian(J0), ConstantReference(), kappas=kap,
                          on_violation="warn")
    assert c.stability is not None and not c.stability.ok
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        ok = PIDController(PIDGains(), ConstantJacobian(J0), ConstantReference(), kappas=kap)
    assert ok.stability is not None and ok.stability.ok


def test_actuator_map_and_conditioning_guard():
    tau = np.array([0.3, -0.2])
    u = generalized_to_actuator(J0, tau)
    np.testing.assert_allclose(J0.T @ u, tau, rtol=1e-14)
    with pytest.raises(ControlError, match="conditioned"):
        generalized_to_actuator(np.array([[1.0, 1.0], [1.0, 1.0 + 1e-6]]), tau)
    with pytest.raises(ControlError, match="finite"):
        generalized_to_actuator(np.array([[np.nan, 0.0], [0.0, 1.0]]), tau)


def test_model_jacobian_matches_closure(paper_model):
    ta = np.array([0.2, -0.4])
    sol = solve_closure(paper_model.params, ta)
    mj = ModelJacobian(paper_model)
    np.testing.assert_allclose(mj(est(ta, [0, 0], theta_e=sol.theta_e)), sol.J_eps_u,
                               atol=1e-12)
    np.testing.assert_allclose(mj(est(ta, [0, 0])), sol.J_eps_u, atol=1e-10)  # closure path


def test_tabulated_jacobian_interpolates(paper_model):
    mj = ModelJacobian(paper_model)
    rud = np.radians(np.arange(-40, 31, 10.0))
    fe = np.radians(np.arange(-60, 61, 10.0))
    tab = TabulatedJacobian.from_provider(mj, rud, fe)
    node = np.array([rud[2], fe[3]])
    np.testing.assert_allclose(tab(est(node, [0, 0])), mj(est(node, [0, 0])), atol=1e-12)
    mid = np.radians([-12.0, 17.0])
    err = np.abs(tab(est(mid, [0, 0])) - mj(est(mid, [0, 0]))).max()
    assert err < 0.02  # 10-degree grid, bilinear
    with pytest.raises(ControlError):
        TabulatedJacobian(rud, fe, np.full((rud.size, fe.size, 2, 2), np.nan))


def test_augmentation_reference_rate_is_its_derivative():
    t = np.linspace(0, 30, 301)
    _, dr, _ = augmentation_reference(t)
    h = 1e-6
    rp = augmentation_reference(t + h)[0]
    rm = augmentation_reference(t - h)[0]
    np.testing.assert_allclose((rp - rm) / (2 * h), dr, atol=1e-7)
    r0 = augmentation_reference(0.0)[0]
    A = 1.25 * np.array([math.pi / 8, math.pi / 4])
    np.testing.assert_allclose(r0, A * np.array([0.25 + 0.25, 0.5 + 0.25]))


def test_as_estimate_and_wrappers():
    e = as_estimate({"t": 1.0, "theta_a": [0.1, 0.2], "theta_a_dot": [0.0, 0.0]})
    assert e.t == 1.0 and e.Theta is None
    with pytest.raises(ControlError):
        as_estimate({"theta_a": [0.1]})
    z = ZeroController()
    np.testing.assert_array_equal(z.update(0.0, e), 0.0)
    inner = PIDController(PIDGains(), ConstantJacobian(np.eye(2)),
                          FunctionReference(lambda t: (np.zeros(2), np.zeros(2))))
    sw = SwitchOn(inner, 5.0)
    np.testing.assert_array_equal(sw.update(4.0, e), 0.0)
    assert np.any(sw.update(5.005, e) != 0.0)


def test_function_reference_takes_augmentation_reference_as_documented():
    """docs/control.md passes augmentation_reference (which returns r, dr, ddr) directly."""
    ref = FunctionReference(augmentation_reference)
    r, dr = ref(0.7, est([0, 0], [0, 0]))
    want = augmentation_reference(0.7)
    np.testing.assert_array_equal(r, want[0])
    np.testing.assert_array_equal(dr, want[1])
    ctrl = PIDController(PIDGains(), ConstantJacobian(J0), ref)
    assert np.all(np.isfinite(ctrl.update(0.7, est([0.1, 0.0], [0, 0]))))
    with pytest.raises(ControlError, match="must return"):
        FunctionReference(lambda t: 1.0)(0.0, est([0, 0], [0, 0]))
    with pytest.raises(ControlError, match="not finite"):
        FunctionReference(lambda t: ([np.nan, 0.0], [0.0, 0.0]))(0.0, est([0, 0], [0, 0]))
    with pytest.raises(ControlError, match="shape"):
        ConstantReference([0.1, 0.2, 0.3])


def test_refused_step_leaves_integrator_untouched():
    """A bad Jacobian or a NaN estimate is refused before ε_i moves (it used to integrate the
    error, then raise)."""
    good, bad = ConstantJacobian(J0), ConstantJacobian([[1.0, 1.0], [1.0, 1.0 + 1e-9]])
    ctrl = PIDController(PIDGains(1.0, 1.0, 1.0), good, ConstantReference())
    ctrl.update(0.0, est([0.2, 0.1], [0, 0]))
    ctrl.update(0.005, est([0.2, 0.1], [0, 0]))
    before = ctrl.integral
    assert np.all(before != 0)
    ctrl.jacobian = bad
    with pytest.raises(ControlError, match="conditioned"):
        ctrl.update(0.010, est([0.2, 0.1], [0, 0]))
    np.testing.assert_array_equal(ctrl.integral, before)
    ctrl.jacobian = good
    with pytest.raises(ControlError, match="non-finite"):
        ctrl.update(0.010, est([np.nan, 0.1], [0, 0]))
    with pytest.raises(ControlError, match="non-finite"):
        ctrl.update(0.010, est([0.2, 0.1], [0, 0], Theta=np.array([0.1, np.inf, 0.2])))
    np.testing.assert_array_equal(ctrl.integral, before)
