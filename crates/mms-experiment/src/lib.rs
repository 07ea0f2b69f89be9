//! # mms-experiment
//!
//! The layer between a scenario file and the front ends (the CLI and the Python module).
//! An [`Experiment`] is built once from a validated scenario: it holds the dispatch to the
//! concrete simulation (the arm type and the joint count, monomorphised behind the
//! object-safe [`Runner`]), and the [`Setup`] every run borrows (sizes, the time grid, dwell
//! intervals, tolerances, the estimator bound's inputs). With it:
//!
//! - [`Experiment::start`] gives one run behind [`AnySimulation`], stepped from any front
//!   end, and [`Recorder`] records its [`Trajectory`] (the one recorder of mms);
//! - [`Experiment::start_batch`] gives R runs stepped together behind [`AnyBatch`] (in SIMD
//!   lane packs over threads where the scenario is ideal; [`Experiment::start_batch_in`]
//!   with the packs' width), run r bit for bit the run [`Experiment::start_run`] gives;
//! - [`Experiment::simulate`] runs one initial state to the end of the horizon with settle
//!   times, ultimate bounds and its trajectory;
//! - [`Experiment::sweep`] is the Monte-Carlo sweep: run k with seed S starts from the
//!   initial state drawn from (S, k) alone, runs are spread over a rayon pool, and the
//!   [`Summary`] (settle statistics and ultimate bounds per dwell interval and metric, the
//!   estimator bound, the diverged runs, one row per run) does not depend on the thread
//!   count. Memory grows only by one summary row per run;
//! - [`Grid`] is a grid study: the cartesian product of scenario values by dotted path,
//!   every cell a full sweep over the same seeds ([`GridPlan::sweep`]), its JSON read back
//!   by [`GridView`] for tables, CSV rows, heat maps and arrays.
//! - [`Experiment::sweep_chunk`] runs the runs `[start, stop)` of a seed, a [`SweepChunk`]
//!   that travels as bytes, and [`Experiment::summarize`] merges chunks of any sizes in any
//!   order into the summary `sweep` gives (all but `timing`, bit for bit): a sweep spread
//!   over processes or machines (Python's `mms.dask`).
//!
//! The math is described in the repository's `docs/model.md`.
//!
//! ```
//! use mms_experiment::{Experiment, SweepOptions};
//! let scenario = mms_scenario::Scenario::from_json_with_overrides(
//!     mms_scenario::PAPER_JSON,
//!     &["simulation.duration=0.5".to_owned()],
//! )
//! .unwrap();
//! let experiment = Experiment::new(scenario).unwrap();
//! let options = SweepOptions { runs: Some(4), ..SweepOptions::default() };
//! let never = std::sync::atomic::AtomicBool::new(false);
//! let summary = experiment.sweep(options, &|| {}, &never).unwrap();
//! assert_eq!(summary.per_run.len(), 4);
//! ```
#![warn(missing_docs)]

mod batch;
pub mod bootstrap;
mod chunk;
mod decimal;
mod dispatch;
mod effort;
mod experiment;
mod grid;
mod law;
mod pack;
mod record;
mod run;
mod setup;
mod simulation;
mod statistic;
mod stats;
mod summary;
mod sweep;
mod ultimate;

pub use batch::{AnyBatch, ERRORS_PER_RUN, RunDiverged, check_leader_torque};
pub use chunk::{CHUNK_FORMAT, ChunkError, SweepChunk};
pub use dispatch::Runner;
pub use effort::{Effort, TeamEffort};
pub use experiment::{Experiment, FinalState, RecordedRun};
pub use grid::{
    Axis, Cell, CellSummary, CellSummaryView, CellView, Grid, GridError, GridPlan, GridRow,
    GridSummary, GridView, MAX_GRID_CELLS, show_value,
};
pub use law::{LAW_PACK_AGENT_RUNS, Law, LawCommand, LawInput, LawSweepError};
pub use mms_core::Isa;
pub use pack::Lanes;
pub use record::{MasterTrajectory, Recorder, Trajectory};
pub use run::{RunOutcome, RunSettle, drive, step_until};
pub use setup::{MasterJerk, Setup};
pub use simulation::{AnySimulation, LeaderValues, Var};
pub use statistic::{EffortStat, StatKind, Statistic};
pub use stats::{SettleStats, settle_stats, survival_quantiles};
pub use summary::{
    DivergedRun, EffortSummary, EstimatorBoundSummary, IntervalSummary, LimitSummary,
    MetricSummary, Note, PerMetric, PerRun, PerRunEffort, PerRunUltimate, SetSyntax, Spread,
    Summary, Timing, UltimateSummary, first_difference,
};
pub use sweep::{SweepError, SweepOptions};
pub use ultimate::{UltimateBound, UltimateDetector};
