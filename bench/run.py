"""``make bench``: the compiled core's speed targets (issue 11), measured beside 0.1.0's.

Every figure is the median of ``--repeats`` runs (default 5) on this machine, printed as a
Markdown table beside the same measurement of chute 0.1.0 (the pure-Python model), read
from ``bench/baseline_010.json`` (written once by bench/baseline_010.py on the 0.1.0
tree):

1. ``main_vertical_wind`` through ``chute_sim.simulate.run`` after a warm-up run: wall
   time per descent (target <= 45 ms, aim <= 15 ms) and right-hand-side evaluations per
   second;
2. ``chute simulate main_pendulum``, the whole command in a fresh process with a warm
   cache, with and without its bag (target <= 1.5 s with the bag, and the bag <= 1.5x
   the run without it);
3. the dynamic elastic model against the rigid one (``main_pendulum_elastic`` and
   ``main_pendulum``, alternating; target: elastic <= 1.5x rigid);
4. one frozen-point linearization of main_pendulum at 30 s: the Jacobian (88 model
   evaluations through the compiled chart; target <= 1 ms), and with the eigen-
   decompositions and the mode table (``bench/linearize.py``'s figure);
5. ``chute launch main_pendulum``: the whole command and the lockstep loop's real-time
   factor, and the drift of ``realtime`` mode at rtf 1 over 30 s (skipped by
   ``--skip-graph``);
6. cold and warm start of ``chute simulate main_pendulum --no-bag``: the first run with an
   empty kernel cache (it compiles; ``--cold-repeats``, default 1, as it takes tens of
   seconds) and a run right after it.

The machine may be shared: the numbers are medians, and the spread (min-max) is printed.
Its speed also varies with the minute (about twofold on the project's machine): a fixed
Python loop of 3 million additions, timed in CPU seconds before the measurements, before
the launches and after them, says which phase each figure was taken in (0.26-0.29 s in
this machine's fast phase, 0.45 s and more in its slow one).

    python bench/run.py [--repeats 5] [--cold-repeats 1] [--skip-graph] [--json FILE]
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

CASES = ROOT / "config" / "cases"
BASELINE = json.loads((ROOT / "bench" / "baseline_010.json").read_text())


def median_spread(values):
    return statistics.median(values), min(values), max(values)


def batch(case: str, repeats: int) -> dict:
    """``run()`` of a case after one warm-up run: wall per descent, RHS evaluations/s."""
    from chute_sim.scenario import load_scenario
    from chute_sim.simulate import run
    sc = load_scenario(CASES / f"{case}.yaml")
    run(sc)
    walls = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        sim, _, _ = run(sc)
        walls.append(time.perf_counter() - t0)
    wall, lo, hi = median_spread(walls)
    return {"wall_s": wall, "min_s": lo, "max_s": hi, "rhs_evaluations": sim.rhs_evaluations,
            "rhs_per_s": sim.rhs_evaluations / wall, "t_end_s": sim.t}


def elastic_ratio(repeats: int) -> dict:
    """Dynamic elastic against rigid, alternating runs of the pendulum case."""
    from chute_sim.scenario import load_scenario
    from chute_sim.simulate import run
    rigid = load_scenario(CASES / "main_pendulum.yaml")
    elastic = load_scenario(CASES / "main_pendulum_elastic.yaml")
    run(rigid), run(elastic)
    walls = {"rigid": [], "dynamic": []}
    for _ in range(repeats):
        for key, sc in (("rigid", rigid), ("dynamic", elastic)):
            t0 = time.perf_counter()
            run(sc)
            walls[key].append(time.perf_counter() - t0)
    r, d = statistics.median(walls["rigid"]), statistics.median(walls["dynamic"])
    return {"rigid_s": r, "dynamic_s": d, "ratio": d / r}


def linearization(repeats: int) -> dict:
    """One linearization of main_pendulum at 30 s: Jacobian alone, and with the modes."""
    import numpy as np

    from chute_analysis.stability.linearize import jacobian
    from chute_sim.frames import e_to_map
    from chute_sim.scenario import load_scenario
    from chute_sim.simulate import run
    sim, rec, _ = run(load_scenario(CASES / "main_pendulum.yaml"))
    i = int(np.argmin(np.abs(np.asarray(rec.t) - 30.0)))
    x, t = rec.x[i], rec.t[i]
    air = (e_to_map(rec.air1_enu[i]), e_to_map(rec.air3_enu[i]))
    jacobian(sim.model, t, x, air).modes()
    out = {}
    for key, call in (("jacobian", lambda: jacobian(sim.model, t, x, air)),
                      ("with_modes", lambda: jacobian(sim.model, t, x, air).modes())):
        walls = []
        for _ in range(max(repeats, 50)):
            t0 = time.perf_counter()
            call()
            walls.append(time.perf_counter() - t0)
        out[f"{key}_ms"] = 1e3 * statistics.median(walls)
    return out


def command(args, repeats: int, env=None) -> dict:
    """A ``chute`` command in a fresh process: median wall, and its summary's run figures."""
    walls, summaries = [], []
    for _ in range(repeats):
        with tempfile.TemporaryDirectory() as tmp:
            argv = [a.replace("{tmp}", tmp) for a in args]
            t0 = time.perf_counter()
            proc = subprocess.run([sys.executable, "-m", "chute_analysis.app.cli", *argv],
                                  cwd=ROOT, capture_output=True, text=True, env=env)
            walls.append(time.perf_counter() - t0)
            if proc.returncode != 0:
                raise SystemExit(f"chute {' '.join(argv)} failed:\n{proc.stderr}")
            summaries.append(json.loads(Path(tmp, "run", "summary.json").read_text()))
    wall, lo, hi = median_spread(walls)
    rtf = statistics.median(s["real_time_factor"] for s in summaries)
    loop = statistics.median(s["wall_time_s"] for s in summaries)
    return {"wall_s": wall, "min_s": lo, "max_s": hi, "summary_real_time_factor": rtf,
            "summary_wall_time_s": loop, "stderr": proc.stderr, "summaries": summaries,
            "walls": walls}


