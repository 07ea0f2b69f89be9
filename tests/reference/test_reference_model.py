"""Tests of the NumPy reference model on its own (docs/model.md), against facts
that do not depend on the model's own arithmetic: the structure of the arm
dynamics, finite differences, the interval rule and the closed loop settling.

Run:  python -m pytest tests/reference/test_reference_model.py
"""

import copy
import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import reference_model as rm  # noqa: E402

SQ3 = math.sqrt(3.0)

# The paper scenario of docs/scenario.md, written out here (scenarios/paper.json may not
# exist yet, and the tests should not depend on it).
PAPER = {
    "name": "paper",
    "agents": {
        "count": 6,
        "model": {"type": "planar2", "m1": 1.0, "m2": 1.0, "l1": 1.0, "l2": 1.0,
                  "lc1": 0.5, "lc2": 0.5, "i1": 1.0 / 12.0, "i2": 1.0 / 12.0, "g": 9.81},
    },
    "graph": {"edges": [[0, 2, 1.0], [0, 3, 1.0], [4, 5, 1.0]], "pinning": [1, 1, 0, 0, 1, 0]},
    "leader": {"type": "circle", "radius": 30.0, "omega": 0.05 * math.pi},
    "formations": [
        {"until": 15.0, "offsets": [[1, SQ3], [2, 0], [1, -SQ3], [-1, -SQ3], [-2, 0], [-1, SQ3]]},
        {"until": 35.0, "offsets": [[2, SQ3], [2, 0], [2, -SQ3], [-2, -SQ3], [-2, 0], [-2, SQ3]]},
        {"offsets": [[2 / 3, SQ3 / 2], [8 / 3, 0], [2 / 3, -SQ3 / 2], [-4 / 3, -SQ3],
                     [-4 / 3, 0], [-4 / 3, SQ3]]},
    ],
    "controller": {"alpha1": 0.2, "beta": 4.0,
                   "phi": {"type": "linear", "gain": 100.0},
                   "psi": {"type": "linear", "gain": 100.0}},
    "simulation": {"dt": 0.01, "duration": 50.0, "integrator": "rk4", "substeps": 1,
                   "discretization": "explicit"},
    "initial": {"q": {"uniform": [-6, 6]}, "qd": {"uniform": [-6, 6]}, "a": {"uniform": [-6, 6]}},
    "settle": {"formation": 0.05, "centroid": 0.05, "velocity": 0.05, "estimator": 0.05,
               "tracking": 0.05},
    "sweep": {"runs": 1000, "seed": 1},
}

ARM = rm.make_model(PAPER["agents"]["model"])


def random_state(rng, n=6, m=2):
    return rm.State(*(rng.uniform(-6.0, 6.0, (n, m)) for _ in range(3)))


# --- docs/model.md#agents: the arm ---------------------------------------------------------

def test_inertia_symmetric_positive_definite():
    rng = np.random.default_rng(1)
    q = rng.uniform(-10, 10, (1000, 2))
    H = ARM.H(q)
    assert np.array_equal(H, np.swapaxes(H, -1, -2))
    assert np.all(np.linalg.eigvalsh(H) > 0)


def test_hdot_minus_2c_skew_symmetric():
    rng = np.random.default_rng(2)
    eps = 1e-6
    for _ in range(200):
        q, qd = rng.uniform(-6, 6, 2), rng.uniform(-6, 6, 2)
        Hdot = (ARM.H(q + eps * qd) - ARM.H(q - eps * qd)) / (2 * eps)
        N = Hdot - 2.0 * ARM.C(q, qd)
        assert np.max(np.abs(N + N.T)) < 1e-7 * (1 + np.max(np.abs(N)))
        # not vacuous: Ḣ itself is nonzero whenever sin q2 · q̇2 is
        if abs(math.sin(q[1]) * qd[1]) > 1e-2:
            assert np.max(np.abs(Hdot)) > 1e-3


def test_forward_dynamics_inverts_inverse_dynamics():
    rng = np.random.default_rng(3)
    q, qd, qdd = (rng.uniform(-6, 6, (500, 2)) for _ in range(3))
    tau = ARM.inverse(q, qd, qdd)
    assert np.allclose(ARM.forward(q, qd, tau), qdd, rtol=0, atol=1e-12)
    # and against numpy's general solver
    b = tau - np.einsum("...ij,...j->...i", ARM.C(q, qd), qd) - ARM.gravity(q)
    assert np.allclose(np.linalg.solve(ARM.H(q), b[..., None])[..., 0], qdd, atol=1e-12)


