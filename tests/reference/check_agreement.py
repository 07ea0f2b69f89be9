#!/usr/bin/env python3
"""Compare the Rust simulator (mms-cli) with the NumPy reference model.

For one seeded random initial state (each element of q, q̇, a uniform on
[-6, 6], docs/model.md#monte-carlo-runs) both implementations run the same scenario and the final
(q, q̇, a) must agree to max |difference| ≤ 1e-9 (absolute).  Cases:

  (a) scenarios/paper.json, implicit-local, 5.0 s  (500 periods at 10 ms)
  (b) scenarios/paper.json, explicit,       0.1 s  (10 periods; the explicit
      loop amplifies rounding differences, docs/model.md#discretisations "Sensitivity")
  (c) optional: --switching PATH, implicit-local, the scenario's own duration
      (or --switching-duration).

With --imperfections, five more cases on the same scenario and initial state as
(a), implicit-local, 5.0 s, each with one top-level ``imperfections`` object
(the reference's semantics: reference_model.py's docstring and Imperfections):

  (d) a true arm: the scenario's planar2 arm with m1 = 1.3, m2 = 0.8,
      lc2 = 0.45, i2 = 0.1 as imperfections.plant.arm
  (e) torque_limit [60, 25]
  (f) disturbance sinusoid, amplitude [5, 2], frequency 0.5 Hz, phase_step 0.7
  (g) delay 3 periods
  (h) all four at once

The Rust CLI is called as

  MMS_CLI simulate SCENARIO --initial INITIAL.json --final FINAL.json \
      --set simulation.duration=D --set simulation.discretization=X \
      [--set imperfections=JSON]

(the whole object in one override, so it works whether or not the file has the
key).  Until mms accepts ``imperfections`` these cases fail (mms-cli's error is
printed), which is why they only run when asked for.

with MMS_CLI from --mms, else the environment variable MMS_CLI, else
<repo>/target/debug/mms-cli.  Exit status: 0 all passed, 1 a case failed
(including mms-cli exiting non-zero), 2 the binary or a scenario is missing.

Usage:  python tests/reference/check_agreement.py [--mms PATH] [--scenario PATH]
            [--switching PATH] [--imperfections] [--seed N] [--tol 1e-9]
"""

from __future__ import annotations

import argparse
import json
import os
import shlex
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]
sys.path.insert(0, str(HERE))

import reference_model as rm  # noqa: E402


def random_initial(n: int, m: int, seed: int) -> dict:
    rng = np.random.default_rng(seed)
    return {k: rng.uniform(-6.0, 6.0, (n, m)).tolist() for k in ("q", "qd", "a")}


def run_rust(mms: Path, scenario: Path, initial: dict, duration: float,
             discretization: str, workdir: Path, extra: list[str] = ()) -> dict:
    init_path = workdir / "initial.json"
    final_path = workdir / "final.json"
    init_path.write_text(json.dumps(initial))
    if final_path.exists():
        final_path.unlink()
    cmd = [str(mms), "simulate", str(scenario),
           "--initial", str(init_path), "--final", str(final_path),
           "--set", f"simulation.duration={duration!r}",
           "--set", f"simulation.discretization={discretization}"]
    for assignment in extra:
        cmd += ["--set", assignment]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0:
        raise RuntimeError(f"mms-cli exited {proc.returncode}: {shlex.join(cmd)}\n"
                           f"{proc.stderr.strip()}")
    return json.loads(final_path.read_text())


def run_case(name: str, mms: Path, scenario: Path, duration: float,
             discretization: str, seed: int, tol: float, workdir: Path,
             extra: list[str] = ()) -> bool:
    spec = json.loads(scenario.read_text())
    spec = rm.apply_set(spec, f"simulation.duration={duration!r}")
    spec = rm.apply_set(spec, f"simulation.discretization={discretization}")
    for assignment in extra:
        spec = rm.apply_set(spec, assignment)
    sc = rm.Scenario(spec)
    periods = int(round(duration / sc.h))
    initial = random_initial(sc.n, sc.m, seed)

    ref = rm.run(spec, initial, periods)
    rust = run_rust(mms, scenario, initial, duration, discretization, workdir, extra)

    ok = True
    diffs = {}
    for key in ("q", "qd", "a"):
        r, p = np.asarray(rust[key], dtype=float), np.asarray(ref[key], dtype=float)
        if r.shape != p.shape:
            print(f"  {key}: shape {r.shape} from mms-cli, {p.shape} from the reference")
            ok = False
            continue
        diffs[key] = float(np.max(np.abs(r - p))) if np.all(np.isfinite(r)) else float("inf")
        ok &= diffs[key] <= tol
    dt_t = abs(float(rust.get("t", float("nan"))) - ref["t"])
    if not dt_t <= 1e-12:
        print(f"  t: mms-cli {rust.get('t')!r}, reference {ref['t']!r}")
        ok = False
    verdict = "PASS" if ok else "FAIL"
    shown = ", ".join(f"max|d{k}| = {v:.3e}" for k, v in diffs.items())
    print(f"{verdict} {name}: {discretization}, {duration} s ({periods} periods): {shown}")
    return ok


