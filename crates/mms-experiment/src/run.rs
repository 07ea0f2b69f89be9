//! One Monte-Carlo run stepped to the end of the horizon with streaming settle times and
//! ultimate bounds: the one run loop of mms, used by sweeps (monomorphised per arm type and
//! joint count), by the CLI's `simulate` and by Python (through [`AnySimulation`]).

use crate::decimal::exact_settle_time;
use crate::effort::{Effort, EffortMeter, TeamEffort};
use crate::setup::Setup;
use crate::simulation::{AnySimulation, Var};
use crate::ultimate::{UltimateBound, UltimateDetector};
use core::sync::atomic::{AtomicBool, Ordering};
use mms_core::{Diverged, Errors, SettleDetector};
use mms_scenario::PositionLimits;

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
    /// Per dwell interval, the fraction of its recorded instants with any joint of any agent
    /// outside its position limits; `None` without position limits, where the run diverged,
    /// or for an interval that holds no recorded instant.
    pub outside_limits: Vec<Option<f64>>,
    /// Per dwell interval, each agent's peak |τ| and RMS ‖τ‖ over its periods; `None` where
    /// the run diverged (or the interval holds no period).
    pub effort: Vec<Option<Effort>>,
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
    /// Per dwell interval, the fraction of its recorded instants with any joint outside its
    /// position limits (`None` without position limits, or where the run diverged).
    pub outside_limits: Vec<Option<f64>>,
    /// Per dwell interval, the team's peak |τ| and RMS ‖τ‖ over the interval's periods (the
    /// applied torque; the largest agent's), `None` where the run diverged.
    pub effort: Vec<Option<TeamEffort>>,
}

impl RunOutcome {
    /// The outcome of run `run` from what [`drive`] or a lane pack streamed out of it, its
    /// T_f and its clip fraction.
    pub(crate) fn new(
        run: u64,
        out: RunSettle,
        bound: Option<f64>,
        clip_fraction: Option<f64>,
    ) -> RunOutcome {
        RunOutcome {
            run,
            settle: out.settle,
            ultimate: out.ultimate,
            bound,
            diverged: out.diverged,
            clip_fraction,
            outside_limits: out.outside_limits,
            effort: out
                .effort
                .iter()
                .map(|e| e.as_ref().map(Effort::team))
                .collect(),
        }
    }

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

/// The streaming bookkeeping of one run: a settle detector and an ultimate-bound detector
/// fed every recorded instant (memory O(intervals), nothing of the trajectory kept), and
/// where the run diverged. Shared by [`drive`] (one run) and the lane packs (one per lane).
#[derive(Clone, Debug)]
pub(crate) struct RunMonitor<'s> {
    setup: &'s Setup,
    settle: Vec<[Option<f64>; 5]>,
    ultimate: Vec<[Option<UltimateBound>; 5]>,
    detector: SettleDetector<f64>,
    bounds: UltimateDetector,
    /// Per dwell interval, (recorded instants, instants outside the position limits); empty
    /// without position limits.
    limits: Vec<(u64, u64)>,
    effort: Vec<Option<Effort>>,
    diverged: Option<Diverged<f64>>,
}

impl<'s> RunMonitor<'s> {
    pub(crate) fn new(setup: &'s Setup) -> Self {
        let intervals = setup.dwell_intervals.len();
        RunMonitor {
            setup,
            settle: vec![[None; 5]; intervals],
            ultimate: vec![[None; 5]; intervals],
            detector: SettleDetector::new(setup.tolerances),
            bounds: UltimateDetector::new(setup.window, setup.dt),
            limits: match setup.position_limits {
                Some(_) => vec![(0, 0); intervals],
                None => Vec::new(),
            },
            effort: vec![None; intervals],
            diverged: None,
        }
    }

    /// The errors at t, an instant of dwell interval `interval`.
    #[inline]
    pub(crate) fn observe(&mut self, interval: usize, t: f64, errors: &Errors<f64>) {
        // An instant past the last dwell interval (a horizon ending exactly at a switch
        // records its final instant against the next formation) belongs to no interval of
        // the summary.
        if let Some(iv) = self.setup.dwell_intervals.get(interval) {
            let values = errors.values();
            self.detector
                .observe(interval, iv.start, t, &values, &mut self.settle);
            self.bounds
                .observe(interval, iv.end, t, &values, &mut self.ultimate);
        }
    }

