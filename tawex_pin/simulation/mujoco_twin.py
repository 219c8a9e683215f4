"""Cross-validation of the Pinocchio dynamics against MuJoCo (paper Sec. 6.2, Fig. 10-11).

The paper checked its analytical model (ANDY) against V-REP by tracking one planned wrist
reference in both engines, with the PD feedback computed from each engine's own state and the
same model-based feedforward. Here the second engine is MuJoCo, built from the same generated
URDF:

* the fixtures E1 = A1, E2 = A2 and the forearm hold are **weld** equalities (anchored at E1,
  E2 and A1); the wrist coupling ``q_w = S θ_a`` is two **joint** equalities
  (``c_a`` = 0 or 1: the two unused joints fixed at 0; otherwise a linear law between the two
  RZ and the two RX joints);
* stiff constraint settings: ``solimp`` at MuJoCo's largest impedance 0.9999 and
  ``solref = (2 h, 1)`` (h the step), the stiffest reference MuJoCo accepts without disabling
  its ``refsafe`` guard. MuJoCo's constraints stay soft (closure errors ~1e-5 m under load);
  the Baumgarte-like ``(1/α, 1)`` of the Pinocchio side leaves 5e-3 rad of ``θ_a`` deviation
  over 5 s, ``(2 h, 1)`` 5e-5 rad. Newton solver, RK4 at the Pinocchio step, contacts and
  joint limits off;
* MuJoCo rejects massless moving bodies: the two massless wrist links (``wrist_rz1_link``,
  ``wrist_rz2_link``) get a tiny mass and inertia (:class:`MujocoSettings`); the effect is
  measured by adding the same bodies to the Pinocchio model and reported;
* damping: the same viscous coefficients (the wrist damping on ``θ_a`` becomes
  ``d / ((1-c_a)² + c_a²)`` on each wrist joint, equivalent under the coupling).

``import mujoco`` happens lazily; without it a :class:`~tawex_pin.exceptions.DependencyError`
says ``pip install tawex-pin[validate]``.
"""

from __future__ import annotations

import dataclasses
import math
import re
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from ..description.urdf import WRIST_JOINT_NAMES
from ..dynamics.coordinates import A_ORDER
from ..dynamics.reduction import initial_state
from ..exceptions import DependencyError, SimulationError
from ..fileio import ensure_dir, load_npz, save_npz
from ..human import MuscleTracking, model_fingerprint
from ..model import TawexModel, placement_from_entry
from ..references import augmentation_reference
from ..signals import Measurement
from .simulator import SimulationConfig, Simulator

__all__ = [
    "MujocoAssembly",
    "MujocoSettings",
    "ValidationResult",
    "assembly_from_model",
    "build_mujoco",
    "compare_tracking",
    "import_mujoco",
    "mass_matrix_check",
    "mujoco_spec",
    "plot_comparison",
    "validate",
    "with_tiny_bodies",
]


def import_mujoco() -> Any:
    """Import ``mujoco`` or raise :class:`DependencyError` with the install command."""
    try:
        import mujoco
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise DependencyError("MuJoCo is needed for the cross-validation: "
                              "pip install tawex-pin[validate]") from exc
    return mujoco


@dataclass(frozen=True)
class MujocoSettings:
    """MuJoCo options of the cross-validation (all reported in the JSON summary)."""

    integrator: str = "RK4"
    """``mjINT_*`` name: ``RK4`` as the Pinocchio run."""
    solver: str = "NEWTON"
    """``mjSOL_*`` name."""
    iterations: int = 100
    """Largest number of solver iterations."""
    tolerance: float = 1e-12
    """Solver tolerance."""
    ls_iterations: int = 50
    """Line-search iterations."""
    solref: tuple[float, float] | None = None
    """Equality ``solref`` (time constant [s], damping ratio); None: ``(2 h, 1)``, the
    stiffest MuJoCo accepts without disabling its ``refsafe`` guard (h the time step)."""
    solimp: tuple[float, float, float, float, float] = (0.9999, 0.9999, 0.001, 0.5, 2.0)
    """Equality ``solimp``: impedance at MuJoCo's upper bound 0.9999."""
    tiny_mass: float = 1e-9
    """Mass given to massless moving bodies [kg]."""
    tiny_inertia: float = 1e-12
    """Principal inertia given to them [kg m²]."""

    def resolved_solref(self, timestep: float) -> tuple[float, float]:
        """``solref`` with the default ``(2 h, 1)`` filled in."""
        if self.solref is not None:
            return (float(self.solref[0]), float(self.solref[1]))
        return (2.0 * float(timestep), 1.0)

    def as_dict(self, timestep: float) -> dict[str, Any]:
        """JSON-ready description, with the time step and the resolved ``solref``."""
        d = dataclasses.asdict(self)
        d["solref"] = list(self.resolved_solref(timestep))
        d["solimp"] = list(self.solimp)
        d["timestep"] = timestep
        d["contacts"] = "disabled"
        d["joint_limits"] = "disabled"
        return d


