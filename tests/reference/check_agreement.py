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

Always, four cases with a manipulator as the leader (docs/model.md#master-arm), on the same
initial state as (a), implicit-local, 5.0 s: besides the final (q, q̇, a), the
master's (q0, q̇0, a0, τ0) and the five errors at every sample of mms-cli's
``--out`` trajectory (its ``leader`` object) must agree to the same tolerance:

  (i)   scenarios/master-slave.json (track, continuous servo)
  (ii)  scenarios/master-slave-sampled.json (track, sampled servo)
  (iii) master-slave.json with --set leader.drive=<a torque drive> (continuous)
  (iv)  the same drive, servo sampled, and the master started at rest
        (--set leader.initial={"q": [30, 0]}, qd left to its default)

The Rust CLI is called as

  MMS_CLI simulate SCENARIO --initial INITIAL.json --final FINAL.json \
      --set simulation.duration=D --set simulation.discretization=X \
      [--set imperfections=JSON] [--set leader.drive=JSON ...] [--out TRAJ.json --every 1]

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
             discretization: str, workdir: Path, extra: list[str] = (),
             trajectory: bool = False):
    """mms-cli's final state; with ``trajectory`` also its --out trajectory
    (JSON, every period): returns (final, trajectory or None)."""
    init_path = workdir / "initial.json"
    final_path = workdir / "final.json"
    traj_path = workdir / "traj.json"
    init_path.write_text(json.dumps(initial))
    for path in (final_path, traj_path):
        if path.exists():
            path.unlink()
    cmd = [str(mms), "simulate", str(scenario),
           "--initial", str(init_path), "--final", str(final_path),
           "--set", f"simulation.duration={duration!r}",
           "--set", f"simulation.discretization={discretization}"]
    if trajectory:
        cmd += ["--out", str(traj_path), "--every", "1"]
    for assignment in extra:
        cmd += ["--set", assignment]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0:
        raise RuntimeError(f"mms-cli exited {proc.returncode}: {shlex.join(cmd)}\n"
                           f"{proc.stderr.strip()}")
    traj = json.loads(traj_path.read_text()) if trajectory else None
    return json.loads(final_path.read_text()), traj


def max_abs_diff(rust, ref) -> tuple[float, str | None]:
    """max |rust − ref| (inf if mms-cli's values are not finite), or a shape complaint."""
    r, p = np.asarray(rust, dtype=float), np.asarray(ref, dtype=float)
    if r.shape != p.shape:
        return float("inf"), f"shape {r.shape} from mms-cli, {p.shape} from the reference"
    if not np.all(np.isfinite(r)):
        return float("inf"), None
    return float(np.max(np.abs(r - p))), None


def compare_master_trajectory(sc, periods: int, traj: dict, tol: float):
    """The master leader's samples of mms-cli's --out trajectory (its ``leader``
    object: q, qd, a, tau per sample) against the reference's master_run at
    t_0 .. t_N.  Returns (ok, {key: max |difference|}, complaints)."""
    ok, diffs, notes = True, {}, []
    lead = traj.get("leader")
    if not isinstance(lead, dict):
        return False, diffs, ["the --out trajectory has no 'leader' object"]
    ref = rm.master_run(sc, periods)
    t_rust = np.asarray(traj.get("t", []), dtype=float)
    if t_rust.shape != ref["t"].shape or np.max(np.abs(t_rust - ref["t"])) > 1e-12:
        return False, diffs, [f"trajectory times: {t_rust.shape[0]} samples from mms-cli, "
                              f"{ref['t'].shape[0]} expected (t_0..t_{periods})"]
    for key in ("q", "qd", "a", "tau"):
        if key not in lead:
            ok = False
            notes.append(f"leader.{key}: missing from the --out trajectory")
            continue
        diffs[key], note = max_abs_diff(lead[key], ref[key])
        if note:
            notes.append(f"leader.{key}: {note}")
        elif diffs[key] > tol:
            k = int(np.argmax(np.max(np.abs(np.asarray(lead[key]) - ref[key]), axis=-1)))
            notes.append(f"leader.{key}: largest difference at sample {k} "
                         f"(t = {float(ref['t'][k])!r}): mms-cli {lead[key][k]}, "
                         f"reference {ref[key][k].tolist()}")
        ok &= diffs[key] <= tol
    return ok, diffs, notes


