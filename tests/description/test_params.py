"""Parameter validation: every invalid value named in the issue gives its error."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from tawex_pin.description.params import BodyInertia, ExoParams, WristParams, load_preset
from tawex_pin.exceptions import ParameterError, PresetError, TawexError


def test_paper_preset_matches_table1_and_eq32(paper_params):
    p = paper_params
    np.testing.assert_allclose(p.exo.d_1, [-0.068, 0.012, 0.0])
    assert p.exo.d_2[2] == pytest.approx(0.0215)
    assert p.exo.d_5[1] == pytest.approx(0.03) and p.exo.d_6[0] == pytest.approx(0.01)
    np.testing.assert_allclose(p.exo.d_7, [0.0, -0.03, -0.005])
    np.testing.assert_allclose(p.wrist.d_S1, [-0.0063, 0.070, -0.041])
    np.testing.assert_allclose(p.wrist.d_S3, [0.001, 0.062, 0.028])
    assert p.exo.torque_limit == 1.5
    exo_mass = sum(p.inertia[n].mass for n in ("exo_base", "pan", "link1", "link2", "link3",
                                                "link4", "link_joint"))
    assert exo_mass == pytest.approx(0.352, abs=1e-9)
    # the pan COM is moved by d_z,2 into L1 (facts sheet)
    np.testing.assert_allclose(p.inertia["pan"].com, [-0.00308, -0.01054, -0.00187 + 0.0215])


def test_authors_code_preset_differs_where_documented(authors_params, paper_params):
    a = authors_params
    np.testing.assert_allclose(a.exo.d_6, [0.01, 0.0, -0.025])
    np.testing.assert_allclose(a.wrist.R_S3, np.eye(3))  # ArmIMU2 has no rotation
    ang = np.degrees(np.arctan2(a.exo.R_7[1, 0], a.exo.R_7[0, 0]))
    assert ang == pytest.approx(10.0)  # the end frame is turned by +10 deg about z
    assert not np.allclose(a.inertia["pan"].com, paper_params.inertia["pan"].com)


def test_overrides_from_strings_and_aliases(paper_params):
    q = paper_params.with_overrides({"wrist.c_a": "0.5", "exo.d_y5": "0.02",
                                     "exo.d_6[2]": -0.025, "inertia.hand.mass": 0.7})
    assert q.wrist.c_a == 0.5 and q.exo.d_5[1] == 0.02 and q.exo.d_6[2] == -0.025
    assert q.inertia["hand"].mass == 0.7
    assert paper_params.wrist.c_a == 0.0  # original untouched
    assert "wrist.c_a=0.5" in q.name


def test_arrays_are_read_only(paper_params):
    with pytest.raises(ValueError):
        paper_params.exo.d_1[0] = 1.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        paper_params.wrist.c_a = 0.3  # type: ignore[misc]


@pytest.mark.parametrize(
    ("overrides", "field"),
    [
        ({"wrist.c_a": 1.5}, "wrist.c_a"),
        ({"wrist.c_a": -0.1}, "wrist.c_a"),
        ({"wrist.c_a": "nan"}, "wrist.c_a"),
        ({"exo.d_y5": "inf"}, "exo.d_y5"),
        ({"exo.d_1": [0.0, float("nan"), 0.0]}, "exo.d_1"),
        ({"exo.R_1": [[1, 0, 0], [0, 1, 0], [0, 0, 1.1]]}, "exo.R_1"),
        ({"exo.R_7": [[1, 0, 0], [0, 1, 0], [0, 0, -1]]}, "exo.R_7"),
        ({"wrist.R_S1": [[1, 0.1, 0], [0, 1, 0], [0, 0, 1]]}, "wrist.R_S1"),
        ({"inertia.hand.mass": 0.0}, "inertia.hand.mass"),
        ({"inertia.pan.mass": -1.0}, "inertia.pan.mass"),
        ({"inertia.link1.inertia": [[1e-4, 0, 0], [0, -1e-4, 0], [0, 0, 1e-4]]},
         "inertia.link1.inertia"),
        ({"inertia.link1.inertia": [[1e-4, 0, 0], [0, 1e-4, 0], [0, 0, 5e-4]]},
         "inertia.link1.inertia"),
        ({"exo.joint_lower": [0, 0, 0, 0, 0, 2.0], "exo.joint_upper": [1, 1, 1, 1, 1, 1]},
         "exo.joint_lower[5]"),
        ({"exo.torque_limit": 0}, "exo.torque_limit"),
        ({"exo.nonsense": 1}, "exo.nonsense"),
        ({"wrist.fe_range": [1.0, -1.0]}, "wrist.fe_range"),
        # YAML reads yes/on/true as booleans: never a silent 1.0
        ({"wrist.c_a": "yes"}, "wrist.c_a"),
        ({"dynamics.gravity": "true"}, "dynamics.gravity"),
        ({"exo.d_1": "[true, 0, 0]"}, "exo.d_1"),
        ({"wrist.rud_range": "[-0.5, on]"}, "wrist.rud_range"),
        # malformed values get ParameterError too (not a bare ValueError)
        ({"inertia.hand.inertia": "x"}, "inertia.hand.inertia"),
        ({"exo.R_1": "{axis_angle_deg: x}"}, "exo.R_1"),
        ({"exo.joint_upper": "x"}, "exo.joint_upper"),
    ],
)
def test_invalid_values_name_the_field(paper_params, overrides, field):
    with pytest.raises(ParameterError) as info:
        paper_params.with_overrides(overrides)
    assert info.value.field.startswith(field.split("[")[0])
    assert field.split("[")[0] in str(info.value)
    assert isinstance(info.value, TawexError)


def test_triangle_inequality_and_definiteness_direct():
    with pytest.raises(ParameterError, match="triangle"):
        BodyInertia(mass=1.0, com=[0, 0, 0], inertia=np.diag([1.0, 1.0, 2.5]), name="x")
    with pytest.raises(ParameterError, match="positive definite"):
        BodyInertia(mass=1.0, com=[0, 0, 0], inertia=np.diag([1.0, 0.0, 1.0]), name="x")
    with pytest.raises(ParameterError, match="symmetric"):
        BodyInertia(mass=1.0, com=[0, 0, 0], inertia=[[1, 0.1, 0], [0, 1, 0], [0, 0, 1]],
                    name="x")


def test_rotation_specs():
    e = ExoParams(R_1={"rpy_deg": [0, 0, 90]}, R_7={"axis_angle_deg": [0, 0, 1, 90]})
    np.testing.assert_allclose(e.R_1, e.R_7, atol=1e-15)
    np.testing.assert_allclose(e.R_1 @ [1, 0, 0], [0, 1, 0], atol=1e-15)
    with pytest.raises(ParameterError, match=r"exo\.R_2"):
        ExoParams(R_2={"quaternion": [0, 0, 0, 1]})


def test_wrist_coupling_matrix_eq33():
    S = WristParams(c_a=0.25).coupling
    np.testing.assert_allclose(S, [[0.75, 0], [0, 0.25], [0.25, 0], [0, 0.75]])


def test_unknown_preset():
    with pytest.raises(PresetError, match="not found"):
        load_preset("no-such-preset")


def test_dict_round_trip(paper_params):
    from tawex_pin.description.params import Params

    q = Params.from_dict(paper_params.to_dict())
    for sec in ("exo", "wrist", "dynamics"):
        a, b = getattr(q, sec), getattr(paper_params, sec)
        for f in dataclasses.fields(a):
            np.testing.assert_array_equal(np.asarray(getattr(a, f.name)),
                                          np.asarray(getattr(b, f.name)))
    for n, body in paper_params.inertia.bodies.items():
        np.testing.assert_array_equal(q.inertia[n].inertia, body.inertia)


@pytest.mark.parametrize(("text", "field"), [
    ("exo: 3\n", "exo"),
    ("inertia: 3\n", "inertia"),
    ("inertia:\n  hand: 3\n", "inertia.hand"),
    ("inertia:\n  hand: {com: [0, 0, 0]}\n", "inertia.hand"),
    ("inertia:\n  hand: {mass: 1, com_mm: [0, 0, 0], i_per_mass: [1, 2]}\n",
     "inertia.hand.i_per_mass"),
    ("bogus: 1\n", "bogus"),
])
def test_malformed_preset_file_names_the_field(tmp_path, text, field):
    p = tmp_path / "bad.yaml"
    p.write_text(text)
    with pytest.raises(ParameterError) as info:
        load_preset(p)
    assert info.value.field == field


def test_unreadable_preset_file(tmp_path):
    p = tmp_path / "binary.yaml"
    p.write_bytes(b"\xff\xfe\x00\x81")
    with pytest.raises(PresetError, match=r"binary\.yaml"):
        load_preset(p)
    p.write_text(":\n - : [\n")
    with pytest.raises(PresetError, match="not valid YAML"):
        load_preset(p)
