//! A team of 10⁴ agents from generators (docs/scenario.md#generators): it validates with its
//! facts from the sparse set-up and sweeps a short horizon within the test suite's time.

use mms_experiment::{Experiment, SweepOptions};
use mms_scenario::Scenario;
use std::num::NonZeroUsize;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

#[test]
fn a_ring_of_ten_thousand_validates_and_sweeps_a_short_horizon() {
    let text = include_str!("../../../scenarios/ring-10000.json");
    let start = Instant::now();
    let scenario = Scenario::from_json_with_overrides(
        text,
        &[
            "simulation.duration=0.05".to_owned(),
            "sweep.runs=2".to_owned(),
        ],
    )
    .expect("ring-10000 loads");
    let facts = scenario.facts();
    let loaded = start.elapsed();
    let g = &facts.graph_intervals[0];
    assert_eq!(
        (facts.n, g.edges, g.degree_min, g.degree_max),
        (10_000, 10_000, 2, 2)
    );
    assert_eq!(g.pinned, 100);
    assert!(g.unreachable.is_empty());
    // 99 unpinned agents between pins: λmin is small but positive, λmax ≤ 1 + 2·2.
    assert!(
        g.lambda_min > 0.0 && g.lambda_min < 0.01,
        "{}",
        g.lambda_min
    );
    assert!(g.lambda_max_is_bound && g.lambda_max == 5.0);
    assert!(facts.warnings.is_empty(), "{:?}", facts.warnings);

    let start = Instant::now();
    let opts = SweepOptions {
        runs: None,
        seed: None,
        threads: NonZeroUsize::new(2),
        lanes: None,
    };
    let summary = Experiment::new(scenario)
        .unwrap()
        .sweep(opts, &|| {}, &AtomicBool::new(false))
        .expect("sweep");
    let swept = start.elapsed();
    let v = serde_json::to_value(&summary).expect("summary serialises");
    assert_eq!(v["runs"], 2);
    assert_eq!(v["per_run"].as_array().map(Vec::len), Some(2));
    assert!(
        loaded.as_secs_f64() < 20.0 && swept.as_secs_f64() < 30.0,
        "load and facts {loaded:?}, sweep {swept:?}"
    );
}

fn ring_1000(overrides: &[&str], runs: u64) -> mms_experiment::Summary {
    let text = include_str!("../../../scenarios/ring-1000.json");
    let overrides: Vec<String> = overrides.iter().map(|s| (*s).to_owned()).collect();
    let scenario = Scenario::from_json_with_overrides(text, &overrides).expect("ring-1000 loads");
    let opts = SweepOptions {
        runs: Some(runs),
        seed: Some(1),
        threads: NonZeroUsize::new(2),
        lanes: None,
    };
    Experiment::new(scenario)
        .unwrap()
        .sweep(opts, &|| {}, &AtomicBool::new(false))
        .expect("sweep")
}

/// Issue 23, item 7: the shipped ring settles in every metric within its horizon.
#[test]
fn the_shipped_ring_of_a_thousand_settles_every_metric() {
    let summary = ring_1000(&[], 2);
    let v = summary.to_json_without_timing();
    for (metric, m) in v["intervals"][0]["metrics"].as_object().unwrap() {
        assert_eq!(m["settled"], 2, "{metric}: {m}");
    }
    assert!(summary.notes.is_empty(), "{:?}", summary.notes);
}

/// Issue 23, item 7: where T_f lies beyond the horizon, the note says that this is why, and
/// does not offer a smaller dt.
#[test]
fn an_unsettled_ring_whose_bound_lies_past_the_horizon_says_so() {
    let summary = ring_1000(&["graph.pinning.every=50", "simulation.duration=2"], 2);
    let notes: Vec<String> = summary.notes.iter().map(ToString::to_string).collect();
    assert_eq!(notes.len(), 1, "{notes:?}");
    let note = &notes[0];
    for needle in [
        "estimator",
        "in 2 of 2 runs the estimator did not settle in the first dwell interval",
        "lies beyond its end (2 s)",
        "λmin(L + diag P) = 0.003386",
        "graph.pinning",
    ] {
        assert!(note.contains(needle), "lacks {needle}: {note}");
    }
    assert!(!note.contains("smaller simulation.dt"), "{note}");
}
