"""mms.grid: every cell is mms.sweep of the scenario with the cell's overrides; arrays shaped
like the grid; the CLI's grid; bad axes named; pickling; to_pandas."""

from __future__ import annotations

import json
import pickle

import numpy as np
import pytest

import mms

AXES = {"controller.beta": [2, 8], "simulation.dt": "0.01:0.005:2"}


def without_timing(summary: dict) -> dict:
    return {k: v for k, v in summary.items() if k != "timing"}


@pytest.fixture(scope="module")
def result(short: mms.Scenario) -> mms.GridResult:
    return mms.grid(short, AXES, runs=4, seed=5, threads=2)


def test_axes_and_shape(result: mms.GridResult) -> None:
    assert result.axes == [("controller.beta", [2, 8]), ("simulation.dt", [0.01, 0.005])]
    assert result.shape == [2, 2]
    assert len(result) == len(result.cells) == 4
    assert result.summary["cells"][1]["values"] == {"controller.beta": 2, "simulation.dt": 0.005}


def test_cells_equal_plain_sweeps(short: mms.Scenario, result: mms.GridResult) -> None:
    for cell, summary in zip(result.cells, result.summary["cells"]):
        plain = mms.sweep(short.with_overrides(summary["set"]), runs=4, seed=5, threads=2)
        assert without_timing(cell.summary) == without_timing(plain.summary)
        assert without_timing(summary["summary"]) == without_timing(plain.summary)
        for metric in mms.METRICS:
            np.testing.assert_array_equal(cell.settle[metric], plain.settle[metric])


def test_arrays_are_shaped_like_the_grid(result: mms.GridResult) -> None:
    median = result.settle("formation")
    assert median.shape == (2, 2) and median.dtype == np.float64
    for (i, j), value in np.ndenumerate(median):
        cell = result.cells[2 * i + j].summary
        want = cell["intervals"][0]["metrics"]["formation"]["median"]
        assert value == want or (want is None and np.isnan(value))
    settled = result.statistic("velocity.settled")
    assert np.all(settled == 0)  # explicit at 10 ms and 5 ms: the velocity chatters
    assert np.all(np.isnan(result.settle("velocity", stat="p95")))
    ub = result.statistic("tracking.ub_median", interval=0)
    assert np.all(ub > 0)
    peak = result.statistic("effort.peak_median")
    for (i, j), value in np.ndenumerate(peak):
        cell = result.cells[2 * i + j]
        assert value == cell.summary["intervals"][0]["effort"]["peak"]["median"]
        assert value == np.median(cell.effort["peak"][:, 0])
    with pytest.raises(ValueError, match="unknown effort statistic"):
        result.statistic("effort.mean")


def test_one_axis_and_string_values(short: mms.Scenario) -> None:
    r = mms.grid(
        short,
        {"simulation.discretization": ["explicit", "implicit-local"]},
        runs=2,
        seed=1,
    )
    assert r.shape == [2]
    assert r.settle("estimator", stat="settled").tolist() == [0.0, 2.0]


