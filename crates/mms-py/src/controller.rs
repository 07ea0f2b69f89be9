//! `controller=` of `mms.sweep` and `mms.grid`: a law written in Python, swept like the
//! built-in one ([`Experiment::sweep_law`]). The callable is called once per sampling instant
//! with a [`LawState`], what the law may use for the runs of a pack (arrays shaped (R, n,
//! m)), and returns the torques (and optionally the estimates at the next instant).

use crate::Error;
use crate::convert::{borrow_shaped, type_name};
use crate::simulation::{dense_weights, leader_dict};
use core::sync::atomic::AtomicBool;
use mms_experiment::{Experiment, LawCommand, LawInput, LawSweepError, Summary, SweepOptions, Var};
use mms_scenario::{AnyArm, ArmSpec};
use numpy::prelude::*;
use numpy::{Ix3, PyArray1};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyRange, PyTuple};
use std::sync::{Arc, OnceLock};

/// `controller` is callable: the error otherwise.
pub(crate) fn check_callable(controller: &Bound<'_, PyAny>) -> Result<(), Error> {
    if controller.is_callable() {
        return Ok(());
    }
    Err(Error::Argument(format!(
        "controller: expected a callable f(state: mms.LawState) -> torques (R, n, m), or \
         (torques, estimates), got an object of type {}",
        type_name(controller)
    )))
}

/// What every call shares and changes only when the graph does: the weights and pinning of
/// one graph piece, read-only arrays.
struct GraphCache {
    piece: usize,
    weights: Py<PyAny>,
    pinning: Py<PyAny>,
}

/// `array`, made read-only (the calls share it).
fn frozen(array: Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
    array.getattr("flags")?.setattr("writeable", false)?;
    Ok(array.unbind())
}

/// The agents' nominal arms (what each agent's board knows of itself), built on first use.
#[derive(Debug)]
struct Models {
    specs: Vec<ArmSpec>,
    arms: OnceLock<Result<Vec<AnyArm>, String>>,
}

impl Models {
    fn arms(&self) -> Result<&[AnyArm], Error> {
        self.arms
            .get_or_init(|| self.specs.iter().map(AnyArm::from_spec).collect())
            .as_deref()
            .map_err(|e| Error::Argument(format!("LawState: the agents' arms: {e}")))
    }
}

/// What a controller sees at one sampling instant t_k, for the R runs of a pack: the
/// runs' states (R, n, m), the built-in law's torques, and what every run shares (the
/// formation, the graph, the leader). `gravity()`, `bias()` and `mass()` give each agent's
/// own nominal model at its state. The states are the true ones: under measurement noise,
/// delay or packet loss only the built-in torques come from what the agents measured.
#[pyclass(name = "LawState", module = "mms", frozen)]
#[derive(Debug)]
pub(crate) struct LawState {
    /// The period index k.
    #[pyo3(get)]
    k: u64,
    /// t_k = k·dt (s).
    #[pyo3(get)]
    t: f64,
    /// The sampling period h (s).
    #[pyo3(get)]
    dt: f64,
    /// The runs of this pack (their indices in the sweep), in the order of every array.
    #[pyo3(get)]
    runs: Py<PyRange>,
    /// Joint positions q, (R, n, m).
    #[pyo3(get)]
    q: Py<PyAny>,
    /// Joint velocities q̇, (R, n, m).
    #[pyo3(get)]
    qd: Py<PyAny>,
    /// The estimates a of the leader's acceleration, (R, n, m).
    #[pyo3(get)]
    a: Py<PyAny>,
    /// The built-in law's torques at this instant, (R, n, m).
    #[pyo3(get)]
    tau: Py<PyAny>,
    /// Which runs diverged before t_k, (R,) bool: their answers are not looked at.
    #[pyo3(get)]
    diverged: Py<PyAny>,
    /// The formation offsets η_i in force, (n, m).
    #[pyo3(get)]
    formation: Py<PyAny>,
    /// The graph's weights w_ij in force, (n, n), read-only.
    #[pyo3(get)]
    weights: Py<PyAny>,
    /// The pinning gains p_i in force, (n,), read-only.
    #[pyo3(get)]
    pinning: Py<PyAny>,
    /// The leader at t_k: `position`, `velocity`, `acceleration`, `jerk` (m,), and a master
    /// arm's `torque` (what pinned agents may use).
    #[pyo3(get)]
    leader: Py<PyDict>,
    shape: [usize; 3],
    /// q and q̇ as given to the law (the arrays above may be changed by it).
    state: (Vec<f64>, Vec<f64>),
    models: Arc<Models>,
}

