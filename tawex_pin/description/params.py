"""Validated, immutable parameter sets: exoskeleton (Table 1), wrist (Eq. 31-33), inertia, dynamics.

Every array field is stored as a read-only ``numpy`` array. Objects are built once, validated in
``__post_init__`` (a :class:`~tawex_pin.exceptions.ParameterError` names the offending field) and
changed only through :meth:`Params.with_overrides` / :func:`dataclasses.replace`, which validate
again. Units are SI; each field says its unit.

Presets live in ``urdf/presets/*.yaml`` (``paper``, the default, and ``authors-code``).
"""

from __future__ import annotations

import dataclasses
import math
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from ..checks import warn_if_degrees, warn_if_millimetres
from ..exceptions import ParameterError, PresetError
from ..fileio import yaml_load
from ..rotations import exp3

__all__ = [
    "BodyInertia",
    "DynamicsParams",
    "ExoParams",
    "InertiaParams",
    "Params",
    "WristParams",
    "available_presets",
    "load_preset",
    "params_yaml",
    "preset_dir",
    "rotation_from_spec",
    "split_field",
]

BODY_NAMES = (
    "forearm",
    "carpal",
    "hand",
    "exo_base",
    "pan",
    "link1",
    "link2",
    "link3",
    "link4",
    "link_joint",
)
"""The ten bodies, in the order of the facts sheet (forearm subsystem first)."""

#: Scalar aliases of Table 1 (``exo.d_y5`` is component y of ``exo.d_5``).
EXO_SCALAR_ALIASES: dict[str, tuple[str, int]] = {
    "d_z2": ("d_2", 2),
    "d_y3": ("d_3", 1),
    "d_y4": ("d_4", 1),
    "d_y5": ("d_5", 1),
    "d_x6": ("d_6", 0),
}

_ORTHO_TOL = 1e-9


def _ro(a: Any) -> np.ndarray:
    a = np.array(a, dtype=float)
    a.setflags(write=False)
    return a


def _is_bool(value: Any) -> bool:
    """YAML reads ``yes``/``on``/``true`` as booleans; a number field must not take them as 1."""
    if isinstance(value, (bool, np.bool_)):
        return True
    if isinstance(value, (list, tuple)):
        return any(_is_bool(v) for v in value)
    return isinstance(value, np.ndarray) and value.dtype == bool


