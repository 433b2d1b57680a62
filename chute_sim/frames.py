"""Reference frames, quaternions, direction cosines and Euler angles.

Inside the model every vector is in the report's frames (NASA CR-120326, Fig. 4):

* earth frame **E**: X_E downrange, Y_E cross-range to the right, Z_E **down**
  (altitude h = -Z_E);
* body frames: origin on the body axis, Z_1 from the parachute CM toward the
  confluence point, Z_3 toward the payload's engine end (both point down in normal
  descent), X axes initially in the vertical plane of the initial velocity.

Attitudes are unit quaternions ``q = (w, x, y, z)`` that rotate body vectors into E:
``v_E = R(q) v_body``. In the report's notation ``R = [B]^T`` (its eq. 1C). The report's
Euler angles (psi about Z, then theta about Y, then phi about X) are derived outputs
only, so no attitude singularity can stop a run.

On ROS topics (REP-103) the world frame is ``map``, ENU, and body frames are FLU-like.
The report's downrange axis X_E is map +x (east), so E -> map is a rotation of 180 deg
about x: ``(x, y, z)_map = (X_E, -Y_E, -Z_E)``; each body frame is turned the same way,
which makes a body's ROS z axis point up its axis (toward the canopy apex, toward the
payload's nose) in normal descent.

The quaternion and rotation functions here are the Python face of the compiled
:mod:`chute_sim.core.rotation` (the right-hand side calls those directly); the
``*_array`` helpers are numpy, for outputs.
"""
from __future__ import annotations

import math

import numpy as np

from chute_sim.core import rotation as _rot

__all__ = [
    "quat_to_dcm", "quat_mul", "quat_normalize", "quat_from_euler", "euler_from_quat",
    "rotate", "rotate_inv", "cross", "dot", "e_to_map", "quat_e_to_map",
    "cone_angle", "euler_series", "euler_from_dcm_array",
]


def cross(a, b):
    """Cross product of two 3-vectors, a tuple."""
    return _rot.cross(float(a[0]), float(a[1]), float(a[2]), float(b[0]), float(b[1]),
                      float(b[2]))


def dot(a, b) -> float:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def quat_to_dcm(q):
    """Rotation matrix R (body -> E) of a unit quaternion, as a 9-tuple, row-major."""
    return _rot.dcm(float(q[0]), float(q[1]), float(q[2]), float(q[3]))


def rotate(R, v):
    """R v for a row-major 9-tuple R (body -> E)."""
    return _rot.rotate(tuple(float(c) for c in R), float(v[0]), float(v[1]), float(v[2]))


def rotate_inv(R, v):
    """R^T v (E -> body): the report's [B] v."""
    return _rot.rotate_inv(tuple(float(c) for c in R), float(v[0]), float(v[1]),
                           float(v[2]))


def quat_mul(p, q):
    """Hamilton product p * q."""
    return _rot.quat_mul(*(float(c) for c in p), *(float(c) for c in q))


def quat_normalize(q):
    n = math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    if not n > 0.0:
        raise ValueError(f"quaternion {q} has no direction")
    return _rot.quat_normalize(*(float(c) for c in q))


def quat_from_euler(phi: float, theta: float, psi: float):
    """Quaternion (body -> E) of the report's Euler angles, radians.

    The report's DCM (eq. 2) is [B] = R_x(phi) R_y(theta) R_z(psi) (E -> body);
    its transpose is the body -> E rotation Rz(psi) Ry(theta) Rx(phi).
    """
    return _rot.quat_from_euler(float(phi), float(theta), float(psi))


def euler_from_quat(q):
    """The report's Euler angles (phi, theta, psi), radians, from a quaternion.

    From [B] = R^T: theta = -asin(B13), psi = atan2(B12, B11), phi = atan2(B23, B33).
    """
    return _rot.euler_from_quat(float(q[0]), float(q[1]), float(q[2]), float(q[3]))


def euler_series(Q) -> np.ndarray:
    """The report's Euler angles (phi, theta, psi), radians, of each quaternion row of
    Q (n, 4), as (n, 3): :func:`euler_from_quat` row by row, in one compiled call."""
    Q = np.ascontiguousarray(Q, dtype=float)
    out = np.empty((Q.shape[0], 3))
    _rot.euler_series(Q, out)
    return out


def cone_angle(q) -> float:
    """Angle between the body Z axis and the vertical, rad: acos(cos(theta) cos(phi)).

    cos(theta) cos(phi) = B33 = R33 (report, text under Fig. 24).
    """
    R = quat_to_dcm(q)
    return math.acos(max(-1.0, min(1.0, R[8])))


# -- REP-103 output frames -------------------------------------------------------------

def e_to_map(v):
    """A vector in the report's earth frame E expressed in ``map`` (ENU)."""
    return (v[0], -v[1], -v[2])


def quat_e_to_map(q):
    """Orientation (w, x, y, z) of a body's ROS frame in ``map``.

    R_map,ros = C R C with C = diag(1, -1, -1) (180 deg about x), i.e. the quaternion
    conjugated by (0, 1, 0, 0): (w, x, y, z) -> (w, x, -y, -z).
    """
    return (q[0], q[1], -q[2], -q[3])


def euler_from_dcm_array(R: np.ndarray) -> np.ndarray:
    """Report Euler angles (phi, theta, psi) for an array of body->E matrices (..., 3, 3)."""
    theta = -np.arcsin(np.clip(R[..., 2, 0], -1.0, 1.0))
    psi = np.arctan2(R[..., 1, 0], R[..., 0, 0])
    phi = np.arctan2(R[..., 2, 1], R[..., 2, 2])
    return np.stack([phi, theta, psi], axis=-1)
