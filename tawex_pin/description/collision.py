"""Collision primitives of the generated URDFs, sized from the parameters like the visuals.

The skin of the forearm, the carpal spheres and the hand blocks are the visual skin primitives
of :mod:`tawex_pin.description.geometry` (same cylinders, spheres and boxes): the shape a designer
sees is the shape that is checked. The exoskeleton is wrapped in:

* a **capsule** around each link bar (from the origin of ``L_i`` to the origin of ``L_{i+1}``,
  ``d_{i+1}``; radius :data:`BAR_CAPSULE_RADIUS`, which contains the 4 x 9 mm bar section), so a
  longer link gives a longer capsule;
* the **cylinders** of the passive joints and of the two servo drums, as drawn.

URDF has no capsule element: a capsule is written as its exact decomposition, a cylinder of
the same radius and length plus a sphere on each end (``NAME``, ``NAME_end0``, ``NAME_end1``).
:func:`collision_shapes` gives the primitives with capsules kept whole (for ``coal``);
:func:`urdf_collision_items` the strings the ``tawex_collisions`` xacro macro reads.

Which pairs are checked (:data:`CHECKED_PAIRS`): every exoskeleton body against the forearm,
the carpal and the hand, except the two rigid attachments (the base on the forearm pad,
``exo_base``-``forearm``; the link joint on the hand pad, ``link_joint``-``hand``), whose
distance does not change with the pose.
"""

from __future__ import annotations

from collections.abc import Collection
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..rotations import rpy_from_matrix
from .geometry import BAR_SECTION, SKIN_ITEMS, visual_items
from .params import BODY_NAMES, Params

__all__ = [
    "BAR_CAPSULE_RADIUS",
    "CHECKED_PAIRS",
    "EXO_BODIES",
    "HUMAN_BODIES",
    "CollisionShape",
    "collision_shapes",
    "urdf_collision_items",
]

BAR_CAPSULE_RADIUS = 0.5 * float(np.hypot(*BAR_SECTION))
"""Radius of the capsule around a link bar [m]: the half-diagonal of the bar section."""

HUMAN_BODIES = ("forearm", "carpal", "hand")
"""Bodies of the forearm subsystem that carry collision skin."""
EXO_BODIES = ("exo_base", "pan", "link1", "link2", "link3", "link4", "link_joint")
"""Bodies of the exoskeleton (frames E1, L1..L6)."""
RIGID_PAIRS = (("exo_base", "forearm"), ("link_joint", "hand"))
"""Rigidly attached pairs (through the pads): not checked."""
CHECKED_PAIRS: tuple[tuple[str, str], ...] = tuple(
    (e, h) for e in EXO_BODIES for h in HUMAN_BODIES if (e, h) not in RIGID_PAIRS)
"""(exoskeleton body, human body) pairs whose clearance is checked."""


@dataclass(frozen=True, eq=False)
class CollisionShape:
    """One collision primitive in the frame of its body."""

    name: str
    """Unique name within the body."""
    body: str
    """Body name (see :data:`~tawex_pin.params.BODY_NAMES`)."""
    shape: str
    """``box``, ``cylinder``, ``sphere`` or ``capsule`` (axis: local z, centred)."""
    rotation: np.ndarray
    """Orientation in the body frame [-] (3x3)."""
    translation: np.ndarray
    """Centre in the body frame [m]."""
    size: np.ndarray | None = None
    """Box edge lengths [m]."""
    radius: float = 0.0
    """Radius of a cylinder, sphere or capsule [m]."""
    length: float = 0.0
    """Length of a cylinder, or of the cylindrical part of a capsule [m]."""

    def coal_geometry(self) -> Any:
        """The ``coal`` primitive (Box, Cylinder, Sphere, Capsule)."""
        import coal

        if self.shape == "box":
            assert self.size is not None
            return coal.Box(*(float(x) for x in self.size))
        if self.shape == "cylinder":
            return coal.Cylinder(self.radius, self.length)
        if self.shape == "sphere":
            return coal.Sphere(self.radius)
        return coal.Capsule(self.radius, self.length)

    def bounding_radius(self) -> float:
        """Radius of a sphere about :attr:`translation` containing the primitive [m]."""
        if self.shape == "box":
            assert self.size is not None
            return 0.5 * float(np.linalg.norm(self.size))
        if self.shape == "sphere":
            return self.radius
        if self.shape == "cylinder":
            return float(np.hypot(self.radius, 0.5 * self.length))
        return self.radius + 0.5 * self.length


