//! A sweep under a control law from outside mms (a Python callable, say): the sweep's runs,
//! seeds and statistics, with the torques of every period chosen by the caller's law.
//!
//! The runs go in packs of R consecutive runs, each an [`AnyBatch`]. At every sampling
//! instant t_k the built-in law is evaluated first (its torques and estimator updates are
//! what the caller's law starts from, and may keep), then the caller's law is called once for
//! the whole pack, then the plant advances with the torques it chose. Every run is watched as
//! a built-in sweep watches it ([`RunMonitor`], [`EffortMeter`], as [`drive`](crate::drive)
//! does), so a law that returns the built-in torques gives the built-in sweep's summary
//! exactly.

use crate::batch::{AnyBatch, ERRORS_PER_RUN};
use crate::chunk::{resolve_threads, sweep_pool};
use crate::effort::EffortMeter;
use crate::experiment::Experiment;
use crate::pack::Lanes;
use crate::run::{RunMonitor, RunOutcome, cancelled};
use crate::simulation::{AnySimulation, Var};
use crate::summary::{Summary, Timing};
use crate::sweep::{SweepError, SweepOptions};
use core::fmt::{Debug, Display};
use core::ops::Range;
use core::sync::atomic::AtomicBool;
use mms_core::{Diverged, Errors};
use rayon::prelude::*;
use std::time::Instant;

/// A law is called for at most this many agent-runs (R · n) at once: the runs of a sweep
/// go in packs of `LAW_PACK_AGENT_RUNS / n` runs (at least one), so that the arrays a call
/// sees stay a few megabytes whatever the sweep's size.
pub const LAW_PACK_AGENT_RUNS: usize = 1 << 16;

/// Runs watched per task of the pool after each period (a run's bookkeeping is about a
/// hundred nanoseconds).
const WATCH_RUNS_PER_TASK: usize = 64;

/// What a law outside mms sees at one sampling instant t_k of a pack of R runs. Every array
/// is run-major, R × n × m.
#[derive(Debug)]
pub struct LawInput<'a> {
    /// k.
    pub period: u64,
    /// t_k = k·h.
    pub time: f64,
    /// The pack's runs (run indices of the sweep), in the order of every array.
    pub runs: Range<u64>,
    /// The pack at t_k, after the built-in law: [`AnyBatch::read`] gives every run's q, q̇
    /// and a ([`Var::Q`], [`Var::Qd`], [`Var::A`]) and the built-in law's torques
    /// ([`Var::Tau`]).
    pub batch: &'a dyn AnyBatch,
    /// Per run: its state left the finite numbers at an earlier instant. Its torques are not
    /// looked at, and its outcome is already fixed.
    pub diverged: &'a [bool],
    /// A run of the scenario at t_k, for what every run shares: the formation in force
    /// ([`AnySimulation::formation_at`]), the graph ([`AnySimulation::topology`]) and the
    /// leader ([`AnySimulation::leader_at`]).
    pub shared: &'a dyn AnySimulation,
}

/// A law's answer at t_k.
#[derive(Clone, Debug, PartialEq)]
pub struct LawCommand {
    /// The torques τ_i held over [t_k, t_{k+1}), R × n × m. On entry, the built-in law's.
    pub torque: Vec<f64>,
    /// The estimates a_i at t_{k+1}, R × n × m; `None` (on entry) leaves them to the
    /// built-in estimator.
    pub estimate: Option<Vec<f64>>,
}

/// Why a sweep under an outside law produced no summary.
#[derive(Debug, thiserror::Error)]
pub enum LawSweepError<E: Debug + Display> {
    /// What stops any sweep (no runs, no thread pool, cancelled).
    #[error(transparent)]
    Sweep(#[from] SweepError),
    /// The law itself failed.
    #[error("the law failed at period {period} (t = {time} s) of runs {}..{}: {error}", runs.start, runs.end)]
    Law {
        /// The pack's runs.
        runs: Range<u64>,
        /// k.
        period: u64,
        /// t_k.
        time: f64,
        /// The law's error.
        error: E,
    },
    /// The law's answer has the wrong number of values.
    #[error(
        "the law's {what} at period {period} (t = {time} s) has {found} values, expected {expected} (runs × agents × joints)"
    )]
    Length {
        /// `torque` or `estimate`.
        what: &'static str,
        /// k.
        period: u64,
        /// t_k.
        time: f64,
        /// Values given.
        found: usize,
        /// R · n · m.
        expected: usize,
    },
    /// The law gave a value that is not a finite number for a run that has not diverged.
    #[error(
        "the law's {what} of run {run}, agent {agent}, joint {joint} at period {period} (t = {time} s) is {value}: expected a finite number"
    )]
    NotFinite {
        /// `torque` or `estimate`.
        what: &'static str,
        /// The run (its index in the sweep).
        run: u64,
        /// k.
        period: u64,
        /// t_k.
        time: f64,
        /// i.
        agent: usize,
        /// j.
        joint: usize,
        /// The value.
        value: f64,
    },
}

