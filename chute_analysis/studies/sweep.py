"""A parameter sweep: a full grid over one to three scenario parameters.

At every grid point: the nominal run, linearized at the case's analysis times (the
largest real part of each named mode over the descent), and the modes at steady
vertical descent exactly as ``chute locus`` computes them (calm air, the ``scaled``
perturbation rule); with ``--dispersions`` also N dispersed runs drawn from the same
streams at every point (run r of every point has the same seed), so the differences
between points are the design's, not noise.

Folder ``DIR``: ``study.json``; ``points.parquet/.csv`` (the nominal runs, appended as
they finish) and ``runs.parquet/.csv`` (the dispersed runs, keyed by point and run);
``modes.jsonl`` (every point's steady-descent mode table, a line each); and, from those
alone, ``sweep.parquet``/``sweep.csv`` (one row per point: the parameters under their
key paths, the nominal metrics, the per-mode sigma columns and, with dispersions, the
statistics of the point's runs) and ``modes.json``.

The canopy-diameter rule of :mod:`~chute_analysis.studies.parameters` applies at every
point where ``parachute.nominal_diameter_m`` is swept.
"""
from __future__ import annotations

import itertools
import json
import math
import os
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from chute_common.errors import UserError

from chute_analysis.stability.linearize import SYMMETRY_GROUPS
from chute_analysis.studies.case_runs import OK, Case, one_line
from chute_analysis.studies.designs import MODE_GROUPS, mode_column, steady_sigmas
from chute_analysis.studies.folder import open_study_folder, optional_dispersions
from chute_analysis.studies.metrics import MARGINS, RUN_METRICS
from chute_analysis.studies.montecarlo import (CONSOLIDATE_EVERY_S, DispersedPlan, NominalPlan,
                                               clean, fingerprint, run_columns, write_json)
from chute_analysis.studies.parameters import (DIAMETER_KEY, DIAMETER_RULE, check_parameter,
                                               check_value, design_overrides)
from chute_analysis.studies.runner import RunStats, run_tasks
from chute_analysis.studies.table import ResultTable, read_table

__all__ = ["SweepStudy", "parse_param", "prepare", "execute", "write_sweep", "SWEEP_STATS",
           "POINT_METRICS", "MAX_POINTS"]

MAX_POINTS = 10_000
POINT_METRICS = ([m for m, _, _ in RUN_METRICS] + [m for m, _, _ in MARGINS]
                 + ["impact_x_m", "impact_y_m"])
SWEEP_STATS = ("impact_speed_mps", "impact_tilt_deg", "max_riser_tension_N",
               "impact_east_m", "impact_north_m", "final_descent_rate_mps",
               "stability_margin_per_s")
STAT_KINDS = ("mean", "std", "q0.99", "max")
SIGMA_MAX = "sigma_max_per_s"            # over the descent (the analysis times)
STEADY_SIGMA = "steady_sigma_per_s"      # at steady vertical descent


def _number(text: str):
    text = text.strip()
    if text.lstrip("+-").isdigit():
        return int(text)
    return float(text)


def parse_param(text: str):
    """``KEY=V1,V2,...`` -> (key, [values]); UserError if malformed."""
    key, sep, values = text.partition("=")
    key = key.strip()
    if not sep or not key or not values.strip():
        raise UserError(f"--param = {text!r} (must be KEY=V1,V2,..., e.g. "
                        "riser.length_m=15,20.42,30)")
    try:
        vals = [_number(v) for v in values.split(",") if v.strip()]
    except ValueError:
        raise UserError(f"--param {text}: the values must be comma-separated numbers") from None
    if not vals or any(not math.isfinite(v) for v in vals):
        raise UserError(f"--param {text}: give at least one finite value")
    if len(set(vals)) != len(vals):
        raise UserError(f"--param {text}: a value is given twice")
    return key, vals


def point_columns(keys, design_keys) -> list:
    cols = ["point", "status", "message"] + list(keys)
    cols += [k for k in design_keys if k not in keys]
    cols += POINT_METRICS + ["end_reason"]
    cols += [mode_column(SIGMA_MAX, g) for g in MODE_GROUPS]
    cols += [mode_column(STEADY_SIGMA, g) for g in MODE_GROUPS] + ["steady_margin_per_s"]
    return cols


def stat_column(kind: str, metric: str) -> str:
    return f"{kind}({metric})"


@dataclass
class SweepStudy:
    case: Case
    case_path: str
    params: list                  # [(key, values)]
    points: list                  # [{key: value}]
    designs: list                 # overrides per point (the rule applied)
    out: Path
    meta: dict
    dispersions: object = None
    runs: int = 0
    seed: int = 0
    points_table: ResultTable = None
    runs_table: ResultTable = None
    stats: RunStats = field(default_factory=RunStats)

    @property
    def keys(self):
        return [k for k, _ in self.params]

    def design_keys(self):
        out = []
        for d in self.designs:
            out += [k for k in d if k not in out]
        return out


