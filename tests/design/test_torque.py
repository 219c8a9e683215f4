"""Holding torque (statics through J_eps_u) against Pinocchio's rnea gravity torques."""

from __future__ import annotations

import dataclasses

import numpy as np
import pinocchio as pin
import pytest

from tawex_pin.design.torque import ORIENTATIONS, gravity_vector, holding_torque
from tawex_pin.identification.synth import random_wrist
from tawex_pin.kinematics.closure import solve_closure
from tawex_pin.model import build_model


@pytest.fixture(scope="module")
def cases():
    """Per preset, the three random models (a random ``d_y5`` and a random wrist, each built
    once) and three random poses on each, drawn in the order the test used to draw them from
    its seeded ``rng`` fixture (seed 20201): both orientations of a preset see the same models
    and poses, as they did, and build them once instead of once per orientation."""
    from tawex_pin.description.params import load_preset

    cache: dict[str, list] = {}

    def get(preset: str) -> list:
        if preset not in cache:
            rng = np.random.default_rng(20201)  # the seed of the ``rng`` fixture
            out = []
            for _ in range(3):
                params = load_preset(preset).with_overrides({"exo.d_y5": rng.uniform(0, 0.04)})
                params = dataclasses.replace(params, wrist=random_wrist(rng))
                poses = [np.radians([rng.uniform(-30, 20), rng.uniform(-55, 55)])
                         for _ in range(3)]
                out.append((params, build_model(params), poses))
            cache[preset] = out
        return cache[preset]

    return get


@pytest.mark.parametrize("preset", ["paper", "authors-code"])
@pytest.mark.parametrize("orientation", list(ORIENTATIONS))
def test_holding_torque_matches_rnea(preset, cases, orientation):
    """u_e = J_eps_u^-T (S^T g_wrist + (J_e^-1 J_w)^T g_exo) with g = rnea(q, 0, 0) for three
    random wrists (random ``d_y5``) at three random poses each; the authors-code preset has its
    hand inertia in a frame turned by -10 deg (BodyInertia.frame)."""
    for params, tm, poses in cases(preset):
        g = gravity_vector(params, orientation)
        model = tm.model.copy()
        model.gravity = pin.Motion(g, np.zeros(3))
        data = model.createData()
        for ta in poses:
            sol = solve_closure(params, ta)
            u = holding_torque(params, ta[None], sol.theta_e[None], g)[0]
            q = tm.q_from(ta, sol.theta_e)
            tau = pin.rnea(model, data, q, np.zeros(model.nv), np.zeros(model.nv))
            G_a = tm.S.T @ tau[tm.v_wrist] + sol.dtheta_e_dtheta_a.T @ tau[tm.v_exo]
            u_ref = np.linalg.solve(sol.J_eps_u.T, G_a)
            np.testing.assert_allclose(u, u_ref, rtol=0, atol=1e-9)
            assert np.max(np.abs(u)) > 1e-3  # gravity does load the actuators


def test_torque_scales_with_gravity_and_flips_with_it(paper_params):
    ta = np.radians([[5.0, 20.0]])
    te = solve_closure(paper_params, ta[0]).theta_e[None]
    g = gravity_vector(paper_params, "palm_down")
    u1 = holding_torque(paper_params, ta, te, g)
    np.testing.assert_allclose(holding_torque(paper_params, ta, te, -2 * g), -2 * u1,
                               atol=1e-12)
