"""``tawex reproduce``: the explicit step list, parameters passed through, summary written."""

from __future__ import annotations

import json

import pytest

from tawex_pin.cli.main import main
from tawex_pin.scenarios import reproduce as rp


def test_steps_get_the_parameters_and_fixed_ones_are_announced(capsys, tmp_path, monkeypatch):
    seen: dict[str, object] = {}

    def step(name):
        def run(params, out, quick):
            seen[name] = params.name
            return {"quick": quick}
        return run

    monkeypatch.setattr(rp, "STEPS", (rp.Step("a", step("a")),
                                      rp.Step("b", step("b"), uses_params=False)))
    code = main(["reproduce", "--out", str(tmp_path), "--quick", "--set", "exo.d_y5=0.02"])
    err = capsys.readouterr().err
    assert code == 0 and seen == {"a": "paper+exo.d_y5=0.02", "b": "paper+exo.d_y5=0.02"}
    assert "b run on their own parameters" in err
    doc = json.loads((tmp_path / "summary.json").read_text())
    assert doc["steps"]["a"]["preset"] == "paper+exo.d_y5=0.02"
    assert doc["steps"]["b"]["preset"] == "own"
    assert doc["failed"] == []


def test_a_failing_step_is_recorded_and_the_exit_code_is_1(capsys, tmp_path, monkeypatch):
    from tawex_pin.exceptions import TawexError

    def bad(params, out, quick):
        raise TawexError("boom")

    monkeypatch.setattr(rp, "STEPS", (rp.Step("bad", bad),))
    (tmp_path / "summary.json").write_text('{"stale": true}')
    assert main(["reproduce", "--out", str(tmp_path)]) == 1
    doc = json.loads((tmp_path / "summary.json").read_text())
    assert doc["failed"] == ["bad"] and doc["steps"]["bad"]["result"]["error"] == "boom"


def test_control_step_collects_both_scenarios(monkeypatch, tmp_path, paper_params):
    import tawex_pin.scenarios.control_runs as cr

    calls = {}

    def fake(name, keys):
        def run(model, **kw):
            calls[name] = {"model": model, **kw}
            return {"controllers": {"c": dict.fromkeys(keys, 1.0)}, "findings": {"ok": True},
                    "files": {}, "duration_s": 1.0}
        return run

    monkeypatch.setattr(cr, "augmentation", fake("aug", ["tracking_rmse_rad"]))
    monkeypatch.setattr(cr, "tremor", fake("trem", ["tremor_rms_reduction_percent",
                                                    "peak_torque_nm"]))
    out = rp._control(paper_params, tmp_path, True)
    assert calls["aug"] == {"model": paper_params, "quick": True, "out_dir": tmp_path}
    assert calls["trem"] == {"model": paper_params, "quick": True, "out_dir": tmp_path}
    assert out["augmentation"]["controllers"]["c"]["tracking_rmse_rad"] == 1.0
    assert out["tremor"]["controllers"]["c"]["tremor_rms_reduction_percent"] == 1.0
    assert out["tremor"]["controllers"]["c"]["peak_torque_nm"] == 1.0


def test_dynamics_step_uses_the_given_parameters(tmp_path, monkeypatch: pytest.MonkeyPatch,
                                                 paper_params) -> None:
    from tawex_pin import scenarios
    from tawex_pin.simulation import mujoco_twin

    seen = []
    for name in ("passive", "tracking"):
        monkeypatch.setitem(scenarios.SCENARIOS, name,
                            lambda model, *a, _n=name, **k: seen.append((_n, model.params.name))
                            or {})
    monkeypatch.setattr(mujoco_twin, "validate", lambda model, *a, **k: {"c_a": 0.0})
    custom = paper_params.with_overrides({"dynamics.damping_exo": 0.1})
    rp._dynamics(custom, tmp_path, True)
    assert seen == [("passive", custom.name), ("tracking", custom.name)]


def test_dynamics_step(tmp_path, paper_params) -> None:
    doc = rp._dynamics(paper_params, tmp_path, True)
    assert doc["passive"]["max_closure_residual"] < 1e-9
    assert (tmp_path / "dynamics" / "dynamics.json").is_file()
    assert (tmp_path / "dynamics" / "tracking.png").is_file()
    if "skipped" not in doc["validate"]:
        assert doc["validate"]["max_theta_a_deviation_rad"] < 1e-3
