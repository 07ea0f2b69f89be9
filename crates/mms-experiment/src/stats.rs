//! Order statistics of settle times: min, median, p95 (nearest rank), max over the runs that
//! settled, and the median and p95 over every run, a run that did not settle counting as
//! +∞ ([`survival_quantiles`]).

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
    let (median, p95) = quantiles(n, |r| times.get(r - 1).copied());
    Some(SettleStats {
        settled: n,
        min: times[0],
        median: median?,
        p95: p95?,
        max: times[n - 1],
    })
}

/// The 1-based ranks among `n` ≥ 1 sorted values of the median's two middle values (the same
/// one twice for an odd count) and of the nearest-rank p95 (the ⌈0.95·n⌉-th), in increasing
/// order: the one rule of every median and p95 of mms.
pub(crate) fn quantile_ranks(n: usize) -> [usize; 3] {
    let (low, high) = if n % 2 == 1 {
        (n.div_ceil(2), n.div_ceil(2))
    } else {
        (n / 2, n / 2 + 1)
    };
    // ⌈0.95·n⌉ ≥ n/2 + 1 for every n ≥ 2: the ranks increase.
    let p95 = ((0.95 * n as f64).ceil() as usize).clamp(1, n);
    [low, high, p95]
}

/// The median (the mean of the two middle values for an even count) and the nearest-rank
/// p95 of `n` sorted values, `at(r)` the r-th smallest (`None`: +∞, and so is a statistic
/// that uses it); both `None` for n = 0.
fn quantiles(n: usize, at: impl Fn(usize) -> Option<f64>) -> (Option<f64>, Option<f64>) {
    if n == 0 {
        return (None, None);
    }
    let [low, high, p95] = quantile_ranks(n);
    let median = if low == high {
        at(low)
    } else {
        at(low).zip(at(high)).map(|(a, b)| 0.5 * (a + b))
    };
    (median, at(p95))
}

/// The median and the 95th percentile (nearest rank) of the settle times of all `runs`
/// runs, those without one (not settled, or diverged) counting as +∞: `sorted` holds the
/// settle times of the runs that settled, in increasing order. `None` where the statistic
/// falls on a run that did not settle ("not settled": at least half the runs, for the
/// median, or more than 5 %, for the p95), or there are no runs.
pub fn survival_quantiles(sorted: &[f64], runs: usize) -> (Option<f64>, Option<f64>) {
    // Past the settled runs' times, the rest are +∞.
    quantiles(runs, |r| sorted.get(r - 1).copied())
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn ranks_increase_and_are_the_statistics() {
        assert_eq!(quantile_ranks(1), [1, 1, 1]);
        assert_eq!(quantile_ranks(4), [2, 3, 4]);
        assert_eq!(quantile_ranks(7), [4, 4, 7]);
        assert_eq!(quantile_ranks(100), [50, 51, 95]);
        for n in 1..2000 {
            let r = quantile_ranks(n);
            assert!(r[0] <= r[1] && r[1] <= r[2] && r[2] <= n, "{n}: {r:?}");
        }
    }

    #[test]
    fn unsettled_runs_count_as_never() {
        // 4 of 20 runs settled: the median is not settled, though the settled runs' is 2.5.
        let settled = [1.0, 2.0, 3.0, 4.0];
        assert_eq!(survival_quantiles(&settled, 20), (None, None));
        assert_eq!(survival_quantiles(&settled, 4), (Some(2.5), Some(4.0)));
        // 4 of 7: the 4th smallest; 4 of 8: the 4th and the 5th, and the 5th is +∞.
        assert_eq!(survival_quantiles(&settled, 7).0, Some(4.0));
        assert_eq!(survival_quantiles(&settled, 8).0, None);
        assert_eq!(survival_quantiles(&[], 0), (None, None));
        let ninety: Vec<f64> = (1..=95).map(f64::from).collect();
        assert_eq!(survival_quantiles(&ninety, 100), (Some(50.5), Some(95.0)));
        assert_eq!(survival_quantiles(&ninety[..94], 100).1, None);
    }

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

        /// Against the definition: the runs' times with +∞ for the unsettled, sorted, the
        /// median and nearest-rank p95 of all of them; +∞ is "not settled".
        #[test]
        fn survival_quantiles_are_those_of_every_run(
            mut v in prop::collection::vec(0.0f64..100.0, 0..60),
            unsettled in 0usize..60,
        ) {
            v.sort_by(f64::total_cmp);
            let runs = v.len() + unsettled;
            let mut all: Vec<f64> = v.iter().copied().chain(
                core::iter::repeat_n(f64::INFINITY, unsettled)).collect();
            let (median, p95) = survival_quantiles(&v, runs);
            let finite = |x: f64| x.is_finite().then_some(x);
            if runs == 0 {
                prop_assert_eq!((median, p95), (None, None));
            } else {
                let want = settle_stats(&mut all).unwrap();
                prop_assert_eq!(median, finite(want.median));
                prop_assert_eq!(p95, finite(want.p95));
            }
        }
    }
}
