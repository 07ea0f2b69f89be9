//! The dynamic leader (docs/model.md#leader): ẋ0 = v0, v̇0 = a0, with assumption A2
//! sup_t ‖ȧ0(t)‖ < β. Every leader gives position, velocity, acceleration and jerk at t
//! analytically, and an upper bound of ‖ȧ0‖ over a horizon.

use crate::Vector;
use nalgebra::{RealField, SMatrix};

/// Most coefficients per axis of a [`StandardLeader::Polynomial`] (degree 7).
pub const MAX_POLY_COEFFS: usize = 8;

/// x0, v0, a0 and ȧ0 at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LeaderState<T: RealField + Copy, const M: usize> {
    /// Position x0(t).
    pub position: Vector<T, M>,
    /// Velocity v0(t).
    pub velocity: Vector<T, M>,
    /// Acceleration a0(t).
    pub acceleration: Vector<T, M>,
    /// Jerk ȧ0(t).
    pub jerk: Vector<T, M>,
}

/// A leader trajectory.
pub trait Leader<T: RealField + Copy, const M: usize> {
    /// x0, v0, a0, ȧ0 at t.
    fn state(&self, t: T) -> LeaderState<T, M>;
    /// An upper bound of sup ‖ȧ0(t)‖ over t ∈ [0, horizon] (exact for the paper's circle).
    fn jerk_bound(&self, horizon: T) -> T;
    /// Makes the leader known at t_k before it is read there: a master arm is integrated up
    /// to t_k; an analytic leader is known everywhere.
    #[inline]
    fn reach(&mut self, _k: u64) {}
}

/// The leaders of the scenario format.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StandardLeader<T: RealField + Copy, const M: usize> {
    /// x0 = center + R (cos ωt, sin ωt) in the axes `joints` (the paper: the first two,
    /// R = 30, ω = 0.05π), the other axes at `center`.
    Circle {
        /// Centre of the circle.
        center: Vector<T, M>,
        /// Radius R.
        radius: T,
        /// Angular rate ω (rad/s).
        omega: T,
        /// The two axes of the circle's plane (distinct, < M; others are ignored).
        joints: [usize; 2],
    },
    /// x0 = position for all t.
    Constant {
        /// The fixed position.
        position: Vector<T, M>,
    },
    /// x0,k(t) = Σ_i c_ki tⁱ, coefficients lowest order first, row k per axis.
    Polynomial {
        /// Coefficient matrix, unused trailing coefficients zero.
        coefficients: SMatrix<T, M, MAX_POLY_COEFFS>,
    },
    /// x0,k(t) = offset_k + A_k sin(ω_k t + φ_k), per axis.
    Sinusoid {
        /// Amplitudes A_k.
        amplitude: Vector<T, M>,
        /// Angular rates ω_k.
        omega: Vector<T, M>,
        /// Phases φ_k.
        phase: Vector<T, M>,
        /// Offsets.
        offset: Vector<T, M>,
    },
}

impl<T: RealField + Copy, const M: usize> Leader<T, M> for StandardLeader<T, M> {
    fn state(&self, t: T) -> LeaderState<T, M> {
        let zero = Vector::<T, M>::zeros();
        match self {
            StandardLeader::Circle {
                center,
                radius,
                omega,
                joints,
            } => {
                let (s, c) = (*omega * t).sin_cos();
                let (r, w) = (*radius, *omega);
                let mut st = LeaderState {
                    position: *center,
                    velocity: zero,
                    acceleration: zero,
                    jerk: zero,
                };
                let axes = [(c, -s), (s, c)];
                for (&k, (cos_like, sin_like)) in joints.iter().zip(axes).filter(|(k, _)| **k < M) {
                    // d/dt of (cos, sin) is ω (−sin, cos).
                    st.position[k] += r * cos_like;
                    st.velocity[k] = r * w * sin_like;
                    st.acceleration[k] = -r * w * w * cos_like;
                    st.jerk[k] = -r * w * w * w * sin_like;
                }
                st
            }
            StandardLeader::Constant { position } => LeaderState {
                position: *position,
                velocity: zero,
                acceleration: zero,
                jerk: zero,
            },
            StandardLeader::Polynomial { coefficients } => {
                let mut st = LeaderState {
                    position: zero,
                    velocity: zero,
                    acceleration: zero,
                    jerk: zero,
                };
                for k in 0..M {
                    let d = poly_derivatives(coefficients, k, t);
                    st.position[k] = d[0];
                    st.velocity[k] = d[1];
                    st.acceleration[k] = d[2];
                    st.jerk[k] = d[3];
                }
                st
            }
            StandardLeader::Sinusoid {
                amplitude,
                omega,
                phase,
                offset,
            } => {
                let mut st = LeaderState {
                    position: *offset,
                    velocity: zero,
                    acceleration: zero,
                    jerk: zero,
                };
                for k in 0..M {
                    let (s, c) = (omega[k] * t + phase[k]).sin_cos();
                    let (a, w) = (amplitude[k], omega[k]);
                    st.position[k] += a * s;
                    st.velocity[k] = a * w * c;
                    st.acceleration[k] = -a * w * w * s;
                    st.jerk[k] = -a * w * w * w * c;
                }
                st
            }
        }
    }

