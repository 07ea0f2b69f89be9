#!/usr/bin/env python3
"""Regenerate docs/performance.md on the machine at hand: a fixed set of quick benchmarks of a
release `mms-cli`, each the fastest of `--repeats` interleaved rounds, written as one table
with a header that names the machine (CPU, logical CPUs, the instruction set the sweeps ran
in), the date and the git commit.

    python3 scripts/bench.py [--mms target/release/mms-cli] [--repeats 3] [--dev target/debug/mms-cli]
                             [--out docs/performance.md]

Sweep figures are the sweep's own `timing` (`--out`: `runs_per_second`, `ns_per_agent_step`,
`wall_seconds`, `isa`); ring sweeps and `validate` are timed as whole processes (start-up
and set-up included), with their peak resident memory. Every repeated sweep is checked to
give the same summary (minus `timing`), and lanes 1 and 8 too. Takes about a minute and a
half on a 2-core machine with the default 3 repeats. Standard library only.
"""

import argparse
import datetime
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_kernels import CASES as ONE_THREAD_CASES  # noqa: E402  (scenario, runs)
from bench_rings import ring_scenario  # noqa: E402

# The serial-arm team bench_kernels.py leaves out.
ONE_THREAD_CASES = ONE_THREAD_CASES + [("scenarios/panda-team.json", 16)]
RING_SIZES = [6, 100, 1000, 10000]
RING_AGENT_STEPS = 1.6e7  # per size: n = 10⁴ is 8 runs of 200 periods, one full pack of lanes
ROBUST_RUNS = 24


def run(cmd):
    """Runs cmd (stdout and stderr discarded); returns (wall seconds, peak RSS in MB)."""
    with tempfile.TemporaryFile() as err:
        start = time.perf_counter()
        proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=err)
        _, status, usage = os.wait4(proc.pid, 0)  # this child's own rusage
        wall = time.perf_counter() - start
        proc.returncode = code = os.waitstatus_to_exitcode(status)
        if code != 0:
            err.seek(0)
            message = err.read().decode(errors="replace")
            sys.exit(f"{' '.join(map(str, cmd))} exited {code}:\n{message}")
    return wall, usage.ru_maxrss / 1024  # ru_maxrss is in kB on Linux


def sweep(binary, scenario, args, out):
    """One quiet sweep: (timing, summary without timing, process wall, peak RSS MB)."""
    wall, rss = run([binary, "sweep", str(ROOT / scenario), "-q", "--out", str(out), *args])
    summary = json.loads(Path(out).read_text())
    timing = summary.pop("timing")
    return timing, summary, wall, rss


class Rounds:
    """Measurements taken in interleaved rounds: each round runs every measurement once, so
    that a burst of other work on the machine slows one round of each, not every round of
    one. Keeps each measurement's fastest round."""

    def __init__(self, log):
        self.jobs = {}  # key -> (function returning (seconds, result), result check)
        self.best = {}
        self.log = log

    def add(self, key, measure):
        self.jobs[key] = measure

    def run(self, rounds):
        for r in range(rounds):
            self.log(f"round {r + 1} of {rounds}: {len(self.jobs)} measurements")
            for key, measure in self.jobs.items():
                seconds, result = measure()
                if key not in self.best or seconds < self.best[key][0]:
                    self.best[key] = (seconds, result)
        return {key: result for key, (_, result) in self.best.items()}


def sweep_job(binary, scenario, args, out, references):
    """A sweep measured by its own wall time; every round's summary must be the first's."""
    def measure():
        timing, summary, _, _ = sweep(binary, scenario, args, out)
        key = (binary, scenario, tuple(args))
        if references.setdefault(key, summary) != summary:
            sys.exit(f"{scenario} {' '.join(args)}: two identical sweeps gave different summaries")
        return timing["wall_seconds"], (timing, summary)
    return measure


def process_job(cmd):
    """A whole process measured by its wall time: (wall seconds, peak RSS MB)."""
    def measure():
        wall, rss = run(cmd)
        return wall, (wall, rss)
    return measure


def cmdline(args):
    return "`" + " ".join(args) + "`"