def test_gravity_is_gradient_of_potential():
    # U = (m1 lc1 + m2 l1) g sin q1 + m2 lc2 g sin(q1+q2) for angles from the horizontal
    p = PAPER["agents"]["model"]
    U = lambda q: ((p["m1"] * p["lc1"] + p["m2"] * p["l1"]) * p["g"] * math.sin(q[0])
                   + p["m2"] * p["lc2"] * p["g"] * math.sin(q[0] + q[1]))
    rng = np.random.default_rng(4)
    eps = 1e-6
    for _ in range(50):
        q = rng.uniform(-6, 6, 2)
        grad = [(U(q + eps * e) - U(q - eps * e)) / (2 * eps) for e in np.eye(2)]
        assert np.allclose(ARM.gravity(q), grad, atol=1e-7)


# --- docs/model.md#leader: leaders -----------------------------------------------------------

LEADERS = [
    {"type": "circle", "radius": 30.0, "omega": 0.05 * math.pi},
    {"type": "circle", "radius": 2.0, "omega": -1.3, "center": [0.5, -1.0]},
    {"type": "constant", "position": [1.0, -2.0]},
    {"type": "polynomial", "coefficients": [[1.0, 0.5, -0.25, 0.125], [0.0, 2.0]]},
]


@pytest.mark.parametrize("spec", LEADERS, ids=lambda s: s["type"])
def test_leader_derivatives_match_finite_differences(spec):
    L = rm.make_leader(spec)
    eps = 1e-5
    for t in (0.0, 0.7, 3.3, 17.0):
        x_p, v_p, a_p = L.state(t + eps)
        x_m, v_m, a_m = L.state(t - eps)
        _, v, a = L.state(t)
        scale = 1 + np.max(np.abs(L.state(t)[0]))
        assert np.allclose((x_p - x_m) / (2 * eps), v, atol=1e-7 * scale)
        assert np.allclose((v_p - v_m) / (2 * eps), a, atol=1e-7 * scale)
        assert np.allclose((a_p - a_m) / (2 * eps), L.jerk(t), atol=1e-7 * scale)


def test_paper_leader_values():
    L = rm.make_leader(PAPER["leader"])
    x0, _, _ = L.state(0.0)
    assert np.allclose(x0, [30.0, 0.0])
    # sup ‖ȧ0‖ = R ω³ ≈ 0.1163 (docs/model.md#leader)
    assert np.linalg.norm(L.jerk(1.234)) == pytest.approx(30 * (0.05 * math.pi) ** 3)
    assert 30 * (0.05 * math.pi) ** 3 == pytest.approx(0.1163, abs=1e-4)


# --- docs/model.md#graph-and-pinning: graph -----------------------------------------------------------------

def test_paper_graph_spectrum():
    sc = rm.Scenario(PAPER)
    topo = sc.graph.at(0.0, sc.h)
    M = topo.laplacian() + np.diag(topo.p)
    eig = np.sort(np.linalg.eigvalsh(M))
    assert np.allclose(eig, [0.268, 0.382, 1, 1, 2.618, 3.732], atol=1e-3)
    assert np.array_equal(topo.d, [3, 1, 1, 1, 2, 1])


# --- docs/model.md#sampled-data-stepping: interval rule -------------------------------------------------------

def test_interval_rule():
    sc = rm.Scenario(PAPER)
    h = sc.h
    assert sc.formations.index(1500 * 0.01, h) == 1
    assert sc.formations.index(sc.time(1500), h) == 1
    assert sc.formations.index(sc.time(1499), h) == 0
    assert sc.formations.index(sc.time(3500), h) == 2
    assert sc.formations.index(sc.time(5000), h) == 2
    assert sc.formations.index(0.0, h) == 0
    # a time a hair (< 1e-9 h) before the boundary already belongs to the next piece
    assert sc.formations.index(15.0 - 0.5e-9 * h, h) == 1
    assert sc.formations.index(15.0 - 2e-9 * h, h) == 0
    # time is k*h by multiplication, never by accumulation
    assert sc.time(1500) == 1500 * 0.01


def test_switching_graph_schedule():
    spec = copy.deepcopy(PAPER)
    spec["graph"] = [
        {"until": 1.0, "edges": [[0, 1]], "pinning": [1, 0, 0, 0, 0, 0]},
        {"edges": [[0, 1, 2.0], [1, 2]], "pinning": [0, 1, 0, 0, 0, 0]},
    ]
    sc = rm.Scenario(spec)
    g0, g1 = sc.graph.at(sc.time(99), sc.h), sc.graph.at(sc.time(100), sc.h)
    assert g0.W[0, 1] == 1.0 and g0.p[0] == 1.0
    assert g1.W[1, 0] == 2.0 and g1.W[2, 1] == 1.0 and g1.p[1] == 1.0


