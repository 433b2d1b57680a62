"""The model of one scenario: its equations of motion as the compiled core evaluates them.

Two rigid bodies joined by the riser (report eqs. 4-42): the parachute tracked at its
confluence point O, the payload at its CM; the state vector and every equation are in
:mod:`chute_sim.core` (the layout in :mod:`chute_sim.core.state`, the right-hand side in
:mod:`chute_sim.core.rhs`). :class:`Model` packs a scenario's :class:`ModelSpec` into the
core's flat arrays once (:func:`pack_parameters`, :func:`chute_sim.aero.pack_curves`) and
is their face for Python callers: the right-hand side, a full evaluation, the initial
state, the projection, the chuter model's lengths.

Riser models (``ModelSpec.elastic``, report eqs. 43-48; see :mod:`chute_sim.riser`):

* rigid: the fixed-length constraint, projected after every step;
* ``dynamic``: no constraint; the confluence point O = O0 + delta z1 where the springs of
  the riser and the lines balance, the riser's spring and the chain's dashpot; energy is
  conserved up to the dashpot's work. :meth:`Model.project` only normalises quaternions;
* ``chuter``: the rigid constraint with a held length L2, delta and their ELASTIC rates
  (updated after each step by :meth:`Model.end_step`); :meth:`Model.project` restores the
  held length and axial rate.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from chute_common.jit import notice_compiling

from chute_sim.aero import Coefficients, pack_curves
from chute_sim.canopy import MassModel, ParachuteSpec, pack_parachute
from chute_sim.core import parameters as P
from chute_sim.core import state as S
from chute_sim.core.constraint import project as _project
from chute_sim.core.inflation import N_LAW, open_law
from chute_sim.core.initial import initial_state as _initial_state
from chute_sim.core.integrators import rk4_step as _rk4_step
from chute_sim.core.loop import Model as ModelArrays
from chute_sim.core.loop import advance as _advance
from chute_sim.core.loop import evaluate as _evaluate
from chute_sim.core.mass import parachute_cp_distance as _cp_distance
from chute_sim.core.mass import gravity_point as _gravity_point
from chute_sim.core.mass import parachute_mass as _parachute_mass
from chute_sim.core.rhs import air_points as _air_points
from chute_sim.core.rhs import inflation_state as _inflation_state
from chute_sim.core.rhs import derivative as _derivative
from chute_sim.core.riser import N_RATES, quasi_static_lengths
from chute_sim.core.state import N_STATE, STATE_NAMES
from chute_sim.payload import PayloadSpec, pack_payload
from chute_sim.riser import ElasticRates, ElasticSpec, pack_riser

__all__ = ["StartError", "STATE_NAMES", "N_STATE", "ModelSpec", "Model", "Evaluation", "RIGID", "DYNAMIC",
           "CORRECTIONS", "CONSISTENCY_REPORT", "CONSISTENCY_PHYSICAL", "action_ratio",
           "CHUTER", "ConstantDensity", "pack_parameters"]

AIR_EACH_BODY = "each_body"
# model.consistency: the report's formulation, or these corrections of it (docs/model.md)
ALPHA_AT_FORCE, INERTIAL_CM, RELATIVE_ADDED_MASS = ("alpha_at_force", "inertial_cm",
                                                    "relative_added_mass")
CORRECTIONS = (ALPHA_AT_FORCE, INERTIAL_CM, RELATIVE_ADDED_MASS)
CONSISTENCY_REPORT, CONSISTENCY_PHYSICAL = "report", "physical"
AIR_AT_PAYLOAD = "payload"
RIGID, DYNAMIC, CHUTER = "rigid", "dynamic", "chuter"
CALM_AIR = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
_MODES = {RIGID: S.RIGID, DYNAMIC: S.DYNAMIC, CHUTER: S.HELD}


class StartError(ValueError):
    """The scenario's start cannot be computed (the loaded start's line length did not
    converge, or the initial state is not finite): an input problem, not a run's fault."""


class ConstantDensity:
    """An atmosphere of one density at every altitude (``atmosphere.model: constant``)."""

    def __init__(self, density_kg_m3: float):
        self.density_kg_m3 = float(density_kg_m3)

    def __call__(self, h_m: float) -> float:
        return self.density_kg_m3


