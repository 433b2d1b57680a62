"""The recorder node (``chute record``, started by ``chute launch``): every ``/chute/**``
topic, ``/diagnostics`` and ``/clock`` into a rosbag2 bag, as received.

Subscriptions are raw, so the bag holds the publishers' bytes; each message is logged
at simulation time: its header stamp where it has one, otherwise the latest ``/clock``.
Known topics (:data:`chute_sim.topics.TOPICS`) are subscribed at start with their QoS
(transient-local ones too, so late or early publishers are caught); topics that appear
later under the same prefixes are discovered and added if their type can be imported,
and counted as skipped otherwise. A topic enters the bag once it has a publisher or a
message, with the QoS its publishers offer as the graph reports them (as Jazzy's
``ros2 bag record`` stores it). The bag is flushed every 0.5 s and closed on SIGINT
or SIGTERM; see docs/reliability.md for what a SIGKILL leaves.

With ``feed_path`` (``chute launch`` sets it) the dynamics node's high-rate topics
(:data:`chute_common.feed.DYNAMICS_TOPICS`) come from the feed file the dynamics appends
them to, not over DDS, where their delivery to this one reader was most of the lockstep
graph's CPU (:mod:`chute_common.feed`); with ``environment_feed_path`` the environment's
answers (:data:`~chute_common.feed.ENVIRONMENT_TOPICS`) come from its feed the same way.
The same bytes, logged the same way, each feed read to its end when the recorder closes.
Another publisher on a fed topic is recorded over DDS as well, the copies of the feed's
messages dropped (``RecorderNode._on_fed``).

``/tf`` and ``/tf_static`` are not on the wire (no tf2 message package exists for rclpy on
PyPI): the recorder writes them itself, ``/tf`` from each ``/chute/state`` it records
(:class:`chute_sim.transforms.StateFrames`, the scenario from ``/chute/scenario``) and
``/tf_static`` (the sensors' frames) once, the bytes a batch bag holds. The GNSS fix is
logged when it was published, its stamp plus the scenario's ``sensors.gnss.latency_s``.
"""
from __future__ import annotations

import collections
import json
import re
import sys
import time
from pathlib import Path

from chute_common.feed import DYNAMICS_TOPICS, ENVIRONMENT_TOPICS, reader_for
from chute_common.ros import UNKNOWN_NODE
from chute_sim.bag import BagWriter
from chute_sim.topics import TOPICS

__all__ = ["log_time_ns", "RECORD_PATTERN", "PARAMETERS", "graph_qos", "main"]

PARAMETERS = {
    "bag_path": dict(default="", read_only=True, description="New bag folder to write."),
    "storage": dict(default="mcap", choices=("mcap", "sqlite3"), read_only=True,
                    description="Bag storage."),
    "ready_file": dict(default="", read_only=True,
                       description="Create this file once subscribed (the launcher waits "
                                   "for it)."),
    "stats_file": dict(default="", read_only=True,
                       description="Write message counts here when closing."),
    "stop_quiet_s": dict(default=0.1, lo=0.0, hi=5.0, read_only=True,
                         description="After SIGINT/SIGTERM, keep taking messages until "
                                     "none came for this long (s; at most 5 s in all); "
                                     "chute launch gives 0: it stops the recorder once "
                                     "every other node of its graph has ended, its "
                                     "messages acknowledged, so one last take holds "
                                     "them all."),
    "feed_path": dict(default="", read_only=True,
                      description="Take the dynamics' feed topics (chute_common.feed."
                                  "DYNAMICS_TOPICS) from this file, which the dynamics node "
                                  "writes, instead of subscribing to them; empty: subscribe."),
    "environment_feed_path": dict(
        default="", read_only=True,
        description="Take the environment's answers (chute_common.feed.ENVIRONMENT_TOPICS) "
                    "from this file, which the environment node writes, instead of "
                    "subscribing to them; empty: subscribe."),
}
"""Every parameter of the node (docs/interfaces.md): default, range, description."""
FEEDS = {"feed_path": ("feed", DYNAMICS_TOPICS, "dynamics", "chute_dynamics"),
         "environment_feed_path": ("environment_feed", ENVIRONMENT_TOPICS, "environment",
                                   "chute_environment")}
