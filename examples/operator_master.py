"""A person at the master: the slaves of ``scenarios/master-slave.json`` follow a master arm
that an operator's hand pushes for a while, through ``Simulation.step(leader_torque=...)``.

The master tracks the paper's circle with its own computed-torque servo. From t = 20 s to
t = 22 s, the team long settled in its second formation, the operator adds a push to the servo's torque, one period at a time (the torque
given for a period is held over it, as a hand's would be): ``leader_torque = τ0 + push``,
with τ0 the servo's torque at t_k (``Simulation.leader["torque"]``). Then the hand lets go,
and the servo brings the master back to the circle.

The slaves never see the circle: the pinned agents hear the master's (q0, q̇0, a0), the
rest hear their neighbours. The script prints, every second, how far the master is
off the circle, the team's tracking error against the master, and the estimator error, and
checks that

- the push moved the master (by more than 0.5 rad off the circle);
- after the hand lets go, the master is back on the circle, and the estimators and the
  formation track the master again (every error below its settle tolerance at the end).

Run: ``python examples/operator_master.py [--scenario FILE] [--push N·m]``; exit status 0
when every check passes.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

import mms

REPO = Path(__file__).resolve().parents[1]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default=str(REPO / "scenarios" / "master-slave.json"))
    parser.add_argument("--push", type=float, default=40.0, help="peak push on joint 1 (N·m)")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--run", type=int, default=0)
    args = parser.parse_args()

    scenario = mms.Scenario.from_file(args.scenario, ["simulation.duration=30"])
    sim = mms.Simulation(scenario, seed=args.seed, run=args.run)
    radius, omega = 30.0, 0.05 * math.pi
    dt = scenario.dt
    tolerances = scenario.tolerances
    largest_offset = 0.0
    print("    t   master off circle   tracking   estimator")
    while sim.t < 30.0 - 1e-9:
        t = sim.t
        leader = sim.leader
        if 20.0 <= t < 22.0:
            push = np.array([args.push * math.sin(math.pi * (t - 20.0) / 2.0), 0.0])
            errors = sim.step(leader_torque=leader["torque"] + push)
        else:
            errors = sim.step()
        circle = radius * np.array([math.cos(omega * sim.t), math.sin(omega * sim.t)])
        offset = float(np.linalg.norm(sim.leader["position"] - circle))
        largest_offset = max(largest_offset, offset)
        k = round(sim.t / dt)
        if k % 100 == 0:
            print(
                f"{sim.t:5.1f}   {offset:17.4f}   {errors['tracking']:8.4f}"
                f"   {errors['estimator']:9.4f}"
            )

    failures = []
    if largest_offset < 0.5:
        failures.append(f"the push moved the master only {largest_offset:.3f} rad off the circle")
    if offset > 1e-3:
        failures.append(f"the master ends {offset:.2e} rad off the circle")
    for name, value in errors.items():
        if value > tolerances[name]:
            failures.append(f"{name} error {value:.3e} above its tolerance {tolerances[name]}")
    for f in failures:
        print("FAILED:", f, file=sys.stderr)
    if not failures:
        print(
            f"the push took the master up to {largest_offset:.2f} rad off the circle; after it the "
            "master is back on it and every error is below its tolerance"
        )
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
