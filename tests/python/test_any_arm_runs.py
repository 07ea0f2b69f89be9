"""Simulation, Trajectory and sweep for arms beyond the paper's: any joint count m, state as
(n, m) arrays, torque overrides of shape (n, m), and the same numbers as the CLI's sweep."""

import json
import subprocess

import numpy as np
import pytest

import mms


@pytest.mark.parametrize(
    "name, m", [("planar3", 3), ("ur5-team", 6), ("panda-team", 7), ("mixed-payload", 6)]
)
def test_simulation_of_any_arm(repo, name, m):
    sc = mms.Scenario.from_file(str(repo / "scenarios" / f"{name}.json"))
    assert sc.m == m
    sim = mms.Simulation(sc, seed=1, run=0)
    assert sim.q.shape == (6, m) and sim.m == m
    traj = sim.run(until=0.5, every=10)
    assert traj.q.shape == (6, 6, m) and traj.tau.shape == (6, 6, m)
    assert sim.leader["position"].shape == (m,)
    # One period with the caller's torques: the built-in ones but agent 0 held at zero.
    sim.step(n=0)
    tau = np.full((6, m), np.nan)
    tau[0] = 0.0
    sim.step(torque=tau)
    np.testing.assert_array_equal(sim.tau[0], np.zeros(m))
    with pytest.raises(ValueError, match=rf"torque: expected a float64 array of shape \(6, {m}\)"):
        sim.step(torque=np.zeros((6, m + 1)))


def test_sweep_of_a_urdf_team_equals_the_cli(repo, run_cli, tmp_path):
    path = repo / "scenarios" / "ur5-team.json"
    out = tmp_path / "sweep.json"
    run_cli("sweep", path, "--runs", 3, "--seed", 2, "--set", "simulation.duration=1",
            "--out", out, "--quiet")
    expected = json.loads(out.read_text())
    sc = mms.Scenario.from_file(str(path), ["simulation.duration=1"])
    result = mms.sweep(sc, runs=3, seed=2, threads=2)
    for key in ("intervals", "per_run", "estimator_bound", "diverged"):
        assert result.summary[key] == expected[key], key
