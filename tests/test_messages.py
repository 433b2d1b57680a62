"""Messages built with the rosbags Jazzy type store: values, stamps and CDR bytes.

The tests marked ``ros`` check our bytes against rclpy (an independent CDR implementation,
Fast-CDR via rmw_fastrtps) and send them over DDS to a typed subscriber.
"""
from __future__ import annotations

import dataclasses
import importlib
import json
import os
import random
import struct
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from chute_common import messages as m

TESTS_DIR = Path(__file__).resolve().parent


def ours_plain(value):
    """Type-store message as nested dicts and lists of Python values."""
    if dataclasses.is_dataclass(value):        # fields only: constants are dataclass fields too
        return {name: ours_plain(getattr(value, name))
                for name, _ in m.TYPESTORE.fielddefs[value.__msgtype__][1]}
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, list):
        return [ours_plain(v) for v in value]
    return value


def rclpy_plain(value):
    """rclpy message as nested dicts and lists of Python values (a byte field as its int)."""
    if hasattr(value, "get_fields_and_field_types"):
        return {name: getattr(value, name)[0] if kind == "octet"
                else rclpy_plain(getattr(value, name))
                for name, kind in value.get_fields_and_field_types().items()}
    if hasattr(value, "tolist"):
        return value.tolist()
    if isinstance(value, (list, tuple)):
        return [rclpy_plain(v) for v in value]
    return value


def rclpy_class(msgtype: str):
    package, _, name = msgtype.split("/")
    return getattr(importlib.import_module(f"{package}.msg"), name)


def to_rclpy(msg):
    """The rclpy message with the same field values as type-store message ``msg``."""
    cls = rclpy_class(msg.__msgtype__)
    out = cls()
    for name, kind in cls.get_fields_and_field_types().items():
        value = getattr(msg, name)
        if dataclasses.is_dataclass(value):
            value = to_rclpy(value)
        elif isinstance(value, list) and value and dataclasses.is_dataclass(value[0]):
            value = [to_rclpy(v) for v in value]
        elif isinstance(value, np.ndarray):
            value = value.tolist()
        elif kind == "octet":
            value = bytes([value])
        setattr(out, name, value)
    return out


def example_messages():
    """One message of each type the project uses, with exactly representable values."""
    canopy = m.marker(2.5, "map", "canopy", 0, "triangle_list",
                      position=(1.0, 2.0, 30.0), quat_xyzw=(0.0, 0.0, 0.6, 0.8),
                      points=m.canopy_dome_points(0.36 * 8.0, 0.325 * 8.0, 8, 2),
                      rgba=(1.0, 0.5, 0.0, 0.75))
    lines = m.marker(2.5, "map", "suspension_lines", 1, "line_list",
                     points=[(0, 0, 0), (1, 0, 2), (0, 0, 0), (-1, 0, 2)], scale=(0.02, 0, 0))
    riser = m.marker(2.5, "map", "riser", 2, "line_strip",
                     points=[(0, 0, 0), (0, 0, -1), (0, 0, -2)], scale=(0.03, 0, 0))
    payload = m.marker(2.5, "map", "payload", 3, "cylinder", position=(1.0, 2.0, 20.0),
                       scale=(0.5, 0.5, 1.25), rgba=(0.25, 0.25, 1.0, 1.0),
                       frame_locked=True, lifetime_s=0.5)
    arrow = m.marker(2.5, "map", "velocity", 4, "arrow", points=[(0, 0, 0), (0, 0, -5)],
                     scale=(0.1, 0.2, 0.3))
    return [
        m.pose_stamped(1.25, "map", (1.0, -2.0, 300.5), (0.0, 0.0, 0.6, 0.8)),
        m.odometry(1.25, "map", "payload", (1.0, -2.0, 300.5), (0.0, 0.6, 0.0, 0.8),
                   (0.5, 0.0, -25.0), (0.0, 0.125, 0.0),
                   pose_cov=np.diag([1.0, 2, 3, 4, 5, 6]), twist_cov=np.eye(6) * 0.25),
        m.imu(1.25, "payload_imu", (0.0, 0.0, 0.0, 1.0), (0.0, 0.25, 0.0), (0.5, 0.0, 9.75),
              orientation_cov=np.eye(3) * 0.5),
        m.wrench_stamped(1.25, "riser", (10.0, -20.0, 4500.0), (0.5, 0.25, -0.125)),
        m.twist_with_covariance_stamped(1.25, "map", (1.0, 2.0, -30.0), (0.0, 0.0, 0.5),
                                        np.eye(6) * 0.5),
        m.vector3_stamped(1.25, "map", (3.0, 0.0, -1.5)),
        m.joint_state(1.25, ["x_m", "theta_rad"], [1.5, -0.25], [0.5, 0.125]),
        m.string("deploy: canopy line stretch at 1.25 s"),
        m.clock(1.25),
        m.diagnostic_array(1.25, [("OK", "dynamics", "stepping", "chute_sim", {"rtf": "1.0"}),
                                  ("ERROR", "riser", "slack", "chute_sim", {})]),
        m.marker_array([canopy, lines, riser, payload, arrow]),
        m.imu(1.25, "imu", None, (0.0, 0.25, 0.0), (0.5, 0.0, 9.75),
              angular_velocity_cov=np.eye(3) * 0.5, linear_acceleration_cov=np.eye(3) * 2.0),
        m.fluid_pressure(1.25, "baro", 101325.0, 1.5),
        m.temperature(1.25, "baro", 15.25, 0.0625),
        m.nav_sat_fix(1.25, "gnss", "fix", 3, 28.5, -77.75, -12.5, np.eye(3) * 4.5,
                      "diagonal_known"),
    ]


