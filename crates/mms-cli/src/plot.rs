//! The paper's figures for one run, each as SVG and PNG (plotters, with an embedded DejaVu
//! Sans so no system font is needed):
//! - `fig3-tracking`: every component of q̄_i = q_i − η_i − x0 and q̄̇_i = q̇_i − v0 against
//!   time, one panel per component, switching instants dashed (the paper's Fig. 3), and
//!   `fig3-tracking-zoom`, the same from just before the first switching instant with the y
//!   axis fitted to what follows (the jumps at the switching instants, Remark 5);
//! - `fig5-paths`: the agents' and the leader's paths in the joint plane with the formation
//!   drawn at a few instants (the paper's Fig. 5);
//! - `errors`: the five errors of docs/model.md#errors-and-settle-times against time on a log scale, with the tolerances.

use crate::output::write_atomic;
use anyhow::{Context, Result, anyhow};
use mms_core::Metric;
use mms_experiment::{Experiment, Trajectory};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;
use std::sync::Once;

/// The figures' file stems (each written as .svg and .png).
pub const FIGURES: [&str; 4] = [
    "fig3-tracking",
    "fig3-tracking-zoom",
    "fig5-paths",
    "errors",
];

static FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");
const FAMILY: &str = "sans-serif";

/// Agent colours (Tableau 10), cycled.
const COLORS: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

fn color(i: usize) -> RGBColor {
    COLORS[i % COLORS.len()]
}

fn register_font() -> Result<()> {
    static ONCE: Once = Once::new();
    let mut result = Ok(());
    ONCE.call_once(|| {
        for style in [
            FontStyle::Normal,
            FontStyle::Bold,
            FontStyle::Italic,
            FontStyle::Oblique,
        ] {
            if plotters::style::register_font(FAMILY, style, FONT).is_err() {
                result = Err(anyhow!("the embedded font cannot be loaded"));
            }
        }
    });
    result
}

/// What the figures need, derived from the recorded rows.
struct PlotData {
    n: usize,
    t: Vec<f64>,
    /// q̄_i per row, agent, component.
    qbar: Vec<Vec<[f64; 2]>>,
    /// q̄̇_i per row, agent, component.
    qbar_dot: Vec<Vec<[f64; 2]>>,
    /// q_i per row.
    q: Vec<Vec<[f64; 2]>>,
    /// x0 per row.
    leader: Vec<[f64; 2]>,
    /// The five errors per row.
    errors: Vec<[f64; 5]>,
    /// Switching instants of the formations and the graph inside the run.
    switches: Vec<f64>,
    /// Instants (row indices) at which fig. 5 draws the formation.
    snapshots: Vec<usize>,
    tolerances: [f64; 5],
    title: String,
}

