"""``chute view``: a run shown live in Foxglove, over Foxglove's WebSocket protocol.

A Foxglove WebSocket server (the ``foxglove-sdk`` package, extra ``view``) on
127.0.0.1:8765 by default, fed either by the running node graph (``chute view``, or
``chute launch --view``: it subscribes to every ``/chute/**`` topic, ``/diagnostics`` and
``/clock`` raw) or by a bag it plays itself (``chute view BAG``, at ``--rate``). Open it in
Foxglove with *Open connection -> Foxglove WebSocket -> ws://127.0.0.1:8765* (README).

Channels:

* every ROS topic as it is, schema ``ros2msg``, encoding ``cdr`` (the recorded bytes):
  the main channels are plottable from there (``/chute/riser/force.wrench.force.z``,
  ``/chute/payload/imu.linear_acceleration.z``, ``/chute/payload/baro.fluid_pressure``...);
  ``/chute/payload/gnss`` shows in the Map panel;
* ``/tf`` (tf2_msgs/TFMessage): ``map`` -> ``canopy``, ``payload``, ``confluence``, from the
  bag, or in a live graph (where no tf2 message package exists for rclpy) built here from
  each ``/chute/state`` the same way the batch bag and the recorder build it
  (:class:`chute_sim.transforms`); ``/tf_static`` the sensors' frames;
* ``/chute/scene`` (foxglove.SceneUpdate): the canopy (frame-locked to ``canopy``), the
  payload (to ``payload``), the suspension lines and the riser, the payload's trail and
  the wind arrow at the payload, in ``map``;
* ``/chute/view/flight`` (JSON): altitude, descent rate, horizontal speed, riser tension,
  wind speed, as plain numbers for the Plot panel.

Messages are logged at simulation time (their stamps), and the server's time follows it
(sent at most 30 times a wall second, as the scene is); a live view subscribes best
effort, so a view that cannot keep up with a fast (lockstep) run drops messages, never
slows it. Following a graph, it subscribes to and advertises every topic of the contract
from the start (``chute launch --view-wait`` holds the run until a client subscribes).
"""
from __future__ import annotations

import json
import math
import sys
import threading
import time
from pathlib import Path

import numpy as np

from chute_common import messages as M

__all__ = ["LiveView", "SceneBuilder", "Geometry", "geometry_from_scenario", "play_bag",
           "main", "DEFAULT_PORT", "SCENE_TOPIC", "FLIGHT_TOPIC"]

DEFAULT_HOST = "127.0.0.1"
DEFAULT_PORT = 8765
SCENE_TOPIC = "/chute/scene"
FLIGHT_TOPIC = "/chute/view/flight"
TF_TOPIC = "/tf"
TF_STATIC_TOPIC = "/tf_static"
TRAIL_PERIOD_S = 0.25           # a trail point every quarter second of simulation time
TRAIL_POINTS = 4000             # at most (1000 s of flight)
WIND_ARROW_S = 2.0              # the wind arrow is the distance the air moves in 2 s
SCENE_PERIOD_S = 1.0 / 30.0     # scene updates at most 30 a second of wall time
TIME_PERIOD_S = 1.0 / 30.0      # the server's time is sent at most 30 times a wall second
GRAPH_LOOK_S = 0.25             # how often a live view looks for new /chute/** topics
DRAIN_S = 1.0                   # once stopped, it shows what has arrived within this, s
DRAIN_IDLE_S = 0.05             # ... until nothing has come for this long, s

_FLIGHT_SCHEMA = {
    "type": "object", "title": "chute flight values",
    "properties": {k: {"type": "number", "description": d} for k, d in (
        ("t_s", "simulation time, s"), ("altitude_m", "payload CM above mean sea level, m"),
        ("descent_rate_mps", "payload CM, down positive, m/s"),
        ("horizontal_speed_mps", "payload CM over the ground, m/s"),
        ("riser_tension_N", "riser force on the payload, N"),
        ("wind_speed_mps", "air-mass speed at the payload, m/s"))},
}


