"""``tawex bench``: every benchmark of the package in one process (issue 11, item 5).

Each area is one module with ``run(quick: bool) -> dict`` returning
``{"figures": [figure, ...], "details": {...}}`` (see :func:`.common.figure`); :data:`AREAS`
is the explicit list that ``tawex bench`` runs, in order. A new area adds its module and one
entry here.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from typing import Any

from ..exceptions import ParameterError
from . import control, design, dynamics, identification, kinematics
from .common import figure, format_figure

__all__ = ["AREAS", "figure", "format_figure", "run_all"]

#: ``(name, run)`` of every benchmark area, in the order they run.
AREAS: tuple[tuple[str, Callable[[bool], dict[str, Any]]], ...] = (
    ("kinematics", kinematics.run),
    ("dynamics", dynamics.run),
    ("control", control.run),
    ("identification", identification.run),
    ("design", design.run),
)


def run_all(quick: bool = False, areas: Sequence[str] | None = None,
            echo: Callable[[str], None] | None = None) -> dict[str, Any]:
    """Run the benchmark areas in this process.

    Args:
        quick: Short runs that prove the benchmark works (figures are not meaningful).
        areas: Names from :data:`AREAS` to run (default all).
        echo: Called with each area's text lines as soon as it finishes (e.g. ``print``).

    Returns:
        ``{"quick": bool, "areas": {name: {"figures": [...], "details": {...},
        "seconds": float}}}``.

    Raises:
        ParameterError: for an unknown area name (before anything runs).
    """
    names = [a for a, _ in AREAS]
    chosen = names if areas is None else list(areas)
    bad = [a for a in chosen if a not in names]
    if bad:
        raise ParameterError("area", f"unknown benchmark area {bad[0]!r} (areas: "
                             f"{', '.join(names)})")
    out: dict[str, Any] = {"quick": bool(quick), "areas": {}}
    for name, fn in AREAS:
        if name not in chosen:
            continue
        t0 = time.perf_counter()
        res = fn(quick)
        res["seconds"] = time.perf_counter() - t0
        out["areas"][name] = res
        if echo is not None:
            for line in format_area(name, res):
                echo(line)
    return out


def format_area(name: str, res: dict[str, Any]) -> list[str]:
    """Text lines of one area: a header, then one line per figure."""
    return [f"{name} ({res.get('seconds', 0.0):.1f} s)"] + [format_figure(f)
                                                          for f in res["figures"]]
