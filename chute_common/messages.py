"""ROS 2 Jazzy messages built without rclpy: type-store objects and their CDR bytes.

Every message the project publishes or records is built here, once, with the rosbags
Jazzy type store, and serialised to the CDR bytes rmw delivers (little endian, XCDR1
encapsulation header ``00 01 00 00``, zero-padded to 4 bytes). The batch simulator writes
those bytes to a bag; the live nodes hand the same bytes to ``rclpy``
(``Publisher.publish(bytes)``) and the recorder's raw subscription gets them back
unchanged, so batch and live bags hold identical bytes and no physics code imports rclpy.

Units are SI (m, s, rad, N, N m) and frames follow REP-103: the world frame is ``map``,
ENU (x east, y north, z up); body frames are x forward, y left, z up. Frame ids are
always arguments. Quaternions are given and stored in ROS order ``(x, y, z, w)``.

Times are simulation time in seconds, as floats; :func:`to_ns` turns them into exact
integer nanoseconds (the float's binary value times 1e9, rounded half to even).
"""
from __future__ import annotations

import functools
import json
import math
import os
import struct
from numbers import Integral
from pathlib import Path
from typing import Any, Iterable, Sequence

import numpy as np

from chute_common.cdr_rows import ns_of, stamps_rows

__all__ = [
    "TYPESTORE", "typestore", "serialize", "deserialize", "to_ns", "stamp",
    "pose_stamped", "odometry", "imu", "wrench_stamped", "twist_with_covariance_stamped",
    "vector3_stamped", "joint_state", "string", "clock", "diagnostic_array",
    "marker", "marker_array", "canopy_dome_points", "MARKER_KINDS", "DIAGNOSTIC_LEVELS",
    "string_bytes", "string_text", "diagnostic_array_bytes", "definition", "sensor_layout",
    "frame_layout", "joint_state_layout", "twist_layout", "vector3_layout", "stamped_bytes",
]

_TYPESTORE = None


def typestore():
    """The rosbags type store holding the ROS 2 Jazzy message definitions (created on first
    use: building it imports every distribution's definitions, 0.25 s here, which the fast
    packers below and a batch run's bag do not need)."""
    global _TYPESTORE
    if _TYPESTORE is None:
        from rosbags.typesys import Stores, get_typestore
        _TYPESTORE = get_typestore(Stores.ROS2_JAZZY)
    return _TYPESTORE


def __getattr__(name: str) -> Any:
    if name == "TYPESTORE":         # the module attribute of earlier versions, now lazy
        return typestore()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


_DEFINITIONS: dict | None = None


def definition(msgtype: str) -> tuple[str, str]:
    """(message definition text, RIHS01 hash) of ``msgtype`` as a bag's connection stores
    them (rosbags' ``generate_msgdef`` and ``hash_rihs01`` of the Jazzy store).

    Kept in a small file per rosbags version under the user's cache folder
    (``$XDG_CACHE_HOME/chute/msgdefs/``), so writing a bag does not build the type
    store; a type not there yet (or an unreadable file) is computed from the store and
    the file rewritten. Raises KeyError for a type the store does not know.
    """
    global _DEFINITIONS
    if _DEFINITIONS is None:
        _DEFINITIONS = {}
        try:
            loaded = json.loads(_definitions_file().read_text())
            if isinstance(loaded, dict):
                _DEFINITIONS = {k: tuple(v) for k, v in loaded.items()
                                if isinstance(v, list) and len(v) == 2
                                and all(isinstance(x, str) for x in v)}
        except (OSError, ValueError):
            pass
    found = _DEFINITIONS.get(msgtype)
    if found is None:
        store = typestore()
        if msgtype not in store.types:
            raise KeyError(msgtype)
        found = (store.generate_msgdef(msgtype, ros_version=2)[0], store.hash_rihs01(msgtype))
        _DEFINITIONS[msgtype] = found
        try:                         # best effort: a read-only home only costs time
            path = _definitions_file()
            path.parent.mkdir(parents=True, exist_ok=True)
            tmp = path.with_name(f"{path.name}.{os.getpid()}.tmp")
            tmp.write_text(json.dumps(_DEFINITIONS, indent=0, sort_keys=True))
            os.replace(tmp, path)
        except OSError:
            pass
    return found


def _definitions_file() -> Path:
    from importlib.metadata import version
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "chute" / "msgdefs" / f"rosbags-{version('rosbags')}-jazzy.json"


class _Types:
    """``typestore().types`` looked up when a message is built."""

    def __getitem__(self, msgtype: str) -> type:
        return typestore().types[msgtype]


_T = _Types()
_NS_PER_S = 1_000_000_000
_INT32_MAX = 2**31 - 1
_QUAT_NORM_TOL = 1e-6   # a renormalised float64 quaternion is within ~1e-15 of unit norm

# The constants of visualization_msgs/Marker and diagnostic_msgs/DiagnosticStatus
# (tests/test_messages.py checks them against the type store's).
MARKER_KINDS = {
    "arrow": 0, "cube": 1, "sphere": 2, "cylinder": 3, "line_strip": 4, "line_list": 5,
    "triangle_list": 11,
}
"""visualization_msgs/Marker types this module builds, by name."""

_MARKER_ACTIONS = {"add": 0, "delete": 2, "deleteall": 3}

DIAGNOSTIC_LEVELS = {"OK": 0, "WARN": 1, "ERROR": 2, "STALE": 3}
"""diagnostic_msgs/DiagnosticStatus levels by name."""


# --- bytes -------------------------------------------------------------------------------

def serialize(msg: Any) -> bytes:
    """CDR bytes of a type-store message, little endian, as a subscriber receives them.

    The CDR data is zero-padded to a multiple of 4 bytes: rmw_fastrtps delivers every
    payload that way (RTPS alignment), so bytes published raw come back from a raw
    subscription, and so into a live bag, unchanged. rosbags, rclpy and mcap_ros2 ignore
    up to 3 trailing bytes. The result is ``bytes`` (not a memoryview): ``rclpy``
    publishes raw data only when given ``bytes``.
    """
    data = typestore().serialize_cdr(msg, msg.__msgtype__)
    return bytes(data) + b"\0" * (-len(data) % 4)


def deserialize(data: bytes | memoryview, msgtype: str) -> Any:
    """Type-store message of type ``msgtype`` (e.g. ``'std_msgs/msg/String'``) from CDR bytes."""
    return typestore().deserialize_cdr(data, msgtype)


# --- time --------------------------------------------------------------------------------