class Geometry:
    """What the scene draws, m: canopy skirt radius and height, the CP's height above the
    skirt plane, the payload's radius, length, the centre's and attach point's places
    along the payload's z from its CM."""

    def __init__(self, skirt_radius_m, canopy_height_m, cp_above_skirt_m, payload_radius_m,
                 payload_length_m, payload_center_z_m, attach_z_m):
        self.skirt_radius_m = float(skirt_radius_m)
        self.canopy_height_m = float(canopy_height_m)
        self.cp_above_skirt_m = float(cp_above_skirt_m)
        self.payload_radius_m = float(payload_radius_m)
        self.payload_length_m = float(payload_length_m)
        self.payload_center_z_m = float(payload_center_z_m)
        self.attach_z_m = float(attach_z_m)
        self.dome = M.canopy_dome_points(self.skirt_radius_m, self.canopy_height_m, 16, 4)
        self.dome[:, 2] -= self.cp_above_skirt_m             # canopy frame: origin at the CP


def geometry_from_scenario(doc: dict) -> Geometry:
    """The scene's geometry from a /chute/scenario document: its ``derived.geometry`` if
    the dynamics wrote one, else the scenario parsed again."""
    g = doc.get("derived", {}).get("geometry")
    if g:
        return Geometry(**g)
    from chute_sim.scenario import parse_scenario
    source = doc.get("source") or "<scenario>"
    sc = parse_scenario(doc["scenario"], source, Path(source).parent)
    pc, p = sc.model.parachute, sc.model.payload
    return Geometry(pc.skirt_radius_m, pc.canopy_height_m, pc.cp_ahead_of_skirt_m,
                    p.diameter_m / 2.0, p.length_m, -(p.length_m / 2.0 - p.attach_to_cm_m),
                    p.attach_to_cm_m)


def _rotate(q_xyzw, v):
    """v (3,) rotated by the unit quaternion (x, y, z, w)."""
    x, y, z, w = q_xyzw
    u = np.array([x, y, z])
    v = np.asarray(v, dtype=float)
    return v + 2.0 * np.cross(u, np.cross(u, v) + w * v)


