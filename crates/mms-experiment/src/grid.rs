//! Grid studies: the cartesian product of parameter values, each cell a full sweep over the
//! same seeds.
//!
//! An [`Axis`] is a dotted scenario path (as in `--set`) with a list of values, written
//! `path=v1,v2,v3` or `path=start:stop:count` (evenly spaced, both ends included). A [`Grid`]
//! of axes has one [`Cell`] per combination of values, in row-major order (the last axis
//! varies fastest); a cell is a list of `path=VALUE` overrides applied after the front end's
//! own, so its scenario goes through the loader's override and validation path like any
//! `--set`. [`GridPlan::sweep`] runs every cell's sweep with the same seed and run count, so
//! run k of every cell starts from the same random draw (common random numbers: the cells
//! compare run for run), and a cell's [`Summary`] is exactly the plain sweep's with the
//! same overrides.
//!
//! The grid's JSON ([`GridSummary::to_json`], streamed by [`GridSummary::write_json`])
//! holds every cell's full summary with its values; a [`GridView`] (of the summary, or read
//! back from that JSON) is what the front ends' tables, CSV rows, heat maps and arrays
//! show, picking one [`Statistic`] (`formation.median`, `tracking.settled`,
//! `effort.peak_median`, …) per cell.

use crate::experiment::Experiment;
use crate::statistic::{StatKind, Statistic};
use crate::summary::{DivergedRun, IntervalSummary, SetSyntax, Summary};
use crate::sweep::{SweepError, SweepOptions};
use mms_core::Metric;
use mms_scenario::{Scenario, ScenarioError};
use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

/// A grid that cannot be built or read.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum GridError {
    /// An axis spec (`path=v1,v2` or `path=start:stop:count`) that does not parse.
    #[error("grid {spec}: {message}")]
    Spec {
        /// The spec as given.
        spec: String,
        /// What is wrong and what was expected.
        message: String,
    },
    /// No axis at all.
    #[error("grid: no axes (expected at least one path=v1,v2,...)")]
    NoAxes,
    /// The same path on two axes.
    #[error("grid {path}: the path is on two axes")]
    DuplicateAxis {
        /// The repeated path.
        path: String,
    },
    /// More cells than [`MAX_GRID_CELLS`] (the product of the axes' value counts).
    #[error(
        "grid: {} cells ({}), more than the {MAX_GRID_CELLS} a grid may have; use fewer values per axis or fewer axes",
        cells.map_or_else(|| "more than 2^64".to_owned(), |c| c.to_string()),
        shape.iter().map(ToString::to_string).collect::<Vec<_>>().join(" × ")
    )]
    TooManyCells {
        /// The number of cells (`None`: too many to count in 64 bits).
        cells: Option<u64>,
        /// The number of values on each axis.
        shape: Vec<usize>,
    },
    /// A cell whose scenario the loader rejects (unknown path, wrong type, out of range).
    #[error("grid cell {cell}: {source}")]
    Cell {
        /// The cell's values, `path=value, path=value`.
        cell: String,
        /// The loader's error, naming the field.
        source: ScenarioError,
    },
    /// A statistic name that is not `<metric>.<statistic>`.
    #[error("statistic {text}: {message}")]
    Statistic {
        /// The name as given.
        text: String,
        /// What was expected.
        message: String,
    },
    /// A dwell interval the cells do not have.
    #[error("interval {interval}: out of range, the cells have {intervals} dwell intervals")]
    Interval {
        /// The interval asked for.
        interval: usize,
        /// How many there are.
        intervals: usize,
    },
    /// Grid JSON that is not what [`GridSummary::to_json`] writes.
    #[error("grid summary: {0}")]
    Json(String),
}

/// The most cells a grid may have (the product of its axes' value counts): every cell's
/// scenario is built and validated before the first run, and every cell's summary is held
/// until the last, so a larger grid is refused before anything is allocated for it.
pub const MAX_GRID_CELLS: u64 = 1_000_000;

