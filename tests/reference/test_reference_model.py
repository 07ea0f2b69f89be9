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
    {"type": "sinusoid", "amplitude": [10.0, 5.0], "omega": [0.2, 0.3],
     "phase": [0.0, 0.5 * math.pi], "offset": [0.0, 1.0]},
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


# --- imperfections: an imperfect plant and network --------------------------------

def implicit_paper(imperfections=None, **simulation):
    spec = copy.deepcopy(PAPER)
    spec["simulation"]["discretization"] = "implicit-local"
    spec["simulation"].update(simulation)
    if imperfections is not None:
        spec["imperfections"] = imperfections
    return spec


def final_state(spec, periods, seed=13):
    st = random_state(np.random.default_rng(seed))
    return rm.Scenario(spec).simulate(st, periods)


def assert_same_run(x, y):
    for key in ("q", "qd", "a"):
        assert np.array_equal(getattr(x, key), getattr(y, key)), key


def test_delay_line_returns_the_packet_of_k_minus_d():
    for d in (0, 1, 2, 5):
        line = rm.DelayLine(d)
        assert [line.push(k) for k in range(12)] == [max(k - d, 0) for k in range(12)]


def test_delay_neighbours_packets_are_those_sampled_d_periods_ago():
    # d = 2, and a formation switch at t = 0.04 (k = 4) between sampling and use
    spec = implicit_paper({"delay": 2})
    spec["formations"][0]["until"] = 0.04
    sc = rm.Scenario(spec)
    eta0, eta1 = sc.formations.values[0], sc.formations.values[1]
    seen = {}
    step = sc.step

    def spy(k, st, nbr=None):
        seen[k] = (st.copy(), nbr)
        return step(k, st, nbr)

    sc.step = spy
    sc.simulate(random_state(np.random.default_rng(14)), 8)
    states = {k: seen[k][0] for k in seen}
    for k in range(8):
        src = states[max(k - 2, 0)]
        nbr = seen[k][1]
        assert np.array_equal(nbr.q, src.q) and np.array_equal(nbr.qd, src.qd)
        assert np.array_equal(nbr.a, src.a)
        assert np.array_equal(nbr.eta, sc.formations.at(sc.time(max(k - 2, 0)), sc.h))
    # k <= d: the packets of k = 0
    for k in (0, 1, 2):
        assert np.array_equal(seen[k][1].q, states[0].q)
    # k = 5: the neighbours' values of k = 3, with the offsets in force at t_3 (F0),
    # while agent 0's own offset is F1's; by hand for agent 0 (neighbours 2, 3, pinned)
    k, i = 5, 0
    own, old = states[5], states[3]
    assert np.array_equal(seen[5][1].eta, eta0)
    t = sc.time(k)
    x0, v0, a0 = sc.leader.state(t)
    e_i = own.q[i] - eta1[i]
    s_q = sum((e_i - (old.q[j] - eta0[j])) for j in (2, 3)) + (e_i - x0)
    s_v = sum((own.qd[i] - old.qd[j]) for j in (2, 3)) + (own.qd[i] - v0)
    s_a = sum((own.a[i] - old.a[j]) for j in (2, 3)) + (own.a[i] - a0)
    got = sc.errors_of_consensus(t, own, seen[5][1])
    for want, have in zip((s_q, s_v, s_a), got):
        assert np.allclose(have[i], want, rtol=0, atol=1e-12)
    # and the delay matters
    assert not np.allclose(got[0], sc.errors_of_consensus(t, own)[0])


def test_delay_zero_is_the_ideal_run_and_a_delay_changes_it():
    ideal = final_state(implicit_paper(), 60)
    assert_same_run(final_state(implicit_paper({"delay": 0}), 60), ideal)
    assert_same_run(final_state(implicit_paper({}), 60), ideal)
    delayed = final_state(implicit_paper({"delay": 3}), 60)
    assert not np.allclose(delayed.q, ideal.q)


