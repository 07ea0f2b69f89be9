//! The grid's heat map: one statistic per cell over one or two axes (the first down, the
//! second across), the value written in every cell with how many of its runs settled under it
//! (`4/20 settled`; for the effort, how many did not diverge: `20/20 runs`), a colour bar
//! (viridis; logarithmic where the values are positive and span two decades or more, such as
//! ultimate bounds), cells without a value (not settled: a median once half the runs did not
//! settle, a min once none did; for the effort, every run diverged) grey and marked "none".
//! SVG or PNG by the file's extension.

use crate::exit_codes::BadInput;
use crate::plot::{Draw, DrawResult, write_png, write_svg};
use anyhow::Result;
use mms_draw::{FAMILY, register_font};
use mms_experiment::{Axis, show_value};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;

/// The file format, by extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// `.svg`.
    Svg,
    /// `.png`.
    Png,
}

impl Format {
    /// The format of `path`'s extension (`.svg` or `.png`, any case).
    pub fn of(path: &Path) -> Result<Format, BadInput> {
        let ext = path.extension().map(|e| e.to_string_lossy().to_lowercase());
        match ext.as_deref() {
            Some("svg") => Ok(Format::Svg),
            Some("png") => Ok(Format::Png),
            _ => Err(BadInput(format!(
                "--heatmap-out {}: expected a .svg or .png file",
                path.display()
            ))),
        }
    }
}

/// What the heat map shows.
#[derive(Debug)]
pub struct Heatmap<'a> {
    /// The title.
    pub title: &'a str,
    /// The grid's axes (one or two).
    pub axes: &'a [Axis],
    /// One value per cell, row-major.
    pub values: &'a [Option<f64>],
    /// Per cell, row-major: how many runs the value is over (settled in the metric, or did
    /// not diverge, as `basis` says), of how many.
    pub settled: &'a [(usize, u64)],
    /// The values are those counts themselves (`METRIC.settled`, `effort.runs`): a cell
    /// shows `k/N`, without a second line.
    pub counts: bool,
    /// What the counts count: `"settled"` (a metric's statistics are over the runs that
    /// settled) or `"runs"` (the effort's, over the runs that did not diverge).
    pub basis: &'a str,
    /// The colour bar's label.
    pub label: &'a str,
}

/// How values map to colours.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Scale {
    /// Linear over [lo, hi].
    Linear(f64, f64),
    /// Linear in log10 over [lo, hi] (both > 0).
    Log(f64, f64),
}

impl Scale {
    /// Where `x` lies, 0 at the low end and 1 at the high end.
    fn position(self, x: f64) -> f64 {
        match self {
            Scale::Linear(lo, hi) => (x - lo) / (hi - lo),
            Scale::Log(lo, hi) => (x.log10() - lo.log10()) / (hi.log10() - lo.log10()),
        }
    }

    /// The value at position `p` ∈ [0, 1].
    fn value(self, p: f64) -> f64 {
        match self {
            Scale::Linear(lo, hi) => lo + (hi - lo) * p,
            Scale::Log(lo, hi) => 10f64.powf(lo.log10() + (hi.log10() - lo.log10()) * p),
        }
    }
}

/// Values spanning at least this ratio (two decades), all positive, get a log scale.
const LOG_SPAN: f64 = 100.0;

const CELL_W: i32 = 120;
const CELL_H: i32 = 64;
const LEFT: i32 = 190;
const TOP: i32 = 70;
const BOTTOM: i32 = 90;
const BAR: i32 = 190;
const MISSING: RGBColor = RGBColor(215, 215, 215);
const GREY: RGBColor = RGBColor(90, 90, 90);

