//! The sweep's result as stable JSON (the CLI's `--out`, Python's `sweep(...).summary`):
//! everything but `timing` depends only on the scenario, the seed and the run count.
//!
//! Per dwell interval and metric it holds the settle statistics and the ultimate bound's
//! (max and RMS over the interval's last `settle.window` seconds), per run one value of each
//! per interval.

use crate::bootstrap::quantile_intervals;
use crate::effort::TeamEffort;
use crate::run::RunOutcome;
use crate::setup::Setup;
use crate::stats::{settle_stats, survival_quantiles};
use crate::sweep::SweepError;
use crate::ultimate::UltimateBound;
use mms_core::Metric;
use mms_scenario::{Assumption, Warning};
use serde::{Deserialize, Serialize};

/// One value per metric, in the order of [`Metric::ALL`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PerMetric<T> {
    /// e_F.
    pub formation: T,
    /// e_C.
    pub centroid: T,
    /// e_V.
    pub velocity: T,
    /// e_A.
    pub estimator: T,
    /// e_Q.
    pub tracking: T,
}

impl<T> PerMetric<T> {
    fn from_fn(mut f: impl FnMut(Metric) -> T) -> Self {
        PerMetric {
            formation: f(Metric::Formation),
            centroid: f(Metric::Centroid),
            velocity: f(Metric::Velocity),
            estimator: f(Metric::Estimator),
            tracking: f(Metric::Tracking),
        }
    }

    /// The value of one metric.
    pub fn get(&self, m: Metric) -> &T {
        match m {
            Metric::Formation => &self.formation,
            Metric::Centroid => &self.centroid,
            Metric::Velocity => &self.velocity,
            Metric::Estimator => &self.estimator,
            Metric::Tracking => &self.tracking,
        }
    }
}

/// Settle statistics of one metric in one dwell interval.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MetricSummary {
    /// The tolerance.
    pub tol: f64,
    /// Runs that settled.
    pub settled: usize,
    /// Smallest settle time (s after the interval's start), `null` if none settled.
    pub min: Option<f64>,
    /// Median settle time over every run, a run that did not settle (or diverged) counting
    /// as never: `null` ("not settled") where at least half the runs did not settle.
    pub median: Option<f64>,
    /// 95th percentile (nearest rank) over every run likewise: `null` where more than 5 %
    /// did not settle.
    pub p95: Option<f64>,
    /// Largest settle time of the runs that settled.
    pub max: Option<f64>,
    /// Median settle time of the runs that settled (`null` if none did).
    #[serde(default)]
    pub median_settled: Option<f64>,
    /// 95th percentile (nearest rank) of the runs that settled.
    #[serde(default)]
    pub p95_settled: Option<f64>,
    /// Bootstrap 95 % confidence interval [low, high] of `median` (`null` at an end that is
    /// "not settled").
    #[serde(default)]
    pub median_ci: [Option<f64>; 2],
    /// Bootstrap 95 % confidence interval of `p95`.
    #[serde(default)]
    pub p95_ci: [Option<f64>; 2],
    /// The ultimate bound across the runs.
    pub ultimate: UltimateSummary,
}

/// Median, 95th percentile (nearest rank) and largest value of one quantity across the runs
/// that have it (all `null` if none has).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Spread {
    /// Median (mean of the two middle values for an even count).
    pub median: Option<f64>,
    /// 95th percentile (nearest rank).
    pub p95: Option<f64>,
    /// Largest value.
    pub max: Option<f64>,
}

impl Spread {
    fn of(values: &mut [f64]) -> Spread {
        let stats = settle_stats(values);
        Spread {
            median: stats.map(|s| s.median),
            p95: stats.map(|s| s.p95),
            max: stats.map(|s| s.max),
        }
    }
}

