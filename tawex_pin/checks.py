"""Input checks shared by the numerical layers and the CLI (one wording, the caller's error
class): finite vectors, bounded numbers, memory estimates, output paths checked before the work,
and the plausibility warnings (lengths that look like millimetres, angles that look like
degrees, poses outside the examined range of motion).

Bounds raise a :class:`~tawex_pin.exceptions.TawexError` naming the value and the bound;
plausibility checks only warn (:class:`~tawex_pin.exceptions.TawexWarning`).
"""

from __future__ import annotations

import math
import os
import warnings
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from .exceptions import OutputError, ParameterError, TawexError, TawexWarning

__all__ = [
    "MAX_ANGLE_DEG",
    "MAX_DURATION_S",
    "MAX_RATE_HZ",
    "bounded",
    "check_memory",
    "check_output_path",
    "finite_vector",
    "memory_limit",
    "outside_range",
    "warn_if_degrees",
    "warn_if_millimetres",
    "warn_outside_range",
]

MAX_ANGLE_DEG = 180.0
"""Largest wrist angle accepted anywhere [deg] (half a turn: the wrist's reach is well below)."""
MAX_DURATION_S = 3600.0
"""Longest simulated or recorded time accepted [s]."""
MAX_RATE_HZ = 100_000.0
"""Highest integration or sampling rate accepted [Hz]."""
MM_SUSPECT_M = 1.0
"""A length component above this [m] looks like millimetres (the assembly is ~0.3 m)."""
DEG_SUSPECT_RAD = 2.0 * math.pi
"""An angle above this [rad] looks like degrees."""


