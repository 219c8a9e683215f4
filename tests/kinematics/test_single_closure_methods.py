"""Single-pose closures without continuation (issue 11): ``solve_closure(method="auto")`` is the
closed form, equal to the Newton march (same branch, 1e-10) wherever the march succeeds, with the
verdicts of the grid's closed-form route, the same checks and the same error reasons."""

from __future__ import annotations

import math

import numpy as np
import pytest
from helpers.reference_kinematics import angle_diff, random_fig5_population

from tawex_pin.description.params import load_preset
from tawex_pin.exceptions import ClosureError, ParameterError
from tawex_pin.kinematics.closure import (
    closure_residual,
    resolve_closure_method,
    solve_closure,
    solve_closure_grid,
)
from tawex_pin.kinematics.continuation import newton_grids
from tawex_pin.kinematics.exo import exo_fk, exo_joint_frames

RUD_10 = np.radians(np.arange(-45.0, 30.0 + 1e-9, 10.0))
FE_10 = np.radians(np.arange(-85.0, 85.0 + 1e-9, 10.0))


def _same(a, b, tol: float = 1e-10) -> None:
    assert float(np.max(angle_diff(a.theta_e, b.theta_e))) <= tol
    assert a.residual <= 1e-10 and b.residual <= 1e-10
    np.testing.assert_allclose(a.J_eps_u, b.J_eps_u, rtol=1e-8, atol=1e-9)
    np.testing.assert_array_equal(a.J_w, b.J_w)


def _single_verdicts(params, rud, fe, method):
    """theta_e (NaN where it raised) and the ClosureError reasons of single closures on a grid."""
    TA = np.stack(np.meshgrid(rud, fe), axis=-1)
    TH = np.full((*TA.shape[:2], 6), np.nan)
    reasons = {}
    for i in range(fe.size):
        for j in range(rud.size):
            try:
                TH[i, j] = solve_closure(params, TA[i, j], method=method,
                                         warn_range=False).theta_e
            except ClosureError as exc:
                reasons[i, j] = exc.reason
    return TA, TH, reasons


PRESETS_CA = [(preset, c_a) for preset in ("paper", "authors-code") for c_a in (0.0, 0.37, 1.0)]


@pytest.fixture(scope="module")
def newton_grids_10():
    """The Newton grids of the 10-degree grid for both presets and c_a in {0, 0.37, 1}, in one
    population call (each is ``solve_closure_grid(method="newton")``'s grid,
    test_newton_population.py)."""
    params = [load_preset(preset, {"wrist.c_a": c_a}) for preset, c_a in PRESETS_CA]
    return dict(zip(PRESETS_CA, newton_grids(params, RUD_10, FE_10), strict=True))


@pytest.mark.xdist_group("single_closure_newton_grids_10")
@pytest.mark.parametrize("preset", ["paper", "authors-code"])
@pytest.mark.parametrize("c_a", [0.0, 0.37, 1.0])
def test_single_closed_form_equals_the_newton_march(preset, c_a, newton_grids_10):
    params = load_preset(preset, {"wrist.c_a": c_a})
    assert resolve_closure_method(params, "auto") == "closed_form"
    rng = np.random.default_rng(int(100 * c_a) + len(preset))
    points = [np.zeros(2), np.radians([-45.0, -85.0]), np.radians([30.0, 85.0])]
    points += list(np.radians(rng.uniform([-45.0, -85.0], [30.0, 85.0], size=(2, 2))))
    for ta in points:
        march = solve_closure(params, ta, method="newton")
        for method in ("auto", "closed_form"):
            _same(solve_closure(params, ta, method=method), march)
    # every point of a 10-degree grid against the Newton grid (the march's path, batched)
    g = newton_grids_10[preset, c_a]
    assert not isinstance(g, ClosureError) and g.valid.all()
    TA, TH, reasons = _single_verdicts(params, RUD_10, FE_10, "auto")
    assert reasons == {}
    assert float(np.max(angle_diff(TH, g.theta_e))) <= 1e-10
    assert float(np.max(closure_residual(params, TA, TH))) <= 1e-10
    _, p_L, _, _ = exo_joint_frames(params.exo, TH)
    assert (p_L[..., 2, 2] > 0).all()  # elbow raised, as the march's seed