def test_delayed_run_by_hand():
    # the same run stepped by hand from a stored history of states
    spec = implicit_paper({"delay": 3})
    sc = rm.Scenario(spec)
    states = [random_state(np.random.default_rng(15))]
    for k in range(40):
        j = max(k - 3, 0)
        nbr = rm.Packet(states[j].q, states[j].qd, states[j].a,
                        sc.formations.at(sc.time(j), sc.h))
        states.append(sc.step(k, states[k], nbr))
    assert_same_run(sc.simulate(states[0], 40), states[-1])


def law_torques(spec, periods, seed=13):
    """Max |τ| per joint of the law over a run, and the torques the plant received."""
    sc = rm.Scenario(spec)
    law, applied = [], []
    control, integrate = sc.control, sc.integrate_plant

    def spy_control(*args):
        tau, a_next = control(*args)
        law.append(tau)
        return tau, a_next

    def spy_integrate(q, qd, tau, t0=0.0):
        applied.append(tau)
        return integrate(q, qd, tau, t0)

    sc.control, sc.integrate_plant = spy_control, spy_integrate
    final = sc.simulate(random_state(np.random.default_rng(seed)), periods)
    return np.array(law), np.array(applied), final


def test_torque_limit_above_every_torque_changes_nothing():
    law, _, ideal = law_torques(implicit_paper(), 200)
    tau_max = np.abs(law).max(axis=(0, 1))
    assert np.all(tau_max > 10)      # the initial transient needs large torques
    per_joint = (tau_max * 1.0001).tolist()
    assert_same_run(final_state(implicit_paper({"torque_limit": per_joint}), 200), ideal)
    per_agent = [per_joint] * 6
    assert_same_run(final_state(implicit_paper({"torque_limit": per_agent}), 200), ideal)


def test_torque_limit_below_clips_and_leaves_the_estimator_alone():
    law, _, ideal = law_torques(implicit_paper(), 200)
    tau_max = 0.3 * np.abs(law).max(axis=(0, 1))
    spec = implicit_paper({"torque_limit": tau_max.tolist()})
    law_c, applied, clipped = law_torques(spec, 200)
    assert np.all(np.abs(applied) <= tau_max)
    assert np.any(np.abs(law_c) > tau_max)                     # it did clip
    assert np.array_equal(applied, np.clip(law_c, -tau_max, tau_max))
    assert not np.allclose(clipped.q, ideal.q)
    # the a's evolve from the a's alone (s_a involves no q, q̇): bit for bit unchanged
    assert np.array_equal(clipped.a, ideal.a)


def test_torque_limit_per_agent():
    lim = [[1e6, 1e6]] * 6
    lim[4] = [5.0, 1.0]
    _, applied, _ = law_torques(implicit_paper({"torque_limit": lim}), 20)
    assert np.all(np.abs(applied[:, 4]) <= [5.0, 1.0])
    assert np.any(np.abs(applied[:, 0]) > 5.0)


def test_disturbance_values():
    dist = rm.Disturbance(np.array([5.0, 2.0]), 0.5, 0.7)
    t = 1.3
    d = dist(t, 6)
    for i in range(6):
        for j, A in enumerate((5.0, 2.0)):
            assert d[i, j] == pytest.approx(A * math.sin(2 * math.pi * 0.5 * t + 0.7 * i),
                                            abs=1e-14)


def test_disturbance_of_amplitude_zero_changes_nothing():
    ideal = final_state(implicit_paper(), 100)
    spec = implicit_paper({"disturbance": {"type": "sinusoid", "amplitude": [0.0, 0.0],
                                           "frequency": 0.5, "phase_step": 0.7}})
    assert_same_run(final_state(spec, 100), ideal)
    spec["imperfections"]["disturbance"]["amplitude"] = [5.0, 2.0]
    assert not np.allclose(final_state(spec, 100).q, ideal.q)