def imperfection_cases(scenario: Path) -> list[tuple[str, dict]]:
    """Cases (d)-(h): (label, the imperfections object)."""
    agents = json.loads(scenario.read_text())["agents"]
    nominal = agents.get("arm") or agents.get("model")
    if not isinstance(nominal, dict) or nominal.get("type", "planar2") != "planar2":
        raise ValueError("--imperfections needs a scenario with one planar2 arm "
                         "(agents.arm or agents.model)")
    true_arm = {**nominal, "type": "planar2", "m1": 1.3, "m2": 0.8, "lc2": 0.45, "i2": 0.1}
    parts = {
        "plant": {"arm": true_arm},
        "torque_limit": [60.0, 25.0],
        "disturbance": {"type": "sinusoid", "amplitude": [5.0, 2.0], "frequency": 0.5,
                        "phase_step": 0.7},
        "delay": 3,
    }
    return [("(d) true arm", {"plant": parts["plant"]}),
            ("(e) torque limit", {"torque_limit": parts["torque_limit"]}),
            ("(f) disturbance", {"disturbance": parts["disturbance"]}),
            ("(g) delay", {"delay": parts["delay"]}),
            ("(h) all four", parts)]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="Rust mms vs NumPy reference model")
    ap.add_argument("--mms", default=None, help="path to mms-cli (default $MMS_CLI or "
                    "<repo>/target/debug/mms-cli)")
    ap.add_argument("--scenario", default=str(REPO / "scenarios" / "paper.json"))
    ap.add_argument("--switching", default=None, help="switching-topology scenario")
    ap.add_argument("--switching-duration", type=float, default=None,
                    help="duration of case (c) in s (default: the scenario's own)")
    ap.add_argument("--imperfections", action="store_true",
                    help="also run cases (d)-(h): a true arm, a torque limit, a disturbance, "
                    "a delay, and all four (needs an mms that accepts 'imperfections')")
    ap.add_argument("--seed", type=int, default=20160501)
    ap.add_argument("--tol", type=float, default=1e-9)
    args = ap.parse_args(argv)

    mms = Path(args.mms or os.environ.get("MMS_CLI") or REPO / "target" / "debug" / "mms-cli")
    if not mms.is_absolute():          # relative paths are relative to the repo root
        mms = REPO / mms
    if not (mms.is_file() and os.access(mms, os.X_OK)):
        print(f"error: mms-cli not found or not executable at {mms} "
              f"(build it with `cargo build`, or pass --mms PATH / set MMS_CLI)",
              file=sys.stderr)
        return 2
    scenario = Path(args.scenario)
    if not scenario.is_file():
        print(f"error: scenario not found: {scenario}", file=sys.stderr)
        return 2

    cases = [("(a)", scenario, 5.0, "implicit-local", args.seed, []),
             ("(b)", scenario, 0.1, "explicit", args.seed, [])]
    if args.switching:
        sw = Path(args.switching)
        if not sw.is_file():
            print(f"error: switching scenario not found: {sw}", file=sys.stderr)
            return 2
        duration = args.switching_duration
        if duration is None:
            duration = float(json.loads(sw.read_text())["simulation"]["duration"])
        cases.append(("(c)", sw, duration, "implicit-local", args.seed + 1, []))
    if args.imperfections:
        try:
            extra_cases = imperfection_cases(scenario)
        except (ValueError, KeyError) as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 2
        for label, imp in extra_cases:
            cases.append((label, scenario, 5.0, "implicit-local", args.seed,
                          [f"imperfections={json.dumps(imp)}"]))

    passed = failed = 0
    with tempfile.TemporaryDirectory(prefix="mms-agree-") as tmp:
        for name, path, duration, disc, seed, extra in cases:
            try:
                ok = run_case(name, mms, path, duration, disc, seed, args.tol, Path(tmp),
                              extra)
            except (RuntimeError, OSError, ValueError, KeyError) as exc:
                print(f"FAIL {name}: {disc}, {duration} s: {exc}")
                ok = False
            passed += ok
            failed += not ok
    print(f"{passed} passed, {failed} failed")
    return 0 if failed == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
