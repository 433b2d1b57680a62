"""The dynamics' side of the topic contract (docs/interfaces.md): names, types, QoS,
and the messages one step of a run publishes.

The batch recorder and the live dynamics node both call :class:`DynamicsMessages`, so a
bag written by ``chute simulate`` and one recorded from the node graph hold the same
bytes for the same run. Frames (REP-103): world ``map`` ENU (x = the report's downrange),
body frames ``canopy`` (origin at the canopy's centre of pressure, z up the axis toward
the apex) and ``payload`` (origin at the payload CM, z toward its nose/attach point).
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass

import numpy as np

from chute_common import messages as M

from chute_sim.core import outputs as O
from chute_sim.core.message_rows import pose_rows, state_rows
from chute_sim.dynamics import STATE_NAMES
from chute_sim.sensors.suite import SensorSuite
from chute_sim.transforms import frames_of, tf_bytes, tf_static_bytes
from chute_sim.frames import cone_angle, e_to_map, euler_from_quat, quat_e_to_map, quat_to_dcm

__all__ = ["Topic", "TOPICS", "WORLD_FRAME", "CANOPY_FRAME", "PAYLOAD_FRAME",
           "STATE_MESSAGE_NAMES", "DynamicsMessages", "ros_body_vector", "xyzw"]

WORLD_FRAME = "map"
CANOPY_FRAME = "canopy"
PAYLOAD_FRAME = "payload"


@dataclass(frozen=True)
class Topic:
    name: str
    msgtype: str
    qos: str            # reliable | transient_local | best_effort
    rate: str           # when it is published
    publisher: str
    description: str


_T = [
    Topic("/clock", "rosgraph_msgs/msg/Clock", "reliable", "every air sample",
          "dynamics", "simulation time, the run's time source (every message is stamped with it)"),
    Topic("/chute/canopy/pose", "geometry_msgs/msg/PoseStamped", "reliable", "every air sample",
          "dynamics", "canopy frame in map: origin at the canopy CP"),
    Topic("/chute/payload/pose", "geometry_msgs/msg/PoseStamped", "reliable", "every air sample",
          "dynamics", "payload frame in map: origin at the payload CM"),
    Topic("/chute/canopy/odom", "nav_msgs/msg/Odometry", "reliable", "output interval",
          "dynamics", "canopy pose and twist (twist in the canopy frame, REP-105)"),
    Topic("/chute/payload/odom", "nav_msgs/msg/Odometry", "reliable", "output interval",
          "dynamics", "payload pose and twist (twist in the payload frame)"),
    Topic("/chute/riser/force", "geometry_msgs/msg/WrenchStamped", "reliable", "output interval",
          "dynamics", "riser force on the payload (payload frame, N); torque about the CM"),
    Topic("/chute/payload/imu", "sensor_msgs/msg/Imu", "reliable", "sensors.imu.rate_hz",
          "dynamics", "the IMU: body rates and specific force with its errors, frame imu"),
    Topic("/chute/payload/baro", "sensor_msgs/msg/FluidPressure", "reliable",
          "sensors.barometer.rate_hz", "dynamics",
          "the barometer: static pressure, Pa, with its errors, frame baro"),
    Topic("/chute/payload/temperature", "sensor_msgs/msg/Temperature", "reliable",
          "sensors.barometer.rate_hz", "dynamics",
          "the barometer's temperature, degC, with its errors, frame baro"),
    Topic("/chute/payload/gnss", "sensor_msgs/msg/NavSatFix", "reliable",
          "sensors.gnss.rate_hz", "dynamics",
          "the GNSS fix of the antenna: WGS 84, covariance, status; latency_s after its stamp"),
    Topic("/tf", "tf2_msgs/msg/TFMessage", "reliable", "output interval", "recorder",
          "map -> canopy, payload, confluence (in bags: no tf2 messages for rclpy on PyPI)"),
    Topic("/tf_static", "tf2_msgs/msg/TFMessage", "transient_local", "once", "recorder",
          "payload -> imu, baro, gnss (the sensors' places)"),
    Topic("/chute/state", "sensor_msgs/msg/JointState", "reliable", "output interval",
          "dynamics", "the model's state vector and the held air data, by name"),
    Topic("/chute/markers", "visualization_msgs/msg/MarkerArray", "reliable", "2 Hz sim time",
          "dynamics", "canopy, lines, riser and payload for RViz / Foxglove"),
    Topic("/chute/scenario", "std_msgs/msg/String", "transient_local", "once",
          "dynamics", "the resolved scenario as JSON, with derived geometry"),
    Topic("/chute/events", "std_msgs/msg/String", "transient_local", "on event",
          "dynamics", "JSON events: start, water_impact, t_max, fault; a "
          "recovery sequence's stage_start, line_stretch, inflated, command"),
    Topic("/diagnostics", "diagnostic_msgs/msg/DiagnosticArray", "reliable", "1 Hz",
          "dynamics, environment, analysis", "status of each node"),
    Topic("/chute/env/wind", "geometry_msgs/msg/TwistWithCovarianceStamped", "reliable",
          "per payload pose", "environment",
          "air-mass velocity at the payload CP, map ENU m/s (blowing to)"),
    Topic("/chute/env/wind/canopy", "geometry_msgs/msg/TwistWithCovarianceStamped", "reliable",
          "per canopy pose", "environment", "air-mass velocity at the canopy CP"),
    Topic("/chute/env/gust", "geometry_msgs/msg/Vector3Stamped", "reliable", "per payload pose",
          "environment", "the gust part of /chute/env/wind"),
    Topic("/chute/env/atmosphere", "sensor_msgs/msg/JointState", "reliable", "per payload pose",
          "environment", "density kg/m^3, pressure Pa, temperature K at the payload CP"),
    Topic("/chute/analysis/modes", "diagnostic_msgs/msg/DiagnosticArray", "reliable",
          "per analysis time", "analysis", "eigenvalues and named modes at one frozen point"),
]
TOPICS = {t.name: t for t in _T}

AIR_NAMES = ("air1.east", "air1.north", "air1.up", "air3.east", "air3.north", "air3.up")
STATE_MESSAGE_NAMES = tuple(STATE_NAMES) + AIR_NAMES


def xyzw(q_wxyz):
    return (q_wxyz[1], q_wxyz[2], q_wxyz[3], q_wxyz[0])


def ros_body_vector(v):
    """A vector in a report body frame expressed in its ROS body frame (180 deg about x)."""
    return (v[0], -v[1], -v[2])


# -- what the messages carry, for many states at once (chute_sim.core.outputs) --------------

@dataclass
class Poses:
    """Both bodies' ROS frames in map for states (n, 26): positions (n, 3), x y z w (n, 4)."""

    canopy: np.ndarray
    canopy_xyzw: np.ndarray
    payload: np.ndarray
    payload_xyzw: np.ndarray


