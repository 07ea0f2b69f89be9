//! `mms-cli sweep`: the Monte-Carlo sweep of the experiment layer, with a progress bar, the
//! table on stdout and the summary as JSON / CSV.

use crate::cli::SweepArgs;
use crate::exit_codes::ExitCode;
use crate::load;
use crate::output::{cell, check_output_file, write_atomic, write_json};
use crate::table;
use anyhow::Result;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use mms_core::Metric;
use mms_experiment::Summary;
use mms_experiment::{Experiment, SweepError, SweepOptions};
use std::io::{IsTerminal, Write};
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};

/// Runs the subcommand.
pub fn run(args: &SweepArgs) -> Result<ExitCode> {
    if !args.grid.is_empty() {
        return crate::grid_cmd::run(args);
    }
    let scenario = load::scenario(&args.scenario)?;
    if let Some(out) = &args.out {
        check_output_file("--out", out)?;
    }
    if let Some(csv) = &args.csv {
        check_output_file("--csv", csv)?;
    }
    load::warn(&scenario);
    let experiment = Experiment::new(scenario)?;
    let scenario = experiment.scenario();

    let options = SweepOptions {
        runs: args.runs.map(|r| r.get()),
        seed: args.seed,
        threads: args.threads,
        lanes: args.lanes,
    };
    let runs = options.runs.unwrap_or(scenario.sweep.runs);
    let bar = progress_bar(runs, args.quiet);
    let tick = || bar.inc(1);
    let summary = match experiment.sweep(options, &tick, cancel_on_ctrl_c()) {
        Err(SweepError::Cancelled) => return Ok(interrupted(&bar)),
        other => other?,
    };
    bar.finish_and_clear();

    // Files first, so that a failure to write them is not hidden behind a long table.
    if let Some(out) = &args.out {
        write_json(out, &summary.to_json(&table::set_flag))?;
    }
    if let Some(csv) = &args.csv {
        write_csv(csv, &summary)?;
    }
    if !args.quiet {
        let dt = scenario.simulation.dt;
        let text = table::sweep_report(&summary, &scenario.name, dt, args.ci);
        let mut stdout = std::io::stdout().lock();
        stdout.write_all(text.as_bytes())?;
        stdout.flush()?;
    }
    Ok(ExitCode::Success)
}

/// The flag Ctrl-C sets: it stops the runs in flight within 1024 periods, and nothing is
/// written then.
pub fn cancel_on_ctrl_c() -> &'static AtomicBool {
    static CANCEL: AtomicBool = AtomicBool::new(false);
    // A handler can only be installed once per process; failing to is not worth failing for.
    let _ = ctrlc::set_handler(|| CANCEL.store(true, Ordering::Relaxed));
    &CANCEL
}

/// What a cancelled sweep ends with.
pub fn interrupted(bar: &ProgressBar) -> ExitCode {
    bar.finish_and_clear();
    eprintln!("mms-cli: interrupted; nothing written");
    ExitCode::Interrupted
}

/// A bar on stderr if it is a terminal (and not `--quiet`), hidden otherwise.
pub fn progress_bar(runs: u64, quiet: bool) -> ProgressBar {
    if quiet || !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::with_draw_target(Some(runs), ProgressDrawTarget::stderr());
    let style = ProgressStyle::with_template(
        "{spinner} [{elapsed_precise}] {wide_bar} {pos}/{len} runs (eta {eta})",
    )
    .unwrap_or_else(|_| ProgressStyle::default_bar());
    bar.set_style(style);
    bar
}

/// One row per run and dwell interval: the settle time of each metric (empty: not settled),
/// the run's T_f, then the ultimate bound of each metric, max (`ub_max_<metric>`) and RMS
/// (`ub_rms_<metric>`) over the interval's last `settle.window` seconds (empty: none, a
/// diverged run), the team's effort (`effort_peak`: the largest |τ_i,j|, `effort_rms`: the
/// largest RMS ‖τ_i‖ over the interval's periods; empty for a diverged run); with position
/// limits the fraction of the interval's instants with a joint
/// outside them (`outside_limits`), with a torque limit the run's `clip_fraction`.
fn write_csv(path: &Path, summary: &Summary) -> Result<()> {
    write_atomic(path, |w| {
        let names: Vec<&str> = Metric::ALL.iter().map(|m| m.name()).collect();
        let ub = |q: &str| -> Vec<String> { names.iter().map(|n| format!("ub_{q}_{n}")).collect() };
        // With position limits, each interval's fraction of instants outside them; with a
        // torque limit, each run's clip fraction closes the row.
        let limits = summary.per_run.iter().any(|r| r.outside_limits.is_some());
        let clipping = summary.per_run.iter().any(|r| r.clip_fraction.is_some());
        writeln!(
            w,
            "run,interval,start,end,{},bound,{},{},effort_peak,effort_rms{}{}",
            names.join(","),
            ub("max").join(","),
            ub("rms").join(","),
            if limits { ",outside_limits" } else { "" },
            if clipping { ",clip_fraction" } else { "" }
        )?;
        for row in &summary.per_run {
            for (s, iv) in summary.intervals.iter().enumerate() {
                let cells = |per: &mms_experiment::PerMetric<Vec<Option<f64>>>| -> String {
                    Metric::ALL
                        .iter()
                        .map(|&m| cell(per.get(m).get(s).copied().flatten()))
                        .collect::<Vec<_>>()
                        .join(",")
                };
                let outside = match &row.outside_limits {
                    Some(f) => format!(",{}", cell(f.get(s).copied().flatten())),
                    None if limits => ",".to_owned(),
                    None => String::new(),
                };
                let clip = if clipping {
                    format!(",{}", cell(row.clip_fraction))
                } else {
                    String::new()
                };
                writeln!(
                    w,
                    "{},{},{},{},{},{},{},{},{},{}{outside}{clip}",
                    row.run,
                    s,
                    iv.start,
                    iv.end,
                    cells(&row.settle),
                    cell(row.bound),
                    cells(&row.ultimate.max),
                    cells(&row.ultimate.rms),
                    cell(row.effort.peak.get(s).copied().flatten()),
                    cell(row.effort.rms.get(s).copied().flatten()),
                )?;
            }
        }
        Ok(())
    })
}
