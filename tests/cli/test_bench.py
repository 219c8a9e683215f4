"""``tawex bench``: one quick run through the CLI proves every area runs (no timing asserted).

The run is the session fixture ``bench_quick_json`` (tests/conftest.py): the suite runs
``bench --quick`` once (issue 11), here and in tests/bench/test_kinematics_bench.py.
"""

from __future__ import annotations

import json

import pytest

from tawex_pin.bench import AREAS, format_area, run_all
from tawex_pin.cli.main import main
from tawex_pin.exceptions import ParameterError

pytestmark = pytest.mark.xdist_group("bench_quick")  # shares the session's one quick run


def test_bench_quick_json_has_every_area_and_figure(bench_quick_json) -> None:
    """One quick run: every area of the explicit list, each figure with its same-run baseline
    and a finite ratio where it has a baseline."""
    code, out = bench_quick_json
    assert code == 0
    res = json.loads(out)
    assert res["quick"] is True
    assert list(res["areas"]) == [name for name, _ in AREAS]
    assert {"kinematics", "dynamics", "control", "identification"} <= set(res["areas"])
    names = []
    for area in res["areas"].values():
        assert area["seconds"] > 0 and area["figures"]
        for f in area["figures"]:
            assert {"name", "value", "unit", "baseline", "baseline_value", "ratio"} <= set(f)
            assert f["value"] >= 0 and f["baseline_value"] > 0 and f["ratio"] > 0
            names.append(f["name"])
    dyn = res["areas"]["dynamics"]["figures"]
    assert sum("held route, c_a" in f["name"] for f in dyn) == 3  # c_a in {0, 0.37, 1}
    assert any("real-time" in f.get("goal", "") for f in dyn)
    ctl = res["areas"]["control"]["figures"]
    assert [f["name"].split(" update")[0] for f in ctl] == ["PID", "PD + gravity MRAC",
                                                            "PD + tremor MRAC"]
    assert len(names) == len(set(names))


def test_bench_text_and_bad_area(capsys, bench_quick_json) -> None:
    """Text output names the area and the baseline; an unknown area is refused (exit 2 from
    the parser, ParameterError from the API) before anything runs.

    The text is :func:`format_area` of the quick run's identification area (the lines
    ``tawex bench`` without ``--json`` echoes as each area finishes), not a second run."""
    res = json.loads(bench_quick_json[1])["areas"]["identification"]
    lines = format_area("identification", res)
    assert len(lines) == 1 + len(res["figures"])
    out = "\n".join(lines)
    assert out.startswith("identification (") and "finite-difference Jacobian" in out
    assert main(["bench", "--area", "nope"]) == 2  # a one-line usage error, nothing run
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "nope" in err[0]
    with pytest.raises(ParameterError, match="unknown benchmark area 'nope'"):
        run_all(True, ["nope"])
