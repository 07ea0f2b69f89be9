//! One run of a scenario behind an object-safe interface, whatever the arm type and joint
//! count: what the CLI's `simulate` and the Python `Simulation` step. States cross it as
//! row-major n × m arrays of `f64`.

use mms_core::{
    Diverged, Errors, Leader, Manipulator, Simulation, TeamLeader, TopologySchedule, Vector,
};
use std::fmt::Debug;

/// The error of a leader torque given to an analytic leader.
pub(crate) const NOT_A_MASTER: &str = "leader_torque: the scenario's leader is an analytic curve; give leader.type = \"arm\" for a master arm";

/// Which per-agent array.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Var {
    /// Joint positions q_i.
    Q,
    /// Joint velocities q̇_i.
    Qd,
    /// Estimates a_i.
    A,
    /// Torques τ_i (after [`AnySimulation::control`]: of the coming period).
    Tau,
}

/// x0, v0, a0, ȧ0 at one instant, m entries each.
#[derive(Clone, Debug, PartialEq)]
pub struct LeaderValues {
    /// x0.
    pub position: Vec<f64>,
    /// v0.
    pub velocity: Vec<f64>,
    /// a0.
    pub acceleration: Vec<f64>,
    /// ȧ0 (a master arm's: the sampled (a0(t_k) − a0(t_{k−1})) / h).
    pub jerk: Vec<f64>,
    /// A master arm's torque τ0 at t_k (`None` for an analytic leader).
    pub torque: Option<Vec<f64>>,
}

/// One run: the core's two-phase step (the law, optionally the caller's torques, the plant)
/// over the state (q, q̇, a) at t_k = k·h.
pub trait AnySimulation: Send + Sync + Debug {
    /// Number of agents n.
    fn agents(&self) -> usize;
    /// Joints per agent m.
    fn joints(&self) -> usize;
    /// The period index k of the state.
    fn period(&self) -> u64;
    /// t_k.
    fn time(&self) -> f64;
    /// The dwell interval (formation piece) t_k belongs to.
    fn dwell_interval(&self) -> usize;
    /// The five errors of the state.
    fn errors(&self) -> Errors<f64>;
    /// One period under the built-in law.
    fn step(&mut self) -> Result<Errors<f64>, Diverged<f64>>;
    /// Phase 1: every agent's law at t_k (torques into [`Var::Tau`]).
    fn control(&mut self);
    /// Phase 2: the plant over the period with the torques in [`Var::Tau`] held, the
    /// estimators by their law; the errors at t_{k+1}.
    fn advance(&mut self) -> Result<Errors<f64>, Diverged<f64>>;
    /// Copies one array (n × m) into `out`.
    fn read(&self, var: Var, out: &mut [f64]);
    /// Sets agent i's row of one array (m values). Writing q, q̇ or a invalidates the last
    /// law evaluation, as a new state does.
    fn write_row(&mut self, var: Var, agent: usize, values: &[f64]);
    /// Sets the period index k (t = k·h), keeping the state.
    fn set_period(&mut self, k: u64);
    /// The formation offsets η_i in force at t (n × m into `out`).
    fn formation_at(&self, t: f64, out: &mut [f64]);
    /// The leader at t.
    fn leader_at(&self, t: f64) -> LeaderValues;
    /// Holds `tau` (m values) on the master arm over the coming period in place of its
    /// drive, as an operator's hand would. An error where the leader is no arm.
    fn hold_leader_torque(&mut self, tau: &[f64]) -> Result<(), String>;
    /// The leader is a master arm.
    fn has_master(&self) -> bool;
    /// The graph schedule.
    fn topology(&self) -> TopologySchedule<'_, f64>;
    /// The fraction of agent-periods so far whose torque the limit clipped (`None` without a
    /// torque limit).
    fn clip_fraction(&self) -> Option<f64>;
    /// An independent copy, state and all.
    fn clone_box(&self) -> Box<dyn AnySimulation>;

    /// One array as a new row-major n × m vector.
    fn to_vec(&self, var: Var) -> Vec<f64> {
        let mut out = vec![0.0; self.agents() * self.joints()];
        self.read(var, &mut out);
        out
    }

