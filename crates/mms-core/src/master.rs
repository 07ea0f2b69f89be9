//! A manipulator as the leader (docs/model.md#master-arm): the paper's remark after
//! Corollary 2, where a master arm H0(q0) q̈0 + C0(q0, q̇0) q̇0 + g0(q0) = τ0 leads the team.
//!
//! The master does not depend on the agents, so its path is integrated ahead of them, one
//! sample per sampling instant t_k: (q0, q̇0) by the agents' integrator and sub-steps, and
//! a0(t_k), the forward dynamics at t_k's state with τ0 as evaluated at t_k. Every run of a
//! sweep reads the same path; a torque given for one period (an operator's hand) truncates
//! the path there and it is integrated again as far as it is read.

use crate::Vector;
use crate::integrator::{AccelerationLaw, integrate_accelerations, integrate_held_torque_from};
use crate::leader::{Leader, LeaderState, StandardLeader};
use crate::model::Manipulator;
use crate::network::Stepping;
use alloc::sync::Arc;
use alloc::vec::Vec;
use core::fmt;

/// When the master's own servo evaluates its torque.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "kebab-case")
)]
pub enum Servo {
    /// At every integrator stage, from that stage's time and master state (a joint servo far
    /// faster than the network: the default).
    Continuous,
    /// At t_k only, held over [t_k, t_{k+1}) like the agents' torques.
    Sampled,
}

/// What drives the master arm.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Drive<const M: usize> {
    /// Computed-torque tracking of an analytic leader:
    /// τ0 = H0(q0) (q̈_r + kd (q̇_r − q̇0) + kp (q_r − q0)) + C0(q0, q̇0) q̇0 + g0(q0).
    Track {
        /// The trajectory tracked (q_r, q̇_r, q̈_r).
        reference: StandardLeader<f64, M>,
        /// Position gain kp (> 0).
        kp: f64,
        /// Velocity gain kd (> 0).
        kd: f64,
    },
    /// An open-loop torque τ0(t) = offset + amplitude ⊙ sin(2π f t + phase).
    Torque {
        /// The constant part (N·m).
        offset: Vector<f64, M>,
        /// Per joint amplitude (N·m).
        amplitude: Vector<f64, M>,
        /// Frequency f (Hz).
        frequency: f64,
        /// Per joint phase (rad).
        phase: Vector<f64, M>,
    },
}

impl<const M: usize> Drive<M> {
    /// τ0 at time t and master state (q0, q̇0) of `arm`.
    pub fn torque<A: Manipulator<f64, M> + ?Sized>(
        &self,
        arm: &A,
        t: f64,
        q: &Vector<f64, M>,
        qd: &Vector<f64, M>,
    ) -> Vector<f64, M> {
        match self {
            Drive::Track { reference, kp, kd } => {
                let r = reference.state(t);
                let qdd = r.acceleration + (r.velocity - qd) * *kd + (r.position - q) * *kp;
                arm.inverse_dynamics(q, qd, &qdd)
            }
            Drive::Torque {
                offset,
                amplitude,
                frequency,
                phase,
            } => {
                let w = 2.0 * core::f64::consts::PI * frequency;
                Vector::<f64, M>::from_fn(|k, _| {
                    offset[k] + amplitude[k] * libm::sin(w * t + phase[k])
                })
            }
        }
    }
}

/// The master at one sampling instant t_k.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MasterSample<const M: usize> {
    /// q0(t_k).
    pub q: Vector<f64, M>,
    /// q̇0(t_k).
    pub qd: Vector<f64, M>,
    /// a0(t_k) = H0⁻¹ (τ0 − C0 q̇0 − g0) at t_k.
    pub a: Vector<f64, M>,
    /// τ0(t_k): the drive's, or the one given for the period.
    pub tau: Vector<f64, M>,
    /// `tau` was given for [t_k, t_{k+1}) and is held over it whatever the servo.
    pub given: bool,
}

/// A master arm's dynamics, shared by every copy of its path.
pub type MasterArm<const M: usize> = Arc<dyn Manipulator<f64, M> + Send + Sync>;

