"""``F_Θ`` residuals and parameter Jacobian of one recording, for the fit (Eq. 36, 39, 41-45).

The numbers of :meth:`~.models.ConstraintModel.evaluate` / :meth:`~.models.ConstraintModel.
param_jacobian` (plus the Eq. 45 penalty rows), computed with fewer and larger numpy calls:

* ``R_Θ`` of the recording is stored once as a ``3 × 3N`` matrix, so ``R_Φ = R_p^T R_Θ``
  (Eq. 42) for all samples is one matrix product;
* all per-sample quantities are component-first ``(k, N)`` rows (contiguous), the Eq. 44 bases
  and their ``φx``/``φz`` derivatives ``(m, N)`` stacks, so ``G c`` and ``∂F/∂Φ`` are matrix
  products instead of an ``(N, m, 3)`` derivative tensor;
* everything that depends on the preset rotation ``p_Θ,1`` only (``Φ``, the quaternion and the
  bases) is kept for the last ``p_Θ,1``: LM evaluates the Jacobian at the point of its last
  residual evaluation, so the Jacobian costs only the products with the coefficients.

The equation kernels (quaternion of the half angles, Eq. 44 columns, ``E(Φ)^{-1}``) are the
ones of :mod:`.models`; a test pins both paths together (1e-12).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..rotations import exp3, right_jacobian
from .models import (
    ConstraintModel,
    _eq44_columns,
    _q_term,
    _q_term_grad,
    _quat_zyx_halves,
    _row_times_rate_inv_parts,
)

__all__ = ["ConstraintKernel"]


@dataclass(frozen=True)
class _Geometry:
    """What depends on ``p_Θ,1`` only (all rows ``(·, N)``)."""

    p1: np.ndarray
    R_phi: np.ndarray  # (3, 3, N)
    f1: np.ndarray  # (N,)
    df1: np.ndarray  # (3, N)
    G: np.ndarray  # (m, N) weighted bases
    GX: np.ndarray  # (m, N) ∂/∂φx of G
    GY: np.ndarray | None  # (m, N) ∂/∂φy of G (only the extension term has one)
    GZ: np.ndarray  # (m, N) ∂/∂φz of G
    cos_x: np.ndarray  # (N,) cos φx
    sin_x: np.ndarray  # (N,) sin φx
    cos_y: np.ndarray  # (N,) cos φy
    tan_y: np.ndarray  # (N,) tan φy
    Jr_T: np.ndarray  # (3, 3) J_r(p_Θ,1)^T


class ConstraintKernel:
    """Residuals and Jacobian of the ``F_Θ`` fit of one recording (see the module docstring).

    Attributes:
        model: Structure of ``F_Θ``.
        n_samples: Samples ``N`` of the recording.
    """

    def __init__(self, model: ConstraintModel, R_theta: np.ndarray) -> None:
        """Args:
        model: Structure of ``F_Θ``.
        R_theta: ``R_Θ`` of the recording, ``(N, 3, 3)``.
        """
        self.model = model
        R = np.asarray(R_theta, dtype=float)
        self.n_samples = R.shape[0]
        self._R = np.ascontiguousarray(R.transpose(1, 2, 0)).reshape(3, 3 * self.n_samples)
        self._geo: _Geometry | None = None

    def geometry(self, p1: np.ndarray) -> _Geometry:
        """``Φ``, ``R_Φ``, ``F_Θ,1`` and the weighted bases at the preset rotation ``p1``."""
        g = self._geo
        if g is not None and np.array_equal(g.p1, p1):
            return g
        m = self.model
        n = self.n_samples
        R_phi = (exp3(p1).T @ self._R).reshape(3, 3, n)
        # Euler angles of R_Φ (rotations.euler_zyx_from_matrix)
        phi = np.stack([np.arctan2(R_phi[2, 1], R_phi[2, 2]),
                        np.arcsin(np.clip(-R_phi[2, 0], -1.0, 1.0)),
                        np.arctan2(R_phi[1, 0], R_phi[0, 0])])
        h = 0.5 * phi
        c, s = np.cos(h), np.sin(h)
        ext: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None = None
        if m.c_q > 0:
            q, dq = _quat_zyx_halves(c, s, True)
            assert dq is not None
            f1, df1 = -q[2], -np.stack(dq[2])
            gq = _q_term(q)
            ext = (gq, *_q_term_grad(q, dq, gq))
        else:  # only ξ_y and its gradient (the y rows of _quat_zyx_halves, same operations)
            cx, cy, cz = c
            sx, sy, sz = s
            czcy, szsy, czsy, szcy = cz * cy, sz * sy, cz * sy, sz * cy
            f1 = -(czsy * cx + szcy * sx)
            df1 = -np.stack((0.5 * (szcy * cx - czsy * sx), 0.5 * (czcy * cx - szsy * sx),
                             0.5 * (czcy * sx - szsy * cx)))
        cols = _eq44_columns(m.c_theta, s[0], c[0], s[2], c[2])
        k = len(cols) + (1 if m.c_q > 0 else 0)
        G, GX, GZ = np.empty((k, n)), np.empty((k, n)), np.empty((k, n))
        for j, (w, basis, gx, gz) in enumerate(cols):
            G[j] = w * basis
            GX[j] = w * gx
            GZ[j] = w * gz
        GY = None
        if ext is not None:  # project extension ξx ξz / ξw
            gq, d0, d1, d2 = ext
            G[-1] = m.c_q * gq
            GX[-1] = m.c_q * d0
            GZ[-1] = m.c_q * d2
            GY = np.zeros((k, n))
            GY[-1] = m.c_q * d1
        # cos, sin φx, cos, tan φy of E(Φ)^{-1} from the half angles
        cphi, sphi = c[:2] * c[:2] - s[:2] * s[:2], 2.0 * s[:2] * c[:2]
        self._geo = _Geometry(p1=np.array(p1, dtype=float), R_phi=R_phi, f1=f1, df1=df1,
                              G=G, GX=GX, GY=GY, GZ=GZ, cos_x=cphi[0], sin_x=sphi[0],
                              cos_y=cphi[1], tan_y=sphi[1] / cphi[1],
                              Jr_T=right_jacobian(p1).T)
        return self._geo

    def data_residual(self, p: np.ndarray) -> np.ndarray:
        """``F_Θ(Θ_i, p)`` of every sample, ``(N,)`` (:meth:`ConstraintModel.evaluate`)."""
        g = self.geometry(p[:3])
        return g.f1 + p[3:] @ g.G

    def rotation_jacobian(self, p: np.ndarray) -> np.ndarray:
        """``∂F_Θ/∂p_Θ,1``, ``(3, N)`` (rows of :meth:`ConstraintModel.param_jacobian`).

        ``δΦ = E(Φ)^{-1} δω_Φ`` with ``δω_Φ = -R_Φ^T J_r(p_Θ,1) δp``.
        """
        g = self.geometry(p[:3])
        coef = p[3:]
        dFx = g.df1[0] + coef @ g.GX
        dFy = g.df1[1] if g.GY is None else g.df1[1] + coef @ g.GY
        dFz = g.df1[2] + coef @ g.GZ
        a = np.stack(_row_times_rate_inv_parts(dFx, dFy, dFz, g.cos_x, g.sin_x, g.cos_y,
                                               g.tan_y))
        b = -np.einsum("ijn,jn->in", g.R_phi, a)  # row vectors a R_Φ^T
        return g.Jr_T @ b

    def residual(self, p: np.ndarray) -> np.ndarray:
        """Data residuals then the Eq. 45 penalty residuals (the LM residual vector)."""
        return np.concatenate([self.data_residual(p), self.model.penalty_residuals(p)])

    def jacobian(self, p: np.ndarray) -> np.ndarray:
        """Jacobian of :meth:`residual`, ``(N + n_bounded, n_params)`` (column-major)."""
        g = self.geometry(p[:3])
        pen = self.model.penalty_jacobian(p)
        JT = np.empty((self.model.n_params, self.n_samples + pen.shape[0]))
        JT[:3, :self.n_samples] = self.rotation_jacobian(p)
        JT[3:, :self.n_samples] = g.G
        JT[:, self.n_samples:] = pen.T
        return JT.T
