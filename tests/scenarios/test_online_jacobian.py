"""``--jacobian online`` in the loop (issue 13 item 5): the tremor controller on the online
estimate suppresses the tremor as well as on the offline fit, and the JSON compares both with
the true Jacobian."""

from __future__ import annotations

import pytest

from tawex_pin.exceptions import SimulationError
from tawex_pin.scenarios.control_runs import tremor


# the offline run is the session fixture ``fig13`` (also test_control_runs.py): one worker
@pytest.mark.xdist_group("fig13")
@pytest.mark.slow
def test_online_jacobian_suppresses_tremor_as_well_as_the_offline_fit(paper_model, fig13,
                                                                       tremor_runs):
    """The same run as the offline Fig. 13 fixture (8 s at 1 kHz, seed 0, the paper preset),
    with the online estimate: its active MRAC reduces the tremor within 2 points of the
    offline fit's. The offline numbers are taken from the fixture's run with every controller:
    each controller is simulated on its own, so its reduction is the one of a run with
    ``controllers=("active_mrac",)``. The no-control run (the same inputs) is the fixture's
    (``tremor_runs``): bit for bit the one this call would simulate."""
    off, _ = fig13
    on = tremor(paper_model, jacobian="online", duration=8.0, t_on=off["t_on_s"],
                settle=off["settle_s"], rate=1000.0, controllers=("active_mrac",),
                seed=off["seed"], progress=False, runs=tremor_runs)
    assert len(tremor_runs) == 1  # the fixture's no-control run was the one used
    assert on["controllers"]["no_control"]["tremor_rms_after_rad"] == \
        off["controllers"]["no_control"]["tremor_rms_after_rad"]
    assert off["preset"] == on["preset"] == "paper" and off["c_a"] == on["c_a"]
    assert off["duration_s"] == on["duration_s"] == 8.0
    r_off = off["controllers"]["active_mrac"]["tremor_rms_reduction_percent"]
    r_on = on["controllers"]["active_mrac"]["tremor_rms_reduction_percent"]
    assert r_on >= r_off - 2.0, (r_on, r_off)
    j = on["jacobian"]
    assert j["source"] == "online" and off["jacobian"]["source"] == "offline"
    assert "median_relative_error_J" in j["online"] and j["offline_median_relative_error_J"] >= 0


def test_unknown_jacobian_source_is_refused(paper_model):
    with pytest.raises(SimulationError, match="jacobian must be one of"):
        tremor(paper_model, jacobian="magic", duration=2.0)