def to_ns(t_s: float) -> int:
    """Time ``t_s`` (s) as integer nanoseconds, exact.

    The exact binary value of the float times 1e9, rounded half to even (so 0.1 s gives
    100_000_000 ns). Integers are converted without rounding.
    """
    if type(t_s) is float:                 # 0 <= t < 2**31 s: compiled, exact (ns_of)
        ns = ns_of(t_s)
        if ns >= 0:
            return int(ns)
    if isinstance(t_s, Integral):
        return int(t_s) * _NS_PER_S
    value = float(t_s)
    if not math.isfinite(value):
        raise ValueError(f"t_s = {t_s!r} (must be a finite time in s)")
    # exact: value = n / d with d a power of two; round n * 1e9 / d half to even
    n, d = value.as_integer_ratio()
    q, r = divmod(n * _NS_PER_S, d)
    if 2 * r > d or (2 * r == d and q % 2):
        q += 1
    return q


def stamp(t_s: float) -> Any:
    """builtin_interfaces/Time of ``t_s`` (s): ``sec`` and ``nanosec`` in [0, 1e9), exact ns."""
    return _time_from_ns(to_ns(t_s), "t_s", t_s)


def _time_from_ns(ns: int, what: str, shown: Any,
                  msgtype: str = "builtin_interfaces/msg/Time") -> Any:
    sec, nanosec = divmod(ns, _NS_PER_S)
    if not -_INT32_MAX - 1 <= sec <= _INT32_MAX:
        raise ValueError(f"{what} = {shown!r} (must fit int32 seconds, |t| < 2**31 s)")
    return _T[msgtype](sec=sec, nanosec=nanosec)


def _header(t_s: float, frame_id: str) -> Any:
    if not isinstance(frame_id, str):
        raise TypeError(f"frame_id = {frame_id!r} (must be a str)")
    return _T["std_msgs/msg/Header"](stamp=stamp(t_s), frame_id=frame_id)


# --- geometry pieces ---------------------------------------------------------------------

def _floats(values: Iterable[float], n: int, what: str) -> list[float]:
    if isinstance(values, (tuple, list)) and len(values) == n and not any(
            isinstance(v, (tuple, list, np.ndarray)) for v in values):
        return [float(v) for v in values]          # the common case, without numpy
    out = [float(v) for v in np.asarray(values, dtype=np.float64).reshape(-1)]
    if len(out) != n:
        raise ValueError(f"{what} = {values!r} (must have {n} elements)")
    return out


def _point(p: Sequence[float], what: str = "position") -> Any:
    x, y, z = _floats(p, 3, what)
    return _T["geometry_msgs/msg/Point"](x=x, y=y, z=z)


def _vector3(v: Sequence[float], what: str) -> Any:
    x, y, z = _floats(v, 3, what)
    return _T["geometry_msgs/msg/Vector3"](x=x, y=y, z=z)


def _quaternion(q: Sequence[float], what: str = "quat_xyzw") -> Any:
    x, y, z, w = _floats(q, 4, what)
    norm = math.sqrt(x * x + y * y + z * z + w * w)
    if not abs(norm - 1.0) <= _QUAT_NORM_TOL:
        raise ValueError(f"{what} = {tuple(q)!r} (must be a unit quaternion (x, y, z, w), "
                         f"norm {norm:.9g})")
    return _T["geometry_msgs/msg/Quaternion"](x=x, y=y, z=z, w=w)


def _pose(position: Sequence[float], quat_xyzw: Sequence[float]) -> Any:
    return _T["geometry_msgs/msg/Pose"](position=_point(position),
                                        orientation=_quaternion(quat_xyzw))


def _twist(linear: Sequence[float], angular: Sequence[float]) -> Any:
    return _T["geometry_msgs/msg/Twist"](linear=_vector3(linear, "linear velocity"),
                  angular=_vector3(angular, "angular velocity"))


def _covariance(cov: Any, n: int, what: str) -> np.ndarray:
    """Row-major n x n covariance as a flat float64 array; None gives zeros (unknown)."""
    if cov is None:
        return np.zeros(n * n, dtype=np.float64)
    flat = np.array(cov, dtype=np.float64).reshape(-1)
    if flat.size != n * n:
        raise ValueError(f"{what}: {flat.size} elements (must be {n}x{n} = {n * n}, row-major)")
    return flat


# --- messages ----------------------------------------------------------------------------

def pose_stamped(t_s: float, frame_id: str, position_xyz: Sequence[float],
                 quat_xyzw: Sequence[float]) -> Any:
    """geometry_msgs/PoseStamped: position (m) and orientation of a body in ``frame_id``."""
    return _T["geometry_msgs/msg/PoseStamped"](header=_header(t_s, frame_id),
                                               pose=_pose(position_xyz, quat_xyzw))


def odometry(t_s: float, frame_id: str, child_frame_id: str, position: Sequence[float],
             quat_xyzw: Sequence[float], linear_velocity_child: Sequence[float],
             angular_velocity_child: Sequence[float], pose_cov: Any = None,
             twist_cov: Any = None) -> Any:
    """nav_msgs/Odometry of body ``child_frame_id`` in ``frame_id`` (REP-105).

    Pose (m, unit quaternion) is in ``frame_id``; the twist (m/s, rad/s) is the body's
    velocity expressed in ``child_frame_id``. Covariances are 6x6 row-major over
    (x, y, z, rot x, rot y, rot z) in m^2, rad^2 and (m/s)^2, (rad/s)^2; None gives zeros.
    """
    cls = _T["nav_msgs/msg/Odometry"]
    pose = _T["geometry_msgs/msg/PoseWithCovariance"](
        pose=_pose(position, quat_xyzw), covariance=_covariance(pose_cov, 6, "pose_cov"))
    twist = _T["geometry_msgs/msg/TwistWithCovariance"](
        twist=_twist(linear_velocity_child, angular_velocity_child),
        covariance=_covariance(twist_cov, 6, "twist_cov"))
    return cls(header=_header(t_s, frame_id), child_frame_id=child_frame_id, pose=pose,
               twist=twist)


def imu(t_s: float, frame_id: str, quat_xyzw: Sequence[float] | None,
        angular_velocity: Sequence[float] | None, linear_acceleration: Sequence[float] | None,
        orientation_cov: Any = None, angular_velocity_cov: Any = None,
        linear_acceleration_cov: Any = None) -> Any:
    """sensor_msgs/Imu of the sensor frame ``frame_id``.

    ``quat_xyzw`` is the sensor orientation in the world frame; ``angular_velocity``
    (rad/s) and ``linear_acceleration`` (specific force, m/s^2: at rest an accelerometer
    reads +9.81 along up, REP-145) are in ``frame_id``. A quantity given as None is marked
    "not provided" the way Imu.msg asks: covariance element 0 is -1 (the value is left at
    the message default). A covariance given as None for a provided quantity is all
    zeros ("unknown"). Covariances are 3x3 row-major, rad^2, (rad/s)^2, (m/s^2)^2.
    """
    def part(value, cov, name, build, default):
        if value is None:
            missing = np.zeros(9, dtype=np.float64)
            missing[0] = -1.0
            return default, missing
        return build(value, name), _covariance(cov, 3, f"{name}_cov")

    orientation, o_cov = part(quat_xyzw, orientation_cov, "orientation", _quaternion,
                              _T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0))
    omega, w_cov = part(angular_velocity, angular_velocity_cov, "angular_velocity", _vector3,
                        _T["geometry_msgs/msg/Vector3"](x=0.0, y=0.0, z=0.0))
    accel, a_cov = part(linear_acceleration, linear_acceleration_cov, "linear_acceleration",
                        _vector3, _T["geometry_msgs/msg/Vector3"](x=0.0, y=0.0, z=0.0))
    return _T["sensor_msgs/msg/Imu"](
        header=_header(t_s, frame_id), orientation=orientation, orientation_covariance=o_cov,
        angular_velocity=omega, angular_velocity_covariance=w_cov,
        linear_acceleration=accel, linear_acceleration_covariance=a_cov)