"""Each feed parameter: its key in the stats file, its topics, the node that writes it
(and that node's ROS name)."""
FEED_MEMORY = 100_000
"""Feed records of a topic kept to recognise their DDS copies (see RecorderNode._on_fed)."""
UNNAMED_GRACE_S = 5.0
"""How long a fed topic's publisher of no known node (``UNKNOWN_NODE``) is taken for one
whose name has not arrived yet; after that it counts as another node's (a DDS program
that announces no ROS name)."""


def another_publisher(names, feed_node: str, unnamed_s: float) -> bool:
    """Does a node other than ``feed_node`` publish a fed topic, by its publishers' node
    ``names``? A publisher not yet named (``UNKNOWN_NODE``) is the feed node's until it
    has stayed unnamed ``UNNAMED_GRACE_S`` (``unnamed_s``: for how long): taking the feed
    node's own publisher for another's would have its messages delivered over DDS too,
    every IMU sample and pose, and dropped here as copies (half a core in a launch)."""
    return any(n != feed_node and (n != UNKNOWN_NODE or unnamed_s >= UNNAMED_GRACE_S)
               for n in names)


BATCH_S = 0.02          # the recorder wakes at most ~50 times a second
GRAPH_SETTLE_S = 5.0    # without a scenario: topics without a message enter the bag after this
RECORD_PATTERN = re.compile(r"^(/chute/.*|/diagnostics|/clock)$")
# types whose CDR starts with a std_msgs/Header (or is a builtin Time, /clock)
LATENT = ("/chute/payload/gnss",)   # logged at stamp + the scenario's latency

_STAMPED = {
    "geometry_msgs/msg/PoseStamped", "nav_msgs/msg/Odometry", "sensor_msgs/msg/Imu",
    "geometry_msgs/msg/WrenchStamped", "sensor_msgs/msg/JointState",
    "geometry_msgs/msg/TwistWithCovarianceStamped", "geometry_msgs/msg/Vector3Stamped",
    "diagnostic_msgs/msg/DiagnosticArray", "rosgraph_msgs/msg/Clock",
    "sensor_msgs/msg/FluidPressure", "sensor_msgs/msg/Temperature", "sensor_msgs/msg/NavSatFix",
}


def log_time_ns(msgtype: str, data: bytes, clock_ns: int | None) -> int | None:
    """Simulation time to log a message at: its stamp, or the latest clock.

    A bag's log times are >= 0: a stamp before t = 0 (a foreign node's) is not used.
    """
    if msgtype in _STAMPED and len(data) >= 12:
        sec = int.from_bytes(data[4:8], "little", signed=True)
        nsec = int.from_bytes(data[8:12], "little")
        stamp = sec * 1_000_000_000 + nsec
        # a stamp far from the clock (e.g. wall time from a foreign node) is not sim time
        if stamp >= 0 and (clock_ns is None or abs(stamp - clock_ns) <= 60 * 1_000_000_000):
            return stamp
    return clock_ns


def graph_qos(info):
    """The rosbags QoS of a publisher as the graph reports it (rclpy TopicEndpointInfo):
    what Jazzy's recorder stores in the bag's metadata."""
    from rosbags.interfaces import (Qos, QosDurability, QosHistory, QosLiveliness,
                                    QosReliability, QosTime)
    q = info.qos_profile

    def span(d):
        sec, nsec = divmod(d.nanoseconds, 1_000_000_000)
        return QosTime(sec=sec, nsec=nsec)
    return Qos(history=QosHistory(int(q.history)), depth=int(q.depth),
               reliability=QosReliability(int(q.reliability)),
               durability=QosDurability(int(q.durability)), deadline=span(q.deadline),
               lifespan=span(q.lifespan), liveliness=QosLiveliness(int(q.liveliness)),
               liveliness_lease_duration=span(q.liveliness_lease_duration),
               avoid_ros_namespace_conventions=bool(q.avoid_ros_namespace_conventions))


