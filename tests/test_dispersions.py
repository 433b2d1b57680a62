"""The dispersion file: its schema and errors, the distributions, the per-run streams.

No input here is calibrated on a target: the distributions are checked against their
textbook moments, the streams against numpy's SeedSequence spawning.
"""
from __future__ import annotations

import contextlib
import io
import math

import numpy as np
import pytest
import yaml

from chute_common.errors import ConfigError
from chute_analysis.app.cli import main
from chute_analysis.studies.case_runs import Case
from chute_analysis.studies.dispersions import load_dispersions, parse_dispersions, run_seed
from chute_analysis.studies.dispersions import check_extremes

from conftest import CONFIG

CASE = CONFIG / "cases" / "main_vertical_wind.yaml"
N = 40_000
U = np.random.default_rng(20240601).random(N)


@pytest.fixture(scope="module")
def case():
    return Case.load(CASE)


def one(case, spec, key="riser.length_m"):
    d = parse_dispersions({"name": "t", "dispersions": {key: {**spec, "source": "test"}}},
                          "t.yaml", case.data, case.source)
    return d.entries[0]


def sample(entry, nominal=None):
    return np.array([entry.value(float(u), nominal) for u in U])


# Sampling tolerances: with N = 40,000 draws the standard error of a mean is sigma/200
# and of a standard deviation about sigma/283; 5 standard errors keep the false-alarm
# rate below 1e-6 and still catch a 10 % change of sigma (28 standard errors).

def test_normal_absolute_is_centred_on_the_nominal_with_its_sigma(case):
    x = sample(one(case, {"distribution": "normal", "sigma": 0.5}))
    assert abs(x.mean() - 20.4216) < 5 * 0.5 / 200
    assert abs(x.std() - 0.5) < 5 * 0.5 / 283


def test_relative_normal_scales_with_the_nominal_it_is_given(case):
    e = one(case, {"distribution": "normal", "relative": True, "sigma": 0.1})
    x = sample(e, nominal=30.0)               # a design's riser length, not the case's
    assert abs(x.mean() - 30.0) < 5 * 3.0 / 200
    assert abs(x.std() - 3.0) < 5 * 3.0 / 283


def test_truncated_normal_stays_in_its_bounds_with_the_truncated_mean(case):
    e = one(case, {"distribution": "truncated_normal", "mean": 20.0, "sigma": 1.0,
                   "low": 19.5, "high": 22.0})
    x = sample(e)
    assert x.min() >= 19.5 and x.max() <= 22.0
    a, b = -0.5, 2.0                          # bounds in sigmas
    phi = lambda z: math.exp(-z * z / 2) / math.sqrt(2 * math.pi)       # noqa: E731
    Phi = lambda z: 0.5 * (1 + math.erf(z / math.sqrt(2)))             # noqa: E731
    mean = 20.0 + (phi(a) - phi(b)) / (Phi(b) - Phi(a))
    assert abs(x.mean() - mean) < 5 * 1.0 / 200


def test_uniform_lognormal_triangular_have_their_textbook_moments(case):
    x = sample(one(case, {"distribution": "uniform", "low": 19.0, "high": 21.0}))
    assert x.min() >= 19.0 and x.max() < 21.0
    assert abs(x.std() - 2.0 / math.sqrt(12)) < 5 * 0.577 / 283
    x = sample(one(case, {"distribution": "lognormal", "median": 20.0, "sigma_ln": 0.1}))
    assert abs(np.median(np.log(x)) - math.log(20.0)) < 5 * 0.1 * 1.25 / 200
    assert abs(np.log(x).std() - 0.1) < 5 * 0.1 / 283
    x = sample(one(case, {"distribution": "triangular", "low": 18.0, "mode": 19.0,
                          "high": 23.0}))
    sd = math.sqrt((18 ** 2 + 19 ** 2 + 23 ** 2 - 18 * 19 - 18 * 23 - 19 * 23) / 18)
    assert abs(x.mean() - 20.0) < 5 * sd / 200
    assert abs(x.std() - sd) < 5 * sd / 283


def test_choice_draws_each_value_at_its_weight(case):
    e = one(case, {"distribution": "choice", "values": [2, 3, 4], "weights": [1, 2, 1]},
            key="parachute.count")
    x = sample(e)
    for v, p in ((2, 0.25), (3, 0.5), (4, 0.25)):
        frac = np.mean(x == v)
        assert abs(frac - p) < 5 * math.sqrt(p * (1 - p) / N)


def test_modulo_wraps_a_heading_into_0_360(case):
    e = one(case, {"distribution": "normal", "mean": 5.0, "sigma": 10.0, "modulo": 360.0},
            key="environment.wind.to_heading_deg")
    x = sample(e)
    assert x.min() >= 0.0 and x.max() < 360.0 and np.mean(x > 300.0) > 0.25


