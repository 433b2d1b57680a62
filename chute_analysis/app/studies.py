"""``chute montecarlo``, ``chute sweep`` and ``chute optimize``: options to a study, the
progress line, interrupts, and what is written where.

The libraries (:mod:`chute_analysis.studies`) plan, run and tabulate; this module opens
the Dask client the options ask for, shows progress on one line (rewritten on a
terminal, a line every 10 s otherwise), turns SIGINT and SIGTERM into an orderly stop
(the table is consolidated, the exit status is 130 and the message says how to
``--resume``), and draws the figures and reports through the presentation layer.
"""
from __future__ import annotations

import contextlib
import math
import re
import signal
import sys
import time
from pathlib import Path

from chute_common.errors import EXIT_FAILED, EXIT_INPUT, EXIT_INTERRUPTED, UserError

__all__ = ["Progress", "montecarlo_main", "sweep_main", "optimize_main", "parse_bags",
           "interrupts_as_keyboard", "StopRequest", "client_from_args", "verify"]


class Progress:
    """Runs done, failed, rate and time left on one line."""

    def __init__(self, total: int, done: int = 0, label: str = "runs", stream=None,
                 every_s: float = 10.0):
        self.total, self.done, self.failed, self.label = total, done, 0, label
        self.stream = stream or sys.stderr
        self.tty = self.stream.isatty()
        self.start = time.monotonic()
        self.started_at = done
        self.every_s = every_s
        self.last = -math.inf

    def __call__(self, rows) -> None:
        self.done += len(rows)
        self.failed += sum(1 for r in rows if r.get("status") != "ok")
        self.show()

    def line(self) -> str:
        elapsed = time.monotonic() - self.start
        rate = (self.done - self.started_at) / elapsed if elapsed > 0 else 0.0
        left = (self.total - self.done) / rate if rate > 0 else math.inf
        eta = "?" if not math.isfinite(left) else (f"{left:.0f} s" if left < 120 else
                                                   f"{left / 60:.1f} min")
        width = 24
        filled = int(width * self.done / max(self.total, 1))
        bar = "#" * filled + "-" * (width - filled)
        return (f"  [{bar}] {self.done}/{self.total} {self.label}, {self.failed} not ok, "
                f"{rate:.1f}/s, {eta} left")

    def show(self, force: bool = False) -> None:
        now = time.monotonic()
        if self.tty:
            self.stream.write("\r" + self.line() + " ")
            self.stream.flush()
        elif force or now - self.last >= self.every_s:
            self.stream.write(self.line() + "\n")
            self.stream.flush()
            self.last = now

    def close(self) -> None:
        if self.tty:
            self.stream.write("\n")
        else:
            self.show(force=True)
        self.stream.flush()


class StopRequest:
    """Whether SIGINT or SIGTERM came while a study ran.

    The signal raises KeyboardInterrupt where the main thread is; when that is a
    finalizer (distributed's ``Future.__del__``, a WeakSet's callback) the interrupt is
    lost there (:func:`interrupts_as_keyboard` keeps Python's "Exception ignored" report
    of it off stderr). The flag is not: :meth:`guard` raises it again at the next
    finished batch or evaluation, and the command checks it before it reports success.
    """

    def __init__(self):
        self.requested = False

    def check(self) -> None:
        if self.requested:
            raise KeyboardInterrupt

    def guard(self, progress=None):
        """``progress`` (or nothing) preceded by :meth:`check`: the engine's callback."""
        def call(*args):
            self.check()
            if progress is not None:
                progress(*args)
        return call


