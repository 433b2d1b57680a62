"""``chute launch``: the node graph as separate OS processes, recorded to a bag.

``ros2 launch`` and ``ros2 bag`` are not on PyPI, so the project brings its own: the
recorder, the environment node, the analysis node and the dynamics node each run in
their own process (a real graph over DDS), on a fresh ``ROS_DOMAIN_ID`` (locked, so
parallel launches never share one) with localhost-only discovery unless asked
otherwise. Every node, the recorder first, is forked by the fork server
(:mod:`chute_analysis.app.forkserver`), which has imported them and loaded the compiled
model while the scenario was checked here. The
dynamics starts its run only when every listener, the recorder first, is matched. Stop order
when the run ends or on Ctrl-C / SIGTERM (at any moment, start-up included): dynamics,
then environment and analysis together, recorder last, so the bag is complete and
closed. A stopped launch stops its nodes with the signal it got (so the bag's
``interrupted`` event and the console name the same one). A launcher that is killed
outright takes its nodes down with it (each gets SIGTERM and closes cleanly).

The writers' heartbeat is 50 ms (``logs/fastdds.xml``, a Fast DDS profile) instead of
Fast DDS's 3 s, so a node's wait for its messages to be acknowledged ends as soon as
they are, and the graph stops in a fraction of a second.

Exit status: 0 complete, 2 bad input, 3 failed (a node died, a node of ``--wait-for``
did not appear), 4 degraded (fallback air for more of the flight than the scenario
allows), 130 interrupted; ``summary.json`` says which and why.
"""
from __future__ import annotations

import contextlib
import fcntl
import json
import os
import random
import re
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

from chute_common.errors import (EXIT_DEGRADED, EXIT_FAILED, EXIT_INPUT, EXIT_INTERRUPTED,
                                 UserError)

__all__ = ["launch", "reserve_domain", "node_command", "check_options", "DOMAIN_IDS",
           "RTF_RANGE", "FASTDDS_PROFILE"]

LOCK_DIR = Path(os.environ.get("CHUTE_LOCK_DIR", "/tmp/chute-domains"))
DOMAIN_RANGE = range(1, 101)        # Fast DDS: ids up to 101 are safe on Linux
DOMAIN_IDS = range(0, 233)          # what ROS 2 accepts at all (ports above 65535 beyond)
RTF_RANGE = (0.01, 1000.0)          # the dynamics' real_time_factor parameter
MODES = ("lockstep", "realtime", "free")     # chute_sim.node.MODES (not imported: rclpy)
STOP_TIMEOUT_S = 10.0
LINGER_S = 15.0     # how long the dynamics may take to exit once its summary is written
_ACKED_CODES = {"complete": 0, "degraded": EXIT_DEGRADED, "failed": EXIT_FAILED,
                "interrupted": EXIT_INTERRUPTED}
RESEND_S = 0.25                     # a node still importing ignores SIGINT: resend
NODE_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")

MODULES = {"recorder": "chute_sim.recorder", "environment": "chute_env.node",
           "analysis": "chute_analysis.node", "dynamics": "chute_sim.node"}
NODE_NAMES = {"recorder": "chute_recorder", "environment": "chute_environment",
              "analysis": "chute_analysis", "dynamics": "chute_dynamics"}

FASTDDS_PROFILE = """<?xml version="1.0" encoding="UTF-8" ?>
<!-- written by chute launch: each participant announces itself every 250 ms (Fast DDS:
     3 s), so nodes started a second apart find each other at once; the graph's
     DataWriters send a heartbeat every 50 ms (Fast DDS: 3 s), so wait_for_all_acked
     returns once the readers have the data -->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <participant profile_name="chute_participant" is_default_profile="true">
    <rtps>
      <builtin>
        <discovery_config>
          <leaseAnnouncement><sec>0</sec><nanosec>250000000</nanosec></leaseAnnouncement>
        </discovery_config>
      </builtin>
    </rtps>
  </participant>
  <data_writer profile_name="chute_writer" is_default_profile="true">
    <times>
      <heartbeatPeriod><sec>0</sec><nanosec>50000000</nanosec></heartbeatPeriod>
    </times>
  </data_writer>
</profiles>
"""
_PROFILE_VARS = ("FASTRTPS_DEFAULT_PROFILES_FILE", "FASTDDS_DEFAULT_PROFILES_FILE")