def test_run_seed_is_the_spawned_child_of_the_master_seed():
    children = np.random.SeedSequence(42).spawn(10)
    for r in (0, 3, 9):
        assert run_seed(42, r) == int(children[r].generate_state(1, np.uint64)[0] >> np.uint64(1))
    assert run_seed(42, 3) != run_seed(43, 3) and run_seed(42, 3) != run_seed(42, 4)


def test_a_run_draws_the_same_inputs_whatever_else_runs(case):
    d = load_dispersions(CONFIG / "dispersions" / "srb_main.yaml", case.data, case.source)
    a = d.draw(run_seed(7, 123))
    _ = [d.draw(run_seed(7, r)) for r in range(5)]              # other runs in between
    assert d.draw(run_seed(7, 123)) == a
    assert list(a) == d.columns
    gust = a["environment.gust.seed"]
    assert isinstance(gust, int) and gust % 2 == 1 and 0 < gust < 2 ** 31


def test_every_shipped_entry_names_its_source_and_its_extremes_are_valid(case):
    d = load_dispersions(CONFIG / "dispersions" / "srb_main.yaml", case.data, case.source)
    assert len(d.entries) >= 20 and d.streams
    assert all(len(e.source) > 20 for e in d.entries)
    check_extremes(d, case)


@pytest.mark.parametrize("entry, message", [
    ({"riser.lenght_m": {"distribution": "normal", "sigma": 1, "source": "x"}},
     "t.yaml: dispersions = 'riser.lenght_m' (not a key of the scenario"),
    ({"riser.length_m": {"distribution": "normal", "sigma": 1}},
     "dispersions[riser.length_m].source = <missing> (required key is missing)"),
    ({"riser.length_m": {"distribution": "gauss", "sigma": 1, "source": "x"}},
     "dispersions[riser.length_m].distribution = 'gauss' (must be one of normal"),
    ({"riser.length_m": {"distribution": "normal", "sigma": -1, "source": "x"}},
     "dispersions[riser.length_m].sigma = -1 (must be >= 0)"),
    ({"riser.length_m": {"distribution": "uniform", "low": 2, "high": 1, "source": "x"}},
     "dispersions[riser.length_m].high = 1 (must be > 2)"),
    ({"riser.length_m": {"distribution": "normal", "sigma": 1, "spread": 2, "source": "x"}},
     "dispersions[riser.length_m].spread = 2 (unknown key"),
    ({"name": {"distribution": "normal", "sigma": 1, "source": "x"}},
     "dispersions = 'name' (the scenario's name is 'main_vertical_wind', not a number)"),
])
def test_a_bad_entry_is_refused_in_one_line_naming_it(case, entry, message):
    with pytest.raises(ConfigError) as info:
        parse_dispersions({"name": "t", "dispersions": entry}, "t.yaml", case.data, case.source)
    text = str(info.value)
    assert message in text and "\n" not in text


def test_a_seed_stream_must_replace_a_seed_the_case_has(case):
    with pytest.raises(ConfigError, match=r"streams = 'environment.turbulence.seed' \(not an "
                                          "integer seed of the scenario"):
        parse_dispersions({"name": "t", "streams": {"environment.turbulence.seed":
                                                    {"source": "x"}}},
                          "t.yaml", case.data, case.source)


def test_a_bounded_entry_reaching_a_refused_value_is_caught_on_load(case):
    d = parse_dispersions({"name": "t", "dispersions": {"riser.length_m": {
        "distribution": "uniform", "low": -1.0, "high": 20.0, "source": "x"}}},
        "t.yaml", case.data, case.source)
    with pytest.raises(ConfigError, match=r"dispersions\[riser.length_m\] = -1.0 \(reaches a "
                                          r"value the scenario refuses: .*riser.length_m = "
                                          r"-1.0 \(must be > 0\)"):
        check_extremes(d, case)


def test_the_command_refuses_a_bad_dispersion_file_with_exit_2_and_one_line(tmp_path):
    bad = tmp_path / "d.yaml"
    bad.write_text(yaml.safe_dump({"name": "d", "dispersions": {
        "riser.length_m": {"distribution": "normal", "sigma": "wide", "source": "x"}}}))
    err = io.StringIO()
    with contextlib.redirect_stderr(err):
        code = main(["montecarlo", str(CASE), "--dispersions", str(bad), "--runs", "2",
                     "--out", str(tmp_path / "out"), "--quiet"])
    lines = err.getvalue().strip().splitlines()
    assert code == 2 and len(lines) == 1
    assert "dispersions[riser.length_m].sigma = 'wide' (must be a number)" in lines[0]
    assert not (tmp_path / "out").exists()
