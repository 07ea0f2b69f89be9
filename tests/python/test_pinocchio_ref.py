"""Trust in the Pinocchio reference (pinocchio_ref.py) and the random URDFs (urdf_gen.py),
before either is used to judge mms: Pinocchio on planar URDFs against closed-form planar
arms, continuous joints against revolute ones, and the generator's inertias and determinism.
Needs only `pinocchio` (PyPI `pin`), not mms.Arm."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from urdf_gen import check_inertia, random_chain_urdf, write_random_chain

pytest.importorskip("pinocchio")
from pinocchio_ref import PinocchioArm, reference  # noqa: E402
from robots import LOCKED, shipped_reference  # noqa: E402

REPO = Path(__file__).resolve().parents[2]
ROBOTS = REPO / "scenarios" / "robots"
G = 9.81


def close(actual, expected, rtol):
    """Agreement relative to the largest entry of the expected array."""
    actual, expected = np.asarray(actual), np.asarray(expected)
    assert actual.shape == expected.shape
    scale = max(np.abs(expected).max(), 1e-300)
    err = np.abs(actual - expected).max()
    assert err <= rtol * scale, f"max error {err:.3e} > {rtol:.0e} × {scale:.3e}\n{actual}\n{expected}"


def planar_urdf(links) -> str:
    """A planar chain in the x-y plane (joint axes z, links along x) from dicts with length,
    mass, com (distance along the link) and inertia (about the com, z)."""
    parts = ['<?xml version="1.0"?>\n<robot name="planar">\n  <link name="l0"/>\n']
    offset = 0.0
    for i, link in enumerate(links, 1):
        izz = link["inertia"]
        parts.append(
            f'  <joint name="j{i}" type="revolute"><parent link="l{i - 1}"/><child link="l{i}"/>'
            f'<origin xyz="{offset!r} 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>'
            '<limit lower="-4" upper="4" effort="1" velocity="1"/></joint>\n'
            f'  <link name="l{i}"><inertial><origin xyz="{link["com"]!r} 0 0" rpy="0 0 0"/>'
            f'<mass value="{link["mass"]!r}"/><inertia ixx="{izz / 50!r}" ixy="0" ixz="0" '
            f'iyy="{izz!r}" iyz="0" izz="{izz!r}"/></inertial></link>\n'
        )
        offset = link["length"]
    parts.append("</robot>\n")
    return "".join(parts)


def two_link_closed_form(p, q, qd):
    """The textbook 2-link planar arm (angles from the horizontal, q2 relative to link 1,
    gravity along -y): M, C, g."""
    m1, m2, l1, lc1, lc2, i1, i2 = p
    c2, s2 = np.cos(q[1]), np.sin(q[1])
    c1, c12 = np.cos(q[0]), np.cos(q[0] + q[1])
    h11 = m1 * lc1**2 + m2 * (l1**2 + lc2**2 + 2 * l1 * lc2 * c2) + i1 + i2
    h12 = m2 * (lc2**2 + l1 * lc2 * c2) + i2
    h22 = m2 * lc2**2 + i2
    h = m2 * l1 * lc2 * s2
    mass = np.array([[h11, h12], [h12, h22]])
    coriolis = h * np.array([[-qd[1], -(qd[0] + qd[1])], [qd[0], 0.0]])
    grav = np.array([(m1 * lc1 + m2 * l1) * G * c1 + m2 * lc2 * G * c12, m2 * lc2 * G * c12])
    return mass, coriolis, grav


def planar_closed_form(links, q, qd, qdd):
    """An n-link planar arm by hand (no recursion, no library): M(q), g(q) and the inverse
    dynamics τ = Σ_k J_kᵀ m_k (a_k + g ŷ) + J_ωkᵀ I_k φ̈_k, with the centre-of-mass Jacobians
    J_k and accelerations a_k written out from the link angles φ_j = q_1 + … + q_j."""
    n = len(links)
    phi, phid, phidd = np.cumsum(q), np.cumsum(qd), np.cumsum(qdd)
    u = np.stack([np.cos(phi), np.sin(phi)], axis=1)  # link directions
    du = np.stack([-np.sin(phi), np.cos(phi)], axis=1)  # their derivatives in φ
    mass = np.zeros((n, n))
    grav = np.zeros(n)
    tau = np.zeros(n)
    for k, link in enumerate(links):
        arms = [links[j]["length"] for j in range(k)] + [link["com"]]
        jac = np.zeros((2, n))  # ∂(com k)/∂q_i = Σ_{j ≥ i, j ≤ k} arm_j du_j
        for i in range(k + 1):
            jac[:, i] = sum(arms[j] * du[j] for j in range(i, k + 1))
        jw = np.array([1.0] * (k + 1) + [0.0] * (n - k - 1))
        acc = sum(arms[j] * (phidd[j] * du[j] - phid[j] ** 2 * u[j]) for j in range(k + 1))
        mass += link["mass"] * jac.T @ jac + link["inertia"] * np.outer(jw, jw)
        grav += link["mass"] * jac.T @ np.array([0.0, G])
        tau += link["mass"] * jac.T @ (acc + np.array([0.0, G])) + jw * link["inertia"] * phidd[k]
    return mass, grav, tau


TWO = [
    {"length": 1.0, "mass": 2.3, "com": 0.45, "inertia": 0.21},
    {"length": 0.8, "mass": 1.1, "com": 0.37, "inertia": 0.07},
]
PLANAR3 = [  # scenarios/robots/planar3.urdf
    {"length": 1.2, "mass": 5.0, "com": 0.6, "inertia": 0.602},
    {"length": 0.9, "mass": 4.0, "com": 0.45, "inertia": 0.2716},
    {"length": 0.6, "mass": 2.0, "com": 0.3, "inertia": 0.0608},
]


@pytest.mark.parametrize("seed", range(5))
def test_two_link_planar_against_closed_form(tmp_path, seed):
    path = tmp_path / "two.urdf"
    path.write_text(planar_urdf(TWO))
    arm = PinocchioArm(path, gravity=(0.0, -G, 0.0))
    rng = np.random.default_rng(seed)
    q, qd, qdd = rng.uniform(-np.pi, np.pi, 2), rng.uniform(-3, 3, 2), rng.uniform(-5, 5, 2)
    p = (TWO[0]["mass"], TWO[1]["mass"], TWO[0]["length"], TWO[0]["com"], TWO[1]["com"],
         TWO[0]["inertia"], TWO[1]["inertia"])
    mass, coriolis, grav = two_link_closed_form(p, q, qd)
    assert arm.joints == 2
    close(arm.mass_matrix(q), mass, 1e-12)
    close(arm.gravity(q), grav, 1e-12)
    close(arm.bias(q, qd), coriolis @ qd + grav, 1e-12)
    tau = mass @ qdd + coriolis @ qd + grav
    close(arm.inverse_dynamics(q, qd, qdd), tau, 1e-12)
    close(arm.forward_dynamics(q, qd, tau), qdd, 1e-11)
    # The general planar closed form below agrees with the textbook one.
    m_n, g_n, tau_n = planar_closed_form(TWO, q, qd, qdd)
    close(m_n, mass, 1e-13)
    close(g_n, grav, 1e-13)
    close(tau_n, tau, 1e-13)


@pytest.mark.parametrize("seed", range(5))
def test_planar3_urdf_against_closed_form(seed):
    arm = PinocchioArm(ROBOTS / "planar3.urdf", gravity=(0.0, -G, 0.0))
    rng = np.random.default_rng(seed)
    q, qd, qdd = rng.uniform(-np.pi, np.pi, 3), rng.uniform(-3, 3, 3), rng.uniform(-5, 5, 3)
    mass, grav, tau = planar_closed_form(PLANAR3, q, qd, qdd)
    assert arm.joints == 3
    close(arm.mass_matrix(q), mass, 1e-12)
    close(arm.gravity(q), grav, 1e-12)
    close(arm.inverse_dynamics(q, qd, qdd), tau, 1e-12)
    close(arm.bias(q, qd), tau - mass @ qdd, 1e-12)
    close(arm.forward_dynamics(q, qd, tau), qdd, 1e-11)


def test_continuous_joints_match_revolute(tmp_path):
    """Pinocchio parses `continuous` joints as (cos, sin) configurations; the reference maps
    angles onto them, so a chain reads the same either way."""
    text = random_chain_urdf(4, 11, tool=True)
    revolute = write_random_chain(tmp_path / "rev.urdf", 4, 11, tool=True)
    continuous = tmp_path / "cont.urdf"
    continuous.write_text(text.replace('type="revolute"', 'type="continuous"'))
    a, b = PinocchioArm(revolute, (0.3, -9.0, 1.2)), PinocchioArm(continuous, (0.3, -9.0, 1.2))
    assert b.model.nq == 8 and b.model.nv == 4
    rng = np.random.default_rng(0)
    q, qd, qdd, tau = (rng.uniform(-3, 3, 4) for _ in range(4))
    ra = reference(revolute, (0.3, -9.0, 1.2), q, qd, qdd, tau)
    rb = reference(continuous, (0.3, -9.0, 1.2), q, qd, qdd, tau)
    for key in ra:
        close(rb[key], ra[key], 1e-12)
    close(a.mass_matrix(q), b.mass_matrix(q), 1e-12)


def test_reference_is_self_consistent_on_shipped_robots():
    """M symmetric positive definite, rnea = M q̈ + bias, aba inverts rnea, bias(q, 0) = g."""
    for path in sorted(ROBOTS.glob("*.urdf")):
        gravity = (0.0, -G, 0.0) if path.stem.startswith("planar") else (0.0, 0.0, -G)
        arm = shipped_reference(path, gravity)
        rng = np.random.default_rng(1)
        n = arm.joints
        q, qd, qdd = rng.uniform(-2, 2, n), rng.uniform(-2, 2, n), rng.uniform(-2, 2, n)
        mass = arm.mass_matrix(q)
        np.testing.assert_array_equal(mass, mass.T)
        assert np.linalg.eigvalsh(mass).min() > 0, path
        tau = arm.inverse_dynamics(q, qd, qdd)
        close(tau, mass @ qdd + arm.bias(q, qd), 1e-12)
        close(arm.forward_dynamics(q, qd, tau), qdd, 1e-9)
        close(arm.bias(q, np.zeros(n)), arm.gravity(q), 1e-13)


def test_shipped_robots_have_valid_inertias_and_expected_joints():
    expected = {"ur5": 6, "panda": 7, "panda-hand": 7, "planar3": 3}
    found = {p.stem: p for p in ROBOTS.glob("*.urdf")}
    assert set(expected) <= set(found), sorted(found)
    for stem, path in found.items():
        root = ET.parse(path).getroot()
        kinds = [j.get("type") for j in root.iter("joint")]
        # Prismatic joints only where the shipped choice locks them (the Panda's fingers).
        prismatic = {j.get("name") for j in root.iter("joint") if j.get("type") == "prismatic"}
        assert prismatic <= set(LOCKED.get(stem, {})), (stem, prismatic)
        assert set(kinds) <= {"revolute", "fixed", "prismatic"}, (stem, kinds)
        if stem in expected:
            assert kinds.count("revolute") == expected[stem], stem
        for inertial in root.iter("inertial"):
            i = {k: float(v) for k, v in inertial.find("inertia").attrib.items()}
            check_inertia(np.array([
                [i["ixx"], i["ixy"], i["ixz"]],
                [i["ixy"], i["iyy"], i["iyz"]],
                [i["ixz"], i["iyz"], i["izz"]],
            ]))
            assert float(inertial.find("mass").get("value")) > 0


@pytest.mark.parametrize("joints", [1, 2, 3, 6, 7])
@pytest.mark.parametrize("tool", [False, True])
def test_generator_is_valid_and_deterministic(tmp_path, joints, tool):
    text = random_chain_urdf(joints, 5, tool=tool)
    assert text == random_chain_urdf(joints, 5, tool=tool)
    assert text != random_chain_urdf(joints, 6, tool=tool)
    root = ET.fromstring(text)
    kinds = [j.get("type") for j in root.iter("joint")]
    assert kinds == ["revolute"] * joints + (["fixed"] if tool else [])
    for joint in root.iter("joint"):
        xyz = np.array(joint.find("origin").get("xyz").split(), dtype=float)
        rpy = np.array(joint.find("origin").get("rpy").split(), dtype=float)
        assert np.all(np.abs(xyz) <= 0.5) and np.all(np.abs(rpy) <= np.pi)
        if joint.get("type") == "revolute":
            axis = np.array(joint.find("axis").get("xyz").split(), dtype=float)
            assert abs(np.linalg.norm(axis) - 1) < 1e-15
    arm = PinocchioArm(write_random_chain(tmp_path / "c.urdf", joints, 5, tool), (0, 0, -G))
    assert arm.joints == joints
    masses = [inertia.mass for inertia in arm.model.inertias[1:]]
    assert all(0.1 <= m <= (20 if tool else 10) for m in masses)
    for inertia in arm.model.inertias[1:]:
        check_inertia(inertia.inertia)


def test_reference_rejects_what_it_cannot_model(tmp_path):
    with pytest.raises(FileNotFoundError):
        PinocchioArm(tmp_path / "missing.urdf")
    floating = tmp_path / "p.urdf"
    floating.write_text(random_chain_urdf(2, 0).replace('type="revolute"', 'type="floating"', 1))
    with pytest.raises(ValueError):
        PinocchioArm(floating)
    arm = PinocchioArm(write_random_chain(tmp_path / "c.urdf", 3, 0))
    with pytest.raises(ValueError):
        arm.mass_matrix(np.zeros(2))
    # urdfdom only prints an error for an unreadable <inertial> and Pinocchio then builds the
    # link massless; the reference notices.
    unreadable = tmp_path / "u.urdf"
    unreadable.write_text(random_chain_urdf(3, 0).replace('<mass value="', '<mass value="x', 1))
    with pytest.raises(ValueError):
        PinocchioArm(unreadable)
