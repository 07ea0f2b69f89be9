//! `mms.sweep`: the Monte-Carlo sweep of the experiment layer, run on its own thread with the
//! GIL released while the caller's thread waits for it, checking for Ctrl-C; and the same
//! sweep in pieces (`sweep_chunk`, `merge_chunks`: how `mms.dask` spreads it over a cluster).

use crate::Error;
use crate::convert::{metric_names, value_to_py};
use crate::scenario::PyScenario;
use core::num::NonZeroUsize;
use core::sync::atomic::{AtomicBool, Ordering};
use core::time::Duration;
use mms_core::Metric;
use mms_experiment::{PerMetric, PerRun, Summary, SweepChunk, SweepOptions, Timing};
use numpy::PyArray1;
use numpy::prelude::*;
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};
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
}

/// A pickled result: the summary, the settle times, the ultimate bounds.
type PickledResult = (Py<PyDict>, Py<PyDict>, Py<PyDict>);

impl SweepResult {
    /// The result of `summary`, its notes' remedies in Python's words.
    fn new(py: Python<'_>, summary: &Summary) -> PyResult<SweepResult> {
        let mut value =
            serde_json::to_value(summary).map_err(|e| Error::Argument(format!("summary: {e}")))?;
        let notes: Vec<String> = summary
            .notes
            .iter()
            .map(|n| n.describe(&|key, v| format!("scenario.with_overrides([\"{key}={v}\"])")))
            .collect();
        value["notes"] = notes.into();
        let summary_dict = value_to_py(py, &value)?.cast_into::<PyDict>()?;
        Ok(SweepResult {
            summary: summary_dict.unbind(),
            settle: settle_arrays(py, summary)?.unbind(),
            ultimate: ultimate_arrays(py, summary)?.unbind(),
        })
    }
}

#[pymethods]
impl SweepResult {
    /// Pickling: the summary dict and the arrays, as they are.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, PickledResult)> {
        let restore = py.get_type::<SweepResult>().getattr("_restore")?;
        let state = (
            self.summary.clone_ref(py),
            self.settle.clone_ref(py),
            self.ultimate.clone_ref(py),
        );
        Ok((restore, state))
    }

    /// A result from its pickled state.
    #[staticmethod]
    fn _restore(summary: Py<PyDict>, settle: Py<PyDict>, ultimate: Py<PyDict>) -> SweepResult {
        SweepResult {
            summary,
            settle,
            ultimate,
        }
    }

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
}

/// Runs `work` (a sweep or a chunk of one) on a scoped thread; this thread waits with the GIL
/// released and checks for signals every [`SIGNAL_POLL`], setting `work`'s cancel flag on
/// `KeyboardInterrupt` (off the main thread, as in a Dask worker, there are none to check).
fn run_interruptible<T: Send>(
    py: Python<'_>,
    work: impl FnOnce(&AtomicBool) -> T + Send,
) -> PyResult<T> {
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
    summary: &Summary,
    pick: impl Fn(&PerRun) -> &PerMetric<Vec<Option<f64>>>,
) -> PyResult<Bound<'py, PyDict>> {
    let runs = summary.per_run.len();
    let intervals = summary.intervals.len();
    let d = PyDict::new(py);
    for (m, name) in Metric::ALL.into_iter().zip(metric_names()) {
        let flat = summary.per_run.iter().flat_map(|r| {
            let row = pick(r).get(m);
            (0..intervals).map(move |s| row.get(s).copied().flatten().unwrap_or(f64::NAN))
        });
        let arr = PyArray1::from_iter(py, flat).reshape([runs, intervals])?;
        d.set_item(name, arr)?;
    }
    Ok(d)
}

/// Settle times per metric as (runs, intervals) arrays, NaN where not settled.
fn settle_arrays<'py>(py: Python<'py>, summary: &Summary) -> PyResult<Bound<'py, PyDict>> {
    per_run_arrays(py, summary, |r| &r.settle)
}

/// `{"max": …, "rms": …}`, each metric → (runs, intervals) array of the ultimate bound, NaN
/// where none.
fn ultimate_arrays<'py>(py: Python<'py>, summary: &Summary) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("max", per_run_arrays(py, summary, |r| &r.ultimate.max)?)?;
    d.set_item("rms", per_run_arrays(py, summary, |r| &r.ultimate.rms)?)?;
    Ok(d)
}

