"""A run's sensors together: their sample clock and their messages from sampled states.

The run loop samples the model at every sensor's times (:mod:`.sampling`) and hands the
samples here: times (n,), which sensors each is for (bit k = the k-th of
:attr:`SensorSuite.names`), states (n, 26), derivatives (n, 26) and the payload's
specific forces (n, 3, report body axes). Each sensor takes its own samples, adds its
errors and builds its messages; the result is every message with its topic and the time
it is published (its stamp, plus the GNSS latency), in time order. The batch recorder and
the dynamics node call the same :meth:`SensorSuite.messages`, so their bytes agree, and
the messages and their order do not depend on how the samples are split into calls.
"""
from __future__ import annotations

import numpy as np

from chute_common import messages as M

from chute_sim.sensors.barometer import Barometer
from chute_sim.sensors.gnss import Gnss
from chute_sim.sensors.imu import Imu
from chute_sim.sensors.truth import payload_truth

__all__ = ["SensorSuite", "TOPICS"]

TOPICS = {  # topic -> (type, the sensor that publishes it)
    "/chute/payload/imu": ("sensor_msgs/msg/Imu", "imu"),
    "/chute/payload/baro": ("sensor_msgs/msg/FluidPressure", "barometer"),
    "/chute/payload/temperature": ("sensor_msgs/msg/Temperature", "barometer"),
    "/chute/payload/gnss": ("sensor_msgs/msg/NavSatFix", "gnss"),
}


class SensorSuite:
    """The sensors of a run (a :class:`~chute_sim.sensors.settings.SensorSettings`) at a
    site (:class:`chute_env.site.Site`)."""

    def __init__(self, settings, site):
        self.settings, self.site = settings, site
        self.sensors = []
        for name, spec in settings.enabled:
            if name == "imu":
                self.sensors.append(Imu(spec, settings.seed))
            elif name == "barometer":
                self.sensors.append(Barometer(spec, settings.seed))
            else:
                self.sensors.append(Gnss(spec, site, settings.seed))
        self.names = tuple(s.name for s in self.sensors)
        self.rates_hz = np.array([s.spec.rate_hz for s in self.sensors], dtype=float)

    @property
    def topics(self) -> dict:
        """{topic: type} of the sensors that are on."""
        return {t: typ for t, (typ, who) in TOPICS.items() if who in self.names}

    def static_frames(self) -> list:
        """(frame, position on the payload m) of each sensor, for /tf_static."""
        return [(s.frame, s.spec.position_m) for s in self.sensors]

    def messages(self, t_s, mask, X, XDOT, specific_force) -> list:
        """[(topic, publication time ns, bytes)] of the samples, in publication order."""
        t_s = np.ascontiguousarray(t_s, dtype=float).reshape(-1)
        mask = np.ascontiguousarray(mask, dtype=np.int64).reshape(-1)
        if not len(t_s):
            return []
        truth = payload_truth(X, XDOT, specific_force)
        ns = M.stamps_ns(t_s)
        items = []
        for bit, sensor in enumerate(self.sensors):
            items += sensor.items(bit, truth, mask, t_s, ns)
        # publication time, then the sample's time (a late GNSS fix before the IMU sample
        # published with it), then the sensor; stable, so a sensor's own order is kept. The
        # order is the same whichever stretches of the run the samples come in.
        items.sort(key=lambda it: it[1:4])
        return [(topic, n, b) for topic, n, _, _, b in items]
