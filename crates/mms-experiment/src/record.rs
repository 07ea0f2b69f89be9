//! The one trajectory recorder of mms (the CLI's `simulate --out/--plot` and Python's
//! `Simulation.run`): the state and errors at t_k, k = k0, k0 + every, …, and always the
//! last instant, each row with the torque held from t_k on (over [t_k, t_{k+1})).

use crate::setup::Setup;
use crate::simulation::{AnySimulation, Var};
use crate::ultimate::{UltimateBound, UltimateDetector};
use mms_core::{Errors, Metric};

/// A recorded run, in row-major flat buffers: sample s, agent i, joint j of `q` is
/// `q[(s · n + i) · m + j]`.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Trajectory {
    /// Number of agents n.
    pub agents: usize,
    /// Joints per agent m.
    pub joints: usize,
    /// Period indices k of the samples.
    pub k: Vec<u64>,
    /// t_k (s).
    pub t: Vec<f64>,
    /// q_i at the samples.
    pub q: Vec<f64>,
    /// q̇_i.
    pub qd: Vec<f64>,
    /// a_i.
    pub a: Vec<f64>,
    /// τ_i held from each sample's instant on.
    pub tau: Vec<f64>,
    /// The five errors per sample, in the order of [`Metric::ALL`].
    pub errors: [Vec<f64>; 5],
    /// A master arm's path at the samples (`None` for an analytic leader).
    pub master: Option<MasterTrajectory>,
}

/// What a master arm did at the samples of a [`Trajectory`], m values per sample each.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct MasterTrajectory {
    /// q0.
    pub q: Vec<f64>,
    /// q̇0.
    pub qd: Vec<f64>,
    /// a0: the forward dynamics at t_k with τ0 of t_k (what pinned agents received).
    pub a: Vec<f64>,
    /// τ0 at t_k (the drive's, or the one given for the period).
    pub tau: Vec<f64>,
}

impl MasterTrajectory {
    /// Appends the master's values at t (its torque known once the period is stepped).
    fn push<S: AnySimulation + ?Sized>(&mut self, sim: &S, t: f64) {
        let v = sim.leader_at(t);
        self.q.extend_from_slice(&v.position);
        self.qd.extend_from_slice(&v.velocity);
        self.a.extend_from_slice(&v.acceleration);
        match v.torque {
            Some(tau) => self.tau.extend_from_slice(&tau),
            None => self
                .tau
                .extend(core::iter::repeat_n(f64::NAN, v.position.len())),
        }
    }
}

impl Trajectory {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// No samples.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// Sample s of one of `q`, `qd`, `a`, `tau` (n × m).
    pub fn sample<'a>(&self, values: &'a [f64], s: usize) -> &'a [f64] {
        let size = self.agents * self.joints;
        &values[s * size..(s + 1) * size]
    }

    /// The errors of sample s.
    pub fn errors_at(&self, s: usize) -> [f64; 5] {
        core::array::from_fn(|m| self.errors[m][s])
    }

    /// One metric over the samples.
    pub fn metric(&self, m: Metric) -> &[f64] {
        &self.errors[m as usize]
    }

    /// The ultimate bounds of the recorded samples, per dwell interval of `setup` and
    /// metric: the sweep's definition applied to the samples after t = 0 (recorded every
    /// period, they are the sweep's values for this run).
    pub fn ultimate(&self, setup: &Setup) -> Vec<[Option<UltimateBound>; 5]> {
        let intervals = &setup.dwell_intervals;
        let mut out = vec![[None; 5]; intervals.len()];
        let mut detector = UltimateDetector::new(setup.window, setup.dt);
        for s in 0..self.len() {
            if self.k[s] == 0 {
                continue;
            }
            let t = self.t[s];
            let i = mms_core::piece_at(&setup.formation_untils, t, setup.dt);
            if let Some(iv) = intervals.get(i) {
                detector.observe(i, iv.end, t, &self.errors_at(s), &mut out);
            }
        }
        detector.finish(&mut out);
        out
    }
}

