//! A chart's series as the drawings want them: [`series`] draws (x, y) samples as
//! polylines clipped to the plot area (plotters draws whatever leaves the axes over the
//! title and the neighbouring panels), broken at non-finite samples, optionally dashed.

use plotters::chart::SeriesAnno;
use plotters::coord::ranged1d::Ranged;
use plotters::element::{Drawable, PointCollection};
use plotters::prelude::*;
use plotters_backend::{BackendCoord, DrawingErrorKind};

/// A rectangle of pixels, both ends included.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Clip {
    /// Left and right column.
    x: (f64, f64),
    /// Top and bottom row.
    y: (f64, f64),
}

impl Clip {
    /// The plot area of `chart`, less `inset` pixels on every side.
    fn of<DB: DrawingBackend, X: Ranged, Y: Ranged>(
        chart: &ChartContext<'_, DB, Cartesian2d<X, Y>>,
        inset: f64,
    ) -> Clip {
        let (xs, ys) = chart.plotting_area().get_pixel_range();
        let side = |r: std::ops::Range<i32>| {
            let (lo, hi) = (f64::from(r.start) + inset, f64::from(r.end - 1) - inset);
            if lo <= hi {
                (lo, hi)
            } else {
                let mid = 0.5 * (lo + hi);
                (mid, mid)
            }
        };
        Clip {
            x: side(xs),
            y: side(ys),
        }
    }

    /// The part of the segment a–b inside (Liang–Barsky), if any.
    fn segment(&self, a: (f64, f64), b: (f64, f64)) -> Option<((f64, f64), (f64, f64))> {
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let (mut t0, mut t1) = (0.0f64, 1.0f64);
        for (p, q) in [
            (-dx, a.0 - self.x.0),
            (dx, self.x.1 - a.0),
            (-dy, a.1 - self.y.0),
            (dy, self.y.1 - a.1),
        ] {
            if p == 0.0 {
                if q < 0.0 {
                    return None;
                }
            } else {
                let r = q / p;
                if p < 0.0 {
                    t0 = t0.max(r);
                } else {
                    t1 = t1.min(r);
                }
            }
        }
        (t0 <= t1).then_some((
            (a.0 + t0 * dx, a.1 + t0 * dy),
            (a.0 + t1 * dx, a.1 + t1 * dy),
        ))
    }

    /// The pieces of the polyline `points` inside, in order.
    fn polyline(&self, points: &[(f64, f64)]) -> Vec<Vec<(f64, f64)>> {
        let mut pieces: Vec<Vec<(f64, f64)>> = Vec::new();
        let mut open = false;
        if let [p] = points
            && self.segment(*p, *p).is_some()
        {
            pieces.push(vec![*p]);
        }
        for w in points.windows(2) {
            match self.segment(w[0], w[1]) {
                Some((a, b)) => {
                    if !open || a != w[0] {
                        pieces.push(vec![a]);
                    }
                    if let Some(piece) = pieces.last_mut() {
                        piece.push(b);
                    }
                    open = b == w[1];
                }
                None => open = false,
            }
        }
        pieces
    }
}

/// A polyline in a chart's coordinates, drawn only inside its clip rectangle (in pixels),
/// solid or dashed.
#[derive(Clone, Debug)]
struct Polyline {
    points: Vec<(f64, f64)>,
    style: ShapeStyle,
    clip: Clip,
    /// Dash and gap lengths in pixels, both positive.
    dash: Option<(f64, f64)>,
}

impl<'a> PointCollection<'a, (f64, f64)> for &'a Polyline {
    type Point = &'a (f64, f64);
    type IntoIter = &'a [(f64, f64)];
    fn point_iter(self) -> Self::IntoIter {
        &self.points
    }
}

/// The dashes of the polyline `piece`: `on` pixels of every `on + off`, from its start.
fn dashes(piece: &[(f64, f64)], on: f64, off: f64) -> Vec<Vec<(f64, f64)>> {
    let period = on + off;
    let mut out: Vec<Vec<(f64, f64)>> = Vec::new();
    // Distance along the line from the start of the current period.
    let mut phase = 0.0f64;
    let mut drawing = false;
    for w in piece.windows(2) {
        let (a, b) = (w[0], w[1]);
        let len = ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt();
        let at = |s: f64| (a.0 + s / len * (b.0 - a.0), a.1 + s / len * (b.1 - a.1));
        // s: distance along the segment; each step to the end of the dash or gap, or of
        // the segment.
        let mut s = 0.0;
        while s < len {
            let boundary = if phase < on { on } else { period };
            let to_boundary = boundary - phase;
            let ends_here = s + to_boundary <= len;
            let end = if ends_here { s + to_boundary } else { len };
            if phase < on {
                if !drawing {
                    out.push(vec![at(s)]);
                    drawing = true;
                }
                if let Some(d) = out.last_mut() {
                    d.push(at(end));
                }
            } else {
                drawing = false;
            }
            // At a boundary exactly (no rounding can keep the loop where it is).
            phase = if ends_here {
                boundary
            } else {
                phase + (len - s)
            };
            if phase >= period {
                phase = 0.0;
            }
            s = end;
        }
    }
    out
}

