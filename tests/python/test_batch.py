"""Batch: R runs stepped together, run r bit for bit Simulation(scenario, seed, run=r)."""

from __future__ import annotations

import numpy as np
import pytest

import mms

STATE = ("q", "qd", "a", "tau")


def assert_runs_alone(batch: mms.Batch, sims: list[mms.Simulation], errors: np.ndarray) -> None:
    """Every run of `batch` has the state and errors of its Simulation, bit for bit."""
    for name in STATE:
        got = getattr(batch, name)
        assert got.shape == (batch.R, batch.n, batch.m) and got.dtype == np.float64
        for r, sim in enumerate(sims):
            np.testing.assert_array_equal(got[r], getattr(sim, name), err_msg=f"{name}[{r}]")
    assert errors.shape == (batch.R, 5)
    np.testing.assert_array_equal(errors, batch.errors())
    for r, sim in enumerate(sims):
        e = sim.errors()
        np.testing.assert_array_equal(errors[r], [e[k] for k in mms.Batch.error_names])


def torques(batch: mms.Batch) -> np.ndarray:
    """Some torques for every run, different per run and agent."""
    R, n, m = batch.R, batch.n, batch.m
    return (
        0.3 * np.arange(R)[:, None, None]
        - 0.1 * np.arange(n)[None, :, None]
        + 0.05 * np.arange(m)[None, None, :]
    )


@pytest.mark.parametrize("file", ["paper.json", "robust-all.json", "ur5-team.json"])
def test_run_r_is_simulation_run_r(repo, file):
    sc = mms.Scenario.from_file(repo / "scenarios" / file)
    runs = range(3, 14)
    batch = mms.Batch(sc, seed=5, runs=runs)
    sims = [mms.Simulation(sc, seed=5, run=r) for r in runs]
    assert (batch.R, len(batch), batch.runs, batch.k, batch.t) == (11, 11, runs, 0, 0.0)
    assert (batch.n, batch.m, batch.dt, batch.seed) == (sims[0].n, sims[0].m, sims[0].dt, 5)
    assert_runs_alone(batch, sims, batch.errors())

    e = batch.step(7)
    for s in sims:
        s.step(7)
    assert batch.k == 7
    assert_runs_alone(batch, sims, e)

    tau = torques(batch)
    tau[2, 1] = np.nan  # agent 1 of run 5: the built-in law
    e = batch.step(torque=tau)
    for r, s in enumerate(sims):
        s.step(torque=tau[r])
    assert_runs_alone(batch, sims, e)

    e = batch.step()
    for s in sims:
        s.step()
    assert_runs_alone(batch, sims, e)
    np.testing.assert_array_equal(batch.step(0), batch.errors())


def test_count_runs_and_defaults(paper):
    one = mms.Batch(paper, seed=2)
    assert one.runs == range(1) and one.R == 1
    b = mms.Batch(paper, seed=2, runs=4)
    assert b.runs == range(0, 4)
    sim = mms.Simulation(paper, seed=2, run=3)
    b.step(3)
    sim.step(3)
    np.testing.assert_array_equal(b.q[3], sim.q)
    # The default seed is the scenario's, as Simulation's.
    np.testing.assert_array_equal(mms.Batch(paper, runs=range(2, 3)).q[0], mms.Simulation(paper, run=2).q)
    assert mms.Batch.error_names == tuple(mms.METRICS)
    assert repr(b).startswith("Batch(scenario=") and "runs=range(0, 4)" in repr(b)


def test_every_pack_width_gives_the_same_runs(paper):
    runs = range(3, 14)
    default = mms.Batch(paper, seed=5, runs=runs)
    e_default = default.step(5)
    for lanes in (1, 4, 8):
        b = mms.Batch(paper, seed=5, runs=runs, lanes=lanes)
        np.testing.assert_array_equal(b.step(5), e_default, err_msg=f"lanes={lanes}")
        for name in STATE:
            np.testing.assert_array_equal(getattr(b, name), getattr(default, name))


