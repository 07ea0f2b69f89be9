//! `mms.Scenario`: a validated scenario (the file format of docs/scenario.md) and the facts
//! it implies; its experiment (set-up and simulation template) is built once, on first use,
//! and shared by every `Simulation` and `sweep` of it.

use crate::Error;
use crate::args::{Natural, Overrides, Run, Seed, opt};
use crate::arm::PyArm;
use crate::convert::{borrow_rows, flat, flat_to_array, metric_names, py_to_value, value_to_py};
use mms_experiment::Experiment;
use mms_scenario::{ArmSpec, Scenario};
use pyo3::exceptions::PyOSError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;
use std::sync::{Arc, OnceLock};

/// A validated scenario. Immutable: derive a changed one with `with_overrides` or
/// `from_dict(s.to_dict() | ...)`.
#[pyclass(name = "Scenario", module = "mms", frozen)]
#[derive(Debug, Clone)]
pub(crate) struct PyScenario {
    pub(crate) inner: Scenario,
    experiment: OnceLock<Arc<Experiment>>,
}

impl PyScenario {
    pub(crate) fn new(inner: Scenario) -> Self {
        PyScenario {
            inner,
            experiment: OnceLock::new(),
        }
    }

    /// The scenario of a built experiment (which it keeps).
    pub(crate) fn of_experiment(experiment: Arc<Experiment>) -> Self {
        let built = OnceLock::new();
        let inner = experiment.scenario().clone();
        let _ = built.set(experiment);
        PyScenario {
            inner,
            experiment: built,
        }
    }

    fn wrap(inner: Result<Scenario, mms_scenario::ScenarioError>) -> PyResult<Self> {
        Ok(Self::new(inner.map_err(Error::from)?))
    }

    /// The experiment of this scenario, built on first use.
    /// [`PyScenario::experiment`] for a front end about to run it: a `ValueError` where
    /// `MMS_ISA` names no instruction set this CPU runs.
    pub(crate) fn experiment_to_run(&self) -> PyResult<Arc<Experiment>> {
        crate::check_isa()?;
        self.experiment()
    }

    /// The scenario's experiment, built once.
    pub(crate) fn experiment(&self) -> PyResult<Arc<Experiment>> {
        if let Some(built) = self.experiment.get() {
            return Ok(Arc::clone(built));
        }
        let built = Arc::new(Experiment::new(self.inner.clone()).map_err(Error::from)?);
        Ok(Arc::clone(self.experiment.get_or_init(|| built)))
    }
}

#[pymethods]
impl PyScenario {
    /// Reads and validates a scenario file, after `overrides` (`"simulation.dt=0.001"`, as
    /// the CLI's `--set`).
    #[staticmethod]
    #[pyo3(signature = (path, overrides = Overrides::NONE))]
    fn from_file(py: Python<'_>, path: PathBuf, overrides: Overrides) -> PyResult<Self> {
        let overrides = overrides.0;
        Self::wrap(py.detach(|| Scenario::from_path_with_overrides(&path, &overrides)))
    }

    /// Parses and validates JSON text, after `overrides`.
    #[staticmethod]
    #[pyo3(signature = (text, overrides = Overrides::NONE))]
    fn from_json(text: &str, overrides: Overrides) -> PyResult<Self> {
        let overrides = overrides.0;
        Self::wrap(Scenario::from_json_with_overrides(text, &overrides))
    }

    /// Validates a scenario given as a dict (the JSON format's structure; NumPy arrays
    /// allowed where the format has arrays), after `overrides`.
    #[staticmethod]
    #[pyo3(signature = (d, overrides = Overrides::NONE))]
    fn from_dict(d: &Bound<'_, PyAny>, overrides: Overrides) -> PyResult<Self> {
        let overrides = overrides.0;
        let value = py_to_value(d, "")?;
        if overrides.is_empty() {
            Self::wrap(Scenario::from_value(value))
        } else {
            Self::wrap(Scenario::from_json_with_overrides(
                &value.to_string(),
                &overrides,
            ))
        }
    }

    /// The paper's scenario (`scenarios/paper.json`).
    #[staticmethod]
    fn paper() -> Self {
        PyScenario::new(Scenario::paper())
    }

    /// This scenario with `overrides` applied (`["simulation.duration=2"]`).
    fn with_overrides(&self, overrides: Overrides) -> PyResult<Self> {
        let overrides = overrides.0;
        Self::wrap(Scenario::from_json_with_overrides(
            &self.inner.to_value().to_string(),
            &overrides,
        ))
    }

