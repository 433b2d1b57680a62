"""What one run of a study leaves: its metrics, read from the run's summary and records.

Every value is read from :func:`chute_sim.simulate.summarize`'s dict by key, or from the
records (the cone angles), so a change of the summary's implementation keeps these.
Impact values are NaN when the run ended without water impact (``end_reason``).

The stability margins are the largest real part sigma (1/s) among named modes of the
frozen-point linearizations at the analysis times, computed as ``chute linearize``
computes them (:func:`chute_analysis.stability.history.history_from_records` on the run's
records, the scenario's perturbation rule). Structural zeros (symmetries) never count.

* ``stability_margin_per_s``: every named mode except the fast riser pair, the slow
  ``altitude`` drift and the symmetry groups. The riser pair (T ~ 0.64 s) is neutral
  within +-0.04 1/s in this model, of either sign (docs/validation.md), so it would
  decide every margin and mean nothing; it has its own column. ``altitude`` is the
  density change as the system sinks, not a motion about the descent. The symmetry
  groups (:data:`~chute_analysis.stability.linearize.SYMMETRY_GROUPS`: horizontal drift,
  the spins of the axisymmetric canopy and payload) have no restoring or damping
  physics about them; away from an equilibrium their frozen-point eigenvalues are small
  values of the chart, not motions (:mod:`chute_analysis.stability.modes`), and a
  payload-roll value of +0.03 1/s would read as an instability.
* ``long_period_margin_per_s``: the long-period modes, natural frequency below
  :data:`LONG_PERIOD_BELOW_RAD_S` (the pendulum pair, T ~ 23 s; the same split as the
  eigenvalue-history figure).
* ``payload_margin_per_s``: the payload pitch/yaw modes (the SRB short period, T ~ 4.6 s).
* ``riser_margin_per_s``: the riser pair.

A positive margin means the named motion grows at some analysis time (frozen-point:
the system is not linear-time-invariant, so a brief positive value is a transient, as
the report's scissors case shows).
"""
from __future__ import annotations

import math

import numpy as np

__all__ = ["RUN_METRICS", "MARGINS", "LONG_PERIOD_BELOW_RAD_S", "run_metrics",
           "stability_margins", "history_margins", "mode_sigmas"]

LONG_PERIOD_BELOW_RAD_S = 0.6
"""Long-period modes: natural frequency below this, rad/s (period above ~10 s): between
the pendulum pair (0.25-0.3 rad/s) and the payload pitch/yaw pair (~1.37 rad/s), as
chute_analysis.presentation.figures draws them."""

# (column, unit, what it is), in table order
RUN_METRICS = (
    ("impact_time_s", "s", "water impact time"),
    ("impact_speed_mps", "m/s", "payload CM speed at water impact (ground frame)"),
    ("impact_vertical_speed_mps", "m/s", "payload CM sink speed at water impact"),
    ("impact_horizontal_speed_mps", "m/s", "payload CM horizontal speed at water impact"),
    ("impact_tilt_deg", "deg", "payload axis from the vertical at water impact"),
    ("max_riser_tension_N", "N", "largest riser tension of the run"),
    ("max_abs_theta1_deg", "deg", "largest |theta1| (parachute pitch)"),
    ("max_abs_theta3_deg", "deg", "largest |theta3| (payload pitch)"),
    ("theta1_overshoot_pct", "%", "parachute overshoot of its initial angle (NaN if 0)"),
    ("theta3_overshoot_pct", "%", "payload overshoot of its initial angle (NaN if 0)"),
    ("max_cone1_deg", "deg", "largest parachute cone angle (axis from the vertical)"),
    ("max_cone3_deg", "deg", "largest payload cone angle"),
    ("final_descent_rate_mps", "m/s", "mean sink speed over the last 10 s"),
    ("water_impact_time_s", "s", "the summary's water impact time (NaN: none)"),
    ("system_mass_kg", "kg", "canopies, lines and riser (chute_analysis.studies.system_mass)"),
)
MARGINS = (
    ("stability_margin_per_s", "1/s", "largest sigma, named modes but riser and altitude"),
    ("long_period_margin_per_s", "1/s", "largest sigma of the long-period modes"),
    ("payload_margin_per_s", "1/s", "largest sigma of the payload pitch/yaw modes"),
    ("riser_margin_per_s", "1/s", "largest sigma of the riser pair"),
)

NAN = float("nan")


def _num(v) -> float:
    return NAN if v is None else float(v)


