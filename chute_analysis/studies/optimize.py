"""Optimization of a design: scipy's differential evolution over the Dask workers, then
a local refinement, every evaluation recorded.

The problem: parameters ``--vary KEY:LO:HI`` (scenario keys; the canopy-diameter rule
of :mod:`~chute_analysis.studies.parameters` applies), an objective ``--minimize
METRIC`` and constraints ``--subject-to "METRIC<=X"`` (:mod:`~chute_analysis.studies.
design_metrics`), optionally robust: ``--robust Q --dispersions FILE --runs N``, each
design then evaluated over N dispersed runs drawn from the same streams for every
design (common random numbers, so the objective is a deterministic function of the
design and a small step of the design is not drowned in sampling noise).

Global phase: ``scipy.optimize.differential_evolution`` (a Latin hypercube, whose
first member is the case's own design when it lies within the bounds, so the result is
never worse than the design the study started from) with ``updating='deferred'``
and ``vectorized=True``: each generation's whole trial population comes to
:meth:`Evaluator.population` at once and is evaluated as one batch on the workers
(every candidate's nominal run and dispersed runs together). The ``workers=`` map of
scipy would parallelize only the objective: scipy evaluates constraint functions one
candidate at a time in the calling process, so with constraints the runs would not
spread; the vectorized call hands both to us. Constraints are scipy's (a feasible
candidate beats an infeasible one; of two infeasible ones the less violating wins).

Local phase: COBYLA (derivative-free, inequality constraints, bounds) from the best
design of the global phase, in coordinates scaled to [0, 1], each evaluation a batch on
the workers when it has dispersed runs.

Record and resume: every evaluation is a line of ``DIR/evaluations.csv`` the moment it
is known (the design's exact values, ``repr`` floats; its metrics; its violation), so
nothing is lost on an interrupt. ``--resume`` re-reads them as a cache and runs the
same seeded optimization again: every design it meets again is answered from the
record, bit for bit, so it retraces its path and continues where it stopped.

Result: the best feasible evaluation (lowest objective) of all; with none feasible, the
least-violating one (the smallest sum of relative violations) and status ``infeasible``.
A constraint is ``active`` when its value is within :data:`ACTIVE_FRACTION` of its
scale (the spread of its values over the evaluations) of the bound.
"""
from __future__ import annotations

import csv
import io
import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from chute_common.errors import UserError

from chute_analysis.studies.case_runs import OK, Case, one_line, with_overrides
from chute_analysis.studies.design_metrics import (Constraint, Metric, check_metric,
                                                   evaluate_metric, parse_constraint,
                                                   parse_metric)
from chute_analysis.studies.designs import DesignPlan, split_rows
from chute_analysis.studies.dispersions import get_dotted
from chute_analysis.studies.folder import open_study_folder, optional_dispersions
from chute_analysis.studies.montecarlo import clean, fingerprint, write_json
from chute_analysis.studies.parameters import check_parameter, check_value, design_overrides
from chute_analysis.studies.runner import RunStats, run_tasks

__all__ = ["Problem", "Evaluator", "parse_vary", "prepare", "optimize", "ACTIVE_FRACTION",
           "Outcome"]

ACTIVE_FRACTION = 1e-3
FAILED_VIOLATION = 1e30           # a design whose runs failed: infeasible, never chosen


def parse_vary(text: str):
    """``KEY:LO:HI`` -> (key, lo, hi)."""
    parts = text.rsplit(":", 2)
    if len(parts) != 3 or not parts[0].strip():
        raise UserError(f"--vary = {text!r} (must be KEY:LO:HI, e.g. riser.length_m:10:40)")
    try:
        lo, hi = float(parts[1]), float(parts[2])
    except ValueError:
        raise UserError(f"--vary {text}: LO and HI must be numbers") from None
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise UserError(f"--vary {text}: needs finite LO < HI")
    return parts[0].strip(), lo, hi


