"""The elastic riser and suspension lines (report eqs. 43-48) against independent facts:
static stretch, the axial ("bounce") frequency, the energy balance, slack and snatch,
the rigid limit, the report's spring constants and ELASTIC's rate estimates."""
import json
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from chute_analysis.app.cli import main
from chute_sim.core import state as S
from chute_sim.dynamics import Model
from chute_sim.frames import euler_from_quat, quat_to_dcm
from chute_sim.riser import ElasticRates
from chute_sim.simulate import Simulation, run

from conftest import CONFIG, scenario_from

FT, LB = 0.3048, 4.4482216152605
CALM = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0))


def over(rho=1.0, **extra):
    """Constant density (constant mass properties), elastic riser, plus ``extra``."""
    o = {"environment": {"atmosphere": {"model": "constant", "density_kg_m3": rho}},
         "riser": {"elastic": True}}
    for k, v in extra.items():
        o[k] = {**o.get(k, {}), **v}
    return o


def step_n(sim, n):
    for _ in range(n):
        sim.set_air(*CALM)
        sim.step()
    sim.set_air(*CALM)


def start(model, sc):
    ic = sc.initial
    return model.initial_state(ic.altitude_m, ic.descent_rate_mps, ic.parachute_euler_rad,
                               ic.parachute_rates_rad_s, ic.payload_euler_rad,
                               ic.payload_rates_rad_s)


def line_cone(sc):
    """(N K_LS, R0, Ls0, ALCM0) of a scenario's equivalent parachute."""
    pc, el = sc.model.parachute, sc.model.elastic
    r0, ls0 = pc.skirt_radius_m, pc.line_length_m
    return el.line_count * el.line_spring_N_m, r0, ls0, math.sqrt(ls0 * ls0 - r0 * r0)


def test_default_spring_constants_are_the_reports_main_values():
    # reference section 10, [read] from MAIN: KR = 34,211 lb/ft, KLS = 69.46 lb/ft per line
    # (N = 120), zeta = 0.05 lb s/ft (config/srb_main.yaml: 0.72970 N s/m). The printed
    # values have 5, 4 and 5 digits.
    el = scenario_from("cases/main_pendulum_elastic").model.elastic
    assert el.riser_spring_N_m / (LB / FT) == pytest.approx(34211.0, rel=2e-5)
    assert el.line_spring_N_m / (LB / FT) == pytest.approx(69.46, rel=1e-4)
    assert el.line_count == 120
    assert el.damping_N_s_m / (LB / FT) == pytest.approx(0.05, rel=1e-5)
    assert el.model == "dynamic" and el.initial_stretch == "loaded"


def test_static_stretch_under_the_hanging_payload_is_its_load_over_the_spring_constants():
    # Steady vertical descent at constant density: the canopy's drag holds the system,
    # the payload hangs on the riser with the load W = m3 g - q S3 CT3(0) (its weight
    # less its own drag), q from (m1 + m3) g = q (S1 CT1 + S3 CT3). The run starts
    # unstressed, so the stretch is reached by the dynamics, not set by the start.
    rho = 1.1
    sc = scenario_from("srb_main", **over(rho, riser={"initial_stretch": "unstressed"},
                                          initial={"altitude_m": 5000.0}))
    m = sc.model
    m1 = (m.parachute.canopy_mass_kg + m.parachute.line_mass_kg) * m.parachute.count
    m3, g = m.payload.mass_kg, m.gravity_mps2
    cds = (m.parachute.cluster_area_m2 * m.parachute_aero.tangent(0.0)
           + m.payload.reference_area_m2 * m.payload_aero.tangent(0.0))
    q = (m1 + m3) * g / cds
    w = m3 * g - q * m.payload.reference_area_m2 * m.payload_aero.tangent(0.0)
    sim = Simulation(sc)
    step_n(sim, 16 * 90)                               # 90 s
    assert not sim.finished
    ev = sim.evaluate()
    # the descent settles with time constant ~1.3 s and the bounce is damped by the
    # canopy's drag (~0.2 s): after 90 s what is left is round-off
    assert ev.tension_N == pytest.approx(w, rel=1e-9)
    kr = m.elastic.riser_spring_N_m
    assert ev.riser_length_m - m.riser_length_m == pytest.approx(w / kr, rel=1e-8)
    # lines: N K_LS (Ls - Ls0) cos(gamma) = W with sin(gamma) = R0 / Ls (eq. 46)
    nk, r0, ls0, a0 = line_cone(sc)
    ls = brentq(lambda s: nk * (s - ls0) * math.sqrt(s * s - r0 * r0) / s - w, ls0, 2 * ls0,
                xtol=1e-14)
    assert ev.line_length_m - ls0 == pytest.approx(ls - ls0, rel=1e-8)
    # and the geometry: the attach point hangs that much further below the canopy
    # (r_O is the unstretched confluence point, a point of the canopy)
    x = sim.x
    R3 = quat_to_dcm(x[16:20])
    attach = x[13:16] + np.array([-m.payload.attach_to_cm_m * R3[i] for i in (2, 5, 8)])
    reach = np.linalg.norm(attach - x[0:3])
    assert reach == pytest.approx(m.riser_length_m + w / kr + math.sqrt(ls * ls - r0 * r0) - a0,
                                  rel=1e-10)