@contextlib.contextmanager
def interrupts_as_keyboard():
    """SIGINT and SIGTERM raise KeyboardInterrupt and set the yielded
    :class:`StopRequest`, while the block runs."""
    stop = StopRequest()

    def handler(signum, frame):
        stop.requested = True
        raise KeyboardInterrupt
    def unraisable(info):
        # the interrupt raised in a finalizer: lost there, kept in the flag; no
        # "Exception ignored" traceback for a Ctrl-C
        if not (stop.requested and isinstance(info.exc_value, KeyboardInterrupt)):
            previous(info)
    try:
        old = {s: signal.signal(s, handler) for s in (signal.SIGINT, signal.SIGTERM)}
    except ValueError:                 # not the main thread
        yield stop
        return
    previous, sys.unraisablehook = sys.unraisablehook, unraisable
    try:
        yield stop
    finally:
        sys.unraisablehook = previous
        for s, h in old.items():
            signal.signal(s, h)


def client_from_args(args):
    """The Dask client the options ask for (a context manager)."""
    from chute_analysis.studies.runner import open_client
    if args.scheduler is not None and args.workers is not None:
        raise UserError("--workers and --scheduler exclude each other (the cluster's "
                        "workers are its own)")
    return open_client(workers=args.workers, scheduler=args.scheduler)


_BAGS = re.compile(r"^worst:(\d+):([A-Za-z0-9_.]+)$")


def parse_bags(spec: str | None, columns) -> tuple | None:
    """``worst:K:METRIC`` -> (K, METRIC), checked against the table's metric columns."""
    if spec is None:
        return None
    m = _BAGS.match(spec)
    if not m or int(m.group(1)) < 1:
        raise UserError(f"--bags = {spec!r} (must be worst:K:METRIC, K >= 1, e.g. "
                        "worst:5:max_riser_tension_N)")
    k, metric = int(m.group(1)), m.group(2)
    if metric not in columns:
        raise UserError(f"--bags {spec}: {metric!r} is not a metric of the table (one of "
                        f"{', '.join(columns)})")
    return k, metric


def _origin(text: str | None):
    if text is None:
        return None                  # the case's site
    try:
        lat, lon = (float(v) for v in text.split(","))
    except ValueError:
        raise UserError(f"--origin = {text!r} (must be LAT,LON in degrees, e.g. "
                        "28.6,-80.6)") from None
    if not (-90.0 < lat < 90.0 and -180.0 <= lon <= 180.0):
        raise UserError(f"--origin = {text!r} (latitude must be in (-90, 90), longitude "
                        "in [-180, 180])")
    return (lat, lon)


def rerun_with_bags(study, k: int, metric: str, stream=sys.stderr) -> list:
    """Re-run the K worst ok runs by ``metric`` (largest first) with their bags into
    ``DIR/worst/run-NNNNNN/``, each beside its scenario ``run-NNNNNN.yaml``."""
    import numpy as np

    from chute_analysis.app.runfolder import simulate_to_folder
    from chute_analysis.studies.table import read_table
    cols = read_table(study.out / "runs.parquet")
    values = np.asarray(cols[metric], dtype=float)
    ok = (cols["status"] == "ok") & np.isfinite(values)
    order = [i for i in np.argsort(-values, kind="stable") if ok[i]][:k]
    folder = study.out / "worst"
    folder.mkdir(exist_ok=True)
    plan = study.plan()
    written = []
    for i in order:
        run = int(cols["run"][i])
        name = f"run-{run:06d}"
        yaml_path = folder / f"{name}.yaml"
        yaml_path.write_text(study.case.to_yaml(
            plan.overrides(run), name=f"{study.case.data['name']}_{name}",
            description=f"run {run} of the Monte Carlo study in {study.out} (seed "
                        f"{study.seed}): {metric} = {values[i]:.6g}"), encoding="utf-8")
        print(f"chute montecarlo: re-running run {run} ({metric} = {values[i]:.6g}) with "
              f"its bag -> {folder / name}", file=stream)
        with contextlib.redirect_stdout(stream):
            code = simulate_to_folder(yaml_path, folder / name, overwrite=True)
        if code != 0:
            raise RuntimeError(f"the re-run of run {run} ended with status {code}")
        written.append(folder / name)
    return written


