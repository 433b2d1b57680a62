"""The ``chute`` command line.

Each subcommand imports what it needs when it runs, so ``chute simulate`` never loads
rclpy or matplotlib, and the packages keep their one-way imports (chute_env <-
chute_sim <- chute_analysis). Exit status: 0 success, 2 bad input (one line naming the
option or key, the value and the rule), 3 a run that failed (numerical fault, a node
died), 4 a run flown on fallback air for more of the flight than its scenario allows,
130 interrupted.
"""
from __future__ import annotations

import argparse
import gc
import math
import os
import sys
from pathlib import Path

from chute_common.errors import (EXIT_FAILED, EXIT_INPUT, EXIT_INTERRUPTED, EXIT_OK,  # noqa: F401
                                 ConfigError, UserError)


class _Parser(argparse.ArgumentParser):
    """argparse with its errors in one line (exit status 2), as every other input error."""

    def error(self, message):
        self.exit(EXIT_INPUT, f"{self.prog}: {message} (see {self.prog} --help)\n")


def out_folder(path, option: str = "--out") -> Path:
    """``path`` as a folder to create (or replace): refused (UserError) when it is a file,
    or when the nearest existing folder above it is a file or cannot be written."""
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise UserError(f"{option} = {path} is a file (must be a folder)")
    _writable_parent(path, option)
    return path


def out_file(path, option: str = "--out") -> Path:
    """``path`` as a file to write: refused (UserError) when it is a folder, or when the
    nearest existing folder above it is a file or cannot be written."""
    path = Path(path)
    if path.is_dir():
        raise UserError(f"{option} = {path} is a folder (must be a file name)")
    _writable_parent(path, option)
    return path


def _writable_parent(path: Path, option: str) -> None:
    parent = path.absolute().parent
    while not parent.exists():
        parent = parent.parent
    if not parent.is_dir():
        raise UserError(f"{option} = {path}: {parent} is a file, not a folder")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise UserError(f"{option} = {path}: {parent} cannot be written")


def _number(option: str, value: float, *, lo=None, hi=None, gt=None) -> float:
    """A finite number within bounds, or a UserError naming the option."""
    if value is None:
        return value
    rule = None
    if not math.isfinite(value):
        rule = "must be finite"
    elif gt is not None and not value > gt:
        rule = f"must be > {gt:g}"
    elif lo is not None and not lo <= value <= (math.inf if hi is None else hi):
        rule = f"must be >= {lo:g}" if hi is None else f"must be in [{lo:g}, {hi:g}]"
    if rule:
        raise UserError(f"{option} = {value:g} ({rule})")
    return value


def _progress(stream=sys.stderr):
    """A progress line: rewritten in place on a terminal, a line per 10 s otherwise."""
    tty = stream.isatty()
    last = [-10.0]

    def show(t, altitude, extra=""):
        if tty:
            stream.write(f"\r  t = {t:7.2f} s   altitude = {altitude:8.1f} m{extra} ")
        elif t - last[0] >= 10.0:
            stream.write(f"  t = {t:7.2f} s   altitude = {altitude:8.1f} m{extra}\n")
            last[0] = t
        stream.flush()
    return show


def cmd_simulate(args) -> int:
    from chute_analysis.app.runfolder import simulate_to_folder
    _imports_done()
    return simulate_to_folder(args.case, out_folder(args.out), storage=args.storage,
                              bag=not args.no_bag, overwrite=args.overwrite,
                              progress=None if args.quiet else _progress())


def _launch_progress(stream=sys.stderr):
    base = _progress(stream)

    def show(line):
        base(line.get("t", 0.0), line.get("altitude_m", 0.0),
             f"   {line.get('rtf') or 0:6.1f}x real time   air: {line.get('air', '?')}  ")
    return show


def _launch_mode(args) -> str:
    """The mode of ``chute launch``: --rtf without --mode means realtime (said aloud)."""
    if args.mode is None:
        if args.rtf is not None:
            from chute_analysis.app.launch import check_options
            check_options(mode="realtime", rtf=args.rtf)          # a bad value: refused first
            print(f"chute launch: --rtf {args.rtf:g} given: running in --mode realtime "
                  "(lockstep is not paced by a real-time factor)", file=sys.stderr)
            return "realtime"
        return "lockstep"
    return args.mode


def last_line(summary: dict, case, out) -> str:
    """A run's last console line: status, end, air input statistics, why (one line)."""
    from chute_sim.air_input import air_summary_line
    s = summary
    line = f"{s.get('scenario', case)}: {s['status']}"
    if s.get("end_reason"):
        line += f", {s['end_reason']} at t = {s['t_end_s']:.2f} s"
    if s.get("air_input"):
        line += f"; {air_summary_line(s['air_input'])}"
    if s.get("message"):
        line += f" ({s['message']})"
    return f"{line} -> {out}"


