//! The real binary: exit codes, output keys, thread-count independence, overrides, state
//! files, figures, and that nothing is written on error. Sweeps are small (4 runs, 2 s).

use assert_cmd::Command;
use serde_json::Value;
use std::path::{Path, PathBuf};

fn scenario(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios")
        .join(name)
}

fn paper() -> PathBuf {
    scenario("paper.json")
}

/// Runs a command that must succeed and returns its stdout.
trait StdoutOk {
    fn stdout_ok(&mut self) -> Vec<u8>;
}

impl StdoutOk for Command {
    fn stdout_ok(&mut self) -> Vec<u8> {
        self.assert().success().get_output().stdout.clone()
    }
}

fn mms() -> Command {
    Command::cargo_bin("mms-cli").unwrap()
}

fn read_json(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

const SHORT: [&str; 2] = ["--set", "simulation.duration=2"];

/// Runs `mms-cli sweep paper.json --runs 4` for 2 s with `extra` flags, returns the JSON.
fn small_sweep(dir: &Path, name: &str, extra: &[&str]) -> Value {
    let out = dir.join(name);
    mms()
        .arg("sweep")
        .arg(paper())
        .args(["--runs", "4", "--quiet", "--out"])
        .arg(&out)
        .args(SHORT)
        .args(extra)
        .assert()
        .success();
    read_json(&out)
}

#[test]
fn help_documents_every_flag() {
    for (sub, flags) in [
        (
            "sweep",
            &[
                "--runs",
                "--seed",
                "--threads",
                "--out",
                "--csv",
                "--set",
                "--quiet",
                "--ci",
                "--grid",
                "--heatmap",
                "--heatmap-out",
                "--heatmap-interval",
            ][..],
        ),
        (
            "simulate",
            &[
                "--seed",
                "--run",
                "--initial",
                "--final",
                "--out",
                "--every",
                "--plot",
                "--plane",
                "--animate",
                "--fps",
                "--duration",
                "--size",
                "--set",
            ][..],
        ),
        ("validate", &["--set", "--json"][..]),
    ] {
        let out = mms().args([sub, "--help"]).stdout_ok();
        let text = String::from_utf8(out).unwrap();
        for flag in flags {
            assert!(text.contains(flag), "{sub} --help lacks {flag}:\n{text}");
        }
    }
    mms().arg("--help").assert().success();
}

#[test]
fn bad_flags_exit_2() {
    mms()
        .args(["sweep", "--no-such-flag"])
        .arg(paper())
        .assert()
        .code(2);
    mms()
        .arg("sweep")
        .arg(paper())
        .args(["--threads", "0"])
        .assert()
        .code(2);
    mms()
        .arg("sweep")
        .arg(paper())
        .args(["--runs", "x"])
        .assert()
        .code(2);
    mms().arg("frobnicate").assert().code(2);
    // --initial and --run exclude each other.
    mms()
        .arg("simulate")
        .arg(paper())
        .args(["--run", "1", "--initial", "x.json"])
        .assert()
        .code(2);
}

#[test]
fn sweep_json_has_the_documented_keys() {
    let dir = tempfile::tempdir().unwrap();
    let v = small_sweep(dir.path(), "s.json", &[]);
    for key in [
        "scenario",
        "runs",
        "seed",
        "intervals",
        "estimator_bound",
        "diverged",
        "per_run",
        "timing",
    ] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    assert_eq!(v["runs"], 4);
    let intervals = v["intervals"].as_array().unwrap();
    assert!(!intervals.is_empty());
    for iv in intervals {
        assert!(iv.get("start").is_some() && iv.get("end").is_some());
        for m in ["formation", "centroid", "velocity", "estimator", "tracking"] {
            let ms = &iv["metrics"][m];
            for k in ["tol", "settled", "min", "median", "p95", "max"] {
                assert!(ms.get(k).is_some(), "intervals[].metrics.{m}.{k}");
            }
        }
    }
    for k in ["within", "max_ratio"] {
        assert!(v["estimator_bound"].get(k).is_some());
    }
    let per_run = v["per_run"].as_array().unwrap();
    assert_eq!(per_run.len(), 4);
    for (k, row) in per_run.iter().enumerate() {
        assert_eq!(row["run"], k);
        assert!(row.get("bound").is_some());
        assert_eq!(
            row["settle"]["velocity"].as_array().unwrap().len(),
            intervals.len()
        );
    }
    for k in ["wall_seconds", "runs_per_second", "ns_per_agent_step"] {
        assert!(v["timing"][k].is_number());
    }
}

#[test]
fn threads_do_not_change_results() {
    let dir = tempfile::tempdir().unwrap();
    let one = dir.path().join("one.json");
    let two = dir.path().join("two.json");
    for (out, threads) in [(&one, "1"), (&two, "2")] {
        mms()
            .arg("sweep")
            .arg(paper())
            .args(["--runs", "4", "--threads", threads, "--out"])
            .arg(out)
            .args(SHORT)
            .assert()
            .success();
    }
    let strip = |p: &Path| {
        let mut v = read_json(p);
        v.as_object_mut().unwrap().remove("timing");
        serde_json::to_string_pretty(&v).unwrap()
    };
    assert_eq!(strip(&one), strip(&two));
    assert!(read_json(&one)["timing"].is_object());
}

#[test]
fn sweep_table_and_csv() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("s.csv");
    let out = mms()
        .arg("sweep")
        .arg(paper())
        .args(["--runs", "4", "--csv"])
        .arg(&csv)
        .args(SHORT)
        .stdout_ok();
    let text = String::from_utf8(out).unwrap();
    for needle in [
        "formation",
        "centroid",
        "velocity",
        "estimator",
        "tracking",
        "T_f",
        "diverged",
        "runs/s",
        "ns per agent-step",
    ] {
        assert!(text.contains(needle), "table lacks {needle}:\n{text}");
    }
    for needle in [
        "UB med",
        "UB p95",
        "last 1 s",
        "effort (N·m, largest agent's): peak |τ| median",
        "median and p95 over every run",
    ] {
        assert!(text.contains(needle), "table lacks {needle}:\n{text}");
    }
    let csv = std::fs::read_to_string(&csv).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(
        lines[0],
        "run,interval,start,end,formation,centroid,velocity,estimator,tracking,bound,\
         ub_max_formation,ub_max_centroid,ub_max_velocity,ub_max_estimator,ub_max_tracking,\
         ub_rms_formation,ub_rms_centroid,ub_rms_velocity,ub_rms_estimator,ub_rms_tracking,\
         effort_peak,effort_rms"
    );
    // 2 s lie in the first dwell interval only: one row per run.
    assert_eq!(lines.len(), 1 + 4);
}

