#!/usr/bin/env python3
"""The kernels' speed against another build, side by side: ns per agent-step of
`mms-cli sweep` on one thread in 8 lanes for the paper's explicit and implicit-local sweeps,
the 3-link planar team and the UR5 team, for this build and `--baseline` (for example the
release binary in ../shared/baseline), interleaved, best of `--repeats` rounds. Prints one
line per scenario with both figures and their ratio (this build / baseline: below 1 is
faster), and checks that both builds give the same summary, minus timing.

    python3 scripts/bench_kernels.py --baseline /tmp/mms-cli-0b48269 [--mms target/release/mms-cli]
"""

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
# (scenario, runs): enough runs for a few seconds of one thread each.
CASES = [
    ("scenarios/paper.json", 96),
    ("scenarios/paper-implicit.json", 48),
    ("scenarios/planar3.json", 48),
    ("scenarios/ur5-team.json", 16),
]


def sweep(binary, scenario, runs, out):
    """One sweep on one thread in 8 lanes: (ns per agent-step, summary without timing)."""
    cmd = [binary, "sweep", str(ROOT / scenario), "-q", "--runs", str(runs), "--threads",
           "1", "--lanes", "8", "--out", str(out)]
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    summary = json.loads(Path(out).read_text())
    timing = summary.pop("timing")
    return timing["ns_per_agent_step"], summary


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--mms", default=str(ROOT / "target/release/mms-cli"))
    ap.add_argument("--baseline", required=True, help="the other build's mms-cli")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--only", help="run only the scenarios whose path contains this")
    args = ap.parse_args()
    builds = [("baseline", args.baseline), ("mms", args.mms)]
    same = True
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "sweep.json"
        print(f"ns per agent-step, one thread, 8 lanes, best of {args.repeats} interleaved rounds")
        print(f"  {'scenario':<32} {'baseline':>10} {'this build':>11} {'ratio':>7}")
        for scenario, runs in CASES:
            if args.only and args.only not in scenario:
                continue
            best = {name: float("inf") for name, _ in builds}
            summaries = {}
            for _ in range(args.repeats):
                for name, binary in builds:
                    ns, summary = sweep(binary, scenario, runs, out)
                    best[name] = min(best[name], ns)
                    summaries[name] = summary
            ratio = best["mms"] / best["baseline"]
            identical = summaries["mms"] == summaries["baseline"]
            same &= identical
            flag = "" if identical else "  (summaries differ)"
            print(f"  {scenario:<32} {best['baseline']:>10.1f} {best['mms']:>11.1f} "
                  f"{ratio:>7.3f}{flag}")
    if not same:
        sys.exit("the builds' summaries differ (minus timing)")


if __name__ == "__main__":
    main()
