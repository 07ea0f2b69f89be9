//! A sweep under a law from outside mms (`Experiment::sweep_law`): a law that keeps the
//! built-in command gives the built-in sweep's summary exactly, whatever the pack, lanes,
//! threads, plant or leader; a run the law drives to divergence is recorded as diverged and
//! leaves the others alone; the law's own estimates are used; a value that is not finite, an
//! answer of the wrong length and the law's own error name the run and the period.

mod common;

use common::scenario;
use mms_experiment::{
    Experiment, Lanes, LawCommand, LawInput, LawSweepError, Summary, SweepOptions, Var,
};
use serde_json::Value;
use std::num::NonZeroUsize;
use std::sync::atomic::AtomicBool;

fn options(runs: u64, threads: usize, lanes: Lanes) -> SweepOptions {
    SweepOptions {
        runs: Some(runs),
        seed: Some(4),
        threads: NonZeroUsize::new(threads),
        lanes: Some(lanes),
    }
}

/// A summary's JSON without its timing (wall clock, threads, lanes).
fn untimed(summary: &Summary) -> Value {
    let mut json = summary.to_json(&|k: &str, v: &str| format!("--set {k}={v}"));
    json.as_object_mut().unwrap().remove("timing");
    json
}

fn keep_builtin(_: &LawInput<'_>, _: &mut LawCommand) -> Result<(), String> {
    Ok(())
}

#[test]
fn keeping_the_builtin_command_gives_the_builtin_sweep() {
    let cancel = AtomicBool::new(false);
    let cases = [
        // Lane packs (ideal plant), both discretisations, a switching graph.
        ("paper.json", vec!["simulation.duration=6"]),
        ("paper-implicit.json", vec!["simulation.duration=6"]),
        ("switching.json", vec!["simulation.duration=8"]),
        // One run per unit: imperfections with their random streams and a torque limit
        // (the clip fraction), and a master arm as the leader.
        ("robust-all.json", vec!["simulation.duration=4"]),
        ("robust-torque-limit.json", vec!["simulation.duration=4"]),
        ("master-slave.json", vec!["simulation.duration=4"]),
        // Position limits counted, a serial arm.
        ("panda-team.json", vec!["simulation.duration=0.5"]),
    ];
    for (file, set) in cases {
        let experiment = Experiment::new(scenario(file, &set)).unwrap();
        let builtin = experiment
            .sweep(options(11, 2, Lanes::Eight), &|| {}, &cancel)
            .unwrap();
        for (threads, lanes) in [(1, Lanes::One), (2, Lanes::Four), (2, Lanes::Eight)] {
            let mut law = keep_builtin;
            let swept = experiment
                .sweep_law(options(11, threads, lanes), &mut law, &|| {}, &cancel)
                .unwrap();
            assert_eq!(
                untimed(&swept),
                untimed(&builtin),
                "{file}, {threads} threads, {lanes:?}"
            );
        }
    }
}

#[test]
fn the_law_sees_every_run_of_its_pack_at_every_period() {
    // The paper's 6 agents: one pack of all 20 runs, called once per period, in order.
    let experiment = Experiment::new(scenario("paper.json", &["simulation.duration=1"])).unwrap();
    let mut calls = Vec::new();
    let mut law = |input: &LawInput<'_>, command: &mut LawCommand| -> Result<(), String> {
        let mut tau = vec![0.0; command.torque.len()];
        input.batch.read(Var::Tau, &mut tau);
        assert_eq!(tau, command.torque, "on entry, the built-in law's torques");
        assert_eq!(input.batch.period(), input.period);
        assert_eq!(input.shared.period(), input.period);
        calls.push((input.period, input.runs.clone(), input.diverged.len()));
        Ok(())
    };
    let cancel = AtomicBool::new(false);
    experiment
        .sweep_law(options(20, 2, Lanes::Eight), &mut law, &|| {}, &cancel)
        .unwrap();
    assert_eq!(calls.len(), 100);
    for (k, call) in calls.iter().enumerate() {
        assert_eq!(*call, (k as u64, 0..20, 20));
    }
}

#[test]
fn a_run_the_law_drives_away_diverges_alone() {
    let experiment = Experiment::new(scenario("paper.json", &["simulation.duration=4"])).unwrap();
    let cancel = AtomicBool::new(false);
    let builtin = experiment
        .sweep(options(9, 2, Lanes::Eight), &|| {}, &cancel)
        .unwrap();
    let mut seen_diverged = false;
    // Run 5's agent 3 gets an enormous torque from t = 1 s on: its state overflows.
    let mut law = |input: &LawInput<'_>, command: &mut LawCommand| -> Result<(), String> {
        seen_diverged |= input.diverged[5];
        if input.period >= 100 && !input.diverged[5] {
            let (n, m) = (input.batch.agents(), input.batch.joints());
            command.torque[(5 * n + 3) * m] = 1e300;
        }
        Ok(())
    };
    let swept = experiment
        .sweep_law(options(9, 2, Lanes::Eight), &mut law, &|| {}, &cancel)
        .unwrap();
    assert!(seen_diverged, "the law is told which runs diverged");
    let diverged = untimed(&swept)["diverged"].clone();
    let runs = diverged.as_array().unwrap();
    assert_eq!(runs.len(), 1, "{diverged}");
    assert_eq!(runs[0]["run"], 5);
    let time = runs[0]["time"].as_f64().unwrap();
    assert!((1.0..=1.1).contains(&time), "diverged at {time}");
    // Every other run is the built-in sweep's run.
    let (a, b) = (untimed(&swept), untimed(&builtin));
    for run in (0..9).filter(|r| *r != 5) {
        assert_eq!(a["per_run"][run], b["per_run"][run], "run {run}");
    }
}

