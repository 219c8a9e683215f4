"""Newton continuation of the loop closure for a population of parameter sets (Eq. 3, 12-13).

:func:`~tawex_pin.kinematics.closure.solve_closure_grid` with ``method="newton"`` solves the
closure ``T_E1,E2(θ_e) = T_A1,A2(θ_a)`` (Eq. 3) of ONE parameter set over a grid by
continuation: a seed at the neutral pose, a sequential march along FE, then along RUD, each
step a first-order predictor (``∂θ_e/∂θ_a = J_e^{-1} J_w``, Eq. 12-13) and Newton. The cost
of one grid is the Python and numpy overhead of many small sequential batches, so a design
population paid it once per member. :func:`newton_grids` runs the SAME continuation for all
members at once: the same seed, sweep order, sub-steps, predictor and Newton (step limit,
iteration counts, convergence tests) per point, every numpy operation over the points of all
members, the parameters of each point gathered from stacked arrays. Each operation that
involves a parameter is the one of the single route with the constant operand replaced by its
per-point copy (``A @ C`` by ``A @ C[idx]``, ``einsum("...ij,j")`` by ``einsum("...ij,...j")``),
which numpy evaluates with the same per-matrix kernels, so each member's grid is its single
grid bit for bit (a test compares them, with members outside the closed-form structure and
members with points out of reach). Where the single route couples the points of one batch
(a ``LinAlgError`` of one batched solve zeroes the step of the whole batch, the number of
sub-steps is the batch's largest), the coupling here is per member, as there.

Newton leaves a converged point out of its next iterations (the single route gives it a zero
step and recomputes its frames at the same angles: the same numbers). The one case where
that differs: the single route's solve also factorises the converged points' matrices, so an
EXACTLY singular one (a zero pivot, which raises) would zero the steps of its whole batch; a
zero pivot needs exact cancellation in a Jacobian of sines and cosines and has not been seen.

This is the route for exoskeletons outside the closed form's structure (``R_2 .. R_6 != I``,
:mod:`.closed_form`), and the Newton reference the closed form is checked against.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from ..checks import warn_outside_range
from ..description.params import EXO_JOINT_AXES, Params
from ..exceptions import ClosureError, ParameterError
from ..rotations import (
    AXIS_ROT,
    AXIS_VEC,
    cross3,
    local_columns,
    log3,
    right_jacobian_inv,
    rot_x,
    rot_z,
)
from .closure import (
    ELBOW_RAISED_GUESS,
    RESIDUAL_TOL,
    ClosureGrid,
    _check_not_singular,
    _grid_axis,
    _nearest,
    _within_limits,
    clipped_step,
    closed_form_grids,
    coarse_indices,
    limited_step,
    resolve_closure_method,
    solve_closure,
    wrap_angles,
)
from .exo import identity_rotations, is_regular

__all__ = ["newton_grids", "solve_closure_grids"]


@dataclass(frozen=True, eq=False)
class _Stack:
    """The parameters of ``W`` members as arrays with a leading member axis.

    Attributes:
        T: ``(W, 7, 3)`` exo translations ``d_1 .. d_7`` [m].
        R: ``(W, 7, 3, 3)`` exo constant rotations ``R_1 .. R_7`` [-].
        ident: per ``R_1 .. R_6``, whether it is exactly the identity for every member
            (:func:`~tawex_pin.kinematics.exo.identity_rotations`: the frames skip it).
        lower: ``(W, 6)`` exo joint lower limits [rad].
        upper: ``(W, 6)`` exo joint upper limits [rad].
        S: ``(W, 4, 2)`` wrist coupling maps of Eq. 33 [-].
        d_S: ``(W, 3, 3)`` wrist translations ``d_S1, d_S2, d_S3`` [m].
        R_S: ``(W, 3, 3, 3)`` wrist rotations ``R_S1, R_S2, R_S3`` [-].
    """

    T: np.ndarray
    R: np.ndarray
    ident: tuple[bool, ...]
    lower: np.ndarray
    upper: np.ndarray
    S: np.ndarray
    d_S: np.ndarray
    R_S: np.ndarray

    @classmethod
    def of(cls, members: Sequence[Params]) -> _Stack:
        """Stack the exoskeletons and wrists of ``members`` (one row each)."""
        ex = [p.exo for p in members]
        wr = [p.wrist for p in members]
        R = np.array([e.rotations for e in ex], dtype=float)
        ident = tuple(all(f) for f in zip(*(identity_rotations(r) for r in R), strict=True))
        return cls(T=np.array([e.translations for e in ex], dtype=float), R=R, ident=ident,
                   lower=np.array([e.joint_lower for e in ex], dtype=float),
                   upper=np.array([e.joint_upper for e in ex], dtype=float),
                   S=np.array([w.coupling for w in wr], dtype=float),
                   d_S=np.array([[w.d_S1, w.d_S2, w.d_S3] for w in wr], dtype=float),
                   R_S=np.array([[w.R_S1, w.R_S2, w.R_S3] for w in wr], dtype=float))


class _Points:
    """The parameters of ``N`` points (each of one member), gathered once per batch.

    Every array has the leading point axis; the arrays are contiguous, each the per-point copy
    of the constant operand of :func:`~tawex_pin.kinematics.exo.exo_joint_frames` or of the
    wrist chain (:mod:`.wrist`) it replaces.
    """

    __slots__ = ("R", "RS", "S", "ST", "T", "dS", "ident", "member")

    def __init__(self, st: _Stack, member: np.ndarray) -> None:
        self.member = member
        self.ident = st.ident
        self.T = [np.ascontiguousarray(st.T[member, i, :, None]) for i in range(7)]
        self.R: list[np.ndarray | None] = [  # (an identity is skipped, never gathered)
            None if i < 6 and st.ident[i] else np.ascontiguousarray(st.R[member, i])
            for i in range(7)]
        self.S = st.S[member]
        self.ST = np.ascontiguousarray(np.swapaxes(self.S, -1, -2))
        self.dS = [np.ascontiguousarray(st.d_S[member, i]) for i in range(3)]
        self.RS = [np.ascontiguousarray(st.R_S[member, i]) for i in range(3)]

    def take(self, sel: np.ndarray) -> _Points:
        """The points ``sel`` (an index or boolean array)."""
        out = object.__new__(_Points)
        out.member = self.member[sel]
        out.ident = self.ident
        out.T = [a[sel] for a in self.T]
        out.R = [None if a is None else a[sel] for a in self.R]
        out.S, out.ST = self.S[sel], self.ST[sel]
        out.dS = [a[sel] for a in self.dS]
        out.RS = [a[sel] for a in self.RS]
        return out


# --------------------------------------------------------------------------------------------
# per-point kinematics: the operations of exo.py / wrist.py with gathered parameters
# --------------------------------------------------------------------------------------------


_Frames = tuple[list[np.ndarray], np.ndarray, np.ndarray, np.ndarray]


def _exo_frames(P: _Points, theta_e: np.ndarray) -> _Frames:
    """:func:`~tawex_pin.kinematics.exo.exo_joint_frames` (Table 1) of ``(N, 6)`` angles, with
    the rotations of L1..L6 as a list (not stacked: :func:`_jacobian` reads them one by one).

    Returns:
        ``(R_L, p_L, R_E2, p_E2)``: six ``(N, 3, 3)``, ``(N, 6, 3)`` [m], ``(N, 3, 3)``,
        ``(N, 3)`` [m].
    """
    shape = theta_e.shape[:-1]
    R = np.broadcast_to(np.eye(3), (*shape, 3, 3))
    p = np.zeros((*shape, 3))
    Rs, ps = [], []
    for i in range(6):
        p = p + (R @ P.T[i])[..., 0]
        Rc = P.R[i]
        if Rc is not None:  # (None: an identity, R @ I is R: exo.identity_rotations)
            R = R @ Rc
        R = R @ AXIS_ROT[EXO_JOINT_AXES[i]](theta_e[..., i])
        Rs.append(R)
        ps.append(p)
    p_e2 = p + (R @ P.T[6])[..., 0]
    R_7 = P.R[6]
    assert R_7 is not None  # (R_7: always gathered)
    R_e2 = R @ R_7
    return Rs, np.stack(ps, axis=-2), R_e2, p_e2


def _take(f: _Frames, sel: np.ndarray) -> _Frames:
    return [r[sel] for r in f[0]], f[1][sel], f[2][sel], f[3][sel]


def _jacobian(f: _Frames) -> np.ndarray:
    """:func:`~tawex_pin.kinematics.exo._exo_jacobian_from_frames` (the same operations):
    the LOCAL ``(N, 6, 6)`` exo Jacobian at E2."""
    R_L, p_L, R_e2, p_e2 = f
    axes = np.stack([R_L[i] @ AXIS_VEC[EXO_JOINT_AXES[i]] for i in range(6)], axis=-2)
    v = cross3(axes, p_e2[..., None, :] - p_L)
    return local_columns(R_e2, v, axes)


def _wrist_chain(P: _Points, theta_a: np.ndarray):
    """The chain of :mod:`.wrist` (Eq. 31-33) of ``(N, 2)`` wrist configurations."""
    q = (theta_a[..., None, :] @ P.ST)[..., 0, :]  # S θ_a (Eq. 33)
    shape = q.shape[:-1]
    R1 = P.RS[0] @ rot_z(q[..., 0])
    p1 = P.dS[0]
    R2 = R1 @ rot_x(q[..., 1])
    p3 = p1 + np.einsum("...ij,...j->...i", R2, P.dS[1])
    R3s = R2 @ P.RS[1]
    R3 = R3s @ rot_z(q[..., 2])
    R4 = R3 @ rot_x(q[..., 3])
    p_a2 = p3 + np.einsum("...ij,...j->...i", R4, P.dS[2])
    R_a2 = R4 @ P.RS[2]
    axes = np.stack([P.RS[0][..., :, 2] * np.ones((*shape, 1)), R1[..., :, 0],
                     R3s[..., :, 2], R3[..., :, 0]], axis=-2)
    origins = np.stack([p1, p1, p3, p3], axis=-2)
    return R_a2, p_a2, axes, origins


def _wrist_transform(P: _Points, theta_a: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    R, p, _, _ = _wrist_chain(P, theta_a)
    return R, p


def _wrist_jacobian(P: _Points, theta_a: np.ndarray) -> np.ndarray:
    """LOCAL wrist Jacobian ``(N, 6, 2)`` of :func:`~tawex_pin.kinematics.wrist_jacobian`."""
    return _wrist_jacobian_of_chain(P, _wrist_chain(P, theta_a))


def _wrist_jacobian_of_chain(P: _Points, chain) -> np.ndarray:
    R_a2, p_a2, w, origins = chain
    v = cross3(w, p_a2[..., None, :] - origins)
    return local_columns(R_a2, v, w) @ P.S


def _exo_jacobian(P: _Points, theta_e: np.ndarray) -> np.ndarray:
    return _jacobian(_exo_frames(P, theta_e))


def _residual_vec(P: _Points, R_t, p_t, theta_e):
    frames = _exo_frames(P, theta_e)
    phi = log3(np.swapaxes(R_t, -1, -2) @ frames[2])
    return np.concatenate([frames[3] - p_t, phi], axis=-1), frames, phi


def _solve_per_member(member: np.ndarray, A: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``solve(A, b)`` batched; where it raises (an exactly singular matrix), the solution of
    each member whose batch holds one is zero, as the single route's batch (one member)."""
    try:
        return np.linalg.solve(A, b)
    except np.linalg.LinAlgError:
        out = np.zeros(b.shape)  # (A: (N, n, n), b: (N, n, k))
        for m in np.unique(member):
            sel = member == m
            try:
                out[sel] = np.linalg.solve(A[sel], b[sel])
            except np.linalg.LinAlgError:
                pass
        return out


