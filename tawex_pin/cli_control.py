"""Control step of ``tawex reproduce``: the Fig. 12 and Fig. 13 simulations (paper Sec. 6.2).

The ``tawex simulate augmentation|tremor [--json]`` commands go through
:data:`tawex_pin.scenarios.SCENARIOS`; this module only adds the two runs to ``reproduce``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

__all__ = ["reproduce"]


def _compact(summary: dict[str, Any], keys: tuple[str, ...]) -> dict[str, Any]:
    return {
        "controllers": {name: {k: v.get(k) for k in keys}
                        for name, v in summary["controllers"].items()},
        "findings": summary.get("findings", {}),
        "files": summary.get("files", {}),
        "duration_s": summary.get("duration_s"),
    }


def reproduce(out_dir: Path, quick: bool) -> dict[str, Any]:
    """Run the augmentation (Fig. 12) and tremor (Fig. 13) scenarios into ``out_dir``.

    Args:
        out_dir: Results directory (``fig12.*`` and ``fig13.*`` are written there).
        quick: Shorter runs (10 s and 11 s instead of 30 s and 20 s).

    Returns:
        Per scenario, per controller the headline numbers (tracking RMSE; tremor reduction and
        peak torque), the findings and the files written.
    """
    from .scenarios.control_runs import augmentation, tremor

    out = Path(out_dir)
    aug = augmentation(quick=quick, out_dir=out)
    trem = tremor(quick=quick, out_dir=out)
    return {
        "augmentation": _compact(aug, ("tracking_rmse_rad", "final_error_rad",
                                       "peak_torque_nm", "time_saturated_s")),
        "tremor": _compact(trem, ("tremor_rms_reduction_percent", "switch_on_reduction_percent",
                                  "peak_torque_nm", "rms_torque_nm", "time_saturated_s")),
    }