def _vec3(name: str, value: Any) -> np.ndarray:
    if _is_bool(value):
        raise ParameterError(name, f"expected 3 numbers, got {value!r}")
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ParameterError(name, f"expected 3 numbers, got {value!r}") from exc
    if a.shape != (3,):
        raise ParameterError(name, f"expected a 3-vector, got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ParameterError(name, f"non-finite value {a.tolist()}")
    return _ro(a)


def _finite(name: str, value: Any) -> float:
    if _is_bool(value):
        raise ParameterError(name, f"expected a number, got {value!r}")
    try:
        x = float(value)
    except (TypeError, ValueError) as exc:
        raise ParameterError(name, f"expected a number, got {value!r}") from exc
    if not math.isfinite(x):
        raise ParameterError(name, f"non-finite value {x}")
    return x


def _axis_angle(axis: np.ndarray, angle: float) -> np.ndarray:
    return exp3(axis / np.linalg.norm(axis) * angle)


def rotation_from_spec(name: str, spec: Any) -> np.ndarray:
    """Turn a rotation specification into a validated rotation matrix.

    Args:
        name: Field name used in error messages.
        spec: ``"identity"``, a 3x3 matrix (nested lists or array), or a mapping with one key:
            ``matrix`` (3x3), ``rpy_deg`` ([roll, pitch, yaw] in degrees, URDF convention
            ``R = Rz(yaw) Ry(pitch) Rx(roll)``), or ``axis_angle_deg`` ([ax, ay, az, angle_deg]).

    Returns:
        A read-only 3x3 rotation matrix.

    Raises:
        ParameterError: if the spec is malformed, non-finite, or not a proper rotation.
    """
    if isinstance(spec, str):
        if spec.strip().lower() in ("identity", "i", "eye"):
            return _ro(np.eye(3))
        raise ParameterError(name, f"unknown rotation {spec!r} (use 'identity' or a mapping)")
    if isinstance(spec, Mapping):
        if len(spec) != 1:
            raise ParameterError(name, f"rotation mapping needs exactly one key, got {list(spec)}")
        key, val = next(iter(spec.items()))
        if key == "matrix":
            return rotation_from_spec(name, val)
        if key == "rpy_deg":
            r, p, y = (math.radians(v) for v in _vec3(name, val))
            return _ro(
                _axis_angle(np.array([0.0, 0, 1]), y)
                @ _axis_angle(np.array([0.0, 1, 0]), p)
                @ _axis_angle(np.array([1.0, 0, 0]), r)
            )
        if key == "axis_angle_deg":
            try:
                a = np.asarray(val, dtype=float)
            except (TypeError, ValueError) as exc:
                raise ParameterError(
                    name, f"axis_angle_deg needs [ax, ay, az, deg], got {val!r}") from exc
            if a.shape != (4,) or not np.all(np.isfinite(a)) or np.linalg.norm(a[:3]) == 0:
                raise ParameterError(name, f"axis_angle_deg needs [ax, ay, az, deg], got {val!r}")
            return _ro(_axis_angle(a[:3], math.radians(a[3])))
        raise ParameterError(name, f"unknown rotation key {key!r}")
    if _is_bool(spec):
        raise ParameterError(name, f"cannot read rotation {spec!r}")
    try:
        R = np.asarray(spec, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ParameterError(name, f"cannot read rotation {spec!r}") from exc
    if R.shape != (3, 3):
        raise ParameterError(name, f"rotation must be 3x3, got shape {R.shape}")
    if not np.all(np.isfinite(R)):
        raise ParameterError(name, "rotation has non-finite entries")
    err = float(np.max(np.abs(R.T @ R - np.eye(3))))
    if err > _ORTHO_TOL:
        raise ParameterError(name, f"rotation is not orthonormal (max |R^T R - I| = {err:.3g})")
    if np.linalg.det(R) < 0:
        raise ParameterError(name, "rotation has determinant -1 (a reflection)")
    return _ro(R)


def _rotation_to_spec(R: np.ndarray) -> Any:
    if np.allclose(R, np.eye(3), atol=1e-15):
        return "identity"
    return {"matrix": [[float(x) for x in row] for row in R]}


# --------------------------------------------------------------------------------------------
# Exoskeleton (Table 1)
# --------------------------------------------------------------------------------------------

#: Axis of each exoskeleton joint in its own frame (conventions: +z, +x, +x, +x, +y, +z).
EXO_JOINT_AXES = ("z", "x", "x", "x", "y", "z")
#: Axes of the four wrist joints of Eq. 31-33 in their own frames (RUD z, FE x, twice).
WRIST_JOINT_AXES = ("z", "x", "z", "x")


@dataclass(frozen=True, eq=False)
class ExoParams:
    """Geometry and actuation of the 6-DOF exoskeleton (paper Table 1, Sec. 2).

    Transform ``i`` (1..6) places frame ``L_i`` in frame ``L_{i-1}`` (``L_0 = E1``) as
    ``[R_i, d_i] * R_axis_i(theta_e_i)``: translation first, then the constant rotation, then the
    joint rotation about the axis in :data:`EXO_JOINT_AXES`. Transform 7 places ``E2`` in ``L6``.
    """

    d_1: np.ndarray = field(default_factory=lambda: _ro([-0.068, 0.012, 0.0]))
    """Translation E1 -> L1 [m] (Table 1: (-6.8, 1.2, 0) cm)."""
    d_2: np.ndarray = field(default_factory=lambda: _ro([0.0, 0.0, 0.0215]))
    """Translation L1 -> L2 [m] (Table 1: d_z,2 = 2.15 cm)."""
    d_3: np.ndarray = field(default_factory=lambda: _ro([0.0, 0.12, 0.0]))
    """Translation L2 -> L3 [m] (Table 1: d_y,3 = 12 cm)."""
    d_4: np.ndarray = field(default_factory=lambda: _ro([0.0, 0.12, 0.0]))
    """Translation L3 -> L4 [m] (Table 1: d_y,4 = 12 cm)."""
    d_5: np.ndarray = field(default_factory=lambda: _ro([0.0, 0.03, 0.0]))
    """Translation L4 -> L5 [m] (Table 1: d_y,5 = 3 cm)."""
    d_6: np.ndarray = field(default_factory=lambda: _ro([0.01, 0.0, 0.0]))
    """Translation L5 -> L6 [m] (Table 1: d_x,6 = 1 cm)."""
    d_7: np.ndarray = field(default_factory=lambda: _ro([0.0, -0.03, -0.005]))
    """Translation L6 -> E2 [m] (Table 1: d_7 = (0, -3, -0.5) cm)."""
    R_1: np.ndarray = field(default_factory=lambda: _ro(np.eye(3)))
    """Constant rotation of transform 1 (before R_z(theta_e1)) [-]; the paper leaves it open: I."""
    R_2: np.ndarray = field(default_factory=lambda: _ro(np.eye(3)))
    """Constant rotation of transform 2 [-] (Table 1: none, I)."""
    R_3: np.ndarray = field(default_factory=lambda: _ro(np.eye(3)))
    """Constant rotation of transform 3 [-] (Table 1: none, I)."""
    R_4: np.ndarray = field(default_factory=lambda: _ro(np.eye(3)))
    """Constant rotation of transform 4 [-] (Table 1: none, I)."""
    R_5: np.ndarray = field(default_factory=lambda: _ro(np.eye(3)))
    """Constant rotation of transform 5 [-] (Table 1: none, I)."""
    R_6: np.ndarray = field(default_factory=lambda: _ro(np.eye(3)))
    """Constant rotation of transform 6 [-] (Table 1: none, I)."""
    R_7: np.ndarray = field(default_factory=lambda: _ro(np.eye(3)))
    """Rotation L6 -> E2 [-]; the paper leaves it open: I."""
    joint_lower: np.ndarray = field(default_factory=lambda: _ro([-math.pi] * 6))
    """Lower limits of joints 1..6 [rad] (not given in the paper: -pi)."""
    joint_upper: np.ndarray = field(default_factory=lambda: _ro([math.pi] * 6))
    """Upper limits of joints 1..6 [rad] (not given in the paper: +pi)."""
    torque_limit: float = 1.5
    """Peak torque of each actuator (joints 1, 2) [N m] (Dynamixel XL-430, Sec. 2)."""
    velocity_limit: float = 6.0
    """Joint speed limit written to the URDF [rad/s] (XL-430 no-load speed ~ 6 rad/s)."""

    def __post_init__(self) -> None:
        for i in range(1, 8):
            object.__setattr__(self, f"d_{i}", _vec3(f"exo.d_{i}", getattr(self, f"d_{i}")))
            object.__setattr__(
                self, f"R_{i}", rotation_from_spec(f"exo.R_{i}", getattr(self, f"R_{i}"))
            )
        for nm in ("joint_lower", "joint_upper"):
            raw = getattr(self, nm)
            if _is_bool(raw):
                raise ParameterError(f"exo.{nm}", f"expected 6 numbers [rad], got {raw!r}")
            try:
                np.asarray(raw, dtype=float)
            except (TypeError, ValueError) as exc:
                raise ParameterError(f"exo.{nm}",
                                     f"expected 6 numbers [rad], got {raw!r}") from exc
        lo = np.asarray(self.joint_lower, dtype=float)
        hi = np.asarray(self.joint_upper, dtype=float)
        for nm, a in (("exo.joint_lower", lo), ("exo.joint_upper", hi)):
            if a.shape != (6,):
                raise ParameterError(nm, f"expected 6 values, got shape {a.shape}")
            if not np.all(np.isfinite(a)):
                raise ParameterError(nm, "non-finite joint limit")
        bad = np.nonzero(lo > hi)[0]
        if bad.size:
            j = int(bad[0])
            raise ParameterError(
                f"exo.joint_lower[{j}]",
                f"lower limit {lo[j]} rad is above upper limit {hi[j]} rad (joint {j + 1})",
            )
        object.__setattr__(self, "joint_lower", _ro(lo))
        object.__setattr__(self, "joint_upper", _ro(hi))
        tl = _finite("exo.torque_limit", self.torque_limit)
        if tl <= 0:
            raise ParameterError("exo.torque_limit", f"must be > 0 N m, got {tl}")
        object.__setattr__(self, "torque_limit", tl)
        vl = _finite("exo.velocity_limit", self.velocity_limit)
        if vl <= 0:
            raise ParameterError("exo.velocity_limit", f"must be > 0 rad/s, got {vl}")
        object.__setattr__(self, "velocity_limit", vl)
        for i in range(1, 8):
            warn_if_millimetres(f"exo.d_{i}", getattr(self, f"d_{i}"), stacklevel=4)
        for nm in ("joint_lower", "joint_upper"):
            warn_if_degrees(f"exo.{nm}", getattr(self, nm), stacklevel=4)

    @property
    def translations(self) -> tuple[np.ndarray, ...]:
        """(d_1, ..., d_7) [m]."""
        return tuple(getattr(self, f"d_{i}") for i in range(1, 8))

    @property
    def rotations(self) -> tuple[np.ndarray, ...]:
        """(R_1, ..., R_7) [-]."""
        return tuple(getattr(self, f"R_{i}") for i in range(1, 8))


# --------------------------------------------------------------------------------------------
# Wrist (Eq. 31-33)
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class WristParams:
    """The configurable wrist of Eq. 31-33: ``T_A1,A2 = T_S1 T_D1 T_S2 T_D2 T_S3``.

    ``T_D1 = R_z((1-c_a) theta_1) R_x(c_a theta_2)``, ``T_D2 = R_z(c_a theta_1) R_x((1-c_a)
    theta_2)`` with ``theta_1`` RUD and ``theta_2`` FE.
    """

    c_a: float = 0.0
    """Coupling constant of Eq. 33 [-], in [0, 1]: 0 = RUD-FE, 1 = FE-RUD."""
    d_S1: np.ndarray = field(default_factory=lambda: _ro([-0.0063, 0.070, -0.041]))
    """Translation A1 -> first wrist rotation centre [m] (Eq. 32: (-6.3, 70, -41) mm)."""
    d_S2: np.ndarray = field(default_factory=lambda: _ro([0.0, 0.0, 0.0]))
    """Translation between the two wrist stages [m] (Eq. 32: 0)."""
    d_S3: np.ndarray = field(default_factory=lambda: _ro([0.001, 0.062, 0.028]))
    """Translation second wrist stage -> A2 (hand IMU) [m] (Eq. 32: (1, 62, 28) mm)."""
    R_S1: np.ndarray = field(default_factory=lambda: _ro(np.eye(3)))
    """Constant rotation of T_S1 [-] (paper default I)."""
    R_S2: np.ndarray = field(default_factory=lambda: _ro(np.eye(3)))
    """Constant rotation of T_S2 [-] (paper default I)."""
    R_S3: np.ndarray = field(default_factory=lambda: _ro(np.eye(3)))
    """Rotation of the hand IMU in the last wrist frame [-] (Eq. 31: I; authors' code -10 deg z)."""
    rud_range: tuple[float, float] = (math.radians(-45.0), math.radians(30.0))
    """Examined RUD range (theta_1) [rad] (Sec. 4.1: -45..30 deg); URDF joint limits."""
    fe_range: tuple[float, float] = (math.radians(-85.0), math.radians(85.0))
    """Examined FE range (theta_2) [rad] (Sec. 4.1: -85..85 deg); URDF joint limits."""

    def __post_init__(self) -> None:
        c = _finite("wrist.c_a", self.c_a)
        if not 0.0 <= c <= 1.0:
            raise ParameterError("wrist.c_a", f"must lie in [0, 1], got {c}")
        object.__setattr__(self, "c_a", c)
        for nm in ("d_S1", "d_S2", "d_S3"):
            object.__setattr__(self, nm, _vec3(f"wrist.{nm}", getattr(self, nm)))
        for nm in ("R_S1", "R_S2", "R_S3"):
            object.__setattr__(self, nm, rotation_from_spec(f"wrist.{nm}", getattr(self, nm)))
        for nm in ("rud_range", "fe_range"):
            v = getattr(self, nm)
            if _is_bool(v):
                raise ParameterError(f"wrist.{nm}", f"expected [lower, upper], got {v!r}")
            try:
                lo, hi = (float(x) for x in v)
            except (TypeError, ValueError) as exc:
                raise ParameterError(f"wrist.{nm}", f"expected [lower, upper], got {v!r}") from exc
            if not (math.isfinite(lo) and math.isfinite(hi)):
                raise ParameterError(f"wrist.{nm}", "non-finite limit")
            if lo > hi:
                raise ParameterError(f"wrist.{nm}", f"lower limit {lo} rad is above upper {hi}")
            object.__setattr__(self, nm, (lo, hi))
            warn_if_degrees(f"wrist.{nm}", (lo, hi), stacklevel=4)
        for nm in ("d_S1", "d_S2", "d_S3"):
            warn_if_millimetres(f"wrist.{nm}", getattr(self, nm), stacklevel=4)

    @property
    def coupling(self) -> np.ndarray:
        """The 4x2 map ``S`` from ``theta_a`` to the four wrist joint angles (Eq. 33).

        Rows: RZ of stage 1, RX of stage 1, RZ of stage 2, RX of stage 2.
        """
        c = self.c_a
        return np.array([[1 - c, 0.0], [0.0, c], [c, 0.0], [0.0, 1 - c]])


# --------------------------------------------------------------------------------------------
# Inertia
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class BodyInertia:
    """Mass properties of one rigid body, given in a data frame ``F`` of the body.

    ``F`` shares the body frame's origin and is rotated by :attr:`frame` in it (identity unless
    the source gives the data in another frame: the authors' code gives the hand's in
    ``ArmIMU2Adjust``, the hand-IMU frame rotated by -10 degrees about z). The URDF writes the
    data as given, with ``frame`` as the ``<inertial>`` origin rotation, so the numbers stay
    those of the source; :attr:`com_body` and :attr:`inertia_body` are the same data in the body
    frame.
    """

    mass: float
    """Mass [kg], > 0."""
    com: np.ndarray
    """Centre of mass in the data frame ``F`` [m]."""
    inertia: np.ndarray
    """3x3 rotational inertia about the COM, axes of the data frame ``F`` [kg m^2]."""
    name: str = "body"
    """Body name used in error messages."""
    frame: np.ndarray = field(default_factory=lambda: _ro(np.eye(3)))
    """Rotation of the data frame ``F`` in the body frame [-] (default identity)."""

    @property
    def com_body(self) -> np.ndarray:
        """Centre of mass in the body frame [m]."""
        return self.frame @ self.com

    @property
    def inertia_body(self) -> np.ndarray:
        """Rotational inertia about the COM, axes of the body frame [kg m^2]."""
        return self.frame @ self.inertia @ self.frame.T

    def __post_init__(self) -> None:
        p = f"inertia.{self.name}"
        m = _finite(f"{p}.mass", self.mass)
        if m <= 0:
            raise ParameterError(f"{p}.mass", f"must be > 0 kg, got {m}")
        object.__setattr__(self, "mass", m)
        object.__setattr__(self, "com", _vec3(f"{p}.com", self.com))
        if _is_bool(self.inertia):
            raise ParameterError(f"{p}.inertia", f"expected a 3x3 matrix, got {self.inertia!r}")
        try:
            I = np.asarray(self.inertia, dtype=float)
        except (TypeError, ValueError) as exc:
            raise ParameterError(f"{p}.inertia",
                                 f"expected a 3x3 matrix, got {self.inertia!r}") from exc
        if I.shape != (3, 3):
            raise ParameterError(f"{p}.inertia", f"expected 3x3, got shape {I.shape}")
        if not np.all(np.isfinite(I)):
            raise ParameterError(f"{p}.inertia", "non-finite entries")
        if np.max(np.abs(I - I.T)) > 1e-12 * max(1.0, float(np.max(np.abs(I)))):
            raise ParameterError(f"{p}.inertia", "not symmetric")
        ev = np.linalg.eigvalsh(I)
        if ev[0] <= 0:
            raise ParameterError(
                f"{p}.inertia", f"not positive definite (eigenvalues {ev.tolist()} kg m^2)"
            )
        tol = 1e-12 * float(ev[-1])
        a, b, c = ev
        if a + b < c - tol:
            raise ParameterError(
                f"{p}.inertia",
                f"principal moments {ev.tolist()} break the triangle inequality",
            )
        object.__setattr__(self, "inertia", _ro(I))
        object.__setattr__(self, "frame", rotation_from_spec(f"{p}.frame", self.frame))

    @classmethod
    def from_per_mass(cls, name: str, mass: float, com_mm: Any, i_per_mass: Any,
                      frame: Any = "identity") -> BodyInertia:
        """Build from the facts-sheet form: COM in mm and ``(xx, xy, xz, yy, yz, zz) / m`` [m^2],
        in the data frame ``frame`` (a rotation spec, see :func:`rotation_from_spec`).

        Raises:
            ParameterError: naming ``inertia.NAME.*`` for a malformed entry.
        """
        m = _finite(f"inertia.{name}.mass", mass)
        com = _vec3(f"inertia.{name}.com_mm", com_mm) * 1e-3
        try:
            xx, xy, xz, yy, yz, zz = (float(v) for v in i_per_mass)
        except (TypeError, ValueError) as exc:
            raise ParameterError(f"inertia.{name}.i_per_mass",
                                 f"expected 6 numbers (xx, xy, xz, yy, yz, zz), got "
                                 f"{i_per_mass!r}") from exc
        I = m * np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])
        return cls(mass=m, com=com, inertia=I, name=name,
                   frame=rotation_from_spec(f"inertia.{name}.frame", frame))


