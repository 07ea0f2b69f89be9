#!/usr/bin/env python3
"""Sweep cost per agent-step on rings of n agents, whole process, one thread.

Writes a ring scenario per n (generators: a ring, agent 0 pinned, a polygon formation of
radius 1; the paper's law with implicit-local at 10 ms, a 2 s horizon) into a temporary
folder, runs
`mms-cli sweep --threads 1` on it with each binary given, and prints ns per agent-step
(process wall time / (runs x periods x n)) side by side, so that two builds compare in one
run on the same machine.

    python3 scripts/bench_rings.py --mms target/release/mms-cli [--mms other/mms-cli]
        [--sizes 6,100,1000,10000] [--agent-steps 2e7]
"""

import argparse
import json
import math
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def ring_scenario(n: int, duration: float) -> dict:
    # The ring, its pinning and the polygon are generators, expanded by the loader.
    return {
        "name": f"ring-{n}",
        "agents": {
            "count": n,
            "model": {"type": "planar2", "m1": 1.0, "m2": 1.0, "l1": 1.0, "l2": 1.0,
                      "lc1": 0.5, "lc2": 0.5, "i1": 1 / 12, "i2": 1 / 12, "g": 9.81},
        },
        "graph": {"ring": {}, "pinning": {"first": 1}},
        "leader": {"type": "circle", "radius": 30.0, "omega": 0.05 * math.pi},
        "formations": [{"polygon": {"radius": 1.0}}],
        "controller": {"alpha1": 0.2, "beta": 4.0,
                       "phi": {"type": "linear", "gain": 100.0},
                       "psi": {"type": "linear", "gain": 100.0}},
        "simulation": {"dt": 0.01, "duration": duration, "integrator": "rk4",
                       "discretization": "implicit-local"},
        "initial": {"q": {"uniform": [-6, 6]}, "qd": {"uniform": [-6, 6]},
                    "a": {"uniform": [-6, 6]}},
        "settle": {"formation": 0.05, "centroid": 0.05, "velocity": 0.05,
                   "estimator": 0.05, "tracking": 0.05},
        "sweep": {"runs": 1, "seed": 1},
    }


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mms", action="append", required=True, help="an mms-cli binary (repeatable)")
    ap.add_argument("--sizes", default="6,100,1000,10000")
    ap.add_argument("--duration", type=float, default=2.0)
    ap.add_argument("--agent-steps", type=float, default=2e7,
                    help="agent-steps per measurement (runs = this / (n x periods), at least 1)")
    ap.add_argument("--timeout", type=float, default=300.0, help="seconds per measurement")
    args = ap.parse_args()
    sizes = [int(s) for s in args.sizes.split(",")]
    periods = round(args.duration / 0.01)
    header = f"{'n':>7} {'runs':>6}" + "".join(f" {Path(b).parent.name + '/' + Path(b).name:>28}" for b in args.mms)
    print("ns per agent-step (whole process, --threads 1)")
    print(header)
    with tempfile.TemporaryDirectory() as tmp:
        for n in sizes:
            path = Path(tmp) / f"ring-{n}.json"
            path.write_text(json.dumps(ring_scenario(n, args.duration)))
            runs = max(1, int(args.agent_steps / (n * periods)))
            cells = []
            for binary in args.mms:
                cmd = [binary, "sweep", str(path), "--threads", "1", "--runs", str(runs), "-q"]
                start = time.perf_counter()
                try:
                    subprocess.run(cmd, check=True, timeout=args.timeout,
                                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
                except subprocess.TimeoutExpired:
                    cells.append(f"> {args.timeout:.0f} s")
                    continue
                wall = time.perf_counter() - start
                cells.append(f"{wall * 1e9 / (runs * periods * n):.0f} ({wall:.1f} s)")
            print(f"{n:>7} {runs:>6}" + "".join(f" {c:>28}" for c in cells), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
