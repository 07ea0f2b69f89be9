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
        &TorqueProfile { model, torque_at },
        first_acceleration,
        h,
        substeps,
    );
}

/// What drives (q, q̇) over a period: q̈ at a stage's time since the start of the period and
/// its (q, q̇).
pub trait AccelerationLaw<T: Real, const M: usize> {
    /// q̈ at `since` seconds into the period, at (q, q̇).
    fn acceleration(&self, since: f64, q: &Vector<T, M>, qd: &Vector<T, M>) -> Vector<T, M>;
}

/// An arm's forward dynamics under a torque that depends on time only.
struct TorqueProfile<'a, A: ?Sized, F> {
    model: &'a A,
    torque_at: F,
}

impl<T, A, F, const M: usize> AccelerationLaw<T, M> for TorqueProfile<'_, A, F>
where
    T: Real,
    A: Manipulator<T, M> + ?Sized,
    F: Fn(f64) -> Vector<T, M>,
{
    // Inlined into the stages like the forward dynamics it calls: the kernels' one period
    // is compiled as one body.
    #[inline(always)]
    fn acceleration(&self, since: f64, q: &Vector<T, M>, qd: &Vector<T, M>) -> Vector<T, M> {
        self.model.forward_dynamics(q, qd, &(self.torque_at)(since))
    }
}

/// The one integrator of the crate: advances (q, q̇) over h = `substeps` · δ with q̈ from
/// `law` at each stage (the stage times of [`integrate_torque_profile`]). A torque that
/// depends on the stage's state, such as a master arm's continuous servo, goes through here.
/// Inlined: as a call of its own the paper's sweep ran 17 % slower (103.0 against 87.4 ns
/// per agent-step, scripts/bench_kernels.py).
#[inline(always)]
pub fn integrate_accelerations<T, L, const M: usize>(
    integrator: Integrator,
    q: &mut Vector<T, M>,
    qd: &mut Vector<T, M>,
    law: &L,
    mut first_acceleration: Option<Vector<T, M>>,
    h: f64,
    substeps: u32,
) where
    T: Real,
    L: AccelerationLaw<T, M> + ?Sized,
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
                    .unwrap_or_else(|| law.acceleration(start, &q0, &v0));
                let (q2, v2) = (q0 + v0 * half, v0 + a1 * half);
                let a2 = law.acceleration(start + half_s, &q2, &v2);
                let (q3, v3) = (q0 + v2 * half, v0 + a2 * half);
                let a3 = law.acceleration(start + half_s, &q3, &v3);
                let (q4, v4) = (q0 + v3 * delta, v0 + a3 * delta);
                let a4 = law.acceleration(start + delta_s, &q4, &v4);
                *q = q0 + (v0 + v2 * two + v3 * two + v4) * sixth;
                *qd = v0 + (a1 + a2 * two + a3 * two + a4) * sixth;
            }
            Integrator::SemiImplicitEuler => {
                let acc = first_acceleration
                    .take()
                    .unwrap_or_else(|| law.acceleration(start, q, qd));
                *qd += acc * delta;
                *q += *qd * delta;
            }
            Integrator::Euler => {
                let acc = first_acceleration
                    .take()
                    .unwrap_or_else(|| law.acceleration(start, q, qd));
                *q += *qd * delta;
                *qd += acc * delta;
            }
        }
    }
}
