"""MuJoCo cross-validation (Fig. 10-11): same model, same inputs, two engines."""

from __future__ import annotations

import json
import sys

import numpy as np
import pytest
from helpers.dynamics_fixtures import random_closed_state

from tawex_pin.exceptions import DependencyError
from tawex_pin.model import TawexModel
from tawex_pin.simulation.mujoco_twin import (
    MujocoSettings,
    ValidationResult,
    build_mujoco,
    compare_tracking,
    import_mujoco,
    mass_matrix_check,
    plot_comparison,
    validate,
)

mujoco = pytest.importorskip("mujoco")


def test_mujoco_twin_matches_model(coupled_model: TawexModel, rng: np.random.Generator) -> None:
    """Same inertia and gravity forces; the welds and couplings close at a closed state."""
    tm = coupled_model
    asm = build_mujoco(tm, 5e-4)
    assert asm.model.nv == tm.model.nv and asm.model.nq == tm.model.nq
    assert asm.tiny_bodies == ["wrist_rz1_link", "wrist_rz2_link"]
    q, v = random_closed_state(tm, rng, True, floating_base=False)
    chk = mass_matrix_check(asm, q)
    assert chk["mass_matrix_max_abs"] < 1e-12 and chk["gravity_max_abs"] < 1e-12
    asm.set_state(q, v)
    d = asm.data
    assert np.max(np.abs(d.efc_pos[:d.nefc])) < 1e-10
    assert np.max(np.abs(d.efc_vel[:d.nefc])) < 1e-10
    q2, v2 = asm.get_state()
    assert np.allclose(q2, q, atol=1e-14) and np.allclose(v2, v, atol=1e-14)


@pytest.mark.parametrize("hold", [True, False], ids=["held", "floating"])
def test_state_and_force_maps_equal_the_joint_by_joint_route(
        coupled_model: TawexModel, rng: np.random.Generator, hold: bool) -> None:
    """The index-array maps of every step are bitwise the joint-by-joint loop, free joints
    (forearm and exoskeleton bases, rotated quaternions and velocities) included."""
    asm = build_mujoco(coupled_model, 5e-4, hold_forearm=hold)
    assert len(asm._free) == 2
    for _ in range(3):
        q, v = random_closed_state(coupled_model, rng, hold, floating_base=not hold)
        asm.set_state(q, v)
        asm.data.qvel[:] += rng.normal(size=asm.model.nv)  # every velocity entry moves
        for a, b in zip(asm.get_state(), asm.get_state_by_joint(), strict=True):
            assert np.array_equal(a, b)
        tau = rng.normal(size=20)
        assert np.array_equal(asm.generalized_force(tau), asm.generalized_force_by_joint(tau))


def test_theta_a_agrees_over_5s(paper_model: TawexModel) -> None:
    """The issue's check: Pinocchio and MuJoCo θ_a within 1e-3 rad over 5 s (c_a = 0)."""
    res = compare_tracking(paper_model, duration=5.0, measure_tiny_bodies=False)
    s = res.summary
    assert s["max_theta_a_deviation_rad"] < 1e-3
    assert s["duration_s"] == 5.0 and res.t[-1] == pytest.approx(5.0)
    assert s["mujoco"]["integrator"] == "RK4" and s["mujoco"]["solref"] == [1e-3, 1.0]
    assert s["pinocchio"]["max_closure_residual_m"] < 1e-9
    assert s["max_tracking_error_rad"] < 0.1  # it tracks (2 deg initial offset)


def test_coupled_wrist_and_tiny_bodies(paper_params) -> None:
    """Interior c_a (KKT path, joint-equality coupling in MuJoCo); MuJoCo's tiny bodies change
    θ_a by far less than the tolerance."""
    from tawex_pin.model import build_model

    tm = build_model(paper_params.with_overrides({"wrist.c_a": 0.37}))
    res = compare_tracking(tm, duration=1.0, route="full")
    s = res.summary
    assert s["pinocchio"]["method"] == "kkt" and s["pinocchio"]["route"] == "full"
    assert s["max_theta_a_deviation_rad"] < 1e-3
    assert s["tiny_body_effect_rad"] < 1e-9