def reserve_domain(requested: int | None):
    """(domain id, lock file handle): the requested id, or a free one, held by flock."""
    LOCK_DIR.mkdir(parents=True, exist_ok=True)
    ids = [requested] if requested is not None else random.sample(list(DOMAIN_RANGE), len(DOMAIN_RANGE))
    for d in ids:
        fh = open(LOCK_DIR / f"{d}.lock", "w")
        try:
            fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
            return d, fh
        except OSError:
            fh.close()
            if requested is not None:
                return d, None          # the user's choice stands, shared or not
    raise RuntimeError("no free ROS_DOMAIN_ID in 1..100 (all held by other chute launches)")


def node_command(role: str, params_file: Path) -> list:
    return [sys.executable, "-m", MODULES[role], "--ros-args", "--params-file", str(params_file)]


def check_options(*, mode="lockstep", rtf=None, domain_id=None, wait_for=(),
                  wait_timeout_s=30.0) -> None:
    """Refuse launch options that cannot run (UserError: one line, exit status 2)."""
    if mode not in MODES:
        raise UserError(f"--mode = {mode!r} (must be one of {', '.join(MODES)})")
    if rtf is not None:
        lo, hi = RTF_RANGE
        if not lo <= rtf <= hi:
            raise UserError(f"--rtf = {rtf:g} (must be in [{lo:g}, {hi:g}]: simulated "
                            "seconds per wall second)")
        if mode != "realtime":
            raise UserError(f"--rtf = {rtf:g} with --mode {mode} (the real-time factor paces "
                            "--mode realtime only)")
    if domain_id is not None and domain_id not in DOMAIN_IDS:
        raise UserError(f"--domain-id = {domain_id} (must be in 0..232, a ROS_DOMAIN_ID; "
                        "0..101 are safe on Linux)")
    for name in wait_for:
        if not NODE_NAME.match(name):
            raise UserError(f"--wait-for = {name!r} (must be a ROS node name: letters, digits "
                            "and _, not starting with a digit)")
    if not 0.0 <= wait_timeout_s <= 600.0:
        raise UserError(f"--wait-timeout = {wait_timeout_s:g} (must be in [0, 600] s)")


def _write_params(path: Path, node: str, params: dict) -> Path:
    import yaml
    path.write_text(yaml.safe_dump({node: {"ros__parameters": params}}, sort_keys=True))
    return path


def _child_setup(launcher_pid: int):
    """preexec_fn: SIGTERM this node when the launcher dies, however it dies (Linux
    prctl PR_SET_PDEATHSIG), so that a killed launcher leaves no node running and the
    recorder still closes its bag; and start with SIGINT ignored, so a SIGINT while the
    node still imports does not end it with a KeyboardInterrupt traceback (the node
    installs its own handler; the launcher repeats a SIGINT until it ends)."""
    import ctypes
    try:
        libc = ctypes.CDLL(None, use_errno=True)     # resolved before the fork
        prctl, sig = libc.prctl, libc.signal
    except (OSError, AttributeError):
        return None
    sig.restype = ctypes.c_void_p
    sig.argtypes = (ctypes.c_int, ctypes.c_void_p)

    def setup():
        sig(int(signal.SIGINT), 1)                          # SIG_IGN
        prctl(1, int(signal.SIGTERM), 0, 0, 0)              # PR_SET_PDEATHSIG
        if os.getppid() != launcher_pid:                    # it died before that
            os.kill(os.getpid(), signal.SIGTERM)
    return setup