# --- docs/model.md#control-law, #discretisations: nonlinearities and the implicit root ------------------------------

def test_sig_and_sign_of_zero():
    z = np.array([-8.0, -0.0, 0.0, 8.0])
    assert np.array_equal(rm.sig(z, 1 / 3), [-2.0, 0.0, 0.0, 2.0])
    assert np.array_equal(np.sign(z), [-1, 0, 0, 1])


@pytest.mark.parametrize("kind", ["linear", "tanh", "sat"])
def test_implicit_root_solves_its_equation(kind):
    rng = np.random.default_rng(5)
    psi = rm.Gain(kind, 100.0)
    alpha2 = 2 * 0.2 / 1.2
    N = 20000
    # |r| from 1e-80 to 1e4 (below ~1e-100, x ~ r³ underflows), c = h d from 1e-6 to 100
    r = rng.choice([-1.0, 1.0], N) * 10.0 ** rng.uniform(-80, 4, N)
    c = 10.0 ** rng.uniform(-6, 2, N)
    x = rm.solve_velocity_root(r, c, psi, alpha2)
    lhs = x + c * psi(rm.sig(x, alpha2))
    assert np.max(np.abs(lhs - r) / np.abs(r)) <= 1e-12
    assert np.all(np.sign(x) == np.sign(r))
    assert np.all(np.abs(x) <= np.abs(r))
    # degenerate cases: r = 0 gives 0, c = 0 gives x = r
    assert np.array_equal(rm.solve_velocity_root(np.zeros(3), np.ones(3), psi, alpha2), np.zeros(3))
    assert np.array_equal(rm.solve_velocity_root(r[:5], 0.0, psi, alpha2), r[:5])


def test_implicit_root_uniqueness_by_monotonicity():
    # left side is strictly increasing: a root found for r1 < r2 satisfies x1 < x2
    psi = rm.Gain("linear", 100.0)
    r = np.linspace(-5, 5, 1001)
    x = rm.solve_velocity_root(r, 0.03, psi, 1 / 3)
    assert np.all(np.diff(x) > 0)


# --- docs/model.md#control-law, #discretisations: the closed loop ---------------------------------------------------

def test_exact_inverse_dynamics_gives_reference_acceleration():
    # at t_k the plant's acceleration equals q̈_r (exact inverse dynamics)
    sc = rm.Scenario(PAPER)
    st = random_state(np.random.default_rng(6))
    tau, _ = sc.control(0, st)
    s_q, s_v, _ = sc.errors_of_consensus(0.0, st)
    qdd_r = st.a - 100 * rm.sig(s_q, 0.2) - 100 * rm.sig(s_v, 1 / 3)
    assert np.allclose(ARM.forward(st.q, st.qd, tau), qdd_r, atol=1e-9)


def test_explicit_estimator_step():
    sc = rm.Scenario(PAPER)
    st = random_state(np.random.default_rng(7))
    _, a_next = sc.control(0, st)
    _, _, s_a = sc.errors_of_consensus(0.0, st)
    assert np.array_equal(a_next, st.a - 0.01 * 4.0 * np.sign(s_a))
    # agent 1 (pinned, no neighbours): s_a = a_1 - a0
    _, _, a0 = sc.leader.state(0.0)
    assert np.allclose(s_a[1], st.a[1] - a0)


def test_implicit_estimator_is_exact_for_single_pinned_agent():
    # agent 1 has d = 1: a⁺ = a − hβ clamp((a − a0)/(hβ)): lands on a0 when close
    spec = copy.deepcopy(PAPER)
    spec["simulation"]["discretization"] = "implicit-local"
    sc = rm.Scenario(spec)
    st = random_state(np.random.default_rng(8))
    _, _, a0 = sc.leader.state(0.0)
    st.a[1] = a0 + np.array([0.01, -0.5])
    _, a_next = sc.control(0, st)
    assert a_next[1, 0] == pytest.approx(a0[0], abs=1e-15)
    assert a_next[1, 1] == pytest.approx(st.a[1, 1] + 0.04, abs=1e-15)


