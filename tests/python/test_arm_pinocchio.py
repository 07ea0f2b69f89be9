"""mms.Arm (a serial chain of revolute joints read from URDF) against Pinocchio.

For every robot shipped under scenarios/robots/ and for random chains of 1, 2, 3, 6 and 7
joints (several seeds, with and without a massive tool link, under random gravity vectors),
the mass matrix, bias C(q, q̇) q̇ + g(q), gravity g(q), inverse dynamics and forward dynamics
of mms agree with Pinocchio's crba, nonLinearEffects, computeGeneralizedGravity, rnea and aba
to 1e-9, relative to the largest entry of Pinocchio's answer, at random q, q̇, q̈, τ. Also the
errors the API promises, and scenarios/robots/planar3.urdf against mms.Arm.planar.

The API tested (1-D float64 arrays of length m in, NumPy arrays out):
    mms.Arm.from_urdf(path, gravity=[gx, gy, gz]); arm.joints; arm.mass_matrix(q);
    arm.bias(q, qd); arm.gravity(q); arm.inverse_dynamics(q, qd, qdd);
    arm.forward_dynamics(q, qd, tau); mms.Arm.planar([{"length", "mass", "com", "inertia"}]).
Skips while mms has no Arm, and (the Pinocchio comparisons) without `pinocchio` (PyPI `pin`).
"""

from __future__ import annotations

import zlib
from pathlib import Path

import numpy as np
import pytest

import mms
from robots import ROBOTS, LOCKED, shipped_arm, shipped_reference
from urdf_gen import random_chain_urdf, write_random_chain

pytestmark = pytest.mark.skipif(not hasattr(mms, "Arm"), reason="mms.Arm is not built yet")

REPO = Path(__file__).resolve().parents[2]
G = 9.81
RTOL = 1e-9
CHAINS = [(joints, seed, tool) for joints in (1, 2, 3, 6, 7) for seed in (0, 1, 2) for tool in (False, True)]


@pytest.fixture(scope="module")
def reference():
    """The Pinocchio reference class (skips when pinocchio is not installed)."""
    pytest.importorskip("pinocchio")
    from pinocchio_ref import PinocchioArm

    return PinocchioArm


def close(actual, expected, what, rtol=RTOL):
    assert isinstance(actual, np.ndarray), f"{what}: {type(actual).__name__}, not a NumPy array"
    expected = np.asarray(expected)
    assert actual.shape == expected.shape, f"{what}: shape {actual.shape} != {expected.shape}"
    assert actual.dtype == np.float64, f"{what}: dtype {actual.dtype}"
    scale = max(np.abs(expected).max(), 1e-300)
    err = np.abs(actual - expected).max()
    assert err <= rtol * scale, (
        f"{what}: max error {err:.3e} > {rtol:.0e} × {scale:.3e}\nmms\n{actual}\npinocchio\n{expected}"
    )


def shipped_gravity(path: Path) -> tuple[float, float, float]:
    """Planar arms move in the x-y plane with gravity along -y; real arms stand on z."""
    return (0.0, -G, 0.0) if path.stem.startswith("planar") else (0.0, 0.0, -G)


def compare(arm, ref, rng: np.random.Generator, samples: int = 4) -> None:
    """Every method of `arm` against `ref` at `samples` random states."""
    n = ref.joints
    assert arm.joints == n
    for _ in range(samples):
        q = rng.uniform(-np.pi, np.pi, n)
        qd = rng.uniform(-2.0, 2.0, n)
        qdd = rng.uniform(-5.0, 5.0, n)
        tau = rng.uniform(-20.0, 20.0, n)
        close(arm.mass_matrix(q), ref.mass_matrix(q), "mass_matrix")
        close(arm.bias(q, qd), ref.bias(q, qd), "bias")
        close(arm.gravity(q), ref.gravity(q), "gravity")
        close(arm.inverse_dynamics(q, qd, qdd), ref.inverse_dynamics(q, qd, qdd), "inverse_dynamics")
        close(arm.forward_dynamics(q, qd, tau), ref.forward_dynamics(q, qd, tau), "forward_dynamics")
        # And the two dynamics invert each other in mms itself.
        close(arm.forward_dynamics(q, qd, arm.inverse_dynamics(q, qd, qdd)), qdd, "forward∘inverse", 1e-8)


def test_robots_are_shipped():
    assert {p.stem for p in ROBOTS} >= {"ur5", "panda", "planar3"}


@pytest.mark.parametrize("path", ROBOTS, ids=lambda p: p.stem)
def test_shipped_robot_matches_pinocchio(reference, path):
    gravity = shipped_gravity(path)
    arm = shipped_arm(path, gravity=list(gravity))
    assert arm.locked == LOCKED.get(path.stem, {})
    ref = shipped_reference(path, gravity)
    rng = np.random.default_rng(zlib.crc32(path.stem.encode()))
    compare(arm, ref, rng, 8)
    for q in rng.uniform(-np.pi, np.pi, (2, arm.joints)):
        for frame in arm.frame_names:
            np.testing.assert_allclose(arm.frame_placement(q, frame), ref.frame_placement(q, frame), atol=1e-12)
            np.testing.assert_allclose(arm.jacobian(q, frame), ref.jacobian(q, frame), atol=1e-12)


@pytest.mark.parametrize("path", ROBOTS, ids=lambda p: p.stem)
def test_shipped_robot_reads_from_str_path(reference, path):
    gravity = shipped_gravity(path)
    arm = shipped_arm(str(path), gravity=list(gravity))
    compare(arm, shipped_reference(path, gravity), np.random.default_rng(7), 1)


