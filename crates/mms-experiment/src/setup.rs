//! What a sweep computes once and every run borrows: sizes, the time grid, the dwell
//! intervals, the settle tolerances and window, the estimator bound's inputs (the extremes of
//! L + diag P in graph 0, the leader's jerk bound), and what the notes of a summary need.

use mms_core::with_joints;
use mms_scenario::{
    Assumption, BoundSetup, DwellInterval, LeaderSpec, PositionLimits, Scenario, Warning,
};
use serde::{Deserialize, Serialize};

/// A master arm's jerk as the runs saw it (assumption A2 after the fact): every run reads
/// the same master path, so it is measured once.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct MasterJerk {
    /// max_k ‖a0(t_{k+1}) − a0(t_k)‖ / h over the horizon (∞, `null` in JSON, where a0 left
    /// the finite numbers).
    pub max: f64,
    /// The t_k where it is largest (s).
    pub at: f64,
    /// β.
    pub beta: f64,
    /// The last t_k where it reaches β (s), if it does.
    pub last_at_least_beta: Option<f64>,
}

impl MasterJerk {
    /// Measures the master of `scenario`, if its leader is one.
    pub fn of(scenario: &Scenario) -> Option<MasterJerk> {
        if !matches!(scenario.leader, LeaderSpec::Arm { .. }) {
            return None;
        }
        let beta = scenario.controller.beta;
        let periods = scenario.periods();
        with_joints!(scenario.joints(), M => {
            let leader = scenario.leader_model::<M>();
            leader.master().map(|m| {
                let j = m.measured_jerk(periods, beta);
                MasterJerk {
                    max: j.max,
                    at: j.at,
                    beta,
                    last_at_least_beta: j.last_at_least_beta,
                }
            })
        }, otherwise => None)
    }

    /// A2 holds on the measured jerk: β above it.
    pub fn holds(&self) -> bool {
        self.max < self.beta
    }

    /// The A2 warning where it does not hold.
    pub fn warning(&self) -> Option<Warning> {
        let num = mms_scenario::num;
        (!self.holds()).then(|| Warning {
            assumption: Assumption::A2,
            message: format!(
                "the master's measured jerk max ‖Δa0‖/h = {} (at t = {} s) reaches beta = {}{}",
                num(self.max),
                num(self.at),
                num(self.beta),
                match self.last_at_least_beta {
                    Some(t) if t > self.at => format!(", and is >= beta until t = {} s", num(t)),
                    _ => String::new(),
                }
            ),
        })
    }
}

/// The per-scenario set-up, built once by [`crate::Experiment::new`].
#[derive(Clone, Debug, PartialEq)]
pub struct Setup {
    /// The scenario's name.
    pub name: String,
    /// Number of agents n.
    pub agents: usize,
    /// Joints per agent m.
    pub joints: usize,
    /// Sampling period h (s).
    pub dt: f64,
    /// Periods of the horizon.
    pub periods: u64,
    /// The formations' dwell intervals within the horizon.
    pub dwell_intervals: Vec<DwellInterval>,
    /// When each formation but the last ends (the instants' dwell interval is
    /// `mms_core::piece_at(untils, t, dt)`, as the simulation's).
    pub formation_untils: Vec<f64>,
    /// Settle tolerances, in the order of `mms_core::Metric::ALL`.
    pub tolerances: [f64; 5],
    /// The ultimate bound's window `settle.window` (s).
    pub window: f64,
    /// `settle.hold` (s): the least time under tolerance before a dwell interval's end for a
    /// run to count as settled in it.
    pub hold: f64,
    /// What T_f needs (for a master arm, its measured jerk).
    pub bound: BoundSetup,
    /// A master arm's measured jerk against β (`None` for an analytic leader).
    pub master_jerk: Option<MasterJerk>,
    /// The agents' joint position ranges, where any is bounded: each run counts the
    /// recorded instants with a joint outside its range.
    pub position_limits: Option<PositionLimits>,
    /// The scenario uses the explicit discretisation.
    pub explicit: bool,
    /// Broken assumptions (A1, A2, the ideal plant and network), for the notes.
    pub broken_assumptions: Vec<Warning>,
    /// The sweep block's default run count and seed.
    pub default_runs: u64,
    /// The sweep block's default seed.
    pub default_seed: u64,
}

impl Setup {
    /// Computes the set-up of a scenario (the only place that does).
    pub fn new(scenario: &Scenario) -> Setup {
        let master_jerk = MasterJerk::of(scenario);
        let mut broken_assumptions: Vec<Warning> = scenario
            .warnings()
            .iter()
            .filter(|w| {
                !matches!(
                    w.assumption,
                    Assumption::Alpha1
                        | Assumption::Alpha2
                        | Assumption::PhysicalInertia
                        | Assumption::JointLimits
                )
            })
            // A master's A2 before the run is an estimate: the measured one replaces it.
            .filter(|w| master_jerk.is_none() || w.assumption != Assumption::A2)
            .cloned()
            .collect();
        broken_assumptions.extend(master_jerk.and_then(|j| j.warning()));
        let mut bound = scenario.bound_setup();
        if let Some(j) = master_jerk {
            bound.jerk_sup = j.max;
        }
        Setup {
            name: scenario.name.clone(),
            agents: scenario.agents(),
            joints: scenario.joints(),
            dt: scenario.simulation.dt,
            periods: scenario.periods(),
            dwell_intervals: scenario.dwell_intervals(),
            formation_untils: scenario.formations.iter().filter_map(|f| f.until).collect(),
            tolerances: scenario.tolerances(),
            window: scenario.settle_window(),
            hold: scenario.settle.hold,
            bound,
            master_jerk,
            position_limits: scenario.position_limits(),
            explicit: scenario.simulation.discretization == mms_core::Discretization::Explicit,
            broken_assumptions,
            default_runs: scenario.sweep.runs,
            default_seed: scenario.sweep.seed,
        }
    }
}