#[pymethods]
impl LawState {
    /// Gravity g_i(q_i) of every agent of every run, (R, n, m).
    fn gravity<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.per_agent(py, self.shape[2], |arm, q, _| arm.gravity(q))
    }

    /// The bias C_i(q_i, q̇_i) q̇_i + g_i(q_i) of every agent of every run, (R, n, m).
    fn bias<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.per_agent(py, self.shape[2], |arm, q, qd| arm.bias(q, qd))
    }

    /// The inertia matrix H_i(q_i) of every agent of every run, (R, n, m, m).
    fn mass<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let m = self.shape[2];
        let out = self.per_agent(py, m * m, |arm, q, _| arm.mass_matrix(q))?;
        let [r, n, _] = self.shape;
        out.call_method1("reshape", ((r, n, m, m),))
    }

    fn __repr__(&self) -> String {
        let [r, n, m] = self.shape;
        format!("LawState(k={}, t={}, R={r}, n={n}, m={m})", self.k, self.t)
    }
}

impl LawState {
    /// `f(arm_i, q_i, q̇_i)` (`width` values) of every agent of every run, (R, n, width).
    fn per_agent<'py>(
        &self,
        py: Python<'py>,
        width: usize,
        f: impl Fn(&AnyArm, &[f64], &[f64]) -> Vec<f64>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let arms = self.models.arms()?;
        let [r, n, m] = self.shape;
        let mut out = Vec::with_capacity(r * n * width);
        let rows = self
            .state
            .0
            .chunks(m.max(1))
            .zip(self.state.1.chunks(m.max(1)));
        for (i, (q, qd)) in rows.enumerate() {
            out.extend(f(&arms[i % n.max(1)], q, qd));
        }
        Ok(PyArray1::from_vec(py, out)
            .reshape([r, n, width])?
            .into_any())
    }
}

/// The state a law is called with at t_k.
fn law_state(
    py: Python<'_>,
    input: &LawInput<'_>,
    dt: f64,
    graph: &mut Option<GraphCache>,
    models: &Arc<Models>,
) -> PyResult<LawState> {
    let batch = input.batch;
    let shape = [input.diverged.len(), batch.agents(), batch.joints()];
    let [r, n, m] = shape;
    let read = |var: Var| {
        let mut values = vec![0.0; r * n * m];
        batch.read(var, &mut values);
        values
    };
    let array = |values: Vec<f64>| -> PyResult<Py<PyAny>> {
        Ok(PyArray1::from_vec(py, values)
            .reshape([r, n, m])?
            .into_any()
            .unbind())
    };
    let (q, qd) = (read(Var::Q), read(Var::Qd));
    let shared = input.shared;
    let mut eta = vec![0.0; n * m];
    shared.formation_at(input.time, &mut eta);
    let schedule = shared.topology();
    let piece = schedule.switching.piece_at(input.time, dt);
    let cache = match graph {
        Some(g) if g.piece == piece => g,
        _ => {
            let pinning = PyArray1::from_slice(py, schedule.piece(piece).pinning).into_any();
            graph.insert(GraphCache {
                piece,
                weights: frozen(dense_weights(py, shared, input.time, dt)?.into_any())?,
                pinning: frozen(pinning)?,
            })
        }
    };
    Ok(LawState {
        k: input.period,
        t: input.time,
        dt,
        runs: PyRange::new(py, input.runs.start as isize, input.runs.end as isize)?.unbind(),
        q: array(q.clone())?,
        qd: array(qd.clone())?,
        a: array(read(Var::A))?,
        tau: array(read(Var::Tau))?,
        diverged: PyArray1::from_slice(py, input.diverged).into_any().unbind(),
        formation: PyArray1::from_vec(py, eta)
            .reshape([n, m])?
            .into_any()
            .unbind(),
        weights: cache.weights.clone_ref(py),
        pinning: cache.pinning.clone_ref(py),
        leader: leader_dict(py, shared, input.time)?.unbind(),
        shape,
        state: (q, qd),
        models: Arc::clone(models),
    })
}

