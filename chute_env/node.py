"""The environment node (``chute-env``): answers each body pose with the air there.

Subscribes to ``/chute/canopy/pose`` and ``/chute/payload/pose`` and publishes, stamped
with the pose's stamp (docs/interfaces.md): ``/chute/env/wind/canopy``,
``/chute/env/wind``, ``/chute/env/gust`` and ``/chute/env/atmosphere``. The logic is
:class:`chute_env.responder.EnvironmentResponder`; this class only maps messages.

Parameters (:data:`PARAMETERS`): ``scenario`` (path: its ``environment`` section,
``payload.cm_to_cp_m``, ``model.air_data_point`` and ``integration.t_max_s`` are read),
``frame_id`` (``map``), ``wait_for_subscribers_s``, ``feed_path`` (its answers also to
a file for the recorder, :mod:`chute_common.feed`). Poses that are not finite, not unit
quaternions, in another frame or outside the atmosphere are refused (the log says what
was received and what was expected), counted in ``/diagnostics``; the node never stops
on one.
"""
from __future__ import annotations

import math
import sys
import time
from pathlib import Path

from chute_common.scenario_file import ConfigError, Section, load_yaml
from chute_env.airmass import AirMass
from chute_env.responder import EnvironmentResponder
from chute_common import messages as M

__all__ = ["environment_from_scenario", "PARAMETERS", "main"]


def environment_from_scenario(path) -> EnvironmentResponder:
    """The responder a scenario file describes (only the keys the environment needs)."""
    path = Path(path)
    data = load_yaml(path)
    src = str(path)
    env = Section(data.get("environment", {}), src, "environment")
    env.section("atmosphere", {})            # the dynamics' density model, not ours
    t_max = Section(data.get("integration", {}), src, "integration").number("t_max_s", 100.0, gt=0.0)
    air = AirMass.from_section(env, t_max_s=t_max, base_dir=path.parent)
    model = data.get("model", {}) or {}
    at_payload = isinstance(model, dict) and model.get("air_data_point") == "payload"
    l4 = Section(data.get("payload", {}), src, "payload").number("cm_to_cp_m", 0.0)
    return EnvironmentResponder(air, 0.0 if at_payload else -l4)


def _pose_ok(frame: str, p, q, frame_id: str) -> str | None:
    """None for a pose (frame_id, position, quaternion xyzw) the environment can answer,
    else what was received and what was expected."""
    if not all(math.isfinite(v) for v in (*p, *q)):
        return (f"position ({p[0]:g}, {p[1]:g}, {p[2]:g}) m, orientation ({q[0]:g}, "
                f"{q[1]:g}, {q[2]:g}, {q[3]:g}) not finite")
    norm2 = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]
    if abs(norm2 - 1.0) > 1e-6:
        return f"quaternion norm {math.sqrt(norm2):.6g}, expected a unit quaternion"
    if frame != frame_id:
        return f"frame_id {frame!r}, expected {frame_id!r}"
    if not -6000.0 <= p[2] <= 90_000.0:
        return (f"altitude {p[2]:g} m, outside the atmosphere model (-6000 to 90000 m)")
    return None


PARAMETERS = {
    "scenario": dict(default="", read_only=True,
                     description="Scenario YAML whose environment section to serve."),
    "wait_for_subscribers_s": dict(
        default=0.0, lo=0.0, hi=600.0,
        description="Wait up to this long (wall) for a subscriber on each answer topic "
                    "before answering poses."),
    "frame_id": dict(default="map", read_only=True,
                     description="World frame of the poses it answers and of its answers."),
    "feed_path": dict(default="", read_only=True,
                      description="Also append its answers (chute_common.feed."
                                  "ENVIRONMENT_TOPICS) to this file, for a recorder reading "
                                  "it (chute launch); if it exists (an environment restarted "
                                  "beside a run), to its next part, path.1, path.2, ...; "
                                  "empty: do not. A subscriber on the gust and the "
                                  "atmosphere is then not waited for (one on each wind is)."),
}
"""Every parameter of the node (docs/interfaces.md): default, range, description."""

