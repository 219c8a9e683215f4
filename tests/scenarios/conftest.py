"""Fixtures shared by the scenario tests (each run once per session)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from tawex_pin.scenarios.control_runs import tremor


@pytest.fixture(scope="session")
def tremor_runs() -> dict[Any, Any]:
    """The no-control runs of the session's tremor calls (``tremor(runs=...)``): a call with
    the same model, settings and tremor as an earlier one (the Fig. 13 fixture's, in
    test_online_jacobian.py) takes its no-control run from here, bit for bit the run it
    would simulate."""
    return {}


@pytest.fixture(scope="session")
def fig13(tmp_path_factory: pytest.TempPathFactory,
          tremor_runs: dict[Any, Any]) -> tuple[dict[str, Any], Path]:
    """The short Fig. 13 run (8 s at 1 kHz, controllers on at 3 s, 2 s settling, seed 0, the
    paper preset, the offline ``Ĵ_eps_u``) with every tremor controller, and its output
    directory. The modules using it are in ``xdist_group("fig13")``, so it runs once. Each
    controller is simulated on its own (fresh estimator, same tremor): its numbers do not
    depend on which other controllers ran."""
    out = tmp_path_factory.mktemp("fig13")
    return tremor(duration=8.0, t_on=3.0, settle=2.0, rate=1000.0, out_dir=out,
                  runs=tremor_runs), out


@pytest.fixture(scope="session")
def slipped_patient(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, Any]]:
    """The synthetic patient whose cuff slips (seed 3, a 30 s range-of-motion recording and a
    tremor recording, :func:`~tawex_pin.scenarios.patient.synthetic_patient`) and its
    directory. Its users (the workflow in test_patient.py, the fit reuse in
    test_patient_fit_reuse.py) carry ``xdist_group("patient")``: on one worker, the second
    drift check of the recording takes the first one's fits (``cuff_drift_fits`` keeps them)."""
    from tawex_pin.scenarios.patient import synthetic_patient

    d = tmp_path_factory.mktemp("patient")
    return d, synthetic_patient(d / "data", seed=3, duration=30.0)