def test_axial_bounce_frequency_is_that_of_two_masses_on_the_series_springs():
    # Aerodynamics off, gravity on, vertical: the bodies fall together and the riser
    # carries T = g m1A m3 / (MP + m3) (gravity acts on m1, inertia is MP = m1 + m1A).
    # A small relative velocity starts the axial oscillation, whose frequency is
    # sqrt(K (1/m1,eff + 1/m3)) with m1,eff = MP (on the axis the riser force has no
    # moment, so only translational inertia, apparent mass included, takes part) and
    # K the series stiffness at the static point, 1/K = 1/K_R + 1/F_L'(delta), F_L the
    # lines' axial force as a function of the confluence point's offset delta.
    sc = scenario_from("srb_main", **over(model={"aerodynamics": False},
                                          initial={"altitude_m": 5000.0}))
    model = Model(sc.model)
    x0 = start(model, sc)
    x0[22] += 0.01                                     # payload 1 cm/s faster, downward
    st = model.elastic_state(x0)
    lcm, m1, mp, *_ = model.mass.at_line_length(1.0, st["line_length_m"])
    m3 = model.m3
    nk, r0, ls0, a0 = line_cone(sc)
    ls = st["line_length_m"]
    a = a0 + st["delta_m"]
    dfl = nk * (a * a / (ls * ls) + (ls - ls0) * r0 * r0 / ls ** 3)
    k = 1.0 / (1.0 / sc.model.elastic.riser_spring_N_m + 1.0 / dfl)
    omega = math.sqrt(k * (1.0 / mp + 1.0 / m3))
    sol = solve_ivp(lambda t, y: model.rhs(t, y, CALM), (0.0, 20.0), x0, method="DOP853",
                    rtol=1e-11, atol=1e-11, t_eval=np.linspace(0.0, 20.0, 8001))
    length = np.array([model.elastic_state(y)["riser_length_m"] for y in sol.y.T])
    s = length - length.mean()
    up = np.flatnonzero((s[:-1] < 0.0) & (s[1:] >= 0.0))
    tc = sol.t[up] - s[up] * (sol.t[up + 1] - sol.t[up]) / (s[up + 1] - s[up])
    period = (tc[-1] - tc[0]) / (len(tc) - 1)
    # ~11 periods, crossings interpolated on a 2.5 ms grid: ~1e-6; the amplitude
    # (3 mm) makes the spring's nonlinearity ~1e-6; the dashpot shifts it by ~1e-10
    assert len(tc) >= 8
    assert 2.0 * math.pi / period == pytest.approx(omega, rel=1e-5)   # measured 1.5e-7
    # and the period is not that of the riser alone or of the rigid payload on the lines
    assert 2.0 * math.pi / omega > 1.2 * 2.0 * math.pi / math.sqrt(
        sc.model.elastic.riser_spring_N_m * (1.0 / mp + 1.0 / m3))


