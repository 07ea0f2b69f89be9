"""Pinocchio as an independent reference for serial-arm dynamics read from URDF.

`PinocchioArm(path, gravity)` mirrors the arm API the tests expect of mms (joints,
mass_matrix, bias, gravity, inverse_dynamics, forward_dynamics), each computed by Pinocchio
(PyPI package `pin`, imported as `pinocchio`):

    mass_matrix(q)               pin.crba(model, data, q), symmetrised
    bias(q, qd)                  pin.nonLinearEffects(model, data, q, qd)      C(q, q̇) q̇ + g(q)
    gravity(q)                   pin.computeGeneralizedGravity(model, data, q) g(q)
    inverse_dynamics(q, qd, qdd) pin.rnea(model, data, q, qd, qdd)             M q̈ + C q̇ + g
    forward_dynamics(q, qd, tau) pin.aba(model, data, q, qd, tau)              M⁻¹ (τ - C q̇ - g)

Quirks handled here:
- pin.crba fills only the upper triangle of data.M; the lower one is copied from it.
- Gravity: Pinocchio's model.gravity is a spatial motion whose linear part defaults to
  (0, 0, -9.81) in the root (world) frame; it is set to the given vector, so "gravity along
  -y" is gravity=(0, -9.81, 0). g(q) is the torque that holds the arm still, so the equation
  of motion is M q̈ + C q̇ + g = τ (the same sign as in mms).
- `continuous` joints parse as 2-dimensional (cos θ, sin θ) configurations (nq = 2, nv = 1),
  so `configuration(q)` maps joint angles to Pinocchio's q; `revolute` joints are 1-to-1.
- The model must have only 1-DoF revolute joints (fixed joints are merged into their parent
  body by the parser, so a tool link's mass counts); anything else raises ValueError.
- The URDF's root link is fixed to the world (buildModelFromUrdf without a root joint), so
  its inertia does not enter the dynamics.
- Pinocchio's URDF parser (urdfdom) only prints an error for an <inertial> it cannot read (a
  mass that is not a number, say) and builds the model with that link massless. The
  reference reads the masses itself and raises ValueError unless Pinocchio's moving bodies
  carry them all.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Sequence

import numpy as np
import pinocchio as pin

__all__ = ["PinocchioArm", "reference"]


class PinocchioArm:
    """A fixed-base serial arm read from a URDF file by Pinocchio, under the given gravity
    (a 3-vector in the URDF root frame, m/s²)."""

    def __init__(self, path: str | Path, gravity: Sequence[float] = (0.0, 0.0, -9.81)):
        path = Path(path)
        if not path.is_file():
            raise FileNotFoundError(path)
        self._setup(pin.buildModelFromUrdf(str(path)), gravity, path)
        expected = _moving_mass(path)
        parsed = sum(inertia.mass for inertia in self.model.inertias[1:])
        if abs(parsed - expected) > 1e-12 * max(expected, 1.0):
            raise ValueError(
                f"{path}: Pinocchio's bodies carry {parsed} kg, the file's moving links {expected} kg"
            )

    @classmethod
    def reduced(
        cls,
        path: str | Path,
        lock: dict[str, float],
        gravity: Sequence[float] = (0.0, 0.0, -9.81),
    ) -> "PinocchioArm":
        """pin.buildReducedModel of the file with every joint of `lock` held at its value
        (rad, or m for a prismatic joint; a continuous joint's angle), the rest free."""
        path = Path(path)
        full = pin.buildModelFromUrdf(str(path))
        q = pin.neutral(full)
        ids = []
        for name, value in lock.items():
            if not full.existJointName(name):
                raise ValueError(f"{path}: no joint {name!r}")
            jid = full.getJointId(name)
            joint = full.joints[jid]
            if joint.nq == 2:
                q[joint.idx_q : joint.idx_q + 2] = (np.cos(value), np.sin(value))
            else:
                q[joint.idx_q] = value
            ids.append(jid)
        arm = cls.__new__(cls)
        arm._setup(pin.buildReducedModel(full, sorted(ids), q), gravity, path)
        return arm

    def _setup(self, model, gravity: Sequence[float], path: Path) -> None:
        self.model = model
        self.model.gravity.linear = np.asarray(gravity, dtype=float).reshape(3)
        self.data = self.model.createData()
        self._continuous = []
        for joint in self.model.joints[1:]:
            shortname = joint.shortname()
            if joint.nv != 1 or not shortname.startswith(("JointModelR", "JointModelP")):
                raise ValueError(f"{path}: joint {shortname} is not a 1-DoF revolute or prismatic joint")
            # JointModelRUBX/Y/Z, JointModelRevoluteUnboundedUnaligned: continuous (cos, sin).
            self._continuous.append(joint.nq == 2)
        if self.model.nv == 0:
            raise ValueError(f"{path}: no moving joints")

    @property
    def joints(self) -> int:
        return self.model.nv

    def _vector(self, x, name: str) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        if x.shape != (self.model.nv,):
            raise ValueError(f"{name} has shape {x.shape}, expected ({self.model.nv},)")
        return x

    def configuration(self, q) -> np.ndarray:
        """Joint angles → Pinocchio's configuration vector (cos, sin pairs for continuous
        joints)."""
        q = self._vector(q, "q")
        out = []
        for angle, continuous in zip(q, self._continuous):
            out.extend((np.cos(angle), np.sin(angle)) if continuous else (angle,))
        config = np.array(out)
        assert config.shape == (self.model.nq,)
        return config

    def frame_placement(self, q, frame: str) -> np.ndarray:
        """The 4 × 4 pose of the link (BODY) frame `frame` in the root frame."""
        pin.framesForwardKinematics(self.model, self.data, self.configuration(q))
        return self.data.oMf[self.model.getFrameId(frame, pin.BODY)].homogeneous.copy()

    def jacobian(self, q, frame: str) -> np.ndarray:
        """The 6 × nv Jacobian of the link frame's origin, linear rows first, in root-aligned
        axes (LOCAL_WORLD_ALIGNED)."""
        fid = self.model.getFrameId(frame, pin.BODY)
        jacobian = pin.computeFrameJacobian(
            self.model, self.data, self.configuration(q), fid, pin.LOCAL_WORLD_ALIGNED
        )
        # One joint: the 6 × 1 matrix arrives as a vector.
        return np.asarray(jacobian).reshape(6, self.model.nv).copy()

    def mass_matrix(self, q) -> np.ndarray:
        m = pin.crba(self.model, self.data, self.configuration(q)).copy()
        upper = np.triu(m)
        return upper + np.triu(m, 1).T

    def bias(self, q, qd) -> np.ndarray:
        return pin.nonLinearEffects(
            self.model, self.data, self.configuration(q), self._vector(qd, "qd")
        ).copy()

    def gravity(self, q) -> np.ndarray:
        return pin.computeGeneralizedGravity(self.model, self.data, self.configuration(q)).copy()

    def inverse_dynamics(self, q, qd, qdd) -> np.ndarray:
        return pin.rnea(
            self.model,
            self.data,
            self.configuration(q),
            self._vector(qd, "qd"),
            self._vector(qdd, "qdd"),
        ).copy()

    def forward_dynamics(self, q, qd, tau) -> np.ndarray:
        return pin.aba(
            self.model,
            self.data,
            self.configuration(q),
            self._vector(qd, "qd"),
            self._vector(tau, "tau"),
        ).copy()


def _moving_mass(path: Path) -> float:
    """The total mass of every link of the URDF but its root (the fixed base), read directly
    from the XML; ValueError when a mass is not a number."""
    root = ET.parse(path).getroot()
    children = {j.find("child").get("link") for j in root.iter("joint")}
    total = 0.0
    for link in root.iter("link"):
        mass = link.find("inertial/mass")
        if link.get("name") in children and mass is not None:
            try:
                total += float(mass.get("value"))
            except (TypeError, ValueError) as e:
                raise ValueError(f"{path}: link {link.get('name')}: bad mass: {e}") from e
    return total


def reference(path, gravity, q, qd, qdd, tau) -> dict[str, np.ndarray]:
    """Every reference quantity at once: M (symmetric), bias, gravity, the inverse dynamics
    τ(q, q̇, q̈) and the forward dynamics q̈(q, q̇, τ)."""
    arm = PinocchioArm(path, gravity)
    return {
        "mass_matrix": arm.mass_matrix(q),
        "bias": arm.bias(q, qd),
        "gravity": arm.gravity(q),
        "inverse_dynamics": arm.inverse_dynamics(q, qd, qdd),
        "forward_dynamics": arm.forward_dynamics(q, qd, tau),
    }
