//! Imperfect plants and networks (docs/model.md#imperfect-plants-and-networks): neutral values
//! are the ideal run bit for bit; a limit above every torque changes nothing; the estimator
//! does not see the clip; noise and losses have the statistics asked for, and depend on
//! (seed, run) alone. (True arms, clip, disturbance and delay are checked against the
//! independent NumPy model by tests/reference/check_agreement.py --imperfections.)

use mms_core::{Imperfections, Planar2, Simulation, TeamLeader};
use mms_experiment::{Experiment, SweepOptions, Var};
use mms_scenario::Scenario;
use std::num::NonZeroUsize;
use std::path::Path;
use std::sync::atomic::AtomicBool;

fn paper(overrides: &[&str]) -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/paper-implicit.json");
    let overrides: Vec<String> = overrides.iter().map(|s| (*s).to_owned()).collect();
    Scenario::from_path_with_overrides(&path, &overrides).unwrap()
}

fn summary(scenario: Scenario, runs: u64) -> serde_json::Value {
    Experiment::new(scenario)
        .unwrap()
        .sweep(
            SweepOptions {
                runs: Some(runs),
                seed: Some(1),
                threads: NonZeroUsize::new(2),
                lanes: None,
            },
            &|| {},
            &AtomicBool::new(false),
        )
        .unwrap()
        .to_json_without_timing()
}

/// Steps a run of `scenario` for `periods`, returning (q, a) after each period.
fn trajectory(scenario: Scenario, run: u64, periods: usize) -> Vec<(Vec<f64>, Vec<f64>)> {
    let experiment = Experiment::new(scenario).unwrap();
    let mut sim = experiment.start_run(1, run);
    (0..periods)
        .map(|_| {
            sim.step().unwrap();
            (sim.to_vec(Var::Q), sim.to_vec(Var::A))
        })
        .collect()
}

const NEUTRAL: &str = r#"imperfections={"plant": {"mismatch": {"relative": 0}}, "disturbance":
    {"type": "sinusoid", "amplitude": [0, 0], "frequency": 1, "phase_step": 0.5},
    "noise": {"q": 0, "qd": 0}, "delay": 0, "packet_loss": 0}"#;

#[test]
fn neutral_imperfections_are_the_ideal_sweep() {
    let ideal = summary(paper(&["simulation.duration=15"]), 8);
    let neutral = summary(paper(&["simulation.duration=15", NEUTRAL]), 8);
    assert!(ideal == neutral, "neutral imperfections changed the sweep");
}

#[test]
fn a_limit_above_every_torque_changes_nothing() {
    let ideal = trajectory(paper(&[]), 2, 800);
    let limited = trajectory(paper(&["imperfections.torque_limit=[1e6, 1e6]"]), 2, 800);
    assert!(ideal == limited);
    let scenario = paper(&["imperfections.torque_limit=[1e6, 1e6]"]);
    let experiment = Experiment::new(scenario).unwrap();
    assert_eq!(experiment.run_one(1, 0).clip_fraction, Some(0.0));
}

/// The estimator's update depends on the a_j and the leader alone: a clip that changes the
/// motion leaves every a_i unchanged, bit for bit.
#[test]
fn the_estimator_does_not_see_the_clip() {
    let ideal = trajectory(paper(&[]), 4, 600);
    let clipped = trajectory(paper(&["imperfections.torque_limit=[40, 15]"]), 4, 600);
    let dq = ideal
        .iter()
        .zip(&clipped)
        .flat_map(|(x, y)| x.0.iter().zip(&y.0).map(|(p, q)| (p - q).abs()))
        .fold(0.0, f64::max);
    assert!(
        dq > 1e-3,
        "the clip should change the motion (max |Δq| = {dq})"
    );
    assert!(ideal.iter().zip(&clipped).all(|(x, y)| x.1 == y.1));
    let fraction = Experiment::new(paper(&["imperfections.torque_limit=[40, 15]"]))
        .unwrap()
        .run_one(1, 4)
        .clip_fraction
        .unwrap();
    assert!(fraction > 0.0 && fraction < 1.0, "{fraction}");
}

/// The core's simulation of the paper with imperfections, to read what agents measured.
fn core_simulation(
    config: Imperfections<f64, Planar2<f64>, 2>,
) -> Simulation<f64, Planar2<f64>, TeamLeader<2>, 2> {
    let s = paper(&[]);
    let mut sim = Simulation::new(
        vec![Planar2::uniform(); 6],
        s.leader_model::<2>(),
        s.topology(),
        s.formation_schedule::<2>(),
        s.control_law(),
        s.stepping(),
    );
    sim.set_imperfections(config);
    let x = s.initial_state(1, 0);
    sim.set_state(
        0,
        &mms_scenario::vectors::<2>(&x.q),
        &mms_scenario::vectors::<2>(&x.qd),
        &mms_scenario::vectors::<2>(&x.a),
    );
    sim
}