@dataclass(frozen=True)
class ModelSpec:
    """Everything the equations of motion need (SI).

    Attributes
    ----------
    parachute, payload : body data.
    parachute_aero, payload_aero : coefficient curves.
    riser_length_m : L2, m.
    gravity_mps2 : g, m/s^2 (the report's 32.17 ft/s^2 = 9.80542).
    density : the atmosphere, altitude (m) -> kg/m^3: ``chute_env.atmosphere.density``
        (US Standard Atmosphere 1976) or a :class:`ConstantDensity`.
    air_data_point : "each_body" (density and air-mass velocity at each body's CP)
        or "payload" (the report's choice: both at the payload CM).
    aerodynamics : False switches all aerodynamic forces and moments off.
    elastic : None for the rigid riser and lines, else the elastic riser and lines;
        ``riser_length_m`` is then the unstretched length L_R0.
    ground_elevation_m : the surface (the site's water or ground) above mean sea level, m:
        a run ends when the payload's lower end reaches it.
    corrections : the corrections of the report's formulation in force (``model.
        consistency``; a subset of CORRECTIONS, empty for the report's): alpha_at_force,
        inertial_cm, relative_added_mass (docs/model.md, "The physical formulation").
    """

    parachute: ParachuteSpec
    payload: PayloadSpec
    parachute_aero: Coefficients
    payload_aero: Coefficients
    riser_length_m: float
    gravity_mps2: float
    density: Callable[[float], float]
    air_data_point: str = AIR_EACH_BODY
    aerodynamics: bool = True
    elastic: ElasticSpec | None = None
    ground_elevation_m: float = 0.0     # the surface a run ends on, above mean sea level, m
    corrections: tuple = ()


def pack_parameters(spec: ModelSpec) -> np.ndarray:
    """The parameter vector p of :mod:`chute_sim.core.parameters` for a model."""
    from chute_env import atmosphere
    p = np.zeros(P.N_PARAMETERS)
    p[P.P_GRAVITY] = spec.gravity_mps2
    p[P.P_AT_PAYLOAD] = 1.0 if spec.air_data_point == AIR_AT_PAYLOAD else 0.0
    p[P.P_AERODYNAMICS] = 1.0 if spec.aerodynamics else 0.0
    if isinstance(spec.density, ConstantDensity):
        p[P.P_DENSITY_MODEL], p[P.P_DENSITY] = 1.0, spec.density.density_kg_m3
    elif spec.density is atmosphere.density:
        p[P.P_DENSITY_MODEL] = 0.0
    else:
        raise TypeError(f"ModelSpec.density = {spec.density!r}: the compiled model knows "
                        "chute_env.atmosphere.density and ConstantDensity")
    pack_parachute(spec.parachute, p)
    pack_payload(spec.payload, p)
    pack_riser(spec.riser_length_m, spec.elastic, p)
    p[P.P_GROUND] = spec.ground_elevation_m
    p[P.P_LAW:P.P_LAW + N_LAW] = open_law()      # inflated at every time (docs/model.md §13)
    p[P.P_ALPHA_AT_FORCE] = 1.0 if ALPHA_AT_FORCE in spec.corrections else 0.0
    p[P.P_INERTIAL_CM] = 1.0 if INERTIAL_CM in spec.corrections else 0.0
    p[P.P_RELATIVE_ADDED] = 1.0 if RELATIVE_ADDED_MASS in spec.corrections else 0.0
    p[P.P_ACTION_RATIO] = action_ratio(spec.parachute_aero, p[P.P_DIAMETER],
                                       p[P.P_MOMENT_REFERENCE])
    return p


def action_ratio(coeffs, diameter_m: float, moment_reference_m: float) -> float:
    """k with the parachute's normal force acting k (h_c + ALCM - LCM) from its CM, i.e.
    at k times the vent's distance: where the normal force CN'(0) q S (at the CM) and the
    moment polynomial's couple CM'(0) q S arm (eq. 74) are one force, -CM'(0) D0 /
    (CN'(0) moment reference). 1.0 (the vent) when there is no normal-force slope. The
    report's convention CN = -CM/1.325 gives 0.99975 for the main canopy's curves."""
    h = 1e-4
    cn = (coeffs.normal(h) - coeffs.normal(0.0)) / h          # the curves are on alpha >= 0
    cm = (coeffs.moment(h) - coeffs.moment(0.0)) / h
    if cn == 0.0:
        return 1.0
    return -cm * diameter_m / (cn * moment_reference_m)


