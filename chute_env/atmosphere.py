"""US Standard Atmosphere 1976 from -5 km to 86 km geometric altitude.

The standard defines temperature as piecewise linear in geopotential altitude H over
seven layers up to H = 84.852 km (Z = 86 km geometric), with the hydrostatic equation
and the ideal gas law giving pressure and density. Geometric altitude Z converts to
geopotential with H = r0 Z / (r0 + Z), r0 = 6 356 766 m.

``temperature`` here is the molecular-scale temperature T_M. It equals the kinetic
temperature below 80 km; above, the kinetic temperature is lower by the factor M/M0 of
the standard's Table 8 (at most 0.042 %, at 86 km). Density and pressure are exact
either way (rho = P M0 / (R* T_M)), and so is the speed of sound, which the standard
defines with T_M.

The report's own density model is not legible in the OCR; the reference (section 7.3)
uses the 1962 troposphere formula rho = 1.22500 (1 - 2.25577e-5 h)^4.2559, which is
this model below 11 km when h is geopotential altitude.

Two paths: :func:`density_kernel`, the compiled scalar the right-hand side calls (NaN
outside the range; :func:`density` is the same kernel for Python callers, raising
ValueError there), and :func:`properties`, vectorised with numpy, which refuses
altitudes outside the range.
"""
from __future__ import annotations

import math

import numpy as np

from chute_common.jit import jit

__all__ = ["Z_MIN_M", "Z_MAX_M", "R0_M", "density", "density_kernel", "properties",
           "speed_of_sound", "geopotential_altitude", "properties_at", "properties_one"]

# Defining constants, USSA 1976 Table 2.
G0 = 9.80665             # m/s^2, standard sea-level gravity
R_STAR = 8.31432e3       # N m / (kmol K), gas constant as the standard defines it
M0 = 28.9644             # kg/kmol, sea-level mean molecular weight
GAMMA = 1.40             # ratio of specific heats
R0_M = 6356766.0         # m, effective earth radius for the geopotential conversion
T0_K = 288.15            # K, sea-level temperature
P0_PA = 101325.0         # Pa, sea-level pressure

Z_MIN_M = -5000.0        # m, lowest geometric altitude of the standard's tables
Z_MAX_M = 86000.0        # m, top of the seven-layer model (H = 84.852 km)

# Layer base geopotential altitude (m) and temperature gradient (K/m), USSA 1976 Table 4.
_H_BASE = (0.0, 11000.0, 20000.0, 32000.0, 47000.0, 51000.0, 71000.0)
_LAPSE = (-6.5e-3, 0.0, 1.0e-3, 2.8e-3, 0.0, -2.8e-3, -2.0e-3)

_GMR = G0 * M0 / R_STAR  # K/m, hydrostatic constant g0 M0 / R*


def _layer_bases() -> tuple[tuple[float, ...], tuple[float, ...], tuple[float, ...]]:
    """Base temperature, pressure and density of each layer, integrated upward."""
    t_base, p_base, rho_base = [T0_K], [P0_PA], []
    for i in range(len(_H_BASE)):
        t, p = t_base[i], p_base[i]
        rho_base.append(p * M0 / (R_STAR * t))
        if i + 1 == len(_H_BASE):
            break
        dh = _H_BASE[i + 1] - _H_BASE[i]
        lapse = _LAPSE[i]
        if lapse == 0.0:
            p_next, t_next = p * math.exp(-_GMR * dh / t), t
        else:
            t_next = t + lapse * dh
            p_next = p * (t / t_next) ** (_GMR / lapse)
        t_base.append(t_next)
        p_base.append(p_next)
    return tuple(t_base), tuple(p_base), tuple(rho_base)


_T_BASE, _P_BASE, _RHO_BASE = _layer_bases()

# Scalar-path constants: per layer (H_base, T_base, lapse, rho_base, exponent), where the
# density exponent is -(1 + g0 M0 / (R* L)) for a gradient layer and -g0 M0 / (R* T_b)
# per metre for an isothermal one.
_SCALAR_LAYERS = tuple(
    (_H_BASE[i], _T_BASE[i], _LAPSE[i], _RHO_BASE[i],
     -(1.0 + _GMR / _LAPSE[i]) if _LAPSE[i] != 0.0 else -_GMR / _T_BASE[i])
    for i in range(len(_H_BASE)))
# Troposphere fast path: rho = rho0 (1 - k H)^n, k = 6.5e-3 / 288.15 per metre.
_TROPO_K = -_LAPSE[0] / T0_K
_TROPO_N = _SCALAR_LAYERS[0][4]
_RHO0 = _RHO_BASE[0]
_Z_TROPO_TOP = R0_M * _H_BASE[1] / (R0_M - _H_BASE[1])   # m geometric, 11 019.1 m

_H_BASE_ARR = np.array(_H_BASE)
_T_BASE_ARR = np.array(_T_BASE)
_P_BASE_ARR = np.array(_P_BASE)
_LAPSE_ARR = np.array(_LAPSE)


def _out_of_range(h_m: float) -> ValueError:
    return ValueError(f"altitude h_m = {h_m!r} m is outside the US Standard Atmosphere 1976 "
                      f"range {Z_MIN_M:g} m to {Z_MAX_M:g} m geometric")


