//! The statistics of settle times against brute force over the per-run data: the bootstrap
//! intervals of the median and the p95 over every run (a run that did not settle counting
//! as never) lie where the exact bootstrap distribution, every one of the n^n resamples
//! enumerated, puts its 2.5 % and 97.5 % points; and a sweep's summary carries the intervals
//! of its own runs.

use mms_experiment::bootstrap::{RESAMPLES, quantile_intervals};
use mms_experiment::{Experiment, SweepOptions, survival_quantiles};
use mms_scenario::Scenario;
use std::num::NonZeroUsize;
use std::sync::atomic::AtomicBool;

/// Every resample of `times` (+∞: not settled) with replacement, each of the n^n draws
/// once: the exact bootstrap distribution of the median and of the p95, sorted.
fn exact(times: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let n = times.len();
    let (mut medians, mut p95s) = (Vec::new(), Vec::new());
    let mut pick = vec![0usize; n];
    loop {
        let mut resample: Vec<f64> = pick.iter().map(|&i| times[i]).collect();
        resample.sort_by(f64::total_cmp);
        let settled: Vec<f64> = resample.iter().copied().filter(|t| t.is_finite()).collect();
        let (median, p95) = survival_quantiles(&settled, n);
        medians.push(median.unwrap_or(f64::INFINITY));
        p95s.push(p95.unwrap_or(f64::INFINITY));
        // The next draw, as an odometer.
        let Some(k) = (0..n).find(|&k| pick[k] + 1 < n) else {
            break;
        };
        pick[k] += 1;
        pick[..k].iter_mut().for_each(|p| *p = 0);
    }
    medians.sort_by(f64::total_cmp);
    p95s.sort_by(f64::total_cmp);
    (medians, p95s)
}

/// The p-quantile (nearest rank) of a sorted distribution.
fn point(sorted: &[f64], p: f64) -> f64 {
    sorted[((p * sorted.len() as f64).ceil() as usize).clamp(1, sorted.len()) - 1]
}

/// A Monte-Carlo end `got` (`None`: +∞) lies between the exact distribution's points at
/// p ∓ 2 % (1000 resamples put a 2.5 % point within about 1 % of the truth).
fn within(got: Option<f64>, exact: &[f64], p: f64, what: &str) {
    let got = got.unwrap_or(f64::INFINITY);
    let (low, high) = (
        point(exact, (p - 0.02).max(0.0)),
        point(exact, (p + 0.02).min(1.0)),
    );
    assert!(
        low <= got && got <= high,
        "{what}: {got} outside [{low}, {high}]"
    );
}

#[test]
fn bootstrap_intervals_match_the_exact_bootstrap_distribution() {
    assert_eq!(RESAMPLES, 1000);
    let inf = f64::INFINITY;
    for (k, times) in [
        vec![3.1, 9.0, 4.2, 7.7, 5.5, 6.0, 8.3],
        vec![2.0, inf, 4.5, 3.25, inf, 9.5, 1.0],
        vec![1.5, 2.5, 3.5, inf, 5.5, 6.5],
    ]
    .into_iter()
    .enumerate()
    {
        let mut settled: Vec<f64> = times.iter().copied().filter(|t| t.is_finite()).collect();
        settled.sort_by(f64::total_cmp);
        let (median_ci, p95_ci) = quantile_intervals(&settled, times.len(), [7, k as u64, 0]);
        let (medians, p95s) = exact(&times);
        within(median_ci[0], &medians, 0.025, "median low");
        within(median_ci[1], &medians, 0.975, "median high");
        within(p95_ci[0], &p95s, 0.025, "p95 low");
        within(p95_ci[1], &p95s, 0.975, "p95 high");
        // The interval holds the sample's own statistic.
        let (median, _) = survival_quantiles(&settled, times.len());
        let median = median.unwrap_or(inf);
        assert!(median_ci[0].unwrap_or(inf) <= median && median <= median_ci[1].unwrap_or(inf));
    }
}

/// A sweep's summary has the intervals of its runs' settle times, keyed by its seed, the
/// dwell interval and the metric; a sweep in another thread count has the same.
#[test]
fn a_sweeps_summary_carries_the_intervals_of_its_runs() {
    let scenario = Scenario::from_json_with_overrides(
        mms_scenario::PAPER_JSON,
        &[
            "simulation.discretization=\"implicit-local\"".to_owned(),
            "simulation.duration=16".to_owned(),
        ],
    )
    .unwrap();
    let experiment = Experiment::new(scenario).unwrap();
    let sweep = |threads| {
        experiment
            .sweep(
                SweepOptions {
                    runs: Some(30),
                    seed: Some(5),
                    threads: NonZeroUsize::new(threads),
                    lanes: None,
                },
                &|| {},
                &AtomicBool::new(false),
            )
            .unwrap()
    };
    let summary = sweep(2);
    assert_eq!(summary.intervals, sweep(1).intervals);
    for (s, iv) in summary.intervals.iter().enumerate() {
        for m in mms_core::Metric::ALL {
            let mut times: Vec<f64> = summary
                .per_run
                .iter()
                .filter_map(|r| r.settle.get(m)[s])
                .collect();
            times.sort_by(f64::total_cmp);
            let want = quantile_intervals(&times, 30, [5, s as u64, m as u64]);
            let ms = iv.metrics.get(m);
            assert_eq!(
                (ms.median_ci, ms.p95_ci),
                want,
                "interval {s}, {}",
                m.name()
            );
        }
    }
    let f = summary.intervals[0].metrics.formation.clone();
    let [low, high] = f.median_ci;
    assert!(low.unwrap() <= f.median.unwrap() && f.median.unwrap() <= high.unwrap());
}