    /// The canonical form as a dict (every default filled in); `from_dict` takes it back.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        value_to_py(py, &self.inner.to_value())
    }

    /// The canonical form as JSON text.
    #[pyo3(signature = (indent = true))]
    fn to_json(&self, indent: bool) -> String {
        let v = self.inner.to_value();
        if indent {
            serde_json::to_string_pretty(&v).unwrap_or_default()
        } else {
            v.to_string()
        }
    }

    /// The broken assumptions of the paper (A1, A2, α1, α2), one line each.
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.inner
            .warnings()
            .iter()
            .map(ToString::to_string)
            .collect()
    }

    /// Everything derived (n, m, α2, eigenvalues of L + diag P and unreachable agents per
    /// graph interval, sup‖ȧ0‖, dwell intervals, the estimator bound, warnings) as a dict.
    #[getter]
    fn facts<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let v = serde_json::to_value(self.inner.facts())
            .map_err(|e| Error::Argument(format!("facts: {e}")))?;
        value_to_py(py, &v)
    }

    /// `name`.
    #[getter]
    fn name(&self) -> &str {
        &self.inner.name
    }
    /// `description`.
    #[getter]
    fn description(&self) -> &str {
        &self.inner.description
    }
    /// Number of agents n.
    #[getter]
    fn n(&self) -> usize {
        self.inner.agents()
    }
    /// Joints per agent m.
    #[getter]
    fn m(&self) -> usize {
        self.inner.joints()
    }
    /// α1.
    #[getter]
    fn alpha1(&self) -> f64 {
        self.inner.controller.alpha1
    }
    /// α2 (given, or 2α1/(α1 + 1)).
    #[getter]
    fn alpha2(&self) -> f64 {
        self.inner.alpha2()
    }
    /// β.
    #[getter]
    fn beta(&self) -> f64 {
        self.inner.controller.beta
    }
    /// Sampling period h (s).
    #[getter]
    fn dt(&self) -> f64 {
        self.inner.simulation.dt
    }
    /// Horizon (s).
    #[getter]
    fn duration(&self) -> f64 {
        self.inner.simulation.duration
    }
    /// Periods of the horizon, round(duration / dt).
    #[getter]
    fn periods(&self) -> u64 {
        self.inner.periods()
    }
    /// sup‖ȧ0‖ over the horizon.
    #[getter]
    fn jerk_sup(&self) -> f64 {
        self.inner.jerk_sup()
    }
    /// The settle tolerance of each metric.
    #[getter]
    fn tolerances<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (name, tol) in metric_names().into_iter().zip(self.inner.tolerances()) {
            d.set_item(name, tol)?;
        }
        Ok(d)
    }
    /// The formations' dwell intervals within the horizon, as (start, end) pairs.
    #[getter]
    fn dwell_intervals(&self) -> Vec<(f64, f64)> {
        self.inner
            .dwell_intervals()
            .iter()
            .map(|d| (d.start, d.end))
            .collect()
    }
    /// `sweep.runs`.
    #[getter]
    fn runs(&self) -> u64 {
        self.inner.sweep.runs
    }
    /// `sweep.seed`.
    #[getter]
    fn seed(&self) -> u64 {
        self.inner.sweep.seed
    }

    /// The initial state of run `run` of a sweep with `seed` (default `sweep.seed`), as
    /// `{"q", "qd", "a"}` arrays of shape (n, m).
    #[pyo3(
        signature = (seed = None, run = Natural::ZERO),
        text_signature = "($self, seed=None, run=0)"
    )]
    fn initial_state<'py>(
        &self,
        py: Python<'py>,
        seed: Option<Natural<Seed>>,
        run: Natural<Run>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let (seed, run) = (opt(seed), run.get());
        let s = self
            .inner
            .initial_state(seed.unwrap_or(self.inner.sweep.seed), run);
        let m = s.joints;
        let d = PyDict::new(py);
        d.set_item("q", flat_to_array(py, s.q, m)?)?;
        d.set_item("qd", flat_to_array(py, s.qd, m)?)?;
        d.set_item("a", flat_to_array(py, s.a, m)?)?;
        Ok(d)
    }

    /// The estimator bound T_f (docs/model.md#estimator-bound) for initial estimates `a`
    /// (n, m): None where A1 or A2 fails.
    fn estimator_bound(&self, a: &Bound<'_, PyAny>) -> PyResult<Option<f64>> {
        let borrowed = borrow_rows(a, "a", self.inner.agents(), self.inner.joints())?;
        Ok(self
            .experiment()?
            .estimator_bound(&flat(&borrowed.as_array())))
    }

    /// Agent `i`'s arm (0-based; negative counts from the end, as for a list).
    fn arm(&self, i: isize) -> PyResult<PyArm> {
        let n = self.inner.agents();
        let k = if i < 0 {
            i.checked_add_unsigned(n)
        } else {
            Some(i)
        };
        match k.and_then(|k| usize::try_from(k).ok()).filter(|&k| k < n) {
            Some(k) => Ok(PyArm::from_spec(self.inner.agents.arm(k).clone())?),
            None => Err(
                Error::Index(format!("arm: agent index {i} out of range for {n} agents")).into(),
            ),
        }
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<PyScenario>()
            .is_ok_and(|o| o.get().inner == self.inner)
    }

    fn __repr__(&self) -> String {
        format!(
            "Scenario(name={:?}, n={}, m={}, dt={}, duration={}, discretization={:?})",
            self.inner.name,
            self.inner.agents(),
            self.inner.joints(),
            self.inner.simulation.dt,
            self.inner.simulation.duration,
            discretization_name(&self.inner),
        )
    }

    fn __copy__(slf: PyRef<'_, Self>) -> PyRef<'_, Self> {
        slf
    }

    fn __deepcopy__<'py>(slf: PyRef<'py, Self>, _memo: &Bound<'py, PyAny>) -> PyRef<'py, Self> {
        slf
    }

    /// Pickling: the scenario's canonical JSON and, for `urdf` arms, the text of each URDF
    /// file (as it reads now), so that the pickle loads where the file is not: another
    /// machine of a cluster.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, PickledScenario)> {
        let restore = py.get_type::<PyScenario>().getattr("_restore")?;
        let mut urdfs: Vec<(String, String)> = Vec::new();
        for k in 0..self.inner.agents() {
            if let ArmSpec::Urdf { path, .. } = self.inner.agents.arm(k) {
                let key = path.display().to_string();
                // A file gone since loading is not embedded: unpickling then names it.
                if !urdfs.iter().any(|(p, _)| *p == key)
                    && let Ok(text) = std::fs::read_to_string(path)
                {
                    urdfs.push((key, text));
                }
            }
        }
        Ok((restore, (self.inner.to_value().to_string(), urdfs)))
    }

    /// A scenario from its pickled state: each embedded URDF text is read from its own path
    /// where that file holds the same text, otherwise from a copy written once under the
    /// temporary directory (`mms-urdf/`, named by the text's hash).
    #[staticmethod]
    fn _restore(py: Python<'_>, text: &str, urdfs: Vec<(String, String)>) -> PyResult<Self> {
        if urdfs.is_empty() {
            return Self::wrap(Scenario::from_json(text));
        }
        let mut value: serde_json::Value = serde_json::from_str(text)
            .map_err(|e| Error::Argument(format!("a pickled scenario: {e}")))?;
        let mut moved = Vec::new();
        for (path, urdf) in &urdfs {
            if std::fs::read_to_string(path).ok().as_deref() != Some(urdf.as_str()) {
                let copy = py.detach(|| urdf_copy(urdf))?;
                moved.push((path.as_str(), copy.display().to_string()));
            }
        }
        repath_urdfs(&mut value, &moved);
        Self::wrap(py.detach(|| Scenario::from_value(value)))
    }
}

