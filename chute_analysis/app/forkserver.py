"""The node factory of ``chute launch``: one process imports the nodes and loads the
compiled model once, then forks each node from that state.

Four Python processes that each import rclpy, numpy and the chute packages and start
numba (~1 s of CPU apiece before a node exists) were most of a launch's start-up on a
2-core machine. The launcher starts this process with the graph's environment
(``ROS_DOMAIN_ID``, discovery range: a forked node's ``/proc/PID/environ`` shows them)
and it preloads while the launcher checks the scenario and starts the recorder; each
node is then a fork that only builds its node (no rclpy context exists before the
fork, so each child initialises its own).

Protocol, JSON lines: this process writes ``{"ready": true}`` once preloaded, reads
``{"role", "module", "args", "log", "stdout_fd"}`` commands on stdin, and writes
``{"role", "pid"}`` when it has forked a node and ``{"role", "pid", "status"}`` when one
ends (status: exit code, or minus the signal). It ends once stdin is closed and every
node it forked has ended. Killed, it takes its nodes down: each gets SIGTERM (Linux
``PR_SET_PDEATHSIG``) and closes cleanly, as the launcher's death takes this one down.
"""
from __future__ import annotations

import contextlib
import importlib
import json
import os
import select
import signal
import sys
import traceback

__all__ = ["main", "PRELOAD"]

PRELOAD = ("chute_sim.node", "chute_env.node", "chute_analysis.node", "chute_sim.recorder")
"""Modules every forked node finds imported. :func:`preload` adds the analysis'
linearization (chute_analysis.stability.ripple, with scipy.linalg ~0.25 s to import) and
its kernels: the analysis node imported them itself, inside the run on the core the
environment needs (with scipy.optimize, ~0.55 s, preloading had cost the whole launch
~0.6 s for a loop ~0.15 s shorter; without it, 6 launches each way alternating: loop
median 1.71 against 1.82 s, whole command 4.10 against 4.05 s)."""


def _say(event: dict) -> None:
    sys.stdout.write(json.dumps(event) + "\n")
    sys.stdout.flush()


def _death_signal(parent: int) -> None:
    """SIGTERM this process when ``parent`` dies (PR_SET_PDEATHSIG)."""
    import ctypes
    try:
        ctypes.CDLL(None, use_errno=True).prctl(1, int(signal.SIGTERM), 0, 0, 0)
    except (OSError, AttributeError):
        return
    if os.getppid() != parent:                  # it died before that
        os.kill(os.getpid(), signal.SIGTERM)


def _type_supports() -> None:
    """Load the C type support of every message and service type the nodes use (rclpy
    loads it at a type's first publisher or subscription, in each node otherwise)."""
    from chute_common.ros import message_class
    from chute_env.node import ANSWERS
    from chute_sim.topics import TOPICS
    classes = [importlib.import_module("std_srvs.srv").Trigger]
    for msgtype in sorted({t.msgtype for t in TOPICS.values()} | set(ANSWERS.values())):
        try:
            classes.append(message_class(msgtype))
        except (ImportError, AttributeError):       # tf2_msgs: not on PyPI, bags only
            continue
    for cls in classes:
        cls.__class__.__import_type_support__()


def preload(case: str | None) -> None:
    """Import the nodes and run each compiled kernel once (numba loads its cache at the
    first call), the linearization's too: the state every node is forked from. A
    scenario that does not load is the launcher's to report; here it only costs the
    warm-up."""
    for name in PRELOAD:
        importlib.import_module(name)
    _type_supports()
    if not case:
        return
    try:
        from chute_env.node import environment_from_scenario
        from chute_sim.scenario import load_scenario
        from chute_sim.simulate import Simulation
        from chute_sim.topics import DynamicsMessages
        sc = load_scenario(case)
        sim = Simulation(sc)
        sim.set_air((0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
        ev = sim.evaluate()
        msgs = DynamicsMessages(sc, sim.model)
        msgs.pose_messages(sim.t, sim.x)        # the step's packers
        msgs.state_messages(sim, ev)
        sim.step()                              # the loop's and the sensors' kernels
        msgs.sensor_messages(sim.take_sensor_samples())
        if sim.model.kind in ("rigid", "dynamic"):     # the models it linearizes
            from chute_analysis.stability.linearize import jacobian
            from chute_analysis.stability.ripple import OnlineLinearizer  # noqa: F401
            jacobian(sim.model, sim.t, sim.x, ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0))).modes()
        env = environment_from_scenario(case)
        top = (0.0, 0.0, sc.initial.altitude_m)
        env.canopy(0.0, top, (0.0, 0.0, 0.0, 1.0))
        env.payload(0.0, top, (0.0, 0.0, 0.0, 1.0))
    except Exception:                           # noqa: BLE001 - a warm-up, never fatal
        traceback.print_exc()


