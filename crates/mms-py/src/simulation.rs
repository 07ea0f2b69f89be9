//! `mms.Simulation` and `mms.Trajectory`: one run of a scenario, stepped from Python with
//! the core's two-phase step (the built-in law, then optionally the caller's torques and
//! estimates, then the plant), the state as NumPy arrays.

use crate::Error;
use crate::args::{Every, K, Natural, Periods, Run, Seed, opt};
use crate::convert::{borrow_rows, check_finite, errors_to_dict, flat_to_array, metric_names, row};
use crate::scenario::PyScenario;
use mms_core::{Errors, Shaping};
use mms_experiment::{AnySimulation, Experiment, Recorder, Var, step_until};
use mms_scenario::{ScenarioError, name_of};
use numpy::ndarray::ArrayView2;
use numpy::prelude::*;
use numpy::{PyArray1, PyArray2, PyArray3};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use std::path::PathBuf;
use std::sync::Arc;

/// Agent-periods stepped with the GIL released between two checks for Ctrl-C (about a
/// millisecond of work).
pub(crate) const CHUNK_AGENT_PERIODS: u64 = 8192;

/// One run of a scenario: the state (q, q̇, a) of every agent at t_k = k·h.
#[pyclass(name = "Simulation", module = "mms")]
#[derive(Debug)]
pub(crate) struct PySimulation {
    sim: Box<dyn AnySimulation>,
    experiment: Arc<Experiment>,
    scenario: Py<PyScenario>,
}

