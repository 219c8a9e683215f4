"""Levenberg-Marquardt fits: exact recovery, determinism, diagnostics, failures, JSON models."""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest

from tawex_pin.exceptions import DataError, IdentificationError, OutputError
from tawex_pin.identification.data import Recording
from tawex_pin.identification.fit import (
    FittedWristModel,
    LMSettings,
    fit_constraint,
    fit_translation,
    fit_wrist,
    load_model,
    save_model,
)
from tawex_pin.identification.models import TranslationModel
from tawex_pin.identification.synth import (
    Trajectory,
    add_noise,
    random_trajectory,
    random_wrist,
    render_recording,
    synth_recording,
)

TOL = 1e-6


def _errors(model: FittedWristModel, test: Recording) -> dict[str, float]:
    assert test.theta_dot is not None and test.d_w_dot is not None
    theta = model.solve_theta(test.theta_a)
    return {
        "d_w": float(np.max(np.abs(model.predict_d_w(test.theta) - test.d_w))),
        "theta_y": float(np.max(np.abs(theta[:, 1] - test.theta[:, 1]))),
        "F_theta": float(np.max(np.abs(model.constraint_residual(test.theta)))),
        "d_w_dot": float(np.max(np.abs(model.predict_d_w_dot(test.theta, test.theta_dot)
                                       - test.d_w_dot))),
        "theta_y_dot": float(np.max(np.abs(model.predict_theta_y_dot(test.theta, test.theta_dot)
                                           - test.theta_dot[:, 1]))),
    }


def test_exact_recovery_rud_fe_paper_model(ideal_data, ideal_fits) -> None:
    """c_a = 0, R_S = I: F_d,1 and Eq. 43-44 represent the wrist; recovered to 1e-6 on new data."""
    model = ideal_fits[(0.0, "paper")]
    err = _errors(model, ideal_data[0.0][1])
    assert all(v < TOL for v in err.values()), err
    assert model.report_d.converged and model.report_theta.converged
    assert model.report_d.verdict == "identifiable"
    # c_Θ,2 p_Θ,2[0] = c_b = 1 of Eq. 43, the other coefficients vanish
    c2 = model.constraint.c_theta[0]
    assert c2 * model.p_theta[3] == pytest.approx(1.0, abs=1e-6)
    # but a preset rotation about z leaves this constraint unchanged: flagged, not a success
    assert model.report_theta.verdict == "unidentifiable"
    assert "p_Theta1[2]" in " ".join(model.report_theta.reasons)
    assert not model.success
    with pytest.raises(IdentificationError, match=r"p_Theta1\[2\]"):
        fit_wrist(ideal_data[0.0][0])


def test_exact_recovery_fe_rud(ideal_data, ideal_fits) -> None:
    """c_a = 1: F_d exact; Eq. 44 only approximates FE-RUD, the extension term is exact."""
    test = ideal_data[1.0][1]
    paper = _errors(ideal_fits[(1.0, "paper")], test)
    ext = _errors(ideal_fits[(1.0, "extended")], test)
    assert paper["d_w"] < TOL and paper["d_w_dot"] < TOL
    assert 1e-4 < paper["theta_y"] < 2e-2  # the documented limitation of the paper's F_Θ
    assert all(v < TOL for v in ext.values()), ext
    assert ideal_fits[(1.0, "paper")].report_theta.verdict == "identifiable"
    # x-rotation of the preset frame is the symmetry for the x-z sequence
    assert "p_Theta1[0]" in " ".join(ideal_fits[(1.0, "extended")].report_theta.reasons)


def test_fits_are_deterministic(random_case) -> None:
    rec = random_case["train"]["noisy"]
    a, b = fit_wrist(rec), fit_wrist(rec)
    np.testing.assert_array_equal(a.p_d, b.p_d)
    np.testing.assert_array_equal(a.p_theta, b.p_theta)
    assert a.report_theta.nfev == b.report_theta.nfev and a.report_theta.cost == b.report_theta.cost
    c = fit_wrist(synth_recording(21, noise="noisy", duration=3.0))
    d = fit_wrist(synth_recording(21, noise="noisy", duration=3.0))
    np.testing.assert_array_equal(c.p_theta, d.p_theta)


def test_random_wrist_fits_are_identifiable_and_consistent(random_case) -> None:
    fits = random_case["fits"]
    for v, m in fits.items():
        assert m.success and m.verdict == "identifiable", (v, m.problems())
        for r in (m.report_d, m.report_theta):
            assert 0 < r.nfev <= 500 and r.converged
            assert np.all(np.isfinite(r.std_errors)) and np.all(r.std_errors > 0)
            assert 1.0 <= r.scaled_condition_number < 1e6
    # noisy F_d residual = the uniform ±2.5 mm noise (std 1.44 mm) plus small model error
    rms = fits["noisy"].report_d.rms_residual
    assert 0.0014 < rms < 0.0020
    # noise-free residuals are far smaller; standard errors grow with noise
    assert fits["noise_free"].report_d.rms_residual < 0.2 * rms
    assert np.all(fits["noisy"].report_d.std_errors > fits["noise_free"].report_d.std_errors)


