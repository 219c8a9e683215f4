"""Wrist recordings: the in-memory :class:`Recording`, its CSV and NPZ files, and validation.

A recording holds, per sample, the time ``t`` [s], the intrinsic z-y-x Euler angles
``Θ = [θx, θy, θz]`` [rad] of the hand IMU (A2) relative to the forearm IMU (A1), and the
displacement ``d_w = [d_x, d_y, d_z]`` [m] of A2 in A1 (paper Sec. 4.2). Optional columns carry
the velocities (``theta_*_dot`` [rad/s], ``d_*_dot`` [m/s]) and, for synthetic data, the true
wrist coordinates ``θ_a* = [RUD, FE]`` (``theta_a1_true``, ``theta_a2_true`` [rad]).
Metadata (a JSON object) may name the wrist parameters that generated the data.

File formats (see ``docs/identification.md``):

* CSV: ``#`` comment lines first (``# meta: {...}`` carries the metadata as one-line JSON), then
  a header line with the column names, then one comma-separated row per sample.
* NPZ: one 1-D array per column under the column name, and ``meta_json`` (a 0-d string array).

Loading validates everything and raises :class:`~tawex_pin.exceptions.DataError` naming the
file, the column and the row of the problem.
"""

from __future__ import annotations

import csv
import dataclasses
import io
import json
import math
import warnings
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..description.params import WristParams
from ..exceptions import DataError, ParameterError, TawexNote
from ..fileio import atomic_path
from ..progress import Progress

__all__ = [
    "ANGLE_COLUMNS",
    "DISPLACEMENT_COLUMNS",
    "MIN_SAMPLES",
    "OPTIONAL_COLUMNS",
    "REQUIRED_COLUMNS",
    "TRUTH_COLUMNS",
    "UNITS",
    "VELOCITY_COLUMNS",
    "Recording",
    "load_recording",
    "save_recording",
    "wrist_from_dict",
    "wrist_to_dict",
]

ANGLE_COLUMNS = ("theta_x", "theta_y", "theta_z")
DISPLACEMENT_COLUMNS = ("d_x", "d_y", "d_z")
REQUIRED_COLUMNS = ("t", *ANGLE_COLUMNS, *DISPLACEMENT_COLUMNS)
VELOCITY_COLUMNS = ("theta_x_dot", "theta_y_dot", "theta_z_dot", "d_x_dot", "d_y_dot", "d_z_dot")
TRUTH_COLUMNS = ("theta_a1_true", "theta_a2_true")
OPTIONAL_COLUMNS = VELOCITY_COLUMNS + TRUTH_COLUMNS
ALL_COLUMNS = REQUIRED_COLUMNS + OPTIONAL_COLUMNS

#: Unit of every column.
UNITS: dict[str, str] = {
    "t": "s", **{c: "rad" for c in ANGLE_COLUMNS}, **{c: "m" for c in DISPLACEMENT_COLUMNS},
    **{c: "rad/s" for c in VELOCITY_COLUMNS[:3]}, **{c: "m/s" for c in VELOCITY_COLUMNS[3:]},
    **{c: "rad" for c in TRUTH_COLUMNS},
}

#: A recording needs at least this many samples (the fit asks for more, see ``fit.py``).
MIN_SAMPLES = 10
#: Plausibility limits used to catch wrong units.
MAX_DISPLACEMENT = 0.5  # [m]
MAX_ANGLE = 2.0 * math.pi  # [rad]
MAX_ANGULAR_RATE = 50.0  # [rad/s]
MAX_SPEED = 5.0  # [m/s]

FORMAT_NAME = "tawex_pin recording"
FORMAT_VERSION = 1


# --------------------------------------------------------------------------------------------
# Wrist parameters in metadata
# --------------------------------------------------------------------------------------------


