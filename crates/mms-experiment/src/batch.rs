//! R runs of one scenario stepped together behind an object-safe interface, [`AnyBatch`]:
//! what the Python `Batch` steps. Run r of a batch is, bit for bit, the run
//! [`Experiment::start_run`](crate::Experiment::start_run) gives for run r — the same
//! initial state, the same random imperfections.
//!
//! An ideal scenario's runs are carried in SIMD lanes ([`Batch`] packs of 8 by default, or
//! of the width [`Experiment::start_batch_in`](crate::Experiment::start_batch_in) is given;
//! a tail in packs of 4 or 1), an imperfect scenario's one [`AnySimulation`] each (they
//! carry their own random streams), and so a master arm's scenario's (each run's master can
//! be pushed on its own, [`AnyBatch::hold_leader_torques`]). The packs, or the runs, are independent of each other and stepped in
//! parallel over the current rayon pool; the results do not depend on the thread count.
//!
//! Arrays cross the interface row-major and run-major: a state array is R × n × m, the
//! errors R × 5 in the order of [`Errors::values`] (`mms_core::Metric::ALL`).

use crate::pack::{Lanes, filled};
use crate::simulation::{AnySimulation, Var};
use core::ops::Range;
use mms_core::{Batch, Diverged, Errors, Leader, Manipulator, Mask, Real, Vector};
use mms_scenario::InitialState;
use rayon::prelude::*;
use std::fmt::Debug;

/// The errors per run: five numbers, in the order of [`Errors::values`].
pub const ERRORS_PER_RUN: usize = 5;

/// A run of a batch whose state left the finite numbers.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunDiverged {
    /// The run (the `run` of `Simulation(scenario, seed, run)`, not its index in the batch).
    pub run: u64,
    /// The first instant with a non-finite state and its first such agent.
    pub diverged: Diverged<f64>,
}

/// R runs of one scenario stepped together: the core's two-phase step ([`AnyBatch::control`],
/// optionally the caller's torques, [`AnyBatch::advance`]) over the state (q, q̇, a) of
/// every run at the same t_k = k·h.
///
/// Divergence: a run whose state turns non-finite during a period is reported once, as the
/// `Err` of the step that saw it (the earliest such instant, then the lowest run); every run
/// has still advanced (the diverged one to its non-finite values), and a run that is already
/// non-finite is stepped on (its numbers stay non-finite) without being reported again,
/// until a write makes its state finite. [`AnyBatch::diverged`] tells which runs are.
pub trait AnyBatch: Send + Sync + Debug {
    /// The runs, in the order of every array.
    fn runs(&self) -> Range<u64>;
    /// Number of agents n.
    fn agents(&self) -> usize;
    /// Joints per agent m.
    fn joints(&self) -> usize;
    /// The period index k of every run's state.
    fn period(&self) -> u64;
    /// t_k.
    fn time(&self) -> f64;
    /// The dwell interval (formation piece) t_k belongs to.
    fn dwell_interval(&self) -> usize;
    /// Copies one array of every run (R × n × m) into `out`.
    fn read(&self, var: Var, out: &mut [f64]);
    /// Sets one array of every run (R × n × m). Writing q, q̇ or a invalidates the last law
    /// evaluation, as a new state does; writing τ after [`AnyBatch::control`] sets the
    /// torques the coming period holds.
    fn write(&mut self, var: Var, values: &[f64]);
    /// Sets the period index k (t = k·h) of every run, keeping the states.
    fn set_period(&mut self, k: u64);
    /// Phase 1: every agent's law at t_k in every run (torques into [`Var::Tau`]).
    fn control(&mut self);
    /// Phase 2: the plant over the period with the torques in [`Var::Tau`] held, the
    /// estimators by their law; the errors at t_{k+1} into `errors` (R × 5).
    fn advance(&mut self, errors: &mut [f64]) -> Result<(), RunDiverged>;
    /// `periods` periods under the built-in law; the errors at the end into `errors`
    /// (R × 5, left as they are when `periods` is 0). The first divergence among them is
    /// the `Err`, after all `periods` are done.
    fn step(&mut self, periods: u64, errors: &mut [f64]) -> Result<(), RunDiverged>;
    /// The five errors of every run's state (R × 5).
    fn errors(&self, out: &mut [f64]);
    /// Which runs' states are not finite (R).
    fn diverged(&self, out: &mut [bool]);
    /// Per run, the fraction of agent-periods so far whose torque the limit clipped (R;
    /// `None` without a torque limit).
    fn clip_fractions(&self, out: &mut [Option<f64>]);
    /// Holds a torque on each run's master arm over the coming period instead of its drive's
    /// (`torques` R × m; a run whose row is `None` keeps its drive). An error where the
    /// leader is no arm, or a row is not m finite numbers; then no run's master is changed.
    fn hold_leader_torques(&mut self, torques: &[Option<Vec<f64>>]) -> Result<(), String>;
}