impl GridError {
    /// The loader's error of a [`GridError::Cell`].
    pub fn scenario_error(&self) -> Option<&ScenarioError> {
        match self {
            GridError::Cell { source, .. } => Some(source),
            _ => None,
        }
    }
}

/// One axis: a dotted scenario path and its values (JSON, as `--set` reads them).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Axis {
    /// The dotted path in its canonical spelling (`controller.beta`, `formations[0].until`).
    pub path: String,
    /// The values, in order.
    pub values: Vec<Value>,
}

/// A number as JSON: integral values as integers (so integer fields accept them).
fn number(x: f64) -> Value {
    if x == x.trunc() && x.abs() < 9_007_199_254_740_992.0 {
        Value::from(x as i64)
    } else {
        Value::from(x)
    }
}

/// A value as labels and tables show it: strings bare, everything else as JSON.
pub fn show_value(value: &Value) -> String {
    match value {
        Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

impl Axis {
    /// An axis of given values (Python's `{"controller.beta": [2, 4, 8]}`). The path is
    /// kept in its canonical spelling ([`mms_scenario::canonical_path`]:
    /// `formations.0.until` is `formations[0].until`), so that one field cannot be on two
    /// axes under two spellings.
    pub fn new(path: &str, values: Vec<Value>) -> Result<Axis, GridError> {
        let path = path.trim();
        if path.is_empty() {
            return Err(GridError::Spec {
                spec: format!("{path}=…"),
                message: "empty path, expected a dotted scenario path like controller.beta"
                    .to_owned(),
            });
        }
        let Some(canonical) = mms_scenario::canonical_path(path) else {
            return Err(GridError::Spec {
                spec: path.to_owned(),
                message: "not a path: expected keys and indices like formations.0.until or formations[0].until".to_owned(),
            });
        };
        if values.is_empty() {
            return Err(GridError::Spec {
                spec: path.to_owned(),
                message: "empty value list, expected at least one value".to_owned(),
            });
        }
        Ok(Axis {
            path: canonical,
            values,
        })
    }

    /// Parses `path=v1,v2,v3` (each value JSON, else a string, as `--set` reads it) or
    /// `path=start:stop:count` (`count` ≥ 1 evenly spaced numbers from `start` to `stop`,
    /// both included; `count` = 1 gives `start`).
    pub fn parse(spec: &str) -> Result<Axis, GridError> {
        let fail = |message: String| GridError::Spec {
            spec: spec.to_owned(),
            message,
        };
        let (path, list) = spec
            .split_once('=')
            .ok_or_else(|| fail("expected path=v1,v2,... or path=start:stop:count".to_owned()))?;
        let list = list.trim();
        if list.is_empty() {
            return Err(fail(
                "empty value list, expected path=v1,v2,... or path=start:stop:count".to_owned(),
            ));
        }
        let values = if list.contains(':') && !list.contains(',') {
            range(list).map_err(fail)?
        } else {
            list.split(',')
                .enumerate()
                .map(|(i, item)| {
                    let item = item.trim();
                    if item.is_empty() {
                        return Err(fail(format!("value {} is empty", i + 1)));
                    }
                    mms_scenario::override_value(item)
                        .map_err(|e| fail(format!("value {}: {e}", i + 1)))
                })
                .collect::<Result<Vec<_>, _>>()?
        };
        Axis::new(path, values).map_err(|e| match e {
            GridError::Spec { message, .. } => fail(message),
            other => other,
        })
    }
}

/// `start:stop:count` as numbers.
fn range(text: &str) -> Result<Vec<Value>, String> {
    let usage = "expected start:stop:count (two numbers and a count >= 1, e.g. 0.001:0.01:4)";
    let parts: Vec<&str> = text.split(':').map(str::trim).collect();
    let [start, stop, count] = parts[..] else {
        return Err(format!("{usage}, got {} parts", parts.len()));
    };
    let num = |what: &str, s: &str| -> Result<f64, String> {
        s.parse::<f64>()
            .ok()
            .filter(|x| x.is_finite())
            .ok_or_else(|| format!("{what} \"{s}\" is not a finite number ({usage})"))
    };
    let (start, stop) = (num("start", start)?, num("stop", stop)?);
    let count = count
        .parse::<usize>()
        .ok()
        .filter(|&c| c >= 1)
        .ok_or_else(|| format!("count \"{count}\" is not an integer >= 1 ({usage})"))?;
    if count > 10_000 {
        return Err(format!(
            "count {count}: at most 10000 values per axis ({usage})"
        ));
    }
    Ok((0..count)
        .map(|i| {
            if i + 1 == count && count > 1 {
                number(stop)
            } else if i == 0 {
                number(start)
            } else {
                number(start + (stop - start) * i as f64 / (count - 1) as f64)
            }
        })
        .collect())
}

/// One combination of values: its index on every axis and its overrides.
#[derive(Clone, Debug, PartialEq)]
pub struct Cell {
    /// Index on each axis.
    pub index: Vec<usize>,
    /// The value on each axis.
    pub values: Vec<Value>,
    /// `path=VALUE` per axis, applied after the front end's own overrides.
    pub overrides: Vec<String>,
    /// `path=value, path=value`: how errors and tables name the cell.
    pub label: String,
}

/// Axes and their cartesian product.
#[derive(Clone, Debug, PartialEq)]
pub struct Grid {
    axes: Vec<Axis>,
}

impl Grid {
    /// A grid of at least one axis, no path twice, at most [`MAX_GRID_CELLS`] cells.
    pub fn new(axes: Vec<Axis>) -> Result<Grid, GridError> {
        if axes.is_empty() {
            return Err(GridError::NoAxes);
        }
        for (i, a) in axes.iter().enumerate() {
            if axes[..i].iter().any(|b| b.path == a.path) {
                return Err(GridError::DuplicateAxis {
                    path: a.path.clone(),
                });
            }
        }
        let shape: Vec<usize> = axes.iter().map(|a| a.values.len()).collect();
        let cells = shape
            .iter()
            .try_fold(1u64, |n, &len| n.checked_mul(len as u64));
        if cells.is_none_or(|c| c > MAX_GRID_CELLS) {
            return Err(GridError::TooManyCells { cells, shape });
        }
        Ok(Grid { axes })
    }

    /// Parses each spec ([`Axis::parse`]) into a grid.
    pub fn parse<S: AsRef<str>>(specs: &[S]) -> Result<Grid, GridError> {
        Grid::new(
            specs
                .iter()
                .map(|s| Axis::parse(s.as_ref()))
                .collect::<Result<_, _>>()?,
        )
    }

    /// The axes.
    pub fn axes(&self) -> &[Axis] {
        &self.axes
    }

    /// The number of values on each axis.
    pub fn shape(&self) -> Vec<usize> {
        self.axes.iter().map(|a| a.values.len()).collect()
    }

    /// Every cell, row-major (the last axis fastest).
    pub fn cells(&self) -> Vec<Cell> {
        let shape = self.shape();
        let total: usize = shape.iter().product();
        (0..total)
            .map(|flat| {
                let mut rest = flat;
                let mut index = vec![0; shape.len()];
                for (d, &len) in shape.iter().enumerate().rev() {
                    index[d] = rest % len;
                    rest /= len;
                }
                let values: Vec<Value> = index
                    .iter()
                    .zip(&self.axes)
                    .map(|(&i, a)| a.values[i].clone())
                    .collect();
                let overrides = self
                    .axes
                    .iter()
                    .zip(&values)
                    .map(|(a, v)| format!("{}={v}", a.path))
                    .collect();
                let label = self
                    .axes
                    .iter()
                    .zip(&values)
                    .map(|(a, v)| format!("{}={}", a.path, show_value(v)))
                    .collect::<Vec<_>>()
                    .join(", ");
                Cell {
                    index,
                    values,
                    overrides,
                    label,
                }
            })
            .collect()
    }

    /// Every cell's scenario, built by `load` from the cell's overrides (the front end's
    /// loader: its file and its own overrides first, then the cell's). Every cell is
    /// validated before any runs, so a bad value fails at once, naming its cell.
    pub fn plan(
        &self,
        load: impl Fn(&[String]) -> Result<Scenario, ScenarioError>,
    ) -> Result<GridPlan, GridError> {
        let cells = self
            .cells()
            .into_iter()
            // `load` may build scenarios in code: each is checked as the loader checks a file.
            .map(
                |cell| match load(&cell.overrides).and_then(|s| s.check().map(|()| s)) {
                    Ok(scenario) => Ok((cell, scenario)),
                    Err(source) => Err(GridError::Cell {
                        cell: cell.label,
                        source,
                    }),
                },
            )
            .collect::<Result<_, _>>()?;
        Ok(GridPlan {
            axes: self.axes.clone(),
            cells,
        })
    }
}

/// A grid whose cells are validated scenarios, ready to sweep.
#[derive(Clone, Debug)]
pub struct GridPlan {
    axes: Vec<Axis>,
    cells: Vec<(Cell, Scenario)>,
}

impl GridPlan {
    /// The axes.
    pub fn axes(&self) -> &[Axis] {
        &self.axes
    }

    /// The cells and their scenarios, row-major.
    pub fn cells(&self) -> &[(Cell, Scenario)] {
        &self.cells
    }

    /// Runs of all cells together with `options` (for a progress bar).
    pub fn total_runs(&self, options: SweepOptions) -> u64 {
        self.cells
            .iter()
            .map(|(_, s)| options.runs.unwrap_or(s.sweep.runs))
            .sum()
    }

    /// Sweeps every cell in turn (each on all `options.threads`), with the same seed and
    /// runs: [`Experiment::sweep`] of the cell's scenario. `progress` is called once per
    /// finished run of any cell; `cancel` stops the grid.
    pub fn sweep(
        &self,
        options: SweepOptions,
        progress: &(dyn Fn() + Sync),
        cancel: &AtomicBool,
    ) -> Result<GridSummary, SweepError> {
        self.sweep_each(|experiment| experiment.sweep(options, progress, cancel))
    }

    /// Every cell in turn, swept by `sweep` (say [`Experiment::sweep_law`] under a law of
    /// the caller's) from its experiment; the first error stops the grid.
    pub fn sweep_each<E>(
        &self,
        mut sweep: impl FnMut(&Experiment) -> Result<Summary, E>,
    ) -> Result<GridSummary, E> {
        let start = Instant::now();
        let cells = self
            .cells
            .iter()
            .map(|(cell, scenario)| {
                let experiment = Experiment::of_checked(scenario.clone(), mms_core::Isa::chosen());
                Ok(CellSummary {
                    cell: cell.clone(),
                    summary: sweep(&experiment)?,
                })
            })
            .collect::<Result<Vec<_>, E>>()?;
        Ok(GridSummary {
            axes: self.axes.clone(),
            cells,
            wall_seconds: start.elapsed().as_secs_f64(),
        })
    }
}

/// One cell's sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct CellSummary {
    /// The cell.
    pub cell: Cell,
    /// Its sweep, exactly the plain sweep's with the same overrides.
    pub summary: Summary,
}

/// Every cell's sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct GridSummary {
    /// The axes.
    pub axes: Vec<Axis>,
    /// Per cell, row-major.
    pub cells: Vec<CellSummary>,
    /// Wall time of the whole grid (s).
    pub wall_seconds: f64,
}

