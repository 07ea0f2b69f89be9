//! What a sweep computes once and every run borrows: sizes, the time grid, the dwell
//! intervals, the settle tolerances and window, the estimator bound's inputs (the extremes of
//! L + diag P in graph 0, the leader's jerk bound), and what the notes of a summary need.

use mms_scenario::{Assumption, BoundSetup, DwellInterval, PositionLimits, Scenario, Warning};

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
    /// What T_f needs.
    pub bound: BoundSetup,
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
        let broken_assumptions = scenario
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
            .cloned()
            .collect();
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
            bound: scenario.bound_setup(),
            position_limits: scenario.position_limits(),
            explicit: scenario.simulation.discretization == mms_core::Discretization::Explicit,
            broken_assumptions,
            default_runs: scenario.sweep.runs,
            default_seed: scenario.sweep.seed,
        }
    }
}
