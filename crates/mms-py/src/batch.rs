//! `mms.Batch`: R runs of one scenario stepped together, the states as (R, n, m) NumPy
//! arrays — for controllers written in Python that drive many runs at once.

use crate::Error;
use crate::args::{K, Natural, Periods, Seed, opt};
use crate::convert::{borrow_shaped, check_finite, lanes_of, metric_names};
use crate::scenario::PyScenario;
use crate::simulation::{CHUNK_AGENT_PERIODS, check_override};
use core::ops::Range;
use mms_experiment::{AnyBatch, ERRORS_PER_RUN, Experiment, Lanes, Var};
use numpy::ndarray::{Axis, Ix3};
use numpy::prelude::*;
use numpy::{PyArray1, PyArray2, PyArray3};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyInt, PyRange, PyRangeMethods};
use std::sync::Arc;

/// R runs of a scenario stepped together: run r of `Batch(scenario, seed, runs)` is, bit
/// for bit, `Simulation(scenario, seed, run=r)` stepped alone (the same initial state, the
/// same random imperfections), and every run is at the same t_k = k*h.
///
/// `runs` is a `range` with step 1 (`range(100, 164)`) or a count R (`range(R)`). States
/// are (R, n, m) float64 arrays, run-major in the order of `runs`; `errors()` and `step()`
/// give (R, 5) arrays whose columns are `Batch.error_names` (the order of `mms.METRICS`).
///
/// `step(n)` advances every run n periods under the built-in law with the GIL released (an
/// ideal scenario's runs in SIMD lane packs spread over threads, an imperfect one's one by
/// one); `step(torque=...)` holds the caller's (R, n, m) torques over one period (an
/// all-NaN row leaves that agent of that run to the built-in law) — a policy written in
/// Python drives all runs with one call.
///
/// A run whose state turns non-finite raises `SimulationError` (`.run`, `.time`,
/// `.agent`) once, after the step has finished for every run; it goes on being stepped
/// (non-finite) without raising again, and `diverged` tells which runs are, until
/// `set_state` makes them finite.
#[pyclass(name = "Batch", module = "mms")]
#[derive(Debug)]
pub(crate) struct PyBatch {
    batch: Box<dyn AnyBatch>,
    experiment: Arc<Experiment>,
    scenario: Py<PyScenario>,
    seed: u64,
}

/// `runs` as a range of run indices: a `range` with step 1 and 0 <= start < stop, or a
/// count R >= 1 for `range(R)`.
fn runs_of(obj: &Bound<'_, PyAny>) -> Result<Range<u64>, Error> {
    let bad = |what: String| Error::Argument(format!("runs: {what}"));
    if let Ok(r) = obj.cast::<PyRange>() {
        let get = |v: PyResult<isize>| v.map_err(|e| bad(e.to_string()));
        let (start, stop, step) = (get(r.start())?, get(r.stop())?, get(r.step())?);
        if step != 1 {
            return Err(bad(format!(
                "expected a range with step 1, got step {step}"
            )));
        }
        if start < 0 {
            return Err(bad(format!(
                "run indices are >= 0, got range({start}, {stop})"
            )));
        }
        if stop <= start {
            return Err(bad(format!(
                "expected at least one run, got range({start}, {stop})"
            )));
        }
        return Ok(start as u64..stop as u64);
    }
    if obj.cast::<PyInt>().is_ok() && obj.cast::<PyBool>().is_err() {
        return match obj.extract::<i64>() {
            Ok(count) if count >= 1 => Ok(0..count as u64),
            _ => Err(bad(format!("expected a count >= 1, got {obj}"))),
        };
    }
    let kind = obj
        .get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_default();
    Err(bad(format!(
        "expected a range with step 1 or a count of runs, got a {kind}"
    )))
}

impl PyBatch {
    /// R.
    fn count(&self) -> usize {
        let runs = self.batch.runs();
        (runs.end - runs.start) as usize
    }

    /// One array of every run as a new (R, n, m) array.
    fn array<'py>(&self, py: Python<'py>, var: Var) -> PyResult<Bound<'py, PyArray3<f64>>> {
        let shape = [self.count(), self.batch.agents(), self.batch.joints()];
        let mut out = vec![0.0; shape.iter().product()];
        self.batch.read(var, &mut out);
        PyArray1::from_vec(py, out).reshape(shape)
    }

    /// The errors of every run (R × 5) as a new (R, 5) array.
    fn errors_array<'py>(
        &self,
        py: Python<'py>,
        errors: Vec<f64>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        PyArray1::from_vec(py, errors).reshape([self.count(), ERRORS_PER_RUN])
    }

    /// The shape of a state array, (R, n, m).
    fn shape(&self) -> [usize; 3] {
        [self.count(), self.batch.agents(), self.batch.joints()]
    }
}

