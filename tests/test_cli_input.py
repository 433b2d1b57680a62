"""Every bad command-line value is exit status 2 and one line naming the option, the
value and what is allowed, before anything runs (``chute_analysis.app.cli.main``
in-process; the ROS parameters of the nodes are tested in test_nodes.py)."""
from __future__ import annotations

import contextlib
import io
import json
from pathlib import Path

import pytest

from chute_analysis.app import cli
from chute_analysis.app.cli import main

ROOT = Path(__file__).resolve().parents[1]
CASE = str(ROOT / "config" / "cases" / "main_pendulum.yaml")


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    """A 2-s batch run with its bag, and a plain file to put paths under."""
    import yaml
    tmp = tmp_path_factory.mktemp("cli")
    case = tmp / "short.yaml"
    case.write_text(yaml.safe_dump({"base": CASE, "integration": {"t_max_s": 2.0}}))
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
        assert main(["simulate", str(case), "--out", str(tmp / "run"), "--quiet"]) == 0
    (tmp / "a_file").write_text("not a folder\n")
    return tmp


def refused(argv) -> str:
    """Run the command; assert exit 2 and one line on stderr; return that line."""
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        try:
            code = main(argv)
        except SystemExit as exc:          # argparse's own refusals
            code = exc.code
    lines = err.getvalue().strip().splitlines()
    assert code == 2, (argv, err.getvalue())
    assert len(lines) == 1, (argv, lines)
    return lines[0]


