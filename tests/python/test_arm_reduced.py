"""mms.Arm.from_urdf(path, tip=, root=, lock=) on robot files that are trees, against
Pinocchio's buildReducedModel of the same file with every joint off the arm locked.

The random robots (seeded) have a torso with a turning head and two arms of random
revolute, continuous and prismatic joints (random origins, axes and inertias); the left arm ends in a
hand with two prismatic fingers and a point-mass force sensor, the right one carries a thin
rod (one principal moment 0). For each choice of tip, root and locks, the joints mms takes
and the positions it holds the others at are checked against what the choice means, then H,
the bias, gravity, RNEA and ABA against Pinocchio's reduced model at random states, to 1e-9
relative (tests/python/test_arm_pinocchio.py's `compare`).
"""

from __future__ import annotations

import numpy as np
import pytest

import mms
from test_arm_pinocchio import compare
from urdf_gen import random_inertia, random_rotation

SEEDS = [0, 1, 2]
LIMIT = 2.0  # every revolute joint's range is [-LIMIT, LIMIT]


def _v(x) -> str:
    return " ".join(repr(float(c)) for c in x)


def _link(name: str, mass: float | None, com=None, inertia=None) -> str:
    if mass is None:
        return f'<link name="{name}"/>'
    i = (np.zeros((3, 3)) if inertia is None else np.asarray(inertia)).astype(float).tolist()
    mass = float(mass)
    return (
        f'<link name="{name}"><inertial><origin xyz="{_v(com)}" rpy="0 0 0"/>'
        f'<mass value="{mass!r}"/><inertia ixx="{i[0][0]!r}" ixy="{i[0][1]!r}" '
        f'ixz="{i[0][2]!r}" iyy="{i[1][1]!r}" iyz="{i[1][2]!r}" izz="{i[2][2]!r}"/>'
        "</inertial></link>"
    )


def _joint(name, kind, parent, child, xyz, rpy, axis, lower=-LIMIT, upper=LIMIT) -> str:
    limit = "" if kind == "continuous" else f'<limit lower="{float(lower)!r}" upper="{float(upper)!r}" effort="50" velocity="3"/>'
    return (
        f'<joint name="{name}" type="{kind}"><origin xyz="{_v(xyz)}" rpy="{_v(rpy)}"/>'
        f'<parent link="{parent}"/><child link="{child}"/><axis xyz="{_v(axis)}"/>{limit}</joint>'
    )


def random_tree(seed: int) -> tuple[str, dict[str, list[str]]]:
    """The URDF text of a random two-arm robot, and the movable joints of each part
    ("head", "left", "right", "fingers") in order from the torso out."""
    rng = np.random.default_rng([7, seed])
    body = lambda name, mass: _link(name, mass, rng.uniform(-0.1, 0.1, 3), random_inertia(rng, mass))
    unit = lambda: (lambda v: v / np.linalg.norm(v))(rng.normal(size=3))
    parts = [
        _link("world", None),
        body("torso", 15.0),
        _joint("torso_fix", "fixed", "world", "torso", [0, 0, 0.8], [0, 0, 0], [1, 0, 0]),
        body("head", 2.0),
        _joint("head_pan", "revolute", "torso", "head", [0, 0, 0.5], [0, 0, 0], unit()),
    ]
    joints = {"head": ["head_pan"], "left": [], "right": [], "fingers": []}
    for side, count in (("left", 4), ("right", 3)):
        parent = "torso"
        for k in range(1, count + 1):
            child = f"{side}_link{k}"
            # The left arm's second joint is continuous, the right arm's prismatic (a slide
            # in the middle of the chain).
            kind = "revolute" if k != 2 else ("continuous" if side == "left" else "prismatic")
            parts.append(body(child, float(rng.uniform(0.5, 3.0))))
            parts.append(_joint(f"{side}_j{k}", kind, parent, child, rng.uniform(-0.3, 0.3, 3), rng.uniform(-np.pi, np.pi, 3), unit()))
            joints[side].append(f"{side}_j{k}")
            parent = child
    parts += [
        body("hand", 0.7),
        _joint("hand_fix", "fixed", "left_link4", "hand", [0.05, 0, 0], [0, 0, 0.4], [1, 0, 0]),
        body("finger_a", 0.02),
        body("finger_b", 0.02),
        _joint("finger_a_joint", "prismatic", "hand", "finger_a", [0, 0.01, 0.06], [0, 0, 0], [0, 1, 0], 0.0, 0.04),
        _joint("finger_b_joint", "prismatic", "hand", "finger_b", [0, -0.01, 0.06], [0, 0, 0], [0, -1, 0], 0.0, 0.04),
        # A force sensor: a point mass welded to the last link.
        _link("ft_sensor", 0.1, [0.01, 0.0, 0.0]),
        _joint("ft_fix", "fixed", "left_link4", "ft_sensor", [0.02, 0, 0], [0, 0, 0], [1, 0, 0]),
        # A thin rod along a random direction: principal moments (0, I, I).
        _link("rod", 0.3, [0.1, 0, 0], (lambda r: r @ np.diag([0.0, 1e-3, 1e-3]) @ r.T)(random_rotation(rng))),
        _joint("rod_fix", "fixed", "right_link3", "rod", [0.04, 0, 0], [0, 0, 0], [1, 0, 0]),
    ]
    joints["fingers"] = ["finger_a_joint", "finger_b_joint"]
    return f'<?xml version="1.0"?><robot name="tree{seed}">{"".join(parts)}</robot>', joints