def energies(model, x, g):
    """(kinetic, gravitational, spring) energy of state x, J (constant density 1.0)."""
    st = model.elastic_state(x)
    lcm, m1, mp, ixx, izz, _, _ = model.mass.at_line_length(1.0, st["line_length_m"])
    p0 = np.array([0.0, 0.0, lcm - st["delta_m"]])     # r_O from the parachute CM
    R1 = np.array(quat_to_dcm(x[3:7] / np.linalg.norm(x[3:7]))).reshape(3, 3)
    w1, w3 = x[10:13], x[23:26]
    r_cm1 = x[0:3] - R1 @ p0
    v_cm1 = x[7:10] - R1 @ np.cross(w1, p0)
    i3 = np.array(model.i3)
    kinetic = (0.5 * mp * v_cm1 @ v_cm1 + 0.5 * (ixx * (w1[0] ** 2 + w1[1] ** 2) + izz * w1[2] ** 2)
               + 0.5 * model.m3 * x[20:23] @ x[20:23] + 0.5 * (i3 * w3 * w3).sum())
    gravitational = -m1 * g * r_cm1[2] - model.m3 * g * x[15]       # E: z down
    return kinetic, gravitational, st["spring_energy_J"]


def test_energy_balance_holds_with_the_dashpot_work():
    # Aerodynamics off, gravity on, constant density and massless lines: the mass
    # properties are then constant (with line mass they change with the stretch, which
    # the model, as the report's CHUTE, does not differentiate). Kinetic + gravitational
    # + spring energy + the dashpot's dissipated work is constant. A tumbling start with
    # the payload moving toward the canopy slackens the riser and snatches it again. The
    # damping is raised to 2000 N s/m so that its work (~5e-3 of the kinetic energy) is
    # far above the tolerance.
    sc = scenario_from("srb_main", **over(
        model={"aerodynamics": False}, riser={"damping_N_s_m": 2000.0},
        parachute={"line_mass_kg": 0.0},
        initial={"altitude_m": 3000.0, "descent_rate_mps": 20.0,
                 "parachute": {"euler_deg": [5.0, 20.0, 10.0], "rates_deg_s": [6.0, -12.0, 3.0]},
                 "payload": {"euler_deg": [-4.0, -15.0, 30.0], "rates_deg_s": [-20.0, 25.0, 40.0]}}))
    model = Model(sc.model)
    x0 = start(model, sc)
    x0[22] -= 4.0                                      # payload 4 m/s up toward the canopy
    g = sc.model.gravity_mps2

    def f(t, y):
        ev = model.evaluate(t, y[:26], CALM)
        return np.append(ev.derivative, ev.damper_power_W)

    # DOP853 at rtol 1e-12: the balance closes to 2.8e-12 of the initial kinetic energy
    # (1.4e-11 at rtol 1e-10: it is the integration error, falling with the tolerance;
    # the slack/taut kinks cost the integrator its order only locally). Required: 1e-10 of
    # it, 35 times the measured closure and 5e7 times below the dashpot's work, so
    # leaving out 10 % of that work, or any force that does work, fails it.
    sol = solve_ivp(f, (0.0, 20.0), np.append(x0, 0.0), method="DOP853", rtol=1e-12,
                    atol=1e-10, t_eval=np.linspace(0.0, 20.0, 401))
    e = np.array([(*energies(model, y[:26], g), y[26]) for y in sol.y.T])
    total = e.sum(axis=1)
    assert np.max(np.abs(total - total[0])) < 1e-10 * e[0, 0]
    # the test exercised the springs, the slack riser and the dashpot
    length = np.array([model.elastic_state(y[:26])["riser_length_m"] for y in sol.y.T])
    assert np.any(length < model.l2) and e[:, 2].max() > 1e-2 * e[0, 0] and e[-1, 3] > 1e-3 * e[0, 0]


