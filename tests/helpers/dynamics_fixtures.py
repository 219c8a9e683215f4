"""Helpers shared by the dynamics, simulator and validation tests (import, not conftest)."""

from __future__ import annotations

import numpy as np

from tawex_pin.description.params import Params
from tawex_pin.dynamics.coordinates import full_velocity
from tawex_pin.dynamics.reduction import initial_state, project_velocity
from tawex_pin.kinematics.exo import exo_fk
from tawex_pin.model import TawexModel, build_model

#: Wrist configurations used for the random states [rad]: inside the circumduction envelope.
RUD_RANGE = (-0.35, 0.25)
FE_RANGE = (-0.8, 0.8)


def random_theta_a(rng: np.random.Generator) -> np.ndarray:
    """A random wrist configuration inside the envelope [rad]."""
    return np.array([rng.uniform(*RUD_RANGE), rng.uniform(*FE_RANGE)])


def random_closed_state(tm: TawexModel, rng: np.random.Generator, hold_forearm: bool,
                        speed: float = 0.5, floating_base: bool = True
                        ) -> tuple[np.ndarray, np.ndarray]:
    """A closed configuration with a random velocity projected onto the constraints.

    Without the hold the bases get a random pose and a random twist too.
    """
    import pinocchio as pin

    base = None
    if floating_base and not hold_forearm:
        base = pin.SE3(pin.exp3(rng.normal(size=3) * 0.5), rng.normal(size=3) * 0.1)
    q, _ = initial_state(tm, random_theta_a(rng), None, base=base, hold_forearm=hold_forearm)
    v_r = rng.normal(size=20) * speed
    v = project_velocity(tm, q, full_velocity(tm, v_r), hold_forearm)
    return q, v


def singular_model(params: Params) -> tuple[TawexModel, np.ndarray]:
    """A model whose neutral closure is singular (links 1-2 of the exo aligned, θ_e,3 = 0).

    The hand IMU is moved (``d_S3``, ``R_S3``) onto the exo end at that configuration, so
    ``q_from(0, theta_e)`` closes exactly at a singular exo Jacobian.

    Returns:
        ``(model, theta_e)``.
    """
    theta_e = np.radians([-20.0, 60.0, 0.0, 30.0, 10.0, 20.0])
    R, p = exo_fk(params.exo, theta_e)
    w = params.wrist
    d_S3 = w.R_S2.T @ (w.R_S1.T @ (p - w.d_S1) - w.d_S2)
    R_S3 = (w.R_S1 @ w.R_S2).T @ R
    sp = params.with_overrides({"wrist.d_S3": d_S3.tolist(), "wrist.R_S3": R_S3.tolist()})
    return build_model(sp), theta_e
