"""Benchmark of `mms.sweep(controller=...)` (not collected by pytest): what a law written in
Python costs per run-step (one period of one run), side by side with the built-in sweep of
the same runs.

    python tests/python/bench_controller.py [--scenario PATH] [--runs N] [--threads N]
                                            [--repeat N]

Rows: the built-in sweep; a controller that returns the built-in torques (`lambda s: s.tau`:
the cost of the mechanism, a call and the state's arrays each period); the PD consensus
baseline of examples/consensus_baseline.py (NumPy work and the agents' models as well). Best
of `--repeat`. Build the extension with `--release` (`maturin develop --release`) for
meaningful numbers.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import mms

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "examples"))

from consensus_baseline import baseline  # noqa: E402


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--scenario", default=str(REPO / "scenarios" / "paper-implicit.json"))
    p.add_argument("--runs", type=int, default=1000)
    p.add_argument("--threads", type=int, default=None)
    p.add_argument("--repeat", type=int, default=3)
    args = p.parse_args()
    scenario = mms.Scenario.from_file(args.scenario)
    run_steps = args.runs * scenario.periods
    laws = {
        "built-in": None,
        "controller returning s.tau": lambda s: s.tau,
        "PD consensus baseline": baseline(25.0, 10.0, 30.0),
    }
    print(f"{scenario.name}: {args.runs} runs x {scenario.periods} periods, {scenario.n} agents; "
          f"best of {args.repeat}")
    builtin = None
    for name, law in laws.items():
        best = float("inf")
        for _ in range(args.repeat):
            start = time.perf_counter()
            mms.sweep(scenario, runs=args.runs, threads=args.threads, controller=law)
            best = min(best, time.perf_counter() - start)
        ns = best / run_steps * 1e9
        builtin = builtin or ns
        print(f"  {name:<28} {best:7.2f} s  {ns:9.1f} ns per run-step  "
              f"{ns / scenario.n:8.1f} ns per agent-step  ({ns / builtin:5.1f}x the built-in)")


if __name__ == "__main__":
    main()
