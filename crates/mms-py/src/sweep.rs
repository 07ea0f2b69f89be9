//! `mms.sweep`: the Monte-Carlo sweep of the experiment layer, run on its own thread with the
//! GIL released while the caller's thread waits for it, checking for Ctrl-C; and the same
//! sweep in pieces (`sweep_chunk`, `merge_chunks`: how `mms.dask` spreads it over a cluster).

use crate::Error;
use crate::args::{Natural, Runs, Seed, Start, Stop, Threads, opt};
use crate::convert::{lanes_of, metric_names, py_to_value, value_to_py};
use crate::scenario::PyScenario;
use core::num::NonZeroUsize;
use core::sync::atomic::{AtomicBool, Ordering};
use core::time::Duration;
use mms_core::Metric;
use mms_experiment::{Lanes, PerMetric, PerRun, SweepChunk, SweepError, SweepOptions, Timing};
use numpy::prelude::*;
use numpy::{PyArray1, PyArray2};
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};
use serde_json::Value;
use std::sync::Mutex;
use std::sync::mpsc::{self, RecvTimeoutError};

/// How long the waiting thread sleeps between two checks for Ctrl-C.
const SIGNAL_POLL: Duration = Duration::from_millis(50);

/// A sweep's result.
#[pyclass(module = "mms", frozen)]
#[derive(Debug)]
pub(crate) struct SweepResult {
    /// The summary, as the CLI's `--out` JSON (with `timing`).
    #[pyo3(get)]
    summary: Py<PyDict>,
    /// metric → (runs, intervals) array of settle times (s after the interval's start),
    /// NaN where not settled.
    #[pyo3(get)]
    settle: Py<PyDict>,
    /// `{"max": {metric: array}, "rms": {metric: array}}`: each run's ultimate bound per
    /// dwell interval as (runs, intervals) arrays, NaN where none (a diverged run).
    #[pyo3(get)]
    ultimate: Py<PyDict>,
    /// (runs, intervals): each run's fraction of recorded instants with a joint outside its
    /// position limits, NaN for a diverged run; `None` where no arm has position limits.
    #[pyo3(get)]
    outside_limits: Option<Py<PyArray2<f64>>>,
    /// `{"peak": a, "rms": a}`: each run's effort per dwell interval as (runs, intervals)
    /// arrays, the largest agent's peak |τ| and RMS ‖τ‖, NaN for a diverged run.
    #[pyo3(get)]
    effort: Py<PyDict>,
}

#[pymethods]
impl SweepResult {
    fn __repr__(&self, py: Python<'_>) -> String {
        let s = self.summary.bind(py);
        let get = |k: &str| {
            s.get_item(k)
                .ok()
                .flatten()
                .and_then(|v| v.repr().ok().map(|r| r.to_string()))
                .unwrap_or_default()
        };
        format!(
            "SweepResult(scenario={}, runs={}, seed={})",
            get("scenario"),
            get("runs"),
            get("seed")
        )
    }

    /// A result from its summary's JSON text (what pickling stores).
    #[staticmethod]
    fn _from_json(py: Python<'_>, text: &str) -> PyResult<SweepResult> {
        let value: Value = serde_json::from_str(text)
            .map_err(|e| Error::Argument(format!("sweep summary: {e}")))?;
        SweepResult::from_json(py, &value)
    }

    /// Pickling: the summary's JSON.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, (String,))> {
        let value = py_to_value(self.summary.bind(py).as_any(), "summary")?;
        let cls = py.get_type::<SweepResult>().getattr("_from_json")?;
        Ok((cls, (value.to_string(),)))
    }
}

impl SweepResult {
    /// The result of a summary's JSON (as `mms_experiment::Summary::to_json` writes it).
    pub(crate) fn from_json(py: Python<'_>, value: &Value) -> PyResult<SweepResult> {
        let per_run: Vec<PerRun> = serde_json::from_value(value["per_run"].clone())
            .map_err(|e| Error::Argument(format!("sweep summary: per_run: {e}")))?;
        let intervals = value["intervals"].as_array().map_or(0, Vec::len);
        SweepResult::new(py, value, &per_run, intervals)
    }

