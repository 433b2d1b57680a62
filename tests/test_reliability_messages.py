"""Malformed messages: the nodes refuse them, count them, report them and go on.

A hostile node (``ATTACKER``) joins a launched lockstep graph and publishes on the
dynamics' wind topics messages with NaN and inf velocities, velocities above 150 m/s,
the wrong ``frame_id``, stamps an hour in the future and 10 s in the past, first in
rounds and then in a 10 kHz burst; beside them, topics under ``/chute/`` of a type the
recorder does not expect (std_msgs/Int32), of a type it can import but not store
(nav_msgs/Goals, unknown to the rosbags Jazzy type store) and of a type it cannot
import (stereo_msgs, hidden from the graph's processes). The analysis node, alone, gets
JointStates with missing names, wrong lengths, NaN and reordered names.
"""
from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys

import numpy as np
import pytest

from chute_sim.bag import read_messages
from chute_analysis.app.launch import reserve_domain

from conftest import ROOT
from test_graph import chute, short_case, states

pytestmark = [pytest.mark.slow, pytest.mark.ros]

KINDS = ("nan", "inf", "too_fast", "wrong_frame", "future", "past")
# AirInput.counts key of each kind; a stamp older than the air held is "late"
REASON = {"nan": "non_finite", "inf": "non_finite", "too_fast": "too_fast",
          "wrong_frame": "wrong_frame", "future": "future", "past": "late"}

ATTACKER = r'''
import json, math, signal, sys, time
import rclpy
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions
from geometry_msgs.msg import TwistWithCovarianceStamped
from rosgraph_msgs.msg import Clock

cfg = json.loads(sys.argv[1])
stop = []
for s in (signal.SIGINT, signal.SIGTERM):
    signal.signal(s, lambda n, f: stop.append(n))
rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
node = rclpy.create_node("chute_attacker")
# keep-all and reliable: every message sent is delivered, so it can be counted
qos = QoSProfile(depth=100, history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE)
wind = {t: node.create_publisher(TwistWithCovarianceStamped, t, qos)
        for t in ("/chute/env/wind", "/chute/env/wind/canopy")}
odd = {}
for topic, msgtype in cfg["odd_types"].items():
    pkg, _, name = msgtype.split("/")
    odd[topic] = node.create_publisher(getattr(__import__(pkg + ".msg", fromlist=[name]), name),
                                       topic, qos)
# a volatile message reaches only the readers matched when it is sent: wait until the
# dynamics and the recorder hear every topic; only then subscribe to /clock, which is
# what the dynamics (--wait-for chute_attacker) waits for before its run starts
pubs = {**wind, **odd}
deadline = time.monotonic() + 60
while not stop and time.monotonic() < deadline and any(
        pubs[t].get_subscription_count() < n for t, n in cfg["subscribers"].items()):
    rclpy.spin_once(node, timeout_sec=0.05)
clock = []
node.create_subscription(Clock, "/clock",
                         lambda m: clock.append(m.clock.sec * 10**9 + m.clock.nanosec), 100)
sent = {t: {} for t in (*wind, *odd)}

def send(topic, kind, now_ns):
    m = TwistWithCovarianceStamped()
    stamp, v, frame = now_ns, (3.0, 1.0, 0.0), "map"
    if kind == "nan": v = (math.nan, 0.0, 0.0)
    elif kind == "inf": v = (0.0, math.inf, -math.inf)
    elif kind == "too_fast": v = (150.5, 10.0, 0.0)
    elif kind == "wrong_frame": frame = "base_link"
    elif kind == "future": stamp = now_ns + 3600 * 10**9
    elif kind == "past": stamp = now_ns - 10 * 10**9
    m.header.stamp.sec, m.header.stamp.nanosec = divmod(stamp, 10**9)
    m.header.frame_id = frame
    m.twist.twist.linear.x, m.twist.twist.linear.y, m.twist.twist.linear.z = v
    wind[topic].publish(m)
    sent[topic][kind] = sent[topic].get(kind, 0) + 1

burst = ["nan", "too_fast", "wrong_frame", "future"]
phase = "wait"
while not stop:
    rclpy.spin_once(node, timeout_sec=0.002)
    if not clock or phase == "done":
        continue
    now = clock[-1]
    if phase == "wait" and now >= cfg["attack_after_s"] * 10**9:
        phase, t0 = "rounds", time.monotonic()
    if phase == "rounds":                     # one of each kind on each topic, 50 Hz wall
        for topic in wind:
            for kind in cfg["kinds"]:
                send(topic, kind, now)
        for topic, pub in odd.items():
            pub.publish(pub.msg_type())
            sent[topic]["odd"] = sent[topic].get("odd", 0) + 1
        time.sleep(0.02)
        if time.monotonic() - t0 > cfg["rounds_s"]:
            phase, t1, n = "burst", time.monotonic(), 0
    elif phase == "burst":                    # paced at burst_hz, both topics
        elapsed = time.monotonic() - t1
        while n < elapsed * cfg["burst_hz"]:
            send(("/chute/env/wind", "/chute/env/wind/canopy")[n % 2], burst[n % 4], now)
            n += 1
        if elapsed >= cfg["burst_s"]:
            phase, sent["burst_rate_hz"] = "done", n / elapsed
for pub in (*wind.values(), *odd.values()):
    pub.wait_for_all_acked(rclpy.duration.Duration(seconds=2.0))
with open(cfg["out"], "w") as fh:
    json.dump(sent, fh)
node.destroy_node()
rclpy.try_shutdown()
'''