class SceneBuilder:
    """The 3-D scene from the latest frames, wind and tension (pure: no server)."""

    def __init__(self, geometry: Geometry):
        self.g = geometry
        self.frames = {}                 # frame -> (position (3,), quaternion x y z w)
        self.wind = np.zeros(3)
        self.tension_N = 0.0
        self.trail = []
        self._next_trail = -math.inf

    def set_frames(self, t_s: float, frames: dict) -> None:
        self.frames.update(frames)
        if "payload" in frames and t_s >= self._next_trail - 1e-9:
            self.trail.append(np.asarray(frames["payload"][0], dtype=float))
            del self.trail[:-TRAIL_POINTS]
            self._next_trail = t_s + TRAIL_PERIOD_S

    def ready(self) -> bool:
        return all(k in self.frames for k in ("canopy", "payload", "confluence"))

    def update(self, t_s: float):
        """The foxglove.SceneUpdate of the scene at t_s."""
        from foxglove.messages import (ArrowPrimitive, Color, CylinderPrimitive, Duration,
                                       LinePrimitive, LinePrimitiveLineType, Point3, Pose,
                                       Quaternion, SceneEntity, SceneUpdate, Timestamp,
                                       TriangleListPrimitive, Vector3)
        g = self.g
        sec, nsec = divmod(M.to_ns(t_s), 1_000_000_000)
        stamp = Timestamp(sec=sec, nsec=nsec)
        forever = Duration(sec=0, nsec=0)

        def pose(p=(0.0, 0.0, 0.0), q=(0.0, 0.0, 0.0, 1.0)):
            return Pose(position=Vector3(x=p[0], y=p[1], z=p[2]),
                        orientation=Quaternion(x=q[0], y=q[1], z=q[2], w=q[3]))

        def pts(a):
            return [Point3(x=float(p[0]), y=float(p[1]), z=float(p[2])) for p in a]

        canopy_p, canopy_q = self.frames["canopy"]
        payload_p, payload_q = self.frames["payload"]
        confluence = np.asarray(self.frames["confluence"][0], dtype=float)
        rims = []
        for k in range(16):
            a = 2.0 * math.pi * k / 16
            rim = (g.skirt_radius_m * math.cos(a), g.skirt_radius_m * math.sin(a),
                   -g.cp_above_skirt_m)
            rims += [np.asarray(canopy_p) + _rotate(canopy_q, rim), confluence]
        attach = np.asarray(payload_p) + _rotate(payload_q, (0.0, 0.0, g.attach_z_m))
        entities = [
            SceneEntity(timestamp=stamp, frame_id="canopy", id="canopy", lifetime=forever,
                        frame_locked=True, triangles=[TriangleListPrimitive(
                            pose=pose(), points=pts(g.dome),
                            color=Color(r=0.95, g=0.45, b=0.1, a=0.85))]),
            SceneEntity(timestamp=stamp, frame_id="payload", id="payload", lifetime=forever,
                        frame_locked=True, cylinders=[CylinderPrimitive(
                            pose=pose((0.0, 0.0, g.payload_center_z_m)),
                            size=Vector3(x=2 * g.payload_radius_m, y=2 * g.payload_radius_m,
                                         z=g.payload_length_m),
                            bottom_scale=1.0, top_scale=1.0,
                            color=Color(r=0.85, g=0.85, b=0.9, a=1.0))]),
            SceneEntity(timestamp=stamp, frame_id="map", id="rigging", lifetime=forever,
                        lines=[LinePrimitive(type=LinePrimitiveLineType.LineList, pose=pose(),
                                             thickness=0.1, points=pts(rims),
                                             color=Color(r=0.9, g=0.9, b=0.9, a=0.9)),
                               LinePrimitive(type=LinePrimitiveLineType.LineStrip, pose=pose(),
                                             thickness=0.25, points=pts([confluence, attach]),
                                             color=Color(r=1.0, g=1.0, b=0.2, a=1.0))]),
        ]
        if len(self.trail) > 1:
            entities.append(SceneEntity(
                timestamp=stamp, frame_id="map", id="trail", lifetime=forever,
                lines=[LinePrimitive(type=LinePrimitiveLineType.LineStrip, pose=pose(),
                                     thickness=2.0, scale_invariant=True, points=pts(self.trail),
                                     color=Color(r=0.3, g=0.7, b=1.0, a=1.0))]))
        speed = float(np.linalg.norm(self.wind))
        if speed > 1e-9:
            # an arrow points along its pose's +x: the rotation taking x to the wind
            d = self.wind / speed
            axis = np.cross((1.0, 0.0, 0.0), d)
            s = float(np.linalg.norm(axis))
            c = float(d[0])
            if s < 1e-12:
                q = (0.0, 0.0, 0.0, 1.0) if c > 0 else (0.0, 0.0, 1.0, 0.0)
            else:
                half = 0.5 * math.atan2(s, c)
                q = (*(axis / s * math.sin(half)), math.cos(half))
            length = max(1.0, WIND_ARROW_S * speed)
            entities.append(SceneEntity(
                timestamp=stamp, frame_id="map", id="wind", lifetime=forever,
                arrows=[ArrowPrimitive(pose=pose(tuple(payload_p), q), shaft_length=0.8 * length,
                                       shaft_diameter=0.5, head_length=0.2 * length,
                                       head_diameter=1.5,
                                       color=Color(r=0.2, g=0.9, b=0.4, a=1.0))]))
        return SceneUpdate(entities=entities)


