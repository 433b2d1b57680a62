"""The sensors' rigid-body kinematics, compiled: the payload's truth at its sample rows, a
point of the payload in map, the specific force at a point off the CM, and the IMU's
readings of them (its errors added, saturated: :func:`chute_sim.sensors.noise.readings_rows`).

The same operations in the same order as the numpy expressions they replace (each
docstring gives it), so the same bits: a step of the dynamics node samples a few rows, and
there the dozens of numpy calls on (few, 3) arrays cost ~0.4 ms a step, not the arithmetic.
Axes as in :mod:`chute_sim.sensors.truth`.
"""
from __future__ import annotations

import math

import numpy as np

from chute_common.jit import jit
from chute_sim.core.rotation import cross as _cross     # np.cross's products, in its order
from chute_sim.sensors.noise import readings_rows

__all__ = ["truth_rows", "point_rows", "specific_force_rows", "imu_rows"]


@jit
def truth_rows(X, XDOT, F):
    """(n, 19) rows of the payload's truth at states X, derivatives XDOT (n, 26) and CM
    specific forces F (n, 3, report body axes): body rates (0:3) rad/s, angular
    acceleration (3:6) rad/s^2 and specific force (6:9) m/s^2 in the payload frame, the
    CM in map (9:12) m, the attitude x y z w (12:16) and the CM velocity in map (16:19)
    m/s. The quaternion is the state's divided by its norm, sqrt of its squares summed
    in order (``np.linalg.norm`` of a 4-vector)."""
    n = X.shape[0]
    out = np.empty((n, 19))
    for k in range(n):
        for j in range(3):
            sign = 1.0 if j == 0 else -1.0          # report body axes / E -> ROS / map
            out[k, j] = sign * X[k, 23 + j]
            out[k, 3 + j] = sign * XDOT[k, 23 + j]
            out[k, 6 + j] = sign * F[k, j]
            out[k, 9 + j] = sign * X[k, 13 + j]
            out[k, 16 + j] = sign * X[k, 20 + j]
        q0, q1, q2, q3 = X[k, 16], X[k, 17], X[k, 18], X[k, 19]
        s = 1.0 / math.sqrt(q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3)
        out[k, 12] = q1 * s
        out[k, 13] = -(q2 * s)
        out[k, 14] = -(q3 * s)
        out[k, 15] = q0 * s
    return out


@jit
def point_rows(position, quat_xyzw, r):
    """Map positions (n, 3) of the payload point r (3,) for CM positions (n, 3) and
    attitudes (n, 4): ``position + r + 2 u x (u x r + w r)``."""
    n = position.shape[0]
    out = np.empty((n, 3))
    r0, r1, r2 = r[0], r[1], r[2]
    for k in range(n):
        u0, u1, u2, w = quat_xyzw[k, 0], quat_xyzw[k, 1], quat_xyzw[k, 2], quat_xyzw[k, 3]
        c0, c1, c2 = _cross(u0, u1, u2, r0, r1, r2)
        d0, d1, d2 = _cross(u0, u1, u2, c0 + w * r0, c1 + w * r1, c2 + w * r2)
        out[k, 0] = position[k, 0] + r0 + 2.0 * d0
        out[k, 1] = position[k, 1] + r1 + 2.0 * d1
        out[k, 2] = position[k, 2] + r2 + 2.0 * d2
    return out


@jit
def specific_force_rows(f_cm, omega, alpha, r):
    """Specific force (n, 3) at the body point r (3,) of CM specific forces f_cm, rates
    omega and angular accelerations alpha (n, 3): ``f_cm + alpha x r + omega x (omega x r)``."""
    n = f_cm.shape[0]
    out = np.empty((n, 3))
    r0, r1, r2 = r[0], r[1], r[2]
    for k in range(n):
        a0, a1, a2 = _cross(alpha[k, 0], alpha[k, 1], alpha[k, 2], r0, r1, r2)
        w0, w1, w2 = omega[k, 0], omega[k, 1], omega[k, 2]
        c0, c1, c2 = _cross(w0, w1, w2, r0, r1, r2)
        d0, d1, d2 = _cross(w0, w1, w2, c0, c1, c2)
        out[k, 0] = f_cm[k, 0] + a0 + d0
        out[k, 1] = f_cm[k, 1] + a1 + d1
        out[k, 2] = f_cm[k, 2] + a2 + d2
    return out


@jit
def imu_rows(truth, r, gyro_errors, accel_errors, gyro_limit, accel_limit):
    """(n, 6) readings (rates rad/s, specific forces m/s^2) of the IMU at r (3,) from truth
    rows (n, >= 9: rates, angular accelerations, CM specific forces, as in
    :func:`truth_rows`): :func:`specific_force_rows`, then each quantity's errors (n, 3)
    added and saturated at +-limit (3,)."""
    n = truth.shape[0]
    f = specific_force_rows(truth[:, 6:9], truth[:, 0:3], truth[:, 3:6], r)
    out = np.empty((n, 6))
    readings_rows(truth[:, 0:3], gyro_errors, gyro_limit, out[:, 0:3])
    readings_rows(f, accel_errors, accel_limit, out[:, 3:6])
    return out
