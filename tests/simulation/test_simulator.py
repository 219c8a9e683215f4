"""The simulator: energy and closures of a passive run, determinism, inputs, bad input."""

from __future__ import annotations

import dataclasses

import numpy as np
import pinocchio as pin
import pytest
from helpers.dynamics_fixtures import singular_model

from tawex_pin.dynamics.reduction import initial_state
from tawex_pin.exceptions import SimulationError
from tawex_pin.human import MuscleTracking
from tawex_pin.model import TawexModel, build_model
from tawex_pin.references import augmentation_reference
from tawex_pin.scenarios.dynamics_runs import PASSIVE_START, hanging_pose
from tawex_pin.signals import Measurement
from tawex_pin.simulation.simulator import SimulationConfig, SimulationLog, Simulator, simulate


def _passive(tm: TawexModel, duration: float, rate: float, **kw):
    base = hanging_pose()
    q0, v0 = initial_state(tm, *PASSIVE_START, base=base)
    cfg = SimulationConfig(duration=duration, rate=rate, damping=False, hold_pose=base,
                           progress=False, **kw)
    return simulate(tm, q0, v0, cfg)


def _assert_no_nan(log: SimulationLog) -> None:
    for name in SimulationLog.ARRAYS:
        assert np.all(np.isfinite(getattr(log, name))), name


def test_passive_energy_closure_and_determinism(paper_model: TawexModel) -> None:
    """10 s, RK4 at 1 kHz, no damping or inputs: residual < 1e-9 m, energy within 1e-4 of the
    peak kinetic energy; a second identical run is bitwise equal."""
    log = _passive(paper_model, 10.0, 1000.0)
    s = log.summary()
    assert s["max_closure_residual"] < 1e-9
    assert s["energy_drift_relative"] < 1e-4
    assert s["peak_kinetic_energy_J"] > 1e-2  # it really moves
    assert np.ptp(log.theta_a, axis=0).min() > np.radians(20.0)
    assert log.t.size == 10001 and log.t[-1] == pytest.approx(10.0)
    _assert_no_nan(log)
    log2 = _passive(paper_model, 10.0, 1000.0)
    for name in SimulationLog.ARRAYS:
        assert np.array_equal(getattr(log, name), getattr(log2, name)), name


def test_passive_coupled_wrist_kkt(coupled_model: TawexModel) -> None:
    """Short passive runs for every c_a on the full route (KKT path inside (0, 1)): closures
    and energy hold."""
    log = _passive(coupled_model, 1.0, 1000.0, route="full")
    s = log.summary()
    assert s["method"] == ("kkt" if 0 < coupled_model.params.wrist.c_a < 1
                           else "constraint_dynamics")
    assert s["max_closure_residual"] < 1e-9 and s["energy_drift_relative"] < 1e-5
    # the wrist joints keep the coupling q_w = S θ_a
    S = coupled_model.S
    qw = log.q[:, coupled_model.q_wrist]
    assert np.max(np.abs(qw - log.theta_a @ S.T)) < 1e-12


@pytest.mark.parametrize("integrator", ["rk4", "semi_implicit"])
def test_held_and_full_routes_agree(coupled_model: TawexModel, integrator: str) -> None:
    """The held route (bases locked, one closure, vector RK4) and the full route (24
    coordinates, three welds, Lie-group RK4) integrate the same passive trajectory: every
    logged array agrees to round-off, for every c_a and both integrators."""
    tm = coupled_model
    dur, rate = (0.5, 1000.0) if integrator == "rk4" else (0.05, 4000.0)
    a = _passive(tm, dur, rate, route="held", integrator=integrator)
    b = _passive(tm, dur, rate, route="full", integrator=integrator)
    assert a.meta["route"] == "held" and b.meta["route"] == "full"
    assert a.meta["method"] == ("constraint_dynamics+coupling"
                                if 0 < tm.params.wrist.c_a < 1 else "constraint_dynamics")
    assert np.max(np.abs(a.theta_a - b.theta_a)) < 1e-11
    assert np.max(np.abs(a.theta_e - b.theta_e)) < 1e-11
    assert np.max(np.abs(a.q - b.q)) < 1e-11 and np.max(np.abs(a.v - b.v)) < 1e-9
    assert np.max(np.abs(a.energy - b.energy)) < 1e-12
    assert np.max(np.abs(a.residual_position - b.residual_position)) < 1e-12
    assert np.max(np.abs(a.residual_rotation - b.residual_rotation)) < 1e-12
    # the held route logs the closure E2 = A2: the middle six rows of the full route's
    assert a.meta["lambda_rows"] == ["fixture_end"]
    assert b.meta["lambda_rows"] == ["fixture_base", "fixture_end", "forearm_hold"]
    assert np.max(np.abs(a.lambda_c - b.lambda_c[:, 6:12])) < 1e-9
    # the locked bases are exactly at rest, and the coupling holds exactly
    assert np.all(a.v[:, tm.v_forearm] == 0.0) and np.all(a.v[:, tm.v_exo_base] == 0.0)
    assert np.max(np.abs(a.q[:, tm.q_wrist] - a.theta_a @ tm.S.T)) < 1e-12
    _assert_no_nan(a)


