//! One Monte-Carlo run: initial state from (seed, run), the horizon stepped under the
//! built-in law, settle times per dwell interval, the estimator bound T_f.

use mms_core::{Diverged, SettleDetector};
use mms_scenario::{InitialState, Scenario, Sim};

/// What one run leaves behind: no trajectory, only its settle times.
#[derive(Clone, Debug, PartialEq)]
pub struct RunOutcome {
    /// The run index k.
    pub run: u64,
    /// Settle time of each metric (order of `mms_core::Metric::ALL`) in each dwell interval,
    /// `None` where not settled.
    pub settle: Vec<[Option<f64>; 5]>,
    /// T_f of SPEC §5 for this run's initial estimates, `None` where A1 or A2 fails.
    pub bound: Option<f64>,
    /// Where the run left the finite numbers, if it did.
    pub diverged: Option<Diverged<f64>>,
}

impl RunOutcome {
    /// Absolute time at which the estimator error entered its band for good in the first
    /// dwell interval, over T_f (≤ 1: the bound held).
    pub fn bound_ratio(&self) -> Option<f64> {
        let settled = self.settle.first()?[mms_core::Metric::Estimator as usize]?;
        let bound = self.bound?;
        Some(settled / bound)
    }
}

/// Steps `sim` (already holding its initial state at k = 0) to the end of the scenario's
/// horizon, feeding every recorded instant to a settle detector; `observe` sees each instant
/// (t, errors) for callers that record more.
pub fn simulate_run(
    scenario: &Scenario,
    sim: &mut Sim,
    mut observe: impl FnMut(&Sim, &mms_core::Errors<f64>),
) -> (Vec<[Option<f64>; 5]>, Option<Diverged<f64>>) {
    let intervals = scenario.dwell_intervals();
    let mut settle = vec![[None; 5]; intervals.len()];
    let mut detector = SettleDetector::new(scenario.tolerances());
    let periods = scenario.periods();
    let mut diverged = None;
    while sim.period() < periods {
        match sim.step() {
            Ok(errors) => {
                let net = sim.network();
                let k = sim.period();
                let s = net.dwell_interval(k).min(intervals.len().saturating_sub(1));
                let start = intervals.get(s).map_or(0.0, |iv| iv.start);
                detector.observe(s, start, sim.time(), &errors.values(), &mut settle);
                observe(sim, &errors);
            }
            Err(d) => {
                diverged = Some(d);
                break;
            }
        }
    }
    if diverged.is_some() {
        // A diverged run settles nowhere: its last interval is not finished.
        settle.iter_mut().for_each(|s| *s = [None; 5]);
    } else {
        detector.finish(&mut settle);
    }
    (settle, diverged)
}

/// Run `run` of a sweep with seed `seed`. `template` is `scenario.build()`, cloned per run
/// so set-up happens once per sweep.
pub fn run_one(scenario: &Scenario, template: &Sim, seed: u64, run: u64) -> RunOutcome {
    let initial = scenario.initial_state(seed, run);
    run_from(scenario, template, &initial, run)
}

fn run_from(scenario: &Scenario, template: &Sim, initial: &InitialState, run: u64) -> RunOutcome {
    let mut sim = template.clone();
    sim.set_state(0, &initial.q, &initial.qd, &initial.a);
    let bound = scenario.estimator_bound(&initial.a);
    let (settle, diverged) = simulate_run(scenario, &mut sim, |_, _| {});
    RunOutcome {
        run,
        settle,
        bound,
        diverged,
    }
}
