"""A Monte Carlo study: a case, a dispersion file, a master seed and a number of runs.

:func:`prepare` loads and checks everything (exit 2 material: ConfigError, UserError)
and decides what a ``--resume`` still has to run; :func:`execute` runs the nominal case
and then the dispersed runs on a Dask client into the table; :func:`table_statistics`
computes ``stats.json`` from the table alone.

Folder ``DIR``: ``study.json`` (what was asked, the nominal run; written before any
run), ``runs.parquet`` and ``runs.csv`` (one row per run), ``stats.json``,
``footprint.geojson``; the presentation layer adds ``report/``.
"""
from __future__ import annotations

import hashlib
import json
import math
import os
import time
from dataclasses import dataclass, field
from pathlib import Path

from chute_common.errors import ConfigError, UserError

from chute_analysis.studies.case_runs import (CRASHED, OK, STATUSES, Case, one_line, run_case,
                                              with_overrides)
from chute_analysis.studies.dispersions import (Dispersions, check_extremes, get_dotted,
                                                load_dispersions, run_seed)
from chute_analysis.studies.folder import open_study_folder
from chute_analysis.studies.footprint import containment_radii, ellipses, footprint_geojson
from chute_analysis.studies.metrics import MARGINS, RUN_METRICS
from chute_analysis.studies.runner import RunStats, run_tasks
from chute_analysis.studies.statistics import CONFIDENCE, QUANTILES, describe
from chute_analysis.studies.table import ResultTable

__all__ = ["DispersedPlan", "NominalPlan", "MonteCarloStudy", "prepare", "execute",
           "table_statistics", "run_columns", "METRIC_COLUMNS", "StudyFailed",
           "write_json", "fingerprint"]

# per-run metric columns, after the drawn inputs
METRIC_COLUMNS = (["impact_east_m", "impact_north_m"] + [m for m, _, _ in RUN_METRICS]
                  + [m for m, _, _ in MARGINS] + ["end_reason"])
# the metrics stats.json describes
STAT_METRICS = ("impact_east_m", "impact_north_m", "impact_time_s", "impact_speed_mps",
                "impact_vertical_speed_mps", "impact_horizontal_speed_mps", "impact_tilt_deg",
                "max_riser_tension_N", "max_abs_theta1_deg", "max_abs_theta3_deg",
                "theta1_overshoot_pct", "theta3_overshoot_pct", "max_cone1_deg",
                "max_cone3_deg", "final_descent_rate_mps", "system_mass_kg",
                "stability_margin_per_s",
                "long_period_margin_per_s", "payload_margin_per_s", "riser_margin_per_s")
CONSOLIDATE_EVERY_S = 5.0
NAN = float("nan")


class StudyFailed(RuntimeError):
    """The study cannot go on (e.g. the nominal case itself fails): exit 3."""


def write_json(path: Path, data) -> None:
    """Write JSON under a temporary name and rename: whole or absent."""
    tmp = Path(str(path) + ".tmp")
    tmp.write_text(json.dumps(data, indent=1, allow_nan=False, default=_jsonable) + "\n",
                   encoding="utf-8")
    os.replace(tmp, path)


def _jsonable(v):
    if hasattr(v, "item"):
        return v.item()
    raise TypeError(f"{type(v).__name__} is not JSON")


