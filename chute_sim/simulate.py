"""A run: the air samples, the compiled step loop, water impact, and the records a run leaves.

:class:`Simulation` is stepped by two drivers that must agree to round-off: the batch
loop :func:`run` (air data from :mod:`chute_env`) and the ROS 2 dynamics node (air data
from the environment node's messages). Each air sample

1. asks for the air-mass velocity at the points :meth:`Simulation.air_points_enu` names
   (each body's CP, or the payload CM), which is then held over the air-sample interval
   (``integration.air_sample_s``, one or more integration steps);
2. advances the state with the scenario's integrator, step by step, checks each step is
   finite, projects it back onto the riser constraint and locates water impact inside
   the step in which the payload's lower end reached the sea
   (:func:`chute_sim.core.loop.advance`; the scipy integrators run the same bookkeeping,
   :func:`chute_sim.core.loop.finish_step`, around their Python step).

A step whose state goes non-finite ends the run with a :class:`NumericalFault` naming
the time and the states ("the integration diverged"); a body leaving the standard
atmosphere (-5 km to 86 km) makes the density, and so the state, non-finite the same way.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from chute_common.errors import ConfigError
from chute_sim.core import loop as L
from chute_sim.core import parameters as P
from chute_sim.core import state as S
from chute_sim.core.loads import (LD_LINE_STRETCH, LD_PEAKS, LD_RISER_STRETCH,
                                  LD_SLACK_BELOW, LD_SLACK_EVENTS, N_LOADS, add_sample,
                                  max_snatch, reset_loads)
from chute_sim.core.added_mass import added_mass_impulse
from chute_sim.core.rhs import derivative
from chute_sim.dynamics import CHUTER, RIGID, STATE_NAMES, Model, StartError
from chute_sim.frames import e_to_map
from chute_sim.integrators import RK4, Precor, make_integrator

__all__ = ["Simulation", "NumericalFault", "Records", "RiserLoads", "Samples", "SensorSamples", "run"]


class NumericalFault(RuntimeError):
    """The integration diverged: the message names the time and the states."""


@dataclass
class Records:
    """What a run keeps at each output time (earth frame E, SI): lists (filled by
    :meth:`add`, as the dynamics node does) or arrays (a batch run: t (n,), x (n, 26),
    the vectors (n, 3)); ``info`` holds the full evaluations of a batch run (n, N_INFO,
    :mod:`chute_sim.core.state`)."""

    t: list = field(default_factory=list)
    x: list = field(default_factory=list)
    tension: list = field(default_factory=list)
    alpha1: list = field(default_factory=list)
    alpha3: list = field(default_factory=list)
    q1: list = field(default_factory=list)
    q3: list = field(default_factory=list)
    rho1: list = field(default_factory=list)
    rho3: list = field(default_factory=list)
    lcm: list = field(default_factory=list)
    riser_length: list = field(default_factory=list)
    cm1: list = field(default_factory=list)
    v_cm1: list = field(default_factory=list)
    air1_enu: list = field(default_factory=list)
    air3_enu: list = field(default_factory=list)
    specific_force3: list = field(default_factory=list)
    drag_area1: list = field(default_factory=list)
    info: list = field(default_factory=list)

    def add(self, t, x, ev, air_enu) -> None:
        self.t.append(t)
        self.x.append(np.array(x, dtype=float))
        self.tension.append(ev.tension_N)
        self.alpha1.append(ev.alpha1_rad)
        self.alpha3.append(ev.alpha3_rad)
        self.q1.append(ev.dynamic_pressure1_Pa)
        self.q3.append(ev.dynamic_pressure3_Pa)
        self.rho1.append(ev.density1_kg_m3)
        self.rho3.append(ev.density3_kg_m3)
        self.lcm.append(ev.cm_distance_m)
        self.riser_length.append(ev.riser_length_m)
        self.cm1.append(ev.cm1)
        self.v_cm1.append(ev.v_cm1)
        self.air1_enu.append(tuple(air_enu[0]))
        self.air3_enu.append(tuple(air_enu[1]))
        self.specific_force3.append(ev.payload_specific_force_body)
        self.drag_area1.append(ev.drag_area_m2)

    @classmethod
    def from_arrays(cls, t, x, info, air_enu) -> "Records":
        """Records of a batch run from its arrays: times (n,), states (n, 26), full
        evaluations (n, N_INFO) and held air (n, 6) ENU."""
        def col(i):
            return info[:, i]

        def vec(i):
            return info[:, i:i + 3]
        return cls(t=t, x=x, tension=col(S.I_TENSION), alpha1=col(S.I_ALPHA1),
                   alpha3=col(S.I_ALPHA3), q1=col(S.I_QBAR1), q3=col(S.I_QBAR3),
                   rho1=col(S.I_RHO1), rho3=col(S.I_RHO3), lcm=col(S.I_LCM),
                   riser_length=col(S.I_RISER_LENGTH), cm1=vec(S.I_CM1),
                   v_cm1=vec(S.I_V_CM1), air1_enu=air_enu[:, 0:3], air3_enu=air_enu[:, 3:6],
                   specific_force3=vec(S.I_SPECIFIC_FORCE3), drag_area1=col(S.I_DRAG_AREA1),
                   info=info)


@dataclass
class SensorSamples:
    """The sensors' samples of a stretch of a run (:class:`chute_sim.core.loop.Sensing`):
    times (n,) s, the bits of the sensors each is for (n,), the states (n, 26) and their
    derivatives (n, 26), the payload's specific force (n, 3, report body axes)."""

    t: np.ndarray
    mask: np.ndarray
    x: np.ndarray
    xdot: np.ndarray
    force: np.ndarray

    @classmethod
    def joined(cls, parts) -> "SensorSamples":
        """The samples of consecutive stretches as one."""
        return cls(*(np.concatenate([getattr(p, f) for p in parts])
                     for f in ("t", "mask", "x", "xdot", "force")))