/// The ultimate bound of one metric in one dwell interval across the runs (diverged runs
/// have none).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct UltimateSummary {
    /// The window (s): the last `window` seconds of the interval (all of it if shorter).
    pub window: f64,
    /// Runs with a bound.
    pub runs: usize,
    /// The runs' max of the error over the window.
    pub max: Spread,
    /// The runs' RMS of the error over the window.
    pub rms: Spread,
}

/// One run's ultimate bounds: per metric, one value per dwell interval (`null` where none).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PerRunUltimate {
    /// Max of each error over the window.
    pub max: PerMetric<Vec<Option<f64>>>,
    /// RMS of each error over the window.
    pub rms: PerMetric<Vec<Option<f64>>>,
}

/// One dwell interval [start, end).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct IntervalSummary {
    /// t_s.
    pub start: f64,
    /// t_{s+1} (the horizon for the last).
    pub end: f64,
    /// Per metric.
    pub metrics: PerMetric<MetricSummary>,
    /// The runs' time outside the joints' position limits (only where an arm has some).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub outside_limits: Option<LimitSummary>,
    /// The torque the runs applied.
    #[serde(default)]
    pub effort: EffortSummary,
}

/// The torque the runs applied in one dwell interval (docs/model.md#effort), across the runs
/// that did not diverge: per run the team's peak |τ_i,j| and RMS ‖τ_i‖ (each the largest of
/// its agents').
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct EffortSummary {
    /// Runs counted.
    pub runs: usize,
    /// The runs' team peak |τ| (N·m; N for a prismatic joint).
    pub peak: Spread,
    /// The runs' team RMS ‖τ‖.
    pub rms: Spread,
}

impl EffortSummary {
    /// The summary of the runs' effort in dwell interval `s`.
    fn of(outcomes: &[RunOutcome], s: usize) -> EffortSummary {
        let efforts: Vec<TeamEffort> = outcomes
            .iter()
            .filter_map(|o| o.effort.get(s).copied().flatten())
            .collect();
        let spread = |f: fn(&TeamEffort) -> f64| {
            let mut values: Vec<f64> = efforts.iter().map(f).collect();
            Spread::of(&mut values)
        };
        EffortSummary {
            runs: efforts.len(),
            peak: spread(|e| e.peak),
            rms: spread(|e| e.rms),
        }
    }
}

/// One run's effort: per dwell interval the team's peak and RMS (`null` where it diverged).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PerRunEffort {
    /// The largest |τ_i,j| of any agent.
    pub peak: Vec<Option<f64>>,
    /// The largest RMS ‖τ_i‖ of any agent.
    pub rms: Vec<Option<f64>>,
}

/// How long the runs spent outside the joints' position limits in one dwell interval: per
/// run the fraction of its recorded instants with any joint of any agent outside its range
/// (the limits are not enforced; diverged runs are not counted).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LimitSummary {
    /// Runs counted (those that did not diverge).
    pub runs: usize,
    /// Runs with at least one instant outside.
    pub runs_outside: usize,
    /// The runs' fractions of instants outside.
    pub fraction: Spread,
}

impl LimitSummary {
    /// The summary of the runs' fractions in dwell interval `s`, `None` without position
    /// limits.
    fn of(setup: &Setup, outcomes: &[RunOutcome], s: usize) -> Option<LimitSummary> {
        setup.position_limits.as_ref()?;
        let mut fractions: Vec<f64> = outcomes
            .iter()
            .filter_map(|o| o.outside_limits.get(s).copied().flatten())
            .collect();
        Some(LimitSummary {
            runs: fractions.len(),
            runs_outside: fractions.iter().filter(|&&f| f > 0.0).count(),
            fraction: Spread::of(&mut fractions),
        })
    }
}

/// The estimator bound T_f of docs/model.md#estimator-bound against the runs' estimator settle times.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EstimatorBoundSummary {
    /// Runs whose estimator error settled in the first dwell interval by their own T_f.
    pub within: usize,
    /// Runs for which T_f exists (A1 and A2 hold).
    pub runs_with_bound: usize,
    /// The largest settle time / T_f over the runs (≤ 1: the bound held everywhere).
    pub max_ratio: Option<f64>,
}