/// Which rows of an override apply: all-finite rows do, all-NaN rows leave the built-in
/// value; anything else is a `ValueError`.
pub(crate) fn check_override(view: &ArrayView2<'_, f64>, name: &str) -> Result<(), Error> {
    for (i, r) in view.rows().into_iter().enumerate() {
        let nan = r.iter().filter(|x| x.is_nan()).count();
        if nan == r.len() {
            continue;
        }
        if nan > 0 || r.iter().any(|x| !x.is_finite()) {
            return Err(Error::Argument(format!(
                "{name}[{i}]: expected finite numbers (the agent is driven by them) or all NaN \
                 (the built-in law drives it), got {}",
                r.iter()
                    .map(|x| format!("{x}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            )));
        }
    }
    Ok(())
}

/// Writes the applying rows of a checked override into `var` of `sim`.
fn apply_override(view: &ArrayView2<'_, f64>, sim: &mut dyn AnySimulation, var: Var) {
    for i in 0..view.nrows() {
        if !view[(i, 0)].is_nan() {
            sim.write_row(var, i, &row(view, i));
        }
    }
}

/// The period index of time `until` (the first t_k ≥ until, up to docs/model.md#sampled-data-stepping's 1e-9·h).
fn period_of(until: f64, dt: f64) -> Result<u64, Error> {
    let k = (until / dt - 1e-9).ceil();
    if !(0.0..9.0e15).contains(&k) {
        return Err(Error::Argument(format!(
            "until: expected a time >= 0, got {until}"
        )));
    }
    Ok(k as u64)
}

/// Steps `sim` under the built-in law up to period `end` with the GIL released, in chunks,
/// checking for Ctrl-C between chunks; `observe` sees the state after every period.
fn step_to<S: AnySimulation + ?Sized>(
    py: Python<'_>,
    sim: &mut S,
    end: u64,
    mut observe: impl FnMut(&S, &Errors<f64>) + Send,
) -> PyResult<Option<Errors<f64>>> {
    let chunk = (CHUNK_AGENT_PERIODS / sim.agents().max(1) as u64).max(1);
    let mut last = None;
    while sim.period() < end {
        let stop = end.min(sim.period() + chunk);
        let out = py
            .detach(|| step_until(sim, stop, &mut observe))
            .map_err(Error::from)?;
        last = out.or(last);
        py.check_signals()?;
    }
    Ok(last)
}

/// `{"max": {metric: (intervals,)}, "rms": {…}}` of a recorded trajectory, NaN where an
/// interval has no recorded instant.
fn ultimate_dict<'py>(
    py: Python<'py>,
    traj: &mms_experiment::Trajectory,
    setup: &mms_experiment::Setup,
) -> PyResult<Bound<'py, PyDict>> {
    let bounds = traj.ultimate(setup);
    let d = PyDict::new(py);
    for (key, pick) in [("max", 0usize), ("rms", 1)] {
        let per = PyDict::new(py);
        for (m, name) in metric_names().into_iter().enumerate() {
            let values = bounds
                .iter()
                .map(|b| b[m].map_or(f64::NAN, |u| if pick == 0 { u.max } else { u.rms }));
            per.set_item(name, PyArray1::from_iter(py, values))?;
        }
        d.set_item(key, per)?;
    }
    Ok(d)
}

/// A recorded trajectory as NumPy arrays.
fn trajectory_to_py(
    py: Python<'_>,
    traj: mms_experiment::Trajectory,
    experiment: &Arc<Experiment>,
) -> PyResult<Trajectory> {
    let ultimate = ultimate_dict(py, &traj, experiment.setup())?.unbind();
    let shape = [traj.len(), traj.agents, traj.joints];
    let cube = |v: Vec<f64>| -> PyResult<Py<PyArray3<f64>>> {
        Ok(PyArray1::from_vec(py, v).reshape(shape)?.unbind())
    };
    let errors = PyDict::new(py);
    for (name, v) in metric_names().into_iter().zip(traj.errors) {
        errors.set_item(name, PyArray1::from_vec(py, v))?;
    }
    let leader = match traj.master {
        Some(master) => {
            let d = PyDict::new(py);
            let rows = [traj.t.len(), traj.joints];
            for (name, v) in [
                ("q", master.q),
                ("qd", master.qd),
                ("a", master.a),
                ("tau", master.tau),
            ] {
                d.set_item(name, PyArray1::from_vec(py, v).reshape(rows)?)?;
            }
            Some(d.unbind())
        }
        None => None,
    };
    Ok(Trajectory {
        k: PyArray1::from_vec(py, traj.k).unbind(),
        t: PyArray1::from_vec(py, traj.t).unbind(),
        q: cube(traj.q)?,
        qd: cube(traj.qd)?,
        a: cube(traj.a)?,
        tau: cube(traj.tau)?,
        errors: errors.unbind(),
        ultimate,
        leader,
        experiment: Arc::clone(experiment),
    })
}

fn shaping_dict<'py>(py: Python<'py>, s: &Shaping<f64>) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("type", name_of(&s.kind))?;
    d.set_item("gain", s.gain)?;
    Ok(d)
}

/// The graph's weights w_ij in force at t, a dense (n, n) array.
pub(crate) fn dense_weights<'py>(
    py: Python<'py>,
    sim: &dyn AnySimulation,
    t: f64,
    dt: f64,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let n = sim.agents();
    let schedule = sim.topology();
    let graph = schedule.at(t, dt);
    let mut w = vec![0.0; n * n];
    for i in 0..n {
        for (j, wij) in graph.neighbors(i) {
            w[i * n + j] = wij;
        }
    }
    PyArray1::from_vec(py, w).reshape([n, n])
}

/// The leader at t as a dict: `position`, `velocity`, `acceleration`, `jerk` (m,), and a
/// master arm's `torque`.
pub(crate) fn leader_dict<'py>(
    py: Python<'py>,
    sim: &dyn AnySimulation,
    t: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let s = sim.leader_at(t);
    let d = PyDict::new(py);
    d.set_item("position", PyArray1::from_vec(py, s.position))?;
    d.set_item("velocity", PyArray1::from_vec(py, s.velocity))?;
    d.set_item("acceleration", PyArray1::from_vec(py, s.acceleration))?;
    d.set_item("jerk", PyArray1::from_vec(py, s.jerk))?;
    if let Some(tau) = s.torque {
        d.set_item("torque", PyArray1::from_vec(py, tau))?;
    }
    Ok(d)
}