@pytest.mark.parametrize("integrator", rm.INTEGRATORS)
def test_integrators_exact_on_uniform_motion(integrator):
    # without gravity, with q2 = q̇2 = 0 (so sin q2 = 0 and C = 0) and τ = 0 the
    # plant moves uniformly: every scheme gives q⁺ = q + h q̇, q̇⁺ = q̇
    spec = copy.deepcopy(PAPER)
    spec["agents"]["model"]["g"] = 0.0
    spec["simulation"]["integrator"] = integrator
    spec["simulation"]["substeps"] = 3
    sc = rm.Scenario(spec)
    q = np.zeros((6, 2))
    q[:, 0] = np.linspace(-1, 1, 6)
    qd = np.zeros((6, 2))
    qd[:, 0] = 0.7
    q2, qd2 = sc.integrate_plant(q, qd, np.zeros((6, 2)))
    assert np.allclose(qd2, qd, atol=1e-15)
    assert np.allclose(q2, q + 0.01 * qd, atol=1e-15)


@pytest.mark.parametrize("integrator,order", [("rk4", 4), ("semi-implicit-euler", 1),
                                              ("euler", 1)])
def test_integrator_convergence_order(integrator, order):
    # held torque, one period split into 1, 2, 4 ... substeps: error ~ δ^order
    spec = copy.deepcopy(PAPER)
    spec["simulation"]["integrator"] = integrator
    spec["simulation"]["dt"] = 0.2
    rng = np.random.default_rng(12)
    q, qd, tau = (rng.uniform(-2, 2, (6, 2)) for _ in range(3))

    def run(substeps):
        spec["simulation"]["substeps"] = substeps
        return rm.Scenario(spec).integrate_plant(q, qd, tau)[0]

    ref = rm.Scenario({**spec, "simulation": {**spec["simulation"], "integrator": "rk4",
                                               "substeps": 2000}}).integrate_plant(q, qd, tau)[0]
    errs = [np.max(np.abs(run(s) - ref)) for s in (8, 16, 32)]
    rates = [math.log2(errs[i] / errs[i + 1]) for i in range(2)]
    assert all(abs(r - order) < 0.3 for r in rates), rates


def test_implicit_local_formation_settles_on_paper_scenario():
    spec = copy.deepcopy(PAPER)
    spec["simulation"]["discretization"] = "implicit-local"
    sc = rm.Scenario(spec)
    st = random_state(np.random.default_rng(9))
    assert sc.metrics(0.0, st)["formation"] > 1.0
    st = sc.simulate(st, 1500)                         # t = 15 s
    t = sc.time(1500)
    # measured against F0, in force over [0, 15): settled
    eta0 = sc.formations.values[0]
    e = st.q - eta0
    e_F0 = np.max(np.linalg.norm(e - e.mean(axis=0), axis=1))
    assert e_F0 < 1e-2
    # at t = 15 itself F1 is in force (interval rule), so e_F jumps to ~1
    assert sc.metrics(t, st)["formation"] > 0.5
    m = sc.metrics(t, st)
    assert m["centroid"] < 1e-2 and m["velocity"] < 5e-2 and m["estimator"] < 5e-2


def test_metrics_definitions():
    sc = rm.Scenario(PAPER)
    st = random_state(np.random.default_rng(10))
    eta = sc.formations.values[0]
    x0, v0, a0 = sc.leader.state(0.0)
    # place the agents exactly in formation around the leader with its velocity
    st.q = eta + x0
    st.qd = np.tile(v0, (6, 1))
    st.a = np.tile(a0, (6, 1))
    m = sc.metrics(0.0, st)
    assert all(m[k] < 1e-12 for k in rm.METRICS)
    st.q[2] += [0.0, 3.0]
    m = sc.metrics(0.0, st)
    assert m["tracking"] == pytest.approx(3.0)
    assert m["centroid"] == pytest.approx(0.5)
    assert m["formation"] == pytest.approx(2.5)


# --- CLI ------------------------------------------------------------------------

def test_cli_round_trip(tmp_path):
    scen = tmp_path / "s.json"
    scen.write_text(json.dumps(PAPER))
    rng = np.random.default_rng(11)
    init = {k: rng.uniform(-6, 6, (6, 2)).tolist() for k in ("q", "qd", "a")}
    (tmp_path / "i.json").write_text(json.dumps(init))
    out = tmp_path / "f.json"
    subprocess.run([sys.executable, rm.__file__, str(scen), str(tmp_path / "i.json"),
                    "--periods", "7", "--set", "simulation.discretization=implicit-local",
                    "--out", str(out)], check=True)
    final = json.loads(out.read_text())
    assert final["t"] == 7 * 0.01
    spec = rm.apply_set(PAPER, "simulation.discretization=implicit-local")
    direct = rm.run(spec, init, 7)
    for k in ("q", "qd", "a"):
        assert final[k] == direct[k]           # bit for bit: repr round-trips
    assert set(final["errors"]) == set(rm.METRICS)