@dataclass
class Samples:
    """What a batch run knows at every air sample, for its bag (SI, E unless ENU):
    times (n,), states (n, 26), the held air (n, 6, ENU), the latest tension (n,),
    the steps taken and the largest projection so far (n,), the wall time (s since the
    run's start) by which each sample was computed, and for each sample the index of its
    output record (or -1)."""

    t: np.ndarray
    x: np.ndarray
    air_enu: np.ndarray
    tension: np.ndarray
    steps: np.ndarray
    max_projection: np.ndarray
    wall_s: np.ndarray
    record: np.ndarray


class RiserLoads:
    """Stretch, slack intervals and snatch loads of a run, from each step's start state
    (see :mod:`chute_sim.core.loads` for the definitions).

    ``snatch_peaks_N`` lists (time s, peak N) of the first ``capacity`` snatches;
    ``max_snatch_N`` covers them all. A run's loads share their arrays with its kernels.
    """

    def __init__(self, slack_below_N: float = 0.0, capacity: int = 1024, *, arrays=None):
        if arrays is None:
            self.array, self.peaks = np.zeros(N_LOADS), np.zeros((capacity, 2))
            reset_loads(self.array, float(slack_below_N))
        else:
            self.array, self.peaks = arrays

    def add(self, t: float, tension: float, riser_stretch: float, line_stretch: float):
        add_sample(self.array, self.peaks, float(t), float(tension), float(riser_stretch),
                   float(line_stretch))

    @property
    def slack_below_N(self) -> float:
        return float(self.array[LD_SLACK_BELOW])

    @property
    def riser_stretch_max_m(self) -> float:
        return float(self.array[LD_RISER_STRETCH])

    @property
    def line_stretch_max_m(self) -> float:
        return float(self.array[LD_LINE_STRETCH])

    @property
    def slack_events(self) -> int:
        return int(self.array[LD_SLACK_EVENTS])

    @property
    def snatch_peaks_N(self) -> list:
        n = min(int(self.array[LD_PEAKS]), self.peaks.shape[0])
        return [(float(a), float(b)) for a, b in self.peaks[:n]]

    def max_snatch_N(self, max_tension: float) -> float:
        """The largest snatch peak, or the largest tension if there was none, N."""
        return float(max_snatch(self.array, float(max_tension)))