impl GridSummary {
    /// The grid as stable JSON (the CLI's `--out`): `axes` (path, values), `shape`, `runs`
    /// and `seed` (of the first cell; every cell has its own in its summary), and per
    /// cell (row-major) its `index`, `values` (path → value), `set` (its overrides) and
    /// `summary`, the plain sweep's JSON with notes worded by `set`; `timing` of the whole
    /// grid. Everything but the `timing` objects is identical between identical grids.
    /// [`GridSummary::write_json`] writes the same text without holding it.
    pub fn to_json(&self, set: SetSyntax<'_>) -> Value {
        serde_json::to_value(GridJson { grid: self, set }).unwrap_or(Value::Null)
    }

    /// [`GridSummary::to_json`], pretty-printed to `writer` one cell at a time: only one
    /// cell's JSON is in memory at once (a grid's JSON is some 100 kB per cell as a
    /// `Value`, its typed summary a few kB).
    pub fn write_json(
        &self,
        set: SetSyntax<'_>,
        writer: impl std::io::Write,
    ) -> Result<(), serde_json::Error> {
        serde_json::to_writer_pretty(writer, &GridJson { grid: self, set })
    }

    /// Runs of all cells per second of the grid's wall time.
    pub fn runs_per_second(&self) -> f64 {
        let runs: u64 = self.cells.iter().map(|c| c.summary.runs).sum();
        runs as f64 / self.wall_seconds.max(1e-12)
    }