    /// The position limits the run's instants are checked against, if the scenario has any:
    /// then each instant observed is also given to [`RunMonitor::observe_positions`].
    pub(crate) fn position_limits(&self) -> Option<&'s PositionLimits> {
        self.setup.position_limits.as_ref()
    }

    /// The positions (n × m) at an instant of dwell interval `interval`: counts it, and
    /// whether any joint is outside its limits.
    #[inline]
    pub(crate) fn observe_positions(&mut self, interval: usize, q: impl IntoIterator<Item = f64>) {
        if let (Some(limits), Some(count)) = (
            self.setup.position_limits.as_ref(),
            self.limits.get_mut(interval),
        ) {
            count.0 += 1;
            count.1 += u64::from(limits.outside(q));
        }
    }

    /// The effort of dwell interval `interval` (from an [`EffortMeter`]).
    pub(crate) fn observe_effort(&mut self, interval: usize, effort: Effort) {
        if let Some(slot) = self.effort.get_mut(interval) {
            *slot = Some(effort);
        }
    }

    /// The run left the finite numbers: nothing more is observed.
    pub(crate) fn diverge(&mut self, at: Diverged<f64>) {
        self.diverged = Some(at);
    }

    /// Whether the run has diverged.
    pub(crate) fn diverged(&self) -> bool {
        self.diverged.is_some()
    }

    /// The run's settle times, ultimate bounds and divergence.
    pub(crate) fn finish(mut self) -> RunSettle {
        let intervals = self.setup.dwell_intervals.len();
        let outside_limits = if self.diverged.is_some() || self.limits.is_empty() {
            vec![None; intervals]
        } else {
            let fraction = |&(n, out): &(u64, u64)| (n > 0).then(|| out as f64 / n as f64);
            self.limits.iter().map(fraction).collect()
        };
        if self.diverged.is_some() {
            // A diverged run settles nowhere and has no ultimate bound or effort: its last
            // interval is not finished.
            self.settle.iter_mut().for_each(|s| *s = [None; 5]);
            self.ultimate.iter_mut().for_each(|u| *u = [None; 5]);
            self.effort.iter_mut().for_each(|e| *e = None);
        } else {
            self.detector.finish(&mut self.settle);
            self.bounds.finish(&mut self.ultimate);
            let (hold, dt) = (self.setup.hold, self.setup.dt);
            for (times, iv) in self.settle.iter_mut().zip(&self.setup.dwell_intervals) {
                for slot in times.iter_mut() {
                    // Under tolerance from start + t to the interval's end: at least `hold`
                    // (to a millionth of a period, for hold and the interval in decimal).
                    *slot = slot
                        .map(|t| exact_settle_time(t, iv.start, dt))
                        .filter(|&t| iv.end - (iv.start + t) >= hold - 1e-6 * dt);
                }
            }
        }
        RunSettle {
            settle: self.settle,
            ultimate: self.ultimate,
            diverged: self.diverged,
            outside_limits,
            effort: self.effort,
        }
    }
}

/// Whether a run at period `k` should look at its cancel flag and stop.
#[inline]
pub(crate) fn cancelled(k: u64, cancel: &AtomicBool) -> bool {
    k.is_multiple_of(CANCEL_CHECK_PERIODS) && cancel.load(Ordering::Relaxed)
}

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
    let mut monitor = RunMonitor::new(setup);
    let (n, m) = (setup.agents, setup.joints);
    let mut q = vec![
        0.0;
        if monitor.position_limits().is_some() {
            n * m
        } else {
            0
        }
    ];
    let mut tau = vec![0.0; n * m];
    let mut effort = EffortMeter::<f64>::new(n);
    while sim.period() < setup.periods {
        if cancelled(sim.period(), cancel) {
            return None;
        }
        let period_interval = sim.dwell_interval();
        match sim.step() {
            Ok(errors) => {
                sim.read(Var::Tau, &mut tau);
                let rows = tau.chunks(m.max(1));
                effort.observe(period_interval, rows, core::slice::from_mut(&mut monitor));
                let interval = sim.dwell_interval();
                monitor.observe(interval, sim.time(), &errors);
                if !q.is_empty() {
                    sim.read(Var::Q, &mut q);
                    monitor.observe_positions(interval, q.iter().copied());
                }
                observe(sim, &errors);
            }
            Err(d) => {
                monitor.diverge(d);
                break;
            }
        }
    }
    effort.finish(core::slice::from_mut(&mut monitor));
    Some(monitor.finish())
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
