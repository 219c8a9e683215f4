"""Population evaluation: executors give identical arrays; per-wrist figures by second routes."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tawex_pin.design.evaluate import (
    Constraints,
    EvaluationSettings,
    evaluate_design,
    evaluate_wrists,
)
from tawex_pin.design.executors import SerialExecutor, dask_executor, local_executor
from tawex_pin.design.populations import Population
from tawex_pin.exceptions import ParameterError
from tawex_pin.kinematics.workspace import envelope_radius, workspace_map

SETTINGS = EvaluationSettings(step_deg=10.0)
POP = Population("random", 4, seed=11)


@pytest.fixture(scope="module")
def serial(paper_params):
    return evaluate_design(paper_params, POP, SETTINGS, executor=None, chunk_size=2)


def _identical(a, b):
    assert a.arrays.keys() == b.arrays.keys()
    for k in a.arrays:
        assert np.array_equal(a.arrays[k], b.arrays[k]), k
        assert a.arrays[k].tobytes() == b.arrays[k].tobytes(), k


@pytest.mark.slow
def test_process_pool_and_dask_local_cluster_give_identical_arrays(paper_params, serial,
                                                                   capsys):
    """Also ``tawex design evaluate --scheduler ADDRESS`` on the scheduler of that
    LocalCluster (a second client reaching it by address) gives the local percentiles: one
    cluster for both routes (the CLI check used to start its own)."""
    import json

    import dask
    from distributed import default_client

    from tawex_pin.cli.main import main

    with local_executor(2) as pool:
        _identical(serial, evaluate_design(paper_params, POP, SETTINGS, pool, chunk_size=2))
    argv = ["design", "evaluate", "--population", "random:2", "--seed", "4", "--step", "15",
            "--json"]
    assert main([*argv, "--workers", "1"]) == 0
    local = json.loads(capsys.readouterr().out)
    # the cluster's workers fork from a forkserver that imported distributed once (dask's own
    # test-suite setting) instead of each spawned worker importing it: -0.7 CPU-s, -1.8 s wall
    # measured; how dask starts its worker processes is not what is compared here
    with dask.config.set({"distributed.worker.multiprocessing-method": "forkserver"}), \
            dask_executor(None, workers=2) as ex:
        _identical(serial, evaluate_design(paper_params, POP, SETTINGS, ex, chunk_size=2))
        address = default_client().scheduler.address  # the client dask_executor made
        assert main([*argv, "--scheduler", address]) == 0
        remote = json.loads(capsys.readouterr().out)
    assert remote["percentiles"] == local["percentiles"]
    _identical(serial, evaluate_design(paper_params, POP, SETTINGS, SerialExecutor(),
                                       chunk_size=2))


def test_a_subset_gives_the_same_wrist_results(paper_params, serial):
    sub = evaluate_design(paper_params, POP, SETTINGS, executor=None, indices=[3, 1])
    for k in serial.arrays:
        assert np.array_equal(sub.arrays[k], serial.arrays[k][[3, 1]]), k


def test_per_wrist_conditioning_and_reach_match_the_workspace_map(paper_params):
    """Second route: workspace_map over the same grid, masked to the envelope."""
    w = POP.member(2)
    p = paper_params.__class__(exo=paper_params.exo, wrist=w, inertia=paper_params.inertia,
                               dynamics=paper_params.dynamics, name="w")
    (r,) = evaluate_wrists(paper_params, [w], SETTINGS)
    m = workspace_map(p, 10.0, (-40.0, 25.0), (-65.0, 65.0))
    env = m.envelope
    ok = env & m.valid
    assert r["reach"] == pytest.approx(ok.sum() / env.sum())
    assert r["sigma_ratio_min"] == pytest.approx(float(np.min(m.sigma_ratio[ok])), abs=1e-15)
    assert r["kappa1_min"] == pytest.approx(float(np.min(m.kappa1[ok])), abs=1e-15)
    assert r["gamma_below_share"] == pytest.approx(float(np.mean(m.gamma[ok] < 0.5)))
    RUD, FE = np.meshgrid(m.rud, m.fe)
    assert np.all(envelope_radius(RUD[ok], FE[ok]) <= 1.0)


def test_summary_constraints_and_percentiles(serial):
    s = serial.summary(Constraints(min_clearance=0.002, max_torque=1.2))
    assert s["n_wrists"] == 4
    pc = s["percentiles"]["sigma_ratio_min"]
    assert pc["p0"] == pytest.approx(float(np.min(serial.arrays["sigma_ratio_min"])))
    assert pc["p100"] == pytest.approx(float(np.max(serial.arrays["sigma_ratio_min"])))
    assert s["robust_score_p5_sigma_ratio_min"] == pc["p5"]
    lax = serial.summary(Constraints(min_reach=0.0, min_clearance=1e-9, max_torque=100.0))
    tight = serial.summary(Constraints(min_clearance=0.5, max_torque=1e-3))
    assert tight["violations"]["clearance"] > 0 and tight["violations"]["torque"] > 0
    assert not tight["feasible"]
    assert lax["violations"]["torque"] == 0
    for v in serial.arrays.values():
        assert not np.any(np.isnan(v.astype(float)))


def test_unreachable_wrist_gets_explicit_worst_values(paper_params):
    far = paper_params.with_overrides({"exo.d_y3": 0.02, "exo.d_y4": 0.02})
    (r,) = evaluate_wrists(far, [POP.member(0)], SETTINGS)
    assert r["closed"] is False and r["reach"] == 0.0
    assert r["clearance"] == -math.inf and r["torque"] == math.inf


def test_bad_settings_raise():
    with pytest.raises(ParameterError, match="step"):
        EvaluationSettings(step_deg=0.0)
    with pytest.raises(ParameterError, match="orientations"):
        EvaluationSettings(orientations=("upside_down",))


def test_batched_closure_grids_equal_the_per_wrist_grids_bitwise(paper_params):
    """closure_grids solves a design's wrists in one batched call: the same bytes as one
    solve_closure_grid per wrist at the 2.5-degree grid; a design that cannot reach gives the
    ClosureError solve_closure_grid raises."""
    import dataclasses

    from tawex_pin.design.evaluate import closure_grids
    from tawex_pin.exceptions import ClosureError
    from tawex_pin.kinematics.closure import solve_closure_grid

    rud, fe = EvaluationSettings(step_deg=2.5).grid()
    wrists = Population("random", 200, seed=2026).members([0, 1, 2, 65, 193])
    far = paper_params.with_overrides({"exo.d_y3": 0.02, "exo.d_y4": 0.02})
    members = [dataclasses.replace(paper_params, wrist=w) for w in wrists]
    members.insert(2, dataclasses.replace(far, wrist=wrists[0]))
    grids = closure_grids(members, rud, fe)
    assert isinstance(grids[2], ClosureError) and grids[2].reason == "unreachable"
    with pytest.raises(ClosureError):
        solve_closure_grid(members[2], rud, fe)
    for p, g in zip(members, grids, strict=True):
        if p is members[2]:
            continue
        ref = solve_closure_grid(p, rud, fe)
        for name in ("theta_e", "residual", "valid", "J_eps_u", "rud", "fe"):
            assert getattr(g, name).tobytes() == getattr(ref, name).tobytes(), name


def test_chunk_size_does_not_change_the_arrays(paper_params, serial):
    """Chunks are solved in one batched closure call: any chunk size gives the same bytes."""
    for chunk in (1, 3, 4):
        _identical(serial, evaluate_design(paper_params, POP, SETTINGS, executor=None,
                                           chunk_size=chunk))
