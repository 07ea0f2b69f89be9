//! Joint position limits in runs: per run and dwell interval, the fraction of recorded
//! instants at which any joint of any agent is outside its URDF position range. Every run
//! path counts it (one run, lane packs of 4 and 8, a recorded run), and it must equal the
//! count made afresh from the recorded trajectory; on a scenario built to cross a limit it
//! must match the fraction of the reference that lies outside; the summary gives its median
//! and max across runs, and a team without limits reports nothing.

use mms_core::{Leader, Metric};
use mms_experiment::{Experiment, Lanes, SweepOptions};
use mms_scenario::Scenario;
use serde_json::{Value, json};
use std::num::NonZeroUsize;
use std::path::Path;
use std::sync::atomic::AtomicBool;

/// The elbow's position range.
const ELBOW: (f64, f64) = (-1.0, 1.0);
/// The offset of the first formation in q2 (+ for even agents, − for odd).
const OFFSET: f64 = 0.2;

/// A two-link arm whose shoulder is unlimited (continuous) and whose elbow is limited to
/// [`ELBOW`].
fn limited_arm(dir: &Path) -> String {
    let link = |name: &str| {
        format!(
            r#"<link name="{name}"><inertial><origin xyz="0.5 0 0"/><mass value="1"/>
               <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.02"/></inertial></link>"#
        )
    };
    let text = format!(
        r#"<robot name="limited"><link name="base"/>{}{}
           <joint name="shoulder" type="continuous"><parent link="base"/><child link="upper"/>
             <axis xyz="0 0 1"/></joint>
           <joint name="elbow" type="revolute"><origin xyz="1 0 0"/><parent link="upper"/>
             <child link="forearm"/><axis xyz="0 0 1"/>
             <limit lower="{}" upper="{}" effort="100" velocity="10"/></joint></robot>"#,
        link("upper"),
        link("forearm"),
        ELBOW.0,
        ELBOW.1
    );
    let path = dir.join("limited.urdf");
    std::fs::write(&path, text).unwrap();
    path.display().to_string()
}

/// The paper's implicit team on the limited arm, started near 0; the leader circles with radius 1.2 in
/// (q1, q2) at 0.5 rad/s. Formation 0 (to t = 10) offsets q2 by ±[`OFFSET`], formation 1
/// (to t = 20) is the leader itself, so q2's reference leaves [−1, 1] in both.
fn crossing(dir: &Path) -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/paper-implicit.json");
    let mut v: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let agents = v["agents"].as_object_mut().unwrap();
    agents.remove("model");
    agents.remove("arm");
    v["agents"]["arm"] = json!({"type": "urdf", "path": limited_arm(dir), "gravity": [0, 0, 0]});
    v["leader"] = json!({"type": "circle", "center": [0.0, 0.0], "radius": 1.2, "omega": 0.5});
    let offsets: Vec<[f64; 2]> = (0..6)
        .map(|i| [0.0, if i % 2 == 0 { OFFSET } else { -OFFSET }])
        .collect();
    let zero = [[0.0, 0.0]; 6];
    v["formations"] = json!([{"offsets": offsets, "until": 10.0}, {"offsets": zero}]);
    v["simulation"]["duration"] = json!(20.0);
    let near = json!({"uniform": [-0.2, 0.2]});
    v["initial"] = json!({"q": near, "qd": near, "a": near});
    v["name"] = json!("crossing");
    Scenario::from_value(v).unwrap()
}

fn options(runs: u64) -> SweepOptions {
    SweepOptions {
        runs: Some(runs),
        seed: Some(1),
        threads: NonZeroUsize::new(2),
        lanes: None,
    }
}

/// The fraction per dwell interval counted afresh from run `run`'s trajectory recorded
/// every period (the instants after t = 0), against the elbow's range written here.
fn from_trajectory(experiment: &Experiment, run: u64) -> Vec<Option<f64>> {
    let setup = experiment.setup();
    let initial = experiment.scenario().initial_state(1, run);
    let recorded = experiment.simulate(&initial, 1, run, 1);
    let traj = &recorded.trajectory;
    let mut counts = vec![(0u64, 0u64); setup.dwell_intervals.len()];
    for s in 0..traj.len() {
        if traj.k[s] == 0 {
            continue;
        }
        let interval = mms_core::piece_at(&setup.formation_untils, traj.t[s], setup.dt);
        let Some(count) = counts.get_mut(interval) else {
            continue;
        };
        let q = traj.sample(&traj.q, s);
        let outside = q.chunks(2).any(|row| row[1] < ELBOW.0 || row[1] > ELBOW.1);
        count.0 += 1;
        count.1 += u64::from(outside);
    }
    let fractions: Vec<Option<f64>> = counts
        .iter()
        .map(|&(n, out)| (n > 0).then(|| out as f64 / n as f64))
        .collect();
    assert_eq!(recorded.outside_limits, fractions, "recorded run {run}");
    fractions
}