def clean(v):
    """NaN -> None, recursively (JSON has no NaN)."""
    if isinstance(v, float):
        return v if math.isfinite(v) else None
    if isinstance(v, dict):
        return {k: clean(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [clean(x) for x in v]
    if hasattr(v, "item"):
        return clean(v.item())
    return v


def fingerprint(data) -> str:
    """SHA-256 of a mapping's canonical JSON: the same study or not."""
    text = json.dumps(data, sort_keys=True, default=str, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()


def run_columns(dispersions: Dispersions, point_key: bool = False) -> list:
    """The runs table's columns, in order."""
    key = ["point", "run"] if point_key else ["run"]
    return key + ["status", "message", "seed"] + dispersions.columns + METRIC_COLUMNS


class DispersedPlan:
    """The dispersed runs of one or more designs (the runner's plan).

    Run r of every design draws from the same stream (``run_seed(master_seed, r)``), so
    differences between designs are the designs'. Relative dispersions and locations
    left at the nominal follow each design's value of the key.

    Parameters
    ----------
    case : the case.
    dispersions : the loaded dispersion file.
    master_seed : the study's seed.
    designs : overrides of each design (point), applied before the draws.
    nominal_xy : the nominal impact point (map east, north, m) of each design.
    margins : linearize every run for the stability margins.
    every_s, times_s : the margins' analysis times (None: the scenario's schedule).
    point_key : keys are (point, run); else run alone (one design).
    """

    def __init__(self, case: Case, dispersions: Dispersions, master_seed: int, *,
                 designs=({},), nominal_xy=((0.0, 0.0),), margins: bool = True,
                 every_s=None, times_s=(), point_key: bool = False):
        self.case, self.dispersions, self.master_seed = case, dispersions, int(master_seed)
        self.designs = tuple(dict(d) for d in designs)
        self.nominal_xy = tuple(tuple(float(v) for v in xy) for xy in nominal_xy)
        self.margins, self.every_s, self.times_s = margins, every_s, tuple(times_s)
        self.point_key = point_key
        self.nominals = []
        for d in self.designs:
            data = with_overrides(case.data, d, case.source) if d else case.data
            self.nominals.append({e.key: get_dotted(data, e.key) for e in dispersions.entries})

    def _split(self, key):
        return (int(key[0]), int(key[1])) if self.point_key else (0, int(key))

    def inputs(self, key) -> tuple:
        """(seed, drawn inputs) of a run."""
        point, run = self._split(key)
        seed = run_seed(self.master_seed, run)
        return seed, self.dispersions.draw(seed, self.nominals[point])

    def overrides(self, key) -> dict:
        """Every override of the run: its design's, then its draws."""
        point, _ = self._split(key)
        return {**self.designs[point], **self.inputs(key)[1]}

    def _base(self, key) -> dict:
        point, run = self._split(key)
        out = {"run": run}
        if self.point_key:
            out["point"] = point
        return out

    def row(self, key) -> dict:
        point, run = self._split(key)
        out = self._base(key)
        try:
            seed, draws = self.inputs(key)
        except ConfigError as exc:          # a design moved a location out of its bounds
            out.update(status="refused", message=one_line(exc), seed=run_seed(self.master_seed, run))
            return out
        out.update(seed=seed, **draws)
        r = run_case(self.case, {**self.designs[point], **draws}, margins=self.margins,
                     every_s=self.every_s, times_s=self.times_s)
        nx, ny = self.nominal_xy[point]
        r["impact_east_m"] = r.pop("impact_x_m", NAN) - nx
        r["impact_north_m"] = r.pop("impact_y_m", NAN) - ny
        out.update(r)
        return out

    def crash_row(self, key, message: str) -> dict:
        out = self._base(key)
        seed, draws = self.inputs(key)
        out.update(status=CRASHED, message=one_line(message), seed=seed, **draws)
        return out


class NominalPlan:
    """The undispersed run of each design, linearized at the analysis times; with
    ``steady``, also the modes at steady vertical descent (as ``chute locus``)."""

    def __init__(self, case: Case, designs=({},), *, every_s=None, times_s=(),
                 steady: bool = False, perturbation: str = "scaled"):
        self.case = case
        self.designs = tuple(dict(d) for d in designs)
        self.every_s, self.times_s = every_s, tuple(times_s)
        self.steady, self.perturbation = steady, perturbation

    def row(self, point) -> dict:
        from chute_analysis.studies.metrics import mode_sigmas
        point = int(point)
        out = {"point": point}
        r = run_case(self.case, self.designs[point], margins=True, every_s=self.every_s,
                     times_s=self.times_s, keep_tables=True)
        tables = r.pop("_tables", [])
        summary = r.pop("_summary", None)
        out.update(r)
        out["_summary"] = summary
        out["_sigma_max"] = mode_sigmas(tables)
        if self.steady and r["status"] == OK:
            out["_steady"] = self._steady(point)
        return out

    def _steady(self, point) -> dict:
        from chute_sim.dynamics import Model

        from chute_analysis.stability.linearize import jacobian
        from chute_analysis.stability.locus import CALM, steady_descent_state
        try:
            sc = self.case.scenario(self.designs[point])
            x = steady_descent_state(sc)
            table = jacobian(Model(sc.model), 0.0, x, CALM,
                             perturbation=self.perturbation).modes()
        except (ValueError, ArithmeticError) as exc:
            return {"error": one_line(exc)}
        table.parameter = dict(self.designs[point])
        return table.to_dict()

    def crash_row(self, point, message: str) -> dict:
        return {"point": int(point), "status": CRASHED, "message": one_line(message)}


@dataclass
class MonteCarloStudy:
    """What :func:`prepare` found: the plan's parts, the folder, what is left to run."""

    case: Case
    case_path: str
    dispersions_path: str
    dispersions: Dispersions
    seed: int
    runs: int
    out: Path
    table: ResultTable
    meta: dict
    todo: list = field(default_factory=list)
    every_s: float | None = None
    times_s: tuple = ()
    stats: RunStats = field(default_factory=RunStats)

    def plan(self) -> DispersedPlan:
        nom = self.meta["nominal"]
        return DispersedPlan(self.case, self.dispersions, self.seed,
                             nominal_xy=((nom["impact_x_m"], nom["impact_y_m"]),),
                             every_s=self.every_s, times_s=self.times_s)


def prepare(case_path, dispersions_path, *, runs: int, seed: int, out, resume: bool = False,
            origin=None) -> MonteCarloStudy:
    """Load and check the case and the dispersions, and set up (or reopen) ``out``.
    ``origin`` (latitude, longitude deg) places the map origin for footprint.geojson;
    None: the case's site (its ``site`` section, or the default site)."""
    if isinstance(runs, bool) or not isinstance(runs, int) or runs < 1:
        raise UserError(f"--runs = {runs!r} (must be an integer >= 1)")
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise UserError(f"--seed = {seed!r} (must be an integer >= 0)")
    case_path, dispersions_path = Path(case_path), Path(dispersions_path)
    for p, what in ((case_path, "case"), (dispersions_path, "--dispersions")):
        if not p.is_file():
            raise UserError(f"{what} {p}: no such file")
    case = Case.load(case_path)
    nominal = case.scenario({})                           # the case itself must load
    site = nominal.site
    if origin is None:
        origin = (site.latitude_deg, site.longitude_deg)
    disp = load_dispersions(dispersions_path, case.data, case.source)
    check_extremes(disp, case)
    every, times = disp.stability_every_s, disp.stability_times_s
    interval = nominal.output_interval_s
    for v in ([every] if every else []) + list(times):
        if abs(v / interval - round(v / interval)) > 1e-9:
            raise ConfigError(disp.source, "stability", v, f"analysis times must be whole "
                              f"multiples of the case's output.interval_s = {interval:g} s")
    out = Path(out)
    meta = {"kind": "montecarlo", "case": str(case_path), "dispersions": str(dispersions_path),
            "case_sha256": fingerprint(case.data),
            "dispersions_sha256": fingerprint(disp.to_dict()), "seed": seed,
            "origin_deg": [float(origin[0]), float(origin[1])],
            "heading_of_x_deg": float(site.heading_of_x_deg),
            "dispersions_detail": clean(disp.to_dict())}
    old = open_study_folder(out, meta, resume=resume, what="study",
                            same=("kind", "case_sha256", "dispersions_sha256", "seed"))
    if old is not None:
        meta = {**old, **meta}
    meta["runs"] = runs
    table = ResultTable(out, run_columns(disp), key=("run",),
                        int_columns=["seed"] + [k for k, _ in disp.streams])
    done = table.done_keys() if (resume and out.exists()) else set()
    too_many = sorted(k for k in done if k >= runs)
    if too_many:
        raise UserError(f"--runs {runs}: {out} holds runs up to {max(too_many)} already "
                        f"(give --runs >= {max(too_many) + 1})")
    todo = [r for r in range(runs) if r not in done]
    return MonteCarloStudy(case=case, case_path=str(case_path),
                           dispersions_path=str(dispersions_path), dispersions=disp, seed=seed,
                           runs=runs, out=out, table=table, meta=meta, todo=todo,
                           every_s=every, times_s=times)


def _nominal_meta(row: dict) -> dict:
    keep = {k: v for k, v in row.items() if not k.startswith("_")}
    keep["summary"] = row.get("_summary")
    keep["sigma_max_per_s"] = row.get("_sigma_max")
    return clean(keep)


def run_nominals(client, plan: NominalPlan, points) -> list:
    """The nominal rows of ``points`` on the cluster, in point order."""
    rows = []
    run_tasks(client, plan, list(points), rows.extend, batch_size=1)
    return sorted(rows, key=lambda r: r["point"])


def execute(study: MonteCarloStudy, client, *, progress=None) -> MonteCarloStudy:
    """The nominal run (unless a resumed study has it) and the runs still to do.

    Rows are stored as their batches finish; the table is consolidated every few
    seconds and at the end, also on an interrupt.
    """
    out = study.out
    out.mkdir(parents=True, exist_ok=True)
    if "nominal" not in study.meta:
        write_json(out / "study.json", {**study.meta, "status": "running nominal"})
        nominal = run_nominals(client, NominalPlan(study.case, every_s=study.every_s,
                                                   times_s=study.times_s), [0])[0]
        if nominal["status"] != OK or not math.isfinite(nominal.get("impact_x_m", NAN)):
            raise StudyFailed(f"{study.case_path}: the nominal run "
                              + (f"is {nominal['status']}: {nominal['message']}"
                                 if nominal["status"] != OK else "ends without water impact "
                                 f"({nominal.get('end_reason')}): no impact point to disperse"))
        study.meta["nominal"] = _nominal_meta(nominal)
    study.meta["status"] = "running"
    write_json(out / "study.json", study.meta)
    last = [time.monotonic()]

    def sink(rows):
        study.table.append(rows)
        if time.monotonic() - last[0] >= CONSOLIDATE_EVERY_S:
            study.table.consolidate()
            last[0] = time.monotonic()

    try:
        run_tasks(client, study.plan(), study.todo, sink, progress=progress, stats=study.stats)
    finally:
        study.table.consolidate()
    st = study.stats
    study.meta["engine"] = {"runs": st.runs, "batches": st.batches, "workers": st.workers,
                            "compute_s": st.compute_s, "wall_s": st.wall_s,
                            "overhead_fraction": st.overhead_fraction(),
                            "crashed": st.crashed}
    study.meta["status"] = "complete"
    write_json(out / "study.json", study.meta)
    return study


def table_statistics(columns: dict, meta: dict, *, quantiles=QUANTILES,
                     confidence: float = CONFIDENCE) -> dict:
    """stats.json from the runs table (``{column: array}``) and study.json alone."""
    import numpy as np
    status = columns.get("status", np.array([], dtype=object))
    ok = status == OK
    counts = {"runs": int(len(status))}
    counts.update({s: int(np.sum(status == s)) for s in STATUSES})
    impact = ok & np.isfinite(columns["impact_time_s"]) if len(status) else ok
    counts["water_impact"] = int(np.sum(impact))
    metrics = {}
    for m in STAT_METRICS:
        if m in columns:
            metrics[m] = describe(np.asarray(columns[m], dtype=float)[ok], quantiles, confidence)
    east = np.asarray(columns.get("impact_east_m", []), dtype=float)[impact]
    north = np.asarray(columns.get("impact_north_m", []), dtype=float)[impact]
    found = ellipses(east, north)
    return clean({"study": {k: meta.get(k) for k in ("case", "dispersions", "seed", "runs")},
                  "counts": counts, "confidence": confidence, "quantiles": list(quantiles),
                  "metrics": metrics, "ellipses": found,
                  "containment": containment_radii(east, north),
                  "nominal": meta.get("nominal")})


def write_outputs(study_dir: Path) -> dict:
    """Write stats.json and footprint.geojson of a study folder from its table."""
    from chute_analysis.studies.table import read_table
    study_dir = Path(study_dir)
    meta = json.loads((study_dir / "study.json").read_text())
    columns = read_table(study_dir / "runs.parquet")
    stats = table_statistics(columns, meta)
    write_json(study_dir / "stats.json", stats)
    import numpy as np
    ok = (columns["status"] == OK) & np.isfinite(columns["impact_time_s"])
    nom = meta["nominal"]
    geo = footprint_geojson(columns["impact_east_m"][ok], columns["impact_north_m"][ok],
                            stats["ellipses"], meta.get("origin_deg", (0.0, 0.0)),
                            offset_m=(nom["impact_x_m"], nom["impact_y_m"]),
                            heading_of_x_deg=meta.get("heading_of_x_deg", 90.0))
    write_json(study_dir / "footprint.geojson", geo)
    return stats