def _newton(P: _Points, theta_a: np.ndarray, theta_e: np.ndarray, max_iter: int,
            tol: float = RESIDUAL_TOL, need_J: bool = False,
            target: tuple[np.ndarray, np.ndarray] | None = None
            ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray | None]:
    """The Newton corrector of :func:`~tawex_pin.kinematics.closure._newton` (no damping):
    ``(theta_e, residual, converged, J_e)``, ``J_e`` (the exo Jacobian at ``theta_e``, from
    the last frames of each point) only with ``need_J``. ``target``: ``_wrist_transform(P,
    theta_a)`` when the caller has it.

    A point whose residual is at most ``tol`` takes no further step (there: a zero step,
    its frames recomputed at the same angles; here it is left out of the next iteration,
    which gives the same numbers), so each iteration works on the points still active.
    """
    R_t, p_t = _wrist_transform(P, theta_a) if target is None else target
    th = np.array(theta_e, dtype=float, copy=True)
    e, frames, phi = _residual_vec(P, R_t, p_t, th)
    res = np.linalg.norm(e, axis=-1)
    idx = np.arange(th.shape[0])  # the points of e, frames, phi
    J_out = np.empty((th.shape[0], 6, 6)) if need_J else None
    Q = P
    for _ in range(max_iter):
        act = res[idx] > tol
        if not np.any(act):
            break
        if not np.all(act):  # drop the converged points
            if J_out is not None:
                J_out[idx[~act]] = _jacobian(_take(frames, ~act))
            idx, e, phi = idx[act], e[act], phi[act]
            frames = _take(frames, act)
            Q = Q.take(act)
        J = _jacobian(frames)  # LOCAL at E2
        A = np.concatenate([frames[2] @ J[..., :3, :], right_jacobian_inv(phi) @ J[..., 3:, :]],
                           axis=-2)
        step = -_solve_per_member(Q.member, A, e[..., None])[..., 0]
        t = th[idx] + clipped_step(step)
        th[idx] = t
        e, frames, phi = _residual_vec(Q, R_t[idx], p_t[idx], t)
        res[idx] = np.linalg.norm(e, axis=-1)
    if J_out is not None:
        J_out[idx] = _jacobian(frames)
    return th, res, res <= tol * 100, J_out