impl Heatmap<'_> {
    /// (rows, columns): the first axis down, the second across; one axis is one row.
    fn dims(&self) -> (usize, usize) {
        match self.axes {
            [only] => (1, only.values.len()),
            [rows, cols, ..] => (rows.values.len(), cols.values.len()),
            [] => (0, 0),
        }
    }

    fn size(&self) -> (u32, u32) {
        let (rows, cols) = self.dims();
        let title = 10 * self.title.chars().count() as i32 + 40;
        let w = (LEFT + CELL_W * cols as i32 + BAR).max(title);
        let h = TOP + CELL_H * rows as i32 + BOTTOM;
        (w.max(560) as u32, h.max(260) as u32)
    }

    /// The colour scale over the values (a width-1 range around a single value); log10 where
    /// they are positive and span [`LOG_SPAN`] or more.
    fn scale(&self) -> Option<Scale> {
        let present = self.values.iter().flatten().copied();
        let (lo, hi) = present.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
            (lo.min(x), hi.max(x))
        });
        if !lo.is_finite() {
            return None;
        }
        Some(if !self.counts && lo > 0.0 && hi >= LOG_SPAN * lo {
            Scale::Log(lo, hi)
        } else if hi > lo {
            Scale::Linear(lo, hi)
        } else {
            Scale::Linear(lo - 0.5, hi + 0.5)
        })
    }

    /// The text in cell `i` without a value: `none`, then how many runs settled (a median is
    /// not settled once half the runs did not) or, for the effort, did not diverge.
    fn missing_text(&self, i: usize) -> (String, Option<String>) {
        let (settled, runs) = self.settled.get(i).copied().unwrap_or((0, 0));
        (
            "none".to_owned(),
            Some(format!("{settled}/{runs} {}", self.basis)),
        )
    }

    /// The text in cell `i`: the value (`k/N` for counts), then the settled fraction.
    fn cell_text(&self, i: usize, value: f64) -> (String, Option<String>) {
        let (settled, runs) = self.settled.get(i).copied().unwrap_or((0, 0));
        if self.counts {
            (format!("{settled}/{runs}"), None)
        } else {
            (
                number(value),
                Some(format!("{settled}/{runs} {}", self.basis)),
            )
        }
    }
}

/// A value in a cell or on the colour bar: integers as integers, otherwise 2 decimals from
/// 1 to 100 (settle times to the period), 3 significant digits below, none above.
fn number(x: f64) -> String {
    let a = x.abs();
    if (x == x.trunc() && a < 1e6) || (100.0..1e6).contains(&a) {
        format!("{x:.0}")
    } else if (1.0..100.0).contains(&a) {
        format!("{x:.2}")
    } else if (1e-2..1.0).contains(&a) {
        let digits = (2 - a.log10().floor() as i32).clamp(0, 4) as usize;
        format!("{x:.digits$}")
    } else {
        format!("{x:.2e}")
    }
}

