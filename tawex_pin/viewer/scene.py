"""3D views of the forearm-TAWEx assembly (Fig. 2, 10): meshcat scene, live viewer, static HTML.

Viewer choice: the drawing of Pinocchio's ``pinocchio.visualize.MeshcatVisualizer`` (the same
meshcat commands, sent by :class:`AssemblyDrawing` without importing ``pinocchio.visualize``)
with the visual ``GeometryModel`` built by ``pin.buildGeomFromUrdfString`` from the very URDF
text the model object was parsed from (:attr:`TawexModel.urdf`). The picture is then placed by
Pinocchio's own forward kinematics on the same ``pin.Model`` the dynamics use: what you see is
the model that is tested, not a second kinematic implementation (yourdfpy would re-do the
kinematics from the URDF and convert primitives through trimesh). Both are already
dependencies; Pinocchio's path needs no meshes and no extra package.

Meshcat 0.3.2 has no ``set_cam_pos``/``set_cam_target`` (Pinocchio's ``setCameraTarget``
calls them and fails), and its orbit controls always look at the scene origin. So the camera is
framed by (1) translating the whole drawing (node ``/meshcat/tawex``) so the centre of its
projected extent sits at the origin, (2) installing a perspective camera of
:data:`CAMERA_FOV_DEG` (the default 75 degrees distorts close-ups; a ``set_object`` of a
camera makes meshcat rebuild its projection and controls) and (3) setting the ``position``
property of ``/Cameras/default/rotated/<object>`` (a y-up frame: world ``(x, y, z)`` is
``(x, z, -y)`` there) at the distance where the projected drawing fills :data:`FILL` of the
view. The
grid is moved under the drawing and the axes helper hidden. These are scene-tree commands, so
the live viewer and the static HTML (which replays the server's scene tree) frame alike.

Static HTML: ``meshcat.Visualizer.static_html()`` asks the meshcat server for the scene; the
page inlines ``main.min.js`` and replays every command from ``data:`` URIs, so it needs no
network (the tests check there is no ``http(s)://`` script source and render it with the
network blocked). A page that is only written (:func:`view_html`, :func:`poses_html`,
:func:`empty_scene_html`, :func:`~tawex_pin.viewer.animation_html`) is drawn into a
``MeshcatScene(live=False)``: the scene tree of meshcat's server, kept by the server's own
command handler (:class:`SceneTreeWindow`) in this process, with no server subprocess, socket
or port (~0.5 s and ~0.45 CPU-s per page less); the page is the one the server would write,
byte for byte (tested on the same commands).

Poses: :mod:`tawex_pin.viewer.poses`; log replay: :mod:`tawex_pin.viewer.animation`.
"""

from __future__ import annotations

import contextlib
import functools
import io
import math
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..description.geometry import visual_items
from ..description.params import Params
from ..description.urdf import EXO_BODY_LINKS
from ..exceptions import DependencyError, TawexError
from ..fileio import atomic_path
from ..model import TawexModel, build_model
from .poses import FIG2_POSES, POSES, Pose, solve_pose

__all__ = [
    "FILL",
    "LINK_TO_BODY",
    "VIEW_DIRECTION",
    "AssemblyDrawing",
    "MeshcatScene",
    "SceneTreeWindow",
    "camera_framing",
    "empty_scene_html",
    "poses_html",
    "scene_bounds",
    "scene_points",
    "view_html",
    "visual_materials",
    "visual_model",
]


VIEW_DIRECTION = (-0.80, 0.22, 0.75)
"""Direction from the scene centre to the camera in the forearm frame A1 (radial side, a
little distal, above): the exoskeleton faces the camera, FE and RUD are both visible."""
FILL = 0.92
"""Share of the view (width or height, whichever binds) the drawing's projection fills."""
CAMERA_FOV_DEG = 35.0
"""Vertical field of view of the camera the scene installs [deg] (meshcat's default 75 deg
distorts a close-up too much)."""
ASPECT = 16.0 / 9.0
"""Width / height of the view the camera is framed for (the screenshots use it)."""
BACKGROUND = ((1.0, 1.0, 1.0), (0.86, 0.88, 0.91))
"""Top and bottom colours of the background gradient (RGB 0..1)."""

