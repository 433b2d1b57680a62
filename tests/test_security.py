"""Security: scenarios are data, outputs stay in their folder, DDS stays on this machine.

A scenario is read with a safe YAML loader and nothing in the sources evaluates text or
runs a shell; a scenario cannot choose where files are written (the names are fixed);
a launched graph discovers peers on localhost only unless the user opens it.
"""
from __future__ import annotations

import ast
import contextlib
import io
import json
import os
import subprocess
import sys
import time
import types
from pathlib import Path

import pytest
import yaml

from chute_common.scenario_file import ConfigError, _SafeLoader, load_yaml
from chute_analysis.app import launch as launch_module
from chute_analysis.app.cli import main
from chute_sim.scenario import load_scenario

from conftest import CONFIG, ROOT

SOURCES = sorted(p for d in ("chute_common", "chute_sim", "chute_env", "chute_analysis", "bench")
                 for p in (ROOT / d).rglob("*.py"))


UNSAFE_MODULES = {"pickle", "cPickle", "_pickle", "marshal", "shelve", "dill", "cloudpickle"}


def _calls(tree):
    for node in ast.walk(tree):
        if isinstance(node, ast.Call):
            f = node.func
            name = f.id if isinstance(f, ast.Name) else (
                f"{getattr(f.value, 'id', '?')}.{f.attr}" if isinstance(f, ast.Attribute) else "")
            yield name, node


def test_no_source_evaluates_text_runs_a_shell_or_unpickles():
    assert len(SOURCES) > 40
    found = []
    for path in SOURCES:
        text = path.read_text()
        where = path.relative_to(ROOT)
        for name, call in _calls(ast.parse(text)):
            line = f"{where}:{call.lineno}: {name}"
            if name in ("eval", "exec", "compile", "os.system", "os.popen", "yaml.unsafe_load",
                        "yaml.full_load", "yaml.load_all", "pickle.load", "pickle.loads"):
                found.append(line)
            if any(k.arg == "shell" and not (isinstance(k.value, ast.Constant) and
                                              k.value.value is False) for k in call.keywords):
                found.append(f"{line} shell=...")
            if name.startswith("subprocess.") and call.args and \
                    isinstance(call.args[0], (ast.Constant, ast.JoinedStr)):
                found.append(f"{line} with a command string")
            if name == "yaml.load":      # only with the project's safe loader
                loader = [k.value for k in call.keywords if k.arg == "Loader"]
                if not (loader and isinstance(loader[0], ast.Name) and
                        loader[0].id in ("_SafeLoader", "SafeLoader", "CSafeLoader")):
                    found.append(f"{line} without a safe loader")
        for node in ast.walk(ast.parse(text)):      # imported, or imported by name
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else \
                [node.module] if isinstance(node, ast.ImportFrom) else \
                [node.value] if isinstance(node, ast.Constant) and isinstance(node.value, str) \
                else []
            if any(n and n.split(".")[0] in UNSAFE_MODULES for n in names):
                found.append(f"{where}:{node.lineno}: {names}")
        for word in ("shell=True", "os.system("):
            if word in text:
                found.append(f"{where}: mentions {word}")
    assert found == []
    assert issubclass(_SafeLoader, yaml.SafeLoader)


def test_a_yaml_tag_that_builds_an_object_is_refused_and_runs_nothing(tmp_path):
    marker = tmp_path / "ran"
    case = tmp_path / "tag.yaml"
    case.write_text(f"base: {CONFIG / 'cases' / 'main_pendulum.yaml'}\n"
                    f"name: !!python/object/apply:os.system ['touch {marker}']\n")
    with pytest.raises(ConfigError, match="could not determine a constructor"):
        load_scenario(case)
    assert not marker.exists()


@pytest.mark.parametrize("name", ["../../x", "a/b", "..\\..\\x", "/etc/cron.d/x", "x\0y"])
def test_a_scenario_name_cannot_lead_out_of_the_output_folder(tmp_path, name):
    data = load_yaml(CONFIG / "cases" / "main_pendulum.yaml")
    data["name"] = name
    case = tmp_path / "case.yaml"
    case.write_text(yaml.safe_dump(data))
    for command in ("simulate", "launch"):
        err = io.StringIO()
        with contextlib.redirect_stderr(err):
            code = main([command, str(case), "--out", str(tmp_path / "out"), "--quiet"])
        assert code == 2 and ": name = " in err.getvalue() and "path separators" in err.getvalue()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["case.yaml"]


BATCH_FILES = ["bag", "bag/bag.mcap", "bag/metadata.yaml", "summary.json", "trajectory.csv"]


