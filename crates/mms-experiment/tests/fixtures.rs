//! The sweeps of the paper, its chattering-free variant and the switching scenario are
//! pinned: every value of the summaries saved in `tests/fixtures/` by the first release (100
//! runs of each scenario's own seed; all but `timing`, and the notes, whose remedy each
//! front end words its own way: the CLI's test checks them) must be in today's summary,
//! unchanged bit for bit. Keys the fixture does not have (added since, such as the ultimate
//! bounds) are allowed; every key it has is compared recursively, arrays element by element
//! and of the same length. A change to the stepping, the law, the streams or the statistics
//! shows here. (The first release's median and p95 were those of the runs that settled: the
//! fixtures hold them as `median_settled` and `p95_settled`, the names they have now, and
//! the `median` and `p95` over every run are checked against the runs' own settle times.)

use mms_experiment::{Experiment, SweepOptions};
use mms_scenario::Scenario;
use std::num::NonZeroUsize;
use std::path::Path;
use std::sync::atomic::AtomicBool;

fn check(name: &str) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let scenario = Scenario::from_path(&root.join(format!("scenarios/{name}.json"))).unwrap();
    let fixture = root.join(format!("tests/fixtures/sweep-{name}-100.json"));
    let mut want: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&fixture).unwrap()).unwrap();
    want.as_object_mut().unwrap().remove("notes");
    let options = SweepOptions {
        runs: Some(100),
        threads: NonZeroUsize::new(2),
        ..SweepOptions::default()
    };
    let got = Experiment::new(scenario)
        .unwrap()
        .sweep(options, &|| {}, &AtomicBool::new(false))
        .unwrap()
        .to_json_without_timing();
    let mut got = got;
    got.as_object_mut().unwrap().remove("notes");
    // serde_json's float_roundtrip makes every f64 compare exactly.
    if let Some(difference) = mms_experiment::first_difference(&got, &want, "") {
        panic!(
            "{name}: the sweep summary differs from {} at {difference}",
            fixture.display()
        );
    }
    every_runs_quantiles(&got);
}

/// The median and p95 over every run, brute force: each run's settle time from `per_run`,
/// +∞ where it did not settle, all of them sorted; the median the middle one (the mean of
/// the middle two), the p95 the ⌈0.95·N⌉-th; `null` where that is +∞.
fn every_runs_quantiles(summary: &serde_json::Value) {
    let runs = summary["per_run"].as_array().unwrap();
    let n = runs.len();
    for (s, iv) in summary["intervals"].as_array().unwrap().iter().enumerate() {
        for (metric, stats) in iv["metrics"].as_object().unwrap() {
            let mut times: Vec<f64> = runs
                .iter()
                .map(|r| r["settle"][metric][s].as_f64().unwrap_or(f64::INFINITY))
                .collect();
            times.sort_by(f64::total_cmp);
            let median = if n % 2 == 1 {
                times[n / 2]
            } else {
                (times[n / 2 - 1] + times[n / 2]) / 2.0
            };
            let p95 = times[(95 * n).div_ceil(100) - 1];
            let json = |x: f64| {
                if x.is_finite() {
                    serde_json::json!(x)
                } else {
                    serde_json::Value::Null
                }
            };
            assert_eq!(stats["median"], json(median), "interval {s}, {metric}");
            assert_eq!(stats["p95"], json(p95), "interval {s}, {metric}");
        }
    }
}

/// The comparison itself: extra keys pass, a missing or changed value anywhere fails.
#[test]
fn extra_keys_pass_and_changed_values_fail() {
    let want = serde_json::json!({"a": [1.0, {"b": null}], "c": "x"});
    let got = serde_json::json!({"a": [1.0, {"b": null, "new": 2}], "c": "x", "d": 3});
    assert_eq!(mms_experiment::first_difference(&got, &want, ""), None);
    let changed = serde_json::json!({"a": [1.0, {"b": 0.5}], "c": "x"});
    assert_eq!(
        mms_experiment::first_difference(&changed, &want, "").as_deref(),
        Some(".a[1].b: 0.5 instead of null")
    );
    let missing = serde_json::json!({"a": [1.0, {"b": null}]});
    assert_eq!(
        mms_experiment::first_difference(&missing, &want, "").as_deref(),
        Some(".c: missing")
    );
    let shorter = serde_json::json!({"a": [1.0], "c": "x"});
    assert!(mms_experiment::first_difference(&shorter, &want, "").is_some());
}

#[test]
fn paper_sweep_is_unchanged() {
    check("paper");
}

#[test]
fn paper_implicit_sweep_is_unchanged() {
    check("paper-implicit");
}

#[test]
fn switching_sweep_is_unchanged() {
    check("switching");
}