# (tip, root, lock, the arm's joints: a function of the parts' joints)
CHOICES = [
    ("hand", None, {}, lambda j: j["left"]),
    ("rod", None, {}, lambda j: j["right"]),
    ("left_link2", None, {}, lambda j: j["left"][:2]),
    ("hand", None, {"left_j3": 0.4, "finger_a_joint": 0.03, "head_pan": -1.0}, lambda j: ["left_j1", "left_j2", "left_j4"]),
    ("hand", "left_link1", {}, lambda j: j["left"][1:]),
    ("hand", None, {"left_j2": 2.5}, lambda j: ["left_j1", "left_j3", "left_j4"]),
    # A prismatic joint on the chain: the finger is the arm's fifth joint.
    ("finger_a", None, {}, lambda j: j["left"] + ["finger_a_joint"]),
    ("finger_b", "hand", {}, lambda j: ["finger_b_joint"]),
]


@pytest.fixture(scope="module")
def reduced():
    pytest.importorskip("pinocchio")
    from pinocchio_ref import PinocchioArm

    return PinocchioArm.reduced


@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("case", range(len(CHOICES)))
def test_a_chosen_chain_is_pinocchios_reduced_model(tmp_path, reduced, seed, case):
    text, parts = random_tree(seed)
    path = tmp_path / "tree.urdf"
    path.write_text(text)
    tip, root, lock, chosen = CHOICES[case]
    arm = mms.Arm.from_urdf(path, tip=tip, root=root, lock=lock or None)
    free = chosen(parts)
    assert arm.joint_names == free
    movable = [name for names in parts.values() for name in names]
    # Every other movable joint is held: at its lock value, else 0 (inside every range here).
    expected = {name: float(lock.get(name, 0.0)) for name in movable if name not in free}
    assert arm.locked == expected
    ref = reduced(path, expected)
    rng = np.random.default_rng([seed, case])
    compare(arm, ref, rng)
    # Every link's frame, moving or locked or on the base: its pose and its Jacobian.
    assert sorted(arm.frame_names) == sorted(
        {"world", "torso", "head", "hand", "finger_a", "finger_b", "ft_sensor", "rod"}
        | {f"{side}_link{k}" for side, count in (("left", 4), ("right", 3)) for k in range(1, count + 1)}
    )
    for q in rng.uniform(-np.pi, np.pi, (3, arm.joints)):
        for frame in arm.frame_names:
            np.testing.assert_allclose(
                arm.frame_placement(q, frame), ref.frame_placement(q, frame), rtol=0, atol=1e-12,
                err_msg=f"frame_placement {frame}")
            np.testing.assert_allclose(
                arm.jacobian(q, frame), ref.jacobian(q, frame), rtol=0, atol=1e-12,
                err_msg=f"jacobian {frame}")


