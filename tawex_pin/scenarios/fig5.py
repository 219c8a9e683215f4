"""The paper's Fig. 5: four workspace maps and the paper's findings checked (Sec. 4.1, Eq. 34).

The cases (``c_a``, ``d_y,5``, ``d_x,6``) are :data:`~tawex_pin.kinematics.workspace.FIG5_CASES`;
the findings are those of the conventions sheet, each ``True``/``False`` or ``None`` when the
grid is too coarse to decide.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from ..exceptions import TawexError
from ..fileio import write_json

__all__ = ["check_plottable", "fig5_findings", "fig5_reproduce"]


def fig5_reproduce(params: Any, out_dir: Path | None, step_deg: float = 1.0,
                   png: str | Path | None = None, method: str = "auto") -> dict[str, Any]:
    """Compute the four Fig. 5 maps and check the paper's findings; with ``out_dir``, write
    ``fig5_[abcd].npz``, ``fig5.json`` and the PNG.

    Everything is computed before the first file is written, and each file is written
    atomically. Without ``out_dir`` nothing is written and matplotlib is not needed.

    Args:
        params: Base parameters (the cases override ``c_a``, ``d_y,5``, ``d_x,6``).
        out_dir: Directory of the NPZ and JSON files (None: write nothing).
        step_deg: Grid step [deg].
        png: The figure (default ``out_dir/fig5.png``).
        method: Closure method (``auto``, ``closed_form``, ``newton``; see
            :func:`~tawex_pin.kinematics.closure.solve_closure_grid`).
    """
    from ..kinematics.workspace import FIG5_CASES, fig5_maps

    maps = fig5_maps(params, step_deg, method=method)
    summary = {k: {"overrides": FIG5_CASES[k], **m.summary()} for k, m in maps.items()}
    doc: dict[str, Any] = {"step_deg": step_deg, "cases": summary,
                           "findings": fig5_findings(summary), "png": None}
    if out_dir is None:
        return doc
    from ..kinematics.workspace_plots import plot_fig5

    check_plottable(maps["a"], step_deg)
    doc["png"] = str(plot_fig5(maps, Path(png) if png is not None else out_dir / "fig5.png",
                               base=getattr(params, "name", None)))
    for k, m in maps.items():
        m.save_npz(out_dir / f"fig5_{k}.npz")
    write_json(out_dir / "fig5.json", doc)
    return doc


def check_plottable(m: Any, step_deg: float) -> None:
    """A contour map needs at least two grid points along each axis."""
    if min(m.rud.size, m.fe.size) < 2:
        raise TawexError(f"--step {step_deg:g} deg gives a {m.fe.size} x {m.rud.size} grid: "
                         "too coarse to plot (use a step of at most 75 deg)")


def fig5_findings(summary: dict[str, dict[str, Any]]) -> dict[str, bool | None]:
    """The paper's Fig. 5 conclusions (conventions) checked on the summaries.

    A finding whose numbers are missing (a grid too coarse to have points inside the
    envelope, or no poor region at all) is ``None``: neither confirmed nor refuted.
    """
    a, b, c, d = (summary[k] for k in "abcd")

    def known(*xs: Any) -> bool:
        return all(x is not None for x in xs)

    fa, ka = a["fraction_gamma_below_0.5_in_envelope"], a["min_kappa1_in_envelope"]
    rc, rd = c["poor_region_min_envelope_radius"], d["poor_region_min_envelope_radius"]

    def satisfying(s: dict[str, Any]) -> bool | None:
        f = s["fraction_poor_in_envelope"]
        return bool(f < 0.01) if f is not None else None

    return {
        "a_poor_region_reaches_into_envelope":
            bool(fa > 0.01 and ka < 0.25) if known(fa, ka) else None,
        "b_satisfying_in_envelope": satisfying(b),
        "c_satisfying_in_envelope": satisfying(c),
        "d_satisfying_in_envelope": satisfying(d),
        # no poor region at all counts as infinitely far from the envelope
        "d_poor_region_closer_to_envelope_than_c":
            None if rc is None and rd is None else
            bool((math.inf if rd is None else rd) < (math.inf if rc is None else rc)),
    }
