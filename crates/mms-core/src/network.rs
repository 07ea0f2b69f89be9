//! The whole network stepped in sampled data (docs/model.md#sampled-data-stepping): at t_k = k·h every agent measures
//! and computes τ_i and its estimator update from the state at t_k; τ is held over
//! [t_k, t_{k+1}) while each arm is integrated; the estimator advances once per period.
//!
//! Everything here is borrowed: the step reads the problem from slices and writes the state
//! into caller-owned buffers, and allocates nothing.

use crate::Vector;
use crate::controller::{
    AgentCommand, AgentMeasurement, ControlLaw, Neighbor, PinnedLeader, agent_command,
};
use crate::formation::FormationSchedule;
use crate::integrator::{Integrator, integrate_held_torque_from};
#[cfg(feature = "alloc")]
use crate::kernels::Record;
use crate::kernels::{Commands, Plant};
use crate::lanes::{Mask, Real, splat_vector};
use crate::leader::{Leader, LeaderState};
use crate::metrics::{Errors, record_errors};
use crate::model::Manipulator;
use crate::topology::TopologySchedule;
use nalgebra::RealField;

/// Time stepping: period h, plant sub-steps per period, plant integrator, horizon.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stepping<T> {
    /// Sampling period h (s).
    pub dt: T,
    /// Equal plant sub-steps per period (≥ 1).
    pub substeps: u32,
    /// Plant integrator.
    pub integrator: Integrator,
    /// Simulated horizon (s): `periods()` = round(duration / dt).
    pub duration: T,
}

impl<T: RealField + Copy> Stepping<T> {
    /// t_k = k·h, by multiplication (never by accumulation).
    #[inline]
    pub fn time(&self, k: u64) -> T {
        nalgebra::convert::<f64, T>(k as f64) * self.dt
    }

    /// The number of periods of the horizon, round(duration / dt).
    pub fn periods(&self) -> u64 {
        let p = (self.duration / self.dt).round();
        nalgebra::try_convert::<T, f64>(p).map_or(0, |p| if p > 0.0 { p as u64 } else { 0 })
    }
}

/// A run left the finite numbers: the first agent with a non-finite q, q̇ or a, and when.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Diverged<T> {
    /// The recorded instant at which the state was first non-finite.
    pub time: T,
    /// The first such agent (0-based).
    pub agent: usize,
}

/// The network problem, borrowed: one model per agent, the leader, the graph and formation
/// schedules, the law and the time stepping. The states it steps are of type `T` (`f64`, or
/// a lane vector carrying several runs); the schedules, the gains and time are `f64`, the
/// same in every lane.
#[derive(Debug)]
pub struct Network<'a, T, A, L, const M: usize> {
    /// Agent i's arm.
    pub models: &'a [A],
    /// The leader.
    pub leader: &'a L,
    /// Graphs and pinning over time.
    pub topology: TopologySchedule<'a, f64>,
    /// Formations over time.
    pub formations: FormationSchedule<'a, f64, M>,
    /// The control law's gains and discretisation.
    pub law: ControlLaw<f64>,
    /// Time stepping.
    pub stepping: Stepping<f64>,
    /// The number type of the states.
    pub lanes: core::marker::PhantomData<fn() -> T>,
}

impl<'a, T, A, L, const M: usize> Clone for Network<'a, T, A, L, M> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<'a, T, A, L, const M: usize> Copy for Network<'a, T, A, L, M> {}

/// The lanes in which two vectors are equal in every component.
#[inline(always)]
pub(crate) fn lanes_equal<T: Real, const M: usize>(a: &Vector<T, M>, b: &Vector<T, M>) -> T::Mask {
    let mut same = T::Mask::splat(true);
    for k in 0..M {
        same = same & a[k].equal(b[k]);
    }
    same
}

/// The lanes in which every component of `v` is finite.
#[inline(always)]
fn finite_lanes<T: Real, const M: usize>(v: &Vector<T, M>) -> T::Mask {
    let mut finite = T::Mask::splat(true);
    for k in 0..M {
        finite = finite & v[k].is_finite();
    }
    finite
}