def montecarlo_main(args) -> int:
    """``chute montecarlo CASE --dispersions FILE --runs N --seed S --out DIR ...``."""
    from chute_analysis.studies import montecarlo as mc
    from chute_analysis.studies.runner import RunnerError
    if args.out is None:
        args.out = f"montecarlo_{Path(args.case).stem}"
    study = mc.prepare(args.case, args.dispersions, runs=args.runs, seed=args.seed,
                       out=args.out, resume=args.resume, origin=_origin(args.origin))
    bags = parse_bags(args.bags, mc.METRIC_COLUMNS[:-1])
    progress = Progress(study.runs, study.runs - len(study.todo))
    with interrupts_as_keyboard() as stop:
        try:
            with client_from_args(args) as client:
                if not args.quiet:
                    print(f"chute montecarlo: {len(study.todo)} of {study.runs} runs of "
                          f"{study.case_path} on {_where(client)} -> {study.out}",
                          file=sys.stderr)
                mc.execute(study, client, progress=stop.guard(None if args.quiet else progress))
            stop.check()
        except KeyboardInterrupt:
            if not args.quiet:
                progress.close()
            done = study.table.consolidate() if study.out.exists() else 0
            print(f"chute montecarlo: interrupted: {done} of {study.runs} runs in "
                  f"{study.table.parquet}; the same command with --resume completes it",
                  file=sys.stderr)
            return EXIT_INTERRUPTED
        except (mc.StudyFailed, RunnerError) as exc:
            print(f"chute montecarlo: {exc}", file=sys.stderr)
            return EXIT_FAILED
    if not args.quiet:
        progress.close()
    stats = mc.write_outputs(study.out)
    from chute_analysis.presentation.montecarlo import write_report
    md, _, _ = write_report(study.out, command=_command_line(args))
    if bags:
        rerun_with_bags(study, *bags)
    s = stats["metrics"]
    c = stats["counts"]

    def q(metric, p=0.99):
        d = s.get(metric) or {}
        item = next((x for x in d.get("quantiles", []) if x["p"] == p), None)
        return "–" if item is None else f"{item['value']:.4g}"
    print(f"{Path(study.case_path).stem}: {c['ok']} of {c['runs']} runs ok "
          f"({c['runs'] - c['ok']} not); 99 % impact speed {q('impact_speed_mps')} m/s, "
          f"tilt {q('impact_tilt_deg')} deg, riser tension {q('max_riser_tension_N')} N; "
          f"90 % ellipse semi-axes "
          f"{_axes(stats)} m -> {study.out} ({md})")
    if c["ok"] != c["runs"]:
        print(f"chute montecarlo: {c['runs'] - c['ok']} runs did not complete (status and "
              f"message in {study.table.csv})", file=sys.stderr)
        return EXIT_FAILED
    return 0


def _axes(stats) -> str:
    e = next((e for e in stats.get("ellipses", []) if e["probability"] == 0.9), None)
    return "–" if e is None else f"{e['semi_axes_m'][0]:.0f} x {e['semi_axes_m'][1]:.0f}"


def _where(client) -> str:
    from chute_analysis.studies.runner import worker_count
    return f"{worker_count(client)} workers at {client.scheduler.address}"


def _command_line(args) -> str:
    parts = ["chute", "montecarlo", str(args.case), "--dispersions", str(args.dispersions),
             "--runs", str(args.runs), "--seed", str(args.seed), "--out", str(args.out)]
    if args.origin:
        parts += ["--origin", args.origin]
    return " ".join(parts)



# -- chute sweep ---------------------------------------------------------------------------