def wrench_stamped(t_s: float, frame_id: str, force: Sequence[float],
                   torque: Sequence[float]) -> Any:
    """geometry_msgs/WrenchStamped: force (N) and torque (N m) expressed in ``frame_id``."""
    wrench = _T["geometry_msgs/msg/Wrench"](force=_vector3(force, "force"),
                                            torque=_vector3(torque, "torque"))
    return _T["geometry_msgs/msg/WrenchStamped"](header=_header(t_s, frame_id), wrench=wrench)


def twist_with_covariance_stamped(t_s: float, frame_id: str, linear: Sequence[float],
                                  angular: Sequence[float], covariance: Any = None) -> Any:
    """geometry_msgs/TwistWithCovarianceStamped: velocity (m/s, rad/s) in ``frame_id``.

    ``covariance`` is 6x6 row-major over (x, y, z, rot x, rot y, rot z); None gives zeros.
    """
    twist = _T["geometry_msgs/msg/TwistWithCovariance"](
        twist=_twist(linear, angular), covariance=_covariance(covariance, 6, "covariance"))
    return _T["geometry_msgs/msg/TwistWithCovarianceStamped"](header=_header(t_s, frame_id),
                                                              twist=twist)


def vector3_stamped(t_s: float, frame_id: str, v: Sequence[float]) -> Any:
    """geometry_msgs/Vector3Stamped: a vector (SI unit of the quantity) in ``frame_id``."""
    return _T["geometry_msgs/msg/Vector3Stamped"](header=_header(t_s, frame_id),
                                                  vector=_vector3(v, "v"))


def joint_state(t_s: float, names: Sequence[str], positions: Sequence[float],
                velocities: Sequence[float] = (), efforts: Sequence[float] = ()) -> Any:
    """sensor_msgs/JointState carrying a named state vector (units as each name says).

    Each of ``positions``, ``velocities``, ``efforts`` is empty or as long as ``names``
    (JointState.msg). The header frame id is empty.
    """
    names = list(names)
    if not all(isinstance(n, str) for n in names):
        raise TypeError(f"joint_state: names = {names!r} (must be str)")
    arrays = []
    for what, values in (("positions", positions), ("velocities", velocities),
                         ("efforts", efforts)):
        arr = np.array(values, dtype=np.float64).reshape(-1)
        if arr.size not in (0, len(names)):
            raise ValueError(f"joint_state: {what} has {arr.size} values for {len(names)} names "
                             "(must be empty or one per name)")
        arrays.append(arr)
    return _T["sensor_msgs/msg/JointState"](header=_header(t_s, ""), name=names,
                                            position=arrays[0], velocity=arrays[1],
                                            effort=arrays[2])


def string(text: str) -> Any:
    """std_msgs/String."""
    if not isinstance(text, str):
        raise TypeError(f"text = {text!r} (must be a str)")
    return _T["std_msgs/msg/String"](data=text)


def clock(t_s: float) -> Any:
    """rosgraph_msgs/Clock at simulation time ``t_s`` (s), for ``/clock``."""
    return _T["rosgraph_msgs/msg/Clock"](clock=stamp(t_s))


def diagnostic_array(t_s: float, statuses: Iterable[tuple]) -> Any:
    """diagnostic_msgs/DiagnosticArray from ``(level, name, message, hardware_id, values)``.

    ``level`` is one of 'OK', 'WARN', 'ERROR', 'STALE'; ``values`` maps str keys to str
    values (format numbers, with their unit, before calling).
    """
    KeyValue = _T["diagnostic_msgs/msg/KeyValue"]
    out = []
    for level, name, message, hardware_id, values in statuses:
        number, pairs = _checked_status(level, name, values)
        out.append(_T["diagnostic_msgs/msg/DiagnosticStatus"](
            level=number, name=name, message=message, hardware_id=hardware_id,
            values=[KeyValue(key=k, value=v) for k, v in pairs]))
    return _T["diagnostic_msgs/msg/DiagnosticArray"](header=_header(t_s, ""), status=out)


def _checked_status(level: str, name: str, values: dict) -> tuple[int, list]:
    """A diagnostic status's level number and its (key, value) pairs, checked."""
    if level not in DIAGNOSTIC_LEVELS:
        raise ValueError(f"diagnostic status {name!r}: level = {level!r} "
                         f"(must be one of {', '.join(DIAGNOSTIC_LEVELS)})")
    pairs = list(values.items())
    for key, value in pairs:
        if not isinstance(key, str) or not isinstance(value, str):
            raise TypeError(f"diagnostic status {name!r}: {key!r}: {value!r} "
                            "(keys and values must be str)")
    return DIAGNOSTIC_LEVELS[level], pairs


# --- markers -----------------------------------------------------------------------------

