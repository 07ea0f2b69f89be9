//! # mms-scenario
//!
//! The scenario file format of mms (docs/scenario.md) and its one loader, used by the CLI and the
//! Python binding alike: a JSON object describing the agents and their model, the graph
//! (fixed or switching), the leader, the formations and when they switch, the control law
//! and its gains, the time stepping, the initial-state distribution, the settle tolerances
//! and the sweep size.
//!
//! - Loading ([`Scenario::from_json`], [`Scenario::from_path`], with `key=VALUE`
//!   overrides) validates every key, type, count, shape and range; a problem is a
//!   [`ScenarioError`] that names the field path (`graph.edges[2]: agent 7 out of range
//!   0..6`). Unknown keys are errors.
//! - Breaking one of the paper's assumptions (A1, A2, α1 ∉ (0, 1), α2 ≠ 2α1/(α1 + 1)) is
//!   not an error but a [`Warning`] ([`Scenario::warnings`]).
//! - [`Scenario::facts`] derives what the CLI and Python show: n, m, α2, eig(L + diag P)
//!   and the unreachable agents per graph interval, sup‖ȧ0‖ against β, the dwell intervals,
//!   the estimator's settling bound.
//! - The builders ([`Scenario::topology`], [`Scenario::leader_model`], ...) make the core's
//!   parts for any joint count; [`Scenario::initial_state`] is the initial state of run k
//!   of a sweep. The simulation is assembled by the experiment layer (`mms-experiment`).
//!
//! ```
//! let paper = mms_scenario::Scenario::paper();
//! assert_eq!((paper.agents(), paper.joints()), (6, 2));
//! assert!(paper.warnings().is_empty());
//! let err = mms_scenario::Scenario::from_json_with_overrides(
//!     mms_scenario::PAPER_JSON,
//!     &["simulation.dt=-0.01".to_owned()],
//! )
//! .unwrap_err();
//! assert_eq!(err.to_string(), "simulation.dt: must be > 0, got -0.01");
//! ```
#![warn(missing_docs)]

mod arm;
mod build;
mod error;
mod facts;
mod fingerprint;
mod generated;
pub mod generators;
mod imperfections;
mod initial;
mod limits;
mod names;
mod overrides;
mod reader;
mod schema;
mod spec;
mod validate;
mod warnings;

pub use arm::{
    AnyArm, ArmSpec, LoadedUrdf, PayloadSpec, PlanarLinkSpec, SUPPORTED_JOINTS, TeamArm,
};
pub use build::vector;
pub use error::ScenarioError;
pub use facts::{
    BoundSetup, DwellInterval, Facts, GraphFacts, JointFacts, LockedFacts, MasterFacts,
    UrdfArmFacts,
};
pub use generated::MAX_GENERATED_EDGES;
pub use imperfections::{
    DisturbanceKind, DisturbanceSpec, ImperfectionsSpec, MismatchSpec, NoiseSpec, PlantSpec,
    TorqueLimitSpec,
};
pub use initial::{InitialState, flatten, vectors};
pub use limits::PositionLimits;
pub use mms_urdf::JointLimits;
pub use names::{name_of, variants};
pub use overrides::{canonical_path, override_value};
pub use reader::num;
pub use spec::{
    AgentsSpec, ControllerSpec, DEFAULT_SETTLE_WINDOW, DriveSpec, EdgeSpec, FormationSpec,
    GraphPieceSpec, InitialSpec, InitialValueSpec, LeaderSpec, MasterInitialSpec, Planar2Spec,
    Scenario, SettleSpec, SimulationSpec, SweepSpec, Team,
};
pub use warnings::{Assumption, Warning, agent_list};

use serde_json::Value;
use std::path::Path;

/// The text of `scenarios/paper.json`, the paper's simulation (docs/scenario.md).
pub const PAPER_JSON: &str = include_str!("../../../scenarios/paper.json");

impl Scenario {
    /// Parses and validates a scenario from JSON text.
    pub fn from_json(text: &str) -> Result<Scenario, ScenarioError> {
        Self::from_json_with_overrides(text, &[])
    }

