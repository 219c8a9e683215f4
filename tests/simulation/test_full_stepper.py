"""The full route's bound RK4 stepper against the written-out step it replaces in the loop."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from helpers.dynamics_fixtures import random_closed_state

from tawex_pin.model import TawexModel
from tawex_pin.simulation.simulator import SimulationConfig, Simulator


def test_bound_stepper_is_bitwise_the_reference_step(coupled_model: TawexModel,
                                                     rng: np.random.Generator) -> None:
    """``_full_stepper``'s ``accel``/``rk4`` == ``_accel``/``_rk4`` bit for bit (floating bases
    with random poses and twists, random inputs, damping on and off, every ``c_a``)."""
    tm = coupled_model
    for damping in (True, False):
        sim = Simulator(tm, SimulationConfig(hold_forearm=False, damping=damping))
        accel, rk4 = sim._full_stepper()
        for _ in range(3):
            q, v = random_closed_state(tm, rng, False, speed=2.0)
            tau = rng.normal(size=20)
            a_ref = np.array(sim._accel(q, v, tau), copy=True)
            a1 = np.array(accel(q, v, tau), copy=True)
            assert np.array_equal(a1, a_ref)
            for h in (5e-4, 1e-2):
                q_ref, v_ref = sim._rk4(q, v, tau, h, a1)
                q_new, v_new = rk4(q, v, tau, h, a1)
                assert np.array_equal(q_new, q_ref) and np.array_equal(v_new, v_ref)
                # and the step moved the floating bases (the dexp⁻¹ blocks matter)
                assert np.max(np.abs(pin.difference(tm.model, q, q_new)[tm.v_forearm])) > 0


def test_engine_damped_call_is_bitwise_the_call(coupled_model: TawexModel,
                                                rng: np.random.Generator) -> None:
    """``ConstrainedDynamics.damped(d)(q, v, τ)`` == ``eng(q, v, τ - d * (P⁺ v))`` bit for
    bit, accelerations and closure forces, for every method that applies at this ``c_a``;
    the closure residual it leaves == the call's."""
    from tawex_pin.dynamics.engine import ConstrainedDynamics

    tm = coupled_model
    ends = tm.params.wrist.c_a in (0.0, 1.0)
    methods = ["kkt", "kkt_update"] + (["constraint_dynamics"] if ends else [])
    damp = tm.damping_reduced.copy()
    for method in methods:
        eng = ConstrainedDynamics(tm, False, None, method)
        f = eng.damped(damp)
        for _ in range(3):
            q, v = random_closed_state(tm, rng, False, speed=2.0)
            tau = rng.normal(size=20)
            a_ref = np.array(eng(q, v, tau - damp * (eng.P_pinv @ v)), copy=True)
            lam_ref, r_ref = np.array(eng.lambda_c, copy=True), eng.closure_residual()
            a = np.array(f(q, v, tau), copy=True)
            assert np.array_equal(a, a_ref), method
            assert np.array_equal(eng.lambda_c, lam_ref), method
            assert eng.closure_residual() == r_ref, method


def test_bound_residual_is_the_closure_residual(coupled_model: TawexModel,
                                                rng: np.random.Generator) -> None:
    """The engine's bound residual (the simulator's per-step check) gives the floats of
    ``closure_residual`` bit for bit: closed and perturbed (open) states, floating and held
    forearm, and a non-finite state (NaN entries do not replace the running maximum in
    either)."""
    from tawex_pin.dynamics.engine import ConstrainedDynamics

    tm = coupled_model
    for hold in (False, True):
        eng = ConstrainedDynamics(tm, hold)
        bound = eng.bound_residual()
        for scale in (0.0, 1e-3, 0.3):
            q, v = random_closed_state(tm, rng, hold, speed=2.0)
            q = pin.integrate(tm.model, q, scale * rng.normal(size=tm.model.nv))
            eng(q, v, rng.normal(size=20))
            got, want = bound(), eng.closure_residual()
            assert type(got[0]) is type(want[0]) is float
            assert np.array([got]).tobytes() == np.array([want]).tobytes()
        q[0] = np.nan
        eng(q, v, np.zeros(20))
        assert np.array([bound()]).tobytes() == np.array([eng.closure_residual()]).tobytes()
