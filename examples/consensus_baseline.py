"""A baseline law swept next to the paper's on the same runs: linear PD consensus tracking
with a linear estimator of the leader's acceleration, through ``mms.sweep(controller=...)``.

The baseline is the paper's law with every finite-time term made linear, the textbook
asymptotic consensus tracker of the literature Remark 7 compares with:

    s_q,i = Σ_j w_ij (q_i − η_i − q_j + η_j) + p_i (q_i − η_i − x0)
    s_v,i = Σ_j w_ij (q̇_i − q̇_j) + p_i (q̇_i − v0)
    s_a,i = Σ_j w_ij (a_i − a_j) + p_i (a_i − a0)
    q̈_r,i = a_i − k_p s_q,i − k_d s_v,i          (the paper: φ(sig(s_q)^α1), ψ(sig(s_v)^α2))
    τ_i   = H_i(q_i) q̈_r,i + C_i(q_i, q̇_i) q̇_i + g_i(q_i)
    a_i⁺  = a_i − h γ s_a,i                       (the paper: a_i − h β sgn(s_a,i))

Each agent uses only what the paper's agent may: its own state and model, its neighbours'
(q_j, q̇_j, a_j, η_j) with the weights w_ij, and the leader's (x0, v0, a0) if it is pinned.
The law is written once for a whole pack of runs: every array is (R, n, m).

It prints, per dwell interval, how many runs settled and the median settle time of the
formation and tracking errors, and the team's peak |τ| and RMS ‖τ‖ (medians over runs), for
both laws on the same seeds. Every run of a built-in sweep has a twin here with the same
initial state.

Run: ``python examples/consensus_baseline.py [--scenario FILE] [--runs N] [--kp K] [--kd K]
[--gamma G]``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

import mms

REPO = Path(__file__).resolve().parents[1]


def consensus(s: mms.LawState) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(s_q, s_v, s_a) of every agent of every run, each (R, n, m)."""
    w, p = s.weights, s.pinning
    degree = w.sum(axis=1)[:, None]
    pinned = p[:, None]
    leader = s.leader

    def disagreement(x: np.ndarray, x0: np.ndarray) -> np.ndarray:
        # Σ_j w_ij (x_i − x_j) + p_i (x_i − x0), for every run at once.
        return degree * x - np.einsum("ij,rjm->rim", w, x) + pinned * (x - x0)

    e = s.q - s.formation
    return (
        disagreement(e, leader["position"]),
        disagreement(s.qd, leader["velocity"]),
        disagreement(s.a, leader["acceleration"]),
    )


def baseline(kp: float, kd: float, gamma: float):
    """The linear PD consensus law with a linear estimator, as a ``controller``."""

    def law(s: mms.LawState) -> tuple[np.ndarray, np.ndarray]:
        s_q, s_v, s_a = consensus(s)
        qdd_r = s.a - kp * s_q - kd * s_v
        tau = np.einsum("rijk,rik->rij", s.mass(), qdd_r) + s.bias()
        return tau, s.a - s.dt * gamma * s_a

    return law


def rows(name: str, result: mms.SweepResult) -> list[str]:
    out = []
    summary = result.summary
    for k, interval in enumerate(summary["intervals"]):
        metrics = interval["metrics"]
        cells = []
        for metric in ("formation", "tracking"):
            m = metrics[metric]
            median = m["median"]
            cells.append(f"{m['settled']:>4}/{summary['runs']:<4} {median if median is not None else 'unsettled':>9}")
        effort = interval["effort"]
        cells.append(f"{effort['peak']['median']:10.1f} {effort['rms']['median']:8.1f}")
        out.append(f"{name:<10} [{interval['start']:g}, {interval['end']:g})".ljust(24) + "  ".join(cells))
    return out


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default=str(REPO / "scenarios" / "paper-implicit.json"))
    parser.add_argument("--runs", type=int, default=100)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--kp", type=float, default=25.0)
    parser.add_argument("--kd", type=float, default=10.0)
    parser.add_argument("--gamma", type=float, default=30.0)
    args = parser.parse_args()

    scenario = mms.Scenario.from_file(args.scenario)
    paper = mms.sweep(scenario, runs=args.runs, seed=args.seed)
    law = baseline(args.kp, args.kd, args.gamma)
    pd = mms.sweep(scenario, runs=args.runs, seed=args.seed, controller=law)

    print(f"{scenario.name}, {args.runs} runs, seed {args.seed}; baseline kp={args.kp:g}, "
          f"kd={args.kd:g}, gamma={args.gamma:g}")
    print(f"{'law, interval':<24}{'formation':<20}{'tracking':<20}{'peak |τ|':>10} {'RMS ‖τ‖':>8}")
    print(f"{'':<24}{'settled  median s':<20}{'settled  median s':<20}{'(median)':>10} {'(median)':>8}")
    for line in rows("paper", paper) + rows("baseline", pd):
        print(line)
    diverged = pd.summary["diverged"]
    print(f"baseline: {len(diverged)} of {args.runs} runs diverged" if diverged else "no run diverged")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