/// The CSV's ultimate-bound columns are the JSON's per-run values, the table's UB columns
/// its medians and p95s; `settle.window` changes them and the table says which window.
#[test]
fn csv_ultimate_bounds_are_the_json_ones() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("s.csv");
    let out = dir.path().join("s.json");
    let text = mms()
        .arg("sweep")
        .arg(paper())
        .args(["--runs", "3", "--set", "simulation.duration=16", "--csv"])
        .arg(&csv)
        .arg("--out")
        .arg(&out)
        .args(["--set", "settle.window=0.5"])
        .stdout_ok();
    let text = String::from_utf8(text).unwrap();
    assert!(text.contains("last 0.5 s"), "{text}");
    let json = read_json(&out);
    let csv = std::fs::read_to_string(&csv).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header.len(), 22);
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    // [0, 15) and [15, 16): two rows per run.
    assert_eq!(rows.len(), 3 * 2);
    for row in &rows {
        let (k, s): (usize, usize) = (row[0].parse().unwrap(), row[1].parse().unwrap());
        for q in ["max", "rms"] {
            for m in ["formation", "centroid", "velocity", "estimator", "tracking"] {
                let col = header
                    .iter()
                    .position(|h| *h == format!("ub_{q}_{m}"))
                    .unwrap();
                let want = json["per_run"][k]["ultimate"][q][m][s].as_f64().unwrap();
                assert_eq!(
                    row[col].parse::<f64>().unwrap(),
                    want,
                    "run {k} interval {s} {q} {m}"
                );
            }
        }
        for e in ["peak", "rms"] {
            let col = header
                .iter()
                .position(|h| *h == format!("effort_{e}"))
                .unwrap();
            let want = json["per_run"][k]["effort"][e][s].as_f64().unwrap();
            assert_eq!(
                row[col].parse::<f64>().unwrap(),
                want,
                "run {k} {s} effort {e}"
            );
        }
    }
    for iv in json["intervals"].as_array().unwrap() {
        let u = &iv["metrics"]["velocity"]["ultimate"];
        assert_eq!(u["window"], 0.5);
        assert_eq!(u["runs"], 3);
        let med = format!("{:.2e}", u["max"]["median"].as_f64().unwrap());
        assert!(text.contains(&med), "table lacks {med}:\n{text}");
    }
}

#[test]
fn explicit_chattering_is_explained() {
    // The paper's explicit law at 10 ms does not settle in velocity: say so, name the remedy.
    let out = mms()
        .arg("sweep")
        .arg(paper())
        .args(["--runs", "2", "--set", "simulation.duration=12"])
        .stdout_ok();
    let text = String::from_utf8(out).unwrap();
    assert!(text.contains("implicit-local"), "{text}");
}

#[test]
fn set_overrides_apply_and_are_validated() {
    let dir = tempfile::tempdir().unwrap();
    let v = small_sweep(
        dir.path(),
        "a.json",
        &["--set", "settle.velocity=0.5", "--seed", "7"],
    );
    assert_eq!(v["intervals"][0]["end"], 2.0);
    assert_eq!(v["intervals"][0]["metrics"]["velocity"]["tol"], 0.5);
    assert_eq!(v["seed"], 7);

    let bad = dir.path().join("bad.json");
    let assert = mms()
        .arg("sweep")
        .arg(paper())
        .args(["--set", "simulation.dt=-0.01", "--out"])
        .arg(&bad)
        .assert()
        .code(2);
    let stderr = String::from_utf8(assert.get_output().stderr.clone()).unwrap();
    assert!(stderr.contains("simulation.dt"), "{stderr}");
    assert!(!stderr.contains("backtrace"), "{stderr}");
    assert!(!bad.exists());
}

#[test]
fn bad_scenario_exits_2_names_the_field_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let mut v = read_json(&paper());
    v["formations"][1]["offsets"][3] = serde_json::json!([1.0, 2.0, 3.0]);
    let path = dir.path().join("bad-scenario.json");
    std::fs::write(&path, serde_json::to_string(&v).unwrap()).unwrap();
    let out = dir.path().join("out.json");
    let csv = dir.path().join("out.csv");
    let figs = dir.path().join("figs");
    let fin = dir.path().join("final.json");
    for args in [
        vec![
            "sweep".to_owned(),
            "--out".into(),
            out.display().to_string(),
            "--csv".into(),
            csv.display().to_string(),
        ],
        vec![
            "simulate".to_owned(),
            "--plot".into(),
            figs.display().to_string(),
            "--final".into(),
            fin.display().to_string(),
        ],
        vec!["validate".to_owned()],
    ] {
        let assert = mms()
            .arg(&args[0])
            .arg(&path)
            .args(&args[1..])
            .assert()
            .code(2);
        let stderr = String::from_utf8(assert.get_output().stderr.clone()).unwrap();
        assert!(stderr.contains("formations[1].offsets[3]"), "{stderr}");
        assert_eq!(stderr.trim().lines().count(), 1, "one message: {stderr}");
    }
    for p in [&out, &csv, &figs, &fin] {
        assert!(!p.exists(), "{} written", p.display());
    }
    // A missing file is bad input too.
    mms()
        .args(["validate", "/no/such/scenario.json"])
        .assert()
        .code(2);
}

