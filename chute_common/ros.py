"""Small rclpy helpers shared by the project's nodes (imported only by node modules).

They live in the bottom package so that every node, the environment's included, uses
them without importing upward.

Message classes by name, QoS profiles from the topic table's words, parameters declared
with their ranges (a bad value is bad input: one line, exit status 2), a lean wait on a
few subscriptions, the two messages of the air round trip read straight from their
bytes, and the node process itself (:func:`run_node`): signal handling that lets a node
finish its step and close cleanly on SIGINT or SIGTERM, and a fast exit.
"""
from __future__ import annotations

import contextlib
import importlib
import math
import os
import signal
import struct
import sys
import threading

import numpy as np
from rclpy.parameter import Parameter
from rclpy.qos import (DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy)
from rcl_interfaces.msg import (FloatingPointRange, IntegerRange, ParameterDescriptor,
                                SetParametersResult)

from chute_common.errors import ConfigError

__all__ = ["message_class", "qos_profile", "describe", "declare", "StopFlag",
           "SetParametersResult", "Parameter", "Waiter", "drain", "run_node", "PARAMETER",
           "pose_from_cdr", "twist_from_cdr", "joint_state_from_cdr", "UNKNOWN_NODE"]

PARAMETER = "ROS parameter"
UNKNOWN_NODE = "_NODE_NAME_UNKNOWN_"
"""The node name rmw gives an endpoint discovered before its node's name (which comes in
the participant's ros_discovery_info, a few ms to ~0.1 s later): not yet any node's."""
"""The ``source`` of a :class:`ConfigError` about a node's parameter."""


def message_class(msgtype: str):
    """rclpy message class of 'pkg/msg/Name'."""
    pkg, _, name = msgtype.split("/")
    return getattr(importlib.import_module(f"{pkg}.msg"), name)


def qos_profile(kind: str, depth: int = 10, keep_all: bool = False) -> QoSProfile:
    """QoS of the topic table's words: reliable, transient_local, best_effort.

    ``keep_all`` (reliable only) makes a slow reader hold the writer back instead of
    losing samples: what the recorder and the run's own publishers use.
    """
    if keep_all and kind == "reliable":
        return QoSProfile(depth=depth, history=HistoryPolicy.KEEP_ALL,
                          reliability=ReliabilityPolicy.RELIABLE,
                          durability=DurabilityPolicy.VOLATILE)
    if kind == "transient_local":
        return QoSProfile(depth=depth, history=HistoryPolicy.KEEP_LAST,
                          reliability=ReliabilityPolicy.RELIABLE,
                          durability=DurabilityPolicy.TRANSIENT_LOCAL)
    if kind == "best_effort":
        return QoSProfile(depth=depth, history=HistoryPolicy.KEEP_LAST,
                          reliability=ReliabilityPolicy.BEST_EFFORT,
                          durability=DurabilityPolicy.VOLATILE)
    return QoSProfile(depth=depth, history=HistoryPolicy.KEEP_LAST,
                      reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.VOLATILE)


def describe(description: str, *, lo=None, hi=None, integer=False, read_only=False,
             choices=None) -> ParameterDescriptor:
    """A parameter descriptor with its range (refused outside it) and description."""
    text = description + (f" One of: {', '.join(choices)}." if choices else "")
    d = ParameterDescriptor(description=text, read_only=read_only)
    if lo is not None:
        if integer:
            d.integer_range = [IntegerRange(from_value=int(lo), to_value=int(hi), step=0)]
        else:
            d.floating_point_range = [FloatingPointRange(from_value=float(lo),
                                                         to_value=float(hi), step=0.0)]
    return d


def _kind(default) -> str:
    if isinstance(default, bool):
        return "true or false"
    if isinstance(default, int):
        return "an integer"
    if isinstance(default, float):
        return "a number"
    if isinstance(default, str):
        return "a string"
    return "a list of strings"