    /// Worker threads of the cells' sweeps (each cell runs on all of them).
    pub fn threads(&self) -> usize {
        self.cells.first().map_or(1, |c| c.summary.timing.threads)
    }

    /// What the front ends show, read straight from the typed summaries.
    pub fn view(&self) -> GridView {
        GridView {
            axes: self.axes.clone(),
            cells: self
                .cells
                .iter()
                .map(|c| CellView {
                    index: c.cell.index.clone(),
                    set: c.cell.overrides.clone(),
                    summary: CellSummaryView {
                        runs: c.summary.runs,
                        intervals: c.summary.intervals.clone(),
                        diverged: c.summary.diverged.clone(),
                    },
                })
                .collect(),
        }
    }
}

/// The serialisation of [`GridSummary::to_json`]: its keys in sorted order, as a
/// `serde_json::Value` map holds them, so the streamed file and the value agree byte for
/// byte; each cell becomes a `Value` only while it is written.
struct GridJson<'a, 'b> {
    grid: &'a GridSummary,
    set: SetSyntax<'b>,
}

impl Serialize for GridJson<'_, '_> {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let grid = self.grid;
        let first = grid.cells.first().map(|c| &c.summary);
        let shape: Vec<usize> = grid.axes.iter().map(|a| a.values.len()).collect();
        let mut map = serializer.serialize_map(Some(7))?;
        map.serialize_entry("axes", &grid.axes)?;
        map.serialize_entry(
            "cells",
            &CellsJson {
                grid,
                set: self.set,
            },
        )?;
        map.serialize_entry("runs", &first.map(|s| s.runs))?;
        map.serialize_entry("scenario", &first.map(|s| &s.scenario))?;
        map.serialize_entry("seed", &first.map(|s| s.seed))?;
        map.serialize_entry("shape", &shape)?;
        map.serialize_entry(
            "timing",
            &serde_json::json!({
                "wall_seconds": grid.wall_seconds,
                "runs_per_second": grid.runs_per_second(),
                "threads": grid.threads(),
            }),
        )?;
        map.end()
    }
}