def _seed_newton(P: _Points, theta_e: np.ndarray, max_iter: int, damping: float,
                 tol: float = RESIDUAL_TOL) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The damped Newton of the seed (:func:`~tawex_pin.kinematics.closure._seed`: at
    ``θ_a = 0``, Levenberg-Marquardt steps ``(AᵀA + λI)^{-1} Aᵀ e``) of one point per member.

    Returns ``(theta_e, residual, converged)``, or ``None`` where the single route would take
    its exception path (a batched solve that raises): the caller then runs that route.
    """
    theta_a = np.zeros((theta_e.shape[0], 2))
    R_t, p_t = _wrist_transform(P, theta_a)
    th = np.array(theta_e, dtype=float, copy=True)
    e, frames, phi = _residual_vec(P, R_t, p_t, th)
    res = np.linalg.norm(e, axis=-1)
    eye = np.eye(6)
    for _ in range(max_iter):
        active = res > tol
        if not np.any(active):
            break
        J = _jacobian(frames)
        A = np.concatenate([frames[2] @ J[..., :3, :], right_jacobian_inv(phi) @ J[..., 3:, :]],
                           axis=-2)
        At = np.swapaxes(A, -1, -2)
        H = At @ A + damping * eye
        step = -np.linalg.solve(H, (At @ e[..., None]))[..., 0]
        th = th + limited_step(step, active)
        e, frames, phi = _residual_vec(P, R_t, p_t, th)
        res = np.linalg.norm(e, axis=-1)
    return th, res, res <= tol * 100


def _seeds(st: _Stack, params_list: Sequence[Params], theta_a: np.ndarray
           ) -> list[tuple[np.ndarray, float] | ClosureError]:
    """``solve_closure(params, theta_a, method="newton")`` of every member: ``(theta_e,
    residual)`` or the error it raises.

    At ``θ_a = 0`` (the grid holds the neutral pose) the first damped Newton of the seeds runs
    for all members at once (:func:`_seed_newton`); a member it leaves unconverged (the single
    route retries with more damping), or any ``θ_a != 0`` (a march after the seed), or a
    batched solve that raises, takes :func:`~tawex_pin.kinematics.closure.solve_closure`
    itself, as does a member that fails a check (to raise its exact error).
    """
    W = len(params_list)

    def single(m: int) -> tuple[np.ndarray, float] | ClosureError:
        try:
            sol = solve_closure(params_list[m], theta_a, method="newton")
        except ClosureError as exc:
            return exc
        return sol.theta_e, sol.residual

    if not np.array_equal(theta_a, np.zeros(2)):
        return [single(m) for m in range(W)]
    P = _Points(st, np.arange(W))
    try:
        th, res, ok = _seed_newton(P, np.broadcast_to(ELBOW_RAISED_GUESS, (W, 6)), 60, 1e-6)
    except np.linalg.LinAlgError:
        return [single(m) for m in range(W)]
    frames = _exo_frames(P, th)
    raised = frames[1][..., 2, 2] > 0.0  # closure._elbow_raised
    J = _jacobian(frames)
    out: list[tuple[np.ndarray, float] | ClosureError] = []
    for m, p in enumerate(params_list):
        if not (ok[m] and raised[m]):
            out.append(single(m))
            continue
        r = float(res[m])
        try:  # solve_closure's checks after the march (none here: θ_a = 0 is the seed)
            _check_not_singular(J[m], theta_a, r)
            t = _within_limits(p, theta_a, th[m], r)
        except ClosureError:
            out.append(single(m))
            continue
        warn_outside_range(f"closure at theta_a = {np.degrees(theta_a).round(4).tolist()} deg",
                           theta_a, p.wrist.rud_range, p.wrist.fe_range, stacklevel=4)
        out.append((t, r))
    return out


def _same_bits(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Per row of ``(N, 2)`` float arrays: the same bytes (``-0.0`` is not ``0.0``)."""
    out: np.ndarray = np.all(a.view(np.int64) == b.view(np.int64), axis=-1)
    return out