    /// The result of a sweep's summary: its JSON for `summary`, the arrays from the typed
    /// per-run values (not read back from the JSON).
    pub(crate) fn from_summary(
        py: Python<'_>,
        summary: &mms_experiment::Summary,
    ) -> PyResult<SweepResult> {
        let value = summary.to_json(&python_set);
        SweepResult::new(py, &value, &summary.per_run, summary.intervals.len())
    }

    /// The result of a summary's JSON `value`, whose runs are `per_run`.
    pub(crate) fn new(
        py: Python<'_>,
        value: &Value,
        per_run: &[PerRun],
        intervals: usize,
    ) -> PyResult<SweepResult> {
        let ultimate = PyDict::new(py);
        ultimate.set_item(
            "max",
            per_run_arrays(py, per_run, intervals, |r| &r.ultimate.max)?,
        )?;
        ultimate.set_item(
            "rms",
            per_run_arrays(py, per_run, intervals, |r| &r.ultimate.rms)?,
        )?;
        let array = |pick: &dyn Fn(&PerRun) -> &[Option<f64>]| {
            runs_by_intervals(py, per_run, intervals, pick).map(Bound::unbind)
        };
        let outside_limits = if per_run.iter().any(|r| r.outside_limits.is_some()) {
            Some(array(&|r| r.outside_limits.as_deref().unwrap_or(&[]))?)
        } else {
            None
        };
        let effort = PyDict::new(py);
        effort.set_item("peak", array(&|r| &r.effort.peak)?)?;
        effort.set_item("rms", array(&|r| &r.effort.rms)?)?;
        Ok(SweepResult {
            summary: value_to_py(py, value)?.cast_into::<PyDict>()?.unbind(),
            settle: per_run_arrays(py, per_run, intervals, |r| &r.settle)?.unbind(),
            ultimate: ultimate.unbind(),
            outside_limits,
            effort: effort.unbind(),
        })
    }
}

/// How Python says "set this scenario value", in the notes' remedies.
pub(crate) fn python_set(key: &str, value: &str) -> String {
    format!("scenario.with_overrides([\"{key}={value}\"])")
}

/// `threads` as the sweep takes it: `None` for the default (a `Natural<Threads>` is >= 1).
pub(crate) fn thread_count(threads: Option<Natural<Threads>>) -> Option<NonZeroUsize> {
    threads.and_then(|t| NonZeroUsize::new(t.count()))
}

/// Runs `work` (a sweep, or a grid of them) on a scoped thread; this thread waits with the
/// GIL released and checks for signals every [`SIGNAL_POLL`], setting `work`'s cancel flag
/// on `KeyboardInterrupt`.
pub(crate) fn run_interruptible<T: Send>(
    py: Python<'_>,
    work: impl FnOnce(&AtomicBool) -> Result<T, SweepError> + Send,
) -> PyResult<Result<T, SweepError>> {
    let cancel = AtomicBool::new(false);
    std::thread::scope(|scope| {
        let (tx, rx) = mpsc::channel();
        let rx = Mutex::new(rx);
        let cancel = &cancel;
        let worker = std::thread::Builder::new()
            .name("mms-sweep".into())
            .spawn_scoped(scope, move || {
                let out = work(cancel);
                // The receiver outlives the scope; a failed send cannot happen.
                let _ = tx.send(out);
            })
            .map_err(|e| PyRuntimeError::new_err(format!("cannot start the sweep thread: {e}")))?;
        let wait = |timeout: Option<Duration>| {
            py.detach(|| {
                let rx = rx.lock().unwrap_or_else(|p| p.into_inner());
                match timeout {
                    Some(t) => rx.recv_timeout(t),
                    None => rx.recv().map_err(|_| RecvTimeoutError::Disconnected),
                }
            })
        };
        let outcome = loop {
            match wait(Some(SIGNAL_POLL)) {
                Ok(out) => break Ok(out),
                Err(RecvTimeoutError::Timeout) => {
                    if let Err(interrupt) = py.check_signals() {
                        cancel.store(true, Ordering::Relaxed);
                        // Let the workers finish the runs in flight, then raise.
                        let _ = wait(None);
                        break Err(interrupt);
                    }
                }
                Err(RecvTimeoutError::Disconnected) => {
                    break Err(PyRuntimeError::new_err(
                        "the sweep thread stopped without a result",
                    ));
                }
            }
        };
        let joined = py.detach(|| worker.join());
        match joined {
            Ok(()) => outcome,
            Err(_) => Err(PyRuntimeError::new_err(
                "internal error: the sweep panicked (please report it)",
            )),
        }
    })
}

