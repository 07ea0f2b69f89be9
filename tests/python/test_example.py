"""examples/python_controller.py: the paper's law in NumPy reproduces the built-in run."""

from __future__ import annotations

import subprocess
import sys


def run_example(repo, *args: str) -> str:
    proc = subprocess.run(
        [sys.executable, str(repo / "examples" / "python_controller.py"), *args],
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return proc.stdout


def test_numpy_controller_reproduces_the_paper_run(repo):
    out = run_example(repo)
    lines = out.strip().splitlines()
    # implicit-local over the whole horizon, explicit over 10 periods; each with the NumPy
    # controller owning its estimator (full) and with the built-in estimator (torque).
    assert len(lines) == 4 and all(line.endswith("ok") for line in lines), out
    assert "implicit-local   full:  5000 periods" in out
    assert "explicit torque:    10 periods" in out


def test_numpy_controller_with_bounded_shaping_and_another_run(repo):
    out = run_example(
        repo, "--scenario", str(repo / "scenarios" / "tanh-sat.json"), "--seed", "3", "--run", "2",
        "--periods", "500",
    )
    assert out.count(" ok") == 4, out
