"""The node graph as real processes: topics, lockstep determinism, faults, Ctrl-C.

Each test launches the recorder, environment and dynamics nodes as separate OS
processes over DDS (``chute launch``); the launcher takes a fresh ROS_DOMAIN_ID and
localhost-only discovery, so parallel runs never hear each other.
"""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from chute_sim.bag import read_messages, topics
from chute_sim.topics import TOPICS

from conftest import CONFIG

pytestmark = [pytest.mark.slow, pytest.mark.ros]

ROOT = Path(__file__).resolve().parents[1]


def short_case(tmp_path: Path, case: str, t_max: float, **extra) -> Path:
    import yaml
    data = {"base": str(CONFIG / "cases" / f"{case}.yaml"), "integration": {"t_max_s": t_max}}
    data.update(extra)
    p = tmp_path / f"{case}_short.yaml"
    p.write_text(yaml.safe_dump(data))
    return p


def chute(*args, check=True, **kw):
    proc = subprocess.run([sys.executable, "-m", "chute_analysis.app.cli", *map(str, args)],
                          capture_output=True, text=True, cwd=ROOT, **kw)
    if check and proc.returncode != 0:
        raise AssertionError(f"chute {' '.join(map(str, args))} -> {proc.returncode}\n{proc.stderr}")
    return proc


def states(run: Path):
    rows = [(m.header.stamp.sec * 10**9 + m.header.stamp.nanosec, np.array(m.position))
            for _, _, _, m in read_messages(run, ["/chute/state"])]
    rows.sort(key=lambda r: r[0])
    return np.array([r[0] for r in rows]), np.array([r[1] for r in rows])


SENSOR_FIELDS = {
    "/chute/payload/imu": ("angular_velocity.x", "angular_velocity.y", "angular_velocity.z",
                           "linear_acceleration.x", "linear_acceleration.y",
                           "linear_acceleration.z"),
    "/chute/payload/baro": ("fluid_pressure",),
    "/chute/payload/temperature": ("temperature",),
    "/chute/payload/gnss": ("latitude", "longitude", "altitude"),
}


def sensor_values(run: Path, topic: str, fields):
    """(stamps ns, values (n, len(fields))) of a sensor topic, in stamp order."""
    import operator
    get = [operator.attrgetter(f) for f in fields]
    rows = sorted((m.header.stamp.sec * 10**9 + m.header.stamp.nanosec, [g(m) for g in get])
                  for _, _, _, m in read_messages(run, [topic]))
    return np.array([r[0] for r in rows]), np.array([r[1] for r in rows])


def test_lockstep_graph_matches_batch_run(tmp_path):
    # wind, gusts and a pendulum start: every step's air comes from the environment
    # node's answer; the batch run samples the same library at the same points and
    # times, so the two trajectories agree to round-off (1e-9 relative).
    case = short_case(tmp_path, "main_pendulum_upwind", 6.0)
    chute("simulate", case, "--out", tmp_path / "batch", "--quiet")
    proc = chute("launch", case, "--out", tmp_path / "graph", "--quiet", "--no-analysis")
    tb, xb = states(tmp_path / "batch")
    tg, xg = states(tmp_path / "graph")
    assert len(tb) == len(tg) > 90 and np.array_equal(tb, tg)   # 6 s at 16 Hz
    scale = np.maximum(np.abs(xb), 1.0)
    assert np.max(np.abs(xg - xb) / scale) < 1e-9
    # the sensors: the same samples (stamps, seeded errors) of the same trajectory, so
    # their readings agree as the states do (1e-9 relative)
    for name, fields in SENSOR_FIELDS.items():
        sb, vb = sensor_values(tmp_path / "batch", name, fields)
        sg, vg = sensor_values(tmp_path / "graph", name, fields)
        assert len(sb) > 20 and np.array_equal(sb, sg), name
        assert np.max(np.abs(vg - vb) / np.maximum(np.abs(vb), 1.0)) < 1e-9, name
    # a fix is logged when it is published, latency_s (0.12 s) after its stamp, in both
    logged = [sorted(t for _, t, _, _ in read_messages(run, ["/chute/payload/gnss"]))
              for run in (tmp_path / "batch", tmp_path / "graph")]
    stamps, _ = sensor_values(tmp_path / "batch", "/chute/payload/gnss", ())
    assert logged[0] == logged[1] == (stamps + 120_000_000).tolist()
    summary = json.loads((tmp_path / "graph" / "summary.json").read_text())
    assert summary["status"] == "complete" and summary["air_input"]["fallback_steps"] == 0
    # the launch says which domain it took, and writes only documented summary keys
    from chute_sim.summary import undocumented
    assert proc.stderr.splitlines()[0].startswith(
        f"chute launch: ROS_DOMAIN_ID={summary['ros_domain_id']}, "
        "ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST (lockstep)")
    assert undocumented(summary) == []
    assert proc.stdout.strip().endswith(
        "air from environment: 194 accepted, 0 refused, fallback 0 of 97 samples (0.0 %) -> "
        f"{tmp_path / 'graph'}")                  # 97 samples, two answers each


