"""The Sec. 6.1 study: reproducible, independent of the worker count, complete JSON and figures."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from tawex_pin.identification.study import StudyConfig, evaluate_velocities, plot_study, run_study

TINY: dict[str, Any] = {"n_wrists": 3, "n_test": 2, "n_retrain": 2, "jacobian_poses": 3,
                        "duration": 4.0, "seed": 5}


def _strip(d: dict) -> dict:
    """The result without wall-clock numbers."""
    d = json.loads(json.dumps(d, default=float))
    d.pop("timing", None)
    d["config"].pop("workers")
    for rows in (d["per_wrist"], d["fig9"]["per_set"]):
        for r in rows:
            r.pop("fit_time_s")
    for s in (d["summary"], d["fig9"]["summary"]):
        for v in s.values():
            v.pop("median_fit_time_s")
    d.pop("files", None)
    return d


@pytest.fixture(scope="module")
def tiny(tmp_path_factory: pytest.TempPathFactory) -> tuple[dict, Path]:
    """The 2-worker study with its result files, without the figures: run_study(plots=True)
    draws them by plot_study(out) from those files, which test_figures_are_written_and_redrawable
    calls once (drawing them here too cost ~1 CPU-s); that run_study writes them is checked by
    tests/cli/test_identify.py::test_study_quick_json (the reproduce step)."""
    out = tmp_path_factory.mktemp("study")
    return run_study(StudyConfig(workers=2, **TINY), out, plots=False), out


def test_study_is_seeded_and_independent_of_workers(tiny) -> None:
    """The 2-worker study equals the serial one; another seed draws another first wrist (one
    wrist is enough for that: the wrists are drawn from the seed before any fit)."""
    serial = run_study(StudyConfig(workers=1, **TINY), plots=False)
    assert _strip(serial) == _strip(tiny[0])
    other = run_study(StudyConfig(workers=1, **{**TINY, "seed": 6, "n_retrain": 0,
                                                "n_wrists": 1}), plots=False)
    assert other["per_wrist"][0]["wrist"] != serial["per_wrist"][0]["wrist"]


def test_study_json_has_the_summary_per_variant(tiny) -> None:
    _, out = tiny
    saved = json.loads((out / "study.json").read_text())
    assert set(saved["summary"]) == {"noise_free", "noisy", "filtered"}
    for v, s in saved["summary"].items():
        for q in ("rmse_d_w_dot", "rmse_theta_y_dot", "rmse_J_eps_u"):
            assert s[q]["median"] is not None and s[q]["worst"] >= s[q]["median"] > 0, (v, q)
        assert s["n_success"] == 3
    assert len(saved["per_wrist"]) == 3 and len(saved["fig9"]["per_set"]) == 2
    f = saved["findings"]
    for k in ("noise_free_best_d_w_dot", "noise_free_best_theta_y_dot",
              "filtering_helps_theta_y_dot", "filtering_helps_d_w_dot"):
        assert isinstance(f[k], bool)
    assert len(f["notes"]) == 2
    w = saved["worst_wrist"]["index"]
    noisy = [r["rmse_theta_y_dot"]["noisy"] for r in saved["per_wrist"]]
    assert 0 <= w < 3 and saved["worst_wrist"]["c_a"] == saved["per_wrist"][w]["c_a"]
    assert noisy[w] > 0
    assert saved["units"]["rmse_d_w_dot"] == "m/s"


def test_figures_are_written_and_redrawable(tiny) -> None:
    """Drawn from the saved files alone (study.json, fig8_traces.npz), as run_study does."""
    _, out = tiny
    for name in ("fig7.png", "fig8.png", "fig9.png"):
        assert not (out / name).exists()
    paths = plot_study(out)
    assert [p.name for p in paths] == ["fig7.png", "fig8.png", "fig9.png"]
    assert all(p.is_file() for p in paths)
    for name in ("fig7.png", "fig8.png", "fig9.png"):
        assert (out / name).stat().st_size > 10_000
    with np.load(out / "fig8_traces.npz") as z:
        assert z["est_d_w_dot_noisy"].shape == z["true_d_w_dot"].shape


def test_fig8_traces_are_the_worst_wrists(tiny) -> None:
    """Fig. 8 draws the worst wrist's recreated data: its seed is the one that wrist's task
    drew from (a second ``spawn`` of the root, as before, gave another wrist: refused now)."""
    from tawex_pin.exceptions import IdentificationError
    from tawex_pin.identification.study import _fig8_traces

    saved = json.loads((tiny[1] / "study.json").read_text())
    cfg = StudyConfig(workers=1, **TINY)
    w = saved["worst_wrist"]["index"]
    seeds = np.random.SeedSequence(cfg.seed).spawn(2)[0].spawn(cfg.n_wrists)
    traces = _fig8_traces(saved["per_wrist"][w], cfg, seeds[w])
    with np.load(tiny[1] / "fig8_traces.npz") as z:
        for k, v in traces.items():
            assert np.array_equal(z[k], v), k
    with pytest.raises(IdentificationError, match="is not the worst wrist"):
        _fig8_traces(saved["per_wrist"][w], cfg, seeds[(w + 1) % cfg.n_wrists])


def test_noise_free_fit_beats_noisy_on_average(tiny) -> None:
    """Sanity of the pipeline: on every wrist the noise-free θ̇_y regression is the best."""
    rows = tiny[0]["per_wrist"]
    for r in rows:
        assert r["rmse_theta_y_dot"]["noise_free"] < r["rmse_theta_y_dot"]["noisy"]


def test_evaluate_velocities_is_zero_for_a_perfect_model(ideal_data, ideal_fits) -> None:
    ev = evaluate_velocities(ideal_fits[(0.0, "paper")], [ideal_data[0.0][1]])
    assert ev["rmse_d_w_dot"] < 1e-9 and ev["rmse_theta_y_dot"] < 1e-9