class _Proc:
    def __init__(self, role, cmd, env, log_path, capture_stdout=False):
        self.role = role
        self.log = open(log_path, "wb")
        # own session: a terminal's Ctrl-C reaches the launcher only, which stops the
        # nodes in order
        self.proc = subprocess.Popen(
            cmd, env=env, stdout=subprocess.PIPE if capture_stdout else self.log,
            stderr=self.log, stdin=subprocess.DEVNULL, start_new_session=True,
            preexec_fn=_child_setup(os.getpid()))
        self.last_line = None
        self.signalled = None
        if capture_stdout:
            threading.Thread(target=self._pump, daemon=True).start()

    def _pump(self):
        for raw in self.proc.stdout:
            self.log.write(raw)
            self.log.flush()
            try:
                self.last_line = json.loads(raw)
            except ValueError:
                pass

    @property
    def pid(self) -> int:
        return self.proc.pid

    @property
    def returncode(self):
        return self.proc.poll()

    def alive(self) -> bool:
        return self.proc.poll() is None

    def wait_exit(self, timeout: float) -> bool:
        """Wait up to ``timeout`` s for the node to end by itself; True if it has."""
        try:
            self.proc.wait(timeout)
            return True
        except subprocess.TimeoutExpired:
            return False

    def ask_stop(self, sig=signal.SIGTERM) -> None:
        """Ask the node to stop (every node handles SIGINT and SIGTERM alike)."""
        if self.alive():
            self.signalled = (sig, time.monotonic())
            self.proc.send_signal(sig)

    def wait(self, timeout=STOP_TIMEOUT_S) -> int:
        """Wait for the node to end after :meth:`ask_stop` (SIGINT resent while it still
        imports, SIGKILL after ``timeout``); returns its exit status."""
        deadline = time.monotonic() + timeout
        while self.alive():
            left = deadline - time.monotonic()
            if left <= 0.0:
                self.proc.kill()
                break
            try:
                self.proc.wait(min(left, RESEND_S))
            except subprocess.TimeoutExpired:
                if self.signalled and self.signalled[0] == signal.SIGINT:
                    self.proc.send_signal(signal.SIGINT)
        self.proc.wait()
        self.log.close()
        return self.proc.returncode

    def stop(self, sig=signal.SIGTERM, timeout=STOP_TIMEOUT_S) -> int:
        self.ask_stop(sig)
        return self.wait(timeout)


class _Forked:
    """A node forked by the fork server (chute_analysis.app.forkserver): the launcher
    signals it by pid and learns its exit status from the server."""

    def __init__(self, server, role, pid, stdout=None):
        self.server, self.role, self.pid = server, role, pid
        self.ended = threading.Event()
        self.status = None
        self.last_line = None
        self.signalled = None
        if stdout is not None:
            threading.Thread(target=self._pump, args=(stdout,), daemon=True).start()

    def _pump(self, stream):
        log = open(self.server.logs / f"{self.role}.log", "ab")      # beside its stderr
        with stream, log:
            for raw in stream:
                log.write(raw)
                log.flush()
                try:
                    self.last_line = json.loads(raw)
                except ValueError:
                    pass

    def _gone(self) -> bool:
        """Ended: reported by the server, or (the server itself gone) no such process."""
        if self.ended.is_set():
            return True
        if not self.server.alive():
            try:
                os.kill(self.pid, 0)
            except ProcessLookupError:
                self.status = self.status if self.status is not None else -signal.SIGTERM
                self.ended.set()
                return True
        return False

    @property
    def returncode(self):
        return self.status if self._gone() else None

    def alive(self) -> bool:
        return not self._gone()

    def wait_exit(self, timeout: float) -> bool:
        end = time.monotonic() + timeout
        while not self._gone():
            left = end - time.monotonic()
            if left <= 0.0:
                return False
            self.ended.wait(min(left, 0.05))
        return True

    def ask_stop(self, sig=signal.SIGTERM) -> None:
        if self.alive():
            self.signalled = (sig, time.monotonic())
            with contextlib.suppress(ProcessLookupError):
                os.kill(self.pid, sig)

    def wait(self, timeout=STOP_TIMEOUT_S) -> int:
        """As :meth:`_Proc.wait`: SIGINT resent while the node still imports, SIGKILL
        after ``timeout``; returns its exit status."""
        deadline = time.monotonic() + timeout
        while not self.wait_exit(min(RESEND_S, max(0.0, deadline - time.monotonic()))):
            if time.monotonic() >= deadline:
                with contextlib.suppress(ProcessLookupError):
                    os.kill(self.pid, signal.SIGKILL)
                self.wait_exit(5.0)
                break
            if self.signalled and self.signalled[0] == signal.SIGINT:
                with contextlib.suppress(ProcessLookupError):
                    os.kill(self.pid, signal.SIGINT)
        return self.status

    def stop(self, sig=signal.SIGTERM, timeout=STOP_TIMEOUT_S) -> int:
        self.ask_stop(sig)
        return self.wait(timeout)