def geopotential_altitude(h_m):
    """Geopotential altitude H = r0 h / (r0 + h), m, of geometric altitude ``h_m`` (m)."""
    return R0_M * h_m / (R0_M + h_m)


# The scalar path's layer table as arrays (numba freezes global arrays as constants).
_S_H_BASE = np.array([layer[0] for layer in _SCALAR_LAYERS])
_S_T_BASE = np.array([layer[1] for layer in _SCALAR_LAYERS])
_S_LAPSE = np.array([layer[2] for layer in _SCALAR_LAYERS])
_S_RHO_BASE = np.array([layer[3] for layer in _SCALAR_LAYERS])
_S_EXPONENT = np.array([layer[4] for layer in _SCALAR_LAYERS])


@jit
def density_kernel(h_m: float) -> float:
    """Air density at geometric altitude ``h_m`` (m), kg/m^3; NaN outside -5 km to 86 km
    (or for NaN), so that a run leaving the standard's range shows as non-finite."""
    if Z_MIN_M <= h_m < _Z_TROPO_TOP:
        return _RHO0 * (1.0 - _TROPO_K * (R0_M * h_m / (R0_M + h_m))) ** _TROPO_N
    if not (_Z_TROPO_TOP <= h_m <= Z_MAX_M):
        return math.nan
    big_h = R0_M * h_m / (R0_M + h_m)
    i = 1
    for j in range(2, _S_H_BASE.shape[0]):
        if big_h < _S_H_BASE[j]:
            break
        i = j
    n = _S_EXPONENT[i]
    if _S_LAPSE[i] == 0.0:
        return _S_RHO_BASE[i] * math.exp(n * (big_h - _S_H_BASE[i]))
    return _S_RHO_BASE[i] * (1.0 + _S_LAPSE[i] * (big_h - _S_H_BASE[i]) / _S_T_BASE[i]) ** n


def density(h_m: float) -> float:
    """Air density at geometric altitude ``h_m`` (m), kg/m^3 (:func:`density_kernel`).

    Raises ValueError outside -5 km to 86 km (or for NaN).
    """
    rho = density_kernel(float(h_m))
    if rho != rho:
        raise _out_of_range(h_m)
    return rho


def properties(h_m):
    """Density, pressure and temperature at geometric altitude(s) ``h_m`` (m).

    Parameters
    ----------
    h_m : float or array_like
        Geometric altitude above sea level, m, within -5 km to 86 km.

    Returns
    -------
    rho : ndarray (a float64 for a scalar altitude)
        Density, kg/m^3.
    p : ndarray
        Pressure, Pa.
    T : ndarray
        Temperature (molecular-scale, see the module notes), K.

    Raises ValueError naming the first altitude outside the range (or NaN). Computed by
    :func:`properties_rows` (compiled: a barometer's few samples a step cost numpy's
    per-call overhead, not arithmetic).
    """
    h = np.asarray(h_m, dtype=float)
    flat = h.reshape(-1)
    if flat.size and not (Z_MIN_M <= flat.min() and flat.max() <= Z_MAX_M):    # NaN too
        bad = ~((flat >= Z_MIN_M) & (flat <= Z_MAX_M))
        raise _out_of_range(float(flat[bad][0]))
    rho, p, temp = properties_rows(np.ascontiguousarray(flat))
    if h.ndim == 0:
        return rho[0], p[0], temp[0]
    return rho.reshape(h.shape), p.reshape(h.shape), temp.reshape(h.shape)


@jit
def properties_one(h):
    """(density kg/m^3, pressure Pa, temperature K) at one geometric altitude h, m, within
    the standard's range: its layer's base plus its lapse (or the isothermal exponential),
    the operations and their order of the table's numpy form."""
    big_h = R0_M * h / (R0_M + h)
    i = 0
    for j in range(1, _H_BASE_ARR.shape[0]):
        if _H_BASE_ARR[j] <= big_h:
            i = j
    h_b, t_b, p_b, lapse = _H_BASE_ARR[i], _T_BASE_ARR[i], _P_BASE_ARR[i], _LAPSE_ARR[i]
    t = t_b + lapse * (big_h - h_b)
    if lapse == 0.0:
        pk = p_b * math.exp(-_GMR * (big_h - h_b) / t_b)
    else:
        pk = p_b * (t_b / t) ** (_GMR / lapse)
    return pk * M0 / (R_STAR * t), pk, t


@jit
def properties_rows(h):
    """:func:`properties_one` of each altitude h (n,), m: (density, pressure, temperature)
    arrays."""
    n = h.shape[0]
    rho, p, temp = np.empty(n), np.empty(n), np.empty(n)
    for k in range(n):
        rho[k], p[k], temp[k] = properties_one(h[k])
    return rho, p, temp


def properties_at(h_m: float) -> tuple:
    """:func:`properties` of one altitude (m) as floats (rho, p, T): one compiled call, for
    the environment node's answer to each pose. ValueError outside the range (or NaN)."""
    h = float(h_m)
    if not Z_MIN_M <= h <= Z_MAX_M:
        raise _out_of_range(h)
    return properties_one(h)


def speed_of_sound(temperature_k):
    """Speed of sound, m/s, at (molecular-scale) temperature ``temperature_k`` (K).

    a = sqrt(gamma R* T_M / M0), the standard's definition (with T_M, not the kinetic T).
    """
    return np.sqrt(GAMMA * R_STAR * np.asarray(temperature_k, dtype=float) / M0)
