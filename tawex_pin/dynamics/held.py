"""Constrained dynamics of the assembly with the forearm held: the fast route of the simulator.

With the forearm held (the third constraint of the authors' simulations) and the exo base
welded to it (E1 = A1, Eq. 3/10), neither floating base moves: the full model's 12 free-flyer
coordinates carry only the Baumgarte-stabilised drift of two rigid welds. This engine locks
both free-flyers at the pose of the initial state with ``pin.buildReducedModel`` (and, for
``c_a`` ∈ {0, 1}, the two unused wrist joints, as :class:`~tawex_pin.dynamics.ConstrainedDynamics`
does), so one closure remains: E2 = A2 (Eq. 3), a single 6D weld on a fixed-base chain of
revolute joints (8 coordinates at the ends, 10 inside). Per evaluation:

* ``c_a`` ∈ {0, 1}: one ``pin.constraintDynamics`` call (Pinocchio's own drift and Baumgarte
  terms).
* ``0 < c_a < 1``: the same call for the closure, then the two coupling rows ``Nᵀ q_w = 0``
  (Eq. 33) are added by the exact rank-2 update of the closure-constrained solution through
  Pinocchio's factorised KKT system: with ``G`` the constrained inverse inertia (the lower
  block of the inverse KKT matrix ``K``) and ``C = [0 Nᵀ]``,
  ``a = a_cl + G Cᵀ μ``, ``μ = -(C G Cᵀ)⁻¹ (C a_cl + γ_c)``, ``γ_c = 2α C v + α² Nᵀ q_w``
  (``[·; G Cᵀ] = K⁻¹ [0; Cᵀ]`` by one ``constraint_chol.solve``; the closure force moves by the
  upper block):
  the solution of the KKT system with both sets of rows (the ``kkt`` method of
  :class:`~tawex_pin.dynamics.ConstrainedDynamics`), without a second factorisation.

The configuration space is a vector space (revolute joints only), so the simulator integrates
it without Lie-group corrections. Its hot path is :meth:`HeldDynamics.stage_kernel`: the same
evaluation bound once to the simulator's buffers, writing the acceleration in place, with the
coupling's 2x2 system on floats (equal to :meth:`HeldDynamics.__call__` to round-off). Checked
against :class:`ConstrainedDynamics` (accelerations and closure forces) and, through the
simulator, against MuJoCo.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pinocchio as pin

from ..description.urdf import WRIST_JOINT_NAMES
from ..exceptions import DynamicsError, ModelError
from ..model import TawexModel, closure_constraint
from .coordinates import coupling_null_space
from .reduction import _alpha
from .regularity import RegularityProof

__all__ = ["HeldDynamics"]

#: The closure that stays active once both bases are locked.
CLOSURE = "fixture_end"


class HeldDynamics:
    """Fixed-base constrained dynamics of the held assembly (one closure, optional coupling).

    Args:
        tm: Model object.
        q_base: Full configuration (24) whose free-flyer entries give the locked poses of the
            forearm and the exo base (the initial state of a run).
        baumgarte: Stabilisation factor α [1/s] (default ``params.dynamics.baumgarte``).

    Attributes:
        model: The fixed-base Pinocchio model (``nv`` 8 or 10).
        iq: Indices of its coordinates in the full ``q`` (24).
        iv: Indices of its velocities in the full ``v`` (22).
        alpha: Baumgarte factor [1/s].
        coupled: True for ``0 < c_a < 1`` (coupling rows active).
    """

    def __init__(self, tm: TawexModel, q_base: np.ndarray, baumgarte: float | None = None
                 ) -> None:
        model = tm.model
        q_base = np.asarray(q_base, float)
        if q_base.shape != (model.nq,) or not np.all(np.isfinite(q_base)):
            raise DynamicsError(f"q_base must be {model.nq} finite numbers, got shape "
                                f"{q_base.shape}")
        self.tm = tm
        self.alpha = _alpha(tm, baumgarte)
        zero_rows = [i for i in range(4) if np.all(tm.S[i] == 0.0)]
        self.coupled = not zero_rows
        lock = [j for j in range(1, model.njoints)
                if model.joints[j].shortname() == "JointModelFreeFlyer"]
        if len(lock) != 2:
            raise ModelError(f"expected two free-flyers in the assembly, found {len(lock)}")
        lock += [model.getJointId(WRIST_JOINT_NAMES[i]) for i in zero_rows]
        fm = pin.buildReducedModel(model, lock, q_base)
        fm.gravity = model.gravity
        self.model = fm
        self.data = fm.createData()
        spec = {c["name"]: c for c in tm.closures["closures"]}
        self._cms = pin.StdVec_RigidConstraintModel()
        self._cds = pin.StdVec_RigidConstraintData()
        cm = closure_constraint(fm, spec[CLOSURE], self.alpha, None)
        self._cms.append(cm)
        self._cds.append(cm.createData())
        pin.initConstraintDynamics(fm, self.data, self._cms, self._cds)
        self._cd = self._cds[0]  # the vector's own item (append copies)
        iq: list[int] = []
        iv: list[int] = []
        for j in range(1, fm.njoints):
            jf = model.joints[model.getJointId(fm.names[j])]
            if jf.nq != 1 or jf.nv != 1 or fm.joints[j].nq != 1:
                raise ModelError("the held assembly must keep only one-dof joints")
            iq.append(jf.idx_q)
            iv.append(jf.idx_v)
        self.iq = np.array(iq)
        self.iv = np.array(iv)
        self._d = np.zeros(6)  # closure-force correction of the last call (coupled: nv + 6)
        # the wrist joints of the fixed model, in q_w order (only meaningful when coupled)
        wq = list(range(tm.q_wrist.start, tm.q_wrist.stop))
        self._w = np.array([iq.index(i) for i in wq if i in iq])
        nv = fm.nv
        if self.coupled:
            w = self._w
            if list(w) != list(range(int(w[0]), int(w[0]) + 4)):
                raise ModelError("wrist joints of the held assembly are not contiguous")
            C = np.zeros((2, nv))
            C[:, int(w[0]):int(w[0]) + 4] = coupling_null_space(tm.S).T
            self._C = C  # coupling rows Nᵀ on the wrist joints (q_f and v_f share indices)
            self._B = np.ascontiguousarray(np.vstack([np.zeros((6, 2)), C.T]))  # [0; Cᵀ]
            al = self.alpha
            self._R = np.hstack([al * al * C, 2.0 * al * C])  # drift_rows()
            self._d = np.zeros(nv + 6)
        self.nv = nv
        # the singularity measure on the chain: LOCAL Jacobian of E2 on the exo joints
        self._data_j = fm.createData()
        self._fid_e2 = fm.getFrameId("E2")
        exo = list(range(tm.v_exo.start, tm.v_exo.stop))
        self._exo_cols = np.array([iv.index(i) for i in exo])
        c0 = int(self._exo_cols[0])
        self._exo_slice: slice | np.ndarray = (
            slice(c0, c0 + 6) if list(self._exo_cols) == list(range(c0, c0 + 6))
            else self._exo_cols)
        self._regular = RegularityProof(6)  # exo_jacobian_regular's (reused)
        # damping and force maps on the fixed coordinates (v_base = 0 exactly)
        P = tm.P
        self._P_force = (P @ np.linalg.inv(P.T @ P))[self.iv]  # nv x 20
        self._P_pinv = np.linalg.pinv(P)[:, self.iv]  # 20 x nv

    # -- maps ------------------------------------------------------------------------------
    def force_map(self) -> np.ndarray:
        """``τ_f = F τ_r``: reduced forces (20) to the fixed coordinates (nv x 20)."""
        return self._P_force.copy()

    def damping_matrix(self, damping_reduced: np.ndarray) -> np.ndarray:
        """``D_f`` with ``τ_f = -D_f v_f`` for viscous damping on the reduced coordinates."""
        return self._P_force @ (np.asarray(damping_reduced, float)[:, None] * self._P_pinv)

    def split(self, q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Fixed-model ``(q_f, v_f)`` of a full state."""
        return np.asarray(q, float)[self.iq], np.asarray(v, float)[self.iv]

    # -- the hot path ----------------------------------------------------------------------
    def __call__(self, q: np.ndarray, v: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """Acceleration ``a_f`` (nv) at ``(q_f, v_f)`` under joint torques ``τ_f`` (nv).

        Leaves the closure force in :attr:`lambda_c`. Non-finite results are returned as they
        are (the caller checks).
        """
        fm, data = self.model, self.data
        a = pin.constraintDynamics(fm, data, q, v, tau, self._cms, self._cds)
        if not self.coupled:
            return a
        # X = K⁻¹ [0; Cᵀ] through Pinocchio's factorised KKT matrix K (constraint_chol)
        X = data.constraint_chol.solve(self._B)
        # the arithmetic of stage_kernel, in its order: the result is the acceleration a_cl
        # minus ~1e5-sized wrist terms (the wrist joints' null directions carry little
        # inertia), so another summation order moves it by ~1e-11 (relative 1e-12)
        g0, g1 = (self._R @ np.concatenate((q, v))).tolist()  # drift_rows() @ [q; v]
        w0 = int(self._w[0])
        (x00, x01), (x10, x11), (x20, x21), (x30, x31) = X[6 + w0:10 + w0].tolist()
        b0, b1, b2, b3 = a[w0:w0 + 4].tolist()
        n00, n01, n02, n03, n10, n11, n12, n13 = self._C[:, w0:w0 + 4].ravel().tolist()
        a00 = n00 * x00 + n01 * x10 + n02 * x20 + n03 * x30  # C G Cᵀ (2x2)
        a01 = n00 * x01 + n01 * x11 + n02 * x21 + n03 * x31
        a10 = n10 * x00 + n11 * x10 + n12 * x20 + n13 * x30
        a11 = n10 * x01 + n11 * x11 + n12 * x21 + n13 * x31
        r0 = n00 * b0 + n01 * b1 + n02 * b2 + n03 * b3 + g0  # C a_cl + γ_c
        r1 = n10 * b0 + n11 * b1 + n12 * b2 + n13 * b3 + g1
        det = a00 * a11 - a01 * a10
        d = X.dot(np.array(((a01 * r1 - a11 * r0) / det, (a10 * r0 - a00 * r1) / det)))
        self._d[:] = d  # the closure force moves by d[:6] (read lazily by lambda_c)
        return a + d[6:]

    def drift_rows(self) -> np.ndarray:
        """``R`` (2 x 2nv) with ``R [q; v] = α² Nᵀ q_w + 2α Nᵀ v_w``: the Baumgarte part of the
        coupling rows' right-hand side ``γ_c`` (Eq. 33); zero rows when not :attr:`coupled`."""
        if not self.coupled:
            return np.zeros((2, 2 * self.nv))
        return self._R.copy()

    def stage_kernel(self, q: np.ndarray, v: np.ndarray, tau: np.ndarray, r: np.ndarray,
                     out: np.ndarray) -> Callable[[], None]:
        """A zero-argument evaluation bound to fixed arrays: the fast path of the simulator.

        Each call reads ``(q, v, τ)`` from the given arrays (``q``, ``v``, ``tau``: nv each)
        and writes :meth:`__call__`'s acceleration into ``out`` (nv), in place; the arrays are
        views into the caller's buffers, so one RK4 stage costs one matrix product of the
        caller and this call. When :attr:`coupled`, ``r`` (2) must hold
        ``drift_rows() @ [q; v]`` (the caller computes it in the same product as the stage
        state), and the coupling's rank-2 update runs on floats with preallocated results;
        otherwise ``r`` is not read. Equal to :meth:`__call__` (the same arithmetic in the same
        order: to the last bit when ``r`` is ``drift_rows() @ [q; v]``; tests); the
        closure force of the last call is :attr:`lambda_c`, its correction stays in a
        preallocated vector.

        Args:
            q: Stage configuration (nv), read at each call.
            v: Stage velocity (nv).
            tau: Stage joint torques (nv).
            r: Coupling drift terms (2), read when coupled.
            out: Destination of the acceleration (nv).
        """
        for name, x, n in (("q", q, self.nv), ("v", v, self.nv), ("tau", tau, self.nv),
                           ("out", out, self.nv), ("r", r, 2)):
            if x.shape != (n,) or x.dtype != np.float64:
                raise DynamicsError(f"stage_kernel: {name} must be a float64 array of shape "
                                    f"({n},), got {x.dtype} {x.shape}")
        cd, fm, data, cms, cds = (pin.constraintDynamics, self.model, self.data, self._cms,
                                  self._cds)
        if not self.coupled:

            def evaluate() -> None:
                out[:] = cd(fm, data, q, v, tau, cms, cds)

            return evaluate
        solve = data.constraint_chol.solve
        B = self._B
        w0 = int(self._w[0])
        wa = slice(w0, w0 + 4)  # the wrist joints in a, and in the lower block of X
        wx = slice(6 + w0, 10 + w0)
        n00, n01, n02, n03, n10, n11, n12, n13 = self._C[:, wa].ravel().tolist()  # Nᵀ
        d = self._d  # the closure-force correction of the last call (lambda_c)
        d_low = d[6:]
        mu = np.zeros(2)
        add = np.add

        def evaluate_coupled() -> None:
            a = cd(fm, data, q, v, tau, cms, cds)
            X = solve(B)  # K⁻¹ [0; Cᵀ]
            (x00, x01), (x10, x11), (x20, x21), (x30, x31) = X[wx].tolist()
            b0, b1, b2, b3 = a[wa].tolist()
            g0, g1 = r.tolist()
            # C G Cᵀ = Nᵀ X_w and C a_cl + γ_c = Nᵀ a_w + r, on floats (fewer numpy calls)
            a00 = n00 * x00 + n01 * x10 + n02 * x20 + n03 * x30
            a01 = n00 * x01 + n01 * x11 + n02 * x21 + n03 * x31
            a10 = n10 * x00 + n11 * x10 + n12 * x20 + n13 * x30
            a11 = n10 * x01 + n11 * x11 + n12 * x21 + n13 * x31
            r0 = n00 * b0 + n01 * b1 + n02 * b2 + n03 * b3 + g0
            r1 = n10 * b0 + n11 * b1 + n12 * b2 + n13 * b3 + g1
            det = a00 * a11 - a01 * a10
            mu[0] = (a01 * r1 - a11 * r0) / det
            mu[1] = (a10 * r0 - a00 * r1) / det
            X.dot(mu, d)
            add(a, d_low, out)

        return evaluate_coupled

    @property
    def lambda_correction(self) -> np.ndarray:
        """The coupling update's change of the closure force at the last call (6):
        :attr:`lambda_c` is ``data.lambda_c`` minus this [N, N m]. A view of a preallocated
        vector that every later call overwrites in place (zero when not :attr:`coupled`)."""
        return self._d[:6]

    @property
    def lambda_c(self) -> np.ndarray:
        """Closure force of the last call (6, Pinocchio's LOCAL rows of E2 = A2) [N, N m]."""
        return self.data.lambda_c - self._d[:6] if self.coupled else self.data.lambda_c

    def exo_jacobian_rcond(self, q: np.ndarray) -> float:
        """``σ_min/σ_max`` of the LOCAL exo Jacobian at E2 on ``θ_e`` at ``q_f`` (the package's
        singularity measure; equal to :meth:`ConstrainedDynamics.exo_jacobian_rcond` at the
        full state, the bases being where they are locked)."""
        J = pin.computeFrameJacobian(self.model, self._data_j, q, self._fid_e2,
                                     pin.ReferenceFrame.LOCAL)[:, self._exo_cols]
        s = np.linalg.svd(J, compute_uv=False)
        return float(s[-1] / s[0]) if s[0] > 0 else 0.0

    def exo_jacobian_regular(self, q: np.ndarray, rcond_min: float) -> bool:
        """True when :meth:`exo_jacobian_rcond` at ``q_f`` is certainly at least ``rcond_min``.

        A cheap sufficient test for the simulator's singularity guard, instead of an SVD
        (:class:`~tawex_pin.dynamics.regularity.RegularityProof`: one 6x6 Cholesky). False
        means "not proven" (near-singular or not finite): the caller then decides with
        :meth:`exo_jacobian_rcond`.

        Args:
            q: Configuration of the fixed model (nv).
            rcond_min: The bound on ``σ_min/σ_max`` (in [0, 1)).
        """
        J = pin.computeFrameJacobian(self.model, self._data_j, q, self._fid_e2,
                                     pin.ReferenceFrame.LOCAL)[:, self._exo_slice]
        return self._regular(J, rcond_min)

    @property
    def closure_data(self) -> pin.RigidConstraintData:
        """The closure's constraint data (``c1Mc2``: the error placement of the last call)."""
        return self._cd

    @staticmethod
    def residuals(translation: np.ndarray, rotation: np.ndarray
                  ) -> tuple[np.ndarray, np.ndarray]:
        """Closure errors of stacked error placements: ``|t|`` [m] and the rotation angle
        ``atan2(|vee(R - Rᵀ)|, tr R - 1)`` [rad] (the norm of ``log3(R)``, accurate at small
        and large angles alike).

        Args:
            translation: ``(n, 3)`` translations of ``c1Mc2``.
            rotation: ``(n, 3, 3)`` rotations of ``c1Mc2``.
        """
        R = np.asarray(rotation, float)
        w = np.stack([R[:, 2, 1] - R[:, 1, 2], R[:, 0, 2] - R[:, 2, 0],
                      R[:, 1, 0] - R[:, 0, 1]], axis=-1)
        tr = R[:, 0, 0] + R[:, 1, 1] + R[:, 2, 2]
        return (np.linalg.norm(np.asarray(translation, float), axis=-1),
                np.arctan2(np.linalg.norm(w, axis=-1), tr - 1.0))

    def closure_residual(self) -> tuple[float, float]:
        """Translational [m] and rotational [rad] error of the closure at the last call."""
        M = self._cd.c1Mc2
        t = M.translation
        w = pin.log3(M.rotation)
        return math.sqrt(float(t @ t)), math.sqrt(float(w @ w))
