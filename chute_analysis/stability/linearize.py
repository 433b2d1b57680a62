"""Frozen-point linearization of the rigid parachute-riser-payload model (report eqs. 76-81).

The report's DERIVE differentiates its 30-state derivative array by central differences
about the exact nonlinear state of the moment, with the air-mass velocity (WIGU) frozen,
and hands the matrix to EIGEN. Here the same is done in **minimal coordinates**: the
26-state vector of :mod:`chute_sim.dynamics` carries two quaternion norms, the riser
length and its axial rate, which are constraints, not motions; the rigid model has 11
degrees of freedom, so the Jacobian is 22 x 22 and has no spurious zero rows or columns.

The chart (frozen-point eigenvalues away from an equilibrium depend on the coordinates, so
the choice is part of the result)
--------------------------------------------------------------------------------------
Relative to a reference state x_ref (every vector in E unless marked "body"):

========  ===============================================================================
0-2       r3 - r3_ref: payload CM position, m
3-5       theta3 = log(q3_ref^-1 q3): payload rotation vector, body axes, rad
6-7       u = (e.b1, e.b2) / (e.e_ref): riser direction, gnomonic coordinates, with
          e = (r_A - r_O)/|r_A - r_O| and (b1, b2) orthonormal and normal to e_ref
          (b1 = the E x axis made normal to e_ref, b2 = e_ref x b1), dimensionless
8-10      theta1 = log(q1_ref^-1 q1): parachute rotation vector, body axes, rad
11-13     v3 - v3_ref: payload CM velocity, m/s
14-16     omega3 - omega3_ref: payload body rates, rad/s
17-19     omega1 - omega1_ref: parachute body rates, rad/s
20-21     w - w_ref, w = (d'.b1, d'.b2) / L2 with d' = v_A - v_O: riser rates, rad/s
========  ===============================================================================

so z = 0 is the reference. Phi(z) builds the full state on the rigid manifold:
q = q_ref exp(theta); e = normalize(e_ref + u1 b1 + u2 b2); r_A = r3 + R3 s with
s = (0, 0, -L3) (body 3); r_O = r_A - L2 e; d' = L2 (w1 b1 + w2 b2) + alpha e_ref with
alpha chosen so that d'.e = 0; v_A = v3 + R3 (omega3 x s); v_O = v_A - d'. Psi(x) reads
the coordinates back, and Psi(Phi(z)) = z. The minimal dynamics z' = g(z) = DPsi f(Phi(z))
is written out analytically: r3' = v3; theta' = J_r(theta)^-1 omega (the exact inverse
right Jacobian of SO(3)); u' from e' = (d' - (e.d') e)/|d| by the quotient rule; v3',
omega3', omega1' as the model gives them; w' = (d''.b)/L2 with d'' = a_A - a_O,
a_A = a3 + R3 (omega3' x s + omega3 x (omega3 x s)) and a_O the model's v_O'.

Perturbations and the error estimate
------------------------------------
A = dg/dz at z = 0 by central differences at steps delta_j and 2 delta_j, combined by
Richardson extrapolation, A = (4 A_delta - A_2delta)/3. |A_delta - A_2delta|/3 estimates
the truncation error of A_delta elementwise; it is an upper bound for the error of the
extrapolated A (whose truncation error is O(delta^4), not O(delta^2)) as long as round-off
is negligible at the chosen steps, which the default steps ensure (see ``STEP``). Each
mode's error estimate is likewise |lambda(A_delta) - lambda(A_2delta)|/3. On main_pendulum
at 30 s it matches the actual error of lambda(A_delta) within 2 %, and it exceeds the
change of the extrapolated eigenvalues over a decade of steps by ~10^3: a safe bound,
not a sharp one. Two step rules:

* ``'report'``: DERIVE's rule, delta_j = 1 % of the value, 0.01 where the value is exactly
  zero; "value" is the physical quantity each coordinate stands for at the reference: the
  payload position components (E), the report's Euler angles (phi, theta, psi) of each
  body for the x, y, z rotation components, the riser's Euler angles (theta2 = atan2(e_x,
  e_z), phi2 = -asin e_y) for u1, u2, and the velocity and rate components themselves.
* ``'scaled'`` (default): delta_j = STEP * scale_j with characteristic scales: L2 for
  lengths, 1 rad for angles and for u, the descent speed |v3_ref| (at least 1 m/s) for
  speeds, 1 rad/s for rates.

The air-mass velocities (w1, w3) are held constant (the report's frozen WIGU).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from chute_sim.frames import euler_from_quat, quat_to_dcm

from chute_analysis.stability import chart as _chart
from chute_analysis.stability import modes as _modes

__all__ = ["COORDINATE_NAMES", "GROUPS", "STEP", "Chart", "ElasticChart", "Linearization",
           "jacobian", "planar_symmetry"]

COORDINATE_NAMES = (
    "r3.x", "r3.y", "r3.z", "theta3.x", "theta3.y", "theta3.z", "u.1", "u.2",
    "theta1.x", "theta1.y", "theta1.z", "v3.x", "v3.y", "v3.z",
    "omega3.x", "omega3.y", "omega3.z", "omega1.x", "omega1.y", "omega1.z", "w.1", "w.2",
)
N = len(COORDINATE_NAMES)

# Participation groups, one per coordinate: what a mode dominated by it is called.
GROUPS = (
    "drift", "drift", "plunge",
    "payload pitch/yaw", "payload pitch/yaw", "payload roll",
    "riser", "riser",
    "canopy swing", "canopy swing", "canopy spin",
    "drift", "drift", "plunge",
    "payload pitch/yaw", "payload pitch/yaw", "payload roll",
    "canopy swing", "canopy swing", "canopy spin",
    "riser", "riser",
)

# Groups of the symmetry coordinates: horizontal position, and the rotations and rates
# about the axes of the axisymmetric bodies (heading about the vertical mixes these).
SYMMETRY_GROUPS = ("drift", "canopy spin", "payload roll")

# Relative step of the 'scaled' rule. Central differences with one Richardson stage have
# truncation error ~ c delta^4 and round-off ~ eps |g| / delta, which balance near
# delta ~ eps^(1/5) ~ 7e-4 of the scale over which g bends (~ the scales above: the
# aerodynamic curves bend over ~1 rad, the riser geometry over ~L2). 1e-3 sits there;
# the unextrapolated A_delta then has a truncation error ~ 1e-6 relative, which the
# estimate |A_delta - A_2delta|/3 measures, while round-off stays ~ 1e-12 relative.
STEP = 1e-3


class Chart:
    """The minimal coordinates about one reference state (see the module docstring)."""

    names = COORDINATE_NAMES
    groups = GROUPS
    # index ranges of the symmetry blocks: ('pos'|'rot3'|'riser'|'rot1', slice)
    blocks = (("pos", slice(0, 3)), ("rot3", slice(3, 6)), ("riser", slice(6, 8)),
              ("rot1", slice(8, 11)), ("pos", slice(11, 14)), ("rot3", slice(14, 17)),
              ("rot1", slice(17, 20)), ("riser", slice(20, 22)))
    speed_index = 11

    @property
    def n(self) -> int:
        return len(self.names)

    elastic = False

    def __init__(self, model, x_ref):
        x = np.asarray(x_ref, dtype=float)
        self.model = model
        self.l2 = float(model.l2)
        self.l3 = float(model.l3)
        self.r3 = tuple(x[13:16].tolist())
        self.q3 = _unit(x[16:20])
        self.q1 = _unit(x[3:7])
        R3 = quat_to_dcm(self.q3)
        xs = x.tolist()
        d = [xs[13 + i] - self.l3 * R3[3 * i + 2] - xs[i] for i in range(3)]
        n = math.sqrt(sum(c * c for c in d))
        e = tuple(float(c / n) for c in d)
        self.e = e
        # b1: the E x axis made normal to e_ref (the y axis if e_ref is along x)
        ax = (1.0, 0.0, 0.0) if abs(e[0]) < 0.9 else (0.0, 1.0, 0.0)
        k = sum(ax[i] * e[i] for i in range(3))
        b1 = [ax[i] - k * e[i] for i in range(3)]
        nb = math.sqrt(sum(c * c for c in b1))
        self.b1 = tuple(c / nb for c in b1)
        b1 = self.b1
        self.b2 = (e[1] * b1[2] - e[2] * b1[1], e[2] * b1[0] - e[0] * b1[2],
                   e[0] * b1[1] - e[1] * b1[0])
        self.v3 = tuple(x[20:23].tolist())
        self.w3 = tuple(x[23:26].tolist())
        self.w1 = tuple(x[10:13].tolist())
        self.ref = np.zeros(_chart.N_REF)
        self._fill_ref()
        self.wr = self._reference_rates(x)
        self.ref[_chart.RF_WR:_chart.RF_WR + 2] = self.wr

    def _fill_ref(self) -> None:
        r = self.ref
        for at, values in ((_chart.RF_R3, self.r3), (_chart.RF_Q3, self.q3),
                           (_chart.RF_Q1, self.q1), (_chart.RF_E, self.e),
                           (_chart.RF_B1, self.b1), (_chart.RF_B2, self.b2),
                           (_chart.RF_V3, self.v3), (_chart.RF_W3, self.w3),
                           (_chart.RF_W1, self.w1)):
            r[at:at + len(values)] = values
        r[_chart.RF_L2], r[_chart.RF_L3] = self.l2, self.l3

    def _reference_rates(self, x) -> tuple:
        """w = (d'.b1, d'.b2) / L2 at the reference: Psi's riser rates with w_ref = 0."""
        z = self.psi(x)
        return (float(z[20]), float(z[21]))

    # -- Phi and Psi ---------------------------------------------------------------------
    def phi(self, z) -> np.ndarray:
        """The 26-state vector on the rigid manifold for coordinates z (list of 22)."""
        x = np.empty(26)
        _chart.phi(self.ref, self.elastic, np.asarray(z, dtype=float), x)
        return x

    def psi(self, x) -> np.ndarray:
        """Coordinates z of a 26-state vector (any state near the reference)."""
        z = np.empty(self.n)
        _chart.psi(self.ref, self.elastic, np.asarray(x, dtype=float), z)
        return z

    # -- the minimal dynamics --------------------------------------------------------------
    def rate(self, t: float, z, air) -> np.ndarray:
        """z' = g(z) = DPsi f(Phi(z)), the model's dynamics in these coordinates."""
        g = np.empty(self.n)
        arrays = self.model.arrays
        _chart.rate(self.ref, self.elastic, np.asarray(z, dtype=float), _air6(air), arrays.p,
                    arrays.curves, self.model.held_array, g)
        return g

    # -- perturbation scales ---------------------------------------------------------------
    def characteristic_scales(self) -> np.ndarray:
        """Scale of each coordinate for the 'scaled' rule (m, rad, 1, m/s, rad/s)."""
        speed = max(1.0, math.sqrt(sum(v * v for v in self.v3)))
        return np.array([self.l2] * 3 + [1.0] * 8 + [speed] * 3 + [1.0] * 8)

    def report_values(self) -> np.ndarray:
        """The physical value each coordinate stands for (the 'report' rule, DERIVE)."""
        e = self.e
        riser = (math.atan2(e[0], e[2]), -math.asin(max(-1.0, min(1.0, e[1]))))
        return np.array([*self.r3, *euler_from_quat(self.q3), *riser,
                         *euler_from_quat(self.q1), *self.v3, *self.w3, *self.w1, *self.wr])


