"""Benchmark of `mms.Batch` (not collected by pytest): the cost of `Batch.step()` per
run-step from Python for R = 1, 64 and 1024 runs, side by side with a loop of R
`mms.Simulation.step()` calls doing the same work.

    python tests/python/bench_batch.py [--scenario PATH] [--periods N] [--repeat N]
                                       [--runs 1,64,1024]

Figures, per R: ns per run-step (one period of one run) and per agent-step (one period of
one agent) of `Batch.step()` called once a period, of `Batch.step(torque=...)` (a Python
controller's torques every period) and of `Batch.step(n)` for all periods in one call, and
of R `Simulation.step()` calls a period. Best of `--repeat`. Build the extension with
`--release` (`maturin develop --release`) for meaningful numbers.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

import mms

REPO = Path(__file__).resolve().parents[2]


def best_of(repeat: int, setup, fn) -> float:
    """The smallest wall time (s) of `fn(setup())` over `repeat` tries (setup untimed)."""
    best = float("inf")
    for _ in range(repeat):
        state = setup()
        start = time.perf_counter()
        fn(state)
        best = min(best, time.perf_counter() - start)
    return best


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--scenario", type=Path, default=REPO / "scenarios" / "paper.json")
    p.add_argument("--periods", type=int, default=50, help="periods stepped per try")
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--runs", default="1,64,1024", help="comma-separated R values")
    args = p.parse_args()

    sc = mms.Scenario.from_file(args.scenario)
    periods = args.periods
    print(f"{sc.name}: n = {sc.n} agents, m = {sc.m}; {periods} periods per try, best of {args.repeat}")
    header = (
        f"{'R':>5}  {'Batch.step()':>14}  {'step(torque=)':>14}  {'step(n)':>14}"
        f"  {'R x Simulation.step()':>22}  {'speed-up':>8}"
    )
    print("ns per run-step (ns per agent-step)")
    print(header)
    for R in (int(x) for x in args.runs.split(",")):
        batch = lambda: mms.Batch(sc, seed=1, runs=range(R))  # noqa: E731

        def per_period(b: mms.Batch) -> None:
            for _ in range(periods):
                b.step()

        tau = np.zeros((R, sc.n, sc.m))

        def with_torque(b: mms.Batch) -> None:
            for _ in range(periods):
                b.step(torque=tau)

        def all_at_once(b: mms.Batch) -> None:
            b.step(periods)

        def sims() -> list[mms.Simulation]:
            return [mms.Simulation(sc, seed=1, run=r) for r in range(R)]

        def loop(ss: list[mms.Simulation]) -> None:
            for _ in range(periods):
                for s in ss:
                    s.step()

        run_steps = R * periods
        figures = [
            best_of(args.repeat, batch, per_period),
            best_of(args.repeat, batch, with_torque),
            best_of(args.repeat, batch, all_at_once),
            best_of(args.repeat, sims, loop),
        ]
        cells = [f"{t / run_steps * 1e9:8.0f} ({t / run_steps / sc.n * 1e9:4.0f})" for t in figures]
        print(
            f"{R:>5}  {cells[0]:>14}  {cells[1]:>14}  {cells[2]:>14}  {cells[3]:>22}"
            f"  {figures[3] / figures[0]:7.1f}x"
        )


if __name__ == "__main__":
    main()