@pytest.mark.parametrize("integrator,order", [("rk4", 4), ("semi-implicit-euler", 1)])
def test_disturbance_is_evaluated_at_the_stage_times(integrator, order):
    # a fast disturbance, one period split into more and more substeps: RK4 keeps
    # its 4th order, and semi-implicit Euler its 1st, only if d is evaluated at
    # each stage's own time (held at the period's start neither converges)
    dist = {"type": "sinusoid", "amplitude": [30.0, 20.0], "frequency": 3.0, "phase_step": 0.7}
    spec = implicit_paper({"disturbance": dist}, dt=0.2, integrator=integrator)
    rng = np.random.default_rng(16)
    q, qd, tau = (rng.uniform(-2, 2, (6, 2)) for _ in range(3))
    t0 = 0.3

    def run(substeps, integ=integrator):
        spec["simulation"].update(substeps=substeps, integrator=integ)
        return rm.Scenario(spec).integrate_plant(q, qd, tau, t0)[0]

    ref = run(2000, "rk4")
    errs = [np.max(np.abs(run(s) - ref)) for s in (16, 32, 64)]
    rates = [math.log2(errs[i] / errs[i + 1]) for i in range(2)]
    # (measured 4.36, 4.26 and 1.008, 1.004; with d held at t0 both are about 0)
    assert all(abs(r - order) < 0.5 for r in rates), rates
    # and the start time matters
    spec["simulation"].update(substeps=8, integrator=integrator)
    assert not np.allclose(rm.Scenario(spec).integrate_plant(q, qd, tau, 0.0)[0], run(8))


def test_true_arm_equal_to_the_nominal_changes_nothing():
    ideal = final_state(implicit_paper(), 100)
    arm = PAPER["agents"]["model"]
    assert_same_run(final_state(implicit_paper({"plant": {"arm": arm}}), 100), ideal)
    assert_same_run(final_state(implicit_paper({"plant": {"arms": [arm] * 6}}), 100), ideal)
    # the nominal arm given per agent, too
    spec = implicit_paper()
    spec["agents"]["arms"] = [spec["agents"].pop("model")] * 6
    assert_same_run(final_state(spec, 100), ideal)


def test_true_arm_is_integrated_and_nominal_arm_is_inverted():
    heavy = dict(PAPER["agents"]["model"], m1=2.0, m2=2.0)
    sc = rm.Scenario(implicit_paper({"plant": {"arm": heavy}}))
    assert sc.model == ARM and sc.plant == rm.make_model(heavy)
    # one agent heavier only
    arms = [PAPER["agents"]["model"]] * 6
    arms = arms[:2] + [heavy] + arms[3:]
    sc = rm.Scenario(implicit_paper({"plant": {"arms": arms}}))
    assert sc.plant.m1.tolist() == [1, 1, 2, 1, 1, 1]


def test_heavier_true_arm_leaves_a_tracking_error():
    # exact inverse dynamics of the nominal arm no longer cancels the true one's
    # dynamics: started on the target (in formation around the leader, with its
    # velocity and acceleration), the ideal run stays within e_Q < 1e-2 over 3 s
    # (measured ≤ 4e-3), the twice-as-heavy plant is pushed off it (measured 0.2-0.5)
    heavy = dict(PAPER["agents"]["model"], m1=2.0, m2=2.0)
    errors = {}
    for name, imp in (("ideal", None), ("heavy", {"plant": {"arm": heavy}})):
        sc = rm.Scenario(implicit_paper(imp))
        x0, v0, a0 = sc.leader.state(0.0)
        st = rm.State(sc.formations.values[0] + x0, np.tile(v0, (6, 1)), np.tile(a0, (6, 1)))
        worst = []
        sc.simulate(st, 300, lambda k, t, st: worst.append(sc.metrics(t, st)["tracking"]))
        errors[name] = max(worst[100:])
    assert errors["ideal"] < 1e-2
    assert errors["heavy"] > 0.1


@pytest.mark.parametrize("imp", [{"noise": {"q": 0.01, "qd": 0.0}}, {"packet_loss": 0.1},
                                 {"plant": {"mismatch": {"relative": 0.1}}}])
def test_random_imperfections_are_not_modelled(imp):
    with pytest.raises(NotImplementedError, match="not modelled by the reference"):
        rm.Scenario(implicit_paper(imp))


def test_neutral_random_imperfections_are_the_ideal_run():
    imp = {"noise": {"q": 0.0, "qd": 0.0}, "packet_loss": 0.0,
           "plant": {"mismatch": {"relative": 0.0}}}
    assert_same_run(final_state(implicit_paper(imp), 30), final_state(implicit_paper(), 30))