#[test]
fn unwritable_output_is_rejected_before_running() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("no-such-dir").join("s.json");
    let assert = mms()
        .arg("sweep")
        .arg(paper())
        .args(["--runs", "2", "--out"])
        .arg(&out)
        .args(SHORT)
        .assert()
        .code(2);
    let stderr = String::from_utf8(assert.get_output().stderr.clone()).unwrap();
    assert!(stderr.contains("--out"), "{stderr}");
    mms()
        .arg("simulate")
        .arg(paper())
        .args(["--out", "trajectory.txt"])
        .args(SHORT)
        .assert()
        .code(2);
}

#[test]
fn validate_prints_facts() {
    let out = mms().arg("validate").arg(paper()).stdout_ok();
    let text = String::from_utf8(out).unwrap();
    for needle in [
        "n = 6",
        "m = 2",
        "α2",
        "eig(L + diag P)",
        "0.2679",
        "β",
        "T_f",
        "[15, 35)",
    ] {
        assert!(text.contains(needle), "validate lacks {needle}:\n{text}");
    }
    let out = mms().arg("validate").arg(paper()).arg("--json").stdout_ok();
    let v: Value = serde_json::from_slice(&out).unwrap();
    assert_eq!(v["n"], 6);
    assert_eq!(
        v["graph_intervals"][0]["eigenvalues"]
            .as_array()
            .unwrap()
            .len(),
        6
    );
}

/// A URDF team's arm is listed with the file's joints and limits, in text and JSON (null
/// where the file gives none); the paper's planar team lists none.
#[test]
fn validate_lists_the_urdf_joints_with_their_limits() {
    let ur5 = paper().with_file_name("ur5-team.json");
    let text = String::from_utf8(mms().arg("validate").arg(&ur5).stdout_ok()).unwrap();
    for needle in [
        "arm of agents [0, 1, 2, 3, 4, 5]: ",
        "ur5.urdf (robot \"ur5\"), joints from the base",
        "  q1 shoulder_pan_joint: [-6.283, 6.283] rad, |q̇| ≤ 3.15 rad/s, |τ| ≤ 150 N·m",
        "  q6 wrist_3_joint: ",
    ] {
        assert!(text.contains(needle), "validate lacks {needle:?}:\n{text}");
    }
    let v: Value =
        serde_json::from_slice(&mms().arg("validate").arg(&ur5).arg("--json").stdout_ok()).unwrap();
    let joints = v["urdf_arms"][0]["joints"].as_array().unwrap();
    assert_eq!(joints.len(), 6);
    assert_eq!(joints[0]["name"], "shoulder_pan_joint");
    assert_eq!(joints[0]["effort"], 150.0);
    let paper = String::from_utf8(mms().arg("validate").arg(paper()).stdout_ok()).unwrap();
    assert!(!paper.contains("arm of agents"), "{paper}");
}

#[test]
fn validate_warns_but_succeeds() {
    // Corollary 1: agent 1 unpinned breaks A1, a warning, not an error.
    let out = mms()
        .arg("validate")
        .arg(paper())
        .args(["--set", "graph.pinning=[1,0,0,0,1,0]"])
        .stdout_ok();
    let text = String::from_utf8(out).unwrap();
    assert!(text.contains("A1"), "{text}");
    let assert = mms()
        .arg("simulate")
        .arg(paper())
        .args(["--set", "graph.pinning=[1,0,0,0,1,0]"])
        .args(SHORT)
        .assert()
        .success();
    let stderr = String::from_utf8(assert.get_output().stderr.clone()).unwrap();
    assert!(
        stderr.contains("warning") && stderr.contains("A1"),
        "{stderr}"
    );
}

#[test]
fn initial_and_final_round_trip() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // Run 3's trajectory: its first row is run 3's initial state.
    mms()
        .arg("simulate")
        .arg(paper())
        .args(["--seed", "5", "--run", "3", "--out"])
        .arg(d.join("traj.json"))
        .arg("--final")
        .arg(d.join("a.json"))
        .args(SHORT)
        .assert()
        .success();
    let traj = read_json(&d.join("traj.json"));
    assert_eq!(traj["t"][0], 0.0);
    let initial = serde_json::json!({"q": traj["q"][0], "qd": traj["qd"][0], "a": traj["a"][0]});
    std::fs::write(d.join("init.json"), initial.to_string()).unwrap();
    mms()
        .arg("simulate")
        .arg(paper())
        .arg("--initial")
        .arg(d.join("init.json"))
        .arg("--final")
        .arg(d.join("b.json"))
        .args(SHORT)
        .assert()
        .success();
    let (a, b) = (read_json(&d.join("a.json")), read_json(&d.join("b.json")));
    assert_eq!(a, b, "bit-identical final states");
    assert_eq!(a["t"], 2.0);
    assert_eq!(a["q"].as_array().unwrap().len(), 6);
    // The trajectory's last row is the final state.
    let last = traj["t"].as_array().unwrap().len() - 1;
    assert_eq!(traj["q"][last], a["q"]);
    // A --final file is accepted by --initial (its t is ignored).
    mms()
        .arg("simulate")
        .arg(paper())
        .arg("--initial")
        .arg(d.join("a.json"))
        .args(SHORT)
        .assert()
        .success();
    // A malformed state names its field.
    std::fs::write(d.join("bad.json"), r#"{"q": [[0, 0]], "qd": [], "a": []}"#).unwrap();
    let assert = mms()
        .arg("simulate")
        .arg(paper())
        .arg("--initial")
        .arg(d.join("bad.json"))
        .assert()
        .code(2);
    let stderr = String::from_utf8(assert.get_output().stderr.clone()).unwrap();
    assert!(stderr.contains("q"), "{stderr}");
}