# --- time --------------------------------------------------------------------------------

def test_to_ns_is_exact_for_decimal_seconds():
    assert m.to_ns(0.1) == 100_000_000
    assert m.to_ns(1e-9) == 1
    assert m.to_ns(123456.789) == 123_456_789_000_000
    assert m.to_ns(3) == 3_000_000_000 and isinstance(m.to_ns(3), int)


def test_to_ns_rounds_half_to_even():
    # k/1024 s is exact in binary and is a whole number of ns plus exactly one half.
    assert m.to_ns(1 / 1024) == 976_562        # 976562.5 -> even below
    assert m.to_ns(3 / 1024) == 2_929_688      # 2929687.5 -> even above


def test_to_ns_rejects_non_finite_times():
    for bad in (float("nan"), float("inf")):
        with pytest.raises(ValueError, match="finite"):
            m.to_ns(bad)


def test_stamp_splits_exact_seconds_and_nanoseconds():
    t = m.stamp(12.000000001)
    assert (t.sec, t.nanosec) == (12, 1)
    t = m.stamp(-0.25)                         # Time.msg: nanosec is always in [0, 1e9)
    assert (t.sec, t.nanosec) == (-1, 750_000_000)


def test_stamp_rejects_times_beyond_int32_seconds():
    with pytest.raises(ValueError, match="int32"):
        m.stamp(2.0**31)


# --- bytes -------------------------------------------------------------------------------

def test_serialize_gives_little_endian_cdr_bytes_padded_to_4():
    # CDR by hand: header 00 01 00 00 (CDR_LE), uint32 length 3 (with NUL), 'hi\0', one
    # zero byte of padding to the 4-byte multiple rmw_fastrtps delivers.
    data = m.serialize(m.string("hi"))
    assert type(data) is bytes
    assert data == b"\x00\x01\x00\x00\x03\x00\x00\x00hi\x00\x00"


def test_quaternion_is_stored_in_x_y_z_w_order():
    data = m.serialize(m.pose_stamped(0.0, "map", (0, 0, 0), (0.5, -0.5, 0.5, 0.5)))
    # Pose ends with the orientation: four little-endian float64 in field order x, y, z, w.
    assert struct.unpack("<4d", data[-32:]) == (0.5, -0.5, 0.5, 0.5)


@pytest.mark.parametrize("msg", example_messages(), ids=lambda x: x.__msgtype__)
def test_every_message_round_trips_with_its_values(msg):
    back = m.deserialize(m.serialize(msg), msg.__msgtype__)
    assert back.__msgtype__ == msg.__msgtype__
    assert ours_plain(back) == ours_plain(msg)


# --- constructors ------------------------------------------------------------------------

def test_pose_stamped_carries_stamp_frame_and_pose():
    msg = m.deserialize(m.serialize(
        m.pose_stamped(7.5, "map", (1.0, 2.0, 3.0), (0.0, 0.0, 0.6, 0.8))),
        "geometry_msgs/msg/PoseStamped")
    stamp = msg.header.stamp
    assert (stamp.sec, stamp.nanosec, msg.header.frame_id) == (7, 500_000_000, "map")
    assert (msg.pose.position.x, msg.pose.position.y, msg.pose.position.z) == (1.0, 2.0, 3.0)
    q = msg.pose.orientation
    assert (q.x, q.y, q.z, q.w) == (0.0, 0.0, 0.6, 0.8)


def test_non_unit_quaternion_is_refused():
    with pytest.raises(ValueError, match="unit quaternion"):
        m.pose_stamped(0.0, "map", (0, 0, 0), (0.0, 0.0, 0.0, 2.0))


def test_odometry_keeps_pose_in_parent_and_twist_in_child_frame():
    msg = m.odometry(1.0, "map", "payload", (1, 2, 3), (0, 0, 0, 1), (4, 5, 6), (0.5, 0, 0),
                     twist_cov=np.arange(36.0).reshape(6, 6))
    msg = m.deserialize(m.serialize(msg), "nav_msgs/msg/Odometry")
    assert (msg.header.frame_id, msg.child_frame_id) == ("map", "payload")
    assert msg.twist.twist.linear.y == 5.0 and msg.twist.twist.angular.x == 0.5
    assert msg.twist.covariance[7] == 7.0       # row-major: row 1, column 1
    assert not msg.pose.covariance.any()        # not given: zeros


