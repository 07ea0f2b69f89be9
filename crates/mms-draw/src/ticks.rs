//! Tick labels that can be read at any scale: [`tick_format`].

use plotters::coord::ranged1d::Ranged;
use plotters::coord::types::RangedCoordf64;

/// The labels of an axis over [lo, hi] (plotters' default of at most 11): values with as
/// many decimals as the step between them needs (at least one), or, for steps below 0.001
/// or values of 10⁵ and more, a mantissa times a common power of ten (`2.5×10⁻⁵`); zero is
/// `0` in that form and never `-0`.
pub fn tick_format(lo: f64, hi: f64) -> impl Fn(&f64) -> String + Clone {
    /// As many labels as plotters' mesh draws by default.
    const LABELS: usize = 11;
    let (lo, hi) = (lo.min(hi), lo.max(hi));
    let step = if lo.is_finite() && hi.is_finite() && hi > lo {
        let keys = RangedCoordf64::from(lo..hi).key_points(LABELS);
        match keys.as_slice() {
            [a, b, ..] => b - a,
            _ => hi - lo,
        }
    } else {
        1.0
    };
    TickFormat::new(step, lo.abs().max(hi.abs()))
        .unwrap_or_else(|| TickFormat::plain(1))
        .into_fn()
}

/// How [`tick_format`] prints: `decimals` after the point, of the value divided by
/// 10^`exponent` (0: no "×10^k").
#[derive(Clone, Copy, Debug, PartialEq)]
struct TickFormat {
    decimals: usize,
    exponent: i32,
    /// Below this, a value is zero (a thousandth of the step).
    zero: f64,
}

impl TickFormat {
    fn plain(decimals: usize) -> TickFormat {
        TickFormat {
            decimals,
            exponent: 0,
            zero: 0.0,
        }
    }

    /// For ticks `step` apart with magnitudes up to `largest`.
    fn new(step: f64, largest: f64) -> Option<TickFormat> {
        if !(step.is_finite() && step > 0.0 && largest.is_finite()) {
            return None;
        }
        let scientific = step < 1e-3 || largest >= 1e5;
        let exponent = if scientific {
            largest.max(step).log10().floor() as i32
        } else {
            0
        };
        let scaled = step / 10f64.powi(exponent);
        // The fewest decimals that print the step (2.5, 0.25, 0.02 ...) exactly.
        let decimals = (0..=12usize)
            .find(|&d| {
                let x = scaled * 10f64.powi(d as i32);
                (x - x.round()).abs() < 1e-6 * x.max(1.0)
            })
            .unwrap_or(12);
        Some(TickFormat {
            decimals: decimals.max(1),
            exponent,
            zero: step * 1e-3,
        })
    }

    fn into_fn(self) -> impl Fn(&f64) -> String + Clone {
        move |v: &f64| self.print(*v)
    }

    fn print(&self, v: f64) -> String {
        if !v.is_finite() {
            return format!("{v}");
        }
        if v.abs() <= self.zero {
            return if self.exponent == 0 {
                format!("{:.*}", self.decimals, 0.0)
            } else {
                "0".to_owned()
            };
        }
        let mantissa = v / 10f64.powi(self.exponent);
        let text = format!("{mantissa:.*}", self.decimals);
        // Rounding a tiny negative value gives "-0.0": no sign on zero.
        let text = if text
            .trim_start_matches('-')
            .bytes()
            .all(|c| c == b'0' || c == b'.')
        {
            text.trim_start_matches('-').to_owned()
        } else {
            text
        };
        if self.exponent == 0 {
            text
        } else {
            format!("{text}×10{}", superscript(self.exponent))
        }
    }
}

/// `k` in superscript digits (⁻⁵, ¹²).
fn superscript(k: i32) -> String {
    const DIGITS: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    let digits = k.unsigned_abs().to_string();
    let sign = if k < 0 { "⁻" } else { "" };
    sign.chars()
        .chain(
            digits
                .bytes()
                .map(|b| DIGITS[usize::from(b.saturating_sub(b'0')).min(9)]),
        )
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_of_tiny_ranges_are_readable_and_zero_is_unsigned() {
        let f = tick_format(-1.2e-5, 1.2e-5);
        let labels: Vec<String> = [-1e-5, -5e-6, 0.0, -0.0, 1e-20, 5e-6, 1e-5]
            .iter()
            .map(&f)
            .collect();
        for l in &labels {
            // No signed zero, no zero printed for a value that is not one.
            let mantissa = l.split('×').next().unwrap_or_default();
            let zero = mantissa
                .trim_start_matches('-')
                .bytes()
                .all(|c| c == b'0' || c == b'.');
            assert!(!(zero && mantissa.starts_with('-')), "{labels:?}");
        }
        for (l, v) in labels
            .iter()
            .zip([-1e-5f64, -5e-6, 0.0, -0.0, 1e-20, 5e-6, 1e-5])
        {
            assert_eq!(l == "0", v.abs() < 1e-9, "{labels:?}");
        }
        // Distinct values, distinct labels.
        assert_ne!(labels[0], labels[6]);
        assert_ne!(labels[1], labels[5]);
        assert_eq!(labels[0], "-1.0×10⁻⁵");
        assert_eq!(labels[6], "1.0×10⁻⁵");
        assert_eq!(labels[5], "0.5×10⁻⁵");
        assert_eq!(labels[2], "0");
        assert_eq!(labels[3], "0");
        assert_eq!(labels[4], "0");
    }

    #[test]
    fn ticks_have_the_decimals_of_their_step() {
        let f = tick_format(0.0, 20.0);
        assert_eq!(f(&2.0), "2.0");
        assert_eq!(f(&0.0), "0.0");
        assert_eq!(f(&-0.0), "0.0");
        let f = tick_format(-0.6, 0.6);
        assert_eq!(f(&-0.5), "-0.5");
        assert_eq!(f(&-1e-17), "0.0");
        let f = tick_format(0.0, 0.01);
        assert_eq!(f(&0.001), "0.001");
        assert_eq!(f(&0.002), "0.002");
        let f = tick_format(0.0, 2e6);
        assert_eq!(f(&1.5e6), "1.5×10⁶");
        let f = tick_format(0.0, 1e-3);
        assert_eq!(f(&2e-4), "0.2×10⁻³");
    }
}
