"""The paper's Sec. 6.2 simulation runs as named scenarios.

``SCENARIOS`` maps a name to ``fn(model, duration=..., rate=..., out_dir=None, **kw) -> dict``
(a JSON-ready summary; with ``out_dir`` the run's NPZ/CSV/PNG/JSON are written there). The
dynamics runs (``passive``, ``tracking``) live in :mod:`.dynamics_runs`; the control runs
(``augmentation``, ``tremor``) in :mod:`.control_runs`.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from . import dynamics_runs

__all__ = ["SCENARIOS"]

SCENARIOS: dict[str, Callable[..., dict[str, Any]]] = {
    "passive": dynamics_runs.passive,
    "tracking": dynamics_runs.tracking,
}

try:
    from . import control_runs
except ModuleNotFoundError as exc:  # only while control_runs.py does not exist yet
    if exc.name != f"{__name__}.control_runs":
        raise
else:
    _extra = getattr(control_runs, "SCENARIOS", None)
    if isinstance(_extra, dict):
        SCENARIOS.update(_extra)
    else:
        for _name in ("augmentation", "tremor"):
            if callable(getattr(control_runs, _name, None)):
                SCENARIOS[_name] = getattr(control_runs, _name)
