"""Visual primitives of the generated URDFs, sized from the parameters (no meshes).

Each body gets a list of items ``{name, shape, xyz, rpy, size|radius|length, material, rgba}``
(strings, SI units) that ``urdf/xacro/macros.xacro`` turns into ``<visual>`` elements. Boxes
and cylinders follow the URDF conventions (a box is centred on its origin, a cylinder's axis is
its local ``z``).

What is drawn, and where its size comes from:

* **forearm** (skin): stacked cylinders along the forearm ``y`` axis through the wrist centre
  ``d_S1``, tapering towards the wrist. Their radius at the IMU makes the dorsal skin sit a pad
  thickness (:data:`FOREARM_PAD`) below ``A1``, so a wrist centre deeper below the IMU gives a
  thicker forearm. A dark pad carries the A1 IMU.
* **carpal** (skin): a sphere at each wrist rotation centre (``d_S2`` apart), closing the joint.
* **hand** (skin): palm, fingers and thumb blocks laid out in the frame of the second wrist
  stage: the dorsal surface is a pad thickness (:data:`HAND_PAD`) below ``A2`` (``d_S3``), the
  palm ends just beyond ``A2``. Thumb on the ``-x`` (radial) side of this right hand.
* **exoskeleton** (anodised blue bars, aluminium joints, charcoal actuators): in body ``L_i``
  a bar from the origin of ``L_i`` to the origin of ``L_{i+1}`` (``d_{i+1}``; ``d_1`` in the
  base, ``d_7`` to ``E2`` in the link joint), so a longer link gives a longer bar; a cylinder
  along each passive joint axis (centred on the joint origin; the joint-6 bearing rises from
  it on the dorsal side, which keeps it out of the hand when ``L6`` sits on the hand pad as in
  the ``authors-code`` preset); a servo drum on the two actuated joints (in the parent body,
  like a housing).
* **frames** A1, A2, E1, E2: small RGB triads (x red, y green, z blue) and green IMU boxes on
  A1, A2.

The sizes that are not given by the paper (bar section, radii, hand width...) are the
constants below, close to the real device and an adult hand.
"""

from __future__ import annotations

from collections.abc import Collection
from typing import Any

import numpy as np

from ..rotations import rpy_from_matrix
from .params import BODY_NAMES, EXO_JOINT_AXES, Params

__all__ = [
    "BAR_SECTION",
    "EXO_ITEMS",
    "FOREARM_PAD",
    "HAND_PAD",
    "MATERIALS",
    "SKIN_ITEMS",
    "visual_items",
]

#: Material name -> RGBA (0..1). Colours are chosen far apart in hue so a screenshot can be
#: checked by colour: skin (orange-beige), exo bars (blue), joints (light grey), actuators
#: (charcoal), pads (dark grey), IMUs (green).
MATERIALS: dict[str, tuple[float, float, float, float]] = {
    "skin": (0.93, 0.72, 0.58, 1.0),
    "exo_bar": (0.16, 0.38, 0.82, 1.0),
    "exo_joint": (0.74, 0.76, 0.80, 1.0),
    "actuator": (0.14, 0.14, 0.16, 1.0),
    "pad": (0.28, 0.28, 0.30, 1.0),
    "imu": (0.10, 0.62, 0.30, 1.0),
    "axis_x": (0.90, 0.10, 0.10, 1.0),
    "axis_y": (0.10, 0.75, 0.10, 1.0),
    "axis_z": (0.10, 0.10, 0.90, 1.0),
}

SKIN_ITEMS = ("forearm", "wrist", "palm", "fingers", "thumb")
"""Name prefixes of the skin items (forearm, carpal and hand bodies)."""
EXO_ITEMS = ("bar", "joint", "actuator")
"""Name prefixes of the exoskeleton link and joint items."""