def wrist_to_dict(wrist: WristParams) -> dict[str, Any]:
    """JSON-ready dict of wrist parameters (SI units; rotations as ``{"matrix": 3×3}``)."""
    out: dict[str, Any] = {}
    for f in dataclasses.fields(wrist):
        v = getattr(wrist, f.name)
        if f.name.startswith("R_"):
            out[f.name] = {"matrix": [[float(x) for x in row] for row in np.asarray(v)]}
        elif isinstance(v, np.ndarray):
            out[f.name] = [float(x) for x in v]
        elif isinstance(v, tuple):
            out[f.name] = [float(x) for x in v]
        else:
            out[f.name] = float(v)
    return out


def wrist_from_dict(d: Mapping[str, Any], where: str = "meta.wrist") -> WristParams:
    """Inverse of :func:`wrist_to_dict`.

    Raises:
        DataError: unknown keys or invalid values (the message names the field).
    """
    if not isinstance(d, Mapping):
        raise DataError(f"{where}: expected an object of wrist parameters, got {type(d).__name__}")
    names = {f.name for f in dataclasses.fields(WristParams)}
    unknown = sorted(set(d) - names)
    if unknown:
        raise DataError(f"{where}: unknown wrist parameter {unknown[0]!r} (valid: {sorted(names)})")
    try:
        return WristParams(**dict(d))
    except (ParameterError, TypeError, ValueError) as exc:
        raise DataError(f"{where}: {exc}") from exc


# --------------------------------------------------------------------------------------------
# The recording
# --------------------------------------------------------------------------------------------