/// A part of a batch: some consecutive runs, stepped together (a lane pack or one run).
pub(crate) trait Unit: Send + Sync + Debug {
    /// How many runs.
    fn len(&self) -> usize;
    fn period(&self) -> u64;
    fn time(&self) -> f64;
    fn dwell_interval(&self) -> usize;
    /// Its runs' array (len × n × m).
    fn read(&self, var: Var, out: &mut [f64]);
    /// Sets its runs' array (len × n × m).
    fn write(&mut self, var: Var, values: &[f64]);
    fn set_period(&mut self, k: u64);
    fn control(&mut self);
    /// One period: errors (len × 5) at its end, the first run (index in the unit) that
    /// turned non-finite.
    fn advance(&mut self, errors: &mut [f64]) -> Option<(usize, Diverged<f64>)>;
    /// `periods` periods under the built-in law, as [`Unit::advance`] (the earliest).
    fn step(&mut self, periods: u64, errors: &mut [f64]) -> Option<(usize, Diverged<f64>)>;
    /// Its runs' errors (len × 5).
    fn errors(&self, out: &mut [f64]);
    /// Which of its runs are not finite (len).
    fn diverged(&self, out: &mut [bool]);
    /// Its runs' clip fractions (len).
    fn clip_fractions(&self, out: &mut [Option<f64>]);
    /// Holds `torques[r]` on run r's master over the coming period, where given.
    fn hold_leader_torques(&mut self, torques: &[Option<Vec<f64>>]) -> Result<(), String>;
}

/// Copies lanes `0..out.len() / (n·M)` of per-agent lane vectors into run-major rows.
fn lanes_to_rows<T: Real, const M: usize>(rows: &[Vector<T, M>], out: &mut [f64]) {
    let per_run = rows.len() * M;
    for (lane, run) in out.chunks_exact_mut(per_run.max(1)).enumerate() {
        for (v, chunk) in rows.iter().zip(run.chunks_exact_mut(M)) {
            for (k, x) in chunk.iter_mut().enumerate() {
                *x = v[k].lane(lane);
            }
        }
    }
}

/// Sets lanes `0..values.len() / (n·M)` of per-agent lane vectors from run-major rows.
fn rows_to_lanes<T: Real, const M: usize>(values: &[f64], rows: &mut [Vector<T, M>]) {
    let per_run = rows.len() * M;
    for (lane, run) in values.chunks_exact(per_run.max(1)).enumerate() {
        for (v, chunk) in rows.iter_mut().zip(run.chunks_exact(M)) {
            for (k, x) in chunk.iter().enumerate() {
                v[k].set_lane(lane, *x);
            }
        }
    }
}

/// Five errors into a row.
fn put_errors(e: &Errors<f64>, out: &mut [f64]) {
    out.copy_from_slice(&e.values());
}

/// Up to `T::LANES` runs in the lanes of one [`Batch`]; lanes past the last run repeat it
/// and are never read.
#[derive(Clone, Debug)]
pub(crate) struct LanePack<T: Real, A, L, const M: usize> {
    batch: Batch<T, A, L, M>,
    /// One period of the batch (the arm's [`Batch::step`], maybe in the best instruction set).
    stepper: Stepper<T, A, L, M>,
    /// Per run: its state was finite at the last look.
    finite: Vec<bool>,
}

