"""The nodes' shared rclpy helpers (chute_common.ros): the air round trip's messages read
from their bytes agree with rclpy's own deserialisation, and parameter values are
checked as the nodes declare them."""
from __future__ import annotations

import math

import pytest

pytest.importorskip("rclpy")

from geometry_msgs.msg import PoseStamped, TwistWithCovarianceStamped  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402
from rclpy.serialization import deserialize_message, serialize_message  # noqa: E402

from chute_common.errors import ConfigError  # noqa: E402
from chute_common.ros import (check_parameter, joint_state_from_cdr, pose_from_cdr,  # noqa: E402
                              twist_from_cdr)

pytestmark = pytest.mark.ros


@pytest.mark.parametrize("frame", ["map", "m", "a_longer_frame_name", "é"])
def test_a_pose_read_from_its_bytes_is_the_pose_rclpy_reads(frame):
    m = PoseStamped()
    m.header.frame_id = frame
    m.header.stamp.sec, m.header.stamp.nanosec = 1_797_000_000, 123_456_789
    m.pose.position.x, m.pose.position.y, m.pose.position.z = 1.5, -2.25, 1829.0
    m.pose.orientation.x, m.pose.orientation.y = 0.1, -0.2
    m.pose.orientation.z, m.pose.orientation.w = 0.3, math.sqrt(1 - 0.14)
    data = serialize_message(m)
    back = deserialize_message(data, PoseStamped)
    stamp, got_frame, p, q = pose_from_cdr(data)
    assert stamp == back.header.stamp.sec * 10**9 + back.header.stamp.nanosec
    assert got_frame == back.header.frame_id == frame
    assert p == (back.pose.position.x, back.pose.position.y, back.pose.position.z)
    o = back.pose.orientation
    assert q == (o.x, o.y, o.z, o.w)


@pytest.mark.parametrize("frame", ["map", "base_link", "x" * 7])
def test_a_wind_answer_read_from_its_bytes_is_the_one_rclpy_reads(frame):
    m = TwistWithCovarianceStamped()
    m.header.frame_id = frame
    m.header.stamp.sec, m.header.stamp.nanosec = 12, 62_500_000
    m.twist.twist.linear.x, m.twist.twist.linear.y, m.twist.twist.linear.z = 7.0, -1.25, 0.5
    m.twist.twist.angular.x = 99.0                      # not the air velocity
    m.twist.covariance[0] = -1.0
    stamp, got_frame, v = twist_from_cdr(serialize_message(m))
    assert (stamp, got_frame, v) == (12_062_500_000, frame, (7.0, -1.25, 0.5))


@pytest.mark.parametrize("names", [["r_O.x", "q1.w", "air3.up"], [], ["é", "a" * 9, "bb"]])
def test_a_state_read_from_its_bytes_is_the_state_rclpy_reads(names):
    m = JointState()
    m.header.frame_id = "odd_frame"
    m.header.stamp.sec, m.header.stamp.nanosec = 73, 312_500_000
    m.name = names
    m.position = [1.5 * k - 2.0 for k in range(len(names))]
    m.velocity = [9.0]                                 # not read
    data = serialize_message(m)
    back = deserialize_message(data, JointState)
    for _ in range(2):                                 # decoded, then the names reused
        stamp, got_names, positions = joint_state_from_cdr(data)
        assert stamp == 73_312_500_000
        assert list(got_names) == list(back.name)
        assert positions.tolist() == list(back.position)
    # another name block of the same length is decoded, not taken for the last one
    m.name = [n[::-1] for n in names]
    assert list(joint_state_from_cdr(serialize_message(m))[1]) == m.name


def test_bytes_that_are_no_message_are_a_value_error_not_a_crash():
    good = serialize_message(TwistWithCovarianceStamped())
    for data in (b"", b"\x00\x01\x00\x00", good[:40], b"\x00\x01\x00\x00" + b"\xff" * 20):
        with pytest.raises(ValueError):
            twist_from_cdr(data)
    with pytest.raises(ValueError):
        pose_from_cdr(serialize_message(PoseStamped())[:30])
    js = JointState()
    js.name, js.position = ["a", "b"], [1.0, 2.0]
    whole = serialize_message(js)
    for data in (b"", whole[:20], whole[:len(whole) - 30], b"\x00\x01\x00\x00" + b"\xff" * 20):
        with pytest.raises(ValueError):
            joint_state_from_cdr(data)