ODD_TYPES = {"/chute/odd": "std_msgs/msg/Int32",          # recorded as it is
             "/chute/goals": "nav_msgs/msg/Goals",         # importable, not storable
             "/chute/stereo": "stereo_msgs/msg/DisparityImage"}   # not importable there


@pytest.fixture(scope="module")
def attacked(tmp_path_factory):
    """One lockstep graph run under attack, and the batch run of the same case."""
    tmp = tmp_path_factory.mktemp("attacked")
    # 60 s of simulated time, ~4 s of wall time: the attack (~1 s) ends well before the
    # run, so every message it sent has been delivered and counted when the run ends
    case = short_case(tmp, "main_pendulum_upwind", 60.0)
    shadow = tmp / "shadow" / "stereo_msgs"
    shadow.mkdir(parents=True)
    (shadow / "__init__.py").write_text("raise ImportError('hidden from the graph')\n")
    script = tmp / "attacker.py"
    script.write_text(ATTACKER)
    domain, lock = reserve_domain(None)       # held, so no other launch takes it
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    cfg = {"attack_after_s": 1.0, "rounds_s": 0.5, "burst_hz": 10_000, "burst_s": 0.3,
           "kinds": KINDS, "odd_types": ODD_TYPES, "out": str(tmp / "sent.json"),
           # the dynamics' input node and the recorder; the recorder alone on /chute/odd
           "subscribers": {"/chute/env/wind": 2, "/chute/env/wind/canopy": 2, "/chute/odd": 1}}
    attacker = subprocess.Popen([sys.executable, str(script), json.dumps(cfg)], env=env)
    try:
        chute("simulate", case, "--out", tmp / "batch", "--quiet")
        graph_env = dict(os.environ, PYTHONPATH=os.pathsep.join(
            [str(tmp / "shadow"), os.environ.get("PYTHONPATH", "")]))
        chute("launch", case, "--out", tmp / "graph", "--quiet", "--no-analysis",
              "--domain-id", domain, "--wait-for", "chute_attacker", env=graph_env)
    finally:
        attacker.send_signal(signal.SIGINT)
        attacker.wait(timeout=30)
        lock.close()
    summary = json.loads((tmp / "graph" / "summary.json").read_text())
    return {"batch": tmp / "batch", "graph": tmp / "graph", "summary": summary,
            "sent": json.loads((tmp / "sent.json").read_text())}


def _wind_sent(sent, kind=None):
    return sum(n for t in ("/chute/env/wind", "/chute/env/wind/canopy")
               for k, n in sent[t].items() if kind is None or REASON[k] == kind)


