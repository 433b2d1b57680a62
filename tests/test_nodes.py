"""The nodes one at a time: the environment node's answers, its refusals, and the
dynamics node's parameter ranges.

Each test starts the node as its own process and talks to it from a probe process
(a short rclpy script), both on a private ROS_DOMAIN_ID with localhost discovery.
"""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from chute_env.node import environment_from_scenario

from conftest import CONFIG

pytestmark = [pytest.mark.slow, pytest.mark.ros]

ROOT = Path(__file__).resolve().parents[1]
CASE = CONFIG / "cases" / "main_pendulum_upwind.yaml"


def ros_env(offset: int) -> dict:
    domain = 60 + (os.getpid() + offset) % 40
    return dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")


def start_node(module: str, params: dict, env: dict, tmp: Path, name: str):
    import yaml
    f = tmp / f"{name}.yaml"
    f.write_text(yaml.safe_dump({name: {"ros__parameters": params}}))
    return subprocess.Popen([sys.executable, "-m", module, "--ros-args", "--params-file", str(f)],
                            env=env, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE)


def probe(script: str, env: dict, timeout=90) -> dict:
    """Run an rclpy script that prints one JSON line; return it."""
    proc = subprocess.run([sys.executable, "-c", textwrap.dedent(script)], env=env, cwd=ROOT,
                          capture_output=True, text=True, timeout=timeout)
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout.strip().splitlines()[-1])


PROBE_HEAD = """
import json, math, sys, time
import rclpy
from rclpy.node import Node
from geometry_msgs.msg import PoseStamped, TwistWithCovarianceStamped
from diagnostic_msgs.msg import DiagnosticArray
rclpy.init()
n = Node("probe")
pub = n.create_publisher(PoseStamped, "/chute/payload/pose", 10)
got, diags = [], []
n.create_subscription(TwistWithCovarianceStamped, "/chute/env/wind", got.append, 10)
n.create_subscription(DiagnosticArray, "/diagnostics", diags.append, 10)
deadline = time.time() + 30
while (pub.get_subscription_count() == 0 or n.count_publishers("/chute/env/wind") == 0) \\
        and time.time() < deadline:
    rclpy.spin_once(n, timeout_sec=0.05)
time.sleep(0.5)
def pose(t_ns, x, y, z, q=(0.0, 0.0, 0.0, 1.0), frame="map"):
    m = PoseStamped()
    m.header.frame_id = frame
    m.header.stamp.sec, m.header.stamp.nanosec = divmod(t_ns, 10**9)
    m.pose.position.x, m.pose.position.y, m.pose.position.z = x, y, z
    m.pose.orientation.x, m.pose.orientation.y, m.pose.orientation.z, m.pose.orientation.w = q
    return m
def wait(pred, secs=5.0):
    end = time.time() + secs
    while not pred() and time.time() < end:
        rclpy.spin_once(n, timeout_sec=0.05)
"""


def test_environment_answers_a_pose_with_the_wind_there_and_its_stamp(tmp_path):
    env = ros_env(1)
    node = start_node("chute_env.node", {"scenario": str(CASE)}, env, tmp_path, "chute_environment")
    try:
        out = probe(PROBE_HEAD + """
pub.publish(pose(16_250_000_000, 10.0, -3.0, 120.0))
wait(lambda: len(got) >= 1)
m = got[0]
v = m.twist.twist.linear
print(json.dumps({"n": len(got), "stamp": m.header.stamp.sec * 10**9 + m.header.stamp.nanosec,
                  "frame": m.header.frame_id, "v": [v.x, v.y, v.z],
                  "cov0": m.twist.covariance[0]}))
""", env)
    finally:
        node.send_signal(signal.SIGINT)
        node.wait(timeout=30)
    # one answer, the request's stamp, the library's air at that point and time
    expect = environment_from_scenario(CASE).air_mass.velocity_at(10.0, -3.0, 120.0, 16.25)
    assert out["n"] == 1 and out["stamp"] == 16_250_000_000 and out["frame"] == "map"
    assert out["v"] == pytest.approx(expect, abs=1e-12)
    assert out["cov0"] == -1.0                      # "unknown", the mavros convention


