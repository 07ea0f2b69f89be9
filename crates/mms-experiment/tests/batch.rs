//! A batch's run r is, bit for bit, the run `start_run(seed, r)` stepped alone: the same
//! states and errors after periods under the law and after periods with the caller's
//! torques, for an ideal team (lane packs of 8, 4 and 1), an imperfect one (one run each)
//! and a serial-arm team, on one thread or two. A diverged run is reported once, by run.

use mms_experiment::{AnyBatch, AnySimulation, ERRORS_PER_RUN, Experiment, Lanes, Var};
use mms_scenario::Scenario;
use std::path::Path;

fn experiment(file: &str) -> Experiment {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios")
        .join(file);
    Experiment::new(Scenario::from_path(&path).unwrap()).unwrap()
}

const SEED: u64 = 11;

/// The torque a test drives agent i of run r with, joint j.
fn torque(run: u64, i: usize, j: usize) -> f64 {
    0.25 * (run as f64 + 1.0) - 0.1 * i as f64 + 0.05 * j as f64
}

fn bits(values: &[f64]) -> Vec<u64> {
    values.iter().map(|x| x.to_bits()).collect()
}

/// Everything a run shows: q, q̇, a, τ and the errors, as bits.
type Seen = Vec<Vec<u64>>;

/// Drives a batch: 5 periods under the law, one with the test's torques, 7 under the law;
/// what every run shows after each part.
fn drive_batch(batch: &mut dyn AnyBatch) -> Vec<Seen> {
    let r = (batch.runs().end - batch.runs().start) as usize;
    let (n, m) = (batch.agents(), batch.joints());
    let mut errors = vec![0.0; r * ERRORS_PER_RUN];
    let mut seen = Vec::new();
    let look = |batch: &dyn AnyBatch, errors: &[f64]| {
        let mut state = vec![0.0; r * n * m];
        let mut per_run: Vec<Seen> = vec![Vec::new(); r];
        for var in [Var::Q, Var::Qd, Var::A, Var::Tau] {
            batch.read(var, &mut state);
            for (run, chunk) in state.chunks_exact(n * m).enumerate() {
                per_run[run].push(bits(chunk));
            }
        }
        let mut fresh = vec![0.0; r * ERRORS_PER_RUN];
        batch.errors(&mut fresh);
        assert_eq!(bits(&fresh), bits(errors), "errors() = the step's errors");
        for (run, chunk) in errors.chunks_exact(ERRORS_PER_RUN).enumerate() {
            per_run[run].push(bits(chunk));
        }
        per_run
    };
    batch.step(5, &mut errors).unwrap();
    seen.push(look(batch, &errors));
    batch.control();
    let runs = batch.runs();
    let tau: Vec<f64> = runs
        .flat_map(|run| (0..n).flat_map(move |i| (0..m).map(move |j| torque(run, i, j))))
        .collect();
    batch.write(Var::Tau, &tau);
    batch.advance(&mut errors).unwrap();
    seen.push(look(batch, &errors));
    batch.step(7, &mut errors).unwrap();
    seen.push(look(batch, &errors));
    // Transpose: per run, per part.
    (0..r)
        .map(|run| seen.iter().flat_map(|part| part[run].clone()).collect())
        .collect()
}

/// The same drive of one run alone.
fn drive_alone(sim: &mut dyn AnySimulation, run: u64) -> Seen {
    let (n, m) = (sim.agents(), sim.joints());
    let mut seen = Vec::new();
    let mut look = |sim: &dyn AnySimulation, e: mms_core::Errors<f64>| {
        for var in [Var::Q, Var::Qd, Var::A, Var::Tau] {
            seen.push(bits(&sim.to_vec(var)));
        }
        seen.push(bits(&e.values()));
    };
    let mut last = None;
    for _ in 0..5 {
        last = Some(sim.step().unwrap());
    }
    look(sim, last.unwrap());
    sim.control();
    for i in 0..n {
        let row: Vec<f64> = (0..m).map(|j| torque(run, i, j)).collect();
        sim.write_row(Var::Tau, i, &row);
    }
    let e = sim.advance().unwrap();
    look(sim, e);
    for _ in 0..7 {
        last = Some(sim.step().unwrap());
    }
    look(sim, last.unwrap());
    seen
}

