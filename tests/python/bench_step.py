"""Benchmark of the Python binding (not collected by pytest): the cost of one `step()` call
from Python, and of `run()` over the paper's horizon against the CLI's single run.

    python tests/python/bench_step.py [--cli PATH] [--repeat N]

Figures: µs per `step()` call (built-in law; with `torque=`; with `torque=` and
`estimate=`), and of reading the state (`sim.q`); ms per `run()` of the paper (5000 periods
of 6 agents, recording every period and every 100th) and per `mms-cli simulate` of the same
run (the CLI's own wall figure, which excludes process start-up and output, and the whole
process). Build the extension with `--release` for meaningful numbers.
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import mms

REPO = Path(__file__).resolve().parents[2]


def best_of(repeat: int, fn) -> float:
    """The smallest wall time of `repeat` calls of `fn` (s)."""
    best = float("inf")
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - start)
    return best


def per_call_us(scenario: mms.Scenario, calls: int, repeat: int, **kwargs) -> float:
    """µs per `step(**kwargs)` call over `calls` calls from t = 0, best of `repeat`."""
    best = float("inf")
    for _ in range(repeat):
        sim = mms.Simulation(scenario)
        step = sim.step
        start = time.perf_counter()
        for _ in range(calls):
            step(**kwargs)
        best = min(best, time.perf_counter() - start)
    return best / calls * 1e6


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    default_cli = os.environ.get("MMS_CLI", str(REPO / "target" / "release" / "mms-cli"))
    parser.add_argument("--cli", default=default_cli, help=f"mms-cli binary ({default_cli})")
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()

    paper = mms.Scenario.paper()
    n, periods = paper.n, paper.periods
    print(f"mms {mms.__version__}, Python {sys.version.split()[0]}, NumPy {np.__version__}")
    print(f"scenario paper: n = {n}, {periods} periods, {paper.to_dict()['simulation']['discretization']}")

    calls = periods
    builtin = per_call_us(paper, calls, args.repeat)
    nan = np.full((n, 2), np.nan)
    torque = nan.copy()
    torque[0] = 0.0  # agent 0 limp, the others under the built-in law
    own = per_call_us(paper, calls, args.repeat, torque=torque)
    mixed = per_call_us(paper, calls, args.repeat, torque=torque, estimate=nan)

    def many():
        mms.Simulation(paper).step(calls)

    step_many = best_of(args.repeat, many) / calls * 1e6
    sim = mms.Simulation(paper)
    read = best_of(args.repeat, lambda: [sim.q for _ in range(calls)]) / calls * 1e6
    print(f"step()                        {builtin:8.2f} µs per call")
    print(f"step(torque=...)              {own:8.2f} µs per call")
    print(f"step(torque=..., estimate=...) {mixed:7.2f} µs per call")
    print(f"step({calls}): loop in Rust    {step_many:8.2f} µs per period")
    print(f"sim.q                         {read:8.2f} µs per read")

    def run_every(every: int):
        return lambda: mms.Simulation(paper, seed=1, run=0).run(every=every)

    run1 = best_of(args.repeat, run_every(1)) * 1e3
    run100 = best_of(args.repeat, run_every(100)) * 1e3
    print(f"run() of the paper, every=1    {run1:8.2f} ms  ({run1 * 1e6 / (periods * n):.0f} ns per agent-period)")
    print(f"run() of the paper, every=100  {run100:8.2f} ms")

    cli = Path(args.cli)
    if not cli.is_file():
        print(f"mms-cli not found at {cli}: no CLI figures (build with cargo build --release -p mms-cli)")
        return 0
    with tempfile.TemporaryDirectory() as tmp:
        scenario = Path(tmp) / "paper.json"
        scenario.write_text(paper.to_json())
        walls, totals = [], []
        for _ in range(args.repeat):
            start = time.perf_counter()
            out = subprocess.run(
                [str(cli), "simulate", str(scenario), "--seed", "1", "--run", "0"],
                capture_output=True, text=True, check=True,
            ).stdout
            totals.append(time.perf_counter() - start)
            m = re.search(r"\(([0-9.]+) s wall\)", out)
            if m:
                walls.append(float(m.group(1)))
    if walls:
        print(f"mms-cli simulate (its wall)    {min(walls) * 1e3:8.2f} ms  (printed to 1 ms)")
    print(f"mms-cli simulate (process)     {min(totals) * 1e3:8.2f} ms  ({cli})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
