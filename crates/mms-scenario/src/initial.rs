//! Initial states (SPEC §8): run `run` of a sweep with seed `seed` draws each uniform
//! variable from its own stream of `mms_core::initial_rng(seed, run, ·)`; explicit arrays
//! are copied. Also the `{"q", "qd", "a"}` JSON form of a state, for the CLI and Python.

use crate::build::vec2;
use crate::error::ScenarioError;
use crate::reader::Node;
use crate::spec::{InitialValueSpec, Scenario};
use mms_core::{InitialStream, initial_rng, uniform_fill};
use nalgebra::Vector2;
use serde::Serialize;
use serde::ser::{SerializeStruct, Serializer};
use serde_json::Value;

/// q_i, q̇_i, a_i of every agent at t = 0.
#[derive(Clone, Debug, PartialEq)]
pub struct InitialState {
    /// Joint positions q_i (rad).
    pub q: Vec<Vector2<f64>>,
    /// Joint velocities q̇_i (rad/s).
    pub qd: Vec<Vector2<f64>>,
    /// Estimates a_i of the leader's acceleration (rad/s²).
    pub a: Vec<Vector2<f64>>,
}

fn rows(v: &[Vector2<f64>]) -> Vec<[f64; 2]> {
    v.iter().map(|x| [x[0], x[1]]).collect()
}

impl Serialize for InitialState {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut st = s.serialize_struct("InitialState", 3)?;
        st.serialize_field("q", &rows(&self.q))?;
        st.serialize_field("qd", &rows(&self.qd))?;
        st.serialize_field("a", &rows(&self.a))?;
        st.end()
    }
}

impl InitialState {
    /// Reads `{"q": n×m, "qd": n×m, "a": n×m}` (finite numbers; m must be 2), with field
    /// paths in errors (`q[2]: expected 2 coordinates, got 3`).
    pub fn from_json_value(
        v: &Value,
        agents: usize,
        joints: usize,
    ) -> Result<InitialState, ScenarioError> {
        let root = Node::root(v);
        if joints != 2 {
            return Err(root.inconsistent(format!(
                "only 2-joint states are supported, got joints = {joints}"
            )));
        }
        let obj = root.object(crate::schema::INITIAL)?;
        let one = |key: &str| -> Result<Vec<Vector2<f64>>, ScenarioError> {
            let m = obj
                .req(key)?
                .matrix(agents, joints, &format!("{agents} rows (agents)"))?;
            Ok(m.iter().map(|r| vec2(r)).collect())
        };
        Ok(InitialState {
            q: one("q")?,
            qd: one("qd")?,
            a: one("a")?,
        })
    }

    /// `{"q": n×m, "qd": n×m, "a": n×m}`.
    pub fn to_json_value(&self) -> Value {
        serde_json::json!({ "q": rows(&self.q), "qd": rows(&self.qd), "a": rows(&self.a) })
    }
}

impl Scenario {
    /// The initial state of run `run` of a sweep with seed `seed` (SPEC §8): uniform parts
    /// from `initial_rng(seed, run, Positions / Velocities / Estimates)` and `uniform_fill`,
    /// explicit arrays copied. Depends on (seed, run) alone.
    pub fn initial_state(&self, seed: u64, run: u64) -> InitialState {
        let n = self.agents();
        let draw = |spec: &InitialValueSpec, stream: InitialStream| -> Vec<Vector2<f64>> {
            match spec {
                InitialValueSpec::Uniform { low, high } => {
                    let mut out = vec![Vector2::zeros(); n];
                    uniform_fill(&mut initial_rng(seed, run, stream), *low, *high, &mut out);
                    out
                }
                InitialValueSpec::Explicit(rows) => rows.iter().map(|r| vec2(r)).collect(),
            }
        };
        InitialState {
            q: draw(&self.initial.q, InitialStream::Positions),
            qd: draw(&self.initial.qd, InitialStream::Velocities),
            a: draw(&self.initial.a, InitialStream::Estimates),
        }
    }
}
