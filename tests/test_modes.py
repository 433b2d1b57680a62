"""Modes: the eigen/mode code on linear systems with known answers, and the rigid
model's modes at steady descent against the report (Fig. A3) and the nonlinear model."""
import json
import math

import numpy as np
import pytest
from scipy.optimize import curve_fit

from chute_analysis.stability.linearize import jacobian
from chute_analysis.stability.locus import CALM, steady_descent_state
from chute_analysis.stability.modes import analyze
from chute_env.atmosphere import density
from chute_sim.dynamics import Model
from chute_sim.simulate import Simulation

from conftest import scenario_from

# -- the eigen-decomposition ------------------------------------------------------------------


def test_the_direct_lapack_call_is_scipy_eig_to_the_last_bit():
    """modes._geev calls dgeev as scipy.linalg.eig does (routine, workspace, assembly of
    the conjugate pairs' vectors), without its checks: the same eigenvalues and left and
    right vectors exactly, for real, complex and mixed spectra, and the input is kept."""
    import scipy.linalg

    from chute_analysis.stability.modes import _geev
    rng = np.random.default_rng(11)
    mats = [rng.normal(size=(n, n)) for n in (1, 2, 5, 10, 12, 22) for _ in range(20)]
    mats += [m + m.T for m in mats[:20]]                       # real spectra
    for a in mats:
        keep = a.copy()
        w, vl, vr = scipy.linalg.eig(a, left=True, right=True)
        w2, vl2, vr2 = _geev(a)
        assert np.array_equal(a, keep)
        assert vl.dtype == vl2.dtype and vr.dtype == vr2.dtype
        assert np.array_equal(w, w2) and np.array_equal(vl, vl2) and np.array_equal(vr, vr2)
        assert np.array_equal(scipy.linalg.eigvals(a), _geev(a, vectors=False))
    with pytest.raises(ValueError, match="infs or NaNs"):
        _geev(np.array([[1.0, np.nan], [0.0, 1.0]]))


# -- linear systems with known eigenvalues ---------------------------------------------------


