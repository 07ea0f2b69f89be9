//! The scenario as plain data (docs/scenario.md): what the loader returns after validation. Every
//! type serialises back to the file format, so [`crate::Scenario::to_value`] round-trips
//! through [`crate::Scenario::from_value`].

pub use crate::arm::ArmSpec;
pub use crate::imperfections::ImperfectionsSpec;
use mms_core::{Discretization, Integrator, Shaping};
use serde::Serialize;
use serde::ser::{SerializeMap, Serializer};

/// A validated scenario: one experiment, as described in its file.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Scenario {
    /// `name`: a short identifier.
    pub name: String,
    /// `description`: free text (default empty).
    pub description: String,
    /// `agents`: how many arms and their model.
    pub agents: AgentsSpec,
    /// `graph`: the graph and pinning, piece after piece (one piece for a fixed graph).
    #[serde(serialize_with = "serialize_graph")]
    pub graph: Vec<GraphPieceSpec>,
    /// `leader`: the leader's trajectory x0(t).
    pub leader: LeaderSpec,
    /// `formations`: the formations, in the order they are in force.
    pub formations: Vec<FormationSpec>,
    /// `controller`: the gains of the law (eqs. 1.6–1.8).
    pub controller: ControllerSpec,
    /// `simulation`: time stepping (docs/model.md#sampled-data-stepping).
    pub simulation: SimulationSpec,
    /// `initial`: how the initial states are drawn.
    pub initial: InitialSpec,
    /// `settle`: the settle tolerances of the five errors.
    pub settle: SettleSpec,
    /// `sweep`: Monte-Carlo size and seed.
    pub sweep: SweepSpec,
    /// `imperfections`: what makes the plant or the network imperfect (absent: ideal).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub imperfections: Option<ImperfectionsSpec>,
}

/// A fixed graph is written as one object, a switching one as a list.
fn serialize_graph<S: Serializer>(pieces: &[GraphPieceSpec], s: S) -> Result<S::Ok, S::Error> {
    match pieces {
        [one] if one.until.is_none() => one.serialize(s),
        _ => pieces.serialize(s),
    }
}

/// `agents`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct AgentsSpec {
    /// `count`: the number of agents n (≥ 1).
    pub count: usize,
    /// `arm` (every agent the same) or `arms` (one per agent, all with the same m).
    #[serde(flatten)]
    pub team: Team,
}

/// The agents' arms.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub enum Team {
    /// `arm`: every agent has this arm.
    #[serde(rename = "arm")]
    Same(ArmSpec),
    /// `arms`: agent i has `arms[i]`.
    #[serde(rename = "arms")]
    PerAgent(Vec<ArmSpec>),
}

impl Team {
    /// Agent i's arm (`None` past the end of a per-agent list).
    pub fn arm(&self, i: usize) -> Option<&ArmSpec> {
        match self {
            Team::Same(a) => Some(a),
            Team::PerAgent(arms) => arms.get(i),
        }
    }
}

impl AgentsSpec {
    /// Agent i's arm.
    pub fn arm(&self, i: usize) -> &ArmSpec {
        match &self.team {
            Team::Same(a) => a,
            Team::PerAgent(arms) => &arms[i],
        }
    }

    /// The number of joints m of every arm.
    pub fn joints(&self) -> usize {
        self.arm(0).joints()
    }
}

/// The parameters of a `planar2` arm (docs/model.md#agents), SI units.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Planar2Spec {
    /// Mass of link 1 (kg, > 0).
    pub m1: f64,
    /// Mass of link 2 (kg, > 0).
    pub m2: f64,
    /// Length of link 1 (m, > 0).
    pub l1: f64,
    /// Length of link 2 (m, > 0).
    pub l2: f64,
    /// Joint 1 to the centre of mass of link 1 (m, > 0).
    pub lc1: f64,
    /// Joint 2 to the centre of mass of link 2 (m, > 0).
    pub lc2: f64,
    /// Inertia of link 1 about its centre of mass (kg·m², ≥ 0).
    pub i1: f64,
    /// Inertia of link 2 about its centre of mass (kg·m², ≥ 0).
    pub i2: f64,
    /// Gravitational acceleration (m/s²).
    pub g: f64,
}

/// One graph of the schedule: W and P on [previous until, `until`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GraphPieceSpec {
    /// `until`: end of the interval (s); `None` for the last graph.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub until: Option<f64>,
    /// `edges`: undirected weighted edges.
    pub edges: Vec<EdgeSpec>,
    /// `pinning`: p_i ≥ 0 per agent (p_i > 0: agent i hears the leader).
    pub pinning: Vec<f64>,
}

