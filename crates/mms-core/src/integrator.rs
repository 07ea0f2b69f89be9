//! Fixed-step plant integration with the torque held over the sampling period (docs/model.md#sampled-data-stepping).

use crate::Vector;
use crate::lanes::Real;
use crate::model::Manipulator;

/// The plant integrator.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "kebab-case")
)]
pub enum Integrator {
    /// Classical fourth-order Runge-Kutta (the default).
    Rk4,
    /// Semi-implicit (symplectic) Euler: q̇⁺ = q̇ + δ q̈(q, q̇), then q⁺ = q + δ q̇⁺.
    SemiImplicitEuler,
    /// Explicit Euler: both from the old values.
    Euler,
}

/// Advances one arm's (q, q̇) over one sampling period h = `substeps` · δ with τ held.
#[inline]
pub fn integrate_held_torque<T, A, const M: usize>(
    integrator: Integrator,
    model: &A,
    q: &mut Vector<T, M>,
    qd: &mut Vector<T, M>,
    tau: &Vector<T, M>,
    h: f64,
    substeps: u32,
) where
    T: Real,
    A: Manipulator<T, M> + ?Sized,
{
    integrate_held_torque_from(integrator, model, q, qd, tau, None, h, substeps);
}

/// As [`integrate_held_torque`], with the acceleration at the initial (q, q̇) given when the
/// caller already knows it (`Some(q̈)`: the first stage of the first sub-step uses it instead
/// of evaluating the forward dynamics).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn integrate_held_torque_from<T, A, const M: usize>(
    integrator: Integrator,
    model: &A,
    q: &mut Vector<T, M>,
    qd: &mut Vector<T, M>,
    tau: &Vector<T, M>,
    first_acceleration: Option<Vector<T, M>>,
    h: f64,
    substeps: u32,
) where
    T: Real,
    A: Manipulator<T, M> + ?Sized,
{
    integrate_torque_profile(
        integrator,
        model,
        q,
        qd,
        |_| *tau,
        first_acceleration,
        h,
        substeps,
    );
}

/// As [`integrate_held_torque_from`], with the torque a function of the time since the
/// start of the period, evaluated at each stage's own time (RK4: s, s + δ/2, s + δ/2, s + δ
/// for the sub-step starting at s; the Euler schemes: s): a held torque plus a disturbance.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn integrate_torque_profile<T, A, F, const M: usize>(
    integrator: Integrator,
    model: &A,
    q: &mut Vector<T, M>,
    qd: &mut Vector<T, M>,
    torque_at: F,
    first_acceleration: Option<Vector<T, M>>,
    h: f64,
    substeps: u32,
) where
    T: Real,
    A: Manipulator<T, M> + ?Sized,
    F: Fn(f64) -> Vector<T, M>,
{
    integrate_accelerations(
        integrator,
        q,
        qd,
        |since, q, qd| model.forward_dynamics(q, qd, &torque_at(since)),
        first_acceleration,
        h,
        substeps,
    );
}

/// The one integrator of the crate: advances (q, q̇) over h = `substeps` · δ with q̈ given
/// by `acceleration_at(time since the start of the period, q, q̇)` at each stage (the stage
/// times of [`integrate_torque_profile`]). A torque that depends on the stage's state, such
/// as a master arm's continuous servo, goes through here.
#[inline(always)]
pub fn integrate_accelerations<T, F, const M: usize>(
    integrator: Integrator,
    q: &mut Vector<T, M>,
    qd: &mut Vector<T, M>,
    acceleration_at: F,
    mut first_acceleration: Option<Vector<T, M>>,
    h: f64,
    substeps: u32,
) where
    T: Real,
    F: Fn(f64, &Vector<T, M>, &Vector<T, M>) -> Vector<T, M>,
{
    let delta_s = h / substeps as f64;
    let half_s = delta_s * 0.5;
    let (delta, half) = (T::splat(delta_s), T::splat(half_s));
    let sixth = T::splat(delta_s / 6.0);
    let two = T::splat(2.0);
    for step in 0..substeps {
        let start = step as f64 * delta_s;
        match integrator {
            Integrator::Rk4 => {
                let (q0, v0) = (*q, *qd);
                let a1 = first_acceleration
                    .take()
                    .unwrap_or_else(|| acceleration_at(start, &q0, &v0));
                let (q2, v2) = (q0 + v0 * half, v0 + a1 * half);
                let a2 = acceleration_at(start + half_s, &q2, &v2);
                let (q3, v3) = (q0 + v2 * half, v0 + a2 * half);
                let a3 = acceleration_at(start + half_s, &q3, &v3);
                let (q4, v4) = (q0 + v3 * delta, v0 + a3 * delta);
                let a4 = acceleration_at(start + delta_s, &q4, &v4);
                *q = q0 + (v0 + v2 * two + v3 * two + v4) * sixth;
                *qd = v0 + (a1 + a2 * two + a3 * two + a4) * sixth;
            }
            Integrator::SemiImplicitEuler => {
                let acc = first_acceleration
                    .take()
                    .unwrap_or_else(|| acceleration_at(start, q, qd));
                *qd += acc * delta;
                *q += *qd * delta;
            }
            Integrator::Euler => {
                let acc = first_acceleration
                    .take()
                    .unwrap_or_else(|| acceleration_at(start, q, qd));
                *q += *qd * delta;
                *qd += acc * delta;
            }
        }
    }
}
