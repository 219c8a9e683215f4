"""URDF generation from the xacro templates in ``urdf/xacro``: render, validate, write, check drift.

Pipeline: :class:`~tawex_pin.params.Params` -> *template parameters* (a document of strings:
every transform as ``xyz``/``rpy``, every body's inertial block, every joint) -> ``xacro`` (the
PyPI package, no ROS; in process the document is handed over as the argument ``params_data``,
the xacro command reads it from the YAML file ``params`` with ``xacro.load_yaml``) -> URDF text
with a "generated from ... with ..." header -> validation (physical inertias, parsed by yourdfpy
and by Pinocchio) -> files. The same template parameters are written beside the URDFs, so
``xacro urdf/xacro/assembly.urdf.xacro params:=../generated/tawex.params.yaml`` reproduces
them with the plain xacro command (xacro takes a relative ``params`` from the template's
directory).

The loop closures and the wrist coupling cannot live in a URDF tree; they go to the *closure side
file* ``tawex_assembly.closures.yaml`` (format ``tawex-closures/1``, see
:func:`closure_spec` and ``docs/urdf.md``), which :mod:`tawex_pin.model` reads.
"""

from __future__ import annotations

import functools
import hashlib
import io
import json
import os
import shutil
import tempfile
import threading
import xml.dom.minidom
import xml.parsers.expat
from collections import OrderedDict
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from .._version import __version__
from ..exceptions import OutputError, UrdfError
from ..fileio import ensure_dir, yaml_dump
from ..rotations import rpy_from_matrix
from .collision import urdf_collision_items
from .geometry import visual_items
from .params import BODY_NAMES, EXO_JOINT_AXES, WRIST_JOINT_AXES, Params
from .resources import urdf_root

__all__ = [
    "CLOSURE_FORMAT",
    "MUJOCO_BOUND_INERTIA",
    "MUJOCO_BOUND_MASS",
    "RENDER_CACHE_SIZE",
    "GeneratedUrdfs",
    "check_drift",
    "clear_render_cache",
    "closure_spec",
    "generate",
    "generated_dir",
    "render",
    "template_dir",
    "template_parameters",
    "validate_urdf",
    "write",
]

CLOSURE_FORMAT = "tawex-closures/1"
SUBSYSTEMS = {"exo": "tawex_exo", "forearm": "tawex_forearm", "assembly": "tawex_assembly"}
EXO_JOINT_NAMES = tuple(f"exo_joint{i}" for i in range(1, 7))
WRIST_JOINT_NAMES = ("wrist_rz1", "wrist_rx1", "wrist_rz2", "wrist_rx2")
EXO_BODY_LINKS = ("exo_base", "exo_pan", "exo_link1", "exo_link2", "exo_link3", "exo_link4",
                  "exo_link_joint")
_AXIS = {"x": "1 0 0", "y": "0 1 0", "z": "0 0 1"}
MUJOCO_BOUND_MASS = 1e-9
"""Mass MuJoCo's URDF importer gives each massless link (``<compiler boundmass>``) [kg]."""
MUJOCO_BOUND_INERTIA = 1e-12
"""Principal inertia it gives them (``<compiler boundinertia>``) [kg m²]."""


def template_dir() -> Path:
    """``urdf/xacro``: the xacro templates (see :mod:`.resources`)."""
    return urdf_root() / "xacro"


def generated_dir() -> Path:
    """``urdf/generated``: the committed URDFs of the ``paper`` preset (see :mod:`.resources`)."""
    return urdf_root() / "generated"


def _num(x: float) -> str:
    x = float(x)
    if x == 0.0:
        return "0"
    return repr(x)


def _vec(v: Any) -> str:
    return " ".join(_num(x) for x in np.asarray(v, dtype=float))


def _rpy(R: np.ndarray) -> str:
    """URDF roll-pitch-yaw of ``R = Rz(y) Ry(p) Rx(r)`` as text (exact zeros for identity)."""
    R = np.asarray(R, dtype=float)
    if np.array_equal(R, np.eye(3)):
        return "0 0 0"
    return _vec(rpy_from_matrix(R))


