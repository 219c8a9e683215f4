"""The real-time routes of the controller update (issue 11, item 4) against the old route.

Every fast path has a second route it must agree with: the fused ``Ĵ_eps_u`` of
:class:`IdentifiedJacobian` against :meth:`IdentifiedJacobian.generic` (and its singularity
verdict against the SVD test), the float kernels of the identified model against the kernels
they replace, and the whole update of PID, gravity MRAC and tremor MRAC through the safety layer
against :class:`helpers.reference_control.OldRouteController` (the pre-speed-up arithmetic).
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest
from helpers.reference_control import OldRouteController, old_gravity_X

from tawex_pin.control.jacobians import (
    IdentifiedJacobian,
    _revolute_chain_frobenius_bound,
)
from tawex_pin.control.mrac import (
    AdaptiveTerm,
    GravityRegressor,
    MRACController,
    TremorRegressor,
    gravity_mrac,
    tremor_mrac,
)
from tawex_pin.control.pid import PAPER_GAINS, PIDController, PIDGains
from tawex_pin.control.references import ConstantReference, FunctionReference
from tawex_pin.control.safety import SafetyLimiter
from tawex_pin.description.params import Params
from tawex_pin.exceptions import ClosureError
from tawex_pin.identification.fit import FittedWristModel, fit_wrist
from tawex_pin.identification.jacobian import SinglePoseWristJacobian
from tawex_pin.identification.models import ConstraintModel, TranslationModel
from tawex_pin.identification.synth import synth_recording
from tawex_pin.kinematics.closure import SINGULAR_RATIO, InputJacobianSolver, solve_closure
from tawex_pin.kinematics.exo import sigma_ratio
from tawex_pin.kinematics.wrist import wrist_transform
from tawex_pin.model import TawexModel
from tawex_pin.references import augmentation_reference
from tawex_pin.rotations import euler_zyx_from_matrix, zyx_matrix, zyx_rate_matrix
from tawex_pin.signals import WristEstimate


@pytest.fixture(scope="module")
def fits(paper_params: Params) -> dict[str, FittedWristModel]:
    """The paper's regression (the benchmark's), one with the extension term and one with the
    supplemental translation terms of Eq. 39."""
    rec = synth_recording(0, wrist=paper_params.wrist, noise="noisy")
    return {"paper": fit_wrist(rec),
            "extended": fit_wrist(rec, constraint=ConstraintModel(c_q=0.1)),
            "supplemental": fit_wrist(rec, translation=TranslationModel(c_d2=0.0, c_d3=0.5))}


@pytest.fixture(scope="module")
def poses(paper_params: Params) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """``(θ_a, Θ, θ_e)`` of 25 closed random poses (±25° RUD, ±40° FE), Θ with IMU noise."""
    rng = np.random.default_rng(23)
    ta = rng.uniform(np.radians([-25.0, -40.0]), np.radians([25.0, 40.0]), (25, 2))
    R, _ = wrist_transform(paper_params.wrist, ta)
    theta = euler_zyx_from_matrix(R) + rng.uniform(-0.01, 0.01, (25, 3))
    return [(a, th, solve_closure(paper_params, a).theta_e) for a, th in zip(ta, theta,
                                                                             strict=True)]


def _estimate(t: float, theta: np.ndarray, th_e: np.ndarray, rate: np.ndarray) -> WristEstimate:
    return WristEstimate(t, np.array([theta[2], theta[0]]), rate, Theta=theta, theta_e=th_e)


def _rel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.linalg.norm(np.asarray(a) - np.asarray(b)) / np.linalg.norm(b))


def test_fused_jacobian_equals_the_generic_route(fits, poses, paper_model: TawexModel) -> None:
    for name, m in fits.items():
        provider = IdentifiedJacobian(m, paper_model)
        for _, theta, th_e in poses:
            est = _estimate(0.0, theta, th_e, np.zeros(2))
            generic = provider.generic(est)
            fused = provider(est)
            assert fused.shape == (2, 2) and fused.flags.c_contiguous
            assert _rel(fused, generic) <= 1e-12, name
            assert provider.entries(est) == tuple(fused.ravel().tolist())
            # the determinant bound decided: the fused route, not its fallback, gave `fused`
            J_e = pin.computeFrameJacobian(provider._exo_model, provider._exo_data, th_e,
                                           provider._exo_fid, pin.LOCAL)
            assert provider._solve.leading_inverse_rows(J_e, provider._fro2) is not None


def test_identified_wrist_jacobian_rows_equal_the_array_route(fits, rng) -> None:
    theta = rng.uniform([-0.8, -0.4, -0.6], [0.8, 0.4, 0.6], (200, 3))
    for name, m in fits.items():
        one = SinglePoseWristJacobian(m)
        for th in theta:
            old = one(th)
            new = np.reshape(one.rows(*th.tolist()), (6, 2))
            np.testing.assert_array_equal(new[3:], old[3:])  # E J_Θ,a: the same operations
            if name == "supplemental":
                np.testing.assert_array_equal(new, old)  # the top block as __call__'s
            else:  # (E J_Θ,a) × p_d,2 instead of R^T (R (-[p_d,2]×) E) J_Θ,a
                np.testing.assert_allclose(new[:3], old[:3], rtol=0,
                                           atol=1e-13 * np.max(np.abs(old[:3])))


def test_plain_constraint_kernel_is_the_general_one_bit_for_bit(fits, rng) -> None:
    """Without the extension term the inlined kernel performs theta_gradient's operations."""
    base = fits["paper"]
    models = [base.constraint]
    for ct in ((0.1, 0.0, 0.01), (0.0, 0.01, 0.0), (0.0, 0.0, 0.0), (1.0, 1.0, 1.0)):
        models.append(ConstraintModel(c_theta=ct))
    theta = rng.uniform([-1.0, -0.5, -1.0], [1.0, 0.5, 1.0], (300, 3))
    for cm in models:
        p = rng.normal(scale=0.3, size=cm.n_params) if cm is not base.constraint else \
            base.p_theta
        cp = cm.single_pose(p)
        assert cp.rate_kernel() == cp._rate_jacobian_plain
        for th in theta:
            c, s = np.cos(th).tolist(), np.sin(th).tolist()
            R = zyx_matrix(c[0], s[0], c[1], s[1], c[2], s[2])
            E = zyx_rate_matrix(c[0], s[0], c[1], s[1])
            assert cp.rate_jacobian(R, E) == cp._rate_jacobian_general(R, E) or all(
                math.isnan(v) for v in cp._rate_jacobian_general(R, E))
    cq = fits["extended"].constraint.single_pose(fits["extended"].p_theta)
    assert cq.rate_kernel() == cq._rate_jacobian_general


