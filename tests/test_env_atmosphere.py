"""US Standard Atmosphere 1976 (chute_env.atmosphere) against the standard's tables."""
import math

import numpy as np
import pytest

from chute_env import atmosphere as atm

# U.S. Standard Atmosphere, 1976 (NOAA/NASA/USAF, NASA-TM-X-74335), Table I, as
# transcribed in the test data of the open-source `ambiance` package
# (github.com/airinnova/ambiance, tests/table_data.py).
# Rows by geometric altitude Z (m): (Z, T K, p Pa, rho kg/m^3).
TABLE_BY_GEOMETRIC = [
    (-5000.0, 320.676, 1.77762e5, 1.93113),
    (-2500.0, 304.406, 1.35205e5, 1.54731),
    (0.0, 288.150, 1.01325e5, 1.2250),
    (1000.0, 281.651, 8.98763e4, 1.11166),
    (2000.0, 275.154, 7.95014e4, 1.00655),
    (11000.0, 216.774, 2.26999e4, 3.64801e-1),
    (15000.0, 216.650, 1.21118e4, 1.94755e-1),
    (20000.0, 216.650, 5.52929e3, 8.89097e-2),
    (25000.0, 221.552, 2.54921e3, 4.00837e-2),
]
# Rows by geopotential altitude H (m), the upper layers' bases: (H, T K, p Pa, rho kg/m^3).
TABLE_BY_GEOPOTENTIAL = [
    (32000.0, 228.650, 8.68014e2, 1.32249e-2),
    (47000.0, 270.650, 1.10906e2, 1.42752e-3),
    (51000.0, 270.650, 6.69384e1, 8.61600e-4),
    (61000.0, 242.650, 1.76605e1, 2.53548e-4),
    (71000.0, 214.650, 3.95639e0, 6.42105e-5),
    (80000.0, 196.650, 8.86272e-1, 1.57004e-5),
]
# Same source, speed of sound (m/s) at geometric altitude.
SPEED_OF_SOUND = [(-5000.0, 358.986), (0.0, 340.294), (11000.0, 295.154)]

# The table prints 6 significant figures (half a unit is <= 5e-6 relative) and T to
# 0.001 K; the tolerances are twice that rounding.
REL = 1e-5
T_ABS = 1e-3


def geometric_of(big_h):
    """Inverse of H = r0 Z / (r0 + Z)."""
    return atm.R0_M * big_h / (atm.R0_M - big_h)


@pytest.mark.parametrize("z, t, p, rho", TABLE_BY_GEOMETRIC)
def test_properties_match_ussa1976_table_at_geometric_altitudes(z, t, p, rho):
    rho_c, p_c, t_c = atm.properties(z)
    assert t_c == pytest.approx(t, abs=T_ABS)
    assert p_c == pytest.approx(p, rel=REL)
    assert rho_c == pytest.approx(rho, rel=REL)


@pytest.mark.parametrize("big_h, t, p, rho", TABLE_BY_GEOPOTENTIAL)
def test_properties_match_ussa1976_table_at_upper_layer_bases(big_h, t, p, rho):
    rho_c, p_c, t_c = atm.properties(geometric_of(big_h))
    assert t_c == pytest.approx(t, abs=T_ABS)
    assert p_c == pytest.approx(p, rel=REL)
    assert rho_c == pytest.approx(rho, rel=REL)


@pytest.mark.parametrize("z, a", SPEED_OF_SOUND)
def test_speed_of_sound_matches_ussa1976_table(z, a):
    _, _, t = atm.properties(z)
    assert atm.speed_of_sound(t) == pytest.approx(a, rel=REL)


def test_sea_level_is_1_2250_kg_m3_101325_pa_288_15_k():
    rho, p, t = atm.properties(0.0)
    # 1.2250 is printed to 5 figures: half a unit is 4e-5 relative.
    assert rho == pytest.approx(1.2250, rel=4e-5)
    assert p == 101325.0
    assert t == 288.15


def test_troposphere_equals_1962_formula_of_reference_section_7_3():
    # rho = 1.22500 (1 - 2.25577e-5 H)^4.2559 with H geopotential. The printed exponent
    # 4.2559 rounds g0 M0 / (R* L) - 1 = 4.255877; the difference times |ln(T/T0)| <= 0.285
    # at 11 km is 7e-6, so 1e-5 relative bounds the agreement.
    z = np.linspace(-5000.0, 11000.0, 161)
    big_h = atm.geopotential_altitude(z)
    formula = 1.22500 * (1.0 - 2.25577e-5 * big_h) ** 4.2559
    rho, _, _ = atm.properties(z)
    np.testing.assert_allclose(rho, formula, rtol=1e-5)