def check_parameter(name: str, value, default, *, lo=None, hi=None, choices=None):
    """``value`` of parameter ``name`` checked against its default's type, [lo, hi] and
    ``choices``; returns it (an integer given for a float as that float) or raises
    :class:`ConfigError` naming the parameter, the value and the rule."""
    def refuse(rule):
        return ConfigError(PARAMETER, name, value, rule)

    if isinstance(default, float):
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise refuse("must be a number")
        value = float(value)
        if not math.isfinite(value):
            raise refuse("must be finite")
    elif isinstance(default, bool):
        if not isinstance(value, bool):
            raise refuse("must be true or false")
    elif isinstance(default, int):
        if isinstance(value, bool) or not isinstance(value, int):
            raise refuse("must be an integer")
    elif isinstance(default, str):
        if not isinstance(value, str):
            raise refuse("must be a string")
    elif isinstance(default, (list, tuple)):
        if not isinstance(value, (list, tuple)) or not all(isinstance(v, str) for v in value):
            raise refuse("must be a list of strings")
        value = list(value)
    if lo is not None and not lo <= value <= hi:
        raise refuse(f"must be in [{lo:g}, {hi:g}]")
    if choices is not None and value not in choices:
        raise refuse(f"must be one of {', '.join(choices)}")
    return value


def declare(node, name: str, default, description: str, *, lo=None, hi=None,
            choices=None, read_only: bool = False):
    """Declare parameter ``name`` on ``node`` and return its value.

    The value given at start (``-p name:=value``, a params file) is checked first
    (:func:`check_parameter`): a wrong type, a value outside [lo, hi] or not one of
    ``choices`` raises :class:`ConfigError` (one line, exit status 2 from
    :func:`run_node`) instead of rclpy's exception; an integer where a float is meant
    (``-p real_time_factor:=2``) is taken as that float. Later changes (the
    ``set_parameters`` service) are refused by the descriptor's range.
    """
    # rclpy keeps the start values in Node._parameter_overrides (public in spirit: every
    # rclpy since Foxy); declare_parameter would refuse an int for a float default
    overrides = node._parameter_overrides
    if name in overrides:
        value = check_parameter(name, overrides[name].value, default, lo=lo, hi=hi,
                                choices=choices)
        if isinstance(default, float):
            overrides[name] = Parameter(name, Parameter.Type.DOUBLE, value)
    node.declare_parameter(name, default, describe(
        description, lo=lo, hi=hi, integer=isinstance(default, int), read_only=read_only,
        choices=choices))
    return node.get_parameter(name).value


class StopFlag:
    """Turns SIGINT / SIGTERM into a flag the node's loop checks between steps, and ends
    the node's waits at once: a :class:`Waiter` and :meth:`nap` return when the signal
    comes, not at their timeout (a launch stops its nodes one after the other, and each
    waited out up to 50 ms of its loop's wait first).

    Python runs a signal's handler in the main thread only once the C call it is in
    returns, and a DDS wait set is not interrupted by a signal; so the signal's number
    also goes down a pipe (``signal.set_wakeup_fd``) to a thread that raises the flag,
    triggers the guard condition every Waiter waits on and wakes :meth:`nap`. One per
    process (the signal handlers are the process's): the last made is ``StopFlag.current``.
    """

    current = None

    def __init__(self):
        self.signal = None
        self._woken = threading.Event()
        self._guards = {}               # context -> its rclpy guard condition
        self._lock = threading.RLock()      # the handler may run inside guard(), same thread
        read, write = os.pipe()
        os.set_blocking(write, False)
        for sig in (signal.SIGINT, signal.SIGTERM):
            signal.signal(sig, self._handle)
        signal.set_wakeup_fd(write, warn_on_full_buffer=False)
        threading.Thread(target=self._watch, args=(read,), daemon=True,
                         name="chute-stop").start()
        StopFlag.current = self

    def _handle(self, signum, frame):
        self._raise(signum)

    def _raise(self, signum) -> None:
        if signum not in (signal.SIGINT, signal.SIGTERM):
            return
        if self.signal is None:
            self.signal = signal.Signals(signum).name
        self._woken.set()
        with self._lock:
            for guard in self._guards.values():
                with contextlib.suppress(Exception):    # its context already shut down
                    guard.trigger_guard_condition()

    def _watch(self, fd: int) -> None:
        while True:
            try:
                got = os.read(fd, 64)
            except InterruptedError:
                continue
            except OSError:
                return
            if not got:
                return
            for signum in got:
                self._raise(signum)

    def guard(self, context):
        """The guard condition of ``context`` that the stop triggers (made at first ask)."""
        from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
        with self._lock:
            guard = self._guards.get(context)
            if guard is None:
                with context.handle:
                    guard = self._guards[context] = _rclpy.GuardCondition(context.handle)
                if self.signal is not None:     # asked after the stop: ready already
                    guard.trigger_guard_condition()
            return guard

    def nap(self, seconds: float) -> None:
        """Sleep ``seconds``, or less if the stop comes."""
        self._woken.wait(seconds)

    def __bool__(self) -> bool:
        return self.signal is not None


