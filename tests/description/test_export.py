"""URDF and preset exports (issue 14, interchange): the reloaded URDF against the rendered
model and the closure kinematics; MuJoCo's URDF import against Pinocchio; preset round trip."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from tawex_pin.cli import main
from tawex_pin.description import Params, load_preset
from tawex_pin.description.export import export_preset, export_urdf
from tawex_pin.description.urdf import (
    MUJOCO_BOUND_INERTIA,
    MUJOCO_BOUND_MASS,
    generated_dir,
)
from tawex_pin.dynamics import wrist_error_system
from tawex_pin.exceptions import ModelError, OutputError
from tawex_pin.kinematics import solve_closure
from tawex_pin.model import build_model, build_model_from_urdf

mujoco = pytest.importorskip("mujoco")

GENERATED = generated_dir()


def test_urdf_reloads_to_same_J_eps_u(paper_params: Params, tmp_path: Path) -> None:
    """Exported URDF + closure file + exported preset -> build_model_from_urdf: the same
    J_eps_u (1e-12) as the rendered model, and the kinematic J_eps_u (second route, 1e-8)."""
    params = paper_params.with_overrides({"wrist.c_a": 0.37, "exo.d_y5": 0.033})
    export_urdf(params, tmp_path)
    preset = export_preset(params, tmp_path / "p.yaml")
    tm_file = build_model_from_urdf(tmp_path / "tawex_assembly.urdf", preset)
    tm = build_model(params)
    assert tm_file.urdf == (tmp_path / "tawex_assembly.urdf").read_text()
    worst = 0.0
    for ta in np.radians([[0.0, 0.0], [-20.0, 40.0], [15.0, -60.0], [-40.0, -10.0]]):
        sol = solve_closure(params, ta)
        q = tm.q_from(sol.theta_a, sol.theta_e)
        # the file's geometry closes at the same configuration
        for name, cm in tm_file.constraint_models.items():
            if name == "forearm_hold":
                continue
            pin.framesForwardKinematics(tm_file.model, tm_file.data, q)
            oM1 = tm_file.data.oMi[cm.joint1_id] * cm.joint1_placement
            oM2 = tm_file.data.oMi[cm.joint2_id] * cm.joint2_placement
            assert np.linalg.norm(pin.log6(oM1.inverse() * oM2).vector) < 1e-12
        J_file = wrist_error_system(tm_file, q, hold_forearm=True).J_eps_u
        J_ref = wrist_error_system(tm, q, hold_forearm=True).J_eps_u
        worst = max(worst, float(np.max(np.abs(J_file - J_ref))))
        assert np.max(np.abs(J_file - sol.J_eps_u)) < 1e-8
    assert worst < 1e-12


def test_build_model_from_urdf_errors(tmp_path: Path, paper_params: Params) -> None:
    with pytest.raises(ModelError, match="not found"):
        build_model_from_urdf(tmp_path / "none.urdf", paper_params)
    export_urdf(paper_params, tmp_path)
    (tmp_path / "tawex_assembly.closures.yaml").unlink()
    with pytest.raises(ModelError, match="closure side file"):
        build_model_from_urdf(tmp_path / "tawex_assembly.urdf", paper_params)
    export_urdf(paper_params, tmp_path)
    with pytest.raises(ModelError, match="does not match"):  # another wrist than the file's
        build_model_from_urdf(tmp_path / "tawex_assembly.urdf",
                              paper_params.with_overrides({"wrist.c_a": 0.5}))


@pytest.mark.parametrize("stem", ["tawex_exo", "tawex_forearm", "tawex_assembly"])
def test_generated_urdfs_load_in_mujoco(stem: str, paper_model) -> None:
    """MuJoCo's own URDF importer loads all three, with geometry, the massless links at the
    documented bounds; its inertia equals Pinocchio's up to those tiny masses."""
    m = mujoco.MjModel.from_xml_path(str(GENERATED / f"{stem}.urdf"))
    # visuals in group 1, the collision primitives of the design tool in group 0
    assert np.sum(m.geom_group == 1) > 0 and np.sum(m.geom_group == 0) > 0
    assert set(np.unique(m.geom_group)) == {0, 1}
    if stem != "tawex_exo":
        for b in ("wrist_rz1_link", "wrist_rz2_link"):
            assert m.body(b).mass[0] == MUJOCO_BOUND_MASS
            assert np.all(m.body(b).inertia == MUJOCO_BOUND_INERTIA)
    if stem == "tawex_assembly":  # two free joints: at identity bases qvel = Pinocchio's v
        from tawex_pin.simulation.mujoco_twin import MujocoSettings, assembly_from_model

        tm = paper_model
        asm = assembly_from_model(m, tm, MujocoSettings(), [])
        sol = solve_closure(tm.params, np.radians([10.0, -30.0]))
        q = tm.q_from(sol.theta_a, sol.theta_e)
        asm.set_state(q, np.zeros(tm.model.nv))
        M_mj = np.zeros((m.nv, m.nv))
        mujoco.mj_fullM(m, asm.data, M_mj)
        T = np.zeros((m.nv, tm.model.nv))
        for (_ps, _ms, _k), (pv, mv, _) in zip(asm.q_map, asm.v_map, strict=True):
            T[mv, pv] = np.eye(mv.stop - mv.start)
        M_pin = pin.crba(tm.model, tm.data, q)
        M_pin = np.triu(M_pin) + np.triu(M_pin, 1).T
        dM = np.abs(T.T @ M_mj @ T - M_pin)
        # every massless link (no <inertial>) adds 1e-9 kg; the largest entry is the free
        # joint's translational mass of a subtree (all < 1 m from its joints)
        text = (GENERATED / f"{stem}.urdf").read_text()
        n_massless = text.count("<link ") - text.count("<inertial>") - 1  # minus world
        assert 0.0 < dM.max() <= n_massless * MUJOCO_BOUND_MASS * (1.0 + 1e-6)
        assert dM.max() / np.abs(M_pin).max() < 1e-6


def test_urdfs_still_parse_in_urdfdom_and_drift_check() -> None:
    """check_urdf (urdfdom) parses the three URDFs; `tawex urdf --check` stays green."""
    exe = shutil.which("check_urdf")
    if exe is None:
        pytest.skip("urdfdom's check_urdf is not installed")
    for stem in ("tawex_exo", "tawex_forearm", "tawex_assembly"):
        r = subprocess.run([exe, str(GENERATED / f"{stem}.urdf")], capture_output=True,
                           text=True, check=False)
        assert r.returncode == 0 and "Successfully Parsed XML" in r.stdout, r.stderr
    assert main(["urdf", "--check"]) == 0


# --------------------------------------------------------------------------------------------
# preset
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("preset,overrides", [
    ("paper", {}), ("authors-code", {"wrist.c_a": 0.37, "exo.d_6[2]": -0.0251}),
])
def test_preset_round_trip(preset: str, overrides: dict[str, object], tmp_path: Path) -> None:
    params = load_preset(preset, overrides)
    back = load_preset(export_preset(params, tmp_path / "x.yaml"))
    assert back.to_dict() == params.to_dict() and back.name == params.name
    np.testing.assert_array_equal(back.exo.R_7, params.exo.R_7)
    np.testing.assert_array_equal(back.wrist.R_S3, params.wrist.R_S3)
    with pytest.raises(OutputError, match=r"\.yaml"):
        export_preset(params, tmp_path / "x.txt")
