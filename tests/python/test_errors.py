"""Bad inputs: each the right exception, with a message that says what was expected."""

from __future__ import annotations

import os

import numpy as np
import pytest

import mms


def test_exception_hierarchy():
    assert issubclass(mms.ScenarioError, ValueError)
    assert issubclass(mms.SimulationError, RuntimeError)
    assert mms.ScenarioError.__module__ == "mms"


@pytest.mark.parametrize(
    ("change", "path", "message"),
    [
        (lambda d: d["simulation"].update(dt=-0.01), "simulation.dt", "must be > 0, got -0.01"),
        (lambda d: d["formations"][1]["offsets"][3].append(1.0), "formations[1].offsets[3]", "2"),
        (lambda d: d["graph"]["edges"].append([0, 9]), "graph.edges[3]", "out of range"),
        (lambda d: d.update(colour="blue"), "", "unknown field \"colour\""),
        (lambda d: d["simulation"].update(integrator="rk5"), "simulation.integrator", "rk4"),
        (lambda d: d["controller"].update(alpha1="fast"), "controller.alpha1", "number"),
        (lambda d: d["simulation"].update(dt=float("nan")), "simulation.dt", "finite"),
        (lambda d: d["agents"].update(count=object()), "agents.count", "JSON value"),
    ],
)
def test_bad_scenario_names_the_field(paper, change, path, message):
    d = paper.to_dict()
    change(d)
    with pytest.raises(mms.ScenarioError) as info:
        mms.Scenario.from_dict(d)
    assert info.value.path == path
    assert str(info.value).startswith(path or "(root)")
    assert message in str(info.value)


def test_bad_json_and_files(tmp_path):
    with pytest.raises(mms.ScenarioError, match="line 1, column"):
        mms.Scenario.from_json("{not json")
    with pytest.raises(mms.ScenarioError, match="duplicate key"):
        mms.Scenario.from_json('{"name": "a", "name": "b"}')
    with pytest.raises(FileNotFoundError, match="nowhere.json"):
        mms.Scenario.from_file(tmp_path / "nowhere.json")
    with pytest.raises(mms.ScenarioError, match="override"):
        mms.Scenario.paper().with_overrides(["no-equals-sign"])


@pytest.mark.parametrize(
    ("torque", "got"),
    [
        (np.zeros((6, 3)), "float64 and shape (6, 3)"),
        (np.zeros((5, 2)), "shape (5, 2)"),
        (np.zeros(12), "shape (12,)"),
        (np.zeros((6, 2), dtype=np.float32), "dtype float32"),
        (np.zeros((6, 2), dtype=np.int64), "dtype int64"),
        ([[1.0, 2.0]], "shape (1, 2)"),
        ("torque", "str"),
        ([[1.0, 2.0], [3.0]], "list"),
    ],
)
def test_torque_of_the_wrong_shape_or_dtype(paper, torque, got):
    sim = mms.Simulation(paper)
    with pytest.raises(ValueError, match=r"torque: expected a float64 array of shape \(6, 2\)") as e:
        sim.step(torque=torque)
    assert got in str(e.value)
    assert sim.k == 0  # nothing happened
    np.testing.assert_array_equal(sim.tau, 0.0)


def test_torque_rows_half_nan_or_infinite(paper):
    sim = mms.Simulation(paper)
    t = np.zeros((6, 2))
    t[2, 1] = np.nan
    with pytest.raises(ValueError, match=r"torque\[2\]: expected finite numbers .* or all NaN"):
        sim.step(torque=t)
    t[2] = [np.inf, 0.0]
    with pytest.raises(ValueError, match=r"torque\[2\]"):
        sim.step(torque=t)
    with pytest.raises(ValueError, match="exactly one period"):
        sim.step(3, torque=np.zeros((6, 2)))
    with pytest.raises(ValueError, match=r"estimate: expected a float64 array of shape \(6, 2\)"):
        sim.step(estimate=np.zeros((2, 6)))
    assert sim.k == 0


def test_bad_initial_states(paper):
    q = np.zeros((6, 2))
    q[4, 1] = np.nan
    with pytest.raises(mms.ScenarioError) as info:
        mms.Simulation(paper, initial={"q": q})
    assert info.value.path == "initial.q[4][1]"
    assert "finite" in str(info.value)
    with pytest.raises(ValueError, match=r"initial.qd: expected a float64 array of shape \(6, 2\)"):
        mms.Simulation(paper, initial={"qd": np.zeros((6, 1))})
    with pytest.raises(mms.ScenarioError, match="unknown field \"tau\""):
        mms.Simulation(paper, initial={"tau": q})
    with pytest.raises(ValueError, match="initial: expected a dict"):
        mms.Simulation(paper, initial=[q, q, q])
    with pytest.raises(ValueError, match=r"qd\[0\]\[0\]: must be a finite number, got inf"):
        mms.Simulation(paper).set_state(qd=np.full((6, 2), np.inf))