ANSWERS = {"/chute/env/wind": "geometry_msgs/msg/TwistWithCovarianceStamped",
           "/chute/env/wind/canopy": "geometry_msgs/msg/TwistWithCovarianceStamped",
           "/chute/env/gust": "geometry_msgs/msg/Vector3Stamped",
           "/chute/env/atmosphere": "sensor_msgs/msg/JointState",
           "/diagnostics": "diagnostic_msgs/msg/DiagnosticArray"}


def main(args=None) -> int:
    import rclpy
    import rclpy.duration
    from rclpy.node import Node

    from chute_common.feed import ENVIRONMENT_TOPICS, writer_for
    from chute_common.ros import (PARAMETER, Waiter, declare, drain, message_class,
                                  pose_from_cdr, qos_profile, run_node)

    class EnvironmentNode(Node):
        def __init__(self):
            super().__init__("chute_environment")
            params = {name: declare(self, name, **spec) for name, spec in PARAMETERS.items()}
            path = params["scenario"]
            if not path:
                raise ConfigError(PARAMETER, "scenario", path, "a scenario YAML path is required")
            self.frame_id = params["frame_id"]
            # the recorder's feed (chute_common.feed), if asked for; a restarted
            # environment goes on in the feed's next part
            self.feed = writer_for(PARAMETER, "feed_path", params["feed_path"], next_part=True)
            # with the feed, a recorder takes the gust and the atmosphere from the file:
            # only the winds (the dynamics' air) need a reader before the poses are taken
            fed = (set(ENVIRONMENT_TOPICS) - set(_WAITED)) if self.feed is not None else set()
            # publishers first: discovery runs while the air mass is built below
            self.pubs = {n: self.create_publisher(message_class(t), n,
                                                  qos_profile("reliable", 100, keep_all=True))
                         for n, t in ANSWERS.items()}
            self.responder = environment_from_scenario(path)
            self.responder.frame_id = self.frame_id
            self.counts = {"answered": 0, "refused": 0}
            self.outbox = []                # (topic, bytes) of the poses just taken
            self.last_stamp_s = 0.0
            self.last_refusal = "none"
            self.create_timer(1.0, self._diagnostics)
            # answer nothing before the answers can be heard (a recorder, a dynamics)
            wait = params["wait_for_subscribers_s"]
            deadline = time.monotonic() + wait
            while wait > 0 and time.monotonic() < deadline and any(
                    p.get_subscription_count() == 0 for n, p in self.pubs.items()
                    if n != "/diagnostics" and n not in fed):
                rclpy.spin_once(self, timeout_sec=0.01)
            # only now subscribe to the poses: a dynamics waiting for this node (its
            # subscriptions) then starts when every answer can be heard
            # poses arrive on a bare node waited on by itself (see chute_sim.node)
            self.input = rclpy.create_node("chute_environment_input", start_parameter_services=False)
            pose = message_class("geometry_msgs/msg/PoseStamped")
            # raw: the poses are read straight from their bytes (pose_from_cdr)
            self.pose_subs = [
                (self.input.create_subscription(pose, "/chute/canopy/pose",
                                                lambda m: self._on_pose("canopy", m),
                                                qos_profile("reliable", 1000, keep_all=True),
                                                raw=True),
                 lambda m: self._on_pose("canopy", m)),
                (self.input.create_subscription(pose, "/chute/payload/pose",
                                                lambda m: self._on_pose("payload", m),
                                                qos_profile("reliable", 1000, keep_all=True),
                                                raw=True),
                 lambda m: self._on_pose("payload", m))]
            self.waiter = Waiter(self.input, [s for s, _ in self.pose_subs])

        def _on_pose(self, kind, data):
            try:
                stamp_ns, frame, pos, quat = pose_from_cdr(data)
                problem = _pose_ok(frame, pos, quat, self.frame_id)
            except ValueError as exc:           # bytes that are no PoseStamped
                stamp_ns, problem = 0, str(exc)
            if problem:
                self.counts["refused"] += 1
                self.last_refusal = f"{kind}: {problem}"
                self.get_logger().warn(f"refused {kind} pose: {problem} "
                                       f"({self.counts['refused']} so far)", throttle_duration_sec=2.0)
                return
            # answer with the exact stamp of the request; one correctly rounded division
            # gives back the dynamics' own float time for its (dyadic) step times
            t = stamp_ns / 1e9
            try:
                items = (self.responder.canopy(t, pos, quat) if kind == "canopy"
                         else self.responder.payload(t, pos, quat))
            except ValueError as exc:           # e.g. a time beyond the gust sequence
                self.counts["refused"] += 1
                self.last_refusal = f"{kind}: {exc}"
                self.get_logger().warn(f"cannot answer {kind} pose stamped {t:.9g} s: {exc}",
                                       throttle_duration_sec=2.0)
                return
            self.outbox += [(topic, _restamp(data, stamp_ns)) for topic, data in items]
            self.counts["answered"] += 1
            self.last_stamp_s = t

        def send(self):
            """Publish the answers of the poses just taken: the two winds a lockstep
            dynamics waits for first (one wake-up of it, not one per answer), then the
            gust and the atmosphere, which only recorders read."""
            out, self.outbox = self.outbox, []
            out.sort(key=lambda item: item[0] not in _WAITED)       # stable
            feed = self.feed
            if feed is not None and out:        # first: published means recorded
                for topic, data in out:
                    feed.add(topic, data)
                feed.flush()
            for topic, data in out:
                pub = self.pubs[topic]
                # volatile: with no reader matched the write reaches nobody (in chute
                # launch the recorder reads the gust and the atmosphere from the feed)
                if pub.get_subscription_count():
                    pub.publish(data)

        def close(self):
            """The feed goes with the node (chute_common.ros.run_node)."""
            if self.feed is not None:
                self.feed.close()

        def _diagnostics(self):
            level = "WARN" if self.counts["refused"] else "OK"
            data = M.diagnostic_array_bytes(self.last_stamp_s, [(
                level, "chute: environment", "serving the scenario's air mass",
                "chute_environment", {"answered": str(self.counts["answered"]),
                                      "refused": str(self.counts["refused"]),
                                      "last_refusal": self.last_refusal})])
            self.pubs["/diagnostics"].publish(data)

    def loop(node, stop) -> int:
        next_own = 0.0
        while not stop:
            node.waiter.wait(0.05)
            drain(node.pose_subs)
            node.send()
            if time.monotonic() >= next_own:        # parameters, diagnostics timer
                rclpy.spin_once(node, timeout_sec=0.0)
                next_own = time.monotonic() + 0.1
        # every answer reaches its live readers (quick with chute launch's 50 ms
        # heartbeat, docs/reliability.md)
        end = time.monotonic() + 1.0
        for pub in node.pubs.values():
            left = max(0.0, end - time.monotonic())
            pub.wait_for_all_acked(rclpy.duration.Duration(seconds=left))
        return 0

    return run_node("chute-env", EnvironmentNode, loop, args)


_WAITED = ("/chute/env/wind/canopy", "/chute/env/wind")


def _restamp(data: bytes, stamp_ns: int) -> bytes:
    """The message with its header stamp set to exactly ``stamp_ns`` (CDR bytes 4-12).

    Every message the environment publishes starts with a std_msgs/Header, whose stamp
    (int32 sec, uint32 nanosec, little endian) follows the 4-byte encapsulation header.
    """
    sec, nsec = divmod(stamp_ns, 1_000_000_000)
    return data[:4] + int(sec).to_bytes(4, "little", signed=True) + \
        int(nsec).to_bytes(4, "little") + data[12:]


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