def _rpy_matrix(rpy: np.ndarray) -> np.ndarray:
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    Rz = np.array([[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]])
    Ry = np.array([[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]])
    Rx = np.array([[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]])
    return Rz @ Ry @ Rx


def _from_visual(body: str, it: dict[str, str]) -> CollisionShape:
    R = _rpy_matrix(np.array(it["rpy"].split(), float))
    p = np.array(it["xyz"].split(), float)
    if it["shape"] == "box":
        return CollisionShape(it["name"], body, "box", R, p,
                              size=np.array(it["size"].split(), float))
    return CollisionShape(it["name"], body, it["shape"], R, p, radius=float(it["radius"]),
                          length=float(it.get("length", 0.0)))


def collision_shapes(params: Params, bodies: Collection[str] | None = None,
                     visuals: dict[str, list[dict[str, str]]] | None = None
                     ) -> dict[str, list[CollisionShape]]:
    """Collision primitives per body (capsules whole), see the module docstring.

    Args:
        params: Parameters; the wrist and exoskeleton geometry set the sizes.
        bodies: Only these bodies' primitives (the others are empty lists); default all
            (:data:`HUMAN_BODIES` depend on the wrist only, :data:`EXO_BODIES` on the
            exoskeleton only).
        visuals: ``visual_items(params)`` if already built (all bodies); built here if None.
    """
    vis = visual_items(params, bodies) if visuals is None else visuals
    if visuals is not None and bodies is not None:
        vis = {name: (items if name in bodies else []) for name, items in visuals.items()}
    out: dict[str, list[CollisionShape]] = {name: [] for name in BODY_NAMES}
    for body in HUMAN_BODIES:
        out[body] = [_from_visual(body, it) for it in vis[body]
                     if it["name"].split("_")[0] in SKIN_ITEMS]
    for body in EXO_BODIES:
        for it in vis[body]:
            kind = it["name"].split("_")[0]
            if kind == "bar":
                s = _from_visual(body, it)
                assert s.size is not None
                out[body].append(CollisionShape(
                    f"capsule_{it['name']}", body, "capsule", s.rotation, s.translation,
                    radius=BAR_CAPSULE_RADIUS, length=float(s.size[2])))
            elif kind in ("joint", "actuator"):
                out[body].append(_from_visual(body, it))
    return out


def _f(x: float) -> str:
    v = float(x)
    return "0" if abs(v) < 1e-15 else repr(v)


def _v(a: Any) -> str:
    return " ".join(_f(x) for x in np.asarray(a, dtype=float))


def _strings(name: str, shape: str, R: np.ndarray, p: np.ndarray, **dims: Any
             ) -> dict[str, str]:
    out = {"name": name, "shape": shape, "xyz": _v(p), "rpy": _v(rpy_from_matrix(R))}
    for k, val in dims.items():
        out[k] = _v(val) if k == "size" else _f(val)
    return out


def urdf_collision_items(params: Params, visuals: dict[str, list[dict[str, str]]] | None = None
                         ) -> dict[str, list[dict[str, str]]]:
    """Collision items per body as strings for the xacro templates (capsules decomposed).

    Args:
        params: Parameters.
        visuals: ``visual_items(params)`` if already built (as in
            :func:`~tawex_pin.description.urdf.template_parameters`); built here if None.

    Returns:
        ``{body: [{name, shape (box|cylinder|sphere), xyz, rpy, size|radius|length}]}``.
    """
    out: dict[str, list[dict[str, str]]] = {}
    for body, shapes in collision_shapes(params, visuals=visuals).items():
        items: list[dict[str, str]] = []
        for s in shapes:
            if s.shape == "box":
                items.append(_strings(s.name, "box", s.rotation, s.translation, size=s.size))
            elif s.shape == "capsule":
                items.append(_strings(s.name, "cylinder", s.rotation, s.translation,
                                      radius=s.radius, length=s.length))
                axis = s.rotation[:, 2]
                for k, sign in enumerate((-1.0, 1.0)):
                    items.append(_strings(f"{s.name}_end{k}", "sphere", np.eye(3),
                                          s.translation + sign * 0.5 * s.length * axis,
                                          radius=s.radius))
            elif s.shape == "cylinder":
                items.append(_strings(s.name, "cylinder", s.rotation, s.translation,
                                      radius=s.radius, length=s.length))
            else:
                items.append(_strings(s.name, "sphere", s.rotation, s.translation,
                                      radius=s.radius))
        out[body] = items
    return out