def test_lockstep_graph_applies_the_gust_impulses_of_the_physical_formulation(tmp_path):
    # model.consistency: physical with gust steps every 2 s: the apparent mass's impulse
    # m1A du at each step (docs/model.md, "The physical formulation"). The dynamics node
    # takes du from the scenario's air model, as the batch loop does, so the graph is the
    # batch run to round-off (1e-9), and the impulses are there: the run leaves the
    # report formulation's by more than 1e-3 (m/s, rad/s) after the first step.
    gust = {"gust": {"period_s": 2.0}}
    (tmp_path / "physical").mkdir()
    (tmp_path / "report").mkdir()
    case = short_case(tmp_path / "physical", "main_pendulum_upwind", 5.0,
                      model={"consistency": "physical"}, environment=gust)
    report = short_case(tmp_path / "report", "main_pendulum_upwind", 5.0, environment=gust)
    chute("simulate", case, "--out", tmp_path / "batch", "--quiet")
    chute("simulate", report, "--out", tmp_path / "report_run", "--quiet")
    chute("launch", case, "--out", tmp_path / "graph", "--quiet", "--no-analysis")
    tb, xb = states(tmp_path / "batch")
    tg, xg = states(tmp_path / "graph")
    _, xr = states(tmp_path / "report_run")
    assert len(tb) == len(tg) > 70 and np.array_equal(tb, tg)   # 5 s at 16 Hz
    scale = np.maximum(np.abs(xb), 1.0)
    assert np.max(np.abs(xg - xb) / scale) < 1e-9
    assert np.max(np.abs(xb - xr)) > 1e-3
    summary = json.loads((tmp_path / "graph" / "summary.json").read_text())
    assert summary["status"] == "complete" and "air_changes_missing" not in summary


def test_launched_graph_publishes_every_topic_with_its_type(tmp_path):
    case = short_case(tmp_path, "main_pendulum_upwind", 4.0)
    chute("launch", case, "--out", tmp_path / "run", "--quiet", "--no-analysis")
    found = topics(tmp_path / "run")
    expected = {n: t.msgtype for n, t in TOPICS.items() if t.publisher != "analysis"}
    for name, msgtype in expected.items():
        assert name in found and found[name][0] == msgtype, name
    # the bag's QoS is what its publishers offered, one profile each, as Jazzy records
    import yaml
    info = yaml.safe_load((tmp_path / "run" / "bag" / "metadata.yaml").read_text())
    info = info["rosbag2_bagfile_information"]
    assert info["ros_distro"] == "jazzy"
    qos = {t["topic_metadata"]["name"]: t["topic_metadata"]["offered_qos_profiles"]
           for t in info["topics_with_message_count"]}
    assert [(q["durability"], q["history"], q["depth"]) for q in qos["/chute/scenario"]] == \
        [("transient_local", "unknown", 0)]
    assert len(qos["/diagnostics"]) == 2          # the dynamics and the environment
    assert all(q["reliability"] == "reliable" for q in qos["/chute/payload/pose"])
    steps = round(4.0 / 0.0625) + 1            # poses at every air sample, t = 0 .. 4 s
    outputs = round(4.0 / 0.0625) + 1          # state and odometry at every output time
    assert found["/chute/payload/pose"][1] == steps
    assert found["/chute/env/wind"][1] == steps
    assert found["/chute/state"][1] == outputs
    # the sensors at their default rates (100, 25, 5 Hz), t = 0 .. 4 s; /tf per state and
    # /tf_static once, written by the recorder
    assert found["/chute/payload/imu"][1] == 401
    assert found["/chute/payload/baro"][1] == found["/chute/payload/temperature"][1] == 101
    assert found["/chute/payload/gnss"][1] == 21
    assert found["/tf"][1] == outputs and found["/tf_static"][1] == 1
    assert found["/chute/scenario"][1] == 1
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summary["status"] == "complete" and summary["end_reason"] == "t_max"
    # the dynamics' high-rate topics came through its feed (chute_common.feed), every
    # message it published on them, and the feed was deleted once read whole
    from chute_common.feed import DYNAMICS_TOPICS, ENVIRONMENT_TOPICS
    stats = json.loads((tmp_path / "run" / "logs" / "recorder.json").read_text())
    published = summary["published"]
    assert stats["feed"]["records"] == sum(published[t] for t in DYNAMICS_TOPICS) > 900
    assert stats["feed"]["torn_bytes"] == 0 and stats["feed"]["problem"] is None
    assert all(found[t][1] == published[t] for t in DYNAMICS_TOPICS), \
        {t: (found[t][1], published[t]) for t in DYNAMICS_TOPICS}
    assert not (tmp_path / "run" / "logs" / "dynamics.feed").exists()
    # and only through it: no fed topic taken over DDS as well (the feed node's publisher
    # not yet named in the graph was once taken for another node's)
    assert stats["fed_topics_over_dds"] == []
    # and the environment's answers through its own: one of each topic per pose it was
    # sent, every one in the bag (the dynamics accepted both winds of every step)
    env = stats["environment_feed"]
    assert env["records"] == 4 * steps and env["torn_bytes"] == 0 and env["problem"] is None
    assert env["parts"] == [str(tmp_path / "run.partial" / "logs" / "environment.feed")]
    assert all(found[t][1] == steps for t in ENVIRONMENT_TOPICS), \
        {t: found[t][1] for t in ENVIRONMENT_TOPICS}
    assert summary["air_input"]["accepted"] == 2 * steps
    assert not (tmp_path / "run" / "logs" / "environment.feed").exists()


