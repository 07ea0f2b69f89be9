//! `mms-cli sweep --grid`: the experiment layer's grid study (every cell a full sweep over
//! the same seeds), with one table line per cell on stdout, the grid as JSON / CSV and a heat
//! map of one statistic.

use crate::cli::SweepArgs;
use crate::exit_codes::{BadInput, ExitCode};
use crate::heatmap::{self, Heatmap};
use crate::load;
use crate::output::{cell, check_output_file, write_atomic};
use crate::sweep_cmd::{cancel_on_ctrl_c, interrupted, progress_bar};
use crate::table;
use anyhow::Result;
use mms_experiment::{
    Grid, GridError, GridView, StatKind, Statistic, SweepError, SweepOptions, show_value,
};
use mms_scenario::Scenario;
use std::io::Write;
use std::path::Path;

fn bad(e: GridError) -> anyhow::Error {
    BadInput(e.to_string()).into()
}

/// Runs `sweep` with `--grid`.
pub fn run(args: &SweepArgs) -> Result<ExitCode> {
    // The file and --set alone first: their errors need no cell to name.
    let base = load::scenario(&args.scenario)?;
    let grid = Grid::parse(&args.grid).map_err(bad)?;
    let file = &args.scenario.scenario;
    let plan = grid
        .plan(|cell| {
            let overrides = [args.scenario.overrides.as_slice(), cell].concat();
            Scenario::from_path_with_overrides(file, &overrides)
        })
        .map_err(bad)?;
    let interval = args.heatmap_interval;
    let intervals = base.dwell_intervals().len();
    if plan
        .cells()
        .iter()
        .any(|(_, s)| s.dwell_intervals().len() <= interval)
    {
        return Err(BadInput(format!(
            "--heatmap-interval {interval}: out of range, the scenario has {intervals} dwell intervals (0..{intervals})"
        ))
        .into());
    }
    let heatmap = match (&args.heatmap, &args.heatmap_out) {
        (Some(stat), Some(path)) => {
            let stat = Statistic::parse(stat).map_err(bad)?;
            check_output_file("--heatmap-out", path)?;
            let format = heatmap::Format::of(path)?;
            if grid.axes().len() > 2 {
                return Err(BadInput(format!(
                    "--heatmap: draws one or two axes, the grid has {}",
                    grid.axes().len()
                ))
                .into());
            }
            Some((stat, path, format))
        }
        _ => None,
    };
    if let Some(out) = &args.out {
        check_output_file("--out", out)?;
    }
    if let Some(csv) = &args.csv {
        check_output_file("--csv", csv)?;
    }
    for (cell, scenario) in plan.cells() {
        for w in scenario.warnings() {
            eprintln!("warning: grid cell {}: {w}", cell.label);
        }
    }

    let options = SweepOptions {
        runs: args.runs.map(|r| r.get()),
        seed: args.seed,
        threads: args.threads,
        lanes: args.lanes,
    };
    let bar = progress_bar(plan.total_runs(options), args.quiet);
    let tick = || bar.inc(1);
    let summary = match plan.sweep(options, &tick, cancel_on_ctrl_c()) {
        Err(SweepError::Cancelled) => return Ok(interrupted(&bar)),
        other => other?,
    };
    bar.finish_and_clear();

    let view = summary.view();
    // Files first, so that a failure to write them is not hidden behind a long table. The
    // JSON is streamed a cell at a time: as a whole it is some 100 kB per cell.
    if let Some(out) = &args.out {
        write_atomic(out, |w| {
            summary.write_json(&table::set_flag, &mut *w)?;
            w.write_all(b"\n")?;
            Ok(())
        })?;
    }
    if let Some(csv) = &args.csv {
        write_csv(csv, &view)?;
    }
    if let Some((stat, path, format)) = heatmap {
        let values = view.statistic(stat, interval)?;
        let iv = &view.cells[0].summary.intervals[interval];
        let title = format!(
            "{}: {stat}{} in dwell interval {interval} [{}, {}) s, {} runs per cell",
            base.name,
            if stat.is_time() { " (s)" } else { "" },
            table::instant(iv.start),
            table::instant(iv.end),
            view.cells[0].summary.runs,
        );
        let settled: Vec<(usize, u64)> = view
            .statistic(stat.basis(), interval)?
            .into_iter()
            .zip(&view.cells)
            .map(|(k, cell)| (k.unwrap_or(0.0) as usize, cell.summary.runs))
            .collect();
        let map = Heatmap {
            title: &title,
            axes: &view.axes,
            values: &values,
            settled: &settled,
            counts: stat.is_count(),
            basis: match stat {
                Statistic::Error { .. } => "settled",
                Statistic::Effort(_) => "runs",
            },
            label: &stat.to_string(),
        };
        heatmap::write(path, format, &map)?;
    }
    if !args.quiet {
        let text = table::grid_report(&summary, &view, &base.name, base.simulation.dt, interval);
        let mut stdout = std::io::stdout().lock();
        stdout.write_all(text.as_bytes())?;
        stdout.flush()?;
    }
    Ok(ExitCode::Success)
}

/// One row per cell, dwell interval and metric: the cell's value on each axis, then the
/// interval, the metric, the cell's runs and [`StatKind::ALL`] (empty: none).
fn write_csv(path: &Path, view: &GridView) -> Result<()> {
    write_atomic(path, |w| {
        let axes: Vec<&str> = view.axes.iter().map(|a| a.path.as_str()).collect();
        let stats: Vec<&str> = StatKind::ALL.iter().map(|k| k.name()).collect();
        writeln!(
            w,
            "{},interval,start,end,metric,runs,{}",
            axes.join(","),
            stats.join(",")
        )?;
        for row in view.rows() {
            let values: Vec<String> = row.values.iter().map(|v| show_value(v)).collect();
            let stats: Vec<String> = row.stats.iter().map(|&x| cell(x)).collect();
            writeln!(
                w,
                "{},{},{},{},{},{},{}",
                values.join(","),
                row.interval,
                row.start,
                row.end,
                row.metric.name(),
                row.runs,
                stats.join(",")
            )?;
        }
        Ok(())
    })
}
