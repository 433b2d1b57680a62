"""WGS 84 geodesy: geodetic <-> ECEF <-> local east-north-up, in metres and degrees.

The ellipsoid is WGS 84 as NIMA TR8350.2 (3rd ed., 2000) defines it: semi-major axis
a = 6 378 137 m, flattening 1/f = 298.257 223 563. Geodetic coordinates are latitude and
longitude (deg, north and east positive) and height above the ellipsoid h (m); ECEF is
the Earth-centred, Earth-fixed frame (x through latitude 0, longitude 0; z through the
north pole), m; ENU is east, north, up at an origin on or above the ellipsoid, m, with
"up" along the ellipsoid's normal there.

:func:`ecef_to_geodetic` is the closed form of H. Vermeille, "Direct transformation
from geocentric coordinates to geodetic coordinates", Journal of Geodesy 76 (2002)
451-454: exact (no iteration) for every point farther than ~43 km from the Earth's
centre. The tests check it against an independent formulation (the fixed-point
iteration on the latitude) and against the ellipsoid's own test points.
"""
from __future__ import annotations

import math

import numpy as np

from chute_common.jit import jit

__all__ = ["A_M", "F", "B_M", "E2", "geodetic_to_ecef", "ecef_to_geodetic",
           "ecef_to_geodetic_one", "over_points", "enu_rotation", "ecef_to_enu", "enu_to_ecef",
           "radii_of_curvature"]

A_M = 6378137.0                      # m, semi-major axis (TR8350.2 Table 3.1)
F = 1.0 / 298.257223563              # flattening
B_M = A_M * (1.0 - F)                # m, semi-minor axis, 6 356 752.3142 m
E2 = F * (2.0 - F)                   # first eccentricity squared, 6.694 379 990 14e-3
_DEG_PER_RAD = 180.0 / math.pi       # np.degrees' factor


def geodetic_to_ecef(lat_deg, lon_deg, h_m):
    """ECEF (x, y, z), m, of latitude, longitude (deg) and ellipsoidal height h (m).

    Arrays broadcast; each output has their common shape.
    """
    lat, lon = np.radians(lat_deg), np.radians(lon_deg)
    h = np.asarray(h_m, dtype=float)
    s, c = np.sin(lat), np.cos(lat)
    n = A_M / np.sqrt(1.0 - E2 * s * s)          # prime-vertical radius of curvature
    return ((n + h) * c * np.cos(lon), (n + h) * c * np.sin(lon), (n * (1.0 - E2) + h) * s)


@jit
def ecef_to_geodetic_one(x, y, z):
    """(latitude deg, longitude deg, ellipsoidal height m) of one ECEF point (m):
    Vermeille's (2002) closed form."""
    e4 = E2 * E2
    rho2 = x * x + y * y
    rho = math.sqrt(rho2)
    p = rho2 / (A_M * A_M)
    q = (1.0 - E2) * z * z / (A_M * A_M)
    r = (p + q - e4) / 6.0
    s = e4 * p * q / (4.0 * r ** 3)
    t = np.cbrt(1.0 + s + math.sqrt(s * (2.0 + s)))
    u = r * (1.0 + t + 1.0 / t)
    v = math.sqrt(u * u + e4 * q)
    w = E2 * (u + v - q) / (2.0 * v)
    k = math.sqrt(u + v + w * w) - w
    d = k * rho / (k + E2)
    dz = math.sqrt(d * d + z * z)
    lat = 2.0 * math.atan2(z, d + dz)
    h = (k + E2 - 1.0) / k * dz
    lon = math.atan2(y, x)
    return lat * _DEG_PER_RAD, lon * _DEG_PER_RAD, h


@jit
def _ecef_to_geodetic_rows(x, y, z):
    n = x.shape[0]
    lat, lon, h = np.empty(n), np.empty(n), np.empty(n)
    for k in range(n):
        a, b, c = ecef_to_geodetic_one(x[k], y[k], z[k])
        lat[k], lon[k], h[k] = a, b, c
    return lat, lon, h


def over_points(kernel, x_m, y_m, z_m, *before):
    """``kernel(*before, x, y, z)`` -> three (n,) arrays, for broadcast points (m): the
    results in the points' shape, scalars for scalar points."""
    x, y, z = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (x_m, y_m, z_m)))
    shape = x.shape
    a, b, c = kernel(*before, *(np.ascontiguousarray(v).reshape(-1) for v in (x, y, z)))
    if not shape:
        return a[0], b[0], c[0]
    return a.reshape(shape), b.reshape(shape), c.reshape(shape)


def ecef_to_geodetic(x_m, y_m, z_m):
    """Latitude, longitude (deg) and ellipsoidal height (m) of ECEF points (m).

    Vermeille's (2002) closed form (:func:`ecef_to_geodetic_one`); arrays broadcast.
    """
    return over_points(_ecef_to_geodetic_rows, x_m, y_m, z_m)


def enu_rotation(lat_deg: float, lon_deg: float) -> np.ndarray:
    """The 3x3 rotation taking ECEF vectors to ENU at (lat, lon): rows east, north, up."""
    lat, lon = math.radians(lat_deg), math.radians(lon_deg)
    sl, cl, so, co = math.sin(lat), math.cos(lat), math.sin(lon), math.cos(lon)
    return np.array([[-so, co, 0.0],
                     [-sl * co, -sl * so, cl],
                     [cl * co, cl * so, sl]])


def ecef_to_enu(x_m, y_m, z_m, lat0_deg: float, lon0_deg: float, h0_m: float):
    """East, north, up (m) of ECEF points relative to the origin (lat0, lon0, h0)."""
    x0, y0, z0 = geodetic_to_ecef(lat0_deg, lon0_deg, h0_m)
    d = np.stack(np.broadcast_arrays(np.asarray(x_m, dtype=float) - x0,
                                     np.asarray(y_m, dtype=float) - y0,
                                     np.asarray(z_m, dtype=float) - z0))
    e, n, u = np.tensordot(enu_rotation(lat0_deg, lon0_deg), d, axes=1)
    return e, n, u


def enu_to_ecef(e_m, n_m, u_m, lat0_deg: float, lon0_deg: float, h0_m: float):
    """ECEF (m) of points given east, north, up (m) from the origin (lat0, lon0, h0)."""
    x0, y0, z0 = geodetic_to_ecef(lat0_deg, lon0_deg, h0_m)
    d = np.stack(np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (e_m, n_m, u_m))))
    dx, dy, dz = np.tensordot(enu_rotation(lat0_deg, lon0_deg).T, d, axes=1)
    return x0 + dx, y0 + dy, z0 + dz


def radii_of_curvature(lat_deg: float) -> tuple[float, float]:
    """(meridian M, prime vertical N) radii of curvature at a latitude, m: a metre north is
    1/M rad of latitude, a metre east 1/(N cos lat) rad of longitude."""
    s = math.sin(math.radians(lat_deg))
    w2 = 1.0 - E2 * s * s
    return A_M * (1.0 - E2) / w2 ** 1.5, A_M / math.sqrt(w2)
