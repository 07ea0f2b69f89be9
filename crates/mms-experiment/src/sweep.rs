//! The parallel Monte-Carlo sweep: runs spread over a rayon pool of the sweep's own, every
//! run borrowing the experiment's one set-up; one chunk of every run (`chunk.rs`),
//! summarised.

use crate::chunk::resolve_threads;
use crate::experiment::Experiment;
use crate::pack::Lanes;
use crate::summary::{Summary, Timing};
use std::num::NonZeroUsize;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

/// Overrides of the scenario's `sweep` block and the thread count.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SweepOptions {
    /// Number of runs (default: `sweep.runs`).
    pub runs: Option<u64>,
    /// Seed (default: `sweep.seed`).
    pub seed: Option<u64>,
    /// Worker threads (default: the machine's available parallelism).
    pub threads: Option<NonZeroUsize>,
    /// Runs stepped together in SIMD lanes (default: [`Lanes::default_for_this_machine`]).
    /// The summary is the same for every width.
    pub lanes: Option<Lanes>,
}

/// Why a sweep produced no summary.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SweepError {
    /// `cancel` was set (Ctrl-C).
    #[error("sweep cancelled")]
    Cancelled,
    /// The worker pool could not be started.
    #[error("cannot start {threads} worker threads: {message}")]
    ThreadPool {
        /// Threads asked for.
        threads: usize,
        /// The pool's error.
        message: String,
    },
    /// `runs` was 0 (or no chunk was given to summarise).
    #[error("runs: must be >= 1, got 0")]
    NoRuns,
    /// The outcomes to summarise lack run `run` of 0..N.
    #[error(
        "run {run} is missing from the outcomes to summarise (they must be runs 0..{runs}, each once)"
    )]
    MissingRun {
        /// The first run index missing.
        run: u64,
        /// How many outcomes there are.
        runs: u64,
    },
    /// The outcomes to summarise hold run `run` twice.
    #[error("run {run} is twice in the outcomes to summarise")]
    DuplicateRun {
        /// The run index.
        run: u64,
    },
    /// A chunk computed with another seed or for another scenario.
    #[error("a chunk of another sweep: {what} {found} instead of {want}{note}")]
    ForeignChunk {
        /// What differs: `seed`, or `scenario fingerprint`
        /// ([`Scenario::fingerprint`](mms_scenario::Scenario::fingerprint)).
        what: &'static str,
        /// The chunk's.
        found: String,
        /// This sweep's.
        want: String,
        /// More on the difference (empty, or starting with a space).
        note: String,
    },
}

impl Experiment {
    /// Runs the sweep: one [`Experiment::sweep_chunk`] of every run, summarised by
    /// [`Experiment::summarize`] (the path a sweep cut into chunks takes too). `progress` is
    /// called once per finished run; setting `cancel` stops the sweep (runs in flight stop
    /// within 1024 periods).
    pub fn sweep(
        &self,
        options: SweepOptions,
        progress: &(dyn Fn() + Sync),
        cancel: &AtomicBool,
    ) -> Result<Summary, SweepError> {
        let setup = self.setup();
        let runs = options.runs.unwrap_or(setup.default_runs);
        let seed = options.seed.unwrap_or(setup.default_seed);
        if runs == 0 {
            return Err(SweepError::NoRuns);
        }
        let threads = resolve_threads(options.threads);
        let start = Instant::now();
        let lanes = options
            .lanes
            .unwrap_or_else(Lanes::default_for_this_machine);
        let chunk = self.sweep_chunk(
            seed,
            0..runs,
            NonZeroUsize::new(threads),
            Some(lanes),
            progress,
            cancel,
        )?;
        let wall = start.elapsed().as_secs_f64();
        let timing = Timing::new(setup, runs, wall, threads, self.runs_in(lanes));
        self.summarize([chunk], timing)
    }
}
