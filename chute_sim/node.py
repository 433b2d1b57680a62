"""The dynamics node (``chute-dynamics``): integrates a scenario and publishes the run.

A thin rclpy wrapper: :class:`~chute_sim.simulate.Simulation` advances the model,
:class:`~chute_sim.topics.DynamicsMessages` builds the messages (the same bytes a batch
bag holds), :class:`~chute_sim.air_input.AirInput` checks the air data it receives.
The topic contract is docs/interfaces.md.

Modes (parameter ``mode``):
  lockstep  each step publishes the poses, waits (``air_input.timeout_s`` wall) for the
            environment's answers stamped with that step, then integrates: deterministic;
  realtime  paced to the wall clock times ``real_time_factor``, with the latest air data;
  free      as fast as possible with the latest air data.
In every mode the run starts with the answer to its first poses (up to
``air_input.timeout_s``), not with fallback air.

Exit status: 0 at water impact or t_max, 2 bad scenario or parameter, 3 numerical fault
or a node of ``wait_for_nodes`` missing, 4 flown on fallback air for more than
``air_input.max_fallback_pct`` of the flight, 130 stopped.
"""
from __future__ import annotations

import contextlib
import json
import math
import sys
import time
from pathlib import Path

import rclpy
import rclpy.duration
from rclpy.node import Node

from chute_common import messages as M
from chute_common.errors import EXIT_DEGRADED, EXIT_FAILED, EXIT_INTERRUPTED, ConfigError
from chute_common.feed import DYNAMICS_TOPICS, writer_for
from chute_common.ros import (PARAMETER, UNKNOWN_NODE, SetParametersResult, Waiter, declare,
                              drain, message_class, qos_profile, run_node, twist_from_cdr)

from chute_sim.air_input import CANOPY, ENVIRONMENT_NODE, PAYLOAD, AirInput
from chute_sim.outputs import write_summary
from chute_sim.scenario import load_scenario
from chute_sim.sensors.suite import TOPICS as SENSOR_TOPICS
from chute_sim.simulate import NumericalFault, Records, Simulation, stretch_fault
from chute_sim.summary import summarize
from chute_sim.topics import TOPICS, DynamicsMessages, describe_state

MODES = ("lockstep", "realtime", "free")


def _transient_depth(topic: str) -> int:
    """History a late subscriber of a transient-local topic gets: every event of a
    recovery sequence (the analysis node rebuilds the stages from them), 10 otherwise."""
    return 100 if topic == "/chute/events" else 10
_OWN = [t for t in TOPICS.values() if t.publisher.startswith("dynamics")]
_VOLATILE = frozenset(t.name for t in _OWN if t.qos != "transient_local")
"""Topics whose messages reach only the readers matched when they are written: with no
reader matched, the write is skipped (the same for every reader, and ~5-7 us of the step
loop each in a lockstep graph, where the recorder and the analysis read the feed)."""
POSE_TOPICS = ("/chute/canopy/pose", "/chute/payload/pose")
"""What the environment answers: with it expected, the run waits for its readers."""

PARAMETERS = {
    "scenario": dict(default="", read_only=True,
                     description="Path of the scenario YAML to run."),
    "mode": dict(default="lockstep", choices=MODES, read_only=True,
                 description="How steps are paced."),
    "real_time_factor": dict(default=1.0, lo=0.01, hi=1000.0,
                             description="realtime mode: simulated seconds per wall second."),
    "wait_for_subscribers_s": dict(
        default=10.0, lo=0.0, hi=600.0,
        description="Wait up to this long (wall) for a subscriber on every topic before the "
                    "run starts, so that a recorder misses nothing; 0 starts at once."),
    "wait_for_nodes": dict(
        default=[""], read_only=True,
        description="Node names that must be subscribed (the environment to the poses, "
                    "others to any topic of this node) before the run starts."),
    "allow_missing_nodes": dict(
        default=False, read_only=True,
        description="Start (with a warning) when a node of wait_for_nodes has not appeared "
                    "within wait_for_subscribers_s, instead of failing."),
    "summary_path": dict(default="", read_only=True,
                         description="Write the run's summary JSON here at the end (empty: "
                                     "do not)."),
    "feed_path": dict(default="", read_only=True,
                      description="Also append the messages of the feed's topics "
                                  "(chute_common.feed.DYNAMICS_TOPICS) to this new file, for a "
                                  "recorder reading it (chute launch); empty: do not. A "
                                  "subscriber on those topics is then not waited for."),
    "progress": dict(default=False,
                     description="Print a progress line to stdout every simulated second, "
                                 "and one when every message is acknowledged."),
}
"""Every parameter of the node (docs/interfaces.md): default, range, description."""