impl<T, A, L, const M: usize> LanePack<T, A, L, M>
where
    T: Real,
    A: Manipulator<T, M> + Clone + Send + Sync + Debug,
    L: Leader<f64, M> + Clone + Send + Sync + Debug,
{
    /// The runs starting from `initial` (1 to `T::LANES` of them) at t = 0.
    fn new(
        template: &Batch<T, A, L, M>,
        stepper: Stepper<T, A, L, M>,
        initial: &[InitialState],
    ) -> Self {
        let mut pack = LanePack {
            batch: filled(template, initial),
            stepper,
            finite: vec![true; initial.len()],
        };
        pack.look();
        pack
    }

    /// Re-reads which runs are finite.
    fn look(&mut self) {
        for lane in 0..self.finite.len() {
            self.finite[lane] = self.batch.first_diverged(lane).is_none();
        }
    }

    /// Takes in one period's results: the errors into `out`, the first run of the pack that
    /// was finite and is not now.
    #[inline(always)]
    fn take(
        &mut self,
        (errors, finite): (Errors<T>, T::Mask),
        out: &mut [f64],
    ) -> Option<(usize, Diverged<f64>)> {
        for (lane, row) in out.chunks_exact_mut(ERRORS_PER_RUN).enumerate() {
            put_errors(&errors.lane(lane), row);
        }
        if finite.all() {
            return None;
        }
        let mut first = None;
        for lane in 0..self.finite.len() {
            if self.finite[lane] && !finite.lane(lane) {
                self.finite[lane] = false;
                let agent = self.batch.first_diverged(lane).unwrap_or(0);
                let time = self.batch.time();
                first = first.or(Some((lane, Diverged { time, agent })));
            }
        }
        first
    }
}

impl<T, A, L, const M: usize> Unit for LanePack<T, A, L, M>
where
    T: Real,
    A: Manipulator<T, M> + Clone + Send + Sync + Debug,
    L: Leader<f64, M> + Clone + Send + Sync + Debug,
{
    fn len(&self) -> usize {
        self.finite.len()
    }
    fn period(&self) -> u64 {
        self.batch.period()
    }
    fn time(&self) -> f64 {
        self.batch.time()
    }
    fn dwell_interval(&self) -> usize {
        self.batch.network().dwell_interval(self.batch.period())
    }
    fn read(&self, var: Var, out: &mut [f64]) {
        let rows = match var {
            Var::Q => self.batch.q(),
            Var::Qd => self.batch.qd(),
            Var::A => self.batch.a(),
            Var::Tau => self.batch.tau(),
        };
        lanes_to_rows(rows, out);
    }
    fn write(&mut self, var: Var, values: &[f64]) {
        let rows = match var {
            Var::Tau => return rows_to_lanes(values, self.batch.tau_mut()),
            Var::Q => self.batch.state_mut().0,
            Var::Qd => self.batch.state_mut().1,
            Var::A => self.batch.state_mut().2,
        };
        rows_to_lanes(values, rows);
        self.look();
    }
    fn set_period(&mut self, k: u64) {
        self.batch.set_period(k);
    }
    fn control(&mut self) {
        self.batch.control();
    }
    fn advance(&mut self, errors: &mut [f64]) -> Option<(usize, Diverged<f64>)> {
        let out = self.batch.advance();
        self.take(out, errors)
    }
    fn step(&mut self, periods: u64, errors: &mut [f64]) -> Option<(usize, Diverged<f64>)> {
        let mut first = None;
        for _ in 0..periods {
            let out = (self.stepper)(&mut self.batch);
            first = first.or(self.take(out, errors));
        }
        first
    }
    fn errors(&self, out: &mut [f64]) {
        let errors = self.batch.errors();
        for (lane, row) in out.chunks_exact_mut(ERRORS_PER_RUN).enumerate() {
            put_errors(&errors.lane(lane), row);
        }
    }
    fn diverged(&self, out: &mut [bool]) {
        for (d, f) in out.iter_mut().zip(&self.finite) {
            *d = !f;
        }
    }
    fn clip_fractions(&self, out: &mut [Option<f64>]) {
        // Lane packs run ideal scenarios: no torque limit.
        out.fill(None);
    }
    fn hold_leader_torques(&mut self, torques: &[Option<Vec<f64>>]) -> Result<(), String> {
        // The runs of a pack share one leader; a master scenario's batch has no packs.
        match torques.iter().all(Option::is_none) {
            true => Ok(()),
            false => Err(crate::simulation::NOT_A_MASTER.to_owned()),
        }
    }
}