@pytest.mark.parametrize("argv, words", [
    (["launch", CASE, "--out", "{tmp}/x", "--rtf", "0"], "--rtf = 0 (must be in [0.01, 1000]"),
    (["launch", CASE, "--out", "{tmp}/x", "--rtf", "-1"], "--rtf = -1 (must be in [0.01, 1000]"),
    (["launch", CASE, "--out", "{tmp}/x", "--rtf", "5000"], "--rtf = 5000 (must be in"),
    (["launch", CASE, "--out", "{tmp}/x", "--rtf", "nan"], "--rtf = nan (must be in"),
    (["launch", CASE, "--out", "{tmp}/x", "--rtf", "2", "--mode", "lockstep"],
     "--rtf = 2 with --mode lockstep (the real-time factor paces --mode realtime only)"),
    (["launch", CASE, "--out", "{tmp}/x", "--domain-id", "300"],
     "--domain-id = 300 (must be in 0..232"),
    (["launch", CASE, "--out", "{tmp}/x", "--domain-id", "-1"], "--domain-id = -1"),
    (["launch", CASE, "--out", "{tmp}/x", "--wait-for", "my-wind"],
     "--wait-for = 'my-wind' (must be a ROS node name"),
    (["launch", CASE, "--out", "{tmp}/x", "--wait-timeout", "-3"], "--wait-timeout = -3"),
    (["launch", CASE, "--out", "{tmp}/x", "--view-wait", "0"],
     "--view-wait = 0 (must be > 0 and at most 3600 s)"),
    (["launch", CASE, "--out", "{tmp}/x", "--view-wait", "nan"], "--view-wait = nan (must be"),
    (["launch", CASE, "--out", "{tmp}/x", "--view-wait", "1e4"], "--view-wait = 10000 (must be"),
    (["launch", CASE, "--out", "{tmp}/x", "--rtf", "fast"], "argument --rtf: invalid float value"),
    (["launch", CASE, "--out", "{tmp}/x", "--mode", "quick"], "argument --mode: invalid choice"),
    (["launch", CASE, "--out", "{tmp}/a_file/out"], "a_file is a file, not a folder"),
    (["simulate", CASE, "--out", "{tmp}/a_file/out"], "a_file is a file, not a folder"),
    (["simulate", CASE, "--out", "{tmp}/a_file"], "a_file is a file (must be a folder)"),
    (["simulate", CASE], "the following arguments are required: --out"),
    (["simulate", CASE, "--out", "{tmp}/x", "--bogus"], "unrecognized arguments: --bogus"),
    (["plot", "{tmp}/run", "--out", "{tmp}/a_file/figs"], "a_file is a file, not a folder"),
    (["plot", "{tmp}/run", "--out", "{tmp}/f", "--frame", "ned"], "argument --frame: invalid choice"),
    (["report", "{tmp}/run", "--out", "{tmp}/a_file/r"], "a_file is a file, not a folder"),
    (["compare", "{tmp}/run", "{tmp}/run", "--out", "{tmp}/a_file/c"], "a_file is a file"),
    (["linearize", "{tmp}/run", "--every", "0"], "--every = 0 (must be > 0)"),
    (["linearize", "{tmp}/run", "--every", "-1"], "--every = -1 (must be > 0)"),
    (["linearize", "{tmp}/run", "--times", "1,nan"], "--times = 'nan' (must be finite numbers"),
    (["linearize", "{tmp}/run", "--times", "-1"], "--times = -1 (must be >= 0 s)"),
    (["linearize", "{tmp}/run", "--out", "{tmp}/a_file/lin.json"], "a_file is a file"),
    (["linearize", "{tmp}/run", "--out", "{tmp}"], "is a folder (must be a file name)"),
    (["locus", CASE, "--param", "riser.length_m", "--values", "1,inf"], "must be finite"),
    (["locus", CASE, "--param", "riser.length_m", "--values", "15", "--out", "{tmp}/a_file/l"],
     "a_file is a file"),
    (["validate"], "the following arguments are required: --out"),
    (["validate", "--out", "{tmp}/a_file/v.md"], "a_file is a file"),
    (["bag-repair", "{tmp}/run", "--out", "{tmp}/a_file/b"], "a_file is a file"),
    (["demo", "--out", "{tmp}/a_file/d"], "a_file is a file"),
    (["play", "{tmp}/run", "--rate", "0"], "--rate = 0 (must be > 0"),
    (["play", "{tmp}/run", "--rate", "nan"], "--rate = nan (must be > 0"),
    (["play", "{tmp}/run", "--start-offset", "-1"], "--start-offset = -1 (must be >= 0 s)"),
    (["play", "{tmp}/run", "--start-offset", "99"], "--start-offset = 99 s (the bag is only"),
    (["play", "{tmp}/run", "--delay", "-2"], "--delay = -2 (must be >= 0 s)"),
    (["play", "{tmp}/run", "--topics", "/chute/stat", "/clock"],
     "--topics: /chute/stat not in"),
])
def test_a_bad_option_is_exit_2_and_one_line_naming_it(run_dir, argv, words):
    line = refused([a.replace("{tmp}", str(run_dir)) for a in argv])
    assert words in line, line
    assert line.startswith("chute")
    assert not (run_dir / "x").exists() and not (run_dir / "x.partial").exists()


def test_rtf_alone_switches_to_realtime_and_says_so(monkeypatch, tmp_path, capsys):
    seen = {}

    def fake_launch(case, out, **kw):       # no graph: only the options it is given
        seen.update(kw)
        out.mkdir()
        (out / "summary.json").write_text(json.dumps({"status": "complete"}))
        return 0
    monkeypatch.setattr("chute_analysis.app.launch.launch", fake_launch)
    assert main(["launch", CASE, "--out", str(tmp_path / "run"), "--quiet", "--rtf", "2"]) == 0
    assert seen["mode"] == "realtime" and seen["rtf"] == 2.0
    assert "--rtf 2 given: running in --mode realtime" in capsys.readouterr().err
    assert main(["launch", CASE, "--out", str(tmp_path / "run2"), "--quiet"]) == 0
    assert seen["mode"] == "lockstep" and seen["rtf"] is None