/// An undirected edge i–j with weight w_ij = w_ji ≥ 0, written `[i, j, w]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EdgeSpec {
    /// Agent i (0-based).
    pub i: usize,
    /// Agent j (0-based, ≠ i).
    pub j: usize,
    /// w_ij (default 1).
    pub weight: f64,
}

impl Serialize for EdgeSpec {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        (self.i, self.j, self.weight).serialize(s)
    }
}

/// `leader`, tagged by `type`: x0(t) in joint space (rad).
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "type", rename_all = "kebab-case")]
pub enum LeaderSpec {
    /// x0 = center + R (cos ωt, sin ωt) on two joints, the others at `center` (the paper:
    /// R = 30, ω = 0.05π).
    Circle {
        /// R (rad).
        radius: f64,
        /// ω (rad/s).
        omega: f64,
        /// Centre (rad, m entries; default 0).
        center: Vec<f64>,
        /// The two joints (0-based) of the circle's plane (default [0, 1]).
        joints: [usize; 2],
    },
    /// x0 = position.
    Constant {
        /// The position (rad, m entries).
        position: Vec<f64>,
    },
    /// x0,k(t) = Σ_i c_ki tⁱ.
    Polynomial {
        /// Per axis (m rows), lowest order first, at most `MAX_POLY_COEFFS` each.
        coefficients: Vec<Vec<f64>>,
    },
    /// x0,k(t) = offset_k + A_k sin(ω_k t + φ_k).
    Sinusoid {
        /// A_k (rad).
        amplitude: Vec<f64>,
        /// ω_k (rad/s).
        omega: Vec<f64>,
        /// φ_k (rad, default 0).
        phase: Vec<f64>,
        /// offset_k (rad, default 0).
        offset: Vec<f64>,
    },
    /// A master arm (the paper's remark after Corollary 2): x0 = q0, v0 = q̇0 of a manipulator
    /// with the team's joint count, driven by `drive`.
    Arm {
        /// The master's arm.
        arm: Box<ArmSpec>,
        /// Its state at t = 0.
        initial: MasterInitialSpec,
        /// What drives it.
        drive: DriveSpec,
    },
}

/// `leader.initial` of a master arm: (q0, q̇0) at t = 0.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MasterInitialSpec {
    /// q0(0) (rad, m entries).
    pub q: Vec<f64>,
    /// q̇0(0) (rad/s, m entries; default 0).
    pub qd: Vec<f64>,
}

/// `leader.drive` of a master arm, tagged by `type`.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "type", rename_all = "kebab-case")]
pub enum DriveSpec {
    /// Computed-torque tracking of an analytic leader.
    Track {
        /// The leader tracked (an analytic one: circle, constant, polynomial, sinusoid).
        reference: Box<LeaderSpec>,
        /// kp (1/s², > 0).
        kp: f64,
        /// kd (1/s, > 0).
        kd: f64,
        /// When τ0 is evaluated (default continuous).
        servo: mms_core::Servo,
    },
    /// τ0(t) = offset + amplitude ⊙ sin(2π f t + phase), open loop.
    Torque {
        /// N·m, m entries (default 0).
        offset: Vec<f64>,
        /// N·m, m entries.
        amplitude: Vec<f64>,
        /// f (Hz).
        frequency: f64,
        /// rad, m entries (default 0).
        phase: Vec<f64>,
        /// When τ0 is evaluated (default continuous).
        servo: mms_core::Servo,
    },
}

impl DriveSpec {
    /// The servo.
    pub fn servo(&self) -> mms_core::Servo {
        match self {
            DriveSpec::Track { servo, .. } | DriveSpec::Torque { servo, .. } => *servo,
        }
    }
}

/// One formation F_s and the end of its dwell interval.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FormationSpec {
    /// `until`: end of the dwell interval (s); `None` for the last formation.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub until: Option<f64>,
    /// `offsets`: η_si per agent (n rows of m; rad), summing to 0.
    pub offsets: Vec<Vec<f64>>,
}

