"""``tawex design evaluate|optimise`` end to end, and best.yaml through the other commands."""

from __future__ import annotations

import json

import pytest

from tawex_pin.cli.main import main


def _json_out(capsys, argv):
    assert main(argv) == 0
    return json.loads(capsys.readouterr().out)


def test_evaluate_json_and_text(capsys, tmp_path):
    s = _json_out(capsys, ["design", "evaluate", "--population", "random:2", "--seed", "3",
                           "--step", "15", "--workers", "1", "--json",
                           "--per-wrist", str(tmp_path / "w.json")])
    assert s["n_wrists"] == 2 and s["population"]["seed"] == 3
    assert set(s["percentiles"]) >= {"sigma_ratio_min", "reach", "clearance", "torque"}
    per = json.loads((tmp_path / "w.json").read_text())
    assert len(per["sigma_ratio_min"]) == 2
    assert main(["design", "evaluate", "--population", "anatomical:2", "--step", "15",
                 "--workers", "1", "--no-collision"]) == 0
    assert "robust score" in capsys.readouterr().out


@pytest.mark.parametrize("argv, msg", [
    (["--population", "random:x"], "size must be an integer"),
    (["--step", "0.01"], "grid step"),
    (["--population", "nowhere.json"], "no such"),
    (["--set", "exo.d_y9=1"], "exo.d_y9"),
])
def test_evaluate_bad_input_exits_2(capsys, argv, msg):
    assert main(["design", "evaluate", "--workers", "1", *argv]) == 2
    err = capsys.readouterr().err
    assert msg in err and len(err.strip().splitlines()) == 1


@pytest.mark.slow
def test_optimise_quick_writes_everything_and_best_yaml_is_a_preset(capsys, tmp_path,
                                                                    monkeypatch):
    out = tmp_path / "opt"
    argv = ["design", "optimise", "--quick", "--population", "random:2", "--step", "15",
            "--budget", "4", "--pareto-budget", "8", "--workers", "1", "--no-progress",
            "-o", str(out)]
    assert main(argv) == 0
    text = capsys.readouterr().out
    assert "best design" in text
    for f in ("best.yaml", "pareto.json", "pareto.png", "fig5_best.png", "report.json",
              "checkpoint_cmaes.pkl", "checkpoint_nsga2.pkl"):
        assert (out / f).is_file(), f
    rep = json.loads((out / "report.json").read_text())
    assert rep["cmaes"]["evaluations"] == 4
    # a rerun resumes from the checkpoints: same report. Its figures are not drawn again (the
    # first run's are checked above; drawing them cost ~0.8 CPU-s): the rerun asks for the
    # same two, at the same paths
    from tawex_pin.design import report

    asked: list[str] = []

    def not_drawn(*args):  # the path (third argument), as the figure functions return
        asked.append(args[2].name)
        return args[2]

    monkeypatch.setattr(report, "plot_pareto", not_drawn)
    monkeypatch.setattr(report, "fig5_best", not_drawn)
    assert main(argv) == 0
    capsys.readouterr()
    assert asked == ["pareto.png", "fig5_best.png"]
    monkeypatch.undo()
    assert json.loads((out / "report.json").read_text())["cmaes"]["history"] == \
        rep["cmaes"]["history"]
    best = str(out / "best.yaml")
    j = _json_out(capsys, ["jacobian", "--preset", best, "--rud", "5", "--fe", "10", "--json"])
    assert j["gamma"] > 0
    assert main(["workspace", "--preset", best, "--step", "10", "--json"]) == 0
    capsys.readouterr()
    assert main(["urdf", "--preset", best, "-o", str(tmp_path / "u")]) == 0
    capsys.readouterr()
    s = _json_out(capsys, ["design", "evaluate", "--preset", best, "--population", "random:2",
                           "--step", "15", "--workers", "1", "--json"])
    assert s["design"] == "best"
    x = rep["cmaes"]["best_x"]
    # the preset holds the best design's values
    from tawex_pin.description.params import load_preset

    p = load_preset(best)
    assert p.exo.d_5[1] == pytest.approx(x["exo.d_y5"], abs=0)
    assert p.exo.d_6[0] == pytest.approx(x["exo.d_x6"], abs=0)


def test_optimise_bad_design_space_exits_2_before_writing(capsys, tmp_path):
    bad = tmp_path / "space.yaml"
    bad.write_text("format: tawex-design-space/1\nvariables:\n"
                   "  - {key: exo.d_y5, lower: 0.05, upper: 0.01}\n")
    out = tmp_path / "o"
    assert main(["design", "optimise", "--design-space", str(bad), "-o", str(out),
                 "--workers", "1"]) == 2
    assert "lower bound" in capsys.readouterr().err
    assert not out.exists()


def test_evaluate_on_an_unreachable_dask_scheduler_exits_2(capsys):
    """--scheduler ADDRESS that nothing listens on: one line, exit 2. (The run on a real
    LocalCluster's scheduler reached by address, compared with the local run, is in
    tests/design/test_evaluate.py::test_process_pool_and_dask_local_cluster_give_identical_arrays,
    on the cluster that test starts.)"""
    pytest.importorskip("distributed")
    assert main(["design", "evaluate", "--scheduler", "tcp://127.0.0.1:1", "--population",
                 "random:1", "--step", "15", "--scheduler-timeout", "0.5"]) == 2
    assert "cannot reach dask scheduler" in capsys.readouterr().err