impl<DB: DrawingBackend> Drawable<DB> for Polyline {
    fn draw<I: Iterator<Item = BackendCoord>>(
        &self,
        pos: I,
        backend: &mut DB,
        _parent_dim: (u32, u32),
    ) -> Result<(), DrawingErrorKind<DB::ErrorType>> {
        let pixels: Vec<(f64, f64)> = pos.map(|(x, y)| (f64::from(x), f64::from(y))).collect();
        let round = |p: &(f64, f64)| (p.0.round() as i32, p.1.round() as i32);
        for piece in self.clip.polyline(&pixels) {
            let parts = match self.dash {
                Some((on, off)) => dashes(&piece, on, off),
                None => vec![piece],
            };
            for part in parts {
                let mut path: Vec<BackendCoord> = part.iter().map(round).collect();
                path.dedup();
                if path.len() >= 2 {
                    backend.draw_path(path, &self.style)?;
                }
            }
        }
        Ok(())
    }
}

/// The samples `points` as polylines clipped to `chart`'s plot area (less half the stroke
/// width, so that a wide line stays inside too), broken at non-finite samples, dashed if
/// `dash` (pixels drawn, pixels left, as plotters' dashed lines) says so; the returned
/// annotation takes a legend entry as plotters' series do.
pub fn series<'a, 'b, DB, X, Y>(
    chart: &'b mut ChartContext<'a, DB, Cartesian2d<X, Y>>,
    points: impl IntoIterator<Item = (f64, f64)>,
    style: impl Into<ShapeStyle>,
    dash: Option<(u32, u32)>,
) -> Result<&'b mut SeriesAnno<'a, DB>, DrawingAreaErrorKind<DB::ErrorType>>
where
    DB: DrawingBackend + 'a,
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    let style = style.into();
    let clip = Clip::of(chart, (f64::from(style.stroke_width) / 2.0).ceil());
    let mut runs: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
    for p in points {
        if p.0.is_finite() && p.1.is_finite() {
            if let Some(run) = runs.last_mut() {
                run.push(p);
            }
        } else if runs.last().is_some_and(|r| !r.is_empty()) {
            runs.push(Vec::new());
        }
    }
    let dash = dash
        .filter(|&(on, off)| on > 0 && off > 0)
        .map(|(on, off)| (f64::from(on), f64::from(off)));
    chart.draw_series(
        runs.into_iter()
            .filter(|r| !r.is_empty())
            .map(move |points| Polyline {
                points,
                style,
                clip,
                dash,
            }),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::RoundJoins;

    #[test]
    fn a_series_leaving_the_axes_is_clipped_to_the_plot_area() {
        crate::register_font().unwrap();
        let (w, h) = (400u32, 300u32);
        let mut rgb = vec![255u8; (w * h * 3) as usize];
        let plot;
        {
            let root = RoundJoins(BitMapBackend::with_buffer(&mut rgb, (w, h))).into_drawing_area();
            let mut chart = ChartBuilder::on(&root)
                .caption("title", (crate::FAMILY, 20))
                .margin(10)
                .x_label_area_size(30)
                .y_label_area_size(40)
                .build_cartesian_2d(0.0..1.0, -1.0..1.0)
                .unwrap();
            plot = chart.plotting_area().get_pixel_range();
            // Up through the top, out at the right, a NaN gap, back in from below.
            let points = [
                (0.1, 0.0),
                (0.3, 5.0),
                (0.5, 0.5),
                (2.0, 0.2),
                (f64::NAN, 0.0),
                (0.6, -3.0),
                (0.8, 0.0),
            ];
            series(&mut chart, points, RED.stroke_width(2), None).unwrap();
            series(&mut chart, points, BLUE.stroke_width(1), Some((6, 4))).unwrap();
            root.present().unwrap();
        }
        let mut inside = 0;
        for y in 0..h as i32 {
            for x in 0..w as i32 {
                let k = ((y as u32 * w + x as u32) * 3) as usize;
                let p = &rgb[k..k + 3];
                if p == [255, 0, 0] || p == [0, 0, 255] {
                    assert!(
                        plot.0.contains(&x) && plot.1.contains(&y),
                        "({x}, {y}) outside {plot:?}"
                    );
                    inside += 1;
                }
            }
        }
        assert!(inside > 100, "{inside}");
    }

    #[test]
    fn clipping_keeps_the_inside_pieces() {
        let clip = Clip {
            x: (0.0, 10.0),
            y: (0.0, 10.0),
        };
        assert_eq!(
            clip.polyline(&[(5.0, 5.0), (15.0, 5.0), (5.0, 8.0), (6.0, 8.0)]),
            vec![
                vec![(5.0, 5.0), (10.0, 5.0)],
                vec![(10.0, 6.5), (5.0, 8.0), (6.0, 8.0)],
            ]
        );
        assert!(clip.polyline(&[(-1.0, -1.0), (-5.0, 20.0)]).is_empty());
        assert_eq!(dashes(&[(0.0, 0.0), (25.0, 0.0)], 6.0, 4.0).len(), 3);
    }

    #[test]
    fn dashes_take_their_share_of_a_bent_line() {
        // Segments of lengths that are no multiple of the period (nor exact in binary).
        let piece: Vec<(f64, f64)> = (0..200)
            .map(|k| {
                let k = f64::from(k);
                (k * 0.7, (k * 0.3).sin() * 5.0)
            })
            .collect();
        let length = |p: &[(f64, f64)]| -> f64 {
            p.windows(2)
                .map(|w| ((w[1].0 - w[0].0).powi(2) + (w[1].1 - w[0].1).powi(2)).sqrt())
                .sum()
        };
        let dashes = dashes(&piece, 3.0, 5.0);
        let drawn: f64 = dashes.iter().map(|d| length(d)).sum();
        let share = drawn / length(&piece);
        assert!((share - 3.0 / 8.0).abs() < 0.01, "{share}");
        for d in &dashes {
            assert!(length(d) <= 3.0 + 1e-9, "{d:?}");
        }
    }
}
