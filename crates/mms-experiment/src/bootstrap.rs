//! Bootstrap 95 % confidence intervals on the median and the p95 of settle times over every
//! run (docs/model.md#errors-and-settle-times): [`RESAMPLES`] resamples of the runs with
//! replacement, each statistic recomputed on each (a run that did not settle counting as
//! +∞), the interval the 2.5 % and 97.5 % points (nearest rank) of those values. The
//! resamples are drawn from a ChaCha20 stream keyed by the sweep's seed, the dwell interval
//! and the metric, so a summary is the same for every thread count, lane width and chunking.

use crate::stats::quantile_ranks;
use rand_chacha::ChaCha20Rng;
use rand_chacha::rand_core::SeedableRng;

/// Resamples per interval.
pub const RESAMPLES: usize = 1000;

/// A 95 % interval [low, high]; `None` at an end where it is +∞ (not settled).
pub type Interval = [Option<f64>; 2];

/// The bootstrap intervals of the median and the p95 of `runs` runs' settle times, of
/// which `sorted` (increasing) are those of the runs that settled; `key` picks the stream
/// (the seed, the dwell interval and the metric). Both `[None, None]` without runs.
pub fn quantile_intervals(sorted: &[f64], runs: usize, key: [u64; 3]) -> (Interval, Interval) {
    if runs == 0 || sorted.is_empty() {
        // No run settled: every resample's statistics are "not settled".
        return ([None, None], [None, None]);
    }
    let settled = sorted.len();
    let mut rng = stream(key);
    // A resample, as how often each run was drawn: run r < settled is sorted[r], the rest
    // did not settle.
    let mut counts = vec![0u32; settled];
    let ranks = quantile_ranks(runs);
    let (mut medians, mut p95s) = (Vec::with_capacity(RESAMPLES), Vec::with_capacity(RESAMPLES));
    for _ in 0..RESAMPLES {
        counts.iter_mut().for_each(|c| *c = 0);
        for _ in 0..runs {
            let r = mms_core::uniform_below(&mut rng, runs as u64) as usize;
            if let Some(c) = counts.get_mut(r) {
                *c += 1;
            }
        }
        // The resample's sorted times at the ranks the statistics need (+∞ past the
        // settled ones), by one scan of the counts.
        let mut at = [f64::INFINITY; 3];
        let (mut below, mut next) = (0usize, 0usize);
        for (&t, &c) in sorted.iter().zip(&counts) {
            below += c as usize;
            while next < 3 && ranks[next] <= below {
                at[next] = t;
                next += 1;
            }
            if next == 3 {
                break;
            }
        }
        medians.push(if ranks[0] == ranks[1] {
            at[0]
        } else {
            0.5 * (at[0] + at[1])
        });
        p95s.push(at[2]);
    }
    (ends(&mut medians), ends(&mut p95s))
}

/// The 2.5 % and 97.5 % points (nearest rank) of the bootstrap values, +∞ as `None`.
fn ends(values: &mut [f64]) -> Interval {
    values.sort_by(f64::total_cmp);
    let n = values.len();
    let at = |p: f64| {
        let v = values[((p * n as f64).ceil() as usize).clamp(1, n) - 1];
        v.is_finite().then_some(v)
    };
    [at(0.025), at(0.975)]
}

/// The resampling stream of `key`.
fn stream(key: [u64; 3]) -> ChaCha20Rng {
    let mut bytes = [0u8; 32];
    for (chunk, k) in bytes
        .chunks_mut(8)
        .zip(key.iter().chain(&[0x6d6d_735f_626f_6f74]))
    {
        chunk.copy_from_slice(&k.to_le_bytes());
    }
    ChaCha20Rng::from_seed(bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every run settled at the same time: no spread; half unsettled: the median's interval
    /// reaches "not settled".
    #[test]
    fn degenerate_samples() {
        let same = [2.0; 10];
        assert_eq!(
            quantile_intervals(&same, 10, [1, 0, 0]),
            ([Some(2.0); 2], [Some(2.0); 2])
        );
        let half = [1.0, 2.0, 3.0, 4.0, 5.0];
        let (median, p95) = quantile_intervals(&half, 10, [1, 0, 0]);
        assert_eq!(median[1], None);
        assert_eq!(p95, [None, None]);
        assert!(median[0].is_some());
        assert_eq!(quantile_intervals(&[], 0, [0; 3]), ([None; 2], [None; 2]));
        // The stream is the key's.
        let spread: Vec<f64> = (1..=30).map(f64::from).collect();
        let a = quantile_intervals(&spread, 30, [4, 1, 2]);
        assert_eq!(a, quantile_intervals(&spread, 30, [4, 1, 2]));
    }
}
