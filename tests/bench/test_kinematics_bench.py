"""The kinematics benchmark runs (quick mode); no timing is asserted.

Its figures are the ``kinematics`` area of the suite's one ``tawex bench --quick --json``
(session fixture ``bench_quick_json``, tests/conftest.py): the area's details are
:func:`tawex_pin.bench.kinematics.measure` (quick), what ``python -m tawex_pin.bench.kinematics
--quick --json`` prints, so the suite runs the quick benchmark once (issue 11).
"""

from __future__ import annotations

import json
import math

import pytest

from tawex_pin.bench import kinematics as bench


@pytest.mark.xdist_group("bench_quick")  # shares the session's one quick run
def test_quick_benchmark_runs_and_reports_every_figure(capsys, bench_quick_json):
    code, out = bench_quick_json
    assert code == 0
    res = json.loads(out)["areas"]["kinematics"]["details"]
    assert res["quick"] is True and res["population_wrists"] == 20
    assert res["map_1deg_points"] == 171 * 76 and res["map_2p5deg_points"] == 69 * 31
    assert res["population_points"] == 20 * 69 * 31
    assert res["map_1deg_all_valid"] and res["map_2p5deg_all_valid"]
    for key in ("fk_us", "map_1deg_ratio", "map_2p5deg_ratio", "population_ratio",
                "population_seconds"):
        assert math.isfinite(res[key]) and res[key] > 0, key
    assert set(res["met"]) == set(bench.GOALS)
    bench._print(res)  # the text form of the same figures (one run in the suite)
    out = capsys.readouterr().out
    assert "1-degree map" in out and "framesForwardKinematics" in out
