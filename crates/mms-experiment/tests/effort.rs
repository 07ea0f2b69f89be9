//! Effort: per run, dwell interval and agent, the peak |τ_i,j| and the RMS of ‖τ_i‖ over
//! the interval's periods (a recorded run keeps every agent's, a sweep's run the team's, the
//! largest agent's), streamed by every run path (one run, lane packs of 4 and 8, a recorded
//! run, an imperfect run) and checked against a brute-force recomputation from the recorded
//! trajectory's torques; under a torque limit, the clipped torque's; the summary's
//! statistics are those of the runs' values.

mod common;

use mms_experiment::{Effort, Experiment, Lanes, SweepOptions, TeamEffort};
use mms_scenario::Scenario;
use std::num::NonZeroUsize;
use std::sync::atomic::AtomicBool;

fn scenario(name: &str, overrides: &[&str]) -> Scenario {
    common::scenario(&format!("{name}.json"), overrides)
}

/// Run `run`'s effort recomputed from its trajectory recorded every period: the torque of
/// row k is the one held over [t_k, t_{k+1}) (the last row, at the horizon, holds no
/// period), each period in the dwell interval of t_k; per agent the largest |τ_i,j| and
/// √(mean ‖τ_i‖²).
fn brute_force(experiment: &Experiment, run: u64) -> Vec<Effort> {
    let setup = experiment.setup();
    let initial = experiment.scenario().initial_state(1, run);
    let recorded = experiment.simulate(&initial, 1, run, 1);
    let traj = &recorded.trajectory;
    let (n, m) = (traj.agents, traj.joints);
    let intervals = setup.dwell_intervals.len();
    let mut peak = vec![vec![0.0f64; n]; intervals];
    let mut squares = vec![vec![Vec::new(); n]; intervals];
    for s in 0..traj.len() - 1 {
        let interval = mms_core::piece_at(&setup.formation_untils, traj.t[s], setup.dt);
        let tau = traj.sample(&traj.tau, s);
        for i in 0..n {
            let row = &tau[i * m..(i + 1) * m];
            peak[interval][i] = row.iter().fold(peak[interval][i], |p, x| p.max(x.abs()));
            squares[interval][i].push(row.iter().map(|x| x * x).sum::<f64>());
        }
    }
    let efforts: Vec<Effort> = (0..intervals)
        .map(|s| Effort {
            peak: peak[s].clone(),
            rms: squares[s]
                .iter()
                .map(|sq| (sq.iter().sum::<f64>() / sq.len() as f64).sqrt())
                .collect(),
        })
        .collect();
    let streamed: Vec<Effort> = recorded.effort.iter().map(|e| e.clone().unwrap()).collect();
    assert_close(&streamed, &efforts, &format!("recorded run {run}"));
    efforts
}

/// Peaks equal, RMS within 1e-13 relative (the sums are taken in another order).
fn assert_close(got: &[Effort], want: &[Effort], what: &str) {
    assert_eq!(got.len(), want.len(), "{what}");
    for (s, (g, w)) in got.iter().zip(want).enumerate() {
        assert_eq!(g.peak, w.peak, "{what}, interval {s}");
        for (a, b) in g.rms.iter().zip(&w.rms) {
            assert!(
                (a - b).abs() <= 1e-13 * b,
                "{what}, interval {s}: {a} vs {b}"
            );
        }
    }
}

/// A sweep run's team values against the brute force's agents: peak equal, RMS within
/// 1e-13 relative.
fn assert_team(o: &mms_experiment::RunOutcome, want: &[Effort], what: &str) {
    let got: Vec<TeamEffort> = o.effort.iter().map(|e| e.unwrap()).collect();
    assert_eq!(got.len(), want.len(), "{what}");
    for (s, (g, w)) in got.iter().zip(want).enumerate() {
        let peak = w.peak.iter().copied().fold(0.0, f64::max);
        let rms = w.rms.iter().copied().fold(0.0, f64::max);
        assert_eq!(g.peak, peak, "{what}, interval {s}");
        assert!((g.rms - rms).abs() <= 1e-13 * rms, "{what}, interval {s}");
    }
}