class LiveView:
    """A Foxglove WebSocket server that shows the ROS messages it is fed (:meth:`feed`)."""

    def __init__(self, host: str = DEFAULT_HOST, port: int = DEFAULT_PORT,
                 name: str = "chute", on_subscribe=None, topics=()):
        """``topics``: (name, ROS type) pairs advertised from the start, besides /tf,
        /tf_static and the derived channels; ``on_subscribe(topic)`` is called (on the
        server's thread) whenever a client subscribes to a channel."""
        try:
            import foxglove
            from foxglove.channels import SceneUpdateChannel
            from foxglove.websocket import Capability, ServerListener
        except ImportError:
            from chute_common.errors import UserError
            raise UserError("chute view needs the foxglove-sdk package: "
                            "pip install 'chute[view]'") from None
        self._foxglove = foxglove
        self.context = foxglove.Context()

        class _Listener(ServerListener):      # the SDK calls every one of its methods
            def on_subscribe(self, client, channel):
                if on_subscribe is not None:
                    on_subscribe(channel.topic)

        self._channels = {}
        self._scene_channel = SceneUpdateChannel(SCENE_TOPIC, context=self.context)
        self._flight = foxglove.Channel(FLIGHT_TOPIC, schema=_FLIGHT_SCHEMA,
                                        context=self.context)
        # advertised from the start, so a client (or a layout) finds them before the run
        self._channel(TF_TOPIC, "tf2_msgs/msg/TFMessage")
        self._channel(TF_STATIC_TOPIC, "tf2_msgs/msg/TFMessage")
        for topic, msgtype in topics:
            self._channel(topic, msgtype)
        # the server last: a client that connected while the channels were being made
        # was told of one and then refused its subscription ("Unknown channel ID")
        try:
            self.server = foxglove.start_server(name=name, host=host, port=port,
                                                context=self.context,
                                                capabilities=[Capability.Time],
                                                server_listener=_Listener())
        except Exception as exc:          # the SDK raises its own error for a busy port
            from chute_common.errors import UserError
            raise UserError(f"chute view: cannot serve on {host}:{port}: {exc}") from None
        self.host, self.port = host, self.server.port
        self._lock = threading.Lock()
        self.scene = None
        self.tracker = None               # frames from /chute/state when no /tf comes
        self.has_tf = False              # the source carries /tf: none is made here
        self._tension = 0.0
        self._wind = np.zeros(3)
        self.fed = 0
        self._last_scene = -math.inf
        self._last_time = -math.inf
        self._time_ns = self._time_sent = None
        self.closed = False

    @property
    def url(self) -> str:
        return f"ws://{self.host}:{self.port}"

    # -- channels ------------------------------------------------------------------------
    def _channel(self, topic: str, msgtype: str):
        ch = self._channels.get(topic)
        if ch is None:
            text, _ = M.TYPESTORE.generate_msgdef(msgtype, ros_version=2)
            schema = self._foxglove.Schema(name=msgtype, encoding="ros2msg",
                                           data=text.encode())
            ch = self._foxglove.Channel(topic, schema=schema, message_encoding="cdr",
                                        context=self.context)
            self._channels[topic] = ch
        return ch

    # -- input ---------------------------------------------------------------------------
    def feed(self, topic: str, msgtype: str, t_ns: int, data: bytes) -> None:
        """Show one ROS message (CDR bytes) logged at simulation time t_ns. A malformed
        message is shown as it is and otherwise ignored."""
        with self._lock:
            if self.closed:
                return
            self.fed += 1
            self._channel(topic, msgtype).log(bytes(data), log_time=int(t_ns))
            try:
                self._derive(topic, msgtype, int(t_ns), data)
            except Exception as exc:          # noqa: BLE001 - a bad message never stops the view
                print(f"chute view: {topic}: not shown in the scene ({exc})", file=sys.stderr)
            # the server's time at most every TIME_PERIOD_S of wall time: it goes through
            # the server's control queue (1024 deep), and a client behind by that many
            # is disconnected, which a burst of 1,500 broadcasts did at once
            self._time_ns = int(t_ns)
            if time.monotonic() - self._last_time >= TIME_PERIOD_S:
                self._send_time()

    def _derive(self, topic, msgtype, t_ns, data):
        if topic == "/chute/scenario":
            doc = json.loads(M.deserialize(data, msgtype).data)
            self.scene = SceneBuilder(geometry_from_scenario(doc))
            if not self.has_tf:
                from chute_sim.transforms import StateFrames
                self.tracker = StateFrames.from_document(doc)
            return
        if topic == TF_TOPIC:
            self.has_tf = True
            self.tracker = None
            msg = M.deserialize(data, msgtype)
            frames = {tf.child_frame_id: ((tf.transform.translation.x, tf.transform.translation.y,
                                           tf.transform.translation.z),
                                          (tf.transform.rotation.x, tf.transform.rotation.y,
                                           tf.transform.rotation.z, tf.transform.rotation.w))
                      for tf in msg.transforms if tf.header.frame_id == "map"}
            self._show(t_ns, frames)
        elif topic == "/chute/state" and self.tracker is not None and not self.has_tf:
            msg = M.deserialize(data, msgtype)
            tf = self.tracker.tf_message(msg)
            if tf is not None:
                t_ns_tf, tf_bytes, frames = tf
                self._channel(TF_TOPIC, "tf2_msgs/msg/TFMessage").log(tf_bytes, log_time=t_ns_tf)
                self._show(t_ns_tf, frames)
        elif topic == "/chute/riser/force":
            f = M.deserialize(data, msgtype).wrench.force
            self._tension = math.sqrt(f.x * f.x + f.y * f.y + f.z * f.z)
        elif topic == "/chute/env/wind":
            v = M.deserialize(data, msgtype).twist.twist.linear
            self._wind = np.array([v.x, v.y, v.z])

    def _show(self, t_ns, frames):
        t = t_ns / 1e9
        if self.scene is None:
            return
        self.scene.wind = self._wind
        self.scene.set_frames(t, frames)
        now = time.monotonic()
        if self.scene.ready() and now - self._last_scene >= SCENE_PERIOD_S:
            self._last_scene = now
            self._scene_channel.log(self.scene.update(t), log_time=t_ns)
            p = np.asarray(self.scene.frames["payload"][0])
            trail = self.scene.trail
            rate = 0.0
            if len(trail) > 1:
                rate = float(trail[-2][2] - trail[-1][2]) / TRAIL_PERIOD_S
            self._flight.log({"t_s": t, "altitude_m": float(p[2]), "descent_rate_mps": rate,
                              "horizontal_speed_mps": (float(np.hypot(*(trail[-1][:2] - trail[-2][:2])))
                                                       / TRAIL_PERIOD_S if len(trail) > 1 else 0.0),
                              "riser_tension_N": self._tension,
                              "wind_speed_mps": float(np.linalg.norm(self._wind))},
                             log_time=t_ns)

    def _send_time(self) -> None:
        self.server.broadcast_time(self._time_ns)
        self._time_sent = self._time_ns
        self._last_time = time.monotonic()

    def flush_time(self) -> None:
        """Send the server's time of the last message fed, if not sent yet."""
        with self._lock:
            if not self.closed and self._time_ns is not None \
                    and self._time_ns != self._time_sent:
                self._send_time()

    def close(self) -> None:
        """Stop serving and release the port."""
        self.flush_time()
        with self._lock:
            if not self.closed:
                self.closed = True
                self.server.stop()


