"""The site: where on the Earth the flat ``map`` frame lies, and the surface a run ends on.

The model's world is flat (the report's "assumed flat earth", NASA CR-120326 p. 19). A
site places it: the map origin at (``latitude_deg``, ``longitude_deg``) on mean sea
level, map +x at the true heading ``heading_of_x_deg`` (clockwise from north; 90, the
default, makes ``map`` east-north-up as REP-103 asks) and +y 90 deg to its left, z up.
The surface is ``ground_elevation_m`` above mean sea level, water or ground
(``surface``): a run ends when the payload's lower end reaches it.

The map is a chart of the WGS 84 ellipsoid (:mod:`chute_common.geodesy`): a map point's
horizontal coordinates are east and north on the plane tangent to the ellipsoid at the
origin, and its latitude and longitude are those of the ellipsoid normal through that
point of the plane; its z is its height above mean sea level, as in the atmosphere
model. Mean sea level lies ``geoid_height_m`` above the ellipsoid at the site (the geoid
undulation, e.g. from EGM2008; 0 by default), so a GNSS receiver's ellipsoidal height is
z + geoid_height_m. Within 20 km of the origin the chart's horizontal scale differs from
the ellipsoid's by under 5 ppm (the tangent plane's departure, (d/R)^2 / 2).

Default site (an assumption, not the report's: CR-120326 names no coordinates, only
"water impact" after the descent): the Space Shuttle SRB recovery area, "a square of
about 6 by 9 nautical miles located about 140 nautical miles downrange from the launch
pad" (NASA Facts FS-1999-07-19-KSC, Space Shuttle Solid Rocket Booster Retrieval Ships),
taken due east (the design reference mission's 90 deg launch azimuth) of Launch Complex
39 (28.608389 N, 80.604333 W): the WGS 84 geodesic of 140 nmi = 259.28 km east from there
ends at 28.5825 N, 77.9537 W (Vincenty's direct formula), at sea level on water.
"""
from __future__ import annotations

import functools
import math
from dataclasses import asdict, dataclass

import numpy as np

from chute_common import geodesy as G
from chute_common.jit import jit

__all__ = ["Site", "DEFAULT_SITE", "SURFACES", "geodetic_of_map"]

# Site.chart: the map's axes (east, north) of map +x, the origin on the ellipsoid in
# ECEF (m), the rotation ECEF -> ENU there (rows east, north, up), the geoid height (m)
CH_AXES, CH_ORIGIN, CH_ROTATION, CH_GEOID, N_CHART = 0, 2, 5, 14, 15


@jit
def geodetic_of_map(chart, x, y, z):
    """(latitude deg, longitude deg, height above the ellipsoid m) of one map point (m),
    from a site's :attr:`Site.chart`: its east and north on the tangent plane, that point
    of the plane in ECEF, the ellipsoid normal through it."""
    s, c = chart[CH_AXES], chart[CH_AXES + 1]
    e = x * s - y * c
    n = x * c + y * s
    r = CH_ROTATION                     # ECEF = origin + rotation^T (east, north, up = 0)
    px = chart[CH_ORIGIN] + (chart[r] * e + chart[r + 3] * n + chart[r + 6] * 0.0)
    py = chart[CH_ORIGIN + 1] + (chart[r + 1] * e + chart[r + 4] * n + chart[r + 7] * 0.0)
    pz = chart[CH_ORIGIN + 2] + (chart[r + 2] * e + chart[r + 5] * n + chart[r + 8] * 0.0)
    lat, lon, _ = G.ecef_to_geodetic_one(px, py, pz)
    return lat, lon, z + chart[CH_GEOID]


@jit
def _geodetic_rows(chart, x, y, z):
    n = x.shape[0]
    lat, lon, h = np.empty(n), np.empty(n), np.empty(n)
    for k in range(n):
        a, b, c = geodetic_of_map(chart, x[k], y[k], z[k])
        lat[k], lon[k], h[k] = a, b, c
    return lat, lon, h

SURFACES = ("water", "ground")