@dataclass(frozen=True, eq=False)
class InertiaParams:
    """Mass properties of the ten bodies (source: authors' code, SystemParameters.m)."""

    bodies: Mapping[str, BodyInertia]
    """Body name (see :data:`BODY_NAMES`) -> :class:`BodyInertia` in that body's frame."""

    def __post_init__(self) -> None:
        missing = [n for n in BODY_NAMES if n not in self.bodies]
        if missing:
            raise ParameterError("inertia", f"missing bodies {missing}")
        extra = [n for n in self.bodies if n not in BODY_NAMES]
        if extra:
            raise ParameterError("inertia", f"unknown bodies {extra}")

    def __getitem__(self, name: str) -> BodyInertia:
        return self.bodies[name]


# --------------------------------------------------------------------------------------------
# Dynamics settings
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class DynamicsParams:
    """System constants of the simulations (authors' code)."""

    gravity: float = 9.8067
    """Gravity magnitude along -z of the world frame [m/s^2]."""
    damping_wrist: float = 0.05
    """Viscous damping on the two wrist coordinates [N m s/rad]."""
    damping_exo: float = 0.05
    """Viscous damping on the six exoskeleton joints [N m s/rad]."""
    damping_base: float = 0.05
    """Viscous damping on the six coordinates of each floating base [SI]."""
    baumgarte: float = 100.0
    """Constraint stabilisation factor (authors' "soft constraint factor") [1/s]."""
    human_stiffness: float = 25.0
    """Stiffness K of the human "muscle" PD of Eq. 29 [N m/rad] (per wrist coordinate)."""
    human_damping: float = 25.0
    """Damping B of the human "muscle" PD of Eq. 29 [N m s/rad] (per wrist coordinate)."""

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            v = _finite(f"dynamics.{f.name}", getattr(self, f.name))
            if v < 0:
                raise ParameterError(f"dynamics.{f.name}", f"must be >= 0, got {v}")
            object.__setattr__(self, f.name, v)


