//! Streaming settle times (docs/model.md#errors-and-settle-times): in each dwell interval [t_s, t_{s+1}), the earliest
//! recorded t after which the metric stays ≤ tol at every recorded instant up to the
//! interval's end, minus t_s; not settled if the last recorded instant of the interval is
//! above tol. Constant memory: nothing of the trajectory is stored.

use nalgebra::RealField;

/// Settle-time detection for the five metrics over consecutive dwell intervals.
#[derive(Clone, Copy, Debug)]
pub struct SettleDetector<T> {
    tolerance: [T; 5],
    interval: Option<(usize, T)>,
    candidate: [Option<T>; 5],
}

impl<T: RealField + Copy> SettleDetector<T> {
    /// With one tolerance per metric, in the order of [`crate::Metric::ALL`].
    pub fn new(tolerance: [T; 5]) -> Self {
        SettleDetector {
            tolerance,
            interval: None,
            candidate: [None; 5],
        }
    }

    /// Records the errors `e` at instant t, which lies in dwell interval `interval` starting
    /// at `start`. Intervals must come in increasing order; when one ends, its settle times
    /// are written to `out[interval]` (`None`: not settled).
    pub fn observe(
        &mut self,
        interval: usize,
        start: T,
        t: T,
        e: &[T; 5],
        out: &mut [[Option<T>; 5]],
    ) {
        if self.interval.map(|(s, _)| s) != Some(interval) {
            self.finish(out);
            self.interval = Some((interval, start));
        }
        for ((candidate, &value), &tol) in self.candidate.iter_mut().zip(e).zip(&self.tolerance) {
            // A NaN counts as a violation.
            if value <= tol {
                candidate.get_or_insert(t);
            } else {
                *candidate = None;
            }
        }
    }

    /// Closes the interval in progress, writing its settle times to `out`.
    pub fn finish(&mut self, out: &mut [[Option<T>; 5]]) {
        if let Some((s, start)) = self.interval.take()
            && let Some(slot) = out.get_mut(s)
        {
            for (settle, candidate) in slot.iter_mut().zip(&self.candidate) {
                *settle = candidate.map(|c| c - start);
            }
        }
        self.candidate = [None; 5];
    }
}
