//! Runs in SIMD lanes compute what each run computes alone: a sweep's summary (everything
//! but its timing) is the same for 1, 4 and 8 lanes, any thread count and every instruction
//! set this CPU runs, on the paper's team under both discretisations, a switching team, a
//! serial-arm (URDF) team, a team led by a master arm, and a team in which some runs
//! diverge next to healthy ones.

mod common;

use common::scenario;
use mms_experiment::{Experiment, Isa, Lanes, SweepOptions};
use std::num::NonZeroUsize;
use std::sync::atomic::AtomicBool;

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

/// Every width, thread count and instruction set gives the summary of one run at a time on
/// one thread; the timing says which width and instruction set ran.
fn same_for_every_width(experiment: &Experiment, runs: u64) -> serde_json::Value {
    let reference = summary(experiment, runs, Lanes::One, 1);
    let scenario = experiment.scenario();
    for isa in Isa::ALL.into_iter().filter(|i| i.is_supported()) {
        let experiment = Experiment::new_in(scenario.clone(), isa).unwrap();
        for lanes in [Lanes::One, Lanes::Four, Lanes::Eight] {
            for threads in [1, 2] {
                let got = summary(&experiment, runs, lanes, threads);
                assert!(
                    got == reference,
                    "{}: {lanes:?} × {threads} threads in {} differs: {:?}",
                    scenario.name,
                    isa.name(),
                    mms_experiment::first_difference(&got, &reference, "")
                );
            }
            assert_eq!(
                experiment.runs_in(lanes),
                expected_run(&experiment, lanes, isa)
            );
        }
    }
    reference
}

/// What a sweep of `lanes` lanes runs in: that width in `isa` where the scenario goes in
/// lanes (an ideal one) and `isa` has packs (on x86-64 the portable build has none), one
/// run at a time in the portable build otherwise.
fn expected_run(experiment: &Experiment, lanes: Lanes, isa: Isa) -> (Lanes, Isa) {
    let ideal = experiment
        .scenario()
        .imperfections
        .as_ref()
        .is_none_or(|i| i.is_neutral());
    let packs = !(isa == Isa::Portable && cfg!(target_arch = "x86_64"));
    if ideal && packs && lanes != Lanes::One {
        (lanes, isa)
    } else {
        (Lanes::One, Isa::Portable)
    }
}

#[test]
fn paper_explicit_is_the_same_in_lanes() {
    // 11 runs: one full pack of 8 and a tail of 3 (and of 4 + 4 + 3).
    let e = Experiment::new(scenario("paper.json", &["simulation.duration=16"])).unwrap();
    same_for_every_width(&e, 11);
}

#[test]
fn paper_implicit_is_the_same_in_lanes() {
    let e = Experiment::new(scenario("paper-implicit.json", &["simulation.duration=16"])).unwrap();
    same_for_every_width(&e, 11);
}

#[test]
fn switching_is_the_same_in_lanes() {
    let e = Experiment::new(scenario("switching.json", &["simulation.duration=12"])).unwrap();
    same_for_every_width(&e, 9);
}

#[test]
fn a_serial_arm_team_is_the_same_in_lanes() {
    let e = Experiment::new(scenario("ur5-team.json", &["simulation.duration=3"])).unwrap();
    same_for_every_width(&e, 9);
}

#[test]
fn a_master_arm_team_is_the_same_in_lanes() {
    // Both servos, and a master that starts off its reference (a large jerk at first).
    for overrides in [
        &["simulation.duration=6"][..],
        &["simulation.duration=6", "leader.drive.servo=\"sampled\""],
        &[
            "simulation.duration=6",
            "leader.initial.q=[29, 0.5]",
            "leader.initial.qd=[0, 0]",
        ],
    ] {
        let e = Experiment::new(scenario("master-slave.json", overrides)).unwrap();
        let s = same_for_every_width(&e, 9);
        assert_eq!(
            s["master_jerk"]["beta"], 4.0,
            "the summary reports the master's jerk"
        );
    }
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
    ))
    .unwrap();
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
    let e = Experiment::new(scenario("ring-1000.json", &["simulation.duration=0.3"])).unwrap();
    same_for_every_width(&e, 1);
    // And two runs: a pack of two on two threads splits too.
    same_for_every_width(&e, 2);
}

#[test]
fn an_imperfect_team_runs_one_at_a_time_and_says_so() {
    let e = Experiment::new(scenario("robust-delay.json", &["simulation.duration=2"])).unwrap();
    same_for_every_width(&e, 3);
    assert_eq!(e.runs_in(Lanes::Eight), (Lanes::One, Isa::Portable));
    let s = summary_with_timing(&e, 2, Lanes::Eight);
    assert_eq!(s["timing"]["lanes"], 1);
    assert_eq!(s["timing"]["isa"], "portable");
}

#[test]
fn the_timing_names_the_instruction_set_that_ran() {
    let sc = scenario("paper.json", &["simulation.duration=1"]);
    for isa in Isa::ALL.into_iter().filter(|i| i.is_supported()) {
        let e = Experiment::new_in(sc.clone(), isa).unwrap();
        let s = summary_with_timing(&e, 8, Lanes::Eight);
        let (lanes, ran) = expected_run(&e, Lanes::Eight, isa);
        assert_eq!(s["timing"]["lanes"], lanes.count());
        assert_eq!(s["timing"]["isa"], ran.name());
    }
}

/// The whole summary of a sweep, its timing included.
fn summary_with_timing(experiment: &Experiment, runs: u64, lanes: Lanes) -> serde_json::Value {
    let options = SweepOptions {
        runs: Some(runs),
        seed: Some(7),
        threads: NonZeroUsize::new(1),
        lanes: Some(lanes),
    };
    let s = experiment
        .sweep(options, &|| {}, &AtomicBool::new(false))
        .unwrap();
    serde_json::to_value(&s).unwrap()
}
