"""The dispersion file: which scenario keys are dispersed, how, and the per-run draws.

A dispersion file is YAML, read with the scenario loader (safe, no duplicate keys) and
checked key by key; an error is one line naming the file, the entry and the rule::

    name: srb_main
    description: what is dispersed and why
    dispersions:                     # scenario key path -> distribution
      environment.wind.plateau_mps:
        distribution: normal         # normal | truncated_normal | uniform | lognormal
        sigma: 2.1                   #   | triangular | choice
        source: "why this value"     # required: a source or a stated assumption
      parachute.aero.tangent.polynomial.0:
        distribution: normal
        relative: true               # the distribution is of value / nominal
        sigma: 0.05
        source: "..."
    streams:                         # per-run random streams: an integer seed each run
      environment.gust.seed: {source: "..."}
    stability: {every_s: 5.0}        # when the stability margin is taken (optional;
                                     # default: the case's analysis schedule)

Distributions and their parameters (absolute: in the key's unit; ``relative: true``:
as a ratio to the nominal value, value = nominal * draw). A location left out is the
nominal value (absolute) or 1 (relative):

==================  =================================================================
normal              ``mean``, ``sigma``
truncated_normal    ``mean``, ``sigma``, ``low``, ``high`` (the normal cut to [low, high])
uniform             ``low``, ``high``
lognormal           ``median``, ``sigma_ln`` (standard deviation of the natural log)
triangular          ``low``, ``mode``, ``high``
choice              ``values`` (numbers), ``weights`` (optional, >= 0)
==================  =================================================================

``modulo: 360`` wraps the drawn value into [0, 360) (headings).

Draws. Run r of master seed S has its own stream: the r-th child of
``numpy.random.SeedSequence(S)`` (``spawn_key = (r,)``, whatever the number of runs or
the worker that runs it), which gives the run's integer ``seed`` (its first 63 bits).
``numpy.random.default_rng(seed).random(n)`` then gives one uniform number per entry,
entries in file order and streams after them, and each value is the inverse CDF of its
distribution at that number. So a run's inputs depend on S and r alone, and the row's
``seed`` reproduces them.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from scipy import special

from chute_common.errors import MISSING, ConfigError
from chute_common.scenario_file import Section, load_yaml

__all__ = ["Distribution", "Dispersions", "load_dispersions", "parse_dispersions",
           "run_seed", "get_dotted", "check_extremes", "DISTRIBUTIONS", "STREAM_SEED_LIMIT"]

DISTRIBUTIONS = ("normal", "truncated_normal", "uniform", "lognormal", "triangular", "choice")
# stream seeds are odd integers below 2^31: valid for both gust generators (RANDU needs
# an odd seed below 2^35) and the Dryden turbulence (numpy: any integer >= 0)
STREAM_SEED_LIMIT = 2 ** 31
MAX_ENTRIES = 500


def get_dotted(data: Any, key: str) -> Any:
    """The value at dotted ``key`` (list entries by index), or :data:`MISSING`."""
    node = data
    for part in key.split("."):
        if isinstance(node, dict):
            if part not in node:
                return MISSING
            node = node[part]
        elif isinstance(node, list):
            if not part.isdigit() or int(part) >= len(node):
                return MISSING
            node = node[int(part)]
        else:
            return MISSING
    return node


def run_seed(master_seed: int, run: int) -> int:
    """The integer seed of run ``run``: the first 63 bits of SeedSequence child ``run``."""
    child = np.random.SeedSequence(master_seed, spawn_key=(int(run),))
    return int(child.generate_state(1, np.uint64)[0] >> np.uint64(1))


@dataclass(frozen=True)
class Distribution:
    """One dispersed key: its distribution, parameters and source.

    ``params`` are in the key's unit, or ratios to the nominal when ``relative``; a
    location that is None stands for the nominal value, given at draw time (so a
    dispersion follows a design study's value of the key, not only the case's).
    """

    key: str
    kind: str
    params: dict
    relative: bool
    modulo: float | None
    source: str
    nominal: Any                # the case's value of the key

    def resolved(self, nominal) -> dict:
        """The parameters with the nominal-valued location filled in."""
        p = dict(self.params)
        for k in ("mean", "median", "mode"):
            if k in p and p[k] is None:
                p[k] = float(nominal)
        if self.kind == "truncated_normal" and not p["low"] <= p["mean"] <= p["high"]:
            raise ConfigError("", f"dispersions[{self.key}].mean", p["mean"],
                              f"must lie in [low, high] = [{p['low']:g}, {p['high']:g}]")
        if self.kind == "triangular" and not p["low"] <= p["mode"] <= p["high"]:
            raise ConfigError("", f"dispersions[{self.key}].mode", p["mode"],
                              f"must lie in [low, high] = [{p['low']:g}, {p['high']:g}]")
        return p

    def value(self, u: float, nominal=None) -> float:
        """The value at uniform number ``u`` in [0, 1): the inverse CDF, then scaled by
        the nominal (relative) and wrapped (modulo). ``nominal``: the key's nominal
        value (default: the case's)."""
        nominal = self.nominal if nominal is None else nominal
        p = self.resolved(nominal)
        k = self.kind
        if k == "normal":
            d = p["mean"] + p["sigma"] * float(special.ndtri(_open(u)))
        elif k == "truncated_normal":
            if p["sigma"] == 0.0:
                d = p["mean"]
            else:
                a = float(special.ndtr((p["low"] - p["mean"]) / p["sigma"]))
                b = float(special.ndtr((p["high"] - p["mean"]) / p["sigma"]))
                d = p["mean"] + p["sigma"] * float(special.ndtri(_open(a + u * (b - a))))
                d = min(max(d, p["low"]), p["high"])       # round-off at a far tail
        elif k == "uniform":
            d = p["low"] + u * (p["high"] - p["low"])
        elif k == "lognormal":
            d = p["median"] * math.exp(p["sigma_ln"] * float(special.ndtri(_open(u))))
        elif k == "triangular":
            lo, mo, hi = p["low"], p["mode"], p["high"]
            cut = (mo - lo) / (hi - lo)
            if u < cut:
                d = lo + math.sqrt(u * (hi - lo) * (mo - lo))
            else:
                d = hi - math.sqrt((1.0 - u) * (hi - lo) * (hi - mo))
        else:                                               # choice
            cum = p["cumulative"]
            d = p["values"][min(int(np.searchsorted(cum, u, side="right")), len(cum) - 1)]
        if self.relative:
            d = nominal * d
        if self.modulo is not None:
            d = math.fmod(d, self.modulo)
            if d < 0.0:
                d += self.modulo
        return d

    def bounds(self, nominal=None):
        """(low, high) of the values, None where unbounded: the extremes to check."""
        nominal = self.nominal if nominal is None else nominal
        p = self.params
        if self.modulo is not None:
            return None
        if self.kind in ("truncated_normal", "uniform", "triangular"):
            lo, hi = p["low"], p["high"]
        elif self.kind == "choice":
            lo, hi = min(p["values"]), max(p["values"])
        else:
            return None
        if self.relative:
            lo, hi = sorted((nominal * lo, nominal * hi))
        return lo, hi

    def describe(self) -> str:
        """One line: the distribution and its parameters."""
        shown = {k: ("nominal" if v is None else v) for k, v in self.params.items()
                 if k != "cumulative"}
        text = ", ".join(f"{k} {_g(v)}" for k, v in shown.items())
        return f"{self.kind}({text})" + (" x nominal" if self.relative else "") + (
            f" mod {self.modulo:g}" if self.modulo is not None else "")


def _g(v):
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_g(x) for x in v) + "]"
    return f"{v:g}" if isinstance(v, (int, float)) else str(v)