def test_slack_riser_carries_exactly_zero_and_the_snatch_obeys_the_energy_bound():
    # Vertical, aerodynamics off, gravity on: purely axial motion. With s the distance
    # from the unstretched confluence point O0 to the attach point, mu = MP m3/(MP + m3)
    # and F = mu g m1A/MP the relative pull of gravity (it acts on m1, not on the
    # apparent mass), mu s'' = F - T. Multiplying by s' and integrating from any taut
    # instant 1 to the tension peak (s' = 0):
    #     V_peak = mu s1'^2 / 2 + V(s1) + F (s_peak - s1) - W_dashpot
    #           <= mu s1'^2 / 2 + V(s1) + F (s_peak - s1),
    # V the spring energy of riser and lines. With instant 1 just after re-tightening
    # (V(s1) ~ 0) this is the bound "spring energy at the peak <= kinetic energy of the
    # relative motion at re-tightening + work of the static load over the stretch".
    h = 1.0 / 512.0
    sc = scenario_from("srb_main", **over(
        model={"aerodynamics": False},
        integration={"step_s": h, "air_sample_s": h}, output={"interval_s": h},
        initial={"altitude_m": 3000.0, "descent_rate_mps": 20.0}))
    sim = Simulation(sc)
    sim.x[22] -= 3.0                                   # payload 3 m/s up toward the canopy
    model = sim.model
    lcm, m1, mp, *_ = model.mass.at_line_length(1.0, model.ls0)
    m3, g = model.m3, sc.model.gravity_mps2
    mu = mp * m3 / (mp + m3)
    force = mu * g * (mp - m1) / mp
    rows = []
    for _ in range(int(6.0 / h)):
        sim.set_air(*CALM)
        ev = sim.evaluate()
        st = model.elastic_state(sim.x)
        rows.append((sim.t, ev.tension_N, st["riser_length_m"], st["spring_energy_J"],
                     float(np.linalg.norm(sim.x[13:16] - sim.x[0:3])),
                     float(sim.x[22] - sim.x[9]), *ev.derivative[[9, 22]]))
        sim.set_air(*CALM)
        sim.step()
    t, tension, length, spring, s, sdot, a1z, a3z = np.array(rows).T
    slack = length < model.l2
    assert slack.any() and not slack[0]
    # slack: exactly no tension, and each body falls as gravity alone makes it
    assert np.all(tension[slack] == 0.0)
    np.testing.assert_allclose(a3z[slack], g, rtol=0, atol=1e-12)
    np.testing.assert_allclose(a1z[slack], g * m1 / mp, rtol=0, atol=1e-12)
    # the first re-tightening and the tension peak after it
    i1 = np.flatnonzero(slack[:-1] & ~slack[1:])[0] + 1
    ip = i1 + int(np.argmax(tension[i1:i1 + int(2.0 / h)]))
    assert tension[ip] > 0.0 and ip > i1 + 10
    bound = 0.5 * mu * sdot[i1] ** 2 + spring[i1] + force * (s[ip] - s[i1])
    # the peak is sampled every 2 ms (period ~1.7 s: V is low by < 1e-5 of itself); the
    # report's dashpot takes ~1e-4; RK4 at this step is exact to ~1e-9
    assert spring[ip] <= bound * (1.0 + 1e-6)
    assert spring[ip] >= bound * (1.0 - 1e-3)
    # and the run's record of its loads (summary.json) counts that slack interval and
    # reports that snatch (the first peak after it; the later ones are lower)
    # (the peak refined by a parabola through the samples: at 2 ms sampling of a ~1.7 s
    # mode it can only be higher than the sample, by < 1e-5)
    assert sim.loads.slack_events >= 1
    t_peak, snatch = sim.loads.snatch_peaks_N[0]
    assert abs(t_peak - t[ip]) < h and tension[ip] <= snatch <= tension[ip] * (1.0 + 1e-5)
    assert sim.loads.max_snatch_N(sim.max_tension) == snatch


def test_elastic_run_converges_to_the_rigid_one_as_the_springs_stiffen():
    # theta1(t), theta3(t) of the pendulum case over 20 s, riser and line springs both
    # scaled by 100, 1000, 10000: the stretch, and with it the elastic run's difference
    # from the rigid one, is ~T/K. Same integrator and step for all (RK4, 1/512 s keeps
    # the stiffest axial mode, ~370 rad/s, at omega h < 0.75, and its amplitude is ~1/K).
    # Measured: 1.6e-2, 1.6e-3, 1.6e-4 deg (theta1), 1.2e-2, 1.2e-3, 1.2e-4 (theta3).
    # (At x10 the lines still stretch 0.6 m and the ratio is not yet asymptotic.)
    h = 1.0 / 512.0
    integ = {"integration": {"step_s": h, "t_max_s": 20.0}, "output": {"interval_s": 0.0625}}

    def thetas(sc):
        _, rec, _ = run(sc)
        X = np.array(rec.x)
        return np.degrees([[euler_from_quat(x[3:7])[1], euler_from_quat(x[16:20])[1]] for x in X])

    rigid = thetas(scenario_from("cases/main_pendulum", **integ))
    base = scenario_from("cases/main_pendulum_elastic").model.elastic
    diffs = []
    for f in (100.0, 1000.0, 10000.0):
        sc = scenario_from("cases/main_pendulum_elastic",
                           riser={"spring_N_m": base.riser_spring_N_m * f},
                           parachute={"line_spring_N_m": base.line_spring_N_m * f}, **integ)
        diffs.append(np.max(np.abs(thetas(sc) - rigid), axis=0))
    d = np.array(diffs)
    # 1/K gives ratios of 10 per decade; "like 1/K or faster": at least 8, each angle
    assert np.all(d[0] / d[1] > 8.0) and np.all(d[1] / d[2] > 8.0)
    assert np.all(d[2] < 1e-3)