/// One per-run quantity per metric (`pick` chooses it from a run's row) as (runs,
/// intervals) arrays, NaN where a run has none.
fn per_run_arrays<'py>(
    py: Python<'py>,
    per_run: &[PerRun],
    intervals: usize,
    pick: impl Fn(&PerRun) -> &PerMetric<Vec<Option<f64>>>,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (m, name) in Metric::ALL.into_iter().zip(metric_names()) {
        d.set_item(
            name,
            runs_by_intervals(py, per_run, intervals, &|r| pick(r).get(m))?,
        )?;
    }
    Ok(d)
}

/// One per-run quantity per dwell interval (`pick` chooses a run's row) as a (runs,
/// intervals) array, NaN where a run has none.
fn runs_by_intervals<'py>(
    py: Python<'py>,
    per_run: &[PerRun],
    intervals: usize,
    pick: &dyn Fn(&PerRun) -> &[Option<f64>],
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let flat = per_run.iter().flat_map(|r| {
        let row = pick(r);
        (0..intervals).map(move |s| row.get(s).copied().flatten().unwrap_or(f64::NAN))
    });
    PyArray1::from_iter(py, flat).reshape([per_run.len(), intervals])
}

/// Runs the Monte-Carlo sweep of `scenario` (docs/model.md#monte-carlo-runs), exactly as
/// `mms-cli sweep`: `runs`
/// and `seed` default to the scenario's `sweep` block, `threads` to the machine's cores,
/// `lanes` (runs stepped together in SIMD lanes: 1, 4 or 8) to 8; the result is the same
/// for any `threads` and `lanes`. Releases the GIL; Ctrl-C cancels it with
/// `KeyboardInterrupt`.
///
/// With `controller`, a Python callable, the same runs go under that law instead of the
/// built-in one (`crate::controller`): it is called once per sampling instant with the
/// state of a pack of runs and returns their torques; the GIL is then held, between the
/// periods' Rust work.
#[pyfunction]
#[pyo3(signature = (scenario, runs = None, seed = None, threads = None, lanes = None, controller = None))]
pub(crate) fn sweep(
    py: Python<'_>,
    scenario: &Bound<'_, PyScenario>,
    runs: Option<Natural<Runs>>,
    seed: Option<Natural<Seed>>,
    threads: Option<Natural<Threads>>,
    lanes: Option<i64>,
    controller: Option<&Bound<'_, PyAny>>,
) -> PyResult<SweepResult> {
    let (runs, seed) = (opt(runs), opt(seed));
    let lanes = lanes_of(lanes)?;
    let options = SweepOptions {
        runs,
        seed,
        threads: thread_count(threads),
        lanes,
    };
    let experiment = scenario.get().experiment_to_run()?;
    let summary = match controller {
        Some(law) => crate::controller::sweep_controlled(py, &experiment, options, law)?,
        None => run_interruptible(py, |cancel| experiment.sweep(options, &|| {}, cancel))?
            .map_err(Error::from)?,
    };
    SweepResult::from_summary(py, &summary)
}

