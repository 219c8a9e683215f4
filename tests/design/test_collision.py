"""Clearance (coal) on the URDF collision primitives: hand-computed cases, Fig. 2 poses, routes."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pinocchio as pin
import pytest

from tawex_pin.description.collision import (
    BAR_CAPSULE_RADIUS,
    CHECKED_PAIRS,
    CollisionShape,
    collision_shapes,
)
from tawex_pin.description.urdf import render
from tawex_pin.design.collision import body_placements, min_clearance, shape_distance
from tawex_pin.kinematics.closure import solve_closure
from tawex_pin.model import build_model
from tawex_pin.viewer.poses import POSES


def _capsule(name: str, R: np.ndarray, p: np.ndarray, r: float, length: float) -> CollisionShape:
    return CollisionShape(name, "link1", "capsule", R, p, radius=r, length=length)


def test_two_capsules_hand_computed():
    """Crossed capsules (x axis at z=0, y axis at z=h): distance h - r1 - r2; parallel ones:
    axis distance minus radii; an end-cap case: the distance between the cap centres."""
    I = np.eye(3)
    Rx = np.array([[0.0, 0, 1], [0, 1, 0], [-1, 0, 0]])  # local z along world x
    Ry = np.array([[1.0, 0, 0], [0, 0, 1], [0, -1, 0]])  # local z along world y
    a = _capsule("a", Rx, np.zeros(3), 0.005, 0.10)
    b = _capsule("b", Ry, np.zeros(3), 0.003, 0.08)
    d = shape_distance(a, I, np.zeros(3), b, I, np.array([0.0, 0.0, 0.030]))
    assert d == pytest.approx(0.030 - 0.005 - 0.003, abs=1e-9)
    c = _capsule("c", Rx, np.zeros(3), 0.003, 0.10)
    d = shape_distance(a, I, np.zeros(3), c, I, np.array([0.0, 0.025, 0.010]))
    assert d == pytest.approx(math.hypot(0.025, 0.010) - 0.008, abs=1e-9)
    # collinear, end to end: cap centres 0.05 + 0.02 + 0.05 apart along x
    e = _capsule("e", Rx, np.zeros(3), 0.004, 0.10)
    d = shape_distance(a, I, np.zeros(3), e, I, np.array([0.12, 0.0, 0.0]))
    assert d == pytest.approx(0.12 - 0.10 - 0.009, abs=1e-9)
    # overlapping: signed (negative) penetration
    d = shape_distance(a, I, np.zeros(3), b, I, np.array([0.0, 0.0, 0.006]))
    assert d == pytest.approx(0.006 - 0.008, abs=1e-6)


def _closed(params, rud_fe_deg):
    ta = np.radians(np.asarray(rud_fe_deg, float))
    sol = solve_closure(params, ta)
    return ta, sol.theta_e


def test_fig2_poses_of_the_paper_preset_are_collision_free(paper_params):
    for name, pose in POSES.items():
        ta, te = _closed(paper_params, pose)
        c = min_clearance(paper_params, ta[None], te[None])
        assert c.distance > 0.0, (name, c)


def _brute_force(params, ta, te):
    """Every checked primitive pair at every pose (no bounds)."""
    sh = collision_shapes(params)
    pl = body_placements(params, ta, te)
    best = np.inf
    for be, bh in CHECKED_PAIRS:
        for a in sh[be]:
            for b in sh[bh]:
                for i in range(ta.shape[0]):
                    best = min(best, shape_distance(a, pl[a.body][0][i], pl[a.body][1][i],
                                                    b, pl[b.body][0][i], pl[b.body][1][i]))
    return best


def test_pruned_minimum_equals_brute_force(paper_params):
    p = paper_params.with_overrides({"wrist.c_a": 0.6, "exo.d_y5": 0.01})
    poses = [(0, 0), (-30, 40), (20, -60), (-10, 70), (15, 30), (-35, -20)]
    sols = [_closed(p, q) for q in poses]
    ta = np.array([s[0] for s in sols])
    te = np.array([s[1] for s in sols])
    c = min_clearance(p, ta, te)
    assert c.distance == pytest.approx(_brute_force(p, ta, te), abs=1e-12)


def test_urdf_collision_geometry_gives_the_same_distances(paper_params):
    """Second route: the URDF's collision elements parsed by Pinocchio (capsules written as a
    cylinder plus two spheres) and pin.computeDistances give the same clearance."""
    params = paper_params.with_overrides({"wrist.c_a": 0.3})
    tm = build_model(params)
    text = render(params, "assembly")
    gm = pin.buildGeomFromUrdfString(tm.model, text, pin.GeometryType.COLLISION)
    n_items = sum(len(v) + sum(2 for s in v if s.shape == "capsule")
                  for v in collision_shapes(params).values())
    assert len(gm.geometryObjects) == n_items
    link_of = {o.name: tm.model.frames[o.parentFrame].name for o in gm.geometryObjects}
    body = {"forearm": "forearm", "carpal": "carpal", "hand": "hand", "exo_base": "exo_base",
            "exo_pan": "pan", "exo_link1": "link1", "exo_link2": "link2",
            "exo_link3": "link3", "exo_link4": "link4", "exo_link_joint": "link_joint"}
    checked = set(CHECKED_PAIRS)
    ids = list(range(len(gm.geometryObjects)))
    for i in ids:
        for j in ids:
            bi, bj = body[link_of[gm.geometryObjects[i].name]], body[link_of[
                gm.geometryObjects[j].name]]
            if (bi, bj) in checked:
                gm.addCollisionPair(pin.CollisionPair(i, j))
    gd = gm.createData()
    for pose in [(0.0, 0.0), (-20.0, 50.0), (10.0, -65.0)]:
        ta, te = _closed(params, pose)
        q = tm.q_from(ta, te)
        pin.computeDistances(tm.model, tm.data, gm, gd, q)
        d_pin = min(r.min_distance for r in gd.distanceResults)
        c = min_clearance(params, ta[None], te[None])
        assert c.distance == pytest.approx(d_pin, abs=1e-9)


def test_bar_capsules_follow_the_link_lengths(paper_params):
    long = paper_params.with_overrides({"exo.d_y3": 0.15})
    cap = [s for s in collision_shapes(long)["link1"] if s.shape == "capsule"]
    assert len(cap) == 1 and cap[0].length == pytest.approx(0.15)
    assert cap[0].radius == pytest.approx(BAR_CAPSULE_RADIUS)


def _random_shape(rng, name: str) -> CollisionShape:
    """A primitive of each kind with a random orientation and size (centred at the origin)."""
    kind = ["box", "sphere", "capsule", "cylinder"][rng.integers(4)]
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    R = q * np.sign(np.linalg.det(q))
    if kind == "box":
        return CollisionShape(name, "link1", "box", R, np.zeros(3),
                              size=rng.uniform(0.002, 0.08, 3))
    return CollisionShape(name, "link1", kind, R, np.zeros(3), radius=rng.uniform(0.002, 0.02),
                          length=rng.uniform(0.002, 0.1) if kind != "sphere" else 0.0)


def _columns(shapes, Rs, ps):
    """Terms, axes and centres of placed primitives as the bounds take them (one column each)."""
    from tawex_pin.design.collision import _shape_terms

    T = np.array([_shape_terms(s) for s in shapes]).T
    E = np.stack([R @ s.rotation for s, R in zip(shapes, Rs, strict=True)], axis=-1)
    c = np.stack([p + R @ s.translation for s, R, p in zip(shapes, Rs, ps, strict=True)], axis=-1)
    return T, E, c


def test_separation_bounds_never_exceed_coal_distance(rng):
    """Every bound the pruning uses is below coal's signed distance (separated, touching and
    overlapping primitives of every kind), within BOUND_MARGIN; the segment-box shortcut gives
    the same bound as the general route; and the refined bound of separated pairs is close."""
    from tawex_pin.design.collision import (
        BOUND_MARGIN,
        _segment_box_bound,
        _separation_bound,
    )

    m = 400
    a = [_random_shape(rng, f"a{k}") for k in range(m)]
    b = [_random_shape(rng, f"b{k}") for k in range(m)]
    I = [np.eye(3)] * m
    pa = [np.zeros(3)] * m
    pb = [rng.normal(size=3) * rng.uniform(0.0, 0.12) for _ in range(m)]
    d = np.array([shape_distance(a[k], I[k], pa[k], b[k], I[k], pb[k]) for k in range(m)])
    assert np.sum(d < 0) > 40 and np.sum(d > 0) > 40  # both regimes are exercised
    Ta, Ea, ca = _columns(a, I, pa)
    Tb, Eb, cb = _columns(b, I, pb)
    for steps in (0, 2):
        lb = _separation_bound(Ta, Ea, ca, Tb, Eb, cb, steps)
        assert np.all(lb - BOUND_MARGIN <= d), steps
    refined = _separation_bound(Ta, Ea, ca, Tb, Eb, cb, 8)
    far = d > 0.005
    assert np.median(d[far] - refined[far]) < 1e-4
    seg = np.array([s.shape in ("capsule", "cylinder") for s in a])
    box = np.array([s.shape == "box" for s in b])
    k = np.flatnonzero(seg & box)
    fast = _segment_box_bound(Ta[:, k], Ea[:, 2, k], ca[:, k], Tb[:, k], Eb[:, :, k], cb[:, k])
    ok = ~np.isnan(fast)
    assert ok.sum() > 10
    np.testing.assert_allclose(fast[ok], _separation_bound(Ta, Ea, ca, Tb, Eb, cb, 0)[k][ok],
                               rtol=0, atol=1e-12)


def _brute_force_cached(params, ta, te):
    """Every checked primitive pair at every pose through coal.distance, geometry built once."""
    import coal

    sh = collision_shapes(params)
    pl = body_placements(params, ta, te)
    req, res = coal.DistanceRequest(), coal.DistanceResult()
    best = np.inf
    for be, bh in CHECKED_PAIRS:
        for a in sh[be]:
            for b in sh[bh]:
                ga, gb = a.coal_geometry(), b.coal_geometry()
                (Ra, pa), (Rb, pb) = pl[a.body], pl[b.body]
                for i in range(ta.shape[0]):
                    Ta = coal.Transform3s(Ra[i] @ a.rotation, pa[i] + Ra[i] @ a.translation)
                    Tb = coal.Transform3s(Rb[i] @ b.rotation, pb[i] + Rb[i] @ b.translation)
                    res.clear()
                    best = min(best, coal.distance(ga, Ta, gb, Tb, req, res))
    return best


def test_pruned_minimum_equals_brute_force_over_an_envelope(rng):
    """The same check over 40 closed envelope poses of random wrists (some penetrate)."""
    from tawex_pin.description.params import load_preset
    from tawex_pin.design.populations import Population

    base = load_preset("paper")
    seen_negative = False
    for w in Population("random", 200, seed=2026).members([0, 3]):
        p = dataclasses.replace(base, wrist=w)
        poses = [(rng.uniform(-35, 22), rng.uniform(-60, 60)) for _ in range(40)]
        sols = [_closed(p, q) for q in poses]
        ta = np.array([s[0] for s in sols])
        te = np.array([s[1] for s in sols])
        brute = _brute_force_cached(p, ta, te)
        c = min_clearance(p, ta, te)
        assert c.distance == np.round(brute, 12)
        assert c.queries < 0.05 * 40 * sum(len(collision_shapes(p)[e]) * len(
            collision_shapes(p)[h]) for e, h in CHECKED_PAIRS)
        seen_negative |= brute < 0
    assert seen_negative
