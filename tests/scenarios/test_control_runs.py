"""Sec. 6.2 control simulations (Fig. 12, 13) on short runs, checked through their JSON."""

from __future__ import annotations

import json

import numpy as np
import pytest

from tawex_pin.scenarios import SCENARIOS
from tawex_pin.scenarios.control_runs import (
    TremorDisturbance,
    augmentation,
    band_rms,
    plot_fig12,
    tremor,
)

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def aug(tmp_path_factory):
    """The short Fig. 12 run, its NPZ and JSON (``figure=False``): the test draws the figure
    once, from the saved NPZ (the default ``figure=True`` path writes it with the same
    :func:`plot_fig12`: tests/cli/test_user_params.py)."""
    out = tmp_path_factory.mktemp("fig12")
    return augmentation(duration=15.0, rate=1000.0, out_dir=out, figure=False), out


@pytest.fixture(scope="module")
def trem(fig13):
    """The short Fig. 13 run of ``conftest.fig13`` (shared with test_online_jacobian.py)."""
    return fig13


def test_registered():
    assert SCENARIOS["augmentation"] is augmentation
    assert SCENARIOS["tremor"] is tremor


def test_augmentation_mrac_ends_better_than_pid_with_jhat(aug):
    _, out = aug
    doc = json.loads((out / "fig12.json").read_text())
    c = doc["controllers"]
    assert set(c) == {"pid_true_J", "pid_hat_J", "pd_mrac_hat_J"}
    # Fig. 12 (d): the MRAC overcomes the uncompensated gravity better at the end of the run
    assert c["pd_mrac_hat_J"]["final_error_rad"] < c["pid_hat_J"]["final_error_rad"]
    # (a) and (b) are almost identical since Ĵ^-1 J ≈ I
    a, b = c["pid_true_J"]["tracking_rmse_rad"], c["pid_hat_J"]["tracking_rmse_rad"]
    assert abs(a - b) < 0.05 * a
    for v in c.values():
        assert 0.0 < v["tracking_rmse_rad"] < 0.5
        assert v["peak_torque_nm"] <= 1.5 + 1e-12
        assert v["fault"] is None
    assert doc["kappa_m_range"][0] > 100.0  # the paper: min(κ_m) > 100 in the workspace
    assert all(s["ok"] for s in doc["stability"].values())
    assert doc["files"]["png"] is None and not (out / "fig12.png").exists()
    traces = np.load(out / "fig12.npz")
    assert traces["pid_true_J/theta_a"].shape == (traces["t"].size, 2)
    # the figure from the saved data (one draw: the fixture wrote none)
    png = plot_fig12({k: traces[k] for k in traces.files}, out / "fig12.png")
    assert png.stat().st_size > 10_000


# the Fig. 13 run (session fixture ``fig13``) is shared with test_online_jacobian.py
@pytest.mark.xdist_group("fig13")
def test_tremor_active_suppression(trem):
    _, out = trem
    doc = json.loads((out / "fig13.json").read_text())
    c = doc["controllers"]
    assert set(c) == {"no_control", "passive_pd", "active_mrac", "active_mrac_bmflc",
                      "active_mrac_tuned"}
    active = c["active_mrac"]["tremor_rms_reduction_percent"]
    assert active >= 50.0
    assert active > c["passive_pd"]["tremor_rms_reduction_percent"] > 5.0
    assert c["active_mrac_bmflc"]["tremor_rms_reduction_percent"] >= 50.0
    assert c["active_mrac_tuned"]["tremor_rms_reduction_percent"] > active
    assert c["no_control"]["tremor_rms_reduction_percent"] == 0.0
    for v in c.values():
        assert v["peak_torque_nm"] <= 1.5 + 1e-12  # every command within the actuator limit
        assert v["fault"] is None
    assert c["no_control"]["peak_torque_nm"] == 0.0
    assert 0.0 <= doc["c_a"] <= 1.0
    assert doc["findings"]["active_beats_passive"]
    assert (out / "fig13.png").is_file()