def _rows(X) -> np.ndarray:
    return np.ascontiguousarray(np.asarray(X, dtype=float).reshape(-1, 26))


def _seconds(ns) -> np.ndarray:
    """Stamps (int ns) as times, s."""
    return np.asarray(ns, dtype=np.int64) * 1e-9


def _per_row(v, n: int) -> np.ndarray:
    """A length (m) for every one of n rows: a scalar repeated, or the rows' own."""
    return np.ascontiguousarray(np.broadcast_to(np.asarray(v, dtype=float), (n,)))


def poses_of(X, l1) -> Poses:
    """The canopy frame (origin at its CP, L1 up the axis from r_O; ``l1`` a length or one
    per state) and the payload frame (at its CM) of states X (n, 26), map
    (:func:`chute_sim.core.outputs.poses`)."""
    X = _rows(X)
    out = np.empty((len(X), O.N_POSE))
    O.poses(X, _per_row(l1, len(X)), out)
    return Poses(out[:, O.PO_CANOPY:O.PO_CANOPY + 3], out[:, O.PO_CANOPY_Q:O.PO_CANOPY_Q + 4],
                 out[:, O.PO_PAYLOAD:O.PO_PAYLOAD + 3],
                 out[:, O.PO_PAYLOAD_Q:O.PO_PAYLOAD_Q + 4])