# --------------------------------------------------------------------------------------------
# The full set and presets
# --------------------------------------------------------------------------------------------


def preset_dir() -> Path:
    """Directory holding the preset YAML files (``urdf/presets``, see :mod:`.resources`)."""
    from .resources import urdf_root

    return urdf_root() / "presets"


def available_presets() -> list[str]:
    """Names of the presets found in :func:`preset_dir`."""
    return sorted(p.stem for p in preset_dir().glob("*.yaml"))


_INDEXED = re.compile(r"^(?P<name>[A-Za-z_][A-Za-z0-9_]*)\[(?P<idx>\d+)\]$")


def split_field(section: str, fname: str) -> tuple[str, int | None]:
    """The field and entry a key's field part names: ``d_1[0]`` -> ``("d_1", 0)``, an exo
    scalar alias (:data:`EXO_SCALAR_ALIASES`, e.g. ``d_y5``) -> its vector entry, any other
    name -> ``(name, None)``. The one parser of ``with_overrides`` and the design variables."""
    m = _INDEXED.match(fname)
    idx: int | None = None
    if m:
        fname, idx = m["name"], int(m["idx"])
    if section == "exo" and fname in EXO_SCALAR_ALIASES and idx is None:
        fname, idx = EXO_SCALAR_ALIASES[fname]
    return fname, idx


