"""Populations of wrists a design is evaluated over, with one seed per member.

A member's random stream is ``SeedSequence(seed, spawn_key=(index,))`` (the same stream as
``SeedSequence(seed).spawn(n)[index]`` for any ``n > index``), so member ``i`` is the same wrist
whatever the population's size, order or the subset asked for.

Kinds (:func:`population_from_spec` reads ``KIND[:SIZE]`` or a file path):

* ``random`` (default): the random wrists of Sec. 6.1 (:func:`~tawex_pin.identification.synth.
  random_wrist`: each ``d_S`` component within ±1 cm of Eq. 32, each ``R_S`` a rotation of up to
  10° about a random axis, ``c_a`` uniform in [0, 1]).
* ``anatomical``: ranges from the wrist-kinematics literature, see :func:`anatomical_wrist`.
* a file of wrists: a JSON/YAML list of wrist dicts (``identification.data.wrist_to_dict``
  layout, or ``{"wrists": [...]}``), or a fitted model written by
  :func:`~tawex_pin.identification.fit.save_model` (one wrist, see :func:`wrist_from_fit`).
* any list of :class:`~tawex_pin.params.WristParams` (:meth:`Population.from_wrists`).
"""

from __future__ import annotations

import dataclasses
import json
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from ..description.params import WristParams
from ..exceptions import DataError, ParameterError
from ..fileio import yaml_load
from ..rotations import exp3

__all__ = [
    "ANATOMICAL_RANGES",
    "KINDS",
    "Population",
    "anatomical_wrist",
    "member_rng",
    "population_from_spec",
    "wrist_from_fit",
]

KINDS = ("random", "anatomical", "file", "list")
"""Population kinds."""

#: Ranges of :func:`anatomical_wrist` (SI units); see its docstring for the sources.
ANATOMICAL_RANGES: dict[str, tuple[float, float]] = {
    "axis_offset": (0.0, 0.006),            # |d_S2| along the forearm axis [m]
    "axis_skew": (0.0, math.radians(30.0)),  # FE axis off orthogonal to the RUD axis [rad]
    "axis_tilt": (0.0, math.radians(15.0)),  # tilt of the axis pair in the forearm frame [rad]
    "centre_shift": (-0.01, 0.01),           # per component of d_S1 and d_S3 [m]
}


def member_rng(seed: int, index: int) -> np.random.Generator:
    """The random generator of member ``index`` of a population seeded ``seed``."""
    return np.random.default_rng(np.random.SeedSequence(int(seed), spawn_key=(int(index),)))


def _rotation_about(axis: np.ndarray, angle: float) -> np.ndarray:
    a = np.asarray(axis, float)
    return exp3(a / np.linalg.norm(a) * angle)