def marker(t_s: float, frame_id: str, ns: str, marker_id: int, kind: str, *,
           position: Sequence[float] = (0.0, 0.0, 0.0),
           quat_xyzw: Sequence[float] = (0.0, 0.0, 0.0, 1.0),
           scale: Sequence[float] = (1.0, 1.0, 1.0),
           rgba: Sequence[float] = (1.0, 1.0, 1.0, 1.0),
           points: Any = (), action: str = "add", frame_locked: bool = False,
           lifetime_s: float = 0.0) -> Any:
    """visualization_msgs/Marker of ``kind`` (a key of :data:`MARKER_KINDS`).

    The pose (m, unit quaternion) places the marker in ``frame_id``; ``points`` (N x 3, m)
    are in that pose's frame. ``scale`` (m) means, per kind: sphere/cube/cylinder the
    diameters/sizes along x, y, z (a cylinder's axis is z); line_strip/line_list the line
    width in x; arrow from pose the length, shaft and head diameter, or from two points
    the shaft diameter, head diameter and head length; triangle_list a scale factor.
    ``rgba`` is 0..1 (float32 in the message). ``lifetime_s`` 0 means forever.
    ``action`` is 'add', 'delete' (this ns and id) or 'deleteall'.
    """
    if kind not in MARKER_KINDS:
        raise ValueError(f"marker {ns!r}/{marker_id}: kind = {kind!r} "
                         f"(must be one of {', '.join(MARKER_KINDS)})")
    if action not in _MARKER_ACTIONS:
        raise ValueError(f"marker {ns!r}/{marker_id}: action = {action!r} "
                         f"(must be one of {', '.join(_MARKER_ACTIONS)})")
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 3) if len(points) else np.zeros((0, 3))
    need = {"line_list": 2, "triangle_list": 3}.get(kind, 1)
    if len(pts) % need or (kind == "arrow" and len(pts) not in (0, 2)) or (
            kind in ("sphere", "cube", "cylinder") and len(pts)):
        raise ValueError(f"marker {ns!r}/{marker_id}: {len(pts)} points for kind {kind!r} "
                         "(line_list: pairs, triangle_list: triples, arrow: 0 or 2, "
                         "sphere/cube/cylinder: none)")
    if lifetime_s < 0:
        raise ValueError(f"marker {ns!r}/{marker_id}: lifetime_s = {lifetime_s!r} (must be >= 0)")
    r, g, b, a = _floats(rgba, 4, "rgba")
    empty_u8 = np.zeros(0, dtype=np.uint8)
    point = _T["geometry_msgs/msg/Point"]
    return _T["visualization_msgs/msg/Marker"](
        header=_header(t_s, frame_id), ns=ns, id=int(marker_id), type=MARKER_KINDS[kind],
        action=_MARKER_ACTIONS[action], pose=_pose(position, quat_xyzw),
        scale=_vector3(scale, "scale"), color=_T["std_msgs/msg/ColorRGBA"](r=r, g=g, b=b, a=a),
        lifetime=_time_from_ns(to_ns(lifetime_s), "lifetime_s", lifetime_s,
                                "builtin_interfaces/msg/Duration"),
        frame_locked=bool(frame_locked),
        points=[point(x=float(x), y=float(y), z=float(z)) for x, y, z in pts],
        colors=[], texture_resource="",
        texture=_T["sensor_msgs/msg/CompressedImage"](header=_header(0, ""), format="",
                                                      data=empty_u8),
        uv_coordinates=[], text="", mesh_resource="",
        mesh_file=_T["visualization_msgs/msg/MeshFile"](filename="", data=empty_u8),
        mesh_use_embedded_materials=False)


def marker_array(markers: Iterable[Any]) -> Any:
    """visualization_msgs/MarkerArray of the given markers, in order."""
    return _T["visualization_msgs/msg/MarkerArray"](markers=list(markers))


def canopy_dome_points(radius_m: float, height_m: float, n_azimuth: int = 24,
                       n_rings: int = 6) -> np.ndarray:
    """Triangle vertices (N x 3, m) of a half-ellipsoid canopy for a 'triangle_list' marker.

    The skirt is the circle of ``radius_m`` in the z = 0 plane and the apex is at
    (0, 0, ``height_m``): place the marker with its +z along the canopy axis, away from
    the payload. The report's canopy is radius 0.36 D0, height 0.325 D0 (eqs. 49-50).
    Triangles wind counter-clockwise seen from outside.
    """
    if radius_m <= 0 or height_m <= 0 or n_azimuth < 3 or n_rings < 1:
        raise ValueError(f"canopy_dome_points({radius_m!r}, {height_m!r}, {n_azimuth!r}, "
                         f"{n_rings!r}) (radius and height must be > 0, n_azimuth >= 3, "
                         "n_rings >= 1)")
    polar = np.linspace(0.0, 0.5 * np.pi, n_rings + 1)           # 0 at skirt, pi/2 at apex
    azim = np.linspace(0.0, 2.0 * np.pi, n_azimuth + 1)
    ring = [np.column_stack([radius_m * np.cos(p) * np.cos(azim),
                             radius_m * np.cos(p) * np.sin(azim),
                             np.full_like(azim, height_m * np.sin(p))]) for p in polar]
    tris = []
    for k in range(n_rings):
        lo, hi = ring[k], ring[k + 1]
        for j in range(n_azimuth):
            tris += [lo[j], lo[j + 1], hi[j + 1]]
            if k < n_rings - 1:                                  # top ring is one point
                tris += [lo[j], hi[j + 1], hi[j]]
    return np.array(tris)


# --- fast CDR for the per-step messages --------------------------------------------------
# The dynamics and environment publish a dozen fixed-layout messages every step; the
# generic type-store serializer costs ~35 us each, these ~3 us. They produce the same
# bytes as ``serialize`` of the matching constructor (tests/test_messages.py checks it
# field for field on random values), so they are an implementation detail of speed.

_ENCAPSULATION = b"\x00\x01\x00\x00"
_STAMP = struct.Struct("<iI")
_ZERO9 = (0.0,) * 9
_ZERO36 = (0.0,) * 36


_PADS = (b"", b"\0", b"\0\0", b"\0\0\0")
_U32 = struct.Struct("<I").pack


class _Cdr:
    __slots__ = ("parts", "n")

    def __init__(self):
        self.parts = [_ENCAPSULATION]
        self.n = 0                       # offset from the start of the CDR body

    def align(self, a: int) -> None:
        pad = -self.n % a
        if pad:
            self.parts.append(b"\0" * pad)
            self.n += pad

    def raw(self, b: bytes) -> None:
        self.parts.append(b)
        self.n += len(b)

    def string(self, b: bytes) -> None:
        self.encoded_strings((b,))

    def strings(self, texts) -> None:
        """CDR strings of ``texts`` (str), one after another."""
        self.encoded_strings([text.encode() for text in texts])

    def encoded_strings(self, encoded) -> None:
        """CDR strings (UTF-8 bytes) one after another, each aligned to 4, in one loop (a
        mode table's DiagnosticArray has ~700 of them)."""
        parts, n = self.parts, self.n
        for b in encoded:
            pad = -n % 4
            size = len(b) + 1
            parts.append(_PADS[pad] + _U32(size) + b + b"\0")
            n += pad + 4 + size
        self.n = n

    def header(self, t_s: float, frame: bytes) -> None:
        sec, nsec = divmod(to_ns(t_s), _NS_PER_S)
        self.raw(struct.pack("<iI", sec, nsec))
        self.string(frame)

    def doubles(self, values) -> None:
        self.align(8)
        self.raw(struct.pack(f"<{len(values)}d", *values))

    def double_seq(self, values) -> None:
        self.align(4)
        self.raw(struct.pack("<I", len(values)))
        if values:
            self.doubles(values)

    def done(self) -> bytes:
        data = b"".join(self.parts)
        return data + b"\0" * (-len(data) % 4)


def clock_bytes(t_s: float) -> bytes:
    """Same bytes as ``serialize(clock(t_s))``."""
    sec, nsec = divmod(to_ns(t_s), _NS_PER_S)
    return _ENCAPSULATION + struct.pack("<iI", sec, nsec)