def play_bag(view: LiveView, bag, rate: float = 1.0, stop=None, loop: bool = False) -> int:
    """Feed a recorded bag to the view at ``rate`` times its log times (0: as fast as
    possible); returns the messages fed."""
    from chute_analysis.app.play import load_bag
    topics, msgs = load_bag(bag)
    view.has_tf = "/tf" in topics           # a batch or recorded bag: its own /tf is shown
    fed = 0
    while True:
        wall0 = time.monotonic()
        t0 = msgs[0][0] if msgs else 0
        for t_ns, name, data in msgs:
            if stop is not None and stop():
                return fed
            if rate > 0:
                left = wall0 + (t_ns - t0) / 1e9 / rate - time.monotonic()
                if left > 0:
                    time.sleep(left)
            view.feed(name, topics[name][0], t_ns, data)
            fed += 1
        view.flush_time()
        if not loop:
            return fed


def _followed(name: str) -> bool:
    """A graph topic the live view shows: /chute/**, /clock, /diagnostics."""
    return name.startswith("/chute/") or name in ("/clock", "/diagnostics")


def _contract_topics() -> list:
    """(name, ROS type) of every topic of the contract (docs/interfaces.md) a live view
    follows."""
    from chute_sim.topics import TOPICS
    return [(t.name, t.msgtype) for t in TOPICS.values() if _followed(t.name)]