def launch_breakdown(res: dict) -> str:
    """Where a ``chute launch``'s whole time goes, medians over its runs (the summary's
    launch_timing_s marks, s from the launcher's start)."""
    rows = []
    for whole, s in zip(res["walls"], res["summaries"]):
        t = s["launch_timing_s"]
        rows.append({"whole": whole, "loop": s["wall_time_s"],
                     "outside launch()": whole - s["launch_wall_time_s"],
                     "scenario check": t["scenario_checked"],
                     "fork server ready": t["forkserver_ready"] - t["scenario_checked"],
                     "nodes to run start": t["run_started"] - t["forkserver_ready"],
                     "run end to recorder stopped": t["recorder_stopped"] - t["run_ended"]})
    med = {k: statistics.median(r[k] for r in rows) for k in rows[0]}
    return ", ".join(f"{k} {v:.2f} s" for k, v in med.items())


def cold_and_warm(repeats: int) -> dict:
    """``chute simulate --no-bag`` with an empty kernel cache, then warm, per repeat."""
    colds, warms, notice = [], [], ""
    case = str(CASES / "main_pendulum.yaml")
    args = ["simulate", case, "--out", "{tmp}/run", "--quiet", "--no-bag"]
    for _ in range(repeats):
        cache = tempfile.mkdtemp(prefix="chute-cold-cache-")
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        try:
            cold = command(args, 1, env)
            colds.append(cold["wall_s"])
            notice = cold["stderr"].strip().splitlines()[0] if cold["stderr"].strip() else ""
            warms.append(command(args, 1, env)["wall_s"])
        finally:
            shutil.rmtree(cache, ignore_errors=True)
    return {"cold_s": statistics.median(colds), "warm_s": statistics.median(warms),
            "notice": notice}


