"""Frozen-point linearization about a ripple-filtered reference state.

Why. A frozen-point linearization takes the state of the moment as its reference. When
that state is itself oscillating in one of the modes being analysed, the eigenvalues
depend on the phase of the oscillation, not only on the slow motion: in the report's wind
cases the fast riser pair (~9.9 rad/s) carries a ripple of 1.5-2.5 deg of riser angle
(0.3-0.6 deg of canopy pitch), and its frozen-point sigma swings between about -0.1 and
+0.1 1/s every half period (0.31 s), although the ripple's own envelope changes at
~0.01 1/s. A sigma read at one instant of such a state says which phase the sample
caught, not whether the mode grows.

What. The reference is the state with the ripple removed: over a window of +-1 ripple
period about the linearization time, every state component and the held air-mass
velocities are fitted by least squares with a quadratic in time plus the ripple's first
``harmonics`` harmonics (cos k omega tau, sin k omega tau, omega the riser pair's
frequency), and the reference is the fit's non-oscillating part at the linearization
time (the quadratic's constant). It is put back on the model's manifold
(:meth:`chute_sim.dynamics.Model.project`: unit quaternions, riser length and axial
rate) and linearized as usual (:func:`chute_analysis.stability.linearize.jacobian`). The
ripple period comes from the frozen-point riser pair at the instantaneous state and is
refined once from the filtered one. This is the linearization the analysis presents
(``reference = 'ripple-filtered'``); the instantaneous sigma of each mode is kept beside
it (``Mode.frozen_sigma``) so the swing can be seen. The regression needs >= 4 samples per
ripple period at its second harmonic, which the 16 Hz records give.

The alternative the issue names, Floquet multipliers over the ripple period, answers a
different question (the growth of perturbations of the rippling motion itself, whose
riser-pair multipliers include the ripple's phase and its amplitude); the filtered
reference answers "does a small riser oscillation about the slow motion grow", the
frozen-point question of the report, without the phase dependence.

Within the last ripple period of a record the fit uses a one-sided window of two periods
ending there. Within the first one (the ripple is still building up from the initial
state, which has none yet) and with less than 1.5 periods of samples, the instantaneous
state is used and the table says why (``reference`` stays ``'instantaneous'``,
``reference_note['fallback']``).
"""
from __future__ import annotations

import math

import numpy as np

from chute_analysis.stability.linearize import jacobian

__all__ = ["RIPPLE_GROUP", "filtered_reference", "ripple_mode", "linearize_filtered",
           "OnlineLinearizer", "INSTANTANEOUS", "RIPPLE_FILTERED", "REFERENCES"]

INSTANTANEOUS, RIPPLE_FILTERED = "instantaneous", "ripple-filtered"
REFERENCES = (INSTANTANEOUS, RIPPLE_FILTERED)
RIPPLE_GROUP = "riser"          # the fast pair whose ripple the reference carries
HARMONICS = 2                   # the ripple and its first overtone (quadratic terms)
DEGREE = 2                      # the slow motion over +-1 period: a quadratic
HALF_WINDOW_PERIODS = 1.0       # +-1 period about the linearization time
MIN_SPAN_PERIODS = 1.5          # less than this: no filtered reference
REFINE_REL = 5e-3               # refit when the filtered riser frequency moved more


def ripple_mode(table):
    """The fast riser pair of a mode table (in-plane when split), or None."""
    cands = [m for m in table.modes if m.name.startswith(RIPPLE_GROUP) and m.omega > 0.0
             and not m.structural and not m.name.startswith("riser stretch")]
    if not cands:
        return None
    inplane = [m for m in cands if m.plane != "out-of-plane"]
    return max(inplane or cands, key=lambda m: m.omega)


def _window(t, t0, period):
    """Indices of the fit window about t0: centred, or ending at the record's end; None
    when the record starts less than a half window before t0 (the ripple is still
    building up there, so a constant-amplitude fit would not describe it)."""
    half = HALF_WINDOW_PERIODS * period
    lo, hi = t0 - half, t0 + half
    if lo < t[0] - 1e-9:
        return None
    if hi > t[-1] + 1e-9:
        lo, hi = min(lo, t[-1] - 2.0 * half), t[-1]
    return np.flatnonzero((t >= lo - 1e-9) & (t <= hi + 1e-9))


