"""Dynamics scenarios of Sec. 6.2: a passive closed chain and the Fig. 11 tracking run.

* :func:`passive`: forearm held vertically (hand hanging, the realistic resting pose), no
  damping, no inputs, gravity on, started away from equilibrium with a wrist velocity: the
  energy and the closures are the checks.
* :func:`tracking`: forearm held horizontally (identity pose, as in the authors' runs), damping
  on, the muscle input of Eq. 21/29 tracking the authors' augmentation reference with the
  model-based feedforward (Fig. 11's set-up, Pinocchio only; :mod:`tawex_pin.validate` runs the
  same in MuJoCo).
"""

from __future__ import annotations

import math
import time
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from ..dynamics.reduction import initial_state
from ..fileio import ensure_dir, write_json
from ..human import MuscleTracking
from ..model import TawexModel
from ..references import augmentation_reference
from ..simulation.simulator import SimulationConfig, SimulationLog, Simulator

__all__ = ["PASSIVE_START", "hanging_pose", "passive", "tracking", "write_outputs"]

#: Start of the passive run: ``θ_a`` [rad] and ``θ̇_a`` [rad/s].
PASSIVE_START = (np.radians([10.0, 20.0]), np.array([0.5, -1.0]))


def hanging_pose() -> pin.SE3:
    """Forearm pointing down (its +y along world -z): the hand hangs from the wrist."""
    return pin.SE3(pin.utils.rotate("x", -math.pi / 2), np.zeros(3))


def write_outputs(log: SimulationLog, summary: dict[str, Any], out_dir: str | Path,
                  name: str, reference: np.ndarray | None = None) -> dict[str, str]:
    """Write ``NAME.npz`` (everything), ``NAME.csv`` (main columns), ``NAME.png``, ``NAME.json``.

    Returns:
        The paths written, by kind.

    Raises:
        OutputError: if a file cannot be written (each file is written atomically).
    """
    out = ensure_dir(out_dir)
    files = {"npz": str(log.save_npz(out / f"{name}.npz")),
             "csv": str(log.save_csv(out / f"{name}.csv")),
             "png": str(log.plot(out / f"{name}.png", title=name, reference=reference))}
    files["json"] = str(out / f"{name}.json")
    write_json(files["json"], {**summary, "files": files})
    return files


def passive(model: TawexModel, duration: float = 10.0, rate: float = 1000.0,
            out_dir: str | Path | None = None, integrator: str = "rk4",
            progress: bool | None = None, route: str = "auto") -> dict[str, Any]:
    """Passive closed chain: no damping, no inputs, gravity on, forearm held.

    Args:
        model: Model object.
        duration: Simulated time [s].
        rate: Integration rate [Hz] (1 kHz: the issue's energy check).
        out_dir: Where to write the outputs (none if omitted).
        integrator: ``"rk4"`` or ``"semi_implicit"``.
        progress: Progress bar (default: automatic).
        route: Simulator route (:attr:`~tawex_pin.simulation.SimulationConfig.route`).

    Returns:
        The log summary: ``max_closure_residual`` [m], ``energy_drift_relative`` (largest
        ``|E - E(0)|`` over the peak kinetic energy: the run is conservative),
        ``simulated_seconds``, ``seconds``...
    """
    base = hanging_pose()
    th, thd = PASSIVE_START
    q0, v0 = initial_state(model, th, thd, base=base, hold_forearm=True)
    cfg = SimulationConfig(duration=duration, rate=rate, integrator=integrator,
                           hold_forearm=True, hold_pose=base, damping=False, progress=progress,
                           route=route)
    t0 = time.perf_counter()
    log = Simulator(model, cfg).run(q0, v0)
    summary = {"scenario": "passive", **log.summary(), "seconds": time.perf_counter() - t0,
               "theta_a_range_rad": [log.theta_a.min(axis=0).tolist(),
                                     log.theta_a.max(axis=0).tolist()]}
    if out_dir is not None:
        summary["files"] = write_outputs(log, summary, out_dir, "passive")
    return summary


def tracking(model: TawexModel, duration: float = 5.0, rate: float = 2000.0,
             out_dir: str | Path | None = None, feedforward: str = "reference",
             initial_offset_deg: tuple[float, float] = (2.0, -2.0),
             progress: bool | None = None) -> dict[str, Any]:
    """Fig. 11 set-up in Pinocchio: the muscle tracks the augmentation reference.

    Args:
        model: Model object.
        duration: Simulated time [s].
        rate: Integration rate [Hz].
        out_dir: Where to write the outputs.
        feedforward: ``"reference"`` (time-only, as in the paper's comparison) or ``"state"``
            (Eq. 21 on the simulated state).
        initial_offset_deg: Initial ``θ_a - θ_r(0)`` [deg].
        progress: Progress bar (default: automatic).

    Returns:
        The log summary (damped and driven: ``energy_change_J``, no drift measure) plus
        ``max_tracking_error_rad`` and ``final_tracking_error_rad``.
    """
    ref = augmentation_reference
    r0, rd0, _ = ref(0.0)
    q0, v0 = initial_state(model, r0 + np.radians(initial_offset_deg), rd0, hold_forearm=True)
    u_a = MuscleTracking(model, ref, hold_forearm=True, feedforward=feedforward)
    cfg = SimulationConfig(duration=duration, rate=rate, controller_rate=rate,
                           hold_forearm=True, progress=progress)
    t0 = time.perf_counter()
    log = Simulator(model, cfg).run(q0, v0, u_a=u_a)
    refs = np.array([ref(float(t))[0] for t in log.t])
    err = np.linalg.norm(log.theta_a - refs, axis=1)
    summary = {"scenario": "tracking", **log.summary(), "seconds": time.perf_counter() - t0,
               "feedforward": feedforward, "max_tracking_error_rad": float(err.max()),
               "final_tracking_error_rad": float(err[-1]),
               "max_u_a_Nm": float(np.abs(log.u_a[:, :2]).max())}
    if out_dir is not None:
        summary["files"] = write_outputs(log, summary, out_dir, "tracking",
                                         reference=refs)
    return summary
