//! The distributed estimator-based inverse-dynamics controller (eqs. 1.5–1.8, docs/model.md#control-law) and
//! its two sampled-data discretisations (docs/model.md#discretisations), for one agent.
//!
//! [`agent_command`] is what runs on agent i's board: its arguments are exactly the
//! information the law allows it — its own measurement, its neighbours' (q_j, q̇_j, a_j, η_j)
//! with the weights w_ij, and the leader's (x0, v0, a0) only if it is pinned.

use crate::Vector;
use crate::lanes::{Real, map_each, zero_vector};
use crate::model::Manipulator;
use crate::root::velocity_root_argument_each;
use crate::scalar::{sgn, sig_each};
use crate::shaping::{Shaping, clamp_unit};
use nalgebra::RealField;

/// What an agent knows of itself or hears from a neighbour.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AgentMeasurement<T: Real, const M: usize> {
    /// Joint positions q.
    pub q: Vector<T, M>,
    /// Joint velocities q̇.
    pub qd: Vector<T, M>,
    /// Estimate a of the leader's acceleration.
    pub a: Vector<T, M>,
    /// Formation offset η in force.
    pub eta: Vector<T, M>,
}

/// A neighbour j of agent i: the weight w_ij > 0 and what j shares.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Neighbor<T: Real, const M: usize> {
    /// w_ij (the graph is the same in every lane).
    pub weight: f64,
    /// (q_j, q̇_j, a_j, η_j).
    pub state: AgentMeasurement<T, M>,
}

/// The leader as a pinned agent hears it: pinning gain p_i > 0 and (x0, v0, a0).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PinnedLeader<T: Real, const M: usize> {
    /// p_i (the same in every lane).
    pub pinning: f64,
    /// x0.
    pub position: Vector<T, M>,
    /// v0.
    pub velocity: Vector<T, M>,
    /// a0.
    pub acceleration: Vector<T, M>,
}

/// How the discontinuous and non-Lipschitz terms are sampled (docs/model.md#sampled-data-stepping).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "kebab-case")
)]
pub enum Discretization {
    /// The plain sampled-data law: a⁺ = a − hβ sgn(s_a). Chatters at the paper's 10 ms.
    Explicit,
    /// Chattering-free and still distributed: each agent solves its own terms implicitly,
    /// treating its neighbours' values as fixed over the step.
    ImplicitLocal,
}

/// Gains of the law (eq. 1.6–1.8): 0 < α1 < 1, α2 = 2α1/(α1 + 1), β > sup‖ȧ0‖, φ, ψ.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControlLaw<T: RealField + Copy> {
    /// α1 (paper: 0.2).
    pub alpha1: T,
    /// α2 (paper: 1/3).
    pub alpha2: T,
    /// Estimator gain β (paper: 4).
    pub beta: T,
    /// φ, applied to sig(s_q)^α1.
    pub phi: Shaping<T>,
    /// ψ, applied to sig(s_v)^α2.
    pub psi: Shaping<T>,
    /// The sampled-data discretisation.
    pub discretization: Discretization,
}

/// What one agent's law produces at t_k.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AgentCommand<T: Real, const M: usize> {
    /// τ_i, held over [t_k, t_k + h).
    pub torque: Vector<T, M>,
    /// a_i at t_k + h.
    pub next_estimate: Vector<T, M>,
    /// The reference acceleration q̈_ri.
    pub reference_acceleration: Vector<T, M>,
}

/// Agent i's control law at one sampling instant, period `h` (eqs. 1.5–1.8, docs/model.md),
/// lane by lane: the gains, the weights and `h` are the same in every lane, the states are
/// each lane's own.
#[inline(always)]
pub fn agent_command<T, A, I, const M: usize>(
    law: &ControlLaw<f64>,
    model: &A,
    own: &AgentMeasurement<T, M>,
    neighbors: I,
    leader: Option<&PinnedLeader<T, M>>,
    h: f64,
) -> AgentCommand<T, M>
where
    T: Real,
    A: Manipulator<T, M> + ?Sized,
    I: IntoIterator<Item = Neighbor<T, M>>,
{
    let mut s_q = zero_vector::<T, M>();
    let mut s_v = zero_vector::<T, M>();
    let mut s_a = zero_vector::<T, M>();
    let mut degree = 0.0;
    for nb in neighbors {
        let w = T::splat(nb.weight);
        let j = &nb.state;
        s_q += (own.q - j.q - own.eta + j.eta) * w;
        s_v += (own.qd - j.qd) * w;
        s_a += (own.a - j.a) * w;
        degree += nb.weight;
    }
    if let Some(l) = leader {
        let p = T::splat(l.pinning);
        s_q += (own.q - own.eta - l.position) * p;
        s_v += (own.qd - l.velocity) * p;
        s_a += (own.a - l.acceleration) * p;
        degree += l.pinning;
    }

    let mut qdd_r = own.a;
    let mut next = own.a;
    let hb = h * law.beta;
    let (alpha1, alpha2) = (T::splat(law.alpha1), T::splat(law.alpha2));
    // The joints' powers computed together (independent: more work in flight).
    let zero = T::zero();
    let f = map_each(sig_each(s_q.data.0[0], alpha1), zero, |z| law.phi.apply(z));
    let v = match law.discretization {
        Discretization::Explicit => {
            map_each(sig_each(s_v.data.0[0], alpha2), zero, |z| law.psi.apply(z))
        }
        Discretization::ImplicitLocal => {
            let gain = h * degree;
            let mut r = f;
            for k in 0..M {
                r[k] = s_v[k] - T::splat(gain) * f[k];
            }
            let y = velocity_root_argument_each(r, gain, law.alpha2, &law.psi);
            map_each(y, zero, |y| law.psi.apply(y))
        }
    };
    for k in 0..M {
        qdd_r[k] = qdd_r[k] - f[k] - v[k];
        next[k] -= match law.discretization {
            Discretization::Explicit => T::splat(hb) * sgn(s_a[k]),
            Discretization::ImplicitLocal => {
                if degree > 0.0 {
                    T::splat(hb) * clamp_unit(s_a[k] / T::splat(degree * hb))
                } else {
                    T::zero()
                }
            }
        };
    }
    AgentCommand {
        torque: model.inverse_dynamics(&own.q, &own.qd, &qdd_r),
        next_estimate: next,
        reference_acceleration: qdd_r,
    }
}
