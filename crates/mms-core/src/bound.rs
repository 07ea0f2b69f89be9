//! The estimator's finite settling bound (proof of Theorem 1, docs/model.md#estimator-bound):
//! T_f = t0 + sqrt(2 λmax(M) V0(t0)) / (λmin(M) (β − sup‖ȧ0‖)), V0 = ½ āᵀ M ā.

use crate::Vector;
use crate::topology::Topology;
use nalgebra::RealField;

/// V0 = ½ āᵀ M ā with ā_i = a_i − a0, computed through the graph without forming M.
pub fn estimator_lyapunov<T: RealField + Copy, const M: usize>(
    topology: &Topology<'_, T>,
    a: &[Vector<T, M>],
    a0: &Vector<T, M>,
) -> T {
    let mut v = T::zero();
    for i in 0..topology.agents() {
        let ai = a[i] - a0;
        let mut mi = ai * topology.pinning[i];
        for (j, w) in topology.neighbors(i) {
            mi += (ai - (a[j] - a0)) * w;
        }
        v += ai.dot(&mi);
    }
    v * nalgebra::convert::<f64, T>(0.5)
}

/// T_f, or `None` when the bound does not hold (β ≤ sup‖ȧ0‖ or λmin ≤ 0, i.e. A1 or A2
/// fails).
pub fn estimator_bound<T: RealField + Copy>(
    t0: T,
    lambda_min: T,
    lambda_max: T,
    v0: T,
    beta: T,
    jerk_sup: T,
) -> Option<T> {
    let margin = beta - jerk_sup;
    if !(margin > T::zero() && lambda_min > T::zero()) {
        return None;
    }
    let two = T::one() + T::one();
    Some(t0 + (two * lambda_max * v0).sqrt() / (lambda_min * margin))
}
