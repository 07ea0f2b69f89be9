//! An owned simulation: the buffers of a [`Network`] and its state, with a two-phase step
//! (compute the law, optionally override torques, advance) for bindings and tools.

use crate::Vector;
use crate::batch::Batch;
use crate::controller::{AgentMeasurement, ControlLaw};
use crate::formation::FormationBuf;
use crate::imperfect::{Imperfections, NetworkState, slot};
use crate::integrator::integrate_torque_profile;
use crate::lanes::Real;
use crate::leader::Leader;
use crate::metrics::Errors;
use crate::model::Manipulator;
use crate::network::{Diverged, Network, Stepping};
use crate::topology::TopologyBuf;
use alloc::boxed::Box;
use alloc::vec::Vec;
use nalgebra::RealField;

/// Mutable (q, q̇, a), one entry per agent.
pub type StateMut<'a, T, const M: usize> = (
    &'a mut [Vector<T, M>],
    &'a mut [Vector<T, M>],
    &'a mut [Vector<T, M>],
);

/// A network problem and its state (q, q̇, a) at t_k, owning every buffer: the one-run
/// [`Batch`] with the imperfections of the plant and the network. Set-up allocates;
/// stepping does not.
#[derive(Clone, Debug)]
pub struct Simulation<T: RealField + Real, A, L, const M: usize> {
    batch: Batch<T, A, L, M>,
    /// What is imperfect about the plant and the network, with its per-run state; `None`:
    /// the ideal path.
    imperfect: Option<Box<Imperfect<T, A, M>>>,
}

/// The imperfections of a run and their state.
#[derive(Clone, Debug)]
struct Imperfect<T: RealField + Real, A, const M: usize> {
    config: Imperfections<T, A, M>,
    state: NetworkState<T, M>,
}

