"""`mms.dask`: sweeps and grids of sweeps as tasks on a Dask cluster (a LocalCluster of two
worker processes here). The merged result is the local sweep's, the summary byte for byte
but for its timing, even when a worker is killed mid-sweep; `import mms` needs no Dask."""

from __future__ import annotations

import os
import signal
import threading
import time

import numpy as np
import pytest

import mms

distributed = pytest.importorskip("distributed")
import mms.dask  # noqa: E402  (after the skip: needs distributed)

from test_chunks import assert_same, short  # noqa: E402


@pytest.fixture(scope="module")
def client():
    with distributed.LocalCluster(
        n_workers=2, processes=True, threads_per_worker=1, dashboard_address=":0"
    ) as cluster, distributed.Client(cluster) as c:
        yield c


def test_dask_sweep_is_the_local_sweep(client):
    sc = short()
    got = mms.dask.sweep(sc, runs=40, seed=3, client=client, chunk=7)
    assert_same(got, mms.sweep(sc, runs=40, seed=3, threads=2))
    assert got.summary["timing"]["threads"] == 2
    # The defaults: the scenario's seed, the current client.
    got = mms.dask.sweep(sc, runs=5)
    assert_same(got, mms.sweep(sc, runs=5))


def test_dask_grid_is_the_local_grid(client):
    sc = short()
    axes = {"controller.beta": [2, 8], "simulation.dt": [0.01, 0.005]}
    got = mms.dask.grid(sc, axes, runs=6, seed=2, client=client, chunk=4)
    assert isinstance(got, mms.GridResult)
    local = mms.grid(sc, axes, runs=6, seed=2, threads=2)
    assert got.shape == local.shape == [2, 2]
    assert got.axes == local.axes
    for g, w in zip(got.cells, local.cells):
        assert_same(g, w)
    strip = lambda cell: {k: v for k, v in cell.items() if k != "summary"}  # noqa: E731
    assert [strip(c) for c in got.summary["cells"]] == [
        strip(c) for c in local.summary["cells"]
    ]
    np.testing.assert_array_equal(
        got.statistic("estimator.median"), local.statistic("estimator.median")
    )


def test_dask_grid_takes_what_mms_grid_takes(client):
    """Issue 23, item 11: a "start:stop:count" or "v1,v2" string was iterated character by
    character, and the result was a dict."""
    sc = short()
    got = mms.dask.grid(sc, {"controller.beta": "2:8:3"}, runs=3, client=client)
    assert got.axes == mms.grid(sc, {"controller.beta": "2:8:3"}, runs=1).axes
    assert [v for _, values in got.axes for v in values] == [2, 5, 8]
    got = mms.dask.grid(sc, {"controller.beta": "2,8"}, runs=3, client=client, chunk=2)
    assert got.axes == [("controller.beta", [2, 8])]
    for g, w in zip(got.cells, mms.grid(sc, {"controller.beta": [2, 8]}, runs=3).cells):
        assert_same(g, w)
    with pytest.raises(ValueError, match="cells"):
        mms.dask.grid(
            sc, {"controller.beta": "1:2:10000", "controller.alpha1": "0.1:0.9:10000"},
            client=client,
        )


def test_bad_arguments_are_refused_before_submitting(client):
    with pytest.raises(ValueError, match="chunk: must be an integer >= 1"):
        mms.dask.sweep(short(), runs=4, client=client, chunk=0)
    with pytest.raises(ValueError, match="runs: must be an integer >= 1"):
        mms.dask.sweep(short(), runs=0, client=client)
    with pytest.raises(mms.ScenarioError):
        mms.dask.grid(short(), {"controller.beta": [-1]}, runs=2, client=client)
    # Issue 23, item 11: a negative seed failed on a worker as "Compute Failed".
    with pytest.raises(ValueError, match="seed: must be an integer >= 0, got -1"):
        mms.dask.sweep(short(), runs=2, seed=-1, client=client)
    with pytest.raises(ValueError, match="seed: must be an integer >= 0, got True"):
        mms.dask.grid(short(), {"controller.beta": [2]}, runs=2, seed=True, client=client)


def test_a_killed_worker_costs_nothing_but_time():
    """SIGKILL one worker process while it runs a task, after the first chunk has come back:
    Dask runs its tasks again elsewhere and the result is the local sweep's."""
    sc = short(**{"simulation.duration": 10})
    runs, chunk = 120, 5
    with distributed.LocalCluster(
        n_workers=2, processes=True, threads_per_worker=1, dashboard_address=":0"
    ) as cluster, distributed.Client(cluster) as c:
        pids = c.run(os.getpid)
        killed: dict[str, object] = {}

        def kill_one() -> None:
            deadline = time.monotonic() + 60
            scheduler = cluster.scheduler  # in this process: read its state directly
            while time.monotonic() < deadline:
                try:
                    done = any(
                        "mms-sweep" in str(k) and ts.state == "memory"
                        for k, ts in list(scheduler.tasks.items())
                    )
                    busy = {
                        ws.address: [t.key for t in ws.processing]
                        for ws in list(scheduler.workers.values())
                        if ws.processing
                    }
                except RuntimeError:  # changed while read: look again
                    continue
                if done and busy:
                    victim = next(iter(busy))
                    killed["worker"], killed["tasks"] = victim, list(busy[victim])
                    os.kill(pids[victim], signal.SIGKILL)
                    return
                time.sleep(0.005)

        killer = threading.Thread(target=kill_one)
        killer.start()
        got = mms.dask.sweep(sc, runs=runs, seed=1, client=c, chunk=chunk)
        killer.join()
    assert killed.get("tasks"), "no worker was killed while running a task"
    assert_same(got, mms.sweep(sc, runs=runs, seed=1, threads=2))