def test_scalar_density_agrees_with_vectorised_path():
    z = np.concatenate([np.linspace(atm.Z_MIN_M, atm.Z_MAX_M, 2001),
                        np.random.default_rng(0).uniform(atm.Z_MIN_M, atm.Z_MAX_M, 2000)])
    scalar = np.array([atm.density(float(h)) for h in z])
    rho, _, _ = atm.properties(z)
    # Same formulas in a different arrangement: agreement to rounding.
    np.testing.assert_allclose(scalar, rho, rtol=1e-12)


@pytest.mark.parametrize("big_h", [11000.0, 20000.0, 32000.0, 47000.0, 51000.0, 71000.0])
def test_properties_are_continuous_across_layer_base(big_h):
    z = geometric_of(big_h)
    dz = 1e-4   # m; the natural change over 2 dz is < 5e-8 relative (scale height > 5 km)
    rho, p, t = atm.properties(np.array([z - dz, z + dz]))
    for q in (rho, p, t):
        assert q[1] == pytest.approx(q[0], rel=1e-7)
    assert atm.density(z - dz) == pytest.approx(atm.density(z + dz), rel=1e-7)


@pytest.mark.parametrize("bad", [-5000.5, 86000.5, math.nan])
def test_scalar_density_refuses_altitude_outside_range(bad):
    with pytest.raises(ValueError, match=r"-5000 m to 86000 m") as info:
        atm.density(bad)
    assert repr(bad) in str(info.value)


def test_vectorised_properties_name_the_first_altitude_outside_range():
    with pytest.raises(ValueError, match=r"h_m = 90000\.0 m .*-5000 m to 86000 m"):
        atm.properties([0.0, 1000.0, 90000.0, -9000.0])


def test_range_ends_are_accepted():
    rho, _, t = atm.properties([atm.Z_MIN_M, atm.Z_MAX_M])
    # 86 km is H = 84.852 km, T_M = 214.65 - 2.0 (84.852 - 71) = 186.946 K (Table 4 layers).
    assert t[1] == pytest.approx(186.946, abs=T_ABS)
    assert atm.density(atm.Z_MIN_M) == pytest.approx(rho[0], rel=1e-12)


def test_the_compiled_layers_are_the_vectorised_table_to_the_last_bit():
    """properties() runs a compiled loop over the altitudes; it must give the bits of the
    layer formula written as numpy array operations (this test's own copy: the form the
    module had before it was compiled), on 200,000 altitudes across every layer and at the
    layer bases, or the sensors' and the environment's bytes would change."""
    from chute_env import atmosphere as A
    rng = np.random.default_rng(11)
    h = np.concatenate([rng.uniform(A.Z_MIN_M, A.Z_MAX_M, 200_000),
                        np.array([-5000.0, 0.0, 11000.0, 11019.1, 20000.0, 32000.0, 47000.0,
                                  51000.0, 71000.0, 86000.0])])
    big_h = A.R0_M * h / (A.R0_M + h)
    i = np.clip(np.searchsorted(A._H_BASE_ARR, big_h, side="right") - 1, 0, len(A._H_BASE) - 1)
    h_b, t_b, p_b, lapse = A._H_BASE_ARR[i], A._T_BASE_ARR[i], A._P_BASE_ARR[i], A._LAPSE_ARR[i]
    temp = t_b + lapse * (big_h - h_b)
    iso = lapse == 0.0
    with np.errstate(over="ignore", invalid="ignore"):
        p = np.where(iso, p_b * np.exp(-A._GMR * (big_h - h_b) / t_b),
                     p_b * (t_b / temp) ** (A._GMR / np.where(iso, 1.0, lapse)))
    rho = p * A.M0 / (A.R_STAR * temp)
    got = A.properties(h)
    for name, want, have in zip(("rho", "p", "T"), (rho, p, temp), got):
        assert np.array_equal(want, have), name
    # a scalar altitude gives scalars; out of range (or NaN) is named
    assert all(isinstance(v, np.float64) for v in A.properties(1500.0))
    for bad in (86000.5, float("nan")):
        with pytest.raises(ValueError, match="outside the US Standard Atmosphere"):
            A.properties([0.0, bad])