def sweep_main(args) -> int:
    """``chute sweep CASE --param KEY=V1,V2,... [--dispersions FILE --runs N] --out DIR``."""
    from chute_analysis.studies import sweep as sw
    from chute_analysis.studies.runner import RunnerError
    study = sw.prepare(args.case, args.param, out=args.out, dispersions_path=args.dispersions,
                       runs=args.runs, seed=args.seed, resume=args.resume)
    n = len(study.points)
    progress = Progress(n * (1 + study.runs), 0, label="runs (nominal and dispersed)")
    with interrupts_as_keyboard() as stop:
        try:
            with client_from_args(args) as client:
                if not args.quiet:
                    print(f"chute sweep: {n} points x (1 + {study.runs}) runs of "
                          f"{study.case_path} on {_where(client)} -> {study.out}",
                          file=sys.stderr)
                sw.execute(study, client, progress=stop.guard(None if args.quiet else progress))
            stop.check()
        except KeyboardInterrupt:
            if not args.quiet:
                progress.close()
            if study.out.exists():
                sw.write_sweep(study)
            print(f"chute sweep: interrupted: what finished is in {study.out} (sweep.csv "
                  "marks the incomplete points); the same command with --resume completes it",
                  file=sys.stderr)
            return EXIT_INTERRUPTED
        except RunnerError as exc:
            print(f"chute sweep: {exc}", file=sys.stderr)
            return EXIT_FAILED
    if not args.quiet:
        progress.close()
    cols = sw.write_sweep(study)
    from chute_analysis.presentation.sweep import write_report
    md, _, _ = write_report(study.out, command=_sweep_command(args))
    bad = [int(p) for p, s in zip(cols["point"], cols["status"]) if s != "ok"]
    print(f"{Path(study.case_path).stem}: sweep of {', '.join(study.keys)} over {n} points, "
          f"{n - len(bad)} ok -> {study.out / 'sweep.csv'} ({md})")
    if bad:
        print(f"chute sweep: points {bad[:10]} did not complete (status and message in "
              f"{study.out / 'sweep.csv'})", file=sys.stderr)
        return EXIT_FAILED
    return 0


def _sweep_command(args) -> str:
    parts = ["chute", "sweep", str(args.case)]
    for p in args.param:
        parts += ["--param", p]
    if args.dispersions:
        parts += ["--dispersions", str(args.dispersions), "--runs", str(args.runs),
                  "--seed", str(args.seed)]
    return " ".join(parts + ["--out", str(args.out)])


# -- chute optimize ------------------------------------------------------------------------

def _optimize_progress(stream=sys.stderr, quiet=False, every_s=10.0):
    start = time.monotonic()
    tty = stream.isatty()
    last = [-math.inf]

    def show(ev):
        if quiet or (not tty and time.monotonic() - last[0] < every_s):
            return
        last[0] = time.monotonic()
        from chute_analysis.studies.optimize import _best
        best = _best(ev.records, ev.p.constraints)
        what = "–" if best is None else (
            f"{ev.p.objective.label()} = {best.objective:.5g} at "
            + ", ".join(f"{k} = {v:.5g}" for k, v in zip(ev.p.keys, best.x))
            + ("" if best.feasible else " (infeasible)"))
        line = (f"  {len(ev.records)} evaluations ({ev.phase}), {time.monotonic() - start:.0f} s;"
                f" best: {what}")
        stream.write(("\r" + line + " ") if tty else line + "\n")
        stream.flush()
    return show


