//! Runs in SIMD lanes compute what each run computes alone: a sweep's summary (everything
//! but its timing) is the same for 1, 4 and 8 lanes and any thread count, on the paper's
//! team under both discretisations, a switching team, a serial-arm (URDF) team, and a team
//! in which some runs diverge next to healthy ones.

use mms_experiment::{Experiment, Lanes, SweepOptions};
use mms_scenario::Scenario;
use std::num::NonZeroUsize;
use std::path::Path;
use std::sync::atomic::AtomicBool;

fn scenario(file: &str, overrides: &[&str]) -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios")
        .join(file);
    let text = std::fs::read_to_string(&path).unwrap();
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    Scenario::from_json_in(&text, &overrides, path.parent().unwrap()).unwrap()
}

/// The summary as JSON without its wall-clock figures.
fn summary(experiment: &Experiment, runs: u64, lanes: Lanes, threads: usize) -> serde_json::Value {
    let options = SweepOptions {
        runs: Some(runs),
        seed: Some(7),
        threads: NonZeroUsize::new(threads),
        lanes: Some(lanes),
    };
    let s = experiment
        .sweep(options, &|| {}, &AtomicBool::new(false))
        .unwrap();
    let mut v = serde_json::to_value(&s).unwrap();
    v.as_object_mut().unwrap().remove("timing");
    v
}

/// Every width and thread count gives the summary of one run at a time on one thread.
fn same_for_every_width(experiment: &Experiment, runs: u64) -> serde_json::Value {
    let reference = summary(experiment, runs, Lanes::One, 1);
    for lanes in [Lanes::One, Lanes::Four, Lanes::Eight] {
        for threads in [1, 2] {
            let got = summary(experiment, runs, lanes, threads);
            assert!(
                got == reference,
                "{}: {lanes:?} × {threads} threads differs: {:?}",
                experiment.scenario().name,
                mms_experiment::first_difference(&got, &reference, "")
            );
        }
    }
    reference
}

#[test]
fn paper_explicit_is_the_same_in_lanes() {
    // 11 runs: one full pack of 8 and a tail of 3 (and of 4 + 4 + 3).
    let e = Experiment::new(scenario("paper.json", &["simulation.duration=16"]));
    same_for_every_width(&e, 11);
}

#[test]
fn paper_implicit_is_the_same_in_lanes() {
    let e = Experiment::new(scenario("paper-implicit.json", &["simulation.duration=16"]));
    same_for_every_width(&e, 11);
}

#[test]
fn switching_is_the_same_in_lanes() {
    let e = Experiment::new(scenario("switching.json", &["simulation.duration=12"]));
    same_for_every_width(&e, 9);
}

#[test]
fn a_serial_arm_team_is_the_same_in_lanes() {
    let e = Experiment::new(scenario("ur5-team.json", &["simulation.duration=3"]));
    same_for_every_width(&e, 9);
}

#[test]
fn a_diverging_lane_does_not_disturb_its_neighbours() {
    // A period of 20 ms and initial velocities up to ±100 rad/s make most runs leave the
    // finite numbers and leave others finite.
    let e = Experiment::new(scenario(
        "paper.json",
        &[
            "simulation.dt=0.02",
            "simulation.duration=5",
            "initial.qd.uniform=[-100, 100]",
        ],
    ));
    let s = same_for_every_width(&e, 16);
    let diverged = s["diverged"].as_array().unwrap().len();
    assert!(
        diverged > 0 && diverged < 16,
        "the case must mix diverged and healthy runs, {diverged} of 16 diverged"
    );
}

#[test]
fn a_large_team_run_split_over_threads_is_the_same() {
    // One run of a 1000-agent ring on 2 threads: its agents split over both per period.
    let e = Experiment::new(scenario("ring-1000.json", &["simulation.duration=0.3"]));
    same_for_every_width(&e, 1);
    // And two runs: a pack of two on two threads splits too.
    same_for_every_width(&e, 2);
}
