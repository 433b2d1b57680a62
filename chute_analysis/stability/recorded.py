"""Frozen-point linearization of a recorded run (folder or bag), for ``chute linearize``.

Reads ``/chute/state`` (state and held air at every output time) and the scenario of
``/chute/scenario`` and linearizes at the requested times (the scenario's analysis
schedule unless others are given). Writing the result into the run folder is the
application's (:func:`chute_analysis.app.runfolder.write_linearization`).
"""
from __future__ import annotations

import json
from pathlib import Path
from types import SimpleNamespace

import numpy as np

from chute_sim.bag import find_bag, read_messages
from chute_sim.dynamics import STATE_NAMES
from chute_sim.frames import e_to_map
from chute_sim.staging import model_in_force
from chute_sim.topics import AIR_NAMES

from chute_analysis.stability.history import history_from_records

__all__ = ["recorded_states", "linearize_recorded"]


def recorded_states(path):
    """(scenario, records) of a recorded run: the states and held air of /chute/state."""
    from chute_common.errors import UserError
    from chute_analysis.rundata import _rebuild_scenario
    bag = find_bag(path)
    doc = None
    rows, events = [], []
    for topic, _, _, msg in read_messages(bag, ["/chute/scenario", "/chute/state",
                                                "/chute/events"]):
        if topic == "/chute/scenario":
            doc = json.loads(msg.data)
        elif topic == "/chute/events":
            events.append(json.loads(msg.data))
        else:
            rows.append((msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec,
                         list(msg.name), np.array(msg.position)))
    if doc is None or not rows:
        raise UserError(f"{path}: the bag has no /chute/scenario or no /chute/state")
    notes = []
    resolved = {**doc["scenario"], "source": doc.get("source", str(bag))}
    scenario, _ = _rebuild_scenario(resolved, notes)
    if scenario is None:
        raise UserError(f"{path}: the recorded scenario does not load ({'; '.join(notes)})")
    rows.sort(key=lambda r: r[0])
    names = rows[0][1]
    try:
        ix = [names.index(n) for n in STATE_NAMES]
        ia = [names.index(n) for n in AIR_NAMES]
    except ValueError as exc:
        raise UserError(f"{path}: /chute/state lacks a name ({exc})") from None
    V = np.array([r[2] for r in rows])
    records = SimpleNamespace(t=[r[0] / 1e9 for r in rows], x=list(V[:, ix]),
                              air1_enu=[tuple(a) for a in V[:, ia[:3]]],
                              air3_enu=[tuple(a) for a in V[:, ia[3:]]])
    records.models = model_in_force(scenario, events)   # the stage in force at each time
    evs = [records.models(t).evaluate(t, x, (e_to_map(a1), e_to_map(a3)))
           for t, x, a1, a3 in zip(records.t, records.x, records.air1_enu, records.air3_enu)]
    records.alpha1 = [e.alpha1_rad for e in evs]
    records.alpha3 = [e.alpha3_rad for e in evs]
    return scenario, records


def linearize_recorded(path, every_s=None, times_s=None, perturbation=None,
                       reference="ripple-filtered"):
    """(scenario, History, records) of a recorded run at the requested times, about the
    ``reference`` of :func:`~chute_analysis.stability.history.history_from_records`."""
    scenario, records = recorded_states(path)
    an = scenario.analysis
    if every_s is None and times_s is None:
        every_s, times_s = an.every_s, an.times_s
    # a staged run: the stage in force at each time, about the state itself; otherwise
    # the one Model, so the reference asked for (the filtered one by default) is used
    model = records.models if getattr(scenario, "sequence", None) is not None \
        else records.models(0.0)
    hist = history_from_records(model, records, every_s=every_s,
                                times_s=tuple(times_s or ()),
                                perturbation=perturbation or an.perturbation,
                                reference=reference)
    return scenario, hist, records