/// A run that left the finite numbers.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DivergedRun {
    /// Run index.
    pub run: u64,
    /// First recorded instant with a non-finite state.
    pub time: f64,
    /// First agent with a non-finite state.
    pub agent: usize,
}

/// One run's row.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PerRun {
    /// Run index k.
    pub run: u64,
    /// Per metric, one settle time per dwell interval (`null`: not settled).
    pub settle: PerMetric<Vec<Option<f64>>>,
    /// T_f for this run (`null` where A1 or A2 fails).
    pub bound: Option<f64>,
    /// Per metric, the max and RMS over the window of each dwell interval.
    pub ultimate: PerRunUltimate,
    /// The fraction of agent-periods whose torque was clipped (only with a torque limit).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub clip_fraction: Option<f64>,
    /// Per dwell interval, the fraction of recorded instants with any joint outside its
    /// position limits (only where an arm has some; `null` for a diverged run).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub outside_limits: Option<Vec<Option<f64>>>,
    /// The torque applied.
    #[serde(default)]
    pub effort: PerRunEffort,
}

/// Wall-clock figures: the only part of a summary that varies between identical sweeps.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Timing {
    /// Wall time of the sweep (s).
    pub wall_seconds: f64,
    /// Runs per second.
    pub runs_per_second: f64,
    /// Wall time per agent-step (all threads together), ns.
    pub ns_per_agent_step: f64,
    /// Threads used.
    pub threads: usize,
    /// Runs stepped together in SIMD lanes (1, 4 or 8).
    pub lanes: usize,
    /// The instruction set the lane kernels ran in (`avx512`, `avx2`, `portable`).
    pub isa: &'static str,
}

/// A sweep's result.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Summary {
    /// The scenario's name.
    pub scenario: String,
    /// Number of runs.
    pub runs: u64,
    /// The sweep's seed.
    pub seed: u64,
    /// Per dwell interval.
    pub intervals: Vec<IntervalSummary>,
    /// T_f against the estimator settle times.
    pub estimator_bound: EstimatorBoundSummary,
    /// A master arm's measured jerk against β (absent for an analytic leader): where it
    /// reaches β, A2 fails and no run has a T_f.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub master_jerk: Option<crate::MasterJerk>,
    /// Runs that diverged.
    pub diverged: Vec<DivergedRun>,
    /// What the numbers mean where metrics did not settle (e.g. the explicit scheme's
    /// chattering) and what to do; written as text ([`Note`]'s `Display`).
    #[serde(serialize_with = "serialize_notes")]
    pub notes: Vec<Note>,
    /// One row per run.
    pub per_run: Vec<PerRun>,
    /// Wall-clock figures.
    pub timing: Timing,
}

impl Timing {
    /// The figures of `runs` runs of the experiment with `setup` in `wall_seconds` on
    /// `threads` threads, run `lanes` at a time in instruction set `isa`
    /// ([`Experiment::runs_in`](crate::Experiment::runs_in)).
    pub fn new(
        setup: &Setup,
        runs: u64,
        wall_seconds: f64,
        threads: usize,
        (lanes, isa): (crate::Lanes, crate::Isa),
    ) -> Timing {
        let agent_steps = runs as f64 * setup.periods as f64 * setup.agents as f64;
        Timing {
            wall_seconds,
            runs_per_second: runs as f64 / wall_seconds.max(1e-12),
            ns_per_agent_step: wall_seconds * 1e9 / agent_steps.max(1.0),
            threads,
            lanes: lanes.count(),
            isa: isa.name(),
        }
    }
}