impl PySimulation {
    /// Replaces q, q̇ or a (those given) from `(n, m)` arrays, checked finite.
    fn fill_state(
        sim: &mut dyn AnySimulation,
        q: Option<&Bound<'_, PyAny>>,
        qd: Option<&Bound<'_, PyAny>>,
        a: Option<&Bound<'_, PyAny>>,
        prefix: &str,
    ) -> Result<(), Error> {
        let (n, m) = (sim.agents(), sim.joints());
        let parts = [("q", q), ("qd", qd), ("a", a)];
        let mut borrowed = Vec::with_capacity(3);
        for (key, obj) in parts {
            let Some(obj) = obj else {
                borrowed.push(None);
                continue;
            };
            let name = format!("{prefix}{key}");
            let arr = borrow_rows(obj, &name, n, m)?;
            check_finite(&arr.as_array(), &name)?;
            borrowed.push(Some(arr));
        }
        for (var, arr) in [Var::Q, Var::Qd, Var::A].into_iter().zip(&borrowed) {
            if let Some(arr) = arr {
                let view = arr.as_array();
                for i in 0..n {
                    sim.write_row(var, i, &row(&view, i));
                }
            }
        }
        Ok(())
    }
}

#[pymethods]
impl PySimulation {
    /// A run of `scenario` at t = 0 from the initial state of run `run` of a sweep with
    /// `seed` (default: the scenario's `sweep.seed`, as the CLI), or from `initial`
    /// (`{"q": (n, m), "qd": (n, m), "a": (n, m)}`; keys left out are drawn from
    /// (seed, run)).
    #[new]
    #[pyo3(
        signature = (scenario, seed = None, run = Natural::ZERO, initial = None),
        text_signature = "(scenario, seed=None, run=0, initial=None)"
    )]
    fn new(
        scenario: Bound<'_, PyScenario>,
        seed: Option<Natural<Seed>>,
        run: Natural<Run>,
        initial: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let (seed, run) = (opt(seed), run.get());
        let experiment = scenario.get().experiment_to_run()?;
        let sc = experiment.scenario();
        let mut sim = experiment.start_run(seed.unwrap_or(sc.sweep.seed), run);
        if let Some(initial) = initial {
            let dict = initial.cast::<PyDict>().map_err(|_| {
                Error::Argument("initial: expected a dict with keys \"q\", \"qd\", \"a\"".into())
            })?;
            for key in dict.keys() {
                let known = key
                    .cast::<PyString>()
                    .ok()
                    .and_then(|k| k.to_str().ok())
                    .is_some_and(|k| matches!(k, "q" | "qd" | "a"));
                if !known {
                    return Err(Error::Scenario(ScenarioError::UnknownField {
                        path: "initial".into(),
                        field: key.str().map(|s| s.to_string()).unwrap_or_default(),
                        expected: vec!["q".into(), "qd".into(), "a".into()],
                    })
                    .into());
                }
            }
            let q = dict.get_item("q")?;
            let qd = dict.get_item("qd")?;
            let a = dict.get_item("a")?;
            Self::fill_state(
                sim.as_mut(),
                q.as_ref(),
                qd.as_ref(),
                a.as_ref(),
                "initial.",
            )?;
        }
        Ok(PySimulation {
            sim,
            experiment,
            scenario: scenario.unbind(),
        })
    }

    /// The scenario.
    #[getter]
    fn scenario(&self, py: Python<'_>) -> Py<PyScenario> {
        self.scenario.clone_ref(py)
    }
    /// t_k = k·h (s).
    #[getter]
    fn t(&self) -> f64 {
        self.sim.time()
    }
    /// The period index k of the state.
    #[getter]
    fn k(&self) -> u64 {
        self.sim.period()
    }
    /// Periods of the scenario's horizon.
    #[getter]
    fn periods(&self) -> u64 {
        self.experiment.setup().periods
    }
    /// Number of agents n.
    #[getter]
    fn n(&self) -> usize {
        self.sim.agents()
    }
    /// Joints per agent m.
    #[getter]
    fn m(&self) -> usize {
        self.sim.joints()
    }
    /// Sampling period h (s).
    #[getter]
    fn dt(&self) -> f64 {
        self.experiment.setup().dt
    }
    /// q_i at t (rad), a new (n, m) array.
    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        flat_to_array(py, self.sim.to_vec(Var::Q), self.sim.joints())
    }
    /// q̇_i at t (rad/s), a new (n, m) array.
    #[getter]
    fn qd<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        flat_to_array(py, self.sim.to_vec(Var::Qd), self.sim.joints())
    }
    /// a_i, the estimates of the leader's acceleration at t, a new (n, m) array.
    #[getter]
    fn a<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        flat_to_array(py, self.sim.to_vec(Var::A), self.sim.joints())
    }
    /// τ_i held over the period that ended at t (zeros before the first step), a new
    /// (n, m) array.
    #[getter]
    fn tau<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        flat_to_array(py, self.sim.to_vec(Var::Tau), self.sim.joints())
    }
    /// The formation offsets η_i in force at t, (n, m).
    #[getter]
    fn formation<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let mut eta = vec![0.0; self.sim.agents() * self.sim.joints()];
        self.sim.formation_at(self.sim.time(), &mut eta);
        flat_to_array(py, eta, self.sim.joints())
    }
    /// Index of the formation (dwell interval) in force at t.
    #[getter]
    fn dwell_interval(&self) -> usize {
        self.sim.dwell_interval()
    }
    /// The graph's weights w_ij in force at t, a dense (n, n) array.
    #[getter]
    fn weights<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let dt = self.experiment.setup().dt;
        dense_weights(py, self.sim.as_ref(), self.sim.time(), dt)
    }
    /// The pinning gains p_i in force at t, (n,).
    #[getter]
    fn pinning<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let schedule = self.sim.topology();
        let graph = schedule.at(self.sim.time(), self.experiment.setup().dt);
        PyArray1::from_slice(py, graph.pinning)
    }
    /// The leader at t: `{"position", "velocity", "acceleration", "jerk"}`, each (m,), and
    /// for a master arm its `"torque"` τ0 (its values at the sampling instant nearest t).
    #[getter]
    fn leader<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        leader_dict(py, self.sim.as_ref(), self.sim.time())
    }
    /// The leader at any time t.
    fn leader_at<'py>(&self, py: Python<'py>, t: f64) -> PyResult<Bound<'py, PyDict>> {
        leader_dict(py, self.sim.as_ref(), t)
    }
    /// The law: `{"alpha1", "alpha2", "beta", "phi": {"type", "gain"}, "psi": {...},
    /// "discretization"}`.
    #[getter]
    fn law<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let law = self.experiment.control_law();
        let d = PyDict::new(py);
        d.set_item("alpha1", law.alpha1)?;
        d.set_item("alpha2", law.alpha2)?;
        d.set_item("beta", law.beta)?;
        d.set_item("phi", shaping_dict(py, &law.phi)?)?;
        d.set_item("psi", shaping_dict(py, &law.psi)?)?;
        d.set_item("discretization", name_of(&law.discretization))?;
        Ok(d)
    }
    /// Time stepping: `{"dt", "substeps", "integrator", "duration"}`.
    #[getter]
    fn stepping<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = self.experiment.stepping();
        let d = PyDict::new(py);
        d.set_item("dt", s.dt)?;
        d.set_item("substeps", s.substeps)?;
        d.set_item("integrator", name_of(&s.integrator))?;
        d.set_item("duration", s.duration)?;
        Ok(d)
    }

    /// The five errors at t: `{"formation", "centroid", "velocity", "estimator",
    /// "tracking"}`.
    fn errors<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        errors_to_dict(py, &self.sim.errors())
    }

    /// Advances `n` periods under the built-in law and returns the errors at the new t. With
    /// `torque` (n_agents, m), one period with those torques held instead of the built-in
    /// law's; with `estimate` (n_agents, m), a_i at the end of the period set to it instead
    /// of the built-in estimator's update. An all-NaN row leaves that agent to the built-in
    /// law. Without `estimate`, the estimators advance by the built-in estimator law (they
    /// depend only on the a_j, not on the torques). With `leader_torque` (m,), a master
    /// arm's torque τ0 held over this one period instead of its drive's, as an operator's
    /// hand would (all NaN: its drive's; the leader must be an arm). Stepping past the scenario's horizon is
    /// allowed, and goes on as a run with a longer horizon would.
    #[pyo3(
        signature = (n = Natural::ONE, *, torque = None, estimate = None, leader_torque = None),
        text_signature = "($self, n=1, *, torque=None, estimate=None, leader_torque=None)"
    )]
    fn step<'py>(
        mut slf: PyRefMut<'py, Self>,
        n: Natural<Periods>,
        torque: Option<&Bound<'py, PyAny>>,
        estimate: Option<&Bound<'py, PyAny>>,
        leader_torque: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let n = n.get();
        let py = slf.py();
        let sim = slf.sim.as_mut();
        let (agents, m) = (sim.agents(), sim.joints());
        // Checked here, held once every other argument is checked: an error changes nothing.
        let leader_torque = match leader_torque {
            Some(tau) => {
                crate::convert::one_period(n, "leader_torque")?;
                let tau = crate::convert::borrow_shaped::<numpy::Ix1>(tau, "leader_torque", &[m])?;
                let tau: Vec<f64> = tau.as_array().iter().copied().collect();
                // All NaN: the drive's, as an all-NaN row of `torque` leaves an agent to the law.
                if tau.iter().all(|x| x.is_nan()) {
                    None
                } else {
                    mms_experiment::check_leader_torque(&tau, m)
                        .map_err(|e| Error::Argument(format!("leader_torque{e}")))?;
                    Some(tau)
                }
            }
            None => None,
        };
        if torque.is_none() && estimate.is_none() {
            if let Some(tau) = &leader_torque {
                sim.hold_leader_torque(tau).map_err(Error::Argument)?;
            }
            let errors = match n {
                0 => sim.errors(),
                1 => sim.step().map_err(Error::from)?,
                _ => {
                    let end = sim.period().saturating_add(n);
                    step_to(py, sim, end, |_, _| {})?.unwrap_or_else(|| sim.errors())
                }
            };
            return errors_to_dict(py, &errors);
        }
        if n != 1 {
            return Err(Error::Argument(format!(
                "n: torque and estimate drive exactly one period, got n = {n}"
            ))
            .into());
        }
        let torque = torque
            .map(|t| borrow_rows(t, "torque", agents, m))
            .transpose()?;
        let estimate = estimate
            .map(|e| borrow_rows(e, "estimate", agents, m))
            .transpose()?;
        if let Some(t) = &torque {
            check_override(&t.as_array(), "torque")?;
        }
        if let Some(e) = &estimate {
            check_override(&e.as_array(), "estimate")?;
        }
        if let Some(tau) = &leader_torque {
            sim.hold_leader_torque(tau).map_err(Error::Argument)?;
        }
        sim.control();
        if let Some(t) = &torque {
            apply_override(&t.as_array(), sim, Var::Tau);
        }
        let mut errors = sim.advance().map_err(Error::from)?;
        if let Some(e) = &estimate {
            apply_override(&e.as_array(), sim, Var::A);
            errors = sim.errors();
        }
        errors_to_dict(py, &errors)
    }

    /// Runs under the built-in law to time `until` (default: the end of the scenario's
    /// horizon), with the GIL released, and returns the trajectory recorded at the current
    /// instant, every `every` periods after it, and at the last instant. Ctrl-C stops it
    /// with `KeyboardInterrupt`, leaving the simulation at the period it reached.
    #[pyo3(
        signature = (until = None, every = Natural::ONE),
        text_signature = "($self, until=None, every=1)"
    )]
    fn run(
        mut slf: PyRefMut<'_, Self>,
        until: Option<f64>,
        every: Natural<Every>,
    ) -> PyResult<Trajectory> {
        let every = every.get();
        let py = slf.py();
        let periods = slf.experiment.setup().periods;
        let dt = slf.experiment.setup().dt;
        let sim = slf.sim.as_mut();
        let k0 = sim.period();
        let end = match until {
            None => periods.max(k0),
            Some(t) => {
                let end = period_of(t, dt)?;
                if end < k0 {
                    return Err(Error::Argument(format!(
                        "until: {t} is before the current time {}",
                        sim.time()
                    ))
                    .into());
                }
                end
            }
        };
        let span = end - k0;
        let samples = 1 + span / every + u64::from(!span.is_multiple_of(every));
        // Reserve up front for ordinary runs; longer ones grow as they go.
        let reserve = usize::try_from(samples.min(1 << 20)).unwrap_or(0);
        let mut rec = Recorder::start(&*sim, every, reserve);
        step_to(py, sim, end, |s, e| rec.observe(s, e))?;
        let traj = rec.finish(sim, false);
        trajectory_to_py(py, traj, &slf.experiment)
    }

    /// Replaces q, q̇, a (those given, (n, m) each) and the period index k.
    #[pyo3(signature = (*, q = None, qd = None, a = None, k = None))]
    fn set_state(
        &mut self,
        q: Option<&Bound<'_, PyAny>>,
        qd: Option<&Bound<'_, PyAny>>,
        a: Option<&Bound<'_, PyAny>>,
        k: Option<Natural<K>>,
    ) -> PyResult<()> {
        let k = opt(k);
        Self::fill_state(self.sim.as_mut(), q, qd, a, "")?;
        if let Some(k) = k {
            self.sim.set_period(k);
        }
        Ok(())
    }

    /// An independent copy (state and all).
    fn copy(&self, py: Python<'_>) -> Self {
        PySimulation {
            sim: self.sim.clone(),
            experiment: self.experiment.clone(),
            scenario: self.scenario.clone_ref(py),
        }
    }

    fn __copy__(&self, py: Python<'_>) -> Self {
        self.copy(py)
    }

    fn __deepcopy__(&self, py: Python<'_>, _memo: &Bound<'_, PyAny>) -> Self {
        self.copy(py)
    }

    fn __repr__(&self) -> String {
        format!(
            "Simulation(scenario={:?}, n={}, t={}, k={}/{})",
            self.scenario.get().inner.name,
            self.sim.agents(),
            self.sim.time(),
            self.sim.period(),
            self.experiment.setup().periods
        )
    }
}

