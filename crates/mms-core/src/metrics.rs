//! The five errors of docs/model.md#errors-and-settle-times, measured at every recorded instant against the formation and
//! leader in force there.

use crate::Vector;
use crate::lanes::{Real, splat_vector, zero_vector};
use crate::leader::LeaderState;

/// The metrics, in the order of [`Errors::values`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Metric {
    /// e_F = max_i ‖(q_i − η_i) − mean_j (q_j − η_j)‖.
    Formation,
    /// e_C = ‖mean_i q_i − x0‖.
    Centroid,
    /// e_V = max_i ‖q̇_i − v0‖.
    Velocity,
    /// e_A = max_i ‖a_i − a0‖.
    Estimator,
    /// e_Q = max_i ‖q_i − η_i − x0‖ (the paper's Fig. 3).
    Tracking,
}

impl Metric {
    /// All five, in order.
    pub const ALL: [Metric; 5] = [
        Metric::Formation,
        Metric::Centroid,
        Metric::Velocity,
        Metric::Estimator,
        Metric::Tracking,
    ];

    /// The lower-case name used in scenario files and outputs.
    pub fn name(self) -> &'static str {
        match self {
            Metric::Formation => "formation",
            Metric::Centroid => "centroid",
            Metric::Velocity => "velocity",
            Metric::Estimator => "estimator",
            Metric::Tracking => "tracking",
        }
    }
}

/// The five errors at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Errors<T> {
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

impl<T: Copy> Errors<T> {
    /// In the order of [`Metric::ALL`].
    pub fn values(&self) -> [T; 5] {
        [
            self.formation,
            self.centroid,
            self.velocity,
            self.estimator,
            self.tracking,
        ]
    }

    /// From values in the order of [`Metric::ALL`] (the inverse of [`Errors::values`]).
    pub fn from_values([formation, centroid, velocity, estimator, tracking]: [T; 5]) -> Self {
        Errors {
            formation,
            centroid,
            velocity,
            estimator,
            tracking,
        }
    }

    /// One of them.
    pub fn get(&self, metric: Metric) -> T {
        self.values()[metric as usize]
    }
}

/// ‖v‖ = √(v·v).
#[inline(always)]
pub(crate) fn norm<T: Real, const M: usize>(v: &Vector<T, M>) -> T {
    v.dot(v).sqrt()
}

/// The five errors of the state (q, q̇, a) against formation `eta` and the leader, lane by
/// lane. O(n).
#[inline(always)]
pub fn record_errors<T: Real, const M: usize>(
    q: &[Vector<T, M>],
    qd: &[Vector<T, M>],
    a: &[Vector<T, M>],
    eta: &[Vector<f64, M>],
    leader: &LeaderState<f64, M>,
) -> Errors<T> {
    let n = q.len();
    let splat = splat_vector::<T, M>;
    let (x0, v0, a0) = (
        splat(&leader.position),
        splat(&leader.velocity),
        splat(&leader.acceleration),
    );
    let mut mean_rel = zero_vector::<T, M>();
    let mut mean_q = zero_vector::<T, M>();
    for i in 0..n {
        mean_rel += q[i] - splat(&eta[i]);
        mean_q += q[i];
    }
    let inv_n = T::splat(1.0 / n as f64);
    mean_rel *= inv_n;
    mean_q *= inv_n;
    // The largest norm is the root of the largest squared norm, bit for bit (a correctly
    // rounded √ is monotonic, and a NaN is passed over or kept by `max` alike): one √
    // per metric instead of one per agent.
    let squared = |v: Vector<T, M>| v.dot(&v);
    let mut e = Errors {
        formation: T::zero(),
        centroid: norm(&(mean_q - x0)),
        velocity: T::zero(),
        estimator: T::zero(),
        tracking: T::zero(),
    };
    for i in 0..n {
        let rel = q[i] - splat(&eta[i]);
        e.formation = e.formation.max(squared(rel - mean_rel));
        e.velocity = e.velocity.max(squared(qd[i] - v0));
        e.estimator = e.estimator.max(squared(a[i] - a0));
        e.tracking = e.tracking.max(squared(rel - x0));
    }
    e.formation = e.formation.sqrt();
    e.velocity = e.velocity.sqrt();
    e.estimator = e.estimator.sqrt();
    e.tracking = e.tracking.sqrt();
    e
}

impl<T: Real> Errors<T> {
    /// The errors of lane `i`.
    #[inline]
    pub fn lane(&self, i: usize) -> Errors<f64> {
        Errors {
            formation: self.formation.lane(i),
            centroid: self.centroid.lane(i),
            velocity: self.velocity.lane(i),
            estimator: self.estimator.lane(i),
            tracking: self.tracking.lane(i),
        }
    }
}