def prepare(case_path, params, *, out, dispersions_path=None, runs=None, seed=0,
            resume=False) -> SweepStudy:
    """Check the case, the parameters (keys and every value) and the dispersions."""
    case_path = Path(case_path)
    if not case_path.is_file():
        raise UserError(f"case {case_path}: no such file")
    if not params:
        raise UserError("give one to three --param KEY=V1,V2,...")
    if len(params) > 3:
        raise UserError(f"--param given {len(params)} times (a sweep has one to three)")
    parsed = [parse_param(p) for p in params]
    keys = [k for k, _ in parsed]
    if len(set(keys)) != len(keys):
        raise UserError("--param: a key is given twice")
    case = Case.load(case_path)
    case.scenario({})
    for key, values in parsed:
        check_parameter(case, key, "--param")
        for v in values:
            check_value(case, key, v, "--param")
    n = math.prod(len(v) for _, v in parsed)
    if n > MAX_POINTS:
        raise UserError(f"--param: the grid has {n} points (at most {MAX_POINTS})")
    points = [dict(zip(keys, combo)) for combo in itertools.product(*(v for _, v in parsed))]
    designs = [design_overrides(case.data, p) for p in points]
    for p, d in zip(points, designs):          # each combination must load too
        try:
            case.scenario(d)
        except Exception as exc:               # noqa: BLE001 - ConfigError, one line
            raise UserError(f"--param: the grid point {p} does not load ({one_line(exc)})") from None
    disp = optional_dispersions(dispersions_path, runs, case)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise UserError(f"--seed = {seed!r} (must be an integer >= 0)")
    out = Path(out)
    meta = {"kind": "sweep", "case": str(case_path), "case_sha256": fingerprint(case.data),
            "params": [[k, v] for k, v in parsed], "seed": seed, "runs": runs or 0,
            "dispersions": None if disp is None else str(dispersions_path),
            "dispersions_sha256": None if disp is None else fingerprint(disp.to_dict()),
            "diameter_rule": ({k: p for k, p in DIAMETER_RULE} if DIAMETER_KEY in keys else None)}
    open_study_folder(out, meta, resume=resume, what="sweep",
                      same=("kind", "case_sha256", "params", "seed", "runs", "dispersions_sha256"))
    study = SweepStudy(case=case, case_path=str(case_path), params=parsed, points=points,
                       designs=designs, out=out, meta=meta, dispersions=disp, runs=runs or 0,
                       seed=seed)
    study.points_table = ResultTable(out, point_columns(keys, study.design_keys()),
                                     key=("point",), name="points")
    if disp is not None:
        study.runs_table = ResultTable(out, run_columns(disp, point_key=True),
                                       key=("point", "run"),
                                       int_columns=["seed"] + [k for k, _ in disp.streams])
    return study


def _point_row(study: SweepStudy, row: dict) -> dict:
    """A nominal row as a points-table row: parameters, metrics, per-mode sigmas."""
    p = int(row["point"])
    out = {k: v for k, v in row.items() if not k.startswith("_")}
    out.update(study.designs[p])
    for g, v in (row.get("_sigma_max") or {}).items():
        if g in MODE_GROUPS:
            out[mode_column(SIGMA_MAX, g)] = v
    steady = row.get("_steady")
    sig = steady_sigmas(steady if steady and "modes" in steady else None)
    for g, v in sig.items():
        if g in MODE_GROUPS:
            out[mode_column(STEADY_SIGMA, g)] = v
    ms = [v for g, v in sig.items() if g not in ("riser", "altitude", *SYMMETRY_GROUPS)]
    out["steady_margin_per_s"] = max(ms) if ms else math.nan
    return out


def _modes_line(study: SweepStudy, row: dict) -> str:
    p = int(row["point"])
    return json.dumps(clean({"point": p, "values": study.points[p],
                             "steady": row.get("_steady"),
                             SIGMA_MAX: row.get("_sigma_max")}), allow_nan=False) + "\n"


def read_modes(out: Path) -> dict:
    """{point: line} of ``modes.jsonl``; a line cut off by a kill is dropped."""
    path = Path(out) / "modes.jsonl"
    found = {}
    if path.exists():
        for line in path.read_text(encoding="utf-8").splitlines():
            try:
                item = json.loads(line)
            except json.JSONDecodeError:
                continue
            found.setdefault(int(item["point"]), item)
    return found


