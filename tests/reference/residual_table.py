#!/usr/bin/env python3
"""Measure the residual table of docs/model.md#discretisations with the NumPy reference model.

For one random initial state (each element of q, q̇, a uniform on [-6, 6]) the
paper scenario is run over [0, 50] s with each discretisation and period h;
printed is the max of e_F, e_V, e_A (docs/model.md#errors-and-settle-times) over the recorded instants in the
last second of each dwell interval: [14, 15), [34, 35), [49, 50], and then
their values at the last recorded instant of each interval (14.99, 34.99, 50
at 10 ms).  On the real plant the residual is a forced steady state set by the
leader's motion, so it hardly depends on the initial state.

Usage:  python tests/reference/residual_table.py [SCENARIO.json] [--seed N]
            [--dt 0.01 0.001] [--schemes explicit implicit-local]
(SCENARIO defaults to <repo>/scenarios/paper.json.)  The 1 ms runs take about
a minute each.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import reference_model as rm  # noqa: E402

WINDOWS = [(14.0, 15.0, False), (34.0, 35.0, False), (49.0, 50.0, True)]  # (lo, hi, closed)
KEYS = ("formation", "velocity", "estimator")


def residuals(spec: dict, initial: rm.State, dt: float, scheme: str):
    spec = rm.apply_set(spec, f"simulation.dt={dt!r}")
    spec = rm.apply_set(spec, f"simulation.discretization={scheme}")
    sc = rm.Scenario(spec)
    # window w covers the recorded instants k*h with k in [k_lo, k_hi)
    bounds = [(int(round(lo / dt)), int(round(hi / dt)) + (1 if closed else 0))
              for lo, hi, closed in WINDOWS]
    worst = [dict.fromkeys(KEYS, 0.0) for _ in WINDOWS]
    last = [dict.fromkeys(KEYS, 0.0) for _ in WINDOWS]

    def record(k, t, st):
        for w, (k_lo, k_hi) in enumerate(bounds):
            if k_lo <= k < k_hi:
                m = sc.metrics(t, st)
                for key in KEYS:
                    worst[w][key] = max(worst[w][key], m[key])
                if k == k_hi - 1:
                    last[w] = m

    sc.simulate(initial, int(round(50.0 / dt)), record)
    return worst, last


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("scenario", nargs="?", default=str(HERE.parents[1] / "scenarios" / "paper.json"))
    ap.add_argument("--seed", type=int, default=20160501)
    ap.add_argument("--dt", type=float, nargs="+", default=[0.01, 0.001])
    ap.add_argument("--schemes", nargs="+", default=list(rm.DISCRETIZATIONS))
    args = ap.parse_args(argv)
    spec = json.loads(Path(args.scenario).read_text())
    n, m = spec["agents"]["count"], 2
    rng = np.random.default_rng(args.seed)
    initial = rm.State(*(rng.uniform(-6.0, 6.0, (n, m)) for _ in range(3)))

    print(f"seed {args.seed}; each cell: intervals [14,15) / [34,35) / [49,50]")
    print("| h | scheme | measure | e_F | e_V | e_A |")
    print("|---|---|---|---|---|---|")
    for dt in args.dt:
        for scheme in args.schemes:
            t0 = time.time()
            worst, last = residuals(spec, initial, dt, scheme)
            for label, table in (("max last 1 s", worst), ("last instant", last)):
                cells = [" / ".join(f"{w[key]:.2e}" for w in table) for key in KEYS]
                print(f"| {dt * 1000:g} ms | {scheme} | {label} | " + " | ".join(cells) + " |")
            print(f"<!-- {dt * 1000:g} ms {scheme}: {time.time() - t0:.0f} s -->", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