@pytest.mark.parametrize("imp,match", [
    ({"delay": 1.5}, "delay"), ({"delay": -1}, "delay"), ({"torque_limit": [1, 2, 3]}, "torque_limit"),
    ({"torque_limit": [1, 0]}, "torque_limit"), ({"lag": 1}, "unknown"),
    ({"disturbance": {"type": "square", "amplitude": [1, 1], "frequency": 1}}, "sinusoid"),
    ({"plant": {"arm": PAPER["agents"]["model"], "arms": [PAPER["agents"]["model"]] * 6}},
     "exactly one")])
def test_bad_imperfections_are_errors(imp, match):
    with pytest.raises(ValueError, match=match):
        rm.Scenario(implicit_paper(imp))


# --- a manipulator as the leader (master arm, docs/model.md#master-arm) ------------------------------

R_CIRCLE, W_CIRCLE = 30.0, 0.05 * math.pi
CIRCLE = {"type": "circle", "radius": R_CIRCLE, "omega": W_CIRCLE}

# scenarios/master-slave.json, written out: the paper team led by a planar2 master with
# the paper's arm, started on the circle (q0 = (30, 0), q̇0 = (0, 1.5π)), tracking it by
# computed torque (kp = 100, kd = 20), servo continuous, implicit-local
MASTER_SLAVE = copy.deepcopy(PAPER)
MASTER_SLAVE["leader"] = {
    "type": "arm", "arm": PAPER["agents"]["model"],
    "initial": {"q": [30.0, 0.0], "qd": [0.0, R_CIRCLE * W_CIRCLE]},
    "drive": {"type": "track", "reference": CIRCLE, "kp": 100.0, "kd": 20.0,
              "servo": "continuous"},
}
MASTER_SLAVE["simulation"]["discretization"] = "implicit-local"


def master_spec(*assignments):
    spec = MASTER_SLAVE
    for a in assignments:
        spec = rm.apply_set(spec, a)
    return spec


def circle_along(t):
    """The circle's (x, v, a) at the instants t, each (len(t), 2)."""
    L = rm.make_leader(CIRCLE)
    return tuple(np.array(z) for z in zip(*(L.state(x) for x in t)))


def test_master_slave_scenario_file_is_the_check_case():
    # the repository's scenario is the one written out here (skipped without it)
    path = os.path.join(os.path.dirname(rm.__file__), "..", "..", "scenarios",
                        "master-slave.json")
    if not os.path.exists(path):
        pytest.skip("scenarios/master-slave.json not present")
    with open(path) as fh:
        leader = json.load(fh)["leader"]
    assert leader["initial"]["q"] == [30.0, 0.0]
    assert leader["initial"]["qd"][1] == pytest.approx(1.5 * math.pi, rel=1e-15)
    drive = leader["drive"]
    assert (drive["type"], drive["kp"], drive["kd"], drive.get("servo", "continuous")) == \
        ("track", 100.0, 20.0, "continuous")
    assert drive["reference"]["radius"] == 30.0
    assert drive["reference"]["omega"] == pytest.approx(W_CIRCLE, rel=1e-15)
    assert leader["arm"] == pytest.approx(PAPER["agents"]["model"])


def test_master_parsing_and_defaults():
    sc = rm.Scenario(MASTER_SLAVE)
    assert sc.master is sc.leader and sc.master.servo == "continuous"
    assert sc.master.arm == ARM
    assert isinstance(sc.master.drive, rm.TrackDrive)
    # qd and servo default to zeros and "continuous"; offset and phase to zeros
    spec = master_spec('leader.initial={"q": [1.0, 2.0]}',
                       'leader.drive={"type": "torque", "amplitude": [1, 2], "frequency": 0.5}')
    sc = rm.Scenario(spec)
    assert np.array_equal(sc.master.qd_init, [0.0, 0.0])
    assert sc.master.servo == "continuous"
    drive = sc.master.drive
    assert isinstance(drive, rm.TorqueDrive)
    assert np.array_equal(drive.offset, [0, 0]) and np.array_equal(drive.phase, [0, 0])
    # an analytic leader is not a master
    assert rm.Scenario(PAPER).master is None


