//! Human-readable text: the sweep's table, the single run's summary. Presentation only.

use mms_core::Metric;
use mms_experiment::{GridSummary, GridView, Summary, show_value};
use std::fmt::Write;

/// Diverged runs listed one by one up to this many; the rest are counted (all are in
/// `--out` / `--csv`).
const MAX_DIVERGED_LISTED: usize = 20;

/// Decimal places for times on a grid of step `dt` (0.01 → 2).
pub fn time_decimals(dt: f64) -> usize {
    if dt > 0.0 && dt.is_finite() {
        (-dt.log10() - 1e-9).ceil().clamp(0.0, 9.0) as usize
    } else {
        3
    }
}

/// A time (s) with `decimals` places, or `-` when absent.
pub fn time(x: Option<f64>, decimals: usize) -> String {
    x.map_or_else(|| "-".to_owned(), |x| format!("{x:.decimals$}"))
}

/// A median or p95 of settle times over every run, `unsettled` where it falls on a run
/// that did not settle.
pub fn quantile(x: Option<f64>, decimals: usize) -> String {
    x.map_or_else(|| "unsettled".to_owned(), |x| format!("{x:.decimals$}"))
}

/// An error value (ultimate bound) in three significant digits (`1.23e-4`), or `-` when
/// absent.
pub fn error(x: Option<f64>) -> String {
    x.map_or_else(|| "-".to_owned(), |x| format!("{x:.2e}"))
}

/// An interval bound without trailing zeros (15, 0.5).
pub fn instant(x: f64) -> String {
    format!("{x}")
}

/// A percentage with two decimals, or `-` when absent.
pub fn percent(x: Option<f64>) -> String {
    x.map_or_else(|| "-".to_owned(), |x| format!("{:.2} %", 100.0 * x))
}

/// One dwell interval's effort across the runs: the team's peak |τ| and RMS ‖τ‖.
fn effort_line(e: &mms_experiment::EffortSummary) -> String {
    format!(
        "effort (N·m, largest agent's): peak |τ| median {}, p95 {}, max {}; RMS ‖τ‖ median {}, p95 {}, max {}",
        error(e.peak.median),
        error(e.peak.p95),
        error(e.peak.max),
        error(e.rms.median),
        error(e.rms.p95),
        error(e.rms.max)
    )
}

/// One dwell interval's time outside the joints' position limits across the runs.
fn limits_line(l: &mms_experiment::LimitSummary) -> String {
    format!(
        "joint limits: {}/{} runs outside at some instant; instants outside: median {}, max {} \
         (not enforced)",
        l.runs_outside,
        l.runs,
        percent(l.fraction.median),
        percent(l.fraction.max)
    )
}

