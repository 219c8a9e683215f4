"""The shared figure writer: a ``tight_layout`` or constrained-layout figure is saved with one
draw, to the pixels ``fig.savefig`` gives (it draws such a figure twice)."""

from __future__ import annotations

import numpy as np
import pytest

from tawex_pin.plotting import _savefig_reference, pyplot, save_figure

mpl_image = pytest.importorskip("matplotlib.image")


def _count_draws(monkeypatch) -> list[int]:
    """A list that grows by one at every ``Figure.draw`` from here on (the test's monkeypatch
    undoes the wrapper)."""
    from matplotlib.figure import Figure

    draws: list[int] = []
    real = Figure.draw

    def counted(self, renderer):
        draws.append(1)
        return real(self, renderer)

    monkeypatch.setattr(Figure, "draw", counted)
    return draws


def _tight_figure():
    plt = pyplot()
    fig, axes = plt.subplots(2, 2, figsize=(9, 6), sharex=True)
    t = np.linspace(0.0, 4.0, 800)
    for k, ax in enumerate(axes.flat):
        ax.plot(t, np.sin((k + 1) * t), label=r"$\theta_{y}$")
        ax.plot(t, np.cos(t) * 0.5, "--", label=r"$\dot\theta_a$ [rad/s]")
        ax.set_ylabel(r"$u_a$ [N m]")
        ax.set_title(f"panel {k} ($c_a$ = 0.37)")
        ax.legend(loc="best", fontsize=8)
        ax.grid(True, alpha=0.3)
    axes[1, 1].twinx().plot(t, t**2, color="k")
    fig.suptitle("tremor suppression, 2 kHz")
    fig.tight_layout()
    return fig


def test_a_tight_layout_figure_is_drawn_once_to_the_same_pixels(tmp_path, monkeypatch):
    ref = _tight_figure()
    ref.savefig(tmp_path / "ref.png", dpi=110)
    pyplot().close(ref)
    draws = _count_draws(monkeypatch)
    save_figure(_tight_figure(), tmp_path / "new.png")
    assert len(draws) == 1  # fig.savefig: 2
    a, b = mpl_image.imread(tmp_path / "ref.png"), mpl_image.imread(tmp_path / "new.png")
    assert a.shape == b.shape and np.array_equal(a, b)


def test_a_figure_without_an_engine_keeps_its_pixels(tmp_path):
    """A figure without a layout engine is saved as ``fig.savefig`` saves it (the
    constrained-layout route has its own test below, against the two-draw route)."""
    plt = pyplot()
    figs = []
    for _ in range(2):
        fig, ax = plt.subplots(1, 2, figsize=(8, 3.5))
        im = ax[0].imshow(np.arange(171 * 76.0).reshape(171, 76), aspect="auto")
        fig.colorbar(im, ax=ax[0], label="gamma")
        ax[1].plot([0, 1], [1, 0])
        ax[1].set_title(r"$\kappa_1$")
        figs.append(fig)
    assert figs[1].get_layout_engine() is None
    figs[0].savefig(tmp_path / "ref.png", dpi=110)
    pyplot().close(figs[0])
    save_figure(figs[1], tmp_path / "new.png")
    assert np.array_equal(mpl_image.imread(tmp_path / "ref.png"),
                          mpl_image.imread(tmp_path / "new.png"))


def _constrained_figure(plain_canvas: bool):
    """Colorbar, suptitle, a figure legend outside lower center, shared axes, mathtext: what
    the package's constrained figures (Fig. 5, the study's, the Pareto plot) are made of."""
    from matplotlib.figure import Figure

    kw = {"figsize": (10, 5), "layout": "constrained"}
    fig = Figure(**kw) if plain_canvas else pyplot().figure(**kw)
    axes = fig.subplots(1, 3, sharey=True)
    x = np.linspace(-40.0, 40.0, 61)
    g = np.hypot(*np.meshgrid(x, x)) / 60.0
    for k, ax in enumerate(axes):
        mesh = ax.pcolormesh(x, x, g * (k + 1) / 3, vmin=0.0, vmax=1.0, shading="auto")
        ax.contour(x, x, g, levels=[0.5], colors="k")
        ax.plot(x, 0.5 * x, "r:", label="envelope")
        ax.set_title(f"case {k}: $\\kappa_1$ < 0.25", fontsize=9)
        ax.set_xlabel("RUD $\\theta_{a,1}$ [deg]")
    axes[0].set_ylabel("FE $\\theta_{a,2}$ [deg]")
    fig.colorbar(mesh, ax=list(axes), label="$\\gamma$ (Eq. 34)", shrink=0.8)
    fig.suptitle("Fig. 5-like: $\\gamma$ over the workspace", fontsize=10)
    fig.legend(*axes[0].get_legend_handles_labels(), loc="outside lower center", ncol=4)
    return fig