/// One run of its own (an imperfect scenario's, with its random streams).
#[derive(Debug)]
pub(crate) struct OneRun {
    sim: Box<dyn AnySimulation>,
    /// Its state was finite at the last look.
    finite: bool,
}

impl OneRun {
    pub(crate) fn new(sim: Box<dyn AnySimulation>) -> Self {
        let mut one = OneRun { sim, finite: true };
        one.look();
        one
    }

    fn look(&mut self) {
        self.finite = [Var::Q, Var::Qd, Var::A]
            .into_iter()
            .all(|var| self.sim.to_vec(var).iter().all(|x| x.is_finite()));
    }

    /// Takes in one period's result: the errors into `out`, the divergence if the run was
    /// finite before.
    fn take(
        &mut self,
        result: Result<Errors<f64>, Diverged<f64>>,
        out: &mut [f64],
    ) -> Option<(usize, Diverged<f64>)> {
        match result {
            Ok(e) => {
                put_errors(&e, out);
                None
            }
            Err(d) => {
                put_errors(&self.sim.errors(), out);
                let first = self.finite.then_some((0, d));
                self.finite = false;
                first
            }
        }
    }
}

impl Unit for OneRun {
    fn len(&self) -> usize {
        1
    }
    fn period(&self) -> u64 {
        self.sim.period()
    }
    fn time(&self) -> f64 {
        self.sim.time()
    }
    fn dwell_interval(&self) -> usize {
        self.sim.dwell_interval()
    }
    fn read(&self, var: Var, out: &mut [f64]) {
        self.sim.read(var, out);
    }
    fn write(&mut self, var: Var, values: &[f64]) {
        self.sim.write(var, values);
        if var != Var::Tau {
            self.look();
        }
    }
    fn set_period(&mut self, k: u64) {
        self.sim.set_period(k);
    }
    fn control(&mut self) {
        self.sim.control();
    }
    fn advance(&mut self, errors: &mut [f64]) -> Option<(usize, Diverged<f64>)> {
        let result = self.sim.advance();
        self.take(result, errors)
    }
    fn step(&mut self, periods: u64, errors: &mut [f64]) -> Option<(usize, Diverged<f64>)> {
        let mut first = None;
        for _ in 0..periods {
            let result = self.sim.step();
            first = first.or(self.take(result, errors));
        }
        first
    }
    fn errors(&self, out: &mut [f64]) {
        put_errors(&self.sim.errors(), out);
    }
    fn diverged(&self, out: &mut [bool]) {
        out[0] = !self.finite;
    }
    fn clip_fractions(&self, out: &mut [Option<f64>]) {
        out[0] = self.sim.clip_fraction();
    }
    fn hold_leader_torques(&mut self, torques: &[Option<Vec<f64>>]) -> Result<(), String> {
        match &torques[0] {
            Some(tau) => self.sim.hold_leader_torque(tau),
            None => Ok(()),
        }
    }
}

/// `tau` is m finite numbers: the reason it is not, after the field name, otherwise.
pub fn check_leader_torque(tau: &[f64], m: usize) -> Result<(), String> {
    if tau.len() != m {
        return Err(format!(
            ": expected {m} values (the master's joints), got {}",
            tau.len()
        ));
    }
    match tau.iter().position(|x| !x.is_finite()) {
        Some(j) => Err(format!("[{j}]: expected a finite number, got {}", tau[j])),
        None => Ok(()),
    }
}

