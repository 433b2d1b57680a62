"""What the sensors sense, from the model's state at their sample times (no errors).

A sensor sample is the state x (26, chute_sim.core.state: E frame, z down; report body
axes), its derivative and the payload's specific force at the CM (report body axes),
all at the sample's time. The payload's ROS body frame (REP-103: x forward, z toward the
nose) is its report frame turned 180 deg about x: a body vector (a, b, c) reads
(a, -b, -c); map is E turned the same way.
"""
from __future__ import annotations

import numpy as np

from chute_sim.sensors.kinematics import point_rows, truth_rows

__all__ = ["PayloadTruth", "payload_truth"]


class PayloadTruth:
    """The payload at n sample times: body rates omega (n, 3) rad/s, angular acceleration
    alpha (n, 3) rad/s^2 and CM specific force (n, 3) m/s^2 in the payload frame; the CM
    in map (n, 3) m, the attitude (n, 4) x y z w payload -> map, and the CM's velocity in
    map (n, 3) m/s."""

    def __init__(self, omega, alpha, specific_force, position, quat_xyzw, velocity,
                 table=None):
        self.omega, self.alpha, self.specific_force = omega, alpha, specific_force
        self.position, self.quat_xyzw, self.velocity = position, quat_xyzw, velocity
        self.table = table      # the (n, 19) rows of kinematics.truth_rows, if built so

    def point(self, r_body) -> np.ndarray:
        """Map positions (n, 3) of the point r_body (3,) of the payload frame, m."""
        # v' = v + 2 u x (u x v + w v), the unit quaternion (u, w) applied to v
        return point_rows(self.position, self.quat_xyzw, np.asarray(r_body, dtype=float))


def payload_truth(X, XDOT, specific_force_report) -> PayloadTruth:
    """:class:`PayloadTruth` of states X (n, 26), their derivatives XDOT (n, 26) and the
    payload's CM specific forces (n, 3, report body axes)."""
    # the quaternion divided by its norm: the state's drift removed
    t = truth_rows(np.asarray(X, dtype=float).reshape(-1, 26),
                   np.asarray(XDOT, dtype=float).reshape(-1, 26),
                   np.asarray(specific_force_report, dtype=float).reshape(-1, 3))
    return PayloadTruth(omega=t[:, 0:3], alpha=t[:, 3:6], specific_force=t[:, 6:9],
                        position=t[:, 9:12], quat_xyzw=t[:, 12:16], velocity=t[:, 16:19],
                        table=t)
