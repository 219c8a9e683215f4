"""The population Newton continuation (kinematics.continuation) equals the single-member route
``solve_closure_grid(method="newton")`` member by member; solve_closure_grids dispatches per
member as solve_closure_grid does."""

from __future__ import annotations

import math

import numpy as np
import pytest
from helpers.reference_kinematics import random_fig5_population

from tawex_pin.description.params import load_preset
from tawex_pin.exceptions import ClosureError, ParameterError
from tawex_pin.kinematics.closed_form import closed_form_unsupported
from tawex_pin.kinematics.closure import solve_closure_grid
from tawex_pin.kinematics.continuation import newton_grids, solve_closure_grids

# 5 degrees in RUD (3 sub-steps of the 2-degree march per grid step), 3 degrees in FE (the
# FE line is coarse, every 6 degrees, then filled: both paths of the continuation run)
RUD = np.radians(np.arange(-45.0, 30.0 + 1e-9, 5.0))
FE = np.radians(np.arange(-84.0, 84.0 + 1e-9, 3.0))


def _members():
    """A random Fig. 5 wrist; an exoskeleton outside the closed-form structure (R_3, R_5 != I)
    whose joint 6 limit removes points; a wrist with points out of reach (the march restarts
    from the last valid point of a line: its own sub-steps); one whose seed does not close."""
    paper = load_preset("paper")
    tilted = paper.with_overrides({"exo.R_3": {"rpy_deg": [0.0, 2.0, 0.0]},
                                   "exo.R_5": {"rpy_deg": [1.0, 0.0, 3.0]},
                                   "exo.joint_upper": [math.pi] * 5 + [0.5]})
    far = paper.with_overrides({"wrist.d_S3": [0.06, 0.12, 0.028]})
    away = paper.with_overrides({"wrist.d_S1": [0.0, 0.45, 0.0]})
    return [*random_fig5_population(1, 5), tilted, far, away]


def test_population_newton_equals_the_single_route():
    members = _members()
    assert closed_form_unsupported(members[1].exo) is not None  # R_3, R_5 != I
    grids = newton_grids(members, RUD, FE)
    assert len(grids) == len(members)
    n_invalid = []
    for k, (p, g) in enumerate(zip(members, grids, strict=True)):
        try:
            ref = solve_closure_grid(p, RUD, FE, method="newton")
        except ClosureError as exc:
            assert isinstance(g, ClosureError), k
            assert (str(g), g.reason) == (str(exc), exc.reason)
            continue
        assert not isinstance(g, ClosureError), k
        np.testing.assert_array_equal(g.valid, ref.valid, err_msg=str(k))
        v = ref.valid
        assert float(np.max(np.abs(g.theta_e[v] - ref.theta_e[v]))) <= 1e-12, k
        assert np.isnan(g.theta_e[~v]).all() and np.isnan(g.J_eps_u[~v]).all()
        np.testing.assert_allclose(g.J_eps_u[v], ref.J_eps_u[v], rtol=1e-12, atol=1e-13)
        np.testing.assert_allclose(g.residual, ref.residual, rtol=0, atol=1e-15)
        np.testing.assert_array_equal(g.rud, ref.rud)
        np.testing.assert_array_equal(g.fe, ref.fe)
        n_invalid.append(int((~v).sum()))
    assert n_invalid[0] == 0 and n_invalid[1] > 0 and n_invalid[2] > 0
    assert isinstance(grids[-1], ClosureError)