@pytest.mark.parametrize("plain_canvas", [False, True], ids=["pyplot", "Figure"])
def test_a_constrained_figure_is_laid_out_once_and_drawn_once(tmp_path, monkeypatch,
                                                              plain_canvas):
    """The old route (``fig.savefig``: a rendering-disabled draw that runs the engine, then the
    real one) and the one-draw route give the same decoded pixels; the figure keeps its
    engine, dpi and (outside pyplot) canvas."""
    _savefig_reference(_constrained_figure(plain_canvas), tmp_path / "ref.png", dpi=120)
    draws = _count_draws(monkeypatch)
    fig = _constrained_figure(plain_canvas)
    engine, canvas, dpi = fig.get_layout_engine(), fig.canvas, fig.get_dpi()
    save_figure(fig, tmp_path / "new.png", dpi=120)
    assert len(draws) == 1  # fig.savefig: 2
    assert fig.get_layout_engine() is engine and fig.get_dpi() == dpi
    assert fig.canvas is canvas or not plain_canvas  # pyplot.close gives a closed one a new one
    a, b = mpl_image.imread(tmp_path / "ref.png"), mpl_image.imread(tmp_path / "new.png")
    assert a.shape == b.shape and np.array_equal(a, b)


def _log_figure(layout: str | None = "constrained", size: tuple[float, float] = (9, 6)):
    """Two log axes with minor ticks: their labels are mathtext (the study's Fig. 7, 9). At
    ``size`` (5, 4) the labels are the same (the same parses: cheaper to draw)."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=size, layout=layout)
    axes = fig.subplots(2, 1, sharex=True)
    idx = np.arange(1, 8)
    for k, ax in enumerate(axes):
        ax.semilogy(idx, 10.0 ** (-(k + 2) + 0.3 * np.sin(idx)), "o", mfc="none", label="noisy")
        ax.grid(True, which="both", alpha=0.3)
        ax.set_ylabel("RMSE of $\\dot d_w$ [cm/s]")
    axes[0].legend(loc="center left", bbox_to_anchor=(1.0, 0.5), fontsize=8)
    return fig


def test_math_labels_are_parsed_once_for_all_figures_to_the_same_pixels(tmp_path, monkeypatch):
    """save_figure gives each figure's renderer the package's one mathtext parser: a second
    figure with the same labels parses none of them again, with a layout engine or without
    one (the two routes of save_figure), and each has the pixels of the plain route (a
    renderer's own parser)."""
    from matplotlib import _mathtext

    _savefig_reference(_log_figure(), tmp_path / "ref.png", dpi=120)
    _savefig_reference(_log_figure(None, (5, 4)), tmp_path / "ref_plain.png", dpi=120)
    save_figure(_log_figure(), tmp_path / "a.png", dpi=120)
    parses = []
    real = _mathtext.Parser.parse

    def counted(self, *args, **kwargs):
        parses.append(args[0])
        return real(self, *args, **kwargs)

    monkeypatch.setattr(_mathtext.Parser, "parse", counted)
    save_figure(_log_figure(), tmp_path / "b.png", dpi=120)
    save_figure(_log_figure(None, (5, 4)), tmp_path / "c.png", dpi=120)
    assert parses == [], parses
    ref = mpl_image.imread(tmp_path / "ref.png")
    for name in ("a.png", "b.png"):
        assert np.array_equal(ref, mpl_image.imread(tmp_path / name)), name
    assert np.array_equal(mpl_image.imread(tmp_path / "ref_plain.png"),
                          mpl_image.imread(tmp_path / "c.png"))
