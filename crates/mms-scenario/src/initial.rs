//! Initial states (Monte-Carlo runs): run `run` of a sweep with seed `seed` draws each
//! uniform variable from its own stream of `mms_core::initial_rng(seed, run, ·)`, agent by
//! agent and joint by joint; explicit arrays are copied. Also the `{"q", "qd", "a"}` JSON
//! form of a state, for the CLI and Python.

use crate::error::ScenarioError;
use crate::reader::Node;
use crate::spec::{InitialValueSpec, Scenario};
use mms_core::{InitialStream, Vector, initial_rng, uniform_fill_ranges};
use serde::Serialize;
use serde::ser::{SerializeStruct, Serializer};
use serde_json::Value;

/// q_i, q̇_i, a_i of every agent at t = 0, each a row-major n × m array.
#[derive(Clone, Debug, PartialEq)]
pub struct InitialState {
    /// Number of agents n.
    pub agents: usize,
    /// Joints per agent m.
    pub joints: usize,
    /// Joint positions q_i (rad), n × m.
    pub q: Vec<f64>,
    /// Joint velocities q̇_i (rad/s), n × m.
    pub qd: Vec<f64>,
    /// Estimates a_i of the leader's acceleration (rad/s²), n × m.
    pub a: Vec<f64>,
}

/// A row-major n × m array as n vectors of the core (M = m).
pub fn vectors<const M: usize>(flat: &[f64]) -> Vec<Vector<f64, M>> {
    flat.chunks_exact(M)
        .map(Vector::<f64, M>::from_column_slice)
        .collect()
}

/// n vectors of the core as a row-major n × m array.
pub fn flatten<const M: usize>(rows: &[Vector<f64, M>]) -> Vec<f64> {
    rows.iter().flat_map(|r| r.iter().copied()).collect()
}

impl InitialState {
    /// A flat n × m array as nested rows.
    fn rows<'a>(&self, flat: &'a [f64]) -> Vec<&'a [f64]> {
        flat.chunks(self.joints.max(1)).collect()
    }

    /// Reads `{"q": n×m, "qd": n×m, "a": n×m}` (finite numbers), with field paths in errors
    /// (`q[2]: expected 2 coordinates, got 3`).
    pub fn from_json_value(
        v: &Value,
        agents: usize,
        joints: usize,
    ) -> Result<InitialState, ScenarioError> {
        let root = Node::root(v);
        let obj = root.object(crate::schema::INITIAL)?;
        let one = |key: &str| -> Result<Vec<f64>, ScenarioError> {
            let m = obj
                .req(key)?
                .matrix(agents, joints, &format!("{agents} rows (agents)"))?;
            Ok(m.into_iter().flatten().collect())
        };
        Ok(InitialState {
            agents,
            joints,
            q: one("q")?,
            qd: one("qd")?,
            a: one("a")?,
        })
    }

    /// `{"q": n×m, "qd": n×m, "a": n×m}`.
    pub fn to_json_value(&self) -> Value {
        serde_json::to_value(self).unwrap_or(Value::Null)
    }
}

impl Serialize for InitialState {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut st = s.serialize_struct("InitialState", 3)?;
        st.serialize_field("q", &self.rows(&self.q))?;
        st.serialize_field("qd", &self.rows(&self.qd))?;
        st.serialize_field("a", &self.rows(&self.a))?;
        st.end()
    }
}

impl Scenario {
    /// The initial state of run `run` of a sweep with seed `seed`: uniform parts from
    /// `initial_rng(seed, run, Positions / Velocities / Estimates)`, agent by agent and joint
    /// by joint (each joint on its own range where the scenario gives one per joint),
    /// explicit arrays copied. Depends on (seed, run) alone.
    pub fn initial_state(&self, seed: u64, run: u64) -> InitialState {
        let (n, m) = (self.agents(), self.joints());
        let draw = |spec: &InitialValueSpec, stream: InitialStream| -> Vec<f64> {
            if let InitialValueSpec::Explicit(rows) = spec {
                return rows.iter().flatten().copied().collect();
            }
            let mut out = vec![0.0; n * m];
            let mut rng = initial_rng(seed, run, stream);
            uniform_fill_ranges(&mut rng, &spec.ranges(), out.iter_mut());
            out
        };
        InitialState {
            agents: n,
            joints: m,
            q: draw(&self.initial.q, InitialStream::Positions),
            qd: draw(&self.initial.qd, InitialStream::Velocities),
            a: draw(&self.initial.a, InitialStream::Estimates),
        }
    }
}
