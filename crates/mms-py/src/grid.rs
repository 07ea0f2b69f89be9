//! `mms.grid`: the experiment layer's grid study (every cell a full sweep over the same
//! seeds), run with the GIL released; `GridResult` holds the grid's JSON and shows one
//! statistic per cell as an array shaped like the grid.

use crate::Error;
use crate::args::{Interval, Natural, Runs, Seed, Threads, opt};
use crate::convert::{py_to_value, value_to_py};
use crate::scenario::PyScenario;
use crate::sweep::{SweepResult, python_set, run_interruptible, summarize_chunks, thread_count};
use mms_experiment::{
    Axis, CellSummary, Experiment, Grid, GridPlan, GridSummary, GridView, StatKind, Statistic,
    SweepOptions,
};
use mms_scenario::Scenario;
use numpy::PyArray1;
use numpy::prelude::*;
use pyo3::exceptions::PyImportError;
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyList, PyString, PyTuple};
use serde_json::Value;

/// A grid study's result.
#[pyclass(module = "mms", frozen)]
#[derive(Debug)]
pub(crate) struct GridResult {
    json: Value,
    view: GridView,
    /// The grid as the CLI's `--out` JSON: `axes`, `shape`, and per cell its `index`,
    /// `values`, `set` (its overrides) and `summary` (the plain sweep's).
    #[pyo3(get)]
    summary: Py<PyDict>,
    /// One `SweepResult` per cell, row-major (the last axis fastest).
    #[pyo3(get)]
    cells: Py<PyList>,
    /// `(path, values)` per axis.
    #[pyo3(get)]
    axes: Py<PyList>,
}

impl GridResult {
    /// The result of a grid's JSON (a pickled result).
    fn from_json(py: Python<'_>, json: Value) -> PyResult<GridResult> {
        let view = GridView::from_json(&json).map_err(Error::Grid)?;
        let cells = PyList::empty(py);
        for c in json["cells"].as_array().into_iter().flatten() {
            cells.append(SweepResult::from_json(py, &c["summary"])?)?;
        }
        GridResult::new(py, json, view, cells)
    }

    /// The result of a grid: its JSON for `summary`, the view and the cells' arrays from
    /// the typed summaries (not read back from the JSON).
    fn from_summary(py: Python<'_>, grid: &GridSummary) -> PyResult<GridResult> {
        let json = grid.to_json(&python_set);
        let cells = PyList::empty(py);
        for (c, cell) in json["cells"]
            .as_array()
            .into_iter()
            .flatten()
            .zip(&grid.cells)
        {
            let summary = &cell.summary;
            let result =
                SweepResult::new(py, &c["summary"], &summary.per_run, summary.intervals.len())?;
            cells.append(result)?;
        }
        GridResult::new(py, json, grid.view(), cells)
    }

    fn new(
        py: Python<'_>,
        json: Value,
        view: GridView,
        cells: Bound<'_, PyList>,
    ) -> PyResult<GridResult> {
        let axes = PyList::empty(py);
        for a in &view.axes {
            let values = value_to_py(py, &Value::Array(a.values.clone()))?;
            axes.append(PyTuple::new(
                py,
                [PyString::new(py, &a.path).into_any(), values],
            )?)?;
        }
        Ok(GridResult {
            summary: value_to_py(py, &json)?.cast_into::<PyDict>()?.unbind(),
            cells: cells.unbind(),
            axes: axes.unbind(),
            json,
            view,
        })
    }
}

#[pymethods]
impl GridResult {
    /// The number of values on each axis.
    #[getter]
    fn shape(&self) -> Vec<usize> {
        self.view.shape()
    }

