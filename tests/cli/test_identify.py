"""``tawex identify``: synth → fit → evaluate, errors, study, and the hooks of the main CLI."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from tawex_pin.cli.main import main
from tawex_pin.identification.data import Recording, save_recording
from tawex_pin.identification.study import StudyConfig


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = main(["identify", *argv])
    out, err = capsys.readouterr()
    return code, out, err


def test_synth_fit_evaluate(tmp_path: Path, capsys) -> None:
    train, test, model = tmp_path / "train.csv", tmp_path / "test.npz", tmp_path / "m.json"
    assert run(capsys, "synth", "-o", str(train), "--seed", "3", "--noise", "filtered")[0] == 0
    assert run(capsys, "synth", "-o", str(test), "--seed", "4", "--wrist-from", str(train))[0] == 0
    code, out, _ = run(capsys, "fit", str(train), "-o", str(model), "--json")
    assert code == 0 and json.loads(out)["success"] is True
    code, out, _ = run(capsys, "evaluate", str(model), str(test), "--json",
                       "--jacobian-poses", "10")
    assert code == 0
    d = json.loads(out)
    assert d["rmse_d_w_dot"] < 0.01 and d["rmse_theta_y_dot"] < 0.05  # m/s, rad/s
    assert d["rmse_J_eps_u"] is not None and d["rmse_J_eps_u"] < 0.05
    assert d["n_jacobian_poses"] == 10 and d["theta_a_true_from"] == "columns"
    code, out, _ = run(capsys, "evaluate", str(model), str(test))
    assert code == 0 and "RMSE of theta_y_dot" in out


def test_errors_are_one_line_and_nonzero(tmp_path: Path, capsys) -> None:
    code, _, err = run(capsys, "fit", str(tmp_path / "none.csv"), "-o", str(tmp_path / "m.json"))
    assert code == 2 and err.count("\n") == 1 and "no such recording file" in err
    # a frozen wrist: error, no model written; --force writes it with a warning
    import numpy as np

    t = np.arange(400) * 0.005
    still = Recording(t=t, theta=np.zeros((400, 3)), d_w=np.full((400, 3), 0.05))
    data = save_recording(still, tmp_path / "still.csv")
    code, _, err = run(capsys, "fit", str(data), "-o", str(tmp_path / "m.json"))
    assert code == 2 and "no excitation" in err and not (tmp_path / "m.json").exists()
    code, _, err = run(capsys, "fit", str(data), "-o", str(tmp_path / "m.json"), "--force")
    assert code == 0 and "warning" in err and (tmp_path / "m.json").exists()
    code, _, err = run(capsys, "evaluate", str(tmp_path / "m.json"), str(data))
    assert code == 2 and "no velocity columns" in err
    assert main(["identify", "synth", "-o", "x.csv", "--c-a", "2"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--c-a: must lie in [0, 1], got 2" in err


def test_study_quick_json(tmp_path: Path, capsys, monkeypatch) -> None:
    """``study --quick --json`` and the reproduce step on a tiny study, in-process
    (``workers=1``: no process pool to start; the results do not depend on the worker count,
    tests/identification/test_study.py checks that with 2 workers)."""
    tiny = StudyConfig(n_wrists=2, n_test=1, n_retrain=1, jacobian_poses=0, duration=3.0,
                       workers=1)
    monkeypatch.setattr(StudyConfig, "quick", classmethod(lambda cls, **kw: tiny))
    code, out, _ = run(capsys, "study", "--quick", "--out", str(tmp_path / "s"), "--json",
                       "--no-plots")
    assert code == 0
    d = json.loads(out)
    assert set(d["summary"]) == {"noise_free", "noisy", "filtered"}
    assert (tmp_path / "s" / "study.json").is_file()
    # the reproduce step writes into <out>/identification
    from tawex_pin.description.params import load_preset
    from tawex_pin.scenarios.reproduce import _identification

    res = _identification(load_preset("paper"), tmp_path / "r", True)
    assert (tmp_path / "r" / "identification" / "study.json").is_file()
    for name in ("fig7.png", "fig8.png", "fig9.png"):  # run_study(plots=True) draws them all
        assert (tmp_path / "r" / "identification" / name).stat().st_size > 10_000
    assert res["findings"]["notes"]


def test_registered_in_the_main_cli(tmp_path: Path, capsys) -> None:
    from tawex_pin.cli.main import main

    code = main(["identify", "synth", "-o", str(tmp_path / "a.npz"), "--seed", "1",
                 "--duration", "2"])
    assert code == 0 and (tmp_path / "a.npz").is_file()
    assert "wrote" in capsys.readouterr().out
    code = main(["identify", "fit", str(tmp_path / "none.csv"), "-o", str(tmp_path / "m.json")])
    assert code != 0 and capsys.readouterr().err.startswith("tawex: error:")


def test_evaluate_refuses_nan_results_and_bad_arguments(tmp_path: Path, capsys,
                                                        monkeypatch) -> None:
    """No silent NaN: a model without finite estimates on the recording is an error."""
    import numpy as np

    from tawex_pin.identification.fit import FittedWristModel

    train, model = tmp_path / "train.npz", tmp_path / "m.json"
    assert run(capsys, "synth", "-o", str(train), "--seed", "5", "--duration", "4")[0] == 0
    assert run(capsys, "fit", str(train), "-o", str(model))[0] == 0
    code, _, err = run(capsys, "evaluate", str(model), str(train), "--jacobian-poses", "-3")
    assert code == 2 and "--jacobian-poses: -3 outside [0, 10000]" in err
    # the fitted constraint degenerate at some samples: J_F,Θ is NaN there
    real = FittedWristModel.J_F_theta

    def degenerate(self, theta):
        J = np.array(real(self, theta))
        J[..., :7, :] = np.nan
        return J

    monkeypatch.setattr(FittedWristModel, "J_F_theta", degenerate)
    code, out, err = run(capsys, "evaluate", str(model), str(train), "--json")
    assert code == 2 and out == "" and err.count("\n") == 1
    assert "no finite rmse_theta_y_dot (7 of 800 samples" in err
    # an output path that is a directory: one line, exit 2, nothing written
    monkeypatch.undo()
    code, _, err = run(capsys, "fit", str(train), "-o", str(tmp_path))
    assert code == 2 and "is a directory" in err and err.count("\n") == 1