@dataclass
class Evaluation:
    """Everything one derivative evaluation knows, for outputs (SI, earth frame E)."""

    derivative: np.ndarray
    tension_N: float
    alpha1_rad: float
    alpha3_rad: float
    dynamic_pressure1_Pa: float
    dynamic_pressure3_Pa: float
    density1_kg_m3: float
    density3_kg_m3: float
    cm_distance_m: float
    riser_length_m: float
    riser_direction: tuple
    cm1: tuple
    v_cm1: tuple
    payload_specific_force_body: tuple   # what an accelerometer at the payload CM reads
    cp1: tuple
    cp3: tuple
    line_length_m: float = 0.0       # Ls (the unstretched length when rigid), m
    confluence_offset_m: float = 0.0  # delta: O below its unstretched position, m
    damper_power_W: float = 0.0      # power the dynamic model's dashpot dissipates, W
    drag_area_m2: float = 0.0        # the parachute's CT1(0) eta S1 (inflation), or a free
                                     # body's CdS, m^2

    @classmethod
    def from_info(cls, xdot: np.ndarray, info: np.ndarray) -> "Evaluation":
        """From the core's derivative and full info array."""
        v = info.tolist()

        def vec(i):
            return (v[i], v[i + 1], v[i + 2])
        return cls(
            derivative=xdot, tension_N=v[S.I_TENSION], alpha1_rad=v[S.I_ALPHA1],
            alpha3_rad=v[S.I_ALPHA3], dynamic_pressure1_Pa=v[S.I_QBAR1],
            dynamic_pressure3_Pa=v[S.I_QBAR3], density1_kg_m3=v[S.I_RHO1],
            density3_kg_m3=v[S.I_RHO3], cm_distance_m=v[S.I_LCM],
            riser_length_m=v[S.I_RISER_LENGTH], riser_direction=vec(S.I_DIRECTION),
            cm1=vec(S.I_CM1), v_cm1=vec(S.I_V_CM1),
            payload_specific_force_body=vec(S.I_SPECIFIC_FORCE3), cp1=vec(S.I_CP1),
            cp3=vec(S.I_CP3), line_length_m=v[S.I_LINE_LENGTH],
            confluence_offset_m=v[S.I_DELTA], damper_power_W=v[S.I_POWER],
            drag_area_m2=v[S.I_DRAG_AREA1])


def air_array(air) -> np.ndarray:
    """((w1x, w1y, w1z), (w3x, w3y, w3z)) as the core's 6 floats."""
    (a, b, c), (d, e, f) = air
    return np.array((a, b, c, d, e, f), dtype=float)