FOREARM_PAD = 0.015
"""Height of the forearm pad between the dorsal skin and A1 [m]."""
HAND_PAD = 0.006
"""Thickness of the hand pad between the hand dorsum and A2 [m]."""
BAR_SECTION = (0.004, 0.009)
"""Cross-section of a link bar [m]: along the joint axis (plate thickness), across it."""
JOINT_RADIUS, JOINT_LENGTH = 0.0055, 0.014
"""Passive joint cylinder [m]."""
ACTUATOR_RADIUS, ACTUATOR_LENGTH = 0.012, 0.020
"""Servo drum on joints 1 and 2 [m] (Dynamixel XL-430 footprint ~ 28 x 34 mm)."""
TRIAD_LENGTH, TRIAD_WIDTH = 0.020, 0.002
"""Arms of the frame triads [m]."""

_FOREARM_LENGTH = 0.21  # wrist centre to the proximal end [m]
_FOREARM_SEGMENTS = 6
_WRIST_RADIUS_RATIO = 0.82  # forearm radius at the wrist / at the IMU
_PROXIMAL_RADIUS_RATIO = 1.12  # forearm radius at the proximal end / at the IMU
_PALM = (0.080, 0.030)  # width (x), thickness (z) [m]
_PALM_START = 0.004  # palm starts this far distal of the second wrist centre [m]
_PALM_BEYOND_A2 = 0.032  # palm ends this far distal of A2 [m]
_FINGERS = (0.074, 0.080, 0.020)  # width, length, thickness [m]
_THUMB = (0.022, 0.055, 0.022)  # width, length, thickness [m]
_AXES = {"x": np.array([1.0, 0.0, 0.0]), "y": np.array([0.0, 1.0, 0.0]),
         "z": np.array([0.0, 0.0, 1.0])}


# --------------------------------------------------------------------------------------------
# helpers
# --------------------------------------------------------------------------------------------


def _f(x: float) -> str:
    v = float(x)
    return "0" if abs(v) < 1e-15 else repr(v)


def _v(a: Any) -> str:
    return " ".join(_f(x) for x in np.asarray(a, dtype=float))


def _frame_with_z(z: np.ndarray, x_hint: np.ndarray | None = None) -> np.ndarray:
    """Rotation whose z column is ``z`` and whose x column is ``x_hint`` made orthogonal."""
    z = z / np.linalg.norm(z)
    candidates = [] if x_hint is None else [np.asarray(x_hint, float)]
    candidates += [_AXES["x"], _AXES["y"], _AXES["z"]]
    for c in candidates:
        x = c - (c @ z) * z
        if np.linalg.norm(x) > 1e-6:
            x = x / np.linalg.norm(x)
            return np.column_stack([x, np.cross(z, x), z])
    raise AssertionError("unreachable")  # pragma: no cover


def _item(name: str, shape: str, material: str, xyz: Any, R: np.ndarray | None = None,
          **dims: Any) -> dict[str, str]:
    out = {"name": name, "shape": shape, "xyz": _v(xyz),
           "rpy": "0 0 0" if R is None else _v(rpy_from_matrix(np.asarray(R, float))),
           "material": f"tawex_{material}", "rgba": _v(MATERIALS[material])}
    for k, val in dims.items():
        out[k] = _v(val) if k == "size" else _f(val)
    return out


def _box(name: str, material: str, lo: Any, hi: Any) -> dict[str, str]:
    """Axis-aligned box between corners ``lo`` and ``hi``."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    return _item(name, "box", material, (lo + hi) / 2, None, size=np.abs(hi - lo))


def _cylinder(name: str, material: str, centre: Any, axis: np.ndarray, radius: float,
              length: float) -> dict[str, str]:
    return _item(name, "cylinder", material, centre, _frame_with_z(np.asarray(axis, float)),
                 radius=radius, length=length)


def _triad(prefix: str, R: np.ndarray, p: np.ndarray) -> list[dict[str, str]]:
    """Three thin boxes showing the axes of the frame ``(R, p)`` of the body."""
    out = []
    for k, ax in enumerate("xyz"):
        d = R[:, k]
        size = np.full(3, TRIAD_WIDTH)
        size[2] = TRIAD_LENGTH
        out.append(_item(f"{prefix}_axis_{ax}", "box", f"axis_{ax}", p + d * TRIAD_LENGTH / 2,
                         _frame_with_z(d), size=size))
    return out


def _transform_items(items: list[dict[str, Any]], R: np.ndarray, p: np.ndarray
                     ) -> list[dict[str, str]]:
    """Re-express items given as (centre, rotation) in another frame: ``x' = R x + p``."""
    out = []
    for it in items:
        c = R @ np.asarray(it.pop("_c"), float) + p
        rot = R @ np.asarray(it.pop("_R"), float)
        it["xyz"], it["rpy"] = _v(c), _v(rpy_from_matrix(rot))
        out.append(it)
    return out