def _march(P: _Points, W: int, ta_from: np.ndarray, ta_to: np.ndarray, th_from: np.ndarray,
           J_from: np.ndarray, Jw_from: np.ndarray, have_w: np.ndarray, max_step: float
           ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """:func:`~tawex_pin.kinematics.closure._march` of every member's batch at once:
    ``(theta_e, residual, converged, J_e, J_w, exact)``.

    ``J_from`` is the exo Jacobian at ``th_from`` (``_exo_jacobian(P, th_from)``: the one the
    march that solved those points returned, the same numbers); the returned ``J_e`` is the
    one at ``theta_e``, from the last Newton's frames. ``Jw_from`` is the wrist Jacobian at
    ``ta_from`` where ``have_w`` (a march's, see below), the first predictor's; the returned
    ``J_w`` is the one at each point's last ``θ_a``, ``exact`` where that has the bytes of
    ``ta_to`` (``a + (b - a)`` is ``b`` on usual grids, not always). The number of sub-steps
    is each member's own (its batch's largest ``|Δθ_a|`` over ``max_step``); a point takes
    its member's sub-steps and is left alone after them.
    """
    dmax = np.zeros(W)
    np.maximum.at(dmax, P.member, np.max(np.abs(ta_to - ta_from), axis=-1))
    n_m = np.maximum(1.0, np.ceil(dmax / max_step))
    n = n_m[P.member][:, None]  # (N, 1) sub-steps of each point
    th = th_from
    ok = np.ones(th.shape[:-1], bool)
    res = np.zeros(th.shape[:-1])
    d_ta = ta_to - ta_from
    J = J_from  # at th; then each Newton's (closure._march: the same numbers)
    k_max = int(np.max(n_m[P.member]))
    prev, J_w_next = None, None
    Jw_to = np.empty((th.shape[0], 6, 2))
    ta_last = np.empty(ta_to.shape)
    for k in range(1, k_max + 1):
        sel = np.nonzero(n[:, 0] >= k)[0]
        if sel.size == n.shape[0]:  # every point (the usual case: one grid step for all)
            Q, a0, dd, nn, t, J_e = P, ta_from, d_ta, n, th, J
        else:
            Q, a0, dd, nn, t, J_e = (P.take(sel), ta_from[sel], d_ta[sel], n[sel], th[sel],
                                     J[sel])
        ta0 = a0 + dd * ((k - 1) / nn)
        ta1 = a0 + dd * (k / nn)
        if prev is None or J_w_next is None:  # k = 1 (Q is P): the given ones where exact
            use = have_w & _same_bits(ta0, a0)
            if np.all(use):
                J_w = Jw_from
            else:
                J_w = Jw_from.copy()
                rest = np.nonzero(~use)[0]
                J_w[rest] = _wrist_jacobian(Q.take(rest), ta0[rest])
        else:  # the previous step's, at its ta1 (this ta0: the same expression and numbers)
            J_w = J_w_next if sel.size == prev.size else J_w_next[np.searchsorted(prev, sel)]
        dth = _solve_per_member(Q.member, J_e, J_w @ (ta1 - ta0)[..., None])[..., 0]
        dth = np.where(np.isfinite(dth), dth, 0.0)
        chain = _wrist_chain(Q, ta1)  # the hand pose for Newton, the next step's J_w
        J_w_next = _wrist_jacobian_of_chain(Q, chain)
        Jw_to[sel], ta_last[sel] = J_w_next, ta1
        prev = sel
        t, r, ok_k, J_n = _newton(Q, ta1, t + dth, max_iter=8, need_J=True,
                                  target=(chain[0], chain[1]))
        assert J_n is not None
        if Q is P:
            th, res, J = t, r, J_n
            ok &= ok_k & (r <= 1e-10)
        else:
            th, J = th.copy(), J.copy()
            th[sel], res[sel], J[sel] = t, r, J_n
            ok[sel] &= ok_k & (r <= 1e-10)
    return th, res, ok, J, Jw_to, _same_bits(ta_last, ta_to)


# --------------------------------------------------------------------------------------------
# the grids
# --------------------------------------------------------------------------------------------

Cell = Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]


