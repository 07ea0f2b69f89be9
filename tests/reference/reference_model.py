#!/usr/bin/env python3
"""Independent NumPy reference model of mms (docs: ``docs/model.md``).

This module re-derives, from the specification alone, what the Rust simulator
``mms`` computes, so the two can be compared number for number.  It depends on
NumPy only.  Sections of docs/model.md implemented here:

* docs/model.md#agents  -- planar 2-link arm: H(q), C(q, q̇), g(q); forward dynamics
  q̈ = H⁻¹(τ − C q̇ − g) (explicit 2×2 inverse) and inverse dynamics.
* docs/model.md#leader  -- leaders ``circle``, ``constant``, ``polynomial`` with analytic
  position, velocity, acceleration and jerk.
* docs/model.md#graph-and-pinning  -- undirected weighted graph with pinning, fixed or switching.
* docs/model.md#formations  -- switching formations.
* docs/model.md#control-law  -- the distributed estimator-based inverse-dynamics controller
  (s_q, s_v, s_a, sig(·)^κ, φ/ψ of type linear / tanh / sat).
* docs/model.md#sampled-data-stepping  -- sampled-data stepping (τ held over a period, plant integrated with
  rk4 / semi-implicit-euler / euler in ``substeps`` sub-steps), the two
  discretisations ``explicit`` and ``implicit-local``, the interval rule
  (t belongs to piece s iff t ≥ t_s − 1e-9·h and t < t_{s+1} − 1e-9·h) and
  times t_k = k·h computed by multiplication.
* docs/model.md#errors-and-settle-times  -- the five metrics e_F, e_C, e_V, e_A, e_Q.
* docs/scenario.md -- the scenario file format (only the keys the dynamics need; the
  keys ``name``, ``description``, ``initial``, ``settle``, ``sweep`` are ignored).

Array conventions: agent states are NumPy arrays of shape (n, m) (n agents,
m = 2 joints), agents numbered from 0.

Command line::

    python reference_model.py SCENARIO.json INITIAL.json --periods N \
        [--set key.path=value ...] --out FINAL.json

INITIAL.json is {"q": n×m, "qd": n×m, "a": n×m}; FINAL.json is
{"t": t_N, "q", "qd", "a", "errors": {"formation", "centroid", "velocity",
"estimator", "tracking"}}, floats written with ``repr`` (round-trip exact).
"""

from __future__ import annotations

import argparse
import copy
import json
import math
import sys
from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np

# Relative tolerance of the interval rule (docs/model.md#sampled-data-stepping): a boundary t_s is moved
# back by SWITCH_TOL * h so that k*h lands in the piece it "should".
SWITCH_TOL = 1e-9


# ---------------------------------------------------------------------------
# docs/model.md#agents: the planar two-link arm
# ---------------------------------------------------------------------------