class _Snapshot:
    """What :meth:`DynamicsMessages.state_messages` reads of a simulation, frozen at one
    output time, so the messages are built and published after the next step's poses
    (while the environment computes their answers)."""

    __slots__ = ("t", "x", "air_enu", "finished")

    def __init__(self, sim):
        self.t, self.x, self.air_enu, self.finished = sim.t, sim.x.copy(), sim.air_enu, sim.finished


class DynamicsNode(Node):
    """Publishes one run of the scenario named by the ``scenario`` parameter."""

    def __init__(self, **kwargs):
        super().__init__("chute_dynamics", **kwargs)
        self.params = {name: declare(self, name, **spec) for name, spec in PARAMETERS.items()}
        self.add_on_set_parameters_callback(self._on_set_parameters)
        path = self.params["scenario"]
        self.mode = self.params["mode"]
        if not path:
            raise ConfigError(PARAMETER, "scenario", path, "a scenario YAML path is required")
        if self.mode != "realtime" and "real_time_factor" in self._parameter_overrides:
            self.get_logger().warn(f"real_time_factor is used in realtime mode only; this run "
                                   f"is {self.mode}")
        # DDS entities first: discovery then runs in the background while the scenario
        # and the compiled model load (~1 s of numba's start-up on this machine)
        self.pubs = {t.name: self.create_publisher(
            message_class(t.msgtype), t.name,
            qos_profile(t.qos, depth=_transient_depth(t.name) if t.qos == "transient_local"
                        else 100, keep_all=True))
            for t in _OWN}
        # The air subscriptions live on a second, bare node that the step loop waits on
        # by itself (chute_common.ros.Waiter), not on every publisher's event handlers
        # and the parameter services.
        self.input = rclpy.create_node("chute_dynamics_input", start_parameter_services=False)
        # Keep-all: a flood of messages that will be refused (a faulty or hostile
        # publisher) must not push a good answer out of the queue before it is read.
        wind_type = message_class(TOPICS["/chute/env/wind"].msgtype)
        air_qos = qos_profile("reliable", 100, keep_all=True)
        # Raw: the answers are read straight from their bytes (twist_from_cdr).
        self._air_subs = [
            (self.input.create_subscription(wind_type, "/chute/env/wind",
                                            lambda m: self._on_air(PAYLOAD, m), air_qos,
                                            raw=True),
             lambda m: self._on_air(PAYLOAD, m)),
            (self.input.create_subscription(wind_type, "/chute/env/wind/canopy",
                                            lambda m: self._on_air(CANOPY, m), air_qos,
                                            raw=True),
             lambda m: self._on_air(CANOPY, m))]
        self.subs = [s for s, _ in self._air_subs]
        self.waiter = Waiter(self.input, self.subs)
        self.scenario = load_scenario(path)
        problems = self.scenario.unavailable()
        if problems:
            raise ConfigError(PARAMETER, "scenario", path, problems[0])
        self.sim = Simulation(self.scenario)
        self.messages = DynamicsMessages(self.scenario, self.sim.model)
        self._stage_events_sent = 0     # a recovery sequence's events already published
        self._follow_stages()
        self._command_executor = None
        if self.sim.staging is not None:
            self._serve_command_services()
        self.air = AirInput(self.scenario.air_input, self.scenario.environment)
        # the recorder's feed (chute_common.feed), if asked for
        self.feed = writer_for(PARAMETER, "feed_path", self.params["feed_path"])
        self._next_own_spin = 0.0
        self.wait_s = 0.0               # wall time spent waiting for air data
        self.records = Records()
        self._line_lengths = []         # Ls at each record, m (the elastic domain's check)
        self._degraded = False          # lockstep after a missed answer: no waiting
        self._canopy_source = False
        self._env_present = False
        self._ever_source = False
        self._source_lost = None        # sim time the last wind publisher left the graph
        self._timeouts, self._first_timeout = 0, None
        self._next_graph_check = 0.0
        self._last_diag = 0.0
        self._wall0 = None
        self._events = []
        self._warned_air_change = False
        # the sensors that are off publish nothing: their topics leave the graph
        sensing = self.messages.sensors.topics if self.messages.sensors is not None else {}
        for name in SENSOR_TOPICS:
            if name not in sensing and name in self.pubs:
                self.destroy_publisher(self.pubs.pop(name))
        self._sensor_queue = []         # (topic, publication time ns, bytes), in time order
        self.published = {name: 0 for name in self.pubs}  # messages published, per topic
        self.started = False                            # the run left its start-up wait
        self.fault = None                               # what stopped a failed run
        self.monotonic = {"built": time.monotonic()}    # stage -> CLOCK_MONOTONIC, s

    # -- parameters ------------------------------------------------------------------
    def _on_set_parameters(self, params):
        for p in params:
            if p.name == "real_time_factor" and not (0.01 <= float(p.value) <= 1000.0):
                return SetParametersResult(successful=False,
                                           reason="real_time_factor must be in [0.01, 1000]")
        return SetParametersResult(successful=True)

    # -- input -----------------------------------------------------------------------
    def _on_air(self, kind, data):
        try:
            stamp, frame, v = twist_from_cdr(data)
        except ValueError as exc:           # bytes that are no TwistWithCovarianceStamped
            stamp, frame, v = 0, f"(malformed: {exc})", (math.nan, math.nan, math.nan)
        reason = self.air.offer(kind, stamp, frame, v, M.to_ns(self.sim.t))
        if reason == "accepted":
            self._degraded = False
        elif reason != "late":
            self.get_logger().warn(
                f"refused {kind} air message: {self.air.refusals[reason]} "
                f"({self.air.rejected()} refused so far)", throttle_duration_sec=2.0)

    def _spin_own(self) -> None:
        """Serve this node's parameter services now and then (5 Hz wall)."""
        now = time.monotonic()
        if now >= self._next_own_spin:
            rclpy.spin_once(self, timeout_sec=0.0)
            self._next_own_spin = now + 0.2

    def _graph(self):
        """(a wind source exists, a canopy wind source exists), from the ROS graph
        (looked up every 0.5 s); names the air source after the wind's publishers."""
        now = time.monotonic()
        if now >= self._next_graph_check:
            self._canopy_source = self.count_publishers("/chute/env/wind/canopy") > 0
            names = sorted({i.node_name for i in
                            self.get_publishers_info_by_topic("/chute/env/wind")})
            if self._env_present and not names:
                self._source_lost = self.sim.t
            elif names:
                self._source_lost = None
            self._env_present = bool(names)
            self._ever_source |= self._env_present
            # a publisher whose node's name has not arrived yet keeps the last source name
            known = [n for n in names if n != UNKNOWN_NODE]
            if known:
                self.air.source = ("environment" if ENVIRONMENT_NODE in known
                                   else f"wind node {', '.join(known)}")
            self._next_graph_check = now + 0.5
        return self._env_present, self._canopy_source

    def _await_air(self, t_ns: int, need_canopy: bool, stop) -> None:
        """Wait (at most ``air_input.timeout_s`` wall) for the answers stamped ``t_ns``;
        on a timeout use the fallback until an answer arrives again."""
        timeout = self.scenario.air_input.timeout_s
        wait0 = time.monotonic()
        deadline = wait0 + timeout
        drain(self._air_subs)
        while not self.air.has(t_ns, need_canopy) and not stop:
            left = deadline - time.monotonic()
            if left <= 0.0:
                self._degraded = True
                self._timeouts += 1
                if self._first_timeout is None:
                    self._first_timeout = self.sim.t
                self._events.append(f"air timeout at {self.sim.t:.3f} s")
                self.get_logger().warn(
                    f"no air data stamped {self.sim.t:.3f} s within {timeout:g} s: "
                    f"fallback {self.scenario.air_input.fallback} until the wind source "
                    "answers again", throttle_duration_sec=5.0)
                break
            self.waiter.wait(min(left, 0.05))
            drain(self._air_subs)
        self.wait_s += time.monotonic() - wait0

    # -- output ----------------------------------------------------------------------
    def _publish(self, items):
        # the recorder's feed first: a message published is then in the feed even if the
        # process is killed before the next line
        feed = self.feed
        if feed is not None:
            for topic, data in items:
                feed.add(topic, data)
            feed.flush()
        read = {}
        for topic, data in items:
            self._write(topic, data, read)
            self.published[topic] += 1

    def _write(self, topic: str, data: bytes, read: dict) -> None:
        """Hand ``data`` to DDS, unless ``topic`` is volatile and no reader is matched.
        ``read``: {topic: has a reader} of this burst of messages, each topic asked once
        (the question costs 4-7 us in the graph, and a step has ~8 IMU samples)."""
        pub = self.pubs[topic]
        if topic in _VOLATILE:
            matched = read.get(topic)
            if matched is None:
                matched = read[topic] = pub.get_subscription_count() > 0
            if not matched:
                return
        pub.publish(data)

    def _publish_sensors(self, until_ns, rtf=None, stop=None) -> None:
        """Publish the sensors' messages due by ``until_ns`` (all with None); in realtime
        (``rtf``) each when the wall clock reaches its time."""
        queue = self._sensor_queue
        feed = self.feed
        due = len(queue)                        # the queue is in publication order
        if until_ns is not None:
            due = next((k for k, item in enumerate(queue) if item[1] > until_ns), due)
        if rtf is None and feed is not None:    # the feed first, as in _publish
            for topic, _, data in queue[:due]:
                feed.add(topic, data)
            feed.flush()
        read = {}
        for k in range(due):
            topic, ns, data = queue[k]
            if rtf is not None:
                target = self._wall0 + ns / 1e9 / rtf
                while not stop and time.monotonic() < target:
                    self.waiter.wait(min(target - time.monotonic(), 0.05))
                    drain(self._air_subs)
                if feed is not None:
                    feed.add(topic, data)
                    feed.flush()
                read = {}                       # paced: each message asks when it is due
            self._write(topic, data, read)
            self.published[topic] += 1
        del queue[:due]

    def _take_sensors(self) -> None:
        """The sensors' messages of the steps just taken, queued in publication order."""
        self._sensor_queue += self.messages.sensor_messages(self.sim.take_sensor_samples())
        self._sensor_queue.sort(key=lambda it: it[1])

    # -- commands from the avionics under test (a recovery sequence) --------------------
    def _serve_command_services(self) -> None:
        """``/chute/command/<action>`` (std_srvs/Trigger) for deploy, disreef and release,
        on a bare node of their own that the step loop serves once per step."""
        import importlib

        from rclpy.executors import SingleThreadedExecutor

        from chute_sim.sequence import ACTIONS
        trigger = importlib.import_module("std_srvs.srv").Trigger
        self.commands = rclpy.create_node("chute_dynamics_commands",
                                          start_parameter_services=False)
        for action in ACTIONS:
            self.commands.create_service(trigger, f"/chute/command/{action}",
                                         lambda req, res, a=action: self._on_command(a, res))
        self._command_executor = SingleThreadedExecutor()
        self._command_executor.add_node(self.commands)

    def _on_command(self, action: str, response):
        """A command: the stage it starts takes effect at the next step (lockstep) or
        the first step after its arrival (realtime); refused with the reason when the
        pending stage does not wait for it. Logged on /chute/events either way."""
        try:
            accepted, reason = self.sim.command(action)
        except Exception as exc:        # noqa: BLE001 - a command never ends the run
            accepted, reason = False, f"refused: {type(exc).__name__}: {exc}"
        self._publish_events(self._follow_stages())
        said = f"command {action} at t = {self.sim.t:.3f} s: "
        if accepted:
            self.get_logger().info(said + f"accepted: {reason}")
        else:
            self.get_logger().warn(said + f"refused: {reason}")
        response.success = bool(accepted)
        response.message = str(reason)
        return response

    def _serve_commands(self) -> None:
        """Answer the command services' requests that have arrived (one per step)."""
        if self._command_executor is not None:
            self._command_executor.spin_once(timeout_sec=0.0)

    def close(self) -> None:
        """The command services' node and the feed go with the node
        (chute_common.ros.run_node)."""
        if self.feed is not None:
            self.feed.close()
        if self._command_executor is not None:
            self._command_executor.shutdown(timeout_sec=0.0)
            self.commands.destroy_node()
            self._command_executor = None

    def _follow_stages(self) -> list:
        """A recovery sequence's events since the last call, as /chute/events items;
        the frames the node publishes follow the stage in force
        (:func:`chute_sim.staging.model_in_force`, as a batch bag's do)."""
        staging = self.sim.staging
        if staging is None or self._stage_events_sent == len(staging.events):
            return []
        from chute_sim.staging import model_in_force
        events = staging.events
        self.messages.models = model_in_force(self.scenario, events)
        new = events[self._stage_events_sent:]
        self._stage_events_sent = len(events)
        return self._event_items(new)

    def _publish_events(self, items) -> None:
        """Publish a sequence's events and wait (up to 0.5 s wall) until every reliable
        subscriber has them: DDS orders no messages across topics, and a state published
        after an event must not reach the analysis node before the stage it belongs to
        (a few events a run, each acknowledged in well under a millisecond locally)."""
        if items:
            self._publish(items)
            self.pubs["/chute/events"].wait_for_all_acked(
                rclpy.duration.Duration(seconds=0.5))

    def _event_items(self, events) -> list:
        return [("/chute/events", self.messages.event(
            e["t"], e["event"], **{k: v for k, v in e.items() if k not in ("t", "event")}))
            for e in events]

    def _publish_outputs(self, pending) -> None:
        """Build and publish the output messages of a recorded step (a _Snapshot)."""
        if pending is not None:
            self._publish(self.messages.state_messages(*pending))

    def _ready(self, nodes) -> list:
        """What still keeps the run from starting (empty when it may start)."""
        missing = []
        subscribed = set()
        # a fed topic's recorder reads the feed: no reader is needed on it, except the
        # environment's on the poses it answers (a pose written before its reader matched
        # is lost, and the run waits its air_input.timeout_s for the answer)
        fed = DYNAMICS_TOPICS if self.feed is not None else ()
        if ENVIRONMENT_NODE in nodes:
            fed = tuple(t for t in fed if t not in POSE_TOPICS)
        for name, pub in self.pubs.items():
            infos = self.get_subscriptions_info_by_topic(name)
            subscribed |= {i.node_name for i in infos}
            if name != "/clock" and name not in fed and (pub.get_subscription_count() == 0
                                     or pub.get_subscription_count() < len(infos)):
                missing.append(name)
        # a node may take its subscriptions on a helper node named <name>_input
        missing += [f"node {n}" for n in nodes
                    if not any(s == n or s.startswith(n + "_") for s in subscribed)]
        for sub in self.subs:
            if sub.get_publisher_count() < self.count_publishers(sub.topic_name):
                missing.append(f"publisher of {sub.topic_name}")
        if ENVIRONMENT_NODE in nodes and self.subs[0].get_publisher_count() == 0:
            missing.append("publisher of /chute/env/wind")
        return missing

    def _wait_for_listeners(self, limit: float, stop=()) -> list:
        """Wait up to ``limit`` s (wall) until every listener is matched (or a stop);
        returns what is still missing."""
        nodes = [n for n in self.params["wait_for_nodes"] if n]
        deadline = time.monotonic() + limit
        missing = self._ready(nodes)
        while limit > 0 and missing and time.monotonic() < deadline and not stop:
            self.waiter.wait(0.01)
            missing = self._ready(nodes)
        return missing

    def _air_change(self, p1_enu):
        """The air's own change at the parachute's air-data point over the last sample
        (Simulation.set_air), for model.consistency's relative_added_mass: from the
        scenario's air model when that is what the bodies fly in (chute's environment node
        or the model fallback); None otherwise (another wind source gives no such change:
        the run counts those samples, warns once and names them in its summary)."""
        sim = self.sim
        if not sim.needs_air_change:
            return None
        if self.air.last_source.startswith("environment") or (
                self.air.last_source == "fallback: model" and self.air.air_mass is not None):
            return sim.air_change(self.scenario.environment, p1_enu)
        if not self._warned_air_change:
            self._warned_air_change = True
            self.get_logger().warn(
                f"model.consistency includes relative_added_mass but the air comes from "
                f"{self.air.last_source}: the gusts' added-mass impulse is "
                "not applied (counted as air_changes_missing in the summary)")
        return None

    def _diagnostics(self, level: str, message: str, extra=None) -> None:
        wall = time.monotonic() - self._wall0
        values = {"mode": self.mode, "sim_time_s": self.sim.t, "steps": self.sim.steps,
                  "step_rate_hz": self.sim.steps / wall if wall > 0 else 0.0,
                  "real_time_factor": self.sim.t / wall if wall > 0 else 0.0,
                  "air_source": self.air.last_source,
                  "air_wait_fraction": self.wait_s / wall if wall > 0 else 0.0,
                  "riser_length_error_m": self.sim.max_projection_m,
                  **{f"air_{k}": v for k, v in self.air.counts.items()},
                  "air_fallback_share_pct": self.air.fallback_share_pct(),
                  "events": ", ".join(self._events) or "none"}
        values.update(extra or {})
        if level == "OK" and (self.air.last_source.startswith("fallback") or self.air.rejected()):
            level = "WARN"
            message = f"{message}; air data: {self.air.last_source}, {self.air.rejected()} refused"
        self._publish([("/diagnostics", self.messages.diagnostics(
            self.sim.t, self.sim, level, message, values))])

    def _missing_nodes(self, missing) -> str:
        """The one-line failure of a run whose named nodes did not appear."""
        names = [m[len("node "):] for m in missing if m.startswith("node ")]
        seen = sorted(n for n in self.get_node_names()
                      if n not in ("chute_dynamics", "chute_dynamics_input"))
        limit = self.params["wait_for_subscribers_s"]
        return (f"node {', '.join(names)} did not appear within {limit:g} s (nodes in the "
                f"graph: {', '.join(seen) or 'none'}); check the name, start it, or let the "
                "run start without it (chute launch --allow-missing, parameter "
                "allow_missing_nodes)")

    # -- the run ---------------------------------------------------------------------
    def run(self, stop) -> int:
        sim, msgs = self.sim, self.messages
        self._publish([("/chute/scenario", msgs.scenario_message())])
        limit = self.params["wait_for_subscribers_s"]
        missing = self._wait_for_listeners(limit, stop)
        self._wall0 = time.monotonic()
        code, status = 0, "complete"
        if limit > 0 and missing and not stop:
            if any(m.startswith("node ") for m in missing) and not self.params["allow_missing_nodes"]:
                self.fault = self._missing_nodes(missing)
                self.get_logger().error(self.fault)
                self._publish([("/chute/events", msgs.event(sim.t, "fault", message=self.fault))])
                return self._finish("failed", EXIT_FAILED, limit)
            self.get_logger().warn(f"starting after {limit:g} s without: {', '.join(missing)}")
        self.started = not stop
        self.monotonic["run_started"] = self._wall0
        if self.started:
            self._publish([("/chute/events", msgs.event(sim.t, "start", mode=self.mode))])
            if sim.staging is not None:     # the first stage's events, held till the start
                self._publish_events(
                    self._event_items(sim.staging.events[:self._stage_events_sent]))
        rtf = self.params["real_time_factor"]
        progress = self.params["progress"]
        interval = self.scenario.output_interval_s
        next_out, next_progress = 0.0, 0.0
        pending = None                  # (snapshot, evaluation) of the last output time
        first = True
        try:
            while not stop:
                t_ns = M.to_ns(sim.t)
                self._publish(msgs.pose_messages(sim.t, sim.x))
                # while the environment computes the answers: the sensors' messages of
                # the step just taken (stamped up to this step's time, built here, not
                # before the poses, so the two processes work at once) and the last
                # output time's messages
                if self.mode != "realtime":
                    self._take_sensors()
                    self._publish_sensors(t_ns)
                self._publish_outputs(pending)
                pending = None
                env_present, need_canopy = self._graph()
                if env_present and not self._degraded and (self.mode == "lockstep" or first):
                    self._await_air(t_ns, need_canopy, stop)
                else:
                    drain(self._air_subs)
                if first:                       # realtime is paced from the first answer
                    first = False
                    self._wall0 = self.monotonic["run_started"] = time.monotonic()
                self._spin_own()
                self._serve_commands()
                points = sim.air_points_enu()
                wc, wp = self.air.air_for(sim.t, points,
                                          exact_ns=t_ns if self.mode == "lockstep" else None)
                sim.set_air(wc, wp, self._air_change(points[0]))
                if sim.t >= next_out - 1e-9 or sim.finished:
                    ev = sim.evaluate()
                    pending = (_Snapshot(sim), ev)
                    self.records.add(sim.t, sim.x, ev, sim.air_enu)
                    self._line_lengths.append(ev.line_length_m)
                    next_out += interval
                if progress and sim.t >= next_progress:
                    wall = time.monotonic() - self._wall0
                    try:
                        print(json.dumps({"t": round(sim.t, 3), "altitude_m": round(-sim.x[15], 2),
                                          "rtf": round(sim.t / wall, 2) if wall > 0 else None,
                                          "air": self.air.last_source}), flush=True)
                    except OSError:         # stdout's reader (the launcher) is gone
                        progress = False
                    next_progress += 1.0
                if time.monotonic() - self._last_diag >= 1.0:
                    self._last_diag = time.monotonic()
                    self._diagnostics("OK", "running")
                if sim.finished:
                    break
                sim.step()
                self._publish_events(self._follow_stages())   # the stages it started, live
                if self.mode == "realtime":
                    self._take_sensors()
                    self._publish_outputs(pending)
                    pending = None
                    # each sensor message at its own time within the interval
                    self._publish_sensors(M.to_ns(sim.t), rtf, stop)
                    target = self._wall0 + sim.t / rtf
                    while not stop:
                        left = target - time.monotonic()
                        if left <= 0.0:
                            break
                        self.waiter.wait(min(left, 0.05))
                        drain(self._air_subs)
            self._publish_outputs(pending)
            pending = None
            self._take_sensors()                # a step's, when stopped before its poses
            self._publish_sensors(None)         # the GNSS fixes still in their latency
            drain(self._air_subs)              # answers still queued are counted too
            if stop and not sim.finished:
                status, code = "interrupted", EXIT_INTERRUPTED
                self._events.append(f"stopped by {stop.signal}")
                self._publish([("/chute/events", msgs.event(sim.t, "interrupted",
                                                             signal=stop.signal))])
            else:
                self._events.append(f"{sim.end_reason} at {sim.t:.3f} s")
                self._publish([("/chute/events", msgs.event(sim.t, sim.end_reason,
                                                             **describe_state(sim.x)))])
                fault = stretch_fault(sim, self.records.t, self.records.riser_length,
                                      self._line_lengths)
                if fault:                   # springs too soft: not a complete run
                    status, code, self.fault = "failed", EXIT_FAILED, fault
                    self._events.append("numerical fault")
                    self.get_logger().error(fault)
                    self._publish([("/chute/events", msgs.event(sim.t, "fault", message=fault))])
                verdict = self.air.verdict(no_source=not self._ever_source,
                                           timeouts=self._timeouts,
                                           first_timeout_s=self._first_timeout,
                                           source_lost_s=self._source_lost)
                if verdict and not fault:
                    status, code, self.fault = "degraded", EXIT_DEGRADED, verdict
                    self.get_logger().error(verdict)
        except NumericalFault as exc:
            # the state went non-finite or left the model's domain (Simulation.step)
            self._publish_outputs(pending)
            self._take_sensors()
            self._publish_sensors(None)
            status, code = "failed", EXIT_FAILED
            self.fault = str(exc)
            self._events.append("numerical fault")
            self.get_logger().error(self.fault)
            self._publish([("/chute/events", msgs.event(sim.t, "fault", message=self.fault))])
        return self._finish(status, code, limit)

    def _finish(self, status: str, code: int, limit: float) -> int:
        """Last diagnostics, every message delivered, the summary; returns ``code``."""
        wall = time.monotonic() - self._wall0
        self.monotonic["run_ended"] = time.monotonic()
        if not self.started and status == "interrupted":
            # stopped in its start-up wait: let the listeners match now (at most 5 s),
            # so that the scenario, the events and the last diagnostics reach the recorder
            self._wait_for_listeners(min(limit, 5.0))
        level = {"complete": "OK", "degraded": "WARN", "interrupted": "WARN",
                 "failed": "ERROR"}[status]
        self._diagnostics(level, f"run {status}" + (f": {self.fault}" if self.fault else ""))
        # let every subscriber (the recorder) have every message, the last diagnostics
        # included, before this process ends (quick when the writers' heartbeat is short:
        # chute launch sets 50 ms, docs/reliability.md)
        end = time.monotonic() + 2.0
        for pub in self.pubs.values():
            pub.wait_for_all_acked(rclpy.duration.Duration(seconds=max(0.0, end - time.monotonic())))
        if self.feed is not None:
            self.feed.flush()
        self.monotonic["acked"] = time.monotonic()
        if self.params["progress"]:         # a launcher may stop the other nodes now
            with contextlib.suppress(OSError):
                print(json.dumps({"acked": True, "status": status}), flush=True)
        self._write_summary(status, wall)
        return code

    def _write_summary(self, status: str, wall: float) -> None:
        """The run's summary; without a recorded step (stopped before the first output)
        only the status, the message and the counts."""
        path = self.params["summary_path"]
        if not path:
            return
        s = {"status": status}
        if self.fault:
            s["message"] = self.fault
        if self.records.t:
            s.update(summarize(self.scenario, self.sim, self.records, wall))
        s.update({"mode": self.mode, "air_input": self.air.statistics(),
                  "air_wait_s": self.wait_s, "published": dict(self.published),
                  "run_started": self.started, "timing_monotonic_s": dict(self.monotonic)})
        if self.sim.air_changes_missing:
            s["air_changes_missing"] = self.sim.air_changes_missing
        write_summary(Path(path), s)


def main(args=None) -> int:
    return run_node("chute-dynamics", DynamicsNode, lambda node, stop: node.run(stop), args)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