def _jointless_mass(body: Any) -> float:
    """Mass of a spec body plus the static (jointless) bodies MuJoCo will fuse into it."""
    m = float(body.mass)
    for child in body.bodies:
        if len(child.joints) == 0:
            m += _jointless_mass(child)
    return m


@dataclass
class MujocoAssembly:
    """A compiled MuJoCo model of the assembly with maps to Pinocchio's coordinates."""

    model: Any
    """``mujoco.MjModel``."""
    data: Any
    """``mujoco.MjData``."""
    tm: TawexModel = field(repr=False)
    """The Pinocchio model object it mirrors."""
    settings: MujocoSettings
    """Settings used."""
    tiny_bodies: list[str]
    """Bodies given the tiny mass/inertia."""
    q_map: list[tuple[slice, slice, str]] = field(repr=False)
    """(Pinocchio q slice, MuJoCo qpos slice, joint type) per joint."""
    v_map: list[tuple[slice, slice, str]] = field(repr=False)
    """(Pinocchio v slice, MuJoCo qvel slice, joint type) per joint."""

    def set_state(self, q: np.ndarray, v: np.ndarray) -> None:
        """Write a Pinocchio state into ``data`` (quaternion and velocity frames converted)."""
        mj = import_mujoco()
        d = self.data
        for (ps, ms, kind), (pv, mv, _) in zip(self.q_map, self.v_map, strict=True):
            if kind == "free":
                x = q[ps]
                d.qpos[ms] = np.r_[x[:3], x[6], x[3:6]]
                R = pin.Quaternion(x[3:7]).toRotationMatrix()
                d.qvel[mv] = np.r_[R @ v[pv][:3], v[pv][3:]]
            else:
                d.qpos[ms] = q[ps]
                d.qvel[mv] = v[pv]
        mj.mj_forward(self.model, d)

    def __post_init__(self) -> None:
        # Index arrays of the 1-dof joints and the slices of the free joints, built once:
        # get_state/generalized_force run every step of a twin run (a Python loop over the
        # joints with np.r_ cost ~0.2 ms per step, the MuJoCo step itself ~0.08 ms).
        hinge = [(ps, ms, pv, mv) for (ps, ms, kind), (pv, mv, _) in
                 zip(self.q_map, self.v_map, strict=True) if kind != "free"]
        def idx(k: int) -> np.ndarray:
            return np.concatenate([np.arange(h[k].start, h[k].stop) for h in hinge]
                                  ).astype(np.intp) if hinge else np.zeros(0, np.intp)
        self._hinge = (idx(0), idx(1), idx(2), idx(3))
        self._free = [(ps, ms, pv, mv) for (ps, ms, kind), (pv, mv, _) in
                      zip(self.q_map, self.v_map, strict=True) if kind == "free"]
        # per free joint: MuJoCo's (w, x, y, z) quaternion read as Pinocchio's (x, y, z, w)
        # in one index (the per-step maps below; the same values as the element copies)
        self._free_quat = [np.array([ms.start + 4, ms.start + 5, ms.start + 6, ms.start + 3],
                                    dtype=np.intp) for _ps, ms, _pv, _mv in self._free]
        P = self.tm.P
        self._PtP = P.T @ P

    # Both maps run every step of a twin run: ``np.linalg.norm(x)`` of a vector is
    # ``sqrt(x.dot(x))`` (the same dot, the same correctly rounded root), written out here
    # without its ~3 µs of argument handling; every other operation is the joint-by-joint
    # route's (bitwise equal, tested).
    def get_state(self) -> tuple[np.ndarray, np.ndarray]:
        """The current state in Pinocchio's coordinates ``(q (24), v (22))``."""
        d = self.data
        qpos, qvel = d.qpos, d.qvel
        q = np.zeros(self.tm.model.nq)
        v = np.zeros(self.tm.model.nv)
        qp, qm, vp, vm = self._hinge
        q[qp] = qpos[qm]
        v[vp] = qvel[vm]
        sqrt, quaternion = math.sqrt, pin.Quaternion
        for (ps, ms, pv, mv), iquat in zip(self._free, self._free_quat, strict=True):
            quat = qpos[iquat]  # (x, y, z, w), a copy
            qs = q[ps]  # a view
            qs[:3] = qpos[ms.start:ms.start + 3]
            qs[3:] = quat / sqrt(quat.dot(quat))
            R = quaternion(qs[3:7]).toRotationMatrix()
            w = qvel[mv]
            vs = v[pv]
            vs[:3] = R.T @ w[:3]
            vs[3:] = w[3:]
        return q, v

    def generalized_force(self, tau_r: np.ndarray) -> np.ndarray:
        """MuJoCo ``qfrc`` (nv) of reduced generalised forces ``τ_r`` (20).

        Wrist: ``S (SᵀS)⁻¹ τ_θ``; free joints: the LOCAL force is rotated to the world frame.
        """
        tau = self.tm.P @ np.linalg.solve(self._PtP, np.asarray(tau_r, float))
        out = np.zeros(self.model.nv)
        _qp, _qm, vp, vm = self._hinge
        out[vm] = tau[vp]
        qpos = self.data.qpos
        sqrt, quaternion = math.sqrt, pin.Quaternion
        for (_ps, ms, pv, mv), iquat in zip(self._free, self._free_quat, strict=True):
            wxyz = qpos[ms.start + 3:ms.start + 7]  # the norm of MuJoCo's (w, x, y, z) order
            R = quaternion(qpos[iquat] / sqrt(wxyz.dot(wxyz))).toRotationMatrix()
            t = tau[pv]
            o = out[mv]
            o[:3] = R @ t[:3]
            o[3:] = t[3:]
        return out

    def get_state_by_joint(self) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`get_state` joint by joint (the reference route of the index arrays)."""
        d = self.data
        q = np.zeros(self.tm.model.nq)
        v = np.zeros(self.tm.model.nv)
        for (ps, ms, kind), (pv, mv, _) in zip(self.q_map, self.v_map, strict=True):
            if kind == "free":
                x = d.qpos[ms]
                quat = np.r_[x[4:7], x[3]]
                q[ps] = np.r_[x[:3], quat / np.linalg.norm(quat)]
                R = pin.Quaternion(q[ps][3:7]).toRotationMatrix()
                v[pv] = np.r_[R.T @ d.qvel[mv][:3], d.qvel[mv][3:]]
            else:
                q[ps] = d.qpos[ms]
                v[pv] = d.qvel[mv]
        return q, v

    def generalized_force_by_joint(self, tau_r: np.ndarray) -> np.ndarray:
        """:meth:`generalized_force` joint by joint (the reference route)."""
        P = self.tm.P
        tau = P @ np.linalg.solve(P.T @ P, np.asarray(tau_r, float))
        out = np.zeros(self.model.nv)
        d = self.data
        for (_ps, ms, kind), (pv, mv, _) in zip(self.q_map, self.v_map, strict=True):
            if kind == "free":
                x = d.qpos[ms]
                R = pin.Quaternion(np.r_[x[4:7], x[3]] / np.linalg.norm(x[3:7])
                                   ).toRotationMatrix()
                out[mv] = np.r_[R @ tau[pv][:3], tau[pv][3:]]
            else:
                out[mv] = tau[pv]
        return out


def _urdf_for_mujoco(urdf: str, discardvisual: bool) -> str:
    """The assembly URDF with MuJoCo's import options set for the twin.

    The generated URDFs carry a ``<mujoco><compiler .../></mujoco>`` block for MuJoCo's own
    URDF importer (``boundmass``/``boundinertia`` give *every* massless link a tiny mass, see
    ``docs/urdf.md``); the twin replaces it by one without bounds (the tiny masses are then set
    on the two moving massless links only, :class:`MujocoSettings`) and chooses whether the
    visuals become geoms.
    """
    ext = f'<mujoco><compiler discardvisual="{str(discardvisual).lower()}"/></mujoco>'
    head = '<robot name="tawex_assembly">'
    if head not in urdf:
        raise SimulationError("unexpected assembly URDF: no <robot name='tawex_assembly'>")
    text, n = re.subn(r"<mujoco>.*?</mujoco>", ext, urdf, count=1, flags=re.S)
    return text if n else urdf.replace(head, head + ext, 1)


def mujoco_spec(tm: TawexModel, timestep: float, settings: MujocoSettings | None = None,
                hold_forearm: bool = True, hold_pose: pin.SE3 | None = None,
                damping: bool = True, visuals: bool = False) -> tuple[Any, list[str]]:
    """The ``mujoco.MjSpec`` of the closed assembly (see the module docstring).

    The one builder of the MuJoCo model: :func:`build_mujoco` compiles it for the
    cross-validation, :func:`tawex_pin.simulation.mjcf.export_mjcf` writes it as MJCF.

    Args:
        tm: Model object (its generated URDF and closure spec are used).
        timestep: Integration step [s].
        settings: Solver and tiny-body settings.
        hold_forearm: Weld A1 to the world (at ``hold_pose``).
        hold_pose: World pose of A1 (default identity).
        damping: Viscous damping as in the parameters.
        visuals: Keep the URDF visuals as geoms (group 1, no contacts, no mass).

    Returns:
        ``(spec, tiny_bodies)``: the spec and the bodies given the tiny mass/inertia.

    Raises:
        DependencyError: without MuJoCo.
    """
    mj = import_mujoco()
    st = settings or MujocoSettings()
    spec = mj.MjSpec.from_string(_urdf_for_mujoco(tm.urdf, discardvisual=not visuals))
    spec.modelname = "tawex_assembly"
    opt = spec.option
    opt.timestep = float(timestep)
    opt.integrator = getattr(mj.mjtIntegrator, f"mjINT_{st.integrator.upper()}")
    opt.solver = getattr(mj.mjtSolver, f"mjSOL_{st.solver.upper()}")
    opt.iterations = int(st.iterations)
    opt.ls_iterations = int(st.ls_iterations)
    opt.tolerance = float(st.tolerance)
    opt.gravity = [0.0, 0.0, -tm.params.dynamics.gravity]
    opt.disableflags |= int(mj.mjtDisableBit.mjDSBL_CONTACT)
    # massless moving bodies (after MuJoCo fuses static children into them)
    tiny = []
    for b in spec.bodies:
        if b.name != "world" and len(b.joints) > 0 and _jointless_mass(b) == 0.0:
            b.explicitinertial = True
            b.mass = st.tiny_mass
            b.ipos = [0.0, 0.0, 0.0]
            b.inertia = [st.tiny_inertia] * 3
            tiny.append(b.name)
    # the URDF's collision primitives (for coal distances, issue 12) join as geoms: no contacts,
    # as in the package's own simulator (contacts are disabled above as well)
    for g in spec.geoms:
        g.contype = 0
        g.conaffinity = 0
    dyn = tm.params.dynamics
    s2 = float(np.sum(tm.S[:, 0] ** 2))  # (1-c)² + c², the same for both columns
    for j in spec.joints:
        j.limited = mj.mjtLimited.mjLIMITED_FALSE
        if j.name in WRIST_JOINT_NAMES:
            j.damping = [dyn.damping_wrist / s2 if damping else 0.0, 0.0, 0.0]
        elif j.type == mj.mjtJoint.mjJNT_FREE:
            j.damping = [dyn.damping_base if damping else 0.0, 0.0, 0.0]
        else:
            j.damping = [dyn.damping_exo if damping else 0.0, 0.0, 0.0]
    solref = st.resolved_solref(timestep)
    pm = tm.model

    def body_and_placement(frame: str) -> tuple[str, pin.SE3]:
        f = pm.frames[tm.frame_ids[frame]] if frame in tm.frame_ids else \
            pm.frames[pm.getFrameId(frame)]
        if f.parentJoint == 0:
            return "world", f.placement
        return f"@{pm.names[f.parentJoint]}", f.placement

    # compile once to find the body of each joint (names of fused bodies)
    probe = spec.compile()
    joint_body = {probe.joint(j).name: probe.body(probe.jnt_bodyid[j]).name
                  for j in range(probe.njnt)}
    closures = {c["name"]: c for c in tm.closures["closures"]}
    names = ["fixture_base", "fixture_end"] + (["forearm_hold"] if hold_forearm else [])
    for name in names:
        c = closures[name]
        b1, P1 = body_and_placement(c["frame1"])
        b2, P2 = body_and_placement(c["frame2"])
        P1 = P1 * placement_from_entry(c["placement1"])
        P2 = P2 * placement_from_entry(c["placement2"])
        if name == "forearm_hold" and hold_pose is not None:
            P1 = hold_pose * P1
        b1 = joint_body[b1[1:]] if b1.startswith("@") else b1
        b2 = joint_body[b2[1:]] if b2.startswith("@") else b2
        rel = P1 * P2.inverse()  # pose of body2 in body1 when the two frames coincide
        quat = pin.Quaternion(rel.rotation).coeffs()  # x, y, z, w
        e = spec.add_equality()
        e.name = name
        e.type = mj.mjtEq.mjEQ_WELD
        e.objtype = mj.mjtObj.mjOBJ_BODY
        e.name1 = b1
        e.name2 = b2
        data = np.zeros(12)
        # compiled weld data: anchor in body2, the same point in body1, relative rotation
        data[0:3] = P2.translation
        data[3:6] = P1.translation
        data[6:10] = [quat[3], quat[0], quat[1], quat[2]]
        data[10] = 1.0  # torquescale
        e.data = data
        e.solref = list(solref)
        e.solimp = list(st.solimp)
    # wrist coupling: N^T q_w = 0 as joint equalities q_i = coef * q_j
    S = tm.S
    eqs: list[tuple[str, str | None, float]] = []
    for i in range(4):
        if np.all(S[i] == 0.0):  # c_a = 0 or 1: this joint is fixed at 0
            eqs.append((WRIST_JOINT_NAMES[i], None, 0.0))
    for col in range(2):
        rows = [i for i in range(4) if S[i, col] != 0.0]
        if len(rows) == 2:
            i, k = sorted(rows, key=lambda r: -abs(S[r, col]))  # i: larger coefficient
            eqs.append((WRIST_JOINT_NAMES[k], WRIST_JOINT_NAMES[i], S[k, col] / S[i, col]))
    for j1, j2, coef in eqs:
        e = spec.add_equality()
        e.name = f"coupling_{j1}"
        e.type = mj.mjtEq.mjEQ_JOINT
        e.objtype = mj.mjtObj.mjOBJ_JOINT
        e.name1 = j1
        if j2 is not None:
            e.name2 = j2
        data = np.zeros(12)
        data[1] = coef  # q1 = coef * q2
        e.data = data
        e.solref = list(solref)
        e.solimp = list(st.solimp)
    return spec, tiny


def assembly_from_model(model: Any, tm: TawexModel, settings: MujocoSettings,
                        tiny_bodies: list[str]) -> MujocoAssembly:
    """Wrap a compiled MuJoCo model of the assembly with its maps to Pinocchio's coordinates.

    The maps are read from the two models by joint name (any MuJoCo model of the assembly
    whose joints carry the URDF joint names, e.g. an exported MJCF loaded from file).

    Raises:
        SimulationError: if a MuJoCo joint has no counterpart in the Pinocchio model.
    """
    mj = import_mujoco()
    pm = tm.model
    q_map: list[tuple[slice, slice, str]] = []
    v_map: list[tuple[slice, slice, str]] = []
    for j in range(model.njnt):
        name = model.joint(j).name
        if not pm.existJointName(name):
            raise SimulationError(f"MuJoCo joint {name!r} is not in the Pinocchio model")
        jp = pm.joints[pm.getJointId(name)]
        kind = "free" if model.jnt_type[j] == mj.mjtJoint.mjJNT_FREE else "hinge"
        nq, nv = (7, 6) if kind == "free" else (1, 1)
        qa, va = int(model.jnt_qposadr[j]), int(model.jnt_dofadr[j])
        q_map.append((slice(jp.idx_q, jp.idx_q + nq), slice(qa, qa + nq), kind))
        v_map.append((slice(jp.idx_v, jp.idx_v + nv), slice(va, va + nv), kind))
    return MujocoAssembly(model=model, data=mj.MjData(model), tm=tm, settings=settings,
                          tiny_bodies=list(tiny_bodies), q_map=q_map, v_map=v_map)


def build_mujoco(tm: TawexModel, timestep: float, settings: MujocoSettings | None = None,
                 hold_forearm: bool = True, hold_pose: pin.SE3 | None = None,
                 damping: bool = True) -> MujocoAssembly:
    """Build and compile the MuJoCo twin of the assembly (:func:`mujoco_spec`, no visuals).

    Args:
        tm: Model object (its generated URDF and closure spec are used).
        timestep: Integration step [s].
        settings: Solver and tiny-body settings.
        hold_forearm: Weld A1 to the world (at ``hold_pose``).
        hold_pose: World pose of A1 (default identity).
        damping: Viscous damping as in the parameters.

    Raises:
        DependencyError: without MuJoCo.
    """
    st = settings or MujocoSettings()
    spec, tiny = mujoco_spec(tm, timestep, st, hold_forearm, hold_pose, damping)
    return assembly_from_model(spec.compile(), tm, st, tiny)


def with_tiny_bodies(tm: TawexModel, bodies: list[str], settings: MujocoSettings
                     ) -> TawexModel:
    """A copy of the model object whose Pinocchio model carries MuJoCo's tiny bodies.

    Used to measure what the tiny masses change (run both and compare).
    """
    m2 = tm.model.copy()
    for b in bodies:
        jid = m2.frames[m2.getFrameId(b)].parentJoint
        m2.inertias[jid] = m2.inertias[jid] + pin.Inertia(
            settings.tiny_mass, np.zeros(3), settings.tiny_inertia * np.eye(3))
    return dataclasses.replace(tm, model=m2, data=m2.createData())


def mass_matrix_check(asm: MujocoAssembly, q: np.ndarray) -> dict[str, float]:
    """Compare MuJoCo's joint-space inertia and gravity force with Pinocchio's at ``q``.

    Velocity coordinates differ on the free joints (MuJoCo: world linear velocity); with
    ``v_mj = T v_pin`` the check is ``M_pin = Tᵀ M_mj T`` and ``g_pin = Tᵀ g_mj``. Pinocchio's
    side uses the model with the tiny bodies added, so the remaining difference is round-off.

    Returns:
        ``{"mass_matrix_max_abs", "mass_matrix_rel", "gravity_max_abs"}``.
    """
    mj = import_mujoco()
    tm = with_tiny_bodies(asm.tm, asm.tiny_bodies, asm.settings)
    nv = tm.model.nv
    asm.set_state(q, np.zeros(nv))
    M_mj = np.zeros((asm.model.nv, asm.model.nv))
    mj.mj_fullM(asm.model, asm.data, M_mj)
    T = np.zeros((asm.model.nv, nv))
    for (ps, _ms, kind), (pv, mv, _) in zip(asm.q_map, asm.v_map, strict=True):
        if kind == "free":
            R = pin.Quaternion(q[ps][3:7]).toRotationMatrix()
            blk = np.eye(6)
            blk[:3, :3] = R
            T[mv, pv] = blk
        else:
            T[mv, pv] = 1.0
    M_pin = pin.crba(tm.model, tm.data, q)
    M_pin = np.triu(M_pin) + np.triu(M_pin, 1).T
    g_pin = pin.computeGeneralizedGravity(tm.model, tm.data, q)
    dM = np.abs(T.T @ M_mj @ T - M_pin)
    dg = np.abs(T.T @ asm.data.qfrc_bias - g_pin)
    return {"mass_matrix_max_abs": float(dM.max()),
            "mass_matrix_rel": float(dM.max() / np.abs(M_pin).max()),
            "gravity_max_abs": float(dg.max())}


@dataclass
class ValidationResult:
    """Both engines' runs of the Fig. 11 comparison."""

    t: np.ndarray
    """Times (n) [s]."""
    theta_a_pin: np.ndarray
    """Pinocchio ``θ_a`` (n, 2) [rad]."""
    theta_a_mj: np.ndarray
    """MuJoCo ``θ_a`` (n, 2) [rad]."""
    theta_e_pin: np.ndarray
    """Pinocchio ``θ_e`` (n, 6) [rad]."""
    theta_e_mj: np.ndarray
    """MuJoCo ``θ_e`` (n, 6) [rad]."""
    u_a_pin: np.ndarray
    """Muscle input applied in the Pinocchio run (n, 2) [N m]."""
    u_a_mj: np.ndarray
    """Muscle input applied in the MuJoCo run (n, 2) [N m]."""
    reference: np.ndarray
    """``θ_r`` (n, 2) [rad]."""
    summary: dict[str, Any]
    """Deviations, settings and timing."""

    def save_npz(self, path: str | Path) -> Path:
        """Write the arrays and the summary (JSON text) to ``path`` (NPZ format, atomically).

        Raises:
            OutputError: if the file cannot be written.
        """
        arrays = {k.name: getattr(self, k.name) for k in dataclasses.fields(self)
                  if k.name != "summary"}
        return save_npz(path, arrays, {"summary": self.summary})

    @classmethod
    def load_npz(cls, path: str | Path) -> ValidationResult:
        """Read a result written by :meth:`save_npz`.

        Raises:
            DataError: if the file cannot be read or is not a validation result.
        """
        names = [k.name for k in dataclasses.fields(cls) if k.name != "summary"]
        arrays, js = load_npz(path, "validation result", names, ["summary"])
        return cls(**arrays, summary=js["summary"])