def _ro(a: np.ndarray | None) -> np.ndarray | None:
    if a is None:
        return None
    a = np.array(a, dtype=float)
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class Recording:
    """One validated wrist recording (arrays read-only; SI units).

    Attributes:
        t: ``(N,)`` time [s], strictly increasing.
        theta: ``(N, 3)`` Euler angles ``[θx, θy, θz]`` [rad], intrinsic z-y-x, A2 relative to A1.
        d_w: ``(N, 3)`` displacement of A2 in A1 [m].
        theta_dot: ``(N, 3)`` Euler-angle rates [rad/s] or ``None``.
        d_w_dot: ``(N, 3)`` velocity of A2 in A1 [m/s] or ``None``.
        theta_a_true: ``(N, 2)`` true wrist coordinates ``θ_a* = [RUD, FE]`` [rad] or ``None``.
        meta: JSON-able metadata; ``meta["wrist"]`` (see :func:`wrist_to_dict`) names the wrist.
        source: Where the data came from (file name), used in error messages.

    Raises:
        DataError: on construction, if any check of :meth:`validate` fails.
    """

    t: np.ndarray
    theta: np.ndarray
    d_w: np.ndarray
    theta_dot: np.ndarray | None = None
    d_w_dot: np.ndarray | None = None
    theta_a_true: np.ndarray | None = None
    meta: Mapping[str, Any] = field(default_factory=dict)
    source: str = "<recording>"

    def __post_init__(self) -> None:
        for nm in ("t", "theta", "d_w", "theta_dot", "d_w_dot", "theta_a_true"):
            v = getattr(self, nm)
            try:
                object.__setattr__(self, nm, _ro(v))
            except (TypeError, ValueError) as exc:
                raise DataError(f"{self.source}: {nm} is not a numeric array: {exc}") from exc
        try:
            meta = json.loads(json.dumps(dict(self.meta)))
        except (TypeError, ValueError) as exc:
            raise DataError(f"{self.source}: metadata is not JSON-serialisable: {exc}") from exc
        object.__setattr__(self, "meta", meta)
        _validate_columns(self.columns(), self.source, first_line=None)
        if "wrist" in meta:
            wrist_from_dict(meta["wrist"], where=f"{self.source}: meta.wrist")

    # -- views --------------------------------------------------------------------------------
    @property
    def n_samples(self) -> int:
        """Number of samples N."""
        return int(self.t.shape[0])

    @property
    def duration(self) -> float:
        """``t[-1] - t[0]`` [s]."""
        return float(self.t[-1] - self.t[0])

    @property
    def has_velocities(self) -> bool:
        """Whether both velocity blocks are present."""
        return self.theta_dot is not None and self.d_w_dot is not None

    @property
    def theta_a(self) -> np.ndarray:
        """Measured wrist coordinates ``θ_a = [θz, θx]`` (RUD, FE measures; Eq. 37) ``(N, 2)``."""
        return np.stack([self.theta[:, 2], self.theta[:, 0]], axis=-1)

    def wrist(self) -> WristParams | None:
        """The wrist parameters named in the metadata, or ``None``."""
        w = self.meta.get("wrist")
        return None if w is None else wrist_from_dict(w, where=f"{self.source}: meta.wrist")

    def columns(self) -> dict[str, np.ndarray]:
        """The recording as named 1-D columns in file order (optional ones only if present)."""
        cols: dict[str, np.ndarray] = {"t": self.t}
        th = np.atleast_2d(self.theta)
        dw = np.atleast_2d(self.d_w)
        _shape_check(th, "theta", 3, self.source)
        _shape_check(dw, "d_w", 3, self.source)
        for i, c in enumerate(ANGLE_COLUMNS):
            cols[c] = th[:, i]
        for i, c in enumerate(DISPLACEMENT_COLUMNS):
            cols[c] = dw[:, i]
        if (self.theta_dot is None) != (self.d_w_dot is None):
            raise DataError(f"{self.source}: give both velocity blocks (theta_*_dot and d_*_dot) "
                            "or neither")
        if self.theta_dot is not None and self.d_w_dot is not None:
            v = np.concatenate([_shape_check(np.atleast_2d(self.theta_dot), "theta_dot", 3,
                                             self.source),
                                _shape_check(np.atleast_2d(self.d_w_dot), "d_w_dot", 3,
                                             self.source)], axis=1)
            for i, c in enumerate(VELOCITY_COLUMNS):
                cols[c] = v[:, i]
        if self.theta_a_true is not None:
            ta = _shape_check(np.atleast_2d(self.theta_a_true), "theta_a_true", 2, self.source)
            for i, c in enumerate(TRUTH_COLUMNS):
                cols[c] = ta[:, i]
        return cols

    def slice(self, start: int | None = None, stop: int | None = None,
              step: int | None = None) -> Recording:
        """Samples ``start:stop:step`` as a new recording (same metadata; ``step`` decimates
        a long recording)."""
        s = np.s_[start:stop:step]
        return dataclasses.replace(
            self, t=self.t[s], theta=self.theta[s], d_w=self.d_w[s],
            theta_dot=None if self.theta_dot is None else self.theta_dot[s],
            d_w_dot=None if self.d_w_dot is None else self.d_w_dot[s],
            theta_a_true=None if self.theta_a_true is None else self.theta_a_true[s])

    @classmethod
    def from_columns(cls, cols: Mapping[str, np.ndarray], meta: Mapping[str, Any] | None = None,
                     source: str = "<recording>", first_line: int | None = None) -> Recording:
        """Build from named columns (validated first, so errors name the column and row).

        Args:
            cols: Column name -> 1-D array; required and optional names of this module.
            meta: Metadata.
            source: Name used in error messages.
            first_line: File line number of the first data row (CSV), for error messages.
        """
        arrays = _validate_columns(cols, source, first_line)
        has_v = [c in arrays for c in VELOCITY_COLUMNS]
        has_t = [c in arrays for c in TRUTH_COLUMNS]

        def stack(names: tuple[str, ...]) -> np.ndarray:
            return np.stack([arrays[c] for c in names], axis=-1)

        return cls(
            t=arrays["t"], theta=stack(ANGLE_COLUMNS), d_w=stack(DISPLACEMENT_COLUMNS),
            theta_dot=stack(VELOCITY_COLUMNS[:3]) if all(has_v) else None,
            d_w_dot=stack(VELOCITY_COLUMNS[3:]) if all(has_v) else None,
            theta_a_true=stack(TRUTH_COLUMNS) if all(has_t) else None,
            meta=dict(meta or {}), source=source)