/// Runs the runs `start <= k < stop` of seed `seed` (default `sweep.seed`) of the sweep of
/// `scenario` on `threads` threads (default 1: a task of a cluster), with the GIL released;
/// their outcomes as bytes (small, exact, picklable) for `merge_chunks`.
#[pyfunction]
#[pyo3(
    signature = (scenario, start, stop, seed = None, threads = Some(Natural::ONE)),
    text_signature = "(scenario, start, stop, seed=None, threads=1)"
)]
pub(crate) fn sweep_chunk<'py>(
    py: Python<'py>,
    scenario: &Bound<'py, PyScenario>,
    start: Natural<Start>,
    stop: Natural<Stop>,
    seed: Option<Natural<Seed>>,
    threads: Option<Natural<Threads>>,
) -> PyResult<Bound<'py, PyBytes>> {
    let (start, stop, seed) = (start.get(), stop.get(), opt(seed));
    if stop < start {
        return Err(
            Error::Argument(format!("stop: must be >= start ({start}), got {stop}")).into(),
        );
    }
    let threads = thread_count(threads);
    let experiment = scenario.get().experiment_to_run()?;
    let seed = seed.unwrap_or(experiment.setup().default_seed);
    let chunk = run_interruptible(py, |cancel| {
        experiment.sweep_chunk(seed, start..stop, threads, None, &|| {}, cancel)
    })?
    .map_err(Error::from)?;
    Ok(PyBytes::new(py, &chunk.to_bytes()))
}

/// The summary of `experiment`'s sweep from the bytes of `sweep_chunk` calls (each checked
/// against the experiment's fingerprint; errors name the argument `name`), timed as
/// `wall_seconds` on `threads`.
pub(crate) fn summarize_chunks(
    experiment: &mms_experiment::Experiment,
    name: &str,
    chunks: &[Bound<'_, PyBytes>],
    wall_seconds: f64,
    threads: usize,
) -> PyResult<mms_experiment::Summary> {
    let chunks = chunks
        .iter()
        .enumerate()
        .map(|(i, b)| {
            SweepChunk::from_bytes(b.as_bytes())
                .map_err(|e| Error::Argument(format!("{name}[{i}]: {e}")))
        })
        .collect::<Result<Vec<_>, _>>()?;
    let runs = chunks.iter().map(|c| c.outcomes().len() as u64).sum();
    let timing = Timing::new(
        experiment.setup(),
        runs,
        wall_seconds,
        threads,
        experiment.runs_in(Lanes::default_for_this_machine()),
    );
    Ok(experiment.summarize(chunks, timing).map_err(Error::from)?)
}

/// The `SweepResult` of a sweep of `scenario` from the bytes of `sweep_chunk` calls that
/// together ran runs 0..N of one seed, each once, in any sizes and order: the result
/// `sweep` gives (all but `summary["timing"]`, which reports `wall_seconds` on `threads`).
/// A chunk computed for another scenario (its fingerprint differs), with another seed or
/// in another chunk format version raises `ValueError` naming which.
#[pyfunction]
#[pyo3(
    signature = (scenario, chunks, wall_seconds, threads = Natural::ONE),
    text_signature = "(scenario, chunks, wall_seconds, threads=1)"
)]
pub(crate) fn merge_chunks(
    py: Python<'_>,
    scenario: &Bound<'_, PyScenario>,
    chunks: Vec<Bound<'_, PyBytes>>,
    wall_seconds: f64,
    threads: Natural<Threads>,
) -> PyResult<SweepResult> {
    let experiment = scenario.get().experiment_to_run()?;
    let summary = summarize_chunks(
        &experiment,
        "chunks",
        &chunks,
        wall_seconds,
        threads.count(),
    )?;
    SweepResult::from_summary(py, &summary)
}