    /// One statistic per cell, `"<metric>.<statistic>"` (`"formation.median"`,
    /// `"tracking.p95"`, `"estimator.settled"`, `"formation.ub_median"`) or
    /// `"effort.<statistic>"` (`"effort.peak_median"`), in dwell interval `interval`, as a
    /// float64 array of the grid's shape; NaN where there is none (not settled: a median
    /// once half the runs did not settle, a min once none did; every run diverged, for the
    /// effort).
    #[pyo3(
        signature = (stat, interval = Natural::ZERO),
        text_signature = "($self, stat, interval=0)"
    )]
    fn statistic<'py>(
        &self,
        py: Python<'py>,
        stat: &str,
        interval: Natural<Interval>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let interval = interval.count();
        let stat = Statistic::parse(stat).map_err(Error::Grid)?;
        let values = self.view.statistic(stat, interval).map_err(Error::Grid)?;
        let flat = values.into_iter().map(|v| v.unwrap_or(f64::NAN));
        Ok(PyArray1::from_iter(py, flat)
            .reshape(self.view.shape())?
            .into_any())
    }

    /// `statistic(f"{metric}.{stat}", interval)`: by default the median settle time.
    #[pyo3(
        signature = (metric, stat = "median", interval = Natural::ZERO),
        text_signature = "($self, metric, stat=\"median\", interval=0)"
    )]
    fn settle<'py>(
        &self,
        py: Python<'py>,
        metric: &str,
        stat: &str,
        interval: Natural<Interval>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.statistic(py, &format!("{metric}.{stat}"), interval)
    }

    /// One row per cell, dwell interval and metric (the CLI's `--csv`) as a
    /// `pandas.DataFrame`: a column per axis, then interval, start, end, metric, runs, tol,
    /// settled, min, median, p95, max, median_settled, p95_settled, ub_median, ub_p95,
    /// rms_median, rms_p95 (NaN: none).
    fn to_pandas<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let pandas = py.import("pandas").map_err(|e| {
            PyImportError::new_err(format!(
                "GridResult.to_pandas needs pandas, which is not installed ({e}); \
                 `pip install pandas`, or use GridResult.statistic / .summary without it"
            ))
        })?;
        let rows = self.view.rows();
        let columns = PyDict::new(py);
        for (k, axis) in self.view.axes.iter().enumerate() {
            let values: Vec<Value> = rows.iter().map(|r| r.values[k].clone()).collect();
            columns.set_item(&axis.path, value_to_py(py, &Value::Array(values))?)?;
        }
        columns.set_item(
            "interval",
            rows.iter().map(|r| r.interval).collect::<Vec<_>>(),
        )?;
        columns.set_item("start", rows.iter().map(|r| r.start).collect::<Vec<_>>())?;
        columns.set_item("end", rows.iter().map(|r| r.end).collect::<Vec<_>>())?;
        columns.set_item(
            "metric",
            rows.iter().map(|r| r.metric.name()).collect::<Vec<_>>(),
        )?;
        columns.set_item("runs", rows.iter().map(|r| r.runs).collect::<Vec<_>>())?;
        for (j, kind) in StatKind::ALL.iter().enumerate() {
            let values: Vec<f64> = rows
                .iter()
                .map(|r| r.stats[j].unwrap_or(f64::NAN))
                .collect();
            columns.set_item(kind.name(), values)?;
        }
        pandas.getattr("DataFrame")?.call1((columns,))
    }

    fn __len__(&self) -> usize {
        self.view.cells.len()
    }

    fn __repr__(&self) -> String {
        let axes: Vec<String> = self
            .view
            .axes
            .iter()
            .map(|a| format!("{}: {}", a.path, a.values.len()))
            .collect();
        format!(
            "GridResult(scenario={}, axes={{{}}}, runs={})",
            self.json["scenario"],
            axes.join(", "),
            self.json["runs"]
        )
    }

    /// A result from the grid's JSON text (what pickling stores).
    #[staticmethod]
    fn _from_json(py: Python<'_>, text: &str) -> PyResult<GridResult> {
        let json: Value = serde_json::from_str(text)
            .map_err(|e| Error::Argument(format!("grid summary: {e}")))?;
        GridResult::from_json(py, json)
    }

    /// Pickling: the grid's JSON.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, (String,))> {
        let cls = py.get_type::<GridResult>().getattr("_from_json")?;
        Ok((cls, (self.json.to_string(),)))
    }
}

/// The axes of a `{path: values}` mapping: each values a sequence (of JSON values, e.g.
/// numbers or names) or a string, read as the CLI's `--grid path=STRING`
/// (`"0.001:0.01:4"`, `"2,4,8"`).
fn axes(spec: &Bound<'_, PyAny>) -> PyResult<Vec<Axis>> {
    let spec = spec.cast::<PyDict>().map_err(|_| {
        Error::Argument(
            "axes: expected a dict {path: values}, e.g. {\"controller.beta\": [2, 4, 8]}".into(),
        )
    })?;
    let mut out = Vec::new();
    for (path, values) in spec.iter() {
        let path: String = path
            .extract()
            .map_err(|_| Error::Argument("axes: the keys must be dotted paths (str)".into()))?;
        let axis = if let Ok(text) = values.cast::<PyString>() {
            Axis::parse(&format!("{path}={}", text.to_str()?))
        } else {
            let items = values
                .try_iter()
                .map_err(|_| {
                    Error::Argument(format!(
                        "axes[{path:?}]: expected a sequence of values or a \"start:stop:count\" string"
                    ))
                })?
                .map(|item| py_to_value(&item?, &path).map_err(PyErr::from))
                .collect::<PyResult<Vec<Value>>>()?;
            Axis::new(&path, items)
        };
        out.push(axis.map_err(Error::Grid)?);
    }
    Ok(out)
}