/// The `cells` array of [`GridJson`].
struct CellsJson<'a, 'b> {
    grid: &'a GridSummary,
    set: SetSyntax<'b>,
}

impl Serialize for CellsJson<'_, '_> {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let axes = &self.grid.axes;
        serializer.collect_seq(self.grid.cells.iter().map(|c| {
            let values: serde_json::Map<String, Value> = axes
                .iter()
                .zip(&c.cell.values)
                .map(|(a, v)| (a.path.clone(), v.clone()))
                .collect();
            serde_json::json!({
                "index": c.cell.index,
                "values": values,
                "set": c.cell.overrides,
                "summary": c.summary.to_json(self.set),
            })
        }))
    }
}

/// The part of a cell's summary a grid view reads.
#[derive(Clone, Debug, PartialEq, Deserialize)]
pub struct CellSummaryView {
    /// Runs.
    pub runs: u64,
    /// Per dwell interval.
    pub intervals: Vec<IntervalSummary>,
    /// Runs that diverged.
    pub diverged: Vec<DivergedRun>,
}

/// One cell of a grid's JSON.
#[derive(Clone, Debug, PartialEq, Deserialize)]
pub struct CellView {
    /// Index on each axis.
    pub index: Vec<usize>,
    /// Its overrides.
    pub set: Vec<String>,
    /// Its sweep's statistics.
    pub summary: CellSummaryView,
}

