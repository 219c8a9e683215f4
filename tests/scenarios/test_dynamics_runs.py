"""The dynamics scenarios, their registry, the CLI and the reproduce step."""

from __future__ import annotations

import json

import pytest

from tawex_pin.cli.main import main
from tawex_pin.model import TawexModel
from tawex_pin.scenarios import SCENARIOS
from tawex_pin.scenarios.dynamics_runs import passive, tracking


def test_registry() -> None:
    assert SCENARIOS["passive"] is passive and SCENARIOS["tracking"] is tracking


def test_passive_scenario_outputs(paper_model: TawexModel, tmp_path) -> None:
    s = passive(paper_model, duration=0.5, out_dir=tmp_path)
    for key in ("max_closure_residual", "energy_drift_relative", "simulated_seconds",
                "seconds"):
        assert key in s
    assert s["simulated_seconds"] == pytest.approx(0.5)
    assert s["max_closure_residual"] < 1e-9 and s["energy_drift_relative"] < 1e-6
    for kind in ("npz", "csv", "png", "json"):
        assert (tmp_path / f"passive.{kind}").is_file()


def test_tracking_scenario(paper_model: TawexModel) -> None:
    """Reference feedforward: tracks within a few degrees from a 2 deg offset. Eq. 21 on the
    state (exact feedback linearisation): the error decays from its initial value."""
    import math

    s = tracking(paper_model, duration=0.5)
    assert s["max_tracking_error_rad"] < 0.1 and s["max_closure_residual"] < 1e-9
    # damped and driven: no conservation measure, the net energy change instead
    assert "energy_drift_relative" not in s and s["conservative"] is False
    assert "energy_change_J" in s
    s = tracking(paper_model, duration=0.3, feedforward="state")
    e0 = math.hypot(*(math.radians(x) for x in (2.0, -2.0)))
    assert s["max_tracking_error_rad"] <= e0 + 1e-6
    assert s["final_tracking_error_rad"] < 0.9 * e0


def test_cli_simulate_json(capsys: pytest.CaptureFixture[str], tmp_path) -> None:
    assert main(["simulate", "passive", "--duration", "0.2", "--rate", "1000", "--json",
                 "--out", str(tmp_path)]) == 0
    doc = json.loads(capsys.readouterr().out)
    for key in ("max_closure_residual", "energy_drift_relative", "simulated_seconds",
                "seconds"):
        assert key in doc
    assert doc["simulated_seconds"] == pytest.approx(0.2)
    assert main(["simulate", "tracking", "--duration", "0.1", "--set", "wrist.c_a=0.5"]) == 0
    assert "max_tracking_error_rad" in capsys.readouterr().out


def test_cli_validate_json(capsys: pytest.CaptureFixture[str], tmp_path) -> None:
    pytest.importorskip("mujoco")
    assert main(["validate", "--json", "--duration", "0.1", "--out", str(tmp_path)]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["duration_s"] == pytest.approx(0.1)
    assert doc["max_theta_a_deviation_rad"] < 1e-3
    assert {"integrator", "solver", "solref", "solimp", "timestep"} <= set(doc["mujoco"])
    assert (tmp_path / "validate.png").is_file() and (tmp_path / "validate.json").is_file()
    assert doc["files"]["png"] == str(tmp_path / "validate.png")  # drawn by default


def test_cli_validate_writes_nothing_by_default(capsys: pytest.CaptureFixture[str], tmp_path,
                                               monkeypatch: pytest.MonkeyPatch) -> None:
    """``--json`` prints; files only with --out (a custom --set must not overwrite results/)."""
    pytest.importorskip("mujoco")
    monkeypatch.chdir(tmp_path)
    assert main(["validate", "--json", "--duration", "0.05", "--set", "wrist.c_a=0.5"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["c_a"] == 0.5 and "files" not in doc
    assert list(tmp_path.iterdir()) == []


def test_options_a_scenario_does_not_take_are_refused(monkeypatch: pytest.MonkeyPatch
                                                      ) -> None:
    from tawex_pin.cli.simulate import _run_scenario
    from tawex_pin.exceptions import TawexError

    monkeypatch.setitem(SCENARIOS, "fixed_rate", lambda model, duration=1.0, out_dir=None: {
        "duration": duration})
    assert _run_scenario("fixed_rate", None, 2.0, None, None) == {"duration": 2.0}
    with pytest.raises(TawexError, match="no --rate"):
        _run_scenario("fixed_rate", None, 2.0, 500.0, None)