def cpu_facts():
    info = {}
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            key, _, value = line.partition(":")
            info.setdefault(key.strip(), value.strip())
    except OSError:
        pass
    flags = set(info.get("flags", "").split())
    name = info.get("model name", "unknown CPU")
    family, model = info.get("cpu family"), info.get("model")
    if family and model:
        name += f" (family {family}, model {model})"
    have = [f for f in ("avx512f", "avx2", "fma") if f in flags]
    lacking = [f for f in ("avx512f", "avx2", "fma") if f not in flags]
    isa = ", ".join(have) or "none of avx512f, avx2, fma"
    if lacking and have:
        isa += f"; no {', '.join(lacking)}"
    return name, isa


def busy_cpu_seconds():
    """CPU seconds every process on the machine has used so far (/proc/stat), or None."""
    try:
        fields = Path("/proc/stat").read_text().split("\n", 1)[0].split()[1:]
    except OSError:
        return None
    user, nice, system, _idle, _iowait, irq, softirq, steal = (int(f) for f in fields[:8])
    return (user + nice + system + irq + softirq + steal) / os.sysconf("SC_CLK_TCK")


def own_cpu_seconds():
    """CPU seconds this script and its finished children have used so far."""
    own = resource.getrusage(resource.RUSAGE_SELF)
    children = resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + children.ru_utime + children.ru_stime