def stamped_bytes(layout, t_s, *blocks) -> bytes:
    """A fixed-layout message from its ``layout`` (template, offset of its first double:
    :func:`frame_layout`, :func:`twist_layout`, :func:`vector3_layout`,
    :func:`joint_state_layout`): the stamp of ``t_s`` and each (offset from the first
    double, values) block of doubles written in; the bytes of the type's packer."""
    template, at = layout
    sec, nsec = divmod(to_ns(t_s), _NS_PER_S)
    b = bytearray(template)
    _STAMP.pack_into(b, 4, sec, nsec)
    for offset, values in blocks:
        _doubles(len(values)).pack_into(b, at + offset, *values)
    return bytes(b)


@functools.lru_cache(maxsize=64)
def frame_layout(kind: str, frame_id: str, child_frame_id: str = "") -> tuple:
    """(template at t = 0 with zero numbers, offset of its first double) of a pose,
    odometry or wrench message in these frames, built once by the CDR writer."""
    c = _Cdr()
    c.header(0, frame_id.encode())
    if kind == "odometry":
        c.string(child_frame_id.encode())
    at = _doubles_at(c)
    count = {"pose": 7, "odometry": 7 + 36 + 6 + 36, "wrench": 6}[kind]
    c.doubles((0.0,) * count)
    return c.done(), at


def pose_stamped_bytes(t_s, frame_id: str, position, quat_xyzw) -> bytes:
    """Same bytes as ``serialize(pose_stamped(...))``."""
    return stamped_bytes(frame_layout("pose", frame_id), t_s, (0, (*position, *quat_xyzw)))


def odometry_bytes(t_s, frame_id: str, child_frame_id: str, position, quat_xyzw,
                   linear_velocity_child, angular_velocity_child) -> bytes:
    """Same bytes as ``serialize(odometry(...))`` with zero (unknown) covariances."""
    return stamped_bytes(frame_layout("odometry", frame_id, child_frame_id), t_s,
                    (0, (*position, *quat_xyzw)),
                    (8 * 43, (*linear_velocity_child, *angular_velocity_child)))


def imu_bytes(t_s, frame_id: str, quat_xyzw, angular_velocity, linear_acceleration) -> bytes:
    """Same bytes as ``serialize(imu(...))`` with zero (unknown) covariances."""
    c = _Cdr()
    c.header(t_s, frame_id.encode())
    c.doubles((*quat_xyzw, *_ZERO9, *angular_velocity, *_ZERO9, *linear_acceleration, *_ZERO9))
    return c.done()


def wrench_stamped_bytes(t_s, frame_id: str, force, torque) -> bytes:
    """Same bytes as ``serialize(wrench_stamped(...))``."""
    return stamped_bytes(frame_layout("wrench", frame_id), t_s, (0, (*force, *torque)))


def twist_with_covariance_stamped_bytes(t_s, frame_id: str, linear, angular, covariance) -> bytes:
    """Same bytes as ``serialize(twist_with_covariance_stamped(...))``: the layout with its
    covariance built once per frame and covariance (the environment's answers, one per
    pose), the stamp and the six doubles written in."""
    return stamped_bytes(_twist_layout(frame_id, _key(covariance)), t_s, (0, (*linear, *angular)))


@functools.lru_cache(maxsize=16)
def _twist_layout(frame_id: str, covariance: tuple) -> tuple:
    """(bytes of a TwistWithCovarianceStamped in ``frame_id`` with this covariance and zero
    twist at t = 0, byte offset of its first double)."""
    c = _Cdr()
    c.header(0, frame_id.encode())
    at = _doubles_at(c)
    c.doubles((0.0,) * 6 + tuple(covariance))
    return c.done(), at


def vector3_stamped_bytes(t_s, frame_id: str, v) -> bytes:
    """Same bytes as ``serialize(vector3_stamped(...))``."""
    return stamped_bytes(vector3_layout(frame_id), t_s, (0, tuple(v)))


@functools.lru_cache(maxsize=16)
def vector3_layout(frame_id: str) -> tuple:
    """(bytes of a Vector3Stamped in ``frame_id`` with a zero vector at t = 0, byte offset
    of its first double)."""
    c = _Cdr()
    c.header(0, frame_id.encode())
    at = _doubles_at(c)
    c.doubles((0.0,) * 3)
    return c.done(), at


def twist_layout(frame_id: str, covariance) -> tuple:
    """(bytes of a TwistWithCovarianceStamped in ``frame_id`` with this covariance (36)
    and a zero twist at t = 0, byte offset of its first double): held by a node that
    sends many, for :func:`stamped_bytes`."""
    return _twist_layout(frame_id, _key(covariance))


def joint_state_bytes(t_s, names, positions) -> bytes:
    """Same bytes as ``serialize(joint_state(t_s, names, positions))`` (no velocities,
    no efforts, empty frame id). The layout (names, lengths, padding) is built once per
    name list and count: a run's /chute/state has 38 names, every output time."""
    positions = tuple(positions)
    layout = joint_state_layout(tuple(names), len(positions))
    return stamped_bytes(layout, t_s, *([(0, positions)] if positions else []))


@functools.lru_cache(maxsize=32)
def joint_state_layout(names: tuple, count: int) -> tuple:
    """(bytes of a JointState with these names and ``count`` zero positions at t = 0,
    byte offset of its first position)."""
    c = _Cdr()
    c.header(0, b"")
    c.align(4)
    c.raw(struct.pack("<I", len(names)))
    for name in names:
        c.string(name.encode())
    c.align(4)
    c.raw(struct.pack("<I", count))
    at = _doubles_at(c) if count else None
    if count:
        c.raw(bytes(8 * count))
    c.double_seq(())
    c.double_seq(())
    return c.done(), at


# --- the same bytes for many messages at once ---------------------------------------------
# A run's fixed-layout messages differ only in their numbers: the layout (strings, sequence
# lengths, padding) is built once by the scalar packers above, and the stamps and doubles
# of every message are written into a copy of it per row of a uint8 array. The results
# equal the scalar packers' bytes (tests/test_messages.py checks it on random values).


def stamps_ns(times_s) -> np.ndarray:
    """:func:`to_ns` of every time (s), exact, as int64 nanoseconds: compiled
    (:func:`chute_common.cdr_rows.ns_of`) for 0 <= t < 2**31 s, the others (negative,
    later or not finite) through :func:`to_ns` one by one."""
    t = np.ascontiguousarray(times_s, dtype=np.float64).reshape(-1)
    ns = stamps_rows(t)
    if len(ns) and ns.min() < 0:
        for k in np.flatnonzero(ns < 0).tolist():
            ns[k] = to_ns(float(t[k]))
    return ns


@functools.lru_cache(maxsize=None)
def _doubles(count: int) -> struct.Struct:
    """The little-endian packer of ``count`` doubles."""
    return struct.Struct(f"<{count}d")


