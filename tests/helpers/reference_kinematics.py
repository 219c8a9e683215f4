"""Independent reference kinematics for the tests: 4x4 products of Table 1 and Eq. 31."""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation


def T(R=None, d=(0.0, 0.0, 0.0)):
    M = np.eye(4)
    if R is not None:
        M[:3, :3] = R
    M[:3, 3] = d
    return M


def rot(axis: str, a: float) -> np.ndarray:
    return Rotation.from_euler(axis, a).as_matrix()


def table1_chain(exo, theta_e):
    """E1 -> L1..L6 and E2 as 4x4 products of the rows of Table 1 (independent of the package)."""
    axes = "zxxxyz"
    M = np.eye(4)
    frames = []
    for i in range(6):
        M = M @ T(d=getattr(exo, f"d_{i + 1}")) @ T(getattr(exo, f"R_{i + 1}")) @ T(
            rot(axes[i], theta_e[i]))
        frames.append(M.copy())
    frames.append(M @ T(d=exo.d_7) @ T(exo.R_7))
    return frames


def eq31(wrist, theta_a):
    """T_A1,A2 = T_S1 T_D1 T_S2 T_D2 T_S3 (Eq. 31, 33)."""
    c = wrist.c_a
    t1, t2 = theta_a
    TD1 = T(rot("z", (1 - c) * t1) @ rot("x", c * t2))
    TD2 = T(rot("z", c * t1) @ rot("x", (1 - c) * t2))
    return (T(wrist.R_S1, wrist.d_S1) @ TD1 @ T(wrist.R_S2, wrist.d_S2) @ TD2
            @ T(wrist.R_S3, wrist.d_S3))


def angle_diff(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``|a - b|`` of angles, wrapped to [0, pi] [rad]."""
    return np.abs((a - b + np.pi) % (2 * np.pi) - np.pi)


def random_fig5_population(n: int, seed: int) -> list:
    """``n`` random Sec. 6.1 wrists on the paper preset, each with random Fig. 5 offsets
    (``d_y5``, ``d_x6`` uniform in the ranges spanned by ``FIG5_CASES``), from ``seed``."""
    import dataclasses

    from tawex_pin.description.params import load_preset
    from tawex_pin.identification.synth import random_wrist
    from tawex_pin.kinematics.workspace import FIG5_CASES

    rng = np.random.default_rng(seed)
    base = load_preset("paper")
    lo = {k: min(c[k] for c in FIG5_CASES.values()) for k in ("exo.d_y5", "exo.d_x6")}
    hi = {k: max(c[k] for c in FIG5_CASES.values()) for k in ("exo.d_y5", "exo.d_x6")}
    out = []
    for _ in range(n):
        offs = {k: float(rng.uniform(lo[k], hi[k])) for k in lo}
        out.append(dataclasses.replace(base.with_overrides(offs), wrist=random_wrist(rng)))
    return out