def test_environment_refuses_malformed_poses_counts_them_and_keeps_answering(tmp_path):
    env = ros_env(2)
    node = start_node("chute_env.node", {"scenario": str(CASE)}, env, tmp_path, "chute_environment")
    try:
        out = probe(PROBE_HEAD + """
bad = [pose(1_000_000_000, math.nan, 0.0, 100.0), pose(1_000_000_000, 0.0, 0.0, math.inf),
       pose(1_000_000_000, 0.0, 0.0, 100.0, q=(0.0, 0.0, 0.0, 2.0)),
       pose(1_000_000_000, 0.0, 0.0, 100.0, frame="odom"),
       pose(1_000_000_000, 0.0, 0.0, -9.0e5)]
for m in bad:
    pub.publish(m)
pub.publish(pose(2_000_000_000, 0.0, 0.0, 100.0))
wait(lambda: len(got) >= 1)
wait(lambda: any(s.name == "chute: environment" and dict((k.key, k.value) for k in s.values).get("refused") == "5"
                 for d in diags for s in d.status), secs=5.0)
refused = [dict((k.key, k.value) for k in s.values) for d in diags for s in d.status
           if s.name == "chute: environment"]
print(json.dumps({"answers": [g.header.stamp.sec for g in got], "diag": refused[-1] if refused else {}}))
""", env)
        alive = node.poll() is None
    finally:
        node.send_signal(signal.SIGINT)
        node.wait(timeout=30)
    assert alive
    assert out["answers"] == [2]                    # only the good pose was answered
    assert out["diag"]["refused"] == "5" and out["diag"]["answered"] == "1"


def test_dynamics_refuses_a_real_time_factor_out_of_range(tmp_path):
    env = ros_env(3)
    node = start_node("chute_sim.node", {"scenario": str(CASE), "mode": "realtime",
                                          "real_time_factor": 0.05, "wait_for_subscribers_s": 0.0},
                      env, tmp_path, "chute_dynamics")
    try:
        out = probe("""
import json, time, rclpy
from rclpy.node import Node
from rcl_interfaces.srv import SetParameters, DescribeParameters
from rcl_interfaces.msg import Parameter, ParameterValue, ParameterType
rclpy.init()
n = Node("probe")
def call(srv, name, req):
    c = n.create_client(srv, name)
    assert c.wait_for_service(timeout_sec=30)
    f = c.call_async(req)
    rclpy.spin_until_future_complete(n, f, timeout_sec=30)
    return f.result()
def setp(v):
    req = SetParameters.Request()
    req.parameters = [Parameter(name="real_time_factor",
                                value=ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=v))]
    return call(SetParameters, "/chute_dynamics/set_parameters", req).results[0]
too_big, ok = setp(5000.0), setp(2.0)
d = call(DescribeParameters, "/chute_dynamics/describe_parameters",
         DescribeParameters.Request(names=["real_time_factor", "mode"])).descriptors
print(json.dumps({"too_big": [too_big.successful, too_big.reason], "ok": ok.successful,
                  "range": [d[0].floating_point_range[0].from_value, d[0].floating_point_range[0].to_value],
                  "desc": d[0].description, "mode_ro": d[1].read_only}))
""", env)
    finally:
        node.send_signal(signal.SIGINT)
        node.wait(timeout=30)
    assert out["too_big"][0] is False and "1000" in out["too_big"][1]
    assert out["ok"] is True
    assert out["range"] == [0.01, 1000.0] and "real" in out["desc"]
    assert out["mode_ro"] is True


def run_node_process(module: str, params: list, env: dict, timeout=90):
    """Run a node with ``-p name:=value`` arguments to its end; (exit status, stderr)."""
    args = [a for p in params for a in ("-p", p)]
    proc = subprocess.run([sys.executable, "-m", module, "--ros-args", *args], env=env,
                          cwd=ROOT, capture_output=True, text=True, timeout=timeout)
    return proc.returncode, proc.stderr