#[pymethods]
impl PyBatch {
    /// Runs `runs` (a `range` with step 1, or a count R for `range(R)`) of a sweep with
    /// `seed` (default: the scenario's `sweep.seed`, as `Simulation`) at t = 0, stepped in
    /// packs of at most `lanes` runs (1, 4 or 8; default 8), with the same results for
    /// every width.
    #[new]
    #[pyo3(signature = (scenario, seed = None, runs = None, lanes = None))]
    fn new(
        py: Python<'_>,
        scenario: Bound<'_, PyScenario>,
        seed: Option<Natural<Seed>>,
        runs: Option<&Bound<'_, PyAny>>,
        lanes: Option<i64>,
    ) -> PyResult<Self> {
        let runs = match runs {
            Some(r) => runs_of(r)?,
            None => 0..1,
        };
        let lanes = lanes_of(lanes)?.unwrap_or_else(Lanes::default_for_this_machine);
        let experiment = scenario.get().experiment_to_run()?;
        let seed = opt(seed).unwrap_or(experiment.scenario().sweep.seed);
        let batch = py.detach(|| experiment.start_batch_in(seed, runs, lanes));
        Ok(PyBatch {
            batch,
            experiment,
            scenario: scenario.unbind(),
            seed,
        })
    }

    /// The column names of `errors()` and `step()`: formation, centroid, velocity,
    /// estimator, tracking.
    #[classattr]
    fn error_names() -> (
        &'static str,
        &'static str,
        &'static str,
        &'static str,
        &'static str,
    ) {
        let [a, b, c, d, e] = metric_names();
        (a, b, c, d, e)
    }

