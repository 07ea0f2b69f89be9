//! The per-cell numbers a grid can show ([`Statistic`]): one statistic of one error metric
//! in a dwell interval (`formation.median`, `tracking.settled`, `velocity.ub_p95`), or one of
//! the effort (`effort.peak_median`, `effort.rms_p95`). Each is read from a sweep's
//! [`IntervalSummary`].

use crate::grid::GridError;
use crate::summary::{IntervalSummary, MetricSummary};
use mms_core::Metric;

/// A per-cell number: one statistic of one metric, or of the effort, in a dwell interval.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Statistic {
    /// One statistic of an error metric.
    Error {
        /// The metric.
        metric: Metric,
        /// Which of its statistics.
        kind: StatKind,
    },
    /// One statistic of the effort (docs/model.md#effort).
    Effort(EffortStat),
}

/// The statistics of a metric in a dwell interval that a grid can show per cell.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum StatKind {
    /// The tolerance.
    Tol,
    /// Runs that settled.
    Settled,
    /// Smallest settle time.
    Min,
    /// Median settle time over every run (a run that did not settle counting as never).
    Median,
    /// 95th percentile of the settle times over every run, likewise.
    P95,
    /// Largest settle time.
    Max,
    /// Median settle time of the runs that settled.
    MedianSettled,
    /// 95th percentile of the settle times of the runs that settled.
    P95Settled,
    /// Median over the runs of the ultimate bound (the error's max over the window).
    UbMedian,
    /// 95th percentile over the runs of the ultimate bound.
    UbP95,
    /// Median over the runs of the error's RMS over the window.
    RmsMedian,
    /// 95th percentile over the runs of the RMS.
    RmsP95,
}

impl StatKind {
    /// All, in the order of the CSV's columns.
    pub const ALL: [StatKind; 12] = [
        StatKind::Tol,
        StatKind::Settled,
        StatKind::Min,
        StatKind::Median,
        StatKind::P95,
        StatKind::Max,
        StatKind::MedianSettled,
        StatKind::P95Settled,
        StatKind::UbMedian,
        StatKind::UbP95,
        StatKind::RmsMedian,
        StatKind::RmsP95,
    ];

    /// The name in statistic names and CSV columns.
    pub fn name(self) -> &'static str {
        match self {
            StatKind::Tol => "tol",
            StatKind::Settled => "settled",
            StatKind::Min => "min",
            StatKind::Median => "median",
            StatKind::P95 => "p95",
            StatKind::Max => "max",
            StatKind::MedianSettled => "median_settled",
            StatKind::P95Settled => "p95_settled",
            StatKind::UbMedian => "ub_median",
            StatKind::UbP95 => "ub_p95",
            StatKind::RmsMedian => "rms_median",
            StatKind::RmsP95 => "rms_p95",
        }
    }

    /// Its value in `m` (`None`: no run settled, or no run has a bound).
    pub fn of(self, m: &MetricSummary) -> Option<f64> {
        match self {
            StatKind::Tol => Some(m.tol),
            StatKind::Settled => Some(m.settled as f64),
            StatKind::Min => m.min,
            StatKind::Median => m.median,
            StatKind::P95 => m.p95,
            StatKind::Max => m.max,
            StatKind::MedianSettled => m.median_settled,
            StatKind::P95Settled => m.p95_settled,
            StatKind::UbMedian => m.ultimate.max.median,
            StatKind::UbP95 => m.ultimate.max.p95,
            StatKind::RmsMedian => m.ultimate.rms.median,
            StatKind::RmsP95 => m.ultimate.rms.p95,
        }
    }

    /// Whether it is a settle time (s), as opposed to a count, a tolerance or an error.
    pub fn is_time(self) -> bool {
        matches!(
            self,
            StatKind::Min
                | StatKind::Median
                | StatKind::P95
                | StatKind::Max
                | StatKind::MedianSettled
                | StatKind::P95Settled
        )
    }
}

/// The statistics of the effort in a dwell interval that a grid can show per cell: the
/// median, p95 and max across the runs of the team's peak |τ| and RMS ‖τ‖, and the runs
/// counted (those that did not diverge).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EffortStat {
    /// Runs with an effort (not diverged).
    Runs,
    /// Median peak |τ|.
    PeakMedian,
    /// 95th percentile of the peak |τ|.
    PeakP95,
    /// Largest peak |τ|.
    PeakMax,
    /// Median RMS ‖τ‖.
    RmsMedian,
    /// 95th percentile of the RMS ‖τ‖.
    RmsP95,
    /// Largest RMS ‖τ‖.
    RmsMax,
}

impl EffortStat {
    /// All.
    pub const ALL: [EffortStat; 7] = [
        EffortStat::Runs,
        EffortStat::PeakMedian,
        EffortStat::PeakP95,
        EffortStat::PeakMax,
        EffortStat::RmsMedian,
        EffortStat::RmsP95,
        EffortStat::RmsMax,
    ];

    /// The name after `effort.`.
    pub fn name(self) -> &'static str {
        match self {
            EffortStat::Runs => "runs",
            EffortStat::PeakMedian => "peak_median",
            EffortStat::PeakP95 => "peak_p95",
            EffortStat::PeakMax => "peak_max",
            EffortStat::RmsMedian => "rms_median",
            EffortStat::RmsP95 => "rms_p95",
            EffortStat::RmsMax => "rms_max",
        }
    }
}