#[test]
fn the_laws_estimates_are_the_next_instants() {
    // Estimates held at their initial values: the estimator error never settles in the
    // first interval, unlike the built-in estimator's.
    let set = ["simulation.duration=6"];
    let experiment = Experiment::new(scenario("paper-implicit.json", &set)).unwrap();
    let cancel = AtomicBool::new(false);
    let mut law = |input: &LawInput<'_>, command: &mut LawCommand| -> Result<(), String> {
        let mut a = vec![0.0; command.torque.len()];
        input.batch.read(Var::A, &mut a);
        command.estimate = Some(a);
        Ok(())
    };
    let swept = experiment
        .sweep_law(options(4, 2, Lanes::Eight), &mut law, &|| {}, &cancel)
        .unwrap();
    let builtin = experiment
        .sweep(options(4, 2, Lanes::Eight), &|| {}, &cancel)
        .unwrap();
    let settled =
        |s: &Summary| untimed(s)["intervals"][0]["metrics"]["estimator"]["settled"].clone();
    assert_eq!(settled(&builtin), 4);
    assert_eq!(settled(&swept), 0);
}

#[test]
fn bad_answers_name_the_run_and_the_period() {
    let experiment = Experiment::new(scenario("paper.json", &["simulation.duration=1"])).unwrap();
    let cancel = AtomicBool::new(false);
    let sweep = |law: &mut dyn FnMut(&LawInput<'_>, &mut LawCommand) -> Result<(), String>| {
        experiment
            .sweep_law(options(10, 2, Lanes::Eight), law, &|| {}, &cancel)
            .unwrap_err()
            .to_string()
    };
    let nan = sweep(&mut |input, command| {
        if input.period == 7 {
            command.torque[(3 * 6 + 2) * 2 + 1] = f64::NAN;
        }
        Ok(())
    });
    assert_eq!(
        nan,
        "the law's torque of run 3, agent 2, joint 1 at period 7 (t = 0.07 s) is NaN: expected a finite number"
    );
    let infinite_estimate = sweep(&mut |input, command| {
        if input.period == 2 {
            let mut a = vec![0.0; command.torque.len()];
            a[(9 * 6 + 5) * 2] = f64::INFINITY;
            command.estimate = Some(a);
        }
        Ok(())
    });
    assert_eq!(
        infinite_estimate,
        "the law's estimate of run 9, agent 5, joint 0 at period 2 (t = 0.02 s) is inf: expected a finite number"
    );
    let short = sweep(&mut |_, command| {
        command.torque.pop();
        Ok(())
    });
    assert_eq!(
        short,
        "the law's torque at period 0 (t = 0 s) has 119 values, expected 120 (runs × agents × joints)"
    );
    let failed = sweep(&mut |input, _| match input.period {
        42 => Err("the law's own reason".to_owned()),
        _ => Ok(()),
    });
    assert_eq!(
        failed,
        "the law failed at period 42 (t = 0.42 s) of runs 0..10: the law's own reason"
    );
    let mut law = keep_builtin;
    assert!(matches!(
        experiment.sweep_law(options(0, 1, Lanes::One), &mut law, &|| {}, &cancel),
        Err(LawSweepError::Sweep(_))
    ));
}

#[test]
fn keeping_the_builtin_command_gives_the_builtin_divergences() {
    // At 0.2 s and explicit Euler runs diverge, and the built-in law itself hands some of
    // them an infinite torque a period before their state overflows: kept, it is applied
    // (clipped under the torque limit) as the built-in sweep applies it, and each diverged
    // run's clip fraction is the one at its divergence.
    let cancel = AtomicBool::new(false);
    let set = ["simulation.dt=0.2", "simulation.integrator=euler"];
    for file in ["robust-torque-limit.json", "robust-all.json"] {
        let experiment = Experiment::new(scenario(file, &set)).unwrap();
        let builtin = experiment
            .sweep(options(8, 2, Lanes::Eight), &|| {}, &cancel)
            .unwrap();
        let json = untimed(&builtin);
        assert!(
            !json["diverged"].as_array().unwrap().is_empty(),
            "{file}: none diverged"
        );
        let mut law = keep_builtin;
        let swept = experiment
            .sweep_law(options(8, 2, Lanes::Eight), &mut law, &|| {}, &cancel)
            .unwrap();
        assert_eq!(untimed(&swept), json, "{file}");
    }
}

#[test]
fn a_large_team_goes_in_several_packs() {
    // 1000 agents: packs of LAW_PACK_AGENT_RUNS / 1000 = 65 runs.
    let experiment =
        Experiment::new(scenario("ring-1000.json", &["simulation.duration=0.03"])).unwrap();
    let cancel = AtomicBool::new(false);
    let builtin = experiment
        .sweep(options(70, 2, Lanes::Eight), &|| {}, &cancel)
        .unwrap();
    let mut packs = Vec::new();
    let mut law = |input: &LawInput<'_>, _: &mut LawCommand| -> Result<(), String> {
        if input.period == 0 {
            packs.push(input.runs.clone());
        }
        Ok(())
    };
    let swept = experiment
        .sweep_law(options(70, 2, Lanes::Eight), &mut law, &|| {}, &cancel)
        .unwrap();
    assert_eq!(packs, [0..65, 65..70]);
    assert_eq!(untimed(&swept), untimed(&builtin));
}