def git(*args):
    try:
        return subprocess.run(["git", "-C", str(ROOT), *args], check=True,
                              capture_output=True, text=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return ""


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--mms", default=str(ROOT / "target/release/mms-cli"),
                    help="a release mms-cli (default target/release/mms-cli)")
    ap.add_argument("--repeats", type=int, default=3,
                    help="rounds of every measurement, interleaved; the fastest kept (3)")
    ap.add_argument("--dev", help="also time the paper sweep with this dev-profile mms-cli "
                    "(target/debug/mms-cli) and check it gives the release build's summary")
    ap.add_argument("--out", default=str(ROOT / "docs/performance.md"))
    args = ap.parse_args()
    binary = str(Path(args.mms).resolve())
    if not os.access(binary, os.X_OK):
        sys.exit(f"no mms-cli at {binary}: build it with `cargo build --release -p mms-cli`")
    n = max(1, args.repeats)
    started = time.perf_counter()
    load_start = os.getloadavg()[0]
    busy_start, own_start = busy_cpu_seconds(), own_cpu_seconds()
    when = datetime.datetime.now(datetime.timezone.utc)
    rows = []  # (what, figure, command)
    isas = set()

    def log(text):
        print(text, file=sys.stderr, flush=True)

    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "sweep.json"
        rounds, references = Rounds(log), {}
        # The main job and its chattering-free twin, 1000 runs on 2 threads.
        main_sweeps = ["scenarios/paper.json", "scenarios/paper-implicit.json"]
        for scenario in main_sweeps:
            rounds.add(("main", scenario),
                       sweep_job(binary, scenario, ["--threads", "2"], out, references))
        # One thread, one run at a time against 8 runs in SIMD lanes.
        for scenario, runs in ONE_THREAD_CASES:
            for lanes in (1, 8):
                flags = ["--runs", str(runs), "--threads", "1", "--lanes", str(lanes)]
                rounds.add(("lanes", scenario, lanes),
                           sweep_job(binary, scenario, flags, out, references))
        # Every imperfection at once: runs one at a time.
        robust_flags = ["--runs", str(ROBUST_RUNS), "--threads", "1"]
        rounds.add(("robust",), sweep_job(binary, "scenarios/robust-all.json", robust_flags,
                                          out, references))
        # Rings of n agents: the cost per agent-step does not grow with n.
        periods = 200
        ring_runs = {}
        for size in RING_SIZES:
            path = Path(tmp) / f"ring-{size}.json"
            path.write_text(json.dumps(ring_scenario(size, periods * 0.01)))
            ring_runs[size] = max(1, int(RING_AGENT_STEPS / (size * periods)))
            rounds.add(("ring", size), process_job(
                [binary, "sweep", str(path), "--threads", "1", "--runs", str(ring_runs[size]), "-q"]))
        # A million-agent ring's set-up: generators, sparse λmin/λmax, the bound.
        validate = ["validate", "scenarios/ring-1000.json", "--set", "agents.count=1000001"]
        rounds.add(("validate",), process_job([binary, validate[0], str(ROOT / validate[1]),
                                               *validate[2:]]))
        if args.dev:
            rounds.add(("dev",), sweep_job(str(Path(args.dev).resolve()), "scenarios/paper.json",
                                           ["--threads", "2"], out, references))
        best = rounds.run(n)

    for scenario in main_sweeps:
        timing, summary = best[("main", scenario)]
        isas.add(timing["isa"])
        rows.append((
            f"`{Path(scenario).name}`: {summary['runs']} runs of the 50 s horizon, "
            f"{timing['threads']} threads, {timing['lanes']} lanes ({timing['isa']})",
            f"**{timing['runs_per_second']:.0f} runs/s**, {timing['wall_seconds']:.2f} s; "
            f"{timing['ns_per_agent_step']:.1f} ns per agent-step "
            f"({timing['ns_per_agent_step'] * timing['threads']:.0f} ns of one thread)",
            cmdline(["mms-cli", "sweep", scenario, "--threads", "2"])))
    scalar = {}
    for scenario, runs in ONE_THREAD_CASES:
        (one, summary1), (eight, summary8) = (best[("lanes", scenario, w)] for w in (1, 8))
        if summary1 != summary8:
            sys.exit(f"{scenario}: lanes 1 and 8 give different summaries")
        isas.add(eight["isa"])
        scalar[scenario] = one["ns_per_agent_step"]
        rows.append((
            f"`{Path(scenario).name}`, one thread, {runs} runs: ns per agent-step, "
            f"lanes 1 ({one['isa']}) / lanes 8 ({eight['isa']})",
            f"{one['ns_per_agent_step']:.0f} / **{eight['ns_per_agent_step']:.0f}** "
            f"({one['ns_per_agent_step'] / eight['ns_per_agent_step']:.1f}×)",
            cmdline(["mms-cli", "sweep", scenario, "--runs", str(runs), "--threads", "1",
                     "--lanes", "8"]) + " (and `--lanes 1`)"))
    timing, _ = best[("robust",)]
    ideal = scalar["scenarios/paper-implicit.json"]
    rows.append((
        "`robust-all.json` (mismatch, torque limits, disturbance, noise, delay and packet loss "
        f"at once), one thread, {ROBUST_RUNS} runs ({timing['isa']}: imperfect scenarios run "
        "one run at a time)",
        f"{timing['ns_per_agent_step']:.0f} ns per agent-step, "
        f"{timing['ns_per_agent_step'] / ideal:.2f}× `paper-implicit.json` in lanes 1",
        cmdline(["mms-cli", "sweep", "scenarios/robust-all.json", *robust_flags])))
    cells = [f"{best[('ring', size)][0] * 1e9 / (ring_runs[size] * periods * size):.0f}"
             for size in RING_SIZES]
    rows.append((
        "ring sweeps, n = 6 / 10² / 10³ / 10⁴ agents, one thread, 8 lanes, 2 s horizon, "
        f"{RING_AGENT_STEPS:.2g} agent-steps each: ns per agent-step of the whole process "
        "(set-up, graph spectra and start-up included)",
        " / ".join(cells) + f"; peak memory at n = 10⁴ {best[('ring', RING_SIZES[-1])][1]:.0f} MB",
        f"`python3 scripts/bench_rings.py --mms target/release/mms-cli --agent-steps "
        f"{RING_AGENT_STEPS:.2g}`"))
    wall, rss = best[("validate",)]
    rows.append((
        "set-up of a ring of 10⁶ + 1 agents: generated graph, pinning and formation, "
        "λmin by shift-invert Lanczos, λmax, T_f (whole process)",
        f"{wall:.2f} s, peak memory {rss:.0f} MB",
        cmdline(["mms-cli", *validate])))
    if args.dev:
        timing, summary = best[("dev",)]
        paper = best[("main", "scenarios/paper.json")][1]
        same = "the same summary" if summary == paper else "A DIFFERENT SUMMARY"
        rows.append((
            "`paper.json` with the dev profile (no `--release`), 2 threads",
            f"{timing['wall_seconds']:.2f} s, {timing['runs_per_second']:.0f} runs/s; "
            f"{same} as the release build",
            "`target/debug/mms-cli sweep scenarios/paper.json --threads 2` (the binary "
            "`cargo run -p mms-cli` builds)"))

    elapsed = time.perf_counter() - started
    load_end = os.getloadavg()[0]
    busy_end, own_end = busy_cpu_seconds(), own_cpu_seconds()
    others = "not known (no /proc/stat)"
    if busy_start is not None and busy_end is not None:
        other = max(0.0, (busy_end - busy_start) - (own_end - own_start))
        available = elapsed * (os.cpu_count() or 1)
        others = (f"{other:.0f} CPU-seconds of the {available:.0f} the machine had "
                  f"({100 * other / available:.0f} %)")
    cpu, flags = cpu_facts()
    commit = git("rev-parse", "HEAD") or "unknown"
    code = ["--", "crates", "Cargo.toml", "Cargo.lock", ":(exclude)*.md"]
    dirty = git("status", "--porcelain", *code)
    source = "the code as committed: `crates/` but its Markdown, `Cargo.toml`, `Cargo.lock`" \
        if not dirty else "WITH LOCAL CHANGES to the code"
    built = datetime.datetime.fromtimestamp(os.stat(binary).st_mtime, datetime.timezone.utc)
    version = subprocess.run([binary, "--version"], capture_output=True, text=True).stdout.strip()
    last_code = git("log", "-1", "--format=%ct", *code)
    stale = ""
    if last_code and built.timestamp() < int(last_code):
        stale = " — **older than the last commit to the code: it may not be this commit's build**"
    try:
        shown_binary = Path(binary).relative_to(ROOT)
    except ValueError:
        shown_binary = binary
    shown_args = ["python3", "scripts/bench.py", "--repeats", str(n)]
    if args.dev:
        shown_args += ["--dev", "target/debug/mms-cli"]

    text = f"""# Performance

Written by `scripts/bench.py`; do not edit by hand. To measure your own machine, build the
release binary and run the script (about a minute and a half on 2 cores):

```sh
cargo build --release -p mms-cli
python3 scripts/bench.py            # --repeats N, --mms PATH, --dev target/debug/mms-cli
```

## The machine these figures come from

| | |
|---|---|
| CPU | {cpu}; {os.cpu_count()} logical CPUs; flags: {flags} |
| instruction set the sweeps ran in (`timing.isa`) | {", ".join(sorted(isas))} |
| date | {when:%Y-%m-%d %H:%M} UTC |
| commit | `{commit}` ({source}) |
| binary | `{shown_binary}`: {version}, built {built:%Y-%m-%d %H:%M} UTC{stale} |
| other processes during the run | {others}; load average {load_start:.2f} at the start, {load_end:.2f} at the end |
| method | the fastest of {n} interleaved rounds per figure; `{" ".join(shown_args)}` took {elapsed:.0f} s |

A figure is the fastest of its rounds; other jobs on the machine make the others slower.
Compare figures of one run of the script with each other, and another machine's by ratios.
An agent-step is one period of one agent (the paper's sweep: 1000 runs × 5000 periods × 6
agents); "ns of one thread" is the wall time per agent-step times the threads.

| what | figure | command |
|---|---|---|
"""
    text += "".join(f"| {w} | {f} | {c} |\n" for w, f, c in rows)
    text += OTHER_MACHINE + PROFILES + OTHER_BENCHES
    Path(args.out).write_text(text)
    log(f"wrote {args.out} in {elapsed:.0f} s")


