"""The analysis node (``chute-analysis``): frozen-point linearization during a run.

Subscribes to ``/chute/state`` (the model's state and held air, by name; with
``feed_path``, as ``chute launch`` starts it, read from the dynamics' feed file instead,
:mod:`chute_common.feed`) and ``/chute/scenario``; at the scenario's analysis times
(``analysis.every_s`` of sim time and ``analysis.times_s``, which fall on output times)
it linearizes the model about the ripple-filtered reference there
(:mod:`chute_analysis.stability.ripple`: the fast riser pair's ripple removed over +-1
ripple period of received states, so each table is published about 0.65 s of sim time
after its stamp) and publishes the modes on ``/chute/analysis/modes`` and a
``/diagnostics`` verdict that names any unstable mode and any mode whose stability the
error estimate leaves undetermined (:meth:`~chute_analysis.stability.modes.ModeTable.verdict`).
States arrive reliably with keep-all history and are drained in bursts, so in a
lockstep run no requested point is skipped; the results are also written to
``output_path`` (JSON, the ``linearization`` list of summary.json) when it stops.

A recovery sequence (docs/model.md §13): the node follows ``/chute/events`` and
linearizes the stage in force (:func:`chute_sim.staging.model_in_force`). While a canopy
inflates, or nothing hangs on the riser, a frozen-point linearization is not meaningful;
the node says so on ``/chute/analysis/modes`` (status ``chute: linearization``, message
``not meaningful: <reason>``, no modes) instead of printing one
(:func:`not_meaningful_message`).

Message format (docs/interfaces.md): a diagnostic_msgs/DiagnosticArray stamped with
the linearization time; the first status ``chute: linearization`` carries the verdict
and every eigenvalue as JSON; then one status per mode, level OK if stable, WARN if
not, named ``mode: <name>``, with sigma, omega, zeta, period, time to half/double,
error estimate and participation shares as key-value pairs.
"""
from __future__ import annotations

import json
import math
import sys
import time
from pathlib import Path

from chute_common import messages as M
from chute_common.scenario_file import ConfigError

__all__ = ["modes_message", "not_meaningful_message", "verdict", "AnalysisTimes", "main"]


def _num(v) -> str:
    return "none" if v is None else (f"{v:.6g}" if isinstance(v, float) else str(v))


def verdict(table) -> tuple:
    """(level, message) of a mode table: WARN naming the unstable non-structural modes
    and those whose stability is undetermined (ModeTable.verdict)."""
    return table.verdict()


def modes_message(table, scenario_name: str) -> bytes:
    """/chute/analysis/modes: the table as a DiagnosticArray (see the module docstring)."""
    level, text = verdict(table)
    d = table.to_dict()
    statuses = [(level, "chute: linearization", text, scenario_name, {
        "t_s": _num(float(table.t)), "modes": str(len(table.modes)),
        "reference": table.reference, "eigenvalues": json.dumps(d["eigenvalues"])})]
    for m in table.modes:
        values = {"sigma_1_s": _num(m.sigma), "omega_rad_s": _num(m.omega), "zeta": _num(m.zeta),
                  "natural_frequency_rad_s": _num(m.natural_frequency),
                  "period_s": _num(m.period_s), "time_to_half_s": _num(m.time_to_half_s),
                  "time_to_double_s": _num(m.time_to_double_s),
                  "error_estimate_1_s": _num(m.error_estimate), "structural": str(m.structural),
                  "stable": str(m.stable), "resolved": str(m.resolved),
                  "instantaneous_sigma_1_s": _num(m.frozen_sigma)}
        values.update({f"share.{k}": f"{v:.3f}" for k, v in m.participation.items()})
        lvl = "OK" if (m.stable or m.structural) else "WARN"     # unstable or undetermined
        msg = f"sigma {m.sigma:+.4g} 1/s, omega {m.omega:.4g} rad/s" + (
            f", zeta {m.zeta:.3g}" if m.zeta is not None else "")
        statuses.append((lvl, f"mode: {m.name}", msg, scenario_name, values))
    return M.diagnostic_array_bytes(float(table.t), statuses)