def test_bad_axes_name_the_cell_and_field(short: mms.Scenario) -> None:
    with pytest.raises(mms.ScenarioError, match=r"^grid cell controller.beta=-1: controller.beta: must be > 0") as e:
        mms.grid(short, {"controller.beta": [2, -1]}, runs=1)
    assert e.value.path == "controller.beta"
    with pytest.raises(mms.ScenarioError, match=r'grid cell controller.betta=1: override controller.betta: unknown field "betta"'):
        mms.grid(short, {"controller.betta": [1]}, runs=1)
    with pytest.raises(ValueError, match=r"grid controller.beta: empty value list"):
        mms.grid(short, {"controller.beta": []}, runs=1)
    with pytest.raises(ValueError, match=r'stop "x" is not a finite number'):
        mms.grid(short, {"controller.beta": "1:x:3"}, runs=1)
    with pytest.raises(mms.ScenarioError, match=r"grid cell controller.beta=two: controller.beta: expected a number"):
        mms.grid(short, {"controller.beta": ["two"]}, runs=1)
    with pytest.raises(ValueError, match=r"no axes"):
        mms.grid(short, {}, runs=1)
    # One field under two spellings is one path (issue 23, item 3); values too large for
    # a float are said to be so (item 10).
    with pytest.raises(ValueError, match=r"grid formations\[0\]\.until: the path is on two axes"):
        mms.grid(short, {"formations.0.until": [10], "formations[0].until": [12]}, runs=1)
    with pytest.raises(ValueError, match=r"the value 1e400 is a number out of range"):
        mms.grid(short, {"controller.beta": "2,1e400"}, runs=1)
    with pytest.raises(mms.ScenarioError, match=r"override controller.beta: the value \[2 is not valid JSON"):
        short.with_overrides(["controller.beta=[2"])
    with pytest.raises(ValueError, match=r"more than the 1000000 a grid may have"):
        mms.grid(short, {"controller.beta": "1:2:1001", "controller.alpha1": "0.1:0.9:1000"}, runs=1)
    with pytest.raises(ValueError, match=r'unknown statistic "mean"'):
        mms.grid(short, {"controller.beta": [2]}, runs=1).statistic("formation.mean")
    with pytest.raises(ValueError, match=r"interval 3: out of range"):
        mms.grid(short, {"controller.beta": [2]}, runs=1).settle("formation", interval=3)


def test_pickles(result: mms.GridResult) -> None:
    back = pickle.loads(pickle.dumps(result))
    assert back.summary == result.summary
    assert back.axes == result.axes
    np.testing.assert_array_equal(back.settle("tracking", "max"), result.settle("tracking", "max"))
    cell = pickle.loads(pickle.dumps(result.cells[3]))
    assert cell.summary == result.cells[3].summary
    np.testing.assert_array_equal(cell.ultimate["max"]["formation"], result.cells[3].ultimate["max"]["formation"])
    # A fresh result's arrays come from the typed summaries, a pickled one's from the JSON:
    # the same numbers.
    for fresh, again in zip(result.cells, back.cells):
        for metric in mms.METRICS:
            np.testing.assert_array_equal(fresh.settle[metric], again.settle[metric])
            for kind in ("max", "rms"):
                np.testing.assert_array_equal(fresh.ultimate[kind][metric], again.ultimate[kind][metric])
        for kind in ("peak", "rms"):
            np.testing.assert_array_equal(fresh.effort[kind], again.effort[kind])
        assert (fresh.outside_limits is None) == (again.outside_limits is None)


def test_equals_the_cli_grid(run_cli, scenario_file, tmp_path, short, result) -> None:
    out = tmp_path / "grid.json"
    args = ["--grid", "controller.beta=2,8", "--grid", "simulation.dt=0.01:0.005:2"]
    run_cli("sweep", scenario_file(short), "--runs", 4, "--seed", 5, *args, "--out", out, "--quiet")
    theirs = json.loads(out.read_text())
    ours = result.summary
    assert ours["axes"] == theirs["axes"]
    for a, b in zip(ours["cells"], theirs["cells"]):
        assert a["values"] == b["values"] and a["set"] == b["set"]
        mine, cli = without_timing(a["summary"]), without_timing(b["summary"])
        # The notes say the same but word remedies each front end's way.
        assert len(mine.pop("notes")) == len(cli.pop("notes"))
        assert mine == cli


def test_to_pandas(result: mms.GridResult) -> None:
    pd = pytest.importorskip("pandas")
    df = result.to_pandas()
    assert isinstance(df, pd.DataFrame)
    assert len(df) == 4 * 1 * 5  # cells × dwell intervals × metrics
    assert list(df.columns[:6]) == ["controller.beta", "simulation.dt", "interval", "start", "end", "metric"]
    row = df[(df["controller.beta"] == 8) & (df["simulation.dt"] == 0.005) & (df["metric"] == "formation")]
    np.testing.assert_equal(row["median"].item(), result.settle("formation")[1, 1])
    assert row["ub_median"].item() == result.statistic("formation.ub_median")[1, 1] > 0
