"""The paper's runs as named scenarios, Fig. 5 and ``tawex reproduce``.

``SCENARIOS`` maps a name to ``fn(model, duration=..., rate=..., out_dir=None, **kw) -> dict``
(a JSON-ready summary; with ``out_dir`` the run's NPZ/CSV/PNG/JSON are written there). The
dynamics runs (``passive``, ``tracking``) live in :mod:`.dynamics_runs`; the control runs
(``augmentation``, ``tremor``) in :mod:`.control_runs`; Fig. 5 in :mod:`.fig5`; the explicit
list of ``reproduce`` steps in :mod:`.reproduce`.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from . import control_runs, dynamics_runs

__all__ = ["SCENARIOS"]

SCENARIOS: dict[str, Callable[..., dict[str, Any]]] = {
    "passive": dynamics_runs.passive,
    "tracking": dynamics_runs.tracking,
    "augmentation": control_runs.augmentation,
    "tremor": control_runs.tremor,
}