/// The most samples of a master's path kept whole (about 60 MB for 7 joints): a longer
/// horizon keeps a window of the last [`MASTER_WINDOW`] instead, each copy integrating its
/// own as it goes.
pub const MASTER_PATH_SAMPLES: u64 = 1 << 18;
/// The samples a windowed path keeps behind the last one reached.
pub const MASTER_WINDOW: usize = 4096;

/// A master arm leading the team: its arm, drive and servo, and its path at the sampling
/// instants t_first, …, as far as it has been integrated (from t_0, unless the horizon is
/// longer than [`MASTER_PATH_SAMPLES`]).
#[derive(Clone)]
pub struct MasterLeader<const M: usize> {
    arm: MasterArm<M>,
    drive: Drive<M>,
    servo: Servo,
    stepping: Stepping<f64>,
    /// The state at t = 0, to integrate again from where a window has moved past.
    start: (Vector<f64, M>, Vector<f64, M>),
    /// The period index of `path[0]`.
    first: u64,
    /// Keep only a window of the path.
    windowed: bool,
    path: Vec<MasterSample<M>>,
}

impl<const M: usize> fmt::Debug for MasterLeader<M> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("MasterLeader")
            .field("drive", &self.drive)
            .field("servo", &self.servo)
            .field("stepping", &self.stepping)
            .field("samples", &self.path.len())
            .finish_non_exhaustive()
    }
}

impl<const M: usize> MasterLeader<M> {
    /// A master at (q0, q̇0) at t = 0, its path integrated over the horizon of `stepping`
    /// (every sweep run reads it; later instants are integrated when they are reached).
    pub fn new(
        arm: MasterArm<M>,
        drive: Drive<M>,
        servo: Servo,
        stepping: Stepping<f64>,
        q: Vector<f64, M>,
        qd: Vector<f64, M>,
    ) -> Self {
        let periods = stepping.periods();
        let mut master = MasterLeader {
            arm,
            drive,
            servo,
            stepping,
            start: (q, qd),
            first: 0,
            windowed: periods >= MASTER_PATH_SAMPLES,
            path: Vec::new(),
        };
        master.restart();
        if !master.windowed {
            master.extend_to(periods);
        }
        master
    }

    /// The path back to its one sample at t_0.
    fn restart(&mut self) {
        let (q, qd) = self.start;
        let first = self.sample(0, q, qd);
        self.path.clear();
        self.path.push(first);
        self.first = 0;
    }

    /// The period index one past the last sample integrated.
    fn end(&self) -> u64 {
        self.first + self.path.len() as u64
    }

    /// The drive.
    pub fn drive(&self) -> &Drive<M> {
        &self.drive
    }
    /// The servo.
    pub fn servo(&self) -> Servo {
        self.servo
    }
    /// The master's arm.
    pub fn arm(&self) -> &MasterArm<M> {
        &self.arm
    }
    /// The samples integrated and kept (t_0 onward, but for a windowed path).
    pub fn path(&self) -> &[MasterSample<M>] {
        &self.path
    }

    /// The sample at t_k with the drive's torque there.
    fn sample(&self, k: u64, q: Vector<f64, M>, qd: Vector<f64, M>) -> MasterSample<M> {
        let tau = self
            .drive
            .torque(&*self.arm, self.stepping.time(k), &q, &qd);
        MasterSample {
            q,
            qd,
            a: self.arm.forward_dynamics(&q, &qd, &tau),
            tau,
            given: false,
        }
    }

    /// Integrates the path up to t_k.
    pub fn extend_to(&mut self, k: u64) {
        let s = self.stepping;
        while self.end() <= k {
            let j = self.end() - 1;
            let last = self.path[self.path.len() - 1];
            let (mut q, mut qd) = (last.q, last.qd);
            if last.given || self.servo == Servo::Sampled {
                integrate_held_torque_from(
                    s.integrator,
                    &*self.arm,
                    &mut q,
                    &mut qd,
                    &last.tau,
                    Some(last.a),
                    s.dt,
                    s.substeps,
                );
            } else {
                let servo = ContinuousServo {
                    master: self,
                    start: s.time(j),
                };
                integrate_accelerations(
                    s.integrator,
                    &mut q,
                    &mut qd,
                    &servo,
                    Some(last.a),
                    s.dt,
                    s.substeps,
                );
            }
            let next = self.sample(j + 1, q, qd);
            self.path.push(next);
            // A path reached past MASTER_PATH_SAMPLES (a run stepped or set far beyond its
            // horizon) becomes a window too: memory stays bounded however far it goes.
            self.windowed |= self.end() > MASTER_PATH_SAMPLES;
            if self.windowed && self.path.len() >= 2 * MASTER_WINDOW {
                let drop = self.path.len() - MASTER_WINDOW;
                self.path.drain(..drop);
                self.first += drop as u64;
            }
        }
    }