@dataclass
class Problem:
    """A checked optimization problem."""

    case: Case
    case_path: str
    vary: list                        # [(key, lo, hi)]
    objective: Metric                 # as read (robust applied)
    constraints: list                 # [Constraint] (robust applied)
    dispersions: object = None
    runs: int = 0
    seed: int = 0
    robust: float | None = None
    popsize: int = 8
    maxiter: int = 10
    local_evals: int = 20
    margins_in_runs: bool = False

    @property
    def keys(self):
        return [k for k, _, _ in self.vary]

    def case_design(self):
        """The case's own values of the varied keys, or None when one lies outside its
        bounds (or is not a number): differential evolution's first member."""
        x = []
        for k, lo, hi in self.vary:
            try:
                v = float(get_dotted(self.case.data, k))
            except (KeyError, IndexError, TypeError, ValueError):
                return None
            if not (lo <= v <= hi):
                return None
            x.append(v)
        return np.array(x)

    def design(self, x) -> dict:
        return design_overrides(self.case.data, {k: float(v) for k, v in zip(self.keys, x)})

    def meta(self) -> dict:
        return {"kind": "optimize", "case": self.case_path,
                "case_sha256": fingerprint(self.case.data),
                "vary": [[k, lo, hi] for k, lo, hi in self.vary],
                "minimize": self.objective.label(),
                "subject_to": [f"{c.metric.label()} {c.op} {c.bound:g}" for c in self.constraints],
                "robust": self.robust, "runs": self.runs, "seed": self.seed,
                "dispersions_sha256": (None if self.dispersions is None
                                       else fingerprint(self.dispersions.to_dict())),
                "popsize": self.popsize, "maxiter": self.maxiter,
                "local_evals": self.local_evals}


def prepare(case_path, vary, minimize, subject_to=(), *, robust=None, dispersions_path=None,
            runs=None, seed=0, popsize=8, maxiter=10, local_evals=20, nominal_summary=None):
    """Check everything that can be checked without a run (exit 2 material).

    ``nominal_summary``: the case's nominal summary, for checking summary-key metrics
    (None: those are checked after the first evaluation).
    """
    case_path = Path(case_path)
    if not case_path.is_file():
        raise UserError(f"case {case_path}: no such file")
    if not vary:
        raise UserError("give at least one --vary KEY:LO:HI")
    case = Case.load(case_path)
    case.scenario({})
    parsed = [parse_vary(v) for v in vary]
    keys = [k for k, _, _ in parsed]
    if len(set(keys)) != len(keys):
        raise UserError("--vary: a key is given twice")
    for key, lo, hi in parsed:
        check_parameter(case, key, "--vary")
        check_value(case, key, lo, f"--vary {key}:{lo:g}:{hi:g}")
        check_value(case, key, hi, f"--vary {key}:{lo:g}:{hi:g}")
    for name, v, low in (("--popsize", popsize, 2), ("--maxiter", maxiter, 0),
                         ("--local-evals", local_evals, 0)):
        if isinstance(v, bool) or not isinstance(v, int) or v < low:
            raise UserError(f"{name} = {v!r} (must be an integer >= {low})")
    if robust is not None:
        if not 0.0 < robust < 1.0:
            raise UserError(f"--robust = {robust!r} (a quantile: 0 < Q < 1, e.g. 0.99)")
        if dispersions_path is None or runs is None:
            raise UserError("--robust Q needs --dispersions FILE and --runs N")
    disp = optional_dispersions(dispersions_path, runs, case)
    objective = parse_metric(minimize, "--minimize").robust(robust, "min")
    constraints = []
    for text in subject_to:
        c = parse_constraint(text)
        constraints.append(Constraint(c.metric.robust(robust, c.op), c.op, c.bound, c.text))
    data = case.data
    for option, m in [("--minimize", objective)] + [("--subject-to", c.metric) for c in constraints]:
        check_metric(m, option, summary=nominal_summary or {}, design_data=data,
                     dispersed=disp is not None)
    margins = any(m.over_runs and m.name.endswith("_margin_per_s")
                  for m in [objective] + [c.metric for c in constraints])
    return Problem(case=case, case_path=str(case_path), vary=parsed, objective=objective,
                   constraints=constraints, dispersions=disp, runs=runs or 0, seed=seed,
                   robust=robust, popsize=popsize, maxiter=maxiter, local_evals=local_evals,
                   margins_in_runs=margins)


