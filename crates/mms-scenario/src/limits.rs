//! The joint limits of URDF arms against the reference the team is asked to track: where
//! x0(t) + η_i (the leader plus the agent's formation offset) leaves a joint's position
//! range, or the leader's velocity v0(t) exceeds a joint's velocity limit, `validate` and
//! every front end warn, naming the file, the joint, the agent and the amount. The limits
//! are not enforced in runs (the paper's plant has none); runs count the instants at which
//! any joint is outside its position range ([`PositionLimits`]).

use crate::arm::ArmSpec;
use crate::num;
use crate::spec::Scenario;
use crate::warnings::{Assumption, Warning};
use mms_core::{Leader, with_joints};
use std::path::Path;

/// Samples of the leader at most (every period up to this many, then evenly spaced).
const MAX_SAMPLES: u64 = 20_000;

/// The leader's extremes in one axis over one dwell interval.
#[derive(Clone, Copy)]
struct Extremes {
    /// (value, t) of the least x0.
    low: (f64, f64),
    /// (value, t) of the largest x0.
    high: (f64, f64),
    /// (value, t) of the largest |v0|.
    speed: (f64, f64),
}

/// The worst excursion past one limit of one joint of one file.
struct Excursion<'a> {
    path: &'a Path,
    joint: usize,
    /// `"position"` or `"velocity"`.
    kind: &'static str,
    name: &'a str,
    /// By how much the limit is passed (> 0).
    excess: f64,
    message: String,
}

/// Keeps `e` if it is the first or the worst excursion of its file, joint and kind.
fn keep<'a>(worst: &mut Vec<Excursion<'a>>, e: Excursion<'a>) {
    let same = |w: &&mut Excursion<'a>| w.path == e.path && w.joint == e.joint && w.kind == e.kind;
    match worst.iter_mut().find(same) {
        Some(w) if w.excess >= e.excess => {}
        Some(w) => *w = e,
        None => worst.push(e),
    }
}

/// Every agent's position range per joint, as the runs check it: agent i's joint j is
/// `lower[i·m + j]..=upper[i·m + j]` (±∞ where its file gives none). The arm is the true one
/// where `imperfections.plant` gives one, the nominal one otherwise.
#[derive(Clone, Debug, PartialEq)]
pub struct PositionLimits {
    /// Lowest position of each agent's joints (n × m).
    pub lower: Vec<f64>,
    /// Highest position of each agent's joints (n × m).
    pub upper: Vec<f64>,
}

impl PositionLimits {
    /// Whether any joint of the positions `q` (n × m, the order of [`PositionLimits::lower`])
    /// is outside its range; a NaN is not (a run that leaves the finite numbers is reported as
    /// diverged).
    pub fn outside(&self, q: impl IntoIterator<Item = f64>) -> bool {
        q.into_iter()
            .zip(self.lower.iter().zip(&self.upper))
            .any(|(x, (&lo, &hi))| x < lo || x > hi)
    }
}

impl Scenario {
    /// The agents' position limits, `None` where no joint of any agent has a bounded range
    /// (the planar arms, a URDF file without limits): then nothing is counted.
    pub fn position_limits(&self) -> Option<PositionLimits> {
        let n = self.agents();
        let mut limits = PositionLimits {
            lower: Vec::with_capacity(n * self.joints()),
            upper: Vec::with_capacity(n * self.joints()),
        };
        for i in 0..n {
            let arm = self
                .imperfections
                .as_ref()
                .and_then(|imp| imp.plant_arm(i))
                .unwrap_or_else(|| self.agents.arm(i));
            for (_, l) in arm.joint_table() {
                limits.lower.push(l.lower);
                limits.upper.push(l.upper);
            }
        }
        let bounded = |x: &f64| x.is_finite();
        (limits.lower.iter().any(bounded) || limits.upper.iter().any(bounded)).then_some(limits)
    }