@pytest.mark.parametrize(("joints", "seed", "tool"), CHAINS)
def test_random_chain_matches_pinocchio(reference, tmp_path, joints, seed, tool):
    path = write_random_chain(tmp_path / "chain.urdf", joints, seed, tool)
    rng = np.random.default_rng([joints, seed, int(tool), 99])
    gravity = rng.normal(size=3)
    gravity *= G / np.linalg.norm(gravity)  # any direction: the gravity vector is honoured
    arm = mms.Arm.from_urdf(path, gravity=gravity.tolist())
    compare(arm, reference(path, gravity), rng)


def test_zero_gravity(reference, tmp_path):
    path = write_random_chain(tmp_path / "chain.urdf", 6, 3, tool=True)
    arm = mms.Arm.from_urdf(path, gravity=[0.0, 0.0, 0.0])
    q = np.random.default_rng(0).uniform(-3, 3, 6)
    np.testing.assert_array_equal(arm.gravity(q), np.zeros(6))
    compare(arm, reference(path, (0.0, 0.0, 0.0)), np.random.default_rng(1), 2)


PLANAR3 = [  # the numbers in scenarios/robots/planar3.urdf
    {"length": 1.2, "mass": 5.0, "com": 0.6, "inertia": 0.602},
    {"length": 0.9, "mass": 4.0, "com": 0.45, "inertia": 0.2716},
    {"length": 0.6, "mass": 2.0, "com": 0.3, "inertia": 0.0608},
]


def test_planar3_urdf_equals_closed_form_planar_arm(reference):
    path = REPO / "scenarios" / "robots" / "planar3.urdf"
    from_urdf = mms.Arm.from_urdf(path, gravity=[0.0, -G, 0.0])
    planar = mms.Arm.planar(PLANAR3)
    assert planar.joints == from_urdf.joints == 3
    rng = np.random.default_rng(3)
    for _ in range(8):
        q, qd = rng.uniform(-np.pi, np.pi, 3), rng.uniform(-2, 2, 3)
        qdd, tau = rng.uniform(-5, 5, 3), rng.uniform(-20, 20, 3)
        for name, args in [
            ("mass_matrix", (q,)),
            ("bias", (q, qd)),
            ("gravity", (q,)),
            ("inverse_dynamics", (q, qd, qdd)),
            ("forward_dynamics", (q, qd, tau)),
        ]:
            close(getattr(from_urdf, name)(*args), getattr(planar, name)(*args), f"planar {name}")
    # The closed form is also Pinocchio's answer on the same file.
    compare(planar, reference(path, (0.0, -G, 0.0)), rng, 2)


# Errors the API promises.


@pytest.fixture
def arm3(tmp_path):
    return mms.Arm.from_urdf(write_random_chain(tmp_path / "chain.urdf", 3, 0), gravity=[0, 0, -G])


@pytest.mark.parametrize("bad", [2, 4, 0])
def test_wrong_length_vectors_are_value_errors(arm3, bad):
    good, wrong = np.zeros(3), np.zeros(bad)
    calls = [
        lambda: arm3.mass_matrix(wrong),
        lambda: arm3.gravity(wrong),
        lambda: arm3.bias(wrong, good),
        lambda: arm3.bias(good, wrong),
        lambda: arm3.inverse_dynamics(wrong, good, good),
        lambda: arm3.inverse_dynamics(good, good, wrong),
        lambda: arm3.forward_dynamics(good, wrong, good),
        lambda: arm3.forward_dynamics(good, good, wrong),
    ]
    for call in calls:
        with pytest.raises(ValueError):
            call()


def test_missing_file_is_file_not_found(tmp_path):
    with pytest.raises(FileNotFoundError):
        mms.Arm.from_urdf(tmp_path / "no-such-robot.urdf", gravity=[0, 0, -G])
    assert issubclass(FileNotFoundError, OSError)


def _write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "bad.urdf"
    path.write_text(text)
    return path


GOOD = random_chain_urdf(3, 4, tool=True)

BAD = {
    "not-xml": "this is not a robot",
    "truncated": GOOD[: len(GOOD) // 2],
    "no-robot-element": '<?xml version="1.0"?>\n<model name="x"><link name="a"/></model>\n',
    "planar-joint": GOOD.replace('type="revolute"', 'type="planar"', 1),
    "floating": GOOD.replace('type="revolute"', 'type="floating"', 1),
    "missing-parent-link": GOOD.replace('<parent link="link_1"/>', '<parent link="nowhere"/>', 1),
    "bad-number": GOOD.replace('<mass value="', '<mass value="heavy', 1),
    "branching": GOOD.replace(
        "</robot>",
        '  <joint name="branch" type="revolute">\n'
        '    <parent link="link_1"/>\n    <child link="side"/>\n'
        '    <origin xyz="0.1 0 0" rpy="0 0 0"/>\n    <axis xyz="0 0 1"/>\n'
        '    <limit lower="-1" upper="1" effort="1" velocity="1"/>\n  </joint>\n'
        '  <link name="side">\n    <inertial>\n      <origin xyz="0 0 0" rpy="0 0 0"/>\n'
        '      <mass value="1"/>\n'
        '      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>\n'
        "    </inertial>\n  </link>\n</robot>",
    ),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_urdf_is_a_value_error(tmp_path, case):
    assert BAD[case] != GOOD
    with pytest.raises(ValueError):
        mms.Arm.from_urdf(_write(tmp_path, BAD[case]), gravity=[0, 0, -G])


def test_the_good_urdf_behind_the_bad_ones_reads(tmp_path):
    """The bad cases are one change away from a URDF that reads, so each error is that
    change's."""
    arm = mms.Arm.from_urdf(_write(tmp_path, GOOD), gravity=[0, 0, -G])
    assert arm.joints == 3
