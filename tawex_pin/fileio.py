"""Atomic file output: every file the package writes appears whole or not at all.

:func:`atomic_path` yields a temporary path beside the target (same directory, so the final
``os.replace`` is atomic on POSIX and Windows); the body writes it, and only a body that
finishes moves it onto the target. On any error the temporary file is removed, and file-system
errors become :class:`~tawex_pin.exceptions.OutputError` naming the target.

:func:`yaml_load` reads the package's YAML (presets, closure files, design spaces) with
libyaml's parser where PyYAML has it: a preset parses in ~1 ms instead of ~12 ms, to the same
Python objects (the resolver and constructor are PyYAML's safe ones in both cases; tested on
every shipped YAML file). :func:`yaml_dump` is its writing twin (libyaml's emitter).
"""

from __future__ import annotations

import json
import math
import os
import uuid
import zipfile
from collections.abc import Iterator, Mapping, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from .exceptions import DataError, OutputError

__all__ = ["atomic_path", "ensure_dir", "jsonable", "load_npz", "read_json", "save_npz",
           "write_json", "yaml_dump", "yaml_load"]


def ensure_dir(path: str | Path) -> Path:
    """Create directory ``path`` (and parents) if needed.

    Raises:
        OutputError: if it cannot be created (e.g. a file of that name exists, no permission).
    """
    d = Path(path)
    try:
        d.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"cannot create output directory {d}: {exc.strerror or exc}") from exc
    return d


@contextmanager
def atomic_path(path: str | Path) -> Iterator[Path]:
    """Context manager: a temporary path to write, renamed onto ``path`` on success.

    The temporary name keeps the suffix of ``path`` (so writers that infer the format from it,
    like matplotlib, behave the same) and is created with the process' default permissions.

    Raises:
        OutputError: if the directory cannot be created or the file cannot be written/renamed.
    """
    p = Path(path)
    ensure_dir(p.parent)
    if p.is_dir():
        raise OutputError(f"cannot write {p}: it is a directory")
    tmp = p.with_name(f".{p.name}.{uuid.uuid4().hex[:12]}.tmp{p.suffix}")
    try:
        yield tmp
        os.replace(tmp, p)
    except OSError as exc:
        if isinstance(exc, OutputError):
            raise
        raise OutputError(f"cannot write {p}: {exc.strerror or exc}") from exc
    finally:
        tmp.unlink(missing_ok=True)


def save_npz(path: str | Path, arrays: Mapping[str, Any],
             json_fields: Mapping[str, Any] | None = None) -> Path:
    """Write ``arrays`` (and each ``json_fields`` value as JSON text) to ``path``, atomically.

    The file is written at ``path`` exactly (no ``.npz`` appended).

    Raises:
        OutputError: if the file cannot be written.
    """
    p = Path(path)
    data: dict[str, Any] = {k: np.asarray(v) for k, v in arrays.items()}
    data.update({k: np.array(json.dumps(v, default=str)) for k, v in (json_fields or {}).items()})
    with atomic_path(p) as tmp, tmp.open("wb") as fh:
        np.savez_compressed(fh, **data)
    return p


def load_npz(path: str | Path, what: str, arrays: Sequence[str],
             json_fields: Sequence[str] = ()) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """Read a file written by :func:`save_npz`: the named arrays and JSON fields.

    Args:
        path: The file.
        what: What the file should be (``"workspace map"``), for the error messages.
        arrays: Names of the arrays to read.
        json_fields: Names of the JSON fields to read.

    Raises:
        DataError: if the file cannot be read or misses one of the names.
    """
    try:
        with np.load(Path(path), allow_pickle=False) as z:
            missing = [k for k in (*arrays, *json_fields) if k not in z.files]
            if missing:
                raise DataError(f"{path}: not a {what} (missing {missing})")
            out = {k: z[k] for k in arrays}
            js = {k: json.loads(str(z[k])) for k in json_fields}
    except (OSError, ValueError, EOFError, zipfile.BadZipFile) as exc:
        raise DataError(f"{path}: cannot read a {what}: {exc}") from exc
    return out, js


def jsonable(obj: Any) -> Any:
    """Convert numpy arrays/scalars (recursively) to JSON types; non-finite floats to None."""
    if isinstance(obj, Mapping):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return jsonable(obj.tolist())
    if isinstance(obj, (np.floating, float)):
        x = float(obj)
        return x if math.isfinite(x) else None
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, (np.bool_,)):
        return bool(obj)
    if isinstance(obj, Path):
        return str(obj)
    return obj


def write_json(path: str | Path, obj: Any, exact: bool = False) -> Path:
    """Write ``obj`` as indented JSON (atomically: temp file then rename).

    Args:
        path: The file.
        obj: The document; numpy values are converted and non-finite floats become ``null``
            (:func:`jsonable`), unless ``exact``: then ``obj`` must be JSON-ready already and
            ``Infinity``/``NaN`` are kept (model files whose round trip must be exact).

    Raises:
        OutputError: if the file cannot be written.
    """
    p = Path(path)
    text = json.dumps(obj if exact else jsonable(obj), indent=2) + "\n"
    with atomic_path(p) as tmp:
        tmp.write_text(text)
    return p


def read_json(path: str | Path, what: str = "JSON") -> Any:
    """Read a JSON file written by :func:`write_json`.

    Raises:
        DataError: a missing file, or one that is not JSON (named as ``what``).
    """
    p = Path(path)
    if not p.is_file():
        raise DataError(f"{p}: no such {what} file")
    try:
        return json.loads(p.read_text())
    except (OSError, json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise DataError(f"{p}: not a JSON {what} file: {exc}") from exc


#: libyaml's parser with PyYAML's safe resolver and constructor (``yaml.CSafeLoader``), or the
#: pure-Python ``yaml.SafeLoader`` when PyYAML was built without libyaml.
SAFE_LOADER: Any = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


def yaml_load(text: str) -> Any:
    """``yaml.safe_load(text)``, parsed by libyaml when present.

    Raises:
        yaml.YAMLError: as ``yaml.safe_load`` (the message comes from the parser in use).
    """
    return yaml.load(text, Loader=SAFE_LOADER)  # a safe loader (libyaml or PyYAML)


#: libyaml's emitter with PyYAML's safe representer (``yaml.CSafeDumper``), or the pure-Python
#: ``yaml.SafeDumper`` without libyaml.
SAFE_DUMPER: Any = getattr(yaml, "CSafeDumper", yaml.SafeDumper)


def yaml_dump(doc: Any, sort_keys: bool = True) -> str:
    """``yaml.safe_dump(doc, sort_keys=sort_keys)``, emitted by libyaml when present (the same
    text where both were compared: the URDF template parameters)."""
    text: str = yaml.dump(doc, Dumper=SAFE_DUMPER, sort_keys=sort_keys)
    return text