impl Summary {
    /// Summarises the outcomes of runs 0..N of a sweep, given in any order (each run
    /// once), of the experiment with `setup`.
    pub fn from_outcomes(
        setup: &Setup,
        seed: u64,
        mut outcomes: Vec<RunOutcome>,
        timing: Timing,
    ) -> Result<Summary, SweepError> {
        if outcomes.is_empty() {
            return Err(SweepError::NoRuns);
        }
        outcomes.sort_by_key(|o| o.run);
        let runs = outcomes.len() as u64;
        for (k, o) in (0..).zip(&outcomes) {
            if o.run != k {
                // Sorted: either k is absent, or the previous run is here twice.
                return Err(if k > 0 && o.run == k - 1 {
                    SweepError::DuplicateRun { run: o.run }
                } else {
                    SweepError::MissingRun { run: k, runs }
                });
            }
        }
        Ok(Summary::new(setup, seed, &outcomes, timing))
    }

    /// Summarises the outcomes (in run order) of a sweep of the experiment with `setup`.
    pub fn new(setup: &Setup, seed: u64, outcomes: &[RunOutcome], timing: Timing) -> Summary {
        let intervals = &setup.dwell_intervals;
        let tol = setup.tolerances;
        let interval_summaries: Vec<IntervalSummary> = intervals
            .iter()
            .enumerate()
            .map(|(s, iv)| IntervalSummary {
                start: iv.start,
                end: iv.end,
                metrics: PerMetric::from_fn(|m| {
                    let mut times: Vec<f64> = outcomes
                        .iter()
                        .filter_map(|o| o.settle.get(s).and_then(|x| x[m as usize]))
                        .collect();
                    let stats = settle_stats(&mut times);
                    let (median, p95) = survival_quantiles(&times, outcomes.len());
                    let (median_ci, p95_ci) =
                        quantile_intervals(&times, outcomes.len(), [seed, s as u64, m as u64]);
                    let bounds: Vec<UltimateBound> = outcomes
                        .iter()
                        .filter_map(|o| o.ultimate.get(s).and_then(|x| x[m as usize]))
                        .collect();
                    let mut max: Vec<f64> = bounds.iter().map(|b| b.max).collect();
                    let mut rms: Vec<f64> = bounds.iter().map(|b| b.rms).collect();
                    MetricSummary {
                        tol: tol[m as usize],
                        settled: stats.map_or(0, |s| s.settled),
                        min: stats.map(|s| s.min),
                        median,
                        p95,
                        max: stats.map(|s| s.max),
                        median_settled: stats.map(|s| s.median),
                        p95_settled: stats.map(|s| s.p95),
                        median_ci,
                        p95_ci,
                        ultimate: UltimateSummary {
                            window: setup.window,
                            runs: bounds.len(),
                            max: Spread::of(&mut max),
                            rms: Spread::of(&mut rms),
                        },
                    }
                }),
                outside_limits: LimitSummary::of(setup, outcomes, s),
                effort: EffortSummary::of(outcomes, s),
            })
            .collect();

        let ratios: Vec<Option<f64>> = outcomes.iter().map(RunOutcome::bound_ratio).collect();
        let estimator_bound = EstimatorBoundSummary {
            within: ratios
                .iter()
                .filter(|r| r.is_some_and(|r| r <= 1.0))
                .count(),
            runs_with_bound: outcomes.iter().filter(|o| o.bound.is_some()).count(),
            max_ratio: ratios.iter().flatten().copied().reduce(f64::max),
        };
        let diverged: Vec<DivergedRun> = outcomes
            .iter()
            .filter_map(|o| {
                o.diverged.map(|d| DivergedRun {
                    run: o.run,
                    time: d.time,
                    agent: d.agent,
                })
            })
            .collect();
        let per_run = outcomes
            .iter()
            .map(|o| PerRun {
                run: o.run,
                settle: PerMetric::from_fn(|m| o.settle.iter().map(|s| s[m as usize]).collect()),
                bound: o.bound,
                ultimate: PerRunUltimate {
                    max: PerMetric::from_fn(|m| {
                        o.ultimate
                            .iter()
                            .map(|u| u[m as usize].map(|b| b.max))
                            .collect()
                    }),
                    rms: PerMetric::from_fn(|m| {
                        o.ultimate
                            .iter()
                            .map(|u| u[m as usize].map(|b| b.rms))
                            .collect()
                    }),
                },
                clip_fraction: o.clip_fraction,
                outside_limits: setup
                    .position_limits
                    .as_ref()
                    .map(|_| o.outside_limits.clone()),
                effort: PerRunEffort {
                    peak: o.effort.iter().map(|e| e.map(|e| e.peak)).collect(),
                    rms: o.effort.iter().map(|e| e.map(|e| e.rms)).collect(),
                },
            })
            .collect();
        let runs = outcomes.len() as u64;
        let late = late_estimators(outcomes, intervals.first().map(|iv| iv.end));
        let notes = notes(setup, runs, &interval_summaries, &diverged, late);
        Summary {
            scenario: setup.name.clone(),
            runs,
            seed,
            intervals: interval_summaries,
            estimator_bound,
            master_jerk: setup.master_jerk,
            diverged,
            notes,
            per_run,
            timing,
        }
    }