@pytest.mark.parametrize("assignment,match", [
    ('leader.drive.servo="held"', "servo"),
    ('leader.drive.type="pid"', "track.*torque"),
    ("leader.drive.kp=0", "kp"),
    ('leader.drive.reference={"type": "constant", "position": [1, 2, 3]}', "axes"),
    ('leader.drive.reference={"type": "arm"}', "unsupported"),
    ('leader.initial={"q": [1, 2, 3]}', "initial.q"),
    ('leader.initial={"qd": [0, 0]}', "initial.q: missing"),
    ('leader.initial={"q": [0, 0], "a": [0, 0]}', "unknown"),
    ('leader.drive={"type": "torque", "amplitude": [1], "frequency": 1}', "amplitude"),
    ('leader.drive={"type": "torque", "amplitude": [1, 1]}', "frequency"),
    ("leader.speed=3", "unknown"),
    ('leader.arm.type="ur5"', "planar2"),
])
def test_bad_master_is_an_error(assignment, match):
    with pytest.raises((ValueError, NotImplementedError), match=match):
        rm.Scenario(master_spec(assignment))


def test_master_stays_on_its_circle_with_rk4_order_4():
    # started on the circle, computed torque keeps it there but for the integration
    # error: over 3 s (the error has levelled off by then) max |q0 − x_circle| is
    # 9.5e-9, 5.7e-10, 3.5e-11 with 1, 2, 4 substeps (measured): ratios 16.7, 16.4.
    # τ0 held over a period, or evaluated at the wrong stage times, would not be 4th order.
    errs = []
    for substeps in (1, 2, 4):
        sc = rm.Scenario(master_spec(f"simulation.substeps={substeps}"))
        traj = rm.master_run(sc, 300)
        x, v, a = circle_along(traj["t"])
        errs.append(np.max(np.abs(traj["q"] - x)))
        if substeps == 1:
            assert errs[0] < 2e-8
            assert np.max(np.abs(traj["qd"] - v)) < 5e-7
            # a0 = q̈_r + kd ė + kp e: on the circle's a0 to 1e-4 relative of R ω²
            assert np.max(np.abs(traj["a"] - a)) < 1e-4 * R_CIRCLE * W_CIRCLE ** 2
    ratios = [errs[i] / errs[i + 1] for i in range(2)]
    assert all(12.0 < r < 20.0 for r in ratios), (errs, ratios)


@pytest.mark.parametrize("integrator,ratio", [("rk4", 16.0), ("semi-implicit-euler", 2.0),
                                              ("euler", 2.0)])
def test_master_off_its_reference_follows_the_closed_form(integrator, ratio):
    # continuous computed torque makes e = q_r − q0 obey ë + kd ė + kp e = 0 exactly;
    # with kp = 100, kd = 20 (double root −10): e(t) = (e0 + (ė0 + 10 e0) t) e^{−10 t}.
    # From (29, 0.5) at rest: e0 = (1, −0.5), ė0 = (0, R ω).  Max error over 2 s
    # against it, substeps 1, 2, 4 (measured rk4 1.1e-6, 6.4e-8, 3.9e-9, ratios
    # 16.9, 16.4; the Euler schemes 0.03, 0.016, 0.008 and 0.017, 0.008, 0.004, ratios 2.0)
    errs = []
    for substeps in (1, 2, 4):
        sc = rm.Scenario(master_spec('leader.initial={"q": [29.0, 0.5]}',
                                     f"simulation.substeps={substeps}",
                                     f"simulation.integrator={integrator}"))
        traj = rm.master_run(sc, 200)
        t = traj["t"]
        x, _, _ = circle_along(t)
        e0, ed0 = np.array([1.0, -0.5]), np.array([0.0, R_CIRCLE * W_CIRCLE])
        e = (e0 + np.outer(t, ed0 + 10.0 * e0)) * np.exp(-10.0 * t)[:, None]
        errs.append(np.max(np.abs(traj["q"] - (x - e))))
    ratios = [errs[i] / errs[i + 1] for i in range(2)]
    assert all(0.75 * ratio < r < 1.25 * ratio for r in ratios), (errs, ratios)
    if integrator == "rk4":
        assert errs[0] < 2e-6
        # the sampled servo holds τ0 over the period: not this solution (off by > 1e-3)
        sc = rm.Scenario(master_spec('leader.initial={"q": [29.0, 0.5]}',
                                     "leader.drive.servo=sampled"))
        traj = rm.master_run(sc, 200)
        x, _, _ = circle_along(traj["t"])
        e = (e0 + np.outer(traj["t"], ed0 + 10.0 * e0)) * np.exp(-10.0 * traj["t"])[:, None]
        assert np.max(np.abs(traj["q"] - (x - e))) > 1e-3


