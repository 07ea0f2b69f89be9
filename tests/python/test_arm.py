"""mms.Arm: one arm's dynamics from Python (docs/model.md#agents, docs/model.md#other-arms).

Consistency of the API with itself and with the scenarios (Pinocchio comparisons are in
test_arm_pinocchio.py): the planar2 defaults are the paper's arm, a 2-link `planar` arm is
the closed-form `planar2`, H is symmetric positive definite, the two dynamics invert each
other, g(q) = bias(q, 0), a scenario's arms (payloads included), the argument checks and the
errors, repr, copy and pickle.
"""

from __future__ import annotations

import copy
import pickle
import re
import warnings
from pathlib import Path

import numpy as np
import pytest

import mms
from urdf_gen import check_inertia, random_chain_urdf

REPO = Path(__file__).resolve().parents[2]
ROBOTS = REPO / "scenarios" / "robots"
UR5 = ROBOTS / "ur5.urdf"
PANDA = ROBOTS / "panda.urdf"
METHODS = ["mass_matrix", "bias", "gravity", "inverse_dynamics", "forward_dynamics"]

PLANAR3 = [
    {"length": 1.2, "mass": 5.0, "com": 0.6, "inertia": 0.602},
    {"length": 0.9, "mass": 4.0, "com": 0.45, "inertia": 0.2716},
    {"length": 0.6, "mass": 2.0, "com": 0.3, "inertia": 0.0608},
]


def states(m: int, seed: int, count: int = 6):
    """Random (q, qd, qdd, tau) of an m-joint arm."""
    rng = np.random.default_rng(seed)
    for _ in range(count):
        yield (
            rng.uniform(-np.pi, np.pi, m),
            rng.uniform(-2.0, 2.0, m),
            rng.uniform(-5.0, 5.0, m),
            rng.uniform(-20.0, 20.0, m),
        )


def args_of(name: str, q, qd, qdd, tau):
    return {
        "mass_matrix": (q,),
        "bias": (q, qd),
        "gravity": (q,),
        "inverse_dynamics": (q, qd, qdd),
        "forward_dynamics": (q, qd, tau),
    }[name]


def every_kind():
    return {
        "planar2": mms.Arm.planar2(),
        "planar3": mms.Arm.planar(PLANAR3),
        "planar3-urdf": mms.Arm.from_urdf(ROBOTS / "planar3.urdf", gravity=[0, -9.81, 0]),
        "ur5": mms.Arm.from_urdf(UR5),
        "panda": mms.Arm.from_urdf(PANDA),
    }


ARMS = every_kind()


# The paper's arm and the planar arms.


def test_planar2_defaults_are_the_papers_arm():
    paper = mms.Scenario.paper()
    default, theirs = mms.Arm.planar2(), paper.arm(0)
    assert default == theirs
    assert default.joints == theirs.joints == paper.m == 2
    for i in range(paper.n):
        assert paper.arm(i) == default
    for q, qd, qdd, tau in states(2, 0):
        for name in METHODS:
            args = args_of(name, q, qd, qdd, tau)
            np.testing.assert_array_equal(getattr(default, name)(*args), getattr(theirs, name)(*args))


def test_planar2_defaults_are_the_documented_numbers():
    explicit = mms.Arm.planar2(m1=1, m2=1, l1=1, l2=1, lc1=0.5, lc2=0.5, i1=1 / 12, i2=1 / 12, g=9.81)
    assert explicit == mms.Arm.planar2()


@pytest.mark.parametrize(
    "numbers",
    [
        dict(m1=1, m2=1, l1=1, l2=1, lc1=0.5, lc2=0.5, i1=1 / 12, i2=1 / 12, g=9.81),
        dict(m1=2.5, m2=0.7, l1=0.8, l2=1.3, lc1=0.35, lc2=0.9, i1=0.2, i2=0.05, g=3.7),
    ],
)
def test_two_link_planar_equals_planar2(numbers):
    n = numbers
    closed = mms.Arm.planar2(**n)
    links = [
        {"length": n["l1"], "mass": n["m1"], "com": n["lc1"], "inertia": n["i1"]},
        {"length": n["l2"], "mass": n["m2"], "com": n["lc2"], "inertia": n["i2"]},
    ]
    general = mms.Arm.planar(links, g=n["g"])
    assert general.joints == closed.joints == 2
    assert general.kind == "planar" and closed.kind == "planar2"
    for q, qd, qdd, tau in states(2, 1):
        for name in METHODS:
            args = args_of(name, q, qd, qdd, tau)
            expected = getattr(closed, name)(*args)
            actual = getattr(general, name)(*args)
            scale = max(1.0, np.abs(expected).max())
            assert np.abs(actual - expected).max() <= 1e-12 * scale, name


