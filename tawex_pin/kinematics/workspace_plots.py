"""Figures of workspace maps (paper Fig. 5), drawn from saved :class:`WorkspaceMap` results on
the shared plotting helper (:mod:`tawex_pin.plotting`; matplotlib imported lazily)."""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from ..plotting import pyplot, save_figure
from .workspace import GAMMA_POOR, KAPPA1_POOR, WorkspaceMap

__all__ = ["envelope_curve", "plot_fig5", "plot_workspace"]


FIG5_TITLES = {
    "a": "(a) RUD-FE, $d_{y,5}$=0, $d_{x,6}$=0",
    "b": "(b) RUD-FE, $d_{y,5}$=30 mm, $d_{x,6}$=10 mm",
    "c": "(c) FE-RUD, $d_{y,5}$=0, $d_{x,6}$=0",
    "d": "(d) FE-RUD, $d_{y,5}$=30 mm, $d_{x,6}$=10 mm",
}


def envelope_curve() -> tuple[np.ndarray, np.ndarray]:
    """The circumduction envelope of Sec. 4.1 [deg]: ``(RUD, FE)``."""
    s = np.linspace(0, 2 * math.pi, 361)
    fe = 65.0 * np.sin(s)
    rud = np.where(np.cos(s) >= 0, 25.0, 40.0) * np.cos(s)
    return rud, fe


def _legend_handles(m: WorkspaceMap) -> list[Any]:
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    h = [Line2D([], [], color="k", lw=1.5, label=f"$\\gamma$ = {GAMMA_POOR:g}"),
         Patch(facecolor="none", edgecolor="k", hatch="////", linestyle="--",
               label=f"$|\\kappa_1|$ < {KAPPA1_POOR:g} (dashed edge)"),
         Line2D([], [], color="r", ls=":", lw=2.0, label="circumduction envelope")]
    if np.any(~m.valid):
        h.append(Line2D([], [], color="0.5", marker="x", ls="", markersize=5,
                        label="no closure"))
    return h


def _draw(ax: Any, m: WorkspaceMap, title: str) -> Any:
    """One map in degrees (the CLI's unit): ``γ`` colour, the two thresholds, the envelope."""
    RUD, FE = np.meshgrid(np.degrees(m.rud), np.degrees(m.fe))
    mesh = ax.pcolormesh(RUD, FE, m.gamma, vmin=0.0, vmax=1.0, cmap="viridis", shading="auto")
    ax.contour(RUD, FE, np.nan_to_num(m.gamma, nan=0.0), levels=[GAMMA_POOR], colors="k",
               linewidths=1.5, linestyles="solid")
    ax.contour(RUD, FE, np.nan_to_num(m.kappa1, nan=0.0), levels=[KAPPA1_POOR], colors="k",
               linewidths=1.2, linestyles="dashed")
    ax.contourf(RUD, FE, np.nan_to_num(m.kappa1, nan=0.0), levels=[-1.0, KAPPA1_POOR],
                colors="none", hatches=["////"])
    er, ef = envelope_curve()
    ax.plot(er, ef, "r:", linewidth=2.0)
    if np.any(~m.valid):
        ax.plot(RUD[~m.valid], FE[~m.valid], "x", color="0.5", markersize=2)
    ax.set_title(title, fontsize=9)
    ax.set_xlabel("RUD $\\theta_{a,1}$ [deg] (radial > 0)")
    ax.set_ylabel("FE $\\theta_{a,2}$ [deg] (extension > 0)")
    return mesh


def plot_workspace(m: WorkspaceMap, path: str | Path, title: str | None = None) -> Path:
    """One map: ``γ`` colour, ``γ = 0.5`` solid, ``|κ_1| < 0.25`` dashed/hatched, envelope red;
    axes in degrees, a legend for every line and marker, the parameters in the title."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(5.6, 7.0), constrained_layout=True)
    step = float(np.degrees(m.rud[1] - m.rud[0])) if m.rud.size > 1 else float("nan")
    mesh = _draw(ax, m, title or f"{m.label} (grid {step:g} deg)")
    fig.colorbar(mesh, ax=ax, label="$\\gamma = |\\kappa_1|/|\\kappa_2|$ of $J_{\\epsilon,u}$ "
                                    "(Eq. 34)")
    ax.legend(handles=_legend_handles(m), loc="upper center", bbox_to_anchor=(0.5, -0.09),
              ncol=2, fontsize=8, frameon=False)
    return save_figure(fig, path, dpi=120)


def plot_fig5(maps: Mapping[str, WorkspaceMap], path: str | Path, base: str | None = None
              ) -> Path:
    """Fig. 5: the four cases side by side in one PNG (``base``: the preset they start from,
    shown in the title)."""
    plt = pyplot()
    fig, axes = plt.subplots(1, len(maps), figsize=(4.2 * len(maps), 6.6), sharey=True,
                             constrained_layout=True)
    axes = np.atleast_1d(axes)
    mesh = None
    for ax, (key, m) in zip(axes, maps.items(), strict=False):
        mesh = _draw(ax, m, FIG5_TITLES.get(key, key))
    fig.colorbar(mesh, ax=list(axes), label="$\\gamma = |\\kappa_1|/|\\kappa_2|$ (Eq. 34)",
                 shrink=0.8)
    first = next(iter(maps.values()))
    step = float(np.degrees(first.rud[1] - first.rud[0])) if first.rud.size > 1 else math.nan
    fig.suptitle("Fig. 5: $\\gamma$ of $J_{\\epsilon,u}$ over the examined workspace"
                 + (f" (base parameters {base}" if base else " (") + f", grid {step:g} deg)",
                 fontsize=10)
    fig.legend(handles=_legend_handles(first), loc="outside lower center", ncol=4,
               fontsize=9, frameon=False)
    return save_figure(fig, path, dpi=110)
