"""A master arm as the leader from Python: the operator's ``leader_torque``, checked and held
for one period; what the master did in ``Trajectory.leader``; the CLI's trajectory agreeing;
the example of a pushed master."""

from __future__ import annotations

import json
import pickle
import subprocess
import sys

import numpy as np
import pytest

import mms


@pytest.fixture()
def master(repo):
    return mms.Scenario.from_file(repo / "scenarios" / "master-slave.json", ["simulation.duration=2"])


def test_the_leader_of_a_master_scenario_is_the_master(master):
    sim = mms.Simulation(master)
    leader = sim.leader
    np.testing.assert_array_equal(leader["position"], [30.0, 0.0])
    assert set(leader) == {"position", "velocity", "acceleration", "jerk", "torque"}
    assert master.facts["master"] == {
        "arm": "planar2",
        "drive": "track",
        "servo": "continuous",
        "reference_offset": 0.0,
    }
    assert "torque" not in mms.Simulation(mms.Scenario.paper()).leader


def test_leader_torque_is_held_for_one_period_then_the_drive_returns(master):
    sim = mms.Simulation(master)
    pushed = sim.copy()
    drive = sim.leader["torque"]
    pushed.step(leader_torque=drive + [50.0, 0.0])
    sim.step()
    assert not np.array_equal(pushed.leader["position"], sim.leader["position"])
    # The drive computes the next period's torque from the master's own state again.
    assert not np.array_equal(pushed.leader["torque"], drive + [50.0, 0.0])
    # Under a sampled servo (τ0 held over the period), the drive's own torque given back
    # reproduces the undisturbed run bit for bit; a continuous servo's differs from it.
    sampled = master.with_overrides(['leader.drive.servo="sampled"'])
    for scenario, equal in ((sampled, True), (master, False)):
        alone, same = mms.Simulation(scenario), mms.Simulation(scenario)
        same.step(leader_torque=alone.leader["torque"])
        alone.step()
        assert np.array_equal(same.leader["position"], alone.leader["position"]) == equal
        np.testing.assert_array_equal(same.q, alone.q)


@pytest.mark.parametrize(
    ("value", "message"),
    [
        ([1.0], "leader_torque: expected a float64 array of shape (2,)"),
        ([[1.0, 2.0]], "leader_torque: expected a float64 array of shape (2,)"),
        ([np.nan, 0.0], "leader_torque[0]: expected a finite number, got NaN"),
        ([0.0, np.inf], "leader_torque[1]: expected a finite number, got inf"),
        ("push", "leader_torque: expected a float64 array of shape (2,)"),
    ],
)
def test_leader_torque_is_validated(master, value, message):
    sim = mms.Simulation(master)
    before = sim.leader["torque"]
    with pytest.raises(ValueError) as e:
        sim.step(leader_torque=value)
    assert message in str(e.value)
    assert sim.k == 0
    np.testing.assert_array_equal(sim.leader["torque"], before)


def test_leader_torque_needs_one_period_and_a_master(master):
    with pytest.raises(ValueError, match="leader_torque drives exactly one period"):
        mms.Simulation(master).step(2, leader_torque=[0.0, 0.0])
    with pytest.raises(ValueError, match="analytic curve"):
        mms.Simulation(mms.Scenario.paper()).step(leader_torque=[0.0, 0.0])


def test_a_trajectory_keeps_the_masters_path_and_pickles_it(master):
    sim = mms.Simulation(master)
    traj = sim.run(every=10)
    assert traj.leader is not None
    assert traj.leader["q"].shape == (len(traj), 2)
    assert set(traj.leader) == {"q", "qd", "a", "tau"}
    again = pickle.loads(pickle.dumps(traj))
    for key, values in traj.leader.items():
        np.testing.assert_array_equal(again.leader[key], values)
    assert mms.Simulation(mms.Scenario.paper()).run(until=0.05).leader is None


def test_the_cli_records_the_same_master_path(master, repo, cli, tmp_path):
    out = tmp_path / "traj.json"
    subprocess.run(
        [str(cli), "simulate", str(repo / "scenarios" / "master-slave.json"),
         "--set", "simulation.duration=2", "--every", "10", "--out", str(out)],
        check=True, capture_output=True,
    )
    doc = json.loads(out.read_text())
    traj = mms.Simulation(master).run(every=10)
    for key in ("q", "qd", "a", "tau"):
        np.testing.assert_array_equal(np.array(doc["leader"][key]), traj.leader[key])


def test_the_operator_example_passes(repo):
    proc = subprocess.run(
        [sys.executable, str(repo / "examples" / "operator_master.py")],
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "back on it and every error is below its tolerance" in proc.stdout


def test_a_batch_pushes_each_runs_master_as_the_simulation_does(master):
    batch = mms.Batch(master, seed=1, runs=range(3))
    push = np.full((3, 2), np.nan)
    push[1] = [30.0, -5.0]                      # only run 1's master is pushed
    batch.step(leader_torque=push)
    batch.step(20)
    for r in range(3):
        sim = mms.Simulation(master, seed=1, run=r)
        if r == 1:
            sim.step(leader_torque=[30.0, -5.0])
        else:
            sim.step()
        sim.step(20)
        np.testing.assert_array_equal(batch.q[r], sim.q)
        np.testing.assert_array_equal(batch.a[r], sim.a)
    assert not np.array_equal(batch.q[1], batch.q[0])


@pytest.mark.parametrize(
    ("value", "message"),
    [
        (np.zeros((2, 2)), "leader_torque: expected a float64 array of shape (3, 2)"),
        (np.array([[0.0, 0.0], [0.0, np.nan], [0.0, 0.0]]),
         "leader_torque[1][1]: expected a finite number, got NaN"),
    ],
)
def test_a_batchs_leader_torque_is_validated_and_changes_nothing_on_error(master, value, message):
    batch = mms.Batch(master, seed=1, runs=range(3))
    q = batch.q.copy()
    with pytest.raises(ValueError) as e:
        batch.step(leader_torque=value)
    assert message in str(e.value)
    assert batch.k == 0
    np.testing.assert_array_equal(batch.q, q)
    with pytest.raises(ValueError, match="torque"):
        batch.step(torque=np.zeros((2, 6, 2)), leader_torque=np.zeros((3, 2)))
    assert batch.k == 0
    with pytest.raises(ValueError, match="analytic curve"):
        mms.Batch(mms.Scenario.paper(), runs=range(2)).step(leader_torque=np.zeros((2, 2)))


def test_an_all_nan_leader_torque_leaves_the_master_to_its_drive(master):
    given, plain = mms.Simulation(master), mms.Simulation(master)
    given.step(leader_torque=[np.nan, np.nan])
    plain.step()
    np.testing.assert_array_equal(given.leader["position"], plain.leader["position"])
    np.testing.assert_array_equal(given.q, plain.q)
