"""``chute montecarlo`` end to end: the same table from 1 worker, 2 workers, a separate
Dask cluster, a killed worker and an interrupted-then-resumed study.

The case is main_vertical_wind started at 150 m (each run ~6 s of descent) with the
shipped dispersions, so a study of a few runs takes seconds. Tables are compared
exactly (pyarrow ``Table.equals``): a run's row depends on the master seed and its
index alone. The servers bind to 127.0.0.1 and find their ports themselves (port 0,
the scheduler file).
"""
from __future__ import annotations

import contextlib
import io
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pyarrow.parquet as pq
import pytest
import yaml

from chute_analysis.app.cli import main

from conftest import CONFIG, ROOT

DISPERSIONS = CONFIG / "dispersions" / "srb_main.yaml"
RUNS, SEED = 6, 11


@pytest.fixture(scope="module")
def short_case(tmp_path_factory):
    folder = tmp_path_factory.mktemp("case")
    path = folder / "short_wind.yaml"
    path.write_text(yaml.safe_dump({"base": str(CONFIG / "cases" / "main_vertical_wind.yaml"),
                                    "name": "short_wind",
                                    "initial": {"altitude_m": 150.0}}))
    return path


def montecarlo(case, out, *extra, runs=RUNS, seed=SEED, dispersions=DISPERSIONS):
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        code = main(["montecarlo", str(case), "--dispersions", str(dispersions), "--runs",
                     str(runs), "--seed", str(seed), "--out", str(out), "--quiet", *extra])
    return code, err.getvalue()


def table(out):
    return pq.read_table(Path(out) / "runs.parquet")


@pytest.fixture(scope="module")
def reference(short_case, tmp_path_factory):
    """The study on the embedded local cluster with 2 workers."""
    out = tmp_path_factory.mktemp("ref") / "mc"
    code, err = montecarlo(short_case, out, "--workers", "2", "--bags",
                           "worst:1:max_riser_tension_N")
    assert code == 0, err
    return out


def test_the_study_writes_its_table_statistics_footprint_and_report(reference):
    t = table(reference)
    assert t.column("run").to_pylist() == list(range(RUNS))
    assert set(t.column("status").to_pylist()) == {"ok"}
    for c in ("run", "status", "message", "seed", "environment.wind.plateau_mps",
              "environment.gust.seed", "impact_east_m", "impact_north_m", "impact_time_s",
              "impact_speed_mps", "impact_tilt_deg", "max_riser_tension_N",
              "stability_margin_per_s"):
        assert c in t.schema.names
    assert (reference / "runs.csv").read_text().count("\n") == RUNS + 1
    stats = json.loads((reference / "stats.json").read_text())
    assert stats["counts"]["runs"] == RUNS and stats["counts"]["ok"] == RUNS
    e = stats["ellipses"][1]
    assert e["probability"] == 0.9 and len(e["center_m"]) == 2 and len(e["semi_axes_m"]) == 2
    assert "angle_deg" in e
    geo = json.loads((reference / "footprint.geojson").read_text())
    assert geo["type"] == "FeatureCollection" and len(geo["features"]) == 7
    # no --origin: the map origin is the case's site (the default SRB recovery area)
    from chute_env.site import DEFAULT_SITE
    lon, lat = geo["features"][-1]["geometry"]["coordinates"]
    assert abs(lat - DEFAULT_SITE.latitude_deg) < 0.05 and abs(lon - DEFAULT_SITE.longitude_deg) < 0.05
    report = reference / "report"
    assert {"report.md", "report.html", "footprint.png", "convergence.png",
            "distribution_impact_speed_mps.png"} <= {p.name for p in report.iterdir()}


def test_a_worst_run_rerun_with_its_bag_reproduces_its_row(reference):
    """--bags worst:1:max_riser_tension_N re-runs the run of the largest tension from
    its own scenario file, through chute simulate: the same impact to the last bit."""
    t = table(reference).to_pydict()
    worst = max(range(RUNS), key=lambda i: t["max_riser_tension_N"][i])
    folder = reference / "worst" / f"run-{t['run'][worst]:06d}"
    summary = json.loads((folder / "summary.json").read_text())
    assert (folder / "bag" / "metadata.yaml").is_file()
    assert summary["water_impact_time_s"] == t["impact_time_s"][worst]
    assert summary["max_riser_tension_N"] == t["max_riser_tension_N"][worst]