impl Statistic {
    /// Parses `<metric>.<statistic>` (`formation.median`, `tracking.p95`,
    /// `estimator.settled`, `formation.ub_median`) or `effort.<statistic>`
    /// (`effort.peak_median`, `effort.rms_p95`).
    pub fn parse(text: &str) -> Result<Statistic, GridError> {
        let metrics: Vec<&str> = Metric::ALL.iter().map(|m| m.name()).collect();
        let kinds: Vec<&str> = StatKind::ALL.iter().map(|k| k.name()).collect();
        let efforts: Vec<&str> = EffortStat::ALL.iter().map(|k| k.name()).collect();
        let fail = |message: String| GridError::Statistic {
            text: text.to_owned(),
            message,
        };
        let (subject, kind) = text.trim().split_once('.').ok_or_else(|| {
            fail(format!(
                "expected <metric>.<statistic>, e.g. formation.median, or effort.<statistic>, \
                 e.g. effort.peak_median; metrics: {}; statistics: {}; effort statistics: {}",
                metrics.join(", "),
                kinds.join(", "),
                efforts.join(", ")
            ))
        })?;
        if subject == "effort" {
            return EffortStat::ALL
                .into_iter()
                .find(|k| k.name() == kind)
                .map(Statistic::Effort)
                .ok_or_else(|| {
                    fail(format!(
                        "unknown effort statistic \"{kind}\", expected one of {}",
                        efforts.join(", ")
                    ))
                });
        }
        let metric = Metric::ALL
            .into_iter()
            .find(|m| m.name() == subject)
            .ok_or_else(|| {
                fail(format!(
                    "unknown metric \"{subject}\", expected one of {} or effort",
                    metrics.join(", ")
                ))
            })?;
        let kind = StatKind::ALL
            .into_iter()
            .find(|k| k.name() == kind)
            .ok_or_else(|| {
                fail(format!(
                    "unknown statistic \"{kind}\", expected one of {}",
                    kinds.join(", ")
                ))
            })?;
        Ok(Statistic::Error { metric, kind })
    }

    /// Its value in one dwell interval's summary (`None`: no run settled, no run has a
    /// bound, or every run diverged).
    pub fn of(self, iv: &IntervalSummary) -> Option<f64> {
        let e = &iv.effort;
        match self {
            Statistic::Error { metric, kind } => kind.of(iv.metrics.get(metric)),
            Statistic::Effort(EffortStat::Runs) => Some(e.runs as f64),
            Statistic::Effort(EffortStat::PeakMedian) => e.peak.median,
            Statistic::Effort(EffortStat::PeakP95) => e.peak.p95,
            Statistic::Effort(EffortStat::PeakMax) => e.peak.max,
            Statistic::Effort(EffortStat::RmsMedian) => e.rms.median,
            Statistic::Effort(EffortStat::RmsP95) => e.rms.p95,
            Statistic::Effort(EffortStat::RmsMax) => e.rms.max,
        }
    }

    /// Whether it is a settle time (s).
    pub fn is_time(self) -> bool {
        matches!(self, Statistic::Error { kind, .. } if kind.is_time())
    }

    /// The count of runs its values are over: for a metric's statistic, how many settled
    /// (`<metric>.settled`); for the effort's, how many did not diverge (`effort.runs`).
    pub fn basis(self) -> Statistic {
        match self {
            Statistic::Error { metric, .. } => Statistic::Error {
                metric,
                kind: StatKind::Settled,
            },
            Statistic::Effort(_) => Statistic::Effort(EffortStat::Runs),
        }
    }

    /// Whether its values are themselves that count.
    pub fn is_count(self) -> bool {
        self.basis() == self
    }
}

impl core::fmt::Display for Statistic {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Statistic::Error { metric, kind } => write!(f, "{}.{}", metric.name(), kind.name()),
            Statistic::Effort(kind) => write!(f, "effort.{}", kind.name()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn statistics_parse_and_print() {
        let s = Statistic::parse("formation.median").unwrap();
        let median = Statistic::Error {
            metric: Metric::Formation,
            kind: StatKind::Median,
        };
        assert_eq!(s, median);
        assert_eq!(s.to_string(), "formation.median");
        assert_eq!(
            Statistic::parse("tracking.ub_p95").unwrap(),
            Statistic::Error {
                metric: Metric::Tracking,
                kind: StatKind::UbP95
            }
        );
        let peak = Statistic::parse(" effort.peak_median").unwrap();
        assert_eq!(peak, Statistic::Effort(EffortStat::PeakMedian));
        assert_eq!(peak.to_string(), "effort.peak_median");
        assert_eq!(peak.basis(), Statistic::Effort(EffortStat::Runs));
        assert!(Statistic::parse("effort.runs").unwrap().is_count());
        assert!(median.is_time() && !peak.is_time());
        for bad in [
            "formation",
            "form.median",
            "formation.mean",
            "effort.median",
            "effort",
        ] {
            assert!(Statistic::parse(bad).is_err(), "{bad}");
        }
        let e = Statistic::parse("effort.mean").unwrap_err().to_string();
        assert!(e.contains("unknown effort statistic \"mean\""), "{e}");
    }
}