class Waiter:
    """Waits until one of a few subscriptions has a message, on one reused wait set.

    An executor's ``spin_once`` rebuilds its wait set from every entity of its nodes and
    yields a handler per ready entity (~0.2 ms in Python); a lockstep run waits twice
    per air sample (dynamics and environment), so this lean wait, followed by
    :func:`drain`, halves the round trip (0.38 -> 0.17 ms measured, ping-pong of
    PoseStamped between two processes).
    """

    def __init__(self, node, subscriptions):
        from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
        self.subs = list(subscriptions)
        self.context = node.context
        # the process's stop (StopFlag) ends a wait at once
        stop = StopFlag.current
        self.stop_guard = stop.guard(self.context) if stop is not None else None
        self.wait_set = _rclpy.WaitSet(len(self.subs), int(self.stop_guard is not None),
                                       0, 0, 0, 0, self.context.handle)

    def wait(self, timeout_s: float) -> None:
        """Return when a message is ready, the process is stopped, or after
        ``timeout_s`` (wall) seconds."""
        with contextlib.ExitStack() as stack:
            for sub in self.subs:
                stack.enter_context(sub.handle)
            stack.enter_context(self.context.handle)
            self.wait_set.clear_entities()
            for sub in self.subs:
                self.wait_set.add_subscription(sub.handle)
            if self.stop_guard is not None:
                self.wait_set.add_guard_condition(self.stop_guard)
            self.wait_set.wait(max(0, int(timeout_s * 1e9)))


def drain(subscriptions) -> int:
    """Take every queued message of each (subscription, callback) pair; returns the count.

    An rclpy executor wake-up costs ~0.2-0.4 ms and takes one message per subscription;
    after one wake-up, the rest of a burst is taken here directly.
    """
    n = 0
    for sub, callback in subscriptions:
        while True:
            with sub.handle:
                got = sub.handle.take_message(sub.msg_type, sub.raw)
            if got is None:
                break
            callback(got[0])
            n += 1
    return n


def _header(data) -> tuple:
    """(byte order, stamp ns, frame_id, offset of what follows) of a CDR message that
    starts with a std_msgs/Header; ValueError for bytes that are not one."""
    try:
        order = "<" if data[1] == 1 else ">"          # encapsulation: CDR_LE / CDR_BE
        sec, nsec, n = struct.unpack_from(order + "iII", data, 4)
        if n == 0 or 16 + n > len(data):
            raise ValueError(f"frame_id of {n} bytes in a message of {len(data)}")
        frame = bytes(data[16:15 + n]).decode("utf-8", "replace")
    except (IndexError, struct.error) as exc:
        raise ValueError(f"not a stamped message ({exc})") from None
    end = 12 + n                                       # relative to the payload (byte 4)
    return order, sec * 1_000_000_000 + nsec, frame, 4 + end + (-end) % 8


def pose_from_cdr(data) -> tuple:
    """(stamp ns, frame_id, (x, y, z), (qx, qy, qz, qw)) of geometry_msgs/PoseStamped
    bytes, without building the Python message (~40 us saved a message, twice an air
    sample on the critical path of a lockstep run)."""
    order, stamp, frame, at = _header(data)
    try:
        v = struct.unpack_from(order + "7d", data, at)
    except struct.error as exc:
        raise ValueError(f"not a geometry_msgs/PoseStamped ({exc})") from None
    return stamp, frame, v[:3], v[3:]


def twist_from_cdr(data) -> tuple:
    """(stamp ns, frame_id, (vx, vy, vz)) of geometry_msgs/TwistWithCovarianceStamped
    bytes: the linear twist (the air-mass velocity of the wind contract)."""
    order, stamp, frame, at = _header(data)
    try:
        v = struct.unpack_from(order + "3d", data, at)
        struct.unpack_from(order + "42d", data, at)    # the whole message is there
    except struct.error as exc:
        raise ValueError(f"not a geometry_msgs/TwistWithCovarianceStamped ({exc})") from None
    return stamp, frame, v