def anatomical_wrist(rng: np.random.Generator, base: WristParams | None = None) -> WristParams:
    """A wrist drawn from ranges reported in the wrist-kinematics literature.

    * Which axis is proximal: ``c_a`` = 0 (RUD axis proximal, RUD-FE) or 1 (FE axis proximal),
      each with probability 1/2, and the distance between the two axes along their common
      perpendicular (the forearm axis ``y`` for orthogonal RUD/FE axes) uniform in 0..6 mm:
      Brumbaugh, Crowninshield, Blair & Andrews, "An in vivo study of normal wrist kinematics",
      J. Biomech. Eng. 104(3):176-181, 1982 (doi:10.1115/1.3138345; 15 subjects: the common
      perpendicular of the FE and RUD screw axes "as large as 6 mm"; the FE axis distal of the
      RUD axis in some subjects, proximal in others; they nearly intersect in the capitate
      head on average).
    * Skew of the two axes: the FE axis rotated about the forearm axis by 0..30° away from
      orthogonal to the RUD axis (dart-thrower coupling): Nichols, Bednar, Havey & Murray,
      "Decoupling the wrist: a cadaveric experiment examining wrist kinematics following
      midcarpal fusion and scaphoid excision", J. Appl. Biomech. 33(1):12-23, 2017
      (doi:10.1123/jab.2015-0324; two-revolute fits of eight non-impaired wrists: axes about
      60° apart); Crisco, Heard, Rich, Paller & Wolfe, "The mechanical axes of the wrist are
      oriented obliquely to the anatomical axes", J. Bone Joint Surg. Am. 93(2):169-177, 2011
      (doi:10.2106/JBJS.I.01222; obliquity 26.6 ± 4.4°).
    * Tilt of the axis pair in the forearm frame: 0..15° about a random axis (``R_S1``):
      Nichols et al. 2017, Table 4 (inter-quartile spread of the FE axis about 12-17° around
      its median in the radius frame).
    * Wrist centre and hand-IMU placement (forearm thickness, hand size, pad placement): each
      component of ``d_S1`` and ``d_S3`` within ±1 cm of Eq. 32, as the random wrists of
      Sec. 6.1 of the paper (no literature range used here).

    Args:
        rng: Random generator (one per member, :func:`member_rng`).
        base: Nominal wrist (default: Eq. 32); its ranges of motion are kept.
    """
    base = base or WristParams()
    r = ANATOMICAL_RANGES
    c_a = float(rng.integers(0, 2))
    offset = rng.uniform(*r["axis_offset"])
    skew = rng.uniform(*r["axis_skew"]) * (1.0 if rng.uniform() < 0.5 else -1.0)
    tilt_axis = rng.normal(size=3)
    tilt = rng.uniform(*r["axis_tilt"])
    lo, hi = r["centre_shift"]
    d_S1 = np.asarray(base.d_S1) + rng.uniform(lo, hi, 3)
    d_S3 = np.asarray(base.d_S3) + rng.uniform(lo, hi, 3)
    R_S1 = _rotation_about(tilt_axis, tilt)
    R_S2 = _rotation_about(np.array([0.0, 1.0, 0.0]), skew)
    # keep the hand-IMU orientation at the neutral pose: R_S1 R_S2 R_S3 = I
    R_S3 = (R_S1 @ R_S2).T
    return dataclasses.replace(base, c_a=c_a, d_S1=d_S1, d_S2=np.array([0.0, offset, 0.0]),
                               d_S3=d_S3, R_S1=R_S1, R_S2=R_S2, R_S3=R_S3)


def wrist_from_fit(model: Any, c_a: float = 0.0) -> WristParams:
    """A kinematic wrist from a fitted model (``identification.fit``), ball-joint part only.

    The translational regression's first term ``F_d,1 = p_d,1 + R_Θ p_d,2`` (Eq. 40) is a
    rotation about the centre ``p_d,1`` with the hand IMU at ``p_d,2`` from it; with the preset
    rotation ``R_p = Exp(p_Θ,1)`` of Eq. 41-42 as the axis frame this is the wrist ``d_S1 =
    p_d,1``, ``d_S2 = 0``, ``R_S1 = R_p``, ``d_S3 = R_p^T p_d,2``, ``R_S3 = R_p^T`` (so
    ``T_A1,A2`` has ``R_Θ`` at the neutral pose). The regressions do not give ``c_a`` (with
    ``d_S2 = 0`` it only orders the two rotations); it is the caller's choice.

    Raises:
        DataError: a model whose translation has no ``p_d1``/``p_d2`` blocks.
    """
    names = model.translation.param_names()
    p_d = np.asarray(model.p_d, float)
    try:
        p1 = np.array([p_d[names.index(f"p_d1[{i}]")] for i in range(3)])
        p2 = np.array([p_d[names.index(f"p_d2[{i}]")] for i in range(3)])
    except ValueError as exc:
        raise DataError(f"fitted model has no p_d1/p_d2 blocks (names {names[:6]}...)") from exc
    R_p = np.asarray(model.constraint.preset_rotation(model.p_theta), float)
    try:
        return WristParams(c_a=float(c_a), d_S1=p1, d_S2=np.zeros(3), d_S3=R_p.T @ p2,
                           R_S1=R_p, R_S3=R_p.T)
    except ParameterError as exc:
        raise DataError(f"fitted model gives an invalid wrist: {exc}") from exc


def _wrists_from_file(path: Path) -> list[WristParams]:
    from ..identification.data import wrist_from_dict

    if not path.is_file():
        raise DataError(f"{path}: no such wrist population file")
    try:
        text = path.read_text()
        data = json.loads(text) if path.suffix == ".json" else yaml_load(text)
    except (OSError, UnicodeDecodeError, json.JSONDecodeError, yaml.YAMLError) as exc:
        raise DataError(f"{path}: cannot read a wrist population: {exc}") from exc
    from ..identification.fit import MODEL_FORMAT, load_model

    if isinstance(data, dict) and data.get("format") == MODEL_FORMAT:
        return [wrist_from_fit(load_model(path))]
    if isinstance(data, dict) and "wrists" in data:
        data = data["wrists"]
    if not isinstance(data, list) or not data:
        raise DataError(f"{path}: expected a non-empty list of wrists (or {{wrists: [...]}}, "
                        "or a fitted model file)")
    return [wrist_from_dict(d, where=f"{path}[{i}]") for i, d in enumerate(data)]