def test_elastic_rates_reproduce_elastic_with_the_sign_fixed_and_the_factor_two():
    # CHUTE/ELASTIC on known signals sampled every 1/32 s. A ramp L = a + b t: the two
    # half-interval averages differ by b DT/2, so L' = b/2 (the code's (AVERA-OVERA)/DT,
    # half the true rate, reproduced). A parabola L = c t^2: successive L' estimates
    # differ by c DT, so L'' = +c (current - previous, the sign erratum fixed; again half
    # the true 2c). Exact to round-off.
    h, dt = 1.0 / 32.0, 1.0
    ramp, parabola = ElasticRates(dt), ElasticRates(dt)
    calls = []
    for n in range(1, 32 * 10 + 1):
        t = n * h
        ramp.sample(t, 2.0 + 0.3 * t, -0.1 * t)
        before = parabola.calls
        parabola.sample(t, 0.05 * t * t, 0.0)
        if parabola.calls != before:
            calls.append(t)
    assert calls[0] == pytest.approx(1.25) and np.allclose(np.diff(calls), dt)   # t = 0.25 + k DT
    assert ramp.rate == pytest.approx([0.15, -0.05], abs=1e-12)
    assert parabola.accel[0] == pytest.approx(0.05, abs=1e-12)


def test_quasi_static_lengths_follow_eqs_46_47_and_the_constraint_holds_them():
    # chuter: after each step the riser length is L_R0 + (F2 - zeta L2')/K_R, the lines
    # satisfy eq. 46, and the projection makes |r_A - r_O| that length (the rigid
    # projection's 1e-13 relative). F2 is the tension of the step's last evaluation.
    sc = scenario_from("cases/main_pendulum_elastic", riser={"elastic_model": "chuter"},
                       integration={"t_max_s": 5.0})
    sim = Simulation(sc)
    model = sim.model
    el = sc.model.elastic
    nk, r0, ls0, a0 = line_cone(sc)
    for _ in range(64):                                # 4 s: ELASTIC at 1.25, 2.25, 3.25 s
        # the lengths use the rates ELASTIC gave before this step (CHUTE computes them,
        # then calls ELASTIC)
        _, rate, _, _, delta_rate, _, _ = model.held
        sim.set_air(*CALM)
        sim.step()
        length, _, _, delta, _, _, ls = model.held
        f2 = model.last_tension
        assert length == pytest.approx(sc.model.riser_length_m
                                       + (f2 - el.damping_N_s_m * rate) / el.riser_spring_N_m,
                                       rel=1e-14)
        assert nk * (ls - ls0) * math.sqrt(ls * ls - r0 * r0) / ls == pytest.approx(
            f2 - el.damping_N_s_m * delta_rate, rel=1e-10)
        sim.set_air(*CALM)
        assert sim.evaluate().riser_length_m == pytest.approx(length, rel=1e-12)
    assert model.rates.calls >= 3


