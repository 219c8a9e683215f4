"""Pinocchio's constrained forward dynamics of the closed assembly: the simulator's engine.

* ``method="kkt"``: ``pin.forwardDynamics`` (KKT) on the stacked Jacobian [closures (6D LOCAL);
  coupling rows ``Nᵀ``] of the wrist coupling ``q_w = S θ_a`` (Eq. 33), any ``c_a``, with the
  closure drift taken from a closures-only ``pin.constraintDynamics`` call (Pinocchio's own
  drift and Baumgarte terms, not a hand-written copy).
* ``method="constraint_dynamics"``: for ``c_a`` ∈ {0, 1} the two unused wrist joints are locked
  with ``pin.buildReducedModel`` and ``pin.constraintDynamics`` solves the closures directly.
* ``method="kkt_update"`` (opt-in): the solution of the ``kkt`` system without its second
  factorisation: the closures-only ``pin.constraintDynamics`` call, then the two coupling rows
  by the exact rank-2 update through its factorised KKT matrix (as
  :class:`~tawex_pin.dynamics.held.HeldDynamics` does); any ``c_a``, about 40 % cheaper than
  ``kkt`` at ``0 < c_a < 1``, equal to it to round-off (tested).

Checked against the paper's reduced Eq. 15-16 (:mod:`tawex_pin.dynamics.reduction`) and against
MuJoCo (:mod:`tawex_pin.simulation.mujoco_twin`). Pinocchio's solvers are silent at
singularities, so :meth:`ConstrainedDynamics.acceleration` checks the exo Jacobian with the
package's one singularity measure (:data:`~tawex_pin.kinematics.exo.SINGULAR_RATIO`).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pinocchio as pin

from ..description.urdf import WRIST_JOINT_NAMES
from ..exceptions import DynamicsError, ModelError
from ..kinematics.exo import SINGULAR_RATIO
from ..model import TawexModel
from .coordinates import _state, _vector, coupling_null_space
from .reduction import _alpha
from .regularity import RegularityProof

__all__ = ["ConstrainedDynamics"]


class ConstrainedDynamics:
    """Forward dynamics of the closed assembly with Pinocchio's constrained solvers.

    Built once per model and constraint set; ``__call__`` is the hot path of the simulator.

    * ``method="kkt"``: ``pin.computeAllTerms`` + ``pin.forwardDynamics`` (KKT) with the closure
      rows of the ``RigidConstraintModel`` s and the coupling rows ``Nᵀ`` on the wrist velocity,
      drift ``γ`` with Baumgarte terms. Any ``c_a``.
    * ``method="constraint_dynamics"``: ``pin.constraintDynamics`` on the model with the two
      unused wrist joints locked (``pin.buildReducedModel``); only ``c_a`` ∈ {0, 1}.
    * ``method="kkt_update"``: the ``kkt`` solution by the closures-only call plus the exact
      rank-2 update for the coupling rows (``a = a_cl + G Cᵀ μ``,
      ``μ = -(C G Cᵀ)⁻¹ (C a_cl + γ_c)``, ``G Cᵀ`` from ``constraint_chol.solve``). Any ``c_a``.
    * ``method="auto"``: ``constraint_dynamics`` where it applies, else ``kkt``.

    Inputs and outputs are on the full model (``q`` 24, ``v`` 22); forces are reduced ``τ_r``
    (20), mapped to the full joints by ``P (PᵀP)⁻¹`` (any preimage is equivalent under the
    coupling). Not thread-safe: one object per thread.

    Attributes:
        method: The method in use.
        hold_pose: World pose of the forearm hold it was built with (None: identity).
        n_closure_rows: 12, or 18 with the forearm held.
        lambda_c: Closure forces of the last call (Pinocchio rows, ``n_closure_rows``).
    """

    def __init__(self, tm: TawexModel, hold_forearm: bool = False,
                 baumgarte: float | None = None, method: str = "auto",
                 hold_pose: pin.SE3 | None = None) -> None:
        c_a = tm.params.wrist.c_a
        ends = c_a in (0.0, 1.0)
        if method == "auto":
            method = "constraint_dynamics" if ends else "kkt"
        if method not in ("kkt", "kkt_update", "constraint_dynamics"):
            raise DynamicsError(f"unknown method {method!r} (kkt, kkt_update, "
                                "constraint_dynamics, auto)")
        if method == "constraint_dynamics" and not ends:
            raise DynamicsError("method 'constraint_dynamics' needs c_a in {0, 1} "
                                f"(got {c_a}); use 'kkt'")
        self.tm = tm
        self.method = method
        self.hold_forearm = hold_forearm
        self.hold_pose = hold_pose
        self.alpha = _alpha(tm, baumgarte)
        P = tm.P
        self.P_force = P @ np.linalg.inv(P.T @ P)  # 22x20: τ = P (PᵀP)⁻¹ τ_r
        self.P_pinv = np.linalg.pinv(P)  # 20x22
        self.n_closure_rows = 18 if hold_forearm else 12
        self.lambda_c = np.zeros(self.n_closure_rows)
        model = tm.model
        self._data_j = model.createData()  # for the singularity measure
        self._regular = RegularityProof(6)  # exo_jacobian_regular's (reused)
        if method in ("kkt", "kkt_update"):
            self._model = model
            self._data = model.createData()
            self._cms, self._cds = tm.constraint_set(hold_forearm, self.alpha, hold_pose, model)
            N = coupling_null_space(tm.S)
            self._C = np.zeros((2, model.nv))
            self._C[:, tm.v_wrist] = N.T
            self._Cq = N.T  # on q_wrist
            self._J = np.zeros((self.n_closure_rows + 2, model.nv))
            self._J[self.n_closure_rows:] = self._C
            self._gamma = np.zeros(self.n_closure_rows + 2)
            self._data_cl = model.createData()
            pin.initConstraintDynamics(model, self._data_cl, self._cms, self._cds)
            nc = self.n_closure_rows
            self._Bc = np.zeros((nc + model.nv, 2))  # [0; Cᵀ]
            self._Bc[nc:] = self._C.T
            self._BcT = np.ascontiguousarray(self._Bc.T)
        else:
            zero_rows = [i for i in range(4) if np.all(tm.S[i] == 0.0)]
            lock = [model.getJointId(WRIST_JOINT_NAMES[i]) for i in zero_rows]
            q_ref = pin.neutral(model)
            rmodel = pin.buildReducedModel(model, lock, q_ref)
            rmodel.gravity = model.gravity
            self._model = rmodel
            self._data = rmodel.createData()
            self._cms, self._cds = tm.constraint_set(hold_forearm, self.alpha, hold_pose, rmodel)
            pin.initConstraintDynamics(rmodel, self._data, self._cms, self._cds)
            iq, iv = [], []
            for j in range(1, rmodel.njoints):
                jf = model.joints[model.getJointId(rmodel.names[j])]
                jr = rmodel.joints[j]
                if jf.nq != jr.nq:
                    raise ModelError("reduced model joints do not match the assembly")
                iq += list(range(jf.idx_q, jf.idx_q + jf.nq))
                iv += list(range(jf.idx_v, jf.idx_v + jf.nv))
            self._iq = np.array(iq)
            self._iv = np.array(iv)
            self._P_force_r = np.ascontiguousarray(self.P_force[self._iv])  # rows of τ kept
            self._nv_full = model.nv
        self._cd_list = list(self._cds)  # StdVec items are references; a list iterates fast
        self._rhs_cache: dict[tuple[tuple[int, ...], bytes], tuple[int, np.ndarray]] = {}
        self._solve = self._bound_solve()

    @property
    def model(self) -> pin.Model:
        """The Pinocchio model actually solved (the assembly, or its locked-joint reduction)."""
        return self._model

    def __call__(self, q: np.ndarray, v: np.ndarray, tau_r: np.ndarray) -> np.ndarray:
        """Full acceleration (22) at ``(q, v)`` under reduced generalised forces ``τ_r`` (20).

        The forces of this call are left in :attr:`lambda_c`. Non-finite results are returned
        as they are (the caller checks); use :meth:`acceleration` for a checked call.
        """
        if self.method == "constraint_dynamics":  # on the reduced model
            return self._solve(q, v, self._P_force_r @ tau_r)
        return self._solve(q, v, self.P_force @ tau_r)

    def damped(self, damp: np.ndarray) -> Callable[[np.ndarray, np.ndarray, np.ndarray],
                                                   np.ndarray]:
        """``f(q, v, τ_in) = self(q, v, τ_in - damp * (P⁺ v))`` with every operand bound.

        The hot path of the simulator's full route (four calls per RK4 step): the bound solve
        of :meth:`__call__` on the same forces, so the same bits (tested), without the method
        dispatch, the attribute look-ups and the extra Python frames of ``__call__``.
        :attr:`lambda_c` is set as ``__call__`` sets it.

        Args:
            damp: Reduced viscous damping (20) [N m s/rad, N s/m], ``τ_r = τ_in - damp P⁺ v``.
        """
        P_pinv, solve = self.P_pinv, self._solve
        # the reduced route solves on the kept rows, the others on the assembly's forces
        P_force = self._P_force_r if self.method == "constraint_dynamics" else self.P_force

        def damped(q: np.ndarray, v: np.ndarray, tau_in: np.ndarray) -> np.ndarray:
            return solve(q, v, P_force @ (tau_in - damp * (P_pinv @ v)))

        return damped

    def _bound_solve(self) -> Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray]:
        """The method's solve on joint forces (the assembly's; the reduced model's for the
        reduced route), with its operands bound. Sets :attr:`lambda_c`.

        ``kkt``: the closures-only solve gives Pinocchio's drift and Baumgarte terms (read off
        as ``γ = -J a``), then one KKT solve with the two coupling rows. ``kkt_update``: the
        closures-only solve, then the rank-2 update for the coupling rows. Reduced:
        ``constraintDynamics`` on the locked-joint model, scattered to the assembly's velocity.
        """
        model, cms, cds = self._model, self._cms, self._cds
        constraint_dynamics = pin.constraintDynamics
        if self.method == "kkt_update":
            dcl, Bc, BcT, C, Cq = self._data_cl, self._Bc, self._BcT, self._C, self._Cq
            nc = self.n_closure_rows
            al = self.alpha
            two_al, al_al = 2.0 * al, al * al
            qw = self.tm.q_wrist
            array = np.array
            # Pinocchio hands out internal references: the bound solve and the force view
            # follow every later factorisation of dcl (no attribute look-up per call)
            chol_solve, lam_cl = dcl.constraint_chol.solve, dcl.lambda_c

            def kkt_update(q: np.ndarray, v: np.ndarray, tau: np.ndarray) -> np.ndarray:
                a = constraint_dynamics(model, dcl, q, v, tau, cms, cds)
                X = chol_solve(Bc)  # [·; G Cᵀ] = K⁻¹ [0; Cᵀ]
                (a00, a01), (a10, a11) = (BcT @ X).tolist()  # C G Cᵀ (2x2)
                # r = C a + (2α C v + α² Cq q_w): the products as before, the 2-vector
                # arithmetic on floats (the same IEEE operations, fewer numpy calls)
                ca0, ca1 = (C @ a).tolist()
                cv0, cv1 = (C @ v).tolist()
                cq0, cq1 = (Cq @ q[qw]).tolist()
                r0 = ca0 + (two_al * cv0 + al_al * cq0)
                r1 = ca1 + (two_al * cv1 + al_al * cq1)
                det = a00 * a11 - a01 * a10
                d = X @ array(((a01 * r1 - a11 * r0) / det, (a10 * r0 - a00 * r1) / det))
                self.lambda_c = lam_cl - d[:nc]
                return a + d[nc:]

            return kkt_update
        if self.method == "kkt":
            data, J, g, Cm, Cqk = self._data, self._J, self._gamma, self._C, self._Cq
            dcl, nc, al, qwk = self._data_cl, self.n_closure_rows, self.alpha, self.tm.q_wrist
            get_jacobian, forward_dynamics = pin.getConstraintsJacobian, pin.forwardDynamics

            def kkt(q: np.ndarray, v: np.ndarray, tau: np.ndarray) -> np.ndarray:
                a_cl = constraint_dynamics(model, dcl, q, v, tau, cms, cds)
                J[:nc] = get_jacobian(model, dcl, cms, cds)
                g[:nc] = -(J[:nc] @ a_cl)
                g[nc:] = 2.0 * al * (Cm @ v) + al * al * (Cqk @ q[qwk])
                acc = forward_dynamics(model, data, q, v, tau, J, g, 0.0)
                self.lambda_c = data.lambda_c[:nc]
                return acc

            return kkt
        data, iq, iv, nv_full = self._data, self._iq, self._iv, self._nv_full
        zeros = np.zeros

        def reduced(q: np.ndarray, v: np.ndarray, tau: np.ndarray) -> np.ndarray:
            ar = constraint_dynamics(model, data, q[iq], v[iv], tau, cms, cds)
            out = zeros(nv_full)
            out[iv] = ar
            self.lambda_c = data.lambda_c
            return out

        return reduced

    def input_response(self, q: np.ndarray, v: np.ndarray, tau_r: np.ndarray,
                       B_r: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The accelerations as an affine map of an input: ``a(τ_r + B_r u) = a + X u``.

        The constrained dynamics are linear in the generalised forces (the KKT matrix depends
        on ``(q, v)`` only), so one call at ``τ_r`` and one solve with the factorised KKT
        matrix of that call give the map exactly: ``X = G F B_r`` with ``G`` the constrained
        inverse inertia (the lower block of ``K⁻¹``, Pinocchio's ``constraint_chol``) and
        ``F = P (PᵀP)⁻¹``. For ``method="kkt"`` the closures-only factorisation is used and
        the two coupling rows ``C = [0 Nᵀ]`` enter by the exact rank-2 update
        ``G = G_cl - G_cl Cᵀ (C G_cl Cᵀ)⁻¹ C G_cl`` (as in
        :class:`~tawex_pin.dynamics.held.HeldDynamics`).

        Args:
            q, v: State (24, 22), unchecked (the hot path; see :meth:`acceleration`).
            tau_r: Reduced generalised forces (20) of the point of evaluation.
            B_r: ``(20, m)`` input directions on the reduced forces.

        Returns:
            ``(a (22), X (22, m))``; :attr:`lambda_c` holds the forces at ``τ_r``. Non-finite
            results are returned as they are (the caller checks).
        """
        a = np.array(self(q, v, tau_r), copy=True)
        nc = self.n_closure_rows
        m, rhs = self._input_rhs(B_r)
        if self.method in ("kkt", "kkt_update"):
            Y = self._data_cl.constraint_chol.solve(rhs)[nc:]  # [G_cl F B_r, G_cl Cᵀ]
            GC = Y[:, m:]
            X = Y[:, :m] - GC @ np.linalg.solve(self._C @ GC, self._C @ Y[:, :m])
            return a, X
        X = np.zeros((self.tm.model.nv, m))
        X[self._iv] = self._data.constraint_chol.solve(rhs)[nc:]
        return a, X

    def _input_rhs(self, B_r: np.ndarray) -> tuple[int, np.ndarray]:
        """``(m, rhs)`` of :meth:`input_response`: the KKT right-hand side of the input
        directions (``[0; F B_r]``, with ``[0; Cᵀ]`` beside it for the coupling rows),
        built once per ``B_r`` (its content; a few kept) since it does not depend on the
        state. Pinocchio's solve reads it without writing (tested)."""
        B = np.asarray(B_r, dtype=float)
        key = (B.shape, B.tobytes())
        hit = self._rhs_cache.get(key)
        if hit is not None:
            return hit
        Tc = self.P_force @ B_r  # full-joint force directions (22 x m)
        m = Tc.shape[1]
        nc = self.n_closure_rows
        if self.method in ("kkt", "kkt_update"):
            rhs = np.zeros((nc + self._model.nv, m + 2))
            rhs[nc:, :m] = Tc
            rhs[nc:, m:] = self._C.T
        else:
            rhs = np.zeros((nc + self._model.nv, m))
            rhs[nc:] = Tc[self._iv]
        rhs.flags.writeable = False
        if len(self._rhs_cache) >= 8:
            self._rhs_cache.clear()
        self._rhs_cache[key] = (m, rhs)
        return m, rhs

    def acceleration(self, q: np.ndarray, v: np.ndarray, tau_r: np.ndarray | None = None
                     ) -> tuple[np.ndarray, np.ndarray]:
        """Checked call: ``(a (22), λ (n_closure_rows))``.

        Pinocchio's solvers return finite numbers even at an exact singularity, so this call
        checks the exo Jacobian first.

        Raises:
            DynamicsError: at a singular configuration, or for non-finite inputs or results.
        """
        q, v = _state(self.tm, q, v)
        tau_r = np.zeros(20) if tau_r is None else _vector("tau_r", tau_r, 20)
        rc = self.exo_jacobian_rcond(q)
        if rc < SINGULAR_RATIO:
            raise DynamicsError(f"singular configuration: exo Jacobian sigma_min/sigma_max = "
                                f"{rc:.3g}")
        a = np.array(self(q, v, tau_r), copy=True)
        lam = np.array(self.lambda_c, copy=True)
        if not (np.all(np.isfinite(a)) and np.all(np.isfinite(lam))):
            raise DynamicsError("non-finite accelerations: singular configuration")
        return a, lam

    def closure_residual(self) -> tuple[float, float]:
        """Largest translational [m] and rotational [rad] closure error of the last call."""
        pos = rot = 0.0
        for cd in self._cd_list:
            M = cd.c1Mc2
            t = M.translation
            w = pin.log3(M.rotation)
            pos = max(pos, math.sqrt(float(t @ t)))
            rot = max(rot, math.sqrt(float(w @ w)))
        return pos, rot

    def bound_residual(self) -> Callable[[], tuple[float, float]]:
        """:meth:`closure_residual` with its operands bound (the simulator's per-step check):
        the same products and square roots, so the same floats (tested), without the
        attribute look-ups, ``float`` conversions and ``max`` calls of each evaluation."""
        cd_list, log3, sqrt = self._cd_list, pin.log3, math.sqrt

        def residual() -> tuple[float, float]:
            pos = rot = 0.0
            for cd in cd_list:
                M = cd.c1Mc2
                t = M.translation
                w = log3(M.rotation)
                p = sqrt(t.dot(t))
                r = sqrt(w.dot(w))
                if p > pos:  # as max(pos, p): a NaN never replaces the running value
                    pos = p
                if r > rot:
                    rot = r
            return pos, rot

        return residual

    def exo_jacobian_rcond(self, q: np.ndarray) -> float:
        """``σ_min/σ_max`` of the LOCAL exo Jacobian at E2 on ``θ_e`` (singularity measure)."""
        tm = self.tm
        J = pin.computeFrameJacobian(tm.model, self._data_j, np.asarray(q, float),
                                     tm.frame_ids["E2"], pin.ReferenceFrame.LOCAL)[:, tm.v_exo]
        s = np.linalg.svd(J, compute_uv=False)
        return float(s[-1] / s[0]) if s[0] > 0 else 0.0

    def exo_jacobian_regular(self, q: np.ndarray, rcond_min: float) -> bool:
        """True when :meth:`exo_jacobian_rcond` at ``q`` is certainly at least ``rcond_min``.

        The cheap sufficient test of :meth:`HeldDynamics.exo_jacobian_regular
        <tawex_pin.dynamics.held.HeldDynamics.exo_jacobian_regular>` on the full model (the
        simulator's per-tick guard and the muscle input's check, instead of an SVD each;
        :class:`~tawex_pin.dynamics.regularity.RegularityProof`). False means "not proven"
        (near-singular or not finite): the caller then decides with
        :meth:`exo_jacobian_rcond`, so a guard written ``regular or rcond >= bound`` takes
        the decision of the SVD alone.

        Args:
            q: Configuration (24).
            rcond_min: The bound on ``σ_min/σ_max`` (in [0, 1)).
        """
        tm = self.tm
        J = pin.computeFrameJacobian(tm.model, self._data_j, np.asarray(q, float),
                                     tm.frame_ids["E2"], pin.ReferenceFrame.LOCAL)[:, tm.v_exo]
        return self._regular(J, rcond_min)