def test_solve_closure_grids_dispatches_per_member():
    members = _members()
    paper = load_preset("paper")
    rud = np.radians([-10.0, 0.0, 10.0])
    fe = np.radians([-8.0, 3.0, 14.0])  # no FE = 0: the seeds march to FE = 3 deg
    grids = solve_closure_grids([paper, members[1], members[-1]], rud, fe)
    np.testing.assert_array_equal(
        grids[0].theta_e, solve_closure_grid(paper, rud, fe, method="closed_form").theta_e)
    ref = solve_closure_grid(members[1], rud, fe)  # auto: Newton (R_3 != I)
    for f in ("theta_e", "J_eps_u", "residual", "valid"):
        assert getattr(grids[1], f).tobytes() == getattr(ref, f).tobytes(), f
    # the unreachable member: the all-invalid grid, as closed_form_grids gives
    assert not grids[2].valid.any() and np.isinf(grids[2].residual).all()
    assert np.isnan(grids[2].theta_e).all() and np.isnan(grids[2].J_eps_u).all()
    nt = solve_closure_grids([paper], rud, fe, method="newton")[0]
    assert nt.theta_e.tobytes() == solve_closure_grid(paper, rud, fe,
                                                      method="newton").theta_e.tobytes()


def test_population_input_is_checked():
    paper = load_preset("paper")
    with pytest.raises(ParameterError, match="empty"):
        newton_grids([], RUD, FE)
    with pytest.raises(ParameterError, match="empty"):
        solve_closure_grids([], RUD, FE)
    with pytest.raises(ParameterError, match="max_step"):
        newton_grids([paper], RUD, FE, max_step=0.0)
    with pytest.raises(ParameterError, match="increasing"):
        newton_grids([paper], RUD[::-1], FE)
    with pytest.raises(ParameterError, match="unknown closure method"):
        solve_closure_grids([paper], RUD, FE, method="fast")
    tilted = paper.with_overrides({"exo.R_3": {"rpy_deg": [0.0, 2.0, 0.0]}})
    with pytest.raises(ParameterError, match="closed_form does not apply"):
        solve_closure_grids([paper, tilted], RUD, FE, method="closed_form")


def test_population_maps_and_design_grids_use_the_population_route():
    """workspace_maps and design.evaluate.closure_grids solve their Newton members together
    (workspace_maps against workspace_map: test_closed_form.py); a member whose neutral pose
    does not close gets an all-invalid map there, its ClosureError here."""
    from tawex_pin.design.evaluate import closure_grids
    from tawex_pin.kinematics.workspace import workspace_map, workspace_maps

    paper = load_preset("paper")
    tilted = paper.with_overrides({"exo.R_3": {"rpy_deg": [0.0, 2.0, 0.0]}})
    away = tilted.with_overrides({"wrist.d_S1": [0.0, 0.45, 0.0]})
    box = {"step_deg": 10.0, "rud_range_deg": (-20.0, 20.0), "fe_range_deg": (-30.0, 30.0)}
    maps = workspace_maps(paper, [tilted, paper.wrist, away], **box)
    assert maps[0].valid.all() and maps[1].valid.all()
    assert not maps[2].valid.any() and np.isinf(maps[2].residual).all()
    assert np.isnan(maps[2].theta_e).all() and maps[2].summary()["min_gamma"] is None
    with pytest.raises(ClosureError, match="neutral"):
        workspace_map(away, **box)
    grids = closure_grids([tilted, paper, away], maps[0].rud, maps[0].fe)
    g_ref = solve_closure_grid(tilted, maps[0].rud, maps[0].fe)
    for f in ("theta_e", "J_eps_u", "residual", "valid"):
        assert getattr(grids[0], f).tobytes() == getattr(g_ref, f).tobytes(), f
        assert getattr(grids[0], f).tobytes() == getattr(maps[0], f).tobytes(), f
    assert isinstance(grids[2], ClosureError) and grids[2].reason == "unreachable"


def test_an_exactly_singular_solve_zeroes_only_its_members_batch():
    """The single route's batched solve raises for an exactly singular matrix and takes a zero
    step for its whole batch (one member); the population route does that per member."""
    from tawex_pin.kinematics.continuation import _solve_per_member

    rng = np.random.default_rng(3)
    A = rng.normal(size=(6, 6, 6))
    b = rng.normal(size=(6, 6, 1))
    A[4] = 0.0
    member = np.array([0, 0, 1, 1, 2, 2])
    with pytest.raises(np.linalg.LinAlgError):
        np.linalg.solve(A, b)
    x = _solve_per_member(member, A, b)
    np.testing.assert_array_equal(x[4:], 0.0)
    np.testing.assert_array_equal(x[:4], np.linalg.solve(A[:4], b[:4]))


