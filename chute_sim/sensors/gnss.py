"""The GNSS receiver: the antenna's WGS 84 position, with its grade's errors and latency.

An antenna at ``position_m`` on the payload (payload frame) is fixed every 1 /
``rate_hz`` s. The receiver's error is added east, north and up on the site's tangent
plane (:mod:`chute_env.site`; per axis a slow Gauss-Markov part and a white part,
:mod:`chute_sim.sensors.noise`) and the erroneous point is converted to latitude,
longitude and height above the WGS 84 ellipsoid through the site's chart. The fix is
stamped with its measurement time and published ``latency_s`` later (the receiver's
computation and transport: a live subscriber gets it then, a bag logs it then). Before
``time_to_first_fix_s`` the receiver has no fix: status NO_FIX, position NaN, covariance
type unknown. The covariance is the errors' variance (diagonal, ENU, m^2:
COVARIANCE_TYPE_DIAGONAL_KNOWN); the service field says which constellations.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from chute_common import messages as M
from chute_common.cdr_rows import split_rows

from chute_sim.sensors.noise import ErrorModel, ErrorProcess, sensor_generator
from chute_sim.sensors.readings import fix_rows, gnss_messages

__all__ = ["GnssSpec", "Gnss", "FRAME", "TOPIC"]

FRAME = "gnss"
TOPIC = "/chute/payload/gnss"


@dataclass(frozen=True)
class GnssSpec:
    """A GNSS receiver: rate (Hz), latency (s), time to first fix (s), the antenna's place
    on the payload (m), the error model of (east, north, up) in m, the service bits."""

    grade: str
    rate_hz: float
    latency_s: float
    time_to_first_fix_s: float
    position_m: tuple
    error: ErrorModel
    service: int

    @property
    def period_s(self) -> float:
        return 1.0 / self.rate_hz


class Gnss:
    """A GNSS receiver of a run at a site: its error process, fixes and messages."""

    name = "gnss"
    topic = TOPIC
    frame = FRAME

    def __init__(self, spec: GnssSpec, site, seed: int):
        self.spec, self.site = spec, site
        self.error = ErrorProcess(spec.error, spec.period_s, sensor_generator(seed, "gnss"))
        self.covariance = tuple(np.diag(spec.error.variance(spec.period_s)).reshape(-1).tolist())
        self._r = np.array(spec.position_m, dtype=float)
        fix, self._at = M.sensor_layout("nav_sat_fix", FRAME, "fix", int(spec.service),
                                        self.covariance, "diagonal_known")
        no_fix, at = M.sensor_layout("nav_sat_fix", FRAME, "no_fix", int(spec.service),
                                     (0.0,) * 9, "unknown")
        assert at == self._at
        self._templates = tuple(np.frombuffer(b, dtype=np.uint8) for b in (fix, no_fix))
        self._latency_ns = M.to_ns(spec.latency_s)

    def measure(self, t_s, antenna_map):
        """Fixes of the antenna's true map positions (n, 3) at times t_s (n,):
        (latitude deg, longitude deg, ellipsoidal height m, has_fix) arrays (n,)."""
        p = np.ascontiguousarray(antenna_map, dtype=float).reshape(-1, 3)
        t = np.ascontiguousarray(t_s, dtype=float).reshape(-1)
        fixes, fix = fix_rows(t, p, self.error.draw(len(p)), self.site.chart,
                              self.spec.time_to_first_fix_s)
        return fixes[:, 0], fixes[:, 1], fixes[:, 2], fix

    def messages(self, t_s, lat, lon, h, fix) -> list:
        """(publication time ns, NavSatFix bytes) of fixes at measurement times t_s (n,):
        the stamp's ns plus the latency's."""
        return self.pack(M.stamps_ns(np.asarray(t_s, dtype=float).reshape(-1)), lat, lon, h,
                         fix)

    def items(self, bit: int, truth, mask, t, ns) -> list:
        """(topic, publication ns, stamp ns, bit, bytes) of the fixes at the samples whose
        ``mask`` (n,) has ``bit`` set, of a :class:`~chute_sim.sensors.truth.PayloadTruth`
        at times t (n,) stamped ns (SensorSuite.messages): one compiled call, the bytes of
        :meth:`pack`."""
        rows, out = gnss_messages(truth.table, mask, bit, t, ns, self._r,
                                  self.error.ahead(len(ns)), self.site.chart,
                                  self.spec.time_to_first_fix_s, *self._templates, self._at)
        self.error.served(len(rows))
        return [(TOPIC, k + self._latency_ns, k, bit, b)
                for k, b in zip(ns[rows].tolist(), split_rows(out))]

    def pack(self, ns, lat, lon, h, fix) -> list:
        """(publication time ns, NavSatFix bytes) of fixes stamped ns (n,) int64."""
        fix = np.asarray(fix, dtype=bool).reshape(-1)
        lat, lon, h = (np.asarray(v, dtype=float).reshape(-1) for v in (lat, lon, h))
        data = [None] * len(ns)
        service = self.spec.service
        for ok, status, cov, kind in ((True, "fix", self.covariance, "diagonal_known"),
                                      (False, "no_fix", (0.0,) * 9, "unknown")):
            rows = np.flatnonzero(fix == ok)
            if len(rows):
                packed = M.nav_sat_fix_bytes_many(ns[rows], FRAME, status, service, lat[rows],
                                                  lon[rows], h[rows], cov, kind)
                for r, b in zip(rows.tolist(), packed):
                    data[r] = b
        latency_ns = M.to_ns(self.spec.latency_s)
        return [(int(n) + latency_ns, b) for n, b in zip(ns.tolist(), data)]
