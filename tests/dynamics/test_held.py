"""The held-forearm engine (HeldDynamics) against the full-coordinate ConstrainedDynamics."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from helpers.dynamics_fixtures import random_closed_state

from tawex_pin.dynamics.engine import ConstrainedDynamics
from tawex_pin.dynamics.held import HeldDynamics
from tawex_pin.exceptions import DynamicsError
from tawex_pin.model import TawexModel
from tawex_pin.scenarios.dynamics_runs import hanging_pose


def test_accelerations_and_closure_forces_match_the_full_model(coupled_model: TawexModel,
                                                               rng: np.random.Generator
                                                               ) -> None:
    """Random closed states and forces, every c_a: the fixed-base chain (one closure, plus the
    rank-2 coupling update inside (0, 1)) gives the full model's accelerations on its joints and
    the full model's E2 = A2 closure force; the bases of the full model stay at rest."""
    tm = coupled_model
    for _ in range(4):
        q, v = random_closed_state(tm, rng, True)
        full = ConstrainedDynamics(tm, True)
        held = HeldDynamics(tm, q)
        assert held.coupled == (0.0 < tm.params.wrist.c_a < 1.0)
        assert held.nv == (10 if held.coupled else 8)
        tau_r = rng.normal(size=20)
        a = full(q, v, tau_r)
        qf, vf = held.split(q, v)
        af = held(qf, vf, held.force_map() @ tau_r)
        scale = max(1.0, float(np.max(np.abs(a))))
        assert np.max(np.abs(af - a[held.iv])) < 1e-10 * scale
        assert np.max(np.abs(a[tm.v_forearm])) < 1e-8 * scale  # full model: bases at rest
        assert np.max(np.abs(held.lambda_c - full.lambda_c[6:12])) < 1e-9 * max(
            1.0, float(np.max(np.abs(full.lambda_c))))
        assert held.exo_jacobian_rcond(qf) == pytest.approx(full.exo_jacobian_rcond(q),
                                                            rel=1e-10)
        pos, rot = held.closure_residual()
        pos_f, rot_f = full.closure_residual()
        assert pos <= pos_f + 1e-15 and rot <= rot_f + 1e-15


def test_damping_matrix_equals_the_reduced_damping(paper_model: TawexModel,
                                                   rng: np.random.Generator) -> None:
    """``-D_f v_f`` is the full model's damping force ``P (PᵀP)⁻¹ (-d ⊙ P⁺ v)`` on the joints
    of the chain when the bases are at rest."""
    tm = paper_model
    q, v = random_closed_state(tm, rng, True)
    held = HeldDynamics(tm, q)
    v = v.copy()
    v[tm.v_forearm] = 0.0
    v[tm.v_exo_base] = 0.0
    d = tm.damping_reduced
    full = ConstrainedDynamics(tm, True)
    expected = (full.P_force @ (-d * (full.P_pinv @ v)))[held.iv]
    got = -held.damping_matrix(d) @ v[held.iv]
    assert np.allclose(got, expected, atol=1e-14)


def test_locked_bases_are_those_of_the_initial_state(paper_model: TawexModel,
                                                     rng: np.random.Generator) -> None:
    """The forearm is locked where ``q_base`` puts it (here hanging); bad input is refused."""
    tm = paper_model
    from tawex_pin.dynamics.reduction import initial_state

    q, _ = initial_state(tm, np.radians([5.0, -10.0]), base=hanging_pose())
    held = HeldDynamics(tm, q)
    data = held.model.createData()
    qf, _ = held.split(q, np.zeros(tm.model.nv))
    pin.framesForwardKinematics(held.model, data, qf)
    fid = held.model.getFrameId("A1")
    assert np.allclose(data.oMf[fid].homogeneous, hanging_pose().homogeneous, atol=1e-12)
    with pytest.raises(DynamicsError, match="q_base"):
        HeldDynamics(tm, np.full(tm.model.nq, np.nan))


def test_vectorised_residuals_equal_log3(rng: np.random.Generator) -> None:
    """The log's closure errors from stacked placements: ``|t|`` and ``|log3(R)|``, from
    1e-12 rad to nearly π."""
    angles = np.r_[1e-12, 1e-9, 1e-6, 1e-3, 0.5, 2.0, 3.1]
    Rs, ts, want = [], [], []
    for th in angles:
        axis = rng.normal(size=3)
        w = th * axis / np.linalg.norm(axis)
        Rs.append(pin.exp3(w))
        ts.append(rng.normal(size=3) * th)
        want.append(np.linalg.norm(pin.log3(Rs[-1])))
    pos, rot = HeldDynamics.residuals(np.array(ts), np.array(Rs))
    assert np.allclose(pos, np.linalg.norm(ts, axis=1), rtol=1e-15, atol=0)
    assert np.allclose(rot, want, rtol=1e-9, atol=1e-15)