def not_meaningful_message(t: float, reason: str, scenario_name: str) -> bytes:
    """/chute/analysis/modes at a time where a frozen-point linearization means nothing."""
    return M.diagnostic_array_bytes(float(t), [(
        "OK", "chute: linearization", f"not meaningful: {reason}", scenario_name,
        {"t_s": _num(float(t)), "modes": "0", "not_meaningful": "true"})])


class AnalysisTimes:
    """Which state stamps to linearize at: multiples of every_s and the listed times."""

    def __init__(self, every_s, times_s):
        self.every_ns = None if every_s is None else M.to_ns(every_s)
        self.listed = {M.to_ns(t) for t in times_s}

    def wanted(self, stamp_ns: int) -> bool:
        if stamp_ns in self.listed:
            return True
        return self.every_ns is not None and stamp_ns % self.every_ns == 0


PARAMETERS = {
    "scenario": dict(default="", read_only=True,
                     description="Scenario YAML (empty: take it from /chute/scenario)."),
    "output_path": dict(default="", read_only=True,
                        description="Write the linearization list here (JSON) when stopping."),
    "mode": dict(default="lockstep", choices=("lockstep", "realtime", "free"), read_only=True,
                 description="The run's mode, for the record."),
    "feed_path": dict(default="", read_only=True,
                      description="Take /chute/state from this feed file (the dynamics' feed, "
                                  "chute_common.feed; chute launch gives it) instead of "
                                  "subscribing to it; empty: subscribe."),
}
"""Every parameter of the node (docs/interfaces.md): default, range, description."""