/// One period of a batch.
pub(crate) type Stepper<T, A, L, const M: usize> =
    fn(&mut Batch<T, A, L, M>) -> (Errors<T>, <T as Real>::Mask);

/// A lane template and how to step it.
pub(crate) type PackTemplate<'a, T, A, L, const M: usize> =
    (&'a Batch<T, A, L, M>, Stepper<T, A, L, M>);

/// The packs of the runs starting from `initial`: `widest.count()` runs at a time, each
/// group in the narrowest pack that holds it (1 run alone, 2 to 4 in 4 lanes, 5 to 8 in 8),
/// so only the last pack may be partly used.
#[allow(clippy::type_complexity)]
pub(crate) fn lane_units<T4: Real, T8: Real, A1, A4, A8, L, const M: usize>(
    one: PackTemplate<'_, f64, A1, L, M>,
    four: PackTemplate<'_, T4, A4, L, M>,
    eight: PackTemplate<'_, T8, A8, L, M>,
    widest: Lanes,
    initial: &[InitialState],
) -> Vec<Box<dyn Unit>>
where
    A1: Manipulator<f64, M> + Clone + Send + Sync + Debug + 'static,
    A4: Manipulator<T4, M> + Clone + Send + Sync + Debug + 'static,
    A8: Manipulator<T8, M> + Clone + Send + Sync + Debug + 'static,
    L: Leader<f64, M> + Clone + Send + Sync + Debug + 'static,
{
    let mut units: Vec<Box<dyn Unit>> = Vec::new();
    let mut rest = initial;
    while !rest.is_empty() {
        let (head, tail) = rest.split_at(rest.len().min(widest.count()));
        units.push(match head.len() {
            1 => Box::new(LanePack::new(one.0, one.1, head)),
            2..=4 => Box::new(LanePack::new(four.0, four.1, head)),
            _ => Box::new(LanePack::new(eight.0, eight.1, head)),
        });
        rest = tail;
    }
    units
}

/// A batch made of units, in run order.
#[derive(Debug)]
pub(crate) struct Batched {
    runs: Range<u64>,
    agents: usize,
    joints: usize,
    units: Vec<Box<dyn Unit>>,
    /// The runs of each unit.
    lens: Vec<usize>,
}

/// A run-major buffer of `per_run` values a run cut into the parts of units of `lens` runs.
fn slabs<'a, X>(lens: &[usize], mut buffer: &'a mut [X], per_run: usize) -> Vec<&'a mut [X]> {
    let mut parts = Vec::with_capacity(lens.len());
    for len in lens {
        let (head, tail) = core::mem::take(&mut buffer).split_at_mut(len * per_run);
        parts.push(head);
        buffer = tail;
    }
    parts
}

impl Batched {
    /// The batch of `runs` whose units (in run order) hold them all.
    pub(crate) fn new(
        runs: Range<u64>,
        agents: usize,
        joints: usize,
        units: Vec<Box<dyn Unit>>,
    ) -> Self {
        debug_assert_eq!(
            units.iter().map(|u| u.len() as u64).sum::<u64>(),
            runs.end - runs.start
        );
        let lens = units.iter().map(|u| u.len()).collect();
        Batched {
            runs,
            agents,
            joints,
            units,
            lens,
        }
    }