def test_imu_marks_a_missing_quantity_with_minus_one():
    msg = m.deserialize(m.serialize(m.imu(0.5, "imu", None, (0, 0, 1), (0, 0, 9.81))),
                        "sensor_msgs/msg/Imu")
    assert msg.orientation_covariance[0] == -1.0                 # Imu.msg convention
    assert msg.angular_velocity_covariance.tolist() == [0.0] * 9  # given, covariance unknown
    assert msg.linear_acceleration.z == 9.81


def test_joint_state_refuses_lengths_that_do_not_match_names():
    with pytest.raises(ValueError, match="velocities has 1 values for 2 names"):
        m.joint_state(0.0, ["a", "b"], [1, 2], [3])


def test_diagnostic_array_maps_level_names_to_message_levels():
    msg = m.deserialize(m.serialize(m.diagnostic_array(
        0.0, [("STALE", "n", "old", "hw", {"k": "v"})])), "diagnostic_msgs/msg/DiagnosticArray")
    assert msg.status[0].level == 3                               # DiagnosticStatus.STALE
    assert (msg.status[0].values[0].key, msg.status[0].values[0].value) == ("k", "v")
    with pytest.raises(ValueError, match="level"):
        m.diagnostic_array(0.0, [("FATAL", "n", "", "", {})])


def test_marker_kinds_are_the_marker_msg_constants():
    # visualization_msgs/Marker.msg: ARROW=0 SPHERE=2 CYLINDER=3 LINE_STRIP=4 LINE_LIST=5
    # TRIANGLE_LIST=11.
    expected = {"arrow": 0, "sphere": 2, "cylinder": 3, "line_strip": 4, "line_list": 5,
                "triangle_list": 11}
    for kind, number in expected.items():
        assert m.marker(0, "map", "ns", 0, kind).type == number


def test_marker_carries_lifetime_colour_and_frame_lock():
    msg = m.deserialize(m.serialize(m.marker(
        1.0, "map", "payload", 7, "cylinder", scale=(0.5, 0.5, 1.0), rgba=(0.25, 0.5, 1.0, 0.75),
        frame_locked=True, lifetime_s=1.5, action="delete")), "visualization_msgs/msg/Marker")
    assert (msg.ns, msg.id, msg.action, msg.frame_locked) == ("payload", 7, 2, True)
    assert (msg.lifetime.sec, msg.lifetime.nanosec) == (1, 500_000_000)
    assert (msg.color.r, msg.color.g, msg.color.b, msg.color.a) == (0.25, 0.5, 1.0, 0.75)


def test_line_list_needs_pairs_of_points():
    with pytest.raises(ValueError, match="pairs"):
        m.marker(0, "map", "lines", 0, "line_list", points=[(0, 0, 0), (1, 1, 1), (2, 2, 2)])


def test_canopy_dome_vertices_lie_on_the_half_ellipsoid():
    radius, height = 3.0, 2.5
    pts = m.canopy_dome_points(radius, height, n_azimuth=16, n_rings=4)
    assert len(pts) % 3 == 0
    on_surface = (pts[:, 0] ** 2 + pts[:, 1] ** 2) / radius**2 + pts[:, 2] ** 2 / height**2
    np.testing.assert_allclose(on_surface, 1.0, atol=1e-12)      # float rounding only
    assert pts[:, 2].min() == 0.0 and np.isclose(pts[:, 2].max(), height)


def test_canopy_dome_triangles_face_outward():
    tri = m.canopy_dome_points(1.0, 1.0, n_azimuth=12, n_rings=3).reshape(-1, 3, 3)
    normal = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    assert (np.einsum("ij,ij->i", normal, tri.mean(axis=1)) > 0).all()


# --- rclpy -------------------------------------------------------------------------------

@pytest.mark.ros
@pytest.mark.parametrize("msg", example_messages(), ids=lambda x: x.__msgtype__)
def test_rclpy_reads_our_bytes_as_the_same_values(msg):
    from rclpy.serialization import deserialize_message
    theirs = deserialize_message(m.serialize(msg), rclpy_class(msg.__msgtype__))
    assert rclpy_plain(theirs) == ours_plain(msg)


@pytest.mark.ros
@pytest.mark.parametrize("msg", example_messages(), ids=lambda x: x.__msgtype__)
def test_rclpy_bytes_equal_ours_except_padding(msg):
    """rclpy's bytes differ from ours only in bytes that carry no value.

    rmw_fastrtps leaves alignment padding uninitialised (ours is zero); its
    ``serialize_message`` returns its size estimate, up to 4 bytes longer than the data per
    empty float64 sequence, while ours is padded to a multiple of 4 (as delivered).
    """
    from rclpy.serialization import deserialize_message, serialize_message
    cls = rclpy_class(msg.__msgtype__)
    ours = m.serialize(msg)
    theirs = serialize_message(to_rclpy(msg))
    common = min(len(ours), len(theirs))
    assert not any(ours[common:])                  # ours beyond theirs: zero padding only
    for data in (ours[:common], theirs[:common]):  # theirs beyond ours: carries nothing
        assert rclpy_plain(deserialize_message(data, cls)) == ours_plain(msg)
    differing = [i for i in range(common) if ours[i] != theirs[i]]
    assert all(ours[i] == 0 for i in differing)
    poked = bytearray(ours)                        # a byte is padding if poking it
    for i in differing:                            # changes no value
        poked[i] = 0xA5
    assert rclpy_plain(deserialize_message(bytes(poked), cls)) == ours_plain(msg)


