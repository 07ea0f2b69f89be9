//! The look every drawing shares: an embedded DejaVu Sans (no system font needed), the
//! agent colours, and the axis ranges fitted to the data.

use plotters::style::{FontStyle, RGBColor};
use std::sync::OnceLock;

static FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

/// The font family name the drawings use (the embedded DejaVu Sans once
/// [`register_font`] has run).
pub const FAMILY: &str = "sans-serif";

/// Agent colours (Tableau 10), cycled: agent i is drawn in `COLORS[i % 10]`.
pub const COLORS: [RGBColor; 10] = [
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

/// Agent i's colour.
pub fn color(i: usize) -> RGBColor {
    COLORS[i % COLORS.len()]
}

/// The embedded font could not be registered with plotters.
#[derive(Clone, Copy, Debug, thiserror::Error)]
#[error("the embedded font cannot be loaded")]
pub struct FontError;

/// Registers the embedded font as [`FAMILY`] (every style), once per process.
pub fn register_font() -> Result<(), FontError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let styles = [
        FontStyle::Normal,
        FontStyle::Bold,
        FontStyle::Italic,
        FontStyle::Oblique,
    ];
    let registered = REGISTERED.get_or_init(|| {
        styles
            .into_iter()
            .all(|style| plotters::style::register_font(FAMILY, style, FONT).is_ok())
    });
    if *registered { Ok(()) } else { Err(FontError) }
}

/// The smallest and largest finite value (∞, −∞ if there is none).
pub fn extremes(values: impl Iterator<Item = f64>) -> (f64, f64) {
    values
        .filter(|x| x.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
            (lo.min(x), hi.max(x))
        })
}

/// The axis range [lo, hi] padded by 5 % on each side, never empty; (−1, 1) if either end
/// is not finite.
pub fn padded(lo: f64, hi: f64) -> (f64, f64) {
    if !(lo.is_finite() && hi.is_finite()) {
        return (-1.0, 1.0);
    }
    let span = (hi - lo).max(1e-9 * hi.abs().max(1.0));
    (lo - 0.05 * span, hi + 0.05 * span)
}
