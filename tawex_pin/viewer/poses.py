"""Named wrist poses of paper Fig. 2 and their closures (Sec. 2, Fig. 2).

Poses are solved by :func:`~tawex_pin.kinematics.closure.solve_closure`; an unreachable pose
raises its :class:`~tawex_pin.exceptions.ClosureError`, never a broken picture.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from ..exceptions import ClosureError, ParameterError
from ..kinematics.closure import closure_residual, solve_closure
from ..model import TawexModel
from ..references import POSES

__all__ = ["FIG2_POSES", "POSES", "Pose", "outside_range", "pose_theta_a", "solve_pose"]


FIG2_POSES = tuple(POSES)
"""Order of the ``--poses`` layout (Fig. 2: neutral, (b) flexion, (c) extension, (d) ulnar,
(e) radial deviation)."""


@dataclass(frozen=True)
class Pose:
    """A closed configuration of the assembly, ready to draw."""

    name: str
    """Pose name (``default``, ``flexion``... or ``rud=..,fe=..``)."""
    theta_a: np.ndarray
    """Wrist configuration [RUD, FE] [rad]."""
    theta_e: np.ndarray
    """Exoskeleton joints 1..6 on the elbow-raised branch [rad]."""
    residual: float
    """Closure residual (m and rad)."""
    q: np.ndarray = field(repr=False)
    """Pinocchio configuration (24; both bases at the identity, quaternions x, y, z, w)."""


def pose_theta_a(name: str) -> np.ndarray:
    """``θ_a`` = [RUD, FE] [rad] of a named pose.

    Raises:
        ParameterError: for an unknown name (the message lists the names).
    """
    if name not in POSES:
        raise ParameterError("pose", f"unknown pose {name!r} (use one of {', '.join(POSES)} "
                                     "or rud/fe)")
    return np.radians(POSES[name])


def solve_pose(model: TawexModel, pose: str | Sequence[float] = "default") -> Pose:
    """Close the assembly at a named pose or at ``[RUD, FE]`` [rad].

    Args:
        model: Model object (its parameters give the closure).
        pose: A name of :data:`POSES` or ``θ_a`` = [RUD, FE] in radians.

    Raises:
        ParameterError: unknown pose name, or not a finite ``[RUD, FE]``.
        ClosureError: the pose is out of reach (or singular) for these parameters.
    """
    if isinstance(pose, str):
        name, theta_a = pose, pose_theta_a(pose)
    else:
        try:
            theta_a = np.asarray(pose, dtype=float).reshape(2)
        except (TypeError, ValueError) as exc:
            raise ParameterError("pose", f"expected [RUD, FE] in rad, got {pose!r}") from exc
        if not np.all(np.isfinite(theta_a)):
            raise ParameterError("pose", f"non-finite wrist pose {theta_a.tolist()}")
        rud, fe = np.degrees(theta_a)
        name = f"rud={rud:g}deg,fe={fe:g}deg"
    sol = solve_closure(model.params, theta_a)
    # recomputed: the solver reports its own Newton residual (0 when no step was needed)
    res = float(closure_residual(model.params, theta_a, sol.theta_e))
    if not res <= 1e-10:
        raise ClosureError(f"closure at {name} did not converge (residual {res:.3g})",
                           theta_a=theta_a, residual=res, reason="not_converged")
    q = model.q_from(theta_a, sol.theta_e)
    return Pose(name=name, theta_a=theta_a, theta_e=np.asarray(sol.theta_e), residual=res, q=q)


def outside_range(model: TawexModel, theta_a: Sequence[float]) -> str | None:
    """Why ``θ_a`` = [RUD, FE] [rad] lies outside the wrist's range of motion, or ``None``.

    The range is ``params.wrist.rud_range`` / ``fe_range`` (the examined workspace, RUD -45 to
    30 degrees, FE -85 to 85 by default). A closed pose outside it can still be drawn, but no
    wrist goes there.
    """
    w = model.params.wrist
    out = []
    for name, value, (lo, hi) in (("RUD", theta_a[0], w.rud_range), ("FE", theta_a[1],
                                                                     w.fe_range)):
        if not lo - 1e-12 <= value <= hi + 1e-12:
            out.append(f"{name} {math.degrees(value):g} deg outside [{math.degrees(lo):g}, "
                       f"{math.degrees(hi):g}] deg")
    return "; ".join(out) or None