_SUBSCRIBER = r"""
import json, sys, time
sys.path[:0] = sys.argv[1].split(":")
import rclpy
from rclpy.qos import DurabilityPolicy, QoSProfile
from test_messages import rclpy_class, rclpy_plain
topics = json.loads(sys.argv[2])                # {topic: [msgtype, count]}
rclpy.init()
node = rclpy.create_node("typed_listener")
typed = {topic: [] for topic in topics}
raw = {topic: [] for topic in topics}
subs = []
for topic, (msgtype, count) in topics.items():
    cls = rclpy_class(msgtype)
    qos = QoSProfile(depth=count, durability=DurabilityPolicy.TRANSIENT_LOCAL)
    subs.append(node.create_subscription(
        cls, topic, lambda msg, t=topic: typed[t].append(rclpy_plain(msg)), qos))
    subs.append(node.create_subscription(
        cls, topic, lambda data, t=topic: raw[t].append(data.hex()), qos, raw=True))
print("ready", flush=True)
deadline = time.monotonic() + 30
while time.monotonic() < deadline and not all(
        len(typed[t]) >= n and len(raw[t]) >= n for t, (_, n) in topics.items()):
    rclpy.spin_once(node, timeout_sec=0.05)
print(json.dumps({"typed": typed, "raw": raw}), flush=True)
node.destroy_node()
rclpy.try_shutdown()
"""

_PUBLISHER = r"""
import json, sys, time
sys.path[:0] = sys.argv[1].split(":")
import rclpy
from rclpy.duration import Duration
from rclpy.qos import DurabilityPolicy, QoSProfile
from test_messages import rclpy_class
with open(sys.argv[2]) as f:
    payload = json.load(f)                      # {topic: [msgtype, [hex, ...]]}
rclpy.init()
node = rclpy.create_node("raw_talker")
pubs = {}
for topic, (msgtype, datas) in payload.items():
    qos = QoSProfile(depth=len(datas), durability=DurabilityPolicy.TRANSIENT_LOCAL)
    pubs[topic] = node.create_publisher(rclpy_class(msgtype), topic, qos)
deadline = time.monotonic() + 20
while time.monotonic() < deadline and not all(p.get_subscription_count() >= 2
                                              for p in pubs.values()):
    time.sleep(0.05)
for topic, (msgtype, datas) in payload.items():
    for data in datas:
        pubs[topic].publish(bytes.fromhex(data))
for pub in pubs.values():
    pub.wait_for_all_acked(Duration(seconds=10))
time.sleep(0.5)
node.destroy_node()
rclpy.try_shutdown()
"""


