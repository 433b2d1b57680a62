"""The bodies' frames for /tf (tf2_msgs/TFMessage), from the model's state.

Three transforms from ``map`` (REP-103 ENU), each the pose of a child frame:

* ``canopy``: origin at the canopy's centre of pressure, z up the canopy axis toward the
  apex (docs/interfaces.md);
* ``payload``: origin at the payload CM, z toward its nose (the riser attach point);
* ``confluence``: origin at the confluence point of the suspension lines, where the
  riser starts (with elastic lines it sits ``delta`` below the canopy's unstretched
  confluence point, the stretch the model solves for), axes the canopy's.

And on /tf_static the sensors' frames on the payload (``imu``, ``baro``, ``gnss``: origin
at the sensor's ``position_m``, axes the payload's).

The state is the model's (chute_sim.dynamics: E frame x downrange = east, y south, z
down; quaternions w x y z, report body -> E, report body axes the ROS ones turned 180
deg about x). Pure numpy, the same numbers whether a batch run, the recorder or the live
view builds them.
"""
from __future__ import annotations

import numpy as np

from chute_common import messages as M

__all__ = ["WORLD", "BODY_FRAMES", "frames_of", "tf_bytes", "tf_static_bytes"]

WORLD = "map"
BODY_FRAMES = ("canopy", "payload", "confluence")


def _axis_z(q):
    """Third column of R(q) (the report body z axis in E) of quaternions (n, 4) w x y z,
    as chute_sim.core.rotation.dcm computes it (no renormalisation)."""
    w, x, y, z = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    return np.column_stack([2.0 * (x * z + w * y), 2.0 * (y * z - w * x),
                            1.0 - 2.0 * (x * x + y * y)])


def _to_map(v):
    return np.column_stack([v[:, 0], -v[:, 1], -v[:, 2]])


def _quat_map_xyzw(q):
    """Report body -> E quaternions (n, 4) w x y z as ROS body -> map x y z w."""
    return np.column_stack([q[:, 1], -q[:, 2], -q[:, 3], q[:, 0]])


def frames_of(X, l1_m, delta_m=0.0):
    """{frame: (positions (n, 3) m, quaternions x y z w (n, 4))} in map of states X
    (n, 26): the canopy CP l1 (m, (n,) or scalar: a staged run's CP moves with its
    stage) up the canopy axis from the confluence point r_O, the
    payload CM, the confluence point delta (m, (n,) or scalar) below r_O along the axis."""
    X = np.asarray(X, dtype=float).reshape(-1, 26)
    q1, q3 = X[:, 3:7], X[:, 16:20]
    z1 = _axis_z(q1)                                   # report z1: from the CM toward O
    r_o = X[:, 0:3]
    delta = np.broadcast_to(np.asarray(delta_m, dtype=float), (len(X),))[:, None]
    l1 = np.broadcast_to(np.asarray(l1_m, dtype=float), (len(X),))[:, None]
    canopy_q = _quat_map_xyzw(q1)
    return {"canopy": (_to_map(r_o - l1 * z1), canopy_q),
            "payload": (_to_map(X[:, 13:16]), _quat_map_xyzw(q3)),
            "confluence": (_to_map(r_o + delta * z1), canopy_q)}


def tf_bytes(stamps_ns, frames) -> list:
    """/tf messages (bytes) stamped stamps_ns (n, integer ns) of :func:`frames_of`'s
    frames."""
    out = []
    names = [n for n in BODY_FRAMES if n in frames]
    for k, ns in enumerate(np.asarray(stamps_ns, dtype=np.int64).reshape(-1).tolist()):
        out.append(M.tf_message_bytes(0.0, WORLD, [
            (n, frames[n][0][k].tolist(), frames[n][1][k].tolist()) for n in names], t_ns=ns))
    return out


def tf_static_bytes(sensor_frames) -> bytes:
    """/tf_static (one message, stamp 0): each (frame, position_m on the payload) as a
    child of ``payload`` with the payload's axes."""
    return M.tf_message_bytes(0.0, "payload", [(name, tuple(float(v) for v in pos),
                                                (0.0, 0.0, 0.0, 1.0))
                                               for name, pos in sensor_frames])


class StateFrames:
    """/tf from /chute/state messages (the recorder and the live view, where no /tf is on
    the wire): the canopy CP at the scenario's L1 from r_O and, with elastic lines, the
    confluence point's stretch solved by the scenario's model at the message's state and
    held air, as the batch run's evaluation does. (The quasi-static ``chuter`` model holds
    its stretch outside the state: there it is the model's starting one, within
    centimetres.)"""

    def __init__(self, l1_m: float, model=None):
        self.l1 = float(l1_m)
        self.model = model                # None: rigid lines, no stretch

    @classmethod
    def from_document(cls, doc: dict) -> "StateFrames":
        """From a /chute/scenario document (``{"scenario", "source", "derived"}``)."""
        l1 = doc["derived"]["canopy_cp_from_confluence_m"]
        if not (doc["scenario"].get("riser") or {}).get("elastic", False):
            return cls(l1)
        from pathlib import Path

        from chute_sim.dynamics import Model
        from chute_sim.scenario import parse_scenario
        source = doc.get("source") or "<scenario>"
        sc = parse_scenario(doc["scenario"], source, Path(source).parent)
        return cls(l1, Model(sc.model))

    def frames(self, t_s: float, values) -> dict:
        """:func:`frames_of` of one /chute/state's values (26 states, then the air held at
        the parachute and the payload, ENU)."""
        v = np.asarray(values, dtype=float)
        return frames_of(v[None, :26], self.l1, self._delta(t_s, v))

    def _delta(self, t_s: float, v) -> float:
        """The confluence point's stretch at one /chute/state's values, m (0: rigid)."""
        if self.model is None:
            return 0.0
        air = ((v[26], -v[27], -v[28]), (v[29], -v[30], -v[31]))     # ENU -> E
        return self.model.evaluate(t_s, v[:26], air).confluence_offset_m

    def tf_many(self, stamps_ns, values) -> list:
        """/tf bytes of /chute/state messages: stamps (int ns) and values (each the 26
        states and the held air, as :meth:`frames`), built together; the bytes of
        :meth:`tf_message` one by one."""
        V = np.asarray(values, dtype=float).reshape(-1, 32)
        X = V[:, :26]
        delta = [self._delta(t / 1e9, v) for t, v in zip(stamps_ns, V)]
        return tf_bytes(stamps_ns, frames_of(X, self.l1, delta))

    def tf_message(self, joint_state):
        """(t_ns, /tf bytes, {frame: (position, quaternion)}) of a decoded /chute/state,
        or None if it does not hold a state."""
        if len(joint_state.position) < 32:
            return None
        stamp = joint_state.header.stamp
        t_ns = stamp.sec * 1_000_000_000 + stamp.nanosec
        frames = self.frames(t_ns / 1e9, joint_state.position)
        data = tf_bytes([t_ns], frames)[0]
        return t_ns, data, {k: (p[0].tolist(), q[0].tolist()) for k, (p, q) in frames.items()}
