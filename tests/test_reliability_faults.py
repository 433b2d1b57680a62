"""Faults: a node killed in a launched graph, and runs that diverge.

The environment and the analysis are not the run: without them the dynamics goes on
(on its air fallback; a restarted environment is picked up again) and the summary says
what is missing. Without the dynamics there is no run: the launcher stops the rest,
closes the bag and fails with a message naming what happened. A diverging run stops
with a message naming the time and the states, and its bag is closed, in batch and in
the graph alike.
"""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from chute_sim.bag import read_messages, topics

from conftest import CONFIG, ROOT
from test_graph import chute, short_case

ENV_NODE = "chute_env.node"


def launch_in_background(case, out, *extra):
    return subprocess.Popen([sys.executable, "-m", "chute_analysis.app.cli", "launch", str(case),
                             "--out", str(out), "--quiet", *extra],
                            cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def progress(out: Path) -> list[dict]:
    """The dynamics' progress lines so far (one a simulated second)."""
    log = out.with_name(out.name + ".partial") / "logs" / "dynamics.log"
    if not log.exists():
        return []
    return [json.loads(line) for line in log.read_text().splitlines() if line.startswith("{")]


def wait_for(out: Path, what, timeout=60.0) -> dict:
    """The first progress line for which what(line) holds."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        for line in progress(out):
            if what(line):
                return line
        time.sleep(0.05)
    raise AssertionError(f"no progress line as wanted; last: {progress(out)[-1:]}")


def pids(out: Path, role: str) -> dict:
    path = out.with_name(out.name + ".partial") / "logs" / "pids.json"
    deadline = time.monotonic() + 30
    while time.monotonic() < deadline:
        if path.exists():
            p = json.loads(path.read_text())
            if role in p:
                return p
        time.sleep(0.05)
    raise AssertionError(f"no {role} in pids.json")


def child_environment(pid: int) -> dict:
    raw = Path(f"/proc/{pid}/environ").read_bytes()
    return dict(item.split("=", 1) for item in raw.decode().split("\0") if "=" in item)


def dynamics_diagnostics(run: Path) -> list:
    return [s for _, _, _, m in read_messages(run, ["/diagnostics"]) for s in m.status
            if s.name == "chute: dynamics"]


def bag_reads_whole(run: Path) -> int:
    """The bag opens with rosbags and with the independent mcap reader, same count."""
    n_rosbags = sum(1 for _ in read_messages(run))
    from mcap.reader import make_reader
    with open(next((run / "bag").glob("*.mcap")), "rb") as fh:
        n_mcap = sum(1 for _ in make_reader(fh).iter_messages())
    assert n_rosbags == n_mcap > 0
    return n_rosbags


@pytest.mark.slow
@pytest.mark.ros
def test_a_killed_environment_is_replaced_by_the_fallback_and_a_restarted_one_is_used(
        tmp_path, record_property):
    case = short_case(tmp_path, "main_pendulum_upwind", 36.0)
    out = tmp_path / "run"
    proc = launch_in_background(case, out, "--mode", "realtime", "--rtf", "4", "--no-analysis")
    restarted = None
    try:
        wait_for(out, lambda line: line["t"] >= 2.0 and line["air"] == "environment")
        p = pids(out, "dynamics")
        domain = child_environment(p["dynamics"])["ROS_DOMAIN_ID"]
        os.kill(p["environment"], signal.SIGKILL)
        killed_at = progress(out)[-1]["t"]
        wait_for(out, lambda line: line["t"] > killed_at and line["air"].startswith("fallback"))
        # a new environment node with the run's parameters and domain
        params = out.with_name("run.partial") / "logs" / "environment.params.yaml"
        restarted = subprocess.Popen(
            [sys.executable, "-m", ENV_NODE, "--ros-args", "--params-file", str(params)],
            cwd=ROOT, env=dict(os.environ, ROS_DOMAIN_ID=domain,
                               ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST"),
            stderr=subprocess.PIPE, text=True)
        fallback_at = progress(out)[-1]["t"]
        back = wait_for(out, lambda line: line["t"] > fallback_at and line["air"] == "environment")
        # flown to its end, but the seconds without an environment are far more than the
        # 1 % of the flight the scenario allows on fallback air: degraded, exit 4
        assert proc.wait(timeout=120) == 4
    finally:
        if proc.poll() is None:
            proc.kill()
        if restarted is not None:
            restarted.send_signal(signal.SIGTERM)
            _, env_err = restarted.communicate(timeout=30)
            assert "Traceback" not in env_err
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "degraded" and summary["end_reason"] == "t_max"
    assert summary["nodes_died_during_run"] == {"environment": -signal.SIGKILL}
    assert summary["air_input"]["fallback_steps"] > 0
    assert summary["message"].startswith("the air was the fallback (last_good) for ")
    diags = dynamics_diagnostics(out)
    # WARN naming the fallback while the environment was gone, then its data again
    assert any(d.level == 1 and "fallback" in d.message for d in diags)
    late = [d for d in diags if d.level == 0 and float(
        {kv.key: kv.value for kv in d.values}["sim_time_s"]) >= back["t"]]
    assert late and all({kv.key: kv.value for kv in d.values}["air_source"] == "environment"
                        for d in late)
    bag_reads_whole(out)
    # the answers of both environments are in the bag: the first one's feed, then the
    # part the restarted one went on in (chute_common.feed)
    stats = json.loads((out / "logs" / "recorder.json").read_text())
    env = stats["environment_feed"]
    assert [Path(p).name for p in env["parts"]] == ["environment.feed", "environment.feed.1"]
    assert env["problem"] is None and env["records"] > 0
    counts = stats["messages"]
    assert counts["/chute/env/wind"] == counts["/chute/env/gust"] == \
        counts["/chute/env/atmosphere"] > 0
    record_property("node_faults_injected", 1)
    record_property("node_faults_handled", 1)


@pytest.mark.slow
@pytest.mark.ros
def test_a_killed_analysis_leaves_a_complete_run_that_says_what_is_missing(tmp_path,
                                                                          record_property):
    # realtime at 8x on a busy machine may meet stale air now and then: not this test's
    # subject, so the scenario tolerates any fallback share
    case = short_case(tmp_path, "main_pendulum_upwind", 16.0,
                      air_input={"max_fallback_pct": 100.0})
    out = tmp_path / "run"
    proc = launch_in_background(case, out, "--mode", "realtime", "--rtf", "8")
    try:
        wait_for(out, lambda line: line["t"] >= 3.0)
        os.kill(pids(out, "dynamics")["analysis"], signal.SIGKILL)
        code = proc.wait(timeout=120)
        stdout, stderr = proc.communicate()
    finally:
        if proc.poll() is None:
            proc.kill()
    summary = json.loads((out / "summary.json").read_text())
    assert code == 0 and summary["status"] == "complete" and summary["end_reason"] == "t_max"
    assert summary["nodes_died_during_run"] == {"analysis": -signal.SIGKILL}
    assert summary["linearization_missing"] == "the analysis node wrote no results"
    assert "the analysis node was killed by SIGKILL" in summary["message"]
    assert "Traceback" not in stderr
    bag_reads_whole(out)
    record_property("node_faults_injected", 1)
    record_property("node_faults_handled", 1)


@pytest.mark.slow
@pytest.mark.ros
def test_a_killed_dynamics_stops_the_graph_closes_the_bag_and_fails_clearly(tmp_path,
                                                                           record_property):
    case = short_case(tmp_path, "main_pendulum_upwind", 60.0)
    out = tmp_path / "run"
    proc = launch_in_background(case, out, "--mode", "realtime", "--rtf", "4")
    try:
        wait_for(out, lambda line: line["t"] >= 2.0)
        p = pids(out, "dynamics")
        os.kill(p["dynamics"], signal.SIGKILL)
        code = proc.wait(timeout=120)
        _, stderr = proc.communicate()
    finally:
        if proc.poll() is None:
            proc.kill()
    assert code == 3
    assert stderr.strip().endswith(
        "failed (the dynamics node was killed by SIGKILL (see logs/dynamics.log)) -> "
        f"{out}") and "Traceback" not in stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "failed"
    codes = summary["node_exit_codes"]
    assert codes["dynamics"] == -signal.SIGKILL
    assert codes["environment"] == codes["analysis"] == codes["recorder"] == 0
    for pid in p.values():           # every node is gone
        assert not Path(f"/proc/{pid}").exists() or \
            Path(f"/proc/{pid}/stat").read_text().split()[2] == "Z"
    assert (out / "bag" / "metadata.yaml").exists()
    assert bag_reads_whole(out) and topics(out)["/clock"][1] >= 2 * 16
    record_property("node_faults_injected", 1)
    record_property("node_faults_handled", 1)


def diverging_case(tmp_path: Path, atmosphere: str) -> Path:
    """The main pendulum with a payload normal-force and moment slope 10^k times the
    report's: the attitude diverges within the first steps."""
    import yaml
    data = {"base": str(CONFIG / "cases" / "main_pendulum.yaml"), "name": "diverging",
            "integration": {"t_max_s": 20.0},
            "payload": {"cm_to_cp_m": 5.0, "aero": {"normal": {"polynomial": [0.0, 1e30]},
                                                     "moment": {"polynomial": [0.0, 1e30]}}}}
    if atmosphere == "constant":    # no altitude limit: the state itself goes non-finite
        data["environment"] = {"atmosphere": {"model": "constant", "density_kg_m3": 1.0}}
        data["payload"]["aero"] = {"normal": {"polynomial": [0.0, 1e100]},
                                   "moment": {"polynomial": [0.0, 1e100]}}
    path = tmp_path / f"diverging_{atmosphere}.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


# Both ways a run diverges read alike (issue 17): the state itself goes non-finite, or a
# body leaves the standard atmosphere (-5 to 86 km) and its NaN density makes it so.
@pytest.mark.parametrize("atmosphere, names", [
    ("constant", "the integration diverged at t = "),      # NaN/inf in the state
    ("ussa1976", "the integration diverged at t = "),      # above the atmosphere first
])
def test_a_diverging_batch_run_fails_naming_the_time_and_the_state(tmp_path, atmosphere, names,
                                                                    record_property):
    case = diverging_case(tmp_path, atmosphere)
    proc = chute("simulate", case, "--out", tmp_path / "run", "--quiet", check=False)
    assert proc.returncode == 3 and "Traceback" not in proc.stderr
    line = proc.stderr.strip()
    assert line.startswith(f"chute simulate: {names}") and line.count("\n") == 0
    assert ("v3.x" in line) if atmosphere == "constant" else ("altitude" in line)
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summary["status"] == "failed" and summary["message"] in line
    assert (tmp_path / "run" / "bag" / "metadata.yaml").exists()     # closed
    bag_reads_whole(tmp_path / "run")
    record_property("numerical_faults_injected", 1)
    record_property("numerical_faults_handled", 1)


@pytest.mark.slow
@pytest.mark.ros
@pytest.mark.parametrize("atmosphere, names", [
    ("constant", "the integration diverged at t = "),
    ("ussa1976", "the integration diverged at t = "),
])
def test_a_diverging_graph_run_fails_naming_the_time_and_the_state(tmp_path, atmosphere, names,
                                                                   record_property):
    case = diverging_case(tmp_path, atmosphere)
    proc = chute("launch", case, "--out", tmp_path / "run", "--quiet", "--no-analysis",
                 check=False)
    assert proc.returncode == 3 and "Traceback" not in proc.stderr
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summary["status"] == "failed" and summary["message"].startswith(names)
    assert ("v3.x" if atmosphere == "constant" else "altitude") in summary["message"]
    assert summary["message"] in proc.stderr
    assert "Traceback" not in (tmp_path / "run" / "logs" / "dynamics.log").read_text()
    events = [json.loads(m.data) for _, _, _, m in read_messages(tmp_path / "run",
                                                                 ["/chute/events"])]
    assert events[-1]["event"] == "fault" and events[-1]["message"] == summary["message"]
    assert bag_reads_whole(tmp_path / "run")
    record_property("numerical_faults_injected", 1)
    record_property("numerical_faults_handled", 1)


@pytest.mark.slow
@pytest.mark.ros
def test_a_killed_launcher_takes_its_nodes_down_and_their_bag_is_closed(tmp_path,
                                                                       record_property):
    case = short_case(tmp_path, "main_pendulum_upwind", 60.0)
    out = tmp_path / "run"
    proc = launch_in_background(case, out, "--mode", "realtime", "--rtf", "4")
    try:
        wait_for(out, lambda line: line["t"] >= 2.0)
        p = pids(out, "dynamics")
        proc.kill()
        proc.wait(timeout=30)
        deadline = time.monotonic() + 30     # every node gets SIGTERM and ends by itself
        while any(Path(f"/proc/{pid}").exists() for pid in p.values()) and \
                time.monotonic() < deadline:
            time.sleep(0.1)
    finally:
        for pid in p.values():
            with __import__("contextlib").suppress(ProcessLookupError):
                os.kill(pid, signal.SIGKILL)
    assert not any(Path(f"/proc/{pid}").exists() for pid in p.values())
    partial = out.with_name("run.partial")
    # no summary: never taken for a result; the bag in it is closed and whole
    assert not out.exists() and not (partial / "summary.json").exists()
    assert (partial / "bag" / "metadata.yaml").exists()
    n = sum(1 for _ in read_messages(partial))
    from mcap.reader import make_reader
    with open(next((partial / "bag").glob("*.mcap")), "rb") as fh:
        assert sum(1 for _ in make_reader(fh).iter_messages()) == n > 0
    logs = "".join(f.read_text() for f in (partial / "logs").glob("*.log"))
    assert "Traceback" not in logs
    record_property("node_faults_injected", 1)
    record_property("node_faults_handled", 1)
