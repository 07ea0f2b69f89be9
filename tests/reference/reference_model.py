#!/usr/bin/env python3
"""Independent NumPy reference model of mms (docs: ``docs/model.md``).

This module re-derives, from the specification alone, what the Rust simulator
``mms`` computes, so the two can be compared number for number.  It depends on
NumPy only.  Sections of docs/model.md implemented here:

* docs/model.md#agents  -- planar 2-link arm: H(q), C(q, q̇), g(q); forward dynamics
  q̈ = H⁻¹(τ − C q̇ − g) (explicit 2×2 inverse) and inverse dynamics.
* docs/model.md#leader  -- leaders ``circle``, ``constant``, ``polynomial``, ``sinusoid``
  with analytic position, velocity, acceleration and jerk.
* docs/model.md#master-arm -- a manipulator as the leader: ``"leader": {"type": "arm", "arm": ARM,
  "initial": {"q", "qd" (default zeros)}, "drive": DRIVE}`` (ARM: planar2, the team's
  m joints).  DRIVE ``track`` (computed torque onto an analytic leader,
  τ0 = H0 (q̈_r + kd (q̇_r − q̇0) + kp (q_r − q0)) + C0 q̇0 + g0) or ``torque``
  (τ0 = offset + amplitude ⊙ sin(2π f t + phase)); ``servo`` ``continuous``
  (default: τ0 at every integrator stage from the stage's time and master state)
  or ``sampled`` (τ0 of t_k held over the period).  The master (q0, q̇0) is
  integrated with the agents' scheme and sub-steps, on its own, and travels in
  ``State.q0``, ``State.qd0``; pinned agents and the errors of t_k use
  x0 = q0(t_k), v0 = q̇0(t_k), a0(t_k) = H0⁻¹ (τ0(t_k) − C0 q̇0 − g0) at the state
  of t_k.  ``master_run`` gives the master's samples, ``master_jerk`` its
  measured jerk ‖a0(t_{k+1}) − a0(t_k)‖ / h per period.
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
  Arms: ``planar2`` only, given as ``agents.arm``, ``agents.model`` (the first
  format's name) or ``agents.arms`` (one per agent).
* The optional top-level ``imperfections`` (an imperfect plant and network):

  - ``plant.arm`` / ``plant.arms``: the true arm(s) the plant integrates; the
    law's inverse dynamics keeps the nominal ``agents`` arm (model mismatch).
  - ``torque_limit``: τmax per joint (or one such list per agent); τ is clipped
    to [−τmax, τmax] after the law, before the plant.  The estimator's update
    is the law's, unaffected by the clip.
  - ``disturbance`` ``{"type": "sinusoid", "amplitude": A, "frequency": f,
    "phase_step": φ}``: d_i(t) = A ⊙ sin(2π f t + i φ) added to τ_i inside the
    plant, at every integrator stage's own time.
  - ``delay`` d (periods): at t_k agent i uses neighbour j's packet
    (q_j, q̇_j, a_j, η_j) sampled at t_max(k−d, 0), η_j being the offset in
    force at that sampling time; its own values, the leader's and the graph
    are current.
  - ``noise``, ``packet_loss``, ``plant.mismatch`` are random and are NOT
    modelled: a non-neutral value raises NotImplementedError.

  The errors are always of the true state.  Without the key (or with neutral
  values) the run is bit for bit the ideal one.

Array conventions: agent states are NumPy arrays of shape (n, m) (n agents,
m = 2 joints), agents numbered from 0.

Command line::

    python reference_model.py SCENARIO.json INITIAL.json --periods N \
        [--set key.path=value ...] --out FINAL.json

INITIAL.json is {"q": n×m, "qd": n×m, "a": n×m}; FINAL.json is
{"t": t_N, "q", "qd", "a", "errors": {"formation", "centroid", "velocity",
"estimator", "tracking"}} and, with a master leader, "leader": {"q", "qd", "a",
"tau"} at t_N; floats written with ``repr`` (round-trip exact).
"""

from __future__ import annotations

import argparse
import copy
import json
import math
import sys
from collections import deque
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
        # (zeros + value rather than full_like so that per-agent parameters,
        # arrays of shape (n,), broadcast too; the same numbers for scalars)
        h22 = np.zeros_like(h11) + (self.m2 * self.lc2 ** 2 + self.i2)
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


