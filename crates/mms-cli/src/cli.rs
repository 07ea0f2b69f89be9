//! The command line, as typed options (clap derive). Everything here is syntax: the values
//! are checked against the scenario in the subcommands.

use crate::plot::Plane;
use clap::{ArgGroup, Args, Parser, Subcommand};
use mms_experiment::Lanes;
use std::num::{NonZeroU64, NonZeroUsize};
use std::path::PathBuf;

/// Simulate networks of robot manipulators under distributed finite-time formation-tracking
/// control (Ge et al., Neurocomputing 202, 2016).
///
/// A scenario is a JSON file (format: docs/scenario.md, e.g. scenarios/paper.json). Bad flags and bad
/// scenarios exit with code 2 and one message naming the field; failures while writing
/// output exit with code 1; a sweep interrupted by Ctrl-C exits with code 130, writing nothing.
#[derive(Debug, Parser)]
#[command(name = "mms-cli", version, about, long_about, propagate_version = true)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Monte-Carlo sweep: many runs from random initial states, in parallel; settle-time
    /// statistics and ultimate bounds per dwell interval and metric.
    ///
    /// The ultimate bound of a metric in a dwell interval is the max and the RMS of its error
    /// over the last `settle.window` seconds of the interval (default 1; e.g. `--set
    /// settle.window=2`): what is left where the errors do not reach 0. Run k starts from the initial state drawn from (seed, k) alone, so the results do not
    /// depend on --threads. The table goes to stdout, a progress bar to stderr when it is a
    /// terminal, the scenario's warnings to stderr.
    Sweep(SweepArgs),
    /// One run: a short summary on stdout, optionally the trajectory, the final state,
    /// the paper's figures and an animation of the arms (--animate).
    Simulate(SimulateArgs),
    /// Check a scenario and print what it implies (sizes, α2, graph spectra, A1/A2, dwell
    /// intervals, the estimator bound T_f) and its warnings. Exit 0 if it is valid (even with
    /// warnings), 2 if not.
    Validate(ValidateArgs),
}

/// Where the scenario comes from: the file and `--set` overrides.
#[derive(Debug, Args)]
pub struct ScenarioArgs {
    /// The scenario file (JSON, docs/scenario.md).
    #[arg(value_name = "SCENARIO")]
    pub scenario: PathBuf,

    /// Override one scenario value by its dotted path, validated like the file; repeatable.
    /// VALUE is JSON (a bare word is taken as a string), e.g. `--set simulation.dt=0.001
    /// --set simulation.discretization=implicit-local --set sweep.runs=100`.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub overrides: Vec<String>,
}

