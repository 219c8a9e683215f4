#!/usr/bin/env python
"""Numbers of the interchange exports (issue 14, item 3), as JSON.

* ``mjcf_vs_simulator``: the exported MJCF loaded by plain MuJoCo, 2 s passive from its
  keyframe ``closed_neutral`` against the package's simulator from the same state: max
  ``|Δθ_a|`` [rad] per ``c_a`` (and the θ_a swing, to show the motion is not trivial);
* ``urdf_reload_J_eps_u``: the exported URDF reloaded by ``build_model_from_urdf``: max
  ``|ΔJ_eps_u|`` against the rendered model over a grid of poses, and against the kinematic
  ``J_eps_u`` of ``solve_closure``;
* ``tiny_masses``: what the 1e-9 kg / 1e-12 kg m² of the massless links change: the passive
  2 s ``θ_a`` of Pinocchio with the two wrist links given those values (the MJCF's and the
  cross-validation's bodies), and the joint-space inertia of MuJoCo's import of the assembly
  URDF (every massless link bounded) against Pinocchio's.

Usage: python tools/measure_export.py [--duration 2]
"""

from __future__ import annotations

import argparse
import json
import tempfile
from pathlib import Path

import numpy as np
import pinocchio as pin

from tawex_pin.description import load_preset
from tawex_pin.description.export import export_preset, export_urdf
from tawex_pin.description.urdf import WRIST_JOINT_NAMES, generated_dir
from tawex_pin.dynamics import wrist_error_system
from tawex_pin.kinematics import solve_closure
from tawex_pin.model import build_model, build_model_from_urdf
from tawex_pin.simulation import SimulationConfig, Simulator, initial_state
from tawex_pin.simulation.mjcf import KEYFRAME_NAME, export_mjcf
from tawex_pin.simulation.mujoco_twin import MujocoSettings, assembly_from_model, with_tiny_bodies


def main() -> None:
    import mujoco

    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--duration", type=float, default=2.0)
    args = ap.parse_args()
    out: dict[str, object] = {"mujoco": mujoco.__version__}
    tmp = Path(tempfile.mkdtemp(prefix="tawex_measure_"))
    cfg = SimulationConfig(duration=args.duration, rate=2000.0, hold_forearm=True,
                           progress=False)
    mj_rows, tiny_rows = {}, {}
    for preset, ca in (("paper", 0.0), ("paper", 0.37), ("paper", 1.0), ("authors-code", 0.0)):
        params = load_preset(preset, {"wrist.c_a": ca})
        path = export_mjcf(params, tmp / f"{preset}_{ca}.xml")
        tm = build_model(params)
        m = mujoco.MjModel.from_xml_path(str(path))
        d = mujoco.MjData(m)
        mujoco.mj_resetDataKeyframe(m, d, m.key(KEYFRAME_NAME).id)
        adr = [m.jnt_qposadr[m.joint(n).id] for n in WRIST_JOINT_NAMES]
        n = cfg.n_steps
        th = np.zeros((n + 1, 2))
        th[0] = tm.S_pinv @ d.qpos[adr]
        for k in range(n):
            mujoco.mj_step(m, d)
            th[k + 1] = tm.S_pinv @ d.qpos[adr]
        q0, v0 = initial_state(tm, np.zeros(2), hold_forearm=True)
        log = Simulator(tm, cfg).run(q0, v0)
        key = f"{preset} c_a={ca}"
        mj_rows[key] = {"max_abs_dtheta_a_rad": float(np.abs(th - log.theta_a).max()),
                        "theta_a_swing_rad": np.ptp(log.theta_a, axis=0).tolist()}
        st = MujocoSettings()
        log2 = Simulator(with_tiny_bodies(tm, ["wrist_rz1_link", "wrist_rz2_link"], st),
                         cfg).run(q0, v0)
        tiny_rows[key] = float(np.abs(log2.theta_a - log.theta_a).max())
    out["mjcf_vs_simulator"] = mj_rows
    out["tiny_wrist_links_pinocchio_dtheta_a_rad"] = tiny_rows

    params = load_preset("paper", {"wrist.c_a": 0.37, "exo.d_y5": 0.033})
    export_urdf(params, tmp / "urdf")
    tm_file = build_model_from_urdf(tmp / "urdf" / "tawex_assembly.urdf",
                                    export_preset(params, tmp / "urdf" / "p.yaml"))
    tm = build_model(params)
    d_ref = d_kin = 0.0
    for rud in np.radians(np.arange(-40.0, 31.0, 10.0)):
        for fe in np.radians(np.arange(-80.0, 81.0, 20.0)):
            sol = solve_closure(params, np.array([rud, fe]))
            q = tm.q_from(sol.theta_a, sol.theta_e)
            J_f = wrist_error_system(tm_file, q, hold_forearm=True).J_eps_u
            d_ref = max(d_ref, float(np.abs(J_f - wrist_error_system(
                tm, q, hold_forearm=True).J_eps_u).max()))
            d_kin = max(d_kin, float(np.abs(J_f - sol.J_eps_u).max()))
    out["urdf_reload_J_eps_u"] = {"max_abs_vs_rendered_model": d_ref,
                                  "max_abs_vs_kinematics": d_kin, "poses": 8 * 9}

    tm = build_model("paper")
    m = mujoco.MjModel.from_xml_path(str(generated_dir() / "tawex_assembly.urdf"))
    asm = assembly_from_model(m, tm, MujocoSettings(), [])
    sol = solve_closure(tm.params, np.radians([10.0, -30.0]))
    q = tm.q_from(sol.theta_a, sol.theta_e)  # bases at identity: MuJoCo qvel = Pinocchio v
    asm.set_state(q, np.zeros(tm.model.nv))
    M_mj = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, asm.data, M_mj)
    T = np.zeros((m.nv, tm.model.nv))
    for (_p, _m, _k), (pv, mv, _) in zip(asm.q_map, asm.v_map, strict=True):
        T[mv, pv] = np.eye(mv.stop - mv.start)
    M_pin = pin.crba(tm.model, tm.data, q)
    M_pin = np.triu(M_pin) + np.triu(M_pin, 1).T
    dM = np.abs(T.T @ M_mj @ T - M_pin)
    out["urdf_import_mass_matrix"] = {"max_abs": float(dM.max()),
                                      "max_rel": float(dM.max() / np.abs(M_pin).max()),
                                      "wrist_block_max_abs": float(
                                          dM[np.ix_(range(tm.v_wrist.start, tm.v_wrist.stop),
                                                    range(tm.v_wrist.start,
                                                          tm.v_wrist.stop))].max())}
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