PLANAR2_KEYS = ("m1", "m2", "l1", "l2", "lc1", "lc2", "i1", "i2", "g")


def make_model(spec: dict, where: str = "agents.model") -> Planar2:
    """One arm (docs/scenario.md, ``agents``): only ``planar2`` is implemented here."""
    if not isinstance(spec, dict):
        raise ValueError(f"{where}: expected an arm object")
    if spec.get("type", "planar2") != "planar2":
        raise NotImplementedError(f"{where}.type: the reference model implements only "
                                  f"'planar2', not {spec.get('type')!r}")
    return Planar2(**{k: float(spec[k]) for k in PLANAR2_KEYS})


def make_team(specs, n: int, where: str = "agents.arms") -> Planar2:
    """One ``planar2`` arm per agent, as a single Planar2 whose parameters are
    arrays of shape (n,): it then acts on (n, 2) states agent by agent."""
    if not isinstance(specs, list) or len(specs) != n:
        raise ValueError(f"{where}: need a list of {n} arms (agents.count)")
    arms = [make_model(s, f"{where}[{i}]") for i, s in enumerate(specs)]
    return Planar2(**{k: np.array([getattr(a, k) for a in arms]) for k in PLANAR2_KEYS})


def make_arms(spec: dict, n: int, where: str) -> Planar2:
    """The arm of an object that has exactly one of ``arm``, ``arms`` (or, for
    ``agents``, the first format's ``model``): one arm for all, or one per agent."""
    given = [key for key in ("arm", "arms", "model") if spec.get(key) is not None]
    if len(given) != 1:
        allowed = "arm, arms" + (", model" if where == "agents" else "")
        raise ValueError(f"{where}: need exactly one of {allowed}, got {given or 'none'}")
    key = given[0]
    if key == "arms":
        return make_team(spec[key], n, f"{where}.arms")
    return make_model(spec[key], f"{where}.{key}")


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


class SinusoidLeader:
    """x0_k(t) = offset_k + A_k sin(ω_k t + φ_k), per axis (docs/scenario.md, leader)."""

    def __init__(self, amplitude, omega, phase=None, offset=None):
        self.A = np.asarray(amplitude, dtype=float)
        self.w = np.asarray(omega, dtype=float)
        m = self.A.shape
        self.phase = np.zeros(m) if phase is None else np.asarray(phase, dtype=float)
        self.offset = np.zeros(m) if offset is None else np.asarray(offset, dtype=float)
        if not (self.A.ndim == 1 and self.w.shape == m and self.phase.shape == m
                and self.offset.shape == m):
            raise ValueError("leader (sinusoid): amplitude, omega, phase, offset need "
                             "the same number of axes")

    def state(self, t: float):
        arg = self.w * t + self.phase
        s, c = np.sin(arg), np.cos(arg)
        return (self.offset + self.A * s, self.A * self.w * c,
                -self.A * self.w * self.w * s)

    def jerk(self, t: float) -> np.ndarray:
        return -self.A * self.w ** 3 * np.cos(self.w * t + self.phase)


def make_leader(spec: dict, where: str = "leader"):
    """An analytic leader (docs/model.md#leader).  A leader of type ``arm`` (a
    master manipulator) is not analytic: ``make_master`` builds it."""
    kind = spec.get("type")
    if kind == "circle":
        return CircleLeader(spec["radius"], spec["omega"], spec.get("center", (0.0, 0.0)))
    if kind == "constant":
        return ConstantLeader(spec["position"])
    if kind == "polynomial":
        return PolynomialLeader(spec["coefficients"])
    if kind == "sinusoid":
        return SinusoidLeader(spec["amplitude"], spec["omega"], spec.get("phase"),
                              spec.get("offset"))
    raise ValueError(f"{where}.type: unsupported {kind!r}")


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
# docs/model.md#sampled-data-stepping: the fixed-step integrators
# ---------------------------------------------------------------------------

