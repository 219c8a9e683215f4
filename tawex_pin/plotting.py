"""The one shared plotting helper: matplotlib (imported lazily, Agg backend) and an atomic
figure writer. Every figure of the package is drawn through it, beside the result that makes
it. Install the ``plot`` extra: ``pip install tawex-pin[plot]``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from .exceptions import DependencyError
from .fileio import atomic_path

__all__ = ["pyplot", "save_figure"]


def pyplot() -> Any:
    """``matplotlib.pyplot`` with the non-interactive Agg backend.

    Raises:
        DependencyError: matplotlib is not installed.
    """
    try:
        import matplotlib
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise DependencyError(
            "plots need matplotlib: pip install 'tawex-pin[plot]'") from exc
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_figure(fig: Any, path: str | Path, dpi: int = 110) -> Path:
    """Write a matplotlib figure atomically (temp file, then rename) and close it.

    Raises:
        OutputError: if the file cannot be written.
    """
    p = Path(path)
    try:
        with atomic_path(p) as tmp:
            fig.savefig(tmp, dpi=dpi)
    finally:
        pyplot().close(fig)
    return p