/// `controller`: the gains of eqs. 1.6–1.8.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ControllerSpec {
    /// α1 (> 0; the paper's theorem wants 0 < α1 < 1).
    pub alpha1: f64,
    /// α2 if given (> 0); else 2α1/(α1 + 1).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub alpha2: Option<f64>,
    /// Estimator gain β (> 0; A2 wants β > sup‖ȧ0‖).
    pub beta: f64,
    /// φ.
    pub phi: Shaping<f64>,
    /// ψ.
    pub psi: Shaping<f64>,
}

/// `simulation`: time stepping (docs/model.md#sampled-data-stepping).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SimulationSpec {
    /// Sampling period h (s, > 0).
    pub dt: f64,
    /// Horizon (s, ≥ dt).
    pub duration: f64,
    /// Plant integrator (default rk4).
    pub integrator: Integrator,
    /// Plant sub-steps per period (≥ 1, default 1).
    pub substeps: u32,
    /// Discretisation of the law (default explicit).
    pub discretization: Discretization,
}

/// `initial`: q_i, q̇_i, a_i at t = 0.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct InitialSpec {
    /// Joint positions (rad).
    pub q: InitialValueSpec,
    /// Joint velocities (rad/s).
    pub qd: InitialValueSpec,
    /// Estimates of the leader's acceleration (rad/s²).
    pub a: InitialValueSpec,
}

/// One initial variable: every element uniform on [low, high], each joint uniform on its
/// own range, or given.
#[derive(Clone, Debug, PartialEq)]
pub enum InitialValueSpec {
    /// `{"uniform": [low, high]}`, low ≤ high.
    Uniform {
        /// Lower end.
        low: f64,
        /// Upper end.
        high: f64,
    },
    /// `{"uniform": [[low_1, high_1], …, [low_m, high_m]]}`: joint j of every agent uniform
    /// on [low_j, high_j].
    PerJoint(Vec<(f64, f64)>),
    /// An explicit n × m array.
    Explicit(Vec<Vec<f64>>),
}

impl InitialValueSpec {
    /// The ranges a uniform variable is drawn from, element k of a row-major n × m array from
    /// `ranges[k % ranges.len()]`: one for every element, or one per joint; none for an
    /// explicit array.
    pub fn ranges(&self) -> Vec<(f64, f64)> {
        match self {
            InitialValueSpec::Uniform { low, high } => vec![(*low, *high)],
            InitialValueSpec::PerJoint(ranges) => ranges.clone(),
            InitialValueSpec::Explicit(_) => Vec::new(),
        }
    }
}

impl Serialize for InitialValueSpec {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            InitialValueSpec::Uniform { low, high } => {
                let mut map = s.serialize_map(Some(1))?;
                map.serialize_entry("uniform", &[low, high])?;
                map.end()
            }
            InitialValueSpec::PerJoint(ranges) => {
                let pairs: Vec<[f64; 2]> = ranges.iter().map(|&(l, h)| [l, h]).collect();
                let mut map = s.serialize_map(Some(1))?;
                map.serialize_entry("uniform", &pairs)?;
                map.end()
            }
            InitialValueSpec::Explicit(rows) => rows.serialize(s),
        }
    }
}

/// `settle`: the tolerance of each error (docs/model.md#errors-and-settle-times), all > 0, in the units of the error,
/// and the window of the ultimate bound.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SettleSpec {
    /// e_F (rad).
    pub formation: f64,
    /// e_C (rad).
    pub centroid: f64,
    /// e_V (rad/s).
    pub velocity: f64,
    /// e_A (rad/s²).
    pub estimator: f64,
    /// e_Q (rad).
    pub tracking: f64,
    /// The ultimate bound's window (s, > 0): the max and RMS of each error over the last
    /// `window` seconds of each dwell interval. Optional in the file, default
    /// [`DEFAULT_SETTLE_WINDOW`]; the canonical form always writes it.
    pub window: f64,
    /// The hold (s, ≥ 0): a run counts as settled in a dwell interval only if its error stays
    /// under tolerance for at least `hold` seconds before the interval's end. Optional,
    /// default 0 (under tolerance at the interval's last instant); the canonical form
    /// writes it only when it is not 0.
    #[serde(skip_serializing_if = "is_zero")]
    pub hold: f64,
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

/// `settle.window` when the file leaves it out (s).
pub const DEFAULT_SETTLE_WINDOW: f64 = 1.0;

/// `sweep`: Monte-Carlo size and seed (docs/model.md#monte-carlo-runs).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct SweepSpec {
    /// Number of runs (≥ 1).
    pub runs: u64,
    /// Seed S (≥ 0).
    pub seed: u64,
}