    /// The summary as JSON (the CLI's `--out`), the notes' remedies written as `set`
    /// says (the front end's wording).
    pub fn to_json(&self, set: SetSyntax<'_>) -> serde_json::Value {
        let mut v = serde_json::to_value(self).unwrap_or(serde_json::Value::Null);
        if let Some(obj) = v.as_object_mut() {
            let notes: Vec<String> = self.notes.iter().map(|n| n.describe(set)).collect();
            obj.insert("notes".to_owned(), notes.into());
        }
        v
    }

    /// The summary as JSON without `timing`: identical for identical sweeps.
    pub fn to_json_without_timing(&self) -> serde_json::Value {
        let mut v = serde_json::to_value(self).unwrap_or(serde_json::Value::Null);
        if let Some(obj) = v.as_object_mut() {
            obj.remove("timing");
        }
        v
    }
}

/// A note under a sweep's table: why metrics did not settle, or that runs diverged.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum Note {
    /// Metrics did not settle and the scenario breaks A1 or A2.
    BrokenAssumptions {
        /// The metrics that did not settle in every run and interval.
        unsettled: Vec<&'static str>,
        /// The broken assumptions, as their warnings say.
        broken: Vec<Warning>,
    },
    /// Metrics did not settle under the explicit discretisation, which chatters.
    Chattering {
        /// The metrics that did not settle in every run and interval.
        unsettled: Vec<&'static str>,
        /// The sampling period.
        dt: f64,
    },
    /// The estimator did not settle in runs whose own T_f lies beyond the first dwell
    /// interval: the theorem promised nothing within it.
    BoundBeyondHorizon {
        /// The metrics that did not settle in every run and interval.
        unsettled: Vec<&'static str>,
        /// Runs whose estimator did not settle in the first interval, with T_f past its end.
        runs: usize,
        /// Of how many finite runs.
        of: usize,
        /// The shortest T_f among them (s).
        shortest: f64,
        /// The first dwell interval's end (s).
        end: f64,
        /// λmin(L + diag P) of graph 0.
        lambda_min: f64,
    },
    /// Metrics did not settle for no reason the summary can name.
    Unsettled {
        /// The metrics that did not settle in every run and interval.
        unsettled: Vec<&'static str>,
    },
    /// Runs left the finite numbers.
    Diverged {
        /// How many.
        count: usize,
        /// Of how many runs.
        runs: u64,
    },
}

/// How a front end writes "set this scenario value": the CLI says `--set key=value`.
pub type SetSyntax<'a> = &'a dyn Fn(&str, &str) -> String;

/// The scenario-file wording: `simulation.discretization = "implicit-local"`.
fn plain_set(key: &str, value: &str) -> String {
    format!("{key} = \"{value}\"")
}

