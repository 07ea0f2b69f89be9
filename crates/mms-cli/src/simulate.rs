//! `mms-cli simulate`: one run (the same stepping as a sweep's run, `mms_sweep::simulate_run`),
//! its summary on stdout, the trajectory, the final state and the figures.

use crate::cli::SimulateArgs;
use crate::exit_codes::{BadInput, ExitCode};
use crate::load;
use crate::output::{check_output_dir, check_output_file, write_atomic, write_json};
use crate::plot;
use crate::table::{instant, time, time_decimals};
use anyhow::{Context, Result};
use mms_core::{Diverged, Metric};
use mms_scenario::{InitialState, Scenario, Sim};
use serde::Serialize;
use std::fmt::Write as _;
use std::io::Write;
use std::path::Path;
use std::time::Instant;

/// Most recorded instants kept for the figures (longer runs are thinned evenly).
const MAX_PLOT_POINTS: u64 = 20_000;

/// The state and errors at one recorded instant t_k, and the torque held from t_k on.
#[derive(Clone, Debug)]
pub struct Row {
    /// The period index k.
    pub k: u64,
    /// t_k.
    pub t: f64,
    /// q_i.
    pub q: Vec<[f64; 2]>,
    /// q̇_i.
    pub qd: Vec<[f64; 2]>,
    /// a_i.
    pub a: Vec<[f64; 2]>,
    /// τ_i over [t_k, t_{k+1}).
    pub tau: Vec<[f64; 2]>,
    /// The five errors (order of `Metric::ALL`).
    pub errors: [f64; 5],
}

/// `[[x, y], …]` of the core's 2-vectors.
fn plain(v: &[mms_core::Vector<f64, 2>]) -> Vec<[f64; 2]> {
    v.iter().map(|x| [x[0], x[1]]).collect()
}

impl Row {
    fn of(sim: &Sim, errors: &mms_core::Errors<f64>) -> Row {
        Row {
            k: sim.period(),
            t: sim.time(),
            q: plain(sim.q()),
            qd: plain(sim.qd()),
            a: plain(sim.a()),
            tau: Vec::new(),
            errors: errors.values(),
        }
    }
}

/// The state at the end, as `--final` writes it.
#[derive(Serialize)]
struct FinalState {
    t: f64,
    q: Vec<[f64; 2]>,
    qd: Vec<[f64; 2]>,
    a: Vec<[f64; 2]>,
}

/// What one run produced.
struct RunResult {
    settle: Vec<[Option<f64>; 5]>,
    diverged: Option<Diverged<f64>>,
    rows: Vec<Row>,
    final_state: FinalState,
    /// The errors at the last recorded instant with a finite state.
    final_errors: [f64; 5],
    /// That instant.
    final_errors_t: f64,
    wall: f64,
}

/// Runs the subcommand.
pub fn run(args: &SimulateArgs) -> Result<ExitCode> {
    let scenario = load::scenario(&args.scenario)?;
    let (initial, origin) = initial_state(&scenario, args)?;
    if let Some(p) = &args.final_state {
        check_output_file("--final", p)?;
    }
    if let Some(p) = &args.out {
        check_output_file("--out", p)?;
        trajectory_format(p)?;
    }
    if let Some(d) = &args.plot {
        check_output_dir("--plot", d)?;
    }
    load::warn(&scenario);

    let periods = scenario.periods();
    let every = args.every.get();
    let plot_stride = periods.div_ceil(MAX_PLOT_POINTS).max(1);
    let want = |k: u64| {
        (args.out.is_some() && k.is_multiple_of(every))
            || (args.plot.is_some() && k.is_multiple_of(plot_stride))
    };
    let result = simulate(&scenario, &initial, want);

    // Everything is computed; now the files, each whole or not at all.
    if let Some(p) = &args.out {
        let rows: Vec<&Row> = result
            .rows
            .iter()
            .enumerate()
            .filter(|(i, r)| r.k.is_multiple_of(every) || i + 1 == result.rows.len())
            .map(|(_, r)| r)
            .collect();
        write_trajectory(p, &scenario, every, &rows)?;
    }
    if let Some(p) = &args.final_state {
        write_json(p, &result.final_state)?;
    }
    if let Some(dir) = &args.plot {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        plot::figures(dir, &scenario, &result.rows)?;
    }

    let text = report(&scenario, &origin, &initial, &result, args.plot.as_deref());
    let mut stdout = std::io::stdout().lock();
    stdout.write_all(text.as_bytes())?;
    stdout.flush()?;
    Ok(ExitCode::Success)
}

