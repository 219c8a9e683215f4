"""The cache of MuscleTracking's feedforward tables: bitwise the rows computed afresh."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from scipy.interpolate import CubicSpline

from tawex_pin import human
from tawex_pin.kinematics import StackedExo, StackedWrist, closure_batch, has_closed_form
from tawex_pin.model import TawexModel, build_model
from tawex_pin.references import augmentation_reference


def _fresh_rows(u: human.MuscleTracking, t_end: float) -> np.ndarray:
    """The route of ``prepare`` written out: every row solved here, on its own, from its
    closed-form θ_e (a batch of one point), and the spline through them (its coefficients)."""
    dt = 1.0 / u.table_rate
    times = np.arange(int(np.ceil(t_end / dt)) + 3) * dt
    p = u.tm.params
    assert has_closed_form(p.exo)
    ex, wr = StackedExo.from_params([p.exo]), StackedWrist.from_params([p.wrist])
    rows = []
    for t in times:
        b = closure_batch(ex, wr, np.asarray(u.reference(float(t))[0], float)[None])
        assert b.valid[0, 0]
        uu, M, _ = u.reference_point(float(t), b.theta_e[0, 0])
        rows.append(np.r_[uu, M.ravel()])
    return np.asarray(CubicSpline(times, np.array(rows), axis=0).c)


def _table(tm: TawexModel, t_end: float, reference=augmentation_reference) -> np.ndarray:
    u = human.MuscleTracking(tm, reference)
    u.prepare(t_end)
    return np.asarray(u._spline.c)


def test_cached_rows_are_the_fresh_rows(paper_params) -> None:
    """Fresh, served from a longer entry, extended from a shorter one: the same spline, to
    the bit, as the old route's."""
    tm = build_model(paper_params.with_overrides({"wrist.c_a": 0.37}))
    human.clear_feedforward_cache()
    ref = {T: _fresh_rows(human.MuscleTracking(tm, augmentation_reference), T)
           for T in (0.05, 0.12)}
    a = _table(tm, 0.05)  # fresh (empty cache)
    b = _table(tm, 0.12)  # extended from the 0.05 s entry
    c = _table(build_model(paper_params.with_overrides({"wrist.c_a": 0.37})), 0.05)  # prefix
    assert np.array_equal(a, ref[0.05]) and np.array_equal(c, ref[0.05])
    assert np.array_equal(b, ref[0.12])


def test_other_content_is_not_served(paper_params) -> None:
    """Other parameters, a model changed in place, another reference or hold pose: other
    tables, never the cached one."""
    human.clear_feedforward_cache()
    tm = build_model(paper_params.with_overrides({"wrist.c_a": 0.37}))
    base = _table(tm, 0.03)
    other = build_model(paper_params.with_overrides({"wrist.c_a": 0.5}))
    assert human.model_fingerprint(other) != human.model_fingerprint(tm)
    assert np.array_equal(_table(other, 0.03),
                          _fresh_rows(human.MuscleTracking(other, augmentation_reference), 0.03))
    fp = human.model_fingerprint(tm)
    same = build_model(paper_params.with_overrides({"wrist.c_a": 0.37}).with_overrides(
        {"wrist.c_a": 0.37}))  # another name ("...+wrist.c_a=0.37+wrist.c_a=0.37"), same content
    assert same.params.name != tm.params.name and human.model_fingerprint(same) == fp
    jid = tm.model.getJointId(tm.model.names[-1])
    old = tm.model.inertias[jid].copy()
    try:
        tm.model.inertias[jid] = old + pin.Inertia(0.1, np.zeros(3), 1e-3 * np.eye(3))
        assert human.model_fingerprint(tm) != fp
        changed = _table(tm, 0.03)
        assert not np.array_equal(changed, base)
        assert np.array_equal(changed,
                              _fresh_rows(human.MuscleTracking(tm, augmentation_reference), 0.03))
    finally:
        tm.model.inertias[jid] = old
    assert human.model_fingerprint(tm) == fp

    def slow(t: float) -> tuple[np.ndarray, ...]:
        return augmentation_reference(t, amplitude=(0.1, 0.2))

    assert not np.array_equal(_table(tm, 0.03, slow), base)
    u = human.MuscleTracking(tm, augmentation_reference,
                             hold_pose=pin.SE3(np.eye(3), np.array([0.0, 0.0, 0.01])))
    u.prepare(0.03)
    assert not np.array_equal(np.asarray(u._spline.c), base)
    assert np.array_equal(_table(tm, 0.03), base)


def test_cache_is_bounded(paper_params, monkeypatch: pytest.MonkeyPatch) -> None:
    """The oldest entry goes when the cache is full."""
    monkeypatch.setattr(human, "FEEDFORWARD_CACHE_SIZE", 1)
    human.clear_feedforward_cache()
    for c_a in (0.2, 0.4):
        _table(build_model(paper_params.with_overrides({"wrist.c_a": c_a})), 0.02)
    assert len(human._feedforward_cache) == 1


def test_without_closed_form_rows_follow_the_previous_row(paper_params,
                                                           monkeypatch: pytest.MonkeyPatch) -> None:
    """An exoskeleton without the closed form: each row is solved from the previous row's
    θ_e (the route before the closed-form guesses): rows (the splines' values at the knots,
    ``c[-1]``) within 1e-10 of the closed-form ones."""
    tm = build_model(paper_params.with_overrides({"wrist.c_a": 0.37}))
    human.clear_feedforward_cache()
    closed = _table(tm, 0.03)
    human.clear_feedforward_cache()
    monkeypatch.setattr(human, "has_closed_form", lambda exo: False)
    u = human.MuscleTracking(tm, augmentation_reference)
    times = np.arange(6) * 0.01
    rows, th = [], None
    for t in times:
        uu, M, th = u.reference_point(float(t), th)
        rows.append(np.r_[uu, M.ravel()])
    chain = np.asarray(CubicSpline(times, np.array(rows), axis=0).c)
    table = _table(tm, 0.03)
    assert np.array_equal(table, chain)
    assert np.allclose(table[-1], closed[-1], rtol=0.0, atol=1e-10)
    assert not np.array_equal(table, closed)


def test_rows_outside_the_range_take_the_closure_with_its_warning(paper_params) -> None:
    """A row the closure warns about (θ_r outside the examined range) is solved by the closure
    itself from its closed-form guess, with the warning; the rows are the fresh ones."""
    from tawex_pin.exceptions import TawexWarning

    tm = build_model(paper_params.with_overrides({"wrist.c_a": 0.37}))
    fe_hi = tm.params.wrist.fe_range[1]

    def beyond(t: float) -> tuple[np.ndarray, ...]:
        return np.array([0.0, fe_hi - 0.02 + t]), np.array([0.0, 1.0]), np.zeros(2)

    human.clear_feedforward_cache()
    with pytest.warns(TawexWarning, match="outside the examined range"):
        table = _table(tm, 0.03, beyond)
    with pytest.warns(TawexWarning, match="outside the examined range"):
        fresh = _fresh_rows(human.MuscleTracking(tm, beyond), 0.03)
    assert np.array_equal(table, fresh)