def filtered_reference(t, X, air, t0: float, omega: float):
    """The ripple-free state and air at t0 (see the module docstring).

    Parameters
    ----------
    t : sample times (s), increasing; X : states (n, 26); air : held air-mass velocities
        (n, 6), E, m/s (w1 then w3).
    t0 : linearization time, s (need not be a sample time).
    omega : ripple frequency, rad/s.

    Returns
    -------
    (x, air_pair, note) with x unprojected, air_pair ((w1), (w3)), note the window used;
    or a string saying why there is none (the record starts within half a window before
    t0, or its samples span less than MIN_SPAN_PERIODS periods).
    """
    t = np.asarray(t, dtype=float)
    period = 2.0 * math.pi / omega
    sel = _window(t, t0, period)
    if sel is None:
        return "the record starts less than one ripple period before this time"
    n_par = DEGREE + 1 + 2 * HARMONICS
    if len(sel) < 2 * n_par or t[sel[-1]] - t[sel[0]] < MIN_SPAN_PERIODS * period - 1e-9:
        return "less than 1.5 ripple periods of samples"
    tau = t[sel] - t0
    cols = [tau ** j for j in range(DEGREE + 1)]
    for k in range(1, HARMONICS + 1):
        cols += [np.cos(k * omega * tau), np.sin(k * omega * tau)]
    M = np.array(cols).T
    Y = np.hstack([np.asarray(X, dtype=float)[sel], np.asarray(air, dtype=float)[sel]])
    c, *_ = np.linalg.lstsq(M, Y, rcond=None)
    y0 = c[0]
    n = Y.shape[1] - 6
    note = {"window_s": [float(t[sel[0]]), float(t[sel[-1]])], "period_s": float(period),
            "samples": int(len(sel)), "harmonics": HARMONICS, "degree": DEGREE}
    return y0[:n], (tuple(y0[n:n + 3]), tuple(y0[n + 3:n + 6])), note


def _ripple_amplitude(chart, X_window, t_window, t0, omega) -> float:
    """Amplitude (rad) of the riser-angle ripple about the filtered reference: the
    first-harmonic fit of the chart's riser coordinates u over the window."""
    z = np.array([chart.psi(x)[6:8] for x in X_window])
    tau = np.asarray(t_window) - t0
    M = np.array([tau ** j for j in range(DEGREE + 1)]
                 + [f(k * omega * tau) for k in range(1, HARMONICS + 1)
                    for f in (np.cos, np.sin)]).T
    c, *_ = np.linalg.lstsq(M, z, rcond=None)
    first = c[DEGREE + 1:DEGREE + 3]                 # (cos, sin) x (u1, u2)
    return float(math.sqrt(float(np.sum(first * first))))


def linearize_filtered(model, t, X, air, t0: float, x0, air0, *, perturbation="scaled",
                       inst=None, detail: bool = True, inst_detailed=None):
    """The mode table about the ripple-filtered reference at t0.

    ``(x0, air0)`` is the instantaneous state and held air at t0 (for the ripple's first
    frequency estimate and the modes' ``frozen_sigma``); ``t, X, air`` the samples around
    it (see :func:`filtered_reference`); ``inst`` the instantaneous table if already
    computed, and ``inst_detailed()`` the same table with the ``detail`` it lacks, where
    ``inst`` was computed without (the online linearizer's: only a fallback returns it).
    ``detail=False`` (a study's margins): no eigenvalue error estimates, no ripple
    amplitude, no ``frozen_sigma``; the reference, eigenvalues, names and structural
    flags are the same. Returns a ModeTable with ``reference`` set.
    """
    if inst is None:
        inst = jacobian(model, t0, x0, air0, perturbation=perturbation).modes(detail)

    def fallback(why):
        table = inst if inst_detailed is None else inst_detailed()
        table.reference_note = {"fallback": why}
        return table
    fast = ripple_mode(inst)
    if fast is None:
        return fallback("no riser pair to filter")
    omega = fast.omega
    table = lin = None
    for _ in range(2):
        ref = filtered_reference(t, X, air, t0, omega)
        if isinstance(ref, str):
            return fallback(ref)
        xr, air_r, note = ref
        xr = model.project(np.asarray(xr, dtype=float))
        lin = jacobian(model, t0, xr, air_r, perturbation=perturbation)
        table = lin.modes(detail)
        new = ripple_mode(table)
        if new is None or abs(new.omega - omega) <= REFINE_REL * omega:
            break
        omega = new.omega
    table.reference, table.reference_note = RIPPLE_FILTERED, note
    if detail:
        sel = _window(np.asarray(t, dtype=float), t0, 2.0 * math.pi / omega)
        note["ripple_amplitude_rad"] = _ripple_amplitude(
            lin.chart, np.asarray(X)[sel], np.asarray(t)[sel], t0, omega)
        _attach_frozen(table, inst)
    return table