/// The initial state from `--initial`, or run K of seed S; and a description of it.
fn initial_state(scenario: &Scenario, args: &SimulateArgs) -> Result<(InitialState, String)> {
    if let Some(path) = &args.initial {
        let text = std::fs::read_to_string(path)
            .map_err(|e| BadInput(format!("--initial {}: {e}", path.display())))?;
        let mut value: serde_json::Value = serde_json::from_str(&text)
            .map_err(|e| BadInput(format!("--initial {}: not JSON: {e}", path.display())))?;
        // A --final file has the time too; runs always start at t = 0.
        if let Some(t) = value.as_object_mut().and_then(|o| o.remove("t"))
            && t.as_f64() != Some(0.0)
        {
            eprintln!(
                "note: --initial {}: t = {t} ignored, the run starts at t = 0",
                path.display()
            );
        }
        let state = InitialState::from_json_value(&value, scenario.agents(), scenario.joints())
            .with_context(|| format!("--initial {}", path.display()))?;
        return Ok((state, format!("initial state from {}", path.display())));
    }
    let seed = args.seed.unwrap_or(scenario.sweep.seed);
    let run = args.run.unwrap_or(0);
    Ok((
        scenario.initial_state(seed, run),
        format!("run {run} of seed {seed}"),
    ))
}

/// One run from `initial`, keeping the rows `want(k)` asks for and always the last one.
fn simulate(scenario: &Scenario, initial: &InitialState, want: impl Fn(u64) -> bool) -> RunResult {
    let mut sim = scenario.build();
    sim.set_state(0, &initial.q, &initial.qd, &initial.a);
    let start = Instant::now();
    let mut rows = Vec::new();
    // The row at t_k is complete once τ over [t_k, t_{k+1}) is known, after the next step.
    let mut pending = Row::of(&sim, &sim.errors());
    let (settle, diverged) = mms_sweep::simulate_run(scenario, &mut sim, |sim, errors| {
        let next = Row::of(sim, errors);
        let mut done = core::mem::replace(&mut pending, next);
        if want(done.k) {
            done.tau = plain(sim.tau());
            rows.push(done);
        }
    });
    if diverged.is_none() {
        // The torque the law would hold from the last instant on (the state is unchanged).
        sim.control();
    }
    pending.tau = plain(sim.tau());
    let (final_errors, final_errors_t) = (pending.errors, pending.t);
    rows.push(pending);
    let wall = start.elapsed().as_secs_f64();
    let final_state = FinalState {
        t: sim.time(),
        q: plain(sim.q()),
        qd: plain(sim.qd()),
        a: plain(sim.a()),
    };
    RunResult {
        settle,
        diverged,
        rows,
        final_state,
        final_errors,
        final_errors_t,
        wall,
    }
}

/// `csv` or `json`, from the extension of `--out`.
fn trajectory_format(path: &Path) -> Result<&'static str> {
    match path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .as_deref()
    {
        Some("csv") => Ok("csv"),
        Some("json") => Ok("json"),
        _ => Err(BadInput(format!(
            "--out {}: expected a .csv or .json file name",
            path.display()
        ))
        .into()),
    }
}

/// The trajectory as columns, for `--out x.json`.
#[derive(Serialize)]
struct TrajectoryJson<'a> {
    scenario: &'a str,
    dt: f64,
    every: u64,
    agents: usize,
    joints: usize,
    t: Vec<f64>,
    q: Vec<&'a [[f64; 2]]>,
    qd: Vec<&'a [[f64; 2]]>,
    a: Vec<&'a [[f64; 2]]>,
    tau: Vec<&'a [[f64; 2]]>,
    errors: ErrorColumns,
}

#[derive(Serialize)]
struct ErrorColumns {
    formation: Vec<f64>,
    centroid: Vec<f64>,
    velocity: Vec<f64>,
    estimator: Vec<f64>,
    tracking: Vec<f64>,
}

