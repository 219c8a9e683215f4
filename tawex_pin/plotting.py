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
            if _lays_out_first(fig, p):
                _save_laid_out(fig, tmp, dpi)
            else:
                fig.savefig(tmp, dpi=dpi)
    finally:
        pyplot().close(fig)
    return p


def _savefig_reference(fig: Any, path: str | Path, dpi: int = 110) -> Path:
    """The plain route ``save_figure`` replaces: ``fig.savefig`` (a figure with a layout engine
    is drawn twice). Kept as the reference the one-draw route is checked against, pixel for
    pixel (tests/test_plotting.py)."""
    p = Path(path)
    try:
        fig.savefig(p, dpi=dpi)
    finally:
        pyplot().close(fig)
    return p


def _no_engine_rc() -> bool:
    """True when ``fig.set_layout_engine(None)`` really leaves a figure without an engine
    (the rcParams would otherwise put a tight or constrained one in its place)."""
    import matplotlib as mpl

    return (not mpl.rcParams["figure.autolayout"]
            and not mpl.rcParams["figure.constrained_layout.use"])


def _drop_placeholder_engine(fig: Any) -> None:
    """Remove the placeholder layout engine ``fig.tight_layout()`` leaves behind.

    ``savefig`` draws a figure that has a layout engine twice: once with rendering disabled so
    the engine can lay it out at the saving dpi, then for real. The placeholder lays nothing
    out (``tight_layout`` has already set the subplot parameters), so its first draw only costs
    time (~40 % of such a figure's save). Without it the same picture is drawn once (pixel for
    pixel, tests/test_plotting.py). Only when the rcParams would not put another engine in its
    place (``figure.autolayout``, ``figure.constrained_layout.use``)."""
    from matplotlib.layout_engine import PlaceHolderLayoutEngine

    if isinstance(fig.get_layout_engine(), PlaceHolderLayoutEngine) and _no_engine_rc():
        fig.set_layout_engine(None)


def _lays_out_first(fig: Any, path: Path) -> bool:
    """Whether ``fig`` takes the one-draw constrained-layout route of :func:`_save_laid_out`.

    Only where that route is the one ``savefig`` takes minus its rendering-disabled draw: a
    PNG (a vector format lays out at 72 dpi), a constrained engine, no ``savefig.bbox``
    ("tight" needs the disabled draw for the bbox), no subfigures (each lays out its own
    axes), an Agg (or a plain, Agg-switched) canvas at device pixel ratio 1, and rcParams
    that let the engine be removed for the real draw. Anything else keeps ``fig.savefig``.
    """
    import matplotlib as mpl
    from matplotlib.backend_bases import FigureCanvasBase
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.layout_engine import ConstrainedLayoutEngine

    return (path.suffix.lower() == ".png"
            and isinstance(fig.get_layout_engine(), ConstrainedLayoutEngine)
            and mpl.rcParams["savefig.bbox"] is None
            and not fig.subfigs
            and type(fig.canvas) in (FigureCanvasAgg, FigureCanvasBase)
            and fig.canvas.device_pixel_ratio == 1
            and _no_engine_rc())


def _save_laid_out(fig: Any, tmp: Path, dpi: int) -> None:
    """Lay a constrained-layout figure out once at the saving dpi, then save it with one draw.

    ``savefig`` (``FigureCanvasBase.print_figure``) draws such a figure twice: first with
    rendering disabled at the saving dpi, during which ``Figure.draw`` applies every axes'
    aspect and locator and runs the engine, then for real with the engine off. This does what
    that first draw does for the layout, with public API, and saves without the engine: the
    same positions, so the same pixels (every package figure, tests/test_plotting.py), in
    one draw. The first draw's other settings do not enter the layout: ``_is_saving`` only
    keeps animated artists (none here), the device pixel ratio is 1 already, the facecolor is
    not laid out. Engine, dpi and canvas are restored afterwards.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    engine, canvas = fig.get_layout_engine(), fig.canvas
    old_dpi = fig.get_dpi()
    if not isinstance(canvas, FigureCanvasAgg):
        # savefig would switch to Agg for the PNG; lay out with the renderer it will use
        FigureCanvasAgg(fig)
    fig.set_dpi(dpi)
    try:
        renderer = fig.canvas.get_renderer()
        _share_mathtext(renderer)
        for ax in fig.axes:  # as Figure.draw does before its engine runs
            for a in (ax, *ax.get_children()):
                if hasattr(a, "apply_aspect"):
                    locator = a.get_axes_locator()
                    a.apply_aspect(locator(a, renderer) if locator else None)
        if fig.axes:
            try:
                engine.execute(fig)
            except ValueError:  # Figure.draw ignores a layout that cannot be made, too
                pass
        fig.set_layout_engine(None)
        fig.savefig(tmp, dpi=dpi)
    finally:
        fig.set_layout_engine(engine)
        fig.set_dpi(old_dpi)
        fig.set_canvas(canvas)


_MATHTEXT: list[Any] = []
"""The one ``MathTextParser("path")`` of :func:`_share_mathtext` (made when first needed)."""


def _share_mathtext(renderer: Any) -> None:
    """Give an Agg renderer the package's one mathtext parser instead of its own.

    Each ``RendererAgg`` makes a ``MathTextParser("path")``, whose parse cache is keyed by the
    parser: every figure parsed its math labels (the ``10⁻²`` of a log axis) again with
    pyparsing, ~10 ms each, ~0.2 s of the three study figures. A parse depends only on the
    string, dpi, font properties, antialiasing and hinting (all in the cache key), so the shared
    parser's cached parses are the ones the figure's own parser would make: the same pixels
    (tests/test_plotting.py). Only where the renderer has such a parser."""
    from matplotlib.mathtext import MathTextParser

    own = getattr(renderer, "mathtext_parser", None)
    if type(own) is not MathTextParser or getattr(own, "_output_type", None) != "vector":
        return
    if not _MATHTEXT:
        _MATHTEXT.append(MathTextParser("path"))
    renderer.mathtext_parser = _MATHTEXT[0]