def test_elastic_cases_run_from_the_command_line_and_report_the_riser_keys(tmp_path):
    for case in ("main_pendulum_elastic", "main_scissors_elastic", "main_pendulum"):
        out = tmp_path / case
        code = main(["simulate", str(CONFIG / f"cases/{case}.yaml"), "--out", str(out),
                     "--no-bag", "--quiet"])
        assert code == 0
        s = json.loads((out / "summary.json").read_text())
        assert s["status"] == "complete" and s["end_reason"] == "water_impact"
        if case == "main_pendulum":           # rigid: 0 / 0 / 0 / its largest tension
            assert (s["riser_stretch_max_m"], s["line_stretch_max_m"], s["slack_events"]) == (0, 0, 0)
            assert s["max_snatch_tension_N"] == s["max_riser_tension_N"]
            assert s["elastic_model"] is None
        else:
            # the riser stretches by ~T/K_R = 1.2 m, the lines by ~5 m, and stays taut
            assert 1.0 < s["riser_stretch_max_m"] < 2.0 and 4.0 < s["line_stretch_max_m"] < 8.0
            assert s["slack_events"] == 0 and s["elastic_model"] == "dynamic"
            assert s["riser_projection_max_m"] is None


@pytest.mark.parametrize("riser, message", [
    ({"elastic_model": "spring"}, "must be one of dynamic, chuter"),
    ({"spring_N_m": "stiff"}, "or 'report'"),
    ({"spring_N_m": -1.0}, "must be > 0"),
    ({"initial_stretch": "none"}, "must be one of loaded, unstressed"),
    ({"elastic_model": "chuter", "averaging_interval_s": 0.3}, "whole multiple"),
])
def test_bad_elastic_settings_are_refused_with_the_key(riser, message):
    from chute_common.scenario_file import ConfigError
    with pytest.raises(ConfigError) as err:
        scenario_from("cases/main_pendulum_elastic", riser=riser)
    assert message in str(err.value) and "riser." in str(err.value)


def test_riser_loads_count_slack_intervals_and_take_the_first_peak_after_each():
    # a tension record: taut, slack, a snatch pulse (a sampled parabola with its vertex
    # between samples), a lower later maximum, slack again, a second pulse
    from chute_sim.simulate import RiserLoads
    loads = RiserLoads()
    pulse = lambda t, tc, top: max(0.0, top - 4.0e6 * (t - tc) ** 2)      # noqa: E731
    samples = [(0.0, 5.0), (0.1, 3.0), (0.2, 0.0), (0.3, 0.0)]
    samples += [(0.3 + 0.1 * k, pulse(0.3 + 0.1 * k, 0.75, 1.0e6)) for k in range(1, 9)]
    samples += [(1.2, 2.0e5), (1.3, 3.0e5), (1.4, 0.0), (1.5, 4.0e5), (1.6, 2.0e5)]
    for t, tension in samples:
        loads.add(t, tension, 0.0, 0.0)
    assert loads.slack_events == 2
    # the parabola's vertex is found exactly from three samples of it
    assert loads.snatch_peaks_N[0] == pytest.approx((0.75, 1.0e6), rel=1e-12)
    # the second pulse's first sample after slack is its largest: kept as sampled
    assert loads.snatch_peaks_N[1] == (1.5, 4.0e5)
    assert loads.max_snatch_N(5.0) == pytest.approx(1.0e6, rel=1e-12)
    assert RiserLoads().max_snatch_N(7.0) == 7.0       # no slack: the largest tension


def test_springs_too_soft_end_the_run_failed_not_complete():
    """CHUTER's quasi-static lines with a 1e-5 N/m line spring from an unstressed start
    stretch to ~5e8 m in the first step, and the payload 'reached the water' at
    t = 8e-21 s; that run used to end complete. It is a numerical fault naming the lines.
    The shipped elastic cases (report springs, ~7 % stretch under the weight) stay far
    inside the bound: test_golden runs them to the water."""
    from chute_sim.simulate import STRETCH_DOMAIN, NumericalFault, run
    sc = scenario_from("cases/main_pendulum_elastic",
                       parachute={"line_spring_N_m": 1.0e-5},
                       riser={"elastic_model": "chuter", "initial_stretch": "unstressed"})
    with pytest.raises(NumericalFault, match="suspension lines stretched to .* more than 2 "
                                             "times their unstretched"):
        run(sc)
    sim, records, _ = run(scenario_from("cases/main_pendulum_elastic",
                                        integration={"t_max_s": 10.0}))
    stretch = max(np.max(records.info[:, S.I_LINE_LENGTH]) / sim.model.ls0,
                  np.max(records.riser_length) / sim.model.l2)
    assert 1.0 < stretch < 0.6 * STRETCH_DOMAIN      # a real run is stretched, far from it
