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
