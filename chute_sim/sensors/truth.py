"""What the sensors sense, from the model's state at their sample times (no errors).

A sensor sample is the state x (26, chute_sim.core.state: E frame, z down; report body
axes), its derivative and the payload's specific force at the CM (report body axes),
all at the sample's time. The payload's ROS body frame (REP-103: x forward, z toward the
nose) is its report frame turned 180 deg about x: a body vector (a, b, c) reads
(a, -b, -c); map is E turned the same way.
"""
from __future__ import annotations

import numpy as np

__all__ = ["PayloadTruth", "payload_truth", "cross"]


def cross(a, b) -> np.ndarray:
    """Cross products of 3-vectors along the last axis (a, b broadcast): the products and
    differences of ``np.cross`` in its order, so the same bits, without its generic
    axis handling (~20 us a call on the few rows of one step, a dozen calls a step)."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=-1)


class PayloadTruth:
    """The payload at n sample times: body rates omega (n, 3) rad/s, angular acceleration
    alpha (n, 3) rad/s^2 and CM specific force (n, 3) m/s^2 in the payload frame; the CM
    in map (n, 3) m, the attitude (n, 4) x y z w payload -> map, and the CM's velocity in
    map (n, 3) m/s."""

    def __init__(self, omega, alpha, specific_force, position, quat_xyzw, velocity):
        self.omega, self.alpha, self.specific_force = omega, alpha, specific_force
        self.position, self.quat_xyzw, self.velocity = position, quat_xyzw, velocity

    def point(self, r_body) -> np.ndarray:
        """Map positions (n, 3) of the point r_body (3,) of the payload frame, m."""
        q = self.quat_xyzw
        u, w = q[:, :3], q[:, 3:4]
        r = np.broadcast_to(np.asarray(r_body, dtype=float), u.shape)
        # v' = v + 2 u x (u x v + w v), the unit quaternion (u, w) applied to v
        return self.position + r + 2.0 * cross(u, cross(u, r) + w * r)


def _ros(v):
    return np.column_stack([v[:, 0], -v[:, 1], -v[:, 2]])


def payload_truth(X, XDOT, specific_force_report) -> PayloadTruth:
    """:class:`PayloadTruth` of states X (n, 26), their derivatives XDOT (n, 26) and the
    payload's CM specific forces (n, 3, report body axes)."""
    X = np.asarray(X, dtype=float).reshape(-1, 26)
    XDOT = np.asarray(XDOT, dtype=float).reshape(-1, 26)
    q = X[:, 16:20]
    s = 1.0 / np.linalg.norm(q, axis=1, keepdims=True)          # the state's drift removed
    q = q * s
    quat = np.column_stack([q[:, 1], -q[:, 2], -q[:, 3], q[:, 0]])
    return PayloadTruth(omega=_ros(X[:, 23:26]), alpha=_ros(XDOT[:, 23:26]),
                        specific_force=_ros(np.asarray(specific_force_report, dtype=float)
                                            .reshape(-1, 3)),
                        position=_ros(X[:, 13:16]), quat_xyzw=quat, velocity=_ros(X[:, 20:23]))