    /// Parses JSON text, applies `overrides` (`dotted.path=VALUE`, VALUE parsed as JSON or
    /// else taken as a string; `formations.0.until` or `formations[0].until`) to the value,
    /// then validates.
    pub fn from_json_with_overrides(
        text: &str,
        overrides: &[String],
    ) -> Result<Scenario, ScenarioError> {
        Self::from_json_in(text, overrides, Path::new(""))
    }

    /// [`Scenario::from_json_with_overrides`] with relative file paths in the scenario (a
    /// `urdf` arm's `path`) resolved against `base`.
    pub fn from_json_in(
        text: &str,
        overrides: &[String],
        base: &Path,
    ) -> Result<Scenario, ScenarioError> {
        let mut value = reader::parse(text)?;
        overrides::apply(&mut value, overrides)?;
        validate::scenario(&value, base)
    }

    /// Reads, parses and validates a scenario file.
    pub fn from_path(path: &Path) -> Result<Scenario, ScenarioError> {
        Self::from_path_with_overrides(path, &[])
    }

    /// Reads a scenario file and loads it with overrides (see
    /// [`Scenario::from_json_with_overrides`]).
    pub fn from_path_with_overrides(
        path: &Path,
        overrides: &[String],
    ) -> Result<Scenario, ScenarioError> {
        let text = std::fs::read_to_string(path).map_err(|source| ScenarioError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let base = path.parent().unwrap_or(Path::new(""));
        Self::from_json_in(&text, overrides, base)
    }

    /// Validates a scenario given as a JSON value (relative file paths against the current
    /// directory).
    pub fn from_value(value: Value) -> Result<Scenario, ScenarioError> {
        validate::scenario(&value, Path::new(""))
    }

    /// The paper's simulation (`scenarios/paper.json`, embedded).
    pub fn paper() -> Scenario {
        match Self::from_json(PAPER_JSON) {
            Ok(s) => s,
            // Tested: the embedded file is valid.
            Err(e) => panic!("scenarios/paper.json is invalid: {e}"),
        }
    }

    /// The canonical JSON of the scenario (every default filled in); it round-trips through
    /// [`Scenario::from_value`].
    pub fn to_value(&self) -> Value {
        // Plain data with string keys and finite numbers: serialising cannot fail.
        serde_json::to_value(self).unwrap_or(Value::Null)
    }

    /// Checks a scenario built or edited in code (its fields are public) as the loader checks
    /// a file: its canonical form must load, and load back to the same scenario. A loaded
    /// scenario passes; one with, say, a formation of the wrong size, an edge to no agent or
    /// a NaN gain gets the loader's error for that field.
    pub fn check(&self) -> Result<(), ScenarioError> {
        let again = Scenario::from_value(self.to_value())?;
        if again == *self {
            Ok(())
        } else {
            Err(ScenarioError::Inconsistent {
                path: String::new(),
                message: "the scenario differs from what its canonical form loads as (a value \
                          the file format cannot hold, or a URDF chain that is not its file's)"
                    .to_owned(),
            })
        }
    }

    /// Number of agents n.
    pub fn agents(&self) -> usize {
        self.agents.count
    }

    /// Joints per agent m (2 for `planar2`).
    pub fn joints(&self) -> usize {
        self.agents.joints()
    }

    /// α2: as given, or 2α1/(α1 + 1) (Theorem 1).
    pub fn alpha2(&self) -> f64 {
        self.controller
            .alpha2
            .unwrap_or_else(|| warnings::theorem_alpha2(self.controller.alpha1))
    }

    /// The number of sampling periods, round(duration / dt).
    pub fn periods(&self) -> u64 {
        self.stepping().periods()
    }

    /// The settle tolerances in the order of `mms_core::Metric::ALL`: formation, centroid,
    /// velocity, estimator, tracking.
    pub fn tolerances(&self) -> [f64; 5] {
        let s = &self.settle;
        [s.formation, s.centroid, s.velocity, s.estimator, s.tracking]
    }

    /// The ultimate bound's window `settle.window` (s, default 1).
    pub fn settle_window(&self) -> f64 {
        self.settle.window
    }
}