def test_garbage_on_the_wind_topics_changes_nothing_in_a_lockstep_run(attacked):
    # every refused message is ignored and no good answer is pushed out by the flood:
    # the attacked lockstep run is the batch run, to the bit
    tb, xb = states(attacked["batch"])
    tg, xg = states(attacked["graph"])
    assert len(tg) == 961 and np.array_equal(tb, tg)      # 60 s at 16 Hz
    assert np.array_equal(xb, xg) and np.all(np.isfinite(xg))
    s = attacked["summary"]
    assert s["status"] == "complete" and s["air_input"]["fallback_steps"] == 0
    assert s["air_input"]["accepted"] == 2 * 961       # the environment's two answers a step
    assert attacked["sent"]["burst_rate_hz"] > 9_000


def test_every_refused_wind_message_is_counted_by_reason(attacked, record_property):
    counts, sent = attacked["summary"]["air_input"], attacked["sent"]
    for reason in set(REASON.values()):
        assert counts[reason] == _wind_sent(sent, reason), reason
    record_property("wind_tried", _wind_sent(sent))
    record_property("wind_refused", sum(counts[r] for r in set(REASON.values())))


def test_refusals_are_reported_in_diagnostics_and_logged_at_a_throttled_rate(attacked):
    last = None
    for _, _, _, m in read_messages(attacked["graph"], ["/diagnostics"]):
        for status in m.status:
            if status.name == "chute: dynamics":
                last = status
    values = {kv.key: kv.value for kv in last.values}
    counts = attacked["summary"]["air_input"]
    assert last.level == 1 and "refused" in last.message          # WARN
    reasons = ("accepted", "non_finite", "too_fast", "wrong_frame", "future", "late",
               "fallback_steps")
    assert all(int(values[f"air_{r}"]) == counts[r] for r in reasons)
    log = (attacked["graph"] / "logs" / "dynamics.log").read_text()
    refused_lines = [line for line in log.splitlines() if "refused" in line]
    # the node warns at most every 2 s (throttled), not once per message
    wall = attacked["summary"]["wall_time_s"]
    assert 1 <= len(refused_lines) <= wall / 2.0 + 2
    assert len(refused_lines) < _wind_sent(attacked["sent"]) / 100
    assert "Traceback" not in log


def test_the_recorder_keeps_every_message_and_skips_types_it_cannot_store(attacked,
                                                                         record_property):
    s, sent = attacked["summary"], attacked["sent"]
    rec = json.loads((attacked["graph"] / "logs" / "recorder.json").read_text())
    assert s["node_exit_codes"]["recorder"] == 0
    # every answer of the environment and every message of the attacker, even at 10 kHz
    for topic in ("/chute/env/wind", "/chute/env/wind/canopy"):
        assert rec["messages"][topic] == 961 + sum(sent[topic].values()), topic
    assert rec["messages"]["/chute/odd"] == sent["/chute/odd"]["odd"]
    # the attacker's wind topics, fed by the environment, taken over DDS too; no other
    assert rec["fed_topics_over_dds"] == ["/chute/env/wind", "/chute/env/wind/canopy"]
    assert rec["skipped_topics"] == {t: ODD_TYPES[t] for t in ("/chute/goals", "/chute/stereo")}
    # and the dynamics' own topics arrive whole: what it published is what was recorded
    for topic, n in s["published"].items():
        if topic != "/diagnostics":         # shared with the environment node
            assert rec["messages"][topic] == n, topic
    record_property("odd_types_tried", sum(sum(sent[t].values()) for t in ODD_TYPES))
    record_property("odd_types_recorded", rec["messages"]["/chute/odd"])
    record_property("odd_types_skipped", sum(sum(sent[t].values()) for t in rec["skipped_topics"]))
    record_property("messages_lost", sum(
        961 + sum(sent[t].values()) - rec["messages"][t]
        for t in ("/chute/env/wind", "/chute/env/wind/canopy")) + sum(
        n - rec["messages"][t] for t, n in s["published"].items() if t != "/diagnostics"))


