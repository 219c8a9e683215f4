"""Batched SO(3) helpers against scipy and finite differences."""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from tawex_pin.rotations import (
    cross3,
    euler_zyx_from_matrix,
    euler_zyx_rate_matrix,
    exp3,
    local_columns,
    log3,
    matrix_from_euler_zyx,
    matrix_from_quat,
    quat_conjugate,
    quat_from_matrix,
    quat_multiply,
    right_jacobian,
    right_jacobian_inv,
)


def test_exp_log_against_scipy(rng):
    axis = rng.normal(size=(50, 3))
    phi = axis / np.linalg.norm(axis, axis=1, keepdims=True) * rng.uniform(0, 3.1, (50, 1))
    phi[0] = 0.0
    phi[1] = [1e-9, 0, 0]
    np.testing.assert_allclose(exp3(phi), Rotation.from_rotvec(phi).as_matrix(), atol=1e-14)
    np.testing.assert_allclose(log3(exp3(phi)), phi, atol=1e-10)


def test_right_jacobians(rng):
    h = 1e-7
    for phi in (rng.normal(size=3), np.array([1e-8, 0, 0])):
        Jr = right_jacobian(phi)
        np.testing.assert_allclose(right_jacobian_inv(phi) @ Jr, np.eye(3), atol=1e-9)
        for k in range(3):
            d = np.zeros(3)
            d[k] = h
            num = log3(exp3(phi).T @ exp3(phi + d)) / h
            np.testing.assert_allclose(num, Jr[:, k], atol=1e-6)


def test_quaternions_and_euler(rng):
    R = Rotation.random(20, random_state=1)
    q = R.as_quat()  # scipy: (x, y, z, w) too
    np.testing.assert_allclose(matrix_from_quat(q), R.as_matrix(), atol=1e-14)
    qq = quat_from_matrix(R.as_matrix())
    np.testing.assert_allclose(np.abs(np.sum(qq * q, axis=-1)), 1.0, atol=1e-12)
    prod = quat_multiply(q[:10], quat_conjugate(q[10:]))
    np.testing.assert_allclose(matrix_from_quat(prod),
                               (R[:10] * R[10:].inv()).as_matrix(), atol=1e-13)
    theta = rng.uniform(-1.2, 1.2, (20, 3))
    M = matrix_from_euler_zyx(theta)
    np.testing.assert_allclose(M, Rotation.from_euler("ZYX", theta[:, ::-1]).as_matrix(),
                               atol=1e-14)
    np.testing.assert_allclose(euler_zyx_from_matrix(M), theta, atol=1e-12)
    # body angular velocity omega = E(theta) theta_dot
    th, dth, h = theta[0], rng.normal(size=3), 1e-7
    w = log3(matrix_from_euler_zyx(th).T @ matrix_from_euler_zyx(th + h * dth)) / h
    np.testing.assert_allclose(euler_zyx_rate_matrix(th) @ dth, w, atol=1e-6)


def test_cross3_is_numpys_cross_bitwise(rng):
    """The Jacobians' cross product (:func:`~tawex_pin.rotations.cross3`) gives the bytes
    of ``np.cross``, broadcast and for inf, NaN and signed zeros too."""
    cases = [(rng.normal(size=(6, 3)), rng.normal(size=(6, 3))),
             (rng.normal(size=(40, 6, 3)), rng.normal(size=(40, 1, 3))),
             (rng.normal(size=(3,)), rng.normal(size=(5, 3))),
             (np.broadcast_to(rng.normal(size=3), (7, 3)), rng.normal(size=(7, 3))),
             (np.array([[np.inf, -0.0, np.nan], [0.0, -0.0, 1e308], [-0.0, 0.0, -0.0]]),
              np.array([[1.0, -0.0, 2.0], [-0.0, 1e308, -1e308], [0.0, -0.0, 0.0]]))]
    with np.errstate(all="ignore"):
        for a, b in cases:
            ref = np.cross(a, b)
            out = cross3(a, b)
            assert out.shape == ref.shape and out.dtype == ref.dtype
            assert out.tobytes() == ref.tobytes()


def test_local_columns_are_einsums_bitwise(rng):
    """The Jacobians' frame change (:func:`~tawex_pin.rotations.local_columns`) gives the
    bytes of the einsums it replaces, on both of its routes (explicit sums from 16 matrices,
    einsum below and for a transposed ``R``), broadcast, with signed zeros, inf and NaN."""
    def ref(R, *blocks):
        Rt = np.swapaxes(R, -1, -2)
        return np.concatenate([np.einsum("...ij,...kj->...ik", Rt, b) for b in blocks], axis=-2)

    cases = []
    for shape, m in (((), 6), ((), 4), ((5,), 6), ((300,), 6), ((7, 11), 4), ((0,), 6)):
        R = rng.normal(size=(*shape, 3, 3))
        a, b = rng.normal(size=(*shape, m, 3)), rng.normal(size=(*shape, m, 3))
        for x in (R, a, b):
            x[rng.random(x.shape) < 0.15] = 0.0
            x[rng.random(x.shape) < 0.15] = -0.0
        if R.size > 9:
            R.flat[3], a.flat[7], b.flat[2] = np.nan, np.inf, -np.inf
        cases.append((R, a, b))
    cases.append((rng.normal(size=(3, 3)), rng.normal(size=(40, 6, 3)),
                  rng.normal(size=(40, 6, 3))))  # R broadcast
    cases.append((np.swapaxes(rng.normal(size=(40, 3, 3)), -1, -2),  # a transposed R
                  rng.normal(size=(40, 6, 3)), rng.normal(size=(40, 6, 3))))
    cases.append((rng.normal(size=(40, 3, 3)), rng.normal(size=(40, 6, 3))[:, ::-1],
                  np.swapaxes(rng.normal(size=(40, 3, 6)), -1, -2)))  # strided blocks
    with np.errstate(all="ignore"):
        for R, a, b in cases:
            want = ref(R, a, b)
            out = local_columns(R, a, b)
            assert out.shape == want.shape and out.dtype == want.dtype
            assert out.tobytes() == want.tobytes()
            assert local_columns(R, a).tobytes() == ref(R, a).tobytes()


def test_one_axis_rotation_and_vee_are_the_generic_constructions_bitwise(rng):
    """rot_x/y/z of one angle (built from its entries) and vee (written in place) give the
    bytes of the generic constructions: zeros with the five entries set, 0.5 * np.stack."""
    from tawex_pin.rotations import hat, rot_x, rot_y, rot_z, vee

    def generic(a, axis):  # the batched construction (zeros, five entries set), one angle
        return [rot_x, rot_y, rot_z][axis](np.reshape(a, (1,)))[0]

    angles = [0.0, -0.0, np.pi, -np.pi / 2, 1e-300, np.nan, np.inf, *rng.uniform(-4, 4, 20)]
    with np.errstate(all="ignore"):
        for axis, f in enumerate((rot_x, rot_y, rot_z)):
            for a in angles:
                for x in (a, np.float64(a), np.asarray(a)):
                    assert f(x).tobytes() == generic(np.asarray(a), axis).tobytes()
        for W in (rng.normal(size=(3, 3)), rng.normal(size=(7, 5, 3, 3)),
                  hat(np.array([0.0, -0.0, np.nan])), np.full((2, 3, 3), -0.0)):
            ref = 0.5 * np.stack([W[..., 2, 1] - W[..., 1, 2], W[..., 0, 2] - W[..., 2, 0],
                                  W[..., 1, 0] - W[..., 0, 1]], axis=-1)
            assert vee(W).tobytes() == ref.tobytes() and vee(W).shape == ref.shape