#[test]
fn every_run_path_counts_the_instants_outside_as_the_trajectory_shows_them() {
    let dir = tempfile::tempdir().unwrap();
    let experiment = Experiment::new(crossing(dir.path())).unwrap();
    let limits = experiment.setup().position_limits.clone().unwrap();
    // Agent by agent: the continuous shoulder unbounded, the elbow [−1, 1].
    assert_eq!(limits.lower[..2], [f64::NEG_INFINITY, ELBOW.0]);
    assert_eq!(limits.upper[..2], [f64::INFINITY, ELBOW.1]);
    assert_eq!(experiment.runs_in(Lanes::Eight).0, Lanes::Eight);
    let never = AtomicBool::new(false);
    let eight = experiment.run_pack(1, 0..8, Lanes::Eight, &never).unwrap();
    let four = experiment.run_pack(1, 0..8, Lanes::Four, &never).unwrap();
    for run in 0..8 {
        let expected = from_trajectory(&experiment, run);
        assert!(
            expected.iter().all(|f| f.is_some_and(|f| f > 0.0)),
            "{expected:?}"
        );
        let k = run as usize;
        assert_eq!(
            experiment.run_one(1, run).outside_limits,
            expected,
            "run {run}"
        );
        assert_eq!(eight[k].outside_limits, expected, "run {run}, 8 lanes");
        assert_eq!(four[k].outside_limits, expected, "run {run}, 4 lanes");
    }
}

/// Once the team tracks, the instants outside are those at which the reference x0 + η is
/// outside: in formation 1 (η = 0) |1.2 sin(0.5 t)| > 1 for every agent at once.
#[test]
fn a_tracking_team_is_outside_where_its_reference_is() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = crossing(dir.path());
    let leader = scenario.leader_model::<2>();
    let setup = Experiment::new(scenario.clone()).unwrap().setup().clone();
    let reference = |s: usize, offsets: &[f64]| {
        let iv = setup.dwell_intervals[s];
        let instants: Vec<f64> = (1..=setup.periods)
            .map(|k| k as f64 * setup.dt)
            .filter(|&t| mms_core::piece_at(&setup.formation_untils, t, setup.dt) == s)
            .collect();
        assert!(instants.first().unwrap() >= &iv.start);
        let outside = instants
            .iter()
            .filter(|&&t| {
                let q2 = leader.state(t).position[1];
                offsets
                    .iter()
                    .any(|eta| q2 + eta < ELBOW.0 || q2 + eta > ELBOW.1)
            })
            .count();
        outside as f64 / instants.len() as f64
    };
    let expected = [reference(0, &[OFFSET, -OFFSET]), reference(1, &[0.0])];
    let summary = Experiment::new(scenario)
        .unwrap()
        .sweep(options(8), &|| {}, &AtomicBool::new(false))
        .unwrap();
    assert!(summary.diverged.is_empty());
    for (s, want) in expected.iter().enumerate() {
        let l = summary.intervals[s].outside_limits.unwrap();
        assert_eq!((l.runs, l.runs_outside), (8, 8), "interval {s}");
        let (median, max) = (l.fraction.median.unwrap(), l.fraction.max.unwrap());
        // Each interval begins with the team's approach to its formation (from a start near
        // 0, and after the switch at t = 10), which takes about 2 % of the instants.
        let slack = 0.02;
        assert!(
            (median - want).abs() < slack,
            "interval {s}: median {median} against the reference's {want}"
        );
        assert!(
            max >= median && max - want < 2.0 * slack,
            "interval {s}: max {max}"
        );
    }
    // The team tracked its reference in both formations.
    for iv in &summary.intervals {
        assert_eq!(iv.metrics.get(Metric::Tracking).settled, 8);
    }
}

/// The summary's statistics are those of the per-run fractions; without limits there are
/// none, in the summary and in its JSON.
#[test]
fn the_summary_gives_median_and_max_and_nothing_without_limits() {
    let dir = tempfile::tempdir().unwrap();
    let summary = Experiment::new(crossing(dir.path()))
        .unwrap()
        .sweep(options(5), &|| {}, &AtomicBool::new(false))
        .unwrap();
    for (s, iv) in summary.intervals.iter().enumerate() {
        let mut f: Vec<f64> = summary
            .per_run
            .iter()
            .map(|r| r.outside_limits.as_ref().unwrap()[s].unwrap())
            .collect();
        f.sort_by(f64::total_cmp);
        let l = iv.outside_limits.unwrap();
        assert_eq!(l.fraction.median, Some(f[2]));
        assert_eq!(l.fraction.max, Some(f[4]));
    }
    let json = summary.to_json_without_timing();
    assert!(json["intervals"][0]["outside_limits"]["fraction"]["max"].is_number());
    assert!(json["per_run"][0]["outside_limits"].is_array());

    let paper = Experiment::new(Scenario::paper())
        .unwrap()
        .sweep(options(2), &|| {}, &AtomicBool::new(false))
        .unwrap();
    assert!(paper.intervals.iter().all(|iv| iv.outside_limits.is_none()));
    assert!(paper.per_run.iter().all(|r| r.outside_limits.is_none()));
    let text = paper.to_json_without_timing().to_string();
    assert!(!text.contains("outside_limits"), "{text}");
}