def test_frobenius_bound_of_the_exo_chain(fits, paper_model: TawexModel, rng) -> None:
    provider = IdentifiedJacobian(fits["paper"], paper_model)
    bound = provider._fro2
    assert bound is not None
    worst = 0.0
    for th in rng.uniform(-np.pi, np.pi, (3000, 6)):
        J = pin.computeFrameJacobian(provider._exo_model, provider._exo_data, th,
                                     provider._exo_fid, pin.LOCAL)
        worst = max(worst, float(np.vdot(J, J)))
    assert worst <= bound < 1.1 * worst
    # the full model has free-flyers: no geometric bound
    assert _revolute_chain_frobenius_bound(paper_model.model,
                                           paper_model.frame_ids["E2"]) is None
    # and the reduced model's J_E2 is the full model's, bit for bit
    q = paper_model.q_from(np.zeros(2), np.zeros(6))
    data = paper_model.model.createData()
    for th in rng.uniform(-2.0, 2.0, (20, 6)):
        q[paper_model.q_exo] = th
        full = pin.computeFrameJacobian(paper_model.model, data, q, paper_model.frame_ids["E2"],
                                        pin.LOCAL)[:, paper_model.v_exo]
        np.testing.assert_array_equal(pin.computeFrameJacobian(
            provider._exo_model, provider._exo_data, th, provider._exo_fid, pin.LOCAL), full)


def _with_ratio(rng: np.random.Generator, ratio: float, n: int = 6) -> np.ndarray:
    U, _ = np.linalg.qr(rng.normal(size=(n, n)))
    V, _ = np.linalg.qr(rng.normal(size=(n, n)))
    return (U * (np.geomspace(1.0, ratio, n) * rng.uniform(0.1, 10.0))) @ V.T