@pytest.mark.parametrize("servo", rm.SERVOS)
@pytest.mark.parametrize("integrator", rm.INTEGRATORS)
def test_torque_drive_holding_gravity_keeps_the_arm_at_rest(servo, integrator):
    # τ0 = g0(q0) at rest: H0 q̈0 = τ0 − C0·0 − g0 = 0, exactly, at every stage
    q0 = np.array([0.7, -1.1])
    g0 = ARM.gravity(q0)
    drive = {"type": "torque", "offset": g0.tolist(), "amplitude": [0.0, 0.0],
             "frequency": 3.0, "phase": [0.4, 2.0], "servo": servo}
    sc = rm.Scenario(master_spec(f"leader.initial={json.dumps({'q': q0.tolist()})}",
                                 f"leader.drive={json.dumps(drive)}",
                                 f"simulation.integrator={integrator}", "simulation.substeps=3"))
    traj = rm.master_run(sc, 50)
    assert np.all(traj["q"] == q0) and np.all(traj["qd"] == 0.0) and np.all(traj["a"] == 0.0)
    # and not vacuous: without the offset the arm falls
    sc = rm.Scenario(master_spec(f"leader.initial={json.dumps({'q': q0.tolist()})}",
                                 'leader.drive={"type": "torque", "amplitude": [0, 0], '
                                 '"frequency": 1}'))
    assert np.max(np.abs(rm.master_run(sc, 5)["q"][-1] - q0)) > 1e-3


def test_torque_drive_values_and_acceleration_by_hand():
    drive = {"type": "torque", "offset": [5.0, 10.0], "amplitude": [20.0, 8.0],
             "frequency": 0.3, "phase": [0.0, 1.0]}
    sc = rm.Scenario(master_spec(f"leader.drive={json.dumps(drive)}"))
    rng = np.random.default_rng(30)
    for t in (0.0, 0.37, 2.9):
        q, qd = rng.uniform(-3, 3, 2), rng.uniform(-3, 3, 2)
        want = [5.0 + 20.0 * math.sin(2 * math.pi * 0.3 * t),
                10.0 + 8.0 * math.sin(2 * math.pi * 0.3 * t + 1.0)]
        tau = sc.master.torque(t, q, qd)
        assert np.allclose(tau, want, rtol=0, atol=1e-13)
        # a0 solves H0 a0 = τ0 − C0 q̇0 − g0 (numpy's general solver)
        b = tau - ARM.C(q, qd) @ qd - ARM.gravity(q)
        assert np.allclose(sc.master.acceleration(t, q, qd), np.linalg.solve(ARM.H(q), b),
                           rtol=0, atol=1e-12)


def test_track_drive_is_computed_torque_by_hand():
    sc = rm.Scenario(MASTER_SLAVE)
    rng = np.random.default_rng(31)
    t = 1.7
    q, qd = rng.uniform(-3, 3, 2), rng.uniform(-3, 3, 2)
    x, v, a = rm.make_leader(CIRCLE).state(t)
    qdd = a + 20.0 * (v - qd) + 100.0 * (x - q)
    tau = ARM.H(q) @ qdd + ARM.C(q, qd) @ qd + ARM.gravity(q)
    assert np.allclose(sc.master.torque(t, q, qd), tau, rtol=0, atol=1e-10)
    assert np.allclose(sc.master.acceleration(t, q, qd), qdd, rtol=0, atol=1e-10)