/// The sweep's report: per dwell interval a table of the five metrics (settle times, then
/// the ultimate bound's median and p95 across the runs), the estimator bound, diverged
/// runs, notes, throughput.
pub fn sweep_report(summary: &Summary, name: &str, dt: f64, ci: bool) -> String {
    let d = time_decimals(dt);
    let runs = summary.runs;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "sweep of {name}: {runs} runs, seed {}; settle times in s after the start of each dwell interval",
        summary.seed
    );
    let _ = writeln!(
        out,
        "median and p95 over every run, one that did not settle counting as never (unsettled: \
         half the runs, or more than 5 %,\n  did not settle); min and max over the runs that \
         settled (their own median and p95 in --out)"
    );
    if let Some(ub) = summary
        .intervals
        .first()
        .map(|iv| iv.metrics.formation.ultimate)
    {
        let _ = writeln!(
            out,
            "ultimate bound (UB med, UB p95): the max of each error over the last {} s of each \
             interval,\n  median and p95 over the runs (every run's max and RMS in --out and --csv)",
            instant(ub.window)
        );
    }
    for (s, iv) in summary.intervals.iter().enumerate() {
        let _ = writeln!(
            out,
            "\ndwell interval {s}: [{}, {}) s",
            instant(iv.start),
            instant(iv.end)
        );
        let _ = writeln!(
            out,
            "  {:<10} {:>9} {:>13} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9}",
            "metric", "tol", "settled", "min", "median", "p95", "max", "UB med", "UB p95"
        );
        for m in Metric::ALL {
            let ms = iv.metrics.get(m);
            let settled = format!("{}/{}", ms.settled, runs);
            let _ = writeln!(
                out,
                "  {:<10} {:>9} {:>13} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9}",
                m.name(),
                format!("{}", ms.tol),
                settled,
                time(ms.min, d),
                quantile(ms.median, d),
                quantile(ms.p95, d),
                time(ms.max, d),
                error(ms.ultimate.max.median),
                error(ms.ultimate.max.p95),
            );
        }
        if ci {
            let _ = writeln!(
                out,
                "  95 % confidence intervals (bootstrap, {} resamples of the runs):",
                mms_experiment::bootstrap::RESAMPLES
            );
            let range = |[low, high]: [Option<f64>; 2]| {
                format!("[{}, {}]", quantile(low, d), quantile(high, d))
            };
            for m in Metric::ALL {
                let ms = iv.metrics.get(m);
                let _ = writeln!(
                    out,
                    "  {:<10} median {:<24} p95 {}",
                    m.name(),
                    range(ms.median_ci),
                    range(ms.p95_ci)
                );
            }
        }
        let _ = writeln!(out, "  {}", effort_line(&iv.effort));
        if let Some(l) = &iv.outside_limits {
            let _ = writeln!(out, "  {}", limits_line(l));
        }
    }

    let b = &summary.estimator_bound;
    let _ = writeln!(
        out,
        "\nestimator bound T_f (docs/model.md#estimator-bound, per run from its own initial estimates):"
    );
    if let Some(j) = &summary.master_jerk {
        let verdict = if j.holds() {
            "below β: A2 holds, and T_f uses it".to_owned()
        } else {
            let until = match j.last_at_least_beta {
                Some(t) if t > j.at => format!(", ≥ β until t = {} s", mms_scenario::num(t)),
                _ => String::new(),
            };
            format!("WARNING: it reaches β{until}, so A2 fails and T_f is not available")
        };
        let _ = writeln!(
            out,
            "  master arm: max ‖Δa0‖/h = {} (at t = {} s) against β = {}: {verdict}",
            mms_scenario::num(j.max),
            mms_scenario::num(j.at),
            mms_scenario::num(j.beta),
        );
    }
    if b.runs_with_bound == 0 {
        let why = match &summary.master_jerk {
            Some(j) if !j.holds() => "the master's measured jerk reaches β (A2)",
            _ => "A1 or A2 fails in the first graph",
        };
        let _ = writeln!(out, "  no run has a bound ({why})");
    } else {
        let ratio = b
            .max_ratio
            .map_or_else(|| "-".to_owned(), |r| format!("{r:.3}"));
        let _ = writeln!(
            out,
            "  {}/{} runs: estimator settled before their own T_f; worst settle time / T_f = {ratio}",
            b.within, b.runs_with_bound
        );
        let unsettled = summary
            .per_run
            .iter()
            .filter(|r| r.settle.estimator.first().is_some_and(Option::is_none))
            .count();
        if unsettled > 0 {
            let _ = writeln!(
                out,
                "  ({unsettled} runs: estimator not settled in the first dwell interval, so not within)"
            );
        }
    }

    let mut clipped: Vec<f64> = summary
        .per_run
        .iter()
        .filter_map(|r| r.clip_fraction)
        .collect();
    if let Some(stats) = mms_experiment::settle_stats(&mut clipped) {
        let _ = writeln!(
            out,
            "\ntorque limit: clipped in {} of agent-periods (median over runs; max {})",
            percent(Some(stats.median)),
            percent(Some(stats.max))
        );
    }

    if summary.diverged.is_empty() {
        let _ = writeln!(out, "\ndiverged: none");
    } else {
        let _ = writeln!(
            out,
            "\ndiverged: {} of {runs} runs (non-finite state)",
            summary.diverged.len()
        );
        for dr in summary.diverged.iter().take(MAX_DIVERGED_LISTED) {
            let _ = writeln!(
                out,
                "  run {} at t = {} s, agent {}",
                dr.run,
                time(Some(dr.time), d),
                dr.agent
            );
        }
        let rest = summary.diverged.len().saturating_sub(MAX_DIVERGED_LISTED);
        if rest > 0 {
            let _ = writeln!(out, "  … and {rest} more (all listed in --out and --csv)");
        }
    }

    if !summary.notes.is_empty() {
        let _ = writeln!(out, "\nnotes:");
        for n in &notes(summary) {
            let _ = writeln!(out, "  - {n}");
        }
    }

    let t = &summary.timing;
    let packs = if t.lanes == 1 {
        format!("one run at a time, {}", t.isa)
    } else {
        format!("{} lanes, {}", t.lanes, t.isa)
    };
    let _ = writeln!(
        out,
        "\ntiming: {:.3} s wall on {} ({packs}), {:.1} runs/s, {:.1} ns per agent-step (wall; {:.1} ns of one thread)",
        t.wall_seconds,
        threads(t.threads),
        t.runs_per_second,
        t.ns_per_agent_step,
        t.ns_per_agent_step * t.threads as f64
    );
    out
}

