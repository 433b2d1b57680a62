"""The barometer: static pressure and temperature at the sensor, with its grade's errors.

A barometer at ``position_m`` on the payload (payload frame) reads the US Standard
Atmosphere 1976 (:mod:`chute_env.atmosphere`) at its own altitude, plus its errors: the
pressure in Pa (sensor_msgs/FluidPressure on /chute/payload/baro) and the temperature in
degrees Celsius (sensor_msgs/Temperature on /chute/payload/temperature, as
Temperature.msg asks), both in frame ``baro``, each ``variance`` that of the errors about
the truth (white noise, bias instability, turn-on bias). The pressure is the ambient
static pressure: no static-port position error, no dynamic pressure.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from chute_common import messages as M
from chute_common.cdr_rows import split_rows
from chute_env import atmosphere

from chute_sim.sensors.noise import ErrorModel, ErrorProcess, sensor_generator
from chute_sim.sensors.readings import KELVIN_AT_0C, barometer_messages

__all__ = ["BarometerSpec", "Barometer", "FRAME", "PRESSURE_TOPIC", "TEMPERATURE_TOPIC"]

FRAME = "baro"
PRESSURE_TOPIC = "/chute/payload/baro"
TEMPERATURE_TOPIC = "/chute/payload/temperature"


@dataclass(frozen=True)
class BarometerSpec:
    """A barometer: rate (Hz), place on the payload (m), the pressure (Pa) and temperature
    (K) error models, the grade."""

    grade: str
    rate_hz: float
    position_m: tuple
    pressure: ErrorModel
    temperature: ErrorModel

    @property
    def period_s(self) -> float:
        return 1.0 / self.rate_hz


class Barometer:
    """A barometer of a run: its error processes, and its readings and messages."""

    name = "barometer"
    topics = (PRESSURE_TOPIC, TEMPERATURE_TOPIC)
    frame = FRAME

    def __init__(self, spec: BarometerSpec, seed: int):
        self.spec = spec
        self.pressure = ErrorProcess(spec.pressure, spec.period_s,
                                     sensor_generator(seed, "barometer.pressure"))
        self.temperature = ErrorProcess(spec.temperature, spec.period_s,
                                        sensor_generator(seed, "barometer.temperature"))
        self.pressure_variance = float(spec.pressure.variance(spec.period_s)[0])
        self.temperature_variance = float(spec.temperature.variance(spec.period_s)[0])
        self._r = np.array(spec.position_m, dtype=float)
        p_template, self._at = M.sensor_layout("fluid_pressure", FRAME,
                                               self.pressure_variance)
        t_template, t_at = M.sensor_layout("temperature", FRAME, self.temperature_variance)
        assert t_at == self._at                 # the same header, the value after it
        self._templates = (np.frombuffer(p_template, dtype=np.uint8),
                           np.frombuffer(t_template, dtype=np.uint8))

    def measure(self, altitude_m):
        """Readings (pressure Pa (n,), temperature K (n,)) at the sensor's altitudes (n,), m."""
        _, p, temp = atmosphere.properties(np.asarray(altitude_m, dtype=float))
        p = np.atleast_1d(p)
        temp = np.atleast_1d(temp)
        return (self.pressure.apply(p[:, None])[:, 0],
                self.temperature.apply(temp[:, None])[:, 0])

    def messages(self, t_s, pressure_Pa, temperature_K) -> tuple[list, list]:
        """(FluidPressure bytes, Temperature bytes) of readings at times t_s (n,)."""
        return self.pack(M.stamps_ns(np.asarray(t_s, dtype=float).reshape(-1)), pressure_Pa,
                         temperature_K)

    def pack(self, ns, pressure_Pa, temperature_K) -> tuple[list, list]:
        """(FluidPressure bytes, Temperature bytes) of readings stamped ns (n,) int64."""
        celsius = np.asarray(temperature_K, dtype=float) - KELVIN_AT_0C
        return (M.fluid_pressure_bytes_many(ns, FRAME, pressure_Pa, self.pressure_variance),
                M.temperature_bytes_many(ns, FRAME, celsius, self.temperature_variance))

    def items(self, bit: int, truth, mask, t, ns) -> list:
        """(topic, publication ns, stamp ns, bit, bytes) of the samples whose ``mask``
        (n,) has ``bit`` set, of a :class:`~chute_sim.sensors.truth.PayloadTruth` stamped
        ns (n,) (SensorSuite.messages): the pressures, then the temperatures; one compiled
        call, the bytes of :meth:`pack`. ValueError at an altitude out of the atmosphere's
        range, as :meth:`measure`."""
        n = len(ns)
        rows, press, temps, bad = barometer_messages(
            truth.table, mask, bit, ns, self._r, self.pressure.ahead(n),
            self.temperature.ahead(n), self.pressure.limit, self.temperature.limit,
            *self._templates, self._at)
        if len(rows) == 0 and bad != 0.0:
            atmosphere.properties(bad)          # raises, naming the altitude
        self.pressure.served(len(rows))
        self.temperature.served(len(rows))
        stamps = ns[rows].tolist()
        return ([(PRESSURE_TOPIC, k, k, bit, b) for k, b in zip(stamps, split_rows(press))]
                + [(TEMPERATURE_TOPIC, k, k, bit, b)
                   for k, b in zip(stamps, split_rows(temps))])
