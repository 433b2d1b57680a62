"""Recording a batch run to a rosbag2 bag with the topics a live run publishes.

:func:`chute_sim.simulate.run` hands the recorder each stretch of the run as arrays; the
recorder writes what the dynamics node would have published at each of its air samples
(:class:`~chute_sim.topics.DynamicsMessages`, the code the node uses) and what the
environment node would have answered (:class:`~chute_env.responder.EnvironmentResponder`'s
values), logged at simulation time, in the order a live run publishes them, so every
offline tool reads a batch bag and a recorded graph alike. The messages of a few seconds
of flight are packed at once (the vectorised packers of :mod:`chute_common.messages`,
which give the node's bytes) and written in one go
(:meth:`chute_sim.bag.BagWriter.write_many`); :meth:`BatchRecorder.close` writes what is
pending, also when the run failed or was interrupted.
"""
from __future__ import annotations

import numpy as np

from chute_common import messages as M
from chute_env.responder import (ATMOSPHERE, ATMOSPHERE_NAMES, GUST, UNKNOWN_COV, WIND,
                                 WIND_CANOPY, EnvironmentResponder)

from chute_sim.bag import BagWriter
from chute_sim.core import state as S
from chute_sim.sensors.suite import TOPICS as SENSOR_TOPICS
from chute_sim.topics import TOPICS, DynamicsMessages, poses_of

__all__ = ["BatchRecorder", "payload_cp_offset"]

_POSES = ("/clock", "/chute/canopy/pose", "/chute/payload/pose")
_ENV = (WIND_CANOPY, WIND, GUST, ATMOSPHERE)
_OUTPUTS = ("/chute/canopy/odom", "/chute/payload/odom", "/chute/riser/force",
            "/chute/state", "/tf")
FLUSH_SAMPLES = 256        # air samples packed and written at once (16 s at 16 Hz)


def payload_cp_offset(scenario) -> float:
    """Where the environment takes the payload's air: along its ROS +z from the CM, m."""
    if scenario.model.air_data_point == "payload":
        return 0.0
    return -scenario.model.payload.cm_to_cp_m


