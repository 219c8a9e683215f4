"""After a cuff slip the workflow's fit step takes the drift check's fit of the last part:
the same model file, number for number, as fitting the part again."""

from __future__ import annotations

import dataclasses

import pytest

from tawex_pin.identification.choice import fit_any
from tawex_pin.identification.data import load_recording
from tawex_pin.identification.physical import PhysicalFit, PhysicalFitSettings
from tawex_pin.scenarios import patient as pt


def _numbers(model) -> dict:
    d = model.to_dict()
    d["fit"] = {k: v for k, v in d["fit"].items() if k != "elapsed_s"}  # wall time
    return d


# the session's slipped patient, as the workflow of test_patient.py: on one worker with it
# (xdist_group "patient"), this module's drift check takes the fits of the workflow's
pytestmark = pytest.mark.xdist_group("patient")


@pytest.fixture(scope="module")
def slipped(slipped_patient):
    rec = load_recording(slipped_patient[1]["recording"])
    drift, last_fit = pt.cuff_drift_fits(rec)  # cuff_drift returns its first element
    assert drift["moved"]
    return rec, drift, last_fit


@pytest.fixture(scope="module")
def refitted(slipped):
    """The last part fitted again, offered a previous fit of other samples: the part with one
    sample less (the drift fit's numbers under those samples), which must not be taken. The
    one fit both tests need: the fit again of the first, the refusal of the second."""
    rec, drift, last_fit = slipped
    part = rec.slice(drift["last_part_start"])
    fewer = rec.slice(drift["last_part_start"] + 1)  # one sample less
    other = dataclasses.replace(last_fit, theta=fewer.theta.copy(), d_w=fewer.d_w.copy())
    assert not other.matches(part.theta, part.d_w, other.settings)
    return part, other, fit_any(part, "physical", previous_fit=other)


def test_fit_step_takes_the_drift_fit(slipped, refitted) -> None:
    _, _, last_fit = slipped
    part, _, again = refitted
    taken = fit_any(part, "physical", previous_fit=last_fit)
    assert taken.report is last_fit.report  # not fitted again
    assert _numbers(taken) == _numbers(again)


def test_a_previous_fit_of_other_samples_or_settings_is_not_taken(slipped, refitted) -> None:
    rec, drift, last_fit = slipped
    part, other, m = refitted
    fewer = rec.slice(drift["last_part_start"] + 1)  # one sample less
    assert not last_fit.matches(fewer.theta, fewer.d_w, last_fit.settings)
    # fit_any refits when its previous fit is of other samples (here: one sample less)
    assert m.report is not other.report and m.report is not last_fit.report
    assert m.report.n_samples == part.n_samples
    same = rec.slice(drift["last_part_start"])
    other_settings = dataclasses.replace(PhysicalFitSettings(), c_a_starts=(0.5,))
    assert last_fit.matches(same.theta, same.d_w, PhysicalFitSettings())
    assert not last_fit.matches(same.theta, same.d_w, other_settings)
    filtered = dataclasses.replace(PhysicalFitSettings(), filter_model=True)
    assert not last_fit.matches(same.theta, same.d_w, filtered)
    assert isinstance(last_fit, PhysicalFit)


def test_a_drift_check_of_the_same_samples_takes_the_kept_fits(slipped_patient, slipped) -> None:
    rec, drift, last_fit = slipped
    again, fit = pt.cuff_drift_fits(load_recording(slipped_patient[1]["recording"]))
    assert fit is last_fit and again == drift and again is not drift  # a copy of the result
    again["moved"] = None  # the kept result is not the caller's
    assert pt.cuff_drift_fits(rec)[0] == drift
    # other samples: the same motion 1 s later, one sample less
    assert pt._kept_drift_check(rec.t + 1.0, rec.theta, rec.d_w) is None
    fewer = rec.slice(1)
    assert pt._kept_drift_check(fewer.t, fewer.theta, fewer.d_w) is None
