"""The environment's answer to a body pose: the air at that body, as messages.

Pure logic of the environment node (``chute_env.node``), also used by the batch
recorder so that batch and live bags carry the same environment messages.

A pose gives a body frame's origin and orientation in ``map``. The air is wanted at the
body's centre of pressure, ``cp_offset_m`` along the frame's +z axis from the origin:
0 for the canopy (its frame origin is its CP) and -L4 for the payload (its origin is
its CM; L4 runs toward the engine, i.e. down its ROS z axis). Stamps are copied from
the pose, so a lockstep dynamics can match answer to request.
"""
from __future__ import annotations

from chute_common import messages as M

__all__ = ["EnvironmentResponder", "WIND", "WIND_CANOPY", "GUST", "ATMOSPHERE", "UNKNOWN_COV"]

WIND = "/chute/env/wind"
WIND_CANOPY = "/chute/env/wind/canopy"
GUST = "/chute/env/gust"
ATMOSPHERE = "/chute/env/atmosphere"
ATMOSPHERE_NAMES = ("density", "pressure", "temperature")

# Twist covariance: the linear block is not estimated by the model (a modelled wind has
# no uncertainty to report), the angular part is unused: -1 marks "unknown", as in the
# mavros wind estimate, so a live estimator can replace this source.
UNKNOWN_COV = tuple(-1.0 if i in (0, 7, 14, 21, 28, 35) else 0.0 for i in range(36))


def _z_axis(q_xyzw):
    x, y, z, w = q_xyzw
    return (2.0 * (x * z + w * y), 2.0 * (y * z - w * x), 1.0 - 2.0 * (x * x + y * y))


class EnvironmentResponder:
    """Air-mass velocity, gust and atmosphere at the bodies of a run.

    Parameters
    ----------
    air_mass : :class:`chute_env.airmass.AirMass`.
    payload_cp_offset_m : payload CP along its frame's +z, m (-L4); 0 if the air data are
        taken at the payload CM (the report's choice).
    frame_id : world frame of the poses and of the answers.
    """

    def __init__(self, air_mass, payload_cp_offset_m: float = 0.0, frame_id: str = "map"):
        self.air_mass = air_mass
        self.payload_offset = float(payload_cp_offset_m)
        self.frame_id = frame_id
        # every answer's layout, built once: a pose's answers cost their numbers only
        self._twist = M.twist_layout(frame_id, UNKNOWN_COV)
        self._vector3 = M.vector3_layout(frame_id)
        self._atmosphere = M.joint_state_layout(ATMOSPHERE_NAMES, len(ATMOSPHERE_NAMES))

    def point(self, position, q_xyzw, offset: float):
        if offset == 0.0:
            return tuple(float(v) for v in position)
        z = _z_axis(q_xyzw)
        return tuple(float(position[i]) + offset * z[i] for i in range(3))

    def canopy_air(self, t: float, position, q_xyzw) -> tuple:
        """The wind at the canopy CP for a canopy pose, map ENU m/s."""
        p = self.point(position, q_xyzw, 0.0)
        return self.air_mass.velocity_at(*p, t)

    def payload_point(self, position, q_xyzw) -> tuple:
        """The payload CP for a payload pose, map ENU m."""
        return self.point(position, q_xyzw, self.payload_offset)

    def payload_wind(self, t: float, p) -> tuple:
        """(wind, gust) at the payload CP p (map ENU m) at time t (s), m/s."""
        w = self.air_mass.velocity_at(*p, t)
        gust = self.air_mass.gust
        g = gust.velocity_at(p[2], t) if gust is not None else (0.0, 0.0, 0.0)
        return w, tuple(float(v) for v in g)

    def payload_air(self, t: float, position, q_xyzw) -> tuple:
        """(wind m/s, gust m/s, (density kg/m^3, pressure Pa, temperature K)) at the
        payload CP for a payload pose, map ENU."""
        p = self.payload_point(position, q_xyzw)
        w, g = self.payload_wind(t, p)
        return w, g, self.air_mass.atmosphere_at(p[2])

    def canopy(self, t: float, position, q_xyzw) -> list:
        """(topic, bytes) answering a canopy pose: the wind at the canopy CP."""
        w = self.canopy_air(t, position, q_xyzw)
        return [(WIND_CANOPY, M.stamped_bytes(self._twist, t, (0, (*w, 0.0, 0.0, 0.0))))]

    def payload(self, t: float, position, q_xyzw) -> list:
        """(topic, bytes) answering a payload pose: wind, gust and atmosphere at its CP."""
        w, g, (rho, pres, temp) = self.payload_air(t, position, q_xyzw)
        return [
            (WIND, M.stamped_bytes(self._twist, t, (0, (*w, 0.0, 0.0, 0.0)))),
            (GUST, M.stamped_bytes(self._vector3, t, (0, g))),
            (ATMOSPHERE, M.stamped_bytes(self._atmosphere, t, (0, (rho, pres, temp)))),
        ]