_END_REASONS = {L.END_WATER_IMPACT: "water_impact", L.END_T_MAX: "t_max"}


class Simulation:
    """One run of a scenario, advanced an air sample at a time.

    A scenario with a recovery sequence starts its stages through :attr:`staging`
    (:class:`chute_sim.staging.Staging`): the model changes at each stage
    (:meth:`use_model`), the compiled loop stops at each event and :meth:`_events`
    starts what is due before the interval is finished with the same held air.
    """

    def __init__(self, scenario, integrator=None, sensors: bool = True):
        self.scenario = scenario
        sequence = getattr(scenario, "sequence", None)
        self.staging = None
        if sequence is not None:
            from chute_sim.staging import Staging
            self.staging = Staging(scenario)
        self.model = model = Model(scenario.stage_models[0] if sequence else scenario.model)
        integ = scenario.integration
        self.integrator = integrator or make_integrator(integ.method, integ.rtol, integ.atol)
        self.compiled = isinstance(self.integrator, (RK4, Precor))
        if sequence is not None and not self.compiled:
            raise ValueError("a recovery sequence runs with the compiled integrators "
                             "(rk4, precor)")
        self.state = L.new_run(model.held_array, model.rates.array)
        spec = scenario.model
        reset_loads(self.state.loads, 1e-9 * spec.payload.mass_kg * spec.gravity_mps2)
        self.loads = RiserLoads(arrays=(self.state.loads, self.state.peaks))
        method = L.METHOD_PRECOR if isinstance(self.integrator, Precor) else L.METHOD_RK4
        self.settings = np.array([method, integ.t_max_s, integ.air_sample_s])
        self.schedule = np.array(integ.schedule, dtype=float).reshape(-1, 2)
        self.air = None                 # held air-mass velocities (w1, w3), E
        self.air_enu = None
        self._air6 = self.state.air     # the run's held air: the loop and the stages share it
        ic = scenario.initial
        try:
            if self.staging is not None:
                self.staging.start(self)
            else:
                self.state.x[:] = model.initial_state(
                    ic.altitude_m, ic.descent_rate_mps, ic.parachute_euler_rad,
                    ic.parachute_rates_rad_s, ic.payload_euler_rad, ic.payload_rates_rad_s,
                    *ic.start_xy_e())
        except StartError as exc:
            raise _start_refused(scenario, exc) from None
        self.state.s[L.S_LAST_TENSION] = self.model.last_tension
        self._xdot = np.zeros(S.N_STATE)
        self._info = np.zeros(S.N_INFO)
        self.fault = None               # what ended a diverged run
        self.air_changes_missing = 0    # samples without the air's change (relative_added_mass)
        # the sensors' clock, with room for about a second of samples between drains;
        # ``sensors`` False: none sampled (a run whose samples nobody takes)
        on = scenario.sensors if sensors else None
        rates = on.rates_hz() if on is not None else np.zeros(0)
        n = max(1, round(1.0 / integ.air_sample_s))
        room = int(math.ceil(float(np.sum(rates)) * n * integ.air_sample_s * 1.01)) \
            + (n + 2) * len(rates) + 8
        self.sensing = L.new_sensing(rates, room)

    # -- the run's state ---------------------------------------------------------------
    def use_model(self, model) -> None:
        """The model of a new stage: its arrays drive the loop from now on (the run's
        state, held lengths and loads stay)."""
        self.model = model

    def command(self, action: str) -> tuple:
        """The avionics ask for ``action`` (deploy, disreef, release) now: (accepted,
        reason). An accepted command starts its stage at the next step."""
        if self.staging is None:
            return False, "the scenario has no recovery sequence"
        return self.staging.command(self, action)

    def _events(self) -> None:
        """Start what the loop stopped for, and finish the interval with the held air."""
        s = self.state.s
        while self.staging is not None and s[L.S_EVENT] != L.EV_NONE and \
                s[L.S_END] == L.END_RUNNING:
            self.staging.handle(self)
            L.advance(self.model.arrays, self.state, self._air6, self.settings, self.schedule,
                      self.sensing)

    @property
    def x(self) -> np.ndarray:
        """The state (26, :mod:`chute_sim.core.state`); in-place changes change the run."""
        return self.state.x

    @x.setter
    def x(self, value) -> None:
        self.state.x[:] = value

    @property
    def t(self) -> float:
        return float(self.state.s[L.S_T])

    @property
    def steps(self) -> int:
        return int(self.state.s[L.S_STEPS])

    @property
    def finished(self) -> bool:
        """The run ended at water impact or t_max (a diverged run is not finished)."""
        return self.state.s[L.S_END] in _END_REASONS

    @property
    def end_reason(self):
        reason = _END_REASONS.get(float(self.state.s[L.S_END]))
        if reason == "water_impact" and self.scenario.site.surface == "ground":
            return "ground_impact"
        return reason

    @property
    def impact_time(self):
        s = self.state.s
        return float(s[L.S_IMPACT_T]) if s[L.S_END] == L.END_WATER_IMPACT else None

    @property
    def max_projection_m(self) -> float:
        return float(self.state.s[L.S_MAX_PROJECTION])

    @property
    def max_tension(self) -> float:
        return float(self.state.s[L.S_MAX_TENSION])

    @property
    def min_tension(self) -> float:
        return float(self.state.s[L.S_MIN_TENSION])

    @property
    def rhs_evaluations(self) -> int:
        s = self.state.s
        return int(s[L.S_EVALUATIONS] + s[L.S_IMPACT_EVALUATIONS])

    # -- air data --------------------------------------------------------------------
    def air_points_enu(self):
        """Where the air-mass velocity is needed for the next step: (p1, p3), map ENU."""
        p1, p3 = self.model.air_points(self.state.x, self.t)
        return e_to_map(p1), e_to_map(p3)

    @property
    def needs_air_change(self) -> bool:
        """Whether :meth:`set_air` wants the air's own change (model.consistency with
        relative_added_mass)."""
        return self.model.arrays.p[P.P_RELATIVE_ADDED] != 0.0

    def air_change(self, air_mass, p1_enu):
        """The air's own change at the parachute's air-data point ``p1_enu`` (map ENU, m)
        over the last air sample, u(p, t) - u(p, t - dt) from ``air_mass``, for
        :meth:`set_air`; None when the model does not use it (or at t = 0)."""
        if not self.needs_air_change or self.t <= 0.0:
            return None
        now = air_mass.velocity_at(*p1_enu, self.t)
        before = air_mass.velocity_at(*p1_enu, self.t - self.macro_step())
        return tuple(a - b for a, b in zip(now, before))

    def set_air(self, w1_enu, w3_enu, change1_enu=None) -> None:
        """Hold these air-mass velocities (map ENU, m/s) over the next step.

        ``change1_enu``: how much the air at the parachute's air-data point changed since
        the last sample at that fixed point (map ENU, m/s; the air's own change, e.g. a gust
        step). With ``model.consistency`` including relative_added_mass it gives the
        apparent mass's impulse (:mod:`chute_sim.core.added_mass`); without it none is
        applied, which is the report's formulation (``air_changes_missing`` counts the
        samples where the physical formulation lacked it).
        """
        p = self.model.arrays.p
        if p[P.P_RELATIVE_ADDED] != 0.0 and self.t > 0.0 and not self.finished:
            if change1_enu is None:
                self.air_changes_missing += 1
            elif any(float(c) != 0.0 for c in change1_enu):
                c = [float(v) for v in change1_enu]
                x = self.state.x
                work, out = np.empty_like(x), np.empty_like(x)
                added_mass_impulse(self.t, x, p, self.state.held, c[0], -c[1], -c[2], work,
                                   out)
                x[:] = out
        self.air_enu = (tuple(float(v) for v in w1_enu), tuple(float(v) for v in w3_enu))
        self.air = (e_to_map(self.air_enu[0]), e_to_map(self.air_enu[1]))
        a = self._air6
        a[0], a[1], a[2] = self.air[0]
        a[3], a[4], a[5] = self.air[1]

    def evaluate(self):
        """The model's evaluation at the current state with the held air."""
        return self.model.evaluate(self.t, self.state.x, self.air)

    # -- stepping --------------------------------------------------------------------
    def lowest_end_altitude(self, x) -> float:
        """Altitude of the payload's lower axis end (engine end or nose), m."""
        return float(L.lowest_end_altitude(np.asarray(x, dtype=float), self.model.arrays.p))

    def macro_step(self) -> float:
        """The air-sample interval: the air is held over this many seconds, s."""
        return self.scenario.integration.air_sample_s

    def step(self) -> bool:
        """Advance one air-sample interval (one or more integration steps with the air
        held); False once the run has ended (impact or t_max). Raises NumericalFault when
        the integration diverged."""
        if self.finished:
            return False
        if self.air is None:
            raise RuntimeError("set_air() must be called before each step")
        if self.compiled:
            self.state.s[L.S_INTERVAL_END] = self.state.s[L.S_T] + self.settings[L.ST_AIR_SAMPLE]
            L.advance(self.model.arrays, self.state, self._air6, self.settings, self.schedule,
                      self.sensing)
            self._events()
        else:
            self._advance_python()
        self._after_steps()
        self.air = None                  # the next interval needs fresh air data
        return not self.finished

    def take_sensor_samples(self) -> SensorSamples:
        """The sensors' samples since the last call (copies; the buffer is emptied).
        Raises RuntimeError if any was lost to a full buffer (never silently)."""
        sn = self.sensing
        k, lost = int(sn.n[0]), int(sn.n[1])
        if lost:
            raise RuntimeError(f"{lost} sensor samples found no room before t = {self.t:.6g} s "
                               "(take the samples more often)")
        out = SensorSamples(t=sn.t[:k].copy(), mask=sn.mask[:k].copy(), x=sn.x[:k].copy(),
                            xdot=sn.xdot[:k].copy(), force=sn.force[:k].copy())
        sn.n[0] = 0
        return out

    def _after_steps(self) -> None:
        s = self.state.s
        self.model.last_tension = float(s[L.S_LAST_TENSION])
        self.integrator.evaluations = int(s[L.S_EVALUATIONS])
        self.check()

    def check(self) -> None:
        """Raise :class:`NumericalFault` if the run stopped short: the integration
        diverged, or the air was not defined where the bodies were."""
        s = self.state.s
        if s[L.S_END] == L.END_DIVERGED:
            if self.fault is None:
                self.fault = self._diverged_message()
            raise NumericalFault(self.fault)
        if s[L.S_END] == L.END_NO_AIR:
            if self.fault is None:
                self.fault = self._no_air_message()
            raise NumericalFault(self.fault)

    def _no_air_message(self) -> str:
        p1, p3 = self.air_points_enu()
        t = self.t
        try:
            for p in (p1, p3):
                self.scenario.environment.velocity_at(*p, t)
        except ValueError as exc:
            return f"the air is not defined at t = {t:.6g} s: {exc}"
        return f"the air is not defined at t = {t:.6g} s (points {p1}, {p3} m ENU)"

    def _solver_cause(self) -> str:
        """Which of the riser's iterations failed, if one did (their kernels return NaN
        instead of an unconverged value): '' when neither did."""
        model = self.model
        if model.kind == CHUTER and not np.all(np.isfinite(self.state.held)):
            return ("the quasi-static line length of eq. 46 (a fixed-point iteration) has "
                    "no solution: its line force F2 - zeta dLCM/dt shortened the lines to the "
                    "skirt radius (riser.damping_N_s_m against the lines' stiffness), or the "
                    "iteration did not settle")
        if model.kind == "dynamic":
            info = np.empty(S.N_INFO)
            derivative(self.t, self.state.x, self._air6, model.arrays.p, model.arrays.curves,
                       self.state.held, self._xdot, info)
            for evaluation in (info, self.state.first, self.state.scratch):
                if not math.isfinite(evaluation[S.I_DELTA]):
                    return ("the elastic confluence point (a Newton iteration on the springs' "
                            "energy) did not converge")
        return ""

    def _diverged_message(self, detail: str = "") -> str:
        s, x = self.state.s, self.state.x
        bad_state = self.state.work[L.W_NEW]
        bad = [STATE_NAMES[i] for i in np.flatnonzero(~np.isfinite(bad_state))]
        what = f"{', '.join(bad)} went non-finite" if bad else detail
        cause = self._solver_cause()
        if cause:
            what = f"{what}: {cause}" if what else cause
        return (f"the integration diverged at t = {s[L.S_FAIL_T]:.6g} s: {what} (last finite "
                f"state at t = {s[L.S_T]:.6g} s: altitude {-x[15]:.1f} m, payload speed "
                f"{float(np.linalg.norm(x[20:23])):.4g} m/s); check the scenario's "
                "coefficients and step")

    def _advance_python(self) -> None:
        """:func:`chute_sim.core.loop.advance` around one of scipy's solvers."""
        run, arrays, s = self.state, self.model.arrays, self.state.s
        t_end = self.settings[L.ST_T_MAX]
        t_target = min(s[L.S_T] + self.settings[L.ST_AIR_SAMPLE], t_end)
        x_new = run.work[L.W_NEW]
        xdot, air = self._xdot, self._air6
        calls = [0]

        def f(t, y):
            info = run.first if calls[0] == 0 else run.scratch
            calls[0] += 1
            derivative(float(t), np.asarray(y, dtype=float), air, arrays.p, arrays.curves,
                       run.held, xdot, info)
            return xdot.copy()

        while s[L.S_T] < t_target - 1e-12:
            t = float(s[L.S_T])
            h = min(L.step_size(self.schedule, t), t_target - t)
            calls[0] = 0
            self.sensing.work[0][:] = run.x
            before = self.integrator.evaluations
            try:
                x_new[:] = self.integrator.step(f, t, run.x.copy(), h)
            except ArithmeticError as exc:          # the solver gave up
                s[L.S_END], s[L.S_FAIL_T] = L.END_DIVERGED, t + h
                x_new[:] = run.x
                self.fault = self._diverged_message(str(exc))
                return
            last = run.first if calls[0] == 1 else run.scratch
            n = self.integrator.evaluations - before
            self.integrator.evaluations = before
            going = L.finish_step(arrays, run, air, h, x_new, last[S.I_TENSION], n)
            if s[L.S_END] != L.END_DIVERGED:
                L.sense_step(arrays, run, air, t, self.sensing)
            if not going:
                break
        if s[L.S_END] == L.END_RUNNING and s[L.S_T] >= t_end - 1e-9:
            s[L.S_END] = L.END_T_MAX


