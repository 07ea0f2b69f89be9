//! Settle times as the decimals they are: a settle time is t_k − t_s, the k-th sampling
//! instant k·h minus the dwell interval's start, both written in the scenario as decimals.
//! In binary, k·h − t_s carries rounding noise (937 · 0.01 = 9.370000000000001); here it is
//! computed exactly in decimal from the shortest decimal forms of h and t_s, and rounded once
//! to the nearest `f64`, so that files show `9.37`.

/// A finite `f64` as `m · 10^e` with the digits of its shortest round-trip form.
fn shortest_decimal(x: f64) -> Option<(i128, i32)> {
    let text = format!("{x:e}");
    let (mantissa, exponent) = text.split_once('e')?;
    let exponent: i32 = exponent.parse().ok()?;
    let (whole, fraction) = mantissa.split_once('.').unwrap_or((mantissa, ""));
    let digits: i128 = format!("{whole}{fraction}").parse().ok()?;
    Some((digits, exponent - fraction.len() as i32))
}

/// `m · 10^(from − to)` for `to ≤ from`, `None` on overflow.
fn scaled(m: i128, from: i32, to: i32) -> Option<i128> {
    let shift = u32::try_from(from - to).ok()?;
    m.checked_mul(10i128.checked_pow(shift)?)
}

/// k·h − start, computed exactly from the shortest decimals of h and start and rounded once;
/// the binary `k as f64 * h - start` where the decimal would overflow.
pub(crate) fn instant_after(k: u64, h: f64, start: f64) -> f64 {
    let binary = k as f64 * h - start;
    let exact = || -> Option<f64> {
        let (hm, he) = shortest_decimal(h)?;
        let (sm, se) = if start == 0.0 {
            (0, he)
        } else {
            shortest_decimal(start)?
        };
        let e = he.min(se);
        let kh = scaled(hm, he, e)?.checked_mul(i128::from(k))?;
        let difference = kh.checked_sub(scaled(sm, se, e)?)?;
        format!("{difference}e{e}").parse().ok()
    };
    exact().unwrap_or(binary)
}

/// A settle time measured in binary as `settle` (t_k − start, t_k = k·h) as the decimal
/// k·h − start: k is recovered as the nearest integer to (settle + start)/h.
pub(crate) fn exact_settle_time(settle: f64, start: f64, h: f64) -> f64 {
    let k = ((settle + start) / h).round();
    if !(k >= 0.0 && k < 2f64.powi(53)) {
        return settle;
    }
    instant_after(k as u64, h, start)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn known_values() {
        assert_eq!(937.0 * 0.01, 9.370000000000001);
        assert_eq!(instant_after(937, 0.01, 0.0), 9.37);
        assert_eq!(exact_settle_time(937.0 * 0.01, 0.0, 0.01), 9.37);
        assert_eq!(instant_after(2437, 0.01, 15.0), 9.37);
        assert_eq!(instant_after(3, 0.1, 0.0), 0.3);
        assert_eq!(instant_after(1001, 0.005, 2.5), 2.505);
        // A start off the sampling grid: 15.005 s with h = 0.01, first instant 15.01.
        assert_eq!(instant_after(1501, 0.01, 15.005), 0.005);
        assert_eq!(instant_after(0, 0.01, 0.0), 0.0);
        assert_eq!(shortest_decimal(1.25e-3), Some((125, -5)));
        assert_eq!(shortest_decimal(50.0), Some((5, 1)));
    }

    proptest! {
        /// The result is the double nearest the exact decimal k·h − start, checked against
        /// the decimal text the test writes itself: h = d·10^-p, start = j·h.
        #[test]
        fn nearest_double_to_the_decimal(
            d in 1u64..1000,
            p in 1i32..6,
            k in 0u64..10_000_000,
            j in 0u64..10_000,
        ) {
            let h: f64 = format!("{d}e-{p}").parse().unwrap();
            let start: f64 = format!("{}e-{p}", d * j).parse().unwrap();
            prop_assume!(k >= j);
            let want: f64 = format!("{}e-{p}", d * (k - j)).parse().unwrap();
            prop_assert_eq!(instant_after(k, h, start), want);
            // And recovered from the binary value.
            let binary = k as f64 * h - start;
            prop_assert_eq!(exact_settle_time(binary, start, h), want);
        }
    }
}