class _ForkServer:
    """The fork server's process (started with the graph's environment) and the
    launcher's side of its protocol (see chute_analysis.app.forkserver)."""

    def __init__(self, env, logs: Path, case: Path):
        self.logs = logs
        self.out_r, out_w = os.pipe()           # the dynamics' stdout, through the server
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "chute_analysis.app.forkserver", str(case)], env=env,
            stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
            start_new_session=True, pass_fds=(out_w,), preexec_fn=_child_setup(os.getpid()))
        self.out_w = out_w                      # its number in the server
        os.close(out_w)
        self.ready = threading.Event()
        self.nodes: dict[str, _Forked] = {}
        self.forked: dict[str, threading.Event] = {}
        self.pids: dict[str, int] = {}
        self.exits: dict[str, int] = {}        # statuses, also of a node that ended at once
        self.stderr = []
        threading.Thread(target=self._read, daemon=True).start()
        threading.Thread(target=lambda: self.stderr.extend(self.proc.stderr), daemon=True).start()

    def _read(self):
        for line in self.proc.stdout:
            event = json.loads(line)
            if event.get("ready"):
                self.ready.set()
            elif "status" in event:
                self.exits[event["role"]] = event["status"]
                node = self.nodes.get(event["role"])
                if node is not None:
                    node.status = event["status"]
                    node.ended.set()
            elif "pid" in event:
                self.pids[event["role"]] = event["pid"]
                self.forked[event["role"]].set()
        self.ready.set()                        # it ended: nobody waits for it any more

    def alive(self) -> bool:
        return self.proc.poll() is None

    def wait_ready(self, timeout=60.0) -> None:
        """Wait until the server has preloaded (a stop waits too: the recorder is forked
        from it, and a stopped run still leaves its bag)."""
        end = time.monotonic() + timeout
        while not self.ready.wait(0.02):
            if time.monotonic() > end:
                raise RuntimeError("the node fork server did not start within 60 s (see "
                                   "logs/forkserver.log)")
        if not self.alive() and not self.nodes:
            raise RuntimeError(f"the node fork server {_ended(self.proc.returncode)} (see "
                               "logs/forkserver.log)")

    def spawn(self, role, module, args, log: Path, capture_stdout=False) -> _Forked:
        self.forked[role] = threading.Event()
        cmd = {"role": role, "module": module, "args": args, "log": str(log),
               "stdout_fd": self.out_w if capture_stdout else None}
        try:
            self.proc.stdin.write((json.dumps(cmd) + "\n").encode())
            self.proc.stdin.flush()
        except (BrokenPipeError, ValueError):
            raise RuntimeError(f"the node fork server {_ended(self.proc.poll())} before the "
                               f"{role} node started (see logs/forkserver.log)") from None
        if not self.forked[role].wait(30.0):
            raise RuntimeError(f"the {role} node was not forked within 30 s")
        node = _Forked(self, role, self.pids[role],
                       os.fdopen(self.out_r, "rb") if capture_stdout else None)
        self.nodes[role] = node
        if role in self.exits:                  # it ended before we got here
            node.status = self.exits[role]
            node.ended.set()
        return node

    def close(self, timeout=STOP_TIMEOUT_S) -> None:
        """No more nodes: the server ends once its nodes have; its log to logs/."""
        with contextlib.suppress(OSError, ValueError):
            self.proc.stdin.close()
        if not self.nodes:                      # still preloading, perhaps: not needed
            self.proc.terminate()
        try:
            self.proc.wait(timeout)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
        if not self.nodes:
            with contextlib.suppress(OSError):
                os.close(self.out_r)
        with contextlib.suppress(OSError):
            (self.logs / "forkserver.log").write_bytes(b"".join(self.stderr))