@pytest.mark.slow
def test_single_closed_form_equals_the_march_for_random_wrists():
    rud = np.radians(np.arange(-45.0, 30.0 + 1e-9, 15.0))
    fe = np.radians(np.arange(-85.0, 85.0 + 1e-9, 17.0))
    n_closed = 0
    members = random_fig5_population(4, 613)
    for k, (params, g_nt) in enumerate(zip(members, newton_grids(members, rud, fe),
                                           strict=True)):
        assert not isinstance(g_nt, ClosureError)
        g_cf = solve_closure_grid(params, rud, fe, method="closed_form")
        TA, TH, reasons = _single_verdicts(params, rud, fe, "auto")
        ok = ~np.isnan(TH[..., 0])
        # the verdicts of the grid's closed-form route, point by point
        np.testing.assert_array_equal(ok, g_cf.valid)
        assert not (g_nt.valid & ~ok).any()
        v = g_nt.valid
        assert float(np.max(angle_diff(TH[v], g_nt.theta_e[v]))) <= 1e-10
        assert float(np.max(angle_diff(TH[ok], g_cf.theta_e[ok]))) <= 1e-10
        n_closed += int(ok.sum())
        # and the march itself at two points
        for i, j in np.argwhere(v)[[0, -1]]:
            _same(solve_closure(params, TA[i, j], method="auto", warn_range=False),
                  solve_closure(params, TA[i, j], method="newton", warn_range=False))
        assert set(reasons.values()) <= {"unreachable", "joint_limit", "singular"}, k
    assert n_closed > 0.9 * 4 * rud.size * fe.size


def test_points_the_march_misses_are_solved_on_the_same_branch(paper_params):
    """A wrist whose hand is far (the grid test's): below FE = -5 deg the column RUD = 0 is out
    of reach, so the march (FE first, then RUD) fails there, while points at positive RUD are
    reachable and connected to the neutral pose through the reachable region."""
    far = paper_params.with_overrides({"wrist.d_S3": [0.06, 0.15, 0.028]})
    ta = np.radians([30.0, -30.0])
    with pytest.raises(ClosureError, match="on the way from") as info:
        solve_closure(far, ta, method="newton")
    assert info.value.reason == "unreachable"
    sol = solve_closure(far, ta)
    assert float(closure_residual(far, ta, sol.theta_e)) <= 1e-10
    # the same branch: continue by Newton from the reachable neutral FE line at RUD = 30 deg
    prev = solve_closure(far, np.radians([30.0, 0.0]), method="newton").theta_e
    for fe_deg in np.arange(-1.0, -30.0 - 1e-9, -1.0):
        prev = solve_closure(far, np.radians([30.0, fe_deg]), theta_e0=prev,
                             method="newton").theta_e
    assert float(np.max(angle_diff(prev, sol.theta_e))) <= 1e-10
    # the grid's closed form says the same
    g = solve_closure_grid(far, np.radians([30.0]), np.radians([-30.0]), method="closed_form")
    assert g.valid.all() and float(np.max(angle_diff(g.theta_e[0, 0], sol.theta_e))) <= 1e-10