@pytest.mark.parametrize("case", ["passive", "passive-semi_implicit", "controller", "w"])
def test_held_loop_is_the_textbook_scheme_on_held_dynamics(coupled_model: TawexModel,
                                                           case: str) -> None:
    """The held route's loop (one product ``G_k Y`` per stage into bound buffers, stage-1
    rows carried over from the previous step's product when the inputs are constant) is the
    plain RK4 / symplectic Euler on ``HeldDynamics.__call__`` with ``τ_f = F τ_r - D_f v_f``:
    states, closure forces and energy to round-off, with damping, for every c_a, passive,
    with a zero-order-hold controller and with a disturbance sampled every step."""
    from tawex_pin.dynamics.coordinates import A_ORDER
    from tawex_pin.dynamics.held import HeldDynamics
    from tawex_pin.model import R_EXO

    tm = coupled_model
    base = hanging_pose()
    q0, v0 = initial_state(tm, *PASSIVE_START, base=base)
    integrator = "semi_implicit" if case.endswith("semi_implicit") else "rk4"
    cfg = SimulationConfig(duration=0.05, rate=2000.0, controller_rate=200.0, hold_pose=base,
                           progress=False, integrator=integrator)

    def law(t: float, m: Measurement) -> np.ndarray:
        return 0.2 * np.sin(40.0 * t) * np.array([1.0, -0.5])

    def w(t: float) -> np.ndarray:
        return np.array([0.02 * np.cos(50.0 * t), -0.01])

    kw = {"controller": {"controller": law}, "w": {"w": w}}.get(case, {})
    log = Simulator(tm, cfg).run(q0, v0, **kw)
    assert log.meta["route"] == "held"
    hd = HeldDynamics(tm, q0, cfg.baumgarte)
    D = hd.damping_matrix(tm.damping_reduced)
    F = hd.force_map()
    h = 1.0 / cfg.rate
    q, v = hd.split(q0, v0)
    u_e, w8 = np.zeros(2), np.zeros(8)
    for k in range(cfg.n_steps + 1):
        if k < cfg.n_steps:  # (the final row keeps the last held inputs)
            if case == "controller" and k % 10 == 0:
                u_e = law(k * h, None)  # type: ignore[arg-type]
            if case == "w":
                w8[:2] = w(k * h)
        tau_r = np.zeros(20)
        tau_r[A_ORDER] = w8
        tau_r[R_EXO.start:R_EXO.start + 2] += u_e
        tau = F @ tau_r

        def acc(qs: np.ndarray, vs: np.ndarray, tau: np.ndarray = tau) -> np.ndarray:
            return hd(qs, vs, tau - D @ vs)

        a1 = acc(q, v)
        scale = 1.0 + float(np.max(np.abs(v)))
        assert np.max(np.abs(log.q[k, hd.iq] - q)) < 1e-12, k
        assert np.max(np.abs(log.v[k, hd.iv] - v)) < 1e-11 * scale, k
        assert np.max(np.abs(log.lambda_c[k] - hd.lambda_c)) < 1e-9, k
        T = pin.computeKineticEnergy(hd.model, hd.model.createData(), q, v)
        assert abs(log.kinetic[k] - T) < 1e-13, k
        if integrator == "rk4":
            a2 = acc(q + 0.5 * h * v, v + 0.5 * h * a1)
            v2 = v + 0.5 * h * a1
            a3 = acc(q + 0.5 * h * v2, v + 0.5 * h * a2)
            v3 = v + 0.5 * h * a2
            a4 = acc(q + h * v3, v + h * a3)
            q, v = (q + h / 6.0 * (v + 2.0 * v2 + 2.0 * v3 + (v + h * a3)),
                    v + h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4))
        else:
            v = v + h * a1
            q = q + h * v
    if case == "controller":
        assert np.any(log.u_e != 0.0)