#[test]
fn simulate_matches_the_sweeps_run() {
    // simulate --seed S --run K settles like run K of the sweep with seed S.
    let dir = tempfile::tempdir().unwrap();
    let v = small_sweep(
        dir.path(),
        "s.json",
        &[
            "--seed",
            "9",
            "--set",
            "simulation.discretization=implicit-local",
        ],
    );
    let out = mms()
        .arg("simulate")
        .arg(paper())
        .args([
            "--seed",
            "9",
            "--run",
            "2",
            "--set",
            "simulation.discretization=implicit-local",
        ])
        .args(SHORT)
        .stdout_ok();
    let text = String::from_utf8(out).unwrap();
    assert!(text.contains("run 2 of seed 9"), "{text}");
    let est = &v["per_run"][2]["settle"]["estimator"][0];
    if let Some(t) = est.as_f64() {
        assert!(
            text.contains(&format!("{t:.2}")),
            "estimator settle {t} not in:\n{text}"
        );
    }
}

#[test]
fn trajectory_csv_every_n() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("t.csv");
    mms()
        .arg("simulate")
        .arg(paper())
        .args(["--every", "10", "--out"])
        .arg(&csv)
        .args(SHORT)
        .assert()
        .success();
    let text = std::fs::read_to_string(&csv).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    let header: Vec<&str> = lines[0].split(',').collect();
    assert_eq!(header[0], "t");
    assert!(
        header.contains(&"q_0_0") && header.contains(&"tau_5_1") && header.contains(&"e_tracking")
    );
    assert_eq!(header.len(), 1 + 4 * 12 + 5);
    // 200 periods every 10: t = 0, 0.1, …, 2.
    assert_eq!(lines.len(), 1 + 21);
    assert!(
        lines
            .iter()
            .skip(1)
            .all(|l| l.split(',').count() == header.len())
    );
}

#[test]
fn plots_are_written() {
    let dir = tempfile::tempdir().unwrap();
    let figs = dir.path().join("figs");
    mms()
        .arg("simulate")
        .arg(scenario("paper-implicit.json"))
        .arg("--plot")
        .arg(&figs)
        .args(SHORT)
        .assert()
        .success();
    for stem in [
        "fig3-tracking",
        "fig3-tracking-zoom",
        "fig5-paths",
        "errors",
    ] {
        for ext in ["svg", "png"] {
            let p = figs.join(format!("{stem}.{ext}"));
            let len = std::fs::metadata(&p).map(|m| m.len()).unwrap_or(0);
            assert!(len > 1000, "{} missing or empty", p.display());
        }
    }
    let png = std::fs::read(figs.join("errors.png")).unwrap();
    assert_eq!(&png[..4], b"\x89PNG");
    no_temporary_files(&figs);
}

/// No temporary (hidden) files left behind in `dir`.
fn no_temporary_files(dir: &Path) {
    let names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(names.iter().all(|n| !n.starts_with('.')), "{names:?}");
}

#[test]
fn plane_is_checked_against_the_arms() {
    let dir = tempfile::tempdir().unwrap();
    let figs = dir.path().join("figs");
    let simulate = |plane: &str, plot: bool| {
        let mut cmd = mms();
        cmd.arg("simulate").arg(scenario("paper-implicit.json"));
        if plot {
            cmd.arg("--plot").arg(&figs);
        }
        cmd.args(["--plane", plane]).args(SHORT);
        cmd
    };
    let stderr = |cmd: &mut Command| {
        let assert = cmd.assert().code(2);
        String::from_utf8(assert.get_output().stderr.clone()).unwrap()
    };
    // A joint the paper's 2-link arms do not have: rejected before the run, nothing written.
    let text = stderr(&mut simulate("0,5", true));
    assert!(
        text.contains("--plane 0,5: the scenario's arms have 2 joints (0..2)"),
        "{text}"
    );
    assert_eq!(text.trim().lines().count(), 1, "one message: {text}");
    assert!(!figs.exists());
    // Not two distinct indices (clap's message names the flag).
    for bad in ["1,1", "0", "a,b", "0,1,2"] {
        let text = stderr(&mut simulate(bad, true));
        assert!(text.contains("--plane"), "{bad}: {text}");
    }
    let text = stderr(&mut simulate("1,1", true));
    assert!(text.contains("the two joints must differ"), "{text}");
    // Only with --plot.
    let text = stderr(&mut simulate("0,1", false));
    assert!(text.contains("--plot"), "{text}");
    assert!(!figs.exists());
    // The plane swapped: joint 2 on the x axis, and the summary says so.
    let out = simulate("1,0", true).stdout_ok();
    let out = String::from_utf8(out).unwrap();
    assert!(
        out.contains("fig5-paths in the plane of joints q2 and q1"),
        "{out}"
    );
    let svg = std::fs::read_to_string(figs.join("fig5-paths.svg")).unwrap();
    assert!(svg.contains("joints q2 and q1 (Fig. 5)"));
}

#[cfg(target_os = "linux")]
#[test]
fn io_failure_while_writing_exits_1() {
    // /proc exists but holds no new files: the write itself fails.
    let assert = mms()
        .arg("sweep")
        .arg(paper())
        .args(["--runs", "1", "--quiet", "--out", "/proc/mms-cli-test.json"])
        .args(SHORT)
        .assert()
        .code(1);
    let stderr = String::from_utf8(assert.get_output().stderr.clone()).unwrap();
    assert!(stderr.contains("/proc"), "{stderr}");
}