@dataclass(frozen=True, eq=False)
class Params:
    """Everything that describes one forearm-TAWEx assembly."""

    exo: ExoParams = field(default_factory=ExoParams)
    """Exoskeleton geometry and actuation (Table 1)."""
    wrist: WristParams = field(default_factory=WristParams)
    """Wrist model (Eq. 31-33)."""
    inertia: InertiaParams | None = None
    """Mass properties of the ten bodies; ``None`` only for pure kinematics."""
    dynamics: DynamicsParams = field(default_factory=DynamicsParams)
    """Gravity, damping, stabilisation."""
    name: str = "custom"
    """Preset name (with ``+overrides`` when overridden), written into URDF headers."""

    def with_overrides(self, overrides: Mapping[str, Any]) -> Params:
        """Return a copy with dotted-key overrides applied and validated.

        Keys are ``section.field`` (``wrist.c_a``), ``section.field[i]`` (``exo.d_6[2]``), a Table 1
        scalar alias (``exo.d_y5``), or ``inertia.BODY.mass|com|inertia``. Values may be YAML
        strings (as from the CLI).

        Raises:
            ParameterError: for an unknown key or an invalid value.
        """
        p = self
        for key, raw in overrides.items():
            value = yaml_load(raw) if isinstance(raw, str) else raw
            p = p._with_one(key, value)
        if overrides:
            suffix = ",".join(f"{k}={v}" for k, v in overrides.items())
            p = dataclasses.replace(p, name=f"{self.name}+{suffix}")
        return p

    def _with_one(self, key: str, value: Any) -> Params:
        parts = key.split(".")
        section = parts[0]
        if section in ("exo", "wrist", "dynamics") and len(parts) == 2:
            sub = getattr(self, section)
            fname, idx = split_field(section, parts[1])
            names = {f.name for f in dataclasses.fields(sub)}
            if fname not in names:
                raise ParameterError(key, f"unknown parameter (valid: {sorted(names)})")
            if idx is not None:
                arr = np.array(getattr(sub, fname), dtype=float)
                if arr.ndim != 1 or idx >= arr.shape[0]:
                    raise ParameterError(key, f"index {idx} out of range for {fname}")
                arr[idx] = _finite(key, value)
                value = arr
            new_sub = dataclasses.replace(sub, **{fname: value})
            return dataclasses.replace(self, **{section: new_sub})
        if section == "inertia" and len(parts) == 3:
            if self.inertia is None:
                raise ParameterError(key, "this parameter set has no inertial data")
            body, attr = parts[1], parts[2]
            if body not in self.inertia.bodies:
                raise ParameterError(key, f"unknown body (valid: {list(BODY_NAMES)})")
            if attr not in ("mass", "com", "inertia"):
                raise ParameterError(key, "use mass [kg], com [m] or inertia [kg m^2]")
            bodies = dict(self.inertia.bodies)
            bodies[body] = dataclasses.replace(bodies[body], **{attr: value})
            return dataclasses.replace(self, inertia=InertiaParams(bodies))
        raise ParameterError(key, "unknown parameter key (use exo.*, wrist.*, dynamics.*, "
                                  "inertia.BODY.*)")

    # -- serialisation ----------------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        """A plain, YAML/JSON-ready dict in the preset-file layout (SI units)."""

        def sec(obj: Any) -> dict[str, Any]:
            out: dict[str, Any] = {}
            for f in dataclasses.fields(obj):
                v = getattr(obj, f.name)
                if f.name.startswith("R_"):
                    out[f.name] = _rotation_to_spec(v)
                elif isinstance(v, np.ndarray):
                    out[f.name] = [float(x) for x in v]
                elif isinstance(v, tuple):
                    out[f.name] = [float(x) for x in v]
                else:
                    out[f.name] = v
            return out

        d: dict[str, Any] = {
            "name": self.name,
            "exo": sec(self.exo),
            "wrist": sec(self.wrist),
            "dynamics": sec(self.dynamics),
        }
        if self.inertia is not None:
            d["inertia"] = {
                n: {
                    "mass": b.mass,
                    "com": [float(x) for x in b.com],
                    "inertia": [[float(x) for x in r] for r in b.inertia],
                    # the data frame only where the source gives one (a saved preset is exact)
                    **({} if np.array_equal(b.frame, np.eye(3))
                       else {"frame": _rotation_to_spec(b.frame)}),
                }
                for n, b in self.inertia.bodies.items()
            }
        return d

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], name: str = "custom") -> Params:
        """Build from the preset-file layout; see ``urdf/presets/paper.yaml``.

        Raises:
            ParameterError: for unknown sections or keys, or invalid values.
        """
        known = {"name", "exo", "wrist", "dynamics", "inertia", "source", "notes"}
        # the short names of --set are accepted too: top-level dotted keys (wrist.c_a: 0.5),
        # Table 1 scalar aliases (exo: {d_y5: 0.03}) and indexed fields (exo: {d_6[2]: -0.02})
        short: dict[str, Any] = {k: v for k, v in data.items()
                                 if isinstance(k, str) and "." in k}
        unknown = set(data) - known - set(short)
        if unknown:
            raise ParameterError(sorted(map(str, unknown))[0],
                                 "unknown section in parameter file")

        def build(sec_name: str, klass: type, raw: Any) -> Any:
            if raw is not None and not isinstance(raw, Mapping):
                raise ParameterError(sec_name, f"expected a mapping of fields, got {raw!r}")
            raw = dict(raw or {})
            names = {f.name for f in dataclasses.fields(klass)}
            kwargs: dict[str, Any] = {}
            for k, v in raw.items():
                if k not in names:
                    m = _INDEXED.match(str(k))
                    if (sec_name == "exo" and k in EXO_SCALAR_ALIASES) or (
                            m and m["name"] in names):
                        short[f"{sec_name}.{k}"] = v
                        continue
                    raise ParameterError(f"{sec_name}.{k}", "unknown parameter")
                kwargs[k] = v
            return klass(**kwargs)

        inertia = None
        if data.get("inertia") is not None:
            if not isinstance(data["inertia"], Mapping):
                raise ParameterError("inertia", "expected a mapping of body name -> mass data")
            bodies: dict[str, BodyInertia] = {}
            for bname, b in data["inertia"].items():
                if bname not in BODY_NAMES:
                    raise ParameterError(f"inertia.{bname}", "unknown body")
                keys = (("mass", "com_mm", "i_per_mass") if isinstance(b, Mapping)
                        and "i_per_mass" in b else ("mass", "com", "inertia"))
                if not isinstance(b, Mapping) or any(k not in b for k in keys):
                    raise ParameterError(f"inertia.{bname}",
                                         f"expected a mapping with {', '.join(keys)}, got {b!r}")
                bad = set(b) - set(keys) - {"frame"}
                if bad:
                    raise ParameterError(f"inertia.{bname}.{sorted(bad)[0]}", "unknown key")
                frame = b.get("frame", "identity")
                if "i_per_mass" in b:
                    bodies[bname] = BodyInertia.from_per_mass(
                        bname, b["mass"], b["com_mm"], b["i_per_mass"], frame
                    )
                else:
                    bodies[bname] = BodyInertia(
                        mass=b["mass"], com=b["com"], inertia=b["inertia"], name=bname,
                        frame=frame,
                    )
            inertia = InertiaParams(bodies)
        params = cls(
            exo=build("exo", ExoParams, data.get("exo")),
            wrist=build("wrist", WristParams, data.get("wrist")),
            dynamics=build("dynamics", DynamicsParams, data.get("dynamics")),
            inertia=inertia,
            name=str(data.get("name", name)),
        )
        for key, value in short.items():  # the file's own values: the name stays
            params = params._with_one(key, value)
        return params


