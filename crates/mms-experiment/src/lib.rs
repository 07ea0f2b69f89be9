//! # mms-sweep
//!
//! Monte-Carlo sweeps of an mms scenario (SPEC §8): run k of a sweep with seed S starts from
//! the initial state drawn from (S, k) alone, every run is simulated over the horizon with
//! streaming settle detection (SPEC §7), and the results are summarised per dwell interval
//! and metric. Runs are spread over a rayon pool; results do not depend on the thread count
//! or the order runs finish in. Memory grows only by one summary row per run.
#![warn(missing_docs)]

mod run;
mod stats;
mod summary;
mod sweep;

pub use run::{
    RunOutcome, RunSettle, run_one, run_one_cancellable, simulate_run, simulate_run_cancellable,
};
pub use stats::{SettleStats, settle_stats};
pub use summary::{
    DivergedRun, EstimatorBoundSummary, IntervalSummary, MetricSummary, PerMetric, PerRun, Summary,
    Timing,
};
pub use sweep::{SweepError, SweepOptions, sweep};