/// Measurement noise has mean 0 and the variance asked for (each within 5 standard errors
/// over 2 000 periods × 6 agents × 2 joints); different runs draw differently, the same run
/// the same.
#[test]
fn noise_has_its_variance_and_is_keyed_by_seed_and_run() {
    let (sq, sv) = (0.01, 0.05);
    let mut config = Imperfections::none();
    config.noise_q = sq;
    config.noise_qd = sv;
    let draws = |run: u64| {
        let mut sim = core_simulation(config.clone());
        sim.reseed(1, run);
        let (mut eq, mut ev) = (Vec::new(), Vec::new());
        for _ in 0..2000 {
            sim.control();
            let measured = sim.measured().unwrap().to_vec();
            for (m, (q, qd)) in measured.iter().zip(sim.q().iter().zip(sim.qd())) {
                eq.extend((m.q - q).iter().copied());
                ev.extend((m.qd - qd).iter().copied());
            }
            sim.advance().unwrap();
        }
        (eq, ev)
    };
    let (eq, ev) = draws(0);
    for (e, sigma) in [(&eq, sq), (&ev, sv)] {
        let n = e.len() as f64;
        let mean = e.iter().sum::<f64>() / n;
        let var = e.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
        assert!(mean.abs() < 5.0 * sigma / n.sqrt(), "mean {mean}");
        // The variance of a normal sample variance is 2σ⁴/(n − 1).
        let se = (2.0 / (n - 1.0)).sqrt() * sigma * sigma;
        assert!(
            (var - sigma * sigma).abs() < 5.0 * se,
            "variance {var} vs {}",
            sigma * sigma
        );
    }
    assert!(draws(0).0 == eq);
    assert!(draws(1).0 != eq);
}

/// Packet loss: the realised rate over a long run within 5 standard errors of p; keyed by
/// (seed, run); a lossy network moves differently from an ideal one.
#[test]
fn packet_loss_has_its_rate() {
    let p = 0.1;
    let mut config = Imperfections::none();
    config.packet_loss = p;
    let rate = |run: u64| {
        let mut sim = core_simulation(config.clone());
        sim.reseed(1, run);
        for _ in 0..3000 {
            sim.step().unwrap();
        }
        (sim.loss_rate().unwrap(), sim.q().to_vec())
    };
    let (r, q) = rate(0);
    // 3 directed pairs × 2 directions = 6 links, 2999 periods that can lose.
    let n = 6.0 * 2999.0;
    assert!((r - p).abs() < 5.0 * (p * (1.0 - p) / n).sqrt(), "rate {r}");
    assert!(rate(0) == (r, q.clone()));
    assert!(rate(3).1 != q);
    // Through the scenario format too: the sweep is deterministic in (seed, run).
    let lossy = || paper(&["simulation.duration=5", "imperfections.packet_loss=0.3"]);
    assert!(summary(lossy(), 4) == summary(lossy(), 4));
    assert!(summary(lossy(), 4) != summary(paper(&["simulation.duration=5"]), 4));
}

/// Mismatch draws each run's true arms from (seed, run): different runs, different arms.
#[test]
fn mismatch_is_drawn_per_run() {
    let s = || {
        paper(&[
            "simulation.duration=3",
            r#"imperfections.plant={"mismatch": {"relative": 0.2}}"#,
        ])
    };
    let a = trajectory(s(), 0, 100);
    assert!(trajectory(s(), 0, 100) == a);
    assert!(trajectory(s(), 1, 100) != trajectory(s(), 0, 100));
    assert!(trajectory(s(), 1, 100) != trajectory(paper(&["simulation.duration=3"]), 1, 100));
    // With r = 0.2 the tracking still converges close to the ideal (exact-model) result.
    let last = |t: &Vec<(Vec<f64>, Vec<f64>)>| t.last().unwrap().0.clone();
    let ideal = trajectory(paper(&["simulation.duration=3"]), 0, 100);
    let gap = last(&a)
        .iter()
        .zip(&last(&ideal))
        .map(|(p, q)| (p - q).abs())
        .fold(0.0, f64::max);
    assert!(gap > 0.0 && gap < 1.0, "{gap}");
}

/// Moving a delayed run to another period (Python's `set_state(k=…)`) fills the packet ring
/// with the new state: for the first periods the neighbours are heard where that state puts
/// them, not at the origin (which an unwritten slot would hold).
#[test]
fn a_delayed_run_restarted_later_hears_its_neighbours() {
    let mut config = Imperfections::none();
    config.delay = 5;
    let mut sim = core_simulation(config);
    let x = paper(&[]).initial_state(1, 0);
    let (q, qd, a) = (
        mms_scenario::vectors::<2>(&x.q),
        mms_scenario::vectors::<2>(&x.qd),
        mms_scenario::vectors::<2>(&x.a),
    );
    sim.set_state(500, &q, &qd, &a);
    sim.control();
    // With delay 0 at the same state the law computes the same commands: what is heard is
    // the state itself (the ring holds it in every slot).
    let delayed = sim.tau().to_vec();
    let mut ideal = core_simulation(Imperfections::none());
    ideal.set_state(500, &q, &qd, &a);
    ideal.control();
    assert!(delayed == ideal.tau());
}

/// Issue 23, item 8: the note on an unsettled sweep names what the broken assumption costs,
/// Corollary 1 only where A1 is broken (it cited Corollary 1 for a delayed network, where A1
/// holds).
#[test]
fn notes_cite_the_assumption_that_is_broken() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
    let notes = |file: &str| {
        let scenario = Scenario::from_path_with_overrides(
            &root.join(file),
            &["simulation.duration=2".to_owned()],
        )
        .unwrap();
        let s = summary(scenario, 2);
        let notes: Vec<String> = s["notes"]
            .as_array()
            .unwrap()
            .iter()
            .map(|n| n.as_str().unwrap().to_owned())
            .collect();
        notes
            .into_iter()
            .find(|n| n.contains("breaks the paper's assumptions"))
            .unwrap_or_else(|| panic!("{file}: no note on broken assumptions"))
    };
    let delay = notes("robust-delay.json");
    assert!(!delay.contains("Corollary 1"), "{delay}");
    assert!(
        delay.contains("with imperfections the errors end in a band"),
        "{delay}"
    );
    let unpinned = notes("corollary1-unpinned.json");
    assert!(
        unpinned.contains(
            "without A1 an agent the leader cannot reach does not track it (Corollary 1)"
        ),
        "{unpinned}"
    );
    assert!(!unpinned.contains("imperfections"), "{unpinned}");
}