def test_evaluation_limit_is_reported_not_hidden(random_case) -> None:
    m = fit_wrist(random_case["train"]["noisy"], settings=LMSettings(max_nfev=3))
    r = m.report_theta
    assert not r.converged and r.status == 0 and r.nfev <= 4
    assert r.verdict == "poorly_conditioned" and m.success  # usable, but flagged
    assert any("before meeting its tolerances" in p for p in m.problems())


def test_analytic_and_finite_difference_jacobians_reach_the_same_fit(random_case) -> None:
    rec = random_case["train"]["filtered"]
    a = fit_constraint(rec.theta)
    f = fit_constraint(rec.theta, jacobian="2-point")
    assert a.njev is not None and a.njev > 0
    np.testing.assert_allclose(a.params, f.params, rtol=1e-4, atol=1e-6)
    assert a.cost == pytest.approx(f.cost, rel=1e-6)
    with pytest.raises(Exception, match="jacobian"):
        fit_constraint(rec.theta, jacobian="magic")


def test_frozen_wrist_is_never_a_silent_success(rng) -> None:
    w = random_wrist(rng)
    t = np.arange(2000) * 0.005
    still = Trajectory(t, np.full((2000, 2), 0.1), np.zeros((2000, 2)))
    for rec in (render_recording(w, still), add_noise(render_recording(w, still), rng)):
        with pytest.raises(IdentificationError, match=r"no excitation in theta_x \(FE\)"):
            fit_wrist(rec)
        m = fit_wrist(rec, strict=False)
        assert not m.success and m.verdict == "unidentifiable"
        assert m.report_d.nfev == 0  # LM not even started on data without motion


def test_one_axis_motion_is_unidentifiable(rng) -> None:
    w = random_wrist(rng)
    tr = random_trajectory(rng, duration=5.0)
    fe_only = Trajectory(tr.t, tr.theta_a * [0.0, 1.0], tr.theta_a_dot * [0.0, 1.0])
    m = fit_wrist(render_recording(w, fe_only), strict=False,
                  settings=LMSettings(max_nfev=60))
    assert not m.success and m.report_theta.verdict == "unidentifiable"
    noisy = add_noise(render_recording(w, fe_only), rng)
    with pytest.raises(IdentificationError, match=r"no excitation in theta_z \(RUD\)"):
        fit_wrist(noisy)


def test_full_translation_model_on_ideal_data_is_flagged(ideal_data) -> None:
    """F_d,2 on c_a = 0 data: cos θy ≡ 1 duplicates p_d,1 and sin θy ≡ 0 has no influence."""
    r = fit_translation(ideal_data[0.0][0].theta, ideal_data[0.0][0].d_w,
                        TranslationModel(c_d2=1.0))
    assert r.verdict == "unidentifiable"
    text = " ".join(r.reasons)
    assert "P_d3[0,1]" in text  # sin θy column
    assert math.isinf(r.std_errors[r.param_names.index("P_d3[0,1]")])


def test_bad_data_gives_clear_errors() -> None:
    rec = synth_recording(2, duration=1.0)
    theta = np.array(rec.theta)
    theta[10, 1] = np.nan
    with pytest.raises(DataError, match=r"row 10: column 'theta_y' is not finite"):
        dataclasses.replace(rec, theta=theta)
    with pytest.raises(DataError, match="non-finite"):
        fit_constraint(theta)
    short = rec.slice(0, 30)
    with pytest.raises(DataError, match=r"too few samples \(30\) for 6 parameters; need at "
                                        r"least 50"):
        fit_wrist(short)
    with pytest.raises(DataError, match="too few samples"):
        fit_translation(rec.theta[:100], rec.d_w[:100], TranslationModel(1.0, 1.0))


def test_model_json_round_trip(random_case, tmp_path: Path) -> None:
    m = random_case["fits"]["noisy"]
    p = save_model(m, tmp_path / "m.json")
    back = load_model(p)
    assert back.to_dict() == m.to_dict()
    test = random_case["test"]
    np.testing.assert_array_equal(back.predict_d_w(test.theta), m.predict_d_w(test.theta))
    np.testing.assert_array_equal(back.J_F_theta(test.theta), m.J_F_theta(test.theta))
    assert back.constraint == m.constraint and back.translation == m.translation
    assert back.success and back.report_theta.param_names == m.report_theta.param_names