def cmd_launch(args) -> int:
    from chute_analysis.app.launch import launch
    mode = _launch_mode(args)
    code = launch(args.case, out_folder(args.out), mode=mode, rtf=args.rtf,
                  domain_id=args.domain_id, env=not args.no_env, analysis=not args.no_analysis,
                  storage=args.storage, discovery=args.discovery_range,
                  overwrite=args.overwrite, progress=None if args.quiet else _launch_progress(),
                  wait_for=args.wait_for, allow_missing=args.allow_missing,
                  wait_timeout_s=args.wait_timeout,
                  view_port=(args.view_port if args.view or args.view_wait is not None
                             else None),
                  view_wait_s=args.view_wait)
    if not args.quiet:
        sys.stderr.write("\n")
    import json
    s = json.loads((Path(args.out) / "summary.json").read_text())
    print(last_line(s, args.case, args.out), file=sys.stderr if code else sys.stdout)
    return code


def cmd_plot(args) -> int:
    """``chute plot RUN --out DIR [--units si|imperial] [--format png|pdf|svg]``."""
    from chute_analysis.presentation.figures import plot_run
    try:
        written = plot_run(args.run, out_folder(args.out), args.units, args.format, args.frame)
    except FileNotFoundError as exc:
        raise UserError(str(exc)) from None
    for path in written:
        print(path)
    return 0


def cmd_report(args) -> int:
    """``chute report RUN [--out DIR] [--units si|imperial] [--format png|pdf|svg]``."""
    from chute_analysis.presentation.report import write_report
    try:
        md, page = write_report(args.run, out_folder(args.out) if args.out else None,
                                args.units, args.format, args.frame)
    except FileNotFoundError as exc:
        raise UserError(str(exc)) from None
    print(md)
    print(page)
    return 0


def cmd_compare(args) -> int:
    """``chute compare RUN RUN [RUN ...] --out DIR``."""
    from chute_analysis.presentation.compare import compare_runs
    try:
        written = compare_runs(args.runs, out_folder(args.out), args.units, args.format,
                               args.frame)
    except (FileNotFoundError, ValueError) as exc:
        raise UserError(str(exc)) from None
    for path in written:
        print(path)
    return 0


def _numbers(option: str, text: str, example: str) -> list:
    """Comma-separated numbers of an option (ints stay ints), or a UserError."""
    out = []
    for v in text.split(","):
        v = v.strip()
        if not v:
            continue
        try:
            out.append(int(v) if v.lstrip("-").isdigit() else float(v))
        except ValueError:
            raise UserError(f"{option} = {v!r} (must be comma-separated numbers, e.g. "
                            f"{example})") from None
        if not math.isfinite(out[-1]):
            raise UserError(f"{option} = {v!r} (must be finite numbers, e.g. {example})")
    if not out:
        raise UserError(f"{option}: give at least one value, e.g. {example}")
    return out


def cmd_linearize(args) -> int:
    """``chute linearize RUN [--every S | --times a,b,c] [--out FILE]``."""
    from chute_analysis.app.runfolder import write_linearization
    from chute_analysis.stability.recorded import linearize_recorded
    run = Path(args.run)
    if not run.exists():
        raise UserError(f"{run}: no such run folder or bag")
    _number("--every", args.every, gt=0.0)
    times = ([float(v) for v in _numbers("--times", args.times, "10,20,30")]
             if args.times else None)
    if times and min(times) < 0.0:
        raise UserError(f"--times = {args.times} (must be >= 0 s)")
    out_file(args.out) if args.out else None
    try:
        scenario, hist, records = linearize_recorded(run, args.every, times, args.perturbation,
                                                     args.reference)
    except ValueError as exc:          # e.g. a model the linearization does not cover
        raise UserError(f"{run}: {exc}") from None
    if not hist.tables:
        raise UserError(f"{run}: none of the requested times is a recorded output time "
                        f"(unavailable: {hist.unavailable_s[:5]} ...)")
    for table in hist.tables:
        print(table.format_table())
        print()
    if hist.unavailable_s:
        print(f"not recorded, not linearized: {_times_line(hist.unavailable_s)}",
              file=sys.stderr)
    out = write_linearization(run, hist, records, Path(args.out) if args.out else None)
    unstable = [(tb.t, m.name) for tb in hist.tables for m in tb.unstable()]
    unsure = [(tb.t, m.name) for tb in hist.tables for m in tb.undetermined()]
    refs = sorted({tb.reference for tb in hist.tables})
    print(f"{len(hist.tables)} linearizations of {scenario.name} ({', '.join(refs)} reference)"
          f" -> {out}; unstable non-structural modes at {len({t for t, _ in unstable})} of them"
          + (f" (e.g. t = {unstable[0][0]:g} s: {unstable[0][1]})" if unstable else "")
          + (f"; stability undetermined at {len({t for t, _ in unsure})} (e.g. t = "
             f"{unsure[0][0]:g} s: {unsure[0][1]})" if unsure else ""))
    return 0


