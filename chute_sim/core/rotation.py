"""Quaternions and direction cosines on plain floats (compiled).

Attitudes are unit quaternions q = (w, x, y, z) that rotate body vectors into the earth
frame E: v_E = R(q) v_body, R row-major as a 9-tuple (R[3 i + j] = R_ij). In the report's
notation R = [B]^T (eq. 1C). :mod:`chute_sim.frames` is the Python face of these kernels.
"""
from __future__ import annotations

import math

from chute_common.jit import jit


@jit
def copy_into(dst, src):
    """dst[i] = src[i] for every i of src (a loop: numba's slice assignment compiles its
    shape-error formatting, seconds of compile time)."""
    for i in range(src.shape[0]):
        dst[i] = src[i]


@jit
def fill(dst, value):
    """Every element of dst set to value."""
    for i in range(dst.shape[0]):
        dst[i] = value


@jit
def dcm(w, x, y, z):
    """R(q) (body -> E) of a unit quaternion, row-major 9-tuple."""
    xx, yy, zz = x * x, y * y, z * z
    xy, xz, yz = x * y, x * z, y * z
    wx, wy, wz = w * x, w * y, w * z
    return (1.0 - 2.0 * (yy + zz), 2.0 * (xy - wz), 2.0 * (xz + wy),
            2.0 * (xy + wz), 1.0 - 2.0 * (xx + zz), 2.0 * (yz - wx),
            2.0 * (xz - wy), 2.0 * (yz + wx), 1.0 - 2.0 * (xx + yy))


@jit
def unit_dcm(w, a, b, c):
    """R of the quaternion (w, a, b, c) normalised first (the state's quaternions drift)."""
    s = 1.0 / math.sqrt(w * w + a * a + b * b + c * c)
    return dcm(w * s, a * s, b * s, c * s)


@jit
def rotate(R, v0, v1, v2):
    """R v (body -> E) for a row-major 9-tuple R."""
    return (R[0] * v0 + R[1] * v1 + R[2] * v2,
            R[3] * v0 + R[4] * v1 + R[5] * v2,
            R[6] * v0 + R[7] * v1 + R[8] * v2)


@jit
def rotate_inv(R, v0, v1, v2):
    """R^T v (E -> body): the report's [B] v."""
    return (R[0] * v0 + R[3] * v1 + R[6] * v2,
            R[1] * v0 + R[4] * v1 + R[7] * v2,
            R[2] * v0 + R[5] * v1 + R[8] * v2)


@jit
def cross(a0, a1, a2, b0, b1, b2):
    """a x b."""
    return (a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0)


@jit
def quat_mul(pw, px, py, pz, qw, qx, qy, qz):
    """The Hamilton product p q."""
    return (pw * qw - px * qx - py * qy - pz * qz,
            pw * qx + px * qw + py * qz - pz * qy,
            pw * qy - px * qz + py * qw + pz * qx,
            pw * qz + px * qy - py * qx + pz * qw)


@jit
def quat_normalize(w, x, y, z):
    """q / |q| (NaN for a zero quaternion)."""
    n = math.sqrt(w * w + x * x + y * y + z * z)
    return (w / n, x / n, y / n, z / n)


@jit
def quat_rate(w, x, y, z, p, q, r):
    """dq/dt = q (0, omega) / 2 for body rates omega = (p, q, r), rad/s."""
    return (0.5 * (-x * p - y * q - z * r), 0.5 * (w * p + y * r - z * q),
            0.5 * (w * q - x * r + z * p), 0.5 * (w * r + x * q - y * p))


@jit
def quat_from_euler(phi, theta, psi):
    """Quaternion (body -> E) of the report's Euler angles (rad): psi about Z, then theta
    about Y, then phi about X; [B] = R_x(phi) R_y(theta) R_z(psi) (eq. 2) is R^T."""
    cf, sf = math.cos(phi / 2), math.sin(phi / 2)
    ct, st = math.cos(theta / 2), math.sin(theta / 2)
    cp, sp = math.cos(psi / 2), math.sin(psi / 2)
    return (cp * ct * cf + sp * st * sf,
            cp * ct * sf - sp * st * cf,
            cp * st * cf + sp * ct * sf,
            sp * ct * cf - cp * st * sf)


@jit
def euler_from_quat(w, x, y, z):
    """The report's Euler angles (phi, theta, psi), rad, of a unit quaternion.

    From [B] = R^T: theta = -asin(B13), psi = atan2(B12, B11), phi = atan2(B23, B33).
    """
    R = dcm(w, x, y, z)
    theta = -math.asin(max(-1.0, min(1.0, R[6])))
    return math.atan2(R[7], R[8]), theta, math.atan2(R[3], R[0])


@jit
def euler_series(Q, out):
    """:func:`euler_from_quat` of each row of Q (n, 4: w, x, y, z) into out (n, 3: phi,
    theta, psi), rad: a run's attitude history in one call."""
    for i in range(Q.shape[0]):
        phi, theta, psi = euler_from_quat(Q[i, 0], Q[i, 1], Q[i, 2], Q[i, 3])
        out[i, 0], out[i, 1], out[i, 2] = phi, theta, psi