def _mujoco_tracking(tm: TawexModel, h: float, n: int, st: MujocoSettings, q0: np.ndarray,
                     v0: np.ndarray, u_a: MuscleTracking
                     ) -> tuple[np.ndarray, np.ndarray, np.ndarray, dict[str, Any],
                                dict[str, Any], list[str], float]:
    """The MuJoCo side of :func:`compare_tracking`: ``n`` RK4 steps of ``h`` from
    ``(q0, v0)`` under ``u_a`` on MuJoCo's own state; ``(θ_a, θ_e, u_a)`` rows, the settings
    summary, the mass-matrix check, the tiny bodies and the loop's seconds."""
    asm = build_mujoco(tm, h, st, hold_forearm=True)
    mj = import_mujoco()
    asm.set_state(q0, v0)
    S_pinv = tm.S_pinv
    th_mj = np.zeros((n + 1, 2))
    te_mj = np.zeros((n + 1, 6))
    ua_mj = np.zeros((n + 1, 2))
    # the loop's operands bound once (the same operations per step as written out before)
    qw, vw, qe, ve = tm.q_wrist, tm.v_wrist, tm.q_exo, tm.v_exo
    ia = A_ORDER[:2]
    get_state, force, step = asm.get_state, asm.generalized_force, mj.mj_step
    mmodel, mdata = asm.model, asm.data
    qfrc = mdata.qfrc_applied
    isfinite = math.isfinite
    t0 = time.perf_counter()
    for k in range(n + 1):
        q, v = get_state()
        # finite dot products prove every entry finite; otherwise the entries decide
        if not ((isfinite(q.dot(q)) and isfinite(v.dot(v)))
                or (np.all(np.isfinite(q)) and np.all(np.isfinite(v)))):
            raise SimulationError(f"MuJoCo run diverged at t = {k * h:.6g} s")
        th = S_pinv @ q[qw]
        th_mj[k] = th
        te_mj[k] = q[qe]
        m = Measurement(k * h, th, S_pinv @ v[vw], q[qe], v[ve], q, v)
        u = np.asarray(u_a(k * h, m), float)
        ua_mj[k] = u[:2]
        if k == n:
            break
        tau = np.zeros(20)
        tau[ia] = u[:2]
        qfrc[:] = force(tau)
        step(mmodel, mdata)
    t_mj = time.perf_counter() - t0
    return (th_mj, te_mj, ua_mj, {"version": mj.__version__, **st.as_dict(h),
                                  "tiny_bodies": asm.tiny_bodies},
            mass_matrix_check(asm, q0), list(asm.tiny_bodies), t_mj)


