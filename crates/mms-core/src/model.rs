//! Euler-Lagrange manipulators (eq. 1.1): H(q) q̈ + C(q, q̇) q̇ + g(q) = τ.

use crate::{Matrix, Vector};
use nalgebra::RealField;

/// An `M`-joint Euler-Lagrange arm. Implementations must keep H symmetric positive definite
/// and Ḣ − 2C skew-symmetric (the passivity property).
pub trait Manipulator<T: RealField + Copy, const M: usize> {
    /// Inertia matrix H(q).
    fn inertia(&self, q: &Vector<T, M>) -> Matrix<T, M>;
    /// Coriolis and centrifugal matrix C(q, q̇).
    fn coriolis(&self, q: &Vector<T, M>, qd: &Vector<T, M>) -> Matrix<T, M>;
    /// Gravity torques g(q).
    fn gravity(&self, q: &Vector<T, M>) -> Vector<T, M>;

    /// Inverse dynamics τ = H(q) q̈ + C(q, q̇) q̇ + g(q) (the controller's eq. 1.6).
    fn inverse_dynamics(
        &self,
        q: &Vector<T, M>,
        qd: &Vector<T, M>,
        qdd: &Vector<T, M>,
    ) -> Vector<T, M> {
        self.inertia(q) * qdd + self.coriolis(q, qd) * qd + self.gravity(q)
    }

    /// Forward dynamics q̈ = H(q)⁻¹ (τ − C(q, q̇) q̇ − g(q)); all zeros if H is singular
    /// (which a valid model never is).
    fn forward_dynamics(
        &self,
        q: &Vector<T, M>,
        qd: &Vector<T, M>,
        tau: &Vector<T, M>,
    ) -> Vector<T, M> {
        let rhs = tau - self.coriolis(q, qd) * qd - self.gravity(q);
        match self.inertia(q).cholesky() {
            Some(chol) => chol.solve(&rhs),
            None => Vector::<T, M>::zeros(),
        }
    }
}
