"""Workspace-map benchmark (placeholder until the closed-form closure of issue 11 lands).

Times today's :func:`~tawex_pin.kinematics.workspace.workspace_map` (continuation closure,
Fig. 5 case (b)) per grid point against one ``pin.framesForwardKinematics`` call on the same
model in the same run, at 1 and 2.5 degrees. The population map has no implementation yet and
is reported as missing.
"""

from __future__ import annotations

import statistics
import time
from typing import Any

import numpy as np

from .common import figure, median_us

__all__ = ["run"]


def run(quick: bool = False) -> dict[str, Any]:
    """Run the map benchmark (``quick``: one repeat of each map, instead of five)."""
    import pinocchio as pin

    from ..description.params import load_preset
    from ..kinematics.workspace import FIG5_CASES, workspace_map
    from ..model import build_model

    params = load_preset("paper").with_overrides(FIG5_CASES["b"])
    m = build_model(params)
    q = m.q_from(np.radians([10.0, 20.0]), np.zeros(6))
    data = m.model.createData()
    workspace_map(params, 5.0)  # warm-up
    figs = []
    goals = {1.0: "ratio <= 8", 2.5: "ratio <= 10"}
    for step in (1.0, 2.5):
        times, fks, n = [], [], 1
        for _ in range(1 if quick else 5):  # FK batch and map in turns (same load)
            fks.append(median_us(lambda: pin.framesForwardKinematics(m.model, data, q), 2000,
                                 1))
            t0 = time.perf_counter()
            wm = workspace_map(params, step)
            times.append(time.perf_counter() - t0)
            n = wm.valid.size
        per_point = statistics.median(times) / n * 1e6
        figs.append(figure(f"workspace map {step:g} deg ({n} points), per point", per_point,
                           "us", "one framesForwardKinematics", statistics.median(fks),
                           goals[step]))
    return {"figures": figs, "details": {"population_map": "not available on this branch"}}
