"""The ultimate bound in Python: `SweepResult.ultimate` as (runs, intervals) arrays (NaN where
a run has none), the summary's statistics of them, and the same numbers from a recorded
trajectory's errors with NumPy (docs/model.md#errors-and-settle-times)."""

from __future__ import annotations

import numpy as np
import pytest

import mms


def paper(*overrides: str) -> mms.Scenario:
    return mms.Scenario.paper().with_overrides(list(overrides))


def window_of(traj: mms.Trajectory, sc: mms.Scenario, s: int, window: float) -> np.ndarray:
    """The recorded instants of dwell interval s with t >= t_{s+1} - window (slack 1e-9 h):
    the last interval keeps the horizon's instant, an earlier one stops before its switch,
    the first does not hold t = 0."""
    start, end = sc.dwell_intervals[s]
    slack = 1e-9 * sc.dt
    t = traj.t
    inside = (t >= start - slack) & (t > 0)
    if s + 1 < len(sc.dwell_intervals):
        inside &= t < end - slack
    return inside & (t >= end - window - slack)


def test_arrays_have_the_sweeps_shape_and_the_summarys_values():
    sc = paper("simulation.duration=16")
    r = mms.sweep(sc, runs=3, seed=2, threads=2)
    assert sorted(r.ultimate) == ["max", "rms"]
    for q in ("max", "rms"):
        assert sorted(r.ultimate[q]) == sorted(mms.METRICS)
        for metric in mms.METRICS:
            a = r.ultimate[q][metric]
            assert a.shape == (3, 2) and a.dtype == np.float64
            assert not np.isnan(a).any()
            rows = [row["ultimate"][q][metric] for row in r.summary["per_run"]]
            np.testing.assert_array_equal(a, np.array(rows, dtype=float))
    for metric in mms.METRICS:
        assert (r.ultimate["rms"][metric] <= r.ultimate["max"][metric]).all()
        for s, iv in enumerate(r.summary["intervals"]):
            u = iv["metrics"][metric]["ultimate"]
            assert u["window"] == 1.0 and u["runs"] == 3
            col = np.sort(r.ultimate["max"][metric][:, s])
            assert u["max"]["median"] == col[1] and u["max"]["max"] == col[-1]
            assert u["max"]["p95"] == col[-1]  # nearest rank of 3: the third


def test_diverged_runs_are_nan():
    r = mms.sweep(paper("simulation.duration=3", "controller.beta=1e300"), runs=2, threads=1)
    assert len(r.summary["diverged"]) == 2
    for q in ("max", "rms"):
        for metric in mms.METRICS:
            a = r.ultimate[q][metric]
            assert a.shape == (2, 1) and np.isnan(a).all()
    u = r.summary["intervals"][0]["metrics"]["formation"]["ultimate"]
    assert u["runs"] == 0
    assert u["max"] == {"median": None, "p95": None, "max": None}


@pytest.mark.parametrize(
    ("window", "counts"),
    # 1 s: 100 instants before the switch at 1500 x 0.01, 101 up to the horizon's; a window
    # longer than an interval takes it whole (t = 0.01 ... 14.99, 15.00 ... 16.00).
    [(1.0, (100, 101)), (0.25, (25, 26)), (40.0, (1499, 101))],
)
def test_trajectory_errors_give_the_same_bounds(window, counts):
    sc = paper("simulation.duration=16", f"settle.window={window}")
    r = mms.sweep(sc, runs=1, threads=1)
    traj = mms.Simulation(sc).run(every=1)  # run 0 of the scenario's seed, as the sweep's
    for s in range(2):
        win = window_of(traj, sc, s, window)
        assert win.sum() == counts[s]
        for metric in mms.METRICS:
            e = traj.errors[metric][win]
            assert e.max() == r.ultimate["max"][metric][0, s]
            np.testing.assert_allclose(
                np.sqrt(np.mean(e**2)), r.ultimate["rms"][metric][0, s], rtol=1e-14, atol=0
            )
        assert r.summary["intervals"][s]["metrics"]["tracking"]["ultimate"]["window"] == window


def test_bad_window_is_a_scenario_error():
    with pytest.raises(mms.ScenarioError) as err:
        paper("settle.window=0")
    assert err.value.path == "settle.window"
    assert "must be > 0" in str(err.value)
    assert mms.Scenario.paper().to_dict()["settle"]["window"] == 1.0


def test_trajectory_has_the_sweeps_ultimate_bounds():
    sc = mms.Scenario.paper().with_overrides(["simulation.duration=20"])
    traj = mms.Simulation(sc, seed=5, run=1).run(every=1)
    result = mms.sweep(sc, runs=2, seed=5, threads=1)
    for kind in ("max", "rms"):
        for metric in mms.METRICS:
            np.testing.assert_array_equal(
                traj.ultimate[kind][metric], result.ultimate[kind][metric][1]
            )
    # Recorded every 10 periods: the same definition over fewer samples, at most the full max.
    sparse = mms.Simulation(sc, seed=5, run=1).run(every=10)
    assert np.all(sparse.ultimate["max"]["formation"] <= traj.ultimate["max"]["formation"])