/// Reads the law's answer (an array of torques, a pair (torques, estimates or None), or a
/// dict with "torque" and optionally "estimate") into `command`.
fn read_answer(
    answer: &Bound<'_, PyAny>,
    input: &LawInput<'_>,
    command: &mut LawCommand,
) -> PyResult<()> {
    let shape = [
        input.diverged.len(),
        input.batch.agents(),
        input.batch.joints(),
    ];
    let at = format!(
        "at period {} (t = {} s) of runs {}..{}",
        input.period, input.time, input.runs.start, input.runs.end
    );
    let (torque, estimate) = if let Ok(pair) = answer.cast::<PyTuple>() {
        if pair.len() != 2 {
            return Err(Error::Argument(format!(
                "controller's answer {at}: expected the torques, or a pair (torques, \
                 estimates), got a tuple of {}",
                pair.len()
            ))
            .into());
        }
        (pair.get_item(0)?, Some(pair.get_item(1)?))
    } else if let Ok(dict) = answer.cast::<PyDict>() {
        let torque = dict.get_item("torque")?.ok_or_else(|| {
            Error::Argument(format!(
                "controller's answer {at}: a dict needs a \"torque\" entry"
            ))
        })?;
        (torque, dict.get_item("estimate")?)
    } else {
        (answer.clone(), None)
    };
    let py = answer.py();
    let copy = |obj: &Bound<'_, PyAny>, name: &str, out: &mut [f64]| -> PyResult<()> {
        let name = format!("controller's {name} {at}");
        // Any numeric array or nested sequence, as float64 (no copy for a float64 array).
        let obj = numpy::get_array_module(py)?
            .call_method1("asarray", (obj, "float64"))
            .map_err(|e| Error::Argument(format!("{name}: expected numbers ({e})")))?;
        let array = borrow_shaped::<Ix3>(&obj, &name, &shape)?;
        for (o, x) in out.iter_mut().zip(array.as_array().iter()) {
            *o = *x;
        }
        Ok(())
    };
    copy(&torque, "torque", &mut command.torque)?;
    command.estimate = match estimate.filter(|e| !e.is_none()) {
        None => None,
        Some(e) => {
            let mut values = vec![0.0; command.torque.len()];
            copy(&e, "estimate", &mut values)?;
            Some(values)
        }
    };
    Ok(())
}

/// The sweep of `experiment` with every period's torques from the Python callable
/// `controller`, called on this thread with the GIL held; Ctrl-C raises
/// `KeyboardInterrupt` within a period. An exception the controller raises propagates as
/// it is; an answer of the wrong shape or with a value that is not finite (for a run that
/// has not diverged) is a `ValueError` naming the run and the period.
pub(crate) fn sweep_controlled(
    py: Python<'_>,
    experiment: &Experiment,
    options: SweepOptions,
    controller: &Bound<'_, PyAny>,
) -> PyResult<Summary> {
    check_callable(controller)?;
    let dt = experiment.setup().dt;
    let scenario = experiment.scenario();
    let models = Arc::new(Models {
        specs: (0..scenario.agents())
            .map(|i| scenario.agents.arm(i).clone())
            .collect(),
        arms: OnceLock::new(),
    });
    let mut graph = None;
    let mut law = |input: &LawInput<'_>, command: &mut LawCommand| -> PyResult<()> {
        py.check_signals()?;
        let state = law_state(py, input, dt, &mut graph, &models)?;
        let answer = controller.call1((state,))?;
        read_answer(&answer, input, command)
    };
    let cancel = AtomicBool::new(false);
    match experiment.sweep_law(options, &mut law, &|| {}, &cancel) {
        Ok(summary) => Ok(summary),
        Err(LawSweepError::Law { error, .. }) => Err(error),
        Err(LawSweepError::Sweep(e)) => Err(Error::from(e).into()),
        Err(e) => Err(Error::Argument(format!("controller: {e}")).into()),
    }
}
