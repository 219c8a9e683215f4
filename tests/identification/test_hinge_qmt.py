"""Cross-check with qmt (Olsson's hinge-axis estimation) on an FE-only c_a = 0 wrist."""

from __future__ import annotations

import pytest

from tawex_pin.identification.hinge_check import compare_hinge_axis_with_qmt


@pytest.mark.slow
def test_fe_hinge_axis_agrees_with_qmt() -> None:
    pytest.importorskip("qmt")
    r = compare_hinge_axis_with_qmt(seed=0, duration=6.0, train_duration=5.0)
    assert r["angle_qmt_vs_true_deg"] < 0.1  # qmt on exact IMU signals
    assert r["angle_physical_noise_free_vs_true_deg"] < 1e-4  # our fit on exact poses
    assert r["angle_physical_vs_qmt_deg"] < 1.0  # our fit on Sec. 6.1 noise vs qmt