def _unit(q):
    n = math.sqrt(sum(float(c) * float(c) for c in q))
    return tuple(float(c) / n for c in q)


def _air6(air) -> np.ndarray:
    (a, b, c), (d, e, f) = air
    return np.array((a, b, c, d, e, f), dtype=float)


# -- the dynamic elastic model: two free bodies ---------------------------------------------

ELASTIC_NAMES = (
    "r3.x", "r3.y", "r3.z", "theta3.x", "theta3.y", "theta3.z", "u.1", "u.2", "l",
    "theta1.x", "theta1.y", "theta1.z", "v3.x", "v3.y", "v3.z",
    "omega3.x", "omega3.y", "omega3.z", "omega1.x", "omega1.y", "omega1.z", "w.1", "w.2", "l'",
)
ELASTIC_GROUPS = GROUPS[:8] + ("riser stretch",) + GROUPS[8:] + ("riser stretch",)


class ElasticChart(Chart):
    """Minimal coordinates of the dynamic elastic model (12 degrees of freedom).

    The rigid chart with the chain's length as a ninth configuration coordinate: d is
    the vector from the parachute's body-fixed point O0 (the unstretched confluence
    point, the state's r_O) to the attach point, l = |d| - |d_ref| its length change
    (riser and line stretch together), l' its rate; the riser direction keeps its
    gnomonic u, and w = (e'.b1, e'.b2) is the direction's rate (rad/s; for the rigid
    chart the same, as d' = L2 e' there).
    """

    names = ELASTIC_NAMES
    groups = ELASTIC_GROUPS
    blocks = (("pos", slice(0, 3)), ("rot3", slice(3, 6)), ("riser", slice(6, 8)),
              ("axial", slice(8, 9)), ("rot1", slice(9, 12)), ("pos", slice(12, 15)),
              ("rot3", slice(15, 18)), ("rot1", slice(18, 21)), ("riser", slice(21, 23)),
              ("axial", slice(23, 24)))
    speed_index = 12

    elastic = True

    def _reference_rates(self, x) -> tuple:
        """The chain's length |d| and rate, and w = (e'.b1, e'.b2), at the reference."""
        self.ref[_chart.RF_LENGTH] = self.ref[_chart.RF_LENGTH_RATE] = 0.0
        z = self.psi(x)                  # with zero references: the values themselves
        self.length, self.length_rate = float(z[8]), float(z[23])
        self.ref[_chart.RF_LENGTH] = self.length
        self.ref[_chart.RF_LENGTH_RATE] = self.length_rate
        return (float(z[21]), float(z[22]))

    def characteristic_scales(self) -> np.ndarray:
        speed = max(1.0, math.sqrt(sum(v * v for v in self.v3)))
        return np.array([self.l2] * 3 + [1.0] * 5 + [self.l2] + [1.0] * 3 + [speed] * 3
                        + [1.0] * 8 + [speed])

    def report_values(self) -> np.ndarray:
        e = self.e
        riser = (math.atan2(e[0], e[2]), -math.asin(max(-1.0, min(1.0, e[1]))))
        return np.array([*self.r3, *euler_from_quat(self.q3), *riser, self.length,
                         *euler_from_quat(self.q1), *self.v3, *self.w3, *self.w1, *self.wr,
                         self.length_rate])


