"""``tawex export`` and ``--wrist FILE`` (issue 14, items 1 and 3): files, one-line errors,
exit 2, nothing half-written; the fitted wrist replaces the preset's."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest

from tawex_pin.cli import main
from tawex_pin.description import Params, load_preset
from tawex_pin.description.urdf import (
    generated_dir,
)
from tawex_pin.model import build_model_from_urdf

mujoco = pytest.importorskip("mujoco")

GENERATED = generated_dir()


def test_cli_export_formats(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    for fmt in ("urdf", "mjcf", "preset"):
        assert main(["export", "--format", fmt, "-o", str(tmp_path), "--set",
                     "wrist.c_a=0.25"]) == 0
    out = capsys.readouterr().out.split()
    names = sorted(Path(p).name for p in out)
    assert names == sorted(["tawex_exo.urdf", "tawex_forearm.urdf", "tawex_assembly.urdf",
                            "tawex_assembly.closures.yaml", "tawex.params.yaml",
                            "tawex_assembly.xml", "tawex_preset.yaml"])
    back = load_preset(tmp_path / "tawex_preset.yaml")
    assert back.wrist.c_a == 0.25
    tm = build_model_from_urdf(tmp_path / "tawex_assembly.urdf", back)
    assert np.allclose(tm.S, back.wrist.coupling)
    m = mujoco.MjModel.from_xml_path(str(tmp_path / "tawex_assembly.xml"))
    assert m.nkey == 1 and sorted(p.name for p in tmp_path.iterdir()) == names  # no leftovers


@pytest.mark.parametrize("argv,msg", [
    (["--format", "mjcf", "--set", "wrist.c_a=2"], "wrist.c_a"),
    (["--format", "urdf", "--set", "nope"], "KEY=VALUE"),
    (["--format", "preset", "--rate", "500"], "--rate"),
    (["--format", "mjcf", "--preset", "no-such-preset"], "not found"),
    (["--format", "urdf", "--wrist", "missing.json"], "no such file"),
])
def test_cli_bad_inputs_exit_2_nothing_written(argv: list[str], msg: str, tmp_path: Path,
                                               capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "out"
    assert main(["export", *argv, "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert msg in err and err.count("\n") == 1 and err.startswith("tawex: error:")
    assert not out.exists()


def test_cli_out_is_a_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    f = tmp_path / "file"
    f.write_text("keep")
    assert main(["export", "--format", "mjcf", "-o", str(f)]) == 2
    assert "not a directory" in capsys.readouterr().err and f.read_text() == "keep"


# --------------------------------------------------------------------------------------------
# --wrist FILE
# --------------------------------------------------------------------------------------------


def _physical_file(path: Path, wrist: object) -> Path:
    """A physical fitted-wrist file in the layout of ``PhysicalWristModel.to_dict``."""
    from tawex_pin.identification.data import wrist_to_dict
    from tawex_pin.identification.fit import MODEL_FORMAT, MODEL_VERSION

    path.write_text(json.dumps({"format": MODEL_FORMAT, "version": MODEL_VERSION,
                                "model": "physical", "wrist": wrist_to_dict(wrist),  # type: ignore[arg-type]
                                "fit": None, "success": True, "verdict": "ok", "meta": {}}))
    return path


def test_wrist_file_replaces_the_wrist(paper_params: Params, tmp_path: Path,
                                       capsys: pytest.CaptureFixture[str]) -> None:
    """--wrist FILE: the preset's wrist becomes the file's (jacobian and export agree with the
    Python API on the same WristParams, and differ from the preset's)."""
    from tawex_pin.cli.common import WRIST_MODEL_FORMAT
    from tawex_pin.identification.fit import MODEL_FORMAT
    from tawex_pin.kinematics import point_analysis

    assert WRIST_MODEL_FORMAT == MODEL_FORMAT
    wrist = dataclasses.replace(paper_params.wrist, c_a=0.2,
                                d_S1=np.array([-0.005, 0.068, -0.043]),
                                d_S3=np.array([0.002, 0.060, 0.027]))
    f = _physical_file(tmp_path / "w.json", wrist)
    assert main(["jacobian", "--rud", "10", "--fe", "-20", "--json", "--wrist", str(f)]) == 0
    got = np.array(json.loads(capsys.readouterr().out)["J_eps_u"])
    want = point_analysis(dataclasses.replace(paper_params, wrist=wrist),
                          np.radians([10.0, -20.0])).J_eps_u
    base = point_analysis(paper_params, np.radians([10.0, -20.0])).J_eps_u
    assert np.max(np.abs(got - want)) < 1e-12 and np.max(np.abs(got - base)) > 1e-3
    assert main(["export", "--format", "preset", "-o", str(tmp_path), "--wrist", str(f)]) == 0
    back = load_preset(tmp_path / "tawex_preset.yaml")
    assert back.wrist.c_a == 0.2 and np.array_equal(back.wrist.d_S1, wrist.d_S1)
    assert back.name == "paper+wrist=w.json"
    # --set wrist.* applies to the fitted wrist (never silently overwritten by it)
    assert main(["export", "--format", "preset", "-o", str(tmp_path), "--wrist", str(f),
                 "--set", "wrist.c_a=0.6"]) == 0
    back = load_preset(tmp_path / "tawex_preset.yaml")
    assert back.wrist.c_a == 0.6 and np.array_equal(back.wrist.d_S3, wrist.d_S3)


def test_wrist_file_regression_model_is_refused(tmp_path: Path,
                                                capsys: pytest.CaptureFixture[str]) -> None:
    """A regression fit (identify fit output) has no WristParams: one line, exit 2."""
    train, model = tmp_path / "train.csv", tmp_path / "m.json"
    assert main(["identify", "synth", "-o", str(train), "--seed", "3"]) == 0
    assert main(["identify", "fit", str(train), "-o", str(model)]) == 0
    capsys.readouterr()
    out = tmp_path / "out"
    assert main(["export", "--format", "urdf", "-o", str(out), "--wrist", str(model)]) == 2
    err = capsys.readouterr().err
    assert "regression wrist model" in err and "tawex export needs a WristParams" in err
    assert err.count("\n") == 1 and not out.exists()
    bad = tmp_path / "bad.json"
    bad.write_text('{"format": "something else"}')
    assert main(["jacobian", "--rud", "0", "--fe", "0", "--wrist", str(bad)]) == 2
    assert "not a fitted wrist file" in capsys.readouterr().err
    _physical_file(bad, load_preset("paper").wrist)
    doc = json.loads(bad.read_text())
    doc["wrist"]["c_a"] = 3.0
    bad.write_text(json.dumps(doc))
    assert main(["jacobian", "--rud", "0", "--fe", "0", "--wrist", str(bad)]) == 2
    assert "c_a" in capsys.readouterr().err


def test_identify_evaluate_refuses_wrist(tmp_path: Path, capsys: pytest.CaptureFixture[str]
                                         ) -> None:
    """identify evaluate compares with the recording's own wrist: --wrist would be ignored."""
    f = _physical_file(tmp_path / "w.json", load_preset("paper").wrist)
    assert main(["identify", "evaluate", str(f), str(f), "--wrist", str(f)]) == 2
    assert "--wrist does not apply" in capsys.readouterr().err