def _placement(R: np.ndarray, d: np.ndarray) -> dict[str, str]:
    return {"xyz": _vec(d), "rpy": _rpy(R)}


def template_parameters(params: Params) -> dict[str, Any]:
    """The document the xacro templates consume (all strings, SI units).

    Raises:
        UrdfError: if ``params`` has no inertial data (a URDF needs it).
    """
    if params.inertia is None:
        raise UrdfError("params.inertia is missing: a URDF needs the mass properties")
    bodies = {}
    for name in BODY_NAMES:
        b = params.inertia[name]
        I = b.inertia
        bodies[name] = {
            # the data as the source gives it, in its frame (BodyInertia.frame)
            "mass": _num(b.mass), "com": _vec(b.com_body), "rpy": _rpy(b.frame),
            "ixx": _num(I[0, 0]), "ixy": _num(I[0, 1]), "ixz": _num(I[0, 2]),
            "iyy": _num(I[1, 1]), "iyz": _num(I[1, 2]), "izz": _num(I[2, 2]),
        }
    exo = params.exo
    joints = []
    for i in range(6):
        joints.append({
            "name": EXO_JOINT_NAMES[i],
            **_placement(exo.rotations[i], exo.translations[i]),
            "axis": _AXIS[EXO_JOINT_AXES[i]],
            "lower": _num(exo.joint_lower[i]), "upper": _num(exo.joint_upper[i]),
            "effort": _num(exo.torque_limit if i < 2 else 0.0),
            "velocity": _num(exo.velocity_limit),
            "damping": _num(params.dynamics.damping_exo),
        })
    w = params.wrist
    ranges = {"z": w.rud_range, "x": w.fe_range}
    wrist_placements = [(w.R_S1, w.d_S1), (np.eye(3), np.zeros(3)), (w.R_S2, w.d_S2),
                        (np.eye(3), np.zeros(3))]
    wjoints = []
    for k in range(4):
        lo, hi = ranges[WRIST_JOINT_AXES[k]]
        wjoints.append({
            "name": WRIST_JOINT_NAMES[k],
            **_placement(*wrist_placements[k]),
            "axis": _AXIS[WRIST_JOINT_AXES[k]],
            "lower": _num(lo), "upper": _num(hi),
            "effort": "0", "velocity": _num(10.0),
            # damping acts on theta_a (closure side file), not on the four joints
            "damping": "0",
        })
    visuals = visual_items(params)
    return {
        "format": "tawex-template-params/1",
        "preset": params.name,
        "identity": {"xyz": "0 0 0", "rpy": "0 0 0"},
        "bodies": bodies,
        "exo": {"joints": joints, "T_7": _placement(exo.R_7, exo.d_7)},
        "wrist": {"joints": wjoints, "T_S3": _placement(w.R_S3, w.d_S3)},
        "base": {"forearm": {"xyz": "0 0 0", "rpy": "0 0 0"},
                 "exo": {"xyz": "0 0 0", "rpy": "0 0 0"}},
        "visuals": visuals,
        "mujoco": {"boundmass": _num(MUJOCO_BOUND_MASS),
                   "boundinertia": _num(MUJOCO_BOUND_INERTIA)},
        "collisions": urdf_collision_items(params, visuals),
    }


