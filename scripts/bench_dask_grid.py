#!/usr/bin/env python3
"""The overhead of mms.dask: a grid of sweeps of scenarios/paper.json (3 β × 3 dt cells of
RUNS runs each) run locally (`Scenario.with_overrides` and `mms.sweep`, THREADS threads)
and through `mms.dask.grid` on a `distributed.LocalCluster` of WORKERS single-threaded
worker processes. Prints both wall times, the overhead (dask / local − 1) and checks that
every cell's summary is the local one, byte for byte but for the timing. Also prints the
CPU seconds each way (this process's for the local grid; the worker processes', the
scheduler's and the client's for Dask): on a machine other jobs share, wall times follow the
load, CPU seconds much less.

    .venv/bin/python scripts/bench_dask_grid.py --runs 1000
"""

from __future__ import annotations

import argparse
import json
import resource
import time
from pathlib import Path

import distributed

import mms
import mms.dask

ROOT = Path(__file__).resolve().parents[1]


def without_timing(result: mms.SweepResult) -> str:
    summary = dict(result.summary)
    summary.pop("timing")
    return json.dumps(summary, sort_keys=True)


def cpu_seconds() -> float:
    """User + system CPU time of this process (all its threads) so far."""
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--runs", type=int, default=1000, help="runs per cell (1000)")
    parser.add_argument("--workers", type=int, default=2, help="worker processes (2)")
    parser.add_argument("--threads", type=int, default=2, help="threads of the local sweeps (2)")
    parser.add_argument("--chunk", type=int, default=mms.dask.DEFAULT_CHUNK, help="runs per task")
    parser.add_argument("--beta", default="2,4,8", help="controller.beta values")
    parser.add_argument("--dt", default="0.01,0.02,0.005", help="simulation.dt values")
    parser.add_argument("--duration", type=float, help="simulation.duration (default: the paper's 50 s)")
    args = parser.parse_args()

    scenario = mms.Scenario.from_file(ROOT / "scenarios" / "paper.json")
    if args.duration is not None:
        scenario = scenario.with_overrides([f"simulation.duration={args.duration}"])
    axes = {
        "controller.beta": [float(b) for b in args.beta.split(",")],
        "simulation.dt": [float(d) for d in args.dt.split(",")],
    }
    cells = len(axes["controller.beta"]) * len(axes["simulation.dt"])
    print(f"{cells} cells x {args.runs} runs of {scenario.name}, {scenario.duration} s horizon")

    with distributed.LocalCluster(
        n_workers=args.workers, threads_per_worker=1, processes=True, dashboard_address=":0"
    ) as cluster, distributed.Client(cluster) as client:
        client.wait_for_workers(args.workers)
        workers_before = client.run(cpu_seconds)
        here_before = cpu_seconds()  # the client and the LocalCluster's scheduler
        start = time.perf_counter()
        grid = mms.dask.grid(scenario, axes, runs=args.runs, client=client, chunk=args.chunk)
        dask_wall = time.perf_counter() - start
        here = cpu_seconds() - here_before
        workers = sum(client.run(cpu_seconds).values()) - sum(workers_before.values())
        dask_cpu = here + workers

    cpu_before = cpu_seconds()
    start = time.perf_counter()
    local = [
        mms.sweep(scenario.with_overrides(c["overrides"]), runs=args.runs, threads=args.threads)
        for c in grid["cells"]
    ]
    local_wall = time.perf_counter() - start
    local_cpu = cpu_seconds() - cpu_before

    same = all(without_timing(c["result"]) == without_timing(r) for c, r in zip(grid["cells"], local))
    print(f"local ({args.threads} threads, mms.sweep per cell): {local_wall:8.2f} s wall, {local_cpu:8.2f} s CPU")
    print(
        f"dask  ({args.workers} workers x 1 thread, chunk {args.chunk}): {dask_wall:8.2f} s wall, "
        f"{dask_cpu:8.2f} s CPU ({workers:.2f} workers, {here:.2f} scheduler and client)"
    )
    print(
        f"overhead: wall {100 * (dask_wall / local_wall - 1):+.1f} %, "
        f"CPU {100 * (dask_cpu / local_cpu - 1):+.1f} %"
    )
    print(f"every cell's summary identical to the local sweep's (minus timing): {same}")
    if not same:
        raise SystemExit(1)


if __name__ == "__main__":
    main()