def run_case(name: str, mms: Path, scenario: Path, duration: float,
             discretization: str, seed: int, tol: float, workdir: Path,
             extra: list[str] = (), master: bool = False) -> bool:
    spec = json.loads(scenario.read_text())
    spec = rm.apply_set(spec, f"simulation.duration={duration!r}")
    spec = rm.apply_set(spec, f"simulation.discretization={discretization}")
    for assignment in extra:
        spec = rm.apply_set(spec, assignment)
    sc = rm.Scenario(spec)
    periods = int(round(duration / sc.h))
    initial = random_initial(sc.n, sc.m, seed)

    if master and sc.master is None:
        raise ValueError(f"{scenario}: the leader is not an arm")
    # with a master, the five errors at every sample t_0..t_N as well (docs/model.md#master-arm:
    # those of t_{k+1} use the master's state and a0 at t_{k+1})
    errors = [sc.metrics(0.0, sc.with_master(rm.load_state(initial, sc.n, sc.m)))]
    record = (lambda k, t, st: errors.append(sc.metrics(t, st))) if master else None
    ref = rm.run(spec, initial, periods, record)
    rust, traj = run_rust(mms, scenario, initial, duration, discretization, workdir, extra,
                          trajectory=master)

    ok = True
    diffs = {}
    notes = []
    for key in ("q", "qd", "a"):
        diffs[key], note = max_abs_diff(rust[key], ref[key])
        if note:
            notes.append(f"{key}: {note}")
            del diffs[key]
            ok = False
            continue
        ok &= diffs[key] <= tol
    dt_t = abs(float(rust.get("t", float("nan"))) - ref["t"])
    if not dt_t <= 1e-12:
        notes.append(f"t: mms-cli {rust.get('t')!r}, reference {ref['t']!r}")
        ok = False
    shown = ", ".join(f"max|d{k}| = {v:.3e}" for k, v in diffs.items())
    if master:
        # the master leader at every sample of the trajectory (docs/model.md#master-arm)
        ok_l, diffs_l, notes_l = compare_master_trajectory(sc, periods, traj, tol)
        ok &= ok_l
        notes += notes_l
        shown += "; leader " + ", ".join(f"max|d{k}0| = {v:.3e}" for k, v in diffs_l.items())
        worst = 0.0
        for metric in rm.METRICS:
            d, note = max_abs_diff(traj.get("errors", {}).get(metric, []),
                                   [e[metric] for e in errors])
            if note:
                notes.append(f"errors.{metric}: {note}")
            worst = max(worst, d)
        ok &= worst <= tol
        shown += f"; errors max|d| = {worst:.3e}"
    verdict = "PASS" if ok else "FAIL"
    print(f"{verdict} {name}: {discretization}, {duration} s ({periods} periods): {shown}")
    for note in notes:
        print(f"  {note}")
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


# Cases (i)-(iv): a master arm as the leader (docs/model.md#master-arm), always run, from the
# same seeded initial state as (a), implicit-local, 5.0 s; the final (q, q̇, a)
# and the master's (q0, q̇0, a0, τ0) at every sample of mms-cli's --out
# trajectory must agree.  The torque drive of (iii)/(iv) replaces
# master-slave.json's track drive: joint 2's push stays below its largest
# gravity torque (4.9 N·m), so the arm swings without flipping over
# (|q̇0| ≤ 11 rad/s, |a0| ≤ 68 rad/s²) and a 1e-12 change of q0(0) grows only
# to ~5e-11 in 5 s.  A stronger push such as offset (5, 10), amplitude
# (20, 8) spins the arm chaotically (|q̇0| up to 170 rad/s): there a 1-ulp
# difference grows ten-fold every 0.2 s and reaches 1e-9 by t ≈ 3.5 s, so two
# correct implementations cannot be compared to 1e-9 over 5 s.
TORQUE_DRIVE = {"type": "torque", "offset": [2.0, 1.0], "amplitude": [6.0, 2.0],
                "frequency": 0.3, "phase": [0.0, 1.0]}


def master_cases(scenarios: Path) -> list[tuple[str, Path, list[str]]]:
    """(label, scenario file, --set overrides) of cases (i)-(iv).  (iv) also
    starts the master at rest at (30, 0) with ``initial.qd`` left out (its
    default, zeros)."""
    slave = scenarios / "master-slave.json"
    sampled = scenarios / "master-slave-sampled.json"
    torque = lambda servo: f"leader.drive={json.dumps({**TORQUE_DRIVE, 'servo': servo})}"
    return [("(i) master, track, continuous", slave, []),
            ("(ii) master, track, sampled", sampled, []),
            ("(iii) master, torque, continuous", slave, [torque("continuous")]),
            ("(iv) master, torque, sampled, from rest", slave,
             [torque("sampled"), 'leader.initial={"q": [30.0, 0.0]}'])]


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

    cases = [("(a)", scenario, 5.0, "implicit-local", args.seed, [], False),
             ("(b)", scenario, 0.1, "explicit", args.seed, [], False)]
    if args.switching:
        sw = Path(args.switching)
        if not sw.is_file():
            print(f"error: switching scenario not found: {sw}", file=sys.stderr)
            return 2
        duration = args.switching_duration
        if duration is None:
            duration = float(json.loads(sw.read_text())["simulation"]["duration"])
        cases.append(("(c)", sw, duration, "implicit-local", args.seed + 1, [], False))
    if args.imperfections:
        try:
            extra_cases = imperfection_cases(scenario)
        except (ValueError, KeyError) as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 2
        for label, imp in extra_cases:
            cases.append((label, scenario, 5.0, "implicit-local", args.seed,
                          [f"imperfections={json.dumps(imp)}"], False))
    for label, path, extra in master_cases(REPO / "scenarios"):
        if not path.is_file():
            print(f"error: scenario not found: {path}", file=sys.stderr)
            return 2
        cases.append((label, path, 5.0, "implicit-local", args.seed, extra, True))

    passed = failed = 0
    with tempfile.TemporaryDirectory(prefix="mms-agree-") as tmp:
        for name, path, duration, disc, seed, extra, master in cases:
            try:
                ok = run_case(name, mms, path, duration, disc, seed, args.tol, Path(tmp),
                              extra, master)
            except (RuntimeError, OSError, ValueError, KeyError) as exc:
                print(f"FAIL {name}: {disc}, {duration} s: {exc}")
                ok = False
            passed += ok
            failed += not ok
    print(f"{passed} passed, {failed} failed")
    return 0 if failed == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
