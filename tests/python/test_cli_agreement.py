"""The binding gives the CLI's numbers bit for bit: single runs, trajectories, sweeps."""

from __future__ import annotations

import json

import numpy as np
import pytest

import mms


def bits(x: np.ndarray) -> np.ndarray:
    """The IEEE-754 bit patterns, so that equality is exact (and NaN == NaN)."""
    return np.ascontiguousarray(x, dtype=np.float64).view(np.uint64)


@pytest.mark.parametrize(
    ("overrides", "seed", "run"),
    [
        ([], 1, 0),
        ([], 7, 3),
        (["simulation.discretization=implicit-local"], 1, 5),
        (["simulation.integrator=semi-implicit-euler", "simulation.substeps=3"], 2, 1),
    ],
)
def test_final_state_equals_cli(run_cli, scenario_file, tmp_path, paper, overrides, seed, run):
    sc = paper.with_overrides(overrides)
    path = scenario_file(sc)
    final = tmp_path / "final.json"
    run_cli("simulate", path, "--seed", seed, "--run", run, "--final", final)
    expected = json.loads(final.read_text())

    sim = mms.Simulation(sc, seed=seed, run=run)
    sim.run(every=sc.periods)
    assert sim.k == sc.periods
    assert sim.t == expected["t"]
    for key in ("q", "qd", "a"):
        np.testing.assert_array_equal(bits(getattr(sim, key)), bits(np.array(expected[key])))


def test_default_seed_is_the_scenarios_like_the_cli(run_cli, scenario_file, tmp_path, short):
    path = scenario_file(short)
    final = tmp_path / "final.json"
    run_cli("simulate", path, "--final", final)
    sim = mms.Simulation(short)
    sim.run()
    np.testing.assert_array_equal(bits(sim.q), bits(np.array(json.loads(final.read_text())["q"])))


@pytest.mark.parametrize("every", [1, 7])
def test_trajectory_equals_cli(run_cli, scenario_file, tmp_path, short, every):
    path = scenario_file(short)
    out = tmp_path / "trajectory.json"
    run_cli("simulate", path, "--seed", 3, "--run", 2, "--out", out, "--every", every)
    expected = json.loads(out.read_text())

    traj = mms.Simulation(short, seed=3, run=2).run(every=every)
    np.testing.assert_array_equal(bits(traj.t), bits(np.array(expected["t"])))
    for key in ("q", "qd", "a", "tau"):
        np.testing.assert_array_equal(bits(getattr(traj, key)), bits(np.array(expected[key])))
    for metric in mms.METRICS:
        np.testing.assert_array_equal(
            bits(traj.errors[metric]), bits(np.array(expected["errors"][metric]))
        )


def without_timing(summary: dict) -> dict:
    return {k: v for k, v in summary.items() if k != "timing"}


@pytest.mark.parametrize("discretization", ["explicit", "implicit-local"])
def test_sweep_equals_cli(run_cli, scenario_file, tmp_path, paper, discretization):
    path = scenario_file(paper)
    out = tmp_path / "sweep.json"
    run_cli(
        "sweep",
        path,
        "--runs",
        6,
        "--seed",
        11,
        "--set",
        "simulation.duration=2",
        "--set",
        f"simulation.discretization={discretization}",
        "--out",
        out,
        "--quiet",
    )
    expected = json.loads(out.read_text())

    d = paper.to_dict()
    d["simulation"]["duration"] = 2
    d["simulation"]["discretization"] = discretization
    result = mms.sweep(mms.Scenario.from_dict(d), runs=6, seed=11, threads=2)

    ours, theirs = without_timing(result.summary), without_timing(expected)
    # The notes say the same but word remedies each front end's way.
    assert len(ours.pop("notes")) == len(theirs.pop("notes"))
    assert ours == theirs
    assert set(result.summary["timing"]) == set(expected["timing"])
    for note in result.summary["notes"]:
        assert "--set" not in note, note
        if "Remedy" in note:
            assert 'scenario.with_overrides(["simulation.discretization=implicit-local"])' in note
    # settle: the per-run rows as (runs, intervals) arrays, NaN where not settled.
    for metric in mms.METRICS:
        rows = [
            [np.nan if x is None else x for x in r["settle"][metric]] for r in expected["per_run"]
        ]
        np.testing.assert_array_equal(result.settle[metric], np.array(rows, dtype=float))
        assert result.settle[metric].shape == (6, len(expected["intervals"]))
    # ultimate: the per-run max and RMS the same way.
    for q in ("max", "rms"):
        for metric in mms.METRICS:
            rows = [
                [np.nan if x is None else x for x in r["ultimate"][q][metric]]
                for r in expected["per_run"]
            ]
            np.testing.assert_array_equal(
                bits(result.ultimate[q][metric]), bits(np.array(rows, dtype=float))
            )