def _key(x) -> tuple:
    return tuple(float(v) for v in x)


@dataclass
class Record:
    """One evaluation: the design, its status, objective and constraint values."""

    index: int
    phase: str
    x: tuple
    status: str
    message: str
    objective: float
    values: list                  # constraint metric values
    violations: list

    @property
    def feasible(self) -> bool:
        return self.status == OK and math.isfinite(self.objective) and not any(self.violations)

    def relative_violation(self, constraints) -> float:
        if self.status != OK:
            return math.inf
        return sum(v / max(abs(c.bound), 1.0) for v, c in zip(self.violations, constraints))


class Evaluator:
    """Evaluates designs on the client, records each one, answers repeats from the record."""

    def __init__(self, problem: Problem, client, out: Path, *, progress=None):
        self.p, self.client, self.out = problem, client, Path(out)
        self.cache: dict = {}
        self.records: list = []
        self.phase = "global"
        self.progress = progress
        self.stats = RunStats()
        self.path = self.out / "evaluations.csv"
        self.header = (["evaluation", "phase", "status", "message"] + problem.keys
                       + ["objective"] + [c.text for c in problem.constraints]
                       + ["violation", "feasible"])
        self._load()

    # -- the record ----------------------------------------------------------------------
    def _load(self) -> None:
        if not self.path.exists():
            return
        text = self.path.read_text(encoding="utf-8")
        lines = text.splitlines(keepends=True)
        if lines and not lines[-1].endswith("\n"):
            lines = lines[:-1]                         # cut off by a kill: run it again
        rows = list(csv.reader(lines))
        if not rows or rows[0] != self.header:
            raise UserError(f"--resume {self.out}: evaluations.csv has other columns than "
                            "this problem's")
        n = len(self.p.keys)
        nc = len(self.p.constraints)
        for row in rows[1:]:
            x = tuple(float(v) for v in row[4:4 + n])
            vals = [float(v) for v in row[5 + n:5 + n + nc]]
            rec = Record(index=int(row[0]), phase=row[1], x=x, status=row[2], message=row[3],
                         objective=float(row[4 + n]), values=vals,
                         violations=[c.violation(v) if row[2] == OK else FAILED_VIOLATION
                                     for c, v in zip(self.p.constraints, vals)])
            self.cache[x] = rec
            self.records.append(rec)
        with open(self.path, "w", encoding="utf-8", newline="") as f:
            f.writelines(lines)                        # drop a torn last line for good

    def _write(self, recs) -> None:
        new = not self.path.exists()
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        if new:
            w.writerow(self.header)
        for r in recs:
            w.writerow([r.index, r.phase, r.status, r.message, *(repr(v) for v in r.x),
                        repr(r.objective), *(repr(v) for v in r.values),
                        repr(sum(r.violations)), int(r.feasible)])
        with open(self.path, "a", encoding="utf-8", newline="") as f:
            f.write(buf.getvalue())
            f.flush()
            os.fsync(f.fileno())

    # -- evaluation ----------------------------------------------------------------------
    def evaluate(self, X) -> list:
        """Records of the designs X (S, N); new ones are run as one batch."""
        X = [_key(x) for x in np.atleast_2d(X)]
        todo = []
        for x in X:
            if x not in self.cache and x not in todo:
                todo.append(x)
        if todo:
            self._run(todo)
        return [self.cache[x] for x in X]

    def _run(self, xs) -> None:
        p = self.p
        designs = [p.design(x) for x in xs]
        plan = DesignPlan(p.case, designs, dispersions=p.dispersions, master_seed=p.seed,
                          margins_in_runs=p.margins_in_runs,
                          every_s=p.dispersions.stability_every_s if p.dispersions else None,
                          times_s=p.dispersions.stability_times_s if p.dispersions else ())
        keys = [(j, -1) for j in range(len(xs))]
        if p.dispersions is not None:
            keys += [(j, r) for j in range(len(xs)) for r in range(p.runs)]
        rows = []
        run_tasks(self.client, plan, keys, rows.extend, stats=self.stats)
        nominal, runs = split_rows(rows, len(xs))
        base = (self.records[-1].index + 1) if self.records else 0
        recs = [self._record(base + j, x, designs[j], nominal[j] or {}, runs[j])
                for j, x in enumerate(xs)]
        self._write(recs)
        for r in recs:
            self.cache[r.x] = r
            self.records.append(r)
        if self.progress is not None:
            self.progress(self)

    def _record(self, index, x, design, nominal, runs) -> Record:
        p = self.p
        data = with_overrides(p.case.data, design, p.case.source)
        status, message = nominal.get("status", "error"), nominal.get("message", "")
        obj = evaluate_metric(p.objective, nominal, runs, data)
        values = [evaluate_metric(c.metric, nominal, runs, data) for c in p.constraints]
        if status == OK and not math.isfinite(obj):
            status, message = "no_value", f"{p.objective.label()} has no value (no ok run)"
        if status == OK:
            bad = [c.text for c, v in zip(p.constraints, values) if not math.isfinite(v)]
            if bad:
                status, message = "no_value", f"{bad[0]} has no value (no ok run)"
        viol = ([c.violation(v) for c, v in zip(p.constraints, values)] if status == OK
                else [FAILED_VIOLATION] * len(p.constraints))
        return Record(index=index, phase=self.phase, x=x, status=status,
                      message=one_line(message), objective=obj if status == OK else math.inf,
                      values=values, violations=viol)

    # -- what scipy calls ------------------------------------------------------------------
    def population_objective(self, X):
        """Vectorized objective: X (N, S) or (N,) -> (S,) or scalar."""
        X = np.asarray(X, dtype=float)
        single = X.ndim == 1
        recs = self.evaluate(X.reshape(len(self.p.keys), -1).T)
        out = np.array([r.objective if r.status == OK else math.inf for r in recs])
        return out[0] if single else out

    def population_constraints(self, X):
        """Vectorized constraint values: X (N, S) -> (M, S); (N,) -> (M,)."""
        X = np.asarray(X, dtype=float)
        single = X.ndim == 1
        recs = self.evaluate(X.reshape(len(self.p.keys), -1).T)
        vals = np.array([[_signed_value(c, v, r) for c, v in zip(self.p.constraints, r.values)]
                         for r in recs]).T
        return vals[:, 0] if single else vals