@dataclass
class Outputs:
    """What the output-interval messages carry for states (n, 26), ROS body frames:
    twists, the riser's force and torque on the payload, the payload's specific force."""

    canopy_velocity: np.ndarray     # (n, 3) of the canopy CP, canopy frame, m/s
    canopy_rates: np.ndarray        # (n, 3) rad/s
    payload_velocity: np.ndarray    # payload CM, payload frame
    payload_rates: np.ndarray
    riser_force: np.ndarray         # on the payload at its attach point, payload frame, N
    riser_torque: np.ndarray        # about the payload CM, N m
    specific_force: np.ndarray      # at the payload CM, payload frame, m/s^2


def outputs_of(X, tension, direction, specific_force, l1, l3) -> Outputs:
    """:class:`Outputs` of states X (n, 26) with their tensions (n,), riser directions
    (n, 3, E) and payload specific forces (n, 3, report body axes); ``l1``, ``l3`` lengths
    or one per state (:func:`chute_sim.core.outputs.outputs`)."""
    X = _rows(X)
    n = len(X)
    out = np.empty((n, O.N_OUTPUT))
    O.outputs(X, np.ascontiguousarray(np.asarray(tension, dtype=float).reshape(n)),
              np.ascontiguousarray(np.asarray(direction, dtype=float).reshape(n, 3)),
              np.ascontiguousarray(np.asarray(specific_force, dtype=float).reshape(n, 3)),
              _per_row(l1, n), _per_row(l3, n), out)
    return Outputs(*(out[:, i:i + 3] for i in range(0, O.N_OUTPUT, 3)))


STATE_TOPICS = ("/chute/canopy/odom", "/chute/payload/odom", "/chute/riser/force",
                "/chute/state")
"""The output-interval messages of :meth:`DynamicsMessages.state_messages`, in order."""


def _state(x) -> np.ndarray:
    """A state (26,) as the contiguous float64 array the compiled packers take."""
    return np.ascontiguousarray(x, dtype=np.float64).reshape(26)


