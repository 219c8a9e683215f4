"""Controller-update benchmark (issue 11, item 4): PID, gravity MRAC, tremor MRAC.

Each controller runs inside the safety layer (:class:`~tawex_pin.control.safety.SafetyLimiter`),
fed a :class:`~tawex_pin.signals.WristEstimate` with a new time stamp per call, with the
identified ``Ĵ_eps_u`` (:class:`~tawex_pin.control.jacobians.IdentifiedJacobian`, fitted on a
synthetic Sec. 6.1 recording) evaluated at the current pose. Each update is timed call by call;
the baseline is the ``Ĵ_eps_u`` evaluation alone in the same run (the part of the update that
is not controller overhead). Also: one Kalman step and one BMFLC step.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from .common import figure, interleaved_call_us, median_call_us

__all__ = ["run"]


def run(quick: bool = False) -> dict[str, Any]:
    """Run the controller benchmark (``quick``: 300 timed calls per case instead of 3000)."""
    from ..control.jacobians import IdentifiedJacobian
    from ..control.mrac import gravity_mrac, tremor_mrac
    from ..control.pid import PAPER_GAINS, PIDController
    from ..control.references import ConstantReference, FunctionReference
    from ..control.safety import SafetyLimiter
    from ..estimation.bmflc import BMFLC
    from ..estimation.kalman import PoseKalmanFilter
    from ..identification.fit import fit_wrist
    from ..identification.synth import synth_recording
    from ..kinematics.closure import solve_closure
    from ..kinematics.wrist import wrist_transform
    from ..model import build_model
    from ..references import augmentation_reference
    from ..rotations import euler_zyx_from_matrix
    from ..signals import SensorReading, WristEstimate

    n = 300 if quick else 5000
    tm = build_model("paper")
    params = tm.params
    ta = np.radians([10.0, -20.0])
    sol = solve_closure(params, ta)
    R, d = wrist_transform(params.wrist, ta)
    Theta = euler_zyx_from_matrix(R)
    est = WristEstimate(0.0, np.array([Theta[2], Theta[0]]), np.array([0.3, -0.5]),
                        Theta=Theta, d_w=d, theta_e=sol.theta_e)
    fitted = fit_wrist(synth_recording(0, wrist=params.wrist, noise="noisy"))
    J = IdentifiedJacobian(fitted, tm)
    ref_aug = FunctionReference(lambda t: augmentation_reference(t)[:2])

    def at(k: int) -> WristEstimate:
        return WristEstimate(k * 0.005, est.theta_a, est.theta_a_dot, est.Theta, est.d_w,
                             est.theta_e)

    cases = {"PID": PIDController(PAPER_GAINS, J, ref_aug),
             "PD + gravity MRAC": gravity_mrac(J, ref_aug),
             "PD + tremor MRAC": tremor_mrac(J, ConstantReference())}
    safe = {name: SafetyLimiter(c) for name, c in cases.items()}

    def jac(k: int) -> Any:
        return J(at(k))

    fns: dict[str, Callable[[int], Any]] = {"J": jac}
    for name, sl in safe.items():
        def update(k: int, s: SafetyLimiter = sl) -> Any:
            return s.update(k * 0.005, at(k))

        fns[name] = update
    us = interleaved_call_us(fns, n)
    for name, sl in safe.items():
        if sl.fault is not None:
            raise RuntimeError(f"{name}: the safety layer latched {sl.fault}")
    j_us = us["J"]
    figs = [figure(f"{name} update through the safety layer, J-hat at the pose", us[name],
                   "us", "J-hat evaluation alone", j_us, "<= 25 us") for name in cases]
    kf = PoseKalmanFilter(tm)
    kf.update(0.0, SensorReading(0.0, Theta, d, sol.theta_e))
    kal = median_call_us(lambda k: kf.update((k + 1) * 0.005, SensorReading(
        (k + 1) * 0.005, Theta, d, sol.theta_e)), n)
    bm = BMFLC()
    bmf = median_call_us(lambda k: bm.update(k * 0.005, est.theta_a), n)
    details = {"kalman_step_us": kal, "bmflc_step_us": bmf, "jacobian_us": j_us}
    return {"figures": figs, "details": details}