def compare_tracking(tm: TawexModel, duration: float = 5.0, rate: float = 2000.0,
                     settings: MujocoSettings | None = None, feedforward: str = "reference",
                     initial_offset: tuple[float, float] = (math.radians(2.0),
                                                            math.radians(-2.0)),
                     measure_tiny_bodies: bool = True, route: str = "auto",
                     mujoco: ValidationResult | None = None) -> ValidationResult:
    """Drive Pinocchio and MuJoCo with the same tracking muscle input (Sec. 6.2, Fig. 11).

    Forearm held at the identity pose (as in the authors' runs), damping on, the authors'
    augmentation reference (:func:`~tawex_pin.simulate.augmentation_reference`) tracked by
    ``u_a`` of :class:`~tawex_pin.simulate.MuscleTracking` (reference feedforward from the
    analytical model, PD with K = B = 25 on each engine's own state), started
    ``initial_offset`` away from the reference. Both engines run RK4 at ``rate`` with the input
    held over each step.

    Args:
        tm: Model object.
        duration: Simulated time [s].
        rate: Integration rate of both engines [Hz].
        settings: MuJoCo settings.
        feedforward: ``"reference"`` (time-only, the paper's set-up) or ``"state"``.
        initial_offset: Initial ``θ_a - θ_r(0)`` [rad].
        measure_tiny_bodies: Also run Pinocchio with MuJoCo's tiny bodies added and report
            the difference they make.
        route: Simulator route (:attr:`~tawex_pin.simulation.SimulationConfig.route`).
        mujoco: An earlier result whose MuJoCo run to reuse (e.g. to compare another
            Pinocchio route against the same MuJoCo trajectory): it must have been made with
            the same inputs (model content, :func:`~tawex_pin.human.model_fingerprint`;
            duration, rate, settings, feedforward, initial offset; the route is Pinocchio's
            only), so its MuJoCo arrays are bit for bit the ones a new run gives.

    Raises:
        SimulationError: for a bad duration or rate, when either run diverges, or a
            ``mujoco`` result made with other inputs.
        DependencyError: without MuJoCo.
    """
    st = settings or MujocoSettings()
    cfg = SimulationConfig(duration=duration, rate=rate, controller_rate=rate,
                           hold_forearm=True, progress=False, route=route)  # checks the inputs
    h = 1.0 / cfg.rate
    n = cfg.n_steps
    # what the MuJoCo run depends on (a ``mujoco`` result must match it)
    inputs = {"duration_s": float(duration), "rate_hz": float(rate), "feedforward": feedforward,
              "model_fingerprint": model_fingerprint(tm),
              "initial_offset_rad": [float(x) for x in initial_offset],
              "mujoco_settings": st.as_dict(h)}
    if mujoco is not None:
        prev = {k: mujoco.summary.get(k) for k in inputs}
        if prev != inputs:
            bad = sorted(k for k in inputs if prev[k] != inputs[k])
            raise SimulationError(f"mujoco: the result was made with other inputs "
                                  f"({', '.join(bad)}); run compare_tracking without it")
    ref = augmentation_reference
    r0, rd0, _ = ref(0.0)
    q0, v0 = initial_state(tm, r0 + np.asarray(initial_offset), rd0, hold_forearm=True)
    u_a = MuscleTracking(tm, ref, hold_forearm=True, feedforward=feedforward)
    times = np.arange(n + 1) * h
    t_pre = time.perf_counter()
    u_a.prepare(duration)
    t_pre = time.perf_counter() - t_pre
    t0 = time.perf_counter()
    log = Simulator(tm, cfg).run(q0, v0, u_a=u_a)
    t_pin = time.perf_counter() - t0
    if mujoco is not None:  # the same inputs: the same MuJoCo run (checked above)
        th_mj, te_mj, ua_mj = (np.array(a, dtype=float) for a in (
            mujoco.theta_a_mj, mujoco.theta_e_mj, mujoco.u_a_mj))
        mj_summary = dict(mujoco.summary["mujoco"])
        mass_check = dict(mujoco.summary["mass_matrix_check"])
        tiny = list(mj_summary["tiny_bodies"])
        t_mj = 0.0
    else:
        th_mj, te_mj, ua_mj, mj_summary, mass_check, tiny, t_mj = _mujoco_tracking(
            tm, h, n, st, q0, v0, u_a)
    dev = np.abs(log.theta_a - th_mj)
    dev_e = np.linalg.norm(log.theta_e - te_mj, axis=1)
    refs = np.array([ref(t)[0] for t in times])
    summary: dict[str, Any] = {
        "max_theta_a_deviation_rad": float(dev.max()),
        "max_theta_a_deviation_per_axis_rad": dev.max(axis=0).tolist(),
        "rms_theta_a_deviation_rad": float(np.sqrt(np.mean(dev**2))),
        "max_theta_e_norm_deviation_rad": float(dev_e.max()),
        "max_tracking_error_rad": float(np.abs(log.theta_a - refs).max()),
        "max_u_a_difference_Nm": float(np.abs(log.u_a[:, :2] - ua_mj).max()),
        **inputs,  # duration_s, rate_hz, feedforward and what else the MuJoCo run depends on
        "c_a": tm.params.wrist.c_a,
        "preset": tm.params.name,
        "pinocchio": {"method": log.meta["method"], "route": log.meta["route"], "integrator": "rk4",
                      "baumgarte": log.meta["baumgarte"],
                      "max_closure_residual_m": float(log.residual_position.max())},
        "mujoco": mj_summary,
        "seconds": {"feedforward_table": t_pre, "pinocchio": t_pin, "mujoco": t_mj},
    }
    summary["mass_matrix_check"] = mass_check
    if measure_tiny_bodies and tiny:
        tm2 = with_tiny_bodies(tm, tiny, st)
        log2 = Simulator(tm2, cfg).run(q0, v0, u_a=u_a)
        summary["tiny_body_effect_rad"] = float(np.abs(log2.theta_a - log.theta_a).max())
    return ValidationResult(t=times, theta_a_pin=log.theta_a, theta_a_mj=th_mj,
                            theta_e_pin=log.theta_e, theta_e_mj=te_mj,
                            u_a_pin=log.u_a[:, :2], u_a_mj=ua_mj, reference=refs,
                            summary=summary)