/// A recorded run: `t` (K,), `k` (K,), `q`, `qd`, `a`, `tau` (K, n, m) and `errors`, a dict
/// metric → (K,). As in `mms-cli simulate --out`, `tau[j]` is the torque held from `t[j]` on
/// (over [t_j, t_j + h)).
#[pyclass(module = "mms", frozen)]
#[derive(Debug)]
pub(crate) struct Trajectory {
    /// Period indices.
    #[pyo3(get)]
    k: Py<PyArray1<u64>>,
    /// Times (s).
    #[pyo3(get)]
    t: Py<PyArray1<f64>>,
    /// q_i.
    #[pyo3(get)]
    q: Py<PyArray3<f64>>,
    /// q̇_i.
    #[pyo3(get)]
    qd: Py<PyArray3<f64>>,
    /// a_i.
    #[pyo3(get)]
    a: Py<PyArray3<f64>>,
    /// τ_i.
    #[pyo3(get)]
    tau: Py<PyArray3<f64>>,
    /// metric → (K,) array.
    #[pyo3(get)]
    errors: Py<PyDict>,
    /// The ultimate bound of the recorded samples: `{"max": {metric: (intervals,)},
    /// "rms": {…}}`, the max and RMS of each error over the last `settle.window` seconds of
    /// each dwell interval (recorded every period from t = 0 to the horizon: the sweep's
    /// values for this run); NaN where an interval has no recorded instant.
    #[pyo3(get)]
    ultimate: Py<PyDict>,
    /// A master arm's path at the samples: `{"q", "qd", "a", "tau"}`, each (K, m): q0, q̇0,
    /// a0 (what pinned agents received) and τ0 held from each sample on; `None` for an
    /// analytic leader.
    #[pyo3(get)]
    leader: Option<Py<PyDict>>,
    /// The scenario's experiment: the arms, the leader and the formation `animate` draws.
    experiment: Arc<Experiment>,
}

