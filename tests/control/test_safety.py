"""Safety layer: saturation, rate limit, fault latch, pass-through (hypothesis properties)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tawex_pin.control.jacobians import ConstantJacobian
from tawex_pin.control.pid import PIDController, PIDGains
from tawex_pin.control.references import ConstantReference
from tawex_pin.control.safety import SafetyLimiter, SafetyLimits, rate_limit, saturate
from tawex_pin.exceptions import ControlError
from tawex_pin.signals import WristEstimate


class Scripted:
    """A controller returning preset commands (or raising)."""

    def __init__(self, commands):
        self.commands = list(commands)
        self.k = 0
        self.rate_hz = 200.0
        self.resets = 0

    def reset(self):
        self.k = 0
        self.resets += 1

    def update(self, t, measurement):
        c = self.commands[min(self.k, len(self.commands) - 1)]
        self.k += 1
        if isinstance(c, Exception):
            raise c
        return np.asarray(c, float)


def meas(t, theta=(0.0, 0.0)):
    return WristEstimate(t, np.asarray(theta, float), np.zeros(2))


finite = st.floats(min_value=-1e6, max_value=1e6, allow_nan=False, allow_infinity=False)


@given(st.lists(st.tuples(finite, finite), min_size=1, max_size=30))
@settings(max_examples=60, deadline=None)
def test_any_finite_command_is_bounded(cmds):
    lim = SafetyLimiter(Scripted(cmds))
    for k in range(len(cmds)):
        u = lim.update(k * 0.005, meas(k * 0.005))
        assert np.all(np.abs(u) <= 1.5)
        assert lim.fault is None


@given(st.tuples(finite, finite), st.floats(0.01, 10.0))
def test_saturation_idempotent(u, limit):
    once = saturate(u, limit)
    np.testing.assert_array_equal(saturate(once, limit), once)
    assert np.all(np.abs(once) <= limit)


@given(st.tuples(st.floats(-1.4, 1.4), st.floats(-1.4, 1.4)))
def test_inside_limits_pass_through_exactly(u):
    # from a previous output within the rate limit: the command is returned bit for bit
    lim = SafetyLimiter(Scripted([u]), SafetyLimits(rate_limit=1e4))
    out = lim.update(0.0, meas(0.0))
    assert out[0] == u[0] and out[1] == u[1]
    assert not lim.saturated and not lim.rate_limited


def test_saturation_and_rate_limit_values():
    lim = SafetyLimiter(Scripted([[5.0, -0.3], [5.0, -0.3], [5.0, -0.3]]),
                        SafetyLimits(torque_limit=1.5, rate_limit=200.0))
    u1 = lim.update(0.0, meas(0.0))
    np.testing.assert_allclose(u1, [1.0, -0.3])  # 200 N m/s * 5 ms from zero
    assert lim.rate_limited and lim.saturated
    u2 = lim.update(0.005, meas(0.005))
    np.testing.assert_allclose(u2, [1.5, -0.3])
    np.testing.assert_array_equal(rate_limit(np.array([0.5]), np.array([0.0]), 1.0), [0.5])


def test_nan_measurement_latches_until_reset():
    inner = PIDController(PIDGains(), ConstantJacobian(np.eye(2)), ConstantReference())
    lim = SafetyLimiter(inner)
    assert np.any(lim.update(0.0, meas(0.0, (0.1, 0.0))) != 0)
    out = lim.update(0.005, meas(0.005, (np.nan, 0.0)))
    np.testing.assert_array_equal(out, 0.0)
    assert lim.fault is not None and lim.fault.reason == "non_finite_measurement"
    np.testing.assert_array_equal(lim.update(0.010, meas(0.010, (0.1, 0.0))), 0.0)
    lim.reset()
    assert lim.fault is None
    assert np.any(lim.update(0.015, meas(0.015, (0.1, 0.0))) != 0)


@pytest.mark.parametrize(
    ("measurement", "reason"),
    [
        (WristEstimate(0.0, np.zeros(2), np.zeros(2)), "stale_measurement"),  # 0.5 s old
        ({"t": 0.5, "theta_a": [0.0, np.inf], "theta_a_dot": [0, 0]}, "non_finite_measurement"),
    ],
)
def test_stale_or_non_finite(measurement, reason):
    lim = SafetyLimiter(Scripted([[0.1, 0.1]]))
    np.testing.assert_array_equal(lim.update(0.5, measurement), 0.0)
    assert lim.fault is not None and lim.fault.reason == reason


def test_controller_errors_and_bad_commands_latch():
    lim = SafetyLimiter(Scripted([[0.1, 0.1], ControlError("singular J")]))
    lim.update(0.0, meas(0.0))
    np.testing.assert_array_equal(lim.update(0.005, meas(0.005)), 0.0)
    assert lim.fault is not None and lim.fault.reason == "controller_error"
    lim2 = SafetyLimiter(Scripted([[np.nan, 0.0]]))
    np.testing.assert_array_equal(lim2.update(0.0, meas(0.0)), 0.0)
    assert lim2.fault is not None and lim2.fault.reason == "non_finite_command"
    lim3 = SafetyLimiter(Scripted([[0.1, 0.1]]))
    lim3.update(0.01, meas(0.01))
    lim3.update(0.01, meas(0.01))
    assert lim3.fault is not None and lim3.fault.reason == "time_not_increasing"
    with pytest.raises(ControlError):
        SafetyLimits(torque_limit=0.0)
    for field in ("torque_limit", "rate_limit", "max_age"):  # an infinite limit is no limit
        with pytest.raises(ControlError, match=f"{field} must be finite"):
            SafetyLimits(**{field: float("inf")})


@pytest.mark.parametrize("exc", [ZeroDivisionError("x"), TypeError("y"), IndexError("z"),
                                 KeyError("k"), RuntimeError("r")])
def test_any_inner_exception_latches_zero_torque(exc):
    """On hardware an exception escaping the loop leaves the last command applied: every
    exception of the inner controller (a bug included) must latch zero torque instead."""
    lim = SafetyLimiter(Scripted([[0.4, -0.3], exc]))
    assert np.any(lim.update(0.0, meas(0.0)) != 0)
    np.testing.assert_array_equal(lim.update(0.005, meas(0.005)), 0.0)
    assert lim.fault is not None and lim.fault.reason == "controller_error"
    assert type(exc).__name__ in lim.fault.detail


def test_nested_non_finite_measurement_latches():
    lim = SafetyLimiter(Scripted([[0.1, 0.1]]))
    out = lim.update(0.0, {"t": 0.0, "imu": {"Theta": [np.nan, 0.0, 0.0]}, "enc": (1.0, 2.0)})
    np.testing.assert_array_equal(out, 0.0)
    assert lim.fault is not None and lim.fault.reason == "non_finite_measurement"
    ok = SafetyLimiter(Scripted([[0.1, 0.1]]))
    np.testing.assert_array_equal(ok.update(0.0, {"t": 0.0, "imu": {"Theta": [0.1, 0, 0]}}),
                                  [0.1, 0.1])


def test_rate_limit_holds_after_a_stalled_loop():
    """After a 1 s stall the slew is still at most rate_limit / rate_hz per call (it used to
    allow a full -1.5 -> +1.5 N m jump)."""
    lim = SafetyLimiter(Scripted([[1.5, -1.5]] * 20 + [[-1.5, 1.5]]),
                        SafetyLimits(rate_limit=200.0))
    for k in range(20):
        u = lim.update(k * 0.005, meas(k * 0.005))
    np.testing.assert_allclose(u, [1.5, -1.5])
    u = lim.update(1.1, meas(1.1))
    np.testing.assert_allclose(u, [0.5, -0.5])  # 200 N m/s x 5 ms from the held command
    assert lim.rate_limited


def test_non_numeric_times_latch_instead_of_raising():
    lim = SafetyLimiter(Scripted([[0.1, 0.1]]))
    np.testing.assert_array_equal(lim.update(None, meas(0.0)), 0.0)
    assert lim.fault is not None and lim.fault.reason == "time_not_increasing"
    lim2 = SafetyLimiter(Scripted([[0.1, 0.1]]))
    np.testing.assert_array_equal(lim2.update(0.0, {"t": "soon", "theta_a": [0, 0]}), 0.0)
    assert lim2.fault is not None and lim2.fault.reason == "non_finite_measurement"


def test_future_time_stamp_is_named():
    lim = SafetyLimiter(Scripted([[0.1, 0.1]]))
    np.testing.assert_array_equal(lim.update(1.0, meas(1.5)), 0.0)
    assert lim.fault is not None and lim.fault.reason == "stale_measurement"
    assert "in the future" in lim.fault.detail


def test_measurement_fast_check_agrees_with_the_general_walk():
    """A :class:`Measurement`'s finiteness check (the simulator's measurements) gives the
    general walk's verdict on finite, NaN, infinite and huge (``|x| > 1e154``: ``x·x``
    overflows) entries in every field, on a non-float time and on a non-array field; the
    limiter latches or passes alike."""
    from tawex_pin.control.safety import _all_finite, _measurement_finite, _numeric_fields
    from tawex_pin.signals import Measurement

    def make(**kw):
        base = dict(t=0.01, theta_a=np.array([0.1, -0.2]), theta_a_dot=np.zeros(2),
                    theta_e=np.linspace(0.1, 0.6, 6), theta_e_dot=np.zeros(6),
                    q=np.linspace(-1, 1, 24), v=np.linspace(0, 2, 22))
        base.update(kw)
        return Measurement(**base)

    cases = [make(), make(t=np.float64(0.01)), make(t=1), make(theta_a=[0.1, 0.2]),
             make(q=np.linspace(-1, 1, 24).reshape(4, 6)), make(v=np.zeros(22, np.float32))]
    for name, n in (("theta_a", 2), ("theta_a_dot", 2), ("theta_e", 6), ("theta_e_dot", 6),
                    ("q", 24), ("v", 22)):
        for bad in (np.nan, np.inf, -np.inf, 1e200, 1e150):
            x = np.zeros(n)
            x[n - 1] = bad
            cases.append(make(**{name: x}))
    cases += [make(t=math.nan), make(t=math.inf), make(t=math.nan, q=np.full(24, np.nan))]
    seen = set()
    for m in cases:
        with np.errstate(over="ignore"):  # 1e200·1e200 overflows on purpose (both routes)
            general = _all_finite(_numeric_fields(m))
            fast = _measurement_finite(m)
        assert fast is None or fast == general, m
        seen.add(fast)
        lim_fast, lim_gen = SafetyLimiter(Scripted([[0.3, -0.2]])), SafetyLimiter(
            Scripted([[0.3, -0.2]]))
        # the general route: the same fields in a plain namespace
        ns = type("NS", (), {})()
        ns.__dict__.update(m.__dict__)
        with np.errstate(over="ignore"):
            u = lim_fast.update(0.01, m)
            u2 = lim_gen.update(0.01, ns)
        assert u.tolist() == u2.tolist()
        assert (lim_fast.fault is None) == (lim_gen.fault is None), m
        if lim_fast.fault is not None:
            assert (lim_fast.fault.reason, lim_fast.fault.detail) == (
                lim_gen.fault.reason, lim_gen.fault.detail)
    assert seen == {True, False, None}