/// Runs 3..14 (in packs of 8 where the scenario is ideal: one of 8 and one of 4; of 4: three
/// of 4, the last partly used), run 5 alone (a pack of 1) and runs 0..6 (a pack of 8 partly
/// used, or 4 + 2) agree with the runs alone, in packs of this machine's default width and
/// of every width, on one thread and on two.
fn batch_is_the_runs_alone(e: &Experiment) {
    let widths = [
        None,
        Some(Lanes::One),
        Some(Lanes::Four),
        Some(Lanes::Eight),
    ];
    for runs in [3..14, 5..6, 0..6] {
        let alone: Vec<_> = runs
            .clone()
            .map(|run| drive_alone(e.start_run(SEED, run).as_mut(), run))
            .collect();
        for lanes in widths {
            for threads in [1, 2] {
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()
                    .unwrap();
                let got = pool.install(|| {
                    let mut batch = match lanes {
                        None => e.start_batch(SEED, runs.clone()),
                        Some(lanes) => e.start_batch_in(SEED, runs.clone(), lanes),
                    };
                    assert_eq!(batch.runs(), runs);
                    drive_batch(batch.as_mut())
                });
                for ((run, seen), alone) in runs.clone().zip(&got).zip(&alone) {
                    assert!(
                        seen == alone,
                        "{}: run {run} of batch {runs:?} ({lanes:?}, {threads} threads) differs \
                         from the run alone",
                        e.scenario().name
                    );
                }
            }
        }
    }
}

#[test]
fn paper_batch_is_its_runs() {
    batch_is_the_runs_alone(&experiment("paper.json"));
}

#[test]
fn imperfect_batch_is_its_runs() {
    let e = experiment("robust-all.json");
    assert!(e.scenario().imperfections.is_some());
    batch_is_the_runs_alone(&e);
}

#[test]
fn serial_arm_batch_is_its_runs() {
    batch_is_the_runs_alone(&experiment("ur5-team.json"));
}

#[test]
fn a_diverged_run_is_reported_once_and_the_others_go_on() {
    for file in ["paper.json", "robust-noise.json"] {
        let e = experiment(file);
        let runs = 2..12;
        let mut batch = e.start_batch(SEED, runs.clone());
        let (n, m) = (batch.agents(), batch.joints());
        let per_run = n * m;
        let mut errors = vec![0.0; 10 * ERRORS_PER_RUN];
        batch.step(3, &mut errors).unwrap();
        batch.control();
        let mut tau = vec![0.0; 10 * per_run];
        batch.read(Var::Tau, &mut tau);
        // Run 9 (index 7) and run 10 (index 8) driven with infinite torques.
        for x in &mut tau[7 * per_run..9 * per_run] {
            *x = f64::INFINITY;
        }
        batch.write(Var::Tau, &tau);
        let err = batch.advance(&mut errors).unwrap_err();
        assert_eq!(err.run, 9, "{file}");
        assert_eq!(err.diverged.time, batch.time());
        let mut diverged = vec![false; 10];
        batch.diverged(&mut diverged);
        let expected: Vec<bool> = (0..10).map(|i| i == 7 || i == 8).collect();
        assert_eq!(diverged, expected, "{file}");
        // Not reported again; the other runs are still the runs alone.
        batch.step(4, &mut errors).unwrap();
        let mut q = vec![0.0; 10 * per_run];
        batch.read(Var::Q, &mut q);
        let mut sim = e.start_run(SEED, 4);
        for _ in 0..8 {
            sim.step().unwrap();
        }
        assert_eq!(
            bits(&q[2 * per_run..3 * per_run]),
            bits(&sim.to_vec(Var::Q))
        );
        // A finite state written in makes the run healthy again.
        let fresh = e.start_batch(SEED, runs.clone());
        for var in [Var::Q, Var::Qd, Var::A] {
            let mut v = vec![0.0; 10 * per_run];
            fresh.read(var, &mut v);
            batch.write(var, &v);
        }
        batch.diverged(&mut diverged);
        assert!(diverged.iter().all(|d| !d), "{file}");
    }
}
