"""Simulation: state as arrays, stepping, driving agents, trajectories, what the law sees."""

from __future__ import annotations

import copy
import pickle

import numpy as np
import pytest

import mms


def test_state_arrays(paper):
    sim = mms.Simulation(paper, seed=1, run=0)
    assert (sim.t, sim.k, sim.n, sim.m, sim.periods) == (0.0, 0, 6, 2, 5000)
    for name in ("q", "qd", "a", "tau"):
        x = getattr(sim, name)
        assert isinstance(x, np.ndarray)
        assert x.shape == (6, 2) and x.dtype == np.float64
    np.testing.assert_array_equal(sim.tau, 0.0)
    start = paper.initial_state(seed=1, run=0)
    for name in ("q", "qd", "a"):
        np.testing.assert_array_equal(getattr(sim, name), start[name])
    # Arrays are snapshots: changing one does not change the simulation.
    q = sim.q
    q[:] = 0
    assert np.all(sim.q == start["q"])


def test_errors_are_the_five_metrics(paper):
    sim = mms.Simulation(paper, seed=1)
    e = sim.errors()
    assert list(e) == mms.METRICS == ["formation", "centroid", "velocity", "estimator", "tracking"]
    assert all(isinstance(v, float) and v >= 0 for v in e.values())
    after = sim.step()
    assert after == sim.errors()