# -- the planar symmetry -------------------------------------------------------------------

def planar_symmetry(chart: Chart, air, rel_tol: float = 1e-9):
    """The reflection that maps the reference motion onto itself, if there is one.

    A state is planar when some vertical plane through the payload CM contains the riser,
    both body axes, both CM velocities and the air-mass velocities, and both angular
    velocities are normal to it; the bodies are symmetric about any plane through their
    axes (the parachute always, the payload when Ixx = Iyy). The reflection across that
    plane is then a symmetry of the frozen dynamics, and in the chart's coordinates it is
    an orthogonal involution S with S A = A S: its +1 space holds the in-plane motions,
    its -1 space the out-of-plane ones (and the spins). Tolerance: horizontal components
    normal to the plane below ``rel_tol`` times the largest one (the chart's scales).

    Returns ``(S, normal, axisymmetric)`` or None; ``axisymmetric`` is True when every
    vector is vertical (steady vertical descent), when any vertical plane would do and the
    E x-z plane is taken.
    """
    model = chart.model
    ix3, iy3, _ = model.i3
    x = chart.phi([0.0] * chart.n).tolist()
    R1, R3 = quat_to_dcm(chart.q1), quat_to_dcm(chart.q3)
    speed = float(chart.characteristic_scales()[chart.speed_index])
    # horizontal components of the in-plane vectors, each scaled to ~1
    vecs = [chart.e, (R1[2], R1[5], R1[8]), (R3[2], R3[5], R3[8])]
    vecs += [tuple(c / speed for c in v) for v in (x[7:10], x[20:23], air[0], air[1])]
    hv = np.array([v[:2] for v in vecs], dtype=float)
    w1e = np.array(R1).reshape(3, 3) @ np.array(chart.w1)
    w3e = np.array(R3).reshape(3, 3) @ np.array(chart.w3)
    if ix3 != iy3:
        return None
    size = float(np.max(np.abs(hv)))
    if size <= rel_tol:
        normal, axisymmetric = np.array([0.0, 1.0, 0.0]), True
    else:
        _, sv, vt = np.linalg.svd(hv)
        if sv.size > 1 and sv[1] > rel_tol * sv[0]:
            return None
        p = vt[0]
        normal, axisymmetric = np.array([-p[1], p[0], 0.0]), False
    # angular velocities must be normal to the plane (rad/s, scale 1)
    for w in (w1e, w3e):
        if np.linalg.norm(w - normal * (w @ normal)) > rel_tol:
            return None
    M = np.eye(3) - 2.0 * np.outer(normal, normal)
    Rb1, Rb3 = np.array(R1).reshape(3, 3), np.array(R3).reshape(3, 3)
    Mb1, Mb3 = Rb1.T @ M @ Rb1, Rb3.T @ M @ Rb3
    b = np.array([chart.b1, chart.b2])
    C = b @ M @ b.T
    S = np.zeros((chart.n, chart.n))
    kinds = {"pos": M, "rot3": -Mb3, "riser": C, "rot1": -Mb1, "axial": np.eye(1)}
    for kind, sl in chart.blocks:
        S[sl, sl] = kinds[kind]
    return S, normal, axisymmetric