def _signed_value(c: Constraint, v: float, r: Record) -> float:
    """A constraint value scipy checks against its bound; a failed design violates."""
    if r.status != OK or not math.isfinite(v):
        return c.bound + FAILED_VIOLATION if c.op == "<=" else c.bound - FAILED_VIOLATION
    return v


@dataclass
class Outcome:
    status: str                      # optimal | infeasible
    best: Record
    message: str
    evaluations: int
    global_evaluations: int
    active: list = field(default_factory=list)


def optimize(problem: Problem, evaluator: Evaluator) -> Outcome:
    """Differential evolution, then COBYLA from its best design; the best record."""
    from scipy.optimize import Bounds, NonlinearConstraint, differential_evolution, minimize
    p = problem
    lo = np.array([v[1] for v in p.vary])
    hi = np.array([v[2] for v in p.vary])
    cons = ()
    if p.constraints:
        lb = [c.bound if c.op == ">=" else -np.inf for c in p.constraints]
        ub = [c.bound if c.op == "<=" else np.inf for c in p.constraints]
        cons = (NonlinearConstraint(evaluator.population_constraints, lb, ub),)
    evaluator.phase = "global"
    if p.maxiter > 0:
        differential_evolution(evaluator.population_objective, list(zip(lo, hi)),
                               constraints=cons, vectorized=True, updating="deferred",
                               popsize=p.popsize, maxiter=p.maxiter, rng=p.seed,
                               polish=False, init="latinhypercube", x0=p.case_design())
    n_global = len(evaluator.records)
    start = _best(evaluator.records, p.constraints)
    if p.local_evals > 0 and start is not None:
        evaluator.phase = "local"
        span = hi - lo

        def x_of(u):
            return lo + np.clip(u, 0.0, 1.0) * span

        def f(u):
            r = evaluator.evaluate(x_of(u))[0]
            return r.objective if r.status == OK else 1e30

        def g(c, i):
            scale = max(abs(c.bound), 1.0)

            def fun(u):
                r = evaluator.evaluate(x_of(u))[0]
                v = r.values[i] if r.status == OK and math.isfinite(r.values[i]) else (
                    c.bound + FAILED_VIOLATION if c.op == "<=" else c.bound - FAILED_VIOLATION)
                return ((c.bound - v) if c.op == "<=" else (v - c.bound)) / scale
            return fun
        u0 = (np.array(start.x) - lo) / span
        minimize(f, u0, method="COBYLA", bounds=Bounds(np.zeros(len(lo)), np.ones(len(lo))),
                 constraints=[{"type": "ineq", "fun": g(c, i)}
                              for i, c in enumerate(p.constraints)],
                 options={"maxiter": max(p.local_evals, len(lo) + 2),   # COBYLA's least
                          "rhobeg": 0.05, "tol": 1e-6})
    best = _best(evaluator.records, p.constraints)
    if best is None:
        raise UserError("no design could be evaluated (every run failed: see evaluations.csv)")
    status = "optimal" if best.feasible else "infeasible"
    active = _active(best, evaluator.records, p.constraints)
    if best.feasible:
        message = (f"best of {len(evaluator.records)} evaluations: {p.objective.label()} = "
                   f"{best.objective:.6g}")
    else:
        worst = max(range(len(p.constraints)), key=lambda i: best.violations[i])
        message = (f"infeasible: no evaluated design satisfies every constraint; the least "
                   f"violating misses {p.constraints[worst].text} by "
                   f"{best.violations[worst]:.4g}")
    return Outcome(status=status, best=best, message=message,
                   evaluations=len(evaluator.records), global_evaluations=n_global,
                   active=active)


