"""Input-Jacobian measures and the Fig. 5 findings."""

from __future__ import annotations

import numpy as np
import pytest

from tawex_pin.exceptions import ParameterError
from tawex_pin.kinematics.workspace import (
    FIG5_CASES,
    WorkspaceMap,
    envelope_radius,
    fig5_maps,
    jacobian_metrics,
    point_analysis,
    workspace_map,
)
from tawex_pin.scenarios.fig5 import fig5_findings


def test_metrics_against_numpy(rng):
    J = rng.normal(size=(200, 2, 2))
    m = jacobian_metrics(J)
    ev = np.sort(np.abs(np.linalg.eigvals(J)), axis=-1)
    np.testing.assert_allclose(m["eigenvalues_abs"], ev, rtol=1e-12)
    np.testing.assert_allclose(m["gamma"], ev[:, 0] / ev[:, 1], rtol=1e-12)
    s = np.linalg.svd(J, compute_uv=False)
    np.testing.assert_allclose(m["sigma_ratio"], s[:, 1] / s[:, 0], rtol=1e-12)


def test_complex_pair_scores_gamma_one_but_sigma_shows_conditioning():
    # a nearly singular rotation-like matrix: complex eigenvalues of equal modulus
    J = np.array([[0.0, -1.0], [1e-4, 0.0]])
    m = jacobian_metrics(J)
    assert bool(m["complex_pair"]) and float(m["gamma"]) == pytest.approx(1.0)
    assert float(m["sigma_ratio"]) < 1e-3
    d = jacobian_metrics(np.diag([0.1, 1.0]))
    assert float(d["gamma"]) == pytest.approx(0.1) and float(d["kappa1"]) == pytest.approx(0.1)


def test_envelope_contour():
    assert envelope_radius(0.0, np.radians(65.0)) == pytest.approx(1.0)
    assert envelope_radius(np.radians(25.0), 0.0) == pytest.approx(1.0)
    assert envelope_radius(np.radians(-40.0), 0.0) == pytest.approx(1.0)
    assert envelope_radius(np.radians(-30.0), 0.0) < 1.0 < envelope_radius(np.radians(30.0), 0)


def test_point_analysis_matches_map(paper_params):
    m = workspace_map(paper_params, step_deg=5.0)
    i, j = 20, 9
    p = point_analysis(paper_params, np.array([m.rud[j], m.fe[i]]))
    assert p.gamma == pytest.approx(m.gamma[i, j], rel=1e-9)
    np.testing.assert_allclose(p.J_eps_u, m.J_eps_u[i, j], atol=1e-10)
    assert p.closure_residual < 1e-10


def test_fig5_findings_hold(paper_params):
    maps = fig5_maps(paper_params, step_deg=1.0)
    assert set(maps) == set(FIG5_CASES)
    summary = {k: m.summary() for k, m in maps.items()}
    for s in summary.values():
        assert s["n_points"] == 171 * 76 and s["n_invalid"] == 0
        assert s["max_closure_residual"] < 1e-10
    findings = fig5_findings(summary)
    assert all(findings.values()), findings


def test_map_save_load(tmp_path, paper_params):
    m = workspace_map(paper_params, step_deg=10.0)
    m2 = WorkspaceMap.load_npz(m.save_npz(tmp_path / "m.npz"))
    np.testing.assert_array_equal(m.gamma, m2.gamma)
    assert m2.summary() == m.summary()


def test_bad_step(paper_params):
    with pytest.raises(ParameterError, match="step"):
        workspace_map(paper_params, step_deg=0.0)


def test_bad_ranges(paper_params):
    for rud in ((30.0, -45.0), (float("nan"), 30.0)):
        with pytest.raises(ParameterError, match="rud_range_deg"):
            workspace_map(paper_params, 5.0, rud_range_deg=rud)
    with pytest.raises(ParameterError, match="fe_range_deg"):
        workspace_map(paper_params, 5.0, fe_range_deg=(0.0, float("inf")))


def test_save_npz_writes_the_given_path_and_load_checks(tmp_path, paper_params):
    from tawex_pin.exceptions import DataError

    m = workspace_map(paper_params, step_deg=25.0)
    p = m.save_npz(tmp_path / "map")  # no suffix: numpy alone would write map.npz
    assert p == tmp_path / "map" and p.is_file()
    assert [x.name for x in tmp_path.iterdir()] == ["map"]
    np.testing.assert_array_equal(WorkspaceMap.load_npz(p).gamma, m.gamma)
    (tmp_path / "junk.npz").write_text("not a zip")
    with pytest.raises(DataError, match=r"junk\.npz"):
        WorkspaceMap.load_npz(tmp_path / "junk.npz")
    np.savez(tmp_path / "other.npz", x=np.zeros(2))
    with pytest.raises(DataError, match="missing"):
        WorkspaceMap.load_npz(tmp_path / "other.npz")


def test_fig5_findings_without_numbers_are_unknown(paper_params):
    """A grid too coarse to put points in the envelope: findings None, not a crash."""
    maps = fig5_maps(paper_params, step_deg=80.0)
    findings = fig5_findings({k: m.summary() for k, m in maps.items()})
    assert findings["b_satisfying_in_envelope"] is None
    assert findings["a_poor_region_reaches_into_envelope"] is None