def test_planar_scenario_arm_is_arm_planar():
    sc = mms.Scenario.from_file(REPO / "scenarios" / "planar3.json")
    arm = sc.arm(0)
    links = sc.to_dict()["agents"]["arm"]["links"]
    assert arm == mms.Arm.planar(links) == mms.Arm.planar(PLANAR3)
    assert arm.joints == sc.m == 3


# Properties of every arm.


@pytest.mark.parametrize("name", sorted(ARMS))
def test_mass_matrix_is_symmetric_positive_definite(name):
    arm = ARMS[name]
    m = arm.joints
    for q, *_ in states(m, 2, 10):
        h = arm.mass_matrix(q)
        assert h.shape == (m, m) and h.dtype == np.float64
        np.testing.assert_allclose(h, h.T, rtol=0, atol=1e-12 * np.abs(h).max())
        assert np.linalg.eigvalsh(h).min() > 0
        np.linalg.cholesky(h)


@pytest.mark.parametrize("name", sorted(ARMS))
def test_inverse_of_forward_dynamics_is_identity(name):
    arm = ARMS[name]
    for q, qd, _, tau in states(arm.joints, 3):
        qdd = arm.forward_dynamics(q, qd, tau)
        assert qdd.shape == (arm.joints,) and qdd.dtype == np.float64
        back = arm.inverse_dynamics(q, qd, qdd)
        assert np.abs(back - tau).max() <= 1e-9 * max(1.0, np.abs(tau).max())


@pytest.mark.parametrize("name", sorted(ARMS))
def test_inverse_dynamics_is_h_qdd_plus_bias(name):
    arm = ARMS[name]
    for q, qd, qdd, _ in states(arm.joints, 4):
        tau = arm.inverse_dynamics(q, qd, qdd)
        expected = arm.mass_matrix(q) @ qdd + arm.bias(q, qd)
        assert np.abs(tau - expected).max() <= 1e-9 * max(1.0, np.abs(expected).max())


@pytest.mark.parametrize("name", sorted(ARMS))
def test_gravity_is_bias_at_rest(name):
    arm = ARMS[name]
    zero = np.zeros(arm.joints)
    for q, *_ in states(arm.joints, 5):
        g = arm.gravity(q)
        assert np.abs(g - arm.bias(q, zero)).max() <= 1e-12 * max(1.0, np.abs(g).max())


def test_urdf_default_gravity_is_minus_z():
    default = mms.Arm.from_urdf(UR5)
    explicit = mms.Arm.from_urdf(UR5, gravity=(0.0, 0.0, -9.81))
    for q, *_ in states(6, 6):
        np.testing.assert_array_equal(default.gravity(q), explicit.gravity(q))
    # The first joint turns about the vertical: gravity never loads it.
    assert abs(default.gravity(np.full(6, 0.3))[0]) < 1e-12


def test_gravity_scales_the_gravity_torques():
    weak = mms.Arm.from_urdf(PANDA, gravity=np.array([0.0, 0.0, -9.81 / 2]))
    strong = mms.Arm.from_urdf(PANDA)
    q = np.linspace(-1, 1, 7)
    np.testing.assert_allclose(2 * weak.gravity(q), strong.gravity(q), rtol=1e-12, atol=1e-12)


# A scenario's arms.


def test_ur5_team_arms():
    sc = mms.Scenario.from_file(REPO / "scenarios" / "ur5-team.json")
    arm = sc.arm(0)
    assert arm.joints == 6 == sc.m
    assert arm.kind == "urdf"
    assert arm == mms.Arm.from_urdf(UR5)
    assert sc.arm(-1) == sc.arm(sc.n - 1) == arm


def test_panda_team_arms():
    sc = mms.Scenario.from_file(REPO / "scenarios" / "panda-team.json")
    assert sc.arm(0).joints == 7
    q = np.linspace(-1, 1, 7)
    hand = mms.Arm.from_urdf(ROBOTS / "panda-hand.urdf", tip="panda_hand")
    assert sc.arm(3) == hand and hand.locked == {"panda_finger_joint1": 0.0, "panda_finger_joint2": 0.0}
    np.testing.assert_array_equal(sc.arm(3).mass_matrix(q), hand.mass_matrix(q))
    # The hand's 0.73 kg is felt: the same arm without it is lighter at the wrist.
    bare = mms.Arm.from_urdf(PANDA).mass_matrix(q)
    assert hand.mass_matrix(q)[6, 6] > bare[6, 6] and hand.joint_names == mms.Arm.from_urdf(PANDA).joint_names