/// Ctrl-C (SIGINT) stops a sweep: exit code 130, a message, and no output file.
#[cfg(unix)]
#[test]
fn interrupted_sweep_exits_130_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("s.json");
    let child = std::process::Command::new(Command::cargo_bin("mms-cli").unwrap().get_program())
        .arg("sweep")
        .arg(paper())
        .args(["--runs", "100000", "--threads", "1", "--out"])
        .arg(&out)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(700));
    let killed = std::process::Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    let output = child.wait_with_output().unwrap();
    assert_eq!(output.status.code(), Some(130));
    assert!(String::from_utf8_lossy(&output.stderr).contains("interrupted"));
    assert!(!out.exists());
}

/// The sweeps the first release pinned (`tests/fixtures/`, 100 runs each) come out of the
/// command line unchanged, notes and all: every value the fixture has (compared through its
/// keys, recursively) is in today's `--out` bit for bit; keys the fixture does not have
/// (`timing`, the ultimate bounds added since) are allowed. The one deliberate change since
/// is that the notes cite the repository's `docs/model.md` instead of a document outside it.
#[test]
fn pinned_sweeps_are_unchanged() {
    let dir = tempfile::tempdir().unwrap();
    for (name, isa) in ["paper", "paper-implicit", "switching"]
        .into_iter()
        .flat_map(|name| supported_isas().into_iter().map(move |isa| (name, isa)))
    {
        let out = dir.path().join(format!("{name}-{isa}.json"));
        mms()
            .env("MMS_ISA", isa)
            .args([
                "sweep",
                "--runs",
                "100",
                "--threads",
                "2",
                "--quiet",
                "--out",
            ])
            .arg(&out)
            .arg(scenario(&format!("{name}.json")))
            .assert()
            .success();
        let got = read_json(&out);
        let fixture = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join(format!("../../tests/fixtures/sweep-{name}-100.json"));
        if let Some(difference) = mms_experiment::first_difference(&got, &read_json(&fixture), "") {
            panic!(
                "{name} in {isa}: differs from {} at {difference}",
                fixture.display()
            );
        }
        assert_eq!(got["timing"]["isa"], isa, "{name}");
    }
}

/// The instruction sets this CPU runs, by `MMS_ISA`'s names.
fn supported_isas() -> Vec<&'static str> {
    mms_core::Isa::ALL
        .into_iter()
        .filter(|i| i.is_supported())
        .map(|i| i.name())
        .collect()
}

/// `MMS_ISA` picks the kernels' instruction set: a name that is none, or one this CPU lacks,
/// is bad input (exit 2, nothing written) naming what the CPU runs; `validate` runs nothing
/// and does not ask.
#[test]
fn a_bad_mms_isa_is_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("s.json");
    let lacking = mms_core::Isa::ALL.into_iter().find(|i| !i.is_supported());
    for (value, says) in [("sse9", "expected one of avx512, avx2, portable")]
        .into_iter()
        .chain(lacking.map(|i| (i.name(), "this CPU cannot run it")))
    {
        let assert = mms()
            .env("MMS_ISA", value)
            .args(["sweep", "--runs", "2", "--quiet", "--out"])
            .arg(&out)
            .arg(paper())
            .assert()
            .code(2);
        let stderr = String::from_utf8_lossy(&assert.get_output().stderr).to_string();
        assert!(
            stderr.contains("MMS_ISA") && stderr.contains(says),
            "{stderr}"
        );
        assert!(
            stderr.contains("portable"),
            "names what the CPU runs: {stderr}"
        );
        assert!(!out.exists());
        mms()
            .env("MMS_ISA", value)
            .arg("validate")
            .arg(paper())
            .assert()
            .success();
    }
}

/// A team of URDF arms runs through every subcommand; a bad robot file is bad input (exit
/// 2, one message naming the field and the URDF element, nothing written).
#[test]
fn urdf_teams_run_and_bad_robots_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let ur5 = scenario("ur5-team.json");
    let out = dir.path().join("sweep.json");
    mms()
        .args([
            "sweep",
            "--runs",
            "2",
            "--quiet",
            "--set",
            "simulation.duration=0.5",
            "--out",
        ])
        .arg(&out)
        .arg(&ur5)
        .assert()
        .success();
    assert_eq!(read_json(&out)["per_run"].as_array().unwrap().len(), 2);
    let traj = dir.path().join("traj.csv");
    mms()
        .args(["simulate", "--set", "simulation.duration=0.2", "--out"])
        .arg(&traj)
        .arg(&ur5)
        .assert()
        .success();
    let header = std::fs::read_to_string(&traj).unwrap();
    // 6 agents × 6 joints of q, qd, a, tau, and t and the five errors.
    assert_eq!(
        header.lines().next().unwrap().split(',').count(),
        1 + 4 * 36 + 5
    );
    let text = String::from_utf8(mms().arg("validate").arg(&ur5).stdout_ok()).unwrap();
    assert!(text.contains("joints m = 6"), "{text}");

    let robot = dir.path().join("slider.urdf");
    std::fs::write(
        &robot,
        r#"<robot name="r"><link name="base"/>
           <joint name="slider" type="planar"><parent link="base"/><child link="a"/>
             <axis xyz="0 0 1"/><limit lower="0" upper="1" effort="1" velocity="1"/></joint>
           <link name="a"><inertial><mass value="1"/>
             <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link></robot>"#,
    )
    .unwrap();
    let figs = dir.path().join("figs");
    for (arm, needle) in [
        (
            format!(r#"{{"type": "urdf", "path": "{}"}}"#, robot.display()),
            "joint \"slider\": planar",
        ),
        (
            r#"{"type": "urdf", "path": "no/such.urdf"}"#.to_owned(),
            "cannot read",
        ),
    ] {
        let assert = mms()
            .args(["simulate", "--plot"])
            .arg(&figs)
            .args(["--set", &format!("agents.arm={arm}")])
            .arg(&ur5)
            .assert()
            .code(2);
        let stderr = String::from_utf8(assert.get_output().stderr.clone()).unwrap();
        assert!(
            stderr.contains("agents.arm.path") && stderr.contains(needle),
            "{stderr}"
        );
        assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");
        assert!(!figs.exists());
    }
}