def test_held_route_is_the_default_with_the_forearm_held(paper_model: TawexModel) -> None:
    """route="auto": held with the forearm held and method="auto", full otherwise; what the
    user sets is what runs, and contradictory settings are refused."""
    assert SimulationConfig().resolved_route == "held"
    assert SimulationConfig(method="kkt").resolved_route == "full"
    assert SimulationConfig(hold_forearm=False).resolved_route == "full"
    assert SimulationConfig(route="full").resolved_route == "full"
    with pytest.raises(SimulationError, match="hold_forearm"):
        SimulationConfig(route="held", hold_forearm=False)
    with pytest.raises(SimulationError, match="method 'kkt'"):
        SimulationConfig(route="held", method="kkt")
    with pytest.raises(SimulationError, match="route must be"):
        SimulationConfig(route="fast")


def test_held_route_with_inputs_and_controller_matches_full(paper_model: TawexModel) -> None:
    """Damping, a muscle input, a disturbance and a zero-order-hold controller: both routes
    sample the inputs identically and integrate the same trajectory."""
    r0, rd0, _ = augmentation_reference(0.0)
    q0, v0 = initial_state(paper_model, r0, rd0)
    logs = {}
    for route in ("held", "full"):
        u = MuscleTracking(paper_model, augmentation_reference)
        cfg = SimulationConfig(duration=0.3, rate=2000.0, progress=False, route=route)
        logs[route] = Simulator(paper_model, cfg).run(
            q0, v0, u_a=u, controller=lambda t, m: 0.1 * np.sin(10 * t) * np.ones(2),
            w=lambda t: np.array([0.01, -0.02]))
    a, b = logs["held"], logs["full"]
    for name in ("u_e", "w"):  # functions of time: the same samples
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    assert np.max(np.abs(a.u_a - b.u_a)) < 1e-8  # feedback on states equal to round-off
    assert np.max(np.abs(a.theta_a - b.theta_a)) < 1e-10
    assert a.meta["inputs"] == b.meta["inputs"] == ["u_a", "controller", "w"]


def test_kkt_and_constraint_dynamics_trajectories_agree(paper_model: TawexModel) -> None:
    """c_a = 0: both Pinocchio paths integrate to the same trajectory."""
    a = _passive(paper_model, 0.5, 1000.0, route="full")
    b = _passive(paper_model, 0.5, 1000.0, method="kkt")
    assert np.max(np.abs(a.theta_a - b.theta_a)) < 1e-10


def test_semi_implicit_and_rk4_order(paper_model: TawexModel) -> None:
    """Semi-implicit Euler runs and is first order; RK4 converges at fourth order, also on a
    free-floating, rotating assembly (the Munthe-Kaas stages)."""
    from tawex_pin.dynamics.coordinates import full_velocity, reduced_velocity
    from tawex_pin.dynamics.reduction import project_velocity

    tm = paper_model
    # floating base with a consistent spin: the free-flyer blocks matter (a frozen-chart RK4
    # would be second order here)
    q0, v0 = initial_state(tm, np.radians([5.0, 10.0]), [3.0, -4.0], hold_forearm=False)
    v_r = reduced_velocity(tm, v0)
    v_r[3:6] = [6.0, -8.0, 4.0]  # forearm angular velocity [rad/s]
    v0 = project_velocity(tm, q0, full_velocity(tm, v_r), False)

    def final(rate: float, integrator: str = "rk4") -> np.ndarray:
        cfg = SimulationConfig(duration=0.2, rate=rate, controller_rate=rate / 10,
                               hold_forearm=False, damping=False, integrator=integrator,
                               progress=False)
        log = simulate(tm, q0, v0, cfg)
        return np.r_[log.q[-1][tm.q_forearm], log.theta_a[-1], log.v[-1]]

    ref = final(8000.0)
    e1, e2 = (np.max(np.abs(final(r) - ref)) for r in (250.0, 500.0))
    assert 14.0 < e1 / e2 < 22.0  # 2^4 = 16
    s1, s2 = (np.max(np.abs(final(r, "semi_implicit") - ref)) for r in (1000.0, 2000.0))
    assert 1.8 < s1 / s2 < 2.3


