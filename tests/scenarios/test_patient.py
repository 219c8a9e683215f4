"""The patient workflow (issue 14): a synthetic patient whose true wrist is known, the report in
headless Chromium (network blocked), bad recordings stopping at the first step."""

from __future__ import annotations

import json
import math
import re
import time

import numpy as np
import pytest
from helpers.guards import HANG_GUARD_S

from tawex_pin.cli.main import main
from tawex_pin.exceptions import DataError
from tawex_pin.scenarios import patient as pt
from tawex_pin.scenarios.report import format_value, lookup

# the workflow runs once (module fixture ``report``) on the session's slipped patient: the
# tests that use it are in xdist_group("patient") with test_patient_fit_reuse.py, whose drift
# check of the same recording takes the workflow's fits; the others (the still-cuff fit, the
# bad recordings) go where there is room
patient_group = pytest.mark.xdist_group("patient")


@pytest.fixture(scope="module")
def report(slipped_patient, paper_params_module):
    """The whole workflow once, with ``--model physical``: the physical wrist is what every
    check below needs (the device checks refuse a regression model), and the cross-validated
    ``auto`` choice would add 2 x 4 fits (a third of the fixture's time) that decide nothing
    here; that choice is tested on its own in tests/identification/test_physical.py
    (``test_auto_choice_*``). The recording stays 30 s long: the slip must stay significant
    (~4 standard errors) and the fit within 3 %."""
    d, syn = slipped_patient
    cfg = pt.PatientConfig(model="physical", step_deg=5.0, budget=12, tremor_duration=4.0,
                           seed=1)
    lines: list[str] = []
    doc = pt.run_patient(syn["recording"], d / "out", paper_params_module, syn["tremor"], cfg,
                         log=lines.append)
    return d / "out", doc, syn, lines


@pytest.fixture(scope="module")
def paper_params_module():
    from tawex_pin.description.params import load_preset

    return load_preset("paper")


def _current_wrist(syn):
    """The synthetic patient's true wrist at the end of the recording (after the cuff slip)."""
    from tawex_pin.identification.data import load_recording
    from tawex_pin.identification.drift import true_wrist_at

    rec = load_recording(syn["recording"])
    return true_wrist_at(rec, float(rec.t[-1]))


def test_patient_envelope_contains_what_was_reached():
    t = np.linspace(0, 2 * math.pi, 400)
    ta = np.stack([np.radians(20.0) * np.sin(t), np.radians(50.0) * np.cos(t)], 1)
    env = pt.patient_envelope(ta)
    assert env.contains(np.radians(10.0), np.radians(20.0))
    assert not env.contains(np.radians(24.0), np.radians(0.0))
    assert not env.contains(np.radians(0.0), np.radians(60.0))
    assert env.extremes_deg["extension_deg"] == pytest.approx(50.0, abs=0.1)


@patient_group
def test_workflow_steps_and_summary_lines(report):
    out, doc, _, lines = report
    names = [ln.split("]")[1].split(":")[0].strip() for ln in lines if ln.endswith(")")]
    for step in ("check", "cuff drift", "fit", "range of motion", "workspace", "recommendation",
                 "controller check", "tremor", "export"):
        assert step in names, (step, lines)
    for f in ("report.html", "report.json", "wrist.json", "export/recommended.yaml",
              "export/tawex_patient.xml", "export/tawex_assembly.urdf"):
        assert (out / f).is_file(), f
    assert json.loads((out / "report.json").read_text())["recording"] == doc["recording"]


@patient_group
def test_fitted_wrist_is_close_to_the_truth(report):
    """The report's wrist against the synthetic truth after the cuff slip: ``Ĵ_eps_u`` over the
    envelope within the identification issue's 3 % (relative Frobenius, compared at the same
    physical poses, so the fit's gauge does not enter)."""
    import dataclasses

    from tawex_pin.description.params import load_preset
    from tawex_pin.identification.choice import load_any_model
    from tawex_pin.identification.robust import jacobian_envelope_error
    from tawex_pin.kinematics.workspace import envelope_radius

    out, doc, syn, _ = report
    true_w = _current_wrist(syn)  # after the cuff slip: the wrist the device will see
    R, F = np.meshgrid(np.radians(np.arange(-40.0, 26.0, 5.0)),
                       np.radians(np.arange(-65.0, 66.0, 10.0)))
    inside = envelope_radius(R, F) <= 1.0
    poses = np.stack([R[inside], F[inside]], axis=-1)
    err = jacobian_envelope_error(load_any_model(out / "wrist.json"),
                                  dataclasses.replace(load_preset("paper"), wrist=true_w), poses)
    assert err["rel_frobenius"] < 0.03, err
    assert doc["tremor"]["analysis"]["FE"]["peak_hz"] == pytest.approx(6.0, abs=0.3)
    assert doc["cuff_drift"]["moved"] and doc["wrist"]["fitted_on"] == "last part of the recording"


