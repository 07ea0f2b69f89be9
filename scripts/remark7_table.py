#!/usr/bin/env python3
"""The controller comparison of the README (the paper's Remark 7 in numbers): the paper's
law at α1 ∈ {0.2, 0.5, 0.8, 1.0} (α2 = 2α1/(α1 + 1); α1 = 1 is its asymptotic, exponential
counterpart), settle time against effort, on the paper's team (`paper-implicit.json`) and
under a 20 % model mismatch (`robust-mismatch.json`). Each row is a cell of one
`mms-cli sweep --grid controller.alpha1=...` over the same seeds: per dwell interval 0
[0, 15), the median tracking settle time over every run with its bootstrap 95 % interval
(`unsettled`: half the runs did not settle), the median across the runs of the team's peak
|τ| and RMS ‖τ‖, and the median tracking ultimate bound of the last interval [35, 50).

    python3 scripts/remark7_table.py [--mms target/release/mms-cli] [--runs 100]
"""

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
ALPHAS = ["0.2", "0.5", "0.8", "1.0"]
SCENARIOS = [("ideal plant", "paper-implicit.json"), ("20 % model mismatch", "robust-mismatch.json")]


def settle(stats: dict) -> str:
    def t(x):
        return "unsettled" if x is None else f"{x:.2f}"
    low, high = stats["median_ci"]
    return f"{t(stats['median'])} [{t(low)}, {t(high)}] ({stats['settled']} settled)"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mms", default=str(ROOT / "target/release/mms-cli"))
    ap.add_argument("--runs", type=int, default=100)
    args = ap.parse_args()
    print(f"{args.runs} runs of seed 1 per cell; settle times in s in [0, 15), effort in N·m in"
          " [0, 15), ultimate bound in rad over the last 1 s of [35, 50)\n")
    print("| plant | α1 | tracking settle time: median [95 % CI] | peak \\|τ\\| | RMS ‖τ‖ "
          "| tracking UB |")
    print("|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        for title, scenario in SCENARIOS:
            out = Path(tmp) / "grid.json"
            subprocess.run(
                [args.mms, "sweep", str(ROOT / "scenarios" / scenario), "--runs", str(args.runs),
                 "--seed", "1", "--quiet", "--grid", f"controller.alpha1={','.join(ALPHAS)}",
                 "--out", str(out)],
                check=True, stderr=subprocess.DEVNULL)
            grid = json.loads(out.read_text())
            for alpha, cell in zip(ALPHAS, grid["cells"]):
                s = cell["summary"]
                first, last = s["intervals"][0], s["intervals"][-1]
                effort = first["effort"]
                ub = last["metrics"]["tracking"]["ultimate"]["max"]["median"]

                def num(x, spec):
                    return "diverged" if x is None else format(x, spec)
                print(f"| {title if alpha == ALPHAS[0] else ''} | {alpha} "
                      f"| {settle(first['metrics']['tracking'])} "
                      f"| {num(effort['peak']['median'], '.0f')} "
                      f"| {num(effort['rms']['median'], '.1f')} | {num(ub, '.2e')} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