def _margins_of(linearization_json: Path) -> dict:
    """The four margins of chute linearize's tables (linearization.json), by the rule the
    study's margins follow (chute_analysis.studies.metrics.history_margins)."""
    from types import SimpleNamespace

    from chute_analysis.studies.metrics import history_margins
    entries = json.loads(linearization_json.read_text())["linearization"]
    tables = [SimpleNamespace(modes=[SimpleNamespace(
        name=m["name"], sigma=m["sigma"], natural_frequency=m["natural_frequency_rad_s"],
        structural=m["structural"]) for m in e["modes"]]) for e in entries]
    return history_margins(tables), {e["reference"] for e in entries}


def test_the_margin_columns_are_chute_linearize_of_the_run(reference, tmp_path):
    """A run's stability margins in the table are those of ``chute linearize`` on its
    re-run bag at the study's analysis times (the dispersion file's ``stability``
    schedule), about the same ripple-filtered references. Nothing is calibrated here:
    both sides linearize the same recorded states. Tolerance 1e-9 relative: the bag
    holds the states to the last bit and the times as integer nanoseconds, so the
    ripple fits could see times that differ by < 1e-9 s (measured: equal to the last bit)."""
    t = table(reference).to_pydict()
    worst = max(range(RUNS), key=lambda i: t["max_riser_tension_N"][i])
    folder = reference / "worst" / f"run-{t['run'][worst]:06d}"
    every = yaml.safe_load(DISPERSIONS.read_text())["stability"]["every_s"]
    out = tmp_path / "linearization.json"
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
        assert main(["linearize", str(folder), "--every", str(every), "--out", str(out)]) == 0
    margins, references = _margins_of(out)
    assert "ripple-filtered" in references
    for key in ("stability_margin_per_s", "long_period_margin_per_s", "payload_margin_per_s",
                "riser_margin_per_s"):
        assert margins[key] == pytest.approx(t[key][worst], rel=1e-9, abs=1e-15), key


def test_one_worker_gives_the_table_of_two(reference, short_case, tmp_path):
    code, err = montecarlo(short_case, tmp_path / "mc", "--workers", "1")
    assert code == 0, err
    assert table(tmp_path / "mc").equals(table(reference))
    assert (tmp_path / "mc" / "runs.csv").read_text() == (reference / "runs.csv").read_text()


