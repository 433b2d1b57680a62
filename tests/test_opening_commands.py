"""Commands from the avionics under test (issue 14): a separate rclpy process watches the
payload's pose and, at 6,000 ft, calls /chute/command/release; the drogue's release pulls
the mains (main_deploy: after_s 0), and the run goes on to the water. A command the
pending stage does not wait for is refused with its reason, logged, and the run goes on.

The case is config/cases/full_sequence.yaml with the drogue's release (its altitude
trigger at 13,000 ft) made a command; nothing is calibrated here.
"""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from chute_analysis.app.launch import reserve_domain
from chute_sim.bag import read_messages

from conftest import CONFIG

pytestmark = [pytest.mark.slow, pytest.mark.ros]

ROOT = Path(__file__).resolve().parents[1]
RELEASE_AT_M = 1828.8            # 6,000 ft

AVIONICS = r'''
import json, sys
import rclpy
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from geometry_msgs.msg import PoseStamped
from std_srvs.srv import Trigger

rclpy.init()
n = Node("avionics")
asked = {}
clients = {a: n.create_client(Trigger, f"/chute/command/{a}") for a in ("deploy", "release")}

def ask(action, z):
    asked[action] = {"z": z}
    fut = clients[action].call_async(Trigger.Request())
    def done(f, action=action):
        r = f.result()
        asked[action].update(success=r.success, message=r.message)
        print(json.dumps({action: asked[action]}), flush=True)
    fut.add_done_callback(done)

def pose(m):
    z = m.pose.position.z
    if "deploy" not in asked:                  # the next stage waits for an event
        ask("deploy", z)
    if "release" not in asked and z <= %(at)r:  # the barometer says 6,000 ft
        ask("release", z)

n.create_subscription(PoseStamped, "/chute/payload/pose", pose,
                      QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE))
try:
    rclpy.spin(n)
except Exception:
    pass
''' % {"at": RELEASE_AT_M}


@pytest.fixture(scope="module")
def commanded(tmp_path_factory):
    import yaml
    tmp = tmp_path_factory.mktemp("commands")
    base = yaml.safe_load((CONFIG / "cases" / "full_sequence.yaml").read_text())
    stages = base["sequence"]["stages"]
    assert stages[3]["name"] == "drogue_release"
    stages[3]["trigger"] = {"command": "release"}
    case = tmp / "commanded.yaml"
    case.write_text(yaml.safe_dump({"base": str(CONFIG / "cases" / "full_sequence.yaml"),
                                    "sequence": {"stages": stages},
                                    "integration": {"t_max_s": 80.0}}))
    script = tmp / "avionics.py"
    script.write_text(AVIONICS)
    domain, lock = reserve_domain(None)
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    node = subprocess.Popen([sys.executable, str(script)], env=env, stdout=subprocess.PIPE,
                            text=True)
    try:
        proc = subprocess.run([sys.executable, "-m", "chute_analysis.app.cli", "launch",
                               str(case), "--out", str(tmp / "run"), "--quiet",
                               "--no-analysis", "--domain-id", str(domain),
                               "--wait-for", "avionics"],
                              capture_output=True, text=True, cwd=ROOT)
    finally:
        node.send_signal(signal.SIGINT)
        out, _ = node.communicate(timeout=30)
        lock.close()
    answers = {}
    for line in out.splitlines():
        answers.update(json.loads(line))
    events = [json.loads(m.data) for _, _, _, m in read_messages(tmp / "run", ["/chute/events"])]
    return proc, answers, events, json.loads((tmp / "run" / "summary.json").read_text())


def test_the_avionics_release_the_drogue_at_6000_ft_and_the_mains_follow(commanded):
    proc, answers, events, summary = commanded
    assert proc.returncode == 0 and summary["status"] == "complete", proc.stderr
    assert summary["end_reason"] == "water_impact"
    assert answers["release"]["success"] is True
    assert answers["release"]["message"] == "starts 'drogue_release'"
    cmd = next(e for e in events if e["event"] == "command" and e["accepted"])
    start = next(e for e in events if e["event"] == "stage_start"
                 and e["stage"] == "drogue_release")
    # lockstep: the command takes effect at the next step, so the stage starts at the
    # time it was accepted, below 6,000 ft. How far below is the avionics' latency times
    # the run's speed (no step waits for a command; ~70 ms of flight per wall ms): 5-90 m
    # in 3 launches with the machine's cores busy. Paced instead (--rtf 20), the air
    # answers came late on a loaded machine and the run ended degraded
    assert start["t"] == cmd["t"] and start["altitude_m"] <= RELEASE_AT_M
    stages = {s["name"]: s for s in summary["stages"]}
    assert stages["main_deploy"]["start_time_s"] == start["t"]           # after_s: 0
    assert stages["main_deploy"]["snatch_force_N"] > 0.0
    # the case's 10-s cutters disreef the mains once, 10 s after their line stretch
    # (measured: 40.5-41.2 s, 405-484 m, the water at 46.1-46.6 s), unless a late release
    # put that after the water impact (once in CI, with the machine loaded: KeyError
    # main_disreef_1); its 17-s cutters, set for a release at 13,000 ft,
    # come after the water impact from any release below 6,000 ft
    cut = stages["main_deploy"]["line_stretch_time_s"] + 10.0
    if cut < summary["t_end_s"]:
        assert stages["main_disreef_1"]["start_time_s"] == pytest.approx(cut, abs=1e-9)
        assert stages["main_disreef_1"]["inflated_time_s"] is not None
    else:
        assert "main_disreef_1" not in stages
    assert "main_full_open" not in stages


def test_a_command_the_pending_stage_does_not_wait_for_is_refused_and_logged(commanded):
    proc, answers, events, summary = commanded
    assert answers["deploy"]["success"] is False
    assert answers["deploy"]["message"].startswith("the next stage 'drogue_disreef_1' "
                                                   "(disreef) starts on event line_stretch")
    refused = [e for e in events if e["event"] == "command" and not e["accepted"]]
    assert len(refused) == 1 and refused[0]["command"] == "deploy"
    assert refused[0]["reason"] == answers["deploy"]["message"]
    assert summary["status"] == "complete"