class BatchRecorder:
    """Writes a batch run into ``path`` (a new rosbag2 folder)."""

    def __init__(self, path, scenario, storage: str = "mcap"):
        from chute_sim.dynamics import Model
        self.scenario = scenario
        self.messages = DynamicsMessages(scenario, Model(scenario.model))
        self.env = EnvironmentResponder(scenario.environment, payload_cp_offset(scenario))
        self.writer = BagWriter(path, storage=storage)
        suite = self.messages.sensors
        on = suite.topics if suite is not None else {}
        for topic in TOPICS.values():
            if topic.name == "/chute/analysis/modes":
                continue            # written by the analysis, not by a batch run
            if topic.name in SENSOR_TOPICS and topic.name not in on:
                continue            # that sensor is off
            if topic.name == "/tf_static" and not on:
                continue
            self.writer.add_topic(topic.name, topic.msgtype, qos=topic.qos)
        self._next_diag = 0.0
        self._started = False
        self._closed = False
        self._pending = []          # (samples, records, sensor samples, end reason or None)
        self._pending_n = 0
        self._sensor_items = []     # (topic, ns, bytes) of the sensors, not yet written
        self._sim = None
        self._events_written = 0    # the recovery sequence's events already in the bag

    def on_chunk(self, sim, samples, records, sensed=None) -> None:
        """Called by :func:`chute_sim.simulate.run` with a stretch of the run."""
        if not len(samples.t):
            return
        ended = sim.end_reason if sim.finished and samples.t[-1] == sim.t else None
        self._sim = sim
        self._pending.append((samples, records, sensed, ended))
        self._pending_n += len(samples.t)
        if self._pending_n >= FLUSH_SAMPLES or ended:
            self.flush()

    def flush(self) -> None:
        """Pack and write every pending sample."""
        if not self._pending:
            return
        pending, self._pending, self._pending_n = self._pending, [], 0
        samples = [p[0] for p in pending]
        records = [p[1] for p in pending]
        offsets = np.cumsum([0] + [len(r.t) for r in records[:-1]])
        t = np.concatenate([s.t for s in samples])
        x = np.concatenate([s.x for s in samples])
        record = np.concatenate([np.where(s.record >= 0, s.record + o, -1)
                                 for s, o in zip(samples, offsets)])
        tension = np.concatenate([s.tension for s in samples])
        steps = np.concatenate([s.steps for s in samples])
        projection = np.concatenate([s.max_projection for s in samples])
        wall = np.concatenate([s.wall_s for s in samples])
        rec_x = np.concatenate([r.x for r in records])
        rec_info = np.concatenate([r.info for r in records])
        rec_air = np.concatenate([np.hstack([r.air1_enu, r.air3_enu]) for r in records])
        ended = pending[-1][3]
        # the sensors' samples of all pending stretches at once: the messages are the same
        # as stretch by stretch (each sensor's errors are drawn in sample order), and the
        # per-call cost of the sensor models (tens of numpy calls) is paid once, not per second
        sensed = [p[2] for p in pending if p[2] is not None and len(p[2].t)]
        if sensed:
            self._sensor_items += self.messages.sensor_messages(
                sensed[0] if len(sensed) == 1 else type(sensed[0]).joined(sensed))
        self.writer.write_many(self._items(t, x, record, tension, steps, projection, wall,
                                           rec_x, rec_info, rec_air, ended))

    def _items(self, t, x, record, tension, steps, projection, wall, rec_x, rec_info,
               rec_air, ended) -> list:
        """(topic, t_ns, bytes) of every message of the samples, in publishing order."""
        msgs = self.messages
        staging = getattr(self._sim, "staging", None)
        if staging is not None:               # the frames move with the stages
            from chute_sim.staging import model_in_force
            msgs.models = model_in_force(self.scenario, staging.events)
        ns = M.stamps_ns(t)
        packed = msgs.pose_items(ns, x)
        packed.update(self._environment(t, ns, poses_of(x, msgs.lengths(t)[0])))
        rec_ns = ns[record >= 0]
        if len(rec_ns):
            packed.update(msgs.output_items(
                rec_ns, rec_x, rec_air, rec_info[:, S.I_TENSION],
                rec_info[:, S.I_DIRECTION:S.I_DIRECTION + 3],
                rec_info[:, S.I_SPECIFIC_FORCE3:S.I_SPECIFIC_FORCE3 + 3],
                rec_info[:, S.I_DELTA]))
        items = []
        per_sample = _POSES + _ENV
        stage_events = self._stage_events(float(t[-1]), bool(ended))
        # a sensor message is published after the step that reached its time: after the
        # last air sample before it (the samples at t = 0 after the first)
        sensor = self._sensor_items
        sensor.sort(key=lambda it: it[1])            # stable: each sensor's order kept
        j = 0
        for k in range(len(t)):
            tk, t_ns = float(t[k]), int(ns[k])
            while k > 0 and j < len(sensor) and sensor[j][1] <= t_ns:
                items.append(sensor[j])
                j += 1
            while stage_events and stage_events[0]["t"] < tk - 1e-12:
                e = stage_events.pop(0)     # an event inside the previous air sample
                items.append(("/chute/events", int(M.stamps_ns(np.array([e["t"]]))[0]),
                              msgs.event(e["t"], e["event"],
                                         **{k_: v for k_, v in e.items()
                                            if k_ not in ("t", "event")})))
            if not self._started:
                items += [("/chute/scenario", t_ns, msgs.scenario_message()),
                          ("/chute/events", t_ns, msgs.event(tk, "start"))]
                static = msgs.tf_static_message()
                if static is not None:
                    items.append(("/tf_static", t_ns, static))
                self._started = True
            items += [(topic, t_ns, packed[topic][k]) for topic in per_sample]
            i = int(record[k])
            if i >= 0:
                items += [(topic, t_ns, packed[topic][i]) for topic in _OUTPUTS]
                if msgs.marker_due(tk):
                    info = rec_info[i]
                    items.append(("/chute/markers", t_ns, msgs.markers(
                        tk, rec_x[i], float(info[S.I_TENSION]), float(info[S.I_DELTA]))))
            if tk >= self._next_diag - 1e-9:
                items.append(("/diagnostics", t_ns, msgs.diagnostics(tk, None, "OK", "batch run", {
                    "sim_time_s": tk, "steps": int(steps[k]),
                    "real_time_factor": tk / wall[k] if wall[k] else 0.0,
                    "riser_tension_N": float(tension[k]), "altitude_m": -float(x[k, 15]),
                    "wind_source": "chute_env (batch)",
                    "riser_projection_max_m": float(projection[k])})))
                self._next_diag += 1.0
        # the rest is published after the last step: now if the run ended, else with the
        # next stretch
        if ended:
            items += sensor[j:]
            j = len(sensor)
        self._sensor_items = sensor[j:]
        for e in stage_events:
            items.append(("/chute/events", int(M.stamps_ns(np.array([e["t"]]))[0]),
                          msgs.event(e["t"], e["event"],
                                     **{k_: v for k_, v in e.items() if k_ not in ("t", "event")})))
        if ended:
            items.append(("/chute/events", int(ns[-1]), msgs.event(float(t[-1]), ended)))
        return items

    def _stage_events(self, t_last: float, ended: bool) -> list:
        """The recovery sequence's events not yet written, up to t_last (all at the end);
        each goes into the bag with its own time."""
        staging = getattr(self._sim, "staging", None)
        if staging is None:
            return []
        events = staging.events
        out = []
        while self._events_written < len(events):
            e = events[self._events_written]
            if not ended and e["t"] > t_last + 1e-12:
                break
            out.append(e)
            self._events_written += 1
        return out

    def _environment(self, t, ns, frames) -> dict:
        """{topic: [bytes]} of the environment's answers to every sample's two poses."""
        env = self.env
        times = t.tolist()
        canopy = [env.canopy_air(tk, p, q) for tk, p, q in
                  zip(times, frames.canopy.tolist(), frames.canopy_xyzw.tolist())]
        points = [env.payload_point(p, q) for p, q in
                  zip(frames.payload.tolist(), frames.payload_xyzw.tolist())]
        winds = [env.payload_wind(tk, p) for tk, p in zip(times, points)]
        # the standard atmosphere elementwise over the points: the same numbers as one
        # point at a time (tests/test_bag.py checks it)
        atmosphere = np.array(env.air_mass.atmosphere(np.array([p[2] for p in points]))).T
        zero = np.zeros((len(t), 3))
        frame = env.frame_id
        return {
            WIND_CANOPY: M.twist_with_covariance_stamped_bytes_many(
                ns, frame, np.array(canopy).reshape(-1, 3), zero, UNKNOWN_COV),
            WIND: M.twist_with_covariance_stamped_bytes_many(
                ns, frame, np.array([w for w, _ in winds]).reshape(-1, 3), zero, UNKNOWN_COV),
            GUST: M.vector3_stamped_bytes_many(
                ns, frame, np.array([g for _, g in winds]).reshape(-1, 3)),
            ATMOSPHERE: M.joint_state_bytes_many(ns, ATMOSPHERE_NAMES,
                                                 atmosphere.reshape(-1, 3)),
        }

    def close(self) -> None:
        """Write what is pending and close the bag (metadata.yaml, the MCAP summary)."""
        if not self._closed:
            self._closed = True
            try:
                self.flush()
            finally:
                self.writer.close()