impl<'a, T, A, L, const M: usize> Network<'a, T, A, L, M>
where
    T: Real,
    A: Manipulator<T, M>,
    L: Leader<f64, M>,
{
    /// Number of agents n.
    pub fn agents(&self) -> usize {
        self.models.len()
    }

    /// Every agent's law at t_k: τ_i into `tau`, the whole command (τ_i, a_i(t_{k+1}),
    /// q̈_ri) into `commands`.
    #[inline(always)]
    pub fn control(
        &self,
        k: u64,
        q: &[Vector<T, M>],
        qd: &[Vector<T, M>],
        a: &[Vector<T, M>],
        tau: &mut [Vector<T, M>],
        commands: &mut [AgentCommand<T, M>],
    ) {
        self.commands(k, q, qd, a, commands);
        for (t, c) in tau.iter_mut().zip(commands.iter()) {
            *t = c.torque;
        }
    }

    /// Every agent's command at t_k (τ_i, a_i(t_{k+1}), q̈_ri) into `commands`, leaving the
    /// torques to apply to the caller.
    #[inline(always)]
    pub fn commands(
        &self,
        k: u64,
        q: &[Vector<T, M>],
        qd: &[Vector<T, M>],
        a: &[Vector<T, M>],
        commands: &mut [AgentCommand<T, M>],
    ) {
        self.ideal_commands_of(k, 0, q, qd, a, commands);
    }

    /// [`Network::commands`] for the agents `first .. first + commands.len()` only: in the
    /// ideal network every agent measures its own state and hears its neighbours' current
    /// ones (the formation offsets in force looked up once).
    #[inline(always)]
    pub fn ideal_commands_of(
        &self,
        k: u64,
        first: usize,
        q: &[Vector<T, M>],
        qd: &[Vector<T, M>],
        a: &[Vector<T, M>],
        commands: &mut [AgentCommand<T, M>],
    ) {
        let x0 = self.leader.state(self.stepping.time(k));
        self.ideal_commands_with(k, first, &x0, q, qd, a, commands);
    }

    /// [`Network::ideal_commands_of`] with the leader's state at t_k given (`x0`, known to
    /// the caller): one kernel ([`Commands`]), compiled for `T`'s instruction set.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn ideal_commands_with(
        &self,
        k: u64,
        first: usize,
        x0: &LeaderState<f64, M>,
        q: &[Vector<T, M>],
        qd: &[Vector<T, M>],
        a: &[Vector<T, M>],
        commands: &mut [AgentCommand<T, M>],
    ) {
        T::vectorize(Commands {
            net: *self,
            k,
            first,
            x0,
            q,
            qd,
            a,
            out: commands,
        })
    }

    /// The body of the [`Commands`] kernel.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn ideal_commands_inline(
        &self,
        k: u64,
        first: usize,
        x0: &LeaderState<f64, M>,
        q: &[Vector<T, M>],
        qd: &[Vector<T, M>],
        a: &[Vector<T, M>],
        commands: &mut [AgentCommand<T, M>],
    ) {
        let eta = self.formations.at(self.stepping.time(k), self.stepping.dt);
        let state = |j: usize| AgentMeasurement {
            q: q[j],
            qd: qd[j],
            a: a[j],
            eta: splat_vector(&eta[j]),
        };
        self.commands_with(k, first, x0, state, |_, _, j| state(j), commands);
    }

    /// Every agent's command at t_k from what each agent knows: `own(i)` its own
    /// measurement, `heard(i, e, j)` what it has from neighbour j over the graph's entry e
    /// (an index into the schedule's shared neighbour arrays, stable across switches): the
    /// current state in the ideal network, a delayed or lost packet in an imperfect one. The
    /// leader's values are current.
    #[inline(always)]
    pub fn commands_from(
        &self,
        k: u64,
        own: impl Fn(usize) -> AgentMeasurement<T, M>,
        heard: impl FnMut(usize, usize, usize) -> AgentMeasurement<T, M>,
        commands: &mut [AgentCommand<T, M>],
    ) {
        self.commands_of(k, 0, own, heard, commands);
    }

    /// [`Network::commands_from`] for the agents `first .. first + commands.len()` only
    /// (`commands[j]` is agent first + j's): disjoint ranges can be computed on different
    /// threads, with the same results.
    #[inline(always)]
    pub fn commands_of(
        &self,
        k: u64,
        first: usize,
        own: impl Fn(usize) -> AgentMeasurement<T, M>,
        heard: impl FnMut(usize, usize, usize) -> AgentMeasurement<T, M>,
        commands: &mut [AgentCommand<T, M>],
    ) {
        let x0 = self.leader.state(self.stepping.time(k));
        self.commands_with(k, first, &x0, own, heard, commands);
    }

    /// [`Network::commands_of`] with the leader's state at t_k given (`x0`).
    #[inline(always)]
    fn commands_with(
        &self,
        k: u64,
        first: usize,
        x0: &LeaderState<f64, M>,
        own: impl Fn(usize) -> AgentMeasurement<T, M>,
        mut heard: impl FnMut(usize, usize, usize) -> AgentMeasurement<T, M>,
        commands: &mut [AgentCommand<T, M>],
    ) {
        let h = self.stepping.dt;
        let t = self.stepping.time(k);
        let graph = self.topology.at(t, h);
        let (position, velocity, acceleration) = (
            splat_vector(&x0.position),
            splat_vector(&x0.velocity),
            splat_vector(&x0.acceleration),
        );
        let last = self.agents().saturating_sub(first);
        for (j, command) in commands.iter_mut().enumerate().take(last) {
            let i = first + j;
            let mine = own(i);
            let neighbors = graph.entries(i).map(|(e, j, w)| Neighbor {
                weight: w,
                state: heard(i, e, j),
            });
            let p = graph.pinning[i];
            let leader = PinnedLeader {
                pinning: p,
                position,
                velocity,
                acceleration,
            };
            let pinned = if p > 0.0 { Some(&leader) } else { None };
            *command = agent_command(&self.law, &self.models[i], &mine, neighbors, pinned, h);
        }
    }

    /// Integrates every arm over one period with its torque `tau[i]` held. Where that torque
    /// is the law's own (`commands[i].torque`), the first RK4 stage takes q̈ = q̈_ri, which
    /// is what H⁻¹(τ − C q̇ − g) equals for τ = H q̈_ri + C q̇ + g (exact inverse dynamics), and
    /// saves one forward-dynamics evaluation per period (lane by lane: a lane whose torque
    /// is not the law's evaluates it).
    #[inline(always)]
    pub fn advance_plant(
        &self,
        q: &mut [Vector<T, M>],
        qd: &mut [Vector<T, M>],
        tau: &[Vector<T, M>],
        commands: &[AgentCommand<T, M>],
    ) {
        self.advance_plant_of(0, q, qd, tau, commands);
    }

    /// [`Network::advance_plant`] for the agents `first .. first + q.len()` only (the
    /// slices hold theirs): disjoint ranges can be integrated on different threads, with
    /// the same results. One kernel (the plant), compiled for `T`'s instruction set.
    #[inline(always)]
    pub fn advance_plant_of(
        &self,
        first: usize,
        q: &mut [Vector<T, M>],
        qd: &mut [Vector<T, M>],
        tau: &[Vector<T, M>],
        commands: &[AgentCommand<T, M>],
    ) {
        T::vectorize(Plant {
            net: *self,
            first,
            q,
            qd,
            tau,
            commands,
        })
    }

    /// The body of the [`Plant`] kernel.
    #[inline(always)]
    pub(crate) fn advance_plant_inline(
        &self,
        first: usize,
        q: &mut [Vector<T, M>],
        qd: &mut [Vector<T, M>],
        tau: &[Vector<T, M>],
        commands: &[AgentCommand<T, M>],
    ) {
        let s = &self.stepping;
        let count = q.len().min(self.agents().saturating_sub(first));
        for j in 0..count {
            let model = &self.models[first + j];
            let same = lanes_equal(&tau[j], &commands[j].torque);
            let qdd_r = commands[j].reference_acceleration;
            let start = if same.all() {
                Some(qdd_r)
            } else if !same.any() {
                None
            } else {
                let own = model.forward_dynamics(&q[j], &qd[j], &tau[j]);
                Some(qdd_r.zip_map(&own, |r, o| T::select(same, r, o)))
            };
            integrate_held_torque_from(
                s.integrator,
                model,
                &mut q[j],
                &mut qd[j],
                &tau[j],
                start,
                s.dt,
                s.substeps,
            );
        }
    }

    /// The five errors of a state at t_k with the leader's state then (`x0`), and the lanes
    /// in which the state is finite: one kernel ([`Record`]).
    #[cfg(feature = "alloc")]
    #[inline(always)]
    pub(crate) fn record(
        &self,
        k: u64,
        q: &[Vector<T, M>],
        qd: &[Vector<T, M>],
        a: &[Vector<T, M>],
        x0: &LeaderState<f64, M>,
    ) -> (Errors<T>, T::Mask) {
        T::vectorize(Record {
            net: *self,
            k,
            x0,
            q,
            qd,
            a,
        })
    }

    /// The five errors of a state at t_k, against the formation and leader in force then.
    #[inline(always)]
    pub fn errors(
        &self,
        k: u64,
        q: &[Vector<T, M>],
        qd: &[Vector<T, M>],
        a: &[Vector<T, M>],
    ) -> Errors<T> {
        self.errors_with(k, q, qd, a, &self.leader.state(self.stepping.time(k)))
    }

    /// [`Network::errors`] with the leader's state at t_k given (`x0`).
    #[inline(always)]
    pub(crate) fn errors_with(
        &self,
        k: u64,
        q: &[Vector<T, M>],
        qd: &[Vector<T, M>],
        a: &[Vector<T, M>],
        x0: &LeaderState<f64, M>,
    ) -> Errors<T> {
        let eta = self.formations.at(self.stepping.time(k), self.stepping.dt);
        record_errors(q, qd, a, eta, x0)
    }

    /// The lanes in which every agent's state is finite.
    #[inline(always)]
    pub fn finite(&self, q: &[Vector<T, M>], qd: &[Vector<T, M>], a: &[Vector<T, M>]) -> T::Mask {
        let mut finite = T::Mask::splat(true);
        for i in 0..self.agents() {
            finite = finite & finite_lanes(&q[i]) & finite_lanes(&qd[i]) & finite_lanes(&a[i]);
        }
        finite
    }

    /// The first agent whose state is not finite in lane `lane`.
    pub fn first_diverged(
        &self,
        lane: usize,
        q: &[Vector<T, M>],
        qd: &[Vector<T, M>],
        a: &[Vector<T, M>],
    ) -> Option<usize> {
        let finite = |v: &Vector<T, M>| v.iter().all(|x| x.lane(lane).is_finite());
        (0..self.agents()).find(|&i| !(finite(&q[i]) && finite(&qd[i]) && finite(&a[i])))
    }

    /// The dwell interval (formation piece) that the recorded instant t_k belongs to.
    pub fn dwell_interval(&self, k: u64) -> usize {
        self.formations
            .switching
            .piece_at(self.stepping.time(k), self.stepping.dt)
    }

    /// `Err` with the first agent whose state is not finite (in lane 0: for scalar states).
    pub fn check_finite(
        &self,
        k: u64,
        q: &[Vector<T, M>],
        qd: &[Vector<T, M>],
        a: &[Vector<T, M>],
    ) -> Result<(), Diverged<f64>> {
        match self.first_diverged(0, q, qd, a) {
            None => Ok(()),
            Some(agent) => Err(Diverged {
                time: self.stepping.time(k),
                agent,
            }),
        }
    }

    /// One whole period from t_k to t_{k+1}: control, plant, estimator; returns the errors
    /// at t_{k+1}. `tau` and `commands` are scratch (they hold the period's values after).
    pub fn step(
        &self,
        k: u64,
        q: &mut [Vector<T, M>],
        qd: &mut [Vector<T, M>],
        a: &mut [Vector<T, M>],
        tau: &mut [Vector<T, M>],
        commands: &mut [AgentCommand<T, M>],
    ) -> Result<Errors<T>, Diverged<f64>> {
        self.control(k, q, qd, a, tau, commands);
        self.finish_step(k, q, qd, a, tau, commands)
    }

    /// The second half of [`Network::step`], after [`Network::control`] or
    /// [`Network::commands`] at this same state (`commands` must be of the state at t_k:
    /// their estimator updates are applied, and their q̈_ri starts RK4 where `tau` is theirs),
    /// with any torques in `tau` the caller wants to apply itself.
    pub fn finish_step(
        &self,
        k: u64,
        q: &mut [Vector<T, M>],
        qd: &mut [Vector<T, M>],
        a: &mut [Vector<T, M>],
        tau: &[Vector<T, M>],
        commands: &[AgentCommand<T, M>],
    ) -> Result<Errors<T>, Diverged<f64>> {
        self.advance_states(q, qd, a, tau, commands);
        self.check_finite(k + 1, q, qd, a)?;
        Ok(self.errors(k + 1, q, qd, a))
    }

    /// The plant over the period and the estimators by their law: the state at t_{k+1},
    /// non-finite values included.
    #[inline(always)]
    pub fn advance_states(
        &self,
        q: &mut [Vector<T, M>],
        qd: &mut [Vector<T, M>],
        a: &mut [Vector<T, M>],
        tau: &[Vector<T, M>],
        commands: &[AgentCommand<T, M>],
    ) {
        self.advance_plant(q, qd, tau, commands);
        for (ai, c) in a.iter_mut().zip(commands) {
            *ai = c.next_estimate;
        }
    }
}