ODD_STATES = r'''
import json, math, signal, sys, time
import rclpy
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from diagnostic_msgs.msg import DiagnosticArray
from sensor_msgs.msg import JointState

cfg = json.loads(sys.argv[1])
rclpy.init()
node = rclpy.create_node("chute_odd_states")
qos = QoSProfile(depth=100, history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE)
pub = node.create_publisher(JointState, "/chute/state", qos)
seen = []
diag = node.create_subscription(DiagnosticArray, "/diagnostics", lambda m: seen.extend(
    {kv.key: kv.value for kv in s.values} for s in m.status if s.name == "chute: analysis"), 100)
deadline = time.monotonic() + 30        # matched both ways: states out, diagnostics in
while (pub.get_subscription_count() == 0 or diag.get_publisher_count() == 0) \
        and time.monotonic() < deadline:
    rclpy.spin_once(node, timeout_sec=0.05)
time.sleep(0.2)
for t, names, position in cfg["states"]:
    m = JointState()
    m.header.stamp.sec, m.header.stamp.nanosec = int(t), 0
    m.name, m.position = names, [float(v) for v in position]
    pub.publish(m)
pub.wait_for_all_acked(rclpy.duration.Duration(seconds=5.0))
deadline = time.monotonic() + 30        # one diagnostics per linearization
while len(seen) < cfg["linearizations"] and time.monotonic() < deadline:
    rclpy.spin_once(node, timeout_sec=0.05)
with open(cfg["out"], "w") as fh:
    json.dump(seen, fh)
'''


def test_the_analysis_node_refuses_odd_states_and_goes_on(tmp_path, record_property):
    case = short_case(tmp_path, "main_pendulum", 2.0)
    chute("simulate", case, "--out", tmp_path / "batch", "--quiet")
    state = next(m for _, _, _, m in read_messages(tmp_path / "batch", ["/chute/state"]))
    names, x = list(state.name), [float(v) for v in state.position]
    reordered = list(zip(names, x))[::-1]
    nan = list(x)
    nan[3] = math.nan
    # stamps on whole seconds: the scenario linearizes every 1 s (analysis.every_s)
    odd = [(1, names[:-1], x[:-1]),                   # a name missing
           (2, names, x[:-2]),                        # fewer values than names
           (3, names, nan),                           # NaN
           (4, [], [])]                               # empty
    good = [(5, names, x),
            (6, [n for n, _ in reordered], [v for _, v in reordered]),   # same state
            (7, names, x)]
    domain, lock = reserve_domain(None)
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    out = tmp_path / "linearization.json"
    analysis = subprocess.Popen(
        [sys.executable, "-m", "chute_analysis.node", "--ros-args", "-p", f"scenario:={case}",
         "-p", f"output_path:={out}"], cwd=ROOT, env=env, stderr=subprocess.PIPE, text=True)
    script = tmp_path / "odd_states.py"
    script.write_text(ODD_STATES)
    try:
        subprocess.run([sys.executable, str(script), json.dumps(
            {"states": odd + good, "linearizations": len(good), "out": str(tmp_path / "seen.json")})],
            env=env, check=True, timeout=90)
    finally:
        analysis.send_signal(signal.SIGTERM)
        _, stderr = analysis.communicate(timeout=30)
        lock.close()
    assert analysis.returncode == 0 and "Traceback" not in stderr
    result = json.loads(out.read_text())
    assert result["refused"] == len(odd)
    assert [r["t"] for r in result["linearization"]] == [5.0, 6.0, 7.0]
    # the reordered state is read by its names: the same eigenvalues as in order
    eig = [r["eigenvalues"] for r in result["linearization"]]
    assert eig[0] == eig[1] == eig[2]
    seen = json.loads((tmp_path / "seen.json").read_text())
    assert seen[-1]["refused"] == str(len(odd)) and seen[-1]["linearizations"] == "3"
    assert len([line for line in stderr.splitlines() if "WARN" in line]) <= 2   # throttled
    record_property("states_tried", len(odd))
    record_property("states_refused", result["refused"])
    record_property("states_analysed", len(result["linearization"]))