@dataclass(frozen=True, eq=False)
class Population:
    """A population of wrists; members are built on demand from ``(kind, seed, index)``."""

    kind: str = "random"
    """One of :data:`KINDS`."""
    size: int = 200
    """Number of members."""
    seed: int = 0
    """Population seed (``random``/``anatomical``)."""
    base: WristParams = field(default_factory=WristParams)
    """Nominal wrist the random kinds perturb [SI]."""
    wrists: tuple[WristParams, ...] = ()
    """The members of a ``file``/``list`` population."""
    source: str = ""
    """Where a ``file`` population came from."""

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ParameterError("population.kind", f"unknown kind {self.kind!r} "
                                                    f"(use one of {list(KINDS)})")
        if isinstance(self.size, bool) or int(self.size) != self.size or self.size < 1:
            raise ParameterError("population.size", f"must be an integer >= 1, got {self.size}")
        if isinstance(self.seed, bool) or int(self.seed) != self.seed or self.seed < 0:
            raise ParameterError("population.seed", f"must be an integer >= 0, got {self.seed}")
        if self.kind in ("file", "list"):
            if len(self.wrists) != self.size:
                raise ParameterError("population.size", f"{self.size} does not match the "
                                                        f"{len(self.wrists)} wrists given")
            if not all(isinstance(w, WristParams) for w in self.wrists):
                raise ParameterError("population.wrists", "expected WristParams members")

    @classmethod
    def from_wrists(cls, wrists: Sequence[WristParams], source: str = "list") -> Population:
        """A population of given wrists (members in the given order)."""
        ws = tuple(wrists)
        return cls(kind="list", size=len(ws), wrists=ws, source=source)

    @classmethod
    def from_file(cls, path: str | Path) -> Population:
        """A population read from a file of wrists (see the module docstring).

        Raises:
            DataError: missing or malformed file.
        """
        ws = tuple(_wrists_from_file(Path(path)))
        return cls(kind="file", size=len(ws), wrists=ws, source=str(path))

    def member(self, index: int) -> WristParams:
        """Member ``index`` (the same wrist whatever the population's size).

        Raises:
            ParameterError: an index outside ``0..size-1``.
        """
        i = int(index)
        if not 0 <= i < self.size:
            raise ParameterError("population.index", f"{index} outside 0..{self.size - 1}")
        if self.kind == "random":
            from ..identification.synth import random_wrist

            return random_wrist(member_rng(self.seed, i), self.base)
        if self.kind == "anatomical":
            return anatomical_wrist(member_rng(self.seed, i), self.base)
        return self.wrists[i]

    def members(self, indices: Sequence[int] | None = None) -> list[WristParams]:
        """The members at ``indices`` (default: all, in order)."""
        idx = range(self.size) if indices is None else indices
        return [self.member(i) for i in idx]

    def describe(self) -> dict[str, Any]:
        """JSON-ready description (kind, size, seed, source)."""
        return {"kind": self.kind, "size": self.size, "seed": self.seed,
                "source": self.source or None}


def population_from_spec(spec: str, seed: int = 0, base: WristParams | None = None
                         ) -> Population:
    """``random[:N]``, ``anatomical[:N]`` (default N = 200) or a path to a wrist file.

    Raises:
        ParameterError: a malformed size or unknown kind.
        DataError: an unreadable file.
    """
    text = str(spec).strip()
    kind, sep, n = text.partition(":")
    if kind in ("random", "anatomical"):
        try:
            size = int(n) if sep else 200
        except ValueError:
            raise ParameterError("--population", f"size must be an integer, got {n!r}") from None
        return Population(kind=kind, size=size, seed=seed, base=base or WristParams())
    p = Path(text)
    if p.suffix.lower() in (".json", ".yaml", ".yml") or p.exists():
        return Population.from_file(p)
    raise ParameterError("--population", f"expected random[:N], anatomical[:N] or a wrist "
                                         f"file (.json/.yaml), got {spec!r}")
