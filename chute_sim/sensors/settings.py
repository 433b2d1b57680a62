"""The scenario's ``sensors:`` section: each sensor's grade, rate, place and errors, checked.

Every key is optional. A sensor's ``grade`` (:mod:`chute_sim.sensors.grades`) gives the
defaults of its error keys; any key given overrides the grade's value. IMU error keys take
one number (every axis) or three (x, y, z of the payload frame). Rates are Hz, at most the
grade's (a part's output data rate) and at most :data:`MAX_RATE_HZ`; the run samples the
model's state at each sensor's own times, independent of the output interval and the
integration step (docs/sensors.md).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from chute_sim.sensors import grades as GR
from chute_sim.sensors.barometer import BarometerSpec
from chute_sim.sensors.gnss import GnssSpec
from chute_sim.sensors.imu import ImuSpec
from chute_sim.sensors.noise import GM_ADEV_PEAK, ErrorModel

__all__ = ["SensorSettings", "parse_sensors", "MAX_RATE_HZ", "DEFAULT_RATES_HZ"]

MAX_RATE_HZ = 1000.0
DEFAULT_RATES_HZ = {"imu": 100.0, "barometer": 25.0, "gnss": 5.0}
DEFAULT_GRADES = {"imu": "adis16470", "barometer": "ms5611", "gnss": "neo_m8n"}
DEFAULT_SEED = 1


@dataclass(frozen=True)
class SensorSettings:
    """The sensors of a scenario (None: that sensor is off) and their seed."""

    seed: int
    imu: ImuSpec | None
    barometer: BarometerSpec | None
    gnss: GnssSpec | None

    @property
    def enabled(self) -> list:
        """(name, spec) of the sensors that are on, in a fixed order."""
        return [(n, s) for n, s in (("imu", self.imu), ("barometer", self.barometer),
                                    ("gnss", self.gnss)) if s is not None]

    def rates_hz(self) -> np.ndarray:
        """The rates of the sensors that are on, in :attr:`enabled`'s order."""
        return np.array([s.rate_hz for _, s in self.enabled], dtype=float)


def _axes(sec, key, default, *, min=None, gt=None):
    """One number (every axis) or three, as an array (3,); absent: the grade's value."""
    bound = f">= {min:g}" if min is not None else f"> {gt:g}"
    # raw() also when absent, so the key reference (docs/scenario.md) lists the key
    value = sec.raw(key, float(default), kind="number or 3 numbers (x, y, z)",
                    note=f"the grade's value when absent; each {bound}")
    if not sec.has(key):
        return np.full(3, float(default))
    if isinstance(value, (list, tuple)):
        vals = sec.numbers(key, length=3, min=min, gt=gt)
    else:
        vals = [sec.number(key, default, min=min, gt=gt)] * 3
    return np.array(vals, dtype=float)


def _common(sec, name, grades):
    grade = sec.string("grade", DEFAULT_GRADES[name], choices=tuple(grades))
    g = grades[grade]
    rate = sec.number("rate_hz", DEFAULT_RATES_HZ[name], gt=0.0,
                      max=min(g["max_rate_hz"], MAX_RATE_HZ))
    position = tuple(sec.numbers("position_m", [0.0, 0.0, 0.0], length=3, min=-1000.0,
                                 max=1000.0))
    tau = sec.number("bias_correlation_time_s", g["bias_correlation_time_s"], gt=0.0,
                     max=1e7)
    return grade, g, rate, position, tau


