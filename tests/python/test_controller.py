"""`mms.sweep(controller=f)` and `mms.grid(controller=f)`: a law written in Python swept like
the built-in one. A controller that returns the built-in law's torques gives the built-in
sweep exactly; its runs are, bit for bit, a `Batch` stepped by hand with the same torques;
what it sees is the state and what the paper's agents may know; bad answers raise
`ValueError` naming the run and the period, and its own exceptions propagate."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

import mms


@pytest.fixture(scope="module")
def short(repo):
    return mms.Scenario.from_file(repo / "scenarios" / "paper-implicit.json").with_overrides(
        ["simulation.duration=3"]
    )


def untimed(result: mms.SweepResult) -> dict:
    summary = dict(result.summary)
    summary.pop("timing")
    return summary


def test_returning_the_builtin_torques_gives_the_builtin_sweep(repo, short):
    builtin = mms.sweep(short, runs=21, seed=5)
    calls = []

    def law(s: mms.LawState) -> np.ndarray:
        calls.append((s.k, s.runs))
        return s.tau

    for threads, lanes in [(1, 1), (2, 4), (2, 8)]:
        calls.clear()
        got = mms.sweep(short, runs=21, seed=5, threads=threads, lanes=lanes, controller=law)
        assert untimed(got) == untimed(builtin)
        assert calls == [(k, range(0, 21)) for k in range(300)]
    # An imperfect plant (its runs one by one, with their own random streams).
    robust = mms.Scenario.from_file(repo / "scenarios" / "robust-all.json").with_overrides(
        ["simulation.duration=2"]
    )
    assert untimed(mms.sweep(robust, runs=5, controller=law)) == untimed(
        mms.sweep(robust, runs=5)
    )
    # The same answered as a pair or a dict with the built-in estimator.
    pair = mms.sweep(short, runs=21, seed=5, controller=lambda s: (s.tau, None))
    as_dict = mms.sweep(short, runs=21, seed=5, controller=lambda s: {"torque": s.tau})
    assert untimed(pair) == untimed(builtin) == untimed(as_dict)


def test_a_grid_under_a_controller_is_the_grid_of_its_sweeps(short):
    axes = {"controller.beta": [3, 5]}
    builtin = mms.grid(short, axes, runs=6, seed=2)
    got = mms.grid(short, axes, runs=6, seed=2, controller=lambda s: s.tau)
    for a, b in zip(got.cells, builtin.cells):
        assert untimed(a) == untimed(b)


def pd(s: mms.LawState) -> np.ndarray:
    """A plain joint-space PD law to q = 0, from the state alone."""
    return -20.0 * s.q - 5.0 * s.qd


def test_the_runs_are_a_batch_stepped_by_hand_with_the_same_torques(short):
    seen = []

    def law(s):
        seen.append(s.q.copy())
        return pd(s)

    scenario = short.with_overrides(["simulation.duration=0.5"])
    mms.sweep(scenario, runs=10, seed=7, controller=law)
    batch = mms.Batch(scenario, seed=7, runs=range(10))
    for k, q in enumerate(seen):
        assert np.array_equal(batch.q, q), f"period {k}"
        batch.step(torque=-20.0 * batch.q - 5.0 * batch.qd)
    assert len(seen) == 50


def test_the_state_is_what_the_agents_may_know(repo, short):
    first = {}

    def law(s):
        if not first:
            first["s"] = s
        return s.tau

    mms.sweep(short, runs=3, seed=1, controller=law)
    s = first["s"]
    assert (s.k, s.t, s.dt, s.runs) == (0, 0.0, 0.01, range(0, 3))
    sim = mms.Simulation(short, seed=1, run=2)
    assert np.array_equal(s.q[2], sim.q) and np.array_equal(s.a[2], sim.a)
    assert np.array_equal(s.formation, sim.formation)
    assert np.array_equal(s.weights, sim.weights)
    assert np.array_equal(s.pinning, sim.pinning)
    for key, value in sim.leader.items():
        assert np.array_equal(s.leader[key], value), key
    sim.step()
    assert np.array_equal(s.tau[2], sim.tau), "the built-in law's torques at t_k"
    assert set(s.leader) == {"position", "velocity", "acceleration", "jerk"}
    assert s.diverged.shape == (3,) and not s.diverged.any()
    with pytest.raises(ValueError):
        s.weights[0, 1] = 5.0  # shared by every call: read-only
    # Each agent's own nominal model at its state, as mms.Arm computes it.
    arm = short.arm(4)
    q, qd = s.q[1, 4], s.qd[1, 4]
    assert np.array_equal(s.mass()[1, 4], arm.mass_matrix(q))
    assert np.array_equal(s.bias()[1, 4], arm.bias(q, qd))
    assert np.array_equal(s.gravity()[1, 4], arm.gravity(q))
    assert s.mass().shape == (3, 6, 2, 2)
    assert "LawState(k=0" in repr(s)


def test_bad_answers_name_the_run_and_the_period(short):
    def nan_at(s):
        tau = s.tau.copy()
        if s.k == 7:
            tau[3, 2, 1] = np.nan
        return tau

    with pytest.raises(ValueError, match=r"torque of run 3, agent 2, joint 1 at period 7 \(t = 0\.07 s\) is NaN"):
        mms.sweep(short, runs=10, controller=nan_at)
    with pytest.raises(ValueError, match=r"estimate of run 0, agent 0, joint 0 at period 0 .* is inf"):
        mms.sweep(short, runs=10, controller=lambda s: (s.tau, np.full(s.a.shape, np.inf)))
    with pytest.raises(
        ValueError,
        match=r"controller's torque at period 0 \(t = 0 s\) of runs 0\.\.10: expected a float64 array of shape \(10, 6, 2\)",
    ):
        mms.sweep(short, runs=10, controller=lambda s: s.tau[0])
    with pytest.raises(ValueError, match=r"a pair \(torques, estimates\), got a tuple of 3"):
        mms.sweep(short, runs=10, controller=lambda s: (s.tau, None, None))
    with pytest.raises(ValueError, match=r"a dict needs a \"torque\" entry"):
        mms.sweep(short, runs=10, controller=lambda s: {"tau": s.tau})
    with pytest.raises(ValueError, match=r"controller: expected a callable .* got an object of type int"):
        mms.sweep(short, runs=10, controller=5)
    with pytest.raises(ValueError, match=r"expected a callable"):
        mms.grid(short, {"controller.beta": [3, 5]}, runs=2, controller="pd")


def test_any_numbers_are_read_as_float64(short):
    zeros = mms.sweep(short, runs=3, controller=lambda s: np.zeros(s.q.shape))
    as_ints = mms.sweep(short, runs=3, controller=lambda s: np.zeros(s.q.shape, dtype=np.int32))
    as_lists = mms.sweep(short, runs=3, controller=lambda s: np.zeros(s.q.shape).tolist())
    assert untimed(zeros) == untimed(as_ints) == untimed(as_lists)
    with pytest.raises(ValueError, match=r"controller's torque at period 0 .*: expected numbers"):
        mms.sweep(short, runs=3, controller=lambda s: "limp")


def test_the_controllers_own_exception_propagates(short):
    def boom(s):
        if s.k == 3:
            raise ZeroDivisionError("the law's own")
        return s.tau

    with pytest.raises(ZeroDivisionError, match="the law's own"):
        mms.sweep(short, runs=4, controller=boom)


def test_a_run_the_controller_drives_away_is_diverged_alone(short):
    def push(s):
        tau = s.tau.copy()
        if s.k >= 50 and not s.diverged[2]:
            tau[2, 0, 0] = 1e300
        return tau

    got = untimed(mms.sweep(short, runs=4, seed=1, controller=push))
    builtin = untimed(mms.sweep(short, runs=4, seed=1))
    assert [d["run"] for d in got["diverged"]] == [2]
    for run in (0, 1, 3):
        assert got["per_run"][run] == builtin["per_run"][run]


def test_the_baseline_example_runs(repo):
    out = subprocess.run(
        [sys.executable, str(repo / "examples" / "consensus_baseline.py"), "--runs", "4"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert out.returncode == 0, out.stderr
    assert "baseline   [0, 15)" in out.stdout and "paper      [0, 15)" in out.stdout