def _python_samples(sim, air_mass, out_next, interval, chunk):
    """:func:`chute_sim.core.loop.descend` for scipy's integrators, which step in Python:
    the air mass sampled in Python, the same samples and records into ``chunk``."""
    state, arrays = sim.state, sim.model.arrays
    xdot = sim._xdot
    k = m = 0
    while k < chunk.t.shape[0]:
        p1, p3 = sim.air_points_enu()
        try:
            sim.set_air(air_mass.velocity_at(*p1, sim.t), air_mass.velocity_at(*p3, sim.t),
                        sim.air_change(air_mass, p1))
        except ValueError as exc:
            state.s[L.S_END], state.s[L.S_FAIL_T] = L.END_NO_AIR, sim.t
            sim.fault = f"the air is not defined at t = {sim.t:.6g} s: {exc}"
            return k, m, out_next, True
        t, finished = sim.t, sim.finished
        chunk.record[k] = -1
        chunk.air[k, :3], chunk.air[k, 3:] = sim.air_enu
        if t >= out_next - 1e-9 or finished:
            L.evaluate(arrays, state, sim._air6, xdot, chunk.rec_info[m])
            chunk.rec_t[m], chunk.rec_x[m], chunk.rec_air[m] = t, state.x, chunk.air[k]
            chunk.record[k] = m
            m += 1
            out_next += interval
        chunk.t[k], chunk.x[k] = t, state.x
        chunk.tension[k] = state.s[L.S_LAST_TENSION]
        chunk.steps[k], chunk.projection[k] = state.s[L.S_STEPS], state.s[L.S_MAX_PROJECTION]
        k += 1
        if finished:
            return k, m, out_next, True
        sim._advance_python()
        if state.s[L.S_END] == L.END_DIVERGED:
            return k, m, out_next, True
    return k, m, out_next, False


