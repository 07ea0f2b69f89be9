//! The parallel Monte-Carlo sweep: runs spread over a rayon pool of the sweep's own, every
//! run borrowing the experiment's one set-up.

use crate::experiment::Experiment;
use crate::pack::Lanes;
use crate::run::RunOutcome;
use crate::summary::{Summary, Timing};
use rayon::prelude::*;
use std::num::NonZeroUsize;
use std::sync::atomic::{AtomicBool, Ordering};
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
    /// `runs` was 0.
    #[error("runs: must be >= 1, got 0")]
    NoRuns,
}

impl Experiment {
    /// Runs the sweep on its own rayon pool (never the global one, so it is safe after a
    /// fork). `progress` is called once per finished run; setting `cancel` stops the sweep
    /// (runs in flight stop within 1024 periods).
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
        let threads = options
            .threads
            .or_else(|| std::thread::available_parallelism().ok())
            .map_or(1, NonZeroUsize::get);
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .thread_name(|i| format!("mms-sweep-{i}"))
            .build()
            .map_err(|e| SweepError::ThreadPool {
                threads,
                message: e.to_string(),
            })?;
        let lanes = options
            .lanes
            .unwrap_or_else(Lanes::default_for_this_machine);
        let width = lanes.count() as u64;
        let start = Instant::now();
        // Pack p holds runs p·w .. (p + 1)·w; packs are spread over the pool and come back
        // in order, so the summary does not depend on the width or the thread count.
        let packs: Vec<Option<Vec<RunOutcome>>> = pool.install(|| {
            (0..runs.div_ceil(width))
                .into_par_iter()
                .map(|p| {
                    if cancel.load(Ordering::Relaxed) {
                        return None;
                    }
                    let first = p * width;
                    let out =
                        self.run_pack(seed, first..(first + width).min(runs), lanes, cancel)?;
                    out.iter().for_each(|_| progress());
                    Some(out)
                })
                .collect()
        });
        let wall = start.elapsed().as_secs_f64();
        let outcomes: Vec<RunOutcome> = packs
            .into_iter()
            .collect::<Option<Vec<_>>>()
            .ok_or(SweepError::Cancelled)?
            .into_iter()
            .flatten()
            .collect();
        let agent_steps = runs as f64 * setup.periods as f64 * setup.agents as f64;
        let timing = Timing {
            wall_seconds: wall,
            runs_per_second: runs as f64 / wall.max(1e-12),
            ns_per_agent_step: wall * 1e9 / agent_steps.max(1.0),
            threads,
            lanes: lanes.count(),
            isa: crate::Isa::detect().name(),
        };
        Ok(Summary::new(setup, seed, &outcomes, timing))
    }
}
