//! [`RoundJoins`], a bitmap backend wrapper whose wide lines have round joins: plotters' own
//! wide lines are polygons whose inner corner at a sharply folded vertex runs off to a long
//! spike (a link of an arm folded back on itself, a curve that chatters).

use plotters::prelude::*;
use plotters_backend::{BackendColor, BackendCoord, BackendTextStyle, DrawingErrorKind};

/// A drawing backend whose paths wider than one pixel are stroked with round joins and butt
/// ends, each pixel painted once (so a translucent colour blends once), nothing further
/// than (width + 1) / 2 from the path. Everything else is the wrapped backend's.
#[derive(Debug)]
pub struct RoundJoins<B>(pub B);

/// The pixels whose centres (at integer coordinates) lie within (`width` + 1) / 2 of the
/// polyline `path` (a line as heavy as plotters' own: a horizontal line of width w is
/// w + 1 rows), with round joins and butt ends (as plotters' and SVG's), each once, sorted
/// by row, within the image of `size` (the others could not be drawn). A path of one point,
/// or of one point repeated, has no pixels.
fn stroke_pixels(path: &[BackendCoord], width: u32, size: (u32, u32)) -> Vec<(i32, i32)> {
    let r = (f64::from(width) + 1.0) / 2.0;
    let mut path = path.to_vec();
    path.dedup();
    let Some(&first) = path.first() else {
        return Vec::new();
    };
    if size.0 == 0 || size.1 == 0 {
        return Vec::new();
    }
    // One bit per pixel of the path's bounding box widened by r, so that each pixel is
    // marked once however many segments and joins cover it, and read back row by row (a
    // long series has millions of candidate pixels: sorting them cost 4× the drawing).
    let reach = r.ceil() as i32 + 1;
    let (mut lo, mut hi) = (first, first);
    for p in &path {
        lo = (lo.0.min(p.0), lo.1.min(p.1));
        hi = (hi.0.max(p.0), hi.1.max(p.1));
    }
    let clamp = |v: i32, end: u32| i64::from(v).clamp(0, i64::from(end) - 1);
    let (x_min, y_min) = (
        clamp(lo.0.saturating_sub(reach), size.0),
        clamp(lo.1.saturating_sub(reach), size.1),
    );
    let (x_max, y_max) = (
        clamp(hi.0.saturating_add(reach), size.0),
        clamp(hi.1.saturating_add(reach), size.1),
    );
    let columns = (x_max - x_min + 1) as usize;
    let rows = (y_max - y_min + 1) as usize;
    let mut marked = vec![0u64; (columns * rows).div_ceil(64)];
    let point = |p: BackendCoord| (f64::from(p.0), f64::from(p.1));
    // The pixels within r of the segment a–b; with `butt`, only those beside it (not
    // beyond its ends). a == b: the disc around a.
    let mut mark = |a: (f64, f64), b: (f64, f64), butt: bool| {
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let len2 = dx * dx + dy * dy;
        let (y0, y1) = ((a.1.min(b.1) - r).floor(), (a.1.max(b.1) + r).ceil());
        let mut y = y0;
        while y <= y1 {
            // The centreline's x over the rows within r of row y, widened by r.
            let (mut x0, mut x1) = (a.0.min(b.0), a.0.max(b.0));
            if dy.abs() > 1e-12 {
                let t = |v: f64| ((v - a.1) / dy).clamp(0.0, 1.0);
                let (ta, tb) = (t(y - r), t(y + r));
                let (xa, xb) = (a.0 + ta * dx, a.0 + tb * dx);
                (x0, x1) = (xa.min(xb), xa.max(xb));
            }
            let mut x = (x0 - r).floor();
            while x <= (x1 + r).ceil() {
                let t = if len2 > 0.0 {
                    ((x - a.0) * dx + (y - a.1) * dy) / len2
                } else {
                    0.0
                };
                if !butt || (0.0..=1.0).contains(&t) {
                    let t = t.clamp(0.0, 1.0);
                    let (ex, ey) = (x - (a.0 + t * dx), y - (a.1 + t * dy));
                    let (px, py) = (x as i64, y as i64);
                    let inside = (x_min..=x_max).contains(&px) && (y_min..=y_max).contains(&py);
                    if inside && ex * ex + ey * ey <= r * r {
                        let at = (py - y_min) as usize * columns + (px - x_min) as usize;
                        marked[at / 64] |= 1 << (at % 64);
                    }
                }
                x += 1.0;
            }
            y += 1.0;
        }
    };
    for w in path.windows(2) {
        mark(point(w[0]), point(w[1]), true);
    }
    // Round joins.
    for &c in path.iter().skip(1).take(path.len().saturating_sub(2)) {
        mark(point(c), point(c), false);
    }
    let mut out = Vec::new();
    for (word, bits) in marked.iter().enumerate() {
        let mut bits = *bits;
        while bits != 0 {
            let at = word * 64 + bits.trailing_zeros() as usize;
            bits &= bits - 1;
            let (row, column) = (at / columns, at % columns);
            out.push((
                (x_min as usize + column) as i32,
                (y_min as usize + row) as i32,
            ));
        }
    }
    out
}

