//! Streaming effort (docs/model.md#effort): per dwell interval and agent i, the peak |τ_i,j|
//! over the joints and the interval's periods, and the RMS of ‖τ_i‖ over those periods. A
//! period [t_k, t_{k+1}) belongs to the dwell interval of t_k, and its torque is the one the
//! plant received (clipped, under a torque limit). Accumulated in the lane type of a pack,
//! so that a pack's runs are measured together; memory O(agents), nothing of the trajectory
//! is stored.

use crate::run::RunMonitor;
use mms_core::Real;
use serde::Serialize;

/// One run's effort in one dwell interval, agent by agent.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Effort {
    /// Per agent, the largest |τ_i,j| over its joints and the interval's periods (N·m; N for a
    /// prismatic joint).
    pub peak: Vec<f64>,
    /// Per agent, √(mean over the interval's periods of ‖τ_i‖²).
    pub rms: Vec<f64>,
}

impl Effort {
    /// The team's peak: the largest of the agents' (NaN if any is).
    pub fn team_peak(&self) -> f64 {
        largest(&self.peak)
    }

    /// The team's RMS: the largest of the agents' (NaN if any is).
    pub fn team_rms(&self) -> f64 {
        largest(&self.rms)
    }

    /// The team's values, what a sweep keeps of each run.
    pub fn team(&self) -> TeamEffort {
        TeamEffort {
            peak: self.team_peak(),
            rms: self.team_rms(),
        }
    }
}

/// A team's effort in one dwell interval: the largest agent's peak |τ| and RMS ‖τ‖. A sweep
/// keeps this of each run (constant size whatever the team), a recorded run every agent's
/// [`Effort`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct TeamEffort {
    /// The largest |τ_i,j| of any agent.
    pub peak: f64,
    /// The largest RMS ‖τ_i‖ of any agent.
    pub rms: f64,
}

/// The largest value, a NaN winning.
fn largest(values: &[f64]) -> f64 {
    values.iter().fold(f64::NEG_INFINITY, |m, &v| {
        if v > m || v.is_nan() || m.is_nan() {
            if m.is_nan() { m } else { v }
        } else {
            m
        }
    })
}

/// The dwell interval in progress: its index, its period count, and per agent the running
/// peak and sum of ‖τ_i‖² in every lane.
#[derive(Clone, Debug)]
pub(crate) struct EffortMeter<T: Real> {
    interval: Option<usize>,
    periods: u64,
    peak: Vec<T>,
    sum_sq: Vec<T>,
}

impl<T: Real> EffortMeter<T> {
    /// For `agents` agents.
    pub(crate) fn new(agents: usize) -> Self {
        EffortMeter {
            interval: None,
            periods: 0,
            peak: vec![T::zero(); agents],
            sum_sq: vec![T::zero(); agents],
        }
    }

    /// The torques `tau` (one row of joint torques per agent) held over a period of dwell
    /// interval `interval`; when the interval changes, the previous one is written to the
    /// lanes' monitors (`monitors[r]` for lane r).
    #[inline]
    pub(crate) fn observe<'t>(
        &mut self,
        interval: usize,
        tau: impl IntoIterator<Item = &'t [T]>,
        monitors: &mut [RunMonitor<'_>],
    ) {
        if self.interval != Some(interval) {
            self.finish(monitors);
            self.interval = Some(interval);
        }
        self.periods += 1;
        for ((row, peak), sum_sq) in tau.into_iter().zip(&mut self.peak).zip(&mut self.sum_sq) {
            let (mut p, mut s) = (*peak, *sum_sq);
            for &x in row {
                p = p.max(x.abs());
                s += x * x;
            }
            (*peak, *sum_sq) = (p, s);
        }
    }

    /// Closes the interval in progress, writing each lane's effort to its monitor.
    pub(crate) fn finish(&mut self, monitors: &mut [RunMonitor<'_>]) {
        let Some(interval) = self.interval.take() else {
            return;
        };
        if self.periods > 0 {
            let n = self.periods as f64;
            for (lane, monitor) in monitors.iter_mut().enumerate() {
                let effort = Effort {
                    peak: self.peak.iter().map(|p| p.lane(lane)).collect(),
                    rms: self
                        .sum_sq
                        .iter()
                        .map(|s| (s.lane(lane) / n).sqrt())
                        .collect(),
                };
                monitor.observe_effort(interval, effort);
            }
        }
        self.periods = 0;
        self.peak.iter_mut().for_each(|p| *p = T::zero());
        self.sum_sq.iter_mut().for_each(|s| *s = T::zero());
    }
}

#[cfg(test)]
mod tests {
    use super::largest;

    #[test]
    fn the_largest_value_lets_a_nan_win() {
        assert_eq!(largest(&[1.0, 3.0, 2.0]), 3.0);
        assert!(largest(&[1.0, f64::NAN, 2.0]).is_nan());
        assert!(largest(&[f64::NAN, 5.0]).is_nan());
        assert_eq!(largest(&[]), f64::NEG_INFINITY);
    }
}