def _rows(template: bytes, ns: np.ndarray, blocks) -> list[bytes]:
    """Copies of ``template``, one per stamp, with the header stamp at body offset 0 and
    each (offset, values (n, k)) block of doubles written in; the rows as bytes.

    A few rows (a step of the dynamics node: one or two of each sensor) are packed one by
    one with ``struct`` (the same IEEE bytes), where numpy's per-call cost would be most
    of the time."""
    n = len(ns)
    if n <= 16:
        rows = []
        for offset, values in blocks:
            v = np.asarray(values, dtype=np.float64).reshape(n, -1)
            rows.append((offset, _doubles(v.shape[1]).pack_into, v.tolist()))
        out = []
        for i, stamp in enumerate(np.asarray(ns).tolist()):
            sec, nsec = divmod(int(stamp), _NS_PER_S)
            if not -_INT32_MAX - 1 <= sec <= _INT32_MAX:
                raise ValueError("stamps must fit int32 seconds (|t| < 2**31 s)")
            b = bytearray(template)
            _STAMP.pack_into(b, 4, sec, nsec)
            for offset, pack, values in rows:
                pack(b, offset, *values[i])
            out.append(bytes(b))
        return out
    size = len(template)
    buf = np.empty((n, size), dtype=np.uint8)
    buf[:] = np.frombuffer(template, dtype=np.uint8)
    sec, nsec = np.divmod(ns, _NS_PER_S)
    if n and not (-_INT32_MAX - 1 <= sec.min() and sec.max() <= _INT32_MAX):
        raise ValueError("stamps must fit int32 seconds (|t| < 2**31 s)")
    buf[:, 4:8].view("<i4")[:, 0] = sec
    buf[:, 8:12].view("<u4")[:, 0] = nsec
    for offset, values in blocks:
        values = np.asarray(values, dtype=np.float64).reshape(n, -1)
        buf[:, offset:offset + 8 * values.shape[1]].view("<f8")[:] = values
    flat = buf.tobytes()
    return [flat[i * size:(i + 1) * size] for i in range(n)]


def _doubles_at(c: _Cdr) -> int:
    """Byte offset (from the message start) of doubles following what ``c`` holds."""
    c.align(8)
    return 4 + c.n


def clock_bytes_many(ns) -> list[bytes]:
    """:func:`clock_bytes` of every stamp (int ns)."""
    return _rows(clock_bytes(0), np.asarray(ns, dtype=np.int64), ())


def pose_stamped_bytes_many(ns, frame_id: str, position, quat_xyzw) -> list[bytes]:
    """:func:`pose_stamped_bytes` row by row: positions (n, 3), quaternions (n, 4)."""
    c = _Cdr()
    c.header(0, frame_id.encode())
    at = _doubles_at(c)
    return _rows(pose_stamped_bytes(0, frame_id, (0.0,) * 3, (0.0, 0.0, 0.0, 1.0)),
                 np.asarray(ns, dtype=np.int64), [(at, np.hstack([position, quat_xyzw]))])


def odometry_bytes_many(ns, frame_id: str, child_frame_id: str, position, quat_xyzw,
                        linear_velocity_child, angular_velocity_child) -> list[bytes]:
    """:func:`odometry_bytes` row by row (zero covariances)."""
    c = _Cdr()
    c.header(0, frame_id.encode())
    c.string(child_frame_id.encode())
    at = _doubles_at(c)
    ns = np.asarray(ns, dtype=np.int64)
    template = odometry_bytes(0, frame_id, child_frame_id, (0.0,) * 3, (0.0, 0.0, 0.0, 1.0),
                              (0.0,) * 3, (0.0,) * 3)
    return _rows(template, ns, [(at, np.hstack([position, quat_xyzw])),
                                (at + 8 * 43, np.hstack([linear_velocity_child,
                                                         angular_velocity_child]))])


def imu_bytes_many(ns, frame_id: str, quat_xyzw, angular_velocity,
                   linear_acceleration) -> list[bytes]:
    """:func:`imu_bytes` row by row (zero covariances)."""
    c = _Cdr()
    c.header(0, frame_id.encode())
    at = _doubles_at(c)
    template = imu_bytes(0, frame_id, (0.0, 0.0, 0.0, 1.0), (0.0,) * 3, (0.0,) * 3)
    return _rows(template, np.asarray(ns, dtype=np.int64),
                 [(at, quat_xyzw), (at + 8 * 13, angular_velocity),
                  (at + 8 * 25, linear_acceleration)])


def wrench_stamped_bytes_many(ns, frame_id: str, force, torque) -> list[bytes]:
    """:func:`wrench_stamped_bytes` row by row."""
    c = _Cdr()
    c.header(0, frame_id.encode())
    at = _doubles_at(c)
    return _rows(wrench_stamped_bytes(0, frame_id, (0.0,) * 3, (0.0,) * 3),
                 np.asarray(ns, dtype=np.int64), [(at, np.hstack([force, torque]))])


def twist_with_covariance_stamped_bytes_many(ns, frame_id: str, linear, angular,
                                             covariance) -> list[bytes]:
    """:func:`twist_with_covariance_stamped_bytes` row by row; one covariance (36) for all."""
    c = _Cdr()
    c.header(0, frame_id.encode())
    at = _doubles_at(c)
    template = twist_with_covariance_stamped_bytes(0, frame_id, (0.0,) * 3, (0.0,) * 3,
                                                   tuple(float(v) for v in covariance))
    return _rows(template, np.asarray(ns, dtype=np.int64),
                 [(at, np.hstack([linear, angular]))])


def vector3_stamped_bytes_many(ns, frame_id: str, v) -> list[bytes]:
    """:func:`vector3_stamped_bytes` row by row."""
    c = _Cdr()
    c.header(0, frame_id.encode())
    at = _doubles_at(c)
    return _rows(vector3_stamped_bytes(0, frame_id, (0.0,) * 3),
                 np.asarray(ns, dtype=np.int64), [(at, v)])


def joint_state_bytes_many(ns, names, positions) -> list[bytes]:
    """:func:`joint_state_bytes` row by row: the same names, positions (n, len(names))."""
    names = list(names)
    c = _Cdr()
    c.header(0, b"")
    c.align(4)
    c.raw(struct.pack("<I", len(names)))
    for name in names:
        c.string(name.encode())
    c.align(4)
    c.raw(struct.pack("<I", len(names)))
    at = _doubles_at(c)
    template = joint_state_bytes(0, names, [0.0] * len(names))
    return _rows(template, np.asarray(ns, dtype=np.int64),
                 [(at, positions)] if names else [])


def string_bytes(text: str) -> bytes:
    """Same bytes as ``serialize(string(text))``."""
    if not isinstance(text, str):
        raise TypeError(f"text = {text!r} (must be a str)")
    c = _Cdr()
    c.string(text.encode())
    return c.done()