def plot_comparison(res: ValidationResult, path: str | Path) -> Path:
    """Fig. 11 layout: (a) ``θ_a,1``, (b) ``θ_a,2``, (c) ``||θ_e||`` error norm, (d) ``||u_a||``.

    (c) shows the norm of the difference of the two engines' ``θ_e`` (the paper's "norm of
    tracking error ||θ_e||" compares the engines too); (a)-(b) show the reference dashed.
    Written atomically.

    Raises:
        DependencyError: without matplotlib (``pip install 'tawex-pin[plot]'``).
        OutputError: if the file cannot be written.
    """
    from ..plotting import pyplot, save_figure

    plt = pyplot()  # matplotlib, or DependencyError with the install command
    p = Path(path)
    fig, ax = plt.subplots(4, 1, figsize=(7, 9), sharex=True)
    for i, lab in enumerate(("(a) θ_a,1 (RUD)", "(b) θ_a,2 (FE)")):
        ax[i].plot(res.t, np.degrees(res.reference[:, i]), "k--", lw=1, label="reference")
        ax[i].plot(res.t, np.degrees(res.theta_a_pin[:, i]), lw=2, label="Pinocchio")
        ax[i].plot(res.t, np.degrees(res.theta_a_mj[:, i]), ":", lw=2, label="MuJoCo")
        ax[i].set_ylabel(f"{lab} [deg]")
        ax[i].legend(loc="best", fontsize=8)
    ax[2].semilogy(res.t, np.degrees(np.maximum(np.linalg.norm(
        res.theta_e_pin - res.theta_e_mj, axis=1), 1e-16)), label="Pinocchio - MuJoCo")
    ax[2].set_ylabel("(c) ||θ_e,pin - θ_e,mj|| [deg]")
    ax[2].legend(loc="lower right", fontsize=8)
    ax[3].plot(res.t, np.linalg.norm(res.u_a_pin, axis=1), lw=2, label="Pinocchio")
    ax[3].plot(res.t, np.linalg.norm(res.u_a_mj, axis=1), ":", lw=2, label="MuJoCo")
    ax[3].set_ylabel("(d) ||u_a|| [N m]")
    ax[3].set_xlabel("t [s]")
    ax[3].legend(loc="upper right", fontsize=8)
    for a in ax:
        a.grid(True, alpha=0.3)
    s = res.summary
    who = ", ".join(f"{k} {s[k]}" for k in ("preset", "c_a") if k in s)
    fig.suptitle(f"Fig. 11: Pinocchio vs MuJoCo, max |Δθ_a| = "
                 f"{math.degrees(s['max_theta_a_deviation_rad']):.2e} deg"
                 + (f"\n{who}" if who else ""), fontsize=10)
    fig.tight_layout()
    return save_figure(fig, p)


def validate(tm: TawexModel, out_dir: str | Path | None = None, duration: float = 5.0,
             rate: float = 2000.0, settings: MujocoSettings | None = None,
             figure: bool = True) -> dict[str, Any]:
    """Run :func:`compare_tracking` and write ``validate.json``, ``validate.npz`` and
    ``validate.png`` (Fig. 11 layout) into ``out_dir`` (if given).

    Args:
        tm: Model object.
        out_dir: Where to write the files (None: nothing written).
        duration, rate, settings: As :func:`compare_tracking`.
        figure: Also draw ``validate.png`` (False: the NPZ and the JSON only,
            ``files["png"]`` None; :func:`plot_comparison` draws it from the NPZ).

    Returns:
        The summary dict (with the output paths under ``"files"``).
    """
    res = compare_tracking(tm, duration, rate, settings)
    summary = dict(res.summary)
    if out_dir is not None:
        out = ensure_dir(out_dir)
        files = {"npz": str(res.save_npz(out / "validate.npz")),
                 "png": str(plot_comparison(res, out / "validate.png")) if figure else None}
        jp = out / "validate.json"
        summary["files"] = {**files, "json": str(jp)}
        from ..fileio import write_json

        write_json(jp, summary)
    return summary