def _times_line(times) -> str:
    """Times in one short phrase: '3 times: 0.1, 0.2, 0.3 s' or '190 times from 0.1 to
    73.3 s (e.g. 0.1, 0.2, 0.3 s)'."""
    times = sorted(times)
    if len(times) <= 5:
        return f"{len(times)} time{'s' if len(times) > 1 else ''}: " \
               f"{', '.join(f'{t:g}' for t in times)} s"
    return (f"{len(times)} times from {times[0]:g} to {times[-1]:g} s (e.g. "
            f"{', '.join(f'{t:g}' for t in times[:3])} s; the recorded states are at "
            "multiples of output.interval_s)")


def cmd_locus(args) -> int:
    """``chute locus CASE --param KEY --values a,b,c [--out DIR]``."""
    import json

    from chute_analysis.presentation.locus import plot_locus
    from chute_analysis.stability.locus import parameter_locus
    values = _numbers("--values", args.values, "15,20.42,30")
    out = out_folder(Path(args.out) if args.out else Path(f"locus_{args.param.replace('.', '_')}"))
    tables = parameter_locus(args.case, args.param, values, perturbation=args.perturbation)
    for tb in tables:
        print(tb.format_table())
        print()
    out.mkdir(parents=True, exist_ok=True)
    (out / "locus.json").write_text(json.dumps({"param": args.param, "values": values,
                                                "tables": [tb.to_dict() for tb in tables]},
                                               indent=1))
    fig = plot_locus(tables, args.param, out / "locus.png")
    unstable = [(tb.parameter[args.param], m.name) for tb in tables for m in tb.unstable()]
    print(f"{len(tables)} values of {args.param}: unstable modes at "
          f"{sorted({v for v, _ in unstable}) or 'none'} -> {out / 'locus.json'}, {fig}")
    return 0


def cmd_montecarlo(args) -> int:
    """``chute montecarlo CASE --dispersions FILE --runs N --seed S --out DIR ...``."""
    from chute_analysis.app.studies import montecarlo_main
    return montecarlo_main(args)


def cmd_sweep(args) -> int:
    """``chute sweep CASE --param KEY=V1,V2,... [--dispersions FILE --runs N] --out DIR``."""
    from chute_analysis.app.studies import sweep_main
    return sweep_main(args)


def cmd_optimize(args) -> int:
    """``chute optimize CASE --vary KEY:LO:HI ... --minimize METRIC ... --out DIR``."""
    from chute_analysis.app.studies import optimize_main
    return optimize_main(args)


def _study_options(p) -> None:
    """Where a study runs: --workers (local cluster) or --scheduler (a running one)."""
    where = p.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, default=None, metavar="K",
                       help="local worker processes (default: one per core)")
    where.add_argument("--scheduler", default=None, metavar="tcp://HOST:PORT",
                       help="run on the workers of this running Dask scheduler instead")
    p.add_argument("--resume", action="store_true",
                   help="complete (or extend) the study already in --out")
    p.add_argument("--quiet", action="store_true", help="no progress line")


def cmd_play(args) -> int:
    from chute_analysis.app.play import main as play_main
    return play_main(args)


def cmd_view(args) -> int:
    """``chute view [BAG]``: the live graph or a bag in Foxglove over WebSocket."""
    from chute_analysis.app.view import main as view_main
    return view_main(args)


def cmd_demo(args) -> int:
    """The main job: the default case through the node graph, then figures and report."""
    import json
    from chute_analysis.app.launch import launch
    root = Path(__file__).resolve().parents[2]
    case = Path(args.case) if args.case else root / "config" / "cases" / "main_pendulum_upwind.yaml"
    out = out_folder(args.out)
    print(f"chute demo: {case.name} through the ROS 2 node graph (lockstep: recorder, "
          f"environment, analysis and dynamics nodes) -> {out}", file=sys.stderr)
    code = launch(case, out, overwrite=True, progress=_launch_progress())
    sys.stderr.write("\n")
    summary = json.loads((out / "summary.json").read_text())
    if code != 0:
        print(f"chute demo: {last_line(summary, case, out)}", file=sys.stderr)
        return code
    from chute_analysis.presentation.report import write_report
    md, html = write_report(out, out / "report")
    figures = sorted(p.name for p in (out / "report").glob("*.png"))
    s = summary
    print(f"{s['scenario']}: water impact at t = {s['water_impact_time_s']:.2f} s, "
          f"descent {s['final_descent_rate_mps']:.2f} m/s, drift {s['drift_m']:.0f} m toward "
          f"{s['drift_bearing_deg'] or 0:.0f} deg, "
          f"{(s.get('linearization') or {}).get('count', 0)} linearizations, "
          f"{s['real_time_factor']:.0f}x real time")
    print(f"bag:     {out / 'bag'}")
    print(f"figures: {out / 'report'} ({', '.join(figures)})")
    print(f"report:  {md}\n         {html}")
    return 0