impl PlotData {
    /// From the samples `rows` of a recorded trajectory (the first two joints: the paper's
    /// plane).
    fn new(experiment: &Experiment, traj: &Trajectory, rows: &[usize]) -> PlotData {
        let scenario = experiment.scenario();
        // A throwaway run answers what the leader and the formation are at any t.
        let sim = experiment.start_run(0, 0);
        let n = traj.agents;
        let m = traj.joints;
        let mut eta = vec![0.0; n * m];
        let mut data = PlotData {
            n,
            t: Vec::with_capacity(rows.len()),
            qbar: Vec::with_capacity(rows.len()),
            qbar_dot: Vec::with_capacity(rows.len()),
            q: Vec::with_capacity(rows.len()),
            leader: Vec::with_capacity(rows.len()),
            errors: Vec::with_capacity(rows.len()),
            switches: Vec::new(),
            snapshots: Vec::new(),
            tolerances: scenario.tolerances(),
            title: scenario.name.clone(),
        };
        let pair = |v: &[f64], i: usize| [v[i * m], v[i * m + 1]];
        for &s in rows {
            let t = traj.t[s];
            sim.formation_at(t, &mut eta);
            let x0 = sim.leader_at(t);
            let (q, qd) = (traj.sample(&traj.q, s), traj.sample(&traj.qd, s));
            let qbar = (0..n)
                .map(|i| {
                    let (qi, ei) = (pair(q, i), pair(&eta, i));
                    [
                        qi[0] - ei[0] - x0.position[0],
                        qi[1] - ei[1] - x0.position[1],
                    ]
                })
                .collect();
            let qbar_dot = (0..n)
                .map(|i| {
                    let v = pair(qd, i);
                    [v[0] - x0.velocity[0], v[1] - x0.velocity[1]]
                })
                .collect();
            data.t.push(t);
            data.qbar.push(qbar);
            data.qbar_dot.push(qbar_dot);
            data.q.push((0..n).map(|i| pair(q, i)).collect());
            data.leader.push([x0.position[0], x0.position[1]]);
            data.errors.push(traj.errors_at(s));
        }
        let end = data.t.last().copied().unwrap_or(0.0);
        let intervals = scenario.dwell_intervals();
        let mut switches: Vec<f64> = intervals.iter().skip(1).map(|iv| iv.start).collect();
        switches.extend(
            scenario
                .graph
                .iter()
                .filter_map(|g| g.until)
                .filter(|&u| u > 0.0 && u < end),
        );
        switches.sort_by(f64::total_cmp);
        switches.dedup();
        data.switches = switches;
        // The formation late in each dwell interval (settled, if it settles).
        for iv in &intervals {
            let at = iv.start + 0.85 * (iv.end - iv.start);
            if let Some(i) = data.t.iter().position(|&t| t >= at) {
                data.snapshots.push(i);
            }
        }
        data
    }

    fn t_range(&self) -> (f64, f64) {
        let t0 = self.t.first().copied().unwrap_or(0.0);
        let t1 = self.t.last().copied().unwrap_or(1.0);
        (t0, if t1 > t0 { t1 } else { t0 + 1.0 })
    }
}

/// The figures of one run into `dir` (which exists).
/// `rows` are the trajectory's samples to draw. The figures are of the paper's plane: the
/// first two joints (m ≥ 2).
pub fn figures(
    dir: &Path,
    experiment: &Experiment,
    traj: &Trajectory,
    rows: &[usize],
) -> Result<()> {
    register_font()?;
    let data = PlotData::new(experiment, traj, rows);
    for (name, figure, size) in [
        (FIGURES[0], Figure::Tracking { zoom: false }, (1400, 900)),
        (FIGURES[1], Figure::Tracking { zoom: true }, (1400, 900)),
        (FIGURES[2], Figure::Paths, (1000, 1000)),
        (FIGURES[3], Figure::Errors, (1200, 700)),
    ] {
        render(dir, name, size, figure, &data).with_context(|| format!("drawing {name}"))?;
    }
    Ok(())
}

#[derive(Clone, Copy, Debug)]
enum Figure {
    Tracking { zoom: bool },
    Paths,
    Errors,
}

type DrawResult<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    figure: Figure,
    data: &PlotData,
) -> DrawResult<DB> {
    root.fill(&WHITE)?;
    match figure {
        Figure::Tracking { zoom } => tracking(root, data, zoom),
        Figure::Paths => paths(root, data),
        Figure::Errors => errors(root, data),
    }
}

/// `dir/name.svg` and `dir/name.png`, each written whole or not at all.
fn render(dir: &Path, name: &str, size: (u32, u32), figure: Figure, data: &PlotData) -> Result<()> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        draw(&root, figure, data).map_err(|e| anyhow!("{e}"))?;
        root.present().map_err(|e| anyhow!("{e}"))?;
    }
    write_atomic(&dir.join(format!("{name}.svg")), |w| {
        Ok(w.write_all(svg.as_bytes())?)
    })?;

    // The bitmap backend picks its encoder by extension: draw into a hidden .png, rename.
    let tmp = dir.join(format!(".{name}.{}.tmp.png", std::process::id()));
    let drawn = (|| -> Result<()> {
        let root = BitMapBackend::new(&tmp, size).into_drawing_area();
        draw(&root, figure, data).map_err(|e| anyhow!("{e}"))?;
        root.present().map_err(|e| anyhow!("{e}"))?;
        Ok(())
    })();
    let target = dir.join(format!("{name}.png"));
    let done = drawn.and_then(|()| {
        std::fs::rename(&tmp, &target).with_context(|| format!("writing {}", target.display()))
    });
    if done.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    done
}