def test_determinant_bound_never_overrules_the_svd() -> None:
    """leading_inverse_rows says regular only where the SVD test says regular, with the
    computed or a larger Frobenius norm; where it says regular, its rows are J^-1's."""
    rng = np.random.default_rng(4)
    solve = InputJacobianSolver()
    ratios = np.concatenate([10.0 ** rng.uniform(-4, 0, 60), 10.0 ** rng.uniform(-9, -6, 300),
                             [1.99e-8, 2.01e-8, 0.99e-8, 1.01e-8, 1e-20]])
    decided = 0
    for r in ratios:
        J_e = _with_ratio(rng, r)
        regular = sigma_ratio(J_e) >= SINGULAR_RATIO
        fro2 = float(np.vdot(J_e, J_e))
        for bound in (None, fro2 * 1.5):
            rows = solve.leading_inverse_rows(J_e, bound)
            if rows is None:
                continue
            assert regular, r
            decided += 1
            np.testing.assert_allclose(np.array(rows).T, np.linalg.inv(J_e)[:2], rtol=0,
                                       atol=1e-13 / r * np.max(np.abs(np.linalg.inv(J_e)[:2])))
    assert decided > 100
    assert solve.leading_inverse_rows(np.zeros((6, 6))) is None
    assert solve.leading_inverse_rows(np.full((6, 6), np.nan)) is None
    J_inf = _with_ratio(rng, 0.1)
    J_inf[2, 3] = np.inf
    assert solve.leading_inverse_rows(J_inf, 10.0) is None


def test_singularity_verdict_near_the_threshold(fits, paper_model: TawexModel) -> None:
    """θ3 -> 0 puts the parallel joints 2-4 in line: the fused and the generic route (SVD test)
    agree on every pose across SINGULAR_RATIO."""
    provider = IdentifiedJacobian(fits["paper"], paper_model)
    theta = np.array([0.1, 0.0, 0.05])
    ratios = []
    for th3 in np.concatenate([-np.geomspace(1e-4, 1e-12, 40), [0.0],
                               np.geomspace(1e-12, 1e-4, 40)]):
        th_e = np.array([0.1, 0.5, th3, -0.4, 0.2, 0.1])
        J = pin.computeFrameJacobian(provider._exo_model, provider._exo_data, th_e,
                                     provider._exo_fid, pin.LOCAL)
        ratio = float(sigma_ratio(J))
        ratios.append(ratio)
        est = _estimate(0.0, theta, th_e, np.zeros(2))
        verdicts = []
        for route in (provider.entries, provider.generic):
            try:
                route(est)
                verdicts.append("regular")
            except ClosureError as exc:
                assert exc.reason == "singular"
                verdicts.append("singular")
        assert verdicts[0] == verdicts[1] == ("singular" if ratio < SINGULAR_RATIO
                                              else "regular"), (th3, ratio)
    assert min(ratios) < SINGULAR_RATIO / 10 and max(ratios) > SINGULAR_RATIO * 10


def _controllers(J, ref_aug):
    pid_limited = PIDController(PIDGains(0.5, 1.0, 0.75), J, ref_aug, integral_limit=0.01)
    matrix_gain = MRACController(PAPER_GAINS.pd(), J, ref_aug, [AdaptiveTerm(
        GravityRegressor(), gain=np.diag([1.0, 2.0, 0.5]) + 0.1, name="gravity")])
    leaky = MRACController(PAPER_GAINS.pd(), J, ConstantReference([0.05, -0.1]), [
        AdaptiveTerm(GravityRegressor(up=(0.0, 0.3, 1.0)), gain=[1.0, 2.0, 0.5], bound=0.2,
                     leakage=0.3, name="gravity"),
        AdaptiveTerm(TremorRegressor([4.0, 5.5, 7.0]), gain=0.2, bound=0.05, leakage=0.1,
                     name="tremor")])
    return {"PID": PIDController(PAPER_GAINS, J, ref_aug),
            "PD + gravity MRAC": gravity_mrac(J, ref_aug),
            "PD + tremor MRAC": tremor_mrac(J, ConstantReference()),
            "PID, clamped integral": pid_limited, "gravity MRAC, matrix gain": matrix_gain,
            "leaky gravity + tremor MRAC": leaky}