def test_mixed_payload_arms_differ_by_their_payload():
    sc = mms.Scenario.from_file(REPO / "scenarios" / "mixed-payload.json")
    masses = [a["payload"]["mass"] for a in sc.to_dict()["agents"]["arms"]]
    assert masses[0] == 0.0 and masses[5] == 5.0
    bare = mms.Arm.from_urdf(UR5)
    q = np.array([0.3, -1.0, 1.2, -0.4, 0.8, 0.1])
    g0, g5 = sc.arm(0).gravity(q), sc.arm(5).gravity(q)
    # A massless payload changes nothing; 5 kg loads the joints that lift it.
    np.testing.assert_allclose(g0, bare.gravity(q), rtol=0, atol=1e-12)
    assert np.abs(g5 - g0).max() > 1.0
    assert not np.allclose(sc.arm(5).mass_matrix(q), sc.arm(0).mass_matrix(q))
    # g is linear in the payload mass (same centre of mass on every arm).
    per_kg = (g5 - g0) / 5.0
    for i in range(1, 5):
        gi = sc.arm(i).gravity(q)
        np.testing.assert_allclose(gi - g0, masses[i] * per_kg, rtol=1e-9, atol=1e-12)
    assert "payload=5.0" in repr(sc.arm(5))


def test_scenario_arm_index_out_of_range():
    sc = mms.Scenario.paper()
    with pytest.raises(IndexError, match="99"):
        sc.arm(99)
    with pytest.raises(IndexError):
        sc.arm(sc.n)
    with pytest.raises(IndexError):
        sc.arm(-sc.n - 1)
    assert sc.arm(-sc.n) == sc.arm(0)


# Arguments.


def test_sequences_and_other_dtypes_are_accepted():
    arm = mms.Arm.from_urdf(UR5)
    q = np.array([0.1, -0.5, 0.7, 0.2, -0.3, 0.4])
    expected = arm.gravity(q)
    np.testing.assert_array_equal(arm.gravity(list(q)), expected)
    np.testing.assert_array_equal(arm.gravity(tuple(q)), expected)
    strided = np.zeros(12)
    strided[::2] = q
    np.testing.assert_array_equal(arm.gravity(strided[::2]), expected)
    np.testing.assert_array_equal(arm.gravity(np.zeros(6, dtype=np.int32)), arm.gravity(np.zeros(6)))
    single = q.astype(np.float32)
    np.testing.assert_array_equal(arm.gravity(single), arm.gravity(single.astype(np.float64)))


def test_results_are_new_arrays():
    arm = mms.Arm.planar2()
    q = np.array([0.2, 0.4])
    h = arm.mass_matrix(q)
    h[:] = 0
    assert arm.mass_matrix(q).min() > 0
    a, b = arm.gravity(q), arm.gravity(q)
    assert a is not b and not np.shares_memory(a, b)
    assert h.flags.c_contiguous and h.flags.writeable


@pytest.mark.parametrize(
    ("bad", "shape"),
    [(np.zeros(5), "(5,)"), (np.zeros(7), "(7,)"), (np.zeros((6, 1)), "(6, 1)"), (np.float64(0), "()")],
)
def test_wrong_shape_is_a_value_error_naming_the_argument(bad, shape):
    arm = mms.Arm.from_urdf(UR5)
    good = np.zeros(6)
    message = re.escape(f"expected a float64 array of shape (6,), got {shape}")
    with pytest.raises(ValueError, match="^q: " + message):
        arm.mass_matrix(bad)
    with pytest.raises(ValueError, match="^qd: " + message):
        arm.bias(good, bad)
    with pytest.raises(ValueError, match="^qdd: " + message):
        arm.inverse_dynamics(good, good, bad)
    with pytest.raises(ValueError, match="^tau: " + message):
        arm.forward_dynamics(good, good, bad)