def test_the_launched_analysis_takes_every_state_from_the_dynamics_feed(tmp_path):
    """chute launch hands the analysis node /chute/state through the dynamics' feed
    (chute_common.feed), not DDS: its tables are, to the last bit, those of the bag's
    states pushed one by one through the node's own path (OnlineLinearizer), at every
    analysis time of the scenario; a state missed or out of order changes the
    ripple-filtered reference."""
    from chute_analysis.node import AnalysisTimes
    from chute_analysis.stability.ripple import RIPPLE_FILTERED, OnlineLinearizer
    from chute_common.ros import joint_state_from_cdr
    from chute_sim.dynamics import STATE_NAMES, Model
    from chute_sim.frames import e_to_map
    from chute_sim.scenario import load_scenario
    from chute_sim.topics import AIR_NAMES
    from rosbags.rosbag2 import Reader
    case = short_case(tmp_path, "main_pendulum", 6.0)
    chute("launch", case, "--out", tmp_path / "run", "--quiet")
    got = json.loads((tmp_path / "run" / "linearization.json").read_text())["linearization"]
    sc = load_scenario(case)
    lin = OnlineLinearizer(Model(sc.model), sc.analysis.perturbation, RIPPLE_FILTERED)
    times = AnalysisTimes(sc.analysis.every_s, sc.analysis.times_s)
    with Reader(tmp_path / "run" / "bag") as r:
        conns = [c for c in r.connections if c.topic == "/chute/state"]
        raw = [bytes(d) for _, _, d in r.messages(connections=conns)]
    want = []
    for data in raw:
        stamp, names, v = joint_state_from_cdr(data)
        a = v[[names.index(n) for n in AIR_NAMES]].tolist()
        lin.push(stamp / 1e9, v[[names.index(n) for n in STATE_NAMES]],
                 (e_to_map(a[0:3]), e_to_map(a[3:6])))
        if times.wanted(stamp):
            lin.request()
        want += [t.to_dict() for t in lin.ready()]
    want += [t.to_dict() for t in lin.flush()]
    assert len(raw) == 6 * 16 + 1 and len(got) == 7          # t = 0, 1, ..., 6 s
    assert json.loads(json.dumps(want)) == got