class Model:
    """The equations of motion of one scenario; see the module docstring.

    Attributes
    ----------
    arrays : the scenario as the kernels read it (parameter vector and curves).
    kind : "rigid", "dynamic" or "chuter".
    mass : the parachute's :class:`~chute_sim.canopy.MassModel`.
    l1, l2, l3, l4 : the CP from O0, the riser length (L_R0 when elastic), attach point to
        payload CM, payload CM to CP, m.
    m3, i3 : payload mass (kg) and principal inertias (kg m^2).
    rates : ELASTIC's averaging (chuter), sharing its array with the runs.
    last_tension : the tension of the latest evaluation, N.
    """

    def __init__(self, spec: ModelSpec):
        notice_compiling(_initial_state, _derivative, _advance, _evaluate)
        self.spec = spec
        self.mass = MassModel(spec.parachute)
        self.arrays = ModelArrays(p=pack_parameters(spec),
                                  curves=pack_curves(spec.parachute_aero, spec.payload_aero))
        p = spec.payload
        self.l1 = self.mass.l1
        self.l2 = spec.riser_length_m
        self.l3 = p.attach_to_cm_m
        self.l4 = p.cm_to_cp_m
        self.m3 = p.mass_kg
        self.i3 = tuple(float(v) for v in p.inertia_kg_m2)
        self.at_payload = spec.air_data_point == AIR_AT_PAYLOAD
        el = spec.elastic
        self.kind = RIGID if el is None else el.model
        self.mode = _MODES[self.kind]
        self.ls0 = self.mass.line_length_m
        self._held = np.zeros(S.N_HELD)
        self._held[S.H_LENGTH], self._held[S.H_LINE_LENGTH] = self.l2, self.ls0
        self.rates = ElasticRates(1.0 if el is None else el.averaging_interval_s,
                                  array=np.zeros(N_RATES))
        if el is not None:
            self.r0 = spec.parachute.skirt_radius_m
            self.alcm0 = math.sqrt(self.ls0 * self.ls0 - self.r0 * self.r0)
            self.k_riser = el.riser_spring_N_m
            self.k_lines = el.line_count * el.line_spring_N_m        # N K_LS
            self.damping = el.damping_N_s_m
        self.last_tension = 0.0          # tension of the latest evaluation, N
        self.last_riser_length = self.l2     # |r_A - r_O| of the latest evaluation, m
        self.last_line_length = self.ls0     # Ls of the latest evaluation, m
        # the same model with the riser held (the loaded start) or balanced by its springs
        # (elastic_state), whatever its own riser model
        p = self.arrays.p
        self._p_held = p.copy()
        self._p_held[P.P_RISER_MODE] = S.HELD
        self._xdot = np.zeros(N_STATE)
        self._info = np.zeros(S.N_INFO)
        self._work = np.zeros((5, N_STATE))

    # -- the held lengths (chuter; the dynamic model's loaded start) -----------------------
    @property
    def held(self) -> tuple:
        """(L2, L2', L2'', delta, delta', delta'', Ls) held over a step, m, m/s, m/s^2."""
        return tuple(self._held.tolist())

    @held.setter
    def held(self, values) -> None:
        self._held[:] = values

    @property
    def held_array(self) -> np.ndarray:
        """The held lengths as the runs share them (core.state's H_* slots)."""
        return self._held

    # -- the parachute's mass properties as the equations use them ------------------
    def parachute_mass(self, rho: float, line_length_m: float | None = None) -> tuple:
        """(LCM m, m1 kg, MP kg, I*xx, I*zz kg m^2, eq. 74 arm m, ALCM m, L1 m) at density
        rho and line length Ls (default: unstretched), with the model's consistency
        corrections (``inertial_cm`` moves the CM); lengths from the confluence point."""
        ls = self.ls0 if line_length_m is None else float(line_length_m)
        return tuple(float(v) for v in _parachute_mass(self.arrays.p, float(rho), ls, 1.0)[:8])

    def gravity_point(self, rho: float, line_length_m: float | None = None) -> float:
        """Where gravity acts on the parachute at density rho, from the confluence point,
        m: its CM (LCM) in the report's formulation, the CM of canopy and lines (the same
        at every density) with ``inertial_cm``."""
        ls = self.ls0 if line_length_m is None else float(line_length_m)
        if self.arrays.p[P.P_INERTIAL_CM] == 0.0:
            return self.parachute_mass(rho, ls)[0]
        return float(_gravity_point(self.arrays.p, ls, 1.0))

    def alpha_point_from_cm(self, lcm: float, l_force: float) -> float:
        """Where the parachute's angle of attack is sampled, from its CM toward the canopy,
        m: the CP (L1 - LCM), or the normal force's point of action ``l_force`` with
        ``alpha_at_force``."""
        if self.arrays.p[P.P_ALPHA_AT_FORCE] != 0.0:
            return float(l_force)
        return self.l1 - lcm

    # -- geometry ------------------------------------------------------------------
    def air_points(self, x, t: float = 0.0) -> tuple:
        """Where each body's air data are taken at time t (s; the inflation law's canopy):
        (point of body 1, point of body 3), E."""
        return _air_points(float(t), np.asarray(x, dtype=float), self.arrays.p)

    def initial_state(self, altitude_m: float, descent_rate_mps: float,
                      euler1_rad, rates1_rad_s, euler3_rad, rates3_rad_s,
                      position_xy_m=(0.0, 0.0), velocity_xy_mps=(0.0, 0.0)) -> np.ndarray:
        """State as MAIN and INVELO set it (:mod:`chute_sim.core.initial`).

        The payload CM at ``altitude_m`` above ``position_xy_m`` (E), both CMs moving at
        (vx, vy, descent rate) in E, (vx, vy) = ``velocity_xy_mps`` (E); elastic: the lengths of ``ElasticSpec.initial_stretch``
        (which are then the model's held lengths).
        """
        conditions = np.array([altitude_m, descent_rate_mps, *euler1_rad, *rates1_rad_s,
                               *euler3_rad, *rates3_rad_s, *position_xy_m, *velocity_xy_mps],
                              dtype=float)
        loaded = self.spec.elastic is not None and self.spec.elastic.initial_stretch == "loaded"
        x = np.zeros(N_STATE)
        _initial_state(self.arrays.p, self.arrays.curves, conditions, loaded, self._held, x,
                       self._xdot, self._info)
        if not (np.all(np.isfinite(x)) and np.all(np.isfinite(self._held))):
            # the loaded start's line length (eq. 46's fixed point) or the state failed
            raise StartError("the initial state is not finite: the loaded start's line "
                             "length (eq. 46) did not converge for the start's riser force "
                             f"{float(self._info[S.I_TENSION]):.6g} N" if loaded else
                             "the initial state is not finite")
        self._eval(0.0, x, np.zeros(6), self.arrays.p if self.kind == RIGID else self._p_held)
        return x

    def project(self, x: np.ndarray, t: float = 0.0) -> np.ndarray:
        """Unit quaternions, and the riser's length and axial rate restored (rigid: L2 and
        no axial rate; chuter: the held length and rate; dynamic: quaternions only); see
        :mod:`chute_sim.core.constraint`."""
        out = np.empty(N_STATE)
        _project(float(t), np.asarray(x, dtype=float), self.arrays.p, self._held, out)
        return out

    def end_step(self, t: float, x) -> None:
        """After a step that ended at t (s) in state x: the chuter model's new lengths
        from the latest evaluation's riser force (:func:`~chute_sim.core.riser.
        quasi_static_lengths`); held over the next step. Nothing for the other models."""
        if self.kind == CHUTER:
            quasi_static_lengths(self.arrays.p, self._held, self.rates.array, float(t),
                                 float(self.last_tension))

    def elastic_state(self, x, t: float = 0.0) -> dict:
        """The dynamic model's stretch in state x at time t (s): delta (m), line length Ls
        (m), riser length |r_A - r_O| (m) and the spring energy of riser and lines (J)."""
        p = self.arrays.p.copy()           # the current stage's law: copied when asked
        p[P.P_RISER_MODE] = S.DYNAMIC
        self._eval(float(t), np.asarray(x, dtype=float), np.zeros(6), p)
        info = self._info
        ls, length = float(info[S.I_LINE_LENGTH]), float(info[S.I_RISER_LENGTH])
        riser = max(0.0, length - self.l2)
        lines = max(0.0, ls - self.ls0)
        energy = 0.5 * self.k_riser * riser * riser + 0.5 * self.k_lines * lines * lines
        return {"delta_m": float(info[S.I_DELTA]), "line_length_m": ls,
                "riser_length_m": length, "spring_energy_J": energy}

    # -- the right-hand side ---------------------------------------------------------
    def _eval(self, t, x, air6, p):
        _derivative(t, x, air6, p, self.arrays.curves, self._held, self._xdot, self._info)
        info = self._info
        self.last_tension = float(info[S.I_TENSION])
        self.last_riser_length = float(info[S.I_RISER_LENGTH])
        self.last_line_length = float(info[S.I_LINE_LENGTH])
        return self._xdot

    def rhs(self, t: float, x, air) -> np.ndarray:
        """dx/dt for state x with held air-mass velocities ``air`` = (w1, w3) in E, m/s."""
        return self._eval(float(t), np.asarray(x, dtype=float), air_array(air),
                          self.arrays.p).copy()

    def evaluate(self, t: float, x, air) -> Evaluation:
        """dx/dt and the quantities behind it."""
        xdot = self._eval(float(t), np.asarray(x, dtype=float), air_array(air), self.arrays.p)
        return Evaluation.from_info(xdot.copy(), self._info)

    def reach(self, t: float) -> tuple:
        """(l1, l3) at time t (s): the canopy's CP from r_O along its axis as its
        inflation has it (0 for a body flying free at its CM, riser mode FREE) and the
        attach point from the payload CM, m (the frames the dynamics publishes)."""
        p = self.arrays.p
        if p[P.P_RISER_MODE] == S.FREE:
            return 0.0, float(p[P.P_L3])
        return (float(_cp_distance(p, _inflation_state(p, float(t))[1])), float(p[P.P_L3]))

    def rk4_step(self, x, h: float, air, t: float = 0.0) -> np.ndarray:
        """One compiled RK4 step of h (s) from x at time t with ``air`` held, not projected."""
        out = np.empty(N_STATE)
        first = np.zeros(S.N_INFO)
        self.last_tension = _rk4_step(float(t), np.asarray(x, dtype=float), float(h),
                                      air_array(air),
                                      self.arrays.p, self.arrays.curves, self._held,
                                      self._work, out, first, self._info)[0]
        return out