def test_other_bad_arguments(paper):
    sim = mms.Simulation(paper)
    with pytest.raises(ValueError, match="every: expected an integer >= 1, got 0"):
        sim.run(every=0)
    sim.step(10)
    with pytest.raises(ValueError, match="until: 0.05 is before the current time 0.1"):
        sim.run(until=0.05)
    with pytest.raises(ValueError, match="until"):
        sim.run(until=float("nan"))
    with pytest.raises(ValueError, match="seed: expected an integer >= 0, got -1"):
        mms.Simulation(paper, seed=-1)
    with pytest.raises(TypeError):
        mms.Simulation("paper")
    with pytest.raises(ValueError, match="threads: expected an integer >= 1, got 0"):
        mms.sweep(paper, runs=1, threads=0)
    with pytest.raises(ValueError, match="runs: expected an integer >= 1, got 0"):
        mms.sweep(paper, runs=0)


def test_diverged_run_is_a_simulation_error(paper):
    # A huge torque on one agent sends it off to non-finite numbers.
    sim = mms.Simulation(paper.with_overrides(["simulation.integrator=euler"]))
    torque = np.full((6, 2), np.nan)
    torque[2] = [1e308, -1e308]
    with pytest.raises(mms.SimulationError) as info:
        for _ in range(5):
            sim.step(torque=torque)
    assert info.value.agent == 2
    assert info.value.time == pytest.approx(sim.t)
    assert "agent 2" in str(info.value) and "diverged" in str(info.value)
    # A diverging built-in run raises the same from run().
    wild = mms.Simulation(paper, initial={"qd": np.full((6, 2), 1e200)})
    with pytest.raises(mms.SimulationError):
        wild.run()


def test_a_bad_mms_isa_is_a_value_error_before_anything_runs():
    """MMS_ISA picks the kernels' instruction set; a name that is none is a ValueError that
    names what this CPU runs, from every entry point that runs something (checked in a
    fresh interpreter: the instruction set is chosen once per process)."""
    import subprocess
    import sys

    code = """
import mms
paper = mms.Scenario.paper().with_overrides(["simulation.duration=0.1"])
for name, call in [
    ("sweep", lambda: mms.sweep(paper, runs=2)),
    ("Batch", lambda: mms.Batch(paper, runs=2)),
    ("Simulation", lambda: mms.Simulation(paper)),
    ("grid", lambda: mms.grid(paper, {"controller.beta": [4.0]}, runs=1)),
]:
    try:
        call()
    except ValueError as e:
        assert "MMS_ISA" in str(e) and "portable" in str(e), (name, str(e))
    else:
        raise AssertionError(name + " ran with a bad MMS_ISA")
print("ok")
"""
    env = dict(os.environ, MMS_ISA="sse9")
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "ok"
    env["MMS_ISA"] = "portable"
    ok = subprocess.run(
        [sys.executable, "-c", "import mms; s = mms.sweep(mms.Scenario.paper().with_overrides("
         "['simulation.duration=0.1']), runs=2); print(s.summary['timing']['isa'])"],
        env=env, capture_output=True, text=True)
    assert ok.returncode == 0, ok.stderr
    assert ok.stdout.strip() == "portable"


@pytest.mark.parametrize(
    "call, name, least",
    [
        (lambda sc: mms.sweep(sc, runs=-5), "runs", 1),
        (lambda sc: mms.sweep(sc, runs=1, seed=-1), "seed", 0),
        (lambda sc: mms.sweep(sc, runs=1, threads=-2), "threads", 1),
        (lambda sc: mms.grid(sc, {"controller.beta": [2]}, runs=-1), "runs", 1),
        (lambda sc: mms.Simulation(sc, run=-1), "run", 0),
        (lambda sc: mms.Simulation(sc).step(-1), "n", 0),
        (lambda sc: mms.Simulation(sc).set_state(k=-1), "k", 0),
        (lambda sc: mms.Simulation(sc).run(every=0), "every", 1),
        (lambda sc: mms.Batch(sc, seed=-1), "seed", 0),
        (lambda sc: mms.Batch(sc).step(-3), "n", 0),
        (lambda sc: mms.Batch(sc).set_state(k=-1), "k", 0),
        (lambda sc: sc.initial_state(run=-1), "run", 0),
        (lambda sc: mms.sweep_chunk(sc, -1, 2), "start", 0),
        (lambda sc: mms.merge_chunks(sc, [], 1.0, threads=0), "threads", 1),
    ],
)
def test_negative_integers_name_the_argument(short, call, name, least):
    """Issue 23, item 11: a negative integer raised a bare OverflowError."""
    with pytest.raises(ValueError, match=rf"^{name}: expected an integer >= {least}, got -?\d+"):
        call(short)


def test_bools_are_not_counts(short):
    """Issue 23, item 11: mms.sweep(runs=True) ran one run."""
    with pytest.raises(TypeError, match=r"^runs: expected an integer >= 1, got a bool"):
        mms.sweep(short, runs=True)
    with pytest.raises(TypeError, match=r"^seed: expected an integer >= 0, got a str"):
        mms.Simulation(short, seed="1")
    # NumPy integers are integers.
    assert mms.Simulation(short, seed=np.uint64(3), run=np.int64(1)).t == 0.0


def test_one_override_string_is_accepted(short):
    """Issue 23, item 11: with_overrides("a=b") said "Can't extract str to Vec"."""
    assert short.with_overrides("controller.beta=3").to_dict()["controller"]["beta"] == 3
    assert short.with_overrides("controller.beta=3").to_dict() == short.with_overrides(
        ["controller.beta=3"]
    ).to_dict()
    with pytest.raises(TypeError, match=r"^overrides: expected a string \"path=value\" or a list of them, got a int"):
        short.with_overrides(3)