def _start_refused(scenario, exc) -> ConfigError:
    """The scenario's start cannot be computed: refused as its input, naming the springs
    the loaded start's line length depends on."""
    el = scenario.model.elastic
    if el is None:
        return ConfigError(scenario.source, "initial", "", str(exc))
    return ConfigError(scenario.source, "parachute.line_spring_N_m", el.line_spring_N_m,
                       f"{exc}, with riser.spring_N_m = {el.riser_spring_N_m:.6g} N/m: "
                       "the springs must be stiff enough to hold the start's load at a "
                       "finite stretch (or start with riser.initial_stretch: unstressed)")


def run(scenario, *, progress=None, on_chunk=None, integrator=None):
    """Run a scenario in batch with its :mod:`chute_env` air mass.

    The fixed-step integrators run a stretch of the descent (about a simulated second)
    per compiled call (:func:`chute_sim.core.loop.descend` with the air field of
    ``scenario.environment``); scipy's integrators step in Python through the compiled
    right-hand side. ``progress(t, altitude)`` is called about once per simulated second;
    ``on_chunk(sim, samples, records, sensed)`` after each stretch (and the stretch a
    fault or an interruption cut short) with what it computed: the :class:`Samples` of
    its air samples, the :class:`Records` of its output times and the
    :class:`SensorSamples` of its sensors (bag writing uses them; without ``on_chunk``
    the sensors are not sampled). Returns
    ``(simulation, records, wall_time_s)``, the wall time counted once the simulation is
    built (its kernels loaded); a run that diverged or met air that is not defined raises
    :class:`NumericalFault` and one interrupted by the user KeyboardInterrupt, both
    carrying ``simulation``, ``records`` (what was recorded until then) and
    ``wall_time_s``.
    """
    # the sensors are sampled only for an on_chunk to take (studies pass none)
    sim = Simulation(scenario, integrator, sensors=on_chunk is not None)
    start = time.perf_counter()
    air_mass = scenario.environment
    field = air_mass.field()
    interval = scenario.output_interval_s
    n = max(1, round(1.0 / scenario.integration.air_sample_s))
    parts = []
    out_next = 0.0

    def send(c, counts):
        sensed = sim.take_sensor_samples()
        if on_chunk is not None:
            on_chunk(sim, *_chunk_results(c, *counts, time.perf_counter() - start), sensed)

    try:
        done = False
        while not done:
            if progress is not None:
                progress(sim.t, -float(sim.x[15]))
            chunk = L.new_chunk(n)
            if sim.compiled:
                k, m, out_next, done = L.descend(sim.model.arrays, sim.state, field,
                                                 sim.settings, sim.schedule, interval,
                                                 out_next, chunk, sim.sensing)
                if not done and sim.state.s[L.S_EVENT] != L.EV_NONE:
                    sim._events()           # a stage's event inside the interval
            else:
                k, m, out_next, done = _python_samples(sim, air_mass, out_next, interval,
                                                       chunk)
            parts.append((chunk, k, m))
            send(chunk, (k, m))
        sim.check()
        _check_stretch(sim, parts)
    except (NumericalFault, KeyboardInterrupt) as exc:
        # keep what was recorded: the caller writes it and says why the run stopped
        exc.simulation, exc.records = sim, _records(parts)
        exc.wall_time_s = time.perf_counter() - start
        raise
    return sim, _records(parts), time.perf_counter() - start


