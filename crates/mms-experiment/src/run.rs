//! One Monte-Carlo run: initial state from (seed, run), the horizon stepped under the
//! built-in law, settle times per dwell interval, the estimator bound T_f.

use core::sync::atomic::{AtomicBool, Ordering};
use mms_core::{Diverged, SettleDetector};
use mms_scenario::{Scenario, Sim};

/// A run's settle times per dwell interval (metrics in the order of `mms_core::Metric::ALL`,
/// `None`: not settled) and where it diverged, if it did.
pub type RunSettle = (Vec<[Option<f64>; 5]>, Option<Diverged<f64>>);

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
    observe: impl FnMut(&Sim, &mms_core::Errors<f64>),
) -> RunSettle {
    let never = AtomicBool::new(false);
    let out = simulate_run_cancellable(scenario, sim, observe, &never);
    out.expect("a run that is never cancelled finishes")
}

/// How many periods a run steps between looks at its cancel flag.
const CANCEL_CHECK_PERIODS: u64 = 1024;

/// [`simulate_run`] that gives up (`None`) once `cancel` is set, looking at it every
/// 1024 periods, so that Ctrl-C does not wait for long runs to finish.
pub fn simulate_run_cancellable(
    scenario: &Scenario,
    sim: &mut Sim,
    mut observe: impl FnMut(&Sim, &mms_core::Errors<f64>),
    cancel: &AtomicBool,
) -> Option<RunSettle> {
    let intervals = scenario.dwell_intervals();
    let mut settle = vec![[None; 5]; intervals.len()];
    let mut detector = SettleDetector::new(scenario.tolerances());
    let periods = scenario.periods();
    let mut diverged = None;
    while sim.period() < periods {
        if sim.period().is_multiple_of(CANCEL_CHECK_PERIODS) && cancel.load(Ordering::Relaxed) {
            return None;
        }
        match sim.step() {
            Ok(errors) => {
                let net = sim.network();
                let k = sim.period();
                // An instant past the last dwell interval (a horizon ending exactly at a
                // switch records its final instant against the next formation) belongs to
                // no interval of the summary.
                let s = net.dwell_interval(k);
                if let Some(iv) = intervals.get(s) {
                    detector.observe(s, iv.start, sim.time(), &errors.values(), &mut settle);
                }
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
    Some((settle, diverged))
}

/// Run `run` of a sweep with seed `seed`. `template` is `scenario.build()`, cloned per run
/// so set-up happens once per sweep.
pub fn run_one(scenario: &Scenario, template: &Sim, seed: u64, run: u64) -> RunOutcome {
    let never = AtomicBool::new(false);
    let out = run_one_cancellable(scenario, template, seed, run, &never);
    out.expect("a run that is never cancelled finishes")
}

/// [`run_one`] that gives up (`None`) once `cancel` is set.
pub fn run_one_cancellable(
    scenario: &Scenario,
    template: &Sim,
    seed: u64,
    run: u64,
    cancel: &AtomicBool,
) -> Option<RunOutcome> {
    let initial = scenario.initial_state(seed, run);
    let mut sim = template.clone();
    sim.set_state(0, &initial.q, &initial.qd, &initial.a);
    let bound = scenario.estimator_bound(&initial.a);
    let (settle, diverged) = simulate_run_cancellable(scenario, &mut sim, |_, _| {}, cancel)?;
    Some(RunOutcome {
        run,
        settle,
        bound,
        diverged,
    })
}
