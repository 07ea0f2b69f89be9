//! # mms-py
//!
//! The Python binding of mms (`import mms`): `Scenario` loads and
//! validates scenarios, `Simulation` steps one run with the state
//! as NumPy arrays (optionally driving agents with the caller's torques and estimates),
//! `Batch` steps R runs together (lane packs over threads) with (R, n, m) arrays,
//! `sweep` runs the same Monte-Carlo sweep as `mms-cli sweep` (`sweep_chunk` and
//! `merge_chunks` the same in pieces, for a cluster), `Arm` evaluates one arm's
//! dynamics (a scenario's, the paper's 2-link arm, an n-link planar arm or a URDF chain).
//!
//! The crate only converts and calls the library: NumPy arrays are borrowed and read in
//! place, the GIL is released while the library works (in chunks, so that Ctrl-C raises
//! `KeyboardInterrupt`), results are converted back. Every simulation number comes from
//! `mms-core`, `mms-scenario` and `mms-experiment`, exactly as the CLI computes it.
//!
//! Errors: one `Error` type, mapped to Python by one `From<Error> for PyErr` —
//! `mms.ScenarioError` (a `ValueError`, with the field path), `mms.SimulationError` (a
//! `RuntimeError`, with the time and agent of a diverged run, and the run of a batch's), `ValueError` for wrongly
//! shaped or typed arrays and bad arm parameters, `FileNotFoundError` / `OSError` for
//! scenario or URDF files that cannot be read, `IndexError` for an agent index out of range;
//! an animation (`Trajectory.animate`) that cannot be made raises `ValueError`, one that fails
//! while writing `OSError`.
#![warn(missing_docs)]

mod args;
mod arm;
mod batch;
mod controller;
mod convert;
mod grid;
mod scenario;
mod simulation;
mod sweep;

use mms_core::Diverged;
use mms_experiment::{GridError, RunDiverged, SweepError};
use mms_scenario::ScenarioError as LibScenarioError;
use pyo3::exceptions::{
    PyFileNotFoundError, PyIndexError, PyOSError, PyRuntimeError, PyValueError,
};
use pyo3::prelude::*;
use std::path::PathBuf;

pyo3::create_exception!(
    mms,
    ScenarioError,
    PyValueError,
    "A scenario (or an initial state) that is malformed or inconsistent. `path` is the field \
     path it is about (`formations[1].offsets[3]`), None where there is none."
);
pyo3::create_exception!(
    mms,
    SimulationError,
    PyRuntimeError,
    "A run left the finite numbers. `time` is the first recorded instant with a non-finite \
     state, `agent` the first such agent (0-based); from `Batch.step`, `run` is the run."
);

/// Everything the binding can fail with; converted to the Python exception in one place.
#[derive(Debug)]
pub(crate) enum Error {
    /// A scenario (or initial state) that does not load.
    Scenario(LibScenarioError),
    /// A run diverged.
    Diverged(Diverged<f64>),
    /// A run of a batch diverged.
    RunDiverged(RunDiverged),
    /// A sweep produced no summary.
    Sweep(SweepError),
    /// A grid that cannot be built (a bad axis, or a cell the loader rejects).
    Grid(GridError),
    /// A wrong argument (array shape, dtype, non-finite value, out-of-range count):
    /// `ValueError` with this message.
    Argument(String),
    /// A URDF file (the path read) that does not load: `FileNotFoundError` or `OSError` if
    /// it cannot be read, else `ValueError` with the library's message after the path.
    Urdf(PathBuf, mms_urdf::UrdfError),
    /// An index out of range: `IndexError` with this message.
    Index(String),
    /// An animation that cannot be made (`ValueError`: a file name, an option, no ffmpeg
    /// for an .mp4, a directory that cannot be written) or written (`OSError`; ffmpeg
    /// failing: `RuntimeError`).
    Animation(mms_draw::AnimationError),
}

impl From<LibScenarioError> for Error {
    fn from(e: LibScenarioError) -> Self {
        Error::Scenario(e)
    }
}
impl From<Diverged<f64>> for Error {
    fn from(d: Diverged<f64>) -> Self {
        Error::Diverged(d)
    }
}
impl From<SweepError> for Error {
    fn from(e: SweepError) -> Self {
        Error::Sweep(e)
    }
}

/// Raises `err` with attributes set on the exception instance.
fn with_attributes(err: PyErr, attributes: &[(&str, Py<PyAny>)]) -> PyErr {
    Python::attach(|py| {
        let value = err.value(py);
        for (name, v) in attributes {
            // Setting an attribute on a fresh exception instance cannot fail in practice;
            // if it did, the exception still carries its message.
            let _ = value.setattr(*name, v.bind(py));
        }
    });
    err
}

