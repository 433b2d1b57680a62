"""The air mass: one entry point for air velocity and atmosphere, and its scenario schema.

The air velocity at a point is mean wind + discrete gust + turbulence, each a function
of altitude (ENU z, flat earth, z = 0 at sea level) and, for the gust, of time. The
report evaluates wind and gust once, at the SRB centre of mass, and applies that one
value to every body; with this field the caller chooses the points.

The parts are built from the section once (the gust steps and the turbulence grid are
drawn then) into one :class:`~chute_env.air_field.AirField` (``AirMass.field()``), and
every air velocity is computed by its compiled kernels (:mod:`chute_env.air_field`).

Scenario section (every key checked; a key that belongs to another model is refused)::

    environment:
      wind:                        # model: calm | report | table | constant
        model: report
        plateau_mps: 21.0312       # report: eq. 65 / WIND, 69 ft/s
        break_height_m: 150.876    # report: WIND 495 ft (eq. 65 text: 177.394 m)
        exponent: 0.21             # report
        to_heading_deg: 90.0       # report: toward, clockwise from north (90 = east)
        # file: winds.csv          # table: relative to the scenario's folder
        # velocity_enu_mps: [0, 0, 0]   # constant
      gust:                        # model: none | report
        model: report
        seed: 1                    # required; randu needs an odd seed
        period_s: 15.0
        first_s: 0.0
        generator: numpy           # numpy | randu
        envelope_top: continuous   # continuous (29.5 ft/s) | printed (29.7 ft/s)
        # to_heading_deg: 90.0     # default: the mean wind's heading (see below)
      turbulence:                  # model: none | dryden
        model: dryden
        seed: 2                    # required
        top_altitude_m: 3000       # required: highest altitude of the run
        severity: light            # light | moderate | severe
        w20_mps: 7.7               # default: 15 / 30 / 45 kt by severity
        # to_heading_deg: 90.0     # default: the mean wind's heading

A missing ``wind``, ``gust`` or ``turbulence`` means calm / none. The gust and
turbulence axes default to the heading of the mean wind at 20 ft (6.096 m, the W20
height), or 90 (east, the report's +X_E) where that wind is calm.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from chute_env import atmosphere as _atm
from chute_common.scenario_file import Section
from chute_env.air_field import (PART_AIR, PART_GUST, AirField, air_velocity, direct,
                                 first_undefined, make_field, not_a_number, sample_points)
from chute_env.gust import (ENVELOPE_TOPS, GENERATORS, REPORT_FIRST_S, REPORT_PERIOD_S,
                            DiscreteGust)
from chute_env.turbulence import MAX_TOP_ALTITUDE_M, SEVERITIES, DrydenTurbulence
from chute_env.wind_profile import (FT, REPORT_BREAK_HEIGHT_M, REPORT_EXPONENT,
                                    REPORT_HEADING_DEG, REPORT_PLATEAU_MPS, ConstantWind,
                                    ReportWindProfile, TabulatedWindProfile)

__all__ = ["AirMass"]

_W20_HEIGHT_M = 20.0 * FT   # MIL-HDBK-1797 reference height of W20

_WIND_KEYS = {
    "calm": (),
    "report": ("plateau_mps", "break_height_m", "exponent", "to_heading_deg"),
    "table": ("file",),
    "constant": ("velocity_enu_mps",),
}
_GUST_KEYS = {
    "none": (),
    "report": ("seed", "period_s", "first_s", "generator", "envelope_top", "to_heading_deg"),
}
_TURBULENCE_KEYS = {
    "none": (),
    "dryden": ("seed", "top_altitude_m", "severity", "w20_mps", "to_heading_deg"),
}


class AirMass:
    """Mean wind + discrete gust + turbulence, and the standard atmosphere.

    Parameters
    ----------
    wind : a mean-wind profile of :mod:`chute_env.wind_profile` (``field_part()``,
        ``velocity(alt)``, ``velocity_at(h)``) or None (calm).
    gust : a :class:`~chute_env.gust.DiscreteGust` or None.
    turbulence : a :class:`~chute_env.turbulence.DrydenTurbulence` or None.
    """

    def __init__(self, wind=None, gust: DiscreteGust | None = None,
                 turbulence: DrydenTurbulence | None = None):
        self.wind, self.gust, self.turbulence = wind, gust, turbulence
        parts = {}
        for part in (wind, gust, turbulence):
            if part is not None:
                parts.update(part.field_part())
        self._field = make_field(**parts)

    def field(self) -> AirField:
        """The compiled kernels' description of this air (built once, at construction)."""
        return self._field

    # -- air velocity ------------------------------------------------------------------
    def velocity(self, points_enu, t: float) -> np.ndarray:
        """Air velocity at ENU points (m, shape (..., 3)) and time ``t`` (s), ENU m/s."""
        v = sample_points(self._field, PART_AIR, points_enu, t)
        i = first_undefined(v)
        if i is not None:
            raise self._error_at("air velocity", *np.reshape(points_enu, (-1, 3))[i], t)
        return v

    def gust_velocity(self, points_enu, t: float) -> np.ndarray:
        """The discrete-gust part alone at ENU points (m, (..., 3)) and time ``t``, m/s."""
        v = sample_points(self._field, PART_GUST, points_enu, t)
        i = first_undefined(v)
        if i is not None:
            raise self._error_at("gust velocity", *np.reshape(points_enu, (-1, 3))[i], t)
        return v

    def velocity_at(self, x: float, y: float, z: float, t: float) -> tuple[float, float, float]:
        """Scalar :meth:`velocity` at (x, y, z) m ENU and time ``t`` s: (vx, vy, vz) m/s."""
        v = direct(air_velocity)(self._field, x, y, z, t)
        if v[0] != v[0]:
            raise self._error_at("air velocity", x, y, z, t)
        return v

    def _error_at(self, what: str, x: float, y: float, z: float, t: float) -> ValueError:
        """The ValueError of a point where the field is not defined: a NaN input, then the
        gust's time, then the turbulence's altitude."""
        x, y, z, t = float(x), float(y), float(z), float(t)
        if any(math.isnan(v) for v in (x, y, z, t)):
            return not_a_number(what, x_m=x, y_m=y, z_m=z, t_s=t)
        for part in (self.gust, self.turbulence):
            error = part.error_at(z, t) if part is not None else None
            if error is not None:
                return error
        return ValueError(f"{what} is not defined at x, y, z = {x!r}, {y!r}, {z!r} m, "
                          f"t = {t!r} s")

    # -- atmosphere --------------------------------------------------------------------
    @staticmethod
    def atmosphere(alt_m):
        """(rho kg/m^3, p Pa, T K) at altitude(s) ``alt_m`` (m), US Standard Atmosphere 1976."""
        return _atm.properties(alt_m)

    atmosphere_at = staticmethod(_atm.properties_at)
    """(rho, p, T) floats at one altitude (m): :meth:`atmosphere` in one compiled call."""

    density = staticmethod(_atm.density)

    # -- construction ------------------------------------------------------------------
    @classmethod
    def calm(cls) -> "AirMass":
        """Still air: no wind, gust or turbulence."""
        return cls()

    @classmethod
    def from_section(cls, section: Section, t_max_s: float, base_dir: Path) -> "AirMass":
        """Build from the scenario's ``environment:`` section.

        Parameters
        ----------
        section : the ``environment`` mapping.
        t_max_s : run length, s (the gust sequence is drawn up to it).
        base_dir : folder of the scenario file; table paths are relative to it.
        """
        wind = _wind_from(section.section("wind", None), Path(base_dir))
        heading = _heading_of(wind)
        gust = _gust_from(section.section("gust", None), t_max_s, heading)
        turbulence = _turbulence_from(section.section("turbulence", None), heading)
        section.finish()
        return cls(wind, gust, turbulence)