def test_held_route_agrees_with_mujoco_like_the_full_route(coupled_model: TawexModel) -> None:
    """The held route (both bases locked, one closure) against MuJoCo: the same deviation as
    the full route, to 1e-9 rad, for every c_a (the two routes differ by round-off). Both
    against the one MuJoCo run (the full-route call reuses the held call's, ``mujoco=``: the
    MuJoCo side does not depend on Pinocchio's route)."""
    dev = {}
    held = None
    for route in ("held", "full"):
        res = compare_tracking(coupled_model, duration=0.5, measure_tiny_bodies=False,
                               route=route, mujoco=held)
        assert res.summary["pinocchio"]["route"] == route
        dev[route] = res.summary["max_theta_a_deviation_rad"]
        held = res if held is None else held
    assert res.summary["seconds"]["mujoco"] == 0.0 and res.theta_a_mj is not held.theta_a_mj
    np.testing.assert_array_equal(res.theta_a_mj, held.theta_a_mj)
    assert dev["held"] < 1e-3
    assert abs(dev["held"] - dev["full"]) < 1e-9


def test_reused_mujoco_run_is_the_one_a_new_run_gives(paper_model: TawexModel,
                                                      tmp_path) -> None:
    """``compare_tracking(mujoco=...)``: with the same inputs the reused MuJoCo arrays and
    summary are bit for bit a new run's (also from a saved result); with other inputs
    (duration, offset, settings, model) the call is refused before anything runs."""
    from tawex_pin.exceptions import SimulationError

    kw = dict(duration=0.05, measure_tiny_bodies=False)
    a = compare_tracking(paper_model, **kw)
    a.save_npz(tmp_path / "a.npz")
    b = compare_tracking(paper_model, route="full", **kw)
    c = compare_tracking(paper_model, route="full",
                         mujoco=ValidationResult.load_npz(tmp_path / "a.npz"), **kw)
    for name in ("theta_a_mj", "theta_e_mj", "u_a_mj", "theta_a_pin", "u_a_pin"):
        assert getattr(c, name).tobytes() == getattr(b, name).tobytes(), name
    strip = {k: v for k, v in b.summary.items() if k != "seconds"}
    assert {k: v for k, v in c.summary.items() if k != "seconds"} == strip
    for bad in (dict(duration=0.1), dict(initial_offset=(0.0, 0.0)),
                dict(settings=MujocoSettings(iterations=50))):
        with pytest.raises(SimulationError, match="mujoco: the result was made with other"):
            compare_tracking(paper_model, **{**kw, **bad}, mujoco=a)
    from tawex_pin.model import build_model

    other = build_model(paper_model.params.with_overrides({"wrist.c_a": 0.37}))
    with pytest.raises(SimulationError, match="model_fingerprint"):
        compare_tracking(other, **kw, mujoco=a)


def test_outputs_and_round_trip(paper_model: TawexModel, tmp_path) -> None:
    """The files, and the figure drawn once, from the saved NPZ (``figure=False``; the
    default writes it with the same :func:`plot_comparison`:
    tests/scenarios/test_dynamics_runs.py::test_cli_validate_json)."""
    s = validate(paper_model, tmp_path, duration=0.2, figure=False)
    for kind in ("json", "npz"):
        assert (tmp_path / f"validate.{kind}").is_file()
    assert s["files"]["png"] is None and not (tmp_path / "validate.png").exists()
    doc = json.loads((tmp_path / "validate.json").read_text())
    assert doc["max_theta_a_deviation_rad"] == pytest.approx(s["max_theta_a_deviation_rad"])
    back = ValidationResult.load_npz(tmp_path / "validate.npz")
    assert back.theta_a_mj.shape == (401, 2)
    assert plot_comparison(back, tmp_path / "validate.png").stat().st_size > 10_000


def test_missing_mujoco_gives_install_hint(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "mujoco", None)
    with pytest.raises(DependencyError, match=r"pip install tawex-pin\[validate\]"):
        import_mujoco()


def test_settings_description() -> None:
    d = MujocoSettings().as_dict(5e-4)
    assert d["solref"] == [1e-3, 1.0] and d["timestep"] == 5e-4 and d["solver"] == "NEWTON"


def test_bad_arguments_and_files(paper_model: TawexModel, tmp_path) -> None:
    """A bad rate is refused before MuJoCo is built; a bad file is a DataError."""
    from tawex_pin.exceptions import DataError, SimulationError

    for rate in (0.0, float("nan")):
        with pytest.raises(SimulationError, match="rate"):
            compare_tracking(paper_model, duration=0.1, rate=rate)
    (tmp_path / "junk.npz").write_text("nope")
    with pytest.raises(DataError, match="validation result"):
        ValidationResult.load_npz(tmp_path / "junk.npz")
