"""Closed-form closure (issue 11): equal to the Newton continuation, populations equal single maps,
Newton fallback outside the structure."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from helpers.reference_kinematics import angle_diff, random_fig5_population

from tawex_pin.description.params import load_preset
from tawex_pin.exceptions import ClosureError, ParameterError
from tawex_pin.identification.synth import random_rotation, random_wrist
from tawex_pin.kinematics import closed_form as cf
from tawex_pin.kinematics.closure import (
    closure_residual,
    resolve_closure_method,
    solve_closure_grid,
)
from tawex_pin.kinematics.continuation import newton_grids
from tawex_pin.kinematics.exo import exo_fk, exo_jacobian, exo_joint_frames
from tawex_pin.kinematics.workspace import FIG5_CASES, workspace_map, workspace_maps
from tawex_pin.kinematics.wrist import wrist_jacobian, wrist_transform

RUD_1 = np.radians(np.arange(-45.0, 30.0 + 1e-9, 1.0))
FE_1 = np.radians(np.arange(-85.0, 85.0 + 1e-9, 1.0))


def _assert_same_closures(g_cf, g_nt, tol: float = 1e-10, params=None) -> int:
    """Equal where Newton closed; returns the number of points only the closed form closed
    (each checked by the kinematics.py chain when ``params`` is given, else none allowed)."""
    extra = g_cf.valid & ~g_nt.valid
    assert not (g_nt.valid & ~g_cf.valid).any()
    if params is None:
        assert not extra.any()
    elif extra.any():
        TA = np.stack(np.meshgrid(g_cf.rud, g_cf.fe), axis=-1)
        assert float(np.max(closure_residual(params, TA[extra], g_cf.theta_e[extra]))) < 1e-10
    v = g_nt.valid
    assert v.any()
    assert float(np.max(angle_diff(g_cf.theta_e[v], g_nt.theta_e[v]))) <= tol
    assert float(np.max(g_cf.residual[v])) <= 1e-10
    np.testing.assert_allclose(g_cf.J_eps_u[v], g_nt.J_eps_u[v], rtol=1e-8, atol=1e-9)
    assert np.isnan(g_cf.theta_e[~g_cf.valid]).all() and np.isnan(g_cf.J_eps_u[~g_cf.valid]).all()
    return int(extra.sum())


PRESETS_CA = [(preset, c_a) for preset in ("paper", "authors-code") for c_a in (0.0, 0.37, 1.0)]
RANDOM_RUD = np.radians(np.arange(-45.0, 30.0 + 1e-9, 5.0))
RANDOM_FE = np.radians(np.arange(-85.0, 85.0 + 1e-9, 5.0))


@pytest.fixture(scope="module")
def newton_default_grids():
    """Today's Newton continuation on the default grid for both presets and c_a in {0, 0.37, 1},
    all six in one population call (newton_grids: each grid is the one of
    ``solve_closure_grid(method="newton")``, test_newton_population.py)."""
    params = {key: load_preset(key[0], {"wrist.c_a": key[1]}) for key in PRESETS_CA}
    grids = newton_grids(list(params.values()), RUD_1, FE_1)
    return {key: (params[key], g) for key, g in zip(params, grids, strict=True)}


@pytest.fixture(scope="module")
def newton_random_grids():
    """The 50 random Sec. 6.1 wrists with random Fig. 5 offsets and their Newton grids, in one
    population call."""
    members = random_fig5_population(50, 61)
    return list(zip(members, newton_grids(members, RANDOM_RUD, RANDOM_FE), strict=True))


@pytest.mark.slow
@pytest.mark.xdist_group("closed_form_default_grid")
@pytest.mark.parametrize("preset", ["paper", "authors-code"])
@pytest.mark.parametrize("c_a", [0.0, 0.37, 1.0])
def test_closed_form_equals_newton_on_the_default_grid(preset, c_a, newton_default_grids):
    params, g_nt = newton_default_grids[preset, c_a]
    assert resolve_closure_method(params, "auto") == "closed_form"
    assert not isinstance(g_nt, ClosureError)
    g_cf = solve_closure_grid(params, RUD_1, FE_1, method="closed_form")
    assert g_cf.valid.all()
    _assert_same_closures(g_cf, g_nt)
    # the residual of the closed form, recomputed by the Table-1 chain of kinematics.py
    TA = np.stack(np.meshgrid(RUD_1, FE_1), axis=-1)
    assert float(np.max(closure_residual(params, TA, g_cf.theta_e))) < 1e-10


@pytest.mark.slow
@pytest.mark.xdist_group("closed_form_random_wrists")
@pytest.mark.parametrize("part", range(5))  # 5 x 10 of the 50 wrists
def test_closed_form_equals_newton_for_random_wrists_and_fig5_offsets(part, newton_random_grids):
    n_valid = n_extra = 0
    members = newton_random_grids[10 * part:10 * part + 10]
    for params, g_nt in members:
        assert not isinstance(g_nt, ClosureError)
        g_cf = solve_closure_grid(params, RANDOM_RUD, RANDOM_FE, method="closed_form")
        n_extra += _assert_same_closures(g_cf, g_nt, params=params)
        n_valid += int(g_cf.valid.sum())
    assert n_valid > 0.9 * len(members) * RANDOM_RUD.size * RANDOM_FE.size
    # the continuation gives up at a few corner points near the wrist singularity
    # (θ5 ~ 88 deg) that the pointwise closed form closes (checked above): 2 of the 28000
    assert n_extra <= 3


def test_closed_form_recovers_joint_angles_from_their_forward_kinematics(rng):
    """A route without Newton: θ_e on the branch -> FK -> closed form gives θ_e back."""
    for preset in ("paper", "authors-code"):
        exo = load_preset(preset).exo
        th = np.radians([0.0, 45.0, -90.0, 45.0, 0.0, 0.0]) + rng.uniform(
            -0.5, 0.5, size=(400, 6))
        R, p = exo_fk(exo, th)
        out = cf.closed_form_closure(cf.StackedExo.from_params([exo]), R[None], p[None])[0]
        assert float(np.max(angle_diff(out, th))) < 1e-10


def test_branch_signs_are_the_elbow_raised_branch(paper_params):
    g = solve_closure_grid(paper_params, RUD_1[::10], FE_1[::10], method="closed_form")
    _, p_L, _, _ = exo_joint_frames(paper_params.exo, g.theta_e)
    assert (p_L[..., 2, 2] > 0).all()  # origin of L3 above E1 (dorsal), as the Newton seed
    assert (np.cos(g.theta_e[..., 4]) > 0).all()


def test_stacked_kinematics_equal_the_single_chains(rng):
    """Generic chain with every R_i != I, and random wrists: the same poses and Jacobians."""
    rots = {f"R_{i}": random_rotation(rng, 0.4) for i in range(1, 8)}
    exo = dataclasses.replace(load_preset("authors-code").exo, **rots)
    wrists = [random_wrist(rng) for _ in range(3)]
    th = rng.uniform(-1, 1, size=(3, 50, 6))
    ta = rng.uniform(-0.8, 0.8, size=(50, 2))
    R, p, J = cf.exo_pose_jacobian(cf.StackedExo.from_params([exo]), th)
    R0, p0 = exo_fk(exo, th)
    np.testing.assert_allclose(R, R0, atol=1e-14)
    np.testing.assert_allclose(p, p0, atol=1e-15)
    J0 = exo_jacobian(exo, th)
    blk = np.zeros((3, 50, 6, 6))
    blk[..., :3, :3] = R0
    blk[..., 3:, 3:] = R0
    np.testing.assert_allclose(J, blk @ J0, atol=1e-14)
    Rw, pw, Jw = cf.wrist_pose_jacobian(cf.StackedWrist.from_params(wrists), ta[None])
    for k, w in enumerate(wrists):
        R1, p1 = wrist_transform(w, ta)
        np.testing.assert_allclose(Rw[k], R1, atol=1e-14)
        np.testing.assert_allclose(pw[k], p1, atol=1e-15)
        blk = np.zeros((50, 6, 6))
        blk[..., :3, :3] = R1
        blk[..., 3:, 3:] = R1
        np.testing.assert_allclose(Jw[k], blk @ wrist_jacobian(w, ta), atol=1e-14)


def test_input_jacobian_batch_verdict_is_the_svd_test(rng):
    A = rng.normal(size=(300, 6, 6))
    # make some nearly singular (around the threshold) and one exactly singular
    U, s, Vt = np.linalg.svd(A)
    s[:100, -1] = s[:100, 0] * np.logspace(-11, -5, 100)
    A = U @ (s[..., None] * Vt)
    A[0] = 0.0
    A[1, :, 0] = A[1, :, 1]
    B = rng.normal(size=(300, 6, 2))
    X, regular = cf.input_jacobian_batch(A, B)
    sv = np.linalg.svd(A, compute_uv=False)
    expect = sv[:, -1] >= cf.SINGULAR_RATIO * np.maximum(sv[:, 0], 1e-300)
    np.testing.assert_array_equal(regular, expect)
    assert 0 < expect.sum() < 300
    np.testing.assert_allclose(X[regular], np.linalg.solve(A[regular], B[regular]),
                               rtol=1e-6, atol=1e-9)
    assert np.isnan(X[~regular]).all()


def test_population_maps_equal_single_maps(paper_params):
    rng = np.random.default_rng(7)
    members = [random_wrist(rng) for _ in range(4)]
    members.append(paper_params.with_overrides(FIG5_CASES["d"]))  # own exo and wrist
    maps = workspace_maps(paper_params, members, step_deg=5.0)
    assert len(maps) == len(members)
    fields = ("gamma", "kappa1", "sigma_ratio", "sigma_min", "J_eps_u", "theta_e",
              "residual", "valid")
    for k, (mem, m) in enumerate(zip(members, maps, strict=True)):
        p = mem if not isinstance(mem, type(paper_params.wrist)) else dataclasses.replace(
            paper_params, wrist=mem)
        single = workspace_map(p, step_deg=5.0)
        for f in fields:
            np.testing.assert_allclose(getattr(m, f), getattr(single, f), rtol=1e-12,
                                       atol=1e-14, equal_nan=True, err_msg=f)
        s1, s2 = m.summary(), single.summary()
        for key in s1:
            if key not in ("seconds", "label"):
                assert s1[key] == pytest.approx(s2[key], rel=1e-12, abs=1e-14), key
        assert m.label == (p.name if k == 4 else f"{paper_params.name}[{k}]")
    # coarse and fine grids from the same call shape
    fine = workspace_maps(paper_params, members[:2], step_deg=2.5)
    assert fine[0].valid.shape == (69, 31)


def test_fallback_to_newton_outside_the_structure(paper_params):
    tilted = paper_params.with_overrides({"exo.R_3": {"rpy_deg": [0.0, 2.0, 0.0]}})
    assert "exo.R_3" in (cf.closed_form_unsupported(tilted.exo) or "")
    assert resolve_closure_method(tilted, "auto") == "newton"
    with pytest.raises(ParameterError, match="R_3"):
        solve_closure_grid(tilted, RUD_1[::10], FE_1[::10], method="closed_form")
    g = solve_closure_grid(tilted, RUD_1[::10], FE_1[::10])  # auto -> Newton
    g_nt = solve_closure_grid(tilted, RUD_1[::10], FE_1[::10], method="newton")
    np.testing.assert_array_equal(g.theta_e, g_nt.theta_e)
    assert g.valid.any() and float(np.max(g.residual[g.valid])) < 1e-10
    # the closed form of the untilted exo does not close the tilted chain: Newton was needed
    TA = np.stack(np.meshgrid(RUD_1[::10], FE_1[::10]), axis=-1)
    g_wrong = solve_closure_grid(paper_params.with_overrides({}), RUD_1[::10], FE_1[::10])
    assert float(np.min(closure_residual(tilted, TA, g_wrong.theta_e))) > 1e-6
    # populations: the tilted member runs Newton, the others the closed form; the 10-degree
    # map's grid is the one above (the same bytes), whose Newton grid is g_nt (that of
    # workspace_map(tilted, 10.0, method="newton"), which would solve it again)
    maps = workspace_maps(paper_params, [paper_params.wrist, tilted], step_deg=10.0)
    assert maps[1].rud.tobytes() == g_nt.rud.tobytes()
    assert maps[1].fe.tobytes() == g_nt.fe.tobytes()
    np.testing.assert_array_equal(maps[1].theta_e, g_nt.theta_e)
    np.testing.assert_array_equal(maps[0].theta_e, solve_closure_grid(
        paper_params, g_nt.rud, g_nt.fe, method="closed_form").theta_e)
    with pytest.raises(ParameterError, match="closed_form does not apply"):
        workspace_maps(paper_params, [tilted], step_deg=10.0, method="closed_form")


def test_unreachable_points_are_marked_alike(paper_params):
    far = paper_params.with_overrides({"wrist.d_S3": [0.06, 0.15, 0.028]})
    rud = np.radians(np.arange(-45.0, 31.0, 5.0))
    fe = np.radians(np.arange(-85.0, 86.0, 5.0))
    g_cf = solve_closure_grid(far, rud, fe, method="closed_form")
    assert g_cf.valid.any() and not g_cf.valid.all()
    assert np.isinf(g_cf.residual[~g_cf.valid]).any()
    g_nt = solve_closure_grid(far, rud, fe, method="newton")
    both = g_cf.valid & g_nt.valid
    assert both.any()
    assert float(np.max(angle_diff(g_cf.theta_e[both], g_nt.theta_e[both]))) < 1e-10
    # Newton's continuation cannot find points the closed form misses
    assert not (g_nt.valid & ~g_cf.valid).any()


def test_bad_population_input(paper_params):
    with pytest.raises(ParameterError, match="empty"):
        workspace_maps(paper_params, [])
    with pytest.raises(ParameterError, match=r"wrists\[1\]"):
        workspace_maps(paper_params, [paper_params.wrist, "wrist"])  # type: ignore[list-item]
    with pytest.raises(ParameterError, match="unknown closure method"):
        workspace_maps(paper_params, [paper_params.wrist], method="fast")
    with pytest.raises(ParameterError, match="step"):
        workspace_maps(paper_params, [paper_params.wrist], step_deg=-1.0)
    with pytest.raises(ParameterError, match="unknown closure method"):
        workspace_map(paper_params, 10.0, method="fast")


def test_batched_input_jacobian_equals_the_solve(paper_params):
    from tawex_pin.kinematics.closure import input_jacobian

    g = solve_closure_grid(paper_params, RUD_1[::5], FE_1[::5])
    TA = np.stack(np.meshgrid(RUD_1[::5], FE_1[::5]), axis=-1)
    J_w = wrist_jacobian(paper_params.wrist, TA)
    J = input_jacobian(paper_params.exo, g.theta_e, J_w)
    ref = np.linalg.solve(exo_jacobian(paper_params.exo, g.theta_e), J_w)[..., :2, :]
    np.testing.assert_allclose(J, ref, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(J, g.J_eps_u, rtol=1e-8, atol=1e-10)


def test_cli_workspace_method(capsys):
    import json

    from tawex_pin.cli.main import main

    outs = {}
    for method in ("closed_form", "newton"):
        assert main(["workspace", "--step", "10", "--json", "--method", method]) == 0
        outs[method] = json.loads(capsys.readouterr().out)
    for key in ("n_valid", "min_gamma", "min_sigma_ratio", "min_kappa1"):
        assert outs["closed_form"][key] == pytest.approx(outs["newton"][key], rel=1e-9), key
    assert main(["workspace", "--step", "10", "--method", "closed_form",
                 "--set", "exo.R_3={rpy_deg: [0, 2, 0]}"]) == 2
    assert "closed_form does not apply" in capsys.readouterr().err


def test_closure_batch_rejects_bad_input(paper_params):
    ex = cf.StackedExo.from_params([paper_params.exo] * 2)
    wr = cf.StackedWrist.from_params([paper_params.wrist] * 3)
    with pytest.raises(ParameterError, match="2 exoskeletons for 3 wrists"):
        cf.closure_batch(ex, wr, np.zeros((4, 2)))
    with pytest.raises(ParameterError, match="theta_a"):
        cf.closure_batch(ex.take(slice(0, 1)), wr, np.array([[0.0, np.nan]]))


def test_singular_values_2x2_against_numpy_also_when_ill_conditioned(rng):
    from tawex_pin.kinematics.workspace import singular_values_2x2

    U = np.linalg.qr(rng.normal(size=(50, 2, 2)))[0]
    V = np.linalg.qr(rng.normal(size=(50, 2, 2)))[0]
    s = np.stack([np.ones(50), np.logspace(-14, 0, 50)], axis=-1)
    J = U @ (s[..., None] * np.swapaxes(V, -1, -2))
    out = singular_values_2x2(J)
    ref = np.linalg.svd(J, compute_uv=False)
    np.testing.assert_allclose(out[:, 0], ref[:, 0], rtol=1e-14)
    # both within rounding of the stored matrix (~1e-16 absolute): no cancellation, where
    # sqrt((F - sqrt(F² - 4 det²)) / 2) would give ~1e-8 or 0 for σ_min = 1e-14
    np.testing.assert_allclose(out[:, 1], ref[:, 1], rtol=1e-6, atol=1e-15)
    assert np.all(out[:, 1] > 0.5 * s[:, 1])
    np.testing.assert_array_equal(singular_values_2x2(np.zeros((2, 2))), [0.0, 0.0])


def test_a_member_out_of_reach_gets_an_all_invalid_map(paper_params):
    far = dataclasses.replace(paper_params.wrist, d_S3=np.array([0.5, 0.5, 0.5]))
    maps = workspace_maps(paper_params, [paper_params.wrist, far], step_deg=10.0)
    assert maps[0].valid.all() and not maps[1].valid.any()
    assert np.isinf(maps[1].residual).all() and np.isnan(maps[1].gamma).all()
    assert maps[1].summary()["min_gamma"] is None
    with pytest.raises(ClosureError, match="no point of the grid closes"):
        workspace_map(dataclasses.replace(paper_params, wrist=far), step_deg=10.0)


def test_stacks_are_validated(paper_params):
    with pytest.raises(ParameterError, match="empty"):
        cf.StackedWrist.from_params([])
    with pytest.raises(ParameterError, match="empty"):
        cf.StackedExo.from_params([])
    ex = cf.StackedExo.from_params([paper_params.exo])
    with pytest.raises(ParameterError, match=r"exo\.d: expected shape \(W, 1, 7, 3\)"):
        cf.StackedExo(ex.d[0], ex.R, ex.lower, ex.upper)
    with pytest.raises(ParameterError, match=r"exo\.R: 2 members"):
        cf.StackedExo(ex.d, np.concatenate([ex.R, ex.R]), ex.lower, ex.upper)
    wr = cf.StackedWrist.from_params([paper_params.wrist])
    with pytest.raises(ParameterError, match=r"wrist\.c_a: non-finite"):
        cf.StackedWrist(np.full((1, 1), np.nan), wr.d_S, wr.R_S)
