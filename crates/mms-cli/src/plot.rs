//! The paper's figures for one run, each as SVG and PNG (plotters, with an embedded DejaVu
//! Sans so no system font is needed), for arms with any number m of joints:
//! - `fig3-tracking`: every component of q̄_i = q_i − η_i − x0 and q̄̇_i = q̇_i − v0 against
//!   time, one panel per component, switching instants marked (formation switches dashed,
//!   graph switches dotted, both in the legend; the paper's Fig. 3): for the
//!   paper's m = 2 its 2 × 2 arrangement (q̄ on top, q̄̇ below), otherwise one row of two
//!   panels (q̄_j, q̄̇_j) per joint j, the figure growing 450 px per joint; and
//!   `fig3-tracking-zoom`, the same from just before the first switching instant with the y
//!   axis fitted to what follows (the jumps at the switching instants, Remark 5);
//! - `fig5-paths`: the agents' and the leader's paths in the plane of two joints (`--plane`,
//!   by default the first two) with the formation drawn at a few instants (the paper's
//!   Fig. 5); for m = 1, q_i,1 against time instead;
//! - `errors`: the five errors of docs/model.md#errors-and-settle-times against time on a log scale, with the tolerances.

use crate::exit_codes::BadInput;
use crate::output::write_atomic;
use anyhow::{Context, Result, anyhow};
use mms_core::Metric;
use mms_draw::{
    FAMILY, RoundJoins, color, extremes, padded, place_labels, register_font, series, tick_format,
};
use mms_experiment::{AnySimulation, Experiment, LeaderValues, Trajectory};
use mms_scenario::Scenario;
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use std::path::Path;

/// The figures' file stems (each written as .svg and .png).
pub const FIGURES: [&str; 4] = [
    "fig3-tracking",
    "fig3-tracking-zoom",
    "fig5-paths",
    "errors",
];

/// Two joints (0-based, distinct) whose plane `fig5-paths` draws: `--plane I,J`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Plane(pub usize, pub usize);

impl Plane {
    /// The paper's plane, the first two joints.
    pub const PAPER: Plane = Plane(0, 1);

    /// Parses `I,J` (clap's value parser of `--plane`): two distinct 0-based joint indices.
    pub fn parse(text: &str) -> Result<Plane, String> {
        let usage = "expected I,J: two distinct 0-based joint indices, e.g. 0,1";
        let (i, j) = text.split_once(',').ok_or(usage)?;
        let index = |s: &str| s.trim().parse::<usize>().map_err(|_| usage.to_owned());
        let (i, j) = (index(i)?, index(j)?);
        if i == j {
            return Err(format!("the two joints must differ ({usage})"));
        }
        Ok(Plane(i, j))
    }
}

impl core::fmt::Display for Plane {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "{},{}", self.0, self.1)
    }
}

/// What `fig5-paths` shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Paths {
    /// The paths in the plane of two joints (the paper's Fig. 5 for `Plane::PAPER`).
    Plane(Plane),
    /// q_i,1 against time: arms with one joint have no plane.
    Time,
}

impl Paths {
    /// What `--plane` (if given) asks for, checked against the scenario's m joints: the
    /// default is the paper's plane, or q against time when m = 1.
    pub fn of(plane: Option<Plane>, m: usize) -> Result<Paths, BadInput> {
        match plane {
            Some(p) if p.0 >= m || p.1 >= m => Err(BadInput(format!(
                "--plane {p}: the scenario's arms have {m} joint{} (0..{m})",
                if m == 1 { "" } else { "s" }
            ))),
            Some(p) => Ok(Paths::Plane(p)),
            None if m >= 2 => Ok(Paths::Plane(Plane::PAPER)),
            None => Ok(Paths::Time),
        }
    }

    /// How the summary describes `fig5-paths`, when it is not the paper's plane.
    pub fn note(self) -> Option<String> {
        match self {
            Paths::Plane(Plane::PAPER) => None,
            Paths::Plane(Plane(i, j)) => Some(format!(
                "fig5-paths in the plane of joints q{} and q{}",
                i + 1,
                j + 1
            )),
            Paths::Time => Some("fig5-paths shows q1 against t (the arms have one joint)".into()),
        }
    }
}

/// The reference the figures subtract: the formation offsets η_i and the leader at any t
/// (a run of the scenario answers both; the tests use a fake).
pub trait Reference {
    /// η_i at t, n × m into `out`.
    fn formation_at(&self, t: f64, out: &mut [f64]);
    /// The leader at t (x0 and v0 are used).
    fn leader_at(&self, t: f64) -> LeaderValues;
}

impl Reference for dyn AnySimulation {
    fn formation_at(&self, t: f64, out: &mut [f64]) {
        AnySimulation::formation_at(self, t, out);
    }
    fn leader_at(&self, t: f64) -> LeaderValues {
        AnySimulation::leader_at(self, t)
    }
}

/// The scenario's facts the figures show, besides the trajectory.
#[derive(Clone, Debug)]
pub struct Scene {
    /// The figures' title (the scenario's name).
    pub title: String,
    /// The five tolerances, in the order of [`Metric::ALL`].
    pub tolerances: [f64; 5],
    /// The dwell intervals [start, end).
    pub intervals: Vec<(f64, f64)>,
    /// The instants at which the graph switches.
    pub graph_switches: Vec<f64>,
}

impl Scene {
    /// The facts of `scenario`.
    pub fn of(scenario: &Scenario) -> Scene {
        Scene {
            title: scenario.name.clone(),
            tolerances: scenario.tolerances(),
            intervals: scenario
                .dwell_intervals()
                .iter()
                .map(|iv| (iv.start, iv.end))
                .collect(),
            graph_switches: scenario.graph.iter().filter_map(|g| g.until).collect(),
        }
    }
}

