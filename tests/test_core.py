"""The compiled core's own facts: one descent in compiled stretches is the node's step loop,
the ways a run can stop short, and the records a batch run leaves."""
from __future__ import annotations

from pathlib import Path
import numpy as np
import pytest

from chute_sim.core import state as S
from chute_sim.simulate import NumericalFault, Simulation, run

from conftest import scenario_from

# wind, gusts and a pendulum start: every air sample's air differs
UPWIND = ("cases/main_pendulum_upwind", {"integration": {"t_max_s": 6.0}})


def stepped(sc):
    """The node graph's loop without ROS: the air of the scenario's field sampled in
    Python at each step's air points, held over Simulation.step."""
    sim = Simulation(sc)
    env = sc.environment
    t, x = [], []
    while True:
        p1, p3 = sim.air_points_enu()
        sim.set_air(env.velocity_at(*p1, sim.t), env.velocity_at(*p3, sim.t))
        t.append(sim.t)
        x.append(sim.x.copy())
        if sim.finished:
            return sim, np.array(t), np.array(x)
        sim.step()


@pytest.mark.parametrize("method", ["rk4", "precor", "rk45"])
def test_a_descent_in_compiled_stretches_is_the_node_loop_to_the_bit(method):
    # core.loop.descend samples the compiled air field itself and runs a second of flight
    # per call; the node calls Simulation.step once per air sample with air it was sent.
    # Same kernels, same order: the same states, bit for bit (rk45 steps in Python in both)
    case = UPWIND[0]
    over = {"integration": {"t_max_s": 6.0, "method": method}}
    sim_b, records, _ = run(scenario_from(case, **over))
    sim_s, t, x = stepped(scenario_from(case, **over))
    assert np.array_equal(records.t, t) and len(t) == 97       # 6 s at 16 Hz, and t = 0
    assert np.array_equal(records.x, x)
    assert (sim_b.rhs_evaluations, sim_b.steps) == (sim_s.rhs_evaluations, sim_s.steps)
    assert sim_b.loads.max_snatch_N(sim_b.max_tension) == sim_s.loads.max_snatch_N(
        sim_s.max_tension)


def test_the_records_of_a_batch_run_are_arrays_of_the_full_evaluations():
    sc = scenario_from(*UPWIND[:1], **UPWIND[1])
    sim, records, _ = run(sc)
    n = len(records.t)
    assert records.x.shape == (n, S.N_STATE) and records.info.shape == (n, S.N_INFO)
    assert records.cm1.shape == records.air1_enu.shape == (n, 3)
    # the recorded info is the evaluation at the recorded state with the recorded air
    sim2 = Simulation(sc)
    for i in (0, n // 2, n - 1):
        ev = sim2.model.evaluate(records.t[i], records.x[i],
                                 ((records.air1_enu[i][0], -records.air1_enu[i][1],
                                   -records.air1_enu[i][2]),
                                  (records.air3_enu[i][0], -records.air3_enu[i][1],
                                   -records.air3_enu[i][2])))
        assert ev.tension_N == records.tension[i]
        assert ev.cm1 == tuple(records.cm1[i])


def test_a_payload_too_light_for_its_canopy_diverges_and_says_so():
    # issue 17: a 10 kg payload under the 3-canopy main (~120 kN of drag at 25 m/s) is
    # flung up and the state goes non-finite: "the integration diverged", not an
    # altitude-range error
    sc = scenario_from("cases/main_pendulum", payload={"mass_kg": 10.0})
    with pytest.raises(NumericalFault, match="the integration diverged at t = ") as err:
        run(sc)
    assert "went non-finite" in str(err.value) and "altitude" in str(err.value)
    assert err.value.simulation.end_reason is None
    assert len(err.value.records.t) > 0


def test_a_run_where_the_air_is_not_defined_stops_naming_the_cause():
    # turbulence drawn only up to 1000 m for a start at 1829 m: no air at the first sample
    sc = scenario_from("cases/main_pendulum", environment={
        "turbulence": {"model": "dryden", "seed": 2, "top_altitude_m": 1000.0}})
    with pytest.raises(NumericalFault, match="the air is not defined at t = 0 s: turbulence"):
        run(sc)


def test_loading_the_kernels_leaves_scipy_linalg_unimported_and_blas_kernels_working():
    """chute_common.jit answers numba's start-up BLAS check without importing scipy.linalg
    (0.3 s of every command's start). The check's answer must stay right: a kernel using
    np.dot still compiles, and then imports the BLAS it calls."""
    import subprocess
    import sys
    code = """
import sys
from chute_sim.core.rotation import dcm
dcm(0.1, 0.2, 0.3, 0.4)
import numba.np.arraymath as am
print(am._HAVE_BLAS, 'scipy.linalg' in sys.modules)
import numpy as np, numba
f = numba.njit(lambda a: np.dot(a, a))
print(float(f(np.arange(3.0))), 'scipy.linalg' in sys.modules)
"""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, env={**__import__("os").environ, "NUMBA_DISABLE_JIT": "0"})
    first, second = out.stdout.split("\n")[:2]
    assert first == "True False"
    assert second == "5.0 True"


def test_the_cache_key_covers_what_kernels_import_and_nothing_above_them(tmp_path):
    """The numba cache folder is keyed by the files kernels can reach: a file defining a
    kernel, a module such a file imports (constants, other kernels) and the packages'
    __init__ files; a node, the recorder or a message packer is not among them, so editing
    one does not recompile 60-220 s of kernels. Checked on a copy of the sources: the key
    changes with a constant a kernel imports and not with the dynamics node."""
    import shutil

    from chute_common import jit as J
    root = Path(J.__file__).resolve().parents[1]
    for pkg in ("chute_common", "chute_env", "chute_sim", "chute_analysis"):
        shutil.copytree(root / pkg, tmp_path / pkg, ignore=shutil.ignore_patterns("__pycache__"))
    names = {p.relative_to(tmp_path).as_posix() for p in J._kernel_sources(tmp_path)}
    # a kernel's file, a module of constants it imports, a package __init__ on the way
    assert {"chute_sim/core/loop.py", "chute_sim/core/parameters.py", "chute_sim/core/state.py",
            "chute_env/air_field.py", "chute_sim/sensors/sampling.py",
            "chute_sim/core/__init__.py", "chute_analysis/stability/chart.py"} <= names
    assert not names & {"chute_sim/node.py", "chute_sim/recorder.py", "chute_sim/topics.py",
                        "chute_common/messages.py", "chute_analysis/app/cli.py"}

    def key():
        return J._source_key(tmp_path)
    k0 = key()
    (tmp_path / "chute_sim/node.py").write_text("# edited\n" + (tmp_path / "chute_sim/node.py").read_text())
    assert key() == k0
    params = tmp_path / "chute_sim/core/parameters.py"
    params.write_text(params.read_text() + "\nEXTRA = 1\n")
    assert key() != k0
    # every name of an aliased import list counts: a kernel file importing two modules
    extra = tmp_path / "chute_sim/core/extra.py"
    extra.write_text("from chute_common.jit import jit\n"
                     "from chute_sim import payload as _payload, riser\n\n@jit\ndef f():\n"
                     "    return 1\n")
    names = {p.relative_to(tmp_path).as_posix() for p in J._kernel_sources(tmp_path)}
    assert {"chute_sim/core/extra.py", "chute_sim/payload.py", "chute_sim/riser.py"} <= names
