"""A closed simulation-log file for the viewer tests (FE and RUD swinging, 1.5 s)."""

from __future__ import annotations

import numpy as np

from tawex_pin.kinematics.closure import solve_closure


def closed_log(model, tmp_path, n=46, **extra):
    t = np.linspace(0.0, 1.5, n)
    ta = np.stack([np.radians(15) * np.sin(2 * np.pi * t / 1.5),
                   np.radians(50) * np.sin(2 * np.pi * t / 0.75)], axis=1)
    q, th = [], None
    for a in ta:
        sol = solve_closure(model.params, a, th)
        th = sol.theta_e
        q.append(model.q_from(a, th))
    path = tmp_path / "run.npz"
    np.savez(path, t=t, q=np.array(q), **extra)
    return path, t, np.array(q)