# --------------------------------------------------------------------------------------------
# bodies
# --------------------------------------------------------------------------------------------


def _forearm(params: Params) -> list[dict[str, str]]:
    w = params.wrist
    cx, yw, cz = (float(v) for v in w.d_S1)
    r_imu = max(abs(cz) - FOREARM_PAD, 0.012)
    r_w = _WRIST_RADIUS_RATIO * r_imu
    r_p = _PROXIMAL_RADIUS_RATIO * r_imu
    s_imu = max(yw, 1e-3)  # distance wrist centre -> IMU along the forearm

    def radius(s: float) -> float:  # s: distance proximal of the wrist centre
        if s <= s_imu:
            return r_w + (r_imu - r_w) * s / s_imu
        return r_imu + (r_p - r_imu) * min(1.0, (s - s_imu) / max(_FOREARM_LENGTH - s_imu, 1e-3))

    items = []
    seg = _FOREARM_LENGTH / _FOREARM_SEGMENTS
    for k in range(_FOREARM_SEGMENTS):
        s0, s1 = k * seg, (k + 1) * seg
        r = radius(0.5 * (s0 + s1))
        # overlap neighbours a little so the stack has no gaps
        items.append(_cylinder(f"forearm_{k}", "skin", [cx, yw - 0.5 * (s0 + s1), cz],
                               _AXES["y"], r, seg * 1.02))
    top = cz + radius(yw)  # dorsal skin under A1
    half = 0.0225
    items.append(_box("A1_pad", "pad", [-half, -half, min(top - 0.008, -1e-3)],
                      [half, half, -0.0005]))
    items.append(_box("A1_imu", "imu", [-0.010, -0.008, -0.0005], [0.010, 0.008, 0.005]))
    items += _triad("A1", np.eye(3), np.zeros(3))
    return items


def _carpal(params: Params) -> list[dict[str, str]]:
    w = params.wrist
    r = _WRIST_RADIUS_RATIO * max(abs(float(w.d_S1[2])) - FOREARM_PAD, 0.012)
    items = [_item("wrist_0", "sphere", "skin", np.zeros(3), None, radius=0.97 * r)]
    if float(np.linalg.norm(w.d_S2)) > 1e-3:
        items.append(_item("wrist_1", "sphere", "skin", w.d_S2, None, radius=0.97 * r))
    return items


def _hand(params: Params) -> list[dict[str, str]]:
    """Hand blocks laid out in the second-stage frame W2, re-expressed in the hand frame A2."""
    w = params.wrist
    d3 = np.asarray(w.d_S3, float)
    top = d3[2] - HAND_PAD  # dorsal skin (W2 z)
    pw, pt = _PALM
    y1 = max(d3[1] + _PALM_BEYOND_A2, _PALM_START + 0.03)
    raw: list[dict[str, Any]] = []

    def block(name: str, lo: list[float], hi: list[float]) -> None:
        lo_a, hi_a = np.asarray(lo), np.asarray(hi)
        raw.append({"name": name, "shape": "box", "size": _v(np.abs(hi_a - lo_a)),
                    "material": "tawex_skin", "rgba": _v(MATERIALS["skin"]),
                    "_c": (lo_a + hi_a) / 2, "_R": np.eye(3)})

    cx = d3[0]
    block("palm", [cx - pw / 2, _PALM_START, top - pt], [cx + pw / 2, y1, top])
    fw, fl, ft = _FINGERS
    block("fingers", [cx - fw / 2, y1 - 0.002, top - 0.004 - ft],
          [cx + fw / 2, y1 + fl, top - 0.004])
    tw, tl, tt = _THUMB
    block("thumb", [cx - pw / 2 - tw + 0.004, _PALM_START + 0.012, top - pt + 0.002],
          [cx - pw / 2 + 0.004, _PALM_START + 0.012 + tl, top - pt + 0.002 + tt])
    # W2 -> A2: x_A2 = R_S3^T (x_W2 - d_S3)
    Rt = np.asarray(w.R_S3, float).T
    items = _transform_items(raw, Rt, -Rt @ d3)
    half = 0.0225
    items.append(_box("A2_pad", "pad", [-half, -0.020, -HAND_PAD], [half, 0.020, -0.0005]))
    items.append(_box("A2_imu", "imu", [-0.010, -0.008, -0.0005], [0.010, 0.008, 0.005]))
    items += _triad("A2", np.eye(3), np.zeros(3))
    return items


