"""Reference trajectories of the paper's simulations (authors' settings), and the paper's
named constants the command line shows without importing the packages that use them (the
Fig. 2 poses, the Eq. 57 weights)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

__all__ = ["AUGMENTATION_AMPLITUDE", "PAPER_C_D", "PAPER_C_THETA", "POSES",
           "augmentation_reference"]

#: Named poses of paper Fig. 2 (b-e) and the neutral pose: name -> (RUD, FE) [deg]. Here, on
#: the ground floor, so that the CLI lists them without importing the viewer (the model,
#: Pinocchio); :mod:`tawex_pin.viewer.poses` solves them.
POSES: dict[str, tuple[float, float]] = {
    "default": (0.0, 0.0),
    "flexion": (0.0, -75.0),
    "extension": (0.0, 75.0),
    "ulnar": (-45.0, 0.0),
    "radial": (25.0, 0.0),
}

#: Eq. 57: scaling constants ``[c_d,2, c_d,3]`` of the translational model. The paper prints
#: ``c_d = [1 0]`` and says "it is only necessary to keep F_d,1"; the facts sheet confirms that
#: only ``F_d,1`` is kept, hence both supplemental weights are 0. (Here, with the poses, so
#: the CLI shows them without importing the identification package.)
PAPER_C_D: tuple[float, float] = (0.0, 0.0)
#: Eq. 57: scaling constants ``[c_Θ,2, c_Θ,3, c_Θ,4]`` of the rotational constraint model.
PAPER_C_THETA: tuple[float, float, float] = (1e-1, 1e-2, 1e-2)

AUGMENTATION_AMPLITUDE = (math.pi / 8, math.pi / 4)
"""Per-axis amplitude ``A`` [RUD, FE] of the augmentation reference [rad]."""


def augmentation_reference(t: Any, amplitude: tuple[float, float] = AUGMENTATION_AMPLITUDE
                           ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The 30 s light-power augmentation reference of Fig. 12 and its two derivatives.

    ``r(t) = 1.25 A (0.5 [sin t, cos t] + 0.25 [cos 1.5t, cos 1.5t] + 0.25 [cos 2t, sin 2t])``
    per axis [RUD, FE] with ``A = [π/8, π/4]`` (authors' code; the paper does not print it).

    Args:
        t: Time [s], a scalar (the real-time path: scalar math) or an array ``(n,)``.
        amplitude: ``A`` [rad].

    Returns:
        ``(r, ṙ, r̈)`` [rad, rad/s, rad/s²], each ``(2,)`` or ``(n, 2)``.
    """
    if isinstance(t, (float, int)) or np.ndim(t) == 0:  # scalar math, three small arrays
        t = float(t)
        a0, a1 = 1.25 * float(amplitude[0]), 1.25 * float(amplitude[1])
        s1, c1, s15, c15, s2, c2 = (math.sin(t), math.cos(t), math.sin(1.5 * t),
                                    math.cos(1.5 * t), math.sin(2 * t), math.cos(2 * t))
        return (np.array(((0.5 * s1 + 0.25 * c15 + 0.25 * c2) * a0,
                          (0.5 * c1 + 0.25 * c15 + 0.25 * s2) * a1)),
                np.array(((0.5 * c1 - 0.375 * s15 - 0.5 * s2) * a0,
                          (-0.5 * s1 - 0.375 * s15 + 0.5 * c2) * a1)),
                np.array(((-0.5 * s1 - 0.5625 * c15 - c2) * a0,
                          (-0.5 * c1 - 0.5625 * c15 - s2) * a1)))
    A = 1.25 * np.asarray(amplitude, float)
    t = np.asarray(t, float)
    s1, c1, s15, c15, s2, c2 = (np.sin(t), np.cos(t), np.sin(1.5 * t), np.cos(1.5 * t),
                                np.sin(2 * t), np.cos(2 * t))
    r = np.stack([0.5 * s1 + 0.25 * c15 + 0.25 * c2, 0.5 * c1 + 0.25 * c15 + 0.25 * s2],
                 axis=-1)
    rd = np.stack([0.5 * c1 - 0.375 * s15 - 0.5 * s2, -0.5 * s1 - 0.375 * s15 + 0.5 * c2],
                  axis=-1)
    rdd = np.stack([-0.5 * s1 - 0.5625 * c15 - c2, -0.5 * c1 - 0.5625 * c15 - s2], axis=-1)
    return r * A, rd * A, rdd * A