/// Viridis at h ∈ [0, 1] (nine of its colours, linearly between them).
fn viridis(h: f64) -> RGBColor {
    const STOPS: [(u8, u8, u8); 9] = [
        (68, 1, 84),
        (71, 44, 122),
        (59, 81, 139),
        (44, 113, 142),
        (33, 144, 141),
        (39, 173, 129),
        (92, 200, 99),
        (170, 220, 50),
        (253, 231, 37),
    ];
    let x = if h.is_finite() {
        h.clamp(0.0, 1.0)
    } else {
        0.0
    } * (STOPS.len() - 1) as f64;
    let k = (x.floor() as usize).min(STOPS.len() - 2);
    let t = x - k as f64;
    let mix = |a: u8, b: u8| (f64::from(a) + t * (f64::from(b) - f64::from(a))).round() as u8;
    let (a, b) = (STOPS[k], STOPS[k + 1]);
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

fn text_style(size: u32, h: HPos, v: VPos, color: &'static RGBColor) -> TextStyle<'static> {
    TextStyle::from((FAMILY, size).into_font())
        .pos(Pos::new(h, v))
        .color(color)
}

impl Draw for Heatmap<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        root.fill(&WHITE)?;
        let (width, _) = self.size();
        let (rows, cols) = self.dims();
        let scale = self.scale();
        let colour =
            |x: f64| -> RGBColor { viridis(scale.unwrap_or(Scale::Linear(0.0, 1.0)).position(x)) };
        root.draw(&Text::new(
            self.title.to_owned(),
            (width as i32 / 2, 28),
            text_style(20, HPos::Center, VPos::Center, &BLACK),
        ))?;
        let (row_axis, col_axis) = match self.axes {
            [only] => (None, only),
            [rows, cols, ..] => (Some(rows), cols),
            [] => return Ok(()),
        };
        for r in 0..rows {
            for c in 0..cols {
                let x0 = LEFT + CELL_W * c as i32;
                let y0 = TOP + CELL_H * r as i32;
                let value = self.values.get(r * cols + c).copied().flatten();
                let fill = value.map_or(MISSING, colour);
                root.draw(&Rectangle::new(
                    [(x0, y0), (x0 + CELL_W, y0 + CELL_H)],
                    fill.filled(),
                ))?;
                root.draw(&Rectangle::new(
                    [(x0, y0), (x0 + CELL_W, y0 + CELL_H)],
                    WHITE.stroke_width(2),
                ))?;
                let cell = r * cols + c;
                let ((text, fraction), ink) = match value {
                    Some(v) => {
                        let (r, g, b) = fill.rgb();
                        let light =
                            0.299 * f64::from(r) + 0.587 * f64::from(g) + 0.114 * f64::from(b)
                                > 140.0;
                        (self.cell_text(cell, v), if light { &BLACK } else { &WHITE })
                    }
                    None => (self.missing_text(cell), &GREY),
                };
                let centre = y0 + CELL_H / 2;
                let value_y = if fraction.is_some() {
                    centre - 9
                } else {
                    centre
                };
                root.draw(&Text::new(
                    text,
                    (x0 + CELL_W / 2, value_y),
                    text_style(17, HPos::Center, VPos::Center, ink),
                ))?;
                if let Some(fraction) = fraction {
                    root.draw(&Text::new(
                        fraction,
                        (x0 + CELL_W / 2, centre + 13),
                        text_style(12, HPos::Center, VPos::Center, ink),
                    ))?;
                }
            }
        }
        // Tick labels: the second axis (or the only one) under the columns, the first left
        // of the rows; the axes' paths as titles.
        let bottom = TOP + CELL_H * rows as i32;
        for (c, v) in col_axis.values.iter().enumerate() {
            root.draw(&Text::new(
                show_value(v),
                (LEFT + CELL_W * c as i32 + CELL_W / 2, bottom + 8),
                text_style(15, HPos::Center, VPos::Top, &BLACK),
            ))?;
        }
        root.draw(&Text::new(
            col_axis.path.clone(),
            (LEFT + CELL_W * cols as i32 / 2, bottom + 44),
            text_style(17, HPos::Center, VPos::Top, &BLACK),
        ))?;
        if let Some(row_axis) = row_axis {
            for (r, v) in row_axis.values.iter().enumerate() {
                root.draw(&Text::new(
                    show_value(v),
                    (LEFT - 10, TOP + CELL_H * r as i32 + CELL_H / 2),
                    text_style(15, HPos::Right, VPos::Center, &BLACK),
                ))?;
            }
            let style =
                TextStyle::from((FAMILY, 17).into_font().transform(FontTransform::Rotate270))
                    .pos(Pos::new(HPos::Center, VPos::Center));
            root.draw(&Text::new(
                row_axis.path.clone(),
                (28, TOP + CELL_H * rows as i32 / 2),
                style,
            ))?;
        }
        // The colour bar, low at the bottom.
        let bar_x = LEFT + CELL_W * cols as i32 + 40;
        let bar_h = (CELL_H * rows as i32).max(120);
        let steps = 64;
        if let Some(scale) = scale {
            for k in 0..steps {
                let y1 = TOP + bar_h - bar_h * k / steps;
                let y0 = TOP + bar_h - bar_h * (k + 1) / steps;
                let x = scale.value((f64::from(k) + 0.5) / f64::from(steps));
                root.draw(&Rectangle::new(
                    [(bar_x, y0), (bar_x + 22, y1)],
                    colour(x).filled(),
                ))?;
            }
            for k in 0..=4 {
                let x = scale.value(f64::from(k) / 4.0);
                let y = TOP + bar_h - bar_h * k / 4;
                root.draw(&PathElement::new([(bar_x + 22, y), (bar_x + 28, y)], BLACK))?;
                root.draw(&Text::new(
                    number(x),
                    (bar_x + 32, y),
                    text_style(14, HPos::Left, VPos::Center, &BLACK),
                ))?;
            }
            root.draw(&Rectangle::new(
                [(bar_x, TOP), (bar_x + 22, TOP + bar_h)],
                BLACK.stroke_width(1),
            ))?;
        }
        let label = if matches!(scale, Some(Scale::Log(..))) {
            format!("{} (log scale)", self.label)
        } else {
            self.label.to_owned()
        };
        root.draw(&Text::new(
            label,
            (bar_x, TOP + bar_h + 14),
            text_style(14, HPos::Left, VPos::Top, &BLACK),
        ))?;
        if self.values.iter().any(Option::is_none) {
            root.draw(&Rectangle::new(
                [(bar_x, TOP + bar_h + 38), (bar_x + 22, TOP + bar_h + 56)],
                MISSING.filled(),
            ))?;
            root.draw(&Text::new(
                if self.basis == "settled" {
                    "none: not settled (too few runs settled)".to_owned()
                } else {
                    "none: every run diverged".to_owned()
                },
                (bar_x + 28, TOP + bar_h + 47),
                text_style(13, HPos::Left, VPos::Center, &BLACK),
            ))?;
        }
        Ok(())
    }
}