def integrate(f: Callable, q: np.ndarray, qd: np.ndarray, t0: float, h: float,
              substeps: int, integrator: str):
    """Integrate q̈ = f(t, q, q̇) over [t0, t0 + h] in ``substeps`` equal steps
    δ = h / substeps.  Sub-step j starts at s = t0 + j δ; RK4 evaluates f at
    s, s + δ/2, s + δ/2, s + δ, the Euler schemes at s.  Used for the agents'
    plants and for a master arm alike."""
    dl = h / substeps
    for j in range(substeps):
        s = t0 + j * dl
        if integrator == "rk4":
            k1q, k1v = qd, f(s, q, qd)
            k2q, k2v = (qd + 0.5 * dl * k1v,
                        f(s + 0.5 * dl, q + 0.5 * dl * k1q, qd + 0.5 * dl * k1v))
            k3q, k3v = (qd + 0.5 * dl * k2v,
                        f(s + 0.5 * dl, q + 0.5 * dl * k2q, qd + 0.5 * dl * k2v))
            k4q, k4v = qd + dl * k3v, f(s + dl, q + dl * k3q, qd + dl * k3v)
            q = q + dl / 6.0 * (k1q + 2.0 * k2q + 2.0 * k3q + k4q)
            qd = qd + dl / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v)
        elif integrator == "semi-implicit-euler":
            qd = qd + dl * f(s, q, qd)
            q = q + dl * qd
        else:  # euler: both from the old values
            q, qd = q + dl * qd, qd + dl * f(s, q, qd)
    return q, qd


# ---------------------------------------------------------------------------
# docs/model.md#master-arm: a manipulator as the leader (master arm)
# ---------------------------------------------------------------------------

SERVOS = ("continuous", "sampled")


def _vector(x, m: int, where: str) -> np.ndarray:
    z = np.asarray(x, dtype=float)
    if z.shape != (m,) or not np.all(np.isfinite(z)):
        raise ValueError(f"{where}: need {m} finite numbers (one per joint)")
    return z


def _check_keys(spec: dict, allowed: Sequence[str], where: str):
    if not isinstance(spec, dict):
        raise ValueError(f"{where}: expected an object")
    unknown = sorted(set(spec) - set(allowed))
    if unknown:
        raise ValueError(f"{where}: unknown key(s) {unknown}, expected one of "
                         f"{', '.join(allowed)}")


