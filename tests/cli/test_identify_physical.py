"""``tawex identify``: --model physical|auto, evaluate of both kinds, synth --drift, online."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from tawex_pin.cli import main
from tawex_pin.fileio import load_npz
from tawex_pin.identification.data import load_recording


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = main(["identify", *argv])
    out, err = capsys.readouterr()
    return code, out, err


def test_physical_and_auto_fits_evaluate(tmp_path: Path, capsys) -> None:
    train, test = tmp_path / "train.npz", tmp_path / "test.npz"
    assert run(capsys, "synth", "-o", str(train), "--seed", "3", "--noise", "filtered",
               "--duration", "3.5")[0] == 0
    assert run(capsys, "synth", "-o", str(test), "--seed", "4", "--wrist-from", str(train),
               "--duration", "3")[0] == 0
    phys = tmp_path / "phys.json"
    code, out, _ = run(capsys, "fit", str(train), "-o", str(phys), "--model", "physical",
                       "--json")
    d = json.loads(out)
    assert code == 0 and d["model"] == "physical" and d["success"] is True
    assert json.loads(phys.read_text())["model"] == "physical"
    code, out, _ = run(capsys, "evaluate", str(phys), str(test), "--json",
                       "--jacobian-poses", "8")
    ev = json.loads(out)
    assert code == 0 and ev["model"] == "physical"
    assert ev["rmse_J_eps_u"] < 0.02 and ev["n_jacobian_poses"] == 8
    auto = tmp_path / "auto.json"
    code, out, _ = run(capsys, "fit", str(train), "-o", str(auto), "--model", "auto",
                       "--cv-folds", "2", "--json")
    d = json.loads(out)
    assert code == 0 and d["model_choice"]["requested"] == "auto"
    assert d["model"] == d["model_choice"]["choice"]
    saved = json.loads(auto.read_text())
    assert saved["meta"]["model_choice"]["reason"].startswith("2-fold cross-validation")


def test_synth_drift_and_online(tmp_path: Path, capsys) -> None:
    rec = tmp_path / "drift.npz"
    code, out, _ = run(capsys, "synth", "-o", str(rec), "--drift", "--duration", "8",
                       "--seed", "2", "--noise", "filtered", "--drift-window", "2", "6")
    assert code == 0 and "drifting from 2 s to 6 s" in out
    r = load_recording(rec)
    assert r.meta["drift"]["t_start"] == 2.0 and r.meta["drift"]["delta_c_a"] == 0.1
    out_dir = tmp_path / "online"
    code, out, _ = run(capsys, "online", str(rec), "--out", str(out_dir), "--json")
    s = json.loads(out)
    assert code == 0 and s["n_updates"] > 0 and s["n_rejected"] == 0
    assert (out_dir / "online.png").stat().st_size > 10_000
    arrays, fields = load_npz(out_dir / "online_trace.npz", "online trace",
                              ("t", "params", "state", "true_params"), ("summary",))
    assert arrays["params"].shape[1] == 19 and np.all(np.isfinite(arrays["params"]))
    assert arrays["true_params"].shape == arrays["params"].shape
    assert fields["summary"]["n_updates"] == s["n_updates"]


def test_bad_drift_is_refused_before_writing(tmp_path: Path, capsys) -> None:
    out = tmp_path / "x.npz"
    code, _, err = run(capsys, "synth", "-o", str(out), "--drift", "--drift-window", "5", "1")
    assert code == 2 and err.count("\n") == 1 and "drift.t_end" in err and not out.exists()
    code, _, err = run(capsys, "synth", "-o", str(out), "--drift", "--c-a", "0.95")
    assert code == 2 and "leaves [0, 1]" in err and not out.exists()