def test_damped_two_mass_chain_has_its_analytic_modes():
    # wall - k - m - k - m, proportional damping C = a M + b K: modal frequencies
    # w^2 = (k/m)(3 -+ sqrt 5)/2, zeta = a/(2 w) + b w/2, lambda = -zeta w +- i w sqrt(1 - zeta^2)
    m, k, a, b = 2.0, 50.0, 0.1, 0.004
    K = k * np.array([[2.0, -1.0], [-1.0, 1.0]])
    M = m * np.eye(2)
    C = a * M + b * K
    A = np.block([[np.zeros((2, 2)), np.eye(2)],
                  [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
    table = analyze(A)
    assert len(table.modes) == 2 and all(md.omega > 0 for md in table.modes)
    for md, r in zip(table.modes, ((3.0 + math.sqrt(5.0)) / 2.0, (3.0 - math.sqrt(5.0)) / 2.0)):
        wn = math.sqrt(k / m * r)
        zeta = a / (2.0 * wn) + b * wn / 2.0
        # LAPACK on a 4x4 of O(50) entries: ~1e-14 relative
        assert md.natural_frequency == pytest.approx(wn, rel=1e-12)
        assert md.zeta == pytest.approx(zeta, rel=1e-11)
        assert md.sigma == pytest.approx(-zeta * wn, rel=1e-11)
        assert md.omega == pytest.approx(wn * math.sqrt(1.0 - zeta * zeta), rel=1e-12)
        assert md.period_s == pytest.approx(2.0 * math.pi / md.omega, rel=1e-15)
        assert md.time_to_half_s == pytest.approx(math.log(2.0) / (zeta * wn), rel=1e-11)
        assert md.time_to_double_s is None and md.stable is True


def rotation_block(sigma, omega):
    return np.array([[sigma, omega], [-omega, sigma]])


def block_system():
    """sigma +- i omega pairs on (a, a) and (b, b), a growing real root on c, a free one on d."""
    A = np.zeros((6, 6))
    A[0:2, 0:2] = rotation_block(-0.3, 2.0)
    A[2:4, 2:4] = rotation_block(0.05, 0.5)
    A[4, 4] = 0.7
    return A, ("a", "a", "b", "b", "c", "d")


def test_block_diagonal_system_gives_each_mode_to_its_own_group():
    A, groups = block_system()
    table = analyze(A, groups=groups)
    by = {md.name: md for md in table.modes}
    assert set(by) == {"a", "b", "c", "d"}
    assert by["a"].eigenvalue == pytest.approx(-0.3 + 2.0j, abs=1e-14)
    assert by["b"].eigenvalue == pytest.approx(0.05 + 0.5j, abs=1e-14)
    assert by["b"].stable is False and by["b"].time_to_double_s == pytest.approx(math.log(2) / 0.05)
    assert by["c"].sigma == pytest.approx(0.7) and by["c"].period_s is None
    for name in "abc":
        assert by[name].participation[name] == pytest.approx(1.0, abs=1e-14)
    # the free coordinate is a structural zero, listed last, neither stable nor unstable
    assert by["d"].structural and by["d"].stable is None and table.modes[-1] is by["d"]


def test_participation_does_not_change_when_coordinates_are_rescaled():
    # p_ki = |psi_ik phi_ki| is invariant under z -> D z (units of each coordinate)
    A, groups = block_system()
    rng = np.random.default_rng(3)
    mix = np.eye(6) + 0.3 * rng.standard_normal((6, 6))      # couple everything
    A = mix @ A @ np.linalg.inv(mix)
    D = np.diag([1e-3, 10.0, 1.0, 1e4, 0.2, 7.0])
    one = analyze(A, groups=groups)
    two = analyze(D @ A @ np.linalg.inv(D), groups=groups)
    for m1, m2 in zip(one.modes, two.modes):
        assert m1.eigenvalue == pytest.approx(m2.eigenvalue, abs=1e-9)
        for g in m1.participation:
            # conditioning of the scaled matrix (1e7 spread): 1e-8 absolute on shares
            assert m1.participation[g] == pytest.approx(m2.participation[g], abs=1e-8)


def test_reflection_separates_repeated_modes_of_two_planes():
    # two identical damped pendulums, one per plane: a double eigenvalue whose
    # eigenvectors only the reflection y -> -y pins down
    osc = np.array([[0.0, 1.0], [-4.0, -0.2]])
    A = np.zeros((4, 4))
    A[np.ix_([0, 2], [0, 2])] = osc
    A[np.ix_([1, 3], [1, 3])] = osc
    S = np.diag([1.0, -1.0, 1.0, -1.0])
    table = analyze(A, groups=("riser", "riser", "riser", "riser"), symmetry=S)
    planes = sorted(md.plane for md in table.modes)
    assert planes == ["in-plane", "out-of-plane"]
    assert {md.name for md in table.modes} == {"riser, in-plane", "riser, out-of-plane"}
    for md in table.modes:
        on = [0, 2] if md.plane == "in-plane" else [1, 3]
        off = [1, 3] if md.plane == "in-plane" else [0, 2]
        assert np.max(np.abs(md.vector[off])) < 1e-15 < np.max(np.abs(md.vector[on]))
        assert md.eigenvalue == pytest.approx(-0.1 + math.sqrt(4.0 - 0.01) * 1j, rel=1e-14)


def test_a_mode_within_its_error_estimate_is_undetermined_not_structural():
    # A pair whose sigma the finite-difference error cannot resolve (|sigma| <= 3 x its
    # error estimate) is neither stable nor a structural zero: it keeps its name and the
    # verdict names it. A pair resolved 30-fold is stable as usual.
    A, groups = block_system()
    A2 = A.copy()
    A2[0:2, 0:2] = rotation_block(-1e-4, 2.0)          # sigma -1e-4 ...
    fuzz = np.zeros_like(A)
    fuzz[0, 0] = fuzz[1, 1] = 3e-4                     # ... error estimate 3e-4
    table = analyze(A2, groups=groups, perturbed=(A2 + fuzz, A2 - 2.0 * fuzz))
    (a,) = table.named("a")
    assert not a.resolved and a.stable is None and not a.structural
    level, text = table.verdict()
    assert level == "WARN" and "undetermined: a (" in text
    assert "unstable: " in text and "b (" in text.split("undetermined")[0]
    resolved = analyze(A, groups=groups, perturbed=(A + fuzz * 0.01, A - 0.02 * fuzz))
    assert resolved.named("a")[0].stable is True and resolved.named("a")[0].resolved


def test_mode_table_is_json():
    A, groups = block_system()
    d = json.loads(json.dumps(analyze(A, groups=groups, t=3.0).to_dict()))
    assert d["t"] == 3.0 and len(d["eigenvalues"]) == 6
    keys = {k for md in d["modes"] for k in md}
    assert {"name", "sigma", "omega", "zeta", "period_s", "time_to_half_s", "time_to_double_s",
            "participation", "structural", "stable", "resolved", "error_estimate"} <= keys


# -- the rigid model at steady vertical descent ----------------------------------------------


@pytest.fixture(scope="module")
def steady():
    """main_pendulum's configuration in steady vertical descent at 1828.8 m (6000 ft)."""
    sc = scenario_from("cases/main_pendulum")
    model = Model(sc.model)
    x = steady_descent_state(sc)
    lin = jacobian(model, 0.0, x, CALM)
    return sc, model, x, lin, lin.modes()


def test_steady_descent_is_an_equilibrium_but_for_the_altitude(steady):
    _, model, x, _, _ = steady
    xd = model.rhs(0.0, x, CALM)
    accel = np.concatenate([xd[7:13], xd[20:26]])
    # round-off of accelerations built from ~7e5 N forces over ~7e4 kg: ~1e-14 m/s^2
    assert np.max(np.abs(accel)) < 1e-12
    assert xd[15] == pytest.approx(x[22]) and x[22] > 20.0   # sinking at ~25.7 m/s


def test_steady_descent_has_six_structural_zeros(steady):
    # horizontal position (2 zero columns), and per axisymmetric body its spin angle
    # (symmetry) and spin rate (conserved): 2 + 2 + 2; heading about the vertical is the
    # sum of the two spins when everything is on the vertical
    table = steady[4]
    zeros = [md for md in table.modes if md.structural]
    assert sorted(md.name for md in zeros) == sorted(
        ["drift, in-plane", "drift, out-of-plane", "canopy spin", "canopy spin",
         "payload roll", "payload roll"])
    assert all(abs(md.eigenvalue) < 1e-9 for md in zeros)


def test_altitude_mode_is_the_density_gradient_of_the_descent_speed(steady):
    # frozen-point: an altitude offset dh changes the steady speed by dV/dh dh, so
    # lambda = -dV/dh (E z is down). dV/dh from the force balance alone (two steady
    # states 20 m apart); the fast plunge root (~500x faster) shifts it by ~0.2 %.
    sc, _, x, _, table = steady
    (alt,) = table.named("altitude")
    assert alt.near_zero and not alt.structural

    def speed(h):
        sc_h = scenario_from("cases/main_pendulum", initial={"altitude_m": h})
        return steady_descent_state(sc_h)[22]

    h0 = sc.initial.altitude_m
    dvdh = (speed(h0 + 10.0) - speed(h0 - 10.0)) / 20.0
    assert alt.sigma == pytest.approx(-dvdh, rel=0.01)
    assert alt.omega == 0.0 and alt.sigma < 0.0


def steady_at(altitude_m, **overrides):
    """The steady-descent mode table of main_pendulum at ``altitude_m``."""
    sc = scenario_from("cases/main_pendulum", initial={"altitude_m": altitude_m}, **overrides)
    model = Model(sc.model)
    x = steady_descent_state(sc)
    return sc, model, x, jacobian(model, 0.0, x, CALM).modes()


# Figure A3's points are at ~1,230-1,320 ft (t = 56-60 s of the Fig. A2 run)
A3_ALTITUDE_M = 401.2


def test_long_period_pendulum_matches_report_fig_a3_and_its_validated_value():
    # Calibrated on this target: nothing (k_a was set on the heave root, CT1(0) on the
    # descent rate). Report (reference 16.3): omega 0.247-0.277 rad/s, sigma -0.033 ..
    # -0.0945 1/s at the five Fig. A3 points. Tolerance: the reconstructed ACN, ACM, k_a
    # over +-30 % move omega by up to 3.5 % and sigma by 0.01 1/s (validation.md,
    # sensitivity), so omega within [0.247, 0.277] +- 3.5 % and sigma within the range
    # +- 0.01. That band catches k_a = 1 (0.311 rad/s) and ACN(1) = 0.1; it cannot catch
    # k_a = 0, ACN(1) = 0.6 or a 1.5x riser, which land inside the report's own 12 %
    # spread: the report does not pin this mode more tightly.
    # The second assertion guards the validated value itself: the steady-descent root of
    # the configured inputs, recorded from this model, to 1e-4 relative: the extrapolated
    # Jacobian's eigenvalues move by ~1e-8 over a decade of steps (test_linearize), the
    # mode's error estimate, an upper bound, is 4e-5. A 10 % change of ACN(1), of the riser
    # length or of k_a moves omega by 0.6-0.8 % and fails it.
    _, _, _, table = steady_at(A3_ALTITUDE_M)
    pend = table.named("pendulum")
    assert len(pend) == 2 and pend[0].eigenvalue == pytest.approx(pend[1].eigenvalue, abs=1e-9)
    p = pend[0]
    assert 0.247 * (1 - 0.035) <= p.omega <= 0.277 * (1 + 0.035)
    assert -0.0945 - 0.01 <= p.sigma <= -0.033 + 0.01
    assert p.omega == pytest.approx(PENDULUM_A3_ALTITUDE[0], rel=1e-4)
    assert p.sigma == pytest.approx(PENDULUM_A3_ALTITUDE[1], rel=1e-4)


# main_pendulum at steady descent, 401.2 m, as this model computes it (recorded with the
# configuration of this commit; docs/validation.md prints the same case at 6,000 ft)
PENDULUM_A3_ALTITUDE = (0.2760301, -0.0936984)


def test_long_period_mode_has_the_period_of_a_compound_pendulum_from_the_canopy(steady):
    # In steady descent the canopy's drag holds it almost still laterally, so the system
    # swings like a compound pendulum about the canopy's CP: the payload (mass m3,
    # inertia Iyy3) at d3 = L1 + L2 + L3 below it, the parachute (translational mass MP,
    # weight m1, inertia I*) at d1 = L1 - LCM, all from the same model:
    #     omega^2 = g (m3 d3 + m1 d1) / (Iyy3 + m3 d3^2 + I* + MP d1^2)
    # The pivot is not fixed and the mode is damped (zeta ~0.35), so this is an estimate:
    # the period agrees within 5 % (a wrong riser, payload or length would move it more).
    sc, model, x, _, table = steady
    rho = sc.model.density(sc.initial.altitude_m)
    lcm, m1, mp, ixx1, _, _ = model.mass(rho)
    g = sc.model.gravity_mps2
    d1 = model.l1 - lcm
    d3 = model.l1 + model.l2 + model.l3
    m3, iyy3 = model.m3, model.i3[1]
    omega2 = g * (m3 * d3 + m1 * d1) / (iyy3 + m3 * d3 ** 2 + ixx1 + mp * d1 ** 2)
    period_estimate = 2.0 * math.pi / math.sqrt(omega2)
    (pend, _) = table.named("pendulum")
    assert pend.period_s == pytest.approx(period_estimate, rel=0.05)


def test_payload_pitch_frequency_within_2_percent_of_report_fig_a3():
    # Calibrated on this target: nothing. Report (Fig. A3, reference 16.3): a pair at
    # 1.370-1.377 rad/s. It rests on legible values (SRB mass and pitch inertia, L2, L3,
    # the riser tension): k_a over 0..1 and ACN(1), ACM(1) over +-30 % move it by at most
    # 0.5 % (1.368-1.376 rad/s here), the printout reading of eq. 53 by 0.2 %. 2 % of the
    # report's range covers those with margin and is what the inputs justify; the SRB's
    # pitch inertia 10 % off moves it 4.5 % and fails it (5 % would let that pass). Its
    # damping rests on the reconstructed ACN: only stable and light (zeta < 0.05).
    _, _, _, table = steady_at(A3_ALTITUDE_M)
    pitch = table.named("payload pitch/yaw")
    assert len(pitch) == 2
    assert 1.370 * 0.98 <= pitch[0].omega <= 1.377 * 1.02
    assert 0.0 < pitch[0].zeta < 0.05


def test_heave_roots_sum_to_the_drag_damping_of_the_whole_inertia(steady):
    # At steady vertical descent the vertical motion is a 2-state system (altitude, speed):
    # with both bodies moving together on the rigid riser, (m3 + MP) a = W - D(V, h), and
    # D = W (V/V0)^2 at the balance speed V0, so d(a)/dV = -2 W / ((m3 + MP) V0): the trace
    # of that block, i.e. plunge + altitude roots (the density gradient couples them but
    # leaves the sum). Independent side: the report's legible masses (Table 1: m3 = 4,750
    # slug, MC = 69.9, ML = 81.6 slug) and m1A = k_a rho Vc CLUST with k_a = 1/3 as
    # calibrated on Fig. A3's heave root (reference 7.5) and eq. 49's Vc for D0 = 130 ft:
    # this test does not compare with that calibration target, it checks that the model's
    # vertical dynamics carries exactly that inertia. Tolerance: the Jacobian's error
    # (~1e-7 relative) and the unit conversions' digits (1e-6); 1e-5. A 10 % change of k_a
    # changes the sum by 0.7 %.
    sc, model, x, _, table = steady
    slug = 14.5939029
    m3, m1 = 4750.0 * slug, (69.9 + 81.6) * slug
    d0 = 130.0 * 0.3048
    vc = (2.0 / 3.0) * math.pi * (0.325 * d0) * (0.36 * d0) ** 2
    ev = model.evaluate(0.0, x, CALM)
    mp = m1 + (1.0 / 3.0) * ev.density1_kg_m3 * vc * 3
    v0 = x[22]
    w = (m1 + m3) * 9.805416                   # g = 32.17 ft/s^2 (MAIN)
    (plunge,) = table.named("plunge")
    (alt,) = table.named("altitude")
    assert plunge.omega == 0.0 and alt.omega == 0.0
    assert plunge.sigma + alt.sigma == pytest.approx(-2.0 * w / ((m3 + mp) * v0), rel=1e-5)


def test_every_mode_but_the_fast_riser_pair_decays_at_steady_descent(steady):
    # a model fact, whatever the fast pair does (its sign is the next test's subject)
    table = steady[4]
    growing = [md for md in table.modes if not md.structural and md.sigma >= 0.0]
    assert {md.name for md in growing} <= {"riser, in-plane", "riser, out-of-plane"}
    assert all(md.resolved for md in table.modes)


def test_fast_riser_pair_damping_is_the_centre_of_percussion_estimate(steady):
    # The fast pair (~9.9 rad/s) swings the parachute about its centre of percussion for a
    # force at the confluence point, r_p = I*/(MP LCM) from its CM; with alpha sampled at
    # l_a (the report's CP: L1 - LCM, L1 = ALCM + 0.163 D0, MAIN) and the normal force
    # N = c_N alpha acting at the vent l_n = 0.325 D0 + ALCM - LCM (eq. 74; the config's
    # CN = -CM/1.325 puts it there), its damping is, to leading order,
    #     sigma = -(c_N/V)(r_p - l_a)(r_p - l_n) / (2 (I* + MP r_p^2))
    # (chute_analysis/stability/percussion.py derives it). The geometry here is the
    # report's (0.163 D0, 0.325 D0, written out), the masses, tension and speed the
    # model's. It leaves out the payload's motion and aerodynamics: over k_a 0..1 and ACN,
    # ACM over their ranges it keeps the Jacobian's sign (docs/validation.md) and at the
    # configured inputs it is within 3 % of it; 10 % tolerance. Sampling alpha 10 % of
    # 0.163 D0 further out (or anywhere else the estimate does not assume) moves the
    # Jacobian's sigma by ~30 % and fails it.
    sc, model, x, _, table = steady
    ev = model.evaluate(0.0, x, CALM)
    rho = ev.density1_kg_m3
    lcm, _, mp, ixx, _, _ = model.mass(rho)
    d0 = sc.model.parachute.nominal_diameter_m
    alcm = model.mass.alcm
    l_a = alcm + 0.163 * d0 - lcm
    l_n = 0.325 * d0 + alcm - lcm
    r_p = ixx / (mp * lcm)
    v = x[9]
    c_n = 0.207 * 0.5 * rho * v * v * sc.model.parachute.cluster_area_m2
    sigma = -(c_n / v) * (r_p - l_a) * (r_p - l_n) / (2.0 * (ixx + mp * r_p * r_p))
    riser = table.named("riser")
    assert len(riser) == 2
    for md in riser:
        assert md.sigma == pytest.approx(sigma, rel=0.10)
        assert abs(md.sigma) > 10.0 * md.error_estimate       # not a finite-difference artefact


# -- the linearization predicts the nonlinear response -----------------------------------------


def constant_density_descent(step_s):
    """main_pendulum at the density of 6000 ft (an exact equilibrium), calm, RK4 at step_s.

    The start is at 5000 m so that the sea is out of reach (the density does not change).
    """
    rho = density(1828.8)
    sc = scenario_from("cases/main_pendulum", environment={
        "atmosphere": {"model": "constant", "density_kg_m3": rho}},
        initial={"altitude_m": 5000.0},
        integration={"step_s": step_s, "t_max_s": 200.0, "air_sample_s": step_s},
        output={"interval_s": step_s})
    model = Model(sc.model)
    lin = jacobian(model, 0.0, steady_descent_state(sc), CALM)
    return sc, model, lin


def disturb_along(lin, mode, index, amplitude):
    """Phi(Re(c phi)) with c making coordinate ``index`` real and of size ``amplitude``."""
    v = mode.vector * np.conj(mode.vector[index]) / abs(mode.vector[index]) ** 2
    return np.array(lin.chart.phi(list(amplitude * v.real)))


def simulate(sc, model, x0, t_end, chart, index):
    sim = Simulation(sc)
    sim.x = model.project(x0)
    t, y = [], []
    while sim.t < t_end - 1e-9:
        sim.set_air((0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
        assert sim.step(), f"the run ended at {sim.t:.3f} s ({sim.end_reason})"
        t.append(sim.t)
        y.append(chart.psi(sim.x)[index])
    return np.array(t), np.array(y)


def damped_cosine(t, a, sigma, omega, phase, offset):
    return a * np.exp(sigma * t) * np.cos(omega * t + phase) + offset


def test_nonlinear_pendulum_swing_decays_like_the_linearized_mode():
    # 1 deg of canopy tilt along the in-plane pendulum eigenvector (so this mode alone is
    # excited), 80 s of the nonlinear model, and a least-squares damped cosine fitted
    # to theta1.y after 5 s. Nonlinearity at 1 deg: the cubic CN/CM terms are ~1e-3 of the
    # linear ones; RK4 at 1/32 s is exact to ~1e-8 at 0.27 rad/s. Within 2 %.
    sc, model, lin = constant_density_descent(1.0 / 32.0)
    (mode,) = lin.modes().named("pendulum, in-plane")
    iy = lin.names.index("theta1.y")
    x0 = disturb_along(lin, mode, iy, math.radians(1.0))
    t, y = simulate(sc, model, x0, 80.0, lin.chart, iy)
    k = t >= 5.0
    p0 = (math.radians(1.0), mode.sigma, mode.omega, 0.0, 0.0)
    (a, sigma, omega, _, _), _ = curve_fit(damped_cosine, t[k], y[k], p0=p0)
    assert omega == pytest.approx(mode.omega, rel=0.02)
    assert sigma == pytest.approx(mode.sigma, rel=0.02)


def test_nonlinear_riser_oscillation_changes_at_the_linearized_rate():
    # The fast riser pair's sigma is the nonlinear model's: 1e-4 of riser deflection along
    # its eigenvector grows or decays in the nonlinear model at sigma (+0.012 1/s with the
    # report's formulation). RK4 at 1/128 s: its amplitude error per step at
    # omega h = 0.077 is (omega h)^6/144 ~ 2e-9, i.e. 3e-7 1/s against |sigma| ~ 0.01 1/s.
    # 30 s (x 1.4) fitted by a damped cosine: within 3 % on sigma, 0.1 % on omega.
    sc, model, lin = constant_density_descent(1.0 / 128.0)
    (mode,) = lin.modes().named("riser, in-plane")
    iu = lin.names.index("u.1")
    x0 = disturb_along(lin, mode, iu, 1e-4)
    t, y = simulate(sc, model, x0, 30.0, lin.chart, iu)
    p0 = (1e-4, mode.sigma, mode.omega, 0.0, 0.0)
    (a, sigma, omega, _, _), _ = curve_fit(damped_cosine, t, y, p0=p0)
    assert sigma == pytest.approx(mode.sigma, rel=0.03)
    assert omega == pytest.approx(mode.omega, rel=1e-3)
