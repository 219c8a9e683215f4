"""The model object: Pinocchio model + data, loop-closure constraint models, frame ids, parameters.

How the paper's two floating bases map onto Pinocchio (Sec. 3.1-3.2): the assembly URDF has a
``world`` link with two ``floating`` joints, parsed by Pinocchio as free-flyers:

====================  ==========================================
block                 paper
====================  ==========================================
forearm base (A1)     ``ρ_a, ξ_a`` / ``δ̇_a`` (Eq. 1, 6b)
wrist joints (4)      ``S θ_a`` (Eq. 33), ``θ_a`` = [RUD, FE]
exo base (E1)         ``ρ_e, ξ_e`` / ``δ̇_e`` (Eq. 1, 7b)
exo joints 1..6       ``θ_e``
====================  ==========================================

Pinocchio orders the joints itself (the exo subtree comes first today); the index slices are
read from the parsed model by joint name and stored on the model object (``q_forearm``,
``v_wrist``, ...), never hard-coded.

Free-flyer configurations are ``[x, y, z, qx, qy, qz, qw]`` (Pinocchio order) and velocities
LOCAL ``[v; ω]`` in the base frame (the paper's ``ω`` is also in the base frame, Eq. 1; its
``ρ̇`` is in G, a difference of a rotation only). The quaternion kinematics of Eq. 6b/7b are
Pinocchio's ``integrate`` on the free-flyer.

The four wrist joints carry the constant linear coupling ``q_w = S θ_a``; the *reduced*
velocity is ``v_r = [δ̇_a (6), θ̇_a (2), δ̇_e (6), θ̇_e (6)]`` (20) with ``v = P v_r``
(:attr:`TawexModel.P`). The fixtures E1 = A1 and E2 = A2 (Eq. 3, 10) are
``pin.RigidConstraintModel(CONTACT_6D, LOCAL)``; a third one holds A1 to the world as in the
authors' simulations.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin
import yaml

from .description.params import Params, load_preset
from .description.urdf import (
    CLOSURE_FORMAT,
    EXO_JOINT_NAMES,
    WRIST_JOINT_NAMES,
    closure_spec,
    render,
)
from .exceptions import ModelError
from .fileio import yaml_load

__all__ = [
    "FRAME_NAMES",
    "TawexModel",
    "build_model",
    "build_model_from_urdf",
    "check_closure_spec",
    "closure_constraint",
    "load_closure_file",
    "placement_from_entry",
]

FRAME_NAMES = ("A1", "A2", "E1", "E2", "L1", "L2", "L3", "L4", "L5", "L6")

NQ, NV, NR = 24, 22, 20
#: reduced velocity blocks (paper order: q_a then q_e)
R_FOREARM, R_WRIST, R_EXO_BASE, R_EXO = slice(0, 6), slice(6, 8), slice(8, 14), slice(14, 20)


def load_closure_file(path: str | Path) -> dict[str, Any]:
    """Read and check a closure side file (format ``tawex-closures/1``).

    Raises:
        ModelError: for a missing or unreadable file, another format, or malformed entries.
    """
    p = Path(path)
    if not p.is_file():
        raise ModelError(f"closure side file {p} not found")
    try:
        spec = yaml_load(p.read_text())
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as exc:
        raise ModelError(f"{p}: cannot read the closure side file: {exc}") from exc
    if not isinstance(spec, dict) or spec.get("format") != CLOSURE_FORMAT:
        raise ModelError(f"{p}: not a {CLOSURE_FORMAT} file")
    check_closure_spec(spec, str(p))
    return spec


_WELD_KEYS = ("name", "type", "frame1", "frame2", "placement1", "placement2")
_COUPLING_KEYS = ("name", "type", "coordinates", "joints", "matrix", "coordinate_damping")


def check_closure_spec(spec: Any, where: str = "closure spec") -> None:
    """Check the structure of a closure side-file dict (keys, types, one ``wrist`` coupling).

    Raises:
        ModelError: naming the first missing or malformed entry.
    """
    if not isinstance(spec, dict):
        raise ModelError(f"{where}: expected a mapping, got {type(spec).__name__}")
    for key in ("closures", "couplings", "base_damping"):
        if key not in spec:
            raise ModelError(f"{where}: missing {key!r}")
    if not isinstance(spec["closures"], list) or not isinstance(spec["couplings"], list):
        raise ModelError(f"{where}: 'closures' and 'couplings' must be lists")
    for i, c in enumerate(spec["closures"]):
        missing = [k for k in _WELD_KEYS if not isinstance(c, dict) or k not in c]
        if missing:
            raise ModelError(f"{where}: closures[{i}] misses {missing}")
        for k in ("placement1", "placement2"):
            if not isinstance(c[k], dict) or "xyz" not in c[k] or "rpy" not in c[k]:
                raise ModelError(f"{where}: closures[{i}].{k} needs xyz [m] and rpy [rad]")
    names = [c["name"] for c in spec["closures"]]
    for needed in ("fixture_base", "fixture_end", "forearm_hold"):
        if needed not in names:
            raise ModelError(f"{where}: no closure named {needed!r}")
    wrist = [c for c in spec["couplings"] if isinstance(c, dict) and c.get("name") == "wrist"]
    if len(wrist) != 1:
        raise ModelError(f"{where}: needs exactly one coupling named 'wrist', got {len(wrist)}")
    missing = [k for k in _COUPLING_KEYS if k not in wrist[0]]
    if missing:
        raise ModelError(f"{where}: coupling 'wrist' misses {missing}")


def placement_from_entry(entry: dict[str, Any]) -> pin.SE3:
    """``{xyz: [m], rpy: [rad]}`` of the closure side file as a ``pin.SE3``."""
    return pin.SE3(pin.rpy.rpyToMatrix(np.asarray(entry["rpy"], float)),
                   np.asarray(entry["xyz"], float))


def closure_constraint(pmodel: pin.Model, closure: dict[str, Any], alpha: float,
                       hold_pose: pin.SE3 | None = None) -> pin.RigidConstraintModel:
    """A 6D LOCAL ``RigidConstraintModel`` of one closure-file weld on ``pmodel``.

    Built by frame name, so it fits the assembly model and any reduced copy of it (locked
    joints). ``hold_pose`` (world frame) moves frame 1 of a weld to the world (the forearm
    hold) away from the identity. Baumgarte gains: ``Kp = α²``, ``Kd = 2α``.

    Raises:
        ModelError: unknown closure type or a frame missing from ``pmodel``.
    """
    name = closure["name"]
    if closure["type"] != "weld6d":
        raise ModelError(f"closure {name!r}: unsupported type {closure['type']!r}")
    for f in (closure["frame1"], closure["frame2"]):
        if not pmodel.existFrame(f):
            raise ModelError(f"frame {f!r} of closure {name!r} missing from the model")
    p1 = placement_from_entry(closure["placement1"])
    if hold_pose is not None and closure["frame1"] == "world":
        p1 = hold_pose * p1
    f1 = pmodel.frames[pmodel.getFrameId(closure["frame1"])]
    f2 = pmodel.frames[pmodel.getFrameId(closure["frame2"])]
    cm = pin.RigidConstraintModel(
        pin.ContactType.CONTACT_6D, pmodel, f1.parentJoint, f1.placement * p1,
        f2.parentJoint, f2.placement * placement_from_entry(closure["placement2"]),
        pin.ReferenceFrame.LOCAL)
    cm.name = name
    cm.setBaumgarteCorrectorParameters(pin.BaumgarteCorrectorParameters(alpha**2, 2.0 * alpha))
    return cm


@dataclass(eq=False)
class TawexModel:
    """Everything built once for one parameter set; algorithms are functions taking it.

    Attributes are read-only by convention; ``data`` is the scratch Pinocchio data the
    functions of this package use (one model object per thread).
    """

    params: Params
    """The parameters the model was built from."""
    model: pin.Model
    """Pinocchio model of the assembly (nq = 24, nv = 22), gravity and damping set."""
    data: pin.Data
    """Scratch data for ``model``."""
    urdf: str = field(repr=False)
    """The assembly URDF the model was parsed from."""
    closures: dict[str, Any] = field(repr=False)
    """The closure side-file content used (format ``tawex-closures/1``)."""
    constraint_models: dict[str, pin.RigidConstraintModel] = field(repr=False)
    """6D LOCAL constraint models by closure name (fixture_base, fixture_end, forearm_hold)."""
    frame_ids: dict[str, int]
    """Frame ids of A1, A2, E1, E2, L1..L6 (and ``world``)."""
    S: np.ndarray = field(repr=False)
    """4x2 wrist coupling of Eq. 33 (``q_w = S θ_a``)."""
    P: np.ndarray = field(repr=False)
    """22x20 map from reduced to full velocities (``v = P v_r``)."""
    damping_reduced: np.ndarray = field(repr=False)
    """Viscous damping per reduced coordinate (20) [SI]."""
    S_pinv: np.ndarray = field(repr=False)
    """2x4 pseudo-inverse of ``S``: ``θ_a = S⁺ q_w`` (exact on coupled configurations)."""
    q_forearm: slice = field(repr=False)
    """Configuration indices of the forearm free-flyer (7: xyz, quaternion x,y,z,w)."""
    v_forearm: slice = field(repr=False)
    """Velocity indices of the forearm free-flyer (6: LOCAL v, ω)."""
    q_wrist: slice = field(repr=False)
    """Configuration indices of the four wrist joints."""
    v_wrist: slice = field(repr=False)
    """Velocity indices of the four wrist joints."""
    q_exo_base: slice = field(repr=False)
    """Configuration indices of the exo free-flyer."""
    v_exo_base: slice = field(repr=False)
    """Velocity indices of the exo free-flyer."""
    q_exo: slice = field(repr=False)
    """Configuration indices of exo joints 1..6."""
    v_exo: slice = field(repr=False)
    """Velocity indices of exo joints 1..6."""

    # -- constraint sets ------------------------------------------------------------------
    def constraint_names(self, hold_forearm: bool = False) -> list[str]:
        """Names of the active closures: the two fixtures, plus the forearm hold."""
        names = ["fixture_base", "fixture_end"]
        if hold_forearm:
            names.append("forearm_hold")
        return names

    def constraint_set(self, hold_forearm: bool = False, baumgarte: float | None = None,
                       hold_pose: pin.SE3 | None = None, pmodel: pin.Model | None = None
                       ) -> tuple[pin.StdVec_RigidConstraintModel,
                                  pin.StdVec_RigidConstraintData]:
        """Fresh constraint models of the active closures and their own datas.

        Args:
            hold_forearm: Add the third constraint (world to A1).
            baumgarte: Stabilisation factor α [1/s]: Kp = α², Kd = 2α (critically damped);
                default ``params.dynamics.baumgarte``; 0 disables.
            hold_pose: World pose at which the forearm is held (default identity).
            pmodel: Build them for this model (e.g. a reduced copy) instead of ``model``.
        """
        alpha = self.params.dynamics.baumgarte if baumgarte is None else float(baumgarte)
        spec = {c["name"]: c for c in self.closures["closures"]}
        cms = pin.StdVec_RigidConstraintModel()
        cds = pin.StdVec_RigidConstraintData()
        for name in self.constraint_names(hold_forearm):
            cm = closure_constraint(self.model if pmodel is None else pmodel, spec[name],
                                    alpha, hold_pose)
            cms.append(cm)
            cds.append(cm.createData())
        return cms, cds

    # -- configurations -------------------------------------------------------------------
    def q_from(self, theta_a: np.ndarray, theta_e: np.ndarray,
               base: pin.SE3 | None = None) -> np.ndarray:
        """Full configuration with both bases at ``base`` (E1 = A1) [SI, quaternion x,y,z,w]."""
        base = pin.SE3.Identity() if base is None else base
        q = np.zeros(NQ)
        ff = pin.SE3ToXYZQUAT(base)
        q[self.q_forearm] = ff
        q[self.q_exo_base] = ff
        q[self.q_wrist] = self.S @ np.asarray(theta_a, float)
        q[self.q_exo] = np.asarray(theta_e, float)
        return q

    def theta_a_of(self, q: np.ndarray) -> np.ndarray:
        """Wrist coordinates ``θ_a = S⁺ q_w`` from the four wrist joints (least squares)."""
        return self.S_pinv @ np.asarray(q, float)[self.q_wrist]

    def frame_placement(self, q: np.ndarray, name: str) -> pin.SE3:
        """World placement of a named frame at ``q`` (uses the scratch data)."""
        pin.framesForwardKinematics(self.model, self.data, q)
        return self.data.oMf[self.frame_ids[name]].copy()


def _coupling_matrix(spec: dict[str, Any]) -> np.ndarray:
    (c,) = [c for c in spec["couplings"] if c["name"] == "wrist"]
    if list(c["joints"]) != list(WRIST_JOINT_NAMES):
        raise ModelError(f"wrist coupling joints {c['joints']} != {list(WRIST_JOINT_NAMES)}")
    try:
        S = np.asarray(c["matrix"], float)
    except (TypeError, ValueError) as exc:
        raise ModelError(f"wrist coupling matrix is not numeric: {c['matrix']!r}") from exc
    if S.shape != (4, 2) or not np.all(np.isfinite(S)) or np.linalg.matrix_rank(S) != 2:
        raise ModelError(f"wrist coupling matrix must be 4x2 of rank 2, got {S.tolist()}")
    return S


def _check_spec_matches(spec: dict[str, Any], params: Params) -> None:
    """A closure file must describe the same wrist and damping as the parameters.

    The kinematics, the choice of solver (``c_a`` in {0, 1}) and the damping all read
    ``params``; a side file that disagrees would give a model inconsistent with itself.
    """
    S = _coupling_matrix(spec)
    if np.max(np.abs(S - params.wrist.coupling)) > 1e-12:
        raise ModelError(f"closure file wrist matrix {S.tolist()} does not match "
                         f"wrist.c_a = {params.wrist.c_a!r} of the parameters "
                         f"({params.wrist.coupling.tolist()}): generate both from the same "
                         "parameters")
    (c,) = [c for c in spec["couplings"] if c["name"] == "wrist"]
    dyn = params.dynamics
    for what, got, want in (("coordinate_damping", c["coordinate_damping"],
                             [dyn.damping_wrist] * 2),
                            ("base_damping", spec["base_damping"], dyn.damping_base)):
        try:
            ok = np.allclose(np.asarray(got, float), want, rtol=1e-12, atol=0.0)
        except (TypeError, ValueError):
            ok = False
        if not ok:
            raise ModelError(f"closure file {what} {got!r} does not match the parameters "
                             f"({want!r}; the dynamics use dynamics.damping_*)")


def build_model(params: Params | str | None = None, closures: dict[str, Any] | None = None
                ) -> TawexModel:
    """Build the model object from parameters (or a preset name; default ``paper``).

    The URDF is rendered with xacro in memory and parsed by Pinocchio; the closures come from
    ``closures`` (a side-file dict, e.g. from :func:`load_closure_file`) or are generated from
    the same parameters.

    Raises:
        ModelError: if the URDF or the closure spec does not fit the expected structure, or
            the closure spec describes another wrist coupling or damping than ``params``.
    """
    if params is None or isinstance(params, str):
        params = load_preset(params or "paper")
    if params.inertia is None:
        raise ModelError("params.inertia is missing: the model needs mass properties")
    return _model_from_urdf_text(params, render(params, "assembly"), closures)


def build_model_from_urdf(urdf_path: str | Path, params: Params | str | Path,
                          closures_path: str | Path | None = None) -> TawexModel:
    """Build the model object from an assembly URDF file and its closure side file.

    The reverse of :func:`tawex_pin.description.export.export_urdf`: the Pinocchio model is
    parsed from the file (not re-rendered), the closures come from the side file (default:
    ``<stem>.closures.yaml`` beside the URDF). The parameters are still needed for what a URDF
    does not hold (closure kinematics, damping, human model); the side file must agree with them
    (wrist coupling of Eq. 33, damping).

    Args:
        urdf_path: ``tawex_assembly.urdf`` (or a copy).
        params: The parameters it was generated from (a ``Params``, a preset name or path).
        closures_path: The closure side file (format ``tawex-closures/1``).

    Raises:
        ModelError: a missing or unreadable file, a URDF of another structure, or a closure
            file that does not match ``params``.
    """
    up = Path(urdf_path)
    if not up.is_file():
        raise ModelError(f"URDF {up} not found")
    try:
        text = up.read_text()
    except (OSError, UnicodeDecodeError) as exc:
        raise ModelError(f"{up}: cannot read the URDF: {exc}") from exc
    cp = Path(closures_path) if closures_path is not None else \
        up.with_name(f"{up.name.removesuffix('.urdf')}.closures.yaml")
    spec = load_closure_file(cp)
    if not isinstance(params, Params):
        params = load_preset(params)
    if params.inertia is None:
        raise ModelError("params.inertia is missing: the model needs mass properties")
    return _model_from_urdf_text(params, text, spec, str(up))


def _model_from_urdf_text(params: Params, text: str, closures: dict[str, Any] | None,
                          where: str = "assembly URDF") -> TawexModel:
    try:
        model = pin.buildModelFromXML(text)
    except Exception as exc:  # Pinocchio raises plain ValueError/RuntimeError
        raise ModelError(f"{where}: Pinocchio cannot parse it: {exc}") from exc
    if model.nq != NQ or model.nv != NV:
        raise ModelError(f"assembly model has nq={model.nq}, nv={model.nv}; expected 24, 22")
    sl = {}
    for key, names in (("forearm", ["forearm_base"]), ("wrist", list(WRIST_JOINT_NAMES)),
                       ("exo_base", ["exo_base_joint"]), ("exo", list(EXO_JOINT_NAMES))):
        if not all(model.existJointName(n) for n in names):
            raise ModelError(f"joints {names} missing from the URDF")
        ids = [model.getJointId(n) for n in names]
        jq = [model.joints[i].idx_q for i in ids]
        jv = [model.joints[i].idx_v for i in ids]
        nq = sum(model.joints[i].nq for i in ids)
        nv = sum(model.joints[i].nv for i in ids)
        if jq != sorted(jq) or jq[-1] + model.joints[ids[-1]].nq - jq[0] != nq:
            raise ModelError(f"joints {names} are not contiguous in the Pinocchio model")
        sl[key] = (slice(jq[0], jq[0] + nq), slice(jv[0], jv[0] + nv))
    model.gravity.linear = np.array([0.0, 0.0, -params.dynamics.gravity])
    if closures is not None:
        check_closure_spec(closures)
        _check_spec_matches(closures, params)
    spec = closures if closures is not None else closure_spec(params)
    S = _coupling_matrix(spec)
    frame_ids = {}
    for name in (*FRAME_NAMES, "world"):
        fid = model.getFrameId(name)
        if fid >= model.nframes:
            raise ModelError(f"frame {name!r} missing from the URDF")
        frame_ids[name] = fid
    cmodels = {c["name"]: closure_constraint(model, c, params.dynamics.baumgarte)
               for c in spec["closures"]}
    P = np.zeros((NV, NR))
    P[sl["forearm"][1], R_FOREARM] = np.eye(6)
    P[sl["wrist"][1], R_WRIST] = S
    P[sl["exo_base"][1], R_EXO_BASE] = np.eye(6)
    P[sl["exo"][1], R_EXO] = np.eye(6)
    dyn = params.dynamics
    damping = np.concatenate([np.full(6, dyn.damping_base), np.full(2, dyn.damping_wrist),
                              np.full(6, dyn.damping_base), np.full(6, dyn.damping_exo)])
    model.damping[:] = 0.0  # damping is applied on reduced coordinates by the dynamics
    return TawexModel(params=params, model=model, data=model.createData(), urdf=text,
                      closures=spec, constraint_models=cmodels, frame_ids=frame_ids, S=S, P=P,
                      damping_reduced=damping, S_pinv=np.linalg.pinv(S),
                      q_forearm=sl["forearm"][0], v_forearm=sl["forearm"][1],
                      q_wrist=sl["wrist"][0], v_wrist=sl["wrist"][1],
                      q_exo_base=sl["exo_base"][0], v_exo_base=sl["exo_base"][1],
                      q_exo=sl["exo"][0], v_exo=sl["exo"][1])
