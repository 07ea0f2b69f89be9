"""Forward kinematics (mms.Arm.forward_kinematics) against the closed form and Pinocchio, and
Trajectory.animate: the GIF decodes (pillow) with its frames and size, shows the agents'
colours, is the CLI's byte for byte, and bad requests raise ValueError writing nothing."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

import mms
from robots import ROBOTS, shipped_arm, shipped_reference

REPO = Path(__file__).resolve().parents[2]
# The agent colours of mms-draw (Tableau 10).
COLORS = [(31, 119, 180), (255, 127, 14), (44, 160, 44), (214, 39, 40), (148, 103, 189), (140, 86, 75)]


def test_planar2_is_the_closed_form() -> None:
    arm = mms.Arm.planar2(l1=0.7, l2=1.3)
    rng = np.random.default_rng(0)
    for q in rng.uniform(-np.pi, np.pi, (5, 2)):
        p = arm.forward_kinematics(q)
        elbow = 0.7 * np.array([np.cos(q[0]), np.sin(q[0]), 0.0])
        tip = elbow + 1.3 * np.array([np.cos(q.sum()), np.sin(q.sum()), 0.0])
        np.testing.assert_allclose(p, [np.zeros(3), elbow, tip], atol=1e-12)


def test_planar_arm_is_the_sum_of_its_links() -> None:
    lengths = [0.5, 1.2, 0.8]
    arm = mms.Arm.planar([{"length": l, "mass": 1.0, "com": l / 2, "inertia": 0.1} for l in lengths])
    q = np.array([0.3, -1.0, 2.0])
    theta = np.cumsum(q)
    steps = np.stack([np.array(lengths) * np.cos(theta), np.array(lengths) * np.sin(theta), np.zeros(3)], 1)
    expected = np.vstack([np.zeros(3), np.cumsum(steps, 0)])
    np.testing.assert_allclose(arm.forward_kinematics(q), expected, atol=1e-12)
    with pytest.raises(ValueError):
        arm.forward_kinematics([0.0, 1.0])


@pytest.mark.parametrize("path", ROBOTS, ids=[p.stem for p in ROBOTS])
def test_urdf_joints_are_pinocchios_joint_placements(path: Path) -> None:
    pin = pytest.importorskip("pinocchio")

    arm = shipped_arm(path)
    ref = shipped_reference(path)
    rng = np.random.default_rng(1)
    for q in rng.uniform(-np.pi, np.pi, (4, arm.joints)):
        pin.forwardKinematics(ref.model, ref.data, ref.configuration(q))
        placements = ref.data.oMi[1:]
        joints = np.array([m.translation for m in placements])
        # The tip: the end of a uniform last link, twice its centre of mass in its frame.
        tip = placements[-1].act(2.0 * ref.model.inertias[arm.joints].lever)
        np.testing.assert_allclose(arm.forward_kinematics(q), np.vstack([joints, tip]), atol=1e-9)


@pytest.fixture(scope="module")
def four_seconds() -> mms.Scenario:
    return mms.Scenario.paper().with_overrides(["simulation.duration=4"])


def frames_of(path: Path):
    """Every frame of a GIF as an RGB array (pillow composes the partial frames)."""
    from PIL import Image, ImageSequence

    with Image.open(path) as image:
        return [np.asarray(frame.convert("RGB")) for frame in ImageSequence.Iterator(image)]


def test_animation_decodes_with_its_frames_and_shows_the_arms(four_seconds, tmp_path: Path) -> None:
    pytest.importorskip("PIL")
    traj = mms.Simulation(four_seconds, seed=1).run(every=10)
    path = tmp_path / "run.gif"
    info = traj.animate(path, fps=10, duration=2.0)
    assert info["frames"] == 20 and (info["width"], info["height"]) == (960, 480)
    assert info["bytes"] == path.stat().st_size
    assert sorted(os.listdir(tmp_path)) == ["run.gif"]
    frames = frames_of(path)
    assert len(frames) == 20
    assert frames[0].shape == (480, 960, 3)
    # Every agent's links in its colour in the arms' panel (the left 60 %) of every frame.
    for k, frame in enumerate(frames):
        arms = frame[:, : int(0.6 * 960)]
        for i, c in enumerate(COLORS):
            drawn = np.all(arms == c, axis=2).sum()
            assert drawn > 50, f"frame {k}: agent {i}'s colour {c} on {drawn} pixels"


def test_the_same_gif_as_the_cli(four_seconds, tmp_path: Path, cli: Path, scenario_file) -> None:
    # 21 frames over the 400 periods: one every 20 periods, recorded by both.
    traj = mms.Simulation(four_seconds, seed=1).run(every=20)
    traj.animate(tmp_path / "py.gif", fps=10, duration=2.1)
    import subprocess

    subprocess.run(
        [str(cli), "simulate", str(scenario_file(four_seconds)), "--seed", "1"]
        + ["--animate", str(tmp_path / "cli.gif"), "--fps", "10", "--duration", "2.1"],
        check=True,
        capture_output=True,
    )
    assert (tmp_path / "py.gif").read_bytes() == (tmp_path / "cli.gif").read_bytes()


def test_bad_requests_raise_value_error_and_write_nothing(four_seconds, tmp_path: Path, monkeypatch) -> None:
    traj = mms.Simulation(four_seconds, seed=1).run(every=50)
    with pytest.raises(ValueError, match=r"expected a \.gif or \.mp4 file name"):
        traj.animate(tmp_path / "run.avi")
    with pytest.raises(ValueError, match="does not exist"):
        traj.animate(tmp_path / "no" / "run.gif")
    with pytest.raises(ValueError, match="fps 0"):
        traj.animate(tmp_path / "run.gif", fps=0)
    with pytest.raises(ValueError, match="plane 0,3"):
        traj.animate(tmp_path / "run.gif", plane=(0, 3))
    monkeypatch.setenv("PATH", str(tmp_path))
    with pytest.raises(ValueError, match="needs ffmpeg, which is not on PATH"):
        traj.animate(tmp_path / "run.mp4")
    assert os.listdir(tmp_path) == []