def _open(u: float) -> float:
    """u moved off 0 and 1 by the smallest amount, so the inverse CDF stays finite."""
    return min(max(u, 2.0 ** -60), 1.0 - 2.0 ** -53)


@dataclass(frozen=True)
class Dispersions:
    """A loaded dispersion file: entries in file order, then the seed streams."""

    name: str
    description: str
    source: str
    entries: tuple              # Distribution, file order
    streams: tuple              # (key, source), file order
    stability_every_s: float | None
    stability_times_s: tuple

    @property
    def columns(self) -> list:
        """The drawn inputs' columns: every entry's key, then every stream's key."""
        return [e.key for e in self.entries] + [k for k, _ in self.streams]

    def draw(self, seed: int, nominals: dict | None = None) -> dict:
        """The drawn inputs of a run with integer ``seed``: {key path: value}.

        ``nominals``: {key: nominal value} where a study changes the case's (a design).
        """
        n = len(self.entries) + len(self.streams)
        u = np.random.default_rng(seed).random(n)
        nominals = nominals or {}
        out = {}
        for i, e in enumerate(self.entries):
            out[e.key] = e.value(float(u[i]), nominals.get(e.key))
        for j, (key, _) in enumerate(self.streams):
            out[key] = 2 * int(u[len(self.entries) + j] * (STREAM_SEED_LIMIT // 2)) + 1
        return out

    def to_dict(self) -> dict:
        """What stats.json and the report say about the dispersions."""
        return {"name": self.name, "source": self.source,
                "entries": [{"key": e.key, "distribution": e.describe(),
                             "nominal": e.nominal, "source": e.source} for e in self.entries],
                "streams": [{"key": k, "source": s} for k, s in self.streams]}


def load_dispersions(path, case_data: dict, case_source: str) -> Dispersions:
    """Load a dispersion file against the merged scenario mapping it disperses."""
    path = Path(path)
    data = load_yaml(path)
    return parse_dispersions(data, str(path), case_data, case_source)


def _number_param(sec: Section, key: str, default, **rules):
    return sec.number(key, default, **rules)


def parse_dispersions(data: dict, source: str, case_data: dict, case_source: str) -> Dispersions:
    """Validate a dispersion mapping against the nominal scenario mapping ``case_data``.

    Every key must exist in the scenario and hold a number (or, for streams, an
    integer seed), so a misspelt key never passes as a silent no-op.
    """
    top = Section(data, source)
    name = top.string("name")
    description = top.string("description", "")
    raw = top.raw("dispersions", {})
    if not isinstance(raw, dict):
        raise top.error("dispersions", raw, "must be a mapping of scenario key paths to "
                        "distributions")
    if len(raw) > MAX_ENTRIES:
        raise top.error("dispersions", f"<{len(raw)} entries>", f"at most {MAX_ENTRIES}")
    entries = []
    for key, spec in raw.items():
        where = f"dispersions[{key}]"
        if not isinstance(key, str) or not key or not all(key.split(".")):
            raise ConfigError(source, "dispersions", key, "keys must be dotted scenario "
                              "key paths, e.g. environment.wind.plateau_mps")
        nominal = get_dotted(case_data, key)
        if nominal is MISSING:
            raise ConfigError(source, "dispersions", key, f"not a key of the scenario "
                              f"{case_source} (a dispersion disperses a value the case sets)")
        if isinstance(nominal, bool) or not isinstance(nominal, (int, float)):
            raise ConfigError(source, "dispersions", key, f"the scenario's {key} is "
                              f"{nominal!r}, not a number")
        entries.append(_entry(Section(spec, source, where), key, nominal))
    streams = []
    raw_streams = top.raw("streams", {})
    if not isinstance(raw_streams, dict):
        raise top.error("streams", raw_streams, "must be a mapping of seed key paths to "
                        "{source: ...}")
    for key, spec in raw_streams.items():
        where = f"streams[{key}]"
        nominal = get_dotted(case_data, str(key))
        if nominal is MISSING or isinstance(nominal, bool) or not isinstance(nominal, int):
            raise ConfigError(source, "streams", key, f"not an integer seed of the scenario "
                              f"{case_source} (a stream replaces a seed the case sets)")
        if key in raw:
            raise ConfigError(source, "streams", key, "is also under dispersions")
        sec = Section(spec, source, where)
        streams.append((str(key), _source(sec)))
        sec.finish()
    stab = top.section("stability", {})
    every = stab.number("every_s", None, gt=0.0, max=86_400.0, allow_none=True)
    times = tuple(stab.numbers("times_s", [], min=0.0, increasing=True))
    stab.finish()
    top.finish()
    return Dispersions(name=name, description=description, source=source,
                       entries=tuple(entries), streams=tuple(streams),
                       stability_every_s=every, stability_times_s=times)


def _source(sec: Section) -> str:
    text = sec.string("source")
    if not text.strip():
        raise sec.error("source", text, "must name the source or the stated assumption "
                        "of this entry")
    return " ".join(text.split())


def _entry(sec: Section, key: str, nominal) -> Distribution:
    kind = sec.string("distribution", choices=DISTRIBUTIONS)
    relative = sec.boolean("relative", False)
    if relative and nominal == 0:
        raise sec.error("relative", True, f"the nominal {key} is 0, so a ratio to it is "
                        "always 0; give the distribution in absolute terms")
    modulo = sec.number("modulo", None, gt=0.0, allow_none=True)
    centre = 1.0 if relative else None          # None: the nominal, at draw time
    p = {}
    if kind in ("normal", "truncated_normal"):
        p["mean"] = sec.number("mean", centre, allow_none=True)
        p["sigma"] = sec.number("sigma", min=0.0)
        if kind == "truncated_normal":
            p["low"] = sec.number("low")
            p["high"] = sec.number("high", gt=p["low"])
    elif kind == "uniform":
        p["low"] = sec.number("low")
        p["high"] = sec.number("high", gt=p["low"])
    elif kind == "lognormal":
        p["median"] = sec.number("median", centre, gt=0.0, allow_none=True)
        p["sigma_ln"] = sec.number("sigma_ln", min=0.0, max=5.0)
    elif kind == "triangular":
        p["low"] = sec.number("low")
        p["high"] = sec.number("high", gt=p["low"])
        p["mode"] = sec.number("mode", centre, allow_none=True)
    else:
        values = sec.raw("values")
        if not isinstance(values, list) or not values:
            raise sec.error("values", values, "must be a non-empty list of numbers")
        vals = sec.numbers("values", min_len=1, max_len=1000)
        values = [int(v) if isinstance(o, int) and not isinstance(o, bool) else v
                  for v, o in zip(vals, values)]
        weights = sec.numbers("weights", [1.0] * len(values), length=len(values), min=0.0)
        total = sum(weights)
        if not total > 0.0:
            raise sec.error("weights", weights, "must have a positive sum")
        cum = np.cumsum(np.asarray(weights) / total)
        cum[-1] = 1.0
        p["values"] = values
        p["weights"] = weights
        p["cumulative"] = tuple(float(c) for c in cum)
    src = _source(sec)
    sec.finish()
    dist = Distribution(key=key, kind=kind, params=p, relative=relative, modulo=modulo,
                        source=src, nominal=nominal)
    try:
        p = dist.resolved(nominal)
    except ConfigError as exc:
        raise ConfigError(sec.source, exc.key, exc.value, exc.rule) from None
    if kind == "lognormal" and not p["median"] > 0.0:
        raise sec.error("median", p["median"], "must be > 0 (the nominal is not)")
    return dist


def check_extremes(dispersions: Dispersions, case) -> None:
    """Each bounded entry at its low and its high value (the others nominal) must make
    a valid scenario of ``case`` (a :class:`~chute_analysis.studies.case_runs.Case`);
    otherwise a ConfigError on the dispersion file."""
    for e in dispersions.entries:
        b = e.bounds()
        if b is None:
            continue
        for v in b:
            try:
                case.scenario({e.key: v})
            except ConfigError as exc:
                raise ConfigError(dispersions.source, f"dispersions[{e.key}]", v,
                                  f"reaches a value the scenario refuses: {exc}") from None