def _bar(name: str, d: np.ndarray, plate_normal: np.ndarray) -> list[dict[str, str]]:
    length = float(np.linalg.norm(d))
    if length < 1e-4:
        return []
    t, wdt = BAR_SECTION
    R = _frame_with_z(d, plate_normal)  # x = plate normal (thin), y across (wide)
    return [_item(name, "box", "exo_bar", d / 2, R, size=[t, wdt, length])]


def _exo(params: Params) -> dict[str, list[dict[str, str]]]:
    exo = params.exo
    keys = ("exo_base", "pan", "link1", "link2", "link3", "link4", "link_joint")
    out: dict[str, list[dict[str, str]]] = {k: [] for k in keys}
    d = exo.translations
    Rs = exo.rotations
    axes = [_AXES[a] for a in EXO_JOINT_AXES]
    # bar of body k (0 = base, frame E1; k = 1..6 frame L_k) to the next joint origin
    for k in range(7):
        normal = axes[k - 1] if k > 0 else Rs[0] @ axes[0]
        out[keys[k]] += _bar(f"bar_{k}", np.asarray(d[k], float), normal)
    for i in range(6):  # joint i+1: origin of L_{i+1}
        if i < 2:  # actuated: servo drum in the parent body, below/behind the joint origin
            parent = keys[i]
            a_par = Rs[i] @ axes[i]
            c = np.asarray(d[i], float) - a_par * (ACTUATOR_LENGTH / 2 - 0.002) * (
                1.0 if i == 0 else 0.0)
            out[parent].append(_cylinder(f"actuator_{i + 1}", "actuator", c, a_par,
                                         ACTUATOR_RADIUS, ACTUATOR_LENGTH))
        else:
            # a bearing about a dorsal-normal axis (z: joint 6) stands on its joint origin and
            # rises from it, like the real one on its plate; the others are centred
            lift = 0.4 * JOINT_LENGTH if EXO_JOINT_AXES[i] == "z" else 0.0
            out[keys[i + 1]].append(_cylinder(f"joint_{i + 1}", "exo_joint",
                                              axes[i] * lift, axes[i], JOINT_RADIUS,
                                              JOINT_LENGTH))
    out["exo_base"] += _triad("E1", np.eye(3), np.zeros(3))
    out["link_joint"] += _triad("E2", np.asarray(exo.R_7, float), np.asarray(exo.d_7, float))
    return out


def visual_items(params: Params, bodies: Collection[str] | None = None
                 ) -> dict[str, list[dict[str, str]]]:
    """Visual items per body name (see :data:`~tawex_pin.params.BODY_NAMES`).

    Args:
        params: Parameters; the wrist and exoskeleton geometry set the sizes.
        bodies: Only these bodies' items (the others are empty lists); default all. The
            forearm, carpal and hand items depend on the wrist only, the exoskeleton's on
            ``params.exo`` only.

    Returns:
        ``{body: [item, ...]}`` with every value a string (SI units), in the form the
        ``tawex_visuals`` xacro macro reads.
    """
    want = set(BODY_NAMES) if bodies is None else set(bodies)
    out: dict[str, list[dict[str, str]]] = {name: [] for name in BODY_NAMES}
    for name, build in (("forearm", _forearm), ("carpal", _carpal), ("hand", _hand)):
        if name in want:
            out[name] = build(params)
    exo = _exo(params) if want - {"forearm", "carpal", "hand"} else {}
    out.update({k: v for k, v in exo.items() if k in want})
    return out