def cmd_bag_repair(args) -> int:
    from chute_analysis.app.bagrepair import main as repair_main
    if args.out:
        out_folder(args.out)
    return repair_main(args)


def cmd_compile(args) -> int:
    """``chute compile``: every kernel compiled into the on-disk cache now."""
    from chute_analysis.app.warmup import main as compile_main
    return compile_main(quiet=args.quiet)


def cmd_canopy(args) -> int:
    """``chute canopy DESIGN.yaml --out DIR``: shape, member loads and sizing (CANO)."""
    from chute_analysis.app.canopy import canopy_to_folder

    def show(it, mass, h):
        if not args.quiet:
            print(f"  sizing iteration {it}: optimized mass {mass:.2f} kg, strength / "
                  f"required {h[2]:.3f} … {h[1]:.3f}", file=sys.stderr)
    code, doc = canopy_to_folder(args.design, Path(args.out), overwrite=args.overwrite,
                                 progress=show)
    if code:
        print(f"chute canopy: {doc.get('message', 'failed')} -> {args.out}", file=sys.stderr)
        return code
    print(f"{doc['design']}: height {doc['inflated_height_m']:.3f} m, projected radius "
          f"{doc['projected_radius_m']:.3f} m, volume {doc['volume_m3']:.1f} m^3, drag area "
          f"{doc['drag_area_m2']:.1f} m^2; weight {doc['weight_optimized_kg']:.2f} kg optimized, "
          f"{doc['weight_buildable_kg']:.2f} kg buildable (x{doc['weight_ratio']:.3f}); "
          f"{doc['iterations']} sizing iterations, largest residual "
          f"{doc['max_residual_N']:.2e} N -> {args.out}")
    return 0