def _best(records, constraints):
    feasible = [r for r in records if r.feasible]
    if feasible:
        return min(feasible, key=lambda r: (r.objective, r.index))
    ok = [r for r in records if r.status == OK]
    if not ok:
        return None
    return min(ok, key=lambda r: (r.relative_violation(constraints), r.index))


def _active(best: Record, records, constraints) -> list:
    out = []
    for i, c in enumerate(constraints):
        vals = np.array([r.values[i] for r in records if r.status == OK], dtype=float)
        vals = vals[np.isfinite(vals)]
        spread = float(np.ptp(vals)) if vals.size > 1 else 0.0
        scale = spread if spread > 0.0 else max(abs(c.bound), 1.0)
        out.append(bool(abs(best.values[i] - c.bound) <= ACTIVE_FRACTION * scale))
    return out


def result_document(problem: Problem, outcome: Outcome, verification=None) -> dict:
    """result.json: status, x by key path, objective, constraints (value, bound, active)."""
    b = outcome.best
    return clean({
        "status": outcome.status, "message": outcome.message,
        "x": dict(zip(problem.keys, b.x)),
        "design": problem.design(b.x),
        "objective": {"metric": problem.objective.label(), "value": b.objective},
        "constraints": [{"metric": c.metric.label(), "text": c.text, "op": c.op,
                         "bound": c.bound, "value": v, "satisfied": viol == 0.0,
                         "violation": viol, "active": a}
                        for c, v, viol, a in zip(problem.constraints, b.values, b.violations,
                                                 outcome.active)],
        "evaluation": b.index, "evaluations": outcome.evaluations,
        "global_evaluations": outcome.global_evaluations,
        "problem": problem.meta(), "verification": verification})


def check_resume(out: Path, problem: Problem, resume: bool) -> None:
    """Refuse to mix problems in one folder."""
    meta = problem.meta()
    open_study_folder(out, meta, resume=resume, what="optimization", same=tuple(meta))
    out.mkdir(parents=True, exist_ok=True)
    write_json(out / "study.json", meta)
