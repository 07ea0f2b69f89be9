//! Streaming ultimate bounds (docs/model.md#errors-and-settle-times): in each dwell interval
//! [t_s, t_{s+1}), the max and the RMS of each error over the interval's recorded instants
//! t ≥ t_{s+1} − window (with the slack 1e-9·h of interval membership, so that a window of
//! 1 s at 10 ms ending at a switch holds exactly 100 instants; all of the interval's instants
//! if it is shorter than the window; its last recorded instant alone if the window holds
//! none, as a window shorter than h before a switch). What an imperfect plant leaves of the
//! errors once they stop shrinking. Constant memory per interval: nothing of the trajectory
//! is stored.

use serde::Serialize;

/// The ultimate bound of one error in one dwell interval.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct UltimateBound {
    /// The largest error over the window.
    pub max: f64,
    /// √(mean of the squared errors) over the window's recorded instants.
    pub rms: f64,
}

/// The interval in progress: its index, where its window starts (slack included), per
/// metric the running max and sum of squares over the instants seen in the window, and the
/// errors at the latest instant (the fallback for a window that holds none).
#[derive(Clone, Copy, Debug)]
struct Open {
    interval: usize,
    from: f64,
    count: u64,
    max: [f64; 5],
    sum_sq: [f64; 5],
    last: [f64; 5],
}

/// Ultimate-bound detection for the five metrics over consecutive dwell intervals.
#[derive(Clone, Copy, Debug)]
pub struct UltimateDetector {
    window: f64,
    slack: f64,
    open: Option<Open>,
}

impl UltimateDetector {
    /// Over the last `window` seconds of each interval, for the sampling period `dt`.
    pub fn new(window: f64, dt: f64) -> Self {
        UltimateDetector {
            window,
            slack: 1e-9 * dt,
            open: None,
        }
    }

    /// Records the errors `e` at instant t, which lies in dwell interval `interval` ending at
    /// `end` (t_{s+1}, the horizon for the last). Intervals must come in increasing order;
    /// when one ends, its bounds are written to `out[interval]`.
    pub fn observe(
        &mut self,
        interval: usize,
        end: f64,
        t: f64,
        e: &[f64; 5],
        out: &mut [[Option<UltimateBound>; 5]],
    ) {
        if self.open.map(|o| o.interval) != Some(interval) {
            self.finish(out);
            self.open = Some(Open {
                interval,
                from: end - self.window - self.slack,
                count: 0,
                max: [f64::NEG_INFINITY; 5],
                sum_sq: [0.0; 5],
                last: *e,
            });
        }
        let Some(open) = self.open.as_mut() else {
            return;
        };
        open.last = *e;
        if t >= open.from {
            open.add(e);
        }
    }

    /// Closes the interval in progress, writing its bounds to `out`.
    pub fn finish(&mut self, out: &mut [[Option<UltimateBound>; 5]]) {
        if let Some(mut open) = self.open.take()
            && let Some(slot) = out.get_mut(open.interval)
        {
            if open.count == 0 {
                let last = open.last;
                open.add(&last);
            }
            let n = open.count as f64;
            for ((bound, &max), &sum_sq) in slot.iter_mut().zip(&open.max).zip(&open.sum_sq) {
                *bound = Some(UltimateBound {
                    max,
                    rms: (sum_sq / n).sqrt(),
                });
            }
        }
    }
}

impl Open {
    /// Counts one instant of the window.
    fn add(&mut self, e: &[f64; 5]) {
        self.count += 1;
        for ((max, sum_sq), &v) in self.max.iter_mut().zip(&mut self.sum_sq).zip(e) {
            // A NaN sticks: `v > NaN` is false.
            if v > *max || v.is_nan() {
                *max = v;
            }
            *sum_sq += v * v;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Instants k·h of one interval [0, 3) at h = 0.1 with a 1 s window: the last ten
    /// (2.0, …, 2.9) count, 2.0 included although 20 × 0.1 is not exactly 2.
    #[test]
    fn window_counts_the_last_instants() {
        let h = 0.1;
        let mut d = UltimateDetector::new(1.0, h);
        let mut out = vec![[None; 5]; 1];
        for k in 1..30 {
            let t = k as f64 * h;
            let v = if k < 20 { 100.0 } else { f64::from(k - 19) };
            d.observe(0, 3.0, t, &[v; 5], &mut out);
        }
        d.finish(&mut out);
        // 1, …, 10: max 10, mean square 385 / 10.
        let b = out[0][0].unwrap();
        assert_eq!(b.max, 10.0);
        assert_eq!(b.rms, 38.5f64.sqrt());
    }

    /// A window shorter than h before a switch holds no instant: the interval's last one
    /// stands in.
    #[test]
    fn empty_window_takes_the_last_instant() {
        let mut d = UltimateDetector::new(0.05, 0.1);
        let mut out = vec![[None; 5]; 2];
        for k in 1..10 {
            d.observe(0, 1.0, k as f64 * 0.1, &[f64::from(k); 5], &mut out);
        }
        d.observe(1, 2.0, 1.0, &[0.5; 5], &mut out);
        d.finish(&mut out);
        assert_eq!(out[0][2], Some(UltimateBound { max: 9.0, rms: 9.0 }));
        assert_eq!(out[1][2], Some(UltimateBound { max: 0.5, rms: 0.5 }));
    }

    #[test]
    fn short_interval_takes_everything_and_empty_has_none() {
        let mut d = UltimateDetector::new(5.0, 0.5);
        let mut out = vec![[None; 5]; 3];
        d.observe(0, 1.0, 0.5, &[3.0; 5], &mut out);
        // Interval 1 gets no instant at all.
        d.observe(2, 4.0, 1.0, &[4.0; 5], &mut out);
        d.observe(2, 4.0, 1.5, &[f64::NAN, 1.0, 1.0, 1.0, 1.0], &mut out);
        d.observe(2, 4.0, 2.0, &[0.0; 5], &mut out);
        d.finish(&mut out);
        assert_eq!(out[0][3], Some(UltimateBound { max: 3.0, rms: 3.0 }));
        assert_eq!(out[1], [None; 5]);
        assert_eq!(out[2][1].unwrap().max, 4.0);
        assert!(out[2][0].unwrap().max.is_nan() && out[2][0].unwrap().rms.is_nan());
    }
}