@pytest.mark.parametrize("lanes", [0, 2, 16, -1])
def test_bad_lanes_raise_value_error_naming_lanes(paper, lanes):
    with pytest.raises(ValueError, match=rf"^lanes: expected 1, 4 or 8, got {lanes}$"):
        mms.Batch(paper, seed=1, runs=4, lanes=lanes)
    with pytest.raises(ValueError, match=rf"^lanes: expected 1, 4 or 8, got {lanes}$"):
        mms.sweep(paper, runs=2, lanes=lanes)


@pytest.mark.parametrize(
    "runs, words",
    [
        (range(0), "at least one run"),
        (range(3, 3), "at least one run"),
        (range(0, 10, 2), "step 1"),
        (range(-1, 3), ">= 0"),
        (0, "count >= 1"),
        (-2, "count >= 1"),
        ("4", "range with step 1 or a count"),
        ([0, 1], "range with step 1 or a count"),
        (True, "range with step 1 or a count"),
    ],
)
def test_bad_runs_raise_value_error_naming_runs(paper, runs, words):
    with pytest.raises(ValueError, match=r"^runs: ") as err:
        mms.Batch(paper, seed=1, runs=runs)
    assert words in str(err.value)


def test_bad_torques_raise_value_error_naming_torque(paper):
    b = mms.Batch(paper, seed=1, runs=range(2, 5))
    with pytest.raises(ValueError, match=r"^torque: expected a float64 array of shape \(3, 6, 2\)"):
        b.step(torque=np.zeros((6, 2)))
    with pytest.raises(ValueError, match=r"^torque: expected a float64 array of shape \(3, 6, 2\)"):
        b.step(torque=np.zeros((3, 6, 2), dtype=np.float32))
    bad = np.zeros((3, 6, 2))
    bad[1, 4, 0] = np.nan
    with pytest.raises(ValueError, match=r"^torque\[1\]\[4\]: expected finite"):
        b.step(torque=bad)
    with pytest.raises(ValueError, match=r"^n: torque drives exactly one period"):
        b.step(2, torque=np.zeros((3, 6, 2)))
    assert b.k == 0
    # Nested lists work like arrays.
    b.step(torque=np.zeros((3, 6, 2)).tolist())
    assert b.k == 1


def test_set_state(paper):
    b = mms.Batch(paper, seed=1, runs=3)
    sim = mms.Simulation(paper, seed=1, run=1)
    q = b.q
    q[1] += 0.1
    b.set_state(q=q, k=10)
    sim.set_state(q=q[1], k=10)
    assert b.k == 10
    e = b.step(4)
    sim.step(4)
    np.testing.assert_array_equal(b.qd[1], sim.qd)
    np.testing.assert_array_equal(e[1], list(sim.errors().values()))
    with pytest.raises(ValueError, match=r"^qd: expected a float64 array of shape \(3, 6, 2\)"):
        b.set_state(qd=np.zeros((6, 2)))
    bad = np.zeros((3, 6, 2))
    bad[2, 0, 1] = np.inf
    with pytest.raises(mms.ScenarioError, match=r"a\[2\]\[0\]\[1\]"):
        b.set_state(a=bad)


def test_a_diverged_run_raises_once_and_the_others_go_on(paper):
    b = mms.Batch(paper, seed=3, runs=range(10, 20))
    tau = np.zeros((10, 6, 2))
    tau[4] = 1e300
    with pytest.raises(mms.SimulationError) as err:
        b.step(torque=tau)
    assert (err.value.run, err.value.time) == (14, b.t)
    assert "run 14 diverged" in str(err.value)
    np.testing.assert_array_equal(b.diverged, np.arange(10) == 4)
    # Not raised again; the other runs are their Simulations.
    b.step(5)
    sim = mms.Simulation(paper, seed=3, run=11)
    sim.step(torque=np.zeros((6, 2)))
    sim.step(5)
    np.testing.assert_array_equal(b.q[1], sim.q)
    assert not np.all(np.isfinite(b.q[4]))
