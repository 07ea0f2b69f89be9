"""Monte-Carlo sweeps of mms on a Dask cluster (``pip install mms[dask]``).

A sweep is cut into chunks of runs ``[start, stop)`` (``chunk`` runs each, 250 by default);
each chunk is one Dask task that runs :func:`mms.sweep_chunk` on a worker (Rust, the GIL
released, ``threads`` threads per task: 1 by default, so that the worker's own threads run
tasks side by side) and returns its outcomes as a few hundred kilobytes of bytes. The
futures are gathered and merged by :func:`mms.merge_chunks` into the :class:`mms.SweepResult`
that :func:`mms.sweep` gives on one machine: the same summary, byte for byte, but for
``summary["timing"]`` (run k starts from the state drawn from (seed, k) alone). A worker
lost mid-sweep costs only its tasks, which Dask runs again elsewhere.

>>> from distributed import Client, LocalCluster          # doctest: +SKIP
>>> client = Client(LocalCluster(n_workers=2, threads_per_worker=1))  # doctest: +SKIP
>>> r = mms.dask.sweep(mms.Scenario.paper(), runs=1000, client=client)  # doctest: +SKIP

On a real cluster, the same call with ``Client("tcp://scheduler:8786")``, or a
``dask_jobqueue.SLURMCluster`` scaled to some jobs; every worker needs ``mms`` installed
(the same version). Scenarios pickle self-contained: the canonical JSON with the text of
any URDF file embedded.

The task graph is flat (one task per chunk, no dependencies between them), so the scheduler
overhead is a few milliseconds per task: keep chunks at hundreds of runs.
"""

from __future__ import annotations

import numbers
import time
import uuid
from collections.abc import Mapping, Sequence
from typing import Any

try:
    import distributed
except ImportError as error:  # pragma: no cover - exercised without dask installed
    raise ImportError(
        "mms.dask needs Dask's distributed scheduler, an optional dependency of mms: "
        "install it with `pip install 'mms[dask]'` (or `pip install 'dask[distributed]'`)"
    ) from error

from mms._mms import (
    GridResult,
    Scenario,
    SweepResult,
    _grid_cells,
    _merge_grid,
    merge_chunks,
    sweep_chunk,
)

__all__ = ["DEFAULT_CHUNK", "grid", "sweep"]

DEFAULT_CHUNK = 250
"""Runs per task: enough work (seconds for the paper's scenario) that the scheduler's
overhead per task is lost in it, few enough that a cluster has tasks to share."""


def _run_chunk(scenario: Scenario, start: int, stop: int, seed: int, threads: int) -> bytes:
    """One task: runs ``[start, stop)`` of ``seed`` on a worker."""
    return sweep_chunk(scenario, start, stop, seed=seed, threads=threads)


def _integer(name: str, value: int, least: int) -> int:
    """``value`` if it is an integer (not a bool) >= ``least``: checked here, before anything
    is submitted, so that a bad value is not a task that fails on a worker."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < least:
        raise ValueError(f"{name}: must be an integer >= {least}, got {value!r}")
    return int(value)


def _positive(name: str, value: int) -> int:
    return _integer(name, value, 1)


class _Sweep:
    """One sweep to run as tasks: its scenario, run count, seed and chunks."""

    def __init__(self, scenario: Scenario, runs: int | None, seed: int | None, chunk: int):
        self.scenario = scenario
        self.runs = _positive("runs", scenario.runs if runs is None else runs)
        self.seed = scenario.seed if seed is None else _integer("seed", seed, 0)
        step = _positive("chunk", chunk)
        self.ranges = [(a, min(a + step, self.runs)) for a in range(0, self.runs, step)]

    def submit(self, client: distributed.Client, threads: int, label: str) -> list[Any]:
        return [
            client.submit(
                _run_chunk,
                self.scenario,
                start,
                stop,
                self.seed,
                threads,
                key=f"mms-{label}-{start}-{stop}",
                pure=False,
            )
            for start, stop in self.ranges
        ]

    def merge(self, chunks: Sequence[bytes], wall_seconds: float, threads: int) -> SweepResult:
        return merge_chunks(self.scenario, chunks, wall_seconds, threads)


def _client(client: distributed.Client | None) -> distributed.Client:
    """``client``, or the current one (``distributed.get_client()``: the most recently made
    Client, or the worker's own inside a task)."""
    if client is not None:
        return client
    try:
        return distributed.get_client()
    except ValueError as error:
        raise ValueError(
            "no Dask client: pass client=distributed.Client(...) or create one first"
        ) from error


def _slots(client: distributed.Client, threads: int) -> int:
    """Threads the cluster runs the sweep on: its worker threads times ``threads`` per task."""
    return max(1, sum(client.nthreads().values())) * threads


def sweep(
    scenario: Scenario,
    runs: int | None = None,
    seed: int | None = None,
    *,
    client: distributed.Client | None = None,
    chunk: int = DEFAULT_CHUNK,
    threads: int = 1,
) -> SweepResult:
    """The sweep :func:`mms.sweep` runs, as tasks of ``chunk`` runs on ``client``'s cluster
    (default: the current client), each on ``threads`` threads of its worker. ``runs`` and
    ``seed`` default to the scenario's ``sweep`` block. The result is :func:`mms.sweep`'s
    but for ``summary["timing"]`` (the wall time from submitting to merging, and the
    cluster's threads)."""
    client = _client(client)
    threads = _positive("threads", threads)
    job = _Sweep(scenario, runs, seed, chunk)
    start = time.perf_counter()
    futures = job.submit(client, threads, f"sweep-{uuid.uuid4().hex[:12]}")
    chunks = client.gather(futures)
    return job.merge(chunks, time.perf_counter() - start, _slots(client, threads))


def grid(
    scenario: Scenario,
    axes: Mapping[str, Sequence[Any] | str],
    runs: int | None = None,
    seed: int | None = None,
    *,
    client: distributed.Client | None = None,
    chunk: int = DEFAULT_CHUNK,
    threads: int = 1,
) -> GridResult:
    """:func:`mms.grid` on ``client``'s cluster (default: the current client): the same
    ``axes`` (dotted paths to a sequence of values, or to a ``"start:stop:count"`` /
    ``"v1,v2"`` string as ``mms-cli sweep --grid`` reads it) and the same
    :class:`mms.GridResult`, every cell's chunks tasks of one flat graph. Every cell is
    validated, and the grid's size checked, before anything is submitted. Each cell's
    result is the local one's but for its ``timing``, which holds the whole grid's wall time
    (the cells run side by side) on the cluster's threads."""
    client = _client(client)
    threads = _positive("threads", threads)
    cells = _grid_cells(scenario, axes)
    jobs = [_Sweep(cell_scenario, runs, seed, chunk) for _, cell_scenario in cells]
    label = f"grid-{uuid.uuid4().hex[:12]}"
    start = time.perf_counter()
    futures = [job.submit(client, threads, f"{label}-{i}") for i, job in enumerate(jobs)]
    gathered = client.gather(futures)
    wall = time.perf_counter() - start
    return _merge_grid(scenario, axes, gathered, wall, _slots(client, threads))