def _shape_check(a: np.ndarray, name: str, width: int, source: str) -> np.ndarray:
    if a.ndim != 2 or a.shape[1] != width:
        raise DataError(f"{source}: {name} must have shape (N, {width}), got {a.shape}")
    return a


def _where(source: str, row: int, first_line: int | None) -> str:
    if first_line is None:
        return f"{source}: row {row}"
    return f"{source}: line {first_line + row} (data row {row})"


def _validate_columns(cols: Mapping[str, Any], source: str, first_line: int | None
                      ) -> dict[str, np.ndarray]:
    """Check names, lengths, finiteness, time, units; return the columns as float arrays."""
    unknown = [c for c in cols if c not in ALL_COLUMNS]
    if unknown:
        warnings.warn(f"{source}: extra column(s) {', '.join(map(repr, unknown))} ignored "
                      f"(read: {', '.join(c for c in ALL_COLUMNS if c in cols)})", TawexNote,
                      stacklevel=3)
        cols = {c: v for c, v in cols.items() if c in ALL_COLUMNS}
    missing = [c for c in REQUIRED_COLUMNS if c not in cols]
    if missing:
        raise DataError(f"{source}: missing required column(s) {missing} (need "
                        f"{', '.join(REQUIRED_COLUMNS)})")
    arrays: dict[str, np.ndarray] = {}
    n = None
    for c in ALL_COLUMNS:
        if c not in cols:
            continue
        try:
            a = np.asarray(cols[c], dtype=float)
        except (TypeError, ValueError) as exc:
            raise DataError(f"{source}: column {c!r} is not numeric: {exc}") from exc
        if a.ndim != 1:
            raise DataError(f"{source}: column {c!r} must be 1-D, got shape {a.shape}")
        if n is None:
            n = a.shape[0]
        elif a.shape[0] != n:
            raise DataError(f"{source}: column {c!r} has {a.shape[0]} samples, 't' has {n}")
        bad = np.flatnonzero(~np.isfinite(a))
        if bad.size:
            raise DataError(f"{_where(source, int(bad[0]), first_line)}: column {c!r} is not "
                            f"finite ({a[bad[0]]}); {bad.size} non-finite value(s) in total")
        arrays[c] = a
    assert n is not None
    for group in (VELOCITY_COLUMNS, TRUTH_COLUMNS):
        present = [c in arrays for c in group]
        if any(present) and not all(present):
            missing = [c for c, h in zip(group, present, strict=True) if not h]
            raise DataError(f"{source}: columns {list(group)} are all-or-none; missing {missing}")
    if n < MIN_SAMPLES:
        raise DataError(f"{source}: too few samples ({n}); a recording needs at least "
                        f"{MIN_SAMPLES}")
    t = arrays["t"]
    dt = np.diff(t)
    bad = np.flatnonzero(dt <= 0)
    if bad.size:
        i = int(bad[0]) + 1
        raise DataError(f"{_where(source, i, first_line)}: time 't' is not strictly increasing "
                        f"(t = {t[i]!r} s after {t[i - 1]!r} s)")
    _plausible(arrays, DISPLACEMENT_COLUMNS, MAX_DISPLACEMENT, "m",
               "lengths must be in metres (millimetres given?)", source, first_line)
    _plausible(arrays, ANGLE_COLUMNS + TRUTH_COLUMNS, MAX_ANGLE, "rad",
               "angles must be in radians (degrees given?)", source, first_line)
    ty = arrays["theta_y"]
    i = int(np.argmax(np.abs(ty)))
    if abs(ty[i]) > math.pi / 2 + 1e-9:
        raise DataError(f"{_where(source, i, first_line)}: theta_y = {ty[i]:.6g} rad lies outside "
                        "[-pi/2, pi/2], impossible for intrinsic z-y-x Euler angles (degrees "
                        "given, or another Euler sequence?)")
    if "theta_x_dot" in arrays:
        _plausible(arrays, VELOCITY_COLUMNS[:3], MAX_ANGULAR_RATE, "rad/s",
                   "angular rates must be in rad/s (deg/s given?)", source, first_line)
        _plausible(arrays, VELOCITY_COLUMNS[3:], MAX_SPEED, "m/s",
                   "velocities must be in m/s (mm/s given?)", source, first_line)
        _consistent_rates(arrays, source)
    return arrays


