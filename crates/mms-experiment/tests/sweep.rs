//! Sweeps: independent of the thread count, streaming settle times and ultimate bounds equal
//! to a brute-force computation over the stored trajectory, the estimator bound held with
//! implicit-local, the set-up built once per sweep whatever n.

use mms_core::Metric;
use mms_experiment::{Experiment, SweepOptions, drive};
use mms_scenario::Scenario;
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

fn run_sweep(sc: &Scenario, runs: u64, threads: usize) -> mms_experiment::Summary {
    let opts = SweepOptions {
        runs: Some(runs),
        seed: Some(7),
        threads: NonZeroUsize::new(threads),
        lanes: None,
    };
    Experiment::new(sc.clone())
        .unwrap()
        .sweep(opts, &|| {}, &AtomicBool::new(false))
        .expect("sweep")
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

/// The streaming settle times equal their definition (docs/model.md#errors-and-settle-times)
/// applied to the stored trajectory (scan each interval backwards for its last violation).
#[test]
fn streaming_settle_matches_stored_trajectory() {
    let sc = short_paper("implicit-local", 20.0);
    assert_eq!(sc.simulation.dt, 0.01);
    let tol = sc.tolerances();
    let experiment = Experiment::new(sc.clone()).unwrap();
    let mut sim = experiment.start_run(3, 1);
    let mut samples: Vec<(usize, f64, [f64; 5])> = Vec::new();
    let out = drive(
        sim.as_mut(),
        experiment.setup(),
        |s, e| samples.push((s.dwell_interval(), s.time(), e.values())),
        &AtomicBool::new(false),
    )
    .unwrap();
    let (settle, diverged) = (out.settle, out.diverged);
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
                // t_k − t_s as the decimal it is (docs/model.md, "settle times as
                // decimals"): h = 0.01 and t_s on the grid, so (k − k_s)·10⁻².
                let k = (inside[first_ok].1 / 0.01).round() as i64;
                let ks = (iv.start / 0.01).round() as i64;
                Some(format!("{}e-2", k - ks).parse::<f64>().unwrap())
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

/// One run's recorded instants: (dwell interval, period k, errors at t_k).
type Samples = Vec<(usize, u64, [f64; 5])>;

fn drive_stored(
    sc: &Scenario,
    seed: u64,
    run: u64,
) -> (mms_experiment::RunSettle, Samples, mms_experiment::Setup) {
    let experiment = Experiment::new(sc.clone()).unwrap();
    let mut sim = experiment.start_run(seed, run);
    let mut samples = Vec::new();
    let out = drive(
        sim.as_mut(),
        experiment.setup(),
        |s, e| samples.push((s.dwell_interval(), s.period(), e.values())),
        &AtomicBool::new(false),
    )
    .unwrap();
    (out, samples, experiment.setup().clone())
}

/// Max and RMS of each metric over `window` (all recorded errors of it, in time order).
fn brute_force(window: &[&(usize, u64, [f64; 5])], m: usize) -> (f64, f64) {
    let max = window
        .iter()
        .map(|x| x.2[m])
        .fold(f64::NEG_INFINITY, f64::max);
    let sum_sq: f64 = window.iter().map(|x| x.2[m] * x.2[m]).sum();
    (max, (sum_sq / window.len() as f64).sqrt())
}

/// Checks the streaming bounds of one run against the brute force over the instants of
/// each interval with k ≥ `first(s)` (periods, counted in integers: no floating-point
/// window test), and that the window holds `count(s)` instants.
fn check_ultimate(
    out: &mms_experiment::RunSettle,
    samples: &Samples,
    first: impl Fn(usize) -> u64,
    count: impl Fn(usize) -> usize,
) {
    assert!(out.diverged.is_none());
    assert_eq!(out.ultimate.len(), out.settle.len());
    for (s, bounds) in out.ultimate.iter().enumerate() {
        let window: Vec<_> = samples
            .iter()
            .filter(|x| x.0 == s && x.1 >= first(s))
            .collect();
        assert_eq!(window.len(), count(s), "interval {s}");
        for (m, bound) in bounds.iter().enumerate() {
            let b = bound.expect("a finite run has a bound everywhere");
            let (max, rms) = brute_force(&window, m);
            assert_eq!(b.max, max, "interval {s} metric {m}");
            assert!(
                (b.rms - rms).abs() <= 1e-15 * rms,
                "interval {s} metric {m}: {} vs {rms}",
                b.rms
            );
            assert!(b.rms <= b.max && b.rms > 0.0);
        }
    }
}

/// The streaming ultimate bounds (docs/model.md#errors-and-settle-times) equal the max and
/// RMS of all recorded errors of each interval's last second: at the switch t = 1500 × 0.01
/// = 15 the window of [0, 15) is the 100 instants k = 1400..1499 (t = 14.00 … 14.99), the
/// last interval [15, 20) holds the horizon's instant too: k = 1900..2000, 101 instants.
#[test]
fn streaming_ultimate_matches_stored_trajectory() {
    for discretization in ["implicit-local", "explicit"] {
        let sc = short_paper(discretization, 20.0);
        assert_eq!(sc.settle_window(), 1.0);
        let (out, samples, setup) = drive_stored(&sc, 3, 1);
        assert_eq!(setup.window, 1.0);
        assert_eq!(out.ultimate.len(), 2);
        check_ultimate(&out, &samples, |s| [1400, 1900][s], |s| [100, 101][s]);
    }
}

/// A window longer than an interval takes all of the interval's instants (k = 1..1499 and
/// 1500..2000), one as long as the first interval too; a window of a few periods takes
/// those few.
#[test]
fn window_longer_than_an_interval_takes_it_whole() {
    for (window, first, count) in [
        ("100", [1, 1500], [1499, 501]),
        ("15", [1, 1500], [1499, 501]),
        ("0.03", [1497, 1997], [3, 4]),
    ] {
        let sc = Scenario::from_json_with_overrides(
            include_str!("../../../scenarios/paper.json"),
            &[
                "simulation.discretization=explicit".into(),
                "simulation.duration=20".into(),
                format!("settle.window={window}"),
            ],
        )
        .unwrap();
        let (out, samples, _) = drive_stored(&sc, 5, 0);
        check_ultimate(&out, &samples, |s| first[s], |s| count[s]);
    }
}

/// The sweep's summary carries the bounds of every run and their statistics: the explicit
/// scheme's chattering leaves a velocity residual far above implicit-local's; a diverged
/// run has none.
#[test]
fn summary_has_ultimate_bounds() {
    let explicit = serde_json::to_value(run_sweep(&short_paper("explicit", 20.0), 4, 2)).unwrap();
    let implicit =
        serde_json::to_value(run_sweep(&short_paper("implicit-local", 20.0), 4, 2)).unwrap();
    for v in [&explicit, &implicit] {
        for iv in v["intervals"].as_array().unwrap() {
            for m in Metric::ALL {
                let u = &iv["metrics"][m.name()]["ultimate"];
                assert_eq!(u["window"], 1.0);
                assert_eq!(u["runs"], 4);
                for q in ["max", "rms"] {
                    let (med, p95, max) = (
                        u[q]["median"].as_f64().unwrap(),
                        u[q]["p95"].as_f64().unwrap(),
                        u[q]["max"].as_f64().unwrap(),
                    );
                    assert!(0.0 < med && med <= p95 && p95 <= max, "{u}");
                }
            }
        }
        for row in v["per_run"].as_array().unwrap() {
            for q in ["max", "rms"] {
                for m in Metric::ALL {
                    assert_eq!(row["ultimate"][q][m.name()].as_array().unwrap().len(), 2);
                }
            }
        }
    }
    // Run 2's velocity bound in interval 1, as the per-run row and as the streaming run.
    let direct = Experiment::new(short_paper("explicit", 20.0))
        .unwrap()
        .run_one(7, 2);
    let bound = direct.ultimate[1][Metric::Velocity as usize].unwrap();
    assert_eq!(
        explicit["per_run"][2]["ultimate"]["max"]["velocity"][1],
        bound.max
    );
    assert_eq!(
        explicit["per_run"][2]["ultimate"]["rms"]["velocity"][1],
        bound.rms
    );
    // Velocity residual of order 1 (docs/model.md#discretisations) against implicit-local's.
    for s in 0..2 {
        let p95 = |v: &serde_json::Value| {
            v["intervals"][s]["metrics"]["velocity"]["ultimate"]["max"]["p95"]
                .as_f64()
                .unwrap()
        };
        let (e, i) = (p95(&explicit), p95(&implicit));
        assert!(e > 0.5 && e > 10.0 * i, "interval {s}: {e} vs {i}");
    }
}

/// A diverged run has no ultimate bound (`None` everywhere, `null` in its row) and the
/// statistics leave it out.
#[test]
fn diverged_runs_have_no_ultimate_bound() {
    let sc = Scenario::from_json_with_overrides(
        include_str!("../../../scenarios/paper.json"),
        &[
            "simulation.duration=3".into(),
            "controller.beta=1e300".into(),
        ],
    )
    .unwrap();
    let experiment = Experiment::new(sc).unwrap();
    let out = experiment.run_one(1, 0);
    assert!(out.diverged.is_some(), "beta = 1e300 diverges");
    assert!(out.ultimate.iter().all(|u| u.iter().all(Option::is_none)));
    let v = serde_json::to_value(run_sweep(experiment.scenario(), 2, 1)).unwrap();
    let u = &v["intervals"][0]["metrics"]["tracking"]["ultimate"];
    assert_eq!(u["runs"], 0);
    assert!(u["max"]["median"].is_null() && u["rms"]["p95"].is_null());
    assert!(v["per_run"][0]["ultimate"]["max"]["formation"][0].is_null());
}

#[test]
fn estimator_settles_within_its_bound() {
    let experiment = Experiment::new(short_paper("implicit-local", 15.0)).unwrap();
    for run in 0..5 {
        let out = experiment.run_one(11, run);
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
        lanes: None,
    };
    let err = Experiment::new(sc)
        .unwrap()
        .sweep(opts, &|| {}, &AtomicBool::new(true))
        .unwrap_err();
    assert!(matches!(err, mms_experiment::SweepError::Cancelled));
}

/// A run gives up between its periods once cancel is set, not only between runs.
#[test]
fn cancel_stops_a_run_in_flight() {
    let experiment = Experiment::new(short_paper("explicit", 50.0)).unwrap();
    let cancel = AtomicBool::new(false);
    let mut sim = experiment.start_run(1, 0);
    let mut steps = 0u64;
    let out = drive(
        sim.as_mut(),
        experiment.setup(),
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
    assert!(
        experiment
            .run_one_cancellable(1, 0, &AtomicBool::new(true))
            .is_none()
    );
}

/// Unsettled metrics of a scenario that breaks A1 are explained by A1, the explicit scheme's
/// chattering by its remedy; a paper sweep with implicit-local needs no explanation.
#[test]
fn notes_name_the_cause() {
    let text = include_str!("../../../scenarios/corollary1-unpinned.json");
    let sc = Scenario::from_json_with_overrides(text, &["simulation.duration=5".into()]).unwrap();
    let notes: Vec<String> = run_sweep(&sc, 2, 2)
        .notes
        .iter()
        .map(ToString::to_string)
        .collect();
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

/// The set-up of a 10⁴-agent ring (graph, the extremes of L + diag P by the sparse method,
/// dwell intervals, bound inputs) is a one-off that runs then only borrow: `Setup::new` is
/// called by `Experiment::new` alone, and sweeps take the experiment by reference.
#[test]
fn a_large_rings_setup_is_a_one_off() {
    let n = 10_000;
    let edges: Vec<[f64; 3]> = (0..n)
        .map(|i| [i as f64, ((i + 1) % n) as f64, 1.0])
        .collect();
    let mut pinning = vec![0.0; n];
    pinning[0] = 1.0;
    let offsets: Vec<[f64; 2]> = (0..n)
        .map(|i| {
            let a = 2.0 * std::f64::consts::PI * i as f64 / n as f64;
            [a.cos(), a.sin()]
        })
        .collect();
    let mean = offsets
        .iter()
        .fold([0.0, 0.0], |s, o| [s[0] + o[0], s[1] + o[1]]);
    let offsets: Vec<[f64; 2]> = offsets
        .iter()
        .map(|o| [o[0] - mean[0] / n as f64, o[1] - mean[1] / n as f64])
        .collect();
    let mut value = Scenario::paper().to_value();
    value["agents"]["count"] = n.into();
    value["graph"] = serde_json::json!({"edges": edges, "pinning": pinning});
    value["formations"] = serde_json::json!([{"offsets": offsets}]);
    value["simulation"]["duration"] = 0.02.into();
    value["simulation"]["discretization"] = "implicit-local".into();
    let ring = Scenario::from_value(value).unwrap();
    let start = std::time::Instant::now();
    let experiment = Experiment::new(ring).unwrap();
    let setup_time = start.elapsed();
    let bound = &experiment.setup().bound;
    assert!(bound.reachable && bound.lambda_min > 0.0 && bound.lambda_min < 1e-6);
    let outcome = experiment.run_one(1, 0);
    assert!(outcome.bound.is_some() && outcome.diverged.is_none());
    // Not a timing test: a generous ceiling that a dense n × n decomposition (minutes)
    // could not meet, even in a debug build.
    assert!(
        setup_time.as_secs_f64() < 30.0,
        "set-up took {setup_time:?}"
    );
}

/// A trajectory recorded every period has the run's own ultimate bounds.
#[test]
fn a_recorded_trajectory_has_the_runs_ultimate_bounds() {
    let experiment = Experiment::new(short_paper("explicit", 20.0)).unwrap();
    let initial = experiment.scenario().initial_state(7, 2);
    let recorded = experiment.simulate(&initial, 7, 2, 1);
    let outcome = experiment.run_one(7, 2);
    assert_eq!(
        recorded.trajectory.ultimate(experiment.setup()),
        outcome.ultimate
    );
}

/// Issue 23, item 6: `settle.hold` counts a run as settled in an interval only if it stays
/// under tolerance for at least the hold before the interval's end; the settle times of the
/// runs that still count are those without a hold.
#[test]
fn a_hold_keeps_only_runs_under_tolerance_long_enough() {
    let free = run_sweep(&short_paper("implicit-local", 20.0), 8, 2);
    for hold in [0.5, 5.0, 5.6, 10.0] {
        let mut sc = short_paper("implicit-local", 20.0);
        sc.settle.hold = hold;
        let held = run_sweep(&sc, 8, 2);
        let intervals = sc.dwell_intervals();
        let mut dropped = 0;
        for (a, b) in free.per_run.iter().zip(&held.per_run) {
            for m in Metric::ALL {
                let (a, b) = (a.settle.get(m), b.settle.get(m));
                for (s, iv) in intervals.iter().enumerate() {
                    let keep = a[s].filter(|&t| iv.start + t <= iv.end - hold + 1e-12);
                    assert_eq!(b[s], keep, "hold {hold}, interval {s}, {}", m.name());
                    dropped += usize::from(a[s].is_some() && keep.is_none());
                }
            }
        }
        let settled = |s: &mms_experiment::Summary| -> usize {
            s.intervals
                .iter()
                .map(|iv| {
                    Metric::ALL
                        .iter()
                        .map(|&m| iv.metrics.get(m).settled)
                        .sum::<usize>()
                })
                .sum()
        };
        assert_eq!(settled(&free) - settled(&held), dropped, "hold {hold}");
        if hold >= 5.0 {
            // The second interval is 5 s long: nothing stays under tolerance for 5 s in it
            // unless it settled at once.
            assert!(dropped > 0, "hold {hold} dropped nothing");
        }
    }
    // The file format: optional, ≥ 0, written only when not 0.
    let text = include_str!("../../../scenarios/paper.json");
    let sc = Scenario::from_json_with_overrides(text, &["settle.hold=2".to_owned()]).unwrap();
    assert_eq!(sc.settle.hold, 2.0);
    assert_eq!(sc.to_value()["settle"]["hold"], 2.0);
    assert!(Scenario::paper().to_value()["settle"].get("hold").is_none());
    let e = Scenario::from_json_with_overrides(text, &["settle.hold=-1".to_owned()]).unwrap_err();
    assert!(e.to_string().starts_with("settle.hold:"), "{e}");
}