#[test]
fn every_run_path_streams_the_effort_the_trajectory_shows() {
    let experiment =
        Experiment::new(scenario("paper-implicit", &["simulation.duration=20"])).unwrap();
    assert_eq!(experiment.setup().dwell_intervals.len(), 2);
    let never = AtomicBool::new(false);
    let eight = experiment.run_pack(1, 0..6, Lanes::Eight, &never).unwrap();
    let four = experiment.run_pack(1, 0..6, Lanes::Four, &never).unwrap();
    for run in 0..6 {
        let want = brute_force(&experiment, run);
        assert!(want.iter().all(|e| e.peak.iter().all(|&p| p > 0.0)));
        let k = run as usize;
        assert_team(&experiment.run_one(1, run), &want, "one run");
        assert_team(&eight[k], &want, "8 lanes");
        assert_team(&four[k], &want, "4 lanes");
        // The lanes compute what the run computes alone, bit for bit.
        assert_eq!(eight[k].effort, experiment.run_one(1, run).effort);
    }
}

/// Under a torque limit the effort is the applied torque's: no peak above the joints'
/// largest limit, and the brute force over the recorded (clipped) torques.
#[test]
fn under_a_torque_limit_the_effort_is_the_clipped_torques() {
    let limited =
        Experiment::new(scenario("robust-torque-limit", &["simulation.duration=10"])).unwrap();
    let ideal = Experiment::new(scenario("paper-implicit", &["simulation.duration=10"])).unwrap();
    for run in 0..3 {
        let want = brute_force(&limited, run);
        assert_team(&limited.run_one(1, run), &want, "limited run");
        for e in &want {
            assert!(e.peak.iter().all(|&p| p <= 60.0), "{:?}", e.peak);
        }
        // The paper's law asks for more than the limit gives.
        let free = ideal.run_one(1, run).effort[0].unwrap();
        assert!(free.peak > 60.0, "{}", free.peak);
    }
}

/// The summary's statistics are the runs' team values (the largest agent's).
#[test]
fn the_summary_gives_the_runs_statistics() {
    let experiment =
        Experiment::new(scenario("paper-implicit", &["simulation.duration=20"])).unwrap();
    let summary = experiment
        .sweep(
            SweepOptions {
                runs: Some(5),
                seed: Some(1),
                threads: NonZeroUsize::new(2),
                lanes: None,
            },
            &|| {},
            &AtomicBool::new(false),
        )
        .unwrap();
    let outcomes: Vec<_> = (0..5).map(|r| experiment.run_one(1, r)).collect();
    for (s, iv) in summary.intervals.iter().enumerate() {
        let sorted = |f: fn(&TeamEffort) -> f64| {
            let mut v: Vec<f64> = outcomes
                .iter()
                .map(|o| f(o.effort[s].as_ref().unwrap()))
                .collect();
            v.sort_by(f64::total_cmp);
            v
        };
        let peaks = sorted(|e| e.peak);
        let rms = sorted(|e| e.rms);
        let e = &iv.effort;
        assert_eq!(e.runs, 5);
        assert_eq!(
            (e.peak.median, e.peak.max),
            (Some(peaks[2]), Some(peaks[4]))
        );
        assert_eq!((e.rms.median, e.rms.max), (Some(rms[2]), Some(rms[4])));
        for (row, o) in summary.per_run.iter().zip(&outcomes) {
            assert_eq!(row.effort.peak[s], Some(o.effort[s].unwrap().peak));
        }
    }
    let json = summary.to_json_without_timing();
    assert!(json["intervals"][1]["effort"]["rms"]["p95"].is_number());
    assert!(json["per_run"][4]["effort"]["peak"][1].is_number());
}