def closure_spec(params: Params) -> dict[str, Any]:
    """The closure side file (format ``tawex-closures/1``).

    ``closures``: 6D welds between two frames (names of URDF links), with
    ``placement1``/``placement2`` of the constraint frame in each (identity here), and
    ``active_by_default`` (the forearm hold is optional: ``world``-``A1``).
    ``couplings``: linear joint couplings ``q_joint = coefficient * coordinate`` that realise
    Eq. 33 (coordinates ``theta_rud``, ``theta_fe``; the wrist damping acts on them).
    """
    S = params.wrist.coupling
    ident = {"xyz": [0.0, 0.0, 0.0], "rpy": [0.0, 0.0, 0.0]}
    coords = ["theta_rud", "theta_fe"]
    return {
        "format": CLOSURE_FORMAT,
        "preset": params.name,
        "closures": [
            {"name": "fixture_base", "type": "weld6d", "frame1": "A1", "frame2": "E1",
             "placement1": ident, "placement2": ident, "active_by_default": True,
             "note": "Eq. 3/10: E1 = A1 (exo base IMU fixed to the forearm pad)"},
            {"name": "fixture_end", "type": "weld6d", "frame1": "A2", "frame2": "E2",
             "placement1": ident, "placement2": ident, "active_by_default": True,
             "note": "Eq. 3/10: E2 = A2 (exo end fixed to the hand pad)"},
            {"name": "forearm_hold", "type": "weld6d", "frame1": "world", "frame2": "A1",
             "placement1": ident, "placement2": ident, "active_by_default": False,
             "note": "third constraint of the authors' simulations: forearm held in place"},
        ],
        "couplings": [
            {"name": "wrist", "type": "linear", "coordinates": coords,
             "joints": list(WRIST_JOINT_NAMES),
             "matrix": [[float(x) for x in row] for row in S],
             "coordinate_damping": [params.dynamics.damping_wrist] * 2,
             "note": "Eq. 33: q_joints = matrix @ [theta_rud, theta_fe], c_a = "
                     f"{params.wrist.c_a!r}"},
        ],
        "base_damping": params.dynamics.damping_base,
    }


def _dump(doc: Any, sort_keys: bool) -> str:
    """The template parameters as YAML: :func:`~tawex_pin.fileio.yaml_dump` (libyaml's emitter,
    4 ms instead of 27 ms; the text of ``yaml.safe_dump`` for these string-keyed documents of
    strings, compared on the presets, random parameters and odd preset names in
    tests/description/test_render_cache.py)."""
    return yaml_dump(doc, sort_keys)


def _digest_of(sorted_text: str) -> str:
    return hashlib.sha256(sorted_text.encode()).hexdigest()[:16]


RENDER_CACHE_SIZE = 32
"""Rendered URDF texts :func:`render` keeps (least recently used dropped first); as many
xacro outputs are kept under their name-free key (see :func:`render`)."""
_render_cache: OrderedDict[tuple[str, ...], str] = OrderedDict()
_body_cache: OrderedDict[tuple[str, ...], str] = OrderedDict()
_validated: OrderedDict[tuple[str, str], None] = OrderedDict()  # (subsystem, sha256 of a text)
_render_lock = threading.Lock()

#: The template parameter that only names the parameter set (it reaches the header comment,
#: never the xacro output, while no template file mentions it).
_NAME_KEY = "preset"


def _templates_signature(template: Path) -> tuple[str, bool]:
    """sha256 of the names and bytes of every file in the template's directory (the template
    and its includes): an edited template gives another cache key, whatever its mtime; and
    whether any of them mentions :data:`_NAME_KEY` (then the name is part of the xacro key)."""
    h = hashlib.sha256(str(template).encode())
    named = False
    for f in sorted(template.parent.iterdir()):
        if f.is_file():
            data = f.read_bytes()
            h.update(b"\0" + f.name.encode() + b"\0")
            h.update(data)
            named = named or _NAME_KEY.encode() in data
    return h.hexdigest(), named


def clear_render_cache() -> None:
    """Forget every URDF text and xacro output :func:`render` has cached (and which texts
    :func:`generate` has validated)."""
    with _render_lock:
        _render_cache.clear()
        _body_cache.clear()
        _validated.clear()