impl<A, L, const M: usize> Simulation<f64, A, L, M>
where
    A: Manipulator<f64, M>,
    L: Leader<f64, M>,
{
    /// A simulation at t = 0 with all states zero. The schedules must have as many agents
    /// as `models`.
    pub fn new(
        models: Vec<A>,
        leader: L,
        topology: TopologyBuf<f64>,
        formations: FormationBuf<f64, M>,
        law: ControlLaw<f64>,
        stepping: Stepping<f64>,
    ) -> Self {
        Simulation {
            batch: Batch::new(models, leader, topology, formations, law, stepping),
            imperfect: None,
        }
    }

    /// Makes the plant and the network imperfect (all buffers sized here); neutral
    /// imperfections ([`Imperfections::is_none`]) keep the ideal path. Call
    /// [`Simulation::reseed`] before each run to key its random streams.
    pub fn set_imperfections(&mut self, config: Imperfections<f64, A, M>) {
        if config.is_none() {
            self.imperfect = None;
            return;
        }
        let entries = self.batch.problem.topology.view().neighbor.len();
        let state = NetworkState::new(self.agents(), entries, config.delay);
        self.imperfect = Some(Box::new(Imperfect { config, state }));
        self.batch.fresh = false;
    }

    /// The imperfections in force, if any.
    pub fn imperfections(&self) -> Option<&Imperfections<f64, A, M>> {
        self.imperfect.as_ref().map(|i| &i.config)
    }

    /// Replaces the true arms the plant integrates (e.g. a run's perturbed arms).
    pub fn set_plant(&mut self, models: Vec<A>) {
        if let Some(imp) = &mut self.imperfect {
            imp.config.plant = Some(models);
        }
    }

    /// Keys the noise and loss streams by (seed, run) and forgets the packets received and
    /// the clip count: the start of a run.
    pub fn reseed(&mut self, seed: u64, run: u64) {
        if let Some(imp) = &mut self.imperfect {
            imp.state.reseed(seed, run);
        }
        self.batch.fresh = false;
    }

    /// The fraction of agent-periods whose torque the limit clipped (`None` without a
    /// limit or before the first period).
    pub fn clip_fraction(&self) -> Option<f64> {
        let imp = self.imperfect.as_ref()?;
        imp.config.torque_limit.as_ref()?;
        let s = &imp.state;
        (s.agent_periods > 0).then(|| s.clipped as f64 / s.agent_periods as f64)
    }

    /// The fraction of packets the links lost so far in this run (`None` without packet
    /// loss or before the first loss draw at k = 1).
    pub fn loss_rate(&self) -> Option<f64> {
        let imp = self.imperfect.as_ref()?;
        let l = &imp.state.links;
        (imp.config.packet_loss > 0.0 && l.sent > 0).then(|| l.lost as f64 / l.sent as f64)
    }

    /// What every agent measured and sent at the current period (q̃, q̇̃ with noise; a; η),
    /// after [`Simulation::control`]; `None` in the ideal network, where it is the state.
    pub fn measured(&self) -> Option<&[AgentMeasurement<f64, M>]> {
        let imp = self.imperfect.as_ref()?;
        let n = self.batch.q.len();
        let at = slot(imp.config.delay, self.batch.k, n);
        Some(&imp.state.history[at..at + n])
    }

    /// Every agent's command at the current state under the imperfections: packets sampled,
    /// delayed or lost, the law of the measured own state.
    fn imperfect_commands(&mut self) {
        let Some(imp) = &mut self.imperfect else {
            return;
        };
        let net = self.batch.problem.view::<f64>();
        let n = self.batch.q.len();
        let k = self.batch.k;
        let eta = net.formations.at(net.stepping.time(k), net.stepping.dt);
        let Imperfect { config, state } = imp.as_mut();
        state.sample(
            config,
            k,
            (&self.batch.q, &self.batch.qd, &self.batch.a),
            eta,
        );
        let mine = slot(config.delay, k, n);
        let (history, links) = (&state.history, &mut state.links);
        net.commands_from(
            k,
            |i| history[mine + i],
            |_, e, j| links.heard(config, history, k, e, j),
            &mut self.batch.commands,
        );
    }

    /// The borrowed problem.
    pub fn network(&self) -> Network<'_, f64, A, L, M> {
        self.batch.problem.view()
    }

    /// Number of agents n.
    pub fn agents(&self) -> usize {
        self.batch.problem.models.len()
    }
    /// The period index k of the current state.
    pub fn period(&self) -> u64 {
        self.batch.k
    }
    /// t_k.
    pub fn time(&self) -> f64 {
        self.batch.problem.stepping.time(self.batch.k)
    }
    /// Time stepping.
    pub fn stepping(&self) -> &Stepping<f64> {
        &self.batch.problem.stepping
    }
    /// The law's gains.
    pub fn law(&self) -> &ControlLaw<f64> {
        &self.batch.problem.law
    }
    /// The leader.
    pub fn leader(&self) -> &L {
        &self.batch.problem.leader
    }
    /// The leader, to change (a master arm's torque for a period): the law is evaluated
    /// again at the current state.
    pub fn leader_mut(&mut self) -> &mut L {
        self.batch.leader_mut()
    }
    /// The arms.
    pub fn models(&self) -> &[A] {
        &self.batch.problem.models
    }
    /// q_i at t_k.
    pub fn q(&self) -> &[Vector<f64, M>] {
        &self.batch.q
    }
    /// q̇_i at t_k.
    pub fn qd(&self) -> &[Vector<f64, M>] {
        &self.batch.qd
    }
    /// a_i at t_k.
    pub fn a(&self) -> &[Vector<f64, M>] {
        &self.batch.a
    }
    /// The torques of the last period (after [`Simulation::control`]: of the coming one).
    pub fn tau(&self) -> &[Vector<f64, M>] {
        &self.batch.tau
    }
    /// The torques to apply over the coming period: overwrite rows after
    /// [`Simulation::control`] to drive agents yourself.
    pub fn tau_mut(&mut self) -> &mut [Vector<f64, M>] {
        &mut self.batch.tau
    }

    /// Sets the state and time index k (t = k·h). Slices must have n entries. With a delay,
    /// the packet ring is filled with this state (the neighbours are heard where it puts
    /// them); the noise and loss streams go on (see [`Simulation::reseed`]).
    pub fn set_state(
        &mut self,
        k: u64,
        q: &[Vector<f64, M>],
        qd: &[Vector<f64, M>],
        a: &[Vector<f64, M>],
    ) {
        self.batch.set_period(k);
        self.batch.q.copy_from_slice(q);
        self.batch.qd.copy_from_slice(qd);
        self.batch.a.copy_from_slice(a);
        if let Some(imp) = &mut self.imperfect {
            // A delayed neighbour is heard where the new state puts it, not at a slot of
            // the ring this run never wrote.
            let net = self.batch.problem.view::<f64>();
            let eta = net.formations.at(net.stepping.time(k), net.stepping.dt);
            imp.state
                .restart((&self.batch.q, &self.batch.qd, &self.batch.a), eta);
        }
    }

    /// Mutable state (q, q̇, a) for filling in place.
    pub fn state_mut(&mut self) -> StateMut<'_, f64, M> {
        self.batch.fresh = false;
        (&mut self.batch.q, &mut self.batch.qd, &mut self.batch.a)
    }

    /// The five errors of the current state.
    pub fn errors(&self) -> Errors<f64> {
        self.batch
            .problem
            .view()
            .errors(self.batch.k, &self.batch.q, &self.batch.qd, &self.batch.a)
    }

    /// Phase 1: every agent's law at t_k (torques into [`Simulation::tau`], estimator
    /// updates kept for [`Simulation::advance`]).
    pub fn control(&mut self) {
        if self.imperfect.is_some() {
            self.imperfect_commands();
            for (t, c) in self.batch.tau.iter_mut().zip(&self.batch.commands) {
                *t = c.torque;
            }
            self.batch.fresh = true;
        } else {
            self.batch.control();
        }
    }

    /// Phase 2: integrate the plant over the period with the torques in
    /// [`Simulation::tau`] held, advance the estimators by their law, and return the errors
    /// at t_{k+1}. Without a [`Simulation::control`] at this state (e.g. to hold the last
    /// torques another period), the law is evaluated for the estimators and the torques are
    /// left as they are. On `Err` the state has still advanced (to the non-finite values).
    pub fn advance(&mut self) -> Result<Errors<f64>, Diverged<f64>> {
        if self.imperfect.is_some() {
            return self.advance_imperfect();
        }
        let (errors, finite) = self.batch.advance();
        match finite {
            true => Ok(errors),
            false => Err(Diverged {
                time: self.time(),
                agent: self.batch.first_diverged(0).unwrap_or(0),
            }),
        }
    }

    /// [`Simulation::advance`] of an imperfect run: the torques clipped (the clipped ones
    /// are what [`Simulation::tau`] then holds), the true arms integrated with the
    /// disturbance, the estimators by the law (which does not see the clip).
    fn advance_imperfect(&mut self) -> Result<Errors<f64>, Diverged<f64>> {
        if !self.batch.fresh {
            self.imperfect_commands();
        }
        let Some(imp) = &mut self.imperfect else {
            unreachable!("advance_imperfect runs only with imperfections");
        };
        let net = self.batch.problem.view::<f64>();
        let Imperfect { config, state } = imp.as_mut();
        if let Some(limit) = &config.torque_limit {
            for (t, l) in self.batch.tau.iter_mut().zip(limit) {
                // max/min rather than clamp: a limit that is not a positive number (the
                // scenario format forbids it) must not panic here.
                let clipped = t.zip_map(l, |x, m| x.max(-m).min(m));
                state.clipped += u64::from(clipped != *t);
                *t = clipped;
            }
        }
        state.agent_periods += self.batch.q.len() as u64;
        let s = net.stepping;
        let t0 = s.time(self.batch.k);
        let nominal = config.plant_is_nominal();
        for i in 0..self.batch.q.len() {
            let model = config
                .plant
                .as_ref()
                .and_then(|p| p.get(i))
                .unwrap_or(&net.models[i]);
            let held = self.batch.tau[i];
            // q̈_r is the plant's acceleration at t_k only when the law's own torque drives
            // the nominal arm from the true state.
            let first = (nominal && held == self.batch.commands[i].torque)
                .then_some(self.batch.commands[i].reference_acceleration);
            let disturbance = config.disturbance;
            integrate_torque_profile(
                s.integrator,
                model,
                &mut self.batch.q[i],
                &mut self.batch.qd[i],
                |since| match &disturbance {
                    Some(d) => held + d.at(i, t0 + since),
                    None => held,
                },
                first,
                s.dt,
                s.substeps,
            );
        }
        for (ai, c) in self.batch.a.iter_mut().zip(&self.batch.commands) {
            *ai = c.next_estimate;
        }
        let k = self.batch.k + 1;
        self.batch.set_period(k);
        let net = self.batch.problem.view::<f64>();
        net.check_finite(k, &self.batch.q, &self.batch.qd, &self.batch.a)?;
        Ok(net.errors(k, &self.batch.q, &self.batch.qd, &self.batch.a))
    }

    /// One period under the built-in law.
    pub fn step(&mut self) -> Result<Errors<f64>, Diverged<f64>> {
        self.control();
        self.advance()
    }
}
