//! A master arm leading the team (docs/model.md#master-arm): on the analytic leader's exact
//! trajectory it gives the analytic-leader run to within integration error; the sweep
//! measures its jerk against β and takes T_f from it; what it did is recorded; an
//! operator's torque is validated and held for one period.

mod common;

use common::scenario;
use mms_experiment::{AnySimulation, Experiment, SweepOptions, Var};
use mms_scenario::Scenario;
use std::num::NonZeroUsize;
use std::sync::atomic::AtomicBool;

fn sweep(scenario: Scenario, runs: u64) -> mms_experiment::Summary {
    let options = SweepOptions {
        runs: Some(runs),
        seed: Some(1),
        threads: NonZeroUsize::new(2),
        lanes: None,
    };
    Experiment::new(scenario)
        .unwrap()
        .sweep(options, &|| {}, &AtomicBool::new(false))
        .unwrap()
}

/// The largest difference of q, q̇ and a between two runs over every period.
fn largest_difference(a: &mut dyn AnySimulation, b: &mut dyn AnySimulation, periods: u64) -> f64 {
    let mut worst = 0.0f64;
    for _ in 0..periods {
        a.step().unwrap();
        b.step().unwrap();
        for var in [Var::Q, Var::Qd, Var::A] {
            for (x, y) in a.to_vec(var).iter().zip(b.to_vec(var)) {
                worst = worst.max((x - y).abs());
            }
        }
    }
    worst
}

#[test]
fn a_master_on_the_leaders_trajectory_gives_the_analytic_leader_run() {
    // The master starts on the paper's circle and its computed torque keeps it there up to
    // RK4's error, ≈ 1e-8 rad over 5 s at one sub-step (crates/mms-core/tests/master.rs), so
    // a0 is off by about kp · 1e-8 = 1e-6; the team sees that through the estimators. The
    // difference is the master's integration error: it falls as RK4's fourth order when
    // both runs take more sub-steps.
    let worst = |substeps: &str| {
        let set = ["simulation.duration=20", substeps];
        let master = Experiment::new(scenario("master-slave.json", &set)).unwrap();
        let analytic = Experiment::new(scenario("paper-implicit.json", &set)).unwrap();
        (0..2)
            .map(|run| {
                let mut a = master.start_run(1, run);
                let mut b = analytic.start_run(1, run);
                largest_difference(a.as_mut(), b.as_mut(), 2000)
            })
            .fold(0.0, f64::max)
    };
    let (one, two) = (
        worst("simulation.substeps=1"),
        worst("simulation.substeps=2"),
    );
    eprintln!("largest |difference| of q, q̇, a over 20 s: {one:e} (1 sub-step), {two:e} (2)");
    assert!(one < 1e-4, "{one:e}");
    assert!(
        one / two > 8.0,
        "not the integration error: {one:e} then {two:e}"
    );
    let (with_master, alone) = (
        sweep(scenario("master-slave.json", &[]), 16),
        sweep(scenario("paper-implicit.json", &[]), 16),
    );
    for (s, (m, l)) in with_master
        .intervals
        .iter()
        .zip(&alone.intervals)
        .enumerate()
    {
        for metric in mms_core::Metric::ALL {
            let (m, l) = (m.metrics.get(metric), l.metrics.get(metric));
            assert_eq!(m.settled, l.settled, "interval {s}, {}", metric.name());
            assert_eq!(
                m.settled,
                16,
                "every error settles: interval {s}, {}",
                metric.name()
            );
        }
    }
    for (m, l) in with_master.per_run.iter().zip(&alone.per_run) {
        for metric in mms_core::Metric::ALL {
            for (x, y) in m.settle.get(metric).iter().zip(l.settle.get(metric)) {
                let (x, y) = (x.unwrap(), y.unwrap());
                assert!(
                    (x - y).abs() <= 0.01 + 1e-9,
                    "run {}: {x} against {y}",
                    m.run
                );
            }
        }
    }
}

#[test]
fn the_sweep_measures_the_masters_jerk_against_beta() {
    let continuous = sweep(scenario("master-slave.json", &["simulation.duration=5"]), 4);
    let j = continuous.master_jerk.unwrap();
    // The reference's jerk, 30 (0.05π)³.
    assert!((j.max - 0.1163).abs() < 1e-3 && j.holds(), "{j:?}");
    assert!(continuous.per_run.iter().all(|r| r.bound.is_some()));

    let sampled = sweep(scenario("master-slave-sampled.json", &[]), 4);
    let j = sampled.master_jerk.unwrap();
    // A sampled servo at 10 ms: a0 jumps by ≈ 0.47 rad/s² in the first period, and by
    // more than β·h per period for most of the run (the NumPy reference measures the same).
    assert!((45.0..50.0).contains(&j.max) && j.at == 0.0, "{j:?}");
    assert!(j.last_at_least_beta.is_some_and(|t| t > 40.0), "{j:?}");
    assert!(sampled.per_run.iter().all(|r| r.bound.is_none()));
    let interval = &sampled.intervals[0];
    assert_eq!(interval.metrics.get(mms_core::Metric::Estimator).settled, 0);
    let notes: Vec<String> = sampled.notes.iter().map(ToString::to_string).collect();
    assert!(
        notes
            .iter()
            .any(|n| n.contains("the master's measured jerk")),
        "{notes:?}"
    );
}

