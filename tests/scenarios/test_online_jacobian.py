"""``--jacobian online`` in the loop (issue 13 item 5): the tremor controller on the online
estimate suppresses the tremor as well as on the offline fit, and the JSON compares both with
the true Jacobian."""

from __future__ import annotations

import pytest

from tawex_pin.exceptions import SimulationError
from tawex_pin.scenarios.control_runs import tremor


@pytest.mark.slow
def test_online_jacobian_suppresses_tremor_as_well_as_the_offline_fit(paper_model):
    kw = dict(duration=8.0, rate=1000.0, controllers=("active_mrac",), seed=2, progress=False)
    off = tremor(paper_model, jacobian="offline", **kw)
    on = tremor(paper_model, jacobian="online", **kw)
    r_off = off["controllers"]["active_mrac"]["tremor_rms_reduction_percent"]
    r_on = on["controllers"]["active_mrac"]["tremor_rms_reduction_percent"]
    assert r_on >= r_off - 2.0, (r_on, r_off)
    j = on["jacobian"]
    assert j["source"] == "online" and off["jacobian"]["source"] == "offline"
    assert "median_relative_error_J" in j["online"] and j["offline_median_relative_error_J"] >= 0


def test_unknown_jacobian_source_is_refused(paper_model):
    with pytest.raises(SimulationError, match="jacobian must be one of"):
        tremor(paper_model, jacobian="magic", duration=2.0)