def test_error_cases_and_reasons(paper_params):
    # out of reach everywhere: unreachable, with the point and a residual attached
    away = paper_params.with_overrides({"wrist.d_S1": [0.0, 0.45, 0.0]})
    for method in ("auto", "closed_form", "newton"):
        with pytest.raises(ClosureError) as info:
            solve_closure(away, np.radians([5.0, 10.0]), method=method)
        assert info.value.reason == "unreachable" and info.value.residual > 1e-3
        assert "deg" in str(info.value) or "neutral" in str(info.value)
    # a point off the reach of the far wrist: both refuse it
    far = paper_params.with_overrides({"wrist.d_S3": [0.06, 0.15, 0.028]})
    for method in ("auto", "newton"):
        with pytest.raises(ClosureError) as info:
            solve_closure(far, np.radians([-45.0, 0.0]), method=method)
        assert info.value.reason == "unreachable"
    assert "[-45.0, 0.0] deg" in str(info.value)
    # joint limits: the same message from both routes
    lim = paper_params.with_overrides({"exo.joint_upper": [math.pi] * 5 + [0.5]})
    msgs = []
    for method in ("auto", "newton"):
        with pytest.raises(ClosureError) as info:
            solve_closure(lim, np.radians([17.0, 69.0]), method=method)
        assert info.value.reason == "joint_limit"
        msgs.append(str(info.value))
    assert msgs[0] == msgs[1] and "needs exo joint 6" in msgs[0]
    # a singular pose (joints 2-4 in line): singular or, on the stretched boundary itself,
    # out of reach; off it, the closed form closes (the march from the neutral pose cannot
    # even seed there)
    theta_e = np.array([0.1, 0.5, 0.0, 0.0, 0.2, 0.1])
    R, p = exo_fk(paper_params.exo, theta_e)
    sing = paper_params.with_overrides({"wrist.d_S1": p.tolist(), "wrist.R_S1": R.tolist(),
                                        "wrist.d_S2": [0, 0, 0], "wrist.d_S3": [0, 0, 0]})
    with pytest.raises(ClosureError) as info:
        solve_closure(sing, np.zeros(2))
    assert info.value.reason in ("singular", "unreachable")
    with pytest.raises(ClosureError, match="singular") as info:
        solve_closure(sing, np.zeros(2), theta_e0=theta_e)  # the guess route, unchanged
    g = solve_closure_grid(sing, np.radians([0.0, 5.0]), np.radians([0.0, 5.0]),
                           method="closed_form")
    assert not g.valid[0, 0]
    sol = solve_closure(sing, np.radians([5.0, 5.0]))
    assert float(np.max(angle_diff(sol.theta_e, g.theta_e[1, 1]))) <= 1e-10
    # bad methods, as the grid's
    with pytest.raises(ParameterError, match="unknown closure method"):
        solve_closure(paper_params, np.zeros(2), method="fast")
    tilted = paper_params.with_overrides({"exo.R_3": {"rpy_deg": [0.0, 2.0, 0.0]}})
    with pytest.raises(ParameterError, match="closed_form does not apply"):
        solve_closure(tilted, np.zeros(2), method="closed_form")
    # the refusals before any method runs
    with pytest.raises(ClosureError, match="finite"):
        solve_closure(paper_params, np.array([math.nan, 0.0]), method="closed_form")
    with pytest.raises(ClosureError, match="degrees given"):
        solve_closure(paper_params, np.array([4.0, 0.0]), method="closed_form")


def test_auto_is_the_march_outside_the_structure(paper_params):
    tilted = paper_params.with_overrides({"exo.R_3": {"rpy_deg": [0.0, 2.0, 0.0]}})
    assert resolve_closure_method(tilted, "auto") == "newton"
    ta = np.radians([10.0, -40.0])
    a = solve_closure(tilted, ta)
    b = solve_closure(tilted, ta, method="newton")
    np.testing.assert_array_equal(a.theta_e, b.theta_e)
    assert a.residual == b.residual


def test_a_guess_is_used_first_whatever_the_method(paper_params):
    ta = np.radians([12.0, 33.0])
    ref = solve_closure(paper_params, ta, method="newton")
    guess = ref.theta_e + 1e-3
    for method in ("auto", "closed_form", "newton"):
        s = solve_closure(paper_params, ta, theta_e0=guess, method=method)
        np.testing.assert_array_equal(
            s.theta_e, solve_closure(paper_params, ta, theta_e0=guess, method="newton").theta_e)
    # a guess Newton cannot use (NaN) falls back to the method's route: the branch
    s = solve_closure(paper_params, ta, theta_e0=np.full(6, np.nan))
    _same(s, ref)