    /// One warning per URDF file, joint and kind of limit (position or velocity) that the
    /// reference passes, for the worst agent and instant.
    pub(crate) fn joint_limit_warnings(&self) -> Vec<Warning> {
        let n = self.agents();
        let has_limits = (0..n).any(|i| match self.agents.arm(i) {
            ArmSpec::Urdf { chain, .. } => chain
                .0
                .joints
                .iter()
                .any(|j| j.limits.has_range() || j.limits.velocity.is_finite()),
            _ => false,
        });
        if !has_limits {
            return Vec::new();
        }
        let intervals = self.dwell_intervals();
        let extremes = self.leader_extremes(&intervals);
        let mut worst: Vec<Excursion<'_>> = Vec::new();
        for (s, per_axis) in extremes.iter().enumerate() {
            let offsets = &self.formations[s].offsets;
            for (i, offset) in offsets.iter().enumerate().take(n) {
                let ArmSpec::Urdf { path, chain, .. } = self.agents.arm(i) else {
                    continue;
                };
                for (j, joint) in chain.0.joints.iter().enumerate() {
                    let (l, e) = (joint.limits, per_axis[j]);
                    let eta = offset[j];
                    let (low, high) = (e.low.0 + eta, e.high.0 + eta);
                    let excursion = |kind, excess, message| Excursion {
                        path,
                        joint: j,
                        kind,
                        name: joint.name.as_str(),
                        excess,
                        message,
                    };
                    let (unit, rate, _) = joint.kind.units();
                    let at = |value: f64, t: f64, side: &str, limit: f64| {
                        format!(
                            "agent {i}'s reference x0 + η reaches {} {unit} at t = {} s, beyond \
                             the joint's {side} limit {} {unit} by {}",
                            num(value),
                            num(t),
                            num(limit),
                            num((value - limit).abs())
                        )
                    };
                    if high > l.upper {
                        let message = at(high, e.high.1, "upper", l.upper);
                        keep(&mut worst, excursion("position", high - l.upper, message));
                    }
                    if low < l.lower {
                        let message = at(low, e.low.1, "lower", l.lower);
                        keep(&mut worst, excursion("position", l.lower - low, message));
                    }
                    if e.speed.0 > l.velocity {
                        let message = format!(
                            "the leader's |v0| reaches {} {rate} at t = {} s, above the \
                             joint's limit {} {rate}",
                            num(e.speed.0),
                            num(e.speed.1),
                            num(l.velocity)
                        );
                        keep(
                            &mut worst,
                            excursion("velocity", e.speed.0 - l.velocity, message),
                        );
                    }
                }
            }
        }
        worst
            .into_iter()
            .map(|w| Warning {
                assumption: Assumption::JointLimits,
                message: format!(
                    "{}: joint \"{}\" (q{}) {}: {}",
                    w.path.display(),
                    w.name,
                    w.joint + 1,
                    w.kind,
                    w.message
                ),
            })
            .collect()
    }

    /// Per dwell interval and axis, the leader's least and largest position and largest
    /// speed at the sample instants (every period, or evenly spaced beyond
    /// [`MAX_SAMPLES`], and each interval's ends).
    fn leader_extremes(&self, intervals: &[crate::DwellInterval]) -> Vec<Vec<Extremes>> {
        with_joints!(self.joints(), M => {
            let leader = self.leader_model::<M>();
            let periods = self.periods();
            let stride = periods.div_ceil(MAX_SAMPLES).max(1);
            let dt = self.simulation.dt;
            intervals
                .iter()
                .map(|iv| {
                    let first = (iv.start / dt).ceil() as u64;
                    let last = ((iv.end / dt).floor() as u64).min(periods);
                    let times = core::iter::once(iv.start)
                        .chain((first..=last).step_by(stride as usize).map(|k| k as f64 * dt))
                        .chain(core::iter::once(iv.end));
                    let none = Extremes {
                        low: (f64::INFINITY, 0.0),
                        high: (f64::NEG_INFINITY, 0.0),
                        speed: (0.0, 0.0),
                    };
                    let mut out = vec![none; M];
                    for t in times {
                        let state = leader.state(t);
                        for (j, e) in out.iter_mut().enumerate() {
                            let (x, v) = (state.position[j], state.velocity[j].abs());
                            if x < e.low.0 {
                                e.low = (x, t);
                            }
                            if x > e.high.0 {
                                e.high = (x, t);
                            }
                            if v > e.speed.0 {
                                e.speed = (v, t);
                            }
                        }
                    }
                    out
                })
                .collect()
        }, otherwise => Vec::new())
    }
}
