"""The one shared plotting helper: matplotlib (imported lazily, Agg backend) and an atomic
figure writer. Every figure of the package is drawn through it, beside the result that makes
it. Install the ``plot`` extra: ``pip install tawex-pin[plot]``.
"""

from __future__ import annotations

import functools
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
            route = _agg_route(fig, p)
            if route is None:
                fig.savefig(tmp, dpi=dpi)
            else:
                _save_agg(fig, tmp, dpi, lay_out=route == "lay_out")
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


def _agg_route(fig: Any, path: Path) -> str | None:
    """How :func:`_save_agg` saves ``fig``: ``"lay_out"``, ``"draw"`` or ``None`` (plain
    ``fig.savefig``).

    :func:`_save_agg` takes the route ``savefig`` takes for a PNG on the Agg canvas, minus its
    rendering-disabled draw: only for a PNG (a vector format lays out at 72 dpi), no
    ``savefig.bbox`` ("tight" needs the disabled draw for the bbox), an Agg (or a plain,
    Agg-switched) canvas at device pixel ratio 1. ``"lay_out"``: a constrained engine, no
    subfigures (each lays out its own axes), and rcParams that let the engine be removed for
    the real draw. ``"draw"``: no layout engine (``savefig`` draws once anyway). Anything else
    (e.g. a tight engine) keeps ``fig.savefig``.
    """
    import matplotlib as mpl
    from matplotlib.backend_bases import FigureCanvasBase
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.layout_engine import ConstrainedLayoutEngine

    if not (path.suffix.lower() == ".png"
            and mpl.rcParams["savefig.bbox"] is None
            and type(fig.canvas) in (FigureCanvasAgg, FigureCanvasBase)
            and fig.canvas.device_pixel_ratio == 1):
        return None
    engine = fig.get_layout_engine()
    if engine is None:
        return "draw"
    if isinstance(engine, ConstrainedLayoutEngine) and not fig.subfigs and _no_engine_rc():
        return "lay_out"
    return None


def _save_agg(fig: Any, tmp: Path, dpi: int, lay_out: bool) -> None:
    """Save a PNG with one draw, by the renderer ``savefig`` would make, given the package's
    mathtext parser (:func:`_share_mathtext`); ``lay_out``: lay a constrained-layout figure out
    first, at the saving dpi.

    The renderer is the Agg canvas's at the saving dpi, made here: ``savefig`` sets the same
    dpi, and the canvas gives it the renderer of the same size and dpi (``get_renderer``
    keeps it), cleared before it draws.

    ``savefig`` (``FigureCanvasBase.print_figure``) draws a constrained-layout figure twice:
    first with rendering disabled at the saving dpi, during which ``Figure.draw`` applies every
    axes' aspect and locator and runs the engine, then for real with the engine off. With
    ``lay_out`` this does what that first draw does for the layout, with public API, and saves
    without the engine: the same positions, so the same pixels (every package figure,
    tests/test_plotting.py), in one draw. The first draw's other settings do not enter the
    layout: ``_is_saving`` only keeps animated artists (none here), the device pixel ratio is 1
    already, the facecolor is not laid out. Engine, dpi and canvas are restored afterwards.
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
        if lay_out:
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
        if lay_out:  # (set_layout_engine(None) may put the rcParams' engine in place)
            fig.set_layout_engine(engine)
        fig.set_dpi(old_dpi)
        fig.set_canvas(canvas)


_MATHTEXT: list[Any] = []
"""The one ``MathTextParser("path")`` of :func:`_share_mathtext` (made when first needed)."""

MATHTEXT_CACHE_SIZE = 1024
"""Parses the shared parser keeps (matplotlib's own cache keeps 50, for all parsers at once)."""


def _share_mathtext(renderer: Any) -> None:
    """Give an Agg renderer the package's one mathtext parser instead of its own.

    Each ``RendererAgg`` makes a ``MathTextParser("path")``, whose parse cache is keyed by the
    parser: every figure parsed its math labels (the ``10⁻²`` of a log axis) again with
    pyparsing, ~10 ms each, ~0.2 s of the three study figures. A parse depends only on the
    string, dpi, font properties, antialiasing and hinting (all in the cache key), so the shared
    parser's cached parses are the ones the figure's own parser would make: the same pixels
    (tests/test_plotting.py). Only where the renderer has such a parser.

    The shared parser keeps :data:`MATHTEXT_CACHE_SIZE` parses: matplotlib's cache
    (``MathTextParser._parse_cached``, one ``lru_cache(50)`` for every parser) holds fewer
    than the suite's figures need (92 distinct labels, sizes and dpis in its 31 figures).
    With it, and the figures without a layout engine sharing the parser too, those figures
    parse 92 times instead of 190 (measured: 0.7 instead of 1.6 CPU-s of pyparsing).
    """
    from matplotlib.mathtext import MathTextParser

    own = getattr(renderer, "mathtext_parser", None)
    if type(own) is not MathTextParser or getattr(own, "_output_type", None) != "vector":
        return
    if not _MATHTEXT:
        _MATHTEXT.append(_cached_parser(MathTextParser))
    renderer.mathtext_parser = _MATHTEXT[0]


def _cached_parser(cls: Any) -> Any:
    """A ``cls("path")`` whose ``_parse_cached`` is matplotlib's, with a larger cache of its own.

    The instance attribute shadows the class's ``lru_cache`` method (``parse`` calls
    ``self._parse_cached``); the uncached function is the same, and so is the grammar (the
    class's one ``_parser``). Where the method is not an ``lru_cache`` (another matplotlib),
    the parser keeps its own cache."""
    parser = cls("path")
    uncached = getattr(cls._parse_cached, "__wrapped__", None)
    if uncached is not None:
        parser._parse_cached = functools.lru_cache(MATHTEXT_CACHE_SIZE)(
            functools.partial(uncached, parser))
    return parser