_LAST_NAMES = [b"", ()]     # the last name block's bytes and its names


def joint_state_from_cdr(data) -> tuple:
    """(stamp ns, names (tuple of str), positions (float64 array)) of
    sensor_msgs/JointState bytes, without building the Python message (the recorder
    reads every /chute/state for /tf). A name block equal to the last one is not decoded
    again. ValueError for bytes that are not one."""
    try:
        order = "<" if data[1] == 1 else ">"
        sec, nsec, n = struct.unpack_from(order + "iII", data, 4)
        start = 16 + n                                  # after the frame_id
        start += -(start - 4) % 4
        block, names = _LAST_NAMES
        if bytes(data[start:start + len(block)]) == block and block:
            at = start + len(block)
        else:
            (count,) = struct.unpack_from(order + "I", data, start)
            names, at = [], start + 4
            for _ in range(count):
                at += -(at - 4) % 4
                (k,) = struct.unpack_from(order + "I", data, at)
                if k == 0 or at + 4 + k > len(data):
                    raise ValueError(f"name {len(names)} of {k} bytes")
                names.append(bytes(data[at + 4:at + 3 + k]).decode("utf-8", "replace"))
                at += 4 + k
            names = tuple(names)
            _LAST_NAMES[:] = [bytes(data[start:at]), names]
        at += -(at - 4) % 4
        (m,) = struct.unpack_from(order + "I", data, at)
        at += 4
        if m:
            at += -(at - 4) % 8
        if at + 8 * m > len(data):
            raise ValueError(f"{m} positions past the end of a message of {len(data)} bytes")
        positions = np.frombuffer(data, dtype=np.dtype(np.float64).newbyteorder(order),
                                  count=m, offset=at).astype(np.float64)
    except (IndexError, struct.error) as exc:
        raise ValueError(f"not a sensor_msgs/JointState ({exc})") from None
    return sec * 1_000_000_000 + nsec, names, positions


TEARDOWN_S = 3.0
"""The longest a node's process waits for rclpy to destroy its node and participant once
everything it keeps is closed (it normally takes well under 0.5 s)."""


def run_node(program: str, build, loop, args=None, input_errors=()) -> int:
    """A node's process: init rclpy, build the node, run ``loop(node, stop)`` until it
    returns (SIGINT/SIGTERM set ``stop``), then close and destroy everything, and end
    the process with the status ``loop`` returned.

    ``build()`` returns the node; a :class:`~chute_common.errors.ConfigError` (or one of
    ``input_errors``) while building or running is bad input: one line on stderr, exit
    status 2. The node's ``close()`` (if any) runs before it is destroyed, and so do
    its ``input`` helper node (the bare node its subscriptions live on) if it has one.

    The process ends with ``os._exit`` once everything is closed and flushed: the
    interpreter's own teardown would add ~0.35 s to every node that ran compiled code
    (numba's LLVM finalisation), and a launch waits for each node to end in turn.
    """
    import rclpy
    from rclpy.signals import SignalHandlerOptions

    stop = StopFlag()
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    node = None
    code = 1
    try:
        node = build()
        code = loop(node, stop)
    except (ConfigError, *input_errors) as exc:
        print(f"{program}: {exc}", file=sys.stderr)
        code = 2
    finally:
        if node is not None:
            close = getattr(node, "close", None)
            if close is not None:
                close()
        sys.stdout.flush()
        sys.stderr.flush()
        # What the node keeps is closed and flushed now; destroying its DDS participant is
        # only a courtesy to the graph, and Fast DDS can spin in delete_participant for
        # seconds, once for minutes, when another participant leaves or dies at that
        # moment (eProsima/Fast-DDS#6513). The process ends with its status regardless
        # TEARDOWN_S after this point.
        watchdog = threading.Timer(TEARDOWN_S, os._exit, args=(int(code),))
        watchdog.daemon = True
        watchdog.start()
        if node is not None:
            helper = getattr(node, "input", None)
            if helper is not None:
                helper.destroy_node()
            node.destroy_node()
        rclpy.try_shutdown()
    os._exit(int(code))
