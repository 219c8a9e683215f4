"""The shared figure writer: a ``tight_layout`` figure is saved with one draw, to the pixels
``fig.savefig`` gives (it draws such a figure twice)."""

from __future__ import annotations

import numpy as np
import pytest

from tawex_pin.plotting import pyplot, save_figure

mpl_image = pytest.importorskip("matplotlib.image")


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
    from matplotlib.figure import Figure

    ref = _tight_figure()
    ref.savefig(tmp_path / "ref.png", dpi=110)
    pyplot().close(ref)
    draws = []
    real = Figure.draw

    def counted(self, renderer):
        draws.append(1)
        return real(self, renderer)

    monkeypatch.setattr(Figure, "draw", counted)
    save_figure(_tight_figure(), tmp_path / "new.png")
    assert len(draws) == 1  # fig.savefig: 2
    a, b = mpl_image.imread(tmp_path / "ref.png"), mpl_image.imread(tmp_path / "new.png")
    assert a.shape == b.shape and np.array_equal(a, b)


def test_constrained_and_plain_figures_keep_their_route(tmp_path):
    """Constrained layout still runs at the saving dpi (the first draw is its layout); a
    figure without an engine is untouched."""
    plt = pyplot()
    for kw in ({"constrained_layout": True}, {}):
        figs = []
        for _ in range(2):
            fig, ax = plt.subplots(1, 2, figsize=(8, 3.5), **kw)
            im = ax[0].imshow(np.arange(171 * 76.0).reshape(171, 76), aspect="auto")
            fig.colorbar(im, ax=ax[0], label="gamma")
            ax[1].plot([0, 1], [1, 0])
            ax[1].set_title(r"$\kappa_1$")
            figs.append(fig)
        figs[0].savefig(tmp_path / "ref.png", dpi=110)
        pyplot().close(figs[0])
        save_figure(figs[1], tmp_path / "new.png")
        assert np.array_equal(mpl_image.imread(tmp_path / "ref.png"),
                              mpl_image.imread(tmp_path / "new.png"))