def _plausible(arrays: Mapping[str, np.ndarray], names: tuple[str, ...], limit: float,
               unit: str, hint: str, source: str, first_line: int | None) -> None:
    for c in names:
        if c not in arrays:
            continue
        a = np.abs(arrays[c])
        i = int(np.argmax(a))
        if a[i] > limit:
            raise DataError(f"{_where(source, i, first_line)}: column {c!r} = {arrays[c][i]:.6g} "
                            f"exceeds the plausible {limit:.4g} {unit}; {hint}")


def _consistent_rates(arrays: Mapping[str, np.ndarray], source: str) -> None:
    """Catch position and velocity columns in different units (factor ≥ 10 apart).

    Regresses the numerical derivative of each block (angles unwrapped) on the given velocity:
    the slope is about 1 for consistent units, 57 for degrees against rad/s, 1000 for mm vs m/s.
    Noise averages out of the slope; blocks without motion are skipped.
    """
    t = arrays["t"]
    if t.shape[0] < 3:
        return
    for pos, vel, what in ((ANGLE_COLUMNS, VELOCITY_COLUMNS[:3], "angle"),
                           (DISPLACEMENT_COLUMNS, VELOCITY_COLUMNS[3:], "displacement")):
        g = np.stack([np.gradient(np.unwrap(arrays[p]) if what == "angle" else arrays[p], t)
                      for p in pos])
        v = np.stack([arrays[c] for c in vel])
        vv = float(np.sum(v * v))
        if vv <= 1e-12 * v.size:
            continue
        slope = float(np.sum(g * v)) / vv
        if not 0.1 < slope < 10.0:
            msg = (f"{source}: the {what} columns {list(pos)} and the velocity columns "
                   f"{list(vel)} disagree: d/dt of the former is {slope:.3g} × the latter")
            factors = ({"degrees against rad/s": 180 / math.pi,
                        "radians against deg/s": math.pi / 180} if what == "angle" else
                       {"millimetres against m/s": 1000.0, "metres against mm/s": 1e-3})
            cause = next((k for k, f in factors.items()
                          if slope > 0 and abs(math.log(slope / f)) < 0.2), None)
            if cause is not None:  # a unit factor: the units are the cause
                raise DataError(f"{msg}, the factor of {cause}. Check the units (positions "
                                "in rad and m, velocities in rad/s and m/s)")
            raise DataError(f"{msg}, not a unit factor: the velocities do not belong to these "
                            "positions (another recording, shifted rows or a wrong time "
                            "column 't'?)")


# --------------------------------------------------------------------------------------------
# Files
# --------------------------------------------------------------------------------------------


def _file_meta(rec: Recording) -> dict[str, Any]:
    meta = dict(rec.meta)
    meta.setdefault("format", FORMAT_NAME)
    meta.setdefault("version", FORMAT_VERSION)
    return meta