# Figures the script cannot produce here, each with the machine and build that gave it.
OTHER_MACHINE = """
## Figures from another machine

Measured on an AMD Zen 4 with AVX-512 (2 cores), as the README of commit `cb6cf89`
(2026-12-14) gave them (ranges: repeated runs); not re-measured since. The code has changed
since then, so compare them with the table above only roughly.

| what | figure | command |
|---|---|---|
| `paper.json`, 1000 runs, 2 threads, 8 lanes (avx512) | 0.72–0.77 s, **1 308–1 399 runs/s**, 24–25.5 ns per agent-step | `mms-cli sweep scenarios/paper.json` |
| one thread, 160 runs, ns per agent-step, explicit / implicit-local: lanes 1, 4, 8 | 227 / 430; 68 / 164; **47.5–48.0 / 112** | `python3 scripts/bench_lanes.py --mms target/release/mms-cli` |
| the kernels alone (no sweep around them), ns per agent-step per run, explicit / implicit-local, lanes 1 / 4 / 8 in AVX-512 | 205–212 / 62–67 / **42.5–45** and 396–410 / 169–173 / **100–120** | `cargo bench -p mms-core --bench lanes` |
| sine-cosine and power, ns per value: scalar path / port in 8 lanes (AVX-512) | sin_cos 6.4 / 3.9; pow 11.7 (the C library's 11.4) / 3.6 | `cargo bench -p mms-core --bench vmath` |
| one serial-arm call, 6 joints (UR5-like) / 7 joints | inverse dynamics 290 / 326 ns, forward dynamics 503 / 618 ns, H 172 / 217 ns | `cargo bench -p mms-core --bench dynamics` |
| `Batch.step()` from Python, ns per run-step (per agent-step), R = 1 / 64 / 1024 runs of the paper team | 1 521 (253) / 300 (50) / 165 (28); R `Simulation.step()` calls instead: 1 620 / 1 673 / 1 815 | `.venv/bin/python tests/python/bench_batch.py --periods 200` |
| a grid of 3 β × 3 dt × 200 runs of `paper.json` (measured at commit `8cc20cb`, 2026-12-13, load 12–14 on 2 cores): `mms.sweep` per cell on 2 threads against `mms.dask.grid` on a `LocalCluster` of 2 single-threaded workers, chunks of 50 | wall 89.0 s local, 100.1 s Dask (+12.5 %); every cell's summary identical | `DASK_DISTRIBUTED__WORKER__PROFILE__ENABLED=False .venv/bin/python scripts/bench_dask_grid.py --runs 200 --chunk 50` |
"""