/// What the figures need, derived from the recorded rows. The per-agent values are flat,
/// row-major: row r, agent i, joint j at `(r · n + i) · m + j`.
struct PlotData {
    n: usize,
    m: usize,
    t: Vec<f64>,
    /// q̄_i.
    qbar: Vec<f64>,
    /// q̄̇_i.
    qbar_dot: Vec<f64>,
    /// q_i.
    q: Vec<f64>,
    /// x0 per row (m values).
    leader: Vec<f64>,
    /// The five errors per row.
    errors: Vec<[f64; 5]>,
    /// Switching instants of the formations and the graph inside the run.
    switches: Vec<f64>,
    /// The formation's switching instants (each dwell interval's start but the first) ...
    formation_switches: Vec<f64>,
    /// ... and the graph's, inside the run.
    graph_switches: Vec<f64>,
    /// Instants (row indices) at which fig. 5 draws the formation.
    snapshots: Vec<usize>,
    tolerances: [f64; 5],
    title: String,
}

impl PlotData {
    /// From the samples `rows` of a recorded trajectory, every joint.
    fn new<R: Reference + ?Sized>(
        scene: &Scene,
        reference: &R,
        traj: &Trajectory,
        rows: &[usize],
    ) -> Self {
        let n = traj.agents;
        let m = traj.joints;
        let size = rows.len() * n * m;
        let mut eta = vec![0.0; n * m];
        let mut data = PlotData {
            n,
            m,
            t: Vec::with_capacity(rows.len()),
            qbar: Vec::with_capacity(size),
            qbar_dot: Vec::with_capacity(size),
            q: Vec::with_capacity(size),
            leader: Vec::with_capacity(rows.len() * m),
            errors: Vec::with_capacity(rows.len()),
            switches: Vec::new(),
            formation_switches: Vec::new(),
            graph_switches: Vec::new(),
            snapshots: Vec::new(),
            tolerances: scene.tolerances,
            title: scene.title.clone(),
        };
        for &s in rows {
            let t = traj.t[s];
            reference.formation_at(t, &mut eta);
            let x0 = reference.leader_at(t);
            let (q, qd) = (traj.sample(&traj.q, s), traj.sample(&traj.qd, s));
            for i in 0..n {
                for j in 0..m {
                    let k = i * m + j;
                    data.qbar.push(q[k] - eta[k] - x0.position[j]);
                    data.qbar_dot.push(qd[k] - x0.velocity[j]);
                }
            }
            data.t.push(t);
            data.q.extend_from_slice(q);
            data.leader.extend_from_slice(&x0.position[..m]);
            data.errors.push(traj.errors_at(s));
        }
        let end = data.t.last().copied().unwrap_or(0.0);
        data.formation_switches = scene.intervals.iter().skip(1).map(|iv| iv.0).collect();
        data.graph_switches = scene
            .graph_switches
            .iter()
            .copied()
            .filter(|&u| u > 0.0 && u < end)
            .collect();
        let mut switches = data.formation_switches.clone();
        switches.extend(&data.graph_switches);
        switches.sort_by(f64::total_cmp);
        switches.dedup();
        data.switches = switches;
        // The formation late in each dwell interval (settled, if it settles).
        for &(start, end) in &scene.intervals {
            let at = start + 0.85 * (end - start);
            if let Some(i) = data.t.iter().position(|&t| t >= at) {
                data.snapshots.push(i);
            }
        }
        data
    }

    /// Each kind of switching instant, as drawn, with its instants.
    fn switch_kinds(&self) -> [(&'static SwitchStyle, &[f64]); 2] {
        [
            (&FORMATION_SWITCH, &self.formation_switches),
            (&GRAPH_SWITCH, &self.graph_switches),
        ]
    }

    /// Number of rows.
    fn rows(&self) -> usize {
        self.t.len()
    }

    /// Agent i's value of joint j in row r of one of `qbar`, `qbar_dot`, `q`.
    fn at(&self, values: &[f64], r: usize, i: usize, j: usize) -> f64 {
        values[(r * self.n + i) * self.m + j]
    }

    /// x0's joint j in row r.
    fn leader_at(&self, r: usize, j: usize) -> f64 {
        self.leader[r * self.m + j]
    }

    fn t_range(&self) -> (f64, f64) {
        let t0 = self.t.first().copied().unwrap_or(0.0);
        let t1 = self.t.last().copied().unwrap_or(1.0);
        (t0, if t1 > t0 { t1 } else { t0 + 1.0 })
    }
}

/// Height of one joint's row of panels in `fig3-tracking` (m ≠ 2).
const ROW_HEIGHT: u32 = 450;

/// The pixel sizes of the figures, in the order of [`FIGURES`], for m joints.
fn sizes(m: usize, paths: Paths) -> [(u32, u32); 4] {
    let tracking = if m == 2 {
        // The paper's 2 × 2 panels.
        (1400, 900)
    } else {
        let rows = u32::try_from(m.max(1)).unwrap_or(u32::MAX);
        (1400, 50u32.saturating_add(ROW_HEIGHT.saturating_mul(rows)))
    };
    let paths = match paths {
        Paths::Plane(_) => (1000, 1000),
        Paths::Time => (1400, 700),
    };
    [tracking, tracking, paths, (1200, 700)]
}

/// The figures of one run into `dir` (which exists).
/// `rows` are the trajectory's samples to draw; `paths` what `fig5-paths` shows.
pub fn figures(
    dir: &Path,
    experiment: &Experiment,
    traj: &Trajectory,
    rows: &[usize],
    paths: Paths,
) -> Result<()> {
    // A throwaway run answers what the leader and the formation are at any t.
    let sim = experiment.start_run(0, 0);
    let scene = Scene::of(experiment.scenario());
    write_figures(dir, &PlotData::new(&scene, &*sim, traj, rows), paths)
}

fn write_figures(dir: &Path, data: &PlotData, paths: Paths) -> Result<()> {
    register_font()?;
    let figures = [
        Figure::Tracking { zoom: false },
        Figure::Tracking { zoom: true },
        Figure::Paths(paths),
        Figure::Errors,
    ];
    for ((name, figure), size) in FIGURES.iter().zip(figures).zip(sizes(data.m, paths)) {
        render(dir, name, size, figure, data).with_context(|| format!("drawing {name}"))?;
    }
    Ok(())
}

#[derive(Clone, Copy, Debug)]
enum Figure {
    Tracking { zoom: bool },
    Paths(Paths),
    Errors,
}

pub(crate) type DrawResult<DB> =
    Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    figure: Figure,
    data: &PlotData,
) -> DrawResult<DB> {
    root.fill(&WHITE)?;
    match figure {
        Figure::Tracking { zoom } => tracking(root, data, zoom),
        Figure::Paths(Paths::Plane(plane)) => paths(root, data, plane),
        Figure::Paths(Paths::Time) => paths_in_time(root, data),
        Figure::Errors => errors(root, data),
    }
}

