"""The MJCF export (issue 14, interchange): plain MuJoCo on the exported file against the
package's own simulator, and the written numbers against the built model."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from tawex_pin.description import Params
from tawex_pin.description.urdf import (
    WRIST_JOINT_NAMES,
    generated_dir,
)
from tawex_pin.exceptions import ModelError
from tawex_pin.kinematics import solve_closure
from tawex_pin.model import build_model
from tawex_pin.simulation import SimulationConfig, Simulator, initial_state
from tawex_pin.simulation.mjcf import KEYFRAME_NAME, export_mjcf

mujoco = pytest.importorskip("mujoco")

GENERATED = generated_dir()



def _mujoco_passive(path: Path, S_pinv: np.ndarray, duration: float) -> np.ndarray:
    """Plain MuJoCo: load the file, reset to the keyframe, step; θ_a = S⁺ q_wrist per step."""
    m = mujoco.MjModel.from_xml_path(str(path))
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, m.key(KEYFRAME_NAME).id)
    adr = [m.jnt_qposadr[m.joint(n).id] for n in WRIST_JOINT_NAMES]
    n = round(duration / m.opt.timestep)
    th = np.zeros((n + 1, 2))
    th[0] = S_pinv @ d.qpos[adr]
    for k in range(n):
        mujoco.mj_step(m, d)
        th[k + 1] = S_pinv @ d.qpos[adr]
    return th


@pytest.mark.parametrize("c_a", [0.0, 0.37], ids=["ca0", "ca0.37"])
def test_mjcf_passive_2s_agrees_with_simulator(paper_params: Params, c_a: float,
                                               tmp_path: Path) -> None:
    """The issue's check: 2 s passive from the keyframe, |Δθ_a| < 1e-4 rad vs the simulator."""
    params = paper_params.with_overrides({"wrist.c_a": c_a})
    path = export_mjcf(params, tmp_path / "tawex.xml")
    tm = build_model(params)
    th_mj = _mujoco_passive(path, tm.S_pinv, 2.0)
    q0, v0 = initial_state(tm, np.zeros(2), hold_forearm=True)
    log = Simulator(tm, SimulationConfig(duration=2.0, rate=2000.0, hold_forearm=True,
                                         progress=False)).run(q0, v0)
    assert th_mj.shape == log.theta_a.shape
    assert np.ptp(log.theta_a[:, 1]) > 0.5  # the hand really swings (rad): not a trivial pass
    assert np.max(np.abs(th_mj - log.theta_a)) < 1e-4


def test_mjcf_structure_and_precision(authors_params: Params, tmp_path: Path) -> None:
    """Welds, couplings, solref/solimp, keyframe closed to round-off, geometry on every massive
    body; the loaded file equals the MjSpec-built model to round-off (full-precision rewrite)."""
    from tawex_pin.simulation.mujoco_twin import MujocoSettings, mujoco_spec

    params = authors_params.with_overrides({"wrist.c_a": 0.37})  # rotated hand IMU, coupled
    path = export_mjcf(params, tmp_path / "a.xml", rate=1000.0)
    m = mujoco.MjModel.from_xml_path(str(path))
    tm = build_model(params)
    spec, tiny = mujoco_spec(tm, 1e-3, MujocoSettings(), visuals=True)
    m0 = spec.compile()
    for f in ("body_pos", "body_quat", "body_mass", "body_inertia", "body_ipos", "body_iquat",
              "jnt_pos", "jnt_axis", "dof_damping", "geom_pos", "geom_quat", "geom_size",
              "eq_solref", "eq_solimp"):
        assert np.max(np.abs(getattr(m, f) - getattr(m0, f))) < 1e-15, f
    assert np.max(np.abs(m.eq_data[:, :10] - m0.eq_data[:, :10])) < 1e-15
    names = [m.eq(i).name for i in range(m.neq)]
    weld = int(mujoco.mjtEq.mjEQ_WELD)
    assert [n for i, n in enumerate(names) if m.eq_type[i] == weld] == \
        ["fixture_base", "fixture_end", "forearm_hold"]
    assert all(m.eq_type[i] == int(mujoco.mjtEq.mjEQ_JOINT) for i in range(3, m.neq))
    assert np.allclose(m.eq_solref, [2e-3, 1.0], rtol=0, atol=0)
    assert np.all(m.eq_solimp[:, 0] == 0.9999) and m.opt.timestep == 1e-3
    assert m.opt.integrator == int(mujoco.mjtIntegrator.mjINT_RK4)
    assert tiny == ["wrist_rz1_link", "wrist_rz2_link"]
    for b in tiny:
        assert m.body(b).mass[0] == 1e-9
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, m.key(KEYFRAME_NAME).id)
    mujoco.mj_forward(m, d)
    assert d.nefc == 3 * 6 + 2 and np.max(np.abs(d.efc_pos[:d.nefc])) < 1e-12
    adr = [m.jnt_qposadr[m.joint(n).id] for n in WRIST_JOINT_NAMES]
    assert np.max(np.abs(tm.S_pinv @ d.qpos[adr])) < 1e-15  # neutral θ_a = 0
    sol = solve_closure(params, np.zeros(2))
    exo = [m.jnt_qposadr[m.joint(f"exo_joint{i}").id] for i in range(1, 7)]
    assert np.max(np.abs(d.qpos[exo] - sol.theta_e)) < 1e-15
    for b in range(1, m.nbody):
        if m.body_mass[b] > 1e-6:
            assert m.body_geomnum[b] > 0, m.body(b).name
    assert np.all(m.geom_contype == 0) and np.all(m.geom_conaffinity == 0)
    assert "solref" in path.read_text().split("-->")[0]  # documented in the header



def test_mjcf_round_trip_check_catches_six_digit_xml(paper_model) -> None:
    """MuJoCo's own 6-digit XML does not reproduce the model: the writer's check says so."""
    from tawex_pin.simulation.mjcf import _check_round_trip
    from tawex_pin.simulation.mujoco_twin import MujocoSettings, mujoco_spec

    spec, _ = mujoco_spec(paper_model, 5e-4, MujocoSettings(), visuals=True)
    model = spec.compile()
    with pytest.raises(ModelError, match="lost precision"):
        _check_round_trip(spec.to_xml(), model)