/// `mms-cli sweep`.
#[derive(Debug, Args)]
pub struct SweepArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,

    /// Number of runs [default: the scenario's sweep.runs].
    #[arg(long, value_name = "N")]
    pub runs: Option<NonZeroU64>,

    /// Seed S of the initial states [default: the scenario's sweep.seed].
    #[arg(long, value_name = "S")]
    pub seed: Option<u64>,

    /// Worker threads [default: the number of CPUs]. Results are identical for any value.
    #[arg(long, value_name = "T")]
    pub threads: Option<NonZeroUsize>,

    /// Runs stepped together in SIMD lanes: 1, 4 or 8 [default: 8]. The kernels run in the
    /// best instruction set of this CPU (AVX-512, AVX2 or the portable baseline, chosen at
    /// run time); results are identical for any width and instruction set. Scenarios with
    /// imperfections run one run at a time whatever the width.
    #[arg(long, value_name = "W", value_parser = parse_lanes)]
    pub lanes: Option<Lanes>,

    /// Write the whole summary as JSON (per interval and metric the settle statistics and
    /// the ultimate bound's, the estimator bound, diverged runs, one row per run, and
    /// wall-clock figures under `timing` only).
    #[arg(long, value_name = "FILE.json")]
    pub out: Option<PathBuf>,

    /// Write one CSV row per run and dwell interval: the settle time of each metric (empty:
    /// not settled), the run's estimator bound T_f, and the ultimate bound of each metric
    /// (`ub_max_<metric>`, `ub_rms_<metric>`; empty for a diverged run).
    #[arg(long, value_name = "FILE.csv")]
    pub csv: Option<PathBuf>,

    /// No table on stdout and no progress bar (files and warnings are still written).
    #[arg(long, short)]
    pub quiet: bool,

    /// Add to the table the bootstrap 95 % confidence intervals of each metric's median and
    /// p95 settle times (1000 resamples of the runs, from a stream fixed by the seed; always
    /// in --out as `median_ci` and `p95_ci`).
    #[arg(long)]
    pub ci: bool,

    /// A grid axis: sweep every combination of values (the cartesian product of all
    /// --grid axes), each cell a full sweep over the same seeds and runs, so the cells
    /// compare run for run. PATH is a dotted scenario path as in --set; the values are a
    /// comma-separated list (each JSON, a bare word a string: `controller.beta=2,4,8`,
    /// `simulation.discretization=explicit,implicit-local`) or START:STOP:COUNT, COUNT ≥ 1
    /// evenly spaced numbers with both ends included (`simulation.dt=0.002:0.01:5`, at
    /// most 10000 values). Repeatable; applied after --set. A grid has at most 1000000
    /// cells (the product of the axes' value counts; more exits 2 before anything runs).
    /// Every cell is validated before any runs: a bad value exits 2 naming the cell and the
    /// field. With --grid, stdout has one line per
    /// cell (settled runs and median settle time of each metric in one dwell interval, the
    /// ultimate bound's median of formation and tracking, diverged runs), --out the grid
    /// (axes, and per cell its values, its overrides and the plain sweep's whole summary),
    /// --csv one row per cell, dwell interval and metric (a column per axis, then interval,
    /// start, end, metric, runs, tol, settled, min, median, p95, max, median_settled,
    /// p95_settled, ub_median, ub_p95,
    /// rms_median, rms_p95; empty: none).
    #[arg(long = "grid", value_name = "PATH=V1,V2,...|PATH=START:STOP:COUNT")]
    pub grid: Vec<String>,

    /// With --grid: draw a heat map of one statistic per cell, METRIC.STAT (metrics
    /// formation, centroid, velocity, estimator, tracking; statistics tol, settled, min,
    /// median, p95 (over every run: a run that did not settle counts as never), max,
    /// median_settled, p95_settled (over the runs that settled), ub_median, ub_p95,
    /// rms_median, rms_p95; e.g. formation.median,
    /// tracking.p95, formation.settled) or effort.STAT (the team's torque: runs,
    /// peak_median, peak_p95, peak_max, rms_median, rms_p95, rms_max; over the runs that did
    /// not diverge, `5/5 runs`), the first axis down and the second across (one
    /// axis: a single row; at most two axes), a colour bar and the value in every cell with
    /// the runs that settled in the metric (`4/20 settled`; METRIC.settled shows `4/20`
    /// itself); cells without a value (not settled: a median once half the runs did not
    /// settle, a min once none did) are grey and marked "none". The colour scale is logarithmic where the values
    /// are positive and span two decades or more (ultimate bounds, typically).
    #[arg(long, value_name = "METRIC.STAT", requires_all = ["grid", "heatmap_out"])]
    pub heatmap: Option<String>,

    /// The heat map's file: SVG or PNG by its extension.
    #[arg(
        long = "heatmap-out",
        value_name = "FILE.svg|FILE.png",
        requires = "heatmap"
    )]
    pub heatmap_out: Option<PathBuf>,

    /// With --grid: the dwell interval (0-based) of the table and the heat map.
    #[arg(long = "heatmap-interval", value_name = "N", default_value = "0")]
    pub heatmap_interval: usize,
}