def main(args=None) -> int:
    import rclpy
    from rclpy.node import Node

    from chute_common.errors import ConfigError
    from chute_common.ros import (PARAMETER, Waiter, declare, drain, joint_state_from_cdr,
                                  message_class, qos_profile, run_node)

    class RecorderNode(Node):
        def __init__(self):
            super().__init__("chute_recorder")
            params = {name: declare(self, name, **spec) for name, spec in PARAMETERS.items()}
            self.params = params
            path = params["bag_path"]
            if not path:
                raise ConfigError(PARAMETER, "bag_path", path, "a new bag folder is required")
            # the feeds first: a bad path is refused before the bag is made
            readers = {name: reader_for(PARAMETER, name, params[name]) for name in FEEDS}
            self.writer = BagWriter(path, storage=params["storage"])
            self.types = {}
            self.subs = []
            self.counts = {}
            self.skipped = {}
            self.clock_ns = None
            self.first_ns = None
            self.qos = {}
            self.frames = None              # StateFrames, once the scenario is known
            self.offsets = {}               # topic -> ns added to its stamps (latency)
            self.waiting = []               # /chute/state bytes not yet turned into /tf
            # what the messages taken since the last write_pending make: written in one
            # BagWriter.write_many (a per-message write is most of a recorder's CPU)
            self.pending = []               # (topic, log time ns, bytes)
            # messages whose log time needs the scenario (the GNSS latency), held until
            # it is here (or the recorder closes): DDS keeps no order across topics
            self.scenario_seen = False
            self.born = time.monotonic()
            self.held = []                  # (topic, bytes)
            # the dynamics' and the environment's high-rate topics from their feed files,
            # not over DDS: (stats key, reader, writing node)
            self.feeds = [(key, readers[name], who)
                          for name, (key, _, who, _) in FEEDS.items() if readers[name]]
            # fed topic -> the node whose messages the feed carries; another publisher on
            # one of them is subscribed to over DDS as well (_tick), its feed's copies
            # recognised there and dropped (_on_fed)
            self.fed = {t: node for name, (_, topics, _, node) in FEEDS.items()
                        if params[name] for t in topics}
            self.copies = {}                # fed topic heard over DDS -> Counter of feed bytes
            self.unnamed = {}               # fed topic -> since when a publisher is unnamed
            fed = self.fed
            # the scenario first, so a burst taken at once (drain) starts with it
            for t in sorted(TOPICS.values(), key=lambda t: t.name != "/chute/scenario"):
                if t.publisher == "recorder":
                    continue                # written here (/tf, /tf_static)
                if t.name in fed:
                    self.types[t.name], self.qos[t.name] = t.msgtype, t.qos
                    self.counts[t.name] = 0
                    continue
                self._subscribe(t.name, t.msgtype, t.qos)
            self._listen()
            ready = params["ready_file"]
            if ready:
                Path(ready).write_text("ready\n")

        def _subscribe(self, name, msgtype, qos, callback=None):
            from chute_common.messages import definition
            try:
                cls = message_class(msgtype)
                # KeyError: a type rosbags cannot store (its definitions are cached: the
                # type store itself, ~0.2 s to build, is not needed for a bag)
                definition(msgtype)
            except (ImportError, AttributeError, ValueError, KeyError):
                self.skipped[name] = msgtype
                self.get_logger().warn(f"not recording {name}: type {msgtype} not available",
                                       throttle_duration_sec=5.0)
                return
            self.types[name] = msgtype
            self.qos[name] = qos
            self.counts.setdefault(name, 0)     # a fed topic has counted its feed's
            callback = callback or self._on
            self.subs.append((name, self.create_subscription(
                cls, name, lambda data, n=name: callback(n, data),
                qos_profile(qos, depth=1000, keep_all=True), raw=True), callback))
            self.waiter = None              # rebuilt with the new subscription

        def _listen(self) -> None:
            """The lean wait on every subscription and the drain's callbacks."""
            self.waiter = Waiter(self, [sub for _, sub, _ in self.subs])
            self._drained = [(sub, lambda data, n=name, cb=cb: cb(n, data))
                             for name, sub, cb in self.subs]

        def wait(self, timeout_s: float) -> None:
            if self.waiter is None:
                self._listen()
            self.waiter.wait(timeout_s)

        def drain(self):
            """Take everything queued (see chute_common.ros.drain) and write it: keeps up
            with thousands of messages a second."""
            if self.waiter is None:
                self._listen()
            drain(self._drained)
            self._read_feeds()
            self.write_pending()

        def _read_feeds(self) -> None:
            for _, reader, _ in self.feeds:
                for name, data in reader.read():
                    self._on(name, data)
                    copies = self.copies.get(name)
                    if copies is not None:
                        copies[data] += 1

        def _on_fed(self, name, data) -> None:
            """A fed topic's message over DDS (subscribed once another publisher appeared):
            a copy of one the feed holds is dropped, anything else recorded. The node
            writes its feed before it publishes, so the feed is read first and holds the
            copy's original by now."""
            self._read_feeds()
            copies = self.copies[name]
            data = bytes(data)
            if copies[data] > 0:
                copies[data] -= 1
                if copies[data] == 0:
                    del copies[data]
                return
            self._on(name, data)
            if len(copies) > FEED_MEMORY:   # originals whose copies never came (matched late)
                copies.clear()

        def write_pending(self) -> None:
            """Write the messages taken so far, and /tf of the states among them."""
            if self.pending:
                pending, self.pending = self.pending, []
                self.writer.write_many(pending)
            if self.waiting and self.frames is not None:
                states, self.waiting = self.waiting, []
                self._tf(states)

        def _register(self, name) -> None:
            """Add topic ``name`` to the bag with its publishers' QoS from the graph."""
            infos = self.get_publishers_info_by_topic(name)
            self.writer.add_topic(name, self.types[name], qos=self.qos[name],
                                  offered=[graph_qos(i) for i in infos] or None)

        def _on(self, name, data):
            msgtype = self.types[name]
            if not self.writer.has_topic(name):
                self._register(name)
            if name in LATENT and not self.scenario_seen:
                self.held.append((name, bytes(data)))
                return
            if name == "/clock":
                clock = log_time_ns(msgtype, data, None)
                self.clock_ns = self.clock_ns if clock is None else clock
            t = log_time_ns(msgtype, data, self.clock_ns)
            if t is None:
                t = 0
            t += self.offsets.get(name, 0)
            data = bytes(data)
            self.pending.append((name, t, data))
            self.counts[name] += 1
            if name == "/chute/scenario":
                self._on_scenario(t, data)
                self._release()
            elif name == "/chute/state":
                self.waiting.append(data)

        def _release(self) -> None:
            """Write the messages held for the scenario (with its offsets, if it had any)."""
            self.scenario_seen = True
            held, self.held = self.held, []
            for name, data in held:
                self._on(name, data)

        def _own(self, name, t_ns, data) -> None:
            """Write a message of a topic the recorder makes itself."""
            if not self.writer.has_topic(name):
                self.writer.add_topic(name, TOPICS[name].msgtype, qos=TOPICS[name].qos)
            self.writer.write(name, t_ns, data)
            self.counts[name] = self.counts.get(name, 0) + 1

        def _on_scenario(self, t_ns, data) -> None:
            """The run's scenario: what /tf and /tf_static need, and the GNSS latency."""
            from chute_common import messages as M
            from chute_sim.transforms import StateFrames, tf_static_bytes
            try:
                doc = json.loads(M.string_text(data))
                self.frames = StateFrames.from_document(doc)
                sensors = doc["derived"].get("sensor_frames") or []
                latency = doc["derived"].get("gnss_latency_s")
            except Exception as exc:     # noqa: BLE001 - a malformed message never kills it
                self.get_logger().warn(f"no /tf in the bag: /chute/scenario unreadable ({exc})")
                return
            if latency is not None:
                self.offsets["/chute/payload/gnss"] = M.to_ns(latency)
            if sensors:
                # logged at its stamp, the run's start, as a batch bag logs it
                self._own("/tf_static", 0, tf_static_bytes(sensors))

        def _tf(self, states) -> None:
            """/tf of /chute/state messages (bytes), built together."""
            stamps, values = [], []
            for data in states:
                try:
                    stamp, _, v = joint_state_from_cdr(data)
                except ValueError as exc:
                    self.get_logger().warn(f"/tf: a /chute/state not used ({exc})",
                                           throttle_duration_sec=5.0)
                    continue
                if len(v) >= 32:                # shorter: not a state
                    stamps.append(stamp)
                    values.append(v[:32])
            if not stamps:
                return
            try:
                tfs = self.frames.tf_many(stamps, values)
            except Exception as exc:     # noqa: BLE001 - a malformed message never kills it
                self.get_logger().warn(f"/tf: {len(stamps)} /chute/state not used ({exc})",
                                       throttle_duration_sec=5.0)
                return
            if not self.writer.has_topic("/tf"):
                self.writer.add_topic("/tf", TOPICS["/tf"].msgtype, qos=TOPICS["/tf"].qos)
            self.writer.write_many([("/tf", t, b) for t, b in zip(stamps, tfs)])
            self.counts["/tf"] = self.counts.get("/tf", 0) + len(tfs)

        def _register_published(self) -> None:
            """Enter every subscribed topic with a publisher and no message yet."""
            for name in self.types:
                if not self.writer.has_topic(name) and self.count_publishers(name):
                    self._register(name)

        def _tick(self):
            self.write_pending()
            self.writer.flush()
            # a topic enters the bag with its publishers' QoS (at its first message, or
            # here with none yet): here only once the graph is whole, i.e. the dynamics,
            # started last by chute launch, has sent its scenario (or GRAPH_SETTLE_S
            # passed: another graph), so that a topic two nodes publish is not entered
            # with the one discovered first
            if self.scenario_seen or time.monotonic() - self.born > GRAPH_SETTLE_S:
                self._register_published()
            now = time.monotonic()
            for name, node in self.fed.items():
                # another publisher than the feed's node on a fed topic: its messages come
                # over DDS (with the feed node's copies, dropped in _on_fed)
                if name in self.copies or name in self.skipped:
                    continue
                names = [i.node_name for i in self.get_publishers_info_by_topic(name)]
                if UNKNOWN_NODE in names:
                    self.unnamed.setdefault(name, now)
                else:
                    self.unnamed.pop(name, None)
                if another_publisher(names, node, now - self.unnamed.get(name, now)):
                    self._read_feeds()
                    self.copies[name] = collections.Counter()
                    self._subscribe(name, self.types[name], self.qos[name], self._on_fed)
            for name, types in self.get_topic_names_and_types():
                if name in self.types or name in self.skipped or not RECORD_PATTERN.match(name):
                    continue
                infos = self.get_publishers_info_by_topic(name)
                durable = any(i.qos_profile.durability.name == "TRANSIENT_LOCAL" for i in infos)
                self._subscribe(name, types[0], "transient_local" if durable else "reliable")

        def close(self):
            feed = {}
            for key, reader, who in self.feeds:     # what each node wrote, to the end
                for name, data in reader.read():
                    self._on(name, data)
                feed[key] = {"path": reader.path, "parts": reader.parts,
                             "records": reader.records, "torn_bytes": reader.torn_bytes,
                             "problem": reader.problem}
                if reader.torn_bytes or reader.problem:
                    self.get_logger().warn(
                        f"feed {reader.path}: " + (reader.problem or
                                                   f"a torn last record of {reader.torn_bytes} "
                                                   f"bytes (the {who} stopped while writing it)"))
                reader.close()
            self._release()                  # no scenario came: at their stamps
            self.write_pending()
            self._register_published()
            self.writer.close()
            stats = self.params["stats_file"]
            if stats:
                Path(stats).write_text(json.dumps({"messages": self.counts,
                                                   "skipped_topics": self.skipped,
                                                   "fed_topics_over_dds": sorted(self.copies),
                                                   **feed},
                                                  indent=2))

    def loop(node, stop) -> int:
        next_tick = next_own = time.monotonic()
        while not stop:
            # a lean wait on the subscriptions (chute_common.ros.Waiter), not an
            # executor's spin_once over every entity (~1 ms with two dozen topics)
            node.wait(0.05)
            # take bursts, not single messages: every wake-up costs the graph's critical
            # path (dynamics <-> environment) CPU on a small machine; keep-all holds them
            stop.nap(BATCH_S)
            node.drain()
            now = time.monotonic()
            if now >= next_own:             # the parameter services, now and then
                rclpy.spin_once(node, timeout_sec=0.0)
                next_own = now + 0.2
            if now >= next_tick:            # flush, topics that appeared
                node._tick()
                next_tick = now + 0.5
        # take what is still queued or in flight before closing; stop after stop_quiet_s
        # without a message (at most 5 s, well inside the launcher's stop timeout). The
        # launcher stops the recorder last, once every other node of the graph has its
        # messages acknowledged and has ended: they are all queued here, and it gives 0
        node.drain()
        quiet_s = node.params["stop_quiet_s"]
        end, quiet = time.monotonic() + 5.0, time.monotonic() + quiet_s
        taken = sum(node.counts.values())
        while time.monotonic() < min(end, quiet):
            node.wait(0.01)
            node.drain()
            if sum(node.counts.values()) != taken:
                taken, quiet = sum(node.counts.values()), time.monotonic() + 0.1
        return 0

    return run_node("chute record", RecorderNode, loop, args,
                    input_errors=(ValueError, FileExistsError))


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
