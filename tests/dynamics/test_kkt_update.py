"""``method="kkt_update"``: the ``kkt`` solution by the closures-only call plus the rank-2
coupling update, against the stacked KKT solve (the reference)."""

from __future__ import annotations

import numpy as np
from helpers.dynamics_fixtures import random_closed_state

from tawex_pin import dynamics as dy
from tawex_pin.dynamics.reduction import initial_state
from tawex_pin.model import TawexModel
from tawex_pin.simulation.simulator import SimulationConfig, SimulationLog, Simulator


def test_kkt_update_equals_kkt(coupled_model: TawexModel, rng: np.random.Generator) -> None:
    """Accelerations and closure forces equal the stacked KKT solve to 1e-10 relative
    (floating and held, random states and forces, every ``c_a``)."""
    tm = coupled_model
    for hold in (False, True):
        ref = dy.ConstrainedDynamics(tm, hold, method="kkt")
        upd = dy.ConstrainedDynamics(tm, hold, method="kkt_update")
        assert upd.method == "kkt_update"
        for _ in range(3):
            q, v = random_closed_state(tm, rng, hold, speed=2.0)
            tau = rng.normal(size=20)
            a1, l1 = ref.acceleration(q, v, tau)
            a2, l2 = upd.acceleration(q, v, tau)
            assert np.max(np.abs(a2 - a1)) <= 1e-10 * np.max(np.abs(a1))
            assert np.max(np.abs(l2 - l1)) <= 1e-10 * np.max(np.abs(l1))


def test_kkt_update_trajectory(coupled_model: TawexModel) -> None:
    """A 0.3 s floating-forearm run with damping and a constant wrist torque: every logged
    array of the two methods agrees to 1e-9 (relative to the array's scale)."""
    tm = coupled_model
    q0, v0 = initial_state(tm, np.array([0.1, -0.2]), np.array([0.5, 0.3]),
                           hold_forearm=False)
    logs = {}
    for method in ("kkt", "kkt_update"):
        cfg = SimulationConfig(duration=0.3, hold_forearm=False, method=method, progress=False)
        logs[method] = Simulator(tm, cfg).run(q0, v0, u_a=lambda t, m: np.array([0.05, -0.02]))
    assert logs["kkt_update"].meta["method"] == "kkt_update"
    for name in SimulationLog.ARRAYS:
        a, b = getattr(logs["kkt"], name), getattr(logs["kkt_update"], name)
        assert np.max(np.abs(a - b)) <= 1e-9 * max(1.0, float(np.max(np.abs(a)))), name


def _written_out_update(eng: dy.ConstrainedDynamics, q: np.ndarray, v: np.ndarray,
                        tau_r: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The rank-2 coupling update written out on numpy arrays (the engine's earlier form:
    fresh attribute look-ups, the 2-vector arithmetic as array operations)."""
    import pinocchio as pin

    dcl, nc, al = eng._data_cl, eng.n_closure_rows, eng.alpha
    tau = eng.P_force @ tau_r
    a = pin.constraintDynamics(eng._model, dcl, q, v, tau, eng._cms, eng._cds)
    X = dcl.constraint_chol.solve(eng._Bc)
    a00, a01, a10, a11 = (eng._BcT @ X).ravel().tolist()
    r0, r1 = (eng._C @ a + (2.0 * al * (eng._C @ v)
                            + al * al * (eng._Cq @ q[eng.tm.q_wrist]))).tolist()
    det = a00 * a11 - a01 * a10
    d = X @ np.array(((a01 * r1 - a11 * r0) / det, (a10 * r0 - a00 * r1) / det))
    return a + d[nc:], dcl.lambda_c - d[:nc]


def test_bound_update_is_bitwise_the_written_out_update(coupled_model: TawexModel,
                                                        rng: np.random.Generator) -> None:
    """The bound solve (internal references of Pinocchio's data bound once, float arithmetic
    on the 2-vectors) gives the written-out update's accelerations and forces bit for bit,
    through ``__call__`` and the damped call, floating and held, after other calls moved the
    factorisation (the bound references follow it)."""
    tm = coupled_model
    damp = tm.damping_reduced
    for hold in (False, True):
        eng = dy.ConstrainedDynamics(tm, hold, method="kkt_update")
        damped = eng.damped(damp)
        for _ in range(3):
            q, v = random_closed_state(tm, rng, hold, speed=2.0)
            tau = rng.normal(size=20)
            a = np.array(eng(q, v, tau))
            lam = np.array(eng.lambda_c)
            a_ref, lam_ref = _written_out_update(eng, q, v, tau)
            assert a.tobytes() == a_ref.tobytes() and lam.tobytes() == lam_ref.tobytes()
            a = np.array(damped(q, v, tau))
            lam = np.array(eng.lambda_c)
            a_ref, lam_ref = _written_out_update(eng, q, v, tau - damp * (eng.P_pinv @ v))
            assert a.tobytes() == a_ref.tobytes() and lam.tobytes() == lam_ref.tobytes()