def launch(case, out, *, mode="lockstep", rtf=None, domain_id=None, env=True,
           analysis=True, storage="mcap", discovery="LOCALHOST", overwrite=False,
           progress=None, wait_for=(), allow_missing=False, wait_timeout_s=30.0,
           notice=None, view_port=None, view_wait_s=None) -> int:
    """Run ``case`` through the node graph into ``out``; returns the exit status.

    ``notice(line)`` is told the domain id and where the logs are (default: stderr).
    ``view_port``: also start ``chute view`` on 127.0.0.1 at that port (0: any free one;
    the port is in logs/view.ready), which the run waits for like the other listeners;
    ``view_wait_s``: then hold the nodes' start until a Foxglove client has subscribed to
    the view, at most that long (the run fails after it).
    """
    t0 = time.monotonic()
    notice = notice or (lambda line: print(line, file=sys.stderr, flush=True))
    check_options(mode=mode, rtf=rtf, domain_id=domain_id, wait_for=wait_for,
                  wait_timeout_s=wait_timeout_s)
    if view_port is not None and not 0 <= view_port <= 65535:
        raise UserError(f"--view-port = {view_port} (must be in 0-65535; 0: any free port)")
    if view_wait_s is not None and not 0 < view_wait_s <= 3600:    # also refuses nan
        raise UserError(f"--view-wait = {view_wait_s:g} (must be > 0 and at most 3600 s)")
    if view_wait_s is not None and view_port is None:
        raise UserError("--view-wait needs the view (view_port)")
    case = Path(case).resolve()
    out = Path(out)
    work = out.with_name(out.name + ".partial")
    logs = work / "logs"
    lock = None
    try:
        domain, lock = reserve_domain(domain_id)
    except RuntimeError as exc:
        raise UserError(str(exc)) from None
    penv = dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE=discovery,
                RMW_IMPLEMENTATION=os.environ.get("RMW_IMPLEMENTATION", "rmw_fastrtps_cpp"),
                PYTHONUNBUFFERED="1")
    profile = not any(os.environ.get(v) for v in _PROFILE_VARS)   # the user's stands
    if profile:
        penv["FASTRTPS_DEFAULT_PROFILES_FILE"] = str(logs / "fastdds.xml")
    # The fork server preloads the nodes while the scenario is checked here: in a fresh
    # process the check imports the model for ~0.5 s. Where that is done already (a
    # caller that launches again, the tests' hundreds of refused scenarios) it checks
    # first and starts the server only for a scenario that loads.
    cold = "chute_sim.scenario" not in sys.modules
    server = _ForkServer(penv, logs, case) if cold else None
    try:
        from chute_analysis.app.runfolder import commit_folder, prepare_folder
        from chute_sim.outputs import write_summary
        from chute_sim.scenario import load_scenario
        scenario = load_scenario(case)           # bad input: exit 2 before any node starts
        problems = scenario.unavailable()
        if problems:
            raise UserError(problems[0])
    except BaseException:
        if server is not None:
            server.close()
        if lock is not None:
            lock.close()
        raise
    server = server or _ForkServer(penv, logs, case)
    marks = {"scenario_checked": time.monotonic()}
    # Ctrl-C / SIGTERM from here on end the run cleanly (the folder exists only once the
    # handlers are in place, so an interrupted run always leaves a summary and a bag)
    stop = []
    previous = {s: signal.signal(s, lambda n, f: stop.append(signal.Signals(n)))
                for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        work = prepare_folder(out, overwrite)
    except UserError:
        for s, h in previous.items():
            signal.signal(s, h)
        server.close()
        if lock is not None:
            lock.close()
        raise
    logs.mkdir()
    if profile:
        (logs / "fastdds.xml").write_text(FASTDDS_PROFILE)
    notice(f"chute launch: ROS_DOMAIN_ID={domain}, ROS_AUTOMATIC_DISCOVERY_RANGE={discovery} "
           f"({mode}); logs in {logs}")
    options = {"mode": mode, "real_time_factor": rtf if mode == "realtime" else None,
               "environment": bool(env), "analysis": bool(analysis),
               "wait_for": [n for n in wait_for if n], "allow_missing": bool(allow_missing),
               "storage": storage, "discovery_range": discovery,
               "view_port": view_port, "view_wait_s": view_wait_s}
    procs: dict = {}
    died: dict[str, int] = {}
    status, message, code = "complete", None, 0
    ready = logs / "recorder.ready"
    # the dynamics' high-rate messages reach the recorder through this file, not DDS
    # (chute_common.feed: their delivery to the recorder was most of the graph's CPU)
    feed = logs / "dynamics.feed"
    env_feed = logs / "environment.feed"        # the environment's answers, the same way

    def params(role, values):
        return _write_params(logs / f"{role}.params.yaml", NODE_NAMES[role], values)

    def fork(role, values, capture_stdout=False):
        cmd = node_command(role, params(role, values))
        procs[role] = server.spawn(role, MODULES[role], cmd[3:], logs / f"{role}.log",
                                   capture_stdout)
        _write_pids(work, procs, server)
        return procs[role]

    try:
        # the recorder is forked too: a process of its own would import rclpy, numpy and
        # the bag writer (~1.4 s of CPU) beside the server's preload on a 2-core machine
        server.wait_ready()
        marks["forkserver_ready"] = time.monotonic()
        # stopped last, when every other node of the graph has ended: nothing more can
        # come, unless from the nodes it waits for, which are not the launch's to stop
        quiet = 0.1 if any(wait_for) else 0.0
        fork("recorder", {"bag_path": str(work / "bag"), "storage": storage,
                          "stop_quiet_s": quiet,
                          "ready_file": str(ready), "stats_file": str(logs / "recorder.json"),
                          "feed_path": str(feed),
                          "environment_feed_path": str(env_feed) if env else ""})
        if stop:
            raise _Stopped()
        wait_nodes = ["chute_recorder"]
        if view_port is not None:
            procs["view"] = _Proc("view", [sys.executable, "-m", "chute_analysis.app.cli", "view",
                                           "--host", "127.0.0.1", "--port", str(view_port),
                                           "--ready-file", str(logs / "view.ready"),
                                           "--client-file", str(logs / "view.client")],
                                  penv, logs / "view.log")
            _write_pids(work, procs, server)
            view_ready, by = logs / "view.ready", time.monotonic() + 60.0
            while not view_ready.exists() and procs["view"].alive() and not stop:
                if time.monotonic() > by:
                    raise RuntimeError("the view did not start within 60 s (see logs/view.log)")
                time.sleep(0.02)
            if not procs["view"].alive() and not view_ready.exists():
                lines = (logs / "view.log").read_text(errors="replace").strip().splitlines()
                raise RuntimeError(lines[-1] if lines else "the view did not start (see "
                                   "logs/view.log)")
            marks["view_ready"] = time.monotonic()
            if view_wait_s is not None:
                _wait_for_client(procs["view"], logs, view_wait_s, stop, notice)
                marks["view_client"] = time.monotonic()
            wait_nodes.append("chute_view")
        if env:
            fork("environment", {"scenario": str(case), "wait_for_subscribers_s": 30.0,
                                 "feed_path": str(env_feed)})
            wait_nodes.append("chute_environment")
        if analysis:
            fork("analysis", {"scenario": str(case),
                              "output_path": str(work / "linearization.json"), "mode": mode,
                              "feed_path": str(feed)})
            wait_nodes.append("chute_analysis")
        wait_nodes += [n for n in wait_for if n]
        dyn_params = {"scenario": str(case), "mode": mode,
                      "wait_for_subscribers_s": float(wait_timeout_s),
                      "wait_for_nodes": wait_nodes, "allow_missing_nodes": bool(allow_missing),
                      "summary_path": str(work / "dynamics_summary.json"), "progress": True,
                      "feed_path": str(feed)}
        if mode == "realtime":
            dyn_params["real_time_factor"] = float(rtf if rtf is not None else 1.0)
        dyn = fork("dynamics", dyn_params, capture_stdout=True)
        marks["nodes_started"] = time.monotonic()
        shown = None
        ready_by = time.monotonic() + 60.0
        acked = None                # (status, time) once the dynamics said it is done
        lingered = False
        while dyn.alive() and not stop:
            if not ready.exists() and time.monotonic() > ready_by:
                raise RuntimeError("the recorder did not start within 60 s (see "
                                   "logs/recorder.log)")
            for role, p in procs.items():
                if role == "dynamics" or role in died or p.alive() or p.signalled:
                    continue
                died[role] = p.returncode
                if role == "recorder":     # without it nothing is kept: stop the run
                    raise RuntimeError(f"the recorder {_ended(p.returncode)} (see "
                                       "logs/recorder.log); chute bag-repair recovers what "
                                       "it had written to the bag")
                # the environment and the analysis are not the run: it goes on (the
                # dynamics uses its air fallback; the summary says what is missing)
                if progress is None:
                    print(f"chute launch: the {role} node exited ({p.returncode}); "
                          "the run goes on", file=sys.stderr)
            line = dyn.last_line
            if progress is not None and line and line is not shown and not line.get("acked"):
                shown = line
                progress(shown)
            if acked is None and line and line.get("acked"):
                acked = (line.get("status"), time.monotonic())
            if (acked is not None and time.monotonic() - acked[1] > LINGER_S
                    and (work / "dynamics_summary.json").exists()):
                # its run is over and written down, yet the process does not end: Fast
                # DDS can spin in delete_participant for minutes (eProsima/Fast-DDS#6513).
                # Stop it; the run's result is the one it wrote.
                lingered = True
                break
            dyn.wait_exit(0.02)
        if stop:
            raise _Stopped()
        if lingered:
            dyn.stop(signal.SIGTERM)
            marks["dynamics_stopped_lingering"] = time.monotonic()
            print(f"chute launch: the dynamics node had not exited {LINGER_S:.0f} s after "
                  "writing its summary; stopped it", file=sys.stderr)
        marks["dynamics_exited"] = time.monotonic()
        rc = _ACKED_CODES.get(acked[0], EXIT_FAILED) if lingered else dyn.returncode
        if rc != 0:
            status = "degraded" if rc == EXIT_DEGRADED else "failed"
            code = rc if rc in (EXIT_INPUT, EXIT_DEGRADED) else EXIT_FAILED
            message = f"the dynamics node {_ended(rc)} (see logs/dynamics.log)"
            dyn_summary = work / "dynamics_summary.json"
            if dyn_summary.exists():     # a numerical fault, a missing node, the air: why
                message = json.loads(dyn_summary.read_text()).get("message", message)
    except _Stopped:
        status, code, message = "interrupted", EXIT_INTERRUPTED, f"stopped by {stop[0].name}"
    except RuntimeError as exc:
        status, code, message = "failed", EXIT_FAILED, str(exc)
    finally:
        # a recorder stopped before it is ready would leave no bag: let it open the bag
        rec = procs.get("recorder")
        limit = time.monotonic() + 30.0
        while rec is not None and rec.alive() and not ready.exists() and time.monotonic() < limit:
            time.sleep(0.02)
        sig = stop[0] if stop else signal.SIGTERM
        codes = {}
        if "dynamics" in procs:
            codes["dynamics"] = procs["dynamics"].stop(sig)
            marks.setdefault("dynamics_exited", time.monotonic())
        # the dynamics has its messages acknowledged before it ends, so the environment
        # and the analysis can stop, and the recorder once they have. One at a time: a
        # participant that leaves while another closes its own can hold that one in Fast
        # DDS's delete_participant, which busy-waits for the discovery callback in flight
        # (eProsima/Fast-DDS#6513: seconds, once for minutes, on this machine)
        for role in (r for r in ("environment", "analysis", "view") if r in procs):
            codes[role] = procs[role].stop(sig)
        marks["environment_analysis_stopped"] = time.monotonic()
        if rec is not None:
            codes["recorder"] = rec.stop(sig)
        marks["recorder_stopped"] = time.monotonic()
        if codes.get("recorder") == 0:
            for key in ("feed", "environment_feed"):
                for part in _feed_recorded(logs, key):
                    Path(part).unlink(missing_ok=True)     # every record of it is in the bag
        server.close()
        for s, h in previous.items():
            signal.signal(s, h)
        if lock is not None:
            lock.close()
    if analysis and "analysis" in codes and codes["analysis"] not in (0, None, -2, -15, 130) \
            and status == "complete":
        message = f"the analysis node {_ended(codes['analysis'])}: " \
                  "the run is complete, its linearization may be incomplete"
    summary = _summary(work, status, message, t0, marks, domain, options, codes)
    if died:
        summary["nodes_died_during_run"] = died
    write_summary(work / "summary.json", summary)
    commit_folder(work, out)
    return code


def _feed_recorded(logs: Path, key: str) -> list:
    """The files of the feed ``key`` of the recorder's stats (``feed``: the dynamics',
    ``environment_feed``) if it read them whole (its stats say so), else none."""
    try:
        f = json.loads((logs / "recorder.json").read_text()).get(key) or {}
    except (OSError, ValueError):
        return []
    if not f or f.get("torn_bytes") or f.get("problem"):
        return []
    return [p for p in f.get("parts", [f.get("path")]) if p]


class _Stopped(Exception):
    """SIGINT or SIGTERM reached the launcher."""


def _ended(rc: int) -> str:
    """'exited with status 3' or 'was killed by SIGKILL'."""
    if rc is not None and rc < 0:
        try:
            return f"was killed by {signal.Signals(-rc).name}"
        except ValueError:
            pass
    return f"exited with status {rc}"


def _write_pids(work: Path, procs, server=None) -> None:
    """logs/pids.json: the process id of every node started so far, and of the fork
    server (fault injection; a killed launcher must leave none of them). Written to a
    temporary name and renamed: a reader sees the whole file or the previous one, never a
    half-written one (it is rewritten as each node starts)."""
    pids = {role: p.pid for role, p in procs.items()}
    if server is not None:
        pids["forkserver"] = server.proc.pid
    path = work / "logs" / "pids.json"
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(pids, indent=2))
    os.replace(tmp, path)


