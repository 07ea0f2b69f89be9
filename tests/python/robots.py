"""The robot files shipped under scenarios/robots/, and how each is read: most are one chain;
`panda-hand.urdf` is a tree (an arm with a hand whose two fingers are prismatic), read with
its tip chosen and its fingers locked. For the tests that go over every shipped robot."""

from __future__ import annotations

from pathlib import Path

import mms

REPO = Path(__file__).resolve().parents[2]
ROBOTS = sorted((REPO / "scenarios" / "robots").glob("*.urdf"))

# mms.Arm.from_urdf's choice of chain for the files that need one, and the joints that choice
# locks (with the positions they are held at), which Pinocchio's reduced model must lock too.
CHOICE: dict[str, dict] = {"panda-hand": {"tip": "panda_hand"}}
LOCKED: dict[str, dict[str, float]] = {
    "panda-hand": {"panda_finger_joint1": 0.0, "panda_finger_joint2": 0.0}
}


def shipped_arm(path: Path | str, **kwargs) -> mms.Arm:
    """mms's arm of a shipped robot file, with the file's choice of chain."""
    return mms.Arm.from_urdf(path, **CHOICE.get(Path(path).stem, {}), **kwargs)


def shipped_reference(path: Path | str, gravity=(0.0, 0.0, -9.81)):
    """Pinocchio's model of the same arm: the file's, or its reduced model with the joints
    the choice locks held where mms holds them."""
    from pinocchio_ref import PinocchioArm

    stem = Path(path).stem
    if stem in LOCKED:
        return PinocchioArm.reduced(path, LOCKED[stem], gravity)
    return PinocchioArm(path, gravity)