def _continuation(st: _Stack, alive: np.ndarray, TH: np.ndarray, RES: np.ndarray,
                  OK: np.ndarray, JE: np.ndarray, JW: np.ndarray, HW: np.ndarray,
                  TA: np.ndarray, rud: np.ndarray, fe: np.ndarray, i0: int, j0: int,
                  max_step: float) -> None:
    """The sweeps of :func:`~tawex_pin.kinematics.closure.solve_closure_grid` (FE in the
    column ``j0``, coarse then fill; then RUD over all rows) for the members ``alive``, whose
    seed at ``(i0, j0)`` is set; fills ``TH, RES, OK`` ``(W, n_fe, n_rud, ...)``, the exo
    Jacobians ``JE`` ``(W, n_fe, n_rud, 6, 6)`` at the solved points and the wrist Jacobians
    ``JW`` ``(W, n_fe, n_rud, 6, 2)`` at the grid's ``θ_a`` where ``HW`` in place."""
    W = TH.shape[0]
    members = np.nonzero(alive)[0]

    def run(mem: np.ndarray, src: tuple[np.ndarray, np.ndarray],
            dst: tuple[np.ndarray, np.ndarray]) -> np.ndarray:
        P = _Points(st, mem)
        th, res, ok, J, J_w, exact = _march(P, W, TA[src], TA[dst], TH[(mem, *src)],
                                            JE[(mem, *src)], JW[(mem, *src)],
                                            HW[(mem, *src)], max_step)
        RES[(mem, *dst)] = res
        good = (mem[ok], dst[0][ok], dst[1][ok])
        TH[good], JE[good], OK[good] = th[ok], J[ok], True
        JW[good], HW[good] = J_w[ok], exact[ok]
        return ok

    def sweep(n_moving: int, start: int, rows: np.ndarray, cell: Cell) -> None:
        for direction in (1, -1):
            last = np.full((members.size, rows.size), start)
            k = start
            while 0 <= k + direction < n_moving:
                nxt = k + direction
                mem = np.broadcast_to(members[:, None], last.shape)
                src = cell(last, np.broadcast_to(rows, last.shape))
                live = OK[(mem, *src)]
                if not np.any(live):
                    break
                src = (src[0][live], src[1][live])
                dst = cell(np.full(src[0].shape, nxt),
                           np.broadcast_to(rows, last.shape)[live])
                ok = run(mem[live], src, dst)
                wm, wl = np.nonzero(live)
                last[wm[ok], wl[ok]] = nxt
                k = nxt

    def coarse_then_fill(values: np.ndarray, start: int, rows: np.ndarray, cell: Cell
                         ) -> None:
        n = values.size
        coarse = coarse_indices(values, start)
        sweep(coarse.size, int(np.searchsorted(coarse, start)), rows,
              lambda k, r: cell(coarse[np.asarray(k).astype(int)], r))
        rest = np.setdiff1d(np.arange(n), coarse)
        if rest.size == 0:
            return
        M_, R_, K_ = np.meshgrid(members, rows, rest, indexing="ij")
        M_, R_, K_ = M_.ravel(), R_.ravel(), K_.ravel()
        shp = (rows.size, coarse.size)
        ok_c = OK[(members[:, None, None], *cell(np.broadcast_to(coarse, shp),
                                                 np.broadcast_to(rows[:, None], shp)))]
        dist = np.abs(values[K_][:, None] - values[coarse][None, :])
        line = np.searchsorted(rows, R_) if rows.size > 1 else np.zeros(R_.size, int)
        mpos = np.searchsorted(members, M_)
        dist = np.where(ok_c[mpos, line], dist, np.inf)
        best = np.argmin(dist, axis=1)
        have = np.isfinite(dist[np.arange(dist.shape[0]), best])
        if not np.any(have):
            return
        run(M_[have], cell(coarse[best[have]], R_[have]), cell(K_[have], R_[have]))

    # 1) along FE in the column nearest RUD = 0
    coarse_then_fill(fe, i0, np.array([j0]), lambda k, r: (np.asarray(k, int),
                                                            np.broadcast_to(r, np.shape(k))))
    # 2) outward over RUD, all FE rows at once
    sweep(rud.size, j0, np.arange(fe.size),
          lambda k, r: (r, np.broadcast_to(k, r.shape).astype(int)))