    /// Sets one whole array (n × m).
    fn write(&mut self, var: Var, values: &[f64]) {
        let m = self.joints();
        for (i, row) in values.chunks_exact(m).enumerate() {
            self.write_row(var, i, row);
        }
    }
}

impl Clone for Box<dyn AnySimulation> {
    fn clone(&self) -> Self {
        self.clone_box()
    }
}

fn copy_rows<const M: usize>(rows: &[Vector<f64, M>], out: &mut [f64]) {
    for (v, chunk) in rows.iter().zip(out.chunks_exact_mut(M)) {
        chunk.copy_from_slice(v.as_slice());
    }
}

impl<A, const M: usize> AnySimulation for Simulation<f64, A, TeamLeader<M>, M>
where
    A: Manipulator<f64, M> + Clone + Send + Sync + Debug + 'static,
{
    fn agents(&self) -> usize {
        Simulation::agents(self)
    }
    fn joints(&self) -> usize {
        M
    }
    fn period(&self) -> u64 {
        Simulation::period(self)
    }
    fn time(&self) -> f64 {
        Simulation::time(self)
    }
    fn dwell_interval(&self) -> usize {
        self.network().dwell_interval(Simulation::period(self))
    }
    fn errors(&self) -> Errors<f64> {
        Simulation::errors(self)
    }
    #[inline]
    fn step(&mut self) -> Result<Errors<f64>, Diverged<f64>> {
        Simulation::step(self)
    }
    fn control(&mut self) {
        Simulation::control(self)
    }
    fn advance(&mut self) -> Result<Errors<f64>, Diverged<f64>> {
        Simulation::advance(self)
    }
    fn read(&self, var: Var, out: &mut [f64]) {
        let rows = match var {
            Var::Q => self.q(),
            Var::Qd => self.qd(),
            Var::A => self.a(),
            Var::Tau => self.tau(),
        };
        copy_rows(rows, out);
    }
    fn write_row(&mut self, var: Var, agent: usize, values: &[f64]) {
        let v = Vector::<f64, M>::from_column_slice(values);
        match var {
            Var::Tau => self.tau_mut()[agent] = v,
            Var::Q => self.state_mut().0[agent] = v,
            Var::Qd => self.state_mut().1[agent] = v,
            Var::A => self.state_mut().2[agent] = v,
        }
    }
    fn set_period(&mut self, k: u64) {
        let (q, qd, a) = (self.q().to_vec(), self.qd().to_vec(), self.a().to_vec());
        self.set_state(k, &q, &qd, &a);
    }
    fn formation_at(&self, t: f64, out: &mut [f64]) {
        let net = self.network();
        copy_rows(net.formations.at(t, self.stepping().dt), out);
    }
    fn leader_at(&self, t: f64) -> LeaderValues {
        let s = self.leader().state(t);
        let v = |x: Vector<f64, M>| x.iter().copied().collect();
        LeaderValues {
            position: v(s.position),
            velocity: v(s.velocity),
            acceleration: v(s.acceleration),
            jerk: v(s.jerk),
            torque: self.leader().master().map(|m| v(m.at(m.period_at(t)).tau)),
        }
    }
    fn hold_leader_torque(&mut self, tau: &[f64]) -> Result<(), String> {
        crate::batch::check_leader_torque(tau, M).map_err(|e| format!("leader_torque{e}"))?;
        let k = Simulation::period(self);
        let tau = Vector::<f64, M>::from_column_slice(tau);
        if self.leader_mut().hold_master_torque(k, tau) {
            Ok(())
        } else {
            Err(NOT_A_MASTER.to_owned())
        }
    }
    fn has_master(&self) -> bool {
        self.leader().master().is_some()
    }
    fn topology(&self) -> TopologySchedule<'_, f64> {
        self.network().topology
    }
    fn clip_fraction(&self) -> Option<f64> {
        Simulation::clip_fraction(self)
    }
    fn clone_box(&self) -> Box<dyn AnySimulation> {
        Box::new(self.clone())
    }
}