/// A figure that can draw itself on any backend.
pub(crate) trait Draw {
    /// Draws on `root`.
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB>;
}

struct Drawn<'a>(Figure, &'a PlotData);

impl Draw for Drawn<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        draw(root, self.0, self.1)
    }
}

/// `dir/name.svg` and `dir/name.png`, each written whole or not at all.
fn render(dir: &Path, name: &str, size: (u32, u32), figure: Figure, data: &PlotData) -> Result<()> {
    let drawn = Drawn(figure, data);
    write_svg(&dir.join(format!("{name}.svg")), size, &drawn)?;
    write_png(&dir.join(format!("{name}.png")), size, &drawn)
}

/// `figure` as an SVG file, written whole or not at all.
pub(crate) fn write_svg(path: &Path, size: (u32, u32), figure: &impl Draw) -> Result<()> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        figure.draw(&root).map_err(|e| anyhow!("{e}"))?;
        root.present().map_err(|e| anyhow!("{e}"))?;
    }
    write_atomic(path, |w| Ok(w.write_all(svg.as_bytes())?))
}

/// `figure` as a PNG file, written whole or not at all.
pub(crate) fn write_png(path: &Path, size: (u32, u32), figure: &impl Draw) -> Result<()> {
    // The bitmap backend picks its encoder by extension: draw into a hidden .png, rename.
    let name = path
        .file_name()
        .map_or_else(Default::default, |n| n.to_string_lossy());
    let tmp = path.with_file_name(format!(".{name}.{}.tmp.png", std::process::id()));
    let drawn = (|| -> Result<()> {
        // Wide lines with round joins: plotters' own spike at sharp folds.
        let root = RoundJoins(BitMapBackend::new(&tmp, size)).into_drawing_area();
        figure.draw(&root).map_err(|e| anyhow!("{e}"))?;
        root.present().map_err(|e| anyhow!("{e}"))?;
        Ok(())
    })();
    let done = drawn.and_then(|()| {
        std::fs::rename(&tmp, path).with_context(|| format!("writing {}", path.display()))
    });
    if done.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    done
}

/// Fig. 3: q̄_i,j and q̄̇_i,j against time for every joint j. For the paper's two joints the
/// paper's arrangement, q̄ on top and q̄̇ below; otherwise one row per joint, q̄ left and q̄̇
/// right.
fn tracking<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    data: &PlotData,
    zoom: bool,
) -> DrawResult<DB> {
    let (t0, t1) = data.t_range();
    // Zoomed: from just before the first switching instant (half the run if none), where
    // the jumps of Remark 5 show.
    let from = if zoom {
        data.switches
            .first()
            .map_or(t0 + 0.5 * (t1 - t0), |&s| t0 + 0.9 * (s - t0))
    } else {
        t0
    };
    let paper = data.m == 2;
    let (first_place, second_place) = if paper {
        ("top", "bottom")
    } else {
        ("left", "right")
    };
    let caption = if zoom {
        format!(
            "{}: tracking errors from t = {from:.1} s on, {first_place} q_i − η_i − x0, {second_place} dq_i/dt − v0 (Fig. 3, zoomed)",
            data.title
        )
    } else {
        format!(
            "{}: tracking errors, {first_place} q_i − η_i − x0, {second_place} dq_i/dt − v0 (Fig. 3)",
            data.title
        )
    };
    let body = root.titled(&caption, (FAMILY, 26))?;
    let panels = if paper {
        body.split_evenly((2, 2))
    } else {
        body.split_evenly((data.m, 2))
    };
    let first = data.t.iter().position(|&t| t >= from).unwrap_or(0);
    for (p, panel) in panels.iter().enumerate() {
        // Which series (0: q̄, 1: q̄̇) and joint the panel shows.
        let (which, joint) = if paper {
            (p / 2, p % 2)
        } else {
            (p % 2, p / 2)
        };
        let source = if which == 0 {
            &data.qbar
        } else {
            &data.qbar_dot
        };
        let (lo, hi) = padded_range(data, source, joint, first);
        let label = if which == 0 {
            format!("joint {}: q_i − η_i − x0 (rad)", joint + 1)
        } else {
            format!("joint {}: dq_i/dt − v0 (rad/s)", joint + 1)
        };
        let t_first = data.t[first].min(t1);
        let mut chart = ChartBuilder::on(panel)
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .caption(&label, (FAMILY, 20))
            .build_cartesian_2d(t_first..t1, lo..hi)?;
        chart
            .configure_mesh()
            .x_desc("t (s)")
            .x_label_formatter(&tick_format(t_first, t1))
            .y_label_formatter(&tick_format(lo, hi))
            .label_style((FAMILY, 14))
            .light_line_style(RGBColor(244, 244, 244))
            .draw()?;
        switch_lines(&mut chart, data, lo, hi, p == 0)?;
        for i in 0..data.n {
            let pts = (first..data.rows()).map(|r| (data.t[r], data.at(source, r, i, joint)));
            agent_series(&mut chart, i, pts, color(i).stroke_width(2))?;
        }
        if p == 0 {
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::LowerRight)
                .label_font((FAMILY, 14))
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK)
                .draw()?;
        }
    }
    Ok(())
}

/// The y range of joint `joint` of `source` (all agents) from row `first` on.
fn padded_range(data: &PlotData, source: &[f64], joint: usize, first: usize) -> (f64, f64) {
    let (lo, hi) = extremes(
        (first..data.rows()).flat_map(|r| (0..data.n).map(move |i| data.at(source, r, i, joint))),
    );
    padded(lo, hi)
}