/// Records a trajectory while a run is stepped: [`Recorder::start`] at the first instant,
/// [`Recorder::observe`] after every step, [`Recorder::finish`] at the end.
#[derive(Debug)]
pub struct Recorder {
    traj: Trajectory,
    k0: u64,
    every: u64,
    /// The current instant: its state, kept so that the last finite instant of a run that
    /// diverges can still be recorded.
    last_k: u64,
    last_t: f64,
    last_errors: Errors<f64>,
    last: [Vec<f64>; 3],
    /// Whether the current instant's state was recorded (its torque comes after the step).
    last_recorded: bool,
    scratch: Vec<f64>,
}

impl Recorder {
    /// Starts recording at the simulation's current instant, every `every` (≥ 1) periods;
    /// `samples` reserves room.
    pub fn start<S: AnySimulation + ?Sized>(sim: &S, every: u64, samples: usize) -> Recorder {
        let (n, m) = (sim.agents(), sim.joints());
        let state = || Vec::with_capacity(samples * n * m);
        let mut rec = Recorder {
            traj: Trajectory {
                agents: n,
                joints: m,
                k: Vec::with_capacity(samples),
                t: Vec::with_capacity(samples),
                q: state(),
                qd: state(),
                a: state(),
                tau: state(),
                errors: core::array::from_fn(|_| Vec::with_capacity(samples)),
                master: sim.has_master().then(MasterTrajectory::default),
            },
            k0: sim.period(),
            every: every.max(1),
            last_k: 0,
            last_t: 0.0,
            last_errors: sim.errors(),
            last: core::array::from_fn(|_| vec![0.0; n * m]),
            last_recorded: false,
            scratch: vec![0.0; n * m],
        };
        rec.at_instant(sim, &sim.errors());
        rec
    }

    /// Keeps the instant the simulation is at; records it if it is on the grid.
    fn at_instant<S: AnySimulation + ?Sized>(&mut self, sim: &S, errors: &Errors<f64>) {
        self.last_k = sim.period();
        self.last_t = sim.time();
        self.last_errors = *errors;
        for (buf, var) in self.last.iter_mut().zip([Var::Q, Var::Qd, Var::A]) {
            sim.read(var, buf);
        }
        self.last_recorded = (self.last_k - self.k0).is_multiple_of(self.every);
        if self.last_recorded {
            self.push_last();
        }
    }

    fn push_last(&mut self) {
        let t = &mut self.traj;
        t.k.push(self.last_k);
        t.t.push(self.last_t);
        t.q.extend_from_slice(&self.last[0]);
        t.qd.extend_from_slice(&self.last[1]);
        t.a.extend_from_slice(&self.last[2]);
        for (buf, v) in t.errors.iter_mut().zip(self.last_errors.values()) {
            buf.push(v);
        }
    }

    /// After a step: the torque of the period just ended completes the previous row, then
    /// the new instant.
    pub fn observe<S: AnySimulation + ?Sized>(&mut self, sim: &S, errors: &Errors<f64>) {
        if self.last_recorded {
            sim.read(Var::Tau, &mut self.scratch);
            self.traj.tau.extend_from_slice(&self.scratch);
            if let Some(master) = &mut self.traj.master {
                master.push(sim, self.last_t);
            }
        }
        self.at_instant(sim, errors);
    }

    /// Ends the recording: the last instant (the last finite one if the run diverged) is
    /// always a row; its torque is the one the law would hold from it on, or, after a
    /// divergence, the torque of the diverging period. The simulation's [`Var::Tau`] keeps
    /// its meaning (the last period's torques).
    pub fn finish<S: AnySimulation + ?Sized>(mut self, sim: &mut S, diverged: bool) -> Trajectory {
        if !self.last_recorded {
            self.push_last();
        }
        if diverged {
            sim.read(Var::Tau, &mut self.scratch);
        } else {
            let held = sim.to_vec(Var::Tau);
            sim.control();
            sim.read(Var::Tau, &mut self.scratch);
            sim.write(Var::Tau, &held);
        }
        self.traj.tau.extend_from_slice(&self.scratch);
        if let Some(master) = &mut self.traj.master {
            master.push(sim, self.last_t);
        }
        self.traj
    }
}
