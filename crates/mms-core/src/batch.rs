//! Several runs of one network stepped together: [`Batch`] owns the buffers of a
//! [`Network`] and a state whose numbers are of type `T` — `f64` for one run, a lane vector
//! ([`F64x4`](crate::F64x4), [`F64x8`](crate::F64x8)) for 4 or 8 runs, lane r of every state
//! value being run r. The problem (arms, leader, graphs, formations, law, time) is the same
//! for every lane; each lane's state is its own, and so is each lane's result, bit for bit
//! what the run computes alone.
//!
//! A step is two phases, as on an agent's board: [`Batch::control`] evaluates every agent's
//! law (the torques can then be overwritten), [`Batch::advance`] integrates the plant over
//! the period and advances the estimators. A lane that leaves the finite numbers is reported
//! in the mask [`Batch::advance`] returns and does not disturb the other lanes.

use crate::Vector;
use crate::controller::{AgentCommand, ControlLaw};
use crate::formation::FormationBuf;
use crate::lanes::Real;
use crate::leader::{Leader, LeaderState};
use crate::metrics::Errors;
use crate::model::Manipulator;
use crate::network::{Network, Stepping};
use crate::topology::TopologyBuf;
use alloc::vec;
use alloc::vec::Vec;

/// (q, q̇, a) of every agent.
pub type States<'a, T, const M: usize> =
    (&'a [Vector<T, M>], &'a [Vector<T, M>], &'a [Vector<T, M>]);

/// (q, q̇) to integrate and the torques τ held, of every agent.
pub type PlantStates<'a, T, const M: usize> = (
    &'a mut [Vector<T, M>],
    &'a mut [Vector<T, M>],
    &'a [Vector<T, M>],
);

/// The owned buffers of a [`Network`]: everything but the state, in `f64`.
#[derive(Clone, Debug)]
pub(crate) struct Problem<A, L, const M: usize> {
    pub(crate) models: Vec<A>,
    pub(crate) leader: L,
    pub(crate) topology: TopologyBuf<f64>,
    pub(crate) formations: FormationBuf<f64, M>,
    pub(crate) law: ControlLaw<f64>,
    pub(crate) stepping: Stepping<f64>,
}

impl<A, L, const M: usize> Problem<A, L, M> {
    /// The borrowed network, stepping states of type `T`.
    pub(crate) fn view<T>(&self) -> Network<'_, T, A, L, M> {
        Network {
            models: &self.models,
            leader: &self.leader,
            topology: self.topology.view(),
            formations: self.formations.view(),
            law: self.law,
            stepping: self.stepping,
            lanes: core::marker::PhantomData,
        }
    }
}

/// A network problem and the state (q, q̇, a) at t_k of [`Real::LANES`] runs, owning every
/// buffer. Set-up allocates; stepping does not.
#[derive(Clone, Debug)]
pub struct Batch<T: Real, A, L, const M: usize> {
    pub(crate) problem: Problem<A, L, M>,
    pub(crate) k: u64,
    pub(crate) q: Vec<Vector<T, M>>,
    pub(crate) qd: Vec<Vector<T, M>>,
    pub(crate) a: Vec<Vector<T, M>>,
    pub(crate) tau: Vec<Vector<T, M>>,
    pub(crate) commands: Vec<AgentCommand<T, M>>,
    /// `commands` were computed at the current state.
    pub(crate) fresh: bool,
    /// The leader's state at the instant t_j of the last errors (j, x0(t_j)): the next
    /// period's laws use it again.
    pub(crate) leader_at: Option<(u64, LeaderState<f64, M>)>,
}