def test_step_n_equals_n_single_steps(paper):
    a, b = mms.Simulation(paper, seed=2, run=1), mms.Simulation(paper, seed=2, run=1)
    ea = a.step(250)
    for _ in range(250):
        eb = b.step()
    assert ea == eb and a.k == b.k == 250 and a.t == 2.5
    for name in ("q", "qd", "a", "tau"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    assert a.step(0) == a.errors() and a.k == 250


def test_own_torques_equal_to_the_builtin_ones_reproduce_the_run_exactly(paper):
    sim, ref = mms.Simulation(paper, seed=4), mms.Simulation(paper, seed=4)
    for _ in range(30):
        probe = sim.copy()
        probe.step()
        sim.step(torque=probe.tau, estimate=probe.a)
        ref.step()
    for name in ("q", "qd", "a", "tau"):
        np.testing.assert_array_equal(getattr(sim, name), getattr(ref, name))


def test_nan_rows_leave_agents_to_the_builtin_law(paper):
    sim, ref = mms.Simulation(paper, seed=5), mms.Simulation(paper, seed=5)
    torque = np.full((6, 2), np.nan)
    torque[3] = [1.5, -2.0]  # agent 3 is driven by hand, the others by the law
    sim.step(torque=torque)
    probe = ref.copy()
    ref.step()
    np.testing.assert_array_equal(sim.tau[3], [1.5, -2.0])
    mask = np.arange(6) != 3
    np.testing.assert_array_equal(sim.tau[mask], ref.tau[mask])
    np.testing.assert_array_equal(sim.q[mask], ref.q[mask])
    assert not np.array_equal(sim.q[3], ref.q[3])
    # Without `estimate`, a follows the built-in estimator whatever the torques.
    np.testing.assert_array_equal(sim.a, ref.a)
    # All NaN: exactly the built-in step.
    probe2 = probe.copy()
    probe.step(torque=np.full((6, 2), np.nan), estimate=np.full((6, 2), np.nan))
    probe2.step()
    np.testing.assert_array_equal(probe.q, probe2.q)


def test_estimate_sets_the_next_estimates(paper):
    sim = mms.Simulation(paper, seed=6)
    target = np.arange(12.0).reshape(6, 2)
    e = sim.step(estimate=target)
    np.testing.assert_array_equal(sim.a, target)
    assert e == sim.errors()


def test_torque_accepts_lists_and_strided_arrays(paper):
    sim, ref = mms.Simulation(paper, seed=7), mms.Simulation(paper, seed=7)
    big = np.zeros((6, 4))
    big[:, ::2] = 3.0
    sim.step(torque=big[:, ::2])  # a non-contiguous view is read in place
    ref.step(torque=[[3.0, 3.0]] * 6)
    np.testing.assert_array_equal(sim.q, ref.q)


def test_run_records_a_trajectory(paper):
    sim = mms.Simulation(paper, seed=1)
    traj = sim.run(until=1.0, every=30)
    # t = 0, 0.3, 0.6, 0.9 and the last instant 1.0.
    np.testing.assert_allclose(traj.t, [0.0, 0.3, 0.6, 0.9, 1.0])
    np.testing.assert_array_equal(traj.k, [0, 30, 60, 90, 100])
    assert len(traj) == 5
    assert traj.q.shape == traj.qd.shape == traj.a.shape == traj.tau.shape == (5, 6, 2)
    assert set(traj.errors) == set(mms.METRICS)
    assert all(v.shape == (5,) for v in traj.errors.values())
    assert sim.k == 100
    np.testing.assert_array_equal(traj.q[-1], sim.q)
    # tau[j] is the torque held from t[j] on: the next step applies it.
    probe = sim.copy()
    probe.step()
    np.testing.assert_array_equal(traj.tau[-1], probe.tau)
    # ... and `tau` of the simulation still means the last period's torques.
    replay = mms.Simulation(paper, seed=1)
    replay.step(100)
    np.testing.assert_array_equal(sim.tau, replay.tau)
    np.testing.assert_array_equal(sim.q, replay.q)


def test_run_to_the_end_and_beyond(short):
    sim = mms.Simulation(short)
    traj = sim.run()
    assert sim.k == short.periods == 200 and len(traj) == 201
    again = sim.run()  # already at the end: one sample
    assert len(again) == 1 and sim.k == 200
    more = sim.run(until=2.5)  # past the horizon on request
    assert sim.k == 250 and len(more) == 51


def test_formation_graph_and_leader_as_the_law_sees_them(paper):
    sim = mms.Simulation(paper)
    np.testing.assert_allclose(sim.formation[1], [2.0, 0.0])
    assert sim.dwell_interval == 0
    w = sim.weights
    assert w.shape == (6, 6) and np.array_equal(w, w.T)
    assert w[0, 2] == w[0, 3] == w[4, 5] == 1.0 and w.sum() == 6.0
    np.testing.assert_array_equal(sim.pinning, [1, 1, 0, 0, 1, 0])
    lead = sim.leader
    np.testing.assert_allclose(lead["position"], [30.0, 0.0])
    np.testing.assert_allclose(lead["velocity"], [0.0, 30 * 0.05 * np.pi])
    assert np.linalg.norm(sim.leader_at(7.0)["jerk"]) == pytest.approx(paper.jerk_sup)
    law = sim.law
    assert law["alpha1"] == 0.2 and law["alpha2"] == pytest.approx(1 / 3)
    assert law["phi"] == {"type": "linear", "gain": 100.0} and law["discretization"] == "explicit"
    assert sim.stepping == {"dt": 0.01, "substeps": 1, "integrator": "rk4", "duration": 50.0}
    sim.step(1500)  # t = 15: the second formation
    assert sim.t == 15.0 and sim.dwell_interval == 1
    np.testing.assert_allclose(sim.formation[0], [2.0, np.sqrt(3)])


def test_explicit_initial_state(paper):
    start = {"q": np.ones((6, 2)), "qd": np.zeros((6, 2)), "a": [[0.5, -0.5]] * 6}
    sim = mms.Simulation(paper, initial=start)
    np.testing.assert_array_equal(sim.q, 1.0)
    np.testing.assert_array_equal(sim.a[:, 1], -0.5)
    # Keys left out come from (seed, run).
    part = mms.Simulation(paper, seed=9, run=4, initial={"qd": np.zeros((6, 2))})
    drawn = paper.initial_state(seed=9, run=4)
    np.testing.assert_array_equal(part.q, drawn["q"])
    np.testing.assert_array_equal(part.qd, 0.0)


def test_set_state_and_copy(paper):
    sim = mms.Simulation(paper, seed=3)
    other = copy.deepcopy(sim)
    sim.set_state(q=np.zeros((6, 2)), k=1500)
    assert sim.k == 1500 and sim.t == 15.0 and sim.dwell_interval == 1
    np.testing.assert_array_equal(sim.q, 0.0)
    assert other.k == 0 and not np.array_equal(other.q, 0.0)


def test_scenario_round_trips_and_pickles(paper):
    assert mms.Scenario.from_dict(paper.to_dict()) == paper
    assert mms.Scenario.from_json(paper.to_json()) == paper
    assert pickle.loads(pickle.dumps(paper)) == paper
    facts = paper.facts
    assert facts["n"] == 6 and facts["periods"] == 5000
    assert facts["graph_intervals"][0]["eigenvalues"][0] == pytest.approx(0.268, abs=1e-3)
    assert paper.warnings == []
    assert paper.dwell_intervals == [(0.0, 15.0), (15.0, 35.0), (35.0, 50.0)]
    assert paper.tolerances["velocity"] == 0.05
    assert (paper.n, paper.m, paper.periods, paper.runs, paper.seed) == (6, 2, 5000, 1000, 1)
    bound = paper.estimator_bound(paper.initial_state(run=0)["a"])
    assert bound is not None and bound > 0


def test_scenario_from_file_and_numpy_in_dicts(repo):
    sc = mms.Scenario.from_file(repo / "scenarios" / "paper.json", ["simulation.dt=0.001"])
    assert sc.dt == 0.001 and sc.periods == 50000
    d = sc.to_dict()
    d["initial"]["q"] = np.zeros((6, 2))  # NumPy arrays where the format has arrays
    d["simulation"]["duration"] = np.float64(1.0)
    sc2 = mms.Scenario.from_dict(d)
    np.testing.assert_array_equal(mms.Simulation(sc2).q, 0.0)


def test_warnings_name_the_assumption(repo):
    sc = mms.Scenario.from_file(repo / "scenarios" / "corollary1-unpinned.json")
    assert any(w.startswith("A1:") for w in sc.warnings)
    assert sc.facts["warnings"] == sc.warnings


def test_stepping_past_the_horizon_goes_on_as_a_longer_run_would():
    """Issue 23, item 11: step() past the horizon is documented: it is the longer run's
    step, formation switches included (the paper's first switch is at 15 s)."""
    short = mms.Simulation(mms.Scenario.paper().with_overrides(["simulation.duration=14"]), run=0)
    long = mms.Simulation(mms.Scenario.paper(), run=0)
    e_short, e_long = short.step(1700), long.step(1700)
    assert short.t == long.t == pytest.approx(17.0)
    assert np.array_equal(short.q, long.q) and np.array_equal(short.a, long.a)
    assert e_short == e_long
    np.testing.assert_array_equal(short.formation, long.formation)
    # run() stops at the horizon: past it, it records the current instant only.
    assert short.run().t.tolist() == [short.t]
