"""Wrist populations: per-member seeds, kinds, files."""

from __future__ import annotations

import json

import numpy as np
import pytest
import yaml

from tawex_pin.design.populations import (
    ANATOMICAL_RANGES,
    Population,
    anatomical_wrist,
    member_rng,
    population_from_spec,
)
from tawex_pin.exceptions import DataError, ParameterError
from tawex_pin.identification.data import wrist_to_dict


def _same(a, b) -> bool:
    return wrist_to_dict(a) == wrist_to_dict(b)


@pytest.mark.parametrize("kind", ["random", "anatomical"])
def test_member_is_the_same_whatever_the_size_and_order(kind):
    small = Population(kind, 5, seed=7)
    large = Population(kind, 300, seed=7)
    for i in range(5):
        assert _same(small.member(i), large.member(i))
    picked = large.members([250, 3, 17])
    assert _same(picked[1], small.member(3))
    assert _same(picked[0], large.members()[250])
    assert not _same(Population(kind, 5, seed=8).member(0), small.member(0))
    # the stream of member i is SeedSequence(seed).spawn(n)[i]
    child = np.random.SeedSequence(7).spawn(4)[3]
    assert np.array_equal(member_rng(7, 3).integers(0, 2**62, 4),
                          np.random.default_rng(child).integers(0, 2**62, 4))


def test_anatomical_ranges():
    ws = [anatomical_wrist(member_rng(1, i)) for i in range(200)]
    ca = np.array([w.c_a for w in ws])
    assert set(np.unique(ca)) == {0.0, 1.0} and 0.35 < ca.mean() < 0.65
    off = np.array([w.d_S2[1] for w in ws])
    lo, hi = ANATOMICAL_RANGES["axis_offset"]
    assert off.min() >= lo and off.max() <= hi and off.max() > 0.8 * hi
    for w in ws:  # neutral hand-IMU orientation kept
        np.testing.assert_allclose(w.R_S1 @ w.R_S2 @ w.R_S3, np.eye(3), atol=1e-12)
        skew = np.degrees(np.arccos(np.clip(w.R_S2[0, 0], -1, 1)))
        assert skew <= 30.0 + 1e-9


def test_file_populations_round_trip(tmp_path):
    ws = Population("random", 3, seed=2).members()
    js = tmp_path / "w.json"
    js.write_text(json.dumps([wrist_to_dict(w) for w in ws]))
    ym = tmp_path / "w.yaml"
    ym.write_text(yaml.safe_dump({"wrists": [wrist_to_dict(w) for w in ws]}))
    for f in (js, ym):
        pop = population_from_spec(str(f))
        assert pop.kind == "file" and pop.size == 3
        assert all(_same(a, b) for a, b in zip(pop.members(), ws, strict=True))
    lst = Population.from_wrists(ws)
    assert _same(lst.member(2), ws[2])


def test_bad_specs_raise_one_line_errors(tmp_path):
    with pytest.raises(ParameterError, match="size"):
        population_from_spec("random:abc")
    with pytest.raises(ParameterError, match=r"population\.size"):
        population_from_spec("random:0")
    with pytest.raises(ParameterError, match="expected random"):
        population_from_spec("gaussian:3")
    with pytest.raises(DataError, match="no such"):
        population_from_spec(str(tmp_path / "missing.json"))
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps([{"c_a": 2.0}]))
    with pytest.raises(DataError, match="c_a"):
        population_from_spec(str(bad))
    with pytest.raises(ParameterError, match="outside"):
        Population("random", 3).member(3)


def test_population_from_a_fitted_model(tmp_path):
    """A save_model file gives one wrist whose transform matches the fit's ball-joint term."""
    from tawex_pin.description.params import WristParams
    from tawex_pin.identification.fit import fit_wrist, save_model
    from tawex_pin.identification.synth import random_trajectory, render_recording
    from tawex_pin.kinematics.wrist import wrist_transform

    rng = np.random.default_rng(3)
    truth = WristParams()  # a ball joint: exactly representable by F_d,1
    rec = render_recording(truth, random_trajectory(rng, duration=4.0, rate=50.0))
    path = save_model(fit_wrist(rec, strict=False), tmp_path / "fit.json")
    pop = population_from_spec(str(path))
    assert pop.size == 1
    w = pop.member(0)
    fit = json.loads(path.read_text())
    ta = np.radians([[10.0, -20.0], [-15.0, 30.0], [0.0, 0.0]])
    R, d = wrist_transform(w, ta)
    # the ball-joint term F_d,1 = p_d1 + R p_d2 holds exactly on the converted wrist
    p_d2 = w.R_S1 @ w.d_S3
    np.testing.assert_allclose(d - R @ p_d2, np.broadcast_to(w.d_S1, d.shape), atol=1e-14)
    np.testing.assert_allclose(R[-1], np.eye(3), atol=1e-14)
    # and the fit recovers the true centre and hand offset
    np.testing.assert_allclose(w.d_S1, truth.d_S1, atol=1e-6)
    np.testing.assert_allclose(p_d2, truth.d_S3, atol=1e-6)
    assert fit["format"]