/// `mms.ScenarioError(message)` with its `path` attribute.
fn scenario_error(message: String, path: Option<&str>) -> PyErr {
    let path = Python::attach(|py| path.into_pyobject(py).map(|p| p.unbind()));
    let err = ScenarioError::new_err(message);
    match path {
        Ok(path) => with_attributes(err, &[("path", path)]),
        Err(_) => err,
    }
}

/// `mms.SimulationError` for `what` ("the run", "run 7") diverged as `d`, with its
/// `time`, `agent` and (of a batch) `run` attributes.
fn diverged_error(what: &str, d: Diverged<f64>, run: Option<u64>) -> PyErr {
    let err = SimulationError::new_err(format!(
        "{what} diverged at t = {}: agent {} has a non-finite state (q, qd or a)",
        d.time, d.agent
    ));
    let attributes = Python::attach(|py| -> PyResult<_> {
        let mut a = vec![
            ("time", d.time.into_pyobject(py)?.into_any().unbind()),
            ("agent", d.agent.into_pyobject(py)?.into_any().unbind()),
        ];
        if let Some(run) = run {
            a.push(("run", run.into_pyobject(py)?.into_any().unbind()));
        }
        Ok(a)
    });
    match attributes {
        Ok(a) => with_attributes(err, &a),
        Err(_) => err,
    }
}

impl From<Error> for PyErr {
    fn from(e: Error) -> PyErr {
        match e {
            Error::Scenario(LibScenarioError::Io { path, source }) => {
                let message = format!("{}: {source}", path.display());
                if source.kind() == std::io::ErrorKind::NotFound {
                    PyFileNotFoundError::new_err(message)
                } else {
                    PyOSError::new_err(message)
                }
            }
            Error::Scenario(e) => scenario_error(e.to_string(), e.path()),
            // A cell the loader rejects: the loader's error, the message naming the cell.
            Error::Grid(e) => match e.scenario_error() {
                Some(source) => scenario_error(e.to_string(), source.path()),
                None => PyValueError::new_err(e.to_string()),
            },
            Error::Diverged(d) => diverged_error("the run", d, None),
            Error::RunDiverged(RunDiverged { run, diverged }) => {
                diverged_error(&format!("run {run}"), diverged, Some(run))
            }
            Error::Sweep(SweepError::NoRuns) => PyValueError::new_err("runs: must be >= 1, got 0"),
            // Chunks that do not make up one sweep are a wrong argument.
            Error::Sweep(
                e @ (SweepError::MissingRun { .. }
                | SweepError::DuplicateRun { .. }
                | SweepError::ForeignChunk { .. }),
            ) => PyValueError::new_err(e.to_string()),
            Error::Sweep(e) => PyRuntimeError::new_err(e.to_string()),
            Error::Argument(message) => PyValueError::new_err(message),
            Error::Urdf(_, mms_urdf::UrdfError::Io { path, source }) => {
                let message = format!("cannot read {}: {source}", path.display());
                if source.kind() == std::io::ErrorKind::NotFound {
                    PyFileNotFoundError::new_err(message)
                } else {
                    PyOSError::new_err(message)
                }
            }
            Error::Urdf(path, e) => PyValueError::new_err(format!("{}: {e}", path.display())),
            Error::Index(message) => PyIndexError::new_err(message),
            Error::Animation(e) if e.is_bad_input() => PyValueError::new_err(e.to_string()),
            Error::Animation(e @ mms_draw::AnimationError::Io { .. }) => {
                PyOSError::new_err(e.to_string())
            }
            Error::Animation(e) => PyRuntimeError::new_err(e.to_string()),
        }
    }
}

/// `Ok` unless `MMS_ISA` names no instruction set this CPU runs (then a `ValueError` that
/// says which it runs): what the front ends check before they run anything.
pub(crate) fn check_isa() -> PyResult<()> {
    mms_core::Isa::from_env()
        .map(|_| ())
        .map_err(|e| PyValueError::new_err(e.to_string()))
}

/// The extension module `mms._mms` (re-exported by the `mms` package).
#[pymodule]
fn _mms(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("ScenarioError", py.get_type::<ScenarioError>())?;
    m.add("SimulationError", py.get_type::<SimulationError>())?;
    m.add_class::<scenario::PyScenario>()?;
    m.add_class::<arm::PyArm>()?;
    m.add_class::<simulation::PySimulation>()?;
    m.add_class::<simulation::Trajectory>()?;
    m.add_class::<batch::PyBatch>()?;
    m.add_class::<sweep::SweepResult>()?;
    m.add_class::<controller::LawState>()?;
    m.add_function(wrap_pyfunction!(sweep::sweep, m)?)?;
    m.add_class::<grid::GridResult>()?;
    m.add_function(wrap_pyfunction!(grid::grid, m)?)?;
    m.add_function(wrap_pyfunction!(grid::_grid_cells, m)?)?;
    m.add_function(wrap_pyfunction!(grid::_merge_grid, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::sweep_chunk, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::merge_chunks, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("METRICS", convert::metric_names().to_vec())?;
    Ok(())
}
