"""Run folders: ``chute simulate``'s batch run written to a folder, and what later
commands add to one.

The folder is built under a temporary name beside DIR and renamed to DIR when the run
ends, so a DIR that exists is always a finished run: ``summary.json`` says whether it
completed, failed (numerical fault: the message names the time and the states) or was
interrupted, and whatever was recorded up to then is kept.
"""
from __future__ import annotations

import shutil
import sys
from pathlib import Path

from chute_common.errors import ConfigError, UserError
from chute_sim.outputs import write_summary, write_trajectory
from chute_sim.scenario import load_scenario
from chute_sim.simulate import NumericalFault, run
from chute_sim.summary import summarize

__all__ = ["simulate_to_folder", "prepare_folder", "commit_folder", "write_linearization"]


def prepare_folder(out: Path, overwrite: bool) -> Path:
    """A fresh working folder beside ``out``; refuses to clobber ``out`` unless asked."""
    out = Path(out)
    if out.exists() and not overwrite:
        raise UserError(f"{out} exists (use --overwrite to replace it)")
    if out.exists() and not out.is_dir():
        raise UserError(f"{out} exists and is not a folder")
    work = out.with_name(out.name + ".partial")
    try:
        if work.exists():
            shutil.rmtree(work)
        work.mkdir(parents=True)
    except OSError as exc:              # a file where a folder should be, no permission
        raise UserError(f"{out}: cannot create the run folder ({exc.strerror}: "
                        f"{exc.filename})") from None
    return work


def commit_folder(work: Path, out: Path) -> None:
    """Rename the working folder to its final name (replacing an old result)."""
    if out.exists():
        shutil.rmtree(out)
    work.rename(out)


def simulate_to_folder(case, out: Path, *, storage: str = "mcap", bag: bool = True,
                       overwrite: bool = False, progress=None) -> int:
    """Run ``case`` and write DIR/trajectory.csv, DIR/summary.json (and DIR/bag/)."""
    scenario = load_scenario(case)
    problems = scenario.unavailable()
    if problems:
        raise UserError(problems[0])
    out = Path(out)
    work = prepare_folder(out, overwrite)
    recorder = None
    if bag:
        from chute_sim.recording import BatchRecorder
        recorder = BatchRecorder(work / "bag", scenario, storage=storage)
    status, message, code = "complete", None, 0
    sim = records = None
    wall = 0.0
    try:
        sim, records, wall = run(scenario, progress=progress,
                                 on_chunk=recorder.on_chunk if recorder else None)
    except NumericalFault as exc:
        status, message, code = "failed", str(exc), 3
        sim, records, wall = exc.simulation, exc.records, exc.wall_time_s
    except KeyboardInterrupt as exc:
        status, message, code = "interrupted", "interrupted by the user", 130
        sim = getattr(exc, "simulation", None)
        records = getattr(exc, "records", None)
        wall = getattr(exc, "wall_time_s", 0.0)
    except ConfigError:
        # the scenario's start cannot be computed: refused before anything ran, so no
        # folder is left (the caller says why, exit 2)
        if recorder is not None:
            recorder.close()
            recorder = None
        shutil.rmtree(work, ignore_errors=True)
        raise
    finally:
        if recorder is not None:
            recorder.close()
        if progress is not None:
            sys.stderr.write("\n")
    summary = {"status": status}
    if message:
        summary["message"] = message
    if records is not None and len(records.t):
        write_trajectory(work / "trajectory.csv", records)
        summary.update(summarize(scenario, sim, records, wall))
    summary["status"] = status
    write_summary(work / "summary.json", summary)
    commit_folder(work, out)
    if message:
        print(f"chute simulate: {message}", file=sys.stderr)
    else:
        s = summary
        print(f"{scenario.name}: {s['end_reason']} at t = {s['t_end_s']:.2f} s, "
              f"descent {s['final_descent_rate_mps']:.2f} m/s, "
              f"theta1/theta3 max {s['max_abs_theta1_deg']:.1f}/{s['max_abs_theta3_deg']:.1f} deg, "
              f"drift {s['drift_m']:.1f} m toward {s['drift_bearing_deg'] or 0:.0f} deg, "
              f"{_stage_loads(s)}{s['real_time_factor']:.0f}x real time -> {out}")
    return code


def write_linearization(run: Path, hist, records, out: Path | None = None) -> Path:
    """Write ``linearization.json`` of a linearized recorded run; returns its path.

    With ``out``, there and nothing else. Without, beside the bag, and a run folder's
    ``summary.json`` gets the ``linearization`` digest (docs/outputs.md) and the
    ``limit_cycle`` checks.
    """
    import json

    from chute_analysis.stability.limit_cycle import check_run
    from chute_sim.bag import find_bag
    from chute_sim.summary import linearization_digest
    cycles = {k: v.to_dict() for k, v in check_run(records).items()}
    lin = [tb.to_dict() for tb in hist.tables]
    folder = run if (run / "summary.json").exists() and out is None else None
    out = out if out is not None else (folder or find_bag(run).parent) / "linearization.json"
    out.write_text(json.dumps({"linearization": lin, "unavailable_s": hist.unavailable_s,
                               "limit_cycle": cycles}, indent=1))
    if folder is not None:
        summary = json.loads((folder / "summary.json").read_text())
        summary["linearization"] = linearization_digest(lin, out.name)
        summary["limit_cycle"] = cycles
        write_summary(folder / "summary.json", summary)
    return out


def _stage_loads(summary: dict) -> str:
    """A recovery sequence's loads for the one-line report: how many stages started, the
    largest snatch and the largest tension with the stages they came in ('' without)."""
    stages = summary.get("stages")
    if not stages:
        return ""
    snatch = [(st["snatch_force_N"], st["name"]) for st in stages if st["snatch_force_N"]]
    peak = [(st["max_tension_N"], st["name"]) for st in stages if st["max_tension_N"]]
    text = f"{len(stages)} stages"
    if snatch:
        f, name = max(snatch)
        text += f", snatch {f / 1e3:,.0f} kN ({name})"
    if peak:
        f, name = max(peak)
        text += f", largest tension {f / 1e3:,.0f} kN ({name})"
    return text + ", "
