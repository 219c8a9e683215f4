"""A reduced wrist plant for closed-loop controller tests: ``M θ̈ = J^T u + d(t) - c θ̇``.

Eq. 30 with a constant ``M_ε`` and ``J_ε,u``; integrated with semi-implicit Euler at 2 kHz,
the controller at 200 Hz with zero-order hold (as the simulator).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from tawex_pin.signals import WristEstimate

M_EPS = np.array([[0.0025, 0.0004], [0.0004, 0.0035]])
J_EPS_U = np.array([[0.51, -0.13], [0.15, 0.68]])


def run(controller, disturbance: Callable[[float], np.ndarray], T: float,
        theta0=(0.0, 0.0), M=M_EPS, J=J_EPS_U, stiffness: float = 0.0, damping: float = 0.0,
        fs: float = 2000.0, fc: float = 200.0):
    """Simulate; returns (t, theta, u) sampled at the control rate."""
    n_sub = round(fs / fc)
    h = 1.0 / fs
    th = np.array(theta0, float)
    om = np.zeros(2)
    Minv = np.linalg.inv(M)
    ts, ths, us = [], [], []
    k = 0
    t = 0.0
    u = np.zeros(2)
    while t < T - 1e-12:
        u = controller.update(t, WristEstimate(t, th.copy(), om.copy()))
        ts.append(t)
        ths.append(th.copy())
        us.append(u.copy())
        for _ in range(n_sub):
            acc = Minv @ (J.T @ u + disturbance(t) - M @ (stiffness * th + damping * om))
            om = om + h * acc
            th = th + h * om
            t += h
        k += 1
    return np.array(ts), np.array(ths), np.array(us)
