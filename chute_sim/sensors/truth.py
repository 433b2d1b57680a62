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
    """The payload at n sample times, from the (n, 19) rows ``table`` of
    :func:`~chute_sim.sensors.kinematics.truth_rows`: body rates omega (n, 3) rad/s,
    angular acceleration alpha (n, 3) rad/s^2 and CM specific force (n, 3) m/s^2 in the
    payload frame; the CM in map (n, 3) m, the attitude (n, 4) x y z w payload -> map, and
    the CM's velocity in map (n, 3) m/s (views of the table)."""

    def __init__(self, table):
        self.table = table
        self.omega, self.alpha, self.specific_force = table[:, 0:3], table[:, 3:6], table[:, 6:9]
        self.position, self.quat_xyzw = table[:, 9:12], table[:, 12:16]
        self.velocity = table[:, 16:19]

    def point(self, r_body, rows=None) -> np.ndarray:
        """Map positions (n, 3) of the point r_body (3,) of the payload frame, m: at every
        sample, or at the samples ``rows`` (an index array) only."""
        t = self.table if rows is None else self.table[rows]
        # v' = v + 2 u x (u x v + w v), the unit quaternion (u, w) applied to v
        return point_rows(t[:, 9:12], t[:, 12:16], np.asarray(r_body, dtype=float))


def payload_truth(X, XDOT, specific_force_report) -> PayloadTruth:
    """:class:`PayloadTruth` of states X (n, 26), their derivatives XDOT (n, 26) and the
    payload's CM specific forces (n, 3, report body axes)."""
    # the quaternion divided by its norm: the state's drift removed
    return PayloadTruth(truth_rows(np.asarray(X, dtype=float).reshape(-1, 26),
                                   np.asarray(XDOT, dtype=float).reshape(-1, 26),
                                   np.asarray(specific_force_report, dtype=float)
                                   .reshape(-1, 3)))
