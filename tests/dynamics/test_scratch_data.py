"""The reference routes' reused ``pin.Data`` and constraint sets (``reduction._scratch_data``,
``_scratch_constraints``): bitwise the results of fresh ones per call, over a sequence of
states, models and hold options that leaves every kind of stale content in them."""

from __future__ import annotations

import dataclasses

import numpy as np
from helpers.dynamics_fixtures import random_closed_state

from tawex_pin import dynamics as dy
from tawex_pin.dynamics import reduction


def _arrays(x):
    if dataclasses.is_dataclass(x):
        return [a for f in dataclasses.fields(x) for a in _arrays(getattr(x, f.name))]
    if isinstance(x, tuple):
        return [a for y in x for a in _arrays(y)]
    if isinstance(x, np.ndarray):
        return [x]
    return [np.asarray(x)] if isinstance(x, float) else []


def _calls(models, rng):
    out = []
    for k in range(6):
        tm = models[k % len(models)]
        hold = bool(k % 2)
        q, v = random_closed_state(tm, rng, hold, floating_base=not hold)
        out.append(lambda tm=tm, q=q, v=v, hold=hold: (
            reduction.constraint_terms(tm, q, v, hold_forearm=hold),
            reduction.subsystem_dynamics(tm, q, v),
            dy.coupled_dynamics(tm, q, v, hold_forearm=hold),
            dy.wrist_error_system(tm, q, hold_forearm=hold),
            reduction.project_velocity(tm, q, v, hold),
            dy.inverse_dynamics(tm, q, v, np.r_[0.3, -0.2, np.zeros(6)], hold_forearm=hold)))
    return out


def test_reused_data_gives_the_fresh_data_results(coupled_model, paper_model, monkeypatch):
    models = [coupled_model, paper_model]
    calls = _calls(models, np.random.default_rng(5))
    reused = [_arrays(c()) for c in calls]
    monkeypatch.setattr(reduction, "_scratch_data", lambda model: model.createData())
    monkeypatch.setattr(reduction, "_scratch_constraints",
                        lambda tm, hold, alpha, pose: tm.constraint_set(hold, alpha, pose))
    fresh = [_arrays(c()) for c in calls]
    n = 0
    for a, b in zip(reused, fresh, strict=True):
        assert len(a) == len(b)
        for x, y in zip(a, b, strict=True):
            assert x.shape == y.shape and np.array_equal(x, y, equal_nan=True)
            n += 1
    assert n > 100


def test_scratch_is_per_model_and_bounded(paper_model, coupled_model, monkeypatch):
    reduction._scratch_data(paper_model.model)
    monkeypatch.setattr(reduction._scratch, "d", None)  # this thread's cache, empty
    d1 = reduction._scratch_data(paper_model.model)
    assert reduction._scratch_data(paper_model.model) is d1
    monkeypatch.setattr(reduction, "_SCRATCH_MODELS", 1)
    d2 = reduction._scratch_data(coupled_model.model)  # a second model: the first is dropped
    assert d2 is not d1 and len(reduction._scratch.d) == 1
    assert reduction._scratch_data(paper_model.model) is not d1  # a new one