def run_metrics(summary: dict, records) -> dict:
    """The run metrics (see :data:`RUN_METRICS`) from the summary dict and the records.

    Also ``impact_x_m``, ``impact_y_m``: the payload CM at the end, map ENU (east,
    north), m, NaN without water impact; and ``end_reason``.
    """
    impact = summary.get("water_impact_time_s") is not None
    v = summary.get("impact_velocity_mps") if impact else None
    pos = summary.get("impact_position_m") if impact else None
    X = np.asarray(records.x, dtype=float)
    cone1, cone3 = _max_cone(X[:, 3:7]), _max_cone(X[:, 16:20])
    out = {
        "end_reason": str(summary.get("end_reason")),
        "impact_x_m": float(pos[0]) if pos else NAN,
        "impact_y_m": float(pos[1]) if pos else NAN,
        "impact_time_s": _num(summary.get("water_impact_time_s")),
        "impact_speed_mps": float(math.sqrt(sum(c * c for c in v))) if v else NAN,
        "impact_vertical_speed_mps": float(-v[2]) if v else NAN,
        "impact_horizontal_speed_mps": float(math.hypot(v[0], v[1])) if v else NAN,
        "impact_tilt_deg": _num(summary.get("impact_payload_tilt_deg")) if impact else NAN,
        "max_riser_tension_N": _num(summary.get("max_riser_tension_N")),
        "max_abs_theta1_deg": _num(summary.get("max_abs_theta1_deg")),
        "max_abs_theta3_deg": _num(summary.get("max_abs_theta3_deg")),
        "theta1_overshoot_pct": _num(summary.get("theta1_overshoot_pct")),
        "theta3_overshoot_pct": _num(summary.get("theta3_overshoot_pct")),
        "max_cone1_deg": math.degrees(cone1),
        "max_cone3_deg": math.degrees(cone3),
        "final_descent_rate_mps": _num(summary.get("final_descent_rate_mps")),
        "water_impact_time_s": _num(summary.get("water_impact_time_s")),
    }
    return out


def _max_cone(q) -> float:
    """Largest angle between a body's Z axis and the vertical over quaternions q (N, 4),
    rad: acos(R33), R33 = 1 - 2 (x^2 + y^2), as chute_sim.frames.cone_angle computes it."""
    r33 = 1.0 - 2.0 * (q[:, 1] * q[:, 1] + q[:, 2] * q[:, 2])
    return float(np.max(np.arccos(np.clip(r33, -1.0, 1.0))))


def _group(name: str) -> str:
    """The mode's name without its plane: 'pendulum, in-plane' -> 'pendulum'."""
    return name.split(",")[0]


def mode_sigmas(tables) -> dict:
    """{mode group: largest sigma over the tables}, non-structural modes only, 1/s."""
    out = {}
    for tb in tables:
        for m in tb.modes:
            if m.structural:
                continue
            g = _group(m.name)
            out[g] = max(out.get(g, -math.inf), m.sigma)
    return out


def history_margins(tables) -> dict:
    """The four margins (:data:`MARGINS`) of a list of mode tables, 1/s (NaN: none)."""
    from chute_analysis.stability.linearize import SYMMETRY_GROUPS
    best = {k: -math.inf for k, _, _ in MARGINS}
    for tb in tables:
        for m in tb.modes:
            if m.structural:
                continue
            g = _group(m.name)
            if g == "riser":
                best["riser_margin_per_s"] = max(best["riser_margin_per_s"], m.sigma)
                continue
            if g == "altitude" or g in SYMMETRY_GROUPS:
                continue
            best["stability_margin_per_s"] = max(best["stability_margin_per_s"], m.sigma)
            if m.natural_frequency < LONG_PERIOD_BELOW_RAD_S:
                best["long_period_margin_per_s"] = max(best["long_period_margin_per_s"],
                                                       m.sigma)
            if g == "payload pitch/yaw":
                best["payload_margin_per_s"] = max(best["payload_margin_per_s"], m.sigma)
    return {k: (float(v) if np.isfinite(v) else NAN) for k, v in best.items()}


def stability_margins(scenario, sim, records, every_s=None, times_s=None, *,
                      detail: bool = False) -> tuple:
    """(margins dict, mode tables) of a finished run at the analysis times.

    ``every_s`` / ``times_s``: the schedule; both None: the scenario's ``analysis``.
    ``detail``: tables with error estimates, ripple amplitudes and ``frozen_sigma``, as
    ``chute linearize`` writes them; the margins are the same without (they read the
    eigenvalues, names and structural flags only) and cost about a quarter less.
    The quasi-static ``chuter`` riser has no frozen-point Jacobian: NaN margins, no tables.
    """
    from chute_sim.dynamics import Model

    from chute_analysis.stability.history import history_from_records
    an = scenario.analysis
    if every_s is None and not times_s:
        every_s, times_s = an.every_s, an.times_s
    if sim.model.kind not in ("rigid", "dynamic") or (every_s is None and not times_s):
        return {k: NAN for k, _, _ in MARGINS}, []
    hist = history_from_records(Model(scenario.model), records, every_s=every_s,
                                times_s=tuple(times_s or ()), perturbation=an.perturbation,
                                detail=detail)
    return history_margins(hist.tables), hist.tables