def test_stage_kernel_equals_the_call(coupled_model: TawexModel,
                                      rng: np.random.Generator) -> None:
    """The simulator's fast path (``stage_kernel``: arrays bound once, acceleration written in
    place, the coupling drift supplied by the caller) gives ``__call__``'s acceleration and
    closure force, for every c_a, also off the coupling manifold (drift terms active)."""
    tm = coupled_model
    q, _ = random_closed_state(tm, rng, True)
    held = HeldDynamics(tm, q)
    nv = held.nv
    buf = np.zeros(3 * nv + 2)
    qb, vb, tb, rb = buf[:nv], buf[nv:2 * nv], buf[2 * nv:3 * nv], buf[3 * nv:]
    out = np.zeros(nv)
    kernel = held.stage_kernel(qb, vb, tb, rb, out)
    R = held.drift_rows()
    assert R.shape == (2, 2 * nv) and (np.any(R) == held.coupled)
    for _ in range(4):
        q, v = random_closed_state(tm, rng, True)
        qf, vf = held.split(q, v)
        qf = qf + 1e-6 * rng.normal(size=nv)  # slightly off the closure and the coupling
        tau = held.force_map() @ rng.normal(size=20)
        qb[:], vb[:], tb[:] = qf, vf, tau
        rb[:] = R @ np.r_[qf, vf]
        kernel()
        lam = held.lambda_c.copy()
        want = held(qf, vf, tau)
        scale = max(1.0, float(np.max(np.abs(want))))
        assert np.max(np.abs(out - want)) < 1e-12 * scale
        assert np.max(np.abs(lam - held.lambda_c)) < 1e-11 * max(
            1.0, float(np.max(np.abs(lam))))
    with pytest.raises(DynamicsError, match="stage_kernel: q"):
        held.stage_kernel(np.zeros(nv + 1), vb, tb, rb, out)
    with pytest.raises(DynamicsError, match="stage_kernel: r"):
        held.stage_kernel(qb, vb, tb, np.zeros(3), out)


def test_exo_regularity_proof_agrees_with_the_svd(paper_params, paper_model: TawexModel,
                                                   rng: np.random.Generator) -> None:
    """``exo_jacobian_regular`` (one Cholesky factorisation) never claims a regular exo
    Jacobian that the SVD measure puts below the bound; it proves regular states at the
    simulator's default bound, and not the singular configuration or a non-finite state."""
    from helpers.dynamics_fixtures import singular_model

    from tawex_pin.kinematics.exo import SINGULAR_RATIO

    tm = paper_model
    q, _ = random_closed_state(tm, rng, True)
    held = HeldDynamics(tm, q)
    for _ in range(6):
        q, _ = random_closed_state(tm, rng, True)
        qf, _ = held.split(q, np.zeros(tm.model.nv))
        rc = held.exo_jacobian_rcond(qf)
        assert held.exo_jacobian_regular(qf, SINGULAR_RATIO)
        for bound in (1e-3, 0.3 * rc, 0.9 * rc, rc, 1.1 * rc, 0.99):
            if held.exo_jacobian_regular(qf, bound):
                assert rc >= bound
        assert not held.exo_jacobian_regular(qf, min(0.99, 1.01 * rc))
    assert not held.exo_jacobian_regular(np.full(held.nv, np.nan), SINGULAR_RATIO)
    stm, theta_e = singular_model(paper_params)
    qs = stm.q_from(np.zeros(2), theta_e)
    sheld = HeldDynamics(stm, qs)
    qsf, _ = sheld.split(qs, np.zeros(stm.model.nv))
    assert sheld.exo_jacobian_rcond(qsf) < SINGULAR_RATIO
    assert not sheld.exo_jacobian_regular(qsf, SINGULAR_RATIO)


@pytest.mark.parametrize("hold_forearm", [False, True], ids=["floating", "held"])
def test_engine_regularity_proof_agrees_with_the_svd(paper_params, paper_model: TawexModel,
                                                     rng: np.random.Generator,
                                                     hold_forearm: bool) -> None:
    """``ConstrainedDynamics.exo_jacobian_regular`` (the full route's per-tick guard and the
    muscle input's check) never claims a regular exo Jacobian that the engine's SVD measure
    puts below the bound; it proves regular states at the default bound, and not the singular
    configuration or a non-finite state."""
    from helpers.dynamics_fixtures import singular_model

    from tawex_pin.kinematics.exo import SINGULAR_RATIO

    tm = paper_model
    eng = ConstrainedDynamics(tm, hold_forearm)
    for _ in range(6):
        q, _ = random_closed_state(tm, rng, hold_forearm)
        rc = eng.exo_jacobian_rcond(q)
        assert eng.exo_jacobian_regular(q, SINGULAR_RATIO)
        assert eng.exo_jacobian_regular(q, 0.0)
        for bound in (1e-3, 0.3 * rc, 0.45 * rc, 0.9 * rc, rc, 1.1 * rc, 0.99):
            if eng.exo_jacobian_regular(q, bound):
                assert rc >= bound
        assert not eng.exo_jacobian_regular(q, min(0.99, 1.01 * rc))
    assert not eng.exo_jacobian_regular(np.full(tm.model.nq, np.nan), SINGULAR_RATIO)
    stm, theta_e = singular_model(paper_params)
    qs = stm.q_from(np.zeros(2), theta_e)
    seng = ConstrainedDynamics(stm, hold_forearm)
    assert seng.exo_jacobian_rcond(qs) < SINGULAR_RATIO
    assert not seng.exo_jacobian_regular(qs, SINGULAR_RATIO)