def test_json_round_trip_keeps_infinite_standard_errors(ideal_fits, tmp_path: Path) -> None:
    m = ideal_fits[(0.0, "paper")]
    assert np.any(np.isinf(m.report_theta.std_errors))
    back = load_model(save_model(m, tmp_path / "u.json"))
    np.testing.assert_array_equal(back.report_theta.std_errors, m.report_theta.std_errors)
    assert back.verdict == "unidentifiable" and not back.success
    json.loads((tmp_path / "u.json").read_text())  # strict JSON (no bare Infinity)
    assert "Infinity" not in (tmp_path / "u.json").read_text()


def test_bad_model_files(random_case, tmp_path: Path) -> None:
    with pytest.raises(DataError, match="no such model file"):
        load_model(tmp_path / "none.json")
    (tmp_path / "x.json").write_text("{oops")
    with pytest.raises(DataError, match="not a JSON model file"):
        load_model(tmp_path / "x.json")
    d = random_case["fits"]["noisy"].to_dict()
    (tmp_path / "v.json").write_text(json.dumps({**d, "version": 99}))
    with pytest.raises(DataError, match="version 99"):
        load_model(tmp_path / "v.json")
    d["constraint"]["fit"]["params"] = d["constraint"]["fit"]["params"][:-1]
    (tmp_path / "p.json").write_text(json.dumps(d))
    with pytest.raises(DataError, match=r"constraint.fit.params: F_Theta with this structure "
                                        r"has 9 parameters, got shape \(8,\)"):
        load_model(tmp_path / "p.json")


@pytest.mark.parametrize("edit, pattern", [
    (lambda d: d["constraint"]["fit"].__setitem__("params", None), r"got shape \(\)"),
    (lambda d: d["constraint"]["fit"]["params"].__setitem__(0, "nan"),
     r"parameter 'p_Theta1\[0\]' is not finite"),
    (lambda d: d["constraint"]["fit"].__setitem__("param_names", ["x"]),
     r"param_names: expected 9 names, got 1"),
    (lambda d: d["constraint"]["fit"].__setitem__("std_errors", [1.0]),
     r"std_errors: .* got shape \(1,\)"),
    (lambda d: d["translation"].__setitem__("model", {"type": "F_Theta"}),
     r"F_d.model.type: expected 'F_d', got 'F_Theta'"),
    (lambda d: d["constraint"]["model"].__setitem__("c_q", 0.1),
     r"has 10 parameters, got shape \(9,\)"),
    (lambda d: d["translation"]["fit"].__setitem__("verdict", "great"), r"unknown verdict"),
    (lambda d: d["translation"].pop("fit"), r"translation: missing entry 'fit'"),
    (lambda d: d.__setitem__("constraint", [1, 2]), r"constraint: malformed model file"),
])
def test_inconsistent_model_files_are_named(random_case, tmp_path: Path, edit,
                                            pattern: str) -> None:
    """Every field of a hand-edited model file is checked: a DataError, never a traceback."""
    d = random_case["fits"]["noisy"].to_dict()
    edit(d)
    (tmp_path / "e.json").write_text(json.dumps(d))
    with pytest.raises(DataError, match=pattern):
        load_model(tmp_path / "e.json")


def test_save_model_is_atomic(random_case, tmp_path: Path, monkeypatch) -> None:
    m = random_case["fits"]["noisy"]
    path = save_model(m, tmp_path / "m.json")
    before = path.read_text()
    with pytest.raises(OutputError, match="directory"):
        save_model(m, tmp_path)
    # a write that fails half-way (disk full) leaves the previous file and no temporary file
    real = Path.write_text

    def half_then_fail(self: Path, text: str, *a, **kw) -> int:
        real(self, text[: len(text) // 2])
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(Path, "write_text", half_then_fail)
    with pytest.raises(OutputError, match="No space left"):
        save_model(m, path)
    monkeypatch.undo()
    assert path.read_text() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m.json"]


def test_extension_on_rud_fe_data_duplicates_eq_44(ideal_fits) -> None:
    """On c_a = 0 data ξxξz/ξw equals sin(φx/2)sin(φz/2): the pair is undetermined."""
    m = ideal_fits[(0.0, "extended")]
    assert m.report_theta.verdict == "unidentifiable"
    assert m.report_theta.scaled_condition_number > 1e10
    se = dict(zip(m.report_theta.param_names, m.report_theta.std_errors, strict=True))
    # the duplicated pair (and the z-symmetry of the RUD-FE wrist) have no standard error
    assert {k for k, v in se.items() if not np.isfinite(v)} == {"p_Theta1[2]", "p_Theta2[0]",
                                                               "p_q[0]"}