    /// Makes t_k's sample one the path holds: integrated up to it, or, where a window
    /// has passed it, integrated again from t_0 (a path that was never given a torque).
    fn keep(&mut self, k: u64) {
        if k < self.first {
            self.restart();
        }
        self.extend_to(k);
    }

    /// Holds `tau` on the master over [t_k, t_{k+1}) in place of its drive (an operator's
    /// hand): a0(t_k) becomes the forward dynamics with `tau`, and the path after t_k is
    /// integrated again when it is read. `k` must be reached already.
    pub fn hold_torque(&mut self, k: u64, tau: Vector<f64, M>) {
        self.keep(k);
        let i = (k - self.first) as usize;
        self.path.truncate(i + 1);
        let at = &mut self.path[i];
        at.a = self.arm.forward_dynamics(&at.q, &at.qd, &tau);
        at.tau = tau;
        at.given = true;
    }

    /// The sample at t_k (the last integrated one beyond it, [`Leader::reach`] first; one
    /// a window has passed is integrated again from t_0, slowly).
    pub fn at(&self, k: u64) -> MasterSample<M> {
        if k < self.first {
            let mut again = self.clone();
            again.restart();
            again.extend_to(k);
            return again.path[(k - again.first) as usize];
        }
        let last = self.path.len() - 1;
        self.path[((k - self.first) as usize).min(last)]
    }

    /// The index k of the sampling instant nearest t (0 before t_0).
    pub fn period_at(&self, t: f64) -> u64 {
        libm::round(t / self.stepping.dt).max(0.0) as u64
    }

    /// The sampled jerk ‖a0(t_k) − a0(t_{k−1})‖ / h at t_k (0 at t_0).
    pub fn jerk_at(&self, k: u64) -> Vector<f64, M> {
        if k == 0 {
            return Vector::<f64, M>::zeros();
        }
        (self.at(k).a - self.at(k - 1).a) / self.stepping.dt
    }

    /// What A2 needs measured over the first `periods` periods: the largest
    /// ‖a0(t_{k+1}) − a0(t_k)‖ / h, where it is, and the last period where it reaches `beta`.
    pub fn measured_jerk(&self, periods: u64, beta: f64) -> MeasuredJerk {
        let mut out = MeasuredJerk {
            max: 0.0,
            at: 0.0,
            last_at_least_beta: None,
        };
        // A windowed path is measured by integrating a copy of its own from t_0 as it goes.
        let mut stream = self.windowed.then(|| {
            let mut copy = self.clone();
            copy.restart();
            copy
        });
        let upto = match &stream {
            Some(_) => periods,
            None => periods.min(self.end() - 1),
        };
        for k in 1..=upto {
            let j = match &mut stream {
                Some(copy) => {
                    copy.extend_to(k);
                    copy.jerk_at(k).norm()
                }
                None => self.jerk_at(k).norm(),
            };
            // A master that left the finite numbers has the largest jerk of all.
            let j = if j.is_nan() { f64::INFINITY } else { j };
            let t = self.stepping.time(k - 1);
            if j > out.max {
                out.max = j;
                out.at = t;
            }
            if j >= beta {
                out.last_at_least_beta = Some(t);
            }
        }
        out
    }
}

/// The master under its continuous servo over the period starting at `start`: the drive's
/// torque at each stage's time and state.
struct ContinuousServo<'a, const M: usize> {
    master: &'a MasterLeader<M>,
    start: f64,
}

impl<const M: usize> AccelerationLaw<f64, M> for ContinuousServo<'_, M> {
    fn acceleration(&self, since: f64, q: &Vector<f64, M>, qd: &Vector<f64, M>) -> Vector<f64, M> {
        let arm = &*self.master.arm;
        let tau = self.master.drive.torque(arm, self.start + since, q, qd);
        arm.forward_dynamics(q, qd, &tau)
    }
}