def test_tremor_disturbance_and_band_rms():
    d = TremorDisturbance.draw(np.random.default_rng(0))
    assert d.frequencies_hz.size == 17 and d.frequencies_hz[0] == 4.0
    assert d.frequencies_hz[-1] == 8.0
    t = np.arange(0, 4, 0.0005)
    # w(t) = 0.2 Σ a_i sin(2π f_i t + φ_i) per axis (authors' tremor), checked term by term
    for x in (0.0, 0.37, 2.5):
        want = [0.2 * sum(d.amplitudes[k, i] * np.sin(2 * np.pi * d.frequencies_hz[i] * x
                                                      + d.phases[k, i]) for i in range(17))
                for k in range(2)]
        np.testing.assert_allclose(d(x), want, rtol=1e-12, atol=1e-15)
    assert np.all((d.amplitudes >= 0) & (d.amplitudes <= 1))
    assert np.all(np.abs(d.phases) <= np.pi) and np.ptp(d.phases) > 3.0
    # a 6 Hz sine of amplitude A has band RMS A/√2; a 1 Hz one is rejected
    x = np.stack([0.1 * np.sin(2 * np.pi * 6 * t), 0.3 * np.sin(2 * np.pi * 1 * t)], 1)
    assert band_rms(t, x, 1.0, 3.0) == pytest.approx(0.1 / np.sqrt(2), rel=0.03)


def test_shared_start_gives_the_runs_of_their_own(tmp_path, paper_params):
    """Every controller's run continued from the no-control run's state at the first tick
    after switch-on (``shared_start``, the default) equals its run from ``t = 0``, bit for
    bit: the JSON numbers and every trace. With the BMFLC reference (its filters observe
    from the start) and the noisy sensors + Kalman filter (their random draws come in the
    replayed ticks), at ``0 < c_a < 1`` (the ``kkt_update`` engine; tests/simulation/
    test_continued_run.py has every engine). A 0.5 s run at 1 kHz (switch-on at 0.1875 s):
    the claim is operation-for-operation equality, not its length. The NPZ and JSON only
    (``figure=False``): the claim is on the numbers and traces; the figure is drawn from the
    traces (the Fig. 13 fixture's PNG)."""
    def strip(x):
        if isinstance(x, dict):
            return {k: strip(v) for k, v in x.items() if "seconds" not in k and k != "files"}
        return [strip(v) for v in x] if isinstance(x, list) else x

    params = paper_params.with_overrides({"wrist.c_a": 0.37})
    docs = {}
    for shared in (False, True):
        out = tmp_path / str(shared)
        docs[shared] = tremor(params, duration=0.5, rate=1000.0, kalman=True,
                              controllers=("passive_pd", "active_mrac_bmflc"), seed=3,
                              out_dir=out, progress=False, shared_start=shared,
                              figure=False)
    assert strip(docs[True]) == strip(docs[False])
    assert docs[True]["files"]["png"] is None and not (tmp_path / "True" / "fig13.png").exists()
    assert docs[True]["controllers"]["active_mrac_bmflc"]["peak_torque_nm"] > 0.0
    with np.load(tmp_path / "False" / "fig13.npz") as a, \
            np.load(tmp_path / "True" / "fig13.npz") as b:
        assert sorted(a.files) == sorted(b.files)
        for k in a.files:
            np.testing.assert_array_equal(b[k], a[k], err_msg=k)


