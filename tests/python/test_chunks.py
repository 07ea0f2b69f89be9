"""A sweep in pieces: `mms.sweep_chunk` runs a range of runs and returns their outcomes as
bytes, `mms.merge_chunks` merges chunks of any sizes in any order into the `SweepResult` of
`mms.sweep` (the summary byte for byte but for its timing); `Scenario`, `SweepResult` and
`Trajectory` pickle, a URDF scenario with its files' text; `mms` imports without Dask."""

from __future__ import annotations

import json
import pickle
import shutil
import subprocess
import sys

import numpy as np
import pytest

import mms


def short(**overrides: object) -> mms.Scenario:
    base = {"simulation.duration": 2, "simulation.discretization": "implicit-local"}
    base.update(overrides)
    return mms.Scenario.paper().with_overrides([f"{k}={json.dumps(v)}" for k, v in base.items()])


def without_timing(result: mms.SweepResult) -> str:
    summary = dict(result.summary)
    summary.pop("timing")
    return json.dumps(summary, sort_keys=True)


def assert_same(got: mms.SweepResult, want: mms.SweepResult) -> None:
    assert without_timing(got) == without_timing(want)
    for metric in mms.METRICS:
        np.testing.assert_array_equal(got.settle[metric], want.settle[metric])
        for kind in ("max", "rms"):
            np.testing.assert_array_equal(got.ultimate[kind][metric], want.ultimate[kind][metric])


def test_chunks_in_any_order_merge_into_the_sweep():
    sc = short()
    want = mms.sweep(sc, runs=9, seed=4, threads=2)
    chunks = [mms.sweep_chunk(sc, a, b, seed=4) for a, b in [(5, 9), (0, 1), (1, 5), (3, 3)]]
    assert all(isinstance(c, bytes) for c in chunks)
    got = mms.merge_chunks(sc, chunks, wall_seconds=0.5, threads=3)
    assert_same(got, want)
    assert got.summary["timing"]["wall_seconds"] == 0.5
    assert got.summary["timing"]["threads"] == 3


def test_limits_and_effort_travel_in_chunks_and_pickle(repo):
    # Every joint within 1 rad of 0: the Panda's joints 4 and 6 start outside their ranges.
    at_zero = ["simulation.duration=1", 'initial.q={"uniform": [-1, 1]}']
    sc = mms.Scenario.from_file(repo / "scenarios" / "panda-team.json", at_zero)
    want = mms.sweep(sc, runs=5, seed=2)
    assert want.outside_limits.shape == (5, 1) and (want.outside_limits > 0).any()
    got = mms.merge_chunks(sc, [mms.sweep_chunk(sc, 2, 5, seed=2), mms.sweep_chunk(sc, 0, 2, seed=2)], 1.0)
    assert without_timing(got) == without_timing(want)
    np.testing.assert_array_equal(got.outside_limits, want.outside_limits)
    for kind in ("peak", "rms"):
        assert want.effort[kind].shape == (5, 1) and (want.effort[kind] > 0).all()
        np.testing.assert_array_equal(got.effort[kind], want.effort[kind])
        np.testing.assert_array_equal(pickle.loads(pickle.dumps(want)).effort[kind], want.effort[kind])
    np.testing.assert_array_equal(pickle.loads(pickle.dumps(want)).outside_limits, want.outside_limits)
    limits = want.summary["intervals"][0]["outside_limits"]
    assert limits["runs"] == 5 and limits["fraction"]["max"] == want.outside_limits.max()


def test_chunks_that_are_not_one_sweep_are_refused():
    sc = short()
    c = lambda a, b, seed=1: mms.sweep_chunk(sc, a, b, seed=seed)  # noqa: E731
    with pytest.raises(ValueError, match="run 1 is missing"):
        mms.merge_chunks(sc, [c(0, 1), c(2, 3)], 1.0)
    with pytest.raises(ValueError, match="run 0 is twice"):
        mms.merge_chunks(sc, [c(0, 1), c(0, 2)], 1.0)
    with pytest.raises(ValueError, match="seed 2 instead of 1"):
        mms.merge_chunks(sc, [c(0, 1), c(1, 2, seed=2)], 1.0)
    with pytest.raises(ValueError, match="another scenario.*it has 200 periods instead of 300"):
        mms.merge_chunks(short(**{"simulation.duration": 3}), [c(0, 1)], 1.0)
    with pytest.raises(ValueError, match=r"chunks\[1\]: not a sweep chunk"):
        mms.merge_chunks(sc, [c(0, 1), b"junk"], 1.0)
    with pytest.raises(ValueError, match="runs: must be >= 1"):
        mms.merge_chunks(sc, [], 1.0)
    with pytest.raises(ValueError, match="stop: must be >= start"):
        mms.sweep_chunk(sc, 3, 2)


# Pickling.


def test_scenario_and_results_pickle():
    sc = short()
    assert pickle.loads(pickle.dumps(sc)) == sc
    result = mms.sweep(sc, runs=3, threads=1)
    back = pickle.loads(pickle.dumps(result))
    assert isinstance(back, mms.SweepResult)
    assert back.summary == result.summary
    assert_same(back, result)
    traj = mms.Simulation(sc, seed=1, run=0).run(every=50)
    t2 = pickle.loads(pickle.dumps(traj))
    for name in ("k", "t", "q", "qd", "a", "tau"):
        np.testing.assert_array_equal(getattr(t2, name), getattr(traj, name))
    for metric in mms.METRICS:
        np.testing.assert_array_equal(t2.errors[metric], traj.errors[metric])
        np.testing.assert_array_equal(t2.ultimate["max"][metric], traj.ultimate["max"][metric])


def test_urdf_scenario_pickles_without_its_files(repo, tmp_path):
    """A worker on another machine has no copy of the URDF files: the pickle carries them."""
    where = tmp_path / "scenarios"
    shutil.copytree(repo / "scenarios" / "robots", where / "robots")
    shutil.copy(repo / "scenarios" / "ur5-team.json", where)
    sc = mms.Scenario.from_file(where / "ur5-team.json", ["simulation.duration=0.2"])
    data = pickle.dumps(sc)
    assert pickle.loads(data) == sc  # the files are still there: same paths
    want = mms.sweep(sc, runs=2, threads=1)
    shutil.rmtree(where)
    back = pickle.loads(data)
    assert back.arm(0).kind == "urdf"
    assert_same(mms.sweep(back, runs=2, threads=1), want)


def test_mms_imports_without_dask():
    """Dask is optional: `import mms` never needs it, `import mms.dask` names the extra."""
    code = (
        "import sys\n"
        "sys.modules['dask'] = sys.modules['distributed'] = None\n"
        "import mms\n"
        "mms.sweep(mms.Scenario.paper().with_overrides(['simulation.duration=0.1']), runs=1)\n"
        "try:\n"
        "    import mms.dask\n"
        "except ImportError as e:\n"
        "    print(e)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert "pip install 'mms[dask]'" in out.stdout