def test_is_regular_is_the_svd_verdict():
    """exo.is_regular (the grids' singularity test) gives sigma_ratio >= SINGULAR_RATIO exactly,
    around the threshold, for singular and zero matrices and for regular ones (most decided by
    its determinant bound without the SVD); a non-finite matrix raises as the SVD does."""
    from tawex_pin.kinematics.exo import SINGULAR_RATIO, is_regular, sigma_ratio

    rng = np.random.default_rng(17)
    A = rng.normal(size=(400, 6, 6))
    U, s, Vt = np.linalg.svd(A)
    s[:200, -1] = s[:200, 0] * np.logspace(-11, -5, 200)  # across the threshold 1e-8
    A = U @ (s[..., None] * Vt)
    A[0] = 0.0
    A[1, :, 0] = A[1, :, 1]
    ref = sigma_ratio(A) >= SINGULAR_RATIO
    np.testing.assert_array_equal(is_regular(A), ref)
    assert 0 < ref[:200].sum() < 198 and ref[200:].all()
    assert is_regular(np.zeros((0, 6, 6))).shape == (0,)
    A[2, 3, 3] = np.nan
    for f in (is_regular, sigma_ratio):
        with pytest.raises(np.linalg.LinAlgError):
            f(A[:3])


def test_frames_skip_identity_rotations_bitwise():
    """exo_joint_frames and the population route's frames skip the products with constant
    rotations that are exactly I (exo.identity_rotations): the bytes of the full product
    R_L = (R_L' @ R_i) @ rot(theta_i), at random, zero, signed-zero, inf and NaN angles."""
    from tawex_pin.description.params import EXO_JOINT_AXES
    from tawex_pin.kinematics.continuation import _exo_frames, _Points, _Stack
    from tawex_pin.kinematics.exo import exo_joint_frames, identity_rotations
    from tawex_pin.rotations import AXIS_ROT

    def full(exo, th):
        R = np.broadcast_to(np.eye(3), (*th.shape[:-1], 3, 3))
        p = np.zeros((*th.shape[:-1], 3))
        Rs, ps = [], []
        for i in range(6):
            p = p + R @ exo.translations[i]
            R = (R @ exo.rotations[i]) @ AXIS_ROT[EXO_JOINT_AXES[i]](th[..., i])
            Rs.append(R)
            ps.append(p)
        return np.stack(Rs, axis=-3), np.stack(ps, axis=-2), R @ exo.R_7, p + R @ exo.d_7

    rng = np.random.default_rng(5)
    th = rng.uniform(-3.0, 3.0, size=(200, 6))
    th[:20] = 0.0
    th[20:40] = -0.0
    th[40:60, ::2] = 0.0
    th[60, 1], th[61, 4], th[62, 5], th[63, 2] = np.nan, np.inf, np.nan, -np.inf
    paper = load_preset("paper")
    authors = load_preset("authors-code")
    tilted = paper.with_overrides({"exo.R_3": {"rpy_deg": [0.0, 2.0, 0.0]}})
    assert identity_rotations(paper.exo.rotations) == (True,) * 6
    assert identity_rotations(tilted.exo.rotations)[2] is False
    st = _Stack.of([paper, authors, tilted])
    assert st.ident == (True, True, False, True, True, True)
    with np.errstate(all="ignore"):
        for m, p in enumerate((paper, authors, tilted)):
            ref = full(p.exo, th)
            for a, b in zip(exo_joint_frames(p.exo, th), ref, strict=True):
                assert a.tobytes() == b.tobytes()
            assert exo_joint_frames(p.exo, th[7])[0].tobytes() == ref[0][7].tobytes()
            Rs, p_L, R_e2, p_e2 = _exo_frames(_Points(st, np.full(th.shape[0], m)), th)
            for a, b in zip((np.stack(Rs, axis=-3), p_L, R_e2, p_e2), ref, strict=True):
                assert a.tobytes() == b.tobytes()