def test_kept_no_control_runs_give_the_numbers_of_a_fresh_run(paper_model):
    """``tremor(runs=...)``: the first call simulates the no-control run and keeps it; a call
    with the same inputs takes it from the dict (the same log object) and gives, bit for bit,
    the first call's numbers; the key tells apart runs with another tremor, setting, initial
    state, ``kalman`` or limits. 0.3 s runs at 1 kHz: the claim is equality, not its
    length."""
    def strip(x):
        if isinstance(x, dict):
            return {k: strip(v) for k, v in x.items() if "seconds" not in k}
        return [strip(v) for v in x] if isinstance(x, list) else x

    kw = dict(duration=0.3, rate=1000.0, progress=False)
    runs: dict = {}
    fresh = tremor(paper_model, controllers=("active_mrac",), runs=runs, **kw)
    assert len(runs) == 1
    (log, _, _), = runs.values()
    kept = tremor(paper_model, controllers=("active_mrac",), runs=runs, **kw)
    assert len(runs) == 1 and next(iter(runs.values()))[0] is log  # taken, not simulated
    assert strip(kept) == strip(fresh)
    assert fresh["controllers"]["active_mrac"]["tremor_rms_reduction_percent"] != 0.0
    # the key: another tremor, simulation setting, initial state or kalman is another run
    from tawex_pin.control.safety import SafetyLimits
    from tawex_pin.dynamics.reduction import initial_state
    from tawex_pin.scenarios.control_runs import _no_control_key
    from tawex_pin.simulation.simulator import SimulationConfig

    cfg = SimulationConfig(duration=0.3, rate=1000.0, hold_forearm=False)
    q0, v0 = initial_state(paper_model, np.zeros(2), hold_forearm=False)
    d0 = TremorDisturbance.draw(np.random.default_rng(0))
    lim = SafetyLimits(torque_limit=1.5)
    key = _no_control_key(paper_model, cfg, q0, v0, d0, False, lim)
    assert key == _no_control_key(paper_model, cfg, q0.copy(), v0.copy(),
                                  TremorDisturbance.draw(np.random.default_rng(0)), False, lim)
    v1 = v0.copy()
    v1[0] += 1e-12
    others = [_no_control_key(paper_model, cfg, q0, v0,
                              TremorDisturbance.draw(np.random.default_rng(1)), False, lim),
              _no_control_key(paper_model, SimulationConfig(duration=0.3, rate=2000.0,
                                                            hold_forearm=False),
                              q0, v0, d0, False, lim),
              _no_control_key(paper_model, cfg, q0, v1, d0, False, lim),
              _no_control_key(paper_model, cfg, q0, v0, d0, True, lim),
              _no_control_key(paper_model, cfg, q0, v0, d0, False, SafetyLimits(1.0))]
    assert len({key, *others}) == 6


def test_a_failing_continuation_reports_the_log_from_the_start(paper_model):
    """A controller that commands NaN after switch-on: the simulator's error carries the log
    from t = 0 (the shared rows, then the continued ones), as a run of its own would; a
    controller that commands anything before switch-on is not continued (None)."""
    from tawex_pin.dynamics.reduction import initial_state
    from tawex_pin.exceptions import SimulationError
    from tawex_pin.scenarios.control_runs import _continue_run
    from tawex_pin.simulation.simulator import SimulationConfig, Simulator

    sim = Simulator(paper_model, SimulationConfig(duration=0.1, rate=1000.0,
                                                  hold_forearm=False, progress=False))
    q0, v0 = initial_state(paper_model, np.zeros(2), hold_forearm=False)

    def w(t):
        return np.array([0.05 * np.sin(40 * t), 0.0])

    base = sim.run(q0, v0, controller=lambda t, m: np.zeros(2), w=w)
    k_on = 50  # a tick (every 5 steps at 1 kHz)

    for t_bad, rows in ((0.055, 55), (0.05, 50)):  # a later tick; the first tick, k_on
        def bad(t, m, t_bad=t_bad):
            return np.array([np.nan, 0.0]) if t >= t_bad - 1e-9 else np.zeros(2)

        with pytest.raises(SimulationError, match="controller output") as err:
            _continue_run(sim, base, k_on, 5, bad, None, w)
        log = err.value.log
        assert log.t[0] == 0.0 and log.t.size == rows  # the rows before the failing step
        np.testing.assert_array_equal(log.q, base.q[:rows])
    assert _continue_run(sim, base, k_on, 5, lambda t, m: np.full(2, 1e-3), None, w) is None