/// [lo, hi] padded by 5 %, never empty.
fn padded(lo: f64, hi: f64) -> (f64, f64) {
    if !(lo.is_finite() && hi.is_finite()) {
        return (-1.0, 1.0);
    }
    let span = (hi - lo).max(1e-9 * hi.abs().max(1.0));
    (lo - 0.05 * span, hi + 0.05 * span)
}

fn extremes(values: impl Iterator<Item = f64>) -> (f64, f64) {
    values
        .filter(|x| x.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
            (lo.min(x), hi.max(x))
        })
}

/// Fig. 3: panels q̄_i,1 … q̄_i,m (top) and q̄̇_i,1 … q̄̇_i,m (bottom).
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
    let caption = if zoom {
        format!(
            "{}: tracking errors from t = {from:.1} s on, top q_i − η_i − x0, bottom dq_i/dt − v0 (Fig. 3, zoomed)",
            data.title
        )
    } else {
        format!(
            "{}: tracking errors, top q_i − η_i − x0, bottom dq_i/dt − v0 (Fig. 3)",
            data.title
        )
    };
    let body = root.titled(&caption, (FAMILY, 26))?;
    let panels = body.split_evenly((2, 2));
    let first = data.t.iter().position(|&t| t >= from).unwrap_or(0);
    for (p, panel) in panels.iter().enumerate() {
        let (series, comp) = (p / 2, p % 2);
        let source = if series == 0 {
            &data.qbar
        } else {
            &data.qbar_dot
        };
        let (lo, hi) = padded_range(source, comp, first);
        let label = if series == 0 {
            format!("joint {}: q_i − η_i − x0 (rad)", comp + 1)
        } else {
            format!("joint {}: dq_i/dt − v0 (rad/s)", comp + 1)
        };
        let mut chart = ChartBuilder::on(panel)
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .caption(&label, (FAMILY, 20))
            .build_cartesian_2d(data.t[first].min(t1)..t1, lo..hi)?;
        chart
            .configure_mesh()
            .x_desc("t (s)")
            .label_style((FAMILY, 14))
            .light_line_style(RGBColor(244, 244, 244))
            .draw()?;
        switch_lines(&mut chart, &data.switches, lo, hi)?;
        for i in 0..data.n {
            let pts = data.t[first..]
                .iter()
                .zip(&source[first..])
                .map(|(&t, row)| (t, row[i][comp]));
            chart
                .draw_series(LineSeries::new(pts, color(i).stroke_width(2)))?
                .label(format!("agent {i}"))
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], color(i).stroke_width(2))
                });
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

/// The y range of component `comp` of `source` from row `first` on.
fn padded_range(source: &[Vec<[f64; 2]>], comp: usize, first: usize) -> (f64, f64) {
    let (lo, hi) = extremes(
        source[first..]
            .iter()
            .flat_map(|row| row.iter().map(move |v| v[comp])),
    );
    padded(lo, hi)
}

/// Dashed vertical lines at the switching instants.
fn switch_lines<DB: DrawingBackend, X, Y>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<X, Y>>,
    switches: &[f64],
    lo: Y::ValueType,
    hi: Y::ValueType,
) -> DrawResult<DB>
where
    X: Ranged<ValueType = f64>,
    Y: Ranged,
    Y::ValueType: Clone + 'static,
{
    for &s in switches {
        chart.draw_series(DashedLineSeries::new(
            [(s, lo.clone()), (s, hi.clone())],
            8,
            6,
            BLACK.mix(0.6).stroke_width(1),
        ))?;
    }
    Ok(())
}

