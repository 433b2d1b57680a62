"""``chute compile``: compile every kernel the program runs into the on-disk cache, now.

numba compiles a kernel the first time it is called with a given set of argument types
and keeps the machine code in the cache (chute_common/jit.py). Without this, that first
call happens inside whichever command comes first: a node starting in a launched graph
(where a 25-s compile looks like a node that does not answer), a worker of a Monte Carlo
study, a test. ``make venv`` and ``make test`` run this, so every later process loads.

It runs, for a few seconds of simulated time each, every path a command takes through
the compiled code: every case in config/cases/ in batch with its bag written, every
integrator, both elastic models, the constant atmosphere, the physical formulation
(model.consistency), the node's step-by-step path (with a step of the air), the
linearization, and the canopy solver on the shipped drogue design. The cases' sensors
are on (their defaults), so the sensors' sampling (chute_sim.core.loop.sense_step, the
Hermite interpolant) and their error recursions (chute_sim.sensors.noise) compile there too.
A case with a recovery sequence (full_sequence) runs whole, through every stage.
"""
from __future__ import annotations

import copy
import sys
import tempfile
import time
from pathlib import Path

__all__ = ["compile_all"]

ROOT = Path(__file__).resolve().parents[2]
SECONDS = 1.0          # simulated time per run: enough to reach every kernel of the loop


def _scenarios():
    """(label, scenario) for every path through the model's kernels."""
    from chute_common.scenario_file import load_yaml, merge
    from chute_sim.scenario import parse_scenario
    cases = sorted((ROOT / "config" / "cases").glob("*.yaml"))
    variants = [("", {})]
    for method in ("precor", "rk45", "lsoda"):
        variants.append((method, {"integration": {"method": method}}))
    variants.append(("chuter", {"riser": {"elastic": True, "elastic_model": "chuter"}}))
    variants.append(("dynamic", {"riser": {"elastic": True, "elastic_model": "dynamic"}}))
    variants.append(("constant-atmosphere", {"environment": {
        "atmosphere": {"model": "constant", "density_kg_m3": 1.0}}}))
    # model.consistency: physical takes the same kernels through other branches, plus the
    # gust's added-mass impulse (the loop's and the node's, Simulation.set_air)
    variants.append(("physical", {"model": {"consistency": "physical"}}))
    for path in cases:
        base = load_yaml(path)
        for label, extra in (variants if path.stem == "main_pendulum" else variants[:1]):
            data = merge(copy.deepcopy(base), copy.deepcopy(extra))
            if "sequence" not in data:
                data = merge(data, {"integration": {"t_max_s": SECONDS}})
            # a recovery sequence runs to its end: pay-out, line stretch, inflation,
            # disreef and release each take their own path through the loop and staging
            yield (f"{path.stem} {label}".strip(), parse_scenario(data, str(path), path.parent))


def compile_all(progress=None) -> float:
    """Run every compiled path once; returns the wall time, s."""
    import numpy as np

    from chute_analysis.stability.linearize import jacobian
    from chute_sim.frames import e_to_map, euler_series
    from chute_sim.recording import BatchRecorder
    from chute_sim.simulate import Simulation, run
    say = progress or (lambda text: None)
    start = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="chute-compile-") as tmp:
        for i, (label, scenario) in enumerate(_scenarios()):
            say(f"batch {label}")
            recorder = BatchRecorder(Path(tmp) / f"bag{i}", scenario)
            try:
                sim, records, _ = run(scenario, on_chunk=recorder.on_chunk)
            finally:
                recorder.close()
            euler_series(np.asarray(records.x)[:, 3:7])      # the summary's attitude history
            say(f"node steps {label}")
            node = Simulation(scenario)
            for k in range(4):
                p1, p3 = node.air_points_enu()
                air = scenario.environment
                # a small step of the air at k = 2: the impulse where the model applies it
                change = (0.1, 0.0, 0.0) if k == 2 else None
                node.set_air(air.velocity_at(*p1, node.t), air.velocity_at(*p3, node.t), change)
                node.evaluate()
                node.step()
            if sim.model.kind in ("rigid", "dynamic") and len(records.t):
                say(f"linearization {label}")
                k = len(records.t) - 1
                held = (e_to_map(records.air1_enu[k]), e_to_map(records.air3_enu[k]))
                jacobian(sim.model, records.t[k], np.asarray(records.x[k]), held).modes()
    say("canopy solver")
    _canopy()
    return time.perf_counter() - start


def _canopy() -> None:
    """The canopy solver's kernels: every condition of the drogue design solved once."""
    from chute_sim.canopy_structure.construction import construct
    from chute_sim.canopy_structure.design import load_design
    from chute_sim.canopy_structure.sizing import analyse
    net = construct(load_design(ROOT / "config" / "canopy" / "srb_drogue_48ft.yaml"))
    analyse(net, net.initial_strengths())


def main(quiet: bool = False) -> int:
    def say(text):
        if not quiet:
            print(f"  {text}", file=sys.stderr, flush=True)
    wall = compile_all(say)
    print(f"chute compile: every kernel compiled or loaded from the cache in {wall:.1f} s",
          file=sys.stderr)
    return 0
