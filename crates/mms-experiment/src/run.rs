//! One Monte-Carlo run stepped to the end of the horizon with streaming settle times and
//! ultimate bounds: the one run loop of mms, used by sweeps (monomorphised per arm type and
//! joint count), by the CLI's `simulate` and by Python (through [`AnySimulation`]).

use crate::setup::Setup;
use crate::simulation::AnySimulation;
use crate::ultimate::{UltimateBound, UltimateDetector};
use core::sync::atomic::{AtomicBool, Ordering};
use mms_core::{Diverged, Errors, SettleDetector};

/// What [`drive`] streams out of a run: per dwell interval the settle times and the
/// ultimate bounds (metrics in the order of `mms_core::Metric::ALL`), and where it
/// diverged, if it did.
#[derive(Clone, Debug, PartialEq)]
pub struct RunSettle {
    /// Settle time of each metric in each dwell interval, `None` where not settled.
    pub settle: Vec<[Option<f64>; 5]>,
    /// Max and RMS of each metric over the last `settle.window` seconds of each dwell
    /// interval, `None` where the run diverged (or the interval holds no recorded instant).
    pub ultimate: Vec<[Option<UltimateBound>; 5]>,
    /// Where the run left the finite numbers, if it did.
    pub diverged: Option<Diverged<f64>>,
}

/// What one run of a sweep leaves behind: no trajectory, only its settle times and
/// ultimate bounds.
#[derive(Clone, Debug, PartialEq)]
pub struct RunOutcome {
    /// The run index k.
    pub run: u64,
    /// Settle time of each metric (order of `mms_core::Metric::ALL`) in each dwell interval,
    /// `None` where not settled.
    pub settle: Vec<[Option<f64>; 5]>,
    /// Ultimate bound (max and RMS over the last `settle.window` seconds) of each metric in
    /// each dwell interval, `None` where the run diverged.
    pub ultimate: Vec<[Option<UltimateBound>; 5]>,
    /// The estimator bound T_f for this run's initial estimates, `None` where A1 or A2
    /// fails.
    pub bound: Option<f64>,
    /// Where the run left the finite numbers, if it did.
    pub diverged: Option<Diverged<f64>>,
    /// The fraction of agent-periods whose torque the limit clipped (`None` without a
    /// torque limit).
    pub clip_fraction: Option<f64>,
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

/// How many periods a run steps between looks at its cancel flag.
const CANCEL_CHECK_PERIODS: u64 = 1024;

/// Steps `sim` (holding its state at k = 0) to the end of the horizon, feeding every
/// recorded instant to a settle detector and an ultimate-bound detector (memory
/// O(intervals), nothing of the trajectory kept); `observe` sees each instant (the simulation
/// after the step and the errors there). Gives up (`None`) once `cancel` is set, looking
/// at it every 1024 periods.
pub fn drive<S: AnySimulation + ?Sized>(
    sim: &mut S,
    setup: &Setup,
    mut observe: impl FnMut(&S, &Errors<f64>),
    cancel: &AtomicBool,
) -> Option<RunSettle> {
    let intervals = &setup.dwell_intervals;
    let mut settle = vec![[None; 5]; intervals.len()];
    let mut ultimate = vec![[None; 5]; intervals.len()];
    let mut detector = SettleDetector::new(setup.tolerances);
    let mut bounds = UltimateDetector::new(setup.window, setup.dt);
    let mut diverged = None;
    while sim.period() < setup.periods {
        if sim.period().is_multiple_of(CANCEL_CHECK_PERIODS) && cancel.load(Ordering::Relaxed) {
            return None;
        }
        match sim.step() {
            Ok(errors) => {
                // An instant past the last dwell interval (a horizon ending exactly at a
                // switch records its final instant against the next formation) belongs to
                // no interval of the summary.
                let s = sim.dwell_interval();
                if let Some(iv) = intervals.get(s) {
                    let (t, values) = (sim.time(), errors.values());
                    detector.observe(s, iv.start, t, &values, &mut settle);
                    bounds.observe(s, iv.end, t, &values, &mut ultimate);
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
        // A diverged run settles nowhere and has no ultimate bound: its last interval is
        // not finished.
        settle.iter_mut().for_each(|s| *s = [None; 5]);
        ultimate.iter_mut().for_each(|u| *u = [None; 5]);
    } else {
        detector.finish(&mut settle);
        bounds.finish(&mut ultimate);
    }
    Some(RunSettle {
        settle,
        ultimate,
        diverged,
    })
}

/// Steps `sim` under the built-in law up to period `stop` (no settle detection), `observe`
/// seeing each instant; the errors of the last step, `None` if none was taken.
pub fn step_until<S: AnySimulation + ?Sized>(
    sim: &mut S,
    stop: u64,
    mut observe: impl FnMut(&S, &Errors<f64>),
) -> Result<Option<Errors<f64>>, Diverged<f64>> {
    let mut last = None;
    while sim.period() < stop {
        let e = sim.step()?;
        observe(sim, &e);
        last = Some(e);
    }
    Ok(last)
}
