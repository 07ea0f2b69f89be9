//! `mms-cli simulate`: one run (the same stepping and recorder as a sweep's run and Python's,
//! `mms_experiment::Experiment::simulate`), its summary on stdout, the trajectory, the final
//! state and the figures.

use crate::cli::SimulateArgs;
use crate::exit_codes::{BadInput, ExitCode};
use crate::load;
use crate::output::{check_output_dir, check_output_file, write_atomic, write_json};
use crate::plot;
use crate::table::{error, instant, percent, time, time_decimals};
use anyhow::{Context, Result};
use mms_core::Metric;
use mms_experiment::{Experiment, RecordedRun, Trajectory};
use mms_scenario::{InitialState, Scenario};
use serde::Serialize;
use std::fmt::Write as _;
use std::io::Write;
use std::path::Path;
use std::time::Instant;

/// Most recorded instants kept for the figures (longer runs are thinned evenly).
const MAX_PLOT_POINTS: u64 = 20_000;

fn gcd(a: u64, b: u64) -> u64 {
    if b == 0 { a } else { gcd(b, a % b) }
}

/// Runs the subcommand.
pub fn run(args: &SimulateArgs) -> Result<ExitCode> {
    let scenario = load::scenario(&args.scenario)?;
    let (initial, origin) = initial_state(&scenario, args)?;
    let experiment = Experiment::new(scenario)?;
    let scenario = experiment.scenario();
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
    let paths = plot::Paths::of(args.plane, scenario.joints())?;
    let animation = animation_options(args);
    if let Some(p) = &args.animate {
        mms_draw::check_output(p, &animation, scenario.joints()).map_err(animation_error)?;
    }
    load::warn(scenario);

    let periods = scenario.periods();
    let every = args.every.get();
    let plot_stride = periods.div_ceil(MAX_PLOT_POINTS).max(1);
    // The animation's frames are evenly spaced: a recording every `stride` periods has a
    // sample within half a stride of each.
    let frames = u64::try_from(animation.frames(scenario.simulation.duration)).unwrap_or(1);
    let animate_stride = (periods / frames.saturating_sub(1).max(1)).max(1);
    // One recording serves all: its grid is every period any of them needs.
    let grid = [
        args.out.as_ref().map(|_| every),
        args.plot.as_ref().map(|_| plot_stride),
        args.animate.as_ref().map(|_| animate_stride),
    ]
    .into_iter()
    .flatten()
    .reduce(gcd)
    .unwrap_or(periods.saturating_add(1));
    let start = Instant::now();
    // The random imperfections (noise, losses, mismatch) of run K of seed S, also for an
    // `--initial` state.
    let seed = args.seed.unwrap_or(scenario.sweep.seed);
    let run = experiment.simulate(&initial, seed, args.run.unwrap_or(0), grid);
    let wall = start.elapsed().as_secs_f64();
    let traj = &run.trajectory;
    // The samples on a stride, and always the last one.
    let on = |stride: u64| -> Vec<usize> {
        (0..traj.len())
            .filter(|&s| traj.k[s].is_multiple_of(stride) || s + 1 == traj.len())
            .collect()
    };

    // Everything is computed; now the files, each whole or not at all.
    if let Some(p) = &args.out {
        write_trajectory(p, scenario, every, traj, &on(every))?;
    }
    if let Some(p) = &args.final_state {
        write_json(p, &run.final_state)?;
    }
    if let Some(dir) = &args.plot {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        plot::figures(dir, &experiment, traj, &on(plot_stride), paths)?;
    }
    let animated = match &args.animate {
        Some(p) => Some((
            p.as_path(),
            mms_draw::animate(p, &experiment, traj, &animation).map_err(animation_error)?,
        )),
        None => None,
    };

    let text = report(
        &experiment,
        &origin,
        &initial,
        &run,
        wall,
        args.plot.as_deref().map(|dir| (dir, paths)),
        animated,
    );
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
    q: Vec<Vec<&'a [f64]>>,
    qd: Vec<Vec<&'a [f64]>>,
    a: Vec<Vec<&'a [f64]>>,
    tau: Vec<Vec<&'a [f64]>>,
    errors: ErrorColumns,
    /// A master arm's path: q0, q̇0, a0, τ0 per sample (absent for an analytic leader).
    #[serde(skip_serializing_if = "Option::is_none")]
    leader: Option<MasterColumns<'a>>,
}

