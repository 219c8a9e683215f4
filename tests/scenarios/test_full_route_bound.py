"""The simulator's bound full route (engine ``damped`` call, inlined RK4 stages, bound
measurement and residual) against the written-out reference pieces, on tremor runs."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from tawex_pin.control.controller import SwitchOn
from tawex_pin.control.jacobians import ModelJacobian
from tawex_pin.control.mrac import tremor_mrac
from tawex_pin.control.pid import PAPER_GAINS
from tawex_pin.control.references import ConstantReference
from tawex_pin.control.safety import SafetyLimiter, SafetyLimits
from tawex_pin.dynamics.reduction import initial_state
from tawex_pin.estimation.sensors import ImuView
from tawex_pin.human import MuscleTracking
from tawex_pin.model import TawexModel, build_model
from tawex_pin.scenarios.control_runs import HeldInput, TremorDisturbance, workspace_kappas
from tawex_pin.simulation.simulator import SimulationConfig, Simulator


def _hold(t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    return np.zeros(2), np.zeros(2), np.zeros(2)


def _tremor_log(tm: TawexModel, reference: bool):
    """0.3 s of the Fig. 13 set-up at 1 kHz: the MRAC (on at 0.1 s) under the safety
    limiter, the held state-feedforward muscle input and the drawn tremor disturbance; the
    claim is operation-for-operation equality, which does not depend on the length."""
    c_a = tm.params.wrist.c_a
    cfg = SimulationConfig(duration=0.3, rate=1000.0, hold_forearm=False,
                           method="kkt_update" if 0.0 < c_a < 1.0 else "auto")
    sim = Simulator(tm, cfg)
    sim._reference_steps = reference
    q0, v0 = initial_state(tm, np.zeros(2), hold_forearm=False)
    ctrl = tremor_mrac(ModelJacobian(tm), ConstantReference(), gains=PAPER_GAINS.pd().scaled(0.1),
                       estimator=ImuView(tm), kappas=workspace_kappas(tm, hold_forearm=False))
    law = SafetyLimiter(SwitchOn(ctrl, 0.1), SafetyLimits(torque_limit=tm.params.exo.torque_limit))
    muscle = HeldInput(MuscleTracking(tm, _hold, hold_forearm=False, feedforward="state"),
                       1.0 / cfg.controller_rate)
    dist = TremorDisturbance.draw(np.random.default_rng(3))
    return sim.run(q0, v0, u_a=muscle, controller=law, w=dist)


@pytest.mark.parametrize("c_a", [0.0, 0.37])
def test_bound_full_route_is_bitwise_the_reference_route(paper_params, c_a: float) -> None:
    """Every logged array of a tremor run with controller, muscle input and disturbance is the
    same bit for bit on both routes (``kkt_update`` inside (0, 1), the locked-joint
    ``constraint_dynamics`` at c_a = 0), and the run moved and was controlled."""
    tm = build_model(paper_params.with_overrides({"wrist.c_a": c_a}))
    new, ref = _tremor_log(tm, False), _tremor_log(tm, True)
    for f in dataclasses.fields(new):
        if f.name == "meta":
            continue
        a, b = getattr(new, f.name), getattr(ref, f.name)
        assert np.array_equal(a, b), f.name
    assert np.max(np.abs(new.u_e)) > 0 and np.max(np.abs(new.u_a)) > 0
    assert np.max(np.abs(new.w)) > 0 and np.ptp(new.theta_a) > 0


class _CountingHold(HeldInput):
    """A :class:`HeldInput` that counts the simulator's calls."""

    def __init__(self, fn, period: float) -> None:
        super().__init__(fn, period)
        self.calls = 0

    def __call__(self, t: float, measurement) -> np.ndarray:
        self.calls += 1
        return super().__call__(t, measurement)


def test_held_muscle_input_is_sampled_only_when_it_changes(paper_model: TawexModel) -> None:
    """A :class:`HeldInput` says when it holds (``holds``): the bound route then neither builds
    a measurement nor calls it, the reference route calls it every step; the logs are the same
    bit for bit, also for a second run with the same (already holding) input object, whose
    first step is sampled afresh (the value it holds comes from the previous run)."""
    tm = paper_model
    cfg = SimulationConfig(duration=0.05, rate=1000.0, hold_forearm=False, progress=False)
    q0, v0 = initial_state(tm, np.zeros(2), hold_forearm=False)
    dist = TremorDisturbance.draw(np.random.default_rng(5))
    logs = {}
    for reference in (False, True):
        sim = Simulator(tm, cfg)
        sim._reference_steps = reference
        calls = []

        def fn(t: float, m, calls=calls) -> np.ndarray:
            calls.append(t)
            return np.array([0.02 * np.sin(50 * t), 0.01, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])

        u_a = _CountingHold(fn, 1.0 / cfg.controller_rate)
        logs[reference] = [sim.run(q0, v0, u_a=u_a, w=dist), sim.run(q0, v0, u_a=u_a, w=dist)]
        n = cfg.n_steps
        # fn at the ticks of the first run; the second run starts inside the hold period
        # the first one left (the input keeps its state), so it holds the first run's value
        assert len(calls) == n // 5
        # the bound route: the first run's ticks, and the first step of the second run
        assert u_a.calls == (2 * n if reference else n // 5 + 1)
    for new, ref in zip(logs[False], logs[True], strict=True):
        for f in dataclasses.fields(new):
            if f.name != "meta":
                assert np.array_equal(getattr(new, f.name), getattr(ref, f.name)), f.name
    assert np.max(np.abs(logs[False][1].u_a)) > 0