def load_preset(name_or_path: str | Path = "paper", overrides: Mapping[str, Any] | None = None
                ) -> Params:
    """Load a preset by name (``paper``, ``authors-code``) or from a YAML path.

    Args:
        name_or_path: Preset name in :func:`preset_dir` or a path to a YAML file.
        overrides: Dotted-key overrides, see :meth:`Params.with_overrides`.

    Raises:
        PresetError: if the preset does not exist or is not valid YAML.
        ParameterError: if a value is invalid.
    """
    p = Path(name_or_path)
    if p.suffix not in (".yaml", ".yml"):
        p = preset_dir() / f"{name_or_path}.yaml"
    if not p.is_file():
        raise PresetError(
            f"preset {str(name_or_path)!r} not found (available: {available_presets()})"
        )
    try:
        data = yaml_load(p.read_text())
    except yaml.YAMLError as exc:
        raise PresetError(f"{p}: not valid YAML: {exc}") from exc
    except (OSError, UnicodeDecodeError) as exc:
        raise PresetError(f"{p}: cannot read: {exc}") from exc
    if not isinstance(data, Mapping):
        raise PresetError(f"{p}: expected a mapping at top level")
    params = Params.from_dict(data, name=p.stem)
    return params.with_overrides(overrides or {})


def params_yaml(params: Params) -> str:
    """``params`` as a preset file (YAML, SI units) that :func:`load_preset` reads back."""
    head = (f"# tawex_pin parameters {params.name!r} (written by 'tawex params --save'; load "
            "with --preset FILE)\n# Units: lengths [m], angles [rad], torque [N m], mass [kg], "
            "inertia [kg m^2] about the COM.\n")
    return head + yaml.safe_dump(params.to_dict(), sort_keys=False, width=100,
                                 default_flow_style=None)