def test_damped_energy_decreases(paper_model: TawexModel) -> None:
    """With damping and no inputs the total energy never increases (beyond round-off)."""
    log = _passive(paper_model, 1.0, 1000.0)
    base = hanging_pose()
    q0, v0 = initial_state(paper_model, *PASSIVE_START, base=base)
    cfg = SimulationConfig(duration=1.0, rate=1000.0, hold_pose=base, progress=False)
    damped = simulate(paper_model, q0, v0, cfg)
    assert np.all(np.diff(damped.energy) < 1e-9)
    assert damped.energy[-1] < log.energy[-1]


def test_controller_hook_zero_order_hold(paper_model: TawexModel) -> None:
    """The controller runs at its rate, sees a Measurement, and u_e is held in between."""
    calls: list[Measurement] = []

    def ctrl(t: float, m: Measurement) -> np.ndarray:
        calls.append(m)
        return np.array([0.01 * np.sin(10 * t), -0.01])

    q0, v0 = initial_state(paper_model, np.radians([5.0, 10.0]))
    cfg = SimulationConfig(duration=0.1, rate=2000.0, controller_rate=200.0, progress=False)
    log = Simulator(paper_model, cfg).run(q0, v0, controller=ctrl,
                                          u_a=lambda t, m: np.zeros(2),
                                          w=lambda t: np.array([0.01, 0.0]))
    assert len(calls) == 20
    assert [m.t for m in calls] == pytest.approx(np.arange(20) * 0.005)
    m0 = calls[0]
    assert m0.theta_a == pytest.approx(np.radians([5.0, 10.0]))
    assert m0.q.shape == (24,) and m0.v.shape == (22,) and m0.theta_e.shape == (6,)
    blocks = log.u_e[:-1].reshape(20, 10, 2)
    assert np.all(blocks == blocks[:, :1, :])
    assert np.all(log.w[:, 0] == 0.01)
    assert log.meta["controller_rate"] == 200.0


def test_log_save_load_and_plot(paper_model: TawexModel, tmp_path) -> None:
    """NPZ round trip, CSV headers, PNG written."""
    log = _passive(paper_model, 0.05, 1000.0)
    p = log.save_npz(tmp_path / "run.npz")
    back = SimulationLog.load_npz(p)
    for name in SimulationLog.ARRAYS:
        assert np.array_equal(getattr(log, name), getattr(back, name))
    assert back.meta["integrator"] == "rk4"
    c = log.save_csv(tmp_path / "run.csv")
    header = c.read_text().splitlines()[0].split(",")
    assert header[0] == "t_s" and "theta_a0_rad" in header and "residual_position_m" in header
    assert len(c.read_text().splitlines()) == log.t.size + 1
    png = log.plot(tmp_path / "run.png")
    assert png.stat().st_size > 10_000
    # the path is used as given (numpy alone would append .npz) and only it is written
    assert log.save_npz(tmp_path / "plain") == tmp_path / "plain"
    assert SimulationLog.load_npz(tmp_path / "plain").t.size == log.t.size
    assert sorted(p.name for p in tmp_path.iterdir()) == ["plain", "run.csv", "run.npz",
                                                           "run.png"]


