"""The paper's control law written in NumPy, driving the Rust plant through
``Simulation.step(torque=..., estimate=...)``.

This is an independent implementation of docs/model.md (eqs. 1.5–1.8 of Ge et al. 2016): the
distributed estimator a_i, the finite-time inverse-dynamics law with φ(sig(s_q)^α1) and
ψ(sig(s_v)^α2), both sampled-data discretisations (``explicit`` and the chattering-free
``implicit-local`` with its scalar root solve), and the planar 2-link inverse dynamics of
docs/model.md#agents. Nothing of the built-in law is called: from the simulation it reads only what an
agent may measure or is told — the state (q, q̇, a), the formation offsets in force, the
graph in force (weights, pinning), the leader's (x0, v0, a0), the law's gains and the arm's
parameters — and it hands back every agent's torque and its next estimate.

It then checks that it reproduces the built-in controller's trajectory (q, q̇, a; and the
torques, relative to their size) to 1e-9: over the
whole horizon with ``implicit-local`` (contractive: rounding differences stay near 1e-14),
over 10 periods with ``explicit`` (near s = 0 the |s|^α terms amplify a 1-ulp difference to
~1e-7 after 100 periods: docs/model.md#discretisations "Sensitivity"). Two ways of driving are checked:

- ``full``: the NumPy controller owns its estimator too (``step(torque=tau, estimate=a_next)``);
- ``torque``: only the torques are the caller's (``step(torque=tau)``); the estimators then
  advance by the built-in estimator law, which depends only on the a_j, so the NumPy
  estimator must agree with it as well.

The whole-horizon figure holds for the paper's linear φ, ψ; with bounded ones (tanh, sat)
the explicit φ(sig(s_q)^α1) term amplifies rounding more (|s_q| ~ 1e-7 at times), so check
those over fewer periods (``--periods 500``).

Run: ``python examples/python_controller.py [--scenario FILE] [--seed S] [--run K]``; exit
status 0 when every check passes.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass

import numpy as np

import mms

TOLERANCE = 1e-9
EXPLICIT_PERIODS = 10


# --- docs/model.md#agents: the planar 2-link arm ------------------------------------------------------


@dataclass(frozen=True)
class Planar2:
    m1: float
    m2: float
    l1: float
    l2: float
    lc1: float
    lc2: float
    i1: float
    i2: float
    g: float

    def inverse_dynamics(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
        """τ = H(q) q̈ + C(q, q̇) q̇ + g(q), row by row for (n, 2) arrays."""
        q1, q2 = q[:, 0], q[:, 1]
        c2, s2 = np.cos(q2), np.sin(q2)
        c1, c12 = np.cos(q1), np.cos(q1 + q2)
        h11 = (
            self.m1 * self.lc1**2
            + self.m2 * (self.l1**2 + self.lc2**2 + 2 * self.l1 * self.lc2 * c2)
            + self.i1
            + self.i2
        )
        h12 = self.m2 * (self.lc2**2 + self.l1 * self.lc2 * c2) + self.i2
        h22 = self.m2 * self.lc2**2 + self.i2
        h = self.m2 * self.l1 * self.lc2 * s2
        qd1, qd2 = qd[:, 0], qd[:, 1]
        # C = h [[-q̇2, -(q̇1 + q̇2)], [q̇1, 0]]
        cqd1 = h * (-qd2 * qd1 - (qd1 + qd2) * qd2)
        cqd2 = h * qd1 * qd1
        g2 = self.m2 * self.lc2 * self.g * c12
        g1 = (self.m1 * self.lc1 + self.m2 * self.l1) * self.g * c1 + g2
        tau1 = h11 * qdd[:, 0] + h12 * qdd[:, 1] + cqd1 + g1
        tau2 = h12 * qdd[:, 0] + h22 * qdd[:, 1] + cqd2 + g2
        return np.stack([tau1, tau2], axis=1)


# --- docs/model.md#control-law: shaping functions, sig, sgn --------------------------------------------------


@dataclass(frozen=True)
class Shaping:
    kind: str
    gain: float

    def __call__(self, z: np.ndarray) -> np.ndarray:
        if self.kind == "linear":
            return self.gain * z
        if self.kind == "tanh":
            return self.gain * np.tanh(z)
        if self.kind == "sat":
            return self.gain * np.clip(z, -1.0, 1.0)
        raise ValueError(f"unknown shaping function {self.kind!r}")

    def slope(self, z: np.ndarray) -> np.ndarray:
        if self.kind == "linear":
            return np.full_like(z, self.gain)
        if self.kind == "tanh":
            return self.gain * (1.0 - np.tanh(z) ** 2)
        return np.where(np.abs(z) <= 1.0, self.gain, 0.0)


def sig(z: np.ndarray, kappa: float) -> np.ndarray:
    """sig(z)^κ = |z|^κ sign(z), componentwise."""
    return np.sign(z) * np.abs(z) ** kappa


def solve_velocity_term(r: np.ndarray, k: np.ndarray, alpha2: float, psi: Shaping) -> np.ndarray:
    """y = sig(x)^α2 for the root x of x + k ψ(sig(x)^α2) = r, componentwise (k ≥ 0).

    In y the equation is g(y) = |y|^(1/α2) + k ψ(y) − |r| = 0 for y ≥ 0 (then the sign of r),
    increasing in y, with the root in [0, |r|^α2] since |x| ≤ |r|. Newton's method,
    falling back to bisection whenever a step leaves the bracket, to machine precision.
    """
    w = np.abs(r)
    lo = np.zeros_like(w)
    hi = w**alpha2
    y = hi.copy()
    p = 1.0 / alpha2
    for _ in range(200):
        g = y**p + k * psi(y) - w
        lo = np.where(g < 0, y, lo)
        hi = np.where(g > 0, y, hi)
        with np.errstate(divide="ignore", invalid="ignore"):
            dg = np.where(y > 0, p * y ** (p - 1.0), 0.0) + k * psi.slope(y)
            newton = y - g / dg
        inside = (newton > lo) & (newton < hi) & np.isfinite(newton)
        nxt = np.where(inside, newton, 0.5 * (lo + hi))
        nxt = np.where(g == 0, y, nxt)
        done = np.all(np.abs(nxt - y) <= 4 * np.finfo(float).eps * np.abs(nxt)) or np.all(
            hi - lo <= 4 * np.finfo(float).eps * hi
        )
        y = nxt
        if done:
            break
    return np.sign(r) * y


# --- docs/model.md: the distributed law, one sampling instant ---------------------------------


@dataclass(frozen=True)
class Law:
    alpha1: float
    alpha2: float
    beta: float
    phi: Shaping
    psi: Shaping
    discretization: str

    @staticmethod
    def of(sim: mms.Simulation) -> "Law":
        law = sim.law
        return Law(
            alpha1=law["alpha1"],
            alpha2=law["alpha2"],
            beta=law["beta"],
            phi=Shaping(law["phi"]["type"], law["phi"]["gain"]),
            psi=Shaping(law["psi"]["type"], law["psi"]["gain"]),
            discretization=law["discretization"],
        )


def control(sim: mms.Simulation, law: Law, arm: Planar2) -> tuple[np.ndarray, np.ndarray]:
    """Every agent's τ_i and a_i(t + h) at the simulation's instant.

    Agent i uses its own (q_i, q̇_i, a_i, η_i), its neighbours' through the weights w_ij, and
    the leader's (x0, v0, a0) only through its pinning gain p_i.
    """
    q, qd, a = sim.q, sim.qd, sim.a
    eta = sim.formation
    w = sim.weights
    p = sim.pinning
    leader = sim.leader
    x0, v0, a0 = leader["position"], leader["velocity"], leader["acceleration"]
    h = sim.dt

    d = w.sum(axis=1) + p  # d_i = Σ_j w_ij + p_i
    pc = p[:, None]
    rel = q - eta
    # s_q,i = Σ_j w_ij (q_i − q_j − η_i + η_j) + p_i (q_i − η_i − x0), and alike.
    s_q = w.sum(axis=1)[:, None] * rel - w @ rel + pc * (rel - x0)
    s_v = w.sum(axis=1)[:, None] * qd - w @ qd + pc * (qd - v0)
    s_a = w.sum(axis=1)[:, None] * a - w @ a + pc * (a - a0)

    f = law.phi(sig(s_q, law.alpha1))
    if law.discretization == "explicit":
        v = law.psi(sig(s_v, law.alpha2))
        a_next = a - h * law.beta * np.sign(s_a)
    elif law.discretization == "implicit-local":
        k = np.repeat((h * d)[:, None], q.shape[1], axis=1)
        y = solve_velocity_term(s_v - k * f, k, law.alpha2, law.psi)
        v = law.psi(y)
        hb = h * law.beta
        with np.errstate(divide="ignore", invalid="ignore"):
            step = hb * np.clip(s_a / (d[:, None] * hb), -1.0, 1.0)
        a_next = np.where(d[:, None] > 0, a - step, a)
    else:
        raise ValueError(f"unknown discretisation {law.discretization!r}")
    qdd_r = a - f - v
    return arm.inverse_dynamics(q, qd, qdd_r), a_next


# --- The check ----------------------------------------------------------------------------


def arm_of(scenario: mms.Scenario) -> Planar2:
    agents = scenario.to_dict()["agents"]
    if "arm" not in agents:
        raise ValueError("this example implements teams of one arm (agents.arm)")
    model = dict(agents["arm"])
    kind = model.pop("type")
    if kind != "planar2":
        raise ValueError(f"this example implements planar2 arms, not {kind!r}")
    return Planar2(**model)


def compare(
    scenario: mms.Scenario, seed: int, run: int, periods: int, mode: str
) -> tuple[float, float]:
    """Deviations between the NumPy-driven run and the built-in one: the largest |Δ| of q, q̇
    and a over the periods, and the largest |Δτ| relative to that period's largest |τ|
    (torques pass the |s|^α amplification of docs/model.md#sampled-data-stepping on, so they are compared relatively)."""
    reference = mms.Simulation(scenario, seed=seed, run=run).run(until=periods * scenario.dt)
    sim = mms.Simulation(scenario, seed=seed, run=run)
    law, arm = Law.of(sim), arm_of(scenario)
    state_dev = torque_dev = 0.0
    for j in range(periods):
        tau, a_next = control(sim, law, arm)
        ref_tau = reference.tau[j]
        scale = max(1.0, float(np.max(np.abs(ref_tau))))
        torque_dev = max(torque_dev, float(np.max(np.abs(tau - ref_tau))) / scale)
        if mode == "full":
            sim.step(torque=tau, estimate=a_next)
        else:
            sim.step(torque=tau)
            # The built-in estimator advanced a; the NumPy one must agree.
            state_dev = max(state_dev, float(np.max(np.abs(a_next - sim.a))))
        for name in ("q", "qd", "a"):
            dev = float(np.max(np.abs(getattr(sim, name) - getattr(reference, name)[j + 1])))
            state_dev = max(state_dev, dev)
    return state_dev, torque_dev


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--scenario", help="scenario file (default: the paper's)")
    parser.add_argument("--seed", type=int, default=None, help="seed S (default: the scenario's)")
    parser.add_argument("--run", type=int, default=0, help="run K of the sweep (default 0)")
    parser.add_argument(
        "--periods", type=int, default=None, help="implicit-local periods (default: the horizon)"
    )
    args = parser.parse_args(argv)
    base = mms.Scenario.from_file(args.scenario) if args.scenario else mms.Scenario.paper()
    seed = base.seed if args.seed is None else args.seed

    checks = [
        ("implicit-local", args.periods or base.periods),
        ("explicit", EXPLICIT_PERIODS),
    ]
    failed = False
    for discretization, periods in checks:
        sc = base.with_overrides([f"simulation.discretization={discretization}"])
        for mode in ("full", "torque"):
            state_dev, torque_dev = compare(sc, seed, args.run, periods, mode)
            ok = state_dev <= TOLERANCE and torque_dev <= TOLERANCE
            failed |= not ok
            print(
                f"{sc.name} {discretization:>14} {mode:>6}: {periods:5d} periods, "
                f"max |Δ| of q, qd, a = {state_dev:.2e}, of tau (relative) = {torque_dev:.2e}"
                f"  {'ok' if ok else 'FAILED'}"
            )
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