def string_text(data) -> str:
    """The text of std_msgs/String CDR bytes (either byte order), the inverse of
    :func:`string_bytes`, without the type store (~0.2 s to build in a process that needs
    nothing else of it). ValueError for bytes that are not one."""
    try:
        order = "<" if data[1] == 1 else ">"          # encapsulation: CDR_LE / CDR_BE
        (n,) = struct.unpack_from(order + "I", data, 4)
    except (IndexError, TypeError, struct.error) as exc:
        raise ValueError(f"not a std_msgs/String ({exc})") from None
    if n == 0 or 8 + n > len(data) or data[7 + n] != 0:
        raise ValueError(f"not a std_msgs/String (a string of {n} bytes with its "
                         f"terminator in a message of {len(data)})")
    return bytes(data[8:7 + n]).decode("utf-8")


def diagnostic_array_bytes(t_s: float, statuses: Iterable[tuple]) -> bytes:
    """Same bytes as ``serialize(diagnostic_array(t_s, statuses))``, with its checks."""
    statuses = list(statuses)
    c = _Cdr()
    c.header(t_s, b"")
    c.align(4)
    c.raw(struct.pack("<I", len(statuses)))
    for level, name, message, hardware_id, values in statuses:
        number, pairs = _checked_status(level, name, values)
        c.raw(struct.pack("<B", number))
        for text in (name, message, hardware_id):
            if not isinstance(text, str):
                raise TypeError(f"diagnostic status {name!r}: {text!r} (must be a str)")
        c.strings((name, message, hardware_id))
        c.align(4)
        c.raw(struct.pack("<I", len(pairs)))
        c.strings([text for pair in pairs for text in pair])
    return c.done()


def marker_array_bytes(markers) -> bytes:
    """Same bytes as ``serialize(marker_array([marker(...), ...]))`` for markers given as
    (t_s, frame_id, ns, id, kind, position, quat_xyzw, scale, rgba, points (N, 3)), each
    with action 'add', lifetime 0, not frame-locked and no colours, texture, text or mesh."""
    c = _Cdr()
    c.raw(struct.pack("<I", len(markers)))
    for t_s, frame_id, ns, marker_id, kind, position, quat, scale, rgba, points in markers:
        c.align(4)
        c.header(t_s, frame_id.encode())
        c.string(ns.encode())
        c.align(4)
        c.raw(struct.pack("<iii", int(marker_id), MARKER_KINDS[kind], _MARKER_ACTIONS["add"]))
        c.doubles((*position, *quat, *scale))
        c.align(4)
        c.raw(struct.pack("<4fiI?", *rgba, 0, 0, False))
        pts = np.asarray(points, dtype=np.float64).reshape(-1, 3)
        c.align(4)
        c.raw(struct.pack("<I", len(pts)))
        if len(pts):
            c.align(8)
            c.raw(pts.astype("<f8").tobytes())
        c.align(4)
        c.raw(struct.pack("<I", 0))                       # colors
        c.string(b"")                                    # texture_resource
        c.align(4)
        c.header(0, b"")                                 # texture: header, format, data
        c.string(b"")
        c.align(4)
        c.raw(struct.pack("<I", 0))
        c.align(4)
        c.raw(struct.pack("<I", 0))                       # uv_coordinates
        c.string(b"")                                    # text
        c.string(b"")                                    # mesh_resource
        c.string(b"")                                    # mesh_file: filename, data
        c.align(4)
        c.raw(struct.pack("<I", 0))
        c.raw(b"\x00")                                   # mesh_use_embedded_materials
    return c.done()


# --- sensors and transforms --------------------------------------------------------------
# The sensors' messages (sensor_msgs Imu with covariances, FluidPressure, Temperature,
# NavSatFix) and /tf (tf2_msgs/TFMessage), as type-store objects and as the same bytes from
# the fast packers (tests/test_messages.py checks them against ``serialize``).

NAV_SAT_STATUS = {"no_fix": -1, "fix": 0, "sbas_fix": 1, "gbas_fix": 2}
"""sensor_msgs/NavSatStatus status values by name."""
NAV_SAT_SERVICE = {"gps": 1, "glonass": 2, "compass": 4, "galileo": 8}
"""sensor_msgs/NavSatStatus service bits by name (BeiDou is COMPASS)."""
COVARIANCE_TYPE = {"unknown": 0, "approximated": 1, "diagonal_known": 2, "known": 3}
"""sensor_msgs/NavSatFix position_covariance_type values by name."""


def transform_stamped(t_s: float, frame_id: str, child_frame_id: str,
                      translation: Sequence[float], quat_xyzw: Sequence[float]) -> Any:
    """geometry_msgs/TransformStamped: the pose of ``child_frame_id`` in ``frame_id``
    (translation m, unit quaternion), i.e. what maps child coordinates into the parent's."""
    tf = _T["geometry_msgs/msg/Transform"](translation=_vector3(translation, "translation"),
                                           rotation=_quaternion(quat_xyzw))
    return _T["geometry_msgs/msg/TransformStamped"](
        header=_header(t_s, frame_id), child_frame_id=child_frame_id, transform=tf)


def tf_message(transforms: Iterable[Any]) -> Any:
    """tf2_msgs/TFMessage of the given TransformStamped, in order (the /tf topic)."""
    return _T["tf2_msgs/msg/TFMessage"](transforms=list(transforms))


def fluid_pressure(t_s: float, frame_id: str, pressure_Pa: float, variance_Pa2: float) -> Any:
    """sensor_msgs/FluidPressure: absolute pressure (Pa) and its variance (Pa^2; 0: unknown)."""
    return _T["sensor_msgs/msg/FluidPressure"](header=_header(t_s, frame_id),
                                               fluid_pressure=float(pressure_Pa),
                                               variance=float(variance_Pa2))


def temperature(t_s: float, frame_id: str, temperature_C: float, variance_C2: float) -> Any:
    """sensor_msgs/Temperature: temperature in degrees Celsius (as Temperature.msg asks)
    and its variance (K^2 = degC^2; 0: unknown)."""
    return _T["sensor_msgs/msg/Temperature"](header=_header(t_s, frame_id),
                                             temperature=float(temperature_C),
                                             variance=float(variance_C2))


def nav_sat_fix(t_s: float, frame_id: str, status: str, service: int, latitude_deg: float,
                longitude_deg: float, altitude_m: float, position_cov: Any,
                covariance_type: str) -> Any:
    """sensor_msgs/NavSatFix: WGS 84 latitude, longitude (deg) and altitude above the
    ellipsoid (m); ``status`` a key of :data:`NAV_SAT_STATUS`, ``service`` a sum of
    :data:`NAV_SAT_SERVICE` bits; ``position_cov`` 3x3 row-major in ENU, m^2, of
    ``covariance_type`` (a key of :data:`COVARIANCE_TYPE`)."""
    if status not in NAV_SAT_STATUS:
        raise ValueError(f"nav_sat_fix: status = {status!r} (must be one of "
                         f"{', '.join(NAV_SAT_STATUS)})")
    if covariance_type not in COVARIANCE_TYPE:
        raise ValueError(f"nav_sat_fix: covariance_type = {covariance_type!r} (must be one of "
                         f"{', '.join(COVARIANCE_TYPE)})")
    st = _T["sensor_msgs/msg/NavSatStatus"](status=NAV_SAT_STATUS[status], service=int(service))
    return _T["sensor_msgs/msg/NavSatFix"](
        header=_header(t_s, frame_id), status=st, latitude=float(latitude_deg),
        longitude=float(longitude_deg), altitude=float(altitude_m),
        position_covariance=_covariance(position_cov, 3, "position_cov"),
        position_covariance_type=COVARIANCE_TYPE[covariance_type])