/// A robustness sweep: the imperfections' warnings on stderr, the clip fraction in the
/// table and as the CSV's last column, one per run.
#[test]
fn torque_limited_sweeps_report_the_clip_fraction() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("sweep.csv");
    let assert = mms()
        .args([
            "sweep",
            "--runs",
            "3",
            "--set",
            "simulation.duration=2",
            "--csv",
        ])
        .arg(&csv)
        .arg(scenario("robust-torque-limit.json"))
        .assert()
        .success();
    let out = assert.get_output();
    let stdout = String::from_utf8(out.stdout.clone()).unwrap();
    let stderr = String::from_utf8(out.stderr.clone()).unwrap();
    assert!(stderr.contains("warning: unlimited torque"), "{stderr}");
    assert!(stdout.contains("torque limit: clipped in"), "{stdout}");
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert!(lines.next().unwrap().ends_with(",clip_fraction"));
    for line in lines {
        let f: f64 = line.rsplit(',').next().unwrap().parse().unwrap();
        assert!((0.0..=1.0).contains(&f), "{line}");
    }
}

/// `--ci` adds each metric's bootstrap intervals to the table, the ones of `--out`.
#[test]
fn ci_prints_the_bootstrap_intervals_of_the_json() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("s.json");
    let text = mms()
        .arg("sweep")
        .arg(paper())
        .args(["--runs", "6", "--ci", "--out"])
        .arg(&out)
        .args(["--set", "simulation.duration=12"])
        .stdout_ok();
    let text = String::from_utf8(text).unwrap();
    assert!(
        text.contains("95 % confidence intervals (bootstrap, 1000 resamples of the runs):"),
        "{text}"
    );
    let f = &read_json(&out)["intervals"][0]["metrics"]["formation"];
    let [low, high] = [0, 1].map(|k| f["median_ci"][k].as_f64().unwrap());
    assert!(low <= f["median"].as_f64().unwrap() && f["median"].as_f64().unwrap() <= high);
    assert!(
        text.contains(&format!("  formation  median [{low:.2}, {high:.2}]")),
        "{text}"
    );
    // Velocity chatters under the explicit law: its intervals are not settled.
    assert!(
        text.contains("velocity   median [unsettled, unsettled]"),
        "{text}"
    );
    let plain = String::from_utf8(mms().arg("sweep").arg(paper()).args(SHORT).stdout_ok()).unwrap();
    assert!(!plain.contains("confidence intervals"));
}

/// A team with joint position limits: the time outside them per interval in the table, in
/// `--out` and as the CSV's `outside_limits` column; `simulate` gives its run's.
#[test]
fn sweeps_of_limited_arms_report_the_time_outside_the_limits() {
    let dir = tempfile::tempdir().unwrap();
    let (csv, json) = (dir.path().join("s.csv"), dir.path().join("s.json"));
    let panda = scenario("panda-team.json");
    // Every joint within 1 rad of 0: the Panda's joints 4 and 6 start outside their ranges.
    let short = [
        "--set",
        "simulation.duration=1",
        "--set",
        r#"initial.q={"uniform": [-1, 1]}"#,
    ];
    let stdout = mms()
        .args(["sweep", "--runs", "3", "--csv"])
        .arg(&csv)
        .arg("--out")
        .arg(&json)
        .args(short)
        .arg(&panda)
        .stdout_ok();
    let stdout = String::from_utf8(stdout).unwrap();
    assert!(
        stdout.contains("joint limits: 3/3 runs outside at some instant; instants outside: median"),
        "{stdout}"
    );
    let summary = read_json(&json);
    let limits = &summary["intervals"][0]["outside_limits"];
    assert_eq!(limits["runs"], 3);
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert!(
        lines
            .next()
            .unwrap()
            .ends_with(",effort_rms,outside_limits")
    );
    let fractions: Vec<f64> = lines
        .map(|line| line.rsplit(',').next().unwrap().parse().unwrap())
        .collect();
    assert_eq!(fractions.len(), 3);
    let max = fractions.iter().copied().fold(0.0, f64::max);
    assert_eq!(limits["fraction"]["max"].as_f64(), Some(max));
    assert!(max > 0.0 && max <= 1.0, "{fractions:?}");
    let stdout = mms().arg("simulate").args(short).arg(&panda).stdout_ok();
    let stdout = String::from_utf8(stdout).unwrap();
    assert!(
        stdout.contains(
            "instants with a joint outside its position limits (not enforced):\n  [0, 1) "
        ),
        "{stdout}"
    );
    // The paper's arm has no limits: nothing is said.
    let stdout =
        String::from_utf8(mms().arg("simulate").args(SHORT).arg(paper()).stdout_ok()).unwrap();
    assert!(!stdout.contains("position limits"), "{stdout}");
}

/// A heat map of the effort: each cell's team peak torque over the runs that did not
/// diverge (`4/4 runs`), the statistic named on the colour bar; a misspelt effort
/// statistic is refused, naming the choices.
#[test]
fn grids_draw_the_effort() {
    let dir = tempfile::tempdir().unwrap();
    let svg = dir.path().join("effort.svg");
    mms()
        .arg("sweep")
        .arg(paper())
        .args(["--runs", "4", "--quiet", "--grid", "controller.beta=2,8"])
        .args(["--heatmap", "effort.peak_max", "--heatmap-out"])
        .arg(&svg)
        .args(SHORT)
        .assert()
        .success();
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.contains("effort.peak_max"), "no label");
    assert_eq!(text.matches("4/4 runs").count(), 2, "{text}");
    let assert = mms()
        .arg("sweep")
        .arg(paper())
        .args(["--runs", "4", "--grid", "controller.beta=2,8"])
        .args(["--heatmap", "effort.peak", "--heatmap-out"])
        .arg(dir.path().join("bad.svg"))
        .args(SHORT)
        .assert()
        .code(2);
    let stderr = String::from_utf8(assert.get_output().stderr.clone()).unwrap();
    assert!(
        stderr.contains("unknown effort statistic \"peak\", expected one of runs, peak_median"),
        "{stderr}"
    );
    assert!(!dir.path().join("bad.svg").exists());
}

