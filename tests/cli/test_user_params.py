"""Issue 10: what the user sets is what runs.

One test per command that used to replace a user value: the parameters recorded in the
command's output are compared with those given. Also: presets written by ``tawex params
--save`` load back everywhere, YAML takes the ``--set`` short names, ``tawex urdf`` without
``-o`` leaves the shipped files alone, and an interrupted ``reproduce`` leaves no summary.
"""

from __future__ import annotations

import dataclasses
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from tawex_pin.cli.main import main
from tawex_pin.description.params import load_preset

ROOT = Path(__file__).resolve().parents[2]


def run(capsys, *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out = capsys.readouterr()
    return code, out.out, out.err


@pytest.mark.slow
def test_simulate_augmentation_runs_the_users_c_a(capsys, tmp_path: Path) -> None:
    """It used to reset ``wrist.c_a`` to 0."""
    code, out, err = run(capsys, "simulate", "augmentation", "--duration", "0.5", "--rate",
                         "1000", "--set", "wrist.c_a=0.4", "--seed", "2", "--json", "--out",
                         str(tmp_path))
    assert code == 0, err
    d = json.loads(out)
    assert d["c_a"] == 0.4 and d["wrist"]["c_a"] == 0.4 and d["seed"] == 2
    assert d["preset"] == "paper+wrist.c_a=0.4"
    on_disk = json.loads((tmp_path / "fig12.json").read_text())
    assert on_disk["c_a"] == 0.4 and on_disk["wrist"]["c_a"] == 0.4
    # with --out the figure is drawn by default (tests/scenarios/test_control_runs.py draws
    # its own from the NPZ)
    assert on_disk["files"]["png"] == str(tmp_path / "fig12.png")
    assert (tmp_path / "fig12.png").stat().st_size > 10_000


@pytest.mark.slow
def test_simulate_tremor_runs_the_users_c_a_and_says_which_seed(capsys) -> None:
    """It used to draw ``c_a`` from a fixed seed; now the parameters' value, or
    ``--random-c-a`` (the authors' draw, from ``--seed``, recorded as such)."""
    code, out, err = run(capsys, "simulate", "tremor", "--duration", "0.3", "--rate", "1000",
                         "--set", "wrist.c_a=0.4", "--json")
    assert code == 0, err
    d = json.loads(out)
    assert d["c_a"] == 0.4 and d["wrist"]["c_a"] == 0.4 and d["c_a_source"] == "parameters"
    assert "seed 0 for the identification recording and the tremor (set with --seed)" in err
    code, out, err = run(capsys, "simulate", "tremor", "--duration", "0.3", "--rate", "1000",
                         "--random-c-a", "--seed", "7", "--json")
    assert code == 0, err
    d = json.loads(out)
    assert d["c_a"] == float(np.random.default_rng(7).uniform()) and d["seed"] == 7
    assert d["c_a_source"] == "random (seed)" and "note" not in err


def test_identify_synth_holds_the_wrist_fields_set(capsys, tmp_path: Path) -> None:
    """``identify synth`` used to ignore --preset/--set: the random wrist now holds the fields
    given and is drawn around the preset's wrist; --exact-wrist renders the preset as is."""
    from tawex_pin.identification.data import load_recording

    rec_path = tmp_path / "r.npz"
    code, _, err = run(capsys, "identify", "synth", "-o", str(rec_path), "--seed", "3",
                       "--duration", "2", "--set", "wrist.c_a=0.3", "--set",
                       "wrist.d_S1=[-0.01,0.08,-0.04]")
    assert code == 0, err
    w = load_recording(rec_path).wrist()
    assert w is not None and w.c_a == 0.3
    np.testing.assert_array_equal(w.d_S1, [-0.01, 0.08, -0.04])
    assert not np.allclose(w.d_S3, load_preset("paper").wrist.d_S3)  # still drawn
    assert "held as set: c_a, d_S1" in err
    exact = tmp_path / "e.npz"
    code, _, err = run(capsys, "identify", "synth", "-o", str(exact), "--duration", "2",
                       "--exact-wrist", "--set", "wrist.c_a=0.6")
    assert code == 0 and "seed 0" in err
    w = load_recording(exact).wrist()
    given = load_preset("paper", {"wrist.c_a": 0.6}).wrist
    assert w is not None and w.c_a == 0.6
    for f in ("d_S1", "d_S2", "d_S3", "R_S1", "R_S2", "R_S3"):
        np.testing.assert_array_equal(getattr(w, f), getattr(given, f))


def test_identify_study_runs_on_the_users_params(capsys, tmp_path: Path, monkeypatch) -> None:
    """``identify study`` used to run on the paper preset whatever was given."""
    from tawex_pin.identification.study import StudyConfig

    tiny = StudyConfig(n_wrists=2, n_test=1, n_retrain=1, jacobian_poses=2, duration=3.0)
    monkeypatch.setattr(StudyConfig, "quick",
                        classmethod(lambda cls, **kw: dataclasses.replace(tiny, **kw)))
    out_dir = tmp_path / "s"
    code, _, err = run(capsys, "identify", "study", "--quick", "--no-plots", "--workers", "1",
                       "--out", str(out_dir), "--set", "wrist.c_a=0.25", "--set",
                       "exo.d_y5=0.025")
    assert code == 0, err
    doc = json.loads((out_dir / "study.json").read_text())
    cfg = doc["config"]
    assert cfg["params"]["name"] == "paper+wrist.c_a=0.25,exo.d_y5=0.025"
    assert cfg["params"]["exo"]["d_5"] == [0.0, 0.025, 0.0] and cfg["held"] == ["c_a"]
    assert [r["c_a"] for r in doc["per_wrist"]] == [0.25, 0.25]


def test_reproduce_runs_every_step_on_the_users_params() -> None:
    from tawex_pin.scenarios.reproduce import STEPS

    assert all(s.uses_params for s in STEPS), [s.name for s in STEPS if not s.uses_params]


def test_params_save_loads_back_in_every_command(capsys, tmp_path: Path) -> None:
    saved = tmp_path / "mine.yaml"
    sets = ["--preset", "authors-code", "--set", "wrist.c_a=0.3", "--set", "exo.d_y5=0.02"]
    code, out, _ = run(capsys, "params", *sets, "--save", str(saved))
    assert code == 0 and str(saved) in out
    a, b = load_preset(saved), load_preset("authors-code", {"wrist.c_a": 0.3,
                                                           "exo.d_y5": 0.02})
    assert a.to_dict() == b.to_dict()
    code, out_file, _ = run(capsys, "jacobian", "--rud", "10", "--fe", "-20", "--json",
                            "--preset", str(saved))
    code2, out_set, _ = run(capsys, "jacobian", "--rud", "10", "--fe", "-20", "--json", *sets)
    assert code == code2 == 0
    ja, jb = json.loads(out_file), json.loads(out_set)
    assert ja["J_eps_u"] == jb["J_eps_u"] and ja["theta_e"] == jb["theta_e"]
    # printed YAML is the same document
    code, text, _ = run(capsys, "params", *sets)
    assert code == 0 and text == saved.read_text()


def test_yaml_takes_the_short_names_of_set(tmp_path: Path) -> None:
    p = tmp_path / "short.yaml"
    p.write_text("name: short\nwrist.c_a: 0.45\nexo:\n  d_y5: 0.025\n  d_6[2]: -0.004\n")
    a = load_preset(p)
    b = load_preset("paper", {"wrist.c_a": 0.45, "exo.d_y5": 0.025, "exo.d_6[2]": -0.004})
    assert a.name == "short" and a.wrist.c_a == 0.45
    np.testing.assert_array_equal(a.exo.d_5, b.exo.d_5)
    np.testing.assert_array_equal(a.exo.d_6, b.exo.d_6)


def test_urdf_without_out_never_touches_the_shipped_files(capsys, tmp_path: Path,
                                                          monkeypatch) -> None:
    from tawex_pin.description import urdf

    shipped = urdf.generated_dir()
    stamp = {p.name: p.stat().st_mtime_ns for p in shipped.iterdir()}
    monkeypatch.chdir(tmp_path)
    code, out, err = run(capsys, "urdf", "--set", "exo.d_y5=0.02")
    assert code == 0 and "writing to ./urdf_out" in err
    assert {p.name: p.stat().st_mtime_ns for p in shipped.iterdir()} == stamp
    written = sorted(p.name for p in (tmp_path / "urdf_out").iterdir())
    assert written and all(line.startswith("urdf_out") for line in out.splitlines())


def test_interrupted_reproduce_leaves_no_summary(tmp_path: Path) -> None:
    """SIGINT during a step: exit 130, and no summary.json (a stale one is removed first)."""
    out = tmp_path / "res"
    out.mkdir()
    (out / "summary.json").write_text('{"failed": [], "stale": true}')
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    p = subprocess.Popen([sys.executable, "-m", "tawex_pin", "reproduce", "--quick", "--out",
                          str(out)], cwd=tmp_path, env=env, stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True,
                         # a harness started in the background ignores SIGINT, and its
                         # children inherit that: give the child the default disposition
                         preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    try:
        t0 = time.perf_counter()
        assert p.stdout is not None
        for line in p.stdout:  # wait until the second step has started
            if line.startswith("[reproduce] fig5 ..."):
                break
            assert time.perf_counter() - t0 < 60
        p.send_signal(signal.SIGINT)
        _, err = p.communicate(timeout=60)
    finally:
        if p.poll() is None:
            p.kill()
    assert p.returncode == 130 and "interrupted" in err
    assert not (out / "summary.json").exists()