@pytest.mark.parametrize("module, params, words", [
    ("chute_sim.node", ["real_time_factor:=5000.0"],
     "real_time_factor = 5000.0 (must be in [0.01, 1000])"),
    ("chute_sim.node", ["real_time_factor:=fast"], "real_time_factor = 'fast' (must be a number)"),
    ("chute_sim.node", ["mode:=quick"], "mode = 'quick' (must be one of lockstep, realtime, free)"),
    ("chute_sim.node", ["wait_for_subscribers_s:=-1"],
     "wait_for_subscribers_s = -1.0 (must be in [0, 600])"),
    ("chute_sim.node", ["progress:=3"], "progress = 3 (must be true or false)"),
    ("chute_sim.node", ["scenario:=''"], "scenario = '' (a scenario YAML path is required)"),
    ("chute_env.node", ["frame_id:=5"], "frame_id = 5 (must be a string)"),
    ("chute_analysis.node", ["mode:=quick"], "mode = 'quick' (must be one of"),
    ("chute_sim.recorder", ["storage:=zip", "bag_path:=/tmp/never_made_bag"],
     "storage = 'zip' (must be one of mcap, sqlite3)"),
    ("chute_sim.recorder", ["stop_quiet_s:=9.0", "bag_path:=/tmp/never_made_bag"],
     "stop_quiet_s = 9.0 (must be in [0, 5])"),
    ("chute_sim.node", ["feed_path:=/no_such_folder/dynamics.feed"],
     "feed_path = '/no_such_folder/dynamics.feed' (a new file in an existing folder: "
     "No such file or directory)"),
    ("chute_sim.recorder", ["feed_path:=/no_such_folder/dynamics.feed",
                            "bag_path:=/tmp/never_made_bag"],
     "feed_path = '/no_such_folder/dynamics.feed' (a file in an existing folder)"),
    ("chute_analysis.node", ["feed_path:=/no_such_folder/dynamics.feed"],
     "feed_path = '/no_such_folder/dynamics.feed' (a file in an existing folder)"),
    ("chute_env.node", ["feed_path:=/no_such_folder/environment.feed"],
     "feed_path = '/no_such_folder/environment.feed' (a new file in an existing folder: "
     "No such file or directory)"),
    ("chute_sim.recorder", ["environment_feed_path:=/no_such_folder/environment.feed",
                            "bag_path:=/tmp/never_made_bag"],
     "environment_feed_path = '/no_such_folder/environment.feed' (a file in an existing "
     "folder)"),
])
def test_a_bad_ros_parameter_is_exit_2_and_one_line_naming_it(module, params, words):
    scenario = [] if any(p.startswith("scenario:=") for p in params) else [f"scenario:={CASE}"]
    extra = scenario if module != "chute_sim.recorder" else []
    code, err = run_node_process(module, extra + params, ros_env(4))
    lines = [line for line in err.strip().splitlines() if line]
    assert code == 2 and len(lines) == 1, err
    assert lines[0].startswith(module.replace("chute_sim.node", "chute-dynamics")
                               .replace("chute_env.node", "chute-env")
                               .replace("chute_analysis.node", "chute-analysis")
                               .replace("chute_sim.recorder", "chute record") + ": ROS parameter: ")
    assert words in lines[0]
    assert not Path("/tmp/never_made_bag").exists()


def test_an_integer_is_taken_where_a_float_parameter_is_meant(tmp_path):
    # -p real_time_factor:=2 and wait_for_subscribers_s:=0 are integers on the command line
    env = ros_env(5)
    node = subprocess.Popen([sys.executable, "-m", "chute_sim.node", "--ros-args", "-p",
                             f"scenario:={CASE}", "-p", "mode:=realtime", "-p",
                             "real_time_factor:=2", "-p", "wait_for_subscribers_s:=0"],
                            env=env, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    try:
        out = probe("""
import json, rclpy
from rclpy.node import Node
from rcl_interfaces.srv import GetParameters
rclpy.init()
n = Node("probe")
c = n.create_client(GetParameters, "/chute_dynamics/get_parameters")
assert c.wait_for_service(timeout_sec=30)
f = c.call_async(GetParameters.Request(names=["real_time_factor", "wait_for_subscribers_s"]))
rclpy.spin_until_future_complete(n, f, timeout_sec=30)
v = f.result().values
print(json.dumps([[p.type, p.double_value] for p in v]))
""", env)
        alive = node.poll() is None
    finally:
        node.send_signal(signal.SIGINT)
        _, err = node.communicate(timeout=30)
    assert alive, err
    assert out == [[3, 2.0], [3, 0.0]]          # rcl_interfaces PARAMETER_DOUBLE = 3