def _child(cmd: dict) -> None:
    """In the forked child: become the node ``cmd`` names, then end the process."""
    code = 1
    try:
        signal.set_wakeup_fd(-1)        # the server's pipe is not the node's
        os.setsid()
        _death_signal(os.getppid())
        signal.signal(signal.SIGINT, signal.SIG_IGN)      # the node installs its own
        signal.signal(signal.SIGTERM, signal.SIG_DFL)
        signal.signal(signal.SIGCHLD, signal.SIG_DFL)
        # appended to: the launcher appends the node's stdout there too
        log = os.open(cmd["log"], os.O_WRONLY | os.O_CREAT | os.O_APPEND, 0o644)
        null = os.open(os.devnull, os.O_RDONLY)
        os.dup2(null, 0)
        os.dup2(cmd["stdout_fd"] if cmd.get("stdout_fd") is not None else log, 1)
        os.dup2(log, 2)
        os.closerange(3, 1 << 16)                         # no pipe of the launcher stays open
        sys.argv = [cmd["module"], *cmd["args"]]
        code = importlib.import_module(cmd["module"]).main([cmd["module"], *cmd["args"]])
    except SystemExit as exc:
        code = exc.code if isinstance(exc.code, int) else 1
    except BaseException:                                 # noqa: BLE001 - report, then end
        traceback.print_exc()
    finally:
        try:
            sys.stdout.flush()
            sys.stderr.flush()
        finally:
            os._exit(int(code) if isinstance(code, int) else 1)


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    parent = os.getppid()
    signal.signal(signal.SIGINT, signal.SIG_IGN)          # the launcher stops the nodes
    _death_signal(parent)
    preload(argv[0] if argv else None)
    # a node's end wakes the loop at once (SIGCHLD down a pipe), where a poll every 20 ms
    # made the launcher wait up to that long for each node it stops in turn
    woken, wake = os.pipe()
    for fd in (woken, wake):
        os.set_blocking(fd, False)
    signal.signal(signal.SIGCHLD, lambda signum, frame: None)
    signal.set_wakeup_fd(wake, warn_on_full_buffer=False)
    _say({"ready": True})
    children: dict[int, str] = {}
    open_input = True
    while open_input or children:
        ready = select.select([sys.stdin, woken] if open_input else [woken], [], [], 1.0)[0]
        if woken in ready:
            with contextlib.suppress(BlockingIOError):
                os.read(woken, 4096)
        if open_input and sys.stdin in ready:
            line = sys.stdin.readline()
            if not line:
                open_input = False
            else:
                cmd = json.loads(line)
                sys.stdout.flush()
                sys.stderr.flush()
                pid = os.fork()
                if pid == 0:
                    _child(cmd)
                if cmd.get("stdout_fd") is not None:       # the node has it now
                    os.close(cmd["stdout_fd"])
                children[pid] = cmd["role"]
                _say({"role": cmd["role"], "pid": pid})
        while children:
            pid, status = os.waitpid(-1, os.WNOHANG)
            if pid == 0:
                break
            role = children.pop(pid, None)
            if role is not None:
                _say({"role": role, "pid": pid, "status": os.waitstatus_to_exitcode(status)})
    return 0


if __name__ == "__main__":  # pragma: no cover
    status = main()
    sys.stdout.flush()
    sys.stderr.flush()
    # its nodes have ended: no interpreter teardown (~0.3 s of numba's LLVM
    # finalisation), which the launcher would wait for
    os._exit(status)