def optimize_main(args) -> int:
    """``chute optimize CASE --vary KEY:LO:HI ... --minimize METRIC ... --out DIR``."""
    from chute_analysis.studies import optimize as op
    from chute_analysis.studies.case_runs import Case, run_case
    from chute_analysis.studies.runner import RunnerError
    if not Path(args.case).is_file():
        raise UserError(f"case {args.case}: no such file")
    nominal = run_case(Case.load(args.case), {}, keep_tables=True)   # summary keys to check
    if nominal["status"] != "ok":
        raise UserError(f"case {args.case}: its nominal run is {nominal['status']}: "
                        f"{nominal['message']}")
    problem = op.prepare(args.case, args.vary, args.minimize, args.subject_to or (),
                         robust=args.robust, dispersions_path=args.dispersions, runs=args.runs,
                         seed=args.seed, popsize=args.popsize, maxiter=args.maxiter,
                         local_evals=args.local_evals, nominal_summary=nominal["_summary"])
    out = Path(args.out)
    op.check_resume(out, problem, args.resume)
    started = time.monotonic()
    with interrupts_as_keyboard() as stop:
        try:
            with client_from_args(args) as client:
                evaluator = op.Evaluator(problem, client, out,
                                         progress=stop.guard(_optimize_progress(quiet=args.quiet)))
                if not args.quiet:
                    print(f"chute optimize: {problem.objective.label()} over "
                          f"{', '.join(problem.keys)} on {_where(client)} -> {out}"
                          + (f" ({len(evaluator.records)} evaluations on record)"
                             if evaluator.records else ""), file=sys.stderr)
                outcome = op.optimize(problem, evaluator)
                if not args.quiet and sys.stderr.isatty():
                    sys.stderr.write("\n")
                verification = verify(problem, outcome, out, client)
            stop.check()
        except KeyboardInterrupt:
            print(f"\nchute optimize: interrupted: every evaluation so far is in "
                  f"{out / 'evaluations.csv'}; the same command with --resume continues",
                  file=sys.stderr)
            return EXIT_INTERRUPTED
        except RunnerError as exc:
            print(f"chute optimize: {exc}", file=sys.stderr)
            return EXIT_FAILED
    verification["wall_time_s"] = time.monotonic() - started
    from chute_analysis.studies.montecarlo import write_json
    doc = op.result_document(problem, outcome, verification)
    write_json(out / "result.json", doc)
    from chute_analysis.presentation.optimize import write_report
    md, _, _ = write_report(out, command=_optimize_command(args))
    x = ", ".join(f"{k} = {v:.6g}" for k, v in doc["x"].items())
    if outcome.status != "optimal":
        print(f"chute optimize: {outcome.message} (least violating design: {x}; "
              f"{out / 'result.json'})", file=sys.stderr)
        return EXIT_INPUT
    active = [c["text"] for c in doc["constraints"] if c["active"]]
    print(f"{Path(problem.case_path).stem}: optimal {problem.objective.label()} = "
          f"{outcome.best.objective:.6g} at {x}"
          + (f"; active: {', '.join(active)}" if active else "")
          + f"; {outcome.evaluations} evaluations -> {out / 'optimum.yaml'} ({md})")
    if not (verification["all_satisfied"] and verification["simulate_exit"] == 0):
        bad = [c["text"] for c in verification["constraints"] if not c["satisfied"]]
        print(f"chute optimize: the verification of optimum.yaml "
              + (f"violates {', '.join(bad)}" if bad else "failed to run")
              + " (see result.json)", file=sys.stderr)
        return EXIT_FAILED
    ind = verification.get("independent")
    if ind and not ind["all_satisfied"]:
        bad = [f"{c['text']} ({c['value']:.5g})" for c in ind["constraints"] if not c["satisfied"]]
        print(f"chute optimize: note: with an independent sample (seed {ind['seed']}) "
              f"optimum.yaml misses {', '.join(bad)}: the robust statistics move between "
              "samples; more --runs narrow it (result.json: verification.independent)",
              file=sys.stderr)
    return 0