#: URDF link name -> body key of :func:`~tawex_pin.visual_geometry.visual_items`.
LINK_TO_BODY = {"forearm": "forearm", "carpal": "carpal", "hand": "hand",
                 **dict(zip(EXO_BODY_LINKS, ("exo_base", "pan", "link1", "link2", "link3",
                                             "link4", "link_joint"), strict=True))}


def _meshcat() -> Any:
    try:
        import meshcat
        import meshcat.geometry
    except ImportError as exc:  # pragma: no cover - meshcat is a dependency
        raise DependencyError(
            "the 3D viewer needs meshcat: pip install 'meshcat>=0.3.2'") from exc
    return meshcat


#: Pinocchio's ``MeshcatVisualizer`` turns a URDF cylinder (axis z) into a three.js cylinder
#: (axis y) by this intrinsic transform.
_CYLINDER_TO_THREE = np.array([[1.0, 0.0, 0.0, 0.0], [0.0, 0.0, -1.0, 0.0],
                               [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]])


class AssemblyDrawing:
    """One assembly drawn into a meshcat scene: the commands of Pinocchio's ``MeshcatVisualizer``.

    ``pinocchio.visualize.MeshcatVisualizer(model, None, gm)`` with ``initViewer(viewer=vis)``,
    ``loadViewerModel(rootNodeName=root)`` and ``display(q)`` sends, for the primitives of the
    assembly URDF (boxes, cylinders, spheres): the ``collisions`` group hidden, per visual a
    ``set_object`` (geometry, a ``MeshPhongMaterial`` of the URDF colour), the ``visuals``
    group shown, the ``frames`` group hidden, then per visual a ``set_transform`` of its
    placement by Pinocchio's forward kinematics. This class sends the same commands, in the
    same order, without importing ``pinocchio.visualize``: that package also imports its other
    viewers' dependencies (viser, trimesh, SciPy's spatial module), ~1 CPU-s per process. The
    pages are Pinocchio's byte for byte (checked on the five-pose page, the one-pose page and
    the replay with the UUIDs fixed). Pinocchio's visualizer also places the visuals once at
    the neutral kinematics before ``display``; the scene tree keeps only a node's last
    transform, so those commands are not sent here.

    Args:
        vis: The ``meshcat.Visualizer`` to draw into.
        model: Model object (its ``pin.Model`` places the visuals).
        gm: Its visual ``GeometryModel`` (:func:`visual_model`).
        root: Scene node of the drawing (e.g. ``tawex/flexion``).

    Raises:
        TawexError: a visual that is not a box, cylinder or sphere.
    """

    def __init__(self, vis: Any, model: TawexModel, gm: Any, root: str) -> None:
        import pinocchio as pin

        self.vis = vis
        self.model = model.model
        self.gm = gm
        self.root = root
        self._data = self.model.createData()
        self._gdata = pin.GeometryData(gm)
        vis[f"{root}/collisions"].set_property("visible", False)
        for go in gm.geometryObjects:
            vis[self.node_name(go)].set_object(_primitive(go), _material(go, pin))
        vis[f"{root}/visuals"].set_property("visible", True)
        vis[f"{root}/frames"].set_property("visible", False)

    def node_name(self, go: Any) -> str:
        """Scene node of a visual (``<root>/visuals/<name>``, Pinocchio's name)."""
        return f"{self.root}/visuals/{go.name}"

    def display(self, q: np.ndarray) -> None:
        """Place every visual at configuration ``q`` (Pinocchio's forward kinematics)."""
        import pinocchio as pin

        pin.forwardKinematics(self.model, self._data, q)
        pin.updateGeometryPlacements(self.model, self._data, self.gm, self._gdata)
        for go in self.gm.geometryObjects:
            M = self._gdata.oMg[self.gm.getGeometryId(go.name)]
            scale = np.diag(np.concatenate((np.array(go.meshScale).flatten(), [1.0])))
            self.vis[self.node_name(go)].set_transform(M.homogeneous @ scale)