/// Runs the Monte-Carlo sweep of `scenario` (docs/model.md#monte-carlo-runs), exactly as
/// `mms-cli sweep`: `runs`
/// and `seed` default to the scenario's `sweep` block, `threads` to the machine's cores.
/// Releases the GIL; Ctrl-C cancels it with `KeyboardInterrupt`.
#[pyfunction]
#[pyo3(signature = (scenario, runs = None, seed = None, threads = None))]
pub(crate) fn sweep(
    py: Python<'_>,
    scenario: &Bound<'_, PyScenario>,
    runs: Option<u64>,
    seed: Option<u64>,
    threads: Option<usize>,
) -> PyResult<SweepResult> {
    let threads = thread_count(threads)?;
    let options = SweepOptions {
        runs,
        seed,
        threads,
    };
    let experiment = scenario.get().experiment();
    let summary = run_interruptible(py, |cancel| experiment.sweep(options, &|| {}, cancel))?
        .map_err(Error::from)?;
    SweepResult::new(py, &summary)
}

/// `threads` as a thread count (None: the machine's cores); 0 is a `ValueError`.
fn thread_count(threads: Option<usize>) -> Result<Option<NonZeroUsize>, Error> {
    threads
        .map(|t| {
            NonZeroUsize::new(t)
                .ok_or_else(|| Error::Argument("threads: must be >= 1, got 0".into()))
        })
        .transpose()
}

/// Runs the runs `start <= k < stop` of seed `seed` (default `sweep.seed`) of the sweep of
/// `scenario` on `threads` threads (default 1: a task of a cluster), with the GIL released;
/// their outcomes as bytes (small, exact, picklable) for `merge_chunks`.
#[pyfunction]
#[pyo3(
    signature = (scenario, start, stop, seed = None, threads = Some(1)),
    text_signature = "(scenario, start, stop, seed=None, threads=1)"
)]
pub(crate) fn sweep_chunk<'py>(
    py: Python<'py>,
    scenario: &Bound<'py, PyScenario>,
    start: u64,
    stop: u64,
    seed: Option<u64>,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyBytes>> {
    if stop < start {
        return Err(
            Error::Argument(format!("stop: must be >= start ({start}), got {stop}")).into(),
        );
    }
    let threads = thread_count(threads)?;
    let experiment = scenario.get().experiment();
    let seed = seed.unwrap_or(experiment.setup().default_seed);
    let chunk = run_interruptible(py, |cancel| {
        experiment.sweep_chunk(seed, start..stop, threads, &|| {}, cancel)
    })?
    .map_err(Error::from)?;
    Ok(PyBytes::new(py, &chunk.to_bytes()))
}

/// The `SweepResult` of a sweep of `scenario` from the bytes of `sweep_chunk` calls that
/// together ran runs 0..N of one seed, each once, in any sizes and order: the result
/// `sweep` gives (all but `summary["timing"]`, which reports `wall_seconds` on `threads`).
#[pyfunction]
#[pyo3(signature = (scenario, chunks, wall_seconds, threads = 1))]
pub(crate) fn merge_chunks(
    py: Python<'_>,
    scenario: &Bound<'_, PyScenario>,
    chunks: Vec<Bound<'_, PyBytes>>,
    wall_seconds: f64,
    threads: usize,
) -> PyResult<SweepResult> {
    let experiment = scenario.get().experiment();
    let chunks = chunks
        .iter()
        .enumerate()
        .map(|(i, b)| {
            SweepChunk::from_bytes(b.as_bytes())
                .map_err(|e| Error::Argument(format!("chunks[{i}]: {e}")))
        })
        .collect::<Result<Vec<_>, _>>()?;
    let runs = chunks.iter().map(|c| c.outcomes().len() as u64).sum();
    let timing = Timing::new(experiment.setup(), runs, wall_seconds, threads);
    let summary = experiment.summarize(chunks, timing).map_err(Error::from)?;
    SweepResult::new(py, &summary)
}