/// The master's measured jerk over a horizon: assumption A2, after the fact.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeasuredJerk {
    /// max_k ‖a0(t_{k+1}) − a0(t_k)‖ / h (∞ where a0 is not finite).
    pub max: f64,
    /// The t_k of the largest.
    pub at: f64,
    /// The last t_k where it reaches β.
    pub last_at_least_beta: Option<f64>,
}

/// The leader of a scenario: an analytic curve or a master arm (shared between the copies
/// of a run, the sweep's packs and threads).
#[derive(Clone, Debug)]
pub enum TeamLeader<const M: usize> {
    /// One of the analytic leaders.
    Curve(StandardLeader<f64, M>),
    /// A master arm.
    Master(Arc<MasterLeader<M>>),
}

impl<const M: usize> MasterLeader<M> {
    /// This master with its path up to t_k only (for a run that changes it there: what comes
    /// after is integrated again anyway).
    fn cut_at(&self, k: u64) -> MasterLeader<M> {
        let keep = if k < self.first {
            0
        } else {
            ((k - self.first) as usize + 1).min(self.path.len())
        };
        let mut cut = MasterLeader {
            arm: Arc::clone(&self.arm),
            drive: self.drive,
            servo: self.servo,
            stepping: self.stepping,
            start: self.start,
            first: self.first,
            windowed: self.windowed,
            path: self.path[..keep].to_vec(),
        };
        if keep == 0 {
            cut.restart();
        }
        cut
    }
}

impl<const M: usize> TeamLeader<M> {
    /// Holds `tau` on the master over [t_k, t_{k+1}) ([`MasterLeader::hold_torque`]), this
    /// copy's own path from then on (a shared one is copied up to t_k, not whole). `false`
    /// where the leader is an analytic curve.
    pub fn hold_master_torque(&mut self, k: u64, tau: Vector<f64, M>) -> bool {
        let TeamLeader::Master(m) = self else {
            return false;
        };
        if Arc::get_mut(m).is_none() {
            *m = Arc::new(m.cut_at(k));
        }
        match Arc::get_mut(m) {
            Some(own) => {
                own.hold_torque(k, tau);
                true
            }
            None => false,
        }
    }

    /// The master arm, if the leader is one.
    pub fn master(&self) -> Option<&MasterLeader<M>> {
        match self {
            TeamLeader::Master(m) => Some(m),
            TeamLeader::Curve(_) => None,
        }
    }
    /// The master arm for changing its path (this copy's own from then on).
    pub fn master_mut(&mut self) -> Option<&mut MasterLeader<M>> {
        match self {
            TeamLeader::Master(m) => Some(Arc::make_mut(m)),
            TeamLeader::Curve(_) => None,
        }
    }
}

impl<const M: usize> Leader<f64, M> for TeamLeader<M> {
    #[inline]
    fn state(&self, t: f64) -> LeaderState<f64, M> {
        match self {
            TeamLeader::Curve(c) => c.state(t),
            TeamLeader::Master(m) => master_state(m, t),
        }
    }

    fn jerk_bound(&self, horizon: f64) -> f64 {
        match self {
            TeamLeader::Curve(c) => c.jerk_bound(horizon),
            TeamLeader::Master(m) => {
                let periods = m.period_at(horizon);
                m.measured_jerk(periods, f64::INFINITY).max
            }
        }
    }

    #[inline]
    fn reach(&mut self, k: u64) {
        if let TeamLeader::Master(m) = self
            && m.end() <= k
        {
            Arc::make_mut(m).extend_to(k);
        }
    }
}

/// The master's (q0, q̇0, a0) at the sampling instant nearest t, and its sampled jerk.
#[inline(never)]
fn master_state<const M: usize>(m: &MasterLeader<M>, t: f64) -> LeaderState<f64, M> {
    let k = m.period_at(t);
    let s = m.at(k);
    LeaderState {
        position: s.q,
        velocity: s.qd,
        acceleration: s.a,
        jerk: m.jerk_at(k.min(m.end() - 1)),
    }
}