def newton_grids(params_list: Sequence[Params], rud: np.ndarray, fe: np.ndarray,
                 max_step: float = math.radians(2.0)) -> list[ClosureGrid | ClosureError]:
    """Newton-continuation closure grids (Eq. 3) of a population, all members at once.

    Each member's grid is the one of ``solve_closure_grid(params, rud, fe, max_step,
    method="newton")`` (bit for bit: the same operations per point, see the module
    docstring), whatever the member's structure (``R_2 .. R_6`` need not be ``I``). The seed
    of each member is :func:`~tawex_pin.kinematics.closure.solve_closure` at the grid point
    nearest the neutral pose (one small Newton per member); every continuation step after it
    is one batch over all members. The singularity test (``σ_min/σ_max`` of ``J_e`` below
    ``SINGULAR_RATIO``), the input Jacobian ``J_eps_u`` (Eq. 12-13) and the joint limits are
    those of the single route.

    Args:
        params_list: The parameter sets (any exoskeleton and wrist each).
        rud: 1-D increasing RUD values [rad].
        fe: 1-D increasing FE values [rad].
        max_step: Largest continuation step [rad].

    Returns:
        One entry per member, in order: its :class:`~tawex_pin.kinematics.ClosureGrid`, or
        the :class:`~tawex_pin.exceptions.ClosureError` that ``solve_closure_grid`` raises for
        it (the neutral grid point cannot be closed).

    Raises:
        ParameterError: bad grid axes, an empty list or a ``max_step`` that is not a positive
            number.
    """
    rud = _grid_axis("rud", rud)
    fe = _grid_axis("fe", fe)
    if not params_list:
        raise ParameterError("params_list", "no parameter sets (empty sequence)")
    if not (max_step > 0 and math.isfinite(max_step)):
        raise ParameterError("max_step", f"must be a positive number of rad, got {max_step}")
    W, n_fe, n_rud = len(params_list), fe.size, rud.size
    TH = np.full((W, n_fe, n_rud, 6), np.nan)
    RES = np.full((W, n_fe, n_rud), np.inf)
    OK = np.zeros((W, n_fe, n_rud), bool)
    j0, i0 = _nearest(rud, 0.0), _nearest(fe, 0.0)
    st = _Stack.of(params_list)
    errors: dict[int, ClosureError] = {}
    # (as solve_closure_grid: the seed's own march, if any, uses the default step)
    for m, s0 in enumerate(_seeds(st, params_list, np.array([rud[j0], fe[i0]]))):
        if isinstance(s0, ClosureError):
            errors[m] = s0
        else:
            TH[m, i0, j0], RES[m, i0, j0], OK[m, i0, j0] = s0[0], s0[1], True
    TA = np.stack(np.meshgrid(rud, fe), axis=-1)  # (n_fe, n_rud, 2) as [rud, fe]
    alive = np.ones(W, bool)
    alive[list(errors)] = False
    # the exo Jacobians at the solved points: each march's own (at the angles it stored)
    JE = np.full((W, n_fe, n_rud, 6, 6), np.nan)
    # and the wrist Jacobians at the grid's θ_a where a march gave them (HW)
    JW = np.full((W, n_fe, n_rud, 6, 2), np.nan)
    HW = np.zeros((W, n_fe, n_rud), bool)
    if np.any(alive):
        seeded = np.nonzero(alive)[0]
        JE[seeded, i0, j0] = _exo_jacobian(_Points(st, seeded), TH[seeded, i0, j0])
        _continuation(st, alive, TH, RES, OK, JE, JW, HW, TA, rud, fe, i0, j0, max_step)
    # singularity check and Jacobian for the converged points (solve_closure_grid's:
    # exo_jacobian at TH, the numbers of JE)
    J_eps = np.full((W, n_fe, n_rud, 2, 2), np.nan)
    if np.any(OK):
        okidx = np.argwhere(OK)
        P = _Points(st, okidx[:, 0])
        J_e = JE[OK]
        nonsing = is_regular(J_e)  # (the verdict of sigma_ratio(J_e) >= SINGULAR_RATIO)
        J_w = JW[OK]  # (_wrist_jacobian(P, TA[...]): the same numbers) where HW, else:
        rest = np.nonzero(~HW[OK])[0]
        if rest.size:
            J_w[rest] = _wrist_jacobian(P.take(rest), TA[okidx[rest, 1], okidx[rest, 2]])
        sol = np.full((J_e.shape[0], 6, 2), np.nan)
        sol[nonsing] = np.linalg.solve(J_e[nonsing], J_w[nonsing])
        J_eps[OK] = sol[:, :2, :]
        bad = okidx[~nonsing]
        OK[bad[:, 0], bad[:, 1], bad[:, 2]] = False
    TH = np.where(OK[..., None], wrap_angles(np.nan_to_num(TH)), np.nan)
    lo, hi = st.lower[:, None, None, :], st.upper[:, None, None, :]
    OK &= ~np.any((TH < lo - 1e-12) | (TH > hi + 1e-12), axis=-1)
    TH[~OK] = np.nan
    J_eps[~OK] = np.nan
    return [errors[m] if m in errors else
            ClosureGrid(rud=rud, fe=fe, theta_e=TH[m], residual=RES[m], valid=OK[m],
                        J_eps_u=J_eps[m]) for m in range(W)]


