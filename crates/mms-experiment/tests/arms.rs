//! Teams of arms beyond the paper's: with `implicit-local` at the scenario's dt, every
//! metric settles in every dwell interval for 20 seeds on the three-link planar team and on
//! the 6-joint (UR5-class) team; a mixed-payload team behaves like identical arms (the law
//! cancels each arm's own dynamics); the same arm given three ways (closed-form `planar2`,
//! `planar` with two links, the equivalent URDF) gives the same runs.

use mms_experiment::{Experiment, SweepOptions, Var};
use mms_scenario::Scenario;
use std::num::NonZeroUsize;
use std::path::Path;
use std::sync::atomic::AtomicBool;

fn scenario(name: &str) -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../../scenarios/{name}.json"));
    Scenario::from_path(&path).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// Runs 0..20 of seed 1: every metric settled in every dwell interval, nothing diverged.
fn all_settle(scenario: Scenario) {
    let name = scenario.name.clone();
    let summary = Experiment::new(scenario)
        .unwrap()
        .sweep(
            SweepOptions {
                runs: Some(20),
                seed: Some(1),
                threads: NonZeroUsize::new(2),
                lanes: None,
            },
            &|| {},
            &AtomicBool::new(false),
        )
        .unwrap();
    assert!(
        summary.diverged.is_empty(),
        "{name}: {:?}",
        summary.diverged
    );
    for (s, iv) in summary.intervals.iter().enumerate() {
        for m in mms_core::Metric::ALL {
            let settled = iv.metrics.get(m).settled;
            assert_eq!(
                settled,
                20,
                "{name}: interval {s}, {}: {settled}/20",
                m.name()
            );
        }
    }
    assert_eq!(summary.estimator_bound.within, 20, "{name}");
}

#[test]
fn planar3_team_settles_for_20_seeds() {
    let sc = scenario("planar3");
    assert_eq!(sc.joints(), 3);
    all_settle(sc);
}

#[test]
fn ur5_team_settles_for_20_seeds() {
    let sc = scenario("ur5-team");
    assert_eq!(sc.joints(), 6);
    all_settle(sc);
}

#[test]
fn panda_and_mixed_payload_teams_settle() {
    all_settle(scenario("panda-team"));
    all_settle(scenario("mixed-payload"));
}

/// Exact inverse dynamics: in continuous time the closed loop does not depend on the arm's
/// parameters, so the payloads change the torques and, in sampled data, the motion only
/// through the torque held over a period while H(q) and C(q, q̇) move: a difference of order
/// h that a ten times smaller step shrinks by about ten.
fn payload_difference(dt: f64) -> (f64, f64) {
    let mut value = scenario("mixed-payload").to_value();
    value["simulation"]["dt"] = dt.into();
    let mixed = Scenario::from_value(value).unwrap();
    let mut value = mixed.to_value();
    let first = value["agents"]["arms"][0].clone();
    value["agents"]
        .as_object_mut()
        .unwrap()
        .remove("arms")
        .unwrap();
    value["agents"]["arm"] = first;
    let same = Scenario::from_value(value).unwrap();
    let (a, b) = (
        Experiment::new(mixed).unwrap(),
        Experiment::new(same).unwrap(),
    );
    let (mut x, mut y) = (a.start_run(1, 3), b.start_run(1, 3));
    let periods = (2.0 / dt).round() as usize;
    for _ in 0..periods {
        x.step().unwrap();
        y.step().unwrap();
    }
    let (qx, qy) = (x.to_vec(Var::Q), y.to_vec(Var::Q));
    let dq = qx
        .iter()
        .zip(&qy)
        .map(|(p, q)| (p - q).abs())
        .fold(0.0, f64::max);
    let (tx, ty) = (x.to_vec(Var::Tau), y.to_vec(Var::Tau));
    // Agent 5 carries 5 kg more than agent 0's arm of the uniform team.
    let m = 6;
    let dtau = (0..m)
        .map(|j| (tx[5 * m + j] - ty[5 * m + j]).abs())
        .fold(0.0, f64::max);
    (dq, dtau)
}