    /// The scenario.
    #[getter]
    fn scenario(&self, py: Python<'_>) -> Py<PyScenario> {
        self.scenario.clone_ref(py)
    }
    /// The seed of the runs.
    #[getter]
    fn seed(&self) -> u64 {
        self.seed
    }
    /// The runs, a `range`, in the order of every array's first axis.
    #[getter]
    fn runs<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyRange>> {
        let runs = self.batch.runs();
        let as_isize = |x: u64| {
            isize::try_from(x).map_err(|_| Error::Argument(format!("runs: {x} is too large")))
        };
        PyRange::new(py, as_isize(runs.start)?, as_isize(runs.end)?)
    }
    /// Number of runs R.
    #[getter(R)]
    fn r(&self) -> usize {
        self.count()
    }
    /// t_k = k*h (s), the same for every run.
    #[getter]
    fn t(&self) -> f64 {
        self.batch.time()
    }
    /// The period index k of every run's state.
    #[getter]
    fn k(&self) -> u64 {
        self.batch.period()
    }
    /// Periods of the scenario's horizon.
    #[getter]
    fn periods(&self) -> u64 {
        self.experiment.setup().periods
    }
    /// Number of agents n.
    #[getter]
    fn n(&self) -> usize {
        self.batch.agents()
    }
    /// Joints per agent m.
    #[getter]
    fn m(&self) -> usize {
        self.batch.joints()
    }
    /// Sampling period h (s).
    #[getter]
    fn dt(&self) -> f64 {
        self.experiment.setup().dt
    }
    /// q_i of every run at t (rad), a new (R, n, m) array.
    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray3<f64>>> {
        self.array(py, Var::Q)
    }
    /// q̇_i of every run at t (rad/s), a new (R, n, m) array.
    #[getter]
    fn qd<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray3<f64>>> {
        self.array(py, Var::Qd)
    }
    /// a_i of every run at t, a new (R, n, m) array.
    #[getter]
    fn a<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray3<f64>>> {
        self.array(py, Var::A)
    }
    /// τ_i held over the period that ended at t (zeros before the first step), a new
    /// (R, n, m) array.
    #[getter]
    fn tau<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray3<f64>>> {
        self.array(py, Var::Tau)
    }
    /// Which runs' states are not finite, a new (R,) bool array.
    #[getter]
    fn diverged<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        let mut out = vec![false; self.count()];
        self.batch.diverged(&mut out);
        PyArray1::from_vec(py, out)
    }

    /// The five errors of every run at t, a new (R, 5) array; columns `Batch.error_names`.
    fn errors<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let mut errors = vec![0.0; self.count() * ERRORS_PER_RUN];
        self.batch.errors(&mut errors);
        self.errors_array(py, errors)
    }

    /// Advances every run `n` periods under the built-in law (GIL released) and returns
    /// the errors at the new t, (R, 5). With `torque` (R, n_agents, m), one period with
    /// those torques held instead of the built-in law's (an all-NaN row leaves that agent of
    /// that run to the law; the estimators advance by their law). With `leader_torque`
    /// (R, m), each run's master arm held at its row's torque over this one period instead
    /// of its drive's (an all-NaN row leaves that run's master to its drive; the leader must
    /// be an arm). A run that diverges raises `SimulationError` (with `.run`) after every
    /// run has taken the step.
    #[pyo3(
        signature = (n = Natural::ONE, *, torque = None, leader_torque = None),
        text_signature = "($self, n=1, *, torque=None, leader_torque=None)"
    )]
    fn step<'py>(
        mut slf: PyRefMut<'py, Self>,
        n: Natural<Periods>,
        torque: Option<&Bound<'py, PyAny>>,
        leader_torque: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let n = n.get();
        let py = slf.py();
        let shape = slf.shape();
        let mut errors = vec![0.0; shape[0] * ERRORS_PER_RUN];
        let batch = slf.batch.as_mut();
        let mut first = None;
        // Shape checked here, held once the torques are checked too: an error changes nothing.
        let leader_torque = match leader_torque {
            Some(lt) => {
                crate::convert::one_period(n, "leader_torque")?;
                let lt = borrow_shaped::<numpy::Ix2>(lt, "leader_torque", &[shape[0], shape[2]])?;
                let rows: Vec<Option<Vec<f64>>> = lt
                    .as_array()
                    .rows()
                    .into_iter()
                    .map(|r| (!r.iter().all(|x| x.is_nan())).then(|| r.to_vec()))
                    .collect();
                Some(rows)
            }
            None => None,
        };
        match torque {
            None if n == 0 => batch.errors(&mut errors),
            None => {
                if let Some(rows) = &leader_torque {
                    batch.hold_leader_torques(rows).map_err(Error::Argument)?;
                }
                let agent_periods = (shape[0] * shape[1]).max(1) as u64;
                let chunk = (CHUNK_AGENT_PERIODS / agent_periods).max(1);
                let mut left = n;
                while left > 0 {
                    let now = left.min(chunk);
                    let out = py.detach(|| batch.step(now, &mut errors));
                    first = first.or(out.err());
                    left -= now;
                    py.check_signals()?;
                }
            }
            Some(torque) => {
                crate::convert::one_period(n, "torque")?;
                let torque = borrow_shaped::<Ix3>(torque, "torque", &shape)?;
                let view = torque.as_array();
                for (run, rows) in view.axis_iter(Axis(0)).enumerate() {
                    check_override(&rows, &format!("torque[{run}]"))?;
                }
                if let Some(rows) = &leader_torque {
                    batch.hold_leader_torques(rows).map_err(Error::Argument)?;
                }
                let mut tau = vec![0.0; shape.iter().product()];
                py.detach(|| batch.control());
                batch.read(Var::Tau, &mut tau);
                let rows = view.rows().into_iter();
                for (row, out) in rows.zip(tau.chunks_exact_mut(shape[2])) {
                    if !row[0].is_nan() {
                        for (o, x) in out.iter_mut().zip(row) {
                            *o = *x;
                        }
                    }
                }
                batch.write(Var::Tau, &tau);
                first = py.detach(|| batch.advance(&mut errors)).err();
            }
        }
        if let Some(d) = first {
            return Err(Error::RunDiverged(d).into());
        }
        slf.errors_array(py, errors)
    }

    /// Replaces q, q̇, a (those given, (R, n, m) each, finite) of every run and the period
    /// index k.
    #[pyo3(signature = (*, q = None, qd = None, a = None, k = None))]
    fn set_state(
        &mut self,
        q: Option<&Bound<'_, PyAny>>,
        qd: Option<&Bound<'_, PyAny>>,
        a: Option<&Bound<'_, PyAny>>,
        k: Option<Natural<K>>,
    ) -> PyResult<()> {
        let k = opt(k);
        let shape = self.shape();
        let mut given = Vec::with_capacity(3);
        for (name, var, obj) in [("q", Var::Q, q), ("qd", Var::Qd, qd), ("a", Var::A, a)] {
            if let Some(obj) = obj {
                let arr = borrow_shaped::<Ix3>(obj, name, &shape)?;
                check_finite(&arr.as_array(), name)?;
                given.push((var, arr.as_array().iter().copied().collect::<Vec<f64>>()));
            }
        }
        for (var, values) in given {
            self.batch.write(var, &values);
        }
        if let Some(k) = k {
            self.batch.set_period(k);
        }
        Ok(())
    }

    fn __len__(&self) -> usize {
        self.count()
    }

    fn __repr__(&self) -> String {
        let runs = self.batch.runs();
        format!(
            "Batch(scenario={:?}, seed={}, runs=range({}, {}), n={}, t={}, k={}/{})",
            self.scenario.get().inner.name,
            self.seed,
            runs.start,
            runs.end,
            self.batch.agents(),
            self.batch.time(),
            self.batch.period(),
            self.experiment.setup().periods
        )
    }
}