def verify(problem, outcome, out: Path, client) -> dict:
    """Write optimum.yaml (least_violating.yaml when infeasible), run it through ``chute
    simulate``, and evaluate the written file afresh.

    Two evaluations of the file: with the study's master seed (its dispersed runs draw
    the numbers the optimizer's did, so the file must reproduce the optimum's values
    and satisfy every constraint: ``all_satisfied``), and, when robust, with another
    master seed (seed + 1), an independent sample of the dispersions: ``independent``.
    A statistic of N runs moves between samples (a 99 % quantile of 100 runs by several
    per cent), so an active robust constraint is met by the independent sample only
    about half of the time; the report says how far it lands from the bound."""
    import contextlib as _cl
    import io
    import json

    from chute_analysis.app.runfolder import simulate_to_folder
    from chute_analysis.studies.case_runs import Case
    best = outcome.best
    name = "optimum" if outcome.status == "optimal" else "least_violating"
    path = out / f"{name}.yaml"
    case = problem.case
    x = ", ".join(f"{k} = {v!r}" for k, v in zip(problem.keys, best.x))
    path.write_text(case.to_yaml(problem.design(best.x), name=f"{case.data['name']}_{name}",
                                 description=f"{name} of chute optimize ({problem.objective.label()}): "
                                             f"{x}"), encoding="utf-8")
    folder = out / "verification"
    with _cl.redirect_stdout(io.StringIO()), _cl.redirect_stderr(io.StringIO()):
        code = simulate_to_folder(path, folder, bag=False, overwrite=True)
    fresh = Case.load(path)
    same = _evaluate_file(problem, fresh, client, problem.seed)
    summary = json.loads((folder / "summary.json").read_text())
    nominal = same.pop("_nominal")
    reproduces = (summary.get("status") == "complete" and nominal.get("status") == "ok" and
                  summary.get("t_end_s") == nominal["_summary"]["t_end_s"] and
                  summary.get("max_riser_tension_N") == nominal["_summary"]["max_riser_tension_N"])
    out_doc = {"scenario": path.name, "simulate_folder": folder.name, "simulate_exit": code,
               "simulate_reproduces_nominal": bool(reproduces), "seed": problem.seed,
               "runs": problem.runs, **same,
               "reproduces_optimum": (same["objective"] == best.objective and
                                      [c["value"] for c in same["constraints"]] == best.values)}
    if problem.dispersions is not None:
        independent = _evaluate_file(problem, fresh, client, problem.seed + 1)
        independent.pop("_nominal")
        out_doc["independent"] = {"seed": problem.seed + 1, "runs": problem.runs, **independent}
    return out_doc


def _evaluate_file(problem, case, client, seed: int) -> dict:
    """The objective and constraints of a scenario file: its nominal run and, when the
    problem has dispersions, its dispersed runs with master seed ``seed``."""
    from chute_analysis.studies.design_metrics import evaluate_metric
    from chute_analysis.studies.designs import DesignPlan, split_rows
    from chute_analysis.studies.runner import run_tasks
    disp = problem.dispersions
    plan = DesignPlan(case, [{}], dispersions=disp, master_seed=seed,
                      margins_in_runs=problem.margins_in_runs,
                      every_s=disp.stability_every_s if disp else None,
                      times_s=disp.stability_times_s if disp else ())
    keys = [(0, -1)] + [(0, r) for r in range(problem.runs if disp else 0)]
    rows = []
    run_tasks(client, plan, keys, rows.extend)
    nominal, runs = split_rows(rows, 1)
    objective = evaluate_metric(problem.objective, nominal[0], runs[0], case.data)
    cons = []
    for c in problem.constraints:
        v = evaluate_metric(c.metric, nominal[0], runs[0], case.data)
        cons.append({"text": c.text, "metric": c.metric.label(), "value": v,
                     "bound": c.bound, "satisfied": c.violation(v) == 0.0})
    return {"objective": objective, "constraints": cons,
            "all_satisfied": all(c["satisfied"] for c in cons), "_nominal": nominal[0]}


def _optimize_command(args) -> str:
    parts = ["chute", "optimize", str(args.case)]
    for v in args.vary:
        parts += ["--vary", v]
    parts += ["--minimize", f'"{args.minimize}"']
    for c in args.subject_to or ():
        parts += ["--subject-to", f'"{c}"']
    if args.robust is not None:
        parts += ["--robust", f"{args.robust:g}"]
    if args.dispersions:
        parts += ["--dispersions", str(args.dispersions), "--runs", str(args.runs)]
    parts += ["--seed", str(args.seed), "--popsize", str(args.popsize), "--maxiter",
              str(args.maxiter), "--local-evals", str(args.local_evals), "--out", str(args.out)]
    return " ".join(parts)