def imu_cov_bytes(t_s, frame_id: str, angular_velocity, linear_acceleration,
                  angular_velocity_cov, linear_acceleration_cov) -> bytes:
    """Same bytes as ``serialize(imu(t_s, frame_id, None, angular_velocity,
    linear_acceleration, angular_velocity_cov=..., linear_acceleration_cov=...))``: a raw
    IMU, orientation not provided (its covariance element 0 is -1), covariances 3x3."""
    c = _Cdr()
    c.header(t_s, frame_id.encode())
    c.doubles((0.0, 0.0, 0.0, 1.0, -1.0, *_ZERO9[1:], *angular_velocity,
               *angular_velocity_cov, *linear_acceleration, *linear_acceleration_cov))
    return c.done()


def fluid_pressure_bytes(t_s, frame_id: str, pressure_Pa, variance_Pa2) -> bytes:
    """Same bytes as ``serialize(fluid_pressure(...))``."""
    c = _Cdr()
    c.header(t_s, frame_id.encode())
    c.doubles((pressure_Pa, variance_Pa2))
    return c.done()


def temperature_bytes(t_s, frame_id: str, temperature_C, variance_C2) -> bytes:
    """Same bytes as ``serialize(temperature(...))``."""
    c = _Cdr()
    c.header(t_s, frame_id.encode())
    c.doubles((temperature_C, variance_C2))
    return c.done()


def nav_sat_fix_bytes(t_s, frame_id: str, status: str, service: int, latitude_deg,
                      longitude_deg, altitude_m, position_cov, covariance_type: str) -> bytes:
    """Same bytes as ``serialize(nav_sat_fix(...))``."""
    c = _Cdr()
    c.header(t_s, frame_id.encode())
    c.raw(struct.pack("<b", NAV_SAT_STATUS[status]))
    c.align(2)
    c.raw(struct.pack("<H", service))
    c.doubles((latitude_deg, longitude_deg, altitude_m, *position_cov))
    c.raw(struct.pack("<B", COVARIANCE_TYPE[covariance_type]))
    return c.done()


def tf_message_bytes(t_s, frame_id: str, children, t_ns: int | None = None) -> bytes:
    """Same bytes as ``serialize(tf_message([transform_stamped(t_s, frame_id, child,
    translation, quat_xyzw) for child, translation, quat_xyzw in children]))``: every
    transform of one TFMessage shares the stamp and the parent frame (``t_ns``, integer
    nanoseconds, in place of ``t_s`` when given)."""
    c = _Cdr()
    c.raw(struct.pack("<I", len(children)))
    sec, nsec = divmod(to_ns(t_s) if t_ns is None else int(t_ns), _NS_PER_S)
    stamp_bytes, parent = struct.pack("<iI", sec, nsec), frame_id.encode()
    for child, translation, quat_xyzw in children:
        c.align(4)
        c.raw(stamp_bytes)
        c.string(parent)
        c.string(child.encode())
        c.doubles((*translation, *quat_xyzw))
    return c.done()


@functools.lru_cache(maxsize=64)
def sensor_layout(kind: str, frame_id: str, *fixed) -> tuple:
    """(template, offset of the first double after the header) of a sensor message type
    with its fixed fields (covariances, status): built once per run's sensor."""
    c = _Cdr()
    c.header(0, frame_id.encode())
    if kind == "nav_sat_fix":
        c.raw(b"\0\0\0\0")                                # status (int8), pad, service
    at = _doubles_at(c)
    if kind == "imu_cov":
        template = imu_cov_bytes(0, frame_id, (0.0,) * 3, (0.0,) * 3, *fixed)
    elif kind == "fluid_pressure":
        template = fluid_pressure_bytes(0, frame_id, 0.0, *fixed)
    elif kind == "temperature":
        template = temperature_bytes(0, frame_id, 0.0, *fixed)
    else:
        status, service, cov, cov_type = fixed
        template = nav_sat_fix_bytes(0, frame_id, status, service, 0.0, 0.0, 0.0, cov,
                                     cov_type)
    return template, at


def _key(values) -> tuple:
    """A covariance as a hashable key (floats); a tuple of floats is one already."""
    if type(values) is tuple and all(type(v) is float for v in values):
        return values
    return tuple(float(v) for v in np.asarray(values, dtype=float).reshape(-1).tolist())


def imu_cov_bytes_many(ns, frame_id: str, angular_velocity, linear_acceleration,
                       angular_velocity_cov, linear_acceleration_cov) -> list[bytes]:
    """:func:`imu_cov_bytes` row by row: rates and accelerations (n, 3), one pair of
    covariances (9 each) for all."""
    template, at = sensor_layout("imu_cov", frame_id, _key(angular_velocity_cov),
                                 _key(linear_acceleration_cov))
    return _rows(template, np.asarray(ns, dtype=np.int64),
                 [(at + 8 * 13, angular_velocity), (at + 8 * 25, linear_acceleration)])


def fluid_pressure_bytes_many(ns, frame_id: str, pressure_Pa, variance_Pa2) -> list[bytes]:
    """:func:`fluid_pressure_bytes` row by row (one variance for all)."""
    template, at = sensor_layout("fluid_pressure", frame_id, float(variance_Pa2))
    return _rows(template, np.asarray(ns, dtype=np.int64), [(at, pressure_Pa)])


def temperature_bytes_many(ns, frame_id: str, temperature_C, variance_C2) -> list[bytes]:
    """:func:`temperature_bytes` row by row (one variance for all)."""
    template, at = sensor_layout("temperature", frame_id, float(variance_C2))
    return _rows(template, np.asarray(ns, dtype=np.int64), [(at, temperature_C)])


def nav_sat_fix_bytes_many(ns, frame_id: str, status: str, service: int, latitude_deg,
                           longitude_deg, altitude_m, position_cov,
                           covariance_type: str) -> list[bytes]:
    """:func:`nav_sat_fix_bytes` row by row: one status, service and covariance for all."""
    template, at = sensor_layout("nav_sat_fix", frame_id, status, int(service),
                                 _key(position_cov), covariance_type)
    return _rows(template, np.asarray(ns, dtype=np.int64),
                 [(at, np.column_stack([latitude_deg, longitude_deg, altitude_m]))])
