"""``Simulator.run(start_step=k)``: a run continued from one of its logged states makes the
steps of the uninterrupted run, bit for bit (the tremor scenario's shared start)."""

from __future__ import annotations

import numpy as np
import pytest

from tawex_pin.dynamics.reduction import initial_state
from tawex_pin.exceptions import SimulationError
from tawex_pin.model import TawexModel
from tawex_pin.simulation.simulator import SimulationConfig, SimulationLog, Simulator


def _inputs():
    """A time-varying disturbance, a state-feedback muscle input and a zero-order-hold
    controller (all stateless, so a continued run sees the same inputs)."""
    def u_a(t, m):
        return -0.5 * m.theta_a - 0.05 * m.theta_a_dot

    def ctrl(t, m):
        return np.array([0.02 * np.sin(7 * t), -0.1 * m.theta_a[1]])

    def w(t):
        return np.array([0.03 * np.sin(37 * t), 0.02 * np.cos(29 * t)])

    return {"u_a": u_a, "controller": ctrl, "w": w}


def test_continued_run_is_the_uninterrupted_run(coupled_model: TawexModel) -> None:
    """Floating forearm, every input kind, every engine of the full route (``auto``:
    locked-joint ``constraint_dynamics`` at c_a = 0, 1, ``kkt`` inside; ``kkt_update``
    inside): the log continued at step 120 (a controller tick) equals the uninterrupted log
    bitwise from there on; the joined log equals it completely."""
    tm = coupled_model
    methods = ("auto",) if tm.params.wrist.c_a in (0.0, 1.0) else ("auto", "kkt_update")
    for method in methods:
        _check_continued(tm, method)


def _check_continued(tm: TawexModel, method: str) -> None:
    q0, v0 = initial_state(tm, np.radians([4.0, -6.0]), hold_forearm=False)
    cfg = SimulationConfig(duration=0.1, rate=2000.0, hold_forearm=False, method=method,
                           progress=False)
    sim = Simulator(tm, cfg)
    full = sim.run(q0, v0, **_inputs())
    k = 120  # a controller tick (every 10 steps)
    later = sim.run(full.q[k], full.v[k], **_inputs(), start_step=k)
    assert later.t[0] == full.t[k] and later.t.size == full.t.size - k
    for name in SimulationLog.ARRAYS:
        np.testing.assert_array_equal(getattr(later, name), getattr(full, name)[k:],
                                      err_msg=name)
    joined = full.continued(later)
    for name in SimulationLog.ARRAYS:
        np.testing.assert_array_equal(getattr(joined, name), getattr(full, name),
                                      err_msg=name)
    assert joined.meta["steps"] == full.meta["steps"] == cfg.n_steps
    assert later.meta["steps"] == cfg.n_steps - k


def test_start_step_is_checked(paper_model: TawexModel) -> None:
    q0, v0 = initial_state(paper_model, np.zeros(2), hold_forearm=False)
    full_cfg = SimulationConfig(duration=0.02, rate=1000.0, hold_forearm=False, progress=False,
                                log_every=2)
    sim = Simulator(paper_model, full_cfg)
    for bad in (-10, 3, 5, 2, 20, 10.0, True):  # ticks every 5 steps, log_every 2, 20 steps
        with pytest.raises(SimulationError, match="start_step must be an integer multiple"):
            sim.run(q0, v0, start_step=bad)
    held = Simulator(paper_model, SimulationConfig(duration=0.01, rate=1000.0,
                                                   progress=False))
    qh, vh = initial_state(paper_model, np.zeros(2))
    with pytest.raises(SimulationError, match="start_step needs the full route"):
        held.run(qh, vh, start_step=5)
    far = q0.copy()
    far[paper_model.q_exo] += 0.05  # 50 mrad off: far outside max_residual
    with pytest.raises(SimulationError, match="does not close"):
        sim.run(far, v0, start_step=10)
    log = sim.run(q0, v0)
    other = Simulator(paper_model, SimulationConfig(duration=0.021, rate=1000.0,
                                                    hold_forearm=False, progress=False))
    shifted = other.run(q0, v0)
    shifted.t = shifted.t + 0.0005  # begins between this log's rows
    with pytest.raises(SimulationError, match="not at a time of this log"):
        log.continued(shifted)
