//! Euler-Lagrange manipulators (eq. 1.1): H(q) q̈ + C(q, q̇) q̇ + g(q) = τ.
//!
//! [`Manipulator`] is shaped around what the simulation's hot path evaluates: the mass matrix,
//! the bias C(q, q̇) q̇ + g(q), gravity, and inverse and forward dynamics. Arms computed by
//! recursive algorithms never form the Coriolis matrix C itself; arms that have it in closed
//! form implement [`CoriolisMatrix`] too (the passivity tests use it).

use crate::lanes::Real;
use crate::spatial::solve_spd;
use crate::{Matrix, Vector};

/// An `M`-joint Euler-Lagrange arm. Implementations must keep H symmetric positive definite
/// and Ḣ − 2C skew-symmetric (the passivity property).
pub trait Manipulator<T: Real, const M: usize> {
    /// The mass (inertia) matrix H(q).
    fn mass_matrix(&self, q: &Vector<T, M>) -> Matrix<T, M>;

    /// The bias torques C(q, q̇) q̇ + g(q): what the joints need at q̈ = 0.
    fn bias(&self, q: &Vector<T, M>, qd: &Vector<T, M>) -> Vector<T, M>;

    /// The gravity torques g(q) (the bias at q̇ = 0).
    fn gravity(&self, q: &Vector<T, M>) -> Vector<T, M> {
        self.bias(q, &Vector::<T, M>::zeros())
    }

    /// Inverse dynamics τ = H(q) q̈ + C(q, q̇) q̇ + g(q) (the controller's eq. 1.6).
    fn inverse_dynamics(
        &self,
        q: &Vector<T, M>,
        qd: &Vector<T, M>,
        qdd: &Vector<T, M>,
    ) -> Vector<T, M> {
        self.mass_matrix(q) * qdd + self.bias(q, qd)
    }

    /// Forward dynamics q̈ = H(q)⁻¹ (τ − C(q, q̇) q̇ − g(q)) by an LDLᵀ solve (H is
    /// symmetric positive definite for a valid model).
    fn forward_dynamics(
        &self,
        q: &Vector<T, M>,
        qd: &Vector<T, M>,
        tau: &Vector<T, M>,
    ) -> Vector<T, M> {
        solve_spd(&self.mass_matrix(q), &(tau - self.bias(q, qd)))
    }
}

/// An arm whose Coriolis and centrifugal matrix C(q, q̇) is known in closed form (with
/// Ḣ − 2C skew-symmetric), so that C q̇ is the velocity part of [`Manipulator::bias`].
pub trait CoriolisMatrix<T: Real, const M: usize>: Manipulator<T, M> {
    /// C(q, q̇).
    fn coriolis(&self, q: &Vector<T, M>, qd: &Vector<T, M>) -> Matrix<T, M>;
}