def ros_env() -> dict:
    """Environment for an rclpy process on a private, localhost-only ROS domain."""
    return dict(os.environ, ROS_DOMAIN_ID=str(random.SystemRandom().randint(100, 200)),
                ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")


@pytest.mark.ros
def test_raw_bytes_published_by_rclpy_reach_a_typed_subscriber(tmp_path):
    """publish(bytes) in one process; typed and raw subscriptions in another."""
    samples = {msg.__msgtype__: msg for msg in example_messages()}
    published = {
        "/payload/pose": [m.pose_stamped(0.01 * k, "map", (k, 0.0, 100.0 - k), (0, 0, 0, 1))
                          for k in range(3)],
        "/events": [m.string("line stretch"), m.string("full inflation")],
    }
    for msgtype, msg in samples.items():
        published.setdefault("/sample/" + msgtype.split("/")[-1].lower(), [msg])
    payload = tmp_path / "payload.json"
    payload.write_text(json.dumps({t: [msgs[0].__msgtype__, [m.serialize(x).hex() for x in msgs]]
                                   for t, msgs in published.items()}))
    topics = {t: [msgs[0].__msgtype__, len(msgs)] for t, msgs in published.items()}
    paths = f"{TESTS_DIR}:{TESTS_DIR.parent}"
    env = ros_env()
    listener = subprocess.Popen([sys.executable, "-c", _SUBSCRIBER, paths, json.dumps(topics)],
                                env=env, stdout=subprocess.PIPE, text=True)
    try:
        assert listener.stdout.readline().strip() == "ready"
        subprocess.run([sys.executable, "-c", _PUBLISHER, paths, str(payload)],
                       env=env, timeout=60, check=True)
        received = json.loads(listener.stdout.readline())
        listener.wait(timeout=30)
    finally:
        if listener.poll() is None:
            listener.kill()
    for topic, msgs in published.items():
        assert received["typed"][topic] == [ours_plain(x) for x in msgs], topic
        # What a raw recorder stores is exactly what was published.
        assert received["raw"][topic] == [m.serialize(x).hex() for x in msgs], topic


# --- the fast per-step serializers give the type store's bytes ---------------------------

def _rand(rng, n):
    return tuple(float(v) for v in rng.normal(size=n) * 10.0)


def _unit(rng):
    q = rng.normal(size=4)
    return tuple(float(v) for v in q / np.linalg.norm(q))


@pytest.mark.parametrize("seed", range(5))
def test_fast_serializers_give_the_type_store_bytes(seed):
    rng = np.random.default_rng(seed)
    t = float(rng.uniform(0, 100)) if seed else 0.0
    p, q = _rand(rng, 3), _unit(rng)
    v, w = _rand(rng, 3), _rand(rng, 3)
    assert m.clock_bytes(t) == m.serialize(m.clock(t))
    assert m.pose_stamped_bytes(t, "map", p, q) == m.serialize(m.pose_stamped(t, "map", p, q))
    assert m.odometry_bytes(t, "map", "canopy", p, q, v, w) == m.serialize(
        m.odometry(t, "map", "canopy", p, q, v, w))
    assert m.imu_bytes(t, "payload", q, v, w) == m.serialize(m.imu(t, "payload", q, v, w))
    assert m.wrench_stamped_bytes(t, "payload", v, w) == m.serialize(
        m.wrench_stamped(t, "payload", v, w))
    cov = _rand(rng, 36)
    assert m.twist_with_covariance_stamped_bytes(t, "map", v, w, cov) == m.serialize(
        m.twist_with_covariance_stamped(t, "map", v, w, cov))
    assert m.vector3_stamped_bytes(t, "map", v) == m.serialize(m.vector3_stamped(t, "map", v))
    names = [f"state_{i}" * (i % 3 + 1) for i in range(int(rng.integers(0, 40)))]
    vals = _rand(rng, len(names))
    assert m.joint_state_bytes(t, names, vals) == m.serialize(m.joint_state(t, names, vals))


# --- the bulk packers give the scalar packers' bytes, row by row -----------------------

def _exact_ns(t: float) -> int:
    """The float's exact binary value times 1e9, rounded half to even: Fraction
    arithmetic, independent of the two-product both to_ns and stamps_ns use."""
    from fractions import Fraction
    return round(Fraction(t) * 10**9)


def test_vectorised_stamps_are_the_exact_nanoseconds_ties_included():
    # stamps_ns and to_ns round f 1e9 by a two-product (compiled, chute_common/cdr_rows);
    # _exact_ns by exact rational arithmetic. Sample clocks (k / rate), random times, the
    # ties of k / 1024 s (976562.5 ns: half to even) and the doubles on either side of
    # them, where only the product's error decides; negative times and times past
    # 2**31 s (to_ns's integer path)
    rng = np.random.default_rng(7)
    ties = np.arange(1, 5000) / 1024.0
    cases = [rng.uniform(0, 3000, 20000), rng.uniform(0, 1e-6, 2000), ties,
             np.nextafter(ties, 0.0), np.nextafter(ties, 1e9),
             *(np.arange(20000) / rate for rate in (100.0, 128.0, 25.0, 3.0, 16.0)),
             np.array([0.0, 1e-9, 0.5e-9, 1.5e-9, 2.0 ** 31 - 1e-3, 2.0 ** 31, 3e9]),
             -rng.uniform(0, 3000, 2000), -ties]
    for t in cases:
        exact = [_exact_ns(v) for v in t.tolist()]
        assert m.stamps_ns(t).tolist() == exact
        assert [m.to_ns(v) for v in t.tolist()] == exact
    assert m.stamps_ns([1 / 1024, 3 / 1024]).tolist() == [976562, 2929688]   # .5: to even


@pytest.mark.parametrize("seed, n", [(0, 7), (1, 7), (2, 40), (3, 1), (4, 17)])
def test_bulk_packers_give_the_scalar_packers_bytes_row_by_row(seed, n):
    # a batch bag packs a stretch of a run at once, the node one step at a time: every
    # row must be the bytes of the scalar packer (themselves the type store's, above);
    # up to 16 rows are packed with struct, more with numpy, so both sizes are checked
    rng = np.random.default_rng(seed)
    t = np.sort(rng.uniform(0, 3000, n))
    t[0] = 0.0
    ns = m.stamps_ns(t)
    assert ns.tolist() == [m.to_ns(v) for v in t]
    P, V, W = (rng.normal(size=(n, 3)) * 100 for _ in range(3))
    Q = rng.normal(size=(n, 4))
    Q /= np.linalg.norm(Q, axis=1, keepdims=True)
    cov = _rand(rng, 36)
    names = [f"s{i}" * (i % 3 + 1) for i in range(11)]
    J = rng.normal(size=(n, len(names)))
    cases = [
        (m.clock_bytes_many(ns), lambda k: m.clock_bytes(t[k])),
        (m.pose_stamped_bytes_many(ns, "map", P, Q),
         lambda k: m.pose_stamped_bytes(t[k], "map", P[k].tolist(), Q[k].tolist())),
        (m.odometry_bytes_many(ns, "map", "canopy", P, Q, V, W),
         lambda k: m.odometry_bytes(t[k], "map", "canopy", P[k].tolist(), Q[k].tolist(),
                                    V[k].tolist(), W[k].tolist())),
        (m.imu_bytes_many(ns, "payload", Q, V, W),
         lambda k: m.imu_bytes(t[k], "payload", Q[k].tolist(), V[k].tolist(), W[k].tolist())),
        (m.wrench_stamped_bytes_many(ns, "payload", V, W),
         lambda k: m.wrench_stamped_bytes(t[k], "payload", V[k].tolist(), W[k].tolist())),
        (m.twist_with_covariance_stamped_bytes_many(ns, "map", V, W, cov),
         lambda k: m.twist_with_covariance_stamped_bytes(t[k], "map", V[k].tolist(),
                                                         W[k].tolist(), cov)),
        (m.vector3_stamped_bytes_many(ns, "map", V),
         lambda k: m.vector3_stamped_bytes(t[k], "map", V[k].tolist())),
        (m.joint_state_bytes_many(ns, names, J),
         lambda k: m.joint_state_bytes(t[k], names, J[k].tolist())),
        # the sensors' (their covariances fixed for a run, the layouts cached)
        (m.imu_cov_bytes_many(ns, "imu", V, W, cov[:9], cov[9:18]),
         lambda k: m.imu_cov_bytes(t[k], "imu", V[k].tolist(), W[k].tolist(), cov[:9],
                                   cov[9:18])),
        (m.fluid_pressure_bytes_many(ns, "baro", P[:, 0], cov[0]),
         lambda k: m.fluid_pressure_bytes(t[k], "baro", float(P[k, 0]), cov[0])),
        (m.temperature_bytes_many(ns, "baro", P[:, 1], cov[1]),
         lambda k: m.temperature_bytes(t[k], "baro", float(P[k, 1]), cov[1])),
        (m.nav_sat_fix_bytes_many(ns, "gnss", "fix", 1, P[:, 0], P[:, 1], P[:, 2], cov[:9],
                                  "diagonal_known"),
         lambda k: m.nav_sat_fix_bytes(t[k], "gnss", "fix", 1, float(P[k, 0]), float(P[k, 1]),
                                       float(P[k, 2]), cov[:9], "diagonal_known")),
    ]
    for rows, scalar in cases:
        assert len(rows) == n
        for k in range(n):
            assert rows[k] == scalar(k)


@pytest.mark.parametrize("n_points", [0, 2, 3, 24])
def test_marker_array_bytes_equal_the_type_store_serializer(n_points):
    # the dynamics' four markers (triangle list, line list, line strip, cylinder) at 2 Hz:
    # packed by hand, they must be serialize(marker_array(...)) for any point count
    rng = np.random.default_rng(n_points)
    dome = m.canopy_dome_points(14.0, 12.9, 12, 3)
    specs = [
        (1.25, "map", "canopy", 0, "triangle_list", (1.0, 2.0, 3.0), (0.0, 0.0, 0.6, 0.8),
         (1.0, 1.0, 1.0), (0.95, 0.45, 0.1, 0.8), dome),
        (1.25, "map", "lines", 1, "line_list", (0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0),
         (0.1, 0.0, 0.0), (0.9, 0.9, 0.9, 0.8), rng.normal(size=(n_points - n_points % 2, 3))),
        (1.25, "map", "riser", 2, "line_strip", (0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0),
         (0.2 + 1e-6 * 7e5, 0.0, 0.0), (1.0, 1.0, 0.2, 1.0), rng.normal(size=(n_points, 3))),
        (1.25, "map", "payload", 3, "cylinder", (4.0, 5.0, 6.0), (0.0, 0.6, 0.0, 0.8),
         (3.6, 3.6, 45.0), (0.85, 0.85, 0.9, 1.0), ()),
    ]
    expected = m.serialize(m.marker_array([
        m.marker(t, f, ns, i, k, position=p, quat_xyzw=q, scale=s, rgba=c, points=pts)
        for t, f, ns, i, k, p, q, s, c, pts in specs]))
    assert m.marker_array_bytes(specs) == expected


@pytest.mark.parametrize("seed", range(5))
def test_fast_sensor_and_transform_serializers_give_the_type_store_bytes(seed):
    rng = np.random.default_rng(100 + seed)
    t = float(rng.uniform(0, 100)) if seed else 0.0
    v, w, cov = _rand(rng, 3), _rand(rng, 3), _rand(rng, 9)
    assert m.imu_cov_bytes(t, "imu", v, w, cov, cov[::-1]) == m.serialize(
        m.imu(t, "imu", None, v, w, angular_velocity_cov=cov, linear_acceleration_cov=cov[::-1]))
    assert m.fluid_pressure_bytes(t, "baro", v[0], w[0]) == m.serialize(
        m.fluid_pressure(t, "baro", v[0], w[0]))
    assert m.temperature_bytes(t, "baro", v[1], w[1]) == m.serialize(
        m.temperature(t, "baro", v[1], w[1]))
    status = ("fix", "no_fix", "sbas_fix")[seed % 3]
    assert m.nav_sat_fix_bytes(t, "gnss", status, seed, *v, cov, "known") == m.serialize(
        m.nav_sat_fix(t, "gnss", status, seed, *v, cov, "known"))
    children = [(f"frame_{i}" * (i + 1), _rand(rng, 3), _unit(rng)) for i in range(seed)]
    assert m.tf_message_bytes(t, "map", children) == m.serialize(m.tf_message(
        [m.transform_stamped(t, "map", c, p, q) for c, p, q in children]))


def test_the_recorders_tf_of_many_states_is_the_tf_of_each_state():
    # the recorder builds /tf of a burst of /chute/state messages at once
    # (StateFrames.tf_many); it must be the bytes of each message's own /tf
    from chute_common.ros import joint_state_from_cdr
    from chute_sim.transforms import StateFrames
    rng = np.random.default_rng(5)
    frames = StateFrames(7.25)
    stamps, values, messages = [], [], []
    for k in range(6):
        v = rng.normal(size=32)
        v[3:7] /= np.linalg.norm(v[3:7])
        v[16:20] /= np.linalg.norm(v[16:20])
        data = m.joint_state_bytes(0.0625 * k, [f"n{i}" for i in range(32)], v.tolist())
        stamp, _, values_k = joint_state_from_cdr(data)
        stamps.append(stamp)
        values.append(values_k)
        messages.append(m.deserialize(data, "sensor_msgs/msg/JointState"))
    one_by_one = [frames.tf_message(msg)[1] for msg in messages]
    assert frames.tf_many(stamps, values) == one_by_one


def test_tf_message_round_trips_through_the_mcap_reader():
    """/tf's bytes read by an independent CDR decoder (mcap_ros2's, from the message
    definition text) carry the frames and poses."""
    from mcap_ros2._dynamic import generate_dynamic

    text, _ = m.TYPESTORE.generate_msgdef("tf2_msgs/msg/TFMessage", ros_version=2)
    data = m.tf_message_bytes(2.5, "map", [("canopy", (1.0, 2.0, 300.0), (0.0, 0.0, 0.6, 0.8)),
                                           ("payload", (1.5, 2.5, 200.0), (0.0, 0.0, 0.0, 1.0))])
    msg = generate_dynamic("tf2_msgs/msg/TFMessage", text)["tf2_msgs/msg/TFMessage"](data)
    assert [tf.child_frame_id for tf in msg.transforms] == ["canopy", "payload"]
    assert msg.transforms[0].header.frame_id == "map"
    assert msg.transforms[0].header.stamp.sec == 2 and msg.transforms[0].header.stamp.nanosec == 500_000_000
    assert msg.transforms[0].transform.rotation.z == 0.6
    assert msg.transforms[1].transform.translation.z == 200.0


# --- the packers and tables that let a batch run's bag skip the type store ---------------

def _text(rng, n_max=12) -> str:
    alphabet = "abcXYZ019 _:/{}\"é✓"       # multi-byte UTF-8 changes every offset after it
    return "".join(rng.choice(list(alphabet), size=int(rng.integers(0, n_max))))


@pytest.mark.parametrize("seed", range(6))
def test_string_and_diagnostic_packers_give_the_type_store_bytes(seed):
    # string lengths of every remainder mod 4 move the alignment of what follows them
    rng = np.random.default_rng(seed)
    t = float(rng.uniform(0, 100)) if seed else 0.0
    text = _text(rng, 40)
    assert m.string_bytes(text) == m.serialize(m.string(text))
    statuses = [(str(rng.choice(list(m.DIAGNOSTIC_LEVELS))), _text(rng), _text(rng), _text(rng),
                 {_text(rng): _text(rng) for _ in range(int(rng.integers(0, 5)))})
                for _ in range(int(rng.integers(0, 4)))]
    assert m.diagnostic_array_bytes(t, statuses) == m.serialize(m.diagnostic_array(t, statuses))
    with pytest.raises(ValueError, match="level = 'FATAL'"):
        m.diagnostic_array_bytes(t, [("FATAL", "n", "", "", {})])
    with pytest.raises(TypeError, match="must be str"):
        m.diagnostic_array_bytes(t, [("OK", "n", "", "", {"k": 1.0})])


def test_marker_and_diagnostic_constants_are_the_type_stores():
    store = m.typestore().types
    marker, status = store["visualization_msgs/msg/Marker"], store["diagnostic_msgs/msg/DiagnosticStatus"]
    assert m.MARKER_KINDS == {k: getattr(marker, k.upper()) for k in m.MARKER_KINDS}
    assert m._MARKER_ACTIONS == {k: getattr(marker, k.upper()) for k in m._MARKER_ACTIONS}
    assert m.DIAGNOSTIC_LEVELS == {k: getattr(status, k) for k in m.DIAGNOSTIC_LEVELS}


def test_cached_definitions_are_the_type_stores_and_survive_a_broken_file(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    monkeypatch.setattr(m, "_DEFINITIONS", None)
    store = m.typestore()
    types = ["nav_msgs/msg/Odometry", "visualization_msgs/msg/MarkerArray", "std_msgs/msg/String"]
    want = {t: (store.generate_msgdef(t, ros_version=2)[0], store.hash_rihs01(t)) for t in types}
    assert {t: m.definition(t) for t in types} == want
    path = m._definitions_file()
    assert json.loads(path.read_text()) == {t: list(v) for t, v in want.items()}
    monkeypatch.setattr(m, "_DEFINITIONS", None)         # a new process reads the file
    path.write_text('{"nav_msgs/msg/Odometry": ["truncated"')
    assert m.definition("nav_msgs/msg/Odometry") == want["nav_msgs/msg/Odometry"]
    with pytest.raises(KeyError):
        m.definition("nav_msgs/msg/NoSuchThing")


def test_building_the_per_step_messages_does_not_build_the_type_store():
    # the point of the lazy store: a batch run's messages and bag need none of it
    code = ("import sys; from chute_common import messages as m; "
            "m.pose_stamped_bytes(1.0, 'map', (1, 2, 3), (0, 0, 0, 1)); m.string_bytes('x'); "
            "m.diagnostic_array_bytes(1.0, [('OK', 'n', 'm', 'h', {'k': 'v'})]); "
            "print(any(k.startswith('rosbags.typesys') for k in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


@pytest.mark.parametrize("names, count", [([], 0), (["a"], 0), (["a", "bb", "ccc"], 2),
                                          (["a", "bb", "ccc"], 3), (["x" * 9] * 2, 5)])
def test_joint_state_bytes_from_the_cached_layout_equal_the_serializer(names, count):
    """joint_state_bytes keeps one layout per (names, position count): a state with fewer
    or more positions than names (what a faulty publisher sends, which the analysis node
    must refuse) gets its own, and each equals the type store's serializer."""
    rng = np.random.default_rng(count)
    for t in (0.0, 1.0625, 73.3):
        values = rng.normal(size=count).tolist()
        data = m.joint_state_bytes(t, names, values)
        if count in (0, len(names)):          # what the type store's builder accepts
            assert data == m.serialize(m.joint_state(t, names, values))
        # any count: rosbags reads the fields back and writes the same bytes again
        msg = m.deserialize(data, "sensor_msgs/msg/JointState")
        assert list(msg.name) == names and msg.position.tolist() == values
        assert msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec == m.to_ns(t)
        assert m.serialize(msg) == data


@pytest.mark.parametrize("case", ["cases/main_pendulum", "cases/full_sequence"])
def test_a_steps_compiled_messages_are_the_batch_packers_bytes(case):
    """The dynamics node's per-step messages (one compiled call each,
    chute_sim/core/message_rows.py) against the batch bag's packers (numpy rows,
    DynamicsMessages.pose_items / output_items, checked against ``serialize`` above) on
    the states of a run, a recovery sequence's moving canopy CP included; and at a
    negative time, stamped through to_ns."""
    from chute_sim.simulate import Simulation
    from chute_sim.topics import DynamicsMessages, STATE_TOPICS
    from conftest import scenario_from
    sc = scenario_from(case, integration={"t_max_s": 6.0})
    sim = Simulation(sc)
    msgs = DynamicsMessages(sc, sim.model)
    checked = 0
    while not sim.finished:
        sim.set_air((1.5, -0.5, 0.25), (0.75, 2.0, -0.125))
        ev = sim.evaluate()
        for t in (sim.t, -0.75):
            ns = np.array([m.to_ns(t)])
            step = dict(msgs.pose_messages(t, sim.x))
            batch = msgs.pose_items(ns, sim.x[None, :])
            assert step == {topic: rows[0] for topic, rows in batch.items()}
            msgs._next_output = -1.0        # every step an output time
            step = dict(msgs.state_messages(type("S", (), {"t": t, "x": sim.x,
                        "air_enu": sim.air_enu, "finished": False}), ev))
            batch = msgs.output_items(ns, sim.x[None, :], np.ravel(sim.air_enu)[None, :],
                                      [ev.tension_N], [ev.riser_direction],
                                      [ev.payload_specific_force_body])
            assert {k: step[k] for k in STATE_TOPICS} == {k: batch[k][0] for k in STATE_TOPICS}
            checked += 1
        sim.step()
    assert checked > 150


@pytest.mark.parametrize("text", ["", "{}", "a", "abc", "ümlaut ✓", json.dumps({"x": [1, 2]}) * 7])
def test_string_text_reads_what_serialize_writes(text):
    """string_text (the recorder reads /chute/scenario with it, without the type store)
    is the type store's deserialize of std_msgs/String, for texts of every length mod 4
    and both byte orders; a message cut short or without its terminator is refused."""
    data = m.serialize(m.string(text))
    assert data == m.string_bytes(text)
    assert m.string_text(data) == m.deserialize(data, "std_msgs/msg/String").data == text
    body = text.encode()
    big = b"\x00\x00\x00\x00" + struct.pack(">I", len(body) + 1) + body + b"\x00"
    assert m.string_text(big) == text
    for bad in (data[:7 + len(body)], data[:4], b"", data[:8 + len(body)] + b"x"):
        with pytest.raises(ValueError):
            m.string_text(bad)
