"""summary.json: every key a run's summary may hold, and the run's part of it.

:data:`SUMMARY` is the one table of summary keys: name, unit, body, frame, origin and
meaning, and which command writes it. :func:`summarize` computes a run's own keys (the
batch run and the dynamics node call it alike), :func:`chute_sim.outputs.write_summary`
writes every summary in the table's order, and docs/outputs.md is generated from the
table (``python -m chute_sim.outputs > docs/outputs.md``), so the document, the writer
and the runs cannot disagree (tests/test_docs.py checks what runs write against it).

Frames: ``map`` is ENU (x east, y north, z up, z = 0 at sea level, REP-103); bearings
are clockwise from north, toward where the quantity points.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from chute_sim.dynamics import RIGID
from chute_sim.frames import cone_angle, e_to_map, euler_series

__all__ = ["Key", "SUMMARY", "summarize", "linearization_digest", "ordered", "undocumented"]


@dataclass(frozen=True)
class Key:
    """One summary key: ``name`` is a dotted path into summary.json (``*`` stands for
    any name: a topic, a node, an angle)."""

    name: str
    unit: str            # SI unit, "1" for a dimensionless number, "" for text and flags
    body: str            # what it describes
    frame: str           # frame of a vector, "" for a scalar
    origin: str          # where a position is measured from, "" otherwise
    meaning: str
    written_by: str      # the command(s) that write it


_RUN = "simulate, launch"
_LAUNCH = "launch"
_LIN = "launch, linearize"
_ENU = "map ENU"
_CM = "payload CM"

SUMMARY = (
    Key("status", "", "run", "", "", "complete, degraded (flew to its end on fallback air "
        "for more than air_input.max_fallback_pct of the flight), interrupted or failed", "all"),
    Key("message", "", "run", "", "", "why the run is not complete, or what it lacks (one "
        "line); absent when there is nothing to say", "all"),
    Key("scenario", "", "run", "", "", "scenario name", _RUN),
    Key("source", "", "run", "", "", "scenario file, as given on the command line", _RUN),
    Key("end_reason", "", "run", "", "", "water_impact or ground_impact (the site's "
        "surface) or t_max", _RUN),
    Key("t_end_s", "s", "run", "", "start of the run", "simulation time at the end", _RUN),
    Key("water_impact_time_s", "s", "payload", "", "start of the run",
        "when the payload's lower axis end reached the site's surface (water, or ground "
        "for a ground site) at site.ground_elevation_m; null without impact", _RUN),
    Key("impact_velocity_mps", "m/s", _CM, _ENU, "",
        "velocity (east, north, up) at water impact; null without impact", _RUN),
    Key("impact_position_m", "m", _CM, _ENU, "map origin; z = altitude above sea level",
        "position (east, north, up) at the end of the run; at water impact z is the CM's "
        "height above the water (the lower end touches it)", _RUN),
    Key("drift_m", "m", _CM, _ENU, "the CM's start position",
        "horizontal distance from the start to the end of the run (the landing point "
        "at water impact)", _RUN),
    Key("drift_bearing_deg", "deg", _CM, _ENU, "the CM's start position",
        "direction of that drift, clockwise from true north (90 = east); null if it is 0",
        _RUN),
    Key("impact_latitude_deg", "deg", _CM, "WGS 84", "",
        "latitude of the CM's point at the end of the run (the landing point at impact), "
        "through the site's chart (chute_env/site.py)", _RUN),
    Key("impact_longitude_deg", "deg", _CM, "WGS 84", "", "its longitude, east positive", _RUN),
    Key("site.*", "", "site", "", "", "the site of the run (scenario key site): "
        "latitude_deg, longitude_deg (WGS 84, the map origin at mean sea level), "
        "ground_elevation_m (the surface, above mean sea level), heading_of_x_deg (map +x, "
        "clockwise from true north), geoid_height_m (mean sea level above the ellipsoid), "
        "surface (water or ground)", _RUN),
    Key("sensors.*", "", "sensors", "", "", "the sensors of the run (scenario key sensors, "
        "docs/sensors.md): seed (of their errors), and for each that is on (imu, "
        "barometer, gnss) its grade and rate_hz (Hz)", _RUN),
    Key("impact_payload_tilt_deg", "deg", "payload axis", "vertical", "",
        "angle between the payload's axis and the vertical at the end of the run", _RUN),
    Key("max_abs_theta1_deg", "deg", "parachute", "the report's E (Euler angles)", "",
        "largest |theta1|, the report's pitch Euler angle of the parachute", _RUN),
    Key("max_abs_theta3_deg", "deg", "payload", "the report's E (Euler angles)", "",
        "largest |theta3|, the report's pitch Euler angle of the payload", _RUN),
    Key("theta1_overshoot_pct", "%", "parachute", "the report's E (Euler angles)", "",
        "largest swing past zero opposite to the initial theta1, % of the initial "
        "value; null when it starts at 0", _RUN),
    Key("theta3_overshoot_pct", "%", "payload", "the report's E (Euler angles)", "",
        "the same for theta3", _RUN),
    Key("max_riser_tension_N", "N", "riser", "", "", "largest tension, sampled at every "
        "integration step's start", _RUN),
    Key("min_riser_tension_N", "N", "riser", "", "", "smallest tension (negative: the "
        "rigid constraint pushed)", _RUN),
    Key("final_descent_rate_mps", "m/s", _CM, _ENU, "",
        "mean downward speed over the last 10 s (positive down)", _RUN),
    Key("riser_length_error_max_m", "m", "riser", "", "",
        "largest |riser length - rest length| at output times; rigid model only, else null",
        _RUN),
    Key("riser_projection_max_m", "m", "riser", "", "",
        "largest correction the constraint projection made; rigid model only, else null",
        _RUN),
    Key("elastic_model", "", "riser", "", "", "dynamic or chuter; null for the rigid riser",
        _RUN),
    Key("riser_stretch_max_m", "m", "riser", "", "", "largest |r_A - r_O| - L_R0 (0 for "
        "the rigid riser)", _RUN),
    Key("line_stretch_max_m", "m", "suspension lines", "", "", "largest Ls - Ls0", _RUN),
    Key("slack_events", "1", "riser", "", "", "how often the tension fell to zero or below",
        _RUN),
    Key("max_snatch_tension_N", "N", "riser", "", "", "largest tension peak after a slack "
        "interval, or the largest tension if there was none", _RUN),
    Key("wall_time_s", "s", "run", "", "", "wall time of the integration loop", _RUN),
    Key("real_time_factor", "1", "run", "", "", "simulated seconds per wall second of "
        "the loop", _RUN),
    Key("rhs_evaluations", "1", "run", "", "", "right-hand-side evaluations", _RUN),
    Key("steps", "1", "run", "", "", "integration steps", _RUN),
    Key("integrator", "", "run", "", "", "rk4, precor or a scipy method", _RUN),
    Key("stages", "", "recovery sequence", "", "", "one record per stage started, in "
        "order (a scenario with a sequence only; docs/model.md §13.5)", _RUN),
    *(Key(f"stages.*.{name}", unit, "recovery sequence", frame, origin, meaning, _RUN)
      for name, unit, frame, origin, meaning in (
          ("name", "", "", "", "the stage's name"),
          ("action", "", "", "", "deploy, disreef or release"),
          ("parachute", "", "", "", "the sequence parachute it acts on"),
          ("trigger", "", "", "", "what started it, in words"),
          ("start_time_s", "s", "", "start of the run", "when the stage started"),
          ("start_altitude_m", "m", "", "sea level", "the payload CM's altitude then"),
          ("start_speed_mps", "m/s", "", "", "the payload's airspeed then"),
          ("start_dynamic_pressure_Pa", "Pa", "", "", "the payload's dynamic pressure then"),
          ("line_stretch_time_s", "s", "", "start of the run",
           "when the lines of a pay-out came taut; null without a pay-out"),
          ("drag_area_m2", "m²", "", "", "the drag area the stage reaches (eta CT(0) S1 "
           "of the cluster); null for a release"),
          ("fill_time_s", "s", "", "", "t_f = n D0 / V at the inflation's start"),
          ("inflation_start_s", "s", "", "start of the run", "when the drag area began "
           "to grow"),
          ("inflated_time_s", "s", "", "start of the run", "when it reached the stage's "
           "value; null if the run ended before"),
          ("snatch_force_N", "N", "", "", "riser tension peak after line stretch; null "
           "without a pay-out"),
          ("snatch_time_s", "s", "", "start of the run", "its time"),
          ("opening_peak_force_N", "N", "", "", "largest riser tension of the stage after "
           "the snatch pulse"),
          ("opening_peak_time_s", "s", "", "start of the run", "its time"),
          ("max_tension_N", "N", "", "", "largest riser tension of the stage"),
          ("max_tension_time_s", "s", "", "start of the run", "its time"),
          ("start_state", "", "", "", "the 26 states by name at the stage's start (SI, "
           "the report's E frame)"),
          ("events", "", "", "", "the stage's events (as the top-level events)"))),
    Key("events", "", "recovery sequence", "", "", "every stage event in order: stage_start, "
        "line_stretch, inflated (each with t, the payload's altitude, airspeed, dynamic "
        "pressure and the state) and command (accepted or refused, with the reason); "
        "also on /chute/events", _RUN),
    Key("mode", "", "run", "", "", "lockstep, realtime or free", _LAUNCH),
    Key("air_input", "", "air data", "", "", "what the dynamics did with the wind messages "
        "(docs/interfaces.md, the wind contract)", _LAUNCH),
    Key("air_input.accepted", "1", "air data", "", "", "messages accepted", _LAUNCH),
    Key("air_input.refused", "1", "air data", "", "", "messages refused, all reasons", _LAUNCH),
    Key("air_input.non_finite", "1", "air data", "", "", "refused: a NaN or inf velocity",
        _LAUNCH),
    Key("air_input.too_fast", "1", "air data", "", "",
        "refused: faster than air_input.max_speed_mps", _LAUNCH),
    Key("air_input.wrong_frame", "1", "air data", "", "",
        "refused: frame_id other than air_input.frame_id", _LAUNCH),
    Key("air_input.future", "1", "air data", "", "",
        "refused: stamped more than air_input.future_tolerance_s ahead", _LAUNCH),
    Key("air_input.late", "1", "air data", "", "",
        "ignored: older than the air already held", _LAUNCH),
    Key("air_input.fallback_steps", "1", "air data", "", "",
        "air samples flown on the fallback", _LAUNCH),
    Key("air_input.air_samples", "1", "air data", "", "", "air samples of the run", _LAUNCH),
    Key("air_input.fallback_share_pct", "%", "air data", "", "",
        "fallback_steps, % of air_samples", _LAUNCH),
    Key("air_input.max_fallback_pct", "%", "air data", "", "",
        "the scenario's limit; above it the run is degraded", _LAUNCH),
    Key("air_input.fallback", "", "air data", "", "", "last_good, calm or model", _LAUNCH),
    Key("air_input.source", "", "air data", "", "",
        "environment (chute's environment node) or wind node NAME", _LAUNCH),
    Key("air_input.refusals.*", "", "air data", "", "",
        "the last refusal of each reason: what was received and what was expected", _LAUNCH),
    Key("air_wait_s", "s", "run", "", "", "wall time the dynamics waited for air data",
        _LAUNCH),
    Key("published.*", "1", "dynamics", "", "", "messages the dynamics published, per topic",
        _LAUNCH),
    Key("run_started", "", "dynamics", "", "", "the run left its start-up wait", _LAUNCH),
    Key("air_changes_missing", "1", "dynamics", "", "",
        "model.consistency with relative_added_mass flown on another wind source: air "
        "samples without the air's own change, so without the gusts' added-mass impulse "
        "(only when not 0)", _LAUNCH),
    Key("timing_monotonic_s.*", "s", "dynamics", "", "CLOCK_MONOTONIC",
        "when the dynamics node was built, started and ended its run and had its messages "
        "acknowledged (chute launch turns them into launch_timing_s)",
        "the dynamics node alone (summary_path)"),
    Key("launch", "", "launch", "", "", "the options the graph was launched with", _LAUNCH),
    Key("launch.mode", "", "launch", "", "", "lockstep, realtime or free", _LAUNCH),
    Key("launch.real_time_factor", "1", "launch", "", "",
        "realtime: simulated seconds per wall second; null otherwise", _LAUNCH),
    Key("launch.environment", "", "launch", "", "",
        "true when chute's environment node served the air", _LAUNCH),
    Key("launch.analysis", "", "launch", "", "", "true when the analysis node ran", _LAUNCH),
    Key("launch.wait_for", "", "launch", "", "", "nodes the run waited for (--wait-for)",
        _LAUNCH),
    Key("launch.allow_missing", "", "launch", "", "",
        "--allow-missing: the run would start without them", _LAUNCH),
    Key("launch.storage", "", "launch", "", "", "bag storage, mcap or sqlite3", _LAUNCH),
    Key("launch.discovery_range", "", "launch", "", "", "ROS_AUTOMATIC_DISCOVERY_RANGE",
        _LAUNCH),
    Key("launch.view_port", "1", "launch", "", "", "--view: the live view's port on "
        "127.0.0.1 (chute view); null without a view", _LAUNCH),
    Key("launch.view_wait_s", "s", "launch", "", "", "--view-wait: how long the launch "
        "would hold the nodes for a Foxglove client; null without", _LAUNCH),
    Key("ros_domain_id", "1", "launch", "", "", "the ROS_DOMAIN_ID the graph ran on", _LAUNCH),
    Key("launch_wall_time_s", "s", "launch", "", "", "wall time of the whole launch", _LAUNCH),
    Key("launch_timing_s.*", "s", "launch", "", "the launcher's start",
        "wall time at which each stage ended: scenario_checked, forkserver_ready, view_ready "
        "and view_client (with --view, --view-wait), nodes_started, dynamics_built, "
        "run_started, run_ended, dynamics_exited, environment_analysis_stopped, "
        "recorder_stopped",
        _LAUNCH),
    Key("node_exit_codes.*", "1", "launch", "", "", "exit status of each node "
        "(negative: killed by that signal)", _LAUNCH),
    Key("nodes_died_during_run.*", "1", "launch", "", "",
        "nodes that ended before the run did, and their exit status", _LAUNCH),
    Key("bag_messages.*", "1", "launch", "", "", "messages the recorder wrote, per topic",
        _LAUNCH),
    Key("feed_problem", "", "launch", "", "", "what was wrong with the dynamics' or the "
        "environment's feed file (a torn last record, a file that is no feed); the file is "
        "kept in logs/", _LAUNCH),
    Key("linearization", "", "analysis", "", "", "digest of linearization.json (the "
        "eigenvalues and modes at each analysis time are there, not here)", _LIN),
    Key("linearization.file", "", "analysis", "", "", "linearization.json", _LIN),
    Key("linearization.count", "1", "analysis", "", "", "linearizations", _LIN),
    Key("linearization.first_s", "s", "analysis", "", "start of the run",
        "first analysis time", _LIN),
    Key("linearization.last_s", "s", "analysis", "", "start of the run",
        "last analysis time", _LIN),
    Key("linearization.unstable_count", "1", "analysis", "", "",
        "analysis times with an unstable non-structural mode", _LIN),
    Key("linearization.first_unstable_s", "s", "analysis", "", "start of the run",
        "the first of them; null if none", _LIN),
    Key("linearization.least_damped", "", "analysis", "", "",
        "the non-structural mode of largest real part over all times", _LIN),
    Key("linearization.least_damped.t_s", "s", "analysis", "", "start of the run",
        "its analysis time", _LIN),
    Key("linearization.least_damped.mode", "", "analysis", "", "", "its name", _LIN),
    Key("linearization.least_damped.sigma_1_s", "1/s", "analysis", "", "",
        "its real part (> 0: growing)", _LIN),
    Key("linearization.least_damped.omega_rad_s", "rad/s", "analysis", "", "",
        "its imaginary part", _LIN),
    Key("linearization_missing", "", "analysis", "", "",
        "why there are no linearization results", _LAUNCH),
    Key("limit_cycle.*", "", "run", "", "", "sustained oscillation check of each angle: "
        "verdict, window_s, oscillations (chute linearize RUN)", "linearize"),
)
"""Every key a summary.json may hold, in the order it is written."""

_NAMES = [k.name for k in SUMMARY]


def _deg(v):
    return math.degrees(v)


def summarize(scenario, sim, records, wall_time_s: float) -> dict:
    """The run's keys of summary.json (see :data:`SUMMARY`; SI, map ENU for vectors).

    Riser keys (see :class:`chute_sim.simulate.RiserLoads`; sampled at every step's
    start): ``riser_stretch_max_m`` and ``line_stretch_max_m``, the largest |r_A - r_O| -
    L_R0 and Ls - Ls0 (0 for the rigid riser); ``slack_events``, how often the tension
    fell to zero or below (the dynamic riser going slack; for the rigid and quasi-static
    risers a compressive constraint force); ``max_snatch_tension_N``, the largest
    tension peak after a slack interval, or the largest tension if there was none (so
    the rigid riser reports 0, 0, 0 and its largest tension unless its constraint went
    compressive). ``riser_length_error_max_m`` and ``riser_projection_max_m`` describe
    the rigid constraint and are null for the elastic models.
    """
    X = np.array(records.x)
    t = np.array(records.t)
    th1, th3 = np.degrees(euler_series(X[:, 3:7])[:, 1]), np.degrees(euler_series(X[:, 16:20])[:, 1])

    def overshoot(series, initial_rad):
        init = _deg(initial_rad)
        if abs(init) < 1e-9:
            return None
        opposite = -np.sign(init) * series
        return float(max(0.0, opposite.max()) / abs(init) * 100.0)

    ic = scenario.initial
    final = X[-1]
    v3_enu = e_to_map(final[20:23])
    start_enu, end_enu = e_to_map(X[0][13:16]), e_to_map(final[13:16])
    site = scenario.site
    de, dn = (float(v) for v in site.east_north(end_enu[0] - start_enu[0],
                                                 end_enu[1] - start_enu[1]))
    drift = math.hypot(de, dn)
    lat, lon, _ = site.geodetic(end_enu[0], end_enu[1], end_enu[2])
    last = t >= t[-1] - 10.0
    descent = float(np.mean(X[last, 22]))            # E z-velocity: + down
    l2 = scenario.model.riser_length_m
    rigid = sim.model.kind == RIGID
    loads = sim.loads
    return {
        "scenario": scenario.name,
        "source": scenario.source,
        "end_reason": sim.end_reason,
        "t_end_s": float(sim.t),
        "water_impact_time_s": None if sim.impact_time is None else float(sim.impact_time),
        "impact_velocity_mps": [float(v) for v in v3_enu] if sim.impact_time is not None else None,
        "impact_position_m": [float(v) for v in end_enu],
        "drift_m": float(drift),
        "drift_bearing_deg": float(math.degrees(math.atan2(de, dn)) % 360.0) if drift > 0 else None,
        "impact_latitude_deg": float(lat),
        "impact_longitude_deg": float(lon),
        "site": site.resolved(),
        "sensors": ({"seed": scenario.sensors.seed, **{
            name: {"grade": spec.grade, "rate_hz": spec.rate_hz}
            for name, spec in scenario.sensors.enabled}} if scenario.sensors else None),
        "impact_payload_tilt_deg": float(_deg(cone_angle(final[16:20]))),
        "max_abs_theta1_deg": float(np.max(np.abs(th1))),
        "max_abs_theta3_deg": float(np.max(np.abs(th3))),
        "theta1_overshoot_pct": overshoot(th1, ic.parachute_euler_rad[1]),
        "theta3_overshoot_pct": overshoot(th3, ic.payload_euler_rad[1]),
        "max_riser_tension_N": float(sim.max_tension),
        "min_riser_tension_N": float(sim.min_tension),
        "final_descent_rate_mps": descent,
        "riser_length_error_max_m": (float(np.max(np.abs(np.array(records.riser_length) - l2)))
                                     if rigid else None),
        "riser_projection_max_m": float(sim.max_projection_m) if rigid else None,
        "elastic_model": None if rigid else sim.model.kind,
        "riser_stretch_max_m": float(loads.riser_stretch_max_m),
        "line_stretch_max_m": float(loads.line_stretch_max_m),
        "slack_events": int(loads.slack_events),
        "max_snatch_tension_N": float(loads.max_snatch_N(sim.max_tension)),
        "wall_time_s": float(wall_time_s),
        "real_time_factor": float(sim.t / wall_time_s) if wall_time_s > 0 else None,
        "rhs_evaluations": int(sim.rhs_evaluations),
        "steps": int(sim.steps),
        "integrator": sim.integrator.name,
        **_stage_summary(sim),
    }


def _stage_summary(sim) -> dict:
    """``stages`` and ``events`` of a run with a recovery sequence (docs/model.md §13.5)."""
    staging = getattr(sim, "staging", None)
    if staging is None:
        return {}
    staging.finish(sim)
    return {"stages": staging.summary(), "events": staging.events}


def linearization_digest(entries, file: str = "linearization.json") -> dict:
    """The ``linearization`` digest of summary.json from linearization.json's entries
    (``{"t", "eigenvalues", "modes"}`` each)."""
    times = [float(e["t"]) for e in entries]
    unstable, worst = [], None
    for e in entries:
        modes = [m for m in e.get("modes") or () if not m.get("structural")]
        if any(m.get("stable") is False for m in modes):
            unstable.append(float(e["t"]))
        for m in modes:
            if worst is None or float(m["sigma"]) > worst["sigma_1_s"]:
                worst = {"t_s": float(e["t"]), "mode": m.get("name"),
                         "sigma_1_s": float(m["sigma"]), "omega_rad_s": abs(float(m["omega"]))}
    return {"file": file, "count": len(entries), "first_s": min(times) if times else None,
            "last_s": max(times) if times else None, "unstable_count": len(unstable),
            "first_unstable_s": min(unstable) if unstable else None, "least_damped": worst}


def _matches(pattern: str, name: str) -> bool:
    """Does a table name (``*`` matching any one part) describe the dotted ``name``?"""
    p, n = pattern.split("."), name.split(".")
    return len(p) == len(n) and all(a in ("*", b) for a, b in zip(p, n))


def undocumented(summary: dict) -> list[str]:
    """Keys (dotted) of ``summary`` that :data:`SUMMARY` does not describe."""
    out = []

    def walk(d, prefix):
        for key, value in d.items():
            name = f"{prefix}{key}"
            wholesale = any(_matches(k, name + ".*") for k in _NAMES)   # name.* documented
            if not (wholesale or any(_matches(k, name) for k in _NAMES)):
                out.append(name)
            elif isinstance(value, dict) and not wholesale:
                walk(value, f"{name}.")        # a table of its own, key by key
    walk(summary, "")
    return out


def ordered(summary: dict) -> dict:
    """``summary`` with its top-level keys in :data:`SUMMARY`'s order (others last)."""
    rank = {k.split(".")[0]: i for i, k in reversed(list(enumerate(_NAMES)))}
    return dict(sorted(summary.items(), key=lambda kv: rank.get(kv[0], len(rank))))