def main(args=None) -> int:
    import rclpy
    import rclpy.duration
    from rclpy.node import Node

    import numpy as np

    from chute_common.feed import reader_for
    from chute_common.ros import (PARAMETER, Waiter, declare, drain, joint_state_from_cdr,
                                  message_class, qos_profile, run_node)
    from chute_sim.frames import e_to_map

    class AnalysisNode(Node):
        def __init__(self):
            super().__init__("chute_analysis")
            self.params = {name: declare(self, name, **spec) for name, spec in PARAMETERS.items()}
            # the states from the dynamics' feed file, not over DDS (chute launch): one
            # remote delivery less every output time, in the dynamics' step loop
            self.feed = reader_for(PARAMETER, "feed_path", self.params["feed_path"],
                                   topics=("/chute/state",))
            self._feed_refused = False
            self.scenario = self.model = self.times = None
            # DDS entities first: discovery runs while the scenario and the model load
            self.pub = self.create_publisher(message_class("diagnostic_msgs/msg/DiagnosticArray"),
                                             "/chute/analysis/modes", qos_profile("reliable", 100, keep_all=True))
            self.diag = self.create_publisher(message_class("diagnostic_msgs/msg/DiagnosticArray"),
                                              "/diagnostics", qos_profile("reliable", 100))
            self.input = rclpy.create_node("chute_analysis_input", start_parameter_services=False)
            js = message_class("sensor_msgs/msg/JointState")
            # a recovery sequence's events first: drained before the states they precede
            self.events, self._models = [], None
            self.subs = [(self.input.create_subscription(
                message_class("std_msgs/msg/String"), "/chute/events", self._on_event,
                qos_profile("transient_local", 100)), self._on_event)]
            if self.feed is None:
                # raw: read straight from its bytes (joint_state_from_cdr, ~5 us against
                # ~0.2 ms for rclpy's message of 38 names)
                self.subs.append((self.input.create_subscription(
                    js, "/chute/state", self._on_state,
                    qos_profile("reliable", 1000, keep_all=True), raw=True), self._on_state))
            self.input.create_subscription(message_class("std_msgs/msg/String"), "/chute/scenario",
                                           self._on_scenario, qos_profile("transient_local", 1))
            self.waiter = Waiter(self.input, [s for s, _ in self.subs])
            self.results = []
            self.refused = 0
            self.last_problem = "none"
            self.index = None
            path = self.params["scenario"]
            if path:
                from chute_sim.scenario import load_scenario
                self._use(load_scenario(path))

        def _use(self, scenario):
            from chute_analysis.stability.ripple import (INSTANTANEOUS, RIPPLE_FILTERED,
                                                         OnlineLinearizer)
            from chute_sim.dynamics import Model
            from chute_sim.staging import frozen_point, model_in_force
            self.frozen_point, self.model_in_force = frozen_point, model_in_force
            self.scenario = scenario
            self.model = Model(scenario.model)
            self._models = None
            a = scenario.analysis
            self.times = AnalysisTimes(a.every_s, a.times_s)
            # a recovery sequence changes the model inside a ripple filter's window: its
            # frozen points take the state itself as the reference
            staged = getattr(scenario, "sequence", None) is not None
            self.linearizer = OnlineLinearizer(self.model, a.perturbation,
                                               INSTANTANEOUS if staged else RIPPLE_FILTERED)

        def _on_scenario(self, msg):
            if self.scenario is not None:
                return
            try:
                from chute_sim.scenario import parse_scenario
                doc = json.loads(msg.data)
                src = doc.get("source", "/chute/scenario")
                self._use(parse_scenario(doc["scenario"], src, Path(src).parent))
            except (ValueError, KeyError, TypeError, ConfigError) as exc:
                self._refuse(f"unusable /chute/scenario: {exc}")

        def _on_event(self, msg):
            try:
                event = json.loads(msg.data)
            except (ValueError, TypeError) as exc:
                self._refuse(f"unusable /chute/events message: {exc}")
                return
            if isinstance(event, dict) and event.get("model"):
                self.events.append(event)
                self.events.sort(key=lambda e: e.get("t", 0.0))
                self._models = None          # rebuilt with the new stage at the next state

        def _model_at(self, t):
            """The model in force at t, frozen, or (None, reason)."""
            if self._models is None:
                self._models = self.model_in_force(self.scenario, self.events)
            return self.frozen_point(self._models(t), t)

        def read_feed(self) -> int:
            """Take the feed's new states (after the events drained before them: the
            dynamics has every event acknowledged before it writes a later state);
            returns how many. Nothing is taken before a scenario is known."""
            if self.feed is None or self.model is None:
                return 0
            n = 0
            for topic, data in self.feed.read():
                if topic == "/chute/state":
                    self._on_state(data)
                    n += 1
            if self.feed.problem is not None and not self._feed_refused:
                self._feed_refused = True           # said once
                self._refuse(f"states not read: {self.feed.problem}")
            return n

        def _refuse(self, problem):
            self.refused += 1
            self.last_problem = problem
            self.get_logger().warn(problem, throttle_duration_sec=2.0)

        def _on_state(self, data):
            if self.model is None:
                self._refuse("state received before any scenario (expected /chute/scenario "
                             "first, or the scenario parameter): not analysed")
                return
            try:
                stamp, names, v = joint_state_from_cdr(data)
            except ValueError as exc:               # bytes that are no JointState
                self._refuse(f"state refused: {exc}")
                return
            # the name -> index map of the last state, rebuilt when the names change (a
            # state of the same length with other names must not reuse it)
            if self.index is None or names != self.index["_names"]:
                try:
                    self.index = {"_names": names,
                                  "x": [names.index(n) for n in _STATE],
                                  "air": [names.index(n) for n in _AIR]}
                except ValueError as exc:
                    self._refuse(f"state stamped {stamp / 1e9:.9g} s refused: {exc} (expected "
                                 f"the names {', '.join(_STATE[:3])}, ... of docs/interfaces.md)")
                    self.index = None
                    return
            if len(v) != len(self.index["_names"]):
                self._refuse(f"state stamped {stamp / 1e9:.9g} s refused: {len(v)} values for "
                             f"{len(self.index['_names'])} names (expected one value a name)")
                return
            if not np.isfinite(v).all():
                bad = [n for n, c in zip(self.index["_names"], v) if not math.isfinite(c)]
                self._refuse(f"state stamped {stamp / 1e9:.9g} s refused: {', '.join(bad[:4])} "
                             "not finite (expected finite values)")
                return
            x = v[self.index["x"]]
            a = v[self.index["air"]].tolist()
            air = (e_to_map(a[0:3]), e_to_map(a[3:6]))
            t = stamp / 1e9
            if self.linearizer.t and t <= self.linearizer.t[-1]:
                self._refuse(f"state at {stamp} ns is not later than the last one")
                return
            wanted = self.times.wanted(stamp)
            if wanted and getattr(self.scenario, "sequence", None) is not None:
                # events that arrived while this burst of states was being taken: DDS
                # orders nothing across topics, and the stage of this state may be among them
                drain(self.subs[:1])
                try:
                    model, why = self._model_at(t)
                except ValueError as exc:            # a sequence's stage not announced yet
                    self._refuse(f"no model in force at t = {t:.3f} s: {exc}")
                    return
                if model is None:
                    wanted = False
                    self.results.append({"t": t, "not_meaningful": why})
                    self.pub.publish(not_meaningful_message(t, why, self.scenario.name))
                else:
                    self.linearizer.model = model
            try:
                self.linearizer.push(t, x, air)
                if wanted:
                    self.linearizer.request()
                tables = self.linearizer.ready()
            except (ValueError, FloatingPointError, ZeroDivisionError,
                    __import__("numpy").linalg.LinAlgError) as exc:
                self.linearizer.pending.clear()
                self._refuse(f"linearization at t = {t:.3f} s failed: {exc}")
                return
            for table in tables:
                self._publish(table)

        def _publish(self, table):
            t = table.t
            self.results.append(table.to_dict())
            self.pub.publish(modes_message(table, self.scenario.name))
            level, text = verdict(table)
            self.diag.publish(M.diagnostic_array_bytes(t, [(
                level, "chute: analysis", f"t = {t:.2f} s: {text}", "chute_analysis",
                {"linearizations": str(len(self.results)), "refused": str(self.refused),
                 "last_problem": self.last_problem})]))

        def close(self):
            """Write the results (output_path) before the node is destroyed."""
            if self.scenario is not None:
                try:
                    for table in self.linearizer.flush():    # the last window, one-sided
                        self._publish(table)
                except (ValueError, FloatingPointError, ZeroDivisionError,
                        __import__("numpy").linalg.LinAlgError) as exc:
                    self._refuse(f"linearization at the end failed: {exc}")
            out = self.params["output_path"]
            if out:
                Path(out).write_text(json.dumps({"linearization": self.results,
                                                 "refused": self.refused}, indent=1))

    from chute_sim.dynamics import STATE_NAMES
    from chute_sim.topics import AIR_NAMES
    _STATE, _AIR = STATE_NAMES, AIR_NAMES

    def loop(node, stop) -> int:
        from rclpy.executors import SingleThreadedExecutor
        ex = SingleThreadedExecutor()
        ex.add_node(node.input)
        while not stop:
            if node.scenario is None:      # /chute/scenario (transient local) first
                ex.spin_once(timeout_sec=0.05)
            else:
                node.waiter.wait(0.05 if node.feed is None else 0.02)
                stop.nap(0.02)             # bursts, not single states (see the recorder)
            drain(node.subs)
            node.read_feed()
        # what is still queued or in flight: the launcher stops the analysis once the
        # dynamics has every state acknowledged, so the queue holds them all; stop after
        # 0.1 s without a state (at most 1 s). From a feed: the dynamics wrote it whole
        # (and had every event acknowledged) before it ended, so one pass reads the rest.
        end = time.monotonic() + 1.0
        quiet = time.monotonic() + (0.1 if node.feed is None else 0.0)
        drain(node.subs)
        node.read_feed()
        while time.monotonic() < min(end, quiet):
            node.waiter.wait(0.01)
            if drain(node.subs) + node.read_feed():
                quiet = time.monotonic() + 0.1
        end = time.monotonic() + 1.0
        for pub in (node.pub, node.diag):
            pub.wait_for_all_acked(rclpy.duration.Duration(
                seconds=max(0.0, end - time.monotonic())))
        return 0

    return run_node("chute-analysis", AnalysisNode, loop, args)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