def _attach_frozen(table, inst) -> None:
    """Each mode's instantaneous sigma: the mode of the same name (nearest eigenvalue)."""
    for m in table.modes:
        same = [f for f in inst.modes if f.name == m.name]
        if same:
            m.frozen_sigma = min(same, key=lambda f: abs(f.eigenvalue - m.eigenvalue)).sigma


class OnlineLinearizer:
    """Ripple-filtered linearizations of a stream of states (the analysis node's use).

    ``push(t, x, air)`` adds a state in time order; ``request()`` asks for a
    linearization at the state just pushed; ``ready()`` returns the tables whose windows
    are complete (the stream has passed t + HALF_WINDOW_PERIODS ripple periods, the
    period from the instantaneous riser pair), ``flush()`` the rest (one-sided windows)
    at the end of the stream. With ``reference='instantaneous'`` every request is ready
    at once. About three ripple periods of states are kept.
    """

    def __init__(self, model, perturbation="scaled", reference: str = RIPPLE_FILTERED):
        if reference not in REFERENCES:
            raise ValueError(f"reference = {reference!r} (must be one of {REFERENCES})")
        self.model, self.perturbation, self.reference = model, perturbation, reference
        self.t, self.x, self.air = [], [], []
        self.pending = []            # (t, x, air, instantaneous table, ripple period s)
        self.period_max = 0.0

    def push(self, t: float, x, air) -> None:
        """Add the state at t (s) with its held air ((w1), (w3)), E, m/s."""
        self.t.append(float(t))
        self.x.append(np.asarray(x, dtype=float))
        self.air.append(np.concatenate([np.asarray(air[0], float), np.asarray(air[1], float)]))
        keep = 3.0 * HALF_WINDOW_PERIODS * self.period_max
        oldest = min([p[0] for p in self.pending] + [float(t)]) - keep
        while len(self.t) > 2 and self.t[1] < oldest:
            del self.t[0], self.x[0], self.air[0]

    def request(self) -> None:
        """Linearize at the state pushed last."""
        t0, x0, a = self.t[-1], self.x[-1], self.air[-1]
        air0 = (tuple(a[:3]), tuple(a[3:]))
        lin = jacobian(self.model, t0, x0, air0, perturbation=self.perturbation)
        # without the error estimates (a third of its modes' cost): the filtered table is
        # the one presented; only a fallback to this one computes them (_table)
        inst = lin.modes(False)
        fast = ripple_mode(inst)
        period = 0.0 if fast is None else 2.0 * math.pi / fast.omega
        spacing = self.t[-1] - self.t[-2] if len(self.t) > 1 else 0.0
        if spacing > 0.25 * period:
            # too few samples per ripple period to fit its second harmonic: do not wait
            inst.reference_note = {"fallback": f"states {spacing:.3g} s apart, more than a "
                                               "quarter of the ripple period"}
            period = 0.0
        self.period_max = max(self.period_max, period)
        self.pending.append((t0, x0, air0, inst, period, lin))

    def _table(self, item):
        t0, x0, air0, inst, period, lin = item
        if self.reference == INSTANTANEOUS or period == 0.0:
            table = lin.modes()
            table.reference_note = inst.reference_note
            if self.reference != INSTANTANEOUS and table.reference_note is None:
                table.reference_note = {"fallback": "no riser pair to filter"}
            return table
        return linearize_filtered(self.model, self.t, self.x, self.air, t0, x0, air0,
                                  perturbation=self.perturbation, inst=inst,
                                  inst_detailed=lin.modes)

    def ready(self) -> list:
        """Tables whose windows the stream has completed, oldest first."""
        out = []
        while self.pending and (self.reference == INSTANTANEOUS or self.t[-1] >= self.pending[0][0]
                                + HALF_WINDOW_PERIODS * 1.02 * self.pending[0][4] - 1e-9):
            out.append(self._table(self.pending.pop(0)))
        return out

    def flush(self) -> list:
        """The remaining tables (end of the stream)."""
        out = [self._table(p) for p in self.pending]
        self.pending = []
        return out
