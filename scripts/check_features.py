#!/usr/bin/env python3
"""Checks that the workspace's tests, the CLI and the Python wheel resolve one feature set for
every crate they share, pyo3's own crates and the binding aside.

A crate whose features differ between two builds is compiled twice, and so is everything
above it. When the difference reaches mms-core or anything under it, `maturin develop` after
`cargo test --workspace` (as scripts/test runs them), or the wheel after the CLI, compiles the
kernels again: minutes on a 2-core machine. The usual cause is a new dev-dependency that turns
on a feature of a shared crate; the cure is to ask for that feature in a normal dependency
(see the "Feature unification only" entries in the crates' Cargo.toml).

Usage: scripts/check_features.py   (exit 1 and the differing crates, if any)
"""

import subprocess
import sys

TARGET = subprocess.run(
    ["rustc", "-vV"], capture_output=True, text=True, check=True
).stdout.split("host: ")[1].split()[0]

# Crates whose features may differ: the binding turns on pyo3's extension-module (maturin's
# build of the extension), and only the binding and pyo3's own crates are above it.
EXPECTED = {"mms-py", "pyo3", "pyo3-build-config", "pyo3-ffi"}


def features(*args: str) -> dict[str, set[str]]:
    """Package "name version" -> the features cargo resolves for it, for one build."""
    out = subprocess.run(
        ["cargo", "tree", "--target", TARGET, "--prefix", "none",
         "-f", "{p} {f}", "-e", *args],
        capture_output=True, text=True, check=True,
    ).stdout
    found: dict[str, set[str]] = {}
    for line in out.splitlines():
        parts = line.split()
        if len(parts) < 2 or not parts[1].startswith("v"):
            continue
        names = {f for p in parts[2:] for f in p.split(",") if f != "(*)"}
        found.setdefault(f"{parts[0]} {parts[1]}", set()).update(names)
    return found


def main() -> int:
    builds = {
        "cargo test --workspace": features("features", "--workspace"),
        "cargo build -p mms-cli": features("features,normal,build", "-p", "mms-cli"),
        "maturin (mms-py)": features(
            "features,normal,build", "-p", "mms-py", "--features", "extension-module"
        ),
    }
    names = list(builds)
    problems = []
    for i, a in enumerate(names):
        for b in names[i + 1:]:
            for crate in sorted(builds[a].keys() & builds[b].keys()):
                if crate.split()[0] in EXPECTED:
                    continue
                fa, fb = builds[a][crate], builds[b][crate]
                if fa != fb:
                    problems.append(
                        f"{crate}: {a} only {sorted(fa - fb)}, {b} only {sorted(fb - fa)}"
                    )
    if problems:
        print("feature sets differ, so these builds compile the shared crates twice:")
        print("\n".join(f"  {p}" for p in problems))
        return 1
    print(f"one feature set for every shared crate of: {', '.join(names)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