# -- the Jacobian --------------------------------------------------------------------------

@dataclass
class Linearization:
    """A frozen-point linearization z' = A z in the chart's coordinates.

    Attributes
    ----------
    t : time of the reference state, s.
    x : reference state (26), see :mod:`chute_sim.dynamics`.
    air : held air-mass velocities ((w1), (w3)), E, m/s.
    A : Richardson-extrapolated Jacobian dg/dz (22 x 22), units of row/column coordinate
        per second.
    A_error : elementwise error estimate |A_delta - A_2delta| / 3, same units.
    A_delta, A_2delta : the two central-difference Jacobians.
    rate : g(0), the coordinates' rates at the reference (22).
    names : the coordinates (:data:`COORDINATE_NAMES`).
    steps : delta_j used per coordinate (coordinate units).
    scales : the characteristic scales ('scaled') or report values ('report').
    perturbation : 'scaled' or 'report'.
    chart : the :class:`Chart` (Phi, Psi, g).
    symmetry : (S, plane normal, axisymmetric) when the reference is planar, else None.
    """

    t: float
    x: np.ndarray
    air: tuple
    A: np.ndarray
    A_error: np.ndarray
    A_delta: np.ndarray
    A_2delta: np.ndarray
    rate: np.ndarray
    names: tuple
    steps: np.ndarray
    scales: np.ndarray
    perturbation: str
    chart: Chart = field(repr=False)
    symmetry: tuple | None = field(default=None, repr=False)

    def eig(self):
        """(eigenvalues, right vectors, left vectors) of A, LAPACK dgeev.

        When the reference is planar, A is split by the reflection into its in-plane and
        out-of-plane blocks first (see :func:`planar_symmetry`), so that repeated
        eigenvalues of the two planes keep separate eigenvectors.
        """
        S = None if self.symmetry is None else self.symmetry[0]
        return _modes.eigen(self.A, S)[:3]

    def modes(self, estimates: bool = True, **options) -> "_modes.ModeTable":
        """The mode table: eigenvalues, participation, names, error estimates.

        ``estimates=False`` leaves out the eigenvalue error estimates (the eigenvalues of
        A_delta and A_2delta): every mode is then ``resolved`` and its ``stable`` is the
        sign of sigma; eigenvalues, names and structural flags are the same.
        ``options`` go to :func:`chute_analysis.stability.modes.analyze` (tolerances).
        """
        plane = None
        S = None
        if self.symmetry is not None:
            S, normal, axisymmetric = self.symmetry
            plane = {"normal_E": [float(v) for v in normal], "axisymmetric": bool(axisymmetric)}
        return _modes.analyze(
            self.A, t=self.t, groups=self.chart.groups, symmetry=S,
            symmetry_groups=SYMMETRY_GROUPS,
            perturbed=(self.A_delta, self.A_2delta) if estimates else None, plane=plane,
            perturbation=self.perturbation, **options)


