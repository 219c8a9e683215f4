"""The closed forearm-TAWEx chain as MJCF for plain MuJoCo (issue 14, interchange).

:func:`export_mjcf` builds the model with MuJoCo's ``MjSpec`` by the one builder of the MuJoCo
twin (:func:`tawex_pin.simulation.mujoco_twin.mujoco_spec`), with the URDF visuals kept as
geoms (group 1, no contacts, no mass):

- the closures of Eq. 3/10 (``E1 = A1``, ``E2 = A2``) and the forearm hold (``world = A1``, the
  third constraint of the authors' simulations; ``active="true"``, switch it off in MuJoCo for a
  free forearm) are **weld** equalities; the wrist coupling of Eq. 33 is **joint** equalities;
- every equality has ``solref = (2 h, 1)`` (time constant [s], damping ratio; ``h`` the time
  step, the stiffest MuJoCo accepts without disabling its ``refsafe`` guard) and
  ``solimp = (0.9999, 0.9999, 0.001, 0.5, 2)`` (MuJoCo's largest impedance);
- options as the package's simulator: RK4 at ``rate`` (default 2 kHz), Newton solver (tolerance
  1e-12), gravity of the parameters, contacts and joint limits off, the viscous damping of the
  parameters (on each wrist joint ``d / ((1-c_a)² + c_a²)``, equivalent under the coupling);
- the massless moving wrist links get 1e-9 kg and 1e-12 kg m² (MuJoCo needs mass on moving
  bodies; measured effect in ``docs/urdf.md``);
- a keyframe ``closed_neutral``: the closed neutral pose ``θ_a = 0`` (closure solved by
  :func:`tawex_pin.kinematics.solve_closure`), zero velocity.

MuJoCo's XML writer prints 6 significant digits; the file is rewritten with every number of the
compiled model at full precision (positions, orientations, inertias, equality data, the
keyframe) and must compile back to the built model (1e-12), else :class:`ModelError`.
The file is written atomically; all inputs are checked before anything is written.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import numpy as np

from .._version import __version__
from ..description.params import Params
from ..exceptions import ModelError, OutputError
from ..fileio import atomic_path

__all__ = ["KEYFRAME_NAME", "export_mjcf", "mjcf_text"]

KEYFRAME_NAME = "closed_neutral"
"""Name of the MJCF keyframe holding the closed neutral pose."""


def _check_target(path: Path, what: str) -> None:
    """A target file path: not a directory (checked before any work is done)."""
    if path.is_dir():
        raise OutputError(f"cannot write the {what} to {path}: it is a directory")


def _fmt(values: Any) -> str:
    return " ".join(repr(float(x)) for x in np.atleast_1d(np.asarray(values, dtype=float)))


def _unwrap_frames(root: ET.Element) -> None:
    """Replace every ``<frame>`` by its children (whose numbers are already body-relative)."""
    changed = True
    while changed:
        changed = False
        for parent in root.iter():
            for idx, child in enumerate(list(parent)):
                if child.tag == "frame":
                    parent.remove(child)
                    for k, grand in enumerate(list(child)):
                        parent.insert(idx + k, grand)
                    changed = True
                    break
            if changed:
                break


def _full_precision(xml: str, model: Any) -> str:
    """Rewrite the numbers of MuJoCo's 6-digit XML with the compiled model's values.

    Bodies, joints and geoms are matched by name; equalities and keys by order and name.
    The compiled values (body frames relative to the parent, principal inertias and their
    frame, geom frames and sizes, equality data, keyframe) fully determine the compiled model,
    so loading the rewritten file reproduces ``model``.
    """
    import mujoco

    root = ET.fromstring(xml)
    obj = mujoco.mjtObj
    for el in root.iter("body"):
        i = mujoco.mj_name2id(model, obj.mjOBJ_BODY, el.get("name", ""))
        if i < 0:
            raise ModelError(f"MJCF body {el.get('name')!r} not in the compiled model")
        el.set("pos", _fmt(model.body_pos[i]))
        el.set("quat", _fmt(model.body_quat[i]))
        for k in ("euler", "axisangle", "xyaxes", "zaxis"):
            el.attrib.pop(k, None)
        inertial = el.find("inertial")
        if inertial is not None:
            inertial.set("pos", _fmt(model.body_ipos[i]))
            inertial.set("quat", _fmt(model.body_iquat[i]))
            inertial.set("mass", _fmt(model.body_mass[i]))
            inertial.attrib.pop("fullinertia", None)
            inertial.set("diaginertia", _fmt(model.body_inertia[i]))
    for el in root.iter("joint"):
        if el.get("joint1") is not None:
            continue  # an equality (handled below)
        i = mujoco.mj_name2id(model, obj.mjOBJ_JOINT, el.get("name", ""))
        if i < 0:
            continue  # a joint element outside the tree
        el.set("damping", _fmt(model.dof_damping[model.jnt_dofadr[i]]))
        if el.get("type") == "free":
            continue  # no frame, no range
        el.set("pos", _fmt(model.jnt_pos[i]))
        el.set("axis", _fmt(model.jnt_axis[i]))
        if el.get("range") is not None:
            el.set("range", _fmt(model.jnt_range[i]))
    for el in root.iter("geom"):
        i = mujoco.mj_name2id(model, obj.mjOBJ_GEOM, el.get("name", ""))
        if i < 0:
            continue
        el.set("pos", _fmt(model.geom_pos[i]))
        el.set("quat", _fmt(model.geom_quat[i]))
        n = len(el.get("size", "").split()) or 3
        el.set("size", _fmt(model.geom_size[i][:n]))
    eq = root.find("equality")
    if eq is not None:
        for el in eq:
            i = mujoco.mj_name2id(model, obj.mjOBJ_EQUALITY, el.get("name", ""))
            d = model.eq_data[i]
            if el.tag == "weld":
                el.set("anchor", _fmt(d[0:3]))
                el.set("relpose", _fmt(d[3:10]))
                el.set("torquescale", _fmt(d[10]))
            elif el.tag == "joint":
                el.set("polycoef", _fmt(d[0:5]))
            el.set("solref", _fmt(model.eq_solref[i]))
            el.set("solimp", _fmt(model.eq_solimp[i]))
    keys = root.find("keyframe")
    if keys is not None:
        for ik, el in enumerate(keys):
            el.set("qpos", _fmt(model.key_qpos[ik]))
            el.set("qvel", _fmt(model.key_qvel[ik]))
    opt = root.find("option")
    if opt is not None:
        opt.set("timestep", _fmt(model.opt.timestep))
        opt.set("gravity", _fmt(model.opt.gravity))
    _unwrap_frames(root)
    ET.indent(root, space="  ")
    return ET.tostring(root, encoding="unicode") + "\n"


_ROUND_TRIP_FIELDS = ("body_pos", "body_quat", "body_mass", "body_inertia", "body_ipos",
                      "body_iquat", "jnt_pos", "jnt_axis", "dof_damping", "geom_pos", "geom_quat",
                      "geom_size", "eq_solref", "eq_solimp", "key_qpos", "key_qvel")


def _check_round_trip(text: str, model: Any) -> None:
    """The written text must compile to ``model`` (to 1e-12): no number lost in writing.

    Raises:
        ModelError: naming the first field that differs.
    """
    import mujoco

    back = mujoco.MjModel.from_xml_string(text)
    for f in _ROUND_TRIP_FIELDS:
        a, b = getattr(back, f), getattr(model, f)
        if a.shape != b.shape or (a.size and float(np.max(np.abs(a - b))) > 1e-12):
            raise ModelError(f"MJCF writer lost precision in {f} (the written file does not "
                             "reproduce the built model)")
    if back.neq != model.neq or (model.neq and float(np.max(np.abs(
            back.eq_data[:, :10] - model.eq_data[:, :10]))) > 1e-12):
        raise ModelError("MJCF writer lost precision in eq_data")


def mjcf_text(params: Params, rate: float = 2000.0, settings: Any = None) -> str:
    """The MJCF of the closed assembly as text (see the module docstring).

    Args:
        params: The patient-specific parameters.
        rate: Integration rate of the MJCF [Hz]: ``timestep = 1/rate``, ``solref = (2/rate, 1)``.
        settings: :class:`~tawex_pin.simulation.mujoco_twin.MujocoSettings` (default: the
            cross-validation's).

    Raises:
        ModelError: bad ``rate``, or parameters that give no model.
        ClosureError: the neutral pose does not close.
        DependencyError: without MuJoCo.
    """
    from ..kinematics import solve_closure
    from ..model import build_model
    from .mujoco_twin import MujocoSettings, assembly_from_model, import_mujoco, mujoco_spec

    if isinstance(rate, bool) or not isinstance(rate, (int, float)) or not math.isfinite(rate) \
            or rate <= 0:
        raise ModelError(f"MJCF rate must be a positive number of Hz, got {rate!r}")
    mj = import_mujoco()
    st = settings or MujocoSettings()
    tm = build_model(params)
    h = 1.0 / float(rate)
    spec, tiny = mujoco_spec(tm, h, st, hold_forearm=True, visuals=True)
    sol = solve_closure(params, np.zeros(2))
    q0 = tm.q_from(sol.theta_a, sol.theta_e)
    asm = assembly_from_model(spec.compile(), tm, st, tiny)
    asm.set_state(q0, np.zeros(tm.model.nv))
    key = spec.add_key()
    key.name = KEYFRAME_NAME
    key.qpos = asm.data.qpos.copy()
    key.qvel = np.zeros(asm.model.nv)
    model = spec.compile()
    text = _full_precision(spec.to_xml(), model)
    _check_round_trip(text, model)
    solref = st.resolved_solref(h)
    header = (f"<!-- generated with tawex_pin {__version__} (MuJoCo {mj.__version__} MjSpec) from "
              f"preset {params.name!r}: the closed forearm-TAWEx chain. Welds fixture_base "
              f"(E1 = A1), fixture_end (E2 = A2), forearm_hold (world = A1); joint equalities: "
              f"wrist coupling of Eq. 33 (c_a = {params.wrist.c_a!r}). solref {list(solref)} "
              f"(time constant s, damping ratio), solimp {list(st.solimp)}; timestep {h!r} s, "
              f"RK4; tiny bodies {tiny} ({st.tiny_mass!r} kg, {st.tiny_inertia!r} kg m^2); "
              f"keyframe {KEYFRAME_NAME!r}: theta_a = 0, closure solved. Do not edit: run "
              f"`tawex export --format mjcf`. -->\n")
    return header + text


def export_mjcf(params: Params, path: str | Path, rate: float = 2000.0,
                settings: Any = None) -> Path:
    """Write the MJCF of the closed assembly to ``path`` (atomically).

    Args:
        params: The patient-specific parameters.
        path: The ``.xml`` file.
        rate: Integration rate [Hz] (``timestep = 1/rate``).
        settings: :class:`~tawex_pin.simulation.mujoco_twin.MujocoSettings`.

    Returns:
        ``path``.

    Raises:
        OutputError: ``path`` cannot be written (nothing is left behind).
        ModelError, ClosureError, DependencyError: see :func:`mjcf_text`.
    """
    p = Path(path)
    _check_target(p, "MJCF")
    text = mjcf_text(params, rate, settings)
    with atomic_path(p) as tmp:
        tmp.write_text(text)
    return p