impl<B: DrawingBackend> DrawingBackend for RoundJoins<B> {
    type ErrorType = B::ErrorType;

    fn get_size(&self) -> (u32, u32) {
        self.0.get_size()
    }

    fn ensure_prepared(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.ensure_prepared()
    }

    fn present(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.present()
    }

    fn draw_pixel(
        &mut self,
        point: BackendCoord,
        color: BackendColor,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.draw_pixel(point, color)
    }

    fn draw_line<S: plotters_backend::BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.draw_line(from, to, style)
    }

    fn draw_rect<S: plotters_backend::BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.draw_rect(upper_left, bottom_right, style, fill)
    }

    fn draw_path<S: plotters_backend::BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        if style.stroke_width() <= 1 {
            return self.0.draw_path(path, style);
        }
        let color = style.color();
        if color.alpha == 0.0 {
            return Ok(());
        }
        let path: Vec<BackendCoord> = path.into_iter().collect();
        for p in stroke_pixels(&path, style.stroke_width(), self.0.get_size()) {
            self.0.draw_pixel(p, color)?;
        }
        Ok(())
    }

    fn draw_circle<S: plotters_backend::BackendStyle>(
        &mut self,
        center: BackendCoord,
        radius: u32,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.draw_circle(center, radius, style, fill)
    }

    fn fill_polygon<S: plotters_backend::BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.fill_polygon(vert, style)
    }

    fn draw_text<TStyle: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &TStyle,
        pos: BackendCoord,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.draw_text(text, style, pos)
    }

    fn estimate_text_size<TStyle: BackendTextStyle>(
        &self,
        text: &str,
        style: &TStyle,
    ) -> Result<(u32, u32), DrawingErrorKind<Self::ErrorType>> {
        self.0.estimate_text_size(text, style)
    }

    fn blit_bitmap(
        &mut self,
        pos: BackendCoord,
        (iw, ih): (u32, u32),
        src: &[u8],
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.blit_bitmap(pos, (iw, ih), src)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sharply_folded_wide_line_stays_near_its_path() {
        // Links folded back sharply (as a wrist can be): plotters' own wide line, a polygon
        // through the offset lines' intersections, sends a corner some 160 px off the path.
        let path = [(111, 138), (100, 129), (106, 134), (135, 109)];
        let width = 4u32;
        // Nothing painted further out than the line's half width from the path's box.
        let reach = (width + 1).div_ceil(2) as i32;
        let (x0, x1) = (100 - reach, 135 + reach);
        let (y0, y1) = (109 - reach, 138 + reach);
        let (w, h) = (400u32, 400u32);
        let mut rgb = vec![255u8; (w * h * 3) as usize];
        {
            let root = RoundJoins(BitMapBackend::with_buffer(&mut rgb, (w, h))).into_drawing_area();
            root.draw(&PathElement::new(path.to_vec(), RED.stroke_width(width)))
                .unwrap();
            root.present().unwrap();
        }
        let mut painted = 0;
        for y in 0..h as i32 {
            for x in 0..w as i32 {
                let k = ((y as u32 * w + x as u32) * 3) as usize;
                if rgb[k..k + 3] != [255, 255, 255] {
                    painted += 1;
                    assert!(
                        (x0..=x1).contains(&x) && (y0..=y1).contains(&y),
                        "({x}, {y}) is outside ({x0}..={x1}, {y0}..={y1})"
                    );
                }
            }
        }
        assert!(painted > 150, "{painted}");
        // Each pixel once, within (width + 1) / 2 of the path.
        let pixels = stroke_pixels(&path, width, (w, h));
        assert_eq!(pixels.len(), painted);
    }

    /// Pixels beyond the image are not marked (nor allocated for): a horizontal line from
    /// far outside across a 100 × 100 image is its 100 columns × 3 rows (width 2).
    #[test]
    fn pixels_beyond_the_image_are_left_out() {
        let pixels = stroke_pixels(&[(-50_000, 10), (500_000, 10)], 2, (100, 100));
        assert_eq!(pixels.len(), 100 * 3);
        assert!(
            pixels
                .iter()
                .all(|&(x, y)| (0..100).contains(&x) && (9..=11).contains(&y))
        );
        assert!(stroke_pixels(&[(0, 0), (5, 5)], 3, (0, 0)).is_empty());
    }
}