def test_log_files_are_atomic(paper_model: TawexModel, tmp_path, monkeypatch) -> None:
    """A writer failing half-way leaves the previous file and no temporary behind."""
    from tawex_pin.exceptions import DataError, OutputError

    log = _passive(paper_model, 0.02, 1000.0)
    p = log.save_npz(tmp_path / "run.npz")
    before = p.read_bytes()

    def broken(fh, **arrays):
        fh.write(b"PK half a zip")
        raise RuntimeError("disk full")

    monkeypatch.setattr(np, "savez_compressed", broken)
    with pytest.raises(RuntimeError, match="disk full"):
        log.save_npz(p)
    monkeypatch.undo()
    assert p.read_bytes() == before
    assert [x.name for x in tmp_path.iterdir()] == ["run.npz"]
    blocker = tmp_path / "blocker"
    blocker.write_text("")
    for write in (log.save_npz, log.save_csv, log.plot):
        with pytest.raises(OutputError, match="blocker"):
            write(blocker / "x")
    (tmp_path / "junk.npz").write_bytes(b"garbage")
    with pytest.raises(DataError, match="simulation log"):
        SimulationLog.load_npz(tmp_path / "junk.npz")


def test_non_closing_initial_state(paper_model: TawexModel) -> None:
    q0, v0 = initial_state(paper_model, np.radians([5.0, 10.0]))
    bad = q0.copy()
    bad[paper_model.q_exo] += 0.01
    with pytest.raises(SimulationError, match="does not close"):
        simulate(paper_model, bad, v0, SimulationConfig(duration=0.01, progress=False))
    with pytest.raises(SimulationError, match="velocity"):
        simulate(paper_model, q0, v0 + 0.1, SimulationConfig(duration=0.01, progress=False))
    with pytest.raises(SimulationError, match=r"shape|must have"):
        simulate(paper_model, q0[:10], v0, SimulationConfig(duration=0.01, progress=False))


@pytest.mark.parametrize("where", ["u_a", "w", "controller"])
def test_nan_input_raises_with_clean_log(paper_model: TawexModel, where: str) -> None:
    q0, v0 = initial_state(paper_model, np.radians([5.0, 10.0]))

    def bad(t: float, *_):
        return np.array([np.nan, 0.0]) if t > 0.02 else np.zeros(2)

    kw = {where: bad}
    cfg = SimulationConfig(duration=0.1, rate=1000.0, controller_rate=100.0, progress=False)
    with pytest.raises(SimulationError, match="not finite") as ei:
        Simulator(paper_model, cfg).run(q0, v0, **kw)
    log = ei.value.log  # type: ignore[attr-defined]
    assert 0 < log.t.size < 101
    _assert_no_nan(log)


def test_singular_initial_configuration(paper_params) -> None:
    tm, theta_e = singular_model(paper_params)
    q = tm.q_from(np.zeros(2), theta_e)
    with pytest.raises(SimulationError, match="singular"):
        simulate(tm, q, np.zeros(22), SimulationConfig(duration=0.01, progress=False))


def test_divergence_is_caught(paper_model: TawexModel) -> None:
    """A huge input drives the state out of bounds: SimulationError, finite log."""
    q0, v0 = initial_state(paper_model, np.radians([5.0, 10.0]))
    cfg = SimulationConfig(duration=1.0, rate=1000.0, max_speed=50.0, progress=False)
    with pytest.raises(SimulationError, match=r"diverged|singular") as ei:
        Simulator(paper_model, cfg).run(q0, v0, u_a=lambda t, m: np.array([0.0, 50.0]))
    _assert_no_nan(ei.value.log)  # type: ignore[attr-defined]


def test_bad_configs() -> None:
    with pytest.raises(SimulationError, match="divide"):
        SimulationConfig(rate=2000.0, controller_rate=300.0)
    with pytest.raises(SimulationError, match="integrator"):
        SimulationConfig(integrator="euler")
    with pytest.raises(SimulationError, match="positive"):
        SimulationConfig(duration=float("nan"))
    # a run shorter than one step would "succeed" with zero steps
    with pytest.raises(SimulationError, match="shorter than one step"):
        SimulationConfig(duration=1e-9, rate=1000.0)
    # NaN tolerances would switch their checks off (every comparison with NaN is False)
    for name in ("initial_tolerance", "max_residual", "max_speed"):
        for bad in (float("nan"), -1.0, 0.0, "1e-8", True):
            with pytest.raises(SimulationError, match=name):
                SimulationConfig(**{name: bad})
    for bad in (float("nan"), -0.1, 1.0):
        with pytest.raises(SimulationError, match="singular_rcond"):
            SimulationConfig(singular_rcond=bad)
    for bad in (0, 1.5, True, "2"):
        with pytest.raises(SimulationError, match="log_every"):
            SimulationConfig(log_every=bad)
    with pytest.raises(SimulationError, match="duration"):
        SimulationConfig(duration="x")