def _wait_for_client(view, logs: Path, limit_s: float, stop, notice) -> None:
    """Wait until the view has written logs/view.client (a Foxglove client subscribed),
    at most ``limit_s``; RuntimeError when none did or the view ended."""
    port = (logs / "view.ready").read_text().strip()
    url = f"ws://127.0.0.1:{port}"
    notice(f"chute launch: waiting up to {limit_s:g} s for a Foxglove client on {url} "
           f"(Foxglove: Open connection -> Foxglove WebSocket -> {url}); the run starts "
           "when it subscribes")
    client, by = logs / "view.client", time.monotonic() + limit_s
    while not client.exists() and not stop:
        if not view.alive():
            raise RuntimeError("the view ended while waiting for a client (see logs/view.log)")
        if time.monotonic() > by:
            raise RuntimeError(f"no Foxglove client subscribed to the view on {url} within "
                               f"{limit_s:g} s (--view-wait)")
        time.sleep(0.02)
    if stop:
        raise _Stopped()


def _summary(work: Path, status, message, t0, marks, domain, options, codes) -> dict:
    from chute_sim.summary import linearization_digest
    s = {"status": status}
    if message:
        s["message"] = message
    dyn = work / "dynamics_summary.json"
    if dyn.exists():
        d = json.loads(dyn.read_text())
        for stage, t in (d.pop("timing_monotonic_s", None) or {}).items():
            if stage in ("built", "run_started", "run_ended"):
                marks["dynamics_built" if stage == "built" else stage] = t
        s.update({k: v for k, v in d.items() if k not in ("message", "status")})
    lin = work / "linearization.json"
    if lin.exists():
        s["linearization"] = linearization_digest(
            json.loads(lin.read_text()).get("linearization", []))
    elif "analysis" in codes:
        s["linearization_missing"] = "the analysis node wrote no results"
    rec = work / "logs" / "recorder.json"
    if rec.exists():
        stats = json.loads(rec.read_text())
        s["bag_messages"] = stats.get("messages", {})
        problems = []
        for key, who, whose in (("feed", "dynamics", "dynamics'"),
                                ("environment_feed", "environment", "environment's")):
            f = stats.get(key) or {}
            if f.get("torn_bytes") or f.get("problem"):
                problems.append(f.get("problem") or (
                    f"the {whose} feed's last record is torn ({f['torn_bytes']} bytes): the "
                    f"{who} stopped while writing it; logs/{who}.feed is kept"))
        if problems:
            s["feed_problem"] = "; ".join(problems)
    end = marks.get("recorder_stopped", time.monotonic())
    s.update({"launch": options, "launch_wall_time_s": end - t0, "ros_domain_id": domain,
              "mode": options["mode"], "node_exit_codes": codes,
              "launch_timing_s": {k: v - t0 for k, v in sorted(marks.items(), key=lambda kv: kv[1])}})
    return s
