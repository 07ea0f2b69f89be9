//! Order statistics of settle times: min, median, p95 (nearest rank), max.

/// Statistics of the settle times of the runs that settled.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SettleStats {
    /// How many runs settled.
    pub settled: usize,
    /// Smallest settle time.
    pub min: f64,
    /// Median (mean of the two middle values for an even count).
    pub median: f64,
    /// 95th percentile by nearest rank: the ⌈0.95·N⌉-th smallest.
    pub p95: f64,
    /// Largest settle time.
    pub max: f64,
}

/// Statistics of `times` (the settle times of settled runs); `None` if empty.
pub fn settle_stats(times: &mut [f64]) -> Option<SettleStats> {
    if times.is_empty() {
        return None;
    }
    times.sort_by(f64::total_cmp);
    let n = times.len();
    let median = if n % 2 == 1 {
        times[n / 2]
    } else {
        0.5 * (times[n / 2 - 1] + times[n / 2])
    };
    let rank = (0.95 * n as f64).ceil() as usize;
    Some(SettleStats {
        settled: n,
        min: times[0],
        median,
        p95: times[rank.clamp(1, n) - 1],
        max: times[n - 1],
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn known_values() {
        let mut t = [5.0, 1.0, 3.0, 2.0];
        let s = settle_stats(&mut t).unwrap();
        assert_eq!((s.min, s.median, s.p95, s.max), (1.0, 2.5, 5.0, 5.0));
        let mut t: Vec<f64> = (1..=100).map(f64::from).collect();
        let s = settle_stats(&mut t).unwrap();
        assert_eq!((s.median, s.p95), (50.5, 95.0));
        assert!(settle_stats(&mut []).is_none());
    }

    proptest! {
        #[test]
        fn order_and_rank(mut v in prop::collection::vec(0.0f64..100.0, 1..200)) {
            let s = settle_stats(&mut v.clone()).unwrap();
            prop_assert!(s.min <= s.median && s.median <= s.max);
            prop_assert!(s.min <= s.p95 && s.p95 <= s.max);
            // p95 is a sample with at least 95% of the samples at or below it.
            v.sort_by(f64::total_cmp);
            let below = v.iter().filter(|&&x| x <= s.p95).count();
            prop_assert!(below as f64 >= 0.95 * v.len() as f64);
            prop_assert!(v.contains(&s.p95));
        }
    }
}
