"""Shared fixtures of the Python tests: the repository, the CLI binary, scenarios."""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

import pytest

import mms

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def repo() -> Path:
    return REPO


@pytest.fixture(scope="session")
def cli() -> Path:
    """The mms-cli binary: $MMS_CLI, or <repo>/target/debug/mms-cli."""
    path = Path(os.environ.get("MMS_CLI", REPO / "target" / "debug" / "mms-cli"))
    if not path.is_file():
        pytest.skip(
            f"mms-cli not found at {path}: build it with `cargo build -p mms-cli` "
            "or point MMS_CLI at it"
        )
    return path


@pytest.fixture
def run_cli(cli: Path):
    """Runs mms-cli with the given arguments, failing the test with its stderr if it exits
    non-zero."""

    def run(*args: object) -> subprocess.CompletedProcess[str]:
        proc = subprocess.run([str(cli), *map(str, args)], capture_output=True, text=True)
        if proc.returncode != 0:
            pytest.fail(f"mms-cli {' '.join(map(str, args))} exited {proc.returncode}:\n{proc.stderr}")
        return proc

    return run


@pytest.fixture
def scenario_file(tmp_path: Path):
    """Writes a scenario's canonical JSON for the CLI to read; returns the path."""

    def write(scenario: mms.Scenario) -> Path:
        path = tmp_path / "scenario.json"
        path.write_text(json.dumps(scenario.to_dict()))
        return path

    return write


@pytest.fixture(scope="session")
def paper() -> mms.Scenario:
    return mms.Scenario.paper()


@pytest.fixture(scope="session")
def short(paper: mms.Scenario) -> mms.Scenario:
    """The paper over 2 s."""
    d = paper.to_dict()
    d["simulation"]["duration"] = 2
    return mms.Scenario.from_dict(d)
