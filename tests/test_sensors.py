"""The sensor models (chute_sim/sensors): their errors' statistics against the configured
values, the barometer and GNSS against independent inversions, seeding and chunking.

The statistics are measured on long synthetic streams at rest (a fixed truth), the way
an IMU is characterised on a bench (IEEE Std 952-1997 Annex C): the Allan deviation
(chute_sim/sensors/allan.py) reads the white noise density at short averaging times and
the bias instability at its floor. Tolerances are several standard errors of each
estimate (given per test), and well under the 10 % change of a configured value that each
test must catch. Nothing is calibrated on these tests' targets: the grades' figures come
from the datasheets (chute_sim/sensors/grades.py).
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from chute_common import messages as M
from chute_common.scenario_file import ConfigError, Section
from chute_env import atmosphere
from chute_env.site import Site
from chute_sim.sensors import grades as GR
from chute_sim.sensors.allan import allan_deviation, allan_relative_uncertainty
from chute_sim.sensors.barometer import Barometer
from chute_sim.sensors.gnss import Gnss
from chute_sim.sensors.imu import Imu, specific_force_at
from chute_sim.sensors.noise import GM_ADEV_PEAK_TAU, ErrorProcess, sensor_generator
from chute_sim.sensors.settings import parse_sensors

from test_geodesy import iterative_geodetic


def sensors(data=None):
    return parse_sensors(Section(data or {}, "case.yaml", "sensors"))


def imu_at_rest(spec_overrides, n, seed=4):
    s = sensors({"imu": spec_overrides}).imu
    imu = Imu(s, seed)
    zero = np.zeros((n, 3))
    return s, imu.measure(zero, zero, zero)


# -- IMU: white noise and bias instability, Allan-type ------------------------------------

DEG = math.pi / 180.0
# the ADIS16470 data sheet's figures (Rev. C, p. 1; Table 1's velocity random walk)
ADIS16470 = {"gyro_noise_density": 0.008 * DEG, "gyro_bias_instability": 8.0 * DEG / 3600,
             "accel_noise_density": 0.037 / 60.0, "accel_bias_instability": 13e-6 * 9.80665}


@pytest.mark.parametrize("part, key", [("gyro", "gyro_noise_density"),
                                       ("accel", "accel_noise_density")])
def test_imu_white_noise_density_is_the_datasheets(part, key):
    # 60 s at 100 Hz: the Allan deviation at tau = 10 ms of 6000 samples has a 1-sigma
    # uncertainty of 0.9 %; at that tau the bias terms add 1e-4 of the variance
    spec, (w, f) = imu_at_rest({"rate_hz": 100.0}, 6000)
    y = w if part == "gyro" else f
    tau, adev = allan_deviation(y, spec.period_s, factors=[1])
    measured = adev[0] * math.sqrt(tau[0])                 # N = ADEV(tau) sqrt(tau)
    expected = ADIS16470[key]
    assert np.all(np.abs(measured / expected - 1.0) < 0.04), (measured, expected)


@pytest.mark.parametrize("part, key", [("gyro", "gyro_bias_instability"),
                                       ("accel", "accel_bias_instability")])
def test_imu_allan_hump_is_the_datasheets_bias_instability(part, key):
    # 90 hours sampled at 1 Hz (the bias is a slow process; the white part at 1 Hz is the
    # same density): at tau = 1.89 T = 95 s the Gauss-Markov bias's Allan deviation peaks
    # at the bias instability. The estimate sqrt(ADEV^2 - N^2/tau) has a 1-sigma
    # uncertainty of ~1 % per axis here (edf ~ 5000).
    spec, (w, f) = imu_at_rest({"rate_hz": 1.0}, 90 * 3600)
    y = w if part == "gyro" else f
    model = spec.gyro if part == "gyro" else spec.accel
    m = round(GM_ADEV_PEAK_TAU * model.bias_correlation_time_s / spec.period_s)
    tau, adev = allan_deviation(y, spec.period_s, factors=[m])
    white = model.noise_density ** 2 / tau[0]
    floor = np.sqrt(adev[0] ** 2 - white)
    expected = ADIS16470[key]
    assert np.all(np.abs(floor / expected - 1.0) < 0.04), (floor, expected)
    assert allan_relative_uncertainty(len(y), m) < 0.012


def test_imu_turn_on_bias_spread_is_the_grades():
    # 400 power-ons x 3 axes: the sample standard deviation's 1-sigma uncertainty is 2 %
    draws = np.array([Imu(sensors().imu, seed).gyro.turn_on for seed in range(400)])
    expected = GR.IMU_GRADES["adis16470"]["gyro_turn_on_bias"]
    assert draws.std() / expected == pytest.approx(1.0, abs=0.06)


def test_imu_per_axis_values_reach_their_axes():
    spec, (w, _) = imu_at_rest({"rate_hz": 100.0, "grade": "ideal",
                                "gyro": {"noise_density_rad_s_rthz": [1e-3, 2e-3, 4e-3]}}, 6000)
    sigma = w.std(axis=0) * math.sqrt(spec.period_s)        # density = sigma sqrt(dt)
    assert sigma == pytest.approx([1e-3, 2e-3, 4e-3], rel=0.04)


def test_accelerometer_off_the_cm_reads_the_centripetal_term():
    # a body spinning at 2 rad/s about z: 0.5 m off the axis reads omega^2 r = 2 m/s^2 inward
    f = specific_force_at([[0.0, 0.0, 9.81]], [[0.0, 0.0, 2.0]], [[0.0, 0.0, 0.0]],
                          (0.5, 0.0, 0.0))
    assert f[0] == pytest.approx([-2.0, 0.0, 9.81])
    # and an angular acceleration of 3 rad/s^2 about z adds alpha x r = 1.5 m/s^2 along y
    f = specific_force_at([[0.0, 0.0, 0.0]], [[0.0, 0.0, 0.0]], [[0.0, 0.0, 3.0]],
                          (0.5, 0.0, 0.0))
    assert f[0] == pytest.approx([0.0, 1.5, 0.0])


def test_compiled_readings_are_numpys_clip_of_truth_plus_errors_to_the_bit():
    """readings_rows and imu_rows (the node's few rows a step) against the numpy forms
    they replace: np.clip(truth + errors, -range, range), NaN kept, infinite ranges, and
    the lever arm's specific force of specific_force_at."""
    from chute_sim.sensors.kinematics import imu_rows
    from chute_sim.sensors.noise import readings_rows
    rng = np.random.default_rng(12)
    truth = rng.normal(scale=3.0, size=(40, 3))
    truth[5, 1] = np.nan
    errors = rng.normal(size=(40, 3))
    limit = np.array([2.0, np.inf, 0.5])
    out = np.empty((40, 3))
    readings_rows(truth, errors, limit, out)
    assert np.array_equal(out, np.clip(truth + errors, -limit, limit), equal_nan=True)
    omega, alpha, f_cm = (rng.normal(size=(40, 3)) for _ in range(3))
    r = np.array([0.3, -0.2, 1.1])
    gyro_err, accel_err = rng.normal(size=(40, 3)), rng.normal(size=(40, 3))
    got = imu_rows(np.column_stack([omega, alpha, f_cm]), r, gyro_err, accel_err, limit,
                   np.full(3, 4.0))
    assert np.array_equal(got[:, :3], np.clip(omega + gyro_err, -limit, limit))
    f = specific_force_at(f_cm, omega, alpha, r)
    assert np.array_equal(got[:, 3:], np.clip(f + accel_err, -4.0, 4.0))


def test_gyro_saturates_at_its_range():
    spec = sensors({"imu": {"grade": "ideal", "gyro": {"range_rad_s": 1.0}}}).imu
    w, _ = Imu(spec, 1).measure([[3.0, -3.0, 0.5]], np.zeros((1, 3)), np.zeros((1, 3)))
    assert w[0] == pytest.approx([1.0, -1.0, 0.5])


# -- barometer -----------------------------------------------------------------------------

def standard_atmosphere_altitude(p_pa):
    """Geometric altitude of a pressure below 11 km, inverted in closed form from the
    troposphere of USSA 1976 (T = 288.15 - 0.0065 H, p = 101325 (T / 288.15)^(g M / R L))
    and H = r0 Z / (r0 + Z): a formulation independent of chute_env.atmosphere's."""
    g0, m0, r_star, lapse, r0 = 9.80665, 28.9644, 8.31432e3, 0.0065, 6356766.0
    h_geopotential = 288.15 / lapse * (1.0 - (np.asarray(p_pa) / 101325.0)
                                       ** (r_star * lapse / (g0 * m0)))
    return r0 * h_geopotential / (r0 - h_geopotential)


def test_ideal_barometer_inverts_to_the_altitude():
    baro = Barometer(sensors({"barometer": {"grade": "ideal"}}).barometer, 1)
    z = np.linspace(0.0, 6000.0, 50)
    p, t = baro.measure(z)
    assert np.max(np.abs(standard_atmosphere_altitude(p) - z)) < 1e-6
    assert np.max(np.abs(t - atmosphere.properties(z)[2])) < 1e-12


def test_barometer_noise_inverts_to_the_altitude_within_its_noise():
    # MS5611 at OSR 4096: 1.2 Pa RMS a reading, 0.10 m at sea level (dp/dz = -rho g). Over
    # 20000 readings the altitude residual's RMS has a 0.5 % standard error.
    spec = sensors({"barometer": {"pressure": {"bias_instability_Pa": 0.0,
                                               "turn_on_bias_Pa": 0.0}}}).barometer
    baro = Barometer(spec, 2)
    z = np.full(20000, 150.0)
    p, _ = baro.measure(z)
    rho = atmosphere.properties(150.0)[0]
    sigma_z = 1.2 / (rho * 9.80665)            # the data sheet's 0.012 mbar RMS
    residual = standard_atmosphere_altitude(p) - z
    assert residual.std() / sigma_z == pytest.approx(1.0, abs=0.03)
    assert abs(residual.mean()) < 4 * sigma_z / math.sqrt(len(z))


def test_barometer_with_its_biases_stays_within_its_stated_variance():
    # every reading of 200 power-ons within 4.5 sigma of the message's variance (the
    # chance of one beyond is 7e-6 per reading, 2e-3 per test of 200 x 50 correlated ones)
    spec = sensors().barometer
    worst = 0.0
    for seed in range(200):
        baro = Barometer(spec, seed)
        p, _ = baro.measure(np.full(50, 1000.0))
        msg = M.deserialize(baro.messages([0.0], p[:1], [288.0])[0][0],
                            "sensor_msgs/msg/FluidPressure")
        p_true = atmosphere.properties(1000.0)[1]
        worst = max(worst, np.max(np.abs(p - p_true)) / math.sqrt(msg.variance))
    assert 2.0 < worst < 4.5


def test_temperature_message_is_in_celsius():
    baro = Barometer(sensors({"barometer": {"grade": "ideal"}}).barometer, 1)
    _, temps = baro.messages([1.0], [101325.0], [288.15])
    assert M.deserialize(temps[0], "sensor_msgs/msg/Temperature").temperature == pytest.approx(15.0)


# -- GNSS ------------------------------------------------------------------------------------

def independent_map_point(site, lat, lon, h):
    """Map (x, y, z) of a fix by an independent route: the site origin and the fix in
    ECEF (geodetic_to_ecef, the textbook formula), the fix moved down its own normal onto
    the origin's tangent plane by an iteration on the up component, and the ENU
    components by the rotation written out; checked against iterative_geodetic."""
    from chute_common.geodesy import geodetic_to_ecef
    la, lo = math.radians(site.latitude_deg), math.radians(site.longitude_deg)
    up = np.array([math.cos(la) * math.cos(lo), math.cos(la) * math.sin(lo), math.sin(la)])
    e_hat = np.array([-math.sin(lo), math.cos(lo), 0.0])
    n_hat = np.cross(up, e_hat)
    origin = np.array(geodetic_to_ecef(site.latitude_deg, site.longitude_deg,
                                       site.geoid_height_m))
    s = np.zeros_like(lat)                                  # height along the normal
    for _ in range(8):
        p = np.array(geodetic_to_ecef(lat, lon, s)) - origin[:, None]
        s = s - (up @ p) / (up @ (np.array(geodetic_to_ecef(lat, lon, s + 1.0))
                                  - origin[:, None] - p))
    p = np.array(geodetic_to_ecef(lat, lon, s))
    lat_chk, lon_chk, _ = iterative_geodetic(*p)
    assert np.max(np.abs(lat_chk - lat)) < 1e-9 and np.max(np.abs(lon_chk - lon)) < 1e-9
    d = p - origin[:, None]
    east, north = e_hat @ d, n_hat @ d
    x, y = site.map_xy(east, north)
    return np.array([x, y, h - site.geoid_height_m])


def fixes(site, spec, truth, seed=5, decode=None):
    """(latitudes, longitudes, altitudes, the first ``decode`` messages decoded) of fixes
    of the true antenna positions; the decoded messages carry the same numbers."""
    gnss = Gnss(spec, site, seed)
    t = np.arange(len(truth)) * spec.period_s
    lat, lon, h, fix = gnss.measure(t, truth)
    k = len(t) if decode is None else decode
    msgs = [M.deserialize(data, "sensor_msgs/msg/NavSatFix") for _, data in
            gnss.messages(t[:k], lat[:k], lon[:k], h[:k], fix[:k])]
    assert [(m.latitude, m.longitude, m.altitude) for m in msgs] == list(
        zip(lat[:k], lon[:k], h[:k]))
    return lat, lon, h, msgs


def test_ideal_gnss_converts_back_to_the_antenna_position():
    site = Site(latitude_deg=28.5825, longitude_deg=-77.9537, heading_of_x_deg=75.0,
                geoid_height_m=-29.0)
    spec = sensors({"gnss": {"grade": "ideal"}}).gnss
    rng = np.random.default_rng(2)
    truth = np.column_stack([rng.uniform(-3000, 3000, 200), rng.uniform(-3000, 3000, 200),
                             rng.uniform(0, 2000, 200)])
    lat, lon, alt, _ = fixes(site, spec, truth)
    back = independent_map_point(site, lat, lon, alt)
    assert np.max(np.abs(back.T - truth)) < 1e-4          # 0.1 mm


def test_gnss_errors_are_within_their_stated_covariance():
    # 40 h at 1 Hz of a fixed antenna: the fixes' ENU residuals normalised by the
    # message's covariance have mean square 1 per axis; with the 60-s correlation of the
    # slow part that is ~1200 independent samples, a 1-sigma error of 4 % on the mean
    # square (a 10 % change of a stated sigma moves it by 21 %)
    site = Site()
    spec = sensors({"gnss": {"rate_hz": 1.0}}).gnss
    n = 40 * 3600
    truth = np.tile([500.0, -200.0, 900.0], (n, 1))
    lat, lon, alt, msgs = fixes(site, spec, truth, decode=100)
    back = independent_map_point(site, lat, lon, alt).T
    east, north = site.east_north(back[:, 0] - 500.0, back[:, 1] + 200.0)
    resid = np.column_stack([east, north, back[:, 2] - 900.0])
    cov = np.array(msgs[0].position_covariance).reshape(3, 3)
    assert msgs[0].position_covariance_type == 2 and msgs[0].status.status == 0
    assert np.mean(resid ** 2, axis=0) / np.diag(cov) == pytest.approx([1, 1, 1], abs=0.14)
    # the horizontal sigma is the datasheet's 2.5 m CEP: half the fixes within 2.5 m
    assert np.mean(np.hypot(east, north) < 2.5) == pytest.approx(0.5, abs=0.05)


def test_gnss_fix_is_published_its_latency_after_its_stamp_and_none_before_the_first_fix():
    spec = sensors({"gnss": {"latency_s": 0.2, "time_to_first_fix_s": 1.0}}).gnss
    gnss = Gnss(spec, Site(), 1)
    t = np.array([0.8, 1.0, 1.2])
    out = gnss.messages(t, *gnss.measure(t, np.zeros((3, 3))))
    assert [log for log, _ in out] == [1_000_000_000, 1_200_000_000, 1_400_000_000]
    first = M.deserialize(out[0][1], "sensor_msgs/msg/NavSatFix")
    later = M.deserialize(out[1][1], "sensor_msgs/msg/NavSatFix")
    assert first.status.status == -1 and math.isnan(first.latitude)
    assert later.status.status == 0 and later.header.stamp.sec == 1


# -- seeds, streams, chunks ----------------------------------------------------------------

def test_errors_do_not_depend_on_how_samples_are_chunked():
    spec = sensors().imu
    a = ErrorProcess(spec.gyro, 0.01, sensor_generator(3, "imu.gyro")).draw(5000)
    p = ErrorProcess(spec.gyro, 0.01, sensor_generator(3, "imu.gyro"))
    b = np.vstack([p.draw(k) for k in (1, 2, 997, 1, 3999)])
    assert np.array_equal(a, b)


def test_each_sensor_has_its_own_seeded_stream():
    g1 = sensor_generator(1, "imu.gyro").standard_normal(4)
    assert np.array_equal(g1, sensor_generator(1, "imu.gyro").standard_normal(4))
    assert not np.array_equal(g1, sensor_generator(2, "imu.gyro").standard_normal(4))
    assert not np.array_equal(g1, sensor_generator(1, "imu.accel").standard_normal(4))


# -- the schema ------------------------------------------------------------------------------

def test_defaults_are_the_named_grades_at_their_rates():
    s = sensors()
    assert (s.imu.grade, s.barometer.grade, s.gnss.grade) == ("adis16470", "ms5611", "neo_m8n")
    assert (s.imu.rate_hz, s.barometer.rate_hz, s.gnss.rate_hz) == (100.0, 25.0, 5.0)
    assert s.gnss.latency_s == GR.GNSS_GRADES["neo_m8n"]["latency_s"]


def test_imu_at_128_hz_is_one_key():
    assert sensors({"imu": {"rate_hz": 128}}).imu.rate_hz == 128.0


@pytest.mark.parametrize("data, match", [
    ({"gnss": {"rate_hz": 20}}, r"sensors.gnss.rate_hz = 20 \(must be <= 10\)"),
    ({"imu": {"grade": "mpu6050"}}, r"sensors.imu.grade = 'mpu6050' \(must be one of"),
    ({"imu": {"gyro": {"noise_density_rad_s_rthz": [1, 2]}}},
     r"sensors.imu.gyro.noise_density_rad_s_rthz = \[1, 2\] \(must have exactly 3"),
    ({"barometer": {"pressure": {"noise_pa": 1}}}, r"sensors.barometer.pressure.noise_pa"),
    ({"gnss": {"enabled": False, "rate_hz": -1}}, r"sensors.gnss.rate_hz = -1"),
])
def test_bad_sensor_keys_are_refused_naming_the_key(data, match):
    with pytest.raises(ConfigError, match=match):
        sensors(data)


def test_a_sensor_can_be_turned_off():
    assert sensors({"gnss": {"enabled": False}}).gnss is None


# -- sampling between steps ----------------------------------------------------------------

def test_hermite_interpolant_is_fourth_order_in_the_step():
    """On x(t) = sin(3 t) the interpolant's largest error between the step's ends falls
    16-fold per halving of the step (h^4), and is 2e-7 at the report's 1/32 s."""
    from chute_sim.sensors.sampling import hermite

    def x(t):
        v = np.full(26, math.sin(3 * t))
        v[3:7], v[16:20] = [math.cos(t), math.sin(t), 0, 0], [math.cos(t), 0, math.sin(t), 0]
        return v

    def f(t):
        v = np.full(26, 3 * math.cos(3 * t))
        v[3:7], v[16:20] = [-math.sin(t), math.cos(t), 0, 0], [-math.sin(t), 0, math.cos(t), 0]
        return v

    errors = []
    for h in (1 / 16, 1 / 32, 1 / 64):
        out, worst = np.empty(26), 0.0
        for s in np.linspace(0.0, h, 17):
            hermite(x(0.3), f(0.3), x(0.3 + h), f(0.3 + h), h, s, out)
            worst = max(worst, abs(out[0] - math.sin(3 * (0.3 + s))))
            assert np.linalg.norm(out[3:7]) == pytest.approx(1.0, abs=1e-15)
        errors.append(worst)
    assert errors[0] / errors[1] == pytest.approx(16.0, rel=0.1)
    assert errors[1] / errors[2] == pytest.approx(16.0, rel=0.1)
    assert errors[1] < 2e-7


def test_sensor_clock_serves_each_rate_and_shares_common_times():
    from chute_sim.sensors.sampling import mark_done, next_sample
    counts, rates = np.zeros(3), np.array([128.0, 25.0, 5.0])
    times = {0: [], 1: [], 2: []}
    while True:
        t, mask = next_sample(counts, rates)
        if t > 1.0:
            break
        for k in range(3):
            if mask & (1 << k):
                times[k].append(t)
        mark_done(counts, mask)
    assert [len(times[k]) for k in range(3)] == [129, 26, 6]
    assert times[0][64] == 0.5 and times[2][1] == 0.2 == times[1][5]
    assert np.allclose(np.diff(times[0]), 1 / 128.0, rtol=0, atol=1e-15)


def test_a_runs_sensor_messages_do_not_depend_on_how_its_stretches_are_grouped():
    """The batch recorder hands the sensors many stretches of a run at once, the node one
    step's: the same messages in the same order (a GNSS fix published with its latency
    before the IMU sample of the same instant, as the node's queue publishes it)."""
    from chute_sim.simulate import SensorSamples, run
    from chute_sim.sensors.suite import SensorSuite
    from conftest import scenario_from
    sc = scenario_from("cases/main_pendulum", integration={"t_max_s": 3.0})
    parts = []
    run(sc, on_chunk=lambda sim, samples, records, sensed: parts.append(sensed))
    parts = [p for p in parts if p is not None and len(p.t)]
    assert len(parts) >= 3

    def messages(groups):
        """Queued as the recorder and the node queue them: appended call by call, then
        ordered by publication time (stable)."""
        suite = SensorSuite(sc.sensors, sc.site)       # fresh, seeded: the same errors
        out = []
        for group in groups:
            s = SensorSamples.joined(group)
            out += suite.messages(s.t, s.mask, s.x, s.xdot, s.force)
        return sorted(out, key=lambda item: item[1])

    by_stretch = messages([[p] for p in parts])
    steps = [[SensorSamples(*(getattr(p, f)[k:k + 1] for f in ("t", "mask", "x", "xdot",
                                                                "force")))]
             for p in parts for k in range(len(p.t))]
    assert messages([parts]) == by_stretch == messages(steps)
    # the GNSS fix of t = 0 (latency 0.12 s) comes before the IMU sample stamped 0.12 s
    stamped = [(topic, ns) for topic, ns, _ in by_stretch if ns == 120_000_000]
    assert stamped[0][0] == "/chute/payload/gnss" and len(stamped) > 1


def test_a_runs_sensor_messages_are_the_readings_packed_by_the_numpy_packers():
    """SensorSuite.messages (one compiled call per sensor, chute_sim/sensors/readings.py,
    writing into templates: chute_common/cdr_rows.py) against an independent path: each
    sensor's rows picked by numpy, measured by its :meth:`measure` and packed by the
    numpy/struct packers of chute_common/messages.py (themselves checked against
    ``serialize``), then sorted as the suite documents. The same seeds, so the same
    errors; every byte of every message of 3 s of main_pendulum (its first GNSS fix at
    1 s), node-sized and whole."""
    from chute_sim.simulate import SensorSamples, run
    from chute_sim.sensors.suite import SensorSuite
    from chute_sim.sensors.truth import payload_truth
    from conftest import scenario_from
    sc = scenario_from("cases/main_pendulum", integration={"t_max_s": 3.0},
                       sensors={"gnss": {"time_to_first_fix_s": 1.0}})
    parts = []
    run(sc, on_chunk=lambda sim, samples, records, sensed: parts.append(sensed))
    parts = [p for p in parts if p is not None and len(p.t)]

    def reference(suite, s):
        truth = payload_truth(s.x, s.xdot, s.force)
        items = []
        for bit, sensor in enumerate(suite.sensors):
            rows = np.flatnonzero(s.mask & (1 << bit))
            t = s.t[rows]
            ns = np.array([M.to_ns(v) for v in t.tolist()], dtype=np.int64)
            if sensor.name == "imu":
                w, f = sensor.measure(truth.omega[rows], truth.specific_force[rows],
                                      truth.alpha[rows])
                items += [(sensor.topic, k, k, bit, b)
                          for k, b in zip(ns.tolist(), sensor.pack(ns, w, f))]
            elif sensor.name == "barometer":
                p, temp = sensor.measure(truth.point(sensor.spec.position_m, rows)[:, 2])
                press, temps = sensor.pack(ns, p, temp)
                items += [(sensor.topics[0], k, k, bit, b) for k, b in zip(ns.tolist(), press)]
                items += [(sensor.topics[1], k, k, bit, b) for k, b in zip(ns.tolist(), temps)]
            else:
                fixes = sensor.pack(ns, *sensor.measure(t, truth.point(sensor.spec.position_m,
                                                                       rows)))
                items += [(sensor.topic, n, k, bit, b)
                          for k, (n, b) in zip(ns.tolist(), fixes)]
        items.sort(key=lambda it: it[1:4])
        return [(topic, n, b) for topic, n, _, _, b in items]

    for groups in ([[p] for p in parts], [parts]):
        compiled, numpy_path = SensorSuite(sc.sensors, sc.site), SensorSuite(sc.sensors, sc.site)
        a, b = [], []
        for group in groups:
            s = SensorSamples.joined(group)
            a += compiled.messages(s.t, s.mask, s.x, s.xdot, s.force)
            b += reference(numpy_path, s)
        assert len(a) == len(b) > 300
        assert {topic for topic, _, _ in a} == set(SensorSuite(sc.sensors, sc.site).topics)
        assert a == b
        fixes = [M.deserialize(data, "sensor_msgs/msg/NavSatFix") for topic, _, data in a
                 if topic == "/chute/payload/gnss"]
        assert {f.status.status for f in fixes} == {-1, 0}      # NO_FIX, then FIX
