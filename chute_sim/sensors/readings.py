"""The sensors' readings of a block of samples and their messages' bytes, compiled.

The run loop hands the sensors a block of samples (a step's few in the dynamics node, a
whole run in a batch bag) with a bit mask saying which sensor each is for. Each kernel
here takes its sensor's rows of the payload's truth table
(:func:`chute_sim.sensors.kinematics.truth_rows`), the next rows of its errors
(:meth:`chute_sim.sensors.noise.ErrorProcess.ahead`), computes the readings and writes them
into copies of its messages' templates (:mod:`chute_common.cdr_rows`): one call per sensor
and block, where numpy's and ``struct``'s per-call costs would be most of the time. The
sensor classes (:mod:`.imu`, :mod:`.barometer`, :mod:`.gnss`) hold the templates, the
error processes and the order of the messages.
"""
from __future__ import annotations

import math

import numpy as np

from chute_common.cdr_rows import put_doubles, put_stamp
from chute_common.jit import jit
from chute_env import atmosphere
from chute_env.site import geodetic_of_map

from chute_sim.sensors.kinematics import imu_rows, point_rows
from chute_sim.sensors.noise import readings_rows

__all__ = ["imu_messages", "barometer_messages", "fix_rows", "gnss_messages",
           "KELVIN_AT_0C", "FIX_MARGIN_S"]

KELVIN_AT_0C = 273.15
FIX_MARGIN_S = 1e-12        # a sample at the time to first fix (to rounding) has its fix


@jit
def imu_messages(truth, mask, bit, ns, r, gyro_errors, accel_errors, gyro_limit,
                 accel_limit, template, at):
    """(rows, messages (n, size) uint8) of the samples whose ``mask`` has ``bit`` set:
    :func:`~chute_sim.sensors.kinematics.imu_rows` of those rows of the truth table (n,
    19) with the next n rows of each quantity's errors, written into copies of the Imu
    ``template`` (rates at double 13 after ``at``, specific forces at 25), stamped ns."""
    rows = np.flatnonzero(mask & (1 << bit))
    n = rows.shape[0]
    readings = imu_rows(truth[rows], r, gyro_errors[:n], accel_errors[:n], gyro_limit,
                        accel_limit)
    out = np.empty((n, template.shape[0]), dtype=np.uint8)
    for k in range(n):
        row = out[k]
        row[:] = template
        put_stamp(row, ns[rows[k]])
        put_doubles(row, at + 8 * 13, readings[k, 0:3])
        put_doubles(row, at + 8 * 25, readings[k, 3:6])
    return rows, out


@jit
def barometer_messages(truth, mask, bit, ns, r, pressure_errors, temperature_errors,
                       pressure_limit, temperature_limit, pressure_template,
                       temperature_template, at):
    """(rows, FluidPressure messages, Temperature messages (n, size) uint8, an altitude
    outside the standard atmosphere or 0.0) of the samples whose ``mask`` has ``bit``
    set: the atmosphere at the sensor's altitude (the point r of those rows of the truth
    table (n, 19)) plus the next n rows of each quantity's errors, saturated, written into
    copies of the templates (the value at ``at``; the temperature in deg C), stamped ns.
    With an altitude out of range (or NaN) nothing is measured and the messages are empty."""
    rows = np.flatnonzero(mask & (1 << bit))
    n = rows.shape[0]
    sub = truth[rows]
    z = point_rows(sub[:, 9:12], sub[:, 12:16], r)[:, 2]
    for k in range(n):
        if not (atmosphere.Z_MIN_M <= z[k] <= atmosphere.Z_MAX_M):
            return (rows[:0], np.empty((0, pressure_template.shape[0]), dtype=np.uint8),
                    np.empty((0, temperature_template.shape[0]), dtype=np.uint8), z[k])
    truth_p, truth_t = np.empty((n, 1)), np.empty((n, 1))
    for k in range(n):
        _, pk, tk = atmosphere.properties_one(z[k])
        truth_p[k, 0], truth_t[k, 0] = pk, tk
    p, temp = np.empty((n, 1)), np.empty((n, 1))
    readings_rows(truth_p, pressure_errors[:n], pressure_limit, p)
    readings_rows(truth_t, temperature_errors[:n], temperature_limit, temp)
    out_p = np.empty((n, pressure_template.shape[0]), dtype=np.uint8)
    out_t = np.empty((n, temperature_template.shape[0]), dtype=np.uint8)
    celsius = np.empty(1)
    for k in range(n):
        out_p[k] = pressure_template
        put_stamp(out_p[k], ns[rows[k]])
        put_doubles(out_p[k], at, p[k])
        out_t[k] = temperature_template
        put_stamp(out_t[k], ns[rows[k]])
        celsius[0] = temp[k, 0] - KELVIN_AT_0C
        put_doubles(out_t[k], at, celsius)
    return rows, out_p, out_t, 0.0


@jit
def fix_rows(t, antenna, errors, chart, time_to_first_fix_s):
    """(fixes (n, 3): latitude deg, longitude deg, ellipsoidal height m; has_fix (n,)) of
    the antenna's true map positions (n, 3) at times t (n,) with errors (n, 3, east north
    up, m) added on the site's tangent plane (a site's chart,
    :func:`chute_env.site.geodetic_of_map`); NaN before the time to first fix."""
    n = antenna.shape[0]
    s, c = chart[0], chart[1]
    out = np.empty((n, 3))
    fix = np.empty(n, dtype=np.bool_)
    for k in range(n):
        x, y = antenna[k, 0], antenna[k, 1]
        east = x * s - y * c + errors[k, 0]
        north = x * c + y * s + errors[k, 1]
        lat, lon, h = geodetic_of_map(chart, east * s + north * c, -east * c + north * s,
                                      antenna[k, 2] + errors[k, 2])
        fix[k] = t[k] >= time_to_first_fix_s - FIX_MARGIN_S
        nan = 1.0 if fix[k] else math.nan
        out[k, 0], out[k, 1], out[k, 2] = lat * nan, lon * nan, h * nan
    return out, fix


@jit
def gnss_messages(truth, mask, bit, t, ns, r, errors, chart, time_to_first_fix_s,
                  fix_template, no_fix_template, at):
    """(rows, messages (n, size) uint8) of the fixes at the samples whose ``mask`` has
    ``bit`` set: :func:`fix_rows` of the antenna at r on those rows of the truth table
    (n, 19) with the next n rows of errors, written into copies of the templates (with a
    fix, without), stamped ns."""
    rows = np.flatnonzero(mask & (1 << bit))
    n = rows.shape[0]
    sub = truth[rows]
    fixes, fix = fix_rows(t[rows], point_rows(sub[:, 9:12], sub[:, 12:16], r), errors[:n],
                          chart, time_to_first_fix_s)
    out = np.empty((n, fix_template.shape[0]), dtype=np.uint8)
    for k in range(n):
        row = out[k]
        row[:] = fix_template if fix[k] else no_fix_template
        put_stamp(row, ns[rows[k]])
        put_doubles(row, at, fixes[k])
    return rows, out