def test_a_parameter_is_checked_against_its_default_type_and_range():
    assert check_parameter("real_time_factor", 2, 1.0, lo=0.01, hi=1000.0) == 2.0
    assert isinstance(check_parameter("real_time_factor", 2, 1.0), float)
    for value, rule in ((True, "must be a number"), ("2", "must be a number"),
                        (math.nan, "must be finite"), (5000.0, "must be in [0.01, 1000]")):
        with pytest.raises(ConfigError, match=rule.replace("[", r"\[").replace("]", r"\]")):
            check_parameter("real_time_factor", value, 1.0, lo=0.01, hi=1000.0)
    with pytest.raises(ConfigError, match="must be one of lockstep, realtime"):
        check_parameter("mode", "fast", "lockstep", choices=("lockstep", "realtime"))
    with pytest.raises(ConfigError, match="must be true or false"):
        check_parameter("progress", 1, False)
    assert check_parameter("wait_for_nodes", ("a", "b"), [""]) == ["a", "b"]


def test_a_node_whose_teardown_hangs_still_ends_with_its_status(tmp_path):
    """Fast DDS can spin in delete_participant for minutes (eProsima/Fast-DDS#6513). Once
    a node's work is closed, run_node ends the process TEARDOWN_S later whatever the
    teardown does, with the loop's status: here a node whose destroy_node sleeps 60 s,
    and whose close() wrote its file first."""
    import os
    import subprocess
    import sys
    import time
    code = f"""
import time
from chute_common.ros import run_node
class Node:
    def close(self):
        open({str(tmp_path / 'closed')!r}, 'w').write('yes')
    def destroy_node(self):
        time.sleep(60)
run_node('hang', Node, lambda node, stop: 7)
"""
    env = dict(os.environ, ROS_DOMAIN_ID="197", ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    t0 = time.monotonic()
    proc = subprocess.run([sys.executable, "-c", code], env=env, timeout=50)
    took = time.monotonic() - t0
    from chute_common.ros import TEARDOWN_S
    assert proc.returncode == 7
    assert (tmp_path / "closed").read_text() == "yes"
    assert TEARDOWN_S <= took < TEARDOWN_S + 20.0     # the start-up (rclpy import) included


def test_a_stop_signal_ends_a_nodes_wait_and_nap_at_once(tmp_path):
    """SIGTERM ends a Waiter's wait (a DDS wait set, which a signal does not interrupt)
    and StopFlag.nap at once, not at their timeout: the launcher stops its nodes one
    after the other, each having waited out its loop's wait first. Here each waits 30 s
    for a message that never comes, and the signal comes 0.3 s into it."""
    import json
    import os
    import subprocess
    import sys
    code = """
import json, os, signal, sys, threading, time
import rclpy
from rclpy.signals import SignalHandlerOptions
from std_msgs.msg import String
from chute_common.ros import StopFlag, Waiter, qos_profile
stop = StopFlag()
rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
node = rclpy.create_node("chute_wait_test")
sub = node.create_subscription(String, "/chute/nobody", lambda m: None, qos_profile("reliable"))
waiter = Waiter(node, [sub])
wait = waiter.wait if sys.argv[1] == "wait" else stop.nap
threading.Timer(0.3, os.kill, (os.getpid(), signal.SIGTERM)).start()
t0 = time.monotonic()
wait(30.0)
print(json.dumps([time.monotonic() - t0, stop.signal]))
os._exit(0)
"""
    env = dict(os.environ, ROS_DOMAIN_ID="198", ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    for what in ("wait", "nap"):
        proc = subprocess.run([sys.executable, "-c", code, what], env=env, timeout=120,
                              capture_output=True, text=True)
        assert proc.returncode == 0, proc.stderr
        took, name = json.loads(proc.stdout)
        assert name == "SIGTERM", what
        # 0.3 s to the signal; without the wake-up each would last its 30 s
        assert 0.25 <= took < 10.0, (what, took)