def render(params: Params, which: str = "assembly") -> str:
    """Render one URDF (``exo``, ``forearm`` or ``assembly``) with xacro, in memory.

    The text is cached in-process (LRU, :data:`RENDER_CACHE_SIZE` entries) under the
    subsystem, the sha256 of the template parameters (:func:`template_parameters`, which hold
    the preset name), the template files' names and content and the package version: a
    repeated render of the same parameters returns the same string without running xacro; new
    parameters or an edited template (whatever its mtime) run xacro again
    (:func:`clear_render_cache` empties the cache). xacro's output is also kept under the same
    key without the preset name, which the templates never read: parameter sets that differ
    only in their name (``paper`` and ``paper+wrist.c_a=0.37``: ``c_a`` lives in the closure
    file) share one xacro run, and only the header comment differs. :func:`generate`,
    :func:`write`, :func:`check_drift` and :func:`tawex_pin.model.build_model` render through
    it.

    Raises:
        UrdfError: unknown subsystem or a xacro failure.
    """
    if which not in SUBSYSTEMS:
        raise UrdfError(f"unknown subsystem {which!r} (use one of {list(SUBSYSTEMS)})")
    return _render(params, which, template_parameters(params))


def _key(which: str, doc: dict[str, Any], signature: str) -> tuple[str, ...]:
    # the document itself (JSON, 0.2 ms; the YAML dump costs 5-15 ms in its Python
    # representer), order included, so equal keys are equal template parameters
    content = json.dumps(doc, ensure_ascii=False, separators=(",", ":"))
    return (which, hashlib.sha256(content.encode()).hexdigest(), signature, __version__)


def _recall(cache: OrderedDict[tuple[str, ...], str], key: tuple[str, ...]) -> str | None:
    with _render_lock:
        text = cache.get(key)
        if text is not None:
            cache.move_to_end(key)
        return text


def _remember(cache: OrderedDict[tuple[str, ...], str], key: tuple[str, ...], text: str) -> None:
    with _render_lock:
        cache[key] = text
        cache.move_to_end(key)
        while len(cache) > RENDER_CACHE_SIZE:
            cache.popitem(last=False)


def _render(params: Params, which: str, tparams: dict[str, Any],
            digests: dict[str, str] | None = None) -> str:
    """:func:`render` with the template parameters of ``params`` already built; ``digests``
    keeps their header digest for the next subsystem (:func:`generate`: one sorted dump, not
    three)."""
    template = template_dir() / f"{which}.urdf.xacro"
    try:
        signature, named = _templates_signature(template)
    except OSError as exc:
        raise UrdfError(f"cannot read the xacro templates in {template.parent}: {exc}") from exc
    key = _key(which, tparams, signature)
    text = _recall(_render_cache, key)
    if text is not None:
        return text
    body_doc = tparams if named else {k: v for k, v in tparams.items() if k != _NAME_KEY}
    body_key = _key(which, body_doc, signature)
    body = _recall(_body_cache, body_key)
    if body is None:
        body = _xacro_output(tparams, template)
        _remember(_body_cache, body_key, body)
    digests = {} if digests is None else digests
    if "digest" not in digests:
        digests["digest"] = _digest_of(_dump(tparams, sort_keys=True))
    text = _with_header(body, template, params.name, digests["digest"])
    _remember(_render_cache, key, text)
    return text


def _xacro_doc(tparams: dict[str, Any], template: Path) -> xml.dom.minidom.Document:
    """Run xacro on ``template`` with ``tparams`` given in memory; the processed document,
    without the header comment.

    The templates take the document as the argument ``params_data`` (wrapped as
    ``xacro.load_yaml`` wraps what it reads) and read the file ``params`` only without it: no
    YAML dump, temporary file and pure-Python YAML parse (a third of a render), the same
    document as :func:`_xacro_doc_from_file` (the ``xacro`` command's route; tested equal).
    """
    import xacro

    return _run_xacro(template, {"params_data": xacro.YamlListWrapper.wrap(tparams)})


def _xacro_doc_from_file(tparams: dict[str, Any], template: Path) -> xml.dom.minidom.Document:
    """The reference route of :func:`_xacro_doc`: ``tparams`` written to a temporary YAML file
    that the template reads with ``xacro.load_yaml``, as the plain ``xacro`` command does."""
    with tempfile.TemporaryDirectory(prefix="tawex_xacro_") as tmp:
        ppath = Path(tmp) / "params.yaml"
        ppath.write_text(_dump(tparams, sort_keys=False))
        return _run_xacro(template, {"params": str(ppath)})