@dataclass(frozen=True)
class Planar2:
    """Planar arm with two revolute joints in a vertical plane (docs/model.md#agents).

    All methods broadcast over leading axes: q, qd have shape (..., 2).
    """

    m1: float
    m2: float
    l1: float
    l2: float
    lc1: float
    lc2: float
    i1: float
    i2: float
    g: float

    dof = 2

    def H(self, q: np.ndarray) -> np.ndarray:
        """Inertia matrix, shape (..., 2, 2)."""
        c2 = np.cos(q[..., 1])
        h11 = (self.m1 * self.lc1 ** 2
               + self.m2 * (self.l1 ** 2 + self.lc2 ** 2 + 2.0 * self.l1 * self.lc2 * c2)
               + self.i1 + self.i2)
        h12 = self.m2 * (self.lc2 ** 2 + self.l1 * self.lc2 * c2) + self.i2
        h22 = np.full_like(h11, self.m2 * self.lc2 ** 2 + self.i2)
        return np.stack([np.stack([h11, h12], axis=-1),
                         np.stack([h12, h22], axis=-1)], axis=-2)

    def C(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """Coriolis/centrifugal matrix C(q, q̇), shape (..., 2, 2)."""
        h = self.m2 * self.l1 * self.lc2 * np.sin(q[..., 1])
        qd1, qd2 = qd[..., 0], qd[..., 1]
        return np.stack([np.stack([-h * qd2, -h * (qd1 + qd2)], axis=-1),
                         np.stack([h * qd1, np.zeros_like(h)], axis=-1)], axis=-2)

    def gravity(self, q: np.ndarray) -> np.ndarray:
        """Gravity torque g(q), shape (..., 2)."""
        c1 = np.cos(q[..., 0])
        c12 = np.cos(q[..., 0] + q[..., 1])
        g2 = self.m2 * self.lc2 * self.g * c12
        g1 = (self.m1 * self.lc1 + self.m2 * self.l1) * self.g * c1 + g2
        return np.stack([g1, g2], axis=-1)

    def inverse(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
        """Inverse dynamics τ = H q̈ + C q̇ + g."""
        return (_matvec(self.H(q), qdd) + _matvec(self.C(q, qd), qd)
                + self.gravity(q))

    def forward(self, q: np.ndarray, qd: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """Forward dynamics q̈ = H⁻¹ (τ − C q̇ − g), explicit 2×2 inverse."""
        H = self.H(q)
        b = tau - _matvec(self.C(q, qd), qd) - self.gravity(q)
        h11, h12, h22 = H[..., 0, 0], H[..., 0, 1], H[..., 1, 1]
        det = h11 * h22 - h12 * h12
        b1, b2 = b[..., 0], b[..., 1]
        return np.stack([(h22 * b1 - h12 * b2) / det,
                         (h11 * b2 - h12 * b1) / det], axis=-1)


def _matvec(A: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Batched matrix-vector product A x for A (..., m, m), x (..., m)."""
    return np.einsum("...ij,...j->...i", A, x)


def make_model(spec: dict) -> Planar2:
    if spec.get("type", "planar2") != "planar2":
        raise ValueError(f"agents.model.type: unsupported {spec.get('type')!r}")
    keys = ("m1", "m2", "l1", "l2", "lc1", "lc2", "i1", "i2", "g")
    return Planar2(**{k: float(spec[k]) for k in keys})


# ---------------------------------------------------------------------------
# docs/model.md#leader: leaders.  state(t) -> (x0, v0, a0), jerk(t) -> ȧ0
# ---------------------------------------------------------------------------

class CircleLeader:
    """x0 = center + R [cos ωt, sin ωt] (planar, m = 2)."""

    def __init__(self, radius: float, omega: float, center=(0.0, 0.0)):
        self.R = float(radius)
        self.w = float(omega)
        self.center = np.asarray(center, dtype=float)
        if self.center.shape != (2,):
            raise ValueError("leader.center: must have 2 components")

    def state(self, t: float):
        c, s = math.cos(self.w * t), math.sin(self.w * t)
        R, w = self.R, self.w
        x0 = self.center + R * np.array([c, s])
        v0 = R * w * np.array([-s, c])
        a0 = -R * w * w * np.array([c, s])
        return x0, v0, a0

    def jerk(self, t: float) -> np.ndarray:
        c, s = math.cos(self.w * t), math.sin(self.w * t)
        return self.R * self.w ** 3 * np.array([s, -c])


class ConstantLeader:
    """x0 = position, v0 = a0 = 0."""

    def __init__(self, position):
        self.p = np.asarray(position, dtype=float)

    def state(self, t: float):
        z = np.zeros_like(self.p)
        return self.p.copy(), z, z.copy()

    def jerk(self, t: float) -> np.ndarray:
        return np.zeros_like(self.p)


class PolynomialLeader:
    """x0_k(t) = Σ_j c_kj t^j, coefficients per axis, lowest order first."""

    def __init__(self, coefficients):
        P = np.polynomial.polynomial
        self.coefs = [np.asarray(c, dtype=float) for c in coefficients]
        self.derivs = [[P.polyder(c, d) if len(c) > d else np.zeros(1) for d in range(4)]
                       for c in self.coefs]

    def _eval(self, t: float, order: int) -> np.ndarray:
        P = np.polynomial.polynomial
        return np.array([float(P.polyval(t, d[order])) for d in self.derivs])

    def state(self, t: float):
        return self._eval(t, 0), self._eval(t, 1), self._eval(t, 2)

    def jerk(self, t: float) -> np.ndarray:
        return self._eval(t, 3)


def make_leader(spec: dict):
    kind = spec.get("type")
    if kind == "circle":
        return CircleLeader(spec["radius"], spec["omega"], spec.get("center", (0.0, 0.0)))
    if kind == "constant":
        return ConstantLeader(spec["position"])
    if kind == "polynomial":
        return PolynomialLeader(spec["coefficients"])
    raise ValueError(f"leader.type: unsupported {kind!r}")


# ---------------------------------------------------------------------------
# docs/model.md#graph-and-pinning, #formations: piecewise-constant schedules and the interval rule
# ---------------------------------------------------------------------------

class Schedule:
    """Piecewise-constant signal: piece s is in force on [t_s, t_{s+1}).

    ``untils`` are t_1, t_2, ... (the end of each piece but the last).
    """

    def __init__(self, values: Sequence, untils: Sequence[float]):
        if len(untils) != len(values) - 1:
            raise ValueError("schedule: every piece but the last needs 'until'")
        if any(b <= a for a, b in zip(untils, untils[1:])):
            raise ValueError("schedule: 'until' must increase")
        self.values = list(values)
        self.untils = [float(u) for u in untils]

    def index(self, t: float, h: float) -> int:
        """Interval rule of docs/model.md#sampled-data-stepping: the piece s with
        t ≥ t_s − 1e-9·h and t < t_{s+1} − 1e-9·h."""
        eps = SWITCH_TOL * h
        for s, until in enumerate(self.untils):
            if t < until - eps:
                return s
        return len(self.untils)

    def at(self, t: float, h: float):
        return self.values[self.index(t, h)]


def _pieces(spec, what: str):
    """Split a list of {"until": t?, ...} pieces into (pieces, untils)."""
    if not isinstance(spec, list) or not spec:
        raise ValueError(f"{what}: must be a non-empty list")
    untils = []
    for s, piece in enumerate(spec):
        last = s == len(spec) - 1
        if last and "until" in piece:
            raise ValueError(f"{what}[{s}].until: the last piece has no 'until'")
        if not last:
            if "until" not in piece:
                raise ValueError(f"{what}[{s}].until: missing")
            untils.append(float(piece["until"]))
    return spec, untils


@dataclass(frozen=True)
class Topology:
    """One graph piece: W (n×n symmetric), p (n), d_i = Σ_j w_ij + p_i."""

    W: np.ndarray
    p: np.ndarray

    @property
    def d(self) -> np.ndarray:
        return self.W.sum(axis=1) + self.p

    def laplacian(self) -> np.ndarray:
        return np.diag(self.W.sum(axis=1)) - self.W


def make_topology(spec: dict, n: int, where: str = "graph") -> Topology:
    W = np.zeros((n, n))
    for e, edge in enumerate(spec["edges"]):
        if len(edge) not in (2, 3):
            raise ValueError(f"{where}.edges[{e}]: must be [i, j] or [i, j, w]")
        i, j = int(edge[0]), int(edge[1])
        w = float(edge[2]) if len(edge) == 3 else 1.0
        if not (0 <= i < n and 0 <= j < n) or i == j:
            raise ValueError(f"{where}.edges[{e}]: bad agent indices {edge!r}")
        if w < 0:
            raise ValueError(f"{where}.edges[{e}]: negative weight")
        if W[i, j] != 0.0:
            raise ValueError(f"{where}.edges[{e}]: duplicate edge {i}-{j}")
        W[i, j] = W[j, i] = w
    p = np.asarray(spec["pinning"], dtype=float)
    if p.shape != (n,) or np.any(p < 0):
        raise ValueError(f"{where}.pinning: need {n} non-negative values")
    return Topology(W, p)


# ---------------------------------------------------------------------------
# docs/model.md#control-law: nonlinearities
# ---------------------------------------------------------------------------

def sig(z: np.ndarray, kappa: float) -> np.ndarray:
    """sig(z)^κ = |z|^κ sign(z), componentwise (sig(0) = 0)."""
    return np.abs(z) ** kappa * np.sign(z)


@dataclass(frozen=True)
class Gain:
    """φ or ψ of docs/model.md#control-law: linear gain·z, tanh gain·tanh z, sat gain·clip(z,−1,1)."""

    kind: str
    gain: float

    def __post_init__(self):
        if self.kind not in ("linear", "tanh", "sat"):
            raise ValueError(f"controller.phi/psi.type: unsupported {self.kind!r}")

    def __call__(self, z: np.ndarray) -> np.ndarray:
        if self.kind == "linear":
            return self.gain * z
        if self.kind == "tanh":
            return self.gain * np.tanh(z)
        return self.gain * np.clip(z, -1.0, 1.0)

    def slope(self, z: np.ndarray) -> np.ndarray:
        """Derivative (a one-sided one at the kinks of sat)."""
        if self.kind == "linear":
            return np.full_like(z, self.gain)
        if self.kind == "tanh":
            return self.gain * (1.0 - np.tanh(z) ** 2)
        return np.where(np.abs(z) < 1.0, self.gain, 0.0)


def solve_velocity_root(r: np.ndarray, c: np.ndarray, psi: Gain, alpha2: float,
                        max_iter: int = 200) -> np.ndarray:
    """Solve x + c ψ(sig(x)^α2) = r for x, componentwise (docs/model.md#discretisations implicit-local).

    c ≥ 0 (c = h·d_i) broadcasts against r.  The left side is odd and strictly
    increasing in x, so the root is unique, has the sign of r and |x| ≤ |r|.
    We substitute y = sig(x)^α2 ≥ 0 for |r| and solve the smooth equation

        G(y) = y^p + c ψ(y) − |r| = 0,    p = 1/α2,   y ∈ [0, |r|^α2]

    (G(0) = −|r| ≤ 0, G(|r|^α2) = c ψ(|r|^α2) ≥ 0) by Newton's method
    safeguarded by bisection on the bracket, to full double precision.
    Then x = sign(r) y^p.
    """
    r = np.asarray(r, dtype=float)
    c = np.broadcast_to(np.asarray(c, dtype=float), r.shape)
    R = np.abs(r)
    x = r.copy()                      # c = 0: x = r exactly; r = 0: x = 0
    act = (R > 0) & (c > 0)
    if not np.any(act):
        return x
    R_, c_ = R[act], c[act]
    p = 1.0 / alpha2
    lo = np.zeros_like(R_)
    hi = R_ ** alpha2
    # Starting point: the root of the linearisation of c ψ (exact bound for
    # linear ψ), clamped into the bracket.
    y = np.minimum(hi, R_ / (c_ * psi.gain))
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        for _ in range(max_iter):
            G = y ** p + c_ * psi(y) - R_
            lo = np.where(G <= 0, y, lo)
            hi = np.where(G >= 0, y, hi)
            dG = p * y ** (p - 1.0) + c_ * psi.slope(y)
            y_new = y - G / dG
            outside = ~((y_new > lo) & (y_new < hi))
            y_new = np.where(outside, 0.5 * (lo + hi), y_new)
            done = (G == 0) | (np.abs(y_new - y) <= 2.0 * np.finfo(float).eps * y) \
                | (hi - lo <= 2.0 * np.finfo(float).eps * hi)
            y = np.where(G == 0, y, y_new)
            if np.all(done):
                break
        else:  # pragma: no cover - would mean a bug in the bracket logic
            raise RuntimeError("solve_velocity_root: no convergence")
    x[act] = np.sign(r[act]) * y ** p
    return x


# ---------------------------------------------------------------------------
# Scenario: everything needed to step the closed loop
# ---------------------------------------------------------------------------

@dataclass
class State:
    """Closed-loop state at t_k: joint angles q, rates qd, estimates a; (n, m)."""

    q: np.ndarray
    qd: np.ndarray
    a: np.ndarray

    def copy(self) -> "State":
        return State(self.q.copy(), self.qd.copy(), self.a.copy())


INTEGRATORS = ("rk4", "semi-implicit-euler", "euler")
DISCRETIZATIONS = ("explicit", "implicit-local")
METRICS = ("formation", "centroid", "velocity", "estimator", "tracking")


class Scenario:
    """A parsed scenario (docs/scenario.md) and the closed loop it defines (docs/model.md#control-law, #discretisations)."""

    def __init__(self, spec: dict):
        agents = spec["agents"]
        self.n = int(agents["count"])
        self.model = make_model(agents["model"])
        self.m = self.model.dof
        self.leader = make_leader(spec["leader"])

        graph = spec["graph"]
        if isinstance(graph, dict):
            self.graph = Schedule([make_topology(graph, self.n)], [])
        else:
            pieces, untils = _pieces(graph, "graph")
            self.graph = Schedule([make_topology(g, self.n, f"graph[{s}]")
                                   for s, g in enumerate(pieces)], untils)

        pieces, untils = _pieces(spec["formations"], "formations")
        offsets = []
        for s, f in enumerate(pieces):
            eta = np.asarray(f["offsets"], dtype=float)
            if eta.shape != (self.n, self.m):
                raise ValueError(f"formations[{s}].offsets: need {self.n}x{self.m}")
            offsets.append(eta)
        self.formations = Schedule(offsets, untils)

        ctl = spec["controller"]
        self.alpha1 = float(ctl["alpha1"])
        self.alpha2 = float(ctl.get("alpha2", 2.0 * self.alpha1 / (self.alpha1 + 1.0)))
        self.beta = float(ctl["beta"])
        self.phi = Gain(ctl["phi"]["type"], float(ctl["phi"]["gain"]))
        self.psi = Gain(ctl["psi"]["type"], float(ctl["psi"]["gain"]))

        sim = spec["simulation"]
        self.h = float(sim["dt"])
        self.duration = float(sim.get("duration", 0.0))
        self.integrator = sim.get("integrator", "rk4")
        self.substeps = int(sim.get("substeps", 1))
        self.discretization = sim.get("discretization", "explicit")
        if self.integrator not in INTEGRATORS:
            raise ValueError(f"simulation.integrator: unsupported {self.integrator!r}")
        if self.discretization not in DISCRETIZATIONS:
            raise ValueError(f"simulation.discretization: unsupported {self.discretization!r}")
        if self.substeps < 1:
            raise ValueError("simulation.substeps: must be >= 1")

    # -- time ---------------------------------------------------------------

    def time(self, k: int) -> float:
        """t_k = k·h, by multiplication (docs/model.md#sampled-data-stepping)."""
        return k * self.h

    def default_periods(self) -> int:
        return int(round(self.duration / self.h))

    # -- docs/model.md#control-law: the distributed control law --------------------------------

    def errors_of_consensus(self, t: float, st: State):
        """(s_q, s_v, s_a), each (n, m), with graph, formation, leader at t."""
        topo = self.graph.at(t, self.h)
        eta = self.formations.at(t, self.h)
        x0, v0, a0 = self.leader.state(t)
        W, p = topo.W, topo.p[:, None]

        def disagreement(z):
            # Σ_j w_ij (z_i − z_j), as written in docs/model.md#control-law
            return np.einsum("ij,ijk->ik", W, z[:, None, :] - z[None, :, :])

        e = st.q - eta
        s_q = disagreement(e) + p * (e - x0)
        s_v = disagreement(st.qd) + p * (st.qd - v0)
        s_a = disagreement(st.a) + p * (st.a - a0)
        return s_q, s_v, s_a

    def control(self, k: int, st: State):
        """Torque τ (n, m) and next estimates a⁺ (n, m) from the state at t_k."""
        t, h, beta = self.time(k), self.h, self.beta
        s_q, s_v, s_a = self.errors_of_consensus(t, st)
        F = self.phi(sig(s_q, self.alpha1))
        if self.discretization == "explicit":
            qdd_r = st.a - F - self.psi(sig(s_v, self.alpha2))
            a_next = st.a - h * beta * np.sign(s_a)
        else:
            d = self.graph.at(t, h).d[:, None] * np.ones((1, self.m))
            pos = d > 0
            # estimator: a⁺ = a − hβ clamp(s_a / (d h β), −1, 1); a⁺ = a if d = 0
            with np.errstate(divide="ignore", invalid="ignore"):
                step = np.clip(s_a / (d * h * beta), -1.0, 1.0)
            a_next = np.where(pos, st.a - h * beta * step, st.a)
            # velocity term: x + h d ψ(sig(x)^α2) = s_v − h d F
            rhs = np.where(pos, s_v - h * d * F, s_v)
            x = solve_velocity_root(rhs, np.where(pos, h * d, 0.0), self.psi, self.alpha2)
            x = np.where(pos, x, s_v)       # d = 0: explicit formula
            qdd_r = st.a - F - self.psi(sig(x, self.alpha2))
        tau = self.model.inverse(st.q, st.qd, qdd_r)
        return tau, a_next

    # -- docs/model.md#sampled-data-stepping: sampled-data stepping ---------------------------------------

    def integrate_plant(self, q: np.ndarray, qd: np.ndarray, tau: np.ndarray):
        """Integrate (q, q̇) over one period with τ held, in `substeps` steps."""
        f = lambda q_, qd_: self.model.forward(q_, qd_, tau)
        dl = self.h / self.substeps
        for _ in range(self.substeps):
            if self.integrator == "rk4":
                k1q, k1v = qd, f(q, qd)
                k2q, k2v = qd + 0.5 * dl * k1v, f(q + 0.5 * dl * k1q, qd + 0.5 * dl * k1v)
                k3q, k3v = qd + 0.5 * dl * k2v, f(q + 0.5 * dl * k2q, qd + 0.5 * dl * k2v)
                k4q, k4v = qd + dl * k3v, f(q + dl * k3q, qd + dl * k3v)
                q = q + dl / 6.0 * (k1q + 2.0 * k2q + 2.0 * k3q + k4q)
                qd = qd + dl / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v)
            elif self.integrator == "semi-implicit-euler":
                qd = qd + dl * f(q, qd)
                q = q + dl * qd
            else:  # euler: both from the old values
                q, qd = q + dl * qd, qd + dl * f(q, qd)
        return q, qd

    def step(self, k: int, st: State) -> State:
        """Advance the closed loop from t_k to t_{k+1}."""
        tau, a_next = self.control(k, st)
        q, qd = self.integrate_plant(st.q, st.qd, tau)
        return State(q, qd, a_next)

    def simulate(self, st: State, periods: int,
                 record: Callable[[int, float, State], None] | None = None) -> State:
        """Run `periods` periods from t_0 = 0.  `record(k, t_k, state)` is called
        after every period (k = 1..periods), as errors are recorded at t_{k+1}."""
        st = st.copy()
        for k in range(periods):
            st = self.step(k, st)
            if record is not None:
                record(k + 1, self.time(k + 1), st)
        return st

    # -- docs/model.md#errors-and-settle-times: metrics ----------------------------------------------------

    def metrics(self, t: float, st: State) -> dict:
        """The five errors at t, with the formation in force at t."""
        eta = self.formations.at(t, self.h)
        x0, v0, a0 = self.leader.state(t)
        e = st.q - eta
        norm = lambda z: np.linalg.norm(z, axis=-1)
        return {
            "formation": float(np.max(norm(e - e.mean(axis=0)))),
            "centroid": float(norm(st.q.mean(axis=0) - x0)),
            "velocity": float(np.max(norm(st.qd - v0))),
            "estimator": float(np.max(norm(st.a - a0))),
            "tracking": float(np.max(norm(e - x0))),
        }


# ---------------------------------------------------------------------------
# Scenario overrides and the command line
# ---------------------------------------------------------------------------

def parse_value(text: str):
    """A --set value: JSON if it parses, else the plain string."""
    try:
        return json.loads(text)
    except json.JSONDecodeError:
        return text


def apply_set(spec: dict, assignment: str) -> dict:
    """Apply 'a.b.c=value' to a (copied) scenario dict; list indices allowed."""
    if "=" not in assignment:
        raise ValueError(f"--set {assignment!r}: expected key.path=value")
    path, text = assignment.split("=", 1)
    keys = path.split(".")
    spec = copy.deepcopy(spec)
    node = spec
    for key in keys[:-1]:
        node = node[int(key)] if isinstance(node, list) else node.setdefault(key, {})
    last = keys[-1]
    if isinstance(node, list):
        node[int(last)] = parse_value(text)
    else:
        node[last] = parse_value(text)
    return spec


def load_state(obj: dict, n: int, m: int) -> State:
    arrays = []
    for key in ("q", "qd", "a"):
        z = np.asarray(obj[key], dtype=float)
        if z.shape != (n, m):
            raise ValueError(f"initial.{key}: need {n}x{m}, got {z.shape}")
        arrays.append(z)
    return State(*arrays)


def run(spec: dict, initial: dict, periods: int | None = None) -> dict:
    """Simulate and return the FINAL.json object."""
    sc = Scenario(spec)
    st = load_state(initial, sc.n, sc.m)
    N = sc.default_periods() if periods is None else int(periods)
    st = sc.simulate(st, N)
    t = sc.time(N)
    return {"t": t, "q": st.q.tolist(), "qd": st.qd.tolist(), "a": st.a.tolist(),
            "errors": sc.metrics(t, st)}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("scenario")
    ap.add_argument("initial")
    ap.add_argument("--periods", type=int, default=None,
                    help="number of periods (default round(duration/dt))")
    ap.add_argument("--set", action="append", default=[], metavar="KEY.PATH=VALUE")
    ap.add_argument("--out", required=True)
    args = ap.parse_args(argv)
    with open(args.scenario) as fh:
        spec = json.load(fh)
    for assignment in args.set:
        spec = apply_set(spec, assignment)
    with open(args.initial) as fh:
        initial = json.load(fh)
    final = run(spec, initial, args.periods)
    with open(args.out, "w") as fh:
        json.dump(final, fh)   # json writes floats with repr: round-trip exact
        fh.write("\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