@pytest.mark.parametrize("value", [np.nan, np.inf, -np.inf])
def test_non_finite_is_a_value_error(value):
    arm = mms.Arm.planar2()
    expected = r"^q: expected a float64 array of shape \(2,\) of finite numbers, got .* at index 1"
    with pytest.raises(ValueError, match=expected):
        arm.gravity([0.0, value])
    with pytest.raises(ValueError, match="^qd: "):
        arm.bias([0.0, 0.0], [value, 0.0])
    with pytest.raises(ValueError, match="^gravity: "):
        mms.Arm.from_urdf(UR5, gravity=[0.0, value, -9.81])


def test_unconvertible_is_a_value_error():
    arm = mms.Arm.planar2()
    for bad in ["ab", None, [[0.0, 1.0]], [0.0, "x"], object()]:
        with pytest.raises(ValueError, match="^q: expected a float64 array of shape"):
            arm.gravity(bad)
    with pytest.raises(ValueError, match="^gravity: "):
        mms.Arm.from_urdf(UR5, gravity=[0.0, -9.81])


def link(**changes):
    return {"length": 1.0, "mass": 1.0, "com": 0.5, "inertia": 0.1, **changes}


@pytest.mark.parametrize(
    ("links", "where"),
    [
        ([link(), {"length": 1.0, "mass": 1.0, "com": 0.5}], r"links\[1\]\.inertia: missing"),
        ([link(extra=1.0)], r"links\[0\]\.extra: unknown key"),
        ([link(mass=0.0)], r"links\[0\]\.mass: must be > 0"),
        ([link(), link(length=-1.0)], r"links\[1\]\.length: must be > 0"),
        ([link(inertia=0.0)], r"links\[0\]\.inertia: must be > 0"),
        ([link(com=float("nan"))], r"links\[0\]\.com: must be a finite number"),
        ([link(mass="heavy")], r"links\[0\]\.mass: expected a number"),
        ([link(mass=True)], r"links\[0\]\.mass: expected a number"),
        ([link(), 3.0], r"links\[1\]: expected a dict"),
        ([], r"links: expected 1 to 7 links, got 0"),
        ([link()] * 8, r"links: expected 1 to 7 links, got 8"),
        (link(), r"links: expected a list"),
        ("links", r"links: expected a list"),
        (3, r"links: expected a list"),
    ],
)
def test_bad_links_are_value_errors_naming_the_key(links, where):
    with pytest.raises(ValueError, match="^" + where):
        mms.Arm.planar(links)


def test_links_accept_numpy_numbers_and_tuples():
    links = tuple({k: np.float64(v) for k, v in d.items()} for d in PLANAR3)
    assert mms.Arm.planar(links) == mms.Arm.planar(PLANAR3)
    assert mms.Arm.planar([link()] * 7).joints == 7


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        (dict(m1=0.0), "m1: must be > 0, got 0"),
        (dict(l2=-1.0), "l2: must be > 0, got -1"),
        (dict(lc1=float("nan")), "lc1: must be a finite number"),
        (dict(i2=-0.1), "i2: must be >= 0, got -0.1"),
        (dict(g=float("inf")), "g: must be a finite number"),
    ],
)
def test_bad_planar2_numbers_are_value_errors(kwargs, message):
    with pytest.raises(ValueError, match="^" + message):
        mms.Arm.planar2(**kwargs)


def test_planar_gravity_must_be_finite():
    with pytest.raises(ValueError, match="^g: "):
        mms.Arm.planar(PLANAR3, g=float("nan"))


# Files.


def test_missing_file_is_file_not_found(tmp_path):
    missing = tmp_path / "no-such-robot.urdf"
    with pytest.raises(FileNotFoundError, match="no-such-robot.urdf"):
        mms.Arm.from_urdf(missing)
    with pytest.raises(FileNotFoundError):
        mms.Arm.from_urdf(str(missing))


def test_unreadable_path_is_os_error(tmp_path):
    with pytest.raises(OSError) as info:
        mms.Arm.from_urdf(tmp_path)  # a directory
    assert not isinstance(info.value, FileNotFoundError)


def test_malformed_xml_is_a_value_error(tmp_path):
    path = tmp_path / "bad.urdf"
    path.write_text("<robot name='x'><link name='a'></robot")
    with pytest.raises(ValueError, match="bad.urdf: malformed URDF"):
        mms.Arm.from_urdf(path)


def test_zero_axis_error_names_the_joint(tmp_path):
    text = random_chain_urdf(3, 0).replace('<axis xyz="', '<axis xyz="0 0 0" was="', 1)
    path = tmp_path / "zero.urdf"
    path.write_text(text)
    with pytest.raises(ValueError, match='joint "joint_1": axis has zero length'):
        mms.Arm.from_urdf(path)