    /// Runs `f` on every unit with its part of `errors`, in parallel when there are several;
    /// the earliest divergence (then the lowest run).
    fn each(
        &mut self,
        errors: &mut [f64],
        f: impl Fn(&mut dyn Unit, &mut [f64]) -> Option<(usize, Diverged<f64>)> + Sync,
    ) -> Result<(), RunDiverged> {
        let mut parts: Vec<_> = self
            .units
            .iter_mut()
            .zip(slabs(&self.lens, errors, ERRORS_PER_RUN))
            .collect();
        let found: Vec<Option<(usize, Diverged<f64>)>> = if parts.len() > 1 {
            parts
                .par_iter_mut()
                .map(|(u, e)| f(u.as_mut(), e))
                .collect()
        } else {
            parts.iter_mut().map(|(u, e)| f(u.as_mut(), e)).collect()
        };
        let mut first: Option<RunDiverged> = None;
        let mut start = self.runs.start;
        for (len, found) in self.lens.iter().zip(found) {
            if let Some((lane, diverged)) = found {
                let run = start + lane as u64;
                if first.is_none_or(|f| diverged.time < f.diverged.time) {
                    first = Some(RunDiverged { run, diverged });
                }
            }
            start += *len as u64;
        }
        first.map_or(Ok(()), Err)
    }

    /// Values a run of a state array.
    fn per_run(&self) -> usize {
        self.agents * self.joints
    }
}

impl AnyBatch for Batched {
    fn runs(&self) -> Range<u64> {
        self.runs.clone()
    }
    fn agents(&self) -> usize {
        self.agents
    }
    fn joints(&self) -> usize {
        self.joints
    }
    fn period(&self) -> u64 {
        self.units.first().map_or(0, |u| u.period())
    }
    fn time(&self) -> f64 {
        self.units.first().map_or(0.0, |u| u.time())
    }
    fn dwell_interval(&self) -> usize {
        self.units.first().map_or(0, |u| u.dwell_interval())
    }
    fn read(&self, var: Var, out: &mut [f64]) {
        for (unit, part) in self
            .units
            .iter()
            .zip(slabs(&self.lens, out, self.per_run()))
        {
            unit.read(var, part);
        }
    }
    fn write(&mut self, var: Var, values: &[f64]) {
        let mut offset = 0;
        for unit in &mut self.units {
            let len = unit.len() * self.agents * self.joints;
            unit.write(var, &values[offset..offset + len]);
            offset += len;
        }
    }
    fn set_period(&mut self, k: u64) {
        for unit in &mut self.units {
            unit.set_period(k);
        }
    }
    fn control(&mut self) {
        if self.units.len() > 1 {
            self.units.par_iter_mut().for_each(|u| u.control());
        } else {
            self.units.iter_mut().for_each(|u| u.control());
        }
    }
    fn advance(&mut self, errors: &mut [f64]) -> Result<(), RunDiverged> {
        self.each(errors, |u, e| u.advance(e))
    }
    fn step(&mut self, periods: u64, errors: &mut [f64]) -> Result<(), RunDiverged> {
        self.each(errors, |u, e| u.step(periods, e))
    }
    fn errors(&self, out: &mut [f64]) {
        for (unit, part) in self
            .units
            .iter()
            .zip(slabs(&self.lens, out, ERRORS_PER_RUN))
        {
            unit.errors(part);
        }
    }
    fn diverged(&self, out: &mut [bool]) {
        for (unit, part) in self.units.iter().zip(slabs(&self.lens, out, 1)) {
            unit.diverged(part);
        }
    }
    fn clip_fractions(&self, out: &mut [Option<f64>]) {
        for (unit, part) in self.units.iter().zip(slabs(&self.lens, out, 1)) {
            unit.clip_fractions(part);
        }
    }
    fn hold_leader_torques(&mut self, torques: &[Option<Vec<f64>>]) -> Result<(), String> {
        if torques.len() != self.lens.iter().sum::<usize>() {
            return Err(format!(
                "leader_torque: expected {} rows (the runs), got {}",
                self.lens.iter().sum::<usize>(),
                torques.len()
            ));
        }
        // Checked for every run first, so that an error changes no master.
        for (r, tau) in torques.iter().enumerate() {
            if let Some(tau) = tau {
                check_leader_torque(tau, self.joints)
                    .map_err(|e| format!("leader_torque[{r}]{e}"))?;
            }
        }
        let mut offset = 0;
        for unit in &mut self.units {
            unit.hold_leader_torques(&torques[offset..offset + unit.len()])?;
            offset += unit.len();
        }
        Ok(())
    }
}