#[test]
fn a_master_started_off_its_reference_has_a_large_jerk_at_first() {
    let e = Experiment::new(scenario(
        "master-slave.json",
        &["leader.initial.q=[29, 0.5]", "leader.initial.qd=[0, 0]"],
    ))
    .unwrap();
    let j = e.setup().master_jerk.unwrap();
    assert!((1800.0..2000.0).contains(&j.max) && j.at == 0.0, "{j:?}");
    let last = j.last_at_least_beta.unwrap();
    assert!((0.5..0.9).contains(&last), "{j:?}");
    // validate's estimate is the reference's, and says so.
    let warnings: Vec<String> = e
        .scenario()
        .warnings()
        .iter()
        .map(ToString::to_string)
        .collect();
    assert!(
        warnings
            .iter()
            .any(|w| w.contains("off its reference") && w.contains("estimate")),
        "{warnings:?}"
    );
}

#[test]
fn a_recorded_run_keeps_what_the_master_did() {
    let e = Experiment::new(scenario("master-slave.json", &["simulation.duration=2"])).unwrap();
    let initial = e.scenario().initial_state(1, 0);
    let recorded = e.simulate(&initial, 1, 0, 10);
    let traj = &recorded.trajectory;
    let master = traj.master.as_ref().unwrap();
    let m = traj.joints;
    let sim = e.start_run(1, 0);
    for (s, &t) in traj.t.iter().enumerate() {
        let want = sim.leader_at(t);
        assert_eq!(&master.q[s * m..(s + 1) * m], &want.position[..]);
        assert_eq!(&master.a[s * m..(s + 1) * m], &want.acceleration[..]);
        assert_eq!(&master.tau[s * m..(s + 1) * m], &want.torque.unwrap()[..]);
    }
    // An analytic leader records none.
    let plain = Experiment::new(scenario(
        "paper-implicit.json",
        &["simulation.duration=0.1"],
    ))
    .unwrap();
    let initial = plain.scenario().initial_state(1, 0);
    assert!(
        plain
            .simulate(&initial, 1, 0, 1)
            .trajectory
            .master
            .is_none()
    );
}

#[test]
fn an_operators_torque_is_checked_and_held_for_one_period() {
    let e = Experiment::new(scenario("master-slave.json", &["simulation.duration=1"])).unwrap();
    let mut sim = e.start_run(1, 0);
    assert!(sim.has_master());
    let wrong = sim.hold_leader_torque(&[1.0]).unwrap_err();
    assert!(
        wrong.contains("leader_torque") && wrong.contains("2 values"),
        "{wrong}"
    );
    let nan = sim.hold_leader_torque(&[0.0, f64::NAN]).unwrap_err();
    assert!(
        nan.contains("leader_torque[1]") && nan.contains("finite"),
        "{nan}"
    );

    // Letting the master go limp (zero torque) for one period, then the drive again.
    let drive = sim.leader_at(0.0);
    let mut pushed = sim.clone();
    pushed.hold_leader_torque(&[0.0, 0.0]).unwrap();
    assert_eq!(pushed.leader_at(0.0).position, drive.position);
    assert_eq!(pushed.leader_at(0.0).torque.unwrap(), vec![0.0, 0.0]);
    assert_ne!(pushed.leader_at(0.0).acceleration, drive.acceleration);
    pushed.step().unwrap();
    sim.step().unwrap();
    assert_ne!(
        pushed.leader_at(0.01).position,
        sim.leader_at(0.01).position
    );
    // The drive takes over again: the paths part, and the pinned agents follow theirs.
    assert!(
        !pushed
            .leader_at(0.01)
            .torque
            .unwrap()
            .iter()
            .all(|&x| x == 0.0)
    );
    for _ in 0..20 {
        pushed.step().unwrap();
        sim.step().unwrap();
    }
    assert_ne!(
        pushed.to_vec(Var::Q),
        sim.to_vec(Var::Q),
        "the team heard it"
    );

    let mut plain = Experiment::new(scenario("paper.json", &["simulation.duration=0.1"]))
        .unwrap()
        .start_run(1, 0);
    assert!(!plain.has_master());
    let curve = plain.hold_leader_torque(&[0.0, 0.0]).unwrap_err();
    assert!(curve.contains("analytic"), "{curve}");
}

#[test]
fn an_open_loop_torque_drives_the_master() {
    let drive = r#"leader.drive={"type": "torque", "offset": [5, 10], "amplitude": [20, 8], "frequency": 0.3, "phase": [0, 1]}"#;
    let s = scenario("master-slave.json", &[drive, "simulation.duration=3"]);
    assert!(s.jerk_sup().is_nan(), "no estimate before the run");
    let e = Experiment::new(s).unwrap();
    let sim = e.start_run(1, 0);
    let tau = sim.leader_at(0.5).torque.unwrap();
    let w = 2.0 * std::f64::consts::PI * 0.3;
    assert_eq!(
        tau,
        vec![
            5.0 + 20.0 * libm::sin(w * 0.5),
            10.0 + 8.0 * libm::sin(w * 0.5 + 1.0)
        ]
    );
    let summary = sweep(e.scenario().clone(), 2);
    assert!(summary.master_jerk.is_some_and(|j| j.max.is_finite()));
}