def _heading_of(wind) -> float:
    """Heading of the mean wind at the W20 height, or 90 (east) where it is calm."""
    if wind is None:
        return REPORT_HEADING_DEG
    east, north, _ = wind.velocity_at(_W20_HEIGHT_M)
    if east == 0.0 and north == 0.0:
        return REPORT_HEADING_DEG
    return math.degrees(math.atan2(east, north)) % 360.0


def _model(s: Section, models: dict, default: str) -> str:
    """Read ``model`` and refuse keys that belong to another model."""
    model = s.string("model", default, choices=tuple(models))
    for key in s.data:
        if key == "model" or key in models[model]:
            continue
        owners = [m for m, keys in models.items() if key in keys]
        if owners:
            raise s.error(key, s.data[key], f"only used with model {' or '.join(owners)}, "
                                            f"not {model}")
    return model


def _heading(s: Section, default: float) -> float:
    return s.number("to_heading_deg", default, min=0.0, lt=360.0)


def _wind_from(s: Section, base_dir: Path):
    model = _model(s, _WIND_KEYS, "calm")
    if model == "calm":
        wind = None
    elif model == "report":
        wind = ReportWindProfile(
            plateau_mps=s.number("plateau_mps", REPORT_PLATEAU_MPS, min=0.0),
            break_height_m=s.number("break_height_m", REPORT_BREAK_HEIGHT_M, gt=0.0),
            exponent=s.number("exponent", REPORT_EXPONENT, min=0.0),
            to_heading_deg=_heading(s, REPORT_HEADING_DEG))
    elif model == "table":
        name = s.string("file")
        path = base_dir / name
        if not path.is_file():
            raise s.error("file", name, f"no such file ({path})")
        wind = TabulatedWindProfile.from_file(path)
    else:
        wind = ConstantWind(s.numbers("velocity_enu_mps", length=3))
    s.finish()
    return wind


def _gust_from(s: Section, t_max_s: float, heading: float):
    model = _model(s, _GUST_KEYS, "none")
    if model == "none":
        s.finish()
        return None
    generator = s.string("generator", "numpy", choices=GENERATORS)
    seed = s.number("seed", integer=True, min=0)
    if generator == "randu" and (seed % 2 == 0 or seed >= 2 ** 35):
        raise s.error("seed", seed, "RANDU needs an odd integer, 0 < seed < 2**35")
    gust = DiscreteGust(
        seed=seed, t_max_s=t_max_s,
        # a gust step at least every 0.1 s (the report: 15 s); shorter would be
        # turbulence, and the drawn sequence grows as t_max / period
        period_s=s.number("period_s", REPORT_PERIOD_S, min=0.1, max=1e5),
        first_s=s.number("first_s", REPORT_FIRST_S, min=0.0),
        generator=generator,
        top=s.string("envelope_top", "continuous", choices=ENVELOPE_TOPS),
        to_heading_deg=_heading(s, heading))
    s.finish()
    return gust


def _turbulence_from(s: Section, heading: float):
    model = _model(s, _TURBULENCE_KEYS, "none")
    if model == "none":
        s.finish()
        return None
    turbulence = DrydenTurbulence(
        seed=s.number("seed", integer=True, min=0),
        top_altitude_m=s.number("top_altitude_m", gt=0.0, max=MAX_TOP_ALTITUDE_M),
        severity=s.string("severity", "light", choices=SEVERITIES),
        w20_mps=s.number("w20_mps", None, min=0.0, allow_none=True),
        to_heading_deg=_heading(s, heading))
    s.finish()
    return turbulence