@pytest.mark.parametrize("integrator,order", [("rk4", 4), ("semi-implicit-euler", 1)])
def test_continuous_torque_is_evaluated_at_the_stage_times(integrator, order):
    # a fast torque drive over one period of 0.2 s split into more and more substeps:
    # the continuous servo keeps the scheme's order only if τ0 is evaluated at each
    # stage's own time; the sampled servo is the plant with τ0(t_k) held
    drive = {"type": "torque", "offset": [1.0, 0.5], "amplitude": [30.0, 20.0],
             "frequency": 3.0, "phase": [0.0, 0.7]}
    q, qd, t0 = np.array([0.3, -0.8]), np.array([1.0, -2.0]), 0.3

    def advance(substeps, servo="continuous", integ=integrator):
        spec = master_spec(f"leader.drive={json.dumps({**drive, 'servo': servo})}",
                           "simulation.dt=0.2", f"simulation.substeps={substeps}",
                           f"simulation.integrator={integ}")
        sc = rm.Scenario(spec)
        return sc, sc.master.advance(t0, q, qd, sc.h, sc.substeps, sc.integrator)[0]

    ref = advance(2000, integ="rk4")[1]
    errs = [np.max(np.abs(advance(s)[1] - ref)) for s in (16, 32, 64)]
    rates = [math.log2(errs[i] / errs[i + 1]) for i in range(2)]
    # (measured 4.50, 4.42 and 0.95, 0.98; with τ0 evaluated at the sub-step's start
    # only, RK4 would be first order)
    assert all(abs(r - order) < 0.6 for r in rates), rates
    sc, held = advance(8, "sampled")
    tau = sc.master.torque(t0, q, qd)
    plant = sc.integrate_plant(q[None, :], qd[None, :], tau[None, :], t0)[0][0]
    assert np.allclose(held, plant, rtol=0, atol=1e-14)
    assert np.max(np.abs(held - advance(8)[1])) > 1e-3


def test_master_feeds_pinned_agents_and_the_errors():
    sc = rm.Scenario(MASTER_SLAVE)
    rng = np.random.default_rng(32)
    st = random_state(rng)
    st.q0, st.qd0 = rng.uniform(-3, 3, 2), rng.uniform(-3, 3, 2)
    k = 37
    t = sc.time(k)
    a0 = sc.master.acceleration(t, st.q0, st.qd0)
    eta = sc.formations.at(t, sc.h)
    s_q, s_v, s_a = sc.errors_of_consensus(t, st)
    # agent 1: pinned, no neighbours
    assert np.allclose(s_q[1], st.q[1] - eta[1] - st.q0, rtol=0, atol=1e-13)
    assert np.allclose(s_v[1], st.qd[1] - st.qd0, rtol=0, atol=1e-13)
    assert np.allclose(s_a[1], st.a[1] - a0, rtol=0, atol=1e-13)
    m = sc.metrics(t, st)
    assert m["centroid"] == pytest.approx(np.linalg.norm(st.q.mean(axis=0) - st.q0))
    assert m["estimator"] == pytest.approx(np.max(np.linalg.norm(st.a - a0, axis=1)))
    # at t > 0 the master's state must come with the State
    st.q0 = st.qd0 = None
    with pytest.raises(ValueError, match="master"):
        sc.errors_of_consensus(t, st)


def test_closed_loop_carries_the_masters_own_trajectory():
    # the master inside the closed loop is the master alone (it is not acted on),
    # bit for bit, for both servos; the final state and rm.run's "leader" say so
    for servo in rm.SERVOS:
        spec = master_spec(f"leader.drive.servo={servo}")
        sc = rm.Scenario(spec)
        seen = []
        st0 = random_state(np.random.default_rng(33))
        final = sc.simulate(st0, 40, lambda k, t, st: seen.append((st.q0, st.qd0)))
        traj = rm.master_run(sc, 40)
        assert np.array_equal(np.array([q for q, _ in seen]), traj["q"][1:])
        assert np.array_equal(np.array([v for _, v in seen]), traj["qd"][1:])
        init = {"q": st0.q.tolist(), "qd": st0.qd.tolist(), "a": st0.a.tolist()}
        out = rm.run(spec, init, 40)
        assert out["q"] == final.q.tolist()
        assert out["leader"]["q"] == traj["q"][-1].tolist()
        assert out["leader"]["a"] == traj["a"][-1].tolist()
        assert out["leader"]["tau"] == traj["tau"][-1].tolist()


