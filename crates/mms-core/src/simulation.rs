//! An owned simulation: the buffers of a [`Network`] and its state, with a two-phase step
//! (compute the law, optionally override torques, advance) for bindings and tools.

use crate::Vector;
use crate::controller::{AgentCommand, ControlLaw};
use crate::formation::FormationBuf;
use crate::leader::Leader;
use crate::metrics::Errors;
use crate::model::Manipulator;
use crate::network::{Diverged, Network, Stepping};
use crate::topology::TopologyBuf;
use alloc::vec;
use alloc::vec::Vec;
use nalgebra::RealField;

/// Mutable (q, q̇, a), one entry per agent.
pub type StateMut<'a, T, const M: usize> = (
    &'a mut [Vector<T, M>],
    &'a mut [Vector<T, M>],
    &'a mut [Vector<T, M>],
);

/// The owned buffers of a [`Network`].
#[derive(Clone, Debug)]
struct Problem<T: RealField + Copy, A, L, const M: usize> {
    models: Vec<A>,
    leader: L,
    topology: TopologyBuf<T>,
    formations: FormationBuf<T, M>,
    law: ControlLaw<T>,
    stepping: Stepping<T>,
}

impl<T: RealField + Copy, A, L, const M: usize> Problem<T, A, L, M> {
    fn view(&self) -> Network<'_, T, A, L, M> {
        Network {
            models: &self.models,
            leader: &self.leader,
            topology: self.topology.view(),
            formations: self.formations.view(),
            law: self.law,
            stepping: self.stepping,
        }
    }
}

/// A network problem and its state (q, q̇, a) at t_k, owning every buffer. Set-up allocates;
/// stepping does not.
#[derive(Clone, Debug)]
pub struct Simulation<T: RealField + Copy, A, L, const M: usize> {
    problem: Problem<T, A, L, M>,
    k: u64,
    q: Vec<Vector<T, M>>,
    qd: Vec<Vector<T, M>>,
    a: Vec<Vector<T, M>>,
    tau: Vec<Vector<T, M>>,
    commands: Vec<AgentCommand<T, M>>,
    /// `commands` were computed at the current state.
    fresh: bool,
}

impl<T, A, L, const M: usize> Simulation<T, A, L, M>
where
    T: RealField + Copy,
    A: Manipulator<T, M>,
    L: Leader<T, M>,
{
    /// A simulation at t = 0 with all states zero. The schedules must have as many agents
    /// as `models`.
    pub fn new(
        models: Vec<A>,
        leader: L,
        topology: TopologyBuf<T>,
        formations: FormationBuf<T, M>,
        law: ControlLaw<T>,
        stepping: Stepping<T>,
    ) -> Self {
        let n = models.len();
        let zero = vec![Vector::<T, M>::zeros(); n];
        Simulation {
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
    /// The period index k of the current state.
    pub fn period(&self) -> u64 {
        self.k
    }
    /// t_k.
    pub fn time(&self) -> T {
        self.problem.stepping.time(self.k)
    }
    /// Time stepping.
    pub fn stepping(&self) -> &Stepping<T> {
        &self.problem.stepping
    }
    /// The law's gains.
    pub fn law(&self) -> &ControlLaw<T> {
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
    /// The torques of the last period (after [`Simulation::control`]: of the coming one).
    pub fn tau(&self) -> &[Vector<T, M>] {
        &self.tau
    }
    /// The torques to apply over the coming period: overwrite rows after
    /// [`Simulation::control`] to drive agents yourself.
    pub fn tau_mut(&mut self) -> &mut [Vector<T, M>] {
        &mut self.tau
    }

    /// Sets the state and time index k (t = k·h). Slices must have n entries.
    pub fn set_state(
        &mut self,
        k: u64,
        q: &[Vector<T, M>],
        qd: &[Vector<T, M>],
        a: &[Vector<T, M>],
    ) {
        self.fresh = false;
        self.k = k;
        self.q.copy_from_slice(q);
        self.qd.copy_from_slice(qd);
        self.a.copy_from_slice(a);
    }

    /// Mutable state (q, q̇, a) for filling in place.
    pub fn state_mut(&mut self) -> StateMut<'_, T, M> {
        self.fresh = false;
        (&mut self.q, &mut self.qd, &mut self.a)
    }

    /// The five errors of the current state.
    pub fn errors(&self) -> Errors<T> {
        self.problem
            .view()
            .errors(self.k, &self.q, &self.qd, &self.a)
    }

    /// Phase 1: every agent's law at t_k (torques into [`Simulation::tau`], estimator
    /// updates kept for [`Simulation::advance`]).
    pub fn control(&mut self) {
        self.problem.view().control(
            self.k,
            &self.q,
            &self.qd,
            &self.a,
            &mut self.tau,
            &mut self.commands,
        );
        self.fresh = true;
    }

    /// Phase 2: integrate the plant over the period with the torques in
    /// [`Simulation::tau`] held, advance the estimators by their law, and return the errors
    /// at t_{k+1}. Without a [`Simulation::control`] at this state (e.g. to hold the last
    /// torques another period), the law is evaluated for the estimators and the torques are
    /// left as they are. On `Err` the state has still advanced (to the non-finite values).
    pub fn advance(&mut self) -> Result<Errors<T>, Diverged<T>> {
        let net = self.problem.view();
        if !self.fresh {
            net.commands(self.k, &self.q, &self.qd, &self.a, &mut self.commands);
        }
        let out = net.finish_step(
            self.k,
            &mut self.q,
            &mut self.qd,
            &mut self.a,
            &self.tau,
            &self.commands,
        );
        self.k += 1;
        self.fresh = false;
        out
    }

    /// One period under the built-in law.
    pub fn step(&mut self) -> Result<Errors<T>, Diverged<T>> {
        self.control();
        self.advance()
    }
}