def _primitive(go: Any) -> Any:
    """The meshcat geometry of a URDF primitive, as Pinocchio's ``loadPrimitive`` builds it."""
    mg = _meshcat().geometry
    g = go.geometry
    kind = type(g).__name__
    if kind == "Box":
        return mg.Box(tuple((2.0 * g.halfSide).tolist()))
    if kind == "Cylinder":
        return _rotated_cylinder(mg)(2.0 * g.halfLength, g.radius)
    if kind == "Sphere":
        return mg.Sphere(g.radius)
    raise TawexError(f"visual {go.name}: a {kind} is not drawn (only boxes, cylinders and "
                     "spheres are generated)")


@functools.cache
def _rotated_cylinder(mg: Any) -> Any:
    """``meshcat.geometry.Cylinder`` with Pinocchio's z-to-y intrinsic transform (one class)."""
    return type("RotatedCylinder", (mg.Cylinder,), {
        "intrinsic_transform": lambda self: _CYLINDER_TO_THREE})


def _material(go: Any, pin: Any) -> Any:
    """The ``MeshPhongMaterial`` Pinocchio's ``loadViewerGeometryObject`` gives a visual."""
    mg = _meshcat().geometry

    def colour(rgba: Any) -> int:
        return int(rgba[0] * 255) * 256**2 + int(rgba[1] * 255) * 256 + int(rgba[2] * 255)

    material = mg.MeshPhongMaterial()
    rgba = go.meshColor
    material.color = colour(rgba)
    if float(rgba[3]) != 1.0:
        material.transparent = True
        material.opacity = float(rgba[3])
    phong = go.meshMaterial
    if go.overrideMaterial and isinstance(phong, pin.GeometryPhongMaterial):
        material.emissive = colour(phong.meshEmissionColor)
        material.specular = colour(phong.meshSpecularColor)
        material.shininess = phong.meshShininess * 100.0
    return material


# --------------------------------------------------------------------------------------------
# poses
# --------------------------------------------------------------------------------------------


# --------------------------------------------------------------------------------------------
# geometry
# --------------------------------------------------------------------------------------------


def visual_model(model: TawexModel) -> Any:
    """The visual ``pin.GeometryModel`` of the assembly URDF, objects renamed after the items.

    Pinocchio names URDF visuals ``<link>_<k>``; they are renamed ``<link>_<item name>`` from
    :func:`~tawex_pin.visual_geometry.visual_items` (same order), e.g. ``exo_link2_bar_3``.
    """
    import pinocchio as pin

    gm = pin.buildGeomFromUrdfString(model.model, model.urdf, pin.GeometryType.VISUAL)
    items = visual_items(model.params)
    count: dict[str, int] = {}
    for go in gm.geometryObjects:
        link = model.model.frames[go.parentFrame].name
        k = count.get(link, 0)
        count[link] = k + 1
        body = LINK_TO_BODY.get(link)
        if body is not None and k < len(items[body]):
            go.name = f"{link}_{items[body][k]['name']}"
    return gm


def visual_materials(model: TawexModel, gm: Any) -> dict[str, str]:
    """Material name (a key of :data:`~tawex_pin.visual_geometry.MATERIALS`) per geometry name
    of :func:`visual_model`."""
    items = visual_items(model.params)
    out = {}
    for link, body in LINK_TO_BODY.items():
        for it in items[body]:
            out[f"{link}_{it['name']}"] = it["material"].removeprefix("tawex_")
    return {go.name: out.get(go.name, "") for go in gm.geometryObjects}


def _corners(go: Any) -> np.ndarray:
    """Corners of the local bounding box of a primitive (8 x 3)."""
    g = go.geometry
    kind = type(g).__name__
    if kind == "Box":
        h = np.asarray(g.halfSide, float)
    elif kind == "Cylinder":
        h = np.array([g.radius, g.radius, g.halfLength])
    elif kind == "Sphere":
        h = np.full(3, g.radius)
    else:  # pragma: no cover - only primitives are generated
        h = np.full(3, 0.01)
    s = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], float)
    return s * h