#[derive(Serialize)]
struct MasterColumns<'a> {
    q: Vec<&'a [f64]>,
    qd: Vec<&'a [f64]>,
    a: Vec<&'a [f64]>,
    tau: Vec<&'a [f64]>,
}

#[derive(Serialize)]
struct ErrorColumns {
    formation: Vec<f64>,
    centroid: Vec<f64>,
    velocity: Vec<f64>,
    estimator: Vec<f64>,
    tracking: Vec<f64>,
}

fn write_trajectory<'a>(
    path: &Path,
    scenario: &Scenario,
    every: u64,
    traj: &'a Trajectory,
    rows: &[usize],
) -> Result<()> {
    let n = scenario.agents();
    let m = scenario.joints();
    if trajectory_format(path)? == "json" {
        let column = |metric: Metric| rows.iter().map(|&s| traj.metric(metric)[s]).collect();
        // The samples of one of q, qd, a, tau, each as n rows of m.
        let block = |values: &'a [f64]| -> Vec<Vec<&'a [f64]>> {
            rows.iter()
                .map(|&s| traj.sample(values, s).chunks(m).collect())
                .collect()
        };
        let doc = TrajectoryJson {
            scenario: &scenario.name,
            dt: scenario.simulation.dt,
            every,
            agents: n,
            joints: m,
            t: rows.iter().map(|&s| traj.t[s]).collect(),
            q: block(&traj.q),
            qd: block(&traj.qd),
            a: block(&traj.a),
            tau: block(&traj.tau),
            errors: ErrorColumns {
                formation: column(Metric::Formation),
                centroid: column(Metric::Centroid),
                velocity: column(Metric::Velocity),
                estimator: column(Metric::Estimator),
                tracking: column(Metric::Tracking),
            },
            leader: traj.master.as_ref().map(|mt| {
                let rows_of = |v: &'a [f64]| rows.iter().map(|&s| &v[s * m..(s + 1) * m]).collect();
                MasterColumns {
                    q: rows_of(&mt.q),
                    qd: rows_of(&mt.qd),
                    a: rows_of(&mt.a),
                    tau: rows_of(&mt.tau),
                }
            }),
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
        if traj.master.is_some() {
            for name in ["q0", "qd0", "a0", "tau0"] {
                header.extend((0..m).map(|j| format!("{name}_{j}")));
            }
        }
        writeln!(w, "{}", header.join(","))?;
        let mut line = String::new();
        for &s in rows {
            line.clear();
            let _ = write!(line, "{}", traj.t[s]);
            for block in [&traj.q, &traj.qd, &traj.a, &traj.tau] {
                for x in traj.sample(block, s) {
                    let _ = write!(line, ",{x}");
                }
            }
            for e in traj.errors_at(s) {
                let _ = write!(line, ",{e}");
            }
            if let Some(mt) = &traj.master {
                for block in [&mt.q, &mt.qd, &mt.a, &mt.tau] {
                    for x in &block[s * m..(s + 1) * m] {
                        let _ = write!(line, ",{x}");
                    }
                }
            }
            writeln!(w, "{line}")?;
        }
        Ok(())
    })
}

/// The name of an enum value as in the scenario file (`implicit-local`).
fn kebab(value: &impl Serialize) -> String {
    mms_scenario::name_of(value)
}