@patient_group
def test_recommended_settings_improve_the_true_wrist(report):
    import dataclasses

    from tawex_pin.description.params import load_preset

    out, doc, syn, _ = report
    true_w = _current_wrist(syn)
    env = pt.PatientEnvelope(np.array(doc["range_of_motion"]["sector_radius"]),
                             doc["range_of_motion"]["extremes_deg"])
    before = pt.device_metrics(dataclasses.replace(load_preset("paper"), wrist=true_w), env, 5.0)
    rec = load_preset(out / "export" / "recommended.yaml")
    after = pt.device_metrics(dataclasses.replace(rec, wrist=true_w), env, 5.0)
    assert after["patient"]["sigma_ratio_min"] > before["patient"]["sigma_ratio_min"]


@pytest.mark.browser
@patient_group
def test_report_renders_offline_with_every_figure_and_the_json_numbers(report):
    from tawex_pin.viewer.browser import dump_dom, find_chromium

    if find_chromium() is None:
        pytest.skip("headless Chromium not installed (apt-get install -y chromium)")
    out, doc, _, _ = report
    page = dump_dom(out / "report.html", budget_ms=6000)
    assert "--host-resolver-rules=MAP * ~NOTFOUND" in page.command
    assert page.console_errors == []
    body = re.search(r"<body([^>]*)>", page.dom).group(1)
    errs = json.loads(re.search(r'data-console-errors="([^"]*)"', body).group(1)
                      .replace("&quot;", '"'))
    assert errs == []
    imgs = json.loads(re.search(r'data-images="([^"]*)"', body).group(1).replace("&quot;", '"'))
    assert len(imgs) >= 3 + (doc["tremor"]["analysis"] is not None)
    for im in imgs:
        assert im["complete"] and min(im["natural"]) > 0 and min(im["shown"]) > 0, im
    assert "<iframe" in page.dom
    cells = re.findall(r'data-key="([^"]+)" data-value="([^"]*)">([^<]*)<', page.dom)
    assert len(cells) > 40
    for key, value, text in cells:
        v = lookup(doc, key)
        assert json.loads(value.replace("&quot;", '"')) == json.loads(json.dumps(
            v if not isinstance(v, float) or math.isfinite(v) else None)), key
        assert text == format_value(v) or text == format_value(v, ""), (key, text)


def _frozen(tmp_path):
    from tawex_pin.identification.data import save_recording
    from tawex_pin.identification.synth import Trajectory, random_wrist, render_recording

    t = np.arange(1000) / 200.0
    ta = np.stack([np.zeros_like(t), np.radians(30.0) * np.sin(t)], 1)
    rec = render_recording(random_wrist(np.random.default_rng(0)),
                           Trajectory(t, ta, np.gradient(ta, t, axis=0)))
    return save_recording(rec, tmp_path / "frozen.npz")


def test_frozen_wrist_stops_at_the_first_step(tmp_path, capsys):
    path = _frozen(tmp_path)
    t0 = time.perf_counter()
    code = main(["patient", str(path), "-o", str(tmp_path / "out")])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and time.perf_counter() - t0 < HANG_GUARD_S
    assert len([ln for ln in err if ln.startswith("tawex: error")]) == 1
    assert "RUD axis moves" in err[-1] and "frozen" in err[-1]
    assert not (tmp_path / "out").exists()
    assert [p.name for p in tmp_path.iterdir()] == ["frozen.npz"]


def test_gaps_and_missing_files_stop_at_the_first_step(tmp_path, capsys):
    from tawex_pin.identification.data import load_recording

    rec = load_recording(_frozen(tmp_path))
    import dataclasses

    with pytest.raises(DataError, match="gap of"):
        pt.check_recording(dataclasses.replace(rec, t=np.r_[rec.t[:500], rec.t[500:] + 1.0]))
    assert main(["patient", str(tmp_path / "none.csv"), "-o", str(tmp_path / "o")]) == 2
    assert not (tmp_path / "o").exists()


def test_cuff_drift_is_not_flagged_on_a_still_cuff():
    """A still cuff whose two fitted parts differ by ~4 mm in ``d_S3`` (noise) is not a slip:
    the change is within the fits' standard errors. The workflow fixture checks a real slip."""
    from tawex_pin.identification.synth import add_noise, random_wrist, render_recording

    rng = np.random.default_rng(np.random.SeedSequence([1, 14]))
    wrist = random_wrist(rng)
    still = add_noise(render_recording(wrist, pt._rom_trajectory(rng, 40.0, 200.0)),
                      np.random.default_rng(1))
    d = pt.cuff_drift(still)
    assert d["trusted"] and not d["moved"], d
    assert d["d_S3_change_mm"] > pt.DRIFT_MM  # the magnitude alone would have flagged it
    assert d["max_change_std_errors"] < pt.DRIFT_SIGMAS