def save_recording(rec: Recording, path: str | Path) -> Path:
    """Write a recording as CSV (``.csv``) or NPZ (``.npz``), chosen by the suffix.

    Values are written with 17 significant digits, so a CSV round trip is exact. The file is
    written atomically: a failed write leaves no partial file (and any previous file intact).

    Raises:
        DataError: for another suffix.
        OutputError: the path cannot be written.
    """
    p = Path(path)
    cols = rec.columns()
    meta = _file_meta(rec)
    suffix = p.suffix.lower()
    if suffix not in (".csv", ".npz"):
        raise DataError(f"{p}: unknown recording format {p.suffix!r}; use .csv or .npz")
    with atomic_path(p) as tmp:
        if suffix == ".csv":
            units = "; ".join(f"{c} [{UNITS[c]}]" for c in cols)
            buf = io.StringIO()
            buf.write(f"# {FORMAT_NAME} v{FORMAT_VERSION}: wrist pose of A2 (hand IMU) in A1 "
                      "(forearm IMU), Euler angles intrinsic z-y-x\n")
            buf.write(f"# units: {units}\n")
            buf.write("# meta: " + json.dumps(meta, separators=(",", ":")) + "\n")
            buf.write(",".join(cols) + "\n")
            np.savetxt(buf, np.column_stack(list(cols.values())), delimiter=",", fmt="%.17g")
            tmp.write_text(buf.getvalue())
        else:
            arrays: dict[str, Any] = {**cols, "meta_json": np.array(json.dumps(meta))}
            np.savez(tmp, **arrays)
    return p


def load_recording(path: str | Path) -> Recording:
    """Read and validate a CSV or NPZ recording.

    Raises:
        DataError: missing file, unknown format, malformed header/rows/metadata, or any failed
            validation check (the message names the file, column and row/line).
    """
    p = Path(path)
    if not p.is_file():
        raise DataError(f"{p}: no such recording file")
    suffix = p.suffix.lower()
    if suffix == ".csv":
        return _load_csv(p)
    if suffix == ".npz":
        return _load_npz(p)
    raise DataError(f"{p}: unknown recording format {p.suffix!r}; use .csv or .npz")


def _parse_meta(text: str, source: str) -> dict[str, Any]:
    try:
        meta = json.loads(text)
    except json.JSONDecodeError as exc:
        raise DataError(f"{source}: metadata is not valid JSON: {exc}") from exc
    if not isinstance(meta, dict):
        raise DataError(f"{source}: metadata must be a JSON object")
    fmt_version = meta.get("version", FORMAT_VERSION)
    if meta.get("format", FORMAT_NAME) == FORMAT_NAME and fmt_version != FORMAT_VERSION:
        raise DataError(f"{source}: recording format version {fmt_version!r} is not supported "
                        f"(this version reads {FORMAT_VERSION})")
    return meta


def _load_csv(p: Path) -> Recording:
    """Stream the file through numpy's parser (bounded memory: the array only, progress on
    stderr for large files); on any parse problem re-read it line by line so that the error
    names the line and the column."""
    src = str(p)
    meta: dict[str, Any] = {}
    try:
        with p.open("r") as fh:
            lineno = 0
            header_text = None
            for raw in fh:
                lineno += 1
                s = raw.strip()
                if s and not s.startswith("#"):
                    header_text = raw
                    break
                if s.startswith("#") and s[1:].strip().startswith("meta:"):
                    meta = _parse_meta(s[1:].strip()[len("meta:"):].strip(),
                                       f"{src}: line {lineno}")
            if header_text is None:
                raise DataError(f"{src}: no header line (expected column names such as "
                                f"{','.join(REQUIRED_COLUMNS)})")
            header = _parse_header(header_text, src, lineno)
            first_line = lineno + 1
            size = p.stat().st_size
            arr: np.ndarray | None
            with Progress(size, f"reading {p.name}", "B", enabled=size > LARGE_FILE_BYTES,
                          every=5.0) as bar:
                try:
                    with warnings.catch_warnings():
                        warnings.simplefilter("ignore")
                        arr = np.loadtxt(_data_lines(fh, bar), delimiter=",", ndmin=2,
                                         comments=None)
                except (ValueError, _BlankInside):
                    arr = None
    except (OSError, UnicodeDecodeError) as exc:
        raise DataError(f"{src}: cannot read: {exc}") from exc
    if arr is None or arr.shape[0] == 0 or arr.shape[1] != len(header):
        arr = _parse_rows_slowly(p, header, first_line, src)
    cols = {h: arr[:, j] for j, h in enumerate(header)}
    return Recording.from_columns(cols, meta=meta, source=src, first_line=first_line)