/// `timing` removed from a sweep summary's JSON.
fn without_timing(mut v: Value) -> String {
    v.as_object_mut().unwrap().remove("timing");
    serde_json::to_string(&v).unwrap()
}

#[test]
fn grid_cells_are_the_plain_sweeps_and_files_are_written() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("grid.json");
    let csv = dir.path().join("grid.csv");
    let png = dir.path().join("heat.png");
    let svg = dir.path().join("heat.svg");
    let grid = [
        "--grid",
        "controller.beta=2,8",
        "--grid",
        "simulation.dt=0.01:0.005:2",
    ];
    let stdout = mms()
        .arg("sweep")
        .arg(paper())
        .args(["--runs", "4", "--seed", "3", "--out"])
        .arg(&out)
        .arg("--csv")
        .arg(&csv)
        .args(["--heatmap", "formation.median", "--heatmap-out"])
        .arg(&png)
        .args(SHORT)
        .args(grid)
        .stdout_ok();
    let stdout = String::from_utf8(stdout).unwrap();
    assert!(
        stdout.contains("grid of paper: 4 cells (2 × 2), 4 runs each, seed 3"),
        "{stdout}"
    );
    assert_eq!(
        stdout.lines().filter(|l| l.starts_with("  8 ")).count(),
        2,
        "{stdout}"
    );

    let json = read_json(&out);
    assert_eq!(json["shape"], serde_json::json!([2, 2]));
    let cells = json["cells"].as_array().unwrap();
    assert_eq!(cells.len(), 4);
    for (k, (beta, dt)) in [("2", "0.01"), ("2", "0.005"), ("8", "0.01"), ("8", "0.005")]
        .into_iter()
        .enumerate()
    {
        assert_eq!(cells[k]["values"]["controller.beta"].to_string(), beta);
        assert_eq!(cells[k]["values"]["simulation.dt"].to_string(), dt);
        let plain = small_sweep(
            dir.path(),
            &format!("plain-{k}.json"),
            &[
                "--seed",
                "3",
                "--set",
                &format!("controller.beta={beta}"),
                "--set",
                &format!("simulation.dt={dt}"),
            ],
        );
        assert_eq!(
            without_timing(cells[k]["summary"].clone()),
            without_timing(plain),
            "cell {k}"
        );
    }

    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "controller.beta,simulation.dt,interval,start,end,metric,runs,tol,settled,min,median,p95,max,median_settled,p95_settled,ub_median,ub_p95,rms_median,rms_p95"
    );
    // 4 cells × 1 dwell interval (2 s) × 5 metrics.
    assert_eq!(lines.count(), 4 * 5);

    // The PNG decodes to the size it says; the SVG is an SVG.
    let decoder = png::Decoder::new(std::fs::File::open(&png).unwrap());
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let frame = reader.next_frame(&mut buf).unwrap();
    assert!(frame.width >= 500 && frame.height >= 250, "{frame:?}");
    assert!(buf.iter().any(|&b| b != 255), "a blank image");
    mms()
        .arg("sweep")
        .arg(paper())
        .args([
            "--runs",
            "2",
            "--quiet",
            "--heatmap",
            "velocity.median",
            "--heatmap-out",
        ])
        .arg(&svg)
        .args(SHORT)
        .args(["--grid", "controller.beta=2,4,8"])
        .assert()
        .success();
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(
        text.starts_with("<svg") && text.trim_end().ends_with("</svg>"),
        "{text}"
    );
    // With the explicit scheme the velocity error never settles: every cell is "none".
    assert_eq!(text.matches("\nnone\n").count(), 3, "{text}");
    no_temporary_files(dir.path());
}

#[test]
fn bad_grids_exit_2_name_the_cell_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("grid.json");
    let heat = dir.path().join("heat.svg");
    for (grid, extra, want) in [
        (
            vec!["controller.beta=2,-1"],
            vec![],
            "grid cell controller.beta=-1: controller.beta: must be > 0, got -1",
        ),
        (
            vec!["controller.beta=2", "controller.betta=1,2"],
            vec![],
            "grid cell controller.beta=2, controller.betta=1: override controller.betta: unknown field \"betta\"",
        ),
        (
            vec!["controller.beta="],
            vec![],
            "grid controller.beta=: empty value list",
        ),
        (
            vec!["controller.beta=1:x:3"],
            vec![],
            "grid controller.beta=1:x:3: stop \"x\" is not a finite number",
        ),
        (
            vec!["controller.beta=1:3:0"],
            vec![],
            "count \"0\" is not an integer >= 1",
        ),
        (
            vec!["controller.beta=two"],
            vec![],
            "grid cell controller.beta=two: controller.beta: expected a number",
        ),
        (
            vec!["formations.0.until=10", "formations[0].until=12"],
            vec![],
            "grid formations[0].until: the path is on two axes",
        ),
        (
            vec!["simulation.dt=1e400"],
            vec![],
            "grid simulation.dt=1e400: value 1: the value 1e400 is a number out of range",
        ),
        (
            vec!["controller.beta=2,4"],
            vec!["--heatmap", "formation.mean", "--heatmap-out"],
            "statistic formation.mean: unknown statistic \"mean\"",
        ),
        (
            vec!["controller.beta=2,4"],
            vec!["--heatmap-interval", "1"],
            "--heatmap-interval 1: out of range",
        ),
    ] {
        let mut cmd = mms();
        cmd.arg("sweep")
            .arg(paper())
            .args(["--runs", "2", "--out"])
            .arg(&out)
            .args(SHORT);
        for g in &grid {
            cmd.args(["--grid", g]);
        }
        cmd.args(&extra);
        if extra.last() == Some(&"--heatmap-out") {
            cmd.arg(&heat);
        }
        let assert = cmd.assert().code(2);
        let stderr = String::from_utf8(assert.get_output().stderr.clone()).unwrap();
        assert!(stderr.contains(want), "{grid:?}: {stderr}");
        assert_eq!(stderr.trim().lines().count(), 1, "one message: {stderr}");
        assert!(!out.exists() && !heat.exists(), "{grid:?}: written");
    }
    // --heatmap needs a grid and a file.
    mms()
        .arg("sweep")
        .arg(paper())
        .args(["--heatmap", "formation.median"])
        .assert()
        .code(2);
}