impl Note {
    /// The note's text, with remedies written as `set(key, value)` says.
    pub fn describe(&self, set: SetSyntax<'_>) -> String {
        match self {
            Note::BrokenAssumptions { unsettled, broken } => format!(
                "{} did not settle in every run and interval, and the scenario breaks the paper's assumptions \
                 ({}): {}.",
                unsettled.join(", "),
                broken
                    .iter()
                    .map(ToString::to_string)
                    .collect::<Vec<_>>()
                    .join("; "),
                consequences(broken).join("; ")
            ),
            Note::Chattering { unsettled, dt } => format!(
                "{} did not settle in every run and interval: the explicit discretisation chatters at dt = {dt} \
                 (docs/model.md#discretisations: velocity residual of order 1 at 10 ms). Remedy: {}, \
                 or a smaller simulation.dt.",
                unsettled.join(", "),
                set("simulation.discretization", "implicit-local")
            ),
            Note::BoundBeyondHorizon {
                unsettled,
                runs,
                of,
                shortest,
                end,
                lambda_min,
            } => format!(
                "{} did not settle in every run and interval: in {runs} of {of} runs the \
                 estimator did not settle in the first dwell interval, and their own estimator \
                 bound T_f (shortest {}) lies beyond its end ({}), so Theorem 1 promised nothing \
                 within it, and the agents track the estimates. T_f shrinks as λmin(L + diag P) \
                 = {} grows: pin more agents (graph.pinning), or run longer \
                 (simulation.duration).",
                unsettled.join(", "),
                seconds(*shortest),
                seconds(*end),
                mms_scenario::num(*lambda_min),
            ),
            Note::Unsettled { unsettled } => format!(
                "{} did not settle in every run and interval: check the tolerances against the dwell \
                 intervals' lengths, or try a smaller simulation.dt.",
                unsettled.join(", ")
            ),
            Note::Diverged { count, runs } => format!(
                "{count} of {runs} runs diverged (non-finite state); see `diverged` for run, time and agent"
            ),
        }
    }
}

/// What breaking each of `broken` costs, in the paper's terms, each once.
fn consequences(broken: &[Warning]) -> Vec<&'static str> {
    let mut out = Vec::new();
    for w in broken {
        let what = match w.assumption {
            Assumption::A1 => {
                "without A1 an agent the leader cannot reach does not track it (Corollary 1)"
            }
            Assumption::A2 => {
                "without A2 (β > sup‖ȧ0‖) nothing promises that the estimators reach the leader's \
                 state, and the agents track the estimates (Theorem 1)"
            }
            Assumption::Alpha1 | Assumption::Alpha2 => {
                "Theorem 1's finite-time result needs 0 < α1 < 1 and α2 = 2α1/(α1 + 1)"
            }
            Assumption::ExactModel
            | Assumption::UnlimitedTorque
            | Assumption::NoDisturbance
            | Assumption::ExactMeasurement
            | Assumption::IdealCommunication => {
                "Theorem 1 assumes an exact model, unlimited torque, no disturbance, exact \
                 measurements and ideal communication: with imperfections the errors end in a band \
                 (the ultimate bound, `UB`) rather than at 0, and settle only where the band lies \
                 inside the tolerance"
            }
            Assumption::PhysicalInertia => {
                "an inertia that no rigid body has still gives a positive definite H, so Theorem 1 \
                 holds for the model, but the model is no real robot"
            }
            Assumption::JointLimits => {
                "the reference leaves a joint's limits: runs ignore the limits (the paper's plant \
                 has none), a real robot would stop there"
            }
        };
        if !out.contains(&what) {
            out.push(what);
        }
    }
    out
}

impl core::fmt::Display for Note {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(&self.describe(&plain_set))
    }
}

fn serialize_notes<S: serde::Serializer>(notes: &[Note], s: S) -> Result<S::Ok, S::Error> {
    s.collect_seq(notes.iter().map(ToString::to_string))
}