def test_a_tree_without_a_tip_is_one_error_that_lists_the_leaves(tmp_path):
    text, _ = random_tree(0)
    path = tmp_path / "tree.urdf"
    path.write_text(text)
    with pytest.raises(ValueError) as e:
        mms.Arm.from_urdf(path)
    said = str(e.value)
    assert 'branching tree at link "torso"' in said
    for leaf in ("head", "finger_a", "finger_b", "ft_sensor", "rod"):
        assert f'"{leaf}"' in said, said
    for choice, message in [
        ({"tip": 3}, "tip: expected a link name (str), got an object of type int"),
        ({"tip": "hand", "root": b"torso"}, "root: expected a link name (str), got an object of type bytes"),
        ({"tip": "hand", "lock": [1, 2]}, "lock: expected a dict {joint name: number}, got an object of type list"),
        ({"tip": "hand", "lock": {"left_j3": "up"}}, 'lock["left_j3"]: expected a number, got an object of type str'),
        ({"tip": "hand", "lock": {3: 0.0}}, "lock: expected a dict {joint name: number}, got a key of type int"),
        ({"tip": "nowhere"}, 'tip: link "nowhere" does not exist'),
        ({"tip": "hand", "root": "right_link1"}, 'tip: link "hand" does not hang from the root link "right_link1"'),
        ({"tip": "hand", "lock": {"knee": 0.0}}, 'lock: joint "knee" does not exist'),
        ({"tip": "hand", "lock": {"finger_a_joint": 0.5}}, 'lock: joint "finger_a_joint": 0.5 is outside its limits [0, 0.04]'),
    ]:
        with pytest.raises(ValueError, match=None) as e:
            mms.Arm.from_urdf(path, **choice)
        assert message in str(e.value), (choice, str(e.value))


def test_a_chosen_arm_pickles_with_its_choice_and_payload(tmp_path):
    import pickle

    text, _ = random_tree(1)
    path = tmp_path / "tree.urdf"
    path.write_text(text)
    arm = mms.Arm.from_urdf(path, tip="hand", lock={"left_j3": 0.4})
    again = pickle.loads(pickle.dumps(arm))
    assert again == arm and again.joint_names == arm.joint_names and again.locked == arm.locked
    q = np.linspace(-1, 1, arm.joints)
    np.testing.assert_array_equal(again.mass_matrix(q), arm.mass_matrix(q))
    heavy = mms.Arm.from_urdf(path, tip="hand", payload={"mass": 2.0, "com": [0.1, 0.0, 0.0]})
    light = mms.Arm.from_urdf(path, tip="hand")
    assert heavy != light and pickle.loads(pickle.dumps(heavy)) == heavy
    q = np.linspace(-1, 1, heavy.joints)
    assert heavy.gravity(q).tolist() != light.gravity(q).tolist()
    with pytest.raises(ValueError, match=r"payload\.mass: must be >= 0"):
        mms.Arm.from_urdf(path, tip="hand", payload={"mass": -1.0, "com": [0, 0, 0]})
    with pytest.raises(ValueError, match=r"payload\.size: unknown key"):
        mms.Arm.from_urdf(path, tip="hand", payload={"mass": 1.0, "com": [0, 0, 0], "size": 1})


def test_frames_are_named_and_only_urdf_arms_have_them(tmp_path):
    text, _ = random_tree(0)
    path = tmp_path / "tree.urdf"
    path.write_text(text)
    arm = mms.Arm.from_urdf(path, tip="hand")
    q = np.zeros(arm.joints)
    placement, jacobian = arm.frame_placement(q, "hand"), arm.jacobian(q, "hand")
    assert placement.shape == (4, 4) and placement.dtype == np.float64
    assert jacobian.shape == (6, arm.joints)
    np.testing.assert_array_equal(placement[3], [0, 0, 0, 1])
    # The base does not move; a locked arm's links move with the base.
    assert not arm.jacobian(q, "world").any() and not arm.jacobian(q, "right_link3").any()
    with pytest.raises(ValueError, match=r'frame: no link "gripper" in the file \(its links: "world"'):
        arm.frame_placement(q, "gripper")
    with pytest.raises(ValueError, match=r"q: expected a float64 array of shape"):
        arm.jacobian(np.zeros(arm.joints + 1), "hand")
    planar = mms.Arm.planar2()
    assert planar.frame_names == []
    with pytest.raises(ValueError, match="jacobian: only URDF arms have named frames, this arm is planar2"):
        planar.jacobian([0.0, 0.0], "link1")