def test_a_batch_run_writes_only_its_fixed_file_names_whatever_the_scenario(tmp_path):
    # a name that is legal but looks like a path, and a description that looks like one
    data = load_yaml(CONFIG / "cases" / "main_pendulum.yaml")
    data.update(name="..evil", description="../../../../tmp/evil")
    data["integration"]["t_max_s"] = 1.0
    case = tmp_path / "case.yaml"
    case.write_text(yaml.safe_dump(data))
    run = tmp_path / "sub" / "run"
    with contextlib.redirect_stdout(io.StringIO()):
        assert main(["simulate", str(case), "--out", str(run), "--quiet"]) == 0
    written = sorted(str(p.relative_to(tmp_path)) for p in tmp_path.rglob("*"))
    assert written == ["case.yaml", "sub", "sub/run"] + [f"sub/run/{f}" for f in BATCH_FILES]


def _fake_server(record):
    class FakeServer:
        """Stands in for the fork server every node is forked from: records its
        environment and the nodes it is asked for, starts nothing."""

        def __init__(self, env, logs, case):
            self.env, self.logs = env, logs
            self.proc = types.SimpleNamespace(pid=0)

        def wait_ready(self, timeout=60.0):
            pass

        def spawn(self, role, module, args, log, capture_stdout=False):
            record.append((role, [sys.executable, "-m", module, *args], self.env))
            raise RuntimeError("not started (test)")

        def close(self, timeout=0.0):
            pass
    return FakeServer


@pytest.mark.parametrize("option, expected", [(None, "LOCALHOST"), ("SUBNET", "SUBNET")])
def test_a_launch_discovers_on_localhost_unless_the_user_opens_it(tmp_path, monkeypatch,
                                                                 option, expected):
    # whatever the shell exports, the launcher's --discovery-range decides
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "SUBNET" if option is None else "LOCALHOST")
    started = []
    monkeypatch.setattr(launch_module, "_ForkServer", _fake_server(started))
    extra = ["--discovery-range", option] if option else []
    with contextlib.redirect_stderr(io.StringIO()):
        code = main(["launch", str(CONFIG / "cases" / "main_pendulum.yaml"), "--out",
                     str(tmp_path / "run"), "--quiet", *extra])
    assert code == 3 and len(started) == 1
    role, cmd, env = started[0]
    assert role == "recorder"                   # the first node, forked from the server
    assert env["ROS_AUTOMATIC_DISCOVERY_RANGE"] == expected
    assert not any(isinstance(c, str) and c.startswith("-c") for c in cmd)     # no code strings
    assert cmd[:3] == [sys.executable, "-m", "chute_sim.recorder"]


@pytest.mark.slow
@pytest.mark.ros
def test_every_launched_node_runs_on_localhost_discovery_and_writes_fixed_names(tmp_path):
    data = load_yaml(CONFIG / "cases" / "main_pendulum.yaml")
    data["integration"]["t_max_s"] = 2.0
    case = tmp_path / "case.yaml"
    case.write_text(yaml.safe_dump(data))
    out = tmp_path / "run"
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE="SYSTEM_DEFAULT")   # overridden
    proc = subprocess.Popen([sys.executable, "-m", "chute_analysis.app.cli", "launch", str(case), "--out",
                             str(out), "--quiet"], cwd=ROOT, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    pids_file = tmp_path / "run.partial" / "logs" / "pids.json"
    children = {}
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and len(children) < 5:
        if pids_file.exists():
            for role, pid in json.loads(pids_file.read_text()).items():
                if role not in children:
                    with contextlib.suppress(OSError):
                        raw = Path(f"/proc/{pid}/environ").read_bytes().decode()
                        children[role] = dict(i.split("=", 1) for i in raw.split("\0") if "=" in i)
        time.sleep(0.02)
    assert proc.wait(timeout=120) == 0, proc.communicate()[1]
    summary = json.loads((out / "summary.json").read_text())
    assert sorted(children) == ["analysis", "dynamics", "environment", "forkserver", "recorder"]
    for role, e in children.items():
        assert e["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "LOCALHOST", role
        assert e["ROS_DOMAIN_ID"] == str(summary["ros_domain_id"]), role
    written = sorted(str(p.relative_to(out)) for p in out.rglob("*"))
    logs = [f"logs/{r}.{s}" for r in ("analysis", "dynamics", "environment", "recorder")
            for s in ("log", "params.yaml")]
    # the eigenvalues live in linearization.json; the summary has a digest of them
    lin = json.loads((out / "linearization.json").read_text())["linearization"]
    assert summary["linearization"]["count"] == len(lin) == 3       # every 1 s from 0 to 2 s
    assert "eigenvalues" not in json.dumps(summary["linearization"])
    assert written == sorted(["bag", "bag/bag.mcap", "bag/metadata.yaml", "dynamics_summary.json",
                              "linearization.json", "logs", "logs/fastdds.xml",
                              "logs/forkserver.log", "logs/pids.json",
                              "logs/recorder.json",
                              "logs/recorder.ready", "summary.json", *logs])