def test_energy_drift_only_for_conservative_runs(paper_model: TawexModel) -> None:
    """The drift is a conservation check: reported for the undamped, input-free run only;
    damped or driven runs report the net energy change instead."""
    base = hanging_pose()
    q0, v0 = initial_state(paper_model, *PASSIVE_START, base=base)
    cfg = SimulationConfig(duration=0.05, rate=1000.0, damping=False, hold_pose=base,
                           progress=False)
    s = simulate(paper_model, q0, v0, cfg).summary()
    assert s["conservative"] is True and s["energy_drift_relative"] < 1e-6
    assert "energy_change_J" not in s
    runs = {
        "damped": simulate(paper_model, q0, v0, dataclasses.replace(cfg, damping=True)),
        "driven": simulate(paper_model, q0, v0, cfg, u_a=lambda t, m: np.array([0.05, 0.0])),
        "zero controller": simulate(paper_model, q0, v0, cfg,
                                    controller=lambda t, m: np.zeros(2)),
    }
    for name, log in runs.items():
        s = log.summary()
        assert s["conservative"] is False, name
        assert "energy_drift_relative" not in s and "energy_drift_J" not in s, name
        assert s["energy_change_J"] == pytest.approx(log.energy[-1] - log.energy[0]), name
    assert runs["damped"].summary()["energy_change_J"] < 0.0
    assert runs["driven"].meta["inputs"] == ["u_a"]
    # a parameter set without damping is conservative even with damping=True
    undamped = build_model(paper_model.params.with_overrides(
        {"dynamics.damping_wrist": 0, "dynamics.damping_exo": 0, "dynamics.damping_base": 0}))
    s = simulate(undamped, q0, v0, dataclasses.replace(cfg, damping=True)).summary()
    assert s["conservative"] is True and s["energy_drift_relative"] < 1e-6


def test_tracking_input_follows_reference(paper_model: TawexModel) -> None:
    """MuscleTracking (Eq. 21/29, reference feedforward) tracks the augmentation reference."""
    r0, rd0, _ = augmentation_reference(0.0)
    q0, v0 = initial_state(paper_model, r0, rd0)
    u = MuscleTracking(paper_model, augmentation_reference)
    cfg = SimulationConfig(duration=1.0, rate=2000.0, controller_rate=2000.0, progress=False)
    log = Simulator(paper_model, cfg).run(q0, v0, u_a=u)
    refs = np.array([augmentation_reference(t)[0] for t in log.t])
    assert np.max(np.abs(log.theta_a - refs)) < 1e-3  # starts on it, stays on it
    # the tabulated feedforward equals the exact one between table points
    t = 0.123
    u_ff, M = u.reference_terms(t)
    u_ex, M_ex, _ = u.reference_point(t)
    assert np.allclose(u_ff, u_ex, atol=1e-7) and np.allclose(M, M_ex, atol=1e-9)


def test_hold_pose_is_respected(paper_model: TawexModel) -> None:
    """The held forearm stays at the hold pose (here: hanging)."""
    log = _passive(paper_model, 0.2, 1000.0)
    M0 = pin.XYZQUATToSE3(log.q[-1][paper_model.q_forearm])
    assert np.allclose(M0.homogeneous, hanging_pose().homogeneous, atol=1e-9)


def test_plot_without_matplotlib_gives_install_hint(paper_model: TawexModel, tmp_path,
                                                    monkeypatch) -> None:
    import sys

    from tawex_pin.exceptions import DependencyError

    log = _passive(paper_model, 0.01, 1000.0)
    monkeypatch.setitem(sys.modules, "matplotlib", None)
    with pytest.raises(DependencyError, match=r"tawex-pin\[plot\]"):
        log.plot(tmp_path / "x.png")
    assert not (tmp_path / "x.png").exists()