def _wait_for_rows(out: Path, proc, timeout=120.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        parts = out / "runs.parts"
        if parts.is_dir() and any(parts.glob("*.parquet")):
            return
        assert proc.poll() is None, proc.communicate()
        time.sleep(0.02)
    raise AssertionError("no row was stored in time")


def test_an_interrupted_study_keeps_its_rows_and_resumes_to_the_same_table(reference,
                                                                          short_case, tmp_path):
    out = tmp_path / "mc"
    proc = subprocess.Popen([sys.executable, "-m", "chute_analysis.app.cli", "montecarlo",
                             str(short_case), "--dispersions", str(DISPERSIONS), "--runs",
                             str(RUNS), "--seed", str(SEED), "--out", str(out), "--workers",
                             "2", "--quiet"], cwd=ROOT, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True)
    _wait_for_rows(out, proc)
    os.killpg(proc.pid, signal.SIGINT)       # as Ctrl-C on a terminal: the whole group
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert "interrupted" in err and "--resume" in err and "Traceback" not in err
    kept = table(out)                                     # readable at once
    assert 0 < kept.num_rows < RUNS
    ref = table(reference).to_pydict()
    for i, run in enumerate(kept.column("run").to_pylist()):
        assert kept.slice(i, 1).to_pydict() == {k: [v[run]] for k, v in ref.items()}
    code, err = montecarlo(short_case, out, "--workers", "2")
    assert code == 2 and "holds a study already" in err        # no silent overwrite
    code, err = montecarlo(short_case, out, "--workers", "2", "--resume")
    assert code == 0, err
    assert table(out).equals(table(reference))


@contextlib.contextmanager
def dask_cluster(tmp_path, n_workers=2):
    """A scheduler and n workers, each its own process (group), on 127.0.0.1."""
    dask = Path(sys.executable).with_name("dask")
    sched_file = tmp_path / "scheduler.json"
    env = dict(os.environ, DASK_DISTRIBUTED__WORKER__DAEMON="False")
    procs = []
    try:
        procs.append(subprocess.Popen(
            [str(dask), "scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
             "--scheduler-file", str(sched_file)], cwd=tmp_path, env=env,
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True))
        deadline = time.monotonic() + 60
        while not sched_file.exists() and time.monotonic() < deadline:
            time.sleep(0.05)
        address = json.loads(sched_file.read_text())["address"]
        assert address.startswith("tcp://127.0.0.1:")
        workers = []
        for i in range(n_workers):
            w = subprocess.Popen(
                [str(dask), "worker", "--scheduler-file", str(sched_file), "--nthreads", "1",
                 "--nworkers", "1", "--no-dashboard", "--host", "127.0.0.1",
                 "--name", f"w{i}", "--local-directory", str(tmp_path / f"w{i}")],
                cwd=tmp_path, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                start_new_session=True)
            procs.append(w)
            workers.append(w)
        from distributed import Client
        with Client(address, timeout="30s") as c:
            c.wait_for_workers(n_workers, timeout=60)
        yield address, workers
    finally:
        for p in reversed(procs):
            with contextlib.suppress(ProcessLookupError):
                os.killpg(p.pid, signal.SIGTERM)
        for p in procs:
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait()


@pytest.mark.slow
def test_a_separate_cluster_gives_the_embedded_table(reference, short_case, tmp_path):
    with dask_cluster(tmp_path) as (address, _):
        code, err = montecarlo(short_case, tmp_path / "mc", "--scheduler", address)
    assert code == 0, err
    assert table(tmp_path / "mc").equals(table(reference))


@pytest.mark.slow
def test_a_killed_worker_loses_and_doubles_no_run(reference, short_case, tmp_path):
    out = tmp_path / "mc"
    with dask_cluster(tmp_path) as (address, workers):
        proc = subprocess.Popen([sys.executable, "-m", "chute_analysis.app.cli", "montecarlo",
                                 str(short_case), "--dispersions", str(DISPERSIONS), "--runs",
                                 str(RUNS), "--seed", str(SEED), "--out", str(out),
                                 "--scheduler", address, "--quiet"], cwd=ROOT,
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        _wait_for_rows(out, proc)
        os.killpg(workers[0].pid, signal.SIGKILL)         # the worker and its nanny, midway
        _, err = proc.communicate(timeout=180)
    assert proc.returncode == 0, err
    t = table(out)
    assert t.column("run").to_pylist() == list(range(RUNS))
    assert t.equals(table(reference))


def test_a_run_the_scenario_refuses_is_a_row_with_its_status(short_case, tmp_path):
    """A dispersion whose normal tail reaches a negative payload mass: those runs are
    rows with status refused and the scenario's message; the study exits 3."""
    disp = tmp_path / "d.yaml"
    disp.write_text(yaml.safe_dump({"name": "wide", "dispersions": {"payload.mass_kg": {
        "distribution": "normal", "sigma": 70000.0, "source": "test: half the draws < 0"}}}))
    code, err = montecarlo(short_case, tmp_path / "mc", "--workers", "1", runs=6, seed=1,
                           dispersions=disp)
    t = table(tmp_path / "mc").to_pydict()
    refused = [i for i, s in enumerate(t["status"]) if s == "refused"]
    assert code == 3 and "runs did not complete" in err
    assert t["run"] == list(range(6)) and 0 < len(refused) < 6
    for i in refused:
        assert t["payload.mass_kg"][i] <= 0.0
        assert "payload.mass_kg" in t["message"][i] and "must be > 0" in t["message"][i]
    stats = json.loads((tmp_path / "mc" / "stats.json").read_text())
    assert stats["counts"]["refused"] == len(refused)


@pytest.mark.filterwarnings("ignore::pytest.PytestUnraisableExceptionWarning")
def test_an_interrupt_a_finalizer_swallowed_still_stops_the_study():
    """Ctrl-C that lands in a finalizer (distributed's Future.__del__) is printed as
    "Exception ignored" and lost by Python; the study's stop flag keeps it, and the
    engine's next callback raises it (the interrupted test above once ended exit 0,
    complete, after such a swallowed interrupt)."""
    from chute_analysis.app.studies import interrupts_as_keyboard

    class Finalizer:
        def __del__(self):
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(0.05)             # the handler runs here, inside __del__

    seen = []
    with interrupts_as_keyboard() as stop, contextlib.redirect_stderr(io.StringIO()):
        f = Finalizer()
        del f                            # KeyboardInterrupt raised and ignored
        assert stop.requested
        with pytest.raises(KeyboardInterrupt):
            stop.guard(seen.append)(["a batch of rows"])
    assert seen == []                    # the stop comes before the batch is shown
