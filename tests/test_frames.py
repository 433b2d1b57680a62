"""Frames: the quaternion attitude against the report's direction cosines (eq. 2)."""
import math

import numpy as np
import pytest

from chute_sim.frames import (cone_angle, e_to_map, euler_from_quat, euler_series,
                              quat_e_to_map, quat_from_euler, quat_to_dcm, rotate, rotate_inv)


def report_B(phi, theta, psi):
    """The report's [B] (E -> body), eq. 2 with B32 corrected (DIRCOS listing)."""
    sf, cf, st, ct, sp, cp = (math.sin(phi), math.cos(phi), math.sin(theta),
                              math.cos(theta), math.sin(psi), math.cos(psi))
    return np.array([
        [ct * cp, ct * sp, -st],
        [sf * st * cp - cf * sp, sf * st * sp + cf * cp, sf * ct],
        [cf * st * cp + sf * sp, cf * st * sp - sf * cp, cf * ct]])


ANGLES = [(0.1, 0.2, 0.3), (-0.7, 1.2, 2.9), (2.5, -0.4, -1.9), (0.0, 0.0, 0.0)]


@pytest.mark.parametrize("phi,theta,psi", ANGLES)
def test_quaternion_attitude_is_the_transpose_of_the_report_dcm(phi, theta, psi):
    R = np.array(quat_to_dcm(quat_from_euler(phi, theta, psi))).reshape(3, 3)
    np.testing.assert_allclose(R, report_B(phi, theta, psi).T, atol=1e-15)


@pytest.mark.parametrize("phi,theta,psi", ANGLES)
def test_euler_angles_round_trip(phi, theta, psi):
    back = euler_from_quat(quat_from_euler(phi, theta, psi))
    np.testing.assert_allclose(back, (phi, theta, psi), atol=1e-12)


def test_euler_series_is_euler_from_quat_row_by_row_to_the_last_bit():
    """The summary's attitude history (one compiled call) gives what euler_from_quat
    gives for each quaternion: exactly, so the summary's angles did not move. Angles
    near the pitch singularity (theta -> +-90 deg) and unnormalized quaternions too."""
    rng = np.random.default_rng(7)
    Q = rng.normal(size=(500, 4))
    Q[:250] /= np.linalg.norm(Q[:250], axis=1)[:, None]
    Q[-1] = quat_from_euler(0.3, math.pi / 2, -0.2)
    got = euler_series(Q)
    assert got.shape == (500, 3)
    assert np.array_equal(got, np.array([euler_from_quat(q) for q in Q]))


def test_rotate_inv_undoes_rotate():
    R = quat_to_dcm(quat_from_euler(0.3, -0.5, 1.1))
    v = (1.0, -2.0, 0.5)
    np.testing.assert_allclose(rotate_inv(R, rotate(R, v)), v, atol=1e-15)


@pytest.mark.parametrize("phi,theta", [(0.2, 0.3), (-0.5, 1.0), (0.0, 0.0)])
def test_cone_angle_is_acos_cos_theta_cos_phi(phi, theta):
    # report text under Fig. 24; psi does not change it
    q = quat_from_euler(phi, theta, 0.7)
    assert cone_angle(q) == pytest.approx(math.acos(math.cos(theta) * math.cos(phi)), abs=1e-12)


def test_report_earth_frame_maps_to_enu_with_altitude_up():
    # X_E downrange -> east, Y_E right of downrange -> south, Z_E down -> up
    assert e_to_map((1.0, 2.0, 3.0)) == (1.0, -2.0, -3.0)


def test_ros_body_frame_z_points_up_the_body_axis():
    # a hanging payload (identity attitude in E, Z3 down toward the engine) has its
    # ROS z axis pointing up (+z map): R_map = C R C with C = diag(1, -1, -1)
    q = quat_e_to_map(quat_from_euler(0.0, 0.0, 0.0))
    R = np.array(quat_to_dcm(q)).reshape(3, 3)
    np.testing.assert_allclose(R, np.eye(3), atol=1e-15)
    # tilted by theta about Y_E: the ROS z axis in map = -(body Z in E mapped to map)
    th = 0.4
    q = quat_from_euler(0.0, th, 0.0)
    z_e = np.array(quat_to_dcm(q)).reshape(3, 3)[:, 2]
    z_map_ros = np.array(quat_to_dcm(quat_e_to_map(q))).reshape(3, 3)[:, 2]
    np.testing.assert_allclose(z_map_ros, -np.array(e_to_map(z_e)), atol=1e-15)