    fn jerk_bound(&self, horizon: T) -> T {
        match self {
            StandardLeader::Circle { radius, omega, .. } => radius.abs() * omega.abs().powi(3),
            StandardLeader::Constant { .. } => T::zero(),
            StandardLeader::Sinusoid {
                amplitude, omega, ..
            } => {
                let mut sum = T::zero();
                for k in 0..M {
                    let j = amplitude[k] * omega[k].powi(3);
                    sum += j * j;
                }
                sum.sqrt()
            }
            StandardLeader::Polynomial { coefficients } => {
                polynomial_jerk_bound(coefficients, horizon)
            }
        }
    }
}

/// Value and first four derivatives of axis k's polynomial at t (Horner).
fn poly_derivatives<T: RealField + Copy, const M: usize>(
    c: &SMatrix<T, M, MAX_POLY_COEFFS>,
    k: usize,
    t: T,
) -> [T; 5] {
    let mut out = [T::zero(); 5];
    for (order, slot) in out.iter_mut().enumerate() {
        // d^order/dt^order Σ c_i tⁱ = Σ_{i ≥ order} c_i i!/(i−order)! t^{i−order}
        let mut acc = T::zero();
        for i in (order..MAX_POLY_COEFFS).rev() {
            let mut factor = T::one();
            for f in (i - order + 1)..=i {
                factor *= nalgebra::convert::<f64, T>(f as f64);
            }
            acc = acc * t + c[(k, i)] * factor;
        }
        *slot = acc;
    }
    out
}

/// A rigorous upper bound of sup ‖ȧ0‖ on [0, horizon]: the largest of 1025 samples plus
/// half the sample spacing times a bound of ‖ä̇0‖ (the snap) from the coefficients' magnitudes.
fn polynomial_jerk_bound<T: RealField + Copy, const M: usize>(
    c: &SMatrix<T, M, MAX_POLY_COEFFS>,
    horizon: T,
) -> T {
    const SAMPLES: usize = 1024;
    let horizon = horizon.max(T::zero());
    let mut best = T::zero();
    for s in 0..=SAMPLES {
        let t = horizon * nalgebra::convert::<f64, T>(s as f64 / SAMPLES as f64);
        let mut sq = T::zero();
        for k in 0..M {
            let j = poly_derivatives(c, k, t)[3];
            sq += j * j;
        }
        best = best.max(sq.sqrt());
    }
    let mut snap_sq = T::zero();
    for k in 0..M {
        let mut abs = SMatrix::<T, M, MAX_POLY_COEFFS>::zeros();
        for i in 0..MAX_POLY_COEFFS {
            abs[(k, i)] = c[(k, i)].abs();
        }
        let s = poly_derivatives(&abs, k, horizon)[4];
        snap_sq += s * s;
    }
    let spacing = horizon / nalgebra::convert::<f64, T>(SAMPLES as f64);
    best + snap_sq.sqrt() * spacing / nalgebra::convert::<f64, T>(2.0)
}