fn write_trajectory(path: &Path, scenario: &Scenario, every: u64, rows: &[&Row]) -> Result<()> {
    let n = scenario.agents();
    let m = scenario.joints();
    if trajectory_format(path)? == "json" {
        let column = |m: Metric| rows.iter().map(|r| r.errors[m as usize]).collect();
        let doc = TrajectoryJson {
            scenario: &scenario.name,
            dt: scenario.simulation.dt,
            every,
            agents: n,
            joints: m,
            t: rows.iter().map(|r| r.t).collect(),
            q: rows.iter().map(|r| r.q.as_slice()).collect(),
            qd: rows.iter().map(|r| r.qd.as_slice()).collect(),
            a: rows.iter().map(|r| r.a.as_slice()).collect(),
            tau: rows.iter().map(|r| r.tau.as_slice()).collect(),
            errors: ErrorColumns {
                formation: column(Metric::Formation),
                centroid: column(Metric::Centroid),
                velocity: column(Metric::Velocity),
                estimator: column(Metric::Estimator),
                tracking: column(Metric::Tracking),
            },
        };
        return write_json(path, &doc);
    }
    write_atomic(path, |w| {
        let mut header = vec!["t".to_owned()];
        for name in ["q", "qd", "a", "tau"] {
            for i in 0..n {
                for j in 0..m {
                    header.push(format!("{name}_{i}_{j}"));
                }
            }
        }
        header.extend(Metric::ALL.iter().map(|m| format!("e_{}", m.name())));
        writeln!(w, "{}", header.join(","))?;
        let mut line = String::new();
        for r in rows {
            line.clear();
            let _ = write!(line, "{}", r.t);
            for block in [&r.q, &r.qd, &r.a, &r.tau] {
                for v in block.iter() {
                    for x in v {
                        let _ = write!(line, ",{x}");
                    }
                }
            }
            for e in r.errors {
                let _ = write!(line, ",{e}");
            }
            writeln!(w, "{line}")?;
        }
        Ok(())
    })
}

/// The name of an enum value as in the scenario file (`implicit-local`).
fn kebab(value: &impl Serialize) -> String {
    match serde_json::to_value(value) {
        Ok(serde_json::Value::String(s)) => s,
        _ => "?".to_owned(),
    }
}

/// The human summary: what was run, the final errors, settle times per interval, T_f.
fn report(
    scenario: &Scenario,
    origin: &str,
    initial: &InitialState,
    result: &RunResult,
    plot_dir: Option<&Path>,
) -> String {
    let dt = scenario.simulation.dt;
    let d = time_decimals(dt);
    let mut out = String::new();
    let _ = writeln!(
        out,
        "simulate {}: {origin}; {} periods of {dt} s, {} discretisation, {} integrator ({:.3} s wall)",
        scenario.name,
        scenario.periods(),
        kebab(&scenario.simulation.discretization),
        kebab(&scenario.simulation.integrator),
        result.wall
    );
    if let Some(dv) = &result.diverged {
        let _ = writeln!(
            out,
            "DIVERGED: non-finite state at t = {} s, agent {}",
            time(Some(dv.time), d),
            dv.agent
        );
    }
    let which = if result.diverged.is_some() {
        "last finite"
    } else {
        "final"
    };
    let _ = writeln!(
        out,
        "\n{which} errors at t = {} s:",
        time(Some(result.final_errors_t), d)
    );
    for m in Metric::ALL {
        let _ = writeln!(
            out,
            "  {:<10} {:.3e}",
            m.name(),
            result.final_errors[m as usize]
        );
    }
    let tol = scenario.tolerances();
    let _ = writeln!(
        out,
        "\nsettle times (s after the start of each dwell interval; - = not settled):"
    );
    let _ = write!(out, "  {:<16}", "interval");
    for m in Metric::ALL {
        let _ = write!(out, " {:>10}", m.name());
    }
    let _ = write!(out, "\n  {:<16}", "tolerance");
    for m in Metric::ALL {
        let _ = write!(out, " {:>10}", tol[m as usize]);
    }
    out.push('\n');
    for (iv, settle) in scenario.dwell_intervals().iter().zip(&result.settle) {
        let _ = write!(
            out,
            "  {:<16}",
            format!("[{}, {})", instant(iv.start), instant(iv.end))
        );
        for m in Metric::ALL {
            let _ = write!(out, " {:>10}", time(settle[m as usize], d));
        }
        out.push('\n');
    }
    match scenario.estimator_bound(&initial.a) {
        Some(bound) => {
            let settled = result
                .settle
                .first()
                .and_then(|s| s[Metric::Estimator as usize]);
            let verdict = match settled {
                Some(s) if s <= bound => {
                    format!("estimator settled at {s:.d$} s: within the bound")
                }
                Some(s) => format!("estimator settled at {s:.d$} s: AFTER the bound"),
                None => "estimator did not settle in the first interval".to_owned(),
            };
            let _ = writeln!(out, "\nestimator bound T_f = {bound:.3} s; {verdict}");
        }
        None => {
            let _ = writeln!(out, "\nestimator bound T_f: none (A1 or A2 fails)");
        }
    }
    if let Some(dir) = plot_dir {
        let _ = writeln!(
            out,
            "figures in {}: {}",
            dir.display(),
            plot::FIGURES.join(", ")
        );
    }
    out
}