def test_controller_updates_equal_the_old_route(fits, poses, paper_model) -> None:
    """PID, gravity and tremor MRAC (and variants: clamped integral, matrix gain, leakage,
    two terms) through the safety layer, 300 steps at 200 Hz over random poses: the command,
    the inner command and the adaptive parameters equal the pre-speed-up arithmetic to 1e-12."""
    rng = np.random.default_rng(31)
    ref_aug = FunctionReference(lambda t: augmentation_reference(t)[:2])
    J = IdentifiedJacobian(fits["paper"], paper_model)
    steps = [(k * 0.005, poses[int(rng.integers(len(poses)))], rng.normal(scale=0.5, size=2))
             for k in range(300)]
    for name, ctrl in _controllers(J, ref_aug).items():
        safe, old = SafetyLimiter(ctrl), OldRouteController(ctrl)
        worst = 0.0
        for t, (_, theta, th_e), rate in steps:
            est = _estimate(t, theta, th_e, rate)
            u, u_old = safe.update(t, est), old.update(t, est)
            assert safe.fault is None, (name, safe.fault)
            scale = max(float(np.linalg.norm(old.raw)), 1e-3)
            worst = max(worst, float(np.linalg.norm(safe.raw - old.raw)) / scale,
                        float(np.linalg.norm(u - u_old)) / scale)
            np.testing.assert_allclose(ctrl.last.J, old.J, rtol=1e-12, atol=0)
            np.testing.assert_array_equal(ctrl.last.e_p, old.e_p)  # elementwise: bit for bit
            np.testing.assert_array_equal(ctrl.last.e_d, old.e_d)
        assert worst <= 1e-12, name
        if isinstance(ctrl, MRACController):
            for p, p_old in zip(ctrl.parameters, old.p, strict=True):
                np.testing.assert_allclose(p, p_old, rtol=0,
                                           atol=1e-12 * max(np.max(np.abs(p_old)), 1e-3))
                assert np.max(np.abs(p_old)) > 0  # the law moved
        else:
            np.testing.assert_array_equal(ctrl.integral, old.e_int)


def test_pid_update_is_bit_for_bit_the_old_one(fits, poses, paper_model) -> None:
    """With a constant Jacobian the PID path has the old order of operations throughout."""
    from tawex_pin.control.jacobians import ConstantJacobian

    rng = np.random.default_rng(2)
    ref_aug = FunctionReference(lambda t: augmentation_reference(t)[:2])
    J = ConstantJacobian(IdentifiedJacobian(fits["paper"], paper_model)(
        _estimate(0.0, poses[0][1], poses[0][2], np.zeros(2))))
    ctrl = PIDController(PAPER_GAINS, J, ref_aug, integral_limit=0.02)
    safe, old = SafetyLimiter(ctrl), OldRouteController(ctrl)
    for k in range(200):
        _, theta, th_e = poses[k % len(poses)]
        est = _estimate(k * 0.005, theta, th_e, rng.normal(size=2))
        np.testing.assert_array_equal(safe.update(k * 0.005, est), old.update(k * 0.005, est))
        np.testing.assert_array_equal(safe.raw, old.raw)


def test_gravity_rows_equal_the_numpy_products(rng) -> None:
    for up in ((0.0, 0.0, 1.0), (0.2, -0.5, 0.8)):
        reg = GravityRegressor(up, dtheta_y=lambda th: (0.1 * th[0], -0.2 * th[2]))
        for th in rng.uniform(-1.0, 1.0, (100, 3)):
            e = WristEstimate(0.0, np.array([th[2], th[0]]), np.zeros(2), Theta=th)
            old = old_gravity_X(reg, e)
            np.testing.assert_allclose(reg.evaluate(0.0, e), old, rtol=0,
                                       atol=1e-15 * np.max(np.abs(old)) + 1e-300)


def test_other_inputs_take_the_array_route(fits, poses, paper_model) -> None:
    """Lists in the estimate, a float32 Θ, a plain-function provider and a subclass with its
    own torque law all still work, with the numbers of the real-time route."""
    _, theta, th_e = poses[2]
    J = IdentifiedJacobian(fits["paper"], paper_model)
    ref = ConstantReference([0.02, -0.03])
    est = _estimate(0.0, theta, th_e, np.array([0.1, -0.2]))
    fast = PIDController(PAPER_GAINS.pd(), J, ref).update(0.0, est)
    as_lists = WristEstimate(0.0, est.theta_a.tolist(), est.theta_a_dot.tolist(),
                             Theta=theta, theta_e=th_e)
    np.testing.assert_array_equal(PIDController(PAPER_GAINS.pd(), J, ref).update(0.0, as_lists),
                                  fast)
    np.testing.assert_array_equal(PIDController(PAPER_GAINS.pd(), lambda e: J(e), ref).update(
        0.0, est), fast)
    f32 = _estimate(0.0, theta.astype(np.float32), th_e, np.zeros(2))
    assert _rel(J(f32), J.generic(f32)) == 0.0  # (the generic route itself)

    class Offset(PIDController):
        def generalized_torque(self, t, est, e_p, e_d):
            return super().generalized_torque(t, est, e_p, e_d) + 0.5

    plain = PIDController(PAPER_GAINS.pd(), J, ref)
    offset = Offset(PAPER_GAINS.pd(), J, ref)
    plain.update(0.0, est)
    offset.update(0.0, est)
    np.testing.assert_allclose(offset.last.tau, plain.last.tau + 0.5, rtol=1e-15)
