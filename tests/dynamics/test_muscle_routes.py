"""Eq. 21/29: the engine route of the muscle input against the paper's reduction (the reference).

The engine route reads ``M`` and ``F`` of Eq. 16a off the simulator's engine (the dynamics are
affine in the input: ``q̈_a(u) = q̈_a(0) + M⁻¹ u``); it must give the reduction route's input to
round-off on random states, references, gains and ``H_0``, floating and held, every ``c_a``.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from helpers.dynamics_fixtures import random_closed_state, singular_model

from tawex_pin import dynamics as dy
from tawex_pin import human
from tawex_pin.dynamics.coordinates import A_ORDER
from tawex_pin.exceptions import DynamicsError, SimulationError
from tawex_pin.model import TawexModel
from tawex_pin.signals import Measurement

#: Relative agreement of the two routes (max |Δu| / max |u|); measured ~1e-12.
REL = 1e-9


def _reference(tm: TawexModel, q: np.ndarray, rng: np.random.Generator
               ) -> human.MuscleReference:
    return human.MuscleReference(
        theta=rng.normal(size=2) * 0.2, theta_dot=rng.normal(size=2),
        theta_ddot=rng.normal(size=2) * 3.0,
        rho=q[tm.q_forearm][:3] + rng.normal(size=3) * 0.02,
        quat=pin.Quaternion(pin.exp3(rng.normal(size=3) * 0.3)).coeffs().copy())


@pytest.mark.parametrize("hold", [False, True], ids=["floating", "held"])
def test_engine_route_equals_reduction(coupled_model: TawexModel, hold: bool,
                                       rng: np.random.Generator) -> None:
    """``route="engine"`` == ``route="reduction"`` to 1e-9 relative (scalar and matrix gains,
    random ``H_0``, a reused engine and a fresh one)."""
    tm = coupled_model
    eng = dy.ConstrainedDynamics(tm, hold)
    n = 2 if hold else 8
    for i in range(4):
        q, v = random_closed_state(tm, rng, hold)
        ref = _reference(tm, q, rng)
        H0 = rng.normal(size=8)
        if i % 2:
            K, B = 25.0, 25.0
        else:
            L = rng.normal(size=(n, n))
            K, B = 20.0 * np.eye(n) + L @ L.T, 10.0 * np.eye(n) + np.diag(rng.uniform(0, 5, n))
        u_ref = human.muscle_input(tm, q, v, ref, K, B, hold, H0, route="reduction")
        u_eng = human.muscle_input(tm, q, v, ref, K, B, hold, H0, engine=eng)
        assert np.max(np.abs(u_eng - u_ref)) <= REL * np.max(np.abs(u_ref))
        if hold:
            assert np.all(u_eng[2:] == 0.0)
    u_new = human.muscle_input(tm, q, v, ref, hold_forearm=hold)  # engine built inside
    u_ref = human.muscle_input(tm, q, v, ref, hold_forearm=hold, route="reduction")
    assert np.max(np.abs(u_new - u_ref)) <= REL * np.max(np.abs(u_ref))


def test_engine_route_with_hold_pose_and_baumgarte(paper_model: TawexModel,
                                                   rng: np.random.Generator) -> None:
    """A non-identity hold pose and a non-default Baumgarte factor reach both routes alike
    (states slightly off the closure, so the stabilisation terms matter)."""
    tm = paper_model
    pose = pin.SE3(pin.exp3(np.array([0.1, -0.2, 0.3])), np.array([0.05, 0.0, -0.02]))
    q, v = random_closed_state(tm, rng, True)
    ff = pin.SE3ToXYZQUAT(pose * pin.XYZQUATToSE3(q[tm.q_forearm]))
    q[tm.q_forearm] = ff
    q[tm.q_exo_base] = ff
    q[tm.q_exo] += 1e-4 * rng.normal(size=6)  # an open closure: Baumgarte terms non-zero
    ref = _reference(tm, q, rng)
    for alpha in (None, 30.0):
        eng = dy.ConstrainedDynamics(tm, True, alpha, hold_pose=pose)
        u_ref = human.muscle_input(tm, q, v, ref, hold_forearm=True, baumgarte=alpha,
                                   hold_pose=pose, route="reduction")
        u_eng = human.muscle_input(tm, q, v, ref, hold_forearm=True, baumgarte=alpha,
                                   hold_pose=pose, engine=eng)
        assert np.max(np.abs(u_eng - u_ref)) <= REL * np.max(np.abs(u_ref))
    u_0 = human.muscle_input(tm, q, v, ref, hold_forearm=True, hold_pose=pose,
                             route="reduction")
    u_30 = human.muscle_input(tm, q, v, ref, hold_forearm=True, baumgarte=30.0,
                              hold_pose=pose, route="reduction")
    assert np.max(np.abs(u_0 - u_30)) > 1e3 * REL * np.max(np.abs(u_0))  # the check can fail


def test_input_response_is_the_affine_map(coupled_model: TawexModel,
                                          rng: np.random.Generator) -> None:
    """``a(τ + B u) = a + X u`` exactly: against unit-input evaluations of the engine, both
    solvers where they apply."""
    tm = coupled_model
    methods = ["kkt", "kkt_update"] + (["constraint_dynamics"] if tm.params.wrist.c_a in (0.0, 1.0)
                                     else [])
    B_r = np.zeros((20, 8))
    B_r[A_ORDER, np.arange(8)] = 1.0
    for hold in (False, True):
        for method in methods:
            eng = dy.ConstrainedDynamics(tm, hold, method=method)
            q, v = random_closed_state(tm, rng, hold)
            tau = rng.normal(size=20)
            a, X = eng.input_response(q, v, tau, B_r)
            a0 = np.array(eng(q, v, tau), copy=True)
            assert np.array_equal(a, a0)
            u = rng.normal(size=8)
            a_u = np.array(eng(q, v, tau + B_r @ u), copy=True)
            assert np.max(np.abs(a + X @ u - a_u)) < 1e-9 * max(1.0, np.max(np.abs(a_u)))


def test_input_response_kept_rhs_is_the_fresh_one(coupled_model: TawexModel,
                                                  rng: np.random.Generator) -> None:
    """The right-hand side ``input_response`` keeps per ``B_r`` gives the maps of an engine
    that builds it for the call bit for bit, after other states and another
    ``B_r`` went through the same engine: Pinocchio's solve leaves it as it was."""
    tm = coupled_model
    methods = ["kkt", "kkt_update"] + (["constraint_dynamics"] if tm.params.wrist.c_a in (0.0, 1.0)
                                     else [])
    B_r = np.zeros((20, 8))
    B_r[A_ORDER, np.arange(8)] = 1.0
    B_w = B_r[:, :2].copy()
    for method in methods:
        kept = dy.ConstrainedDynamics(tm, False, method=method)
        fresh = dy.ConstrainedDynamics(tm, False, method=method)
        for _ in range(3):
            q, v = random_closed_state(tm, rng, False, speed=1.0)
            tau = rng.normal(size=20)
            for B in (B_r, B_w):
                fresh._rhs_cache.clear()  # builds the right-hand side for this call
                a, X = kept.input_response(q, v, tau, B)
                a_f, X_f = fresh.input_response(q, v, tau, B)
                assert a.tobytes() == a_f.tobytes() and X.tobytes() == X_f.tobytes()