#: :func:`compile`, memoized, for xacro's ``${...}`` expressions: its ``safe_eval`` compiles
#: the expression text at every evaluation (~1300 per assembly render, of ~100 distinct
#: texts: a fifth of the run). compile is a function of its arguments alone and code objects
#: are immutable; xacro checks the code's names and evaluates it as before (errors are not
#: cached: they are raised again).
_memo_compile = functools.lru_cache(maxsize=1024)(compile)
_UNSET = object()


def _run_xacro(template: Path, mappings: dict[str, Any]) -> xml.dom.minidom.Document:
    import xacro

    # safe_eval finds compile by its name in xacro's module globals: there, for this run,
    # the memoized one (put back after it: other users of xacro in the process see none)
    before = vars(xacro).get("compile", _UNSET)
    xacro.compile = _memo_compile
    try:
        # xacro resolves includes relative to the file on its stack: an absolute template
        # path needs no change of the working directory (process-wide state)
        xacro.init_stacks(str(template))
        doc = xacro.parse(None, str(template))
        xacro.process_doc(doc, mappings=mappings)
    except Exception as exc:  # xacro raises plain exceptions
        raise UrdfError(f"xacro failed on {template.name}: {exc}") from exc
    finally:
        if before is _UNSET:
            del xacro.compile
        else:
            xacro.compile = before
    return doc


def _xacro_output(tparams: dict[str, Any], template: Path) -> str:
    """The xacro output as ``toprettyxml`` writes it, without the header comment (what the
    name-free cache keeps)."""
    text: str = _xacro_doc(tparams, template).toprettyxml(indent="  ")
    return text


def _header(template: Path, name: str, digest: str) -> str:
    return (
        f" generated from urdf/xacro/{template.name} with tawex_pin {__version__} (xacro), "
        f"preset {name!r}, template parameters sha256:{digest}. "
        "Do not edit: run `tawex urdf -o DIR` "
    )


def _with_header(body: str, template: Path, name: str, digest: str) -> str:
    """``body`` with the header comment as the document's first node: the text
    ``toprettyxml`` writes for the document with that comment inserted (after the XML
    declaration, one line of its own; tested against that route)."""
    decl, sep, rest = body.partition("\n")
    comment = xml.dom.minidom.Comment(_header(template, name, digest)).toxml()
    return f"{decl}{sep}{comment}\n{rest}"


def _render_with_minidom_header(params: Params, which: str) -> str:
    """The reference route of :func:`render`: one xacro run that reads the parameter file
    (:func:`_xacro_doc_from_file`) and the header comment inserted into its DOM
    (``doc.insertBefore``), no cache."""
    tparams = template_parameters(params)
    template = template_dir() / f"{which}.urdf.xacro"
    doc = _xacro_doc_from_file(tparams, template)
    header = _header(template, params.name, _digest_of(_dump(tparams, sort_keys=True)))
    doc.insertBefore(xml.dom.minidom.Comment(header), doc.firstChild)
    text: str = doc.toprettyxml(indent="  ")
    return text


# --------------------------------------------------------------------------------------------
# validation
# --------------------------------------------------------------------------------------------


_INERTIA_KEYS = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
_Block = list[dict[str, str] | None]  # an <inertial>: attributes of its <mass>, <inertia>