def cmd_validate(args) -> int:
    """``chute validate --out FILE``: run the report's cases, write the comparison (the
    repository's is docs/validation.md: ``make validate``)."""
    from chute_analysis.validation.against_report import build_document
    out = out_file(args.out)
    text = build_document(progress=lambda name: print(f"running {name} ...", file=sys.stderr),
                          figures=out.parent / "figures")
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(text, encoding="utf-8")
    print(f"wrote {out}", file=sys.stderr)
    return 0


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(
        prog="chute",
        description="Parachute-riser-payload dynamics and stability analysis "
                    "(NASA CR-120326, program CHUTER), batch and as ROS 2 nodes.")
    from chute_sim import __version__
    p.add_argument("--version", action="version", version=f"chute {__version__}")
    sub = p.add_subparsers(dest="command", metavar="COMMAND")

    s = sub.add_parser("simulate", help="run a scenario in batch (no ROS needed)",
                       description="Run a scenario in batch: writes DIR/trajectory.csv, "
                                   "DIR/summary.json and DIR/bag/ (rosbag2, the same "
                                   "topics as a live run).")
    s.add_argument("case", help="scenario YAML, e.g. config/cases/main_pendulum.yaml")
    s.add_argument("--out", required=True, metavar="DIR", help="output folder (created)")
    s.add_argument("--storage", choices=("mcap", "sqlite3"), default="mcap",
                   help="bag storage (default mcap)")
    s.add_argument("--no-bag", action="store_true", help="write no bag, only CSV and JSON")
    s.add_argument("--overwrite", action="store_true", help="replace an existing DIR")
    s.add_argument("--quiet", action="store_true", help="no progress line")
    s.set_defaults(func=cmd_simulate)

    la = sub.add_parser(
        "launch", help="run a scenario through the ROS 2 node graph, recorded to a bag",
        description="Start the recorder, environment, analysis and dynamics nodes as separate "
                    "processes on a fresh ROS_DOMAIN_ID (localhost-only discovery), run the "
                    "scenario and write DIR/bag/, DIR/summary.json and DIR/logs/.")
    la.add_argument("case", help="scenario YAML")
    la.add_argument("--out", required=True, metavar="DIR", help="output folder (created)")
    la.add_argument("--mode", choices=("lockstep", "realtime", "free"), default=None,
                    help="lockstep (default): each step waits for its air data "
                         "(deterministic); realtime: paced to the wall clock; free: as fast "
                         "as possible")
    la.add_argument("--rtf", type=float, default=None, metavar="X",
                    help="real-time factor of --mode realtime, 0.01-1000 (default 1); "
                         "alone it selects --mode realtime")
    la.add_argument("--domain-id", type=int, default=None, metavar="N",
                    help="ROS_DOMAIN_ID to use, 0-232 (default: a free one in 1-100, locked "
                         "for the run)")
    la.add_argument("--discovery-range", default="LOCALHOST",
                    choices=("LOCALHOST", "SUBNET", "SYSTEM_DEFAULT"),
                    help="ROS_AUTOMATIC_DISCOVERY_RANGE (default LOCALHOST: other machines "
                         "cannot see or disturb the run; SUBNET opens it)")
    la.add_argument("--no-env", action="store_true",
                    help="start no environment node (use your own on /chute/env/wind)")
    la.add_argument("--no-analysis", action="store_true", help="start no analysis node")
    la.add_argument("--wait-for", action="append", default=[], metavar="NODE",
                    help="node name the dynamics waits for before starting (repeatable), "
                         "e.g. your own wind source on /chute/env/wind; the launch fails if "
                         "it has not appeared within --wait-timeout")
    la.add_argument("--wait-timeout", type=float, default=30.0, metavar="S",
                    help="how long the dynamics waits for every node (default 30 s)")
    la.add_argument("--allow-missing", action="store_true",
                    help="start the run (with a warning) without a --wait-for node that did "
                         "not appear")
    la.add_argument("--view", action="store_true",
                    help="also serve the run live to Foxglove (chute view) on 127.0.0.1")
    la.add_argument("--view-port", type=int, default=8765, metavar="PORT",
                    help="the view's port (default 8765)")
    la.add_argument("--view-wait", type=float, default=None, metavar="S",
                    help="hold the run's start until a Foxglove client has subscribed to "
                         "the view, at most S s (up to 3600; then the launch fails); implies "
                         "--view. A lockstep run is over in seconds: this lets you connect "
                         "first")
    la.add_argument("--storage", choices=("mcap", "sqlite3"), default="mcap")
    la.add_argument("--overwrite", action="store_true", help="replace an existing DIR")
    la.add_argument("--quiet", action="store_true", help="no progress line")
    la.set_defaults(func=cmd_launch)

    def figure_options(p):
        p.add_argument("--units", choices=("si", "imperial"), default="si",
                       help="imperial: ft, ft/s, lb, slug, to lay a figure beside the report's")
        p.add_argument("--format", choices=("png", "pdf", "svg"), default="png")
        p.add_argument("--frame", choices=("enu", "report"), default="enu",
                       help="enu (default): east, north and up axes, as every topic and file; "
                            "report: the report's downrange X_E (east) and cross-range Y_E "
                            "(= -north)")

    pl = sub.add_parser("plot", help="draw the report's figures of a run (from its bag)",
                        description="Draw theta, alpha, trajectory, tension, cone angle, "
                                    "air-mass, wind-profile, eigenvalue-history, root-locus "
                                    "and overview figures of a run folder or bag.")
    pl.add_argument("run", metavar="RUN_DIR_OR_BAG")
    pl.add_argument("--out", required=True, metavar="DIR")
    figure_options(pl)
    pl.set_defaults(func=cmd_plot)

    rp = sub.add_parser("report", help="write report.md and report.html of a run",
                        description="Scenario, summary, eigenvalue table and figures of a run.")
    rp.add_argument("run", metavar="RUN_DIR_OR_BAG")
    rp.add_argument("--out", default=None, metavar="DIR",
                    help="default: RUN/report (or <bag>_report)")
    figure_options(rp)
    rp.set_defaults(func=cmd_report)

    cp = sub.add_parser("compare", help="overlay two or more runs",
                        description="Overlay theta, alpha, tension and trajectory of runs, "
                                    "with a table of their summary differences.")
    cp.add_argument("runs", nargs="+", metavar="RUN_DIR_OR_BAG")
    cp.add_argument("--out", required=True, metavar="DIR")
    figure_options(cp)
    cp.set_defaults(func=cmd_compare)

    li = sub.add_parser(
        "linearize", help="frozen-point linearization of a recorded run",
        description="Linearize the model at states of a recorded run (folder or bag): the "
                    "eigenvalues and named modes at each time, as the report's Figure A3 "
                    "with periods and damping. Writes linearization.json and adds the "
                    "'linearization' list to summary.json.")
    li.add_argument("run", metavar="RUN_DIR_OR_BAG")
    when = li.add_mutually_exclusive_group()
    when.add_argument("--every", type=float, default=None, metavar="S",
                      help="every S seconds of sim time (default: the scenario's schedule)")
    when.add_argument("--times", default=None, metavar="a,b,c", help="at these times, s")
    li.add_argument("--perturbation", choices=("scaled", "report"), default=None,
                    help="scaled: steps relative to characteristic scales; report: 1 %% of "
                         "each value (0.01 where zero), as DERIVE")
    li.add_argument("--reference", choices=("ripple-filtered", "instantaneous"),
                    default="ripple-filtered",
                    help="ripple-filtered (default): about the state with the fast riser "
                         "pair's ripple removed over +-1 ripple period, the instantaneous "
                         "sigma beside it; instantaneous: about the recorded state, as DERIVE")
    li.add_argument("--out", default=None, metavar="FILE",
                    help="JSON to write (the run folder is left as it is); default: "
                         "RUN/linearization.json, and the digest in RUN/summary.json")
    li.set_defaults(func=cmd_linearize)

    lo = sub.add_parser(
        "locus", help="root locus at steady descent versus one scenario parameter",
        description="Linearize at steady vertical descent for each value of a dotted "
                    "scenario key (e.g. riser.length_m, payload.cm_to_cp_m, parachute.count, "
                    "parachute.aero.moment.polynomial.1) and draw the root locus.")
    lo.add_argument("case", help="scenario YAML")
    lo.add_argument("--param", required=True, metavar="KEY")
    lo.add_argument("--values", required=True, metavar="a,b,c")
    lo.add_argument("--perturbation", choices=("scaled", "report"), default="scaled")
    lo.add_argument("--out", default=None, metavar="DIR", help="default locus_<KEY>")
    lo.set_defaults(func=cmd_locus)

    pb = sub.add_parser(
        "play", help="publish a recorded bag into a live graph with its /clock",
        description="Publish every message of a bag (the recorded bytes) at its log time "
                    "scaled by --rate, with the bag's /clock, as ros2 bag play does: "
                    "--loop, --start-offset, --start-paused; the space key or the services "
                    "~/pause, ~/resume, ~/toggle_paused pause and resume. Uses the current "
                    "ROS_DOMAIN_ID and discovery settings.")
    pb.add_argument("bag", metavar="BAG_OR_RUN_DIR")
    pb.add_argument("--rate", type=float, default=1.0, help="playback speed factor")
    pb.add_argument("--loop", action="store_true", help="start over at the end")
    pb.add_argument("--start-offset", type=float, default=0.0, metavar="S",
                    help="skip the first S seconds of the bag")
    pb.add_argument("--start-paused", action="store_true")
    pb.add_argument("--delay", type=float, default=2.0, metavar="S",
                    help="wait up to S wall seconds for a subscriber on every topic")
    pb.add_argument("--topics", nargs="+", default=None, help="only these topics (and /clock)")
    pb.set_defaults(func=cmd_play)

    vw = sub.add_parser(
        "view", help="show the running graph or a bag live in Foxglove (WebSocket)",
        description="Serve a Foxglove WebSocket (foxglove-sdk) on --host:--port: the bodies' "
                    "frames (/tf), a 3-D scene (/chute/scene: canopy, lines, riser, payload, "
                    "trail, wind arrow) and every topic as plottable messages. Without BAG it "
                    "follows the running graph (the current ROS_DOMAIN_ID) until Ctrl-C; with "
                    "BAG it plays the bag at --rate. In Foxglove: Open connection -> Foxglove "
                    "WebSocket -> ws://HOST:PORT.")
    vw.add_argument("bag", metavar="BAG_OR_RUN_DIR", nargs="?", default=None,
                    help="play this bag instead of following the graph")
    vw.add_argument("--host", default="127.0.0.1",
                    help="address to serve on (default 127.0.0.1: this machine only)")
    vw.add_argument("--port", type=int, default=8765, help="port (default 8765; 0: any free)")
    vw.add_argument("--rate", type=float, default=1.0,
                    help="bag playback speed factor (0: as fast as possible)")
    vw.add_argument("--loop", action="store_true", help="play the bag over and over")
    vw.add_argument("--hold", action="store_true",
                    help="keep serving after the bag has played, until Ctrl-C")
    vw.add_argument("--ready-file", default=None, metavar="FILE",
                    help="write the port here once serving (following a graph: once "
                         "subscribed to every topic of the contract), for scripts and the "
                         "launcher")
    vw.add_argument("--client-file", default=None, metavar="FILE",
                    help="write the topic here when a client first subscribes to a channel "
                         "(for scripts and chute launch --view-wait)")
    vw.set_defaults(func=cmd_view)

    dm = sub.add_parser(
        "demo", help="the main job: default case through the node graph, figures and report",
        description="Run main_pendulum_upwind (wind, gusts, analysis every second) through "
                    "the ROS 2 node graph with progress shown, then write the figures and "
                    "the report, and print where they are.")
    dm.add_argument("--out", default="runs/demo", metavar="DIR", help="default runs/demo")
    dm.add_argument("--case", default=None, help="another scenario YAML")
    dm.set_defaults(func=cmd_demo)

    br = sub.add_parser(
        "bag-repair", help="recover a bag whose recorder was killed (SIGKILL, power loss)",
        description="Read what a killed recorder left (MCAP records without their summary "
                    "or index; a sqlite3 database without metadata.yaml), and write a "
                    "complete bag with its metadata.yaml. In place unless --out is given "
                    "(the damaged files are then kept in BAG.damaged/). Exit 0 when the "
                    "bag is intact or repaired, 3 when nothing can be recovered.")
    br.add_argument("bag", metavar="BAG", help="bag folder, or a run folder holding bag/")
    br.add_argument("--out", default=None, metavar="DIR",
                    help="write the repaired bag here and leave the original alone")
    br.set_defaults(func=cmd_bag_repair)

    mc = sub.add_parser(
        "montecarlo", help="Monte Carlo dispersions: landing footprint, impact statistics",
        description="Run N dispersed descents of a case on Dask workers (an embedded local "
                    "cluster, or --scheduler): DIR/runs.parquet and runs.csv (one row per "
                    "run), stats.json (quantiles with confidence bounds, landing ellipses), "
                    "footprint.geojson and report/. See docs/montecarlo.md.")
    mc.add_argument("case", help="scenario YAML, e.g. config/cases/main_vertical_wind.yaml")
    mc.add_argument("--dispersions", required=True, metavar="FILE",
                    help="dispersion YAML, e.g. config/dispersions/srb_main.yaml")
    mc.add_argument("--runs", type=int, required=True, metavar="N")
    mc.add_argument("--seed", type=int, default=0, metavar="S",
                    help="master seed (run r draws from SeedSequence(S) child r; default 0)")
    mc.add_argument("--out", default=None, metavar="DIR",
                    help="output folder (created; default montecarlo_<CASE name>)")
    mc.add_argument("--origin", default=None, metavar="LAT,LON",
                    help="geodetic position of the map origin for footprint.geojson "
                         "(default: the case's site)")
    mc.add_argument("--bags", default=None, metavar="worst:K:METRIC",
                    help="re-run the K runs with the largest METRIC with their bags into "
                         "DIR/worst/")
    _study_options(mc)
    mc.set_defaults(func=cmd_montecarlo)

    sw = sub.add_parser(
        "sweep", help="a grid over one to three scenario parameters",
        description="At every point of a full grid over one to three scenario keys: the "
                    "nominal run linearized along the descent, the modes at steady descent "
                    "(as chute locus), and with --dispersions a Monte Carlo of N runs with "
                    "the same seeds at every point. Writes DIR/sweep.csv (one row per "
                    "point), DIR/modes.json and DIR/report/. See docs/studies.md.")
    sw.add_argument("case", help="scenario YAML")
    sw.add_argument("--param", action="append", required=True, metavar="KEY=V1,V2,...",
                    help="a swept key and its values (repeat for 2 or 3 keys); "
                         "parachute.nominal_diameter_m scales area, masses and lines")
    sw.add_argument("--dispersions", default=None, metavar="FILE")
    sw.add_argument("--runs", type=int, default=None, metavar="N",
                    help="dispersed runs at each point (with --dispersions)")
    sw.add_argument("--seed", type=int, default=0, metavar="S", help="master seed (default 0)")
    sw.add_argument("--out", required=True, metavar="DIR")
    _study_options(sw)
    sw.set_defaults(func=cmd_sweep)

    op = sub.add_parser(
        "optimize", help="optimize a design: differential evolution on the Dask workers",
        description="Minimize a metric over scenario parameters subject to constraints, "
                    "optionally robust over dispersed runs: scipy's differential evolution "
                    "(each generation a batch on the workers), then COBYLA. Writes "
                    "DIR/evaluations.csv (every evaluation), DIR/result.json, "
                    "DIR/optimum.yaml (runs with chute simulate), a verification run and "
                    "DIR/report/. See docs/studies.md.")
    op.add_argument("case", help="scenario YAML")
    op.add_argument("--vary", action="append", required=True, metavar="KEY:LO:HI",
                    help="a design parameter and its bounds (repeatable)")
    op.add_argument("--minimize", required=True, metavar="METRIC",
                    help="e.g. impact_speed_mps, q0.99(impact_speed_mps), system_mass_kg, "
                         "parachute.nominal_area_m2, abs(final_descent_rate_mps - 24)")
    op.add_argument("--subject-to", action="append", default=[], metavar="METRIC<=X",
                    help='a constraint, e.g. "impact_tilt_deg<=10" (repeatable)')
    op.add_argument("--robust", type=float, default=None, metavar="Q",
                    help="bare run metrics mean their Q-quantile over the dispersed runs "
                         "((1-Q) for >= constraints)")
    op.add_argument("--dispersions", default=None, metavar="FILE")
    op.add_argument("--runs", type=int, default=None, metavar="N",
                    help="dispersed runs per design (with --dispersions)")
    op.add_argument("--seed", type=int, default=0, metavar="S",
                    help="seed of the optimizer and master seed of the runs (default 0)")
    op.add_argument("--popsize", type=int, default=8, metavar="K",
                    help="differential evolution: K x parameters candidates (default 8)")
    op.add_argument("--maxiter", type=int, default=10, metavar="G",
                    help="differential evolution generations (default 10)")
    op.add_argument("--local-evals", type=int, default=20, metavar="E",
                    help="COBYLA evaluations after it (default 20)")
    op.add_argument("--out", required=True, metavar="DIR")
    _study_options(op)
    op.set_defaults(func=cmd_optimize)

    co = sub.add_parser(
        "compile", help="compile the physics into the on-disk cache now (make venv runs it)",
        description="Run every compiled path once (each case for a second, every "
                    "integrator, both elastic models, the node's stepping, the "
                    "linearization, the canopy solver) so that no later command compiles. "
                    "The cache is keyed by the sources (chute_common/jit.py).")
    co.add_argument("--quiet", action="store_true", help="no line per path")
    co.set_defaults(func=cmd_compile)

    ca = sub.add_parser(
        "canopy", help="canopy shape, member loads and minimum-weight sizing (program CANO)",
        description="Solve the elastic canopy's equilibrium under each loading condition of "
                    "a design file, size every member to 0-5 % above its largest load times "
                    "the design factor, choose the lightest materials, and write "
                    "DIR/canopy.json, DIR/geometry.yaml (for parachute.geometry.from_canopy), "
                    "DIR/profile.csv and figures. Exit 2: a bad design; 3: no equilibrium "
                    "or sizing found.")
    ca.add_argument("design", metavar="DESIGN.yaml", help="e.g. config/canopy/srb_main_130ft.yaml")
    ca.add_argument("--out", required=True, metavar="DIR", help="output folder (created)")
    ca.add_argument("--overwrite", action="store_true", help="replace an existing DIR")
    ca.add_argument("--quiet", action="store_true", help="no progress lines")
    ca.set_defaults(func=cmd_canopy)

    v = sub.add_parser("validate", help="run the report's cases and write the comparison",
                       description="Run the Table 2 cases and compare with the report; "
                                   "the repository's copy is docs/validation.md (make "
                                   "validate writes it).")
    v.add_argument("--out", required=True, metavar="FILE",
                   help="Markdown file to write, e.g. docs/validation.md")
    v.set_defaults(func=cmd_validate)
    return p


