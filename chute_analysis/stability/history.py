"""Linearization along a run: the eigenvalue time histories and root loci (report Figs. 41-50).

MAIN calls DERIVE at every whole second of the run; here the times are ``every_s`` apart
from t = 0 and/or listed in ``times_s`` (the scenario's ``analysis`` section gives both).
Two ways to get the state at those times:

* :func:`eigen_history` steps its own :class:`~chute_sim.simulate.Simulation` exactly as
  :func:`~chute_sim.simulate.run` does and linearizes at each requested time. A time on
  the step grid uses the state and held air of that step; a time between two steps is
  reached by a side RK4 step from the last step (with that step's held air, projected
  onto the rigid manifold) and the air-mass velocity at that time, while the run goes on
  unchanged. No time inside the run is skipped.
* :func:`history_from_records` uses the records of a finished run: the state and held
  air at exactly the output times, so a requested time must be an output time (within
  ``tol_s``); the others are listed as unavailable.

The reference of each linearization (``reference``): ``'ripple-filtered'`` (default) the
state with the fast riser pair's ripple removed over +-1 ripple period of the run's
states (:mod:`chute_analysis.stability.ripple`), each mode carrying its instantaneous
sigma as ``frozen_sigma``; ``'instantaneous'`` the state as the run has it, as the
report's DERIVE does. The stepping history keeps every air-sample state for the window.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from chute_sim.frames import e_to_map
from chute_sim.simulate import Simulation
from chute_sim.staging import frozen_point

from chute_analysis.stability.linearize import jacobian
from chute_analysis.stability.ripple import REFERENCES, RIPPLE_FILTERED, linearize_filtered

__all__ = ["History", "requested_times", "eigen_history", "history_from_records"]

_ENU_TO_E = np.array([1.0, -1.0, -1.0, 1.0, -1.0, -1.0])     # e_to_map of (w1, w3), by rows


@dataclass
class History:
    """Mode tables along a run.

    Attributes
    ----------
    tables : :class:`~chute_analysis.stability.modes.ModeTable` per linearization time, in order.
    states : the instantaneous state (26) at each table's time (the filtered reference
        is rebuilt from the run's states, see the module docstring).
    unavailable_s : requested times without a linearization, s (after the run ended, or
        not an output time of the records).
    not_meaningful : (t s, reason) of requested times where a frozen-point linearization
        means nothing (a canopy inflating, no parachute on the riser: a recovery
        sequence's stages, :func:`chute_sim.staging.frozen_point`).
    """

    tables: list = field(default_factory=list)
    states: list = field(default_factory=list)
    unavailable_s: list = field(default_factory=list)
    not_meaningful: list = field(default_factory=list)

    def add(self, model, t: float, x, air, perturbation: str, detail: bool = True) -> None:
        """Linearize at (t, x) with held air (E) and append the table; a time where that
        is not meaningful goes to ``not_meaningful`` with the reason. ``detail=False``:
        without error estimates (see :meth:`~chute_analysis.stability.linearize.Linearization.modes`)."""
        frozen, why = frozen_point(model, t)
        if frozen is None:
            self.not_meaningful.append((float(t), why))
            return
        self.tables.append(jacobian(frozen, t, x, air, perturbation=perturbation).modes(detail))
        self.states.append(np.array(x, dtype=float))

    def add_filtered(self, model, samples, t: float, x, air, perturbation: str,
                     detail: bool = True) -> None:
        """Linearize about the ripple-filtered reference at t; ``(x, air)`` is the
        instantaneous state there, ``samples`` = (times, states, air (n, 6)) around it;
        ``detail`` as :func:`~chute_analysis.stability.ripple.linearize_filtered`'s."""
        self.tables.append(linearize_filtered(model, *samples, t, x, air,
                                              perturbation=perturbation, detail=detail))
        self.states.append(np.array(x, dtype=float))

    def times(self) -> np.ndarray:
        """Linearization times, s."""
        return np.array([tb.t for tb in self.tables])

    def eigenvalues(self) -> list:
        """The eigenvalues (complex arrays) at each time: the root locus, point by point."""
        return [tb.eigenvalues for tb in self.tables]

    def to_dict(self) -> dict:
        return {"tables": [tb.to_dict() for tb in self.tables],
                "unavailable_s": [float(v) for v in self.unavailable_s],
                "not_meaningful": [{"t": t, "reason": why} for t, why in self.not_meaningful]}


def requested_times(every_s, times_s, t_end: float) -> list:
    """Sorted, distinct times k every_s (k = 0, 1, ...) up to t_end, merged with times_s."""
    out = []
    if every_s is not None:
        if not every_s > 0.0:
            raise ValueError(f"every_s = {every_s!r} (must be > 0)")
        k = 0
        while k * every_s <= t_end + 1e-9:
            out.append(round(k * every_s, 12))
            k += 1
    out += [float(v) for v in times_s]
    out.sort()
    merged = []
    for v in out:
        if not merged or v - merged[-1] > 1e-9:
            merged.append(v)
    return merged


def _check_reference(reference: str) -> None:
    if reference not in REFERENCES:
        raise ValueError(f"reference = {reference!r} (must be one of {REFERENCES})")


def eigen_history(scenario, *, every_s=None, times_s=None, perturbation=None,
                  tol_s: float = 1e-9, reference: str = RIPPLE_FILTERED) -> History:
    """Run the scenario and linearize at the requested times.

    Parameters
    ----------
    scenario : :class:`~chute_sim.scenario.Scenario` (its air mass supplies the air).
    every_s, times_s : the schedule; both None: the scenario's ``analysis`` section.
    perturbation : step rule of :func:`~chute_analysis.stability.linearize.jacobian` (default: the
        scenario's ``analysis.perturbation``).
    tol_s : a time within this of a step start is taken at that step, s.
    reference : ``'ripple-filtered'`` or ``'instantaneous'`` (module docstring).
    """
    _check_reference(reference)
    an = scenario.analysis
    if every_s is None and times_s is None:
        every_s, times_s = an.every_s, an.times_s
    perturbation = perturbation or an.perturbation
    t_max = scenario.integration.t_max_s
    todo = requested_times(every_s, times_s or (), t_max)
    sim = Simulation(scenario)
    env = scenario.environment
    hist = History()
    # a recovery sequence changes the model inside a ripple filter's window: its frozen
    # points take the state itself as the reference (and say where none is meaningful)
    filtered = reference == RIPPLE_FILTERED and getattr(scenario, "sequence", None) is None
    points = []                          # (t, x, air) of each requested time
    ts, xs, airs = [], [], []            # every air-sample state (filtered reference)
    i = 0
    while True:
        p1, p3 = sim.air_points_enu()
        sim.set_air(env.velocity_at(*p1, sim.t), env.velocity_at(*p3, sim.t),
                    sim.air_change(env, p1))
        if filtered:
            ts.append(sim.t)
            xs.append(np.array(sim.x, dtype=float))
            airs.append(np.concatenate([sim.air[0], sim.air[1]]))
        # the requested times this step's start serves: [t, t + h), or t once ended
        horizon = sim.t + tol_s if sim.finished else sim.t + sim.macro_step() - tol_s
        while i < len(todo) and todo[i] < horizon:
            target = todo[i]
            if abs(target - sim.t) <= tol_s:
                points.append((sim.t, np.array(sim.x, dtype=float), sim.air))
            else:
                points.append((target, *_between_steps(sim, env, target)))
            i += 1
            if not filtered:
                hist.add(sim.model, *points.pop(), perturbation)
        if sim.finished or (i >= len(todo) and (not filtered or not points
                                                or sim.t > points[-1][0] + 2.0)):
            break
        sim.step()
    hist.unavailable_s += todo[i:]
    samples = (np.array(ts), np.array(xs), np.array(airs)) if filtered else None
    for t, x, air in points:
        hist.add_filtered(sim.model, samples, t, x, air, perturbation)
    return hist


def history_from_records(model, records, *, every_s=None, times_s=(), perturbation="scaled",
                         tol_s: float = 1e-6, reference: str = RIPPLE_FILTERED,
                         detail: bool = True) -> History:
    """Linearize at the requested times from the records of :func:`~chute_sim.simulate.run`.

    ``model``: the Model, or a function t -> the Model in force (a recovery sequence:
    :func:`chute_sim.staging.model_in_force`). ``every_s`` runs up to the last record. A requested time is served by the record
    within ``tol_s`` of it (state and held air of that output time); times without one
    are returned in ``unavailable_s``. ``reference`` as in :func:`eigen_history` (the
    filtered reference is fitted to the records around each time). ``detail=False``
    (a study's margins): tables without error estimates, ripple amplitudes and
    ``frozen_sigma`` (:func:`~chute_analysis.stability.ripple.linearize_filtered`).
    """
    _check_reference(reference)
    t = np.asarray(records.t, dtype=float)
    todo = requested_times(every_s, times_s, float(t[-1]) if len(t) else 0.0)
    hist = History()
    samples = None
    if reference == RIPPLE_FILTERED and len(t):
        # the held air in E (e_to_map is its own inverse: y and z change sign), (n, 6)
        air = np.hstack([np.asarray(records.air1_enu, dtype=float),
                         np.asarray(records.air3_enu, dtype=float)]) * _ENU_TO_E
        samples = (t, np.asarray(records.x, dtype=float), air)
    for target in todo:
        k = int(np.searchsorted(t, target))
        best = min((j for j in (k - 1, k) if 0 <= j < len(t)),
                   key=lambda j: abs(t[j] - target), default=None)
        if best is None or abs(t[best] - target) > tol_s:
            hist.unavailable_s.append(target)
            continue
        air = (e_to_map(records.air1_enu[best]), e_to_map(records.air3_enu[best]))
        if callable(model) and not hasattr(model, "arrays"):
            # a recovery sequence: the stage's model, frozen, about the state itself (the
            # stages change the model inside a ripple filter's window)
            hist.add(model(float(t[best])), float(t[best]), records.x[best], air, perturbation,
                     detail)
        elif samples is None:
            hist.add(model, float(t[best]), records.x[best], air, perturbation, detail)
        else:
            hist.add_filtered(model, samples, float(t[best]), records.x[best], air,
                              perturbation, detail)
    return hist


def _between_steps(sim, env, target):
    """State and air at a time inside the coming step: a side RK4 step, the run unchanged."""
    air = sim.air
    model = sim.model
    x = model.project(model.rk4_step(sim.x, target - sim.t, air, sim.t), target)
    q1, q3 = model.air_points(x, target)
    air_t = (e_to_map(env.velocity_at(*e_to_map(q1), target)),
             e_to_map(env.velocity_at(*e_to_map(q3), target)))
    return x, air_t
