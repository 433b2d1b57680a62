"""What the dynamics publishes every step, as bytes, compiled: the numbers of
:mod:`chute_sim.core.outputs` for one state written into their messages' templates
(:mod:`chute_common.cdr_rows`).

The dynamics node opens every air sample with the two poses and ``/clock``
(:func:`pose_rows`) and publishes the odometries, the riser's wrench and the state vector
at every output time (:func:`state_rows`). The templates are the scalar packers' messages
(:func:`chute_common.messages.frame_layout`, :func:`~chute_common.messages.joint_state_layout`)
with zero numbers, so the bytes are theirs: one compiled call a step instead of a dozen
numpy calls and ``struct`` packs.
"""
from __future__ import annotations

import numpy as np

from chute_common.cdr_rows import put_doubles, put_stamp
from chute_common.jit import jit

from chute_sim.core import outputs as O

__all__ = ["pose_rows", "state_rows", "ODOMETRY_TWIST_AT"]

ODOMETRY_TWIST_AT = 8 * 43          # the twist's doubles after the pose's: 7 + 36 covariance


@jit
def _message(template, ns):
    """A copy of ``template`` stamped ns."""
    row = template.copy()
    put_stamp(row, ns)
    return row


@jit
def pose_rows(x, l1, ns, canopy_template, payload_template, at, clock_template):
    """(canopy PoseStamped, payload PoseStamped, Clock) uint8 rows of state x (26,) at
    stamp ns, the canopy's CP l1 (m) up its axis: each pose's position and x y z w at
    its first double ``at``."""
    po = np.empty((1, O.N_POSE))
    O.poses(x.reshape((1, 26)), np.full(1, l1), po)
    canopy = _message(canopy_template, ns)
    put_doubles(canopy, at, po[0, O.PO_CANOPY:O.PO_CANOPY + 7])
    payload = _message(payload_template, ns)
    put_doubles(payload, at, po[0, O.PO_PAYLOAD:O.PO_PAYLOAD + 7])
    return canopy, payload, _message(clock_template, ns)


@jit
def state_rows(x, tension, direction, specific_force, l1, l3, air, ns, canopy_odometry,
               canopy_at, payload_odometry, payload_at, wrench, wrench_at, joint_state,
               joint_at):
    """(canopy Odometry, payload Odometry, riser WrenchStamped, state JointState) uint8
    rows at stamp ns of state x (26,) with its riser tension (N), direction (3, E), the
    payload's specific force (3, report body axes), the canopy CP's l1 and the attach
    point's l3 (m) and the held air (6: canopy, payload wind, m/s, map): each template's
    doubles from its first double ``*_at``."""
    X = x.reshape((1, 26))
    po = np.empty((1, O.N_POSE))
    O.poses(X, np.full(1, l1), po)
    ou = np.empty((1, O.N_OUTPUT))
    O.outputs(X, np.full(1, tension), direction.reshape((1, 3)),
              specific_force.reshape((1, 3)), np.full(1, l1), np.full(1, l3), ou)
    canopy = _message(canopy_odometry, ns)
    put_doubles(canopy, canopy_at, po[0, O.PO_CANOPY:O.PO_CANOPY + 7])
    put_doubles(canopy, canopy_at + ODOMETRY_TWIST_AT, ou[0, O.OU_CANOPY_V:O.OU_CANOPY_V + 6])
    payload = _message(payload_odometry, ns)
    put_doubles(payload, payload_at, po[0, O.PO_PAYLOAD:O.PO_PAYLOAD + 7])
    put_doubles(payload, payload_at + ODOMETRY_TWIST_AT,
                ou[0, O.OU_PAYLOAD_V:O.OU_PAYLOAD_V + 6])
    force = _message(wrench, ns)
    put_doubles(force, wrench_at, ou[0, O.OU_FORCE:O.OU_FORCE + 6])
    state = _message(joint_state, ns)
    put_doubles(state, joint_at, x)
    put_doubles(state, joint_at + 8 * 26, air)
    return canopy, payload, force, state
