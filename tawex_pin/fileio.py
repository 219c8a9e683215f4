"""Atomic file output: every file the package writes appears whole or not at all.

:func:`atomic_path` yields a temporary path beside the target (same directory, so the final
``os.replace`` is atomic on POSIX and Windows); the body writes it, and only a body that
finishes moves it onto the target. On any error the temporary file is removed, and file-system
errors become :class:`~tawex_pin.exceptions.OutputError` naming the target.
"""

from __future__ import annotations

import os
import uuid
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from .exceptions import OutputError

__all__ = ["atomic_path", "ensure_dir"]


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