def realtime_drift(repeats: int) -> float:
    """``chute launch --mode realtime --rtf 1`` over 30 s: |wall - simulated| / simulated."""
    import yaml
    drifts = []
    with tempfile.TemporaryDirectory() as tmp:
        case = Path(tmp) / "rt30.yaml"
        case.write_text(yaml.safe_dump({"base": str(CASES / "main_pendulum.yaml"),
                                        "integration": {"t_max_s": 30.0}}))
        for _ in range(repeats):
            s = command(["launch", str(case), "--out", "{tmp}/run", "--quiet", "--mode",
                         "realtime", "--rtf", "1", "--no-analysis"], 1)
            drifts.append(abs(s["summary_wall_time_s"] - 30.0) / 30.0)
    return statistics.median(drifts)


def row(what, old, new, target, ok=None):
    mark = "" if ok is None else (" ✓" if ok else " ✗")
    return f"| {what} | {old} | {new}{mark} | {target} |"


_SPEED_CHECK = """
import time
t = time.process_time(); s = 0
for i in range(3_000_000): s += i
print(time.process_time() - t)
"""


def speed_check() -> float:
    """CPU seconds of a module-level Python loop of 3 million additions in a fresh
    interpreter (the check the README's phases are stated in): the machine's phase."""
    out = subprocess.run([sys.executable, "-c", _SPEED_CHECK], capture_output=True,
                         text=True, check=True).stdout
    return float(out)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--cold-repeats", type=int, default=1)
    ap.add_argument("--skip-graph", action="store_true", help="no chute launch")
    ap.add_argument("--json", help="also write the figures to this file")
    args = ap.parse_args(argv)
    r = args.repeats
    base = BASELINE
    res = {"repeats": r, "speed_check_s": {"start": speed_check()}}
    res["batch"] = batch("main_vertical_wind", r)
    res["elastic"] = elastic_ratio(r)
    res["linearization"] = linearization(r)
    case = str(CASES / "main_pendulum.yaml")
    out = ["simulate", case, "--out", "{tmp}/run", "--quiet"]
    command(out, 1)                         # every kernel a run uses is cached from here on
    if not args.skip_graph:
        command(["launch", case, "--out", "{tmp}/run", "--quiet"], 1)   # and the nodes' too
    res["simulate_bag"] = command(out, r)
    res["simulate_no_bag"] = command(out + ["--no-bag"], r)
    if not args.skip_graph:
        res["speed_check_s"]["before_launches"] = speed_check()
        res["launch"] = command(["launch", case, "--out", "{tmp}/run", "--quiet"], r)
        res["speed_check_s"]["after_launches"] = speed_check()
        res["realtime_drift"] = realtime_drift(1)
    res["start"] = cold_and_warm(args.cold_repeats)
    res["speed_check_s"]["end"] = speed_check()

    b, b0 = res["batch"], base["run_main_vertical_wind"]
    bag, nobag = res["simulate_bag"], res["simulate_no_bag"]
    bag0, nobag0 = base["simulate_main_pendulum_with_bag"], base["simulate_main_pendulum_no_bag"]
    el = res["elastic"]
    el0 = (base["run_main_pendulum_elastic_dynamic"]["wall_s"]
           / base["run_main_pendulum"]["wall_s"])
    lin, lin0 = res["linearization"], base["linearization"]
    lines = [f"| measurement (median of {r}; 0.1.0: {base['commit']}, median of "
             f"{base['repeats']}) | 0.1.0 | now | target |", "|---|---|---|---|"]
    lines.append(row("`run()` main_vertical_wind, per descent after warm-up",
                     f"{1e3 * b0['wall_s']:.0f} ms",
                     f"{1e3 * b['wall_s']:.1f} ms ({1e3 * b['min_s']:.1f}-{1e3 * b['max_s']:.1f})",
                     "<= 45 ms (aim 15)", b["wall_s"] <= 0.045))
    lines.append(row("RHS evaluations per second (same run)",
                     f"{b0['rhs_per_s']:,.0f}", f"{b['rhs_per_s']:,.0f} ({b['rhs_evaluations']})",
                     "-"))
    lines.append(row("`chute simulate main_pendulum`, whole command, warm, with bag",
                     f"{bag0['wall_s']:.2f} s",
                     f"{bag['wall_s']:.2f} s ({bag['min_s']:.2f}-{bag['max_s']:.2f})",
                     "<= 1.5 s", bag["wall_s"] <= 1.5))
    lines.append(row("... without bag", f"{nobag0['wall_s']:.2f} s",
                     f"{nobag['wall_s']:.2f} s ({nobag['min_s']:.2f}-{nobag['max_s']:.2f})",
                     "-"))
    ratio = bag["wall_s"] / nobag["wall_s"]
    lines.append(row("... with bag / without", f"{bag0['wall_s'] / nobag0['wall_s']:.2f}x",
                     f"{ratio:.2f}x", "<= 1.5x", ratio <= 1.5))
    lines.append(row("... the run inside it (summary), real-time factor",
                     f"{bag0['summary_real_time_factor']:.0f}x",
                     f"{bag['summary_real_time_factor']:.0f}x", "-"))
    lines.append(row("elastic `dynamic` / rigid, main_pendulum(_elastic) run()", f"{el0:.2f}x",
                     f"{el['ratio']:.2f}x ({1e3 * el['dynamic_s']:.1f} / "
                     f"{1e3 * el['rigid_s']:.1f} ms)", "<= 1.5x", el["ratio"] <= 1.5))
    lines.append(row("linearization per point: the Jacobian (88 evaluations)",
                     f"{lin0['jacobian_ms']:.2f} ms", f"{lin['jacobian_ms']:.2f} ms",
                     "<= 1 ms", lin["jacobian_ms"] <= 1.0))
    lines.append(row("... with eigen-decompositions and the mode table",
                     f"{lin0['linearization_with_modes_ms']:.2f} ms",
                     f"{lin['with_modes_ms']:.2f} ms", "-"))
    if "launch" in res:
        la, la0 = res["launch"], base["launch_main_pendulum_lockstep"]
        lines.append(row("`chute launch main_pendulum`, whole command", f"{la0['wall_s']:.1f} s",
                         f"{la['wall_s']:.1f} s", "loop + 3 s",
                         la["wall_s"] <= la["summary_wall_time_s"] + 3.0))
        lines.append(row("... the lockstep loop, real-time factor",
                         f"{la0['summary_real_time_factor']:.1f}x",
                         f"{la['summary_real_time_factor']:.1f}x "
                         f"({la['summary_wall_time_s']:.2f} s)", ">= 50x",
                         la["summary_real_time_factor"] >= 50))
        lines.append(row("... where the whole command's time goes", "-", launch_breakdown(la),
                         "-"))
        lines.append(row("realtime mode, rtf 1, 30 s simulated: drift of the wall clock",
                         "-", f"{100 * res['realtime_drift']:.2f} %", "< 1 %",
                         res["realtime_drift"] < 0.01))
    st = res["start"]
    lines.append(row(f"`chute simulate --no-bag`, cold start (empty kernel cache, "
                     f"{args.cold_repeats} run)", "-", f"{st['cold_s']:.1f} s", "-"))
    lines.append(row("... warm start (right after)", f"{nobag0['wall_s']:.2f} s",
                     f"{st['warm_s']:.2f} s", "-"))
    print("\n".join(lines))
    print("\nspeed check (3 million Python additions, CPU s): " + ", ".join(
        f"{k.replace('_', ' ')} {v:.2f}" for k, v in res["speed_check_s"].items()))
    if st["notice"]:
        print(f"\nfirst run's notice: {st['notice']}")
    if args.json:
        Path(args.json).write_text(json.dumps(res, indent=2, default=str) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