def test_more_than_seven_joints_is_a_value_error(tmp_path):
    path = tmp_path / "eight.urdf"
    path.write_text(random_chain_urdf(8, 0))
    with pytest.raises(ValueError, match="8 joints"):
        mms.Arm.from_urdf(path)


def test_relative_path_is_made_absolute(monkeypatch):
    monkeypatch.chdir(ROBOTS)
    arm = mms.Arm.from_urdf("ur5.urdf")
    assert repr(arm) == f'Arm(kind="urdf", joints=6, path="{UR5}")'
    assert arm == mms.Arm.from_urdf(UR5)


# repr, copy, pickle.


def test_repr():
    assert repr(mms.Arm.planar2()) == 'Arm(kind="planar2", joints=2)'
    assert repr(mms.Arm.planar(PLANAR3)) == 'Arm(kind="planar", joints=3)'
    assert repr(mms.Arm.from_urdf(UR5)) == f'Arm(kind="urdf", joints=6, path="{UR5}")'


def test_copy_is_the_same_immutable_arm():
    arm = mms.Arm.planar2()
    assert copy.copy(arm) is arm and copy.deepcopy(arm) is arm


@pytest.mark.parametrize(
    "arm",
    [
        mms.Arm.planar2(m1=2.0, g=1.5),
        mms.Arm.planar(PLANAR3, g=3.0),
        mms.Arm.from_urdf(UR5, gravity=[0.1, 0.2, -9.0]),
        mms.Arm.from_urdf(PANDA),
        mms.Scenario.from_file(REPO / "scenarios" / "mixed-payload.json").arm(4),
    ],
    ids=repr,
)
def test_pickle_round_trip(arm):
    back = pickle.loads(pickle.dumps(arm))
    assert back == arm and repr(back) == repr(arm)
    for q, qd, qdd, tau in states(arm.joints, 7, 2):
        for name in METHODS:
            args = args_of(name, q, qd, qdd, tau)
            np.testing.assert_array_equal(getattr(back, name)(*args), getattr(arm, name)(*args))


def test_arms_of_different_numbers_differ():
    assert mms.Arm.planar2() != mms.Arm.planar2(m2=2.0)
    assert mms.Arm.from_urdf(UR5) != mms.Arm.from_urdf(UR5, gravity=[0, 0, -9.8])
    assert mms.Arm.planar2() != "planar2"


def test_inertia_no_rigid_body_has_is_read_with_a_warning(tmp_path):
    # The first moving link gets moments (0.01, 0.01, 0.05): positive definite, but the
    # largest exceeds the sum of the others, which urdf_gen's own check refuses.
    text = random_chain_urdf(3, 0)
    start = text.index("<inertia ", text.index('<link name="link_1"'))
    end = text.index("/>", start) + 2
    bad = np.diag([0.01, 0.01, 0.05])
    with pytest.raises(ValueError, match="triangle inequality"):
        check_inertia(bad)
    text = (
        text[:start]
        + '<inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.05"/>'
        + text[end:]
    )
    path = tmp_path / "implausible.urdf"
    path.write_text(text)
    with pytest.warns(UserWarning, match='implausible.urdf: link "link_1": principal moments'):
        arm = mms.Arm.from_urdf(path)
    assert arm.joints == 3
    good = tmp_path / "good.urdf"
    good.write_text(random_chain_urdf(3, 0))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        mms.Arm.from_urdf(good)


def test_joint_names_and_limits_are_the_files():
    """A URDF arm's joints carry the file's names and <limit>s, parsed here independently
    with the standard library's XML reader; a planar arm's joints are named and unlimited."""
    import xml.etree.ElementTree as ET

    arm = mms.Arm.from_urdf(PANDA)
    root = ET.parse(PANDA).getroot()
    moving = [j for j in root.iter("joint") if j.get("type") in ("revolute", "continuous")]
    assert arm.joint_names == [j.get("name") for j in moving]
    limits = arm.limits
    assert set(limits) == {"lower", "upper", "velocity", "effort"}
    for key in limits:
        assert limits[key].dtype == np.float64 and limits[key].shape == (7,)
        want = [float(j.find("limit").get(key)) for j in moving]
        np.testing.assert_array_equal(limits[key], want)
    planar = mms.Arm.planar2()
    assert planar.joint_names == ["joint 1", "joint 2"]
    assert np.all(np.isinf(planar.limits["upper"])) and np.all(planar.limits["lower"] < 0)