/// Writes the heat map to `path` in `format`, whole or not at all.
pub fn write(path: &Path, format: Format, map: &Heatmap<'_>) -> Result<()> {
    register_font()?;
    match format {
        Format::Svg => write_svg(path, map.size(), map),
        Format::Png => write_png(path, map.size(), map),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_short() {
        assert_eq!(number(1000.0), "1000");
        assert_eq!(number(9.2251), "9.23");
        assert_eq!(number(0.0123), "0.0123");
        assert_eq!(number(1.5e-4), "1.50e-4");
        assert_eq!(number(123.45), "123");
        assert_eq!(number(14.96), "14.96");
        assert_eq!(number(0.5), "0.500");
        assert_eq!(viridis(0.0), RGBColor(68, 1, 84));
        assert_eq!(viridis(1.0), RGBColor(253, 231, 37));
        assert_eq!(viridis(f64::NAN), RGBColor(68, 1, 84));
    }

    fn map<'a>(
        values: &'a [Option<f64>],
        settled: &'a [(usize, u64)],
        counts: bool,
    ) -> Heatmap<'a> {
        Heatmap {
            title: "t",
            axes: &[],
            values,
            settled,
            counts,
            basis: "settled",
            label: "x",
        }
    }

    /// Issue 23, item 6: every cell says how many runs its settle statistics are over, and
    /// values spanning decades are coloured on a log scale.
    #[test]
    fn cells_show_the_settled_fraction() {
        let values = [Some(14.98), None, Some(3.0)];
        let settled = [(4, 20), (0, 20), (20, 20)];
        let m = map(&values, &settled, false);
        assert_eq!(
            m.cell_text(0, 14.98),
            ("14.98".to_owned(), Some("4/20 settled".to_owned()))
        );
        assert_eq!(m.cell_text(2, 3.0).1.as_deref(), Some("20/20 settled"));
        // A median over every run with 9 of 20 settled is "none", and says 9, not 0.
        let nine = [(9, 20)];
        assert_eq!(
            map(&[None], &nine, false).missing_text(0),
            ("none".to_owned(), Some("9/20 settled".to_owned()))
        );
        let counts = [Some(4.0), Some(20.0)];
        let m = map(&counts, &settled, true);
        assert_eq!(m.cell_text(0, 4.0), ("4/20".to_owned(), None));
        assert_eq!(m.scale(), Some(Scale::Linear(4.0, 20.0)));
    }

    #[test]
    fn values_spanning_decades_get_a_log_scale() {
        let ub = [Some(1e-4), Some(1e-3), Some(2e-2)];
        let s = map(&ub, &[], false).scale().unwrap();
        assert_eq!(s, Scale::Log(1e-4, 2e-2));
        assert!((s.position(1e-3) - (1.0 / (1.0 + 2f64.log10() + 1.0))).abs() < 1e-12);
        assert!((s.value(0.0) - 1e-4).abs() < 1e-18 && (s.value(1.0) - 2e-2).abs() < 1e-15);
        // Within two decades, or touching 0: linear.
        let near = [Some(1.0), Some(50.0)];
        assert_eq!(
            map(&near, &[], false).scale(),
            Some(Scale::Linear(1.0, 50.0))
        );
        let zero = [Some(0.0), Some(1e3)];
        assert_eq!(
            map(&zero, &[], false).scale(),
            Some(Scale::Linear(0.0, 1e3))
        );
    }
}