/// Fig. 5: paths in the plane, the formation at a few instants.
fn paths<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, data: &PlotData) -> DrawResult<DB> {
    let all = data
        .q
        .iter()
        .flat_map(|row| row.iter().copied())
        .chain(data.leader.iter().copied());
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for [x, y] in all.filter(|p| p[0].is_finite() && p[1].is_finite()) {
        (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
    }
    if !x0.is_finite() {
        (x0, x1, y0, y1) = (-1.0, 1.0, -1.0, 1.0);
    }
    // Equal scales on both axes: a square box around the data.
    let half = 0.5 * (x1 - x0).max(y1 - y0).max(1e-6) * 1.06;
    let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
    let caption = format!(
        "{}: paths of the agents and the leader (Fig. 5)",
        data.title
    );
    let mut chart = ChartBuilder::on(root)
        .caption(&caption, (FAMILY, 26))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(cx - half..cx + half, cy - half..cy + half)?;
    chart
        .configure_mesh()
        .x_desc("q_i,1 (rad)")
        .y_desc("q_i,2 (rad)")
        .label_style((FAMILY, 15))
        .light_line_style(RGBColor(244, 244, 244))
        .draw()?;
    for i in 0..data.n {
        chart
            .draw_series(LineSeries::new(
                data.q.iter().map(|row| (row[i][0], row[i][1])),
                color(i).mix(0.9).stroke_width(2),
            ))?
            .label(format!("agent {i}"))
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], color(i).stroke_width(2))
            });
        // Where each agent starts.
        if let Some(first) = data.q.first() {
            chart.draw_series(std::iter::once(Circle::new(
                (first[i][0], first[i][1]),
                4,
                color(i).stroke_width(2),
            )))?;
        }
    }
    chart
        .draw_series(DashedLineSeries::new(
            data.leader.iter().map(|p| (p[0], p[1])),
            10,
            6,
            BLACK.stroke_width(2),
        ))?
        .label("leader x0")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(2)));
    for &k in &data.snapshots {
        let row = &data.q[k];
        let mut ring: Vec<(f64, f64)> = row.iter().map(|p| (p[0], p[1])).collect();
        if let Some(&p) = ring.first() {
            ring.push(p);
        }
        chart.draw_series(std::iter::once(PathElement::new(
            ring,
            BLACK.stroke_width(2),
        )))?;
        chart.draw_series(
            row.iter()
                .enumerate()
                .map(|(i, p)| Circle::new((p[0], p[1]), 5, color(i).filled())),
        )?;
        let l = data.leader[k];
        chart.draw_series(std::iter::once(Cross::new(
            (l[0], l[1]),
            6,
            BLACK.stroke_width(2),
        )))?;
        chart.draw_series(std::iter::once(Text::new(
            format!("t = {:.1} s", data.t[k]),
            (l[0] + 0.04 * half, l[1] + 0.09 * half),
            (FAMILY, 16),
        )))?;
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
        .y_label_formatter(&|y| format!("{y:.0e}"))
        .label_style((FAMILY, 15))
        .light_line_style(RGBColor(244, 244, 244))
        .draw()?;
    switch_lines(&mut chart, &data.switches, floor, ceil)?;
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
        chart
            .draw_series(LineSeries::new(pts, c.stroke_width(2)))?
            .label(symbols[m as usize])
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
    }
    let mut tols: Vec<f64> = data.tolerances.to_vec();
    tols.sort_by(f64::total_cmp);
    tols.dedup();
    for tol in tols {
        chart
            .draw_series(DashedLineSeries::new(
                [(t0, tol), (t1, tol)],
                3,
                5,
                BLACK.stroke_width(1),
            ))?
            .label(format!("tolerance {tol}"))
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(1)));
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