/// The grid's report: one line per cell (row-major) with its value on each axis, then per
/// metric the settled runs and the median settle time in dwell interval `interval`, the
/// ultimate bound's median of formation and tracking there, and the diverged runs.
pub fn grid_report(
    grid: &GridSummary,
    view: &GridView,
    name: &str,
    dt: f64,
    interval: usize,
) -> String {
    let d = time_decimals(dt);
    let mut out = String::new();
    let shape: Vec<String> = view.shape().iter().map(ToString::to_string).collect();
    let first = view.cells.first().map(|c| &c.summary);
    let _ = writeln!(
        out,
        "grid of {name}: {} cells ({}), {} runs each, seed {}; the same initial states in every cell",
        view.cells.len(),
        shape.join(" × "),
        first.map_or(0, |s| s.runs),
        grid.cells.first().map_or(0, |c| c.summary.seed),
    );
    if let Some(iv) = first.and_then(|s| s.intervals.get(interval)) {
        let _ = writeln!(
            out,
            "dwell interval {interval}: [{}, {}) s; per metric: settled runs and median settle time (s),\n  UB: the ultimate bound's median (--out and --csv have every statistic)",
            instant(iv.start),
            instant(iv.end)
        );
    }
    let labels: Vec<Vec<String>> = view
        .cells
        .iter()
        .map(|c| {
            c.index
                .iter()
                .zip(&view.axes)
                .map(|(&i, a)| a.values.get(i).map(show_value).unwrap_or_default())
                .collect()
        })
        .collect();
    let widths: Vec<usize> = view
        .axes
        .iter()
        .enumerate()
        .map(|(k, a)| {
            labels
                .iter()
                .map(|l| l[k].chars().count())
                .chain([a.path.chars().count()])
                .max()
                .unwrap_or(0)
        })
        .collect();
    let mut head = String::from(" ");
    for (a, w) in view.axes.iter().zip(&widths) {
        let _ = write!(head, " {:<w$}", a.path);
    }
    for m in Metric::ALL {
        let _ = write!(head, " {:>15}", m.name());
    }
    let _ = writeln!(
        head,
        " {:>10} {:>10} {:>8}",
        "UB form.", "UB track.", "diverged"
    );
    out.push_str(&head);
    for (c, label) in view.cells.iter().zip(&labels) {
        let mut line = String::from(" ");
        for (l, w) in label.iter().zip(&widths) {
            let _ = write!(line, " {l:<w$}");
        }
        let Some(iv) = c.summary.intervals.get(interval) else {
            let _ = writeln!(line, " (no dwell interval {interval})");
            out.push_str(&line);
            continue;
        };
        for m in Metric::ALL {
            let ms = iv.metrics.get(m);
            let _ = write!(
                line,
                " {:>15}",
                format!("{} {}", ms.settled, quantile(ms.median, d))
            );
        }
        let _ = writeln!(
            line,
            " {:>10} {:>10} {:>8}",
            error(iv.metrics.formation.ultimate.max.median),
            error(iv.metrics.tracking.ultimate.max.median),
            format!("{}/{}", c.summary.diverged.len(), c.summary.runs),
        );
        out.push_str(&line);
    }
    let notes = grid
        .cells
        .iter()
        .filter(|c| !c.summary.notes.is_empty())
        .count();
    if notes > 0 {
        let _ = writeln!(
            out,
            "\nnotes: {notes} of {} cells have notes (unsettled metrics, diverged runs): see each cell's summary in --out",
            view.cells.len()
        );
    }
    let _ = writeln!(
        out,
        "\ntiming: {:.3} s wall on {}, {:.1} runs/s",
        grid.wall_seconds,
        threads(grid.threads()),
        grid.runs_per_second(),
    );
    out
}

/// How the CLI says "set this scenario value".
pub fn set_flag(key: &str, value: &str) -> String {
    format!("--set {key}={value}")
}

/// The summary's notes in the CLI's words (remedies as `--set` flags).
pub fn notes(summary: &Summary) -> Vec<String> {
    summary
        .notes
        .iter()
        .map(|n| n.describe(&set_flag))
        .collect()
}

/// `1 thread`, `2 threads`.
fn threads(n: usize) -> String {
    if n == 1 {
        "1 thread".to_owned()
    } else {
        format!("{n} threads")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decimals_follow_the_step() {
        assert_eq!(time_decimals(0.01), 2);
        assert_eq!(time_decimals(0.001), 3);
        assert_eq!(time_decimals(0.005), 3);
        assert_eq!(time_decimals(1.0), 0);
        assert_eq!(time(Some(9.4251), 2), "9.43");
        assert_eq!(time(None, 2), "-");
        assert_eq!(instant(15.0), "15");
        assert_eq!(error(Some(1.234_56e-4)), "1.23e-4");
        assert_eq!(error(Some(0.0)), "0.00e0");
        assert_eq!(error(None), "-");
    }
}