class DynamicsMessages:
    """Builds what the dynamics publishes, as CDR bytes ready for a bag or a publisher:
    a step at a time (the node) or a stretch of a run at once (the batch recorder), with
    the same code and so the same bytes."""

    MARKER_PERIOD_S = 0.5

    def __init__(self, scenario, model, models=None):
        self.scenario = scenario
        self.model = model
        # a recovery sequence: the model in force at t (the node: the simulation's
        # current one; a batch bag: chute_sim.staging.model_in_force), whose canopy CP and
        # attach point move with the stages
        self.models = models
        self._next_marker = 0.0
        self._next_output = 0.0
        p = scenario.model.payload
        self._payload_radius = p.diameter_m / 2.0
        self._payload_length = p.length_m
        self._payload_center = (p.length_m / 2.0 - p.attach_to_cm_m)   # along +Z3 from the CM
        pc = scenario.model.parachute
        self._r0 = pc.skirt_radius_m
        self._lcp = pc.cp_ahead_of_skirt_m
        self._dome = M.canopy_dome_points(self._r0, pc.canopy_height_m, 12, 3)
        self._rims = [(math.cos(2.0 * math.pi * k / 12), math.sin(2.0 * math.pi * k / 12))
                      for k in range(12)]
        self.sensors = (SensorSuite(scenario.sensors, scenario.site)
                        if scenario.sensors is not None else None)
        # the templates of the compiled step packers (chute_sim.core.message_rows):
        # (template as a uint8 array, offset of its first double)
        def layout(template_and_at):
            template, at = template_and_at
            return np.frombuffer(template, dtype=np.uint8).copy(), at
        pose = layout(M.frame_layout("pose", WORLD_FRAME))
        self._pose_layout = (pose[0], pose[0], pose[1],
                             np.frombuffer(M.clock_bytes(0), dtype=np.uint8).copy())
        self._state_layout = (
            *layout(M.frame_layout("odometry", WORLD_FRAME, CANOPY_FRAME)),
            *layout(M.frame_layout("odometry", WORLD_FRAME, PAYLOAD_FRAME)),
            *layout(M.frame_layout("wrench", PAYLOAD_FRAME)),
            *layout(M.joint_state_layout(STATE_MESSAGE_NAMES, len(STATE_MESSAGE_NAMES))))

    # -- once ----------------------------------------------------------------------
    def scenario_message(self) -> bytes:
        """The resolved scenario and its derived geometry as JSON (std_msgs/String)."""
        sc = self.scenario
        pc = sc.model.parachute
        props = self.model.mass.properties(sc.model.density(sc.initial.altitude_m))
        doc = {"scenario": sc.resolved(), "source": sc.source, "derived": {
            "canopy_cp_from_confluence_m": props.cp_distance_m,
            "canopy_cm_from_confluence_m_at_start": props.cm_distance_m,
            "payload_cm_to_cp_m": sc.model.payload.cm_to_cp_m,
            "riser_length_m": sc.model.riser_length_m,
            "state_names": list(STATE_MESSAGE_NAMES),
            "frames": {"world": WORLD_FRAME, "canopy": CANOPY_FRAME, "payload": PAYLOAD_FRAME},
            # what a viewer draws (chute_analysis.app.view), m, along each body's ROS z
            "geometry": {
                "skirt_radius_m": self._r0, "canopy_height_m": pc.canopy_height_m,
                "cp_above_skirt_m": self._lcp, "payload_radius_m": self._payload_radius,
                "payload_length_m": self._payload_length,
                "payload_center_z_m": -self._payload_center,
                "attach_z_m": sc.model.payload.attach_to_cm_m},
            "site": sc.site.resolved(),
            # the sensors' frames on the payload (/tf_static) and the GNSS fix's latency
            "sensor_frames": ([[f, list(p)] for f, p in self.sensors.static_frames()]
                              if self.sensors is not None else []),
            "gnss_latency_s": (sc.sensors.gnss.latency_s
                               if sc.sensors is not None and sc.sensors.gnss is not None
                               else None),
        }}
        return M.string_bytes(json.dumps(doc, sort_keys=True, default=str))

    def event(self, t: float, kind: str, **data) -> bytes:
        return M.string_bytes(json.dumps({"t": t, "event": kind, **data}, sort_keys=True))

    # -- the lengths the frames need ----------------------------------------------------
    def lengths(self, t) -> tuple:
        """(l1, l3): the canopy CP from r_O and the attach point from the payload CM, m, at
        time(s) t — scalars of the one model, or one per time of a sequence's stages."""
        if self.models is None:
            return self.model.l1, self.model.l3
        ts = np.atleast_1d(np.asarray(t, dtype=float))
        pairs = [self.models(tk).reach(tk) for tk in ts.tolist()]
        l1 = np.array([a for a, _ in pairs])
        l3 = np.array([b for _, b in pairs])
        return (l1, l3) if np.ndim(t) else (float(l1[0]), float(l3[0]))

    # -- every air sample ----------------------------------------------------------
    def poses(self, x, t: float = 0.0):
        """((position, quat_xyzw) of the canopy frame, same of the payload frame), map."""
        ps = poses_of(np.asarray(x, dtype=float)[None, :], self.lengths(t)[0])
        return ((tuple(ps.canopy[0].tolist()), tuple(ps.canopy_xyzw[0].tolist())),
                (tuple(ps.payload[0].tolist()), tuple(ps.payload_xyzw[0].tolist())))

    def pose_items(self, ns, X) -> dict:
        """{topic: [bytes, ...]} of /clock and the two poses for stamps ns (int, n) and
        states X (n, 26): what opens each air sample (the environment answers the poses
        with the air data of the step)."""
        ps = poses_of(X, self.lengths(_seconds(ns))[0])
        return {"/clock": M.clock_bytes_many(ns),
                "/chute/canopy/pose": M.pose_stamped_bytes_many(ns, WORLD_FRAME, ps.canopy,
                                                                 ps.canopy_xyzw),
                "/chute/payload/pose": M.pose_stamped_bytes_many(ns, WORLD_FRAME, ps.payload,
                                                                  ps.payload_xyzw)}

    def pose_messages(self, t: float, x) -> list:
        """(topic, bytes) that open a step: the two poses and /clock (the bytes of
        :meth:`pose_items` for one state, one compiled call). The poses first: a
        lockstep environment answers them while the rest is published."""
        ns = M.to_ns(t)
        canopy, payload, clock = pose_rows(_state(x), float(self.lengths(t)[0]), ns,
                                           *self._pose_layout)
        return [("/chute/canopy/pose", canopy.tobytes()),
                ("/chute/payload/pose", payload.tobytes()), ("/clock", clock.tobytes())]

    def output_due(self, sim) -> bool:
        """Is this step an output time (the interval of :func:`chute_sim.simulate.run`)?"""
        return sim.t >= self._next_output - 1e-9 or sim.finished

    def output_items(self, ns, X, air_enu, tension, direction, specific_force,
                     delta=0.0) -> dict:
        """{topic: [bytes, ...]} of the output-interval messages (odometry, riser force,
        the state vector with the held air, and for the bag /tf) of states X (n, 26) at
        stamps ns, with their tensions, riser directions (E), payload specific forces
        (body axes) and confluence offsets delta (m)."""
        l1, l3 = self.lengths(_seconds(ns))
        o = outputs_of(X, tension, direction, specific_force, l1, l3)
        ps = poses_of(X, l1)
        X = np.asarray(X, dtype=float).reshape(-1, 26)
        return {
            "/chute/canopy/odom": M.odometry_bytes_many(
                ns, WORLD_FRAME, CANOPY_FRAME, ps.canopy, ps.canopy_xyzw, o.canopy_velocity,
                o.canopy_rates),
            "/chute/payload/odom": M.odometry_bytes_many(
                ns, WORLD_FRAME, PAYLOAD_FRAME, ps.payload, ps.payload_xyzw,
                o.payload_velocity, o.payload_rates),
            "/chute/riser/force": M.wrench_stamped_bytes_many(
                ns, PAYLOAD_FRAME, o.riser_force, o.riser_torque),
            "/chute/state": M.joint_state_bytes_many(
                ns, STATE_MESSAGE_NAMES, np.hstack([X, np.asarray(air_enu).reshape(-1, 6)])),
            "/tf": tf_bytes(ns, frames_of(X, l1, delta)) if len(X) else [],
        }

    def tf_static_message(self) -> bytes | None:
        """/tf_static: the sensors' frames on the payload (None without sensors)."""
        if self.sensors is None or not self.sensors.sensors:
            return None
        return tf_static_bytes(self.sensors.static_frames())

    def sensor_messages(self, sensed) -> list:
        """[(topic, publication time ns, bytes)] of the sensors' samples
        (:class:`chute_sim.simulate.SensorSamples`), in publication order."""
        if self.sensors is None or sensed is None or not len(sensed.t):
            return []
        return self.sensors.messages(sensed.t, sensed.mask, sensed.x, sensed.xdot,
                                     sensed.force)

    def marker_due(self, t: float) -> bool:
        """Are the markers due at output time t (2 Hz of simulation time)? Counts them."""
        if t >= self._next_marker - 1e-9:
            self._next_marker = t + self.MARKER_PERIOD_S
            return True
        return False

    def state_messages(self, sim, ev) -> list:
        """(topic, bytes) of a step once its air data are held, at the scenario's output
        interval (and the last step): odometry, riser force, the state vector and (2 Hz)
        the markers. Empty between output times. (No /tf: rclpy has no tf2 messages; the
        recorder writes it into the bag from /chute/state.)"""
        t, x = sim.t, sim.x
        if not self.output_due(sim):
            return []
        self._next_output += self.scenario.output_interval_s
        # the bytes of output_items for one state, one compiled call
        l1, l3 = self.lengths(t)
        ns = M.to_ns(t)
        air = np.array((*sim.air_enu[0], *sim.air_enu[1]), dtype=float)
        rows = state_rows(_state(x), float(ev.tension_N),
                          np.ascontiguousarray(ev.riser_direction, dtype=float),
                          np.ascontiguousarray(ev.payload_specific_force_body, dtype=float),
                          float(l1), float(l3), air, ns, *self._state_layout)
        out = [(topic, row.tobytes()) for topic, row in zip(STATE_TOPICS, rows)]
        if self.marker_due(t):
            out.append(("/chute/markers", self.markers(t, x, ev.tension_N,
                                                       ev.confluence_offset_m)))
        return out

    def markers(self, t: float, x, tension_N: float, confluence_offset_m: float) -> bytes:
        """/chute/markers: canopy, lines and riser (from the stretched confluence point),
        payload, as a MarkerArray's bytes."""
        x = [float(v) for v in x]
        R1, R3 = quat_to_dcm(x[3:7]), quat_to_dcm(x[16:20])
        o1, o3 = xyzw(quat_e_to_map(x[3:7])), xyzw(quat_e_to_map(x[16:20]))
        l1, l3 = self.lengths(t)
        skirt_c = tuple(x[i] - (l1 - self._lcp) * R1[3 * i + 2] for i in range(3))
        # the actual confluence point: delta below the body-fixed O0 when the lines stretch
        delta = confluence_offset_m
        confluence = e_to_map(tuple(x[i] + delta * R1[3 * i + 2] for i in range(3)))
        attach = e_to_map(tuple(x[13 + i] - l3 * R3[3 * i + 2] for i in range(3)))
        lines = []
        for c, s in self._rims:
            rim = tuple(skirt_c[i] + self._r0 * (c * R1[3 * i] + s * R1[3 * i + 1])
                        for i in range(3))
            lines += [confluence, e_to_map(rim)]
        centre = e_to_map(tuple(x[13 + i] + self._payload_center * R3[3 * i + 2]
                                for i in range(3)))
        tension = max(0.0, tension_N)
        origin, identity = (0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0)
        return M.marker_array_bytes([
            (t, WORLD_FRAME, "canopy", 0, "triangle_list", e_to_map(skirt_c), o1,
             (1.0, 1.0, 1.0), (0.95, 0.45, 0.1, 0.8), self._dome),
            (t, WORLD_FRAME, "lines", 1, "line_list", origin, identity, (0.1, 0.0, 0.0),
             (0.9, 0.9, 0.9, 0.8), lines),
            (t, WORLD_FRAME, "riser", 2, "line_strip", origin, identity,
             (0.2 + 1e-6 * tension, 0.0, 0.0), (1.0, 1.0, 0.2, 1.0), [confluence, attach]),
            (t, WORLD_FRAME, "payload", 3, "cylinder", centre, o3,
             (2 * self._payload_radius, 2 * self._payload_radius, self._payload_length),
             (0.85, 0.85, 0.9, 1.0), ()),
        ])

    def diagnostics(self, t: float, sim, level: str, message: str, values: dict) -> bytes:
        """One /diagnostics status of the dynamics."""
        kv = {k: (f"{v:.6g}" if isinstance(v, float) else str(v)) for k, v in values.items()}
        return M.diagnostic_array_bytes(t, [(level, "chute: dynamics", message,
                                             self.scenario.name, kv)])


def describe_state(x) -> dict:
    """Euler angles (deg) and cone angles of a state, for logs and events."""
    e1, e3 = euler_from_quat(x[3:7]), euler_from_quat(x[16:20])
    return {"theta1_deg": math.degrees(e1[1]), "theta3_deg": math.degrees(e3[1]),
            "cone1_deg": math.degrees(cone_angle(x[3:7])), "cone3_deg": math.degrees(cone_angle(x[16:20])),
            "altitude_m": -float(x[15])}
