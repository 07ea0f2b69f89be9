//! Runs in SIMD lanes: a pack of 4 or 8 consecutive runs of a sweep stepped together in one
//! [`Batch`], lane r carrying run k + r, each lane with its own settle detection and
//! ultimate bounds. A lane computes exactly what its run computes alone, so a sweep's
//! summary is the same for every lane width and thread count.

use crate::effort::EffortMeter;
use crate::run::{RunMonitor, RunSettle, cancelled};
use crate::setup::Setup;
use core::sync::atomic::AtomicBool;
use mms_core::{Batch, Diverged, Errors, Leader, Manipulator, Mask, Real, Vector};
use mms_scenario::{InitialState, vectors};
use rayon::prelude::*;

/// How many runs a sweep steps together.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Lanes {
    /// One run at a time (the scalar kernels).
    One,
    /// Four runs per pack.
    Four,
    /// Eight runs per pack.
    Eight,
}

impl Lanes {
    /// The lane count: 1, 4 or 8.
    pub fn count(self) -> usize {
        match self {
            Lanes::One => 1,
            Lanes::Four => 4,
            Lanes::Eight => 8,
        }
    }

    /// The width of a count, `None` unless it is 1, 4 or 8.
    pub fn from_count(count: usize) -> Option<Lanes> {
        match count {
            1 => Some(Lanes::One),
            4 => Some(Lanes::Four),
            8 => Some(Lanes::Eight),
            _ => None,
        }
    }

    /// The default: 8 lanes (four AVX2 or two AVX-512 registers' worth, which keeps
    /// enough independent work in flight on either).
    pub fn default_for_this_machine() -> Lanes {
        Lanes::Eight
    }
}

/// Steps the runs whose initial states are `initial` (at most `T::LANES` of them) together
/// from a copy of `template` to the end of the horizon. A lane that leaves the finite
/// numbers is recorded as diverged and parked at a finite state, so that it costs no more
/// than the others and disturbs none. `None` once `cancel` is set.
#[inline(always)]
pub(crate) fn run_pack<T, A, L, const M: usize>(
    template: &Batch<T, A, L, M>,
    setup: &Setup,
    initial: &[InitialState],
    cancel: &AtomicBool,
    step: impl Fn(&mut Batch<T, A, L, M>) -> (Errors<T>, T::Mask),
) -> Option<Vec<RunSettle>>
where
    T: Real,
    A: Manipulator<T, M> + Clone,
    L: Leader<f64, M> + Clone,
{
    if initial.is_empty() {
        return None;
    }
    let mut batch = filled(template, initial);
    let parked = vec![Vector::<f64, M>::zeros(); batch.agents()];
    let mut monitors: Vec<RunMonitor<'_>> =
        initial.iter().map(|_| RunMonitor::new(setup)).collect();
    let mut effort = EffortMeter::<T>::new(batch.agents());
    // The dwell interval of t_k: the period's, for its effort.
    let mut period_interval = batch.network().dwell_interval(batch.period());
    while batch.period() < setup.periods {
        if cancelled(batch.period(), cancel) {
            return None;
        }
        let (errors, finite) = step(&mut batch);
        let tau = batch.tau().iter().map(|v| v.as_slice());
        effort.observe(period_interval, tau, &mut monitors);
        let t = batch.time();
        let interval = batch.network().dwell_interval(batch.period());
        period_interval = interval;
        for (lane, monitor) in monitors.iter_mut().enumerate() {
            if monitor.diverged() {
                continue;
            }
            if finite.lane(lane) {
                monitor.observe(interval, t, &errors.lane(lane));
                if monitor.position_limits().is_some() {
                    let q = batch
                        .q()
                        .iter()
                        .flat_map(|v| v.iter().map(|x| x.lane(lane)));
                    monitor.observe_positions(interval, q);
                }
            } else {
                let agent = batch.first_diverged(lane).unwrap_or(0);
                monitor.diverge(Diverged { time: t, agent });
            }
        }
        if !finite.all() {
            if monitors.iter().all(RunMonitor::diverged) {
                break;
            }
            for lane in 0..T::LANES {
                if !finite.lane(lane) {
                    batch.set_lane(lane, &parked, &parked, &parked);
                }
            }
        }
    }
    effort.finish(&mut monitors);
    Some(monitors.into_iter().map(RunMonitor::finish).collect())
}

/// A copy of `template` whose lane r starts from `initial[r]` (1 to `T::LANES` runs); lanes
/// past the last run repeat it, and their results are to be dropped.
pub(crate) fn filled<T, A, L, const M: usize>(
    template: &Batch<T, A, L, M>,
    initial: &[InitialState],
) -> Batch<T, A, L, M>
where
    T: Real,
    A: Manipulator<T, M> + Clone,
    L: Leader<f64, M> + Clone,
{
    let mut batch = template.clone();
    let last = initial.len() - 1;
    for lane in 0..T::LANES {
        let init = &initial[lane.min(last)];
        batch.set_lane(
            lane,
            &vectors::<M>(&init.q),
            &vectors::<M>(&init.qd),
            &vectors::<M>(&init.a),
        );
    }
    batch
}

/// Teams at least this large run one run across all the pool's threads when a pack has
/// fewer runs than threads (the agents split per period).
pub(crate) const SPLIT_AGENTS: usize = 512;

/// One period of a one-run batch with its agents split over the current rayon pool: the
/// laws of disjoint ranges of agents, then their plants, each range on any thread. Agents
/// do not depend on each other within a phase, so the results are those of one thread.
#[inline(always)]
pub(crate) fn split_step<A, L, const M: usize>(
    batch: &mut Batch<f64, A, L, M>,
) -> (Errors<f64>, bool)
where
    A: Manipulator<f64, M> + Sync,
    L: Leader<f64, M> + Sync,
{
    let part = batch
        .agents()
        .div_ceil(4 * rayon::current_num_threads())
        .max(64);
    batch.step_split(
        |net, k, (q, qd, a), commands| {
            commands
                .par_chunks_mut(part)
                .enumerate()
                .for_each(|(c, cmds)| net.ideal_commands_of(k, c * part, q, qd, a, cmds));
        },
        |net, (q, qd, tau), commands| {
            q.par_chunks_mut(part)
                .zip(qd.par_chunks_mut(part))
                .enumerate()
                .for_each(|(c, (qc, qdc))| {
                    let first = c * part;
                    net.advance_plant_of(first, qc, qdc, &tau[first..], &commands[first..]);
                });
        },
    )
}
