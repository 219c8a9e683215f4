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
    """``(FE, RUD)`` [rad] along the population's circumduction envelope (Sec. 4.1)."""
    s = np.linspace(0, 2 * math.pi, 361)
    fe = math.radians(65.0) * np.sin(s)
    rud = np.where(np.cos(s) >= 0, math.radians(25.0), math.radians(40.0)) * np.cos(s)
    return rud, fe


def _draw(ax: Any, m: WorkspaceMap, title: str) -> Any:
    RUD, FE = np.meshgrid(m.rud, m.fe)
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
    ax.set_title(title, fontsize=10)
    ax.set_xlabel("RUD $\\theta_{a,1}$ (rad)")
    ax.set_ylabel("FE $\\theta_{a,2}$ (rad)")
    return mesh


def plot_workspace(m: WorkspaceMap, path: str | Path, title: str | None = None) -> Path:
    """One map: ``γ`` colour, ``γ = 0.5`` solid, ``|κ_1| < 0.25`` dashed/hatched, envelope red."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(5, 6), constrained_layout=True)
    mesh = _draw(ax, m, title or m.label)
    fig.colorbar(mesh, ax=ax, label="$\\gamma = |\\kappa_1|/|\\kappa_2|$")
    return save_figure(fig, path, dpi=120)


def plot_fig5(maps: Mapping[str, WorkspaceMap], path: str | Path) -> Path:
    """Fig. 5: the four cases side by side in one PNG."""
    plt = pyplot()
    fig, axes = plt.subplots(1, len(maps), figsize=(4.2 * len(maps), 6), sharey=True,
                             constrained_layout=True)
    axes = np.atleast_1d(axes)
    mesh = None
    for ax, (key, m) in zip(axes, maps.items(), strict=False):
        mesh = _draw(ax, m, FIG5_TITLES.get(key, key))
    fig.colorbar(mesh, ax=list(axes), label="$\\gamma$", shrink=0.8)
    fig.suptitle("Fig. 5: $\\gamma$ of $J_{\\epsilon,u}$ (solid: $\\gamma$=0.5, dashed/hatched: "
                 "$|\\kappa_1|$<0.25, red dots: circumduction envelope)", fontsize=10)
    return save_figure(fig, path, dpi=110)
