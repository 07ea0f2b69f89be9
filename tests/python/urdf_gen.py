"""Random serial-chain URDFs for testing arm dynamics against an independent reference.

Pure Python and NumPy. Every chain is a line of revolute joints with random joint origins
(xyz in ±0.5 m, rpy in ±π), random unit axes, random link masses (0.1–10 kg), random centres
of mass and random physically valid inertia tensors, optionally ending in a fixed tool link
that carries mass of its own. The same (joints, seed, tool) always gives the same text.

Physical validity of the inertias: a rigid body's rotational inertia about its centre of mass
is I = tr(S) 1 - S for S = ∫ r rᵀ dm, a positive semi-definite second-moment matrix. Drawing
S's eigenvalues a, b, c > 0 gives principal moments (b + c, a + c, a + b), which are positive
and satisfy the triangle inequality strictly; rotating by a random rotation R gives
I = R diag(...) Rᵀ, which is positive definite with the same eigenvalues.

    python3 tests/python/urdf_gen.py 6 --seed 3 --tool > /tmp/chain.urdf
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

__all__ = [
    "random_chain_urdf",
    "write_random_chain",
    "random_rotation",
    "random_inertia",
    "check_inertia",
]


def random_rotation(rng: np.random.Generator) -> np.ndarray:
    """A rotation matrix uniform over SO(3) (from a normalised Gaussian quaternion)."""
    v = rng.normal(size=4)
    w, x, y, z = v / np.linalg.norm(v)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def random_inertia(rng: np.random.Generator, mass: float) -> np.ndarray:
    """A random rotational inertia about the centre of mass of a body of this mass: the second
    moments a, b, c are mass × U(0.0005, 0.05) m² (bodies of a few cm to a few dm), the
    principal moments (b + c, a + c, a + b), rotated by a random rotation."""
    a, b, c = mass * rng.uniform(0.0005, 0.05, size=3)
    r = random_rotation(rng)
    inertia = r @ np.diag([b + c, a + c, a + b]) @ r.T
    return 0.5 * (inertia + inertia.T)


def check_inertia(inertia: np.ndarray, rtol: float = 1e-12) -> None:
    """Raises ValueError unless `inertia` is symmetric, positive definite and its principal
    moments satisfy the triangle inequality (each at most the sum of the other two)."""
    inertia = np.asarray(inertia, dtype=float)
    if inertia.shape != (3, 3):
        raise ValueError(f"inertia is not a 3×3 matrix: {inertia}")
    if not np.allclose(inertia, inertia.T, rtol=0, atol=rtol * np.abs(inertia).max()):
        raise ValueError(f"inertia is not symmetric: {inertia}")
    moments = np.linalg.eigvalsh(inertia)
    if moments[0] <= 0:
        raise ValueError(f"inertia is not positive definite: principal moments {moments}")
    tol = rtol * moments.sum()
    if moments[2] > moments[0] + moments[1] + tol:
        raise ValueError(f"principal moments {moments} break the triangle inequality")


def _f(x: float) -> str:
    """A float as text that reads back to the same double."""
    return repr(float(x))


def _vec(v) -> str:
    return " ".join(_f(x) for x in v)


def _inertial(mass: float, com: np.ndarray, inertia: np.ndarray, indent: str) -> str:
    i = inertia
    return (
        f"{indent}<inertial>\n"
        f'{indent}  <origin xyz="{_vec(com)}" rpy="0 0 0"/>\n'
        f'{indent}  <mass value="{_f(mass)}"/>\n'
        f'{indent}  <inertia ixx="{_f(i[0, 0])}" ixy="{_f(i[0, 1])}" ixz="{_f(i[0, 2])}" '
        f'iyy="{_f(i[1, 1])}" iyz="{_f(i[1, 2])}" izz="{_f(i[2, 2])}"/>\n'
        f"{indent}</inertial>\n"
    )


def random_chain_urdf(joints: int, seed: int, tool: bool = False) -> str:
    """The URDF text of a random serial chain of `joints` revolute joints (seeded by `seed`);
    with `tool`, a fixed joint at the end carries a tool link with its own mass and inertia.

    The base link has no inertial (it is fixed, so its mass never enters the dynamics); every
    moving link, and the tool, has a full <inertial>."""
    if joints < 1:
        raise ValueError(f"a chain needs at least one joint, got {joints}")
    rng = np.random.default_rng([joints, seed, int(tool)])
    name = f"random_chain_{joints}_seed{seed}{'_tool' if tool else ''}"
    out = [
        '<?xml version="1.0"?>\n',
        "<!-- A random serial chain from tests/python/urdf_gen.py: "
        f"random_chain_urdf({joints}, {seed}, tool={tool}). -->\n",
        f'<robot name="{name}">\n',
        '  <link name="link_0"/>\n',
    ]

    def body(link: str) -> str:
        mass = rng.uniform(0.1, 10.0)
        com = rng.uniform(-0.3, 0.3, size=3)
        inertia = random_inertia(rng, mass)
        check_inertia(inertia)
        return f'  <link name="{link}">\n' + _inertial(mass, com, inertia, "    ") + "  </link>\n"

    for j in range(1, joints + 1):
        xyz = rng.uniform(-0.5, 0.5, size=3)
        rpy = rng.uniform(-np.pi, np.pi, size=3)
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        out.append(
            f'  <joint name="joint_{j}" type="revolute">\n'
            f'    <parent link="link_{j - 1}"/>\n'
            f'    <child link="link_{j}"/>\n'
            f'    <origin xyz="{_vec(xyz)}" rpy="{_vec(rpy)}"/>\n'
            f'    <axis xyz="{_vec(axis)}"/>\n'
            '    <limit lower="-3.14159" upper="3.14159" effort="100" velocity="10"/>\n'
            "  </joint>\n"
        )
        out.append(body(f"link_{j}"))
    if tool:
        xyz = rng.uniform(-0.5, 0.5, size=3)
        rpy = rng.uniform(-np.pi, np.pi, size=3)
        out.append(
            '  <joint name="tool_joint" type="fixed">\n'
            f'    <parent link="link_{joints}"/>\n'
            '    <child link="tool"/>\n'
            f'    <origin xyz="{_vec(xyz)}" rpy="{_vec(rpy)}"/>\n'
            "  </joint>\n"
        )
        out.append(body("tool"))
    out.append("</robot>\n")
    return "".join(out)


def write_random_chain(path: str | Path, joints: int, seed: int, tool: bool = False) -> Path:
    """Writes random_chain_urdf(joints, seed, tool) to `path`; returns the path."""
    path = Path(path)
    path.write_text(random_chain_urdf(joints, seed, tool))
    return path


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description="Print a random serial-chain URDF.")
    parser.add_argument("joints", type=int)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--tool", action="store_true", help="end in a fixed tool link with mass")
    args = parser.parse_args(argv)
    sys.stdout.write(random_chain_urdf(args.joints, args.seed, args.tool))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
