#!/usr/bin/env python3
"""Sweep throughput by lane width, side by side: ns per agent-step per thread and runs per
second of `mms-cli sweep` for lanes 1, 4 and 8 on one and two threads, for the paper's
explicit and implicit-local sweeps, optionally against another build (`--baseline`, e.g.
the first release's binary) in the same run. Each figure is the median of `--repeats`
interleaved runs (the machines are noisy: compare ratios within one table).

    python3 scripts/bench_lanes.py --mms target/release/mms-cli [--baseline OLD] [--runs 160]

The figures are the sweep's own timing line (`timing.ns_per_agent_step`, `runs_per_second`
of `--out`); every summary is also checked to be identical, minus timing, across widths,
thread counts and builds.
"""

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SCENARIOS = ["scenarios/paper.json", "scenarios/paper-implicit.json"]


def sweep(binary, scenario, runs, threads, lanes, out):
    """One sweep; returns (timing dict, summary without timing)."""
    cmd = [binary, "sweep", str(ROOT / scenario), "-q", "--runs", str(runs),
           "--threads", str(threads), "--out", str(out)]
    if lanes is not None:
        cmd += ["--lanes", str(lanes)]
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    summary = json.loads(Path(out).read_text())
    timing = summary.pop("timing")
    return timing, summary


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--mms", default=str(ROOT / "target/release/mms-cli"))
    ap.add_argument("--baseline", help="another mms-cli to run side by side (lanes ignored "
                    "if it has no --lanes: give --baseline-lanes no)")
    ap.add_argument("--baseline-lanes", choices=["yes", "no"], default="no",
                    help="whether the baseline takes --lanes (the first release does not)")
    ap.add_argument("--runs", type=int, default=160)
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()

    builds = [("mms", args.mms, [1, 4, 8])]
    if args.baseline:
        widths = [1, 4, 8] if args.baseline_lanes == "yes" else [None]
        builds.insert(0, ("baseline", args.baseline, widths))
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "sweep.json"
        for scenario in SCENARIOS:
            reference = None
            rows = {}
            for _ in range(args.repeats):
                for name, binary, widths in builds:
                    for threads in (1, 2):
                        for lanes in widths:
                            timing, summary = sweep(binary, scenario, args.runs, threads,
                                                    lanes, out)
                            if reference is None:
                                reference = summary
                            elif summary != reference:
                                sys.exit(f"{scenario}: {name} lanes {lanes} threads "
                                         f"{threads} gives another summary")
                            rows.setdefault((name, lanes, threads), []).append(timing)
            print(f"\n{scenario}, {args.runs} runs (median of {args.repeats}):")
            print(f"  {'build':<9} {'lanes':>5} {'threads':>7} {'ns/agent-step':>14} "
                  f"{'ns/agent-step/thread':>21} {'runs/s':>8}  isa")
            for (name, lanes, threads), ts in rows.items():
                ns = statistics.median(t["ns_per_agent_step"] for t in ts)
                rps = statistics.median(t["runs_per_second"] for t in ts)
                isa = ts[0].get("isa", "-")
                print(f"  {name:<9} {lanes or '-':>5} {threads:>7} {ns:>14.1f} "
                      f"{ns * threads:>21.1f} {rps:>8.1f}  {isa}")
            print("  summaries identical across builds, widths and thread counts")


if __name__ == "__main__":
    main()