def test_the_unrecorded_linearization_times_are_one_line(run_dir, capsys):
    # --every 0.1 s on a run recorded every 1/16 s: only 0.5, 1.0, 1.5 and 2.0 s are
    # output times (multiples of both), the other 16 are not recorded
    out = run_dir / "lin_every.json"
    assert main(["linearize", str(run_dir / "run"), "--every", "0.1", "--out", str(out)]) == 0
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["not recorded, not linearized: 16 times from 0.1 to 1.9 s (e.g. 0.1, 0.2, "
                   "0.3 s; the recorded states are at multiples of output.interval_s)"]
    assert [e["t"] for e in json.loads(out.read_text())["linearization"]] == \
        [0.0, 0.5, 1.0, 1.5, 2.0]


def test_linearize_with_out_leaves_the_run_folder_as_it_was(run_dir, capsys):
    summary = run_dir / "run" / "summary.json"
    before = summary.read_bytes()
    out = run_dir / "elsewhere.json"
    assert main(["linearize", str(run_dir / "run"), "--times", "1,2", "--out", str(out)]) == 0
    assert summary.read_bytes() == before and not (run_dir / "run" / "linearization.json").exists()
    assert [e["t"] for e in json.loads(out.read_text())["linearization"]] == [1.0, 2.0]


def test_linearize_without_out_puts_the_eigenvalues_beside_and_a_digest_in_the_summary(
        run_dir, tmp_path, capsys):
    import shutil
    run = tmp_path / "run"
    shutil.copytree(run_dir / "run", run)
    assert main(["linearize", str(run), "--times", "1,2"]) == 0
    lin = json.loads((run / "linearization.json").read_text())["linearization"]
    digest = json.loads((run / "summary.json").read_text())["linearization"]
    assert digest["file"] == "linearization.json" and digest["count"] == len(lin) == 2
    assert (digest["first_s"], digest["last_s"]) == (1.0, 2.0)
    worst = max((m for e in lin for m in e["modes"] if not m["structural"]),
                key=lambda m: m["sigma"])
    assert digest["least_damped"]["sigma_1_s"] == worst["sigma"]
    assert "eigenvalues" not in json.dumps(digest)


def test_the_cli_writes_one_line_when_a_file_cannot_be_written(run_dir, monkeypatch, capsys):
    def denied(*a, **k):
        raise PermissionError(13, "Permission denied", str(run_dir / "figs" / "theta.png"))
    monkeypatch.setattr("chute_analysis.presentation.figures.plot_run", denied)
    assert main(["plot", str(run_dir / "run"), "--out", str(run_dir / "figs")]) == 3
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"chute plot: cannot use {run_dir / 'figs' / 'theta.png'}: Permission denied"]


def test_cli_helpers_refuse_a_path_under_a_file(tmp_path):
    (tmp_path / "f").write_text("x")
    with pytest.raises(cli.UserError, match="is a file, not a folder"):
        cli.out_folder(tmp_path / "f" / "g" / "h")
    assert cli.out_folder(tmp_path / "new" / "deeper") == tmp_path / "new" / "deeper"


def test_springs_too_soft_for_the_loaded_start_are_refused_naming_the_spring(tmp_path):
    """Line springs of 1e-5 N/m cannot hold the start's riser load at any stretch (eq. 46
    has no fixed point): the scenario is refused, exit 2, one line, nothing written. The
    same case with the report's springs starts (main_pendulum_elastic's own runs)."""
    import yaml
    case = tmp_path / "soft.yaml"
    case.write_text(yaml.safe_dump({"base": str(ROOT / "config" / "cases" /
                                                "main_pendulum_elastic.yaml"),
                                    "parachute": {"line_spring_N_m": 1.0e-5}}))
    line = refused(["simulate", str(case), "--out", str(tmp_path / "run"), "--no-bag"])
    assert "parachute.line_spring_N_m = 1e-05" in line
    assert "eq. 46" in line and "riser.spring_N_m" in line
    assert not (tmp_path / "run").exists() and not (tmp_path / "run.partial").exists()