/// How the figures draw one kind of switching instant: against time a vertical line, in
/// the plane (no time axis) a marker on the leader's path where the leader is at that
/// instant; each named in the legend.
struct SwitchStyle {
    name: &'static str,
    colour: RGBColor,
    width: u32,
    /// The line's dashes: pixels drawn, pixels left.
    dash: (u32, u32),
    /// The marker's outline, closed, in pixels around the leader.
    marker: &'static [(i32, i32)],
}

/// A formation switch (the start of a dwell interval): a grey dashed line, a triangle.
const FORMATION_SWITCH: SwitchStyle = SwitchStyle {
    name: "formation switch",
    colour: RGBColor(102, 102, 102),
    width: 1,
    dash: (8, 6),
    marker: &[(0, -8), (7, 5), (-7, 5), (0, -8)],
};

/// A graph switch: a dark red dotted line, twice as wide, a square.
const GRAPH_SWITCH: SwitchStyle = SwitchStyle {
    name: "graph switch",
    colour: RGBColor(170, 0, 0),
    width: 2,
    dash: (2, 4),
    marker: &[(-6, -6), (6, -6), (6, 6), (-6, 6), (-6, -6)],
};

impl SwitchStyle {
    fn line(&self) -> ShapeStyle {
        self.colour.stroke_width(self.width)
    }

    /// The marker around the pixel `at`.
    fn marker_at(&self, (x, y): (i32, i32)) -> PathElement<(i32, i32)> {
        let outline: Vec<(i32, i32)> = self
            .marker
            .iter()
            .map(|&(dx, dy)| (x + dx, y + dy))
            .collect();
        PathElement::new(outline, self.colour.stroke_width(2))
    }
}

/// Vertical lines at the switching instants, each kind as [`SwitchStyle`] says; with
/// `legend`, each kind that occurs gets a legend entry.
fn switch_lines<'a, DB: DrawingBackend + 'a, X, Y>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<X, Y>>,
    data: &PlotData,
    lo: f64,
    hi: f64,
    legend: bool,
) -> DrawResult<DB>
where
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    for (style, instants) in data.switch_kinds() {
        for (k, &s) in instants.iter().enumerate() {
            let anno = series(chart, [(s, lo), (s, hi)], style.line(), Some(style.dash))?;
            if legend && k == 0 {
                let (on, off) = style.dash;
                anno.label(style.name).legend(move |(x, y)| {
                    DashedPathElement::new(vec![(x, y), (x + 20, y)], on, off, style.line())
                });
            }
        }
    }
    Ok(())
}

/// Markers on the leader's path (`leader` of a row) at the switching instants, each kind
/// as [`SwitchStyle`] says and in the legend.
fn switch_markers<'a, DB: DrawingBackend + 'a>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    data: &PlotData,
    leader: impl Fn(usize) -> (f64, f64),
) -> DrawResult<DB> {
    let row_at = |s: f64| data.t.iter().position(|&t| t >= s);
    for (style, instants) in data.switch_kinds() {
        for (k, r) in instants.iter().filter_map(|&s| row_at(s)).enumerate() {
            let marker = chart.draw_series(std::iter::once(
                EmptyElement::at(leader(r)) + style.marker_at((0, 0)),
            ))?;
            if k == 0 {
                // In the middle of where the legend's lines are.
                marker
                    .label(style.name)
                    .legend(move |(x, y)| style.marker_at((x + 10, y)));
            }
        }
    }
    Ok(())
}

/// Agent i's curve through `points` in `style`, with its legend entry.
fn agent_series<'a, DB: DrawingBackend + 'a, X, Y>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<X, Y>>,
    i: usize,
    points: impl Iterator<Item = (f64, f64)>,
    style: ShapeStyle,
) -> DrawResult<DB>
where
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    series(chart, points, style, None)?
        .label(format!("agent {i}"))
        .legend(move |(x, y)| {
            PathElement::new(vec![(x, y), (x + 20, y)], color(i).stroke_width(2))
        });
    Ok(())
}

/// The leader's path through `points` (fig. 5), dashed, with its legend entry.
fn leader_series<'a, DB: DrawingBackend + 'a>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    points: impl Iterator<Item = (f64, f64)>,
) -> DrawResult<DB> {
    let (on, off) = (10, 6);
    series(chart, points, BLACK.stroke_width(2), Some((on, off)))?
        .label("leader x0")
        .legend(move |(x, y)| {
            DashedPathElement::new(vec![(x, y), (x + 20, y)], on, off, BLACK.stroke_width(2))
        });
    Ok(())
}

