"""Benchmark of the real-time path: one controller update, one Kalman step, one BMFLC step.

Usage::

    python tools/bench_control.py [--n 3000] [--json]

Each case is timed call by call (``perf_counter_ns``) on a closed wrist state, and the median
is reported (target for a controller update including the ``Ĵ_eps_u`` evaluation: 100 µs at the
200 Hz control rate). The direct ``Ĵ`` is :class:`~tawex_pin.control.IdentifiedJacobian` (the
single-pose path); the batched functions at one pose are timed as a reference. Controllers run
inside the safety layer, as on the device, fed with a
:class:`~tawex_pin.control.WristEstimate` (IMU pose ``Θ``, ``d_w`` and encoder angles).
``alloc_bytes_per_update`` is the memory allocated per update (tracemalloc, net of frees at the
end of a call: transient arrays only, nothing retained).
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
import tracemalloc
from collections.abc import Callable
from typing import Any

import numpy as np

from tawex_pin.control.jacobians import IdentifiedJacobian, ModelJacobian, TabulatedJacobian
from tawex_pin.control.mrac import gravity_mrac, tremor_mrac
from tawex_pin.control.pid import PAPER_GAINS, PIDController
from tawex_pin.control.references import ConstantReference, FunctionReference
from tawex_pin.control.safety import SafetyLimiter
from tawex_pin.estimation.bmflc import BMFLC
from tawex_pin.estimation.kalman import PoseKalmanFilter
from tawex_pin.identification.fit import fit_wrist
from tawex_pin.identification.jacobian import estimated_input_jacobian
from tawex_pin.identification.synth import synth_recording
from tawex_pin.kinematics.closure import solve_closure
from tawex_pin.kinematics.wrist import wrist_transform
from tawex_pin.model import build_model
from tawex_pin.references import augmentation_reference
from tawex_pin.rotations import euler_zyx_from_matrix
from tawex_pin.signals import SensorReading, WristEstimate


def _time(fn: Callable[[int], Any], n: int) -> dict[str, float]:
    """Median/p95 of ``fn(k)`` for increasing k (time stamps must keep increasing)."""
    k = 0
    for _ in range(50):  # warm-up
        fn(k)
        k += 1
    ts = []
    for _ in range(n):
        t0 = time.perf_counter_ns()
        fn(k)
        ts.append(time.perf_counter_ns() - t0)
        k += 1
    tracemalloc.start()
    before = tracemalloc.get_traced_memory()[0]
    for _ in range(100):
        fn(k)
        k += 1
    after = tracemalloc.get_traced_memory()[0]
    tracemalloc.stop()
    return {"median_us": statistics.median(ts) / 1e3,
            "p95_us": float(np.percentile(ts, 95)) / 1e3,
            "retained_bytes_per_update": max(after - before, 0) / 100}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=3000, help="timed calls per case")
    ap.add_argument("--json", action="store_true", help="print JSON")
    args = ap.parse_args()

    tm = build_model("paper")
    params = tm.params
    ta = np.radians([10.0, -20.0])
    sol = solve_closure(params, ta)
    R, d = wrist_transform(params.wrist, ta)
    Theta = euler_zyx_from_matrix(R)
    est = WristEstimate(0.0, np.array([Theta[2], Theta[0]]), np.array([0.3, -0.5]),
                        Theta=Theta, d_w=d, theta_e=sol.theta_e)
    fitted = fit_wrist(synth_recording(0, wrist=params.wrist, noise="noisy"))
    tab = TabulatedJacobian.from_identified(fitted, params, np.radians(np.arange(-45, 31, 2.5)),
                                            np.radians(np.arange(-85, 86, 2.5)))
    jac = {"true J (Pinocchio, encoders)": ModelJacobian(tm),
           "J-hat (identified, direct)": IdentifiedJacobian(fitted, tm),
           "J-hat (identified, tabulated 2.5 deg)": tab}
    ref_aug = FunctionReference(lambda t: augmentation_reference(t)[:2])

    def at(k: int) -> WristEstimate:
        return WristEstimate(k * 0.005, est.theta_a, est.theta_a_dot, est.Theta, est.d_w,
                             est.theta_e)

    out: dict[str, Any] = {"controller_update": {}, "jacobian_only": {}}
    # reference: the same J-hat through the batched functions (numpy exo Jacobian), one pose
    out["jacobian_only"]["J-hat (batched estimated_input_jacobian, one pose)"] = _time(
        lambda k: estimated_input_jacobian(fitted, params.exo, Theta, sol.theta_e), args.n)
    for jname, J in jac.items():
        out["jacobian_only"][jname] = _time(lambda k, J=J: J(est), args.n)
        cases = {
            "PID": PIDController(PAPER_GAINS, J, ref_aug),
            "PD + gravity MRAC (3)": gravity_mrac(J, ref_aug),
            "PD + tremor MRAC (68)": tremor_mrac(J, ConstantReference()),
        }
        for cname, c in cases.items():
            safe = SafetyLimiter(c)
            out["controller_update"][f"{cname} | {jname}"] = _time(
                lambda k, s=safe: s.update(k * 0.005, at(k)), args.n)
            if safe.fault is not None:
                raise RuntimeError(f"{cname}: the safety layer latched {safe.fault}")

    kf = PoseKalmanFilter(tm)
    kf.update(0.0, SensorReading(0.0, Theta, d, sol.theta_e))
    out["kalman_step"] = _time(
        lambda k: kf.update((k + 1) * 0.005, SensorReading((k + 1) * 0.005, Theta, d,
                                                            sol.theta_e)), args.n)
    bm = BMFLC()
    out["bmflc_step"] = _time(lambda k: bm.update(k * 0.005, est.theta_a), args.n)
    if args.json:
        print(json.dumps(out, indent=2))
    else:
        for section in ("jacobian_only", "controller_update"):
            print(f"== {section} (median / p95 us, retained bytes)")
            for name, r in out[section].items():
                flag = "" if section != "controller_update" or r["median_us"] < 100 else "  > 100"
                print(f"  {name:60s} {r['median_us']:8.1f} {r['p95_us']:8.1f} "
                      f"{r['retained_bytes_per_update']:8.0f}{flag}")
        for k in ("kalman_step", "bmflc_step"):
            r = out[k]
            print(f"== {k}: {r['median_us']:.1f} us median, {r['p95_us']:.1f} us p95")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
