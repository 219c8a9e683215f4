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
        _drop_placeholder_engine(fig)
        with atomic_path(p) as tmp:
            fig.savefig(tmp, dpi=dpi)
    finally:
        pyplot().close(fig)
    return p


def _drop_placeholder_engine(fig: Any) -> None:
    """Remove the placeholder layout engine ``fig.tight_layout()`` leaves behind.

    ``savefig`` draws a figure that has a layout engine twice: once with rendering disabled so
    the engine can lay it out at the saving dpi, then for real. The placeholder lays nothing
    out (``tight_layout`` has already set the subplot parameters), so its first draw only costs
    time (~40 % of such a figure's save). Without it the same picture is drawn once (pixel for
    pixel, tests/test_plotting.py). Only when the rcParams would not put another engine in its
    place (``figure.autolayout``, ``figure.constrained_layout.use``)."""
    import matplotlib as mpl
    from matplotlib.layout_engine import PlaceHolderLayoutEngine

    if (isinstance(fig.get_layout_engine(), PlaceHolderLayoutEngine)
            and not mpl.rcParams["figure.autolayout"]
            and not mpl.rcParams["figure.constrained_layout.use"]):
        fig.set_layout_engine(None)