def test_muscle_tracking_state_routes(paper_model: TawexModel,
                                      rng: np.random.Generator) -> None:
    """MuscleTracking(feedforward="state") gives the same input on both routes."""
    tm = paper_model
    q, v = random_closed_state(tm, rng, False)
    S_pinv = tm.S_pinv
    m = Measurement(t=0.1, theta_a=S_pinv @ q[tm.q_wrist], theta_a_dot=S_pinv @ v[tm.v_wrist],
                    theta_e=q[tm.q_exo].copy(), theta_e_dot=v[tm.v_exo].copy(), q=q, v=v)

    def ref(t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return np.array([0.1 * t, 0.0]), np.array([0.1, 0.0]), np.zeros(2)

    u = {r: human.MuscleTracking(tm, ref, hold_forearm=False, feedforward="state",
                                 route=r)(0.1, m) for r in human.MUSCLE_ROUTES}
    assert np.max(np.abs(u["engine"] - u["reduction"])) <= REL * np.max(np.abs(u["reduction"]))


def test_engine_route_errors(paper_model: TawexModel, paper_params,
                             rng: np.random.Generator) -> None:
    """Unknown routes, engines of other constraint sets and singular states are refused."""
    tm = paper_model
    q, v = random_closed_state(tm, rng, True)
    ref = _reference(tm, q, rng)
    with pytest.raises(DynamicsError, match="route"):
        human.muscle_input(tm, q, v, ref, route="nope")
    with pytest.raises(SimulationError, match="route"):
        human.MuscleTracking(tm, lambda t: (np.zeros(2),) * 3, route="nope")
    with pytest.raises(DynamicsError, match="hold_forearm"):
        human.muscle_input(tm, q, v, ref, hold_forearm=True,
                           engine=dy.ConstrainedDynamics(tm, False))
    with pytest.raises(DynamicsError, match="Baumgarte"):
        human.muscle_input(tm, q, v, ref, hold_forearm=True,
                           engine=dy.ConstrainedDynamics(tm, True, 30.0))
    with pytest.raises(DynamicsError, match="hold_pose"):
        human.muscle_input(tm, q, v, ref, hold_forearm=True, hold_pose=pin.SE3.Random(),
                           engine=dy.ConstrainedDynamics(tm, True))
    tms, theta_e = singular_model(paper_params)
    qs = tms.q_from(np.zeros(2), theta_e)
    for hold in (False, True):
        with pytest.raises(DynamicsError, match="singular"):
            human.muscle_input(tms, qs, np.zeros(22), ref, hold_forearm=hold)