LARGE_FILE_BYTES = 50_000_000
"""CSV recordings above this size show a progress bar while read [bytes]."""


class _BlankInside(Exception):
    """A blank or comment line followed by data (only trailing blank lines are accepted)."""


def _data_lines(fh: Any, bar: Progress) -> Any:
    """The data lines of ``fh``; trailing blank lines dropped, a blank or comment line inside
    the data raises :class:`_BlankInside` (the slow path then names it)."""
    blank = False
    done = 0
    for k, line in enumerate(fh):
        s = line.strip()
        if not s:
            blank = True
            continue
        if blank or s.startswith("#"):
            raise _BlankInside
        if k % 100_000 == 0:
            pos = fh.buffer.tell() if hasattr(fh, "buffer") else 0
            if pos > done:
                bar.update(pos - done)
                done = pos
        yield line


def _parse_header(text: str, src: str, lineno: int) -> list[str]:
    header = [h.strip() for h in next(csv.reader([text]))]
    try:
        [float(h) for h in header]
    except ValueError:
        pass
    else:
        raise DataError(f"{src}: line {lineno}: the first line is numbers, not a header; "
                        f"expected column names such as {','.join(REQUIRED_COLUMNS)}")
    if len(set(header)) != len(header):
        dup = next(h for h in header if header.count(h) > 1)
        raise DataError(f"{src}: line {lineno}: column {dup!r} appears twice in the header")
    return header


def _parse_rows_slowly(p: Path, header: list[str], first_line: int, src: str) -> np.ndarray:
    try:
        lines = p.read_text().splitlines()[first_line - 1:]
    except (OSError, UnicodeDecodeError) as exc:
        raise DataError(f"{src}: cannot read: {exc}") from exc
    while lines and not lines[-1].strip():  # trailing blank lines (an editor's last newline)
        lines.pop()
    rows: list[list[float]] = []
    for k, line in enumerate(lines):
        if not line.strip() or line.lstrip().startswith("#"):
            raise DataError(f"{src}: line {first_line + k}: blank or comment line inside the data")
        fields = line.split(",")
        if len(fields) != len(header):
            raise DataError(f"{src}: line {first_line + k}: {len(fields)} fields, the header has "
                            f"{len(header)}")
        vals = []
        for name, f in zip(header, fields, strict=True):
            try:
                vals.append(float(f))
            except ValueError as exc:
                raise DataError(f"{src}: line {first_line + k}: column {name!r}: {f.strip()!r} "
                                "is not a number") from exc
        rows.append(vals)
    if not rows:
        raise DataError(f"{src}: too few samples (0); a recording needs at least {MIN_SAMPLES}")
    return np.array(rows)


def _load_npz(p: Path) -> Recording:
    src = str(p)
    try:
        with np.load(p, allow_pickle=False) as z:
            data = {k: z[k] for k in z.files}
    except (OSError, ValueError, EOFError) as exc:
        raise DataError(f"{src}: not a readable NPZ file: {exc}") from exc
    meta: dict[str, Any] = {}
    if "meta_json" in data:
        m = data.pop("meta_json")
        if m.ndim != 0 or m.dtype.kind != "U":
            raise DataError(f"{src}: 'meta_json' must be a 0-d string array")
        meta = _parse_meta(str(m), f"{src}: meta_json")
    return Recording.from_columns(data, meta=meta, source=src)