STRETCH_DOMAIN = 2.0
"""The longest a riser or the suspension lines may become, in units of their unstretched
length, before a run is said to have left the elastic model's domain (textile risers and
lines break below 1.3; the report's springs stretch them about 7 % under the weight)."""


def stretch_fault(sim, t, riser_length, line_length) -> str | None:
    """Why an elastic run left its model's domain, or None: the riser or the lines
    stretched past :data:`STRETCH_DOMAIN` times their unstretched length at one of the
    output times ``t`` (s; ``riser_length``, ``line_length`` m at each). Springs too soft
    for the load do that: a line spring of 1e-5 N/m stretched CHUTER's lines to 5e8 m in
    the first step, the payload 'reached the water' at t = 8e-21 s and the run ended
    complete. The batch run and the dynamics node both ask."""
    model = sim.model
    if model.kind == RIGID or getattr(sim, "staging", None) is not None:
        return None                 # a staged run's lengths change with its stages
    for values, length, what, key in (
            (riser_length, model.l2, "riser", "riser.spring_N_m"),
            (line_length, model.ls0, "suspension lines", "parachute.line_spring_N_m")):
        values = np.asarray(values, dtype=float)
        bad = np.flatnonzero(~(values <= STRETCH_DOMAIN * length))
        if len(bad):
            i = int(bad[0])
            return (f"the {what} stretched to {values[i]:.6g} m at t = {float(t[i]):.6g} s, "
                    f"more than {STRETCH_DOMAIN:g} times their unstretched {length:.6g} m: "
                    f"the elastic model has left its domain ({key} too soft for the load?)")
    return None