/// The law called each period, given what it sees and the built-in law's command to change.
pub type Law<'l, E> = dyn FnMut(&LawInput<'_>, &mut LawCommand) -> Result<(), E> + 'l;

impl Experiment {
    /// The sweep of [`Experiment::sweep`] (the same runs, initial states, imperfections and
    /// summary) with every period's torques chosen by `law`, called once per period per pack
    /// of runs ([`LAW_PACK_AGENT_RUNS`]) on this thread; the packs' own work runs on
    /// `options.threads`. `progress` is called once per finished run; `cancel` is looked
    /// at every 1024 periods. T_f in the summary stays the built-in law's bound, for
    /// comparison.
    pub fn sweep_law<E: Debug + Display>(
        &self,
        options: SweepOptions,
        law: &mut Law<'_, E>,
        progress: &dyn Fn(),
        cancel: &AtomicBool,
    ) -> Result<Summary, LawSweepError<E>> {
        let setup = self.setup();
        let runs = options.runs.unwrap_or(setup.default_runs);
        let seed = options.seed.unwrap_or(setup.default_seed);
        if runs == 0 {
            return Err(SweepError::NoRuns.into());
        }
        let threads = resolve_threads(options.threads);
        let pool = sweep_pool(threads)?;
        let lanes = options
            .lanes
            .unwrap_or_else(Lanes::default_for_this_machine);
        let start = Instant::now();
        let pack = (LAW_PACK_AGENT_RUNS / setup.agents.max(1)).max(1) as u64;
        let mut outcomes = Vec::with_capacity(usize::try_from(runs).unwrap_or(0));
        let mut first = 0;
        while first < runs {
            let stop = first.saturating_add(pack).min(runs);
            let pack = LawPack::new(self, seed, first..stop, lanes);
            outcomes.extend(pack.run(&pool, law, cancel)?);
            (first..stop).for_each(|_| progress());
            first = stop;
        }
        let wall = start.elapsed().as_secs_f64();
        let timing = Timing::new(setup, runs, wall, threads, self.runs_in(lanes));
        Ok(self.summarize([self.chunk_of(seed, outcomes)], timing)?)
    }
}

/// One pack of runs stepped under an outside law.
struct LawPack<'e> {
    experiment: &'e Experiment,
    runs: Range<u64>,
    batch: Box<dyn AnyBatch>,
    /// Run `runs.start`, kept at the pack's instant for what every run shares.
    shared: Box<dyn AnySimulation>,
    /// T_f of each run's initial estimates.
    bounds: Vec<Option<f64>>,
}

impl<'e> LawPack<'e> {
    fn new(experiment: &'e Experiment, seed: u64, runs: Range<u64>, lanes: Lanes) -> Self {
        let bounds = runs
            .clone()
            .map(|run| {
                let initial = experiment.scenario().initial_state(seed, run);
                experiment.estimator_bound(&initial.a)
            })
            .collect();
        LawPack {
            experiment,
            batch: experiment.start_batch_in(seed, runs.clone(), lanes),
            shared: experiment.start_run(seed, runs.start),
            runs,
            bounds,
        }
    }

