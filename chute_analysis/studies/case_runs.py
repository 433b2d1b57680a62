"""One run of a study: a case with overrides set, validated, run, and made a table row.

A run never raises for what its inputs or its numerics do: a value the scenario refuses
is a row with status ``refused``, a numerical fault one with ``failed``, any other error
one with ``error``; each with a one-line message. Only an interrupt propagates.

Statuses (the ``status`` column): ``ok`` (the run ended by water impact or t_max:
see ``end_reason``), ``refused``, ``failed``, ``error``, and ``crashed`` (given by the
runner when the process running it died every time it was tried).
"""
from __future__ import annotations

import copy
from dataclasses import dataclass
from pathlib import Path

from chute_common.errors import ConfigError
from chute_sim.scenario import parse_scenario
from chute_sim.simulate import NumericalFault, run
from chute_sim.summary import summarize

from chute_analysis.studies.metrics import MARGINS, run_metrics, stability_margins
from chute_analysis.studies.system_mass import system_mass_kg

__all__ = ["Case", "OK", "REFUSED", "FAILED", "ERROR", "CRASHED", "STATUSES", "run_case",
           "with_overrides", "one_line"]

OK, REFUSED, FAILED, ERROR, CRASHED = "ok", "refused", "failed", "error", "crashed"
STATUSES = (OK, REFUSED, FAILED, ERROR, CRASHED)
NAN = float("nan")


def one_line(text: str, limit: int = 400) -> str:
    """A message on one printable line of at most ``limit`` characters."""
    text = " ".join(str(text).split())
    text = "".join(c if c.isprintable() else "?" for c in text)
    return text if len(text) <= limit else text[:limit - 3] + "..."


def with_overrides(data: dict, overrides: dict, source: str = "") -> dict:
    """A deep copy of the scenario mapping with each dotted key set (list entries by
    index, e.g. ``initial.parachute.euler_deg.1``; missing mappings are created)."""
    out = copy.deepcopy(data)
    for key, value in overrides.items():
        parts = key.split(".")
        node = out
        for i, part in enumerate(parts):
            last = i == len(parts) - 1
            if isinstance(node, list):
                if not part.isdigit() or int(part) >= len(node):
                    raise ConfigError(source, ".".join(parts[:i + 1]), part,
                                      f"must index the list of {len(node)} entries")
                part = int(part)
            elif not isinstance(node, dict):
                raise ConfigError(source, ".".join(parts[:i]), node,
                                  f"is not a mapping or list, so {key} cannot be set")
            if last:
                node[part] = value
            else:
                if isinstance(node, dict) and node.get(part) is None:
                    node[part] = {}
                node = node[part]
    return out


@dataclass(frozen=True)
class Case:
    """A scenario mapping (its ``base`` chain merged) and where it came from."""

    data: dict
    source: str
    base_dir: str

    @classmethod
    def load(cls, path) -> "Case":
        from chute_common.scenario_file import load_yaml
        path = Path(path)
        return cls(load_yaml(path), str(path), str(path.parent))

    def mapping(self, overrides: dict) -> dict:
        return with_overrides(self.data, overrides, self.source)

    def to_yaml(self, overrides: dict, *, name: str, description: str) -> str:
        """The case with ``overrides`` as a scenario file of its own (the ``base`` chain
        merged), which ``chute simulate`` runs wherever it is: a wind table's path is
        made absolute."""
        import yaml
        data = self.mapping(overrides)
        data["name"], data["description"] = name, description
        wind = (data.get("environment") or {}).get("wind") or {}
        if wind.get("model") == "table" and isinstance(wind.get("file"), str):
            wind["file"] = str((Path(self.base_dir) / wind["file"]).resolve())
        head = f"# {description}\n# from {self.source}, every value as run\n"
        return head + yaml.safe_dump(data, sort_keys=False, allow_unicode=True)

    def scenario(self, overrides: dict):
        """The validated scenario with ``overrides`` set (ConfigError if refused)."""
        return parse_scenario(self.mapping(overrides), self.source, Path(self.base_dir))


def run_case(case: Case, overrides: dict, *, margins: bool = False, every_s=None,
             times_s=(), keep_tables: bool = False) -> dict:
    """Run ``case`` with ``overrides``; the row: status, message, metrics (and margins).

    ``margins``: linearize at the analysis times (``every_s``/``times_s``, or the
    scenario's schedule) and add the :data:`~chute_analysis.studies.metrics.MARGINS`
    (NaN otherwise). ``keep_tables``: also return the mode tables under ``_tables``
    and the summary under ``_summary`` (not table columns).
    """
    row = {"status": OK, "message": ""}
    try:
        scenario = case.scenario(overrides)
        problems = scenario.unavailable()
        if problems:
            raise ConfigError(case.source, "", None, problems[0])
        sim, records, wall = run(scenario)
        summary = summarize(scenario, sim, records, wall)
        row.update(run_metrics(summary, records))
        row["system_mass_kg"] = system_mass_kg(scenario)
        if margins:
            values, tables = stability_margins(scenario, sim, records, every_s, times_s,
                                               detail=keep_tables)
            row.update(values)
            if keep_tables:
                row["_tables"] = tables
        else:
            row.update({k: NAN for k, _, _ in MARGINS})
        if keep_tables:
            row["_summary"] = summary
    except ConfigError as exc:
        row.update(status=REFUSED, message=one_line(exc))
    except NumericalFault as exc:
        row.update(status=FAILED, message=one_line(exc))
    except Exception as exc:          # noqa: BLE001 - a row says what went wrong
        row.update(status=ERROR, message=one_line(f"{type(exc).__name__}: {exc}"))
    return row
