"""Issue 10: implausible input warns (``TawexWarning``) in the API and as one
``tawex: warning:`` line in the CLI; plausible input does not."""

from __future__ import annotations

import math
import warnings
from pathlib import Path

import numpy as np
import pytest

from tawex_pin.checks import bounded, check_memory, check_output_path, memory_limit
from tawex_pin.cli.main import main
from tawex_pin.description.params import load_preset
from tawex_pin.exceptions import OutputError, ParameterError, SimulationError, TawexWarning


def test_shipped_presets_load_without_warnings() -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error", TawexWarning)
        load_preset("paper")
        load_preset("authors-code")


def test_a_preset_in_millimetres_warns(tmp_path: Path) -> None:
    p = tmp_path / "mm.yaml"
    p.write_text("name: mm\nexo:\n  d_3: [0, 120, 0]\nwrist:\n  d_S3: [1, 62, 28]\n")
    with pytest.warns(TawexWarning) as rec:
        load_preset(p)
    texts = sorted(str(w.message) for w in rec)
    assert len(texts) == 2 and "exo.d_3 = [0.0, 120.0, 0.0] m: above 1 m" in texts[0]
    assert "wrist.d_S3 = [1.0, 62.0, 28.0] m" in texts[1] and "millimetres" in texts[1]


def test_angles_in_degrees_given_to_radian_fields_warn() -> None:
    with pytest.warns(TawexWarning, match=r"wrist.rud_range = \[-45.0, 30.0\] rad: .*degrees"):
        load_preset("paper", {"wrist.rud_range": "[-45, 30]"})


def test_a_closure_outside_the_range_of_motion_warns(paper_params) -> None:
    from tawex_pin.kinematics.closure import solve_closure

    with pytest.warns(TawexWarning, match=r"RUD 40 deg outside \[-45, 30\] deg"):
        sol = solve_closure(paper_params, np.radians([40.0, 0.0]))
    assert sol.residual < 1e-10  # still solved: a warning, not an error
    with warnings.catch_warnings():
        warnings.simplefilter("error", TawexWarning)
        solve_closure(paper_params, np.radians([20.0, 60.0]))
        solve_closure(paper_params, np.radians([40.0, 0.0]), warn_range=False)


def test_a_simulation_whose_wrist_leaves_the_range_warns(paper_model) -> None:
    from tawex_pin.dynamics.reduction import initial_state
    from tawex_pin.simulation.simulator import SimulationConfig, Simulator

    q0, v0 = initial_state(paper_model, np.radians([29.0, 0.0]), np.array([2.0, 0.0]))
    sim = Simulator(paper_model, SimulationConfig(duration=0.05, rate=1000.0, damping=False))
    with pytest.warns(TawexWarning, match=r"the simulated wrist went outside .*\(RUD 3\d"):
        log = sim.run(q0, v0)
    assert math.degrees(log.theta_a[:, 0].max()) > 30.0


def test_cli_prints_each_warning_as_one_line(capsys) -> None:
    code = main(["jacobian", "--rud", "40", "--fe", "0", "--json"])
    err = capsys.readouterr().err.splitlines()
    assert code == 0 and len(err) == 1 and err[0].startswith("tawex: warning: closure at")


def test_bounds_memory_and_output_checks(tmp_path: Path, monkeypatch) -> None:
    assert bounded("x", 3, 0, 5, "s") == 3.0
    with pytest.raises(ParameterError, match=r"x: 7 s outside \[0, 5\] s"):
        bounded("x", 7, 0, 5, "s")
    with pytest.raises(SimulationError, match=r"x = nan s outside"):
        bounded("x", float("nan"), 0, 5, "s", SimulationError)
    monkeypatch.setenv("TAWEX_MAX_MEMORY", "1000")
    assert memory_limit() == 1000
    check_memory("grid", 999)
    with pytest.raises(ParameterError, match="grid: needs about"):
        check_memory("grid", 1001)
    (tmp_path / "f").write_text("")
    with pytest.raises(OutputError, match="is a file, not a directory"):
        check_output_path(tmp_path / "f" / "x.json")
    with pytest.raises(OutputError, match="it is a directory"):
        check_output_path(tmp_path)
    assert check_output_path(tmp_path / "new" / "deeper" / "x.json").name == "x.json"
    assert not (tmp_path / "new").exists()  # nothing created by the check