    /// Steps the pack to the end of the horizon; the outcome of every run, in order.
    fn run<E: Debug + Display>(
        mut self,
        pool: &rayon::ThreadPool,
        law: &mut Law<'_, E>,
        cancel: &AtomicBool,
    ) -> Result<Vec<RunOutcome>, LawSweepError<E>> {
        let setup = self.experiment.setup();
        let (n, m) = (setup.agents, setup.joints);
        let per_run = n * m;
        let count = self.bounds.len();
        let mut monitors: Vec<RunMonitor<'_>> =
            (0..count).map(|_| RunMonitor::new(setup)).collect();
        let mut meters: Vec<EffortMeter<f64>> = (0..count).map(|_| EffortMeter::new(n)).collect();
        let limits = setup.position_limits.is_some();
        // Only a torque limit makes the torques the plants received differ from the law's.
        let clipped = self
            .experiment
            .scenario()
            .imperfections
            .as_ref()
            .is_some_and(|i| i.torque_limit.is_some());
        let mut diverged = vec![false; count];
        let mut now = vec![false; count];
        let mut command = LawCommand {
            torque: vec![0.0; count * per_run],
            estimate: None,
        };
        let mut errors = vec![0.0; count * ERRORS_PER_RUN];
        let mut q = vec![0.0; count * per_run];
        let mut builtin = vec![0.0; count * per_run];
        // Where a run newly diverged: its first non-finite agent, and its clip fraction then
        // (a diverged run is stepped on with its pack, but its outcome is fixed, as `drive`
        // fixes it by stopping).
        let mut first_bad = vec![0usize; count];
        let mut clip_at_divergence: Vec<Option<Option<f64>>> = vec![None; count];
        let mut clips = vec![None; count];
        while self.batch.period() < setup.periods {
            let (k, t) = (self.batch.period(), self.batch.time());
            if cancelled(k, cancel) {
                return Err(SweepError::Cancelled.into());
            }
            // The period [t_k, t_k+1) belongs to the dwell interval of t_k, for its effort.
            let period_interval = self.batch.dwell_interval();
            let batch = self.batch.as_mut();
            pool.install(|| batch.control());
            batch.read(Var::Tau, &mut builtin);
            command.torque.copy_from_slice(&builtin);
            command.estimate = None;
            self.shared.set_period(k);
            let input = LawInput {
                period: k,
                time: t,
                runs: self.runs.clone(),
                batch: &*batch,
                diverged: &diverged,
                shared: self.shared.as_ref(),
            };
            law(&input, &mut command).map_err(|error| LawSweepError::Law {
                runs: self.runs.clone(),
                period: k,
                time: t,
                error,
            })?;
            let at = Checked {
                first: self.runs.start,
                agents: n,
                joints: m,
                diverged: &diverged,
                period: k,
                time: t,
            };
            // A torque the built-in law gave itself is kept whatever it is: a run about to
            // diverge under the built-in law may get an infinite torque first.
            at.check(&command.torque, "torque", Some(&builtin))?;
            if let Some(estimate) = &command.estimate {
                at.check(estimate, "estimate", None)?;
            }
            batch.write(Var::Tau, &command.torque);
            // Which runs diverged is read below, all of them, not only the first.
            let _ = pool.install(|| batch.advance(&mut errors));
            if let Some(estimate) = &mut command.estimate {
                // A diverged run keeps its own (non-finite) estimates.
                batch.read(Var::A, &mut q);
                for (r, _) in diverged.iter().enumerate().filter(|(_, d)| **d) {
                    let rows = r * per_run..(r + 1) * per_run;
                    estimate[rows.clone()].copy_from_slice(&q[rows]);
                }
                batch.write(Var::A, estimate);
                batch.errors(&mut errors);
            }
            batch.diverged(&mut now);
            if clipped {
                // The torques the plants received.
                batch.read(Var::Tau, &mut command.torque);
            }
            if limits {
                batch.read(Var::Q, &mut q);
            }
            let (t, interval) = (batch.time(), batch.dwell_interval());
            let is_fresh = |r: &usize| now[*r] && !diverged[*r];
            if (0..count).any(|r| is_fresh(&r)) {
                let states = [Var::Q, Var::Qd, Var::A].map(|var| {
                    let mut values = vec![0.0; count * per_run];
                    batch.read(var, &mut values);
                    values
                });
                batch.clip_fractions(&mut clips);
                for r in (0..count).filter(is_fresh) {
                    first_bad[r] = first_non_finite_agent(&states, r, n, m);
                    clip_at_divergence[r] = Some(clips[r]);
                }
            }
            let (torque, q, errors, first_bad) = (&command.torque, &q, &errors, &first_bad);
            // Each run's bookkeeping is its own: the runs are watched in parallel.
            let watch = |r: usize,
                         (monitor, meter): (&mut RunMonitor<'_>, &mut EffortMeter<f64>),
                         diverged: &mut bool| {
                if *diverged {
                    return;
                }
                if now[r] {
                    *diverged = true;
                    let agent = first_bad[r];
                    monitor.diverge(Diverged { time: t, agent });
                    return;
                }
                let rows = r * per_run..(r + 1) * per_run;
                let tau = torque[rows.clone()].chunks(m.max(1));
                meter.observe(period_interval, tau, core::slice::from_mut(monitor));
                let e = &errors[r * ERRORS_PER_RUN..(r + 1) * ERRORS_PER_RUN];
                let e = Errors::from_values(e.try_into().expect("5 errors per run"));
                monitor.observe(interval, t, &e);
                if limits {
                    monitor.observe_positions(interval, q[rows].iter().copied());
                }
            };
            pool.install(|| {
                monitors
                    .par_iter_mut()
                    .zip(meters.par_iter_mut())
                    .zip(diverged.par_iter_mut())
                    .with_min_len(WATCH_RUNS_PER_TASK)
                    .enumerate()
                    .for_each(|(r, (run, d))| watch(r, run, d));
            });
            if diverged.iter().all(|d| *d) {
                break;
            }
        }
        self.batch.clip_fractions(&mut clips);
        for (clip, fixed) in clips.iter_mut().zip(clip_at_divergence) {
            if let Some(at_divergence) = fixed {
                *clip = at_divergence;
            }
        }
        Ok(self
            .runs
            .clone()
            .zip(monitors.into_iter().zip(meters))
            .zip(self.bounds.iter().zip(clips))
            .map(|((run, (mut monitor, mut meter)), (bound, clip))| {
                meter.finish(core::slice::from_mut(&mut monitor));
                RunOutcome::new(run, monitor.finish(), *bound, clip)
            })
            .collect())
    }
}

/// What a law's answer at t_k is checked against.
struct Checked<'a> {
    /// The pack's first run.
    first: u64,
    agents: usize,
    joints: usize,
    /// Per run of the pack, whether it diverged before t_k.
    diverged: &'a [bool],
    period: u64,
    time: f64,
}

