#!/usr/bin/env python3
"""The robustness study of the README: how the ultimate bounds of the formation and tracking
errors of the paper's law grow with communication delay, model mismatch and measurement
noise. Each cell is a `mms-cli sweep` of `scenarios/paper-implicit.json` with one
`--set imperfections...` value; the figure is the median across the runs (and the worst run)
of the maximum error over the last second of the last dwell interval [35, 50).

    python3 scripts/robustness_table.py [--mms target/release/mms-cli] [--runs 100]
"""

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

STUDIES = [
    ("delay (periods)", "imperfections.delay", [0, 1, 2, 3, 4, 5]),
    ("mismatch r", "imperfections.plant", [0.0, 0.05, 0.1, 0.2, 0.3]),
    ("noise σ_q (rad), σ_v = 10 σ_q", "imperfections.noise", [0.0, 1e-4, 1e-3, 1e-2]),
]


def override(key: str, value) -> str:
    if key == "imperfections.plant":
        return f'{key}={{"mismatch": {{"relative": {value}}}}}'
    if key == "imperfections.noise":
        return f'{key}={{"q": {value}, "qd": {10 * value}}}'
    return f"{key}={value}"


def cell(summary: dict, metric: str) -> str:
    ub = summary["intervals"][-1]["metrics"][metric]["ultimate"]["max"]
    if ub["median"] is None:
        return "diverged"
    return f"{ub['median']:.2e} ({ub['max']:.2e})"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mms", default=str(ROOT / "target/release/mms-cli"))
    ap.add_argument("--runs", type=int, default=100)
    args = ap.parse_args()
    scenario = ROOT / "scenarios/paper-implicit.json"
    print(f"`paper-implicit.json`, {args.runs} runs of seed 1; max over the last 1 s of [35, 50):"
          " median across runs (worst run)\n")
    with tempfile.TemporaryDirectory() as tmp:
        for title, key, values in STUDIES:
            print(f"| {title} | formation e_F (rad) | tracking e_Q (rad) | diverged |")
            print("|---|---|---|---|")
            for v in values:
                out = Path(tmp) / "sweep.json"
                subprocess.run(
                    [args.mms, "sweep", str(scenario), "--runs", str(args.runs), "--quiet",
                     "--set", override(key, v), "--out", str(out)],
                    check=True, stderr=subprocess.DEVNULL)
                s = json.loads(out.read_text())
                print(f"| {v} | {cell(s, 'formation')} | {cell(s, 'tracking')} | "
                      f"{len(s['diverged'])}/{s['runs']} |", flush=True)
            print()
    return 0


if __name__ == "__main__":
    sys.exit(main())