def _placements(model: TawexModel, gm: Any, q: np.ndarray) -> list[Any]:
    import pinocchio as pin

    data = model.model.createData()
    gdata = pin.GeometryData(gm)
    pin.forwardKinematics(model.model, data, q)
    pin.updateGeometryPlacements(model.model, data, gm, gdata)
    return [gdata.oMg[i].copy() for i in range(gm.ngeoms)]


def scene_points(model: TawexModel, gm: Any, qs: Sequence[np.ndarray]) -> np.ndarray:
    """World corners of the local bounding boxes of every visual at every ``q`` (M x 3) [m]."""
    pts = []
    corners = [_corners(go) for go in gm.geometryObjects]
    for q in qs:
        for M, c in zip(_placements(model, gm, q), corners, strict=True):
            pts.append(c @ M.rotation.T + M.translation)
    return np.concatenate(pts)


def scene_bounds(model: TawexModel, gm: Any, qs: Sequence[np.ndarray]) -> np.ndarray:
    """World bounding box ``[[xmin, ymin, zmin], [xmax, ymax, zmax]]`` of the visuals at ``qs``."""
    p = scene_points(model, gm, qs)
    return np.stack([p.min(axis=0), p.max(axis=0)])


def _view_axes(direction: Sequence[float]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    v = np.asarray(direction, float)
    v = v / np.linalg.norm(v)
    right = np.cross(-v, [0.0, 0.0, 1.0])
    right = right / np.linalg.norm(right)
    up = np.cross(right, -v)
    return v, right, up


def camera_framing(points: np.ndarray, direction: Sequence[float] = VIEW_DIRECTION,
                   aspect: float = ASPECT, fill: float = FILL) -> tuple[np.ndarray, np.ndarray]:
    """Target and camera offset that frame ``points`` (M x 3, world) [m].

    The target is the centre of the points' extents along the view axes; the distance is the
    smallest at which every point projects inside ``fill`` of the perspective view (vertical
    fov :data:`CAMERA_FOV_DEG`, width/height ``aspect``), points nearer the camera included.

    Returns:
        ``(target, offset)``: the camera sits at ``target + offset``.
    """
    pts = np.asarray(points, float).reshape(-1, 3)
    v, right, up = _view_axes(direction)
    B = np.column_stack([right, up, v])
    local = pts @ B
    mid = (local.min(axis=0) + local.max(axis=0)) / 2
    target = B @ mid
    rel = local - mid
    t = math.tan(math.radians(CAMERA_FOV_DEG) / 2) * fill
    need = np.max(np.maximum(rel[:, 2] + np.abs(rel[:, 1]) / t,
                             rel[:, 2] + np.abs(rel[:, 0]) / (t * aspect)))
    return target, v * float(need)


# --------------------------------------------------------------------------------------------
# the scene
# --------------------------------------------------------------------------------------------


class SceneTreeWindow:
    """A meshcat window that keeps the scene in this process instead of a server's.

    Each command goes, as :class:`meshcat.visualizer.ViewerWindow` sends it (``type``, ``path``,
    msgpack body), to the command handler of meshcat's own server
    (``meshcat.servers.zmqserver.ZMQWebSocketBridge.handle_zmq``) on a scene tree of this
    object, and :meth:`get_scene` asks that handler for the static page: the HTML the server
    would return for the same commands, without starting ``meshcat-server`` (a Python
    subprocess with a ZeroMQ socket and a web port). There is no live viewer to open.
    """

    server_proc = None
    """No server process (the attribute :class:`~meshcat.visualizer.ViewerWindow` has)."""
    web_url = None
    """No live viewer URL."""

    def __init__(self) -> None:
        _meshcat()
        from meshcat.servers.tree import SceneTree
        from meshcat.servers.zmqserver import ZMQWebSocketBridge

        class _Bridge(ZMQWebSocketBridge):  # the server's handler without its sockets
            def __init__(self) -> None:
                self.tree = SceneTree()
                self.websocket_pool: set[Any] = set()  # no browser connected
                self.zmq_socket = self  # the handler's replies come back to send()
                self.web_url = None
                self.reply = b""

            def send(self, data: bytes) -> None:
                self.reply = data

        self._bridge = _Bridge()

    def _handle(self, frames: list[bytes]) -> bytes:
        self._bridge.handle_zmq(frames)
        return bytes(self._bridge.reply)

    def send(self, command: Any) -> None:
        """Apply one meshcat command (``SetObject``, ``SetTransform``, ...) to the scene tree.

        Raises:
            TawexError: the handler refused the command (its ``error:`` reply).
        """
        import umsgpack

        data = command.lower()
        reply = self._handle([data["type"].encode("utf-8"), data["path"].encode("utf-8"),
                              umsgpack.packb(data)])
        if reply != b"ok":
            raise TawexError(f"meshcat scene tree: {data['type']} {data['path']}: "
                             f"{reply.decode(errors='replace')}")

    def get_scene(self) -> str:
        """The static HTML of the scene (meshcat's ``get_scene`` answer)."""
        return self._handle([b"get_scene"]).decode("utf-8")

    def get_image(self) -> Any:
        """Raises :class:`TawexError`: there is no browser to render an image (use
        :func:`tawex_pin.viewer.browser.screenshot` on the static page)."""
        raise TawexError("a scene kept in this process (live=False) has no browser to "
                         "capture an image from")


class MeshcatScene:
    """A meshcat scene holding assembly drawings.

    Use as a context manager; :meth:`close` stops the server this object started.

    Args:
        zmq_url: Connect to a running ``meshcat-server`` instead of starting one.
        quiet: Swallow meshcat's own "You can open the visualizer" message.
        live: With a meshcat server (started here unless ``zmq_url`` is given) that a browser
            can open at :attr:`url`; ``False``: the scene is kept in this process
            (:class:`SceneTreeWindow`), for :meth:`static_html` only (the same page, faster:
            no server subprocess).
    """

    ROOT = "tawex"

    def __init__(self, zmq_url: str | None = None, quiet: bool = True,
                 live: bool = True) -> None:
        meshcat = _meshcat()
        if not live and zmq_url is not None:
            raise TawexError(f"a scene with live=False has no server to connect to "
                             f"(zmq_url = {zmq_url!r})")
        self.live = bool(live)
        if live:
            buf = io.StringIO()
            with contextlib.redirect_stdout(buf) if quiet else contextlib.nullcontext():
                self.vis = meshcat.Visualizer(zmq_url=zmq_url)
        else:
            self.vis = meshcat.Visualizer(window=SceneTreeWindow())
        self._visualizers: list[AssemblyDrawing] = []
        self._points: list[np.ndarray] = []
        self._set_stage()

    # -- lifecycle ------------------------------------------------------------------------
    def __enter__(self) -> MeshcatScene:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    @property
    def url(self) -> str:
        """URL of the live viewer.

        Raises:
            TawexError: the scene is not live (``live=False``).
        """
        if not self.live:
            raise TawexError("this scene has no live viewer (MeshcatScene(live=False))")
        return str(self.vis.url())

    def close(self) -> None:
        """Stop the meshcat server started by this scene (if any)."""
        proc = getattr(self.vis.window, "server_proc", None)
        if proc is not None and proc.poll() is None:
            proc.terminate()
            try:
                proc.wait(timeout=5)
            except Exception:  # pragma: no cover
                proc.kill()
        if self.live:
            with contextlib.suppress(Exception):
                self.vis.window.zmq_socket.close(linger=0)

    # -- content --------------------------------------------------------------------------
    def _set_stage(self) -> None:
        top, bottom = BACKGROUND
        self.vis["/Background"].set_property("top_color", list(top))
        self.vis["/Background"].set_property("bottom_color", list(bottom))
        self.vis["/Axes"].set_property("visible", False)

    def add_assembly(self, model: TawexModel, q: np.ndarray, name: str,
                     offset: Sequence[float] = (0.0, 0.0, 0.0), gm: Any = None) -> Any:
        """Draw the assembly at configuration ``q``, shifted by ``offset`` [m] in the world.

        Returns:
            The :class:`AssemblyDrawing` (node ``tawex/<name>``).
        """
        gm = visual_model(model) if gm is None else gm
        viz = AssemblyDrawing(self.vis, model, gm, f"{self.ROOT}/{name}")
        q = self.shifted(model, q, offset)
        viz.display(q)
        self._visualizers.append(viz)
        self._points.append(scene_points(model, gm, [q]))
        return viz

    @staticmethod
    def shifted(model: TawexModel, q: np.ndarray, offset: Sequence[float]) -> np.ndarray:
        """``q`` with both floating bases translated by ``offset`` [m] in the world."""
        q = np.array(q, dtype=float, copy=True)
        off = np.asarray(offset, float)
        for sl in (model.q_forearm, model.q_exo_base):
            q[sl.start:sl.start + 3] += off
        return q

    def add_label(self, text: str, position: Sequence[float], height: float = 0.03,
                  direction: Sequence[float] = VIEW_DIRECTION) -> None:
        """A flat text label facing the camera at ``position`` (world, before centring) [m]."""
        meshcat = _meshcat()
        mg = meshcat.geometry
        from PIL import Image, ImageDraw, ImageFont

        try:
            font: Any = ImageFont.load_default(size=64)
        except TypeError:  # pragma: no cover - old Pillow
            font = ImageFont.load_default()
        left, top, right, bottom = font.getbbox(text)
        w, h = right - left + 24, bottom - top + 24
        img = Image.new("RGB", (w, h), (255, 255, 255))
        ImageDraw.Draw(img).text((12 - left, 12 - top), text, fill=(30, 30, 40, 255), font=font)
        buf = io.BytesIO()
        img.save(buf, format="PNG")
        tex = mg.ImageTexture(image=mg.PngImage(buf.getvalue()))
        mat = mg.MeshBasicMaterial(map=tex)
        width = height * w / h
        v, right_ax, up = _view_axes(direction)
        T = np.eye(4)
        T[:3, :3] = np.column_stack([right_ax, up, v])
        T[:3, 3] = np.asarray(position, float)
        node = self.vis[f"{self.ROOT}/labels/{text}"]
        node.set_object(mg.Box([width, height, 1e-4]), mat)
        node.set_transform(T)

    # -- camera ---------------------------------------------------------------------------
    def points(self) -> np.ndarray:
        """Corner points of everything drawn so far (world, before centring) [m]."""
        if not self._points:
            return np.array([[-0.2, -0.2, -0.1], [0.2, 0.2, 0.1]])
        return np.concatenate(self._points)

    def bounds(self) -> np.ndarray:
        """Bounding box of everything drawn so far (world, before centring) [m]."""
        p = self.points()
        return np.stack([p.min(axis=0), p.max(axis=0)])

    def include_points(self, points: np.ndarray) -> None:
        """Widen the framed region (e.g. by the poses of an animation, by a label)."""
        self._points.append(np.asarray(points, float).reshape(-1, 3))

    def frame_camera(self, direction: Sequence[float] = VIEW_DIRECTION, aspect: float = ASPECT,
                     fill: float = FILL) -> dict[str, list[float]]:
        """Centre the drawing at the origin, put the grid under it, place the camera.

        Returns:
            ``{"target", "camera", "bounds"}`` in world coordinates [m] (``camera`` relative
            to the target, which the drawing is shifted onto the origin by).
        """
        b = self.bounds()
        target, cam = camera_framing(self.points(), direction, aspect, fill)
        T = np.eye(4)
        T[:3, 3] = -target
        self.vis[self.ROOT].set_transform(T)
        self.vis["/Grid"].set_property("visible", False)
        mg = _meshcat().geometry
        self.vis["/Cameras/default/rotated"].set_object(
            mg.PerspectiveCamera(fov=CAMERA_FOV_DEG, aspect=aspect, near=0.01, far=50.0))
        # the camera node is y-up: world (x, y, z) -> (x, z, -y)
        self.vis["/Cameras/default/rotated/<object>"].set_property(
            "position", [float(cam[0]), float(cam[2]), float(-cam[1])])
        return {"target": target.tolist(), "camera": cam.tolist(), "bounds": b.tolist()}

    def static_html(self, controls: bool = False, caption: str | None = None) -> str:
        """Self-contained HTML of the scene (meshcat's static export).

        Args:
            controls: Keep meshcat's "Open Controls" panel (dat.GUI); hidden by default so
                that pages and screenshots show only the scene (the static page has no live
                server for the controls to act on).
            caption: With a caption (e.g. the parameters drawn), a legend of the colours
                under that heading is added at the bottom left.
        """
        html = str(self.vis.static_html())
        if not controls:
            html = (html.replace("</head>", HIDE_CONTROLS_CSS + "</head>", 1)
                    if "</head>" in html else HIDE_CONTROLS_CSS + html)
        if caption is not None:
            legend = colour_legend_html(caption)
            html = (html.replace("</body>", legend + "</body>", 1) if "</body>" in html
                    else html + legend)
        return html


# --------------------------------------------------------------------------------------------
# layouts
# --------------------------------------------------------------------------------------------


def _model(params: Params | TawexModel | None) -> TawexModel:
    if isinstance(params, TawexModel):
        return params
    return build_model(params)


HIDE_CONTROLS_CSS = "<style>.dg.ac, .dg.main, .dg.a { display: none !important; }</style>"
"""CSS that hides meshcat's dat.GUI control panel in the static HTML."""


#: What each material colour shows (the legend of the static page and screenshots).
LEGEND = (("skin", "forearm and hand"), ("exo_bar", "exoskeleton links"),
          ("exo_joint", "exoskeleton joints"), ("actuator", "actuators (joints 1, 2)"),
          ("pad", "mounting pads"), ("imu", "IMUs"),
          ("axis_x", "frame axes x / y / z (red / green / blue)"))


def caption_of(model: TawexModel) -> str:
    """The parameters a view shows, for its legend heading."""
    p = model.params
    return (f"preset {p.name}: c_a = {p.wrist.c_a:g}, d_y,5 = {1e3 * p.exo.d_5[1]:g} mm, "
            f"d_x,6 = {1e3 * p.exo.d_6[0]:g} mm")


def colour_legend_html(caption: str = "") -> str:
    """A small fixed HTML legend of the material colours (bottom left of the page)."""
    import html as _html

    from ..description.geometry import MATERIALS

    head = f"<div><b>{_html.escape(caption)}</b></div>" if caption else ""
    rows = head + "".join(
        f'<div><span style="display:inline-block;width:10px;height:10px;margin-right:6px;'
        f'background:rgb({",".join(str(round(255 * c)) for c in MATERIALS[m][:3])})">'
        f"</span>{text}</div>" for m, text in LEGEND)
    return ('<div id="tawex-legend" style="position:fixed;left:12px;bottom:12px;'
            "font:12px sans-serif;color:#222;background:rgba(255,255,255,0.85);"
            f'padding:6px 8px;border-radius:4px">{rows}</div>')


def _write(path: str | Path, html: str) -> Path:
    p = Path(path)
    with atomic_path(p) as tmp:
        tmp.write_text(html)
    return p


def build_view(scene: MeshcatScene, model: TawexModel, pose: str | Sequence[float] = "default",
               label: bool = False) -> Pose:
    """Draw one closed pose into ``scene`` and frame the camera on it."""
    p = solve_pose(model, pose)
    scene.add_assembly(model, p.q, "pose")
    if label:
        b = scene.bounds()
        scene.add_label(p.name, [(b[0, 0] + b[1, 0]) / 2, (b[0, 1] + b[1, 1]) / 2, b[0, 2]])
    scene.frame_camera()
    return p


def build_poses(scene: MeshcatScene, model: TawexModel,
                names: Sequence[str] = FIG2_POSES, per_row: int = 3,
                gap: float = 0.04) -> list[Pose]:
    """Draw the named poses side by side (rows of ``per_row``, screen-aligned), labelled."""
    poses = [solve_pose(model, n) for n in names]  # all solved before anything is drawn
    gm = visual_model(model)
    _v, right, up = _view_axes(VIEW_DIRECTION)
    # extents of each pose projected on the screen axes
    ext = []
    for p in poses:
        pts = scene_points(model, gm, [p.q])
        ext.append((pts @ right, pts @ up))
    col_w = max(float(r.max() - r.min()) for r, _ in ext) + gap
    row_h = max(float(u.max() - u.min()) for _, u in ext) + gap + 0.03  # room for the label
    for k, (p, (r, u)) in enumerate(zip(poses, ext, strict=True)):
        row, col = divmod(k, per_row)
        n_in_row = min(per_row, len(poses) - row * per_row)
        x0 = (col - (n_in_row - 1) / 2) * col_w
        y0 = -row * row_h
        # put the projected centre of this pose at (x0, y0) on the screen plane
        shift = right * (x0 - (r.max() + r.min()) / 2) + up * (y0 - (u.max() + u.min()) / 2)
        scene.add_assembly(model, p.q, p.name, offset=shift, gm=gm)
        rud, fe = POSES.get(p.name, tuple(np.degrees(p.theta_a)))
        text = p.name if (rud, fe) == (0.0, 0.0) else (
            f"{p.name} (FE {fe:+.0f} deg)" if rud == 0 else f"{p.name} (RUD {rud:+.0f} deg)")
        lab = right * x0 + up * (y0 - (u.max() - u.min()) / 2 - 0.012)
        scene.add_label(text, lab, height=0.022)
        scene.include_points(np.stack([lab - 0.012 * right, lab + 0.012 * right]))
    scene.frame_camera()
    return poses


def view_html(path: str | Path, params: Params | TawexModel | None = None,
              pose: str | Sequence[float] = "default") -> Path:
    """Write the static HTML of one closed pose.

    Raises:
        ClosureError: the pose is out of reach.
    """
    model = _model(params)
    with MeshcatScene(live=False) as scene:  # (build_view raises before anything is written)
        build_view(scene, model, pose)
        return _write(path, scene.static_html(caption=caption_of(model)))


def poses_html(path: str | Path, params: Params | TawexModel | None = None,
               names: Sequence[str] = FIG2_POSES) -> Path:
    """Write the static HTML of the Fig. 2 poses side by side."""
    model = _model(params)
    with MeshcatScene(live=False) as scene:
        build_poses(scene, model, names)
        return _write(path, scene.static_html(caption=caption_of(model)))


def empty_scene_html(path: str | Path) -> Path:
    """Write the static HTML of an empty scene with the same stage (background, grid, camera).

    This is the baseline the browser test compares a screenshot with.
    """
    with MeshcatScene(live=False) as scene:
        scene.frame_camera()
        return _write(path, scene.static_html())


# --------------------------------------------------------------------------------------------
# animation
# --------------------------------------------------------------------------------------------


# --------------------------------------------------------------------------------------------
# live viewer
# --------------------------------------------------------------------------------------------


@contextlib.contextmanager
def live_viewer(params: Params | TawexModel | None = None,
                pose: str | Sequence[float] = "default", poses: bool = False,
                zmq_url: str | None = None) -> Iterator[MeshcatScene]:
    """Open the assembly in a live meshcat viewer; yields the scene (its ``url`` to open).

    The server is stopped when the context exits.
    """
    model = _model(params)
    if poses:
        for n in FIG2_POSES:
            solve_pose(model, n)
    else:
        solve_pose(model, pose)
    with MeshcatScene(zmq_url=zmq_url) as scene:
        if poses:
            build_poses(scene, model)
        else:
            build_view(scene, model, pose)
        yield scene