/// Issue 23, item 2: a grid of too many cells (10000 × 10000 aborted allocating 9.6 GB)
/// exits 2 at once, with one message that names the count, writing nothing.
#[test]
fn too_large_grids_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("grid.json");
    let assert = mms()
        .arg("sweep")
        .arg(scenario("paper-implicit.json"))
        .args(["--runs", "1", "--out"])
        .arg(&out)
        .args(["--grid", "controller.beta=1:2:10000"])
        .args(["--grid", "controller.alpha1=0.1:0.9:10000"])
        .assert()
        .code(2);
    let stderr = String::from_utf8(assert.get_output().stderr.clone()).unwrap();
    let want = "grid: 100000000 cells (10000 × 10000), more than the 1000000 a grid may have";
    assert!(stderr.contains(want), "{stderr}");
    assert_eq!(stderr.trim().lines().count(), 1, "one message: {stderr}");
    assert!(!out.exists());
}

/// Issue 23, item 10: `--set` with a value that is not valid JSON, or a number out of range,
/// says so (it used to say "got a string").
#[test]
fn set_values_that_are_not_json_are_named_as_such() {
    for (set, want) in [
        (
            "simulation.dt=1e400",
            "override simulation.dt: the value 1e400 is a number out of range",
        ),
        (
            "leader={\"type\":",
            "override leader: the value {\"type\": is not valid JSON",
        ),
    ] {
        let assert = mms()
            .arg("validate")
            .arg(paper())
            .args(["--set", set])
            .assert()
            .code(2);
        let stderr = String::from_utf8(assert.get_output().stderr.clone()).unwrap();
        assert!(stderr.contains(want), "{set}: {stderr}");
        assert!(!stderr.contains("got a string"), "{set}: {stderr}");
    }
}

/// Issue 23, items 9 and 12: the timing line says what ran, one run at a time for an
/// imperfect scenario (it claimed 8 lanes), and counts threads in English ("1 threads").
#[test]
fn the_timing_line_says_what_ran() {
    let timing = |name: &str| {
        let out = String::from_utf8(
            mms()
                .arg("sweep")
                .arg(scenario(name))
                .args(["--runs", "2", "--threads", "1"])
                .args(SHORT)
                .stdout_ok(),
        )
        .unwrap();
        out.lines()
            .find(|l| l.starts_with("timing: "))
            .unwrap_or_else(|| panic!("{name}: no timing line in {out}"))
            .to_owned()
    };
    let robust = timing("robust-delay.json");
    assert!(
        robust.contains(" s wall on 1 thread (one run at a time, portable), "),
        "{robust}"
    );
    let paper = timing("paper.json");
    assert!(paper.contains(" s wall on 1 thread (8 lanes, "), "{paper}");
}

/// Issue 23, item 12: an eigenvalue 0 computed as a tiny negative number is `0.0000`, not
/// `-0.0000` (the unpinned agent of Corollary 1's scenario).
#[test]
fn validate_writes_no_negative_zero() {
    let out = String::from_utf8(
        mms()
            .arg("validate")
            .arg(scenario("corollary1-unpinned.json"))
            .stdout_ok(),
    )
    .unwrap();
    assert!(out.contains("eig(L + diag P) = {0.0000, "), "{out}");
    assert!(!out.contains("-0.0000"), "{out}");
}

/// Issue 23, item 12: settle times are multiples of the sample time after the interval's
/// start, written as their shortest decimals (9.37, not 9.370000000000001), in the CSV and
/// the JSON alike. The switching scenario's intervals start at 15 and 35 s.
#[test]
fn settle_times_are_written_as_the_decimals_they_are() {
    let dir = tempfile::tempdir().unwrap();
    let (csv, json) = (dir.path().join("s.csv"), dir.path().join("s.json"));
    mms()
        .arg("sweep")
        .arg(scenario("switching.json"))
        .args(["--runs", "8", "--quiet", "--csv"])
        .arg(&csv)
        .arg("--out")
        .arg(&json)
        .assert()
        .success();
    // h = 0.01: at most two decimals in every settle-time field.
    let short = |text: &str| text.split_once('.').is_none_or(|(_, f)| f.len() <= 2);
    let csv = std::fs::read_to_string(&csv).unwrap();
    let mut seen = 0;
    for line in csv.lines().skip(1) {
        for field in line.split(',').skip(4).take(5).filter(|f| !f.is_empty()) {
            assert!(short(field), "settle time {field} in {line}");
            seen += 1;
        }
    }
    let v = read_json(&json);
    for run in v["per_run"].as_array().unwrap() {
        for times in run["settle"].as_object().unwrap().values() {
            for t in times.as_array().unwrap().iter().filter_map(Value::as_f64) {
                assert!(short(&t.to_string()), "settle time {t}");
                seen += 1;
            }
        }
    }
    assert!(seen > 100, "only {seen} settle times");
}
