//! The grid's heat map: one statistic per cell over one or two axes (the first down, the
//! second across), the value written in every cell, a colour bar (viridis), cells without a
//! value (no run settled) grey and marked "none". SVG or PNG by the file's extension.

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
    /// The colour bar's label.
    pub label: &'a str,
}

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

    /// The range of the values (a width-1 range around a single value).
    fn range(&self) -> Option<(f64, f64)> {
        let present = self.values.iter().flatten().copied();
        let (lo, hi) = present.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
            (lo.min(x), hi.max(x))
        });
        if !lo.is_finite() {
            return None;
        }
        Some(if hi > lo {
            (lo, hi)
        } else {
            (lo - 0.5, hi + 0.5)
        })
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
        let range = self.range();
        let colour = |x: f64| -> RGBColor {
            let (lo, hi) = range.unwrap_or((0.0, 1.0));
            viridis((x - lo) / (hi - lo))
        };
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
                let (text, ink) = match value {
                    Some(v) => {
                        let (r, g, b) = fill.rgb();
                        let light =
                            0.299 * f64::from(r) + 0.587 * f64::from(g) + 0.114 * f64::from(b)
                                > 140.0;
                        (number(v), if light { &BLACK } else { &WHITE })
                    }
                    None => ("none".to_owned(), &GREY),
                };
                root.draw(&Text::new(
                    text,
                    (x0 + CELL_W / 2, y0 + CELL_H / 2),
                    text_style(17, HPos::Center, VPos::Center, ink),
                ))?;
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
        if let Some((lo, hi)) = range {
            for k in 0..steps {
                let y1 = TOP + bar_h - bar_h * k / steps;
                let y0 = TOP + bar_h - bar_h * (k + 1) / steps;
                let x = lo + (hi - lo) * (f64::from(k) + 0.5) / f64::from(steps);
                root.draw(&Rectangle::new(
                    [(bar_x, y0), (bar_x + 22, y1)],
                    colour(x).filled(),
                ))?;
            }
            for k in 0..=4 {
                let x = lo + (hi - lo) * f64::from(k) / 4.0;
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
        root.draw(&Text::new(
            self.label.to_owned(),
            (bar_x, TOP + bar_h + 14),
            text_style(14, HPos::Left, VPos::Top, &BLACK),
        ))?;
        if self.values.iter().any(Option::is_none) {
            root.draw(&Rectangle::new(
                [(bar_x, TOP + bar_h + 38), (bar_x + 22, TOP + bar_h + 56)],
                MISSING.filled(),
            ))?;
            root.draw(&Text::new(
                "none: no run settled".to_owned(),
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
}