def _graph(view: LiveView, stop, ready=None, topics=()) -> int:
    """Feed the view from the running graph until ``stop``: every /chute/** topic (and
    /diagnostics, /clock), raw, at its stamp. ``ready()`` is called once the node has
    subscribed to ``topics`` ((name, ROS type) pairs), before any discovery."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.signals import SignalHandlerOptions

    from chute_common.ros import message_class, qos_profile
    rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
    node = rclpy.create_node("chute_view")
    # one executor for the whole run, and the graph looked at a few times a second: the
    # view took one message per pass, each pass asking the graph for its topics too, and
    # a client saw a 6-s lockstep run's first state alone
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    subs = {}
    clock = [0]
    handled = [0]

    def handler(topic, msgtype):
        def on_message(data):
            handled[0] += 1
            t_ns = clock[0]
            if topic == "/clock":
                msg = M.deserialize(data, msgtype)
                t_ns = clock[0] = msg.clock.sec * 1_000_000_000 + msg.clock.nanosec
            else:
                try:
                    stamp = M.deserialize(data, msgtype).header.stamp
                    t_ns = stamp.sec * 1_000_000_000 + stamp.nanosec
                except Exception:          # noqa: BLE001 - no header, or malformed
                    pass
            view.feed(topic, msgtype, t_ns, data)
        return on_message

    def subscribe(name, msgtype):
        if name in subs or msgtype.count("/") != 2 or not _followed(name):
            return
        try:
            cls = message_class(msgtype)
        except (ImportError, AttributeError):
            return
        # best effort: a view that falls behind drops messages, never holds the run back
        # (the run's writers are reliable and keep all)
        kind = ("transient_local" if name in ("/chute/scenario", "/chute/events")
                else "best_effort")
        subs[name] = node.create_subscription(cls, name, handler(name, msgtype),
                                              qos_profile(kind, depth=100), raw=True)

    try:
        # the contract's topics from the start: a dynamics that waits for this node
        # (chute launch --view) then finds it on every topic it publishes, and the view
        # shows a fast lockstep run from its first step: subscribed as discovery named
        # each topic, the view took 0.5 s for them, and a 6-s lockstep run lasts 0.15 s
        for name, msgtype in topics:
            subscribe(name, msgtype)
        if ready is not None:
            ready()
        next_look = 0.0
        while not stop():
            now = time.monotonic()
            if now >= next_look:           # other /chute/** topics: a few times a second
                next_look = now + GRAPH_LOOK_S
                for name, types in node.get_topic_names_and_types():
                    if types:
                        subscribe(name, types[0])
            executor.spin_once(timeout_sec=0.05)
        # stopped (the run has ended): show what has arrived, within DRAIN_S
        by = time.monotonic() + DRAIN_S
        while time.monotonic() < by:
            before = handled[0]
            executor.spin_once(timeout_sec=DRAIN_IDLE_S)
            if handled[0] == before:
                break
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown()
    return view.fed


def _write_atomic(path: Path, text: str) -> None:
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text)
    tmp.replace(path)


def main(args) -> int:
    """``chute view [BAG]``: serve until interrupted (or, with a bag, until played)."""
    import signal

    from chute_common.errors import UserError
    if args.rate < 0:
        raise UserError(f"--rate = {args.rate} (must be >= 0; 0: as fast as possible)")
    if not 0 <= args.port <= 65535:
        raise UserError(f"--port = {args.port} (must be in 0-65535; 0: any free port)")
    bag = None
    if args.bag:
        bag = Path(args.bag)
        if not bag.exists():
            raise UserError(f"{bag}: no such bag or run folder")
    stopped = threading.Event()
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: stopped.set())
    client_file = Path(args.client_file) if args.client_file else None

    def first_subscribe(topic):
        if client_file is not None and not client_file.exists():
            _write_atomic(client_file, f"{topic}\n")

    # following a graph: the contract's topics are advertised from the start, so a
    # client's layout subscribes to them on connecting (chute launch --view-wait), not
    # once the run is under way
    topics = () if bag is not None else _contract_topics()
    view = LiveView(args.host, args.port, on_subscribe=first_subscribe, topics=topics)
    print(f"chute view: serving on {view.url} (Foxglove: Open connection -> Foxglove "
          f"WebSocket -> {view.url})", file=sys.stderr, flush=True)

    def ready():
        if args.ready_file:
            _write_atomic(Path(args.ready_file), f"{view.port}\n")

    try:
        if bag is not None:
            ready()
            n = play_bag(view, bag, args.rate, stopped.is_set, args.loop)
            print(f"chute view: played {n} messages from {bag}", file=sys.stderr)
            if args.hold:
                stopped.wait()
        else:
            n = _graph(view, stopped.is_set, ready, topics)
            print(f"chute view: showed {n} messages from the graph", file=sys.stderr)
    finally:
        view.close()
    return 0                    # stopped on request (Ctrl-C, the launcher): a normal end