PROFILES = """
## Where the time goes

Profiles of earlier builds, not re-run by this script (the commit of each is named):

- One scalar run (callgrind, explicit; `ca4bd3e`, 2026-12-13): 40 % the 8 sine-cosine
  pairs of an agent-step (fdlibm's, through `libm`), 20 % the four powers of the finite-time
  terms, the rest the law, RK4 and the metrics.
- A pack of 8 lanes (`perf`, paper sweep, explicit): on the AVX-512 machine (`cb6cf89`)
  about 42 % the vectorised sine-cosines, 26 % the vectorised powers, 21 % the period's
  arithmetic, 6 % the sweep's settle and bound bookkeeping; on an AMD Zen 3 with AVX2
  (`6c51509`, 2026-12-18) 38 %, 23 %, 32 % and 3 %.
- The serial arms' period (`ur5-team.json`, 8 lanes, AVX2; `4cc8b90`, 2026-12-18): 63 % the
  recursive algorithms' arithmetic, 21 % the powers, 7 % the sine-cosines, 7 % clearing and
  copying memory.
"""

OTHER_BENCHES = """
## Other benchmarks

For figures this script does not produce (they need a `cargo bench` build or the Python
extension; no figures here unless measured):

| what | command |
|---|---|
| one paper run (6 agents × 5000 periods), either discretisation, best of 20 | `cargo bench -p mms-core --bench paper_run` |
| the lane kernels alone, 1 / 4 / 8 lanes, every instruction set of the CPU | `cargo bench -p mms-core --bench lanes` (one cell for a profiler: `-- explicit avx2 8 20000`) |
| sine-cosine and power ports against the scalar path and the C library | `cargo bench -p mms-core --bench vmath` |
| one call of an arm's inverse / forward dynamics, H, bias, gravity | `cargo bench -p mms-core --bench dynamics` |
| instructions per agent-step of a scalar run | `cargo build --release -p mms-core --example timing` then `valgrind --tool=callgrind target/release/examples/timing explicit` |
| lanes 1 / 4 / 8 on 1 and 2 threads, optionally against another build | `python3 scripts/bench_lanes.py --mms target/release/mms-cli [--baseline OLD --baseline-lanes yes]` |
| one thread, 8 lanes, this build against another, side by side | `python3 scripts/bench_kernels.py --baseline OLD` |
| `Batch.step()` and `Simulation.step()` from Python (release extension) | `.venv/bin/python tests/python/bench_batch.py`, `.venv/bin/python tests/python/bench_step.py` |
| the overhead of `mms.dask` on a local cluster | `.venv/bin/python scripts/bench_dask_grid.py --runs 200 --chunk 50` |
"""


if __name__ == "__main__":
    main()