def _check_stretch(sim, parts) -> None:
    """:func:`stretch_fault` over a batch run's chunks, raised as NumericalFault."""
    for c, _, m in parts:
        fault = stretch_fault(sim, c.rec_t[:m], c.rec_info[:m, S.I_RISER_LENGTH],
                              c.rec_info[:m, S.I_LINE_LENGTH])
        if fault:
            sim.fault = fault
            raise NumericalFault(fault)


def _chunk_results(c, k, m, wall_s):
    """(Samples, Records) of one chunk holding k samples and m records."""
    records = Records.from_arrays(c.rec_t[:m], c.rec_x[:m], c.rec_info[:m], c.rec_air[:m])
    samples = Samples(t=c.t[:k], x=c.x[:k], air_enu=c.air[:k], tension=c.tension[:k],
                      steps=c.steps[:k], max_projection=c.projection[:k],
                      wall_s=np.full(k, wall_s), record=c.record[:k])
    return samples, records


def _records(parts) -> Records:
    """The records of every chunk, joined."""
    def joined(key, shape):
        return np.concatenate([getattr(c, key)[:m] for c, _, m in parts] + [np.empty(shape)])
    return Records.from_arrays(joined("rec_t", (0,)), joined("rec_x", (0, S.N_STATE)),
                               joined("rec_info", (0, S.N_INFO)), joined("rec_air", (0, 6)))

