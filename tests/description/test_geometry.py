"""Visual primitives of the URDFs: well-formed, sized from the parameters, clear of the body."""

from __future__ import annotations

import xml.dom.minidom

import numpy as np
import pinocchio as pin
import pytest

from tawex_pin import viewer as viz
from tawex_pin.description import urdf
from tawex_pin.description.geometry import (
    EXO_ITEMS,
    FOREARM_PAD,
    HAND_PAD,
    MATERIALS,
    SKIN_ITEMS,
    visual_items,
)
from tawex_pin.description.params import BODY_NAMES, EXO_JOINT_AXES
from tawex_pin.model import build_model

AXES = {"x": np.array([1.0, 0, 0]), "y": np.array([0.0, 1, 0]), "z": np.array([0.0, 0, 1])}


def _vec(s: str) -> np.ndarray:
    return np.array([float(v) for v in s.split()])


def _rot(item: dict[str, str]) -> np.ndarray:
    return pin.rpy.rpyToMatrix(_vec(item["rpy"]))


def _by_name(items: list[dict[str, str]], name: str) -> dict[str, str]:
    (it,) = [i for i in items if i["name"] == name]
    return it


def test_every_body_has_well_formed_items(paper_params):
    items = visual_items(paper_params)
    assert set(items) == set(BODY_NAMES)
    for body, lst in items.items():
        assert lst, f"{body} has no visual"
        names = [i["name"] for i in lst]
        assert len(names) == len(set(names)), f"duplicate names in {body}"
        for it in lst:
            assert all(isinstance(v, str) for v in it.values())
            assert it["material"].removeprefix("tawex_") in MATERIALS
            assert _vec(it["xyz"]).shape == (3,) and _vec(it["rpy"]).shape == (3,)
            if it["shape"] == "box":
                assert np.all(_vec(it["size"]) > 0)
            elif it["shape"] == "cylinder":
                assert float(it["radius"]) > 0 and float(it["length"]) > 0
            else:
                assert it["shape"] == "sphere" and float(it["radius"]) > 0


def test_urdf_carries_the_visuals(paper_params):
    doc = xml.dom.minidom.parseString(urdf.render(paper_params, "assembly"))
    n_visual = {link.getAttribute("name"): len(link.getElementsByTagName("visual"))
                for link in doc.getElementsByTagName("link")}
    items = visual_items(paper_params)
    assert n_visual["forearm"] == len(items["forearm"])
    assert n_visual["exo_link2"] == len(items["link2"])
    assert not doc.getElementsByTagName("mesh"), "no meshes"


@pytest.mark.parametrize(("key", "body", "bar"), [("exo.d_y3", "link1", "bar_2"),
                                                  ("exo.d_y4", "link2", "bar_3"),
                                                  ("exo.d_y5", "link3", "bar_4")])
def test_longer_link_gives_longer_bar(paper_params, key, body, bar):
    base = paper_params
    longer = base.with_overrides({key: 0.15 if key != "exo.d_y5" else 0.05})
    b0 = _by_name(visual_items(base)[body], bar)
    b1 = _by_name(visual_items(longer)[body], bar)
    L0, L1 = _vec(b0["size"])[2], _vec(b1["size"])[2]
    name, idx = key.split(".")[1][:-1], int(key[-1])
    assert L0 == pytest.approx(np.linalg.norm(getattr(base.exo, f"d_{idx}")), abs=1e-9)
    assert L1 == pytest.approx(np.linalg.norm(getattr(longer.exo, f"d_{idx}")), abs=1e-9)
    assert L1 > L0 and name == "d_y"
    # and the URDF the model is parsed from has the longer box
    doc = xml.dom.minidom.parseString(urdf.render(longer, "assembly"))
    sizes = [_vec(b.getAttribute("size"))[2] for b in doc.getElementsByTagName("box")]
    assert any(abs(s - L1) < 1e-9 for s in sizes)


def test_bars_join_consecutive_joint_origins(paper_params):
    items = visual_items(paper_params)
    keys = ("exo_base", "pan", "link1", "link2", "link3", "link4", "link_joint")
    for k, body in enumerate(keys):
        d = np.asarray(paper_params.exo.translations[k])
        bars = [i for i in items[body] if i["name"] == f"bar_{k}"]
        if np.linalg.norm(d) < 1e-4:
            assert not bars
            continue
        (b,) = bars
        np.testing.assert_allclose(_vec(b["xyz"]), d / 2, atol=1e-9)
        np.testing.assert_allclose(_rot(b)[:, 2], d / np.linalg.norm(d), atol=1e-8)