def _inertial_blocks(text: str, which: str) -> list[tuple[str, list[_Block]]]:
    """Each ``<link>`` of ``text`` (its ``name``) with its ``<inertial>`` descendants, each as
    the attributes of its first ``<mass>`` and first ``<inertia>`` descendant (None: absent),
    all in document order: what ``xml.dom.minidom``'s ``getElementsByTagName`` walks give,
    read from expat's events without building the DOM (4.8 ms of a validation, now ~1).
    Names are matched as minidom's ``tagName``: qualified, expat's namespace mode as the
    minidom parser sets it (tests/description/test_urdf.py compares the two on odd texts).

    Raises:
        UrdfError: if ``text`` is not well-formed XML.
    """
    links: list[tuple[str, list[_Block]]] = []
    open_links: list[list[_Block] | None] = []  # per open element: its blocks if a <link>
    open_inertials: list[_Block | None] = []  # per open element: itself if an <inertial>

    def start(name: str, attrs: dict[str, str]) -> None:
        parts = name.split(" ")  # "uri local prefix", "uri local" or "local"
        tag = f"{parts[2]}:{parts[1]}" if len(parts) == 3 else parts[-1]
        link: list[_Block] | None = None
        inertial: _Block | None = None
        if tag == "link":
            link = []
            links.append((attrs.get("name", ""), link))
        elif tag == "inertial":
            inertial = [None, None]
            for held in open_links:
                if held is not None:
                    held.append(inertial)
        elif tag in ("mass", "inertia"):
            slot = 1 if tag == "inertia" else 0
            for block in open_inertials:
                if block is not None and block[slot] is None:
                    block[slot] = attrs
        open_links.append(link)
        open_inertials.append(inertial)

    def end(_name: str) -> None:
        open_links.pop()
        open_inertials.pop()

    parser = xml.parsers.expat.ParserCreate(namespace_separator=" ")
    parser.namespace_prefixes = True
    parser.StartElementHandler = start
    parser.EndElementHandler = end
    try:
        parser.Parse(text, True)
    except xml.parsers.expat.ExpatError as exc:
        raise UrdfError(f"{which}: not well-formed XML: {exc}") from exc
    return links


def _check_inertias(text: str, which: str) -> None:
    for name, inertials in _inertial_blocks(text, which):
        for mass, inertia in inertials:
            try:
                # as getElementsByTagName(...)[0].getAttribute(...) failed: IndexError for a
                # missing element ("" for a missing attribute), checked in that order
                if mass is None:
                    raise IndexError("list index out of range")
                m = float(mass.get("value", ""))
                if inertia is None:
                    raise IndexError("list index out of range")
                g = {k: float(inertia.get(k, "")) for k in _INERTIA_KEYS}
            except (IndexError, ValueError) as exc:
                raise UrdfError(f"{which}: link {name!r} has a malformed <inertial> "
                                f"({exc})") from exc
            _check_inertial(which, name, m, g)


def _check_inertial(which: str, name: str, m: float, g: dict[str, float]) -> None:
    """The verdict on one ``<inertial>``: mass ``m`` (kg) and inertia entries ``g`` (kg m^2,
    keys ``ixx .. izz``) finite, ``m > 0``, principal moments positive and satisfying the
    triangle inequality (1e-9 relative slack)."""
    if not all(np.isfinite(list(g.values()))):
        raise UrdfError(f"{which}: link {name!r} has a non-finite inertia")
    I = np.array([[g["ixx"], g["ixy"], g["ixz"]], [g["ixy"], g["iyy"], g["iyz"]],
                  [g["ixz"], g["iyz"], g["izz"]]])
    ev = np.linalg.eigvalsh(I)
    if not (m > 0 and np.isfinite(m)):
        raise UrdfError(f"{which}: link {name!r} has non-physical mass {m}")
    if ev[0] <= 0 or ev[0] + ev[1] < ev[2] * (1 - 1e-9):
        raise UrdfError(f"{which}: link {name!r} has a non-physical inertia "
                        f"(principal moments {ev.tolist()})")