@dataclass(frozen=True)
class TrackDrive:
    """Computed torque onto an analytic reference (q_r, q̇_r, q̈_r)(t):
    τ0 = H0(q0) (q̈_r + kd (q̇_r − q̇0) + kp (q_r − q0)) + C0(q0, q̇0) q̇0 + g0(q0)."""

    reference: object
    kp: float
    kd: float

    def __call__(self, arm: Planar2, t: float, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        qr, vr, ar = self.reference.state(t)
        return arm.inverse(q, qd, ar + self.kd * (vr - qd) + self.kp * (qr - q))


@dataclass(frozen=True)
class TorqueDrive:
    """Open loop: τ0(t) = offset + amplitude ⊙ sin(2π f t + phase)."""

    offset: np.ndarray
    amplitude: np.ndarray
    frequency: float
    phase: np.ndarray

    def __call__(self, arm: Planar2, t: float, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        return self.offset + self.amplitude * np.sin(2.0 * math.pi * self.frequency * t
                                                     + self.phase)


class MasterArm:
    """A manipulator as the leader (docs/model.md#master-arm): H0 q̈0 + C0 q̇0 + g0 = τ0 with
    x0 = q0, v0 = q̇0 and a0 the forward dynamics at the torque of the drive.

    servo ``continuous``: τ0 is evaluated at every integrator stage from the
    stage's time and master state; ``sampled``: τ0 is computed at t_k from the
    state at t_k and held over [t_k, t_{k+1}).  Either way a0(t) at a sampling
    instant is H0⁻¹ (τ0(t, q0, q̇0) − C0 q̇0 − g0) with τ0 evaluated there.
    The master is integrated with the agents' scheme and sub-steps, on its own
    (the agents do not act on it)."""

    def __init__(self, arm: Planar2, q: np.ndarray, qd: np.ndarray, drive, servo: str):
        self.arm = arm
        self.q_init = np.asarray(q, dtype=float)
        self.qd_init = np.asarray(qd, dtype=float)
        self.drive = drive
        if servo not in SERVOS:
            raise ValueError(f"leader.drive.servo: expected one of {', '.join(SERVOS)}, "
                             f"got {servo!r}")
        self.servo = servo

    def torque(self, t: float, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """τ0 as the drive computes it at time t from the master state (q, q̇)."""
        return self.drive(self.arm, t, q, qd)

    def acceleration(self, t: float, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """a0 = q̈0 at a sampling instant t, τ0 evaluated at (t, q, q̇)."""
        return self.arm.forward(q, qd, self.torque(t, q, qd))

    def advance(self, t0: float, q: np.ndarray, qd: np.ndarray, h: float, substeps: int,
                integrator: str):
        """(q0, q̇0) at t0 + h from (q0, q̇0) at the sampling instant t0."""
        if self.servo == "sampled":
            tau = self.torque(t0, q, qd)          # held over the period
            f = lambda t_, q_, qd_: self.arm.forward(q_, qd_, tau)
        else:
            f = lambda t_, q_, qd_: self.arm.forward(q_, qd_, self.torque(t_, q_, qd_))
        return integrate(f, q, qd, t0, h, substeps, integrator)


def make_master(spec: dict, m: int, where: str = "leader") -> MasterArm:
    """Parse ``{"type": "arm", "arm": ARM, "initial": {"q", "qd"?}, "drive": DRIVE}``
    (docs/model.md#master-arm).  ARM: planar2 only here; it must have the team's m joints."""
    _check_keys(spec, ("type", "arm", "initial", "drive"), where)
    for key in ("arm", "initial", "drive"):
        if key not in spec:
            raise ValueError(f"{where}.{key}: missing")
    arm = make_model(spec["arm"], f"{where}.arm")
    if arm.dof != m:
        raise ValueError(f"{where}.arm: has {arm.dof} joints, the team {m}")
    init = spec["initial"]
    _check_keys(init, ("q", "qd"), f"{where}.initial")
    if "q" not in init:
        raise ValueError(f"{where}.initial.q: missing")
    q = _vector(init["q"], m, f"{where}.initial.q")
    qd = _vector(init.get("qd", [0.0] * m), m, f"{where}.initial.qd")

    drive, w = spec["drive"], f"{where}.drive"
    kind = drive.get("type") if isinstance(drive, dict) else None
    if kind == "track":
        _check_keys(drive, ("type", "reference", "kp", "kd", "servo"), w)
        for key in ("reference", "kp", "kd"):
            if key not in drive:
                raise ValueError(f"{w}.{key}: missing")
        ref = drive["reference"]
        if not isinstance(ref, dict):
            raise ValueError(f"{w}.reference: expected an analytic leader object")
        reference = make_leader(ref, f"{w}.reference")
        x_r = reference.state(0.0)[0]
        if x_r.shape != (m,):
            raise ValueError(f"{w}.reference: has {x_r.shape[0]} axes, the team {m}")
        kp, kd = _number(drive["kp"], f"{w}.kp"), _number(drive["kd"], f"{w}.kd")
        if kp <= 0 or kd <= 0:
            raise ValueError(f"{w}.kp, {w}.kd: must be > 0")
        law = TrackDrive(reference, kp, kd)
    elif kind == "torque":
        _check_keys(drive, ("type", "offset", "amplitude", "frequency", "phase", "servo"), w)
        for key in ("amplitude", "frequency"):
            if key not in drive:
                raise ValueError(f"{w}.{key}: missing")
        law = TorqueDrive(_vector(drive.get("offset", [0.0] * m), m, f"{w}.offset"),
                          _vector(drive["amplitude"], m, f"{w}.amplitude"),
                          _number(drive["frequency"], f"{w}.frequency"),
                          _vector(drive.get("phase", [0.0] * m), m, f"{w}.phase"))
    else:
        raise ValueError(f"{w}.type: expected 'track' or 'torque', got {kind!r}")
    return MasterArm(arm, q, qd, law, drive.get("servo", "continuous"))


# ---------------------------------------------------------------------------
# Scenario: everything needed to step the closed loop
# ---------------------------------------------------------------------------

@dataclass
class State:
    """Closed-loop state at t_k: joint angles q, rates qd, estimates a; (n, m).

    With a master arm as the leader (docs/model.md#master-arm) also the master's q0, q̇0, (m,):
    None means "not set yet", i.e. the scenario's leader.initial at t = 0."""

    q: np.ndarray
    qd: np.ndarray
    a: np.ndarray
    q0: np.ndarray | None = None
    qd0: np.ndarray | None = None

    def copy(self) -> "State":
        cp = lambda z: None if z is None else z.copy()
        return State(self.q.copy(), self.qd.copy(), self.a.copy(), cp(self.q0), cp(self.qd0))


@dataclass(frozen=True)
class Packet:
    """What agent j sends its neighbours at a sampling instant t_k: its state
    and the formation offset it has in force at t_k; each (n, m), row j."""

    q: np.ndarray
    qd: np.ndarray
    a: np.ndarray
    eta: np.ndarray


class DelayLine:
    """The network's delay of d periods: push the packet sampled at t_k (k = 0,
    1, ... in order) and get back the one sampled at t_max(k-d, 0)."""

    def __init__(self, d: int):
        self.d = int(d)
        self.buf: deque = deque(maxlen=self.d + 1)

    def push(self, packet: Packet) -> Packet:
        self.buf.append(packet)
        # holds the packets of k-d..k once k >= d, of 0..k before: the oldest
        # is t_max(k-d, 0)'s either way
        return self.buf[0]


@dataclass(frozen=True)
class Disturbance:
    """d_i(t) = A ⊙ sin(2π f t + i φ), added to τ_i inside the plant."""

    amplitude: np.ndarray   # (m,)
    frequency: float        # Hz
    phase_step: float       # rad per agent index

    def __call__(self, t: float, n: int) -> np.ndarray:
        phase = np.arange(n, dtype=float)[:, None] * self.phase_step     # (n, 1)
        return self.amplitude * np.sin(2.0 * math.pi * self.frequency * t + phase)


IMPERFECTION_KEYS = ("plant", "torque_limit", "disturbance", "noise", "delay", "packet_loss")


def _number(x, where: str) -> float:
    if isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x):
        raise ValueError(f"{where}: expected a finite number, got {x!r}")
    return float(x)


def _not_modelled(where: str, what: str):
    return NotImplementedError(
        f"{where}: {what} is not modelled by the reference model (it is random, drawn "
        f"from keyed streams; mms checks it by statistics); only 0 is accepted here")


@dataclass
class Imperfections:
    """The scenario's optional ``imperfections`` (an imperfect plant and network).

    plant        the true arm the plant integrates (None: the nominal arm)
    torque_limit τmax, (m,) or (n, m), or None
    disturbance  a Disturbance or None
    delay        d ≥ 0 periods

    Random imperfections (``noise``, ``packet_loss``, ``plant.mismatch``) are
    rejected unless neutral: the reference does not model them.
    """

    plant: Planar2 | None = None
    torque_limit: np.ndarray | None = None
    disturbance: Disturbance | None = None
    delay: int = 0

    @classmethod
    def parse(cls, spec, n: int, m: int) -> "Imperfections":
        where = "imperfections"
        if spec is None:
            return cls()
        _check_keys(spec, IMPERFECTION_KEYS, where)
        out = cls()

        plant = spec.get("plant")
        if plant is not None:
            if not isinstance(plant, dict):
                raise ValueError(f"{where}.plant: expected an object")
            unknown = sorted(set(plant) - {"arm", "arms", "mismatch"})
            if unknown:
                raise ValueError(f"{where}.plant: unknown key(s) {unknown}, "
                                 f"expected one of arm, arms, mismatch")
            mismatch = plant.get("mismatch")
            if mismatch is not None:
                rel = mismatch.get("relative") if isinstance(mismatch, dict) else mismatch
                if _number(rel, f"{where}.plant.mismatch.relative") != 0.0:
                    raise _not_modelled(f"{where}.plant.mismatch.relative",
                                        "model mismatch (a random per-run perturbation)")
            if plant.get("arm") is not None or plant.get("arms") is not None:
                out.plant = make_arms(plant, n, f"{where}.plant")

        lim = spec.get("torque_limit")
        if lim is not None:
            L = np.asarray(lim, dtype=float)
            if L.shape not in ((m,), (n, m)):
                raise ValueError(f"{where}.torque_limit: need {m} numbers (one per joint) "
                                 f"or {n} such lists (one per agent), got shape {L.shape}")
            if not np.all(np.isfinite(L)) or np.any(L <= 0):
                raise ValueError(f"{where}.torque_limit: every limit must be finite and > 0")
            out.torque_limit = L

        dist = spec.get("disturbance")
        if dist is not None:
            w = f"{where}.disturbance"
            if not isinstance(dist, dict) or dist.get("type") != "sinusoid":
                raise ValueError(f"{w}.type: expected 'sinusoid'")
            unknown = sorted(set(dist) - {"type", "amplitude", "frequency", "phase_step"})
            if unknown:
                raise ValueError(f"{w}: unknown key(s) {unknown}")
            A = np.asarray(dist["amplitude"], dtype=float)
            if A.shape != (m,) or not np.all(np.isfinite(A)):
                raise ValueError(f"{w}.amplitude: need {m} finite numbers (one per joint)")
            out.disturbance = Disturbance(A, _number(dist["frequency"], f"{w}.frequency"),
                                          _number(dist.get("phase_step", 0.0),
                                                  f"{w}.phase_step"))

        noise = spec.get("noise")
        if noise is not None:
            if not isinstance(noise, dict):
                raise ValueError(f"{where}.noise: expected an object")
            for key in noise:
                if key not in ("q", "qd"):
                    raise ValueError(f"{where}.noise: unknown key {key!r}")
                if _number(noise[key], f"{where}.noise.{key}") != 0.0:
                    raise _not_modelled(f"{where}.noise.{key}", "measurement noise")

        loss = spec.get("packet_loss")
        if loss is not None and _number(loss, f"{where}.packet_loss") != 0.0:
            raise _not_modelled(f"{where}.packet_loss", "packet loss")

        delay = spec.get("delay")
        if delay is not None:
            dv = _number(delay, f"{where}.delay")
            if dv != int(dv) or dv < 0:
                raise ValueError(f"{where}.delay: expected an integer >= 0 (periods), "
                                 f"got {delay!r}")
            out.delay = int(dv)
        return out


INTEGRATORS = ("rk4", "semi-implicit-euler", "euler")
DISCRETIZATIONS = ("explicit", "implicit-local")
METRICS = ("formation", "centroid", "velocity", "estimator", "tracking")


class Scenario:
    """A parsed scenario (docs/scenario.md) and the closed loop it defines (docs/model.md#control-law, #discretisations)."""

    def __init__(self, spec: dict):
        agents = spec["agents"]
        self.n = int(agents["count"])
        # the nominal arm, the controller's model (docs/scenario.md, agents)
        self.model = make_arms(agents, self.n, "agents")
        self.m = self.model.dof
        lead = spec["leader"]
        if isinstance(lead, dict) and lead.get("type") == "arm":
            self.leader = make_master(lead, self.m)        # docs/model.md#master-arm
        else:
            self.leader = make_leader(lead)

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

        self.imperfections = Imperfections.parse(spec.get("imperfections"), self.n, self.m)
        # the true arm the plant integrates: the nominal one unless given
        self.plant = self.imperfections.plant or self.model

    @property
    def master(self) -> MasterArm | None:
        """The master arm if the leader is one (docs/model.md#master-arm), else None."""
        return self.leader if isinstance(self.leader, MasterArm) else None

    def with_master(self, st: State) -> State:
        """st with the master's initial state filled in if it has none (t = 0)."""
        if self.master is None or st.q0 is not None:
            return st
        return State(st.q, st.qd, st.a, self.master.q_init.copy(), self.master.qd_init.copy())

    def leader_state(self, t: float, st: State | None = None):
        """(x0, v0, a0) at the sampling instant t: the analytic leader's, or the
        master's (q0, q̇0, a0) carried by st (docs/model.md#master-arm)."""
        master = self.master
        if master is None:
            return self.leader.state(t)
        if st is None or st.q0 is None:
            if t != 0.0:
                raise ValueError("a master leader's state at t > 0 must come with the State")
            q0, qd0 = master.q_init, master.qd_init
        else:
            q0, qd0 = st.q0, st.qd0
        return q0, qd0, master.acceleration(t, q0, qd0)

    def advance_master(self, k: int, st: State):
        """The master's (q0, q̇0) at t_{k+1} from st at t_k (None, None without one)."""
        master = self.master
        if master is None:
            return None, None
        st = self.with_master(st)
        return master.advance(self.time(k), st.q0, st.qd0, self.h, self.substeps,
                              self.integrator)

    # -- time ---------------------------------------------------------------

    def time(self, k: int) -> float:
        """t_k = k·h, by multiplication (docs/model.md#sampled-data-stepping)."""
        return k * self.h

    def default_periods(self) -> int:
        return int(round(self.duration / self.h))

    # -- docs/model.md#control-law: the distributed control law --------------------------------

    def packet(self, t: float, st: State) -> Packet:
        """The packets every agent sends at t: (q, q̇, a) and the formation in force at t."""
        return Packet(st.q, st.qd, st.a, self.formations.at(t, self.h))

    def errors_of_consensus(self, t: float, st: State, nbr: Packet | None = None):
        """(s_q, s_v, s_a), each (n, m), with graph, formation, leader at t.

        Agent i's own terms use st and the formation at t; its neighbours' use
        the packets ``nbr`` (default: the current ones, no delay).  A master
        leader's (x0, v0, a0) = (q0, q̇0, a0) of st (docs/model.md#master-arm)."""
        topo = self.graph.at(t, self.h)
        eta = self.formations.at(t, self.h)
        x0, v0, a0 = self.leader_state(t, st)
        W, p = topo.W, topo.p[:, None]
        if nbr is None:
            nbr = Packet(st.q, st.qd, st.a, eta)

        def disagreement(z_own, z_nbr):
            # Σ_j w_ij (z_i − z_j), as written in docs/model.md#control-law
            return np.einsum("ij,ijk->ik", W, z_own[:, None, :] - z_nbr[None, :, :])

        e = st.q - eta
        s_q = disagreement(e, nbr.q - nbr.eta) + p * (e - x0)
        s_v = disagreement(st.qd, nbr.qd) + p * (st.qd - v0)
        s_a = disagreement(st.a, nbr.a) + p * (st.a - a0)
        return s_q, s_v, s_a

    def control(self, k: int, st: State, nbr: Packet | None = None):
        """The law's torque τ (n, m) and next estimates a⁺ (n, m) from the state
        at t_k and the neighbours' packets ``nbr`` (default: current).  τ is
        before any torque limit (see ``applied_torque``)."""
        t, h, beta = self.time(k), self.h, self.beta
        s_q, s_v, s_a = self.errors_of_consensus(t, st, nbr)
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

    def applied_torque(self, tau: np.ndarray) -> np.ndarray:
        """The torque the plant receives: τ clipped to [−τmax, τmax] per joint
        (imperfections.torque_limit); the law's τ itself without a limit."""
        lim = self.imperfections.torque_limit
        return tau if lim is None else np.clip(tau, -lim, lim)

    def integrate_plant(self, q: np.ndarray, qd: np.ndarray, tau: np.ndarray,
                        t0: float = 0.0):
        """Integrate (q, q̇) of the true arm over one period [t0, t0 + h] with τ
        held, in `substeps` steps; the disturbance d(t), if any, is added to τ
        at each stage's own time (sub-step j starts at s = t0 + j δ; the RK4
        stages are at s, s + δ/2, s + δ/2, s + δ, the Euler schemes' at s)."""
        dist, n = self.imperfections.disturbance, q.shape[0]
        if dist is None:
            f = lambda t_, q_, qd_: self.plant.forward(q_, qd_, tau)
        else:
            f = lambda t_, q_, qd_: self.plant.forward(q_, qd_, tau + dist(t_, n))
        return integrate(f, q, qd, t0, self.h, self.substeps, self.integrator)

    def step(self, k: int, st: State, nbr: Packet | None = None) -> State:
        """Advance the closed loop from t_k to t_{k+1}; ``nbr`` are the
        neighbours' packets in use at t_k (default: current, no delay)."""
        tau, a_next = self.control(k, st, nbr)
        q, qd = self.integrate_plant(st.q, st.qd, self.applied_torque(tau), self.time(k))
        q0, qd0 = self.advance_master(k, st)
        return State(q, qd, a_next, q0, qd0)

    def simulate(self, st: State, periods: int,
                 record: Callable[[int, float, State], None] | None = None) -> State:
        """Run `periods` periods from t_0 = 0.  `record(k, t_k, state)` is called
        after every period (k = 1..periods), as errors are recorded at t_{k+1}.

        Per period k: every agent samples its packet (q, q̇, a, η in force at
        t_k) and sends it into the network; the packets delivered at t_k are
        those sampled at t_max(k−d, 0); the law runs with the agent's own
        current values and the delivered neighbours' packets; the plant gets
        the clipped torque.  A master leader (docs/model.md#master-arm) is integrated alongside,
        from its leader.initial unless st carries its state."""
        st = self.with_master(st.copy())
        line = DelayLine(self.imperfections.delay)
        for k in range(periods):
            nbr = line.push(self.packet(self.time(k), st))
            st = self.step(k, st, nbr)
            if record is not None:
                record(k + 1, self.time(k + 1), st)
        return st

    # -- docs/model.md#errors-and-settle-times: metrics ----------------------------------------------------

    def metrics(self, t: float, st: State) -> dict:
        """The five errors at t, with the formation in force at t."""
        eta = self.formations.at(t, self.h)
        x0, v0, a0 = self.leader_state(t, st)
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
# docs/model.md#master-arm: the master's own trajectory and its measured jerk
# ---------------------------------------------------------------------------

def master_run(sc: Scenario, periods: int) -> dict:
    """The master leader alone over ``periods`` periods from leader.initial
    (it does not depend on the agents): arrays over the sampling instants
    k = 0..periods of t_k, q0, q̇0, a0 and τ0 (the torque evaluated at t_k
    from the state at t_k; for a sampled servo the one held from t_k on)."""
    master = sc.master
    if master is None:
        raise ValueError("master_run: the scenario's leader is not an arm")
    q, qd = master.q_init.copy(), master.qd_init.copy()
    out = {key: [] for key in ("t", "q", "qd", "a", "tau")}
    for k in range(periods + 1):
        t = sc.time(k)
        tau = master.torque(t, q, qd)
        out["t"].append(t)
        out["q"].append(q)
        out["qd"].append(qd)
        out["tau"].append(tau)
        out["a"].append(master.arm.forward(q, qd, tau))
        if k < periods:
            q, qd = master.advance(t, q, qd, sc.h, sc.substeps, sc.integrator)
    return {key: np.array(v) for key, v in out.items()}


def master_jerk(sc: Scenario, periods: int | None = None, traj: dict | None = None):
    """The master's measured jerk per period, docs/model.md#master-arm: for k = 0..N−1,
    j_k = ‖a0(t_{k+1}) − a0(t_k)‖ / h.  Returns (t_k, j_k) as arrays;
    max_k j_k is the value reported against β.  ``traj``: a master_run result
    to reuse."""
    if traj is None:
        traj = master_run(sc, sc.default_periods() if periods is None else periods)
    jerk = np.linalg.norm(np.diff(traj["a"], axis=0), axis=-1) / sc.h
    return traj["t"][:-1], jerk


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


def run(spec: dict, initial: dict, periods: int | None = None,
        record: Callable[[int, float, State], None] | None = None) -> dict:
    """Simulate and return the FINAL.json object (with a master leader also
    its final "leader": {q, qd, a, tau}).  ``record`` as for Scenario.simulate."""
    sc = Scenario(spec)
    st = load_state(initial, sc.n, sc.m)
    N = sc.default_periods() if periods is None else int(periods)
    st = sc.simulate(st, N, record)
    t = sc.time(N)
    out = {"t": t, "q": st.q.tolist(), "qd": st.qd.tolist(), "a": st.a.tolist(),
           "errors": sc.metrics(t, st)}
    if sc.master is not None:
        x0, v0, a0 = sc.leader_state(t, st)
        out["leader"] = {"q": x0.tolist(), "qd": v0.tolist(), "a": a0.tolist(),
                         "tau": sc.master.torque(t, x0, v0).tolist()}
    return out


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