def _launch_in_background(case, out, *extra):
    return subprocess.Popen([sys.executable, "-m", "chute_analysis.app.cli", "launch", str(case),
                             "--out", str(out), "--quiet", "--no-analysis", *extra],
                            cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _wait_for_progress(out: Path, t_sim: float, timeout=60.0):
    """Wait until the dynamics reported simulated time t_sim (its progress log)."""
    log = out.with_name(out.name + ".partial") / "logs" / "dynamics.log"
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if log.exists():
            for line in log.read_text().splitlines():
                if line.startswith("{") and json.loads(line).get("t", 0) >= t_sim:
                    return
        time.sleep(0.1)
    raise AssertionError(f"the run never reached t = {t_sim} s")


def test_killing_the_environment_leaves_the_dynamics_on_its_fallback(tmp_path):
    case = short_case(tmp_path, "main_pendulum_upwind", 12.0)
    out = tmp_path / "run"
    proc = _launch_in_background(case, out, "--mode", "realtime", "--rtf", "4")
    _wait_for_progress(out, 2.0)
    pids = json.loads((out.with_name("run.partial") / "logs" / "pids.json").read_text())
    os.kill(pids["environment"], signal.SIGKILL)
    assert proc.wait(timeout=120) == 4
    _, stderr = proc.communicate()
    summary = json.loads((out / "summary.json").read_text())
    # the environment's death does not stop the run: it flies to its end on the fallback,
    # names the dead node, and (10 of 12 s on fallback air, above the 1 % the scenario
    # allows) ends degraded, saying why in its last line
    assert summary["status"] == "degraded" and summary["end_reason"] == "t_max"
    assert summary["nodes_died_during_run"] == {"environment": -signal.SIGKILL}
    air = summary["air_input"]
    assert air["fallback_steps"] > 0 and air["fallback_share_pct"] > 50.0
    assert "no fresh wind answer from t = " in summary["message"]
    assert summary["message"].endswith("to 12.000 s (1 gap, this the longest; an answer is "
                                       "used for air_input.max_age_s = 1 s)")
    assert summary["message"] in stderr.strip().splitlines()[-1]
    warned = [s for _, _, _, m in read_messages(out, ["/diagnostics"]) for s in m.status
              if s.name == "chute: dynamics" and s.level == 1 and "fallback" in s.message]
    assert warned, "no WARN diagnostics naming the fallback"


def test_ctrl_c_during_a_run_leaves_a_bag_read_to_its_last_message(tmp_path):
    case = short_case(tmp_path, "main_pendulum_upwind", 60.0)
    out = tmp_path / "run"
    proc = _launch_in_background(case, out, "--mode", "realtime", "--rtf", "2")
    _wait_for_progress(out, 3.0)
    proc.send_signal(signal.SIGINT)
    code = proc.wait(timeout=120)
    assert code == 130
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "interrupted"
    # one signal name: the console's, the summary's and the bag's interrupted event
    events = [json.loads(m.data) for _, _, _, m in read_messages(out, ["/chute/events"])]
    assert events[-1]["event"] == "interrupted" and events[-1]["signal"] == "SIGINT"
    assert summary["message"] == "stopped by SIGINT"
    # rosbags reads every message; the last /clock is close to where the run stopped
    clocks = [m.clock.sec + 1e-9 * m.clock.nanosec for _, _, _, m in read_messages(out, ["/clock"])]
    assert clocks and clocks[-1] >= 3.0
    assert summary["bag_messages"]["/clock"] == len(clocks)
    # and the independent mcap reader sees the same count
    from mcap.reader import make_reader
    with open(next((out / "bag").glob("*.mcap")), "rb") as fh:
        n = sum(1 for _, ch, _ in make_reader(fh).iter_messages() if ch.topic == "/clock")
    assert n == len(clocks)


def test_a_hand_written_publisher_can_replace_the_environment(tmp_path):
    # a "live estimator": answers each payload pose with a constant 7 m/s east wind
    script = tmp_path / "my_wind.py"
    script.write_text('''
import sys, rclpy
from rclpy.node import Node
from geometry_msgs.msg import PoseStamped, TwistWithCovarianceStamped
rclpy.init()
n = Node("my_wind")
pub = n.create_publisher(TwistWithCovarianceStamped, "/chute/env/wind", 100)
def answer(pose):
    m = TwistWithCovarianceStamped()
    m.header = pose.header
    m.twist.twist.linear.x = 7.0
    m.twist.covariance[0] = -1.0
    pub.publish(m)
n.create_subscription(PoseStamped, "/chute/payload/pose", answer, 100)
try:
    rclpy.spin(n)
except Exception:
    pass
''')
    domain = 150 + os.getpid() % 50
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    helper = subprocess.Popen([sys.executable, str(script)], env=env)
    try:
        # relative_added_mass needs the air's own change, which a foreign wind source
        # does not give: the run must say so (air_changes_missing), not drop it silently
        case = short_case(tmp_path, "main_pendulum", 3.0,
                          model={"consistency": ["relative_added_mass"]})
        chute("launch", case, "--out", tmp_path / "run", "--quiet", "--no-env", "--no-analysis",
              "--domain-id", domain, "--wait-for", "my_wind")
    finally:
        helper.send_signal(signal.SIGINT)
        helper.wait(timeout=30)
    t, x = states(tmp_path / "run")
    names = json.loads(next(m for _, _, _, m in read_messages(tmp_path / "run", ["/chute/scenario"])).data
                       )["derived"]["state_names"]
    air = x[:, [names.index(n) for n in ("air1.east", "air1.north", "air3.east", "air3.north")]]
    # only /chute/env/wind is published: both bodies get it, as the report does
    np.testing.assert_array_equal(air, np.tile([7.0, 0.0, 7.0, 0.0], (len(t), 1)))
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    # every air sample that a step follows lacked it, but the first (no previous sample):
    # all of them but the one at t = 0 and the one at the end (t_max, no step after it)
    assert summary["air_changes_missing"] == summary["air_input"]["air_samples"] - 2 > 40