/// A grid's JSON ([`GridSummary::to_json`]) read back: what the front ends show.
#[derive(Clone, Debug, PartialEq, Deserialize)]
pub struct GridView {
    /// The axes.
    pub axes: Vec<Axis>,
    /// The cells, row-major.
    pub cells: Vec<CellView>,
}

/// One row of a grid's table: a cell, a dwell interval, a metric and its statistics.
#[derive(Clone, Debug, PartialEq)]
pub struct GridRow<'a> {
    /// The cell's values, one per axis.
    pub values: Vec<&'a Value>,
    /// The dwell interval's index.
    pub interval: usize,
    /// Its start.
    pub start: f64,
    /// Its end.
    pub end: f64,
    /// Runs of the cell.
    pub runs: u64,
    /// The metric.
    pub metric: Metric,
    /// The values of [`StatKind::ALL`].
    pub stats: [Option<f64>; 12],
}

impl GridView {
    /// Reads a grid's JSON.
    pub fn from_json(json: &Value) -> Result<GridView, GridError> {
        GridView::deserialize(json).map_err(|e| GridError::Json(e.to_string()))
    }

    /// The number of values on each axis.
    pub fn shape(&self) -> Vec<usize> {
        self.axes.iter().map(|a| a.values.len()).collect()
    }

    /// The dwell intervals of the first cell (every cell of a grid over gains and steps
    /// has the same; a grid over switching times may not).
    pub fn intervals(&self) -> usize {
        self.cells.first().map_or(0, |c| c.summary.intervals.len())
    }

    /// `stat` in dwell interval `interval` of every cell, row-major (`None`: no run
    /// settled, no bound, or every run diverged). A cell without that interval is an error.
    pub fn statistic(
        &self,
        stat: Statistic,
        interval: usize,
    ) -> Result<Vec<Option<f64>>, GridError> {
        self.cells
            .iter()
            .map(|c| {
                let iv = c
                    .summary
                    .intervals
                    .get(interval)
                    .ok_or(GridError::Interval {
                        interval,
                        intervals: c.summary.intervals.len(),
                    })?;
                Ok(stat.of(iv))
            })
            .collect()
    }

    /// One row per cell × dwell interval × metric (cells row-major).
    pub fn rows(&self) -> Vec<GridRow<'_>> {
        let mut rows = Vec::new();
        for c in &self.cells {
            let values: Vec<&Value> = c
                .index
                .iter()
                .zip(&self.axes)
                .filter_map(|(&i, a)| a.values.get(i))
                .collect();
            for (s, iv) in c.summary.intervals.iter().enumerate() {
                for m in Metric::ALL {
                    let ms = iv.metrics.get(m);
                    rows.push(GridRow {
                        values: values.clone(),
                        interval: s,
                        start: iv.start,
                        end: iv.end,
                        runs: c.summary.runs,
                        metric: m,
                        stats: StatKind::ALL.map(|k| k.of(ms)),
                    });
                }
            }
        }
        rows
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn values(spec: &str) -> Vec<Value> {
        Axis::parse(spec).unwrap().values
    }