impl<T, A, L, const M: usize> Batch<T, A, L, M>
where
    T: Real,
    A: Manipulator<T, M>,
    L: Leader<f64, M>,
{
    /// A batch at t = 0 with all states zero. The schedules must have as many agents as
    /// `models`.
    pub fn new(
        models: Vec<A>,
        leader: L,
        topology: TopologyBuf<f64>,
        formations: FormationBuf<f64, M>,
        law: ControlLaw<f64>,
        stepping: Stepping<f64>,
    ) -> Self {
        let n = models.len();
        let zero = vec![Vector::<T, M>::zeros(); n];
        Batch {
            problem: Problem {
                models,
                leader,
                topology,
                formations,
                law,
                stepping,
            },
            k: 0,
            q: zero.clone(),
            qd: zero.clone(),
            a: zero.clone(),
            tau: zero,
            commands: vec![
                AgentCommand {
                    torque: Vector::<T, M>::zeros(),
                    next_estimate: Vector::<T, M>::zeros(),
                    reference_acceleration: Vector::<T, M>::zeros(),
                };
                n
            ],
            fresh: false,
            leader_at: None,
        }
    }

    /// The borrowed problem.
    pub fn network(&self) -> Network<'_, T, A, L, M> {
        self.problem.view()
    }
    /// Number of agents n.
    pub fn agents(&self) -> usize {
        self.problem.models.len()
    }
    /// The period index k of the current state (the same in every lane).
    pub fn period(&self) -> u64 {
        self.k
    }
    /// t_k.
    pub fn time(&self) -> f64 {
        self.problem.stepping.time(self.k)
    }
    /// Time stepping.
    pub fn stepping(&self) -> &Stepping<f64> {
        &self.problem.stepping
    }
    /// The law's gains.
    pub fn law(&self) -> &ControlLaw<f64> {
        &self.problem.law
    }
    /// The leader.
    pub fn leader(&self) -> &L {
        &self.problem.leader
    }
    /// The arms.
    pub fn models(&self) -> &[A] {
        &self.problem.models
    }
    /// q_i at t_k.
    pub fn q(&self) -> &[Vector<T, M>] {
        &self.q
    }
    /// q̇_i at t_k.
    pub fn qd(&self) -> &[Vector<T, M>] {
        &self.qd
    }
    /// a_i at t_k.
    pub fn a(&self) -> &[Vector<T, M>] {
        &self.a
    }
    /// The torques of the last period (after [`Batch::control`]: of the coming one).
    pub fn tau(&self) -> &[Vector<T, M>] {
        &self.tau
    }
    /// The torques to apply over the coming period: overwrite rows after
    /// [`Batch::control`] to drive agents yourself.
    pub fn tau_mut(&mut self) -> &mut [Vector<T, M>] {
        &mut self.tau
    }

    /// Sets the period index k (t = k·h) of every lane, keeping the states.
    pub fn set_period(&mut self, k: u64) {
        self.k = k;
        self.fresh = false;
        self.problem.leader.reach(k);
    }

    /// The leader, to change (a master arm's torque for a period): the law is evaluated
    /// again at the current state.
    pub fn leader_mut(&mut self) -> &mut L {
        self.fresh = false;
        self.leader_at = None;
        &mut self.problem.leader
    }

    /// Sets one lane's state (n entries each) to a run's (q, q̇, a).
    pub fn set_lane(
        &mut self,
        lane: usize,
        q: &[Vector<f64, M>],
        qd: &[Vector<f64, M>],
        a: &[Vector<f64, M>],
    ) {
        self.fresh = false;
        let put = |to: &mut [Vector<T, M>], from: &[Vector<f64, M>]| {
            for (t, f) in to.iter_mut().zip(from) {
                for k in 0..M {
                    t[k].set_lane(lane, f[k]);
                }
            }
        };
        put(&mut self.q, q);
        put(&mut self.qd, qd);
        put(&mut self.a, a);
    }

    /// Mutable state (q, q̇, a) for filling in place.
    pub fn state_mut(&mut self) -> crate::simulation::StateMut<'_, T, M> {
        self.fresh = false;
        (&mut self.q, &mut self.qd, &mut self.a)
    }

    /// The five errors of the current state, lane by lane.
    pub fn errors(&self) -> Errors<T> {
        let x0 = self.leader_state(self.k);
        self.network()
            .errors_with(self.k, &self.q, &self.qd, &self.a, &x0)
    }

    /// The leader's state at t_k: the one the last errors used where they were at t_k.
    #[inline(always)]
    fn leader_state(&self, k: u64) -> LeaderState<f64, M> {
        match self.leader_at {
            Some((j, x0)) if j == k => x0,
            _ => self.problem.leader.state(self.problem.stepping.time(k)),
        }
    }

    /// The errors at t_k = the current instant, with the leader's state there kept for the
    /// next period's laws.
    #[inline(always)]
    fn record(&mut self) -> (Errors<T>, T::Mask) {
        let k = self.k;
        self.problem.leader.reach(k);
        let x0 = self.problem.leader.state(self.problem.stepping.time(k));
        self.leader_at = Some((k, x0));
        self.problem
            .view()
            .record(k, &self.q, &self.qd, &self.a, &x0)
    }

    /// The first agent whose state is not finite in lane `lane`.
    pub fn first_diverged(&self, lane: usize) -> Option<usize> {
        self.network()
            .first_diverged(lane, &self.q, &self.qd, &self.a)
    }

    /// Phase 1: every agent's law at t_k (torques into [`Batch::tau`], estimator updates
    /// kept for [`Batch::advance`]).
    #[inline(always)]
    pub fn control(&mut self) {
        self.commands_now();
        for (t, c) in self.tau.iter_mut().zip(&self.commands) {
            *t = c.torque;
        }
        self.fresh = true;
    }

    /// Every agent's command at the current state into `commands`.
    #[inline(always)]
    fn commands_now(&mut self) {
        let x0 = self.leader_state(self.k);
        self.problem.view().ideal_commands_with(
            self.k,
            0,
            &x0,
            &self.q,
            &self.qd,
            &self.a,
            &mut self.commands,
        );
    }

    /// Phase 2: integrate the plant over the period with the torques in [`Batch::tau`]
    /// held, advance the estimators by their law, and return the errors at t_{k+1} with the
    /// lanes whose state is finite there. Without a [`Batch::control`] at this state, the
    /// law is evaluated for the estimators and the torques are left as they are.
    #[inline(always)]
    pub fn advance(&mut self) -> (Errors<T>, T::Mask) {
        if !self.fresh {
            self.commands_now();
        }
        self.problem.view().advance_states(
            &mut self.q,
            &mut self.qd,
            &mut self.a,
            &self.tau,
            &self.commands,
        );
        self.k += 1;
        self.fresh = false;
        self.record()
    }

    /// One period under the built-in law: the kernels of [`Batch::control`] and
    /// [`Batch::advance`], compiled for `T`'s instruction set.
    #[inline(always)]
    pub fn step(&mut self) -> (Errors<T>, T::Mask) {
        self.control();
        self.advance()
    }

    /// [`Batch::step`] with the agents' work split by the caller, e.g. over threads:
    /// `commands(net, k, q, q̇, a, commands)` must fill every agent's command (with
    /// [`Network::commands_of`] over disjoint ranges) and `plant(net, q, q̇, τ, commands)`
    /// integrate every arm (with [`Network::advance_plant_of`]). Agents do not depend on
    /// each other within a phase, so any split gives the results of [`Batch::step`].
    pub fn step_split(
        &mut self,
        commands: impl FnOnce(Network<'_, T, A, L, M>, u64, States<'_, T, M>, &mut [AgentCommand<T, M>]),
        plant: impl FnOnce(Network<'_, T, A, L, M>, PlantStates<'_, T, M>, &[AgentCommand<T, M>]),
    ) -> (Errors<T>, T::Mask) {
        let net = self.problem.view();
        commands(
            net,
            self.k,
            (&self.q, &self.qd, &self.a),
            &mut self.commands,
        );
        for (t, c) in self.tau.iter_mut().zip(&self.commands) {
            *t = c.torque;
        }
        plant(net, (&mut self.q, &mut self.qd, &self.tau), &self.commands);
        for (ai, c) in self.a.iter_mut().zip(&self.commands) {
            *ai = c.next_estimate;
        }
        self.k += 1;
        self.fresh = false;
        self.record()
    }
}