/// A pickled scenario: its canonical JSON and (path, text) of each URDF file it reads.
type PickledScenario = (String, Vec<(String, String)>);

/// Writes `text` once to `<temp>/mms-urdf/<hash>.urdf` (atomically: a temporary file renamed,
/// so concurrent workers never read half a file) and gives its path.
fn urdf_copy(text: &str) -> PyResult<PathBuf> {
    // FNV-1a: a name stable across processes and builds.
    let hash = text.bytes().fold(0xcbf2_9ce4_8422_2325_u64, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    });
    let dir = std::env::temp_dir().join("mms-urdf");
    let path = dir.join(format!("{hash:016x}-{}.urdf", text.len()));
    if std::fs::read_to_string(&path).ok().as_deref() == Some(text) {
        return Ok(path);
    }
    let io = |e: std::io::Error| PyOSError::new_err(format!("{}: {e}", path.display()));
    std::fs::create_dir_all(&dir).map_err(io)?;
    let partial = dir.join(format!(
        "{hash:016x}.{}.{:?}.partial",
        std::process::id(),
        std::thread::current().id()
    ));
    std::fs::write(&partial, text).map_err(io)?;
    std::fs::rename(&partial, &path).map_err(io)?;
    Ok(path)
}

/// Replaces, in every `urdf` arm of a canonical scenario, a `path` that `moved` maps.
fn repath_urdfs(value: &mut serde_json::Value, moved: &[(&str, String)]) {
    use serde_json::Value;
    match value {
        Value::Object(map) => {
            if map.get("type").and_then(Value::as_str) == Some("urdf")
                && let Some(Value::String(path)) = map.get_mut("path")
                && let Some((_, to)) = moved.iter().find(|(from, _)| from == path)
            {
                *path = to.clone();
            }
            map.values_mut().for_each(|v| repath_urdfs(v, moved));
        }
        Value::Array(items) => items.iter_mut().for_each(|v| repath_urdfs(v, moved)),
        _ => {}
    }
}

/// `explicit` or `implicit-local`.
pub(crate) fn discretization_name(s: &Scenario) -> String {
    mms_scenario::name_of(&s.simulation.discretization)
}
