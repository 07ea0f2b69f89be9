//! Sweeps: independent of the thread count, streaming settle times equal to a brute-force
//! computation over the stored trajectory, the estimator bound held with implicit-local.

use mms_core::Metric;
use mms_scenario::Scenario;
use mms_sweep::{SweepOptions, run_one, simulate_run, sweep};
use std::num::NonZeroUsize;
use std::sync::atomic::AtomicBool;

fn short_paper(discretization: &str, duration: f64) -> Scenario {
    let text = include_str!("../../../scenarios/paper.json");
    Scenario::from_json_with_overrides(
        text,
        &[
            format!("simulation.discretization={discretization}"),
            format!("simulation.duration={duration}"),
        ],
    )
    .expect("paper.json with overrides")
}

fn run_sweep(sc: &Scenario, runs: u64, threads: usize) -> mms_sweep::Summary {
    let opts = SweepOptions {
        runs: Some(runs),
        seed: Some(7),
        threads: NonZeroUsize::new(threads),
    };
    sweep(sc, opts, &|| {}, &AtomicBool::new(false)).expect("sweep")
}

#[test]
fn thread_count_does_not_change_results() {
    let sc = short_paper("explicit", 3.0);
    let one = run_sweep(&sc, 6, 1).to_json_without_timing();
    let two = run_sweep(&sc, 6, 2).to_json_without_timing();
    assert_eq!(
        serde_json::to_string(&one).unwrap(),
        serde_json::to_string(&two).unwrap()
    );
}

#[test]
fn summary_has_the_documented_keys() {
    let sc = short_paper("implicit-local", 2.0);
    let v = serde_json::to_value(run_sweep(&sc, 3, 2)).unwrap();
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
    let iv = &v["intervals"][0];
    for m in Metric::ALL {
        for k in ["tol", "settled", "min", "median", "p95", "max"] {
            assert!(
                iv["metrics"][m.name()].get(k).is_some(),
                "missing {}.{k}",
                m.name()
            );
        }
    }
    assert_eq!(v["per_run"].as_array().unwrap().len(), 3);
    assert_eq!(v["per_run"][2]["run"], 2);
}

/// The streaming settle times equal the definition of SPEC §7 applied to the stored
/// trajectory (scan each interval backwards for its last violation).
#[test]
fn streaming_settle_matches_stored_trajectory() {
    let sc = short_paper("implicit-local", 20.0);
    let tol = sc.tolerances();
    let mut sim = sc.build();
    let init = sc.initial_state(3, 1);
    sim.set_state(0, &init.q, &init.qd, &init.a);
    let mut samples: Vec<(usize, f64, [f64; 5])> = Vec::new();
    let (settle, diverged) = simulate_run(&sc, &mut sim, |s, e| {
        samples.push((s.network().dwell_interval(s.period()), s.time(), e.values()));
    });
    assert!(diverged.is_none());
    let intervals = sc.dwell_intervals();
    for (s, iv) in intervals.iter().enumerate() {
        let inside: Vec<_> = samples.iter().filter(|x| x.0 == s).collect();
        for m in 0..5 {
            let expected = if inside.last().unwrap().2[m] > tol[m] {
                None
            } else {
                let first_ok = inside
                    .iter()
                    .rposition(|x| x.2[m] > tol[m])
                    .map_or(0, |i| i + 1);
                Some(inside[first_ok].1 - iv.start)
            };
            assert_eq!(settle[s][m], expected, "interval {s} metric {m}");
        }
    }
    // Implicit-local at 10 ms settles everything in both intervals of the first 20 s.
    assert!(
        settle.iter().all(|s| s.iter().all(Option::is_some)),
        "{settle:?}"
    );
}

#[test]
fn estimator_settles_within_its_bound() {
    let sc = short_paper("implicit-local", 15.0);
    let template = sc.build();
    for run in 0..5 {
        let out = run_one(&sc, &template, 11, run);
        let ratio = out.bound_ratio().expect("bound and settle time exist");
        assert!(ratio > 0.0 && ratio <= 1.0, "run {run}: ratio {ratio}");
    }
}

#[test]
fn cancelled_sweep_reports_cancellation() {
    let sc = short_paper("explicit", 1.0);
    let opts = SweepOptions {
        runs: Some(4),
        seed: None,
        threads: NonZeroUsize::new(1),
    };
    let err = sweep(&sc, opts, &|| {}, &AtomicBool::new(true)).unwrap_err();
    assert!(matches!(err, mms_sweep::SweepError::Cancelled));
}

/// A run gives up between its periods once cancel is set, not only between runs.
#[test]
fn cancel_stops_a_run_in_flight() {
    let sc = short_paper("explicit", 50.0);
    let template = sc.build();
    let cancel = AtomicBool::new(false);
    let mut sim = template.clone();
    let mut steps = 0u64;
    let out = mms_sweep::simulate_run_cancellable(
        &sc,
        &mut sim,
        |_, _| {
            steps += 1;
            if steps == 1500 {
                cancel.store(true, core::sync::atomic::Ordering::Relaxed);
            }
        },
        &cancel,
    );
    assert!(out.is_none());
    assert_eq!(sim.period(), 2048, "stops at the next check after the flag");
    assert!(mms_sweep::run_one_cancellable(&sc, &template, 1, 0, &AtomicBool::new(true)).is_none());
}

/// Unsettled metrics of a scenario that breaks A1 are explained by A1, the explicit scheme's
/// chattering by its remedy; a paper sweep with implicit-local needs no explanation.
#[test]
fn notes_name_the_cause() {
    let text = include_str!("../../../scenarios/corollary1-unpinned.json");
    let sc = Scenario::from_json_with_overrides(text, &["simulation.duration=5".into()]).unwrap();
    let notes = run_sweep(&sc, 2, 2).notes;
    assert!(
        notes.iter().any(|n| n.contains("A1: agents [1]")),
        "{notes:?}"
    );
    assert!(
        notes.iter().any(|n| n.contains("implicit-local")),
        "{notes:?}"
    );
    let clean = run_sweep(&short_paper("implicit-local", 15.0), 2, 2).notes;
    assert!(clean.is_empty(), "{clean:?}");
}
