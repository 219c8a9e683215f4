"""The Pinocchio model of the generated URDF against a direct product of Table 1 / Eq. 31."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from helpers.reference_kinematics import eq31, table1_chain

from tawex_pin.exceptions import ModelError
from tawex_pin.model import FRAME_NAMES, build_model, load_closure_file


def _rel(m, q, a, b):
    pin.framesForwardKinematics(m.model, m.data, q)
    return (m.data.oMf[m.frame_ids[a]].inverse() * m.data.oMf[m.frame_ids[b]]).homogeneous


def test_fk_equals_direct_product(coupled_model, rng):
    m = coupled_model
    for _ in range(20):
        theta_a = rng.uniform(-1.2, 1.2, 2)
        theta_e = rng.uniform(-np.pi, np.pi, 6)
        base = pin.SE3.Random()
        q = m.q_from(theta_a, theta_e, base)
        np.testing.assert_allclose(_rel(m, q, "A1", "A2"), eq31(m.params.wrist, theta_a),
                                   atol=1e-12)
        chain = table1_chain(m.params.exo, theta_e)
        for i in range(6):
            np.testing.assert_allclose(_rel(m, q, "E1", f"L{i + 1}"), chain[i], atol=1e-12)
        np.testing.assert_allclose(_rel(m, q, "E1", "E2"), chain[6], atol=1e-12)
        pin.framesForwardKinematics(m.model, m.data, q)
        np.testing.assert_allclose(m.data.oMf[m.frame_ids["A1"]].homogeneous, base.homogeneous,
                                   atol=1e-12)


def test_fk_authors_code_preset(authors_params, rng):
    m = build_model(authors_params)
    theta_a, theta_e = rng.uniform(-1, 1, 2), rng.uniform(-2, 2, 6)
    q = m.q_from(theta_a, theta_e)
    np.testing.assert_allclose(_rel(m, q, "A1", "A2"), eq31(m.params.wrist, theta_a),
                               atol=1e-12)
    np.testing.assert_allclose(_rel(m, q, "E1", "E2"), table1_chain(m.params.exo, theta_e)[6],
                               atol=1e-12)


def test_model_structure(paper_model):
    m = paper_model
    assert (m.model.nq, m.model.nv) == (24, 22)
    assert set(FRAME_NAMES) <= set(m.frame_ids)
    assert set(m.constraint_models) == {"fixture_base", "fixture_end", "forearm_hold"}
    for cm in m.constraint_models.values():
        assert cm.type == pin.ContactType.CONTACT_6D
        assert cm.reference_frame == pin.ReferenceFrame.LOCAL
    np.testing.assert_allclose(m.model.gravity.linear, [0, 0, -9.8067])
    # P maps reduced velocities onto the coupled wrist joints
    assert m.P.shape == (22, 20)
    np.testing.assert_allclose(m.P[m.v_wrist][:, 6:8], m.S)
    total = sum(i.mass for i in m.model.inertias)
    assert total == pytest.approx(sum(b.mass for b in m.params.inertia.bodies.values()))


def test_constraint_set_copies_and_baumgarte(paper_model):
    cms, _ = paper_model.constraint_set(hold_forearm=True, baumgarte=10.0)
    assert [c.name for c in cms] == ["fixture_base", "fixture_end", "forearm_hold"]
    b = cms[0].m_baumgarte_parameters
    assert float(np.ravel(b.Kp)[0]) == pytest.approx(100.0)
    assert float(np.ravel(b.Kd)[0]) == pytest.approx(20.0)
    # the stored models are untouched
    assert float(np.ravel(paper_model.constraint_models["fixture_base"]
                          .m_baumgarte_parameters.Kp)[0]) != pytest.approx(100.0)


def test_closure_side_file_round_trip(tmp_path, paper_params):
    from tawex_pin.description import urdf

    urdf.write(paper_params, tmp_path)
    spec = load_closure_file(tmp_path / "tawex_assembly.closures.yaml")
    m = build_model(paper_params, closures=spec)
    np.testing.assert_allclose(m.S, paper_params.wrist.coupling)
    bad = tmp_path / "bad.yaml"
    bad.write_text("format: other/1\n")
    with pytest.raises(ModelError, match="not a tawex-closures/1"):
        load_closure_file(bad)
    spec["couplings"][0]["matrix"] = [[1, 0], [0, 0], [0, 0], [0, 0]]
    with pytest.raises(ModelError, match="rank 2"):
        build_model(paper_params, closures=spec)


def test_closure_file_errors_are_model_errors(tmp_path, paper_params):
    from tawex_pin.description import urdf

    bad = tmp_path / "broken.yaml"
    bad.write_text("format: tawex-closures/1\nclosures: [\n")
    with pytest.raises(ModelError, match="cannot read"):
        load_closure_file(bad)
    urdf.write(paper_params, tmp_path)
    good = load_closure_file(tmp_path / "tawex_assembly.closures.yaml")
    import copy

    spec = copy.deepcopy(good)
    del spec["closures"][1]["frame2"]
    with pytest.raises(ModelError, match=r"closures\[1\] misses \['frame2'\]"):
        build_model(paper_params, closures=spec)
    spec = copy.deepcopy(good)
    spec["couplings"] = []
    with pytest.raises(ModelError, match="exactly one coupling named 'wrist'"):
        build_model(paper_params, closures=spec)


def test_closure_file_must_match_the_parameters(tmp_path, paper_params):
    """A side file of another c_a or damping would silently disagree with the kinematics,
    the solver choice and the damping, which all read the parameters."""
    import copy

    from tawex_pin.description import urdf

    urdf.write(paper_params.with_overrides({"wrist.c_a": 0.5}), tmp_path)
    spec = load_closure_file(tmp_path / "tawex_assembly.closures.yaml")
    with pytest.raises(ModelError, match="does not match"):
        build_model(paper_params, closures=spec)  # the file says c_a = 0.5, params 0
    m = build_model(paper_params.with_overrides({"wrist.c_a": 0.5}), closures=spec)
    np.testing.assert_allclose(m.S, [[0.5, 0], [0, 0.5], [0.5, 0], [0, 0.5]])
    damped = copy.deepcopy(spec)
    damped["couplings"][0]["coordinate_damping"] = [0.3, 0.3]
    with pytest.raises(ModelError, match="coordinate_damping"):
        build_model(m.params, closures=damped)
    damped = copy.deepcopy(spec)
    damped["base_damping"] = 1.0
    with pytest.raises(ModelError, match="base_damping"):
        build_model(m.params, closures=damped)