/// Teams up to this size get their agents' effort one by one in `simulate`'s summary.
const MAX_EFFORT_AGENTS: usize = 12;

/// The human summary: what was run, the final errors, settle times per interval, T_f.
fn report(
    experiment: &Experiment,
    origin: &str,
    initial: &InitialState,
    result: &RecordedRun,
    wall: f64,
    plot: Option<(&Path, plot::Paths)>,
    animated: Option<(&Path, mms_draw::AnimationSummary)>,
) -> String {
    let scenario = experiment.scenario();
    let traj = &result.trajectory;
    let last = traj.len().saturating_sub(1);
    let (final_errors, final_errors_t) = (traj.errors_at(last), traj.t[last]);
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
        wall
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
        time(Some(final_errors_t), d)
    );
    for m in Metric::ALL {
        let _ = writeln!(out, "  {:<10} {:.3e}", m.name(), final_errors[m as usize]);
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
    if result.diverged.is_none() {
        let _ = writeln!(
            out,
            "\neffort (N·m, over each interval's periods; agent by agent for up to {MAX_EFFORT_AGENTS} agents):"
        );
        for (iv, e) in scenario.dwell_intervals().iter().zip(&result.effort) {
            let Some(e) = e else { continue };
            let _ = writeln!(
                out,
                "  {:<16} peak |τ| {}, RMS ‖τ‖ {} (largest agent's)",
                format!("[{}, {})", instant(iv.start), instant(iv.end)),
                error(Some(e.team_peak())),
                error(Some(e.team_rms()))
            );
            if e.peak.len() <= MAX_EFFORT_AGENTS {
                let each = |v: &[f64]| -> String {
                    v.iter()
                        .map(|&x| error(Some(x)))
                        .collect::<Vec<_>>()
                        .join(" ")
                };
                let _ = writeln!(out, "  {:<16} peak {}", "", each(&e.peak));
                let _ = writeln!(out, "  {:<16} RMS  {}", "", each(&e.rms));
            }
        }
    }
    if experiment.setup().position_limits.is_some() && result.diverged.is_none() {
        let _ = writeln!(
            out,
            "\ninstants with a joint outside its position limits (not enforced):"
        );
        for (iv, f) in scenario
            .dwell_intervals()
            .iter()
            .zip(&result.outside_limits)
        {
            let _ = writeln!(
                out,
                "  {:<16} {}",
                format!("[{}, {})", instant(iv.start), instant(iv.end)),
                percent(*f)
            );
        }
    }
    match experiment.estimator_bound(&initial.a) {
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
    if let Some((dir, paths)) = plot {
        let _ = write!(
            out,
            "figures in {}: {}",
            dir.display(),
            plot::FIGURES.join(", ")
        );
        match paths.note() {
            Some(note) => {
                let _ = writeln!(out, "; {note}");
            }
            None => out.push('\n'),
        }
    }
    if let Some((path, a)) = animated {
        let _ = writeln!(
            out,
            "animation {}: {} frames of {}x{} at {} fps ({:.1} s, {:.1}x the run's speed), {:.1} MB",
            path.display(),
            a.frames,
            a.size.0,
            a.size.1,
            a.fps,
            a.frames as f64 / f64::from(a.fps),
            a.speed,
            a.bytes as f64 / 1e6
        );
    }
    out
}

/// The animation's options from the flags.
fn animation_options(args: &SimulateArgs) -> mms_draw::AnimationOptions {
    mms_draw::AnimationOptions {
        fps: args.fps,
        duration: args.duration,
        size: args.size,
        plane: args.plane.map(|p| (p.0, p.1)),
    }
}

/// A request that cannot be met is bad input (exit 2); a failure while writing is not.
fn animation_error(error: mms_draw::AnimationError) -> anyhow::Error {
    if error.is_bad_input() {
        BadInput(format!("--animate {error}")).into()
    } else {
        anyhow::Error::new(error).context("--animate")
    }
}