def _imu(sec) -> ImuSpec:
    grade, g, rate, position, tau = _common(sec, "imu", GR.IMU_GRADES)

    def part(key, prefix, unit, rw_unit):
        s = sec.section(key, {})
        model = ErrorModel(
            noise_density=_axes(s, f"noise_density_{unit}_rthz", g[f"{prefix}_noise_density"], min=0.0),
            bias_instability=_axes(s, f"bias_instability_{unit}", g[f"{prefix}_bias_instability"], min=0.0),
            bias_correlation_time_s=tau,
            random_walk=_axes(s, f"random_walk_{rw_unit}_rthz", g[f"{prefix}_random_walk"], min=0.0),
            turn_on_bias=_axes(s, f"turn_on_bias_{unit}", g[f"{prefix}_turn_on_bias"], min=0.0),
            range=_axes(s, f"range_{unit}", g[f"{prefix}_range"], gt=0.0))
        s.finish()
        return model
    gyro = part("gyro", "gyro", "rad_s", "rad_s2")
    accel = part("accel", "accel", "mps2", "mps3")
    sec.finish()
    return ImuSpec(grade=grade, rate_hz=rate, position_m=position, gyro=gyro, accel=accel)


def _per_sample(sigma, rate_hz):
    """A per-reading standard deviation as the white-noise density at that rate."""
    return np.array([sigma / math.sqrt(rate_hz)])


def _barometer(sec) -> BarometerSpec:
    grade, g, rate, position, tau = _common(sec, "barometer", GR.BAROMETER_GRADES)

    def part(key, unit, rng):
        s = sec.section(key, {})
        model = ErrorModel(
            noise_density=_per_sample(s.number(f"noise_{unit}", g[f"{key}_noise"], min=0.0), rate),
            bias_instability=np.array([s.number(f"bias_instability_{unit}",
                                                g[f"{key}_bias_instability"], min=0.0)]),
            bias_correlation_time_s=tau, random_walk=np.zeros(1),
            turn_on_bias=np.array([s.number(f"turn_on_bias_{unit}", g[f"{key}_turn_on_bias"],
                                            min=0.0)]),
            range=np.array([rng]))
        s.finish()
        return model
    pressure = part("pressure", "Pa", g["pressure_range"][1])
    temperature = part("temperature", "K", math.inf)
    sec.finish()
    return BarometerSpec(grade=grade, rate_hz=rate, position_m=position, pressure=pressure,
                         temperature=temperature)


def _gnss(sec) -> GnssSpec:
    grade, g, rate, position, tau = _common(sec, "gnss", GR.GNSS_GRADES)
    latency = sec.number("latency_s", g["latency_s"], min=0.0, max=10.0)
    ttff = sec.number("time_to_first_fix_s", 0.0, min=0.0, max=3600.0)
    parts = []
    for key in ("horizontal", "vertical"):
        s = sec.section(key, {})
        parts.append((s.number("noise_m", g[f"{key}_noise"], min=0.0, max=1000.0),
                      s.number("bias_m", g[f"{key}_bias"], min=0.0, max=1000.0)))
        s.finish()
    sec.finish()
    (hn, hb), (vn, vb) = parts
    white = np.array([hn, hn, vn])
    bias_sigma = np.array([hb, hb, vb])
    error = ErrorModel(noise_density=white / math.sqrt(rate),
                       # the slow part's standard deviation, as the model's Allan maximum
                       bias_instability=bias_sigma * GM_ADEV_PEAK,
                       bias_correlation_time_s=tau, random_walk=np.zeros(3),
                       turn_on_bias=np.zeros(3), range=np.full(3, math.inf))
    return GnssSpec(grade=grade, rate_hz=rate, latency_s=latency, time_to_first_fix_s=ttff,
                    position_m=position, error=error, service=int(g["service"]))


def parse_sensors(sec) -> SensorSettings:
    """The ``sensors:`` section (a :class:`chute_common.scenario_file.Section`)."""
    seed = sec.number("seed", DEFAULT_SEED, min=0, max=2**63 - 1, integer=True)
    found = {}
    for name, parse in (("imu", _imu), ("barometer", _barometer), ("gnss", _gnss)):
        s = sec.section(name, {})
        on = s.boolean("enabled", True)
        spec = parse(s)                     # checked even when off
        found[name] = spec if on else None
    sec.finish()
    return SensorSettings(seed=seed, **found)
