"""The design space: adjustable parameters with bounds, read from YAML (``urdf/design``).

A :class:`DesignSpace` maps a point ``x`` (one value per variable, SI units) to a parameter set
(:meth:`DesignSpace.apply`): the base preset with the variables as overrides
(:meth:`~tawex_pin.params.Params.with_overrides` keys, e.g. ``exo.d_y5`` or ``exo.d_1[0]``).
With ``mass_model: bar`` the mass properties follow the geometry: where a translation ``d_i``
of Table 1 changes, the body that carries its bar (exo_base for ``d_1``, pan ``d_2``, link1..4
``d_3..d_6``, link joint ``d_7``) loses the preset's thin uniform rod from its origin to the old
``d_i`` and gains one to the new ``d_i`` (linear density ``bar_density``), so a longer link is a
heavier link and the holding torque sees it.

The optimisers work in the unit cube (:meth:`DesignSpace.to_unit`, :meth:`from_unit`).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from numpy.typing import ArrayLike

from ..description.params import BodyInertia, InertiaParams, Params
from ..exceptions import ParameterError, PresetError
from ..fileio import atomic_path, yaml_load

__all__ = [
    "BAR_BODIES",
    "DESIGN_SPACE_FORMAT",
    "DesignSpace",
    "Variable",
    "default_design_space_path",
    "exo_mass",
    "link_length",
    "load_design_space",
]

DESIGN_SPACE_FORMAT = "tawex-design-space/1"
BAR_BODIES = ("exo_base", "pan", "link1", "link2", "link3", "link4", "link_joint")
"""Body carrying the bar of translation ``d_1 .. d_7`` (in its own frame)."""


def default_design_space_path() -> Path:
    """``urdf/design/design_space.yaml`` (see :mod:`tawex_pin.resources`)."""
    from ..description.resources import urdf_root

    return urdf_root() / "design" / "design_space.yaml"


@dataclass(frozen=True)
class Variable:
    """One adjustable parameter."""

    key: str
    """Parameter key (:meth:`Params.with_overrides` syntax)."""
    lower: float
    """Lower bound [SI]."""
    upper: float
    """Upper bound [SI]."""
    initial: float | None = None
    """Start of the optimisers [SI] (``None``: the base preset's value)."""

    def __post_init__(self) -> None:
        for nm in ("lower", "upper"):
            v = getattr(self, nm)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise ParameterError(f"design.{self.key}.{nm}", f"expected a finite number, "
                                                                f"got {v!r}")
            object.__setattr__(self, nm, float(v))
        if not self.lower < self.upper:
            raise ParameterError(f"design.{self.key}", f"lower bound {self.lower} must be "
                                                       f"below upper bound {self.upper}")
        if self.initial is not None:
            x = float(self.initial)
            if not self.lower <= x <= self.upper:
                raise ParameterError(f"design.{self.key}.initial", f"{x} outside the bounds "
                                     f"[{self.lower}, {self.upper}]")
            object.__setattr__(self, "initial", x)


def _key_value(params: Params, key: str) -> float:
    """Current value of a scalar parameter key (the read side of ``with_overrides``)."""
    from ..description.params import split_field

    section, _, field = key.partition(".")
    if section not in ("exo", "wrist", "dynamics") or not field:
        raise ParameterError(key, "design variables must be exo.*, wrist.* or dynamics.* "
                                  "scalars")
    fname, idx = split_field(section, field)
    sub = getattr(params, section)
    if not hasattr(sub, fname):
        raise ParameterError(key, "unknown parameter")
    v = getattr(sub, fname)
    if idx is not None:
        return float(np.asarray(v, float)[idx])
    if isinstance(v, (int, float)) and not isinstance(v, bool):
        return float(v)
    raise ParameterError(key, "not a scalar: index it (e.g. exo.d_1[0])")


def _rod(d: np.ndarray, density: float) -> tuple[float, np.ndarray, np.ndarray]:
    """Mass [kg], COM [m], inertia about the COM [kg m^2] of a thin rod from 0 to ``d``."""
    L = float(np.linalg.norm(d))
    m = density * L
    if L == 0.0:
        return 0.0, np.zeros(3), np.zeros((3, 3))
    u = d / L
    return m, d / 2.0, m * L * L / 12.0 * (np.eye(3) - np.outer(u, u))


def _shift(r: np.ndarray) -> np.ndarray:
    return float(r @ r) * np.eye(3) - np.outer(r, r)


def _physical(I: np.ndarray) -> np.ndarray:
    """Nearest-by-construction physical inertia: symmetric, PD, triangle inequality.

    The preset's link bodies are close to thin rods, so removing the preset rod can leave
    the smallest principal moment a rounding error below the triangle bound; it is raised to
    the bound (a change of at most that deficit, ~1e-7 kg m^2 at most for the presets).
    """
    I = 0.5 * (I + I.T)
    lam, V = np.linalg.eigh(I)
    floor = 1e-9 * max(float(lam[-1]), 1e-12)
    lam[0] = max(lam[0], floor)
    deficit = lam[2] - (lam[0] + lam[1])
    if deficit >= 0:
        lam[0] += deficit + 1e-9 * lam[2]
    return (V * lam) @ V.T


def _combine(parts: Sequence[tuple[float, np.ndarray, np.ndarray]]
             ) -> tuple[float, np.ndarray, np.ndarray]:
    m = float(sum(p[0] for p in parts))
    c = np.sum([p[0] * p[1] for p in parts], axis=0) / m
    I = np.sum([p[2] + p[0] * _shift(p[1] - c) for p in parts], axis=0)
    return m, c, I


def rescale_bars(base: Params, new: Params, density: float) -> Params:
    """``new`` with each bar body's mass properties moved from ``base``'s bar to ``new``'s.

    Raises:
        ParameterError: a body whose mass or inertia would become non-physical.
    """
    if base.inertia is None or new.inertia is None:
        return new
    bodies = dict(new.inertia.bodies)
    for i, name in enumerate(BAR_BODIES):
        d0 = np.asarray(base.exo.translations[i], float)
        d1 = np.asarray(new.exo.translations[i], float)
        if np.array_equal(d0, d1):
            continue
        b = bodies[name]
        m0, c0, I0 = _rod(d0, density)
        m1, c1, I1 = _rod(d1, density)
        m, c, I = _combine([(b.mass, np.asarray(b.com_body), np.asarray(b.inertia_body)),
                            (-m0, c0, -I0), (m1, c1, I1)])
        I = _physical(I)
        if m <= 0:
            raise ParameterError(f"inertia.{name}.mass", f"bar model gives {m} kg for "
                                 f"d_{i + 1} = {d1.tolist()} m")
        bodies[name] = BodyInertia(mass=m, com=c, inertia=I, name=name)
    return dataclasses.replace(new, inertia=InertiaParams(bodies))


def link_length(params: Params) -> float:
    """Total length of the exoskeleton's bars, ``Σ |d_i|`` over i = 1..7 of Table 1 [m]."""
    return float(sum(np.linalg.norm(d) for d in params.exo.translations))


def exo_mass(params: Params) -> float:
    """Mass of the seven exoskeleton bodies [kg] (0 without inertial data)."""
    if params.inertia is None:
        return 0.0
    return float(sum(params.inertia[b].mass for b in BAR_BODIES))


@dataclass(frozen=True)
class DesignSpace:
    """Adjustable parameters with bounds and the mass model."""

    variables: tuple[Variable, ...]
    """The variables, in the order of a design vector."""
    mass_model: str = "bar"
    """``bar`` (mass follows the bar lengths, see the module docstring) or ``none``."""
    bar_density: float = 0.0972
    """Linear density of a bar [kg/m] (aluminium 2700 kg/m^3, 4 x 9 mm section)."""
    name: str = "custom"
    """Name written into reports."""

    def __post_init__(self) -> None:
        if not self.variables:
            raise ParameterError("design.variables", "needs at least one variable")
        keys = [v.key for v in self.variables]
        dup = sorted({k for k in keys if keys.count(k) > 1})
        if dup:
            raise ParameterError("design.variables", f"duplicate keys {dup}")
        if self.mass_model not in ("bar", "none"):
            raise ParameterError("design.mass_model", f"use 'bar' or 'none', got "
                                                      f"{self.mass_model!r}")
        if not (math.isfinite(self.bar_density) and self.bar_density >= 0):
            raise ParameterError("design.bar_density", f"must be >= 0 kg/m, got "
                                                       f"{self.bar_density}")

    @property
    def keys(self) -> list[str]:
        """Variable keys, in order."""
        return [v.key for v in self.variables]

    @property
    def lower(self) -> np.ndarray:
        """Lower bounds [SI]."""
        return np.array([v.lower for v in self.variables])

    @property
    def upper(self) -> np.ndarray:
        """Upper bounds [SI]."""
        return np.array([v.upper for v in self.variables])

    @property
    def dim(self) -> int:
        """Number of variables."""
        return len(self.variables)

    def check_point(self, x: ArrayLike) -> np.ndarray:
        """``x`` as an array inside the bounds.

        Raises:
            ParameterError: wrong length, non-finite, or outside a bound (naming the key).
        """
        a = np.asarray(x, dtype=float)
        if a.shape != (self.dim,):
            raise ParameterError("design", f"expected {self.dim} values ({self.keys}), got "
                                           f"shape {a.shape}")
        for v, xi in zip(self.variables, a, strict=True):
            if not (math.isfinite(xi) and v.lower <= xi <= v.upper):
                raise ParameterError(v.key, f"{xi} outside the design bounds "
                                            f"[{v.lower}, {v.upper}]")
        return a

    def values(self, params: Params) -> np.ndarray:
        """The variables' values in ``params`` (no bound check)."""
        return np.array([_key_value(params, k) for k in self.keys])

    def initial(self, base: Params) -> np.ndarray:
        """Start point: each variable's ``initial``, else its value in ``base``, clipped."""
        x = self.values(base)
        for i, v in enumerate(self.variables):
            x[i] = v.initial if v.initial is not None else min(max(x[i], v.lower), v.upper)
        return x

    def apply(self, base: Params, x: ArrayLike, name: str | None = None) -> Params:
        """The parameter set of design ``x`` on ``base`` (mass model applied).

        Raises:
            ParameterError: ``x`` outside the bounds or an invalid resulting parameter.
        """
        a = self.check_point(x)
        new = base.with_overrides({k: float(v) for k, v in zip(self.keys, a, strict=True)})
        if self.mass_model == "bar":
            new = rescale_bars(base, new, self.bar_density)
        return dataclasses.replace(new, name=name or new.name)

    def to_unit(self, x: ArrayLike) -> np.ndarray:
        """Map ``x`` [SI] to the unit cube."""
        return (np.asarray(x, float) - self.lower) / (self.upper - self.lower)

    def from_unit(self, u: ArrayLike) -> np.ndarray:
        """Map a unit-cube point to ``x`` [SI] (clipped into the cube first)."""
        return self.lower + np.clip(np.asarray(u, float), 0.0, 1.0) * (self.upper - self.lower)

    def to_dict(self) -> dict[str, Any]:
        """The YAML layout (see ``urdf/design/design_space.yaml``)."""
        return {"format": DESIGN_SPACE_FORMAT, "name": self.name, "mass_model": self.mass_model,
                "bar_density": self.bar_density,
                "variables": [{k: v for k, v in dataclasses.asdict(var).items()
                               if v is not None} for var in self.variables]}

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], where: str = "design space") -> DesignSpace:
        """Inverse of :meth:`to_dict`.

        Raises:
            ParameterError: a malformed entry (naming it).
        """
        if not isinstance(data, Mapping) or data.get("format") != DESIGN_SPACE_FORMAT:
            raise ParameterError(where, f"not a {DESIGN_SPACE_FORMAT} document")
        unknown = set(data) - {"format", "name", "mass_model", "bar_density", "variables"}
        if unknown:
            raise ParameterError(f"{where}.{sorted(unknown)[0]}", "unknown entry")
        raw = data.get("variables")
        if not isinstance(raw, list):
            raise ParameterError(f"{where}.variables", "expected a list of {key, lower, upper}")
        vs = []
        for i, v in enumerate(raw):
            if not isinstance(v, Mapping) or not {"key", "lower", "upper"} <= set(v) or \
                    set(v) - {"key", "lower", "upper", "initial"}:
                raise ParameterError(f"{where}.variables[{i}]",
                                     f"expected {{key, lower, upper[, initial]}}, got {v!r}")
            vs.append(Variable(key=str(v["key"]), lower=v["lower"], upper=v["upper"],
                               initial=v.get("initial")))
        density = data.get("bar_density", 0.0972)
        if isinstance(density, bool) or not isinstance(density, (int, float)):
            raise ParameterError(f"{where}.bar_density", f"expected a number, got {density!r}")
        return cls(variables=tuple(vs), mass_model=str(data.get("mass_model", "bar")),
                   bar_density=float(density), name=str(data.get("name", "custom")))

    def save(self, path: str | Path) -> Path:
        """Write the YAML file atomically.

        Raises:
            OutputError: the file cannot be written.
        """
        p = Path(path)
        with atomic_path(p) as tmp:
            tmp.write_text(yaml.safe_dump(self.to_dict(), sort_keys=False))
        return p

    def validate_on(self, base: Params) -> None:
        """Check every key against ``base`` (read, and apply at the start point).

        Raises:
            ParameterError: an unknown key or a start point giving invalid parameters.
        """
        self.apply(base, self.initial(base))


def load_design_space(path: str | Path | None = None) -> DesignSpace:
    """Read a design-space YAML (default: ``urdf/design/design_space.yaml``).

    Raises:
        PresetError: missing or unreadable file.
        ParameterError: malformed content.
    """
    p = Path(path) if path is not None else default_design_space_path()
    if not p.is_file():
        raise PresetError(f"design space {str(p)!r} not found")
    try:
        data = yaml_load(p.read_text())
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as exc:
        raise PresetError(f"{p}: cannot read the design space: {exc}") from exc
    return DesignSpace.from_dict(data, where=str(p))