/// Runs a grid study of `scenario`: one full sweep per combination of the `axes`' values
/// (`{"controller.beta": [2, 4, 8], "simulation.dt": [0.01, 0.005]}`; dotted paths as in
/// `Scenario.with_overrides`), every cell over the same seeds and runs, exactly as
/// `mms-cli sweep --grid`. At most 1000000 cells (the product of the axes' value counts):
/// more raises `ValueError`, before anything runs. Every cell is validated first. Releases
/// the GIL (held with `controller`); Ctrl-C cancels it with `KeyboardInterrupt`. With
/// `controller`, every cell is swept under that Python law, as `sweep(..., controller=...)`
/// sweeps.
#[pyfunction]
#[pyo3(signature = (scenario, axes, runs = None, seed = None, threads = None, controller = None))]
pub(crate) fn grid(
    py: Python<'_>,
    scenario: &Bound<'_, PyScenario>,
    axes: &Bound<'_, PyAny>,
    runs: Option<Natural<Runs>>,
    seed: Option<Natural<Seed>>,
    threads: Option<Natural<Threads>>,
    controller: Option<&Bound<'_, PyAny>>,
) -> PyResult<GridResult> {
    let (runs, seed) = (opt(runs), opt(seed));
    crate::check_isa()?;
    let options = SweepOptions {
        runs,
        seed,
        threads: thread_count(threads),
        lanes: None,
    };
    if let Some(law) = controller {
        crate::controller::check_callable(law)?;
    }
    let plan = plan(py, scenario, axes)?;
    let summary = match controller {
        Some(law) => plan.sweep_each(|experiment| {
            crate::controller::sweep_controlled(py, experiment, options, law)
        })?,
        None => run_interruptible(py, |cancel| plan.sweep(options, &|| {}, cancel))?
            .map_err(Error::from)?,
    };
    GridResult::from_summary(py, &summary)
}

/// Every cell of the grid of `scenario` over `axes`, validated (what `grid` runs).
fn plan(
    py: Python<'_>,
    scenario: &Bound<'_, PyScenario>,
    axes: &Bound<'_, PyAny>,
) -> PyResult<GridPlan> {
    let grid = Grid::new(self::axes(axes)?).map_err(Error::Grid)?;
    let base = scenario.get().inner.to_value().to_string();
    Ok(py
        .detach(|| grid.plan(|cell| Scenario::from_json_with_overrides(&base, cell)))
        .map_err(Error::Grid)?)
}

/// `mms.dask.grid`'s first half: per cell of `grid(scenario, axes)` (row-major), its
/// overrides and its scenario, every cell validated, nothing run.
#[pyfunction]
pub(crate) fn _grid_cells(
    py: Python<'_>,
    scenario: &Bound<'_, PyScenario>,
    axes: &Bound<'_, PyAny>,
) -> PyResult<Vec<(Vec<String>, PyScenario)>> {
    let plan = plan(py, scenario, axes)?;
    Ok(plan
        .cells()
        .iter()
        .map(|(cell, s)| (cell.overrides.clone(), PyScenario::new(s.clone())))
        .collect())
}

/// `mms.dask.grid`'s second half: the `GridResult` of `grid(scenario, axes)` from each
/// cell's `sweep_chunk` bytes (`chunks[c]` for cell c, row-major), every cell's timing the
/// whole grid's `wall_seconds` on `threads`.
#[pyfunction]
#[pyo3(
    signature = (scenario, axes, chunks, wall_seconds, threads = Natural::ONE),
    text_signature = "(scenario, axes, chunks, wall_seconds, threads=1)"
)]
pub(crate) fn _merge_grid(
    py: Python<'_>,
    scenario: &Bound<'_, PyScenario>,
    axes: &Bound<'_, PyAny>,
    chunks: Vec<Vec<Bound<'_, PyBytes>>>,
    wall_seconds: f64,
    threads: Natural<Threads>,
) -> PyResult<GridResult> {
    let plan = plan(py, scenario, axes)?;
    if chunks.len() != plan.cells().len() {
        return Err(Error::Argument(format!(
            "chunks: expected one list of chunks per cell ({}), got {}",
            plan.cells().len(),
            chunks.len()
        ))
        .into());
    }
    let cells = plan
        .cells()
        .iter()
        .zip(&chunks)
        .enumerate()
        .map(|(c, ((cell, scenario), chunks))| {
            let experiment = Experiment::new(scenario.clone()).map_err(Error::from)?;
            let name = format!("chunks[{c}]");
            Ok(CellSummary {
                cell: cell.clone(),
                summary: summarize_chunks(
                    &experiment,
                    &name,
                    chunks,
                    wall_seconds,
                    threads.count(),
                )?,
            })
        })
        .collect::<PyResult<Vec<_>>>()?;
    let summary = GridSummary {
        axes: plan.axes().to_vec(),
        cells,
        wall_seconds,
    };
    GridResult::from_summary(py, &summary)
}