def solve_closure_grids(params_list: Sequence[Params], rud: np.ndarray, fe: np.ndarray,
                        max_step: float = math.radians(2.0), method: str = "auto"
                        ) -> list[ClosureGrid]:
    """Closure grids of a population by ``method``, each as :func:`solve_closure_grid` gives it.

    Per member the method resolves as in
    :func:`~tawex_pin.kinematics.closure.resolve_closure_method`; the closed-form members are
    solved by one :func:`~tawex_pin.kinematics.closure.closed_form_grids` call, the Newton
    members by one :func:`newton_grids` call (Eq. 3, 12-13). As in ``closed_form_grids``, a
    member none of whose points closes (for Newton: whose neutral grid point cannot be closed)
    gets its all-invalid grid (``theta_e`` NaN, ``residual`` inf) instead of the error.

    Args:
        params_list: The parameter sets.
        rud: 1-D increasing RUD values [rad].
        fe: 1-D increasing FE values [rad].
        max_step: Largest continuation step [rad] (Newton).
        method: ``"auto"``, ``"closed_form"`` or ``"newton"``.

    Raises:
        ParameterError: bad grid axes, an empty list, or a method that is unknown or does not
            apply to some member.
    """
    rud = _grid_axis("rud", rud)
    fe = _grid_axis("fe", fe)
    if not params_list:
        raise ParameterError("params_list", "no parameter sets (empty sequence)")
    how = [resolve_closure_method(p, method) for p in params_list]
    out: list[ClosureGrid | None] = [None] * len(params_list)
    for name in ("closed_form", "newton"):
        ks = [k for k, h in enumerate(how) if h == name]
        if not ks:
            continue
        sub = [params_list[k] for k in ks]
        grids = closed_form_grids(sub, rud, fe) if name == "closed_form" else \
            newton_grids(sub, rud, fe, max_step)
        for k, g in zip(ks, grids, strict=True):
            out[k] = g if isinstance(g, ClosureGrid) else ClosureGrid.all_invalid(rud, fe)
    return [g for g in out if g is not None]
