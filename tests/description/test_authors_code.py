"""The ``authors-code`` preset is the authors' coded model (facts sheet, "Geometry as coded").

Their exoskeleton end frame is L6, then the (-5, -30, 1) mm offset, then +10 degrees about z;
the end fixture welds it to the hand-IMU frame ArmIMU2, which follows the last wrist rotation
with no rotation; the hand's inertia is given in ArmIMU2 rotated by -10 degrees about z. The
reference chains below are built from the facts sheet's numbers, not from the preset.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from helpers.reference_kinematics import T, rot

from tawex_pin.description.urdf import render
from tawex_pin.kinematics import solve_closure
from tawex_pin.model import build_model

MM = 1e-3
RZ_M10 = rot("z", np.radians(-10.0))


def coded_exo_end(theta_e: np.ndarray) -> np.ndarray:
    """E1 -> exo end as the authors code it: joints z, x, x, x, y, z with zero offsets in the
    joint angles, E1 to joint 1 (-68.6, 12, 21.5) mm, links 120, 120, 30 mm, joint 6 at
    (10, 0, -25) mm from joint 5, end (-5, -30, 1) mm then +10 deg about z."""
    steps = [(-68.6, 12.0, 21.5), (0, 0, 0), (0, 120, 0), (0, 120, 0), (0, 30, 0), (10, 0, -25)]
    M = np.eye(4)
    for d, ax, th in zip(steps, "zxxxyz", theta_e, strict=True):
        M = M @ T(d=np.array(d) * MM) @ T(rot(ax, th))
    return M @ T(d=np.array([-5.0, -30.0, 1.0]) * MM) @ T(rot("z", np.radians(10.0)))


def coded_hand_imu(c_a: float, theta_a: np.ndarray) -> np.ndarray:
    """A1 -> ArmIMU2 as coded: d_S1 = (-6.28, 70, -41) mm, the two Eq. 33 stages, d_S2 = 0,
    d_S3 = -R_z(-10 deg) (11.76, -60.87, -27.98) mm and no rotation."""
    t1, t2 = theta_a
    d_S3 = -(RZ_M10 @ np.array([11.76, -60.87, -27.98])) * MM
    return (T(d=np.array([-6.28, 70.0, -41.0]) * MM)
            @ T(rot("z", (1 - c_a) * t1) @ rot("x", c_a * t2))
            @ T(rot("z", c_a * t1) @ rot("x", (1 - c_a) * t2)) @ T(d=d_S3))


@pytest.mark.parametrize("c_a", [0.0, 0.37, 1.0])
def test_closure_is_the_coded_weld(authors_params, c_a):
    p = authors_params.with_overrides({"wrist.c_a": c_a})
    for ta in np.radians([[0.0, 0.0], [10.0, -30.0], [-25.0, 40.0], [20.0, 60.0]]):
        sol = solve_closure(p, ta)
        np.testing.assert_allclose(coded_exo_end(sol.theta_e), coded_hand_imu(c_a, ta),
                                   atol=1e-12)


def test_preset_numbers_are_the_coded_ones(authors_params):
    a = authors_params
    np.testing.assert_allclose(a.wrist.R_S3, np.eye(3), atol=0)
    np.testing.assert_allclose(a.exo.R_7, rot("z", np.radians(10.0)), atol=1e-15)
    np.testing.assert_allclose(a.wrist.d_S3,
                               -(RZ_M10 @ np.array([11.76, -60.87, -27.98])) * MM, atol=1e-15)
    np.testing.assert_allclose(a.inertia["hand"].frame, RZ_M10, atol=1e-15)


def test_rotating_both_sides_is_the_same_closure(authors_params):
    """Second route: R_7 = I with A2 rotated by -10 deg (both weld frames turned alike) gives the
    same closure and the same J_eps_u; turning only one side (the old preset) does not."""
    both = authors_params.with_overrides({"exo.R_7": "identity",
                                          "wrist.R_S3": {"rpy_deg": [0.0, 0.0, -10.0]}})
    one = authors_params.with_overrides({"wrist.R_S3": {"rpy_deg": [0.0, 0.0, -10.0]}})
    ta = np.radians([12.0, -35.0])
    s0, s1, s2 = (solve_closure(p, ta) for p in (authors_params, both, one))
    np.testing.assert_allclose(s1.theta_e, s0.theta_e, atol=1e-10)
    np.testing.assert_allclose(s1.J_eps_u, s0.J_eps_u, atol=1e-9)
    assert np.max(np.abs(s2.theta_e - s0.theta_e)) > 1e-2


def test_hand_inertia_stays_in_its_coded_frame(authors_params):
    """The URDF carries the coded numbers with the -10 deg frame as the inertial rotation, and
    Pinocchio's hand inertia equals the coded data rotated into A2."""
    b = authors_params.inertia["hand"]
    urdf = render(authors_params, "forearm")
    assert 'rpy="0 0 -0.17453292519943' in urdf
    m = build_model(authors_params)
    fid = m.frame_ids["A2"]
    frame = m.model.frames[fid]
    coded = pin.Inertia(b.mass, RZ_M10 @ b.com, RZ_M10 @ b.inertia @ RZ_M10.T)
    expected = frame.placement.act(coded)  # A2 -> its parent joint
    got = m.model.inertias[frame.parentJoint]
    np.testing.assert_allclose(got.mass, expected.mass, atol=1e-12)
    np.testing.assert_allclose(got.lever, expected.lever, atol=1e-12)
    np.testing.assert_allclose(got.inertia, expected.inertia, atol=1e-12)


def test_saved_presets_keep_the_hand_inertia_frame(authors_params, tmp_path):
    """``tawex params --save`` and ``export --format preset`` write the data frame, so the saved
    preset builds the same Pinocchio inertias (a lost frame would turn the hand's by 10 deg)."""
    from tawex_pin.description.export import export_preset
    from tawex_pin.description.params import load_preset

    path = export_preset(authors_params, tmp_path / "a.yaml")
    back = load_preset(path)
    np.testing.assert_allclose(back.inertia["hand"].frame, RZ_M10, atol=1e-15)
    a, b = build_model(authors_params), build_model(back)
    for x, y in zip(a.model.inertias, b.model.inertias, strict=True):
        np.testing.assert_allclose(y.inertia, x.inertia, atol=1e-15)
        np.testing.assert_allclose(y.lever, x.lever, atol=1e-15)