def validate_urdf(text: str, which: str = "assembly") -> None:
    """Validate a rendered URDF: physical inertias, yourdfpy parse, Pinocchio parse.

    Raises:
        UrdfError: naming the failing check.
    """
    import pinocchio as pin
    import yourdfpy

    if which not in SUBSYSTEMS:
        raise UrdfError(f"unknown subsystem {which!r} (use one of {list(SUBSYSTEMS)})")
    _check_inertias(text, which)
    try:
        robot = yourdfpy.URDF.load(io.BytesIO(text.encode()), build_scene_graph=False,
                                   load_meshes=False)
    except Exception as exc:
        raise UrdfError(f"{which}: yourdfpy cannot parse the URDF: {exc}") from exc
    if not robot.validate():
        raise UrdfError(f"{which}: yourdfpy validation failed")
    try:
        if which == "assembly":
            model = pin.buildModelFromXML(text)
        else:
            model = pin.buildModelFromXML(text, pin.JointModelFreeFlyer())
    except Exception as exc:
        raise UrdfError(f"{which}: Pinocchio cannot parse the URDF: {exc}") from exc
    expected = {"assembly": (7 + 4 + 7 + 6), "exo": 7 + 6, "forearm": 7 + 4}[which]
    if model.nq != expected:
        raise UrdfError(f"{which}: Pinocchio model has nq={model.nq}, expected {expected}")


def _validate_once(text: str, which: str) -> None:
    """:func:`validate_urdf`, skipped for a text it has passed before in this process (by
    sha256; :data:`RENDER_CACHE_SIZE` remembered): its verdict depends on the text alone, and
    :func:`write` then :func:`check_drift` validate the same three texts (12 ms) again."""
    key = (which, hashlib.sha256(text.encode()).hexdigest())
    with _render_lock:
        if key in _validated:
            _validated.move_to_end(key)
            return
    validate_urdf(text, which)
    with _render_lock:
        _validated[key] = None
        while len(_validated) > RENDER_CACHE_SIZE:
            _validated.popitem(last=False)


# --------------------------------------------------------------------------------------------
# files
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class GeneratedUrdfs:
    """The text of every generated file, keyed by file name."""

    files: dict[str, str]

    def __getitem__(self, name: str) -> str:
        return self.files[name]


def generate(params: Params) -> GeneratedUrdfs:
    """Render and validate the three URDFs, the closure side file and the template parameters."""
    files: dict[str, str] = {}
    tparams = template_parameters(params)
    digests: dict[str, str] = {}
    for which, stem in SUBSYSTEMS.items():
        text = _render(params, which, tparams, digests)
        _validate_once(text, which)
        files[f"{stem}.urdf"] = text
    header = (f"# generated with tawex_pin {__version__} from preset {params.name!r}; "
              "format tawex-closures/1 (docs/urdf.md). Do not edit.\n")
    files["tawex_assembly.closures.yaml"] = header + yaml.safe_dump(
        closure_spec(params), sort_keys=False)
    files["tawex.params.yaml"] = (
        f"# template parameters consumed by urdf/xacro/*.urdf.xacro, generated with tawex_pin "
        f"{__version__} from preset {params.name!r} (SI units). Do not edit.\n"
        + _dump(tparams, sort_keys=False))
    return GeneratedUrdfs(files)


def write(params: Params, out_dir: str | Path) -> list[Path]:
    """Generate and write all files into ``out_dir`` atomically (all or nothing).

    Returns:
        The paths written.

    Raises:
        UrdfError: if the parameters give no valid URDF (nothing is written then).
        OutputError: if ``out_dir`` cannot be created or written (e.g. it is a file).
    """
    out = Path(out_dir)
    gen = generate(params)  # fails before anything is written
    ensure_dir(out)
    try:
        tmp = Path(tempfile.mkdtemp(prefix=".tawex_urdf_", dir=out))
    except OSError as exc:
        raise OutputError(f"cannot write into {out}: {exc.strerror or exc}") from exc
    try:
        for name, text in gen.files.items():
            (tmp / name).write_text(text)
        paths = []
        for name in gen.files:
            os.replace(tmp / name, out / name)
            paths.append(out / name)
    except OSError as exc:
        raise OutputError(f"cannot write into {out}: {exc.strerror or exc}") from exc
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return paths


def check_drift(params: Params, out_dir: str | Path) -> list[str]:
    """Names of files in ``out_dir`` that differ from a fresh generation (empty: no drift)."""
    out = Path(out_dir)
    gen = generate(params)
    drifted = []
    for name, text in gen.files.items():
        p = out / name
        if not p.is_file() or p.read_text() != text:
            drifted.append(name)
    return drifted