/// A time for a note: `12.5 s`, or `1.08e5 s` where it spans decades.
fn seconds(t: f64) -> String {
    if t.abs() >= 1e4 {
        format!("{t:.2e} s")
    } else {
        format!("{} s", mms_scenario::num(t))
    }
}

/// The runs whose estimator did not settle in the first dwell interval (ending at `end`)
/// while their own T_f lies past that end: how many, and the shortest such T_f.
fn late_estimators(outcomes: &[RunOutcome], end: Option<f64>) -> Option<(usize, f64)> {
    let end = end?;
    let late: Vec<f64> = outcomes
        .iter()
        .filter(|o| o.diverged.is_none())
        .filter(|o| {
            o.settle
                .first()
                .is_some_and(|s| s[mms_core::Metric::Estimator as usize].is_none())
        })
        .filter_map(|o| o.bound.filter(|&tf| tf > end))
        .collect();
    let shortest = late.iter().copied().reduce(f64::min)?;
    Some((late.len(), shortest))
}

/// Explains unsettled metrics: the explicit scheme's chattering and its remedy, a T_f beyond
/// the first interval, or otherwise the usual suspects.
fn notes(
    setup: &Setup,
    runs: u64,
    intervals: &[IntervalSummary],
    diverged: &[DivergedRun],
    late: Option<(usize, f64)>,
) -> Vec<Note> {
    let finite_runs = runs as usize - diverged.len();
    let mut notes = Vec::new();
    let unsettled: Vec<&'static str> = Metric::ALL
        .into_iter()
        .filter(|&m| {
            intervals
                .iter()
                .any(|iv| iv.metrics.get(m).settled < finite_runs)
        })
        .map(Metric::name)
        .collect();
    let broken = &setup.broken_assumptions;
    if !unsettled.is_empty() {
        if !broken.is_empty() {
            notes.push(Note::BrokenAssumptions {
                unsettled: unsettled.clone(),
                broken: broken.clone(),
            });
        }
        if setup.explicit {
            notes.push(Note::Chattering {
                unsettled,
                dt: setup.dt,
            });
        } else if broken.is_empty() {
            notes.push(match late {
                Some((late_runs, shortest)) => Note::BoundBeyondHorizon {
                    unsettled,
                    runs: late_runs,
                    of: finite_runs,
                    shortest,
                    end: intervals[0].end,
                    lambda_min: setup.bound.lambda_min,
                },
                None => Note::Unsettled { unsettled },
            });
        }
    }
    if !diverged.is_empty() {
        notes.push(Note::Diverged {
            count: diverged.len(),
            runs,
        });
    }
    notes
}

/// Where `got` lacks or changes a value of `want` (`None`: nowhere), `path` naming the root:
/// every key of every object of `want` must be in `got`'s object with a value holding
/// `want`'s, recursively; arrays must have the same length and hold `want`'s elements in
/// order; other values must be equal (numbers bit for bit with serde_json's
/// `float_roundtrip`). `got` may have keys `want` has not: how a summary is checked against
/// one saved by an earlier version that had fewer fields.
pub fn first_difference(
    got: &serde_json::Value,
    want: &serde_json::Value,
    path: &str,
) -> Option<String> {
    use serde_json::Value;
    match (got, want) {
        (Value::Object(g), Value::Object(w)) => w.iter().find_map(|(k, wv)| {
            let at = format!("{path}.{k}");
            match g.get(k) {
                None => Some(format!("{at}: missing")),
                Some(gv) => first_difference(gv, wv, &at),
            }
        }),
        (Value::Array(g), Value::Array(w)) if g.len() != w.len() => Some(format!(
            "{path}: {} elements instead of {}",
            g.len(),
            w.len()
        )),
        (Value::Array(g), Value::Array(w)) => g
            .iter()
            .zip(w)
            .enumerate()
            .find_map(|(i, (gv, wv))| first_difference(gv, wv, &format!("{path}[{i}]"))),
        _ => (got != want).then(|| format!("{path}: {got} instead of {want}")),
    }
}