impl Checked<'_> {
    /// `values` (R × n × m) has the right length and is finite in every run that has not
    /// diverged, or is, bit for bit, the built-in law's value `builtin` there.
    fn check<E: Debug + Display>(
        &self,
        values: &[f64],
        what: &'static str,
        builtin: Option<&[f64]>,
    ) -> Result<(), LawSweepError<E>> {
        let (n, m) = (self.agents, self.joints);
        let per_run = (n * m).max(1);
        let expected = self.diverged.len() * n * m;
        if values.len() != expected {
            return Err(LawSweepError::Length {
                what,
                period: self.period,
                time: self.time,
                found: values.len(),
                expected,
            });
        }
        let bad = values.iter().enumerate().find(|&(i, x)| {
            !x.is_finite()
                && !self.diverged[i / per_run]
                && builtin.is_none_or(|b| b[i].to_bits() != x.to_bits())
        });
        match bad {
            None => Ok(()),
            Some((i, &value)) => Err(LawSweepError::NotFinite {
                what,
                run: self.first + (i / per_run) as u64,
                period: self.period,
                time: self.time,
                agent: i / m.max(1) % n.max(1),
                joint: i % m.max(1),
                value,
            }),
        }
    }
}

/// The first agent of run `r` (its index in the pack) whose q, q̇ or a (`states`, each
/// R × n × m) is not finite, as the core reports a divergence.
fn first_non_finite_agent(states: &[Vec<f64>; 3], r: usize, n: usize, m: usize) -> usize {
    let rows = r * n * m..(r + 1) * n * m;
    (0..n)
        .find(|&i| {
            states.iter().any(|values| {
                values[rows.clone()][i * m..(i + 1) * m]
                    .iter()
                    .any(|x| !x.is_finite())
            })
        })
        .unwrap_or(0)
}