@dataclass(frozen=True)
class Site:
    """A site: the map origin's geodetic position, map +x's heading, the surface."""

    latitude_deg: float = 28.5825          # SRB recovery area, see the module docstring
    longitude_deg: float = -77.9537
    ground_elevation_m: float = 0.0        # surface height above mean sea level, m
    heading_of_x_deg: float = 90.0         # true heading of map +x, deg clockwise from north
    geoid_height_m: float = 0.0            # mean sea level above the WGS 84 ellipsoid, m
    surface: str = "water"                 # water | ground

    # -- the schema ------------------------------------------------------------------
    @classmethod
    def from_section(cls, sec) -> "Site":
        """The ``site:`` section of a scenario (a :class:`chute_common.scenario_file.Section`),
        every key checked; absent keys take the default site's values."""
        d = cls()
        site = cls(
            latitude_deg=sec.number("latitude_deg", d.latitude_deg, min=-89.0, max=89.0),
            longitude_deg=sec.number("longitude_deg", d.longitude_deg, min=-180.0, max=180.0),
            ground_elevation_m=sec.number("ground_elevation_m", d.ground_elevation_m,
                                          min=-450.0, max=9000.0),
            heading_of_x_deg=sec.number("heading_of_x_deg", d.heading_of_x_deg, min=0.0,
                                        max=360.0),
            geoid_height_m=sec.number("geoid_height_m", d.geoid_height_m, min=-110.0,
                                      max=90.0),
            surface=sec.string("surface", d.surface, choices=SURFACES))
        sec.finish()
        return site

    def resolved(self) -> dict:
        return asdict(self)

    # -- map <-> east/north ----------------------------------------------------------
    def _axes(self):
        h = math.radians(self.heading_of_x_deg)
        # map +x points to (east, north) = (sin h, cos h); map +y 90 deg to its left
        return math.sin(h), math.cos(h)

    def east_north(self, x_m, y_m):
        """(east, north), m, on the tangent plane, of map (x, y), m."""
        s, c = self._axes()
        x, y = np.asarray(x_m, dtype=float), np.asarray(y_m, dtype=float)
        return x * s - y * c, x * c + y * s

    def map_xy(self, east_m, north_m):
        """Map (x, y), m, of (east, north), m, on the tangent plane."""
        s, c = self._axes()
        e, n = np.asarray(east_m, dtype=float), np.asarray(north_m, dtype=float)
        return e * s + n * c, -e * c + n * s

    def enu_vector(self, v_map):
        """A map vector (..., 3) as east, north, up components (..., 3)."""
        v = np.asarray(v_map, dtype=float)
        e, n = self.east_north(v[..., 0], v[..., 1])
        return np.stack([e, n, v[..., 2]], axis=-1)

    # -- map <-> geodetic ------------------------------------------------------------
    @functools.cached_property
    def chart(self) -> np.ndarray:
        """The map's chart for the compiled :func:`geodetic_of_map` (N_CHART,): map +x's
        (east, north), the origin in ECEF (m), the rotation ECEF -> ENU there (row
        major), the geoid height (m)."""
        out = np.empty(N_CHART)
        out[CH_AXES:CH_AXES + 2] = self._axes()
        out[CH_ORIGIN:CH_ORIGIN + 3] = G.geodetic_to_ecef(self.latitude_deg,
                                                          self.longitude_deg,
                                                          self.geoid_height_m)
        out[CH_ROTATION:CH_ROTATION + 9] = G.enu_rotation(self.latitude_deg,
                                                          self.longitude_deg).reshape(-1)
        out[CH_GEOID] = self.geoid_height_m
        return out

    def geodetic(self, x_m, y_m, z_m):
        """(latitude deg, longitude deg, height above the ellipsoid m) of map points
        (:func:`geodetic_of_map`); arrays broadcast."""
        return G.over_points(_geodetic_rows, x_m, y_m, z_m, self.chart)

    def map_point(self, lat_deg, lon_deg, h_m):
        """Map (x, y, z), m, of geodetic points (the inverse of :meth:`geodetic`): the
        point of the tangent plane on the ellipsoid normal at (lat, lon)."""
        lat0, lon0, h0 = self.latitude_deg, self.longitude_deg, self.geoid_height_m
        up0 = G.enu_rotation(lat0, lon0)[2]
        foot = np.array(G.geodetic_to_ecef(lat_deg, lon_deg, 0.0))
        normal = np.array(G.geodetic_to_ecef(lat_deg, lon_deg, 1.0)) - foot
        origin = np.array(G.geodetic_to_ecef(lat0, lon0, h0))
        rel = foot - origin.reshape((3,) + (1,) * (foot.ndim - 1))
        # the height along the normal at which the point is on the plane (up = 0)
        s = -np.tensordot(up0, rel, axes=1) / np.tensordot(up0, normal, axes=1)
        e, n, _ = G.ecef_to_enu(*(foot + s * normal), lat0, lon0, h0)
        x, y = self.map_xy(e, n)
        return x, y, np.asarray(h_m, dtype=float) - h0


DEFAULT_SITE = Site()
"""The SRB recovery area at sea level, on water (see the module docstring)."""