/// Fig. 5: paths in the plane of joints `plane`, the formation at a few instants.
fn paths<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    data: &PlotData,
    plane: Plane,
) -> DrawResult<DB> {
    let Plane(a, b) = plane;
    let agent = |r: usize, i: usize| (data.at(&data.q, r, i, a), data.at(&data.q, r, i, b));
    let leader = |r: usize| (data.leader_at(r, a), data.leader_at(r, b));
    let all = (0..data.rows())
        .flat_map(|r| (0..data.n).map(move |i| agent(r, i)))
        .chain((0..data.rows()).map(leader));
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for (x, y) in all.filter(|p| p.0.is_finite() && p.1.is_finite()) {
        (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
    }
    if !x0.is_finite() {
        (x0, x1, y0, y1) = (-1.0, 1.0, -1.0, 1.0);
    }
    // Equal scales on both axes: a square box around the data.
    let half = 0.5 * (x1 - x0).max(y1 - y0).max(1e-6) * 1.06;
    let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
    let caption = if data.m == 2 && plane == Plane::PAPER {
        format!(
            "{}: paths of the agents and the leader (Fig. 5)",
            data.title
        )
    } else {
        format!(
            "{}: paths of the agents and the leader, joints q{} and q{} (Fig. 5)",
            data.title,
            a + 1,
            b + 1
        )
    };
    let mut chart = ChartBuilder::on(root)
        .caption(&caption, (FAMILY, 26))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(cx - half..cx + half, cy - half..cy + half)?;
    chart
        .configure_mesh()
        .x_desc(format!("q_i,{} (rad)", a + 1))
        .y_desc(format!("q_i,{} (rad)", b + 1))
        .x_label_formatter(&tick_format(cx - half, cx + half))
        .y_label_formatter(&tick_format(cy - half, cy + half))
        .label_style((FAMILY, 15))
        .light_line_style(RGBColor(244, 244, 244))
        .draw()?;
    for i in 0..data.n {
        let style = color(i).mix(0.9).stroke_width(2);
        agent_series(&mut chart, i, (0..data.rows()).map(|r| agent(r, i)), style)?;
        // Where each agent starts.
        if data.rows() > 0 {
            chart.draw_series(std::iter::once(Circle::new(
                agent(0, i),
                4,
                color(i).stroke_width(2),
            )))?;
        }
    }
    leader_series(&mut chart, (0..data.rows()).map(leader))?;
    switch_markers(&mut chart, data, leader)?;
    let font: TextStyle = (FAMILY, 16).into();
    let mut anchors = Vec::new();
    let mut sizes = Vec::new();
    let mut texts = Vec::new();
    for &k in &data.snapshots {
        let mut ring: Vec<(f64, f64)> = (0..data.n).map(|i| agent(k, i)).collect();
        if let Some(&p) = ring.first() {
            ring.push(p);
        }
        series(&mut chart, ring, BLACK.stroke_width(2), None)?;
        chart.draw_series((0..data.n).map(|i| Circle::new(agent(k, i), 5, color(i).filled())))?;
        let l = leader(k);
        chart.draw_series(std::iter::once(Cross::new(l, 6, BLACK.stroke_width(2))))?;
        let text = format!("t = {:.1} s", data.t[k]);
        sizes.push(root.estimate_text_size(&text, &font)?);
        anchors.push(chart.backend_coord(&l));
        texts.push(text);
    }
    // The labels up and to the right of the leader's cross, as far as the paper's figure
    // has them; moved where they would overlap (a leader back where it was), or left out.
    let (origin, shifted) = (
        chart.backend_coord(&(cx, cy)),
        chart.backend_coord(&(cx + 0.04 * half, cy + 0.09 * half)),
    );
    let offset = (shifted.0 - origin.0, shifted.1 - origin.1);
    let (xs, ys) = chart.plotting_area().get_pixel_range();
    let base = root.get_base_pixel();
    for (text, place) in texts
        .iter()
        .zip(place_labels(&anchors, &sizes, offset, xs, ys))
    {
        if let Some(b) = place {
            root.draw(&Text::new(
                text.as_str(),
                (b.x - base.0, b.y - base.1),
                font.clone(),
            ))?;
        }
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .label_font((FAMILY, 14))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()?;
    Ok(())
}

/// Fig. 5 for arms with one joint: q_i,1 and x0 against time, the formation (the agents'
/// positions, joined) at the same instants as in the plane.
fn paths_in_time<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    data: &PlotData,
) -> DrawResult<DB> {
    let (t0, t1) = data.t_range();
    let (lo, hi) = padded_range(data, &data.q, 0, 0);
    let (lo, hi) = padded(
        lo.min(extremes((0..data.rows()).map(|r| data.leader_at(r, 0))).0),
        hi.max(extremes((0..data.rows()).map(|r| data.leader_at(r, 0))).1),
    );
    let caption = format!(
        "{}: paths of the agents and the leader, joint q1 against time (Fig. 5)",
        data.title
    );
    let mut chart = ChartBuilder::on(root)
        .caption(&caption, (FAMILY, 26))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(t0..t1, lo..hi)?;
    chart
        .configure_mesh()
        .x_desc("t (s)")
        .y_desc("q_i,1 (rad)")
        .x_label_formatter(&tick_format(t0, t1))
        .y_label_formatter(&tick_format(lo, hi))
        .label_style((FAMILY, 15))
        .light_line_style(RGBColor(244, 244, 244))
        .draw()?;
    switch_lines(&mut chart, data, lo, hi, true)?;
    let agent = |r: usize, i: usize| (data.t[r], data.at(&data.q, r, i, 0));
    for i in 0..data.n {
        let style = color(i).mix(0.9).stroke_width(2);
        agent_series(&mut chart, i, (0..data.rows()).map(|r| agent(r, i)), style)?;
    }
    leader_series(
        &mut chart,
        (0..data.rows()).map(|r| (data.t[r], data.leader_at(r, 0))),
    )?;
    for &k in &data.snapshots {
        let (a, b) = extremes((0..data.n).map(|i| data.at(&data.q, k, i, 0)));
        if a.is_finite() {
            series(
                &mut chart,
                [(data.t[k], a), (data.t[k], b)],
                BLACK.stroke_width(2),
                None,
            )?;
        }
        chart.draw_series((0..data.n).map(|i| Circle::new(agent(k, i), 5, color(i).filled())))?;
        let l = (data.t[k], data.leader_at(k, 0));
        chart.draw_series(std::iter::once(Cross::new(l, 6, BLACK.stroke_width(2))))?;
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .label_font((FAMILY, 14))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()?;
    Ok(())
}

/// The five errors against time, log scale, with the tolerances dotted.
fn errors<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, data: &PlotData) -> DrawResult<DB> {
    let (t0, t1) = data.t_range();
    let positive = data
        .errors
        .iter()
        .flat_map(|e| e.iter().copied())
        .filter(|&x| x > 0.0 && x.is_finite());
    let (lo, hi) = extremes(positive);
    let (lo, hi) = if lo.is_finite() {
        (lo, hi)
    } else {
        (1e-6, 1.0)
    };
    let tol_lo = data
        .tolerances
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);
    let floor = 10f64.powf(lo.max(1e-14).log10().floor()).min(tol_lo / 10.0);
    let ceil = 10f64.powf(hi.log10().ceil()).max(floor * 100.0);
    let caption = format!(
        "{}: errors (docs/model.md#errors-and-settle-times), log scale",
        data.title
    );
    let mut chart = ChartBuilder::on(root)
        .caption(&caption, (FAMILY, 26))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(80)
        .build_cartesian_2d(t0..t1, (floor..ceil).log_scale())?;
    chart
        .configure_mesh()
        .x_desc("t (s)")
        .y_desc("error")
        .x_label_formatter(&tick_format(t0, t1))
        .y_label_formatter(&|y| format!("{y:.0e}"))
        .label_style((FAMILY, 15))
        .light_line_style(RGBColor(244, 244, 244))
        .draw()?;
    switch_lines(&mut chart, data, floor, ceil, true)?;
    let symbols = [
        "e_F formation",
        "e_C centroid",
        "e_V velocity",
        "e_A estimator",
        "e_Q tracking",
    ];
    for m in Metric::ALL {
        let c = color(m as usize);
        let pts = data
            .t
            .iter()
            .zip(&data.errors)
            .map(|(&t, e)| (t, e[m as usize].max(floor)));
        series(&mut chart, pts, c.stroke_width(2), None)?
            .label(symbols[m as usize])
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
    }
    let mut tols: Vec<f64> = data.tolerances.to_vec();
    tols.sort_by(f64::total_cmp);
    tols.dedup();
    for tol in tols {
        series(
            &mut chart,
            [(t0, tol), (t1, tol)],
            BLACK.stroke_width(1),
            Some((3, 5)),
        )?
        .label(format!("tolerance {tol}"))
        .legend(|(x, y)| {
            DashedPathElement::new(vec![(x, y), (x + 20, y)], 3, 5, BLACK.stroke_width(1))
        });
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .label_font((FAMILY, 15))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A leader moving along (t, 2t, 3t, …) and a formation that puts agent i at i/10 on
    /// every joint.
    struct Fake {
        n: usize,
        m: usize,
    }

    impl Reference for Fake {
        fn formation_at(&self, _t: f64, out: &mut [f64]) {
            for (k, x) in out.iter_mut().enumerate() {
                *x = (k / self.m) as f64 / 10.0;
            }
            assert_eq!(out.len(), self.n * self.m);
        }
        fn leader_at(&self, t: f64) -> LeaderValues {
            let v = |f: &dyn Fn(f64) -> f64| (0..self.m).map(|j| f((j + 1) as f64)).collect();
            LeaderValues {
                position: v(&|c| c * t),
                velocity: v(&|c| c),
                acceleration: v(&|_| 0.0),
                jerk: v(&|_| 0.0),
                torque: None,
            }
        }
    }

    /// A recorded run of n agents with m joints at the instants `t`: at sample s, agent i's
    /// joint j at `state(s, i, j)` (position, velocity), metric e at `error(s, e)`.
    fn record(
        n: usize,
        m: usize,
        t: impl IntoIterator<Item = f64>,
        state: impl Fn(usize, usize, usize) -> (f64, f64),
        error: impl Fn(usize, usize) -> f64,
    ) -> Trajectory {
        let mut traj = Trajectory {
            agents: n,
            joints: m,
            ..Trajectory::default()
        };
        for (s, t) in t.into_iter().enumerate() {
            for i in 0..n {
                for j in 0..m {
                    let (q, qd) = state(s, i, j);
                    traj.q.push(q);
                    traj.qd.push(qd);
                    traj.a.push(0.0);
                    traj.tau.push(0.0);
                }
            }
            traj.k.push(s as u64);
            traj.t.push(t);
            for (e, buf) in traj.errors.iter_mut().enumerate() {
                buf.push(error(s, e));
            }
        }
        traj
    }

    /// A recorded run of n agents with m joints that converges onto the fake's reference,
    /// sampled every 0.1 s for 4 s.
    fn synthetic(n: usize, m: usize) -> (Trajectory, Fake, Scene) {
        let fake = Fake { n, m };
        let time = |s: usize| 0.1 * s as f64;
        let decay = |s: usize| (-2.0 * time(s)).exp();
        let offset = |i: usize, j: usize| 0.3 * ((i + 2 * j) as f64).sin();
        let state = |s: usize, i: usize, j: usize| {
            let mut eta = vec![0.0; n * m];
            fake.formation_at(time(s), &mut eta);
            let x0 = fake.leader_at(time(s));
            (
                x0.position[j] + eta[i * m + j] + offset(i, j) * decay(s),
                x0.velocity[j] - 2.0 * offset(i, j) * decay(s),
            )
        };
        let traj = record(n, m, (0..41).map(time), state, |s, e| {
            (e + 1) as f64 * decay(s)
        });
        let scene = Scene {
            title: format!("synthetic {n} × {m}"),
            tolerances: [1e-3; 5],
            intervals: vec![(0.0, 2.0), (2.0, 4.0)],
            graph_switches: vec![3.0],
        };
        (traj, fake, scene)
    }

    /// A PNG file's RGB pixels, width and height.
    fn png_rgb(path: &Path) -> (Vec<u8>, u32, u32) {
        let decoder = png::Decoder::new(std::fs::File::open(path).unwrap());
        let mut reader = decoder.read_info().unwrap();
        let mut buf = vec![0; reader.output_buffer_size()];
        let frame = reader.next_frame(&mut buf).unwrap();
        assert_eq!(frame.color_type, png::ColorType::Rgb);
        buf.truncate(frame.buffer_size());
        (buf, frame.width, frame.height)
    }

    /// The width and height of a PNG file, decoded.
    fn png_size(path: &Path) -> (u32, u32) {
        let (_, w, h) = png_rgb(path);
        (w, h)
    }

    /// Draws the figures of a run into a new directory.
    fn draw_run(
        traj: &Trajectory,
        reference: &impl Reference,
        scene: &Scene,
        paths: Paths,
    ) -> tempfile::TempDir {
        let rows: Vec<usize> = (0..traj.len()).collect();
        let data = PlotData::new(scene, reference, traj, &rows);
        let dir = tempfile::tempdir().unwrap();
        write_figures(dir.path(), &data, paths).unwrap();
        dir
    }

    /// Draws the figures of the synthetic run into a new directory.
    fn draw(n: usize, m: usize, paths: Paths) -> tempfile::TempDir {
        let (traj, fake, scene) = synthetic(n, m);
        draw_run(&traj, &fake, &scene, paths)
    }

    /// A leader that stands still at the origin, no formation offsets.
    struct Still {
        m: usize,
    }

    impl Reference for Still {
        fn formation_at(&self, _t: f64, out: &mut [f64]) {
            out.fill(0.0);
        }
        fn leader_at(&self, _t: f64) -> LeaderValues {
            let zero = vec![0.0; self.m];
            LeaderValues {
                position: zero.clone(),
                velocity: zero.clone(),
                acceleration: zero.clone(),
                jerk: zero,
                torque: None,
            }
        }
    }

    /// A run of `samples` samples 0.01 s apart around a leader standing still, every joint
    /// of every agent at `q(s, i, j)` (position and velocity), with dwell intervals [0, 1),
    /// [1, 2), [2, 3) and a graph switch at 1.5 s.
    fn still_run(
        n: usize,
        m: usize,
        samples: usize,
        q: impl Fn(usize, usize, usize) -> f64,
    ) -> (Trajectory, Still, Scene) {
        let times = (0..samples).map(|s| 0.01 * s as f64);
        let traj = record(n, m, times, |s, i, j| (q(s, i, j), q(s, i, j)), |_, _| 1e-3);
        let scene = Scene {
            title: format!("still {n} × {m}"),
            tolerances: [1e-3; 5],
            intervals: vec![(0.0, 1.0), (1.0, 2.0), (2.0, 3.0)],
            graph_switches: vec![1.5],
        };
        (traj, Still { m }, scene)
    }

    /// A pseudo-random value in [-1, 1) from a seed (splitmix64).
    fn noise(seed: u64) -> f64 {
        let mut z = seed.wrapping_add(0x9E37_79B9_7F4A_7C15);
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }

    #[test]
    fn tiny_tracking_errors_get_readable_ticks() {
        // Tracking errors of ±2·10⁻⁵ (a URDF team's zoom): plotters printed 0.0 and -0.0.
        let (traj, still, scene) = still_run(3, 2, 300, |s, i, j| {
            2e-5 * ((s as f64 * 0.05 + i as f64 + j as f64).sin())
        });
        let dir = draw_run(&traj, &still, &scene, Paths::Plane(Plane::PAPER));
        for stem in ["fig3-tracking", "fig3-tracking-zoom"] {
            let svg = std::fs::read_to_string(dir.path().join(format!("{stem}.svg"))).unwrap();
            let labels: Vec<&str> = svg.lines().map(str::trim).collect();
            for bad in ["-0.0", "-0", "0.00002", "0.00001"] {
                assert!(!labels.contains(&bad), "{stem}: a tick label {bad}");
            }
            assert!(labels.contains(&"1.0×10⁻⁵"), "{stem}");
            assert!(labels.contains(&"-1.0×10⁻⁵"), "{stem}");
            assert!(labels.contains(&"0"), "{stem}");
        }
    }

    #[test]
    fn chattering_curves_stay_in_their_panels() {
        // Errors that jump at every sample, as a URDF team's at 10⁻⁵: every fold is sharp.
        let (traj, still, scene) = still_run(4, 2, 1500, |s, i, j| {
            1e-5 * noise((s * 8 + i * 2 + j) as u64)
        });
        let dir = draw_run(&traj, &still, &scene, Paths::Plane(Plane::PAPER));
        let (rgb, w, h) = png_rgb(&dir.path().join("fig3-tracking-zoom.png"));
        let (w, h) = (w as usize, h as usize);
        let agent_colour = |x: usize, y: usize| {
            let k = (y * w + x) * 3;
            (0..4).any(|i| {
                let c = color(i);
                rgb[k..k + 3] == [c.0, c.1, c.2]
            })
        };
        // The title's band, and the gutter between the columns of panels (the right
        // panels' tick labels), hold no curve.
        for y in 0..h {
            let xs: Box<dyn Iterator<Item = usize>> = if y < 40 {
                Box::new(0..w)
            } else {
                Box::new(w / 2 - 8..w / 2 + 80)
            };
            for x in xs {
                assert!(!agent_colour(x, y), "a curve at ({x}, {y})");
            }
        }
    }

    #[test]
    fn graph_and_formation_switches_are_told_apart() {
        let (traj, still, scene) =
            still_run(3, 2, 300, |s, i, _| 0.1 * (s as f64 * 0.01 + i as f64));
        for paths in [Paths::Plane(Plane::PAPER), Paths::Time] {
            let dir = draw_run(&traj, &still, &scene, paths);
            for stem in ["fig3-tracking", "fig5-paths", "errors"] {
                let svg = std::fs::read_to_string(dir.path().join(format!("{stem}.svg"))).unwrap();
                let lines: Vec<&str> = svg.lines().map(str::trim).collect();
                for entry in ["formation switch", "graph switch"] {
                    assert_eq!(
                        lines.iter().filter(|l| **l == entry).count(),
                        1,
                        "{stem} ({paths:?}): legend entry {entry}"
                    );
                }
                // Drawn in their own colours (lines, or the markers on the leader's path),
                // not in one shared style.
                let (formation, graph) = (FORMATION_SWITCH.colour, GRAPH_SWITCH.colour);
                assert_ne!(formation, graph);
                for c in [formation, graph] {
                    let colour = format!("=\"#{:02X}{:02X}{:02X}\"", c.0, c.1, c.2);
                    assert!(svg.contains(&colour), "{stem} ({paths:?}): {colour}");
                }
            }
        }
    }

    #[test]
    fn snapshot_labels_do_not_overlap() {
        // The leader stands still: every snapshot's label wants the same place.
        let (traj, still, scene) = still_run(4, 2, 300, |s, i, j| {
            0.2 * (i as f64 + j as f64) * (-(s as f64) * 0.01).exp()
        });
        let dir = draw_run(&traj, &still, &scene, Paths::Plane(Plane::PAPER));
        let svg = std::fs::read_to_string(dir.path().join("fig5-paths.svg")).unwrap();
        let lines: Vec<&str> = svg.lines().collect();
        let attr = |line: &str, name: &str| -> f64 {
            let from = line.find(&format!(" {name}=\"")).unwrap() + name.len() + 3;
            line[from..].split('"').next().unwrap().parse().unwrap()
        };
        // (x, y, width, height): each label's top-left corner, its width some 0.6 em a
        // character, its height the font's size.
        let boxes: Vec<(f64, f64, f64, f64)> = lines
            .windows(2)
            .filter(|w| w[1].trim().starts_with("t = "))
            .map(|w| {
                let em = attr(w[0], "font-size");
                let chars = w[1].trim().chars().count() as f64;
                (attr(w[0], "x"), attr(w[0], "y"), 0.6 * em * chars, em)
            })
            .collect();
        assert_eq!(boxes.len(), 3, "{boxes:?}");
        for (k, a) in boxes.iter().enumerate() {
            for b in &boxes[k + 1..] {
                let apart =
                    a.0 + a.2 <= b.0 || b.0 + b.2 <= a.0 || a.1 + a.3 <= b.1 || b.1 + b.3 <= a.1;
                assert!(apart, "labels at {a:?} and {b:?} overlap");
            }
        }
    }

    #[test]
    fn q_bar_subtracts_the_formation_and_the_leader() {
        let (traj, fake, scene) = synthetic(3, 3);
        let rows: Vec<usize> = (0..traj.len()).collect();
        let data = PlotData::new(&scene, &fake, &traj, &rows);
        let (r, i, j) = (10, 2, 1);
        let decay = (-2.0f64 * 1.0).exp();
        let offset = 0.3 * ((i + 2 * j) as f64).sin();
        assert!((data.at(&data.qbar, r, i, j) - offset * decay).abs() < 1e-12);
        assert!((data.at(&data.qbar_dot, r, i, j) + 2.0 * offset * decay).abs() < 1e-12);
        assert_eq!(data.switches, vec![2.0, 3.0]);
        assert_eq!(data.snapshots.len(), 2);
    }

    #[test]
    fn one_row_of_panels_per_joint() {
        for m in [1, 3, 6] {
            let paths = Paths::of(None, m).unwrap();
            let dir = draw(3, m, paths);
            let height = 50 + 450 * m as u32;
            for stem in ["fig3-tracking", "fig3-tracking-zoom"] {
                assert_eq!(
                    png_size(&dir.path().join(format!("{stem}.png"))),
                    (1400, height),
                    "{stem}, m = {m}"
                );
                let svg = std::fs::read_to_string(dir.path().join(format!("{stem}.svg"))).unwrap();
                for j in 1..=m {
                    for title in [
                        format!("joint {j}: q_i − η_i − x0 (rad)"),
                        format!("joint {j}: dq_i/dt − v0 (rad/s)"),
                    ] {
                        assert_eq!(svg.matches(&title).count(), 1, "{stem}, m = {m}: {title}");
                    }
                }
                assert!(!svg.contains(&format!("joint {}:", m + 1)));
                assert!(svg.contains("left q_i − η_i − x0, right dq_i/dt − v0"));
            }
            assert_eq!(png_size(&dir.path().join("errors.png")), (1200, 700));
        }
    }

    #[test]
    fn the_paper_s_two_joints_keep_its_arrangement() {
        let dir = draw(4, 2, Paths::Plane(Plane::PAPER));
        assert_eq!(png_size(&dir.path().join("fig3-tracking.png")), (1400, 900));
        assert_eq!(png_size(&dir.path().join("fig5-paths.png")), (1000, 1000));
        let svg = std::fs::read_to_string(dir.path().join("fig3-tracking.svg")).unwrap();
        assert!(svg.contains("top q_i − η_i − x0, bottom dq_i/dt − v0"));
        let svg = std::fs::read_to_string(dir.path().join("fig5-paths.svg")).unwrap();
        assert!(svg.contains("paths of the agents and the leader (Fig. 5)"));
        assert!(svg.contains("q_i,1 (rad)") && svg.contains("q_i,2 (rad)"));
    }

    #[test]
    fn paths_in_the_chosen_plane_or_against_time() {
        let dir = draw(3, 6, Paths::of(Some(Plane(2, 5)), 6).unwrap());
        assert_eq!(png_size(&dir.path().join("fig5-paths.png")), (1000, 1000));
        let svg = std::fs::read_to_string(dir.path().join("fig5-paths.svg")).unwrap();
        assert!(
            svg.contains("q_i,3 (rad)") && svg.contains("q_i,6 (rad)"),
            "{svg}"
        );
        assert!(svg.contains("joints q3 and q6"));

        let dir = draw(3, 1, Paths::of(None, 1).unwrap());
        assert_eq!(png_size(&dir.path().join("fig5-paths.png")), (1400, 700));
        let svg = std::fs::read_to_string(dir.path().join("fig5-paths.svg")).unwrap();
        assert!(svg.contains("q_i,1 (rad)") && svg.contains("t (s)"));
    }

    #[test]
    fn plane_is_parsed_and_checked_against_m() {
        assert_eq!(Plane::parse("0,1"), Ok(Plane(0, 1)));
        assert_eq!(Plane::parse(" 4 , 2"), Ok(Plane(4, 2)));
        for bad in ["", "1", "1,1", "a,b", "-1,0", "0,1,2"] {
            assert!(Plane::parse(bad).is_err(), "{bad}");
        }
        assert_eq!(Paths::of(None, 2).ok(), Some(Paths::Plane(Plane::PAPER)));
        assert_eq!(Paths::of(None, 7).ok(), Some(Paths::Plane(Plane::PAPER)));
        assert_eq!(Paths::of(None, 1).ok(), Some(Paths::Time));
        assert_eq!(
            Paths::of(Some(Plane(5, 2)), 6).ok(),
            Some(Paths::Plane(Plane(5, 2)))
        );
        assert_eq!(
            Paths::of(Some(Plane(0, 5)), 3).unwrap_err().0,
            "--plane 0,5: the scenario's arms have 3 joints (0..3)"
        );
        assert_eq!(
            Paths::of(Some(Plane(0, 1)), 1).unwrap_err().0,
            "--plane 0,1: the scenario's arms have 1 joint (0..1)"
        );
    }
}