def main(argv=None) -> int:
    """The ``chute`` command: parse ``argv`` (the process's arguments without), run the
    subcommand, return its exit code."""
    global _PROCESS
    _PROCESS = argv is None
    if _PROCESS and len(sys.argv) > 1 and sys.argv[1] in _SHORT_COMMANDS:
        gc.disable()            # until the command's imports are done (_imports_done)
    try:
        return _main(argv)
    finally:
        if _PROCESS:
            # The process ends with this command. Python's shutdown runs the cyclic
            # garbage collector over every object numba, llvmlite and numpy created,
            # 0.4 s of a 2-s `chute simulate` here; frozen objects are left to the
            # operating system. Every file the command wrote is closed by now.
            gc.freeze()


_PROCESS = False        # main() runs as the process's command (not called by a test)
_SHORT_COMMANDS = {"simulate"}      # commands that call _imports_done()


def _imports_done() -> None:
    """A command's libraries are imported: hand their objects (hundreds of thousands,
    numba's and llvmlite's) to the garbage collector's permanent generation, so its full
    collections during the command skip them (0.1-0.2 s of `chute simulate` here), and
    switch it back on. Only when the command is the process (not in tests)."""
    if _PROCESS:
        gc.freeze()
        gc.enable()


def _main(argv) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return EXIT_INPUT
    code = _run(args)
    if _PROCESS and args.command == "launch":
        # the graph is down, its folder committed and the launcher's threads daemons:
        # end without the interpreter's teardown (~0.2 s after the scenario check's
        # numba, measured), which a launch's caller would wait for
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(code)
    return code


def _run(args) -> int:
    """The subcommand's handler; its errors as one line and an exit status."""
    try:
        return int(args.func(args) or 0)
    except (ConfigError, UserError) as exc:
        print(f"chute {args.command}: {exc}", file=sys.stderr)
        return EXIT_INPUT
    except OSError as exc:           # a file that cannot be read or written: one line
        where = f" {exc.filename}" if exc.filename else ""
        print(f"chute {args.command}: cannot use{where}: {exc.strerror or exc}", file=sys.stderr)
        return EXIT_FAILED
    except KeyboardInterrupt:
        print(f"\nchute {args.command}: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