def finite_vector(name: str, x: object, sizes: int | tuple[int, ...],
                  error: type[TawexError]) -> np.ndarray:
    """``x`` as a finite 1-D float array of one of ``sizes`` entries, or ``error`` naming it.

    The common case (already a float64 vector of the right size) costs a few hundred
    nanoseconds, so this is cheap enough for real-time loops.

    Raises:
        error: ``"<name> is not numeric"``, ``"<name> must have shape (n,), got (...)"`` or
            ``"<name> is not finite: [...]"``.
    """
    sz = (sizes,) if isinstance(sizes, int) else tuple(sizes)
    if (type(x) is np.ndarray and x.dtype == np.float64 and x.ndim == 1 and x.size in sz
            and all(map(math.isfinite, x.tolist()))):
        return x
    try:
        a = np.asarray(x, dtype=float)
    except (TypeError, ValueError) as exc:
        raise error(f"{name} is not numeric: {x!r}") from exc
    if a.ndim != 1 or a.size not in sz:
        want = " or ".join(f"({n},)" for n in sz)
        raise error(f"{name} must have shape {want}, got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise error(f"{name} is not finite: {a.tolist()}")
    return a


def bounded(name: str, x: float, lo: float, hi: float, unit: str = "",
            error: type[TawexError] = ParameterError) -> float:
    """``x`` as a float if ``lo <= x <= hi``, else ``error`` naming the value and the bound.

    With ``error=ParameterError`` the message reads ``"<name>: <x> <unit> outside [lo, hi]
    <unit>"``; other classes get ``"<name> = <x> <unit> outside ..."``.
    """
    u = f" {unit}" if unit else ""
    try:
        v = float(x)
    except (TypeError, ValueError):
        v = math.nan
    if not (math.isfinite(v) and lo <= v <= hi):
        msg = f"{x!r}{u} outside [{lo:g}, {hi:g}]{u}" if not math.isfinite(v) else \
            f"{v:g}{u} outside [{lo:g}, {hi:g}]{u}"
        if error is ParameterError:
            raise ParameterError(name, msg)
        raise error(f"{name} = {msg}")
    return v


def memory_limit() -> int:
    """Bytes one allocation may take: half the available memory (at most 8 GiB).

    ``TAWEX_MAX_MEMORY`` (bytes) overrides it.
    """
    env = os.environ.get("TAWEX_MAX_MEMORY")
    if env:
        try:
            return int(float(env))
        except ValueError:
            pass
    avail = None
    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    avail = int(line.split()[1]) * 1024
                    break
    except OSError:
        pass
    if avail is None:
        avail = 4 << 30
    return int(min(avail // 2, 8 << 30))


def check_memory(what: str, n_bytes: float, hint: str = "",
                 error: type[TawexError] = ParameterError) -> None:
    """Refuse an allocation estimated at ``n_bytes`` above :func:`memory_limit`, before it is
    made (instead of a numpy ``MemoryError`` half-way)."""
    limit = memory_limit()
    if n_bytes > limit:
        msg = (f"needs about {n_bytes / 2**30:.3g} GiB, above the limit of "
               f"{limit / 2**30:.3g} GiB" + (f" ({hint})" if hint else ""))
        if error is ParameterError:
            raise ParameterError(what, msg)
        raise error(f"{what}: {msg}")


def check_output_path(path: str | Path, directory: bool = False, what: str = "output") -> Path:
    """Check before the work that ``path`` can be written (nothing is created).

    A file path must not be an existing directory and a directory path not an existing file;
    the nearest existing ancestor must be a writable directory.

    Raises:
        OutputError: naming the path and the reason.
    """
    p = Path(path)
    if directory and p.exists() and not p.is_dir():
        raise OutputError(f"cannot write {what} directory {p}: it is an existing file")
    if not directory and p.is_dir():
        raise OutputError(f"cannot write {what} file {p}: it is a directory")
    anc = p if directory and p.is_dir() else p.parent
    while not anc.exists():
        if anc.parent == anc:
            break
        anc = anc.parent
    if anc.exists() and not anc.is_dir():
        raise OutputError(f"cannot write {what} {p}: {anc} is a file, not a directory")
    if not os.access(anc, os.W_OK | os.X_OK):
        raise OutputError(f"cannot write {what} {p}: {anc} is not writable")
    if p.exists() and not directory and not os.access(p, os.W_OK):
        raise OutputError(f"cannot write {what} {p}: the file is not writable")
    return p


def outside_range(theta_a: Sequence[float] | np.ndarray, rud_range: Sequence[float],
                  fe_range: Sequence[float]) -> str | None:
    """Why ``θ_a`` = [RUD, FE] [rad] lies outside the examined ranges [rad], or ``None``."""
    out = []
    for name, value, (lo, hi) in (("RUD", theta_a[0], rud_range), ("FE", theta_a[1], fe_range)):
        if not lo - 1e-12 <= float(value) <= hi + 1e-12:
            out.append(f"{name} {math.degrees(float(value)):.4g} deg outside "
                       f"[{math.degrees(lo):g}, {math.degrees(hi):g}] deg")
    return "; ".join(out) or None


def warn_outside_range(what: str, theta_a: Sequence[float] | np.ndarray,
                       rud_range: Sequence[float],
                       fe_range: Sequence[float], stacklevel: int = 2) -> str | None:
    """Warn (:class:`TawexWarning`) when ``θ_a`` [rad] leaves the examined range of motion."""
    why = outside_range(theta_a, rud_range, fe_range)
    if why:
        warnings.warn(f"{what} outside the examined range of motion ({why}): no wrist goes "
                      "there and the paper's results do not cover it", TawexWarning,
                      stacklevel=stacklevel + 1)
    return why


def warn_if_millimetres(name: str, value: object, limit: float = MM_SUSPECT_M,
                        stacklevel: int = 2) -> None:
    """Warn when a length [m] has a component above ``limit``: it looks like millimetres."""
    a = np.abs(np.asarray(value, dtype=float))
    if a.size and float(np.nanmax(a)) > limit:
        warnings.warn(f"{name} = {np.asarray(value, float).tolist()} m: above {limit:g} m, "
                      "looks like millimetres (lengths are in metres: divide by 1000)",
                      TawexWarning, stacklevel=stacklevel + 1)


def warn_if_degrees(name: str, value: object, limit: float = DEG_SUSPECT_RAD,
                    stacklevel: int = 2) -> None:
    """Warn when an angle [rad] exceeds ``limit`` in magnitude: it looks like degrees."""
    a = np.abs(np.asarray(value, dtype=float))
    if a.size and float(np.nanmax(a)) > limit:
        warnings.warn(f"{name} = {np.asarray(value, float).tolist()} rad: above {limit:.4g} "
                      "rad, looks like degrees (use numpy.radians)", TawexWarning,
                      stacklevel=stacklevel + 1)