def test_joint_cylinders_lie_along_the_joint_axes(paper_params):
    items = visual_items(paper_params)
    keys = ("pan", "link1", "link2", "link3", "link4", "link_joint")
    for i in range(2, 6):
        j = _by_name(items[keys[i]], f"joint_{i + 1}")
        np.testing.assert_allclose(np.abs(_rot(j)[:, 2]), AXES[EXO_JOINT_AXES[i]], atol=1e-9)
        c = _vec(j["xyz"])  # on the axis through the joint origin
        np.testing.assert_allclose(c - (c @ AXES[EXO_JOINT_AXES[i]]) * AXES[EXO_JOINT_AXES[i]],
                                   0.0, atol=1e-12)
        assert abs(c @ AXES[EXO_JOINT_AXES[i]]) < float(j["length"]) / 2
    for i, parent in ((0, "exo_base"), (1, "pan")):
        a = _by_name(items[parent], f"actuator_{i + 1}")
        np.testing.assert_allclose(np.abs(_rot(a)[:, 2]), AXES[EXO_JOINT_AXES[i]], atol=1e-9)


def test_body_shapes_follow_the_wrist_parameters(paper_params):
    deeper = paper_params.with_overrides({"wrist.d_S1": [-0.0063, 0.07, -0.051]})
    r0 = float(_by_name(visual_items(paper_params)["forearm"], "forearm_0")["radius"])
    r1 = float(_by_name(visual_items(deeper)["forearm"], "forearm_0")["radius"])
    assert r1 > r0
    # forearm axis passes through the wrist centre; hand dorsum a pad below A2
    f0 = _by_name(visual_items(deeper)["forearm"], "forearm_0")
    np.testing.assert_allclose(_vec(f0["xyz"])[[0, 2]], [-0.0063, -0.051])
    palm = _by_name(visual_items(paper_params)["hand"], "palm")
    top = _vec(palm["xyz"])[2] + _vec(palm["size"])[2] / 2
    assert top == pytest.approx(-HAND_PAD)
    assert FOREARM_PAD > 0


def _skin_exo_pairs(model):
    gm = viz.visual_model(model)
    items = visual_items(model.params)
    skin, exo = set(), set()
    for link, body in viz.LINK_TO_BODY.items():
        for it in items[body]:
            if it["name"].startswith(SKIN_ITEMS):
                skin.add(f"{link}_{it['name']}")
            elif it["name"].startswith(EXO_ITEMS):
                exo.add(f"{link}_{it['name']}")
    names = [g.name for g in gm.geometryObjects]
    mats = viz.visual_materials(model, gm)
    assert {mats[n] for n in skin} == {"skin"}
    assert len(skin) >= 10 and len(exo) >= 12 and skin | exo <= set(names)
    for i, a in enumerate(names):
        for j, b in enumerate(names):
            if a in skin and b in exo:
                gm.addCollisionPair(pin.CollisionPair(i, j))
    return gm, names


@pytest.mark.parametrize("preset", ["paper", "authors-code"])
def test_no_link_passes_through_forearm_or_hand(preset):
    """At the five Fig. 2 poses no exo bar, joint or actuator touches the skin primitives."""
    model = build_model(preset)
    gm, names = _skin_exo_pairs(model)
    gd = pin.GeometryData(gm)
    data = model.model.createData()
    for name in viz.FIG2_POSES:
        p = viz.solve_pose(model, name)
        pin.computeDistances(model.model, data, gm, gd, p.q)
        d = [(gd.distanceResults[k].min_distance, names[cp.first], names[cp.second])
             for k, cp in enumerate(gm.collisionPairs)]
        dmin = min(d)
        assert dmin[0] > 0.001, f"{preset} {name}: {dmin}"


def test_rpy_of_the_visuals_reproduces_the_rotation():
    """The URDF roll-pitch-yaw (one helper, tawex_pin.rotations.rpy_from_matrix) gives back R,
    at gimbal lock too."""
    from tawex_pin.rotations import exp3, matrix_from_euler_zyx, rpy_from_matrix

    rng = np.random.default_rng(5)
    mats = [exp3(rng.normal(size=3)) for _ in range(50)]
    mats += [matrix_from_euler_zyx(np.array([0.3, s * np.pi / 2, -0.7])) for s in (1, -1)]
    for R in mats:
        r, p, y = rpy_from_matrix(R)
        np.testing.assert_allclose(matrix_from_euler_zyx(np.array([r, p, y])), R, atol=1e-12)
