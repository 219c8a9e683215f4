"""The shared finite-vector check."""

from __future__ import annotations

import numpy as np
import pytest

from tawex_pin.checks import finite_vector
from tawex_pin.exceptions import DynamicsError, SimulationError


def test_fast_path_returns_the_same_array():
    x = np.zeros(3)
    assert finite_vector("x", x, 3, DynamicsError) is x
    np.testing.assert_array_equal(finite_vector("x", [1, 2], (2, 8), DynamicsError), [1.0, 2.0])


@pytest.mark.parametrize(("x", "pattern"), [
    ([1.0, float("nan"), 0.0], r"x is not finite"),
    (np.array([0.0, np.inf, 0.0]), r"x is not finite"),
    (np.zeros(2), r"x must have shape \(3,\), got \(2,\)"),
    (np.zeros((3, 1)), r"must have shape \(3,\)"),
    (["a", "b", "c"], r"x is not numeric"),
])
def test_errors_name_the_input_and_use_the_callers_class(x, pattern):
    with pytest.raises(SimulationError, match=pattern):
        finite_vector("x", x, 3, SimulationError)
