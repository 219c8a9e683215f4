"""Variable-projection Newton for the ``F_Θ`` regression (paper Eq. 36, 39, 41-45).

The residual of :meth:`~.models.ConstraintModel.evaluate` is ``F_Θ = F_Θ,1(Φ) + G(Φ) c`` with
``Φ = Φ(p_Θ,1)`` (Eq. 42) and ``c = p_Θ[3:]`` the coefficients of Eq. 44: linear in ``c``. So
the cost of the fit (data residuals plus the Eq. 45 penalty ``½ Σ sinh¹⁰(c_C,j p_Θ,j)``),

    ``C(p_Θ,1, c) = ½ |F_Θ,1 + G c|² + ½ Σ_j sinh¹⁰(c_C,j p_Θ,j)``,

is, for a fixed ``p_Θ,1``, a strictly convex function of ``c`` (a least-squares quadratic plus
convex penalty terms), whose minimiser ``c*(p_Θ,1)`` a few 6×6 Newton steps find. What is
left is the reduced cost ``φ(p_Θ,1) = C(p_Θ,1, c*(p_Θ,1))`` of the three rotation parameters
(variable projection). Its gradient is exact by the envelope theorem,
``∇φ = ∂C/∂p_Θ,1 (p_Θ,1, c*)``, from the analytic Jacobian of the model. A trust-region
Newton iteration minimises ``φ`` (3×3 subproblem solved exactly, indefinite Hessians allowed;
a step is accepted only on a cost decrease): the Hessian is the forward difference of the
exact gradient (three more evaluations) at the start, after a poorly predicted step and to
confirm convergence, and a symmetric rank-one secant update after every other step.

Why not Gauss-Newton (the plain LM route): on the Sec. 6.1 recordings the residual is not
small compared with the curvature along the weakly determined directions, and the neglected
second-order term ``Σ r_i ∇²r_i`` (mostly the coupling ``Σ r_i ∂G_i/∂p_Θ,1`` between the
rotation and the coefficients, plus the rotation-rotation block) is larger than ``JᵀJ`` there:
on the slowest recording of the identification benchmark the Gauss-Newton fixed point is
unstable (local rate 2.4e3 > 1) and LM crawls along the valley, stopping at its 500-evaluation
limit (2748 evaluations to meet its tolerances). The exact reduced Hessian converges
quadratically. :func:`~.fit.fit_constraint` finishes with the same
``least_squares(method="lm")`` run as before, started from this point, so the stopping tests are
today's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .constraint_kernel import ConstraintKernel

__all__ = ["ProjectedResult", "projected_newton"]

#: Forward-difference step of the Hessian, relative to ``max(1, |p_Θ,1,k|)`` [rad].
FD_STEP = 1e-6
#: The Newton stage stops when an accepted step is below this (∞-norm, relative to
#: ``1 + |p_Θ,1|``) or the predicted decrease is below ``COST_RTOL`` × cost.
STEP_RTOL = 1e-10
COST_RTOL = 1e-15
#: Outer (rotation) iterations at most; inner Newton steps on the coefficients at most.
MAX_OUTER = 60
MAX_INNER = 60
#: Initial and largest trust radius of the rotation step [rad]: small steps keep the Newton
#: stage in the basin LM has entered (larger ones can jump to another local minimum).
INITIAL_RADIUS = 0.02
MAX_RADIUS = 0.05


@dataclass(frozen=True)
class ProjectedResult:
    """Outcome of :func:`projected_newton`.

    Attributes:
        x: Full parameter vector ``p_Θ`` (rotation vector, then ``c*``).
        cost: Its cost ``C`` (data and penalty) [-].
        n_eval: Model evaluations (each a residual and a Jacobian of the rotation columns).
        iterations: Accepted Newton steps.
        converged: The step or predicted-decrease test was met.
    """

    x: np.ndarray
    cost: float
    n_eval: int
    iterations: int
    converged: bool


@dataclass(frozen=True)
class _Point:
    p1: np.ndarray
    c: np.ndarray
    cost: float
    grad: np.ndarray


class _Singular(Exception):
    """The coefficient problem has no unique minimiser (a rank-deficient basis ``G``)."""


class _Reduced:
    """The reduced cost ``φ`` and its gradient for one recording."""

    def __init__(self, kernel: ConstraintKernel) -> None:
        self.kernel = kernel
        cc = kernel.model.bound_constants()
        self.cc1, self.ccc = cc[:3], cc[3:]
        self.n_eval = 0

    def point(self, p1: np.ndarray) -> _Point:
        """``φ(p1)``, ``c*(p1)`` and ``∇φ(p1)``.

        Raises:
            _Singular: ``GᵀG`` is not positive definite.
        """
        self.n_eval += 1
        geo = self.kernel.geometry(p1)
        c = self._coefficients(geo.f1, geo.G)
        p = np.concatenate([p1, c])
        r = geo.f1 + c @ geo.G
        x1 = self.cc1 * p1
        xc = self.ccc * c
        with np.errstate(over="ignore", invalid="ignore"):
            s1, sc = np.sinh(x1), np.sinh(xc)
            cost = 0.5 * (float(r @ r) + float(np.sum(s1**10)) + float(np.sum(sc**10)))
            # ∂C/∂p1 at (p1, c*): the envelope theorem
            g = self.kernel.rotation_jacobian(p) @ r + 5.0 * self.cc1 * s1**9 * np.cosh(x1)
        return _Point(p1=p1, c=c, cost=cost, grad=g)

    def _coefficients(self, f1: np.ndarray, G: np.ndarray) -> np.ndarray:
        """``argmin_c ½|f1 + Gᵀc|² + ½ Σ sinh¹⁰(c_C c)`` (``G`` the ``(m, N)`` bases) by
        Newton from the least-squares solution (strictly convex when ``G Gᵀ`` is positive
        definite)."""
        A = G @ G.T
        b = G @ f1
        try:
            L = np.linalg.cholesky(A)
        except np.linalg.LinAlgError:
            raise _Singular from None
        c = -np.linalg.solve(L.T, np.linalg.solve(L, b))
        a = self.ccc
        if not np.any(a > 0):
            return c

        def inner_cost(c: np.ndarray) -> float:
            return float(0.5 * c @ A @ c + b @ c + 0.5 * np.sum(np.sinh(a * c) ** 10))

        with np.errstate(over="ignore", invalid="ignore"):
            f = inner_cost(c)
            for _ in range(MAX_INNER):
                x = a * c
                s, ch = np.sinh(x), np.cosh(x)
                g = A @ c + b + 5.0 * a * s**9 * ch
                H = A + np.diag(a * a * (45.0 * s**8 * ch**2 + 5.0 * s**10))
                try:
                    step = -np.linalg.solve(H, g)
                except np.linalg.LinAlgError:
                    raise _Singular from None
                t = 1.0
                while True:  # backtracking (never needed near the bound's knee)
                    cn = c + t * step
                    fn = inner_cost(cn)
                    if fn <= f or t < 1e-8:
                        break
                    t *= 0.5
                done = np.max(np.abs(t * step)) <= 1e-14 * (1.0 + np.max(np.abs(cn)))
                c, f = cn, fn
                if done or not math.isfinite(f):
                    break
        if not np.all(np.isfinite(c)):
            raise _Singular
        return c


def _trust_step(H: np.ndarray, g: np.ndarray, radius: float) -> tuple[np.ndarray, bool]:
    """Minimiser of ``gᵀs + ½ sᵀHs`` with ``|s| <= radius`` (``H`` may be indefinite), and
    whether it is the plain Newton step."""
    lam, V = np.linalg.eigh(H)
    gv = V.T @ g
    if lam[0] > 0:
        s = -V @ (gv / lam)
        if float(np.linalg.norm(s)) <= radius:
            return s, True
    lo = max(0.0, -float(lam[0]))
    hi = lo + float(np.linalg.norm(g)) / radius + abs(float(lam[-1])) + 1e-300
    for _ in range(100):  # |s(mu)| decreases in mu: bisection for |s| = radius
        mu = 0.5 * (lo + hi)
        if float(np.linalg.norm(gv / (lam + mu))) > radius:
            lo = mu
        else:
            hi = mu
        if hi - lo <= 1e-12 * hi:
            break
    return -V @ (gv / (lam + hi)), False


def _fd_hessian(red: _Reduced, P: _Point) -> np.ndarray:
    """Forward-difference Hessian of ``φ`` at ``P`` from the exact gradients (3 evaluations)."""
    H = np.empty((3, 3))
    for k in range(3):
        e = P.p1.copy()
        e[k] += FD_STEP * max(1.0, abs(float(P.p1[k])))
        H[:, k] = (red.point(e).grad - P.grad) / float(e[k] - P.p1[k])
    return 0.5 * (H + H.T)


def projected_newton(kernel: ConstraintKernel, max_eval: int,
                     p1_start: np.ndarray | None = None) -> ProjectedResult | None:
    """Minimise the ``F_Θ`` cost by Newton's method on the reduced cost of ``p_Θ,1``.

    Starts at ``p1_start`` (:func:`~.fit.fit_constraint`: the rotation LM reached after
    ``newton_after`` evaluations) with the coefficients at their optimum ``c*(p1_start)``.

    Args:
        kernel: The ``F_Θ`` residuals of the recording.
        max_eval: Evaluation budget (the LM run's ``max_nfev``).
        p1_start: Initial preset rotation ``p_Θ,1`` [rad] (default 0).

    Returns:
        The result (possibly not converged, at the budget), or ``None`` where the reduction does
        not apply: a basis ``G`` without full column rank (then the coefficients have no unique
        optimum) or a non-finite cost; the caller then continues with LM.
    """
    red = _Reduced(kernel)
    try:
        P = red.point(np.zeros(3) if p1_start is None else np.array(p1_start, dtype=float))
        if not math.isfinite(P.cost) or not np.all(np.isfinite(P.grad)):
            return None
        it = 0
        converged = False
        H = _fd_hessian(red, P)
        fresh = True
        radius = INITIAL_RADIUS
        while it < MAX_OUTER and red.n_eval < max_eval:
            if not np.all(np.isfinite(H)):
                return None
            s, newton = _trust_step(H, P.grad, radius)
            pred = -float(P.grad @ s + 0.5 * s @ H @ s)
            small = (np.max(np.abs(s)) <= STEP_RTOL * (1.0 + np.max(np.abs(P.p1)))
                     or pred <= COST_RTOL * P.cost)
            if small and newton:
                if fresh:
                    converged = True
                    break
                if red.n_eval + 3 > max_eval:
                    break
                H, fresh = _fd_hessian(red, P), True  # confirm with the exact Hessian
                continue
            T = red.point(P.p1 + s)
            ok = math.isfinite(T.cost) and T.cost <= P.cost
            rho = (P.cost - T.cost) / pred if (ok and pred > 0) else -1.0
            step = float(np.linalg.norm(s))
            if rho < 0.25:
                radius = 0.25 * step
            elif rho > 0.75 and step >= 0.9 * radius:
                radius = min(2.0 * radius, MAX_RADIUS)
            if ok:
                y = T.grad - P.grad
                P = T
                it += 1
                fresh = False
                if small:
                    converged = True
                    break
                v = y - H @ s  # symmetric rank-one update (skipped when ill-defined)
                den = float(v @ s)
                if abs(den) > 1e-8 * float(np.linalg.norm(v) * np.linalg.norm(s)):
                    H = H + np.outer(v, v) / den
            elif small:  # nothing left to gain within rounding
                converged = True
                break
            if rho < 0.25 and not fresh and red.n_eval + 3 <= max_eval:
                H, fresh = _fd_hessian(red, P), True
    except _Singular:
        return None
    return ProjectedResult(x=np.concatenate([P.p1, P.c]), cost=P.cost, n_eval=red.n_eval,
                           iterations=it, converged=converged)