#[test]
fn payloads_change_torques_and_motion_only_at_order_h() {
    let (coarse, dtau) = payload_difference(0.01);
    let (fine, _) = payload_difference(0.001);
    assert!(dtau > 1.0, "payload torque difference {dtau}");
    assert!(coarse < 0.1, "max |Δq| at 10 ms = {coarse}");
    assert!(
        fine < coarse / 5.0,
        "max |Δq|: {fine} at 1 ms vs {coarse} at 10 ms"
    );
}

/// The paper's arm as `planar2`, as `planar` with its two links and as a URDF file: the
/// same run to rounding (the closed loop is contractive with implicit-local).
#[test]
fn one_arm_three_ways_gives_one_run() {
    let paper = scenario("paper-implicit");
    let as_planar = Scenario::from_json_with_overrides(
        &paper.to_value().to_string(),
        &[r#"agents.arm={"type": "planar", "g": 9.81, "links": [
            {"length": 1, "mass": 1, "com": 0.5, "inertia": 0.08333333333333333},
            {"length": 1, "mass": 1, "com": 0.5, "inertia": 0.08333333333333333}]}"#
            .to_owned()],
    )
    .unwrap();
    let dir = tempfile::tempdir().unwrap();
    let urdf = dir.path().join("planar2.urdf");
    std::fs::write(&urdf, PLANAR2_URDF).unwrap();
    let as_urdf = Scenario::from_json_with_overrides(
        &paper.to_value().to_string(),
        &[format!(
            r#"agents.arm={{"type": "urdf", "path": "{}", "gravity": [0, -9.81, 0]}}"#,
            urdf.display()
        )],
    )
    .unwrap();
    let runs: Vec<Vec<f64>> = [paper, as_planar, as_urdf]
        .into_iter()
        .map(|s| {
            let e = Experiment::new(s).unwrap();
            let mut sim = e.start_run(1, 0);
            for _ in 0..500 {
                sim.step().unwrap();
            }
            sim.to_vec(Var::Q)
        })
        .collect();
    for other in &runs[1..] {
        let d = runs[0]
            .iter()
            .zip(other)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(d < 1e-9, "max |Δq| = {d}");
    }
}

/// The paper's uniform 2-link arm in URDF: z axes, links along x, inertia about the com.
const PLANAR2_URDF: &str = r#"<?xml version="1.0"?>
<robot name="planar2">
  <link name="base"/>
  <joint name="shoulder" type="revolute">
    <parent link="base"/><child link="upper"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-10" upper="10" effort="100" velocity="10"/>
  </joint>
  <link name="upper">
    <inertial><origin xyz="0.5 0 0" rpy="0 0 0"/><mass value="1"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.08333333333333333" iyz="0" izz="0.08333333333333333"/></inertial>
  </link>
  <joint name="elbow" type="revolute">
    <parent link="upper"/><child link="fore"/>
    <origin xyz="1 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-10" upper="10" effort="100" velocity="10"/>
  </joint>
  <link name="fore">
    <inertial><origin xyz="0.5 0 0" rpy="0 0 0"/><mass value="1"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.08333333333333333" iyz="0" izz="0.08333333333333333"/></inertial>
  </link>
</robot>
"#;

/// Every example in `scenarios/` builds its experiment and steps without diverging.
#[test]
fn every_example_builds_and_steps() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
    let mut count = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "json") {
            continue;
        }
        let scenario = Scenario::from_path(&path).unwrap();
        let experiment = Experiment::new(scenario).unwrap();
        let mut sim = experiment.start_run(1, 0);
        for _ in 0..5 {
            sim.step()
                .unwrap_or_else(|e| panic!("{}: diverged {e:?}", path.display()));
        }
        count += 1;
    }
    assert!(count >= 14, "{count} examples");
}