/// A trajectory's scenario and arrays, in the order of `Trajectory._restore`'s arguments.
type TrajectoryState = (
    Py<crate::scenario::PyScenario>,
    Py<PyArray1<u64>>,
    Py<PyArray1<f64>>,
    Py<PyArray3<f64>>,
    Py<PyArray3<f64>>,
    Py<PyArray3<f64>>,
    Py<PyArray3<f64>>,
    Py<PyDict>,
    Py<PyDict>,
    Option<Py<PyDict>>,
);

#[pymethods]
impl Trajectory {
    /// Animates the run into `path` (`.gif`, or `.mp4` through ffmpeg on PATH), as
    /// `mms-cli simulate --animate`: the same frames from the same code (mms-draw), drawn
    /// from `t` and `q` (the recorded samples nearest each frame's instant), GIL released.
    /// Written whole or not at all. Returns what was written: frames, width, height, fps,
    /// bytes, speed (seconds of the run per second of the animation).
    #[pyo3(signature = (path, *, fps = 20, duration = None, size = (960, 480), plane = None))]
    fn animate<'py>(
        &self,
        py: Python<'py>,
        path: PathBuf,
        fps: u32,
        duration: Option<f64>,
        size: (u32, u32),
        plane: Option<(usize, usize)>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let q = self.q.bind(py).readonly();
        let shape = q.shape().to_vec();
        let traj = mms_experiment::Trajectory {
            agents: shape[1],
            joints: shape[2],
            k: self.k.bind(py).readonly().as_array().to_vec(),
            t: self.t.bind(py).readonly().as_array().to_vec(),
            q: q.as_array().iter().copied().collect(),
            master: match &self.leader {
                Some(leader) => Some(mms_experiment::MasterTrajectory {
                    q: leader
                        .bind(py)
                        .get_item("q")?
                        .ok_or_else(|| Error::Argument("leader: no \"q\"".to_owned()))?
                        .extract::<numpy::PyReadonlyArray2<f64>>()?
                        .as_array()
                        .iter()
                        .copied()
                        .collect(),
                    ..mms_experiment::MasterTrajectory::default()
                }),
                None => None,
            },
            ..mms_experiment::Trajectory::default()
        };
        let options = mms_draw::AnimationOptions {
            fps,
            duration,
            size,
            plane,
        };
        let experiment = &self.experiment;
        let summary = py
            .detach(|| mms_draw::animate(&path, experiment, &traj, &options))
            .map_err(Error::Animation)?;
        let d = PyDict::new(py);
        d.set_item("frames", summary.frames)?;
        d.set_item("width", summary.size.0)?;
        d.set_item("height", summary.size.1)?;
        d.set_item("fps", summary.fps)?;
        d.set_item("bytes", summary.bytes)?;
        d.set_item("speed", summary.speed)?;
        Ok(d)
    }

    /// Pickling: the scenario (what `animate` draws) and the arrays, as they are.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, TrajectoryState)> {
        let restore = py.get_type::<Trajectory>().getattr("_restore")?;
        let scenario = crate::scenario::PyScenario::of_experiment(Arc::clone(&self.experiment));
        let state = (
            Py::new(py, scenario)?,
            self.k.clone_ref(py),
            self.t.clone_ref(py),
            self.q.clone_ref(py),
            self.qd.clone_ref(py),
            self.a.clone_ref(py),
            self.tau.clone_ref(py),
            self.errors.clone_ref(py),
            self.ultimate.clone_ref(py),
            self.leader.as_ref().map(|l| l.clone_ref(py)),
        );
        Ok((restore, state))
    }

    /// A trajectory from its pickled state.
    #[staticmethod]
    #[allow(clippy::too_many_arguments)]
    fn _restore(
        scenario: PyRef<'_, crate::scenario::PyScenario>,
        k: Py<PyArray1<u64>>,
        t: Py<PyArray1<f64>>,
        q: Py<PyArray3<f64>>,
        qd: Py<PyArray3<f64>>,
        a: Py<PyArray3<f64>>,
        tau: Py<PyArray3<f64>>,
        errors: Py<PyDict>,
        ultimate: Py<PyDict>,
        leader: Option<Py<PyDict>>,
    ) -> PyResult<Trajectory> {
        Ok(Trajectory {
            experiment: scenario.experiment()?,
            k,
            t,
            q,
            qd,
            a,
            tau,
            errors,
            ultimate,
            leader,
        })
    }

    fn __len__(&self, py: Python<'_>) -> usize {
        self.t.bind(py).len()
    }

    fn __repr__(&self, py: Python<'_>) -> String {
        let t = self.t.bind(py);
        let shape = self.q.bind(py).shape().to_vec();
        format!(
            "Trajectory(samples={}, n={}, m={})",
            t.len(),
            shape.get(1).copied().unwrap_or(0),
            shape.get(2).copied().unwrap_or(0)
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use numpy::ndarray::array;

    #[test]
    fn override_rows_are_all_finite_or_all_nan() {
        let nan = f64::NAN;
        let ok = array![[1.0, 2.0], [nan, nan], [-3.0, 0.0]];
        assert!(check_override(&ok.view(), "torque").is_ok());
        let scenario = mms_scenario::Scenario::from_json_with_overrides(
            mms_scenario::PAPER_JSON,
            &[
                "agents.count=3".into(),
                "graph={\"edges\": [], \"pinning\": [1, 1, 1]}".into(),
                "formations=[{\"offsets\": [[0, 0], [0, 0], [0, 0]]}]".into(),
            ],
        )
        .unwrap();
        let experiment = Experiment::new(scenario).unwrap();
        let mut sim = experiment.start_run(1, 0);
        sim.write(Var::Tau, &[9.0; 6]);
        apply_override(&ok.view(), sim.as_mut(), Var::Tau);
        assert_eq!(sim.to_vec(Var::Tau), [1.0, 2.0, 9.0, 9.0, -3.0, 0.0]);

        for bad in [array![[1.0, nan]], array![[f64::INFINITY, 0.0]]] {
            match check_override(&bad.view(), "torque") {
                Err(Error::Argument(m)) => {
                    assert!(m.starts_with("torque[0]: expected finite"), "{m}")
                }
                other => panic!("{other:?}"),
            }
        }
    }

    #[test]
    fn until_lands_on_the_period_like_the_switching_rule() {
        assert_eq!(period_of(15.0, 0.01).ok(), Some(1500));
        assert_eq!(period_of(0.0, 0.01).ok(), Some(0));
        assert_eq!(period_of(0.015, 0.01).ok(), Some(2));
        assert!(period_of(-1.0, 0.01).is_err());
        assert!(period_of(f64::NAN, 0.01).is_err());
        assert!(period_of(f64::INFINITY, 0.01).is_err());
    }
}