def test_master_on_the_circle_leads_like_the_analytic_circle():
    # The check case is the analytic-leader run to within integration error
    # (docs/model.md#master-arm): after 3 s max |difference| of (q, q̇, a) is 1.2e-6 (measured; the
    # master's a0 is off the circle's by up to 2.5e-6); the sampled master is not
    # (0.2, measured)
    st0 = random_state(np.random.default_rng(9))
    analytic = rm.apply_set(MASTER_SLAVE, f"leader={json.dumps(CIRCLE)}")
    ref = rm.Scenario(analytic).simulate(st0, 300)

    def worst(spec):
        fin = rm.Scenario(spec).simulate(st0, 300)
        return max(np.max(np.abs(getattr(fin, k) - getattr(ref, k))) for k in ("q", "qd", "a"))

    assert worst(MASTER_SLAVE) < 1e-5
    assert worst(master_spec("leader.drive.servo=sampled")) > 1e-2


def test_jerk_of_the_sampled_master_breaks_a2():
    # scenarios/master-slave-sampled.json: about 47 in the first period and about
    # 18 > β = 4 after the first second (measured here 46.76 and 18.02 at t = 17.4 s;
    # tolerance 5 %)
    sc = rm.Scenario(master_spec("leader.drive.servo=sampled"))
    t, jerk = rm.master_jerk(sc, 2000)
    assert jerk[0] == pytest.approx(47.0, rel=0.05)
    late = jerk[t >= 1.0 - 1e-9]
    assert late.max() == pytest.approx(18.0, rel=0.05)
    assert late.max() > sc.beta
    # the continuous check case keeps A2: its jerk is the circle's R ω³ = 0.1163
    t, jerk = rm.master_jerk(rm.Scenario(MASTER_SLAVE), 1000)
    assert jerk.max() == pytest.approx(R_CIRCLE * W_CIRCLE ** 3, rel=1e-3)


def test_jerk_of_a_master_started_off_its_reference():
    # From (29, 0.5) at rest: about 1900 in the first period, ≥ 4 until t ≈ 0.7 s,
    # then 0.116 (docs/model.md#master-arm; measured here 1898.05; the last period with j ≥ 4
    # starts at 0.71 s; over [5, 10) s max 0.116273 = R ω³ to 3e-6). Tolerances:
    # 5 %, ±0.1 s, 1e-3 relative
    sc = rm.Scenario(master_spec('leader.initial={"q": [29.0, 0.5]}'))
    t, jerk = rm.master_jerk(sc, 1000)
    assert jerk[0] == pytest.approx(1900.0, rel=0.05)
    assert 0.6 <= t[jerk >= 4.0].max() <= 0.8
    assert np.all(jerk[t < 0.6] >= 4.0)
    assert jerk[t >= 5.0].max() == pytest.approx(R_CIRCLE * W_CIRCLE ** 3, rel=1e-3)


def test_master_jerk_is_the_difference_quotient_of_a0():
    sc = rm.Scenario(master_spec("leader.drive.servo=sampled"))
    traj = rm.master_run(sc, 20)
    t, jerk = rm.master_jerk(sc, traj=traj)
    assert np.array_equal(t, traj["t"][:-1]) and jerk.shape == (20,)
    k = 7
    assert jerk[k] == pytest.approx(np.linalg.norm(traj["a"][k + 1] - traj["a"][k]) / 0.01)
    # a0 of a sample is the forward dynamics at that sample's own torque
    assert np.allclose(traj["a"][k], ARM.forward(traj["q"][k], traj["qd"][k], traj["tau"][k]))