def jacobian(model, t: float, x, air, *, perturbation: str = "scaled",
             step: float | None = None) -> Linearization:
    """Frozen-point linearization of ``model`` at state ``x`` (26) with held ``air``.

    Parameters
    ----------
    model : :class:`chute_sim.dynamics.Model`.
    t : time, s (the model is autonomous; it is recorded).
    x : reference state, on the rigid manifold (as a run leaves it).
    air : ((w1x, w1y, w1z), (w3x, w3y, w3z)) air-mass velocities in E, m/s, held.
    perturbation : 'scaled' (delta_j = step * characteristic scale) or 'report'
        (1 % of the value, 0.01 where it is zero; ``step`` replaces the 1 %).
    step : relative step; default :data:`STEP` for 'scaled', 0.01 for 'report'.

    Returns
    -------
    :class:`Linearization`.
    """
    kind = getattr(model, "kind", "rigid")
    if kind == "rigid":
        chart = Chart(model, x)
    elif kind == "dynamic":
        chart = ElasticChart(model, x)
    else:
        raise ValueError(f"riser.elastic_model = {kind!r}: its riser lengths are held outside "
                         "the state (ELASTIC's averaged rates), so it has no frozen-point "
                         "Jacobian here; linearize the rigid or the dynamic elastic model")
    air = (tuple(float(v) for v in air[0]), tuple(float(v) for v in air[1]))
    N = chart.n
    if perturbation == "scaled":
        scales = chart.characteristic_scales()
        steps = (STEP if step is None else step) * scales
    elif perturbation == "report":
        scales = chart.report_values()
        rel = 0.01 if step is None else step
        steps = np.where(scales == 0.0, 0.01, rel * np.abs(scales))
    else:
        raise ValueError(f"perturbation = {perturbation!r} (must be 'scaled' or 'report')")
    G = np.empty((N, 4, N))                          # [column j, step, row i]
    arrays = model.arrays
    _chart.rates_at_steps(chart.ref, chart.elastic, np.asarray(steps, dtype=float),
                          _air6(air), arrays.p, arrays.curves, model.held_array, G)
    zero = np.zeros(N)
    inv = 1.0 / steps[:, None]
    a1 = ((G[:, 0] - G[:, 1]) * (0.5 * inv)).T
    a2 = ((G[:, 2] - G[:, 3]) * (0.25 * inv)).T
    A = (4.0 * a1 - a2) / 3.0
    sym = planar_symmetry(chart, air)
    return Linearization(
        t=float(t), x=np.array(x, dtype=float), air=air, A=A, A_error=np.abs(a1 - a2) / 3.0,
        A_delta=a1, A_2delta=a2, rate=chart.rate(t, zero, air), names=chart.names,
        steps=np.asarray(steps, dtype=float), scales=np.asarray(scales, dtype=float),
        perturbation=perturbation, chart=chart, symmetry=sym)