def execute(study: SweepStudy, client, *, progress=None) -> SweepStudy:
    """Nominal runs of the points not yet done, then the dispersed runs."""
    out = study.out
    out.mkdir(parents=True, exist_ok=True)
    study.meta["status"] = "running"
    write_json(out / "study.json", study.meta)
    modes_done = read_modes(out)
    done = study.points_table.done_keys() & set(modes_done)
    todo = [p for p in range(len(study.points)) if p not in done]
    last = [time.monotonic()]
    modes_file = open(out / "modes.jsonl", "a", encoding="utf-8")

    def sink_points(rows):
        for r in rows:
            modes_file.write(_modes_line(study, r))
        modes_file.flush()
        os.fsync(modes_file.fileno())
        study.points_table.append([_point_row(study, r) for r in rows])
        if time.monotonic() - last[0] >= CONSOLIDATE_EVERY_S:
            study.points_table.consolidate()
            last[0] = time.monotonic()

    try:
        run_tasks(client, NominalPlan(study.case, study.designs, steady=True), todo,
                  sink_points, progress=progress, batch_size=1, stats=study.stats)
    finally:
        modes_file.close()
        study.points_table.consolidate()
    if study.dispersions is not None:
        pts = study.points_table.read()
        nominal_xy = [(float(x), float(y)) for x, y in zip(pts["impact_x_m"], pts["impact_y_m"])]
        plan = DispersedPlan(study.case, study.dispersions, study.seed, designs=study.designs,
                             nominal_xy=nominal_xy, margins=True,
                             every_s=study.dispersions.stability_every_s,
                             times_s=study.dispersions.stability_times_s, point_key=True)
        done = study.runs_table.done_keys()
        keys = [(p, r) for p in range(len(study.points)) for r in range(study.runs)
                if (p, r) not in done]

        def sink_runs(rows):
            study.runs_table.append(rows)
            if time.monotonic() - last[0] >= CONSOLIDATE_EVERY_S:
                study.runs_table.consolidate()
                last[0] = time.monotonic()
        try:
            run_tasks(client, plan, keys, sink_runs, progress=progress, stats=study.stats)
        finally:
            study.runs_table.consolidate()
    study.meta["status"] = "complete"
    write_json(out / "study.json", study.meta)
    return study


def write_sweep(study: SweepStudy) -> dict:
    """``sweep.parquet``/``sweep.csv`` and ``modes.json`` from the stored tables alone;
    returns the sweep's columns."""
    pts = study.points_table.read()
    n = len(study.points)
    have = {int(p): i for i, p in enumerate(pts.get("point", []))}
    cols = study.points_table.columns
    rows = []
    runs = None
    if study.runs_table is not None and study.runs_table.parquet.exists():
        runs = read_table(study.runs_table.parquet)
    for p in range(n):
        if p in have:
            i = have[p]
            row = {c: pts[c][i] for c in cols}
        else:
            row = {"point": p, "status": "incomplete", "message": "not run", **study.designs[p]}
        if study.dispersions is not None:
            sel = np.zeros(0, dtype=bool) if runs is None else (runs["point"] == p)
            got = int(sel.sum())
            ok = sel & (runs["status"] == OK) if runs is not None else sel
            row["runs_done"] = got
            row["runs_ok"] = int(ok.sum())
            if got < study.runs and row["status"] == OK:
                row["status"] = "incomplete"
                row["message"] = f"{got} of {study.runs} dispersed runs"
            for m in SWEEP_STATS:
                x = np.asarray(runs[m], dtype=float)[ok] if runs is not None else np.zeros(0)
                x = x[np.isfinite(x)]
                for kind in STAT_KINDS:
                    row[stat_column(kind, m)] = _stat(kind, x)
        rows.append(row)
    columns = list(cols)
    if study.dispersions is not None:
        columns += ["runs_done", "runs_ok"] + [stat_column(k, m) for m in SWEEP_STATS
                                               for k in STAT_KINDS]
    sweep = ResultTable(study.out, columns, key=("point",), name="sweep",
                        int_columns=["runs_done", "runs_ok"] if study.dispersions else ())
    if sweep.parquet.exists():
        sweep.parquet.unlink()
    sweep.append(rows)
    sweep.consolidate()
    modes = read_modes(study.out)
    write_json(study.out / "modes.json", {"params": study.meta["params"],
                                          "points": [modes[p] for p in sorted(modes)]})
    return sweep.read()


def _stat(kind: str, x) -> float:
    if x.size == 0:
        return math.nan
    if kind == "mean":
        return float(np.mean(x))
    if kind == "std":
        return float(np.std(x, ddof=1)) if x.size > 1 else math.nan
    if kind == "max":
        return float(np.max(x))
    return float(np.quantile(x, float(kind[1:])))