/// `mms-cli simulate`.
#[derive(Debug, Args)]
#[command(group(ArgGroup::new("drawings").args(["plot", "animate"]).multiple(true)))]
pub struct SimulateArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,

    /// Start from run K's initial state of the sweep with seed S [default: the scenario's
    /// sweep.seed]. The same state as run K of `mms-cli sweep --seed S`.
    #[arg(long, value_name = "S", conflicts_with = "initial")]
    pub seed: Option<u64>,

    /// Which run of the sweep to start from [default: 0].
    #[arg(long, value_name = "K", conflicts_with = "initial")]
    pub run: Option<u64>,

    /// Start from an explicit state instead: a JSON file {"q": n×m, "qd": n×m, "a": n×m}
    /// (joint positions, velocities, estimates of the leader's acceleration). A `t` key, as
    /// --final writes it, is ignored: a run always starts at t = 0.
    #[arg(long, value_name = "FILE.json")]
    pub initial: Option<PathBuf>,

    /// Write the state at the end of the run as JSON, {"t", "q", "qd", "a"} (readable by
    /// --initial; floats round-trip exactly).
    #[arg(long = "final", value_name = "FILE.json")]
    pub final_state: Option<PathBuf>,

    /// Write the trajectory: t, every agent's q, q̇, a, τ (the torque held from t on) and the
    /// five errors, every N periods and at the end. CSV or JSON by the file's extension: CSV
    /// columns t, q_i_j, qd_i_j, a_i_j, tau_i_j (agent i, joint j), e_formation … e_tracking;
    /// JSON keys t, q, qd, a, tau (instant × agent × joint) and errors.{formation, centroid,
    /// velocity, estimator, tracking}. A master arm as the leader adds its path: CSV columns
    /// q0_j, qd0_j, a0_j, tau0_j; JSON leader.{q, qd, a, tau} (instant × joint).
    #[arg(long, value_name = "FILE.csv|FILE.json")]
    pub out: Option<PathBuf>,

    /// Record the trajectory every N periods (for --out).
    #[arg(long, value_name = "N", default_value = "1")]
    pub every: NonZeroU64,

    /// Draw the paper's figures into DIR (created if missing), each as SVG and PNG:
    /// fig3-tracking (q̄_i = q_i − η_i − x0 and q̄̇_i = q̇_i − v0 per component, switching
    /// instants dashed; the paper's 2 × 2 panels for 2 joints, otherwise one row of panels
    /// per joint), fig3-tracking-zoom (the same from just before the first switch),
    /// fig5-paths (the agents' and the leader's paths in the plane of --plane with the
    /// formation at a few instants), errors (the five errors and the tolerances, log scale).
    #[arg(long, value_name = "DIR")]
    pub plot: Option<PathBuf>,

    /// The plane of fig5-paths (with --plot) and of the animation's joint-space panel (with
    /// --animate): joints I and J, 0-based and distinct, on the x and y axes (labelled
    /// q_i,I+1 and q_i,J+1) [default: 0,1, the paper's plane]. Both must be below the
    /// scenario's joint count m. Arms with one joint have no plane: fig5-paths and the
    /// panel then show q_i,1 against time.
    #[arg(long, value_name = "I,J", requires = "drawings", value_parser = Plane::parse)]
    pub plane: Option<Plane>,

    /// Animate the run into FILE.gif, or FILE.mp4 (encoded by ffmpeg, which must be on
    /// PATH). Each frame shows every agent's arm drawn as its links at q_i(t), each at its
    /// own base, side by side (planar arms in their vertical plane, URDF arms in an oblique
    /// side view, x right, z up, y receding), with a grey ghost of the arm at its target
    /// x0 + η_i (and a master arm as the leader in black after them, at its q0); beside
    /// them the joint-space view of --plane (each agent's q_i as a dot
    /// with a trail, its target as a ring, the leader x0 as a cross on its path); the time,
    /// the formation and the graph in force, and a red frame with a label for half a second
    /// after the formation or the graph switches. The frames sample the run evenly from
    /// t = 0 to its end. Any other extension, an .mp4 without ffmpeg or a directory that
    /// cannot be written exit 2 before the run; the file is written whole or not at all.
    #[arg(long, value_name = "FILE.gif|FILE.mp4")]
    pub animate: Option<PathBuf>,

    /// Frames per second of --animate, 1 to 50 (a GIF stores 100/fps centiseconds per
    /// frame, rounded).
    #[arg(long, value_name = "N", default_value = "20", requires = "animate",
          value_parser = clap::value_parser!(u32).range(1..=50))]
    pub fps: u32,

    /// Length of the --animate animation in seconds (more than 0, at most 600) [default:
    /// the run's duration clamped to 3..10 s; the paper's 50 s run: 10 s, 200 frames].
    #[arg(long, value_name = "SECONDS", requires = "animate", value_parser = parse_duration)]
    pub duration: Option<f64>,

    /// Size of the --animate frames in pixels, WIDTHxHEIGHT, each 240 to 4096.
    #[arg(long, value_name = "WxH", default_value = "960x480", requires = "animate",
          value_parser = parse_size)]
    pub size: (u32, u32),
}

/// `--duration`: seconds, more than 0 and at most 600.
fn parse_duration(text: &str) -> Result<f64, String> {
    match text.trim().parse::<f64>() {
        Ok(d) if d > 0.0 && d <= 600.0 => Ok(d),
        _ => Err("expected a number of seconds, more than 0 and at most 600".to_owned()),
    }
}

/// `--size`: WIDTHxHEIGHT, each 240 to 4096 pixels.
fn parse_size(text: &str) -> Result<(u32, u32), String> {
    let usage = "expected WIDTHxHEIGHT, each 240 to 4096 pixels, e.g. 960x480";
    let (w, h) = text.split_once(['x', 'X']).ok_or(usage)?;
    let side = |s: &str| {
        s.trim()
            .parse::<u32>()
            .ok()
            .filter(|v| (240..=4096).contains(v))
            .ok_or(usage)
    };
    Ok((side(w)?, side(h)?))
}

/// `mms-cli validate`.
#[derive(Debug, Args)]
pub struct ValidateArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,

    /// Print the derived facts as JSON on stdout instead of text.
    #[arg(long)]
    pub json: bool,
}

/// `--lanes`: 1, 4 or 8.
fn parse_lanes(text: &str) -> Result<Lanes, String> {
    text.parse::<usize>()
        .ok()
        .and_then(Lanes::from_count)
        .ok_or_else(|| format!("expected 1, 4 or 8, got {text:?}"))
}