    #[test]
    fn lists_and_ranges() {
        assert_eq!(
            values("controller.beta=2,4,8"),
            [Value::from(2), Value::from(4), Value::from(8)]
        );
        assert_eq!(
            values("simulation.discretization= explicit , implicit-local"),
            [Value::from("explicit"), Value::from("implicit-local")]
        );
        assert_eq!(
            values("controller.beta=2:8:4"),
            [2, 4, 6, 8].map(Value::from)
        );
        assert_eq!(values("simulation.dt=0.01:0.01:1"), [Value::from(0.01)]);
        assert_eq!(values("x.y=0.5:0.1:1"), [Value::from(0.5)]);
        let dt = values("simulation.dt=0.001:0.004:4");
        assert_eq!(dt.first(), Some(&Value::from(0.001)));
        assert_eq!(dt.last(), Some(&Value::from(0.004)));
        assert_eq!(dt.len(), 4);
        // Descending ranges are fine.
        assert_eq!(values("a.b=3:1:3"), [3, 2, 1].map(Value::from));
    }

    #[test]
    fn bad_specs_name_the_spec() {
        for (spec, want) in [
            (
                "controller.beta",
                "grid controller.beta: expected path=v1,v2,...",
            ),
            (
                "controller.beta=",
                "grid controller.beta=: empty value list",
            ),
            (
                "controller.beta=2,,8",
                "grid controller.beta=2,,8: value 2 is empty",
            ),
            ("=2,4", "grid =2,4: empty path"),
            (
                "controller.beta=1:x:3",
                "grid controller.beta=1:x:3: stop \"x\" is not a finite number",
            ),
            (
                "controller.beta=1:3",
                "grid controller.beta=1:3: expected start:stop:count",
            ),
            (
                "controller.beta=1:3:0",
                "grid controller.beta=1:3:0: count \"0\" is not an integer >= 1",
            ),
            (
                "controller.beta=1:3:2.5",
                "count \"2.5\" is not an integer >= 1",
            ),
            ("controller.beta=1:3:4:5", "got 4 parts"),
            (
                "controller.beta=nan:3:2",
                "start \"nan\" is not a finite number",
            ),
        ] {
            let e = Axis::parse(spec).unwrap_err().to_string();
            assert!(e.contains(want), "{spec}: {e}");
        }
        let e = Grid::parse(&["a.b=1,2", "a.b=3"]).unwrap_err().to_string();
        assert_eq!(e, "grid a.b: the path is on two axes");
        assert!(Grid::parse::<&str>(&[]).is_err());
        // Issue 23, item 3: one field under two spellings is one path (it was a 1 × 1 grid
        // in which the last value won).
        let e = Grid::parse(&["formations.0.until=10", "formations[0].until=12"])
            .unwrap_err()
            .to_string();
        assert_eq!(e, "grid formations[0].until: the path is on two axes");
        let e = Axis::parse("a[x]=1").unwrap_err().to_string();
        assert!(e.contains("grid a[x]=1: not a path"), "{e}");
        // Issue 23, item 10: values are read as --set reads them.
        let e = Axis::parse("simulation.dt=0.01,1e400")
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with(
                "grid simulation.dt=0.01,1e400: value 2: the value 1e400 is a number out of range"
            ),
            "{e}"
        );
    }

    #[test]
    fn cells_are_row_major() {
        let grid = Grid::parse(&["a.b=1,2", "c.d=x,y,z"]).unwrap();
        assert_eq!(grid.shape(), [2, 3]);
        let cells = grid.cells();
        assert_eq!(cells.len(), 6);
        assert_eq!(cells[1].index, [0, 1]);
        assert_eq!(cells[1].overrides, ["a.b=1", "c.d=\"y\""]);
        assert_eq!(cells[5].label, "a.b=2, c.d=z");
    }
}
